/* Private definition of the mesh handle, shared by the sf_mesh*.c files. */
#ifndef SHELLFRAG_SF_MESH_INTERNAL_H
#define SHELLFRAG_SF_MESH_INTERNAL_H
#include "shellfrag/sf_mesh.h"
#include "sf_internal.h"

/* Largest N accepted anywhere (create, load): keeps 6N-12 CSR entries inside uint32_t
 * with a wide margin and refuses absurd sizes read from a file header. */
#define SF__MESH_MAX_POINTS (1u << 27)

/*
 * The mesh handle. Every array lives in one allocation (block), carved with its final
 * length when the sizes are known, so each borrowed pointer has a fixed address for the
 * handle's lifetime. Counts: n vertices, nt = 2n-4 triangles, ne = 3n-6 springs.
 */
struct sf_mesh {
    size_t n, nt, ne;
    double radius;
    double *xyz;          /* [n][3] vertices, Hilbert order */
    double *rest;         /* [ne] chord lengths */
    double *dual;         /* [ne] Voronoi edge arcs w */
    double *node_area;    /* [n] spherical Voronoi cell areas */
    double *tri_area;     /* [nt] flat triangle areas */
    uint32_t *tri;        /* [nt][3] outward (counter-clockwise seen from outside) */
    uint32_t *spring;     /* [ne][2] i < j, sorted by (i, j) */
    uint32_t *spring_tri; /* [ne][2] triangle left of i->j, triangle left of j->i */
    uint32_t *csr_off;    /* [n+1] */
    uint32_t *csr_idx;    /* [2ne] */
    uint32_t *input_order; /* [n] vertex i = input point input_order[i] */
    sf_mesh_quality quality; /* computed once at creation */
    void *block;
    size_t block_bytes;
};

/* Copy the caller's options over the defaults and validate every field. */
int sf__mesh_options_load(sf_mesh_options *out, const sf_mesh_options *user);

/* Allocate an empty handle with every array carved for n vertices (n >= 4). */
int sf__mesh_alloc(sf_mesh_t **out, size_t n, double radius);

/*
 * Points (sf_mesh_points.c). sf__mesh_points_generate fills xyz [n][3] from
 * opts (uniform or minimum-distance placement). sf__mesh_points_validate checks
 * caller points: finite, on the sphere within the tolerance, not all coplanar.
 */
int sf__mesh_points_generate(double *xyz, const sf_mesh_options *opts);
int sf__mesh_points_validate(const double *xyz, size_t n, double radius, double tol);

/*
 * Hilbert order (sf_mesh_hilbert.c): perm[k] = index of the point that goes to place k,
 * along a 3-D Hilbert curve through the coordinates; ties keep the input order.
 * Returns SF_OK or SF_ENOMEM. dup_out (may be NULL) receives 1 if two points are
 * bitwise identical (they are adjacent after sorting), with their indices.
 */
int sf__mesh_hilbert_order(const double *xyz, size_t n, double radius, uint32_t *perm,
                           int *dup_out, uint32_t *dup_a, uint32_t *dup_b);

/* Convex hull (sf_mesh_hull.c): triangles [2n-4][3] of xyz (indices into xyz), in
 * Qhull's vertex order (sf__mesh_build orients them). SF_EHULL with Qhull's message, SF_EINVAL when the points do not form a
 * closed shell around the centre (a point not a vertex, centre outside). Messages name
 * point k as input point names[k]. *centre_out (may be NULL) is set to 1 when the
 * failure is a centre outside the hull. */
int sf__mesh_hull(const double *xyz, size_t n, const uint32_t *names, uint32_t *tri,
                 int *centre_out);

/* Derived arrays (sf_mesh_build.c) from m->xyz, m->tri: springs, lengths, spring
 * triangles, CSR, areas, quality. With orient set, triangles wound inward are flipped
 * (hull output, centre known to be inside); otherwise they are an error. Fails with
 * bad_code (and a message naming `what`) if the triangles are not a closed, consistently
 * outward-oriented surface around the centre; SF_ENOMEM for the temporary buffers. */
int sf__mesh_build(sf_mesh_t *m, int orient, int bad_code, const char *what);

#endif
