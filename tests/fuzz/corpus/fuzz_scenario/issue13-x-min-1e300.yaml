sensors: {spacing_m: 15, depths_m: [10, 10]}
water_column: {x_min_m: -1e300}
