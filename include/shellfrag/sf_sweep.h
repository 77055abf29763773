/**
 * @file shellfrag/sf_sweep.h
 * @brief Ensemble sweeps: a control parameter (impact velocity v0 or pressure P0) times
 *        R realizations, one small result file per realization, resumable, aggregated
 *        into an sf_ensemble_t with the critical-point and collapse fits (Figs. 7 and 8).
 *
 * Thread safety: an sf_sweep_t and an sf_sweep_result_t are immutable after creation;
 * every function taking them const may run in any number of threads (or processes) at
 * once. sf_sweep_run_job() creates its own mesh and simulation, so distinct jobs may run
 * concurrently. Errors: details go to sf_last_error() only.
 *
 * Jobs: job j of a sweep with K values and R realizations is value index k = j mod K and
 * realization r = j / K, so the first K jobs give one realization of every value. Its
 * seed is sf_sweep_seed(base_seed, k, r); the same seed is used for the mesh (random
 * points) and for the simulation (threshold disorder), so
 * `sf-impact --nodes N --seed <seed> --v0 <value>` with the same model options
 * reproduces it.
 *
 * Configuration hash: sf_sweep_hash() covers every field of the simulation options except
 * threads (results do not depend on it), seed (per realization) and the swept field (v0
 * for impact, p0 for pressure), plus the load type, the number of nodes, the mesh radius
 * and the base seed. It does not cover the value list or R, so a sweep may be extended
 * with more realizations in the same directory. Each result file also carries a job key
 * hash over (configuration hash, value, value index, realization, seed).
 *
 * Result file format (version 1, little-endian, every field fixed size):
 * magic "SFSWEEP\0" (8 bytes), u32 version = 1, u32 header bytes = 120, u64
 * configuration hash, u64 job key, i32 load, u32 nodes, u32 value index, u32
 * realization, u64 seed, f64 value, f64 control, u64 steps, u64 broken springs, f64
 * simulated time, f64 wall seconds, u32 fragments n, u32 library version, u64 payload
 * bytes = 28 n; then n f64 masses, n u32 node counts, n f64 R_g (initial configuration),
 * n f64 shape parameters S; then a u64 checksum (FNV-1a over every byte before it).
 * Files are written to a temporary name beside the target and renamed, so a file that
 * exists is complete; truncated, corrupted, unknown-version and foreign files are
 * detected on reading.
 *
 * Control values of the ensemble: impact E0 = M v0^2 / 2 with the nominal shell mass
 * M = 4 pi R^2 rho h (R the mesh radius), pressure P0 = p0.
 */
#ifndef SHELLFRAG_SF_SWEEP_H
#define SHELLFRAG_SF_SWEEP_H
#include "sf_common.h"
#include "sf_ensemble.h"
#include "sf_sim.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Opaque sweep definition. Create with sf_sweep_create(), free with sf_sweep_free(). */
typedef struct sf_sweep sf_sweep_t;
/** Opaque result of one realization. Create with sf_sweep_result_create(),
 *  sf_sweep_result_load() or sf_sweep_run_job(); free with sf_sweep_result_free(). */
typedef struct sf_sweep_result sf_sweep_result_t;

/** Load type (sf_sweep_options.load). */
enum sf_sweep_load {
    SF_SWEEP_IMPACT = 0,  /**< values are radial impact velocities v0 (control E0) */
    SF_SWEEP_PRESSURE = 1 /**< values are internal pressures p0 (control P0) */
};

