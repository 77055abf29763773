/* Defaults and validation of the statistics options structs; result struct sizes. */
#include "sf_stats_internal.h"

_Static_assert(sizeof(sf_hist_options) == 48, "ABI: sf_hist_options layout of 0.1.0");
_Static_assert(sizeof(sf_powerlaw_options) == 40, "ABI: sf_powerlaw_options layout of 0.1.0");
_Static_assert(sizeof(sf_critical_options) == 40, "ABI: sf_critical_options layout of 0.1.0");
_Static_assert(sizeof(sf_ls_fit) == 40, "ABI: sf_ls_fit layout of 0.1.0");
_Static_assert(sizeof(sf_powerlaw_fit) == 80, "ABI: sf_powerlaw_fit layout of 0.1.0");
_Static_assert(sizeof(sf_cutoff_fit) == 56, "ABI: sf_cutoff_fit layout of 0.1.0");
_Static_assert(sizeof(sf_critical_fit) == 72, "ABI: sf_critical_fit layout of 0.1.0");
_Static_assert(sizeof(sf_collapse_fit) == 32, "ABI: sf_collapse_fit layout of 0.1.0");

#define V1(type, last) (offsetof(type, last) + sizeof(((type *)0)->last))

static const sf_hist_options hist_defaults = {
    .struct_size = sizeof(sf_hist_options),
    .base = 1.189207115002721, /* 2^(1/4) */
    .n_realizations = 1.0,
};
static const sf_powerlaw_options powerlaw_defaults = {
    .struct_size = sizeof(sf_powerlaw_options),
    .max_candidates = 100,
    .seed = 1,
    .min_tail = 50,
};
static const sf_critical_options critical_defaults = {
    .struct_size = sizeof(sf_critical_options),
    .side = SF_CRITICAL_ABOVE,
    .n_bootstrap = 200,
    .seed = 1,
};

int sf_hist_options_default(sf_hist_options *o, size_t size)
{
    return sf__options_default(o, size, V1(sf_hist_options, n_realizations), sizeof *o,
                               &hist_defaults, "sf_hist_options");
}
int sf_powerlaw_options_default(sf_powerlaw_options *o, size_t size)
{
    return sf__options_default(o, size, V1(sf_powerlaw_options, flags), sizeof *o,
                               &powerlaw_defaults, "sf_powerlaw_options");
}
int sf_critical_options_default(sf_critical_options *o, size_t size)
{
    return sf__options_default(o, size, V1(sf_critical_options, xc_hi), sizeof *o,
                               &critical_defaults, "sf_critical_options");
}

int sf__hist_options_load(sf_hist_options *o, const sf_hist_options *user)
{
    int rc = sf__options_load(o, user, V1(sf_hist_options, n_realizations), sizeof *o,
                              &hist_defaults, "sf_hist_options");
    if (rc) return rc;
    if (!sf__finite(o->lo) || !sf__finite(o->hi) || (o->lo > 0 && o->hi > 0 && !(o->hi > o->lo)))
        return sf__fail(NULL, SF_EINVAL, "histogram lo=%g hi=%g, need finite and lo < hi",
                        o->lo, o->hi);
    if (!(o->base > 1.0) || !(o->base <= 1e6))
        return sf__fail(NULL, SF_EINVAL, "histogram base=%g, need 1 < base <= 1e6", o->base);
    if (!sf__finite(o->dust_mass) || o->dust_mass < 0)
        return sf__fail(NULL, SF_EINVAL, "dust_mass=%g, need finite and >= 0", o->dust_mass);
    if (!(o->n_realizations > 0) || !sf__finite(o->n_realizations))
        return sf__fail(NULL, SF_EINVAL, "n_realizations=%g, need finite and > 0",
                        o->n_realizations);
    if (o->flags) return sf__fail(NULL, SF_EINVAL, "sf_hist_options.flags=%u, need 0", o->flags);
    return SF_OK;
}

int sf__powerlaw_options_load(sf_powerlaw_options *o, const sf_powerlaw_options *user)
{
    int rc = sf__options_load(o, user, V1(sf_powerlaw_options, flags), sizeof *o,
                              &powerlaw_defaults, "sf_powerlaw_options");
    if (rc) return rc;
    if (o->discrete > 1)
        return sf__fail(NULL, SF_EINVAL, "discrete=%u, need 0 or 1", o->discrete);
    if (!sf__finite(o->xmin))
        return sf__fail(NULL, SF_EINVAL, "xmin=%g, need finite (<= 0: automatic)", o->xmin);
    if (o->min_tail < 2)
        return sf__fail(NULL, SF_EINVAL, "min_tail=%u, need >= 2", o->min_tail);
    if (o->max_candidates == 1 || o->max_candidates == 2 || o->max_candidates == 3)
        return sf__fail(NULL, SF_EINVAL, "max_candidates=%u, need 0 (all) or >= 4",
                        o->max_candidates);
    if (o->flags)
        return sf__fail(NULL, SF_EINVAL, "sf_powerlaw_options.flags=%u, need 0", o->flags);
    return SF_OK;
}

int sf__critical_options_load(sf_critical_options *o, const sf_critical_options *user)
{
    int rc = sf__options_load(o, user, V1(sf_critical_options, xc_hi), sizeof *o,
                              &critical_defaults, "sf_critical_options");
    if (rc) return rc;
    if (o->side < -1 || o->side > 1)
        return sf__fail(NULL, SF_EINVAL, "side=%d, need 1 (above), -1 (below) or 0 (both)",
                        (int)o->side);
    if (!sf__finite(o->xc_lo) || !sf__finite(o->xc_hi) ||
        ((o->xc_lo != 0 || o->xc_hi != 0) && !(o->xc_hi > o->xc_lo)))
        return sf__fail(NULL, SF_EINVAL, "xc bracket [%g, %g], need finite lo < hi (or both 0)",
                        o->xc_lo, o->xc_hi);
    if (o->flags)
        return sf__fail(NULL, SF_EINVAL, "sf_critical_options.flags=%u, need 0", o->flags);
    return SF_OK;
}

int sf__result_size_check(uint32_t size, size_t v1, size_t cur, const char *what)
{
    if (size < v1 || size > cur)
        return sf__fail(NULL, SF_EVERSION, "%s struct_size=%u unsupported, need %zu..%zu", what,
                        size, v1, cur);
    return SF_OK;
}
