/* Sweep definitions: options, the value list, seed derivation, the configuration hash
 * and job numbering (sf_sweep.h). */
#include <stdio.h>
#include <stdlib.h>

#include "sf_sweep_internal.h"

/* 0.1.0 had 48 bytes (up to hist_base); placement, mesh_flags and min_dist_frac were
 * appended later, and callers built against the shorter layout get their defaults */
#define SWEEP_OPTIONS_V1_SIZE 48
_Static_assert(sizeof(sf_sweep_options) == 64, "ABI: sf_sweep_options layout");
_Static_assert(sizeof(sf_sweep_record) == 104, "ABI: sf_sweep_record layout of 0.1.0");
_Static_assert(sizeof(sf_sweep_counts) == 64, "ABI: sf_sweep_counts layout of 0.1.0");
_Static_assert(sizeof(sf_sweep_summary) == 128, "ABI: sf_sweep_summary layout of 0.1.0");

static const sf_sweep_options sweep_defaults = {
    .struct_size = sizeof(sf_sweep_options),
    .load = SF_SWEEP_IMPACT,
    .n_nodes = 2000,
    .n_realizations = 10,
    .base_seed = 1,
    .radius = 1.0,
    .dust_max_nodes = 1,
    .n_bootstrap = 200,
    .hist_base = 2.0,
    .placement = SF_PLACEMENT_MINDIST,
    .mesh_flags = 0,
    .min_dist_frac = 0.3, /* as sf_mesh_options */
};

int sf_sweep_options_default(sf_sweep_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, SWEEP_OPTIONS_V1_SIZE,
                               sizeof(sf_sweep_options), &sweep_defaults, "sf_sweep_options");
}

uint64_t sf_sweep_seed(uint64_t base_seed, uint32_t k, uint32_t r)
{
    /* (k, r) -> one 64-bit word is injective, mix64 is a bijection and so is the xor with
     * a constant: distinct jobs of one sweep always get distinct seeds. */
    uint64_t s = sf__mix64(sf__mix64(base_seed) ^ sf__mix64(((uint64_t)r << 32) | k));
    return s ? s : 1; /* gsl's mt19937 maps seed 0 to its default seed */
}


static uint64_t hash_u64(uint64_t h, uint64_t v) { return sf__fnv1a64(h, &v, sizeof v); }
static uint64_t hash_f64(uint64_t h, double v) { return sf__fnv1a64(h, &v, sizeof v); }

/* Every model option except those set per job (seed, the swept field) and threads
 * (results do not depend on it), so that results of one configuration are recognised. */
static uint64_t config_hash(const sf_sweep_options *o, const sf_sim_options *sim)
{
    sf_sim_options c = *sim;
    c.threads = 0;
    c.seed = 0;
    if (o->load == SF_SWEEP_IMPACT) c.v0 = 0;
    else c.p0 = 0;
    /* where a pressure acts does not matter when there is none: hashed as in 0.1.0
     * (whose default was ALL), so impact results keep their hash across that default */
    if (o->load == SF_SWEEP_IMPACT && c.p0 == 0) {
        c.pressure_mode = SF_PRESSURE_ALL;
        c.pulse_duration = 0;
    }
    static const char tag[] = "libshellfrag sweep configuration 1";
    uint64_t h = sf__fnv1a64(SF__FNV1A64_OFFSET, tag, sizeof tag);
    h = sf__fnv1a64(h, &c, sizeof c);
    h = hash_u64(h, (uint64_t)(uint32_t)o->load);
    h = hash_u64(h, o->n_nodes);
    h = hash_f64(h, o->radius);
    h = hash_u64(h, o->base_seed);
    /* the mesh placement only when it is not the mesh of 0.1.0 (minimum distance 0.5,
     * then the only one): result files written before these fields existed keep their
     * hash, whatever the default placement is now */
    if (o->placement != SF_PLACEMENT_MINDIST || o->min_dist_frac != 0.5) {
        h = hash_u64(h, (uint64_t)(uint32_t)o->placement);
        h = hash_f64(h, o->placement == SF_PLACEMENT_MINDIST ? o->min_dist_frac : 0.0);
    }
    return sf__mix64(h);
}

