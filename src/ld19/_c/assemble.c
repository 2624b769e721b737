/*
 * Scan assembly, one packet at a time. The rules (ld19/_py/assemble.py is the twin, with the same names):
 *
 * - wrap: a revolution ends where the native angle passes 0: between packets (start < previous end) or inside
 *   one (end < start: the first point whose start + diff * i / 11 reaches 36000 begins the next scan);
 * - reset: the first packet, a device-time step over max_gap_ms, the clock going backwards (a step over 15 s
 *   modulo 30 s), or an angle jump over max_gap_units ends the scan and starts a fresh one; scans on either side
 *   of a reset are incomplete and no packets are counted lost across it;
 * - lost packets: the gap from the previous packet's last point to this packet's first, over the previous
 *   packet's point step, gives round((gap / step - 1) / 12) missing packets, charged to the scan holding the
 *   gap's midpoint;
 * - runaway guard: a scan never exceeds cfg.limit points (a point beyond it starts a fresh, incomplete scan);
 * - a scan is complete when it begins and ends at a wrap.
 *
 * Per point: the native angle (deg), device time (s), robot-frame angle (rad, [-pi, pi)), flags and range (m,
 * NaN when flagged). Floating-point expressions are written in the twin's order and built without contraction
 * (-ffp-contract=off), so both give the same bits.
 */
#include "assemble.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define WRAP 1
#define RESET 0

int
ld_assembler_init(ld_assembler *a, const ld_config *cfg)
{
    memset(a, 0, sizeof *a);
    a->cfg = *cfg;
    size_t n = (size_t)cfg->limit + LD_POINTS; /* a packet's points are written before the limit is checked */
    a->native = malloc(n * sizeof(double));
    a->time = malloc(n * sizeof(double));
    a->angle = malloc(n * sizeof(double));
    a->range = malloc(n * sizeof(double));
    a->dist = malloc(n * sizeof(uint16_t));
    a->inten = malloc(n);
    a->flags = malloc(n);
    a->work = malloc(6 * (size_t)cfg->limit * sizeof(int64_t));
    if (!a->native || !a->time || !a->angle || !a->range || !a->dist || !a->inten || !a->flags || !a->work) {
        ld_assembler_free(a);
        return -1;
    }
    return 0;
}

void
ld_assembler_free(ld_assembler *a)
{
    free(a->native);
    free(a->time);
    free(a->angle);
    free(a->range);
    free(a->dist);
    free(a->inten);
    free(a->flags);
    free(a->work);
    a->native = a->time = a->angle = a->range = NULL;
    a->dist = NULL;
    a->inten = a->flags = NULL;
    a->work = NULL;
}

/* x folded into [0, 2*pi) for |x| < 6*pi, by adding or subtracting 2*pi (the twin's _fold_2pi). */
static inline double
wrap_2pi(double x)
{
    while (x < 0.0) {
        x += LD_TWO_PI;
    }
    while (x >= LD_TWO_PI) {
        x -= LD_TWO_PI;
    }
    return x;
}

/* End the open scan at a boundary of the given kind; return it if it is complete or partial scans are wanted. */
static int
close_scan(ld_assembler *a, int kind, ld_emit_fn emit, void *ctx)
{
    int64_t n = a->open_n;
    if (n == 0) {
        return 0; /* only at a stream's first packet: nothing is open yet */
    }
    ld_scan_info info;
    info.n = n;
    info.complete = a->open_wrap && kind == WRAP;
    info.lost = a->open_lost;
    double mean_speed = (double)a->open_speed_sum / (double)n;
    info.start_time = a->time[0];
    info.duration = a->time[n - 1] - a->time[0];
    info.frequency = mean_speed / 360.0;
    a->open_n = 0;
    a->open_lost = 0;
    a->open_speed_sum = 0;
    a->open_wrap = kind == WRAP;
    int rc = 0;
    if (info.complete) {
        a->scans++;
    }
    else {
        a->partial_scans++;
    }
    if (!info.complete && !a->cfg.include_incomplete) {
        a->partial_dropped++;
        a->points_dropped += n;
    }
    else {
        if (a->cfg.near_filter) {
            ld_near_filter(a, n, 2.0 * mean_speed / (double)a->cfg.limits.samples_per_second);
        }
        a->points_returned += n;
        a->lost_packets += info.lost;
        rc = emit(ctx, a, &info);
    }
    return rc;
}

