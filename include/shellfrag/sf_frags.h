/**
 * @file shellfrag/sf_frags.h
 * @brief Fragments of a broken network: connected components over intact springs and
 *        their properties (physics notes section 6; Wittel et al. sections 2.2, 3.2).
 *
 * Thread safety: an sf_frags_t is immutable after it is created; const accessors may be
 * called from any number of threads at once. Errors: const calls never write to the
 * handle; details of a failure go to sf_last_error().
 *
 * Fragments are the connected components of the nodes over the intact springs (found
 * with union-find). Labels are deterministic: fragment 0 is the heaviest, and fragments
 * are ordered by decreasing mass, ties broken by the smallest node index they contain.
 *
 * Per fragment k (all borrowed arrays are indexed by k, k < sf_frags_count()):
 * - mass m_k = sum of node masses, node count, smallest node index;
 * - centre of mass in the initial configuration and in the current one;
 * - radius of gyration R_g^2 = (1/m) sum_i m_i |r_i - r_cm|^2 (mass-weighted), in the
 *   initial configuration (as in Fig. 6B of the paper; used for shapes) and in the
 *   current one; the eigenvalues of the mass-weighted gyration tensor
 *   T = (1/m) sum_i m_i (r_i - r_cm)(r_i - r_cm)^T, descending (they sum to R_g^2);
 * - fracture surface A_k = sum of the weights of the broken springs with exactly one
 *   end in the fragment (mesh: h * w, w the Voronoi edge length), and their count;
 * - shape parameter S_k = R_g(initial) * A_k / m_k (0 when A_k = 0);
 * - momentum sum_i m_i v_i and kinetic energy sum_i m_i |v_i|^2 / 2.
 *
 * Every borrowed array has a fixed address for the handle's lifetime and is valid until
 * sf_frags_free(). Do not free and do not write.
 */
#ifndef SHELLFRAG_SF_FRAGS_H
#define SHELLFRAG_SF_FRAGS_H
#include "sf_common.h"
#include "sf_mesh.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Opaque fragment set. Create with sf_frags_create_mesh() or sf_frags_create_graph(),
 *  free with sf_frags_free(). */
typedef struct sf_frags sf_frags_t;

