? [a, b] : 1
sensors: {spacing_m: 15, depths_m: [10, 10]}
