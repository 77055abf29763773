/* Statistics (sf_stats): synthetic samples with known exponents, critical series,
 * scaling data, histograms, group means, bad input. */
#include <math.h>
#include <stdio.h>

#include "sf_test.h"

/* Test-local counter-based uniform in (0, 1). */
static double u01(uint64_t k)
{
    uint64_t z = k * 0x9e3779b97f4a7c15ULL + 0x632be59bd9b4e019ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return ((double)(z >> 11) + 0.5) * 0x1.0p-53;
}

static double gauss(uint64_t k) { return sqrt(-2 * log(u01(2 * k))) * cos(2 * M_PI * u01(2 * k + 1)); }

static double *powerlaw_sample(size_t n, double tau, double xmin, uint64_t seed)
{
    double *x = malloc(n * sizeof *x);
    for (size_t i = 0; i < n; i++) x[i] = xmin * pow(u01(seed * 1000003 + i), -1.0 / (tau - 1));
    return x;
}

START_TEST(powerlaw_mle_continuous)
{
    size_t n = 100000;
    double *x = powerlaw_sample(n, 1.5, 1.0, 1);
    sf_powerlaw_options o;
    SF_ASSERT_OK(SF_POWERLAW_OPTIONS_DEFAULT(&o));
    sf_powerlaw_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &f));
    ck_assert_msg(fabs(f.tau - 1.5) < 0.02, "tau=%g", f.tau);
    ck_assert_msg(f.tau_err > 0 && f.tau_err < 0.02, "tau_err=%g", f.tau_err);
    ck_assert_msg(f.ks < 0.02, "ks=%g", f.ks);
    ck_assert_double_eq(f.p_value, -1);
    /* fixed xmin: the whole sample; error (tau-1)/sqrt(n) */
    o.xmin = 1.0;
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &f));
    ck_assert_uint_eq(f.n_tail, n);
    ck_assert_msg(fabs(f.tau - 1.5) < 0.01, "tau=%g", f.tau);
    ck_assert_double_eq_tol(f.tau_err, (f.tau - 1) / sqrt((double)n), 1e-12);
    free(x);
}
END_TEST

/* Exact zeta-distributed integers >= 1 (Devroye's rejection algorithm). */
static double zipf(double a, uint64_t *k)
{
    double b = pow(2.0, a - 1);
    for (;;) {
        double u = u01((*k)++), v = u01((*k)++);
        double X = floor(pow(u, -1.0 / (a - 1)));
        double T = pow(1.0 + 1.0 / X, a - 1);
        if (X < 1e15 && v * X * (T - 1) / (b - 1) <= T / b) return X;
    }
}

START_TEST(powerlaw_mle_discrete)
{
    size_t n = 100000;
    double *x = malloc(n * sizeof *x);
    uint64_t k = 77;
    for (size_t i = 0; i < n; i++) x[i] = zipf(1.5, &k);
    sf_powerlaw_options o;
    SF_ASSERT_OK(SF_POWERLAW_OPTIONS_DEFAULT(&o));
    o.discrete = 1;
    sf_powerlaw_fit f = {.struct_size = sizeof f};
    o.xmin = 1;
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &f));
    ck_assert_msg(fabs(f.tau - 1.5) < 0.02, "discrete tau (xmin=1)=%g", f.tau);
    ck_assert_msg(f.ks < 0.01, "ks=%g", f.ks);
    o.xmin = 0;
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &f));
    ck_assert_msg(fabs(f.tau - 1.5) < 0.02, "discrete tau (auto xmin=%g)=%g", f.xmin, f.tau);
    ck_assert(f.discrete == 1);
    /* the continuous fit of small integers is biased: the discrete one must be better */
    o.discrete = 0;
    o.xmin = 1;
    sf_powerlaw_fit c = {.struct_size = sizeof c};
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &c));
    ck_assert_msg(fabs(c.tau - 1.5) > 0.05, "continuous fit of discrete data tau=%g", c.tau);
    /* non-integer values are refused in discrete mode */
    x[3] = 2.5;
    o.discrete = 1;
    SF_ASSERT_RC(sf_stats_fit_powerlaw(x, n, &o, &f), SF_EINVAL);
    free(x);
}
END_TEST

