/*
 * Streaming connected-component labelling with per-fragment measurements.
 *
 * Rows arrive one at a time as 0/1 foreground flags. We keep two rows of flags and two
 * rows of labels (padded by one background pixel on each side), label the foreground
 * runs of the new row against the previous row with union-find over provisional labels,
 * and accumulate per-label moments. At the end of every row the labels are compacted:
 * roots that still have pixels in the row get ids 1..k (k <= (width+1)/2), and roots
 * without pixels in it are finished and moved to the output list. Provisional ids of a
 * row are therefore at most k_prev + runs <= width + 1, so all per-row arrays have a
 * fixed size and memory stays near two rows of labels plus the finished records.
 *
 * Contour counts come from the 2x2 windows between consecutive rows (marching
 * squares): a window with 1 or 3 foreground pixels holds a diagonal piece, two
 * adjacent foreground pixels a straight piece, the two diagonal configurations two
 * diagonal pieces. Each piece spans one boundary pixel edge, so raw edges = straight +
 * diagonal. A "corner" is a boundary pixel edge whose two windows hold pieces of
 * different kinds (straight vs diagonal): along a row we compare neighbouring windows,
 * across rows the window above (kept in wt_prev). Under 8-connectivity every
 * foreground pixel of a window belongs to one component, so a window's pieces are
 * credited to any of them; under 4-connectivity the diagonal configurations are split.
 */
#include <stdlib.h>

#include "sf_image_internal.h"

enum { WT_NONE = 0, WT_STRAIGHT = 1, WT_DIAG = 2 };

struct sf__labeller {
    uint32_t width, height, y;
    int conn, finished;
    uint8_t *bprev, *bcur;   /* [width + 2], pixel x at index x + 1 */
    uint32_t *lprev, *lcur;  /* [width + 2] labels, same padding */
    uint8_t *wt_prev, *wt_cur; /* [width + 1] window kinds, window x spans columns x-1, x */
    sf__frag_rec *rec, *rec_next; /* [cap] provisional records, index 0 unused */
    uint32_t *parent, *map;  /* [cap] */
    size_t nrec, cap;
    sf__frag_rec *done;      /* finished fragments */
    size_t ndone, capdone;
    uint32_t *galias;        /* global id -> parent global id (label image only) */
    size_t ngid, capgid;
    uint32_t *gid_image;     /* [height][width] or NULL */
};

