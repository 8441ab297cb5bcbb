/* MeterColumns: a vector env's energy info entries, every vehicle's, in one pass.
 *
 * The columns of envs/energy/meter.py EnergyMeter (power_w, mean_power_w, energy_wh, soc, voltage_v, current_a,
 * depleted) as fresh values, with the arithmetic of its properties: the mean power over the step is the energy
 * drawn since its start divided by its duration (0 before any tick), the energy in Wh the joules divided by 3600,
 * so the entries carry the bits that the meter's own NumPy expressions give.
 *
 * The meter's arrays are taken once, when the reader is made, and held (buffer views keep them alive): the meter
 * updates them in place, so every write reads their current values, and a step asks the buffer protocol only for
 * its two output arrays. */
#include "fg_env_step.h"

#include <string.h>

#define SECONDS_PER_HOUR 3600.0 /* envs/energy/meter.py */

enum { POWER, MEAN_POWER, ENERGY_WH, SOC, VOLTAGE, CURRENT, COLUMNS };

/* The meter arrays a reader holds, in the order of its constructor's arguments. */
enum { HELD_POWER, HELD_ENERGY, HELD_START, HELD_SOC, HELD_VOLTAGE, HELD_CURRENT, HELD_DEPLETED, HELD_COUNT };

typedef struct {
    PyObject_HEAD
    Py_buffer views[HELD_COUNT];
    int held;     /* views[0 .. held - 1] are held */
    Py_ssize_t n; /* vehicles */
    int state;    /* UNINITIALISED, INITIALISING (or failed) or READY */
} MeterColumns;

/* MeterColumns(power, energy_j, start_j, soc, voltage, current, depleted): the meter's arrays, held: power W,
 * energy_j (J since reset), start_j (J at the step's start), soc, voltage V, current A ((N,) C-contiguous float64
 * each) and depleted ((N,) bool). */
static int MeterColumns_init(MeterColumns *self, PyObject *args, PyObject *kwargs) {
    static const char *names[HELD_COUNT] = {"power", "energy_j", "start_j", "soc", "voltage", "current", "depleted"};
    if (kwargs != NULL && PyDict_GET_SIZE(kwargs) > 0) {
        PyErr_SetString(PyExc_TypeError, "MeterColumns takes its seven arrays by position");
        return -1;
    }
    if (PyTuple_GET_SIZE(args) != HELD_COUNT) {
        PyErr_SetString(PyExc_TypeError, "MeterColumns(power, energy_j, start_j, soc, voltage, current, depleted)");
        return -1;
    }
    if (self->state != UNINITIALISED) {
        PyErr_SetString(PyExc_RuntimeError, "a MeterColumns is initialised once");
        return -1;
    }
    self->state = INITIALISING;
    PyObject *power = PyTuple_GET_ITEM(args, HELD_POWER);
    Py_ssize_t n = PyObject_Length(power);
    if (n < 0) return -1;
    for (int k = 0; k < HELD_DEPLETED; ++k) {
        if (fg_get_doubles(PyTuple_GET_ITEM(args, k), n, names[k], &self->views[k])) return -1;
        self->held = k + 1;
    }
    if (fg_get_vector(PyTuple_GET_ITEM(args, HELD_DEPLETED), n, 1, "?", PyBUF_C_CONTIGUOUS, names[HELD_DEPLETED],
                      &self->views[HELD_DEPLETED])) {
        return -1;
    }
    self->held = HELD_COUNT;
    self->n = n;
    self->state = READY;
    return 0;
}

/* write(values, depleted_out, duration_s)
 *
 * values: (6, N) C-contiguous float64, written: power W, mean power W, energy Wh, state of charge, voltage V,
 * current A; depleted_out: (N,) bool, written; duration_s: the step's length so far, s. */
static PyObject *MeterColumns_write(MeterColumns *self, PyObject *const *args, Py_ssize_t nargs) {
    if (self->state != READY) {
        PyErr_SetString(PyExc_RuntimeError, "MeterColumns.write on a reader that was not initialised");
        return NULL;
    }
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "MeterColumns.write(values, depleted_out, duration_s)");
        return NULL;
    }
    double duration_s = PyFloat_AsDouble(args[2]);
    if (duration_s == -1.0 && PyErr_Occurred()) return NULL;
    Py_ssize_t n = self->n;
    Py_buffer values_view, depleted_view;
    if (fg_get_table(args[0], COLUMNS, 8, "d", "values", &values_view)) return NULL;
    if (values_view.shape[1] != n) {
        PyErr_Format(PyExc_TypeError, "values must be a writable (%d, %zd) C-contiguous array of 'd' items", COLUMNS, n);
        PyBuffer_Release(&values_view);
        return NULL;
    }
    if (fg_get_vector(args[1], n, 1, "?", PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE, "depleted_out", &depleted_view)) {
        PyBuffer_Release(&values_view);
        return NULL;
    }
    const double *power = self->views[HELD_POWER].buf, *energy_j = self->views[HELD_ENERGY].buf;
    const double *start_j = self->views[HELD_START].buf, *soc = self->views[HELD_SOC].buf;
    const double *voltage = self->views[HELD_VOLTAGE].buf, *current = self->views[HELD_CURRENT].buf;
    double *values = values_view.buf;
    for (Py_ssize_t i = 0; i < n; ++i) {
        values[POWER * n + i] = power[i];
        values[MEAN_POWER * n + i] = duration_s > 0.0 ? (energy_j[i] - start_j[i]) / duration_s : 0.0;
        values[ENERGY_WH * n + i] = energy_j[i] / SECONDS_PER_HOUR;
        values[SOC * n + i] = soc[i];
        values[VOLTAGE * n + i] = voltage[i];
        values[CURRENT * n + i] = current[i];
    }
    memcpy(depleted_view.buf, self->views[HELD_DEPLETED].buf, (size_t)n);
    PyBuffer_Release(&depleted_view);
    PyBuffer_Release(&values_view);
    Py_RETURN_NONE;
}

static void MeterColumns_dealloc(MeterColumns *self) {
    for (int k = 0; k < self->held; ++k) PyBuffer_Release(&self->views[k]);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyMethodDef MeterColumns_methods[] = {
    {"write", (PyCFunction)(void (*)(void))MeterColumns_write, METH_FASTCALL,
     "write(values, depleted_out, duration_s): the energy info entries of every vehicle, the meter's arithmetic, "
     "into the rows of values and depleted_out."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot MeterColumns_slots[] = {
    {Py_tp_doc, "An energy meter's arrays, held, read into a vector env's energy info entries (see envs/energy/meter.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)MeterColumns_init},
    {Py_tp_dealloc, (void *)MeterColumns_dealloc},
    {Py_tp_methods, MeterColumns_methods},
    {0, NULL},
};

PyType_Spec fg_meter_columns_spec = {
    "formation_gym.envs.native._env_step.MeterColumns", sizeof(MeterColumns), 0, Py_TPFLAGS_DEFAULT, MeterColumns_slots,
};
