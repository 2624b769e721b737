/*
 * Scan assembly in plain C (no Python API): packets in, closed revolutions out through a callback.
 * The rules are those of the pure-Python twin (ld19/_py/: assemble.py, near.py, bins.py, clock.py, feed.py): assemble.c (revolutions,
 * points, flags), near.c (the near filter), bins.c (fixed bins), clock.c (host clock); ld19/_bind binds them.
 */
#ifndef LD19_ASSEMBLE_H
#define LD19_ASSEMBLE_H

#include <math.h>
#include <stdint.h>

#include "frames.h"

/* Flag bits of a point (ld19.filters). */
#define LD_NO_RETURN 1
#define LD_OUT_OF_RANGE 2
#define LD_MASKED 4
#define LD_LOW_INTENSITY 8
#define LD_BODY 16
#define LD_NEAR_FILTER 32

#define LD_TWO_PI (2.0 * M_PI)

#define LD_HOST_SAMPLES 1024 /* ld19._py.clock.HOST_SAMPLES: the host-clock window keeps at most this many */

/* The resolved configuration (ld19.scan_config.ResolvedConfig in the assembler's units). */
typedef struct {
    ld_limits limits;       /* the plausibility rule: packets that break it are rejected and counted */
    int64_t limit;          /* points per scan at most (the runaway guard) */
    double max_gap_ms;      /* device ms */
    double max_gap_units;   /* 0.01 degree */
    int mirrored;
    double shift;           /* (yaw_offset + pi) mod 2*pi, rad */
    int n_sectors;
    const double *sectors;  /* n_sectors (start, width) pairs, rad; owned by the caller */
    double range_min, range_max, body_radius; /* m */
    int min_intensity;
    int near_filter;
    int include_incomplete;
    double tx_time;         /* s: time one packet takes on the wire */
    double host_window;     /* s of device time */
} ld_config;

/* One closed scan: its points are the first n entries of the assembler's point arrays. */
typedef struct {
    int64_t n;
    int complete;
    int64_t lost;
    double start_time, duration, frequency; /* s, s, Hz (device clock) */
} ld_scan_info;

typedef struct ld_assembler ld_assembler;
/* Called for each scan to return; returns 0, or -1 to abort (the caller's error). */
typedef int (*ld_emit_fn)(void *ctx, const ld_assembler *a, const ld_scan_info *info);

struct ld_assembler {
    ld_config cfg;
    /* the packet before the next one */
    int has_prev;
    int64_t p_start, p_end, p_ts, p_speed, t_ms;
    /* the open scan */
    int64_t open_n, open_lost, open_speed_sum;
    int open_wrap; /* it began at a wrap (a crossing of 0 degrees) */
    double *native, *time, *angle, *range; /* capacity cfg.limit */
    uint16_t *dist;
    uint8_t *inten, *flags;
    int64_t *work;                           /* near-filter work arrays: 6 x cfg.limit */
    /* host clock: a monotonic deque in a ring of LD_HOST_SAMPLES */
    double host_dev[LD_HOST_SAMPLES], host_val[LD_HOST_SAMPLES];
    int host_head, host_len;
    /* counters */
    int64_t packets, rejected, lost_packets, scans, partial_scans, partial_dropped;
    int64_t points_returned, points_dropped;
};

/* Allocate the point arrays; returns 0, or -1 when out of memory. */
int ld_assembler_init(ld_assembler *a, const ld_config *cfg);
void ld_assembler_free(ld_assembler *a);

/* Push one PACKET_DTYPE record (44 bytes); closed scans go to emit. Returns 0 or the callback's -1. */
int ld_push(ld_assembler *a, const uint8_t *record, ld_emit_fn emit, void *ctx);

/* Close the open scan as incomplete (returned only with include_incomplete) and start afresh. */
int ld_flush(ld_assembler *a, ld_emit_fn emit, void *ctx);

/* Device time (s) just after the last packet pushed reached the host (for ld_host_update); needs has_prev. */
double ld_last_arrival(const ld_assembler *a);

/* Add a host-clock sample (arrival host_time of the data ending at device_time); returns the offset estimate. */
double ld_host_update(ld_assembler *a, double device_time, double host_time);

/* The vendor near filter on the open scan's first n points (near.c): removed points get LD_NEAR_FILTER and a NaN
 * range; gap_max in degrees. Uses the assembler's work arrays. */
void ld_near_filter(ld_assembler *a, int64_t n, double gap_max);

/* Fixed-bin minimum of one turn from angle_min, counter-clockwise (sign 1) or clockwise (sign -1): bins equal bins
 * of n points; best is scratch[bins]. */
void ld_bin(const double *angle, const double *range, const uint8_t *inten, int64_t n, double angle_min,
            int64_t bins, double sign, float *ranges_out, float *intens_out, double *best);

/* ld19.scan.bin_timing: the delay (s) from a scan's first point (robot angle first_angle) to the sweep of bin 0's
 * centre, and the time_increment and scan_time (s) of its bins, operation for operation as in Python. */
void ld_bin_timing(double first_angle, double frequency, int mirrored, double angle_min, int64_t bins, double sign,
                   double *delay, double *time_increment, double *scan_time);

#endif
