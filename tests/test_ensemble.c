/* Ensembles (sf_ensemble): analytic means and standard errors, bitwise order
 * independence of adding and merging, F(m) with dust exclusion, <m>(R_g) and f(S)
 * exponents, a synthetic critical ensemble, an exact data collapse, bad input. */
#include <math.h>
#include <stdio.h>

#include "sf_test.h"

/* Test-local counter-based uniform in (0, 1) and normal. */
static double u01(uint64_t k)
{
    uint64_t z = k * 0x9e3779b97f4a7c15ULL + 0x2545f4914f6cdd1dULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) * 0x1.0p-53;
}
static double gauss(uint64_t k) { return sqrt(-2 * log(u01(2 * k))) * cos(2 * M_PI * u01(2 * k + 1)); }

static sf_ensemble_t *new_ensemble(void)
{
    sf_ensemble_t *e = NULL;
    SF_ASSERT_OK(sf_ensemble_create(&e, NULL));
    return e;
}

START_TEST(order_parameters_exact)
{
    sf_ensemble_t *e = new_ensemble();
    /* control 1: {1,1} -> mmax 0.5, <M> 1; {7,3} -> mmax 0.7, <M> 3 (largest excluded) */
    double a[2] = {1, 1}, b[2] = {3, 7}, c[3] = {5, 1, 1};
    uint32_t nc[3] = {10, 1, 2};
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 1.0, 7, 2, a, NULL, NULL, NULL));
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 1.0, 3, 2, b, NULL, NULL, NULL));
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 0.5, 0, 3, c, nc, NULL, NULL));
    ck_assert_uint_eq(sf_ensemble_count(e), 3);
    ck_assert_int_eq(sf_ensemble_contains(e, 1.0, 3), 1);
    ck_assert_int_eq(sf_ensemble_contains(e, 1.0, 4), 0);
    double rows[2 * SF_ENS_NCOL];
    size_t g;
    SF_ASSERT_RC(sf_ensemble_copy_order_parameters(e, NULL, 0, &g), SF_ERANGE);
    ck_assert_uint_eq(g, 2);
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, rows, 2, &g));
    const double *r0 = rows, *r1 = rows + SF_ENS_NCOL;
    /* control 0.5 first: one realization, errors 0; dust by node count (1 node) */
    ck_assert_double_eq(r0[SF_ENS_CONTROL], 0.5);
    ck_assert_double_eq(r0[SF_ENS_N], 1);
    ck_assert_double_eq_tol(r0[SF_ENS_MMAX], 5.0 / 7, 1e-15);
    ck_assert_double_eq(r0[SF_ENS_MMAX_ERR], 0);
    ck_assert_double_eq(r0[SF_ENS_NDUST], 1);
    ck_assert_double_eq_tol(r0[SF_ENS_DUST_FRAC], 1.0 / 7, 1e-15);
    ck_assert_double_eq_tol(r0[SF_ENS_MAVG], 1.0, 1e-15);
    ck_assert_double_eq_tol(r0[SF_ENS_MAVG_ALL], 27.0 / 7, 1e-14);
    /* control 1: means and standard errors sd/sqrt(2) */
    ck_assert_double_eq(r1[SF_ENS_N], 2);
    ck_assert_double_eq_tol(r1[SF_ENS_MMAX], 0.6, 1e-15);
    ck_assert_double_eq_tol(r1[SF_ENS_MMAX_ERR], 0.1, 1e-15);
    ck_assert_double_eq_tol(r1[SF_ENS_M2ND], 0.4, 1e-15);
    ck_assert_double_eq_tol(r1[SF_ENS_M2ND_ERR], 0.1, 1e-15);
    ck_assert_double_eq_tol(r1[SF_ENS_MAVG], 2.0, 1e-15);
    ck_assert_double_eq_tol(r1[SF_ENS_MAVG_ERR], 1.0, 1e-15);
    ck_assert_double_eq(r1[SF_ENS_NFRAG], 2);
    ck_assert_double_eq(r1[SF_ENS_NFRAG_ERR], 0);
    ck_assert_double_eq_tol(r1[SF_ENS_MTOT], 6.0, 1e-15);
    ck_assert_double_eq_tol(r1[SF_ENS_MTOT_ERR], 4.0, 1e-15);
    /* per-realization rows in (control, id) order */
    uint64_t ids[3];
    double rr[3 * SF_ENS_REAL_NCOL], ctl[2];
    size_t n;
    SF_ASSERT_OK(sf_ensemble_copy_realizations(e, ids, rr, 3, &n));
    ck_assert(ids[0] == 0 && ids[1] == 3 && ids[2] == 7);
    ck_assert_double_eq_tol(rr[SF_ENS_REAL_NCOL + SF_ENS_REAL_MMAX], 0.7, 1e-15);
    SF_ASSERT_OK(sf_ensemble_copy_controls(e, ctl, 2, &n));
    ck_assert(n == 2 && ctl[0] == 0.5 && ctl[1] == 1.0);
    /* CSV: comment, header, one row per control value */
    char path[512], l1[512], l2[512], l3[512];
    snprintf(path, sizeof path, "%s/ensemble.csv", sf_test_tmpdir());
    SF_ASSERT_OK(sf_ensemble_write_csv(e, path));
    FILE *f = fopen(path, "r");
    ck_assert_ptr_nonnull(f);
    ck_assert_ptr_nonnull(fgets(l1, sizeof l1, f));
    ck_assert_ptr_nonnull(fgets(l2, sizeof l2, f));
    ck_assert_ptr_nonnull(fgets(l3, sizeof l3, f));
    fclose(f);
    ck_assert(l1[0] == '#');
    ck_assert_ptr_nonnull(strstr(l2, "control,n,mmax,mmax_err,"));
    ck_assert(strncmp(l3, "0.5,1,", 6) == 0);
    sf_ensemble_free(e);

    /* include_largest: <M> = M2/M1 over all fragments */
    sf_ensemble_options o;
    SF_ASSERT_OK(SF_ENSEMBLE_OPTIONS_DEFAULT(&o));
    o.include_largest = 1;
    SF_ASSERT_OK(sf_ensemble_create(&e, &o));
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 1.0, 0, 2, b, NULL, NULL, NULL));
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, rows, 2, &g));
    ck_assert_double_eq_tol(rows[SF_ENS_MAVG], 58.0 / 10, 1e-14);
    sf_ensemble_free(e);
}
END_TEST

