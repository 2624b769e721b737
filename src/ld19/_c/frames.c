/*
 * The frame scanner. At the current position: take a complete frame with a known type byte (0x2C packet,
 * 0xE0 health, 0x0F device info), a good CRC and, for a packet, plausible fields, and jump past it; stop and keep
 * the bytes if they could still become such a frame; otherwise slide one byte (counting a CRC error when a
 * complete candidate failed its CRC, a rejection when a CRC-valid packet holds impossible fields). Every decision
 * depends only on the bytes of the candidate frame, so the result does not depend on how the stream is cut.
 *
 * Speed: the CRC uses one 256-entry table per byte position ("slicing-by-47": CRC-8 with init 0 and no xorout is
 * linear, so crc(frame) is the XOR of T[len-1-i][frame[i]], 47 independent look-ups the CPU overlaps); after a
 * good packet the next one is tried right where it should start; memchr() finds the next header otherwise.
 */
#include "frames.h"

#include <string.h>

/* crc_table[k][x]: CRC-8 of the byte x followed by k zero bytes. Filled once, read-only afterwards. */
static uint8_t crc_table[LD_PACKET_LEN][256];
/* Frame length for each type byte after the header; 0 = not a frame type. */
static uint8_t frame_length[256];
static int tables_ready;

void
ld_frames_init(void)
{
    if (tables_ready) {
        return;
    }
    for (int x = 0; x < 256; x++) {
        unsigned crc = (unsigned)x;
        for (int bit = 0; bit < 8; bit++) {
            crc = (crc & 0x80) ? ((crc << 1) ^ 0x4D) & 0xFF : (crc << 1) & 0xFF;
        }
        crc_table[0][x] = (uint8_t)crc;
    }
    /* Appending a zero byte to a message whose CRC is c gives CRC table[0][c]. */
    for (int k = 1; k < LD_PACKET_LEN; k++) {
        for (int x = 0; x < 256; x++) {
            crc_table[k][x] = crc_table[0][crc_table[k - 1][x]];
        }
    }
    memset(frame_length, 0, sizeof frame_length);
    frame_length[LD_VER_LEN] = LD_PACKET_LEN;
    frame_length[LD_HEALTH_TYPE] = LD_HEALTH_LEN;
    frame_length[LD_DEVICE_INFO_TYPE] = LD_DEVICE_INFO_LEN;
    tables_ready = 1;
}

/* ld_crc, inlined where the scanner calls it (with a constant length for packets, so it unrolls). */
static inline unsigned
crc_of(const uint8_t *p, int len)
{
    /* Several accumulators so the XORs form a shallow tree rather than one long chain. */
    unsigned a = 0, b = 0, c = 0, d = 0;
    int i = 0;
    for (; i + 4 <= len; i += 4) {
        a ^= crc_table[len - 1 - i][p[i]];
        b ^= crc_table[len - 2 - i][p[i + 1]];
        c ^= crc_table[len - 3 - i][p[i + 2]];
        d ^= crc_table[len - 4 - i][p[i + 3]];
    }
    for (; i < len; i++) {
        a ^= crc_table[len - 1 - i][p[i]];
    }
    return a ^ b ^ c ^ d;
}

unsigned
ld_crc(const uint8_t *p, int len)
{
    return crc_of(p, len);
}

/* The 47-byte case with a constant length, so the compiler unrolls it and folds the table offsets. */
static inline unsigned
packet_crc(const uint8_t *p)
{
    return crc_of(p, LD_PACKET_LEN);
}

int
ld_plausible(const uint8_t *w, const ld_limits *limits)
{
    return ld_plausible_fields(ld_u16(w + 2), ld_u16(w + 4), ld_u16(w + 42), ld_u16(w + 44), limits);
}

/* One 47-byte wire packet to one 44-byte PACKET_DTYPE record: both little-endian, so a pure byte shuffle. */
static inline void
emit_packet(uint8_t *o, const uint8_t *w)
{
    memcpy(o, w + 2, 4);      /* speed, start_angle */
    memcpy(o + 4, w + 42, 4); /* end_angle, timestamp */
    for (int i = 0; i < LD_POINTS; i++) {
        o[8 + 2 * i] = w[6 + 3 * i];
        o[9 + 2 * i] = w[7 + 3 * i];
        o[8 + 2 * LD_POINTS + i] = w[8 + 3 * i];
    }
}

/* One function of about 70 lines on purpose: it is the decoder's hot loop, and keeping the fast path, the slow path
 * and their counters in one body keeps the counters and the output pointer in registers throughout. */
