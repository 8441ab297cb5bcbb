/* The per-step arithmetic of the envs in C: normalised actions into firmware uplink packets
 * (ActionWriter) and packed vehicle states into observation rows (ObservationWriter).
 *
 * Both are small CPython types whose methods take NumPy arrays through the buffer protocol, so one
 * env step crosses into C once for its commands and once for its observations instead of running a few
 * dozen NumPy calls on vectors of 4 to 40 values. The Python side (envs/single/actions.py and
 * envs/single/observations.py) builds the plans these types follow; the arithmetic is spelled out in
 * the same order as the NumPy expressions it replaced, so it gives the same bits (obstacle distances
 * excepted: sqrt(x*x + y*y + z*z) here, NumPy's dot product there, which may differ in the last bit).
 *
 * Units and frames are those of the Python modules: SI, world ENU, body FLU.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Status codes of ActionWriter.write (mirrored by ActionStatus in envs/single/actions.py). */
enum {
    ACTION_OK = 0,
    ACTION_NON_FINITE = 1,
    ACTION_OUT_OF_RANGE = 2,
    ACTION_WRONG_SIZE = 3,
    ACTION_UNSUPPORTED_BUFFER = 4,
};

/* How far outside [-1, 1] a component may lie and still be clipped (float32 rounding), as in Python. */
#define ACTION_TOLERANCE 1e-6

/* Packed state columns (envs/world/states.py): position, velocity, quaternion, body rates. */
enum { PACKED_POSITION = 0, PACKED_VELOCITY = 3, PACKED_QUATERNION = 6, PACKED_RATES = 10 };

/* Obstacle kinds of ObservationWriter's obstacle rows (OBSTACLE_KINDS in envs/single/observations.py). */
enum { OBSTACLE_BOX = 0, OBSTACLE_CYLINDER = 1, OBSTACLE_SPHERE = 2 };
#define OBSTACLE_WIDTH 8

/* Observation entries before the obstacle features: position, attitude, velocity, rates, target offset
 * and target velocity. */
#define OBSERVATION_HEAD 19

/* ------------------------------------------------------------------------------------------ buffers */

/* A copy of `count` doubles from a C-contiguous float64 buffer into freshly allocated memory. */
static double *copy_doubles(PyObject *object, Py_ssize_t count, const char *name) {
    Py_buffer view;
    if (PyObject_GetBuffer(object, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return NULL;
    }
    double *copy = NULL;
    if (view.itemsize != 8 || view.format == NULL || strcmp(view.format, "d") != 0 || view.len != 8 * count) {
        PyErr_Format(PyExc_ValueError, "%s must be a C-contiguous float64 array of %zd values", name, count);
    } else if ((copy = PyMem_Malloc(count > 0 ? 8 * count : 1)) == NULL) {
        PyErr_NoMemory();
    } else {
        memcpy(copy, view.buf, 8 * count);
    }
    PyBuffer_Release(&view);
    return copy;
}

/* A read-only C-contiguous float64 buffer of exactly `count` doubles. */
static int get_doubles(PyObject *object, Py_ssize_t count, const char *name, Py_buffer *view) {
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return -1;
    }
    if (view->itemsize != 8 || view->format == NULL || strcmp(view->format, "d") != 0 || view->len != 8 * count) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 array of %zd values", name, count);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

/* A read-only C-contiguous float64 buffer of `rows` rows of `width` doubles (*row_stride = width), or of one
 * such row shared by every row (*row_stride = 0). */
static int get_rows_or_one(PyObject *object, Py_ssize_t rows, Py_ssize_t width, const char *name, Py_buffer *view,
                           Py_ssize_t *row_stride) {
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return -1;
    }
    int is_double = view->itemsize == 8 && view->format != NULL && strcmp(view->format, "d") == 0;
    if (is_double && view->len == 8 * rows * width) {
        *row_stride = width;
        return 0;
    }
    if (is_double && view->len == 8 * width) {
        *row_stride = 0;
        return 0;
    }
    PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 array of %zd or %zd values", name, width, rows * width);
    PyBuffer_Release(view);
    return -1;
}

/* ------------------------------------------------------------------------------------ ActionWriter */

/* One double field of the packet: centre + a * (a >= 0 ? high_slope : low_slope), with a the action
 * component `source` (or 0 when source < 0: a constant field). */
typedef struct {
    Py_ssize_t source;
    double centre, high_slope, low_slope;
    Py_ssize_t offset; /* byte offset in the packet */
} Field;

