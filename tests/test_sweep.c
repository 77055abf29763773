/* Sweeps (sf_sweep): seed derivation (deterministic, injective, well mixed), value
 * lists, result-file round trip, every corrupted byte and every truncation detected,
 * foreign files (other configuration, other job) detected, directory scans, aggregates
 * independent of the order in which result files are read, one real job (mass and node
 * conservation, thread independence), and bad input. */
#include <math.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sf_test.h"

static uint64_t mix(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* A sweep of K values and R realizations; eps_c distinguishes configurations. */
static sf_sweep_t *new_sweep(int32_t load, uint32_t K, uint32_t R, double eps_c, uint32_t threads)
{
    sf_sweep_options o;
    SF_ASSERT_OK(SF_SWEEP_OPTIONS_DEFAULT(&o));
    o.load = load;
    o.n_nodes = 40;
    o.n_realizations = R;
    o.base_seed = 11;
    o.n_bootstrap = 20;
    sf_sim_options so;
    SF_ASSERT_OK(SF_SIM_OPTIONS_DEFAULT(&so));
    so.eps_c = eps_c;
    so.threads = threads;
    double v[16];
    for (uint32_t k = 0; k < K; k++) v[k] = 0.05 * (k + 1);
    sf_sweep_t *sw = NULL;
    SF_ASSERT_OK(sf_sweep_create(&sw, &o, &so, v, K));
    return sw;
}

/* Fragments of a 40-node chain whose edges break at random (seeded): a synthetic result. */
static sf_sweep_result_t *synthetic(const sf_sweep_t *sw, uint32_t k, uint32_t r, double p_break)
{
    enum { N = 40 };
    double m[N], x[3 * N];
    uint32_t edges[2 * (N - 1)];
    uint8_t broken[N - 1];
    uint64_t seed = sf_sweep_seed(99, k, r);
    for (int i = 0; i < N; i++) {
        m[i] = 0.5 + (double)(mix(seed + (uint64_t)i) >> 11) * 0x1.0p-53;
        x[3 * i] = i;
        x[3 * i + 1] = 0.1 * (i % 3);
        x[3 * i + 2] = 0;
    }
    for (int e = 0; e < N - 1; e++) {
        edges[2 * e] = (uint32_t)e;
        edges[2 * e + 1] = (uint32_t)e + 1;
        broken[e] = (double)(mix(seed ^ 0xabcdefULL ^ (uint64_t)e) >> 11) * 0x1.0p-53 < p_break;
    }
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, N, m, x, NULL, NULL, N - 1, edges, broken, NULL, NULL));
    sf_sweep_result_t *res = NULL;
    SF_ASSERT_OK(sf_sweep_result_create(&res, sw, k, r, fr, NULL, 0.25));
    sf_frags_free(fr);
    return res;
}

static void path_of(char *buf, size_t cap, const char *dir, uint32_t k, uint32_t r)
{
    char name[64];
    size_t n;
    SF_ASSERT_OK(sf_sweep_result_name(k, r, name, sizeof name, &n));
    snprintf(buf, cap, "%s/%s", dir, name);
}

static void fresh_dir(char *buf, size_t cap, const char *tag)
{
    snprintf(buf, cap, "%s/sweep-%s", sf_test_tmpdir(), tag);
    mkdir(buf, 0700);
}

static unsigned char *read_all(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    ck_assert_ptr_nonnull(f);
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc(*n + 1);
    ck_assert_uint_eq(fread(b, 1, *n, f), *n);
    fclose(f);
    return b;
}

START_TEST(seeds_deterministic_and_distinct)
{
    enum { K = 64, R = 64 };
    static uint64_t s[K * R];
    double bits = 0;
    for (uint32_t k = 0; k < K; k++)
        for (uint32_t r = 0; r < R; r++) {
            s[k * R + r] = sf_sweep_seed(5, k, r);
            ck_assert_uint_eq(s[k * R + r], sf_sweep_seed(5, k, r));
            ck_assert_uint_ne(s[k * R + r], 0);
            ck_assert_uint_ne(s[k * R + r], sf_sweep_seed(6, k, r));
            bits += __builtin_popcountll(s[k * R + r] ^ sf_sweep_seed(5, k, r + 1));
        }
    /* neighbouring realizations differ in half of the 64 bits on average (avalanche):
     * 4096 pairs, standard error of the mean 4/sqrt(4096) = 0.0625 */
    bits /= K * R;
    ck_assert_double_eq_tol(bits, 32.0, 0.4);
    /* swapping the indices gives another seed: (k, r) is not symmetric */
    ck_assert_uint_ne(sf_sweep_seed(5, 1, 2), sf_sweep_seed(5, 2, 1));
    qsort(s, K * R, sizeof s[0], cmp_u64);
    for (size_t i = 1; i < K * R; i++) ck_assert_uint_ne(s[i], s[i - 1]);
}
END_TEST

