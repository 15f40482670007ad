# Thesis §5.10 (Table 5.13): 10 sensors laid out by Algorithm 1 from 10 m, then VORONOI, TANBUG
# (r_S = r_R = 5) and ADAPTIVE (hops 1, α 0.1, k 2000) with V = 1, 2, 3; VORONOI and TANBUG
# sense at the x of ADAPTIVE's waypoints. Run: aquapath-sim run THIS --algorithm all
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors:
  spacing_m: 15
  depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]
robot_waypoints: {per_gap: 3, depths_m: 10}
algorithm: all
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300}
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
robot:
  start: {x_m: 0, z_m: 10}
  end: {x_m: 165, z_m: 10}
comparison:
  per_gap: [1, 2, 3]
