/* The noisy state estimate the flight controller flies on when sensor noise is on (envs/sensors/estimate.py
 * documents the error processes and their levels, from the thesis avionics). It is the world tick loop's
 * estimator hook (fg_estimator_fn, fg_boundary.h): before every controller tick it turns the n true packed rows
 * into estimate rows, one vehicle at a time, each from its own random stream.
 *
 * Random numbers. Each vehicle owns a xoshiro256** generator (Blackman and Vigna, "Scrambled linear pseudorandom
 * number generators", ACM TOMS 2021), whose 256-bit state a reset fills from the vehicle's 64-bit seed with four
 * outputs of splitmix64 (Steele, Lea and Flood, OOPSLA 2014). A uniform double in [0, 1) is the generator's top 53
 * bits times 2^-53. Normals come from Marsaglia's polar method (Marsaglia and Bray, SIAM Review 1964): u, v
 * uniform in [-1, 1), redrawn until 0 < s = u^2 + v^2 < 1, give two independent standard normals
 * u sqrt(-2 ln s / s) and v sqrt(-2 ln s / s); the second is kept for the next draw. Only integer arithmetic, IEEE
 * multiply, add, divide, sqrt and libm's log are used: the same seed gives the same stream bit for bit on every
 * machine whose libm rounds log alike, and no state is global.
 *
 * SI units; world ENU, body FLU; quaternions [x, y, z, w] body -> world. No allocation, statics, globals or I/O.
 */
#ifndef FG_SENSORS_H
#define FG_SENSORS_H

#include <stddef.h>
#include <stdint.h>

#include "fg_boundary.h"

/* The version of this interface (the structs below and the functions' meaning); envs/sensors/kernel.py mirrors it. */
#define FGS_ABI_VERSION 1u

/* The error processes of every vehicle, per controller tick (envs/sensors/estimate.py fills it from a SensorSuite).
 * A Gauss-Markov process x <- a x + sigma sqrt(1 - a^2) n has stationary std sigma and decay a = exp(-step / tau). */
typedef struct {
    int32_t gps_period_ticks;  /* ticks from one GPS fix to the next (position and velocity held in between) */
    int32_t reserved;          /* always 0 */
    double gps_decay;          /* a of the horizontal position error, per fix */
    double gps_sigma;          /* its std per horizontal axis, m */
    double gps_velocity_sigma; /* white velocity error per axis at each fix, m/s */
    double baro_sigma;         /* white altitude error per tick, m */
    double baro_drift_decay;   /* a of the barometric drift, per tick */
    double baro_drift_sigma;   /* its std, m */
    double attitude_decay;     /* a of the AHRS attitude error, per tick */
    double attitude_sigma;     /* its std per body axis, rad */
    double gyro_sigma;         /* white body-rate error per axis per tick, rad/s */
    double gyro_bias_sigma;    /* std of the constant body-rate bias per axis, drawn at each reset, rad/s */
} fgs_params;

/* One vehicle's random stream and error state. */
typedef struct {
    uint64_t random[4];       /* xoshiro256** state */
    double spare_normal;      /* the polar method's second normal, when has_spare */
    int32_t has_spare;
    int32_t reserved;         /* always 0 */
    int64_t ticks;            /* estimates made since the reset */
    double gps_error[2];      /* horizontal position error, world x, y, m */
    double baro_drift;        /* m */
    double attitude_error[3]; /* small rotation about body x, y, z, rad */
    double gyro_bias[3];      /* rad/s */
    double held_position[2];  /* the last GPS fix, world x, y, m */
    double held_velocity[3];  /* its velocity, world ENU, m/s */
} fgs_vehicle;

/* The context of fgs_estimate: n vehicles sharing one set of error levels (owned by the Python NoisyEstimator). */
typedef struct {
    int32_t n;
    int32_t reserved; /* always 0 */
    const fgs_params *params;
    fgs_vehicle *vehicles;
} fgs_bank;

/* What formation_gym/c_libraries.py checks at load (fg_boundary.h). */
FG_API uint32_t fgs_abi_version(void);
FG_API size_t fgs_params_size(void);
FG_API size_t fgs_vehicle_size(void);
FG_API size_t fgs_bank_size(void);
FG_API size_t fgs_packed_width(void);

/* A new episode for one vehicle: its generator seeded from `seed`, then its stationary errors drawn in this order:
 * GPS position error (x, y), barometric drift, attitude error (x, y, z), gyro bias (x, y, z); no GPS fix yet. */
FG_API void fgs_reset(const fgs_params *params, fgs_vehicle *vehicle, uint64_t seed);

/* The estimator hook, with `context` an fgs_bank: per vehicle, in this order of draws, a GPS fix every
 * gps_period_ticks ticks from the first (the position error steps: x, y; the velocity error: x, y, z, added to the
 * true velocity and held), then the barometric drift steps and the white altitude error is drawn, the attitude
 * error steps (x, y, z) and the white gyro error is drawn (x, y, z). The estimate: the held fix's x, y; the true
 * altitude plus drift and white error; the held velocity; the true quaternion times the error rotation
 * [e/2, 1] / |[e/2, 1]| (applied in the body frame); the true body rates plus bias and white error. */
FG_API fg_estimator_fn fgs_estimate;

#endif
