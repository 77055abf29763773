/* Shared by sf-impact and sf-pressure: model flags, the run loop with a progress bar,
 * fragments and the JSON summary. Public headers only. */
#ifndef SF_SIM_FLAGS_H
#define SF_SIM_FLAGS_H
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <errno.h>
#include <sys/stat.h>

#include "shellfrag.h"

typedef struct run_cfg {
    sf_mesh_options mesh;
    sf_sim_options sim;
    unsigned long long steps, vtp_every, progress_every;
    const char *out;
    const char *mesh_file; /* --mesh: a mesh saved by sf-mesh --save, instead of building one */
    int mesh_flag_seen;    /* --nodes or --placement given (they conflict with --mesh) */
} run_cfg;

#define SIM_FLAGS_USAGE                                                                     \
    "  --nodes N --seed S --threads T --steps K (exactly K steps) --out DIR [--vtp-every K]\n" \
    "  --eps-c E --cross-section uniform|voronoi --mass voronoi|barycentric\n"                 \
    "  --thresholds common|uniform:W|weibull:M --break all|max --zeta Z --gamma G\n"          \
    "  --bending --thickness H --bend-scale B --theta-c T --dt DT --dt-safety F\n"            \
    "  --stop quiet|tmax --quiet-time Q --t-min T --t-max T --progress K\n"                  \
    "  --placement uniform|mindist[:F] (mesh points: Poisson, or min. distance F)\n"          \
    "  --mesh FILE (a mesh saved by sf-mesh --save, instead of --nodes and --placement)\n"

/* FNV-1a of the final state's bytes (positions, velocities, broken flags): two runs
 * print the same exactly when they end bitwise alike (1 and 2 threads must). */
