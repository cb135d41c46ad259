# Hoang et al. 2014, Sec. 6 experiment rig: l = 0.6 m, x_d = 0.5 m, v_max = 0.2 m/s.
name: hoang_lab_experiment
source: "Hoang, Lee, Kim et al., JMST 28(7) 2014 [hoang2014], Sec. 6 experiment"
description: "[hoang2014]'s experimental rig: same trolley and payload as the simulations, 0.6 m rope, 0.2 m/s"
gravity: 9.81
trolley:
  name: trolley
  mass: 2.0                 # m_t [PAPER]
  friction: {viscous: 10.0} # f11 [PAPER]
  drive: {kind: force}
  limits:
    position_min: -0.1
    position_max: 1.0
    max_velocity: 0.2       # [PAPER]
    max_acceleration: 1.0
    max_force: 30.0
rope: {length: 0.6, min_length: 0.2, max_length: 1.2}   # [PAPER]
payload: {mass: 0.85}       # [PAPER]
imu: {frame_id: hook_imu, offset: [0.0, 0.0, 0.02], rate: 200.0, sensor_class: "Bosch BMI088"}
assumed:
  trolley.limits.position_min: "rig rail not printed; 0.5 m goal fits"
  trolley.limits.position_max: "rig rail not printed; 0.5 m goal fits"
  trolley.limits.max_acceleration: "not printed"
  trolley.limits.max_force: "not printed"
  rope.min_length: "not printed"
  rope.max_length: "not printed"
  imu: "the paper has no IMU; BMI088 class assumed as for hoang_lab"
