/* The shell mesh: topology (Euler counts, closed oriented surface), the Delaunay
 * property, exact Voronoi areas, analytic polyhedra, placement rules, determinism,
 * Hilbert locality, save/load, VTK output, and every error path. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "sf_test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Test size: small enough for valgrind, large enough to see rare configurations. */
static uint32_t test_n(void) { return sf_test_under_valgrind() ? 400 : 3000; }

static sf_mesh_t *make_mesh(uint32_t n, int32_t placement, double frac, double radius,
                            uint64_t seed)
{
    sf_mesh_options o;
    ck_assert_int_eq(SF_MESH_OPTIONS_DEFAULT(&o), SF_OK);
    o.n_points = n;
    o.placement = placement;
    o.min_dist_frac = frac;
    o.radius = radius;
    o.seed = seed;
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create(&m, &o));
    ck_assert_ptr_nonnull(m);
    return m;
}

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static void sub3(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}
static void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* Plane of triangle t: unit outward normal nrm and offset d = nrm . a. */
static void tri_plane(const double *x, const uint32_t *v, double *nrm, double *d)
{
    double u[3], w[3];
    sub3(x + 3 * v[1], x + 3 * v[0], u);
    sub3(x + 3 * v[2], x + 3 * v[0], w);
    cross3(u, w, nrm);
    double l = sqrt(dot3(nrm, nrm));
    for (int k = 0; k < 3; k++) nrm[k] /= l;
    *d = dot3(nrm, x + 3 * v[0]);
}

/* Does triangle t contain the directed edge a->b? */
static int has_directed(const uint32_t *v, uint32_t a, uint32_t b)
{
    for (int k = 0; k < 3; k++)
        if (v[k] == a && v[(k + 1) % 3] == b) return 1;
    return 0;
}

/* Topology checks shared by every placement: Euler counts, sorted springs, each spring
 * in exactly two triangles with opposite winding, outward winding, CSR consistency. */
static void check_topology(const sf_mesh_t *m)
{
    size_t n, nt, ne, nn;
    const double *x = sf_mesh_vertices(m, &n);
    const uint32_t *tri = sf_mesh_triangles(m, &nt);
    const uint32_t *spr = sf_mesh_springs(m, &ne);
    const uint32_t *st = sf_mesh_spring_triangles(m, NULL);
    const uint32_t *idx = NULL;
    const uint32_t *off = sf_mesh_node_springs(m, &idx, &nn);
    ck_assert_uint_eq(nt, 2 * n - 4);
    ck_assert_uint_eq(ne, 3 * n - 6);
    ck_assert_uint_eq(nn, n);
    ck_assert_uint_eq(sf_mesh_n_triangles(m), nt);
    ck_assert_uint_eq(sf_mesh_n_springs(m), ne);
    for (size_t e = 0; e < ne; e++) {
        ck_assert_uint_lt(spr[2 * e], spr[2 * e + 1]);
        ck_assert_uint_lt(spr[2 * e + 1], n);
        if (e)
            ck_assert(spr[2 * e - 2] < spr[2 * e] ||
                      (spr[2 * e - 2] == spr[2 * e] && spr[2 * e - 1] < spr[2 * e + 1]));
        ck_assert_uint_lt(st[2 * e], nt);
        ck_assert_uint_lt(st[2 * e + 1], nt);
        ck_assert(has_directed(tri + 3 * st[2 * e], spr[2 * e], spr[2 * e + 1]));
        ck_assert(has_directed(tri + 3 * st[2 * e + 1], spr[2 * e + 1], spr[2 * e]));
    }
    /* every triangle side is one of the springs: count incidences, 2 per spring */
    uint32_t *inc = calloc(ne, sizeof *inc);
    for (size_t t = 0; t < nt; t++) {
        for (int k = 0; k < 3; k++) {
            uint32_t a = tri[3 * t + k], b = tri[3 * t + (k + 1) % 3];
            uint32_t i = a < b ? a : b, j = a < b ? b : a, found = 0;
            for (uint32_t q = off[i]; q < off[i + 1]; q++) {
                uint32_t e = idx[q];
                if (spr[2 * e] == i && spr[2 * e + 1] == j) {
                    inc[e]++;
                    found = 1;
                }
            }
            ck_assert_msg(found, "triangle %zu side (%u,%u) is not a spring", t, a, b);
        }
        /* outward: the right-hand normal points away from the centre */
        double nrm[3], d;
        tri_plane(x, tri + 3 * t, nrm, &d);
        ck_assert_msg(d > 0, "triangle %zu is wound inward (offset %g)", t, d);
    }
    for (size_t e = 0; e < ne; e++) ck_assert_uint_eq(inc[e], 2);
    free(inc);
    /* CSR: sorted lists, each spring listed at both of its ends */
    ck_assert_uint_eq(off[0], 0);
    ck_assert_uint_eq(off[n], 2 * ne);
    for (size_t i = 0; i < n; i++) {
        ck_assert_uint_ge(off[i + 1] - off[i], 3);
        for (uint32_t q = off[i]; q < off[i + 1]; q++) {
            uint32_t e = idx[q];
            ck_assert(spr[2 * e] == i || spr[2 * e + 1] == i);
            if (q > off[i]) ck_assert_uint_lt(idx[q - 1], e);
        }
    }
}

START_TEST(topology_uniform_and_mindist)
{
    int32_t placement = _i == 0 ? SF_PLACEMENT_UNIFORM : SF_PLACEMENT_MINDIST;
    sf_mesh_t *m = make_mesh(test_n(), placement, 0.5, 1.0, 7);
    check_topology(m);
    sf_mesh_free(m);
}
END_TEST

/* Empty circumcircle on the sphere: no vertex strictly outside any triangle's plane.
 * Every triangle is checked against all vertices within two rings of its corners
 * (where a violation would have to be), and a sample against every vertex. */
