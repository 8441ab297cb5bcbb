#include "fg_energy.h"

#include <math.h>

#define EDGEWISE_THRESHOLD 1e-6 /* inflow.py */
#define LAMBDA_FLOOR 1e-9       /* inflow.py */
#define MIN_INDUCED_VELOCITY 1e-9
#define STOPPED_ROTOR_SPEED 1e-6 /* bldc.py */
#define GLAUERT_NEWTON_STEPS 3   /* from the upper bound of the root, 1e-6 of Pi for -3 <= x <= 4, 0 <= mu <= 5 */

uint32_t fge_abi_version(void) { return FGE_ABI_VERSION; }
size_t fge_power_params_size(void) { return sizeof(fge_power_params); }
size_t fge_battery_params_size(void) { return sizeof(fge_battery_params); }
size_t fge_meter_size(void) { return sizeof(fge_meter); }

/* np.maximum / np.minimum: NaN wins (a's first), a tie returns b. A NaN b fails the comparison, so b is returned. */
static double np_max(double a, double b) {
    return a > b || isnan(a) ? a : b;
}

static double np_min(double a, double b) {
    return a < b || isnan(a) ? a : b;
}

/* (lambda^2)((x + lambda)^2 + mu^2), the argument of F's logarithm. */
static double log_argument(double x, double mu, double lambda) {
    double through = x + lambda;
    double flow_sq = through * through + mu * mu;
    return lambda * lambda * flow_sq;
}

/* The closed root of the axial momentum equation lambda (x + lambda) = 1. */
static double axial_root(double x) {
    double half_x = 0.5 * x;
    return sqrt(half_x * half_x + 1.0) - half_x;
}

/* What the rotors' MU say so far about the Glauert iteration: it runs when one is edgewise and none is NaN. */
typedef struct {
    int edgewise, nan_seen;
} edgewise_flags;

static void note_mu(double mu, edgewise_flags *flags) {
    flags->nan_seen |= isnan(mu);
    flags->edgewise |= mu > EDGEWISE_THRESHOLD;
}

static int runs_glauert(edgewise_flags flags) {
    return flags.edgewise && !flags.nan_seen;
}

/* Before the Glauert iteration of rotors first .. last - 1 (of work rows of count rotors): LAMBDA clipped to its
 * upper bound and FLOOR, and the first ARG. */
static void glauert_start(int count, int first, int last, double *work) {
    const double *restrict x = work + FGE_X * count, *restrict mu = work + FGE_MU * count;
    double *restrict lambda = work + FGE_LAMBDA * count, *restrict floor = work + FGE_FLOOR * count;
    double *restrict arg = work + FGE_ARG * count;
    for (int k = first; k < last; ++k) {
        lambda[k] = np_min(lambda[k], 1.0 / np_max(mu[k], EDGEWISE_THRESHOLD));
        floor[k] = np_max(-x[k], LAMBDA_FLOOR);
        lambda[k] = np_max(lambda[k], floor[k]);
        arg[k] = log_argument(x[k], mu[k], lambda[k]);
    }
}

int fge_inflow_start(int count, int has_mu, double *work) {
    const double *x = work + FGE_X * count, *mu = work + FGE_MU * count;
    double *lambda = work + FGE_LAMBDA * count;
    edgewise_flags flags = {0, 0};
    for (int k = 0; k < count; ++k) {
        lambda[k] = axial_root(x[k]);
        if (has_mu) {
            note_mu(mu[k], &flags);
        }
    }
    if (!runs_glauert(flags)) {
        return 0;
    }
    glauert_start(count, 0, count, work);
    return 1;
}