/* R realizations {X, 1}, X uniform on [1, 3]: M_max/M_tot = X/(X+1) has mean
 * 1 - ln(2)/2 and variance 1/8 - ln(2)^2/4. */
START_TEST(means_of_a_known_distribution)
{
    enum { R = 400 };
    sf_ensemble_t *e = new_ensemble();
    for (int i = 0; i < R; i++) {
        double m[2] = {1.0, 1.0 + 2.0 * u01(1000 + i)};
        SF_ASSERT_OK(sf_ensemble_add_arrays(e, 3.0, (uint64_t)i, 2, m, NULL, NULL, NULL));
    }
    double row[SF_ENS_NCOL];
    size_t g;
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, row, 1, &g));
    double mean = 1 - log(2.0) / 2, sd = sqrt(1.0 / 8 - log(2.0) * log(2.0) / 4);
    double se = sd / sqrt((double)R);
    ck_assert_msg(fabs(row[SF_ENS_MMAX] - mean) < 4 * se, "mean %g, expected %g +- %g",
                  row[SF_ENS_MMAX], mean, se);
    ck_assert_msg(fabs(row[SF_ENS_MMAX_ERR] / se - 1) < 0.15, "SE %g, expected %g",
                  row[SF_ENS_MMAX_ERR], se);
    /* the second largest is 1/(X+1): the two fractions add up to one */
    ck_assert_double_eq_tol(row[SF_ENS_MMAX] + row[SF_ENS_M2ND], 1.0, 1e-14);
    ck_assert_double_eq_tol(row[SF_ENS_MMAX_ERR], row[SF_ENS_M2ND_ERR], 1e-14);
    sf_ensemble_free(e);
}
END_TEST

/* Random realization k: masses, R_g, shapes from a counter-based stream. */
static void add_random(sf_ensemble_t *e, int k)
{
    enum { NF = 40 };
    double m[NF], rg[NF], s[NF];
    uint32_t nc[NF];
    for (int f = 0; f < NF; f++) {
        uint64_t key = 7919u * (uint64_t)k + (uint64_t)f;
        nc[f] = 1 + (uint32_t)(20 * u01(3 * key));
        m[f] = nc[f] * (0.5 + u01(3 * key + 1));
        rg[f] = sqrt(m[f]) * (0.8 + 0.4 * u01(3 * key + 2));
        s[f] = 1.2 + pow(u01(5 * key + 7), -0.4);
    }
    double control = 1.0 + 0.25 * (k % 6);
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, control, (uint64_t)(k / 6), NF, m, nc, rg, s));
}

