/* Public constructors, accessors and setters of the simulation handle. */
#include <stdlib.h>

#include "sf_sim_internal.h"

_Static_assert(sizeof(sf__spring) == 8, "spring record: j and ext");

int sf_sim_create(sf_sim_t **out, const sf_mesh_t *mesh, const sf_sim_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sim_create: out is NULL");
    *out = NULL;
    if (!mesh) return sf__fail(NULL, SF_EINVAL, "sf_sim_create: mesh is NULL");
    sf_sim_options o;
    int rc = sf__sim_options_load(&o, opts, NULL);
    if (rc) return rc;
    size_t n, ne, nt;
    const double *x = sf_mesh_vertices(mesh, &n);
    const uint32_t *springs = sf_mesh_springs(mesh, &ne);
    const uint32_t *tri = sf_mesh_triangles(mesh, &nt);
    const double *l0 = sf_mesh_spring_lengths(mesh, NULL);
    const double *w = sf_mesh_spring_dual_lengths(mesh, NULL);
    const double *area = sf_mesh_node_areas(mesh, NULL);
    const double *tarea = sf_mesh_triangle_areas(mesh, NULL);
    if (!x || !springs || !tri || !l0 || !w || !area || !tarea || n < 2 || ne < 1 ||
        n > UINT32_MAX / 4 || ne > UINT32_MAX / 2)
        return sf__fail(NULL, SF_EINVAL, "sf_sim_create: mesh has no usable arrays (n=%zu)", n);
    double *m = malloc(sizeof *m * n), *k = malloc(sizeof *k * ne);
    if (!m || !k) {
        free(m); free(k);
        return sf__fail(NULL, SF_ENOMEM, "sf_sim_create: out of memory (%zu nodes)", n);
    }
    const double rh = o.density * o.thickness;
    if (o.mass_rule == SF_MASS_BARYCENTRIC) {
        for (size_t i = 0; i < n; i++) m[i] = 0;
        for (size_t t = 0; t < nt; t++)
            for (int v = 0; v < 3; v++) m[tri[3 * t + v]] += rh * tarea[t] / 3.0;
    } else {
        for (size_t i = 0; i < n; i++) m[i] = rh * area[i];
    }
    double wbar = 0;
    for (size_t e = 0; e < ne; e++) wbar += w[e];
    wbar /= (double)ne;
    for (size_t e = 0; e < ne; e++) {
        double we = o.cross_section == SF_CROSS_SECTION_VORONOI ? w[e] : wbar;
        k[e] = o.young * o.thickness * we / l0[e];
    }
    for (size_t i = 0; i < n; i++)
        if (!(m[i] > 0)) {
            const double mi = m[i]; /* for the message, read before the free */
            free(m); free(k);
            return sf__fail(NULL, SF_EINVAL, "sf_sim_create: node %zu has mass %g, need > 0", i,
                            mi);
        }
    sf__net net = {.n = (uint32_t)n, .ne = (uint32_t)ne, .nt = (uint32_t)nt, .x = x, .m = m,
                   .springs = springs, .l0 = l0, .k = k, .eps = NULL, .tri = tri,
                   .radius = sf_mesh_radius(mesh)};
    rc = sf__sim_build(out, &net, &o);
    free(m);
    free(k);
    return rc;
}

