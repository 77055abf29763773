/*
 * Fragment identification: union-find over intact edges, then one pass per property.
 * Everything is O(n + e) except the final ordering of fragments (O(k log k)).
 */
#include <stdlib.h>

#include "sf_frags_internal.h"

/* Union-find with path halving; the root of a set is its smallest node index, so the
 * final labelling does not depend on the order of edges. */
static uint32_t uf_find(uint32_t *parent, uint32_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

static void uf_union(uint32_t *parent, uint32_t a, uint32_t b)
{
    a = uf_find(parent, a);
    b = uf_find(parent, b);
    if (a == b) return;
    if (a < b) parent[b] = a;
    else parent[a] = b;
}

static int check_finite(const double *v, size_t count, const char *what)
{
    if (!v) return SF_OK;
    for (size_t i = 0; i < count; i++)
        if (!sf__finite(v[i]))
            return sf__fail(NULL, SF_EINVAL, "%s[%zu][%zu]=%g, need finite values", what, i / 3,
                            i % 3, v[i]);
    return SF_OK;
}

static int validate(size_t n, const double *masses, const double *pos0, const double *pos,
                    const double *vel, size_t n_edges, const uint32_t *edges,
                    const double *edge_weight)
{
    if (n == 0) return sf__fail(NULL, SF_EINVAL, "n_nodes=0, need >= 1");
    if (n > UINT32_MAX - 1)
        return sf__fail(NULL, SF_EINVAL, "n_nodes=%zu, need <= %u", n, UINT32_MAX - 1);
    if (!masses || !pos0)
        return sf__fail(NULL, SF_EINVAL, "%s is NULL, need an array of n_nodes=%zu",
                        masses ? "positions0" : "masses", n);
    if (n_edges > 0 && !edges)
        return sf__fail(NULL, SF_EINVAL, "edges is NULL with n_edges=%zu", n_edges);
    double total = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(masses[i] >= 0) || !sf__finite(masses[i]))
            return sf__fail(NULL, SF_EINVAL, "masses[%zu]=%g, need finite and >= 0", i,
                            masses[i]);
        total += masses[i];
    }
    if (!(total > 0))
        return sf__fail(NULL, SF_EINVAL, "total mass=%g, need > 0", total);
    int rc;
    if ((rc = check_finite(pos0, 3 * n, "positions0"))) return rc;
    if ((rc = check_finite(pos, 3 * n, "positions"))) return rc;
    if ((rc = check_finite(vel, 3 * n, "velocities"))) return rc;
    for (size_t e = 0; e < n_edges; e++) {
        if (edges[2 * e] >= n || edges[2 * e + 1] >= n)
            return sf__fail(NULL, SF_EINVAL, "edges[%zu]=(%u, %u), need indices < n_nodes=%zu",
                            e, edges[2 * e], edges[2 * e + 1], n);
        if (edge_weight && (!(edge_weight[e] >= 0) || !sf__finite(edge_weight[e])))
            return sf__fail(NULL, SF_EINVAL, "edge_weight[%zu]=%g, need finite and >= 0", e,
                            edge_weight[e]);
    }
    return SF_OK;
}

void sf_frags_free(sf_frags_t *fr)
{
    if (!fr) return;
    free(fr->node_frag);
    free(fr->n_members);
    free(fr->mass);
    free(fr);
}

/* Allocate the per-fragment arrays in two blocks (uint32 and double). */
static int alloc_frags(sf_frags_t *fr, size_t k)
{
    fr->n_members = malloc(3 * k * sizeof(uint32_t));
    fr->mass = calloc(k * 21, sizeof(double));
    if (!fr->n_members || !fr->mass) return SF_ENOMEM;
    fr->first_node = fr->n_members + k;
    fr->n_boundary = fr->n_members + 2 * k;
    double *d = fr->mass;
    fr->com0 = d + k;
    fr->com = d + 4 * k;
    fr->rg0 = d + 7 * k;
    fr->rg = d + 8 * k;
    fr->gyr0 = d + 9 * k;
    fr->gyr = d + 12 * k;
    fr->area = d + 15 * k;
    fr->shape = d + 16 * k;
    fr->momentum = d + 17 * k;
    fr->kinetic = d + 20 * k;
    return SF_OK;
}

/* Order of fragments: decreasing mass, then smallest node index. */
typedef struct frag_key {
    double mass;
    uint32_t first, tmp;
} frag_key;

/* Sort key of a mass >= 0: the bits of a non-negative double grow with its value, so
 * their complement orders by decreasing mass (-0 is mapped to +0). */
static uint64_t mass_key(double m)
{
    uint64_t b;
    if (m == 0) m = 0.0;
    memcpy(&b, &m, sizeof b);
    return ~b;
}

