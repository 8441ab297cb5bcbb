/* meter_columns: a vector env's energy info entries, every vehicle's, in one pass.
 *
 * The columns of envs/energy/meter.py EnergyMeter (power_w, mean_power_w, energy_wh, soc, voltage_v, current_a,
 * depleted) as fresh values, with the arithmetic of its properties: the mean power over the step is the energy
 * drawn since its start divided by its duration (0 before any tick), the energy in Wh the joules divided by 3600,
 * so the entries carry the bits that the meter's own NumPy expressions give. */
#include "fg_env_step.h"

#include <string.h>

#define SECONDS_PER_HOUR 3600.0 /* envs/energy/meter.py */

enum { POWER, MEAN_POWER, ENERGY_WH, SOC, VOLTAGE, CURRENT, COLUMNS };

/* meter_columns(values, depleted_out, power, energy_j, start_j, duration_s, soc, voltage, current, depleted)
 *
 * values: (6, N) C-contiguous float64, written: power W, mean power W, energy Wh, state of charge, voltage V,
 * current A; depleted_out: (N,) bool, written; power, energy_j (J since reset), start_j (J at the step's start),
 * soc, voltage, current: (N,) C-contiguous float64; duration_s: the step's length so far, s; depleted: (N,) bool. */
PyObject *fg_meter_columns(PyObject *Py_UNUSED(module), PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError,
                        "meter_columns(values, depleted_out, power, energy_j, start_j, duration_s, soc, voltage, current, "
                        "depleted)");
        return NULL;
    }
    double duration_s = PyFloat_AsDouble(args[5]);
    if (duration_s == -1.0 && PyErr_Occurred()) return NULL;
    Py_buffer views[9];
    int held = 0, failed = 1;
    if (fg_get_table(args[0], COLUMNS, 8, "d", "values", &views[0])) return NULL;
    held = 1;
    Py_ssize_t n = views[0].shape[1];
    if (fg_get_vector(args[1], n, 1, "?", PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE, "depleted_out", &views[1])) goto done;
    held = 2;
    const double *power, *energy_j, *start_j, *soc, *voltage, *current;
    const struct {
        int arg;
        const char *name;
        const double **data;
    } inputs[] = {{2, "power", &power}, {3, "energy_j", &energy_j}, {4, "start_j", &start_j},
                  {6, "soc", &soc},     {7, "voltage", &voltage},   {8, "current", &current}};
    for (int k = 0; k < 6; ++k) {
        if (fg_get_doubles(args[inputs[k].arg], n, inputs[k].name, &views[held])) goto done;
        *inputs[k].data = views[held++].buf;
    }
    if (fg_get_vector(args[9], n, 1, "?", PyBUF_C_CONTIGUOUS, "depleted", &views[held])) goto done;
    const unsigned char *depleted = views[held++].buf;
    double *values = views[0].buf;
    for (Py_ssize_t i = 0; i < n; ++i) {
        values[POWER * n + i] = power[i];
        values[MEAN_POWER * n + i] = duration_s > 0.0 ? (energy_j[i] - start_j[i]) / duration_s : 0.0;
        values[ENERGY_WH * n + i] = energy_j[i] / SECONDS_PER_HOUR;
        values[SOC * n + i] = soc[i];
        values[VOLTAGE * n + i] = voltage[i];
        values[CURRENT * n + i] = current[i];
    }
    memcpy(views[1].buf, depleted, (size_t)n);
    failed = 0;
done:
    for (int k = 0; k < held; ++k) PyBuffer_Release(&views[k]);
    if (failed) return NULL;
    Py_RETURN_NONE;
}