int sf_sim_create_network(sf_sim_t **out, const sf_sim_network *net, const sf_sim_options *opts)
{
    if (!out) return sf__fail(NULL, SF_EINVAL, "sf_sim_create_network: out is NULL");
    *out = NULL;
    if (!net) return sf__fail(NULL, SF_EINVAL, "sf_sim_create_network: net is NULL");
    if (net->struct_size != sizeof(sf_sim_network))
        return sf__fail(NULL, SF_EVERSION, "sf_sim_network struct_size=%u unsupported, need %zu",
                        net->struct_size, sizeof(sf_sim_network));
    sf_sim_options o;
    int rc = sf__sim_options_load(&o, opts, NULL);
    if (rc) return rc;
    const uint32_t n = net->n_nodes, ne = net->n_springs, nt = net->n_triangles;
    if (n < 2 || n > UINT32_MAX / 4)
        return sf__fail(NULL, SF_EINVAL, "n_nodes=%u, need 2..%u", n, UINT32_MAX / 4);
    if (ne < 1 || ne > UINT32_MAX / 2)
        return sf__fail(NULL, SF_EINVAL, "n_springs=%u, need 1..%u", ne, UINT32_MAX / 2);
    if (!net->positions || !net->masses || !net->springs || !net->stiffness)
        return sf__fail(NULL, SF_EINVAL,
                        "sf_sim_network: positions, masses, springs and stiffness are required");
    if (nt && !net->triangles)
        return sf__fail(NULL, SF_EINVAL, "n_triangles=%u but triangles is NULL", nt);
    for (uint32_t i = 0; i < 3 * n; i++)
        if (!sf__finite(net->positions[i]))
            return sf__fail(NULL, SF_EINVAL, "positions[%u]=%g, need finite", i, net->positions[i]);
    for (uint32_t i = 0; i < n; i++)
        if (!(net->masses[i] > 0) || !sf__finite(net->masses[i]))
            return sf__fail(NULL, SF_EINVAL, "masses[%u]=%g, need a finite value > 0", i,
                            net->masses[i]);
    for (uint32_t e = 0; e < ne; e++) {
        uint32_t a = net->springs[2 * e], b = net->springs[2 * e + 1];
        if (a >= n || b >= n || a == b)
            return sf__fail(NULL, SF_EINVAL, "springs[%u]=(%u, %u), need distinct nodes < %u", e,
                            a, b, n);
        if (!(net->stiffness[e] > 0) || !sf__finite(net->stiffness[e]))
            return sf__fail(NULL, SF_EINVAL, "stiffness[%u]=%g, need a finite value > 0", e,
                            net->stiffness[e]);
        if (net->rest_lengths && (!(net->rest_lengths[e] > 0) || !sf__finite(net->rest_lengths[e])))
            return sf__fail(NULL, SF_EINVAL, "rest_lengths[%u]=%g, need a finite value > 0", e,
                            net->rest_lengths[e]);
        if (net->thresholds && (!(net->thresholds[e] > 0) || !sf__finite(net->thresholds[e])))
            return sf__fail(NULL, SF_EINVAL, "thresholds[%u]=%g, need a finite value > 0", e,
                            net->thresholds[e]);
    }
    for (uint32_t t = 0; t < 3 * nt; t++)
        if (net->triangles[t] >= n)
            return sf__fail(NULL, SF_EINVAL, "triangles[%u][%u]=%u, need < %u", t / 3, t % 3,
                            net->triangles[t], n);
    sf__net in = {.n = n, .ne = ne, .nt = nt, .x = net->positions, .m = net->masses,
                  .springs = net->springs, .l0 = net->rest_lengths, .k = net->stiffness,
                  .eps = net->thresholds, .tri = net->triangles, .radius = 0};
    return sf__sim_build(out, &in, &o);
}

const char *sf_sim_errmsg(const sf_sim_t *s) { return s ? s->errmsg : ""; }
size_t sf_sim_n_nodes(const sf_sim_t *s) { return s ? s->n : 0; }
size_t sf_sim_n_springs(const sf_sim_t *s) { return s ? s->ne : 0; }
size_t sf_sim_n_broken(const sf_sim_t *s) { return s ? (size_t)s->n_broken : 0; }
uint64_t sf_sim_steps(const sf_sim_t *s) { return s ? s->steps : 0; }
double sf_sim_time(const sf_sim_t *s) { return s ? s->t : 0; }
double sf_sim_dt(const sf_sim_t *s) { return s ? s->dt : 0; }
double sf_sim_dt_limit(const sf_sim_t *s) { return s ? s->dt_limit : 0; }
double sf_sim_breathing_omega(const sf_sim_t *s) { return s ? s->omega_b : 0; }