typedef struct {
    PyObject_HEAD
    Py_buffer packets; /* the controller's command array, writable */
    Py_ssize_t count, record_size, action_size, field_count;
    Field *fields;
    int mix;                /* the first four fields are (thrust, moments), mixed into rotor speeds */
    double wrench_inverse[16], thrust_coefficient;
    Py_ssize_t mode_offset, arm_offset, sequence_offset;
    int32_t mode;
} ActionWriter;

/* ActionWriter(packets, count, action_size, fields, offsets, mix, layout)
 *   packets: the (count,) fg_command array as bytes (commands.view(np.uint8)), writable;
 *   fields: (F, 4) float64 rows (source, centre, high_slope, low_slope); offsets: F byte offsets (float64);
 *   mix: None or (wrench_inverse 16 float64 row-major, thrust coefficient N s^2/rad^2);
 *   layout: (mode value, mode offset, arm offset, sequence offset). */
static int ActionWriter_init(ActionWriter *self, PyObject *args, PyObject *kwargs) {
    PyObject *packets, *fields, *offsets, *mix;
    Py_ssize_t count, action_size, field_count;
    int mode;
    Py_ssize_t mode_offset, arm_offset, sequence_offset;
    static char *keywords[] = {"packets", "count", "action_size", "field_count", "fields", "offsets", "mix", "layout", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnnnOOO(innn)", keywords, &packets, &count, &action_size,
                                     &field_count, &fields, &offsets, &mix, &mode, &mode_offset, &arm_offset,
                                     &sequence_offset)) {
        return -1;
    }
    if (self->fields != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "an ActionWriter is initialised once");
        return -1;
    }
    if (count < 1 || action_size < 1 || field_count < 1) {
        PyErr_SetString(PyExc_ValueError, "count, action_size and field_count must be >= 1");
        return -1;
    }
    if (PyObject_GetBuffer(packets, &self->packets, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE)) {
        return -1;
    }
    self->count = count;
    self->record_size = self->packets.len / count;
    self->action_size = action_size;
    self->field_count = field_count;
    if (self->packets.len != count * self->record_size) {
        PyErr_SetString(PyExc_ValueError, "packets must hold count records");
        return -1;
    }
    double *rows = copy_doubles(fields, 4 * field_count, "fields");
    double *places = rows != NULL ? copy_doubles(offsets, field_count, "offsets") : NULL;
    if (places == NULL) {
        PyMem_Free(rows);
        return -1;
    }
    self->fields = PyMem_Malloc(sizeof(Field) * field_count);
    int bad = self->fields == NULL;
    for (Py_ssize_t j = 0; !bad && j < field_count; ++j) {
        Field *field = &self->fields[j];
        field->source = (Py_ssize_t)rows[4 * j];
        field->centre = rows[4 * j + 1];
        field->high_slope = rows[4 * j + 2];
        field->low_slope = rows[4 * j + 3];
        field->offset = (Py_ssize_t)places[j];
        bad = field->source >= action_size || field->offset < 0 || field->offset + 8 > self->record_size;
    }
    PyMem_Free(rows);
    PyMem_Free(places);
    if (bad) {
        if (self->fields == NULL) return PyErr_NoMemory(), -1;
        PyErr_SetString(PyExc_ValueError, "a field's source or offset lies outside the action or the packet");
        return -1;
    }
    self->mix = mix != Py_None;
    if (self->mix) {
        PyObject *matrix;
        if (!PyArg_ParseTuple(mix, "Od", &matrix, &self->thrust_coefficient)) return -1;
        double *inverse = copy_doubles(matrix, 16, "wrench_inverse");
        if (inverse == NULL) return -1;
        memcpy(self->wrench_inverse, inverse, sizeof self->wrench_inverse);
        PyMem_Free(inverse);
        if (field_count != 4) {
            PyErr_SetString(PyExc_ValueError, "a mixed plan has four fields (thrust and moments -> rotor speeds)");
            return -1;
        }
    }
    Py_ssize_t ends[] = {mode_offset + 4, arm_offset + 4, sequence_offset + 4};
    for (int k = 0; k < 3; ++k) {
        if (ends[k] > self->record_size || ends[k] < 4) {
            PyErr_SetString(PyExc_ValueError, "mode, arm and sequence offsets must lie inside the packet");
            return -1;
        }
    }
    self->mode = mode;
    self->mode_offset = mode_offset;
    self->arm_offset = arm_offset;
    self->sequence_offset = sequence_offset;
    return 0;
}

