#include "fg_rigid.h"

#include <math.h>
#include <string.h>

/* How far above its resting height a centre still counts as touching the ground, m. */
#define GROUND_CONTACT_SLACK_M 1e-9

size_t fgw_rigid_params_size(void) { return sizeof(fgw_rigid_params); }
size_t fgw_obstacle_size(void) { return sizeof(fgw_obstacle); }

/* Row-major body -> world matrix of a unit quaternion [x, y, z, w] (no renormalisation: the RK4 stages use it on
 * their slightly non-unit quaternions, as the model's equations are written). */
static inline void unit_rotation(const double *q, double *r) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    r[0] = 1.0 - 2.0 * (y * y + z * z);
    r[1] = 2.0 * (x * y - w * z);
    r[2] = 2.0 * (x * z + w * y);
    r[3] = 2.0 * (x * y + w * z);
    r[4] = 1.0 - 2.0 * (x * x + z * z);
    r[5] = 2.0 * (y * z - w * x);
    r[6] = 2.0 * (x * z - w * y);
    r[7] = 2.0 * (y * z + w * x);
    r[8] = 1.0 - 2.0 * (x * x + y * y);
}

/* out = R v. */
static inline void rotate(const double *r, const double *v, double *out) {
    for (int k = 0; k < 3; ++k) {
        out[k] = r[3 * k] * v[0] + r[3 * k + 1] * v[1] + r[3 * k + 2] * v[2];
    }
}

/* The RK4 stages run on the storage's blocks of BLOCK bodies transposed (fg_rigid.h): field k of the block's body b
 * at [k][b], so that the compiler can take several bodies through each operation in one vector instruction. Each
 * body's arithmetic is the same, operation for operation, as on its own. Every operation runs on all BLOCK lanes, a
 * fixed count the compiler unrolls whole: the lanes past the last body hold a body at rest (rest_lanes) and are
 * never read. */
#define BLOCK FGW_RIGID_BLOCK

/* One block of the body storage. */
typedef struct {
    double at[FGW_BODY_WIDTH][BLOCK];
} block_rows;

/* The body force (N, fields 0-2) and torque (N m, fields 3-5) of a block's bodies, transposed. */
typedef struct {
    double at[6][BLOCK];
} block_wrench;

/* The raw row fields that are no copy of a body state's (world angular velocity, rotation matrix:
 * FG_RAW_ANGULAR_VELOCITY on) of a block's bodies, transposed. */
#define FRAME_WIDTH (FG_RAW_WIDTH - FG_RAW_ANGULAR_VELOCITY)
typedef struct {
    double at[FRAME_WIDTH][BLOCK];
} block_frames;

/* d/dt of body b of a block under its body force and torque held, into column b of rate (all but the position
 * rates: block_derivative copies those). */
static inline void derivative(const fgw_rigid_params *params, const block_rows *state, const block_wrench *wrench,
                              int b, block_rows *rate) {
    const double *inertia = params->inertia;
    double q[4], w[3], r[9], force[3], world_force[3];
    for (int k = 0; k < 4; ++k) q[k] = state->at[FGW_BODY_QUATERNION + k][b];
    for (int k = 0; k < 3; ++k) {
        w[k] = state->at[FGW_BODY_RATES + k][b];
        force[k] = wrench->at[k][b];
    }
    unit_rotation(q, r);
    rotate(r, force, world_force);
    for (int k = 0; k < 3; ++k) {
        rate->at[FGW_BODY_VELOCITY + k][b] = world_force[k] / params->mass;
    }
    rate->at[FGW_BODY_VELOCITY + 2][b] -= params->gravity;
    /* q' = q (x) [w, 0] / 2 */
    rate->at[FGW_BODY_QUATERNION + 0][b] = 0.5 * (q[3] * w[0] + q[1] * w[2] - q[2] * w[1]);
    rate->at[FGW_BODY_QUATERNION + 1][b] = 0.5 * (q[3] * w[1] - q[0] * w[2] + q[2] * w[0]);
    rate->at[FGW_BODY_QUATERNION + 2][b] = 0.5 * (q[3] * w[2] + q[0] * w[1] - q[1] * w[0]);
    rate->at[FGW_BODY_QUATERNION + 3][b] = 0.5 * (-q[0] * w[0] - q[1] * w[1] - q[2] * w[2]);
    /* w' = I^-1 (tau - w x I w) */
    double momentum[3] = {inertia[0] * w[0], inertia[1] * w[1], inertia[2] * w[2]};
    double gyroscopic[3] = {w[1] * momentum[2] - w[2] * momentum[1], w[2] * momentum[0] - w[0] * momentum[2],
                            w[0] * momentum[1] - w[1] * momentum[0]};
    for (int k = 0; k < 3; ++k) {
        rate->at[FGW_BODY_RATES + k][b] = (wrench->at[3 + k][b] - gyroscopic[k]) / inertia[k];
    }
}