uint64_t sf__sweep_job_key(const sf_sweep_t *sw, uint32_t k, uint32_t r)
{
    uint64_t h = hash_u64(SF__FNV1A64_OFFSET, sw->hash);
    h = hash_f64(h, sw->values[k]);
    h = hash_u64(h, ((uint64_t)r << 32) | k);
    h = hash_u64(h, sf_sweep_seed(sw->opts.base_seed, k, r));
    return sf__mix64(h);
}

static int check_options(const sf_sweep_options *o)
{
    const char *w = "sf_sweep_create";
    if (o->load != SF_SWEEP_IMPACT && o->load != SF_SWEEP_PRESSURE)
        return sf__fail(NULL, SF_EINVAL, "%s: load=%d, need 0 (impact) or 1 (pressure)", w,
                        (int)o->load);
    if (o->n_nodes < 4)
        return sf__fail(NULL, SF_EINVAL, "%s: n_nodes=%u, need >= 4", w, o->n_nodes);
    if (o->n_realizations < 1)
        return sf__fail(NULL, SF_EINVAL, "%s: n_realizations=0, need >= 1", w);
    if (!sf__finite(o->radius) || o->radius <= 0)
        return sf__fail(NULL, SF_EINVAL, "%s: radius=%g, need finite > 0", w, o->radius);
    if (o->dust_max_nodes < 1)
        return sf__fail(NULL, SF_EINVAL, "%s: dust_max_nodes=0, need >= 1", w);
    if (o->n_bootstrap < 1)
        return sf__fail(NULL, SF_EINVAL, "%s: n_bootstrap=0, need >= 1", w);
    if (o->placement != SF_PLACEMENT_UNIFORM && o->placement != SF_PLACEMENT_MINDIST)
        return sf__fail(NULL, SF_EINVAL, "%s: placement=%d, need 0 (uniform) or 1 (mindist)", w,
                        (int)o->placement);
    if (o->mesh_flags != 0)
        return sf__fail(NULL, SF_EINVAL, "%s: mesh_flags=%u, need 0", w, o->mesh_flags);
    if (!sf__finite(o->min_dist_frac) || o->min_dist_frac <= 0 || o->min_dist_frac > 0.8)
        return sf__fail(NULL, SF_EINVAL, "%s: min_dist_frac=%g, need in (0, 0.8]", w,
                        o->min_dist_frac);
    if (!sf__finite(o->hist_base) || o->hist_base <= 1)
        return sf__fail(NULL, SF_EINVAL, "%s: hist_base=%g, need finite > 1", w, o->hist_base);
    return SF_OK;
}

static int check_values(const double *v, size_t n)
{
    if (!v) return sf__fail(NULL, SF_EINVAL, "sf_sweep_create: values is NULL");
    if (n == 0 || n > 0xffffffffu)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_create: n_values=%zu, need 1..4294967295", n);
    for (size_t i = 0; i < n; i++) {
        if (!sf__finite(v[i]) || v[i] < 0)
            return sf__fail(NULL, SF_EINVAL, "sf_sweep_create: values[%zu]=%g, need finite >= 0",
                            i, v[i]);
        for (size_t j = 0; j < i; j++)
            if (v[j] == v[i])
                return sf__fail(NULL, SF_EINVAL,
                                "sf_sweep_create: values[%zu]=%g repeats values[%zu]", i, v[i],
                                j);
    }
    return SF_OK;
}

/* The model options are checked by building a simulation on a small mesh now, so that a
 * bad option fails here rather than in every job. dt is left automatic in the probe: its
 * stability limit depends on the mesh size. */
