/* fg_controller.c - the thesis cascade; see fg_controller.h for the equations. */
#include "fg_controller.h"

#include <math.h>

#include "fg_math.h"

/* K_p (r_d - r) + K_d (r'_d - r') + r''_d for axis i. */
static double commanded_acceleration(const fg_params *params, const fg_reference *reference,
                                     const fg_vehicle_state *state, int axis)
{
    return reference->acceleration[axis] +
           params->kd_position[axis] * (reference->velocity[axis] - state->velocity[axis]) +
           params->kp_position[axis] * (reference->position[axis] - state->position[axis]);
}

uint32_t fg_controller_update(const fg_params *params, const fg_setpoint *setpoint, const fg_vehicle_state *state,
                              const double euler[3], const double euler_rates[3], fg_sincos_memo *yaw_trig,
                              double *thrust, double moments[3])
{
    const fg_reference *reference = setpoint->reference;
    const double g = params->gravity;
    double tilt[2]; /* phi_c, theta_c */
    uint32_t status = 0;

    if (setpoint->kind == FG_SETPOINT_ATTITUDE) {
        *thrust = setpoint->thrust;
    } else {
        *thrust = params->mass * g + params->mass * commanded_acceleration(params, reference, state, 2);
    }
    if (setpoint->kind == FG_SETPOINT_POSITION) {
        const double ax = commanded_acceleration(params, reference, state, 0);
        const double ay = commanded_acceleration(params, reference, state, 1);
        double s_psi, c_psi;
        fg_sincos_memo_get(yaw_trig, reference->yaw, &s_psi, &c_psi);
        tilt[0] = (ax * s_psi - ay * c_psi) / g;
        tilt[1] = (ax * c_psi + ay * s_psi) / g;
    } else {
        tilt[0] = setpoint->roll;
        tilt[1] = setpoint->pitch;
    }
    if (fg_limit_norm(tilt, 2, params->max_tilt)) {
        status |= FG_STATUS_TILT_LIMITED;
    }
    moments[0] = params->inertia[0] *
                 (params->kd_attitude[0] * (0.0 - euler_rates[0]) + params->kp_attitude[0] * (tilt[0] - euler[0]));
    moments[1] = params->inertia[1] *
                 (params->kd_attitude[1] * (0.0 - euler_rates[1]) + params->kp_attitude[1] * (tilt[1] - euler[1]));
    moments[2] = params->inertia[2] * (reference->yaw_acceleration +
                                       params->kd_attitude[2] * (reference->yaw_rate - euler_rates[2]) +
                                       params->kp_attitude[2] * fg_wrap_angle(reference->yaw - euler[2]));
    return status;
}
