/* The configuration a NativeStream takes: an ld19._py.config.CoreConfig read field by field, by name.
 *
 * CONFIG_FIELDS is the one list of the fields the binding reads, each with its kind and where it lands. The module
 * exposes its names and kinds as ld19._native.CONFIG_FIELDS, and a test holds them to CoreConfig's fields, in
 * order: a field renamed, dropped or moved on either side fails it. */

#include <limits.h>
#include <string.h>

#include "stream.h"

/* How a field is read: 'L' an integer (int64_t), 'i' an integer (int), 'd' a float (double), 'p' a truth value
 * (int 0 or 1), 's' the masked sectors (a sequence of (start, width) pairs in radians, kept by the stream). */
typedef struct {
    const char *name;
    char kind;
    size_t offset; /* into stream_config */
} config_field;

#define FIELD(NAME, KIND, MEMBER)                                                                                  \
    {                                                                                                              \
        #NAME, KIND, offsetof(stream_config, MEMBER)                                                               \
    }

static const config_field CONFIG_FIELDS[] = {
    FIELD(max_speed, 'L', cfg.limits.max_speed),
    FIELD(samples_per_second, 'L', cfg.limits.samples_per_second),
    FIELD(limit, 'L', cfg.limit),
    FIELD(max_gap_ms, 'd', cfg.max_gap_ms),
    FIELD(max_gap_units, 'd', cfg.max_gap_units),
    FIELD(mirrored, 'p', cfg.mirrored),
    FIELD(shift, 'd', cfg.shift),
    FIELD(masked_sectors, 's', cfg.sectors),
    FIELD(range_min, 'd', cfg.range_min),
    FIELD(range_max, 'd', cfg.range_max),
    FIELD(body_radius, 'd', cfg.body_radius),
    FIELD(min_intensity, 'i', cfg.min_intensity),
    FIELD(near_filter, 'p', cfg.near_filter),
    FIELD(include_incomplete, 'p', cfg.include_incomplete),
    FIELD(tx_time, 'd', cfg.tx_time),
    FIELD(host_window, 'd', cfg.host_window),
    FIELD(bins, 'L', bins),
    FIELD(angle_min, 'd', angle_min),
    FIELD(sign, 'd', sign),
    {NULL, 0, 0},
};

/* The masked sectors, a sequence of (start, width) pairs in radians, into *owned (2 doubles each) and cfg. */
static int
read_sectors(PyObject *sectors, ld_config *cfg, double **owned)
{
    PyObject *seq = PySequence_Fast(sectors, "masked_sectors must be a sequence of (start, width) pairs");
    if (seq == NULL) {
        return -1;
    }
    Py_ssize_t ns = PySequence_Fast_GET_SIZE(seq);
    *owned = PyMem_Malloc((size_t)(2 * ns + 1) * sizeof(double));
    if (*owned == NULL) {
        Py_DECREF(seq);
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t q = 0; q < ns; q++) {
        if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, q), "dd", &(*owned)[2 * q], &(*owned)[2 * q + 1])) {
            Py_DECREF(seq);
            return -1;
        }
    }
    Py_DECREF(seq);
    cfg->n_sectors = (int)ns;
    cfg->sectors = *owned;
    return 0;
}

/* One field's value into out at the field's offset; returns 0, or -1 with the error set. */
static int
read_field(const config_field *f, PyObject *value, stream_config *out, double **sectors)
{
    char *at = (char *)out + f->offset;
    switch (f->kind) {
    case 'L': {
        long long v = PyLong_AsLongLong(value);
        memcpy(at, &(int64_t){(int64_t)v}, sizeof(int64_t));
        return v == -1 && PyErr_Occurred() ? -1 : 0;
    }
    case 'i': {
        long v = PyLong_AsLong(value);
        if (v == -1 && PyErr_Occurred()) {
            return -1;
        }
        if (v < INT_MIN || v > INT_MAX) {
            PyErr_Format(ldb_ValueError, "CoreConfig.%s=%ld is out of range", f->name, v);
            return -1;
        }
        memcpy(at, &(int){(int)v}, sizeof(int));
        return 0;
    }
    case 'd': {
        double v = PyFloat_AsDouble(value);
        memcpy(at, &v, sizeof v);
        return v == -1.0 && PyErr_Occurred() ? -1 : 0;
    }
    case 'p': {
        int v = PyObject_IsTrue(value);
        memcpy(at, &v, sizeof v);
        return v < 0 ? -1 : 0;
    }
    default:
        return read_sectors(value, &out->cfg, sectors);
    }
}

int
ldb_parse_config(PyObject *config, stream_config *out, double **sectors)
{
    memset(out, 0, sizeof *out);
    for (const config_field *f = CONFIG_FIELDS; f->name != NULL; f++) {
        PyObject *value = PyObject_GetAttrString(config, f->name);
        if (value == NULL) {
            return -1;
        }
        int failed = read_field(f, value, out, sectors);
        Py_DECREF(value);
        if (failed) {
            return -1;
        }
    }
    const ld_config *cfg = &out->cfg;
    if (ldb_check_limits(&cfg->limits) < 0) {
        return -1;
    }
    if (cfg->limit < 1 || cfg->limit > (1 << 24) || !(cfg->host_window > 0.0)) {
        PyErr_SetString(ldb_ValueError, "NativeStream: limit or host_window out of range");
        return -1;
    }
    if (out->bins < 1 || out->bins > (1 << 20)) {
        PyErr_SetString(ldb_ValueError, "NativeStream: bins out of range");
        return -1;
    }
    out->sign = out->sign < 0.0 ? -1.0 : 1.0;
    return 0;
}

PyObject *
ldb_config_fields(void)
{
    Py_ssize_t n = 0;
    while (CONFIG_FIELDS[n].name != NULL) {
        n++;
    }
    PyObject *out = PyTuple_New(n);
    for (Py_ssize_t k = 0; out != NULL && k < n; k++) {
        PyObject *row = Py_BuildValue("(sC)", CONFIG_FIELDS[k].name, CONFIG_FIELDS[k].kind);
        if (row == NULL) {
            Py_CLEAR(out);
            break;
        }
        PyTuple_SET_ITEM(out, k, row);
    }
    return out;
}
