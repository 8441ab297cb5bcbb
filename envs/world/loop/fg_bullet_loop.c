/* The controller tick loop over pybullet, in C: formation_gym.envs.world._bullet_loop.
 *
 * One Loop holds a pybullet client's bodies and the world's buffers. Loop.run(ticks, ...) flies `ticks`
 * controller ticks without returning to the interpreter: per tick an optional controller (the firmware's
 * fg_step_rows) turns the packed states into rotor commands; per substep the world arithmetic of fg_world.c
 * (motor lag, ground effect, wrench, drag, wind, downwash) gives each body one force and one torque, applied
 * in its link frame at the centre of mass through pybullet's own Python functions, then stepSimulation, the
 * contact list and the body states; per tick the states are packed and an optional observer (the energy
 * meter's fge_meter_tick) accounts the tick, and an optional trace records the tick (Loop.set_trace: the packed
 * rows and a copy of a tally, the meter's cumulative energy). The Python World (world.py) owns every buffer
 * and keeps it alive. Once the world is closed (Loop.close) every run and read refuses; and since pybullet hands a
 * disconnected client's id to the next connection, the C API path also refuses a table entry holding another
 * handle than the one it was given: a loop never steps a client it was not built for.
 *
 * The forces, steps and states go to pybullet one of two ways, with bit-identical results:
 *  - through pybullet's b3 C API (PhysicsClientC_API.h, exported by pybullet's own library), once the Python side
 *    has found the client's handle (bullet_c_api.py): the commands pybullet's Python functions submit, without
 *    their argument parsing and result tuples, and one state request per body for both pose and velocity (the
 *    Python functions request the whole state once for the pose and again for the velocity);
 *  - or through pybullet's Python functions (applyExternalForce, applyExternalTorque, stepSimulation,
 *    getBasePositionAndOrientation, getBaseVelocity) called from C, with the arguments of the Python path.
 * Contacts are always listed by getContactPoints. The rotation matrix is computed here (fgw_rotation, Bullet's
 * formula) instead of by a getMatrixFromQuaternion call. A vehicle out of the ground's reach has its ground pair
 * switched off in pybullet's collision filter (Loop.ground_body), which spares Bullet a narrowphase test per
 * vehicle and step.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fg_world.h" /* and fg_boundary.h: the row layouts and the hook types */

/* Pybullet functions and the constant arguments of their calls. */
typedef struct {
    PyObject *apply_force, *apply_torque, *step_simulation, *contacts, *pose, *velocity, *filter_pair;
    PyObject *client, *link_frame, *base_link, *any_body, *any_link, *origin;
} bullet_api;

/* pybullet's b3 C API: the functions the loop submits its commands with (signatures of PhysicsClientC_API.h;
 * handles are opaque pointers). */
typedef void *b3_handle;
typedef struct {
    b3_handle *slot; /* pybullet's table entry holding this client's handle (read each run: it is 0 once disconnected) */
    b3_handle owned; /* the handle the slot held when the loop was given it: a later connection reusing the id differs */
    int link_frame;  /* EF_LINK_FRAME */
    int (*can_submit)(b3_handle client);
    b3_handle (*force_command)(b3_handle client);
    void (*add_force)(b3_handle command, int body, int link, const double *force, const double *position, int flag);
    void (*add_torque)(b3_handle command, int body, int link, const double *torque, int flag);
    b3_handle (*submit)(b3_handle client, b3_handle command);
    b3_handle (*step_command)(b3_handle client);
    b3_handle (*state_command)(b3_handle client, int body);
    int (*read_state)(b3_handle status, int *body, int *dof_q, int *dof_u, const double **inertial_frame,
                      const double **q, const double **q_dot, const double **reactions);
    b3_handle (*filter_command)(b3_handle client);
    void (*filter_pair)(b3_handle command, int body_a, int body_b, int link_a, int link_b, int enable);
} b3_api;

