/* Points on the sphere: seeded generation (uniform, minimum distance) and validation of
 * caller-supplied points. */
#include <stdlib.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "sf_mesh_internal.h"

/* gsl_rng_set() keeps 32 bits of the seed for mt19937: fold all 64 bits into them so
 * that seeds differing only in the high bits still give different streams. */
static gsl_rng *seeded_rng(uint64_t seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (!r) return NULL;
    uint64_t s = sf__mix64(seed);
    gsl_rng_set(r, (unsigned long)((s ^ (s >> 32)) & 0xffffffffu));
    return r;
}

/* One uniform point on the sphere: a normalised Gaussian vector (isotropic). */
static void uniform_point(gsl_rng *r, double radius, double *p)
{
    for (;;) {
        double x = gsl_ran_gaussian_ziggurat(r, 1.0);
        double y = gsl_ran_gaussian_ziggurat(r, 1.0);
        double z = gsl_ran_gaussian_ziggurat(r, 1.0);
        double s = sqrt(x * x + y * y + z * z);
        if (s < 1e-100) continue; /* measure zero; avoids dividing by 0 */
        p[0] = radius * x / s;
        p[1] = radius * y / s;
        p[2] = radius * z / s;
        return;
    }
}

/* Spatial hash of cubic cells of side >= dmin: a candidate only needs the 27 cells
 * around it. Cells that collide in the table just share a list (distances are exact). */
typedef struct point_grid {
    double inv_h, radius;
    uint32_t mask;
    int32_t *head; /* [mask+1] first point of the list, -1 if empty */
    int32_t *next; /* [n] */
} point_grid;

static uint32_t cell_hash(int64_t ix, int64_t iy, int64_t iz, uint32_t mask)
{
    uint64_t k = (uint64_t)ix * 0x9E3779B97F4A7C15ULL ^ (uint64_t)iy * 0xC2B2AE3D27D4EB4FULL ^
                 (uint64_t)iz * 0x165667B19E3779F9ULL;
    return (uint32_t)(sf__mix64(k) & mask);
}

static int64_t cell_of(const point_grid *g, double x)
{
    return (int64_t)floor((x + g->radius) * g->inv_h);
}

static int too_close(const point_grid *g, const double *xyz, const double *p, double d2min)
{
    int64_t cx = cell_of(g, p[0]), cy = cell_of(g, p[1]), cz = cell_of(g, p[2]);
    for (int64_t ix = cx - 1; ix <= cx + 1; ix++)
        for (int64_t iy = cy - 1; iy <= cy + 1; iy++)
            for (int64_t iz = cz - 1; iz <= cz + 1; iz++) {
                for (int32_t q = g->head[cell_hash(ix, iy, iz, g->mask)]; q >= 0;
                     q = g->next[q]) {
                    const double *o = xyz + 3 * (size_t)q;
                    double dx = o[0] - p[0], dy = o[1] - p[1], dz = o[2] - p[2];
                    if (dx * dx + dy * dy + dz * dz < d2min) return 1;
                }
            }
    return 0;
}

/* Random sequential placement: uniform candidates, rejected when closer (chord) than
 * dmin to an accepted point. Near the jamming coverage the acceptance rate collapses,
 * so the number of candidates is capped and the failure reported. */
