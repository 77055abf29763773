/**
 * @file shellfrag/sf_sim.h
 * @brief The force-and-break integrator: a spring network on the shell mesh that is
 *        loaded by impact, internal pressure or a wall and breaks into fragments
 *        (section 3.2 of Wittel et al.; physics notes sections 4, 5 and 8).
 *
 * Thread safety: one thread at a time per sf_sim_t; distinct simulations are
 * independent. sf_sim_request_stop() is the only call allowed on a busy handle, from any
 * thread (or a signal handler). Inside a progress callback only const accessors may be
 * used. Same options and input give bitwise-identical results whatever the thread
 * count (OpenMP threads are used inside sf_sim_step() and sf_sim_run()), the CPU (the
 * AVX2 spring loops, chosen at run time, do the portable loops' operations in the
 * same order) and however the steps are split into calls.
 *
 * Model (every choice is an option; the defaults follow the model exploration, section
 * 7, and are explained in sf_sim_options):
 * - node masses rho*h*A_i (Voronoi cell, or a third of each adjacent triangle);
 * - one linear spring per mesh edge, k = E*h*w/l0 with w the dual Voronoi edge length
 *   (the paper's literal construction) or the mean w over all springs ("uniform cross
 *   section", the default); it breaks irreversibly, tension only, when its strain
 *   (l - l0)/l0 exceeds its threshold: one common eps_c (the paper) or quenched disorder
 *   from the seed (uniform band or Weibull);
 * - optional spring-axis dashpots (damping ratio zeta), global viscous damping gamma,
 *   dihedral bending hinges (discrete shells, stiffness from E, h and nu = 1/3; a hinge
 *   is removed with any of the five springs of its two triangles) with an optional
 *   combined criterion (eps/eps_c)^2 + |dtheta|/theta_c >= 1;
 * - loads: radial impact velocity v0; internal pressure p0 on all triangles, on intact
 *   triangles only, or as a pulse; a rigid frictionless plane approached at speed V.
 *
 * Integration: velocity Verlet with dt = dt_safety * 2/omega_max unless given. Breaking
 * is checked at every force evaluation: a spring found over threshold has its force of
 * that evaluation applied and is removed from then on; its elastic energy at that
 * moment goes to the ledger as "broken". Damping forces use the half-step velocity.
 *
 * Borrowed arrays (positions, velocities, broken flags) have a fixed address for the
 * handle's lifetime and change only inside sf_sim_step(), sf_sim_run() and the setters;
 * they are current whenever the caller can look: after those calls return and inside a
 * progress callback (the positions are a copy of the integrator's own padded ones,
 * brought up to date at those points).
 *
 * Divergence: every step checks that no position is NaN or farther than 1e6 times the
 * initial extent (max of the radius and the largest initial |coordinate|) from the
 * origin along an axis, and that every velocity is finite. A step that fails the check
 * returns SF_EUNSTABLE (the message names the time, the step, the node and the value).
 * Such a step stops after its drift: time and step count include it, positions and
 * velocities are those of the drift (they may hold non-finite values), forces, breaks
 * and ledger are those of the step before. The handle is then marked diverged:
 * sf_sim_step(), sf_sim_run(), sf_sim_save() and the setters return SF_ESTATE;
 * accessors, sf_sim_get_energy(), sf_sim_copy_breaks() and sf_sim_write_vtp() still
 * work. The usual cause is pressure_mode ALL after break-up: the triangles between
 * separated fragments grow, and so does the pressure force on them (SF_PRESSURE_INTACT
 * avoids it).
 */
#ifndef SHELLFRAG_SF_SIM_H
#define SHELLFRAG_SF_SIM_H
#include "sf_common.h"
#include "sf_mesh.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Opaque simulation handle. Create with sf_sim_create(), sf_sim_create_network() or
 *  sf_sim_load(); free with sf_sim_free(). */
typedef struct sf_sim sf_sim_t;

