/**
 * @file shellfrag/sf_ensemble.h
 * @brief Ensembles of realizations per control value (E0, P0, p, ...): order parameters
 *        with standard errors, F(m), <m> against R_g, f(S), the critical point with the
 *        paper's exponents, and the data collapse (physics notes sections 5.7 and 6).
 *
 * Thread safety: an sf_ensemble_t is mutable (add, merge); one thread at a time may call
 * a non-const function on it. Const functions (every query below) may run in any number
 * of threads at once on an ensemble that no thread is modifying. Errors: non-const calls
 * write their message to sf_ensemble_errmsg() and sf_last_error(); const calls only to
 * sf_last_error().
 *
 * Model: the ensemble keeps one record per realization, keyed by (control value,
 * realization id); a key may be present only once. A record holds the realization's
 * order parameters and, unless keep_fragments = 0, its fragment masses, radii of
 * gyration, shape parameters and dust flags (28 bytes per fragment). Every result is
 * computed on demand from the records taken in increasing (control, id) order, so it is
 * bitwise identical whatever the order in which realizations were added or partial
 * ensembles merged (for parallel and MPI sweeps: each rank fills its own ensemble, rank
 * 0 merges them; a resumed sweep re-adds realizations read back from its result files).
 *
 * Order parameters of one realization (as sf_frags_get_summary()): M_max/M_tot, second
 * largest/M_tot, number of fragments (dust included), number of dust fragments,
 * <M> = M2/M1 (largest fragment excluded unless include_largest), M2/M1 over all
 * fragments, dust mass / M_tot, M_tot. Dust: fragments with at most dust_max_nodes
 * nodes when node counts are known, else fragments with mass <= dust_mass.
 *
 * Exponent names follow sf_stats.h: alpha_mmax, beta_mmax, gamma_mavg, delta_collapse,
 * alpha_shape (<m> ~ R_g^alpha_shape), beta_shape (f(S) ~ S^-beta_shape).
 *
 * Selecting a control value: functions taking @p control use the realizations whose
 * control value equals it exactly (as added); NaN selects every realization (pooled).
 * A value with no realization gives SF_ENOTFOUND.
 */
#ifndef SHELLFRAG_SF_ENSEMBLE_H
#define SHELLFRAG_SF_ENSEMBLE_H
#include "sf_common.h"
#include "sf_frags.h"
#include "sf_stats.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Opaque ensemble. Create with sf_ensemble_create(), free with sf_ensemble_free(). */
typedef struct sf_ensemble sf_ensemble_t;

