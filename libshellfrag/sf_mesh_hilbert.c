/* Node order along a 3-D Hilbert curve through the coordinates: points close on the
 * sphere get close indices, so spring loops touch memory nearly sequentially. */
#include <stdlib.h>

#include "sf_mesh_internal.h"

/* Bits per axis: enough for a few cells per mean spacing (finer buys no locality),
 * at most 16 so that the key has 48 bits (4 radix passes of 12 bits). */
static int hilbert_bits(size_t n)
{
    int b = 4;
    while (b < 16 && ((size_t)1 << (2 * (b - 2))) < n) b++;
    return b;
}

/* Skilling's transform ("Programming the Hilbert curve", AIP Conf. Proc. 707, 2004):
 * coordinates -> transposed Hilbert index, then the bits are interleaved. */
static uint64_t spread3(uint64_t v) /* bit k of v -> bit 3k */
{
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
}

/* Branch-free form of the transform: the coordinate bits are random, so branches on
 * them would mispredict about half the time. bits <= 21. */
static uint64_t hilbert_key(uint32_t x0, uint32_t x1, uint32_t x2, int bits)
{
    uint32_t x[3] = {x0, x1, x2};
    const uint32_t m = 1u << (bits - 1);
    for (uint32_t q = m; q > 1; q >>= 1) {
        uint32_t p = q - 1;
        for (int i = 0; i < 3; i++) {
            uint32_t set = 0u - ((x[i] & q) != 0); /* all ones if bit q of x[i] is set */
            uint32_t t = (x[0] ^ x[i]) & p & ~set;
            x[0] ^= (p & set) | t;
            x[i] ^= t;
        }
    }
    x[1] ^= x[0];
    x[2] ^= x[1];
    uint32_t t = 0;
    for (uint32_t q = m; q > 1; q >>= 1) t ^= (q - 1) & (0u - ((x[2] & q) != 0));
    x[0] ^= t;
    x[1] ^= t;
    x[2] ^= t;
    return spread3(x[0]) << 2 | spread3(x[1]) << 1 | spread3(x[2]);
}

static uint32_t quantise(double x, double inv_r, int bits)
{
    double top = (double)((1u << bits) - 1);
    double u = (x * inv_r + 1.0) * 0.5 * (double)(1u << bits);
    if (!(u > 0)) return 0;
    if (u >= top) return (uint32_t)top;
    return (uint32_t)u;
}

typedef struct keyed {
    uint64_t key;
    uint32_t idx, pad;
} keyed;

int sf__mesh_hilbert_order(const double *xyz, size_t n, double radius, uint32_t *perm,
                           int *dup_out, uint32_t *dup_a, uint32_t *dup_b)
{
    keyed *a = malloc(sizeof *a * n), *b = malloc(sizeof *b * n);
    uint32_t *count = malloc(sizeof *count * 4096);
    if (!a || !b || !count) {
        free(a);
        free(b);
        free(count);
        return sf__fail(NULL, SF_ENOMEM, "mesh: no memory for the Hilbert sort (n=%zu)", n);
    }
    double inv_r = 1.0 / radius;
    const int bits = hilbert_bits(n);
    for (size_t k = 0; k < n; k++) {
        const double *p = xyz + 3 * k;
        a[k].key = hilbert_key(quantise(p[0], inv_r, bits), quantise(p[1], inv_r, bits),
                               quantise(p[2], inv_r, bits), bits);
        a[k].idx = (uint32_t)k;
        a[k].pad = 0;
    }
    /* LSD radix sort in passes of 12 bits over the 3*bits-bit key; stable, so equal
     * keys keep the input order and the result is deterministic. */
    const int passes = (3 * bits + 11) / 12;
    for (int pass = 0; pass < passes; pass++) {
        int shift = 12 * pass;
        memset(count, 0, sizeof *count * 4096);
        for (size_t k = 0; k < n; k++) count[(a[k].key >> shift) & 4095]++;
        uint32_t sum = 0;
        for (int d = 0; d < 4096; d++) {
            uint32_t c = count[d];
            count[d] = sum;
            sum += c;
        }
        for (size_t k = 0; k < n; k++) b[count[(a[k].key >> shift) & 4095]++] = a[k];
        keyed *t = a;
        a = b;
        b = t;
    }
    int dup = 0;
    for (size_t k = 0; k < n; k++) {
        perm[k] = a[k].idx;
        /* identical points have identical keys: compare within each run of equal keys */
        for (size_t j = k; !dup && j-- > 0 && a[j].key == a[k].key;) {
            if (memcmp(xyz + 3 * (size_t)a[j].idx, xyz + 3 * (size_t)a[k].idx,
                       3 * sizeof(double)) == 0) {
                dup = 1;
                if (dup_a) *dup_a = a[j].idx < a[k].idx ? a[j].idx : a[k].idx;
                if (dup_b) *dup_b = a[j].idx < a[k].idx ? a[k].idx : a[j].idx;
            }
        }
    }
    if (dup_out) *dup_out = dup;
    free(a);
    free(b);
    free(count);
    return SF_OK;
}
