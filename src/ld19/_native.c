/*
 * ld19._native: the C backend. Binds the plain-C cores in _c/ (frames.c: the frame scanner; assemble.c: scan
 * assembly) to Python as two types:
 *
 *   NativeCore    the decoder alone (ld19.Decoder), a drop-in for ld19._pure.PureCore;
 *   NativeStream  decoder and assembler joined (ld19.Stream, ld19.ScanAssembler), a drop-in for
 *                 ld19._reference.ReferenceStream: bytes or packets in, Scan objects or LaserScans out, in one call.
 *
 * Nothing here decides a protocol or assembly rule; it moves data between Python objects and the cores. Packets
 * and points never become Python objects: scans are built from numpy arrays filled in C.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "_c/assemble.h"
#include "_c/frames.h"

/* Inputs at least this long are decoded with the GIL released (below it, releasing costs more than it gives). */
#define NOGIL_MIN 8192
/* Bytes feed decodes at a time: their records are still in the cache when they are pushed (a whole log at once
 * would write and read back 44 bytes per packet through memory). */
#define FEED_SLICE 16384

static PyArray_Descr *packet_descr; /* ld19.protocol.PACKET_DTYPE, one reference held by the module */

static const char BUSY_ERROR[] =
    "%s called while another call on the same object is running (one decoder or stream is for one byte stream: "
    "feed it from one thread at a time)";

/* Get a C-contiguous byte view of data, or raise the TypeError both backends raise. */
static int
get_bytes(PyObject *data, Py_buffer *view)
{
    if (PyObject_GetBuffer(data, view, PyBUF_SIMPLE) == 0) {
        return 0;
    }
    if (PyErr_ExceptionMatches(PyExc_BufferError) || PyErr_ExceptionMatches(PyExc_TypeError) ||
        PyErr_ExceptionMatches(PyExc_ValueError)) { /* numpy says ValueError for a non-contiguous array */
        PyErr_Clear();
        PyObject *name = PyType_GetName(Py_TYPE(data));
        if (name != NULL) {
            PyObject *msg = PyUnicode_FromFormat("data must be a C-contiguous bytes-like object (bytes, bytearray, "
                                                 "memoryview, a numpy array), got %U", name);
            if (msg != NULL) {
                PyErr_SetObject(PyExc_TypeError, msg);
                Py_DECREF(msg);
            }
            Py_DECREF(name);
        }
    }
    return -1;
}

static int
get_limits(PyObject *args, ld_limits *limits)
{
    long long max_speed, sps;
    if (!PyArg_ParseTuple(args, "LL", &max_speed, &sps)) {
        return -1;
    }
    if (max_speed < 0 || sps <= 0) {
        PyErr_SetString(PyExc_ValueError, "max_speed must be >= 0 and samples_per_second > 0");
        return -1;
    }
    limits->max_speed = max_speed;
    limits->samples_per_second = sps;
    return 0;
}

/* Decode data with the decoder d into a fresh PACKET_DTYPE array, or into *scratch (grown as needed). */
static ptrdiff_t
decode(ld_decoder *d, const Py_buffer *view, uint8_t *out)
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

static PyObject *
frame_or_none(int has, const uint8_t *frame, Py_ssize_t len)
{
    if (!has) {
        Py_RETURN_NONE;
    }
    return PyBytes_FromStringAndSize((const char *)frame, len);
}

/* Shrink a freshly made 1-D array to count records (it has no other reference yet). */
static int
shrink(PyArrayObject *arr, Py_ssize_t count)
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

/* ------------------------------------------------------------------------------------------------------------
 * NativeCore: the decoder alone.
 */

typedef struct {
    PyObject_HEAD
    ld_decoder dec;
    int busy; /* a feed() is running (guards against threaded use of one decoder) */
} NativeCore;

static int
NativeCore_init(NativeCore *self, PyObject *args, PyObject *kwds)
{
    if (kwds != NULL && PyDict_GET_SIZE(kwds) > 0) {
        PyErr_SetString(PyExc_TypeError, "NativeCore(max_speed, samples_per_second) takes no keywords");
        return -1;
    }
    memset(&self->dec, 0, sizeof self->dec);
    return get_limits(args, &self->dec.limits);
}

static PyObject *
NativeCore_feed(NativeCore *self, PyObject *data)
{
    Py_buffer view;
    if (self->busy) {
        return PyErr_Format(PyExc_RuntimeError, BUSY_ERROR, "feed()");
    }
    if (get_bytes(data, &view) < 0) {
        return NULL;
    }
    npy_intp bound = (npy_intp)ld_decode_bound(&self->dec, view.len);
    Py_INCREF(packet_descr); /* PyArray_NewFromDescr steals a reference */
    PyArrayObject *arr =
        (PyArrayObject *)PyArray_NewFromDescr(&PyArray_Type, packet_descr, 1, &bound, NULL, NULL, 0, NULL);
    if (arr == NULL) {
        PyBuffer_Release(&view);
        return NULL;
    }
    self->busy = 1;
    ptrdiff_t count = decode(&self->dec, &view, (uint8_t *)PyArray_DATA(arr));
    self->busy = 0;
    PyBuffer_Release(&view);
    if (count < bound && shrink(arr, count) < 0) {
        Py_DECREF(arr);
        return NULL;
    }
    return (PyObject *)arr;
}