START_TEST(powerlaw_bootstrap_p_value)
{
    size_t n = sf_test_under_valgrind() ? 500 : 2000;
    double *x = powerlaw_sample(n, 2.0, 1.0, 5);
    sf_powerlaw_options o;
    SF_ASSERT_OK(SF_POWERLAW_OPTIONS_DEFAULT(&o));
    o.n_bootstrap = 20;
    o.seed = 3;
    sf_powerlaw_fit f = {.struct_size = sizeof f}, g = {.struct_size = sizeof g};
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &f));
    ck_assert_uint_eq(f.n_bootstrap, 20);
    ck_assert_msg(f.p_value > 0.1, "p=%g for power-law data", f.p_value);
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &g)); /* same seed: identical */
    ck_assert(f.p_value == g.p_value && f.tau == g.tau);
    /* exponential data with xmin fixed at the bottom: rejected */
    for (size_t i = 0; i < n; i++) x[i] = 1.0 - log(u01(9000 + i));
    o.xmin = 1.0;
    SF_ASSERT_OK(sf_stats_fit_powerlaw(x, n, &o, &f));
    ck_assert_msg(f.p_value < 0.05, "p=%g for exponential data", f.p_value);
    free(x);
}
END_TEST

START_TEST(cutoff_recovers_both)
{
    size_t n = 100000, k = 0;
    double *x = malloc(n * sizeof *x);
    uint64_t c = 11;
    /* m^-1.5 exp(-m/100) on m >= 1: power-law proposals thinned by exp(-(m-1)/100) */
    while (k < n) {
        double m = pow(u01(c++), -2.0);
        if (u01(c++) < exp(-(m - 1) / 100)) x[k++] = m;
    }
    sf_cutoff_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_stats_fit_cutoff(x, n, 1.0, &f));
    ck_assert_msg(fabs(f.tau - 1.5) < 0.02, "tau=%g +- %g", f.tau, f.tau_err);
    ck_assert_msg(fabs(f.m_star - 100) < 10, "m_star=%g +- %g", f.m_star, f.m_star_err);
    ck_assert_msg(f.tau_err > 0 && f.tau_err < 0.02, "tau_err=%g", f.tau_err);
    ck_assert_msg(f.m_star_err > 0 && f.m_star_err < 15, "m_star_err=%g", f.m_star_err);
    /* least squares on the log-binned density: looser */
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    SF_ASSERT_OK(sf_stats_fit_cutoff_ls(x, n, &h, 1.0, 1000.0, &f));
    ck_assert_msg(fabs(f.tau - 1.5) < 0.1, "LS tau=%g", f.tau);
    ck_assert_msg(fabs(f.m_star - 100) < 30, "LS m_star=%g", f.m_star);
    free(x);
}
END_TEST

/* Integers with p(k) ~ k^-1.5 exp(-k/50), k >= 1: zeta(1.5) draws thinned by
 * exp(-(k-1)/50). The discrete fit recovers both; the continuous one is biased. */
