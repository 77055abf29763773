/* Fragments (sf_frags): known graphs, a rectangle with known R_g, ordering, summary,
 * bad input. */
#include <math.h>
#include <stdio.h>

#include "sf_test.h"

/* A path 0-1-2-3-4-5 with edge 2-3 broken, plus a broken chord 0-2 inside the left part. */
static const uint32_t path_edges[] = {0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 0, 2};
static const uint8_t path_broken[] = {0, 0, 1, 0, 0, 1};
static const double path_weight[] = {1, 1, 0.25, 1, 1, 7};

static void line_positions(double *x, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        x[3 * i] = (double)i;
        x[3 * i + 1] = 0;
        x[3 * i + 2] = 0;
    }
}

START_TEST(path_two_fragments)
{
    double m[6] = {1, 1, 1, 2, 2, 2}, x[18];
    line_positions(x, 6);
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 6, m, x, NULL, NULL, 6, path_edges, path_broken,
                                       path_weight, NULL));
    ck_assert_uint_eq(sf_frags_count(fr), 2);
    size_t n;
    const double *mass = sf_frags_masses(fr, &n);
    ck_assert_uint_eq(n, 2);
    /* heavier right part first */
    ck_assert_double_eq(mass[0], 6.0);
    ck_assert_double_eq(mass[1], 3.0);
    const uint32_t *nf = sf_frags_node_fragment(fr, &n);
    ck_assert_uint_eq(n, 6);
    for (int i = 0; i < 3; i++) ck_assert_uint_eq(nf[i], 1);
    for (int i = 3; i < 6; i++) ck_assert_uint_eq(nf[i], 0);
    const uint32_t *first = sf_frags_first_nodes(fr, NULL);
    ck_assert_uint_eq(first[0], 3);
    ck_assert_uint_eq(first[1], 0);
    /* only edge 2-3 has exactly one end in each fragment; the chord 0-2 is internal */
    const double *a = sf_frags_fracture_area(fr, NULL);
    const uint32_t *nb = sf_frags_broken_boundary(fr, NULL);
    ck_assert_double_eq(a[0], 0.25);
    ck_assert_double_eq(a[1], 0.25);
    ck_assert_uint_eq(nb[0], 1);
    ck_assert_uint_eq(nb[1], 1);
    const double *com = sf_frags_com_initial(fr, NULL);
    ck_assert_double_eq_tol(com[0], 4.0, 1e-14);
    ck_assert_double_eq_tol(com[3], 1.0, 1e-14);
    /* R_g of three equal masses at spacing 1: sqrt(2/3); S = R_g * A / m */
    const double *rg = sf_frags_rg_initial(fr, NULL);
    ck_assert_double_eq_tol(rg[1], sqrt(2.0 / 3.0), 1e-14);
    ck_assert_double_eq_tol(sf_frags_shape(fr, NULL)[1], sqrt(2.0 / 3.0) * 0.25 / 3.0, 1e-14);
    sf_frags_free(fr);
}
END_TEST

START_TEST(ties_by_smallest_node_and_unit_weights)
{
    /* four isolated equal nodes plus a pair: the pair first, then nodes by index */
    double m[6] = {1, 1, 1, 1, 1, 1}, x[18];
    line_positions(x, 6);
    const uint32_t e[] = {4, 5, 0, 4};
    const uint8_t br[] = {0, 1};
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 6, m, x, NULL, NULL, 2, e, br, NULL, NULL));
    ck_assert_uint_eq(sf_frags_count(fr), 5);
    const uint32_t *first = sf_frags_first_nodes(fr, NULL);
    const uint32_t expect[5] = {4, 0, 1, 2, 3};
    for (int k = 0; k < 5; k++) ck_assert_uint_eq(first[k], expect[k]);
    /* edge weight NULL: A counts broken boundary edges */
    const double *a = sf_frags_fracture_area(fr, NULL);
    ck_assert_double_eq(a[0], 1.0);
    ck_assert_double_eq(a[1], 1.0);
    ck_assert_double_eq(a[2], 0.0);
    sf_frags_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_frags_get_summary(fr, &s));
    ck_assert_uint_eq(s.n_fragments, 5);
    ck_assert_uint_eq(s.n_dust, 4);
    ck_assert_uint_eq(s.n_broken, 1);
    ck_assert_double_eq_tol(s.dust_mass_frac, 4.0 / 6.0, 1e-15);
    sf_frags_free(fr);
}
END_TEST

