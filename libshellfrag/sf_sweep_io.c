/* Per-realization results of a sweep: creation from fragments, the checksummed file
 * format (sf_sweep.h), atomic saving, loading with integrity checks, and matching a
 * result against the job of a sweep that should have produced it. */
#include <stdio.h>
#include <stdlib.h>

#include "sf_sweep_internal.h"

sf_sweep_result_t *sf__sweep_result_alloc(uint32_t n)
{
    sf_sweep_result_t *res = calloc(1, sizeof *res);
    if (!res) return NULL;
    size_t m = n ? n : 1;
    res->masses = malloc(m * sizeof *res->masses);
    res->node_counts = malloc(m * sizeof *res->node_counts);
    res->rg = malloc(m * sizeof *res->rg);
    res->shape = malloc(m * sizeof *res->shape);
    if (!res->masses || !res->node_counts || !res->rg || !res->shape) {
        sf_sweep_result_free(res);
        return NULL;
    }
    res->rec.struct_size = sizeof res->rec;
    res->rec.n_fragments = n;
    return res;
}

void sf_sweep_result_free(sf_sweep_result_t *res)
{
    if (!res) return;
    free(res->masses);
    free(res->node_counts);
    free(res->rg);
    free(res->shape);
    free(res);
}

int sf_sweep_result_create(sf_sweep_result_t **out, const sf_sweep_t *sw, uint32_t k, uint32_t r,
                           const sf_frags_t *fr, const sf_sim_t *sim, double wall_seconds)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_create: out is NULL");
    *out = NULL;
    if (!sw || !fr)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_create: %s is NULL", !sw ? "sw" : "fr");
    if (k >= sw->n_values || r >= sw->opts.n_realizations)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_create: (k, r) = (%u, %u), need k < %zu "
                        "and r < %u", k, r, sw->n_values, sw->opts.n_realizations);
    if (!sf__finite(wall_seconds) || wall_seconds < 0)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_create: wall_seconds=%g, need finite "
                        ">= 0", wall_seconds);
    size_t n = 0, n2 = 0, n3 = 0, n4 = 0;
    const double *m = sf_frags_masses(fr, &n);
    const uint32_t *c = sf_frags_node_counts(fr, &n2);
    const double *rg = sf_frags_rg_initial(fr, &n3);
    const double *s = sf_frags_shape(fr, &n4);
    if (!m || !c || !rg || !s || n == 0 || n2 != n || n3 != n || n4 != n ||
        n > SF__SWEEP_MAX_FRAGMENTS)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_create: fragment set has %zu "
                        "fragments, need 1..%u with all arrays", n, SF__SWEEP_MAX_FRAGMENTS);
    sf_sweep_result_t *res = sf__sweep_result_alloc((uint32_t)n);
    if (!res)
        return sf__fail(NULL, SF_ENOMEM, "sf_sweep_result_create: no memory for %zu fragments", n);
    memcpy(res->masses, m, n * sizeof *m);
    memcpy(res->node_counts, c, n * sizeof *c);
    memcpy(res->rg, rg, n * sizeof *rg);
    memcpy(res->shape, s, n * sizeof *s);
    sf_sweep_record *q = &res->rec;
    q->load = sw->opts.load;
    q->n_nodes = (uint32_t)sf_frags_n_nodes(fr);
    q->value_index = k;
    q->realization = r;
    q->seed = sf_sweep_seed(sw->opts.base_seed, k, r);
    q->config_hash = sw->hash;
    q->job_key = sf__sweep_job_key(sw, k, r);
    q->steps = sim ? sf_sim_steps(sim) : 0;
    q->n_broken = sim ? (uint64_t)sf_sim_n_broken(sim) : 0;
    q->value = sw->values[k];
    q->control = sw->controls[k];
    q->sim_time = sim ? sf_sim_time(sim) : 0;
    q->wall_seconds = wall_seconds;
    q->lib_version = sf_version_number();
    *out = res;
    return SF_OK;
}

