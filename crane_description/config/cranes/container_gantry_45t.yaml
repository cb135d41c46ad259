# Al-Fares et al., "Electro-mechanical modelling and load sway control of gantry cranes",
# Table 1. Axis mapping to this project's frame: [alfares]'s gantry travel u -> bridge (y), trolley v -> trolley (x),
# rope l -> hoist. [alfares]'s motor data ("in [19]") is missing: every motor below is an ASSUMED class, see `assumed`.
name: container_gantry_45t
source: "Al-Fares et al. [alfares], Table 1 and Sec. 2-4"
description: "45 t container gantry crane: 1000 t gantry, 10 t trolley, 20 m rope, induction-motor drives on three axes"
gravity: 9.81
trolley:                    # [alfares]'s v
  name: trolley
  mass: 10000.0             # m2 [PAPER]
  drive:
    kind: induction_motor
    motor:
      motor_class: "2 x 30 kW, 400 V, 50 Hz, 4-pole IE3 crane-duty squirrel cage (e.g. IEC 200L frame)"
      count: 2
      rated_power: 30000.0
      rated_voltage: 400.0
      rated_frequency: 50.0
      pole_pairs: 2
      rated_speed: 1475.0
      stator_resistance: 0.10
      rotor_resistance: 0.076   # was 0.08: gave 186 N m (-4 %) at rated slip; 0.076 gives the rated 194 N m
      stator_leakage_inductance: 0.0015
      rotor_leakage_inductance: 0.0015
      magnetizing_inductance: 0.050
      rotor_inertia: 0.30
      gear_ratio: 31.0
      wheel_radius: 0.30
  limits:
    position_min: -10.0
    position_max: 50.0
    max_velocity: 1.6
    max_acceleration: 0.3
    max_force: 40000.0
bridge:                     # [alfares]'s u (gantry travel)
  name: bridge
  mass: 1000000.0           # m1 [PAPER]
  drive:
    kind: induction_motor
    motor:
      motor_class: "16 x 75 kW, 400 V, 50 Hz, 4-pole IE3 crane-duty squirrel cage (e.g. IEC 280S frame)"
      count: 16
      rated_power: 75000.0
      rated_voltage: 400.0
      rated_frequency: 50.0
      pole_pairs: 2
      rated_speed: 1480.0
      stator_resistance: 0.035
      rotor_resistance: 0.0245  # was 0.030: gave 404 N m (-17 %) at rated slip; 0.0245 gives the rated 484 N m
      stator_leakage_inductance: 0.0006
      rotor_leakage_inductance: 0.0006
      magnetizing_inductance: 0.020
      rotor_inertia: 1.2
      gear_ratio: 20.7
      wheel_radius: 0.40
  limits:
    position_min: -10.0
    position_max: 300.0
    max_velocity: 3.2
    max_acceleration: 0.35
    max_force: 420000.0
hoist:                      # [alfares]'s l
  name: hoist
  mass: 0.0
  drive:
    kind: induction_motor
    motor:
      motor_class: "2 x 250 kW, 400 V, 50 Hz, 4-pole hoist-duty squirrel cage (e.g. IEC 355 frame)"
      count: 2
      rated_power: 250000.0
      rated_voltage: 400.0
      rated_frequency: 50.0
      pole_pairs: 2
      rated_speed: 1485.0
      stator_resistance: 0.010
      rotor_resistance: 0.0056  # was 0.009: gave 1035 N m (-36 %) at rated slip; 0.0056 gives the rated 1608 N m
      stator_leakage_inductance: 0.0002
      rotor_leakage_inductance: 0.0002
      magnetizing_inductance: 0.008
      rotor_inertia: 4.0
      gear_ratio: 93.0
      wheel_radius: 0.60
  limits:
    position_min: 3.0
    position_max: 35.0
    max_velocity: 1.0
    max_acceleration: 0.5
    max_force: 900000.0
rope: {length: 20.0, min_length: 3.0, max_length: 35.0, twist_stiffness: 150.0}  # l, Q [PAPER]
payload: {mass: 45000.0, inertia_axial: 40000.0, inertia_transverse: 50000.0}    # M, I_a, I_t [PAPER]
imu: {frame_id: hook_imu, offset: [0.0, 0.0, 0.5], rate: 100.0, sensor_class: "Analog Devices ADIS16470"}
assumed:
  trolley.drive.motor: "[alfares]'s motor data is missing; a 2 x 30 kW crane-duty motor class gives ~40 kN at the rail, enough for the 0.15 m/s^2 plan on 55 t"
  bridge.drive.motor: "[alfares]'s motor data is missing; 16 x 75 kW (typical of 1000 t gantries) gives ~400 kN for 0.3 m/s^2 on 1055 t"
  hoist.drive.motor: "[alfares]'s motor data is missing; 2 x 250 kW lifts 45 t at 1 m/s"
  trolley.limits: "not printed; the [alfares] plan reaches 1.5 m/s and 0.15 m/s^2"
  bridge.limits: "not printed; the [alfares] plan reaches 3 m/s and 0.3 m/s^2"
  hoist.limits: "not printed; typical container-crane hoist"
  rope.min_length: "not printed"
  rope.max_length: "not printed"
  imu: "the paper has no IMU; an industrial ADIS16470 class in the spreader/hook block assumed"