/** Spring cross-section rule (sf_sim_options.cross_section). */
enum sf_cross_section {
    /** k = E h wbar / l0 with wbar the mean dual (Voronoi) edge length. */
    SF_CROSS_SECTION_UNIFORM = 0,
    /** k = E h w / l0: the paper's literal "cross-section from the tessellation". */
    SF_CROSS_SECTION_VORONOI = 1
};
/** Node mass rule (sf_sim_options.mass_rule). */
enum sf_mass_rule {
    SF_MASS_VORONOI = 0,    /**< rho h A_i, A_i the Voronoi cell area (the paper) */
    SF_MASS_BARYCENTRIC = 1 /**< rho h * sum of a third of each adjacent triangle */
};
/** Breaking thresholds (sf_sim_options.threshold_rule). */
enum sf_threshold_rule {
    SF_THRESHOLD_COMMON = 0,  /**< every spring has eps_c (the paper) */
    SF_THRESHOLD_UNIFORM = 1, /**< uniform in [eps_c (1 - w), eps_c (1 + w)] */
    SF_THRESHOLD_WEIBULL = 2  /**< eps_c (-ln U)^(1/m), U uniform in (0, 1] */
};
/** Which over-threshold springs break at one force evaluation (break_rule). */
enum sf_break_rule {
    SF_BREAK_ALL = 0,           /**< every spring over its threshold */
    SF_BREAK_MOST_STRAINED = 1  /**< only the one with the largest strain ratio */
};
/** Where the internal pressure acts (pressure_mode). */
enum sf_pressure_mode {
    SF_PRESSURE_ALL = 0,    /**< on all triangles for the whole run */
    SF_PRESSURE_INTACT = 1, /**< only on triangles whose three springs are intact */
    SF_PRESSURE_PULSE = 2   /**< on all triangles while t < pulse_duration */
};
/** Stop rule of sf_sim_run() (stop_rule). */
enum sf_stop_rule {
    /** Stop when t >= t_min and no spring broke during the last quiet_time, or t >= t_max. */
    SF_STOP_QUIET = 0,
    SF_STOP_TMAX = 1 /**< run until t_max */
};

/**
 * Simulation options. Fill with SF_SIM_OPTIONS_DEFAULT(); append-only.
 * Units are any consistent set; the documented defaults are R = E = rho = h = 1.
 *
 * Why these defaults (model exploration, section 7): the literal model (Voronoi
 * cross-section and Voronoi masses) makes every spring strain equally under a uniform
 * radial impact, so all break at once (an abrupt transition, physics notes 8.1); the
 * uniform cross-section breaks that balance while keeping the tessellation as the only
 * disorder, and gives a continuous transition. Without dissipation the final state
 * never settles (vibrations keep breaking springs until t_max), so spring dashpots
 * (zeta = 0.5) are on and the run stops after a quiet time without breaks. The literal
 * paper model is cross_section = VORONOI, zeta = 0, threshold_rule = COMMON.
 * The reproduction study (docs/reproduction.md) kept these and changed two defaults
 * after 0.1.0: pressure on intact triangles only (pressure_mode INTACT; ALL diverges
 * once fragments separate) and, in sf_mesh_options, a minimum point distance of 0.3
 * mean spacings (more tessellation disorder; it gave the paper's impact exponents
 * alpha_mmax = 0.66 and gamma_mavg = 0.80 at N = 3000).
 */