/** Options of fragment identification. Fill with SF_FRAGS_OPTIONS_DEFAULT(); append-only. */
typedef struct sf_frags_options {
    uint32_t struct_size;     /**< set by sf_frags_options_default(); do not touch */
    uint32_t include_largest; /**< 1: <M> = M2/M1 includes the largest fragment;
                                   default 0 (excluded, physics notes 6.3) */
    uint32_t dust_max_nodes;  /**< fragments with at most this many nodes are "dust";
                                   >= 1, default 1 (single nodes) */
    uint32_t flags;           /**< 0 (reserved) */
    double density;   /**< rho, mass per unit area, for sf_frags_create_mesh(): node mass
                           = rho * h * A_i (Voronoi area); > 0, default 1.0 */
    double thickness; /**< shell thickness h for sf_frags_create_mesh(): node mass factor
                           and fracture surface h * w; > 0, default 1.0 */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_frags_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION if struct_size is unknown.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_frags_options_default(sf_frags_options *opts, size_t struct_size);
/** Fill the sf_frags_options at @p p with defaults: sf_frags_options_default(p,
 *  sizeof *p); evaluates to its status code. */
#define SF_FRAGS_OPTIONS_DEFAULT(p) sf_frags_options_default((p), sizeof *(p))

/** Fragments of a broken mesh (a simulation's state).
 *  Node masses are rho * h * A_i (A_i the Voronoi area), initial positions are the mesh
 *  vertices, the fracture weight of spring e is h * w_e (w_e the dual Voronoi length).
 *  @param[out] out        new handle on success, NULL on failure; free with sf_frags_free()
 *  @param[in]  mesh       the mesh; not retained
 *  @param[in]  broken     [n_springs] flags, non-zero = broken; not retained
 *  @param[in]  positions  current positions [n][3], or NULL (= the mesh vertices)
 *  @param[in]  velocities velocities [n][3], or NULL (= zero momentum and energy)
 *  @param[in]  opts       options (NULL = defaults); not retained
 *  @return SF_OK, SF_EINVAL (NULL mesh or broken, non-finite positions or velocities,
 *          bad options), SF_EVERSION or SF_ENOMEM; details in sf_last_error().
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_frags_create_mesh(sf_frags_t **out, const sf_mesh_t *mesh,
                                             const uint8_t *broken, const double *positions,
                                             const double *velocities,
                                             const sf_frags_options *opts);

/** Fragments of a caller's graph (other models, experiments, tests).
 *  @param[out] out         new handle on success, NULL on failure
 *  @param[in]  n_nodes     number of nodes, >= 1
 *  @param[in]  masses      [n] node masses, finite and >= 0, total > 0
 *  @param[in]  positions0  [n][3] initial (reference) positions, finite
 *  @param[in]  positions   [n][3] current positions, or NULL (= positions0)
 *  @param[in]  velocities  [n][3] velocities, or NULL (= zero)
 *  @param[in]  n_edges     number of edges (may be 0: every node is a fragment)
 *  @param[in]  edges       [e][2] node indices < n (NULL allowed only if n_edges == 0)
 *  @param[in]  broken      [e] flags, non-zero = broken, or NULL (none broken)
 *  @param[in]  edge_weight [e] fracture surface of each edge when broken, finite and
 *                          >= 0, or NULL (= 1, so A counts broken boundary edges)
 *  @param[in]  opts        options (NULL = defaults; density and thickness are unused)
 *  All arrays are read during the call only.
 *  @return SF_OK, SF_EINVAL (NULL, empty, NaN, negative mass, index out of range),
 *          SF_EVERSION or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_frags_create_graph(sf_frags_t **out, size_t n_nodes,
                                              const double *masses, const double *positions0,
                                              const double *positions, const double *velocities,
                                              size_t n_edges, const uint32_t *edges,
                                              const uint8_t *broken, const double *edge_weight,
                                              const sf_frags_options *opts);

/** Free a fragment set; NULL is a no-op. Invalidates every pointer borrowed from it.
 *  @since 0.1.0 */
SF_API void sf_frags_free(sf_frags_t *fr);

/** Number of fragments (>= 1 for a valid handle, 0 for NULL). @since 0.1.0 */
SF_API size_t sf_frags_count(const sf_frags_t *fr);
/** Number of nodes of the graph (0 for NULL). @since 0.1.0 */
SF_API size_t sf_frags_n_nodes(const sf_frags_t *fr);

/** Borrowed node -> fragment index [n] (colours for ParaView output).
 *  @param[out] n_out number of nodes (may be NULL) @since 0.1.0 */
SF_API const uint32_t *sf_frags_node_fragment(const sf_frags_t *fr, size_t *n_out);
/** Borrowed fragment masses [k], non-increasing. @param[out] n_out fragments (may be NULL)
 *  @since 0.1.0 */
SF_API const double *sf_frags_masses(const sf_frags_t *fr, size_t *n_out);
/** Borrowed node counts [k]. @since 0.1.0 */
SF_API const uint32_t *sf_frags_node_counts(const sf_frags_t *fr, size_t *n_out);
/** Borrowed smallest node index of each fragment [k]. @since 0.1.0 */
SF_API const uint32_t *sf_frags_first_nodes(const sf_frags_t *fr, size_t *n_out);
/** Borrowed centres of mass [k][3], initial configuration. @since 0.1.0 */
SF_API const double *sf_frags_com_initial(const sf_frags_t *fr, size_t *n_out);
/** Borrowed centres of mass [k][3], current configuration. @since 0.1.0 */
SF_API const double *sf_frags_com(const sf_frags_t *fr, size_t *n_out);
/** Borrowed radii of gyration [k], initial configuration. @since 0.1.0 */
SF_API const double *sf_frags_rg_initial(const sf_frags_t *fr, size_t *n_out);
/** Borrowed radii of gyration [k], current configuration. @since 0.1.0 */
SF_API const double *sf_frags_rg(const sf_frags_t *fr, size_t *n_out);
/** Borrowed gyration-tensor eigenvalues [k][3], descending, initial configuration.
 *  @since 0.1.0 */
SF_API const double *sf_frags_gyration_initial(const sf_frags_t *fr, size_t *n_out);
/** Borrowed gyration-tensor eigenvalues [k][3], descending, current configuration.
 *  @since 0.1.0 */
SF_API const double *sf_frags_gyration(const sf_frags_t *fr, size_t *n_out);
/** Borrowed fracture surfaces A [k]. @since 0.1.0 */
SF_API const double *sf_frags_fracture_area(const sf_frags_t *fr, size_t *n_out);
/** Borrowed counts of broken boundary springs [k]. @since 0.1.0 */
SF_API const uint32_t *sf_frags_broken_boundary(const sf_frags_t *fr, size_t *n_out);
/** Borrowed shape parameters S = R_g(initial) * A / m [k]. @since 0.1.0 */
SF_API const double *sf_frags_shape(const sf_frags_t *fr, size_t *n_out);
/** Borrowed momenta [k][3]. @since 0.1.0 */
SF_API const double *sf_frags_momentum(const sf_frags_t *fr, size_t *n_out);
/** Borrowed kinetic energies [k]. @since 0.1.0 */
SF_API const double *sf_frags_kinetic_energy(const sf_frags_t *fr, size_t *n_out);

/** One-realization summary. Append-only; the caller sets struct_size. */
typedef struct sf_frags_summary {
    uint32_t struct_size;  /**< set by the caller to sizeof(sf_frags_summary) */
    uint32_t n_fragments;  /**< number of fragments (dust included) */
    uint32_t n_dust;       /**< fragments with <= dust_max_nodes nodes */
    uint32_t n_nodes;      /**< nodes of the graph */
    uint64_t n_edges;      /**< edges (springs) of the graph */
    uint64_t n_broken;     /**< broken edges */
    double mass_total;     /**< M_tot */
    double mmax_frac;      /**< M_max / M_tot (largest fragment) */
    double m2nd_frac;      /**< second largest / M_tot (0 if one fragment) */
    double mavg;           /**< <M> = M2/M1 as chosen by include_largest (0 if no
                                fragment is left) */
    double mavg_with_largest; /**< M2/M1 over all fragments */
    double dust_mass_frac; /**< mass in dust / M_tot */
    double kinetic_total;  /**< sum of fragment kinetic energies */
} sf_frags_summary;

/** Fill @p s (whose struct_size the caller sets) with the one-realization summary.
 *  @return SF_OK, SF_EINVAL (NULL) or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_frags_get_summary(const sf_frags_t *fr, sf_frags_summary *s);

/** Write one CSV line per fragment (with a '#' comment line and a header line):
 *  index,mass,n_nodes,first_node,com0_x..z,com_x..z,rg0,rg,gyr0_1..3,gyr_1..3,area,
 *  n_broken,shape,p_x..z,kinetic. Written to a temporary file then renamed: a failure
 *  leaves @p path as it was.
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_frags_write_csv(const sf_frags_t *fr, const char *path);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_FRAGS_H */
