/*
 * fg_detect.h - landed and crashed detection.
 *
 * Landed: |velocity| < params.landed_speed and, when armed, the thrust demand
 * u_F < params.landed_thrust_ratio * m g, both for params.landed_time. (A
 * vehicle pushed onto the ground by a reference below it stops moving and its
 * altitude loop winds thrust down.) An instance starts landed.
 * Crashed: armed with a tilt above params.crash_tilt for params.crash_time.
 * Crashed is latched until fg_reset.
 */
#ifndef FG_DETECT_H
#define FG_DETECT_H

#include <stdint.h>

#include "fg_types.h"

typedef struct {
    uint32_t landed_ticks; /* consecutive steps meeting the landed condition (saturating) */
    uint32_t crash_ticks;  /* consecutive steps meeting the crash condition (saturating) */
    int32_t landed;
    int32_t crashed;
} fg_detector;

/* Landed, not crashed. */
void fg_detect_reset(fg_detector *detector, const fg_params *params);

/* Update the landed flag; thrust is this step's u_F demand (N). Returns detector->landed. */
int fg_detect_landed(fg_detector *detector, const fg_params *params, const fg_vehicle_state *state, int armed,
                     double thrust);

/* Update the crashed flag from the tilt cosine; crash_tilt_cosine is cos(params->crash_tilt) (computed once, by
 * fg_init). Returns detector->crashed. */
int fg_detect_crash(fg_detector *detector, const fg_params *params, double crash_tilt_cosine, double tilt_cosine,
                    int armed);

#endif /* FG_DETECT_H */