typedef struct {
    PyObject_HEAD
    bullet_api api;
    b3_api c_api;
    b3_handle client; /* the connected b3 client of the current run, NULL while the Python functions are used */
    int closed;       /* Loop.close() was called: run and read refuse (the client id may be another world's now) */
    int *body_ids;    /* vehicle body ids, for the b3 calls */
    PyObject *bodies; /* tuple of body ids (PyLong), one per vehicle */
    int n, substeps, moving_air, state_every_substep;
    Py_ssize_t body_count;
    int *body_kind, *body_index; /* per pybullet body id: kind code (-1 none) and index */
    const fgw_model *model;
    const fgw_wind *wind;
    double *wind_state, *wind_velocity;
    double *raw, *speeds, *thrusts, *air, *packed, *force, *torque, *speed_before;
    /* Contact screen: getContactPoints is skipped in a substep where no vehicle's bounding sphere (radius plus
     * margin) reaches the ground, an obstacle's box or another vehicle's sphere: no contact is possible then. */
    double reach;            /* bounding-sphere radius + margin, m */
    int ground;              /* a ground plane at z = 0 */
    Py_ssize_t box_count;
    const double *boxes;     /* box_count x 6: axis-aligned bounds (x0, y0, z0, x1, y1, z1) of the obstacles, m */
    /* Ground pairs: Bullet tests every vehicle against the infinite ground plane in every step, contact or not.
     * Before each tick the loop switches a vehicle's ground pair off (pybullet's collision filter) while the
     * vehicle cannot reach the ground within the tick (centre above reach + speed x tick), and back on before
     * it can: the contacts are those of the unfiltered world, the narrowphase work is skipped. */
    int ground_body;               /* the plane's body id, -1 without one or with switching off */
    unsigned char *ground_pair_on; /* per vehicle: its ground pair is enabled */
    double tick_dt;                /* controller period, s */
    fg_controller_fn *controller;
    void *controller_context;
    const double *controller_commands;
    Py_ssize_t controller_stride;
    fg_observer_fn *observer;
    void *observer_context;
    /* The trace of a run (Loop.set_trace): after tick k < trace_capacity, the packed rows into trace_rows + k n
     * FG_PACKED_WIDTH and the n doubles of trace_tally into trace_tallies + k n. trace_rows NULL: no trace. */
    double *trace_rows, *trace_tallies;
    const double *trace_tally;
    Py_ssize_t trace_capacity;
} Loop;

static void *as_pointer(PyObject *value) {
    return value == Py_None ? NULL : PyLong_AsVoidPtr(value);
}

static int call_ignoring_result(PyObject *function, PyObject *const *args, size_t count) {
    PyObject *result = PyObject_Vectorcall(function, args, count, NULL);
    if (result == NULL) {
        return -1;
    }
    Py_DECREF(result);
    return 0;
}

static PyObject *vector3(const double *v) {
    return Py_BuildValue("(ddd)", v[0], v[1], v[2]);
}

/* Copy a tuple of `count` floats into out. */
static int read_floats(PyObject *tuple, Py_ssize_t count, double *out) {
    if (!PyTuple_Check(tuple) || PyTuple_GET_SIZE(tuple) != count) {
        PyErr_SetString(PyExc_TypeError, "pybullet returned an unexpected state layout");
        return -1;
    }
    for (Py_ssize_t k = 0; k < count; ++k) {
        out[k] = PyFloat_AsDouble(PyTuple_GET_ITEM(tuple, k));
    }
    return PyErr_Occurred() ? -1 : 0;
}

/* Two tuples of `first` and `second` floats, as getBasePositionAndOrientation and getBaseVelocity return. */
static int read_pair(PyObject *function, PyObject *body, PyObject *client, Py_ssize_t first, double *a,
                     Py_ssize_t second, double *b) {
    PyObject *args[2] = {body, client};
    PyObject *pair = PyObject_Vectorcall(function, args, 2, NULL);
    if (pair == NULL) {
        return -1;
    }
    int status = -1;
    if (PyTuple_Check(pair) && PyTuple_GET_SIZE(pair) == 2) {
        status = read_floats(PyTuple_GET_ITEM(pair, 0), first, a) || read_floats(PyTuple_GET_ITEM(pair, 1), second, b);
    } else {
        PyErr_SetString(PyExc_TypeError, "pybullet returned an unexpected state layout");
    }
    Py_DECREF(pair);
    return status ? -1 : 0;
}

