# Thesis §5.7, Table 5.1: VORONOI_PATH on four layouts of 10 sensors (rows set the depths).
# Route from the first to the last sensor's x at mid-depth (DESIGN.md erratum 12).
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors: {spacing_m: 15, depths_m: [0, 30, 0, 30, 0, 30, 0, 30, 0, 30]}
robot_waypoints: {per_gap: 0, depths_m: 10}
algorithm: voronoi
adaptive: {alpha: 0.1, k: 4000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300}
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
robot: {start: {x_m: 15, z_m: 15}, end: {x_m: 150, z_m: 15}}
