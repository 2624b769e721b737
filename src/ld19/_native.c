/*
 * ld19._native: the C decoder core (NativeCore), a drop-in for ld19._pure.PureCore.
 *
 * The scanning rule is the one documented in _pure.py: at the current position, take a complete frame with a
 * known type byte (0x2C packet, 0xE0 health, 0x0F device info) and a good CRC and jump past it; stop and keep
 * the bytes if they could still become such a frame; otherwise slide one byte (counting a CRC error when a
 * complete candidate failed its CRC). Every decision depends only on the bytes of the candidate frame, so the
 * result does not depend on how the stream is cut into chunks.
 *
 * Speed comes from three things:
 *   - the CRC is computed with one 256-entry table per byte position ("slicing-by-47"): CRC-8 with init 0 and no
 *     xorout is linear, so crc(frame) is the XOR of T[len-1-i][frame[i]] over i. The 47 look-ups are independent
 *     (no byte-to-byte dependency chain), so the CPU overlaps them instead of waiting on each load in turn;
 *   - an aligned fast path: after a good packet the next one is tried right where it should start;
 *   - memchr() to find the next 0x54 header when the stream is not aligned.
 * Packets are written straight into the numpy output array (ld19.protocol.PACKET_DTYPE); no Python object is
 * created per packet. Large inputs are scanned with the GIL released.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <stdint.h>
#include <string.h>

#define HEADER 0x54
#define VER_LEN 0x2C
#define HEALTH_TYPE 0xE0
#define DEVICE_INFO_TYPE 0x0F

#define PACKET_LEN 47
#define HEALTH_LEN 4
#define DEVICE_INFO_LEN 23
#define POINTS 12
#define OUT_ITEMSIZE 44 /* PACKET_DTYPE: 4 x u16, 12 x u16 distance, 12 x u8 intensity */

/* Inputs at least this long are scanned with the GIL released (below it, releasing costs more than it gives). */
#define NOGIL_MIN 8192

/*
 * CRC tables: crc_table[k][x] is the CRC-8 (poly 0x4D, MSB first, init 0) of the byte x followed by k zero
 * bytes. Filled once at module import (with the GIL held) and read-only afterwards.
 */
static uint8_t crc_table[PACKET_LEN][256];

/* Frame length for each type byte after the header; 0 = not a frame type. Read-only after import. */
static uint8_t frame_length[256];

static PyArray_Descr *packet_descr; /* ld19.protocol.PACKET_DTYPE, one reference held by the module */

static void
init_tables(void)
{
    for (int x = 0; x < 256; x++) {
        unsigned crc = (unsigned)x;
        for (int bit = 0; bit < 8; bit++) {
            crc = (crc & 0x80) ? ((crc << 1) ^ 0x4D) & 0xFF : (crc << 1) & 0xFF;
        }
        crc_table[0][x] = (uint8_t)crc;
    }
    /* Appending a zero byte to a message whose CRC is c gives CRC table[0][c]. */
    for (int k = 1; k < PACKET_LEN; k++) {
        for (int x = 0; x < 256; x++) {
            crc_table[k][x] = crc_table[0][crc_table[k - 1][x]];
        }
    }
    memset(frame_length, 0, sizeof frame_length);
    frame_length[VER_LEN] = PACKET_LEN;
    frame_length[HEALTH_TYPE] = HEALTH_LEN;
    frame_length[DEVICE_INFO_TYPE] = DEVICE_INFO_LEN;
}

/* CRC-8 of a frame of len bytes (len <= 47). A good frame, CRC byte included, gives 0. */
static inline unsigned
frame_crc(const uint8_t *p, int len)
{
    /* Several accumulators so the XORs form a shallow tree rather than one long chain. */
    unsigned a = 0, b = 0, c = 0, d = 0;
    int i = 0;
    for (; i + 4 <= len; i += 4) {
        a ^= crc_table[len - 1 - i][p[i]];
        b ^= crc_table[len - 2 - i][p[i + 1]];
        c ^= crc_table[len - 3 - i][p[i + 2]];
        d ^= crc_table[len - 4 - i][p[i + 3]];
    }
    for (; i < len; i++) {
        a ^= crc_table[len - 1 - i][p[i]];
    }
    return a ^ b ^ c ^ d;
}