/* The 12 points of packet rec (native angle, time, robot angle, range, flags) at index base of the point arrays. */
static void
compute_points(ld_assembler *a, const uint8_t *rec, int64_t start, int64_t end, int64_t speed, int64_t base)
{
    const ld_config *c = &a->cfg;
    double *restrict nd = a->native + base, *restrict tm = a->time + base, *restrict th = a->angle + base;
    double *restrict rg = a->range + base;
    uint16_t *restrict dist = a->dist + base;
    uint8_t *restrict fl = a->flags + base;
    const uint8_t *inten = rec + 8 + 2 * LD_POINTS;
    double sps = (double)c->limits.samples_per_second;
    double s = (double)start, diff = (double)end - s;
    if (diff < 0.0) {
        diff += 36000.0;
    }
    double sp = (double)speed;
    double a_coef = sp > 0.0 ? 1.0 / (sp * 100.0) : 0.0;
    double b_coef = sp > 0.0 ? 0.0 : 1.0 / sps;
    double t0 = (double)a->t_ms / 1000.0;
    double sign = c->mirrored ? 1.0 : -1.0, shift = c->shift;
    for (int i = 0; i < LD_POINTS; i++) {
        double off = diff * (double)i / 11.0; /* product first: exact where a point lands on 0 deg */
        double ang = s + off;
        ang = ang >= 36000.0 ? ang - 36000.0 : ang;
        nd[i] = ang / 100.0;
        double t = shift + sign * (nd[i] * (M_PI / 180.0));
        t = t < 0.0 ? t + LD_TWO_PI : t;
        t = t >= LD_TWO_PI ? t - LD_TWO_PI : t;
        th[i] = t - M_PI;
        tm[i] = t0 + off * a_coef + (double)i * b_coef;
    }
    memcpy(a->inten + base, inten, LD_POINTS);
    for (int i = 0; i < LD_POINTS; i++) {
        dist[i] = (uint16_t)ld_u16(rec + 8 + 2 * i);
        double r = (double)dist[i] * 0.001;
        fl[i] = (uint8_t)(dist[i] == 0 ? LD_NO_RETURN : (r < c->range_min || r > c->range_max) ? LD_OUT_OF_RANGE : 0);
        rg[i] = r;
    }
    /* The optional tests only where configured (ld19._py.assemble.point_flags has the same bits). */
    if (c->body_radius > 0.0) {
        for (int i = 0; i < LD_POINTS; i++) {
            fl[i] |= (uint8_t)(dist[i] != 0 && rg[i] < c->body_radius ? LD_BODY : 0);
        }
    }
    if (c->min_intensity > 0) {
        for (int i = 0; i < LD_POINTS; i++) {
            fl[i] |= (uint8_t)((int)inten[i] < c->min_intensity ? LD_LOW_INTENSITY : 0);
        }
    }
    for (int q = 0; q < c->n_sectors; q++) {
        for (int i = 0; i < LD_POINTS; i++) {
            fl[i] |= (uint8_t)(wrap_2pi(th[i] - c->sectors[2 * q]) <= c->sectors[2 * q + 1] ? LD_MASKED : 0);
        }
    }
    for (int i = 0; i < LD_POINTS; i++) {
        rg[i] = fl[i] == 0 ? rg[i] : NAN;
    }
}

/* Move count points from index from to the front of the point arrays (they begin the next scan). */
static void
move_points(ld_assembler *a, int64_t from, int64_t count)
{
    size_t k = (size_t)count;
    memmove(a->native, a->native + from, k * sizeof(double));
    memmove(a->time, a->time + from, k * sizeof(double));
    memmove(a->angle, a->angle + from, k * sizeof(double));
    memmove(a->range, a->range + from, k * sizeof(double));
    memmove(a->dist, a->dist + from, k * sizeof(uint16_t));
    memmove(a->inten, a->inten + from, k);
    memmove(a->flags, a->flags + from, k);
}

/* Packets missing in an angle gap (0.01 deg) after the previous packet, from that packet's point step. */
static inline int64_t
lost_in_gap(const ld_assembler *a, int64_t gap)
{
    int64_t p_diff = a->p_end - a->p_start;
    if (p_diff < 0) {
        p_diff += LD_ANGLE_UNITS;
    }
    double sps = (double)a->cfg.limits.samples_per_second;
    double step = p_diff > 0 ? (double)p_diff / 11.0 : (double)a->p_speed * 100.0 / sps;
    /* The divisions are skipped where the exact ratio gap / step is at most 6, as in every packet that follows its
     * predecessor: the formula gives 0 there (it needs a ratio near 7 for one lost packet), so no result changes. */
    int64_t far = p_diff > 0 ? gap * 11 > 6 * p_diff : gap * a->cfg.limits.samples_per_second > 6 * 100 * a->p_speed;
    if (!(step > 0.0 && far)) {
        return 0;
    }
    int64_t lost = (int64_t)floor(((double)gap / step - 1.0) / 12.0 + 0.5);
    return lost > 0 ? lost : 0;
}