/* d/dt of a block's bodies. The position rates are the velocities, copied whole rows at a time. */
static inline void block_derivative(const fgw_rigid_params *params, const block_rows *state,
                                    const block_wrench *wrench, block_rows *rate) {
    memcpy(&rate->at[FGW_BODY_POSITION], &state->at[FGW_BODY_VELOCITY], 3 * sizeof rate->at[0]);
    for (int b = 0; b < BLOCK; ++b) {
        derivative(params, state, wrench, b, rate);
    }
}

/* stage = state + step rate, on a block's bodies. */
static inline void block_stage(const block_rows *state, double step, const block_rows *rate, block_rows *stage) {
    for (int k = 0; k < FGW_BODY_WIDTH; ++k) {
        for (int b = 0; b < BLOCK; ++b) {
            stage->at[k][b] = state->at[k][b] + step * rate->at[k][b];
        }
    }
}

/* After their RK4 step, a block's quaternions renormalised and, with a ground, the floor applied: a centre below
 * half_height put there and, if it was moving down, its velocity zeroed. */
static inline void block_finish(const fgw_rigid_params *params, block_rows *state) {
    double (*q)[BLOCK] = &state->at[FGW_BODY_QUATERNION];
    for (int b = 0; b < BLOCK; ++b) {
        double norm = sqrt(q[0][b] * q[0][b] + q[1][b] * q[1][b] + q[2][b] * q[2][b] + q[3][b] * q[3][b]);
        for (int k = 0; k < 4; ++k) q[k][b] /= norm;
    }
    if (!params->ground) {
        return;
    }
    double *height = state->at[FGW_BODY_POSITION + 2], (*v)[BLOCK] = &state->at[FGW_BODY_VELOCITY];
    for (int b = 0; b < BLOCK; ++b) {
        int below = height[b] < params->half_height, stopped = below && v[2][b] < 0.0;
        height[b] = below ? params->half_height : height[b];
        for (int k = 0; k < 3; ++k) v[k][b] = stopped ? 0.0 : v[k][b];
    }
}

/* One RK4 step of a block's bodies, in place, then block_finish. With AVX, four bodies per vector instruction. */
static FG_CLONED_FOR("avx") void block_step(const fgw_rigid_params *params, block_rows *state,
                                            const block_wrench *wrench) {
    double dt = params->dt, half = 0.5 * dt, sixth = dt / 6.0;
    block_rows k1, k2, k3, k4, stage;
    block_derivative(params, state, wrench, &k1);
    block_stage(state, half, &k1, &stage);
    block_derivative(params, &stage, wrench, &k2);
    block_stage(state, half, &k2, &stage);
    block_derivative(params, &stage, wrench, &k3);
    block_stage(state, dt, &k3, &stage);
    block_derivative(params, &stage, wrench, &k4);
    for (int k = 0; k < FGW_BODY_WIDTH; ++k) {
        for (int b = 0; b < BLOCK; ++b) {
            state->at[k][b] += sixth * (k1.at[k][b] + 2.0 * k2.at[k][b] + 2.0 * k3.at[k][b] + k4.at[k][b]);
        }
    }
    block_finish(params, state);
}

/* The rotation matrix R of a block's quaternions and their world angular velocity R w_b. With AVX, four bodies per
 * vector instruction. */
