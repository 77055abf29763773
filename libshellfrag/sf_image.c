/* The grey image handle: construction, loading by magic bytes, accessors, saving. */
#include <errno.h>
#include <stdlib.h>

#include "sf_image_internal.h"

int sf__image_alloc(sf_image_t **out, uint32_t width, uint32_t height, uint32_t maxval)
{
    *out = NULL;
    sf_image_t *img = calloc(1, sizeof *img);
    if (!img) return sf__fail(NULL, SF_ENOMEM, "image handle");
    img->width = width;
    img->height = height;
    img->maxval = maxval;
    img->bytes_per_sample = maxval > 255 ? 2 : 1;
    size_t n = (size_t)width * height;
    if (img->bytes_per_sample == 1)
        img->data8 = malloc(n);
    else
        img->data16 = malloc(n * sizeof *img->data16);
    if (!img->data8 && !img->data16) {
        free(img);
        return sf__fail(NULL, SF_ENOMEM, "image of %u x %u pixels", width, height);
    }
    *out = img;
    return SF_OK;
}

void sf_image_free(sf_image_t *img)
{
    if (!img) return;
    free(img->data8);
    free(img->data16);
    free(img);
}

int sf_image_create_grey(sf_image_t **out, uint32_t width, uint32_t height, uint32_t maxval,
                         const uint16_t *pixels)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_image_create_grey: out is NULL");
    *out = NULL;
    if (!pixels) return sf__fail(NULL, SF_EINVAL, "sf_image_create_grey: pixels is NULL");
    if (maxval < 1 || maxval > 65535)
        return sf__fail(NULL, SF_EINVAL, "maxval=%u, need 1..65535", maxval);
    int rc = sf__image_check_size(width, height);
    if (rc) return rc;
    size_t n = (size_t)width * height;
    for (size_t i = 0; i < n; i++)
        if (pixels[i] > maxval)
            return sf__fail(NULL, SF_EINVAL, "pixel %zu has value %u, need <= maxval=%u", i,
                            pixels[i], maxval);
    sf_image_t *img;
    rc = sf__image_alloc(&img, width, height, maxval);
    if (rc) return rc;
    if (img->data8)
        for (size_t i = 0; i < n; i++) img->data8[i] = (uint8_t)pixels[i];
    else
        memcpy(img->data16, pixels, n * sizeof *pixels);
    *out = img;
    return SF_OK;
}

int sf_image_load_buffer(sf_image_t **out, const void *data, size_t size)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_image_load_buffer: out is NULL");
    *out = NULL;
    if (!data && size) return sf__fail(NULL, SF_EINVAL, "sf_image_load_buffer: data is NULL");
    if (size < 2) return sf__fail(NULL, SF_EFORMAT, "image data of %zu bytes, need a header", size);
    const uint8_t *d = data;
    if (sf__png_is(d, size)) return sf__png_load_buffer(out, d, size);
    if (d[0] != 'P')
        return sf__fail(NULL, SF_EFORMAT,
                        "unknown image format (magic bytes 0x%02x 0x%02x), need PGM/PBM or PNG",
                        d[0], d[1]);
    sf__bytes in;
    sf__bytes_mem(&in, data, size);
    return sf__pnm_load(out, &in);
}

int sf__image_open_file(const char *path, FILE **f_out, int *kind)
{
    *f_out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) return sf__fail(NULL, SF_EIO, "cannot open '%s': %s", path, strerror(errno));
    uint8_t head[8];
    size_t n = fread(head, 1, sizeof head, f);
    if (n < 2 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return sf__fail(NULL, SF_EFORMAT, "'%s': %zu bytes, not an image", path, n);
    }
    if (sf__png_is(head, n)) {
        *kind = 2;
    } else if (head[0] == 'P') {
        *kind = 1;
    } else {
        fclose(f);
        return sf__fail(NULL, SF_EFORMAT,
                        "'%s': unknown image format (magic bytes 0x%02x 0x%02x), need PGM/PBM or PNG",
                        path, head[0], head[1]);
    }
    *f_out = f;
    return SF_OK;
}

