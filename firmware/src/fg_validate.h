/* fg_validate.h - checks on everything that enters the firmware. */
#ifndef FG_VALIDATE_H
#define FG_VALIDATE_H

#include "fg_state.h"
#include "fg_types.h"

/* The first fg_param_field that is non-finite or out of its range, or FG_PARAM_NONE.
 * Ranges: dt, mass, gravity, inertia, k_F, max speeds, gains' proportional terms,
 * limits and times > 0; derivative gains >= 0; 0 <= min_rotor_speed < max_rotor_speed;
 * max_tilt, crash_tilt, arm_max_tilt in (0, pi/2]; land_start_height in [0, rth_climb_height];
 * landed_thrust_ratio in (0, 1]; packet_period in [0, failsafe_timeout]. thrust_to_wrench is
 * checked by the mixer (invertible). */
fg_param_field fg_validate_params(const fg_params *params);

/* 1 if the vehicle state is finite and within the FG_INPUT_* bounds. Once the quaternion's components
 * pass their bound, *quaternion_norm is set to its Euclidean norm: fg_step normalises with the value
 * checked here rather than taking the same root twice. */
int fg_validate_vehicle_state(const fg_vehicle_state *state, double *quaternion_norm);

/* 1 if every command field is finite and within the FG_INPUT_* bounds and mode/arm are known. */
int fg_validate_command(const fg_command *command);

/* 1 if a mission item is one fg_mission_upload accepts: position and yaw finite and within the
 * FG_INPUT_* bounds, speed in (0, params.max_horizontal_speed]. */
int fg_validate_waypoint(const fg_waypoint *waypoint, const fg_params *params);

/* 1 if a mission's acceptance radius is in (0, FG_INPUT_MAX_ABS_POSITION_M] m. */
int fg_validate_acceptance_radius(double acceptance_radius);

/* The first fg_state_field of *state that no flight of an instance with these params can produce
 * (checked before fg_set_state restores it), or FG_STATE_NONE:
 *  - abi_version is FG_ABI_VERSION; mode, output and RTH phases, command mode/arm are known values;
 *  - flags (armed, failsafe, has_sequence, landed, crashed, mission complete) are 0 or 1, reserved
 *    fields 0, status only known bits;
 *  - mission: count in [0, FG_MISSION_CAPACITY], index in [0, count) (0 with no mission), complete
 *    only on the last waypoint, the first count waypoints and the radius as fg_mission_upload takes
 *    them (radius 0 with no mission); slots from count on are never read and not checked;
 *  - path: direction a unit vector or zero, 0 <= distance <= length, speeds >= 0;
 *  - the active command passes fg_validate_command; home within the vehicle-state position bound;
 *    yaws and Euler angles within FG_INPUT_MAX_ABS_ANGLE_RAD; last output rotor speeds in
 *    [0, max_rotor_speed], mission index within the capacity;
 *  - every other double finite and, where arithmetic reads it, within FG_STATE_MAX_ABS.
 * Counters (tick, ticks since the last packet, packet sequences, detector ticks) may hold any value. */
fg_state_field fg_validate_state(const fg_state *state, const fg_params *params);

#endif /* FG_VALIDATE_H */