/* One b3 state request per body: q = position, quaternion; q_dot = velocity, angular velocity (world frame). */
static int read_states_c(Loop *self) {
    for (int i = 0; i < self->n; ++i) {
        double *row = self->raw + FG_RAW_WIDTH * i;
        b3_handle status = self->c_api.submit(self->client, self->c_api.state_command(self->client, self->body_ids[i]));
        const double *q = NULL, *q_dot = NULL;
        if (!self->c_api.read_state(status, NULL, NULL, NULL, NULL, &q, &q_dot, NULL)) {
            PyErr_SetString(PyExc_RuntimeError, "pybullet's state request for a vehicle failed");
            return -1;
        }
        memcpy(row + FG_RAW_POSITION, q, 3 * sizeof(double));
        memcpy(row + FG_RAW_QUATERNION, q + 3, 4 * sizeof(double));
        memcpy(row + FG_RAW_VELOCITY, q_dot, 3 * sizeof(double));
        memcpy(row + FG_RAW_ANGULAR_VELOCITY, q_dot + 3, 3 * sizeof(double));
        fgw_rotation(row + FG_RAW_QUATERNION, row + FG_RAW_ROTATION);
    }
    return 0;
}

/* raw rows: position, velocity, quaternion, world angular velocity, rotation matrix. */
static int read_states(Loop *self) {
    if (self->client != NULL) {
        return read_states_c(self);
    }
    for (int i = 0; i < self->n; ++i) {
        double *row = self->raw + FG_RAW_WIDTH * i;
        PyObject *body = PyTuple_GET_ITEM(self->bodies, i);
        if (read_pair(self->api.pose, body, self->api.client, 3, row + FG_RAW_POSITION, 4, row + FG_RAW_QUATERNION) ||
            read_pair(self->api.velocity, body, self->api.client, 3, row + FG_RAW_VELOCITY, 3,
                      row + FG_RAW_ANGULAR_VELOCITY)) {
            return -1;
        }
        fgw_rotation(row + FG_RAW_QUATERNION, row + FG_RAW_ROTATION);
    }
    return 0;
}

/* Every body's force, then its torque, one b3 command each, as the Python functions submit them: pybullet's
 * b3ApplyExternalForce and b3ApplyExternalTorque store a command's second entry over its first (they index the
 * vectors by entry + component, not 3 entry + component), so a command holds one entry. */
static void apply_wrenches_c(Loop *self) {
    static const double origin[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < self->n; ++i) {
        b3_handle command = self->c_api.force_command(self->client);
        self->c_api.add_force(command, self->body_ids[i], -1, self->force + 3 * i, origin, self->c_api.link_frame);
        self->c_api.submit(self->client, command);
        command = self->c_api.force_command(self->client);
        self->c_api.add_torque(command, self->body_ids[i], -1, self->torque + 3 * i, self->c_api.link_frame);
        self->c_api.submit(self->client, command);
    }
}

static int apply_wrenches(Loop *self) {
    if (self->client != NULL) {
        apply_wrenches_c(self);
        return 0;
    }
    for (int i = 0; i < self->n; ++i) {
        PyObject *body = PyTuple_GET_ITEM(self->bodies, i);
        PyObject *force = vector3(self->force + 3 * i), *torque = vector3(self->torque + 3 * i);
        int status = -1;
        if (force != NULL && torque != NULL) {
            PyObject *force_args[6] = {body, self->api.base_link, force, self->api.origin, self->api.link_frame,
                                       self->api.client};
            PyObject *torque_args[5] = {body, self->api.base_link, torque, self->api.link_frame, self->api.client};
            status = call_ignoring_result(self->api.apply_force, force_args, 6) ||
                     call_ignoring_result(self->api.apply_torque, torque_args, 5);
        }
        Py_XDECREF(force);
        Py_XDECREF(torque);
        if (status) {
            return -1;
        }
    }
    return 0;
}

static int vehicle_of(const Loop *self, long body) {
    if (body < 0 || body >= self->body_count || self->body_kind[body] != 2) {
        return -1;
    }
    return self->body_index[body];
}

/* Switch vehicle i's ground pair to `on` (see Loop.ground_pair_on). */
static int set_ground_pair(Loop *self, int i, int on) {
    if (self->client != NULL) {
        b3_handle command = self->c_api.filter_command(self->client);
        self->c_api.filter_pair(command, self->body_ids[i], self->ground_body, -1, -1, on);
        self->c_api.submit(self->client, command);
    } else {
        PyObject *ground = PyLong_FromLong(self->ground_body), *enable = PyLong_FromLong(on);
        int status = -1;
        if (ground != NULL && enable != NULL) {
            PyObject *args[6] = {PyTuple_GET_ITEM(self->bodies, i), ground, self->api.base_link, self->api.base_link,
                                 enable, self->api.client};
            status = call_ignoring_result(self->api.filter_pair, args, 6);
        }
        Py_XDECREF(ground);
        Py_XDECREF(enable);
        if (status) return -1;
    }
    self->ground_pair_on[i] = (unsigned char)on;
    return 0;
}

