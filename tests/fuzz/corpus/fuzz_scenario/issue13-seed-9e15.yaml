seed: 9000000000000001
sensors: {spacing_m: 15, depths_m: [10, 10]}
