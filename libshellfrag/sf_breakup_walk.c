/*
 * The break-up model itself: a depth-first walk over each initial fragment's binary
 * tree (full mode, which stores the fragments in this order), and the parallel drivers
 * of the two modes. Streaming mode walks the same trees level by level
 * (sf_breakup_levels.c), which is faster and gives the same counts.
 *
 * Random numbers are counter-based: tree node `id` (root 1, children 2 id and 2 id + 1,
 * so id encodes the lineage) of initial fragment f gets sf__mix64(key_f + id * phi),
 * i.e. position id of a splitmix64 stream keyed by (seed, f). The low 32 bits decide
 * whether the node breaks, the high 32 bits which side. Nothing depends on the order in
 * which trees are visited, so any thread may take any tree.
 *
 * The walk needs no stack of nodes: after a leaf, the next node is found from id alone
 * (strip the trailing 1 bits, i.e. climb to the nearest left-child ancestor, and step to
 * its right sibling). Both halves of a parent have the same (g, i), so only i per depth
 * is remembered.
 *
 * Statistics are integers per (g, i) cell, folded into histograms once per tree, so no
 * log, sqrt or division is done per fragment (sf_breakup_tables.c explains the bins).
 */
#include <omp.h>
#include <stdlib.h>

#include "sf_breakup_internal.h"

#define PHI 0x9e3779b97f4a7c15ULL

enum { LEAF_COUNT, LEAF_RECORD };

static inline uint64_t tree_key(const sf__bk_tables *t, uint64_t f)
{
    return sf__mix64(t->seed_key + sf__mix64(f));
}

/* 53-bit integer mass u in [1, 2^53] of initial fragment f: m_init = m0 u 2^-53. */
static inline uint64_t initial_u(const sf_breakup_options *o, uint64_t key)
{
    if (o->initial_mass == SF_BREAKUP_MASS_FIXED) return (uint64_t)1 << 53;
    return (sf__mix64(key) >> 11) + 1;
}

static inline __attribute__((always_inline)) uint64_t
walk_tree(const sf__bk_tables *t, uint64_t key, int mode, uint64_t *rec, uint64_t f)
{
    const unsigned G = t->G;
    const uint64_t bthr = t->break_thr;
    const uint64_t *sthr = t->side_thr + SF__BK_DOFF;
    uint8_t istk[SF__BK_GMAX + 2];
    uint64_t rstk[SF__BK_GMAX + 2]; /* hash of the right child waiting at each depth */
    uint64_t id = 1, n = 0, r = sf__mix64(key + PHI);
    unsigned g = 0, i = 0;
    istk[0] = 0;
    for (;;) {
        /* Both children's hashes are computed before the (unpredictable) break decision
         * is known, so after a mispredicted decision the next node's random value is
         * already there: a leaf resumes at a right sibling whose hash waits in rstk. */
        const uint64_t idp = key + 2 * id * PHI;
        const uint64_t r_left = sf__mix64(idp), r_right = sf__mix64(idp + PHI);
        if (g < G && (r & 0xffffffffu) < bthr) {
            int d = 2 * (int)i - (int)g;
            unsigned side = (r >> 32) < sthr[d];
            id <<= 1;
            g++;
            i += side;
            istk[g] = (uint8_t)i;
            rstk[g] = r_right;
            r = r_left;
            continue;
        }
        if (mode == LEAF_RECORD) rec[n] = f << 12 | (uint64_t)g << 6 | i;
        n++;
        unsigned tz = (unsigned)__builtin_ctzll(~id);
        if (tz > g) break; /* climbed past the root: the tree is done */
        id = (id >> tz) | 1;
        g -= tz;
        i = istk[g];
        r = rstk[g];
    }
    return n;
}

