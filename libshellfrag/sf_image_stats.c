/*
 * Statistics of a scan through the shared log-binned histograms and line fits (the
 * same code the simulations use), and the copy-out, CSV and label-image writers.
 */
#include <stdlib.h>

#include "sf_image_scan_internal.h"

enum { FAIL_TAU = 1, FAIL_ALPHA = 2, FAIL_BETA = 4 };

static int in_stats(const sf_image_fragment *f, const sf_image_options *o)
{
    return !(o->exclude_border && f->touches_border);
}

/* Keep the non-empty bins of a histogram for copy-out: x = centre, y = density. */
static int keep_density(sf_image_scan_t *sc, int which, const sf__loghist *h)
{
    size_t n = 0;
    for (uint32_t k = 0; k < h->nbins; k++) n += h->count[k] > 0;
    sc->hx[which] = malloc((n ? n : 1) * sizeof(double));
    sc->hy[which] = malloc((n ? n : 1) * sizeof(double));
    if (!sc->hx[which] || !sc->hy[which]) return sf__fail(NULL, SF_ENOMEM, "histogram copy");
    n = 0;
    for (uint32_t k = 0; k < h->nbins; k++) {
        if (!(h->count[k] > 0)) continue;
        sc->hx[which][n] = sf__loghist_center(h, k);
        sc->hy[which][n] = h->count[k] / sf__loghist_width(h, k);
        n++;
    }
    sc->hn[which] = n;
    return SF_OK;
}

/* Bins sf__loghist_fit_powerlaw would use; checked first so that an impossible fit is
 * reported in the summary instead of as a failure message. */
static size_t usable_bins(const sf__loghist *h, double xmin, double xmax)
{
    size_t n = 0;
    for (uint32_t k = 0; k < h->nbins; k++) {
        double c = sf__loghist_center(h, k);
        n += c >= xmin && c <= xmax && h->count[k] > 0;
    }
    return n;
}

/* Histogram over [min, max] of the selected values; the upper edge is nudged so the
 * largest value falls inside. */
static int hist_of(sf__loghist *h, const double *v, size_t n, double factor)
{
    double lo = v[0], hi = v[0];
    for (size_t i = 1; i < n; i++) {
        if (v[i] < lo) lo = v[i];
        if (v[i] > hi) hi = v[i];
    }
    int rc = sf__loghist_init(h, lo, hi * (1 + 1e-9) + 1e-300, factor);
    if (rc) return rc;
    for (size_t i = 0; i < n; i++) sf__loghist_add(h, v[i], 1.0);
    return SF_OK;
}

static int fit_tau(sf_image_scan_t *sc, const double *m, size_t n, const sf_image_options *o)
{
    sf__loghist h;
    int rc = hist_of(&h, m, n, o->mass_bin_factor);
    if (rc) return rc;
    rc = keep_density(sc, SF_IMAGE_HIST_MASS, &h);
    double xmax = o->fit_mass_max > 0 ? o->fit_mass_max : INFINITY;
    if (!rc && usable_bins(&h, o->fit_mass_min, xmax) >= 3)
        rc = sf__loghist_fit_powerlaw(&h, o->fit_mass_min, xmax, &sc->sum.tau, &sc->sum.tau_err,
                                      NULL);
    else
        sc->sum.fit_failed |= FAIL_TAU;
    sf__loghist_free(&h);
    return rc;
}

