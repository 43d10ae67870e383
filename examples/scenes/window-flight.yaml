# The window at jerk control (continuous attitude) with a real quadrotor's limits: thrust 0.3 g to
# 2.5 g and a tilt of at most 60 degrees. The slot is 0.6 m wide, narrower than the body's 0.7 m:
# the ellipsoid passes rolled by at least 33 degrees. (At window.yaml's 0.55 m, a roll of 40 degrees,
# the search finds no plan within 10 s under these limits; without them it rolls past 90.)
bounds: {min: [0, -1.5, 1], max: [4, 1.5, 2]}
obstacles:
  - box: {center: [2.02, -1.65, 1.5], size: [0.04, 2.7, 4]}   # y from -3 to -0.3
  - box: {center: [2.02, 1.65, 1.5], size: [0.04, 2.7, 4]}    # y from 0.3 to 3
body: {type: ellipsoid, radius: 0.35, half_height: 0.1}
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf, thrust_min: 2.94, thrust_max: 24.5, tilt_max: 60}
start: {position: [0.5, 0, 1.5]}
goal: {position: [3.5, 0, 1.5], tolerance: 0.3}
# the planner's search defaults (anytime from epsilon 5, rho u_max^2), its improvements bounded by
# expansions so that the answer does not depend on the machine
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, max_expansions: 10000, time_limit: 30}
