# Hard set: the forest of benchmarks/scenes/forest-jerk.yaml flown fast at jerk control: speeds up
# to 8 m/s per axis, accelerations 10, jerk 50 (27 inputs: u_max 40, one step of 0.25 s moves the
# acceleration by 10), time weighed by rho 200.
bounds: {min: [0, -3, 0.5], max: [12, 3, 2.5]}
obstacles:
  - cylinder: {center: [4.270, -1.284, 1.5], radius: 0.179, height: 4}
  - cylinder: {center: [5.760, 1.685, 1.5], radius: 0.231, height: 4}
  - cylinder: {center: [6.748, -2.282, 1.5], radius: 0.152, height: 4}
  - cylinder: {center: [3.675, 1.696, 1.5], radius: 0.117, height: 4}
  - cylinder: {center: [2.071, -2.660, 1.5], radius: 0.115, height: 4}
  - cylinder: {center: [7.556, 2.252, 1.5], radius: 0.132, height: 4}
  - cylinder: {center: [9.299, -2.784, 1.5], radius: 0.216, height: 4}
  - cylinder: {center: [8.387, -0.502, 1.5], radius: 0.151, height: 4}
  - cylinder: {center: [3.829, -2.910, 1.5], radius: 0.129, height: 4}
  - cylinder: {center: [9.070, 2.430, 1.5], radius: 0.164, height: 4}
  - cylinder: {center: [8.315, -1.817, 1.5], radius: 0.181, height: 4}
  - cylinder: {center: [5.956, -0.877, 1.5], radius: 0.234, height: 4}
  - cylinder: {center: [2.855, 0.220, 1.5], radius: 0.168, height: 4}
  - cylinder: {center: [3.482, 2.839, 1.5], radius: 0.135, height: 4}
  - cylinder: {center: [2.739, -1.275, 1.5], radius: 0.122, height: 4}
  - cylinder: {center: [9.098, 1.110, 1.5], radius: 0.230, height: 4}
  - cylinder: {center: [4.501, 0.012, 1.5], radius: 0.165, height: 4}
  - cylinder: {center: [5.072, -2.342, 1.5], radius: 0.156, height: 4}
  - cylinder: {center: [7.458, 0.229, 1.5], radius: 0.134, height: 4}
  - cylinder: {center: [4.779, 2.966, 1.5], radius: 0.197, height: 4}
  - cylinder: {center: [6.604, 2.740, 1.5], radius: 0.122, height: 4}
  - cylinder: {center: [9.312, -1.280, 1.5], radius: 0.130, height: 4}
  - cylinder: {center: [6.074, 0.492, 1.5], radius: 0.148, height: 4}
  - cylinder: {center: [2.299, 1.907, 1.5], radius: 0.106, height: 4}
body: {type: ellipsoid, radius: 0.3, half_height: 0.1}
limits: {velocity: 8, acceleration: 10, jerk: 50, norm: inf}
start: {position: [0.5, 0, 1.5]}
goal: {position: [11.5, 0, 1.5], tolerance: 0.5}
planner: {name: LatticePlanner, order: 3, tau: 0.25, u_max: 40, u_samples: 1, rho: 200, epsilon: 5,
          anytime: false, time_limit: 30}
