/* The integrator against analytic results: spring period, breathing mode, membrane
 * strain under pressure, energy conservation and ledger, breaking exactly at the
 * threshold, determinism (threads, checkpoint) and error handling. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "sf_test.h"

static sf_sim_options opts(void)
{
    sf_sim_options o;
    ck_assert_int_eq(SF_SIM_OPTIONS_DEFAULT(&o), SF_OK);
    return o;
}

/* The tests' step counts and loads were chosen on the minimum-distance 0.5 mesh (the
 * default of 0.1.0): a finer minimum distance means a smaller dt, so fixed step counts
 * would cover less time. The physics tested does not depend on the placement. */
static sf_mesh_t *mesh_n(uint32_t n, uint64_t seed)
{
    sf_mesh_options mo;
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&mo));
    mo.min_dist_frac = 0.5;
    mo.n_points = n;
    mo.seed = seed;
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create(&m, &mo));
    return m;
}

static sf_sim_energy energy(const sf_sim_t *s)
{
    sf_sim_energy e = {.struct_size = sizeof e};
    SF_ASSERT_OK(sf_sim_get_energy(s, &e));
    return e;
}

static double mean_radius(const sf_sim_t *s)
{
    size_t n;
    const double *x = sf_sim_positions(s, &n);
    double r = 0;
    for (size_t i = 0; i < n; i++) r += sqrt(x[3 * i] * x[3 * i] + x[3 * i + 1] * x[3 * i + 1] + x[3 * i + 2] * x[3 * i + 2]);
    return r / (double)n;
}

/* A two-node network along x with masses m1, m2 and stiffness k. */
static sf_sim_t *two_nodes(double m1, double m2, double k, const sf_sim_options *o)
{
    static const double x[6] = {0, 0, 0, 1, 0, 0};
    double m[2] = {m1, m2}, kk[1] = {k};
    static const uint32_t springs[2] = {0, 1};
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = 2, .n_springs = 1,
                          .positions = x, .masses = m, .springs = springs, .stiffness = kk};
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, o));
    return s;
}

static double extension(const sf_sim_t *s)
{
    const double *x = sf_sim_positions(s, NULL);
    double dx = x[3] - x[0], dy = x[4] - x[1], dz = x[5] - x[2];
    return sqrt(dx * dx + dy * dy + dz * dz) - 1.0;
}

START_TEST(two_node_period)
{
    sf_sim_options o = opts();
    o.zeta = 0;
    o.eps_c = 5; /* never breaks */
    const double m1 = 1.0, m2 = 3.0, k = 2.0, mu = m1 * m2 / (m1 + m2);
    sf_sim_t *s = two_nodes(m1, m2, k, &o);
    double v[6] = {-0.003, 0, 0, 0.001, 0, 0}; /* zero momentum, extension rate 0.004 */
    SF_ASSERT_OK(sf_sim_set_velocities(s, v, 2));
    /* upward zero crossings of the extension, linearly interpolated */
    double prev = extension(s), tprev = 0, first = -1, last = -1;
    int crossings = 0;
    while (sf_sim_time(s) < 40) {
        SF_ASSERT_OK(sf_sim_step(s, 1));
        double e = extension(s), t = sf_sim_time(s);
        if (prev < 0 && e >= 0) {
            double tc = tprev + (t - tprev) * (-prev) / (e - prev);
            if (first < 0) first = tc; else { last = tc; crossings++; }
        }
        prev = e;
        tprev = t;
    }
    ck_assert_int_ge(crossings, 5);
    double period = (last - first) / crossings, expect = 2 * M_PI * sqrt(mu / k);
    ck_assert_msg(fabs(period / expect - 1) < 1e-3, "period %.6f, expected %.6f", period, expect);
    sf_sim_free(s);
}
END_TEST

START_TEST(breaks_exactly_at_threshold)
{
    sf_sim_options o = opts();
    o.zeta = 0;
    o.eps_c = 0.01;
    o.dt_safety = 0.05;
    sf_sim_t *s = two_nodes(1, 1, 0.01, &o);
    double v[6] = {-0.01, 0, 0, 0.01, 0, 0};
    SF_ASSERT_OK(sf_sim_set_velocities(s, v, 2));
    double prev = extension(s);
    while (sf_sim_n_broken(s) == 0 && sf_sim_time(s) < 100) {
        prev = extension(s);
        SF_ASSERT_OK(sf_sim_step(s, 1));
    }
    ck_assert_uint_eq(sf_sim_n_broken(s), 1);
    ck_assert_uint_eq(sf_sim_broken(s, NULL)[0], 1);
    sf_sim_break b[2];
    size_t n = 0;
    SF_ASSERT_OK(sf_sim_copy_breaks(s, b, 2, &n));
    ck_assert_uint_eq(n, 1);
    ck_assert_uint_eq(b[0].spring, 0);
    ck_assert_uint_eq(b[0].step, sf_sim_steps(s));
    ck_assert(b[0].time == sf_sim_time(s)); /* stored as the step, time = step dt */
    ck_assert_msg(b[0].strain > 0.01 && prev <= 0.01, "broke at strain %g, previous step %g",
                  b[0].strain, prev);
    ck_assert(fabs(b[0].strain - extension(s)) < 1e-15);
    /* the pieces then fly apart freely (after the half kick that completes the
     * breaking step): kinetic energy stays constant */
    SF_ASSERT_OK(sf_sim_step(s, 1));
    sf_sim_energy e0 = energy(s);
    SF_ASSERT_OK(sf_sim_step(s, 100));
    sf_sim_energy e1 = energy(s);
    ck_assert(e1.elastic == 0 && fabs(e1.kinetic - e0.kinetic) < 1e-12 * e0.kinetic);
    /* the ledger books the spring energy as broken: what is left is the integrator error */
    ck_assert_msg(fabs(e1.balance_error) < 0.01 * e1.broken, "balance %g of %g (broken %g)",
                  e1.balance_error, e1.input, e1.broken);
    sf_sim_free(s);
}
END_TEST

