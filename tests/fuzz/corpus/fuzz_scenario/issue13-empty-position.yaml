sensors: {positions: [{}]}
