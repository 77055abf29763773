/* Image analysis (sf_image): readers, threshold, labelling, measurements, statistics. */
#include <math.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sf_test.h"

/* Counter-based uniform numbers in [0, 1) (splitmix64), so pictures are reproducible. */
static double u01(uint64_t seed, uint64_t k)
{
    uint64_t z = seed * 0x9e3779b97f4a7c15ULL + k + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

enum { BG = 255, FG = 0 };

/* A W x H 8-bit picture, background white. */
typedef struct pic {
    uint32_t w, h;
    uint16_t *px;
} pic;

static pic pic_new(uint32_t w, uint32_t h)
{
    pic p = {w, h, malloc(sizeof(uint16_t) * w * h)};
    ck_assert_ptr_nonnull(p.px);
    for (size_t i = 0; i < (size_t)w * h; i++) p.px[i] = BG;
    return p;
}

static void pic_rect(pic *p, uint32_t x0, uint32_t y0, uint32_t a, uint32_t b)
{
    for (uint32_t y = y0; y < y0 + b; y++)
        for (uint32_t x = x0; x < x0 + a; x++) p->px[(size_t)y * p->w + x] = FG;
}

static void pic_disc(pic *p, double cx, double cy, double r)
{
    for (uint32_t y = 0; y < p->h; y++)
        for (uint32_t x = 0; x < p->w; x++)
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) p->px[(size_t)y * p->w + x] = FG;
}

static sf_image_t *pic_image(const pic *p, uint32_t maxval)
{
    sf_image_t *img = NULL;
    SF_ASSERT_OK(sf_image_create_grey(&img, p->w, p->h, maxval, p->px));
    return img;
}

/* Scan a picture; returns the fragment table (malloc'ed) and its summary. */
static sf_image_fragment *scan_pic(const pic *p, const sf_image_options *o, size_t *n,
                                   sf_image_summary *sum)
{
    sf_image_t *img = pic_image(p, 255);
    sf_image_scan_t *sc = NULL;
    SF_ASSERT_OK(sf_image_scan(&sc, img, o));
    sf_image_free(img);
    SF_ASSERT_RC(sf_image_scan_copy_fragments(sc, NULL, 0, sizeof(sf_image_fragment), n),
                 *n ? SF_ERANGE : SF_OK);
    sf_image_fragment *f = calloc(*n ? *n : 1, sizeof *f);
    SF_ASSERT_OK(sf_image_scan_copy_fragments(sc, f, *n, sizeof *f, n));
    if (sum) {
        sum->struct_size = sizeof *sum;
        SF_ASSERT_OK(sf_image_scan_get_summary(sc, sum));
    }
    sf_image_scan_free(sc);
    return f;
}

static void opts(sf_image_options *o, uint32_t conn, uint64_t min_size)
{
    SF_ASSERT_OK(SF_IMAGE_OPTIONS_DEFAULT(o));
    o->connectivity = conn;
    o->min_size = min_size;
}

/* ---- shapes ------------------------------------------------------------------- */

static const double DISC[][3] = {{100.0, 100.0, 50}, {100.3, 100.7, 50}, {101.5, 99.25, 50},
                                 {100.1, 100.9, 49.6}};

START_TEST(disc_measures)
{
    const double *d = DISC[_i];
    pic p = pic_new(203, 203);
    pic_disc(&p, d[0], d[1], d[2]);
    sf_image_options o;
    opts(&o, 8, 5);
    size_t n;
    sf_image_summary s;
    sf_image_fragment *f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 1);
    double r = d[2];
    ck_assert_double_eq_tol(f[0].mass, M_PI * r * r, 0.005 * M_PI * r * r);
    /* corner-count estimator: within 2% of 2 pi r */
    ck_assert_msg(fabs(f[0].perimeter / (2 * M_PI * r) - 1) < 0.02, "perimeter %g vs %g",
                  f[0].perimeter, 2 * M_PI * r);
    /* raw edges of a digitally convex set = bounding-box perimeter (4/pi too long) */
    ck_assert_double_eq(f[0].perimeter_edges,
                        2.0 * (f[0].xmax - f[0].xmin + 1) + 2.0 * (f[0].ymax - f[0].ymin + 1));
    ck_assert_msg(fabs(f[0].rg / (r / sqrt(2)) - 1) < 0.01, "R_g %g vs %g", f[0].rg, r / sqrt(2));
    ck_assert_msg(fabs(f[0].shape / sqrt(2) - 1) < 0.025, "S %g vs sqrt 2", f[0].shape);
    ck_assert_double_eq_tol(f[0].cx, d[0], 0.05);
    ck_assert_double_eq_tol(f[0].cy, d[1], 0.05);
    ck_assert_uint_eq(f[0].touches_border, 0);
    ck_assert_double_eq(s.mass_fraction, 1.0);
    free(f);
    free(p.px);
}
END_TEST

static const uint32_t RECT[][2] = {{40, 20}, {20, 40}, {64, 64}, {100, 7}, {1, 30}, {1, 1}};