START_TEST(most_strained_rule)
{
    /* a chain 0-1-2 pre-strained at the start: spring 1 (strain 0.05) beats spring 0 (0.03) */
    static const double x[9] = {0, 0, 0, 1.03, 0, 0, 2.08, 0, 0};
    static const double m[3] = {1, 1, 1}, k[2] = {1, 1}, l0[2] = {1, 1};
    static const uint32_t springs[4] = {0, 1, 1, 2};
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = 3, .n_springs = 2, .positions = x,
                          .masses = m, .springs = springs, .rest_lengths = l0, .stiffness = k};
    sf_sim_options o = opts();
    o.eps_c = 0.02;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, &o));
    ck_assert_uint_eq(sf_sim_n_broken(s), 2);
    sf_sim_free(s);
    o.break_rule = SF_BREAK_MOST_STRAINED;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, &o));
    ck_assert_uint_eq(sf_sim_n_broken(s), 1);
    ck_assert_uint_eq(sf_sim_broken(s, NULL)[1], 1);
    sf_sim_energy e = energy(s);
    ck_assert(fabs(e.broken - 0.5 * 0.05 * 0.05) < 1e-12);
    sf_sim_free(s);
}
END_TEST

START_TEST(breathing_mode_frequency)
{
    uint32_t n = sf_test_under_valgrind() ? 1500 : 5000;
    sf_mesh_t *m = mesh_n(n, 3);
    sf_sim_options o = opts();
    o.cross_section = SF_CROSS_SECTION_VORONOI; /* the balanced construction of notes 3.4 */
    o.zeta = 0;
    o.eps_c = 5;
    o.v0 = 1e-3;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    /* r(t) - R ~ A sin(omega t): find the downward (T/2) and next upward (T) crossings */
    double prev = 0, tprev = 0, half = -1, full = -1;
    while (full < 0 && sf_sim_time(s) < 10) {
        SF_ASSERT_OK(sf_sim_step(s, 1));
        double d = mean_radius(s) - 1.0, t = sf_sim_time(s);
        double tc = tprev + (t - tprev) * prev / (prev - d);
        if (prev > 0 && d <= 0) half = tc;
        if (half > 0 && prev < 0 && d >= 0) full = tc;
        prev = d;
        tprev = t;
    }
    double omega = 2 * M_PI / full, expect = sqrt(2.0) / 1.0;
    ck_assert_msg(fabs(omega / expect - 1) < 0.01, "omega %.5f (half period %.4f), expected %.5f",
                  omega, half, expect);
    ck_assert(fabs(sf_sim_breathing_omega(s) - expect) < 1e-12);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

START_TEST(energy_conserved_default_dt)
{
    const int valgrind = sf_test_under_valgrind();
    sf_mesh_t *m = mesh_n(5000, 5);
    sf_sim_options o = opts();
    o.zeta = 0;
    o.eps_c = 5;
    o.v0 = 0.005;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    const int chunks = 20, per = valgrind ? 50 : 500; /* 10^4 steps natively */
    double err[20], maxerr = 0;
    for (int c = 0; c < chunks; c++) {
        SF_ASSERT_OK(sf_sim_step(s, per));
        sf_sim_energy e = energy(s);
        err[c] = e.balance_error / e.input;
        if (getenv("SF_TEST_VERBOSE")) fprintf(stderr, "energy error %d %g\n", c, err[c]);
        if (fabs(err[c]) > maxerr) maxerr = fabs(err[c]);
    }
    ck_assert_msg(maxerr < 1e-5, "max relative energy error %g", maxerr);
    /* no secular drift: the error is bounded (it grows while the impact energy spreads
     * from the breathing mode into faster modes, then stays); a drift from zero would
     * make the second half's largest error about twice the first half's */
    double a = 0, b = 0;
    for (int c = 0; c < chunks / 2; c++) {
        if (fabs(err[c]) > a) a = fabs(err[c]);
        if (fabs(err[chunks / 2 + c]) > b) b = fabs(err[chunks / 2 + c]);
    }
    ck_assert_msg(b < 1.5 * a + 1e-7, "drift: largest |error| %g in the first half, %g in the second", a, b);
    ck_assert_uint_eq(sf_sim_n_broken(s), 0);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

START_TEST(membrane_strain_under_pressure)
{
    sf_mesh_t *m = mesh_n(1000, 7);
    sf_sim_options o = opts();
    o.cross_section = SF_CROSS_SECTION_VORONOI;
    o.eps_c = 5;
    o.p0 = 1e-3;
    o.gamma = 1.0; /* about half of critical for the breathing mode */
    o.stop_rule = SF_STOP_TMAX;
    o.t_max = 20;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    SF_ASSERT_OK(sf_sim_run(s));
    ck_assert(sf_sim_time(s) >= 20 && sf_sim_time(s) < 20 + 2 * sf_sim_dt(s));
    /* membrane strain: the strain of the springs averaged with weights w l (each spring's
     * share of the area), i.e. half the trace of the mean strain tensor */
    size_t ne;
    const uint32_t *sp = sf_mesh_springs(m, &ne);
    const double *l0 = sf_mesh_spring_lengths(m, NULL), *w = sf_mesh_spring_dual_lengths(m, NULL);
    const double *x = sf_sim_positions(s, NULL);
    double sum = 0, wsum = 0;
    for (size_t q = 0; q < ne; q++) {
        const double *a = x + 3 * sp[2 * q], *b = x + 3 * sp[2 * q + 1];
        double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
        sum += w[q] * (d - l0[q]);
        wsum += w[q] * l0[q];
    }
    double eps = sum / wsum, expect = o.p0 * 1.0 / (2 * 1.0 * 1.0);
    ck_assert_msg(fabs(eps / expect - 1) < 0.02, "strain %g, expected %g", eps, expect);
    sf_sim_energy e = energy(s);
    /* work P dV against the enclosed volume change, and the ledger closes */
    ck_assert(e.pressure_work > 0);
    ck_assert_msg(fabs(e.balance_error) < 1e-3 * e.pressure_work, "balance %g of work %g",
                  e.balance_error, e.pressure_work);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

/* Ledger with breaking, dashpots, viscous damping and one other ingredient each; or one
 * and two threads with the dashpots alone (no viscous damping: the kicks fused into the
 * force loops, each clearing its nodes' damping forces). */
START_TEST(ledger_balance)
{
    sf_mesh_t *m = mesh_n(800, 11);
    sf_sim_options o = opts();
    o.v0 = 0.06;
    o.gamma = 0.05;
    switch (_i) {
    case 1: o.p0 = 0.01; o.pressure_mode = SF_PRESSURE_INTACT; o.v0 = 0.02; break;
    case 2: o.bending = 1; o.thickness = 0.05; o.theta_c = 0.05; break;
    case 3: o.wall = 1; o.wall_speed = 0.05; break;
    case 4: o.threshold_rule = SF_THRESHOLD_WEIBULL; o.p0 = 0.02; o.pressure_mode = SF_PRESSURE_PULSE; o.pulse_duration = 0.5; o.v0 = 0; break;
    case 5: o.threads = 2; o.gamma = 0; break; /* the dashpots alone: the fused kicks */
    case 6: o.threads = 1; o.gamma = 0; break;
    default: break;
    }
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    SF_ASSERT_OK(sf_sim_step(s, sf_test_under_valgrind() ? 300 : 1500));
    sf_sim_energy e = energy(s);
    double scale = e.input + e.pressure_work;
    ck_assert_msg(sf_sim_n_broken(s) > 0, "case %d: nothing broke", _i);
    ck_assert(e.damped > 0 && e.broken > 0);
    ck_assert_msg(fabs(e.balance_error) < 2e-3 * scale, "case %d: balance %g of %g (K %g U %g D %g B %g W %g H %g P %g)",
                  _i, e.balance_error, scale, e.kinetic, e.elastic, e.damped, e.broken, e.wall, e.hinge, e.pressure_work);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

START_TEST(wall_bounce)
{
    sf_mesh_t *m = mesh_n(600, 13);
    sf_sim_options o = opts();
    o.wall = 1;
    o.wall_speed = 0.01;
    o.eps_c = 5;
    o.zeta = 0;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    double zmin = 0;
    for (int k = 0; k < 60; k++) {
        SF_ASSERT_OK(sf_sim_step(s, 100));
        const double *x = sf_sim_positions(s, NULL);
        for (size_t i = 0; i < 600; i++) if (x[3 * i + 2] < zmin) zmin = x[3 * i + 2];
    }
    /* momentum reversed by the plane; frictionless: no tangential momentum appears */
    ck_assert_msg(zmin > -1.0 - 0.02, "nodes went %g below the plane", -1.0 - zmin);
    const double *v = sf_sim_velocities(s, NULL), *mass = sf_sim_masses(s, NULL);
    double pz = 0, px = 0, M = 0;
    for (size_t i = 0; i < 600; i++) { pz += mass[i] * v[3 * i + 2]; px += mass[i] * v[3 * i]; M += mass[i]; }
    ck_assert_msg(pz / M > 0.002, "centre of mass velocity %g after the bounce", pz / M);
    ck_assert(fabs(px / M) < 1e-9);
    sf_sim_energy e = energy(s);
    ck_assert(fabs(e.balance_error) < 1e-4 * e.input);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

static void run_and_compare(const sf_sim_t *a, const sf_sim_t *b)
{
    size_t n = sf_sim_n_nodes(a), ne = sf_sim_n_springs(a);
    ck_assert_uint_eq(sf_sim_steps(a), sf_sim_steps(b));
    ck_assert_uint_eq(sf_sim_n_broken(a), sf_sim_n_broken(b));
    ck_assert(memcmp(sf_sim_positions(a, NULL), sf_sim_positions(b, NULL), 24 * n) == 0);
    ck_assert(memcmp(sf_sim_velocities(a, NULL), sf_sim_velocities(b, NULL), 24 * n) == 0);
    ck_assert(memcmp(sf_sim_broken(a, NULL), sf_sim_broken(b, NULL), ne) == 0);
    sf_sim_energy ea = energy(a), eb = energy(b);
    ck_assert(memcmp(&ea, &eb, sizeof ea) == 0);
    size_t na = 0, nb = 0;
    int rc0 = sf_sim_copy_breaks(a, NULL, 0, &na);
    ck_assert_int_eq(rc0, na ? SF_ERANGE : SF_OK);
    sf_sim_break *ba = malloc(sizeof *ba * (na + 1)), *bb = malloc(sizeof *bb * (na + 1));
    SF_ASSERT_OK(sf_sim_copy_breaks(a, ba, na + 1, &na));
    SF_ASSERT_OK(sf_sim_copy_breaks(b, bb, na + 1, &nb));
    ck_assert_uint_eq(na, nb);
    ck_assert(memcmp(ba, bb, sizeof *ba * na) == 0);
    free(ba);
    free(bb);
}

/* run_and_compare, then free both and the mesh */
static void compare_and_free(sf_sim_t *a, sf_sim_t *b, sf_mesh_t *m)
{
    run_and_compare(a, b);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}

/* 1 thread against 2 (damped; viscous damping; with bending and pressure) and, undamped,
 * against 3: more threads than this machine's two cores (the step team then waits by
 * yielding the core). */
START_TEST(threads_bitwise_identical)
{
    sf_mesh_t *m = mesh_n(3000, 17);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    o.gamma = _i == 2 ? 0 : 0.01;
    o.zeta = _i == 2 ? 0 : o.zeta;
    o.bending = (_i & 1);
    o.thickness = 0.05;
    o.p0 = (_i & 1) ? 0.01 : 0;
    o.pressure_mode = SF_PRESSURE_INTACT;
    sf_sim_t *a = NULL, *b = NULL;
    o.threads = 1;
    SF_ASSERT_OK(sf_sim_create(&a, m, &o));
    o.threads = _i == 2 ? 3 : 2;
    SF_ASSERT_OK(sf_sim_create(&b, m, &o));
    SF_ASSERT_OK(sf_sim_step(a, 250));
    SF_ASSERT_OK(sf_sim_step(b, 250));
    ck_assert(sf_sim_n_broken(a) > 100);
    compare_and_free(a, b, m);
}
END_TEST

/* Undamped with breaking: one call of K steps (the force loop drifts ahead for the next
 * step, except around break candidates and block boundaries) against K calls of one
 * step (never drifts ahead): bitwise the same, with 1 and 2 threads and both break
 * rules. */
START_TEST(one_call_equals_single_steps)
{
    sf_mesh_t *m = mesh_n(1500, 23);
    sf_sim_options o = opts();
    o.zeta = 0;
    o.v0 = 0.05;
    o.threshold_rule = SF_THRESHOLD_UNIFORM;
    o.threads = 1 + (uint32_t)(_i & 1);
    o.break_rule = _i < 2 ? SF_BREAK_ALL : SF_BREAK_MOST_STRAINED;
    sf_sim_t *a = NULL, *b = NULL;
    SF_ASSERT_OK(sf_sim_create(&a, m, &o));
    SF_ASSERT_OK(sf_sim_create(&b, m, &o));
    const uint64_t K = sf_test_under_valgrind() ? 120 : 400;
    SF_ASSERT_OK(sf_sim_step(a, K));
    for (uint64_t k = 0; k < K; k++) SF_ASSERT_OK(sf_sim_step(b, 1));
    ck_assert_uint_gt(sf_sim_n_broken(a), 10);
    compare_and_free(a, b, m);
}
END_TEST

START_TEST(checkpoint_resume_identical)
{
    sf_mesh_t *m = mesh_n(1500, 19);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    o.gamma = 0.01;
    o.threshold_rule = SF_THRESHOLD_UNIFORM;
    o.bending = (_i & 1);
    o.thickness = 0.05;
    o.p0 = (_i & 1) ? 0.01 : 0;
    o.pressure_mode = SF_PRESSURE_INTACT;
    o.wall = (_i & 1);
    o.threads = _i < 2 ? 1 : 2; /* with threads the loaded state refills the ghost copies */
    sf_sim_t *a = NULL, *b = NULL;
    SF_ASSERT_OK(sf_sim_create(&a, m, &o));
    SF_ASSERT_OK(sf_sim_step(a, 200));
    char path[512];
    snprintf(path, sizeof path, "%s/ckpt%d.bin", sf_test_tmpdir(), _i);
    SF_ASSERT_OK(sf_sim_save(a, path));
    SF_ASSERT_OK(sf_sim_step(a, 200));
    SF_ASSERT_OK(sf_sim_load(&b, path));
    SF_ASSERT_OK(sf_sim_step(b, 200));
    ck_assert(sf_sim_n_broken(a) > 0);
    compare_and_free(a, b, m);
}
END_TEST

/* Positions and velocities set between calls reach the other threads' copies of the
 * boundary nodes (sf_sim_ghost.c): 2 threads against 1, undamped and damped. */
START_TEST(set_state_threads_same_bits)
{
    sf_mesh_t *m = mesh_n(1500, 29);
    sf_sim_options o = opts();
    o.v0 = 0.03;
    o.zeta = _i ? 0.5 : 0.0;
    sf_sim_t *s[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        o.threads = 1 + (uint32_t)k;
        SF_ASSERT_OK(sf_sim_create(&s[k], m, &o));
        SF_ASSERT_OK(sf_sim_step(s[k], 100));
    }
    const size_t n = sf_sim_n_nodes(s[0]);
    double *x = malloc(sizeof *x * 3 * n), *v = malloc(sizeof *v * 3 * n);
    ck_assert_ptr_nonnull(x);
    ck_assert_ptr_nonnull(v);
    for (int k = 0; k < 2; k++) {
        /* a small radial push and a velocity kick, the same for both */
        memcpy(x, sf_sim_positions(s[k], NULL), sizeof *x * 3 * n);
        memcpy(v, sf_sim_velocities(s[k], NULL), sizeof *v * 3 * n);
        for (size_t i = 0; i < 3 * n; i++) {
            x[i] *= 1.0 + 1e-4 * (double)(i % 7);
            v[i] = 1.5 * v[i] + 1e-3 * (double)(i % 5);
        }
        SF_ASSERT_OK(sf_sim_set_positions(s[k], x, n));
        SF_ASSERT_OK(sf_sim_set_velocities(s[k], v, n));
        SF_ASSERT_OK(sf_sim_step(s[k], 150));
    }
    free(x);
    free(v);
    ck_assert_uint_gt(sf_sim_n_broken(s[0]), 0);
    compare_and_free(s[0], s[1], m);
}
END_TEST

static int cancel_at(const sf_progress *p, void *user)
{
    ck_assert_uint_ge(p->struct_size, sizeof *p);
    return p->step >= *(uint64_t *)user;
}

START_TEST(cancel_and_resume)
{
    sf_mesh_t *m = mesh_n(500, 23);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    sf_sim_t *a = NULL, *b = NULL;
    SF_ASSERT_OK(sf_sim_create(&a, m, &o));
    SF_ASSERT_OK(sf_sim_create(&b, m, &o));
    uint64_t at = 60;
    SF_ASSERT_OK(sf_sim_set_progress(b, 10, cancel_at, &at));
    SF_ASSERT_RC(sf_sim_step(b, 200), SF_ECANCELED);
    ck_assert_uint_eq(sf_sim_steps(b), 60);
    ck_assert_ptr_nonnull(strstr(sf_sim_errmsg(b), "progress"));
    SF_ASSERT_OK(sf_sim_set_progress(b, 0, NULL, NULL));
    SF_ASSERT_OK(sf_sim_step(b, 140));
    ck_assert_str_eq(sf_sim_errmsg(b), "");
    SF_ASSERT_OK(sf_sim_step(a, 200));
    run_and_compare(a, b);
    /* a stop request cancels before the next step, then is cleared */
    sf_sim_request_stop(a);
    SF_ASSERT_RC(sf_sim_step(a, 5), SF_ECANCELED);
    ck_assert_uint_eq(sf_sim_steps(a), 200);
    SF_ASSERT_OK(sf_sim_step(a, 5));
    ck_assert_uint_eq(sf_sim_steps(a), 205);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

/* A stop requested from another thread while the steps drift ahead (undamped, no
 * progress report, so every step but the last is certain to be followed by another)
 * still cancels the call within a step, and leaves a state that continues exactly. */
typedef struct { sf_sim_t *sim; uint64_t n; int rc; } step_job;
static void *step_thread(void *user)
{
    step_job *j = user;
    j->rc = sf_sim_step(j->sim, j->n);
    return NULL;
}

START_TEST(stop_request_from_another_thread)
{
    sf_mesh_t *m = mesh_n(500, 23);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    o.zeta = 0;
    for (int threads = 1; threads <= 2; threads++) {
        o.threads = threads;
        sf_sim_t *a = NULL, *b = NULL;
        SF_ASSERT_OK(sf_sim_create(&a, m, &o));
        SF_ASSERT_OK(sf_sim_create(&b, m, &o));
        /* many seconds of steps, unless the stop acts */
        step_job job = {a, 50u * 1000 * 1000, -1};
        pthread_t t;
        ck_assert_int_eq(pthread_create(&t, NULL, step_thread, &job), 0);
        const struct timespec pause = {0, 30 * 1000 * 1000};
        nanosleep(&pause, NULL);
        sf_sim_request_stop(a);
        pthread_join(t, NULL);
        ck_assert_int_eq(job.rc, SF_ECANCELED);
        ck_assert_ptr_nonnull(strstr(sf_sim_errmsg(a), "stop requested"));
        const uint64_t done = sf_sim_steps(a);
        ck_assert_uint_lt(done, job.n);
        SF_ASSERT_OK(sf_sim_step(a, 7));
        SF_ASSERT_OK(sf_sim_step(b, done + 7));
        run_and_compare(a, b);
        sf_sim_free(a);
        sf_sim_free(b);
    }
    sf_mesh_free(m);
}
END_TEST

/* The caller's positions are a copy of the library's padded, double-buffered ones: at
 * a fixed address, and current after every call and inside the progress callback,
 * also while the force loop drifts ahead (undamped, two threads) between reports. */
typedef struct { const sf_sim_t *sim; uint64_t at; double *x; } snap_at;
static int snapshot(const sf_progress *p, void *user)
{
    snap_at *w = user;
    size_t n = 0;
    const double *x = sf_sim_positions(w->sim, &n);
    if (p->step == w->at) memcpy(w->x, x, sizeof *x * 3 * n);
    return 0;
}

START_TEST(positions_published)
{
    sf_mesh_t *m = mesh_n(1500, 29);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    o.zeta = 0;
    o.threads = 1 + (uint32_t)_i;
    sf_sim_t *a = NULL, *b = NULL;
    SF_ASSERT_OK(sf_sim_create(&a, m, &o));
    SF_ASSERT_OK(sf_sim_create(&b, m, &o));
    size_t n = 0;
    const double *xa = sf_sim_positions(a, &n);
    double *snap = calloc(3 * n, sizeof *snap);
    snap_at w = {a, 150, snap};
    SF_ASSERT_OK(sf_sim_set_progress(a, 50, snapshot, &w));
    SF_ASSERT_OK(sf_sim_step(a, 301));
    ck_assert_ptr_eq(sf_sim_positions(a, NULL), xa);
    SF_ASSERT_OK(sf_sim_step(b, 150));
    ck_assert_msg(memcmp(snap, sf_sim_positions(b, NULL), sizeof *snap * 3 * n) == 0,
                  "positions seen by the callback at step 150 differ");
    SF_ASSERT_OK(sf_sim_step(b, 151));
    ck_assert(sf_sim_n_broken(a) > 0);
    run_and_compare(a, b);
    free(snap);
    sf_sim_free(a);
    sf_sim_free(b);
    sf_mesh_free(m);
}
END_TEST

START_TEST(run_stops_after_quiet_time)
{
    sf_sim_options o = opts();
    o.eps_c = 5;
    o.quiet_time = 2.0;
    sf_sim_t *s = two_nodes(1, 1, 1, &o);
    SF_ASSERT_OK(sf_sim_run(s));
    ck_assert(sf_sim_time(s) >= 2.0 && sf_sim_time(s) < 2.0 + 1.5 * sf_sim_dt(s));
    SF_ASSERT_OK(sf_sim_run(s)); /* already relaxed: no step */
    ck_assert(sf_sim_time(s) < 2.0 + 1.5 * sf_sim_dt(s));
    sf_sim_free(s);
    /* t_min delays the quiet stop, t_max caps it */
    o.t_min = 3.0;
    s = two_nodes(1, 1, 1, &o);
    SF_ASSERT_OK(sf_sim_run(s));
    ck_assert(sf_sim_time(s) >= 3.0 && sf_sim_time(s) < 3.0 + 1.5 * sf_sim_dt(s));
    sf_sim_free(s);
    o.t_max = 1.0;
    s = two_nodes(1, 1, 1, &o);
    SF_ASSERT_OK(sf_sim_run(s));
    ck_assert(sf_sim_time(s) >= 1.0 && sf_sim_time(s) < 1.0 + 1.5 * sf_sim_dt(s));
    sf_sim_free(s);
}
END_TEST

START_TEST(output_files)
{
    sf_mesh_t *m = mesh_n(300, 29);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/out", sf_test_tmpdir());
    mkdir(dir, 0700);
    SF_ASSERT_OK(sf_sim_set_output(s, dir, 50, 10));
    SF_ASSERT_OK(sf_sim_step(s, 100));
    struct stat st;
    snprintf(path, sizeof path, "%s/sim_00000100.vtp", dir);
    ck_assert_int_eq(stat(path, &st), 0);
    snprintf(path, sizeof path, "%s/sim.pvd", dir);
    FILE *fp = fopen(path, "r");
    ck_assert_ptr_nonnull(fp);
    char buf[4096];
    size_t len = fread(buf, 1, sizeof buf - 1, fp);
    buf[len] = 0;
    fclose(fp);
    ck_assert_ptr_nonnull(strstr(buf, "sim_00000050.vtp"));
    snprintf(path, sizeof path, "%s/series.csv", dir);
    fp = fopen(path, "r");
    ck_assert_ptr_nonnull(fp);
    int lines = 0, c;
    while ((c = fgetc(fp)) != EOF) lines += (c == '\n');
    fclose(fp);
    ck_assert_int_eq(lines, 1 + 1 + 10); /* header, t = 0, every 10 of 100 steps */
    uint32_t *lab = calloc(300, sizeof *lab);
    snprintf(path, sizeof path, "%s/final.vtp", dir);
    SF_ASSERT_OK(sf_sim_write_vtp(s, path, lab, 300));
    SF_ASSERT_RC(sf_sim_write_vtp(s, path, lab, 299), SF_EINVAL);
    free(lab);
    snprintf(path, sizeof path, "%s/no/such/dir/x.vtp", dir);
    SF_ASSERT_RC(sf_sim_write_vtp(s, path, NULL, 0), SF_EIO);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

START_TEST(bad_options)
{
    sf_mesh_t *m = mesh_n(200, 31);
    sf_sim_t *s = (sf_sim_t *)m;
    sf_sim_options o = opts();
#define BAD_OPT(field, value)                                                \
    do {                                                                     \
        o = opts();                                                          \
        o.field = value;                                                     \
        s = (sf_sim_t *)m;                                                   \
        SF_ASSERT_RC(sf_sim_create(&s, m, &o), SF_EINVAL);                   \
        ck_assert_ptr_null(s);                                               \
        ck_assert_msg(strstr(sf_last_error(), #field) != NULL, "%s", sf_last_error()); \
    } while (0)
    BAD_OPT(young, 0);
    BAD_OPT(density, -1);
    BAD_OPT(thickness, NAN);
    BAD_OPT(cross_section, 2);
    BAD_OPT(mass_rule, -1);
    BAD_OPT(threshold_rule, 3);
    BAD_OPT(break_rule, 2);
    BAD_OPT(eps_c, 0);
    BAD_OPT(threshold_width, 1.5);
    BAD_OPT(weibull_modulus, 0);
    BAD_OPT(zeta, -0.1);
    BAD_OPT(gamma, INFINITY);
    BAD_OPT(bending, 2);
    BAD_OPT(pressure_mode, 3);
    BAD_OPT(theta_c, -1);
    BAD_OPT(p0, -1);
    BAD_OPT(v0, NAN);
    BAD_OPT(wall, 5);
    BAD_OPT(wall_speed, -1);
    BAD_OPT(dt_safety, 1.5);
    BAD_OPT(t_max, -1);
    BAD_OPT(quiet_time, NAN);
    o = opts();
    o.pressure_mode = SF_PRESSURE_PULSE;
    SF_ASSERT_RC(sf_sim_create(&s, m, &o), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "pulse_duration"));
    /* an unstable time step */
    o = opts();
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    double lim = sf_sim_dt_limit(s);
    sf_sim_free(s);
    o.dt = 1.01 * lim;
    SF_ASSERT_RC(sf_sim_create(&s, m, &o), SF_EUNSTABLE);
    ck_assert_ptr_null(s);
    o.dt = 0.99 * lim;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    ck_assert(sf_sim_dt(s) == o.dt);
    /* setters validate */
    double *v = calloc(600, sizeof *v);
    SF_ASSERT_RC(sf_sim_set_velocities(s, v, 199), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_sim_errmsg(s), "n=199"));
    v[7] = NAN;
    SF_ASSERT_RC(sf_sim_set_positions(s, v, 200), SF_EINVAL);
    free(v);
    size_t nb = 7;
    SF_ASSERT_RC(sf_sim_copy_breaks(s, NULL, 0, NULL), SF_EINVAL);
    SF_ASSERT_OK(sf_sim_copy_breaks(s, NULL, 0, &nb));
    ck_assert_uint_eq(nb, 0);
    sf_sim_free(s);
    /* struct sizes and NULLs */
    o = opts();
    o.struct_size = 7;
    SF_ASSERT_RC(sf_sim_create(&s, m, &o), SF_EVERSION);
    SF_ASSERT_RC(sf_sim_options_default(&o, 3), SF_EVERSION);
    SF_ASSERT_RC(sf_sim_create(&s, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_sim_step(NULL, 1), SF_EINVAL);
    sf_sim_free(NULL);
    sf_mesh_free(m);
}
END_TEST

START_TEST(bad_networks)
{
    static const double x[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    double mass[3] = {1, 1, 1}, k[3] = {1, 1, 1};
    uint32_t springs[6] = {0, 1, 1, 2, 2, 0}, tri[3] = {0, 1, 2};
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = 3, .n_springs = 3, .n_triangles = 1,
                          .positions = x, .masses = mass, .springs = springs, .stiffness = k,
                          .triangles = tri};
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, NULL));
    sf_sim_free(s);
    springs[5] = 1; /* duplicate of spring 0 (reversed) */
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "same nodes"));
    springs[5] = 3;
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EINVAL);
    springs[5] = 0;
    mass[1] = 0;
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "masses[1]"));
    mass[1] = 1;
    k[2] = NAN;
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EINVAL);
    k[2] = 1;
    tri[2] = 9;
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EINVAL);
    tri[2] = 2;
    net.n_springs = 2; /* triangle edge (2, 0) is no spring */
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "not a spring"));
    net.n_springs = 3;
    net.struct_size = 8;
    SF_ASSERT_RC(sf_sim_create_network(&s, &net, NULL), SF_EVERSION);
    ck_assert_ptr_null(s);
}
END_TEST