int sf_image_load(sf_image_t **out, const char *path)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_image_load: out is NULL");
    *out = NULL;
    if (!path) return sf__fail(NULL, SF_EINVAL, "sf_image_load: path is NULL");
    FILE *f;
    int kind, rc = sf__image_open_file(path, &f, &kind);
    if (rc) return rc;
    if (kind == 2) {
        rc = sf__png_load_file(out, f);
    } else {
        sf__bytes in;
        rc = sf__bytes_file(&in, f, 1 << 16);
        if (!rc) rc = sf__pnm_load(out, &in);
        sf__bytes_close(&in);
    }
    fclose(f);
    return rc;
}

int sf_image_get_size(const sf_image_t *img, uint32_t *width, uint32_t *height, uint32_t *maxval)
{
    if (!img) return sf__fail(NULL, SF_EINVAL, "sf_image_get_size: image is NULL");
    if (width) *width = img->width;
    if (height) *height = img->height;
    if (maxval) *maxval = img->maxval;
    return SF_OK;
}

int sf_image_copy_pixels(const sf_image_t *img, uint16_t *buf, size_t cap, size_t *n_out)
{
    if (!img || !n_out) return sf__fail(NULL, SF_EINVAL, "sf_image_copy_pixels: NULL argument");
    size_t n = (size_t)img->width * img->height;
    *n_out = n;
    if (cap < n)
        return sf__fail(NULL, SF_ERANGE, "pixel buffer of %zu values, need %zu", cap, n);
    if (!buf) return sf__fail(NULL, SF_EINVAL, "sf_image_copy_pixels: buf is NULL");
    if (img->data8)
        for (size_t i = 0; i < n; i++) buf[i] = img->data8[i];
    else
        memcpy(buf, img->data16, n * sizeof *buf);
    return SF_OK;
}

static int pgm_body(FILE *f, const void *ctx)
{
    const sf_image_t *img = ctx;
    fprintf(f, "P5\n%u %u\n%u\n", img->width, img->height, img->maxval);
    size_t n = (size_t)img->width * img->height;
    if (img->data8) {
        fwrite(img->data8, 1, n, f);
        return SF_OK;
    }
    uint8_t buf[4096]; /* 16-bit samples are big-endian in PGM */
    for (size_t i = 0; i < n && !ferror(f); i += 2048) {
        size_t k = n - i < 2048 ? n - i : 2048;
        for (size_t j = 0; j < k; j++) {
            buf[2 * j] = (uint8_t)(img->data16[i + j] >> 8);
            buf[2 * j + 1] = (uint8_t)img->data16[i + j];
        }
        fwrite(buf, 1, 2 * k, f);
    }
    return SF_OK; /* a failed write shows in ferror(f) */
}

int sf_image_save_pgm(const sf_image_t *img, const char *path)
{
    if (!img || !path) return sf__fail(NULL, SF_EINVAL, "sf_image_save_pgm: NULL argument");
    return sf__atomic_write(path, pgm_body, img, NULL, "sf_image_save_pgm");
}

static void png_grey_row(void *ctx, uint32_t y, uint8_t *row)
{
    const sf_image_t *img = ctx;
    size_t off = (size_t)y * img->width;
    if (img->data8) {
        /* rescale to 0..255 so that a viewer shows the picture as the threshold sees it */
        for (uint32_t x = 0; x < img->width; x++)
            row[x] = (uint8_t)((img->data8[off + x] * 255u + img->maxval / 2) / img->maxval);
    } else {
        for (uint32_t x = 0; x < img->width; x++) {
            uint32_t v = (uint32_t)(((uint64_t)img->data16[off + x] * 65535u + img->maxval / 2) /
                                    img->maxval);
            row[2 * x] = (uint8_t)(v >> 8);
            row[2 * x + 1] = (uint8_t)v;
        }
    }
}

int sf_image_save_png(const sf_image_t *img, const char *path)
{
    if (!img || !path) return sf__fail(NULL, SF_EINVAL, "sf_image_save_png: NULL argument");
    return sf__png_write(path, img->width, img->height, 1, img->data8 ? 8 : 16, png_grey_row,
                         (void *)(uintptr_t)img);
}