START_TEST(cutoff_discrete_recovers_both)
{
    size_t n = sf_test_under_valgrind() ? 20000 : 100000, k = 0;
    double *x = malloc(n * sizeof *x);
    uint64_t c = 4242;
    while (k < n) {
        double m = zipf(1.5, &c);
        if (u01(c++) < exp(-(m - 1) / 50)) x[k++] = m;
    }
    sf_cutoff_fit f = {.struct_size = sizeof f}, g = {.struct_size = sizeof g};
    SF_ASSERT_OK(sf_stats_fit_cutoff_discrete(x, n, 1.0, &f));
    double tol = sf_test_under_valgrind() ? 0.05 : 0.03;
    ck_assert_msg(fabs(f.tau - 1.5) < tol, "tau=%g +- %g", f.tau, f.tau_err);
    ck_assert_msg(fabs(f.m_star / 50 - 1) < 0.15, "m_star=%g +- %g", f.m_star, f.m_star_err);
    ck_assert_msg(f.tau_err > 0 && f.tau_err < 0.02, "tau_err=%g", f.tau_err);
    /* the amplitude is 1/Z: compare with the sum done term by term */
    double z = 0;
    for (int j = 1; j < 100000; j++) z += pow(j, -f.tau) * exp(-j / f.m_star);
    ck_assert_double_eq_tol(f.amplitude * z, 1.0, 1e-10);
    SF_ASSERT_OK(sf_stats_fit_cutoff(x, n, 1.0, &g));
    ck_assert_msg(fabs(g.tau - 1.5) > 2 * fabs(f.tau - 1.5), "continuous tau=%g, discrete %g",
                  g.tau, f.tau);
    /* from xmin = 3 on, the same law */
    SF_ASSERT_OK(sf_stats_fit_cutoff_discrete(x, n, 3.0, &f));
    ck_assert_msg(fabs(f.tau - 1.5) < 0.06, "tau(xmin=3)=%g +- %g", f.tau, f.tau_err);
    x[7] = 2.5;
    SF_ASSERT_RC(sf_stats_fit_cutoff_discrete(x, n, 1.0, &f), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "integers"));
    SF_ASSERT_RC(sf_stats_fit_cutoff_discrete(x, n, 1.5, &f), SF_EINVAL);
    free(x);
}
END_TEST

START_TEST(critical_series)
{
    enum { N = 16 };
    double x[N], y[N], s[N];
    for (int i = 0; i < N; i++) {
        double d = 0.05 * pow(40.0, i / (N - 1.0)); /* 0.05 .. 2 above x_c = 2 */
        x[i] = 2 + d;
        y[i] = pow(d, -0.66) * exp(0.02 * gauss(100 + i));
        s[i] = 0.02 * y[i];
    }
    sf_critical_options o;
    SF_ASSERT_OK(SF_CRITICAL_OPTIONS_DEFAULT(&o));
    o.n_bootstrap = sf_test_under_valgrind() ? 10 : 100;
    sf_critical_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_stats_fit_critical(x, y, s, N, &o, &f));
    ck_assert_msg(fabs(f.xc - 2) < 0.02, "xc=%g", f.xc);
    ck_assert_msg(fabs(f.exponent_above - 0.66) < 0.03, "alpha=%g", f.exponent_above);
    ck_assert_msg(f.xc_err > 0 && f.xc_err < 0.05, "xc_err=%g", f.xc_err);
    ck_assert_msg(f.exponent_above_err > 0 && f.exponent_above_err < 0.05, "err=%g",
                  f.exponent_above_err);
    ck_assert_uint_eq(f.n_above, N);
    /* mirror below x_c with y ~ (x_c - x)^0.5 (beta): exponent_below = -0.5; joint fit */
    double x2[2 * N], y2[2 * N];
    for (int i = 0; i < N; i++) {
        x2[i] = x[i];
        y2[i] = y[i];
        double d = x[i] - 2;
        x2[N + i] = 2 - d;
        y2[N + i] = pow(d, 0.5) * exp(0.02 * gauss(300 + i));
    }
    o.side = SF_CRITICAL_BOTH;
    o.n_bootstrap = 0;
    o.xc_lo = 1.5;
    o.xc_hi = 2.5;
    SF_ASSERT_OK(sf_stats_fit_critical(x2, y2, NULL, 2 * N, &o, &f));
    ck_assert_msg(fabs(f.xc - 2) < 0.02, "joint xc=%g", f.xc);
    ck_assert_msg(fabs(f.exponent_above - 0.66) < 0.03, "joint above=%g", f.exponent_above);
    ck_assert_msg(fabs(f.exponent_below + 0.5) < 0.03, "joint below=%g", f.exponent_below);
    o.side = SF_CRITICAL_BELOW;
    o.xc_lo = o.xc_hi = 0;
    SF_ASSERT_OK(sf_stats_fit_critical(x2 + N, y2 + N, NULL, N, &o, &f));
    ck_assert_msg(fabs(f.xc - 2) < 0.02 && fabs(f.exponent_below + 0.5) < 0.03,
                  "below xc=%g beta=%g", f.xc, -f.exponent_below);
}
END_TEST

