/* sf-sweep: a control parameter (v0 or p0) times R realizations, one result file each.
 *   sf-sweep --load impact|pressure --values A:B:K[:log]|v1,v2,... --realizations R
 *            --nodes N --seed S --out DIR [--workers W] [model flags of sf-impact/sf-pressure]
 * Re-running the same command skips finished realizations (resume after a kill). Workers
 * are forked processes; built with MPI (make MPI=1) the ranks share the jobs, rank 0
 * handing them out (sf_sweep_sched.h). Prints one JSON line and writes DIR/
 * order_parameters.csv, realizations.csv, fm.csv and collapse.csv. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <sys/stat.h>

#include "sf_sim_flags.h"
#include "sf_sweep_sched.h"

static int usage(void)
{
    fprintf(stderr, "usage: sf-sweep --load impact|pressure --values A:B:K[:log]|v1,v2,...\n"
                    "  --realizations R --nodes N --seed S --out DIR [--workers W]\n"
                    "  [--wall --wall-speed V --wall-gap G --wall-stiffness K] [--v0 V (pressure)]\n"
                    "  [--mode all|intact|pulse:T] [--dust-max-nodes D] [--bootstrap B]\n"
                    SIM_FLAGS_USAGE);
    return 2;
}

/* Corrupt files are reported and set aside (the job runs again); foreign ones stop us. */
static void report(const char *path, int32_t st, const char *why, void *user)
{
    char bad[4200];
    (void)user;
    fprintf(stderr, "sf-sweep: %s result file: %s\n",
            st == SF_SWEEP_FILE_CORRUPT ? "corrupt" : "foreign", why);
    snprintf(bad, sizeof bad, "%s.bad", path);
    if (st == SF_SWEEP_FILE_CORRUPT && rename(path, bad) == 0)
        fprintf(stderr, "sf-sweep: moved to %s\n", bad);
}

static void jnum(const char *key, double x)
{
    printf(x == x ? ",\"%s\":%.9g" : ",\"%s\":null", key, x);
}

/* Parse the flags into c and so; returns the worker count, or 0 for a usage error. */
static int parse(int argc, char **argv, run_cfg *c, sf_sweep_options *so, double *v, size_t *nv)
{
    int workers = 1;
    for (int i = 1; i < argc; i++) {
        int r = sim_flag(c, argc, argv, &i);
        double x = 0;
        const char *f = argv[i], *a = i + 1 < argc ? argv[i + 1] : "";
        if (r < 0) return 0;
        if (r > 0) continue;
        if (!strcmp(f, "--wall")) { c->sim.wall = 1; continue; }
        if (!strcmp(f, "--load") && (!strcmp(a, "impact") || !strcmp(a, "pressure")))
            so->load = strcmp(a, "impact") ? SF_SWEEP_PRESSURE : SF_SWEEP_IMPACT;
        else if (!strcmp(f, "--values")) {
            if (sf_sweep_parse_values(a, v, 4096, nv) != SF_OK) return 0;
        } else if (!strcmp(f, "--mode")) {
            if (!strcmp(a, "all")) c->sim.pressure_mode = SF_PRESSURE_ALL;
            else if (!strcmp(a, "intact")) c->sim.pressure_mode = SF_PRESSURE_INTACT;
            else if (!strncmp(a, "pulse:", 6) && num(a + 6, &x) && x > 0) {
                c->sim.pressure_mode = SF_PRESSURE_PULSE;
                c->sim.pulse_duration = x;
            } else return 0;
        } else if (!num(a, &x)) return 0;
        else if (!strcmp(f, "--realizations") && x >= 1 && x < 4e9) so->n_realizations = (uint32_t)x;
        else if (!strcmp(f, "--workers") && x >= 1 && x <= 1024) workers = (int)x;
        else if (!strcmp(f, "--dust-max-nodes") && x >= 1) so->dust_max_nodes = (uint32_t)x;
        else if (!strcmp(f, "--bootstrap") && x >= 1) so->n_bootstrap = (uint32_t)x;
        else if (!strcmp(f, "--wall-speed")) c->sim.wall_speed = x;
        else if (!strcmp(f, "--wall-gap")) c->sim.wall_gap = x;
        else if (!strcmp(f, "--wall-stiffness")) c->sim.wall_stiffness = x;
        else if (!strcmp(f, "--v0") && so->load == SF_SWEEP_PRESSURE) c->sim.v0 = x;
        else return 0;
        i++;
    }
    if (c->mesh_file) { /* each realization has its own seed, so its own mesh */
        fprintf(stderr, "sf-sweep: --mesh %s: not accepted (a sweep builds one mesh per "
                        "realization from its seed)\n", c->mesh_file);
        return 0;
    }
    if (!*nv || !so->n_realizations || !c->out || c->steps || c->vtp_every) return 0;
    so->n_nodes = c->mesh.n_points;
    so->base_seed = c->mesh.seed;
    so->placement = c->mesh.placement;
    so->min_dist_frac = c->mesh.min_dist_frac;
    return workers;
}

