/* The mesh handle: construction from generated or caller points, accessors, quality. */
#include <stdlib.h>

#include "sf_mesh_internal.h"

_Static_assert(sizeof(sf_mesh_quality) == 104, "ABI: sf_mesh_quality layout of 0.1.0");

/* Byte offset rounded so that every carved array stays 8-byte aligned. */
static size_t carve(size_t *at, size_t bytes)
{
    size_t o = *at;
    *at += (bytes + 7) & ~(size_t)7;
    return o;
}

int sf__mesh_alloc(sf_mesh_t **out, size_t n, double radius)
{
    *out = NULL;
    sf_mesh_t *m = calloc(1, sizeof *m);
    if (!m) return sf__fail(NULL, SF_ENOMEM, "mesh: no memory for the handle");
    m->n = n;
    m->nt = 2 * n - 4;
    m->ne = 3 * n - 6;
    m->radius = radius;
    const size_t D = sizeof(double), U = sizeof(uint32_t);
    size_t at = 0;
    size_t o_xyz = carve(&at, D * 3 * n), o_rest = carve(&at, D * m->ne),
           o_dual = carve(&at, D * m->ne), o_narea = carve(&at, D * n),
           o_tarea = carve(&at, D * m->nt), o_tri = carve(&at, U * 3 * m->nt),
           o_spr = carve(&at, U * 2 * m->ne), o_stri = carve(&at, U * 2 * m->ne),
           o_off = carve(&at, U * (n + 1)), o_idx = carve(&at, U * 2 * m->ne),
           o_ord = carve(&at, U * n);
    char *b = malloc(at);
    if (!b) {
        free(m);
        return sf__fail(NULL, SF_ENOMEM, "mesh: no memory for %zu bytes of mesh arrays (n=%zu)",
                        at, n);
    }
    m->block = b;
    m->block_bytes = at;
    m->xyz = (double *)(void *)(b + o_xyz);
    m->rest = (double *)(void *)(b + o_rest);
    m->dual = (double *)(void *)(b + o_dual);
    m->node_area = (double *)(void *)(b + o_narea);
    m->tri_area = (double *)(void *)(b + o_tarea);
    m->tri = (uint32_t *)(void *)(b + o_tri);
    m->spring = (uint32_t *)(void *)(b + o_spr);
    m->spring_tri = (uint32_t *)(void *)(b + o_stri);
    m->csr_off = (uint32_t *)(void *)(b + o_off);
    m->csr_idx = (uint32_t *)(void *)(b + o_idx);
    m->input_order = (uint32_t *)(void *)(b + o_ord);
    *out = m;
    return SF_OK;
}

void sf_mesh_free(sf_mesh_t *mesh)
{
    if (!mesh) return;
    free(mesh->block);
    free(mesh);
}

/* Shared tail of both constructors: pts are valid points (not retained). *centre_out
 * is set when the points do not surround the centre (generated points then redraw). */
static int mesh_from_valid_points(sf_mesh_t **out, const double *pts, size_t n, double radius,
                                  int *centre_out)
{
    sf_mesh_t *m = NULL;
    int rc = sf__mesh_alloc(&m, n, radius);
    if (rc) return rc;
    int dup = 0;
    uint32_t da = 0, db = 0;
    rc = sf__mesh_hilbert_order(pts, n, radius, m->input_order, &dup, &da, &db);
    if (!rc && dup)
        rc = sf__fail(NULL, SF_EINVAL, "points %u and %u are identical, need distinct points",
                      da, db);
    if (!rc) {
        for (size_t k = 0; k < n; k++)
            memcpy(m->xyz + 3 * k, pts + 3 * (size_t)m->input_order[k], 3 * sizeof(double));
        /* Qhull sees the points already in Hilbert order: its facet lists then walk
         * memory more locally, and vertex ids are final indices. */
        rc = sf__mesh_hull(m->xyz, n, m->input_order, m->tri, centre_out);
    }
    if (!rc) rc = sf__mesh_build(m, 1, SF_EHULL, "mesh hull");
    if (rc) {
        sf_mesh_free(m);
        return rc;
    }
    *out = m;
    return SF_OK;
}