/* One Newton step (fge_inflow_newton) on rotors first .. last - 1. */
static void newton_step(int count, int first, int last, double *work) {
    const double *x = work + FGE_X * count, *mu = work + FGE_MU * count, *floor = work + FGE_FLOOR * count;
    double *lambda = work + FGE_LAMBDA * count, *arg = work + FGE_ARG * count;
    for (int k = first; k < last; ++k) {
        double through = x[k] + lambda[k];
        double flow_sq = through * through + mu[k] * mu[k];
        double half_slope = through / flow_sq + 1.0 / lambda[k]; /* F' / 2 */
        lambda[k] = np_max(lambda[k] - arg[k] / half_slope * 0.5, floor[k]);
        arg[k] = log_argument(x[k], mu[k], lambda[k]);
    }
}

void fge_inflow_newton(int count, double *work) {
    newton_step(count, 0, count, work);
}

/* The Newton steps of the Glauert iteration of rotors first .. last - 1, after glauert_start. */
static void glauert_steps(int count, int first, int last, double *work) {
    double *arg = work + FGE_ARG * count;
    for (int step = 0; step < GLAUERT_NEWTON_STEPS; ++step) {
        for (int k = first; k < last; ++k) {
            arg[k] = log(arg[k]);
        }
        newton_step(count, first, last, work);
    }
}

void fge_inflow_solve(int count, int has_mu, double *work) {
    if (fge_inflow_start(count, has_mu, work)) {
        glauert_steps(count, 0, count, work);
    }
}

/* Pi = x + lambda of rotor k. */
static double power_ratio(const double *work, int count, int k) {
    return work[FGE_LAMBDA * count + k] + work[FGE_X * count + k];
}

void fge_inflow_ratio(int count, const double *work, double *ratio) {
    for (int k = 0; k < count; ++k) {
        ratio[k] = power_ratio(work, count, k);
    }
}

/* Each of the n vehicles' in-plane airspeed (m/s; 0 without forward flight) into its first MU entry, where
 * rotor_flow takes it: the calls to hypot come first, so that the rotor pass holds its values in registers across
 * no call. */
static void in_plane_airspeeds(const fge_power_params *params, int n, const double *airspeed, ptrdiff_t air_stride,
                               double *work) {
    double *mu = work + FGE_MU * 4 * n;
    for (int i = 0; i < n; ++i) {
        const double *air = airspeed + i * air_stride;
        mu[4 * i] = params->forward_flight ? hypot(air[0], air[1]) : 0.0;
    }
}

/* The ratios x, mu into X, MU, the static ideal power T v_h into IDEAL, the parasite power per rotor into PARASITE
 * and the axial inflow into LAMBDA of vehicles first .. last - 1 (of work rows of count rotors) from the rotor
 * thrusts, the body airspeed (rows of vehicle 0 on) and the in-plane airspeeds (in_plane_airspeeds), in one pass
 * over the rotors; returns what their MU say of the Glauert iteration (fge_inflow_start's test). The parameters
 * and each rotor's values are held in locals, computed once and stored: the compiler cannot tell that a store to
 * the work rows leaves the parameters, the inputs and the rows stored before unchanged, and would load them again
 * (no result changes). */
static edgewise_flags rotor_flow(const fge_power_params *params, int first, int last, int count, const double *thrusts,
                                 ptrdiff_t thrust_stride, const double *airspeed, ptrdiff_t air_stride, double *work) {
    double *x = work + FGE_X * count, *mu = work + FGE_MU * count, *lambda = work + FGE_LAMBDA * count;
    double *ideal = work + FGE_IDEAL * count, *parasite = work + FGE_PARASITE * count;
    double inv_two_rho_area = params->inv_two_rho_area, parasite_per_rotor = params->parasite_per_rotor;
    int forward_flight = params->forward_flight;
    edgewise_flags flags = {0, 0};
    for (int i = first; i < last; ++i) {
        const double *air = airspeed + i * air_stride, *thrust_row = thrusts + i * thrust_stride;
        double air_x = air[0], air_y = air[1], air_z = air[2], in_plane = mu[4 * i];
        double speed = sqrt(air_x * air_x + air_y * air_y + air_z * air_z);
        double rotor_parasite = parasite_per_rotor * (speed * speed * speed);
        double rotor_thrust[4] = {thrust_row[0], thrust_row[1], thrust_row[2], thrust_row[3]};
        for (int j = 0; j < 4; ++j) {
            int k = 4 * i + j;
            double thrust = np_max(rotor_thrust[j], 0.0);
            double v_h = sqrt(thrust * inv_two_rho_area);
            double inv_v_h = 1.0 / np_max(v_h, MIN_INDUCED_VELOCITY);
            double rotor_x = air_z * inv_v_h, rotor_mu = in_plane * inv_v_h;
            x[k] = rotor_x;
            mu[k] = rotor_mu;
            ideal[k] = thrust * v_h;
            parasite[k] = rotor_parasite;
            lambda[k] = axial_root(rotor_x);
            if (forward_flight) {
                note_mu(rotor_mu, &flags);
            }
        }
    }
    return flags;
}