START_TEST(delaunay_empty_circumcircle)
{
    const double R = 1.7;
    sf_mesh_t *m = make_mesh(test_n(), SF_PLACEMENT_UNIFORM, 0.5, R, 11);
    size_t n, nt;
    const double *x = sf_mesh_vertices(m, &n);
    const uint32_t *tri = sf_mesh_triangles(m, &nt);
    const uint32_t *spr = sf_mesh_springs(m, NULL);
    const uint32_t *idx = NULL;
    const uint32_t *off = sf_mesh_node_springs(m, &idx, NULL);
    const double eps = 1e-12 * R;
    for (size_t t = 0; t < nt; t++) {
        double nrm[3], d;
        tri_plane(x, tri + 3 * t, nrm, &d);
        for (int k = 0; k < 3; k++) {
            uint32_t a = tri[3 * t + k];
            for (uint32_t q = off[a]; q < off[a + 1]; q++) {
                uint32_t b = spr[2 * idx[q]] ^ spr[2 * idx[q] + 1] ^ a;
                for (uint32_t r = off[b]; r < off[b + 1]; r++) {
                    uint32_t c = spr[2 * idx[r]] ^ spr[2 * idx[r] + 1] ^ b;
                    ck_assert_msg(dot3(nrm, x + 3 * (size_t)c) <= d + eps,
                                  "vertex %u outside the plane of triangle %zu", c, t);
                }
            }
        }
    }
    for (size_t t = 0; t < nt; t += nt / 50) {
        double nrm[3], d;
        tri_plane(x, tri + 3 * t, nrm, &d);
        for (size_t i = 0; i < n; i++) ck_assert(dot3(nrm, x + 3 * i) <= d + eps);
    }
    sf_mesh_free(m);
}
END_TEST

START_TEST(voronoi_areas_sum_to_sphere)
{
    const double R = 2.5;
    int32_t placement = _i == 0 ? SF_PLACEMENT_UNIFORM : SF_PLACEMENT_MINDIST;
    sf_mesh_t *m = make_mesh(test_n(), placement, 0.6, R, 3);
    size_t n, nt;
    const double *a = sf_mesh_node_areas(m, &n);
    const double *ta = sf_mesh_triangle_areas(m, &nt);
    double s = 0, st = 0;
    for (size_t i = 0; i < n; i++) {
        ck_assert(a[i] > 0);
        s += a[i];
    }
    for (size_t t = 0; t < nt; t++) {
        ck_assert(ta[t] > 0);
        st += ta[t];
    }
    const double sphere = 4 * M_PI * R * R;
    ck_assert_double_eq_tol(s / sphere, 1.0, 1e-10);
    /* the flat triangles are inscribed: slightly less area, by O(mean edge^2 / R^2) */
    ck_assert(st < sphere);
    ck_assert_double_eq_tol(st / sphere, 1.0, 20.0 / (double)n);
    sf_mesh_quality q = {.struct_size = sizeof q};
    SF_ASSERT_OK(sf_mesh_get_quality(m, &q));
    ck_assert_double_eq_tol(q.area_sum / sphere, 1.0, 1e-10);
    ck_assert_double_eq_tol(q.area_mean, sphere / (double)n, 1e-10 * sphere / (double)n);
    sf_mesh_free(m);
}
END_TEST

/* Few generated points often all lie in one hemisphere (7 in 8 draws of 4 points); the
 * constructor redraws them, so every small mesh is a closed shell around the centre. */
START_TEST(small_generated_meshes_enclose_centre)
{
    for (uint32_t n = 4; n <= 12; n++) {
        for (uint64_t seed = 1; seed <= 6; seed++) {
            sf_mesh_t *m = make_mesh(n, _i == 0 ? SF_PLACEMENT_UNIFORM : SF_PLACEMENT_MINDIST,
                                     0.5, 1.0, seed);
            check_topology(m);
            sf_mesh_quality q = {.struct_size = sizeof q};
            SF_ASSERT_OK(sf_mesh_get_quality(m, &q));
            ck_assert_double_eq_tol(q.area_sum, 4 * M_PI, 1e-12);
            sf_mesh_free(m);
        }
    }
}
END_TEST

/* Spherical excess of (a, b, c) on the unit sphere, signed, straight from l'Huilier's
 * relative (Van Oosterom and Strackee), for an independent cell-area check. */
static double excess(const double *a, const double *b, const double *c)
{
    double bc[3];
    cross3(b, c, bc);
    return 2 * atan2(dot3(a, bc), 1 + dot3(a, b) + dot3(b, c) + dot3(c, a));
}

/* Each node's area equals the direct sum of its fan pieces (x_i, c_k, c_k+1) over the
 * circumcentres of its triangles, computed here from the triangles alone. */
START_TEST(voronoi_areas_match_direct_fans)
{
    const double R = 0.7;
    sf_mesh_t *m = make_mesh(test_n(), SF_PLACEMENT_UNIFORM, 0.5, R, 31);
    size_t n, ne;
    const double *x = sf_mesh_vertices(m, &n), *area = sf_mesh_node_areas(m, NULL),
                 *w = sf_mesh_spring_dual_lengths(m, NULL);
    const uint32_t *tri = sf_mesh_triangles(m, NULL), *spr = sf_mesh_springs(m, &ne),
                   *st = sf_mesh_spring_triangles(m, NULL);
    double *direct = calloc(n, sizeof *direct);
    for (size_t e = 0; e < ne; e++) {
        double c0[3], c1[3], d, u[3][3];
        tri_plane(x, tri + 3 * st[2 * e], c0, &d);
        tri_plane(x, tri + 3 * st[2 * e + 1], c1, &d);
        for (int k = 0; k < 2; k++)
            for (int c = 0; c < 3; c++) u[k][c] = x[3 * (size_t)spr[2 * e + k] + c] / R;
        direct[spr[2 * e]] += R * R * excess(u[0], c1, c0);
        direct[spr[2 * e + 1]] += R * R * excess(u[1], c0, c1);
        ck_assert_double_eq_tol(w[e], R * acos(fmin(1, dot3(c0, c1))), 1e-6 * R);
    }
    for (size_t i = 0; i < n; i++)
        ck_assert_double_eq_tol(area[i], direct[i], 1e-10 * direct[i]);
    free(direct);
    sf_mesh_free(m);
}
END_TEST