int main(int argc, char **argv)
{
    run_cfg c;
    sf_sweep_options so;
    double values[4096], t0 = now_s();
    size_t nv = 0, n = 0;
    int workers, rank = 0, size = 1, failed = 0, rc;
    if (defaults(&c) || SF_SWEEP_OPTIONS_DEFAULT(&so)) return 1;
    (void)run_and_report; /* shared with sf-impact; not used here */
    (void)bar;
    so.n_realizations = 0;
    if (!(workers = parse(argc, argv, &c, &so, values, &nv))) return usage();
    sf_sweep_t *sw = NULL;
    if ((rc = sf_sweep_create(&sw, &so, &c.sim, values, nv))) return fail("sf-sweep", rc);
    size_t jobs = sf_sweep_n_jobs(sw);
    uint32_t *todo = malloc(jobs * sizeof *todo);
    int32_t *status = malloc(jobs * sizeof *status);
    sf_sweep_counts before, after;
    sf_sweep_summary s;
    memset(&before, 0, sizeof before);
    memset(&s, 0, sizeof s);
    before.struct_size = sizeof before;
    s.struct_size = sizeof s;
    after = before;
    if (!todo || !status || jobs > 0x7fffffff) return fail("sf-sweep", SF_ENOMEM);
#ifdef SF_USE_MPI
    int mpi = mpi_launched();
    if (mpi) {
        MPI_Init(&argc, &argv);
        MPI_Comm_rank(MPI_COMM_WORLD, &rank);
        MPI_Comm_size(MPI_COMM_WORLD, &size);
    }
#endif
    unsigned threads = c.sim.threads ? c.sim.threads : size > 1 || workers > 1; /* 1 per job */
    if (rank == 0) {
        if (mkdir(c.out, 0777) != 0 && errno != EEXIST) {
            fprintf(stderr, "sf-sweep: cannot create %s: %s\n", c.out, strerror(errno));
            failed = -1;
        } else if ((rc = sf_sweep_scan(sw, c.out, NULL, status, jobs, report, NULL, &before)))
            failed = -fail("sf-sweep: scan", rc);
        else if (before.foreign) {
            fprintf(stderr, "sf-sweep: %s holds %llu result files of another sweep (other "
                    "options or values): use another --out\n", c.out, (unsigned long long)before.foreign);
            failed = -1;
        }
        for (size_t j = 0; j < jobs && !failed; j++)
            if (status[j] != SF_SWEEP_FILE_OK) todo[n++] = (uint32_t)j;
    }
#ifdef SF_USE_MPI
    if (size > 1) failed += run_mpi(sw, c.out, todo, n, rank, size, threads);
    if (mpi) MPI_Finalize();
#endif
    if (rank != 0) return 0;
    if (failed < 0) return 1;
    if (size == 1 && workers > 1) failed = run_pool(sw, c.out, todo, n, workers, threads);
    else if (size == 1)
        for (size_t j = 0; j < n; j++) failed += run_one(sw, c.out, todo[j], threads, NULL, NULL);
    sf_ensemble_t *ens = NULL;
    if ((rc = sf_sweep_ensemble_create(sw, &ens)) ||
        (rc = sf_sweep_scan(sw, c.out, ens, NULL, 0, report, NULL, &after)))
        return fail("sf-sweep: collect", rc);
    if (after.ok && (rc = sf_sweep_analyse(sw, ens, c.out, &s))) return fail("sf-sweep: analyse", rc);
    int imp = so.load == SF_SWEEP_IMPACT;
    printf("{\"program\":\"sf-sweep\",\"load\":\"%s\",\"nodes\":%u,\"values\":%zu,\"realizations\":%u,"
           "\"jobs\":%zu,\"done\":%llu,\"missing\":%llu,\"corrupt\":%llu,\"failed\":%d,\"hash\":\"%016llx\"",
           imp ? "impact" : "pressure", so.n_nodes, nv, so.n_realizations, jobs,
           (unsigned long long)after.ok, (unsigned long long)after.missing,
           (unsigned long long)(before.corrupt + after.corrupt), failed,
           (unsigned long long)sf_sweep_hash(sw));
    const char *key[] = {imp ? "E_c" : "P_c", imp ? "E_c_err" : "P_c_err", "alpha_mmax",
                         "alpha_mmax_err", "beta_mmax", "beta_mmax_err", "gamma_mavg",
                         "gamma_mavg_err", "gamma_mavg_below", "gamma_mavg_below_err",
                         "delta_collapse", "delta_collapse_err"};
    const double val[] = {s.xc, s.xc_err, s.alpha_mmax, s.alpha_mmax_err, s.beta_mmax,
                          s.beta_mmax_err, s.gamma_mavg, s.gamma_mavg_err, s.gamma_mavg_below,
                          s.gamma_mavg_below_err, s.delta_collapse, s.delta_collapse_err};
    for (int i = 0; i < 12; i++) jnum(key[i], after.ok ? val[i] : NAN);
    printf(",\"critical_fit\":\"%s\",\"collapse_fit\":\"%s\",\"ran\":%zu,\"ranks\":%d,"
           "\"workers\":%d,\"cpu_s\":%.3f,\"wall_s\":%.3f}\n",
           after.ok ? sf_strerror(s.critical_status) : "no data",
           after.ok ? sf_strerror(s.collapse_status) : "no data", n, size,
           size > 1 ? size : workers, after.wall_seconds, now_s() - t0);
    sf_ensemble_free(ens);
    sf_sweep_free(sw);
    free(todo);
    free(status);
    return failed || after.missing ? 1 : 0;
}
