/*
 * Ghost slots: with threads (and the AVX2 kernels, s->ghosts), each block reads the
 * other blocks' nodes of its cross springs from copies of its own, packed after the n
 * nodes in x, f and fd (and with dashpots their velocities in vgh), which the owner of
 * each node writes after drifting it ("export").
 *
 * Since no block reads another's nodes in place, the nodes drift in place (xn = x, as
 * with one thread). Only the ghosts are double buffered: a drift ahead (inside the
 * force loop, for the next step) exports into a staging half (two halves after the
 * ghost slots, alternating: s->spar), and each block copies its ghost slots from there
 * at the start of its next force loop (sf__sim_ghost_fetch, one contiguous copy): the
 * half a block fetches was written in the step before, the half written meanwhile is
 * the other, so no read races a write. Measured against a second position buffer
 * swapped with x (in one process, taking turns, both orders): two threads, N = 23,000
 * undamped 5-7% faster, dashpots 3%, N = 10^6 5-8%; memory 30 bytes per node less.
 * (Flipping the cross springs' far-end indices between two ghost halves instead cost
 * about as much as it saved: ~650 writes to scattered spring records a step.)
 *
 * Why: the positions of a block's boundary nodes are written by one core and read by
 * another every step. Read in place they are scattered over ~400 cache lines a side
 * (N = 23,000, two blocks), each one a transfer between the cores, and each write of
 * such a line by its owner must first take it back: measured on the reference VM, a
 * step with the cross springs redirected to own nodes (no transfers, no test) was 16%
 * faster (2.06 -> 1.73 ns per spring-step), block 0's loop 3.2 -> 2.7 ns per spring
 * and block 1's incoming pass 16 -> 0 us. Packed, the copies fill about half as many
 * lines, which only the owner writes and only the reader reads, in address order. And
 * a cross spring's reaction on its far end goes to the ghost's f slot (scratch, never
 * read: the far end's owner adds that reaction itself, in its incoming pass), so the
 * kernels need no per-spring test of the far end's block. Measured: two threads at
 * N = 23,000 1.67 -> 1.44 ns per spring-step undamped; with the dashpots, whose fused
 * kick needs the ghosts' velocities, 4.2-5.3 -> 3.1.
 *
 * Layout of a partition: the (block, node) pairs of the reads, sorted, one slot each in
 * that order (a block's slots are contiguous, by node); a spring's far-end index in its
 * group record (sf__sgroup e4) is the slot's, n + slot, for a cross spring; the exports
 * (node, n + slot) are sorted by node, so each owner's are contiguous. The values read
 * are the nodes' own, bit for bit: results do not change.
 */
#include <stdlib.h>
#include <string.h>

#include "sf_sim_internal.h"

#define SF_KEY(b, i) ((uint64_t)(uint32_t)(b) << 32 | (uint32_t)(i))

int sf__sim_ghost_keys(const sf_sim_t *s, const uint32_t *bnd, const uint32_t *cross, uint32_t mc,
                       uint64_t **keys, uint32_t *nk)
{
    const int nb = s->nblocks;
    uint64_t *k = malloc(sizeof *k * (2 * (size_t)mc + 1));
    if (!k) return SF_ENOMEM;
    size_t m = 0;
    for (uint32_t c = 0; c < mc; c++) {
        const uint32_t q = cross[c], i = SF_SI(s, q), j = s->sp[q].j;
        k[m++] = SF_KEY(sf__block_of(bnd, nb, i), j); /* i's block reads j */
        k[m++] = SF_KEY(sf__block_of(bnd, nb, j), i); /* j's block reads i */
    }
    if (sf__sort_u64(k, m)) {
        free(k);
        return SF_ENOMEM;
    }
    size_t u = 0;
    for (size_t p = 0; p < m; p++)
        if (u == 0 || k[p] != k[u - 1]) k[u++] = k[p];
    *keys = k;
    *nk = (uint32_t)u;
    return SF_OK;
}

