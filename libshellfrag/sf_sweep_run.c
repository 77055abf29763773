/* Running one job of a sweep and reading a directory of result files back. */
#include <stdio.h>
#include <stdlib.h>

#include "sf_sweep_internal.h"

static char *join_path(const char *dir, uint32_t k, uint32_t r)
{
    char name[64];
    size_t n;
    if (sf_sweep_result_name(k, r, name, sizeof name, &n) != SF_OK) return NULL;
    size_t len = strlen(dir) + 1 + n + 1;
    char *p = malloc(len);
    if (p) snprintf(p, len, "%s/%s", dir, name);
    return p;
}

/* Fragments with the simulation's own node masses (they follow mass_rule) and fracture
 * weights h * w_e, as the sf-impact and sf-pressure drivers compute them. */
static int fragments(const sf_mesh_t *mesh, const sf_sim_t *sim, const sf_sim_options *so,
                     const sf_frags_options *fo, sf_frags_t **fr)
{
    size_t n = sf_sim_n_nodes(sim), ne = 0, nw = 0;
    const uint32_t *springs = sf_mesh_springs(mesh, &ne);
    const double *w = sf_mesh_spring_dual_lengths(mesh, &nw);
    if (!springs || !w || ne != nw || ne != sf_sim_n_springs(sim))
        return sf__fail(NULL, SF_EINTERNAL, "sf_sweep_run_job: mesh has %zu springs, simulation "
                        "%zu", ne, sf_sim_n_springs(sim));
    double *weight = malloc((ne ? ne : 1) * sizeof *weight);
    if (!weight) return sf__fail(NULL, SF_ENOMEM, "sf_sweep_run_job: no memory for %zu springs", ne);
    for (size_t e = 0; e < ne; e++) weight[e] = so->thickness * w[e];
    int rc = sf_frags_create_graph(fr, n, sf_sim_masses(sim, NULL), sf_mesh_vertices(mesh, NULL),
                                   sf_sim_positions(sim, NULL), sf_sim_velocities(sim, NULL), ne,
                                   springs, sf_sim_broken(sim, NULL), weight, fo);
    free(weight);
    return rc;
}

int sf_sweep_run_job(const sf_sweep_t *sw, uint32_t k, uint32_t r, const char *dir,
                     uint32_t threads, sf_progress_fn progress, uint64_t every, void *user,
                     sf_sweep_result_t **out)
{
    if (out) *out = NULL;
    if (!sw) return sf__fail(NULL, SF_EINVAL, "sf_sweep_run_job: sw is NULL");
    if (k >= sw->n_values || r >= sw->opts.n_realizations)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_run_job: (k, r) = (%u, %u), need k < %zu and "
                        "r < %u", k, r, sw->n_values, sw->opts.n_realizations);
    double t0 = sf__wall_seconds();
    uint64_t seed = sf_sweep_seed(sw->opts.base_seed, k, r);
    sf_mesh_options mo;
    int rc = SF_MESH_OPTIONS_DEFAULT(&mo);
    if (rc) return rc;
    mo.n_points = sw->opts.n_nodes;
    mo.seed = seed;
    mo.radius = sw->opts.radius;
    mo.placement = sw->opts.placement;
    mo.min_dist_frac = sw->opts.min_dist_frac;
    sf_sim_options so = sw->sim;
    so.seed = seed;
    if (threads) so.threads = threads;
    if (sw->opts.load == SF_SWEEP_IMPACT) so.v0 = sw->values[k];
    else so.p0 = sw->values[k];
    sf_frags_options fo;
    if ((rc = SF_FRAGS_OPTIONS_DEFAULT(&fo))) return rc;
    fo.density = so.density;
    fo.thickness = so.thickness;
    fo.dust_max_nodes = sw->opts.dust_max_nodes;

    sf_mesh_t *mesh = NULL;
    sf_sim_t *sim = NULL;
    sf_frags_t *fr = NULL;
    sf_sweep_result_t *res = NULL;
    char *path = NULL;
    if ((rc = sf_mesh_create(&mesh, &mo))) goto done;
    if ((rc = sf_sim_create(&sim, mesh, &so))) goto done;
    if (progress && every && (rc = sf_sim_set_progress(sim, every, progress, user))) goto done;
    if ((rc = sf_sim_run(sim))) goto done;
    if ((rc = fragments(mesh, sim, &so, &fo, &fr))) goto done;
    if ((rc = sf_sweep_result_create(&res, sw, k, r, fr, sim, sf__wall_seconds() - t0)))
        goto done;
    if (dir) {
        path = join_path(dir, k, r);
        if (!path) {
            rc = sf__fail(NULL, SF_ENOMEM, "sf_sweep_run_job: no memory for a path");
            goto done;
        }
        if ((rc = sf_sweep_result_save(res, path))) goto done;
    }
