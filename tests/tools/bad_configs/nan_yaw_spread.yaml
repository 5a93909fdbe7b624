peacock:
  yaw_spread: .nan
