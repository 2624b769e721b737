/* behaviours._kernels: the compiled twins of six numpy steps of the behaviours (behaviours/kernels.py says
 * which). Each gives the same bits as its numpy twin: only IEEE additions, subtractions, multiplications, square
 * roots (correctly rounded in C as in numpy) and comparisons, in the twin's order (built with -ffp-contract=off: no
 * fused multiply-add); no other libm call. Where the twin's result would hang on something these cannot reproduce
 * (a tie of signed zeros in a reduction, a hypot at the gap's edge, an overflow to NaN), the kernel declines (None
 * or False) and the caller runs the twin; runs() and its twin instead give every zero figure as +0.0. No state
 * between calls. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_2_0_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double PI = 3.141592653589793; /* math.pi */

/* numpy's order of float64 in a sort: a < b, NaN after every number. */
static int before(double a, double b) { return a < b || (b != b && a == a); }

/* Merge the sorted runs idx[lo..mid) and idx[mid..hi) of keys v into tmp, then back: stable (ties: left first). */
static void merge(const double *v, npy_intp *idx, npy_intp *tmp, npy_intp lo, npy_intp mid, npy_intp hi) {
    npy_intp i = lo, j = mid, k = lo;
    while (i < mid && j < hi) tmp[k++] = before(v[idx[j]], v[idx[i]]) ? idx[j++] : idx[i++];
    while (i < mid) tmp[k++] = idx[i++];
    while (j < hi) tmp[k++] = idx[j++];
    memcpy(idx + lo, tmp + lo, (size_t)(hi - lo) * sizeof(npy_intp));
}

/* A stable argsort of v[0..n) into idx (numpy's argsort(kind="stable") permutation: a stable sort's is unique):
 * a natural merge sort over rising runs and strictly falling ones (reversed: no ties in them), so a revolution in
 * either sense of rotation (two runs: the bearings wrap once) costs one merge. */
static int stable_argsort(const double *v, npy_intp n, npy_intp *idx) {
    npy_intp *tmp = malloc((size_t)n * sizeof(npy_intp)), *starts = malloc((size_t)(n + 1) * sizeof(npy_intp));
    npy_intp runs = 0;
    if (tmp == NULL || starts == NULL) {
        free(tmp);
        free(starts);
        return -1;
    }
    for (npy_intp i = 0; i < n;) {
        npy_intp j = i + 1;
        starts[runs++] = i;
        if (j < n && before(v[j], v[i])) {
            while (j < n && before(v[j], v[j - 1])) j++;
            for (npy_intp k = i; k < j; k++) idx[k] = j - 1 - (k - i);
        } else {
            while (j < n && !before(v[j], v[j - 1])) j++;
            for (npy_intp k = i; k < j; k++) idx[k] = k;
        }
        i = j;
    }
    starts[runs] = n;
    while (runs > 1) { /* merge neighbouring runs pairwise until one is left */
        npy_intp kept = 0;
        for (npy_intp r = 0; r < runs; r += 2) {
            if (r + 1 < runs) merge(v, idx, tmp, starts[r], starts[r + 1], starts[r + 2]);
            starts[kept++] = starts[r];
        }
        starts[kept] = n;
        runs = kept;
    }
    free(tmp);
    free(starts);
    return 0;
}

static PyArrayObject *as_f64(PyObject *obj) {
    return (PyArrayObject *)PyArray_FROMANY(obj, NPY_FLOAT64, 1, 1, NPY_ARRAY_IN_ARRAY);
}

/* sort_wrapped(angle) -> (wrapped[order], order) or None: inputs.sorted_points' point-scan step (angle + pi - pi,
 * the stable sort, the ends strictly inside (-pi, pi)); None when they are not (the caller wraps in full). */
