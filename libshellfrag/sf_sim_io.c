/* Simulation files: checkpoint/restart (versioned binary with checksum, atomic write)
 * and ParaView output (.vtp snapshots, .pvd collection, CSV time series). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

#include "sf_sim_internal.h"

#define CKPT_MAGIC "SFSIMCKP"
/* 2: the triangles (and their on flags) in the order of their lowest vertex
 * (sf_sim_build.c); a version 1 file's flags would land on other triangles */
#define CKPT_VERSION 2u
#define CKPT_HEADER 32 /* magic 8, version 4, reserved 4, payload size 8, checksum 8 */

/* ---- growable write buffer ----------------------------------------------------- */
typedef struct wbuf { uint8_t *p; size_t n, cap; int bad; } wbuf;
static void put(wbuf *b, const void *src, size_t n)
{
    if (b->bad) return;
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->n + n) cap *= 2;
        uint8_t *q = realloc(b->p, cap);
        if (!q) { b->bad = 1; return; }
        b->p = q;
        b->cap = cap;
    }
    if (n) memcpy(b->p + b->n, src, n);
    b->n += n;
}
static void put_u32(wbuf *b, uint32_t v) { put(b, &v, 4); }
static void put_u64(wbuf *b, uint64_t v) { put(b, &v, 8); }
static void put_f64(wbuf *b, double v) { put(b, &v, 8); }

/* ---- bounds-checked reader ----------------------------------------------------- */
typedef struct rbuf { const uint8_t *p; size_t left; int bad; } rbuf;
static const void *get(rbuf *r, size_t n)
{
    if (r->bad || n > r->left) { r->bad = 1; return NULL; }
    const void *q = r->p;
    r->p += n;
    r->left -= n;
    return q;
}
static uint32_t get_u32(rbuf *r) { uint32_t v = 0; const void *q = get(r, 4); if (q) memcpy(&v, q, 4); return v; }
static uint64_t get_u64(rbuf *r) { uint64_t v = 0; const void *q = get(r, 8); if (q) memcpy(&v, q, 8); return v; }
static double get_f64(rbuf *r) { double v = 0; const void *q = get(r, 8); if (q) memcpy(&v, q, 8); return v; }
static int get_arr(rbuf *r, void *dst, size_t count, size_t size)
{
    if (count && size > SIZE_MAX / count) { r->bad = 1; return -1; }
    const void *q = get(r, count * size);
    if (!q) return -1;
    if (count) memcpy(dst, q, count * size);
    return 0;
}

/* Write two byte ranges to path atomically (sf_file.c); messages also go to err. */
typedef struct two_ranges { const void *a, *b; size_t na, nb; } two_ranges;
static int two_ranges_body(FILE *fp, const void *ctx)
{
    const two_ranges *t = ctx;
    fwrite(t->a, 1, t->na, fp);
    if (t->nb) fwrite(t->b, 1, t->nb, fp);
    return SF_OK; /* a failed write shows in ferror(fp) */
}
static int write_atomic(char *err, const char *path, const void *a, size_t na, const void *b,
                        size_t nb)
{
    two_ranges t = {a, b, na, nb};
    return sf__atomic_write(path, two_ranges_body, &t, err, NULL);
}

