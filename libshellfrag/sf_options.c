/* Size-versioned options structs (STYLE.md C7): shared checks for every module. */
#include "sf_internal.h"

static int check_size(size_t size, size_t v1_size, size_t cur_size, const char *what)
{
    if (size < v1_size || size > cur_size)
        return sf__fail(NULL, SF_EVERSION, "%s struct_size=%zu unsupported, need %zu..%zu", what,
                        size, v1_size, cur_size);
    return SF_OK;
}

int sf__options_default(void *dst, size_t size, size_t v1_size, size_t cur_size,
                        const void *defaults, const char *what)
{
    if (!dst) return sf__fail(NULL, SF_EINVAL, "%s: options pointer is NULL", what);
    int rc = check_size(size, v1_size, cur_size, what);
    if (rc) return rc;
    memcpy(dst, defaults, size);
    uint32_t s = (uint32_t)size;
    memcpy(dst, &s, sizeof s); /* struct_size is the first member of every options struct */
    return SF_OK;
}

int sf__options_load(void *out, const void *user, size_t v1_size, size_t cur_size,
                     const void *defaults, const char *what)
{
    memcpy(out, defaults, cur_size);
    if (!user) return SF_OK;
    uint32_t s;
    memcpy(&s, user, sizeof s);
    int rc = check_size(s, v1_size, cur_size, what);
    if (rc) return rc;
    memcpy(out, user, s);
    uint32_t full = (uint32_t)cur_size;
    memcpy(out, &full, sizeof full);
    return SF_OK;
}