static unsigned long long state_fnv(const sf_sim_t *sim)
{
    const size_t n = sf_sim_n_nodes(sim), ne = sf_sim_n_springs(sim);
    const unsigned char *part[3] = {(const unsigned char *)sf_sim_positions(sim, NULL),
                                    (const unsigned char *)sf_sim_velocities(sim, NULL),
                                    sf_sim_broken(sim, NULL)};
    const size_t len[3] = {3 * n * sizeof(double), 3 * n * sizeof(double), ne};
    unsigned long long h = 1469598103934665603ull;
    for (int k = 0; k < 3; k++)
        for (size_t i = 0; i < len[k]; i++) h = (h ^ part[k][i]) * 1099511628211ull;
    return h;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int fail(const char *what, int rc)
{
    fprintf(stderr, "%s: %s: %s\n", what, sf_strerror(rc), sf_last_error());
    return 1;
}

static int num(const char *s, double *out)
{
    char *end;
    *out = strtod(s, &end);
    return end != s && *end == 0;
}

/* Parse one common flag at argv[*i]. Returns 1 if taken, 0 if unknown, -1 if bad (with
 * a message naming the value and what is accepted; the library checks the ranges of
 * the model's numbers and names them). */
static int sim_flag(run_cfg *c, int argc, char **argv, int *i)
{
    const char *f = argv[*i], *a = *i + 1 < argc ? argv[*i + 1] : NULL;
    double x = 0;
    if (!strcmp(f, "--bending")) { c->sim.bending = 1; return 1; }
    if (!a) a = ""; /* the last argument: a flag without its value is reported below */
    int isnum = num(a, &x), ok = isnum;
    const char *need = "a number";
    if (!strcmp(f, "--nodes")) {
        ok = isnum && x >= 4 && x <= 4294967295.0 && x == (double)(uint32_t)x;
        need = "an integer >= 4";
        c->mesh.n_points = ok ? (uint32_t)x : 0;
        c->mesh_flag_seen = 1;
    } else if (!strcmp(f, "--seed")) { /* exact 64-bit: sweep seeds exceed 2^53 */
        char *end;
        unsigned long long sd = strtoull(a, &end, 10);
        ok = end != a && *end == 0 && a[0] != '-';
        need = "an integer >= 0";
        c->mesh.seed = c->sim.seed = (uint64_t)sd;
    }
    else if (!strcmp(f, "--threads")) {
        ok = isnum && x >= 0 && x <= 65535; /* the cast below needs a bound */
        need = "a count from 0 to 65535 (0: all cores)";
        c->sim.threads = ok ? (uint32_t)x : 0;
    } else if (!strcmp(f, "--steps") || !strcmp(f, "--vtp-every") || !strcmp(f, "--progress")) {
        const int steps = !strcmp(f, "--steps");
        ok = isnum && x >= steps && x <= 1e18;
        need = steps ? "a count from 1 to 1e18" : "a count from 0 to 1e18";
        unsigned long long *k = steps ? &c->steps
                                : !strcmp(f, "--vtp-every") ? &c->vtp_every : &c->progress_every;
        *k = ok ? (unsigned long long)x : 0;
    }
    else if (!strcmp(f, "--out")) { ok = *a != 0; need = "a directory"; c->out = a; }
    else if (!strcmp(f, "--mesh")) { ok = *a != 0; need = "a mesh file"; c->mesh_file = a; }
    else if (!strcmp(f, "--eps-c")) c->sim.eps_c = x;
    else if (!strcmp(f, "--zeta")) c->sim.zeta = x;
    else if (!strcmp(f, "--gamma")) c->sim.gamma = x;
    else if (!strcmp(f, "--thickness")) c->sim.thickness = x;
    else if (!strcmp(f, "--bend-scale")) c->sim.bend_scale = x;
    else if (!strcmp(f, "--theta-c")) c->sim.theta_c = x;
    else if (!strcmp(f, "--dt")) c->sim.dt = x;
    else if (!strcmp(f, "--dt-safety")) c->sim.dt_safety = x;
    else if (!strcmp(f, "--quiet-time")) c->sim.quiet_time = x;
    else if (!strcmp(f, "--t-min")) c->sim.t_min = x;
    else if (!strcmp(f, "--t-max")) c->sim.t_max = x;
    else if (!strcmp(f, "--cross-section")) {
        ok = !strcmp(a, "uniform") || !strcmp(a, "voronoi");
        need = "uniform or voronoi";
        c->sim.cross_section = strcmp(a, "voronoi") ? SF_CROSS_SECTION_UNIFORM : SF_CROSS_SECTION_VORONOI;
    } else if (!strcmp(f, "--mass")) {
        ok = !strcmp(a, "voronoi") || !strcmp(a, "barycentric");
        need = "voronoi or barycentric";
        c->sim.mass_rule = strcmp(a, "barycentric") ? SF_MASS_VORONOI : SF_MASS_BARYCENTRIC;
    } else if (!strcmp(f, "--break")) {
        ok = !strcmp(a, "all") || !strcmp(a, "max");
        need = "all or max";
        c->sim.break_rule = strcmp(a, "max") ? SF_BREAK_ALL : SF_BREAK_MOST_STRAINED;
    } else if (!strcmp(f, "--stop")) {
        ok = !strcmp(a, "quiet") || !strcmp(a, "tmax");
        need = "quiet or tmax";
        c->sim.stop_rule = strcmp(a, "tmax") ? SF_STOP_QUIET : SF_STOP_TMAX;
    } else if (!strcmp(f, "--placement")) {
        ok = 1;
        c->mesh_flag_seen = 1;
        need = "uniform, mindist or mindist:F";
        if (!strcmp(a, "uniform")) c->mesh.placement = SF_PLACEMENT_UNIFORM;
        else if (!strcmp(a, "mindist")) c->mesh.placement = SF_PLACEMENT_MINDIST;
        else if (!strncmp(a, "mindist:", 8) && num(a + 8, &x)) {
            c->mesh.placement = SF_PLACEMENT_MINDIST;
            c->mesh.min_dist_frac = x;
        } else ok = 0;
    } else if (!strcmp(f, "--thresholds")) {
        ok = 1;
        need = "common, uniform:W or weibull:M";
        if (!strcmp(a, "common")) c->sim.threshold_rule = SF_THRESHOLD_COMMON;
        else if (!strncmp(a, "uniform:", 8) && num(a + 8, &x)) {
            c->sim.threshold_rule = SF_THRESHOLD_UNIFORM;
            c->sim.threshold_width = x;
        } else if (!strncmp(a, "weibull:", 8) && num(a + 8, &x)) {
            c->sim.threshold_rule = SF_THRESHOLD_WEIBULL;
            c->sim.weibull_modulus = x;
        } else ok = 0;
    } else return 0;
    (*i)++;
    if (!ok) fprintf(stderr, "%s %s: need %s\n", f, *a ? a : "(missing)", need);
    return ok ? 1 : -1;
}

/* A driver's own flag f with value a (may be NULL): the message for an unknown flag or
 * a value that is not a number (the caller then prints the usage). */
static inline void flag_error(const char *prog, const char *f, const char *a, int known)
{
    if (!known) fprintf(stderr, "%s: unknown flag %s\n", prog, f);
    else fprintf(stderr, "%s: %s %s: need a number\n", prog, f, a && *a ? a : "(missing)");
}

static int bar(const sf_progress *p, void *user)
{
    int w = 40, k = p->fraction >= 0 ? (int)(p->fraction * w) : 0;
    (void)user;
    fprintf(stderr, "\r[%.*s%*s] %3d%% t=%.3f broken=%llu", k, "########################################",
            w - k, "", (int)(100 * (p->fraction >= 0 ? p->fraction : 0)), p->time,
            (unsigned long long)p->broken);
    return 0;
}

/* Build mesh and simulation, run (K steps or until relaxed), find fragments, write the
 * output directory and print one JSON line. Returns the exit status. */
static int run_and_report(run_cfg *c, const char *name)
{
    double t0 = now_s();
    sf_mesh_t *mesh = NULL;
    sf_sim_t *sim = NULL;
    if (c->mesh_file && c->mesh_flag_seen) {
        fprintf(stderr, "%s: --mesh %s gives the mesh: --nodes and --placement are not "
                        "accepted with it\n", name, c->mesh_file);
        return 2;
    }
    int rc = c->mesh_file ? sf_mesh_load(&mesh, c->mesh_file) : sf_mesh_create(&mesh, &c->mesh);
    if (rc) return fail(c->mesh_file ? "sf_mesh_load" : "sf_mesh_create", rc);
    if ((rc = sf_sim_create(&sim, mesh, &c->sim))) { sf_mesh_free(mesh); return fail("sf_sim_create", rc); }
    unsigned long long every = c->progress_every ? c->progress_every : (c->steps ? c->steps / 50 + 1 : 200);
    if ((rc = sf_sim_set_progress(sim, every, bar, NULL))) return fail("sf_sim_set_progress", rc);
    if (c->out && mkdir(c->out, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "%s: cannot create %s: %s\n", name, c->out, strerror(errno));
        return 1;
    }
    if (c->out && (rc = sf_sim_set_output(sim, c->out, c->vtp_every, every)))
        return fail("sf_sim_set_output", rc);
    double ts = now_s();
    rc = c->steps ? sf_sim_step(sim, c->steps) : sf_sim_run(sim);
    double tstep = now_s() - ts;
    fprintf(stderr, "\n");
    if (rc) return fail(name, rc);
    size_t n = sf_sim_n_nodes(sim), ne = sf_sim_n_springs(sim), ne2;
    const uint32_t *springs = sf_mesh_springs(mesh, &ne2);
    const double *w = sf_mesh_spring_dual_lengths(mesh, NULL);
    double *weight = malloc(sizeof *weight * ne);
    if (!weight) return fail("malloc", SF_ENOMEM);
    for (size_t e = 0; e < ne; e++) weight[e] = c->sim.thickness * w[e];
    sf_frags_t *fr = NULL;
    rc = sf_frags_create_graph(&fr, n, sf_sim_masses(sim, NULL), sf_mesh_vertices(mesh, NULL),
                               sf_sim_positions(sim, NULL), sf_sim_velocities(sim, NULL), ne,
                               springs, sf_sim_broken(sim, NULL), weight, NULL);
    free(weight);
    if (rc) return fail("sf_frags_create_graph", rc);
    sf_frags_summary fs;
    fs.struct_size = sizeof fs;
    if ((rc = sf_frags_get_summary(fr, &fs))) return fail("sf_frags_get_summary", rc);
    if (c->out) {
        char path[4096];
        snprintf(path, sizeof path, "%s/fragments.csv", c->out);
        if ((rc = sf_frags_write_csv(fr, path))) return fail("sf_frags_write_csv", rc);
        snprintf(path, sizeof path, "%s/final.vtp", c->out);
        if ((rc = sf_sim_write_vtp(sim, path, sf_frags_node_fragment(fr, NULL), n)))
            return fail("sf_sim_write_vtp", rc);
    }
    sf_sim_energy e;
    e.struct_size = sizeof e;
    if ((rc = sf_sim_get_energy(sim, &e))) return fail("sf_sim_get_energy", rc);
    double ein = e.input + e.pressure_work;
    printf("{\"program\":\"%s\",\"nodes\":%zu,\"springs\":%zu,\"broken\":%zu,\"steps\":%llu,"
           "\"dt\":%.6g,\"t_end\":%.6g,\"energy_in\":%.9g,\"energy_balance_error\":%.3g,"
           "\"fragments\":%u,\"dust\":%u,\"mmax_frac\":%.6g,\"m2nd_frac\":%.6g,\"mavg\":%.6g,"
           "\"threads\":%u,\"state_fnv\":\"%016llx\",\"mem_bytes_per_node\":%.1f,"
           "\"ns_per_spring_step\":%.4g,\"wall_s\":%.3f}\n",
           name, n, ne, sf_sim_n_broken(sim), (unsigned long long)sf_sim_steps(sim), sf_sim_dt(sim),
           sf_sim_time(sim), ein, ein > 0 ? e.balance_error / ein : 0.0, fs.n_fragments, fs.n_dust,
           fs.mmax_frac, fs.m2nd_frac, fs.mavg, c->sim.threads, state_fnv(sim),
           (double)sf_sim_memory_bytes(sim) / (double)n,
           1e9 * tstep / ((double)sf_sim_steps(sim) * (double)ne + 1e-300), now_s() - t0);
    sf_frags_free(fr);
    sf_sim_free(sim);
    sf_mesh_free(mesh);
    return 0;
}

static int defaults(run_cfg *c)
{
    memset(c, 0, sizeof *c);
    int rc = SF_MESH_OPTIONS_DEFAULT(&c->mesh);
    if (!rc) rc = SF_SIM_OPTIONS_DEFAULT(&c->sim);
    return rc ? fail("options", rc) : 0;
}
#endif
