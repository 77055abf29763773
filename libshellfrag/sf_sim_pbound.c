/*
 * The threaded pressure's boundary tables (pressure with threads: p0 > 0, nthreads > 1).
 *
 * The triangles are in the order of their lowest vertex (sf_sim_build.c) and the thread
 * blocks are node ranges, so each block's triangles, those of its lowest vertices, are
 * a range t_lo .. t_hi, which its thread computes right after the block's springs
 * (sf_sim_step.c, pressure_tris). A node whose triangles are all its block's (an
 * interior node) gets them there in ascending order, which is the order of the
 * one-thread loop (pressure_scatter): its thread adds their forces straight to f. The
 * other nodes, boundary nodes, have a triangle whose lowest vertex is in an earlier
 * block (a triangle's vertices are at or above its lowest, so a node's triangles from
 * earlier blocks come first in triangle order): the triangles touching them (boundary
 * triangles) store their forces in slots, which each boundary node's block adds to it in
 * triangle order after the barrier, before its kick (pressure_boundary). At N = 23,000
 * and two blocks about 2% of the triangles are boundary ones; a stored force per
 * triangle and a triangle list per node cost 76 bytes a node.
 */
#include <stdlib.h>
#include <string.h>

#include "sf_sim_internal.h"

void sf__sim_pbound_free(sf__pbound *pb)
{
    free(pb->tri);
    free(pb->mask);
    free(pb->fv);
    free(pb->node);
    free(pb->row);
    free(pb->slot);
    memset(pb, 0, sizeof *pb);
}

size_t sf__sim_pbound_bytes(const sf__pbound *pb)
{
    return (size_t)pb->nbt * (4 + 1 + 24) + (size_t)pb->nbn * 8 + 4 +
           (pb->row ? (size_t)pb->row[pb->nbn] * 4 : 0);
}

/* The boundary nodes of the partition bnd: flags [n] (1: boundary), each triangle's
 * vertices beyond the block of its lowest vertex. */
static void boundary_nodes(const sf_sim_t *s, const uint32_t *bnd, uint8_t *flag)
{
    uint32_t hi = bnd[1];
    for (uint32_t t = 0, b = 0; t < s->nt; t++) {
        const uint32_t *v = s->tri + 3 * (size_t)t, lo = sf__min3(v);
        while (lo >= hi) hi = bnd[++b + 1]; /* lowest vertices ascend */
        for (int e = 0; e < 3; e++)
            if (v[e] >= hi) flag[v[e]] = 1;
    }
}

static unsigned tri_mask(const uint8_t *flag, const uint32_t *v)
{
    return (unsigned)flag[v[0]] | (unsigned)flag[v[1]] << 1 | (unsigned)flag[v[2]] << 2;
}

int sf__sim_pbound_build(const sf_sim_t *s, const uint32_t *bnd, sf__pbound *pb)
{
    memset(pb, 0, sizeof *pb);
    const uint32_t n = s->n, nt = s->nt;
    uint8_t *flag = calloc(n, 1);
    uint32_t *index = malloc(sizeof *index * n); /* node -> its place in pb->node */
    if (!flag || !index) goto nomem;
    boundary_nodes(s, bnd, flag);
    for (uint32_t i = 0; i < n; i++) pb->nbn += flag[i];
    for (uint32_t t = 0; t < nt; t++) pb->nbt += tri_mask(flag, s->tri + 3 * (size_t)t) != 0;
    pb->tri = malloc(sizeof *pb->tri * (pb->nbt ? pb->nbt : 1));
    pb->mask = malloc(pb->nbt ? pb->nbt : 1);
    pb->fv = malloc(sizeof *pb->fv * 3 * (pb->nbt ? pb->nbt : 1));
    pb->node = malloc(sizeof *pb->node * (pb->nbn ? pb->nbn : 1));
    pb->row = calloc((size_t)pb->nbn + 1, sizeof *pb->row);
    if (!pb->tri || !pb->mask || !pb->fv || !pb->node || !pb->row) goto nomem;
    for (uint32_t i = 0, k = 0; i < n; i++)
        if (flag[i]) {
            index[i] = k;
            pb->node[k++] = i;
        }
    /* each boundary node's slots by counting sort: ascending slots = ascending triangles */
    for (uint32_t t = 0, p = 0; t < nt; t++) {
        const uint32_t *v = s->tri + 3 * (size_t)t;
        const unsigned mask = tri_mask(flag, v);
        if (!mask) continue;
        pb->tri[p] = t;
        pb->mask[p++] = (uint8_t)mask;
        for (int e = 0; e < 3; e++)
            if (mask >> e & 1) pb->row[index[v[e]] + 1]++;
    }
    for (uint32_t k = 0; k < pb->nbn; k++) pb->row[k + 1] += pb->row[k];
    pb->slot = malloc(sizeof *pb->slot * (pb->row[pb->nbn] ? pb->row[pb->nbn] : 1));
    if (!pb->slot) goto nomem;
    for (uint32_t p = 0; p < pb->nbt; p++) {
        const uint32_t *v = s->tri + 3 * (size_t)pb->tri[p];
        for (int e = 0; e < 3; e++)
            if (pb->mask[p] >> e & 1) pb->slot[pb->row[index[v[e]]]++] = p;
    }
    for (uint32_t k = pb->nbn; k > 0; k--) pb->row[k] = pb->row[k - 1];
    pb->row[0] = 0;
    free(flag);
    free(index);
    return SF_OK;
nomem:
    free(flag);
    free(index);
    sf__sim_pbound_free(pb);
    return SF_ENOMEM;
}

/* The first triangle whose lowest vertex is node i or above. */
static uint32_t first_triangle_from(const sf_sim_t *s, uint32_t i)
{
    uint32_t lo = 0, hi = s->nt;
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (sf__min3(s->tri + 3 * (size_t)mid) < i) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}
void sf__sim_pbound_apply(sf_sim_t *s, sf__pbound *pb)
{
    sf__sim_pbound_free(&s->pb);
    s->pb = *pb;
    memset(pb, 0, sizeof *pb);
    for (int b = 0; b < s->nblocks; b++) {
        sf__block *B = s->blk + b;
        B->t_lo = first_triangle_from(s, B->lo);
        B->t_hi = b + 1 < s->nblocks ? first_triangle_from(s, B->hi) : s->nt;
        B->bt_lo = sf__lower_bound_u32(s->pb.tri, s->pb.nbt, B->t_lo); /* first slot */
        B->bt_hi = sf__lower_bound_u32(s->pb.tri, s->pb.nbt, B->t_hi);
    }
}
