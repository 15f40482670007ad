# The small network of the distributed tests (tests/system/*.sh, tests/interop/cyclone.sh): five
# sensors, 10 % loss, every algorithm in seconds.
seed: 3
sensors: {spacing_m: 15, depths_m: [10, 12, 10, 14, 10]}
robot_waypoints: {per_gap: 1, depths_m: 10}
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 90, z_m: 10}}
adaptive: {min_iterations: 5, max_iterations: 30}
channel: {range_m: 40, loss: {model: fixed, probability: 0.1}}
