# Flight limits, Return-To-Home, failsafe, detectors and uplink packet period of the firmware.
name: default
description: thesis loop rate and RTH climb; other limits from PX4/ArduPilot defaults or stated estimates
settings:
  dt: {value: 4, unit: ms, source: "thesis §6.2, Algorithm 4: 4 ms control step (250 Hz)"}
  max_tilt: {value: 30, unit: deg, source: "estimate: keeps the thesis small-angle law (phi_c = a/g) within ~5 % of tan"}
  max_horizontal_speed: {value: 5, unit: m/s, source: "PX4 MPC_XY_CRUISE default"}
  max_vertical_speed: {value: 1.5, unit: m/s, source: "PX4 MPC_Z_VEL_MAX_DN default"}
  max_acceleration: {value: 2, unit: m/s^2, source: "thesis §7.2 scenario (r''_max = 2 m/s^2)"}
  max_yaw_rate: {value: 45, unit: deg/s, source: "PX4 MPC_YAWRAUTO_MAX default"}
  rth_climb_height: {value: 20, unit: m, source: "thesis §5.3.2: RTH climbs to +20 m above take-off altitude"}
  rth_speed: {value: 5, unit: m/s, source: "same as max_horizontal_speed (PX4 RTL uses the cruise speed)"}
  land_start_height: {value: 2, unit: m, source: "estimate: final slow descent from 2 m"}
  land_speed: {value: 0.5, unit: m/s, source: "ArduPilot LAND_SPEED default (50 cm/s)"}
  failsafe_timeout: {value: 5, unit: s, source: "ArduPilot FS_GCS_TIMEOUT default"}
  landed_speed: {value: 0.3, unit: m/s, source: "estimate: well below land_speed"}
  landed_thrust_ratio: {value: 0.8, unit: "1", source: "estimate: 80 % of hover thrust cannot be sustained in flight"}
  landed_time: {value: 0.5, unit: s, source: "estimate: PX4 LNDMC_TRIG_TIME is 1 s; halved for the sim's clean signals"}
  crash_tilt: {value: 60, unit: deg, source: "PX4 FD_FAIL_R / FD_FAIL_P default"}
  crash_time: {value: 0.3, unit: s, source: "PX4 FD_FAIL_R_TTRI default"}
  arm_max_tilt: {value: 30, unit: deg, source: "estimate: refuse arming when clearly not upright"}
  packet_period: {value: 40, unit: ms, source: "thesis §6.2, Algorithm 4: trajectory reference updated every 40 ms; the envs set their agent step"}