static uint32_t find(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

int sf__labeller_create(sf__labeller **out, uint32_t width, uint32_t height, int conn,
                        uint32_t *gid_image)
{
    *out = NULL;
    sf__labeller *L = calloc(1, sizeof *L);
    if (!L) return sf__fail(NULL, SF_ENOMEM, "labeller");
    L->width = width;
    L->height = height;
    L->conn = conn;
    L->gid_image = gid_image;
    size_t w2 = (size_t)width + 2;
    L->cap = (size_t)width + 3;
    L->bprev = calloc(w2, 1);
    L->bcur = calloc(w2, 1);
    L->lprev = calloc(w2, sizeof *L->lprev);
    L->lcur = calloc(w2, sizeof *L->lcur);
    L->wt_prev = calloc(w2, 1);
    L->wt_cur = calloc(w2, 1);
    L->rec = calloc(L->cap, sizeof *L->rec);
    L->rec_next = calloc(L->cap, sizeof *L->rec_next);
    L->parent = calloc(L->cap, sizeof *L->parent);
    L->map = calloc(L->cap, sizeof *L->map);
    if (!L->bprev || !L->bcur || !L->lprev || !L->lcur || !L->wt_prev || !L->wt_cur || !L->rec ||
        !L->rec_next || !L->parent || !L->map) {
        sf__labeller_free(L);
        return sf__fail(NULL, SF_ENOMEM, "labeller rows for width %u", width);
    }
    if (gid_image) {
        L->capgid = 1024;
        L->galias = malloc(L->capgid * sizeof *L->galias);
        if (!L->galias) {
            sf__labeller_free(L);
            return sf__fail(NULL, SF_ENOMEM, "labeller id table");
        }
        L->galias[0] = 0;
        L->ngid = 1;
    }
    *out = L;
    return SF_OK;
}

void sf__labeller_free(sf__labeller *L)
{
    if (!L) return;
    free(L->bprev);
    free(L->bcur);
    free(L->lprev);
    free(L->lcur);
    free(L->wt_prev);
    free(L->wt_cur);
    free(L->rec);
    free(L->rec_next);
    free(L->parent);
    free(L->map);
    free(L->done);
    free(L->galias);
    free(L);
}

static void merge_rec(sf__frag_rec *dst, const sf__frag_rec *src)
{
    /* every record holds at least one run, so both boxes are valid */
    if (src->first < dst->first) dst->first = src->first;
    if (src->xmin < dst->xmin) dst->xmin = src->xmin;
    if (src->xmax > dst->xmax) dst->xmax = src->xmax;
    if (src->ymin < dst->ymin) dst->ymin = src->ymin;
    if (src->ymax > dst->ymax) dst->ymax = src->ymax;
    dst->n += src->n;
    dst->sx += src->sx;
    dst->sy += src->sy;
    dst->sxx += src->sxx;
    dst->syy += src->syy;
    dst->n_straight += src->n_straight;
    dst->n_diag += src->n_diag;
    dst->n_corner += src->n_corner;
    dst->border |= src->border;
}

static int new_label(sf__labeller *L, uint32_t *id)
{
    uint32_t l = (uint32_t)++L->nrec; /* nrec < cap by construction (see top comment) */
    L->parent[l] = l;
    memset(&L->rec[l], 0, sizeof L->rec[l]);
    if (L->galias) {
        if (L->ngid == L->capgid) {
            if (L->capgid > (size_t)UINT32_MAX / 2)
                return sf__fail(NULL, SF_ERANGE, "label image: more than 2^31 provisional ids");
            uint32_t *g = realloc(L->galias, 2 * L->capgid * sizeof *g);
            if (!g) return sf__fail(NULL, SF_ENOMEM, "label id table of %zu", 2 * L->capgid);
            L->galias = g;
            L->capgid *= 2;
        }
        L->galias[L->ngid] = (uint32_t)L->ngid;
        L->rec[l].gid = (uint32_t)L->ngid++;
    }
    *id = l;
    return SF_OK;
}

static uint32_t unite(sf__labeller *L, uint32_t a, uint32_t b)
{
    uint32_t ra = find(L->parent, a), rb = find(L->parent, b);
    if (ra == rb) return ra;
    if (rb < ra) {
        uint32_t t = ra;
        ra = rb;
        rb = t;
    }
    L->parent[rb] = ra;
    if (L->galias) L->galias[L->rec[rb].gid] = L->rec[ra].gid;
    return ra;
}

/* Accumulate the run [a, b) of row y into record r. */
static void add_run(sf__labeller *L, sf__frag_rec *r, uint32_t a, uint32_t b, uint32_t y)
{
    uint64_t len = (uint64_t)b - a;
    uint64_t sx = ((uint64_t)a + b - 1) * len / 2; /* exact: one factor is even */
    /* sum of x^2 for x in [a, b): S2(b-1) - S2(a-1), S2(n) = n(n+1)(2n+1)/6 */
    uint64_t hb = (uint64_t)b - 1, s2b = hb * (hb + 1) * (2 * hb + 1) / 6;
    uint64_t s2a = a ? ((uint64_t)a - 1) * a * (2 * (uint64_t)a - 1) / 6 : 0;
    uint64_t raster = (uint64_t)y * L->width + a;
    if (r->n == 0) {
        r->first = raster;
        r->xmin = a;
        r->xmax = b - 1;
        r->ymin = r->ymax = y;
    } else {
        if (raster < r->first) r->first = raster;
        if (a < r->xmin) r->xmin = a;
        if (b - 1 > r->xmax) r->xmax = b - 1;
        if (y < r->ymin) r->ymin = y;
        if (y > r->ymax) r->ymax = y;
    }
    r->n += len;
    r->sx += sx;
    r->sxx += s2b - s2a;
    r->sy += (uint64_t)y * len;
    r->syy += (uint64_t)y * y * len;
    if (a == 0 || b == L->width || y == 0 || y + 1 == L->height) r->border = 1;
}

static const uint64_t ONES = 0x0101010101010101ULL;

static inline uint64_t load8(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}

/* Label the runs of the current row (bcur) against the previous row's labels. */
static int label_runs(sf__labeller *L, uint32_t y)
{
    const uint8_t *b = L->bcur;
    uint32_t *lc = L->lcur;
    const uint32_t *lp = L->lprev;
    uint32_t W = L->width, x = 0;
    int c8 = L->conn == 8;
    while (x < W) {
        /* skip background, 8 pixels at a time */
        while (x + 8 <= W && load8(b + x + 1) == 0) {
            memset(lc + x + 1, 0, 8 * sizeof *lc);
            x += 8;
        }
        while (x < W && !b[x + 1]) lc[++x] = 0;
        if (x >= W) break;
        uint32_t a = x;
        while (x + 8 <= W && load8(b + x + 1) == ONES) x += 8;
        while (x < W && b[x + 1]) x++;
        /* run [a, x); neighbours above: padded [a+1-c8, x+c8] */
        uint32_t lab = 0, last = 0;
        for (uint32_t i = a + 1 - (uint32_t)c8; i <= x + (uint32_t)c8; i++) {
            uint32_t l = lp[i];
            if (!l || l == last) continue;
            last = l;
            lab = lab ? unite(L, lab, l) : find(L->parent, l);
        }
        if (!lab) {
            int rc = new_label(L, &lab);
            if (rc) return rc;
        }
        for (uint32_t i = a + 1; i <= x; i++) lc[i] = lab;
        add_run(L, &L->rec[lab], a, x, y);
    }
    lc[W + 1] = 0;
    return SF_OK;
}

/* Window kinds by 4-bit code: bit0 top-left, bit1 top-right, bit2 bottom-left,
 * bit3 bottom-right. 6 and 9 are the diagonal configurations (two pieces). */
static const uint8_t KIND[16] = {WT_NONE, WT_DIAG,     WT_DIAG,     WT_STRAIGHT,
                                 WT_DIAG, WT_STRAIGHT, WT_DIAG,     WT_DIAG,
                                 WT_DIAG, WT_DIAG,     WT_STRAIGHT, WT_DIAG,
                                 WT_STRAIGHT, WT_DIAG, WT_DIAG,     WT_NONE};

static inline uint32_t fg_label(const uint8_t *bp, const uint32_t *lp, const uint32_t *lc,
                                uint32_t i)
{
    return bp[i] ? lp[i] : lc[i];
}

/* Contour pieces of the windows between the previous row and the current one. */
static void count_windows(sf__labeller *L)
{
    const uint8_t *bp = L->bprev, *bc = L->bcur;
    const uint32_t *lp = L->lprev, *lc = L->lcur;
    uint8_t *wt = L->wt_cur;
    const uint8_t *wtp = L->wt_prev;
    sf__frag_rec *rec = L->rec;
    uint32_t W = L->width;
    int c8 = L->conn == 8;
    uint32_t x = 0;
    while (x <= W) {
        /* uniform stretches (all background or all foreground in both rows) hold nothing */
        if (x + 9 <= W + 2) {
            uint64_t p0 = load8(bp + x), p1 = load8(bp + x + 1);
            uint64_t q0 = load8(bc + x), q1 = load8(bc + x + 1);
            if ((p0 | p1 | q0 | q1) == 0 || (p0 & p1 & q0 & q1) == ONES) {
                memset(wt + x, WT_NONE, 8);
                x += 8;
                continue;
            }
        }
        unsigned code = (unsigned)bp[x] | (unsigned)bp[x + 1] << 1 | (unsigned)bc[x] << 2 |
                        (unsigned)bc[x + 1] << 3;
        uint8_t k = KIND[code];
        wt[x] = k;
        if (k != WT_NONE) {
            if (code == 6 || code == 9) {
                if (c8) {
                    uint32_t l = code == 9 ? lp[x] : lp[x + 1];
                    rec[l].n_diag += 2;
                } else {
                    rec[code == 9 ? lp[x] : lp[x + 1]].n_diag++;
                    rec[code == 9 ? lc[x + 1] : lc[x]].n_diag++;
                }
            } else {
                uint32_t l = bp[x] ? lp[x] : bp[x + 1] ? lp[x + 1] : bc[x] ? lc[x] : lc[x + 1];
                if (k == WT_STRAIGHT)
                    rec[l].n_straight++;
                else
                    rec[l].n_diag++;
            }
            /* corner on the edge shared with the previous window (column x-1 = index x) */
            if (x > 0 && bp[x] != bc[x] && wt[x - 1] != k)
                rec[fg_label(bp, lp, lc, x)].n_corner++;
            /* corner on the vertical edge shared with the window above (row y-1) */
            if (bp[x] != bp[x + 1] && wtp[x] != k) rec[bp[x] ? lp[x] : lp[x + 1]].n_corner++;
        }
        x++;
    }
}

/* Finish the row: merge records into their roots, give the roots present in the row
 * ids 1..k, and move the others to the finished list. */
static int compact(sf__labeller *L, uint32_t y, int real_row)
{
    uint32_t *parent = L->parent, *map = L->map;
    size_t n = L->nrec;
    for (uint32_t p = 1; p <= n; p++) {
        uint32_t r = find(parent, p);
        if (r != p) merge_rec(&L->rec[r], &L->rec[p]);
        map[p] = 0;
    }
    uint32_t k = 0, W = L->width;
    uint32_t *lc = L->lcur;
    uint32_t last = 0, last_id = 0;
    for (uint32_t i = 1; i <= W; i++) {
        uint32_t l = lc[i];
        if (!l) continue;
        if (l != last) {
            last = l;
            uint32_t r = find(parent, l);
            if (!map[r]) {
                map[r] = ++k;
                L->rec_next[k] = L->rec[r];
            }
            last_id = map[r];
        }
        lc[i] = last_id;
    }
    for (uint32_t p = 1; p <= n; p++) {
        if (parent[p] != p || map[p]) continue;
        if (L->ndone == L->capdone) {
            size_t nc = L->capdone ? 2 * L->capdone : 256;
            sf__frag_rec *d = realloc(L->done, nc * sizeof *d);
            if (!d) return sf__fail(NULL, SF_ENOMEM, "%zu fragment records", nc);
            L->done = d;
            L->capdone = nc;
        }
        L->done[L->ndone++] = L->rec[p];
    }
    sf__frag_rec *t = L->rec;
    L->rec = L->rec_next;
    L->rec_next = t;
    L->nrec = k;
    for (uint32_t i = 1; i <= k; i++) parent[i] = i;
    if (real_row && L->gid_image) {
        uint32_t *g = L->gid_image + (size_t)y * W;
        for (uint32_t i = 1; i <= W; i++) g[i - 1] = lc[i] ? L->rec[lc[i]].gid : 0;
    }
    return SF_OK;
}

static int process_row(sf__labeller *L, int real_row)
{
    uint32_t y = L->y;
    int rc = label_runs(L, y);
    if (rc) return rc;
    count_windows(L);
    rc = compact(L, y, real_row);
    if (rc) return rc;
    uint8_t *tb = L->bprev;
    L->bprev = L->bcur;
    L->bcur = tb;
    uint32_t *tl = L->lprev;
    L->lprev = L->lcur;
    L->lcur = tl;
    uint8_t *tw = L->wt_prev;
    L->wt_prev = L->wt_cur;
    L->wt_cur = tw;
    L->y++;
    return SF_OK;
}

int sf__labeller_row(sf__labeller *L, const uint8_t *fg)
{
    if (L->finished || L->y >= L->height)
        return sf__fail(NULL, SF_EINTERNAL, "labeller: row %u of %u", L->y, L->height);
    memcpy(L->bcur + 1, fg, L->width);
    L->bcur[0] = L->bcur[L->width + 1] = 0;
    return process_row(L, 1);
}

int sf__labeller_finish(sf__labeller *L)
{
    if (L->finished) return SF_OK;
    if (L->y != L->height)
        return sf__fail(NULL, SF_EINTERNAL, "labeller: finished after %u of %u rows", L->y,
                        L->height);
    /* a virtual background row closes the bottom windows and every open fragment */
    memset(L->bcur, 0, (size_t)L->width + 2);
    L->y = L->height;
    int rc = process_row(L, 0);
    L->finished = 1;
    return rc;
}

sf__frag_rec *sf__labeller_records(sf__labeller *L, size_t *n_out)
{
    *n_out = L->ndone;
    return L->done;
}

uint32_t sf__labeller_gid_root(sf__labeller *L, uint32_t gid)
{
    uint32_t *g = L->galias;
    while (g[gid] != gid) {
        g[gid] = g[g[gid]];
        gid = g[gid];
    }
    return gid;
}

size_t sf__labeller_ngid(const sf__labeller *L) { return L->ngid; }
