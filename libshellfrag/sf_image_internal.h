/*
 * Private parts of the image module: the image handle, a byte reader over a FILE or a
 * memory buffer (shared by the PGM parser for loading and for streaming), row sources,
 * and the streaming labeller.
 */
#ifndef SHELLFRAG_SF_IMAGE_INTERNAL_H
#define SHELLFRAG_SF_IMAGE_INTERNAL_H

#include <stdio.h>

#include "sf_internal.h"
#include "shellfrag/sf_image.h"

struct sf_image {
    uint32_t width, height, maxval;
    uint32_t bytes_per_sample; /* 1 if maxval <= 255, else 2 */
    uint8_t *data8;            /* [height][width] when bytes_per_sample == 1 */
    uint16_t *data16;          /* [height][width] when bytes_per_sample == 2 */
};

/* Checks width/height against the caps; SF_ERANGE with a message. */
int sf__image_check_size(uint64_t width, uint64_t height);
/* Allocate an image with uninitialised samples (size already checked). */
int sf__image_alloc(sf_image_t **out, uint32_t width, uint32_t height, uint32_t maxval);

/* Open a file and sniff its format: *kind = 1 PNM, 2 PNG. The FILE is at offset 0. */
int sf__image_open_file(const char *path, FILE **f_out, int *kind);

/* ---- byte reader --------------------------------------------------------------- */
typedef struct sf__bytes {
    FILE *f;              /* NULL for memory */
    const uint8_t *mem;   /* memory data, or the FILE's buffer */
    size_t size, pos;     /* valid bytes in mem, read position */
    uint64_t base;        /* file offset of mem[0] (FILE mode) */
    uint64_t total;       /* total size if known (memory, regular file), else UINT64_MAX */
    uint8_t *buf;         /* FILE buffer */
    size_t cap;
} sf__bytes;

void sf__bytes_mem(sf__bytes *b, const void *data, size_t size);
/* FILE mode with a buffer of cap bytes; SF_ENOMEM. */
int sf__bytes_file(sf__bytes *b, FILE *f, size_t cap);
void sf__bytes_close(sf__bytes *b); /* frees the buffer, not the FILE */
/* Next byte or -1 at end (or on a read error). */
int sf__bytes_getc(sf__bytes *b);
/* Read exactly n bytes into dst; returns the number read (< n at end of data). */
size_t sf__bytes_read(sf__bytes *b, void *dst, size_t n);
uint64_t sf__bytes_tell(const sf__bytes *b);
/* Seek back to an absolute offset (memory or seekable file); SF_EIO. */
int sf__bytes_seek(sf__bytes *b, uint64_t off);

/* ---- PGM/PBM ------------------------------------------------------------------- */
typedef struct sf__pnm {
    int kind; /* 1, 2, 4, 5 (Pn) */
    uint32_t width, height, maxval;
    uint64_t data_offset; /* first raster byte */
    sf__bytes *in;
    size_t row_bytes;     /* binary formats: bytes per raster row */
    uint8_t *raw;         /* row buffer for binary formats */
    uint32_t row;         /* next row to read */
} sf__pnm;

/* Parse the header (magic already checked to start with 'P'). Checks the caps and, when
 * the total size is known, that the raster is present, before anything is allocated. */
int sf__pnm_open(sf__pnm *p, sf__bytes *in);
/* Read the next row as samples (out[width]); SF_EFORMAT on truncation or bad values. */
int sf__pnm_read_row8(sf__pnm *p, uint8_t *out);  /* maxval <= 255 */
int sf__pnm_read_row16(sf__pnm *p, uint16_t *out);
int sf__pnm_rewind(sf__pnm *p);
void sf__pnm_close(sf__pnm *p);
int sf__pnm_load(sf_image_t **out, sf__bytes *in);

/* ---- PNG ----------------------------------------------------------------------- */
int sf__png_is(const uint8_t *head, size_t n);
int sf__png_load_buffer(sf_image_t **out, const uint8_t *data, size_t size);
int sf__png_load_file(sf_image_t **out, FILE *f);
/* Write rows produced by a callback as 8-bit grey (channels 1) or RGB (3), or 16-bit
 * grey; atomically to path. */
typedef void (*sf__png_row_fn)(void *ctx, uint32_t y, uint8_t *row);
int sf__png_write(const char *path, uint32_t width, uint32_t height, int channels, int depth,
                  sf__png_row_fn fn, void *ctx);

/* ---- streaming labeller ---------------------------------------------------------- */
typedef struct sf__frag_rec {
    uint64_t n, sx, sy;
#if defined(__SIZEOF_INT128__)
    unsigned __int128 sxx, syy; /* exact up to the 2^31-pixel cap */
#else
    long double sxx, syy;
#endif
    uint64_t first;      /* raster index of the first pixel */
    uint64_t n_straight, n_diag, n_corner; /* contour pieces (see sf_image.h) */
    uint32_t xmin, xmax, ymin, ymax;
    uint32_t border, gid; /* touches border; global id (label image) */
} sf__frag_rec;

typedef struct sf__labeller sf__labeller;
/* conn = 4 or 8; keep_gids: also write per-pixel global ids into gid_image. */
int sf__labeller_create(sf__labeller **out, uint32_t width, uint32_t height, int conn,
                        uint32_t *gid_image);
/* Feed the next row of foreground flags (width bytes, 0/1). */
int sf__labeller_row(sf__labeller *L, const uint8_t *fg);
/* After the last row: closes every open fragment. */
int sf__labeller_finish(sf__labeller *L);
/* Finished fragment records (unsorted) and their count; ownership stays with L. */
sf__frag_rec *sf__labeller_records(sf__labeller *L, size_t *n_out);
/* Number of global ids handed out (label image resolution), ids are 1..n-1. */
size_t sf__labeller_ngid(const sf__labeller *L);
/* Root global id of a global id (label image resolution). */
uint32_t sf__labeller_gid_root(sf__labeller *L, uint32_t gid);
void sf__labeller_free(sf__labeller *L);

#endif /* SHELLFRAG_SF_IMAGE_INTERNAL_H */
