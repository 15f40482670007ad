sensors: {spacing_m: 15, depths_m: [10, 10]}
covariance: {sigma_s: 1e-300}
