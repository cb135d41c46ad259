# The full set: every method on hoang_lab (two rope lengths), the container gantry hoisting during travel and
# the industrial double-pendulum crane with IMU feedback.
name: full
description: "every method on hoang_lab + container_gantry_45t (hoisting) + industrial_overhead_5t (IMU feedback)"
include: [hoang_lab_all, container_gantry, industrial_overhead]