/* Before a tick: each vehicle's ground pair on exactly when it may reach the ground within the tick. */
static int switch_ground_pairs(Loop *self) {
    for (int i = 0; i < self->n && self->ground_body >= 0; ++i) {
        const double *row = self->raw + FG_RAW_WIDTH * i, *v = row + FG_RAW_VELOCITY;
        double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        int near = !(row[FG_RAW_POSITION + 2] > self->reach + speed * self->tick_dt); /* NaN keeps the pair on */
        if (near != self->ground_pair_on[i] && set_ground_pair(self, i, near)) {
            return -1;
        }
    }
    return 0;
}

/* Whether some vehicle may touch something (the contact screen in Loop). */
static int contact_possible(const Loop *self) {
    double reach = self->reach;
    for (int i = 0; i < self->n; ++i) {
        const double *p = self->raw + FG_RAW_WIDTH * i + FG_RAW_POSITION;
        if (self->ground && p[2] <= reach) {
            return 1;
        }
        for (Py_ssize_t k = 0; k < self->box_count; ++k) {
            const double *box = self->boxes + 6 * k;
            double gap_sq = 0.0;
            for (int a = 0; a < 3; ++a) {
                double below = box[a] - p[a], above = p[a] - box[3 + a];
                double gap = below > 0.0 ? below : (above > 0.0 ? above : 0.0);
                gap_sq += gap * gap;
            }
            if (gap_sq <= reach * reach) {
                return 1;
            }
        }
        for (int j = i + 1; j < self->n; ++j) {
            const double *q = self->raw + FG_RAW_WIDTH * j + FG_RAW_POSITION;
            double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
            if (dx * dx + dy * dy + dz * dz <= 4.0 * reach * reach) {
                return 1;
            }
        }
    }
    return 0;
}

/* Append (tick, vehicle, kind, other index, speed before the substep) for each side of each contact. */
static int collect_contacts(Loop *self, int tick, PyObject *events) {
    PyObject *args[5] = {self->api.any_body, self->api.any_body, self->api.any_link, self->api.any_link,
                         self->api.client};
    PyObject *points = PyObject_Vectorcall(self->api.contacts, args, 5, NULL);
    if (points == NULL) {
        return -1;
    }
    int status = 0;
    if (PyTuple_Check(points)) {
        for (Py_ssize_t p = 0; p < PyTuple_GET_SIZE(points) && !status; ++p) {
            PyObject *point = PyTuple_GET_ITEM(points, p);
            long body_a = PyLong_AsLong(PyTuple_GET_ITEM(point, 1)), body_b = PyLong_AsLong(PyTuple_GET_ITEM(point, 2));
            long sides[2][2] = {{body_a, body_b}, {body_b, body_a}};
            for (int s = 0; s < 2 && !status; ++s) {
                int vehicle = vehicle_of(self, sides[s][0]);
                long other = sides[s][1];
                if (vehicle < 0 || other < 0 || other >= self->body_count || self->body_kind[other] < 0) {
                    continue;
                }
                PyObject *event = Py_BuildValue("(iiiid)", tick, vehicle, self->body_kind[other],
                                                self->body_index[other], self->speed_before[vehicle]);
                status = event == NULL || PyList_Append(events, event);
                Py_XDECREF(event);
            }
        }
    }
    Py_DECREF(points);
    return status || PyErr_Occurred() ? -1 : 0;
}

static int substep(Loop *self, const double *commands, Py_ssize_t stride, const double *noise, int tick, int last,
                   PyObject *events, int *bad_command) {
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
    if (apply_wrenches(self)) {
        return -1;
    }
    if (self->client != NULL) {
        self->c_api.submit(self->client, self->c_api.step_command(self->client));
    } else {
        PyObject *args[1] = {self->api.client};
        if (call_ignoring_result(self->api.step_simulation, args, 1)) {
            return -1;
        }
    }
    if ((self->state_every_substep || last) && read_states(self)) {
        return -1;
    }
    if (self->moving_air) {
        fgw_air_velocity(self->model, self->n, self->raw, self->thrusts, self->wind_velocity, self->air);
    }
    return contact_possible(self) ? collect_contacts(self, tick, events) : 0;
}

