/*
 * The LD06/LD19 vendor's near-range noise filter on a closed scan (ld19._py.near.near_filter is the twin).
 */
#include "assemble.h"

#include <string.h>

static int
splits(double gap, double d_prev, double d_next, double gap_max)
{
    return gap > gap_max || fabs(d_next - d_prev) > 0.03 * d_prev;
}

/* Stable sort of idx[0:n] by key[idx] (bottom-up merge sort; a sorted input costs one pass). */
static void
sort_by(int64_t *idx, int64_t *tmp, const double *key, int64_t n)
{
    int64_t k = 1;
    while (k < n && key[idx[k - 1]] <= key[idx[k]]) {
        k++;
    }
    if (k >= n) {
        return;
    }
    for (int64_t width = 1; width < n; width *= 2) {
        for (int64_t lo = 0; lo < n; lo += 2 * width) {
            int64_t mid = lo + width < n ? lo + width : n;
            int64_t hi = lo + 2 * width < n ? lo + 2 * width : n;
            int64_t i = lo, j = mid, o = lo;
            while (i < mid && j < hi) {
                tmp[o++] = key[idx[j]] < key[idx[i]] ? idx[j++] : idx[i++];
            }
            while (i < mid) {
                tmp[o++] = idx[i++];
            }
            while (j < hi) {
                tmp[o++] = idx[j++];
            }
        }
        memcpy(idx, tmp, (size_t)n * sizeof *idx);
    }
}

/*
 * The LD06/LD19 vendor noise filter on the open scan's n points (ld19._py.near.near_filter): points under
 * 5000 mm, in angle order, form groups split by an angle gap over gap_max degrees or a distance change over 3 % of
 * the previous point's; the last and first groups merge across 0/360 when nothing separates them there. Groups
 * of more than 15 points stay; groups of 1-2 go unless their integer mean intensity is at least 220; others go
 * when it is 15 or less. Removed points get LD_NEAR_FILTER and a NaN range.
 */
void
ld_near_filter(ld_assembler *a, int64_t n, double gap_max)
{
    int64_t *order = a->work, *tmp = order + a->cfg.limit, *idx = tmp + a->cfg.limit;
    int64_t *group = idx + a->cfg.limit, *count = group + a->cfg.limit, *total = count + a->cfg.limit;
    const double *ang = a->native;
    for (int64_t k = 0; k < n; k++) {
        order[k] = k;
    }
    sort_by(order, tmp, ang, n);
    int64_t m = 0;
    for (int64_t k = 0; k < n; k++) {
        if (a->dist[order[k]] < 5000) {
            idx[m++] = order[k];
        }
    }
    if (m == 0) {
        return;
    }
    int64_t g = 0;
    group[0] = 0;
    for (int64_t k = 1; k < m; k++) {
        int64_t p = idx[k - 1], q = idx[k];
        if (splits(ang[q] - ang[p], (double)a->dist[p], (double)a->dist[q], gap_max)) {
            g++;
        }
        group[k] = g;
    }
    if (g > 0) {
        int64_t p = idx[m - 1], q = idx[0];
        if (!splits(ang[q] + 360.0 - ang[p], (double)a->dist[p], (double)a->dist[q], gap_max)) {
            for (int64_t k = 0; k < m; k++) {
                if (group[k] == g) {
                    group[k] = 0;
                }
            }
        }
    }
    memset(count, 0, (size_t)(g + 1) * sizeof *count);
    memset(total, 0, (size_t)(g + 1) * sizeof *total);
    for (int64_t k = 0; k < m; k++) {
        count[group[k]]++;
        total[group[k]] += a->inten[idx[k]];
    }
    /* Each group's verdict once (total becomes 1 where the group goes): one integer division per group, not one per
     * point (a 64-bit division costs tens of cycles). */
    for (int64_t q = 0; q <= g; q++) {
        int64_t c = count[q], mean = c > 0 ? total[q] / c : 0;
        total[q] = c > 0 && c <= 15 && ((c <= 2 && mean < 220) || (c > 2 && mean <= 15));
    }
    for (int64_t k = 0; k < m; k++) {
        if (total[group[k]]) {
            a->flags[idx[k]] |= LD_NEAR_FILTER;
            a->range[idx[k]] = NAN;
        }
    }
}
