/* Per-tick energy arithmetic of n identical quads (envs/energy: inflow.py, momentum.py, bldc.py, battery.py, meter.py).
 *
 * SI units; rotor arrays are n x 4 row-major float64 (inputs with a row stride in doubles), vehicle arrays n.
 * No allocation, statics, globals or I/O: plain ctypes calls, or a function pointer (fge_meter_tick) that the
 * world's C tick loop calls after every tick. Compiled without FMA contraction, so results do not depend on the
 * machine's vector units.
 */
#ifndef FG_ENERGY_H
#define FG_ENERGY_H

#include <stddef.h>
#include <stdint.h>

#include "fg_boundary.h"

/* The version of this interface (the structs below and the functions' meaning); kernel.py mirrors it. */
#define FGE_ABI_VERSION 2u

/* What formation_gym/c_libraries.py checks at load (fg_boundary.h): the ABI version and the size of every
 * struct Python mirrors. */
FG_API uint32_t fge_abi_version(void);
FG_API size_t fge_power_params_size(void);
FG_API size_t fge_battery_params_size(void);
FG_API size_t fge_meter_size(void);

/* Rows of the per-rotor work buffer (each `count` doubles, count = 4 n for a fleet). */
enum { FGE_X, FGE_MU, FGE_LAMBDA, FGE_FLOOR, FGE_ARG, FGE_IDEAL, FGE_PARASITE, FGE_SHAFT, FGE_CURRENT, FGE_VOLTAGE, FGE_ROWS };

/* Power model ids (models.py EnergyModelId). */
enum { FGE_MOMENTUM = 0, FGE_BLDC = 1 };

/* What a power model needs (momentum.py MomentumParams, bldc.py BldcParams, inflow.py AeroParams). */
typedef struct {
    int model;                   /* FGE_MOMENTUM or FGE_BLDC */
    int forward_flight;          /* 1: Glauert with the in-plane airspeed, 0: axial closed form */
    double inv_two_rho_area;     /* 1 / (2 rho A), m^2/kg... (T * this = v_h^2, (m/s)^2 per N) */
    double loss_factor;          /* momentum: 1/FM - 1 */
    double inv_drive_efficiency; /* momentum: 1 / (eta_motor eta_ESC); bldc: 1 / eta_ESC */
    double torque_coefficient;   /* bldc: k_M, N*m/(rad/s)^2 */
    double motor_kv;             /* bldc: K_v, rad/s/V */
    double winding_resistance;   /* bldc: R, ohm */
    double no_load_current;      /* bldc: I_0, A */
    double avionics_power;       /* P_avionics, W */
    double parasite_per_rotor;   /* rho C_d A / 8: a body drag the world does not apply, per rotor, W/(m/s)^3 */
    double profile_rise;         /* momentum: (1/FM - kappa) k lambda_h^2, the profile rise per MU^2 (momentum.py) */
} fge_power_params;

/* One pack (battery.py Battery); the OCV table has `points` strictly rising SOC breakpoints. */
typedef struct {
    int points;
    const double *soc_points;      /* SOC breakpoints, 0 .. 1 */
    const double *pack_ocv_points; /* pack open-circuit voltage at each breakpoint, V */
    double four_resistance;        /* 4 R, ohm */
    double minus_resistance;       /* -R, ohm */
    double inv_charge;             /* 1 / C, 1/(A*s) */
    double empty_soc;              /* 1 - usable fraction */
    double cutoff_voltage;         /* n_cells * cut-off cell voltage, V */
} fge_battery_params;

/* Axial inflow for `count` rotors from work rows X (and MU): LAMBDA is the closed axial root. Returns 1 when the
 * Glauert iteration must run (mu given, no NaN in MU and max(MU) > 1e-6), having then clipped LAMBDA to its upper
 * bound and FLOOR, and written ARG (the first log argument); otherwise 0. */
FG_API int fge_inflow_start(int count, int has_mu, double *work);

/* One Newton step on Glauert's equation in log form; ARG must hold log(ARG). Updates LAMBDA and ARG. */
FG_API void fge_inflow_newton(int count, double *work);

/* The inflow LAMBDA of `count` rotors from X (and MU): fge_inflow_start, then its Newton steps when it asks. */
FG_API void fge_inflow_solve(int count, int has_mu, double *work);

/* Pi = X + LAMBDA into ratio (count), after the inflow is solved. */
FG_API void fge_inflow_ratio(int count, const double *work, double *ratio);

/* Electrical power of each of n vehicles into power (n, W) from the rotor thrusts, rotor speeds (n x 4, N and
 * rad/s) and body airspeed (n x 3, m/s, FLU); the per-rotor rows (IDEAL, PARASITE, SHAFT; bldc also CURRENT and
 * VOLTAGE) stay in work, which overlaps none of the other arrays. */
FG_API void fge_vehicle_power(const fge_power_params *params, int n, const double *thrusts,
                              ptrdiff_t thrust_stride, const double *speeds, ptrdiff_t speed_stride,
                              const double *airspeed, ptrdiff_t air_stride, double *work, double *power);

/* E(SOC) of the pack by linear interpolation (NumPy interp: clipped to the table ends, NaN stays NaN). */
FG_API void fge_open_circuit_voltage(const fge_battery_params *params, int n, const double *soc, double *emf);

/* Deliver power (n, W) for dt s: current, voltage, soc (>= 0) and the latched depleted flag (battery.py). */
FG_API void fge_battery_draw(const fge_battery_params *params, int n, const double *power, double dt, double *soc,
                             double *voltage, double *current, unsigned char *depleted);

/* One meter tick (meter.py): if every new_power is finite, power <- new_power, energy_j += power dt and the packs
 * draw it; returns -1. Otherwise returns the index of the first non-finite entry and writes nothing. */
FG_API int fge_meter_account(const fge_battery_params *params, int n, const double *new_power, double dt,
                             double *power, double *energy_j, double *soc, double *voltage, double *current,
                             unsigned char *depleted);

/* A meter (meter.py EnergyMeter): its model and packs, the n vehicles' state arrays, and where the rotor thrusts,
 * rotor speeds and body airspeed sit in the rows of a packed vehicle state (columns, row stride in doubles). The
 * vehicles are accounted in groups of group_size (which divides n; n: one group), each as by a meter of the group
 * alone (the envs of a vector env): whatever the power model decides for all its rotors (the Glauert iteration
 * runs for every rotor once one is edgewise) is decided group by group. */
typedef struct {
    const fge_power_params *power_params;
    const fge_battery_params *battery_params;
    int n, group_size;
    double dt;
    ptrdiff_t thrust_column, speed_column, air_column, row_stride;
    double *work; /* FGE_ROWS x 4 n */
    double *new_power, *power, *energy_j, *soc, *voltage, *current;
    unsigned char *depleted;
} fge_meter;

/* One meter tick from the packed state rows of its n vehicles: fge_vehicle_power (group by group), then
 * fge_meter_account; when that refuses a vehicle, the groups before the vehicle's are accounted (and its group and
 * those after it are not). The world's tick loop calls it as its observer hook: fge_meter_tick(void *meter, const
 * double *rows), with `meter` an fge_meter; returns what fge_meter_account returns. */
FG_API fg_observer_fn fge_meter_tick;

#endif
