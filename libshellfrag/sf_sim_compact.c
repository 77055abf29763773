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
 * ~5 MB), 45-100 ms at 10^6, a few steps' time. With threads each block's thread moves
 * its own springs, whose records are in its core's caches (one thread moving them all
 * took 1.3-1.5 ms at N = 23,000 with two: 7% of the benchmark's fragmenting run).
 * With broken springs accumulating at b a step, compacting every tau steps costs
 * C / tau + b tau t / 2 a step (t: the time of a spring in the loop), least at
 * b tau = sqrt(2 C b / t): ~2,500 springs, about a 27th, for the benchmark's
 * fragmenting run at N = 23,000 on one thread. (Two threads halve both t and C. When
 * one thread moved all springs it took twice as long there, and 16ths instead of 32nds
 * measured alike, in one process taking turns.)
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
 * can fail once the springs move (the only allocation, for the springs' records, comes
 * first; without it the springs stay as they are). The ghost slots of the dropped
 * cross springs stay (exported, not read) until the next re-partition.
 *
 * The pass runs by blocks in phases, which the threads of a step share (sf_sim_step.c,
 * compact_part; sf__sim_compact runs them one after the other): count each block's
 * broken springs; save the records of its broken springs (for the tail) and of its
 * springs that a later block's moves will overwrite (a block's springs move down by the
 * broken ones before them, into the old places of the blocks before it: block b's
 * records from row[lo_{b+1}] - D_{b+1} on, D_b the broken springs before block b); move
 * (every block its own, the overwritten ones from the saved records); then the broken
 * ones into the tail and the ids held elsewhere mapped.
 */
#include <stdlib.h>
#include <string.h>

#include "sf_sim_internal.h"

/* Everything of one spring in the rows (its lanes of the force record and the
 * per-spring arrays): a broken spring's, for the tail, or one that another block's
 * moves overwrite before its own block moves it. */
typedef struct sf__spring_rec {
    sf__spring sp;
    uint32_t e4[2], hinge, tri[2];
    uint8_t on, broken;
    double k, l0, lc, k0, eps, c;
} sf__spring_rec;

int sf__sim_compact_due(const sf_sim_t *s)
{
    const uint32_t active = s->row[s->n];
    const uint64_t in_rows = s->n_broken - (s->ne - active);
    return !s->n_fresh_sp && !s->n_fresh_h && in_rows > 0 && in_rows >= s->compact_min &&
           in_rows * SF__COMPACT_SHARE >= active;
}

static void save_spring(const sf_sim_t *s, uint32_t q, sf__spring_rec *r)
{
    const sf__sgroup *g = s->sg + (q >> 2);
    const uint32_t l = q & 3;
    r->sp = s->sp[q];
    r->e4[0] = g->e4[2 * l];
    r->e4[1] = g->e4[2 * l + 1];
    r->k = g->k[l];
    r->l0 = g->l0[l];
    r->lc = g->lc[l];
    r->k0 = s->k0[q];
    r->eps = sf__sim_eps(s, q);
    r->c = s->c ? s->c[q] : 0;
    r->on = s->sp_on ? s->sp_on[q] : 0;
    r->hinge = s->hinge_of ? s->hinge_of[q] : UINT32_MAX;
    r->tri[0] = s->sp_tri ? s->sp_tri[2 * q] : UINT32_MAX;
    r->tri[1] = s->sp_tri ? s->sp_tri[2 * q + 1] : UINT32_MAX;
    r->broken = s->broken[r->sp.ext];
}

/* The record at position p (its external id's entry: remap_phase). */
static void put_spring(sf_sim_t *s, uint32_t p, const sf__spring_rec *r)
{
    sf__sgroup *g = s->sg + (p >> 2);
    const uint32_t l = p & 3;
    g->e4[2 * l] = r->e4[0];
    g->e4[2 * l + 1] = r->e4[1];
    g->k[l] = r->k;
    g->l0[l] = r->l0;
    g->lc[l] = r->lc;
    s->sp[p] = r->sp;
    s->k0[p] = r->k0;
    if (s->eps_th) s->eps_th[p] = r->eps;
    if (s->c) s->c[p] = r->c;
    if (s->sp_on) s->sp_on[p] = r->on;
    if (s->hinge_of) s->hinge_of[p] = r->hinge;
    if (s->sp_tri) {
        s->sp_tri[2 * p] = r->tri[0];
        s->sp_tri[2 * p + 1] = r->tri[1];
    }
}