static PyObject *
NativeCore_get_pending(NativeCore *self, void *Py_UNUSED(closure))
{
    return PyBytes_FromStringAndSize((const char *)self->dec.pending, self->dec.pending_len);
}

static PyObject *
NativeCore_get_last_health(NativeCore *self, void *Py_UNUSED(closure))
{
    return frame_or_none(self->dec.has_health, self->dec.last_health, LD_HEALTH_LEN);
}

static PyObject *
NativeCore_get_last_info(NativeCore *self, void *Py_UNUSED(closure))
{
    return frame_or_none(self->dec.has_info, self->dec.last_info, LD_DEVICE_INFO_LEN);
}

#define DECODER_MEMBERS(T, FIELD)                                                                                  \
    {"bytes_fed", T_LONGLONG, offsetof(T, FIELD.bytes_fed), READONLY, "Bytes given so far."},                      \
        {"packets", T_LONGLONG, offsetof(T, FIELD.packets), READONLY, "Good, plausible packets decoded."},         \
        {"crc_errors", T_LONGLONG, offsetof(T, FIELD.crc_errors), READONLY,                                       \
         "Complete candidate frames (header + known type byte) that failed the CRC."},                            \
        {"rejected", T_LONGLONG, offsetof(T, FIELD.rejected), READONLY,                                           \
         "CRC-valid packets with impossible fields for the model, slid over like CRC failures."},                 \
        {"bytes_skipped", T_LONGLONG, offsetof(T, FIELD.bytes_skipped), READONLY,                                 \
         "Bytes discarded while resynchronising."},                                                               \
        {"health_frames", T_LONGLONG, offsetof(T, FIELD.health_frames), READONLY, "Good health frames (54 E0)."}, \
    {                                                                                                              \
        "info_frames", T_LONGLONG, offsetof(T, FIELD.info_frames), READONLY, "Good device-info frames (54 0F)."    \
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

static PyType_Spec NativeCore_spec = {
    .name = "ld19._native.NativeCore",
    .basicsize = sizeof(NativeCore),
    .itemsize = 0,
    .flags = Py_TPFLAGS_DEFAULT,
    .slots = NativeCore_slots,
};

/* ------------------------------------------------------------------------------------------------------------
 * NativeStream: decoder + assembler.
 */

#define SCAN_ARRAYS 7

/* A scan closed during one call, waiting for the call's clock offset. */
typedef struct {
    PyObject *arrays[SCAN_ARRAYS]; /* angle, range, intensity, time, native_angle, distance_mm, flags */
    ld_scan_info info;
} closed_scan;

/* What one call collects: Scan arrays (scans mode) or fixed-bin rows (bins mode). */
typedef struct {
    int bins_mode;
    Py_ssize_t count, cap;
    closed_scan *scans; /* scans mode */
    float *ranges, *intens; /* bins mode: cap rows of bins */
    ld_scan_info *infos;    /* bins mode */
    double *first_angle;    /* bins mode: each scan's first point's robot angle (rad) */
} collector;

typedef struct {
    PyObject_HEAD
    ld_decoder dec;
    ld_assembler asm_;
    double *sectors;
    PyObject *scan_type;       /* ld19.Scan */
    PyObject *laserscans_type; /* ld19.LaserScans */
    PyObject *empty_laserscans;
    int64_t bins;
    double angle_min;
    double sign; /* 1: counter-clockwise bins, -1: clockwise */
    double *best; /* bins doubles: ld_bin's scratch */
    uint8_t *records;
    Py_ssize_t records_cap;
    int busy;
    int ready;
} NativeStream;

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
 * NativeStream(limits, config, sectors, scan_type, laserscans_type, empty_laserscans, bins, angle_min):
 * limits = (max_speed, samples_per_second); config = (limit, max_gap_ms, max_gap_units, mirrored, shift,
 * range_min, range_max, body_radius, min_intensity, near_filter, include_incomplete, tx_time, host_window);
 * sectors = a sequence of (start, width) pairs in radians. Built by ld19.stream, which validates every value.
 */
static int
NativeStream_init(NativeStream *self, PyObject *args, PyObject *kwds)
{
    PyObject *limits, *config, *sectors, *scan_type, *laserscans_type, *empty;
    long long bins;
    double angle_min, sign = 1.0;
    static char *kwlist[] = {"limits", "config",    "sectors", "scan_type", "laserscans_type", "empty_laserscans",
                             "bins",   "angle_min", "sign",    NULL};
    if (self->ready) {
        PyErr_SetString(PyExc_RuntimeError, "NativeStream is already initialised");
        return -1;
    }
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O!O!OOOOLd|d:NativeStream", kwlist, &PyTuple_Type,
                                     &limits, &PyTuple_Type, &config, &sectors, &scan_type, &laserscans_type, &empty,
                                     &bins, &angle_min, &sign)) {
        return -1;
    }
    ld_config cfg;
    memset(&cfg, 0, sizeof cfg);
    long long limit;
    if (get_limits(limits, &cfg.limits) < 0 ||
        !PyArg_ParseTuple(config, "Lddpddddippdd", &limit, &cfg.max_gap_ms, &cfg.max_gap_units, &cfg.mirrored,
                          &cfg.shift, &cfg.range_min, &cfg.range_max, &cfg.body_radius, &cfg.min_intensity,
                          &cfg.near_filter, &cfg.include_incomplete, &cfg.tx_time, &cfg.host_window)) {
        return -1;
    }
    if (limit < 1 || limit > (1 << 24) || bins < 1 || bins > (1 << 20) || !(cfg.host_window > 0.0)) {
        PyErr_SetString(PyExc_ValueError, "NativeStream: limit, bins or host_window out of range");
        return -1;
    }
    cfg.limit = limit;
    PyObject *seq = PySequence_Fast(sectors, "sectors must be a sequence of (start, width) pairs");
    if (seq == NULL) {
        return -1;
    }
    Py_ssize_t ns = PySequence_Fast_GET_SIZE(seq);
    self->sectors = PyMem_Malloc((size_t)(2 * ns + 1) * sizeof(double));
    self->best = PyMem_Malloc((size_t)bins * sizeof(double));
    if (self->sectors == NULL || self->best == NULL) {
        Py_DECREF(seq);
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t q = 0; q < ns; q++) {
        if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, q), "dd", &self->sectors[2 * q],
                              &self->sectors[2 * q + 1])) {
            Py_DECREF(seq);
            return -1;
        }
    }
    Py_DECREF(seq);
    cfg.n_sectors = (int)ns;
    cfg.sectors = self->sectors;
    memset(&self->dec, 0, sizeof self->dec);
    self->dec.limits = cfg.limits;
    if (ld_assembler_init(&self->asm_, &cfg) < 0) {
        PyErr_NoMemory();
        return -1;
    }
    self->ready = 1;
    self->bins = bins;
    self->angle_min = angle_min;
    self->sign = sign < 0.0 ? -1.0 : 1.0;
    Py_INCREF(scan_type);
    Py_INCREF(laserscans_type);
    Py_INCREF(empty);
    self->scan_type = scan_type;
    self->laserscans_type = laserscans_type;
    self->empty_laserscans = empty;
    return 0;
}

