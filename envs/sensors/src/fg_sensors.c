#include "fg_sensors.h"

#include <math.h>
#include <string.h>

uint32_t fgs_abi_version(void) { return FGS_ABI_VERSION; }
size_t fgs_params_size(void) { return sizeof(fgs_params); }
size_t fgs_vehicle_size(void) { return sizeof(fgs_vehicle); }
size_t fgs_bank_size(void) { return sizeof(fgs_bank); }
size_t fgs_packed_width(void) { return FG_PACKED_WIDTH; }

static uint64_t rotate_left(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

/* splitmix64: the next output of the counter stream at *counter. */
static uint64_t splitmix64(uint64_t *counter) {
    uint64_t z = (*counter += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* xoshiro256**: the next 64 random bits. */
static uint64_t next_bits(fgs_vehicle *vehicle) {
    uint64_t *s = vehicle->random;
    uint64_t result = rotate_left(s[1] * 5, 7) * 9;
    uint64_t shifted = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= shifted;
    s[3] = rotate_left(s[3], 45);
    return result;
}

/* Uniform in [-1, 1): the top 53 bits as a fraction of 2^53, doubled, minus 1 (exact). */
static double symmetric_uniform(fgs_vehicle *vehicle) {
    return (double)(next_bits(vehicle) >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* A standard normal (Marsaglia's polar method, the spare kept for the next call). */
static double normal(fgs_vehicle *vehicle) {
    if (vehicle->has_spare) {
        vehicle->has_spare = 0;
        return vehicle->spare_normal;
    }
    double u, v, s;
    do {
        u = symmetric_uniform(vehicle);
        v = symmetric_uniform(vehicle);
        s = u * u + v * v;
    } while (!(s > 0.0 && s < 1.0));
    double factor = sqrt(-2.0 * log(s) / s);
    vehicle->spare_normal = v * factor;
    vehicle->has_spare = 1;
    return u * factor;
}

/* One step of a stationary Gauss-Markov process x <- a x + sigma sqrt(1 - a^2) n. */
static double gauss_markov(fgs_vehicle *vehicle, double x, double decay, double sigma) {
    return decay * x + sigma * sqrt(1.0 - decay * decay) * normal(vehicle);
}

void fgs_reset(const fgs_params *params, fgs_vehicle *vehicle, uint64_t seed) {
    memset(vehicle, 0, sizeof *vehicle);
    uint64_t counter = seed;
    for (int k = 0; k < 4; ++k) {
        vehicle->random[k] = splitmix64(&counter);
    }
    for (int k = 0; k < 2; ++k) {
        vehicle->gps_error[k] = params->gps_sigma * normal(vehicle);
    }
    vehicle->baro_drift = params->baro_drift_sigma * normal(vehicle);
    for (int k = 0; k < 3; ++k) {
        vehicle->attitude_error[k] = params->attitude_sigma * normal(vehicle);
    }
    for (int k = 0; k < 3; ++k) {
        vehicle->gyro_bias[k] = params->gyro_bias_sigma * normal(vehicle);
    }
}

/* out = a (x) b, Hamilton product of scalar-last quaternions. */
static void quaternion_product(const double *a, const double *b, double *out) {
    out[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
    out[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
    out[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
    out[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

static void estimate_vehicle(const fgs_params *params, fgs_vehicle *vehicle, const double *row, double *out) {
    memcpy(out, row, FG_PACKED_WIDTH * sizeof(double));
    if (vehicle->ticks % params->gps_period_ticks == 0) {
        for (int k = 0; k < 2; ++k) {
            vehicle->gps_error[k] = gauss_markov(vehicle, vehicle->gps_error[k], params->gps_decay, params->gps_sigma);
            vehicle->held_position[k] = row[FG_PACKED_POSITION + k] + vehicle->gps_error[k];
        }
        for (int k = 0; k < 3; ++k) {
            vehicle->held_velocity[k] = row[FG_PACKED_VELOCITY + k] + params->gps_velocity_sigma * normal(vehicle);
        }
    }
    vehicle->ticks += 1;
    vehicle->baro_drift = gauss_markov(vehicle, vehicle->baro_drift, params->baro_drift_decay, params->baro_drift_sigma);
    double altitude = row[FG_PACKED_POSITION + 2] + vehicle->baro_drift + params->baro_sigma * normal(vehicle);
    double error[4] = {0.0, 0.0, 0.0, 1.0};
    for (int k = 0; k < 3; ++k) {
        vehicle->attitude_error[k] =
            gauss_markov(vehicle, vehicle->attitude_error[k], params->attitude_decay, params->attitude_sigma);
        error[k] = 0.5 * vehicle->attitude_error[k];
    }
    double norm = sqrt(error[0] * error[0] + error[1] * error[1] + error[2] * error[2] + error[3] * error[3]);
    for (int k = 0; k < 4; ++k) {
        error[k] /= norm;
    }
    out[FG_PACKED_POSITION] = vehicle->held_position[0];
    out[FG_PACKED_POSITION + 1] = vehicle->held_position[1];
    out[FG_PACKED_POSITION + 2] = altitude;
    memcpy(out + FG_PACKED_VELOCITY, vehicle->held_velocity, 3 * sizeof(double));
    quaternion_product(row + FG_PACKED_QUATERNION, error, out + FG_PACKED_QUATERNION);
    for (int k = 0; k < 3; ++k) {
        out[FG_PACKED_BODY_RATES + k] =
            row[FG_PACKED_BODY_RATES + k] + vehicle->gyro_bias[k] + params->gyro_sigma * normal(vehicle);
    }
}

void fgs_estimate(void *context, const double *rows, double *estimates) {
    const fgs_bank *bank = context;
    for (int i = 0; i < bank->n; ++i) {
        estimate_vehicle(bank->params, bank->vehicles + i, rows + (size_t)i * FG_PACKED_WIDTH,
                         estimates + (size_t)i * FG_PACKED_WIDTH);
    }
}
