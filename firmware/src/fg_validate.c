/* fg_validate.c - input and parameter checks; see fg_validate.h. */
#include "fg_validate.h"

#include <float.h>
#include <math.h>

#include "fg_math.h"

/* Largest magnitude accepted for any parameter. */
#define FG_PARAM_MAX_ABS 1.0e9

/* How far from 1 the squared norm of a path direction may be (rounding of delta / |delta|). */
#define FG_STATE_UNIT_TOLERANCE 1.0e-9

/* Every fg_status_flag bit. */
#define FG_STATUS_KNOWN_BITS ((((uint32_t)FG_STATUS_ARM_REJECTED) << 1) - 1u)

static int positive(const double *values, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!(values[i] > 0.0)) {
            return 0;
        }
    }
    return fg_all_within(values, n, FG_PARAM_MAX_ABS);
}

static int nonnegative(const double *values, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!(values[i] >= 0.0)) {
            return 0;
        }
    }
    return fg_all_within(values, n, FG_PARAM_MAX_ABS);
}

static int angle_limit(double value)
{
    return value > 0.0 && value <= 0.5 * FG_PI;
}

fg_param_field fg_validate_params(const fg_params *p)
{
    if (!positive(&p->dt, 1)) return FG_PARAM_DT;
    if (!positive(&p->mass, 1)) return FG_PARAM_MASS;
    if (!positive(&p->gravity, 1)) return FG_PARAM_GRAVITY;
    if (!positive(p->inertia, 3)) return FG_PARAM_INERTIA;
    if (!positive(&p->thrust_coefficient, 1)) return FG_PARAM_THRUST_COEFFICIENT;
    if (!nonnegative(&p->min_rotor_speed, 1)) return FG_PARAM_MIN_ROTOR_SPEED;
    if (!positive(&p->max_rotor_speed, 1) || !(p->max_rotor_speed > p->min_rotor_speed)) return FG_PARAM_MAX_ROTOR_SPEED;
    if (!fg_all_within(p->thrust_to_wrench, 16, FG_PARAM_MAX_ABS)) return FG_PARAM_THRUST_TO_WRENCH;
    if (!positive(p->kp_position, 3)) return FG_PARAM_KP_POSITION;
    if (!nonnegative(p->kd_position, 3)) return FG_PARAM_KD_POSITION;
    if (!positive(p->kp_attitude, 3)) return FG_PARAM_KP_ATTITUDE;
    if (!nonnegative(p->kd_attitude, 3)) return FG_PARAM_KD_ATTITUDE;
    if (!angle_limit(p->max_tilt)) return FG_PARAM_MAX_TILT;
    if (!positive(&p->max_horizontal_speed, 1)) return FG_PARAM_MAX_HORIZONTAL_SPEED;
    if (!positive(&p->max_vertical_speed, 1)) return FG_PARAM_MAX_VERTICAL_SPEED;
    if (!positive(&p->max_acceleration, 1)) return FG_PARAM_MAX_ACCELERATION;
    if (!positive(&p->max_yaw_rate, 1)) return FG_PARAM_MAX_YAW_RATE;
    if (!positive(&p->rth_climb_height, 1)) return FG_PARAM_RTH_CLIMB_HEIGHT;
    if (!positive(&p->rth_speed, 1)) return FG_PARAM_RTH_SPEED;
    if (!nonnegative(&p->land_start_height, 1) || !(p->land_start_height <= p->rth_climb_height))
        return FG_PARAM_LAND_START_HEIGHT;
    if (!positive(&p->land_speed, 1)) return FG_PARAM_LAND_SPEED;
    if (!positive(&p->failsafe_timeout, 1)) return FG_PARAM_FAILSAFE_TIMEOUT;
    if (!positive(&p->landed_speed, 1)) return FG_PARAM_LANDED_SPEED;
    if (!positive(&p->landed_thrust_ratio, 1) || !(p->landed_thrust_ratio <= 1.0)) return FG_PARAM_LANDED_THRUST_RATIO;
    if (!positive(&p->landed_time, 1)) return FG_PARAM_LANDED_TIME;
    if (!angle_limit(p->crash_tilt)) return FG_PARAM_CRASH_TILT;
    if (!positive(&p->crash_time, 1)) return FG_PARAM_CRASH_TIME;
    if (!angle_limit(p->arm_max_tilt)) return FG_PARAM_ARM_MAX_TILT;
    if (!nonnegative(&p->packet_period, 1) || !(p->packet_period <= p->failsafe_timeout))
        return FG_PARAM_PACKET_PERIOD;
    return FG_PARAM_NONE;
}

