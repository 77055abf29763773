/**
 * @file shellfrag/sf_stats.h
 * @brief Statistics of fragments: order parameters per realization and per control
 *        value, log-binned mass distributions F(m), binned means (<m> against R_g),
 *        and fits: least squares on log-binned densities, maximum-likelihood power laws
 *        (Clauset, Shalizi, Newman 2009), power law with exponential cut-off, critical
 *        point and exponents, data collapse (physics notes sections 6 and 8.6).
 *
 * Thread safety: every function here is pure: it reads its inputs, writes only its
 * outputs and keeps nothing, so any number of threads may call them at once. Errors go
 * to sf_last_error(). Random numbers (bootstrap) are counter-based from a seed: the
 * same seed gives bitwise-identical results on any thread count.
 *
 * Exponent names (the paper reuses alpha, beta, delta): tau (F(m) ~ m^-tau),
 * alpha_shape (<m> ~ R_g^alpha_shape), beta_shape (f(S) ~ S^-beta_shape),
 * alpha_mmax (M_max/M_tot ~ (x - x_c)^-alpha_mmax above x_c),
 * beta_mmax (M_max/M_tot ~ (x_c - x)^beta_mmax below x_c),
 * gamma_mavg (<M> ~ |x - x_c|^-gamma_mavg), delta_collapse (F(m) <M>^delta_collapse
 * against m/<M> collapses).
 *
 * Every array is plain C (row-major when two-dimensional) and is read during the call
 * only. Copy-out outputs follow one rule: *n_out is always set; if cap < *n_out the call
 * returns SF_ERANGE and copies nothing, so callers query with (NULL, 0) first.
 */
