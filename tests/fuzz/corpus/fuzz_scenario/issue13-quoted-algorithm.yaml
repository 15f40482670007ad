algorithm: "voronoi"
sensors: {spacing_m: 15, depths_m: [10, 10, 10]}
