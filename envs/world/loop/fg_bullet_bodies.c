/* The pybullet bodies of the world's tick loop (fg_loop.h).
 *
 * The forces, steps and states go to pybullet one of two ways, with bit-identical results:
 *  - through pybullet's b3 C API (PhysicsClientC_API.h, exported by pybullet's own library), once the Python side
 *    has found the client's handle (bullet_c_api.py): the commands pybullet's Python functions submit, without
 *    their argument parsing and result tuples, and one state request per body for both pose and velocity (the
 *    Python functions request the whole state once for the pose and again for the velocity);
 *  - or through pybullet's Python functions (applyExternalForce, applyExternalTorque, stepSimulation,
 *    getBasePositionAndOrientation, getBaseVelocity) called from C, with the arguments of the Python path.
 * Each body gets one force and one torque per substep, applied in its link frame at the centre of mass. Contacts are
 * always listed by getContactPoints. The rotation matrix is computed here (fgw_rotation, Bullet's formula) instead
 * of by a getMatrixFromQuaternion call. A vehicle out of the ground's reach has its ground pair switched off in
 * pybullet's collision filter (bullet_bodies.ground_body), which spares Bullet a narrowphase test per vehicle and
 * step. Since pybullet hands a disconnected client's id to the next connection, the C API path refuses a table
 * entry holding another handle than the one it was given: a loop never steps a client it was not built for.
 * The vehicles may be spread over several clients (bullet_client): each vehicle's commands go to its own client,
 * every client steps once per substep, and each lists its own contacts.
 */
#include "fg_loop.h"

#include <math.h>
#include <string.h>