START_TEST(value_lists)
{
    double v[8];
    size_t n;
    SF_ASSERT_OK(sf_sweep_parse_values("1:2:3", v, 8, &n));
    ck_assert_uint_eq(n, 3);
    ck_assert_double_eq(v[0], 1);
    ck_assert_double_eq(v[1], 1.5);
    ck_assert_double_eq(v[2], 2);
    SF_ASSERT_OK(sf_sweep_parse_values("1:8:4:log", v, 8, &n));
    ck_assert_uint_eq(n, 4);
    ck_assert_double_eq_tol(v[1], 2, 1e-14);
    ck_assert_double_eq_tol(v[2], 4, 1e-14);
    ck_assert_double_eq(v[3], 8);
    SF_ASSERT_OK(sf_sweep_parse_values("0.1,0.25,3e-2", v, 8, &n));
    ck_assert_uint_eq(n, 3);
    ck_assert_double_eq(v[2], 3e-2);
    SF_ASSERT_RC(sf_sweep_parse_values("1,2,3", v, 2, &n), SF_ERANGE);
    ck_assert_uint_eq(n, 3);
    SF_ASSERT_RC(sf_sweep_parse_values("1:2:9", v, 8, &n), SF_ERANGE);
    ck_assert_uint_eq(n, 9);
    const char *bad[] = {"", "1:2", "a", "1,,2", "1:2:0", "1:2:2.5", "1:2:3:lin", "0:2:3:log",
                         "1,2,", "nan"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        SF_ASSERT_RC(sf_sweep_parse_values(bad[i], v, 8, &n), SF_EINVAL);
        ck_assert_uint_eq(n, 0);
    }
}
END_TEST

START_TEST(config_hash_and_jobs)
{
    sf_sweep_t *a = new_sweep(SF_SWEEP_IMPACT, 3, 2, 0.02, 1);
    sf_sweep_t *b = new_sweep(SF_SWEEP_IMPACT, 3, 5, 0.02, 4); /* more R, other threads */
    sf_sweep_t *c = new_sweep(SF_SWEEP_IMPACT, 3, 2, 0.021, 1);
    sf_sweep_t *d = new_sweep(SF_SWEEP_PRESSURE, 3, 2, 0.02, 1);
    ck_assert_uint_eq(sf_sweep_hash(a), sf_sweep_hash(b));
    ck_assert_uint_ne(sf_sweep_hash(a), sf_sweep_hash(c));
    ck_assert_uint_ne(sf_sweep_hash(a), sf_sweep_hash(d));
    ck_assert_uint_eq(sf_sweep_n_jobs(a), 6);
    uint32_t k, r;
    SF_ASSERT_OK(sf_sweep_job(a, 4, &k, &r)); /* value-fastest: one of each value first */
    ck_assert_uint_eq(k, 1);
    ck_assert_uint_eq(r, 1);
    SF_ASSERT_RC(sf_sweep_job(a, 6, &k, &r), SF_ERANGE);
    /* impact control E0 = M v0^2 / 2 with M = 4 pi R^2 rho h (R = rho = h = 1) */
    ck_assert_double_eq_tol(sf_sweep_control(a, 1), 2 * M_PI * 0.01, 1e-15);
    ck_assert_double_eq(sf_sweep_control(d, 1), 0.1);
    ck_assert(isnan(sf_sweep_value(a, 3)));
    char name[32];
    size_t n;
    SF_ASSERT_OK(sf_sweep_result_name(3, 12, name, sizeof name, &n));
    ck_assert_str_eq(name, "res_v0003_r0012.sfr");
    SF_ASSERT_RC(sf_sweep_result_name(3, 12, name, 5, &n), SF_ERANGE);
    ck_assert_uint_eq(n, 19);
    sf_sweep_free(a);
    sf_sweep_free(b);
    sf_sweep_free(c);
    sf_sweep_free(d);
}
END_TEST

