/* Defaults and validation of sf_frags_options. */
#include "sf_frags_internal.h"

#define FRAGS_OPTIONS_V1_SIZE (offsetof(sf_frags_options, thickness) + sizeof(double))
_Static_assert(sizeof(sf_frags_options) == 32, "ABI: sf_frags_options layout of 0.1.0");
_Static_assert(sizeof(sf_frags_summary) == 88, "ABI: sf_frags_summary layout of 0.1.0");

static const sf_frags_options frags_defaults = {
    .struct_size = sizeof(sf_frags_options),
    .include_largest = 0,
    .dust_max_nodes = 1,
    .flags = 0,
    .density = 1.0,
    .thickness = 1.0,
};

int sf_frags_options_default(sf_frags_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, FRAGS_OPTIONS_V1_SIZE, sizeof *opts,
                               &frags_defaults, "sf_frags_options");
}

int sf__frags_options_load(sf_frags_options *out, const sf_frags_options *user)
{
    int rc = sf__options_load(out, user, FRAGS_OPTIONS_V1_SIZE, sizeof *out, &frags_defaults,
                              "sf_frags_options");
    if (rc) return rc;
    if (out->include_largest > 1)
        return sf__fail(NULL, SF_EINVAL, "include_largest=%u, need 0 or 1", out->include_largest);
    if (out->dust_max_nodes < 1)
        return sf__fail(NULL, SF_EINVAL, "dust_max_nodes=%u, need >= 1", out->dust_max_nodes);
    if (out->flags != 0)
        return sf__fail(NULL, SF_EINVAL, "sf_frags_options.flags=%u, need 0", out->flags);
    if (!(out->density > 0) || !sf__finite(out->density))
        return sf__fail(NULL, SF_EINVAL, "density=%g, need a finite value > 0", out->density);
    if (!(out->thickness > 0) || !sf__finite(out->thickness))
        return sf__fail(NULL, SF_EINVAL, "thickness=%g, need a finite value > 0",
                        out->thickness);
    return SF_OK;
}
