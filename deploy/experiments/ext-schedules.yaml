# This project's extension (issue 9), not a thesis experiment: the default network (10 sensors,
# deploy/scenarios/default.yaml) running ADAPTIVE in network mode, on the thesis' token sweep
# (sequential) and on the parallel schedule, with CDR and with packed frames. The experiment
# varies adaptive.schedule and channel.codec and draws the sensors' depths at random.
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
  heartbeat_rounds: 5
tanbug: {r_s_m: 5, r_r_m: 5, interval_m: 1, n_sense: 9}
robot:
  speed_mps: 1.0
  start: {x_m: 0, z_m: 10}
  end: {x_m: 165, z_m: 10}
channel:
  bit_rate_bps: 300
  frame_overhead_bytes: 8
  sound_speed_mps: 1500
  range_m: 40
  loss: {model: none, probability: 0.0}
  codec: cdr
