/* tracking_terms: the per-env terms of a single-UAV tracking verdict, for the M envs of a vector env at once.
 *
 * What envs/single/task.py writes for one env in Python floats (distance, heading, wrap_angle,
 * tracking_reward), spelled out in the same order so that each env gets the bits its own task gets: the
 * distance sums x, y, z in turn before one correctly rounded sqrt; the heading and the reward call the
 * same libm atan2 and exp as Python's math module (which adds only error handling around them); the
 * angle wrap is Python's float modulo (fmod, then the divisor's sign). The module was compiled without
 * floating-point contraction, so no product is fused into a sum. */
#include "fg_env_step.h"

#include <math.h>

/* The heading of the body x axis on the world xy plane, rad, from a body-to-world quaternion [x, y, z, w]. */
static double heading(const double *q) {
    double x = q[0], y = q[1], z = q[2], w = q[3];
    return atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

/* Python's `value % modulus` on floats: the remainder takes the sign of the modulus (a zero remainder too). */
static double python_remainder(double value, double modulus) {
    double remainder = fmod(value, modulus);
    if (remainder != 0.0) { /* NaN too, as in Python */
        if ((modulus < 0.0) != (remainder < 0.0)) remainder += modulus;
    } else {
        remainder = copysign(0.0, modulus);
    }
    return remainder;
}

/* An angle wrapped to (-pi, pi], rad, as task.wrap_angle wraps it. */
static double wrap_angle(double angle) {
    return python_remainder(angle + M_PI, 2.0 * M_PI) - M_PI;
}

/* One env's tracking terms: its distance from `goal` (m) into *error, its yaw error wrapped to (-pi, pi] (rad)
 * into *yaw_error; returns the tracking reward exp(-distance) + 0.2 exp(-|yaw error|) - 0.2. */
static double track(const double *row, const double *goal, double yaw, double *error, double *yaw_error) {
    double dx = goal[0] - row[FG_PACKED_POSITION], dy = goal[1] - row[FG_PACKED_POSITION + 1];
    double dz = goal[2] - row[FG_PACKED_POSITION + 2];
    *error = sqrt(dx * dx + dy * dy + dz * dz);
    *yaw_error = wrap_angle(yaw - heading(row + FG_PACKED_QUATERNION));
    return exp(-*error) + 0.2 * exp(-fabs(*yaw_error)) - 0.2;
}

/* Takes args[0] as (M, >= 10) C-contiguous float64 state rows into *packed (their width into *width); -1 and a
 * TypeError otherwise. */
static int get_packed(PyObject *object, Py_buffer *packed, Py_ssize_t *width) {
    if (PyObject_GetBuffer(object, packed, PyBUF_ND | PyBUF_FORMAT)) return -1;
    if (packed->ndim != 2 || packed->shape[1] < FG_PACKED_QUATERNION + 4 || !fg_is_float64(packed)) {
        PyErr_Format(PyExc_TypeError, "packed must be (M, >= %d) C-contiguous float64 state rows", FG_PACKED_QUATERNION + 4);
        PyBuffer_Release(packed);
        return -1;
    }
    *width = packed->shape[1];
    return 0;
}

/* tracking_terms(packed, quiet, positions, yaws, error, yaw_error, reward) -> None
 *
 * packed: (M, >= 10) C-contiguous float64 vehicle state rows (envs/world/states.py columns); quiet: (M,) bool, the
 * envs whose terms are wanted; positions: (M, 3) or (3,) float64 target positions, m (world ENU); yaws: (M,) or
 * (1,) float64 target yaws, rad. Writes into the (M,) float64 arrays, for each quiet env, the distance from its
 * target (m), its yaw error wrapped to (-pi, pi] (rad) and exp(-distance) + 0.2 exp(-|yaw error|) - 0.2; for
 * every other env 0. */
PyObject *fg_tracking_terms(PyObject *Py_UNUSED(module), PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError, "tracking_terms(packed, quiet, positions, yaws, error, yaw_error, reward)");
        return NULL;
    }
    static const char *const names[] = {"error", "yaw_error", "reward"};
    Py_buffer views[7];
    int held = 0, failed = 1;
    Py_buffer *packed = &views[0], *quiet = &views[1];
    Py_ssize_t rows = 0, width = 0, position_stride = 0, yaw_stride = 0;
    if (get_packed(args[0], packed, &width)) return NULL;
    held = 1;
    rows = packed->shape[0];
    if (fg_get_vector(args[1], rows, 1, "?", PyBUF_C_CONTIGUOUS, "quiet", quiet)) goto done;
    held = 2;
    if (fg_get_rows_or_one(args[2], rows, 3, "positions", &views[2], &position_stride)) goto done;
    held = 3;
    if (fg_get_rows_or_one(args[3], rows, 1, "yaws", &views[3], &yaw_stride)) goto done;
    held = 4;
    for (int k = 0; k < 3; ++k) {
        if (fg_get_vector(args[4 + k], rows, 8, "d", PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE, names[k], &views[4 + k])) goto done;
        held = 5 + k;
    }
    const double *state = packed->buf, *target = views[2].buf, *yaw = views[3].buf;
    const unsigned char *wanted = quiet->buf;
    double *error = views[4].buf, *yaw_error = views[5].buf, *reward = views[6].buf;
    for (Py_ssize_t i = 0; i < rows; ++i) {
        if (!wanted[i]) {
            error[i] = yaw_error[i] = reward[i] = 0.0;
            continue;
        }
        reward[i] = track(state + i * width, target + i * position_stride, yaw[i * yaw_stride], &error[i], &yaw_error[i]);
    }
    failed = 0;
