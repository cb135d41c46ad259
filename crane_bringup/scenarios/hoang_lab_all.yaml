# Every planning method on the [hoang2014] lab crane, rope as designed and 20 % longer (the demo's full version).
name: hoang_lab_all
description: "every method on hoang_lab, rope as designed and 20 % longer"
crane: hoang_lab
control_period: 0.02
seed: 0
moves:
  - {distance: 2.0}
rope_length_factors: [1.0, 1.2]
runs:
  - {method: trapezoid}
  - {method: staircase}
  - {method: zv}
  - {method: zvd}
  - {method: zvdd}
  - {method: mzv}
  - {method: ei}
  - {method: ei2}
  - {method: ei3}
  - {method: notch}
  - {method: inverse_dynamics}
  - {method: bang_bang}
  - {method: time_optimal}
  - {method: staircase, controller: smc, label: staircase+smc}     # [hoang2014] eq. 29/30 tracking
