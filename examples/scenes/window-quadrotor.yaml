# The window-flight wall with a 0.55 m slot, flown by a quadrotor frame modelled part by part: four
# rotor discs (radius 0.12 m, half height 0.04 m) at the ends of 0.25 m arms in X configuration and
# a central sphere of 0.1 m (doc/collision.md). Level, the frame spans 0.59 m across the slot;
# rolled by about 27 degrees or more it passes. A sphere holding the frame (radius 0.37 m) cannot.
# Jerk control with a real quadrotor's thrust (0.3 g to 2.5 g) and tilt (60 degrees) limits; yaw is
# held at 0.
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
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf, thrust_min: 2.94, thrust_max: 24.5, tilt_max: 60}
start: {position: [0.5, 0, 1.5]}
goal: {position: [3.5, 0, 1.5], tolerance: 0.3}
# the planner's search defaults (anytime from epsilon 5, rho u_max^2), its improvements bounded by
# expansions so that the answer does not depend on the machine
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, max_expansions: 10000, time_limit: 30}