int sf_sim_save(const sf_sim_t *s, const char *path)
{
    if (!s || !path) return sf__fail(NULL, SF_EINVAL, "sf_sim_save: NULL argument");
    if (s->diverged)
        return sf__fail(NULL, SF_ESTATE, "sf_sim_save: the state diverged at step %llu",
                        (unsigned long long)s->steps);
    wbuf b = {0};
    sf_sim_options o = s->opt;
    o.radius = s->radius;
    put_u32(&b, (uint32_t)sizeof o);
    put(&b, &o, sizeof o);
    put_u32(&b, s->n); put_u32(&b, s->ne); put_u32(&b, s->nt); put_u32(&b, s->nh);
    put(&b, s->x0, sizeof(double) * 3 * s->n);
    put(&b, s->m, sizeof(double) * s->n);
    for (uint32_t e = 0; e < s->ne; e++) {
        uint32_t q = s->int_of[e];
        put_u32(&b, SF_SI(s, q));
        put_u32(&b, s->sp[q].j);
    }
    for (uint32_t e = 0; e < s->ne; e++) put_f64(&b, SF_SL0(s, s->int_of[e]));
    for (uint32_t e = 0; e < s->ne; e++) put_f64(&b, s->k0[s->int_of[e]]);
    for (uint32_t e = 0; e < s->ne; e++) put_f64(&b, sf__sim_eps(s, s->int_of[e]));
    if (s->nt) put(&b, s->tri, sizeof(uint32_t) * 3 * s->nt);
    /* dynamic state */
    put_f64(&b, s->t); put_f64(&b, s->dt); put_f64(&b, s->t_last_break); put_f64(&b, s->e_input);
    put_f64(&b, s->w_press); put_f64(&b, s->e_broken); put_f64(&b, s->z_wall);
    put_u64(&b, s->steps); put_u64(&b, s->n_broken);
    put(&b, s->xpub, sizeof(double) * 3 * s->n); /* published: s->x as [n][3] */
    put(&b, s->v, sizeof(double) * 3 * s->n);
    for (uint32_t i = 0; i < s->n; i++) put(&b, s->f + 4 * (size_t)i, sizeof(double) * 3);
    for (uint32_t i = 0; i < s->n; i++) put_f64(&b, s->dloss ? s->dloss[i] : 0.0);
    if (s->fd)
        for (uint32_t i = 0; i < s->n; i++) put(&b, s->fd + 4 * (size_t)i, sizeof(double) * 3);
    put(&b, s->broken, s->ne);
    if (s->nt) put(&b, s->tri_on, s->nt);
    if (s->nh) put(&b, s->h_on, s->nh);
    put_u64(&b, (uint64_t)s->n_log);
    for (size_t k = 0; k < s->n_log; k++) {
        const sf_sim_break e = sf__sim_log_get(s, k);
        put(&b, &e, sizeof e);
    }
    if (b.bad) { free(b.p); return sf__fail(NULL, SF_ENOMEM, "sf_sim_save: out of memory"); }
    uint8_t hdr[CKPT_HEADER];
    memcpy(hdr, CKPT_MAGIC, 8);
    uint32_t ver = CKPT_VERSION, res = 0;
    uint64_t len = b.n, sum = sf__fnv1a64(SF__FNV1A64_OFFSET, b.p, b.n);
    memcpy(hdr + 8, &ver, 4);
    memcpy(hdr + 12, &res, 4);
    memcpy(hdr + 16, &len, 8);
    memcpy(hdr + 24, &sum, 8);
    int rc = write_atomic(NULL, path, hdr, sizeof hdr, b.p, b.n);
    free(b.p);
    return rc;
}

#define BAD(...) do { rc = sf__fail(NULL, SF_EFORMAT, __VA_ARGS__); goto done; } while (0)