/* Very coarse cells: one pole facing four points near the other pole. The pole's cell
 * is the spherical square whose corners are the circumcentres, at polar angle
 * atan(sqrt(2) (1 - z) / r) and azimuths 45 + 90 k degrees; the four others are equal. */
START_TEST(huge_cells)
{
    double p[15] = {0, 0, 1};
    const double z = -0.9, r = sqrt(1 - z * z);
    for (int k = 0; k < 4; k++) {
        p[3 + 3 * k] = r * cos(k * M_PI / 2);
        p[4 + 3 * k] = r * sin(k * M_PI / 2);
        p[5 + 3 * k] = z;
    }
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create_from_points(&m, p, 5, NULL));
    check_topology(m);
    const double *a = sf_mesh_node_areas(m, NULL);
    const uint32_t *ord = sf_mesh_input_order(m, NULL);
    double s = 0, pole = 0, other = -1;
    for (int i = 0; i < 5; i++) {
        s += a[i];
        ck_assert(a[i] > 0);
        if (ord[i] == 0) {
            pole = a[i];
        } else {
            if (other >= 0) ck_assert_double_eq_tol(a[i], other, 1e-12);
            other = a[i];
        }
    }
    ck_assert_double_eq_tol(s, 4 * M_PI, 1e-12);
    const double phi = atan(sqrt(2.0) * (1 - z) / r), np[3] = {0, 0, 1};
    double c[4][3];
    for (int k = 0; k < 4; k++) {
        c[k][0] = sin(phi) * cos(M_PI / 4 + k * M_PI / 2);
        c[k][1] = sin(phi) * sin(M_PI / 4 + k * M_PI / 2);
        c[k][2] = cos(phi);
    }
    double square = 0;
    for (int k = 0; k < 4; k++) square += excess(np, c[k], c[(k + 1) % 4]);
    ck_assert_double_eq_tol(pole, square, 1e-12);
    ck_assert(pole > M_PI && pole < 2 * M_PI); /* a Voronoi cell is within a hemisphere */
    sf_mesh_free(m);
}
END_TEST

/* Platonic point sets have closed-form answers. Tetrahedron: cells pi R^2, dual arcs
 * R acos(-1/3) (angle between face normals), chords R sqrt(8/3). */
START_TEST(tetrahedron_analytic)
{
    const double R = 3.0, s = R / sqrt(3.0);
    double p[12] = {s, s, s, s, -s, -s, -s, s, -s, -s, -s, s};
    sf_mesh_options o;
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
    o.radius = R;
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create_from_points(&m, p, 4, &o));
    check_topology(m);
    const double *a = sf_mesh_node_areas(m, NULL), *l = sf_mesh_spring_lengths(m, NULL),
                 *w = sf_mesh_spring_dual_lengths(m, NULL), *ta = sf_mesh_triangle_areas(m, NULL);
    for (int i = 0; i < 4; i++) ck_assert_double_eq_tol(a[i], M_PI * R * R, 1e-12 * R * R);
    for (int e = 0; e < 6; e++) {
        ck_assert_double_eq_tol(l[e], R * sqrt(8.0 / 3.0), 1e-12 * R);
        ck_assert_double_eq_tol(w[e], R * acos(-1.0 / 3.0), 1e-12 * R);
    }
    for (int t = 0; t < 4; t++)
        ck_assert_double_eq_tol(ta[t], sqrt(3.0) / 4 * (8.0 / 3.0) * R * R, 1e-12 * R * R);
    ck_assert_double_eq(sf_mesh_radius(m), R);
    sf_mesh_free(m);
}
END_TEST

/* Octahedron: cells 4 pi R^2 / 6, chords R sqrt(2), dual arcs R acos(1/3). */
START_TEST(octahedron_analytic)
{
    double p[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create_from_points(&m, p, 6, NULL));
    check_topology(m);
    const double *a = sf_mesh_node_areas(m, NULL), *l = sf_mesh_spring_lengths(m, NULL),
                 *w = sf_mesh_spring_dual_lengths(m, NULL);
    for (int i = 0; i < 6; i++) ck_assert_double_eq_tol(a[i], 4 * M_PI / 6, 1e-12);
    for (int e = 0; e < 12; e++) {
        ck_assert_double_eq_tol(l[e], sqrt(2.0), 1e-12);
        ck_assert_double_eq_tol(w[e], acos(1.0 / 3.0), 1e-12);
    }
    sf_mesh_quality q = {.struct_size = sizeof q};
    SF_ASSERT_OK(sf_mesh_get_quality(m, &q));
    ck_assert_uint_eq(q.degree_min, 4);
    ck_assert_uint_eq(q.degree_max, 4);
    ck_assert_double_eq_tol(q.area_cv, 0, 1e-12);
    sf_mesh_free(m);
}
END_TEST

/* Cube corners: four co-circular points per face, so the hull is triangulated across
 * each face diagonal, whose Voronoi edge has length 0; cells are 4 pi / 8. */
START_TEST(cube_cocircular_faces)
{
    double p[24];
    for (int k = 0; k < 8; k++) {
        p[3 * k] = (k & 1) ? 1 : -1;
        p[3 * k + 1] = (k & 2) ? 1 : -1;
        p[3 * k + 2] = (k & 4) ? 1 : -1;
    }
    sf_mesh_options o;
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
    o.radius = sqrt(3.0);
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create_from_points(&m, p, 8, &o));
    check_topology(m);
    const double *a = sf_mesh_node_areas(m, NULL), *l = sf_mesh_spring_lengths(m, NULL),
                 *w = sf_mesh_spring_dual_lengths(m, NULL);
    for (int i = 0; i < 8; i++) ck_assert_double_eq_tol(a[i], 4 * M_PI * 3 / 8, 1e-12);
    int diagonals = 0;
    for (int e = 0; e < 18; e++) {
        if (fabs(l[e] - 2 * sqrt(2.0)) < 1e-12) {
            diagonals++;
            ck_assert_double_eq_tol(w[e], 0, 1e-7);
        } else {
            ck_assert_double_eq_tol(l[e], 2, 1e-12);
            ck_assert_double_eq_tol(w[e], sqrt(3.0) * M_PI / 2, 1e-7); /* face normals at 90 deg */
        }
    }
    ck_assert_int_eq(diagonals, 6);
    sf_mesh_free(m);
}
END_TEST

