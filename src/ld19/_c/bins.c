/*
 * Fixed bins of one turn (LaserScan ranges and intensities) and their timing: ld19._py.bins.bin_min and
 * ld19.scan.bin_timing are the twins, operation for operation.
 */
#include "assemble.h"

#include <math.h>

/* Python's float x % y for y > 0 (numpy's np.mod): the result has the sign of y. */
static inline double
py_mod(double x, double y)
{
    double m = fmod(x, y);
    if (m != 0.0) {
        if (m < 0.0) {
            m += y;
        }
    }
    else {
        m = 0.0;
    }
    return m;
}

/* The bin of a robot-frame angle (rad) among bins from angle_min, counter-clockwise (sign 1) or clockwise (sign -1),
 * over one turn (ld19._py.bins.bin_min). */
static inline int64_t
bin_of(double angle, double angle_min, double sign, double inc, int64_t bins)
{
    double x = (angle - angle_min) * sign;
    if (x < 0.0 || x >= LD_TWO_PI) {
        x = py_mod(x, LD_TWO_PI);
    }
    int64_t b = (int64_t)(x / inc);
    return b < bins - 1 ? b : bins - 1;
}

/* Fold point (r, intensity) into its bin's minimum: the first point wins ties; NaN never enters a bin. */
static inline void
bin_point(double r, unsigned intensity, int64_t b, float *ranges_out, float *intens_out, double *best)
{
    /* Written as selects; gcc makes a branch of it, which measured faster than forced conditional moves (most points
     * are the first of their bin, so they win and the branch predicts well). */
    int win = r < best[b];
    best[b] = win ? r : best[b];
    ranges_out[b] = win ? (float)r : ranges_out[b];
    intens_out[b] = win ? (float)intensity : intens_out[b];
}

void
ld_bin_timing(double first_angle, double frequency, int mirrored, double angle_min, int64_t bins, double sign,
              double *delay, double *time_increment, double *scan_time)
{
    double stime = frequency > 0.0 ? 1.0 / frequency : 0.0;
    double sweep = mirrored ? 1.0 : -1.0;
    double centre = angle_min + sign * (LD_TWO_PI / (double)bins * 0.5);
    *delay = py_mod((centre - first_angle) * sweep, LD_TWO_PI) / LD_TWO_PI * stime;
    *time_increment = sweep * sign * stime / (double)bins;
    *scan_time = stime;
}

static void
bin_reset(float *ranges_out, float *intens_out, double *best, int64_t bins)
{
    for (int64_t b = 0; b < bins; b++) {
        ranges_out[b] = NAN;
        intens_out[b] = NAN;
        best[b] = INFINITY;
    }
}

void
ld_bin(const double *angle, const double *range, const uint8_t *inten, int64_t n, double angle_min, int64_t bins,
       double sign, float *ranges_out, float *intens_out, double *best)
{
    double inc = LD_TWO_PI / (double)bins;
    bin_reset(ranges_out, intens_out, best, bins);
    for (int64_t j = 0; j < n; j++) {
        if (isfinite(range[j])) {
            bin_point(range[j], inten[j], bin_of(angle[j], angle_min, sign, inc, bins), ranges_out, intens_out, best);
        }
    }
}
