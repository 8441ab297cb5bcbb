/*
 * fg_memo.h - values a step derives from inputs that seldom change, remembered with those inputs.
 *
 * A memo keeps the inputs it was computed from and computes again when the next ones differ from them bit
 * for bit, so it gives exactly what computing afresh gives and never needs invalidating: a packet, a mode
 * change, fg_reset or fg_set_state only change the inputs. The memos are part of fg_instance, not of the
 * fg_state blob.
 */
#ifndef FG_MEMO_H
#define FG_MEMO_H

#include <math.h>
#include <string.h>

/* sin and cos of an angle. */
typedef struct {
    double angle;  /* rad */
    double sine;   /* sin(angle) */
    double cosine; /* cos(angle) */
} fg_sincos_memo;

/* A memo of angle 0 rad. */
static inline void fg_sincos_memo_reset(fg_sincos_memo *memo)
{
    memo->angle = 0.0;
    memo->sine = sin(memo->angle);
    memo->cosine = cos(memo->angle);
}

/* sin(angle) and cos(angle). Compared bit for bit, not with ==: -0.0 == 0.0, yet sin(-0.0) is -0.0. */
static inline void fg_sincos_memo_get(fg_sincos_memo *memo, double angle, double *sine, double *cosine)
{
    if (memcmp(&angle, &memo->angle, sizeof angle) != 0) {
        memo->angle = angle;
        memo->sine = sin(angle);
        memo->cosine = cos(angle);
    }
    *sine = memo->sine;
    *cosine = memo->cosine;
}

/* VELOCITY mode's command clipped to the limits (fg_modes.c). */
typedef struct {
    double commanded_velocity[3]; /* the command's velocity, m/s (world ENU) */
    double commanded_yaw_rate;    /* the command's yaw rate, rad/s */
    double velocity[3];           /* commanded_velocity clipped, m/s (world ENU) */
    double yaw_rate;              /* commanded_yaw_rate clipped, rad/s */
} fg_velocity_memo;

#endif /* FG_MEMO_H */