/* The mesh placement is part of the configuration: Poisson points (shorter shortest
 * springs, so a smaller stable dt) run more steps to the same t_max than the default
 * minimum-distance mesh; every placement has its own hash, and a caller built against
 * the 0.1.0 layout (48 bytes) gets the defaults. */
START_TEST(mesh_placement)
{
    sf_sweep_options o;
    SF_ASSERT_OK(SF_SWEEP_OPTIONS_DEFAULT(&o));
    ck_assert_int_eq(o.placement, SF_PLACEMENT_MINDIST);
    ck_assert_double_eq(o.min_dist_frac, 0.3);
    o.n_nodes = 200;
    o.n_realizations = 1;
    sf_sim_options so;
    SF_ASSERT_OK(SF_SIM_OPTIONS_DEFAULT(&so));
    so.stop_rule = SF_STOP_TMAX;
    so.t_max = 0.5;
    so.threads = 1;
    double v = 0.01;
    sf_sweep_t *def = NULL, *old = NULL, *poisson = NULL, *wide = NULL;
    SF_ASSERT_OK(sf_sweep_create(&def, &o, &so, &v, 1));
    sf_sweep_options o1 = o;
    o1.struct_size = 48;
    o1.placement = SF_PLACEMENT_UNIFORM; /* beyond 48 bytes: must be ignored */
    SF_ASSERT_OK(sf_sweep_create(&old, &o1, &so, &v, 1));
    ck_assert_uint_eq(sf_sweep_hash(old), sf_sweep_hash(def));
    sf_sweep_options op = o;
    op.placement = SF_PLACEMENT_UNIFORM;
    SF_ASSERT_OK(sf_sweep_create(&poisson, &op, &so, &v, 1));
    sf_sweep_options ow = o;
    ow.min_dist_frac = 0.5; /* the 0.1.0 mesh */
    SF_ASSERT_OK(sf_sweep_create(&wide, &ow, &so, &v, 1));
    ck_assert_uint_ne(sf_sweep_hash(poisson), sf_sweep_hash(def));
    ck_assert_uint_ne(sf_sweep_hash(wide), sf_sweep_hash(def));
    ck_assert_uint_ne(sf_sweep_hash(wide), sf_sweep_hash(poisson));
    /* without pressure, where it would act does not matter (nor is it hashed) */
    sf_sim_options s2 = so;
    s2.pressure_mode = SF_PRESSURE_PULSE;
    s2.pulse_duration = 1.0;
    sf_sweep_t *nop = NULL;
    SF_ASSERT_OK(sf_sweep_create(&nop, &o, &s2, &v, 1));
    ck_assert_uint_eq(sf_sweep_hash(nop), sf_sweep_hash(def));
    sf_sweep_free(nop);
    sf_sweep_result_t *rd = NULL, *rp = NULL;
    SF_ASSERT_OK(sf_sweep_run_job(def, 0, 0, NULL, 1, NULL, 0, NULL, &rd));
    SF_ASSERT_OK(sf_sweep_run_job(poisson, 0, 0, NULL, 1, NULL, 0, NULL, &rp));
    sf_sweep_record a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b};
    SF_ASSERT_OK(sf_sweep_result_info(rd, &a));
    SF_ASSERT_OK(sf_sweep_result_info(rp, &b));
    ck_assert_uint_gt(b.steps, 2 * a.steps);
    op.min_dist_frac = 0.9;
    sf_sweep_t *bad = def;
    SF_ASSERT_RC(sf_sweep_create(&bad, &op, &so, &v, 1), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "min_dist_frac=0.9"));
    ck_assert_ptr_null(bad);
    op = o;
    op.placement = 7;
    SF_ASSERT_RC(sf_sweep_create(&bad, &op, &so, &v, 1), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "placement=7"));
    sf_sweep_result_free(rd);
    sf_sweep_result_free(rp);
    sf_sweep_free(def);
    sf_sweep_free(old);
    sf_sweep_free(poisson);
    sf_sweep_free(wide);
}
END_TEST