int sf_sweep_result_info(const sf_sweep_result_t *res, sf_sweep_record *rec)
{
    if (!res || !rec)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_info: %s is NULL", !res ? "res" : "rec");
    if (rec->struct_size != sizeof *rec)
        return sf__fail(NULL, SF_EVERSION, "sf_sweep_result_info: struct_size=%u, need %zu",
                        rec->struct_size, sizeof *rec);
    *rec = res->rec;
    return SF_OK;
}

#define BORROW(name, type, field)                                          \
    const type *sf_sweep_result_##name(const sf_sweep_result_t *res, size_t *n_out) \
    {                                                                      \
        if (n_out) *n_out = res ? res->rec.n_fragments : 0;                \
        return res ? res->field : NULL;                                    \
    }
BORROW(masses, double, masses)
BORROW(node_counts, uint32_t, node_counts)
BORROW(rg, double, rg)
BORROW(shape, double, shape)
#undef BORROW

/* ---- encoding: explicit little-endian, independent of the host ---- */

/* Cursor forms of the shared little-endian codecs: each advances the pointer. */
static unsigned char *put_u32(unsigned char *p, uint32_t v)
{
    sf__le_put_u32(p, v);
    return p + 4;
}
static unsigned char *put_u64(unsigned char *p, uint64_t v)
{
    sf__le_put_u64(p, v);
    return p + 8;
}
static unsigned char *put_f64(unsigned char *p, double x)
{
    sf__le_put_f64(p, x);
    return p + 8;
}
static uint32_t get_u32(const unsigned char **p)
{
    uint32_t v = sf__le_get_u32(*p);
    *p += 4;
    return v;
}
static uint64_t get_u64(const unsigned char **p)
{
    uint64_t v = sf__le_get_u64(*p);
    *p += 8;
    return v;
}
static double get_f64(const unsigned char **p)
{
    double x = sf__le_get_f64(*p);
    *p += 8;
    return x;
}

static size_t file_bytes(uint32_t n)
{
    return SF__SWEEP_HEADER + (size_t)SF__SWEEP_PER_FRAGMENT * n + 8;
}

static void encode(const sf_sweep_result_t *res, unsigned char *b)
{
    const sf_sweep_record *q = &res->rec;
    uint32_t n = q->n_fragments;
    unsigned char *p = b;
    memcpy(p, SF__SWEEP_MAGIC, 8);
    p += 8;
    p = put_u32(p, SF__SWEEP_VERSION);
    p = put_u32(p, SF__SWEEP_HEADER);
    p = put_u64(p, q->config_hash);
    p = put_u64(p, q->job_key);
    p = put_u32(p, (uint32_t)q->load);
    p = put_u32(p, q->n_nodes);
    p = put_u32(p, q->value_index);
    p = put_u32(p, q->realization);
    p = put_u64(p, q->seed);
    p = put_f64(p, q->value);
    p = put_f64(p, q->control);
    p = put_u64(p, q->steps);
    p = put_u64(p, q->n_broken);
    p = put_f64(p, q->sim_time);
    p = put_f64(p, q->wall_seconds);
    p = put_u32(p, n);
    p = put_u32(p, q->lib_version);
    p = put_u64(p, (uint64_t)SF__SWEEP_PER_FRAGMENT * n);
    for (uint32_t i = 0; i < n; i++) p = put_f64(p, res->masses[i]);
    for (uint32_t i = 0; i < n; i++) p = put_u32(p, res->node_counts[i]);
    for (uint32_t i = 0; i < n; i++) p = put_f64(p, res->rg[i]);
    for (uint32_t i = 0; i < n; i++) p = put_f64(p, res->shape[i]);
    put_u64(p, sf__fnv1a64(SF__FNV1A64_OFFSET, b, (size_t)(p - b)));
}


typedef struct {
    const unsigned char *b;
    size_t n;
} bytes_ctx;

static int write_bytes(FILE *f, const void *ctx)
{
    const bytes_ctx *c = ctx;
    return fwrite(c->b, 1, c->n, f) == c->n ? SF_OK : SF_EIO;
}

