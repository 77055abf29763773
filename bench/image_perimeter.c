/*
 * Accuracy of the contour-length estimators on digital discs (reported by
 * bench_image.sh; documents the numbers quoted in sf_image.h): for each radius, 20
 * random sub-pixel centres; relative error of the corner-count estimator and of the raw
 * edge count against 2 pi r, and of R_g against r / sqrt 2.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "shellfrag.h"

static double u01(uint64_t k)
{
    uint64_t z = k * 0x9e3779b97f4a7c15ULL + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

int main(void)
{
    static const double radii[] = {5, 10, 20, 50, 100, 200};
    printf("radius  corner-count: mean err  max |err|   raw edges: mean err   R_g: max |err|\n");
    for (size_t ri = 0; ri < sizeof radii / sizeof *radii; ri++) {
        double r = radii[ri], sum = 0, worst = 0, sum_raw = 0, worst_rg = 0;
        uint32_t side = (uint32_t)(2 * r + 6);
        uint16_t *px = malloc(sizeof *px * side * side);
        int trials = 20;
        for (int t = 0; t < trials; t++) {
            double cx = side / 2.0 + u01(2 * t + 1000 * ri), cy = side / 2.0 + u01(2 * t + 1 + 1000 * ri);
            for (uint32_t y = 0; y < side; y++)
                for (uint32_t x = 0; x < side; x++)
                    px[y * side + x] = (x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r ? 0 : 255;
            sf_image_t *img = NULL;
            sf_image_scan_t *sc = NULL;
            sf_image_fragment f;
            size_t n;
            if (sf_image_create_grey(&img, side, side, 255, px) || sf_image_scan(&sc, img, NULL) ||
                sf_image_scan_copy_fragments(sc, &f, 1, sizeof f, &n) || n != 1) {
                fprintf(stderr, "image_perimeter: %s\n", sf_last_error());
                return 1;
            }
            double e = f.perimeter / (2 * M_PI * r) - 1, er = f.perimeter_edges / (2 * M_PI * r) - 1;
            double eg = fabs(f.rg / (r / sqrt(2)) - 1);
            sum += e;
            sum_raw += er;
            if (fabs(e) > worst) worst = fabs(e);
            if (eg > worst_rg) worst_rg = eg;
            sf_image_scan_free(sc);
            sf_image_free(img);
        }
        printf("%6.0f  %+21.4f%%  %9.4f%%  %+19.4f%%  %13.4f%%\n", r, 100 * sum / trials, 100 * worst,
               100 * sum_raw / trials, 100 * worst_rg);
        free(px);
    }
    return 0;
}
