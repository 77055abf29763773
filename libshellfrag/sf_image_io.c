/*
 * Byte reader over a memory buffer or a FILE (one code path for loading and streaming
 * PGM). Files are written through sf__atomic_write (sf_file.c).
 */
#include <errno.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "sf_image_internal.h"

void sf__bytes_mem(sf__bytes *b, const void *data, size_t size)
{
    memset(b, 0, sizeof *b);
    b->mem = data;
    b->size = size;
    b->total = size;
}

int sf__bytes_file(sf__bytes *b, FILE *f, size_t cap)
{
    memset(b, 0, sizeof *b);
    b->f = f;
    b->buf = malloc(cap);
    if (!b->buf) return sf__fail(NULL, SF_ENOMEM, "file buffer of %zu bytes", cap);
    b->cap = cap;
    b->mem = b->buf;
    b->total = UINT64_MAX;
    struct stat st;
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode)) {
        off_t pos = ftello(f);
        b->base = pos > 0 ? (uint64_t)pos : 0;
        b->total = (uint64_t)st.st_size;
    }
    return SF_OK;
}

void sf__bytes_close(sf__bytes *b)
{
    free(b->buf);
    b->buf = NULL;
    b->mem = NULL;
}

static int refill(sf__bytes *b)
{
    if (!b->f) return 0;
    b->base += b->size;
    b->size = fread(b->buf, 1, b->cap, b->f);
    b->pos = 0;
    return b->size > 0;
}

int sf__bytes_getc(sf__bytes *b)
{
    if (b->pos >= b->size && !refill(b)) return -1;
    return b->mem[b->pos++];
}

size_t sf__bytes_read(sf__bytes *b, void *dst, size_t n)
{
    uint8_t *d = dst;
    size_t got = 0;
    while (got < n) {
        if (b->pos >= b->size && !refill(b)) break;
        size_t k = b->size - b->pos;
        if (k > n - got) k = n - got;
        memcpy(d + got, b->mem + b->pos, k);
        b->pos += k;
        got += k;
    }
    return got;
}

uint64_t sf__bytes_tell(const sf__bytes *b) { return b->base + b->pos; }

int sf__bytes_seek(sf__bytes *b, uint64_t off)
{
    if (!b->f) {
        if (off > b->size) return sf__fail(NULL, SF_EIO, "seek to %llu beyond %zu bytes",
                                           (unsigned long long)off, b->size);
        b->pos = (size_t)off;
        return SF_OK;
    }
    if (off >= b->base && off <= b->base + b->size) {
        b->pos = (size_t)(off - b->base);
        return SF_OK;
    }
    if (fseeko(b->f, (off_t)off, SEEK_SET) != 0)
        return sf__fail(NULL, SF_EIO, "cannot seek in the image file (a pipe?): %s",
                        strerror(errno));
    b->base = off;
    b->size = b->pos = 0;
    return SF_OK;
}
