sensors: {spacing_m: 15, depths_m: [10, 10]}
channel: {loss: {model: snr}, carrier_khz: 1.3e154}
