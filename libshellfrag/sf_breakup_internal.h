/* Private definitions of the break-up model, shared by the sf_breakup*.c files. */
#ifndef SHELLFRAG_SF_BREAKUP_INTERNAL_H
#define SHELLFRAG_SF_BREAKUP_INTERNAL_H
#include "shellfrag/sf_breakup.h"
#include "sf_internal.h"

#define SF__BK_GMAX 62
/* d = i - j (halvings of a minus halvings of b) lies in [-62, 62]; tables use d + 62. */
#define SF__BK_DOFF 62
#define SF__BK_ND (2 * SF__BK_GMAX + 1)
/* Cells (g, i), 0 <= i <= g <= G, numbered g (g + 1) / 2 + i. */
#define SF__BK_NCELL ((SF__BK_GMAX + 1) * (SF__BK_GMAX + 2) / 2)

/*
 * Masses are exact integers: an initial fragment has mass m0 u 2^-53 with u in
 * [1, 2^53]; its generation-g descendants have u 2^(G-g) units of m0 2^-(53+G). Sums of
 * these need up to ~2^170, so they are kept in three 64-bit limbs (order-independent).
 */
typedef struct sf__u192 {
    uint64_t w[3];
} sf__u192;

static inline void sf__u192_add128(sf__u192 *a, unsigned __int128 x)
{
    uint64_t lo = (uint64_t)x, hi = (uint64_t)(x >> 64);
    uint64_t s0 = a->w[0] + lo;
    uint64_t c0 = s0 < lo;
    uint64_t s1 = a->w[1] + hi;
    uint64_t c1 = s1 < hi;
    uint64_t s1c = s1 + c0;
    c1 += s1c < c0;
    a->w[0] = s0;
    a->w[1] = s1c;
    a->w[2] += c1;
}
static inline void sf__u192_add(sf__u192 *a, const sf__u192 *b)
{
    sf__u192_add128(a, (unsigned __int128)b->w[0] | ((unsigned __int128)b->w[1] << 64));
    a->w[2] += b->w[2];
}
static inline double sf__u192_to_double(const sf__u192 *a)
{
    return ldexp((double)a->w[2], 128) + ldexp((double)a->w[1], 64) + (double)a->w[0];
}

/* Constant tables of one model, shared read-only by the threads of a run. */
typedef struct sf__bk_tables {
    uint64_t break_thr;               /* break if (r & 0xffffffff) < break_thr */
    uint64_t side_thr[SF__BK_ND];     /* halve a if (r >> 32) < side_thr[d + 62] */
    double rg_qc[SF__BK_ND];          /* R_g bin offset per shape, see sf_breakup_walk.c */
    int32_t s_bin[SF__BK_ND];         /* S bin per shape */
    uint8_t cell_g[SF__BK_NCELL], cell_i[SF__BK_NCELL];
    uint32_t G, qm, qr, qs; /* generations; bins per octave of m, R_g, S */
    double log2_m0, rg_e_lo;          /* R_g histogram starts at 2^rg_e_lo */
    double m_lo;                      /* mass histogram starts at m0 2^-(53+G) */
    uint32_t nb_m, nb_rg, nb_s, pad_;
    uint64_t seed_key;
} sf__bk_tables;

/* Integer statistics of a run (or of one thread's share of it). */
typedef struct sf__bk_stats {
    uint64_t *hm, *hrg, *hs; /* [nb_m], [nb_rg], [nb_s] counts */
    sf__u192 *msum;          /* [nb_rg] mass sums per R_g bin, units m0 2^-(53+G) */
    uint64_t gen[SF__BK_GMAX + 1];
    sf__u192 mass_init;      /* same units */
    uint64_t n_fragments;
    uint32_t max_generation, pad_;
} sf__bk_stats;

struct sf_breakup {
    sf_breakup_options opt;
    char errmsg[SF__ERRMSG_LEN];
    int has_run;
    int pad_;
    sf__bk_tables tab;
    sf__bk_stats st;
    sf_breakup_results res;
    /* full mode: record = initial index << 12 | generation << 6 | i, and u per initial */
    uint64_t *records;
    uint64_t *u_init;
    size_t n_records;
};

/* Pairs of sibling nodes taken from one level at a time by the streaming walk
 * (sf_breakup_levels.c); a level never holds more than twice this many. */
#define SF__BK_BATCH 128

/* Per-thread scratch for walking one tree and folding it into the statistics. */
typedef struct sf__bk_scratch {
    uint64_t cnt[SF__BK_NCELL];         /* final fragments per (g, i) cell of this tree */
    uint16_t touched[SF__BK_NCELL + 1]; /* nonzero cells; + 1: a write one slot past the list */
    uint32_t n_touched, pad_;
    uint64_t *wsum; /* [nb_rg], mass units 2^(G-g) per R_g bin of the tree */
    /* level queues of the streaming walk: sibling pairs (hash state of the left one,
     * shape index d + 62), and per shape index its side threshold and the counts of one
     * batch (see sf_breakup_levels.c) */
    uint64_t q[SF__BK_GMAX][2 * SF__BK_BATCH][2];
    uint32_t qn[SF__BK_GMAX];
    uint8_t elo[SF__BK_GMAX], ehi[SF__BK_GMAX]; /* range of the shape index per level */
    uint32_t pad2_;
    uint64_t shape[2 * SF__BK_ND]; /* [e]: side threshold, [SF__BK_ND + e]: counts */
} sf__bk_scratch;

/* Add n final fragments to cell c of the tree (branch-free touched list). */
static inline void sf__bk_count(uint64_t *restrict cnt, uint16_t *restrict touched,
                                uint32_t *nt, unsigned c, uint64_t n)
{
    uint64_t old = cnt[c];
    cnt[c] = old + n;
    touched[*nt] = (uint16_t)c;
    *nt += (old == 0) & (n != 0);
}

/* Prepare ws for sf__bk_walk_levels with the tables t. */
void sf__bk_levels_init(sf__bk_scratch *ws, const sf__bk_tables *t);
/* Walk the tree of key level by level into ws->cnt / ws->touched (streaming mode). */
void sf__bk_walk_levels(const sf__bk_tables *t, uint64_t key, sf__bk_scratch *ws);

int sf__breakup_options_load(sf_breakup_options *out, const sf_breakup_options *user);
void sf__breakup_tables_init(sf__bk_tables *t, const sf_breakup_options *o);
int sf__bk_stats_alloc(sf__bk_stats *s, const sf__bk_tables *t);
void sf__bk_stats_free(sf__bk_stats *s);
void sf__bk_stats_merge(sf__bk_stats *dst, const sf__bk_stats *src, const sf__bk_tables *t);

/* Run the model into st (and the records in full mode). Returns a status; on failure st,
 * records and u_init are left for the caller to free. */
int sf__breakup_simulate(const sf_breakup_options *o, const sf__bk_tables *t,
                         sf__bk_stats *st, uint64_t **records, uint64_t **u_init,
                         size_t *n_records, char *errbuf);
/* Fill res from st (fits of tau, alpha_shape, beta_shape). */
int sf__breakup_fit(const sf_breakup_options *o, const sf__bk_tables *t,
                    const sf__bk_stats *st, sf_breakup_results *res);

/* Edges of histogram bin k of a table: lo 2^(k / q). */
double sf__bk_edge(const sf__bk_tables *t, int which, double k);

#endif
