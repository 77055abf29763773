/*
 * Breaks done by the blocks' own threads, with ghosts and a step that drifts ahead in its
 * force loop (one_step: own_breaks). The serial way (sf_sim_step.c: apply_breaks,
 * sf__sim_unload_fresh, finish_predrift) has thread 0 break every candidate, take its
 * force out of both ends' f and drift the ends, while the other threads wait: at
 * N = 23,000 with two threads, at the fragmentation's peak, 6-8 us of a ~100 us step,
 * most of it misses on lines the other core holds.
 *
 * Here each block, right after its force loop, does that for its own nodes, which needs
 * nothing another thread writes meanwhile: the candidates touching its nodes are its own
 * (rows of its nodes) and its incoming ones (rows of lower blocks: it computed them too,
 * with the same numbers, and listed them), and the far ends of cross springs are read
 * from its ghost slots, which hold the positions of the force loop until its next one.
 * Each f_n gets its unloads in spring order as in sf__sim_unload_fresh: its incoming
 * candidates (lower blocks' rows, in in_sp = spring order) come before its own rows'. A
 * block writes no spring record: the others' force loops may still read them (their
 * incoming springs). Thread 0 then books the breaks after the step in the serial order
 * (blocks in turn, each's candidates in order): records, broken flags, the energy, the
 * log, from the strain and energy the blocks stored. So the results are bitwise those of
 * the serial way, for any partition. (No candidate is a broken spring, whose lcrit is
 * +inf; break_spring's test for one is for the hinges' candidates, which come with no
 * fused step.) A block whose buffer could not grow leaves its share to thread 0, which
 * does it in its turn: its incoming candidates' records, booked by then, are not read.
 */
#include <stdlib.h>

#include "sf_sim_internal.h"

void sf__sim_book_break(sf_sim_t *s, uint32_t q, double strain, double energy)
{
    const uint32_t ext = s->sp[q].ext;
    s->e_broken += energy;
    SF_SK(s, q) = 0;
    SF_SLC(s, q) = INFINITY;
    if (s->c) s->c[q] = 0;
    if (s->sp_on) s->sp_on[q] = 0;
    s->broken[ext] = 1;
    s->n_broken++;
    s->t_last_break = s->t;
    if (sf__sim_log_push(s, ext, strain)) s->oom = 1;
}

/* Block B's part: unload its nodes, drift them; its candidates' strain and energy into
 * B->bk, or with book set booked at once (thread 0, after the step). */
static void block_part(sf_sim_t *s, sf__block *B, int book)
{
    const uint32_t lo = B->lo, hi = B->hi;
    const uint32_t *ic = s->icand + B->in_lo, *cd = s->cand + s->row[lo];
    const double *x = s->x;
    double *f = s->f, d[3], r;
    for (uint32_t k = 0; k < B->n_icand; k++) {
        const uint32_t p = ic[k], q = s->in_sp[p], j = s->sp[q].j;
        /* the near end i from its ghost slot (its owner may be drifting it) */
        const double g = sf__sim_unload_factor(s, q, x + s->in_g[p], SF_X(s, j), d, &r);
        for (int e = 0; e < 3; e++) f[4 * j + e] += g * d[e];
    }
    for (uint32_t k = 0; k < B->n_cand; k++) {
        const uint32_t q = cd[k], i = SF_SI(s, q), j = s->sp[q].j;
        /* the far end from the index the kernels read: a ghost slot for a cross spring */
        const double *xj = x + s->sg[q >> 2].e4[2 * (q & 3) + 1];
        const double g = sf__sim_unload_factor(s, q, SF_X(s, i), xj, d, &r);
        const double l0 = SF_SL0(s, q), strain = (r - l0) / l0;
        const double energy = 0.5 * SF_SK(s, q) * (r - l0) * (r - l0);
        for (int e = 0; e < 3; e++) {
            f[4 * i + e] -= g * d[e];
            if (j < hi) f[4 * j + e] += g * d[e];
        }
        if (book) {
            sf__sim_book_break(s, q, strain, energy);
        } else {
            B->bk[2 * k] = strain;
            B->bk[2 * k + 1] = energy;
        }
    }
    int bad = 0;
    for (uint32_t k = 0; k < B->n_icand; k++)
        bad |= sf__sim_drift_deferred(s, s->sp[s->in_sp[ic[k]]].j);
    for (uint32_t k = 0; k < B->n_cand; k++) {
        const uint32_t i = SF_SI(s, cd[k]), j = s->sp[cd[k]].j;
        bad |= sf__sim_drift_deferred(s, i) | (j < hi ? sf__sim_drift_deferred(s, j) : 0);
    }
    B->pre_bad |= (uint32_t)bad;
}

void sf__sim_block_breaks(sf_sim_t *s, sf__block *B)
{
    B->bk_undone = 0;
    if (!B->n_cand && !B->n_icand) return;
    if (B->n_cand > B->bk_cap) {
        const uint32_t cap = B->n_cand + B->n_cand / 2 + 16;
        double *p = cap <= s->bk_max ? realloc(B->bk, sizeof *p * 2 * (size_t)cap) : NULL;
        /* out of memory: thread 0 does this block's part after the step, as the inputs
         * stay (its nodes, its ghost slots, the records) */
        if (!p) { B->bk_undone = 1; return; }
        B->bk = p;
        B->bk_cap = cap;
    }
    block_part(s, B, 0);
}

void sf__sim_book_block_breaks(sf_sim_t *s)
{
    /* the records of every block's candidates at once (most are in the other cores'
     * caches) */
    for (int b = 0; b < s->nblocks; b++) {
        const uint32_t *cd = s->cand + s->row[s->blk[b].lo];
        for (uint32_t k = 0; k < s->blk[b].n_cand; k++) {
            const char *g = (const char *)(s->sg + (cd[k] >> 2)); /* k; lc */
            __builtin_prefetch(g, 1, 3);
            __builtin_prefetch(g + 64, 1, 3);
            __builtin_prefetch(s->broken + s->sp[cd[k]].ext, 1, 3);
        }
    }
    for (int b = 0; b < s->nblocks; b++) {
        sf__block *B = s->blk + b;
        const uint32_t *cd = s->cand + s->row[B->lo];
        if (B->bk_undone) {
            block_part(s, B, 1);
            continue;
        }
        for (uint32_t k = 0; k < B->n_cand; k++)
            sf__sim_book_break(s, cd[k], B->bk[2 * k], B->bk[2 * k + 1]);
    }
}
