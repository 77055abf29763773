/**
 * @file shellfrag/sf_mesh.h
 * @brief The shell mesh: random points on a sphere, their convex hull (Qhull), which is
 *        the spherical Delaunay triangulation, and the dual Voronoi tessellation
 *        (section 3.2 and Fig. 6A of Wittel et al.).
 *
 * Thread safety: an sf_mesh_t is immutable after it is created; const accessors may be
 * called from any number of threads at once. Errors: const calls never write to the
 * handle; details of a failure go to sf_last_error().
 *
 * Node order: vertices are renumbered along a space-filling (Hilbert) curve over the
 * sphere so that neighbours sit close in memory; sf_mesh_input_order() maps back.
 * Springs are the hull edges (i < j), sorted by (i, j).
 *
 * Every borrowed array below is owned by the mesh, has a fixed address for the mesh's
 * lifetime, and is valid until sf_mesh_free(). Do not free and do not write.
 */
#ifndef SHELLFRAG_SF_MESH_H
#define SHELLFRAG_SF_MESH_H
#include "sf_common.h"
#ifdef __cplusplus
extern "C" {
#endif

/** Opaque mesh handle. Create with sf_mesh_create(), free with sf_mesh_free(). */
typedef struct sf_mesh sf_mesh_t;

/** Point placement rules (sf_mesh_options.placement). */
enum sf_placement {
    /** Independent uniform points (Poisson): the paper's literal "random points". */
    SF_PLACEMENT_UNIFORM = 0,
    /** Random sequential placement with a minimum distance of min_dist_frac times the
     *  mean spacing sqrt(4 pi R^2 / N). */
    SF_PLACEMENT_MINDIST = 1
};

/** Mesh options. Fill with SF_MESH_OPTIONS_DEFAULT(); append-only. */
typedef struct sf_mesh_options {
    uint32_t struct_size; /**< set by sf_mesh_options_default(); do not touch */
    uint32_t n_points;    /**< points on the sphere, >= 4; default 23000 (the paper's N) */
    uint64_t seed;        /**< RNG seed (gsl_rng_mt19937); default 1 */
    double radius;        /**< sphere radius R, > 0; default 1.0 */
    int32_t placement;    /**< enum sf_placement; default SF_PLACEMENT_MINDIST, because
                               uniform points give springs down to 0.3% of the mean length
                               and a ~20x smaller stable time step (physics notes 3.4) */
    uint32_t flags;       /**< 0 (reserved) */
    double min_dist_frac; /**< minimum distance / mean spacing for MINDIST, in (0, 0.8];
                               default 0.3 (0.5 in 0.1.0): of 0.2, 0.3, 0.5,
                               0.7 and uniform points, 0.3 gave the paper's impact
                               exponents alpha_mmax and gamma_mavg at the cost of 0.5
                               (docs/reproduction.md) */
    double point_tolerance; /**< for sf_mesh_create_from_points(): accepted relative
                                 deviation of |x| from radius; default 1e-9 */
    /* since 0.1: append 8-byte fields here, never above; no implicit padding */
} sf_mesh_options;

/** Fill @p opts with defaults; pass sizeof(*opts) as @p struct_size.
 *  @return SF_OK, SF_EINVAL (NULL), or SF_EVERSION if struct_size is unknown.
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_options_default(sf_mesh_options *opts, size_t struct_size);
/** Fill options with defaults: SF_MESH_OPTIONS_DEFAULT(&opts). */
#define SF_MESH_OPTIONS_DEFAULT(p) sf_mesh_options_default((p), sizeof *(p))

/** Generate seeded random points on the sphere and build the mesh. Points that do not
 *  surround the centre (all in one hemisphere: likely only for n_points < 10) are no
 *  closed shell; they are redrawn from seeds derived deterministically from opts->seed.
 *  @param[out] out  new handle on success, NULL on failure; free with sf_mesh_free()
 *  @param[in]  opts options (NULL = defaults); not retained after return
 *  @return SF_OK, SF_EINVAL, SF_EVERSION, SF_ENOMEM or SF_EHULL; details in
 *          sf_last_error().
 *  @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_create(sf_mesh_t **out, const sf_mesh_options *opts);

/** Build the mesh on caller-supplied points (row-major [n][3]), validated: finite, on
 *  the sphere of opts->radius within opts->point_tolerance, no duplicates, not all
 *  coplanar. n_points, seed, placement of @p opts are ignored.
 *  @param[in] xyz points, not retained
 *  @return as sf_mesh_create(). @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_create_from_points(sf_mesh_t **out, const double *xyz, size_t n,
                                                   const sf_mesh_options *opts);

/** Free a mesh; NULL is a no-op. Invalidates every pointer borrowed from it.
 *  @since 0.1.0 */
SF_API void sf_mesh_free(sf_mesh_t *mesh);

/** Sphere radius R. @since 0.1.0 */
SF_API double sf_mesh_radius(const sf_mesh_t *mesh);
/** Number of vertices N. @since 0.1.0 */
SF_API size_t sf_mesh_n_vertices(const sf_mesh_t *mesh);
/** Number of triangles, 2N - 4. @since 0.1.0 */
SF_API size_t sf_mesh_n_triangles(const sf_mesh_t *mesh);
/** Number of springs (hull edges), 3N - 6. @since 0.1.0 */
SF_API size_t sf_mesh_n_springs(const sf_mesh_t *mesh);

/** Borrowed vertex coordinates, row-major [n][3]. @param[out] n_out rows (may be NULL)
 *  @since 0.1.0 */
SF_API const double *sf_mesh_vertices(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed triangles [t][3] of vertex indices, wound counter-clockwise seen from
 *  outside (right-hand normal points outward). @since 0.1.0 */
SF_API const uint32_t *sf_mesh_triangles(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed springs [e][2] = hull edges (i, j), i < j, sorted by (i, j). @since 0.1.0 */
SF_API const uint32_t *sf_mesh_springs(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed spring rest lengths [e] (chord |x_i - x_j|). @since 0.1.0 */
SF_API const double *sf_mesh_spring_lengths(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed dual Voronoi edge lengths w [e]: the great-circle arc between the
 *  circumcentres of the two triangles adjacent to the spring. @since 0.1.0 */
SF_API const double *sf_mesh_spring_dual_lengths(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed spring -> the two adjacent triangles [e][2]: for spring (i, j), entry 0 is
 *  the triangle whose winding contains i -> j (left of i -> j seen from outside), entry 1
 *  the one containing j -> i. @since 0.1.0 */
SF_API const uint32_t *sf_mesh_spring_triangles(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed Voronoi cell areas [n] (exact spherical polygons on the sphere of radius R;
 *  they sum to 4 pi R^2 up to rounding). @since 0.1.0 */
SF_API const double *sf_mesh_node_areas(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed flat triangle areas [t]. @since 0.1.0 */
SF_API const double *sf_mesh_triangle_areas(const sf_mesh_t *mesh, size_t *n_out);
/** Borrowed node -> spring adjacency in CSR form: offsets [n + 1]; the springs of node i
 *  are index[offsets[i] .. offsets[i+1]-1], in increasing order.
 *  @param[out] index_out the index array [2e] (may be NULL)
 *  @param[out] n_out     n (nodes; offsets has n + 1 entries) @since 0.1.0 */
SF_API const uint32_t *sf_mesh_node_springs(const sf_mesh_t *mesh, const uint32_t **index_out,
                                            size_t *n_out);
/** Borrowed map to the input order [n]: vertex i is input point input_order[i]
 *  (generation order for sf_mesh_create()). @since 0.1.0 */
SF_API const uint32_t *sf_mesh_input_order(const sf_mesh_t *mesh, size_t *n_out);

/** Mesh quality summary. Append-only. */
typedef struct sf_mesh_quality {
    uint32_t struct_size; /**< set by the caller to sizeof(sf_mesh_quality) */
    uint32_t degree_min;  /**< smallest number of springs at a node */
    uint32_t degree_max;  /**< largest number of springs at a node */
    uint32_t flags;       /**< 0 */
    double spring_min;  /**< shortest spring rest length */
    double spring_mean; /**< mean spring rest length */
    double spring_max;  /**< longest spring rest length */
    double dual_min;    /**< shortest Voronoi edge length w */
    double dual_mean;   /**< mean Voronoi edge length w */
    double dual_max;    /**< longest Voronoi edge length w */
    double area_sum;  /**< sum of Voronoi areas (4 pi R^2 up to rounding) */
    double area_mean; /**< mean Voronoi area */
    double area_cv;   /**< coefficient of variation of Voronoi areas */
    double area_min;  /**< smallest Voronoi area */
    double area_max;  /**< largest Voronoi area */
} sf_mesh_quality;

/** Fill @p q (whose struct_size the caller sets) with the quality summary.
 *  @return SF_OK, SF_EINVAL or SF_EVERSION. @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_get_quality(const sf_mesh_t *mesh, sf_mesh_quality *q);

/** Bytes of memory held by the mesh handle (all its arrays). @since 0.1.0 */
SF_API size_t sf_mesh_memory_bytes(const sf_mesh_t *mesh);

/** Write VTK XML PolyData (.vtp, for ParaView): points, triangles, per-node area.
 *  Written to a temporary file then renamed: a failure leaves @p path as it was.
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_write_vtp(const sf_mesh_t *mesh, const char *path);

/** Save the mesh exactly in a versioned binary format with a checksum (atomic write).
 *  @return SF_OK, SF_EINVAL or SF_EIO. @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_save(const sf_mesh_t *mesh, const char *path);
/** Load a mesh saved by sf_mesh_save(); bitwise identical to the saved one.
 *  @return SF_OK, SF_EINVAL, SF_EIO, SF_EFORMAT (truncated, corrupted, wrong magic or
 *          version) or SF_ENOMEM. @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_load(sf_mesh_t **out, const char *path);
/** Load a mesh from a memory buffer holding the bytes of a saved file (for bindings and
 *  fuzzing). @since 0.1.0 */
SF_API SF_NODISCARD int sf_mesh_load_buffer(sf_mesh_t **out, const void *data, size_t size);

#ifdef __cplusplus
}
#endif
#endif /* SHELLFRAG_SF_MESH_H */