static void assert_meshes_identical(const sf_mesh_t *a, const sf_mesh_t *b)
{
    size_t n = sf_mesh_n_vertices(a), nt = sf_mesh_n_triangles(a), ne = sf_mesh_n_springs(a);
    ck_assert_uint_eq(sf_mesh_n_vertices(b), n);
    ck_assert_double_eq(sf_mesh_radius(a), sf_mesh_radius(b));
    ck_assert(!memcmp(sf_mesh_vertices(a, NULL), sf_mesh_vertices(b, NULL), 24 * n));
    ck_assert(!memcmp(sf_mesh_triangles(a, NULL), sf_mesh_triangles(b, NULL), 12 * nt));
    ck_assert(!memcmp(sf_mesh_springs(a, NULL), sf_mesh_springs(b, NULL), 8 * ne));
    ck_assert(!memcmp(sf_mesh_spring_lengths(a, NULL), sf_mesh_spring_lengths(b, NULL), 8 * ne));
    ck_assert(!memcmp(sf_mesh_spring_dual_lengths(a, NULL), sf_mesh_spring_dual_lengths(b, NULL),
                      8 * ne));
    ck_assert(!memcmp(sf_mesh_spring_triangles(a, NULL), sf_mesh_spring_triangles(b, NULL),
                      8 * ne));
    ck_assert(!memcmp(sf_mesh_node_areas(a, NULL), sf_mesh_node_areas(b, NULL), 8 * n));
    ck_assert(!memcmp(sf_mesh_triangle_areas(a, NULL), sf_mesh_triangle_areas(b, NULL), 8 * nt));
    ck_assert(!memcmp(sf_mesh_input_order(a, NULL), sf_mesh_input_order(b, NULL), 4 * n));
    const uint32_t *ia, *ib;
    ck_assert(!memcmp(sf_mesh_node_springs(a, &ia, NULL), sf_mesh_node_springs(b, &ib, NULL),
                      4 * (n + 1)));
    ck_assert(!memcmp(ia, ib, 8 * ne));
    sf_mesh_quality qa = {.struct_size = sizeof qa}, qb = {.struct_size = sizeof qb};
    SF_ASSERT_OK(sf_mesh_get_quality(a, &qa));
    SF_ASSERT_OK(sf_mesh_get_quality(b, &qb));
    ck_assert(!memcmp(&qa, &qb, sizeof qa));
}

START_TEST(same_seed_identical_other_seed_differs)
{
    int32_t placement = _i == 0 ? SF_PLACEMENT_UNIFORM : SF_PLACEMENT_MINDIST;
    sf_mesh_t *a = make_mesh(test_n(), placement, 0.5, 1.0, 42);
    sf_mesh_t *b = make_mesh(test_n(), placement, 0.5, 1.0, 42);
    sf_mesh_t *c = make_mesh(test_n(), placement, 0.5, 1.0, 43);
    /* seeds differing only in the high 32 bits must differ too */
    sf_mesh_t *d = make_mesh(test_n(), placement, 0.5, 1.0, 42 + (1ULL << 40));
    assert_meshes_identical(a, b);
    size_t n = sf_mesh_n_vertices(a);
    ck_assert(memcmp(sf_mesh_vertices(a, NULL), sf_mesh_vertices(c, NULL), 24 * n) != 0);
    ck_assert(memcmp(sf_mesh_vertices(a, NULL), sf_mesh_vertices(d, NULL), 24 * n) != 0);
    sf_mesh_free(a);
    sf_mesh_free(b);
    sf_mesh_free(c);
    sf_mesh_free(d);
}
END_TEST

/* The nearest neighbour of every point is a Delaunay edge, so the shortest spring is the
 * closest pair: it must respect the minimum distance. */
START_TEST(mindist_respected)
{
    const double fracs[3] = {0.3, 0.6, 0.8};
    const double f = fracs[_i], R = 1.3;
    uint32_t n = test_n();
    sf_mesh_t *m = make_mesh(n, SF_PLACEMENT_MINDIST, f, R, 5);
    const double dmin = f * sqrt(4 * M_PI * R * R / n);
    sf_mesh_quality q = {.struct_size = sizeof q};
    SF_ASSERT_OK(sf_mesh_get_quality(m, &q));
    ck_assert_msg(q.spring_min >= dmin, "shortest spring %g < dmin %g", q.spring_min, dmin);
    /* and random sequential placement gets reasonably close to it */
    ck_assert(q.spring_min < 1.5 * dmin);
    sf_mesh_free(m);
    /* uniform points with the same n come much closer (Poisson: ~1/N spacing) */
    sf_mesh_t *u = make_mesh(n, SF_PLACEMENT_UNIFORM, 0.5, R, 5);
    SF_ASSERT_OK(sf_mesh_get_quality(u, &q));
    ck_assert(q.spring_min < 0.3 * dmin);
    sf_mesh_free(u);
}
END_TEST

/* Uniform points are isotropic: each coordinate averages to 0 with standard error
 * R / sqrt(3N), and <z^2> = R^2 / 3 with standard error R^2 sqrt(4/45/N). */
START_TEST(uniform_is_isotropic)
{
    uint32_t n = sf_test_under_valgrind() ? 2000 : 20000;
    sf_mesh_t *m = make_mesh(n, SF_PLACEMENT_UNIFORM, 0.5, 1.0, 9);
    const double *x = sf_mesh_vertices(m, NULL);
    for (int c = 0; c < 3; c++) {
        double s = 0, s2 = 0;
        for (uint32_t i = 0; i < n; i++) {
            s += x[3 * i + c];
            s2 += x[3 * i + c] * x[3 * i + c];
        }
        ck_assert_double_le(fabs(s / n), 5 / sqrt(3.0 * n));
        ck_assert_double_le(fabs(s2 / n - 1.0 / 3), 5 * sqrt(4.0 / 45 / n));
    }
    for (uint32_t i = 0; i < n; i++) ck_assert_double_eq_tol(dot3(x + 3 * i, x + 3 * i), 1, 1e-14);
    sf_mesh_free(m);
}
END_TEST