static int fit_alpha(sf_image_scan_t *sc, const double *m, const double *rg, size_t n,
                     const sf_image_options *o)
{
    sf__loghist hc, hm, hr;
    memset(&hm, 0, sizeof hm);
    memset(&hr, 0, sizeof hr);
    int rc = hist_of(&hc, rg, n, o->mass_bin_factor);
    if (!rc) rc = sf__loghist_init(&hm, hc.lo, hc.hi, hc.base);
    if (!rc) rc = sf__loghist_init(&hr, hc.lo, hc.hi, hc.base);
    double *x = NULL, *y = NULL, *w = NULL;
    if (!rc) {
        for (size_t i = 0; i < n; i++) {
            sf__loghist_add(&hm, rg[i], m[i]);
            sf__loghist_add(&hr, rg[i], rg[i]);
        }
        x = malloc(hc.nbins * sizeof *x);
        y = malloc(hc.nbins * sizeof *y);
        w = malloc(hc.nbins * sizeof *w);
        if (!x || !y || !w) rc = sf__fail(NULL, SF_ENOMEM, "<m>(R_g) bins");
    }
    if (!rc) {
        size_t k = 0;
        for (uint32_t b = 0; b < hc.nbins; b++) {
            if (!(hc.count[b] > 0)) continue;
            x[k] = hr.count[b] / hc.count[b]; /* mean R_g of the bin */
            y[k] = hm.count[b] / hc.count[b]; /* <m> of the bin */
            w[k] = hc.count[b];
            k++;
        }
        sc->hx[SF_IMAGE_HIST_MEAN_MASS] = malloc((k ? k : 1) * sizeof(double));
        sc->hy[SF_IMAGE_HIST_MEAN_MASS] = malloc((k ? k : 1) * sizeof(double));
        if (!sc->hx[SF_IMAGE_HIST_MEAN_MASS] || !sc->hy[SF_IMAGE_HIST_MEAN_MASS]) {
            rc = sf__fail(NULL, SF_ENOMEM, "histogram copy");
        } else {
            memcpy(sc->hx[SF_IMAGE_HIST_MEAN_MASS], x, k * sizeof *x);
            memcpy(sc->hy[SF_IMAGE_HIST_MEAN_MASS], y, k * sizeof *y);
            sc->hn[SF_IMAGE_HIST_MEAN_MASS] = k;
            for (size_t i = 0; i < k; i++) {
                x[i] = log(x[i]);
                y[i] = log(y[i]);
            }
            if (k >= 3)
                rc = sf__linfit(x, y, w, k, NULL, &sc->sum.alpha, &sc->sum.alpha_err, NULL);
            else
                sc->sum.fit_failed |= FAIL_ALPHA;
        }
    }
    free(x);
    free(y);
    free(w);
    sf__loghist_free(&hc);
    sf__loghist_free(&hm);
    sf__loghist_free(&hr);
    return rc;
}

static int fit_beta(sf_image_scan_t *sc, const double *s, size_t n, const sf_image_options *o)
{
    sf__loghist h;
    int rc = hist_of(&h, s, n, o->shape_bin_factor);
    if (rc) return rc;
    rc = keep_density(sc, SF_IMAGE_HIST_SHAPE, &h);
    uint32_t peak = 0;
    double best = -1;
    for (uint32_t k = 0; k < h.nbins; k++) {
        double d = h.count[k] / sf__loghist_width(&h, k);
        if (d > best) {
            best = d;
            peak = k;
        }
    }
    /* the tail starts at the bin after the peak */
    double xmin = sf__loghist_edge(&h, peak + 1);
    if (!rc && usable_bins(&h, xmin, INFINITY) >= 3)
        rc = sf__loghist_fit_powerlaw(&h, xmin, INFINITY, &sc->sum.beta, &sc->sum.beta_err, NULL);
    else
        sc->sum.fit_failed |= FAIL_BETA;
    sf__loghist_free(&h);
    return rc;
}

