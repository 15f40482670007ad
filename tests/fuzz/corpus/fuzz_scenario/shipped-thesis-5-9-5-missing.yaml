# Thesis §5.9.5 (Table 5.8): sensors 4 (x = 60) and 9 (x = 135) missing, k = 4000.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors:
  spacing_m: 15
  depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]
  missing: [4, 9]
robot_waypoints: {per_gap: 3, depths_m: 10}
adaptive: {alpha: 0.1, k: 4000, hops: 1, max_iterations: 100}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
