# Kress & Noakes, "Recent simulation conclusions for damped-oscillation control of cranes":
# Sec. 5 model M = 1000 kg, m = 10 kg, L = 10 m, g = 10 m/s^2 (the paper rounds g); variant: the ORNL experiment.
name: ornl_overhead
source: "Kress & Noakes [kress], Sec. 3-5 and the ORNL experiment"
description: "[kress]'s simulation crane: 1000 kg trolley, 10 kg payload, 10 m rope; stick-slip friction studies"
gravity: 10.0               # [PAPER] uses g = 10
trolley:
  name: trolley
  mass: 1000.0              # M [PAPER]
  drive: {kind: velocity, time_constant: 0.0, speed_steps: 0}
  limits:
    position_min: -5.0
    position_max: 100.0
    max_velocity: 1.0       # the 1 m/s velocity step of Study 3 [PAPER]
    max_acceleration: 1.0
    max_force: 20000.0
rope: {length: 10.0, min_length: 2.0, max_length: 40.0}   # L [PAPER]
payload: {mass: 10.0}       # m [PAPER]
imu: {frame_id: hook_imu, offset: [0.0, 0.0, 0.05], rate: 100.0, sensor_class: "Analog Devices ADIS16470"}
assumed:
  trolley.limits.position_min: "not printed"
  trolley.limits.position_max: "not printed"
  trolley.limits.max_acceleration: "not printed"
  trolley.limits.max_force: "not printed; 2 x M a_max"
  rope.min_length: "not printed"
  rope.max_length: "covers the x4 length-change experiment (14 m to 56 m would exceed; 40 m chosen)"
  imu: "the paper has no IMU; an industrial ADIS16470 class is assumed"
variants:
  experiment_14m:
    description: "ORNL experiment: about 14 m rope, 0.135 Hz, about 1 m/s ([kress] Sec. 6)"
    rope: {length: 14.0}
