/* fg_modes.c - flight mode dispatch; see fg_modes.h. */
#include "fg_modes.h"

#include <math.h>
#include <string.h>

#include "fg_math.h"

void fg_modes_enter(fg_state *state, const fg_params *params, int32_t mode, const fg_vehicle_state *vehicle,
                    double yaw)
{
    state->mode = mode;
    fg_rth_exit(&state->rth);
    fg_reference_hold(&state->reference, vehicle->position, yaw);
    if (mode == FG_MODE_MISSION) {
        fg_mission_enter(&state->mission, &state->path, &state->reference, vehicle->position, yaw, params);
    } else if (mode == FG_MODE_RETURN_TO_HOME) {
        fg_rth_enter(&state->rth, &state->path, &state->reference, vehicle->position, yaw, params);
    }
}

/* The memo of velocity (m/s) and yaw_rate (rad/s) clipped: the horizontal velocity to max_horizontal_speed in
 * norm, the vertical to max_vertical_speed, the yaw rate to max_yaw_rate. */
static void clip_velocity(fg_velocity_memo *memo, const double velocity[3], double yaw_rate, const fg_params *params)
{
    memcpy(memo->commanded_velocity, velocity, sizeof memo->commanded_velocity);
    memo->commanded_yaw_rate = yaw_rate;
    memcpy(memo->velocity, velocity, sizeof memo->velocity);
    fg_limit_norm(memo->velocity, 2, params->max_horizontal_speed);
    memo->velocity[2] = fg_clamp(memo->velocity[2], -params->max_vertical_speed, params->max_vertical_speed);
    memo->yaw_rate = fg_clamp(yaw_rate, -params->max_yaw_rate, params->max_yaw_rate);
}

void fg_velocity_memo_reset(fg_velocity_memo *memo, const fg_params *params)
{
    static const double zero[3] = {0.0, 0.0, 0.0};
    clip_velocity(memo, zero, 0.0, params);
}

/* VELOCITY: integrate the clipped velocity and yaw rate into the reference. They are clipped again only for
 * command values other than the memo's. */
static void integrate_velocity(fg_reference *reference, const fg_command *command, fg_velocity_memo *memo,
                               const fg_params *params)
{
    int i;
    if (memcmp(command->velocity, memo->commanded_velocity, sizeof memo->commanded_velocity) != 0 ||
        memcmp(&command->yaw_rate, &memo->commanded_yaw_rate, sizeof memo->commanded_yaw_rate) != 0) {
        clip_velocity(memo, command->velocity, command->yaw_rate, params);
    }
    for (i = 0; i < 3; ++i) {
        reference->position[i] += memo->velocity[i] * params->dt;
        reference->velocity[i] = memo->velocity[i];
        reference->acceleration[i] = 0.0;
    }
    reference->yaw_rate = memo->yaw_rate;
    reference->yaw = fg_wrap_angle(reference->yaw + reference->yaw_rate * params->dt);
    reference->yaw_acceleration = 0.0;
}

/* TRAJECTORY: the planner's packet extrapolated to the time since it arrived, at most to when the
 * next one is due (params.packet_period; 0 holds the packet as sent). */
static void extrapolate_trajectory(fg_reference *reference, const fg_command *command, const fg_link *link,
                                   const fg_params *params)
{
    const double age = (double)link->ticks_since_fresh * params->dt;
    fg_reference_extrapolate(reference, command, fg_fmin(age, params->packet_period));
}

void fg_modes_setpoint(fg_state *state, const fg_params *params, const fg_vehicle_state *vehicle,
                       fg_velocity_memo *velocity_command, fg_setpoint *setpoint)
{
    const fg_command *command = &state->command;
    fg_reference *reference = &state->reference;
    memset(setpoint, 0, sizeof *setpoint);
    setpoint->kind = FG_SETPOINT_POSITION;
    switch (state->mode) {
    case FG_MODE_DIRECT_MOTORS:
        setpoint->kind = FG_SETPOINT_MOTORS;
        memcpy(setpoint->rotor_speeds, command->rotor_speeds, sizeof setpoint->rotor_speeds);
        fg_reference_hold(reference, vehicle->position, command->yaw);
        break;
    case FG_MODE_ATTITUDE:
    case FG_MODE_ALTITUDE_HOLD:
        setpoint->kind = state->mode == FG_MODE_ATTITUDE ? FG_SETPOINT_ATTITUDE : FG_SETPOINT_ALTITUDE;
        setpoint->thrust = command->thrust;
        setpoint->roll = command->roll;
        setpoint->pitch = command->pitch;
        fg_reference_hold(reference, vehicle->position, command->yaw);
        if (state->mode == FG_MODE_ALTITUDE_HOLD) {
            reference->position[2] = command->position[2];
        }
        break;
    case FG_MODE_VELOCITY:
        integrate_velocity(reference, command, velocity_command, params);
        break;
    case FG_MODE_TRAJECTORY:
        extrapolate_trajectory(reference, command, &state->link, params);
        break;
    case FG_MODE_MISSION:
        fg_mission_run(&state->mission, &state->path, reference, vehicle->position, params);
        break;
    case FG_MODE_RETURN_TO_HOME:
        fg_rth_run(&state->rth, &state->path, reference, params);
        break;
    default: /* FG_MODE_POSITION_HOLD: the reference latched on entry */
        break;
    }
    setpoint->reference = reference;
}
