/* Private definition of the fragment-set handle, shared by the sf_frags*.c files. */
#ifndef SHELLFRAG_SF_FRAGS_INTERNAL_H
#define SHELLFRAG_SF_FRAGS_INTERNAL_H
#include "shellfrag/sf_frags.h"
#include "sf_internal.h"

struct sf_frags {
    size_t n_nodes, n_edges, n_broken, n_frags;
    sf_frags_options opts;
    uint32_t *node_frag;   /* [n] */
    uint32_t *n_members;   /* [k] */
    uint32_t *first_node;  /* [k] */
    uint32_t *n_boundary;  /* [k] */
    double *mass;          /* [k] */
    double *com0, *com;    /* [k][3] */
    double *rg0, *rg;      /* [k] */
    double *gyr0, *gyr;    /* [k][3] */
    double *area;          /* [k] */
    double *shape;         /* [k] */
    double *momentum;      /* [k][3] */
    double *kinetic;       /* [k] */
};

/* Copy the caller's options over the defaults and validate every field. */
int sf__frags_options_load(sf_frags_options *out, const sf_frags_options *user);

/* The shared constructor behind both public ones (arguments as sf_frags_create_graph,
 * options already loaded and validated). */
int sf__frags_build(sf_frags_t **out, size_t n, const double *masses, const double *pos0,
                    const double *pos, const double *vel, size_t n_edges, const uint32_t *edges,
                    const uint8_t *broken, const double *edge_weight, const sf_frags_options *o);

/* Eigenvalues of the symmetric 3x3 matrix (xx, yy, zz, xy, xz, yz), descending. */
void sf__sym3_eigenvalues(const double t[6], double ev[3]);

#endif