/* nx * ny grid at spacing (dx, dy), equal masses, all edges intact. */
static void rectangle(size_t nx, size_t ny, double dx, double dy, double *m, double *x,
                      uint32_t *e, size_t *ne)
{
    size_t k = 0;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            size_t id = j * nx + i;
            m[id] = 0.5;
            x[3 * id] = (double)i * dx;
            x[3 * id + 1] = (double)j * dy;
            x[3 * id + 2] = 0;
            if (i + 1 < nx) { e[k++] = (uint32_t)id; e[k++] = (uint32_t)(id + 1); }
            if (j + 1 < ny) { e[k++] = (uint32_t)id; e[k++] = (uint32_t)(id + nx); }
        }
    *ne = k / 2;
}

START_TEST(rectangle_known_rg)
{
    enum { NX = 20, NY = 7 };
    double m[NX * NY], x[3 * NX * NY], xr[3 * NX * NY], v[3 * NX * NY];
    uint32_t e[4 * NX * NY];
    size_t ne;
    double dx = 0.1, dy = 0.3;
    rectangle(NX, NY, dx, dy, m, x, e, &ne);
    /* current configuration: rotated by 30 degrees about z and shifted; moving at v */
    double c = cos(M_PI / 6), s = sin(M_PI / 6);
    for (size_t i = 0; i < NX * NY; i++) {
        xr[3 * i] = c * x[3 * i] - s * x[3 * i + 1] + 5;
        xr[3 * i + 1] = s * x[3 * i] + c * x[3 * i + 1] - 2;
        xr[3 * i + 2] = x[3 * i + 2] + 1;
        v[3 * i] = 1;
        v[3 * i + 1] = -2;
        v[3 * i + 2] = 2;
    }
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, NX * NY, m, x, xr, v, ne, e, NULL, NULL, NULL));
    ck_assert_uint_eq(sf_frags_count(fr), 1);
    /* discrete uniform grid: variance (n^2 - 1)/12 * spacing^2 per axis */
    double gx = (NX * NX - 1) / 12.0 * dx * dx, gy = (NY * NY - 1) / 12.0 * dy * dy;
    double big = gx > gy ? gx : gy, small = gx > gy ? gy : gx;
    ck_assert_double_eq_tol(sf_frags_rg_initial(fr, NULL)[0], sqrt(gx + gy), 1e-12);
    ck_assert_double_eq_tol(sf_frags_rg(fr, NULL)[0], sqrt(gx + gy), 1e-12);
    const double *g0 = sf_frags_gyration_initial(fr, NULL), *g = sf_frags_gyration(fr, NULL);
    ck_assert_double_eq_tol(g0[0], big, 1e-12);
    ck_assert_double_eq_tol(g0[1], small, 1e-12);
    ck_assert_double_eq_tol(g0[2], 0.0, 1e-12);
    ck_assert_double_eq_tol(g[0], big, 1e-10);
    ck_assert_double_eq_tol(g[1], small, 1e-10);
    ck_assert_double_eq_tol(g[2], 0.0, 1e-10);
    const double *com = sf_frags_com(fr, NULL);
    double cx = (NX - 1) * dx / 2, cy = (NY - 1) * dy / 2;
    ck_assert_double_eq_tol(com[0], c * cx - s * cy + 5, 1e-12);
    ck_assert_double_eq_tol(com[1], s * cx + c * cy - 2, 1e-12);
    double M = 0.5 * NX * NY;
    ck_assert_double_eq_tol(sf_frags_masses(fr, NULL)[0], M, 1e-12);
    const double *p = sf_frags_momentum(fr, NULL);
    ck_assert_double_eq_tol(p[0], M, 1e-12);
    ck_assert_double_eq_tol(p[1], -2 * M, 1e-12);
    ck_assert_double_eq_tol(sf_frags_kinetic_energy(fr, NULL)[0], 0.5 * M * 9, 1e-11);
    sf_frags_free(fr);
}
END_TEST