#ifndef SHELLFRAG_SF_STATS_H
#define SHELLFRAG_SF_STATS_H
#include "sf_common.h"
#include "sf_frags.h"
#ifdef __cplusplus
extern "C" {
#endif

/* ---- one realization from plain masses -------------------------------------------- */

/** Order parameters of one realization from its fragment masses (any order; masses
 *  finite and >= 0, total > 0). Fills the sf_frags_summary fields n_fragments, n_dust
 *  (fragments with mass <= @p dust_mass), n_nodes (= n), mass_total, mmax_frac,
 *  m2nd_frac, mavg (M2/M1 without the largest unless @p include_largest),
 *  mavg_with_largest, dust_mass_frac; the others are 0. The caller sets s->struct_size.
 *  @return SF_OK, SF_EINVAL (NULL, n == 0, NaN or negative mass) or SF_EVERSION.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_mass_summary(const double *masses, size_t n,
                                              uint32_t include_largest, double dust_mass,
                                              sf_frags_summary *s);

/** Means and standard errors per control value. Rows with equal @p control values form
 *  one group; groups come out in increasing control value.
 *  @param[in]  control [n] control values (E0, P0, p, ...), finite
 *  @param[in]  values  [n][n_q] one row of quantities per realization (NaN = missing,
 *                      skipped for that quantity)
 *  @param[out] out     [groups][2 + 3 n_q]: control, realizations, then per quantity:
 *                      mean, standard error of the mean (0 with one value), count
 *  @param[out] n_out   number of groups (always set)
 *  @return SF_OK, SF_EINVAL, SF_ERANGE or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_group_means(const double *control, const double *values,
                                             size_t n, size_t n_q, double *out, size_t cap,
                                             size_t *n_out);

/* ---- histograms and binned means ---------------------------------------------------- */

/** Options of log-binned histograms. Fill with SF_HIST_OPTIONS_DEFAULT(); append-only. */
typedef struct sf_hist_options {
    uint32_t struct_size; /**< set by sf_hist_options_default(); do not touch */
    uint32_t flags;       /**< 0 (reserved) */
    double lo;            /**< lower edge of the first bin, > 0; <= 0 = smallest value
                               kept (default 0) */
    double hi;            /**< upper limit, > lo; <= 0 = just above the largest value
                               (default 0) */
    double base;          /**< ratio of consecutive edges, > 1; default 2^(1/4) */
    double dust_mass;     /**< values <= dust_mass are left out (dust exclusion);
                               default 0 (keep all positive values) */
    double n_realizations; /**< densities are divided by this, > 0; default 1 */
} sf_hist_options;

/** @since 0.1.0 @return SF_OK, SF_EINVAL or SF_EVERSION. */
SF_API SF_NODISCARD int sf_hist_options_default(sf_hist_options *opts, size_t struct_size);
/** Fill the sf_hist_options at @p p with defaults: sf_hist_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_HIST_OPTIONS_DEFAULT(p) sf_hist_options_default((p), sizeof *(p))

/** Columns of a histogram row (sf_stats_histogram). */
enum sf_hist_column {
    SF_HIST_LO = 0,      /**< lower bin edge */
    SF_HIST_HI = 1,      /**< upper bin edge */
    SF_HIST_CENTER = 2,  /**< geometric centre */
    SF_HIST_COUNT = 3,   /**< values in the bin (all realizations) */
    SF_HIST_DENSITY = 4, /**< count / (width * n_realizations): F(m) */
    SF_HIST_ERR = 5,     /**< Poisson error of the density, sqrt(count) / (width n_r) */
    SF_HIST_NCOL = 6     /**< number of columns of a row */
};

/** Log-binned density of positive values (F(m) of fragment masses, f(S) of shapes):
 *  number per unit value per realization. Non-positive values and dust are skipped.
 *  @param[in]  x     [n] values (finite)
 *  @param[in]  opts  options (NULL = defaults)
 *  @param[out] out   [bins][SF_HIST_NCOL] rows, see enum sf_hist_column
 *  @param[out] n_out number of bins (always set)
 *  @return SF_OK, SF_EINVAL (NULL, NaN, nothing left to bin), SF_EVERSION, SF_ERANGE or
 *          SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_histogram(const double *x, size_t n,
                                           const sf_hist_options *opts, double *out,
                                           size_t cap, size_t *n_out);

/** Columns of a binned-mean row (sf_stats_binned_mean). */
enum sf_binned_column {
    SF_BINNED_CENTER = 0, /**< geometric centre of the x bin */
    SF_BINNED_COUNT = 1,  /**< points in the bin */
    SF_BINNED_XMEAN = 2,  /**< mean x in the bin */
    SF_BINNED_MEAN = 3,   /**< mean y in the bin */
    SF_BINNED_ERR = 4,    /**< standard error of the mean y (0 with one point) */
    SF_BINNED_NCOL = 5    /**< number of columns of a row */
};

/** Mean of y on logarithmic bins of x (e.g. <m> against R_g, Fig. 3A). Only non-empty
 *  bins are returned. Uses lo, hi, base of @p opts (dust_mass and n_realizations are
 *  ignored; points with x <= 0 are skipped).
 *  @param[out] out [bins][SF_BINNED_NCOL] rows @return as sf_stats_histogram().
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_binned_mean(const double *x, const double *y, size_t n,
                                             const sf_hist_options *opts, double *out,
                                             size_t cap, size_t *n_out);

/* ---- least-squares fits ------------------------------------------------------------- */

/** Result of a least-squares line fit in log-log. Append-only; caller sets struct_size. */
typedef struct sf_ls_fit {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_ls_fit) */
    uint32_t n_used;      /**< points (bins) used */
    double slope;         /**< d ln y / d ln x (tau = -slope for a density) */
    double slope_err;     /**< standard error of the slope from the residual scatter */
    double intercept;     /**< ln y at ln x = 0 */
    double r2;            /**< coefficient of determination */
} sf_ls_fit;

/** Weighted least squares of ln y against ln x over the points with xmin <= x <= xmax
 *  and x, y > 0 (e.g. alpha_shape = slope of ln <m> against ln R_g).
 *  @param[in] w [n] weights or NULL (unit) @return SF_OK, SF_EINVAL (fewer than 3
 *  usable points, NULL) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_loglog(const double *x, const double *y, const double *w,
                                            size_t n, double xmin, double xmax, sf_ls_fit *fit);

/** tau by least squares on the log-binned density of @p x (the same helper as the
 *  break-up model and the image module): fits ln F against ln m over the bins whose
 *  centres are in [xmin, xmax], weighted by the bin counts. fit->slope = -tau.
 *  @return SF_OK, SF_EINVAL (fewer than 3 non-empty bins), SF_EVERSION or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_powerlaw_ls(const double *x, size_t n,
                                                 const sf_hist_options *hist, double xmin,
                                                 double xmax, sf_ls_fit *fit);

/* ---- maximum-likelihood power law (Clauset, Shalizi, Newman 2009) -------------------- */

