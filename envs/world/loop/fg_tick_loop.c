/* The controller tick loop of a world, in C: formation_gym.envs.world._tick_loop (fg_loop.h).
 *
 * One Loop holds a world's bodies (pybullet's, fg_bullet_bodies.c, or the analytic rigid-body model's, src/fg_rigid.c)
 * and the world's buffers. Loop.run(ticks, ...) flies `ticks` controller ticks without returning to the interpreter:
 * per tick an optional estimator (the sensor estimator's fgs_estimate) turns the true packed states into the
 * estimate rows and an optional controller (the firmware's fg_step_rows) turns those (or the true rows, without an
 * estimator) into rotor commands; per substep the world arithmetic of fg_world.c (motor lag, ground effect, wrench,
 * drag, wind, downwash) gives each body one force and one torque, then the bodies step, their states are read and
 * their contacts listed; per tick the states are packed and an optional observer (the energy meter's
 * fge_meter_tick) accounts the tick, and an optional trace records the tick (Loop.set_trace: the packed rows, packed
 * there directly, and a copy of a tally, the meter's cumulative energy). The Python World (world.py) owns every
 * buffer and keeps it alive. Once the world is closed (Loop.close) every run and read refuses.
 */
#include "fg_loop.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

void *loop_pointer(PyObject *value) {
    return value == Py_None ? NULL : PyLong_AsVoidPtr(value);
}

/* Every contact of the analytic bodies after a substep, vehicle by vehicle. */
static int rigid_contacts(Loop *self, int tick) {
    rigid_bodies *rigid = &self->rigid;
    for (int i = 0; i < self->n; ++i) {
        int count = fgw_rigid_contacts(rigid->params, self->n, self->group_size, rigid->bodies, i, rigid->obstacles,
                                       rigid->obstacle_count, rigid->kinds, rigid->others);
        for (int k = 0; k < count; ++k) {
            if (loop_append_contact(self, tick, i, rigid->kinds[k], rigid->others[k])) {
                return -1;
            }
        }
    }
    return 0;
}

/* The bodies' states into the raw rows. */
static int read_bodies(Loop *self) {
    if (self->analytic) {
        fgw_rigid_read(self->n, self->rigid.bodies, self->raw);
        return 0;
    }
    return bullet_read(self);
}

/* Refuse a closed loop; on pybullet, the b3 client for this call. */
static int connect_bodies(Loop *self) {
    if (self->closed) {
        PyErr_SetString(PyExc_RuntimeError, "this tick loop was closed with its world");
        return -1;
    }
    return self->analytic ? 0 : bullet_connect(self);
}

static int substep(Loop *self, const double *commands, Py_ssize_t stride, const double *noise, int tick, int last,
                   int *bad_command) {
    const double *air = self->moving_air ? self->air : NULL;
    for (int i = 0; i < self->n; ++i) {
        const double *v = self->raw + FG_RAW_WIDTH * i + FG_RAW_VELOCITY;
        self->speed_before[i] = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    }
    *bad_command = fgw_substep_forces(self->model, self->n, self->raw, commands, stride, air, self->speeds,
                                      self->thrusts, self->force, self->torque);
    if (*bad_command >= 0) {
        return 0;
    }
    if (self->wind != NULL) {
        fgw_wind_step(self->wind, self->wind_state, noise, self->wind_velocity);
    }
    int read = self->state_every_substep || last;
    if (self->analytic) { /* the step writes the raw rows itself, from the bodies it holds (fgw_rigid_step) */
        fgw_rigid_step(self->rigid.params, self->n, self->rigid.bodies, self->force, self->torque,
                       read ? self->raw : NULL);
    } else if (bullet_step(self) || (read && bullet_read(self))) {
        return -1;
    }
    if (self->moving_air) {
        fgw_air_velocity_grouped(self->model, self->n, self->group_size, self->raw, self->thrusts, self->wind_velocity,
                                 self->air);
    }
    return self->analytic ? rigid_contacts(self, tick) : bullet_contacts(self, tick);
}