START_TEST(rectangle_measures)
{
    uint32_t a = RECT[_i][0], b = RECT[_i][1];
    pic p = pic_new(130, 90);
    pic_rect(&p, 11, 17, a, b);
    sf_image_options o;
    opts(&o, 8, 1);
    o.pixel_size = 0.5;
    size_t n;
    sf_image_fragment *f = scan_pic(&p, &o, &n, NULL);
    ck_assert_uint_eq(n, 1);
    double s = 0.5;
    ck_assert_uint_eq(f[0].pixels, (uint64_t)a * b);
    ck_assert_double_eq_tol(f[0].mass, a * b * s * s, 1e-12);
    ck_assert_double_eq_tol(f[0].perimeter_edges, 2.0 * (a + b) * s, 1e-12);
    /* R_g^2 = (a^2 + b^2)/12 exactly (pixel moments included) */
    double rg = sqrt((double)a * a + (double)b * b) / (2 * sqrt(3.0)) * s;
    ck_assert_double_eq_tol(f[0].rg, rg, 1e-9 * rg);
    /* estimator on an axis-aligned rectangle: 4 corner windows with a diagonal piece,
     * 2(a-1) + 2(b-1) straight ones, and 8 corners (4 fewer per side of length 1, where
     * two diagonal windows meet) */
    double corners = 8.0 - 4.0 * (a == 1) - 4.0 * (b == 1);
    double est = 0.980 * (2.0 * (a + b) - 4) + 4 * 0.703 - 0.091 * corners;
    ck_assert_msg(fabs(f[0].perimeter - est * s) < 1e-9, "estimator %g vs %g", f[0].perimeter,
                  est * s);
    if (a >= 20 && b >= 20) {
        /* 2% plus the constant -1.8 px of the four corners */
        double P = 2.0 * (a + b);
        ck_assert_double_eq_tol(f[0].perimeter, P * s, (0.02 * P + 2) * s);
        double S = (a + b) * sqrt((double)a * a + (double)b * b) / (sqrt(3.0) * a * b);
        ck_assert_double_eq_tol(f[0].shape, S, (0.02 + 2 / P) * S);
    }
    ck_assert_uint_eq(f[0].xmin, 11);
    ck_assert_uint_eq(f[0].ymin, 17);
    ck_assert_uint_eq(f[0].xmax, 11 + a - 1);
    ck_assert_uint_eq(f[0].ymax, 17 + b - 1);
    ck_assert_double_eq_tol(f[0].cx, (11 + (a - 1) / 2.0) * s, 1e-9);
    ck_assert_double_eq_tol(f[0].cy, (17 + (b - 1) / 2.0) * s, 1e-9);
    free(f);
    free(p.px);
}
END_TEST

START_TEST(corner_contact_4_vs_8)
{
    pic p = pic_new(20, 20);
    pic_rect(&p, 2, 2, 5, 5);
    pic_rect(&p, 7, 7, 4, 4); /* touches the first only at a corner */
    sf_image_options o;
    opts(&o, 8, 1);
    size_t n;
    sf_image_fragment *f = scan_pic(&p, &o, &n, NULL);
    ck_assert_uint_eq(n, 1);
    ck_assert_uint_eq(f[0].pixels, 41);
    /* 8-connected: the contact's saddle window holds two diagonal pieces */
    ck_assert_double_eq(f[0].perimeter_edges, 20 + 16);
    free(f);
    o.connectivity = 4;
    f = scan_pic(&p, &o, &n, NULL);
    ck_assert_uint_eq(n, 2);
    ck_assert_uint_eq(f[0].pixels, 25);
    ck_assert_uint_eq(f[1].pixels, 16);
    ck_assert_uint_eq(f[1].label, 2);
    ck_assert_double_eq(f[0].perimeter_edges, 20);
    ck_assert_double_eq(f[1].perimeter_edges, 16);
    free(f);
    free(p.px);
}
END_TEST

START_TEST(u_shapes_merge)
{
    /* a U and a comb: branches that meet only in later rows must be merged */
    pic p = pic_new(40, 30);
    pic_rect(&p, 2, 2, 3, 20);
    pic_rect(&p, 12, 2, 3, 20);
    pic_rect(&p, 2, 20, 13, 3);
    for (uint32_t k = 0; k < 6; k++) pic_rect(&p, 20 + 3 * k, 5, 1, 10);
    pic_rect(&p, 20, 15, 16, 1);
    sf_image_options o;
    opts(&o, 4, 1);
    size_t n;
    sf_image_fragment *f = scan_pic(&p, &o, &n, NULL);
    ck_assert_uint_eq(n, 2);
    ck_assert_uint_eq(f[0].pixels, 3 * 20 * 2 + 13 * 3 - 12);
    ck_assert_uint_eq(f[1].pixels, 6 * 10 + 16);
    ck_assert_uint_eq(f[0].xmin, 2);
    ck_assert_uint_eq(f[0].xmax, 14);
    free(f);
    free(p.px);
}
END_TEST

START_TEST(border_and_dust)
{
    pic p = pic_new(30, 20);
    pic_rect(&p, 0, 5, 6, 6);   /* touches the left border */
    pic_rect(&p, 10, 5, 6, 6);
    pic_rect(&p, 20, 2, 2, 2);  /* dust with min_size 5 */
    pic_rect(&p, 24, 15, 3, 5); /* touches the bottom */
    sf_image_options o;
    opts(&o, 8, 5);
    size_t n;
    sf_image_summary s;
    sf_image_fragment *f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 3);
    ck_assert_uint_eq(s.dust, 1);
    ck_assert_uint_eq(s.border_fragments, 2);
    ck_assert_uint_eq(s.foreground_pixels, 36 + 36 + 4 + 15);
    ck_assert_uint_eq(s.fragment_pixels, 36 + 36 + 15);
    ck_assert_double_eq_tol(s.mass_fraction, 87.0 / 91.0, 1e-15);
    ck_assert_uint_eq(f[0].touches_border, 1);
    ck_assert_uint_eq(f[1].touches_border, 0);
    ck_assert_uint_eq(f[2].touches_border, 1);
    ck_assert_uint_eq(s.fit_failed, 7); /* three fragments: no exponent can be fitted */
    ck_assert(isnan(s.tau));
    free(f);
    free(p.px);
}
END_TEST

/* ---- shattered plate ------------------------------------------------------------ */

/* Voronoi cells of random seeds with cracks: a pixel is a crack if its right, lower-left,
 * lower or lower-right neighbour lies in another cell, so that pixels left in different
 * cells are never 8-adjacent. Returns the cell of each pixel (-1 for cracks). */
