# A 40 m forest for the flight loop (doc/flight.md): 70 trees generated once with a fixed seed
# (20261222), at least 1.2 m apart, flown at jerk control with speeds up to 8 m/s per axis
# (the settings of hard-forest-fast-jerk.yaml).
bounds: {min: [0, -4, 0.5], max: [40, 4, 2.5]}
obstacles:
  - cylinder: {center: [19.793, -2.482, 1.5], radius: 0.178, height: 4}
  - cylinder: {center: [19.232, 0.364, 1.5], radius: 0.196, height: 4}
  - cylinder: {center: [6.248, 1.301, 1.5], radius: 0.151, height: 4}
  - cylinder: {center: [36.666, 2.188, 1.5], radius: 0.199, height: 4}
  - cylinder: {center: [10.851, -3.254, 1.5], radius: 0.107, height: 4}
  - cylinder: {center: [30.275, -2.159, 1.5], radius: 0.126, height: 4}
  - cylinder: {center: [7.002, 3.869, 1.5], radius: 0.123, height: 4}
  - cylinder: {center: [28.660, 3.738, 1.5], radius: 0.225, height: 4}
  - cylinder: {center: [28.401, -1.452, 1.5], radius: 0.230, height: 4}
  - cylinder: {center: [24.438, 0.526, 1.5], radius: 0.101, height: 4}
  - cylinder: {center: [3.386, 0.028, 1.5], radius: 0.185, height: 4}
  - cylinder: {center: [27.904, 0.465, 1.5], radius: 0.177, height: 4}
  - cylinder: {center: [17.460, 2.995, 1.5], radius: 0.134, height: 4}
  - cylinder: {center: [35.552, -2.396, 1.5], radius: 0.201, height: 4}
  - cylinder: {center: [22.284, -3.650, 1.5], radius: 0.105, height: 4}
  - cylinder: {center: [3.496, 3.193, 1.5], radius: 0.204, height: 4}
  - cylinder: {center: [20.437, 3.403, 1.5], radius: 0.128, height: 4}
  - cylinder: {center: [23.361, 1.805, 1.5], radius: 0.116, height: 4}
  - cylinder: {center: [27.931, -3.815, 1.5], radius: 0.100, height: 4}
  - cylinder: {center: [23.294, -0.896, 1.5], radius: 0.128, height: 4}
  - cylinder: {center: [3.478, -3.280, 1.5], radius: 0.128, height: 4}
  - cylinder: {center: [30.375, 2.895, 1.5], radius: 0.121, height: 4}
  - cylinder: {center: [10.943, -0.861, 1.5], radius: 0.150, height: 4}
  - cylinder: {center: [12.354, 0.952, 1.5], radius: 0.203, height: 4}
  - cylinder: {center: [33.389, -0.563, 1.5], radius: 0.222, height: 4}
  - cylinder: {center: [16.826, -2.053, 1.5], radius: 0.119, height: 4}
  - cylinder: {center: [14.263, -2.271, 1.5], radius: 0.236, height: 4}
  - cylinder: {center: [8.037, 2.211, 1.5], radius: 0.140, height: 4}
  - cylinder: {center: [5.627, -3.977, 1.5], radius: 0.187, height: 4}
  - cylinder: {center: [28.702, 1.867, 1.5], radius: 0.173, height: 4}
  - cylinder: {center: [36.845, 0.604, 1.5], radius: 0.110, height: 4}
  - cylinder: {center: [35.087, -0.725, 1.5], radius: 0.230, height: 4}
  - cylinder: {center: [22.275, 3.773, 1.5], radius: 0.211, height: 4}
  - cylinder: {center: [17.734, -3.703, 1.5], radius: 0.150, height: 4}
  - cylinder: {center: [15.580, 0.884, 1.5], radius: 0.219, height: 4}
  - cylinder: {center: [20.931, -0.193, 1.5], radius: 0.216, height: 4}
  - cylinder: {center: [13.728, 2.463, 1.5], radius: 0.138, height: 4}
  - cylinder: {center: [12.103, -2.059, 1.5], radius: 0.220, height: 4}
  - cylinder: {center: [27.299, 2.679, 1.5], radius: 0.136, height: 4}
  - cylinder: {center: [10.864, 2.876, 1.5], radius: 0.203, height: 4}
  - cylinder: {center: [9.762, 0.337, 1.5], radius: 0.174, height: 4}
  - cylinder: {center: [13.632, -0.166, 1.5], radius: 0.187, height: 4}
  - cylinder: {center: [7.301, 0.096, 1.5], radius: 0.217, height: 4}
  - cylinder: {center: [13.399, -3.931, 1.5], radius: 0.143, height: 4}
  - cylinder: {center: [34.122, -3.627, 1.5], radius: 0.191, height: 4}
  - cylinder: {center: [5.660, -0.442, 1.5], radius: 0.194, height: 4}
  - cylinder: {center: [25.383, 3.122, 1.5], radius: 0.156, height: 4}
  - cylinder: {center: [34.717, 2.077, 1.5], radius: 0.140, height: 4}
  - cylinder: {center: [8.533, -3.203, 1.5], radius: 0.156, height: 4}
  - cylinder: {center: [25.545, -1.297, 1.5], radius: 0.235, height: 4}
  - cylinder: {center: [15.950, 3.938, 1.5], radius: 0.177, height: 4}
  - cylinder: {center: [31.603, 1.367, 1.5], radius: 0.236, height: 4}
  - cylinder: {center: [8.548, 3.778, 1.5], radius: 0.135, height: 4}
  - cylinder: {center: [26.801, -2.502, 1.5], radius: 0.151, height: 4}
  - cylinder: {center: [29.779, 0.503, 1.5], radius: 0.177, height: 4}
  - cylinder: {center: [21.827, 1.079, 1.5], radius: 0.116, height: 4}
  - cylinder: {center: [16.637, -0.290, 1.5], radius: 0.123, height: 4}
  - cylinder: {center: [24.625, -3.925, 1.5], radius: 0.103, height: 4}
  - cylinder: {center: [6.104, -2.466, 1.5], radius: 0.132, height: 4}
  - cylinder: {center: [18.516, 1.865, 1.5], radius: 0.188, height: 4}
  - cylinder: {center: [5.063, 2.790, 1.5], radius: 0.104, height: 4}
  - cylinder: {center: [32.801, 3.232, 1.5], radius: 0.108, height: 4}
  - cylinder: {center: [8.969, -1.274, 1.5], radius: 0.242, height: 4}
  - cylinder: {center: [32.140, -3.943, 1.5], radius: 0.215, height: 4}
  - cylinder: {center: [4.185, -1.685, 1.5], radius: 0.103, height: 4}
  - cylinder: {center: [23.785, 3.247, 1.5], radius: 0.128, height: 4}
  - cylinder: {center: [16.036, -3.965, 1.5], radius: 0.158, height: 4}
  - cylinder: {center: [20.484, -3.891, 1.5], radius: 0.100, height: 4}
  - cylinder: {center: [25.793, 1.468, 1.5], radius: 0.162, height: 4}
  - cylinder: {center: [33.131, -2.133, 1.5], radius: 0.160, height: 4}
body: {type: ellipsoid, radius: 0.3, half_height: 0.1}
limits: {velocity: 8, acceleration: 10, jerk: 50, norm: inf}
start: {position: [0.5, 0, 1.5]}
goal: {position: [39.5, 0, 1.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 0.25, u_max: 40, u_samples: 1, rho: 200, epsilon: 5,
          anytime: false, time_limit: 30}
