/*
 * Thread blocks: the partition of the nodes into contiguous blocks (one per thread, in
 * Hilbert order, so each is a compact patch of the shell) and its adaptation to the
 * speeds of the cores.
 *
 * Why adaptive: the cores of a shared host run at unequal and changing speeds (on the
 * VM this was tuned on, one core ran the same single-thread simulation at 2.7 and the
 * other at 4.1 ns per spring-step, and which one was slow changed within minutes).
 * With a fixed equal split the fast core waits for the slow one at every step; finer
 * blocks shared out at run time cost more springs across block boundaries (computed
 * twice, reading the other core's nodes: at N = 23,000, eight blocks have 2046 of them,
 * two blocks about 500) and still balance only to a block. So there is one block per
 * thread, and every SF__BALANCE_EVERY steps (sooner at first: SF__BALANCE_FIRST) the
 * boundaries move toward spring counts proportional to the measured speed of each
 * block's thread. Any partition gives the
 * same sums (sf_sim_step.c), so results do not depend on it. With each partition comes
 * the layout of the ghost slots (sf_sim_ghost.c: the AVX2 kernels read the other
 * blocks' nodes from packed copies) or, without ghosts, the list of the other
 * blocks' nodes each block reads; its thread prefetches them at the start of its force
 * loop. A re-partition finds the cross springs (far end in a later block) in one pass
 * over the springs and makes everything else from that list (s->cross), sorting with
 * a radix sort: at N = 23,000 it took ~390 us in a step with four passes over all
 * springs and qsort, ~150 us now (60 us warm); at 10^6 3.7 -> 1.8 ms (warm).
 */
#include <omp.h>
#include <stdlib.h>

#include "sf_sim_internal.h"

/* Grow *a to hold `need` entries (at least one); SF_ENOMEM leaves it as it was. */
static int reserve(uint32_t **a, size_t *cap, size_t need)
{
    if (need <= *cap && *a) return SF_OK;
    uint32_t *p = realloc(*a, sizeof *p * (need ? need : 1));
    if (!p) return SF_ENOMEM;
    *a = p;
    *cap = need ? need : 1;
    return SF_OK;
}

/* Block b's other-block nodes (their positions are written by another core, so each
 * is a cache miss the block's loop would wait for): the far ends j of its outgoing
 * cross springs (cross[c_lo .. c_hi)) and the near ends of its incoming
 * ones, in spring order, a node that repeats the one before it left out. Written to
 * out; returns the count. */
static uint32_t remote_nodes(const sf_sim_t *s, const sf__block *B, const uint32_t *cross,
                             uint32_t *out)
{
    uint32_t k = 0, last = UINT32_MAX;
#define SF_ADD(i) do { if ((i) != last) { out[k++] = (i); last = (i); } } while (0)
    for (uint32_t p = B->in_lo; p < B->in_hi; p++) SF_ADD(SF_SI(s, s->in_sp[p]));
    for (uint32_t c = B->c_lo; c < B->c_hi; c++) SF_ADD(s->sp[cross[c]].j);
#undef SF_ADD
    return k;
}

uint32_t *sf__sim_cross_springs(const sf_sim_t *s, const uint32_t *bnd, uint32_t *m)
{
    /* one pass over the springs: storing every spring id and counting only the cross
     * ones needs no branch, with room for a whole chunk ahead of each chunk (a
     * partition moves little, so the last one's count is a good start) */
    enum { CHUNK = 4096 };
    size_t cap = (size_t)s->n_cross + s->n_cross / 2 + 2 * CHUNK, k = 0;
    uint32_t *c = malloc(sizeof *c * cap);
    if (!c) return NULL;
    for (int b = 0; b < s->nblocks; b++) {
        const uint32_t hi = bnd[b + 1], qe = s->row[hi];
        for (uint32_t q = s->row[bnd[b]]; q < qe;) {
            if (k + CHUNK > cap) {
                uint32_t *p = realloc(c, sizeof *c * 2 * cap);
                if (!p) {
                    free(c);
                    return NULL;
                }
                c = p;
                cap *= 2;
            }
            const uint32_t end = qe - q > CHUNK ? q + CHUNK : qe;
            for (; q < end; q++) {
                c[k] = q;
                k += s->sp[q].j >= hi;
            }
        }
    }
    *m = (uint32_t)k;
    return c;
}

