/* The binary break-up model (sf_breakup) against analytic results (physics notes 7). */
#include <math.h>
#include <stdio.h>

#include "sf_test.h"

/* Create and run a model; the caller frees it. */
static sf_breakup_t *run_model(const sf_breakup_options *o)
{
    sf_breakup_t *bk = NULL;
    SF_ASSERT_OK(sf_breakup_create(&bk, o));
    SF_ASSERT_OK(sf_breakup_run(bk));
    return bk;
}

static sf_breakup_options base_options(double p, double r, uint32_t G, uint64_t n0, int32_t mode)
{
    sf_breakup_options o;
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.p = p;
    o.aspect_ratio = r;
    o.generations = G;
    o.n_initial = n0;
    o.mode = mode;
    o.n_threads = 1;
    return o;
}

static sf_breakup_results results_of(const sf_breakup_t *bk)
{
    sf_breakup_results r;
    r.struct_size = sizeof r;
    SF_ASSERT_OK(sf_breakup_get_results(bk, &r));
    return r;
}

/* A whole table, allocated with malloc (query the size, then fill). */
static double *table_of(const sf_breakup_t *bk, int32_t which, size_t *rows)
{
    SF_ASSERT_RC(sf_breakup_copy_table(bk, which, NULL, 0, rows), SF_ERANGE);
    double *t = malloc(*rows * SF_BREAKUP_TABLE_COLS * sizeof *t + 1);
    ck_assert_ptr_nonnull(t);
    SF_ASSERT_OK(sf_breakup_copy_table(bk, which, t, *rows, rows));
    return t;
}

/* tau = 2 + ln p / ln 2 within 0.02 (section 7.2); p = 0.9 makes many fragments per
 * initial one, so fewer generations there. */
static const struct {
    double p;
    uint32_t G;
    uint64_t n0;
} tau_cases[] = {{0.5, 30, 20000}, {0.64, 30, 300}, {0.75, 26, 100}, {0.9, 18, 60}};

START_TEST(tau_matches_theory)
{
    int vg = sf_test_under_valgrind();
    uint64_t n0 = tau_cases[_i].n0 / (vg ? 2 : 1);
    sf_breakup_options o =
        base_options(tau_cases[_i].p, 20, tau_cases[_i].G, n0, SF_BREAKUP_MODE_STREAM);
    o.n_threads = 2;
    sf_breakup_t *bk = run_model(&o);
    sf_breakup_results r = results_of(bk);
    ck_assert_double_eq_tol(r.tau_theory, 2 + log2(tau_cases[_i].p), 1e-12);
    ck_assert_msg(fabs(r.tau - r.tau_theory) < 0.02, "p=%g: tau=%g, theory %g", o.p, r.tau,
                  r.tau_theory);
    ck_assert_uint_ge(r.tau_bins, 8);
    sf_breakup_free(bk);
}
END_TEST

/* r = 1: fragments stay isotropic, <m> ~ R_g^2 (section 7.3: alpha = 2 +- 0.05). */
START_TEST(alpha_isotropic)
{
    sf_breakup_options o = base_options(0.64, 1, 30, sf_test_under_valgrind() ? 100 : 400,
                                        SF_BREAKUP_MODE_STREAM);
    sf_breakup_t *bk = run_model(&o);
    sf_breakup_results r = results_of(bk);
    ck_assert_msg(fabs(r.alpha_shape - 2.0) < 0.05, "alpha=%g", r.alpha_shape);
    ck_assert_uint_ge(r.alpha_bins, 10);
    sf_breakup_free(bk);
}
END_TEST

