trajectory_length: 1e300