/** Options of sf_stats_fit_powerlaw(). Fill with SF_POWERLAW_OPTIONS_DEFAULT(). */
typedef struct sf_powerlaw_options {
    uint32_t struct_size;   /**< set by sf_powerlaw_options_default(); do not touch */
    uint32_t discrete;      /**< 1: integer data, p(x) = x^-tau / zeta(tau, xmin);
                                 default 0 (continuous) */
    uint32_t n_bootstrap;   /**< synthetic data sets for the p-value; default 0 (none) */
    uint32_t max_candidates; /**< x_min candidates whose KS distance is computed: all
                                  distinct values if there are at most this many, else a
                                  coarse pass over max_candidates/2 quantile-spaced values
                                  and a fine pass around the best; 0 = all (exact CSN,
                                  O(n^2)); default 100 */
    uint64_t seed;          /**< bootstrap seed; default 1 */
    double xmin;            /**< > 0: fixed x_min; <= 0: chosen by the KS distance
                                 (default 0) */
    uint32_t min_tail;      /**< smallest tail considered for x_min, >= 2; default 50 */
    uint32_t flags;         /**< 0 (reserved) */
} sf_powerlaw_options;

/** @since 0.1.0 @return SF_OK, SF_EINVAL or SF_EVERSION. */
SF_API SF_NODISCARD int sf_powerlaw_options_default(sf_powerlaw_options *opts,
                                                    size_t struct_size);
/** Fill the sf_powerlaw_options at @p p with defaults: sf_powerlaw_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_POWERLAW_OPTIONS_DEFAULT(p) sf_powerlaw_options_default((p), sizeof *(p))

/** Result of a power-law fit. Append-only; the caller sets struct_size. */
typedef struct sf_powerlaw_fit {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_powerlaw_fit) */
    uint32_t discrete;    /**< as fitted */
    uint64_t n;           /**< values used (all positive values) */
    uint64_t n_tail;      /**< values >= xmin */
    uint64_t n_bootstrap; /**< synthetic sets fitted */
    double tau;           /**< exponent, p(x) ~ x^-tau for x >= xmin */
    double tau_err;       /**< standard error: (tau-1)/sqrt(n_tail) (continuous), from
                               the Fisher information (discrete) */
    double xmin;          /**< lower bound of the power-law range */
    double ks;            /**< Kolmogorov-Smirnov distance of the tail to the fit */
    double p_value;       /**< fraction of synthetic sets with a larger KS distance;
                               -1 without bootstrap */
    double loglik;        /**< log-likelihood of the tail */
} sf_powerlaw_fit;

/** Maximum-likelihood power law with x_min by the KS distance and an optional bootstrap
 *  p-value (semi-parametric: below x_min the data are resampled, above it drawn from
 *  the fit; discrete tails use the rounding approximation of CSN appendix D).
 *  Cost: one sort plus O(n) per x_min candidate (see max_candidates).
 *  @param[in] x [n] values, finite; non-positive values are skipped; discrete data must
 *               be integers >= 1
 *  @return SF_OK, SF_EINVAL (NULL, NaN, non-integer discrete value, fewer than min_tail
 *          values >= x_min), SF_EVERSION or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_powerlaw(const double *x, size_t n,
                                              const sf_powerlaw_options *opts,
                                              sf_powerlaw_fit *fit);

/** Result of a power law with exponential cut-off, p(m) ~ m^-tau exp(-m/m_star).
 *  Append-only; the caller sets struct_size. */