/* The 47-byte case with a constant length, so the compiler unrolls it and folds the table offsets. */
static inline unsigned
packet_crc(const uint8_t *p)
{
    return frame_crc(p, PACKET_LEN);
}

/* Convert one 47-byte wire packet to one 44-byte PACKET_DTYPE record. Both layouts are little-endian, so this is
 * a pure byte shuffle, correct on any host byte order. */
static inline void
emit_packet(uint8_t *o, const uint8_t *w)
{
    memcpy(o, w + 2, 4);     /* speed, start_angle */
    memcpy(o + 4, w + 42, 4); /* end_angle, timestamp */
    for (int i = 0; i < POINTS; i++) {
        o[8 + 2 * i] = w[6 + 3 * i];
        o[9 + 2 * i] = w[7 + 3 * i];
        o[8 + 2 * POINTS + i] = w[8 + 3 * i];
    }
}

/* What one scan found; merged into the NativeCore by the caller (with the GIL held). */
typedef struct {
    Py_ssize_t packets;
    Py_ssize_t crc_errors;
    Py_ssize_t bytes_skipped;
    Py_ssize_t health_frames;
    Py_ssize_t info_frames;
    const uint8_t *last_health; /* start of the last good health frame in the scanned buffer, or NULL */
    const uint8_t *last_info;   /* same for device-info frames */
    uint8_t *out;               /* next free record of the output array */
} scan_state;

/*
 * Scan buf[pos:n], deciding every position below `limit` (limit <= n); frames that start below limit may extend
 * up to n. Returns the position where scanning stopped: >= limit when every position below limit was decided,
 * or < limit at a candidate frame that needs bytes beyond n (to be kept for the next call).
 * Touches no Python object: safe to call without the GIL.
 */
static Py_ssize_t
scan(const uint8_t *buf, Py_ssize_t n, Py_ssize_t pos, Py_ssize_t limit, scan_state *st)
{
    uint8_t *out = st->out;
    Py_ssize_t packets = 0, skipped = 0, crc_errors = 0;

    while (pos < limit) {
        /* Aligned fast path: a run of back-to-back good packets. */
        while (pos < limit && n - pos >= PACKET_LEN && buf[pos] == HEADER && buf[pos + 1] == VER_LEN &&
               packet_crc(buf + pos) == 0) {
            emit_packet(out, buf + pos);
            out += OUT_ITEMSIZE;
            packets++;
            pos += PACKET_LEN;
        }
        if (pos >= limit) {
            break;
        }
        const uint8_t *h = memchr(buf + pos, HEADER, (size_t)(limit - pos));
        if (h == NULL) {
            skipped += limit - pos;
            pos = limit;
            break;
        }
        Py_ssize_t j = h - buf;
        skipped += j - pos;
        pos = j;
        if (j + 1 >= n) {
            break; /* a lone header byte at the end: wait for its type byte */
        }
        int len = frame_length[buf[j + 1]];
        if (len == 0) {
            skipped++;
            pos = j + 1;
            continue;
        }
        if (j + len > n) {
            break; /* a candidate frame that is not complete yet */
        }
        if (frame_crc(buf + j, len) != 0) {
            crc_errors++;
            skipped++;
            pos = j + 1;
            continue;
        }
        if (len == PACKET_LEN) {
            emit_packet(out, buf + j);
            out += OUT_ITEMSIZE;
            packets++;
        }
        else if (len == HEALTH_LEN) {
            st->health_frames++;
            st->last_health = buf + j;
        }
        else {
            st->info_frames++;
            st->last_info = buf + j;
        }
        pos = j + len;
    }
    st->out = out;
    st->packets += packets;
    st->bytes_skipped += skipped;
    st->crc_errors += crc_errors;
    return pos;
}