static int32_t *shattered(pic *p, uint32_t ncell, uint64_t seed)
{
    double *sx = malloc(ncell * sizeof *sx), *sy = malloc(ncell * sizeof *sy);
    int32_t *cell = malloc(sizeof *cell * p->w * p->h), *out = malloc(sizeof *out * p->w * p->h);
    for (uint32_t c = 0; c < ncell; c++) {
        sx[c] = u01(seed, 2 * c) * p->w;
        sy[c] = u01(seed, 2 * c + 1) * p->h;
    }
    for (uint32_t y = 0; y < p->h; y++)
        for (uint32_t x = 0; x < p->w; x++) {
            double best = INFINITY;
            int32_t bc = 0;
            for (uint32_t c = 0; c < ncell; c++) {
                double d = (x - sx[c]) * (x - sx[c]) + (y - sy[c]) * (y - sy[c]);
                if (d < best) {
                    best = d;
                    bc = (int32_t)c;
                }
            }
            cell[(size_t)y * p->w + x] = bc;
        }
    for (uint32_t y = 0; y < p->h; y++)
        for (uint32_t x = 0; x < p->w; x++) {
            int32_t c = cell[(size_t)y * p->w + x];
            int crack = (x + 1 < p->w && cell[(size_t)y * p->w + x + 1] != c);
            for (int dx = -1; dx <= 1 && y + 1 < p->h; dx++) {
                int64_t xx = (int64_t)x + dx;
                if (xx >= 0 && xx < p->w && cell[(size_t)(y + 1) * p->w + (size_t)xx] != c) crack = 1;
            }
            out[(size_t)y * p->w + x] = crack ? -1 : c;
            /* fragments at grey 30..60, cracks at 200..230: Otsu must separate them */
            uint32_t noise = (uint32_t)(u01(seed + 7, (uint64_t)y * p->w + x) * 31);
            p->px[(size_t)y * p->w + x] = (uint16_t)(crack ? 200 + noise : 30 + noise);
        }
    free(sx);
    free(sy);
    free(cell);
    return out;
}

/* Reference labelling by flood fill (8-connectivity) over pixels with cell >= 0. */
static size_t flood(const int32_t *cell, uint32_t w, uint32_t h, uint32_t *lab)
{
    size_t n = 0, npx = (size_t)w * h;
    size_t *stack = malloc(npx * sizeof *stack);
    memset(lab, 0, npx * sizeof *lab);
    for (size_t i = 0; i < npx; i++) {
        if (cell[i] < 0 || lab[i]) continue;
        n++;
        size_t top = 0;
        stack[top++] = i;
        lab[i] = (uint32_t)n;
        while (top) {
            size_t q = stack[--top];
            int64_t qx = (int64_t)(q % w), qy = (int64_t)(q / w);
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int64_t nx = qx + dx, ny = qy + dy;
                    if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                    size_t r = (size_t)ny * w + (size_t)nx;
                    if (cell[r] >= 0 && !lab[r]) {
                        lab[r] = (uint32_t)n;
                        stack[top++] = r;
                    }
                }
        }
    }
    free(stack);
    return n;
}

START_TEST(shattered_plate_labels)
{
    uint32_t w = 320, h = 240, ncell = 150;
    pic p = pic_new(w, h);
    int32_t *cell = shattered(&p, ncell, 42 + (uint64_t)_i);
    uint32_t *ref = malloc(sizeof *ref * w * h);
    size_t nref = flood(cell, w, h, ref);
    ck_assert_uint_ge(nref, ncell * 9 / 10);
    sf_image_t *img = pic_image(&p, 255);
    sf_image_options o;
    opts(&o, 8, 1);
    o.keep_labels = 1;
    sf_image_scan_t *sc = NULL;
    SF_ASSERT_OK(sf_image_scan(&sc, img, &o));
    sf_image_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_image_scan_get_summary(sc, &s));
    ck_assert_int_gt(s.threshold, 60);
    ck_assert_int_lt(s.threshold, 200);
    ck_assert_uint_eq(s.fragments, nref);
    ck_assert_double_eq(s.mass_fraction, 1.0);
    size_t nl;
    const uint32_t *lab = sf_image_scan_labels(sc, &nl);
    ck_assert_uint_eq(nl, (size_t)w * h);
    /* both labellings number components in raster order of their first pixel */
    for (size_t i = 0; i < nl; i++) ck_assert_uint_eq(lab[i], ref[i]);
    /* every fragment lies in one cell */
    for (size_t i = 0; i < nl; i++)
        if (lab[i]) ck_assert_int_ge(cell[i], 0);
    /* the same table without a label image */
    o.keep_labels = 0;
    sf_image_scan_t *sc2 = NULL;
    SF_ASSERT_OK(sf_image_scan(&sc2, img, &o));
    size_t n1, n2;
    SF_ASSERT_RC(sf_image_scan_copy_fragments(sc, NULL, 0, sizeof(sf_image_fragment), &n1), SF_ERANGE);
    sf_image_fragment *f1 = calloc(n1, sizeof *f1), *f2 = calloc(n1, sizeof *f2);
    SF_ASSERT_OK(sf_image_scan_copy_fragments(sc, f1, n1, sizeof *f1, &n1));
    SF_ASSERT_OK(sf_image_scan_copy_fragments(sc2, f2, n1, sizeof *f2, &n2));
    ck_assert_uint_eq(n1, n2);
    ck_assert_int_eq(memcmp(f1, f2, n1 * sizeof *f1), 0);
    /* pixel counts against the reference */
    uint64_t *cnt = calloc(nref + 1, sizeof *cnt);
    for (size_t i = 0; i < nl; i++) cnt[ref[i]]++;
    for (size_t k = 0; k < n1; k++) ck_assert_uint_eq(f1[k].pixels, cnt[k + 1]);
    SF_ASSERT_RC(sf_image_scan_write_labels_png(sc2, "unused.png"), SF_ESTATE);
    char path[512];
    snprintf(path, sizeof path, "%s/labels.png", sf_test_tmpdir());
    SF_ASSERT_OK(sf_image_scan_write_labels_png(sc, path));
    sf_image_t *back = NULL;
    SF_ASSERT_OK(sf_image_load(&back, path));
    uint32_t bw, bh;
    SF_ASSERT_OK(sf_image_get_size(back, &bw, &bh, NULL));
    ck_assert_uint_eq(bw, w);
    ck_assert_uint_eq(bh, h);
    sf_image_free(back);
    free(cnt);
    free(f1);
    free(f2);
    sf_image_scan_free(sc);
    sf_image_scan_free(sc2);
    sf_image_free(img);
    free(ref);
    free(cell);
    free(p.px);
}
END_TEST

