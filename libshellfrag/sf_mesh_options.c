/* Defaults and validation of sf_mesh_options. */
#include "sf_mesh_internal.h"

/* The first released layout ends after point_tolerance. */
#define MESH_OPTIONS_V1_SIZE (offsetof(sf_mesh_options, point_tolerance) + sizeof(double))
_Static_assert(sizeof(sf_mesh_options) == 48, "ABI: sf_mesh_options layout of 0.1.0");

static const sf_mesh_options mesh_defaults = {
    .struct_size = sizeof(sf_mesh_options),
    .n_points = 23000,
    .seed = 1,
    .radius = 1.0,
    .placement = SF_PLACEMENT_MINDIST,
    .flags = 0,
    .min_dist_frac = 0.3, /* the reproduction study's choice (sf_mesh.h) */
    .point_tolerance = 1e-9,
};

int sf_mesh_options_default(sf_mesh_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, MESH_OPTIONS_V1_SIZE, sizeof *opts,
                               &mesh_defaults, "sf_mesh_options");
}

int sf__mesh_options_load(sf_mesh_options *out, const sf_mesh_options *user)
{
    int rc = sf__options_load(out, user, MESH_OPTIONS_V1_SIZE, sizeof *out, &mesh_defaults,
                              "sf_mesh_options");
    if (rc) return rc;
    if (out->n_points < 4)
        return sf__fail(NULL, SF_EINVAL, "n_points=%u, need >= 4", out->n_points);
    if (!(out->radius > 0) || !sf__finite(out->radius))
        return sf__fail(NULL, SF_EINVAL, "radius=%g, need a finite value > 0", out->radius);
    if (out->placement != SF_PLACEMENT_UNIFORM && out->placement != SF_PLACEMENT_MINDIST)
        return sf__fail(NULL, SF_EINVAL, "placement=%d, need 0 (uniform) or 1 (mindist)",
                        (int)out->placement);
    if (out->placement == SF_PLACEMENT_MINDIST &&
        (!(out->min_dist_frac > 0) || !(out->min_dist_frac <= 0.8)))
        return sf__fail(NULL, SF_EINVAL, "min_dist_frac=%g, need 0 < min_dist_frac <= 0.8",
                        out->min_dist_frac);
    if (!(out->point_tolerance > 0) || !(out->point_tolerance < 0.1))
        return sf__fail(NULL, SF_EINVAL, "point_tolerance=%g, need 0 < point_tolerance < 0.1",
                        out->point_tolerance);
    if (out->flags != 0)
        return sf__fail(NULL, SF_EINVAL, "sf_mesh_options.flags=%u, need 0", out->flags);
    return SF_OK;
}