/* ------------------------------------------------------------------------------------------------------------ */

typedef struct {
    PyObject_HEAD
    long long bytes_fed;
    long long packets;
    long long crc_errors;
    long long bytes_skipped;
    long long health_frames;
    long long info_frames;
    PyObject *last_health; /* bytes or NULL (read as None) */
    PyObject *last_info;
    int busy;              /* a feed() is running on this core (guards against re-entrant / threaded use) */
    Py_ssize_t pending_len;
    uint8_t pending[PACKET_LEN];
} NativeCore;

static int
NativeCore_init(NativeCore *self, PyObject *args, PyObject *kwds)
{
    static char *kwlist[] = {NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, ":NativeCore", kwlist)) {
        return -1;
    }
    self->bytes_fed = self->packets = self->crc_errors = 0;
    self->bytes_skipped = self->health_frames = self->info_frames = 0;
    Py_CLEAR(self->last_health);
    Py_CLEAR(self->last_info);
    self->pending_len = 0;
    return 0;
}

static int
NativeCore_traverse(NativeCore *self, visitproc visit, void *arg)
{
    Py_VISIT(Py_TYPE(self));
    Py_VISIT(self->last_health);
    Py_VISIT(self->last_info);
    return 0;
}

static int
NativeCore_clear(NativeCore *self)
{
    Py_CLEAR(self->last_health);
    Py_CLEAR(self->last_info);
    return 0;
}

static void
NativeCore_dealloc(NativeCore *self)
{
    PyTypeObject *tp = Py_TYPE(self);
    PyObject_GC_UnTrack(self);
    NativeCore_clear(self);
    tp->tp_free((PyObject *)self);
    Py_DECREF(tp);
}

/* Shrink a freshly made 1-D array to `count` records (it has no other reference yet). */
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

