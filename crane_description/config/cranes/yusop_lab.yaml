# Yusop, "Input shaping for vibration-free positioning of flexible systems", M.Eng. thesis 2006,
# Ch. 4-5: laboratory overhead crane with hoisting, eqs 4.8-4.10; M = 1 kg, m = 0.8 kg, l = 0.305 m.
name: yusop_lab
source: "Yusop, M.Eng. thesis 2006 [yusop2006], Sec. 4.3 and 5.4"
description: "Small laboratory crane of [yusop2006]: 1 kg trolley, 0.8 kg payload, 0.305 m rope, with hoisting"
gravity: 9.81
trolley:
  name: trolley
  mass: 1.0                 # M [PAPER]
  drive: {kind: force}
  limits:
    position_min: -0.2
    position_max: 1.5
    max_velocity: 1.0
    max_acceleration: 2.5
    max_force: 5.0
hoist:
  name: hoist
  mass: 0.0                 # [yusop2006] eq 4.10 has no drum inertia
  drive: {kind: force}
  limits:
    position_min: 0.1
    position_max: 0.6
    max_velocity: 0.2
    max_acceleration: 1.0
    max_force: 20.0
rope: {length: 0.305, min_length: 0.1, max_length: 0.6}   # l [PAPER]
payload: {mass: 0.8}        # m [PAPER]
imu: {frame_id: hook_imu, offset: [0.0, 0.0, 0.02], rate: 200.0, sensor_class: "Bosch BMI088"}
assumed:
  trolley.limits.position_min: "rail not printed"
  trolley.limits.position_max: "rail not printed"
  trolley.limits.max_velocity: "not printed; [yusop2006]'s profiles peak near 1.18 X_E alpha (< 1 m/s for its moves)"
  trolley.limits.max_acceleration: "not printed; the +-1.8 N bang-bang gives 1.8 m/s^2 on the 1 kg trolley"
  trolley.limits.max_force: "not printed; above the 1.8 N bang-bang baseline"
  hoist.limits.max_velocity: "not printed; 'slow hoisting' (Sec. 5.4)"
  hoist.limits.max_acceleration: "not printed"
  hoist.limits.max_force: "not printed; holds 0.8 kg with margin"
  hoist.limits.position_min: "equals the rope range"
  hoist.limits.position_max: "equals the rope range"
  rope.min_length: "not printed"
  rope.max_length: "not printed"
  imu: "the thesis has no IMU; BMI088 class assumed"