int sf_sim_load_buffer(sf_sim_t **out, const void *data, size_t size)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sim_load_buffer: out is NULL");
    *out = NULL;
    if (!data) return sf__fail(NULL, SF_EINVAL, "sf_sim_load_buffer: data is NULL");
    const uint8_t *p = data;
    if (size < CKPT_HEADER) return sf__fail(NULL, SF_EFORMAT, "checkpoint: %zu bytes, need >= %d", size, CKPT_HEADER);
    if (memcmp(p, CKPT_MAGIC, 8) != 0) return sf__fail(NULL, SF_EFORMAT, "checkpoint: bad magic");
    uint32_t ver;
    uint64_t len, sum;
    memcpy(&ver, p + 8, 4);
    memcpy(&len, p + 16, 8);
    memcpy(&sum, p + 24, 8);
    if (ver != CKPT_VERSION)
        return sf__fail(NULL, SF_EFORMAT, "checkpoint: version %u, need %u", ver, CKPT_VERSION);
    if (len != size - CKPT_HEADER)
        return sf__fail(NULL, SF_EFORMAT, "checkpoint: payload %llu bytes, file holds %zu (truncated?)",
                        (unsigned long long)len, size - CKPT_HEADER);
    if (sf__fnv1a64(SF__FNV1A64_OFFSET, p + CKPT_HEADER, len) != sum)
        return sf__fail(NULL, SF_EFORMAT, "checkpoint: checksum mismatch (corrupted)");
    rbuf r = {p + CKPT_HEADER, (size_t)len, 0};
    int rc = SF_OK;
    sf_sim_t *s = NULL;
    double *x0 = NULL, *m = NULL, *l0 = NULL, *k = NULL, *eps = NULL;
    uint32_t *spr = NULL, *tri = NULL;
    sf_sim_options o;
    if (get_u32(&r) != sizeof o || get_arr(&r, &o, 1, sizeof o)) BAD("checkpoint: options size mismatch");
    uint32_t n = get_u32(&r), ne = get_u32(&r), nt = get_u32(&r), nh = get_u32(&r);
    if (r.bad || n < 2 || ne < 1 || n > r.left / 32 || ne > r.left / 33 || nt > r.left / 12)
        BAD("checkpoint: counts n=%u springs=%u triangles=%u do not fit the file", n, ne, nt);
    x0 = malloc(sizeof *x0 * 3 * n); m = malloc(sizeof *m * n); spr = malloc(sizeof *spr * 2 * ne);
    l0 = malloc(sizeof *l0 * ne); k = malloc(sizeof *k * ne); eps = malloc(sizeof *eps * ne);
    tri = malloc(sizeof *tri * 3 * (nt ? nt : 1));
    if (!x0 || !m || !spr || !l0 || !k || !eps || !tri) { rc = sf__fail(NULL, SF_ENOMEM, "checkpoint: out of memory"); goto done; }
    get_arr(&r, x0, 3 * (size_t)n, 8); get_arr(&r, m, n, 8); get_arr(&r, spr, 2 * (size_t)ne, 4);
    get_arr(&r, l0, ne, 8); get_arr(&r, k, ne, 8); get_arr(&r, eps, ne, 8);
    if (nt) get_arr(&r, tri, 3 * (size_t)nt, 4);
    if (r.bad) BAD("checkpoint: truncated network");
    sf_sim_network net = {.struct_size = sizeof net, .n_nodes = n, .n_springs = ne,
                          .n_triangles = nt, .positions = x0, .masses = m, .springs = spr,
                          .rest_lengths = l0, .stiffness = k, .thresholds = eps,
                          .triangles = nt ? tri : NULL};
    rc = sf_sim_create_network(&s, &net, &o);
    if (rc) BAD("checkpoint: stored network or options invalid: %s", sf_last_error());
    if (s->nh != nh) BAD("checkpoint: %u hinges stored, network has %u", nh, s->nh);
    s->t = get_f64(&r); double dt = get_f64(&r); s->t_last_break = get_f64(&r);
    s->e_input = get_f64(&r); s->w_press = get_f64(&r); s->e_broken = get_f64(&r);
    s->z_wall = get_f64(&r);
    s->steps = get_u64(&r);
    uint64_t nb = get_u64(&r);
    get_arr(&r, s->xpub, 3 * (size_t)n, 8); get_arr(&r, s->v, 3 * (size_t)n, 8);
    for (uint32_t i = 0; i < n; i++) get_arr(&r, s->f + 4 * (size_t)i, 3, 8);
    for (uint32_t i = 0; i < n; i++) { /* undamped: no loss, stored as 0 */
        const double d = get_f64(&r);
        if (s->dloss) s->dloss[i] = d;
        else if (d != 0) BAD("checkpoint: damping loss %g at node %u of an undamped run", d, i);
    }
    if (s->fd)
        for (uint32_t i = 0; i < n; i++) get_arr(&r, s->fd + 4 * (size_t)i, 3, 8);
    get_arr(&r, s->broken, ne, 1);
    if (nt) get_arr(&r, s->tri_on, nt, 1);
    if (nh) get_arr(&r, s->h_on, nh, 1);
    uint64_t nl = get_u64(&r);
    if (r.bad) BAD("checkpoint: truncated state");
    if (dt != s->dt) BAD("checkpoint: time step %g differs from the rebuilt %g", dt, s->dt);
    if (nl > ne || nl * sizeof(sf_sim_break) != r.left) BAD("checkpoint: break log size mismatch");
    for (size_t i = 0; i < 3 * (size_t)n; i++)
        if (!sf__finite(s->xpub[i]) || !sf__finite(s->v[i]) || !sf__finite(s->f[4 * (i / 3) + i % 3]))
            BAD("checkpoint: non-finite state value at %zu", i);
    sf__sim_unpublish(s);
    sf__sim_volume_sums(s); /* the forces come from the file: no evaluation sets them */
    uint64_t cnt = 0;
    for (uint32_t e = 0; e < ne; e++) {
        if (s->broken[e] > 1) BAD("checkpoint: broken flag %u of spring %u", s->broken[e], e);
        uint32_t q = s->int_of[e];
        if (!s->broken[e]) { /* undo any break the rebuild did at t = 0 */
            SF_SK(s, q) = s->k0[q];
            SF_SLC(s, q) = SF_SL0(s, q) * (1.0 + sf__sim_eps(s, q));
            if (s->c) {
                double mi = s->m[SF_SI(s, q)], mj = s->m[s->sp[q].j];
                s->c[q] = s->opt.zeta * 2.0 * sqrt(s->k0[q] * mi * mj / (mi + mj));
            }
            continue;
        }
        cnt++;
        SF_SK(s, q) = 0;
        SF_SLC(s, q) = INFINITY;
        if (s->c) s->c[q] = 0;
    }
    if (cnt != nb) BAD("checkpoint: %llu broken flags, header says %llu", (unsigned long long)cnt, (unsigned long long)nb);
    sf__sim_springs_changed(s);
    s->n_broken = nb;
    s->n_log = 0;
    if (nl) {
        if (nl > s->cap_log) {
            sf__break *lg = realloc(s->log, sizeof *lg * nl);
            if (!lg) { rc = sf__fail(NULL, SF_ENOMEM, "checkpoint: out of memory"); goto done; }
            s->log = lg;
            s->cap_log = nl;
        }
        for (size_t i = 0; i < nl; i++) {
            sf_sim_break e = {0};
            get_arr(&r, &e, 1, sizeof e);
            if (e.spring >= ne || e.struct_size != sizeof(sf_sim_break) || e.step > s->steps)
                BAD("checkpoint: bad break event %zu", i);
            s->log[i] = (sf__break){.step = e.step, .strain = e.strain, .spring = e.spring};
        }
        s->n_log = nl;
    }
    s->forces_valid = 1;