START_TEST(bad_files)
{
    sf_mesh_t *m = mesh_n(200, 37);
    sf_sim_options o = opts();
    o.v0 = 0.05;
    sf_sim_t *s = NULL, *t = (sf_sim_t *)m;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    SF_ASSERT_OK(sf_sim_step(s, 50));
    char path[512];
    snprintf(path, sizeof path, "%s/bad.bin", sf_test_tmpdir());
    SF_ASSERT_OK(sf_sim_save(s, path));
    FILE *fp = fopen(path, "rb");
    ck_assert_ptr_nonnull(fp);
    fseek(fp, 0, SEEK_END);
    long size = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)size);
    ck_assert_int_eq(fread(buf, 1, (size_t)size, fp), size);
    fclose(fp);
    SF_ASSERT_OK(sf_sim_load_buffer(&t, buf, (size_t)size));
    sf_sim_free(t);
    t = (sf_sim_t *)m;
    SF_ASSERT_RC(sf_sim_load_buffer(&t, buf, (size_t)size - 9), SF_EFORMAT); /* truncated */
    ck_assert_ptr_null(t);
    SF_ASSERT_RC(sf_sim_load_buffer(&t, buf, 20), SF_EFORMAT);
    buf[size / 2] ^= 0x10; /* corrupted */
    SF_ASSERT_RC(sf_sim_load_buffer(&t, buf, (size_t)size), SF_EFORMAT);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "checksum"));
    buf[size / 2] ^= 0x10;
    buf[8] = 99; /* wrong version */
    SF_ASSERT_RC(sf_sim_load_buffer(&t, buf, (size_t)size), SF_EFORMAT);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "version"));
    buf[8] = 1;
    buf[0] = 'X';
    SF_ASSERT_RC(sf_sim_load_buffer(&t, buf, (size_t)size), SF_EFORMAT);
    free(buf);
    snprintf(path, sizeof path, "%s/none/ckpt.bin", sf_test_tmpdir());
    SF_ASSERT_RC(sf_sim_load(&t, path), SF_EIO);
    SF_ASSERT_RC(sf_sim_save(s, path), SF_EIO);
    SF_ASSERT_RC(sf_sim_load_buffer(&t, NULL, 0), SF_EINVAL);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