START_TEST(pgm_png_identical)
{
    uint32_t w = 200, h = 150;
    pic p = pic_new(w, h);
    int32_t *cell = shattered(&p, 60, 7);
    free(cell);
    int deep = _i == 1;
    if (deep) /* the same picture at 16 bit */
        for (size_t i = 0; i < (size_t)w * h; i++) p.px[i] = (uint16_t)(p.px[i] * 257u);
    sf_image_t *img = pic_image(&p, deep ? 65535 : 255);
    char pgm[512], png[512], csv1[512], csv2[512];
    snprintf(pgm, sizeof pgm, "%s/plate%d.pgm", sf_test_tmpdir(), _i);
    snprintf(png, sizeof png, "%s/plate%d.png", sf_test_tmpdir(), _i);
    snprintf(csv1, sizeof csv1, "%s/plate%d-a.csv", sf_test_tmpdir(), _i);
    snprintf(csv2, sizeof csv2, "%s/plate%d-b.csv", sf_test_tmpdir(), _i);
    SF_ASSERT_OK(sf_image_save_pgm(img, pgm));
    SF_ASSERT_OK(sf_image_save_png(img, png));
    sf_image_scan_t *a = NULL, *b = NULL, *c = NULL;
    SF_ASSERT_OK(sf_image_scan_file(&a, pgm, NULL)); /* streamed */
    SF_ASSERT_OK(sf_image_scan_file(&b, png, NULL)); /* decoded by libpng */
    SF_ASSERT_OK(sf_image_scan(&c, img, NULL));      /* in memory */
    sf_image_summary sa = {.struct_size = sizeof sa}, sb = sa, scm = sa;
    SF_ASSERT_OK(sf_image_scan_get_summary(a, &sa));
    SF_ASSERT_OK(sf_image_scan_get_summary(b, &sb));
    SF_ASSERT_OK(sf_image_scan_get_summary(c, &scm));
    ck_assert_uint_gt(sa.fragments, 30);
    ck_assert_uint_eq(sa.fragments, sb.fragments);
    ck_assert_uint_eq(sa.fragments, scm.fragments);
    ck_assert_int_eq(sa.threshold, sb.threshold);
    ck_assert_uint_eq(sa.maxval, deep ? 65535 : 255);
    ck_assert(memcmp(&sa.tau, &sb.tau, sizeof(double) * 6) == 0);
    size_t n = sa.fragments, m;
    sf_image_fragment *fa = calloc(n, sizeof *fa), *fb = calloc(n, sizeof *fb);
    SF_ASSERT_OK(sf_image_scan_copy_fragments(a, fa, n, sizeof *fa, &m));
    SF_ASSERT_OK(sf_image_scan_copy_fragments(b, fb, n, sizeof *fb, &m));
    ck_assert_int_eq(memcmp(fa, fb, n * sizeof *fa), 0);
    SF_ASSERT_OK(sf_image_scan_write_csv(a, csv1));
    SF_ASSERT_OK(sf_image_scan_write_csv(b, csv2));
    FILE *f1 = fopen(csv1, "rb"), *f2 = fopen(csv2, "rb");
    ck_assert_ptr_nonnull(f1);
    ck_assert_ptr_nonnull(f2);
    int lines = 0, c1, c2;
    do {
        c1 = fgetc(f1);
        c2 = fgetc(f2);
        ck_assert_int_eq(c1, c2);
        lines += c1 == '\n';
    } while (c1 != EOF);
    ck_assert_int_eq(lines, (int)n + 1);
    fclose(f1);
    fclose(f2);
    free(fa);
    free(fb);
    sf_image_scan_free(a);
    sf_image_scan_free(b);
    sf_image_scan_free(c);
    sf_image_free(img);
    free(p.px);
}
END_TEST

/* ---- statistics ----------------------------------------------------------------- */

START_TEST(exponents_of_squares)
{
    /* squares with sides 6, 10, 14, 20, 28 (masses one per factor-2 bin from 36) in
     * numbers 64, 32, 16, 8, 4: F(m) = count / width ~ m^-2 exactly on bin centres */
    static const uint32_t side[5] = {6, 10, 14, 20, 28}, count[5] = {64, 32, 16, 8, 4};
    pic p = pic_new(12 * 32, 11 * 32);
    uint32_t k = 0;
    for (int s = 0; s < 5; s++)
        for (uint32_t c = 0; c < count[s]; c++, k++) pic_rect(&p, (k % 12) * 32 + 1, (k / 12) * 32 + 1, side[s], side[s]);
    sf_image_options o;
    opts(&o, 8, 5);
    size_t n;
    sf_image_summary s;
    sf_image_fragment *f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 124);
    ck_assert_uint_eq(s.fit_failed & 1, 0);
    ck_assert_double_eq_tol(s.tau, 2.0, 1e-9);
    free(f);
    free(p.px);
    /* one square per R_g bin: m = 6 R_g^2, so alpha = 2 */
    static const uint32_t side2[4] = {5, 11, 23, 47};
    p = pic_new(120, 60);
    uint32_t x = 1;
    for (int i = 0; i < 4; i++) {
        pic_rect(&p, x, 1, side2[i], side2[i]);
        x += side2[i] + 2;
    }
    f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 4);
    ck_assert_uint_eq(s.fit_failed & 2, 0);
    ck_assert_double_eq_tol(s.alpha, 2.0, 1e-9);
    free(f);
    free(p.px);
    /* bars of width 3 and growing length: m ~ R_g, alpha -> 1 */
    p = pic_new(420, 40);
    uint32_t len[5] = {12, 26, 52, 105, 210};
    for (int i = 0; i < 5; i++) pic_rect(&p, 2, 2 + 7 * (uint32_t)i, len[i], 3);
    f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 5);
    ck_assert_msg(s.alpha > 0.97 && s.alpha < 1.1, "alpha %g", s.alpha);
    /* S of a bar grows like a/(sqrt(3) b) */
    ck_assert_double_eq_tol(f[4].shape, 210.0 / (sqrt(3.0) * 3), 0.1 * 210.0 / (sqrt(3.0) * 3));
    free(f);
    free(p.px);
}
END_TEST

