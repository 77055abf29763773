/*
 * Byte reader over a memory buffer or a FILE (one code path for loading and streaming
 * PGM), and atomic file writes (temporary file + rename) for the image module.
 */
#include <errno.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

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

int sf__atomic_open(const char *path, FILE **f_out, char **tmp_out)
{
    *f_out = NULL;
    *tmp_out = NULL;
    size_t n = strlen(path);
    char *tmp = malloc(n + 16);
    if (!tmp) return sf__fail(NULL, SF_ENOMEM, "temporary file name");
    memcpy(tmp, path, n);
    memcpy(tmp + n, ".tmp.XXXXXX", 12);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        int e = errno;
        free(tmp);
        return sf__fail(NULL, SF_EIO, "cannot create a temporary file next to '%s': %s", path,
                        strerror(e));
    }
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        int e = errno;
        close(fd);
        unlink(tmp);
        free(tmp);
        return sf__fail(NULL, SF_EIO, "cannot open '%s': %s", path, strerror(e));
    }
    *f_out = f;
    *tmp_out = tmp;
    return SF_OK;
}

int sf__atomic_close(FILE *f, char *tmp, const char *path, int ok)
{
    int rc = SF_OK;
    if (ok && (ferror(f) || fflush(f) != 0))
        rc = sf__fail(NULL, SF_EIO, "write error on '%s': %s", path, strerror(errno));
    /* mkstemp creates 0600; give the file the usual permissions (no umask games: that
     * would change process-wide state) */
    if (ok && !rc) (void)fchmod(fileno(f), 0644);
    if (fclose(f) != 0 && ok && !rc)
        rc = sf__fail(NULL, SF_EIO, "cannot close '%s': %s", path, strerror(errno));
    if (ok && !rc) {
        if (rename(tmp, path) != 0)
            rc = sf__fail(NULL, SF_EIO, "cannot rename onto '%s': %s", path, strerror(errno));
    }
    if (!ok || rc) unlink(tmp);
    free(tmp);
    return ok ? rc : SF_OK;
}