/* Component `index` of the action as a double (float32 or float64 storage). */
static inline double component(const Py_buffer *action, Py_ssize_t index) {
    return action->itemsize == 4 ? (double)((const float *)action->buf)[index] : ((const double *)action->buf)[index];
}

/* The packet fields of one vehicle from its action row (already checked, clipped into [-1, 1] here). */
static void write_packet(const ActionWriter *self, const Py_buffer *action, Py_ssize_t vehicle, int32_t arm) {
    char *packet = (char *)self->packets.buf + vehicle * self->record_size;
    double wrench[4]; /* the mixed plan's (thrust N, moments N m) */
    for (Py_ssize_t j = 0; j < self->field_count; ++j) {
        const Field *field = &self->fields[j];
        double a = 0.0;
        if (field->source >= 0) {
            a = component(action, vehicle * self->action_size + field->source);
            a = a < -1.0 ? -1.0 : (a > 1.0 ? 1.0 : a);
        }
        double value = field->centre + a * (a >= 0.0 ? field->high_slope : field->low_slope);
        if (self->mix) wrench[j] = value;
        else memcpy(packet + field->offset, &value, 8);
    }
    if (self->mix) {
        /* Rotor thrusts = W^-1 (T, tau_x, tau_y, tau_z), clipped >= 0; speeds = sqrt(thrust / k_F). */
        for (int r = 0; r < 4; ++r) {
            const double *row = self->wrench_inverse + 4 * r;
            double thrust = row[0] * wrench[0] + row[1] * wrench[1] + row[2] * wrench[2] + row[3] * wrench[3];
            double speed = sqrt((thrust > 0.0 ? thrust : 0.0) / self->thrust_coefficient);
            memcpy(packet + self->fields[r].offset, &speed, 8);
        }
    }
    memcpy(packet + self->mode_offset, &self->mode, 4);
    memcpy(packet + self->arm_offset, &arm, 4);
    uint32_t sequence;
    memcpy(&sequence, packet + self->sequence_offset, 4);
    sequence += 1u; /* wraps at 2^32 */
    memcpy(packet + self->sequence_offset, &sequence, 4);
}

/* write(action, arm, live) -> status: check the (count, action_size) float32 or float64 action, then write
 * one fresh packet per vehicle whose `live` byte is non-zero (live None: every vehicle). Nothing is written
 * unless the whole action passes. */
static PyObject *ActionWriter_write(ActionWriter *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "write(action, arm, live)");
        return NULL;
    }
    int32_t arm = (int32_t)PyLong_AsLong(args[1]);
    if (PyErr_Occurred()) return NULL;
    Py_buffer action;
    if (PyObject_GetBuffer(args[0], &action, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        PyErr_Clear();
        return PyLong_FromLong(ACTION_UNSUPPORTED_BUFFER);
    }
    int float32 = action.itemsize == 4 && action.format != NULL && strcmp(action.format, "f") == 0;
    int float64 = action.itemsize == 8 && action.format != NULL && strcmp(action.format, "d") == 0;
    long status = ACTION_OK;
    Py_ssize_t total = self->count * self->action_size;
    if (!float32 && !float64) {
        status = ACTION_UNSUPPORTED_BUFFER;
    } else if (action.len / action.itemsize != total) {
        status = ACTION_WRONG_SIZE;
    }
    for (Py_ssize_t i = 0; status == ACTION_OK && i < total; ++i) {
        if (!isfinite(component(&action, i))) status = ACTION_NON_FINITE;
    }
    for (Py_ssize_t i = 0; status == ACTION_OK && i < total; ++i) {
        if (fabs(component(&action, i)) > 1.0 + ACTION_TOLERANCE) status = ACTION_OUT_OF_RANGE;
    }
    const unsigned char *live = NULL;
    Py_buffer live_view = {0};
    if (status == ACTION_OK && args[2] != Py_None) {
        if (PyObject_GetBuffer(args[2], &live_view, PyBUF_C_CONTIGUOUS) || live_view.len != self->count) {
            if (live_view.obj != NULL) PyBuffer_Release(&live_view);
            else PyErr_Clear();
            PyBuffer_Release(&action);
            PyErr_Format(PyExc_TypeError, "live must be None or %zd bytes (a bool array)", self->count);
            return NULL;
        }
        live = live_view.buf;
    }
    for (Py_ssize_t vehicle = 0; status == ACTION_OK && vehicle < self->count; ++vehicle) {
        if (live == NULL || live[vehicle]) write_packet(self, &action, vehicle, arm);
    }
    if (live_view.obj != NULL) PyBuffer_Release(&live_view);
    PyBuffer_Release(&action);
    return PyLong_FromLong(status);
}

