v_max: 1.0
yaw_rate_max: 0.8
v_max: 2.0
