resolution: 0.02