static void ActionWriter_dealloc(ActionWriter *self) {
    if (self->packets.obj != NULL) PyBuffer_Release(&self->packets);
    PyMem_Free(self->fields);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyMethodDef ActionWriter_methods[] = {
    {"write", (PyCFunction)(void (*)(void))ActionWriter_write, METH_FASTCALL,
     "write(action, arm, live) -> status: check the action and write fresh packets."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot ActionWriter_slots[] = {
    {Py_tp_doc, "Normalised actions into firmware uplink packets (see envs/single/actions.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)ActionWriter_init},
    {Py_tp_dealloc, (void *)ActionWriter_dealloc},
    {Py_tp_methods, ActionWriter_methods},
    {0, NULL},
};

static PyType_Spec ActionWriter_spec = {
    "formation_gym.envs.native._env_step.ActionWriter", sizeof(ActionWriter), 0, Py_TPFLAGS_DEFAULT, ActionWriter_slots,
};

/* ------------------------------------------------------------------------------- ObservationWriter */

typedef struct {
    PyObject_HEAD
    Py_ssize_t nearest, size, obstacle_count;
    double radius;
    double *obstacles; /* obstacle_count rows of OBSTACLE_WIDTH */
    double *low, *high;
    double *features; /* scratch: one vehicle's 4 K obstacle features and its state of charge */
} ObservationWriter;

/* ObservationWriter(nearest, radius, obstacles, obstacle_count, low, high)
 *   nearest: K obstacle slots; radius: R, m; obstacles: (M, 8) float64 rows (kind, parameters);
 *   low, high: the observation bounds as float64 arrays of the observation's size. */
static int ObservationWriter_init(ObservationWriter *self, PyObject *args, PyObject *kwargs) {
    PyObject *obstacles, *low, *high;
    static char *keywords[] = {"nearest", "radius", "obstacles", "obstacle_count", "low", "high", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "ndOnOO", keywords, &self->nearest, &self->radius, &obstacles,
                                     &self->obstacle_count, &low, &high)) {
        return -1;
    }
    if (self->features != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "an ObservationWriter is initialised once");
        return -1;
    }
    if (self->nearest < 0 || self->obstacle_count < 0) {
        PyErr_SetString(PyExc_ValueError, "nearest and obstacle_count must be >= 0");
        return -1;
    }
    self->size = OBSERVATION_HEAD + 4 * self->nearest + 1;
    self->obstacles = copy_doubles(obstacles, OBSTACLE_WIDTH * self->obstacle_count, "obstacles");
    self->low = self->obstacles != NULL ? copy_doubles(low, self->size, "low") : NULL;
    self->high = self->low != NULL ? copy_doubles(high, self->size, "high") : NULL;
    if (self->high == NULL) return -1;
    self->features = PyMem_Malloc(sizeof(double) * (4 * self->nearest + 1));
    return self->features != NULL ? 0 : (PyErr_NoMemory(), -1);
}

/* The point of obstacle `row` closest to `point` (the point itself if inside), world ENU, m. */
static void closest_point(const double *row, const double *point, double *closest) {
    const double *p = row + 1;
    switch ((int)row[0]) {
    case OBSTACLE_BOX: /* lower (3), upper (3) */
        for (int k = 0; k < 3; ++k) {
            double value = point[k] < p[k] ? p[k] : point[k];
            closest[k] = value > p[3 + k] ? p[3 + k] : value;
        }
        break;
    case OBSTACLE_CYLINDER: { /* centre x, y, radius, z_min, z_max */
        double rx = point[0] - p[0], ry = point[1] - p[1];
        double distance = sqrt(rx * rx + ry * ry);
        if (distance <= p[2]) {
            closest[0] = point[0];
            closest[1] = point[1];
        } else {
            double scale = p[2] / distance;
            closest[0] = p[0] + rx * scale;
            closest[1] = p[1] + ry * scale;
        }
        double z = point[2] < p[3] ? p[3] : point[2];
        closest[2] = z > p[4] ? p[4] : z;
        break;
    }
    default: { /* OBSTACLE_SPHERE: centre (3), radius */
        double offset[3] = {point[0] - p[0], point[1] - p[1], point[2] - p[2]};
        double distance = sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2]);
        for (int k = 0; k < 3; ++k) {
            closest[k] = distance <= p[3] ? point[k] : p[k] + offset[k] * (p[3] / distance);
        }
    }
    }
}