/* Everything a sweep aggregates, as one byte string to compare. */
static size_t digest(const sf_ensemble_t *e, double *out)
{
    size_t n = 0, g;
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, out + n, 64, &g));
    n += g * SF_ENS_NCOL;
    SF_ASSERT_OK(sf_ensemble_copy_histogram(e, 1.5, NULL, 1, out + n, 200, &g));
    n += g * SF_HIST_NCOL;
    SF_ASSERT_OK(sf_ensemble_copy_mass_vs_rg(e, NAN, NULL, 0, out + n, 200, &g));
    n += g * SF_BINNED_NCOL;
    SF_ASSERT_OK(sf_ensemble_copy_values(e, NAN, SF_ENS_VALUE_SHAPE, 0, out + n, 2000, &g));
    n += g;
    sf_ls_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_ensemble_fit_alpha_shape(e, NAN, NULL, 0, 1, 100, &f));
    out[n++] = f.slope;
    out[n++] = f.slope_err;
    return n;
}

START_TEST(order_independent_add_and_merge)
{
    enum { K = 36 };
    sf_ensemble_t *fwd = new_ensemble(), *rev = new_ensemble(), *part[3];
    for (int k = 0; k < K; k++) add_random(fwd, k);
    for (int k = K; k-- > 0;) add_random(rev, k);
    for (int p = 0; p < 3; p++) part[p] = new_ensemble();
    for (int k = 0; k < K; k++) add_random(part[(k * 7) % 3], k); /* interleaved ranks */
    /* merge in two different orders */
    sf_ensemble_t *m1 = new_ensemble(), *m2 = new_ensemble();
    SF_ASSERT_OK(sf_ensemble_merge(m1, part[2]));
    SF_ASSERT_OK(sf_ensemble_merge(m1, part[0]));
    SF_ASSERT_OK(sf_ensemble_merge(m1, part[1]));
    SF_ASSERT_OK(sf_ensemble_merge(part[1], part[0]));
    SF_ASSERT_OK(sf_ensemble_merge(part[1], part[2]));
    SF_ASSERT_OK(sf_ensemble_merge(m2, part[1]));
    ck_assert_uint_eq(sf_ensemble_count(m1), K);
    ck_assert_uint_eq(sf_ensemble_count(m2), K);
    static double d0[8000], d[8000];
    size_t n0 = digest(fwd, d0);
    sf_ensemble_t *all[3] = {rev, m1, m2};
    for (int i = 0; i < 3; i++) {
        size_t n = digest(all[i], d);
        ck_assert_uint_eq(n, n0);
        ck_assert_msg(memcmp(d, d0, n * sizeof *d) == 0, "ensemble %d differs bitwise", i);
    }
    /* critical fits agree bitwise too */
    sf_ensemble_critical_options co;
    SF_ASSERT_OK(SF_ENSEMBLE_CRITICAL_OPTIONS_DEFAULT(&co));
    co.n_bootstrap = 5;
    sf_critical_exponents c1 = {.struct_size = sizeof c1}, c2 = {.struct_size = sizeof c2};
    int r1 = sf_ensemble_fit_critical(fwd, &co, &c1), r2 = sf_ensemble_fit_critical(m2, &co, &c2);
    ck_assert_int_eq(r1, r2);
    if (r1 == SF_OK) ck_assert(memcmp(&c1, &c2, sizeof c1) == 0);
    /* a merge that would duplicate a key fails and leaves dst unchanged */
    SF_ASSERT_RC(sf_ensemble_merge(m1, fwd), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_ensemble_errmsg(m1), "in both"));
    ck_assert_uint_eq(sf_ensemble_count(m1), K);
    size_t n = digest(m1, d);
    ck_assert(n == n0 && memcmp(d, d0, n * sizeof *d) == 0);
    sf_ensemble_t *empty = new_ensemble();
    SF_ASSERT_OK(sf_ensemble_merge(m1, empty)); /* merging nothing is fine */
    ck_assert_uint_eq(sf_ensemble_count(m1), K);
    sf_ensemble_free(empty);
    for (int p = 0; p < 3; p++) sf_ensemble_free(part[p]);
    sf_ensemble_free(fwd);
    sf_ensemble_free(rev);
    sf_ensemble_free(m1);
    sf_ensemble_free(m2);
}
END_TEST

/* Each realization holds one fragment in each of the base-2 bins [1,2), [2,4), [4,8),
 * [8,16) (at 1.5, 3, 6, 12): F(m) = 1/width per realization; the single-node fragment
 * is dust. */