/* Reference velocity Verlet: the library's results must be bitwise those of this plain
 * loop whatever kernel the CPU selects (AVX2 or scalar) and whatever the thread count:
 * each spring's g = k (r - l0)/r with r = sqrt((dx dx + dy dy) + dz dz), plus with
 * dashpots (c != NULL) (c dvd) / (r r), dvd = ((vjx - vix) dx + (vjy - viy) dy) +
 * (vjz - viz) dz, added to each node's force in spring order (pairs sorted by (lower,
 * upper) node), from 0.0. */
static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static void reference_forces(size_t n, size_t ne, const uint64_t *pairs, const double *k,
                             const double *l0, const double *c, const double *x,
                             const double *v, double *f)
{
    for (size_t i = 0; i < 3 * n; i++) f[i] = 0.0;
    for (size_t q = 0; q < ne; q++) {
        size_t i = (size_t)(pairs[2 * q] >> 32), j = (uint32_t)pairs[2 * q], e = pairs[2 * q + 1];
        double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
        double r = sqrt(dx * dx + dy * dy + dz * dz);
        double g = k[e] * (r - l0[e]) / r;
        if (c) {
            double dvd = (v[3 * j] - v[3 * i]) * dx + (v[3 * j + 1] - v[3 * i + 1]) * dy +
                         (v[3 * j + 2] - v[3 * i + 2]) * dz;
            g += c[e] * dvd / (r * r);
        }
        f[3 * i] += g * dx; f[3 * i + 1] += g * dy; f[3 * i + 2] += g * dz;
        f[3 * j] -= g * dx; f[3 * j + 1] -= g * dy; f[3 * j + 2] -= g * dz;
    }
}