static PyObject *sort_wrapped(PyObject *self, PyObject *arg) {
    (void)self;
    PyArrayObject *a = as_f64(arg);
    if (a == NULL) return NULL;
    npy_intp n = PyArray_SIZE(a);
    const double *v = PyArray_DATA(a);
    double *w = malloc((size_t)(n ? n : 1) * sizeof(double));
    PyArrayObject *order = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_INTP);
    PyArrayObject *sorted = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    PyObject *out = NULL;
    if (w == NULL || order == NULL || sorted == NULL) {
        if (w == NULL) PyErr_NoMemory();
        goto done;
    }
    for (npy_intp i = 0; i < n; i++) w[i] = (v[i] + PI) - PI;
    npy_intp *idx = PyArray_DATA(order);
    if (stable_argsort(w, n, idx) < 0) {
        PyErr_NoMemory();
        goto done;
    }
    if (n == 0 || !(-PI < w[idx[0]] && w[idx[n - 1]] < PI)) {
        out = Py_NewRef(Py_None);
        goto done;
    }
    double *s = PyArray_DATA(sorted);
    for (npy_intp i = 0; i < n; i++) s[i] = w[idx[i]];
    out = PyTuple_Pack(2, (PyObject *)sorted, (PyObject *)order);
done:
    free(w);
    Py_XDECREF(order);
    Py_XDECREF(sorted);
    Py_DECREF(a);
    return out;
}

/* returns(angle, order, range, range_min, range_max[, cos, sin]) -> (angle of the returns, rows): geometry.cloud's
 * selection. order: None or the sort's permutation (intp, each in range); a return is a range >= range_min (> 0 when
 * range_min <= 0) and <= range_max (< inf when range_max is inf). rows is (3, returns): row 0 their ranges in angle
 * order, rows 1 and 2 left for x and y, or, given the cosines and sines of the angles (one per angle), filled with
 * range * cos and range * sin (geometry._returns' products). */
static PyObject *returns(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *ao, *oo, *ro, *co = NULL, *so = NULL;
    double lo, hi;
    if (!PyArg_ParseTuple(args, "OOOdd|OO", &ao, &oo, &ro, &lo, &hi, &co, &so)) return NULL;
    PyArrayObject *a = as_f64(ao), *r = as_f64(ro), *o = NULL, *ct = NULL, *st = NULL;
    PyArrayObject *angle = NULL, *rows = NULL;
    PyObject *out = NULL;
    if (a == NULL || r == NULL) goto done;
    npy_intp n = PyArray_SIZE(a), m = PyArray_SIZE(r), kept = 0;
    if (co != NULL || so != NULL) {
        if (co == NULL || so == NULL || (ct = as_f64(co)) == NULL || (st = as_f64(so)) == NULL) {
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "cos and sin go together");
            goto done;
        }
        if (PyArray_SIZE(ct) != n || PyArray_SIZE(st) != n) {
            PyErr_SetString(PyExc_ValueError, "cos and sin must have one value per angle");
            goto done;
        }
    }
    const npy_intp *idx = NULL;
    if (oo != Py_None) {
        o = (PyArrayObject *)PyArray_FROMANY(oo, NPY_INTP, 1, 1, NPY_ARRAY_IN_ARRAY);
        if (o == NULL) goto done;
        idx = PyArray_DATA(o);
        if (PyArray_SIZE(o) != n) {
            PyErr_SetString(PyExc_ValueError, "order must have one position per angle");
            goto done;
        }
        for (npy_intp i = 0; i < n; i++)
            if (idx[i] < 0 || idx[i] >= m) {
                PyErr_SetString(PyExc_IndexError, "order holds a position outside range");
                goto done;
            }
    } else if (m != n) {
        PyErr_SetString(PyExc_ValueError, "angle and range must be parallel arrays");
        goto done;
    }
    const double *av = PyArray_DATA(a), *rv = PyArray_DATA(r);
    int low_zero = !(lo > 0.0), high_inf = !(hi < INFINITY);
    npy_intp two[2] = {3, 0};
    for (npy_intp i = 0; i < n; i++) {
        double x = rv[idx ? idx[i] : i];
        kept += (low_zero ? x > 0.0 : x >= lo) && (high_inf ? x < INFINITY : x <= hi);
    }
    two[1] = kept;
    angle = (PyArrayObject *)PyArray_SimpleNew(1, &kept, NPY_FLOAT64);
    rows = (PyArrayObject *)PyArray_SimpleNew(2, two, NPY_FLOAT64);
    if (angle == NULL || rows == NULL) goto done;
    double *ak = PyArray_DATA(angle), *rk = PyArray_DATA(rows);
    const double *cv = ct ? PyArray_DATA(ct) : NULL, *sv = st ? PyArray_DATA(st) : NULL;
    for (npy_intp i = 0, k = 0; i < n; i++) {
        double x = rv[idx ? idx[i] : i];
        if ((low_zero ? x > 0.0 : x >= lo) && (high_inf ? x < INFINITY : x <= hi)) {
            if (cv) {
                rk[kept + k] = x * cv[i];
                rk[2 * kept + k] = x * sv[i];
            }
            ak[k] = av[i];
            rk[k++] = x;
        }
    }
    out = PyTuple_Pack(2, (PyObject *)angle, (PyObject *)rows);
