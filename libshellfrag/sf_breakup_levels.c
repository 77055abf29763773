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
 * counted, not queued.
 *
 * A queued pair is (z, i), z = key + id phi + phi the state sf__mix64 hashes for its
 * left node (id even), z + phi that of the right one; the children pairs of the two have
 * states 2 z - (key + phi) and that + 2 phi. Final fragments of a batch are counted per
 * i in bcnt (with a bit mask of the i seen) and folded into the cells once per batch.
 */
#include "sf_breakup_internal.h"

#define PHI 0x9e3779b97f4a7c15ULL
#define LO32 0xffffffffULL

/* Fields of bcnt[i] at level G - 1: final pairs' nodes, final halves that halved b
 * (cell (G, i)) and that halved a (cell (G, i + 1)), divided by 2; 21 bits each, and a
 * batch adds at most 2 SF__BK_BATCH to a field. */
#define LAST_SHIFT 21
#define LAST_MASK ((1ULL << LAST_SHIFT) - 1)

typedef uint64_t pair_t[2];

static inline unsigned cell_of(unsigned g, unsigned i) { return ((g * (g + 1)) >> 1) + i; }

/* n pairs of level g < G - 1: queue the broken nodes' children into dst (*m_out pairs),
 * count the final nodes into bcnt. tb[2 i] is the side threshold of shape d = 2 i - g.
 * Returns the mask of the i counted. */
static uint64_t batch_queue(const pair_t *restrict src, uint32_t n, uint64_t kp, uint64_t bthr,
                            const uint64_t *restrict tb, pair_t *restrict dst,
                            uint64_t *restrict bcnt, uint32_t *m_out)
{
    uint64_t seen = 0;
    uint32_t m = 0;
    for (uint32_t k = 0; k < n; k++) {
        const uint64_t z = src[k][0], i = src[k][1];
        /* sf__mix64 adds phi first: these are the hashes of node id and id + 1 */
        const uint64_t r0 = sf__mix64(z - PHI), r1 = sf__mix64(z);
        const uint64_t th = tb[2 * i];
        const uint32_t b0 = (r0 & LO32) < bthr, b1 = (r1 & LO32) < bthr;
        const uint64_t zc = 2 * z - kp;
        dst[m][0] = zc;
        dst[m][1] = i + ((r0 >> 32) < th);
        m += b0;
        dst[m][0] = zc + 2 * PHI;
        dst[m][1] = i + ((r1 >> 32) < th);
        m += b1;
        bcnt[i] += 2 - b0 - b1;
        seen |= 1ULL << i;
    }
    *m_out = m;
    return seen;
}

/* n pairs of level G - 1: every node is final or breaks into two final halves; counted
 * into the packed fields of bcnt. Returns the mask of the i counted. */
static uint64_t batch_last(const pair_t *restrict src, uint32_t n, uint64_t bthr,
                           const uint64_t *restrict tb, uint64_t *restrict bcnt)
{
    uint64_t seen = 0;
    for (uint32_t k = 0; k < n; k++) {
        const uint64_t z = src[k][0], i = src[k][1];
        const uint64_t r0 = sf__mix64(z - PHI), r1 = sf__mix64(z);
        const uint64_t th = tb[2 * i];
        const uint64_t b0 = (r0 & LO32) < bthr, b1 = (r1 & LO32) < bthr;
        const uint64_t a0 = b0 & ((r0 >> 32) < th), a1 = b1 & ((r1 >> 32) < th);
        const uint64_t na = a0 + a1, nb = b0 + b1 - na;
        bcnt[i] += (2 - b0 - b1) + (nb << LAST_SHIFT) + (na << (2 * LAST_SHIFT));
        seen |= 1ULL << i;
    }
    return seen;
}

void sf__bk_walk_levels(const sf__bk_tables *t, uint64_t key, sf__bk_scratch *ws)
{
    const unsigned G = t->G;
    const uint64_t bthr = t->break_thr, kp = key + PHI;
    uint64_t *restrict cnt = ws->cnt, *restrict bcnt = ws->bcnt;
    uint16_t *restrict touched = ws->touched;
    uint32_t nt = ws->n_touched;
    const uint64_t r = sf__mix64(key + PHI); /* the root, id 1 */
    if (G == 0 || (r & LO32) >= bthr) {
        sf__bk_count(cnt, touched, &nt, 0, 1);
        ws->n_touched = nt;
        return;
    }
    const unsigned s = (r >> 32) < t->side_thr[SF__BK_DOFF];
    if (G == 1) {
        sf__bk_count(cnt, touched, &nt, cell_of(1, s), 2);
        ws->n_touched = nt;
        return;
    }
    ws->q[1][0][0] = key + 3 * PHI; /* id 2 */
    ws->q[1][0][1] = s;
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
        const uint64_t *tb = t->side_thr + SF__BK_DOFF - g;
        const unsigned c0 = cell_of(g, 0);
        if (g + 1 < G) {
            uint32_t m;
            uint64_t seen = batch_queue(ws->q[g] + from, n, kp, bthr, tb, ws->q[g + 1], bcnt, &m);
            for (; seen; seen &= seen - 1) {
                const unsigned i = (unsigned)__builtin_ctzll(seen);
                sf__bk_count(cnt, touched, &nt, c0 + i, bcnt[i]);
                bcnt[i] = 0;
            }
            if (m) { /* the children first: this keeps the queues bounded */
                ws->qn[++g] = m;
            }
        } else {
            const unsigned cg = cell_of(G, 0);
            for (uint64_t seen = batch_last(ws->q[g] + from, n, bthr, tb, bcnt); seen;
                 seen &= seen - 1) {
                const unsigned i = (unsigned)__builtin_ctzll(seen);
                const uint64_t v = bcnt[i];
                bcnt[i] = 0;
                sf__bk_count(cnt, touched, &nt, c0 + i, v & LAST_MASK);
                sf__bk_count(cnt, touched, &nt, cg + i, 2 * ((v >> LAST_SHIFT) & LAST_MASK));
                sf__bk_count(cnt, touched, &nt, cg + i + 1, 2 * (v >> (2 * LAST_SHIFT)));
            }
        }
    }
    ws->n_touched = nt;
}
