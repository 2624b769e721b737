/* NativeStream: decoder and assembler joined (ld19.Stream, ld19.ScanAssembler), a drop-in for
 * ld19._py.feed.ReferenceStream: bytes or packets in, Scan objects or LaserScans out, in one call. */

#include <string.h>

#include "stream.h"

static int
NativeStream_traverse(NativeStream *self, visitproc visit, void *arg)
{
    Py_VISIT(Py_TYPE(self));
    Py_VISIT(self->scan_type);
    Py_VISIT(self->laserscans_type);
    Py_VISIT(self->empty_laserscans);
    return 0;
}

static int
NativeStream_clear(NativeStream *self)
{
    Py_CLEAR(self->scan_type);
    Py_CLEAR(self->laserscans_type);
    Py_CLEAR(self->empty_laserscans);
    return 0;
}

static void
NativeStream_dealloc(NativeStream *self)
{
    PyTypeObject *tp = Py_TYPE(self);
    PyObject_GC_UnTrack(self);
    NativeStream_clear(self);
    if (self->ready) {
        ld_assembler_free(&self->asm_);
    }
    PyMem_Free(self->sectors);
    PyMem_Free(self->best);
    PyMem_Free(self->records);
    tp->tp_free((PyObject *)self);
    Py_DECREF(tp);
}

/*
 * NativeStream(config, scan_type, laserscans_type, empty_laserscans): config is an ld19._py.config.CoreConfig,
 * read field by field by name (config.c); scan_type and laserscans_type are ld19.Scan and ld19.LaserScans, and
 * empty_laserscans what a call that closes no scan returns. Built by ld19.stream, which validates every value.
 */
static int
NativeStream_init(NativeStream *self, PyObject *args, PyObject *kwds)
{
    PyObject *config, *scan_type, *laserscans_type, *empty;
    static char *kwlist[] = {"config", "scan_type", "laserscans_type", "empty_laserscans", NULL};
    if (self->ready) {
        PyErr_SetString(ldb_StateError, "NativeStream is already initialised");
        return -1;
    }
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOO:NativeStream", kwlist, &config, &scan_type, &laserscans_type,
                                     &empty)) {
        return -1;
    }
    stream_config sc;
    if (ldb_parse_config(config, &sc, &self->sectors) < 0) {
        return -1;
    }
    self->best = PyMem_Malloc((size_t)sc.bins * sizeof(double));
    if (self->best == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    memset(&self->dec, 0, sizeof self->dec);
    self->dec.limits = sc.cfg.limits;
    if (ld_assembler_init(&self->asm_, &sc.cfg) < 0) {
        PyErr_NoMemory();
        return -1;
    }
    self->ready = 1;
    self->bins = sc.bins;
    self->angle_min = sc.angle_min;
    self->sign = sc.sign;
    Py_INCREF(scan_type);
    Py_INCREF(laserscans_type);
    Py_INCREF(empty);
    self->scan_type = scan_type;
    self->laserscans_type = laserscans_type;
    self->empty_laserscans = empty;
    return 0;
}

static PyObject *
stream_feed(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, int bins_mode)
{
    PyObject *data, *host_obj;
    const char *name = bins_mode ? "feed_laserscans" : "feed";
    int has_host;
    double host = 0.0;
    Py_buffer view;
    if (ldb_parse_call(name, args, nargs, kwnames, &data, &host_obj) < 0 ||
        ldb_parse_host_time(host_obj, &has_host, &host) < 0) {
        return NULL;
    }
    if (self->busy) {
        return PyErr_Format(ldb_StateError, BUSY_ERROR, name);
    }
    if (ldb_get_bytes(data, &view) < 0) {
        return NULL;
    }
    self->busy = 1;
    PyObject *result = ldb_decode_and_assemble(self, &view, has_host, host, bins_mode);
    PyBuffer_Release(&view);
    self->busy = 0;
    return result;
}

static PyObject *
NativeStream_feed(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames)
{
    return stream_feed(self, args, nargs, kwnames, 0);
}