static PyObject *
copy_array(const void *src, npy_intp n, int typenum)
{
    PyObject *arr = PyArray_SimpleNew(1, &n, typenum);
    if (arr == NULL) {
        return NULL;
    }
    memcpy(PyArray_DATA((PyArrayObject *)arr), src, (size_t)n * PyArray_ITEMSIZE((PyArrayObject *)arr));
    PyArray_CLEARFLAGS((PyArrayObject *)arr, NPY_ARRAY_WRITEABLE);
    return arr;
}

static int
grow(collector *c, int64_t bins)
{
    if (c->count < c->cap) {
        return 0;
    }
    Py_ssize_t cap = c->cap ? 2 * c->cap : 4;
    if (c->bins_mode) {
        float *r = PyMem_Realloc(c->ranges, (size_t)(cap * bins) * sizeof(float));
        if (r == NULL) {
            return -1;
        }
        c->ranges = r;
        float *i = PyMem_Realloc(c->intens, (size_t)(cap * bins) * sizeof(float));
        if (i == NULL) {
            return -1;
        }
        c->intens = i;
        ld_scan_info *f = PyMem_Realloc(c->infos, (size_t)cap * sizeof *f);
        if (f == NULL) {
            return -1;
        }
        c->infos = f;
        double *a0 = PyMem_Realloc(c->first_angle, (size_t)cap * sizeof *a0);
        if (a0 == NULL) {
            return -1;
        }
        c->first_angle = a0;
    }
    else {
        closed_scan *s = PyMem_Realloc(c->scans, (size_t)cap * sizeof *s);
        if (s == NULL) {
            return -1;
        }
        c->scans = s;
    }
    c->cap = cap;
    return 0;
}

typedef struct {
    NativeStream *self;
    collector *c;
} emit_ctx;

