/*
 * Generate a "shattered plate" PGM for bench_image.sh: Voronoi cells of jittered seeds
 * (one per GRID x GRID block, so about (W/GRID)^2 fragments) separated by cracks, written
 * row by row (the picture is never held). A pixel is a crack if its right, lower-left,
 * lower or lower-right neighbour lies in another cell. Fragments are dark (20..59),
 * cracks light (200..239), with per-pixel noise.
 * usage: image_gen OUT.pgm [WIDTH] [HEIGHT] [GRID]
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

static uint64_t mix(uint64_t z)
{
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static long W, H, G, GW, GH;
static float *seedx, *seedy;

static uint32_t cell_of(long x, long y)
{
    long gx = x / G, gy = y / G;
    float best = 1e30f;
    uint32_t bc = 0;
    for (long j = gy - 1; j <= gy + 1; j++)
        for (long i = gx - 1; i <= gx + 1; i++) {
            if (i < 0 || j < 0 || i >= GW || j >= GH) continue;
            long k = j * GW + i;
            float dx = (float)x - seedx[k], dy = (float)y - seedy[k], d = dx * dx + dy * dy;
            if (d < best) {
                best = d;
                bc = (uint32_t)k;
            }
        }
    return bc;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: image_gen OUT.pgm [WIDTH] [HEIGHT] [GRID]\n");
        return 2;
    }
    W = argc > 2 ? atol(argv[2]) : 10000;
    H = argc > 3 ? atol(argv[3]) : W;
    G = argc > 4 ? atol(argv[4]) : 40;
    GW = (W + G - 1) / G;
    GH = (H + G - 1) / G;
    seedx = malloc(sizeof *seedx * GW * GH);
    seedy = malloc(sizeof *seedy * GW * GH);
    uint32_t *cur = malloc(sizeof *cur * W), *next = malloc(sizeof *next * W);
    unsigned char *row = malloc(W);
    if (!seedx || !seedy || !cur || !next || !row) return 1;
    for (long k = 0; k < GW * GH; k++) {
        /* jittered seeds; some blocks get a seed far off-centre, which varies cell sizes */
        seedx[k] = (float)((k % GW) * G + (double)(mix(2 * k) >> 11) * 0x1.0p-53 * G);
        seedy[k] = (float)((k / GW) * G + (double)(mix(2 * k + 1) >> 11) * 0x1.0p-53 * G);
    }
    FILE *f = fopen(argv[1], "wb");
    if (!f) return 1;
    fprintf(f, "P5\n%ld %ld\n255\n", W, H);
    for (long x = 0; x < W; x++) next[x] = cell_of(x, 0);
    for (long y = 0; y < H; y++) {
        uint32_t *t = cur;
        cur = next;
        next = t;
        if (y + 1 < H)
            for (long x = 0; x < W; x++) next[x] = cell_of(x, y + 1);
        for (long x = 0; x < W; x++) {
            uint32_t c = cur[x];
            int crack = x + 1 < W && cur[x + 1] != c;
            if (y + 1 < H)
                crack |= next[x] != c || (x > 0 && next[x - 1] != c) || (x + 1 < W && next[x + 1] != c);
            unsigned noise = (unsigned)(mix((uint64_t)y * (uint64_t)W + (uint64_t)x + 12345) & 31) + (unsigned)(mix((uint64_t)x) & 7);
            row[x] = (unsigned char)(crack ? 200 + noise : 20 + noise);
        }
        if (fwrite(row, 1, (size_t)W, f) != (size_t)W) return 1;
    }
    if (fclose(f)) return 1;
    printf("{\"width\":%ld,\"height\":%ld,\"cells\":%ld}\n", W, H, GW * GH);
    return 0;
}