size_t sf_sim_memory_bytes(const sf_sim_t *s)
{
    if (!s) return 0;
    size_t n = s->n, e = s->ne, t = s->nt, h = s->nh;
    /* per node: x [4], xpub, v, x0 [3], f [4], m, inv_m; defer; per spring: k0,
     * int_of, cand, broken, the thresholds unless common */
    size_t b = sizeof *s + n * 8 * (4 + 3 * 3 + 4 + 2) + n + (n + 1) * 4 +
               e * (sizeof(sf__spring) + 8 + 4 + 4 + 1 + (s->eps_th ? 8 : 0)) +
               SF__SGROUPS(e) * sizeof(sf__sgroup) /* ends, k, l0, lcrit */;
    if (s->xn != s->x) b += n * 32;
    b += (size_t)s->gcap * (32 * (3 + 1) + 8) + s->cap_in_g * 4; /* ghosts, staging in x; f */
    if (s->fd) b += (size_t)s->gcap * 32;
    if (s->vgh) b += (size_t)s->gcap * 72;
    if (s->sp_on) b += e;
    if (s->tri_wc) /* tri_wc, whead, the boundary tables */
        b += 2 * (SF__WORK_CHUNKS(t) + (size_t)s->nthreads * SF__WORK_CHUNK) * 8 +
             sf__sim_pbound_bytes(&s->pb);
    if (s->c) b += e * 8;
    if (s->fd) b += n * (32 + 8); /* and dloss */
    if (s->hinge_of) b += e * 12;
    b += t * (12 + 12 + 1) + h * (16 + 4 + 8 + 8 + 1);
    b += (size_t)s->nblocks * sizeof(sf__block) +
         (s->cap_in_sp + s->cap_icand + s->cap_rem + s->n_cross) * 4;
    for (int k = 0; k < s->nblocks; k++) b += (size_t)s->blk[k].bk_cap * 16;
    b += (size_t)3 * s->nthreads * sizeof *s->claim + ((size_t)s->nthreads + 2) * sizeof *s->flag;
    b += s->cap_log * sizeof(sf__break) + s->cap_pvd * 16;
    return b;
}

void sf__sim_publish(sf_sim_t *s)
{
    for (size_t i = 0; i < s->n; i++) memcpy(s->xpub + 3 * i, SF_X(s, i), sizeof(double) * 3);
}
void sf__sim_unpublish(sf_sim_t *s)
{
    for (size_t i = 0; i < s->n; i++) {
        memcpy(SF_X(s, i), s->xpub + 3 * i, sizeof(double) * 3);
        SF_X(s, i)[3] = 0.0;
    }
}

const double *sf_sim_positions(const sf_sim_t *s, size_t *n_out)
{
    if (n_out) *n_out = s ? s->n : 0;
    return s ? s->xpub : NULL;
}
const double *sf_sim_velocities(const sf_sim_t *s, size_t *n_out)
{
    if (n_out) *n_out = s ? s->n : 0;
    return s ? s->v : NULL;
}
const uint8_t *sf_sim_broken(const sf_sim_t *s, size_t *n_out)
{
    if (n_out) *n_out = s ? s->ne : 0;
    return s ? s->broken : NULL;
}
const double *sf_sim_masses(const sf_sim_t *s, size_t *n_out)
{
    if (n_out) *n_out = s ? s->n : 0;
    return s ? s->m : NULL;
}

