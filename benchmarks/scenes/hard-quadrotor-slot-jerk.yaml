# Hard set: a quadrotor frame (four rotor discs of radius 0.12 m, half height 0.04 m, on 0.25 m
# arms in X configuration, and a central sphere of 0.1 m; yaw 0) through a vertical slot 0.55 m
# wide in a wall 0.04 m thick at x = 2.02, at jerk control within a real quadrotor's limits: thrust
# 0.3 g to 2.5 g, tilt at most 60 degrees, roll/pitch rate at most 6 rad/s. Level the frame spans
# 0.59 m across the slot: it passes rolled by about 27 degrees or more (examples/scenes/window-quadrotor.yaml
# without the body-rate limit). OMPL's planners get the thrust and tilt limits at their states
# through the validity checker; the body rate only through the log's "flight limits respected".
bounds: {min: [0, -1.5, 1], max: [4, 1.5, 2]}
obstacles:
  - box: {center: [2.02, -1.6375, 1.5], size: [0.04, 2.725, 4]}   # y from -3 to -0.275
  - box: {center: [2.02, 1.6375, 1.5], size: [0.04, 2.725, 4]}    # y from 0.275 to 3
body:
  type: compound
  parts:
    - {type: sphere, radius: 0.1}
    - {type: ellipsoid, radius: 0.12, half_height: 0.04, offset: [0.1768, 0.1768, 0.02]}
    - {type: ellipsoid, radius: 0.12, half_height: 0.04, offset: [0.1768, -0.1768, 0.02]}
    - {type: ellipsoid, radius: 0.12, half_height: 0.04, offset: [-0.1768, 0.1768, 0.02]}
    - {type: ellipsoid, radius: 0.12, half_height: 0.04, offset: [-0.1768, -0.1768, 0.02]}
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf, thrust_min: 2.94, thrust_max: 24.5, tilt_max: 60,
         body_rate_max: 6}
start: {position: [0.5, 0, 1.5]}
goal: {position: [3.5, 0, 1.5], tolerance: 0.3}
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, anytime: false, time_limit: 30}