static PyObject *fly(Loop *self, int ticks, const double *given, const double *noise);

/* Tick `tick` of the run into the trace (the packed rows, then the tally after the observer accounted it). */
static void record_tick(Loop *self, int tick) {
    size_t n = (size_t)self->n;
    memcpy(self->trace_rows + (size_t)tick * n * FG_PACKED_WIDTH, self->packed, n * FG_PACKED_WIDTH * sizeof(double));
    if (self->trace_tally != NULL) {
        memcpy(self->trace_tallies + (size_t)tick * n, self->trace_tally, n * sizeof(double));
    }
}

/* The b3 client for this call: NULL while the Python functions are used; an error once the loop was closed, or
 * pybullet disconnected the client (its id may hold another connection by now). */
static int connect_client(Loop *self) {
    self->client = NULL;
    if (self->closed) {
        PyErr_SetString(PyExc_RuntimeError, "this tick loop was closed with its world");
        return -1;
    }
    if (self->c_api.slot == NULL) {
        return 0;
    }
    b3_handle client = *self->c_api.slot;
    if (client == NULL || client != self->c_api.owned || !self->c_api.can_submit(client)) {
        PyErr_SetString(PyExc_RuntimeError, "the pybullet client of this world is not connected");
        return -1;
    }
    self->client = client;
    return 0;
}

/* Least squared distance between two vehicle centres at the last read (inf for one vehicle), m^2. */
static double least_squared_separation(const Loop *self) {
    double least = INFINITY;
    for (int i = 0; i < self->n; ++i) {
        const double *a = self->raw + FG_RAW_WIDTH * i + FG_RAW_POSITION;
        for (int j = i + 1; j < self->n; ++j) {
            const double *b = self->raw + FG_RAW_WIDTH * j + FG_RAW_POSITION;
            double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
            double squared = dx * dx + dy * dy + dz * dz;
            least = squared < least ? squared : least;
        }
    }
    return least;
}

