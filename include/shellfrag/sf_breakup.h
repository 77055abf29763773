/**
 * @file shellfrag/sf_breakup.h
 * @brief The stochastic binary break-up (shape) model of section 3.1 and Fig. 5 of
 *        Wittel et al.: rectangles that break into two equal halves with probability p
 *        at every generation.
 *
 * Model: n_initial rectangles of aspect ratio r >= 1 with masses uniform in (0, m0]
 * (or all m0), sides a = sqrt(m r), b = sqrt(m / r). At every generation each fragment
 * independently breaks into two equal halves with probability p, else it is final; the
 * side that is halved is chosen with probability proportional to its length (or 1/2
 * each, the control). Fragments reaching the last generation G are final. For each
 * final fragment: a, b, mass m = a b, perimeter A = 2 (a + b),
 * R_g = sqrt(a^2 + b^2) / (2 sqrt 3) and the shape factor S = R_g A / m.
 *
 * Two modes with identical statistics: SF_BREAKUP_MODE_FULL keeps one 8-byte record per
 * final fragment (copy-out with sf_breakup_copy_fragments()); SF_BREAKUP_MODE_STREAM only
 * accumulates the histograms, with memory independent of the number of fragments.
 *
 * Reproducibility: random numbers are counter-based, keyed by the seed, the index of the
 * initial fragment and the lineage of each fragment; every count is an integer and the
 * mass sums are exact integers, so the same options give bitwise-identical results
 * whatever the number of threads.
 *
 * Thread safety: one thread at a time per sf_breakup_t (sf_breakup_run() itself uses
 * n_threads OpenMP threads); distinct handles are independent; const accessors on a
 * handle that is not running may be called from any number of threads at once.
 * Errors: details go to sf_last_error() and, for non-const calls, sf_breakup_errmsg().
 */
#ifndef SHELLFRAG_SF_BREAKUP_H
#define SHELLFRAG_SF_BREAKUP_H
#include "sf_common.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Opaque break-up model handle. Create with sf_breakup_create(), run with
 *  sf_breakup_run(), free with sf_breakup_free(). */
typedef struct sf_breakup sf_breakup_t;

/** Which side is halved (sf_breakup_options.side_rule). */
enum sf_breakup_side_rule {
    /** side a with probability a / (a + b): the paper's rule */
    SF_BREAKUP_SIDE_PROPORTIONAL = 0,
    /** each side with probability 1/2: the control that keeps fragments elongated */
    SF_BREAKUP_SIDE_EQUAL = 1
};

/** Initial masses (sf_breakup_options.initial_mass). */
enum sf_breakup_initial_mass {
    SF_BREAKUP_MASS_UNIFORM = 0, /**< uniform in (0, m0] (53-bit resolution) */
    SF_BREAKUP_MASS_FIXED = 1    /**< all equal to m0 */
};

/** Storage mode (sf_breakup_options.mode). */
enum sf_breakup_mode {
    SF_BREAKUP_MODE_FULL = 0,  /**< keep every final fragment (8 bytes each) */
    SF_BREAKUP_MODE_STREAM = 1 /**< histograms only; memory independent of the count */
};

/** Break-up options. Fill with SF_BREAKUP_OPTIONS_DEFAULT(); append-only.
 *  A fit window bound of 0 means "automatic" (documented per field). */
