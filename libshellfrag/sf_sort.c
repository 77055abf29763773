/*
 * Sorting 64-bit keys: an LSD radix sort (11-bit digits), O(n) per digit, skipping the
 * digits on which all keys agree (the high bits of small keys). For the thread
 * partition's ghost keys (block << 32 | node) and exports (node << 32 | slot): qsort
 * with its comparison callback took ~70 us for 1,300 keys at N = 23,000, a third of a
 * re-partition.
 */
#include <stdlib.h>
#include <string.h>

#include "sf_internal.h"

int sf__sort_u64(uint64_t *a, size_t n)
{
    enum { BITS = 11, RADIX = 1 << BITS };
    if (n < 2) return SF_OK;
    uint64_t *tmp = malloc(sizeof *tmp * n);
    size_t *count = malloc(sizeof *count * RADIX);
    if (!tmp || !count) {
        free(tmp);
        free(count);
        return SF_ENOMEM;
    }
    uint64_t *src = a, *dst = tmp;
    for (int shift = 0; shift < 64; shift += BITS) {
        memset(count, 0, sizeof *count * RADIX);
        for (size_t k = 0; k < n; k++) count[(src[k] >> shift) & (RADIX - 1)]++;
        if (count[(src[0] >> shift) & (RADIX - 1)] == n) continue; /* nothing moves */
        size_t sum = 0;
        for (int d = 0; d < RADIX; d++) {
            const size_t c = count[d];
            count[d] = sum;
            sum += c;
        }
        for (size_t k = 0; k < n; k++) dst[count[(src[k] >> shift) & (RADIX - 1)]++] = src[k];
        uint64_t *t = src;
        src = dst;
        dst = t;
    }
    if (src != a) memcpy(a, src, sizeof *a * n);
    free(tmp);
    free(count);
    return SF_OK;
}