START_TEST(shape_histogram_and_columns)
{
    uint32_t w = 400, h = 300;
    pic p = pic_new(w, h);
    free(shattered(&p, 200, 3));
    sf_image_t *img = pic_image(&p, 255);
    sf_image_scan_t *sc = NULL;
    SF_ASSERT_OK(sf_image_scan(&sc, img, NULL));
    sf_image_summary s = {.struct_size = sizeof s};
    SF_ASSERT_OK(sf_image_scan_get_summary(sc, &s));
    ck_assert_uint_eq(s.fit_failed, 0);
    ck_assert(isfinite(s.tau) && isfinite(s.alpha) && isfinite(s.beta));
    /* Voronoi fragments are compact: alpha near 2, S above the disc's sqrt 2 */
    ck_assert_msg(s.alpha > 1.7 && s.alpha < 2.3, "alpha %g", s.alpha);
    size_t n, m;
    SF_ASSERT_RC(sf_image_scan_copy_column(sc, SF_IMAGE_COL_SHAPE, NULL, 0, &n), SF_ERANGE);
    double *sh = malloc(n * sizeof *sh), *mass = malloc(n * sizeof *mass);
    SF_ASSERT_OK(sf_image_scan_copy_column(sc, SF_IMAGE_COL_SHAPE, sh, n, &m));
    SF_ASSERT_OK(sf_image_scan_copy_column(sc, SF_IMAGE_COL_MASS, mass, n, &m));
    double total = 0;
    for (size_t i = 0; i < n; i++) {
        ck_assert_double_gt(sh[i], 1.3);
        total += mass[i];
    }
    ck_assert_double_eq(total, (double)s.fragment_pixels);
    SF_ASSERT_RC(sf_image_scan_copy_column(sc, 99, sh, n, &m), SF_EINVAL);
    /* F(m) integrates back to the number of fragments */
    size_t nb;
    SF_ASSERT_RC(sf_image_scan_copy_histogram(sc, SF_IMAGE_HIST_MASS, NULL, NULL, 0, &nb), nb ? SF_ERANGE : SF_OK);
    double *hx = malloc(nb * sizeof *hx), *hy = malloc(nb * sizeof *hy);
    SF_ASSERT_OK(sf_image_scan_copy_histogram(sc, SF_IMAGE_HIST_MASS, hx, hy, nb, &nb));
    double cnt = 0;
    for (size_t i = 0; i < nb; i++) cnt += hy[i] * hx[i] * (sqrt(2.0) - 1 / sqrt(2.0));
    ck_assert_double_eq_tol(cnt, (double)n, 1e-6 * n);
    SF_ASSERT_RC(sf_image_scan_copy_histogram(sc, 7, hx, hy, nb, &nb), SF_EINVAL);
    free(hx);
    free(hy);
    free(sh);
    free(mass);
    sf_image_scan_free(sc);
    sf_image_free(img);
    free(p.px);
}
END_TEST

START_TEST(threshold_and_polarity)
{
    pic p = pic_new(50, 40);
    pic_rect(&p, 5, 5, 10, 10);
    pic_rect(&p, 25, 5, 10, 20);
    for (size_t i = 0; i < 50 * 40; i++) p.px[i] = p.px[i] == FG ? 90 : 160;
    sf_image_options o;
    opts(&o, 8, 1);
    size_t n;
    sf_image_summary s;
    sf_image_fragment *f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 2);
    ck_assert_int_eq(s.threshold, 90 + (159 - 90) / 2); /* middle of Otsu's plateau */
    free(f);
    o.threshold = 89; /* fixed: nothing is that dark */
    f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 0);
    ck_assert(isnan(s.mass_fraction));
    free(f);
    o.threshold = SF_IMAGE_THRESHOLD_OTSU;
    o.invert = 1; /* light is foreground: the background frame is one fragment */
    f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 1);
    ck_assert_uint_eq(f[0].pixels, 50 * 40 - 300);
    ck_assert_uint_eq(f[0].touches_border, 1);
    free(f);
    /* a uniform picture has no foreground */
    for (size_t i = 0; i < 50 * 40; i++) p.px[i] = 77;
    o.invert = 0;
    f = scan_pic(&p, &o, &n, &s);
    ck_assert_uint_eq(n, 0);
    ck_assert_uint_eq(s.foreground_pixels, 0);
    free(f);
    free(p.px);
}
END_TEST

/* ---- readers -------------------------------------------------------------------- */

static sf_image_t *load_str(const char *s, size_t n, int expect)
{
    sf_image_t *img = (sf_image_t *)&n;
    SF_ASSERT_RC(sf_image_load_buffer(&img, s, n), expect);
    if (expect) ck_assert_ptr_null(img);
    return img;
}

static void expect_pixels(sf_image_t *img, uint32_t w, uint32_t h, uint32_t maxval,
                          const uint16_t *want)
{
    uint32_t iw, ih, im;
    SF_ASSERT_OK(sf_image_get_size(img, &iw, &ih, &im));
    ck_assert_uint_eq(iw, w);
    ck_assert_uint_eq(ih, h);
    ck_assert_uint_eq(im, maxval);
    uint16_t got[64];
    size_t n;
    SF_ASSERT_RC(sf_image_copy_pixels(img, got, 1, &n), SF_ERANGE);
    ck_assert_uint_eq(n, (size_t)w * h);
    SF_ASSERT_OK(sf_image_copy_pixels(img, got, 64, &n));
    for (size_t i = 0; i < n; i++) ck_assert_uint_eq(got[i], want[i]);
    sf_image_free(img);
}