/* Caller points: vertex i is input point input_order[i], bitwise; input_order is a
 * permutation; the Hilbert order puts spring ends close in index. */
START_TEST(input_order_and_locality)
{
    sf_mesh_t *g = make_mesh(test_n(), SF_PLACEMENT_MINDIST, 0.5, 1.0, 21);
    size_t n;
    const double *gx = sf_mesh_vertices(g, &n);
    /* scramble into an input order of our own */
    double *p = malloc(24 * n);
    for (size_t i = 0; i < n; i++) memcpy(p + 3 * i, gx + 3 * ((i * 7919) % n), 24);
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create_from_points(&m, p, n, NULL));
    const uint32_t *ord = sf_mesh_input_order(m, NULL);
    const double *x = sf_mesh_vertices(m, NULL);
    char *seen = calloc(n, 1);
    for (size_t i = 0; i < n; i++) {
        ck_assert_uint_lt(ord[i], n);
        ck_assert(!seen[ord[i]]);
        seen[ord[i]] = 1;
        ck_assert(!memcmp(x + 3 * i, p + 3 * (size_t)ord[i], 24));
    }
    /* locality: for a random numbering the mean |i - j| over springs is n/3 */
    size_t ne;
    const uint32_t *s = sf_mesh_springs(m, &ne);
    double gap = 0;
    for (size_t e = 0; e < ne; e++) gap += s[2 * e + 1] - s[2 * e];
    gap /= (double)ne;
    /* along a Hilbert curve neighbours are O(sqrt n) apart on average */
    ck_assert_msg(gap < 3 * sqrt((double)n) && gap < (double)n / 10, "mean index gap %g for n=%zu", gap, n);
    /* the generated mesh's input order is a permutation as well */
    const uint32_t *go = sf_mesh_input_order(g, NULL);
    memset(seen, 0, n);
    for (size_t i = 0; i < n; i++) {
        ck_assert_uint_lt(go[i], n);
        ck_assert(!seen[go[i]]);
        seen[go[i]] = 1;
    }
    free(seen);
    free(p);
    sf_mesh_free(m);
    sf_mesh_free(g);
}
END_TEST

START_TEST(quality_matches_arrays)
{
    sf_mesh_t *m = make_mesh(test_n(), SF_PLACEMENT_MINDIST, 0.5, 1.0, 8);
    size_t n, ne;
    const double *l = sf_mesh_spring_lengths(m, &ne), *w = sf_mesh_spring_dual_lengths(m, NULL),
                 *a = sf_mesh_node_areas(m, &n);
    const uint32_t *off = sf_mesh_node_springs(m, NULL, NULL);
    double lmin = INFINITY, lmax = 0, ls = 0, wmax = 0, amin = INFINITY, amax = 0;
    uint32_t dmin = UINT32_MAX, dmax = 0;
    for (size_t e = 0; e < ne; e++) {
        lmin = fmin(lmin, l[e]);
        lmax = fmax(lmax, l[e]);
        wmax = fmax(wmax, w[e]);
        ls += l[e];
        ck_assert(w[e] >= 0);
    }
    for (size_t i = 0; i < n; i++) {
        amin = fmin(amin, a[i]);
        amax = fmax(amax, a[i]);
        uint32_t d = off[i + 1] - off[i];
        dmin = d < dmin ? d : dmin;
        dmax = d > dmax ? d : dmax;
    }
    sf_mesh_quality q = {.struct_size = sizeof q};
    SF_ASSERT_OK(sf_mesh_get_quality(m, &q));
    ck_assert_double_eq(q.spring_min, lmin);
    ck_assert_double_eq(q.spring_max, lmax);
    ck_assert_double_eq_tol(q.spring_mean, ls / ne, 1e-14);
    ck_assert_double_eq(q.dual_max, wmax);
    ck_assert_double_eq(q.area_min, amin);
    ck_assert_double_eq(q.area_max, amax);
    ck_assert_uint_eq(q.degree_min, dmin);
    ck_assert_uint_eq(q.degree_max, dmax);
    /* physics notes 3.4: area CV about 0.33 at min distance 0.5 */
    ck_assert(q.area_cv > 0.2 && q.area_cv < 0.45);
    /* the finished handle holds at most 256 bytes per node */
    ck_assert_uint_le(sf_mesh_memory_bytes(m), 256 * n);
    sf_mesh_free(m);
}
END_TEST

/* ---- files ---------------------------------------------------------------------- */

static char *tmp_path(const char *name)
{
    static char buf[512];
    snprintf(buf, sizeof buf, "%s/%s", sf_test_tmpdir(), name);
    return buf;
}

static unsigned char *read_all(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    ck_assert_ptr_nonnull(f);
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    rewind(f);
    unsigned char *b = malloc((size_t)len + 1);
    ck_assert_uint_eq(fread(b, 1, (size_t)len, f), (size_t)len);
    fclose(f);
    b[len] = 0;
    *size = (size_t)len;
    return b;
}

START_TEST(save_load_roundtrip)
{
    sf_mesh_t *m = make_mesh(test_n(), SF_PLACEMENT_MINDIST, 0.5, 2.0, 13);
    char path[512];
    snprintf(path, sizeof path, "%s", tmp_path("roundtrip.sfmesh"));
    SF_ASSERT_OK(sf_mesh_save(m, path));
    sf_mesh_t *l = NULL;
    SF_ASSERT_OK(sf_mesh_load(&l, path));
    assert_meshes_identical(m, l);
    size_t size;
    unsigned char *b = read_all(path, &size);
    sf_mesh_t *lb = NULL;
    SF_ASSERT_OK(sf_mesh_load_buffer(&lb, b, size));
    assert_meshes_identical(m, lb);
    /* saving the loaded mesh reproduces the file byte for byte */
    SF_ASSERT_OK(sf_mesh_save(lb, path));
    size_t size2;
    unsigned char *b2 = read_all(path, &size2);
    ck_assert_uint_eq(size2, size);
    ck_assert(!memcmp(b, b2, size));
    free(b);
    free(b2);
    sf_mesh_free(m);
    sf_mesh_free(l);
    sf_mesh_free(lb);
}
END_TEST

