/* Private: the scan result handle shared by sf_image_scan.c and sf_image_stats.c. */
#ifndef SHELLFRAG_SF_IMAGE_SCAN_INTERNAL_H
#define SHELLFRAG_SF_IMAGE_SCAN_INTERNAL_H

#include "sf_image_internal.h"

/* Corner-count perimeter weights (Vossepoel & Smeulders 1982: 0.980 per even step,
 * 1.406 per odd step, -0.091 per corner), applied to the midpoint boundary whose
 * diagonal pieces are half an odd step. Least squares over all directions gives the
 * same numbers (0.9800, 0.7030, -0.0908). */
#define SF__VS_STRAIGHT 0.980
#define SF__VS_DIAG 0.703
#define SF__VS_CORNER (-0.091)

#define SF__IMAGE_NHIST 3

struct sf_image_scan {
    sf_image_summary sum;
    size_t n;                 /* kept fragments */
    sf_image_fragment *frag;  /* [n], label order */
    uint32_t *labels;         /* [height][width] or NULL */
    size_t nlabels;
    double *hx[SF__IMAGE_NHIST], *hy[SF__IMAGE_NHIST]; /* non-empty bins of each histogram */
    size_t hn[SF__IMAGE_NHIST];
};

/* Histograms and exponents of a finished table (fills sum.tau... and the hx/hy). */
int sf__image_stats(sf_image_scan_t *sc, const sf_image_options *o);

#endif
