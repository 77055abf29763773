/*
 * Compaction: the broken springs out of the force loops' stream.
 *
 * Why: a broken spring keeps its place in its row with k = 0 and lcrit = +inf, so the
 * force loops need no branch for it, but it costs them as much as an intact one. A
 * fragmenting shell ends with a large part of its springs broken (the benchmark's run
 * at N = 23,000: 28% after its 2,000 steps, 19% on average over them), and the
 * relaxation after the fragmentation runs for many more steps. So when the broken
 * springs still in the rows reach a 32nd of them (SF__COMPACT_SHARE, and at least
 * s->compact_min), one pass moves the intact springs down, in the same order, and the
 * broken ones to a tail after row[n]: no force loop reads it, the energy, the
 * checkpoint and the output still see it (their loops run over all ne springs).
 * The pass takes ~0.7 ms at N = 23,000 (moving the records: about the traffic of its
 * ~5 MB), 45-100 ms at 10^6, a few steps' time. With broken springs accumulating at b
 * a step, compacting every tau steps costs C / tau + b tau t / 2 a step (t: the time of
 * a spring in the loop), least at b tau = sqrt(2 C b / t): ~2,500 springs, about a
 * 27th, for the benchmark's fragmenting run at N = 23,000 on one thread. (Two threads
 * halve t, but the pass, serial, takes twice as long there, its data in two cores'
 * caches: 16ths instead of 32nds measured alike, in one process taking turns.)
 *
 * Results do not change, bit for bit: every force is the same sum in the same order
 * without terms that were exact zeros (a broken spring's k and dashpot c are 0, so its
 * terms are +-0, and adding +-0 leaves a sum as it was unless the sum is -0, which a
 * force sum that starts at +0 never becomes). So any schedule of compactions gives the
 * same bits (a resumed checkpoint, rebuilt with its broken springs in the rows, too).
 *
 * Internal spring ids are positions in row order, so everything holding one is
 * renumbered: the per-spring arrays move with the springs, the ids held elsewhere
 * (int_of, tri_sp, hs, the partition's cross and incoming lists) are mapped through
 * the old -> new positions, built in s->cand (scratch between steps). The partition
 * keeps its node boundaries: its lists drop the broken springs in place, so nothing
 * can fail once the springs move (the only allocation, for the broken springs'
 * records, comes first; without it the springs stay as they are). The ghost slots of
 * the dropped cross springs stay (exported, not read) until the next re-partition.
 */
#include <stdlib.h>
#include <string.h>

#include "sf_sim_internal.h"

/* What a broken spring keeps in the tail (its k is 0 and its lcrit +inf there). */
typedef struct {
    sf__spring sp;
    uint32_t si, hinge;
    uint32_t tri[2];
    double l0, k0, eps;
} broken_rec;

int sf__sim_compact_due(const sf_sim_t *s)
{
    const uint32_t active = s->row[s->n];
    const uint64_t in_rows = s->n_broken - (s->ne - active);
    return !s->n_fresh_sp && !s->n_fresh_h && in_rows >= s->compact_min &&
           in_rows * SF__COMPACT_SHARE >= active;
}

/* Spring q's record at position p (p <= q): the force loops' lanes, the per-spring
 * arrays, and its external id's entry. */
static void move_spring(sf_sim_t *s, uint32_t q, uint32_t p)
{
    sf__sgroup *gq = s->sg + (q >> 2), *gp = s->sg + (p >> 2);
    const uint32_t lq = q & 3, lp = p & 3;
    gp->e4[2 * lp] = gq->e4[2 * lq];
    gp->e4[2 * lp + 1] = gq->e4[2 * lq + 1]; /* a cross spring's ghost slot goes along */
    gp->k[lp] = gq->k[lq];
    gp->l0[lp] = gq->l0[lq];
    gp->lc[lp] = gq->lc[lq];
    s->sp[p] = s->sp[q];
    s->k0[p] = s->k0[q];
    if (s->eps_th) s->eps_th[p] = s->eps_th[q];
    if (s->c) s->c[p] = s->c[q];
    if (s->sp_on) s->sp_on[p] = s->sp_on[q];
    if (s->hinge_of) s->hinge_of[p] = s->hinge_of[q];
    if (s->sp_tri) {
        s->sp_tri[2 * p] = s->sp_tri[2 * q];
        s->sp_tri[2 * p + 1] = s->sp_tri[2 * q + 1];
    }
    s->int_of[s->sp[p].ext] = p;
}