/* S of a square is 2 sqrt 2 / sqrt 3; every square fragment of a run has it. */
START_TEST(square_shape_factor)
{
    const double s_sq = 2.0 * sqrt(2.0) / sqrt(3.0);
    double m, A, rg, s;
    SF_ASSERT_OK(sf_breakup_rectangle(2.0, 2.0, &m, &A, &rg, &s));
    ck_assert_double_eq_tol(s, s_sq, 1e-14);
    ck_assert_double_eq_tol(s, 1.633, 5e-4);
    ck_assert_double_eq_tol(rg, 2.0 / sqrt(6.0), 1e-14);
    ck_assert_double_eq_tol(m * A, 32.0, 1e-12);
    SF_ASSERT_OK(sf_breakup_rectangle(8.0, 2.0, NULL, NULL, NULL, &s)); /* 4:1 */
    ck_assert_double_eq_tol(s, 5.0 * sqrt(17.0) / (4.0 * sqrt(3.0)), 1e-13);

    sf_breakup_options o = base_options(0.7, 1, 6, 50, SF_BREAKUP_MODE_FULL);
    sf_breakup_t *bk = run_model(&o);
    size_t n = results_of(bk).n_fragments, squares = 0;
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *S = malloc(n * sizeof *S);
    SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_A, 0, n, a));
    SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_B, 0, n, b));
    SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_S, 0, n, S));
    size_t below = 0, off_square = 0; /* counted, not asserted per fragment: Check writes a
                                         message for every assertion */
    for (size_t k = 0; k < n; k++) {
        below += S[k] < s_sq * (1 - 1e-12); /* the square is the most compact rectangle */
        if (a[k] == b[k]) {
            squares++;
            off_square += fabs(S[k] - s_sq) > 1e-12;
        }
    }
    ck_assert_uint_eq(below, 0);
    ck_assert_uint_eq(off_square, 0);
    ck_assert_uint_gt(squares, n / 4);
    free(a);
    free(b);
    free(S);
    sf_breakup_free(bk);
}
END_TEST

/* Stationary <d^2> of the proportional rule for r = 1: d -> d + 1 with probability
 * 1 / (1 + 2^d), so by detailed balance pi(d + 1) / pi(d) = (1 + 2^(d+1)) /
 * ((1 + 2^d) 2^(d+1)); averaged over the even and the odd sublattice. */
static double stationary_d2(void)
{
    double w[2] = {0, 0}, s[2] = {0, 0}, pi = 1;
    for (int d = 0; d < 40; d++) {
        double mult = d ? 2 : 1; /* +d and -d */
        w[d & 1] += mult * pi;
        s[d & 1] += mult * pi * d * d;
        pi *= (1 + ldexp(1, d + 1)) / ((1 + ldexp(1, d)) * ldexp(1, d + 1));
    }
    return 0.5 * (s[0] / w[0] + s[1] / w[1]);
}

/* Equal-probability control: d = i - j is a +-1 random walk, so E[d^2] = E[g]; the
 * proportional rule pulls fragments back to isotropy (physics notes 9.1). */
START_TEST(equal_rule_keeps_elongation)
{
    double mean_d2[2], mean_g[2], frac_long[2];
    for (int rule = 0; rule < 2; rule++) {
        sf_breakup_options o = base_options(0.8, 1, 20, 40, SF_BREAKUP_MODE_FULL);
        o.side_rule = rule ? SF_BREAKUP_SIDE_EQUAL : SF_BREAKUP_SIDE_PROPORTIONAL;
        sf_breakup_t *bk = run_model(&o);
        size_t n = results_of(bk).n_fragments;
        double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *g = malloc(n * sizeof *g);
        SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_A, 0, n, a));
        SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_B, 0, n, b));
        SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_GENERATION, 0, n, g));
        double sd2 = 0, sg = 0, nlong = 0;
        size_t not_integer = 0;
        for (size_t k = 0; k < n; k++) {
            double d = log2(b[k] / a[k]); /* exact integer: a/b = r 2^-d, r = 1 */
            not_integer += d != nearbyint(d);
            sd2 += d * d;
            sg += g[k];
            nlong += fabs(d) >= 4; /* aspect ratio >= 16 */
        }
        ck_assert_uint_eq(not_integer, 0);
        mean_d2[rule] = sd2 / n;
        mean_g[rule] = sg / n;
        frac_long[rule] = nlong / n;
        free(a);
        free(b);
        free(g);
        sf_breakup_free(bk);
    }
    ck_assert_msg(fabs(mean_d2[1] / mean_g[1] - 1) < 0.05, "equal rule: <d^2>=%g, <g>=%g",
                  mean_d2[1], mean_g[1]);
    double d2 = stationary_d2();
    ck_assert_msg(fabs(mean_d2[0] / d2 - 1) < 0.05, "proportional rule: <d^2>=%g, stationary %g",
                  mean_d2[0], d2);
    ck_assert_msg(frac_long[1] > 0.2 && frac_long[0] < 0.01,
                  "fraction with aspect >= 16: equal %g, proportional %g", frac_long[1],
                  frac_long[0]);
}
END_TEST

