/*
 * Private helpers shared across the library's source files. Never installed.
 * Names shared across files are sf__name (hidden by -fvisibility=hidden and by the
 * version script); everything else is static.
 */
#ifndef SHELLFRAG_SF_INTERNAL_H
#define SHELLFRAG_SF_INTERNAL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "shellfrag/sf_common.h"

/* Size of the per-handle and thread-local message buffers. */
#define SF__ERRMSG_LEN 512

#if defined(__GNUC__)
#define SF__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define SF__PRINTF(a, b)
#endif

/*
 * Record a failure: format the one-line message into the thread-local slot and, when
 * handle_buf is not NULL, into the handle's own buffer (SF__ERRMSG_LEN bytes). Returns
 * code so that callers can write `return sf__fail(...)`.
 */
int sf__fail(char *handle_buf, int code, const char *fmt, ...) SF__PRINTF(3, 4);
int sf__vfail(char *handle_buf, int code, const char *fmt, va_list ap);

/*
 * Options structs sized by struct_size (STYLE.md C7).
 * sf__options_default: check size against [v1_size, cur_size], copy size bytes of the
 *   library's defaults into dst and set dst's struct_size.
 * sf__options_load: start from the library defaults (full current layout) in out, then
 *   copy the caller's struct_size bytes over them. user may be NULL (defaults).
 * Both return SF_OK, SF_EINVAL or SF_EVERSION with a message naming `what`.
 */
int sf__options_default(void *dst, size_t size, size_t v1_size, size_t cur_size,
                        const void *defaults, const char *what);
int sf__options_load(void *out, const void *user, size_t v1_size, size_t cur_size,
                     const void *defaults, const char *what);

/* Finite-number check used by every validator. */
static inline int sf__finite(double x) { return isfinite(x) != 0; }

