sensors: {spacing_m: 15, depths_m: [10, 10]}
---
sensors: {spacing_m: 1, depths_m: [1]}