START_TEST(histogram_density_and_dust)
{
    sf_ensemble_t *e = new_ensemble();
    double m[4] = {12, 6, 3, 1.5};
    uint32_t nc[4] = {8, 4, 2, 1};
    for (int i = 0; i < 3; i++) SF_ASSERT_OK(sf_ensemble_add_arrays(e, 2.0, i, 4, m, nc, NULL, NULL));
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 5.0, 0, 2, m, nc, NULL, NULL));
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    h.lo = 1;
    h.hi = 16;
    h.base = 2;
    h.n_realizations = 99; /* ignored: the ensemble knows its realizations */
    double rows[8 * SF_HIST_NCOL];
    size_t nb;
    SF_ASSERT_RC(sf_ensemble_copy_histogram(e, 2.0, &h, 0, rows, 2, &nb), SF_ERANGE);
    ck_assert_uint_eq(nb, 4);
    SF_ASSERT_OK(sf_ensemble_copy_histogram(e, 2.0, &h, 0, rows, 8, &nb));
    for (int k = 0; k < 4; k++) {
        const double *r = rows + k * SF_HIST_NCOL;
        ck_assert_double_eq(r[SF_HIST_COUNT], 3);
        ck_assert_double_eq_tol(r[SF_HIST_DENSITY], 1.0 / pow(2, k), 1e-15);
    }
    SF_ASSERT_OK(sf_ensemble_copy_histogram(e, 2.0, &h, 1, rows, 8, &nb));
    ck_assert_double_eq(rows[SF_HIST_COUNT], 0); /* dust left out */
    ck_assert_double_eq(rows[SF_HIST_COUNT + SF_HIST_NCOL], 3);
    /* pooled over all 4 realizations: the 4 and 8 bins hold 4 fragments */
    SF_ASSERT_OK(sf_ensemble_copy_histogram(e, NAN, &h, 0, rows, 8, &nb));
    ck_assert_double_eq(rows[3 * SF_HIST_NCOL + SF_HIST_COUNT], 4);
    ck_assert_double_eq_tol(rows[3 * SF_HIST_NCOL + SF_HIST_DENSITY], 4.0 / (8 * 4), 1e-15);
    /* dust by mass when node counts are missing (dust_mass option) */
    double v[16];
    SF_ASSERT_OK(sf_ensemble_copy_values(e, 2.0, SF_ENS_VALUE_MASS, 1, v, 16, &nb));
    ck_assert_uint_eq(nb, 9);
    SF_ASSERT_RC(sf_ensemble_copy_values(e, 3.0, SF_ENS_VALUE_MASS, 0, v, 8, &nb), SF_ENOTFOUND);
    sf_ensemble_free(e);
    sf_ensemble_options o;
    SF_ASSERT_OK(SF_ENSEMBLE_OPTIONS_DEFAULT(&o));
    o.dust_mass = 3;
    SF_ASSERT_OK(sf_ensemble_create(&e, &o));
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 2.0, 0, 4, m, NULL, NULL, NULL));
    SF_ASSERT_OK(sf_ensemble_copy_values(e, 2.0, SF_ENS_VALUE_MASS, 1, v, 8, &nb));
    ck_assert(nb == 2 && v[0] == 12 && v[1] == 6);
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, rows, 1, &nb));
    ck_assert_double_eq(rows[SF_ENS_NDUST], 2);
    ck_assert_double_eq_tol(rows[SF_ENS_DUST_FRAC], 4.5 / 22.5, 1e-15);
    sf_ensemble_free(e);
}
END_TEST

/* Fragments with m = 3 R_g^2 (alpha_shape = 2) and S Pareto-distributed with density
 * ~ S^-3.5 above 1.5 (beta_shape = 3.5). */