/* Where tick `tick` of the run packs its rows: straight into the trace while it has room (a traced tick's rows are
 * written once, where Python reads them, not packed and then copied), else into the packed rows. */
static double *tick_rows(const Loop *self, int tick) {
    if (self->trace_rows != NULL && tick < self->trace_capacity) {
        return self->trace_rows + (size_t)tick * (size_t)self->n * FG_PACKED_WIDTH;
    }
    return self->packed;
}

/* The tally of tick `tick` of the run into the trace, after the observer accounted the tick. */
static void record_tally(Loop *self, int tick) {
    size_t n = (size_t)self->n;
    memcpy(self->trace_tallies + (size_t)tick * n, self->trace_tally, n * sizeof(double));
}

/* Least squared distance between two centres of the vehicles first .. last - 1 at the last read (inf for one
 * vehicle), m^2. */
static double least_squared_separation(const Loop *self, int first, int last) {
    double least = INFINITY;
    for (int i = first; i < last; ++i) {
        const double *a = self->raw + FG_RAW_WIDTH * i + FG_RAW_POSITION;
        for (int j = i + 1; j < last; ++j) {
            const double *b = self->raw + FG_RAW_WIDTH * j + FG_RAW_POSITION;
            double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
            double squared = dx * dx + dy * dy + dz * dz;
            least = squared < least ? squared : least;
        }
    }
    return least;
}

static void pack(Loop *self, double *packed) {
    fgw_pack_states(self->n, self->raw, self->speeds, self->thrusts, self->moving_air ? self->air : NULL, packed);
}

/* A C-contiguous float64 buffer of exactly `count` doubles (None: no buffer, *data = NULL). */
static int get_doubles(PyObject *object, Py_ssize_t count, const char *name, Py_buffer *view, const double **data) {
    *data = NULL;
    view->obj = NULL;
    if (object == Py_None) {
        return 0;
    }
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return -1;
    }
    if (view->itemsize != 8 || view->format == NULL || strcmp(view->format, "d") != 0 || view->len < 8 * count) {
        PyErr_Format(PyExc_ValueError, "%s must be a C-contiguous float64 array of at least %zd values", name, count);
        PyBuffer_Release(view);
        return -1;
    }
    *data = (const double *)view->buf;
    return 0;
}

/* The rows last packed (`latest`, a tick's rows in the trace or the packed rows) into the packed rows, where Python
 * and the next run read the states. */
static void publish_rows(Loop *self, const double *latest) {
    if (latest != self->packed) {
        memcpy(self->packed, latest, (size_t)self->n * FG_PACKED_WIDTH * sizeof(double));
    }
}

