# Hard set: a slalom through two offset vertical slots 0.55 m wide (narrower than the body's
# diameter of 0.7 m) in walls 0.04 m thick at x = 1.7 (slot centred at y = 0.35) and x = 3.3 (at
# y = -0.35), at jerk control with the inputs of benchmarks/scenes/window-jerk.yaml. Each slot
# passes the body only rolled by at least 40 degrees (|a_y| = 10, or 5 with a_z = -5), the first
# one way and the second the other. Time weighed by rho 3000, as for aggressive flight (at rho 100
# the search finds no solution in 30 s; doc/hard-queries.md).
bounds: {min: [0, -1.5, 1], max: [5, 1.5, 2]}
obstacles:
  - box: {center: [1.7, -1.4625, 1.5], size: [0.04, 3.075, 4]}   # y from -3 to 0.075
  - box: {center: [1.7, 1.8125, 1.5], size: [0.04, 2.375, 4]}    # y from 0.625 to 3
  - box: {center: [3.3, -1.8125, 1.5], size: [0.04, 2.375, 4]}   # y from -3 to -0.625
  - box: {center: [3.3, 1.4625, 1.5], size: [0.04, 3.075, 4]}    # y from -0.075 to 3
body: {type: ellipsoid, radius: 0.35, half_height: 0.1}
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf}
start: {position: [0.4, 0, 1.5]}
goal: {position: [4.6, 0, 1.5], tolerance: 0.3}
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, epsilon: 10, anytime: false,
          rho: 3000, time_limit: 60}
