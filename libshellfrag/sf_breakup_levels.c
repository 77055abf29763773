/*
 * Streaming-mode walk of one tree, a level at a time, with no unpredictable branch.
 *
 * It visits the same nodes and draws the same random numbers as the depth-first walk of
 * sf_breakup_walk.c (node id of the tree keyed `key` gets sf__mix64(key + id * phi): low
 * 32 bits break, high 32 bits side) and gives the same counts per (g, i) cell; only the
 * order differs, and counts do not depend on it.
 *
 * Why: in depth-first order every node ends in a branch on its break decision, which is
 * a coin flip with probability p, so it mispredicts about half the time and the next
 * node's hash cannot start before the flip is resolved. Here the two halves of a broken
 * fragment are kept as one sibling pair (they share g and i), and up to SF__BK_BATCH
 * pairs of one level are processed in a straight loop: each pair's children are written
 * unconditionally and the write position advances by the break bit, so independent
 * hashes overlap in the pipeline.
 *
 * Memory stays bounded whatever the tree size: the deepest non-empty level is always
 * taken next, so a level receives children only while it is empty and never holds more
 * than 2 SF__BK_BATCH pairs. Pairs of level G - 1 have only final children: they are
 * counted into a packed per-i accumulator instead of being queued.
 */
#include "sf_breakup_internal.h"

#define PHI 0x9e3779b97f4a7c15ULL
#define LO32 0xffffffffULL

/* Fields of ws->last[i]: final pairs of level G - 1, final halves of its broken pairs
 * that halved b (cell (G, i)) and that halved a (cell (G, i + 1)); 21 bits each. */
#define LAST_SHIFT 21
#define LAST_MASK ((1ULL << LAST_SHIFT) - 1)
#define LAST_MAX_PAIRS (1u << 19) /* a field grows by at most 2 per pair */

static inline unsigned cell_of(unsigned g, unsigned i) { return ((g * (g + 1)) >> 1) + i; }

/* One batch of pairs of level g < G - 1: count the final nodes, queue the broken ones'
 * children into (dx, di). Returns the number of pairs queued. */
static uint32_t level_pairs(const uint64_t *restrict sx, const uint32_t *restrict si, uint32_t n,
                            uint64_t key, uint64_t bthr, const uint64_t *restrict thr2,
                            unsigned cbase, uint64_t *restrict dx, uint32_t *restrict di,
                            uint64_t *restrict cnt, uint16_t *restrict touched, uint32_t *nt_io)
{
    uint32_t m = 0, nt = *nt_io;
    for (uint32_t k = 0; k < n; k++) {
        const uint64_t x = sx[k];
        const uint32_t i = si[k];
        const uint64_t r0 = sf__mix64(x), r1 = sf__mix64(x + PHI);
        const uint64_t th = thr2[2 * i]; /* side threshold of shape d = 2 i - g */
        const uint32_t b0 = (r0 & LO32) < bthr, b1 = (r1 & LO32) < bthr;
        const uint32_t s0 = (r0 >> 32) < th, s1 = (r1 >> 32) < th;
        const uint64_t xc = 2 * x - key; /* key + 2 id phi: first child of the left node */
        dx[m] = xc;
        di[m] = i + s0;
        m += b0;
        dx[m] = xc + 2 * PHI;
        di[m] = i + s1;
        m += b1;
        sf__bk_count(cnt, touched, &nt, cbase + i, 2 - b0 - b1);
    }
    *nt_io = nt;
    return m;
}

/* One batch of pairs of level G - 1 into the packed accumulator last[i]. */
static void last_pairs(const uint64_t *restrict sx, const uint32_t *restrict si, uint32_t n,
                       uint64_t bthr, const uint64_t *restrict thr2, uint64_t *restrict last)
{
    for (uint32_t k = 0; k < n; k++) {
        const uint64_t x = sx[k];
        const uint32_t i = si[k];
        const uint64_t r0 = sf__mix64(x), r1 = sf__mix64(x + PHI);
        const uint64_t th = thr2[2 * i];
        const uint64_t b0 = (r0 & LO32) < bthr, b1 = (r1 & LO32) < bthr;
        const uint64_t a0 = b0 & ((r0 >> 32) < th), a1 = b1 & ((r1 >> 32) < th);
        const uint64_t na = a0 + a1, nb = b0 + b1 - na;
        last[i] += (2 - b0 - b1) + (nb << LAST_SHIFT) + (na << (2 * LAST_SHIFT));
    }
}

static void flush_last(unsigned G, sf__bk_scratch *ws)
{
    const unsigned cl = cell_of(G - 1, 0), cg = cell_of(G, 0);
    for (unsigned i = 0; i < G; i++) {
        const uint64_t v = ws->last[i];
        if (!v) continue;
        ws->last[i] = 0;
        sf__bk_count(ws->cnt, ws->touched, &ws->n_touched, cl + i, v & LAST_MASK);
        sf__bk_count(ws->cnt, ws->touched, &ws->n_touched, cg + i,
                     2 * ((v >> LAST_SHIFT) & LAST_MASK));
        sf__bk_count(ws->cnt, ws->touched, &ws->n_touched, cg + i + 1,
                     2 * (v >> (2 * LAST_SHIFT)));
    }
    ws->last_pairs = 0;
}

void sf__bk_walk_levels(const sf__bk_tables *t, uint64_t key, sf__bk_scratch *ws)
{
    const unsigned G = t->G;
    const uint64_t bthr = t->break_thr;
    const uint64_t r = sf__mix64(key + PHI); /* the root, id 1 */
    if (G == 0 || (r & LO32) >= bthr) {
        sf__bk_count(ws->cnt, ws->touched, &ws->n_touched, 0, 1);
        return;
    }
    const unsigned s = (r >> 32) < t->side_thr[SF__BK_DOFF];
    if (G == 1) {
        sf__bk_count(ws->cnt, ws->touched, &ws->n_touched, cell_of(1, s), 2);
        return;
    }
    ws->qx[1][0] = key + 2 * PHI;
    ws->qi[1][0] = s;
    ws->qn[1] = 1;
    unsigned g = 1;
    for (;;) {
        uint32_t n = ws->qn[g];
        if (!n) {
            if (--g == 0) break;
            continue;
        }
        if (n > SF__BK_BATCH) n = SF__BK_BATCH;
        const uint32_t from = ws->qn[g] -= n; /* take the last n, like a stack */
        const uint64_t *thr2 = t->side_thr + SF__BK_DOFF - g;
        if (g + 1 < G) {
            uint32_t m = level_pairs(ws->qx[g] + from, ws->qi[g] + from, n, key, bthr, thr2,
                                     cell_of(g, 0), ws->qx[g + 1], ws->qi[g + 1], ws->cnt,
                                     ws->touched, &ws->n_touched);
            ws->qn[g + 1] = m;
            g += m != 0;
        } else {
            if (ws->last_pairs + n > LAST_MAX_PAIRS) flush_last(G, ws);
            ws->last_pairs += n;
            last_pairs(ws->qx[g] + from, ws->qi[g] + from, n, bthr, thr2, ws->last);
        }
    }
    if (ws->last_pairs) flush_last(G, ws);
}