done:
    Py_XDECREF(a);
    Py_XDECREF(r);
    Py_XDECREF(o);
    Py_XDECREF(ct);
    Py_XDECREF(st);
    Py_XDECREF(angle);
    Py_XDECREF(rows);
    return out;
}

/* One run's figures over points [a, b): the least range, the box. Values finite (checked), so the least and the
 * greatest are unique in bits whatever the order of comparison, but for the sign of a zero, which append() and the
 * twin both drop (+0.0). */
typedef struct {
    double near, x0, x1, y0, y1;
} figures;

static void span(const double *r, const double *x, const double *y, npy_intp a, npy_intp b, figures *f) {
    for (npy_intp i = a; i < b; i++) {
        if (r[i] < f->near) f->near = r[i];
        if (x[i] < f->x0) f->x0 = x[i];
        if (x[i] > f->x1) f->x1 = x[i];
        if (y[i] < f->y0) f->y0 = y[i];
        if (y[i] > f->y1) f->y1 = y[i];
    }
}

static int append(PyObject **lists, npy_intp first, npy_intp size, const figures *f) {
    PyObject *items[7] = {PyLong_FromSsize_t(first),         PyLong_FromSsize_t(size),
                          PyFloat_FromDouble(f->near + 0.0), PyFloat_FromDouble(f->x0 + 0.0),
                          PyFloat_FromDouble(f->x1 + 0.0),   PyFloat_FromDouble(f->y0 + 0.0),
                          PyFloat_FromDouble(f->y1 + 0.0)};
    int bad = 0;
    for (int k = 0; k < 7; k++) {
        bad = bad || items[k] == NULL || PyList_Append(lists[k], items[k]) < 0;
        Py_XDECREF(items[k]);
    }
    return bad ? -1 : 0;
}

/* Where the cloud is cut: 1 after point i when dx^2 + dy^2 > gap^2 to point i + 1 (mod n), as geometry._beyond
 * computes it; returns -1 when one of them lies within 1e-12 gap^2 of gap^2 (where _beyond asks np.hypot). */
static int cuts_of(const double *x, const double *y, npy_intp n, double gap, npy_intp *cuts, npy_intp *count) {
    double g2 = gap * gap, margin = 1e-12 * g2;
    *count = 0;
    for (npy_intp i = 0; i < n; i++) {
        npy_intp j = i + 1 < n ? i + 1 : 0;
        double dx = x[j] - x[i], dy = y[j] - y[i], square = dx * dx;
        square += dy * dy;
        if (fabs(square - g2) <= margin) return -1;
        if (square > g2) cuts[(*count)++] = i;
    }
    return 0;
}

/* runs(rows, gap) -> (first, size, nearest, x0, x1, y0, y1) lists, or None: geometry.runs' figures but the widths
 * (math.hypot is Python's own: the caller takes them), in its order (from the run after the first cut; the run
 * that wraps past the last point joined to the first; a zero as +0.0). None when a value is not finite, or a
 * distance lies at the gap's edge: the caller runs geometry.runs' numpy twin. */