START_TEST(shape_exponents)
{
    enum { R = 4, NF = 5000 };
    static double m[NF], rg[NF], s[NF];
    sf_ensemble_t *e = new_ensemble();
    for (int r = 0; r < R; r++) {
        for (int f = 0; f < NF; f++) {
            uint64_t key = (uint64_t)r * NF + f;
            rg[f] = pow(10.0, 2.0 * u01(2 * key));
            m[f] = 3 * rg[f] * rg[f];
            s[f] = 1.5 * pow(u01(2 * key + 1), -1.0 / 2.5);
        }
        SF_ASSERT_OK(sf_ensemble_add_arrays(e, 1.0, r, NF, m, NULL, rg, s));
    }
    sf_ls_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_ensemble_fit_alpha_shape(e, 1.0, NULL, 0, 1.5, 70, &f));
    ck_assert_msg(fabs(f.slope - 2) < 0.01, "alpha_shape=%g +- %g", f.slope, f.slope_err);
    ck_assert_uint_gt(f.n_used, 10);
    double rows[64 * SF_BINNED_NCOL];
    size_t nb;
    SF_ASSERT_OK(sf_ensemble_copy_mass_vs_rg(e, 1.0, NULL, 0, rows, 64, &nb));
    double cnt = 0;
    for (size_t k = 0; k < nb; k++) cnt += rows[k * SF_BINNED_NCOL + SF_BINNED_COUNT];
    ck_assert_double_eq(cnt, R * NF);
    SF_ASSERT_OK(sf_ensemble_fit_beta_shape(e, 1.0, NULL, 0, 1.5, 30, &f));
    ck_assert_msg(fabs(-f.slope - 3.5) < 0.1, "beta_shape=%g +- %g", -f.slope, f.slope_err);
    /* f(S) is a density per realization: it integrates to the fragments per realization */
    double hrows[128 * SF_HIST_NCOL], tot = 0;
    SF_ASSERT_OK(sf_ensemble_copy_shape_histogram(e, 1.0, NULL, 0, hrows, 128, &nb));
    for (size_t k = 0; k < nb; k++) {
        const double *r = hrows + k * SF_HIST_NCOL;
        tot += r[SF_HIST_DENSITY] * (r[SF_HIST_HI] - r[SF_HIST_LO]);
    }
    ck_assert_double_eq_tol(tot, NF, 1e-6 * NF);
    /* without R_g recorded: a clear state error */
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, 1.0, 99, 2, m, NULL, NULL, NULL));
    SF_ASSERT_RC(sf_ensemble_fit_alpha_shape(e, 1.0, NULL, 0, 1.5, 70, &f), SF_ESTATE);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "has no R_g"));
    sf_ensemble_free(e);
}
END_TEST

/* Realizations built so that M_max/M_tot = f(x) and <M> = g(x) exactly, times lognormal
 * noise: one largest fragment L and K fragments of mass s give M_max/M_tot = L/(L + K s)
 * and <M> = s. */
static void add_critical(sf_ensemble_t *e, double x, uint64_t id, double f, double g)
{
    enum { K = 100 };
    double m[K + 1];
    m[0] = f * K * g / (1 - f);
    for (int k = 1; k <= K; k++) m[k] = g;
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, x, id, K + 1, m, NULL, NULL, NULL));
}

START_TEST(critical_exponents)
{
    enum { NX = 12, R = 5 };
    int boot = sf_test_under_valgrind() ? 10 : 60;
    sf_ensemble_t *e = new_ensemble();
    uint64_t key = 500;
    for (int i = 0; i < NX; i++) {
        double d = 0.05 * pow(20.0, i / (NX - 1.0)); /* 0.05 .. 1 from x_c = 2 */
        for (int r = 0; r < R; r++) {
            double na = exp(0.03 * gauss(key++)), nb = exp(0.03 * gauss(key++));
            double nc = exp(0.03 * gauss(key++)), nd = exp(0.03 * gauss(key++));
            add_critical(e, 2 + d, r, 0.05 * pow(d, -0.66) * na, pow(d, -0.8) * nb);
            add_critical(e, 2 - d, r, 0.3 * pow(d, 0.5) * nc, 0.5 * pow(d, -0.8) * nd);
        }
    }
    sf_ensemble_critical_options o;
    SF_ASSERT_OK(SF_ENSEMBLE_CRITICAL_OPTIONS_DEFAULT(&o));
    o.n_bootstrap = (uint32_t)boot;
    o.side = SF_CRITICAL_BOTH;
    o.xc_lo = 1.9;
    o.xc_hi = 2.1;
    sf_critical_exponents c = {.struct_size = sizeof c};
    SF_ASSERT_OK(sf_ensemble_fit_critical(e, &o, &c));
    ck_assert_int_eq(c.mavg_status, SF_OK);
    ck_assert_uint_eq(c.n_points, 2 * NX);
    ck_assert_uint_eq(c.weighted, 1);
    ck_assert_msg(fabs(c.xc - 2) < 0.02, "xc=%g +- %g", c.xc, c.xc_err);
    ck_assert_msg(fabs(c.alpha_mmax - 0.66) < 0.05, "alpha_mmax=%g +- %g", c.alpha_mmax,
                  c.alpha_mmax_err);
    ck_assert_msg(fabs(c.beta_mmax - 0.5) < 0.05, "beta_mmax=%g +- %g", c.beta_mmax,
                  c.beta_mmax_err);
    ck_assert_msg(fabs(c.xc_mavg - 2) < 0.02, "xc_mavg=%g", c.xc_mavg);
    ck_assert_msg(fabs(c.gamma_mavg - 0.8) < 0.05, "gamma_mavg=%g +- %g", c.gamma_mavg,
                  c.gamma_mavg_err);
    ck_assert_msg(fabs(c.gamma_mavg_below - 0.8) < 0.05, "gamma below=%g", c.gamma_mavg_below);
    ck_assert(c.xc_err > 0 && c.xc_err < 0.02);
    ck_assert(c.alpha_mmax_err > 0 && c.alpha_mmax_err < 0.05);
    ck_assert(c.beta_mmax_err > 0 && c.beta_mmax_err < 0.05);
    ck_assert(c.gamma_mavg_err > 0 && c.gamma_mavg_err < 0.05);
    /* pressure-like: only the points above, window on the control value */
    o.side = SF_CRITICAL_ABOVE;
    o.xc_lo = o.xc_hi = 0;
    o.x_lo = 2.0;
    o.x_hi = 4.0;
    SF_ASSERT_OK(sf_ensemble_fit_critical(e, &o, &c));
    ck_assert_uint_eq(c.n_points, NX);
    ck_assert_msg(fabs(c.xc - 2) < 0.02 && fabs(c.alpha_mmax - 0.66) < 0.05,
                  "above: xc=%g alpha=%g", c.xc, c.alpha_mmax);
    ck_assert_double_eq(c.beta_mmax, 0);
    ck_assert_msg(fabs(c.gamma_mavg - 0.8) < 0.05, "above: gamma=%g", c.gamma_mavg);
    /* a window with too few points: a clear error */
    o.x_lo = 2.9;
    SF_ASSERT_RC(sf_ensemble_fit_critical(e, &o, &c), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "M_max fit"));
    sf_ensemble_free(e);
}
END_TEST