static PyObject *fly(Loop *self, int ticks, const double *given, const double *noise) {
    Py_ssize_t stride = 4;
    if (connect_bodies(self)) {
        return NULL;
    }
    if (given == NULL && self->controller == NULL) {
        PyErr_SetString(PyExc_ValueError, "no rotor commands and no controller");
        return NULL;
    }
    if (self->wind != NULL && noise == NULL && ticks > 0) {
        PyErr_SetString(PyExc_ValueError, "the wind needs its noise");
        return NULL;
    }
    self->contacts.count = 0;
    int bad_command = -1, bad_observer = -1, tick = 0, failed = 0;
    const double *latest = self->packed; /* the states the next tick starts from */
    double least = INFINITY;
    int groups = self->separations != NULL ? self->n / self->group_size : 0;
    for (int g = 0; g < groups; ++g) {
        self->separations[g] = INFINITY;
    }
    for (; tick < ticks; ++tick) {
        if (!self->analytic && bullet_switch_ground_pairs(self)) {
            failed = 1;
            break;
        }
        const double *commands = given;
        if (commands == NULL) {
            const double *rows = latest;
            if (self->estimator != NULL) {
                self->estimator(self->estimator_context, latest, self->estimates);
                rows = self->estimates;
            }
            self->controller(self->controller_context, rows);
            commands = self->controller_commands;
            stride = self->controller_stride;
        }
        for (int s = 0; s < self->substeps && !failed && bad_command < 0; ++s) {
            const double *substep_noise = noise == NULL ? NULL : noise + 3 * ((size_t)tick * self->substeps + s);
            int last = s == self->substeps - 1;
            failed = substep(self, commands, stride, substep_noise, tick, last, &bad_command);
        }
        if (failed || bad_command >= 0) {
            break;
        }
        double *packed = tick_rows(self, tick);
        pack(self, packed);
        latest = packed;
        if (self->measure_separation && groups == 0) {
            double squared = least_squared_separation(self, 0, self->n);
            least = squared < least ? squared : least;
        }
        for (int g = 0; g < groups && self->measure_separation; ++g) {
            double squared = least_squared_separation(self, g * self->group_size, (g + 1) * self->group_size);
            self->separations[g] = squared < self->separations[g] ? squared : self->separations[g];
        }
        if (given == NULL && self->observer != NULL) {
            bad_observer = self->observer(self->observer_context, packed);
            if (bad_observer >= 0) {
                break;
            }
        }
        if (packed != self->packed && self->trace_tally != NULL) {
            record_tally(self, tick);
        }
    }
    publish_rows(self, latest);
    PyObject *events, *event_ticks;
    if (failed || contacts_events(&self->contacts, &events, &event_ticks)) {
        return NULL;
    }
    if (groups > 0) {
        for (int g = 0; g < groups; ++g) {
            self->separations[g] = sqrt(self->separations[g]);
        }
        return Py_BuildValue("(iiiNNO)", tick, bad_command, bad_observer, events, event_ticks, Py_None);
    }
    return Py_BuildValue("(iiiNNd)", tick, bad_command, bad_observer, events, event_ticks, sqrt(least));
}

/* run(ticks, commands, noise) -> (ticks flown, bad command index, bad observer index, events, their ticks, least
 * separation). The events are the run's collision events and their ticks (of the run) the same-length tuple
 * (contacts_events). The least separation is that of the vehicle centres over the ends of the ticks flown, m (inf
 * for one vehicle, or when the loop does not measure it); with several vehicle groups it is None, and each group's
 * least separation (inf for a group of one) is in the separations buffer.
 * commands: (n, 4) rotor speed commands (C-contiguous float64) held over every tick (the hooks stay idle), or
 * None to fly the closed loop (estimator and controller before and observer after each tick); noise: ticks *
 * substeps * 3 unit normals for the wind filter, or None. */
static PyObject *Loop_run(Loop *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "run(ticks, commands, noise)");
        return NULL;
    }
    int ticks = (int)PyLong_AsLong(args[0]);
    if (ticks < 0 || PyErr_Occurred()) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "ticks must be >= 0");
        return NULL;
    }
    Py_buffer commands_view, noise_view;
    const double *given, *noise;
    if (get_doubles(args[1], 4 * (Py_ssize_t)self->n, "commands", &commands_view, &given)) {
        return NULL;
    }
    Py_ssize_t noise_count = self->wind != NULL ? 3 * (Py_ssize_t)ticks * self->substeps : 0;
    if (get_doubles(args[2], noise_count, "noise", &noise_view, &noise)) {
        PyBuffer_Release(&commands_view);
        return NULL;
    }
    PyObject *result = fly(self, ticks, given, noise);
    if (commands_view.obj != NULL) PyBuffer_Release(&commands_view);
    if (noise_view.obj != NULL) PyBuffer_Release(&noise_view);
    return result;
}

/* read(): the bodies' states into the raw rows, then the air velocity and the packed rows (after a reset). */
static PyObject *Loop_read(Loop *self, PyObject *Py_UNUSED(ignored)) {
    if (connect_bodies(self) || read_bodies(self)) {
        return NULL;
    }
    if (self->moving_air) {
        fgw_air_velocity_grouped(self->model, self->n, self->group_size, self->raw, self->thrusts, self->wind_velocity,
                                 self->air);
    }
    pack(self, self->packed);
    Py_RETURN_NONE;
}

