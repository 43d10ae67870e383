# Hard set: the letterbox slot of hard-letterbox-acc.yaml at jerk control (125 inputs: 5 values per
# axis, u_max 50, so one step of 0.2 s moves the acceleration by 5): the attitude is continuous.
# Time weighed by rho 3000, as for aggressive flight (at rho 100 the search needs 62,000 expansions,
# 16 s; doc/hard-queries.md).
# The body (an ellipsoid of radius 0.35 and half-height 0.1) fits through only nearly level: tilted
# by theta its height is 2 sqrt(0.1^2 cos^2 + 0.35^2 sin^2) <= 0.3 for theta <= 19.5 degrees, so it
# must coast through the slot (|a_xy| <= 3.5 m/s^2 while it crosses the wall's 0.74 m) and brake
# only after it, to stop (slower than 0.5 m/s) within 0.2 m of a goal 0.9 m behind the wall and 0.5 m
# above the slot's centre, the start's height.
bounds: {min: [0, -1.5, 0.5], max: [4, 1.5, 2.5]}
obstacles:
  - box: {center: [2.02, 0, 0.425], size: [0.04, 6, 0.85]}   # z from 0 to 0.85
  - box: {center: [2.02, 0, 2.075], size: [0.04, 6, 1.85]}   # z from 1.15 to 3
body: {type: ellipsoid, radius: 0.35, half_height: 0.1}
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf}
start: {position: [0.5, 0, 1.5]}
goal: {position: [2.9, 0, 1.5], tolerance: 0.2, velocity: [0, 0, 0], velocity_tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, rho: 3000, epsilon: 5,
          anytime: false, time_limit: 30}