static int
emit(void *ctx_, const ld_assembler *a, const ld_scan_info *info)
{
    emit_ctx *ctx = ctx_;
    collector *c = ctx->c;
    int64_t bins = ctx->self->bins;
    if (grow(c, bins) < 0) {
        PyErr_NoMemory();
        return -1;
    }
    if (c->bins_mode) {
        ld_bin(a->angle, a->range, a->inten, info->n, ctx->self->angle_min, bins, ctx->self->sign,
               c->ranges + c->count * bins, c->intens + c->count * bins, ctx->self->best);
        c->first_angle[c->count] = a->angle[0];
        c->infos[c->count++] = *info;
        return 0;
    }
    closed_scan *s = &c->scans[c->count];
    npy_intp n = (npy_intp)info->n;
    s->arrays[0] = copy_array(a->angle, n, NPY_FLOAT64);
    s->arrays[1] = copy_array(a->range, n, NPY_FLOAT64);
    s->arrays[2] = copy_array(a->inten, n, NPY_UINT8);
    s->arrays[3] = copy_array(a->time, n, NPY_FLOAT64);
    s->arrays[4] = copy_array(a->native, n, NPY_FLOAT64);
    s->arrays[5] = copy_array(a->dist, n, NPY_UINT16);
    s->arrays[6] = copy_array(a->flags, n, NPY_UINT8);
    s->info = *info;
    c->count++;
    for (int k = 0; k < SCAN_ARRAYS; k++) {
        if (s->arrays[k] == NULL) {
            return -1;
        }
    }
    return 0;
}

static void
collector_free(collector *c)
{
    if (!c->bins_mode) {
        for (Py_ssize_t i = 0; i < c->count; i++) {
            for (int k = 0; k < SCAN_ARRAYS; k++) {
                Py_XDECREF(c->scans[i].arrays[k]);
            }
        }
    }
    PyMem_Free(c->scans);
    PyMem_Free(c->ranges);
    PyMem_Free(c->intens);
    PyMem_Free(c->infos);
    PyMem_Free(c->first_angle);
}

/* The current clock offset (host minus device, s) as a Python float, or None before any host time. */
static PyObject *
offset_object(const ld_assembler *a)
{
    if (a->host_len == 0) {
        Py_RETURN_NONE;
    }
    return PyFloat_FromDouble(a->host_val[a->host_head]);
}

/* The call's Scan objects, all with the clock offset offset (a float or None; a new reference, consumed). */
static PyObject *
build_scans(NativeStream *self, collector *c, PyObject *offset)
{
    PyObject *list = c->count == 0 ? PyList_New(0) : NULL;
    if (list != NULL || offset == NULL) {
        Py_XDECREF(offset);
        return list;
    }
    list = PyList_New(c->count);
    PyObject *rmin = PyFloat_FromDouble(self->asm_.cfg.range_min);
    PyObject *rmax = PyFloat_FromDouble(self->asm_.cfg.range_max);
    if (list == NULL || rmin == NULL || rmax == NULL) {
        goto fail;
    }
    for (Py_ssize_t i = 0; i < c->count; i++) {
        closed_scan *s = &c->scans[i];
        PyObject *args[16];
        for (int k = 0; k < SCAN_ARRAYS; k++) {
            args[k] = s->arrays[k];
        }
        args[7] = PyFloat_FromDouble(s->info.start_time);
        args[8] = PyFloat_FromDouble(s->info.duration);
        args[9] = PyFloat_FromDouble(s->info.frequency);
        args[10] = PyBool_FromLong(s->info.complete);
        args[11] = PyLong_FromLongLong(s->info.lost);
        args[12] = offset;
        args[13] = rmin;
        args[14] = rmax;
        args[15] = self->asm_.cfg.mirrored ? Py_True : Py_False;
        PyObject *scan = NULL;
        if (args[7] && args[8] && args[9] && args[11]) {
            scan = PyObject_Vectorcall(self->scan_type, args, 16, NULL);
        }
        for (int k = 7; k < 12; k++) {
            Py_XDECREF(args[k]);
        }
        if (scan == NULL) {
            goto fail;
        }
        PyList_SET_ITEM(list, i, scan);
    }
    Py_DECREF(offset);
    Py_DECREF(rmin);
    Py_DECREF(rmax);
    return list;
fail:
    Py_XDECREF(offset);
    Py_XDECREF(rmin);
    Py_XDECREF(rmax);
    Py_XDECREF(list);
    return NULL;
}

static PyObject *
new_f64(npy_intp n, double **data)
{
    PyObject *arr = PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    if (arr != NULL) {
        *data = PyArray_DATA((PyArrayObject *)arr);
    }
    return arr;
}

static void
free_rows(PyObject *capsule)
{
    PyMem_Free(PyCapsule_GetPointer(capsule, NULL));
}