/*
 * Order the fragments by decreasing mass, ties by smallest node: a stable LSD radix sort
 * (11-bit digits) on mass_key. The keys arrive in increasing first-node order, and a
 * stable sort keeps that order among equal masses, so this is exactly the comparison
 * order (mass desc, first asc) at O(k) instead of qsort's O(k log k) indirect calls.
 * Digits on which all keys agree (most of the exponent bits) are skipped.
 */
static int sort_keys(frag_key *keys, size_t k)
{
    enum { BITS = 11, RADIX = 1 << BITS, PASSES = (64 + BITS - 1) / BITS };
    if (k < 2) return SF_OK;
    frag_key *tmp = malloc(k * sizeof *tmp);
    size_t *count = calloc((size_t)PASSES * RADIX, sizeof *count);
    if (!tmp || !count) {
        free(tmp);
        free(count);
        return SF_ENOMEM;
    }
    for (size_t f = 0; f < k; f++) {
        uint64_t key = mass_key(keys[f].mass);
        for (int p = 0; p < PASSES; p++) count[(size_t)p * RADIX + ((key >> (p * BITS)) & (RADIX - 1))]++;
    }
    frag_key *src = keys, *dst = tmp;
    for (int p = 0; p < PASSES; p++) {
        size_t *c = count + (size_t)p * RADIX, sum = 0;
        uint64_t digit0 = (mass_key(src[0].mass) >> (p * BITS)) & (RADIX - 1);
        if (c[digit0] == k) continue; /* every key has this digit: nothing moves */
        for (int d = 0; d < RADIX; d++) {
            size_t t = c[d];
            c[d] = sum;
            sum += t;
        }
        for (size_t f = 0; f < k; f++)
            dst[c[(mass_key(src[f].mass) >> (p * BITS)) & (RADIX - 1)]++] = src[f];
        frag_key *t = src;
        src = dst;
        dst = t;
    }
    if (src != keys) memcpy(keys, src, k * sizeof *keys);
    free(tmp);
    free(count);
    return SF_OK;
}

/* Centre of mass, gyration tensor, R_g and eigenvalues of one configuration. Zero-mass
 * fragments use equal node weights so that their geometry is still defined. */
static void geometry(sf_frags_t *fr, const double *x, const double *masses, double *com,
                     double *rg, double *gyr, double *scratch6)
{
    size_t n = fr->n_nodes, k = fr->n_frags;
    memset(com, 0, 3 * k * sizeof *com);
    for (size_t i = 0; i < n; i++) {
        uint32_t f = fr->node_frag[i];
        double w = fr->mass[f] > 0 ? masses[i] : 1.0;
        com[3 * f] += w * x[3 * i];
        com[3 * f + 1] += w * x[3 * i + 1];
        com[3 * f + 2] += w * x[3 * i + 2];
    }
    for (size_t f = 0; f < k; f++) {
        double W = fr->mass[f] > 0 ? fr->mass[f] : (double)fr->n_members[f];
        com[3 * f] /= W;
        com[3 * f + 1] /= W;
        com[3 * f + 2] /= W;
    }
    memset(scratch6, 0, 6 * k * sizeof *scratch6);
    for (size_t i = 0; i < n; i++) {
        uint32_t f = fr->node_frag[i];
        double w = fr->mass[f] > 0 ? masses[i] : 1.0;
        double dx = x[3 * i] - com[3 * f], dy = x[3 * i + 1] - com[3 * f + 1],
               dz = x[3 * i + 2] - com[3 * f + 2];
        double *t = scratch6 + 6 * f;
        t[0] += w * dx * dx;
        t[1] += w * dy * dy;
        t[2] += w * dz * dz;
        t[3] += w * dx * dy;
        t[4] += w * dx * dz;
        t[5] += w * dy * dz;
    }
    for (size_t f = 0; f < k; f++) {
        double W = fr->mass[f] > 0 ? fr->mass[f] : (double)fr->n_members[f];
        double *t = scratch6 + 6 * f;
        for (int j = 0; j < 6; j++) t[j] /= W;
        double r2 = t[0] + t[1] + t[2];
        rg[f] = sqrt(r2 > 0 ? r2 : 0);
        sf__sym3_eigenvalues(t, gyr + 3 * f);
    }
}