/** Sweep options. Fill with SF_SWEEP_OPTIONS_DEFAULT(); append-only. */
typedef struct sf_sweep_options {
    uint32_t struct_size;    /**< set by sf_sweep_options_default(); do not touch */
    int32_t load;            /**< enum sf_sweep_load; default IMPACT */
    uint32_t n_nodes;        /**< mesh points per realization, >= 4; default 2000 */
    uint32_t n_realizations; /**< R >= 1; default 10 */
    uint64_t base_seed;      /**< base of the seed derivation; default 1 */
    double radius;           /**< mesh radius R, finite > 0; default 1 */
    uint32_t dust_max_nodes; /**< analysis only (not hashed): dust = fragments with at
                                  most this many nodes, >= 1; default 1 */
    uint32_t n_bootstrap;    /**< analysis only: bootstrap replicates of the critical
                                  fit, >= 1; default 200 */
    double hist_base;        /**< analysis only: ratio of consecutive F(m) bin edges,
                                  > 1; default 2 */
    int32_t placement;       /**< mesh point placement, enum sf_placement (sf_mesh.h);
                                  default SF_PLACEMENT_MINDIST (as sf_mesh_options) */
    uint32_t mesh_flags;     /**< 0 (reserved) */
    double min_dist_frac;    /**< MINDIST minimum distance / mean spacing, in (0, 0.8];
                                  default 0.3 (as sf_mesh_options) */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_sweep_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_options_default(sf_sweep_options *opts, size_t struct_size);
/** Fill the sf_sweep_options at @p p with defaults: sf_sweep_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_SWEEP_OPTIONS_DEFAULT(p) sf_sweep_options_default((p), sizeof *(p))

/** Seed of realization @p r of value index @p k: a chain of splitmix64 finalisers,
 *  mix(mix(base) ^ mix(r * 2^32 + k)). For a fixed base it is injective in (k, r), so
 *  the seeds of one sweep are all distinct; never 0. Pure function. @since 0.1.0 */
SF_API uint64_t sf_sweep_seed(uint64_t base_seed, uint32_t k, uint32_t r);

/** Parse a value list: "A:B:K" (K values evenly spaced from A to B, both included),
 *  "A:B:K:log" (K values in geometric progression, A, B > 0) or "v1,v2,...".
 *  @param[out] buf [cap] values; @param[out] n_out number of values (always set; 0 on
 *  a syntax error) @return SF_OK, SF_EINVAL (NULL, syntax error, K < 1, non-finite) or
 *  SF_ERANGE (cap < *n_out: nothing written). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_parse_values(const char *spec, double *buf, size_t cap,
                                              size_t *n_out);

/** Define a sweep.
 *  @param[out] out    new handle on success, NULL on failure; free with sf_sweep_free()
 *  @param[in]  opts   sweep options (NULL = defaults); copied
 *  @param[in]  sim    model options of every realization (NULL = defaults); copied. seed
 *                     and the swept field (v0 or p0) are set per job; threads is only
 *                     the default of sf_sweep_run_job()
 *  @param[in]  values [n_values] swept values (v0 or p0), finite, >= 0, distinct; copied
 *  @return SF_OK, SF_EINVAL (NULL values, n_values = 0, NaN, negative or repeated value,
 *          bad option: the message names it and its range), SF_EVERSION or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_create(sf_sweep_t **out, const sf_sweep_options *opts,
                                        const sf_sim_options *sim, const double *values,
                                        size_t n_values);

/** Free a sweep; NULL is a no-op. @since 0.1.0 */
SF_API void sf_sweep_free(sf_sweep_t *sw);

/** Configuration hash (see the file comment); 0 for NULL. @since 0.1.0 */
SF_API uint64_t sf_sweep_hash(const sf_sweep_t *sw);
/** Number of jobs K * R; 0 for NULL. @since 0.1.0 */
SF_API size_t sf_sweep_n_jobs(const sf_sweep_t *sw);
/** Number of values K; 0 for NULL. @since 0.1.0 */
SF_API size_t sf_sweep_n_values(const sf_sweep_t *sw);
/** Swept value k (v0 or p0); NaN if out of range or NULL. @since 0.1.0 */
SF_API double sf_sweep_value(const sf_sweep_t *sw, size_t k);
/** Ensemble control of value k (E0 or P0, see the file comment); NaN if out of range.
 *  @since 0.1.0 */
SF_API double sf_sweep_control(const sf_sweep_t *sw, size_t k);

/** Value index and realization of job @p job.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_ERANGE (job >= sf_sweep_n_jobs()). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_job(const sf_sweep_t *sw, size_t job, uint32_t *k,
                                     uint32_t *r);

/** File name (no directory) of the result of (k, r): "res_v<k>_r<r>.sfr" with k and r
 *  written with at least four digits, e.g. "res_v0003_r0012.sfr".
 *  @param[out] buf [cap] bytes, NUL-terminated; @param[out] n_out length without the NUL
 *  (always set) @return SF_OK, SF_EINVAL (NULL n_out) or SF_ERANGE (cap <= *n_out:
 *  nothing written). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_name(uint32_t k, uint32_t r, char *buf, size_t cap,
                                             size_t *n_out);

/** Header of a result (sf_sweep_result_info). Append-only; the caller sets struct_size. */
typedef struct sf_sweep_record {
    uint32_t struct_size;  /**< set by the caller to sizeof(sf_sweep_record) */
    int32_t load;          /**< enum sf_sweep_load */
    uint32_t n_nodes;      /**< mesh points */
    uint32_t value_index;  /**< k */
    uint32_t realization;  /**< r */
    uint32_t n_fragments;  /**< fragments (dust included) */
    uint64_t seed;         /**< sf_sweep_seed(base, k, r) */
    uint64_t config_hash;  /**< sf_sweep_hash() of the sweep that produced it */
    uint64_t job_key;      /**< hash of (config_hash, value, k, r, seed) */
    uint64_t steps;        /**< integration steps (0 if not from a simulation) */
    uint64_t n_broken;     /**< broken springs */
    double value;          /**< v0 or p0 */
    double control;        /**< E0 or P0 */
    double sim_time;       /**< simulated time at the end */
    double wall_seconds;   /**< wall-clock time of the job (informative only) */
    uint32_t lib_version;  /**< sf_version_number() of the writer */
    uint32_t flags;        /**< 0 */
} sf_sweep_record;

/** Result of realization (k, r) from a fragment set (tests, other drivers): masses, node
 *  counts, R_g in the initial configuration and shape parameters of @p fr are copied.
 *  @param[in] sim the simulation that produced @p fr (steps, time and broken springs are
 *                 recorded), or NULL (recorded as 0)
 *  @param[in] wall_seconds informative run time, finite >= 0
 *  @return SF_OK, SF_EINVAL (NULL, k or r out of range) or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_create(sf_sweep_result_t **out, const sf_sweep_t *sw,
                                               uint32_t k, uint32_t r, const sf_frags_t *fr,
                                               const sf_sim_t *sim, double wall_seconds);

/** Free a result; NULL is a no-op. @since 0.1.0 */
SF_API void sf_sweep_result_free(sf_sweep_result_t *res);

/** Copy the header of @p res. @return SF_OK, SF_EINVAL or SF_EVERSION (struct_size).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_info(const sf_sweep_result_t *res, sf_sweep_record *rec);

/** Borrowed per-fragment arrays of @p res ([n] each, n = fragments, in the fragment
 *  order of sf_frags: decreasing mass); valid until sf_sweep_result_free(). NULL for a
 *  NULL result. This one: the fragment masses (sf_frags_masses()).
 *  @param[out] n_out number of fragments (0 for a NULL result), or NULL (not wanted)
 *  @since 0.1.0 */
SF_API const double *sf_sweep_result_masses(const sf_sweep_result_t *res, size_t *n_out);
/** Borrowed node counts per fragment (sf_frags_node_counts()); array, order, lifetime
 *  and @p n_out as sf_sweep_result_masses(). @since 0.1.0 */
SF_API const uint32_t *sf_sweep_result_node_counts(const sf_sweep_result_t *res, size_t *n_out);
/** Borrowed radii of gyration per fragment in the initial configuration
 *  (sf_frags_rg_initial()); array, order, lifetime and @p n_out as
 *  sf_sweep_result_masses(). @since 0.1.0 */
SF_API const double *sf_sweep_result_rg(const sf_sweep_result_t *res, size_t *n_out);
/** Borrowed shape parameters S per fragment (sf_frags_shape()); array, order, lifetime
 *  and @p n_out as sf_sweep_result_masses(). @since 0.1.0 */
SF_API const double *sf_sweep_result_shape(const sf_sweep_result_t *res, size_t *n_out);

/** Write @p res to @p path (format in the file comment), atomically: a temporary file
 *  beside it, flushed to disk, then renamed over @p path. On failure @p path is unchanged.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_save(const sf_sweep_result_t *res, const char *path);

/** Read a result file and check its integrity (not whether it belongs to a sweep: see
 *  sf_sweep_result_match()).
 *  @param[out] out new handle on success, NULL on failure
 *  @return SF_OK, SF_EINVAL (NULL), SF_ENOTFOUND (no such file), SF_EIO (unreadable),
 *          SF_EFORMAT (bad magic, unknown version, truncated, trailing bytes, checksum
 *          mismatch, inconsistent content) or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_load(sf_sweep_result_t **out, const char *path);
/** As sf_sweep_result_load() from the bytes of a file. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_load_buffer(sf_sweep_result_t **out, const void *data,
                                                    size_t size);

/** Status of a result file of a sweep (sf_sweep_result_match, sf_sweep_scan). */
enum sf_sweep_file_status {
    SF_SWEEP_FILE_OK = 0,      /**< present, intact, belongs to this job of this sweep */
    SF_SWEEP_FILE_MISSING = 1, /**< no file: the job is still to be done */
    SF_SWEEP_FILE_CORRUPT = 2, /**< unreadable, truncated or corrupted */
    SF_SWEEP_FILE_FOREIGN = 3  /**< intact but from another configuration, or another
                                    job (different value list, seed or indices) */
};

/** Whether @p res is the result of job (k, r) of @p sw: SF_SWEEP_FILE_OK or
 *  SF_SWEEP_FILE_FOREIGN (also for NULL arguments or k, r out of range). @since 0.1.0 */
SF_API int32_t sf_sweep_result_match(const sf_sweep_t *sw, const sf_sweep_result_t *res,
                                     uint32_t k, uint32_t r);

/** Add @p res to @p ens as realization r at control sf_sweep_control(sw, k) (masses,
 *  node counts, R_g and S). @p ens must not contain that key yet.
 *  @return as sf_ensemble_add_arrays(); SF_EINVAL also when @p res is not job (k, r) of
 *          @p sw. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_result_add(const sf_sweep_t *sw, const sf_sweep_result_t *res,
                                            sf_ensemble_t *ens);

/** Called by sf_sweep_scan() for every corrupt or foreign file: its path, its
 *  enum sf_sweep_file_status, and a one-line reason. Must not call the library. */
typedef void (*sf_sweep_report_fn)(const char *path, int32_t file_status, const char *reason,
                                   void *user);

/** Counts of a scan. Append-only; the caller sets struct_size. */
typedef struct sf_sweep_counts {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_sweep_counts) */
    uint32_t flags;       /**< 0 */
    uint64_t jobs;        /**< K * R */
    uint64_t ok;          /**< finished jobs with a good file */
    uint64_t missing;     /**< jobs without a file */
    uint64_t corrupt;     /**< corrupt files */
    uint64_t foreign;     /**< foreign files */
    uint64_t added;       /**< realizations added to the ensemble by this scan */
    double wall_seconds;  /**< sum of the jobs' recorded wall times (informative) */
} sf_sweep_counts;