/* set_controller(function, context, commands, stride): None as function removes it. */
static PyObject *Loop_set_controller(Loop *self, PyObject *args) {
    PyObject *function, *context, *commands;
    Py_ssize_t stride;
    if (!PyArg_ParseTuple(args, "OOOn", &function, &context, &commands, &stride)) {
        return NULL;
    }
    void *address = loop_pointer(function), *data = loop_pointer(context), *rows = loop_pointer(commands);
    if (PyErr_Occurred()) {
        return NULL;
    }
    self->controller = (fg_controller_fn *)address;
    self->controller_context = data;
    self->controller_commands = rows;
    self->controller_stride = stride;
    Py_RETURN_NONE;
}

/* set_estimator(function, context, estimates): estimates holds n x FG_PACKED_WIDTH doubles; None as function
 * removes it (the controller then reads the true rows). */
static PyObject *Loop_set_estimator(Loop *self, PyObject *args) {
    PyObject *function, *context, *estimates;
    if (!PyArg_ParseTuple(args, "OOO", &function, &context, &estimates)) {
        return NULL;
    }
    void *address = loop_pointer(function), *data = loop_pointer(context), *rows = loop_pointer(estimates);
    if (PyErr_Occurred()) {
        return NULL;
    }
    if (address != NULL && rows == NULL) {
        PyErr_SetString(PyExc_ValueError, "set_estimator: an estimator needs its estimate rows");
        return NULL;
    }
    self->estimator = (fg_estimator_fn *)address;
    self->estimator_context = data;
    self->estimates = rows;
    Py_RETURN_NONE;
}

/* set_observer(function, context): None as function removes it. */
static PyObject *Loop_set_observer(Loop *self, PyObject *args) {
    PyObject *function, *context;
    if (!PyArg_ParseTuple(args, "OO", &function, &context)) {
        return NULL;
    }
    void *address = loop_pointer(function), *data = loop_pointer(context);
    if (PyErr_Occurred()) {
        return NULL;
    }
    self->observer = (fg_observer_fn *)address;
    self->observer_context = data;
    Py_RETURN_NONE;
}

/* set_trace(rows, tally, tallies, capacity): record the first `capacity` ticks of each run, rows (capacity x n x
 * FG_PACKED_WIDTH doubles) and tallies (capacity x n doubles, a copy of the n doubles at tally after each tick;
 * tally None: none). None as rows removes the trace. */
static PyObject *Loop_set_trace(Loop *self, PyObject *args) {
    PyObject *rows, *tally, *tallies;
    Py_ssize_t capacity;
    if (!PyArg_ParseTuple(args, "OOOn", &rows, &tally, &tallies, &capacity)) {
        return NULL;
    }
    void *rows_p = loop_pointer(rows), *tally_p = loop_pointer(tally), *tallies_p = loop_pointer(tallies);
    if (PyErr_Occurred()) {
        return NULL;
    }
    if (capacity < 0 || (rows_p != NULL && capacity == 0) || (tally_p != NULL && tallies_p == NULL)) {
        PyErr_SetString(PyExc_ValueError,
                        "set_trace(rows, tally, tallies, capacity): a trace needs capacity > 0 and, with a tally, its copies");
        return NULL;
    }
    self->trace_rows = rows_p;
    self->trace_tally = tally_p;
    self->trace_tallies = tallies_p;
    self->trace_capacity = rows_p == NULL ? 0 : capacity;
    Py_RETURN_NONE;
}

