/*
 * fg_modes.h - what each flight mode asks of the controller (see fg_mode in
 * fg_types.h for the command fields each mode reads).
 *
 * POSITION_HOLD and VELOCITY latch the vehicle's position and yaw on entry;
 * VELOCITY then integrates the commanded velocity (clipped to
 * max_horizontal_speed / max_vertical_speed) and yaw rate (clipped to
 * max_yaw_rate) into a moving position reference, so the position loop
 * removes drift. TRAJECTORY tracks the planner's full reference: the active
 * packet extrapolated with its own velocity and acceleration (and yaw rate
 * and yaw acceleration) over the time since it arrived, counted in ticks of
 * params.dt and clamped to params.packet_period, when the next packet is due
 * (fg_reference_extrapolate in fg_path.h). packet_period 0 holds each packet
 * unchanged until the next one.
 */
#ifndef FG_MODES_H
#define FG_MODES_H

#include <stdint.h>

#include "fg_controller.h"
#include "fg_state.h"

/* A velocity memo (fg_memo.h) of the all-zero command. */
void fg_velocity_memo_reset(fg_velocity_memo *memo, const fg_params *params);

/* Switch to `mode` with the vehicle at vehicle->position (m) and yaw `yaw` (rad). */
void fg_modes_enter(fg_state *state, const fg_params *params, int32_t mode, const fg_vehicle_state *vehicle,
                    double yaw);

/* One step of the active mode: updates state->reference and fills the setpoint, whose reference
 * points at state->reference. velocity_command remembers VELOCITY mode's clipped command. */
void fg_modes_setpoint(fg_state *state, const fg_params *params, const fg_vehicle_state *vehicle,
                       fg_velocity_memo *velocity_command, fg_setpoint *setpoint);

#endif /* FG_MODES_H */