typedef struct sf_cutoff_fit {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_cutoff_fit) */
    uint32_t n_used;      /**< values (MLE) or bins (least squares) used */
    /** exponent tau */
    double tau, tau_err;       /**< standard error of tau */
    /** cut-off mass m_star (same unit as the data) */
    double m_star, m_star_err; /**< standard error of m_star */
    double amplitude;     /**< A of F(m) = A m^-tau exp(-m/m_star) (least squares), or
                               the normalisation of p(m) over m >= xmin (MLE) */
    double loglik;        /**< log-likelihood (MLE); residual sum of squares (LS) */
} sf_cutoff_fit;

/** Maximum-likelihood power law with exponential cut-off over the values >= xmin
 *  (continuous; the normalisation integral is computed numerically). Errors from the
 *  inverse of the observed information (numerical Hessian).
 *  @param[in] xmin lower bound, > 0 @return SF_OK, SF_EINVAL (fewer than 10 values,
 *  NaN, xmin <= 0, no maximum found) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_cutoff(const double *x, size_t n, double xmin,
                                            sf_cutoff_fit *fit);

/** Maximum-likelihood power law with exponential cut-off for integer data (fragment
 *  sizes in nodes or pixels): p(k) = k^-tau exp(-k/m_star) / Z for integers k >= xmin,
 *  Z = sum_{k >= xmin} k^-tau exp(-k/m_star) (200 terms summed directly, the rest by
 *  Euler-Maclaurin). Values below xmin are skipped; errors and amplitude (= 1/Z) as
 *  sf_stats_fit_cutoff().
 *  @param[in] xmin lower bound, an integer >= 1
 *  @return SF_OK, SF_EINVAL (fewer than 10 values, NaN, non-integer value >= xmin or
 *  xmin, no maximum found) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_cutoff_discrete(const double *x, size_t n, double xmin,
                                                     sf_cutoff_fit *fit);

/** Least squares of ln F = ln A - tau ln m - m/m_star on the log-binned density of
 *  @p x (bins with centres in [xmin, xmax], weighted by their counts).
 *  @return SF_OK, SF_EINVAL (fewer than 4 non-empty bins, no cut-off: fitted
 *  1/m_star <= 0), SF_EVERSION or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_cutoff_ls(const double *x, size_t n,
                                               const sf_hist_options *hist, double xmin,
                                               double xmax, sf_cutoff_fit *fit);

/* ---- critical point ------------------------------------------------------------------ */

/** Sides of a critical-point fit (sf_critical_options.side). */
enum sf_critical_side {
    SF_CRITICAL_ABOVE = 1,  /**< points with x > x_c (x_c below every x) */
    SF_CRITICAL_BELOW = -1, /**< points with x < x_c (x_c above every x) */
    SF_CRITICAL_BOTH = 0    /**< joint: one x_c, a line on each side */
};

/** Options of sf_stats_fit_critical(). Fill with SF_CRITICAL_OPTIONS_DEFAULT(). */
typedef struct sf_critical_options {
    uint32_t struct_size; /**< set by sf_critical_options_default(); do not touch */
    int32_t side;         /**< enum sf_critical_side; default SF_CRITICAL_ABOVE */
    uint32_t n_bootstrap; /**< bootstrap replicates for the errors; default 200 */
    uint32_t flags;       /**< 0 (reserved) */
    uint64_t seed;        /**< bootstrap seed; default 1 */
    /** lower end of the search bracket for x_c; xc_lo = xc_hi = 0: automatic (ABOVE:
     *  [min x - span, min x); BELOW: (max x, max x + span]; BOTH: [min x, max x];
     *  span = max x - min x) */
    double xc_lo, xc_hi;  /**< upper end of the search bracket for x_c */
} sf_critical_options;

/** @since 0.1.0 @return SF_OK, SF_EINVAL or SF_EVERSION. */
SF_API SF_NODISCARD int sf_critical_options_default(sf_critical_options *opts,
                                                    size_t struct_size);
/** Fill the sf_critical_options at @p p with defaults: sf_critical_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_CRITICAL_OPTIONS_DEFAULT(p) sf_critical_options_default((p), sizeof *(p))

/** Result of a critical-point fit: y ~ |x - x_c|^(-exponent) on each side.
 *  alpha_mmax = exponent_above (M_max above x_c), beta_mmax = -exponent_below (M_max
 *  below x_c), gamma_mavg = exponent_above or exponent_below (<M>). Append-only; the
 *  caller sets struct_size. */
