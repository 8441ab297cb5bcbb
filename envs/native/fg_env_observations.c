/* ObservationWriter and FormationWriter: packed vehicle states into float32 observation rows, clipped into
 * the observation space (layouts in envs/single/observations.py and envs/formation/observations.py; see
 * fg_env_step.h). */
#include "fg_env_step.h"

#include <math.h>
#include <string.h>

/* The packed state rows are those of fg_boundary.h; the writers read position, velocity, quaternion and body
 * rates, so a row must hold at least the first PACKED_MIN_WIDTH columns. */
#define PACKED_MIN_WIDTH FG_PACKED_ROTOR_SPEEDS

/* Obstacle kinds of the obstacle rows (OBSTACLE_KINDS in envs/single/observations.py). */
enum { OBSTACLE_BOX = 0, OBSTACLE_CYLINDER = 1, OBSTACLE_SPHERE = 2 };
#define OBSTACLE_WIDTH 8

/* Single-UAV entries before the obstacle features: position, attitude, velocity, rates, target offset (from
 * OWN_TARGET_OFFSET on), target velocity. */
#define OWN_HEAD 19
#define OWN_TARGET_OFFSET 13

/* Values per formation neighbour slot: relative position (3), relative velocity (3), distance, present. */
#define SLOT_SIZE 8

/* ------------------------------------------------------------------------------------------ inputs */

/* The state inputs of one write: packed (N, W) rows, target position and velocity ((3,) or (N, 3)),
 * soc (N,), origin (3,); float64 and C-contiguous. */
typedef struct {
    Py_buffer views[5];
    int held;
    Py_ssize_t rows, width, target_stride, velocity_stride;
    const double *packed, *target, *velocity, *soc, *origin;
} StateInputs;

static void release_inputs(StateInputs *in) {
    for (int k = 0; k < in->held; ++k) PyBuffer_Release(&in->views[k]);
    in->held = 0;
}

/* Take args[0..4] (packed, target_position, target_velocity, soc, origin) for `rows` vehicles. */
static int take_inputs(PyObject *const *args, Py_ssize_t rows, StateInputs *in) {
    in->held = 0;
    in->rows = rows;
    Py_buffer *packed = &in->views[0];
    if (PyObject_GetBuffer(args[0], packed, PyBUF_ND | PyBUF_FORMAT)) return -1;
    in->held = 1;
    if (packed->ndim != 2 || packed->shape[0] != rows || packed->shape[1] < PACKED_MIN_WIDTH || !fg_is_float64(packed)) {
        release_inputs(in);
        PyErr_Format(PyExc_TypeError, "packed must be (%zd, >= %d) C-contiguous float64 state rows", rows, PACKED_MIN_WIDTH);
        return -1;
    }
    in->width = packed->shape[1];
    if (fg_get_rows_or_one(args[1], rows, 3, "target_position", &in->views[1], &in->target_stride)) goto fail;
    in->held = 2;
    if (fg_get_rows_or_one(args[2], rows, 3, "target_velocity", &in->views[2], &in->velocity_stride)) goto fail;
    in->held = 3;
    if (fg_get_doubles(args[3], rows, "soc", &in->views[3])) goto fail;
    in->held = 4;
    if (fg_get_doubles(args[4], 3, "origin", &in->views[4])) goto fail;
    in->held = 5;
    in->packed = packed->buf;
    in->target = in->views[1].buf;
    in->velocity = in->views[2].buf;
    in->soc = in->views[3].buf;
    in->origin = in->views[4].buf;
    return 0;
fail:
    release_inputs(in);
    return -1;
}

/* A writable (rows, columns) C-contiguous float32 buffer. */
static int take_output(PyObject *object, Py_ssize_t columns, Py_buffer *out) {
    if (PyObject_GetBuffer(object, out, PyBUF_ND | PyBUF_FORMAT | PyBUF_WRITABLE)) return -1;
    if (out->ndim != 2 || out->shape[1] != columns || !fg_is_float32(out)) {
        PyBuffer_Release(out);
        PyErr_Format(PyExc_TypeError, "out must be an (N, %zd) C-contiguous float32 array", columns);
        return -1;
    }
    return 0;
}

/* `row` clipped into [low, high] (low <= high) and rounded to float32 (NaN passes through, as with
 * np.maximum/minimum). Each bound is one select of the form x86's maxpd/minpd computes (the second operand when
 * the comparison fails, NaN included), so the loop vectorises. */
