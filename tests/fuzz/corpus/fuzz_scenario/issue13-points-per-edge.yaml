sensors: {spacing_m: 15, depths_m: [10, 10]}
voronoi: {points_per_edge: 10000}