/** Ensemble options. Fill with SF_ENSEMBLE_OPTIONS_DEFAULT(); append-only. */
typedef struct sf_ensemble_options {
    uint32_t struct_size;     /**< set by sf_ensemble_options_default(); do not touch */
    uint32_t include_largest; /**< 1: <M> includes the largest fragment; default 0 */
    uint32_t dust_max_nodes;  /**< dust = fragments with <= this many nodes (when node
                                   counts are known); >= 1, default 1 */
    uint32_t keep_fragments;  /**< 1: keep per-fragment values (needed for F(m), f(S),
                                   <m>(R_g), collapse); 0: order parameters only;
                                   default 1 */
    double dust_mass;         /**< dust = fragments with mass <= dust_mass when node
                                   counts are not given; finite, >= 0; default 0 */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_ensemble_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_options_default(sf_ensemble_options *opts,
                                                    size_t struct_size);
/** Fill the sf_ensemble_options at @p p with defaults: sf_ensemble_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_ENSEMBLE_OPTIONS_DEFAULT(p) sf_ensemble_options_default((p), sizeof *(p))

/** Create an empty ensemble.
 *  @param[out] out  new handle on success, NULL on failure; free with sf_ensemble_free()
 *  @param[in]  opts options (NULL = defaults); copied, not retained
 *  @return SF_OK, SF_EINVAL (bad field, named in the message), SF_EVERSION or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_create(sf_ensemble_t **out, const sf_ensemble_options *opts);

/** Free an ensemble; NULL is a no-op. @since 0.1.0 */
SF_API void sf_ensemble_free(sf_ensemble_t *ens);

/** Message of the last failed non-const call on @p ens, "" if it succeeded (or NULL
 *  handle). Owned by @p ens, valid until its next non-const call or sf_ensemble_free().
 *  @since 0.1.0 */
SF_API const char *sf_ensemble_errmsg(const sf_ensemble_t *ens);

/** Add one realization from a fragment set: masses, node counts (for dust), R_g in the
 *  initial configuration and shape parameters S are copied; @p fr is not retained.
 *  @param[in] control     control value (E0, P0, p, ...), finite
 *  @param[in] realization realization id (e.g. its seed index); (control, id) must be new
 *  @return SF_OK, SF_EINVAL (NULL, non-finite control, duplicate key) or SF_ENOMEM; on
 *          failure the ensemble is unchanged. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_add_frags(sf_ensemble_t *ens, double control,
                                              uint64_t realization, const sf_frags_t *fr);

/** Add one realization from plain arrays (other models, experiments, a sweep's result
 *  files). All arrays have @p n entries, any fragment order, and are read during the
 *  call only.
 *  @param[in] masses      fragment masses, finite, >= 0, total > 0
 *  @param[in] node_counts nodes per fragment (>= 1) for dust by dust_max_nodes, or NULL
 *                         (dust by mass <= dust_mass)
 *  @param[in] rg          radii of gyration (finite, >= 0), or NULL (none recorded)
 *  @param[in] shape       shape parameters S = R_g A / m (finite, >= 0), or NULL
 *  @return SF_OK, SF_EINVAL (NULL masses, n = 0, NaN, negative value, duplicate key) or
 *          SF_ENOMEM; on failure the ensemble is unchanged. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_add_arrays(sf_ensemble_t *ens, double control,
                                               uint64_t realization, size_t n,
                                               const double *masses,
                                               const uint32_t *node_counts, const double *rg,
                                               const double *shape);

/** Add every realization of @p src to @p dst (deep copy; @p src is unchanged). The two
 *  must have been created with equal options and share no (control, id) key.
 *  @return SF_OK, SF_EINVAL (NULL, @p src == @p dst, different options, shared key) or
 *          SF_ENOMEM; on failure @p dst is unchanged. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_merge(sf_ensemble_t *dst, const sf_ensemble_t *src);

/** Number of realizations (0 for NULL). @since 0.1.0 */
SF_API size_t sf_ensemble_count(const sf_ensemble_t *ens);

/** 1 if the realization (control, id) is present, 0 if not or NULL (for resuming).
 *  @since 0.1.0 */
SF_API int sf_ensemble_contains(const sf_ensemble_t *ens, double control,
                                uint64_t realization);

/** Copy the distinct control values, increasing.
 *  @param[out] buf [cap] values; @param[out] n_out number of values (always set)
 *  @return SF_OK, SF_EINVAL (NULL ens or n_out) or SF_ERANGE (cap < *n_out, nothing
 *          copied). @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_controls(const sf_ensemble_t *ens, double *buf,
                                                  size_t cap, size_t *n_out);

/** Columns of a per-realization row (sf_ensemble_copy_realizations). */
enum sf_ensemble_real_column {
    SF_ENS_REAL_CONTROL = 0,   /**< control value */
    SF_ENS_REAL_NFRAG = 1,     /**< number of fragments (dust included) */
    SF_ENS_REAL_NDUST = 2,     /**< number of dust fragments */
    SF_ENS_REAL_MMAX = 3,      /**< M_max / M_tot */
    SF_ENS_REAL_M2ND = 4,      /**< second largest / M_tot */
    SF_ENS_REAL_MAVG = 5,      /**< <M> (as chosen by include_largest) */
    SF_ENS_REAL_MAVG_ALL = 6,  /**< M2/M1 over all fragments */
    SF_ENS_REAL_DUST_FRAC = 7, /**< dust mass / M_tot */
    SF_ENS_REAL_MTOT = 8,      /**< M_tot */
    SF_ENS_REAL_NCOL = 9       /**< number of columns of a row */
};

/** Copy one row per realization in increasing (control, id) order.
 *  @param[out] ids  [cap] realization ids, or NULL (not copied)
 *  @param[out] rows [cap][SF_ENS_REAL_NCOL], or NULL (not copied)
 *  @param[out] n_out number of realizations (always set)
 *  @return SF_OK, SF_EINVAL or SF_ERANGE (cap < *n_out, nothing copied). @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_realizations(const sf_ensemble_t *ens, uint64_t *ids,
                                                      double *rows, size_t cap, size_t *n_out);

/** Columns of an order-parameter row (sf_ensemble_copy_order_parameters): each
 *  quantity is followed by the standard error of its mean over the realizations
 *  (sample standard deviation / sqrt(n); 0 with one realization). */
enum sf_ensemble_column {
    SF_ENS_CONTROL = 0,       /**< control value */
    SF_ENS_N = 1,             /**< realizations */
    SF_ENS_MMAX = 2,          /**< <M_max / M_tot> */
    SF_ENS_MMAX_ERR = 3,      /**< standard error of the SF_ENS_MMAX mean */
    SF_ENS_M2ND = 4,          /**< <second largest / M_tot> */
    SF_ENS_M2ND_ERR = 5,      /**< standard error of the SF_ENS_M2ND mean */
    SF_ENS_NFRAG = 6,         /**< <number of fragments> */
    SF_ENS_NFRAG_ERR = 7,     /**< standard error of the SF_ENS_NFRAG mean */
    SF_ENS_NDUST = 8,         /**< <number of dust fragments> */
    SF_ENS_NDUST_ERR = 9,     /**< standard error of the SF_ENS_NDUST mean */
    SF_ENS_MAVG = 10,         /**< <M> averaged over realizations (include_largest) */
    SF_ENS_MAVG_ERR = 11,     /**< standard error of the SF_ENS_MAVG mean */
    SF_ENS_MAVG_ALL = 12,     /**< M2/M1 over all fragments, averaged */
    SF_ENS_MAVG_ALL_ERR = 13, /**< standard error of the SF_ENS_MAVG_ALL mean */
    SF_ENS_DUST_FRAC = 14,    /**< <dust mass / M_tot> */
    SF_ENS_DUST_FRAC_ERR = 15, /**< standard error of the SF_ENS_DUST_FRAC mean */
    SF_ENS_MTOT = 16,         /**< <M_tot> */
    SF_ENS_MTOT_ERR = 17,     /**< standard error of the SF_ENS_MTOT mean */
    SF_ENS_NCOL = 18          /**< number of columns of a row */
};

/** Means and standard errors of the order parameters, one row per control value in
 *  increasing order.
 *  @param[out] buf [cap][SF_ENS_NCOL]; @param[out] n_out rows (always set)
 *  @return SF_OK, SF_EINVAL (NULL), SF_ESTATE (empty ensemble) or SF_ERANGE.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_order_parameters(const sf_ensemble_t *ens,
                                                          double *buf, size_t cap,
                                                          size_t *n_out);

/** Write the order-parameter table (sf_ensemble_copy_order_parameters()) as CSV: a '#'
 *  comment line, the header line
 *  control,n,mmax,mmax_err,m2nd,m2nd_err,n_fragments,n_fragments_err,n_dust,n_dust_err,
 *  mavg,mavg_err,mavg_all,mavg_all_err,dust_frac,dust_frac_err,m_tot,m_tot_err
 *  and one row per control value (17 significant digits). Temporary file then rename: a
 *  failure leaves @p path as it was.
 *  @return SF_OK, SF_EINVAL (NULL), SF_ESTATE (empty ensemble), SF_ENOMEM or SF_EIO.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_write_csv(const sf_ensemble_t *ens, const char *path);

/** Per-fragment quantities (sf_ensemble_copy_values). */
enum sf_ensemble_value {
    SF_ENS_VALUE_MASS = 0,  /**< fragment mass */
    SF_ENS_VALUE_RG = 1,    /**< radius of gyration (initial configuration) */
    SF_ENS_VALUE_SHAPE = 2  /**< shape parameter S */
};

/** Copy one per-fragment quantity pooled over the selected realizations, in increasing
 *  (control, id) order and each realization's fragment order (e.g. to feed
 *  sf_stats_fit_powerlaw() or sf_stats_fit_cutoff()).
 *  @param[in] control     control value, or NaN (all)
 *  @param[in] which       enum sf_ensemble_value
 *  @param[in] exclude_dust 1: leave dust fragments out; 0: keep them
 *  @return SF_OK, SF_EINVAL (bad which or flag), SF_ENOTFOUND (no such control value),
 *          SF_ESTATE (keep_fragments = 0, or a selected realization has no R_g / S),
 *          SF_ERANGE. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_values(const sf_ensemble_t *ens, double control,
                                                int32_t which, uint32_t exclude_dust,
                                                double *buf, size_t cap, size_t *n_out);

/** F(m): log-binned density of fragment masses, number per unit mass per realization
 *  (divided by the number of selected realizations; hist->n_realizations is ignored).
 *  Bins as sf_stats_histogram(); automatic lo/hi span the kept masses of the whole
 *  ensemble, so every control value gets the same bins.
 *  @param[in]  hist  histogram options (NULL = defaults); dust_mass also applies
 *  @param[out] out   [cap][SF_HIST_NCOL] rows; @param[out] n_out bins (always set)
 *  @return as sf_ensemble_copy_values(), and SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_histogram(const sf_ensemble_t *ens, double control,
                                                   const sf_hist_options *hist,
                                                   uint32_t exclude_dust, double *out,
                                                   size_t cap, size_t *n_out);

/** f(S): log-binned density of the shape parameters per realization (fragments with
 *  S = 0 are skipped), as sf_ensemble_copy_histogram(); hist->dust_mass is ignored.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_shape_histogram(const sf_ensemble_t *ens,
                                                         double control,
                                                         const sf_hist_options *hist,
                                                         uint32_t exclude_dust, double *out,
                                                         size_t cap, size_t *n_out);

/** <m> against R_g: mean fragment mass on logarithmic R_g bins (Fig. 3A), rows as
 *  sf_stats_binned_mean() (only non-empty bins; fragments with R_g = 0 skipped).
 *  @param[out] out [cap][SF_BINNED_NCOL] @return as sf_ensemble_copy_values().
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_copy_mass_vs_rg(const sf_ensemble_t *ens, double control,
                                                    const sf_hist_options *hist,
                                                    uint32_t exclude_dust, double *out,
                                                    size_t cap, size_t *n_out);

/** alpha_shape: weighted least squares of ln <m> against ln <R_g> over the R_g bins of
 *  sf_ensemble_copy_mass_vs_rg() whose centres lie in [rg_min, rg_max] (weights: the
 *  bin counts). alpha_shape = fit->slope, error fit->slope_err.
 *  @return as sf_ensemble_copy_values(); SF_EINVAL with fewer than 3 bins in the window.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_fit_alpha_shape(const sf_ensemble_t *ens, double control,
                                                    const sf_hist_options *hist,
                                                    uint32_t exclude_dust, double rg_min,
                                                    double rg_max, sf_ls_fit *fit);

/** beta_shape: least squares on the log-binned f(S) over the bins whose centres lie in
 *  [s_min, s_max], weighted by their counts (sf_stats_fit_powerlaw_ls()).
 *  beta_shape = -fit->slope, error fit->slope_err.
 *  @return as sf_ensemble_fit_alpha_shape(). @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_fit_beta_shape(const sf_ensemble_t *ens, double control,
                                                   const sf_hist_options *hist,
                                                   uint32_t exclude_dust, double s_min,
                                                   double s_max, sf_ls_fit *fit);

/** Options of sf_ensemble_fit_critical(). Fill with SF_ENSEMBLE_CRITICAL_OPTIONS_DEFAULT(). */
typedef struct sf_ensemble_critical_options {
    uint32_t struct_size; /**< set by the defaults function; do not touch */
    int32_t side;         /**< enum sf_critical_side: ABOVE (pressure: x > x_c), BELOW, or
                               BOTH (impact: one x_c, both sides); default ABOVE */
    uint32_t n_bootstrap; /**< bootstrap replicates of each fit; default 200 */
    uint32_t flags;       /**< 0 (reserved) */
    uint64_t seed;        /**< bootstrap seed; default 1 */
    /** lower end of the x_c search bracket; xc_lo = xc_hi = 0: automatic (as
     *  sf_critical_options) */
    double xc_lo, xc_hi;  /**< upper end of the x_c search bracket */
    /** lowest control value used (x_lo <= x <= x_hi); x_lo = x_hi = 0: all; else finite,
     *  x_lo <= x_hi */
    double x_lo, x_hi;    /**< highest control value used */
} sf_ensemble_critical_options;

/** @since 0.1.0 @return SF_OK, SF_EINVAL or SF_EVERSION. */
SF_API SF_NODISCARD int sf_ensemble_critical_options_default(sf_ensemble_critical_options *opts,
                                                             size_t struct_size);
/** Fill the sf_ensemble_critical_options at @p p with defaults:
 *  sf_ensemble_critical_options_default(p, sizeof *p); evaluates to its status code. */
#define SF_ENSEMBLE_CRITICAL_OPTIONS_DEFAULT(p) \
    sf_ensemble_critical_options_default((p), sizeof *(p))

/** Critical point and the paper's exponents. Append-only; the caller sets struct_size.
 *  M_max/M_tot ~ (x - x_c)^-alpha_mmax above x_c and ~ (x_c - x)^beta_mmax below;
 *  <M> ~ |x - x_c|^-gamma_mavg. Errors are bootstrap standard deviations. */
typedef struct sf_critical_exponents {
    uint32_t struct_size;   /**< set by the caller to sizeof(sf_critical_exponents) */
    int32_t side;           /**< as fitted (enum sf_critical_side) */
    uint32_t n_points;      /**< control values in the window (M_max series) */
    uint32_t n_points_mavg; /**< of them with <M> > 0 (the <M> series) */
    uint32_t weighted;      /**< 1: the M_max fit was weighted by the standard errors
                                 (every point had >= 2 realizations and an error > 0;
                                 parametric bootstrap); 0: unweighted, bootstrap by
                                 resampling points. The <M> fit follows the same rule
                                 on its own points. */
    int32_t mavg_status;    /**< SF_OK, or the error code of the <M> fit (then its fields
                                 are 0; the message is in sf_last_error()) */
    uint32_t n_bootstrap;   /**< successful bootstrap replicates of the M_max fit */
    uint32_t flags;         /**< 0 */
    /** x_c from M_max/M_tot */
    double xc, xc_err;                 /**< bootstrap standard deviation of xc */
    /** alpha_mmax: M_max/M_tot ~ (x - x_c)^-alpha_mmax above x_c; 0 if side is BELOW */
    double alpha_mmax, alpha_mmax_err; /**< bootstrap standard deviation of alpha_mmax */
    /** beta_mmax: M_max/M_tot ~ (x_c - x)^beta_mmax below x_c; 0 if side is ABOVE */
    double beta_mmax, beta_mmax_err;   /**< bootstrap standard deviation of beta_mmax */
    double chi2_dof_mmax;              /**< linearity measure at x_c (sf_critical_fit) */
    /** x_c found from <M> alone (0 unless mavg_status is SF_OK) */
    double xc_mavg, xc_mavg_err;       /**< bootstrap standard deviation of xc_mavg */
    /** gamma_mavg: <M> ~ |x - x_c|^-gamma_mavg above x_c (below for side BELOW), x_c
     *  being xc_mavg; 0 unless mavg_status is SF_OK */
    double gamma_mavg, gamma_mavg_err; /**< bootstrap standard deviation of gamma_mavg */
    /** gamma_mavg below x_c, side BOTH only (else 0) */
    double gamma_mavg_below, gamma_mavg_below_err; /**< bootstrap standard deviation of
                                                        gamma_mavg_below */
    double chi2_dof_mavg;              /**< linearity measure of the <M> fit at xc_mavg
                                            (sf_critical_fit); 0 unless mavg_status is
                                            SF_OK */
} sf_critical_exponents;

/** Critical point of the ensemble: sf_stats_fit_critical() on the means of M_max/M_tot
 *  (x_c, alpha_mmax, beta_mmax) and, separately, on the means of <M> (gamma_mavg),
 *  weighted by their standard errors when all are positive.
 *  @param[in] opts options (NULL = defaults)
 *  @return SF_OK, SF_EINVAL (NULL, bad options, too few control values in the window),
 *          SF_ESTATE (empty ensemble) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_fit_critical(const sf_ensemble_t *ens,
                                                 const sf_ensemble_critical_options *opts,
                                                 sf_critical_exponents *fit);

/** Columns of a rescaled-curve row (sf_ensemble_fit_collapse). */
enum sf_collapse_column {
    SF_COLLAPSE_CONTROL = 0, /**< control value of the curve */
    SF_COLLAPSE_M = 1,       /**< bin centre m */
    SF_COLLAPSE_F = 2,       /**< F(m) */
    SF_COLLAPSE_X = 3,       /**< m / <M> */
    SF_COLLAPSE_Y = 4,       /**< F(m) <M>^delta_collapse */
    SF_COLLAPSE_NCOL = 5     /**< number of columns of a row */
};

/** Data collapse: F(m) of every control value in [x_lo, x_hi] (both 0 = all) with
 *  <M> > 0 (sf_ensemble_copy_histogram(), common bins, empty bins left out) and its
 *  mean <M> go to sf_stats_fit_collapse(); delta_collapse = fit->delta.
 *  @param[out] curves [cap][SF_COLLAPSE_NCOL] rescaled curves, or NULL (not wanted;
 *                     *n_out still gives the row count)
 *  @param[out] n_out  rows (always set; may be NULL when curves is NULL)
 *  @return SF_OK, SF_EINVAL (fewer than 2 curves, no overlap), SF_ESTATE, SF_EVERSION or
 *          SF_ERANGE (curves given and cap < *n_out: nothing written, fit included).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_ensemble_fit_collapse(const sf_ensemble_t *ens,
                                                 const sf_hist_options *hist,
                                                 uint32_t exclude_dust, double x_lo,
                                                 double x_hi, sf_collapse_fit *fit,
                                                 double *curves, size_t cap, size_t *n_out);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_ENSEMBLE_H */
