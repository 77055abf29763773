/* CSV tables with a comment line and a header line, written atomically (sf_file.c). */
#include <stdio.h>
#include <stdlib.h>

#include "sf_stats_internal.h"

typedef struct csv_table {
    const char *comment, *columns;
    const double *data;
    size_t n_rows, n_cols;
} csv_table;

static int csv_body(FILE *f, const void *ctx)
{
    const csv_table *t = ctx;
    fprintf(f, "# %s\n%s\n", t->comment ? t->comment : "libshellfrag table", t->columns);
    for (size_t r = 0; r < t->n_rows && !ferror(f); r++)
        for (size_t c = 0; c < t->n_cols; c++)
            fprintf(f, "%.17g%c", t->data[r * t->n_cols + c], c + 1 < t->n_cols ? ',' : '\n');
    return SF_OK; /* a failed write shows in ferror(f) */
}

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
    csv_table t = {comment, columns, data, n_rows, n_cols};
    return sf__atomic_write(path, csv_body, &t, NULL, "sf_stats_write_csv");
}