typedef struct sf_critical_fit {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_critical_fit) */
    uint32_t n_above;     /**< points used above x_c */
    uint32_t n_below;     /**< points used below x_c */
    uint32_t n_bootstrap; /**< successful bootstrap replicates */
    /** critical point x_c */
    double xc, xc_err;    /**< bootstrap standard deviation of xc */
    /** exponent of y ~ (x - x_c)^(-exponent_above) above x_c; 0 if no side above */
    double exponent_above, exponent_above_err; /**< bootstrap standard deviation of
                                                    exponent_above (0 if no side above) */
    /** exponent of y ~ (x_c - x)^(-exponent_below) below x_c; 0 if no side below */
    double exponent_below, exponent_below_err; /**< bootstrap standard deviation of
                                                    exponent_below (0 if no side below) */
    double chi2_dof;      /**< linearity measure minimised: weighted residual sum of
                               squares of the line(s) in log-log per degree of freedom */
} sf_critical_fit;

/** Find x_c that makes ln y against ln|x - x_c| most linear (the paper's method): the
 *  weighted residual sum of squares of a straight line (one per side for BOTH) is
 *  minimised over x_c by a grid scan of the bracket and a golden-section refinement.
 *  Errors: parametric bootstrap (y + sigma N(0,1)) when @p sigma is given, else
 *  resampling of points.
 *  @param[in] x, y [n] series (y > 0); @param[in] sigma [n] errors of y (> 0) or NULL
 *  @return SF_OK, SF_EINVAL (NULL, NaN, y <= 0, fewer than 3 points on a side, bad
 *          bracket) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_critical(const double *x, const double *y,
                                              const double *sigma, size_t n,
                                              const sf_critical_options *opts,
                                              sf_critical_fit *fit);

/* ---- data collapse ------------------------------------------------------------------- */

/** Result of a data collapse. Append-only; the caller sets struct_size. */
typedef struct sf_collapse_fit {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_collapse_fit) */
    uint32_t n_pairs;     /**< interpolated point pairs in the quality measure */
    double delta;         /**< delta_collapse */
    double delta_err;     /**< standard error from the least-squares curvature */
    double quality;       /**< mean squared vertical spread at the minimum */
} sf_collapse_fit;

/** Find delta_collapse that best collapses F(m) <M>^delta against m/<M>.
 *  Quality measure: for every ordered pair of curves (i, j) and every point of curve i
 *  whose m/<M> lies inside the range of curve j, the squared difference in
 *  ln(F <M>^delta) between the point and curve j linearly interpolated in
 *  ln(m/<M>); quality = mean of these squares. It is quadratic in delta, so the
 *  minimum is exact.
 *  @param[in]  m, F     concatenated curves, [offsets[n_curves]] values (> 0; points
 *                       with F <= 0 are skipped); m increasing within each curve
 *  @param[in]  offsets  [n_curves + 1] start of each curve, offsets[0] = 0
 *  @param[in]  mavg     [n_curves] <M> of each curve, > 0
 *  @param[out] scaled   [offsets[n_curves]][2] rescaled curves (m/<M>, F <M>^delta;
 *                       0, 0 for skipped points), or NULL
 *  @return SF_OK, SF_EINVAL (fewer than 2 curves, NaN, no overlap, equal <M>) or
 *          SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_fit_collapse(const double *m, const double *F,
                                              const size_t *offsets, size_t n_curves,
                                              const double *mavg, sf_collapse_fit *fit,
                                              double *scaled);

/* ---- CSV ------------------------------------------------------------------------------ */

/** Write a table as CSV: a '#' comment line (@p comment, may be NULL), a header line
 *  (@p columns, comma-separated names; their number must be @p n_cols), then @p n_rows
 *  rows of @p data [n_rows][n_cols] with 17 significant digits. For histograms, series
 *  and fits (a fit is a one-row table). Temporary file then rename: a failure leaves
 *  @p path as it was.
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_stats_write_csv(const char *path, const char *comment,
                                           const char *columns, const double *data,
                                           size_t n_rows, size_t n_cols);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_STATS_H */