int sf__frags_build(sf_frags_t **out, size_t n, const double *masses, const double *pos0,
                    const double *pos, const double *vel, size_t n_edges, const uint32_t *edges,
                    const uint8_t *broken, const double *edge_weight, const sf_frags_options *o)
{
    *out = NULL;
    int rc = validate(n, masses, pos0, pos, vel, n_edges, edges, edge_weight);
    if (rc) return rc;
    if (!pos) pos = pos0;
    sf_frags_t *fr = calloc(1, sizeof *fr);
    uint32_t *parent = malloc(n * sizeof *parent);
    frag_key *keys = NULL;
    double *scratch = NULL;
    if (!fr || !parent) goto nomem;
    fr->n_nodes = n;
    fr->n_edges = n_edges;
    fr->opts = *o;
    fr->node_frag = malloc(n * sizeof *fr->node_frag);
    if (!fr->node_frag) goto nomem;

    for (size_t i = 0; i < n; i++) parent[i] = (uint32_t)i;
    for (size_t e = 0; e < n_edges; e++) {
        if (broken && broken[e]) {
            fr->n_broken++;
            continue;
        }
        uf_union(parent, edges[2 * e], edges[2 * e + 1]);
    }
    /* Provisional labels in order of the smallest node (roots are smallest members).
     * Roots come first in their set, so one pass labels every node; the number of
     * fragments is at most n, and the keys (mass, first node) of the final ordering are
     * accumulated in the same pass instead of a second sweep over the nodes. */
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t r = uf_find(parent, (uint32_t)i); /* path halving: store the root */
        parent[i] = r;
        if (r == i) k++;
    }
    keys = malloc((k ? k : 1) * sizeof *keys);
    if (!keys) goto nomem;
    k = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t r = parent[i]; /* after the pass above, parent[i] is the root */
        uint32_t f;
        if (r == i) {
            f = (uint32_t)k++;
            keys[f] = (frag_key){0.0, (uint32_t)i, f};
        } else f = fr->node_frag[r];
        fr->node_frag[i] = f;
        keys[f].mass += masses[i];
    }
    fr->n_frags = k;
    /* Final order: keys sorted, then a permutation of the provisional labels. */
    if (sort_keys(keys, k)) goto nomem;
    uint32_t *rank = parent; /* reuse: parent is no longer needed */
    for (size_t f = 0; f < k; f++) rank[keys[f].tmp] = (uint32_t)f;

    if (alloc_frags(fr, k)) goto nomem;
    scratch = malloc(6 * k * sizeof *scratch);
    if (!scratch) goto nomem;
    memset(fr->n_members, 0, 3 * k * sizeof(uint32_t));
    for (size_t f = 0; f < k; f++) {
        fr->first_node[f] = keys[f].first;
        fr->mass[f] = keys[f].mass;
    }
    for (size_t i = 0; i < n; i++) {
        uint32_t f = rank[fr->node_frag[i]];
        fr->node_frag[i] = f;
        fr->n_members[f]++;
    }
    geometry(fr, pos0, masses, fr->com0, fr->rg0, fr->gyr0, scratch);
    if (pos == pos0) { /* no current positions given: the same geometry, not recomputed */
        memcpy(fr->com, fr->com0, 3 * k * sizeof *fr->com);
        memcpy(fr->rg, fr->rg0, k * sizeof *fr->rg);
        memcpy(fr->gyr, fr->gyr0, 3 * k * sizeof *fr->gyr);
    } else geometry(fr, pos, masses, fr->com, fr->rg, fr->gyr, scratch);
    if (vel) {
        for (size_t i = 0; i < n; i++) {
            uint32_t f = fr->node_frag[i];
            const double *v = vel + 3 * i;
            fr->momentum[3 * f] += masses[i] * v[0];
            fr->momentum[3 * f + 1] += masses[i] * v[1];
            fr->momentum[3 * f + 2] += masses[i] * v[2];
            fr->kinetic[f] += 0.5 * masses[i] * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        }
    }
    /* Fracture surface: broken edges between two different fragments count for both. */
    if (broken) {
        for (size_t e = 0; e < n_edges; e++) {
            if (!broken[e]) continue;
            uint32_t fa = fr->node_frag[edges[2 * e]], fb = fr->node_frag[edges[2 * e + 1]];
            if (fa == fb) continue;
            double w = edge_weight ? edge_weight[e] : 1.0;
            fr->area[fa] += w;
            fr->area[fb] += w;
            fr->n_boundary[fa]++;
            fr->n_boundary[fb]++;
        }
    }
    for (size_t f = 0; f < k; f++)
        fr->shape[f] = fr->mass[f] > 0 ? fr->rg0[f] * fr->area[f] / fr->mass[f] : 0.0;

    free(scratch);
    free(keys);
    free(parent);
    *out = fr;
    return SF_OK;
nomem:
    free(scratch);
    free(keys);
    free(parent);
    sf_frags_free(fr);
    return sf__fail(NULL, SF_ENOMEM, "fragments of a graph with %zu nodes", n);
}

int sf_frags_create_graph(sf_frags_t **out, size_t n_nodes, const double *masses,
                          const double *positions0, const double *positions,
                          const double *velocities, size_t n_edges, const uint32_t *edges,
                          const uint8_t *broken, const double *edge_weight,
                          const sf_frags_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_frags_create_graph: out is NULL");
    *out = NULL;
    sf_frags_options o;
    int rc = sf__frags_options_load(&o, opts);
    if (rc) return rc;
    return sf__frags_build(out, n_nodes, masses, positions0, positions, velocities, n_edges,
                           edges, broken, edge_weight, &o);
}
