/*
 * The fragment analysis driver: options, threshold (fixed or Otsu), rows from an image
 * in memory or streamed from a PNM file, the labeller, and the per-fragment table.
 * Statistics and copy-out are in sf_image_stats.c.
 */
#include <stdlib.h>

#include "sf_image_scan_internal.h"

_Static_assert(sizeof(sf_image_options) == 72, "sf_image_options 0.1 layout is pinned");
_Static_assert(sizeof(sf_image_summary) == 136, "sf_image_summary 0.1 layout is pinned");
_Static_assert(sizeof(sf_image_fragment) == 96, "sf_image_fragment 0.1 layout is pinned");

static const sf_image_options DEFAULTS = {
    .struct_size = sizeof(sf_image_options),
    .threshold = SF_IMAGE_THRESHOLD_OTSU,
    .invert = 0,
    .connectivity = 8,
    .min_size = 5,
    .pixel_size = 1.0,
    .mass_bin_factor = 2.0,
    .shape_bin_factor = 1.1,
    .fit_mass_min = 0.0,
    .fit_mass_max = 0.0,
    .keep_labels = 0,
    .exclude_border = 0,
};

int sf_image_options_default(sf_image_options *opts, size_t struct_size)
{
    return sf__options_default(opts, struct_size, sizeof(sf_image_options),
                               sizeof(sf_image_options), &DEFAULTS, "sf_image_options");
}

static int validate(const sf_image_options *o)
{
    if (o->threshold < -1 || o->threshold > 65535)
        return sf__fail(NULL, SF_EINVAL, "threshold=%d, need -1 (Otsu) or 0..65535", o->threshold);
    if (o->invert > 1) return sf__fail(NULL, SF_EINVAL, "invert=%u, need 0 or 1", o->invert);
    if (o->connectivity != 4 && o->connectivity != 8)
        return sf__fail(NULL, SF_EINVAL, "connectivity=%u, need 4 or 8", o->connectivity);
    if (o->min_size < 1)
        return sf__fail(NULL, SF_EINVAL, "min_size=%llu, need >= 1",
                        (unsigned long long)o->min_size);
    if (!(o->pixel_size > 0) || !sf__finite(o->pixel_size))
        return sf__fail(NULL, SF_EINVAL, "pixel_size=%g, need finite > 0", o->pixel_size);
    if (!(o->mass_bin_factor > 1) || !(o->mass_bin_factor <= 100))
        return sf__fail(NULL, SF_EINVAL, "mass_bin_factor=%g, need 1 < f <= 100",
                        o->mass_bin_factor);
    if (!(o->shape_bin_factor > 1) || !(o->shape_bin_factor <= 100))
        return sf__fail(NULL, SF_EINVAL, "shape_bin_factor=%g, need 1 < f <= 100",
                        o->shape_bin_factor);
    if (!(o->fit_mass_min >= 0) || !sf__finite(o->fit_mass_min))
        return sf__fail(NULL, SF_EINVAL, "fit_mass_min=%g, need finite >= 0", o->fit_mass_min);
    if (!(o->fit_mass_max >= 0) || !sf__finite(o->fit_mass_max) ||
        (o->fit_mass_max > 0 && !(o->fit_mass_max > o->fit_mass_min)))
        return sf__fail(NULL, SF_EINVAL,
                        "fit_mass_max=%g, need 0 (no limit) or finite > fit_mass_min=%g",
                        o->fit_mass_max, o->fit_mass_min);
    if (o->keep_labels > 1)
        return sf__fail(NULL, SF_EINVAL, "keep_labels=%u, need 0 or 1", o->keep_labels);
    if (o->exclude_border > 1)
        return sf__fail(NULL, SF_EINVAL, "exclude_border=%u, need 0 or 1", o->exclude_border);
    return SF_OK;
}

/* Rows of samples from an image in memory or from a PNM stream. */
typedef struct row_src {
    const sf_image_t *img;
    sf__pnm *pnm;
    uint32_t width, height, maxval;
    uint8_t *buf8;
    uint16_t *buf16;
} row_src;

