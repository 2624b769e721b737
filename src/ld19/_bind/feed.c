/* One call's pass through a NativeStream: bytes decoded a slice at a time, records pushed through the assembler,
 * what closed collected (collect.c), the host clock sampled, and the call's result built. */

#include <string.h>

#include "stream.h"

static int
ensure_records(NativeStream *self, Py_ssize_t count)
{
    if (count <= self->records_cap) {
        return 0;
    }
    Py_ssize_t cap = count > 2 * self->records_cap ? count : 2 * self->records_cap;
    uint8_t *r = PyMem_Realloc(self->records, (size_t)cap * LD_RECORD_SIZE);
    if (r == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    self->records = r;
    self->records_cap = cap;
    return 0;
}

/* Push count records through the assembler into ctx's collector; returns 0, or -1 with the error set. */
static int
push_records(NativeStream *self, emit_ctx *ctx, const uint8_t *records, Py_ssize_t count)
{
    for (Py_ssize_t k = 0; k < count; k++) {
        if (ld_push(&self->asm_, records + k * LD_RECORD_SIZE, ldb_emit, ctx) < 0) {
            return -1;
        }
    }
    return 0;
}

/* The call's result from what it collected, after sampling the host clock if packets came (before: the packet
 * count when the call began). */
static PyObject *
finish(NativeStream *self, collector *c, int64_t before, int has_host, double host)
{
    if (has_host && self->asm_.packets > before) {
        ld_host_update(&self->asm_, ld_last_arrival(&self->asm_), host);
    }
    return c->bins_mode ? ldb_build_laserscans(self, c) : ldb_build_scans(self, c, ldb_offset_object(&self->asm_));
}

/* Push count records through the assembler, sample the host clock, and build the call's result. */
PyObject *
ldb_assemble(NativeStream *self, const uint8_t *records, Py_ssize_t count, int has_host, double host, int bins_mode)
{
    collector c;
    memset(&c, 0, sizeof c);
    c.bins_mode = bins_mode;
    emit_ctx ctx = {self, &c};
    int64_t before = self->asm_.packets;
    PyObject *result = push_records(self, &ctx, records, count) < 0 ? NULL : finish(self, &c, before, has_host, host);
    ldb_collector_free(&c);
    return result;
}

/* Decode and assemble data FEED_SLICE bytes at a time, so each slice's records are still in the cache when they
 * are pushed (a whole log at once would write and read back 44 bytes per packet through memory). */
PyObject *
ldb_decode_and_assemble(NativeStream *self, const Py_buffer *view, int has_host, double host, int bins_mode)
{
    collector c;
    memset(&c, 0, sizeof c);
    c.bins_mode = bins_mode;
    emit_ctx ctx = {self, &c};
    int64_t before = self->asm_.packets;
    PyObject *result = NULL;
    for (Py_ssize_t at = 0; at < view->len || at == 0; at += FEED_SLICE) {
        Py_buffer slice = *view;
        slice.buf = (char *)view->buf + at;
        slice.len = view->len - at < FEED_SLICE ? view->len - at : FEED_SLICE;
        if (ensure_records(self, ld_decode_bound(&self->dec, slice.len)) < 0) {
            goto done;
        }
        ptrdiff_t count = ldb_decode(&self->dec, &slice, self->records);
        if (push_records(self, &ctx, self->records, count) < 0) {
            goto done;
        }
    }
    result = finish(self, &c, before, has_host, host);
done:
    ldb_collector_free(&c);
    return result;
}