/* A float32 array of dims over the collected rows *rows, which it takes over (trimmed to size; *rows becomes
 * NULL): the rows are not copied. NULL with the error set on failure (*rows is then still the caller's). */
static PyObject *
adopt_rows(float **rows, const npy_intp *dims)
{
    float *data = PyMem_Realloc(*rows, (size_t)(dims[0] * dims[1]) * sizeof(float));
    if (data == NULL) {
        return PyErr_NoMemory();
    }
    *rows = data;
    PyObject *capsule = PyCapsule_New(data, NULL, free_rows);
    if (capsule == NULL) {
        return NULL;
    }
    PyObject *arr = PyArray_SimpleNewFromData(2, dims, NPY_FLOAT32, data);
    if (arr == NULL) {
        PyCapsule_SetDestructor(capsule, NULL); /* the collector still frees the rows */
        Py_DECREF(capsule);
        return NULL;
    }
    *rows = NULL; /* from here the capsule owns them, whether or not it becomes the base (it is released on error) */
    if (PyArray_SetBaseObject((PyArrayObject *)arr, capsule) < 0) {
        Py_DECREF(arr);
        return NULL;
    }
    return arr;
}

static PyObject *
build_laserscans(NativeStream *self, collector *c)
{
    if (c->count == 0) {
        Py_INCREF(self->empty_laserscans);
        return self->empty_laserscans;
    }
    npy_intp n = (npy_intp)c->count, dims[2] = {n, (npy_intp)self->bins};
    double offset = self->asm_.host_len ? self->asm_.host_val[self->asm_.host_head] : 0.0;
    double *stamp, *tinc, *stime;
    PyObject *a_stamp = new_f64(n, &stamp), *a_tinc = new_f64(n, &tinc), *a_stime = new_f64(n, &stime);
    PyObject *ranges = adopt_rows(&c->ranges, dims), *intens = adopt_rows(&c->intens, dims);
    PyObject *a_lost = PyArray_SimpleNew(1, &n, NPY_INT64);
    PyObject *result = NULL;
    if (a_stamp && a_tinc && a_stime && ranges && intens && a_lost) {
        int64_t *lost = PyArray_DATA((PyArrayObject *)a_lost);
        for (npy_intp i = 0; i < n; i++) {
            const ld_scan_info *f = &c->infos[i];
            double delay;
            ld_bin_timing(c->first_angle[i], f->frequency, self->asm_.cfg.mirrored, self->angle_min, self->bins,
                          self->sign, &delay, &tinc[i], &stime[i]);
            stamp[i] = f->start_time + delay + offset;
            lost[i] = f->lost;
        }
        double inc = self->sign * (2.0 * M_PI / (double)self->bins);
        PyObject *fixed[5] = {
            PyFloat_FromDouble(self->angle_min), PyFloat_FromDouble(self->angle_min + (double)(self->bins - 1) * inc),
            PyFloat_FromDouble(inc), PyFloat_FromDouble(self->asm_.cfg.range_min),
            PyFloat_FromDouble(self->asm_.cfg.range_max)};
        if (fixed[0] && fixed[1] && fixed[2] && fixed[3] && fixed[4]) {
            PyObject *args[11] = {a_stamp, fixed[0], fixed[1], fixed[2], a_tinc, a_stime,
                                  fixed[3], fixed[4], ranges,   intens,   a_lost};
            result = PyObject_Vectorcall(self->laserscans_type, args, 11, NULL);
        }
        for (int k = 0; k < 5; k++) {
            Py_XDECREF(fixed[k]);
        }
    }
    Py_XDECREF(a_stamp);
    Py_XDECREF(a_tinc);
    Py_XDECREF(a_stime);
    Py_XDECREF(ranges);
    Py_XDECREF(intens);
    Py_XDECREF(a_lost);
    return result;
}

static int
host_type_error(PyObject *obj)
{
    PyObject *name = PyType_GetName(Py_TYPE(obj));
    if (name != NULL) {
        PyErr_Format(PyExc_TypeError, "host_time must be a real number of seconds or None, got %U", name);
        Py_DECREF(name);
    }
    return -1;
}

/* host_time: None (no sample) or a finite real number of seconds, checked as the pure backend checks it. */
static int
parse_host_time(PyObject *obj, int *has, double *value)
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
            PyErr_Format(PyExc_ValueError, "host_time=%U must be a finite time in seconds (or None)", r);
            Py_DECREF(r);
        }
        return -1;
    }
    *has = 1;
    *value = v;
    return 0;
}