static PyObject *
NativeCore_feed(NativeCore *self, PyObject *data)
{
    Py_buffer view;
    PyObject *copy = NULL; /* bytes(data), only for buffers that are not C-contiguous */
    PyArrayObject *arr = NULL;

    if (self->busy) {
        PyErr_SetString(PyExc_RuntimeError,
                        "NativeCore.feed() called while another feed() on the same decoder is running "
                        "(a decoder is for one stream: feed it from one thread at a time)");
        return NULL;
    }
    if (PyObject_GetBuffer(data, &view, PyBUF_SIMPLE) < 0) {
        if (!PyErr_ExceptionMatches(PyExc_BufferError)) {
            return NULL;
        }
        /* A non-contiguous buffer (e.g. a strided memoryview): take its bytes, as PureCore's bytes(data) does. */
        PyErr_Clear();
        copy = PyBytes_FromObject(data);
        if (copy == NULL || PyObject_GetBuffer(copy, &view, PyBUF_SIMPLE) < 0) {
            Py_XDECREF(copy);
            return NULL;
        }
    }
    self->busy = 1;

    const uint8_t *src = (const uint8_t *)view.buf;
    const Py_ssize_t n = view.len;
    const Py_ssize_t p = self->pending_len;
    /* Upper bound on the packets this call can complete: every byte in a packet. */
    npy_intp bound = (npy_intp)((p + n) / PACKET_LEN);

    Py_INCREF(packet_descr); /* PyArray_NewFromDescr steals a reference */
    arr = (PyArrayObject *)PyArray_NewFromDescr(&PyArray_Type, packet_descr, 1, &bound, NULL, NULL, 0,
                                                NULL);
    if (arr == NULL) {
        goto fail;
    }

    scan_state st;
    memset(&st, 0, sizeof st);
    st.out = (uint8_t *)PyArray_DATA(arr);

    /*
     * The kept bytes and the new data are not contiguous. Positions inside the kept bytes are decided in a small
     * joint buffer holding them plus the first 47 new bytes (enough for any frame starting there); the scan then
     * goes on in the caller's buffer itself, so large inputs are never copied.
     */
    uint8_t joint[2 * PACKET_LEN];
    const uint8_t *rest = NULL; /* where the bytes to keep start */
    Py_ssize_t rest_len = 0;
    Py_ssize_t pos = 0;
    if (p > 0) {
        Py_ssize_t m = n < PACKET_LEN ? n : PACKET_LEN;
        memcpy(joint, self->pending, (size_t)p);
        if (m > 0) {
            memcpy(joint + p, src, (size_t)m);
        }
        if (m == n) { /* everything fits in the joint buffer */
            pos = scan(joint, p + m, 0, p + m, &st);
            rest = joint + pos;
            rest_len = p + m - pos;
        }
        else {
            /* Deciding positions below p never needs more than 46 of the new bytes, so this cannot stop early. */
            pos = scan(joint, p + m, 0, p, &st) - p;
        }
    }
    if (rest == NULL) {
        if (n >= NOGIL_MIN) {
            Py_BEGIN_ALLOW_THREADS
            pos = scan(src, n, pos, n, &st);
            Py_END_ALLOW_THREADS
        }
        else {
            pos = scan(src, n, pos, n, &st);
        }
        rest = src + pos;
        rest_len = n - pos;
    }

    /* Turn the last health/info frames into bytes while their buffer (joint or the caller's) is still valid. */
    if (st.last_health != NULL) {
        PyObject *frame = PyBytes_FromStringAndSize((const char *)st.last_health, HEALTH_LEN);
        if (frame == NULL) {
            goto fail;
        }
        Py_XSETREF(self->last_health, frame);
    }
    if (st.last_info != NULL) {
        PyObject *frame = PyBytes_FromStringAndSize((const char *)st.last_info, DEVICE_INFO_LEN);
        if (frame == NULL) {
            goto fail;
        }
        Py_XSETREF(self->last_info, frame);
    }

    /* rest_len < 47 by the scanning rule: a kept candidate lacks at least one byte of its frame. */
    memmove(self->pending, rest, (size_t)rest_len);
    self->pending_len = rest_len;
    self->bytes_fed += n;
    self->packets += st.packets;
    self->crc_errors += st.crc_errors;
    self->bytes_skipped += st.bytes_skipped;
    self->health_frames += st.health_frames;
    self->info_frames += st.info_frames;

    PyBuffer_Release(&view);
    Py_XDECREF(copy);
    self->busy = 0;

    if (st.packets < bound && shrink(arr, st.packets) < 0) {
        Py_DECREF(arr);
        return NULL;
    }
    return (PyObject *)arr;

fail:
    PyBuffer_Release(&view);
    Py_XDECREF(copy);
    Py_XDECREF(arr);
    self->busy = 0;
    return NULL;
}

static PyObject *
NativeCore_get_pending(NativeCore *self, void *Py_UNUSED(closure))
{
    return PyBytes_FromStringAndSize((const char *)self->pending, self->pending_len);
}

static PyMethodDef NativeCore_methods[] = {
    {"feed", (PyCFunction)NativeCore_feed, METH_O,
     "feed(data, /)\n--\n\n"
     "Add ``data`` (any contiguous buffer of bytes) and return the packets it completes as a PACKET_DTYPE array."},
    {NULL, NULL, 0, NULL},
};