START_TEST(collapse_recovers_delta)
{
    enum { C = 4, K = 30 };
    double M[C] = {10, 30, 100, 300}, m[C * K], F[C * K], sc[2 * C * K];
    size_t off[C + 1];
    for (int c = 0; c < C; c++) {
        off[c] = (size_t)(c * K);
        for (int k = 0; k < K; k++) {
            double mm = pow(10.0, 4.0 * k / (K - 1.0)), z = mm / M[c];
            m[c * K + k] = mm;
            F[c * K + k] = pow(M[c], -1.6) * pow(z, -1.5) * exp(-z) * exp(0.02 * gauss(c * K + k));
            if (z > 20) F[c * K + k] = 0; /* skipped: beyond the sampled range */
        }
    }
    off[C] = C * K;
    sf_collapse_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_stats_fit_collapse(m, F, off, C, M, &f, sc));
    ck_assert_msg(fabs(f.delta - 1.6) < 0.03, "delta=%g +- %g", f.delta, f.delta_err);
    ck_assert_msg(f.delta_err > 0 && f.delta_err < 0.03, "delta_err=%g", f.delta_err);
    ck_assert_msg(f.quality < 0.01, "quality=%g", f.quality);
    /* rescaled curves: X = m/<M>, Y = F <M>^delta */
    ck_assert_double_eq_tol(sc[0], m[0] / M[0], 1e-12);
    ck_assert_double_eq_tol(sc[1], F[0] * pow(M[0], f.delta), 1e-9 * sc[1]);
    /* m must increase within a curve */
    m[5] = m[4];
    SF_ASSERT_RC(sf_stats_fit_collapse(m, F, off, C, M, &f, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "increasing"));
}
END_TEST

START_TEST(histogram_density_and_ls_tau)
{
    size_t n = 50000;
    double *x = powerlaw_sample(n, 2.0, 1.0, 21);
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    h.n_realizations = 5;
    size_t nb = 0;
    SF_ASSERT_RC(sf_stats_histogram(x, n, &h, NULL, 0, &nb), SF_ERANGE);
    ck_assert_uint_gt(nb, 10);
    double *rows = malloc(nb * SF_HIST_NCOL * sizeof *rows);
    SF_ASSERT_OK(sf_stats_histogram(x, n, &h, rows, nb, &nb));
    double total = 0;
    for (size_t k = 0; k < nb; k++) {
        const double *r = rows + k * SF_HIST_NCOL;
        total += r[SF_HIST_DENSITY] * (r[SF_HIST_HI] - r[SF_HIST_LO]) * 5;
        ck_assert_double_eq_tol(r[SF_HIST_HI] / r[SF_HIST_LO], h.base, 1e-12);
    }
    ck_assert_double_eq_tol(total, (double)n, 1e-6);
    /* the first bin (edges [1, 2^(1/4))) holds the fraction 1 - 2^(-1/4) per realization */
    ck_assert_double_eq_tol(rows[SF_HIST_DENSITY] * (rows[SF_HIST_HI] - 1.0),
                            (1 - pow(2, -0.25)) * n / 5.0, 5 * sqrt(n * 0.16) / 5.0);
    sf_ls_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_stats_fit_powerlaw_ls(x, n, &h, 1.0, 1000.0, &f));
    ck_assert_msg(fabs(-f.slope - 2.0) < 0.05, "LS tau=%g", -f.slope);
    /* dust exclusion drops the values <= dust_mass */
    h.dust_mass = 10;
    SF_ASSERT_OK(sf_stats_histogram(x, n, &h, rows, nb, &nb));
    ck_assert_double_ge(rows[SF_HIST_LO], 10);
    free(rows);
    free(x);
}
END_TEST