/* Fold the cells of one tree (initial mass u) into st; clears the scratch. */
static void fold_tree(const sf__bk_tables *t, uint64_t u, sf__bk_scratch *ws, sf__bk_stats *st)
{
    const unsigned G = t->G, qm = t->qm, qr = t->qr;
    const double lu = log2((double)u);
    const int64_t km0 = (int64_t)floor((double)qm * lu);
    /* qr (log2 R_g - rg_e_lo) + qr (g >> 1), shape part added per cell; always > 0 */
    const double x0 = (double)qr * (0.5 * (lu - 53.0 + t->log2_m0) - t->rg_e_lo);
    int64_t kmin = INT64_MAX, kmax = -1;
    uint64_t total = 0;
    for (uint32_t k = 0; k < ws->n_touched; k++) {
        unsigned c = ws->touched[k], g = t->cell_g[c], i = t->cell_i[c];
        uint64_t n = ws->cnt[c];
        ws->cnt[c] = 0;
        total += n;
        st->gen[g] += n;
        if (g > st->max_generation) st->max_generation = g;
        st->hm[km0 + (int64_t)qm * (G - g)] += n;
        int dd = 2 * (int)i - (int)g + SF__BK_DOFF;
        int64_t kr = (int64_t)(x0 + t->rg_qc[dd]) - (int64_t)qr * (g >> 1);
        if (kr < 0) kr = 0; /* never taken: the range is chosen to hold every fragment */
        if (kr >= (int64_t)t->nb_rg) kr = (int64_t)t->nb_rg - 1;
        st->hrg[kr] += n;
        ws->wsum[kr] += n << (G - g);
        if (kr < kmin) kmin = kr;
        if (kr > kmax) kmax = kr;
        st->hs[t->s_bin[dd]] += n;
    }
    ws->n_touched = 0;
    for (int64_t k = kmin; k <= kmax; k++) {
        if (!ws->wsum[k]) continue;
        sf__u192_add128(&st->msum[k], (unsigned __int128)u * ws->wsum[k]);
        ws->wsum[k] = 0;
    }
    sf__u192_add128(&st->mass_init, (unsigned __int128)u << G);
    st->n_fragments += total;
}

static int n_threads_of(const sf_breakup_options *o)
{
    return o->n_threads > 0 ? o->n_threads : omp_get_max_threads();
}

static uint64_t chunk_of(uint64_t n0, int nt)
{
    uint64_t c = n0 / ((uint64_t)nt * 64);
    return c < 1 ? 1 : c > 64 ? 64 : c;
}

/* Per-thread statistics and scratch; merged into st in thread order (integers). */
typedef struct thread_part {
    sf__bk_stats st;
    sf__bk_scratch *ws;
} thread_part;

static int parts_alloc(thread_part *parts, int nt, const sf__bk_tables *t)
{
    for (int k = 0; k < nt; k++) {
        int rc = sf__bk_stats_alloc(&parts[k].st, t);
        if (rc) return rc;
        parts[k].ws = calloc(1, sizeof *parts[k].ws);
        if (!parts[k].ws) return sf__fail(NULL, SF_ENOMEM, "break-up scratch");
        parts[k].ws->wsum = calloc(t->nb_rg, sizeof *parts[k].ws->wsum);
        if (!parts[k].ws->wsum) return sf__fail(NULL, SF_ENOMEM, "break-up scratch");
        sf__bk_levels_init(parts[k].ws, t);
    }
    return SF_OK;
}

static void parts_free(thread_part *parts, int nt)
{
    if (!parts) return;
    for (int k = 0; k < nt; k++) {
        sf__bk_stats_free(&parts[k].st);
        if (parts[k].ws) free(parts[k].ws->wsum);
        free(parts[k].ws);
    }
    free(parts);
}

/* Streaming: walk and fold every tree; memory independent of the fragment count. */
static void run_stream(const sf_breakup_options *o, const sf__bk_tables *t, thread_part *parts,
                       int nt)
{
    const uint64_t n0 = o->n_initial, chunk = chunk_of(n0, nt);
#pragma omp parallel num_threads(nt)
    {
        thread_part *me = &parts[omp_get_thread_num()];
#pragma omp for schedule(dynamic, chunk)
        for (uint64_t f = 0; f < n0; f++) {
            uint64_t key = tree_key(t, f);
            sf__bk_walk_levels(t, key, me->ws);
            fold_tree(t, initial_u(o, key), me->ws, &me->st);
        }
    }
}

/* Full mode: count the leaves of every tree, place the records at exact offsets
 * (so memory is 8 bytes per fragment and the order is independent of the threads),
 * then build the statistics from the stored records alone. */