static int set_state(sf_sim_t *s, double *dst, const double *src, size_t n, const char *what)
{
    if (!s) return sf__fail(NULL, SF_EINVAL, "%s: sim is NULL", what);
    s->errmsg[0] = 0;
    if (s->diverged)
        return sf__fail(s->errmsg, SF_ESTATE, "%s: the state diverged at step %llu", what,
                        (unsigned long long)s->steps);
    if (!src) return sf__fail(s->errmsg, SF_EINVAL, "%s: array is NULL", what);
    if (n != s->n) return sf__fail(s->errmsg, SF_EINVAL, "%s: n=%zu, need %u", what, n, s->n);
    for (size_t i = 0; i < 3 * n; i++)
        if (!sf__finite(src[i]))
            return sf__fail(s->errmsg, SF_EINVAL, "%s: value [%zu]=%g, need finite", what, i, src[i]);
    sf_sim_energy a = {.struct_size = sizeof a}, b = {.struct_size = sizeof b};
    sf__sim_energy(s, &a);
    memcpy(dst, src, sizeof *dst * 3 * n);
    if (dst == s->xpub) {
        sf__sim_unpublish(s);
        sf__sim_compute_forces(s, 0);
        sf__sim_unload_fresh(s);
    }
    sf__sim_energy(s, &b);
    s->e_input += (b.kinetic + b.elastic + b.hinge + b.wall) - (a.kinetic + a.elastic + a.hinge + a.wall);
    return SF_OK;
}
int sf_sim_set_positions(sf_sim_t *s, const double *x, size_t n)
{
    return set_state(s, s ? s->xpub : NULL, x, n, "sf_sim_set_positions");
}
int sf_sim_set_velocities(sf_sim_t *s, const double *v, size_t n)
{
    return set_state(s, s ? s->v : NULL, v, n, "sf_sim_set_velocities");
}

void sf_sim_request_stop(sf_sim_t *s)
{
    if (s) atomic_store(&s->stop, 1);
}

int sf_sim_set_progress(sf_sim_t *s, uint64_t every, sf_progress_fn fn, void *user)
{
    if (!s) return sf__fail(NULL, SF_EINVAL, "sf_sim_set_progress: sim is NULL");
    s->errmsg[0] = 0;
    s->progress = every ? fn : NULL;
    s->progress_every = fn ? every : 0;
    s->progress_user = user;
    return SF_OK;
}

int sf_sim_get_energy(const sf_sim_t *s, sf_sim_energy *e)
{
    if (!s || !e) return sf__fail(NULL, SF_EINVAL, "sf_sim_get_energy: NULL argument");
    if (e->struct_size != sizeof *e)
        return sf__fail(NULL, SF_EVERSION, "sf_sim_energy struct_size=%u unsupported, need %zu",
                        e->struct_size, sizeof *e);
    sf__sim_energy(s, e);
    return SF_OK;
}

int sf_sim_copy_breaks(const sf_sim_t *s, sf_sim_break *buf, size_t cap, size_t *n_out)
{
    if (!s || !n_out) return sf__fail(NULL, SF_EINVAL, "sf_sim_copy_breaks: NULL argument");
    *n_out = s->n_log;
    if (cap < s->n_log)
        return sf__fail(NULL, SF_ERANGE, "sf_sim_copy_breaks: cap=%zu, need %zu", cap, s->n_log);
    if (s->n_log && !buf) return sf__fail(NULL, SF_EINVAL, "sf_sim_copy_breaks: buf is NULL");
    for (size_t k = 0; k < s->n_log; k++) buf[k] = sf__sim_log_get(s, k);
    return SF_OK;
}

sf_sim_break sf__sim_log_get(const sf_sim_t *s, size_t k)
{
    const sf__break *b = s->log + k;
    /* s->t is always steps dt (one_step), so this is the time of the break's step */
    sf_sim_break e = {.struct_size = sizeof e, .spring = b->spring, .step = b->step,
                      .time = (double)b->step * s->dt, .strain = b->strain};
    return e;
}

int sf__sim_log_push(sf_sim_t *s, uint32_t spring_ext, double strain)
{
    if (s->n_log == s->cap_log) {
        /* by half again, not double: the log's unused room is memory of the run (24
         * bytes a break; at N = 23,000 a 17,000-break run left 34 bytes per node unused
         * with doubling) */
        size_t cap = s->cap_log ? s->cap_log + s->cap_log / 2 : 1024;
        if (cap > s->ne) cap = s->ne > s->n_log ? s->ne : s->n_log + 1; /* a spring breaks once */
        sf__break *p = realloc(s->log, sizeof *p * cap);
        if (!p) return SF_ENOMEM;
        s->log = p;
        s->cap_log = cap;
    }
    sf__break *b = s->log + s->n_log++;
    b->spring = spring_ext;
    b->pad_ = 0;
    b->step = s->steps;
    b->strain = strain;
    return SF_OK;
}