/* Exact scaling: at control i the realization has c_j 2^-i fragments of mass
 * 4^i 2^(j+1/2), j = 0..8, with c_j = 2^(10-j), so <M> is proportional to 4^i and
 * F(m) <M>^1.5 is a function of m/<M> alone: delta_collapse = 1.5 exactly (c_j is a
 * power law, so the collapse's linear interpolation in log-log is exact too). The
 * huge largest fragment is excluded from <M> and lies above the binned range. */
START_TEST(collapse_exact)
{
    enum { C = 3, J = 9 };
    sf_ensemble_t *e = new_ensemble();
    static double m[1 + 2048];
    for (int i = 0; i < C; i++)
        for (int r = 0; r < 2; r++) {
            size_t n = 0;
            m[n++] = 1e9;
            for (int j = 0; j < J; j++) {
                int cnt = (1 << (10 - j)) >> i;
                for (int k = 0; k < cnt; k++) m[n++] = pow(4, i) * pow(2, j + 0.5);
            }
            SF_ASSERT_OK(sf_ensemble_add_arrays(e, 1.0 + i, r, n, m, NULL, NULL, NULL));
        }
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    h.lo = 1;
    h.hi = 1e6;
    h.base = 2;
    sf_collapse_fit f = {.struct_size = sizeof f};
    size_t nr = 0;
    SF_ASSERT_OK(sf_ensemble_fit_collapse(e, &h, 0, 0, 0, &f, NULL, 0, &nr));
    ck_assert_uint_eq(nr, C * J);
    ck_assert_msg(fabs(f.delta - 1.5) < 1e-9, "delta=%.12g", f.delta);
    ck_assert_msg(f.quality < 1e-12, "quality=%g", f.quality);
    double rows[C * J * SF_COLLAPSE_NCOL];
    SF_ASSERT_RC(sf_ensemble_fit_collapse(e, &h, 0, 0, 0, &f, rows, 3, &nr), SF_ERANGE);
    SF_ASSERT_OK(sf_ensemble_fit_collapse(e, &h, 0, 0, 0, &f, rows, C * J, &nr));
    /* rescaled: the same Y at the same X on every curve */
    for (int j = 0; j < J; j++) {
        const double *a = rows + j * SF_COLLAPSE_NCOL, *b = rows + (2 * J + j) * SF_COLLAPSE_NCOL;
        ck_assert_double_eq(a[SF_COLLAPSE_CONTROL], 1.0);
        ck_assert_double_eq(b[SF_COLLAPSE_CONTROL], 3.0);
        ck_assert_double_eq_tol(a[SF_COLLAPSE_X], b[SF_COLLAPSE_X], 1e-12 * a[SF_COLLAPSE_X]);
        ck_assert_double_eq_tol(a[SF_COLLAPSE_Y], b[SF_COLLAPSE_Y], 1e-9 * a[SF_COLLAPSE_Y]);
    }
    /* a window holding one control value: not a collapse */
    SF_ASSERT_RC(sf_ensemble_fit_collapse(e, &h, 0, 2, 2, &f, NULL, 0, NULL), SF_EINVAL);
    sf_ensemble_free(e);
}
END_TEST