/* The packet's 12 points join the open scan, closing it at a wrap inside the packet or at the limit; lost packets
 * are charged to the scan its first point joins. Returns 0 or the callback's -1. */
static inline int
add_points(ld_assembler *a, const uint8_t *rec, int64_t start, int64_t end, int64_t speed, int64_t lost,
           ld_emit_fn emit, void *ctx)
{
    int64_t wrap_at = -1; /* no wrap inside this packet */
    if (end < start) {
        int64_t diff = end - start + LD_ANGLE_UNITS, need = (LD_ANGLE_UNITS - start) * 11;
        wrap_at = (need + diff - 1) / diff; /* 1..11 */
    }
    /* The packet's 12 points go straight after the open scan's, in branch-free loops the compiler vectorises; a
     * boundary inside the packet moves the points after it to the front once the scan before it is closed. */
    int64_t base = a->open_n;
    compute_points(a, rec, start, end, speed, base);
    int i = 0;
    while (i < LD_POINTS) {
        if (i == wrap_at && close_scan(a, WRAP, emit, ctx) < 0) {
            return -1;
        }
        if (a->open_n == a->cfg.limit && close_scan(a, RESET, emit, ctx) < 0) {
            return -1;
        }
        if (a->open_n != base + i) { /* a scan closed at point i: the packet's rest begins the next one */
            move_points(a, base + i, LD_POINTS - i);
            base = -i;
        }
        /* The run of points up to the next boundary (a wrap, or the open scan reaching the limit). */
        int stop = wrap_at > i ? (int)wrap_at : LD_POINTS;
        int64_t room = a->cfg.limit - a->open_n;
        if (stop - i > room) {
            stop = i + (int)room;
        }
        a->open_n += stop - i;
        a->open_speed_sum += speed * (stop - i);
        if (i == 0) {
            a->open_lost += lost;
        }
        i = stop;
    }
    return 0;
}

int
ld_push(ld_assembler *a, const uint8_t *rec, ld_emit_fn emit, void *ctx)
{
    const ld_config *c = &a->cfg;
    int64_t speed = ld_u16(rec), start = ld_u16(rec + 2), end = ld_u16(rec + 4), ts = ld_u16(rec + 6);
    if (!ld_plausible_fields(speed, start, end, ts, &c->limits)) {
        a->rejected++;
        return 0;
    }
    a->packets++;
    int first = !a->has_prev;
    if (first) {
        a->p_start = a->p_end = start;
        a->p_ts = ts;
        a->p_speed = speed;
        a->t_ms = ts;
        a->has_prev = 1;
    }
    int64_t step_ms = ts - a->p_ts;
    if (step_ms < 0) {
        step_ms += LD_TIMESTAMP_MODULO;
    }
    int backwards = step_ms > LD_TIMESTAMP_MODULO / 2;
    if (backwards || first) {
        step_ms = 0;
    }
    a->t_ms += step_ms;
    int64_t gap = start - a->p_end;
    if (gap < 0) {
        gap += LD_ANGLE_UNITS;
    }
    int reset = backwards || (double)step_ms > c->max_gap_ms || (double)gap > c->max_gap_units || first;
    int cross = start < a->p_end && !reset;
    int64_t lost = reset ? 0 : lost_in_gap(a, gap);
    int lost_before = cross && (double)a->p_end + (double)gap / 2.0 < (double)LD_ANGLE_UNITS;
    if (lost_before) {
        a->open_lost += lost;
    }
    if ((reset || cross) && close_scan(a, cross ? WRAP : RESET, emit, ctx) < 0) {
        return -1;
    }

    if (add_points(a, rec, start, end, speed, lost_before ? 0 : lost, emit, ctx) < 0) {
        return -1;
    }
    a->p_start = start;
    a->p_end = end;
    a->p_ts = ts;
    a->p_speed = speed;
    return 0;
}

int
ld_flush(ld_assembler *a, ld_emit_fn emit, void *ctx)
{
    int rc = close_scan(a, RESET, emit, ctx);
    a->has_prev = 0;
    a->open_n = a->open_lost = a->open_speed_sum = 0;
    a->open_wrap = 0;
    a->host_len = 0;
    return rc;
}

