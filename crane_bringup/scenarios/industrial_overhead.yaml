# [imu2020] 5 t overhead crane with hook block and load (double pendulum): open loop shaping vs the partial
# state feedback from the hook IMU (estimator in the loop). 40 ms control period as in industrial drives.
name: industrial_overhead
description: "industrial_overhead_5t (double pendulum): shaping and IMU partial-state feedback"
crane: industrial_overhead_5t
control_period: 0.04
seed: 0
moves:
  - {distance: 4.0}
runs:
  - {method: trapezoid}
  - {method: zvd}
  - {method: trapezoid, controller: partial_state, estimator: pendulum, label: trapezoid+partial_state}
  - {method: zvd, controller: partial_state, estimator: pendulum, label: zvd+partial_state}
