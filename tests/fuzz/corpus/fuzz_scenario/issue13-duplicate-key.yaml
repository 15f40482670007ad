sensors: {spacing_m: 15, depths_m: [10, 10]}
robot_waypoints: {per_gap: 1, depths_m: 10}
sensors: {spacing_m: 10, depths_m: [5]}
