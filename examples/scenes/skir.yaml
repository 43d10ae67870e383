# The authors' skir environment (mpl/skir.stl, the mesh their point cloud was sampled from;
# Apache-2.0, see mpl/NOTICE.md) with their demo query (mpl_ros test.launch.skir).
bounds: {min: [0, 0, 0], max: [10, 10, 6]}
obstacles:
  - mesh: mpl/skir.stl
body: {type: ellipsoid, radius: 0.3, half_height: 0.1}
limits: {velocity: 2, acceleration: 1, norm: inf}
start: {position: [5.5, 5.5, 0.5], velocity: [1, 0, 0]}
goal: {position: [1.5, 1.5, 5.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 2, tau: 1, u_max: 1, u_samples: 1, rho: 10, epsilon: 1, anytime: false,
          time_limit: 20}