static FG_CLONED_FOR("avx") void block_read(const block_rows *state, block_frames *frames) {
    for (int b = 0; b < BLOCK; ++b) {
        double q[4], w[3], r[9], omega[3];
        for (int k = 0; k < 4; ++k) q[k] = state->at[FGW_BODY_QUATERNION + k][b];
        for (int k = 0; k < 3; ++k) w[k] = state->at[FGW_BODY_RATES + k][b];
        unit_rotation(q, r);
        rotate(r, w, omega);
        for (int k = 0; k < 3; ++k) frames->at[k][b] = omega[k];
        for (int k = 0; k < 9; ++k) frames->at[FG_RAW_ROTATION - FG_RAW_ANGULAR_VELOCITY + k][b] = r[k];
    }
}

size_t fgw_rigid_bodies_length(int n) {
    return (size_t)((n + BLOCK - 1) / BLOCK) * FGW_BODY_WIDTH * BLOCK;
}

/* Lanes `first` on of a block at rest at the origin, unrotated. */
static void rest_lanes(block_rows *block, int first) {
    for (int b = first; b < BLOCK; ++b) {
        for (int k = 0; k < FGW_BODY_WIDTH; ++k) block->at[k][b] = 0.0;
        block->at[FGW_BODY_QUATERNION + 3][b] = 1.0;
    }
}

void fgw_rigid_clear(int n, double *bodies) {
    block_rows *blocks = (block_rows *)bodies;
    for (int first = 0; first < n; first += BLOCK) {
        rest_lanes(&blocks[first / BLOCK], 0);
    }
}

void fgw_rigid_place(int n, double *bodies, int count, const int64_t *indices, const double *positions,
                     const double *quaternions) {
    block_rows *blocks = (block_rows *)bodies;
    for (int k = 0; k < count; ++k) {
        int64_t i = indices[k];
        if (i < 0 || i >= n) {
            continue; /* (Python checks the indices; a stray one writes nothing) */
        }
        block_rows *block = &blocks[i / BLOCK];
        int b = (int)(i % BLOCK);
        for (int f = 0; f < FGW_BODY_WIDTH; ++f) block->at[f][b] = 0.0;
        for (int a = 0; a < 3; ++a) block->at[FGW_BODY_POSITION + a][b] = positions[3 * k + a];
        for (int a = 0; a < 4; ++a) block->at[FGW_BODY_QUATERNION + a][b] = quaternions[4 * k + a];
    }
}

#if FG_RAW_POSITION != FGW_BODY_POSITION || FG_RAW_VELOCITY != FGW_BODY_VELOCITY || \
    FG_RAW_QUATERNION != FGW_BODY_QUATERNION || FG_RAW_ANGULAR_VELOCITY != FGW_BODY_RATES
#error "a raw row starts as a body's state: position, velocity, quaternion (store_raw copies them whole)"
#endif

/* The raw rows of the count bodies of a block whose first body is `first`: the head of each body's state
 * (position, velocity, quaternion: the raw rows' layout) and the block's frames. */
static void store_raw(const block_rows *block, int first, int count, const block_frames *frames, double *raw) {
    for (int b = 0; b < count; ++b) {
        double *row = raw + (size_t)(first + b) * FG_RAW_WIDTH;
        for (int k = 0; k < FG_RAW_ANGULAR_VELOCITY; ++k) row[k] = block->at[k][b];
        for (int k = 0; k < FRAME_WIDTH; ++k) row[FG_RAW_ANGULAR_VELOCITY + k] = frames->at[k][b];
    }
}

/* The block of the count bodies from body `first` on: one RK4 step in place, its lanes past count back at rest and,
 * with raw, their raw rows. */
