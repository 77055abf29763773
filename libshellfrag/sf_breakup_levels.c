/*
 * Streaming-mode walk of one tree, a level at a time, with no unpredictable branch per
 * node.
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
 * A queued pair is (z, e): z = key + id phi + phi is the state sf__mix64 hashes for its
 * left node (id even), z + phi that of the right one, and the children pairs of the two
 * have states 2 z - (key + phi) and 2 (z + phi) - (key + phi). e = d + 62 indexes the
 * shape d = 2 i - g (i halvings of a at level g); a child has e - 1 (b halved) or e + 1.
 * Per e, ws->shape holds the side threshold and the counts of the current batch (pairs
 * and final fragments), folded into the (g, i) cells once per batch over the range of e
 * the level can have (all of the parity of g); the e actually seen give the range of the
 * children's level.
 */
#include "sf_breakup_internal.h"

#define PHI 0x9e3779b97f4a7c15ULL

/* A shape count below level G - 1 is pairs << 32 | final fragments. At level G - 1 it
 * has three 21-bit fields: final nodes, and the broken nodes that halved b (two final
 * halves in cell (G, i)) or a (cell (G, i + 1)); a batch adds at most 2 SF__BK_BATCH to
 * a field. */
#define LAST_SHIFT 21
#define LAST_MASK ((1ULL << LAST_SHIFT) - 1)

typedef uint64_t pair_t[2];
/* shape counts sit at a fixed offset from the thresholds: one base register for both */
#define TH(e) sh[e]
#define CNT(e) sh[SF__BK_ND + (e)]

static inline unsigned cell_of(unsigned g, unsigned i) { return ((g * (g + 1)) >> 1) + i; }

void sf__bk_levels_init(sf__bk_scratch *ws, const sf__bk_tables *t)
{
    for (int e = 0; e < SF__BK_ND; e++) {
        ws->shape[e] = t->side_thr[e];
        ws->shape[SF__BK_ND + e] = 0;
    }
}

/* n pairs of level g < G - 1: queue the broken nodes' children into dst and count the
 * pairs and final nodes per shape; returns the pairs queued. A node breaks if its low 32
 * bits are <= bm1 (break_thr - 1), and halves a if its high 32 bits are below the
 * shape's threshold. */
static __attribute__((noinline)) uint32_t
batch_queue(const pair_t *restrict src, uint32_t n, uint64_t kp, uint32_t bm1,
            uint64_t *restrict sh, pair_t *restrict dst)
{
    pair_t *const dst0 = dst;
#pragma GCC unroll 2
    for (const pair_t *end = src + n; src != end; src++) {
        const uint64_t z0 = (*src)[0], e = (*src)[1], z1 = z0 + PHI;
        /* sf__mix64 adds phi first: these are the hashes of node id and id + 1 */
        const uint64_t r0 = sf__mix64(z0 - PHI), r1 = sf__mix64(z1 - PHI);
        const uint64_t th = TH(e);
        const uint32_t b0 = (uint32_t)r0 <= bm1, b1 = (uint32_t)r1 <= bm1;
        (*dst)[0] = 2 * z0 - kp;
        (*dst)[1] = e - 1 + 2 * ((r0 >> 32) < th);
        dst += b0;
        (*dst)[0] = 2 * z1 - kp;
        (*dst)[1] = e - 1 + 2 * ((r1 >> 32) < th);
        dst += b1;
        CNT(e) += (1ULL << 32) + 2 - b0 - b1;
    }
    return (uint32_t)(dst - dst0);
}

/* n pairs of level G - 1: every node is final or breaks into two final halves; counted
 * into the packed fields of the shape counts. */
static __attribute__((noinline)) void
batch_last(const pair_t *restrict src, uint32_t n, uint32_t bm1, uint64_t *restrict sh)
{
    for (const pair_t *end = src + n; src != end; src++) {
        const uint64_t z0 = (*src)[0], e = (*src)[1];
        const uint64_t r0 = sf__mix64(z0 - PHI), r1 = sf__mix64(z0);
        const uint64_t th = TH(e);
        const uint64_t b0 = (uint32_t)r0 <= bm1, b1 = (uint32_t)r1 <= bm1;
        const uint64_t a0 = b0 & ((r0 >> 32) < th), a1 = b1 & ((r1 >> 32) < th);
        const uint64_t na = a0 + a1, nb = b0 + b1 - na;
        CNT(e) += (2 - b0 - b1) + (nb << LAST_SHIFT) + (na << (2 * LAST_SHIFT));
    }
}

void sf__bk_walk_levels(const sf__bk_tables *t, uint64_t key, sf__bk_scratch *ws)
{
    const unsigned G = t->G;
    const uint64_t bthr = t->break_thr, kp = key + PHI;
    uint64_t *restrict cnt = ws->cnt;
    uint16_t *restrict touched = ws->touched;
    uint64_t *restrict sh = ws->shape;
    uint32_t nt = ws->n_touched;
    const uint64_t r = sf__mix64(key + PHI); /* the root, id 1 */
    if (G == 0 || (r & 0xffffffffu) >= bthr) {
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
    const uint32_t bm1 = (uint32_t)(bthr - 1); /* bthr >= 1: the root broke */
    ws->q[1][0][0] = key + 3 * PHI; /* id 2 */
    ws->q[1][0][1] = SF__BK_DOFF - 1 + 2 * s;
    ws->qn[1] = 1;
    ws->elo[1] = ws->ehi[1] = (uint8_t)(SF__BK_DOFF - 1 + 2 * s);
    unsigned g = 1;
    for (;;) {
        uint32_t n = ws->qn[g];
        if (!n) {
            if (--g == 0) break;
            continue;
        }
        if (n > SF__BK_BATCH) n = SF__BK_BATCH;
        const uint32_t from = ws->qn[g] -= n; /* take the last n, like a stack */
        const unsigned elo = ws->elo[g], ehi = ws->ehi[g];
        /* cell of shape e at level g: i = (e - 62 + g) / 2 */
        const unsigned c0 = cell_of(g, 0) + (unsigned)(((int)elo - SF__BK_DOFF + (int)g) / 2);
        if (g + 1 < G) {
            const uint32_t m = batch_queue(ws->q[g] + from, n, kp, bm1, sh, ws->q[g + 1]);
            unsigned lo = SF__BK_ND, hi = 0;
            for (unsigned e = elo, c = c0; e <= ehi; e += 2, c++) {
                const uint64_t v = CNT(e);
                if (!v) continue;
                CNT(e) = 0;
                sf__bk_count(cnt, touched, &nt, c, v & 0xffffffffu);
                if (lo > e) lo = e;
                hi = e;
            }
            if (m) { /* the children first: this keeps the queues bounded */
                g++;
                ws->qn[g] = m;
                ws->elo[g] = (uint8_t)(lo - 1);
                ws->ehi[g] = (uint8_t)(hi + 1);
            }
        } else {
            batch_last(ws->q[g] + from, n, bm1, sh);
            for (unsigned e = elo, c = c0; e <= ehi; e += 2, c++) {
                const uint64_t v = CNT(e);
                if (!v) continue;
                CNT(e) = 0;
                sf__bk_count(cnt, touched, &nt, c, v & LAST_MASK);
                /* cell (G, i) is cell (G - 1, i) + G */
                sf__bk_count(cnt, touched, &nt, c + g + 1, 2 * ((v >> LAST_SHIFT) & LAST_MASK));
                sf__bk_count(cnt, touched, &nt, c + g + 2, 2 * (v >> (2 * LAST_SHIFT)));
            }
        }
    }
    ws->n_touched = nt;
}
