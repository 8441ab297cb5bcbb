/* fg_api.c - the step and the FMI-shaped lifecycle; see fg_api.h. */
#include "fg_api.h"

#include <math.h>
#include <string.h>

#include "fg_attitude.h"
#include "fg_controller.h"
#include "fg_math.h"
#include "fg_mixer.h"
#include "fg_modes.h"
#include "fg_validate.h"

uint32_t fg_abi_version(void) { return FG_ABI_VERSION; }
size_t fg_instance_size(void) { return sizeof(fg_instance); }
size_t fg_state_size(void) { return sizeof(fg_state); }
size_t fg_params_size(void) { return sizeof(fg_params); }
size_t fg_vehicle_state_size(void) { return sizeof(fg_vehicle_state); }
size_t fg_command_size(void) { return sizeof(fg_command); }
size_t fg_output_size(void) { return sizeof(fg_output); }
size_t fg_waypoint_size(void) { return sizeof(fg_waypoint); }
size_t fg_batch_size(void) { return sizeof(fg_batch); }

static int initialised(const fg_instance *instance)
{
    return instance != NULL && instance->magic == FG_INSTANCE_MAGIC;
}

int32_t fg_params_first_invalid(const fg_params *params)
{
    fg_mixer mixer;
    fg_param_field field;
    if (params == NULL) {
        return FG_PARAM_DT;
    }
    field = fg_validate_params(params);
    if (field == FG_PARAM_NONE && !fg_mixer_init(&mixer, params)) {
        field = FG_PARAM_THRUST_TO_WRENCH;
    }
    return field;
}

int32_t fg_init(fg_instance *instance, const fg_params *params)
{
    if (instance == NULL || params == NULL) {
        return FG_ERR_NULL;
    }
    memset(instance, 0, sizeof *instance);
    if (fg_params_first_invalid(params) != FG_PARAM_NONE) {
        return FG_ERR_PARAMS;
    }
    instance->params = *params;
    fg_mixer_init(&instance->mixer, &instance->params);
    instance->crash_tilt_cosine = cos(instance->params.crash_tilt);
    fg_sincos_memo_reset(&instance->yaw_trig);
    fg_velocity_memo_reset(&instance->velocity_command, &instance->params);
    instance->magic = FG_INSTANCE_MAGIC;
    return fg_reset(instance);
}

int32_t fg_reset(fg_instance *instance)
{
    fg_state *state;
    if (!initialised(instance)) {
        return FG_ERR_NOT_INITIALISED;
    }
    state = &instance->state;
    memset(state, 0, sizeof *state);
    state->abi_version = FG_ABI_VERSION;
    state->mode = FG_MODE_DIRECT_MOTORS;
    fg_link_reset(&state->link);
    fg_detect_reset(&state->detector, &instance->params);
    return FG_OK;
}

/* Apply a fresh, valid command: arming, then a mode change. Returns status bits. */
static uint32_t accept_command(fg_instance *instance, const fg_command *command, const fg_vehicle_state *vehicle,
                               const double euler[3], double tilt_cosine)
{
    fg_state *state = &instance->state;
    const int first = !state->link.has_sequence;
    fg_arming_outcome arming;
    uint32_t status = 0;
    int enter;
    fg_link_accept(&state->link, command->sequence);
    state->command = *command;
    arming = fg_arming_apply(command->arm, &state->armed, &state->detector, tilt_cosine, &instance->params);
    if (arming == FG_ARMING_ARMED) {
        fg_rth_set_home(&state->rth, vehicle->position, euler[2]);
    } else if (arming == FG_ARMING_REJECTED) {
        status |= FG_STATUS_ARM_REJECTED;
    }
    enter = first || arming == FG_ARMING_ARMED || state->failsafe || command->mode != state->mode;
    if (enter) {
        state->failsafe = 0;
        fg_modes_enter(state, &instance->params, command->mode, vehicle, euler[2]);
    }
    return status;
}

/* The link watchdog: RTH in flight, disarm on the ground. */
static void check_failsafe(fg_instance *instance, const fg_vehicle_state *vehicle, const double euler[3])
{
    fg_state *state = &instance->state;
    if (!state->armed || state->failsafe || !fg_link_lost(&state->link, &instance->params)) {
        return;
    }
    state->failsafe = 1;
    if (state->detector.landed) {
        state->armed = 0;
    } else {
        fg_modes_enter(state, &instance->params, FG_MODE_RETURN_TO_HOME, vehicle, euler[2]);
    }
}

/* Rotor speeds and the commanded wrench for an armed vehicle. Returns status bits;
 * *thrust_demand is the u_F asked for before the mixer, N. */