int sf_mesh_create(sf_mesh_t **out, const sf_mesh_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_mesh_create: out is NULL");
    *out = NULL;
    sf_mesh_options o;
    int rc = sf__mesh_options_load(&o, opts);
    if (rc) return rc;
    if (o.n_points > SF__MESH_MAX_POINTS)
        return sf__fail(NULL, SF_EINVAL, "n_points=%u, need <= %u", o.n_points,
                        SF__MESH_MAX_POINTS);
    double *pts = malloc(sizeof *pts * 3 * (size_t)o.n_points);
    if (!pts)
        return sf__fail(NULL, SF_ENOMEM, "mesh: no memory for %u points", o.n_points);
    /* A few points may all fall in one hemisphere (likely for n < 10: 7 in 8 draws of
     * 4 points): that is no closed shell, so draw again from a seed derived from the
     * caller's, deterministically. For n >= 40 a redraw has probability < 1e-9. */
    const int max_draws = 1000;
    const uint64_t seed = o.seed;
    for (int draw = 0; draw < max_draws; draw++) {
        o.seed = draw == 0 ? seed : sf__mix64(seed ^ sf__mix64((uint64_t)draw));
        int centre_outside = 0;
        rc = sf__mesh_points_generate(pts, &o);
        if (!rc) rc = mesh_from_valid_points(out, pts, o.n_points, o.radius, &centre_outside);
        if (!centre_outside) break;
    }
    free(pts);
    return rc;
}

int sf_mesh_create_from_points(sf_mesh_t **out, const double *xyz, size_t n,
                               const sf_mesh_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_mesh_create_from_points: out is NULL");
    *out = NULL;
    if (!xyz) return sf__fail(NULL, SF_EINVAL, "sf_mesh_create_from_points: xyz is NULL");
    if (n < 4 || n > SF__MESH_MAX_POINTS)
        return sf__fail(NULL, SF_EINVAL, "n=%zu points, need 4 <= n <= %u", n,
                        SF__MESH_MAX_POINTS);
    sf_mesh_options o;
    int rc = sf__mesh_options_load(&o, opts);
    if (rc) return rc;
    rc = sf__mesh_points_validate(xyz, n, o.radius, o.point_tolerance);
    if (rc) return rc;
    return mesh_from_valid_points(out, xyz, n, o.radius, NULL);
}

/* ---- accessors: NULL handle gives 0 / NULL (documented as "valid mesh" only) ---- */

static const void *view(const sf_mesh_t *m, const void *p, size_t n, size_t *n_out)
{
    if (n_out) *n_out = m ? n : 0;
    return m ? p : NULL;
}

double sf_mesh_radius(const sf_mesh_t *mesh) { return mesh ? mesh->radius : 0.0; }
size_t sf_mesh_n_vertices(const sf_mesh_t *mesh) { return mesh ? mesh->n : 0; }
size_t sf_mesh_n_triangles(const sf_mesh_t *mesh) { return mesh ? mesh->nt : 0; }
size_t sf_mesh_n_springs(const sf_mesh_t *mesh) { return mesh ? mesh->ne : 0; }

const double *sf_mesh_vertices(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->xyz : NULL, mesh ? mesh->n : 0, n_out);
}
const uint32_t *sf_mesh_triangles(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->tri : NULL, mesh ? mesh->nt : 0, n_out);
}
const uint32_t *sf_mesh_springs(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->spring : NULL, mesh ? mesh->ne : 0, n_out);
}
const double *sf_mesh_spring_lengths(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->rest : NULL, mesh ? mesh->ne : 0, n_out);
}
const double *sf_mesh_spring_dual_lengths(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->dual : NULL, mesh ? mesh->ne : 0, n_out);
}
const uint32_t *sf_mesh_spring_triangles(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->spring_tri : NULL, mesh ? mesh->ne : 0, n_out);
}
const double *sf_mesh_node_areas(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->node_area : NULL, mesh ? mesh->n : 0, n_out);
}
const double *sf_mesh_triangle_areas(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->tri_area : NULL, mesh ? mesh->nt : 0, n_out);
}
const uint32_t *sf_mesh_node_springs(const sf_mesh_t *mesh, const uint32_t **index_out,
                                     size_t *n_out)
{
    if (index_out) *index_out = mesh ? mesh->csr_idx : NULL;
    return view(mesh, mesh ? mesh->csr_off : NULL, mesh ? mesh->n : 0, n_out);
}
const uint32_t *sf_mesh_input_order(const sf_mesh_t *mesh, size_t *n_out)
{
    return view(mesh, mesh ? mesh->input_order : NULL, mesh ? mesh->n : 0, n_out);
}

int sf_mesh_get_quality(const sf_mesh_t *mesh, sf_mesh_quality *q)
{
    if (!mesh || !q)
        return sf__fail(NULL, SF_EINVAL, "sf_mesh_get_quality: %s is NULL", mesh ? "q" : "mesh");
    size_t size = q->struct_size;
    if (size != sizeof *q)
        return sf__fail(NULL, SF_EVERSION, "sf_mesh_quality struct_size=%zu, need %zu", size,
                        sizeof *q);
    memcpy(q, &mesh->quality, size);
    q->struct_size = (uint32_t)size;
    return SF_OK;
}

size_t sf_mesh_memory_bytes(const sf_mesh_t *mesh)
{
    return mesh ? sizeof *mesh + mesh->block_bytes : 0;
}