static PyObject *
NativeStream_feed_laserscans(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames)
{
    return stream_feed(self, args, nargs, kwnames, 1);
}

static PyObject *
stream_push(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, int bins_mode)
{
    PyObject *packets, *host_obj;
    const char *name = bins_mode ? "push_laserscans" : "push";
    int has_host;
    double host = 0.0;
    if (ldb_parse_call(name, args, nargs, kwnames, &packets, &host_obj) < 0) {
        return NULL;
    }
    if (!PyArray_Check(packets) || !PyArray_EquivTypes(PyArray_DESCR((PyArrayObject *)packets), ldb_packet_descr) ||
        PyArray_NDIM((PyArrayObject *)packets) != 1) {
        PyErr_SetString(ldb_TypeError,
                        "packets must be a 1-D numpy array of ld19.PACKET_DTYPE (from Decoder.feed / ld19.decode)");
        return NULL;
    }
    if (ldb_parse_host_time(host_obj, &has_host, &host) < 0) {
        return NULL;
    }
    if (self->busy) {
        return PyErr_Format(ldb_StateError, BUSY_ERROR, name);
    }
    PyArrayObject *arr = PyArray_GETCONTIGUOUS((PyArrayObject *)packets);
    if (arr == NULL) {
        return NULL;
    }
    self->busy = 1;
    PyObject *result = ldb_assemble(self, PyArray_DATA(arr), PyArray_DIM(arr, 0), has_host, host, bins_mode);
    self->busy = 0;
    Py_DECREF(arr);
    return result;
}

static PyObject *
NativeStream_push(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames)
{
    return stream_push(self, args, nargs, kwnames, 0);
}

static PyObject *
NativeStream_push_laserscans(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames)
{
    return stream_push(self, args, nargs, kwnames, 1);
}

static PyObject *
NativeStream_flush(NativeStream *self, PyObject *Py_UNUSED(ignored))
{
    if (self->busy) {
        return PyErr_Format(ldb_StateError, BUSY_ERROR, "flush()");
    }
    collector c;
    memset(&c, 0, sizeof c);
    emit_ctx ctx = {self, &c};
    PyObject *result = NULL;
    self->busy = 1;
    /* The scan flushed carries the estimate from before the clock is forgotten. */
    PyObject *offset = ldb_offset_object(&self->asm_);
    if (offset != NULL && ld_flush(&self->asm_, ldb_emit, &ctx) == 0) {
        result = ldb_build_scans(self, &c, offset);
    }
    else {
        Py_XDECREF(offset);
    }
    ldb_collector_free(&c);
    self->busy = 0;
    return result;
}

static PyObject *
NativeStream_get_pending(NativeStream *self, void *Py_UNUSED(closure))
{
    return ldb_pending(&self->dec);
}

static PyObject *
NativeStream_get_last_health(NativeStream *self, void *Py_UNUSED(closure))
{
    return ldb_last_health(&self->dec);
}

static PyObject *
NativeStream_get_last_info(NativeStream *self, void *Py_UNUSED(closure))
{
    return ldb_last_info(&self->dec);
}

static PyObject *
NativeStream_get_clock_offset(NativeStream *self, void *Py_UNUSED(closure))
{
    return ldb_offset_object(&self->asm_);
}

static PyObject *
NativeStream_get_pending_points(NativeStream *self, void *Py_UNUSED(closure))
{
    return PyLong_FromLongLong(self->asm_.open_n);
}

#define ASM_MEMBER(NAME, DOC)                                                                                      \
    {                                                                                                              \
        #NAME, T_LONGLONG, offsetof(NativeStream, asm_.NAME), READONLY, DOC                                        \
    }

