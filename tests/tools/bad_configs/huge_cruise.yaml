cruise_after_step: 1e300