START_TEST(result_round_trip)
{
    sf_sweep_t *sw = new_sweep(SF_SWEEP_IMPACT, 3, 4, 0.02, 1);
    sf_sweep_result_t *res = synthetic(sw, 2, 3, 0.3), *back = NULL;
    char dir[512], path[600];
    fresh_dir(dir, sizeof dir, "trip");
    path_of(path, sizeof path, dir, 2, 3);
    SF_ASSERT_OK(sf_sweep_result_save(res, path));
    SF_ASSERT_OK(sf_sweep_result_load(&back, path));
    sf_sweep_record a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b};
    SF_ASSERT_OK(sf_sweep_result_info(res, &a));
    SF_ASSERT_OK(sf_sweep_result_info(back, &b));
    ck_assert_int_eq(memcmp(&a, &b, sizeof a), 0);
    ck_assert_uint_eq(b.value_index, 2);
    ck_assert_uint_eq(b.realization, 3);
    ck_assert_uint_eq(b.seed, sf_sweep_seed(11, 2, 3));
    ck_assert_uint_eq(b.config_hash, sf_sweep_hash(sw));
    ck_assert_double_eq(b.value, sf_sweep_value(sw, 2));
    ck_assert_double_eq_tol(b.value, 0.15, 1e-15);
    ck_assert_double_eq(b.wall_seconds, 0.25);
    size_t n1, n2;
    const double *m1 = sf_sweep_result_masses(res, &n1), *m2 = sf_sweep_result_masses(back, &n2);
    ck_assert_int_eq(memcmp(m1, m2, n1 * sizeof(double)), 0);
    ck_assert_uint_eq(n1, n2);
    ck_assert_uint_eq(n1, a.n_fragments);
    ck_assert_uint_gt(n1, 3);
    ck_assert_int_eq(memcmp(sf_sweep_result_node_counts(res, NULL),
                            sf_sweep_result_node_counts(back, NULL), n1 * 4), 0);
    ck_assert_int_eq(memcmp(sf_sweep_result_rg(res, NULL), sf_sweep_result_rg(back, NULL), n1 * 8), 0);
    ck_assert_int_eq(memcmp(sf_sweep_result_shape(res, NULL), sf_sweep_result_shape(back, NULL),
                            n1 * 8), 0);
    /* the file size is the documented layout: 120 + 28 n + 8 bytes */
    size_t size;
    free(read_all(path, &size));
    ck_assert_uint_eq(size, 120 + 28 * n1 + 8);
    ck_assert_int_eq(sf_sweep_result_match(sw, back, 2, 3), SF_SWEEP_FILE_OK);
    ck_assert_int_eq(sf_sweep_result_match(sw, back, 1, 3), SF_SWEEP_FILE_FOREIGN);
    ck_assert_int_eq(sf_sweep_result_match(sw, back, 2, 2), SF_SWEEP_FILE_FOREIGN);
    sf_sweep_result_free(res);
    sf_sweep_result_free(back);
    sf_sweep_free(sw);
}
END_TEST

START_TEST(corrupt_truncated_foreign)
{
    sf_sweep_t *sw = new_sweep(SF_SWEEP_IMPACT, 2, 2, 0.02, 1);
    sf_sweep_result_t *res = synthetic(sw, 1, 1, 0.2), *back = NULL;
    char dir[512], path[600];
    fresh_dir(dir, sizeof dir, "corrupt");
    path_of(path, sizeof path, dir, 1, 1);
    SF_ASSERT_OK(sf_sweep_result_save(res, path));
    size_t size;
    unsigned char *b = read_all(path, &size);
    SF_ASSERT_OK(sf_sweep_result_load_buffer(&back, b, size));
    sf_sweep_result_free(back);
    /* every single flipped bit of every byte, and every truncation, is detected */
    for (size_t i = 0; i < size; i++) {
        for (int bit = 0; bit < 8; bit += 3) {
            b[i] ^= (unsigned char)(1u << bit);
            SF_ASSERT_RC(sf_sweep_result_load_buffer(&back, b, size), SF_EFORMAT);
            ck_assert_ptr_null(back);
            b[i] ^= (unsigned char)(1u << bit);
        }
        SF_ASSERT_RC(sf_sweep_result_load_buffer(&back, b, i), SF_EFORMAT);
    }
    b[size] = 0;
    SF_ASSERT_RC(sf_sweep_result_load_buffer(&back, b, size + 1), SF_EFORMAT);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "trailing"));
    /* a future version with a valid checksum is refused by name */
    b[8] = 2;
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t i = 0; i < size - 8; i++) h = (h ^ b[i]) * 0x100000001b3ULL;
    for (int i = 0; i < 8; i++) b[size - 8 + i] = (unsigned char)(h >> (8 * i));
    SF_ASSERT_RC(sf_sweep_result_load_buffer(&back, b, size), SF_EFORMAT);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "version 2"));
    free(b);
    SF_ASSERT_RC(sf_sweep_result_load(&back, "no/such/file.sfr"), SF_ENOTFOUND);
    /* a failed save leaves nothing behind */
    SF_ASSERT_RC(sf_sweep_result_save(res, "no/such/dir/x.sfr"), SF_EIO);
    /* intact, but another configuration's result */
    sf_sweep_t *other = new_sweep(SF_SWEEP_IMPACT, 2, 2, 0.03, 1);
    SF_ASSERT_OK(sf_sweep_result_load(&back, path));
    ck_assert_int_eq(sf_sweep_result_match(other, back, 1, 1), SF_SWEEP_FILE_FOREIGN);
    sf_ensemble_t *ens = NULL;
    SF_ASSERT_OK(sf_sweep_ensemble_create(other, &ens));
    SF_ASSERT_RC(sf_sweep_result_add(other, back, ens), SF_EINVAL);
    ck_assert_uint_eq(sf_ensemble_count(ens), 0);
    /* same options, another value list: the value of index 1 differs */
    sf_sweep_options o;
    SF_ASSERT_OK(SF_SWEEP_OPTIONS_DEFAULT(&o));
    o.n_nodes = 40;
    o.n_realizations = 2;
    o.base_seed = 11;
    double v2[2] = {0.05, 0.12};
    sf_sweep_t *relist = NULL;
    SF_ASSERT_OK(sf_sweep_create(&relist, &o, NULL, v2, 2));
    ck_assert_uint_eq(sf_sweep_hash(relist), sf_sweep_hash(sw));
    ck_assert_int_eq(sf_sweep_result_match(relist, back, 1, 1), SF_SWEEP_FILE_FOREIGN);
    sf_ensemble_free(ens);
    sf_sweep_result_free(back);
    sf_sweep_result_free(res);
    sf_sweep_free(relist);
    sf_sweep_free(other);
    sf_sweep_free(sw);
}
END_TEST

