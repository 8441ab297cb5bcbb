/* fg_detect.c - landed and crashed detection; see fg_detect.h. */
#include "fg_detect.h"

#include <math.h>

#include "fg_math.h"

/* Count consecutive steps; 1 once they last at least `duration` seconds. */
static int persisted(uint32_t *ticks, int condition, double duration, double dt)
{
    if (!condition) {
        *ticks = 0;
        return 0;
    }
    if (*ticks < UINT32_MAX) {
        *ticks += 1;
    }
    return (double)*ticks * dt >= duration;
}

void fg_detect_reset(fg_detector *detector, const fg_params *params)
{
    detector->landed_ticks = (uint32_t)ceil(params->landed_time / params->dt);
    detector->crash_ticks = 0;
    detector->landed = 1;
    detector->crashed = 0;
}

int fg_detect_landed(fg_detector *detector, const fg_params *params, const fg_vehicle_state *state, int armed,
                     double thrust)
{
    const int idle = !armed || thrust < params->landed_thrust_ratio * params->mass * params->gravity;
    /* Idle first: a flying vehicle is not idle, and then its speed (a square root) is not needed. */
    const int idle_and_still = idle && fg_norm3(state->velocity) < params->landed_speed;
    detector->landed = persisted(&detector->landed_ticks, idle_and_still, params->landed_time, params->dt);
    return detector->landed;
}

int fg_detect_crash(fg_detector *detector, const fg_params *params, double crash_tilt_cosine, double tilt_cosine,
                    int armed)
{
    if (!detector->crashed) {
        detector->crashed =
            persisted(&detector->crash_ticks, armed && tilt_cosine < crash_tilt_cosine, params->crash_time, params->dt);
    }
    return detector->crashed;
}
