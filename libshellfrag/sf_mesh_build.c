/* Everything derived from the vertices and the outward triangles, in O(N) passes:
 * springs (from the half-edges, no global sort), spring -> triangles, node -> spring
 * CSR, chord and dual (Voronoi) lengths, exact spherical Voronoi areas, quality. */
#include <stdlib.h>

#include "sf_mesh_internal.h"

#define NO_TRI UINT32_MAX

typedef struct build_tmp {
    uint32_t *lo_off; /* [n+1] start of node i's springs (i the smaller end) */
    uint32_t *fill;   /* [n] running counters */
    double *nrm;      /* [nt][3] unit outward normals = circumcentres / R */
    struct cell_acc *acc; /* [n] Voronoi cell accumulators */
} build_tmp;

static void tmp_free(build_tmp *t)
{
    free(t->lo_off);
    free(t->fill);
    free(t->nrm);
    free(t->acc);
}

/* Half the signed area of the spherical triangle (a, b, c) on the unit sphere, as the
 * complex number den + i det whose argument it is (Van Oosterom and Strackee):
 * tan(E/2) = a.(b x c) / (1 + a.b + b.c + c.a), positive when counter-clockwise seen
 * from outside. The triple product is taken on differences, which keeps its relative
 * accuracy for tiny triangles. */
static void half_excess(const double *a, const double *b, const double *c, double *re,
                        double *im)
{
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    *im = a[0] * (u[1] * v[2] - u[2] * v[1]) + a[1] * (u[2] * v[0] - u[0] * v[2]) +
          a[2] * (u[0] * v[1] - u[1] * v[0]);
    *re = 1.0 + (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) +
          (b[0] * c[0] + b[1] * c[1] + b[2] * c[2]) + (c[0] * a[0] + c[1] * a[1] + c[2] * a[2]);
}

/*
 * A cell's area is the sum of the arguments of its fan pieces: multiplying the complex
 * numbers and taking one atan2 per node costs far less than one atan2 per piece. The
 * running product's argument is unwrapped by counting crossings of the negative real
 * axis, which is exact while every step is below pi/2 (re > 0); a node with a larger
 * piece (only in very coarse meshes) is summed directly instead.
 */
typedef struct cell_acc {
    double re, im;
    int32_t turns; /* completed windings, in units of 2 pi */
    int32_t direct; /* 1: a piece had re <= 0; sum this node piece by piece */
} cell_acc;

static void cell_mul(cell_acc *c, double re, double im)
{
    if (!(re > 0)) {
        c->direct = 1;
        return;
    }
    double r = c->re * re - c->im * im, i = c->re * im + c->im * re;
    if (c->re < 0) {
        if (c->im >= 0 && i < 0) c->turns++;
        else if (c->im < 0 && i >= 0) c->turns--;
    }
    double s = fabs(r) + fabs(i);
    if (s > 0x1p200 || s < 0x1p-200) { /* keep the product in range; only its angle counts */
        r /= s;
        i /= s;
    }
    c->re = r;
    c->im = i;
}

/* Springs from the half-edges: with consistent orientation every edge appears once as
 * i->j with i < j, so bucketing those by i and sorting each (tiny) bucket by j gives the
 * springs in (i, j) order directly. */
static int build_springs(sf_mesh_t *m, build_tmp *tp, int bad, const char *what)
{
    const size_t n = m->n, nt = m->nt, ne = m->ne;
    uint32_t *lo = tp->lo_off;
    memset(lo, 0, sizeof *lo * (n + 1));
    for (size_t t = 0; t < nt; t++) {
        const uint32_t *v = m->tri + 3 * t;
        for (int k = 0; k < 3; k++) {
            uint32_t a = v[k], b = v[(k + 1) % 3]; /* indices checked by build_triangles */
            if (a < b) lo[a + 1]++;
        }
    }
    for (size_t i = 0; i < n; i++) lo[i + 1] += lo[i];
    if (lo[n] != ne)
        return sf__fail(NULL, bad, "%s: %u half-edges i->j with i<j, expected %zu (each edge "
                        "in two oppositely wound triangles)", what, lo[n], ne);
    memcpy(tp->fill, lo, sizeof *lo * n);
    for (size_t t = 0; t < nt; t++) {
        const uint32_t *v = m->tri + 3 * t;
        for (int k = 0; k < 3; k++) {
            uint32_t a = v[k], b = v[(k + 1) % 3];
            if (a < b) {
                uint32_t e = tp->fill[a]++;
                m->spring[2 * e] = a;
                m->spring[2 * e + 1] = b;
                m->spring_tri[2 * e] = (uint32_t)t;
                m->spring_tri[2 * e + 1] = NO_TRI;
            }
        }
    }
    for (size_t i = 0; i < n; i++) { /* insertion sort of each bucket by j */
        for (uint32_t e = lo[i] + 1; e < lo[i + 1]; e++) {
            uint32_t j = m->spring[2 * e + 1], t0 = m->spring_tri[2 * e];
            uint32_t f = e;
            while (f > lo[i] && m->spring[2 * (f - 1) + 1] > j) {
                m->spring[2 * f + 1] = m->spring[2 * (f - 1) + 1];
                m->spring_tri[2 * f] = m->spring_tri[2 * (f - 1)];
                f--;
            }
            m->spring[2 * f + 1] = j;
            m->spring_tri[2 * f] = t0;
        }
        for (uint32_t e = lo[i] + 1; e < lo[i + 1]; e++)
            if (m->spring[2 * e + 1] == m->spring[2 * (e - 1) + 1])
                return sf__fail(NULL, bad, "%s: edge (%zu, %u) wound the same way in two "
                                "triangles, need a consistently oriented surface", what, i,
                                m->spring[2 * e + 1]);
    }
    /* the second triangle of each spring: the half-edge j->i */
    for (size_t t = 0; t < nt; t++) {
        const uint32_t *v = m->tri + 3 * t;
        for (int k = 0; k < 3; k++) {
            uint32_t a = v[k], b = v[(k + 1) % 3];
            if (a < b) continue;
            uint32_t e = lo[b], end = lo[b + 1];
            while (e < end && m->spring[2 * e + 1] != a) e++;
            if (e == end || m->spring_tri[2 * e + 1] != NO_TRI)
                return sf__fail(NULL, bad, "%s: edge (%u, %u) of triangle %zu has no "
                                "oppositely wound partner, need a closed surface", what, b,
                                a, t);
            m->spring_tri[2 * e + 1] = (uint32_t)t;
        }
    }
    return SF_OK;
}