/* Each vehicle's electrical power (n, W) from the solved rotor rows (SHAFT; bldc also CURRENT and VOLTAGE into
 * work) and the rotor speeds (n x 4, rad/s). */
static void rotor_power(const fge_power_params *params, int n, const double *speeds, ptrdiff_t speed_stride,
                        double *work, double *power) {
    int count = 4 * n;
    const double *restrict ideal = work + FGE_IDEAL * count, *restrict parasite = work + FGE_PARASITE * count;
    const double *restrict mu = work + FGE_MU * count;
    double *restrict shaft = work + FGE_SHAFT * count, *restrict current = work + FGE_CURRENT * count;
    double *restrict voltage = work + FGE_VOLTAGE * count;
    for (int i = 0; i < n; ++i) {
        double sum = 0.0;
        for (int j = 0; j < 4; ++j) {
            int k = 4 * i + j;
            double ratio = power_ratio(work, count, k);
            if (params->model == FGE_MOMENTUM) {
                /* the profile part of the loss rises as 1 + k mu_tip^2, mu_tip = MU lambda_h (momentum.py) */
                double profile_rise = params->profile_rise * (mu[k] * mu[k]);
                shaft[k] = (ratio + params->loss_factor + profile_rise) * ideal[k] + parasite[k];
                sum += shaft[k];
            } else {
                double speed = np_max(speeds[i * speed_stride + j], 0.0);
                shaft[k] = params->torque_coefficient * speed * speed * speed + (ratio - 1.0) * ideal[k] + parasite[k];
                shaft[k] = np_max(shaft[k], 0.0);
                current[k] = shaft[k] / np_max(speed, STOPPED_ROTOR_SPEED) * params->motor_kv + params->no_load_current;
                voltage[k] = speed / params->motor_kv + params->winding_resistance * current[k];
                sum += voltage[k] * current[k];
            }
        }
        power[i] = sum * params->inv_drive_efficiency + params->avionics_power;
    }
}

/* fge_vehicle_power of n vehicles in groups of group_size (which divides n), each group's Glauert iteration decided
 * by its own rotors, as by a call on the group alone. */
static void group_power(const fge_power_params *params, int n, int group_size, const double *thrusts,
                        ptrdiff_t thrust_stride, const double *speeds, ptrdiff_t speed_stride, const double *airspeed,
                        ptrdiff_t air_stride, double *work, double *power) {
    int count = 4 * n;
    in_plane_airspeeds(params, n, airspeed, air_stride, work);
    for (int first = 0; first < n; first += group_size) {
        int last = first + group_size;
        if (runs_glauert(rotor_flow(params, first, last, count, thrusts, thrust_stride, airspeed, air_stride, work))) {
            glauert_start(count, 4 * first, 4 * last, work);
            glauert_steps(count, 4 * first, 4 * last, work);
        }
    }
    rotor_power(params, n, speeds, speed_stride, work, power);
}

void fge_vehicle_power(const fge_power_params *params, int n, const double *thrusts, ptrdiff_t thrust_stride,
                       const double *speeds, ptrdiff_t speed_stride, const double *airspeed, ptrdiff_t air_stride,
                       double *work, double *power) {
    group_power(params, n, n, thrusts, thrust_stride, speeds, speed_stride, airspeed, air_stride, work, power);
}