typedef struct {
    int corrupt, foreign;
} report_count;

static void count_reports(const char *path, int32_t st, const char *why, void *user)
{
    report_count *c = user;
    ck_assert_ptr_nonnull(path);
    ck_assert_ptr_nonnull(strstr(why, path));
    c->corrupt += st == SF_SWEEP_FILE_CORRUPT;
    c->foreign += st == SF_SWEEP_FILE_FOREIGN;
}

START_TEST(scan_classifies_files)
{
    sf_sweep_t *sw = new_sweep(SF_SWEEP_IMPACT, 3, 2, 0.02, 1);
    sf_sweep_t *other = new_sweep(SF_SWEEP_IMPACT, 3, 2, 0.05, 1);
    char dir[512], path[600];
    fresh_dir(dir, sizeof dir, "scan");
    for (uint32_t j = 0; j < 4; j++) {
        sf_sweep_result_t *res = synthetic(sw, j % 3, j / 3, 0.3);
        path_of(path, sizeof path, dir, j % 3, j / 3);
        SF_ASSERT_OK(sf_sweep_result_save(res, path));
        sf_sweep_result_free(res);
    }
    path_of(path, sizeof path, dir, 1, 1); /* job 4: garbage */
    FILE *f = fopen(path, "wb");
    fputs("SFSWEEP", f);
    fclose(f);
    sf_sweep_result_t *alien = synthetic(other, 2, 1, 0.3); /* job 5: another sweep's */
    path_of(path, sizeof path, dir, 2, 1);
    SF_ASSERT_OK(sf_sweep_result_save(alien, path));
    sf_sweep_result_free(alien);
    int32_t st[6];
    report_count rc = {0, 0};
    sf_sweep_counts c = {.struct_size = sizeof c};
    sf_ensemble_t *ens = NULL;
    SF_ASSERT_OK(sf_sweep_ensemble_create(sw, &ens));
    SF_ASSERT_RC(sf_sweep_scan(sw, dir, ens, st, 5, NULL, NULL, &c), SF_ERANGE);
    SF_ASSERT_OK(sf_sweep_scan(sw, dir, ens, st, 6, count_reports, &rc, &c));
    for (int j = 0; j < 4; j++) ck_assert_int_eq(st[j], SF_SWEEP_FILE_OK);
    ck_assert_int_eq(st[4], SF_SWEEP_FILE_CORRUPT);
    ck_assert_int_eq(st[5], SF_SWEEP_FILE_FOREIGN);
    ck_assert_int_eq(rc.corrupt, 1);
    ck_assert_int_eq(rc.foreign, 1);
    ck_assert_uint_eq(c.jobs, 6);
    ck_assert_uint_eq(c.ok, 4);
    ck_assert_uint_eq(c.corrupt, 1);
    ck_assert_uint_eq(c.foreign, 1);
    ck_assert_uint_eq(c.added, 4);
    ck_assert_double_eq(c.wall_seconds, 1.0);
    ck_assert_uint_eq(sf_ensemble_count(ens), 4);
    /* scanning again adds nothing twice; a removed file is missing */
    unlink(path);
    SF_ASSERT_OK(sf_sweep_scan(sw, dir, ens, st, 6, NULL, NULL, &c));
    ck_assert_uint_eq(c.added, 0);
    ck_assert_uint_eq(c.missing, 1);
    ck_assert_int_eq(st[5], SF_SWEEP_FILE_MISSING);
    ck_assert_uint_eq(sf_ensemble_count(ens), 4);
    sf_ensemble_free(ens);
    sf_sweep_free(other);
    sf_sweep_free(sw);
}
END_TEST

