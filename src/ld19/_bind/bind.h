/*
 * The C binding of ld19._native (see module.c): what its files share. The binding moves data between Python
 * objects and the plain-C cores in ../_c/ and decides no protocol or assembly rule.
 *
 *   module.c   the module: PACKET_DTYPE's layout check, bin_min, the types' registration
 *   convert.c  shared conversions: bytes-like input, limits, host_time, (data, host_time=None) calls, frames
 *   core.c     NativeCore, the decoder alone (ld19.Decoder)
 *   stream.c   NativeStream, decoder and assembler joined (ld19.Stream)
 *   config.c   what a NativeStream is configured with: a CoreConfig read by name (CONFIG_FIELDS)
 *   feed.c     one NativeStream call's pass: bytes decoded a slice at a time, records pushed, the host clock
 *   collect.c  what one NativeStream call collects, and the Scan / LaserScans objects built from it
 */
#ifndef LD19_BIND_H
#define LD19_BIND_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

/* One numpy API table for the whole extension: module.c imports it, the other files use it. */
#define PY_ARRAY_UNIQUE_SYMBOL ld19_native_ARRAY_API
#ifndef LD19_BIND_MODULE
#define NO_IMPORT_ARRAY
#endif
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <stdint.h>

#include "../_c/assemble.h"
#include "../_c/frames.h"

/* Inputs at least this long are decoded with the GIL released (below it, releasing costs more than it gives). */
#define NOGIL_MIN 8192
/* Bytes NativeStream.feed decodes at a time (stream.c): at most 348 records of 44 bytes, kept between calls. */
#define FEED_SLICE 16384

#define BUSY_ERROR                                                                                                 \
    "%s called while another call on the same object is running (one decoder or stream is for one byte stream: "  \
    "feed it from one thread at a time)"

/* ld19.protocol.PACKET_DTYPE, one reference held by the module (set by module.c). */
extern PyArray_Descr *ldb_packet_descr;
/* ld19.errors.LD19TypeError, LD19ValueError and LD19StateError (set by module.c): the binding raises the library's
 * own errors, as the pure twin does. */
extern PyObject *ldb_TypeError, *ldb_ValueError, *ldb_StateError;

/* convert.c */
int ldb_get_bytes(PyObject *data, Py_buffer *view);
int ldb_check_limits(const ld_limits *limits);
int ldb_get_limits(PyObject *args, ld_limits *limits);
ptrdiff_t ldb_decode(ld_decoder *d, const Py_buffer *view, uint8_t *out);
PyObject *ldb_frame_or_none(int has, const uint8_t *frame, Py_ssize_t len);
PyObject *ldb_pending(const ld_decoder *d);
PyObject *ldb_last_health(const ld_decoder *d);
PyObject *ldb_last_info(const ld_decoder *d);
int ldb_shrink(PyArrayObject *arr, Py_ssize_t count);
int ldb_parse_host_time(PyObject *obj, int *has, double *value);
int ldb_parse_call(const char *name, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, PyObject **data,
                   PyObject **host);

/* The decoder counters (ld19._py.frames.COUNTERS) of a type T holding an ld_decoder at FIELD, as PyMemberDef rows. */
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

/* core.c, stream.c */
extern PyType_Spec ldb_core_spec;
extern PyType_Spec ldb_stream_spec;

#endif