int fg_validate_vehicle_state(const fg_vehicle_state *state, double *quaternion_norm)
{
    double norm;
    if (!(fg_all_within(state->position, 3, FG_INPUT_MAX_ABS_POSITION_M) &
          fg_all_within(state->velocity, 3, FG_INPUT_MAX_ABS_VELOCITY_MPS) &
          fg_all_within(state->body_rates, 3, FG_INPUT_MAX_ABS_RATE_RADPS) &
          fg_all_within(state->quaternion, 4, FG_INPUT_MAX_QUATERNION_NORM))) {
        return 0;
    }
    norm = sqrt(state->quaternion[0] * state->quaternion[0] + state->quaternion[1] * state->quaternion[1] +
                state->quaternion[2] * state->quaternion[2] + state->quaternion[3] * state->quaternion[3]);
    *quaternion_norm = norm;
    return norm >= FG_INPUT_MIN_QUATERNION_NORM && norm <= FG_INPUT_MAX_QUATERNION_NORM;
}

int fg_validate_command(const fg_command *c)
{
    return c->mode >= 0 && c->mode < FG_MODE_COUNT && c->arm >= 0 && c->arm < FG_ARM_COUNT &&
           fg_all_within(c->position, 3, FG_INPUT_MAX_ABS_POSITION_M) &&
           fg_all_within(c->velocity, 3, FG_INPUT_MAX_ABS_VELOCITY_MPS) &&
           fg_all_within(c->acceleration, 3, FG_INPUT_MAX_ABS_ACCELERATION_MPS2) &&
           fg_all_within(&c->yaw, 1, FG_INPUT_MAX_ABS_ANGLE_RAD) &&
           fg_all_within(&c->yaw_rate, 1, FG_INPUT_MAX_ABS_RATE_RADPS) &&
           fg_all_within(&c->yaw_acceleration, 1, FG_INPUT_MAX_ABS_ACCELERATION_MPS2) &&
           fg_all_within(&c->thrust, 1, FG_INPUT_MAX_THRUST_N) &&
           fg_all_within(&c->roll, 1, FG_INPUT_MAX_ABS_ANGLE_RAD) &&
           fg_all_within(&c->pitch, 1, FG_INPUT_MAX_ABS_ANGLE_RAD) &&
           fg_all_within(c->rotor_speeds, 4, FG_INPUT_MAX_ROTOR_SPEED_RADPS);
}

int fg_validate_waypoint(const fg_waypoint *waypoint, const fg_params *params)
{
    return fg_all_within(waypoint->position, 3, FG_INPUT_MAX_ABS_POSITION_M) &&
           fg_all_within(&waypoint->yaw, 1, FG_INPUT_MAX_ABS_ANGLE_RAD) && waypoint->speed > 0.0 &&
           waypoint->speed <= params->max_horizontal_speed;
}

int fg_validate_acceptance_radius(double acceptance_radius)
{
    return acceptance_radius > 0.0 && fg_all_within(&acceptance_radius, 1, FG_INPUT_MAX_ABS_POSITION_M);
}

static int is_flag(int32_t value)
{
    return value == 0 || value == 1;
}

static int in_range(int32_t value, int32_t low, int32_t high)
{
    return value >= low && value <= high;
}

/* Finite and within FG_STATE_MAX_ABS. */
static int state_bounded(const double *values, int n)
{
    return fg_all_within(values, n, FG_STATE_MAX_ABS);
}

static int state_nonnegative(double value)
{
    return value >= 0.0 && value <= FG_STATE_MAX_ABS;
}

static int all_finite(const double *values, int n)
{
    return fg_all_within(values, n, DBL_MAX);
}

static int angle(double value)
{
    return fg_all_within(&value, 1, FG_INPUT_MAX_ABS_ANGLE_RAD);
}

static int unit_or_zero(const double v[3])
{
    double squared;
    if (!fg_all_within(v, 3, 1.0 + FG_STATE_UNIT_TOLERANCE)) {
        return 0;
    }
    squared = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    return squared == 0.0 || fabs(squared - 1.0) <= FG_STATE_UNIT_TOLERANCE;
}

static fg_state_field reference_first_invalid(const fg_reference *r)
{
    if (!state_bounded(r->position, 3)) return FG_STATE_REFERENCE_POSITION;
    if (!state_bounded(r->velocity, 3)) return FG_STATE_REFERENCE_VELOCITY;
    if (!state_bounded(r->acceleration, 3)) return FG_STATE_REFERENCE_ACCELERATION;
    if (!angle(r->yaw)) return FG_STATE_REFERENCE_YAW;
    if (!state_bounded(&r->yaw_rate, 1)) return FG_STATE_REFERENCE_YAW_RATE;
    if (!state_bounded(&r->yaw_acceleration, 1)) return FG_STATE_REFERENCE_YAW_ACCELERATION;
    return FG_STATE_NONE;
}

static fg_state_field path_first_invalid(const fg_path *p)
{
    if (!state_bounded(p->start, 3)) return FG_STATE_PATH_START;
    if (!unit_or_zero(p->direction)) return FG_STATE_PATH_DIRECTION;
    if (!state_nonnegative(p->length)) return FG_STATE_PATH_LENGTH;
    if (!(p->distance >= 0.0 && p->distance <= p->length)) return FG_STATE_PATH_DISTANCE;
    if (!state_nonnegative(p->speed)) return FG_STATE_PATH_SPEED;
    if (!state_nonnegative(p->cruise_speed)) return FG_STATE_PATH_CRUISE_SPEED;
    return FG_STATE_NONE;
}

