# A scripted operator session on the [hoang2014] lab crane (issue 17 item 5): the issue's example rows — a
# full-speed step of the trolley stick for 5 s, release; then a reversal at 30 % with microspeed (10 % of the
# rated speed) for 3 s, release — delivered by controller_node in lockstep (operator_script), so the result does
# not depend on machine load. Compared per release (compare): residual sway over the 3 periods after the stop,
# overtravel beyond where the unshaped ramp stops, the lag of the shaped speed, the final distance from the
# release point, and whether the load is at rest within ±10 mm of the stop point within one period.
# The unshaped ramp is the baseline; ZVD and the reduced-overtravel UM-ZVD open loop; ZVD with the sway feedback
# of the hook IMU (pendulum EKF), also with the rope 20 % longer than the description says (rope_id: the estimator
# identifies the rope from the hook IMU and the lqr is redesigned on it) and with a gust.
# The release at 6 s is followed by the next stick step at 12 s: its residual window spans the ~1.5 periods
# between the stop and that step (operator_metrics: fewer than 3 periods when the axis is commanded sooner).
name: operator_hoang
description: "operator session on hoang_lab (issue 17 example rows): unshaped vs ZVD vs ZVD + sway feedback"
crane: hoang_lab
control_period: 0.02     # s: the lab rig's 20 ms cycle
seed: 0
operator:
  - {t: 1.0, trolley: 1.0}
  - {t: 6.0, trolley: 0.0}
  - {t: 12.0, trolley: -0.3, microspeed: true}
  - {t: 15.0, trolley: 0.0}
bounds: {residual_sway_deg: 0.3, at_rest: true}   # the issue's goals (reported for open-loop runs)
runs:
  - {manual_shaper: none, label: unshaped}
  - {manual_shaper: zvd}
  - {manual_shaper: umzvd}    # the reduced-overtravel (unity-magnitude) ZVD: shorter, so less overtravel
  - {manual_shaper: zvd, controller: partial_state}
  - {manual_shaper: zvd, controller: lqr, rope_length_factors: [1.0, 1.2],    # and the rope 20 % longer, with the
     rope_id: true}                                                           #   rope identified from the hook IMU
  - {manual_shaper: zvd, controller: lqr, label: zvd+lqr+gust,               # a 1 s, 0.4 N gust on the load
     disturbances: {wind_gusts: [[3.0, 1.0, 0.4, 0.0, 0.0]]}}                 #   during the full-speed travel
sensors: {imu_noise: true}
