/* Whole-file I/O shared by every module. Writes are atomic: the content goes to a new
 * temporary file in the target's directory, is flushed to disk, and is renamed over the
 * target only if every step succeeded, so a failed write leaves the old file untouched
 * and no temporary behind. Reads of the binary formats load a bounded regular file. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "sf_internal.h"

/* ".tmp." + pid (at most 20 digits) + "." + 8 hex digits + NUL, with room to spare */
#define TEMP_SUFFIX_MAX 48
#define TEMP_ATTEMPTS 100

/* Create "<path>.tmp.<pid>.<8 hex>" with O_EXCL, so that a clash with another process or
 * thread writing the same target is a retry, never a shared file. The name is salted
 * with the clock, the pid and the address of the caller's buffer (no global counter:
 * the library keeps no mutable global state). Mode 0666 lets the process umask apply as
 * for any new file (mkstemp would force 0600). Returns the descriptor or -1 (errno). */
static int open_temp(const char *path, char *tmp, size_t cap)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t salt = sf__mix64(((uint64_t)ts.tv_sec << 30) ^ (uint64_t)ts.tv_nsec ^
                              ((uint64_t)getpid() << 40) ^ (uint64_t)(uintptr_t)tmp);
    for (unsigned k = 0; k < TEMP_ATTEMPTS; k++) {
        snprintf(tmp, cap, "%s.tmp.%ld.%08llx", path, (long)getpid(),
                 (unsigned long long)(sf__mix64(salt + k) & 0xffffffffULL));
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    return -1; /* errno is EEXIST */
}

/* fsync, except on file systems that cannot sync (nothing more can be done there). */
static int sync_fd(int fd)
{
    if (fsync(fd) == 0) return 0;
    return errno == EINVAL || errno == ENOTSUP ? 0 : -1;
}

int sf__atomic_write(const char *path, sf__write_body_fn body, const void *ctx,
                     char *handle_errbuf, const char *what)
{
    const char *pre = what ? what : "", *sep = what ? ": " : "";
    if (!path || !body)
        return sf__fail(handle_errbuf, SF_EINVAL, "%s%snull %s", pre, sep,
                        !path ? "path" : "writer");
    size_t cap = strlen(path) + TEMP_SUFFIX_MAX;
    char *tmp = malloc(cap);
    if (!tmp)
        return sf__fail(handle_errbuf, SF_ENOMEM, "%s%sno memory for a temporary name beside "
                        "'%s'", pre, sep, path);
    int fd = open_temp(path, tmp, cap);
    if (fd < 0) {
        int e = errno;
        free(tmp);
        return sf__fail(handle_errbuf, SF_EIO, "%s%scannot create a temporary file beside "
                        "'%s': %s", pre, sep, path, strerror(e));
    }
    FILE *f = fdopen(fd, "wb");
    if (!f) {
        int e = errno;
        close(fd);
        unlink(tmp);
        free(tmp);
        return sf__fail(handle_errbuf, SF_EIO, "%s%scannot open a stream for '%s': %s", pre,
                        sep, path, strerror(e));
    }
    /* A failed write inside the body shows as the stream's error flag (a short fwrite
     * always sets it), whatever the body returns; any other failure of the body is its
     * own, with its own message. */
    errno = 0;
    int rc = body(f, ctx);
    int e = errno;
    int io = ferror(f) != 0;
    if (!rc && !io && (fflush(f) != 0 || sync_fd(fileno(f)) != 0)) {
        e = errno;
        io = 1;
    }
    if (fclose(f) != 0 && !rc && !io) {
        e = errno;
        io = 1;
    }
    if (!rc && !io && rename(tmp, path) != 0) {
        e = errno;
        io = 1;
    }
    if (rc || io) {
        unlink(tmp);
        free(tmp);
        if (io)
            return sf__fail(handle_errbuf, SF_EIO, "%s%swriting '%s' failed: %s", pre, sep,
                            path, e ? strerror(e) : "write error");
        /* the body's message reached the thread slot only: give the handle its copy */
        if (handle_errbuf) snprintf(handle_errbuf, SF__ERRMSG_LEN, "%s", sf_last_error());
        return rc;
    }
    free(tmp);
    return SF_OK;
}

int sf__read_file(const char *path, uint64_t max_size, const char *kind, int missing_code,
                  const char *what, unsigned char **buf_out, size_t *size_out)
{
    *buf_out = NULL;
    *size_out = 0;
    FILE *f = fopen(path, "rb");
    if (!f) {
        int e = errno;
        return sf__fail(NULL, e == ENOENT ? missing_code : SF_EIO, "%s: cannot open '%s': %s",
                        what, path, strerror(e));
    }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        return sf__fail(NULL, SF_EIO, "%s: '%s' is not a regular file", what, path);
    }
    /* refuse before allocating: a huge or hostile file must not exhaust memory */
    if ((uint64_t)st.st_size > max_size) {
        fclose(f);
        return sf__fail(NULL, SF_EFORMAT, "%s: '%s' has %lld bytes, more than any %s", what,
                        path, (long long)st.st_size, kind);
    }
    size_t size = (size_t)st.st_size;
    unsigned char *buf = malloc(size ? size : 1);
    if (!buf) {
        fclose(f);
        return sf__fail(NULL, SF_ENOMEM, "%s: no memory for %zu bytes", what, size);
    }
    size_t got = fread(buf, 1, size, f);
    int e = ferror(f) ? errno : 0;
    fclose(f);
    if (got != size) {
        free(buf);
        return sf__fail(NULL, SF_EIO, "%s: reading '%s' failed: %s", what, path,
                        e ? strerror(e) : "the file shrank while being read");
    }
    *buf_out = buf;
    *size_out = size;
    return SF_OK;
}