START_TEST(from_fragment_set)
{
    /* path 0-1-2-3 with edge 1-2 broken: fragments {0,1} (mass 3) and {2,3} (mass 1 + 0.5) */
    double mass[4] = {1, 2, 1, 0.5}, x[12] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0};
    uint32_t edges[6] = {0, 1, 1, 2, 2, 3};
    uint8_t broken[3] = {0, 1, 1};
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 4, mass, x, NULL, NULL, 3, edges, broken, NULL, NULL));
    sf_ensemble_t *e = new_ensemble();
    SF_ASSERT_OK(sf_ensemble_add_frags(e, 0.7, 1, fr));
    SF_ASSERT_RC(sf_ensemble_add_frags(e, 0.7, 1, fr), SF_EINVAL); /* duplicate key */
    ck_assert_ptr_nonnull(strstr(sf_ensemble_errmsg(e), "already"));
    ck_assert_uint_eq(sf_ensemble_count(e), 1);
    double v[8], row[SF_ENS_NCOL];
    size_t n;
    SF_ASSERT_OK(sf_ensemble_copy_values(e, 0.7, SF_ENS_VALUE_MASS, 0, v, 8, &n));
    ck_assert(n == 3 && v[0] == 3 && v[1] == 1 && v[2] == 0.5);
    SF_ASSERT_OK(sf_ensemble_copy_values(e, 0.7, SF_ENS_VALUE_RG, 0, v, 8, &n));
    ck_assert_double_eq_tol(v[0], sqrt(2.0) / 3, 1e-14); /* masses 1, 2 at distance 1 */
    SF_ASSERT_OK(sf_ensemble_copy_values(e, 0.7, SF_ENS_VALUE_SHAPE, 0, v, 8, &n));
    ck_assert_double_eq_tol(v[0], sqrt(2.0) / 3 * 1 / 3.0, 1e-14);
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(e, row, 1, &n));
    ck_assert_double_eq(row[SF_ENS_NFRAG], 3);
    ck_assert_double_eq(row[SF_ENS_NDUST], 2); /* the single nodes 2 and 3 */
    ck_assert_double_eq_tol(row[SF_ENS_MMAX], 3 / 4.5, 1e-15);
    SF_ASSERT_OK(sf_ensemble_add_frags(e, 0.7, 2, fr)); /* success clears the message */
    ck_assert_str_eq(sf_ensemble_errmsg(e), "");
    sf_frags_free(fr);
    sf_ensemble_free(e);
}
END_TEST