static int src_row(row_src *s, uint32_t y, const uint8_t **r8, const uint16_t **r16)
{
    *r8 = NULL;
    *r16 = NULL;
    if (s->img) {
        size_t off = (size_t)y * s->width;
        if (s->img->data8)
            *r8 = s->img->data8 + off;
        else
            *r16 = s->img->data16 + off;
        return SF_OK;
    }
    if (s->maxval <= 255) {
        *r8 = s->buf8;
        return sf__pnm_read_row8(s->pnm, s->buf8);
    }
    *r16 = s->buf16;
    return sf__pnm_read_row16(s->pnm, s->buf16);
}

/* Otsu's threshold: the level maximising the between-class variance, the middle of the
 * plateau of maxima (so that a two-level picture is cut half-way). -2 if the histogram
 * has a single level. */
static int32_t otsu(const uint64_t *hist, uint32_t maxval)
{
    double n = 0, sum = 0;
    for (uint32_t v = 0; v <= maxval; v++) {
        n += (double)hist[v];
        sum += (double)v * (double)hist[v];
    }
    double w0 = 0, s0 = 0, best = -1;
    int32_t first = -2, last = -2;
    for (uint32_t t = 0; t < maxval; t++) {
        w0 += (double)hist[t];
        s0 += (double)t * (double)hist[t];
        if (w0 == 0 || w0 == n) continue;
        double m0 = s0 / w0, m1 = (sum - s0) / (n - w0), d = m0 - m1;
        double between = w0 * (n - w0) * d * d;
        if (between > best) {
            best = between;
            first = last = (int32_t)t;
        } else if (between == best) {
            last = (int32_t)t;
        }
    }
    if (first < 0) return -2;
    return first + (last - first) / 2;
}

static int histogram_pass(row_src *s, uint64_t *hist)
{
    for (uint32_t y = 0; y < s->height; y++) {
        const uint8_t *r8;
        const uint16_t *r16;
        int rc = src_row(s, y, &r8, &r16);
        if (rc) return rc;
        if (r8)
            for (uint32_t x = 0; x < s->width; x++) hist[r8[x]]++;
        else
            for (uint32_t x = 0; x < s->width; x++) hist[r16[x]]++;
    }
    return s->pnm ? sf__pnm_rewind(s->pnm) : SF_OK;
}

static int cmp_first(const void *a, const void *b)
{
    const sf__frag_rec *x = a, *y = b;
    return x->first < y->first ? -1 : x->first > y->first;
}

static void fill_fragment(sf_image_fragment *f, const sf__frag_rec *r, uint32_t label, double ps)
{
    memset(f, 0, sizeof *f);
    f->struct_size = sizeof *f;
    f->label = label;
    f->pixels = r->n;
    double n = (double)r->n;
    f->mass = n * ps * ps;
    f->perimeter_edges = (double)(r->n_straight + r->n_diag) * ps;
    double per = SF__VS_STRAIGHT * (double)r->n_straight + SF__VS_DIAG * (double)r->n_diag +
                 SF__VS_CORNER * (double)r->n_corner;
    f->perimeter = per * ps;
#if defined(__SIZEOF_INT128__)
    double nn = n * n;
    double vx = (double)(r->n * r->sxx - (unsigned __int128)r->sx * r->sx) / nn;
    double vy = (double)(r->n * r->syy - (unsigned __int128)r->sy * r->sy) / nn;
#else
    long double mx = (long double)r->sx / n, my = (long double)r->sy / n;
    double vx = (double)(r->sxx / n - mx * mx), vy = (double)(r->syy / n - my * my);
#endif
    /* + 1/12 per axis: the second moment of a unit pixel about its centre */
    f->rg = sqrt(vx + vy + 1.0 / 6.0) * ps;
    f->shape = f->rg * f->perimeter / f->mass;
    f->cx = (double)r->sx / n * ps;
    f->cy = (double)r->sy / n * ps;
    f->xmin = r->xmin;
    f->xmax = r->xmax;
    f->ymin = r->ymin;
    f->ymax = r->ymax;
    f->touches_border = r->border;
}