int sf__sim_partition(sf_sim_t *s, const uint32_t *bnd)
{
    const int nb = s->nblocks;
    uint32_t m = 0;
    uint32_t *cnt = calloc((size_t)nb, sizeof *cnt), *cross = sf__sim_cross_springs(s, bnd, &m);
    uint64_t *keys = NULL, *ex = NULL;
    uint32_t nk = 0;
    sf__pbound pb = {0};
    /* at most one remote node per cross spring and end; with ghosts, the slots must fit */
    if (!cnt || !cross || (s->tri_wc && sf__sim_pbound_build(s, bnd, &pb)) ||
        (s->ghosts && (sf__sim_ghost_keys(s, bnd, cross, m, &keys, &nk) || nk > s->gcap ||
                       !(ex = sf__sim_ghost_exports(s, keys, nk)) ||
                       reserve(&s->in_g, &s->cap_in_g, m))) ||
        reserve(&s->in_sp, &s->cap_in_sp, m) || reserve(&s->icand, &s->cap_icand, m) ||
        (!s->ghosts && reserve(&s->rem, &s->cap_rem, 2 * (size_t)m))) {
        free(ex);
        free(keys);
        free(cross);
        free(cnt);
        sf__sim_pbound_free(&pb);
        return SF_ENOMEM; /* the old partition stays valid */
    }
    for (uint32_t c = 0; c < m; c++) cnt[sf__block_of(bnd, nb, s->sp[cross[c]].j)]++;
    uint32_t off = 0;
    for (int b = 0; b < nb; b++) {
        sf__block *B = s->blk + b;
        B->lo = bnd[b];
        B->hi = bnd[b + 1];
        B->in_lo = B->in_hi = off;
        off += cnt[b];
    }
    /* in spring order within each block's list */
    for (uint32_t c = 0; c < m; c++) {
        sf__block *B = s->blk + sf__block_of(bnd, nb, s->sp[cross[c]].j);
        s->in_sp[B->in_hi++] = cross[c];
    }
    size_t total_rem = 0;
    for (uint32_t b = 0, c = 0; b < (uint32_t)nb; b++) {
        sf__block *B = s->blk + b;
        B->c_lo = c;
        while (c < m && cross[c] < s->row[B->hi]) c++;
        B->c_hi = c;
        B->rem_lo = (uint32_t)total_rem;
        if (!s->ghosts) total_rem += remote_nodes(s, B, cross, s->rem + total_rem);
        B->rem_hi = (uint32_t)total_rem;
    }
    if (s->ghosts) sf__sim_ghost_apply(s, keys, ex, nk, cross);
    free(s->cross);
    s->cross = cross;
    s->n_cross = m;
    if (s->tri_wc) sf__sim_pbound_apply(s, &pb);
    free(ex);
    free(keys);
    free(cnt);
    return SF_OK;
}

