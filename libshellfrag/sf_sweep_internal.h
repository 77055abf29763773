/* Private definitions of the sweep module (sf_sweep*.c). */
#ifndef SHELLFRAG_SF_SWEEP_INTERNAL_H
#define SHELLFRAG_SF_SWEEP_INTERNAL_H

#include <stdio.h>

#include "sf_internal.h"
#include "shellfrag/sf_sweep.h"

/* Result file layout, version 1 (see sf_sweep.h). */
#define SF__SWEEP_MAGIC "SFSWEEP"   /* 7 characters + NUL = 8 bytes */
#define SF__SWEEP_VERSION 1u
#define SF__SWEEP_HEADER 120u       /* bytes before the per-fragment arrays */
#define SF__SWEEP_PER_FRAGMENT 28u  /* f64 mass, u32 nodes, f64 R_g, f64 S */
#define SF__SWEEP_MAX_FRAGMENTS 0x7fffffffu

struct sf_sweep {
    sf_sweep_options opts;
    sf_sim_options sim;
    uint64_t hash;
    size_t n_values;
    double *values;   /* [n_values] */
    double *controls; /* [n_values] E0 or P0 */
};

struct sf_sweep_result {
    sf_sweep_record rec;
    double *masses;        /* [n] */
    uint32_t *node_counts; /* [n] */
    double *rg;            /* [n] */
    double *shape;         /* [n] */
};

/* Job key of (k, r) of sw: hash of (config hash, value, k, r, seed). */
uint64_t sf__sweep_job_key(const sf_sweep_t *sw, uint32_t k, uint32_t r);


/* A result with room for n fragments (arrays uninitialised); NULL without memory. */
sf_sweep_result_t *sf__sweep_result_alloc(uint32_t n);


#endif /* SHELLFRAG_SF_SWEEP_INTERNAL_H */