void sf_image_scan_free(sf_image_scan_t *scan)
{
    if (!scan) return;
    free(scan->frag);
    free(scan->labels);
    for (int i = 0; i < SF__IMAGE_NHIST; i++) {
        free(scan->hx[i]);
        free(scan->hy[i]);
    }
    free(scan);
}

/* Turn the labeller's records into the sorted table and the label image. */
static int build_table(sf_image_scan_t *sc, sf__labeller *L, const sf_image_options *o)
{
    size_t nrec;
    sf__frag_rec *rec = sf__labeller_records(L, &nrec);
    if (nrec) qsort(rec, nrec, sizeof *rec, cmp_first); /* rec is NULL when there is none */
    size_t kept = 0;
    for (size_t i = 0; i < nrec; i++) kept += rec[i].n >= o->min_size;
    sc->frag = calloc(kept ? kept : 1, sizeof *sc->frag);
    uint32_t *gid_label = NULL;
    size_t ngid = sc->labels ? sf__labeller_ngid(L) : 0;
    if (sc->labels) gid_label = calloc(ngid ? ngid : 1, sizeof *gid_label);
    if (!sc->frag || (sc->labels && !gid_label)) {
        free(gid_label);
        return sf__fail(NULL, SF_ENOMEM, "fragment table of %zu", kept);
    }
    size_t k = 0;
    for (size_t i = 0; i < nrec; i++) {
        sc->sum.foreground_pixels += rec[i].n;
        if (rec[i].n < o->min_size) {
            sc->sum.dust++;
            continue;
        }
        fill_fragment(&sc->frag[k], &rec[i], (uint32_t)(k + 1), o->pixel_size);
        if (gid_label) gid_label[rec[i].gid] = (uint32_t)(k + 1);
        sc->sum.fragment_pixels += rec[i].n;
        sc->sum.border_fragments += rec[i].border;
        k++;
    }
    sc->n = kept;
    sc->sum.fragments = kept;
    if (gid_label) {
        /* each provisional global id -> the label of its root */
        for (size_t g = 1; g < ngid; g++) {
            uint32_t r = sf__labeller_gid_root(L, (uint32_t)g);
            gid_label[g] = gid_label[r];
        }
        size_t npx = (size_t)sc->sum.width * sc->sum.height;
        for (size_t i = 0; i < npx; i++) sc->labels[i] = gid_label[sc->labels[i]];
        free(gid_label);
    }
    return SF_OK;
}