/* analytic=(params address, bodies address, obstacles address or None, obstacle count). */
static int rigid_init(Loop *self, PyObject *arguments) {
    rigid_bodies *rigid = &self->rigid;
    PyObject *params, *bodies, *obstacles;
    if (!PyArg_ParseTuple(arguments, "OOOi", &params, &bodies, &obstacles, &rigid->obstacle_count)) {
        return -1;
    }
    rigid->params = loop_pointer(params);
    rigid->bodies = loop_pointer(bodies);
    rigid->obstacles = loop_pointer(obstacles);
    if (PyErr_Occurred()) {
        return -1;
    }
    if (rigid->params == NULL || rigid->bodies == NULL || rigid->obstacle_count < 0 ||
        (rigid->obstacle_count > 0 && rigid->obstacles == NULL)) {
        PyErr_SetString(PyExc_ValueError, "analytic bodies need params, the bodies' storage and obstacle_count obstacles");
        return -1;
    }
    size_t room = 1 + (size_t)rigid->obstacle_count + (size_t)self->group_size;
    rigid->kinds = PyMem_Calloc(room, sizeof(int));
    rigid->others = PyMem_Calloc(room, sizeof(int));
    if (rigid->kinds == NULL || rigid->others == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    return 0;
}

/* Loop(n, model, substeps, moving_air, state_every_substep, buffers, wind, tick_dt, measure_separation, events, *,
 *      pybullet=None, analytic=None, group_size=n, separations=None)
 * with events = (the collision event class, its kinds by contact code) (contacts_init), buffers = (raw, speeds,
 * thrusts, air, packed, force, torque, speed_before) addresses, wind = (fgw_wind or None for a constant wind, state,
 * velocity) addresses or None for still air, and exactly one of the bodies: pybullet (bullet_init) or analytic
 * (rigid_init). measure_separation: run() measures the least distance between
 * vehicle centres of a group (off for vehicles that do not see each other: it reports inf). group_size: the
 * vehicle groups (fg_loop.h); below n, separations is the address of n / group_size doubles. */
static int Loop_init(Loop *self, PyObject *args, PyObject *kwargs) {
    static char *keywords[] = {"n", "model", "substeps", "moving_air", "state_every_substep", "buffers", "wind",
                               "tick_dt", "measure_separation", "events", "pybullet", "analytic", "group_size",
                               "separations", NULL};
    PyObject *model, *buffers, *wind, *events, *pybullet = Py_None, *analytic = Py_None, *separations = Py_None;
    self->group_size = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "iOippO!OdpO!|$OOiO", keywords, &self->n, &model, &self->substeps,
                                     &self->moving_air, &self->state_every_substep, &PyTuple_Type, &buffers, &wind,
                                     &self->tick_dt, &self->measure_separation, &PyTuple_Type, &events, &pybullet,
                                     &analytic, &self->group_size, &separations)) {
        return -1;
    }
    if (self->contacts.event_type != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "a Loop is initialised once");
        return -1;
    }
    if (contacts_init(&self->contacts, events)) {
        return -1;
    }
    if (self->n < 1 || self->substeps < 1 || PyTuple_GET_SIZE(buffers) != 8 || (pybullet == Py_None) == (analytic == Py_None)) {
        PyErr_SetString(PyExc_ValueError, "bad Loop arguments (n, substeps >= 1, 8 buffers, one kind of bodies)");
        return -1;
    }
    self->group_size = self->group_size == 0 ? self->n : self->group_size;
    self->separations = loop_pointer(separations);
    if (PyErr_Occurred()) {
        return -1;
    }
    if (self->group_size < 1 || self->n % self->group_size != 0 || (self->group_size < self->n) != (self->separations != NULL)) {
        PyErr_SetString(PyExc_ValueError, "bad Loop groups (group_size divides n; separations exactly when below n)");
        return -1;
    }
    double **slots[] = {&self->raw, &self->speeds, &self->thrusts, &self->air,
                        &self->packed, &self->force, &self->torque, &self->speed_before};
    for (int k = 0; k < 8; ++k) {
        *slots[k] = loop_pointer(PyTuple_GET_ITEM(buffers, k));
    }
    self->model = loop_pointer(model);
    if (wind != Py_None) {
        if (!PyTuple_Check(wind) || PyTuple_GET_SIZE(wind) != 3) {
            PyErr_SetString(PyExc_ValueError, "wind must be (fgw_wind or None, state, velocity) addresses or None");
            return -1;
        }
        self->wind = loop_pointer(PyTuple_GET_ITEM(wind, 0));
        self->wind_state = loop_pointer(PyTuple_GET_ITEM(wind, 1));
        self->wind_velocity = loop_pointer(PyTuple_GET_ITEM(wind, 2));
    }
    if (PyErr_Occurred()) {
        return -1;
    }
    self->analytic = analytic != Py_None;
    if (self->analytic) {
        return PyTuple_Check(analytic) ? rigid_init(self, analytic) : (PyErr_SetString(PyExc_TypeError, "analytic must be a tuple"), -1);
    }
    return PyTuple_Check(pybullet) ? bullet_init(self, pybullet) : (PyErr_SetString(PyExc_TypeError, "pybullet must be a tuple"), -1);
}

