# The thesis quadcopter: DJI F450 frame, A2212 1000 kV motors, 10-inch props,
# 3S 3000 mAh LiPo (thesis Table 4.1, §5.1). Every number carries its unit and source.
name: thesis_f450
description: DJI F450-class quad of the thesis (1.54 kg, "+" layout, 10-inch props)
layout: plus
airframe:
  mass: {value: 1.54, unit: kg, source: "thesis Table 4.1 (take-off mass)"}
  arm_length: {value: 0.225, unit: m, source: "thesis Table 4.1"}
  inertia:
    value: [1.745e-2, 1.745e-2, 3.175e-2]
    unit: kg*m^2
    source: "flyeval.com DJI-450 parameter set, as used in ArduPilot's MATLAB SITL example"
  thrust_coefficient:
    value: 1.354e-5
    unit: N/(rad/s)^2
    source: "thesis: 7.7 N per rotor at 7200 RPM; APC 10x4.5MR data gives 1.38e-5"
  torque_to_thrust_ratio: {value: 0.015, unit: m, source: "APC 10x4.5MR performance data (0.0150)"}
  max_rotor_speed: {value: 7200, unit: rpm, source: "thesis Table 4.1"}
  min_rotor_speed: {value: 1000, unit: rpm, source: "typical armed idle of an A2212 on a 30 A ESC (estimate)"}
  motor_time_constant: {value: 0.0136, unit: s, source: "flyeval.com DJI-450 parameter set (ArduPilot MATLAB SITL example)"}
  rotor_radius: {value: 5, unit: in, source: "10-inch propeller (thesis §5.1, Table 4.1)"}
  body_drag_area:
    value: [0.03, 0.03, 0.06]
    unit: m^2
    source: "estimate: Cd ~1 on the frame and battery frontal area (~0.03 m^2) and top area (~0.06 m^2)"
  rotor_drag_coefficient:
    value: 1.9e-4
    unit: N/(m/s)/(rad/s)
    source: "estimate: about 0.4 N per m/s of in-plane airspeed for the whole vehicle at hover speed"
  collision_radius: {value: 0.352, unit: m, source: "arm length + rotor radius"}
  collision_height: {value: 0.10, unit: m, source: "F450 frame with battery (estimate)"}
battery:
  cells: {value: 3, unit: "1", source: "thesis §5.1, Table 4.1: 3-cell LiPo (Turnigy Graphene 3000 mAh 15C)"}
  capacity: {value: 3000, unit: mAh, source: "thesis §5.1, Table 4.1"}
  cell_internal_resistance:
    value: 10
    unit: mohm
    source: "estimate: hobby IR-meter readings of 3000 mAh 15-25C LiPo cells are 6-15 mohm; contacts and wiring included"
  nominal_cell_voltage: {value: 3.7, unit: V, source: "LiPo nominal cell voltage (3S 3000 mAh = 33.3 Wh)"}
  ocv_soc:
    value: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    unit: "1"
    source: "breakpoints of the OCV table below"
  ocv_cell_voltage:
    value: [3.27, 3.69, 3.73, 3.77, 3.80, 3.84, 3.87, 3.95, 4.02, 4.11, 4.20]
    unit: V
    source: "typical resting LiPo cell voltage vs state of charge (RC-hobby LiPo voltage charts); approximate, not measured on this pack"
  usable_fraction: {value: 0.8, unit: "1", source: "common LiPo practice: land with 20 % left (issue #4)"}
  cutoff_cell_voltage: {value: 3.0, unit: V, source: "LiPo manufacturers' minimum discharge voltage under load, 3.0 V per cell"}
powertrain:
  figure_of_merit:
    value: 0.64
    unit: "1"
    source: >-
      UIUC propeller database, APC 10x4.7SF: static FM about 0.60 measured; its torque/thrust ratio 0.0164 m gives
      FM = sqrt(k_F / (2 rho A)) / (k_M / k_F) = 0.64 at any thrust; the airframe's 0.015 m (APC 10x4.5MR) would give 0.70
  motor_efficiency: {value: 0.80, unit: "1", source: "A2212 1000 kV vendor-style tables: about 80 % near hover current (clones vary by about 15 %)"}
  esc_efficiency: {value: 0.93, unit: "1", source: "typical 30 A hobby ESC at part throttle"}
  avionics_power:
    value: 3.0
    unit: W
    source: "estimate: STM32F103, MPU6050, HMC5883L, MS5611, NEO-M8 GPS, FS-iA6B receiver, APC220 radio and a 5 V BEC (about 1.5 W) plus the on-board data/4G unit of thesis §1"
  motor_kv: {value: 1000, unit: rpm/V, source: "thesis §5.1, Table 4.1: A2212 1000 kV"}
  motor_winding_resistance: {value: 0.12, unit: ohm, source: "A2212 1000 kV vendor-style tables give 0.10-0.15 ohm; mid value"}
  motor_no_load_current: {value: 0.5, unit: A, source: "A2212 1000 kV vendor tables: 0.5 A at 10 V"}