START_TEST(pnm_variants)
{
    static const uint16_t want2[6] = {0, 3, 7, 15, 9, 1};
    const char p2[] = "P2\n# a comment\n3 # width\n2\n15\n0 3 7\n15 9 1\n";
    expect_pixels(load_str(p2, sizeof p2 - 1, SF_OK), 3, 2, 15, want2);
    const char p5[] = "P5 3 2 255\n\x00\x03\x07\x0f\x09\x01";
    expect_pixels(load_str(p5, sizeof p5 - 1, SF_OK), 3, 2, 255, want2);
    static const uint16_t want16[2] = {0x1234, 0xfffe};
    const char p516[] = "P5\n2 1\n65535\n\x12\x34\xff\xfe";
    expect_pixels(load_str(p516, sizeof p516 - 1, SF_OK), 2, 1, 65535, want16);
    /* PBM: 1 is black -> sample 0 */
    static const uint16_t wantb[10] = {0, 1, 1, 1, 0, 0, 1, 0, 0, 0};
    const char p1[] = "P1\n5 2\n0 1 1 1 0\n10001";
    expect_pixels(load_str(p1, sizeof p1 - 1, SF_OK), 5, 2, 1, (const uint16_t[]){1, 0, 0, 0, 1, 0, 1, 1, 1, 0});
    const char p4[] = "P4\n5 2\n\x88\xb8";
    expect_pixels(load_str(p4, sizeof p4 - 1, SF_OK), 5, 2, 1, wantb);
}
END_TEST

START_TEST(pnm_bad_input)
{
    const char *bad_format[] = {
        "XY 3 2 255\n",              /* wrong magic */
        "P3 1 1 255\n0 0 0\n",       /* PPM */
        "P6 1 1 255\nabc",           /* PPM */
        "P5 3 2 0\n\x01\x02\x03\x04\x05\x06",     /* maxval 0 */
        "P5 3 2 65536\n\x01\x02\x03\x04\x05\x06", /* maxval too big */
        "P5 3 2 255\n\x01\x02\x03",  /* truncated raster */
        "P5 3 2",                    /* truncated header */
        "P5 3x 2 255\n",             /* garbage in a number */
        "P5 99999999999 2 255\n",    /* number too long */
        "P2 2 1 10\n3 11\n",         /* value above maxval */
        "P2 2 1 10\n3",              /* truncated ASCII */
        "P2 2 1 10\n3 -1\n",         /* not a digit */
        "P1 2 1\n12",                /* PBM digit not 0/1 */
        "P5 2 1 100\n\x01\xff",      /* binary value above maxval */
        "P5 1 1 65535\n\x01",        /* 16-bit truncated */
        "P",                         /* one byte */
        "",                          /* empty */
    };
    for (size_t i = 0; i < sizeof bad_format / sizeof *bad_format; i++) {
        sf_image_t *img = NULL;
        int rc = sf_image_load_buffer(&img, bad_format[i], strlen(bad_format[i]));
        ck_assert_msg(rc == SF_EFORMAT, "case %zu ('%s'): rc %d: %s", i, bad_format[i], rc,
                      sf_last_error());
        ck_assert_ptr_null(img);
        ck_assert_str_ne(sf_last_error(), "");
    }
    const char *bad_range[] = {
        "P5 0 10 255\n",                    /* zero width */
        "P5 10 0 255\n",                    /* zero height */
        "P5 2000000 1 255\n",               /* side above 2^20 */
        "P5 1048576 4096 255\n",            /* 2^32 pixels: refused before allocating */
        "P4 1048576 1048576\n",
    };
    for (size_t i = 0; i < sizeof bad_range / sizeof *bad_range; i++) {
        sf_image_t *img = NULL;
        int rc = sf_image_load_buffer(&img, bad_range[i], strlen(bad_range[i]));
        ck_assert_msg(rc == SF_ERANGE, "case %zu: rc %d: %s", i, rc, sf_last_error());
        ck_assert_ptr_null(img);
    }
    /* header promising more than present: refused before the raster is allocated */
    const char big[] = "P5 40000 40000 255\n\x01\x02";
    load_str(big, sizeof big - 1, SF_EFORMAT);
    ck_assert_ptr_nonnull(strstr(sf_last_error(), "truncated"));
    SF_ASSERT_RC(sf_image_load_buffer(NULL, "P5", 2), SF_EINVAL);
    sf_image_t *img = NULL;
    SF_ASSERT_RC(sf_image_load_buffer(&img, NULL, 4), SF_EINVAL);
    SF_ASSERT_RC(sf_image_load(&img, "no/such/file.pgm"), SF_EIO);
    ck_assert_ptr_null(img);
    sf_image_scan_t *sc = NULL;
    SF_ASSERT_RC(sf_image_scan_file(&sc, "no/such/file.pgm", NULL), SF_EIO);
    ck_assert_ptr_null(sc);
    /* a truncated file streamed by sf_image_scan_file */
    char path[512];
    snprintf(path, sizeof path, "%s/trunc.pgm", sf_test_tmpdir());
    FILE *f = fopen(path, "wb");
    fputs("P5 100 100 255\n", f);
    for (int i = 0; i < 5000; i++) fputc(i & 1 ? 0 : 255, f);
    fclose(f);
    SF_ASSERT_RC(sf_image_scan_file(&sc, path, NULL), SF_EFORMAT);
    ck_assert_ptr_null(sc);
}
END_TEST

/* Small PNGs written with Python's zlib (IHDR/PLTE/IDAT/IEND), one per colour type. */
static const uint8_t PNG_RGB[] = {137,80,78,71,13,10,26,10,0,0,0,13,73,72,68,82,0,0,0,3,0,0,0,1,8,2,0,0,0,148,130,131,227,0,0,0,14,73,68,65,84,120,156,99,248,207,192,192,0,198,0,14,251,2,254,9,28,22,52,0,0,0,0,73,69,78,68,174,66,96,130};
static const uint8_t PNG_GREY_ALPHA[] = {137,80,78,71,13,10,26,10,0,0,0,13,73,72,68,82,0,0,0,3,0,0,0,1,8,4,0,0,0,177,233,220,63,0,0,0,15,73,68,65,84,120,156,99,96,96,96,248,159,210,0,0,4,76,1,228,141,27,8,144,0,0,0,0,73,69,78,68,174,66,96,130};
static const uint8_t PNG_PALETTE[] = {137,80,78,71,13,10,26,10,0,0,0,13,73,72,68,82,0,0,0,2,0,0,0,1,8,3,0,0,0,195,252,143,184,0,0,0,6,80,76,84,69,10,10,10,250,250,250,42,153,134,95,0,0,0,11,73,68,65,84,120,156,99,96,96,4,0,0,4,0,2,191,122,63,74,0,0,0,0,73,69,78,68,174,66,96,130};
static const uint8_t PNG_GREY16[] = {137,80,78,71,13,10,26,10,0,0,0,13,73,72,68,82,0,0,0,1,0,0,0,2,16,0,0,0,0,236,122,53,184,0,0,0,14,73,68,65,84,120,156,99,16,50,97,248,119,7,0,4,8,2,33,233,135,76,132,0,0,0,0,73,69,78,68,174,66,96,130};
static const uint8_t PNG_GREY1[] = {137,80,78,71,13,10,26,10,0,0,0,13,73,72,68,82,0,0,0,8,0,0,0,1,1,0,0,0,0,203,123,210,238,0,0,0,10,73,68,65,84,120,156,99,216,0,0,0,178,0,177,85,10,232,42,0,0,0,0,73,69,78,68,174,66,96,130};
static const uint8_t PNG_RGBA16[] = {137,80,78,71,13,10,26,10,0,0,0,13,73,72,68,82,0,0,0,1,0,0,0,1,16,6,0,0,0,79,133,24,202,0,0,0,11,73,68,65,84,120,156,99,96,128,2,0,0,9,0,1,251,82,184,169,0,0,0,0,73,69,78,68,174,66,96,130};