START_TEST(kernel_matches_plain_loop)
{
    sf_mesh_t *m = mesh_n(600, 5);
    size_t n, ne;
    const double *x0 = sf_mesh_vertices(m, &n);
    const uint32_t *sp = sf_mesh_springs(m, &ne);
    const double *l0 = sf_mesh_spring_lengths(m, NULL), *area = sf_mesh_node_areas(m, NULL);
    double *k = malloc(sizeof *k * ne), *l0s = malloc(sizeof *l0s * ne);
    uint64_t *pairs = malloc(sizeof *pairs * 2 * ne);
    for (size_t e = 0; e < ne; e++) {
        k[e] = 0.05 / l0[e];
        l0s[e] = 0.99 * l0[e]; /* pre-stressed: every spring carries a force at t = 0 */
        uint32_t a = sp[2 * e], b = sp[2 * e + 1];
        pairs[2 * e] = ((uint64_t)(a < b ? a : b) << 32) | (a < b ? b : a);
        pairs[2 * e + 1] = e;
    }
    qsort(pairs, ne, 2 * sizeof *pairs, cmp_u64);
    /* _i: bit 0 two threads, bit 1 dashpots (zeta = 0.5: the damped kernel) */
    const double zeta = (_i & 2) ? 0.5 : 0.0;
    double *c = NULL;
    if (zeta > 0) {
        c = malloc(sizeof *c * ne);
        for (size_t q = 0; q < ne; q++) {
            size_t e = pairs[2 * q + 1];
            double mi = area[pairs[2 * q] >> 32], mj = area[(uint32_t)pairs[2 * q]];
            c[e] = zeta * 2.0 * sqrt(k[e] * mi * mj / (mi + mj));
        }
    }
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = (uint32_t)n,
                          .n_springs = (uint32_t)ne, .positions = x0, .masses = area,
                          .springs = sp, .rest_lengths = l0s, .stiffness = k};
    sf_sim_options o = opts();
    o.zeta = zeta;
    o.v0 = 0.05;
    o.eps_c = 1; /* nothing breaks */
    o.threads = 1 + (uint32_t)(_i & 1);
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, &o));
    double *x = malloc(sizeof *x * 3 * n), *v = malloc(sizeof *v * 3 * n), *f = malloc(sizeof *f * 3 * n);
    memcpy(x, sf_sim_positions(s, NULL), sizeof *x * 3 * n);
    memcpy(v, sf_sim_velocities(s, NULL), sizeof *v * 3 * n);
    const double dt = sf_sim_dt(s), h = 0.5 * dt;
    const int steps = 30;
    reference_forces(n, ne, pairs, k, l0s, c, x, v, f);
    for (int t = 0; t < steps; t++) {
        for (size_t i = 0; i < n; i++)
            for (int d = 0; d < 3; d++) {
                v[3 * i + d] += h * (1.0 / area[i]) * f[3 * i + d];
                x[3 * i + d] += dt * v[3 * i + d];
            }
        reference_forces(n, ne, pairs, k, l0s, c, x, v, f);
        for (size_t i = 0; i < n; i++)
            for (int d = 0; d < 3; d++) v[3 * i + d] += h * (1.0 / area[i]) * f[3 * i + d];
    }
    SF_ASSERT_OK(sf_sim_step(s, (uint64_t)steps));
    ck_assert_uint_eq(sf_sim_n_broken(s), 0);
    ck_assert_msg(memcmp(x, sf_sim_positions(s, NULL), sizeof *x * 3 * n) == 0, "positions differ");
    ck_assert_msg(memcmp(v, sf_sim_velocities(s, NULL), sizeof *v * 3 * n) == 0, "velocities differ");
    /* and the motion is not trivial */
    ck_assert(fabs(x[0] - x0[0]) > 1e-4 * fabs(dt));
    free(x); free(v); free(f); free(k); free(l0s); free(pairs); free(c);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

