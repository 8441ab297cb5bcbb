/* fg_path.c - straight legs with a trapezoidal speed profile; see fg_path.h. */
#include "fg_path.h"

#include <math.h>
#include <string.h>

#include "fg_math.h"

/* Legs shorter than this are already done, m. */
#define FG_PATH_MIN_LENGTH 1.0e-9

void fg_path_begin(fg_path *path, const double from[3], const double to[3], double speed, const fg_params *params)
{
    double delta[3];
    int i;
    for (i = 0; i < 3; ++i) {
        delta[i] = to[i] - from[i];
        path->start[i] = from[i];
    }
    path->length = fg_norm3(delta);
    for (i = 0; i < 3; ++i) {
        path->direction[i] = path->length > FG_PATH_MIN_LENGTH ? delta[i] / path->length : 0.0;
    }
    if (path->length <= FG_PATH_MIN_LENGTH) {
        path->length = 0.0;
    }
    path->distance = 0.0;
    path->speed = 0.0;
    path->cruise_speed = speed;
    if (fabs(path->direction[2]) * speed > params->max_vertical_speed) {
        path->cruise_speed = params->max_vertical_speed / fabs(path->direction[2]);
    }
}

int fg_path_advance(fg_path *path, const fg_params *params, fg_reference *reference)
{
    const double dt = params->dt;
    const double a_max = params->max_acceleration;
    const double previous = path->speed;
    /* The speed v' that still stops within the leg after this step's move:
     * v'^2 = 2 a (remaining - (v + v') dt / 2), the positive root. */
    const double remaining = fg_fmax(path->length - path->distance - 0.5 * previous * dt, 0.0);
    const double stopping_speed = 0.5 * (sqrt(a_max * dt * a_max * dt + 8.0 * a_max * remaining) - a_max * dt);
    const double target = fg_fmin(path->cruise_speed, stopping_speed);
    int done, i;
    path->speed = previous + fg_clamp(target - previous, -a_max * dt, a_max * dt);
    path->distance += 0.5 * (previous + path->speed) * dt;
    done = path->distance >= path->length;
    if (done) {
        path->distance = path->length;
        path->speed = 0.0;
    }
    for (i = 0; i < 3; ++i) {
        reference->position[i] = path->start[i] + path->distance * path->direction[i];
        reference->velocity[i] = path->speed * path->direction[i];
        reference->acceleration[i] = done ? 0.0 : (path->speed - previous) / dt * path->direction[i];
    }
    return done;
}

void fg_path_slew_yaw(fg_reference *reference, double target, const fg_params *params)
{
    const double max_step = params->max_yaw_rate * params->dt;
    const double step = fg_clamp(fg_wrap_angle(target - reference->yaw), -max_step, max_step);
    reference->yaw = fg_wrap_angle(reference->yaw + step);
    reference->yaw_rate = step / params->dt;
    reference->yaw_acceleration = 0.0;
}

void fg_reference_hold(fg_reference *reference, const double position[3], double yaw)
{
    memset(reference, 0, sizeof *reference);
    memcpy(reference->position, position, sizeof reference->position);
    reference->yaw = yaw;
}

void fg_reference_extrapolate(fg_reference *reference, const fg_command *packet, double tau)
{
    const double half_tau_squared = 0.5 * tau * tau;
    int i;
    for (i = 0; i < 3; ++i) {
        reference->position[i] =
            packet->position[i] + packet->velocity[i] * tau + packet->acceleration[i] * half_tau_squared;
        reference->velocity[i] = packet->velocity[i] + packet->acceleration[i] * tau;
        reference->acceleration[i] = packet->acceleration[i];
    }
    reference->yaw = fg_wrap_angle(packet->yaw + packet->yaw_rate * tau + packet->yaw_acceleration * half_tau_squared);
    reference->yaw_rate = packet->yaw_rate + packet->yaw_acceleration * tau;
    reference->yaw_acceleration = packet->yaw_acceleration;
}
