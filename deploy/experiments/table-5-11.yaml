# Thesis §5.9.9, Table 5.11: hops 1-4 for α = 0.01, 0.10, 0.50.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 3, depths_m: 10}
algorithm: adaptive
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300}
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
