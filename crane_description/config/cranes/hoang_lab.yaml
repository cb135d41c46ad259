# Hoang et al., "Trajectory planning for overhead crane by trolley acceleration shaping", J. Mech. Sci. Technol.
# 28(7) 2014, Sec. 5 simulation crane: eqs (1)-(2), Table 1.
name: hoang_lab
source: "Hoang, Lee, Kim et al., JMST 28(7) 2014 [hoang2014], Sec. 5 simulation"
description: "Laboratory 2-D overhead crane of [hoang2014]'s simulations: 2 kg trolley, 0.85 kg payload, 1.2 m rope, force input"
gravity: 9.81
trolley:
  name: trolley
  mass: 2.0                 # m_t [PAPER]
  friction: {viscous: 10.0} # f11 [PAPER] N s/m
  drive: {kind: force}
  limits:
    position_min: -0.5
    position_max: 5.0
    max_velocity: 0.5       # v_max [PAPER]
    max_acceleration: 1.0
    max_force: 30.0
rope: {length: 1.2, min_length: 0.3, max_length: 1.5}   # l [PAPER]
payload: {mass: 0.85}       # m_p [PAPER]
imu: {frame_id: hook_imu, offset: [0.0, 0.0, 0.02], rate: 200.0, sensor_class: "Bosch BMI088"}
assumed:
  trolley.limits.position_min: "paper gives only the 4 m goal; rail assumed from -0.5 to 5 m"
  trolley.limits.position_max: "paper gives only the 4 m goal p_d"
  trolley.limits.max_acceleration: "not printed; Table 1 designs peak at 0.264 m/s^2, 1 m/s^2 leaves margin"
  trolley.limits.max_force: "not printed; SMC needs about (m_t+m_p) a + f11 v <= 8 N on Table 1 moves"
  rope.min_length: "not printed; lab rig hoist range assumed"
  rope.max_length: "not printed; lab rig hoist range assumed"
  imu: "the paper has no IMU; a small BMI088 breakout glued 2 cm above the hook point is assumed"