int sf_sweep_result_save(const sf_sweep_result_t *res, const char *path)
{
    if (!res || !path)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_save: %s is NULL", !res ? "res" : "path");
    size_t n = file_bytes(res->rec.n_fragments);
    unsigned char *b = malloc(n);
    if (!b) return sf__fail(NULL, SF_ENOMEM, "sf_sweep_result_save: no memory for %zu bytes", n);
    encode(res, b);
    bytes_ctx c = {b, n};
    int rc = sf__atomic_write(path, write_bytes, &c, NULL, "sf_sweep_result_save");
    free(b);
    return rc;
}

/* ---- loading ---- */

static int bad(const char *what) { return sf__fail(NULL, SF_EFORMAT, "sweep result: %s", what); }

static int check_content(const sf_sweep_result_t *res)
{
    const sf_sweep_record *q = &res->rec;
    char msg[160];
    if (q->load != SF_SWEEP_IMPACT && q->load != SF_SWEEP_PRESSURE)
        return sf__fail(NULL, SF_EFORMAT, "sweep result: load=%d, need 0 or 1", (int)q->load);
    if (q->n_fragments == 0) return bad("no fragments");
    if (!sf__finite(q->value) || q->value < 0 || !sf__finite(q->control) ||
        !sf__finite(q->sim_time) || !sf__finite(q->wall_seconds))
        return bad("non-finite or negative value, control or time");
    uint64_t nodes = 0;
    double total = 0;
    for (uint32_t i = 0; i < q->n_fragments; i++) {
        if (!sf__finite(res->masses[i]) || res->masses[i] < 0 || !sf__finite(res->rg[i]) ||
            res->rg[i] < 0 || !sf__finite(res->shape[i]) || res->shape[i] < 0 ||
            res->node_counts[i] == 0) {
            snprintf(msg, sizeof msg, "fragment %u has a bad mass, R_g, S or node count", i);
            return bad(msg);
        }
        nodes += res->node_counts[i];
        total += res->masses[i];
    }
    if (nodes != q->n_nodes) {
        snprintf(msg, sizeof msg, "fragments hold %llu nodes, header says %u",
                 (unsigned long long)nodes, q->n_nodes);
        return bad(msg);
    }
    if (!(total > 0)) return bad("total mass is not positive");
    return SF_OK;
}

int sf_sweep_result_load_buffer(sf_sweep_result_t **out, const void *data, size_t size)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_load_buffer: out is NULL");
    *out = NULL;
    if (!data) return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_load_buffer: data is NULL");
    const unsigned char *b = data, *p = b;
    if (size < 16)
        return sf__fail(NULL, SF_EFORMAT, "sweep result: %zu bytes, truncated (header needs %u)",
                        size, SF__SWEEP_HEADER);
    if (memcmp(b, SF__SWEEP_MAGIC, 8) != 0) return bad("bad magic, not a sweep result file");
    p += 8;
    uint32_t version = get_u32(&p), header = get_u32(&p);
    if (version != SF__SWEEP_VERSION || header != SF__SWEEP_HEADER)
        return sf__fail(NULL, SF_EFORMAT, "sweep result: version %u with a %u-byte header, need "
                        "version %u (%u bytes)", version, header, SF__SWEEP_VERSION,
                        SF__SWEEP_HEADER);
    if (size < SF__SWEEP_HEADER + 8)
        return sf__fail(NULL, SF_EFORMAT, "sweep result: %zu bytes, truncated (need at least %u)",
                        size, SF__SWEEP_HEADER + 8);
    const unsigned char *t = b + SF__SWEEP_HEADER - 16;
    uint32_t n = get_u32(&t);
    (void)get_u32(&t);
    uint64_t payload = get_u64(&t);
    if (n > SF__SWEEP_MAX_FRAGMENTS || payload != (uint64_t)SF__SWEEP_PER_FRAGMENT * n)
        return sf__fail(NULL, SF_EFORMAT, "sweep result: %u fragments with %llu payload bytes, "
                        "need %u bytes per fragment", n, (unsigned long long)payload,
                        SF__SWEEP_PER_FRAGMENT);
    size_t want = file_bytes(n);
    if (size != want)
        return sf__fail(NULL, SF_EFORMAT, "sweep result: %zu bytes, need %zu (%s)", size, want,
                        size < want ? "truncated" : "trailing bytes");
    const unsigned char *c = b + want - 8;
    if (get_u64(&c) != sf__fnv1a64(SF__FNV1A64_OFFSET, b, want - 8))
        return bad("checksum mismatch (corrupted)");
    sf_sweep_result_t *res = sf__sweep_result_alloc(n);
    if (!res) return sf__fail(NULL, SF_ENOMEM, "sweep result: no memory for %u fragments", n);
    sf_sweep_record *q = &res->rec;
    q->config_hash = get_u64(&p);
    q->job_key = get_u64(&p);
    q->load = (int32_t)get_u32(&p);
    q->n_nodes = get_u32(&p);
    q->value_index = get_u32(&p);
    q->realization = get_u32(&p);
    q->seed = get_u64(&p);
    q->value = get_f64(&p);
    q->control = get_f64(&p);
    q->steps = get_u64(&p);
    q->n_broken = get_u64(&p);
    q->sim_time = get_f64(&p);
    q->wall_seconds = get_f64(&p);
    q->n_fragments = get_u32(&p);
    q->lib_version = get_u32(&p);
    p += 8; /* payload bytes, checked above */
    for (uint32_t i = 0; i < n; i++) res->masses[i] = get_f64(&p);
    for (uint32_t i = 0; i < n; i++) res->node_counts[i] = get_u32(&p);
    for (uint32_t i = 0; i < n; i++) res->rg[i] = get_f64(&p);
    for (uint32_t i = 0; i < n; i++) res->shape[i] = get_f64(&p);
    int rc = check_content(res);
    if (rc) {
        sf_sweep_result_free(res);
        return rc;
    }
    *out = res;
    return SF_OK;
}