static fg_state_field mission_first_invalid(const fg_mission *m, const fg_params *params)
{
    int32_t i;
    if (!in_range(m->count, 0, FG_MISSION_CAPACITY)) return FG_STATE_MISSION_COUNT;
    if (!in_range(m->index, 0, m->count > 0 ? m->count - 1 : 0)) return FG_STATE_MISSION_INDEX;
    if (!is_flag(m->complete) || (m->complete && m->index != m->count - 1)) return FG_STATE_MISSION_COMPLETE;
    if (m->count == 0 ? m->acceptance_radius != 0.0 : !fg_validate_acceptance_radius(m->acceptance_radius))
        return FG_STATE_MISSION_ACCEPTANCE_RADIUS;
    for (i = 0; i < m->count; ++i) {
        if (!fg_validate_waypoint(&m->waypoints[i], params)) return FG_STATE_MISSION_WAYPOINTS;
    }
    if (m->reserved != 0) return FG_STATE_MISSION_RESERVED;
    return FG_STATE_NONE;
}

static fg_state_field rth_first_invalid(const fg_rth *r)
{
    if (!fg_all_within(r->home, 3, FG_INPUT_MAX_ABS_POSITION_M)) return FG_STATE_RTH_HOME;
    if (!angle(r->home_yaw)) return FG_STATE_RTH_HOME_YAW;
    if (!state_bounded(&r->cruise_altitude, 1)) return FG_STATE_RTH_CRUISE_ALTITUDE;
    if (!angle(r->yaw)) return FG_STATE_RTH_YAW;
    if (!in_range(r->phase, FG_RTH_INACTIVE, FG_RTH_DONE)) return FG_STATE_RTH_PHASE;
    if (r->reserved != 0) return FG_STATE_RTH_RESERVED;
    return FG_STATE_NONE;
}

static fg_state_field output_first_invalid(const fg_output *o, const fg_params *params)
{
    int i;
    for (i = 0; i < 4; ++i) {
        if (!(o->rotor_speeds[i] >= 0.0 && o->rotor_speeds[i] <= params->max_rotor_speed))
            return FG_STATE_LAST_OUTPUT_ROTOR_SPEEDS;
    }
    if (!all_finite(&o->thrust, 1)) return FG_STATE_LAST_OUTPUT_THRUST;
    if (!all_finite(o->moments, 3)) return FG_STATE_LAST_OUTPUT_MOMENTS;
    if (!fg_all_within(o->euler, 3, FG_INPUT_MAX_ABS_ANGLE_RAD)) return FG_STATE_LAST_OUTPUT_EULER;
    if (!state_bounded(o->position_reference, 3)) return FG_STATE_LAST_OUTPUT_POSITION_REFERENCE;
    if (!state_bounded(o->velocity_reference, 3)) return FG_STATE_LAST_OUTPUT_VELOCITY_REFERENCE;
    if (!angle(o->yaw_reference)) return FG_STATE_LAST_OUTPUT_YAW_REFERENCE;
    if (!(o->time >= 0.0 && all_finite(&o->time, 1))) return FG_STATE_LAST_OUTPUT_TIME;
    if ((o->status & ~FG_STATUS_KNOWN_BITS) != 0u) return FG_STATE_LAST_OUTPUT_STATUS;
    if (!in_range(o->mode, 0, FG_MODE_COUNT - 1)) return FG_STATE_LAST_OUTPUT_MODE;
    if (!in_range(o->rth_phase, FG_RTH_INACTIVE, FG_RTH_DONE)) return FG_STATE_LAST_OUTPUT_RTH_PHASE;
    if (!in_range(o->mission_index, 0, FG_MISSION_CAPACITY - 1)) return FG_STATE_LAST_OUTPUT_MISSION_INDEX;
    return FG_STATE_NONE;
}

fg_state_field fg_validate_state(const fg_state *state, const fg_params *params)
{
    fg_state_field field;
    if (state->abi_version != FG_ABI_VERSION) return FG_STATE_ABI_VERSION;
    if (!in_range(state->mode, 0, FG_MODE_COUNT - 1)) return FG_STATE_MODE;
    if (!is_flag(state->armed)) return FG_STATE_ARMED;
    if (!is_flag(state->failsafe)) return FG_STATE_FAILSAFE;
    if (!fg_validate_command(&state->command)) return FG_STATE_COMMAND;
    if ((field = reference_first_invalid(&state->reference)) != FG_STATE_NONE) return field;
    if ((field = path_first_invalid(&state->path)) != FG_STATE_NONE) return field;
    if ((field = mission_first_invalid(&state->mission, params)) != FG_STATE_NONE) return field;
    if ((field = rth_first_invalid(&state->rth)) != FG_STATE_NONE) return field;
    if (!is_flag(state->link.has_sequence)) return FG_STATE_LINK_HAS_SEQUENCE;
    if (!is_flag(state->detector.landed)) return FG_STATE_DETECTOR_LANDED;
    if (!is_flag(state->detector.crashed)) return FG_STATE_DETECTOR_CRASHED;
    return output_first_invalid(&state->last_output, params);
}