/* The documented checksum (FNV-1a 64 over the header with its checksum zeroed, then
 * the payload), to forge files whose checksum is right but whose content is not. */
static void fix_checksum(unsigned char *b, size_t size)
{
    memset(b + 40, 0, 8);
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t k = 0; k < size; k++) {
        h ^= b[k];
        h *= 0x100000001b3ULL;
    }
    for (int k = 0; k < 8; k++) b[40 + k] = (unsigned char)(h >> (8 * k));
}

static void expect_format_error(const unsigned char *b, size_t size)
{
    sf_mesh_t *m = (sf_mesh_t *)1;
    SF_ASSERT_RC(sf_mesh_load_buffer(&m, b, size), SF_EFORMAT);
    ck_assert_ptr_null(m);
    ck_assert_str_ne(sf_last_error(), "");
}

START_TEST(corrupted_files_rejected)
{
    sf_mesh_t *m = make_mesh(200, SF_PLACEMENT_MINDIST, 0.5, 1.0, 17);
    const char *path = tmp_path("corrupt.sfmesh");
    SF_ASSERT_OK(sf_mesh_save(m, path));
    size_t size;
    unsigned char *b = read_all(path, &size);
    unsigned char *c = malloc(size + 8);
    /* truncated anywhere */
    const size_t cuts[] = {0, 1, 8, 40, 63, 64, 65, size / 2, size - 4, size - 1};
    for (size_t k = 0; k < sizeof cuts / sizeof *cuts; k++) expect_format_error(b, cuts[k]);
    /* one flipped bit anywhere, header or payload */
    for (size_t pos = 0; pos < size; pos += 1 + size / 97) {
        memcpy(c, b, size);
        c[pos] ^= (unsigned char)(1u << (pos % 8));
        expect_format_error(c, size);
    }
    /* trailing garbage */
    memcpy(c, b, size);
    c[size] = 0;
    expect_format_error(c, size + 1);
    /* a newer version, or an absurd n, even with a correct checksum */
    memcpy(c, b, size);
    c[8] = 2;
    fix_checksum(c, size);
    expect_format_error(c, size);
    memcpy(c, b, size);
    c[16 + 5] = 0x40;
    fix_checksum(c, size);
    expect_format_error(c, size);
    /* correct checksum, broken content: a triangle index out of range, a triangle
     * turned inside out, a repeated input_order entry, a vertex off the sphere */
    size_t n = sf_mesh_n_vertices(m), tri_at = 64 + 24 * n, ord_at = tri_at + 12 * (2 * n - 4);
    memcpy(c, b, size);
    c[tri_at + 3] = 0xff;
    fix_checksum(c, size);
    expect_format_error(c, size);
    memcpy(c, b, size);
    for (int k = 0; k < 4; k++) {
        unsigned char t = c[tri_at + 4 + k];
        c[tri_at + 4 + k] = c[tri_at + 8 + k];
        c[tri_at + 8 + k] = t;
    }
    fix_checksum(c, size);
    expect_format_error(c, size);
    memcpy(c, b, size);
    memcpy(c + ord_at, c + ord_at + 4, 4);
    fix_checksum(c, size);
    expect_format_error(c, size);
    memcpy(c, b, size);
    c[64 + 7] ^= 0x10; /* exponent bit of x[0] */
    fix_checksum(c, size);
    expect_format_error(c, size);
    /* the untouched bytes still load */
    sf_mesh_t *ok = NULL;
    SF_ASSERT_OK(sf_mesh_load_buffer(&ok, b, size));
    sf_mesh_free(ok);
    free(b);
    free(c);
    sf_mesh_free(m);
}
END_TEST

/* Random mutations with a repaired checksum reach the content validation: every
 * result is either SF_EFORMAT or a mesh that passes the full topology check. */
START_TEST(fuzzed_files_never_crash)
{
    sf_mesh_t *m = make_mesh(40, SF_PLACEMENT_MINDIST, 0.5, 1.0, 23);
    const char *path = tmp_path("fuzz.sfmesh");
    SF_ASSERT_OK(sf_mesh_save(m, path));
    size_t size;
    unsigned char *b = read_all(path, &size);
    unsigned char *c = malloc(size);
    uint64_t r = 12345;
    int iters = sf_test_under_valgrind() ? 60 : 600, loaded = 0;
    for (int it = 0; it < iters; it++) {
        memcpy(c, b, size);
        int flips = 1 + it % 6;
        for (int k = 0; k < flips; k++) {
            r = r * 6364136223846793005ULL + 1442695040888963407ULL;
            size_t pos = 64 + (size_t)(r >> 33) % (size - 64);
            c[pos] = (unsigned char)(r >> 13);
        }
        fix_checksum(c, size);
        sf_mesh_t *l = (sf_mesh_t *)1;
        int rc = sf_mesh_load_buffer(&l, c, size);
        ck_assert_msg(rc == SF_OK || rc == SF_EFORMAT, "rc=%d: %s", rc, sf_last_error());
        if (rc == SF_OK) {
            check_topology(l);
            loaded++;
            sf_mesh_free(l);
        } else {
            ck_assert_ptr_null(l);
        }
    }
    ck_assert_int_lt(loaded, iters);
    free(b);
    free(c);
    sf_mesh_free(m);
}
END_TEST