done:
    for (int k = 0; k < held; ++k) PyBuffer_Release(&views[k]);
    if (failed) return NULL;
    Py_RETURN_NONE;
}

/* hold_verdicts(packed, quiet, goal, yaw, height, radius, yaw_tolerance, time_s, entry_s, last_time_s, reward,
 *               progress, error, decided) -> None
 *
 * The hover batch's step (envs/single/tasks/hover.py HoverBatch.evaluate) in one pass: for each quiet env, its
 * tracking terms from the shared (3,) float64 `goal` (m) and float `yaw` (rad), as tracking_terms gives them; it
 * is decided unless its distance is below `radius` (m) and its |yaw error| below `yaw_tolerance` (rad), both
 * strict (it may be holding: its own task judges it). A decided env gets its climb z / `height` clipped to [0, 1]
 * (NaN and -0.0 kept, as HoverTask.evaluate clips it) as its progress, and its hold state what its task's
 * evaluate would leave: entry_s NaN (not holding), last_time_s its time_s. The others get reward, progress and
 * error 0 and keep their hold state. Arrays: packed (M, >= 10) C-contiguous float64 state rows; quiet, decided
 * (M,) bool; time_s, entry_s, last_time_s, reward, progress, error (M,) C-contiguous float64 (the last five
 * written). */
PyObject *fg_hold_verdicts(PyObject *Py_UNUSED(module), PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 14) {
        PyErr_SetString(PyExc_TypeError, "hold_verdicts(packed, quiet, goal, yaw, height, radius, yaw_tolerance, time_s, "
                                         "entry_s, last_time_s, reward, progress, error, decided)");
        return NULL;
    }
    double yaw = PyFloat_AsDouble(args[3]), height = PyFloat_AsDouble(args[4]);
    double radius = PyFloat_AsDouble(args[5]), yaw_tolerance = PyFloat_AsDouble(args[6]);
    if (PyErr_Occurred()) return NULL;
    static const char *const names[] = {"time_s", "entry_s", "last_time_s", "reward", "progress", "error"};
    Py_buffer views[10];
    int held = 0, failed = 1;
    Py_ssize_t rows = 0, width = 0;
    if (get_packed(args[0], &views[0], &width)) return NULL;
    held = 1;
    rows = views[0].shape[0];
    if (fg_get_vector(args[1], rows, 1, "?", PyBUF_C_CONTIGUOUS, "quiet", &views[1])) goto done;
    held = 2;
    if (fg_get_doubles(args[2], 3, "goal", &views[2])) goto done;
    held = 3;
    for (int k = 0; k < 6; ++k) {
        int flags = PyBUF_C_CONTIGUOUS | (k > 0 ? PyBUF_WRITABLE : 0);
        if (fg_get_vector(args[7 + k], rows, 8, "d", flags, names[k], &views[3 + k])) goto done;
        held = 4 + k;
    }
    if (fg_get_vector(args[13], rows, 1, "?", PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE, "decided", &views[9])) goto done;
    held = 10;
    const double *state = views[0].buf, *goal = views[2].buf, *time_s = views[3].buf;
    const unsigned char *quiet = views[1].buf;
    double *entry_s = views[4].buf, *last_time_s = views[5].buf;
    double *reward = views[6].buf, *progress = views[7].buf, *error = views[8].buf;
    unsigned char *decided = views[9].buf;
    for (Py_ssize_t i = 0; i < rows; ++i) {
        const double *row = state + i * width;
        double yaw_error = 0.0;
        if (!quiet[i]) {
            reward[i] = progress[i] = error[i] = 0.0;
            decided[i] = 0;
            continue;
        }
        reward[i] = track(row, goal, yaw, &error[i], &yaw_error);
        decided[i] = !(error[i] < radius && fabs(yaw_error) < yaw_tolerance);
        if (!decided[i]) {
            progress[i] = 0.0;
            continue;
        }
        double climbed = row[FG_PACKED_POSITION + 2] / height;
        progress[i] = climbed < 0.0 ? 0.0 : (climbed > 1.0 ? 1.0 : climbed);
        entry_s[i] = NAN;
        last_time_s[i] = time_s[i];
    }
    failed = 0;
done:
    for (int k = 0; k < held; ++k) PyBuffer_Release(&views[k]);
    if (failed) return NULL;
    Py_RETURN_NONE;
}