done:
    free(path);
    sf_frags_free(fr);
    sf_sim_free(sim);
    sf_mesh_free(mesh);
    if (!rc && out) *out = res;
    else sf_sweep_result_free(res);
    return rc;
}

int sf_sweep_ensemble_create(const sf_sweep_t *sw, sf_ensemble_t **out)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sweep_ensemble_create: out is NULL");
    *out = NULL;
    if (!sw) return sf__fail(NULL, SF_EINVAL, "sf_sweep_ensemble_create: sw is NULL");
    sf_ensemble_options eo;
    int rc = SF_ENSEMBLE_OPTIONS_DEFAULT(&eo);
    if (rc) return rc;
    eo.dust_max_nodes = sw->opts.dust_max_nodes;
    eo.keep_fragments = 1;
    return sf_ensemble_create(out, &eo);
}

static void report_file(sf_sweep_report_fn fn, void *user, const char *path, int32_t st,
                        const char *why)
{
    if (fn) fn(path, st, why, user);
}

int sf_sweep_scan(const sf_sweep_t *sw, const char *dir, sf_ensemble_t *ens, int32_t *status,
                  size_t cap, sf_sweep_report_fn report, void *user, sf_sweep_counts *counts)
{
    if (!sw || !dir)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_scan: %s is NULL", !sw ? "sw" : "dir");
    size_t jobs = sf_sweep_n_jobs(sw);
    if (status && cap < jobs)
        return sf__fail(NULL, SF_ERANGE, "sf_sweep_scan: cap=%zu, need >= %zu jobs", cap, jobs);
    if (counts && counts->struct_size != sizeof *counts)
        return sf__fail(NULL, SF_EVERSION, "sf_sweep_scan: counts struct_size=%u, need %zu",
                        counts->struct_size, sizeof *counts);
    sf_sweep_counts c;
    memset(&c, 0, sizeof c);
    c.struct_size = sizeof c;
    c.jobs = jobs;
    int rc = SF_OK;
    for (size_t j = 0; j < jobs && !rc; j++) {
        uint32_t k = (uint32_t)(j % sw->n_values), r = (uint32_t)(j / sw->n_values);
        char *path = join_path(dir, k, r);
        if (!path) {
            rc = sf__fail(NULL, SF_ENOMEM, "sf_sweep_scan: no memory for a path");
            break;
        }
        sf_sweep_result_t *res = NULL;
        int lrc = sf_sweep_result_load(&res, path);
        int32_t st;
        if (lrc == SF_ENOTFOUND) {
            st = SF_SWEEP_FILE_MISSING;
            c.missing++;
        } else if (lrc == SF_ENOMEM) {
            rc = lrc;
            st = SF_SWEEP_FILE_MISSING;
        } else if (lrc) {
            st = SF_SWEEP_FILE_CORRUPT;
            c.corrupt++;
            report_file(report, user, path, st, sf_last_error());
        } else if (sf_sweep_result_match(sw, res, k, r) != SF_SWEEP_FILE_OK) {
            st = SF_SWEEP_FILE_FOREIGN;
            c.foreign++;
            char why[256];
            snprintf(why, sizeof why, "'%s': result of configuration %016llx (k=%u, r=%u, value "
                     "%g), this sweep is %016llx with value %g", path,
                     (unsigned long long)res->rec.config_hash, res->rec.value_index,
                     res->rec.realization, res->rec.value, (unsigned long long)sw->hash,
                     sw->values[k]);
            report_file(report, user, path, st, why);
        } else {
            st = SF_SWEEP_FILE_OK;
            c.ok++;
            c.wall_seconds += res->rec.wall_seconds;
            if (ens && !sf_ensemble_contains(ens, sw->controls[k], r)) {
                rc = sf_sweep_result_add(sw, res, ens);
                if (!rc) c.added++;
            }
        }
        if (status) status[j] = st;
        sf_sweep_result_free(res);
        free(path);
    }
    if (counts) *counts = c;
    return rc;
}