/* The slot of node i in block b's ghosts (the pair is in keys[lo .. hi)). */
static uint32_t slot_of(const uint64_t *keys, uint32_t lo, uint32_t hi, int b, uint32_t i)
{
    const uint64_t key = SF_KEY(b, i);
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (keys[mid] < key) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* First export of a node >= i (the exports are sorted by node). */
static uint32_t export_at(const sf_sim_t *s, uint32_t i)
{
    uint32_t lo = 0, hi = s->ng;
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if ((uint32_t)(s->ex[mid] >> 32) < i) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

uint64_t *sf__sim_ghost_exports(const sf_sim_t *s, const uint64_t *keys, uint32_t nk)
{
    uint64_t *ex = malloc(sizeof *ex * (nk ? nk : 1));
    if (!ex) return NULL;
    for (uint32_t p = 0; p < nk; p++) ex[p] = (keys[p] & 0xffffffffu) << 32 | (s->n + p);
    if (sf__sort_u64(ex, nk)) {
        free(ex);
        return NULL;
    }
    return ex;
}

void sf__sim_ghost_apply(sf_sim_t *s, const uint64_t *keys, const uint64_t *ex, uint32_t nk,
                         const uint32_t *cross)
{
    const uint32_t n = s->n;
    s->ng = nk;
    /* the old partition's cross springs read their far ends in place again */
    for (uint32_t c = 0; c < s->n_cross; c++) {
        const uint32_t q = s->cross[c];
        s->sg[q >> 2].e4[2 * (q & 3) + 1] = 4 * s->sp[q].j;
    }
    uint32_t g = 0;
    for (int b = 0; b < s->nblocks; b++) {
        sf__block *B = s->blk + b;
        B->g_lo = g;
        while (g < nk && (int)(keys[g] >> 32) == b) g++;
        B->g_hi = g;
        /* the block's cross springs (cross[c_lo .. c_hi)): their ghost slots */
        for (uint32_t c = B->c_lo; c < B->c_hi; c++) {
            const uint32_t q = cross[c];
            s->sg[q >> 2].e4[2 * (q & 3) + 1] = 4 * (n + slot_of(keys, B->g_lo, B->g_hi, b, s->sp[q].j));
        }
        for (uint32_t p = B->in_lo; p < B->in_hi; p++)
            s->in_g[p] = 4 * (n + slot_of(keys, B->g_lo, B->g_hi, b, SF_SI(s, s->in_sp[p])));
    }
    memcpy(s->ex, ex, sizeof *ex * nk);
    for (int b = 0; b < s->nblocks; b++) {
        s->blk[b].ex_lo = export_at(s, s->blk[b].lo);
        s->blk[b].ex_hi = export_at(s, s->blk[b].hi);
    }
    sf__sim_ghost_export_all(s); /* between steps x, v are the current state */
}

/* Export e (node << 32 | n + slot) into its ghost slot + off (0, or the start of a
 * staging half): the position, and with dashpots the velocity. */
static void copy_node(const sf_sim_t *s, uint32_t off, uint64_t e)
{
    const uint32_t src = (uint32_t)(e >> 32), dst = (uint32_t)e + off;
    memcpy(SF_X(s, dst), SF_X(s, src), 4 * sizeof *s->x);
    if (s->vgh) memcpy(s->vgh + 3 * (size_t)(dst - s->n), s->v + 3 * (size_t)src, 3 * sizeof *s->vgh);
}

/* where an export goes: its ghost slot, or staged, the slot's place in half s->spar */
static uint32_t export_offset(const sf_sim_t *s, int staged)
{
    return staged ? s->gcap * (1 + s->spar) : 0;
}

void sf__sim_ghost_export(const sf_sim_t *s, const sf__block *B, int staged)
{
    const uint32_t off = export_offset(s, staged);
    for (uint32_t p = B->ex_lo; p < B->ex_hi; p++) copy_node(s, off, s->ex[p]);
}

void sf__sim_ghost_export_node(const sf_sim_t *s, uint32_t i, int staged)
{
    const uint32_t off = export_offset(s, staged);
    for (uint32_t p = export_at(s, i); p < s->ng && (uint32_t)(s->ex[p] >> 32) == i; p++)
        copy_node(s, off, s->ex[p]);
}

void sf__sim_ghost_export_all(sf_sim_t *s)
{
    for (uint32_t p = 0; p < s->ng; p++) copy_node(s, 0, s->ex[p]);
    s->ghosts_staged = 0; /* newer than anything staged */
}

int sf__sim_ghost_fetch(const sf_sim_t *s, const sf__block *B)
{
    if (!s->ghosts_staged || B->g_hi == B->g_lo) return 0;
    const size_t g = s->n + B->g_lo, k = B->g_hi - B->g_lo, h = s->gcap * (1 + (size_t)s->gstaged);
    memcpy(SF_X(s, g), SF_X(s, g + h), 4 * sizeof *s->x * k);
    if (s->vgh) memcpy(s->vgh + 3 * (g - s->n), s->vgh + 3 * (g - s->n + h), 3 * sizeof *s->vgh * k);
    return 1;
}
