# Thesis §5.9.6 (Fig. 5.41): the top right quadrant is a region of interest (σd halved).
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance:
  sigma_s: 10
  sigma_d: 4
  regions:
    - {x_min_m: 82.5, x_max_m: 165, z_min_m: 0, z_max_m: 15, sigma_s: 5, sigma_d: 2}
sensors:
  spacing_m: 15
  depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]
robot_waypoints: {per_gap: 1, depths_m: 10}
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 40, max_iterations: 40}
