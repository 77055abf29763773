/* Accessors, one-realization summary and CSV output of a fragment set. */
#include <stdio.h>
#include <stdlib.h>

#include "sf_frags_internal.h"

#define FRAGS_SUMMARY_V1_SIZE (offsetof(sf_frags_summary, kinetic_total) + sizeof(double))

size_t sf_frags_count(const sf_frags_t *fr) { return fr ? fr->n_frags : 0; }
size_t sf_frags_n_nodes(const sf_frags_t *fr) { return fr ? fr->n_nodes : 0; }

#define BORROW(type, name, field, per_node)                                 \
    const type *name(const sf_frags_t *fr, size_t *n_out)                   \
    {                                                                       \
        if (n_out) *n_out = fr ? (per_node ? fr->n_nodes : fr->n_frags) : 0; \
        return fr ? fr->field : NULL;                                       \
    }
BORROW(uint32_t, sf_frags_node_fragment, node_frag, 1)
BORROW(double, sf_frags_masses, mass, 0)
BORROW(uint32_t, sf_frags_node_counts, n_members, 0)
BORROW(uint32_t, sf_frags_first_nodes, first_node, 0)
BORROW(double, sf_frags_com_initial, com0, 0)
BORROW(double, sf_frags_com, com, 0)
BORROW(double, sf_frags_rg_initial, rg0, 0)
BORROW(double, sf_frags_rg, rg, 0)
BORROW(double, sf_frags_gyration_initial, gyr0, 0)
BORROW(double, sf_frags_gyration, gyr, 0)
BORROW(double, sf_frags_fracture_area, area, 0)
BORROW(uint32_t, sf_frags_broken_boundary, n_boundary, 0)
BORROW(double, sf_frags_shape, shape, 0)
BORROW(double, sf_frags_momentum, momentum, 0)
BORROW(double, sf_frags_kinetic_energy, kinetic, 0)
#undef BORROW

int sf_frags_get_summary(const sf_frags_t *fr, sf_frags_summary *s)
{
    if (!fr || !s)
        return sf__fail(NULL, SF_EINVAL, "sf_frags_get_summary: %s is NULL",
                        fr ? "summary" : "fragment set");
    if (s->struct_size < FRAGS_SUMMARY_V1_SIZE || s->struct_size > sizeof *s)
        return sf__fail(NULL, SF_EVERSION, "sf_frags_summary struct_size=%u unsupported, need %zu..%zu",
                        s->struct_size, (size_t)FRAGS_SUMMARY_V1_SIZE, sizeof *s);
    sf_frags_summary r;
    memset(&r, 0, sizeof r);
    size_t k = fr->n_frags;
    double m_tot = 0, m1 = 0, m2 = 0, dust = 0, ekin = 0;
    uint32_t n_dust = 0;
    for (size_t f = 0; f < k; f++) {
        m_tot += fr->mass[f];
        m1 += fr->mass[f];
        m2 += fr->mass[f] * fr->mass[f];
        ekin += fr->kinetic[f];
        if (fr->n_members[f] <= fr->opts.dust_max_nodes) {
            n_dust++;
            dust += fr->mass[f];
        }
    }
    r.n_fragments = (uint32_t)k;
    r.n_dust = n_dust;
    r.n_nodes = (uint32_t)fr->n_nodes;
    r.n_edges = fr->n_edges;
    r.n_broken = fr->n_broken;
    r.mass_total = m_tot;
    r.mmax_frac = fr->mass[0] / m_tot;
    r.m2nd_frac = k > 1 ? fr->mass[1] / m_tot : 0.0;
    r.mavg_with_largest = m2 / m1;
    /* Moments without the largest (fragment 0), summed directly: m2 - mass[0]^2 would
     * cancel catastrophically when the largest fragment dominates (damage regime). */
    double m1x = 0, m2x = 0;
    for (size_t f = 1; f < k; f++) {
        m1x += fr->mass[f];
        m2x += fr->mass[f] * fr->mass[f];
    }
    r.mavg = fr->opts.include_largest ? r.mavg_with_largest : (m1x > 0 ? m2x / m1x : 0.0);
    r.dust_mass_frac = dust / m_tot;
    r.kinetic_total = ekin;
    uint32_t size = s->struct_size;
    memcpy(s, &r, size);
    s->struct_size = size;
    return SF_OK;
}