static void store_clipped(const double *row, Py_ssize_t size, const double *low, const double *high, float *out) {
    for (Py_ssize_t j = 0; j < size; ++j) {
        double value = low[j] > row[j] ? low[j] : row[j];
        value = high[j] < value ? high[j] : value;
        out[j] = (float)value;
    }
}

/* ------------------------------------------------------------------------- the single-UAV layout */

/* The single-UAV layout: K obstacle slots within R, and the world's obstacles. */
typedef struct {
    Py_ssize_t nearest, size, obstacle_count;
    double radius;
    double *obstacles; /* obstacle_count rows of OBSTACLE_WIDTH */
} OwnLayout;

static int own_layout_init(OwnLayout *own, Py_ssize_t nearest, double radius, PyObject *obstacles, Py_ssize_t obstacle_count) {
    if (nearest < 0 || obstacle_count < 0 || !(radius > 0.0)) {
        PyErr_SetString(PyExc_ValueError, "nearest and obstacle_count must be >= 0 and radius > 0");
        return -1;
    }
    own->nearest = nearest;
    own->radius = radius;
    own->obstacle_count = obstacle_count;
    own->size = OWN_HEAD + 4 * nearest + 1;
    own->obstacles = fg_copy_doubles(obstacles, OBSTACLE_WIDTH * obstacle_count, "obstacles");
    return own->obstacles != NULL ? 0 : -1;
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
static void obstacle_features(const OwnLayout *own, const double *point, double *features) {
    Py_ssize_t found = 0;
    for (Py_ssize_t k = 0; k < own->nearest; ++k) {
        double *slot = features + 4 * k;
        slot[0] = slot[1] = slot[2] = 0.0;
        slot[3] = own->radius;
    }
    for (Py_ssize_t m = 0; m < own->obstacle_count && own->nearest > 0; ++m) {
        double closest[3], entry[4];
        closest_point(own->obstacles + OBSTACLE_WIDTH * m, point, closest);
        for (int k = 0; k < 3; ++k) entry[k] = closest[k] - point[k];
        entry[3] = sqrt(entry[0] * entry[0] + entry[1] * entry[1] + entry[2] * entry[2]);
        if (!(entry[3] <= own->radius)) continue;
        Py_ssize_t place = found < own->nearest ? found : own->nearest;
        while (place > 0 && precedes(entry, features + 4 * (place - 1))) --place;
        if (place >= own->nearest) continue;
        Py_ssize_t last = found < own->nearest ? found : own->nearest - 1; /* entries to shift end here */
        memmove(features + 4 * (place + 1), features + 4 * place, sizeof(double) * 4 * (last - place));
        memcpy(features + 4 * place, entry, sizeof entry);
        found += found < own->nearest;
    }
}

/* Vehicle i's single-UAV observation (own->size values, unclipped) into `row`. */
static void own_row(const OwnLayout *own, const StateInputs *in, Py_ssize_t i, double *row) {
    const double *state = in->packed + in->width * i;
    const double *target = in->target + in->target_stride * i;
    const double *target_velocity = in->velocity + in->velocity_stride * i;
    for (int k = 0; k < 3; ++k) {
        row[k] = state[FG_PACKED_POSITION + k] - in->origin[k];
        row[7 + k] = state[FG_PACKED_VELOCITY + k];
        row[10 + k] = state[FG_PACKED_BODY_RATES + k];
        row[OWN_TARGET_OFFSET + k] = target[k] - state[FG_PACKED_POSITION + k];
        row[16 + k] = target_velocity[k];
    }
    for (int k = 0; k < 4; ++k) row[3 + k] = state[FG_PACKED_QUATERNION + k];
    obstacle_features(own, state + FG_PACKED_POSITION, row + OWN_HEAD);
    row[own->size - 1] = in->soc[i];
}

/* ------------------------------------------------------------------------------- ObservationWriter */

typedef struct {
    PyObject_HEAD
    OwnLayout own;
    double *low, *high, *row; /* bounds and a scratch row, own.size each */
    int state;                /* UNINITIALISED, INITIALISING (or failed) or READY */
} ObservationWriter;

/* ObservationWriter(nearest, radius, obstacles, obstacle_count, low, high)
 *   nearest: K obstacle slots; radius: R, m; obstacles: (M, 8) float64 rows (kind, parameters);
 *   low, high: the observation bounds as float64 arrays of the observation's size. */
static int ObservationWriter_init(ObservationWriter *self, PyObject *args, PyObject *kwargs) {
    PyObject *obstacles, *low, *high;
    Py_ssize_t nearest, obstacle_count;
    double radius;
    static char *keywords[] = {"nearest", "radius", "obstacles", "obstacle_count", "low", "high", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "ndOnOO", keywords, &nearest, &radius, &obstacles, &obstacle_count, &low, &high)) {
        return -1;
    }
    if (self->state != UNINITIALISED) {
        PyErr_SetString(PyExc_RuntimeError, "an ObservationWriter is initialised once");
        return -1;
    }
    self->state = INITIALISING;
    if (own_layout_init(&self->own, nearest, radius, obstacles, obstacle_count)) return -1;
    Py_ssize_t size = self->own.size;
    if ((self->low = fg_copy_doubles(low, size, "low")) == NULL || (self->high = fg_copy_doubles(high, size, "high")) == NULL) {
        return -1;
    }
    self->row = PyMem_Malloc(sizeof(double) * size);
    if (self->row == NULL) return PyErr_NoMemory(), -1;
    self->state = READY;
    return 0;
}