START_TEST(rectangle_cut_in_two_shape)
{
    /* cut a 10 x 4 grid between columns 4 and 5: two 5 x 4 pieces with 4 broken edges */
    enum { NX = 10, NY = 4 };
    double m[NX * NY], x[3 * NX * NY];
    uint32_t e[4 * NX * NY];
    uint8_t br[2 * NX * NY];
    size_t ne;
    rectangle(NX, NY, 1.0, 1.0, m, x, e, &ne);
    size_t cut = 0;
    for (size_t k = 0; k < ne; k++) {
        uint32_t a = e[2 * k] % NX, b = e[2 * k + 1] % NX;
        br[k] = (a == 4 && b == 5);
        cut += br[k];
    }
    ck_assert_uint_eq(cut, NY);
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, NX * NY, m, x, NULL, NULL, ne, e, br, NULL, NULL));
    ck_assert_uint_eq(sf_frags_count(fr), 2);
    /* equal masses: the piece holding node 0 comes first */
    ck_assert_uint_eq(sf_frags_first_nodes(fr, NULL)[0], 0);
    ck_assert_uint_eq(sf_frags_first_nodes(fr, NULL)[1], 5);
    double rg = sqrt((25 - 1) / 12.0 + (16 - 1) / 12.0);
    for (int k = 0; k < 2; k++) {
        ck_assert_uint_eq(sf_frags_node_counts(fr, NULL)[k], 20);
        ck_assert_uint_eq(sf_frags_broken_boundary(fr, NULL)[k], NY);
        ck_assert_double_eq_tol(sf_frags_shape(fr, NULL)[k], rg * NY / 10.0, 1e-12);
    }
    sf_frags_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_frags_get_summary(fr, &s));
    ck_assert_double_eq_tol(s.mmax_frac, 0.5, 1e-15);
    ck_assert_double_eq_tol(s.m2nd_frac, 0.5, 1e-15);
    ck_assert_double_eq_tol(s.mavg, 10.0, 1e-12); /* only the second piece: M2/M1 = m */
    ck_assert_double_eq_tol(s.mavg_with_largest, 10.0, 1e-12);
    sf_frags_free(fr);
}
END_TEST

START_TEST(summary_moments)
{
    /* isolated nodes of masses 5, 3, 2, 1, 1: <M> without the largest = (9+4+1+1)/7 */
    double m[5] = {1, 3, 5, 1, 2}, x[15];
    line_positions(x, 5);
    sf_frags_t *fr = NULL;
    sf_frags_options o;
    SF_ASSERT_OK(SF_FRAGS_OPTIONS_DEFAULT(&o));
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 5, m, x, NULL, NULL, 0, NULL, NULL, NULL, &o));
    sf_frags_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_frags_get_summary(fr, &s));
    ck_assert_double_eq_tol(s.mass_total, 12, 1e-15);
    ck_assert_double_eq_tol(s.mmax_frac, 5.0 / 12, 1e-15);
    ck_assert_double_eq_tol(s.m2nd_frac, 3.0 / 12, 1e-15);
    ck_assert_double_eq_tol(s.mavg, 15.0 / 7, 1e-14);
    ck_assert_double_eq_tol(s.mavg_with_largest, 40.0 / 12, 1e-14);
    const uint32_t *first = sf_frags_first_nodes(fr, NULL);
    ck_assert_uint_eq(first[0], 2);
    ck_assert_uint_eq(first[1], 1);
    ck_assert_uint_eq(first[2], 4);
    ck_assert_uint_eq(first[3], 0); /* tie 1 = 1: node 0 before node 3 */
    ck_assert_uint_eq(first[4], 3);
    sf_frags_free(fr);
    o.include_largest = 1;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 5, m, x, NULL, NULL, 0, NULL, NULL, NULL, &o));
    SF_ASSERT_OK(sf_frags_get_summary(fr, &s));
    ck_assert_double_eq_tol(s.mavg, 40.0 / 12, 1e-14);
    sf_frags_free(fr);
}
END_TEST

START_TEST(csv_written_atomically)
{
    double m[6] = {1, 1, 1, 2, 2, 2}, x[18];
    line_positions(x, 6);
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 6, m, x, NULL, NULL, 6, path_edges, path_broken,
                                       path_weight, NULL));
    char path[512];
    snprintf(path, sizeof path, "%s/frags.csv", sf_test_tmpdir());
    SF_ASSERT_OK(sf_frags_write_csv(fr, path));
    FILE *f = fopen(path, "r");
    ck_assert_ptr_nonnull(f);
    char line[1024];
    int lines = 0, comment = 0;
    double mass0 = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') comment++;
        else if (lines++ == 1) ck_assert_int_eq(sscanf(line, "0,%lf", &mass0), 1);
        if (lines == 1) ck_assert_ptr_nonnull(strstr(line, "index,mass,n_nodes"));
    }
    fclose(f);
    ck_assert_int_eq(comment, 1);
    ck_assert_int_eq(lines, 3);
    ck_assert_double_eq(mass0, 6.0);
    /* a directory that does not exist: SF_EIO and nothing is created */
    SF_ASSERT_RC(sf_frags_write_csv(fr, "no-such-dir/x/frags.csv"), SF_EIO);
    sf_frags_free(fr);
}
END_TEST