static void step_block(const fgw_rigid_params *params, int first, int count, block_rows *block, const double *force,
                       const double *torque, double *raw) {
    block_wrench wrench;
    for (int b = 0; b < count; ++b) {
        for (int k = 0; k < 3; ++k) {
            wrench.at[k][b] = force[3 * (first + b) + k];
            wrench.at[3 + k][b] = torque[3 * (first + b) + k];
        }
    }
    for (int b = count; b < BLOCK; ++b) { /* the bodies at rest of a short block's lanes past count */
        for (int k = 0; k < 6; ++k) wrench.at[k][b] = 0.0;
    }
    block_step(params, block, &wrench);
    if (count < BLOCK) {
        rest_lanes(block, count); /* (gravity moved them) */
    }
    if (raw != NULL) {
        block_frames frames;
        block_read(block, &frames);
        store_raw(block, first, count, &frames, raw);
    }
}

void fgw_rigid_step(const fgw_rigid_params *params, int n, double *bodies, const double *force, const double *torque,
                    double *raw) {
    block_rows *blocks = (block_rows *)bodies;
    for (int first = 0; first < n; first += BLOCK) {
        step_block(params, first, n - first < BLOCK ? n - first : BLOCK, &blocks[first / BLOCK], force, torque, raw);
    }
}

void fgw_rigid_read(int n, const double *bodies, double *raw) {
    const block_rows *blocks = (const block_rows *)bodies;
    for (int first = 0; first < n; first += BLOCK) {
        block_frames frames;
        block_read(&blocks[first / BLOCK], &frames);
        store_raw(&blocks[first / BLOCK], first, n - first < BLOCK ? n - first : BLOCK, &frames, raw);
    }
}

static double clamp(double x, double low, double high) { return x < low ? low : (x > high ? high : x); }

/* Whether a vehicle cylinder (centre p, radius r, half height h) touches the obstacle. */
static int touches(const fgw_obstacle *obstacle, const double *p, double r, double h) {
    const double *d = obstacle->data;
    double low = p[2] - h, high = p[2] + h;
    switch (obstacle->shape) {
    case FGW_BOX:
        return hypot(p[0] - clamp(p[0], d[0], d[3]), p[1] - clamp(p[1], d[1], d[4])) <= r && low <= d[5] && high >= d[2];
    case FGW_CYLINDER:
        return hypot(p[0] - d[0], p[1] - d[1]) <= r + d[2] && low <= d[4] && high >= d[3];
    default: { /* sphere */
        double horizontal = hypot(p[0] - d[0], p[1] - d[1]) - r, vertical = fabs(p[2] - d[2]) - h;
        return hypot(horizontal > 0.0 ? horizontal : 0.0, vertical > 0.0 ? vertical : 0.0) <= d[3];
    }
    }
}

/* Body i's position (3, m) out of the storage. */
static void body_position(const double *bodies, int i, double *position) {
    const block_rows *block = (const block_rows *)bodies + i / BLOCK;
    for (int a = 0; a < 3; ++a) position[a] = block->at[FGW_BODY_POSITION + a][i % BLOCK];
}

int fgw_rigid_contacts(const fgw_rigid_params *params, int n, int group_size, const double *bodies, int i,
                       const fgw_obstacle *obstacles, int obstacle_count, int *kinds, int *others) {
    double p[3];
    body_position(bodies, i, p);
    double r = params->radius, h = params->half_height;
    int count = 0;
    if (params->ground && p[2] <= h + GROUND_CONTACT_SLACK_M) {
        kinds[count] = FGW_CONTACT_GROUND;
        others[count++] = -1;
    }
    for (int k = 0; k < obstacle_count; ++k) {
        if (touches(obstacles + k, p, r, h)) {
            kinds[count] = FGW_CONTACT_OBSTACLE;
            others[count++] = k;
        }
    }
    if (!params->vehicle_contacts || group_size == 1) { /* no other vehicle to touch (a vector env's one per env) */
        return count;
    }
    int first = i - i % group_size, last = first + group_size < n ? first + group_size : n;
    for (int j = first; j < last; ++j) {
        double q[3];
        body_position(bodies, j, q);
        if (j != i && hypot(p[0] - q[0], p[1] - q[1]) <= 2.0 * r && fabs(p[2] - q[2]) <= 2.0 * h) {
            kinds[count] = FGW_CONTACT_VEHICLE;
            others[count++] = j;
        }
    }
    return count;
}
