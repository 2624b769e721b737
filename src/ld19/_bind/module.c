/*
 * ld19._native: the C backend. Binds the plain-C cores in ../_c/ (frames.c: the frame scanner; assemble.c: scan
 * assembly) to Python as two types:
 *
 *   NativeCore    the decoder alone (ld19.Decoder), a drop-in for ld19._py.frames.PureCore (core.c);
 *   NativeStream  decoder and assembler joined (ld19.Stream, ld19.ScanAssembler), a drop-in for
 *                 ld19._py.feed.ReferenceStream: bytes or packets in, Scan objects or LaserScans out, in one call
 *                 (stream.c, config.c, feed.c, collect.c);
 *
 * one function, bin_min (ld19._py.bins.bin_min), and CONFIG_FIELDS (what NativeStream reads of its CoreConfig).
 * Nothing here decides a protocol or assembly rule; it moves data between Python objects and the cores. Packets and points never become Python objects: scans are built from
 * numpy arrays filled in C. bind.h lists the files.
 */

#define LD19_BIND_MODULE /* this file imports numpy's API table for the others */
#include <string.h>

#include "stream.h"

PyArray_Descr *ldb_packet_descr;
PyObject *ldb_TypeError, *ldb_ValueError, *ldb_StateError;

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

/* bin_min(angle, range, intensity, angle_min, bins, sign=1.0): ld_bin on one scan's arrays (ld19._py.bins.bin_min). */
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
        PyErr_SetString(ldb_ValueError, "bins must be 1..2**20");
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
        PyErr_SetString(ldb_ValueError, "angle, range and intensity must have the same length");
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

/* CONFIG_FIELDS: the names and kinds of the CoreConfig fields NativeStream reads (config.c), in order. */
static int
add_config_fields(PyObject *module)
{
    PyObject *fields = ldb_config_fields();
    if (fields == NULL || PyModule_AddObject(module, "CONFIG_FIELDS", fields) < 0) {
        Py_XDECREF(fields);
        return -1;
    }
    return 0;
}

/* The library's error classes from ld19.errors, into the binding's globals. */
static int
get_errors(void)
{
    PyObject *errors = PyImport_ImportModule("ld19.errors");
    if (errors == NULL) {
        return -1;
    }
    Py_XSETREF(ldb_TypeError, PyObject_GetAttrString(errors, "LD19TypeError"));
    Py_XSETREF(ldb_ValueError, PyObject_GetAttrString(errors, "LD19ValueError"));
    Py_XSETREF(ldb_StateError, PyObject_GetAttrString(errors, "LD19StateError"));
    Py_DECREF(errors);
    return ldb_TypeError && ldb_ValueError && ldb_StateError ? 0 : -1;
}

PyMODINIT_FUNC
PyInit__native(void)
{
    import_array();
    if (get_errors() < 0) {
        return NULL;
    }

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
    if (module == NULL || add_type(module, &ldb_core_spec) < 0 || add_type(module, &ldb_stream_spec) < 0 ||
        add_config_fields(module) < 0) {
        Py_XDECREF(module);
        Py_DECREF(dtype);
        return NULL;
    }
    ld_frames_init();
    Py_XSETREF(ldb_packet_descr, (PyArray_Descr *)dtype);
    return module;
}
