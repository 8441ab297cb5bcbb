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
    if (PyObject_GetBuffer(args[0], packed, PyBUF_ND | PyBUF_FORMAT)) return NULL;
    held = 1;
    if (packed->ndim != 2 || packed->shape[1] < FG_PACKED_QUATERNION + 4 || !fg_is_float64(packed)) {
        PyErr_Format(PyExc_TypeError, "packed must be (M, >= %d) C-contiguous float64 state rows", FG_PACKED_QUATERNION + 4);
        goto done;
    }
    rows = packed->shape[0];
    width = packed->shape[1];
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
        const double *row = state + i * width, *goal = target + i * position_stride;
        double dx = goal[0] - row[FG_PACKED_POSITION], dy = goal[1] - row[FG_PACKED_POSITION + 1];
        double dz = goal[2] - row[FG_PACKED_POSITION + 2];
        error[i] = sqrt(dx * dx + dy * dy + dz * dz);
        yaw_error[i] = wrap_angle(yaw[i * yaw_stride] - heading(row + FG_PACKED_QUATERNION));
        reward[i] = exp(-error[i]) + 0.2 * exp(-fabs(yaw_error[i])) - 0.2;
    }
    failed = 0;
done:
    for (int k = 0; k < held; ++k) PyBuffer_Release(&views[k]);
    if (failed) return NULL;
    Py_RETURN_NONE;
}