/* Pressure on all triangles after break-up: the triangles that span separated fragments
 * grow, and the pressure force with them (d^2 x/dt^2 ~ x^2: a finite-time blow-up). The
 * run must stop with SF_EUNSTABLE, not return SF_OK over NaN positions, and the handle
 * must refuse to go on. Reference: the same run with pressure on intact triangles only
 * is bounded. */
START_TEST(pressure_all_runaway_is_an_error)
{
    sf_mesh_t *m = mesh_n(300, 1);
    sf_sim_options o = opts();
    o.p0 = 0.04;
    o.pressure_mode = SF_PRESSURE_ALL; /* not the default */
    o.stop_rule = SF_STOP_TMAX;
    o.t_max = 20;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    int rc = sf_sim_run(s);
    ck_assert_msg(rc == SF_EUNSTABLE, "rc %d (%s) at t=%g", rc, sf_sim_errmsg(s), sf_sim_time(s));
    ck_assert_msg(strstr(sf_sim_errmsg(s), "diverged at t=") && strstr(sf_sim_errmsg(s), "step ") &&
                      strstr(sf_sim_errmsg(s), "position"),
                  "%s", sf_sim_errmsg(s));
    ck_assert(sf_sim_time(s) > 1 && sf_sim_time(s) < 20);
    /* the ledger is that of the last complete step: finite */
    sf_sim_energy e = energy(s);
    ck_assert(isfinite(e.kinetic) && isfinite(e.broken) && isfinite(e.pressure_work));
    uint64_t steps = sf_sim_steps(s);
    SF_ASSERT_RC(sf_sim_step(s, 1), SF_ESTATE);
    SF_ASSERT_RC(sf_sim_run(s), SF_ESTATE);
    ck_assert_uint_eq(sf_sim_steps(s), steps);
    char path[512];
    snprintf(path, sizeof path, "%s/diverged.bin", sf_test_tmpdir());
    SF_ASSERT_RC(sf_sim_save(s, path), SF_ESTATE);
    struct stat st;
    ck_assert(stat(path, &st) != 0);
    sf_sim_free(s);
    o.pressure_mode = SF_PRESSURE_INTACT;
    SF_ASSERT_OK(sf_sim_create(&s, m, &o));
    SF_ASSERT_OK(sf_sim_run(s));
    ck_assert(sf_sim_time(s) >= 20);
    sf_sim_free(s);
    sf_mesh_free(m);
}
END_TEST