static PyMemberDef NativeCore_members[] = {
    {"bytes_fed", T_LONGLONG, offsetof(NativeCore, bytes_fed), 0, "Bytes given to feed() so far."},
    {"packets", T_LONGLONG, offsetof(NativeCore, packets), 0, "Good measurement packets decoded."},
    {"crc_errors", T_LONGLONG, offsetof(NativeCore, crc_errors), 0,
     "Complete candidate frames (header + known type byte) that failed the CRC."},
    {"bytes_skipped", T_LONGLONG, offsetof(NativeCore, bytes_skipped), 0, "Bytes discarded while resynchronising."},
    {"health_frames", T_LONGLONG, offsetof(NativeCore, health_frames), 0, "Good health frames (54 E0) seen."},
    {"info_frames", T_LONGLONG, offsetof(NativeCore, info_frames), 0, "Good device-info frames (54 0F) seen."},
    {"last_health", T_OBJECT, offsetof(NativeCore, last_health), 0, "The last good health frame (4 bytes) or None."},
    {"last_info", T_OBJECT, offsetof(NativeCore, last_info), 0, "The last good device-info frame (23 bytes) or None."},
    {NULL, 0, 0, 0, NULL},
};

static PyGetSetDef NativeCore_getset[] = {
    {"pending", (getter)NativeCore_get_pending, NULL, "Bytes kept for the next call: at most one partial frame (< 47).",
     NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyType_Slot NativeCore_slots[] = {
    {Py_tp_doc, "Decoder state for one byte stream, in C. See ``ld19.Decoder`` for the public interface."},
    {Py_tp_new, PyType_GenericNew},
    {Py_tp_init, NativeCore_init},
    {Py_tp_dealloc, NativeCore_dealloc},
    {Py_tp_traverse, NativeCore_traverse},
    {Py_tp_clear, NativeCore_clear},
    {Py_tp_methods, NativeCore_methods},
    {Py_tp_members, NativeCore_members},
    {Py_tp_getset, NativeCore_getset},
    {0, NULL},
};

static PyType_Spec NativeCore_spec = {
    .name = "ld19._native.NativeCore",
    .basicsize = sizeof(NativeCore),
    .itemsize = 0,
    .flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .slots = NativeCore_slots,
};

/* Check that PACKET_DTYPE has the layout emit_packet() writes, so a change in protocol.py cannot go unnoticed. */
static int
check_layout(PyObject *dtype)
{
    static const struct {
        const char *name;
        long offset;
    } fields[] = {
        {"speed", 0}, {"start_angle", 2}, {"end_angle", 4}, {"timestamp", 6}, {"distance", 8}, {"intensity", 32},
    };
    PyObject *itemsize = PyObject_GetAttrString(dtype, "itemsize");
    if (itemsize == NULL) {
        return -1;
    }
    long size = PyLong_AsLong(itemsize);
    Py_DECREF(itemsize);
    if (size != OUT_ITEMSIZE) {
        PyErr_Format(PyExc_ImportError, "ld19._native: PACKET_DTYPE itemsize is %ld, expected %d", size,
                     OUT_ITEMSIZE);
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

static struct PyModuleDef native_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "ld19._native",
    .m_doc = "The C decoder core of ld19 (NativeCore); see ld19.decoder for how a backend is chosen.",
    .m_size = -1,
};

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
    if (!PyArray_DescrCheck(dtype) || check_layout(dtype) < 0) {
        if (!PyErr_Occurred()) {
            PyErr_SetString(PyExc_ImportError, "ld19._native: ld19.protocol.PACKET_DTYPE is not a numpy dtype");
        }
        Py_DECREF(dtype);
        return NULL;
    }

    PyObject *module = PyModule_Create(&native_module);
    if (module == NULL) {
        Py_DECREF(dtype);
        return NULL;
    }
    PyObject *type = PyType_FromSpec(&NativeCore_spec);
    if (type == NULL || PyModule_AddObject(module, "NativeCore", type) < 0) {
        Py_XDECREF(type);
        Py_DECREF(module);
        Py_DECREF(dtype);
        return NULL;
    }
    init_tables();
    Py_XSETREF(packet_descr, (PyArray_Descr *)dtype);
    return module;
}