/* Spring q's record at position p (p < q), as put_spring(save_spring(q)). */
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

int sf__sim_compact_begin(sf_sim_t *s)
{
    sf__compaction *cp = &s->cp;
    const uint32_t old_active = s->row[s->n];
    const uint32_t nb = (uint32_t)(s->n_broken - (s->ne - old_active));
    const size_t B = (size_t)s->nblocks;
    memset(cp, 0, sizeof *cp);
    cp->dead = malloc(sizeof *cp->dead * nb);
    cp->saved = B > 1 ? malloc(sizeof *cp->saved * nb * (B - 1)) : NULL;
    cp->start = malloc(sizeof *cp->start * (B + 1));
    cp->cnt = malloc(sizeof *cp->cnt * B);
    cp->save_lo = malloc(sizeof *cp->save_lo * B);
    if (!cp->dead || (B > 1 && !cp->saved) || !cp->start || !cp->cnt || !cp->save_lo) {
        sf__sim_compact_end(s);
        return SF_ENOMEM; /* nothing moved */
    }
    cp->n_dead = nb;
    cp->old_active = old_active;
    cp->active = old_active - nb;
    for (size_t b = 0; b < B; b++) cp->start[b] = s->row[s->blk[b].lo];
    cp->start[B] = old_active;
    return SF_OK;
}

void sf__sim_compact_end(sf_sim_t *s)
{
    sf__compaction *cp = &s->cp;
    free(cp->dead);
    free(cp->saved);
    free(cp->start);
    free(cp->cnt);
    free(cp->save_lo);
    memset(cp, 0, sizeof *cp);
}

/* The broken springs before block b (after the counting phase). */
static uint32_t broken_before(const sf__compaction *cp, int b)
{
    uint32_t d = 0;
    for (int k = 0; k < b; k++) d += cp->cnt[k];
    return d;
}

/* Block b's broken springs (the last block's: the others', after them). */
static void count_phase(sf_sim_t *s, int b)
{
    sf__compaction *cp = &s->cp;
    if (b == s->nblocks - 1) return; /* save_phase */
    uint32_t c = 0;
    for (uint32_t q = cp->start[b]; q < cp->start[b + 1]; q++) c += s->broken[s->sp[q].ext];
    cp->cnt[b] = c;
}

/* The records of block b's springs that the later blocks' moves overwrite: from the
 * first place they move to. */
static void save_phase(sf_sim_t *s, int b)
{
    sf__compaction *cp = &s->cp;
    const uint32_t lo = cp->start[b], hi = cp->start[b + 1];
    cp->save_lo[b] = hi;
    if (b == s->nblocks - 1) {
        cp->cnt[b] = cp->n_dead - broken_before(cp, b);
        return;
    }
    const uint32_t first = hi - broken_before(cp, b + 1); /* block b + 1's new start */
    cp->save_lo[b] = first > lo ? first : lo;
    sf__spring_rec *r = cp->saved + (size_t)b * cp->n_dead;
    for (uint32_t q = cp->save_lo[b]; q < hi; q++) save_spring(s, q, r + (q - cp->save_lo[b]));
}

/* Block b's intact springs down to their new places (rows rewritten as they go), its
 * broken ones' records kept for the tail (in order), all their map entries. */
static void move_phase(sf_sim_t *s, int b)
{
    sf__compaction *cp = &s->cp;
    uint32_t *map = s->cand; /* old -> new position; cand is scratch between steps */
    const sf__block *B = s->blk + b;
    const sf__spring_rec *r = cp->saved + (size_t)b * cp->n_dead;
    const uint32_t save_lo = cp->save_lo[b];
    uint32_t k = broken_before(cp, b), p = cp->start[b] - k, q = cp->start[b];
    for (uint32_t i = B->lo; i < B->hi; i++) {
        /* the row's end, read before row[i + 1] is rewritten (the next block's start:
         * from cp, as its thread rewrites it) */
        const uint32_t qe = i + 1 < B->hi ? s->row[i + 1] : cp->start[b + 1];
        s->row[i] = p;
        for (; q < qe; q++) {
            if (q >= save_lo) { /* its place may hold another block's spring by now */
                const sf__spring_rec *rq = r + (q - save_lo);
                if (rq->broken) {
                    cp->dead[k] = *rq;
                    map[q] = cp->active + k++;
                    continue;
                }
                put_spring(s, p, rq);
            } else {
                if (s->broken[s->sp[q].ext]) {
                    save_spring(s, q, cp->dead + k);
                    map[q] = cp->active + k++;
                    continue;
                }
                if (p != q) move_spring(s, q, p);
            }
            map[q] = p++;
        }
    }
}

