# The authors' 2-D corridor demo (motion_primitive_library test_planner_2d): a point robot in their
# occupancy map (mpl/corridor_map.yaml, Apache-2.0, see mpl/NOTICE.md) with their settings.
bounds: {min: [0, -5], max: [39.95, 4.95]}
obstacles:
  - occupancy_map: mpl/corridor_map.yaml
limits: {velocity: 1, acceleration: 1, norm: inf}
start: {position: [2.5, -3.5]}
goal: {position: [37, 2.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 2, tau: 1, u_max: 0.5, u_samples: 1, rho: 10, epsilon: 1, anytime: false,
          goal_position_norm: 0, time_limit: 10}
