# The authors' corridor (examples/scenes/corridor.yaml) at jerk control, for the kinodynamic benchmark:
# U = {-1, 0, 1}^2 (one step of tau = 1 moves the acceleration by a_max), epsilon 2.
bounds: {min: [0, -5], max: [39.95, 4.95]}
obstacles:
  - occupancy_map: ../../examples/scenes/mpl/corridor_map.yaml
limits: {velocity: 1, acceleration: 1, jerk: 1, norm: inf}
start: {position: [2.5, -3.5]}
goal: {position: [37, 2.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 1, u_max: 1, u_samples: 1, rho: 10, epsilon: 2, anytime: false, goal_position_norm: 0,
          time_limit: 10}
