/* The _env_step module: the envs' per-step arithmetic in C (see fg_env_step.h). */
#include "fg_env_step.h"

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
    return add_type(module, &fg_action_writer_spec, "ActionWriter")
           || add_type(module, &fg_observation_writer_spec, "ObservationWriter")
           || add_type(module, &fg_formation_writer_spec, "FormationWriter")
           || add_type(module, &fg_meter_columns_spec, "MeterColumns");
}

static PyMethodDef module_methods[] = {
    {"tracking_terms", (PyCFunction)(void (*)(void))fg_tracking_terms, METH_FASTCALL,
     "tracking_terms(packed, quiet, positions, yaws, error, yaw_error, reward): each quiet env's distance from its "
     "target (m), yaw error (rad) and tracking reward; 0 for the others."},
    {"hold_verdicts", (PyCFunction)(void (*)(void))fg_hold_verdicts, METH_FASTCALL,
     "hold_verdicts(packed, quiet, goal, yaw, height, radius, yaw_tolerance, time_s, entry_s, last_time_s, reward, "
     "progress, error, decided): the hover batch's verdicts of the quiet envs off the hold tolerances, in one pass."},
    {"vehicle_flags", (PyCFunction)(void (*)(void))fg_vehicle_flags, METH_FASTCALL,
     "vehicle_flags(packed, low, high, status, depleted, crashed_bit, flagged) -> int: each env flagged when one of "
     "its vehicles crashed, ran its battery empty or left its arena box; returns how many are."},
    {"step_ends", (PyCFunction)(void (*)(void))fg_step_ends, METH_FASTCALL,
     "step_ends(decided, success, time_s, limit_s, ends) -> (decided, terminated, truncated): the decided envs' "
     "terminations (success) and truncations (the clock at limit_s) into the rows of ends, and how many of each."},
    {NULL, NULL, 0, NULL},
};

static PyModuleDef_Slot module_slots[] = {{Py_mod_exec, (void *)module_exec}, {0, NULL}};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_env_step", "The envs' per-step arithmetic in C: actions into packets, states into observations, task and outcome arithmetic.",
    0, module_methods, module_slots, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__env_step(void) {
    return PyModuleDef_Init(&module_def);
}
