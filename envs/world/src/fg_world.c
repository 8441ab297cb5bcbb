#include "fg_world.h"

#include <math.h>
#include <string.h>

#define GROUND_EFFECT_MIN_HEIGHT_RADII 0.5 /* the ground-effect cap: a hub height of R/2 */
#define WAKE_SPREADING_RATE 0.1             /* wake radius growth per metre below the source */
#define PI 3.14159265358979323846

uint32_t fgw_abi_version(void) { return FGW_ABI_VERSION; }
size_t fgw_rotor_params_size(void) { return sizeof(fgw_rotor_params); }
size_t fgw_model_size(void) { return sizeof(fgw_model); }
size_t fgw_wind_size(void) { return sizeof(fgw_wind); }
size_t fgw_raw_width(void) { return FG_RAW_WIDTH; }
size_t fgw_packed_width(void) { return FG_PACKED_WIDTH; }

void fgw_thrusts(const fgw_rotor_params *params, int n, const double *speeds, const double *factor, double *thrusts) {
    for (int k = 0; k < 4 * n; ++k) {
        thrusts[k] = params->thrust_coefficient * speeds[k] * speeds[k];
        if (factor != NULL) {
            thrusts[k] *= factor[k];
        }
    }
}

/* The flat index of the first non-finite command of n vehicles, or -1. */
static int first_non_finite(int n, const double *commands, ptrdiff_t row_stride) {
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < 4; ++j) {
            if (!isfinite(commands[i * row_stride + j])) {
                return 4 * i + j;
            }
        }
    }
    return -1;
}

/* One motor step of a vehicle's four rotors toward finite commands clamped to [0, max]:
 * w <- w + (clamp(w_cmd) - w) lag_gain, then their thrusts (fgw_thrusts, times factor unless NULL). */
static void advance_motors(const fgw_rotor_params *params, const double *commands, const double *factor,
                           double *speeds, double *thrusts) {
    for (int j = 0; j < 4; ++j) {
        double target = commands[j] > 0.0 ? commands[j] : 0.0;
        target = target < params->max_rotor_speed ? target : params->max_rotor_speed;
        speeds[j] += (target - speeds[j]) * params->lag_gain;
    }
    fgw_thrusts(params, 1, speeds, factor, thrusts);
}

/* out = R^T v for the row-major body -> world matrix R. It is inlined into FG_CLONED_FOR("fma") functions
 * (fg_boundary.h): on a CPU with FMA each fma() is one instruction. */
static inline void to_body(const double *r, const double *v, double *out) {
    for (int j = 0; j < 3; ++j) {
        out[j] = fma(v[2], r[6 + j], fma(v[1], r[3 + j], fma(v[0], r[j], 0.0)));
    }
}

void fgw_wind_output(const fgw_wind *wind, const double *state, double *velocity) {
    for (int k = 0; k < 3; ++k) {
        const double *x = state + 2 * k;
        double gust = wind->c[k][0] * x[0] + (wind->order[k] == 2 ? wind->c[k][1] * x[1] : 0.0);
        velocity[k] = wind->mean[k] + wind->sigma[k] * gust;
    }
}

void fgw_wind_step(const fgw_wind *wind, double *state, const double *noise, double *velocity) {
    for (int k = 0; k < 3; ++k) {
        double *x = state + 2 * k;
        const double *a = wind->a[k], *b = wind->b[k];
        if (wind->order[k] == 1) {
            x[0] = a[0] * x[0] + b[0] * noise[k];
        } else {
            double x0 = a[0] * x[0] + a[1] * x[1] + b[0] * noise[k];
            double x1 = a[2] * x[0] + a[3] * x[1] + b[1] * noise[k];
            x[0] = x0;
            x[1] = x1;
        }
    }
    fgw_wind_output(wind, state, velocity);
}

/* The ground-effect factors (n x 4) of the n vehicles whose raw rows start at `raw` (fgw_ground_factor): the rotors'
 * hub heights first, then the factors in a loop whose iterations share nothing (so that its divisions overlap and
 * vectorise). Static inline, so that both clones of substep_forces inline it. */
static inline void ground_factors(const fgw_model *model, int n, const double *raw, double *factor) {
    double floor = GROUND_EFFECT_MIN_HEIGHT_RADII * model->rotor_radius, radius = model->rotor_radius;
    for (int i = 0; i < n; ++i) {
        const double *row = raw + FG_RAW_WIDTH * i;
        const double *third_row = row + FG_RAW_ROTATION + 6; /* R[2][:] */
        for (int j = 0; j < 4; ++j) {
            const double *hub = model->rotor_offsets + 3 * j;
            factor[4 * i + j] =
                row[FG_RAW_POSITION + 2] + third_row[0] * hub[0] + third_row[1] * hub[1] + third_row[2] * hub[2];
        }
    }
    for (int k = 0; k < 4 * n; ++k) {
        double height = factor[k] > floor ? factor[k] : floor;
        double ratio = radius / (4.0 * height);
        factor[k] = 1.0 / (1.0 - ratio * ratio);
    }
}