/* The first index k of the ascending a[0 .. n) with a[k] >= key (n if none). */
static inline uint32_t sf__lower_bound_u32(const uint32_t *a, uint32_t n, uint32_t key)
{
    uint32_t lo = 0, hi = n;
    while (lo < hi) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (a[mid] < key) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/*
 * Counter-based random numbers (splitmix64 finaliser). Stateless: the same key always
 * gives the same value, whatever the thread, so work can be split freely.
 */
static inline uint64_t sf__mix64(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
/* Uniform double in [0, 1) with 53 random bits. */
static inline double sf__u01(uint64_t bits) { return (double)(bits >> 11) * 0x1.0p-53; }

/*
 * Log-binned histogram shared by the statistics, break-up and image modules.
 * Bins are geometric: edge_k = lo * base^k, k = 0..nbins; values outside [lo, hi) are
 * counted in under/over. Weighted counts are doubles so histograms can be merged.
 */
typedef struct sf__loghist {
    double lo, hi, log_lo, inv_log_base, base;
    uint32_t nbins, flags;
    double under, over, total;
    double *count; /* [nbins] */
} sf__loghist;

int sf__loghist_init(sf__loghist *h, double lo, double hi, double base);
void sf__loghist_free(sf__loghist *h);
static inline void sf__loghist_add(sf__loghist *h, double x, double w)
{
    h->total += w;
    if (!(x >= h->lo)) { h->under += w; return; }
    if (x >= h->hi) { h->over += w; return; }
    long k = (long)floor((log(x) - h->log_lo) * h->inv_log_base);
    if (k < 0) k = 0;
    if (k >= (long)h->nbins) k = (long)h->nbins - 1;
    h->count[k] += w;
}
/* Lower edge, centre (geometric mean) and width of bin k. */
double sf__loghist_edge(const sf__loghist *h, uint32_t k);
double sf__loghist_center(const sf__loghist *h, uint32_t k);
double sf__loghist_width(const sf__loghist *h, uint32_t k);

/*
 * Weighted least squares y = a + b x. w may be NULL (unit weights). Needs n >= 3 points
 * with positive weight; returns SF_EINVAL otherwise. slope_err is the standard error of
 * b from the residual scatter; r2 the coefficient of determination (both may be NULL).
 */
int sf__linfit(const double *x, const double *y, const double *w, size_t n, double *a,
               double *b, double *slope_err, double *r2);

/*
 * Least-squares power law on a log-binned density: fits ln(count/width) against ln(m)
 * over the bins whose centres lie in [xmin, xmax] and have a positive count, weighted
 * by the bin counts (Poisson). Returns the exponent tau (density ~ m^-tau) and its
 * standard error. SF_EINVAL if fewer than 3 usable bins.
 */
int sf__loghist_fit_powerlaw(const sf__loghist *h, double xmin, double xmax, double *tau,
                             double *tau_err, size_t *n_bins_used);

/* Monotonic wall clock in seconds (for reports, never for results). */
double sf__wall_seconds(void);

/* Sort a[0 .. n) ascending (radix sort, sf_sort.c); SF_ENOMEM leaves a as it was. */
int sf__sort_u64(uint64_t *a, size_t n);

/*
 * Atomic file write (sf_file.c): body writes the content to f, which is a new temporary
 * file beside path ("<path>.tmp.<pid>.<hex>", created with O_EXCL and mode 0666 under
 * the umask); it is flushed, fsync'ed and renamed over path only if everything
 * succeeded. On any failure the old file is untouched and the temporary removed.
 * body returns SF_OK, or an error code after recording its own message with sf__fail;
 * a failed write to f needs no message (the stream's error flag is checked, and the
 * helper reports "what: writing 'path' failed: <errno text>"). Messages go to the
 * thread slot and, when handle_errbuf is not NULL, to that handle buffer; what (e.g.
 * the public function's name) prefixes them and may be NULL.
 * Returns SF_OK, SF_EIO, SF_ENOMEM or the body's code.
 */
typedef int (*sf__write_body_fn)(FILE *f, const void *ctx);
int sf__atomic_write(const char *path, sf__write_body_fn body, const void *ctx,
                     char *handle_errbuf, const char *what);

/*
 * Read a whole regular file of at most max_size bytes into a new buffer (*buf_out, free
 * with free(); *size_out bytes). Messages start with what and call the file "a <kind>"
 * ("mesh file"). Returns SF_OK; missing_code (SF_EIO or SF_ENOTFOUND) if path does not
 * exist; SF_EIO (cannot open, not a regular file, read error); SF_EFORMAT (larger than
 * max_size, refused before allocating); SF_ENOMEM. On failure *buf_out is NULL.
 */
int sf__read_file(const char *path, uint64_t max_size, const char *kind, int missing_code,
                  const char *what, unsigned char **buf_out, size_t *size_out);

/*
 * FNV-1a 64 over n bytes, continuing from h (start with SF__FNV1A64_OFFSET). The
 * checksum of every binary file format (mesh, checkpoint, sweep result): changing it
 * invalidates saved files and the fuzz seed corpora.
 */
#define SF__FNV1A64_OFFSET 0xcbf29ce484222325ULL
static inline uint64_t sf__fnv1a64(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

/* Explicit little-endian encoding of the binary file formats, independent of the host. */
static inline void sf__le_put_u32(unsigned char *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) p[i] = (unsigned char)(v >> (8 * i));
}
static inline void sf__le_put_u64(unsigned char *p, uint64_t v)
{
    for (int i = 0; i < 8; i++) p[i] = (unsigned char)(v >> (8 * i));
}
static inline void sf__le_put_f64(unsigned char *p, double x)
{
    uint64_t v;
    memcpy(&v, &x, sizeof v);
    sf__le_put_u64(p, v);
}
static inline uint32_t sf__le_get_u32(const unsigned char *p)
{
    uint32_t v = 0;
    for (int i = 0; i < 4; i++) v |= (uint32_t)p[i] << (8 * i);
    return v;
}
static inline uint64_t sf__le_get_u64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++) v |= (uint64_t)p[i] << (8 * i);
    return v;
}
static inline double sf__le_get_f64(const unsigned char *p)
{
    uint64_t v = sf__le_get_u64(p);
    double x;
    memcpy(&x, &v, sizeof x);
    return x;
}

#endif /* SHELLFRAG_SF_INTERNAL_H */
