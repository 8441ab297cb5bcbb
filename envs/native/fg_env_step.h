/* The envs' per-step arithmetic in C, one CPython extension module (_env_step) in six parts:
 *
 *   fg_env_actions.c       ActionWriter: normalised actions checked and written into firmware uplink packets;
 *   fg_env_observations.c  ObservationWriter and FormationWriter: packed vehicle states into float32
 *                          observation rows (single-UAV layout; formation layout with neighbour slots);
 *   fg_env_tracking.c      tracking_terms: each env's distance from its target, yaw error and tracking reward
 *                          (the single-UAV task verdicts of envs/single/task.py, for a vector env's M envs);
 *                          hold_verdicts: the hover batch's whole verdict on those terms;
 *   fg_env_flags.c         vehicle_flags: the envs of a vector env with a vehicle crashed, out of its battery or
 *                          out of its arena (the vector core's outcome screen, envs/vector_core.py); step_ends:
 *                          which of the envs their batch decided terminated or were truncated;
 *   fg_env_infos.c         MeterColumns: an energy meter's arrays, held, read into the energy entries of a vector
 *                          env's info, every vehicle's;
 *   fg_env_buffers.c       the buffer-protocol helpers they use.
 *
 * Each type's methods take NumPy arrays through the buffer protocol, so an env step crosses into C once
 * for its commands and once for its observations instead of running a few dozen NumPy calls on vectors
 * of 4 to 100 values. The Python side (envs/single/actions.py, envs/single/observations.py,
 * envs/formation/observations.py) builds the plans these types follow. The arithmetic is spelled out in
 * the order of the NumPy expressions it replaced, so it gives the same bits; where NumPy sums through
 * BLAS (the thrust-and-moments mixer) the last bit may differ.
 *
 * Units and frames are those of the Python modules: SI, world ENU, body FLU.
 */
#ifndef FG_ENV_STEP_H
#define FG_ENV_STEP_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "fg_boundary.h" /* the packed state rows; only PyInit__env_step is exported (hidden visibility) */

/* Life of a writer object: __init__ runs once; methods work only after it succeeded. */
enum { UNINITIALISED = 0, INITIALISING = 1, READY = 2 };

extern PyType_Spec fg_action_writer_spec;
extern PyType_Spec fg_observation_writer_spec;
extern PyType_Spec fg_formation_writer_spec;
extern PyType_Spec fg_meter_columns_spec;
/* The module's functions (METH_FASTCALL): fg_env_tracking.c tracking_terms and hold_verdicts, fg_env_flags.c
 * vehicle_flags and step_ends. */
PyObject *fg_tracking_terms(PyObject *module, PyObject *const *args, Py_ssize_t nargs);
PyObject *fg_hold_verdicts(PyObject *module, PyObject *const *args, Py_ssize_t nargs);
PyObject *fg_vehicle_flags(PyObject *module, PyObject *const *args, Py_ssize_t nargs);
PyObject *fg_step_ends(PyObject *module, PyObject *const *args, Py_ssize_t nargs);

/* A copy of exactly `count` doubles from a C-contiguous float64 buffer in fresh PyMem memory (NULL and a
 * ValueError naming `name` otherwise). */
double *fg_copy_doubles(PyObject *object, Py_ssize_t count, const char *name);

/* Whether a held buffer holds float64 ("d") or float32 ("f") items. */
int fg_is_float64(const Py_buffer *view);
int fg_is_float32(const Py_buffer *view);

/* A read-only C-contiguous float64 buffer of exactly `count` doubles (-1 and a TypeError otherwise). */
int fg_get_doubles(PyObject *object, Py_ssize_t count, const char *name, Py_buffer *view);

/* A read-only C-contiguous float64 buffer of `rows` rows of `width` doubles (*row_stride = width), or of one
 * such row shared by every row (*row_stride = 0); -1 and a TypeError otherwise. */
int fg_get_rows_or_one(PyObject *object, Py_ssize_t rows, Py_ssize_t width, const char *name, Py_buffer *view,
                       Py_ssize_t *row_stride);

/* A one-dimensional buffer of `count` items (any count if count < 0) of `itemsize` bytes in the struct format
 * `format` (a byte-order prefix allowed), taken with `flags` on top of strides and format (PyBUF_C_CONTIGUOUS,
 * PyBUF_WRITABLE; without PyBUF_C_CONTIGUOUS, use view->strides[0]); -1 and a TypeError naming it otherwise. */
int fg_get_vector(PyObject *object, Py_ssize_t count, Py_ssize_t itemsize, const char *format, int flags,
                  const char *name, Py_buffer *view);

/* A writable C-contiguous two-dimensional buffer of `rows` rows of items of `itemsize` bytes in exactly the struct
 * format `format`; its row length is view->shape[1]. -1 and a TypeError naming it otherwise. */
int fg_get_table(PyObject *object, Py_ssize_t rows, Py_ssize_t itemsize, const char *format, const char *name,
                 Py_buffer *view);

#endif
