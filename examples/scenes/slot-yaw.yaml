# A gap passable only at a yaw: a wall with a vertical slot 0.4 m wide, flown by a long frame (a
# central sphere of 0.1 m and two rotor ellipsoids 0.3 m to its sides along the body y axis: 0.8 m
# across, 0.2 m deep). At yaw 0 the frame lies across the slot, and no roll within the 60-degree
# tilt limit narrows it below 0.4 m; turned by a quarter turn it passes lengthwise. The yaw is
# planned (limits yaw_rate_max: each input of position beside the yaw rates -w, 0, w), from 0 at the
# start to 0 again at the goal (within 0.2 rad): the plan turns before the wall and back after it.
# The same scene without yaw_rate_max and the goal's yaw finds no way through.
bounds: {min: [0, -1.5, 1], max: [4, 1.5, 2]}
obstacles:
  - box: {center: [2.02, -1.6, 1.5], size: [0.04, 2.8, 4]}   # y from -3 to -0.2
  - box: {center: [2.02, 1.6, 1.5], size: [0.04, 2.8, 4]}    # y from 0.2 to 3
body:
  type: compound
  parts:
    - {type: sphere, radius: 0.1}
    - {type: ellipsoid, radius: 0.1, half_height: 0.05, offset: [0, 0.3, 0]}
    - {type: ellipsoid, radius: 0.1, half_height: 0.05, offset: [0, -0.3, 0]}
limits: {velocity: 3, acceleration: 5, jerk: 30, norm: inf, thrust_min: 2.94, thrust_max: 24.5, tilt_max: 60,
         yaw_rate_max: 1.5}
start: {position: [0.5, 0, 1.5]}
goal: {position: [3.5, 0, 1.5], tolerance: 0.3, yaw: 0, yaw_tolerance: 0.2}
# jerk control (continuous attitude); the anytime search's improvements bounded by expansions so
# that the answer does not depend on the machine
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 20, u_samples: 1, max_expansions: 5000, time_limit: 30}
