/*
 * Writes the small seed corpora of the fuzz harnesses (run by hand or by
 * .ci/extra-fuzz.sh when a corpus directory is missing):
 *   fuzz_seeds DATA_DIR   -> DATA_DIR/fuzz-{pgm,png,mesh,checkpoint}/
 * PNG variants that the library's writer does not produce (palette, grey+alpha, RGBA,
 * 1-bit, interlaced, tRNS) are written with libpng directly.
 */
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "shellfrag.h"

static char dir[4096];

static void put(const char *sub, const char *name, const void *data, size_t n)
{
    char p[8192];
    snprintf(p, sizeof p, "%s/%s", dir, sub);
    mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/%s/%s", dir, sub, name);
    FILE *f = fopen(p, "wb");
    if (!f || fwrite(data, 1, n, f) != n || fclose(f)) {
        fprintf(stderr, "fuzz_seeds: cannot write %s\n", p);
        exit(1);
    }
}

static void png_variant(const char *name, int w, int h, int depth, int ctype, int interlace,
                        int trns)
{
    char p[8192];
    snprintf(p, sizeof p, "%s/fuzz-png/%s", dir, name);
    FILE *f = fopen(p, "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (!f || !png || !info || setjmp(png_jmpbuf(png))) exit(1);
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, depth, ctype, interlace,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    if (ctype == PNG_COLOR_TYPE_PALETTE) {
        png_color pal[4] = {{0, 0, 0}, {255, 255, 255}, {200, 30, 30}, {20, 20, 90}};
        png_set_PLTE(png, info, pal, 4);
        if (trns) {
            png_byte t[1] = {0};
            png_set_tRNS(png, info, t, 1, NULL);
        }
    }
    png_write_info(png, info);
    int ch = ctype == PNG_COLOR_TYPE_RGB ? 3 : ctype == PNG_COLOR_TYPE_RGBA ? 4
           : ctype == PNG_COLOR_TYPE_GRAY_ALPHA ? 2 : 1;
    size_t rowbytes = ((size_t)w * (size_t)ch * (size_t)depth + 7) / 8;
    png_bytep row = calloc(rowbytes, 1);
    int passes = png_set_interlace_handling(png);
    for (int pass = 0; pass < passes; pass++)
        for (int y = 0; y < h; y++) {
            for (size_t i = 0; i < rowbytes; i++)
                row[i] = (png_byte)(((i / (size_t)ch + (size_t)y) / 3) % 2 ? 0x00 : (ctype == PNG_COLOR_TYPE_PALETTE ? (depth < 8 ? 0x55 : 0x01) : 0xff));
            png_write_row(png, row);
        }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(row);
    fclose(f);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fuzz_seeds DATA_DIR\n");
        return 2;
    }
    snprintf(dir, sizeof dir, "%s", argv[1]);
    mkdir(dir, 0755);
    /* PGM/PBM: every kind, with comments, 8 and 16 bit */
    const char p1[] = "P1\n# pbm\n5 3\n0 1 1 1 0\n1 0 0 0 1\n0 1 1 1 0\n";
    const char p2[] = "P2\n# comment\n4 3\n15\n0 3 7 15\n15 9 1 0\n0 15 0 15\n";
    const char p4[] = "P4\n10 2\n\x88\xc0\x7f\x00";
    const char p5[] = "P5\n4 3\n255\n\x00\xff\x00\xff\xff\x00\x00\xff\x00\x00\xff\xff";
    const char p516[] = "P5 2 2 65535\n\x00\x00\xff\xff\xff\xff\x00\x00";
    put("fuzz-pgm", "p1.pbm", p1, sizeof p1 - 1);
    put("fuzz-pgm", "p2.pgm", p2, sizeof p2 - 1);
    put("fuzz-pgm", "p4.pbm", p4, sizeof p4 - 1);
    put("fuzz-pgm", "p5.pgm", p5, sizeof p5 - 1);
    put("fuzz-pgm", "p5-16.pgm", p516, sizeof p516 - 1);
    /* PNG: the library's writer (grey 8/16) and libpng variants */
    uint16_t px[12 * 9];
    for (int i = 0; i < 12 * 9; i++) px[i] = (uint16_t)(((i % 12) / 3 + (i / 12) / 3) % 2 ? 20 : 230);
    sf_image_t *img = NULL;
    char p[8192];
    snprintf(p, sizeof p, "%s/fuzz-png", dir);
    mkdir(p, 0755);
    if (sf_image_create_grey(&img, 12, 9, 255, px)) return 1;
    snprintf(p, sizeof p, "%s/fuzz-png/grey8.png", dir);
    if (sf_image_save_png(img, p)) return 1;
    sf_image_free(img);
    for (int i = 0; i < 12 * 9; i++) px[i] = (uint16_t)(px[i] * 257);
    if (sf_image_create_grey(&img, 12, 9, 65535, px)) return 1;
    snprintf(p, sizeof p, "%s/fuzz-png/grey16.png", dir);
    if (sf_image_save_png(img, p)) return 1;
    sf_image_free(img);
    png_variant("palette.png", 9, 7, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, 1);
    png_variant("palette2.png", 9, 7, 2, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, 0);
    png_variant("grey1.png", 17, 5, 1, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, 0);
    png_variant("greyalpha.png", 6, 6, 8, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_INTERLACE_NONE, 0);
    png_variant("rgba16.png", 5, 4, 16, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, 0);
    png_variant("rgb-interlaced.png", 11, 9, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7, 0);
    /* mesh and checkpoint files from the library itself, kept small */
    sf_mesh_options mo;
    if (SF_MESH_OPTIONS_DEFAULT(&mo)) return 1;
    mo.n_points = 12;
    sf_mesh_t *mesh = NULL;
    if (sf_mesh_create(&mesh, &mo)) {
        fprintf(stderr, "fuzz_seeds: mesh: %s\n", sf_last_error());
        return 1;
    }
    snprintf(p, sizeof p, "%s/fuzz-mesh", dir);
    mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/fuzz-mesh/mesh12.bin", dir);
    if (sf_mesh_save(mesh, p)) return 1;
    sf_sim_t *sim = NULL;
    if (sf_sim_create(&sim, mesh, NULL)) {
        fprintf(stderr, "fuzz_seeds: sim: %s\n", sf_last_error());
        return 1;
    }
    snprintf(p, sizeof p, "%s/fuzz-checkpoint", dir);
    mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/fuzz-checkpoint/sim12.bin", dir);
    if (sf_sim_save(sim, p)) return 1;
    sf_sim_free(sim);
    sf_mesh_free(mesh);
    return 0;
}