START_TEST(binned_mean_and_loglog)
{
    enum { N = 2000 };
    double x[N], y[N], out[200 * SF_BINNED_NCOL];
    for (int i = 0; i < N; i++) {
        x[i] = pow(10.0, 3.0 * u01(500 + i));
        y[i] = 3 * x[i] * x[i];
    }
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    size_t nb;
    SF_ASSERT_OK(sf_stats_binned_mean(x, y, N, &h, out, 200, &nb));
    double cnt = 0;
    for (size_t k = 0; k < nb; k++) cnt += out[k * SF_BINNED_NCOL + SF_BINNED_COUNT];
    ck_assert_double_eq(cnt, N);
    sf_ls_fit f = {.struct_size = sizeof f};
    SF_ASSERT_OK(sf_stats_fit_loglog(x, y, NULL, N, 0, INFINITY, &f));
    ck_assert_double_eq_tol(f.slope, 2.0, 1e-10);
    ck_assert_double_eq_tol(exp(f.intercept), 3.0, 1e-9);
    ck_assert_double_eq_tol(f.r2, 1.0, 1e-12);
}
END_TEST

START_TEST(group_means_and_mass_summary)
{
    double ctl[5] = {2, 1, 2, 1, 2};
    double v[10] = {1, 10, 3, 30, 2, 20, 5, NAN, 3, 40};
    double out[2 * 8];
    size_t g;
    SF_ASSERT_RC(sf_stats_group_means(ctl, v, 5, 2, out, 1, &g), SF_ERANGE);
    ck_assert_uint_eq(g, 2);
    SF_ASSERT_OK(sf_stats_group_means(ctl, v, 5, 2, out, 2, &g));
    ck_assert_double_eq(out[0], 1);
    ck_assert_double_eq(out[1], 2);
    ck_assert_double_eq(out[2], 4);                  /* mean of 3 and 5 */
    ck_assert_double_eq_tol(out[3], 1.0, 1e-15);     /* sd sqrt(2) / sqrt(2) */
    ck_assert_double_eq(out[5], 30);                 /* NaN skipped */
    ck_assert_double_eq(out[7], 1);
    ck_assert_double_eq(out[8], 2);
    ck_assert_double_eq(out[10], 2);                 /* mean of 1, 2, 3 */
    ck_assert_double_eq_tol(out[11], 1 / sqrt(3.0), 1e-15);
    ck_assert_double_eq_tol(out[13], 70.0 / 3, 1e-12);
    double m[5] = {1, 3, 5, 1, 2};
    sf_frags_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_stats_mass_summary(m, 5, 0, 1.0, &s));
    ck_assert_double_eq_tol(s.mavg, 15.0 / 7, 1e-14);
    ck_assert_double_eq_tol(s.mmax_frac, 5.0 / 12, 1e-15);
    ck_assert_double_eq_tol(s.m2nd_frac, 3.0 / 12, 1e-15);
    ck_assert_uint_eq(s.n_dust, 2);
    /* a dominant largest fragment (damage regime): M2 - M_max^2 would cancel to garbage */
    double big[3] = {1, 1e9, 2};
    SF_ASSERT_OK(sf_stats_mass_summary(big, 3, 0, 0, &s));
    ck_assert_double_eq_tol(s.mavg, 5.0 / 3, 1e-15);
}
END_TEST

START_TEST(csv_table)
{
    char path[512];
    snprintf(path, sizeof path, "%s/table.csv", sf_test_tmpdir());
    double d[4] = {1, 2.5, 3, 4};
    SF_ASSERT_OK(sf_stats_write_csv(path, "fit of something", "a,b", d, 2, 2));
    FILE *f = fopen(path, "r");
    char l1[128], l2[128], l3[128];
    ck_assert_ptr_nonnull(fgets(l1, sizeof l1, f));
    ck_assert_ptr_nonnull(fgets(l2, sizeof l2, f));
    ck_assert_ptr_nonnull(fgets(l3, sizeof l3, f));
    fclose(f);
    ck_assert_str_eq(l1, "# fit of something\n");
    ck_assert_str_eq(l2, "a,b\n");
    ck_assert_str_eq(l3, "1,2.5\n");
    SF_ASSERT_RC(sf_stats_write_csv(path, NULL, "a,b,c", d, 2, 2), SF_EINVAL);
}
END_TEST