/* (distance, offset) ordered as Python orders the tuples: by distance, then the offset's components. */
static int precedes(const double *a, const double *b) {
    if (a[3] != b[3]) return a[3] < b[3];
    for (int k = 0; k < 3; ++k) {
        if (a[k] != b[k]) return a[k] < b[k];
    }
    return 0;
}

/* The 4 K obstacle features of a vehicle at `point`: the nearest K surface points within R as (offset,
 * distance), nearest first; empty slots (0, 0, 0, R). */
static void obstacle_features(const ObservationWriter *self, const double *point, double *features) {
    Py_ssize_t found = 0;
    for (Py_ssize_t k = 0; k < self->nearest; ++k) {
        double *slot = features + 4 * k;
        slot[0] = slot[1] = slot[2] = 0.0;
        slot[3] = self->radius;
    }
    for (Py_ssize_t m = 0; m < self->obstacle_count && self->nearest > 0; ++m) {
        double closest[3], entry[4];
        closest_point(self->obstacles + OBSTACLE_WIDTH * m, point, closest);
        for (int k = 0; k < 3; ++k) entry[k] = closest[k] - point[k];
        entry[3] = sqrt(entry[0] * entry[0] + entry[1] * entry[1] + entry[2] * entry[2]);
        if (!(entry[3] <= self->radius)) continue;
        Py_ssize_t place = found < self->nearest ? found : self->nearest;
        while (place > 0 && precedes(entry, features + 4 * (place - 1))) --place;
        if (place >= self->nearest) continue;
        Py_ssize_t last = found < self->nearest ? found : self->nearest - 1;
        memmove(features + 4 * (place + 1), features + 4 * place, sizeof(double) * 4 * (last - place));
        memcpy(features + 4 * place, entry, sizeof entry);
        found += found < self->nearest;
    }
}

/* write(out, packed, target_position, target_velocity, soc, origin): the observations of the N vehicles.
 *   out: (N, size) float32, written clipped into the bounds; or float64 rows (N, >= size, any row stride),
 *        written unclipped (for layouts that hold this one as their first block);
 *   packed: (N, W) float64 packed states (W >= 13, C-contiguous), world ENU, SI;
 *   target_position (m), target_velocity (m/s): (3,) for every vehicle or (N, 3), float64;
 *   soc: (N,) float64; origin: (3,) float64, m. */