static int scan_core(sf_image_scan_t **out, row_src *src, const sf_image_options *user)
{
    double t0 = sf__wall_seconds();
    sf_image_options o;
    int rc = sf__options_load(&o, user, sizeof o, sizeof o, &DEFAULTS, "sf_image_options");
    if (!rc) rc = validate(&o);
    if (rc) return rc;
    if (o.threshold > (int32_t)src->maxval)
        return sf__fail(NULL, SF_EINVAL, "threshold=%d, need -1 (Otsu) or 0..maxval=%u",
                        o.threshold, src->maxval);
    uint32_t W = src->width, H = src->height;
    sf_image_scan_t *sc = calloc(1, sizeof *sc);
    uint8_t *lut = malloc((size_t)src->maxval + 1), *fg = malloc(W);
    uint64_t *hist = NULL;
    sf__labeller *L = NULL;
    if (!sc || !lut || !fg) {
        rc = sf__fail(NULL, SF_ENOMEM, "scan buffers");
        goto done;
    }
    sc->sum.struct_size = sizeof sc->sum;
    sc->sum.width = W;
    sc->sum.height = H;
    sc->sum.maxval = src->maxval;
    sc->sum.connectivity = o.connectivity;
    int32_t t = o.threshold;
    if (t == SF_IMAGE_THRESHOLD_OTSU) {
        hist = calloc((size_t)src->maxval + 1, sizeof *hist);
        if (!hist) {
            rc = sf__fail(NULL, SF_ENOMEM, "histogram of %u levels", src->maxval + 1);
            goto done;
        }
        rc = histogram_pass(src, hist);
        if (rc) goto done;
        t = otsu(hist, src->maxval);
        /* a single grey level: nothing stands out, so nothing is foreground */
        if (t == -2) t = o.invert ? (int32_t)src->maxval : -1;
    }
    sc->sum.threshold = t;
    for (uint32_t v = 0; v <= src->maxval; v++)
        lut[v] = (uint8_t)(o.invert ? (int32_t)v > t : (int32_t)v <= t);
    if (o.keep_labels) {
        sc->labels = malloc((size_t)W * H * sizeof *sc->labels);
        if (!sc->labels) {
            rc = sf__fail(NULL, SF_ENOMEM, "label image of %u x %u", W, H);
            goto done;
        }
        sc->nlabels = (size_t)W * H;
    }
    rc = sf__labeller_create(&L, W, H, (int)o.connectivity, sc->labels);
    for (uint32_t y = 0; !rc && y < H; y++) {
        const uint8_t *r8;
        const uint16_t *r16;
        rc = src_row(src, y, &r8, &r16);
        if (rc) break;
        if (r8)
            for (uint32_t x = 0; x < W; x++) fg[x] = lut[r8[x]];
        else
            for (uint32_t x = 0; x < W; x++) fg[x] = lut[r16[x]];
        rc = sf__labeller_row(L, fg);
    }
    if (!rc) rc = sf__labeller_finish(L);
    if (!rc) rc = build_table(sc, L, &o);
    if (!rc) rc = sf__image_stats(sc, &o);
    if (!rc) {
        sc->sum.wall_s = sf__wall_seconds() - t0;
        *out = sc;
        sc = NULL;
    }
done:
    sf__labeller_free(L);
    sf_image_scan_free(sc);
    free(lut);
    free(fg);
    free(hist);
    return rc;
}

int sf_image_scan(sf_image_scan_t **out, const sf_image_t *img, const sf_image_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_image_scan: out is NULL");
    *out = NULL;
    if (!img) return sf__fail(NULL, SF_EINVAL, "sf_image_scan: image is NULL");
    row_src s = {img, NULL, img->width, img->height, img->maxval, NULL, NULL};
    return scan_core(out, &s, opts);
}

int sf_image_scan_file(sf_image_scan_t **out, const char *path, const sf_image_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_file: out is NULL");
    *out = NULL;
    if (!path) return sf__fail(NULL, SF_EINVAL, "sf_image_scan_file: path is NULL");
    FILE *f;
    int kind, rc = sf__image_open_file(path, &f, &kind);
    if (rc) return rc;
    if (kind == 2) { /* PNG: decoded into memory first */
        sf_image_t *img = NULL;
        rc = sf__png_load_file(&img, f);
        fclose(f);
        if (!rc) rc = sf_image_scan(out, img, opts);
        sf_image_free(img);
        return rc;
    }
    sf__bytes in;
    sf__pnm p;
    memset(&p, 0, sizeof p);
    rc = sf__bytes_file(&in, f, 1 << 18);
    if (!rc) rc = sf__pnm_open(&p, &in);
    row_src s = {NULL, &p, p.width, p.height, p.maxval, NULL, NULL};
    if (!rc) {
        if (p.maxval <= 255)
            s.buf8 = malloc(p.width);
        else
            s.buf16 = malloc((size_t)p.width * sizeof *s.buf16);
        if (!s.buf8 && !s.buf16) rc = sf__fail(NULL, SF_ENOMEM, "row of %u samples", p.width);
    }
    if (!rc) rc = scan_core(out, &s, opts);
    free(s.buf8);
    free(s.buf16);
    sf__pnm_close(&p);
    sf__bytes_close(&in);
    fclose(f);
    return rc;
}
