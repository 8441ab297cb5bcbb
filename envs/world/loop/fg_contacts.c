/* The contacts of a run (fg_loop.h): each side of each contact seen after a substep is kept in a C array while the
 * run flies, and the run returns them as collision events, one per (tick, vehicle, kind, other) with the highest
 * speed before a substep in which it was seen, in that key's order (the rule of tick_loop.py's module docstring).
 *
 * The events are the world's CollisionEvent dataclass, built as its generated __init__ builds one: the four fields
 * in the new instance's __dict__, with no Python call per event (a random-action step of 64 envs sees about a
 * hundred contacts).
 */
#include "fg_loop.h"

#include <stdlib.h>

/* CollisionEvent's fields, in its order: vehicle, kind, other_index, impact_speed. */
static const char *const FIELD_NAMES[LOOP_EVENT_FIELDS] = {"vehicle", "kind", "other_index", "impact_speed"};

int contacts_init(loop_contacts *contacts, PyObject *spec) {
    PyObject *type, *kinds;
    if (!PyArg_ParseTuple(spec, "O!O!", &PyType_Type, &type, &PyTuple_Type, &kinds)) {
        return -1;
    }
    if (((PyTypeObject *)type)->tp_dictoffset == 0 || PyTuple_GET_SIZE(kinds) != LOOP_CONTACT_KINDS) {
        PyErr_SetString(PyExc_TypeError, "events must be (an event class whose instances have a __dict__, "
                                         "its kinds by contact code)");
        return -1;
    }
    contacts->event_type = Py_NewRef(type);
    for (int k = 0; k < LOOP_CONTACT_KINDS; ++k) {
        contacts->kinds[k] = Py_NewRef(PyTuple_GET_ITEM(kinds, k));
    }
    for (int f = 0; f < LOOP_EVENT_FIELDS; ++f) {
        contacts->field_names[f] = PyUnicode_InternFromString(FIELD_NAMES[f]);
        if (contacts->field_names[f] == NULL) {
            return -1;
        }
    }
    return 0;
}

void contacts_clear(loop_contacts *contacts) {
    PyMem_Free(contacts->items);
    contacts->items = NULL;
    contacts->count = contacts->capacity = 0;
    Py_CLEAR(contacts->event_type);
    for (int k = 0; k < LOOP_CONTACT_KINDS; ++k) {
        Py_CLEAR(contacts->kinds[k]);
    }
    for (int f = 0; f < LOOP_EVENT_FIELDS; ++f) {
        Py_CLEAR(contacts->field_names[f]);
    }
}

int loop_append_contact(Loop *self, int tick, int vehicle, int kind, int other) {
    loop_contacts *contacts = &self->contacts;
    if (kind < 0 || kind >= LOOP_CONTACT_KINDS) {
        PyErr_Format(PyExc_ValueError, "contact kind code %d out of range", kind);
        return -1;
    }
    if (contacts->count == contacts->capacity) {
        Py_ssize_t capacity = contacts->capacity < 64 ? 64 : 2 * contacts->capacity;
        loop_contact *items = PyMem_Realloc(contacts->items, (size_t)capacity * sizeof *items);
        if (items == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        contacts->items = items;
        contacts->capacity = capacity;
    }
    contacts->items[contacts->count++] = (loop_contact){tick, vehicle, kind, other, self->speed_before[vehicle]};
    return 0;
}

/* qsort order of contacts: by tick, vehicle, kind code, other index. */
static int compare_keys(const void *a, const void *b) {
    const loop_contact *x = a, *y = b;
    int fields_x[4] = {x->tick, x->vehicle, x->kind, x->other}, fields_y[4] = {y->tick, y->vehicle, y->kind, y->other};
    for (int k = 0; k < 4; ++k) {
        if (fields_x[k] != fields_y[k]) {
            return fields_x[k] < fields_y[k] ? -1 : 1;
        }
    }
    return 0;
}

static int same_key(const loop_contact *a, const loop_contact *b) {
    return compare_keys(a, b) == 0;
}

/* A new CollisionEvent of `contact`, its fields in its __dict__ (module docstring). */
static PyObject *new_event(const loop_contacts *contacts, const loop_contact *contact) {
    PyTypeObject *type = (PyTypeObject *)contacts->event_type;
    PyObject *event = type->tp_alloc(type, 0);
    if (event == NULL) {
        return NULL;
    }
    PyObject *dict = PyObject_GenericGetDict(event, NULL);
    PyObject *values[LOOP_EVENT_FIELDS] = {PyLong_FromLong(contact->vehicle), Py_NewRef(contacts->kinds[contact->kind]),
                                           PyLong_FromLong(contact->other), PyFloat_FromDouble(contact->speed)};
    int failed = dict == NULL;
    for (int f = 0; f < LOOP_EVENT_FIELDS; ++f) {
        failed = failed || values[f] == NULL || PyDict_SetItem(dict, contacts->field_names[f], values[f]);
        Py_XDECREF(values[f]);
    }
    Py_XDECREF(dict);
    if (failed) {
        Py_DECREF(event);
        return NULL;
    }
    return event;
}

int contacts_events(loop_contacts *contacts, PyObject **events, PyObject **ticks) {
    loop_contact *items = contacts->items;
    Py_ssize_t kept = 0;
    *events = *ticks = NULL;
    if (contacts->count > 0) {
        qsort(items, (size_t)contacts->count, sizeof *items, compare_keys);
    }
    /* In place: items[kept] is each key's first contact, with the highest speed seen (speed >= the best so far, from
     * -1: a NaN speed is never kept, and a key seen only with NaN speeds gives no event). */
    for (Py_ssize_t first = 0, next; first < contacts->count; first = next) {
        double best = -1.0;
        int seen = 0;
        for (next = first; next < contacts->count && same_key(&items[first], &items[next]); ++next) {
            if (items[next].speed >= best) {
                best = items[next].speed;
                seen = 1;
            }
        }
        if (seen) {
            items[kept] = items[first];
            items[kept++].speed = best;
        }
    }
    contacts->count = 0;
    *events = PyTuple_New(kept);
    *ticks = PyTuple_New(kept);
    for (Py_ssize_t k = 0; k < kept && *events != NULL && *ticks != NULL; ++k) {
        PyObject *event = new_event(contacts, &items[k]), *tick = PyLong_FromLong(items[k].tick);
        if (event == NULL || tick == NULL) {
            Py_XDECREF(event);
            Py_XDECREF(tick);
            Py_CLEAR(*events);
            break;
        }
        PyTuple_SET_ITEM(*events, k, event);
        PyTuple_SET_ITEM(*ticks, k, tick);
    }
    if (*events == NULL || *ticks == NULL) {
        Py_CLEAR(*events);
        Py_CLEAR(*ticks);
        return -1;
    }
    return 0;
}
