# The hierarchical issue's aggressive skir query: jerk control, 125 controls (u_max 60, 5 values per
# axis, z up to 20), tau 0.2, r 0.5, h 0.1, v_max = a_max = 10, rho 10000, epsilon 2. These are the
# settings of the authors' ellipsoid planner demo (mpl_ros, mpl_test_node/launch/ellipsoid_planner_node/
# test.launch: dt 0.2, u_max 60, num 2, v_max 10, a_max 10, w 10000, robot_r 0.5, epsilon 2; that
# demo flies another map). Start and goal are the issue's. The cloud: examples/scenes/mpl (Apache-2.0).
bounds: {min: [0, 0, 0], max: [10, 10, 6]}
obstacles:
  - point_cloud: ../../examples/scenes/mpl/skir_cloud.ply
body: {type: ellipsoid, radius: 0.5, half_height: 0.1}
limits: {velocity: 10, acceleration: 10, jerk: 60, norm: inf}
start: {position: [5.5, 5.5, 0.5], velocity: [1, 0, 0]}
goal: {position: [1.5, 1.5, 5.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 0.2, u_max: 60, u_max_z: 20, u_samples: 2, rho: 10000,
          epsilon: 2, anytime: false, hierarchical: true, max_expansions: 100000, time_limit: 120}
