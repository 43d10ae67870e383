# The authors' skir mesh (examples/scenes/mpl/skir.stl) with the skir cloud's jerk query of
# benchmarks/scenes/skir-jerk-27.yaml (27 jerk inputs, epsilon 2), for the kinodynamic benchmark.
bounds: {min: [0, 0, 0], max: [10, 10, 6]}
obstacles:
  - mesh: ../../examples/scenes/mpl/skir.stl
body: {type: ellipsoid, radius: 0.3, half_height: 0.1}
limits: {velocity: 10, acceleration: 10, jerk: 30, norm: inf}
start: {position: [5.5, 5.5, 0.5], velocity: [1, 0, 0]}
goal: {position: [1.5, 1.5, 5.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 0.3, u_max: 30, u_max_z: 10, u_samples: 1, rho: 10000,
          epsilon: 2, anytime: false, max_expansions: 200000, time_limit: 120}