/* Node -> spring CSR. Visiting springs in increasing index appends to both ends, so
 * every node's list comes out sorted. */
static void build_csr(sf_mesh_t *m, build_tmp *tp)
{
    const size_t n = m->n, ne = m->ne;
    uint32_t *off = m->csr_off;
    memset(off, 0, sizeof *off * (n + 1));
    for (size_t e = 0; e < ne; e++) {
        off[m->spring[2 * e] + 1]++;
        off[m->spring[2 * e + 1] + 1]++;
    }
    for (size_t i = 0; i < n; i++) off[i + 1] += off[i];
    memcpy(tp->fill, off, sizeof *off * n);
    for (size_t e = 0; e < ne; e++) {
        m->csr_idx[tp->fill[m->spring[2 * e]]++] = (uint32_t)e;
        m->csr_idx[tp->fill[m->spring[2 * e + 1]]++] = (uint32_t)e;
    }
}

/* Flat areas and unit outward normals; the circumcentre of a triangle on the sphere is
 * R times the unit normal of its plane when the centre lies inside. With orient set
 * (triangles from the hull, centre known to be inside) inward triangles are flipped;
 * otherwise they are an error. */
static int build_triangles(sf_mesh_t *m, build_tmp *tp, int orient, int bad, const char *what)
{
    const double *x = m->xyz;
    for (size_t t = 0; t < m->nt; t++) {
        uint32_t *v = m->tri + 3 * t;
        for (int k = 0; k < 3; k++)
            if (v[k] >= m->n || v[k] == v[(k + 1) % 3])
                return sf__fail(NULL, bad, "%s: triangle %zu = (%u, %u, %u), need distinct "
                                "vertex indices < %zu", what, t, v[0], v[1], v[2], m->n);
        const double *a = x + 3 * (size_t)v[0], *b = x + 3 * (size_t)v[1],
                     *c = x + 3 * (size_t)v[2];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                        u[0] * w[1] - u[1] * w[0]};
        double len = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
        double side = cr[0] * a[0] + cr[1] * a[1] + cr[2] * a[2];
        if (orient && side < 0) {
            uint32_t s1 = v[1];
            v[1] = v[2];
            v[2] = s1;
            cr[0] = -cr[0];
            cr[1] = -cr[1];
            cr[2] = -cr[2];
            side = -side;
        }
        if (!(len > 0) || !(side > 0))
            return sf__fail(NULL, bad, "%s: triangle %zu = (%u, %u, %u) is degenerate or not "
                            "wound outward (plane offset %g), need outward triangles around "
                            "the centre", what, t, v[0], v[1], v[2], side / (len > 0 ? len : 1));
        m->tri_area[t] = 0.5 * len;
        double *nn = tp->nrm + 3 * t;
        nn[0] = cr[0] / len;
        nn[1] = cr[1] / len;
        nn[2] = cr[2] / len;
    }
    return SF_OK;
}

/* Lengths and areas per spring. The Voronoi edge of spring i->j runs from c1 (right
 * of i->j) to c0 (left): node i gets the fan triangle (x_i, c1, c0) and node j gets
 * (x_j, c0, c1), both counter-clockwise. Signed fan areas make each cell's sum exact
 * whatever its shape, and all pieces tile the sphere once. */