int sf_sweep_result_load(sf_sweep_result_t **out, const char *path)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_load: out is NULL");
    *out = NULL;
    if (!path) return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_load: path is NULL");
    unsigned char *b;
    size_t size;
    /* The largest valid file holds one fragment per node of a uint32 mesh. */
    int rc = sf__read_file(path, file_bytes(SF__SWEEP_MAX_FRAGMENTS), "result file",
                           SF_ENOTFOUND, "sf_sweep_result_load", &b, &size);
    if (rc) return rc;
    rc = sf_sweep_result_load_buffer(out, b, size);
    if (rc == SF_EFORMAT) {
        char msg[SF__ERRMSG_LEN];
        snprintf(msg, sizeof msg, "%s", sf_last_error());
        rc = sf__fail(NULL, SF_EFORMAT, "'%s': %s", path, msg);
    }
    free(b);
    return rc;
}

int32_t sf_sweep_result_match(const sf_sweep_t *sw, const sf_sweep_result_t *res, uint32_t k,
                              uint32_t r)
{
    if (!sw || !res || k >= sw->n_values || r >= sw->opts.n_realizations)
        return SF_SWEEP_FILE_FOREIGN;
    const sf_sweep_record *q = &res->rec;
    int same = q->config_hash == sw->hash && q->load == sw->opts.load && q->value_index == k &&
               q->realization == r && q->seed == sf_sweep_seed(sw->opts.base_seed, k, r) &&
               q->value == sw->values[k] && q->control == sw->controls[k] &&
               q->job_key == sf__sweep_job_key(sw, k, r);
    return same ? SF_SWEEP_FILE_OK : SF_SWEEP_FILE_FOREIGN;
}

int sf_sweep_result_add(const sf_sweep_t *sw, const sf_sweep_result_t *res, sf_ensemble_t *ens)
{
    if (!sw || !res || !ens)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_add: %s is NULL",
                        !sw ? "sw" : !res ? "res" : "ens");
    const sf_sweep_record *q = &res->rec;
    if (sf_sweep_result_match(sw, res, q->value_index, q->realization) != SF_SWEEP_FILE_OK)
        return sf__fail(NULL, SF_EINVAL, "sf_sweep_result_add: result (k=%u, r=%u, hash "
                        "%016llx) is not a job of this sweep (hash %016llx)", q->value_index,
                        q->realization, (unsigned long long)q->config_hash,
                        (unsigned long long)sw->hash);
    return sf_ensemble_add_arrays(ens, q->control, q->realization, q->n_fragments, res->masses,
                                  res->node_counts, res->rg, res->shape);
}
