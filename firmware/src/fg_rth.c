/* fg_rth.c - Return-To-Home phases; see fg_rth.h. */
#include "fg_rth.h"

#include <math.h>
#include <string.h>

#include "fg_math.h"

void fg_rth_set_home(fg_rth *rth, const double position[3], double yaw)
{
    memcpy(rth->home, position, sizeof rth->home);
    rth->home_yaw = yaw;
}

void fg_rth_enter(fg_rth *rth, fg_path *path, fg_reference *reference, const double position[3], double yaw,
                  const fg_params *params)
{
    double top[3];
    rth->cruise_altitude = fg_fmax(position[2], rth->home[2] + params->rth_climb_height);
    rth->yaw = yaw;
    rth->phase = FG_RTH_CLIMB;
    top[0] = position[0];
    top[1] = position[1];
    top[2] = rth->cruise_altitude;
    fg_reference_hold(reference, position, yaw);
    fg_path_begin(path, position, top, params->max_vertical_speed, params);
}

void fg_rth_run(fg_rth *rth, fg_path *path, fg_reference *reference, const fg_params *params)
{
    double next[3];
    if (rth->phase == FG_RTH_LAND) {
        reference->position[0] = rth->home[0];
        reference->position[1] = rth->home[1];
        reference->position[2] -= params->land_speed * params->dt;
        reference->velocity[0] = reference->velocity[1] = 0.0;
        reference->velocity[2] = -params->land_speed;
        reference->acceleration[0] = reference->acceleration[1] = reference->acceleration[2] = 0.0;
        return;
    }
    if (rth->phase != FG_RTH_CLIMB && rth->phase != FG_RTH_CRUISE && rth->phase != FG_RTH_DESCEND) {
        return;
    }
    if (!fg_path_advance(path, params, reference)) {
        return;
    }
    next[0] = rth->home[0];
    next[1] = rth->home[1];
    if (rth->phase == FG_RTH_CLIMB) {
        next[2] = rth->cruise_altitude;
        fg_path_begin(path, reference->position, next, params->rth_speed, params);
        rth->phase = FG_RTH_CRUISE;
    } else if (rth->phase == FG_RTH_CRUISE) {
        next[2] = rth->home[2] + params->land_start_height;
        fg_path_begin(path, reference->position, next, params->max_vertical_speed, params);
        rth->phase = FG_RTH_DESCEND;
    } else {
        rth->phase = FG_RTH_LAND;
    }
}

int fg_rth_on_landed(fg_rth *rth)
{
    if (rth->phase != FG_RTH_LAND) {
        return 0;
    }
    rth->phase = FG_RTH_DONE;
    return 1;
}

void fg_rth_exit(fg_rth *rth)
{
    rth->phase = FG_RTH_INACTIVE;
}