static uint32_t fly(fg_instance *instance, const fg_vehicle_state *vehicle, const double euler[3],
                    fg_output *output, double *thrust_demand)
{
    const fg_params *params = &instance->params;
    double euler_rates[3], moments[3];
    fg_setpoint setpoint;
    uint32_t status = 0;
    int i;
    fg_modes_setpoint(&instance->state, params, vehicle, &instance->velocity_command, &setpoint);
    if (setpoint.kind == FG_SETPOINT_MOTORS) {
        double rotor_thrust[4];
        for (i = 0; i < 4; ++i) {
            output->rotor_speeds[i] =
                fg_clamp(setpoint.rotor_speeds[i], params->min_rotor_speed, params->max_rotor_speed);
            if (output->rotor_speeds[i] != setpoint.rotor_speeds[i]) {
                status |= FG_STATUS_SATURATED;
            }
            rotor_thrust[i] = params->thrust_coefficient * output->rotor_speeds[i] * output->rotor_speeds[i];
        }
        output->thrust = rotor_thrust[0] + rotor_thrust[1] + rotor_thrust[2] + rotor_thrust[3];
        for (i = 0; i < 3; ++i) {
            const double *a = &params->thrust_to_wrench[4 * (i + 1)];
            output->moments[i] =
                a[0] * rotor_thrust[0] + a[1] * rotor_thrust[1] + a[2] * rotor_thrust[2] + a[3] * rotor_thrust[3];
        }
        *thrust_demand = output->thrust;
        return status;
    }
    fg_euler_rates_from_body_rates(euler, vehicle->body_rates, euler_rates);
    status |= fg_controller_update(params, &setpoint, vehicle, euler, euler_rates, &instance->yaw_trig, thrust_demand,
                                   moments);
    if (fg_mixer_mix(&instance->mixer, params, *thrust_demand, moments, output->rotor_speeds, &output->thrust,
                     output->moments)) {
        status |= FG_STATUS_SATURATED;
    }
    return status;
}

/* Zero rotor speeds, thrust and moments: the fields of an output that fly writes (fill_output and
 * fg_step's euler copy write all the others). */
static void clear_actuation(fg_output *output)
{
    memset(output->rotor_speeds, 0, sizeof output->rotor_speeds);
    output->thrust = 0.0;
    memset(output->moments, 0, sizeof output->moments);
}

/* Status bits that describe the instance rather than this step. */
static uint32_t standing_status(const fg_state *state)
{
    uint32_t status = 0;
    status |= state->armed ? FG_STATUS_ARMED : 0u;
    status |= state->detector.landed ? FG_STATUS_LANDED : 0u;
    status |= state->detector.crashed ? FG_STATUS_CRASHED : 0u;
    status |= state->failsafe ? FG_STATUS_FAILSAFE : 0u;
    status |= state->mission.complete ? FG_STATUS_MISSION_COMPLETE : 0u;
    status |= state->rth.phase == FG_RTH_DONE ? FG_STATUS_RTH_COMPLETE : 0u;
    return status;
}

static void fill_output(const fg_instance *instance, uint32_t status, fg_output *output)
{
    const fg_state *state = &instance->state;
    memcpy(output->position_reference, state->reference.position, sizeof output->position_reference);
    memcpy(output->velocity_reference, state->reference.velocity, sizeof output->velocity_reference);
    output->yaw_reference = state->reference.yaw;
    output->time = (double)state->tick * instance->params.dt;
    output->status = status | standing_status(state);
    output->mode = state->mode;
    output->rth_phase = state->rth.phase;
    output->mission_index = state->mission.index;
}

uint32_t fg_step(fg_instance *instance, const fg_vehicle_state *vehicle, const fg_command *command,
                 fg_output *output)
{
    fg_state *state;
    double quaternion[4]; /* vehicle->quaternion scaled to unit norm */
    double euler[3], tilt_cosine, norm, thrust_demand = 0.0;
    uint32_t status = 0;
    int i;
    if (output == NULL) {
        return FG_STATUS_NOT_INITIALISED;
    }
    if (!initialised(instance) || vehicle == NULL || command == NULL) {
        memset(output, 0, sizeof *output);
        output->status = FG_STATUS_NOT_INITIALISED;
        return output->status;
    }
    state = &instance->state;
    state->tick += 1;

    if (!fg_validate_vehicle_state(vehicle, &norm)) {
        /* Blind: repeat the last output, leave the command for when the state is back. */
        fg_link_tick(&state->link);
        status = FG_STATUS_STATE_INVALID;
        if (fg_link_is_fresh(&state->link, command->sequence) && !fg_validate_command(command)) {
            status |= FG_STATUS_COMMAND_INVALID;
        }
        *output = state->last_output;
        output->time = (double)state->tick * instance->params.dt;
        output->status = status | standing_status(state);
        return output->status;
    }
    /* The attitude enters below only through euler and tilt_cosine; everything that takes *vehicle reads
     * its position, velocity and body rates alone. */
    for (i = 0; i < 4; ++i) {
        quaternion[i] = vehicle->quaternion[i] / norm;
    }
    fg_euler_from_quaternion(quaternion, euler);
    tilt_cosine = fg_tilt_cosine(quaternion);

    if (!fg_link_is_fresh(&state->link, command->sequence)) {
        fg_link_tick(&state->link);
    } else if (!fg_validate_command(command)) {
        fg_link_tick(&state->link);
        status |= FG_STATUS_COMMAND_INVALID;
    } else {
        status |= accept_command(instance, command, vehicle, euler, tilt_cosine);
    }
    check_failsafe(instance, vehicle, euler);
    if (fg_detect_crash(&state->detector, &instance->params, instance->crash_tilt_cosine, tilt_cosine, state->armed)) {
        state->armed = 0;
    }

    if (state->armed) {
        status |= fly(instance, vehicle, euler, output, &thrust_demand);
    } else {
        clear_actuation(output);
    }
    if (fg_detect_landed(&state->detector, &instance->params, vehicle, state->armed, thrust_demand) &&
        state->armed && state->mode == FG_MODE_RETURN_TO_HOME && fg_rth_on_landed(&state->rth)) {
        state->armed = 0;
        clear_actuation(output);
    }
    memcpy(output->euler, euler, sizeof output->euler);
    fill_output(instance, status, output);
    state->last_output = *output;
    return output->status;
}