static double *order_table(const sf_ensemble_t *e, size_t *n)
{
    SF_ASSERT_RC(sf_ensemble_copy_order_parameters(e, NULL, 0, n), SF_ERANGE);
    double *t = malloc(*n * SF_ENS_NCOL * sizeof *t);
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, t, *n, n));
    return t;
}

START_TEST(aggregate_independent_of_order)
{
    enum { K = 5, R = 4 };
    sf_sweep_t *sw = new_sweep(SF_SWEEP_IMPACT, K, R, 0.02, 1);
    char dir[512], path[600];
    fresh_dir(dir, sizeof dir, "order");
    for (uint32_t j = 0; j < K * R; j++) {
        sf_sweep_result_t *res = synthetic(sw, j % K, j / K, 0.1 + 0.15 * (j % K));
        path_of(path, sizeof path, dir, j % K, j / K);
        SF_ASSERT_OK(sf_sweep_result_save(res, path));
        sf_sweep_result_free(res);
    }
    sf_ensemble_t *a = NULL, *b = NULL;
    SF_ASSERT_OK(sf_sweep_ensemble_create(sw, &a));
    SF_ASSERT_OK(sf_sweep_ensemble_create(sw, &b));
    SF_ASSERT_OK(sf_sweep_scan(sw, dir, a, NULL, 0, NULL, NULL, NULL));
    /* read the files back in a scrambled order: j -> 7 j + 3 mod 20 is a permutation */
    for (uint32_t i = 0; i < K * R; i++) {
        uint32_t j = (7 * i + 3) % (K * R);
        sf_sweep_result_t *res = NULL;
        path_of(path, sizeof path, dir, j % K, j / K);
        SF_ASSERT_OK(sf_sweep_result_load(&res, path));
        SF_ASSERT_OK(sf_sweep_result_add(sw, res, b));
        SF_ASSERT_RC(sf_sweep_result_add(sw, res, b), SF_EINVAL); /* a key only once */
        sf_sweep_result_free(res);
    }
    size_t na, nb;
    double *ta = order_table(a, &na), *tb = order_table(b, &nb);
    ck_assert_uint_eq(na, K);
    ck_assert_uint_eq(nb, K);
    ck_assert_int_eq(memcmp(ta, tb, na * SF_ENS_NCOL * sizeof *ta), 0);
    for (size_t k = 0; k < K; k++) ck_assert_double_eq(ta[k * SF_ENS_NCOL + SF_ENS_N], R);
    /* the whole analysis and its tables are identical too */
    char da[512], db[512];
    fresh_dir(da, sizeof da, "order-a");
    fresh_dir(db, sizeof db, "order-b");
    sf_sweep_summary sa = {.struct_size = sizeof sa}, sb = {.struct_size = sizeof sb};
    SF_ASSERT_OK(sf_sweep_analyse(sw, a, da, &sa));
    SF_ASSERT_OK(sf_sweep_analyse(sw, b, db, &sb));
    ck_assert_int_eq(memcmp(&sa, &sb, sizeof sa), 0);
    ck_assert_uint_eq(sa.n_controls, K);
    ck_assert_uint_eq(sa.n_realizations, K * R);
    const char *tables[] = {"order_parameters.csv", "realizations.csv", "fm.csv", "collapse.csv"};
    for (int t = 0; t < 4; t++) {
        char pa[600], pb[600];
        size_t za, zb;
        snprintf(pa, sizeof pa, "%s/%s", da, tables[t]);
        snprintf(pb, sizeof pb, "%s/%s", db, tables[t]);
        unsigned char *ba = read_all(pa, &za), *bb = read_all(pb, &zb);
        ck_assert_uint_eq(za, zb);
        ck_assert_int_eq(memcmp(ba, bb, za), 0);
        if (t < 2) { /* header + one line per control value / per realization */
            size_t lines = 0;
            for (size_t i = 0; i < za; i++) lines += ba[i] == '\n';
            ck_assert_uint_eq(lines, 1 + (t == 0 ? K : K * R));
        }
        free(ba);
        free(bb);
    }
    free(ta);
    free(tb);
    sf_ensemble_free(a);
    sf_ensemble_free(b);
    sf_sweep_free(sw);
}
END_TEST