/* The client holding vehicle i. */
static bullet_client *client_of(const bullet_bodies *bullet, int i) {
    return bullet->clients + i / bullet->per_client;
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
    bullet_bodies *bullet = &self->bullet;
    for (int i = 0; i < self->n; ++i) {
        double *row = self->raw + FG_RAW_WIDTH * i;
        b3_handle client = client_of(bullet, i)->handle;
        b3_handle status = bullet->c_api.submit(client, bullet->c_api.state_command(client, bullet->body_ids[i]));
        const double *q = NULL, *q_dot = NULL;
        if (!bullet->c_api.read_state(status, NULL, NULL, NULL, NULL, &q, &q_dot, NULL)) {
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
int bullet_read(Loop *self) {
    bullet_bodies *bullet = &self->bullet;
    if (bullet->client != NULL) {
        return read_states_c(self);
    }
    for (int i = 0; i < self->n; ++i) {
        double *row = self->raw + FG_RAW_WIDTH * i;
        PyObject *body = PyTuple_GET_ITEM(bullet->bodies, i), *client = client_of(bullet, i)->id;
        if (read_pair(bullet->api.pose, body, client, 3, row + FG_RAW_POSITION, 4, row + FG_RAW_QUATERNION) ||
            read_pair(bullet->api.velocity, body, client, 3, row + FG_RAW_VELOCITY, 3, row + FG_RAW_ANGULAR_VELOCITY)) {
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
    bullet_bodies *bullet = &self->bullet;
    for (int i = 0; i < self->n; ++i) {
        b3_handle client = client_of(bullet, i)->handle;
        b3_handle command = bullet->c_api.force_command(client);
        bullet->c_api.add_force(command, bullet->body_ids[i], -1, self->force + 3 * i, origin, bullet->c_api.link_frame);
        bullet->c_api.submit(client, command);
        command = bullet->c_api.force_command(client);
        bullet->c_api.add_torque(command, bullet->body_ids[i], -1, self->torque + 3 * i, bullet->c_api.link_frame);
        bullet->c_api.submit(client, command);
    }
}

static int apply_wrenches(Loop *self) {
    bullet_bodies *bullet = &self->bullet;
    if (bullet->client != NULL) {
        apply_wrenches_c(self);
        return 0;
    }
    for (int i = 0; i < self->n; ++i) {
        PyObject *body = PyTuple_GET_ITEM(bullet->bodies, i), *client = client_of(bullet, i)->id;
        PyObject *force = vector3(self->force + 3 * i), *torque = vector3(self->torque + 3 * i);
        int status = -1;
        if (force != NULL && torque != NULL) {
            PyObject *force_args[6] = {body, bullet->api.base_link, force, bullet->api.origin, bullet->api.link_frame,
                                       client};
            PyObject *torque_args[5] = {body, bullet->api.base_link, torque, bullet->api.link_frame, client};
            status = call_ignoring_result(bullet->api.apply_force, force_args, 6) ||
                     call_ignoring_result(bullet->api.apply_torque, torque_args, 5);
        }
        Py_XDECREF(force);
        Py_XDECREF(torque);
        if (status) {
            return -1;
        }
    }
    return 0;
}

/* The wrenches, then one step of every client. */
int bullet_step(Loop *self) {
    bullet_bodies *bullet = &self->bullet;
    if (apply_wrenches(self)) {
        return -1;
    }
    for (int c = 0; c < bullet->client_count; ++c) {
        bullet_client *client = bullet->clients + c;
        if (bullet->client != NULL) {
            bullet->c_api.submit(client->handle, bullet->c_api.step_command(client->handle));
        } else if (call_ignoring_result(bullet->api.step_simulation, &client->id, 1)) {
            return -1;
        }
    }
    return 0;
}

static int vehicle_of(const bullet_bodies *bullet, long body) {
    if (body < 0 || body >= bullet->body_count || bullet->body_kind[body] != FGW_CONTACT_VEHICLE) {
        return -1;
    }
    return bullet->body_index[body];
}

/* Switch vehicle i's ground pair to `on` (see bullet_bodies.ground_pair_on). */
static int set_ground_pair(Loop *self, int i, int on) {
    bullet_bodies *bullet = &self->bullet;
    if (bullet->client != NULL) {
        b3_handle client = client_of(bullet, i)->handle;
        b3_handle command = bullet->c_api.filter_command(client);
        bullet->c_api.filter_pair(command, bullet->body_ids[i], bullet->ground_body, -1, -1, on);
        bullet->c_api.submit(client, command);
    } else {
        PyObject *ground = PyLong_FromLong(bullet->ground_body), *enable = PyLong_FromLong(on);
        int status = -1;
        if (ground != NULL && enable != NULL) {
            PyObject *args[6] = {PyTuple_GET_ITEM(bullet->bodies, i), ground, bullet->api.base_link,
                                 bullet->api.base_link, enable, client_of(bullet, i)->id};
            status = call_ignoring_result(bullet->api.filter_pair, args, 6);
        }
        Py_XDECREF(ground);
        Py_XDECREF(enable);
        if (status) return -1;
    }
    bullet->ground_pair_on[i] = (unsigned char)on;
    return 0;
}

/* Before a tick: each vehicle's ground pair on exactly when it may reach the ground within the tick. */
int bullet_switch_ground_pairs(Loop *self) {
    bullet_bodies *bullet = &self->bullet;
    for (int i = 0; i < self->n && bullet->ground_body >= 0; ++i) {
        const double *row = self->raw + FG_RAW_WIDTH * i, *v = row + FG_RAW_VELOCITY;
        double speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        int near = !(row[FG_RAW_POSITION + 2] > bullet->reach + speed * self->tick_dt); /* NaN keeps the pair on */
        if (near != bullet->ground_pair_on[i] && set_ground_pair(self, i, near)) {
            return -1;
        }
    }
    return 0;
}

/* Whether some vehicle of first .. end - 1 may touch something (the contact screen in bullet_bodies). */
static int contact_possible(const Loop *self, int first, int end) {
    const bullet_bodies *bullet = &self->bullet;
    double reach = bullet->reach;
    for (int i = first; i < end; ++i) {
        const double *p = self->raw + FG_RAW_WIDTH * i + FG_RAW_POSITION;
        int group_end = (i / self->group_size + 1) * self->group_size; /* the vehicles of i's group after i */
        if (bullet->ground && p[2] <= reach) {
            return 1;
        }
        for (Py_ssize_t k = 0; k < bullet->box_count; ++k) {
            const double *box = bullet->boxes + 6 * k;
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
        for (int j = i + 1; j < group_end && bullet->vehicle_contacts; ++j) {
            const double *q = self->raw + FG_RAW_WIDTH * j + FG_RAW_POSITION;
            double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
            if (dx * dx + dy * dy + dz * dz <= 4.0 * reach * reach) {
                return 1;
            }
        }
    }
    return 0;
}

/* Each side of each contact that client c lists (when the screen allows one for its vehicles). */
static int client_contacts(Loop *self, int c, int tick) {
    bullet_bodies *bullet = &self->bullet;
    int first = c * bullet->per_client, end = first + bullet->per_client < self->n ? first + bullet->per_client : self->n;
    if (!contact_possible(self, first, end)) {
        return 0;
    }
    PyObject *args[5] = {bullet->api.any_body, bullet->api.any_body, bullet->api.any_link, bullet->api.any_link,
                         bullet->clients[c].id};
    PyObject *points = PyObject_Vectorcall(bullet->api.contacts, args, 5, NULL);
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
                int vehicle = vehicle_of(bullet, sides[s][0]);
                long other = sides[s][1];
                if (vehicle < 0 || other < 0 || other >= bullet->body_count || bullet->body_kind[other] < 0) {
                    continue;
                }
                int other_index = bullet->body_index[other] + (bullet->body_kind[other] == FGW_CONTACT_VEHICLE ? first : 0);
                status = loop_append_contact(self, tick, first + vehicle, bullet->body_kind[other], other_index);
            }
        }
    }
    Py_DECREF(points);
    return status || PyErr_Occurred() ? -1 : 0;
}

/* Each side of each contact every client lists, client by client. */
int bullet_contacts(Loop *self, int tick) {
    for (int c = 0; c < self->bullet.client_count; ++c) {
        if (client_contacts(self, c, tick)) {
            return -1;
        }
    }
    return 0;
}

/* The b3 handles for this call: NULL while the Python functions are used; an error once pybullet disconnected a
 * client (its id may hold another connection by now). */
int bullet_connect(Loop *self) {
    bullet_bodies *bullet = &self->bullet;
    bullet->client = NULL;
    if (!bullet->c_api.on) {
        return 0;
    }
    for (int c = 0; c < bullet->client_count; ++c) {
        bullet_client *client = bullet->clients + c;
        b3_handle handle = *client->slot;
        if (handle == NULL || handle != client->owned || !bullet->c_api.can_submit(handle)) {
            PyErr_SetString(PyExc_RuntimeError, "the pybullet client of this world is not connected");
            return -1;
        }
        client->handle = handle;
    }
    bullet->client = bullet->clients[0].handle;
    return 0;
}

/* The clients' table entries of use_c_api's slots (a tuple, one per client), and the handles they hold now. */
static int take_slots(bullet_bodies *bullet, PyObject *slots) {
    if (!PyTuple_Check(slots) || PyTuple_GET_SIZE(slots) != bullet->client_count) {
        PyErr_SetString(PyExc_ValueError, "use_c_api: one client slot per client");
        return -1;
    }
    for (int c = 0; c < bullet->client_count; ++c) {
        b3_handle *slot = loop_pointer(PyTuple_GET_ITEM(slots, c));
        if (slot == NULL) {
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "use_c_api: a client slot is missing");
            return -1;
        }
        bullet->clients[c].slot = slot;
        bullet->clients[c].owned = *slot; /* NULL: not connected there, every run refuses */
    }
    return 0;
}

/* use_c_api(None) or use_c_api((client slots, link frame flag, can_submit, force_command, add_force, add_torque,
 * submit, step_command, state_command, read_state, filter_command, filter_pair)): addresses in pybullet's library
 * (bullet_c_api.py), the slots a tuple of one per client. */
PyObject *bullet_use_c_api(Loop *self, PyObject *api) {
    if (self->analytic) {
        PyErr_SetString(PyExc_TypeError, "use_c_api: this loop flies analytic bodies");
        return NULL;
    }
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
        chosen.link_frame = (int)PyLong_AsLong(PyTuple_GET_ITEM(api, 1));
        for (Py_ssize_t k = 0; k < count; ++k) {
            *functions[k] = loop_pointer(PyTuple_GET_ITEM(api, k + 2));
            if (*functions[k] == NULL && !PyErr_Occurred()) {
                PyErr_SetString(PyExc_ValueError, "use_c_api: a function address is missing");
            }
        }
        if (PyErr_Occurred() || take_slots(&self->bullet, PyTuple_GET_ITEM(api, 0))) {
            return NULL;
        }
        chosen.on = 1;
    }
    self->bullet.c_api = chosen;
    self->bullet.client = NULL;
    Py_RETURN_NONE;
}

/* ground_pairs() -> tuple of bools: whether each vehicle's ground pair is switched on now. */
PyObject *bullet_ground_pairs(Loop *self) {
    if (self->analytic) {
        PyErr_SetString(PyExc_TypeError, "ground_pairs: this loop flies analytic bodies");
        return NULL;
    }
    PyObject *states = PyTuple_New(self->n);
    for (int i = 0; states != NULL && i < self->n; ++i) {
        PyTuple_SET_ITEM(states, i, PyBool_FromLong(self->bullet.ground_pair_on[i]));
    }
    return states;
}

static int load_api(bullet_api *api, PyObject *pybullet) {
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
    api->base_link = PyLong_FromLong(-1);
    api->any_body = PyLong_FromLong(-1);
    api->any_link = PyLong_FromLong(-2);
    api->origin = Py_BuildValue("(ddd)", 0.0, 0.0, 0.0);
    return api->base_link && api->any_body && api->any_link && api->origin ? 0 : -1;
}

/* The client table of init's clients (a tuple of Python client ids, per_client vehicles in each but the last). */
static int init_clients(Loop *self, PyObject *clients) {
    bullet_bodies *bullet = &self->bullet;
    Py_ssize_t count = PyTuple_GET_SIZE(clients);
    if (bullet->per_client < 1 || count != (self->n + bullet->per_client - 1) / bullet->per_client) {
        PyErr_SetString(PyExc_ValueError, "pybullet clients: one per per_client vehicles (the last may hold fewer)");
        return -1;
    }
    bullet->clients = PyMem_Calloc((size_t)count, sizeof(bullet_client));
    if (bullet->clients == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    bullet->client_count = (int)count;
    for (Py_ssize_t c = 0; c < count; ++c) {
        bullet->clients[c].id = Py_NewRef(PyTuple_GET_ITEM(clients, c));
    }
    return 0;
}

/* pybullet=(module, clients, vehicles per client, bodies, body kinds, body indices, screen) with clients a tuple of
 * Python client ids, bodies a tuple of the n vehicle body ids (vehicle i in client i / per_client), body kinds and
 * indices tuples over every pybullet body id of a client, alike in each (kind code, -1 for none; a vehicle's index
 * within its client), and screen = (reach, ground, boxes address, box count, switch ground pairs, vehicle
 * contacts). */
int bullet_init(Loop *self, PyObject *arguments) {
    bullet_bodies *bullet = &self->bullet;
    PyObject *pybullet, *clients, *bodies, *kinds, *indices, *boxes;
    int switch_ground_pairs = 0;
    if (!PyArg_ParseTuple(arguments, "OO!iO!O!O!(dpOnpp)", &pybullet, &PyTuple_Type, &clients, &bullet->per_client,
                          &PyTuple_Type, &bodies, &PyTuple_Type, &kinds, &PyTuple_Type, &indices, &bullet->reach,
                          &bullet->ground, &boxes, &bullet->box_count, &switch_ground_pairs,
                          &bullet->vehicle_contacts)) {
        return -1;
    }
    if (init_clients(self, clients)) {
        return -1;
    }
    bullet->boxes = loop_pointer(boxes);
    if (bullet->box_count < 0 || (bullet->box_count > 0 && bullet->boxes == NULL)) {
        PyErr_SetString(PyExc_ValueError, "screen boxes must be an address and a count >= 0");
        return -1;
    }
    if (PyTuple_GET_SIZE(bodies) != self->n || PyTuple_GET_SIZE(kinds) != PyTuple_GET_SIZE(indices)) {
        PyErr_SetString(PyExc_ValueError, "pybullet bodies: one body per vehicle, one kind and index per body id");
        return -1;
    }
    if (load_api(&bullet->api, pybullet)) {
        return -1;
    }
    Py_INCREF(bodies);
    bullet->bodies = bodies;
    bullet->body_count = PyTuple_GET_SIZE(kinds);
    bullet->body_kind = PyMem_Calloc((size_t)bullet->body_count + 1, sizeof(int));
    bullet->body_index = PyMem_Calloc((size_t)bullet->body_count + 1, sizeof(int));
    bullet->body_ids = PyMem_Calloc((size_t)self->n, sizeof(int));
    bullet->ground_pair_on = PyMem_Malloc((size_t)self->n);
    if (bullet->body_kind == NULL || bullet->body_index == NULL || bullet->body_ids == NULL ||
        bullet->ground_pair_on == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (int i = 0; i < self->n; ++i) {
        bullet->body_ids[i] = (int)PyLong_AsLong(PyTuple_GET_ITEM(bodies, i));
    }
    bullet->ground_body = -1;
    for (Py_ssize_t k = 0; k < bullet->body_count; ++k) {
        bullet->body_kind[k] = (int)PyLong_AsLong(PyTuple_GET_ITEM(kinds, k));
        bullet->body_index[k] = (int)PyLong_AsLong(PyTuple_GET_ITEM(indices, k));
        if (bullet->body_kind[k] == FGW_CONTACT_GROUND && bullet->ground && switch_ground_pairs) {
            bullet->ground_body = (int)k;
        }
    }
    memset(bullet->ground_pair_on, 1, (size_t)self->n); /* pybullet's default: every pair collides */
    return PyErr_Occurred() ? -1 : 0;
}

void bullet_clear(Loop *self) {
    bullet_api *api = &self->bullet.api;
    PyObject **slots[] = {&api->apply_force, &api->apply_torque, &api->step_simulation, &api->contacts, &api->pose,
                          &api->velocity, &api->filter_pair, &api->link_frame, &api->base_link, &api->any_body,
                          &api->any_link, &api->origin};
    for (size_t k = 0; k < sizeof slots / sizeof slots[0]; ++k) {
        Py_CLEAR(*slots[k]);
    }
    for (int c = 0; c < self->bullet.client_count; ++c) {
        Py_CLEAR(self->bullet.clients[c].id);
    }
    PyMem_Free(self->bullet.clients);
    Py_CLEAR(self->bullet.bodies);
    PyMem_Free(self->bullet.body_kind);
    PyMem_Free(self->bullet.body_index);
    PyMem_Free(self->bullet.body_ids);
    PyMem_Free(self->bullet.ground_pair_on);
}