static int probe_model(const sf_sweep_options *o, const sf_sim_options *sim, double vmax)
{
    sf_mesh_options mo;
    int rc = SF_MESH_OPTIONS_DEFAULT(&mo);
    if (rc) return rc;
    mo.n_points = 32;
    mo.radius = o->radius;
    mo.placement = o->placement;
    mo.min_dist_frac = o->min_dist_frac;
    sf_mesh_t *mesh = NULL;
    rc = sf_mesh_create(&mesh, &mo);
    if (rc) return rc;
    sf_sim_options so = *sim;
    so.dt = 0;
    so.threads = 1;
    if (o->load == SF_SWEEP_IMPACT) so.v0 = vmax;
    else so.p0 = vmax;
    sf_sim_t *s = NULL;
    rc = sf_sim_create(&s, mesh, &so);
    sf_sim_free(s);
    sf_mesh_free(mesh);
    return rc;
}

int sf_sweep_create(sf_sweep_t **out, const sf_sweep_options *opts, const sf_sim_options *sim,
                    const double *values, size_t n_values)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sweep_create: out is NULL");
    *out = NULL;
    sf_sweep_options o;
    int rc = sf__options_load(&o, opts, SWEEP_OPTIONS_V1_SIZE, sizeof o, &sweep_defaults, "sf_sweep_options");
    if (rc) return rc;
    sf_sim_options sdef, s;
    rc = SF_SIM_OPTIONS_DEFAULT(&sdef);
    if (rc) return rc;
    rc = sf__options_load(&s, sim, sizeof s, sizeof s, &sdef, "sf_sim_options");
    if (rc) return rc;
    if ((rc = check_options(&o)) || (rc = check_values(values, n_values))) return rc;
    if (n_values > SIZE_MAX / o.n_realizations)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_create: %zu values x %u realizations "
                        "overflow the job count", n_values, o.n_realizations);
    double vmax = 0;
    for (size_t i = 0; i < n_values; i++) vmax = values[i] > vmax ? values[i] : vmax;
    if ((rc = probe_model(&o, &s, vmax))) return rc;

    sf_sweep_t *sw = calloc(1, sizeof *sw);
    double *v = malloc(2 * n_values * sizeof *v);
    if (!sw || !v) {
        free(sw);
        free(v);
        return sf__fail(NULL, SF_ENOMEM, "sf_sweep_create: no memory for %zu values", n_values);
    }
    sw->opts = o;
    sw->sim = s;
    sw->n_values = n_values;
    sw->values = v;
    sw->controls = v + n_values;
    /* E0 = M v0^2 / 2 with the nominal mass M = 4 pi R^2 rho h of the shell. */
    double mass = 4.0 * M_PI * o.radius * o.radius * s.density * s.thickness;
    for (size_t i = 0; i < n_values; i++) {
        v[i] = values[i];
        sw->controls[i] =
            o.load == SF_SWEEP_IMPACT ? 0.5 * mass * values[i] * values[i] : values[i];
    }
    for (size_t i = 0; i < n_values; i++)
        for (size_t j = 0; j < i; j++)
            if (sw->controls[i] == sw->controls[j]) {
                sf_sweep_free(sw);
                return sf__fail(NULL, SF_EINVAL,
                                "sf_sweep_create: values[%zu] and values[%zu] give the same "
                                "control %g",
                                j, i, sw->controls[i]);
            }
    sw->hash = config_hash(&o, &s);
    *out = sw;
    return SF_OK;
}

void sf_sweep_free(sf_sweep_t *sw)
{
    if (!sw) return;
    free(sw->values);
    free(sw);
}

uint64_t sf_sweep_hash(const sf_sweep_t *sw) { return sw ? sw->hash : 0; }

size_t sf_sweep_n_values(const sf_sweep_t *sw) { return sw ? sw->n_values : 0; }

size_t sf_sweep_n_jobs(const sf_sweep_t *sw)
{
    return sw ? sw->n_values * (size_t)sw->opts.n_realizations : 0;
}

double sf_sweep_value(const sf_sweep_t *sw, size_t k)
{
    return sw && k < sw->n_values ? sw->values[k] : NAN;
}