static void assert_same_tables(const sf_breakup_t *x, const sf_breakup_t *y)
{
    for (int32_t w = SF_BREAKUP_TABLE_MASS; w <= SF_BREAKUP_TABLE_MEAN_MASS; w++) {
        size_t nx, ny;
        double *tx = table_of(x, w, &nx), *ty = table_of(y, w, &ny);
        ck_assert_uint_eq(nx, ny);
        ck_assert_msg(memcmp(tx, ty, nx * SF_BREAKUP_TABLE_COLS * sizeof *tx) == 0,
                      "table %d differs", (int)w);
        free(tx);
        free(ty);
    }
    uint64_t gx[63], gy[63];
    size_t n;
    SF_ASSERT_OK(sf_breakup_copy_generation_counts(x, gx, 63, &n));
    SF_ASSERT_OK(sf_breakup_copy_generation_counts(y, gy, 63, &n));
    ck_assert(memcmp(gx, gy, n * sizeof *gx) == 0);
    sf_breakup_results rx = results_of(x), ry = results_of(y);
    ck_assert_uint_eq(rx.n_fragments, ry.n_fragments);
    ck_assert(memcmp(&rx.tau, &ry.tau, sizeof rx.tau) == 0);
    ck_assert(memcmp(&rx.alpha_shape, &ry.alpha_shape, sizeof rx.alpha_shape) == 0);
    ck_assert(memcmp(&rx.beta_small_s, &ry.beta_small_s, sizeof rx.beta_small_s) == 0);
    ck_assert(memcmp(&rx.mass_final, &ry.mass_final, sizeof rx.mass_final) == 0);
}

START_TEST(full_equals_stream)
{
    sf_breakup_options o =
        base_options(0.7, 20, 30, sf_test_under_valgrind() ? 10 : 40, SF_BREAKUP_MODE_FULL);
    sf_breakup_t *full = run_model(&o);
    o.mode = SF_BREAKUP_MODE_STREAM;
    sf_breakup_t *stream = run_model(&o);
    assert_same_tables(full, stream);
    /* the histograms hold what the records say: recount F(m) from the fragment masses */
    size_t n = results_of(full).n_fragments, rows;
    double *m = malloc(n * sizeof *m), *tab = table_of(full, SF_BREAKUP_TABLE_MASS, &rows);
    SF_ASSERT_OK(sf_breakup_copy_fragments(full, SF_BREAKUP_Q_MASS, 0, n, m));
    /* m0 = 1 and one bin per octave: the bins are [2^e, 2^(e+1)), found with frexp */
    int e0;
    ck_assert_double_eq(frexp(tab[0], &e0), 0.5);
    double *recount = calloc(rows, sizeof *recount);
    size_t outside = 0;
    for (size_t j = 0; j < n; j++) {
        int e;
        frexp(m[j], &e);
        if (e - e0 < 0 || e - e0 >= (int)rows)
            outside++;
        else
            recount[e - e0] += 1;
    }
    ck_assert_uint_eq(outside, 0);
    for (size_t k = 0; k < rows; k++)
        ck_assert_double_eq(recount[k], tab[k * SF_BREAKUP_TABLE_COLS + 3]);
    free(recount);
    free(m);
    free(tab);
    sf_breakup_free(full);
    sf_breakup_free(stream);
}
END_TEST

/* Streaming mode walks each tree level by level in batches, full mode depth first: both
 * must count the same fragments in the edge cases of the level walk (no or one
 * generation; levels many batches wide at p = 1; shapes spreading far with the equal
 * rule; side thresholds of 2^32 at r = 1e15; the deepest trees, G = 62). */
static const struct {
    double p, r;
    uint32_t G;
    uint64_t n0;
    int32_t side;
} walk_cases[] = {{0.6, 20, 0, 50, SF_BREAKUP_SIDE_PROPORTIONAL},
                  {0.6, 20, 1, 50, SF_BREAKUP_SIDE_PROPORTIONAL},
                  {0.6, 3, 2, 50, SF_BREAKUP_SIDE_EQUAL},
                  {1.0, 20, 11, 3, SF_BREAKUP_SIDE_PROPORTIONAL},
                  {0.55, 1, 40, 300, SF_BREAKUP_SIDE_EQUAL},
                  {0.6, 1e15, 34, 20, SF_BREAKUP_SIDE_PROPORTIONAL},
                  {0.45, 2, 62, 2000, SF_BREAKUP_SIDE_PROPORTIONAL}};

