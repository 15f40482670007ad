# Thesis §5.5.1, Fig. 5.1: two sensors 15 m apart, 0-3 sensors added between them (as waypoints of the layout).
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors: {spacing_m: 15, depths_m: [15, 15]}
robot_waypoints: {per_gap: 0, depths_m: 15}
algorithm: adaptive
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300}
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