START_TEST(vtp_written_atomically)
{
    sf_mesh_t *m = make_mesh(300, SF_PLACEMENT_MINDIST, 0.5, 1.0, 19);
    const char *path = tmp_path("mesh.vtp");
    mode_t old_mask = umask(022);
    SF_ASSERT_OK(sf_mesh_write_vtp(m, path));
    umask(old_mask);
    struct stat st;
    ck_assert_int_eq(stat(path, &st), 0);
    ck_assert_uint_eq(st.st_mode & 0777, 0644); /* like any new file, not mkstemp's 0600 */
    size_t size;
    char *t = (char *)read_all(path, &size);
    ck_assert(strncmp(t, "<?xml", 5) == 0);
    ck_assert_ptr_nonnull(strstr(t, "type=\"PolyData\""));
    ck_assert_ptr_nonnull(strstr(t, "NumberOfPoints=\"300\""));
    ck_assert_ptr_nonnull(strstr(t, "NumberOfPolys=\"596\""));
    ck_assert_ptr_nonnull(strstr(t, "Name=\"area\""));
    ck_assert_ptr_nonnull(strstr(t, "</VTKFile>\n"));
    /* the last offset is 3 * triangles */
    ck_assert_ptr_nonnull(strstr(t, "\n1788\n        </DataArray>"));
    free(t);
    /* a directory that does not exist: SF_EIO, nothing created */
    char bad[600];
    snprintf(bad, sizeof bad, "%s/no/such/dir/m.vtp", sf_test_tmpdir());
    SF_ASSERT_RC(sf_mesh_write_vtp(m, bad), SF_EIO);
    SF_ASSERT_RC(sf_mesh_save(m, bad), SF_EIO);
    FILE *f = fopen(bad, "r");
    ck_assert_ptr_null(f);
    sf_mesh_t *l = (sf_mesh_t *)1;
    SF_ASSERT_RC(sf_mesh_load(&l, bad), SF_EIO);
    ck_assert_ptr_null(l);
    sf_mesh_free(m);
}
END_TEST

/* ---- errors --------------------------------------------------------------------- */

static void expect_create_error(const sf_mesh_options *o, int code, const char *text)
{
    sf_mesh_t *m = (sf_mesh_t *)1;
    SF_ASSERT_RC(sf_mesh_create(&m, o), code);
    ck_assert_ptr_null(m);
    ck_assert_msg(strstr(sf_last_error(), text) != NULL, "message '%s' lacks '%s'",
                  sf_last_error(), text);
}

START_TEST(bad_options)
{
    sf_mesh_options o;
#define BAD(field, value, text)                 \
    do {                                        \
        SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o)); \
        o.field = value;                        \
        expect_create_error(&o, SF_EINVAL, text); \
    } while (0)
    BAD(n_points, 3, "n_points=3");
    BAD(n_points, 0, "n_points=0");
    BAD(n_points, UINT32_MAX, "n_points=");
    BAD(radius, 0.0, "radius=0");
    BAD(radius, -1.0, "radius=-1");
    BAD(radius, NAN, "radius=");
    BAD(radius, INFINITY, "radius=");
    BAD(placement, 2, "placement=2");
    BAD(placement, -1, "placement=-1");
    BAD(min_dist_frac, 0.0, "min_dist_frac=0");
    BAD(min_dist_frac, 0.81, "min_dist_frac=0.81");
    BAD(min_dist_frac, NAN, "min_dist_frac=");
    BAD(point_tolerance, 0.0, "point_tolerance=0");
    BAD(flags, 1u, "flags=1");
#undef BAD
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
    o.struct_size = 8;
    expect_create_error(&o, SF_EVERSION, "struct_size=8");
    /* min_dist_frac is ignored for uniform placement */
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
    o.placement = SF_PLACEMENT_UNIFORM;
    o.min_dist_frac = 5;
    o.n_points = 50;
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create(&m, &o));
    sf_mesh_free(m);
}
END_TEST

/* Few points at the densest allowed rule: either a valid mesh or a clean error naming
 * min_dist_frac (random sequential placement may jam); never anything else. */
START_TEST(dense_small_placements)
{
    sf_mesh_options o;
    int failures = 0;
    for (uint32_t n = 4; n <= 40; n++) {
        SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
        o.n_points = n;
        o.min_dist_frac = 0.8;
        sf_mesh_t *m = (sf_mesh_t *)1;
        int rc = sf_mesh_create(&m, &o);
        if (rc == SF_OK) {
            check_topology(m);
            sf_mesh_free(m);
        } else {
            ck_assert_int_eq(rc, SF_EINVAL);
            ck_assert_ptr_null(m);
            ck_assert_ptr_nonnull(strstr(sf_last_error(), "min_dist_frac=0.8"));
            failures++;
        }
    }
    ck_assert_int_lt(failures, 37);
}
END_TEST

static void expect_points_error(const double *p, size_t n, const sf_mesh_options *o,
                                const char *text)
{
    sf_mesh_t *m = (sf_mesh_t *)1;
    SF_ASSERT_RC(sf_mesh_create_from_points(&m, p, n, o), SF_EINVAL);
    ck_assert_ptr_null(m);
    ck_assert_msg(strstr(sf_last_error(), text) != NULL, "message '%s' lacks '%s'",
                  sf_last_error(), text);
}