static int place_mindist(gsl_rng *r, double *xyz, const sf_mesh_options *o)
{
    size_t n = o->n_points;
    double R = o->radius;
    double dmin = o->min_dist_frac * sqrt(4.0 * M_PI * R * R / (double)n);
    point_grid g = {.inv_h = 1.0 / dmin, .radius = R};
    uint32_t cap = 1;
    while (cap < 2 * n) cap <<= 1;
    g.mask = cap - 1;
    g.head = malloc(sizeof *g.head * cap);
    g.next = malloc(sizeof *g.next * n);
    if (!g.head || !g.next) {
        free(g.head);
        free(g.next);
        return sf__fail(NULL, SF_ENOMEM, "mesh: no memory for the placement grid (n=%zu)", n);
    }
    memset(g.head, 0xff, sizeof *g.head * cap);
    const uint64_t max_tries = 2000ULL * n + 100000ULL;
    uint64_t tries = 0;
    size_t k = 0;
    double d2 = dmin * dmin;
    while (k < n && tries < max_tries) {
        double *p = xyz + 3 * k;
        uniform_point(r, R, p);
        tries++;
        if (too_close(&g, xyz, p, d2)) continue;
        uint32_t h = cell_hash(cell_of(&g, p[0]), cell_of(&g, p[1]), cell_of(&g, p[2]), g.mask);
        g.next[k] = g.head[h];
        g.head[h] = (int32_t)k;
        k++;
    }
    free(g.head);
    free(g.next);
    if (k < n)
        return sf__fail(NULL, SF_EINVAL,
                        "min_dist_frac=%g: placed only %zu of %zu points in %llu attempts "
                        "(too close to jamming); use a smaller min_dist_frac",
                        o->min_dist_frac, k, n, (unsigned long long)tries);
    return SF_OK;
}

int sf__mesh_points_generate(double *xyz, const sf_mesh_options *o)
{
    gsl_rng *r = seeded_rng(o->seed);
    if (!r) return sf__fail(NULL, SF_ENOMEM, "mesh: gsl_rng_alloc failed");
    int rc = SF_OK;
    if (o->placement == SF_PLACEMENT_UNIFORM) {
        for (size_t k = 0; k < o->n_points; k++) uniform_point(r, o->radius, xyz + 3 * k);
    } else {
        rc = place_mindist(r, xyz, o);
    }
    gsl_rng_free(r);
    return rc;
}

static double dist2(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return dx * dx + dy * dy + dz * dz;
}

int sf__mesh_points_validate(const double *xyz, size_t n, double radius, double tol)
{
    for (size_t k = 0; k < n; k++) {
        const double *p = xyz + 3 * k;
        if (!sf__finite(p[0]) || !sf__finite(p[1]) || !sf__finite(p[2]))
            return sf__fail(NULL, SF_EINVAL, "point %zu = (%g, %g, %g), need finite coordinates",
                            k, p[0], p[1], p[2]);
        double dev = fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / radius - 1.0);
        if (!(dev <= tol))
            return sf__fail(NULL, SF_EINVAL,
                            "point %zu: |x|/radius - 1 = %g, need within point_tolerance=%g", k,
                            dev, tol);
    }
    /* Not all coplanar: the farthest point from point 0, then the farthest from that
     * line, span a plane; some point must lie off it by more than rounding. */
    size_t a = 0, b = 0;
    double best = 0;
    for (size_t k = 1; k < n; k++) {
        double d = dist2(xyz, xyz + 3 * k);
        if (d > best) best = d, b = k;
    }
    const double *p0 = xyz + 3 * a, *p1 = xyz + 3 * b;
    double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    double nrm[3] = {0, 0, 0};
    best = 0;
    for (size_t k = 0; k < n; k++) {
        const double *p = xyz + 3 * k;
        double v[3] = {p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]};
        double cr[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0]};
        double d = cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2];
        if (d > best) best = d, nrm[0] = cr[0], nrm[1] = cr[1], nrm[2] = cr[2];
    }
    double nn = sqrt(best);
    double off_max = 0;
    if (nn > 0) {
        for (size_t k = 0; k < n; k++) {
            const double *p = xyz + 3 * k;
            double d = fabs(nrm[0] * (p[0] - p0[0]) + nrm[1] * (p[1] - p0[1]) +
                            nrm[2] * (p[2] - p0[2])) / nn;
            if (d > off_max) off_max = d;
        }
    }
    if (!(off_max > 1e-9 * radius))
        return sf__fail(NULL, SF_EINVAL,
                        "points are coplanar (largest distance from a common plane %g, need > "
                        "1e-9 * radius): no closed shell",
                        off_max);
    return SF_OK;
}
