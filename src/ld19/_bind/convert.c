/* Shared conversions of the binding (bind.h): Python values in, C values out, and the errors both backends raise. */

#include <math.h>

#include "bind.h"

/* 1 when a buffer's items are single bytes (format B, b or c, with an optional byte-order prefix). */
static int
is_byte_format(const Py_buffer *view)
{
    const char *f = view->format == NULL ? "B" : view->format;
    if (*f == '@' || *f == '=' || *f == '<' || *f == '>' || *f == '!') {
        f++;
    }
    return view->itemsize == 1 && (f[0] == 'B' || f[0] == 'b' || f[0] == 'c') && f[1] == '\0';
}

/* Raise the TypeError both backends raise for data that is not bytes-like (ld19._py.frames.as_bytes). */
static void
not_bytes(PyObject *data, const char *format)
{
    PyObject *name = PyType_GetName(Py_TYPE(data));
    if (name == NULL) {
        return;
    }
    PyObject *msg = format == NULL
                        ? PyUnicode_FromFormat("data must be bytes-like (bytes, bytearray, memoryview, a C-contiguous "
                                               "uint8 or int8 array), got %U", name)
                        : PyUnicode_FromFormat("data must be bytes-like (bytes, bytearray, memoryview, a C-contiguous "
                                               "uint8 or int8 array), got %U of items of format '%s'", name, format);
    if (msg != NULL) {
        PyErr_SetObject(ldb_TypeError, msg);
        Py_DECREF(msg);
    }
    Py_DECREF(name);
}

/* Get a C-contiguous view of data whose items are bytes, or raise the TypeError both backends raise: a buffer of
 * other items (a numpy object or float array) would be decoded as the bytes of its pointers or numbers. */
int
ldb_get_bytes(PyObject *data, Py_buffer *view)
{
    if (PyObject_GetBuffer(data, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) == 0) {
        if (is_byte_format(view)) {
            return 0;
        }
        not_bytes(data, view->format == NULL ? "?" : view->format);
        PyBuffer_Release(view);
        return -1;
    }
    if (PyErr_ExceptionMatches(PyExc_BufferError) || PyErr_ExceptionMatches(PyExc_TypeError) ||
        PyErr_ExceptionMatches(PyExc_ValueError)) { /* numpy says ValueError for a non-contiguous array */
        PyErr_Clear();
        not_bytes(data, NULL);
    }
    return -1;
}

int
ldb_check_limits(const ld_limits *limits)
{
    if (limits->max_speed < 0 || limits->samples_per_second <= 0) {
        PyErr_SetString(ldb_ValueError, "max_speed must be >= 0 and samples_per_second > 0");
        return -1;
    }
    return 0;
}

int
ldb_get_limits(PyObject *args, ld_limits *limits)
{
    long long max_speed, sps;
    if (!PyArg_ParseTuple(args, "LL", &max_speed, &sps)) {
        return -1;
    }
    limits->max_speed = max_speed;
    limits->samples_per_second = sps;
    return ldb_check_limits(limits);
}

/* Decode the bytes of view with the decoder d into out (room for ld_decode_bound records), GIL released if long. */
ptrdiff_t
ldb_decode(ld_decoder *d, const Py_buffer *view, uint8_t *out)
{
    ptrdiff_t count;
    if (view->len >= NOGIL_MIN) {
        Py_BEGIN_ALLOW_THREADS
        count = ld_decode(d, (const uint8_t *)view->buf, view->len, out);
        Py_END_ALLOW_THREADS
    }
    else {
        count = ld_decode(d, (const uint8_t *)view->buf, view->len, out);
    }
    return count;
}

PyObject *
ldb_frame_or_none(int has, const uint8_t *frame, Py_ssize_t len)
{
    if (!has) {
        Py_RETURN_NONE;
    }
    return PyBytes_FromStringAndSize((const char *)frame, len);
}

/* Shrink a freshly made 1-D array to count records (it has no other reference yet). */
int
ldb_shrink(PyArrayObject *arr, Py_ssize_t count)
{
    npy_intp dim = (npy_intp)count;
    PyArray_Dims shape = {&dim, 1};
    PyObject *res = PyArray_Resize(arr, &shape, 0, NPY_CORDER);
    if (res == NULL) {
        return -1;
    }
    Py_DECREF(res);
    return 0;
}

PyObject *
ldb_pending(const ld_decoder *d)
{
    return PyBytes_FromStringAndSize((const char *)d->pending, d->pending_len);
}

PyObject *
ldb_last_health(const ld_decoder *d)
{
    return ldb_frame_or_none(d->has_health, d->last_health, LD_HEALTH_LEN);
}

PyObject *
ldb_last_info(const ld_decoder *d)
{
    return ldb_frame_or_none(d->has_info, d->last_info, LD_DEVICE_INFO_LEN);
}

static int
host_type_error(PyObject *obj)
{
    PyObject *name = PyType_GetName(Py_TYPE(obj));
    if (name != NULL) {
        PyErr_Format(ldb_TypeError, "host_time must be a real number of seconds or None, got %U", name);
        Py_DECREF(name);
    }
    return -1;
}

/* host_time: None (no sample) or a finite real number of seconds, checked as the pure backend checks it. */
int
ldb_parse_host_time(PyObject *obj, int *has, double *value)
{
    *has = 0;
    if (obj == NULL || obj == Py_None) {
        return 0;
    }
    if (PyBool_Check(obj) || !(PyFloat_Check(obj) || PyLong_Check(obj) || PyNumber_Check(obj))) {
        return host_type_error(obj);
    }
    double v = PyFloat_AsDouble(obj);
    if (v == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        return host_type_error(obj);
    }
    if (!isfinite(v)) {
        PyObject *r = PyObject_Repr(obj);
        if (r != NULL) {
            PyErr_Format(ldb_ValueError, "host_time=%U must be a finite time in seconds (or None)", r);
            Py_DECREF(r);
        }
        return -1;
    }
    *has = 1;
    *value = v;
    return 0;
}

/* Parse (data, host_time=None) of a METH_FASTCALL | METH_KEYWORDS call. */
int
ldb_parse_call(const char *name, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, PyObject **data,
           PyObject **host)
{
    Py_ssize_t nkw = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
    *host = NULL;
    if (nargs < 1 || nargs + nkw > 2 || nargs > 2) {
        PyErr_Format(ldb_TypeError, "%s() takes data and an optional host_time", name);
        return -1;
    }
    *data = args[0];
    if (nargs == 2) {
        *host = args[1];
    }
    if (nkw == 1) {
        PyObject *key = PyTuple_GET_ITEM(kwnames, 0);
        if (!PyUnicode_Check(key) || PyUnicode_CompareWithASCIIString(key, "host_time") != 0) {
            PyErr_Format(ldb_TypeError, "%s() got an unexpected keyword argument %R", name, key);
            return -1;
        }
        *host = args[nargs];
    }
    return 0;
}