static PyObject *runs(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *ro, *out = NULL, *lists[7] = {NULL};
    double gap;
    if (!PyArg_ParseTuple(args, "Od", &ro, &gap)) return NULL;
    PyArrayObject *rows = (PyArrayObject *)PyArray_FROMANY(ro, NPY_FLOAT64, 2, 2, NPY_ARRAY_IN_ARRAY);
    if (rows == NULL) return NULL;
    npy_intp n = PyArray_DIM(rows, 1), ncut = 0;
    npy_intp *cuts = malloc((size_t)(n ? n : 1) * sizeof(npy_intp));
    if (cuts == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    if (PyArray_DIM(rows, 0) != 3 || n == 0) {
        PyErr_SetString(PyExc_ValueError, "rows must be (3, n) with n > 0");
        goto done;
    }
    const double *r = PyArray_DATA(rows), *x = r + n, *y = r + 2 * n;
    for (npy_intp i = 0; i < 3 * n; i++)
        if (!isfinite(r[i])) {
            out = Py_NewRef(Py_None);
            goto done;
        }
    if (cuts_of(x, y, n, gap, cuts, &ncut) < 0) {
        out = Py_NewRef(Py_None);
        goto done;
    }
    for (int k = 0; k < 7; k++)
        if ((lists[k] = PyList_New(0)) == NULL) goto done;
    const figures none = {INFINITY, INFINITY, -INFINITY, INFINITY, -INFINITY};
    figures f = none;
    if (ncut == 0) { /* one run, from point 0 */
        span(r, x, y, 0, n, &f);
        if (append(lists, 0, n, &f) < 0) goto done;
    } else {
        int wraps = cuts[ncut - 1] != n - 1; /* the points after the last cut run on into the first */
        for (npy_intp k = 1; k < ncut; k++) {
            npy_intp a = cuts[k - 1] + 1, b = cuts[k] + 1;
            f = none;
            span(r, x, y, a, b, &f);
            if (append(lists, a, b - a, &f) < 0) goto done;
        }
        npy_intp a = wraps ? cuts[ncut - 1] + 1 : 0, head = cuts[0] + 1;
        f = none;
        span(r, x, y, 0, head, &f);
        if (wraps) span(r, x, y, a, n, &f);
        if (append(lists, a, wraps ? n - a + head : head, &f) < 0) goto done;
    }
    out = PyTuple_New(7);
    if (out != NULL)
        for (int k = 0; k < 7; k++) PyTuple_SET_ITEM(out, k, Py_NewRef(lists[k]));
done:
    for (int k = 0; k < 7; k++) Py_XDECREF(lists[k]);
    free(cuts);
    Py_DECREF(rows);
    return out;
}

/* Bound of |x|, |y| and the widths (m) under which no pair's figure overflows (|s|, |lateral| < 2^513, squares finite): beyond
 * it, or for a value not finite, pairs() leaves the points to the numpy twin (whose inf - inf gives NaN). */
static const double PAIR_BOUND = 1e150;

/* Lower best[row][h] to the free travel of one pair: point (x, y), heading h (cosine c, sine s), in the twin's
 * order: along = x c + y s; across^2 = (y c - x s)^2; per width w: w^2 - across^2 > 0 ? along - sqrt(.) : inf
 * (s > 0 only; sqrt is correctly rounded in C as in numpy). The twin's values are never NaN or -0 here, so its
 * np.minimum is the plain comparison. A pair behind the point (along <= 0) is inf for every width; and w2 - across^2
 * <= w2, so its square root is at most sqrt(w2) (roundings are monotonic) and along - sqrt(w2[k]) bounds the figure
 * from below: when that bound is not below best, the figure would not be either, and its square root is skipped. */
static void pair(double x, double y, double c, double s, const double *w2, const double *w, Py_ssize_t rows,
                 double *best, npy_intp stride, npy_intp h) {
    double along = x * c + y * s, across = y * c - x * s, lat2 = across * across;
    if (!(along > 0.0)) return;
    for (Py_ssize_t k = 0; k < rows; k++) {
        double *b = best + k * stride + h, depth2 = w2[k] - lat2;
        if (depth2 > 0.0 && along - w[k] < *b) {
            double v = along - sqrt(depth2);
            if (v < *b) *b = v;
        }
    }
}

/* around(x, y, angle, range, cos, sin, widths, margin) -> (len(widths), m) array or None: geometry.free_travel_around
 * of a cloud of at least one point over the m headings -pi + k 2pi/m (their cosines, sines): each point paired with
 * the headings within asin(min(max(widths) / range, 1)) / spacing + margin (in headings) of its bearing, as the
 * twin pairs them (the same bounds, by the same operations), each pair's figure as pair() has it, the least per
 * heading. None when a point or a width is not finite or beyond PAIR_BOUND, or more than 8 widths: the caller runs
 * the twin. (A pair that the twin's np.arcsin would bound differently by a rounding lies margin beyond a disc's
 * reach: it passes beside it, inf, whichever takes it.) */
static PyObject *around(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *xo, *yo, *ao, *ro, *cso, *sno, *wo, *out = NULL;
    double margin;
    if (!PyArg_ParseTuple(args, "OOOOOOO!d", &xo, &yo, &ao, &ro, &cso, &sno, &PyTuple_Type, &wo, &margin)) return NULL;
    PyArrayObject *x = as_f64(xo), *y = as_f64(yo), *a = as_f64(ao), *r = as_f64(ro), *cs = as_f64(cso),
                  *sn = as_f64(sno), *best = NULL;
    Py_ssize_t rows = PyTuple_GET_SIZE(wo);
    double w2[8], ww[8], widest = -INFINITY;
    if (x == NULL || y == NULL || a == NULL || r == NULL || cs == NULL || sn == NULL) goto done;
    npy_intp n = PyArray_SIZE(x), m = PyArray_SIZE(cs);
    if (rows < 1 || n < 1 || m < 1 || PyArray_SIZE(y) != n || PyArray_SIZE(a) != n || PyArray_SIZE(r) != n ||
        PyArray_SIZE(sn) != m) {
        PyErr_SetString(PyExc_ValueError, "around: arrays of the wrong shape, or no width");
        goto done;
    }
    if (rows > 8) { /* more widths than a call holds: the twin's */
        out = Py_NewRef(Py_None);
        goto done;
    }
    for (Py_ssize_t k = 0; k < rows; k++) {
        double w = PyFloat_AsDouble(PyTuple_GET_ITEM(wo, k));
        if (w == -1.0 && PyErr_Occurred()) goto done;
        if (!(fabs(w) < PAIR_BOUND)) { /* w^2 would overflow (the twin's inf - inf is NaN): the twin's */
            out = Py_NewRef(Py_None);
            goto done;
        }
        w2[k] = w * w;
        ww[k] = sqrt(w2[k]);
        if (w > widest) widest = w; /* Python's max(): the same value (a tie is the same bits but a zero's sign) */
    }
    const double *xv = PyArray_DATA(x), *yv = PyArray_DATA(y), *av = PyArray_DATA(a), *rv = PyArray_DATA(r);
    const double *cv = PyArray_DATA(cs), *sv = PyArray_DATA(sn), spacing = 2.0 * PI / (double)m;
    for (npy_intp i = 0; i < n; i++)
        if (!(fabs(xv[i]) < PAIR_BOUND && fabs(yv[i]) < PAIR_BOUND && isfinite(av[i]) && rv[i] > 0.0)) {
            out = Py_NewRef(Py_None);
            goto done;
        }
    npy_intp dims[2] = {rows, m};
    best = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_FLOAT64);
    if (best == NULL) goto done;
    double *bv = PyArray_DATA(best);
    for (npy_intp k = 0; k < rows * m; k++) bv[k] = INFINITY;
    for (npy_intp i = 0; i < n; i++) {
        double where = (av[i] + PI) / spacing, ratio = widest / rv[i];
        double reach = asin(ratio < 1.0 ? ratio : 1.0) / spacing + margin;
        double lo = ceil(where - reach), hi = floor(where + reach);
        if (!(lo >= (double)-m && hi < (double)(2 * m))) { /* outside the twin's three turns of headings */
            Py_CLEAR(best);
            out = Py_NewRef(Py_None);
            goto done;
        }
        npy_intp j = (npy_intp)lo, count = (npy_intp)hi - j + 1;
        j = j < 0 ? j + m : j >= m ? j - m : j; /* the heading lo, on the circle: -m <= lo < 2m */
        for (count = count < m ? count : m; count > 0; count--) {
            pair(xv[i], yv[i], cv[j], sv[j], w2, ww, rows, bv, m, j);
            j = j + 1 < m ? j + 1 : 0;
        }
    }
    out = Py_NewRef((PyObject *)best);
done:
    Py_XDECREF(x);
    Py_XDECREF(y);
    Py_XDECREF(a);
    Py_XDECREF(r);
    Py_XDECREF(cs);
    Py_XDECREF(sn);
    Py_XDECREF(best);
    return out;
}