START_TEST(bad_input)
{
    double m[3] = {1, 1, 1}, x[9] = {0};
    uint32_t e[4] = {0, 1, 1, 3};
    sf_frags_t *fr = (sf_frags_t *)&fr;
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 0, m, x, NULL, NULL, 0, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    ck_assert_ptr_null(fr);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "n_nodes=0"));
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, m, x, NULL, NULL, 2, e, NULL, NULL, NULL),
                 SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "edges[1]=(1, 3)"));
    double mneg[3] = {1, -1, 1}, mnan[3] = {1, NAN, 1}, mzero[3] = {0, 0, 0};
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, mneg, x, NULL, NULL, 0, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "masses[1]=-1"));
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, mnan, x, NULL, NULL, 0, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, mzero, x, NULL, NULL, 0, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    double xnan[9] = {0, 0, 0, 0, NAN, 0, 0, 0, 0};
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, m, xnan, NULL, NULL, 0, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "positions0[1][1]"));
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, NULL, x, NULL, NULL, 0, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, m, x, NULL, NULL, 1, NULL, NULL, NULL, NULL),
                 SF_EINVAL);
    double wneg[1] = {-1};
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, m, x, NULL, NULL, 1, e, NULL, wneg, NULL),
                 SF_EINVAL);
    ck_assert_ptr_null(fr);
    sf_frags_options o;
    SF_ASSERT_RC(sf_frags_options_default(&o, 4), SF_EVERSION);
    SF_ASSERT_OK(SF_FRAGS_OPTIONS_DEFAULT(&o));
    o.dust_max_nodes = 0;
    SF_ASSERT_RC(sf_frags_create_graph(&fr, 3, m, x, NULL, NULL, 0, NULL, NULL, NULL, &o),
                 SF_EINVAL);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "dust_max_nodes=0"));
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 3, m, x, NULL, NULL, 0, NULL, NULL, NULL, NULL));
    sf_frags_summary s = {.struct_size = 8};
    SF_ASSERT_RC(sf_frags_get_summary(fr, &s), SF_EVERSION);
    SF_ASSERT_RC(sf_frags_get_summary(NULL, &s), SF_EINVAL);
    sf_frags_free(fr);
    sf_frags_free(NULL);
    ck_assert_uint_eq(sf_frags_count(NULL), 0);
    ck_assert_ptr_null(sf_frags_masses(NULL, NULL));
}
END_TEST

START_TEST(mesh_fragments)
{
    sf_mesh_options mo;
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&mo));
    mo.n_points = 300;
    sf_mesh_t *mesh = NULL;
    SF_ASSERT_OK(sf_mesh_create(&mesh, &mo));
    size_t ne = sf_mesh_n_springs(mesh), n = sf_mesh_n_vertices(mesh), deg = 0;
    const uint32_t *sp = sf_mesh_springs(mesh, NULL);
    const double *w = sf_mesh_spring_dual_lengths(mesh, NULL);
    uint8_t *br = calloc(ne, 1);
    double wsum = 0;
    /* cut node 7 out: every spring at node 7 broken */
    for (size_t e = 0; e < ne; e++)
        if (sp[2 * e] == 7 || sp[2 * e + 1] == 7) {
            br[e] = 1;
            wsum += w[e];
            deg++;
        }
    sf_frags_options o;
    SF_ASSERT_OK(SF_FRAGS_OPTIONS_DEFAULT(&o));
    o.density = 2.0;
    o.thickness = 0.01;
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_mesh(&fr, mesh, br, NULL, NULL, &o));
    ck_assert_uint_eq(sf_frags_count(fr), 2);
    ck_assert_uint_eq(sf_frags_n_nodes(fr), n);
    const double *mass = sf_frags_masses(fr, NULL);
    double area7 = sf_mesh_node_areas(mesh, NULL)[7];
    /* total mass = rho h 4 pi R^2 (Voronoi areas tile the sphere) */
    ck_assert_double_eq_tol(mass[0] + mass[1], 2.0 * 0.01 * 4 * M_PI, 1e-9);
    ck_assert_double_eq_tol(mass[1], 2.0 * 0.01 * area7, 1e-15);
    ck_assert_uint_eq(sf_frags_first_nodes(fr, NULL)[1], 7);
    ck_assert_uint_eq(sf_frags_node_fragment(fr, NULL)[7], 1);
    ck_assert_uint_eq(sf_frags_broken_boundary(fr, NULL)[1], deg);
    ck_assert_double_eq_tol(sf_frags_fracture_area(fr, NULL)[1], 0.01 * wsum, 1e-15);
    ck_assert_double_eq_tol(sf_frags_fracture_area(fr, NULL)[0], 0.01 * wsum, 1e-15);
    sf_frags_free(fr);
    SF_ASSERT_RC(sf_frags_create_mesh(&fr, mesh, NULL, NULL, NULL, NULL), SF_EINVAL);
    ck_assert_ptr_null(fr);
    free(br);
    sf_mesh_free(mesh);
}
END_TEST