/* fg_step_rows reads a vehicle state as the first doubles of a row: its struct must be just those 13 doubles. */
typedef char fg_vehicle_state_is_13_doubles[sizeof(fg_vehicle_state) == 13 * sizeof(double) ? 1 : -1];

uint32_t fg_step_rows(void *batch, const double *rows)
{
    const fg_batch *b = (const fg_batch *)batch;
    uint32_t status = 0;
    int32_t i;
    if (b == NULL || rows == NULL || b->instances == NULL || b->commands == NULL || b->outputs == NULL) {
        return FG_STATUS_NOT_INITIALISED;
    }
    for (i = 0; i < b->n; ++i) {
        /* The row's head is the vehicle state (13 doubles without padding), read where it lies. */
        const fg_vehicle_state *vehicle = (const fg_vehicle_state *)(rows + i * b->row_stride);
        status |= fg_step(&b->instances[i], vehicle, &b->commands[i], &b->outputs[i]);
    }
    return status;
}

uint32_t fg_step_batch(int32_t n, fg_instance *instances, const fg_vehicle_state *vehicles,
                       const fg_command *commands, fg_output *outputs)
{
    uint32_t status = 0;
    int32_t i;
    if (instances == NULL || vehicles == NULL || commands == NULL || outputs == NULL) {
        return FG_STATUS_NOT_INITIALISED;
    }
    for (i = 0; i < n; ++i) {
        status |= fg_step(&instances[i], &vehicles[i], &commands[i], &outputs[i]);
    }
    return status;
}

int32_t fg_get_state(const fg_instance *instance, void *blob, size_t size)
{
    if (!initialised(instance)) {
        return FG_ERR_NOT_INITIALISED;
    }
    if (blob == NULL) {
        return FG_ERR_NULL;
    }
    if (size != sizeof(fg_state)) {
        return FG_ERR_SIZE;
    }
    memcpy(blob, &instance->state, sizeof(fg_state));
    return FG_OK;
}

int32_t fg_set_state(fg_instance *instance, const void *blob, size_t size)
{
    fg_state restored; /* the blob may be unaligned: checked as a copy */
    if (!initialised(instance)) {
        return FG_ERR_NOT_INITIALISED;
    }
    if (blob == NULL) {
        return FG_ERR_NULL;
    }
    if (size != sizeof(fg_state)) {
        return FG_ERR_SIZE;
    }
    memcpy(&restored, blob, sizeof restored);
    if (fg_validate_state(&restored, &instance->params) != FG_STATE_NONE) {
        return FG_ERR_BLOB;
    }
    memcpy(&instance->state, &restored, sizeof restored); /* padding bytes too: a blob round-trips */
    return FG_OK;
}

int32_t fg_state_first_invalid(const fg_state *state, const fg_params *params)
{
    if (state == NULL || params == NULL) {
        return FG_STATE_ABI_VERSION;
    }
    return fg_validate_state(state, params);
}

int32_t fg_upload_mission(fg_instance *instance, const fg_waypoint *waypoints, int32_t count,
                          double acceptance_radius)
{
    fg_state *state;
    int32_t result;
    if (!initialised(instance)) {
        return FG_ERR_NOT_INITIALISED;
    }
    if (waypoints == NULL) {
        return FG_ERR_NULL;
    }
    state = &instance->state;
    result = fg_mission_upload(&state->mission, waypoints, count, acceptance_radius, &instance->params);
    if (result == FG_OK && state->mode == FG_MODE_MISSION) {
        double from[3];
        memcpy(from, state->reference.position, sizeof from);
        fg_mission_enter(&state->mission, &state->path, &state->reference, from, state->reference.yaw,
                         &instance->params);
    }
    return result;
}