double sf_sweep_control(const sf_sweep_t *sw, size_t k)
{
    return sw && k < sw->n_values ? sw->controls[k] : NAN;
}

int sf_sweep_job(const sf_sweep_t *sw, size_t job, uint32_t *k, uint32_t *r)
{
    if (!sw || !k || !r)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_job: %s is NULL", !sw ? "sw" : !k ? "k" : "r");
    if (job >= sf_sweep_n_jobs(sw))
        return sf__fail(NULL, SF_ERANGE, "sf_sweep_job: job=%zu, need < %zu", job,
                        sf_sweep_n_jobs(sw));
    *k = (uint32_t)(job % sw->n_values);
    *r = (uint32_t)(job / sw->n_values);
    return SF_OK;
}

int sf_sweep_result_name(uint32_t k, uint32_t r, char *buf, size_t cap, size_t *n_out)
{
    if (!n_out) return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_name: n_out is NULL");
    char tmp[64];
    int n = snprintf(tmp, sizeof tmp, "res_v%04u_r%04u.sfr", k, r);
    *n_out = (size_t)n;
    if (!buf || cap <= (size_t)n)
        return sf__fail(NULL, SF_ERANGE, "sf_sweep_result_name: cap=%zu, need >= %d", cap, n + 1);
    memcpy(buf, tmp, (size_t)n + 1);
    return SF_OK;
}

int sf_sweep_parse_values(const char *spec, double *buf, size_t cap, size_t *n_out)
{
    if (n_out) *n_out = 0;
    if (!spec || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_parse_values: %s is NULL",
                        !spec ? "spec" : "n_out");
    double a, b, k;
    char tail[8] = "", extra;
    int got = sscanf(spec, "%lf:%lf:%lf%c", &a, &b, &k, &extra);
    if (got >= 3) {
        int geometric = 0;
        if (got == 4 && (sscanf(spec, "%*f:%*f:%*f:%7s%c", tail, &extra) != 1 ||
                         strcmp(tail, "log") != 0))
            return sf__fail(NULL, SF_EINVAL, "sf_sweep_parse_values: '%s', need A:B:K or "
                            "A:B:K:log", spec);
        geometric = got == 4;
        if (!sf__finite(a) || !sf__finite(b) || !(k >= 1) || k > 4294967295.0 ||
            k != floor(k) || (geometric && !(a > 0 && b > 0)))
            return sf__fail(NULL, SF_EINVAL, "sf_sweep_parse_values: '%s', need finite A, B "
                            "(> 0 for log) and an integer K >= 1", spec);
        size_t n = (size_t)k;
        *n_out = n;
        if (!buf || cap < n)
            return sf__fail(NULL, SF_ERANGE, "sf_sweep_parse_values: %zu values, cap=%zu", n,
                            cap);
        for (size_t i = 0; i < n; i++) {
            double t = n > 1 ? (double)i / (double)(n - 1) : 0;
            buf[i] = geometric ? a * pow(b / a, t) : a + (b - a) * t;
        }
        if (n > 1) buf[n - 1] = b; /* exact end point */
        return SF_OK;
    }
    size_t n = 0;
    for (int pass = 0; pass < 2; pass++) { /* count and check, then copy */
        n = 0;
        for (const char *p = spec;; n++) {
            char *end;
            double x = strtod(p, &end);
            if (end == p || (*end && *end != ',') || !sf__finite(x))
                return sf__fail(NULL, SF_EINVAL, "sf_sweep_parse_values: '%s': item %zu is not "
                                "a finite number (need A:B:K[:log] or v1,v2,...)", spec, n + 1);
            if (pass) buf[n] = x;
            if (!*end) break;
            p = end + 1;
        }
        *n_out = n + 1;
        if (!buf || cap < n + 1)
            return sf__fail(NULL, SF_ERANGE, "sf_sweep_parse_values: %zu values, cap=%zu",
                            n + 1, cap);
    }
    return SF_OK;
}
