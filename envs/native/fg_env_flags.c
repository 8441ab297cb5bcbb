/* vehicle_flags: which envs of a vector env have a vehicle with an outcome to report after a step.
 *
 * The rule of envs/core.py any_flagged, for every vehicle of every env in one pass: a vehicle is flagged when its
 * firmware status word has the crashed bit, its battery is depleted, or its position is outside its arena box
 * (a NaN coordinate is outside: no comparison with it holds). An env is flagged when one of its vehicles is. */
#include "fg_env_step.h"

#include <stdint.h>
#include <string.h>

/* vehicle_flags(packed, low, high, status, depleted, crashed_bit, flagged) -> int, the envs flagged
 *
 * packed: (N, >= 3) C-contiguous float64 vehicle state rows (positions first, world ENU m); low, high: (N, 3)
 * float64 each vehicle's arena box, m; status: (N,) uint32 firmware status words (strided: a field of the
 * controller's outputs); depleted: (N,) bool; crashed_bit: the status bit of a crash; flagged: (M,) bool, written,
 * M dividing N (env e owns vehicles e N/M .. (e + 1) N/M - 1). */
PyObject *fg_vehicle_flags(PyObject *Py_UNUSED(module), PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "vehicle_flags(packed, low, high, status, depleted, crashed_bit, flagged)");
        return NULL;
    }
    Py_buffer views[6];
    int held = 0, failed = 1;
    Py_ssize_t rows = 0, width = 0, envs = 0, count = 0;
    unsigned long crashed_bit = PyLong_AsUnsignedLong(args[5]);
    if (PyErr_Occurred()) return NULL;
    if (PyObject_GetBuffer(args[0], &views[0], PyBUF_ND | PyBUF_FORMAT)) return NULL;
    held = 1;
    if (views[0].ndim != 2 || views[0].shape[1] < 3 || !fg_is_float64(&views[0])) {
        PyErr_SetString(PyExc_TypeError, "packed must be (N, >= 3) C-contiguous float64 state rows");
        goto done;
    }
    rows = views[0].shape[0];
    width = views[0].shape[1];
    if (fg_get_doubles(args[1], 3 * rows, "low", &views[1])) goto done;
    held = 2;
    if (fg_get_doubles(args[2], 3 * rows, "high", &views[2])) goto done;
    held = 3;
    if (fg_get_vector(args[3], rows, 4, "I", 0, "status", &views[3])) goto done;
    held = 4;
    if (fg_get_vector(args[4], rows, 1, "?", 0, "depleted", &views[4])) goto done;
    held = 5;
    if (fg_get_vector(args[6], -1, 1, "?", PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE, "flagged", &views[5])) goto done;
    held = 6;
    envs = views[5].shape[0];
    if (envs < 1 || rows % envs != 0) {
        PyErr_Format(PyExc_TypeError, "flagged must have a size that divides %zd", rows);
        goto done;
    }
    const double *state = views[0].buf, *low = views[1].buf, *high = views[2].buf;
    const char *status = views[3].buf, *depleted = views[4].buf;
    unsigned char *flagged = views[5].buf;
    Py_ssize_t per_env = rows / envs;
    memset(flagged, 0, (size_t)envs);
    for (Py_ssize_t i = 0; i < rows; ++i) {
        const double *position = state + i * width, *lower = low + 3 * i, *upper = high + 3 * i;
        uint32_t word;
        memcpy(&word, status + i * views[3].strides[0], sizeof word); /* a field of a record: maybe unaligned */
        int inside = 1;
        for (int k = 0; k < 3; ++k) {
            inside &= position[k] >= lower[k] && position[k] <= upper[k];
        }
        if (!inside || (word & crashed_bit) != 0 || depleted[i * views[4].strides[0]]) {
            flagged[i / per_env] = 1;
        }
    }
    for (Py_ssize_t e = 0; e < envs; ++e) count += flagged[e];
    failed = 0;
done:
    for (int k = 0; k < held; ++k) PyBuffer_Release(&views[k]);
    if (failed) return NULL;
    return PyLong_FromSsize_t(count);
}

/* step_ends(decided, success, time_s, limit_s, ends) -> (decided, terminated, truncated), the counts
 *
 * The ends of the envs their batch decided (envs/vector_core.py, episode_outcome's rule without a vehicle
 * outcome): terminated by success, else truncated once the env's clock reached limit_s; an env not decided neither.
 * decided, success: (M,) bool; time_s: (M,) float64, s since each env's reset; ends: (3, M) C-contiguous bool,
 * written: terminated, truncated, ended (either). */
PyObject *fg_step_ends(PyObject *Py_UNUSED(module), PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "step_ends(decided, success, time_s, limit_s, ends)");
        return NULL;
    }
    double limit_s = PyFloat_AsDouble(args[3]);
    if (limit_s == -1.0 && PyErr_Occurred()) return NULL;
    Py_buffer views[4];
    int held = 0, failed = 1;
    Py_ssize_t envs = 0, decided_count = 0, terminated_count = 0, truncated_count = 0;
    if (fg_get_table(args[4], 3, 1, "?", "ends", &views[0])) return NULL;
    held = 1;
    envs = views[0].shape[1];
    if (fg_get_vector(args[0], envs, 1, "?", PyBUF_C_CONTIGUOUS, "decided", &views[1])) goto done;
    held = 2;
    if (fg_get_vector(args[1], envs, 1, "?", PyBUF_C_CONTIGUOUS, "success", &views[2])) goto done;
    held = 3;
    if (fg_get_doubles(args[2], envs, "time_s", &views[3])) goto done;
    held = 4;
    const unsigned char *decided = views[1].buf, *success = views[2].buf;
    const double *time_s = views[3].buf;
    unsigned char *terminated = views[0].buf, *truncated = terminated + envs, *ended = truncated + envs;
    for (Py_ssize_t e = 0; e < envs; ++e) {
        int judged = decided[e] != 0, done_by_success = judged && success[e] != 0;
        int out_of_time = judged && !done_by_success && time_s[e] >= limit_s;
        terminated[e] = (unsigned char)done_by_success;
        truncated[e] = (unsigned char)out_of_time;
        ended[e] = (unsigned char)(done_by_success || out_of_time);
        decided_count += judged;
        terminated_count += done_by_success;
        truncated_count += out_of_time;
    }
    failed = 0;
done:
    for (int k = 0; k < held; ++k) PyBuffer_Release(&views[k]);
    if (failed) return NULL;
    return Py_BuildValue("(nnn)", decided_count, terminated_count, truncated_count);
}
