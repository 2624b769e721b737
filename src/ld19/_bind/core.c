/* NativeCore: the decoder alone (ld19.Decoder), a drop-in for ld19._py.frames.PureCore. */

#include <string.h>

#include "bind.h"

typedef struct {
    PyObject_HEAD
    ld_decoder dec;
    int busy; /* a feed() is running (guards against threaded use of one decoder) */
} NativeCore;

static int
NativeCore_init(NativeCore *self, PyObject *args, PyObject *kwds)
{
    if (kwds != NULL && PyDict_GET_SIZE(kwds) > 0) {
        PyErr_SetString(ldb_TypeError, "NativeCore(max_speed, samples_per_second) takes no keywords");
        return -1;
    }
    memset(&self->dec, 0, sizeof self->dec);
    return ldb_get_limits(args, &self->dec.limits);
}

static PyObject *
NativeCore_feed(NativeCore *self, PyObject *data)
{
    Py_buffer view;
    if (self->busy) {
        return PyErr_Format(ldb_StateError, BUSY_ERROR, "feed()");
    }
    if (ldb_get_bytes(data, &view) < 0) {
        return NULL;
    }
    npy_intp bound = (npy_intp)ld_decode_bound(&self->dec, view.len);
    Py_INCREF(ldb_packet_descr); /* PyArray_NewFromDescr steals a reference */
    PyArrayObject *arr =
        (PyArrayObject *)PyArray_NewFromDescr(&PyArray_Type, ldb_packet_descr, 1, &bound, NULL, NULL, 0, NULL);
    if (arr == NULL) {
        PyBuffer_Release(&view);
        return NULL;
    }
    self->busy = 1;
    ptrdiff_t count = ldb_decode(&self->dec, &view, (uint8_t *)PyArray_DATA(arr));
    self->busy = 0;
    PyBuffer_Release(&view);
    if (count < bound && ldb_shrink(arr, count) < 0) {
        Py_DECREF(arr);
        return NULL;
    }
    return (PyObject *)arr;
}

static PyObject *
NativeCore_get_pending(NativeCore *self, void *Py_UNUSED(closure))
{
    return ldb_pending(&self->dec);
}

static PyObject *
NativeCore_get_last_health(NativeCore *self, void *Py_UNUSED(closure))
{
    return ldb_last_health(&self->dec);
}

static PyObject *
NativeCore_get_last_info(NativeCore *self, void *Py_UNUSED(closure))
{
    return ldb_last_info(&self->dec);
}

static PyMethodDef NativeCore_methods[] = {
    {"feed", (PyCFunction)NativeCore_feed, METH_O,
     "feed(data, /)\n--\n\nAdd data (a C-contiguous bytes-like object); return the packets it completes."},
    {NULL, NULL, 0, NULL},
};

static PyMemberDef NativeCore_members[] = {
    DECODER_MEMBERS(NativeCore, dec),
    {NULL, 0, 0, 0, NULL},
};

static PyGetSetDef NativeCore_getset[] = {
    {"pending", (getter)NativeCore_get_pending, NULL, "Bytes kept for the next call (< 47).", NULL},
    {"last_health", (getter)NativeCore_get_last_health, NULL, "The last health frame (4 bytes) or None.", NULL},
    {"last_info", (getter)NativeCore_get_last_info, NULL, "The last device-info frame (23 bytes) or None.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static void
plain_dealloc(PyObject *self)
{
    PyTypeObject *tp = Py_TYPE(self);
    tp->tp_free(self);
    Py_DECREF(tp);
}

static PyType_Slot NativeCore_slots[] = {
    {Py_tp_doc, "NativeCore(max_speed, samples_per_second): decoder state for one byte stream, in C."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, NativeCore_init},
    {Py_tp_dealloc, plain_dealloc},
    {Py_tp_methods, NativeCore_methods},
    {Py_tp_members, NativeCore_members},
    {Py_tp_getset, NativeCore_getset},
    {0, NULL},
};

PyType_Spec ldb_core_spec = {
    .name = "ld19._native.NativeCore",
    .basicsize = sizeof(NativeCore),
    .itemsize = 0,
    .flags = Py_TPFLAGS_DEFAULT,
    .slots = NativeCore_slots,
};
