# Hard set: hard-slalom-jerk.yaml within a real quadrotor's limits: thrust 0.3 g to 2.5 g, tilt at
# most 60 degrees, roll/pitch rate at most 6 rad/s. The slots need a roll of 40 degrees, one way and
# then the other, 1.6 m apart. OMPL's planners get the thrust and tilt limits at their states
# through the validity checker; the body rate only through the log's "flight limits respected".
bounds: {min: [0, -1.5, 1], max: [5, 1.5, 2]}
obstacles:
  - box: {center: [1.7, -1.4625, 1.5], size: [0.04, 3.075, 4]}   # y from -3 to 0.075
  - box: {center: [1.7, 1.8125, 1.5], size: [0.04, 2.375, 4]}    # y from 0.625 to 3
  - box: {center: [3.3, -1.8125, 1.5], size: [0.04, 2.375, 4]}   # y from -3 to -0.625
  - box: {center: [3.3, 1.4625, 1.5], size: [0.04, 3.075, 4]}    # y from -0.075 to 3
body: {type: ellipsoid, radius: 0.35, half_height: 0.1}
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf, thrust_min: 2.94, thrust_max: 24.5, tilt_max: 60,
         body_rate_max: 6}
start: {position: [0.4, 0, 1.5]}
goal: {position: [4.6, 0, 1.5], tolerance: 0.3}
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, epsilon: 10, anytime: false,
          rho: 3000, time_limit: 60}
