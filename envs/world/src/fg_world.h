/* Per-substep arithmetic of the physics world for n identical quads (envs/world/world.py, rotors.py, wind.py;
 * world.py documents the effect models): motor lag, thrust, ground effect, the body wrench, drag, downwash,
 * Dryden wind, state packing.
 * Both backends use it inside the C tick loop (loop/); MotorBank and WindField call it through ctypes (kernel.py).
 * It is compiled once, with the analytic backend's rigid-body model (fg_rigid.h), into the loop's extension module
 * _tick_loop, which exports the FG_API functions below and which kernel.py opens with ctypes (README.md, "C
 * boundary").
 *
 * SI units; world ENU, body FLU; quaternions [x, y, z, w] body -> world. Arrays are row-major
 * float64, one row per vehicle: raw rows of FG_RAW_WIDTH and packed rows of FG_PACKED_WIDTH doubles
 * (fg_boundary.h). No allocation, statics, globals or I/O.
 */
#ifndef FG_WORLD_H
#define FG_WORLD_H

#include <stddef.h>
#include <stdint.h>

#include "fg_boundary.h"

/* The version of this interface (the structs below and the functions' meaning); kernel.py mirrors it. */
#define FGW_ABI_VERSION 3u

/* What formation_gym/c_libraries.py checks at load (fg_boundary.h): the ABI version, the size of every struct
 * Python mirrors, and the row widths compiled in. */
FG_API uint32_t fgw_abi_version(void);
FG_API size_t fgw_rotor_params_size(void);
FG_API size_t fgw_model_size(void);
FG_API size_t fgw_wind_size(void);
FG_API size_t fgw_raw_width(void);
FG_API size_t fgw_packed_width(void);

/* What the motors of every vehicle share (rotors.py MotorBank). */
typedef struct {
    double lag_gain;            /* 1 - exp(-dt / tau) of the first-order motor lag, per step */
    double max_rotor_speed;     /* command clamp, rad/s */
    double thrust_coefficient;  /* k_F, N / (rad/s)^2 */
} fgw_rotor_params;

/* Rotor thrusts T_i = (k_F w_i) w_i, times factor_i when factor is not NULL (ground effect).
 * speeds, factor, thrusts: n x 4. */
FG_API void fgw_thrusts(const fgw_rotor_params *params, int n, const double *speeds, const double *factor,
                        double *thrusts);

/* The packed vehicle states (n x 24, envs/world/states.py layout) from the backend rows
 * raw (n x 22: position, velocity, quaternion, world angular velocity, R row-major), the rotor
 * speeds and thrusts (n x 4) and the local air velocity air (n x 3 world, NULL for still air):
 * [position velocity quaternion | R^T w | speeds | thrusts | R^T v - R^T air].
 * Each R^T x sums its products with fused multiply-adds in index order, as NumPy's matmul does
 * here (so the states are bit-identical to the NumPy formulation this replaced). */
FG_API void fgw_pack_states(int n, const double *raw, const double *speeds, const double *thrusts, const double *air,
                            double *packed);

/* Everything the substep arithmetic needs about the airframe and the switched-on effects (world.py World). */
typedef struct {
    fgw_rotor_params rotors;
    double thrust_to_wrench[16];   /* row-major: (T, tau_x, tau_y, tau_z) = M (T_1, T_2, T_3, T_4), N and N*m */
    double rotor_offsets[12];      /* hub positions, body FLU, m, one row per rotor */
    double rotor_radius;           /* R, m */
    double drag_area[3];           /* C_d A along body x, y, z, m^2 */
    double rotor_drag_coefficient; /* k_d, N/(m/s)/(rad/s) per rotor */
    double air_density;            /* rho, kg/m^3 */
    double disk_area_total;        /* summed disk area of one vehicle, m^2 */
    int ground_effect, body_drag, rotor_drag, downwash;
} fgw_model;

/* Dryden wind (wind.py WindField): per world axis a discrete shaping filter of order 1 or 2,
 * x <- A x + B n, y = C x, and the wind mean + sigma y. State: 3 x 2 doubles. */
typedef struct {
    double mean[3];   /* m/s, world ENU */
    double sigma[3];  /* m/s */
    int order[3];     /* 1 or 2 */
    double a[3][4];   /* row-major 2 x 2 (order 1: a[k][0]) */
    double b[3][2];
    double c[3][2];
} fgw_wind;

/* One substep of the Dryden filters under the unit-variance noise (3); the wind velocity (3) after it. */
FG_API void fgw_wind_step(const fgw_wind *wind, double *state, const double *noise, double *velocity);

/* The wind velocity (3) of the filter state. */
FG_API void fgw_wind_output(const fgw_wind *wind, const double *state, double *velocity);

/* Ground-effect thrust factors (n x 4) at the rows raw (Cheeseman-Bennett, capped at a hub height of R/2). */
FG_API void fgw_ground_factor(const fgw_model *model, int n, const double *raw, double *factor);

/* Before a rigid-body substep: the motors one step toward the commands clamped to [0, max] (first-order lag,
 * then fgw_thrusts with the ground effect from the rows raw when on), then the body force (n x 3: drag x,
 * drag y, total thrust + drag z) and the body torque (n x 3), body FLU, with drag on the airspeed R^T (v - air)
 * (air: n x 3 world, NULL for still air). Row i of the commands starts at commands + i * row_stride (doubles).
 * Returns -1, or the flat index of the first non-finite command; then nothing is written. */
FG_API int fgw_substep_forces(const fgw_model *model, int n, const double *raw, const double *commands,
                              ptrdiff_t row_stride, const double *air, double *speeds, double *thrusts, double *force,
                              double *torque);

/* The local air velocity at each vehicle (n x 3, world ENU): wind (3, NULL for none) plus the downwash of the
 * others' wakes (when on) from their positions and thrusts (world.py documents the wake model). */
FG_API void fgw_air_velocity(const fgw_model *model, int n, const double *raw, const double *thrusts,
                             const double *wind, double *air);

/* fgw_air_velocity for n vehicles in groups of group_size (which divides n; vehicle i is in group i / group_size):
 * a wake reaches only the vehicles of its source's group, so each group's air is that of fgw_air_velocity on the
 * group alone, bit for bit (fgw_air_velocity is this with one group). Not exported: the tick loop, in the same
 * binary, calls it; Python calls fgw_air_velocity group by group. */
void fgw_air_velocity_grouped(const fgw_model *model, int n, int group_size, const double *raw, const double *thrusts,
                              const double *wind, double *air);

/* The row-major body -> world matrix (9) of a quaternion [x, y, z, w], as Bullet's btMatrix3x3::setRotation.
 * Not exported: only the tick loop, in the same binary, calls it. */
void fgw_rotation(const double *quaternion, double *matrix);

#endif