ptrdiff_t
ld_scan(const uint8_t *buf, ptrdiff_t n, ptrdiff_t pos, ptrdiff_t limit, const ld_limits *limits, ld_scan_state *st)
{
    uint8_t *out = st->out;
    int64_t packets = 0, skipped = 0, crc_errors = 0, rejected = 0;

    while (pos < limit) {
        /* Aligned fast path: a run of back-to-back good packets. */
        while (pos < limit && n - pos >= LD_PACKET_LEN && buf[pos] == LD_HEADER && buf[pos + 1] == LD_VER_LEN &&
               packet_crc(buf + pos) == 0 && ld_plausible(buf + pos, limits)) {
            emit_packet(out, buf + pos);
            out += LD_RECORD_SIZE;
            packets++;
            pos += LD_PACKET_LEN;
        }
        if (pos >= limit) {
            break;
        }
        const uint8_t *h = memchr(buf + pos, LD_HEADER, (size_t)(limit - pos));
        if (h == NULL) {
            skipped += limit - pos;
            pos = limit;
            break;
        }
        ptrdiff_t j = h - buf;
        skipped += j - pos;
        pos = j;
        if (j + 1 >= n) {
            break; /* a lone header byte at the end: wait for its type byte */
        }
        int len = frame_length[buf[j + 1]];
        if (len == 0) {
            skipped++;
            pos = j + 1;
            continue;
        }
        if (j + len > n) {
            break; /* a candidate frame that is not complete yet */
        }
        if (crc_of(buf + j, len) != 0) {
            crc_errors++;
            skipped++;
            pos = j + 1;
            continue;
        }
        if (len == LD_PACKET_LEN) {
            if (!ld_plausible(buf + j, limits)) {
                rejected++;
                skipped++;
                pos = j + 1;
                continue;
            }
            emit_packet(out, buf + j);
            out += LD_RECORD_SIZE;
            packets++;
        }
        else if (len == LD_HEALTH_LEN) {
            st->health_frames++;
            st->last_health = buf + j;
        }
        else {
            st->info_frames++;
            st->last_info = buf + j;
        }
        pos = j + len;
    }
    st->out = out;
    st->packets += packets;
    st->bytes_skipped += skipped;
    st->crc_errors += crc_errors;
    st->rejected += rejected;
    return pos;
}

ptrdiff_t
ld_decode(ld_decoder *d, const uint8_t *src, ptrdiff_t n, uint8_t *out)
{
    ld_scan_state st;
    memset(&st, 0, sizeof st);
    st.out = out;
    const ptrdiff_t p = d->pending_len;
    /*
     * The kept bytes and the new data are not contiguous. Positions inside the kept bytes are decided in a small
     * joint buffer holding them plus the first 47 new bytes (enough for any frame starting there); the scan then
     * goes on in the caller's buffer itself, so large inputs are never copied.
     */
    uint8_t joint[2 * LD_PACKET_LEN];
    const uint8_t *rest = NULL; /* where the bytes to keep start */
    ptrdiff_t rest_len = 0, pos = 0;
    if (p > 0) {
        ptrdiff_t m = n < LD_PACKET_LEN ? n : LD_PACKET_LEN;
        memcpy(joint, d->pending, (size_t)p);
        if (m > 0) {
            memcpy(joint + p, src, (size_t)m);
        }
        if (m == n) { /* everything fits in the joint buffer */
            pos = ld_scan(joint, p + m, 0, p + m, &d->limits, &st);
            rest = joint + pos;
            rest_len = p + m - pos;
        }
        else {
            /* Deciding positions below p never needs more than 46 of the new bytes, so this cannot stop early. */
            pos = ld_scan(joint, p + m, 0, p, &d->limits, &st) - p;
        }
    }
    if (rest == NULL) {
        pos = ld_scan(src, n, pos, n, &d->limits, &st);
        rest = src + pos;
        rest_len = n - pos;
    }
    /* Copy the last health/info frames while their buffer (joint or the caller's) is still valid. */
    if (st.last_health != NULL) {
        memcpy(d->last_health, st.last_health, LD_HEALTH_LEN);
        d->has_health = 1;
    }
    if (st.last_info != NULL) {
        memcpy(d->last_info, st.last_info, LD_DEVICE_INFO_LEN);
        d->has_info = 1;
    }
    /* rest_len < 47 by the scanning rule: a kept candidate lacks at least one byte of its frame. */
    memmove(d->pending, rest, (size_t)rest_len);
    d->pending_len = rest_len;
    d->bytes_fed += n;
    d->packets += st.packets;
    d->crc_errors += st.crc_errors;
    d->rejected += st.rejected;
    d->bytes_skipped += st.bytes_skipped;
    d->health_frames += st.health_frames;
    d->info_frames += st.info_frames;
    return (ptrdiff_t)st.packets;
}
