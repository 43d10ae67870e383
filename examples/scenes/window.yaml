# The gap of RA-L 2018: a wall at x = 2 with a vertical slot 0.55 m wide, narrower than the body's
# diameter (0.7 m). The ellipsoid passes by rolling; a sphere of the same radius cannot pass.
bounds: {min: [0, -1.5, 1], max: [4, 1.5, 2]}
obstacles:
  - box: {center: [2.02, -1.6375, 1.5], size: [0.04, 2.725, 4]}   # y from -3 to -0.275
  - box: {center: [2.02, 1.6375, 1.5], size: [0.04, 2.725, 4]}    # y from 0.275 to 3
body: {type: ellipsoid, radius: 0.35, half_height: 0.1}
limits: {velocity: 5, acceleration: 10, norm: inf}
start: {position: [0.5, 0, 1.5]}
goal: {position: [3.5, 0, 1.5], tolerance: 0.3}
# epsilon 1 without anytime: the paper's A*, one search to the lattice optimum (the figures of the
# docs); without these two keys the planner's defaults apply (anytime from epsilon 5)
planner: {name: LatticePlanner, order: 2, tau: 0.2, u_max: 10, u_samples: 1, rho: 100, epsilon: 1,
          anytime: false, time_limit: 10}
