/* Defaults and validation of sf_breakup_options. */
#include "sf_breakup_internal.h"

/* The first released layout ends after fit_s_large_max. */
#define BREAKUP_OPTIONS_V1_SIZE (offsetof(sf_breakup_options, fit_s_large_max) + sizeof(double))
_Static_assert(sizeof(sf_breakup_options) == 152, "ABI: sf_breakup_options layout of 0.1.0");
_Static_assert(sizeof(sf_breakup_results) == 168, "ABI: sf_breakup_results layout of 0.1.0");

static const sf_breakup_options breakup_defaults = {
    .struct_size = sizeof(sf_breakup_options),
    .generations = 30,
    .n_initial = 3000,
    .seed = 1,
    .p = 0.6372803136596311, /* 2^-0.65: tau = 1.35, the measured impact exponent */
    .aspect_ratio = 20.0,
    .m0 = 1.0,
    .side_rule = SF_BREAKUP_SIDE_PROPORTIONAL,
    .initial_mass = SF_BREAKUP_MASS_UNIFORM,
    .mode = SF_BREAKUP_MODE_FULL,
    .n_threads = 0,
    .max_memory = (uint64_t)1 << 30,
    .m_bins_per_octave = 1,
    .rg_bins_per_octave = 4,
    .s_bins_per_octave = 1,
};

int sf_breakup_options_default(sf_breakup_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, BREAKUP_OPTIONS_V1_SIZE, sizeof *opts,
                               &breakup_defaults, "sf_breakup_options");
}

/* A window is (0, 0) for automatic or 0 < lo < hi < inf; a single 0 bound is automatic. */
static int check_window(double lo, double hi, const char *name)
{
    int lo_ok = lo == 0 || (lo > 0 && sf__finite(lo));
    int hi_ok = hi == 0 || (hi > 0 && sf__finite(hi));
    if (!lo_ok || !hi_ok || (lo > 0 && hi > 0 && !(lo < hi)))
        return sf__fail(NULL, SF_EINVAL,
                        "%s window [%g, %g], need 0 (automatic) or finite 0 < min < max", name,
                        lo, hi);
    return SF_OK;
}

int sf__breakup_options_load(sf_breakup_options *out, const sf_breakup_options *user)
{
    int rc = sf__options_load(out, user, BREAKUP_OPTIONS_V1_SIZE, sizeof *out,
                              &breakup_defaults, "sf_breakup_options");
    if (rc) return rc;
    if (!(out->p > 0 && out->p <= 1))
        return sf__fail(NULL, SF_EINVAL, "p=%g, need 0 < p <= 1", out->p);
    if (!(out->aspect_ratio >= 1 && out->aspect_ratio <= 1e15))
        return sf__fail(NULL, SF_EINVAL, "aspect_ratio=%g, need 1 <= r <= 1e15",
                        out->aspect_ratio);
    if (!(out->m0 > 0) || !sf__finite(out->m0) || !(out->m0 >= 1e-250 && out->m0 <= 1e250))
        return sf__fail(NULL, SF_EINVAL, "m0=%g, need finite 1e-250 <= m0 <= 1e250", out->m0);
    if (out->generations > SF__BK_GMAX)
        return sf__fail(NULL, SF_EINVAL, "generations=%u, need 0..%d", out->generations,
                        SF__BK_GMAX);
    if (out->n_initial < 1 || out->n_initial > ((uint64_t)1 << 52))
        return sf__fail(NULL, SF_EINVAL, "n_initial=%llu, need 1..2^52",
                        (unsigned long long)out->n_initial);
    if (out->side_rule != SF_BREAKUP_SIDE_PROPORTIONAL && out->side_rule != SF_BREAKUP_SIDE_EQUAL)
        return sf__fail(NULL, SF_EINVAL, "side_rule=%d, need 0 (proportional) or 1 (equal)",
                        (int)out->side_rule);
    if (out->initial_mass != SF_BREAKUP_MASS_UNIFORM && out->initial_mass != SF_BREAKUP_MASS_FIXED)
        return sf__fail(NULL, SF_EINVAL, "initial_mass=%d, need 0 (uniform) or 1 (fixed)",
                        (int)out->initial_mass);
    if (out->mode != SF_BREAKUP_MODE_FULL && out->mode != SF_BREAKUP_MODE_STREAM)
        return sf__fail(NULL, SF_EINVAL, "mode=%d, need 0 (full) or 1 (stream)", (int)out->mode);
    if (out->n_threads < 0 || out->n_threads > 1024)
        return sf__fail(NULL, SF_EINVAL, "n_threads=%d, need 0..1024", (int)out->n_threads);
    if (out->max_memory == 0)
        return sf__fail(NULL, SF_EINVAL, "max_memory=0, need > 0 bytes");
    if (out->m_bins_per_octave < 1 || out->m_bins_per_octave > 64)
        return sf__fail(NULL, SF_EINVAL, "m_bins_per_octave=%u, need 1..64",
                        out->m_bins_per_octave);
    if (out->rg_bins_per_octave < 1 || out->rg_bins_per_octave > 64)
        return sf__fail(NULL, SF_EINVAL, "rg_bins_per_octave=%u, need 1..64",
                        out->rg_bins_per_octave);
    if (out->flags != 0)
        return sf__fail(NULL, SF_EINVAL, "sf_breakup_options.flags=%u, need 0", out->flags);
    if (out->s_bins_per_octave < 1 || out->s_bins_per_octave > 64)
        return sf__fail(NULL, SF_EINVAL, "s_bins_per_octave=%u, need 1..64",
                        out->s_bins_per_octave);
    if ((rc = check_window(out->fit_m_min, out->fit_m_max, "fit_m"))) return rc;
    if ((rc = check_window(out->fit_rg_min, out->fit_rg_max, "fit_rg"))) return rc;
    if ((rc = check_window(out->fit_s_small_min, out->fit_s_small_max, "fit_s_small"))) return rc;
    if ((rc = check_window(out->fit_s_large_min, out->fit_s_large_max, "fit_s_large"))) return rc;
    return SF_OK;
}