/* Parse (data, host_time=None) of a METH_FASTCALL | METH_KEYWORDS call. */
static int
parse_call(const char *name, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, PyObject **data,
           PyObject **host)
{
    Py_ssize_t nkw = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
    *host = NULL;
    if (nargs < 1 || nargs + nkw > 2 || nargs > 2) {
        PyErr_Format(PyExc_TypeError, "%s() takes data and an optional host_time", name);
        return -1;
    }
    *data = args[0];
    if (nargs == 2) {
        *host = args[1];
    }
    if (nkw == 1) {
        PyObject *key = PyTuple_GET_ITEM(kwnames, 0);
        if (!PyUnicode_Check(key) || PyUnicode_CompareWithASCIIString(key, "host_time") != 0) {
            PyErr_Format(PyExc_TypeError, "%s() got an unexpected keyword argument %R", name, key);
            return -1;
        }
        *host = args[nargs];
    }
    return 0;
}

static int
ensure_records(NativeStream *self, Py_ssize_t count)
{
    if (count <= self->records_cap) {
        return 0;
    }
    Py_ssize_t cap = count > 2 * self->records_cap ? count : 2 * self->records_cap;
    uint8_t *r = PyMem_Realloc(self->records, (size_t)cap * LD_RECORD_SIZE);
    if (r == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    self->records = r;
    self->records_cap = cap;
    return 0;
}

/* Push count records through the assembler into ctx's collector; returns 0, or -1 with the error set. */
static int
push_records(NativeStream *self, emit_ctx *ctx, const uint8_t *records, Py_ssize_t count)
{
    for (Py_ssize_t k = 0; k < count; k++) {
        if (ld_push(&self->asm_, records + k * LD_RECORD_SIZE, emit, ctx) < 0) {
            return -1;
        }
    }
    return 0;
}

/* The call's result from what it collected, after sampling the host clock if packets came (before: the packet
 * count when the call began). */
static PyObject *
finish(NativeStream *self, collector *c, int64_t before, int has_host, double host)
{
    if (has_host && self->asm_.packets > before) {
        ld_host_update(&self->asm_, ld_last_arrival(&self->asm_), host);
    }
    return c->bins_mode ? build_laserscans(self, c) : build_scans(self, c, offset_object(&self->asm_));
}

/* Push count records through the assembler, sample the host clock, and build the call's result. */
static PyObject *
assemble(NativeStream *self, const uint8_t *records, Py_ssize_t count, int has_host, double host, int bins_mode)
{
    collector c;
    memset(&c, 0, sizeof c);
    c.bins_mode = bins_mode;
    emit_ctx ctx = {self, &c};
    int64_t before = self->asm_.packets;
    PyObject *result = push_records(self, &ctx, records, count) < 0 ? NULL : finish(self, &c, before, has_host, host);
    collector_free(&c);
    return result;
}

/* Decode and assemble data a slice at a time, so the slice's records are still in cache when they are pushed. */
static PyObject *
decode_and_assemble(NativeStream *self, const Py_buffer *view, int has_host, double host, int bins_mode)
{
    collector c;
    memset(&c, 0, sizeof c);
    c.bins_mode = bins_mode;
    emit_ctx ctx = {self, &c};
    int64_t before = self->asm_.packets;
    PyObject *result = NULL;
    for (Py_ssize_t at = 0; at < view->len || at == 0; at += FEED_SLICE) {
        Py_buffer slice = *view;
        slice.buf = (char *)view->buf + at;
        slice.len = view->len - at < FEED_SLICE ? view->len - at : FEED_SLICE;
        if (ensure_records(self, ld_decode_bound(&self->dec, slice.len)) < 0) {
            goto done;
        }
        ptrdiff_t count = decode(&self->dec, &slice, self->records);
        if (push_records(self, &ctx, self->records, count) < 0) {
            goto done;
        }
    }
    result = finish(self, &c, before, has_host, host);
done:
    collector_free(&c);
    return result;
}

static PyObject *
stream_feed(NativeStream *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, int bins_mode)
{
    PyObject *data, *host_obj;
    const char *name = bins_mode ? "feed_laserscans" : "feed";
    int has_host;
    double host = 0.0;
    Py_buffer view;
    if (parse_call(name, args, nargs, kwnames, &data, &host_obj) < 0 ||
        parse_host_time(host_obj, &has_host, &host) < 0) {
        return NULL;
    }
    if (self->busy) {
        return PyErr_Format(PyExc_RuntimeError, BUSY_ERROR, name);
    }
    if (get_bytes(data, &view) < 0) {
        return NULL;
    }
    self->busy = 1;
    PyObject *result = decode_and_assemble(self, &view, has_host, host, bins_mode);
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
    if (parse_call(name, args, nargs, kwnames, &packets, &host_obj) < 0) {
        return NULL;
    }
    if (!PyArray_Check(packets) || !PyArray_EquivTypes(PyArray_DESCR((PyArrayObject *)packets), packet_descr) ||
        PyArray_NDIM((PyArrayObject *)packets) != 1) {
        PyErr_SetString(PyExc_TypeError,
                        "packets must be a 1-D numpy array of ld19.PACKET_DTYPE (from Decoder.feed / ld19.decode)");
        return NULL;
    }
    if (parse_host_time(host_obj, &has_host, &host) < 0) {
        return NULL;
    }
    if (self->busy) {
        return PyErr_Format(PyExc_RuntimeError, BUSY_ERROR, name);
    }
    PyArrayObject *arr = PyArray_GETCONTIGUOUS((PyArrayObject *)packets);
    if (arr == NULL) {
        return NULL;
    }
    self->busy = 1;
    PyObject *result = assemble(self, PyArray_DATA(arr), PyArray_DIM(arr, 0), has_host, host, bins_mode);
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
        return PyErr_Format(PyExc_RuntimeError, BUSY_ERROR, "flush()");
    }
    collector c;
    memset(&c, 0, sizeof c);
    emit_ctx ctx = {self, &c};
    PyObject *result = NULL;
    self->busy = 1;
    /* The scan flushed carries the estimate from before the clock is forgotten. */
    PyObject *offset = offset_object(&self->asm_);
    if (offset != NULL && ld_flush(&self->asm_, emit, &ctx) == 0) {
        result = build_scans(self, &c, offset);
    }
    else {
        Py_XDECREF(offset);
    }
    collector_free(&c);
    self->busy = 0;
    return result;
}