void fgw_ground_factor(const fgw_model *model, int n, const double *raw, double *factor) {
    ground_factors(model, n, raw, factor);
}

/* The drag on the airspeed R^T (v - air) subtracted from the body force f (3, N) of the vehicle whose raw row is
 * `row`, with its rotor speeds w (4, rad/s) and local air velocity air (3, world; NULL for still air). */
static inline void subtract_drag(const fgw_model *model, const double *row, const double *air, const double *w,
                                 double *f) {
    double relative[3], airspeed[3];
    for (int k = 0; k < 3; ++k) {
        relative[k] = row[FG_RAW_VELOCITY + k] - (air != NULL ? air[k] : 0.0);
    }
    to_body(row + FG_RAW_ROTATION, relative, airspeed);
    if (model->body_drag) {
        for (int k = 0; k < 3; ++k) {
            f[k] -= 0.5 * model->air_density * model->drag_area[k] * fabs(airspeed[k]) * airspeed[k];
        }
    }
    if (model->rotor_drag) {
        double spin = w[0] + w[1] + w[2] + w[3];
        f[0] -= model->rotor_drag_coefficient * spin * airspeed[0];
        f[1] -= model->rotor_drag_coefficient * spin * airspeed[1];
    }
}

/* The vehicles whose ground-effect factors substep_forces computes at once. */
#define FACTOR_CHUNK 16

/* The row r of the wrench M t of one vehicle's rotor thrusts t (4), N or N*m. */
static inline double wrench_row(const double *m, int r, const double *t) {
    return m[4 * r] * t[0] + m[4 * r + 1] * t[1] + m[4 * r + 2] * t[2] + m[4 * r + 3] * t[3];
}

/* fgw_substep_forces for finite commands. Cloned as a whole, loop and all: the clone for the CPU is picked once per
 * call rather than once per vehicle, and the per-vehicle helpers (static inline, so that both clones inline them)
 * are compiled into each clone. Static: an exported clone would export its resolver too. */
static FG_CLONED_FOR("fma") void substep_forces(const fgw_model *model_in, int n, const double *raw,
                                                const double *commands, ptrdiff_t row_stride, const double *air,
                                                double *speeds, double *thrusts, double *force, double *torque) {
    /* A local copy: the compiler cannot tell that the stores to the outputs leave the model unchanged, and would
     * load its parameters again for every vehicle. */
    const fgw_model local = *model_in, *model = &local;
    const double *m = model->thrust_to_wrench;
    double factor[4 * FACTOR_CHUNK]; /* the ground-effect factors of the chunk's vehicles */
    for (int i = 0; i < n; ++i) {
        int slot = i % FACTOR_CHUNK;
        if (model->ground_effect && slot == 0) {
            ground_factors(model, n - i < FACTOR_CHUNK ? n - i : FACTOR_CHUNK, raw + FG_RAW_WIDTH * i, factor);
        }
        advance_motors(&model->rotors, commands + i * row_stride, model->ground_effect ? factor + 4 * slot : NULL,
                       speeds + 4 * i, thrusts + 4 * i);
        const double *t = thrusts + 4 * i;
        double *f = force + 3 * i, *tau = torque + 3 * i;
        f[0] = 0.0;
        f[1] = 0.0;
        f[2] = wrench_row(m, 0, t);
        for (int r = 1; r < 4; ++r) {
            tau[r - 1] = wrench_row(m, r, t);
        }
        if (model->body_drag || model->rotor_drag) {
            subtract_drag(model, raw + FG_RAW_WIDTH * i, air != NULL ? air + 3 * i : NULL, speeds + 4 * i, f);
        }
    }
}

int fgw_substep_forces(const fgw_model *model, int n, const double *raw, const double *commands, ptrdiff_t row_stride,
                       const double *air, double *speeds, double *thrusts, double *force, double *torque) {
    int bad = first_non_finite(n, commands, row_stride);
    if (bad >= 0) {
        return bad;
    }
    substep_forces(model, n, raw, commands, row_stride, air, speeds, thrusts, force, torque);
    return -1;
}

void fgw_air_velocity(const fgw_model *model, int n, const double *raw, const double *thrusts, const double *wind,
                      double *air) {
    fgw_air_velocity_grouped(model, n, n, raw, thrusts, wind, air);
}