START_TEST(stream_walk_matches_full)
{
    const int vg = sf_test_under_valgrind();
    sf_breakup_options o = base_options(walk_cases[_i].p, walk_cases[_i].r, walk_cases[_i].G,
                                        walk_cases[_i].n0 / (vg ? 4 : 1) + 1,
                                        SF_BREAKUP_MODE_FULL);
    o.side_rule = walk_cases[_i].side;
    sf_breakup_t *full = run_model(&o);
    o.mode = SF_BREAKUP_MODE_STREAM;
    sf_breakup_t *stream = run_model(&o);
    assert_same_tables(full, stream);
    if (o.p == 1.0) { /* every fragment reaches G: n0 2^G of them, all in generation G */
        uint64_t gen[63];
        size_t ng;
        SF_ASSERT_OK(sf_breakup_copy_generation_counts(stream, gen, 63, &ng));
        ck_assert_uint_eq(gen[o.generations], o.n_initial << o.generations);
        ck_assert_uint_eq(results_of(stream).n_fragments, o.n_initial << o.generations);
    }
    sf_breakup_free(full);
    sf_breakup_free(stream);
}
END_TEST

START_TEST(threads_identical)
{
    for (int mode = 0; mode < 2; mode++) {
        sf_breakup_options o =
            base_options(0.75, 20, 22, sf_test_under_valgrind() ? 8 : 32, mode);
        sf_breakup_t *one = run_model(&o);
        o.n_threads = 2;
        sf_breakup_t *two = run_model(&o);
        assert_same_tables(one, two);
        if (mode == SF_BREAKUP_MODE_FULL) {
            size_t n = results_of(one).n_fragments;
            double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
            for (int32_t q = SF_BREAKUP_Q_A; q <= SF_BREAKUP_Q_INITIAL; q++) {
                SF_ASSERT_OK(sf_breakup_copy_fragments(one, q, 0, n, x));
                SF_ASSERT_OK(sf_breakup_copy_fragments(two, q, 0, n, y));
                ck_assert(memcmp(x, y, n * sizeof *x) == 0);
            }
            free(x);
            free(y);
        }
        SF_ASSERT_OK(sf_breakup_run(two)); /* a second run repeats the first */
        assert_same_tables(one, two);
        sf_breakup_free(one);
        sf_breakup_free(two);
    }
}
END_TEST

/* Mass is conserved exactly; counts add up; p = 1 gives exactly n0 2^G fragments. */
START_TEST(mass_and_counts)
{
    sf_breakup_options o = base_options(0.6, 5, 30, 300, SF_BREAKUP_MODE_FULL);
    sf_breakup_t *bk = run_model(&o);
    sf_breakup_results r = results_of(bk);
    ck_assert(r.mass_initial == r.mass_final);
    ck_assert(r.mass_initial > 0 && r.mass_initial < o.n_initial * o.m0);
    size_t n = r.n_fragments, ng;
    double *m = malloc(n * sizeof *m), sum = 0;
    SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_MASS, 0, n, m));
    for (size_t k = 0; k < n; k++) sum += m[k];
    ck_assert_double_eq_tol(sum / r.mass_initial, 1.0, 1e-12);
    free(m);
    uint64_t gen[63], total = 0;
    SF_ASSERT_OK(sf_breakup_copy_generation_counts(bk, gen, 63, &ng));
    ck_assert_uint_eq(ng, 31);
    for (size_t g = 0; g < ng; g++) total += gen[g];
    ck_assert_uint_eq(total, n);
    sf_breakup_free(bk);

    /* critical p = 1/2: expected finals per generation n0 (2p)^g (1 - p) = n0 / 2 */
    o = base_options(0.5, 5, 10, 20000, SF_BREAKUP_MODE_STREAM);
    bk = run_model(&o);
    SF_ASSERT_OK(sf_breakup_copy_generation_counts(bk, gen, 63, &ng));
    for (size_t g = 0; g < 10; g++)
        ck_assert_msg(fabs(gen[g] / 10000.0 - 1) < 0.05, "generation %zu: %llu", g,
                      (unsigned long long)gen[g]);
    ck_assert_double_eq_tol(gen[10] / 20000.0, 1.0, 0.05); /* (2p)^G n0 reach G */
    sf_breakup_free(bk);

    o = base_options(1.0, 3, 12, 7, SF_BREAKUP_MODE_FULL);
    o.initial_mass = SF_BREAKUP_MASS_FIXED;
    sf_clear_error();
    bk = run_model(&o);
    ck_assert_str_eq(sf_last_error(), ""); /* the empty tau window is NaN, not an error */
    r = results_of(bk);
    ck_assert_uint_eq(r.n_fragments, 7u << 12);
    ck_assert_uint_eq(r.max_generation, 12);
    ck_assert(r.mass_initial == 7.0 && r.mass_final == 7.0);
    ck_assert(isnan(r.tau) && r.tau_bins == 0); /* one mass only */
    sf_breakup_free(bk);
}
END_TEST