int sf__image_stats(sf_image_scan_t *sc, const sf_image_options *o)
{
    sf_image_summary *s = &sc->sum;
    s->mass_fraction =
        s->foreground_pixels ? (double)s->fragment_pixels / (double)s->foreground_pixels : NAN;
    s->tau = s->tau_err = s->alpha = s->alpha_err = s->beta = s->beta_err = NAN;
    size_t n = 0;
    for (size_t i = 0; i < sc->n; i++) n += in_stats(&sc->frag[i], o);
    if (n == 0) {
        s->fit_failed = FAIL_TAU | FAIL_ALPHA | FAIL_BETA;
        for (int i = 0; i < SF__IMAGE_NHIST; i++) {
            sc->hx[i] = malloc(sizeof(double));
            sc->hy[i] = malloc(sizeof(double));
            if (!sc->hx[i] || !sc->hy[i]) return sf__fail(NULL, SF_ENOMEM, "histogram copy");
        }
        return SF_OK;
    }
    double *buf = malloc(3 * n * sizeof *buf);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "statistics of %zu fragments", n);
    double *m = buf, *rg = buf + n, *sh = buf + 2 * n;
    size_t k = 0;
    for (size_t i = 0; i < sc->n; i++) {
        if (!in_stats(&sc->frag[i], o)) continue;
        m[k] = sc->frag[i].mass;
        rg[k] = sc->frag[i].rg;
        sh[k] = sc->frag[i].shape;
        k++;
    }
    int rc = fit_tau(sc, m, n, o);
    if (!rc) rc = fit_alpha(sc, m, rg, n, o);
    if (!rc) rc = fit_beta(sc, sh, n, o);
    free(buf);
    return rc;
}

/* ---- copy-out ------------------------------------------------------------------- */

int sf_image_scan_get_summary(const sf_image_scan_t *scan, sf_image_summary *out)
{
    if (!scan || !out) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_get_summary: NULL argument");
    uint32_t size = out->struct_size;
    if (size != sizeof(sf_image_summary))
        return sf__fail(NULL, SF_EVERSION, "sf_image_summary struct_size=%u unsupported, need %zu",
                        size, sizeof(sf_image_summary));
    *out = scan->sum;
    return SF_OK;
}

