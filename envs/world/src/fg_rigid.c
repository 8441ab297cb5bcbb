#include "fg_rigid.h"

#include <math.h>
#include <string.h>

/* How far above its resting height a centre still counts as touching the ground, m. */
#define GROUND_CONTACT_SLACK_M 1e-9

size_t fgw_rigid_params_size(void) { return sizeof(fgw_rigid_params); }
size_t fgw_obstacle_size(void) { return sizeof(fgw_obstacle); }

/* Row-major body -> world matrix of a unit quaternion [x, y, z, w] (no renormalisation: the RK4 stages use it on
 * their slightly non-unit quaternions, as the model's equations are written). */
static void unit_rotation(const double *q, double *r) {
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
static void rotate(const double *r, const double *v, double *out) {
    for (int k = 0; k < 3; ++k) {
        out[k] = r[3 * k] * v[0] + r[3 * k + 1] * v[1] + r[3 * k + 2] * v[2];
    }
}

/* d/dt of one body row under the body force and torque held. */
static void derivative(const fgw_rigid_params *params, const double *state, const double *force, const double *torque,
                       double *rate) {
    const double *q = state + FGW_BODY_QUATERNION, *w = state + FGW_BODY_RATES, *inertia = params->inertia;
    double r[9];
    unit_rotation(q, r);
    memcpy(rate + FGW_BODY_POSITION, state + FGW_BODY_VELOCITY, 3 * sizeof(double));
    double world_force[3];
    rotate(r, force, world_force);
    for (int k = 0; k < 3; ++k) {
        rate[FGW_BODY_VELOCITY + k] = world_force[k] / params->mass;
    }
    rate[FGW_BODY_VELOCITY + 2] -= params->gravity;
    /* q' = q (x) [w, 0] / 2 */
    double *dq = rate + FGW_BODY_QUATERNION;
    dq[0] = 0.5 * (q[3] * w[0] + q[1] * w[2] - q[2] * w[1]);
    dq[1] = 0.5 * (q[3] * w[1] - q[0] * w[2] + q[2] * w[0]);
    dq[2] = 0.5 * (q[3] * w[2] + q[0] * w[1] - q[1] * w[0]);
    dq[3] = 0.5 * (-q[0] * w[0] - q[1] * w[1] - q[2] * w[2]);
    /* w' = I^-1 (tau - w x I w) */
    double momentum[3] = {inertia[0] * w[0], inertia[1] * w[1], inertia[2] * w[2]};
    double gyroscopic[3] = {w[1] * momentum[2] - w[2] * momentum[1], w[2] * momentum[0] - w[0] * momentum[2],
                            w[0] * momentum[1] - w[1] * momentum[0]};
    for (int k = 0; k < 3; ++k) {
        rate[FGW_BODY_RATES + k] = (torque[k] - gyroscopic[k]) / inertia[k];
    }
}

static void step_body(const fgw_rigid_params *params, double *state, const double *force, const double *torque) {
    double dt = params->dt, half = 0.5 * dt;
    double k1[FGW_BODY_WIDTH], k2[FGW_BODY_WIDTH], k3[FGW_BODY_WIDTH], k4[FGW_BODY_WIDTH], stage[FGW_BODY_WIDTH];
    derivative(params, state, force, torque, k1);
    for (int k = 0; k < FGW_BODY_WIDTH; ++k) stage[k] = state[k] + half * k1[k];
    derivative(params, stage, force, torque, k2);
    for (int k = 0; k < FGW_BODY_WIDTH; ++k) stage[k] = state[k] + half * k2[k];
    derivative(params, stage, force, torque, k3);
    for (int k = 0; k < FGW_BODY_WIDTH; ++k) stage[k] = state[k] + dt * k3[k];
    derivative(params, stage, force, torque, k4);
    double sixth = dt / 6.0;
    for (int k = 0; k < FGW_BODY_WIDTH; ++k) {
        state[k] += sixth * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]);
    }
    double *q = state + FGW_BODY_QUATERNION;
    double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 4; ++k) q[k] /= norm;
    if (params->ground && state[FGW_BODY_POSITION + 2] < params->half_height) {
        state[FGW_BODY_POSITION + 2] = params->half_height;
        if (state[FGW_BODY_VELOCITY + 2] < 0.0) {
            memset(state + FGW_BODY_VELOCITY, 0, 3 * sizeof(double));
        }
    }
}

void fgw_rigid_step(const fgw_rigid_params *params, int n, double *bodies, const double *force, const double *torque) {
    for (int i = 0; i < n; ++i) {
        step_body(params, bodies + (size_t)i * FGW_BODY_WIDTH, force + 3 * i, torque + 3 * i);
    }
}

void fgw_rigid_read(int n, const double *bodies, double *raw) {
    for (int i = 0; i < n; ++i) {
        const double *state = bodies + (size_t)i * FGW_BODY_WIDTH;
        double *row = raw + (size_t)i * FG_RAW_WIDTH;
        memcpy(row + FG_RAW_POSITION, state + FGW_BODY_POSITION, 3 * sizeof(double));
        memcpy(row + FG_RAW_VELOCITY, state + FGW_BODY_VELOCITY, 3 * sizeof(double));
        memcpy(row + FG_RAW_QUATERNION, state + FGW_BODY_QUATERNION, 4 * sizeof(double));
        unit_rotation(state + FGW_BODY_QUATERNION, row + FG_RAW_ROTATION);
        rotate(row + FG_RAW_ROTATION, state + FGW_BODY_RATES, row + FG_RAW_ANGULAR_VELOCITY);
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

int fgw_rigid_contacts(const fgw_rigid_params *params, int n, int group_size, const double *bodies, int i,
                       const fgw_obstacle *obstacles, int obstacle_count, int *kinds, int *others) {
    const double *p = bodies + (size_t)i * FGW_BODY_WIDTH + FGW_BODY_POSITION;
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
    int first = i - i % group_size, last = first + group_size < n ? first + group_size : n;
    for (int j = first; j < last && params->vehicle_contacts; ++j) {
        const double *q = bodies + (size_t)j * FGW_BODY_WIDTH + FGW_BODY_POSITION;
        if (j != i && hypot(p[0] - q[0], p[1] - q[1]) <= 2.0 * r && fabs(p[2] - q[2]) <= 2.0 * h) {
            kinds[count] = FGW_CONTACT_VEHICLE;
            others[count++] = j;
        }
    }
    return count;
}
