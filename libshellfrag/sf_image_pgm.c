/*
 * PGM/PBM reader (P1, P2, P4, P5; 8 and 16 bit), row by row over a byte reader, so the
 * same code loads an image into memory and streams a file for sf_image_scan_file().
 * Every size is checked against the caps, and against the bytes actually present when
 * that is known, before anything is allocated.
 * PBM samples are stored as grey with maxval 1: black (bit 1) -> 0, white -> 1.
 */
#include <stdlib.h>

#include "sf_image_internal.h"

static int is_space(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

static void skip_comment(sf__bytes *in)
{
    int c;
    do c = sf__bytes_getc(in);
    while (c >= 0 && c != '\n' && c != '\r');
}

/* Header number: skips whitespace and comments, reads decimal digits, and consumes the
 * one delimiter after it (a comment delimiter is skipped to its end of line). */
static int header_uint(sf__bytes *in, const char *what, uint64_t *out)
{
    int c = sf__bytes_getc(in);
    for (;;) {
        if (c == '#') {
            skip_comment(in);
            c = sf__bytes_getc(in);
        } else if (is_space(c)) {
            c = sf__bytes_getc(in);
        } else {
            break;
        }
    }
    if (c < 0) return sf__fail(NULL, SF_EFORMAT, "PNM header: end of data before the %s", what);
    if (c < '0' || c > '9')
        return sf__fail(NULL, SF_EFORMAT, "PNM header: %s starts with byte 0x%02x, need a digit",
                        what, (unsigned)c);
    uint64_t v = 0;
    while (c >= '0' && c <= '9') {
        v = v * 10 + (uint64_t)(c - '0');
        if (v > 0xFFFFFFFFull)
            return sf__fail(NULL, SF_EFORMAT, "PNM header: %s has too many digits", what);
        c = sf__bytes_getc(in);
    }
    if (c == '#')
        skip_comment(in);
    else if (c >= 0 && !is_space(c))
        return sf__fail(NULL, SF_EFORMAT, "PNM header: %s followed by byte 0x%02x, need whitespace",
                        what, (unsigned)c);
    *out = v;
    return SF_OK;
}

int sf__image_check_size(uint64_t width, uint64_t height)
{
    if (width < 1 || width > SF_IMAGE_MAX_SIDE)
        return sf__fail(NULL, SF_ERANGE, "image width=%llu, need 1..%u", (unsigned long long)width,
                        SF_IMAGE_MAX_SIDE);
    if (height < 1 || height > SF_IMAGE_MAX_SIDE)
        return sf__fail(NULL, SF_ERANGE, "image height=%llu, need 1..%u",
                        (unsigned long long)height, SF_IMAGE_MAX_SIDE);
    if (width * height > SF_IMAGE_MAX_PIXELS)
        return sf__fail(NULL, SF_ERANGE, "image of %llu x %llu pixels, need <= %u pixels",
                        (unsigned long long)width, (unsigned long long)height,
                        SF_IMAGE_MAX_PIXELS);
    return SF_OK;
}

int sf__pnm_open(sf__pnm *p, sf__bytes *in)
{
    memset(p, 0, sizeof *p);
    p->in = in;
    int c0 = sf__bytes_getc(in), c1 = sf__bytes_getc(in);
    if (c0 != 'P' || c1 < '1' || c1 > '7')
        return sf__fail(NULL, SF_EFORMAT, "not a PGM/PBM file (magic bytes 0x%02x 0x%02x)",
                        (unsigned)(c0 & 0xff), (unsigned)(c1 & 0xff));
    p->kind = c1 - '0';
    if (p->kind == 3 || p->kind == 6 || p->kind == 7)
        return sf__fail(NULL, SF_EFORMAT, "P%d (PPM/PAM colour) is not supported, need P1, P2, P4 "
                        "or P5 (PBM/PGM) or PNG", p->kind);
    uint64_t w, h, maxval = 1;
    int rc = header_uint(in, "width", &w);
    if (!rc) rc = header_uint(in, "height", &h);
    if (!rc && (p->kind == 2 || p->kind == 5)) rc = header_uint(in, "maxval", &maxval);
    if (rc) return rc;
    rc = sf__image_check_size(w, h);
    if (rc) return rc;
    if (maxval < 1 || maxval > 65535)
        return sf__fail(NULL, SF_EFORMAT, "PGM maxval=%llu, need 1..65535",
                        (unsigned long long)maxval);
    p->width = (uint32_t)w;
    p->height = (uint32_t)h;
    p->maxval = (uint32_t)maxval;
    p->data_offset = sf__bytes_tell(in);
    uint64_t need; /* smallest raster the header implies */
    if (p->kind == 4) {
        p->row_bytes = (size_t)((w + 7) / 8);
        need = (uint64_t)p->row_bytes * h;
    } else if (p->kind == 5) {
        p->row_bytes = (size_t)w * (maxval > 255 ? 2 : 1);
        need = (uint64_t)p->row_bytes * h;
    } else {
        need = p->kind == 1 ? w * h : 2 * w * h - 1; /* a digit (and a separator) per pixel */
    }
    if (in->total != UINT64_MAX && (in->total < p->data_offset || in->total - p->data_offset < need))
        return sf__fail(NULL, SF_EFORMAT,
                        "truncated P%d: header (%llu x %llu) needs %llu raster bytes, %llu present",
                        p->kind, (unsigned long long)w, (unsigned long long)h,
                        (unsigned long long)need,
                        (unsigned long long)(in->total > p->data_offset ? in->total - p->data_offset : 0));
    if (p->row_bytes) {
        p->raw = malloc(p->row_bytes);
        if (!p->raw) return sf__fail(NULL, SF_ENOMEM, "PNM row of %zu bytes", p->row_bytes);
    }
    return SF_OK;
}

void sf__pnm_close(sf__pnm *p)
{
    free(p->raw);
    p->raw = NULL;
}

int sf__pnm_rewind(sf__pnm *p)
{
    p->row = 0;
    return sf__bytes_seek(p->in, p->data_offset);
}

static int truncated(const sf__pnm *p)
{
    return sf__fail(NULL, SF_EFORMAT, "truncated P%d raster: row %u of %u is incomplete", p->kind,
                    p->row, p->height);
}

static int too_big(const sf__pnm *p, uint32_t v)
{
    return sf__fail(NULL, SF_EFORMAT, "P%d sample %u in row %u exceeds maxval=%u", p->kind, v,
                    p->row, p->maxval);
}

/* ASCII sample (P2): whitespace-separated decimal <= maxval. */
static int ascii_sample(sf__pnm *p, uint32_t *out)
{
    int c;
    do c = sf__bytes_getc(p->in);
    while (is_space(c));
    if (c < 0) return truncated(p);
    if (c < '0' || c > '9')
        return sf__fail(NULL, SF_EFORMAT, "P2 raster: byte 0x%02x in row %u, need a digit",
                        (unsigned)c, p->row);
    uint32_t v = 0;
    while (c >= '0' && c <= '9') {
        v = v * 10 + (uint32_t)(c - '0');
        if (v > p->maxval) return too_big(p, v);
        c = sf__bytes_getc(p->in);
    }
    if (c >= 0 && !is_space(c))
        return sf__fail(NULL, SF_EFORMAT, "P2 raster: byte 0x%02x after a sample in row %u",
                        (unsigned)c, p->row);
    *out = v;
    return SF_OK;
}

/* Generic row reader into 16-bit or 8-bit samples. */
static int read_row(sf__pnm *p, uint8_t *o8, uint16_t *o16)
{
    uint32_t w = p->width;
    if (p->row >= p->height)
        return sf__fail(NULL, SF_EINTERNAL, "PNM: row %u of %u", p->row, p->height);
    if (p->kind == 5 || p->kind == 4) {
        uint8_t *dst = (p->kind == 5 && p->maxval <= 255 && o8) ? o8 : p->raw;
        if (sf__bytes_read(p->in, dst, p->row_bytes) != p->row_bytes) return truncated(p);
        if (p->kind == 4) {
            for (uint32_t x = 0; x < w; x++) {
                unsigned v = ((dst[x >> 3] >> (7 - (x & 7))) & 1u) ^ 1u; /* 1 = black -> 0 */
                if (o8) o8[x] = (uint8_t)v; else o16[x] = (uint16_t)v;
            }
        } else if (p->maxval <= 255) {
            if (p->maxval < 255)
                for (uint32_t x = 0; x < w; x++)
                    if (dst[x] > p->maxval) return too_big(p, dst[x]);
            if (!o8)
                for (uint32_t x = 0; x < w; x++) o16[x] = dst[x];
        } else {
            for (uint32_t x = 0; x < w; x++) {
                uint32_t v = (uint32_t)dst[2 * x] << 8 | dst[2 * x + 1];
                if (v > p->maxval) return too_big(p, v);
                if (o8) return sf__fail(NULL, SF_EINTERNAL, "16-bit row into 8-bit buffer");
                o16[x] = (uint16_t)v;
            }
        }
    } else if (p->kind == 2) {
        for (uint32_t x = 0; x < w; x++) {
            uint32_t v = 0;
            int rc = ascii_sample(p, &v);
            if (rc) return rc;
            if (o8) o8[x] = (uint8_t)v; else o16[x] = (uint16_t)v;
        }
    } else { /* P1 */
        for (uint32_t x = 0; x < w; x++) {
            int c;
            do c = sf__bytes_getc(p->in);
            while (is_space(c));
            if (c < 0) return truncated(p);
            if (c != '0' && c != '1')
                return sf__fail(NULL, SF_EFORMAT, "P1 raster: byte 0x%02x in row %u, need 0 or 1",
                                (unsigned)c, p->row);
            unsigned v = c == '0' ? 1u : 0u;
            if (o8) o8[x] = (uint8_t)v; else o16[x] = (uint16_t)v;
        }
    }
    p->row++;
    return SF_OK;
}

int sf__pnm_read_row8(sf__pnm *p, uint8_t *out) { return read_row(p, out, NULL); }
int sf__pnm_read_row16(sf__pnm *p, uint16_t *out) { return read_row(p, NULL, out); }

int sf__pnm_load(sf_image_t **out, sf__bytes *in)
{
    *out = NULL;
    sf__pnm p;
    int rc = sf__pnm_open(&p, in);
    if (rc) {
        sf__pnm_close(&p);
        return rc;
    }
    sf_image_t *img = NULL;
    rc = sf__image_alloc(&img, p.width, p.height, p.maxval);
    for (uint32_t y = 0; !rc && y < p.height; y++) {
        size_t off = (size_t)y * p.width;
        rc = img->data8 ? sf__pnm_read_row8(&p, img->data8 + off)
                        : sf__pnm_read_row16(&p, img->data16 + off);
    }
    sf__pnm_close(&p);
    if (rc) {
        sf_image_free(img);
        return rc;
    }
    *out = img;
    return SF_OK;
}