static PyObject *
NativeStream_get_pending(NativeStream *self, void *Py_UNUSED(closure))
{
    return PyBytes_FromStringAndSize((const char *)self->dec.pending, self->dec.pending_len);
}

static PyObject *
NativeStream_get_last_health(NativeStream *self, void *Py_UNUSED(closure))
{
    return frame_or_none(self->dec.has_health, self->dec.last_health, LD_HEALTH_LEN);
}

static PyObject *
NativeStream_get_last_info(NativeStream *self, void *Py_UNUSED(closure))
{
    return frame_or_none(self->dec.has_info, self->dec.last_info, LD_DEVICE_INFO_LEN);
}

static PyObject *
NativeStream_get_clock_offset(NativeStream *self, void *Py_UNUSED(closure))
{
    return offset_object(&self->asm_);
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
     "feed(data, host_time=None)\n--\n\nDecode and assemble data; return the scans it closes."},
    {"feed_laserscans", (PyCFunction)(void (*)(void))NativeStream_feed_laserscans, METH_FASTCALL | METH_KEYWORDS,
     "feed_laserscans(data, host_time=None)\n--\n\nLike feed, but return the scans binned as LaserScans."},
    {"push", (PyCFunction)(void (*)(void))NativeStream_push, METH_FASTCALL | METH_KEYWORDS,
     "push(packets, host_time=None)\n--\n\nAssemble a PACKET_DTYPE array; return the scans it closes."},
    {"push_laserscans", (PyCFunction)(void (*)(void))NativeStream_push_laserscans, METH_FASTCALL | METH_KEYWORDS,
     "push_laserscans(packets, host_time=None)\n--\n\nLike push, but return LaserScans."},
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

static PyType_Spec NativeStream_spec = {
    .name = "ld19._native.NativeStream",
    .basicsize = sizeof(NativeStream),
    .itemsize = 0,
    .flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .slots = NativeStream_slots,
};

/* ------------------------------------------------------------------------------------------------------------ */

/* Check that PACKET_DTYPE has the layout the cores read and write, so a change in protocol.py cannot go unnoticed. */
static int
check_layout(PyObject *dtype)
{
    static const struct {
        const char *name;
        long offset;
    } fields[] = {
        {"speed", 0}, {"start_angle", 2}, {"end_angle", 4}, {"timestamp", 6}, {"distance", 8}, {"intensity", 32},
    };
    if (!PyArray_DescrCheck(dtype) || PyDataType_ELSIZE((PyArray_Descr *)dtype) != LD_RECORD_SIZE) {
        PyErr_Format(PyExc_ImportError, "ld19._native: PACKET_DTYPE is not a %d-byte numpy dtype", LD_RECORD_SIZE);
        return -1;
    }
    PyObject *dict = PyObject_GetAttrString(dtype, "fields");
    if (dict == NULL) {
        return -1;
    }
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++) {
        PyObject *entry = PyMapping_GetItemString(dict, fields[i].name);
        long offset = -1;
        if (entry != NULL && PyTuple_Check(entry) && PyTuple_GET_SIZE(entry) >= 2) {
            offset = PyLong_AsLong(PyTuple_GET_ITEM(entry, 1));
        }
        Py_XDECREF(entry);
        if (offset != fields[i].offset) {
            Py_DECREF(dict);
            PyErr_Clear();
            PyErr_Format(PyExc_ImportError, "ld19._native: PACKET_DTYPE field %s is not at offset %ld",
                         fields[i].name, fields[i].offset);
            return -1;
        }
    }
    Py_DECREF(dict);
    return 0;
}

