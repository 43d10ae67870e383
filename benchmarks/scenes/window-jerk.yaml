# The window (examples/scenes/window.yaml) at jerk control, for the kinodynamic benchmark: 125 jerk
# inputs (u_max 50, 5 values per axis: the acceleration moves by 5 per step of 0.2 s), epsilon 10.
bounds: {min: [0, -1.5, 1], max: [4, 1.5, 2]}
obstacles:
  - box: {center: [2.02, -1.6375, 1.5], size: [0.04, 2.725, 4]}   # y from -3 to -0.275
  - box: {center: [2.02, 1.6375, 1.5], size: [0.04, 2.725, 4]}    # y from 0.275 to 3
body: {type: ellipsoid, radius: 0.35, half_height: 0.1}
limits: {velocity: 5, acceleration: 10, jerk: 100, norm: inf}
start: {position: [0.5, 0, 1.5]}
goal: {position: [3.5, 0, 1.5], tolerance: 0.3}
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 50, u_samples: 2, epsilon: 10, anytime: false, rho: 100,
          time_limit: 60}
