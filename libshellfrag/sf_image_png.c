/*
 * PNG through libpng. libpng reports errors by calling an error function that must not
 * return; ours records the message and longjmps to a setjmp in the calling frame of this
 * file (never across the caller's frames), so nothing is printed and nothing leaks.
 * Locals changed between setjmp and longjmp are volatile. Warnings are ignored.
 * Decoding: palette -> RGB, grey < 8 bit -> 8 bit, tRNS -> alpha, RGB -> luminance
 * (libpng's default Rec. 709 weights), alpha composited over white (a transparent
 * background is background), interlacing handled by libpng.
 */
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>

#include "sf_image_internal.h"

typedef struct png_trap {
    jmp_buf jb;
    char msg[200];
} png_trap;

static void trap_error(png_structp png, png_const_charp msg)
{
    png_trap *t = png_get_error_ptr(png);
    snprintf(t->msg, sizeof t->msg, "%s", msg ? msg : "libpng error");
    longjmp(t->jb, 1);
}

static void trap_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

int sf__png_is(const uint8_t *head, size_t n)
{
    return n >= 8 && png_sig_cmp((png_const_bytep)head, 0, 8) == 0;
}

typedef struct mem_src {
    const uint8_t *data;
    size_t size, pos;
} mem_src;

static void mem_read(png_structp png, png_bytep out, size_t n)
{
    mem_src *m = png_get_io_ptr(png);
    if (n > m->size - m->pos) png_error(png, "truncated PNG data");
    memcpy(out, m->data + m->pos, n);
    m->pos += n;
}

static void file_read(png_structp png, png_bytep out, size_t n)
{
    FILE *f = png_get_io_ptr(png);
    if (fread(out, 1, n, f) != n) png_error(png, "truncated PNG file");
}

/* Grey (+alpha) row of the decoded layout to samples, alpha over white. */
static void convert_row(const uint8_t *raw, uint32_t w, int channels, int depth, sf_image_t *img,
                        uint32_t y)
{
    size_t off = (size_t)y * w;
    if (depth == 8) {
        uint8_t *o = img->data8 + off;
        if (channels == 1) {
            memcpy(o, raw, w);
        } else {
            for (uint32_t x = 0; x < w; x++) {
                uint32_t g = raw[2 * x], a = raw[2 * x + 1];
                o[x] = (uint8_t)((g * a + 255u * (255u - a) + 127u) / 255u);
            }
        }
    } else {
        uint16_t *o = img->data16 + off;
        for (uint32_t x = 0; x < w; x++) {
            const uint8_t *p = raw + (size_t)x * 2 * (size_t)channels;
            uint32_t g = (uint32_t)p[0] << 8 | p[1];
            if (channels == 2) {
                uint64_t a = (uint32_t)p[2] << 8 | p[3];
                g = (uint32_t)((g * a + 65535u * (65535u - a) + 32767u) / 65535u);
            }
            o[x] = (uint16_t)g;
        }
    }
}