/* A free node sent off at 1.04e6 per step passes the runaway bound (10^6 times the
 * initial extent, here the corners' mean distance from the origin: 1.12e6) in the
 * second step, whose drift the first step's force loop does ahead (the vectorised kick of four nodes: node 5 of 8, no
 * spring, so no break candidate's end that drifts on its own; one and two threads):
 * that step must stop with SF_EUNSTABLE, not run on over a runaway state. */
START_TEST(runaway_in_drift_ahead_is_an_error)
{
    static const double x[24] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0,
                                 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1};
    double mm[8] = {1, 1, 1, 1, 1, 1, 1, 1}, kk[3] = {1, 1, 1}, l0[3] = {1, 1, 1};
    static const uint32_t springs[6] = {0, 1, 2, 3, 4, 6};
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = 8, .n_springs = 3,
                          .positions = x, .masses = mm, .springs = springs,
                          .rest_lengths = l0, .stiffness = kk};
    sf_sim_options o = opts();
    o.zeta = 0;
    o.dt = 0.01;
    o.threads = 1 + (uint32_t)_i;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, &o));
    double v[24] = {0};
    v[3 * 5] = 0.6e6 * sqrt(3.0) / o.dt;
    SF_ASSERT_OK(sf_sim_set_velocities(s, v, 8));
    SF_ASSERT_RC(sf_sim_step(s, 10), SF_EUNSTABLE);
    ck_assert_uint_eq(sf_sim_steps(s), 2);
    sf_sim_free(s);
}
END_TEST

