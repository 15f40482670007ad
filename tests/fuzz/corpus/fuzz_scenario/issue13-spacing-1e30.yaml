sensors: {spacing_m: 1e30, depths_m: [10, 10]}
