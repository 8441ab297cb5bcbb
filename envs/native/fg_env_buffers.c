/* Buffer-protocol helpers of the _env_step module (see fg_env_step.h). */
#include "fg_env_step.h"

#include <string.h>

int fg_is_float64(const Py_buffer *view) {
    return view->itemsize == 8 && view->format != NULL && strcmp(view->format, "d") == 0;
}

int fg_is_float32(const Py_buffer *view) {
    return view->itemsize == 4 && view->format != NULL && strcmp(view->format, "f") == 0;
}

double *fg_copy_doubles(PyObject *object, Py_ssize_t count, const char *name) {
    Py_buffer view;
    if (PyObject_GetBuffer(object, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return NULL;
    }
    double *copy = NULL;
    if (!fg_is_float64(&view) || view.len != 8 * count) {
        PyErr_Format(PyExc_ValueError, "%s must be a C-contiguous float64 array of %zd values", name, count);
    } else if ((copy = PyMem_Malloc(count > 0 ? 8 * count : 1)) == NULL) {
        PyErr_NoMemory();
    } else {
        memcpy(copy, view.buf, 8 * count);
    }
    PyBuffer_Release(&view);
    return copy;
}

int fg_get_doubles(PyObject *object, Py_ssize_t count, const char *name, Py_buffer *view) {
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return -1;
    }
    if (!fg_is_float64(view) || view->len != 8 * count) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 array of %zd values", name, count);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

int fg_get_rows_or_one(PyObject *object, Py_ssize_t rows, Py_ssize_t width, const char *name, Py_buffer *view,
                       Py_ssize_t *row_stride) {
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT)) {
        return -1;
    }
    if (fg_is_float64(view) && view->len == 8 * rows * width) {
        *row_stride = width;
        return 0;
    }
    if (fg_is_float64(view) && view->len == 8 * width) {
        *row_stride = 0;
        return 0;
    }
    PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 array of %zd or %zd values", name, width, rows * width);
    PyBuffer_Release(view);
    return -1;
}

int fg_get_vector(PyObject *object, Py_ssize_t count, Py_ssize_t itemsize, const char *format, int flags,
                  const char *name, Py_buffer *view) {
    if (PyObject_GetBuffer(object, view, flags | PyBUF_STRIDES | PyBUF_FORMAT)) return -1;
    const char *code = view->format == NULL ? "" : view->format;
    if (code[0] == '<' || code[0] == '=' || code[0] == '@') ++code;
    int sized = count < 0 || view->shape[0] == count;
    if (view->ndim != 1 || !sized || view->itemsize != itemsize || strcmp(code, format) != 0) {
        PyErr_Format(PyExc_TypeError, "%s must be a one-dimensional%s array of '%s' items (%zd of them; -1: any)", name,
                     flags & PyBUF_WRITABLE ? " writable" : "", format, count);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

int fg_get_table(PyObject *object, Py_ssize_t rows, Py_ssize_t itemsize, const char *format, const char *name,
                 Py_buffer *view) {
    if (PyObject_GetBuffer(object, view, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE | PyBUF_FORMAT)) return -1;
    int items = view->itemsize == itemsize && view->format != NULL && strcmp(view->format, format) == 0;
    if (view->ndim != 2 || view->shape[0] != rows || !items) {
        PyErr_Format(PyExc_TypeError, "%s must be a writable (%zd, N) C-contiguous array of '%s' items", name, rows,
                     format);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}