static void save_broken(const sf_sim_t *s, uint32_t q, broken_rec *r)
{
    r->sp = s->sp[q];
    r->si = SF_SI(s, q);
    r->hinge = s->hinge_of ? s->hinge_of[q] : UINT32_MAX;
    r->tri[0] = s->sp_tri ? s->sp_tri[2 * q] : UINT32_MAX;
    r->tri[1] = s->sp_tri ? s->sp_tri[2 * q + 1] : UINT32_MAX;
    r->l0 = SF_SL0(s, q);
    r->k0 = s->k0[q];
    r->eps = sf__sim_eps(s, q);
}

/* The tail record at position p: read in place (not a cross spring of any list). */
static void put_broken(sf_sim_t *s, uint32_t p, const broken_rec *r)
{
    sf__sgroup *g = s->sg + (p >> 2);
    const uint32_t l = p & 3;
    g->e4[2 * l] = 4 * r->si;
    g->e4[2 * l + 1] = 4 * r->sp.j;
    g->k[l] = 0;
    g->l0[l] = r->l0;
    g->lc[l] = INFINITY;
    s->sp[p] = r->sp;
    s->k0[p] = r->k0;
    if (s->eps_th) s->eps_th[p] = r->eps;
    if (s->c) s->c[p] = 0;
    if (s->sp_on) s->sp_on[p] = 0;
    if (s->hinge_of) s->hinge_of[p] = r->hinge;
    if (s->sp_tri) {
        s->sp_tri[2 * p] = r->tri[0];
        s->sp_tri[2 * p + 1] = r->tri[1];
    }
    s->int_of[r->sp.ext] = p;
}

/* One block's range [*lo, *hi) of a partition list, mapped old -> new id (map) and
 * without the springs now at or beyond `active` (the broken ones), moved down to w (the
 * ranges are contiguous, in block order, so this runs in place); par (may be NULL) is a
 * parallel list that follows. Returns the next w. */
static uint32_t drop_broken(uint32_t *list, uint32_t *par, const uint32_t *map, uint32_t active,
                            uint32_t w, uint32_t *lo, uint32_t *hi)
{
    const uint32_t from = *lo, to = *hi;
    *lo = w;
    for (uint32_t c = from; c < to; c++) {
        const uint32_t q = map[list[c]];
        if (q >= active) continue;
        if (par) par[w] = par[c];
        list[w++] = q;
    }
    *hi = w;
    return w;
}

int sf__sim_compact(sf_sim_t *s)
{
    /* every broken spring is in the tail or still in the rows (a spring breaks once) */
    const uint32_t n = s->n, ne = s->ne, old_active = s->row[n];
    const uint32_t nb = (uint32_t)(s->n_broken - (ne - old_active));
    if (!nb) return SF_OK;
    broken_rec *dead = malloc(sizeof *dead * nb);
    if (!dead) return SF_ENOMEM; /* nothing moved */
    const uint32_t active = old_active - nb;
    uint32_t *map = s->cand; /* old -> new position; cand is scratch between steps */
    uint32_t p = 0, k = 0, q = 0;
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t qe = s->row[i + 1]; /* read before row[i + 1] is rewritten */
        s->row[i] = p;
        for (; q < qe; q++) {
            if (s->broken[s->sp[q].ext]) {
                save_broken(s, q, dead + k);
                map[q] = active + k++;
                continue;
            }
            if (p != q) move_spring(s, q, p);
            map[q] = p++;
        }
    }
    s->row[n] = p;
    for (uint32_t t = 0; t < nb; t++) put_broken(s, active + t, dead + t);
    free(dead);
    for (uint32_t t = old_active; t < ne; t++) map[t] = t; /* the old tail stays */
    for (size_t e = 0; e < 3 * (size_t)s->nt; e++) s->tri_sp[e] = map[s->tri_sp[e]];
    for (uint32_t h = 0; h < s->nh; h++) s->hs[h] = map[s->hs[h]];
    uint32_t wc = 0, wi = 0;
    for (int b = 0; b < s->nblocks; b++) {
        sf__block *B = s->blk + b;
        wc = drop_broken(s->cross, NULL, map, active, wc, &B->c_lo, &B->c_hi);
        wi = drop_broken(s->in_sp, s->ghosts ? s->in_g : NULL, map, active, wi, &B->in_lo,
                         &B->in_hi);
    }
    s->n_cross = wc;
    /* the blocks' busy times so far were spent on the springs before: a new balance
     * window (sf_sim_balance.c weighs busy times against the springs now in a block) */
    for (int b = 0; b < s->nblocks; b++) s->blk[b].busy = 0;
    s->balance_steps = 0;
    return SF_OK;
}