/* Two coincident nodes with a rest length: r = 0 makes the force 0 * inf = NaN. */
START_TEST(nan_force_is_an_error)
{
    static const double x[6] = {0, 0, 0, 0, 0, 0};
    double mm[2] = {1, 1}, kk[1] = {1}, l0[1] = {1};
    static const uint32_t springs[2] = {0, 1};
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = 2, .n_springs = 1,
                          .positions = x, .masses = mm, .springs = springs,
                          .rest_lengths = l0, .stiffness = kk};
    sf_sim_options o = opts();
    o.zeta = 0;
    o.dt = 0.01;
    sf_sim_t *s = NULL;
    SF_ASSERT_OK(sf_sim_create_network(&s, &net, &o));
    SF_ASSERT_RC(sf_sim_step(s, 10), SF_EUNSTABLE);
    ck_assert_uint_eq(sf_sim_steps(s), 1);
    ck_assert_msg(strstr(sf_sim_errmsg(s), "step 1"), "%s", sf_sim_errmsg(s));
    SF_ASSERT_RC(sf_sim_step(s, 1), SF_ESTATE);
    SF_ASSERT_RC(sf_sim_set_velocities(s, x, 2), SF_ESTATE);
    sf_sim_free(s);
}
END_TEST

Suite *sf_sim_suite(void);
Suite *sf_sim_suite(void)
{
    Suite *s = suite_create("sim");
    TCase *c = tcase_create("core");
    tcase_set_timeout(c, 120);
    tcase_add_test(c, two_node_period);
    tcase_add_test(c, breaks_exactly_at_threshold);
    tcase_add_test(c, most_strained_rule);
    tcase_add_test(c, breathing_mode_frequency);
    tcase_add_test(c, energy_conserved_default_dt);
    tcase_add_test(c, membrane_strain_under_pressure);
    tcase_add_loop_test(c, ledger_balance, 0, 7);
    tcase_add_test(c, wall_bounce);
    tcase_add_loop_test(c, threads_bitwise_identical, 0, 3);
    tcase_add_loop_test(c, checkpoint_resume_identical, 0, 4);
    tcase_add_loop_test(c, set_state_threads_same_bits, 0, 2);
    tcase_add_loop_test(c, kernel_matches_plain_loop, 0, 4);
    tcase_add_loop_test(c, one_call_equals_single_steps, 0, 4);
    tcase_add_test(c, cancel_and_resume);
    tcase_add_test(c, stop_request_from_another_thread);
    tcase_add_loop_test(c, positions_published, 0, 2);
    tcase_add_test(c, run_stops_after_quiet_time);
    tcase_add_test(c, output_files);
    suite_add_tcase(s, c);
    TCase *e = tcase_create("errors");
    tcase_set_timeout(e, 60);
    tcase_add_test(e, bad_options);
    tcase_add_test(e, bad_networks);
    tcase_add_test(e, bad_files);
    tcase_add_test(e, pressure_all_runaway_is_an_error);
    tcase_add_test(e, nan_force_is_an_error);
    tcase_add_loop_test(e, runaway_in_drift_ahead_is_an_error, 0, 2);
    suite_add_tcase(s, e);
    return s;
}