/** Read the result file of every job of @p sw in directory @p dir (by name, see
 *  sf_sweep_result_name(); other files are ignored).
 *  @param[in,out] ens    if not NULL, every good result not yet in it is added (its
 *                        options are the caller's; see sf_sweep_ensemble_create())
 *  @param[out] status    [cap] per-job enum sf_sweep_file_status, or NULL
 *  @param[in]  cap       capacity of @p status (>= sf_sweep_n_jobs() when given)
 *  @param[in]  report    called for each corrupt or foreign file, or NULL
 *  @param[out] counts    totals, or NULL
 *  @return SF_OK (whatever the files' states), SF_EINVAL (NULL sw or dir), SF_ERANGE
 *          (status given with cap < jobs: nothing read), SF_EVERSION (counts),
 *          SF_ENOMEM, or the error of adding to @p ens (the ensemble keeps what was added
 *          before). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_scan(const sf_sweep_t *sw, const char *dir, sf_ensemble_t *ens,
                                      int32_t *status, size_t cap, sf_sweep_report_fn report,
                                      void *user, sf_sweep_counts *counts);

/** Create an empty ensemble with the sweep's analysis options (dust_max_nodes, fragments
 *  kept). @param[out] out NULL on failure; free with sf_ensemble_free().
 *  @return as sf_ensemble_create(). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_ensemble_create(const sf_sweep_t *sw, sf_ensemble_t **out);

/** Run job (k, r): mesh of n_nodes points and simulation with the job's seed and value,
 *  sf_sim_run(), fragments (node masses of the simulation, fracture weights h w_e, as
 *  sf-impact computes them), and (if @p dir is not NULL) the result file dir/name
 *  written atomically.
 *  @param[in]  threads  OpenMP threads of the simulation (0 = the sweep's sim.threads)
 *  @param[in]  progress called every @p every steps from sf_sim_run() (e.g. to serve
 *                       other processes), or NULL; a non-zero return cancels the job
 *  @param[out] out      the result, or NULL (not wanted); NULL on failure
 *  @return SF_OK, SF_EINVAL, SF_ENOMEM, SF_EHULL, SF_EUNSTABLE, SF_ECANCELED (no file
 *          written) or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_run_job(const sf_sweep_t *sw, uint32_t k, uint32_t r,
                                         const char *dir, uint32_t threads,
                                         sf_progress_fn progress, uint64_t every, void *user,
                                         sf_sweep_result_t **out);

/** Summary of a sweep's ensemble (sf_sweep_analyse). Append-only; the caller sets
 *  struct_size. Fields of a failed fit are NaN. */