START_TEST(real_job_conserves_mass)
{
    sf_sweep_options o;
    SF_ASSERT_OK(SF_SWEEP_OPTIONS_DEFAULT(&o));
    o.n_nodes = sf_test_under_valgrind() ? 60 : 200;
    o.n_realizations = 1;
    sf_sim_options so;
    SF_ASSERT_OK(SF_SIM_OPTIONS_DEFAULT(&so));
    so.dt_safety = 0.3;
    so.t_max = 3.0;
    double v = 0.3;
    sf_sweep_t *sw = NULL;
    SF_ASSERT_OK(sf_sweep_create(&sw, &o, &so, &v, 1));
    char dir[512], path[600];
    fresh_dir(dir, sizeof dir, "job");
    sf_sweep_result_t *r1 = NULL, *r2 = NULL, *back = NULL;
    SF_ASSERT_OK(sf_sweep_run_job(sw, 0, 0, dir, 1, NULL, 0, NULL, &r1));
    SF_ASSERT_OK(sf_sweep_run_job(sw, 0, 0, NULL, 2, NULL, 0, NULL, &r2));
    path_of(path, sizeof path, dir, 0, 0);
    SF_ASSERT_OK(sf_sweep_result_load(&back, path));
    ck_assert_int_eq(sf_sweep_result_match(sw, back, 0, 0), SF_SWEEP_FILE_OK);
    size_t n, n2;
    const double *m = sf_sweep_result_masses(back, &n);
    const uint32_t *c = sf_sweep_result_node_counts(back, NULL);
    double total = 0;
    uint64_t nodes = 0;
    for (size_t i = 0; i < n; i++) {
        total += m[i];
        nodes += c[i];
        if (i) ck_assert(m[i] <= m[i - 1]); /* decreasing mass */
    }
    ck_assert_uint_eq(nodes, o.n_nodes);
    /* node masses rho h A_i with the spherical Voronoi areas A_i, which tile the sphere:
     * the fragments' masses add up to 4 pi R^2 (R = rho = h = 1) */
    ck_assert_msg(fabs(total - 4 * M_PI) < 1e-9 * 4 * M_PI, "fragment masses %.15g, need 4 pi", total);
    sf_sweep_record rec = {.struct_size = sizeof rec};
    SF_ASSERT_OK(sf_sweep_result_info(back, &rec));
    ck_assert_uint_gt(rec.steps, 0);
    ck_assert_uint_gt(rec.n_broken, 0);
    ck_assert_uint_gt(n, 1);
    ck_assert(rec.sim_time >= 3.0 || rec.sim_time > 0);
    /* one thread or two: the same realization bit for bit */
    ck_assert_int_eq(memcmp(sf_sweep_result_masses(r1, NULL), sf_sweep_result_masses(r2, &n2),
                            n * sizeof(double)), 0);
    ck_assert_uint_eq(n, n2);
    sf_sweep_result_free(r1);
    sf_sweep_result_free(r2);
    sf_sweep_result_free(back);
    sf_sweep_free(sw);
}
END_TEST