/* Subtract the downwash of the wakes of vehicles first .. last - 1 from their air velocities (rows of raw and
 * thrusts, air: n x 3 from the start of the world's arrays). */
static void add_downwash(const fgw_model *model, int first, int last, const double *raw, const double *thrusts,
                         double *air) {
    double wake_radius = sqrt(model->disk_area_total / PI) / sqrt(2.0);
    for (int j = first; j < last; ++j) { /* source */
        const double *t = thrusts + 4 * j, *source = raw + FG_RAW_WIDTH * j;
        double total = t[0] + t[1] + t[2] + t[3];
        total = total > 0.0 ? total : 0.0;
        double wake_speed = 2.0 * sqrt(total / (2.0 * model->air_density * model->disk_area_total));
        for (int i = first; i < last; ++i) { /* receiver */
            const double *receiver = raw + FG_RAW_WIDTH * i;
            double dz = source[FG_RAW_POSITION + 2] - receiver[FG_RAW_POSITION + 2];
            if (i == j || !(dz > 0.0)) {
                continue;
            }
            double radial = hypot(source[FG_RAW_POSITION] - receiver[FG_RAW_POSITION],
                                  source[FG_RAW_POSITION + 1] - receiver[FG_RAW_POSITION + 1]);
            double jet_radius = wake_radius + WAKE_SPREADING_RATE * dz;
            double spread = radial / jet_radius;
            air[3 * i + 2] -= wake_speed * (wake_radius / jet_radius) * exp(-(spread * spread));
        }
    }
}

void fgw_air_velocity_grouped(const fgw_model *model, int n, int group_size, const double *raw, const double *thrusts,
                              const double *wind, double *air) {
    for (int i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) {
            air[3 * i + k] = wind != NULL ? wind[k] : 0.0;
        }
    }
    if (!model->downwash || group_size < 2) {
        return;
    }
    for (int first = 0; first < n; first += group_size) {
        add_downwash(model, first, first + group_size < n ? first + group_size : n, raw, thrusts, air);
    }
}

void fgw_rotation(const double *q, double *r) {
    double d = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    double s = 2.0 / d;
    double xs = q[0] * s, ys = q[1] * s, zs = q[2] * s;
    double wx = q[3] * xs, wy = q[3] * ys, wz = q[3] * zs;
    double xx = q[0] * xs, xy = q[0] * ys, xz = q[0] * zs;
    double yy = q[1] * ys, yz = q[1] * zs, zz = q[2] * zs;
    r[0] = 1.0 - (yy + zz); r[1] = xy - wz;         r[2] = xz + wy;
    r[3] = xy + wz;         r[4] = 1.0 - (xx + zz); r[5] = yz - wx;
    r[6] = xz - wy;         r[7] = yz + wx;         r[8] = 1.0 - (xx + yy);
}

/* One packed row `out` (fgw_pack_states) from a raw row, the vehicle's rotor speeds and thrusts (4 each) and its
 * local air velocity (3, world; NULL for still air). */
static inline void pack_row(const double *row, const double *speeds, const double *thrusts, const double *air,
                            double *out) {
    const double *rotation = row + FG_RAW_ROTATION;
    memcpy(out, row, FG_ROWS_SHARED_HEAD * sizeof(double)); /* position, velocity, quaternion */
    to_body(rotation, row + FG_RAW_ANGULAR_VELOCITY, out + FG_PACKED_BODY_RATES);
    memcpy(out + FG_PACKED_ROTOR_SPEEDS, speeds, 4 * sizeof(double));
    memcpy(out + FG_PACKED_ROTOR_THRUSTS, thrusts, 4 * sizeof(double));
    to_body(rotation, row + FG_RAW_VELOCITY, out + FG_PACKED_AIRSPEED_BODY);
    if (air != NULL) {
        double air_body[3];
        to_body(rotation, air, air_body);
        for (int j = 0; j < 3; ++j) {
            out[FG_PACKED_AIRSPEED_BODY + j] -= air_body[j];
        }
    }
}

/* fgw_pack_states, cloned as a whole for the reasons substep_forces is. */
static FG_CLONED_FOR("fma") void pack_rows(int n, const double *raw, const double *speeds, const double *thrusts,
                                           const double *air, double *packed) {
    for (int i = 0; i < n; ++i) {
        pack_row(raw + FG_RAW_WIDTH * i, speeds + 4 * i, thrusts + 4 * i, air != NULL ? air + 3 * i : NULL,
                 packed + FG_PACKED_WIDTH * i);
    }
}

void fgw_pack_states(int n, const double *raw, const double *speeds, const double *thrusts, const double *air,
                     double *packed) {
    pack_rows(n, raw, speeds, thrusts, air, packed);
}