typedef struct sf_sweep_summary {
    uint32_t struct_size;     /**< set by the caller to sizeof(sf_sweep_summary) */
    int32_t load;             /**< enum sf_sweep_load */
    uint32_t n_controls;      /**< control values with at least one realization */
    uint32_t n_realizations;  /**< realizations in the ensemble */
    int32_t critical_status;  /**< SF_OK or the error of the critical fit */
    int32_t collapse_status;  /**< SF_OK or the error of the collapse fit */
    uint32_t n_points;        /**< control values used by the critical fit */
    uint32_t n_curves;        /**< control values in the collapse window with <M> > 0 */
    /** critical point x_c, E_c or P_c (from M_max/M_tot) */
    double xc, xc_err;        /**< bootstrap standard deviation of xc */
    /** M_max/M_tot ~ (x - x_c)^-alpha above x_c */
    double alpha_mmax, alpha_mmax_err; /**< bootstrap standard deviation of alpha_mmax */
    /** M_max/M_tot ~ (x_c - x)^beta below x_c (impact; else NaN) */
    double beta_mmax, beta_mmax_err;   /**< bootstrap standard deviation of beta_mmax */
    /** <M> ~ |x - x_c|^-gamma above x_c (x_c of the <M> fit itself,
     *  sf_critical_exponents.xc_mavg) */
    double gamma_mavg, gamma_mavg_err; /**< bootstrap standard deviation of gamma_mavg */
    /** gamma_mavg below x_c (impact; else NaN) */
    double gamma_mavg_below, gamma_mavg_below_err; /**< bootstrap standard deviation of
                                                        gamma_mavg_below */
    /** delta that best collapses F(m) <M>^delta against m / <M> for the curves above
     *  x_c, all curves if the critical fit failed (sf_ensemble_fit_collapse()) */
    double delta_collapse, delta_collapse_err;     /**< standard error of delta_collapse
                                                        (sf_collapse_fit.delta_err) */
} sf_sweep_summary;

/** Fits of the sweep's ensemble and (if @p dir is not NULL) its tables, each written
 *  atomically: dir/order_parameters.csv (sf_ensemble_copy_order_parameters columns),
 *  dir/realizations.csv (one row per realization), dir/fm.csv (F(m) per control value,
 *  common bins of ratio hist_base), dir/collapse.csv (rescaled curves).
 *  Critical point (x_c from M_max/M_tot, gamma from <M>; sf_ensemble_fit_critical):
 *  impact, side BOTH, x_c searched strictly between the neighbours of the maximum of
 *  <M> (0.1% of the interval kept clear at each end); pressure, side ABOVE on the values
 *  above the last one with M_max/M_tot > 0.99, x_c searched strictly between that value
 *  and the next. Collapse:
 *  the curves above x_c (all curves if the critical fit failed). A failed fit is not an
 *  error: its status goes to the summary.
 *  @return SF_OK, SF_EINVAL (NULL), SF_ESTATE (empty ensemble), SF_EVERSION, SF_ENOMEM or
 *          SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sweep_analyse(const sf_sweep_t *sw, const sf_ensemble_t *ens,
                                         const char *dir, sf_sweep_summary *sum);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_SWEEP_H */