static int png_decode(sf_image_t **out, const mem_src *mem, FILE *f)
{
    *out = NULL;
    png_trap trap;
    trap.msg[0] = 0;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &trap, trap_error, trap_warning);
    if (!png) return sf__fail(NULL, SF_ENOMEM, "libpng read struct");
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        return sf__fail(NULL, SF_ENOMEM, "libpng info struct");
    }
    mem_src m = mem ? *mem : (mem_src){0};
    sf_image_t *volatile img = NULL;
    uint8_t *volatile raw = NULL;
    png_bytep *volatile rows = NULL;
    volatile int status = SF_EFORMAT;
    if (setjmp(trap.jb)) {
        png_destroy_read_struct(&png, &info, NULL);
        free(raw);
        free(rows);
        sf_image_free(img);
        if (status == SF_EFORMAT)
            return sf__fail(NULL, SF_EFORMAT, "PNG: %s", trap.msg[0] ? trap.msg : "decode error");
        return status; /* message already recorded */
    }
    if (mem)
        png_set_read_fn(png, &m, mem_read);
    else
        png_set_read_fn(png, f, file_read);
    png_set_user_limits(png, SF_IMAGE_MAX_SIDE, SF_IMAGE_MAX_SIDE);
    png_read_info(png, info);
    png_uint_32 w, h;
    int depth, ctype, interlace;
    png_get_IHDR(png, info, &w, &h, &depth, &ctype, &interlace, NULL, NULL);
    int rc = sf__image_check_size(w, h);
    if (rc) {
        status = rc;
        longjmp(trap.jb, 1);
    }
    if (ctype == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (ctype == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (ctype & PNG_COLOR_MASK_COLOR || ctype == PNG_COLOR_TYPE_PALETTE)
        png_set_rgb_to_gray_fixed(png, 1, -1, -1);
    int passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);
    int channels = png_get_channels(png, info), odepth = png_get_bit_depth(png, info);
    size_t rowbytes = png_get_rowbytes(png, info);
    if ((channels != 1 && channels != 2) || (odepth != 8 && odepth != 16) ||
        rowbytes < (size_t)w * (size_t)channels * (size_t)(odepth / 8)) {
        snprintf(trap.msg, sizeof trap.msg, "unexpected decoded layout (%d channels, %d bit)",
                 channels, odepth);
        longjmp(trap.jb, 1);
    }
    sf_image_t *im;
    rc = sf__image_alloc(&im, w, h, odepth == 8 ? 255u : 65535u);
    if (rc) {
        status = rc;
        longjmp(trap.jb, 1);
    }
    img = im;
    if (passes > 1) {
        /* interlaced: libpng needs the whole raster */
        raw = malloc(rowbytes * h);
        rows = malloc(sizeof *rows * h);
        if (!raw || !rows) {
            status = sf__fail(NULL, SF_ENOMEM, "interlaced PNG raster of %zu bytes", rowbytes * h);
            longjmp(trap.jb, 1);
        }
        for (png_uint_32 y = 0; y < h; y++) rows[y] = raw + rowbytes * y;
        png_read_image(png, rows);
        for (png_uint_32 y = 0; y < h; y++) convert_row(rows[y], w, channels, odepth, im, y);
    } else {
        raw = malloc(rowbytes);
        if (!raw) {
            status = sf__fail(NULL, SF_ENOMEM, "PNG row of %zu bytes", rowbytes);
            longjmp(trap.jb, 1);
        }
        for (png_uint_32 y = 0; y < h; y++) {
            png_read_row(png, raw, NULL);
            convert_row(raw, w, channels, odepth, im, y);
        }
    }
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(raw);
    free(rows);
    *out = im;
    return SF_OK;
}

int sf__png_load_buffer(sf_image_t **out, const uint8_t *data, size_t size)
{
    mem_src m = {data, size, 0};
    return png_decode(out, &m, NULL);
}

int sf__png_load_file(sf_image_t **out, FILE *f) { return png_decode(out, NULL, f); }

typedef struct png_job {
    const char *path;
    uint32_t width, height;
    int channels, depth;
    sf__png_row_fn fn;
    void *ctx;
} png_job;

static int png_body(FILE *f, const void *arg)
{
    const png_job *j = arg;
    png_trap trap;
    trap.msg[0] = 0;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &trap, trap_error, trap_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    uint8_t *volatile row = NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        return sf__fail(NULL, SF_ENOMEM, "libpng write struct");
    }
    if (setjmp(trap.jb)) {
        png_destroy_write_struct(&png, &info);
        free(row);
        return sf__fail(NULL, SF_EIO, "PNG write '%s': %s", j->path, trap.msg);
    }
    png_init_io(png, f);
    png_set_compression_level(png, 3);
    png_set_IHDR(png, info, j->width, j->height, j->depth,
                 j->channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    size_t rowbytes = (size_t)j->width * (size_t)j->channels * (size_t)(j->depth / 8);
    row = malloc(rowbytes);
    if (!row) {
        snprintf(trap.msg, sizeof trap.msg, "out of memory for a row of %zu bytes", rowbytes);
        longjmp(trap.jb, 1);
    }
    for (uint32_t y = 0; y < j->height; y++) {
        j->fn(j->ctx, y, row);
        png_write_row(png, row);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(row);
    return SF_OK;
}

int sf__png_write(const char *path, uint32_t width, uint32_t height, int channels, int depth,
                  sf__png_row_fn fn, void *ctx)
{
    png_job j = {path, width, height, channels, depth, fn, ctx};
    return sf__atomic_write(path, png_body, &j, NULL, NULL);
}
