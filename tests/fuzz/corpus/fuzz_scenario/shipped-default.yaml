# The thesis' default network (§5.4, Table 5.7): 10 sensors 15 m apart at 10 m, V = 3 robot
# waypoints per gap at 10 m, ADAPTIVE_PATH with α 0.1, k 2000, hops 1.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors:
  spacing_m: 15
  depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]
robot_waypoints: {per_gap: 3, depths_m: 10}
algorithm: adaptive
adaptive:
  alpha: 0.1
  k: 2000
  hops: 1
  max_step_m: 2
  min_iterations: 20
  patience: 5
  tolerance: 1.0e-5
  max_iterations: 300
  schedule: sequential
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
robot:
  speed_mps: 1.0
  start: {x_m: 0, z_m: 10}
  end: {x_m: 165, z_m: 10}
# The thesis' acoustic modem (§3.2): 300 b/s FSK; with this section `run` defaults to --mode network.
channel:
  bit_rate_bps: 300
  frame_overhead_bytes: 8
  sound_speed_mps: 1500
  range_m: 40
  loss: {model: none, probability: 0.0}
