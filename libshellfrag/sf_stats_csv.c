/* CSV tables with a comment line and a header line; atomic temp + rename. */
#include <stdio.h>
#include <stdlib.h>

#include "sf_stats_internal.h"

int sf_stats_write_csv(const char *path, const char *comment, const char *columns,
                       const double *data, size_t n_rows, size_t n_cols)
{
    if (!path || !columns || (!data && n_rows > 0))
        return sf__fail(NULL, SF_EINVAL, "sf_stats_write_csv: NULL %s",
                        !path ? "path" : !columns ? "columns" : "data");
    size_t names = 1;
    for (const char *p = columns; *p; p++) {
        if (*p == ',') names++;
        if (*p == '\n' || *p == '\r')
            return sf__fail(NULL, SF_EINVAL, "columns contain a line break, need one line");
    }
    if (n_cols == 0 || names != n_cols)
        return sf__fail(NULL, SF_EINVAL, "columns name %zu fields, n_cols=%zu, need equal and >= 1",
                        names, n_cols);
    if (comment && strpbrk(comment, "\r\n"))
        return sf__fail(NULL, SF_EINVAL, "comment contains a line break, need one line");
    size_t len = strlen(path);
    char *tmp = malloc(len + 8);
    if (!tmp) return sf__fail(NULL, SF_ENOMEM, "temporary path for %s", path);
    snprintf(tmp, len + 8, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        free(tmp);
        return sf__fail(NULL, SF_EIO, "cannot open %s for writing", path);
    }
    fprintf(f, "# %s\n%s\n", comment ? comment : "libshellfrag table", columns);
    for (size_t r = 0; r < n_rows; r++)
        for (size_t c = 0; c < n_cols; c++)
            fprintf(f, "%.17g%c", data[r * n_cols + c], c + 1 < n_cols ? ',' : '\n');
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        free(tmp);
        return sf__fail(NULL, SF_EIO, "writing %s failed", path);
    }
    free(tmp);
    return SF_OK;
}