static PyMemberDef NativeStream_members[] = {
    DECODER_MEMBERS(NativeStream, dec),
    {"assembled", T_LONGLONG, offsetof(NativeStream, asm_.packets), READONLY, "Packets assembled."},
    {"packets_rejected", T_LONGLONG, offsetof(NativeStream, asm_.rejected), READONLY,
     "Packets pushed with impossible fields, dropped before assembly."},
    ASM_MEMBER(lost_packets, "Packets missing inside the scans returned."),
    ASM_MEMBER(scans, "Complete scans closed."),
    ASM_MEMBER(partial_scans, "Incomplete scans closed (returned only with include_incomplete)."),
    ASM_MEMBER(partial_dropped, "Incomplete scans not returned."),
    ASM_MEMBER(points_returned, "Points in the scans returned."),
    ASM_MEMBER(points_dropped, "Points in the incomplete scans not returned."),
    {NULL, 0, 0, 0, NULL},
};

static PyMethodDef NativeStream_methods[] = {
    {"feed", (PyCFunction)(void (*)(void))NativeStream_feed, METH_FASTCALL | METH_KEYWORDS,
     "feed(data, host_time=None)\n--\n\n"
     "Add bytes read from the sensor (any bytes-like object, any chunking) and return the complete revolutions\n"
     "they close, oldest first, as ld19.Scan (metres, radians in the robot frame, seconds). host_time: the host\n"
     "clock (s) when the bytes arrived, or None."},
    {"feed_laserscans", (PyCFunction)(void (*)(void))NativeStream_feed_laserscans, METH_FASTCALL | METH_KEYWORDS,
     "feed_laserscans(data, host_time=None)\n--\n\n"
     "As feed(data, host_time), but return the revolutions binned into the stream's fixed bins: one\n"
     "ld19.LaserScans (ranges in metres, angles in radians, times in seconds)."},
    {"push", (PyCFunction)(void (*)(void))NativeStream_push, METH_FASTCALL | METH_KEYWORDS,
     "push(packets, host_time=None)\n--\n\n"
     "Add decoded packets (a 1-D ld19.PACKET_DTYPE array, any chunking) and return the complete revolutions they\n"
     "close, as ld19.Scan (metres, radians, seconds); impossible packets are dropped and counted. host_time: the\n"
     "host clock (s) when the packets arrived, or None."},
    {"push_laserscans", (PyCFunction)(void (*)(void))NativeStream_push_laserscans, METH_FASTCALL | METH_KEYWORDS,
     "push_laserscans(packets, host_time=None)\n--\n\n"
     "As push(packets, host_time), but return the revolutions binned: one ld19.LaserScans (metres, radians,\n"
     "seconds)."},
    {"flush", (PyCFunction)NativeStream_flush, METH_NOARGS,
     "flush()\n--\n\nClose the open scan (returned if incomplete scans are wanted) and start afresh."},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef NativeStream_getset[] = {
    {"pending", (getter)NativeStream_get_pending, NULL, "Bytes kept for the next call (< 47).", NULL},
    {"last_health", (getter)NativeStream_get_last_health, NULL, "The last health frame or None.", NULL},
    {"last_info", (getter)NativeStream_get_last_info, NULL, "The last device-info frame or None.", NULL},
    {"clock_offset", (getter)NativeStream_get_clock_offset, NULL, "Host minus device time (s), or None.", NULL},
    {"pending_points", (getter)NativeStream_get_pending_points, NULL, "Points of the open scan.", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyType_Slot NativeStream_slots[] = {
    {Py_tp_doc, "Decoder and scan assembler for one byte stream, in C (see ld19.stream)."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, NativeStream_init},
    {Py_tp_dealloc, NativeStream_dealloc},
    {Py_tp_traverse, NativeStream_traverse},
    {Py_tp_clear, NativeStream_clear},
    {Py_tp_methods, NativeStream_methods},
    {Py_tp_members, NativeStream_members},
    {Py_tp_getset, NativeStream_getset},
    {0, NULL},
};

PyType_Spec ldb_stream_spec = {
    .name = "ld19._native.NativeStream",
    .basicsize = sizeof(NativeStream),
    .itemsize = 0,
    .flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .slots = NativeStream_slots,
};