START_TEST(bad_options)
{
    sf_breakup_options o;
    sf_breakup_t *bk = (sf_breakup_t *)&o;
    const double bad_p[] = {0.0, -0.1, 1.0000001, NAN, INFINITY};
    for (size_t k = 0; k < sizeof bad_p / sizeof *bad_p; k++) {
        SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
        o.p = bad_p[k];
        SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
        ck_assert_ptr_null(bk);
        ck_assert_ptr_nonnull(strstr(sf_last_error(), "p="));
    }
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.aspect_ratio = 0.99;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "aspect_ratio=0.99"));
    o.aspect_ratio = NAN;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.generations = 63;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "generations=63"));
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.n_initial = 0;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "n_initial=0"));
#define BAD_FIELD(field, value)                                  \
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));                \
    o.field = value;                                             \
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);         \
    ck_assert_ptr_null(bk);                                      \
    ck_assert_ptr_nonnull(strstr(sf_last_error(), #field));
    BAD_FIELD(m0, 0.0);
    BAD_FIELD(side_rule, 2);
    BAD_FIELD(initial_mass, -1);
    BAD_FIELD(mode, 2);
    BAD_FIELD(n_threads, -1);
    BAD_FIELD(max_memory, 0);
    BAD_FIELD(m_bins_per_octave, 0);
    BAD_FIELD(rg_bins_per_octave, 65);
    BAD_FIELD(s_bins_per_octave, 0);
    BAD_FIELD(flags, 1);
#undef BAD_FIELD
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.fit_m_min = -1.0;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "fit_m window [-1"));
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.fit_rg_min = 2.0;
    o.fit_rg_max = 1.0;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "fit_rg"));
    /* struct sizes */
    SF_ASSERT_RC(sf_breakup_options_default(&o, 3), SF_EVERSION);
    SF_ASSERT_RC(sf_breakup_options_default(&o, sizeof o + 8), SF_EVERSION);
    SF_ASSERT_RC(sf_breakup_options_default(NULL, sizeof o), SF_EINVAL);
    SF_ASSERT_OK(SF_BREAKUP_OPTIONS_DEFAULT(&o));
    o.struct_size = 5;
    SF_ASSERT_RC(sf_breakup_create(&bk, &o), SF_EVERSION);
    ck_assert_ptr_null(bk);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "struct_size=5"));
    SF_ASSERT_RC(sf_breakup_create(NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_breakup_run(NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_breakup_rectangle(0, 1, NULL, NULL, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_breakup_rectangle(1, NAN, NULL, NULL, NULL, NULL), SF_EINVAL);
    sf_breakup_free(NULL);
}
END_TEST

START_TEST(accessor_errors)
{
    sf_breakup_options o = base_options(0.6, 20, 20, 20, SF_BREAKUP_MODE_FULL);
    sf_breakup_t *bk = NULL;
    SF_ASSERT_OK(sf_breakup_create(&bk, &o)); /* defaults are valid */
    sf_breakup_results r;
    r.struct_size = sizeof r;
    size_t n;
    double x[4];
    SF_ASSERT_RC(sf_breakup_get_results(bk, &r), SF_ESTATE);
    SF_ASSERT_RC(sf_breakup_copy_table(bk, SF_BREAKUP_TABLE_MASS, NULL, 0, &n), SF_ESTATE);
    SF_ASSERT_RC(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_A, 0, 1, x), SF_ESTATE);
    SF_ASSERT_OK(sf_breakup_run(bk));
    SF_ASSERT_RC(sf_breakup_copy_table(bk, 4, NULL, 0, &n), SF_EINVAL);
    SF_ASSERT_RC(sf_breakup_copy_table(bk, SF_BREAKUP_TABLE_S, x, 0, &n), SF_ERANGE);
    ck_assert_uint_gt(n, 0);
    uint64_t gen[4];
    SF_ASSERT_RC(sf_breakup_copy_generation_counts(bk, gen, 4, &n), SF_ERANGE);
    ck_assert_uint_eq(n, 21);
    size_t nf = results_of(bk).n_fragments;
    SF_ASSERT_RC(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_A, nf - 1, 2, x), SF_ERANGE);
    SF_ASSERT_RC(sf_breakup_copy_fragments(bk, 8, 0, 1, x), SF_EINVAL);
    SF_ASSERT_OK(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_RG, nf - 1, 1, x));
    r.struct_size = 2;
    SF_ASSERT_RC(sf_breakup_get_results(bk, &r), SF_EVERSION);
    sf_breakup_options back;
    back.struct_size = sizeof back;
    SF_ASSERT_OK(sf_breakup_get_options(bk, &back));
    ck_assert_double_eq(back.p, 0.6);
    ck_assert_uint_gt(sf_breakup_memory_bytes(bk), nf * 8);
    ck_assert_uint_lt(sf_breakup_memory_bytes(bk), nf * 8 + 200000);
    sf_breakup_free(bk);

    /* streaming mode keeps no fragments */
    o.mode = SF_BREAKUP_MODE_STREAM;
    bk = run_model(&o);
    SF_ASSERT_RC(sf_breakup_copy_fragments(bk, SF_BREAKUP_Q_A, 0, 1, x), SF_ESTATE);
    sf_breakup_free(bk);

    /* the memory cap of full mode is a clean error, and the handle stays usable */
    o = base_options(0.75, 20, 30, 20, SF_BREAKUP_MODE_FULL);
    o.max_memory = 100000;
    SF_ASSERT_OK(sf_breakup_create(&bk, &o));
    SF_ASSERT_RC(sf_breakup_run(bk), SF_ERANGE);
    ck_assert_ptr_nonnull(strstr(sf_breakup_errmsg(bk), "max_memory=100000"));
    SF_ASSERT_RC(sf_breakup_get_results(bk, &r), SF_ESTATE);
    sf_breakup_free(bk);
}
END_TEST

