/* What one NativeStream call collects (the scans the assembler closes), and the Python objects built from it:
 * ld19.Scan objects, or one ld19.LaserScans of fixed bins. */

#include <math.h>
#include <string.h>

#include "stream.h"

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

int
ldb_emit(void *ctx_, const ld_assembler *a, const ld_scan_info *info)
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

void
ldb_collector_free(collector *c)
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
PyObject *
ldb_offset_object(const ld_assembler *a)
{
    if (a->host_len == 0) {
        Py_RETURN_NONE;
    }
    return PyFloat_FromDouble(a->host_val[a->host_head]);
}

/* The call's Scan objects, all with the clock offset offset (a float or None; a new reference, consumed). */
PyObject *
ldb_build_scans(NativeStream *self, collector *c, PyObject *offset)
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
 * NULL): the rows are not copied. NULL with the error set on failure. */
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

PyObject *
ldb_build_laserscans(NativeStream *self, collector *c)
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
