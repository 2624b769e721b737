/*
 * The LD19 frame scanner in plain C (no Python API): finds CRC-checked, plausible frames in a byte buffer.
 * The rules are those of ld19/_py/frames.py and ld19/protocol.py (see frames.c); ld19/_bind binds them to Python
 * and the fuzz harnesses in .ci/fuzz/ call them directly.
 */
#ifndef LD19_FRAMES_H
#define LD19_FRAMES_H

#include <stddef.h>
#include <stdint.h>

#define LD_HEADER 0x54
#define LD_VER_LEN 0x2C
#define LD_HEALTH_TYPE 0xE0
#define LD_DEVICE_INFO_TYPE 0x0F

#define LD_PACKET_LEN 47
#define LD_HEALTH_LEN 4
#define LD_DEVICE_INFO_LEN 23
#define LD_POINTS 12
#define LD_RECORD_SIZE 44 /* ld19.protocol.PACKET_DTYPE: 4 x u16, 12 x u16 distance, 12 x u8 intensity */

#define LD_ANGLE_UNITS 36000   /* 0.01 degree per turn */
#define LD_TIMESTAMP_MODULO 30000

/* What makes a CRC-valid packet plausible for a model (ld19.protocol.Plausibility). */
typedef struct {
    int64_t max_speed;          /* deg/s */
    int64_t samples_per_second; /* points per second */
} ld_limits;

/* Counters and outputs of one scan of a buffer; the caller merges them into its own state. */
typedef struct {
    int64_t packets;
    int64_t crc_errors;
    int64_t rejected;
    int64_t bytes_skipped;
    int64_t health_frames;
    int64_t info_frames;
    const uint8_t *last_health; /* start of the last good health frame in the scanned buffer, or NULL */
    const uint8_t *last_info;   /* same for device-info frames */
    uint8_t *out;               /* next free PACKET_DTYPE record of the output (room for every packet found) */
} ld_scan_state;

/* Little-endian u16 at p. */
static inline unsigned
ld_u16(const uint8_t *p)
{
    return (unsigned)p[0] | ((unsigned)p[1] << 8);
}

/* Initialise the CRC tables (idempotent; call once before any other function). */
void ld_frames_init(void);

/* CRC-8 of len bytes (poly 0x4D, init 0); a good frame, CRC byte included, gives 0. len <= 47. */
unsigned ld_crc(const uint8_t *p, int len);

/* 1 when a packet's header fields are possible for the model (ld19.protocol.Plausibility: angles and timestamp
 * within their modulo, speed at most max_speed, a span of at most 3 times what the speed turns in 11 sample
 * periods plus 2 degrees). Inline: the scanner and the assembler call it for every packet. */
static inline int
ld_plausible_fields(int64_t speed, int64_t start, int64_t end, int64_t ts, const ld_limits *limits)
{
    if (start >= LD_ANGLE_UNITS || end >= LD_ANGLE_UNITS || ts >= LD_TIMESTAMP_MODULO || speed > limits->max_speed) {
        return 0;
    }
    int64_t span = end >= start ? end - start : end - start + LD_ANGLE_UNITS;
    int64_t sps = limits->samples_per_second;
    return span * sps <= 3 * 1100 * speed + 200 * sps;
}

/* 1 when the 47 wire bytes of a CRC-valid packet hold possible field values for the model (frames.c). */
int ld_plausible(const uint8_t *wire, const ld_limits *limits);

/*
 * Scan buf[pos:n], deciding every position below limit (limit <= n); frames that start below limit may extend
 * up to n. Returns where scanning stopped: >= limit when every position below limit was decided, or < limit at a
 * candidate frame that needs bytes beyond n (to be kept for the next call). Packets are written to st->out.
 */
ptrdiff_t ld_scan(const uint8_t *buf, ptrdiff_t n, ptrdiff_t pos, ptrdiff_t limit, const ld_limits *limits,
                  ld_scan_state *st);

/* A decoder's state: counters since creation, the kept partial frame, the last health/info frames. */
typedef struct {
    ld_limits limits;
    int64_t bytes_fed, packets, crc_errors, rejected, bytes_skipped, health_frames, info_frames;
    ptrdiff_t pending_len; /* < 47 */
    uint8_t pending[LD_PACKET_LEN];
    int has_health, has_info;
    uint8_t last_health[LD_HEALTH_LEN], last_info[LD_DEVICE_INFO_LEN];
} ld_decoder;

/* Records (ld_decode's out) that n more bytes can complete at the most. */
static inline ptrdiff_t
ld_decode_bound(const ld_decoder *d, ptrdiff_t n)
{
    return (d->pending_len + n) / LD_PACKET_LEN;
}

/* Decode src[0:n] after the kept bytes: PACKET_DTYPE records to out (room for ld_decode_bound records); returns
 * how many. Every byte is accounted for: bytes_fed = 47 packets + 4 health + 23 info + skipped + pending_len. */
ptrdiff_t ld_decode(ld_decoder *d, const uint8_t *src, ptrdiff_t n, uint8_t *out);

#endif