static void png_pixels(const uint8_t *data, size_t n, uint32_t w, uint32_t h, uint32_t maxval,
                       const double *want, double tol)
{
    sf_image_t *img = NULL;
    SF_ASSERT_OK(sf_image_load_buffer(&img, data, n));
    uint32_t iw, ih, im;
    SF_ASSERT_OK(sf_image_get_size(img, &iw, &ih, &im));
    ck_assert_uint_eq(iw, w);
    ck_assert_uint_eq(ih, h);
    ck_assert_uint_eq(im, maxval);
    uint16_t got[16];
    size_t np;
    SF_ASSERT_OK(sf_image_copy_pixels(img, got, 16, &np));
    for (size_t i = 0; i < np; i++)
        ck_assert_msg(fabs(got[i] - want[i]) <= tol, "pixel %zu: %u vs %g", i, got[i], want[i]);
    sf_image_free(img);
}

START_TEST(png_colour_types)
{
    /* RGB -> luminance with Rec. 709 weights (libpng's default) */
    png_pixels(PNG_RGB, sizeof PNG_RGB, 3, 1, 255,
               (const double[]){0.2126 * 255, 0.7152 * 255, 0.0722 * 255}, 1.0);
    /* grey + alpha over white: transparent -> 255, opaque 0 -> 0, 100 at 128/255 */
    png_pixels(PNG_GREY_ALPHA, sizeof PNG_GREY_ALPHA, 3, 1, 255,
               (const double[]){255, 0, (100 * 128 + 255 * 127) / 255.0}, 1.0);
    png_pixels(PNG_PALETTE, sizeof PNG_PALETTE, 2, 1, 255, (const double[]){10, 250}, 0.0);
    png_pixels(PNG_GREY16, sizeof PNG_GREY16, 1, 2, 65535, (const double[]){0x1234, 0xfedc}, 0.0);
    png_pixels(PNG_GREY1, sizeof PNG_GREY1, 8, 1, 255,
               (const double[]){255, 0, 255, 255, 0, 0, 0, 0}, 0.0);
    /* fully transparent RGBA (16 bit) is background */
    png_pixels(PNG_RGBA16, sizeof PNG_RGBA16, 1, 1, 65535, (const double[]){65535}, 0.0);
}
END_TEST

static uint32_t crc32_of(const uint8_t *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++) c = c & 1 ? 0xedb88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xffffffffu;
}

static uint8_t *read_all(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    ck_assert_ptr_nonnull(f);
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc(*n);
    ck_assert_uint_eq(fread(b, 1, *n, f), *n);
    fclose(f);
    return b;
}

START_TEST(png_bad_input)
{
    pic p = pic_new(40, 30);
    pic_disc(&p, 20, 15, 10);
    sf_image_t *img = pic_image(&p, 255);
    char path[512];
    snprintf(path, sizeof path, "%s/disc.png", sf_test_tmpdir());
    SF_ASSERT_OK(sf_image_save_png(img, path));
    size_t n;
    uint8_t *b = read_all(path, &n);
    sf_image_t *back = NULL;
    SF_ASSERT_OK(sf_image_load_buffer(&back, b, n));
    uint16_t *px = malloc(40 * 30 * sizeof *px);
    size_t np;
    SF_ASSERT_OK(sf_image_copy_pixels(back, px, 40 * 30, &np));
    ck_assert_int_eq(memcmp(px, p.px, np * sizeof *px), 0);
    sf_image_free(back);
    /* truncated at every length: always a clean SF_EFORMAT */
    for (size_t cut = 0; cut < n; cut += (cut < 64 ? 1 : 17)) {
        sf_image_t *t = NULL;
        int rc = sf_image_load_buffer(&t, b, cut);
        ck_assert_msg(rc == SF_EFORMAT, "cut %zu: rc %d", cut, rc);
        ck_assert_ptr_null(t);
    }
    /* corrupted IDAT byte -> CRC error */
    uint8_t *c = malloc(n);
    memcpy(c, b, n);
    c[n - 20] ^= 0x55;
    load_str((const char *)c, n, SF_EFORMAT);
    /* absurd width in IHDR with a valid CRC: refused by the limits */
    memcpy(c, b, n);
    c[16] = 0x7f; /* width = 0x7f0000.. */
    uint32_t crc = crc32_of(c + 12, 17);
    c[29] = (uint8_t)(crc >> 24);
    c[30] = (uint8_t)(crc >> 16);
    c[31] = (uint8_t)(crc >> 8);
    c[32] = (uint8_t)crc;
    sf_image_t *t = NULL;
    int rc = sf_image_load_buffer(&t, c, n);
    ck_assert_msg(rc == SF_EFORMAT || rc == SF_ERANGE, "rc %d", rc);
    ck_assert_ptr_null(t);
    free(c);
    free(b);
    free(px);
    sf_image_free(img);
    free(p.px);
}
END_TEST