static int frags_csv_body(FILE *f, const void *ctx)
{
    const sf_frags_t *fr = ctx;
    fprintf(f, "# libshellfrag %s fragments: %zu fragments of %zu nodes, %zu of %zu edges broken\n",
            sf_version_string(), fr->n_frags, fr->n_nodes, fr->n_broken, fr->n_edges);
    fprintf(f, "index,mass,n_nodes,first_node,com0_x,com0_y,com0_z,com_x,com_y,com_z,rg0,rg,"
               "gyr0_1,gyr0_2,gyr0_3,gyr_1,gyr_2,gyr_3,area,n_broken,shape,p_x,p_y,p_z,"
               "kinetic\n");
    for (size_t k = 0; k < fr->n_frags && !ferror(f); k++) {
        const double *c0 = fr->com0 + 3 * k, *c = fr->com + 3 * k, *g0 = fr->gyr0 + 3 * k,
                     *g = fr->gyr + 3 * k, *p = fr->momentum + 3 * k;
        fprintf(f,
                "%zu,%.17g,%u,%u,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                "%.17g,%.17g,%.17g,%.17g,%.17g,%u,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                k, fr->mass[k], fr->n_members[k], fr->first_node[k], c0[0], c0[1], c0[2], c[0],
                c[1], c[2], fr->rg0[k], fr->rg[k], g0[0], g0[1], g0[2], g[0], g[1], g[2],
                fr->area[k], fr->n_boundary[k], fr->shape[k], p[0], p[1], p[2], fr->kinetic[k]);
    }
    return SF_OK; /* a failed write shows in ferror(f) */
}

int sf_frags_write_csv(const sf_frags_t *fr, const char *path)
{
    if (!fr || !path)
        return sf__fail(NULL, SF_EINVAL, "sf_frags_write_csv: %s is NULL",
                        fr ? "path" : "fragment set");
    return sf__atomic_write(path, frags_csv_body, fr, NULL, "sf_frags_write_csv");
}

/* Closed-form eigenvalues of a symmetric 3x3 matrix (Smith 1961), clamped so that
 * rounding never produces tiny negative values for positive semi-definite input. */
void sf__sym3_eigenvalues(const double t[6], double ev[3])
{
    double a = t[0], b = t[1], c = t[2], d = t[3], e = t[4], f = t[5];
    double p1 = d * d + e * e + f * f;
    double q = (a + b + c) / 3.0;
    double l1, l2, l3;
    double p2 = (a - q) * (a - q) + (b - q) * (b - q) + (c - q) * (c - q) + 2.0 * p1;
    if (!(p2 > 1e-30 * (q * q + 1e-300))) {
        l1 = l2 = l3 = q;
    } else {
        double p = sqrt(p2 / 6.0);
        double B0 = (a - q) / p, B1 = (b - q) / p, B2 = (c - q) / p;
        double B3 = d / p, B4 = e / p, B5 = f / p;
        double detB = B0 * (B1 * B2 - B5 * B5) - B3 * (B3 * B2 - B5 * B4) +
                      B4 * (B3 * B5 - B1 * B4);
        double r = detB / 2.0;
        if (r > 1) r = 1;
        if (r < -1) r = -1;
        double phi = acos(r) / 3.0;
        l1 = q + 2.0 * p * cos(phi);
        l3 = q + 2.0 * p * cos(phi + 2.0943951023931954923);
        l2 = 3.0 * q - l1 - l3;
    }
    double v[3] = {l1, l2, l3};
    for (int i = 0; i < 3; i++)
        if (v[i] < 0 && q >= 0) v[i] = 0;
    /* sort descending */
    for (int i = 0; i < 2; i++)
        for (int j = i + 1; j < 3; j++)
            if (v[j] > v[i]) {
                double s = v[i];
                v[i] = v[j];
                v[j] = s;
            }
    ev[0] = v[0];
    ev[1] = v[1];
    ev[2] = v[2];
}
