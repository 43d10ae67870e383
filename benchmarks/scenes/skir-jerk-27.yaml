# The hierarchical issue's skir query with 27 jerk controls (u_max 30, 3 values per axis, z up to 10),
# tau 0.3, r 0.3, epsilon 2, goal velocity free. The cloud: examples/scenes/mpl (Apache-2.0).
bounds: {min: [0, 0, 0], max: [10, 10, 6]}
obstacles:
  - point_cloud: ../../examples/scenes/mpl/skir_cloud.ply
body: {type: ellipsoid, radius: 0.3, half_height: 0.1}
limits: {velocity: 10, acceleration: 10, jerk: 30, norm: inf}
start: {position: [5.5, 5.5, 0.5], velocity: [1, 0, 0]}
goal: {position: [1.5, 1.5, 5.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 0.3, u_max: 30, u_max_z: 10, u_samples: 1, rho: 10000,
          epsilon: 2, anytime: false, max_expansions: 200000, time_limit: 120}