static void pack(Loop *self) {
    fgw_pack_states(self->n, self->raw, self->speeds, self->thrusts, self->moving_air ? self->air : NULL, self->packed);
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

/* run(ticks, commands, noise) -> (ticks flown, bad command index, bad observer index, events, least separation).
 * The least separation is that of the vehicle centres over the ends of the ticks flown, m (inf for one vehicle).
 * commands: (n, 4) rotor speed commands (C-contiguous float64) held over every tick (the hooks stay idle), or
 * None to fly the closed loop (controller before and observer after each tick); noise: ticks * substeps * 3
 * unit normals for the wind filter, or None. */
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

static PyObject *fly(Loop *self, int ticks, const double *given, const double *noise) {
    Py_ssize_t stride = 4;
    if (connect_client(self)) {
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
    PyObject *events = PyList_New(0);
    if (events == NULL) {
        return NULL;
    }
    int bad_command = -1, bad_observer = -1, tick = 0;
    double least = INFINITY;
    for (; tick < ticks; ++tick) {
        if (switch_ground_pairs(self)) {
            Py_DECREF(events);
            return NULL;
        }
        const double *commands = given;
        if (commands == NULL) {
            self->controller(self->controller_context, self->packed);
            commands = self->controller_commands;
            stride = self->controller_stride;
        }
        for (int s = 0; s < self->substeps; ++s) {
            const double *substep_noise = noise == NULL ? NULL : noise + 3 * ((size_t)tick * self->substeps + s);
            if (substep(self, commands, stride, substep_noise, tick, s == self->substeps - 1, events, &bad_command)) {
                Py_DECREF(events);
                return NULL;
            }
            if (bad_command >= 0) {
                break;
            }
        }
        if (bad_command >= 0) {
            break;
        }
        pack(self);
        double squared = least_squared_separation(self);
        least = squared < least ? squared : least;
        if (given == NULL && self->observer != NULL) {
            bad_observer = self->observer(self->observer_context, self->packed);
            if (bad_observer >= 0) {
                break;
            }
        }
        if (self->trace_rows != NULL && tick < self->trace_capacity) {
            record_tick(self, tick);
        }
    }
    return Py_BuildValue("(iiiNd)", tick, bad_command, bad_observer, events, sqrt(least));
}

/* read(): the bodies' states into the raw rows, then the packed rows (after a reset). */
static PyObject *Loop_read(Loop *self, PyObject *Py_UNUSED(ignored)) {
    if (connect_client(self) || read_states(self)) {
        return NULL;
    }
    if (self->moving_air) {
        fgw_air_velocity(self->model, self->n, self->raw, self->thrusts, self->wind_velocity, self->air);
    }
    pack(self);
    Py_RETURN_NONE;
}

/* set_controller(function, context, commands, stride): None as function removes it. */
static PyObject *Loop_set_controller(Loop *self, PyObject *args) {
    PyObject *function, *context, *commands;
    Py_ssize_t stride;
    if (!PyArg_ParseTuple(args, "OOOn", &function, &context, &commands, &stride)) {
        return NULL;
    }
    void *address = as_pointer(function), *data = as_pointer(context), *rows = as_pointer(commands);
    if (PyErr_Occurred()) {
        return NULL;
    }
    self->controller = (fg_controller_fn *)address;
    self->controller_context = data;
    self->controller_commands = rows;
    self->controller_stride = stride;
    Py_RETURN_NONE;
}

/* use_c_api(None) or use_c_api((client slot, link frame flag, can_submit, force_command, add_force, add_torque,
 * submit, step_command, state_command, read_state)): addresses in pybullet's library (bullet_c_api.py). */
static PyObject *Loop_use_c_api(Loop *self, PyObject *api) {
    b3_api chosen = {0};
    if (api != Py_None) {
        void **functions[] = {(void **)&chosen.can_submit, (void **)&chosen.force_command, (void **)&chosen.add_force,
                              (void **)&chosen.add_torque, (void **)&chosen.submit, (void **)&chosen.step_command,
                              (void **)&chosen.state_command, (void **)&chosen.read_state,
                              (void **)&chosen.filter_command, (void **)&chosen.filter_pair};
        Py_ssize_t count = (Py_ssize_t)(sizeof functions / sizeof functions[0]);
        if (!PyTuple_Check(api) || PyTuple_GET_SIZE(api) != count + 2) {
            PyErr_SetString(PyExc_ValueError, "use_c_api takes None or (slot, link frame, 10 function addresses)");
            return NULL;
        }
        chosen.slot = as_pointer(PyTuple_GET_ITEM(api, 0));
        chosen.link_frame = (int)PyLong_AsLong(PyTuple_GET_ITEM(api, 1));
        for (Py_ssize_t k = 0; k < count; ++k) {
            *functions[k] = as_pointer(PyTuple_GET_ITEM(api, k + 2));
            if (*functions[k] == NULL && !PyErr_Occurred()) {
                PyErr_SetString(PyExc_ValueError, "use_c_api: a function address is missing");
            }
        }
        if (chosen.slot == NULL && !PyErr_Occurred()) {
            PyErr_SetString(PyExc_ValueError, "use_c_api: the client slot is missing");
        }
        if (PyErr_Occurred()) {
            return NULL;
        }
        chosen.owned = *chosen.slot; /* NULL: not connected there, every run refuses */
    }
    self->c_api = chosen;
    self->client = NULL;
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
    void *rows_p = as_pointer(rows), *tally_p = as_pointer(tally), *tallies_p = as_pointer(tallies);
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

/* set_observer(function, context): None as function removes it. */
static PyObject *Loop_set_observer(Loop *self, PyObject *args) {
    PyObject *function, *context;
    if (!PyArg_ParseTuple(args, "OO", &function, &context)) {
        return NULL;
    }
    void *address = as_pointer(function), *data = as_pointer(context);
    if (PyErr_Occurred()) {
        return NULL;
    }
    self->observer = (fg_observer_fn *)address;
    self->observer_context = data;
    Py_RETURN_NONE;
}

static int load_api(bullet_api *api, PyObject *pybullet, PyObject *client) {
    struct {
        PyObject **slot;
        const char *name;
    } functions[] = {
        {&api->apply_force, "applyExternalForce"}, {&api->apply_torque, "applyExternalTorque"},
        {&api->step_simulation, "stepSimulation"},  {&api->contacts, "getContactPoints"},
        {&api->pose, "getBasePositionAndOrientation"}, {&api->velocity, "getBaseVelocity"},
        {&api->filter_pair, "setCollisionFilterPair"}, {&api->link_frame, "LINK_FRAME"},
    };
    for (size_t k = 0; k < sizeof functions / sizeof functions[0]; ++k) {
        *functions[k].slot = PyObject_GetAttrString(pybullet, functions[k].name);
        if (*functions[k].slot == NULL) {
            return -1;
        }
    }
    Py_INCREF(client);
    api->client = client;
    api->base_link = PyLong_FromLong(-1);
    api->any_body = PyLong_FromLong(-1);
    api->any_link = PyLong_FromLong(-2);
    api->origin = Py_BuildValue("(ddd)", 0.0, 0.0, 0.0);
    return api->base_link && api->any_body && api->any_link && api->origin ? 0 : -1;
}

static void clear_api(bullet_api *api) {
    PyObject **slots[] = {&api->apply_force, &api->apply_torque, &api->step_simulation, &api->contacts, &api->pose,
                          &api->velocity, &api->filter_pair, &api->client, &api->link_frame, &api->base_link, &api->any_body,
                          &api->any_link, &api->origin};
    for (size_t k = 0; k < sizeof slots / sizeof slots[0]; ++k) {
        Py_CLEAR(*slots[k]);
    }
}

/* Loop(pybullet, client, bodies, body_kinds, body_indices, model, substeps, moving_air, state_every_substep,
 *      buffers, wind, screen) with screen = (reach, ground, boxes address, box count, tick dt, switch ground pairs), buffers = (raw, speeds, thrusts, air, packed, force, torque, speed_before) addresses
 *      and wind = (fgw_wind or None for a constant wind, state, velocity) addresses, or None for still air. */
static int Loop_init(Loop *self, PyObject *args, PyObject *kwargs) {
    static char *keywords[] = {"pybullet", "client", "bodies", "body_kinds", "body_indices", "model", "substeps",
                               "moving_air", "state_every_substep", "buffers", "wind", "screen", NULL};
    PyObject *pybullet, *client, *bodies, *kinds, *indices, *model, *buffers, *wind, *boxes;
    int switch_ground_pairs = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO!O!O!OippO!O(dpOndp)", keywords, &pybullet, &client, &PyTuple_Type,
                                     &bodies, &PyTuple_Type, &kinds, &PyTuple_Type, &indices, &model, &self->substeps,
                                     &self->moving_air, &self->state_every_substep, &PyTuple_Type, &buffers, &wind,
                                     &self->reach, &self->ground, &boxes, &self->box_count, &self->tick_dt,
                                     &switch_ground_pairs)) {
        return -1;
    }
    self->boxes = as_pointer(boxes);
    if (self->box_count < 0 || (self->box_count > 0 && self->boxes == NULL)) {
        PyErr_SetString(PyExc_ValueError, "screen boxes must be an address and a count >= 0");
        return -1;
    }
    if (self->substeps < 1 || PyTuple_GET_SIZE(bodies) < 1 || PyTuple_GET_SIZE(kinds) != PyTuple_GET_SIZE(indices) ||
        PyTuple_GET_SIZE(buffers) != 8) {
        PyErr_SetString(PyExc_ValueError, "bad Loop arguments");
        return -1;
    }
    if (load_api(&self->api, pybullet, client)) {
        return -1;
    }
    Py_INCREF(bodies);
    self->bodies = bodies;
    self->n = (int)PyTuple_GET_SIZE(bodies);
    self->body_count = PyTuple_GET_SIZE(kinds);
    self->body_kind = PyMem_Calloc((size_t)self->body_count + 1, sizeof(int));
    self->body_index = PyMem_Calloc((size_t)self->body_count + 1, sizeof(int));
    self->body_ids = PyMem_Calloc((size_t)self->n, sizeof(int));
    if (self->body_kind == NULL || self->body_index == NULL || self->body_ids == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (int i = 0; i < self->n; ++i) {
        self->body_ids[i] = (int)PyLong_AsLong(PyTuple_GET_ITEM(bodies, i));
    }
    self->ground_body = -1;
    for (Py_ssize_t k = 0; k < self->body_count; ++k) {
        self->body_kind[k] = (int)PyLong_AsLong(PyTuple_GET_ITEM(kinds, k));
        self->body_index[k] = (int)PyLong_AsLong(PyTuple_GET_ITEM(indices, k));
        if (self->body_kind[k] == 0 && self->ground && switch_ground_pairs) {
            self->ground_body = (int)k;
        }
    }
    self->ground_pair_on = PyMem_Malloc((size_t)self->n);
    if (self->ground_pair_on == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    memset(self->ground_pair_on, 1, (size_t)self->n); /* pybullet's default: every pair collides */
    double **slots[] = {&self->raw, &self->speeds, &self->thrusts, &self->air,
                        &self->packed, &self->force, &self->torque, &self->speed_before};
    for (int k = 0; k < 8; ++k) {
        *slots[k] = as_pointer(PyTuple_GET_ITEM(buffers, k));
    }
    self->model = as_pointer(model);
    if (wind != Py_None) {
        if (!PyTuple_Check(wind) || PyTuple_GET_SIZE(wind) != 3) {
            PyErr_SetString(PyExc_ValueError, "wind must be (fgw_wind or None, state, velocity) addresses or None");
            return -1;
        }
        self->wind = as_pointer(PyTuple_GET_ITEM(wind, 0));
        self->wind_state = as_pointer(PyTuple_GET_ITEM(wind, 1));
        self->wind_velocity = as_pointer(PyTuple_GET_ITEM(wind, 2));
    }
    return PyErr_Occurred() ? -1 : 0;
}

static void Loop_dealloc(Loop *self) {
    clear_api(&self->api);
    Py_CLEAR(self->bodies);
    PyMem_Free(self->body_kind);
    PyMem_Free(self->body_index);
    PyMem_Free(self->body_ids);
    PyMem_Free(self->ground_pair_on);
    PyTypeObject *type = Py_TYPE(self);
    type->tp_free((PyObject *)self);
    Py_DECREF(type);
}

/* close(): refuse every later run and read (the world closed its client). */
static PyObject *Loop_close(Loop *self, PyObject *Py_UNUSED(ignored)) {
    self->closed = 1;
    self->client = NULL;
    Py_RETURN_NONE;
}

/* ground_pairs() -> tuple of bools: whether each vehicle's ground pair is switched on now. */
static PyObject *Loop_ground_pairs(Loop *self, PyObject *Py_UNUSED(ignored)) {
    PyObject *states = PyTuple_New(self->n);
    for (int i = 0; states != NULL && i < self->n; ++i) {
        PyTuple_SET_ITEM(states, i, PyBool_FromLong(self->ground_pair_on[i]));
    }
    return states;
}

static PyMethodDef Loop_methods[] = {
    {"run", (PyCFunction)(void (*)(void))Loop_run, METH_FASTCALL, "Fly ticks: (ticks flown, bad command, bad observer, events)."},
    {"read", (PyCFunction)Loop_read, METH_NOARGS, "Read the body states into the raw rows."},
    {"ground_pairs", (PyCFunction)Loop_ground_pairs, METH_NOARGS, "Whether each vehicle's ground pair is on."},
    {"set_controller", (PyCFunction)Loop_set_controller, METH_VARARGS, "Set or remove the controller hook."},
    {"set_observer", (PyCFunction)Loop_set_observer, METH_VARARGS, "Set or remove the per-tick observer hook."},
    {"set_trace", (PyCFunction)Loop_set_trace, METH_VARARGS, "Set or remove the per-tick trace of a run."},
    {"use_c_api", (PyCFunction)Loop_use_c_api, METH_O, "Submit through pybullet's b3 C API (a tuple) or its Python functions (None)."},
    {"close", (PyCFunction)Loop_close, METH_NOARGS, "Refuse every later run and read (the world was closed)."},
    {NULL, NULL, 0, NULL},
};

static PyType_Slot Loop_slots[] = {
    {Py_tp_doc, "The controller tick loop of a pybullet world (see envs/world/bullet_loop.py)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, (void *)Loop_init},
    {Py_tp_dealloc, (void *)Loop_dealloc},
    {Py_tp_methods, Loop_methods},
    {0, NULL},
};

static PyType_Spec Loop_spec = {
    "formation_gym.envs.world._bullet_loop.Loop", sizeof(Loop), 0, Py_TPFLAGS_DEFAULT, Loop_slots,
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
    PyModuleDef_HEAD_INIT, "_bullet_loop", "The controller tick loop over pybullet, in C.", 0, NULL, module_slots,
    NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__bullet_loop(void) {
    return PyModuleDef_Init(&module_def);
}
