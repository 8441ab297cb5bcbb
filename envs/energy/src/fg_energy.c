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

/* np.maximum / np.minimum: NaN wins (a's first), a tie returns b. A NaN b fails the comparison, so b is returned.
 * The tests are or-ed without a branch, so that loops of them vectorise. */
static double np_max(double a, double b) {
    return (a > b) | isnan(a) ? a : b;
}

static double np_min(double a, double b) {
    return (a < b) | isnan(a) ? a : b;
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
static FG_CLONED_FOR("avx") void glauert_start(int count, int first, int last, double *work) {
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

/* One Newton step (fge_inflow_newton) on rotors first .. last - 1, each on its own (as rotor_flow: four rotors in
 * one vector instruction with AVX). */
static FG_CLONED_FOR("avx") void newton_step(int count, int first, int last, double *work) {
    const double *restrict x = work + FGE_X * count, *restrict mu = work + FGE_MU * count;
    const double *restrict floor = work + FGE_FLOOR * count;
    double *restrict lambda = work + FGE_LAMBDA * count, *restrict arg = work + FGE_ARG * count;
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

/* The inputs of the n vehicles spread onto their rotors' work rows, for rotor_flow: each rotor's thrust into IDEAL,
 * its vehicle's vertical body airspeed into X and in-plane airspeed (the first MU entry, in_plane_airspeeds) into
 * MU, and its vehicle's parasite power per rotor into PARASITE. */
static void spread_inputs(const fge_power_params *params, int n, const double *thrusts, ptrdiff_t thrust_stride,
                          const double *airspeed, ptrdiff_t air_stride, double *work) {
    int count = 4 * n;
    double *x = work + FGE_X * count, *mu = work + FGE_MU * count;
    double *ideal = work + FGE_IDEAL * count, *parasite = work + FGE_PARASITE * count;
    double parasite_per_rotor = params->parasite_per_rotor;
    for (int i = 0; i < n; ++i) {
        const double *air = airspeed + i * air_stride, *thrust_row = thrusts + i * thrust_stride;
        double air_x = air[0], air_y = air[1], air_z = air[2], in_plane = mu[4 * i];
        double speed = sqrt(air_x * air_x + air_y * air_y + air_z * air_z);
        double rotor_parasite = parasite_per_rotor * (speed * speed * speed);
        for (int j = 0; j < 4; ++j) {
            ideal[4 * i + j] = thrust_row[j];
            x[4 * i + j] = air_z;
            mu[4 * i + j] = in_plane;
            parasite[4 * i + j] = rotor_parasite;
        }
    }
}

/* The ratios x, mu into X, MU, the static ideal power T v_h into IDEAL and the axial inflow into LAMBDA of the
 * count rotors, from the inputs spread_inputs left there. Each rotor's values depend on its own entries alone, so
 * the loop runs several rotors at once (its square roots and divisions overlap, and the compiler's vector lanes
 * each do one rotor's IEEE operations: the same results). */
static FG_CLONED_FOR("avx") void rotor_flow(const fge_power_params *params, int count, double *work) {
    double *restrict x = work + FGE_X * count, *restrict mu = work + FGE_MU * count;
    double *restrict lambda = work + FGE_LAMBDA * count, *restrict ideal = work + FGE_IDEAL * count;
    double inv_two_rho_area = params->inv_two_rho_area;
    for (int k = 0; k < count; ++k) {
        double thrust = np_max(ideal[k], 0.0);
        double v_h = sqrt(thrust * inv_two_rho_area);
        double inv_v_h = 1.0 / np_max(v_h, MIN_INDUCED_VELOCITY);
        double rotor_x = x[k] * inv_v_h;
        x[k] = rotor_x;
        mu[k] = mu[k] * inv_v_h;
        ideal[k] = thrust * v_h;
        lambda[k] = axial_root(rotor_x);
    }
}

/* What the MU of rotors first .. last - 1 (of work rows of count rotors) say of the Glauert iteration
 * (fge_inflow_start's test; none is edgewise without forward flight). */
static edgewise_flags rotor_edgewise(const fge_power_params *params, int first, int last, int count,
                                     const double *work) {
    const double *mu = work + FGE_MU * count;
    edgewise_flags flags = {0, 0};
    if (params->forward_flight) {
        for (int k = first; k < last; ++k) {
            note_mu(mu[k], &flags);
        }
    }
    return flags;
}

/* The shaft power into SHAFT (bldc: also the motor current and voltage into CURRENT and VOLTAGE) of the count
 * rotors of the solved work rows, with the rotor speeds (bldc) spread into CURRENT beforehand; each rotor on its
 * own, as in rotor_flow. */
static FG_CLONED_FOR("avx") void rotor_shaft(const fge_power_params *params, int count, double *work) {
    const double *restrict ideal = work + FGE_IDEAL * count, *restrict parasite = work + FGE_PARASITE * count;
    const double *restrict mu = work + FGE_MU * count, *restrict x = work + FGE_X * count;
    const double *restrict lambda = work + FGE_LAMBDA * count;
    double *restrict shaft = work + FGE_SHAFT * count, *restrict current = work + FGE_CURRENT * count;
    double *restrict voltage = work + FGE_VOLTAGE * count;
    if (params->model == FGE_MOMENTUM) {
        double profile_rise = params->profile_rise, loss_factor = params->loss_factor;
        for (int k = 0; k < count; ++k) {
            /* the profile part of the loss rises as 1 + k mu_tip^2, mu_tip = MU lambda_h (momentum.py) */
            double ratio = lambda[k] + x[k]; /* power_ratio */
            shaft[k] = (ratio + loss_factor + profile_rise * (mu[k] * mu[k])) * ideal[k] + parasite[k];
        }
        return;
    }
    double torque_coefficient = params->torque_coefficient, motor_kv = params->motor_kv;
    double no_load_current = params->no_load_current, winding_resistance = params->winding_resistance;
    for (int k = 0; k < count; ++k) {
        double ratio = lambda[k] + x[k]; /* power_ratio */
        double speed = np_max(current[k], 0.0);
        double rotor_shaft = np_max(torque_coefficient * speed * speed * speed + (ratio - 1.0) * ideal[k] + parasite[k],
                                    0.0);
        double amps = rotor_shaft / np_max(speed, STOPPED_ROTOR_SPEED) * motor_kv + no_load_current;
        shaft[k] = rotor_shaft;
        current[k] = amps;
        voltage[k] = speed / motor_kv + winding_resistance * amps;
    }
}

/* Each vehicle's electrical power (n, W) from the solved rotor rows (SHAFT; bldc also CURRENT and VOLTAGE into
 * work) and the rotor speeds (n x 4, rad/s). */
static void rotor_power(const fge_power_params *params, int n, const double *speeds, ptrdiff_t speed_stride,
                        double *work, double *power) {
    int count = 4 * n, bldc = params->model != FGE_MOMENTUM;
    double *restrict shaft = work + FGE_SHAFT * count, *restrict current = work + FGE_CURRENT * count;
    double *restrict voltage = work + FGE_VOLTAGE * count;
    if (bldc) {
        for (int i = 0; i < n; ++i) {
            for (int j = 0; j < 4; ++j) {
                current[4 * i + j] = speeds[i * speed_stride + j];
            }
        }
    }
    rotor_shaft(params, count, work);
    for (int i = 0; i < n; ++i) {
        double sum = 0.0; /* rotor by rotor, from 0.0: the sum (and its signed zeros) of the model's order */
        for (int j = 0; j < 4; ++j) {
            int k = 4 * i + j;
            sum += bldc ? voltage[k] * current[k] : shaft[k];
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
    spread_inputs(params, n, thrusts, thrust_stride, airspeed, air_stride, work);
    rotor_flow(params, count, work);
    /* Each group decides by its own rotors whether they take the Glauert iteration (it leaves MU unchanged, so the
     * order of the decisions does not matter). A run of consecutive groups that take it is iterated as one range,
     * step by step: each rotor's operations are its own, so the result is each group's, and the rotors' chains of
     * logarithms and divisions overlap over the whole run. */
    for (int first = 0; first < n;) {
        int last = first;
        while (last < n && runs_glauert(rotor_edgewise(params, 4 * last, 4 * (last + group_size), count, work))) {
            last += group_size;
        }
        if (last > first) {
            glauert_start(count, 4 * first, 4 * last, work);
            glauert_steps(count, 4 * first, 4 * last, work);
        }
        first = last > first ? last : first + group_size;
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
    /* A local copy: the compiler cannot tell that a store to emf leaves the table pointers unchanged, and would
     * load them again. */
    fge_battery_params p = *params;
    for (int i = 0; i < n; ++i) {
        emf[i] = interpolate(&p, soc[i]);
    }
}

/* The packs' draw (fge_battery_draw) once their open-circuit voltages are in voltage: each pack on its own, so the
 * loop runs several at once (as rotor_flow). */
static FG_CLONED_FOR("avx") void draw_packs(const fge_battery_params *params, int n, const double *power, double dt,
                                            double *restrict soc, double *restrict voltage, double *restrict current,
                                            unsigned char *restrict depleted) {
    double four_resistance = params->four_resistance, minus_resistance = params->minus_resistance;
    double empty_soc = params->empty_soc, cutoff_voltage = params->cutoff_voltage;
    double discharge_per_amp = dt * params->inv_charge; /* SOC per A over dt */
    for (int i = 0; i < n; ++i) {
        double emf = voltage[i], draw = power[i];
        double root = sqrt(np_max(emf * emf - draw * four_resistance, 0.0)) + emf;
        double amps = draw * 2.0 / root;
        double volts = amps * minus_resistance + emf;
        double charge = np_max(soc[i] - amps * discharge_per_amp, 0.0);
        current[i] = amps;
        voltage[i] = volts;
        soc[i] = charge;
        depleted[i] |= (charge <= empty_soc) | (volts < cutoff_voltage);
    }
}

void fge_battery_draw(const fge_battery_params *params, int n, const double *power, double dt, double *soc,
                      double *voltage, double *current, unsigned char *depleted) {
    fge_open_circuit_voltage(params, n, soc, voltage);
    draw_packs(params, n, power, dt, soc, voltage, current, depleted);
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