START_TEST(abi_layout)
{
    ck_assert_uint_eq(sizeof(sf_breakup_options), 152);
    ck_assert_uint_eq(sizeof(sf_breakup_results), 168);
    ck_assert_int_eq(SF_BREAKUP_TABLE_COLS, 5);
    ck_assert_int_eq(SF_BREAKUP_MODE_STREAM, 1);
    ck_assert_int_eq(SF_BREAKUP_Q_INITIAL, 7);
}
END_TEST

Suite *sf_breakup_suite(void);
Suite *sf_breakup_suite(void)
{
    Suite *s = suite_create("breakup");
    TCase *c = tcase_create("core");
    tcase_set_timeout(c, 120);
    tcase_add_loop_test(c, tau_matches_theory, 0, (int)(sizeof tau_cases / sizeof *tau_cases));
    tcase_add_test(c, alpha_isotropic);
    tcase_add_test(c, square_shape_factor);
    tcase_add_test(c, equal_rule_keeps_elongation);
    tcase_add_test(c, full_equals_stream);
    tcase_add_loop_test(c, stream_walk_matches_full, 0,
                        (int)(sizeof walk_cases / sizeof *walk_cases));
    tcase_add_test(c, threads_identical);
    tcase_add_test(c, mass_and_counts);
    suite_add_tcase(s, c);
    TCase *e = tcase_create("errors");
    tcase_set_timeout(e, 60);
    tcase_add_test(e, bad_options);
    tcase_add_test(e, accessor_errors);
    suite_add_tcase(s, e);
    TCase *a = tcase_create("abi");
    tcase_add_test(a, abi_layout);
    suite_add_tcase(s, a);
    return s;
}
