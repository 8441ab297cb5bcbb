/* The world's controller tick loop (formation_gym.envs.world._tick_loop): what its two files share.
 *
 * fg_tick_loop.c holds the Python type Loop and the tick loop itself, the same for both rigid-body backends: per
 * tick the optional estimator and controller hooks, per substep the world kernel's arithmetic (fg_world.c), the
 * bodies' step, state read and contacts, per tick the packed states, the observer hook and the trace.
 * fg_bullet_bodies.c holds the pybullet bodies (its b3 C API or its Python functions); the analytic bodies are the
 * world kernel's rigid-body model (src/fg_rigid.c), called directly.
 */
#ifndef FG_LOOP_H
#define FG_LOOP_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "fg_rigid.h"
#include "fg_world.h" /* and fg_boundary.h: the row layouts and the hook types */

/* Pybullet functions and the constant arguments of their calls. */
typedef struct {
    PyObject *apply_force, *apply_torque, *step_simulation, *contacts, *pose, *velocity, *filter_pair;
    PyObject *link_frame, *base_link, *any_body, *any_link, *origin;
} bullet_api;

/* pybullet's b3 C API: the functions the loop submits its commands with (signatures of PhysicsClientC_API.h;
 * handles are opaque pointers). */
typedef void *b3_handle;
typedef struct {
    int on;          /* the loop was given the C API (else it calls the Python functions) */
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

/* One pybullet client of a world and its vehicles. A world whose vehicles never pair may spread them over several
 * clients (pybullet_backend.py), each holding the ground, the obstacles and up to per_client vehicles: Bullet's
 * broadphase then sorts per_client overlapping vehicles, not n. */
typedef struct {
    PyObject *id;     /* the Python client id (PyLong) */
    b3_handle *slot;  /* C API: pybullet's table entry holding this client's handle (0 once disconnected) */
    b3_handle owned;  /* the handle the slot held when the loop was given it: a later connection reusing the id differs */
    b3_handle handle; /* the connected handle of the current run, NULL while the Python functions are used */
} bullet_client;

/* The bodies of a pybullet world. */
typedef struct {
    bullet_api api;
    b3_api c_api;
    bullet_client *clients; /* client_count of them; vehicle i is in client i / per_client */
    int client_count, per_client;
    b3_handle client;  /* non-NULL while the current run submits through the C API (the first client's handle) */
    int *body_ids;     /* vehicle body ids in their clients, for the b3 calls */
    PyObject *bodies;  /* tuple of body ids (PyLong), one per vehicle */
    Py_ssize_t body_count;
    int *body_kind, *body_index; /* per pybullet body id, alike in every client: kind code (-1 none) and index (a
                                    vehicle's within its client) */
    /* Contact screen: getContactPoints is skipped in a substep where no vehicle's bounding sphere (radius plus
     * margin) reaches the ground, an obstacle's box or (with vehicle contacts) another sphere of its group: no
     * contact is possible then. */
    double reach;        /* bounding-sphere radius + margin, m */
    int ground;          /* a ground plane at z = 0 */
    int vehicle_contacts; /* vehicles of a group collide with each other (else their pairs are filtered out in pybullet) */
    Py_ssize_t box_count;
    const double *boxes; /* box_count x 6: axis-aligned bounds (x0, y0, z0, x1, y1, z1) of the obstacles, m */
    /* Ground pairs: Bullet tests every vehicle against the infinite ground plane in every step, contact or not.
     * Before each tick the loop switches a vehicle's ground pair off (pybullet's collision filter) while the
     * vehicle cannot reach the ground within the tick (centre above reach + speed x tick), and back on before
     * it can: the contacts are those of the unfiltered world, the narrowphase work is skipped. */
    int ground_body;               /* the plane's body id (the same in every client), -1 without one or with switching off */
    unsigned char *ground_pair_on; /* per vehicle: its ground pair is enabled */
} bullet_bodies;

/* The bodies of an analytic world: the rigid-body model's rows and constants (owned by the Python world). */
typedef struct {
    const fgw_rigid_params *params;
    double *bodies;                /* n x FGW_BODY_WIDTH */
    const fgw_obstacle *obstacles; /* obstacle_count of them */
    int obstacle_count;
    int *kinds, *others;           /* contact scratch of one vehicle: 1 + obstacle_count + group_size entries each */
} rigid_bodies;

/* One side of a contact seen after a substep: the vehicle, what it touched (an FGW_CONTACT_* code and the other
 * body's index: obstacle, vehicle, or -1 for the ground) and its speed just before that substep, m/s. */
typedef struct {
    int tick, vehicle, kind, other;
    double speed;
} loop_contact;

#define LOOP_CONTACT_KINDS 3 /* FGW_CONTACT_GROUND, _OBSTACLE, _VEHICLE */
#define LOOP_EVENT_FIELDS 4

/* The contacts of a run, and what the run turns them into (fg_contacts.c): the collision event class, its kinds by
 * contact code and the names of its fields. */
typedef struct {
    loop_contact *items;
    Py_ssize_t count, capacity;
    PyObject *event_type;
    PyObject *kinds[LOOP_CONTACT_KINDS];
    PyObject *field_names[LOOP_EVENT_FIELDS];
} loop_contacts;

typedef struct {
    PyObject_HEAD
    int closed;   /* Loop.close() was called: run and read refuse (a pybullet client id may be another world's now) */
    int analytic; /* the bodies are rigid (the analytic model), else bullet */
    bullet_bodies bullet;
    rigid_bodies rigid;
    int n, substeps, moving_air, state_every_substep;
    int measure_separation; /* the vehicles see each other: run() reports their least separation (else inf) */
    /* Vehicle groups: vehicles i and j touch, feel each other's wakes and are measured for separation only when
     * i / group_size == j / group_size (group_size divides n; one group of n by default). With several groups,
     * run() writes each group's least separation to separations (n / group_size doubles). */
    int group_size;
    double *separations;
    double tick_dt; /* controller period, s */
    const fgw_model *model;
    const fgw_wind *wind;
    double *wind_state, *wind_velocity;
    double *raw, *speeds, *thrusts, *air, *packed, *force, *torque, *speed_before;
    fg_estimator_fn *estimator;
    void *estimator_context;
    double *estimates; /* n x FG_PACKED_WIDTH: what the estimator writes and the controller then reads */
    fg_controller_fn *controller;
    void *controller_context;
    const double *controller_commands;
    Py_ssize_t controller_stride;
    fg_observer_fn *observer;
    void *observer_context;
    /* The trace of a run (Loop.set_trace): tick k < trace_capacity packs its rows into trace_rows + k n
     * FG_PACKED_WIDTH (the run ends by copying its last rows to packed) and, after the observer, copies the n
     * doubles of trace_tally into trace_tallies + k n. trace_rows NULL: no trace. */
    double *trace_rows, *trace_tallies;
    const double *trace_tally;
    Py_ssize_t trace_capacity;
    loop_contacts contacts;
} Loop;

/* A Python int as an address (None: NULL). */
void *loop_pointer(PyObject *value);

/* The run's contacts (fg_contacts.c). init parses Loop(..., events=(event class, kinds by contact code)); append
 * keeps the contact (tick, vehicle, kind code, other index) with the vehicle's speed before the substep; events
 * turns the kept contacts into a tuple of collision events and a tuple of their ticks (one event per (tick,
 * vehicle, kind, other), the fastest, in that order) and forgets them. They return -1 with a Python error set on
 * failure. */
int contacts_init(loop_contacts *contacts, PyObject *spec);
void contacts_clear(loop_contacts *contacts);
int loop_append_contact(Loop *self, int tick, int vehicle, int kind, int other);
int contacts_events(loop_contacts *contacts, PyObject **events, PyObject **ticks);

/* The pybullet bodies (fg_bullet_bodies.c). init parses Loop(..., pybullet=(module, clients, vehicles per client,
 * bodies, body kinds, body indices, screen)); the others return -1 with a Python error set on failure. */
int bullet_init(Loop *self, PyObject *arguments);
void bullet_clear(Loop *self);
int bullet_connect(Loop *self);                                  /* the b3 client for this call (or the Python functions) */
int bullet_read(Loop *self);                                     /* the bodies' states into the raw rows */
int bullet_switch_ground_pairs(Loop *self);                      /* before a tick */
int bullet_step(Loop *self);                                     /* the wrenches, then one Bullet step */
int bullet_contacts(Loop *self, int tick);                      /* after a substep (when the screen allows one) */
PyObject *bullet_use_c_api(Loop *self, PyObject *api);           /* Loop.use_c_api */
PyObject *bullet_ground_pairs(Loop *self);                       /* Loop.ground_pairs */

#endif
