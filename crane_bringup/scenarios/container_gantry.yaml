# [alfares] 45 t container gantry: a 20 m trolley move while hoisting from 20 m to 12 m, induction-motor drives.
# 40 ms control period: industrial anti-sway drives run 40 ms cycles, and the 9 s pendulum period needs no more.
name: container_gantry
description: "container_gantry_45t, 20 m travel while hoisting 20 m -> 12 m"
crane: container_gantry_45t
control_period: 0.04
seed: 0
moves:
  - {distance: 20.0, hoist_to: 12.0}
runs:
  - {method: trapezoid}
  - {method: zvd}
  - {method: time_optimal}