int sf_image_scan_copy_fragments(const sf_image_scan_t *scan, void *buf, size_t cap,
                                 size_t elem_size, size_t *n_out)
{
    if (!scan || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_image_scan_copy_fragments: NULL argument");
    *n_out = scan->n;
    if (elem_size != sizeof(sf_image_fragment))
        return sf__fail(NULL, SF_EVERSION, "sf_image_fragment elem_size=%zu unsupported, need %zu",
                        elem_size, sizeof(sf_image_fragment));
    if (cap < scan->n)
        return sf__fail(NULL, SF_ERANGE, "fragment buffer of %zu records, need %zu", cap, scan->n);
    if (scan->n && !buf) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_copy_fragments: buf is NULL");
    if (scan->n) memcpy(buf, scan->frag, scan->n * sizeof *scan->frag);
    return SF_OK;
}

int sf_image_scan_copy_column(const sf_image_scan_t *scan, int32_t column, double *buf,
                              size_t cap, size_t *n_out)
{
    if (!scan || !n_out) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_copy_column: NULL argument");
    *n_out = scan->n;
    if (column < SF_IMAGE_COL_MASS || column > SF_IMAGE_COL_CY)
        return sf__fail(NULL, SF_EINVAL, "column=%d, need 0..%d", column, SF_IMAGE_COL_CY);
    if (cap < scan->n)
        return sf__fail(NULL, SF_ERANGE, "column buffer of %zu values, need %zu", cap, scan->n);
    if (scan->n && !buf) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_copy_column: buf is NULL");
    for (size_t i = 0; i < scan->n; i++) {
        const sf_image_fragment *f = &scan->frag[i];
        double v = 0;
        switch (column) {
        case SF_IMAGE_COL_MASS: v = f->mass; break;
        case SF_IMAGE_COL_PERIMETER: v = f->perimeter; break;
        case SF_IMAGE_COL_PERIMETER_EDGES: v = f->perimeter_edges; break;
        case SF_IMAGE_COL_RG: v = f->rg; break;
        case SF_IMAGE_COL_SHAPE: v = f->shape; break;
        case SF_IMAGE_COL_CX: v = f->cx; break;
        default: v = f->cy; break;
        }
        buf[i] = v;
    }
    return SF_OK;
}

int sf_image_scan_copy_histogram(const sf_image_scan_t *scan, int32_t which, double *x, double *y,
                                 size_t cap, size_t *n_out)
{
    if (!scan || !n_out)
        return sf__fail(NULL, SF_EINVAL, "sf_image_scan_copy_histogram: NULL argument");
    if (which < 0 || which >= SF__IMAGE_NHIST) {
        *n_out = 0;
        return sf__fail(NULL, SF_EINVAL, "histogram=%d, need 0..%d", which, SF__IMAGE_NHIST - 1);
    }
    size_t n = scan->hn[which];
    *n_out = n;
    if (cap < n) return sf__fail(NULL, SF_ERANGE, "histogram buffer of %zu, need %zu", cap, n);
    if (n && (!x || !y)) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_copy_histogram: x or y is NULL");
    if (n) {
        memcpy(x, scan->hx[which], n * sizeof *x);
        memcpy(y, scan->hy[which], n * sizeof *y);
    }
    return SF_OK;
}

const uint32_t *sf_image_scan_labels(const sf_image_scan_t *scan, size_t *n_out)
{
    if (n_out) *n_out = scan && scan->labels ? scan->nlabels : 0;
    return scan ? scan->labels : NULL;
}

/* ---- files ---------------------------------------------------------------------- */

static int scan_csv_body(FILE *f, const void *ctx)
{
    const sf_image_scan_t *scan = ctx;
    fprintf(f, "label,pixels,mass,perimeter_edges,perimeter,rg,shape,cx,cy,xmin,ymin,xmax,ymax,"
               "touches_border\n");
    for (size_t i = 0; i < scan->n && !ferror(f); i++) {
        const sf_image_fragment *g = &scan->frag[i];
        fprintf(f, "%u,%llu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%u,%u,%u,%u,%u\n",
                g->label, (unsigned long long)g->pixels, g->mass, g->perimeter_edges,
                g->perimeter, g->rg, g->shape, g->cx, g->cy, g->xmin, g->ymin, g->xmax, g->ymax,
                g->touches_border);
    }
    return SF_OK; /* a failed write shows in ferror(f) */
}

int sf_image_scan_write_csv(const sf_image_scan_t *scan, const char *path)
{
    if (!scan || !path) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_write_csv: NULL argument");
    return sf__atomic_write(path, scan_csv_body, scan, NULL, "sf_image_scan_write_csv");
}

static void label_row(void *ctx, uint32_t y, uint8_t *row)
{
    const sf_image_scan_t *sc = ctx;
    uint32_t w = sc->sum.width;
    const uint32_t *l = sc->labels + (size_t)y * w;
    for (uint32_t x = 0; x < w; x++) {
        uint8_t *p = row + 3 * (size_t)x;
        if (!l[x]) {
            p[0] = p[1] = p[2] = 255;
            continue;
        }
        /* a colour per label, kept away from white so that fragments stand out */
        uint64_t h = sf__mix64(l[x]);
        p[0] = (uint8_t)(20 + (h & 0xff) * 200 / 255);
        p[1] = (uint8_t)(20 + ((h >> 8) & 0xff) * 200 / 255);
        p[2] = (uint8_t)(20 + ((h >> 16) & 0xff) * 200 / 255);
    }
}

int sf_image_scan_write_labels_png(const sf_image_scan_t *scan, const char *path)
{
    if (!scan || !path)
        return sf__fail(NULL, SF_EINVAL, "sf_image_scan_write_labels_png: NULL argument");
    if (!scan->labels)
        return sf__fail(NULL, SF_ESTATE, "no label image: scan again with keep_labels=1");
    return sf__png_write(path, scan->sum.width, scan->sum.height, 3, 8, label_row,
                         (void *)(uintptr_t)scan);
}