/* bin_min(angle, range, intensity, angle_min, bins, sign=1.0): ld_bin on one scan's arrays (ld19._reference.bin_min). */
static PyObject *
native_bin_min(PyObject *Py_UNUSED(module), PyObject *args)
{
    PyObject *angle_obj, *range_obj, *inten_obj;
    double angle_min, sign = 1.0;
    long long bins;
    if (!PyArg_ParseTuple(args, "OOOdL|d:bin_min", &angle_obj, &range_obj, &inten_obj, &angle_min, &bins, &sign)) {
        return NULL;
    }
    if (bins < 1 || bins > (1 << 20)) {
        PyErr_SetString(PyExc_ValueError, "bins must be 1..2**20");
        return NULL;
    }
    PyArrayObject *angle = (PyArrayObject *)PyArray_FROMANY(angle_obj, NPY_FLOAT64, 1, 1, NPY_ARRAY_IN_ARRAY);
    PyArrayObject *range = (PyArrayObject *)PyArray_FROMANY(range_obj, NPY_FLOAT64, 1, 1, NPY_ARRAY_IN_ARRAY);
    PyArrayObject *inten = (PyArrayObject *)PyArray_FROMANY(inten_obj, NPY_UINT8, 1, 1, NPY_ARRAY_IN_ARRAY);
    npy_intp dim = (npy_intp)bins;
    PyObject *ranges = NULL, *intens = NULL, *result = NULL;
    double *best = PyMem_Malloc((size_t)bins * sizeof(double));
    if (angle == NULL || range == NULL || inten == NULL || best == NULL) {
        goto done;
    }
    npy_intp n = PyArray_DIM(angle, 0);
    if (PyArray_DIM(range, 0) != n || PyArray_DIM(inten, 0) != n) {
        PyErr_SetString(PyExc_ValueError, "angle, range and intensity must have the same length");
        goto done;
    }
    ranges = PyArray_SimpleNew(1, &dim, NPY_FLOAT32);
    intens = PyArray_SimpleNew(1, &dim, NPY_FLOAT32);
    if (ranges != NULL && intens != NULL) {
        ld_bin(PyArray_DATA(angle), PyArray_DATA(range), PyArray_DATA(inten), n, angle_min, bins,
               sign < 0.0 ? -1.0 : 1.0, PyArray_DATA((PyArrayObject *)ranges), PyArray_DATA((PyArrayObject *)intens), best);
        result = PyTuple_Pack(2, ranges, intens);
    }
done:
    if (best == NULL && !PyErr_Occurred()) {
        PyErr_NoMemory();
    }
    PyMem_Free(best);
    Py_XDECREF(angle);
    Py_XDECREF(range);
    Py_XDECREF(inten);
    Py_XDECREF(ranges);
    Py_XDECREF(intens);
    return result;
}

static PyMethodDef native_functions[] = {
    {"bin_min", native_bin_min, METH_VARARGS,
     "bin_min(angle, range, intensity, angle_min, bins, sign=1.0)\n--\n\nFixed-bin minimum of one scan: (ranges, intensities)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef native_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "ld19._native",
    .m_doc = "The C backend of ld19 (NativeCore, NativeStream, bin_min); see ld19.decoder for the backend choice.",
    .m_size = -1,
    .m_methods = native_functions,
};

static int
add_type(PyObject *module, PyType_Spec *spec)
{
    PyObject *type = PyType_FromSpec(spec);
    const char *name = strrchr(spec->name, '.') + 1;
    if (type == NULL || PyModule_AddObject(module, name, type) < 0) {
        Py_XDECREF(type);
        return -1;
    }
    return 0;
}

PyMODINIT_FUNC
PyInit__native(void)
{
    import_array();

    PyObject *protocol = PyImport_ImportModule("ld19.protocol");
    if (protocol == NULL) {
        return NULL;
    }
    PyObject *dtype = PyObject_GetAttrString(protocol, "PACKET_DTYPE");
    Py_DECREF(protocol);
    if (dtype == NULL) {
        return NULL;
    }
    if (check_layout(dtype) < 0) {
        Py_DECREF(dtype);
        return NULL;
    }
    PyObject *module = PyModule_Create(&native_module);
    if (module == NULL || add_type(module, &NativeCore_spec) < 0 || add_type(module, &NativeStream_spec) < 0) {
        Py_XDECREF(module);
        Py_DECREF(dtype);
        return NULL;
    }
    ld_frames_init();
    Py_XSETREF(packet_descr, (PyArray_Descr *)dtype);
    return module;
}