typedef struct sf_sim_options {
    uint32_t struct_size; /**< set by sf_sim_options_default(); do not touch */
    uint32_t threads;     /**< OpenMP threads; 0 = auto (the OpenMP default, but at most
                               one per 30,000 springs); results do not depend on it */
    uint64_t seed;        /**< seed of the threshold disorder; default 1 */
    double young;         /**< Young's modulus E, > 0; default 1 */
    double density;       /**< density rho, > 0; default 1 */
    double thickness;     /**< thickness h, > 0; default 1 (cancels from the membrane
                               dynamics; sets the pressure scale and the bending) */
    double radius;        /**< R for the breathing period; 0 = the mesh radius (or the
                               mean |x| of a network's nodes) */
    int32_t cross_section;  /**< enum sf_cross_section; default UNIFORM */
    int32_t mass_rule;      /**< enum sf_mass_rule; default VORONOI */
    int32_t threshold_rule; /**< enum sf_threshold_rule; default COMMON */
    int32_t break_rule;     /**< enum sf_break_rule; default ALL */
    double eps_c;           /**< breaking strain, > 0; default 0.02 */
    double threshold_width; /**< w of the uniform band, in (0, 1); default 0.2 */
    double weibull_modulus; /**< m of the Weibull rule, > 0; default 5 */
    double zeta;            /**< spring-axis dashpot damping ratio, >= 0 (force
                                 zeta * 2 sqrt(k mu) (dv . e)); default 0.5 */
    double gamma;           /**< global viscous damping -gamma m v, >= 0; default 0 */
    int32_t bending;        /**< 1: dihedral hinge on every edge with two triangles;
                                 default 0 (the paper's central-force network) */
    int32_t pressure_mode;  /**< enum sf_pressure_mode; default INTACT (ALL in
                                 0.1.0): with ALL the triangles between separating
                                 fragments keep being pushed and high-pressure runs
                                 diverge (docs/reproduction.md) */
    double bend_scale;      /**< hinge stiffness factor on D = E h^3/(12 (1 - nu^2)),
                                 nu = 1/3, k_e = 3 D l^2/(A1 + A2); >= 0; default 1 */
    double theta_c;         /**< > 0: combined criterion (eps/eps_c)^2 + |dtheta|/theta_c
                                 >= 1 for springs with a hinge; 0 = strain only (default) */
    double p0;              /**< internal pressure, >= 0; default 0 */
    double pulse_duration;  /**< pressure duration for PULSE, > 0 then; default 0 */
    double v0;              /**< radial impact velocity v_i = v0 x_i/|x_i|; default 0 */
    int32_t wall;           /**< 1: rigid frictionless plane z = z_min - wall_gap,
                                 the shell moving toward it at wall_speed; default 0 */
    int32_t stop_rule;      /**< enum sf_stop_rule; default QUIET */
    double wall_speed;      /**< V >= 0, added as -V e_z to every node; default 0 */
    double wall_gap;        /**< initial gap between the lowest node and the plane, >= 0 */
    double wall_stiffness;  /**< penalty stiffness per unit mass (1/time^2), >= 0;
                                 0 = (omega_max/2)^2 */
    double dt;              /**< time step, 0 = dt_safety * 2/omega_max; a value above
                                 the stability limit 2/omega_max is SF_EUNSTABLE */
    double dt_safety;       /**< in (0, 1]; default 0.07: the energy error of velocity
                                 Verlet grows as (omega dt)^2; 0.07 keeps it below 1e-5 and
                                 the period of the stiffest spring within 0.1% */
    double quiet_time;      /**< >= 0; 0 = three breathing periods 2 pi/omega_b,
                                 omega_b = sqrt(2E/rho)/R */
    double t_min;           /**< earliest quiet stop, >= 0; default 0 */
    double t_max;           /**< hard end of sf_sim_run(), >= 0; 0 = ten breathing periods */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_sim_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION (unknown struct_size). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_options_default(sf_sim_options *opts, size_t struct_size);
/** Fill a local sf_sim_options with defaults: SF_SIM_OPTIONS_DEFAULT(&opts). */
#define SF_SIM_OPTIONS_DEFAULT(p) sf_sim_options_default((p), sizeof *(p))

/**
 * A caller's spring network (tests, other geometries). All arrays are read during
 * sf_sim_create_network() only. Nodes should be ordered along a space-filling curve
 * for speed. cross_section and mass_rule do not apply (stiffness and masses are given).
 */
typedef struct sf_sim_network {
    uint32_t struct_size;        /**< sizeof(sf_sim_network) */
    uint32_t n_nodes;            /**< >= 2 */
    uint32_t n_springs;          /**< >= 1 */
    uint32_t n_triangles;        /**< 0 if none (no pressure, no bending) */
    const double *positions;     /**< [n][3] initial positions, finite */
    const double *masses;        /**< [n] > 0 */
    const uint32_t *springs;     /**< [e][2] node indices, distinct, no duplicate pair */
    const double *rest_lengths;  /**< [e] > 0, or NULL = initial distances */
    const double *stiffness;     /**< [e] > 0 */
    const double *thresholds;    /**< [e] breaking strains > 0, or NULL = from options */
    const uint32_t *triangles;   /**< [t][3], outward winding, edges among the springs */
} sf_sim_network;

/** Build a simulation on a mesh (not retained: the simulation copies what it needs).
 *  @param[out] out  new handle on success, NULL on failure; free with sf_sim_free()
 *  @param[in]  mesh the mesh
 *  @param[in]  opts options (NULL = defaults); copied
 *  @return SF_OK, SF_EINVAL (NULL mesh, bad option: the message names it and its range),
 *          SF_EVERSION, SF_EUNSTABLE (dt above the stability limit) or SF_ENOMEM.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_create(sf_sim_t **out, const sf_mesh_t *mesh,
                                      const sf_sim_options *opts);

/** Build a simulation on a caller's network (see sf_sim_network).
 *  @return as sf_sim_create(), SF_EINVAL also for bad network data. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_create_network(sf_sim_t **out, const sf_sim_network *net,
                                              const sf_sim_options *opts);

/** Free a simulation; NULL is a no-op. Invalidates every borrowed pointer. @since 0.1.0 */
SF_API void sf_sim_free(sf_sim_t *sim);

/** Advance exactly @p n steps (n may be 0).
 *  @return SF_OK, SF_EINVAL (NULL), SF_ECANCELED (progress callback or stop request:
 *          the steps done so far are kept, the state is consistent and resumable),
 *          SF_EIO (snapshot output failed), SF_ENOMEM (the break log could not grow;
 *          the step itself is complete), SF_EUNSTABLE (the state diverged in this call,
 *          see "Divergence" above) or SF_ESTATE (it diverged in an earlier call).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_step(sf_sim_t *sim, uint64_t n);

/** Run until relaxed (stop_rule) or t_max. Resumable after SF_ECANCELED.
 *  @return SF_OK, SF_EINVAL, SF_ECANCELED, SF_EIO, SF_ENOMEM, SF_EUNSTABLE (diverged)
 *          or SF_ESTATE (diverged earlier), as sf_sim_step(). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_run(sf_sim_t *sim);

/** Ask a running sf_sim_step()/sf_sim_run() to return SF_ECANCELED after the current
 *  step or the one after it (a step that already drifted ahead is finished first), at
 *  a state that continues exactly. Atomic; callable from any thread or a signal
 *  handler. The flag is cleared when the call returns. @since 0.1.0 */
SF_API void sf_sim_request_stop(sf_sim_t *sim);

/** Progress callback every @p every steps (0 or NULL fn: none). The callback runs on
 *  the caller's thread; a non-zero return cancels. @p user is kept until replaced.
 *  @return SF_OK or SF_EINVAL. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_set_progress(sf_sim_t *sim, uint64_t every, sf_progress_fn fn,
                                            void *user);

/** ParaView output: every @p vtp_every steps a snapshot DIR/sim_<step>.vtp (points with
 *  velocities, intact springs as lines, broken flag per spring) and DIR/sim.pvd (the
 *  collection, rewritten atomically); every @p csv_every steps a row of DIR/series.csv
 *  (t, energies, broken count; the header and the current row are written by this
 *  call). 0 disables either; dir NULL disables both. The directory must exist.
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_set_output(sf_sim_t *sim, const char *dir, uint64_t vtp_every,
                                          uint64_t csv_every);

/** Write one .vtp snapshot now (atomic). @p labels: optional [n] per-node integers
 *  (e.g. fragment index from sf_frags) written as point data "fragment"; NULL = none.
 *  @return SF_OK, SF_EINVAL (n_labels != nodes) or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_write_vtp(const sf_sim_t *sim, const char *path,
                                         const uint32_t *labels, size_t n_labels);

/** The last failure on this handle, "" if the last non-const call succeeded. Owned by
 *  the handle, valid until the next call on it. @since 0.1.0 */
SF_API const char *sf_sim_errmsg(const sf_sim_t *sim);

/** Number of nodes (0 for NULL). @since 0.1.0 */
SF_API size_t sf_sim_n_nodes(const sf_sim_t *sim);
/** Number of springs, broken ones included (0 for NULL). @since 0.1.0 */
SF_API size_t sf_sim_n_springs(const sf_sim_t *sim);
/** Number of broken springs (0 for NULL). @since 0.1.0 */
SF_API size_t sf_sim_n_broken(const sf_sim_t *sim);
/** Steps done since the start (0 for NULL). @since 0.1.0 */
SF_API uint64_t sf_sim_steps(const sf_sim_t *sim);
/** Simulated time, steps * dt (0 for NULL). @since 0.1.0 */
SF_API double sf_sim_time(const sf_sim_t *sim);
/** The time step in use (0 for NULL). @since 0.1.0 */
SF_API double sf_sim_dt(const sf_sim_t *sim);
/** The stability limit 2/omega_max (omega_max includes dashpots, hinges and the wall).
 *  @since 0.1.0 */
SF_API double sf_sim_dt_limit(const sf_sim_t *sim);
/** Breathing-mode angular frequency sqrt(2E/rho)/R. @since 0.1.0 */
SF_API double sf_sim_breathing_omega(const sf_sim_t *sim);
/** Bytes held by the simulation (everything beyond the mesh). @since 0.1.0 */
SF_API size_t sf_sim_memory_bytes(const sf_sim_t *sim);

/** Borrowed positions [n][3], fixed address, valid until sf_sim_free(). @since 0.1.0 */
SF_API const double *sf_sim_positions(const sf_sim_t *sim, size_t *n_out);
/** Borrowed velocities [n][3] (at the current step). @since 0.1.0 */
SF_API const double *sf_sim_velocities(const sf_sim_t *sim, size_t *n_out);
/** Borrowed broken flags [e] (1 = broken), in the mesh's / network's spring order.
 *  @since 0.1.0 */
SF_API const uint8_t *sf_sim_broken(const sf_sim_t *sim, size_t *n_out);
/** Borrowed node masses [n]. @since 0.1.0 */
SF_API const double *sf_sim_masses(const sf_sim_t *sim, size_t *n_out);

/** Set the positions [n][3] (finite, n = nodes; copied). Forces are recomputed (springs
 *  over threshold break); the change of energy goes to the ledger's input.
 *  @return SF_OK, SF_EINVAL (NULL, wrong n, non-finite value: nothing changed) or
 *          SF_ESTATE (the state diverged). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_set_positions(sf_sim_t *sim, const double *x, size_t n);
/** Set the velocities [n][3] (finite, n = nodes; copied); the change of kinetic energy
 *  goes to the ledger's input. @return SF_OK, SF_EINVAL (nothing changed) or
 *  SF_ESTATE (the state diverged). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_set_velocities(sf_sim_t *sim, const double *v, size_t n);

/** Energy ledger. balance = kinetic + elastic + hinge + wall + damped + broken - work
 *  - input is 0 up to the integrator's error. Append-only. */
typedef struct sf_sim_energy {
    uint32_t struct_size;  /**< set by the caller to sizeof(sf_sim_energy) */
    uint32_t flags;        /**< 0 */
    double kinetic;        /**< sum m v^2 / 2 */
    double elastic;        /**< intact springs, k (l - l0)^2 / 2 */
    double hinge;          /**< intact hinges, k_e (theta - theta0)^2 / 2 */
    double wall;           /**< penalty energy of the wall contact */
    double pressure_work;  /**< work done by the pressure, P0 times the volume the
                                loaded triangles swept (on a closed surface computed from
                                the change of the enclosed volume, less what the unloaded
                                ones swept: the same to rounding) */
    double damped;         /**< energy dissipated by dashpots and viscous damping */
    double broken;         /**< elastic energy carried away by broken springs and hinges */
    double input;          /**< kinetic + elastic energy at the start, plus setter changes */
    double balance_error;  /**< the sum above minus input minus pressure_work */
} sf_sim_energy;

/** Fill the ledger (computed in a fixed order: identical for any thread count).
 *  @return SF_OK, SF_EINVAL or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_get_energy(const sf_sim_t *sim, sf_sim_energy *e);

/** One break event. */
typedef struct sf_sim_break {
    uint32_t struct_size; /**< sizeof(sf_sim_break), filled by the library */
    uint32_t spring;      /**< spring index (mesh / network order) */
    uint64_t step;        /**< step at whose end the spring broke */
    double time;          /**< time of that step */
    double strain;        /**< (l - l0)/l0 at breaking */
} sf_sim_break;

/** Copy the break log (in order of time, then spring index) into @p buf.
 *  @param[out] n_out events in the log (always written)
 *  @return SF_OK, SF_EINVAL or SF_ERANGE (cap < *n_out: nothing copied). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_copy_breaks(const sf_sim_t *sim, sf_sim_break *buf, size_t cap,
                                           size_t *n_out);

/** Save the whole state (network, options, time, positions, velocities, forces, broken
 *  flags, thresholds, ledger, break log, stop-rule clocks; the threshold RNG is
 *  counter-based on the seed) in a versioned binary file with a checksum, written to a
 *  temporary file and renamed. A loaded copy continues bitwise identically.
 *  @return SF_OK, SF_EINVAL, SF_EIO or SF_ESTATE (the state diverged: nothing written).
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_save(const sf_sim_t *sim, const char *path);
/** Load a simulation saved by sf_sim_save() (callbacks and output are not saved). Files
 *  are of format 2 since the release after 0.1.0 (the triangles in a new order); the
 *  format 1 files of 0.1.0 are refused with SF_EFORMAT, naming both versions.
 *  @return SF_OK, SF_EINVAL, SF_EIO, SF_EFORMAT (truncated, corrupted, bad magic or
 *          version, inconsistent content) or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_load(sf_sim_t **out, const char *path);
/** Load from the bytes of a saved file (bindings, fuzzing). @since 0.1.0 */
SF_API SF_NODISCARD int sf_sim_load_buffer(sf_sim_t **out, const void *data, size_t size);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_SIM_H */
