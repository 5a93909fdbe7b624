peacock:
  yaw_samples: 7.5