static void Loop_dealloc(Loop *self) {
    bullet_clear(self);
    contacts_clear(&self->contacts);
    PyMem_Free(self->rigid.kinds);
    PyMem_Free(self->rigid.others);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

/* close(): refuse every later run and read (the world closed its bodies). */
static PyObject *Loop_close(Loop *self, PyObject *Py_UNUSED(ignored)) {
    self->closed = 1;
    self->bullet.client = NULL;
    Py_RETURN_NONE;
}

static PyObject *Loop_use_c_api(Loop *self, PyObject *api) { return bullet_use_c_api(self, api); }

static PyObject *Loop_ground_pairs(Loop *self, PyObject *Py_UNUSED(ignored)) { return bullet_ground_pairs(self); }

static PyMethodDef Loop_methods[] = {
    {"run", (PyCFunction)(void (*)(void))Loop_run, METH_FASTCALL,
     "Fly ticks: (ticks flown, bad command, bad observer, events, event ticks, least separation)."},
    {"read", (PyCFunction)Loop_read, METH_NOARGS, "Read the body states into the raw rows, then pack them."},
    {"ground_pairs", (PyCFunction)Loop_ground_pairs, METH_NOARGS, "Whether each vehicle's ground pair is on (pybullet)."},
    {"set_controller", (PyCFunction)Loop_set_controller, METH_VARARGS, "Set or remove the controller hook."},
    {"set_estimator", (PyCFunction)Loop_set_estimator, METH_VARARGS, "Set or remove the estimator hook."},
    {"set_observer", (PyCFunction)Loop_set_observer, METH_VARARGS, "Set or remove the per-tick observer hook."},
    {"set_trace", (PyCFunction)Loop_set_trace, METH_VARARGS, "Set or remove the per-tick trace of a run."},
    {"use_c_api", (PyCFunction)Loop_use_c_api, METH_O, "Submit through pybullet's b3 C API (a tuple) or its Python functions (None)."},
    {"close", (PyCFunction)Loop_close, METH_NOARGS, "Refuse every later run and read (the world was closed)."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot Loop_slots[] = {
    {Py_tp_doc, "The controller tick loop of a world (see envs/world/tick_loop.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)Loop_init},
    {Py_tp_dealloc, (void *)Loop_dealloc},
    {Py_tp_methods, Loop_methods},
    {0, NULL},
};

static PyType_Spec Loop_spec = {
    "formation_gym.envs.world._tick_loop.Loop", sizeof(Loop), 0, Py_TPFLAGS_DEFAULT, Loop_slots,
};

static int module_exec(PyObject *module) {
    PyObject *type = PyType_FromSpec(&Loop_spec);
    if (type == NULL) {
        return -1;
    }
    int status = PyModule_AddObject(module, "Loop", type);
    if (status) {
        Py_DECREF(type);
    }
    return status;
}

static PyModuleDef_Slot module_slots[] = {{Py_mod_exec, (void *)module_exec}, {0, NULL}};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_tick_loop", "The controller tick loop of a world, in C.", 0, NULL, module_slots,
    NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__tick_loop(void) {
    return PyModuleDef_Init(&module_def);
}