/* ahead_of(x, y, half_width, without) -> (every, rest): geometry.free_travel_ahead_of. A point's travel is
 * x - sqrt(w^2 - y^2) where w^2 - y^2 > 0 and x > 0, else inf (so never NaN while w^2 is finite: the least is
 * the plain comparison's); every: the least over all points, rest: over all but the positions without (numpy's
 * indexing: a negative one counts from the end, one outside is an IndexError). None when w^2 is not finite (an
 * infinite x would give inf - inf, whose NaN the twin's np.min has with another sign): the caller runs the twin. */
static PyObject *ahead_of(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *xo, *yo, *wo, *out = NULL;
    double w;
    if (!PyArg_ParseTuple(args, "OOdO", &xo, &yo, &w, &wo)) return NULL;
    PyArrayObject *x = as_f64(xo), *y = as_f64(yo);
    PyArrayObject *without = (PyArrayObject *)PyArray_FROMANY(wo, NPY_INTP, 1, 1, NPY_ARRAY_IN_ARRAY);
    char *skip = NULL;
    if (x == NULL || y == NULL || without == NULL) goto done;
    npy_intp n = PyArray_SIZE(x), m = PyArray_SIZE(without);
    if (PyArray_SIZE(y) != n) {
        PyErr_SetString(PyExc_ValueError, "ahead_of: x and y must be parallel arrays");
        goto done;
    }
    if ((skip = calloc((size_t)(n ? n : 1), 1)) == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    const npy_intp *wv = PyArray_DATA(without);
    for (npy_intp k = 0; k < m; k++) {
        npy_intp j = wv[k] < 0 ? wv[k] + n : wv[k];
        if (j < 0 || j >= n) {
            PyErr_Format(PyExc_IndexError, "index %zd is out of bounds for a cloud of %zd points", wv[k], n);
            goto done;
        }
        skip[j] = 1;
    }
    const double *xv = PyArray_DATA(x), *yv = PyArray_DATA(y);
    double w2 = w * w, every = INFINITY, rest = INFINITY;
    if (!isfinite(w2)) {
        out = Py_NewRef(Py_None);
        goto done;
    }
    for (npy_intp i = 0; i < n; i++) {
        double depth2 = w2 - yv[i] * yv[i];
        double v = depth2 > 0.0 && xv[i] > 0.0 ? xv[i] - sqrt(depth2) : INFINITY;
        if (v < every) every = v;
        if (!skip[i] && v < rest) rest = v;
    }
    out = Py_BuildValue("dd", every, rest);
done:
    free(skip);
    Py_XDECREF(x);
    Py_XDECREF(y);
    Py_XDECREF(without);
    return out;
}

/* bin_count(angle, max_bins) -> int: window.nominal_increment's count of bins when no gap is a hole. angle:
 * sorted, finite, at least two. -1: a single distinct angle (the whole circle is one bin); 0: a gap may be a hole,
 * or the count exceeds max_bins (the caller runs the twin); else the distinct angles' count. The steps are
 * differences of sorted values (never NaN, never -0), so their least and greatest are the plain comparisons'. */
static PyObject *bin_count(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *ao;
    Py_ssize_t max_bins;
    if (!PyArg_ParseTuple(args, "On", &ao, &max_bins)) return NULL;
    PyArrayObject *a = as_f64(ao);
    if (a == NULL) return NULL;
    npy_intp n = PyArray_SIZE(a), moved = 0;
    const double *v = PyArray_DATA(a);
    double top = -INFINITY, least = INFINITY, positive = INFINITY;
    long count = 0;
    for (npy_intp i = 0; i + 1 < n; i++) {
        double step = v[i + 1] - v[i];
        if (!(step >= 0.0)) { /* not sorted or not finite: the twin's */
            Py_DECREF(a);
            return PyLong_FromLong(0);
        }
        if (step > top) top = step;
        if (step < least) least = step;
        if (step > 0.0) {
            moved++;
            if (step < positive) positive = step;
        }
    }
    if (n < 2) count = 0;
    else if (top == 0.0) count = -1;
    else {
        double across = (v[0] + 2.0 * PI) - v[n - 1], hi = top > across ? top : across;
        double lo = least == 0.0 ? positive : least;
        lo = lo < across ? lo : across;
        npy_intp bins = (least == 0.0 ? moved : n - 1) + 1;
        count = hi <= 1.5 * lo && bins <= max_bins ? (long)bins : 0;
    }
    Py_DECREF(a);
    return PyLong_FromLong(count);
}

/* polar(angle, rows): geometry.cloud's x and y of a point scan, in place: rows[1] = rows[0] * cos(angle), rows[2] =
 * rows[0] * sin(angle) (rows: (3, n) float64, C-contiguous, writable; angle: n; the cloud's values, finite: of
 * an infinite angle, libm's NaN and numpy's may differ in sign). The one kernel that calls libm's
 * cos and sin: numpy's float64 cos and sin are libm's on most builds, and behaviours/kernels.py uses this kernel
 * only where they agree on its probe angles (else numpy's run). */
static PyObject *polar(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *ao, *ro;
    if (!PyArg_ParseTuple(args, "OO", &ao, &ro)) return NULL;
    if (!PyArray_Check(ro) || PyArray_TYPE((PyArrayObject *)ro) != NPY_FLOAT64 || PyArray_NDIM((PyArrayObject *)ro) != 2 ||
        !PyArray_ISCARRAY((PyArrayObject *)ro) || PyArray_DIM((PyArrayObject *)ro, 0) != 3) {
        PyErr_SetString(PyExc_ValueError, "rows must be a writable C-contiguous (3, n) float64 array");
        return NULL;
    }
    PyArrayObject *rows = (PyArrayObject *)ro, *a = as_f64(ao);
    if (a == NULL) return NULL;
    npy_intp n = PyArray_DIM(rows, 1);
    if (PyArray_SIZE(a) != n) {
        Py_DECREF(a);
        PyErr_SetString(PyExc_ValueError, "angle must have one value per column of rows");
        return NULL;
    }
    const double *av = PyArray_DATA(a);
    double *r = PyArray_DATA(rows), *x = r + n, *y = r + 2 * n;
    for (npy_intp i = 0; i < n; i++) {
        x[i] = r[i] * cos(av[i]);
        y[i] = r[i] * sin(av[i]);
    }
    Py_DECREF(a);
    Py_RETURN_NONE;
}

/* offsets(headings, heading) -> array: avoid._off, |(h - heading + pi) mod 2pi - pi| for each heading h (rad), in
 * the twin's operations: np.remainder is numpy's npy_divmod (fmod, then + 2pi when the sign differs from 2pi's,
 * and +0 for a zero), which fmod, an exact operation, gives here to the bit. */
static PyObject *offsets(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *ho;
    double heading;
    if (!PyArg_ParseTuple(args, "Od", &ho, &heading)) return NULL;
    PyArrayObject *h = as_f64(ho);
    if (h == NULL) return NULL;
    npy_intp n = PyArray_SIZE(h);
    PyArrayObject *out = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    if (out != NULL) {
        const double *hv = PyArray_DATA(h), turn = 2.0 * PI;
        double *ov = PyArray_DATA(out);
        for (npy_intp i = 0; i < n; i++) {
            double v = hv[i] - heading;
            v += PI;
            double mod = fmod(v, turn);
            if (mod != 0.0) {
                if (mod < 0.0) mod += turn; /* 2pi > 0: a remainder of the other sign is moved up */
            } else
                mod = 0.0; /* copysign(0, 2pi) */
            ov[i] = fabs(mod - PI);
        }
    }
    Py_DECREF(h);
    return (PyObject *)out;
}

/* detours(free, along, horizon, depth, sideways) -> array: goto_gaps.detours over n = len(free) headings round
 * the circle, the way past looked for at +1, -1, +2, -2, ... up to len(sideways) / 2 headings, sideways[k] the sine
 * of the k-th step's angle. The twin's operations: np.minimum (NaN kept), one addition, comparisons and one
 * multiplication per heading, in the same order. */
static PyObject *detours(PyObject *self, PyObject *args) {
    (void)self;
    PyObject *fo, *ao, *so;
    double horizon, depth;
    if (!PyArg_ParseTuple(args, "OOddO", &fo, &ao, &horizon, &depth, &so)) return NULL;
    PyArrayObject *f = as_f64(fo), *a = as_f64(ao), *s = as_f64(so), *out = NULL;
    if (f == NULL || a == NULL || s == NULL) goto done;
    npy_intp n = PyArray_SIZE(f), span = PyArray_SIZE(s) / 2;
    if (PyArray_SIZE(a) != n || PyArray_SIZE(s) != 2 * span || span > n) {
        PyErr_SetString(PyExc_ValueError, "along must match free, sideways hold two steps per heading of the span");
        goto done;
    }
    double *capped = malloc((size_t)(n ? n : 1) * sizeof(double));
    if (capped == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    const double *fv = PyArray_DATA(f), *av = PyArray_DATA(a), *sv = PyArray_DATA(s);
    for (npy_intp i = 0; i < n; i++) capped[i] = (isnan(fv[i]) || fv[i] < horizon) ? fv[i] : horizon;
    out = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    if (out != NULL) {
        double *ov = PyArray_DATA(out);
        for (npy_intp i = 0; i < n; i++) {
            double reach = (isnan(av[i]) || av[i] < horizon) ? av[i] : horizon, c = capped[i];
            if (!(c < reach)) {
                ov[i] = 0.0;
                continue;
            }
            double past = c + depth, side = 1.0;
            for (npy_intp k = 0; k < 2 * span; k++) {
                npy_intp step = k / 2 + 1, j = (k % 2 == 0) ? (i + step) % n : ((i - step) % n + n) % n;
                if (capped[j] > past) {
                    side = sv[k];
                    break;
                }
            }
            ov[i] = c * side;
        }
    }
    free(capped);
done:
    Py_XDECREF(f);
    Py_XDECREF(a);
    Py_XDECREF(s);
    return (PyObject *)out;
}

static PyMethodDef METHODS[] = {
    {"sort_wrapped", sort_wrapped, METH_O, "inputs.sorted_points' sort of a point scan's angles (rad), or None."},
    {"returns", returns, METH_VARARGS, "geometry.cloud's returns: (angle in rad, rows: range in m, x, y left)."},
    {"runs", runs, METH_VARARGS, "geometry.runs' figures but the widths (m), or None where the twin must decide."},
    {"ahead_of", ahead_of, METH_VARARGS, "geometry.free_travel_ahead_of: (among all, among all but without) in m."},
    {"bin_count", bin_count, METH_VARARGS, "window.nominal_increment's bins when none is a hole; -1: one; 0: the twin's."},
    {"offsets", offsets, METH_VARARGS, "avoid._off: |each heading - heading| (rad), the short way round."},
    {"polar", polar, METH_VARARGS, "geometry.cloud's x, y (m) of a point scan, in place, by libm's cos and sin."},
    {"around", around, METH_VARARGS, "geometry.free_travel_around's free travels (m) per width, or None: the twin's."},
    {"detours", detours, METH_VARARGS, "goto_gaps.detours: per heading the sideways way round what blocks it (m)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef MODULE = {PyModuleDef_HEAD_INIT, "behaviours._kernels", NULL, -1, METHODS, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__kernels(void) {
    import_array();
    return PyModule_Create(&MODULE);
}