START_TEST(bad_input)
{
    sf_ensemble_t *e = NULL;
    sf_ensemble_options o;
    SF_ASSERT_OK(SF_ENSEMBLE_OPTIONS_DEFAULT(&o));
    o.dust_max_nodes = 0;
    SF_ASSERT_RC(sf_ensemble_create(&e, &o), SF_EINVAL);
    ck_assert_ptr_null(e);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "dust_max_nodes=0"));
    o.dust_max_nodes = 1;
    o.struct_size = 4;
    SF_ASSERT_RC(sf_ensemble_create(&e, &o), SF_EVERSION);
    SF_ASSERT_RC(sf_ensemble_create(NULL, NULL), SF_EINVAL);
    e = new_ensemble();
    double m[3] = {1, 2, 3}, bad[3] = {1, NAN, 3}, neg[3] = {1, -2, 3};
    uint32_t zero[3] = {1, 0, 1};
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, NAN, 0, 3, m, NULL, NULL, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_ensemble_errmsg(e), "control=nan"));
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 3, bad, NULL, NULL, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "masses[1]"));
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 3, neg, NULL, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 3, m, zero, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 3, m, NULL, neg, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "rg[1]=-2"));
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 0, m, NULL, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 3, NULL, NULL, NULL, NULL), SF_EINVAL);
    double z[2] = {0, 0};
    SF_ASSERT_RC(sf_ensemble_add_arrays(e, 1, 0, 2, z, NULL, NULL, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_ensemble_errmsg(e), "total mass"));
    SF_ASSERT_RC(sf_ensemble_add_frags(e, 1, 0, NULL), SF_EINVAL);
    ck_assert_uint_eq(sf_ensemble_count(e), 0);
    /* queries on an empty ensemble */
    double row[SF_ENS_NCOL];
    size_t n = 7;
    SF_ASSERT_RC(sf_ensemble_copy_order_parameters(e, row, 1, &n), SF_ESTATE);
    ck_assert_uint_eq(n, 0);
    sf_critical_exponents c = {.struct_size = sizeof c};
    SF_ASSERT_RC(sf_ensemble_fit_critical(e, NULL, &c), SF_ESTATE);
    c.struct_size = 8;
    SF_ASSERT_RC(sf_ensemble_fit_critical(e, NULL, &c), SF_EVERSION);
    SF_ASSERT_OK(sf_ensemble_add_arrays(e, -0.0, 0, 3, m, NULL, NULL, NULL));
    ck_assert_int_eq(sf_ensemble_contains(e, 0.0, 0), 1); /* -0 and +0 are one key */
    SF_ASSERT_RC(sf_ensemble_copy_values(e, 0, 3, 0, row, 3, &n), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_copy_values(e, 0, SF_ENS_VALUE_MASS, 2, row, 3, &n), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_copy_values(e, INFINITY, SF_ENS_VALUE_MASS, 0, row, 3, &n), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_copy_values(e, 0, SF_ENS_VALUE_MASS, 0, row, 2, &n), SF_ERANGE);
    ck_assert_uint_eq(n, 3);
    SF_ASSERT_RC(sf_ensemble_copy_values(e, 0, SF_ENS_VALUE_RG, 0, row, 3, &n), SF_ESTATE);
    sf_ls_fit f = {.struct_size = sizeof f};
    SF_ASSERT_RC(sf_ensemble_fit_beta_shape(e, 0, NULL, 0, 2, 1, &f), SF_EINVAL);
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    h.base = 0.5;
    SF_ASSERT_RC(sf_ensemble_copy_histogram(e, 0, &h, 0, row, 3, &n), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "base=0.5"));
    sf_ensemble_critical_options co;
    SF_ASSERT_OK(SF_ENSEMBLE_CRITICAL_OPTIONS_DEFAULT(&co));
    co.x_lo = 3;
    co.x_hi = 1;
    c.struct_size = sizeof c;
    SF_ASSERT_RC(sf_ensemble_fit_critical(e, &co, &c), SF_EINVAL);
    /* merge: NULL, self, different options */
    SF_ASSERT_RC(sf_ensemble_merge(e, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_ensemble_merge(e, e), SF_EINVAL);
    sf_ensemble_t *other = NULL;
    o.struct_size = sizeof o;
    o.keep_fragments = 0;
    SF_ASSERT_OK(sf_ensemble_create(&other, &o));
    SF_ASSERT_RC(sf_ensemble_merge(e, other), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_ensemble_errmsg(e), "options differ"));
    /* keep_fragments = 0: order parameters only */
    SF_ASSERT_OK(sf_ensemble_add_arrays(other, 1, 0, 3, m, NULL, NULL, NULL));
    SF_ASSERT_OK(sf_ensemble_copy_order_parameters(other, row, 1, &n));
    ck_assert_double_eq_tol(row[SF_ENS_MMAX], 0.5, 1e-15);
    SF_ASSERT_RC(sf_ensemble_copy_histogram(other, 1, NULL, 0, row, 3, &n), SF_ESTATE);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "keep_fragments"));
    sf_ensemble_free(other);
    sf_ensemble_free(e);
    sf_ensemble_free(NULL);
    ck_assert_str_eq(sf_ensemble_errmsg(NULL), "");
    ck_assert_uint_eq(sf_ensemble_count(NULL), 0);
}
END_TEST

Suite *sf_ensemble_suite(void);
Suite *sf_ensemble_suite(void)
{
    Suite *s = suite_create("ensemble");
    TCase *core = tcase_create("core");
    tcase_set_timeout(core, sf_test_under_valgrind() ? 600 : 20);
    tcase_add_test(core, order_parameters_exact);
    tcase_add_test(core, means_of_a_known_distribution);
    tcase_add_test(core, order_independent_add_and_merge);
    tcase_add_test(core, histogram_density_and_dust);
    tcase_add_test(core, shape_exponents);
    tcase_add_test(core, critical_exponents);
    tcase_add_test(core, collapse_exact);
    tcase_add_test(core, from_fragment_set);
    suite_add_tcase(s, core);
    TCase *errors = tcase_create("errors");
    tcase_add_test(errors, bad_input);
    suite_add_tcase(s, errors);
    return s;
}
