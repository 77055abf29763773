/* Private definition of the ensemble handle, shared by the sf_ensemble*.c files. */
#ifndef SHELLFRAG_SF_ENSEMBLE_INTERNAL_H
#define SHELLFRAG_SF_ENSEMBLE_INTERNAL_H
#include "shellfrag/sf_ensemble.h"
#include "sf_internal.h"

/* One realization. The per-fragment arrays live in one block: mass, rg, shape [n]
 * doubles then dust [n] bytes; rg/shape are NULL when not recorded. */
typedef struct sf__ens_real {
    double control;
    uint64_t id;
    double row[SF_ENS_REAL_NCOL]; /* the order parameters, as copied out */
    size_t n;                     /* fragments stored (0 if keep_fragments = 0) */
    double *mass, *rg, *shape;
    uint8_t *dust;
} sf__ens_real;

struct sf_ensemble {
    sf_ensemble_options opts;
    size_t n, cap;          /* records, allocated slots */
    sf__ens_real **rec;     /* [n], sorted by (control, id), keys unique */
    char errmsg[SF__ERRMSG_LEN];
};

/* Order of records: control, then id (total on finite controls). */
int sf__ens_cmp(double ca, uint64_t ia, double cb, uint64_t ib);

/* Range [*a, *b) of records selected by control (NaN: all). SF_ENOTFOUND (message
 * written) if none. */
int sf__ens_select(const sf_ensemble_t *ens, double control, size_t *a, size_t *b);

/* Check that the records [a, b) carry per-fragment values (and R_g / S if asked). */
int sf__ens_need_values(const sf_ensemble_t *ens, size_t a, size_t b, int32_t which);

/* Pooled values of one quantity over the records [a, b) into a new array (free()),
 * optionally without dust; *n_out values. mass_out (may be NULL) gets the matching
 * masses. */
int sf__ens_gather(const sf_ensemble_t *ens, size_t a, size_t b, int32_t which,
                   uint32_t exclude_dust, double **out, double **mass_out, size_t *n_out);

/* Histogram options with automatic lo/hi resolved over the whole ensemble (kept values of
 * `which`, dust rules applied), so that every control value shares the same bins. */
int sf__ens_hist_options(const sf_ensemble_t *ens, const sf_hist_options *user,
                         int32_t which, uint32_t exclude_dust, sf_hist_options *o);

/* Means and standard errors per control value into rows (SF_ENS_NCOL), groups [g]. */
int sf__ens_order_rows(const sf_ensemble_t *ens, double **rows, size_t *n_groups);

#endif