START_TEST(bad_points)
{
    enum { N = 64 };
    double good[3 * N], p[3 * N];
    for (int k = 0; k < N; k++) { /* a spiral: well spread, on the unit sphere */
        double z = 1 - (2.0 * k + 1) / N, r = sqrt(1 - z * z), phi = 2.399963229728653 * k;
        good[3 * k] = r * cos(phi);
        good[3 * k + 1] = r * sin(phi);
        good[3 * k + 2] = z;
    }
    sf_mesh_t *m = NULL;
    SF_ASSERT_OK(sf_mesh_create_from_points(&m, good, N, NULL));
    check_topology(m);
    sf_mesh_free(m);

    memcpy(p, good, sizeof p);
    p[3 * 10 + 1] = NAN;
    expect_points_error(p, N, NULL, "point 10");
    memcpy(p, good, sizeof p);
    p[3 * 11 + 2] = INFINITY;
    expect_points_error(p, N, NULL, "point 11");
    memcpy(p, good, sizeof p);
    for (int c = 0; c < 3; c++) p[3 * 12 + c] *= 1.001; /* off the sphere */
    expect_points_error(p, N, NULL, "point 12");
    memcpy(p, good, sizeof p);
    memcpy(p + 3 * 40, p + 3 * 7, 24); /* exact duplicate */
    expect_points_error(p, N, NULL, "identical");
    memcpy(p, good, sizeof p);
    p[3 * 40] = p[3 * 7] + 1e-15; /* near duplicate: not a hull vertex */
    p[3 * 40 + 1] = p[3 * 7 + 1];
    p[3 * 40 + 2] = p[3 * 7 + 2];
    {
        sf_mesh_t *d = (sf_mesh_t *)1;
        int rc = sf_mesh_create_from_points(&d, p, N, NULL);
        ck_assert_msg(rc == SF_EINVAL || rc == SF_EHULL, "near duplicate gave %d", rc);
        ck_assert_ptr_null(d);
    }
    for (int k = 0; k < N; k++) { /* coplanar: all on the equator */
        p[3 * k] = cos(0.1 * k);
        p[3 * k + 1] = sin(0.1 * k);
        p[3 * k + 2] = 0;
    }
    expect_points_error(p, N, NULL, "coplanar");
    memcpy(p, good, sizeof p);
    for (int k = 0; k < N; k++) p[3 * k + 2] = fabs(p[3 * k + 2]) + 0.01; /* one hemisphere */
    for (int k = 0; k < N; k++) {
        double s = sqrt(dot3(p + 3 * k, p + 3 * k));
        for (int c = 0; c < 3; c++) p[3 * k + c] /= s;
    }
    expect_points_error(p, N, NULL, "centre");
    /* a point strictly inside the sphere but within a generous tolerance: not a vertex */
    sf_mesh_options o;
    SF_ASSERT_OK(SF_MESH_OPTIONS_DEFAULT(&o));
    o.point_tolerance = 0.099;
    memcpy(p, good, sizeof p);
    for (int c = 0; c < 3; c++) p[3 * 20 + c] *= 0.91;
    expect_points_error(p, N, &o, "input point 20");
    expect_points_error(good, 3, NULL, "n=3");
    expect_points_error(NULL, N, NULL, "xyz is NULL");
    SF_ASSERT_RC(sf_mesh_create_from_points(NULL, good, N, NULL), SF_EINVAL);
}
END_TEST

START_TEST(null_arguments)
{
    SF_ASSERT_RC(sf_mesh_create(NULL, NULL), SF_EINVAL);
    size_t n = 99;
    ck_assert_ptr_null(sf_mesh_vertices(NULL, &n));
    ck_assert_uint_eq(n, 0);
    const uint32_t *idx = (const uint32_t *)1;
    ck_assert_ptr_null(sf_mesh_node_springs(NULL, &idx, NULL));
    ck_assert_ptr_null(idx);
    ck_assert_uint_eq(sf_mesh_n_vertices(NULL), 0);
    ck_assert_uint_eq(sf_mesh_memory_bytes(NULL), 0);
    sf_mesh_quality q = {.struct_size = sizeof q};
    SF_ASSERT_RC(sf_mesh_get_quality(NULL, &q), SF_EINVAL);
    sf_mesh_t *m = make_mesh(50, SF_PLACEMENT_UNIFORM, 0.5, 1.0, 1);
    SF_ASSERT_RC(sf_mesh_get_quality(m, NULL), SF_EINVAL);
    q.struct_size = 4;
    SF_ASSERT_RC(sf_mesh_get_quality(m, &q), SF_EVERSION);
    SF_ASSERT_RC(sf_mesh_write_vtp(NULL, "x.vtp"), SF_EINVAL);
    SF_ASSERT_RC(sf_mesh_write_vtp(m, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_mesh_save(m, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_mesh_save(NULL, "x"), SF_EINVAL);
    SF_ASSERT_RC(sf_mesh_load(NULL, "x"), SF_EINVAL);
    sf_mesh_t *l = (sf_mesh_t *)1;
    SF_ASSERT_RC(sf_mesh_load(&l, NULL), SF_EINVAL);
    ck_assert_ptr_null(l);
    l = (sf_mesh_t *)1;
    SF_ASSERT_RC(sf_mesh_load_buffer(&l, NULL, 100), SF_EINVAL);
    ck_assert_ptr_null(l);
    SF_ASSERT_RC(sf_mesh_load_buffer(NULL, "x", 1), SF_EINVAL);
    sf_mesh_free(m);
}
END_TEST

Suite *sf_mesh_suite(void);
Suite *sf_mesh_suite(void)
{
    Suite *s = suite_create("mesh");
    TCase *c = tcase_create("core");
    tcase_set_timeout(c, 60);
    tcase_add_loop_test(c, topology_uniform_and_mindist, 0, 2);
    tcase_add_test(c, delaunay_empty_circumcircle);
    tcase_add_loop_test(c, voronoi_areas_sum_to_sphere, 0, 2);
    tcase_add_loop_test(c, small_generated_meshes_enclose_centre, 0, 2);
    tcase_add_test(c, voronoi_areas_match_direct_fans);
    tcase_add_test(c, huge_cells);
    tcase_add_test(c, tetrahedron_analytic);
    tcase_add_test(c, octahedron_analytic);
    tcase_add_test(c, cube_cocircular_faces);
    tcase_add_loop_test(c, same_seed_identical_other_seed_differs, 0, 2);
    tcase_add_loop_test(c, mindist_respected, 0, 3);
    tcase_add_test(c, uniform_is_isotropic);
    tcase_add_test(c, input_order_and_locality);
    tcase_add_test(c, quality_matches_arrays);
    suite_add_tcase(s, c);
    TCase *f = tcase_create("files");
    tcase_set_timeout(f, 60);
    tcase_add_test(f, save_load_roundtrip);
    tcase_add_test(f, corrupted_files_rejected);
    tcase_add_test(f, fuzzed_files_never_crash);
    tcase_add_test(f, vtp_written_atomically);
    suite_add_tcase(s, f);
    TCase *e = tcase_create("errors");
    tcase_set_timeout(e, 60);
    tcase_add_test(e, bad_options);
    tcase_add_test(e, dense_small_placements);
    tcase_add_test(e, bad_points);
    tcase_add_test(e, null_arguments);
    suite_add_tcase(s, e);
    return s;
}