START_TEST(options_and_api_errors)
{
    sf_image_options o;
    SF_ASSERT_RC(sf_image_options_default(&o, 5), SF_EVERSION);
    SF_ASSERT_RC(sf_image_options_default(NULL, sizeof o), SF_EINVAL);
    pic p = pic_new(10, 10);
    pic_rect(&p, 2, 2, 3, 3);
    sf_image_t *img = pic_image(&p, 255);
    sf_image_scan_t *sc = (sf_image_scan_t *)&o;
    struct { const char *field; int rc; } cases[] = {
        {"connectivity", SF_EINVAL}, {"threshold", SF_EINVAL}, {"min_size", SF_EINVAL},
        {"pixel_size", SF_EINVAL},   {"mass_bin_factor", SF_EINVAL}, {"fit_mass_max", SF_EINVAL},
        {"struct_size", SF_EVERSION}, {"threshold=256", SF_EINVAL},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        SF_ASSERT_OK(SF_IMAGE_OPTIONS_DEFAULT(&o));
        switch (i) {
        case 0: o.connectivity = 6; break;
        case 1: o.threshold = -5; break;
        case 2: o.min_size = 0; break;
        case 3: o.pixel_size = NAN; break;
        case 4: o.mass_bin_factor = 1.0; break;
        case 5: o.fit_mass_min = 10; o.fit_mass_max = 5; break;
        case 6: o.struct_size = 9; break;
        default: o.threshold = 256; break;
        }
        sc = (sf_image_scan_t *)&o;
        SF_ASSERT_RC(sf_image_scan(&sc, img, &o), cases[i].rc);
        ck_assert_ptr_null(sc);
        char field[32];
        snprintf(field, sizeof field, "%s", cases[i].field);
        char *eq = strchr(field, '=');
        if (eq) *eq = 0;
        ck_assert_msg(strstr(sf_last_error(), field), "message '%s' lacks '%s'", sf_last_error(), field);
    }
    SF_ASSERT_RC(sf_image_scan(&sc, NULL, NULL), SF_EINVAL);
    SF_ASSERT_RC(sf_image_scan(NULL, img, NULL), SF_EINVAL);
    SF_ASSERT_OK(sf_image_scan(&sc, img, NULL));
    sf_image_summary s = {.struct_size = 8};
    SF_ASSERT_RC(sf_image_scan_get_summary(sc, &s), SF_EVERSION);
    size_t n;
    SF_ASSERT_RC(sf_image_scan_copy_fragments(sc, NULL, 0, 12, &n), SF_EVERSION);
    size_t nl = 99;
    ck_assert_ptr_null(sf_image_scan_labels(sc, &nl));
    ck_assert_uint_eq(nl, 0);
    SF_ASSERT_RC(sf_image_scan_write_csv(sc, "no/such/dir/f.csv"), SF_EIO);
    sf_image_scan_free(sc);
    sf_image_scan_free(NULL);
    sf_image_free(NULL);
    /* create_grey validation */
    sf_image_t *bad = img;
    SF_ASSERT_RC(sf_image_create_grey(&bad, 10, 10, 100, p.px), SF_EINVAL); /* 255 > maxval */
    ck_assert_ptr_null(bad);
    SF_ASSERT_RC(sf_image_create_grey(&bad, 0, 10, 255, p.px), SF_ERANGE);
    SF_ASSERT_RC(sf_image_create_grey(&bad, 10, 10, 0, p.px), SF_EINVAL);
    SF_ASSERT_RC(sf_image_create_grey(&bad, 10, 10, 255, NULL), SF_EINVAL);
    sf_image_free(img);
    free(p.px);
}
END_TEST

START_TEST(atomic_write_keeps_old_file)
{
    pic p = pic_new(10, 10);
    pic_rect(&p, 2, 2, 3, 3);
    sf_image_t *img = pic_image(&p, 255);
    sf_image_scan_t *sc = NULL;
    SF_ASSERT_OK(sf_image_scan(&sc, img, NULL));
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/ro", sf_test_tmpdir());
    mkdir(dir, 0700);
    snprintf(path, sizeof path, "%s/fragments.csv", dir);
    SF_ASSERT_OK(sf_image_scan_write_csv(sc, path));
    size_t n1;
    free(read_all(path, &n1));
    if (!sf_test_under_valgrind() && geteuid() != 0) {
        chmod(dir, 0500); /* no temporary file can be made: the old file stays */
        SF_ASSERT_RC(sf_image_scan_write_csv(sc, path), SF_EIO);
        chmod(dir, 0700);
        size_t n2;
        free(read_all(path, &n2));
        ck_assert_uint_eq(n1, n2);
    }
    sf_image_scan_free(sc);
    sf_image_free(img);
    free(p.px);
}
END_TEST

Suite *sf_image_suite(void);
Suite *sf_image_suite(void)
{
    Suite *s = suite_create("image");
    TCase *c = tcase_create("core");
    tcase_add_loop_test(c, disc_measures, 0, (int)(sizeof DISC / sizeof *DISC));
    tcase_add_loop_test(c, rectangle_measures, 0, (int)(sizeof RECT / sizeof *RECT));
    tcase_add_test(c, corner_contact_4_vs_8);
    tcase_add_test(c, u_shapes_merge);
    tcase_add_test(c, border_and_dust);
    tcase_add_loop_test(c, shattered_plate_labels, 0, 2);
    tcase_add_loop_test(c, pgm_png_identical, 0, 2);
    tcase_add_test(c, exponents_of_squares);
    tcase_add_test(c, shape_histogram_and_columns);
    tcase_add_test(c, threshold_and_polarity);
    tcase_set_timeout(c, 60);
    suite_add_tcase(s, c);
    TCase *e = tcase_create("errors");
    tcase_add_test(e, pnm_variants);
    tcase_add_test(e, pnm_bad_input);
    tcase_add_test(e, png_bad_input);
    tcase_add_test(e, png_colour_types);
    tcase_add_test(e, options_and_api_errors);
    tcase_add_test(e, atomic_write_keeps_old_file);
    tcase_set_timeout(e, 60);
    suite_add_tcase(s, e);
    return s;
}