/* The interval of the rising breakpoints xp[0 .. last] that holds x, for xp[0] <= x < xp[last]: the j with
 * xp[j] <= x < xp[j + 1] (bisection). */
static int table_interval(const double *xp, int last, double x) {
    int low = 0, high = last; /* xp[low] <= x < xp[high] */
    while (high - low > 1) {
        int middle = low + (high - low) / 2;
        if (x >= xp[middle]) {
            low = middle;
        } else {
            high = middle;
        }
    }
    return low;
}

/* NumPy's interp for one value: the end values outside the table, the breakpoint value on one. */
static double interpolate(const fge_battery_params *params, double soc) {
    const double *xp = params->soc_points, *fp = params->pack_ocv_points;
    int last = params->points - 1;
    if (isnan(soc)) return soc;
    if (soc < xp[0]) return fp[0];
    if (soc >= xp[last]) return fp[last];
    int j = table_interval(xp, last, soc);
    if (xp[j] == soc) return fp[j];
    double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
    double value = slope * (soc - xp[j]) + fp[j];
    if (isnan(value)) {
        value = slope * (soc - xp[j + 1]) + fp[j + 1];
        if (isnan(value) && fp[j] == fp[j + 1]) value = fp[j];
    }
    return value;
}

void fge_open_circuit_voltage(const fge_battery_params *params, int n, const double *soc, double *emf) {
    for (int i = 0; i < n; ++i) {
        emf[i] = interpolate(params, soc[i]);
    }
}

void fge_battery_draw(const fge_battery_params *params, int n, const double *power, double dt, double *soc,
                      double *voltage, double *current, unsigned char *depleted) {
    /* The parameters and each pack's values in locals, as in rotor_flow. */
    fge_battery_params p = *params;
    double discharge_per_amp = dt * p.inv_charge; /* SOC per A over dt */
    for (int i = 0; i < n; ++i) {
        double charge = soc[i], draw = power[i];
        double emf = interpolate(&p, charge);
        double root = sqrt(np_max(emf * emf - draw * p.four_resistance, 0.0)) + emf;
        double amps = draw * 2.0 / root;
        double volts = amps * p.minus_resistance + emf;
        charge = np_max(charge - amps * discharge_per_amp, 0.0);
        current[i] = amps;
        voltage[i] = volts;
        soc[i] = charge;
        depleted[i] |= (charge <= p.empty_soc) | (volts < p.cutoff_voltage);
    }
}

int fge_meter_account(const fge_battery_params *params, int n, const double *new_power, double dt, double *power,
                      double *energy_j, double *soc, double *voltage, double *current, unsigned char *depleted) {
    for (int i = 0; i < n; ++i) {
        if (!isfinite(new_power[i])) return i;
    }
    for (int i = 0; i < n; ++i) {
        power[i] = new_power[i];
        energy_j[i] += power[i] * dt;
    }
    fge_battery_draw(params, n, power, dt, soc, voltage, current, depleted);
    return -1;
}

int fge_meter_tick(void *meter, const double *rows) {
    fge_meter *m = (fge_meter *)meter;
    group_power(m->power_params, m->n, m->group_size, rows + m->thrust_column, m->row_stride, rows + m->speed_column,
                m->row_stride, rows + m->air_column, m->row_stride, m->work, m->new_power);
    int bad = fge_meter_account(m->battery_params, m->n, m->new_power, m->dt, m->power, m->energy_j, m->soc, m->voltage,
                                m->current, m->depleted);
    if (bad >= 0) { /* the groups before the refused one are accounted, as by their own meters called in turn */
        fge_meter_account(m->battery_params, bad - bad % m->group_size, m->new_power, m->dt, m->power, m->energy_j,
                          m->soc, m->voltage, m->current, m->depleted);
    }
    return bad;
}
