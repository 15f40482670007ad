# This project's extension (issue 9), not a thesis experiment: ADAPTIVE in network mode as the
# network grows (the experiment sets sensors.count; the depth list follows it), on the token
# sweep (sequential) and on the parallel schedule, both with packed frames. As bench/schedules.sh:
# sensors 15 m apart, V = 1, α 0.1, k 2000, hops 1, the thesis' modem (300 b/s, 8-byte overhead,
# 40 m range, no loss); the robot's route runs the length of the column.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors: {spacing_m: 15, depths_m: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10]}
robot_waypoints: {per_gap: 1, depths_m: 10}
algorithm: adaptive
adaptive: {alpha: 0.1, k: 2000, hops: 1, min_iterations: 20, patience: 5, max_iterations: 300, schedule: sequential}
channel: {bit_rate_bps: 300, frame_overhead_bytes: 8, sound_speed_mps: 1500, range_m: 40, codec: packed}