/* write(out, packed, target_position, target_velocity, soc, origin): the observations of N vehicles into
 * out, (N, size) float32, clipped into the bounds.
 *   packed: (N, W) float64 packed states (W >= 13, C-contiguous), world ENU, SI;
 *   target_position (m), target_velocity (m/s): (3,) for every vehicle or (N, 3), float64;
 *   soc: (N,) float64; origin: (3,) float64, m. */
static PyObject *ObservationWriter_write(ObservationWriter *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "write(out, packed, target_position, target_velocity, soc, origin)");
        return NULL;
    }
    if (self->state != READY) {
        PyErr_SetString(PyExc_RuntimeError, "the ObservationWriter was not initialised");
        return NULL;
    }
    Py_buffer out;
    StateInputs in;
    if (take_output(args[0], self->own.size, &out)) return NULL;
    if (take_inputs(args + 1, out.shape[0], &in)) {
        PyBuffer_Release(&out);
        return NULL;
    }
    for (Py_ssize_t i = 0; i < in.rows; ++i) {
        own_row(&self->own, &in, i, self->row);
        store_clipped(self->row, self->own.size, self->low, self->high, (float *)out.buf + self->own.size * i);
    }
    release_inputs(&in);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static void ObservationWriter_dealloc(ObservationWriter *self) {
    PyMem_Free(self->own.obstacles);
    PyMem_Free(self->low);
    PyMem_Free(self->high);
    PyMem_Free(self->row);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyMethodDef ObservationWriter_methods[] = {
    {"write", (PyCFunction)(void (*)(void))ObservationWriter_write, METH_FASTCALL,
     "write(out, packed, target_position, target_velocity, soc, origin): single-UAV observation rows into out."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot ObservationWriter_slots[] = {
    {Py_tp_doc, "Packed vehicle states into single-UAV observation rows (see envs/single/observations.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)ObservationWriter_init},
    {Py_tp_dealloc, (void *)ObservationWriter_dealloc},
    {Py_tp_methods, ObservationWriter_methods},
    {0, NULL},
};

PyType_Spec fg_observation_writer_spec = {
    "formation_gym.envs.native._env_step.ObservationWriter", sizeof(ObservationWriter), 0, Py_TPFLAGS_DEFAULT,
    ObservationWriter_slots,
};

/* --------------------------------------------------------------------------------- FormationWriter */

typedef struct {
    PyObject_HEAD
    OwnLayout own;
    Py_ssize_t count, slots, feature_count, size;
    int joint;         /* every other agent in index order (else the nearest within range) */
    double range;      /* communication range R, m */
    double *low, *high, *row; /* bounds and a scratch row, size each */
    double *distances; /* count x count centre distances, m */
    Py_ssize_t *order; /* one agent's chosen neighbours */
    int state;         /* UNINITIALISED, INITIALISING (or failed) or READY */
} FormationWriter;

/* FormationWriter(nearest, radius, obstacles, obstacle_count, count, slots, joint, comm_range, feature_count, low, high)
 *   the own block's nearest, radius and obstacles as ObservationWriter's; count: N agents; slots: S neighbour
 *   slots (N - 1 when joint); joint: 1 for every other agent in index order, 0 for the S nearest within
 *   comm_range (m); feature_count: F task features; low, high: the bounds of the whole row (float64). */
static int FormationWriter_init(FormationWriter *self, PyObject *args, PyObject *kwargs) {
    PyObject *obstacles, *low, *high;
    Py_ssize_t nearest, obstacle_count;
    double radius;
    static char *keywords[] = {"nearest", "radius", "obstacles", "obstacle_count", "count", "slots", "joint",
                               "comm_range", "feature_count", "low", "high", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "ndOnnnpdnOO", keywords, &nearest, &radius, &obstacles,
                                     &obstacle_count, &self->count, &self->slots, &self->joint, &self->range,
                                     &self->feature_count, &low, &high)) {
        return -1;
    }
    if (self->state != UNINITIALISED) {
        PyErr_SetString(PyExc_RuntimeError, "a FormationWriter is initialised once");
        return -1;
    }
    self->state = INITIALISING;
    if (self->count < 1 || self->slots < 0 || self->feature_count < 0 || (self->joint && self->slots != self->count - 1)) {
        PyErr_SetString(PyExc_ValueError, "count must be >= 1, slots and feature_count >= 0 (slots = count - 1 when joint)");
        return -1;
    }
    if (own_layout_init(&self->own, nearest, radius, obstacles, obstacle_count)) return -1;
    self->size = self->own.size + SLOT_SIZE * self->slots + self->feature_count;
    if ((self->low = fg_copy_doubles(low, self->size, "low")) == NULL
        || (self->high = fg_copy_doubles(high, self->size, "high")) == NULL) {
        return -1;
    }
    self->row = PyMem_Malloc(sizeof(double) * self->size);
    self->distances = PyMem_Malloc(sizeof(double) * self->count * self->count);
    self->order = PyMem_Malloc(sizeof(Py_ssize_t) * self->count);
    if (self->row == NULL || self->distances == NULL || self->order == NULL) return PyErr_NoMemory(), -1;
    self->state = READY;
    return 0;
}

/* The centre distances between every pair, m: sqrt of the squares of p_j - p_i summed x, y, z in turn (the
 * bits of np.linalg.norm(gaps, axis=-1)). */
static void centre_distances(FormationWriter *self, const StateInputs *in) {
    for (Py_ssize_t i = 0; i < self->count; ++i) {
        const double *a = in->packed + in->width * i + FG_PACKED_POSITION;
        for (Py_ssize_t j = 0; j < self->count; ++j) {
            const double *b = in->packed + in->width * j + FG_PACKED_POSITION;
            double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
            self->distances[self->count * i + j] = sqrt(dx * dx + dy * dy + dz * dz);
        }
    }
}

/* Agent i's neighbours into self->order: every other agent in index order (joint), or those within range
 * sorted by distance (ties by index), at most S. Returns how many. */
static Py_ssize_t choose_neighbours(FormationWriter *self, Py_ssize_t i) {
    const double *distance = self->distances + self->count * i;
    Py_ssize_t chosen = 0;
    for (Py_ssize_t j = 0; j < self->count; ++j) {
        if (j == i) continue;
        if (self->joint) {
            self->order[chosen++] = j;
            continue;
        }
        if (!(distance[j] <= self->range)) continue;
        Py_ssize_t place = chosen;
        while (place > 0 && distance[self->order[place - 1]] > distance[j]) --place;
        memmove(self->order + place + 1, self->order + place, sizeof(Py_ssize_t) * (chosen - place));
        self->order[place] = j;
        ++chosen;
    }
    return chosen < self->slots ? chosen : self->slots;
}

/* The least distance to another agent (np.min over the row without the diagonal: NaN if any is NaN,
 * inf for a single agent). */
static double nearest_neighbour(const FormationWriter *self, Py_ssize_t i) {
    double least = INFINITY;
    for (Py_ssize_t j = 0; j < self->count; ++j) {
        double distance = self->distances[self->count * i + j];
        if (j != i && !isnan(least) && (isnan(distance) || distance < least)) least = distance;
    }
    return least;
}

/* write(out, packed, target_position, target_velocity, soc, origin, features, distances): the N agents'
 * observations into out, (N, size) float32, clipped into the bounds; the inputs as ObservationWriter.write's,
 * features (N, F) float64 (None when F = 0); distances, (2, N) float64, receives each agent's nearest-neighbour
 * distance (row 0) and its distance to its target (row 1), m, both in the bits of np.linalg.norm(axis=-1). */
static PyObject *FormationWriter_write(FormationWriter *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 8) {
        PyErr_SetString(PyExc_TypeError, "write(out, packed, target_position, target_velocity, soc, origin, features, distances)");
        return NULL;
    }
    if (self->state != READY) {
        PyErr_SetString(PyExc_RuntimeError, "the FormationWriter was not initialised");
        return NULL;
    }
    Py_buffer out, features = {0}, measured; /* measured: the (2, N) distances written for info */
    StateInputs in;
    if (take_output(args[0], self->size, &out)) return NULL;
    if (out.shape[0] != self->count) {
        PyBuffer_Release(&out);
        PyErr_Format(PyExc_TypeError, "out must have %zd rows", self->count);
        return NULL;
    }
    if (take_inputs(args + 1, self->count, &in)) {
        PyBuffer_Release(&out);
        return NULL;
    }
    int failed = self->feature_count > 0 && fg_get_doubles(args[6], self->count * self->feature_count, "features", &features);
    if (!failed && PyObject_GetBuffer(args[7], &measured, PyBUF_ND | PyBUF_FORMAT | PyBUF_WRITABLE) == 0) {
        if (!fg_is_float64(&measured) || measured.len != 16 * self->count) {
            PyBuffer_Release(&measured);
            PyErr_Format(PyExc_TypeError, "distances must be a writable (2, %zd) float64 array", self->count);
            failed = 1;
        }
    } else {
        failed = 1;
    }
    if (failed) {
        if (features.obj != NULL) PyBuffer_Release(&features);
        release_inputs(&in);
        PyBuffer_Release(&out);
        return NULL;
    }
    centre_distances(self, &in);
    Py_ssize_t own_size = self->own.size;
    for (Py_ssize_t i = 0; i < self->count; ++i) {
        double *row = self->row;
        own_row(&self->own, &in, i, row);
        const double *me = in.packed + in.width * i;
        Py_ssize_t chosen = choose_neighbours(self, i);
        for (Py_ssize_t s = 0; s < self->slots; ++s) {
            double *slot = row + own_size + SLOT_SIZE * s;
            if (s >= chosen) {
                for (int k = 0; k < 6; ++k) slot[k] = 0.0;
                slot[6] = self->range;
                slot[7] = 0.0;
                continue;
            }
            Py_ssize_t j = self->order[s];
            const double *other = in.packed + in.width * j;
            for (int k = 0; k < 3; ++k) {
                slot[k] = other[FG_PACKED_POSITION + k] - me[FG_PACKED_POSITION + k];
                slot[3 + k] = other[FG_PACKED_VELOCITY + k] - me[FG_PACKED_VELOCITY + k];
            }
            slot[6] = self->distances[self->count * i + j];
            slot[7] = 1.0;
        }
        if (self->feature_count > 0) {
            memcpy(row + own_size + SLOT_SIZE * self->slots, (const double *)features.buf + self->feature_count * i,
                   sizeof(double) * self->feature_count);
        }
        store_clipped(row, self->size, self->low, self->high, (float *)out.buf + self->size * i);
        const double *offset = row + OWN_TARGET_OFFSET;
        ((double *)measured.buf)[i] = nearest_neighbour(self, i);
        ((double *)measured.buf)[self->count + i] = sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2]);
    }
    if (features.obj != NULL) PyBuffer_Release(&features);
    PyBuffer_Release(&measured);
    release_inputs(&in);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static void FormationWriter_dealloc(FormationWriter *self) {
    PyMem_Free(self->own.obstacles);
    PyMem_Free(self->low);
    PyMem_Free(self->high);
    PyMem_Free(self->row);
    PyMem_Free(self->distances);
    PyMem_Free(self->order);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

static PyMethodDef FormationWriter_methods[] = {
    {"write", (PyCFunction)(void (*)(void))FormationWriter_write, METH_FASTCALL,
     "write(out, packed, target_position, target_velocity, soc, origin, features, distances): formation observation rows into out."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot FormationWriter_slots[] = {
    {Py_tp_doc, "Packed vehicle states into formation observation rows (see envs/formation/observations.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)FormationWriter_init},
    {Py_tp_dealloc, (void *)FormationWriter_dealloc},
    {Py_tp_methods, FormationWriter_methods},
    {0, NULL},
};

PyType_Spec fg_formation_writer_spec = {
    "formation_gym.envs.native._env_step.FormationWriter", sizeof(FormationWriter), 0, Py_TPFLAGS_DEFAULT,
    FormationWriter_slots,
};