START_TEST(bad_input)
{
    double x[4] = {1, 2, NAN, 4}, neg[3] = {1, -2, 3};
    sf_powerlaw_fit f = {.struct_size = sizeof f};
    SF_ASSERT_RC(sf_stats_fit_powerlaw(x, 4, NULL, &f), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "x[2]"));
    SF_ASSERT_RC(sf_stats_fit_powerlaw(x, 0, NULL, &f), SF_EINVAL);
    SF_ASSERT_RC(sf_stats_fit_powerlaw(NULL, 4, NULL, &f), SF_EINVAL);
    f.struct_size = 3;
    SF_ASSERT_RC(sf_stats_fit_powerlaw(x, 2, NULL, &f), SF_EVERSION);
    sf_frags_summary s = {.struct_size = sizeof s};
    SF_ASSERT_RC(sf_stats_mass_summary(neg, 3, 0, 0, &s), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "masses[1]=-2"));
    SF_ASSERT_RC(sf_stats_mass_summary(neg, 0, 0, 0, &s), SF_EINVAL);
    size_t nb;
    SF_ASSERT_RC(sf_stats_histogram(x, 4, NULL, NULL, 0, &nb), SF_EINVAL);
    SF_ASSERT_RC(sf_stats_histogram(neg, 0, NULL, NULL, 0, &nb), SF_EINVAL);
    sf_hist_options h;
    SF_ASSERT_OK(SF_HIST_OPTIONS_DEFAULT(&h));
    h.base = 1.0;
    SF_ASSERT_RC(sf_stats_histogram(neg, 3, &h, NULL, 0, &nb), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "base=1"));
    sf_critical_fit cf = {.struct_size = sizeof cf};
    double cx[3] = {1, 2, 3}, cy[3] = {1, 0, 1};
    SF_ASSERT_RC(sf_stats_fit_critical(cx, cy, NULL, 3, NULL, &cf), SF_EINVAL);
    SF_ASSERT_RC(sf_stats_fit_critical(cx, cx, NULL, 2, NULL, &cf), SF_EINVAL);
    sf_cutoff_fit cu = {.struct_size = sizeof cu};
    SF_ASSERT_RC(sf_stats_fit_cutoff(cx, 3, 1.0, &cu), SF_EINVAL);
    SF_ASSERT_RC(sf_stats_fit_cutoff(cx, 3, -1.0, &cu), SF_EINVAL);
    /* mismatched lengths: offsets that run backwards, one curve */
    size_t off[3] = {0, 3, 2};
    double M[2] = {1, 2};
    sf_collapse_fit co = {.struct_size = sizeof co};
    SF_ASSERT_RC(sf_stats_fit_collapse(cx, cx, off, 2, M, &co, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_stats_fit_collapse(cx, cx, off, 1, M, &co, NULL), SF_EINVAL);
    double ctl[2] = {1, NAN};
    double out[10];
    SF_ASSERT_RC(sf_stats_group_means(ctl, cx, 2, 1, out, 2, &nb), SF_EINVAL);
    SF_ASSERT_RC(sf_stats_group_means(ctl, cx, 0, 1, out, 2, &nb), SF_EINVAL);
}
END_TEST

Suite *sf_stats_suite(void);
Suite *sf_stats_suite(void)
{
    Suite *s = suite_create("stats");
    TCase *tc = tcase_create("fits");
    tcase_set_timeout(tc, sf_test_under_valgrind() ? 600 : 20);
    tcase_add_test(tc, powerlaw_mle_continuous);
    tcase_add_test(tc, powerlaw_mle_discrete);
    tcase_add_test(tc, powerlaw_bootstrap_p_value);
    tcase_add_test(tc, cutoff_recovers_both);
    tcase_add_test(tc, cutoff_discrete_recovers_both);
    tcase_add_test(tc, critical_series);
    tcase_add_test(tc, collapse_recovers_delta);
    tcase_add_test(tc, histogram_density_and_ls_tau);
    tcase_add_test(tc, binned_mean_and_loglog);
    tcase_add_test(tc, group_means_and_mass_summary);
    tcase_add_test(tc, csv_table);
    tcase_add_test(tc, bad_input);
    suite_add_tcase(s, tc);
    return s;
}
