# Table 5.7 as a claim over random layouts: ADAPTIVE_PATH for R = 5, 7, 10 sensors.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
algorithm: adaptive
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 10, patience: 5, max_iterations: 300}
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