static PyObject *ObservationWriter_write(ObservationWriter *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "write(out, packed, target_position, target_velocity, soc, origin)");
        return NULL;
    }
    Py_buffer out, packed, position, velocity, soc, origin;
    if (PyObject_GetBuffer(args[0], &out, PyBUF_STRIDES | PyBUF_FORMAT | PyBUF_WRITABLE)) return NULL;
    int float32 = out.itemsize == 4 && out.format != NULL && strcmp(out.format, "f") == 0;
    int float64 = out.itemsize == 8 && out.format != NULL && strcmp(out.format, "d") == 0;
    if (out.ndim != 2 || (!float32 && !float64) || out.strides[1] != out.itemsize || out.shape[1] < self->size
        || (float32 && (out.shape[1] != self->size || out.strides[0] != 4 * self->size))) {
        PyBuffer_Release(&out);
        PyErr_Format(PyExc_TypeError, "out must be (N, %zd) C-contiguous float32 or (N, >= %zd) float64 rows", self->size, self->size);
        return NULL;
    }
    Py_ssize_t rows = out.shape[0], out_stride = out.strides[0] / out.itemsize;
    if (PyObject_GetBuffer(args[1], &packed, PyBUF_ND | PyBUF_FORMAT)) {
        PyBuffer_Release(&out);
        return NULL;
    }
    if (packed.ndim != 2 || packed.shape[0] != rows || packed.shape[1] < 13 || packed.format == NULL || strcmp(packed.format, "d") != 0) {
        PyBuffer_Release(&out);
        PyBuffer_Release(&packed);
        PyErr_Format(PyExc_TypeError, "packed must be (%zd, >= 13) C-contiguous float64 state rows", rows);
        return NULL;
    }
    Py_ssize_t width = packed.shape[1], position_stride, velocity_stride;
    Py_buffer *taken[4] = {NULL, NULL, NULL, NULL};
    int failed = get_rows_or_one(args[2], rows, 3, "target_position", &position, &position_stride);
    if (!failed) {
        taken[0] = &position;
        failed = get_rows_or_one(args[3], rows, 3, "target_velocity", &velocity, &velocity_stride);
    }
    if (!failed) {
        taken[1] = &velocity;
        failed = get_doubles(args[4], rows, "soc", &soc);
    }
    if (!failed) {
        taken[2] = &soc;
        failed = get_doubles(args[5], 3, "origin", &origin);
    }
    if (!failed) taken[3] = &origin;
    const double *origin_p = failed ? NULL : origin.buf, *soc_p = failed ? NULL : soc.buf;
    double row[OBSERVATION_HEAD], *features = self->features;
    for (Py_ssize_t i = 0; !failed && i < rows; ++i) {
        const double *state = (const double *)packed.buf + width * i;
        const double *target = (const double *)position.buf + position_stride * i;
        const double *target_velocity = (const double *)velocity.buf + velocity_stride * i;
        for (int k = 0; k < 3; ++k) {
            row[k] = state[PACKED_POSITION + k] - origin_p[k];
            row[7 + k] = state[PACKED_VELOCITY + k];
            row[10 + k] = state[PACKED_RATES + k];
            row[13 + k] = target[k] - state[PACKED_POSITION + k];
            row[16 + k] = target_velocity[k];
        }
        for (int k = 0; k < 4; ++k) row[3 + k] = state[PACKED_QUATERNION + k];
        obstacle_features(self, state + PACKED_POSITION, features);
        features[4 * self->nearest] = soc_p[i];
        for (Py_ssize_t j = 0; j < self->size; ++j) {
            double value = j < OBSERVATION_HEAD ? row[j] : features[j - OBSERVATION_HEAD];
            if (float32) {
                /* NaN passes through, as np.maximum and np.minimum let it. */
                value = value < self->low[j] ? self->low[j] : (value > self->high[j] ? self->high[j] : value);
                ((float *)out.buf)[out_stride * i + j] = (float)value;
            } else {
                ((double *)out.buf)[out_stride * i + j] = value;
            }
        }
    }
    PyBuffer_Release(&out);
    PyBuffer_Release(&packed);
    for (int k = 0; k < 4; ++k) {
        if (taken[k] != NULL) PyBuffer_Release(taken[k]);
    }
    if (failed) return NULL;
    Py_RETURN_NONE;
}

static void ObservationWriter_dealloc(ObservationWriter *self) {
    PyMem_Free(self->obstacles);
    PyMem_Free(self->low);
    PyMem_Free(self->high);
    PyMem_Free(self->features);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyMethodDef ObservationWriter_methods[] = {
    {"write", (PyCFunction)(void (*)(void))ObservationWriter_write, METH_FASTCALL,
     "write(out, packed, target_position, target_velocity, soc, origin): observation rows into out."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot ObservationWriter_slots[] = {
    {Py_tp_doc, "Packed vehicle states into observation rows (see envs/single/observations.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)ObservationWriter_init},
    {Py_tp_dealloc, (void *)ObservationWriter_dealloc},
    {Py_tp_methods, ObservationWriter_methods},
    {0, NULL},
};

static PyType_Spec ObservationWriter_spec = {
    "formation_gym.envs.native._env_step.ObservationWriter", sizeof(ObservationWriter), 0, Py_TPFLAGS_DEFAULT,
    ObservationWriter_slots,
};

/* ------------------------------------------------------------------------------------------ module */

static int add_type(PyObject *module, PyType_Spec *spec, const char *name) {
    PyObject *type = PyType_FromSpec(spec);
    if (type == NULL) return -1;
    if (PyModule_AddObject(module, name, type)) {
        Py_DECREF(type);
        return -1;
    }
    return 0;
}

static int module_exec(PyObject *module) {
    if (add_type(module, &ActionWriter_spec, "ActionWriter") || add_type(module, &ObservationWriter_spec, "ObservationWriter")) {
        return -1;
    }
    return PyModule_AddIntConstant(module, "OBSERVATION_HEAD", OBSERVATION_HEAD);
}

static PyModuleDef_Slot module_slots[] = {{Py_mod_exec, (void *)module_exec}, {0, NULL}};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_env_step", "The envs' per-step arithmetic in C: actions into packets, states into observations.",
    0, NULL, module_slots, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__env_step(void) {
    return PyModuleDef_Init(&module_def);
}