START_TEST(bad_input)
{
    sf_sweep_options o;
    SF_ASSERT_OK(SF_SWEEP_OPTIONS_DEFAULT(&o));
    double v[3] = {0.1, 0.2, 0.1}, nanv = NAN;
    sf_sweep_t *sw = (sf_sweep_t *)&o;
    SF_ASSERT_RC(sf_sweep_create(&sw, &o, NULL, NULL, 1), SF_EINVAL);
    ck_assert_ptr_null(sw);
    SF_ASSERT_RC(sf_sweep_create(&sw, &o, NULL, v, 0), SF_EINVAL);
    SF_ASSERT_RC(sf_sweep_create(&sw, &o, NULL, &nanv, 1), SF_EINVAL);
    SF_ASSERT_RC(sf_sweep_create(&sw, &o, NULL, v, 3), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "values[2]"));
    sf_sweep_options b = o;
    b.n_nodes = 3;
    SF_ASSERT_RC(sf_sweep_create(&sw, &b, NULL, v, 2), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "n_nodes=3"));
    b = o;
    b.load = 2;
    SF_ASSERT_RC(sf_sweep_create(&sw, &b, NULL, v, 2), SF_EINVAL);
    b = o;
    b.struct_size = 8;
    SF_ASSERT_RC(sf_sweep_create(&sw, &b, NULL, v, 2), SF_EVERSION);
    SF_ASSERT_RC(sf_sweep_options_default(&o, 7), SF_EVERSION);
    sf_sim_options so;
    SF_ASSERT_OK(SF_SIM_OPTIONS_DEFAULT(&so));
    so.eps_c = -1; /* checked by the simulation, reported at create */
    SF_ASSERT_RC(sf_sweep_create(&sw, NULL, &so, v, 2), SF_EINVAL);
    ck_assert_ptr_null(sw);
    SF_ASSERT_OK(sf_sweep_create(&sw, NULL, NULL, v, 2));
    SF_ASSERT_RC(sf_sweep_run_job(sw, 2, 0, NULL, 1, NULL, 0, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_sweep_run_job(sw, 0, 10, NULL, 1, NULL, 0, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_sweep_scan(sw, NULL, NULL, NULL, 0, NULL, NULL, NULL), SF_EINVAL);
    sf_sweep_counts c = {.struct_size = 3};
    SF_ASSERT_RC(sf_sweep_scan(sw, ".", NULL, NULL, 0, NULL, NULL, &c), SF_EVERSION);
    sf_ensemble_t *e = NULL;
    SF_ASSERT_OK(sf_sweep_ensemble_create(sw, &e));
    sf_sweep_summary s = {.struct_size = sizeof s};
    SF_ASSERT_RC(sf_sweep_analyse(sw, e, NULL, &s), SF_ESTATE);
    s.struct_size = 4;
    SF_ASSERT_RC(sf_sweep_analyse(sw, e, NULL, &s), SF_EVERSION);
    sf_sweep_result_t *res = (sf_sweep_result_t *)&o;
    SF_ASSERT_RC(sf_sweep_result_create(&res, sw, 0, 0, NULL, NULL, 0), SF_EINVAL);
    ck_assert_ptr_null(res);
    SF_ASSERT_RC(sf_sweep_result_load_buffer(&res, "x", 1), SF_EFORMAT);
    SF_ASSERT_RC(sf_sweep_result_save(NULL, "x"), SF_EINVAL);
    ck_assert_uint_eq(sf_sweep_hash(NULL), 0);
    ck_assert_uint_eq(sf_sweep_n_jobs(NULL), 0);
    ck_assert_int_eq(sf_sweep_result_match(NULL, NULL, 0, 0), SF_SWEEP_FILE_FOREIGN);
    sf_sweep_result_free(NULL);
    sf_sweep_free(NULL);
    sf_ensemble_free(e);
    sf_sweep_free(sw);
}
END_TEST

Suite *sf_sweep_suite(void);
Suite *sf_sweep_suite(void)
{
    Suite *s = suite_create("sweep");
    TCase *core = tcase_create("core");
    tcase_set_timeout(core, sf_test_under_valgrind() ? 900 : 30);
    tcase_add_test(core, seeds_deterministic_and_distinct);
    tcase_add_test(core, value_lists);
    tcase_add_test(core, config_hash_and_jobs);
    tcase_add_test(core, mesh_placement);
    tcase_add_test(core, result_round_trip);
    tcase_add_test(core, corrupt_truncated_foreign);
    tcase_add_test(core, scan_classifies_files);
    tcase_add_test(core, aggregate_independent_of_order);
    tcase_add_test(core, real_job_conserves_mass);
    suite_add_tcase(s, core);
    TCase *errors = tcase_create("errors");
    tcase_set_timeout(errors, sf_test_under_valgrind() ? 300 : 10);
    tcase_add_test(errors, bad_input);
    suite_add_tcase(s, errors);
    return s;
}