static void build_springs_geometry(sf_mesh_t *m, const build_tmp *tp)
{
    const double R = m->radius, inv_r = 1.0 / R, r2 = R * R;
    cell_acc *acc = tp->acc;
    for (size_t i = 0; i < m->n; i++) acc[i] = (cell_acc){1.0, 0.0, 0, 0};
    for (size_t e = 0; e < m->ne; e++) {
        uint32_t i = m->spring[2 * e], j = m->spring[2 * e + 1];
        const double *a = m->xyz + 3 * (size_t)i, *b = m->xyz + 3 * (size_t)j;
        double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        m->rest[e] = sqrt(dx * dx + dy * dy + dz * dz);
        const double *c0 = tp->nrm + 3 * (size_t)m->spring_tri[2 * e];
        const double *c1 = tp->nrm + 3 * (size_t)m->spring_tri[2 * e + 1];
        double cx = c0[1] * c1[2] - c0[2] * c1[1], cy = c0[2] * c1[0] - c0[0] * c1[2],
               cz = c0[0] * c1[1] - c0[1] * c1[0];
        double dot = c0[0] * c1[0] + c0[1] * c1[1] + c0[2] * c1[2];
        m->dual[e] = R * atan2(sqrt(cx * cx + cy * cy + cz * cz), dot);
        double ua[3] = {a[0] * inv_r, a[1] * inv_r, a[2] * inv_r};
        double ub[3] = {b[0] * inv_r, b[1] * inv_r, b[2] * inv_r};
        double re, im;
        half_excess(ua, c1, c0, &re, &im);
        cell_mul(&acc[i], re, im);
        half_excess(ub, c0, c1, &re, &im);
        cell_mul(&acc[j], re, im);
    }
    for (size_t i = 0; i < m->n; i++) {
        double half;
        if (!acc[i].direct) {
            half = atan2(acc[i].im, acc[i].re) + 2.0 * M_PI * (double)acc[i].turns;
        } else {
            half = 0;
            const double *x = m->xyz + 3 * i;
            double ux[3] = {x[0] * inv_r, x[1] * inv_r, x[2] * inv_r};
            for (uint32_t q = m->csr_off[i]; q < m->csr_off[i + 1]; q++) {
                uint32_t e = m->csr_idx[q];
                int lower = m->spring[2 * e] == i; /* i is the i of i->j */
                const double *c0 = tp->nrm + 3 * (size_t)m->spring_tri[2 * e];
                const double *c1 = tp->nrm + 3 * (size_t)m->spring_tri[2 * e + 1];
                double re, im;
                if (lower) half_excess(ux, c1, c0, &re, &im);
                else half_excess(ux, c0, c1, &re, &im);
                half += atan2(im, re);
            }
        }
        m->node_area[i] = r2 * 2.0 * half;
    }
}

static void build_quality(sf_mesh_t *m)
{
    sf_mesh_quality *q = &m->quality;
    memset(q, 0, sizeof *q);
    q->struct_size = sizeof *q;
    q->degree_min = UINT32_MAX;
    for (size_t i = 0; i < m->n; i++) {
        uint32_t d = m->csr_off[i + 1] - m->csr_off[i];
        if (d < q->degree_min) q->degree_min = d;
        if (d > q->degree_max) q->degree_max = d;
    }
    q->spring_min = q->dual_min = INFINITY;
    q->spring_max = q->dual_max = -INFINITY;
    double ls = 0, ws = 0;
    for (size_t e = 0; e < m->ne; e++) {
        double l = m->rest[e], w = m->dual[e];
        ls += l;
        ws += w;
        if (l < q->spring_min) q->spring_min = l;
        if (l > q->spring_max) q->spring_max = l;
        if (w < q->dual_min) q->dual_min = w;
        if (w > q->dual_max) q->dual_max = w;
    }
    q->spring_mean = ls / (double)m->ne;
    q->dual_mean = ws / (double)m->ne;
    q->area_min = INFINITY;
    q->area_max = -INFINITY;
    double s = 0;
    for (size_t i = 0; i < m->n; i++) {
        double a = m->node_area[i];
        s += a;
        if (a < q->area_min) q->area_min = a;
        if (a > q->area_max) q->area_max = a;
    }
    q->area_sum = s;
    q->area_mean = s / (double)m->n;
    double v = 0;
    for (size_t i = 0; i < m->n; i++) {
        double d = m->node_area[i] - q->area_mean;
        v += d * d;
    }
    q->area_cv = sqrt(v / (double)m->n) / q->area_mean;
}

int sf__mesh_build(sf_mesh_t *m, int orient, int bad, const char *what)
{
    build_tmp tp = {
        .lo_off = malloc(sizeof(uint32_t) * (m->n + 1)),
        .fill = malloc(sizeof(uint32_t) * m->n),
        .nrm = malloc(sizeof(double) * 3 * m->nt),
        .acc = malloc(sizeof(struct cell_acc) * m->n),
    };
    if (!tp.lo_off || !tp.fill || !tp.nrm || !tp.acc) {
        tmp_free(&tp);
        return sf__fail(NULL, SF_ENOMEM, "mesh: no memory for temporary arrays (n=%zu)", m->n);
    }
    int rc = build_triangles(m, &tp, orient, bad, what);
    if (!rc) rc = build_springs(m, &tp, bad, what);
    if (!rc) {
        build_csr(m, &tp);
        build_springs_geometry(m, &tp);
        build_quality(m);
    }
    tmp_free(&tp);
    return rc;
}