/* The tail: block b's broken springs (in place: not a cross spring of any list), a
 * share of the old tail's map entries (unchanged). */
static void finish_phase(sf_sim_t *s, int b)
{
    sf__compaction *cp = &s->cp;
    uint32_t *map = s->cand;
    const uint32_t nb = (uint32_t)s->nblocks, k0 = broken_before(cp, b);
    for (uint32_t k = k0; k < k0 + cp->cnt[b]; k++) {
        sf__spring_rec *r = cp->dead + k;
        r->e4[1] = 4 * r->sp.j; /* the lower end's is never a ghost slot */
        r->k = 0;
        r->lc = INFINITY;
        r->c = 0;
        r->on = 0;
        put_spring(s, cp->active + k, r);
    }
    const uint64_t tail = s->ne - cp->old_active; /* the old tail stays, shared by block */
    const uint32_t o_lo = cp->old_active + (uint32_t)(tail * b / nb);
    const uint32_t o_hi = cp->old_active + (uint32_t)(tail * (b + 1) / nb);
    for (uint32_t q = o_lo; q < o_hi; q++) map[q] = q;
}

/* The ids held elsewhere mapped, a share each block; the partition's lists and the
 * rest by block 0's thread. int_of too: set where each spring moved, its random writes
 * shared the cache lines of both threads (N = 23,000: the move phase took as long with
 * two threads as with one, 444 us; now 270, a compaction 725 -> 560 us). */
static void remap_phase(sf_sim_t *s, int b)
{
    sf__compaction *cp = &s->cp;
    const uint32_t *map = s->cand;
    const uint64_t nb = (uint64_t)s->nblocks, m = 3 * (uint64_t)s->nt;
    const uint64_t ne = s->ne;
    for (uint64_t e = ne * b / nb; e < ne * (b + 1) / nb; e++) s->int_of[e] = map[s->int_of[e]];
    for (uint64_t e = m * b / nb; e < m * (b + 1) / nb; e++) s->tri_sp[e] = map[s->tri_sp[e]];
    for (uint64_t h = s->nh * b / nb; h < s->nh * (b + 1) / nb; h++) s->hs[h] = map[s->hs[h]];
    if (b) return;
    uint32_t wc = 0, wi = 0;
    for (int k = 0; k < s->nblocks; k++) {
        sf__block *B = s->blk + k;
        wc = drop_broken(s->cross, NULL, map, cp->active, wc, &B->c_lo, &B->c_hi);
        wi = drop_broken(s->in_sp, s->ghosts ? s->in_g : NULL, map, cp->active, wi, &B->in_lo,
                         &B->in_hi);
    }
    s->n_cross = wc;
    s->row[s->n] = cp->active;
    /* the blocks' busy times so far were spent on the springs before: a new balance
     * window (sf_sim_balance.c weighs busy times against the springs now in a block) */
    for (int k = 0; k < s->nblocks; k++) s->blk[k].busy = 0;
    s->balance_steps = 0;
}

void sf__sim_compact_phase(sf_sim_t *s, int phase, int b)
{
    switch (phase) {
    case 0: count_phase(s, b); break;
    case 1: save_phase(s, b); break;
    case 2: move_phase(s, b); break;
    case 3: finish_phase(s, b); break;
    case 4: remap_phase(s, b); break;
    default: break;
    }
}

int sf__sim_compact(sf_sim_t *s)
{
    if (s->n_broken == s->ne - s->row[s->n]) return SF_OK; /* none in the rows */
    const int rc = sf__sim_compact_begin(s);
    if (rc) return rc;
    /* the blocks of a phase in any order give the same; last to first is the order in
     * which each block's moves overwrite the next lower block's springs before it moves
     * them, as another thread may: the saved records are then needed (tests call this) */
    for (int phase = 0; phase < SF__COMPACT_PHASES; phase++)
        for (int b = s->nblocks - 1; b >= 0; b--) sf__sim_compact_phase(s, phase, b);
    sf__sim_compact_end(s);
    return SF_OK;
}
