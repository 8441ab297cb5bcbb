/* fg_mixer.c - control allocation with a fixed saturation priority; see fg_mixer.h. */
#include "fg_mixer.h"

#include <math.h>
#include <string.h>

#include "fg_math.h"

/* Pivots smaller than this (relative to the largest entry of A) make A singular. */
#define FG_MIXER_SINGULAR_TOLERANCE 1.0e-12

/* Gauss-Jordan inversion with partial pivoting; 0 if singular. */
static int invert4(const double a[16], double inverse[16])
{
    double work[4][8];
    double scale = 0.0;
    int row, col, k;
    for (row = 0; row < 4; ++row) {
        for (col = 0; col < 4; ++col) {
            work[row][col] = a[4 * row + col];
            work[row][col + 4] = row == col ? 1.0 : 0.0;
            scale = fg_fmax(scale, fabs(a[4 * row + col]));
        }
    }
    if (!(scale > 0.0)) {
        return 0;
    }
    for (col = 0; col < 4; ++col) {
        int pivot = col;
        double divisor;
        for (row = col + 1; row < 4; ++row) {
            if (fabs(work[row][col]) > fabs(work[pivot][col])) {
                pivot = row;
            }
        }
        if (!(fabs(work[pivot][col]) > FG_MIXER_SINGULAR_TOLERANCE * scale)) {
            return 0;
        }
        if (pivot != col) {
            double swap[8];
            memcpy(swap, work[col], sizeof swap);
            memcpy(work[col], work[pivot], sizeof swap);
            memcpy(work[pivot], swap, sizeof swap);
        }
        divisor = work[col][col];
        for (k = 0; k < 8; ++k) {
            work[col][k] /= divisor;
        }
        for (row = 0; row < 4; ++row) {
            double factor = work[row][col];
            if (row == col || factor == 0.0) {
                continue;
            }
            for (k = 0; k < 8; ++k) {
                work[row][k] -= factor * work[col][k];
            }
        }
    }
    for (row = 0; row < 4; ++row) {
        for (col = 0; col < 4; ++col) {
            inverse[4 * row + col] = work[row][col + 4];
        }
    }
    return 1;
}

int fg_mixer_init(fg_mixer *mixer, const fg_params *params)
{
    int i;
    if (!invert4(params->thrust_to_wrench, mixer->wrench_to_thrust)) {
        return 0;
    }
    for (i = 0; i < 4; ++i) {
        if (!(mixer->wrench_to_thrust[4 * i] > 0.0)) {
            return 0;
        }
    }
    mixer->min_thrust = params->thrust_coefficient * params->min_rotor_speed * params->min_rotor_speed;
    mixer->max_thrust = params->thrust_coefficient * params->max_rotor_speed * params->max_rotor_speed;
    return 1;
}

int fg_mixer_mix(const fg_mixer *mixer, const fg_params *params, double thrust, const double moments[3],
                 double rotor_speeds[4], double *thrust_out, double moments_out[3])
{
    const double *b = mixer->wrench_to_thrust;
    const double t_min = mixer->min_thrust, t_max = mixer->max_thrust;
    double roll_pitch[4], yaw[4], base[4], rotor_thrust[4];
    double spread_low = INFINITY, spread_high = -INFINITY;
    double collective_low = -INFINITY, collective_high = INFINITY;
    double roll_pitch_scale = 1.0, yaw_scale = 1.0, collective;
    int saturated = 0, i, row;

    /* 3. roll/pitch first: scale so that its spread fits [t_min, t_max]. */
    for (i = 0; i < 4; ++i) {
        roll_pitch[i] = b[4 * i + 1] * moments[0] + b[4 * i + 2] * moments[1];
        yaw[i] = b[4 * i + 3] * moments[2];
        /* Comparisons, not fmin/fmax: a NaN share is skipped all the same, and the extremes only enter through
         * their difference, where the sign of a zero extreme never shows. */
        spread_low = roll_pitch[i] < spread_low ? roll_pitch[i] : spread_low;
        spread_high = roll_pitch[i] > spread_high ? roll_pitch[i] : spread_high;
    }
    if (spread_high - spread_low > t_max - t_min) {
        roll_pitch_scale = (t_max - t_min) / (spread_high - spread_low);
        saturated = 1;
    }
    /* 2. collective: the interval of u_F that keeps every rotor in range. */
    for (i = 0; i < 4; ++i) {
        roll_pitch[i] *= roll_pitch_scale;
        collective_low = fg_fmax(collective_low, (t_min - roll_pitch[i]) / b[4 * i]);
        collective_high = fg_fmin(collective_high, (t_max - roll_pitch[i]) / b[4 * i]);
    }
    if (collective_low > collective_high) {
        /* Only for layouts with unequal collective gains: the best compromise. */
        collective_low = collective_high = 0.5 * (collective_low + collective_high);
    }
    collective = fg_clamp(thrust, collective_low, collective_high);
    saturated |= collective != thrust;
    /* 1. yaw last: the largest share in [0, 1] that still fits. */
    for (i = 0; i < 4; ++i) {
        base[i] = collective * b[4 * i] + roll_pitch[i];
        if (yaw[i] > 0.0) {
            yaw_scale = fg_fmin(yaw_scale, (t_max - base[i]) / yaw[i]);
        } else if (yaw[i] < 0.0) {
            yaw_scale = fg_fmin(yaw_scale, (t_min - base[i]) / yaw[i]);
        }
    }
    /* fg_clamp(yaw_scale, 0.0, 1.0) without its upper bound: yaw_scale starts at 1 and fg_fmin only lowers it
     * (never to NaN: fmin returns its non-NaN argument), so it is at most 1 and min(max(s, 0), 1) = max(s, 0). */
    yaw_scale = fg_fmax(yaw_scale, 0.0);
    saturated |= yaw_scale < 1.0;

    for (i = 0; i < 4; ++i) {
        rotor_thrust[i] = fg_clamp(base[i] + yaw_scale * yaw[i], t_min, t_max);
        rotor_speeds[i] = fg_clamp(sqrt(rotor_thrust[i] / params->thrust_coefficient), params->min_rotor_speed,
                                   params->max_rotor_speed);
        rotor_thrust[i] = params->thrust_coefficient * rotor_speeds[i] * rotor_speeds[i];
    }
    for (row = 0; row < 4; ++row) {
        const double *a = &params->thrust_to_wrench[4 * row];
        double value = a[0] * rotor_thrust[0] + a[1] * rotor_thrust[1] + a[2] * rotor_thrust[2] +
                       a[3] * rotor_thrust[3];
        if (row == 0) {
            *thrust_out = value;
        } else {
            moments_out[row - 1] = value;
        }
    }
    return saturated;
}
