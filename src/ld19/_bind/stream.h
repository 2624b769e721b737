/* The NativeStream object, its configuration and what one of its calls collects: shared by stream.c, config.c,
 * feed.c and collect.c. */
#ifndef LD19_STREAM_H
#define LD19_STREAM_H

#include "bind.h"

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

/* What a NativeStream is configured with (config.c reads it from an ld19._py.config.CoreConfig by name). */
typedef struct {
    ld_config cfg;     /* limits, assembly, flags, host clock; cfg.sectors points into the stream's own copy */
    int64_t bins;      /* fixed bins per turn (LaserScans) */
    double angle_min;  /* rad, robot frame: the first bin's start */
    double sign;       /* 1: counter-clockwise bins, -1: clockwise */
} stream_config;

/* config.c: read config's fields into out (the sectors into *sectors, PyMem-allocated, the caller's to free);
 * returns 0, or -1 with the error set. */
int ldb_parse_config(PyObject *config, stream_config *out, double **sectors);
/* ld19._native.CONFIG_FIELDS: ((name, kind), ...) of the fields ldb_parse_config reads, in order. */
PyObject *ldb_config_fields(void);

/* The context ld_push and ld_flush hand to ldb_emit: the stream and the call's collector. */
typedef struct {
    NativeStream *self;
    collector *c;
} emit_ctx;

/* collect.c */
int ldb_emit(void *ctx_, const ld_assembler *a, const ld_scan_info *info);
void ldb_collector_free(collector *c);
PyObject *ldb_offset_object(const ld_assembler *a);
PyObject *ldb_build_scans(NativeStream *self, collector *c, PyObject *offset);
PyObject *ldb_build_laserscans(NativeStream *self, collector *c);

/* feed.c: one call's pass (bins_mode: LaserScans rather than Scan objects); NULL with the error set on failure. */
PyObject *ldb_assemble(NativeStream *self, const uint8_t *records, Py_ssize_t count, int has_host, double host,
                       int bins_mode);
PyObject *ldb_decode_and_assemble(NativeStream *self, const Py_buffer *view, int has_host, double host, int bins_mode);

#endif
