# Thesis §5.7 layout 1 (Table 5.1): 10 sensors zigzagging between the surface and the bottom.
seed: 1
water_column: {depth_m: 30, grid_m: 1}
covariance: {sigma_s: 5, sigma_d: 4}
sensors:
  spacing_m: 15
  depths_m: [0, 30, 0, 30, 0, 30, 0, 30, 0, 30]
robot_waypoints: {per_gap: 0}
algorithm: voronoi
robot: {start: {x_m: 0, z_m: 10}, end: {x_m: 165, z_m: 10}}