/* <M> without the largest when the largest dominates: summed directly, no cancellation. */
START_TEST(mavg_with_dominant_largest)
{
    double m[3] = {2, 1e9, 1}, x[9] = {0};
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, 3, m, x, NULL, NULL, 0, NULL, NULL, NULL, NULL));
    sf_frags_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_frags_get_summary(fr, &s));
    ck_assert_double_eq_tol(s.mavg, 5.0 / 3, 1e-15);
    sf_frags_free(fr);
}
END_TEST

/* Order of many fragments with many equal masses (and zero masses): non-increasing
 * mass, ties by increasing smallest node, whatever sort the library uses. */
START_TEST(order_with_many_ties)
{
    enum { N = 20000 };
    static double m[N], x[3 * N];
    static uint32_t e[2 * N];
    static uint8_t br[N];
    uint64_t z = 12345;
    for (size_t i = 0; i < N; i++) {
        z = z * 6364136223846793005ULL + 1442695040888963407ULL;
        m[i] = (double)((z >> 33) % 4) * 0.25; /* 0, 0.25, 0.5, 0.75 */
        e[2 * i] = (uint32_t)i;
        e[2 * i + 1] = (uint32_t)((i + 1) % N);
        br[i] = ((z >> 20) % 3) == 0; /* a ring cut into many arcs */
    }
    m[0] = 1; /* total > 0 */
    sf_frags_t *fr = NULL;
    SF_ASSERT_OK(sf_frags_create_graph(&fr, N, m, x, NULL, NULL, N, e, br, NULL, NULL));
    size_t k;
    const double *mass = sf_frags_masses(fr, &k);
    const uint32_t *first = sf_frags_first_nodes(fr, NULL);
    ck_assert_uint_gt(k, 1000);
    for (size_t f = 1; f < k; f++) {
        ck_assert_msg(mass[f] <= mass[f - 1], "mass[%zu]=%g > mass[%zu]=%g", f, mass[f], f - 1,
                      mass[f - 1]);
        if (mass[f] == mass[f - 1])
            ck_assert_msg(first[f] > first[f - 1], "tie at %zu: first %u after %u", f, first[f],
                          first[f - 1]);
    }
    sf_frags_free(fr);
}
END_TEST

Suite *sf_frags_suite(void);
Suite *sf_frags_suite(void)
{
    Suite *s = suite_create("frags");
    TCase *tc = tcase_create("graph");
    tcase_add_test(tc, path_two_fragments);
    tcase_add_test(tc, ties_by_smallest_node_and_unit_weights);
    tcase_add_test(tc, rectangle_known_rg);
    tcase_add_test(tc, rectangle_cut_in_two_shape);
    tcase_add_test(tc, summary_moments);
    tcase_add_test(tc, csv_written_atomically);
    tcase_add_test(tc, bad_input);
    tcase_add_test(tc, mesh_fragments);
    tcase_add_test(tc, mavg_with_dominant_largest);
    tcase_add_test(tc, order_with_many_ties);
    suite_add_tcase(s, tc);
    return s;
}