/* First node whose row starts at or after spring `target` (row is nondecreasing). */
static uint32_t node_at_spring(const sf_sim_t *s, uint64_t target)
{
    uint32_t lo = 0, hi = s->n;
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (s->row[mid] < target) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

void sf__sim_equal_bounds(const sf_sim_t *s, uint32_t *bnd)
{
    const int nb = s->nblocks;
    bnd[0] = 0;
    /* the springs in the rows (the broken ones of the tail are not computed) */
    const uint64_t active = s->row[s->n];
    for (int b = 1; b < nb; b++) bnd[b] = node_at_spring(s, active * (uint64_t)b / (uint64_t)nb);
    bnd[nb] = s->n;
}

int sf__sim_partition_equal(sf_sim_t *s)
{
    uint32_t *bnd = malloc(sizeof *bnd * ((size_t)s->nblocks + 1));
    if (!bnd) return SF_ENOMEM;
    sf__sim_equal_bounds(s, bnd);
    int rc = sf__sim_partition(s, bnd);
    free(bnd);
    return rc;
}

void sf__sim_balance(sf_sim_t *s)
{
    const int nb = s->nblocks;
    if (nb < 2 || ++s->balance_steps < s->balance_window) return;
    /* what a window's imbalance costs over SF__BALANCE_EVERY steps (the saving below) */
    const double per_window = (double)SF__BALANCE_EVERY / s->balance_window;
    s->balance_steps = 0;
    s->balance_window = 2 * s->balance_window < SF__BALANCE_EVERY ? 2 * s->balance_window
                                                                   : SF__BALANCE_EVERY;
    double speed_sum = 0;
    uint32_t *bnd = malloc(sizeof *bnd * ((size_t)nb + 1));
    double *speed = malloc(sizeof *speed * (size_t)nb);
    int ok = bnd && speed;
    for (int b = 0; ok && b < nb; b++) {
        const double springs = (double)(s->row[s->blk[b].hi] - s->row[s->blk[b].lo]);
        const double busy = s->blk[b].busy;
        ok = busy > 0 && springs > 0;
        speed[b] = ok ? springs / busy : 0;
        speed_sum += speed[b];
    }
    /* move each boundary halfway to the spring count the speeds ask for (measurements
     * of 50 steps are noisy), and only if some boundary moves by 0.2% of the springs
     * and it pays: halfway saves about half of the time the slowest block kept the
     * others waiting in a window (its busy time above the mean; scaled to
     * SF__BALANCE_EVERY steps for the shorter first windows). Summed over the windows
     * since the last move while the same block was the slowest (an imbalance the
     * host's core speeds keep; noise changes the slowest block), it must exceed what
     * the last re-partition took (one pass over all springs, then the cross springs
     * only: in a step ~0.15-0.2 ms at N = 23,000, one or two steps' time; ~2 ms at
     * 10^6, a quarter step). With one window's saving alone a thread 10 us a step
     * slower (of ~90 at N = 23,000, two threads) was left so for 1,000 steps; fresh
     * fragmenting runs in one process taking turns: 0-4.6% faster. */
    double max_busy = 0, mean_busy = 0;
    int slow = 0;
    for (int b = 0; ok && b < nb; b++) {
        if (s->blk[b].busy > max_busy) {
            max_busy = s->blk[b].busy;
            slow = b;
        }
        mean_busy += s->blk[b].busy / nb;
    }
    if (slow != s->balance_slow) s->balance_debt = 0;
    s->balance_slow = slow;
    if (ok) s->balance_debt += 0.5 * (max_busy - mean_busy) * per_window;
    int moved = 0;
    if (ok) {
        const double active = (double)s->row[s->n]; /* not the tail (sf_sim_compact.c) */
        double cum = 0;
        bnd[0] = 0;
        bnd[nb] = s->n;
        for (int b = 1; b < nb; b++) {
            cum += speed[b - 1];
            const double old = (double)s->row[s->blk[b].lo];
            const double target = 0.5 * (old + active * cum / speed_sum);
            bnd[b] = node_at_spring(s, (uint64_t)target);
            if (bnd[b] <= bnd[b - 1]) bnd[b] = bnd[b - 1] + 1; /* nonempty blocks */
            if (fabs(target - old) > 0.002 * active) moved = 1;
        }
        for (int b = nb - 1; b > 0 && bnd[b] >= bnd[b + 1]; b--) bnd[b] = bnd[b + 1] - 1;
    }
    /* out of memory (or of ghost slots): the old one stays */
    if (moved && s->balance_debt > s->part_cost) {
        const double t0 = omp_get_wtime();
        if (sf__sim_partition(s, bnd) == SF_OK) {
            s->part_cost = omp_get_wtime() - t0;
            s->balance_debt = 0;
        }
    }
    for (int b = 0; b < nb; b++) s->blk[b].busy = 0;
    free(bnd);
    free(speed);
}