typedef struct sf_breakup_options {
    uint32_t struct_size;  /**< set by sf_breakup_options_default(); do not touch */
    uint32_t generations;  /**< G, the last generation, 0..62; default 30 */
    uint64_t n_initial;    /**< initial fragments n0, 1..2^52; default 3000 */
    uint64_t seed;         /**< seed of the counter-based generator; default 1 */
    double p;              /**< break probability per generation, in (0, 1];
                                default 2^-0.65 (tau = 1.35) */
    double aspect_ratio;   /**< initial aspect ratio r = a / b, in [1, 1e15]; default 20 */
    double m0;             /**< largest initial mass, finite > 0; default 1 */
    int32_t side_rule;     /**< enum sf_breakup_side_rule; default PROPORTIONAL */
    int32_t initial_mass;  /**< enum sf_breakup_initial_mass; default UNIFORM */
    int32_t mode;          /**< enum sf_breakup_mode; default SF_BREAKUP_MODE_FULL */
    int32_t n_threads;     /**< OpenMP threads, 0..1024; 0 = the OpenMP default */
    uint64_t max_memory;   /**< full mode: cap in bytes on the fragment records
                                (8 bytes per fragment + 16 per initial fragment);
                                exceeding it makes sf_breakup_run() fail with
                                SF_ERANGE; > 0; default 2^30 */
    uint32_t m_bins_per_octave;  /**< histogram bins per factor 2 of m, 1..64; default 1.
                                      Bins are aligned with m0 2^-k: with uniform initial
                                      masses F(m) is a staircase that is flat on each
                                      octave, so finer bins bias the tau fit (by about
                                      tau / n_octaves^2, weighted towards small m) */
    uint32_t rg_bins_per_octave; /**< histogram bins per factor 2 of R_g, 1..64; default 4 */
    uint32_t s_bins_per_octave;  /**< histogram bins per factor 2 of S, 1..64; default 1
                                      (S takes discrete values, physics notes 9.1) */
    uint32_t flags;              /**< 0 (reserved) */
    double fit_m_min;      /**< tau fit window (bin centres); 0 = m0 2^-(G-4) */
    double fit_m_max;      /**< 0 = m0 2^-4 */
    double fit_rg_min;     /**< alpha_shape fit window of R_g; 0 = sqrt(fit_m_min / 6),
                                the R_g of a square of mass fit_m_min */
    double fit_rg_max;     /**< 0 = sqrt(fit_m_max / 6) */
    double fit_s_small_min; /**< beta_shape small-S window; 0 = 2 */
    double fit_s_small_max; /**< 0 = 30 */
    double fit_s_large_min; /**< beta_shape large-S window; 0 = 100 */
    double fit_s_large_max; /**< 0 = 1000 */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_breakup_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION if struct_size is unknown.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_options_default(sf_breakup_options *opts,
                                                   size_t struct_size);
/** Fill the sf_breakup_options at @p p with defaults: sf_breakup_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_BREAKUP_OPTIONS_DEFAULT(p) sf_breakup_options_default((p), sizeof *(p))

/** Create a model with validated options (nothing is simulated yet).
 *  @param[out] out  new handle on success, NULL on failure; free with sf_breakup_free()
 *  @param[in]  opts options (NULL = defaults); copied, not retained
 *  @return SF_OK, SF_EINVAL (a field out of range, named in the message), SF_EVERSION
 *          or SF_ENOMEM; details in sf_last_error().
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_create(sf_breakup_t **out, const sf_breakup_options *opts);

/** Free a model; NULL is a no-op. @since 0.1.0 */
SF_API void sf_breakup_free(sf_breakup_t *bk);

/** Run the model from scratch (a second call repeats it and gives the same results).
 *  Full mode first counts the fragments of every tree (a quick pass), checks max_memory,
 *  then stores the records, so an SF_ERANGE comes before any large allocation.
 *  On failure the results of the previous run, if any, are kept unchanged.
 *  @return SF_OK, SF_EINVAL (NULL), SF_ERANGE (full mode: the fragments would need more
 *          than max_memory bytes) or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_run(sf_breakup_t *bk);

/** Message of the last failed non-const call on @p bk, "" if none; owned by the handle,
 *  valid until the next call on it. Never NULL (NULL handle: ""). @since 0.1.0 */
SF_API const char *sf_breakup_errmsg(const sf_breakup_t *bk);

/** Copy the options in use (struct_size set by the caller, which receives that many
 *  bytes). @return SF_OK, SF_EINVAL or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_get_options(const sf_breakup_t *bk, sf_breakup_options *out);

/** Results of a run. Append-only; the caller sets struct_size. A fit that has fewer
 *  than 3 usable bins in its window gives NaN and 0 bins. */
typedef struct sf_breakup_results {
    uint32_t struct_size;    /**< set by the caller to sizeof(sf_breakup_results) */
    uint32_t max_generation; /**< largest generation of a final fragment */
    uint64_t n_fragments;    /**< final fragments */
    uint64_t n_initial;      /**< initial fragments */
    double tau;              /**< exponent of F(m) ~ m^-tau, fitted in the m window */
    double tau_err;          /**< its standard error */
    double tau_theory;       /**< 2 + ln p / ln 2 */
    double alpha_shape;      /**< <m> ~ R_g^alpha, fitted in the R_g window */
    double alpha_shape_err;  /**< standard error of alpha_shape */
    double beta_small_s;     /**< f(S) ~ S^-beta in the small-S window */
    double beta_small_s_err; /**< standard error of beta_small_s */
    double beta_large_s;     /**< f(S) ~ S^-beta in the large-S window */
    double beta_large_s_err; /**< standard error of beta_large_s */
    double mass_initial;     /**< total initial mass */
    double mass_final;       /**< total final mass (from exact integer sums: equal to
                                  mass_initial) */
    double wall_seconds;     /**< wall-clock time of sf_breakup_run() (not reproducible) */
    /** tau fit window actually used (bin centres of m), lower end: the option or its
     *  automatic value */
    double fit_m_min, fit_m_max;   /**< tau fit window actually used, upper end */
    /** alpha_shape fit window of R_g actually used, lower end */
    double fit_rg_min, fit_rg_max; /**< alpha_shape fit window of R_g actually used,
                                        upper end */
    uint32_t tau_bins;          /**< bins used by the tau fit */
    uint32_t alpha_bins;        /**< bins used by the alpha_shape fit */
    uint32_t beta_small_bins;   /**< bins used by the small-S beta fit */
    uint32_t beta_large_bins;   /**< bins used by the large-S beta fit */
} sf_breakup_results;

/** Copy the results of the last run into @p out (whose struct_size the caller sets).
 *  @return SF_OK, SF_EINVAL, SF_EVERSION or SF_ESTATE (not run yet). @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_get_results(const sf_breakup_t *bk, sf_breakup_results *out);

/** Tables (sf_breakup_copy_table()). Every table has SF_BREAKUP_TABLE_COLS columns. */
enum sf_breakup_table {
    /** F(m): lower edge, upper edge, centre (geometric mean), count,
     *  density count / (width n_fragments) */
    SF_BREAKUP_TABLE_MASS = 0,
    /** histogram of R_g, columns as for MASS */
    SF_BREAKUP_TABLE_RG = 1,
    /** f(S), columns as for MASS */
    SF_BREAKUP_TABLE_S = 2,
    /** <m>(R_g): R_g lower edge, upper edge, centre, count, mean mass in the bin
     *  (NaN where the count is 0) */
    SF_BREAKUP_TABLE_MEAN_MASS = 3
};
/** Number of columns (doubles per row) of every sf_breakup_copy_table() table. */
#define SF_BREAKUP_TABLE_COLS 5

/** Copy a table, row-major [n][SF_BREAKUP_TABLE_COLS] doubles, rows from the first to the
 *  last non-empty bin. Counts are exact (integers below 2^53). Bins are found by exact
 *  exponent arithmetic (m = m0 u 2^-53 2^-g is binned from floor(q log2 u) shifted by
 *  q g; R_g and S from per-shape tables), so both modes and every thread count bin
 *  alike; re-binning a copied value with log() may differ at an edge by rounding.
 *  Mean masses come from exact integer mass sums.
 *  @param[in]  which  enum sf_breakup_table
 *  @param[out] buf    caller buffer of @p cap rows (may be NULL when cap is 0)
 *  @param[out] n_out  number of rows needed (always written)
 *  @return SF_OK, SF_EINVAL, SF_ESTATE (not run) or SF_ERANGE if cap < *n_out
 *          (nothing copied). @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_copy_table(const sf_breakup_t *bk, int32_t which,
                                              double *buf, size_t cap, size_t *n_out);

/** Copy the number of final fragments per generation 0..G (G + 1 values).
 *  @return as sf_breakup_copy_table(). @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_copy_generation_counts(const sf_breakup_t *bk,
                                                          uint64_t *buf, size_t cap,
                                                          size_t *n_out);

/** Per-fragment quantities (sf_breakup_copy_fragments()). */
enum sf_breakup_quantity {
    SF_BREAKUP_Q_A = 0,          /**< side a = a0 2^-i (exact) */
    SF_BREAKUP_Q_B = 1,          /**< side b = b0 2^-j (exact), i + j = generation */
    SF_BREAKUP_Q_MASS = 2,       /**< m = m_initial 2^-generation (exact; a b to rounding) */
    SF_BREAKUP_Q_PERIMETER = 3,  /**< A = 2 (a + b) */
    SF_BREAKUP_Q_RG = 4,         /**< R_g = sqrt(a^2 + b^2) / (2 sqrt 3) */
    SF_BREAKUP_Q_S = 5,          /**< S = R_g A / m */
    SF_BREAKUP_Q_GENERATION = 6, /**< generation g (number of halvings) */
    SF_BREAKUP_Q_INITIAL = 7     /**< index of the initial fragment it came from */
};

/** Copy @p count values of one quantity for the final fragments first .. first+count-1
 *  (full mode only). Fragments are ordered by initial fragment, then depth-first; the
 *  order is the same whatever the thread count.
 *  @param[in]  quantity enum sf_breakup_quantity
 *  @param[out] buf      caller buffer of @p count doubles
 *  @return SF_OK, SF_EINVAL (bad quantity, NULL buf with count > 0), SF_ESTATE (not run,
 *          or streaming mode) or SF_ERANGE (first + count > n_fragments; nothing copied).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_copy_fragments(const sf_breakup_t *bk, int32_t quantity,
                                                  size_t first, size_t count, double *buf);

/** Bytes held by the handle (histograms, and in full mode the fragment records).
 *  0 for NULL. @since 0.1.0 */
SF_API size_t sf_breakup_memory_bytes(const sf_breakup_t *bk);

/** Shape quantities of one a x b rectangle, as used by the model.
 *  @param[out] mass, perimeter, rg, s  a b, 2 (a + b), sqrt(a^2 + b^2) / (2 sqrt 3),
 *              rg perimeter / mass; any may be NULL
 *  @return SF_OK, or SF_EINVAL unless a and b are finite and > 0. @since 0.1.0 */
SF_API SF_NODISCARD int sf_breakup_rectangle(double a, double b, double *mass,
                                             double *perimeter, double *rg, double *s);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_BREAKUP_H */