done:
    free(x0); free(m); free(spr); free(l0); free(k); free(eps); free(tri);
    if (rc) { sf_sim_free(s); return rc; }
    *out = s;
    return SF_OK;
}

int sf_sim_load(sf_sim_t **out, const char *path)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sim_load: out is NULL");
    *out = NULL;
    if (!path) return sf__fail(NULL, SF_EINVAL, "sf_sim_load: path is NULL");
    FILE *fp = fopen(path, "rb");
    if (!fp) return sf__fail(NULL, SF_EIO, "cannot open '%s': %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    uint8_t *buf = malloc(cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n, fp);
        if (n < cap) break;
        uint8_t *q = realloc(buf, cap * 2);
        if (!q) { free(buf); buf = NULL; break; }
        buf = q;
        cap *= 2;
    }
    int err = ferror(fp);
    fclose(fp);
    if (!buf) return sf__fail(NULL, SF_ENOMEM, "out of memory reading '%s'", path);
    if (err) { free(buf); return sf__fail(NULL, SF_EIO, "cannot read '%s'", path); }
    int rc = sf_sim_load_buffer(out, buf, n);
    free(buf);
    return rc;
}

/* ---- ParaView output ----------------------------------------------------------- */
static int vtp_write(const sf_sim_t *s, char *err, const char *path, const uint32_t *labels)
{
    char *text = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    if (!m) return sf__fail(err, SF_ENOMEM, "out of memory writing '%s'", path);
    fprintf(m, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "<PolyData><Piece NumberOfPoints=\"%u\" NumberOfLines=\"%u\">\n<Points>\n"
               "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n", s->n, s->ne);
    for (uint32_t i = 0; i < s->n; i++)
        fprintf(m, "%.9g %.9g %.9g\n", SF_X(s, i)[0], SF_X(s, i)[1], SF_X(s, i)[2]);
    fprintf(m, "</DataArray>\n</Points>\n<PointData>\n"
               "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (uint32_t i = 0; i < s->n; i++)
        fprintf(m, "%.6g %.6g %.6g\n", s->v[3 * i], s->v[3 * i + 1], s->v[3 * i + 2]);
    fprintf(m, "</DataArray>\n");
    if (labels) {
        fprintf(m, "<DataArray type=\"UInt32\" Name=\"fragment\" format=\"ascii\">\n");
        for (uint32_t i = 0; i < s->n; i++) fprintf(m, "%u\n", labels[i]);
        fprintf(m, "</DataArray>\n");
    }
    fprintf(m, "</PointData>\n<CellData>\n<DataArray type=\"UInt8\" Name=\"broken\" format=\"ascii\">\n");
    for (uint32_t e = 0; e < s->ne; e++) fprintf(m, "%u\n", s->broken[e]);
    fprintf(m, "</DataArray>\n</CellData>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (uint32_t e = 0; e < s->ne; e++) {
        uint32_t q = s->int_of[e];
        fprintf(m, "%u %u\n", SF_SI(s, q), s->sp[q].j);
    }
    fprintf(m, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (uint32_t e = 0; e < s->ne; e++) fprintf(m, "%llu\n", 2ULL * (e + 1));
    fprintf(m, "</DataArray>\n</Lines>\n</Piece></PolyData>\n</VTKFile>\n");
    int bad = ferror(m);
    fclose(m);
    if (bad) { free(text); return sf__fail(err, SF_ENOMEM, "out of memory writing '%s'", path); }
    int rc = write_atomic(err, path, text, len, NULL, 0);
    free(text);
    return rc;
}

int sf_sim_write_vtp(const sf_sim_t *s, const char *path, const uint32_t *labels, size_t n_labels)
{
    if (!s || !path) return sf__fail(NULL, SF_EINVAL, "sf_sim_write_vtp: NULL argument");
    if (labels && n_labels != s->n)
        return sf__fail(NULL, SF_EINVAL, "sf_sim_write_vtp: n_labels=%zu, need %u", n_labels, s->n);
    return vtp_write(s, NULL, path, labels);
}

static int pvd_write(sf_sim_t *s)
{
    char *text = NULL, path[4096];
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    if (!m) return sf__fail(s->errmsg, SF_ENOMEM, "out of memory writing sim.pvd");
    fprintf(m, "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n");
    for (size_t i = 0; i < s->n_pvd; i++)
        fprintf(m, "<DataSet timestep=\"%.9g\" file=\"sim_%08llu.vtp\"/>\n", s->pvd_times[i],
                (unsigned long long)s->pvd_steps[i]);
    fprintf(m, "</Collection>\n</VTKFile>\n");
    fclose(m);
    snprintf(path, sizeof path, "%s/sim.pvd", s->out_dir);
    int rc = write_atomic(s->errmsg, path, text, len, NULL, 0);
    free(text);
    return rc;
}

static int csv_row(sf_sim_t *s, int header)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/series.csv", s->out_dir);
    FILE *fp = fopen(path, header ? "w" : "a");
    if (!fp) return sf__fail(s->errmsg, SF_EIO, "cannot write '%s': %s", path, strerror(errno));
    if (header) {
        fprintf(fp, "t,step,kinetic,elastic,hinge,wall,pressure_work,damped,broken_energy,balance_error,broken\n");
    } else {
        sf_sim_energy e = {.struct_size = sizeof e};
        sf__sim_energy(s, &e);
        fprintf(fp, "%.9g,%llu,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.6g,%llu\n", s->t,
                (unsigned long long)s->steps, e.kinetic, e.elastic, e.hinge, e.wall,
                e.pressure_work, e.damped, e.broken, e.balance_error,
                (unsigned long long)s->n_broken);
    }
    if (fclose(fp) != 0) return sf__fail(s->errmsg, SF_EIO, "cannot write '%s'", path);
    return SF_OK;
}

int sf__sim_output_step(sf_sim_t *s)
{
    int rc = SF_OK;
    if (s->vtp_every && s->steps % s->vtp_every == 0) {
        char path[4096];
        snprintf(path, sizeof path, "%s/sim_%08llu.vtp", s->out_dir, (unsigned long long)s->steps);
        if ((rc = vtp_write(s, s->errmsg, path, NULL))) return rc;
        if (s->n_pvd == s->cap_pvd) {
            size_t cap = s->cap_pvd ? 2 * s->cap_pvd : 64;
            double *t = realloc(s->pvd_times, sizeof *t * cap);
            if (t) s->pvd_times = t;
            uint64_t *st = realloc(s->pvd_steps, sizeof *st * cap);
            if (st) s->pvd_steps = st;
            if (!t || !st) return sf__fail(s->errmsg, SF_ENOMEM, "sf_sim: out of memory (pvd)");
            s->cap_pvd = cap;
        }
        s->pvd_times[s->n_pvd] = s->t;
        s->pvd_steps[s->n_pvd++] = s->steps;
        if ((rc = pvd_write(s))) return rc;
    }
    if (s->csv_every && s->steps % s->csv_every == 0) rc = csv_row(s, 0);
    return rc;
}

int sf_sim_set_output(sf_sim_t *s, const char *dir, uint64_t vtp_every, uint64_t csv_every)
{
    if (!s) return sf__fail(NULL, SF_EINVAL, "sf_sim_set_output: sim is NULL");
    s->errmsg[0] = 0;
    free(s->out_dir);
    s->out_dir = NULL;
    s->n_pvd = 0;
    if (!dir || (!vtp_every && !csv_every)) return SF_OK;
    if (strlen(dir) > 4000) return sf__fail(s->errmsg, SF_EINVAL, "sf_sim_set_output: dir longer than 4000 bytes");
    s->out_dir = malloc(strlen(dir) + 1);
    if (!s->out_dir) return sf__fail(s->errmsg, SF_ENOMEM, "sf_sim_set_output: out of memory");
    strcpy(s->out_dir, dir);
    s->vtp_every = vtp_every;
    s->csv_every = csv_every;
    int rc = csv_every ? csv_row(s, 1) : SF_OK;
    if (rc == SF_OK && csv_every) rc = csv_row(s, 0);
    if (rc) { free(s->out_dir); s->out_dir = NULL; }
    return rc;
}