static int run_full(const sf_breakup_options *o, const sf__bk_tables *t, thread_part *parts,
                    int nt, uint64_t **records_out, uint64_t **u_out, size_t *n_out,
                    char *errbuf)
{
    const uint64_t n0 = o->n_initial, chunk = chunk_of(n0, nt);
    if (n0 > o->max_memory / 16)
        return sf__fail(errbuf, SF_ERANGE,
                        "full mode needs 16 bytes per initial fragment (%llu), max_memory=%llu",
                        (unsigned long long)n0, (unsigned long long)o->max_memory);
    uint64_t *off = malloc((size_t)(n0 + 1) * sizeof *off);
    uint64_t *u = malloc((size_t)n0 * sizeof *u);
    if (!off || !u) {
        free(off);
        free(u);
        return sf__fail(errbuf, SF_ENOMEM, "full mode: arrays for %llu initial fragments",
                        (unsigned long long)n0);
    }
#pragma omp parallel for num_threads(nt) schedule(dynamic, chunk)
    for (uint64_t f = 0; f < n0; f++) {
        uint64_t key = tree_key(t, f);
        off[f + 1] = walk_tree(t, key, LEAF_COUNT, NULL, f);
        u[f] = initial_u(o, key);
    }
    off[0] = 0;
    for (uint64_t f = 0; f < n0; f++) off[f + 1] += off[f];
    const uint64_t total = off[n0];
    const uint64_t room = (o->max_memory - 16 * n0) / 8;
    if (total > room || total > SIZE_MAX / 8) {
        free(off);
        free(u);
        return sf__fail(errbuf, SF_ERANGE,
                        "full mode: %llu fragments need %.4g bytes, max_memory=%llu; raise "
                        "max_memory or use streaming mode",
                        (unsigned long long)total, 8.0 * (double)total + 16.0 * (double)n0,
                        (unsigned long long)o->max_memory);
    }
    uint64_t *rec = malloc((size_t)(total ? total : 1) * sizeof *rec);
    if (!rec) {
        free(off);
        free(u);
        return sf__fail(errbuf, SF_ENOMEM, "full mode: %llu fragment records",
                        (unsigned long long)total);
    }
#pragma omp parallel for num_threads(nt) schedule(dynamic, chunk)
    for (uint64_t f = 0; f < n0; f++)
        walk_tree(t, tree_key(t, f), LEAF_RECORD, rec + off[f], f);
#pragma omp parallel num_threads(nt)
    {
        thread_part *me = &parts[omp_get_thread_num()];
#pragma omp for schedule(dynamic, chunk)
        for (uint64_t f = 0; f < n0; f++) {
            sf__bk_scratch *ws = me->ws;
            for (uint64_t k = off[f]; k < off[f + 1]; k++) {
                unsigned g = (unsigned)(rec[k] >> 6) & 63u, i = (unsigned)rec[k] & 63u;
                unsigned c = ((g * (g + 1)) >> 1) + i;
                if (ws->cnt[c]++ == 0) ws->touched[ws->n_touched++] = (uint16_t)c;
            }
            fold_tree(t, u[f], ws, &me->st);
        }
    }
    free(off);
    *records_out = rec;
    *u_out = u;
    *n_out = (size_t)total;
    return SF_OK;
}

int sf__breakup_simulate(const sf_breakup_options *o, const sf__bk_tables *t, sf__bk_stats *st,
                         uint64_t **records, uint64_t **u_init, size_t *n_records, char *errbuf)
{
    const int nt = n_threads_of(o);
    thread_part *parts = calloc((size_t)nt, sizeof *parts);
    if (!parts) return sf__fail(errbuf, SF_ENOMEM, "break-up: %d thread workspaces", nt);
    int rc = parts_alloc(parts, nt, t);
    if (!rc) rc = sf__bk_stats_alloc(st, t);
    if (rc) {
        parts_free(parts, nt);
        return sf__fail(errbuf, rc, "%s", sf_last_error());
    }
    if (o->mode == SF_BREAKUP_MODE_STREAM)
        run_stream(o, t, parts, nt);
    else
        rc = run_full(o, t, parts, nt, records, u_init, n_records, errbuf);
    if (!rc)
        for (int k = 0; k < nt; k++) sf__bk_stats_merge(st, &parts[k].st, t);
    parts_free(parts, nt);
    return rc;
}
