/* Fragments of a broken mesh: node masses rho*h*A_i, fracture weights h*w_e. */
#include <stdlib.h>

#include "sf_frags_internal.h"

int sf_frags_create_mesh(sf_frags_t **out, const sf_mesh_t *mesh, const uint8_t *broken,
                         const double *positions, const double *velocities,
                         const sf_frags_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_frags_create_mesh: out is NULL");
    *out = NULL;
    if (!mesh || !broken)
        return sf__fail(NULL, SF_EINVAL, "sf_frags_create_mesh: %s is NULL",
                        mesh ? "broken" : "mesh");
    sf_frags_options o;
    int rc = sf__frags_options_load(&o, opts);
    if (rc) return rc;
    size_t n = 0, ne = 0, na = 0, nw = 0;
    const double *xyz = sf_mesh_vertices(mesh, &n);
    const uint32_t *springs = sf_mesh_springs(mesh, &ne);
    const double *area = sf_mesh_node_areas(mesh, &na);
    const double *w = sf_mesh_spring_dual_lengths(mesh, &nw);
    if (!xyz || !springs || !area || !w || na != n || nw != ne)
        return sf__fail(NULL, SF_EINVAL, "sf_frags_create_mesh: mesh arrays are inconsistent");
    double *mass = malloc(n * sizeof *mass), *weight = malloc((ne ? ne : 1) * sizeof *weight);
    if (!mass || !weight) {
        free(mass);
        free(weight);
        return sf__fail(NULL, SF_ENOMEM, "node masses of a mesh with %zu nodes", n);
    }
    double rho_h = o.density * o.thickness;
    for (size_t i = 0; i < n; i++) mass[i] = rho_h * area[i];
    for (size_t e = 0; e < ne; e++) weight[e] = o.thickness * w[e];
    rc = sf__frags_build(out, n, mass, xyz, positions, velocities, ne, springs, broken, weight,
                         &o);
    free(mass);
    free(weight);
    return rc;
}
