/* Private definition of the simulation handle, shared by the sf_sim*.c files. */
#ifndef SHELLFRAG_SF_SIM_INTERNAL_H
#define SHELLFRAG_SF_SIM_INTERNAL_H
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>

#include "shellfrag/sf_sim.h"
#include "sf_internal.h"

/*
 * Springs are stored in "row" order: sorted by (i, j) with i < j, so the springs of
 * node i are the contiguous range row[i] .. row[i+1]-1 and the spring's index in that
 * order is its internal id. Compaction (sf_sim_compact.c) moves broken springs out of
 * the rows to a tail row[n] .. ne-1, renumbering the springs. The data the force loop
 * reads, ends and parameters, come in groups of four consecutive springs (sf__sgroup,
 * "array of structures of arrays"): the SIMD kernels load the four values of a
 * parameter with one aligned vector load, and the whole loop reads one stream through
 * one pointer (three registers fewer than separate arrays, which the loop was short of:
 * at N = 23,000 about 6% faster on one thread, 4-6% on two, separate runs). SF_SK,
 * SF_SL0 and SF_SLC name one spring's values.
 * A broken spring has k = 0 and lcrit = +inf: no branch in the force loop.
 */
typedef struct sf__spring {
    uint32_t j;   /* the other node (> i) */
    uint32_t ext; /* index in the caller's (mesh / network) order */
} sf__spring;

/* Springs 4 g .. 4 g + 3, 128 bytes, 64-aligned; the array has (ne + 3) / 4 + 1 groups,
 * zero beyond spring ne - 1 (never read by the loops; the extra one keeps ne = 0 a
 * valid allocation). */
typedef struct sf__sgroup {
    uint32_t e4[8]; /* 4 i, 4 j of each spring: x_i and f_i are at byte 8 * (4 i), an
                       address the loads compute themselves (AVX2 kernels only: wraps
                       from 2^30 nodes on, where they are not used); with ghosts, j of a
                       cross spring is its ghost slot n + g (sf_sim_ghost.c) */
    double k[4];    /* stiffness, 0 once broken */
    double l0[4];   /* rest length */
    double lc[4];   /* l0 (1 + eps_threshold): breaks when l > lcrit; +inf once broken */
} sf__sgroup;

#define SF__SGROUPS(ne) (((size_t)(ne) + 3) / 4 + 1)
#define SF_SK(s, q) ((s)->sg[(q) >> 2].k[(q) & 3])
#define SF_SL0(s, q) ((s)->sg[(q) >> 2].l0[(q) & 3])
#define SF_SLC(s, q) ((s)->sg[(q) >> 2].lc[(q) & 3])
/* The lower node i of spring q: its record holds 4 i (exact: n <= UINT32_MAX / 4,
 * sf_sim.c), so no array of its own (4 bytes a spring, 12 a node). */
#define SF_SI(s, q) ((s)->sg[(q) >> 2].e4[2 * ((q) & 3)] >> 2)

/* From this many nodes on the SIMD kernels prefetch the far ends x_j, f_j of the springs
 * ahead. Below, the positions and forces (64 bytes a node) stay in the caches and the
 * prefetches only cost instructions: measured on the reference VM with one thread
 * (in-process A/B, undamped), without them 1-4% faster at N = 23,000 and 50,000, 2%
 * slower at 100,000, 30% slower at 10^6. */
#define SF__PREFETCH_NODES 65536u
/* From this many on, of all four springs of a group, not two: 4-9% faster at 300,000 and
 * 10^6 (one and two threads), 2% slower at 100,000 (prefetch_ends). */
#define SF__PREFETCH_ALL_NODES 262144u

/* Springs per chunk of the AVX2 kernels' fused kick (sf_sim_kernel_avx2.c,
 * SF_BLOCK_SPRINGS; s->kick_chunk): the nodes of a chunk (~1,400) and their x, v, f
 * (~130 KB) are still in the 1 MB L2 at their kick. Measured at N = 23,000 against one
 * kick after all springs, in one process taking turns of 200 steps: one thread undamped
 * 7% faster (2.8 -> 2.6 ns per spring-step), fragmenting 5%, damped 1-2%; N = 10^6
 * neutral; two threads 2-4% slower (A/B in both orders), so with threads there are no
 * chunks (s->kick_chunk = UINT32_MAX; the tests still run chunks with two threads),
 * but for the dashpots' loop below SF__PREFETCH_NODES nodes: on the Zen 5 VM, N =
 * 23,000, two threads, the model's defaults, 1-3% faster with chunks (processes taking
 * turns: 161-173 against 170-175 us a step, fragmenting 2.5%; sf-impact, median 2.56
 * against 2.58 ns), undamped still 2-3% slower, and at 10^6 damped 1-5% slower.
 * Separate runs: 1,024-8,192 springs alike, 256 2-5% slower, 64 and fewer slower than
 * no chunks. */
#define SF__KICK_CHUNK 4096u

/* Compaction (sf_sim_compact.c): the broken springs leave the rows once they are a
 * SF__COMPACT_SHARE-th of the springs there and at least s->compact_min
 * (SF__COMPACT_MIN; tests lower it). */
#define SF__COMPACT_SHARE 32u
#define SF__COMPACT_MIN 64u

typedef struct sf__break {
    uint64_t step;
    double strain;
    uint32_t spring, pad_;
} sf__break;

/* Thread block: nodes [lo, hi); incoming cross springs in_sp[in_lo .. in_hi) (spring
 * ids whose lower node is below lo and upper node inside the block, sorted by id).
 * 64 bytes on a line of its own: each thread writes its block's fields every step, and
 * a line shared by two cores moves between them at each write (about a microsecond on
 * the VM this was tuned on, where a barrier costs 1.6 us). */
typedef struct sf__block {
    _Alignas(64) uint32_t lo, hi, in_lo, in_hi;
    uint32_t rem_lo, rem_hi; /* its other-block nodes in s->rem (without ghosts) */
    uint32_t g_lo, g_hi;     /* its ghost slots (s->ghosts, sf_sim_ghost.c): n + g_lo .. */
    uint32_t ex_lo, ex_hi;   /* the exports of its nodes to other blocks' ghosts, s->ex */
    uint32_t t_lo, t_hi;     /* with pressure and threads: its triangles t_lo .. t_hi, */
    uint32_t bt_lo, bt_hi;   /* of which pb.tri[bt_lo .. bt_hi) touch boundary nodes */
    uint32_t c_lo, c_hi;     /* its outgoing cross springs in s->cross */
    uint32_t n_cand;
    uint32_t diverged; /* the last drift left a node non-finite or beyond x_limit */
    uint32_t pre_bad;  /* the same for the drifts done inside the force loop */
    double busy;       /* seconds in the force phase since the last re-partition */
    /* its breaks done by its own thread (sf_sim_breaks.c): the incoming springs that are
     * candidates (their positions in in_sp, at s->icand + in_lo), the strain and energy
     * of each of its candidates for thread 0's booking, whether that buffer could not
     * grow (thread 0 then does the block's part) */
    uint32_t n_icand, bk_cap, bk_undone;
    double *bk; /* [bk_cap][2] */
} sf__block;

/* The threaded pressure's boundary nodes (those with a triangle whose lowest vertex is
 * in an earlier block) and boundary triangles (those with a boundary vertex), built for
 * each partition (sf_sim_pbound.c). The slot p of a boundary triangle is its index in
 * tri (ascending triangle ids). */
typedef struct sf__pbound {
    uint32_t nbt, nbn;
    uint32_t *tri;  /* [nbt] the boundary triangles, ascending */
    uint8_t *mask;  /* [nbt] bit e: vertex e of the triangle is a boundary node */
    double *fv;     /* [nbt][3] its force P0 n / 3 (valid where tri_on) */
    uint32_t *node; /* [nbn] the boundary nodes, ascending */
    uint32_t *row;  /* [nbn + 1] node k's triangles: slots slot[row[k] .. row[k + 1]) */
    uint32_t *slot; /* ascending for each node */
} sf__pbound;

/* A compaction's buffers and counts (sf_sim_compact.c), while it runs. */
struct sf__spring_rec;
typedef struct sf__compaction {
    struct sf__spring_rec *dead;  /* [n_dead] the broken springs of the rows, in order */
    struct sf__spring_rec *saved; /* [nblocks - 1][n_dead] of each block, its springs
                                     that the later blocks' moves overwrite */
    uint32_t *start;   /* [nblocks + 1] each block's first spring before (row[lo]) */
    uint32_t *cnt;     /* [nblocks] its broken springs */
    uint32_t *save_lo; /* [nblocks] its first saved spring */
    uint32_t n_dead, old_active, active;
} sf__compaction;
#define SF__COMPACT_PHASES 5

/* A flag of the step team (sf_sim_step.c, team_steps): a step counter on a cache line of
 * its own, as each is written by one thread and read by the others. */
typedef struct sf__team_flag {
    _Alignas(64) atomic_uint seq;
} sf__team_flag;

/* What the threads of a step do (one_step): the fused half kick (0: none), drift ahead,
 * whether the last step drifted ahead, whether the kick is fused. */
typedef struct sf__step_plan {
    double hkick;
    int pre, drifted, fused;
    int ahead; /* not fused: the kick pass also drifts ahead (one_step, block_kick_ahead) */
    int compact; /* a compaction first (its buffers ready in s->cp) */
    int own_breaks; /* each block's thread unloads and drifts its candidates' ends
                       (sf__sim_block_breaks) */
} sf__step_plan;

struct sf_sim {
    char errmsg[SF__ERRMSG_LEN];
    sf_sim_options opt;
    atomic_int stop;
    int nthreads;
    /* thread blocks: one per thread, their boundaries moved with the measured speeds
     * of the cores (sf_sim_balance.c). Thread t does block t (the same every step, so
     * its data stay in its core's caches), then any block not yet taken. */
    int nblocks;
    uint32_t balance_window; /* steps between checks: SF__BALANCE_FIRST, doubling up to
                                SF__BALANCE_EVERY */
    double part_cost;       /* seconds the last re-partition by sf__sim_balance took */
    double balance_debt;    /* seconds a re-partition would have saved since the last one,
                               while the same block (balance_slow) was the slowest */
    int balance_slow;
    atomic_uint *claim; /* [3][nthreads] blocks taken of each thread's share, per phase */
    /* the step team (sf_sim_step.c, team_steps): a parallel region over many steps in
     * which thread 0 runs the loop and starts each step's parallel part with flag[0]
     * (flag[t]: thread t finished it). team: the team's size while one runs, else 0. */
    sf__team_flag *flag; /* [nthreads + 2]: and the team barrier's (team_sync) */
    int team, team_quit;
    /* a thread that waited long sleeps on team_cv (counted in team_sleepers), which the
     * flag's writer then wakes */
    pthread_mutex_t team_mu;
    pthread_cond_t team_cv;
    atomic_int team_sleepers;
    int team_sync; /* team_mu and team_cv are initialised */

    uint32_t n, ne, nt, nh;

    /* nodes. x and f are [n][4] (lane 3 is 0) so that the SIMD kernel loads a node's
     * position and adds a spring's force to it with one vector operation each, both at
     * byte 8 (4 i). f is zeroed where it is used up (in the drift), so the force loop
     * does not need a pass of its own to clear it. xn is where the force loop writes
     * the next positions when it drifts ahead (one_step): x itself with one thread and
     * with ghosts (no block reads another's nodes in place, sf_sim_ghost.c); with
     * threads but no ghosts (the scalar loops), a second buffer (swapped with x after
     * the step), so that the boundary nodes move while the other threads still read
     * their current positions. xpub is the caller's [n][3] copy of x (sf_sim_positions),
     * published whenever control returns to the caller (sf__sim_publish). With ghosts x
     * has gcap ghost slots and two staging halves after the n nodes, f the ghost slots
     * (sf_sim_ghost.c). */
    double *x, *xn, *xpub, *v, *f, *m, *inv_m, *x0, *dloss;
    void *node_arena;  /* the allocation holding x, xn, v, f, inv_m (node_arena()) */
    /* [n] 1: an endpoint of a break candidate of this step, which the force loop must
     * not drift ahead (see one_step) */
    uint8_t *defer;
    double *fd; /* [n][4] (as f) damping part of f (dashpots + viscous), NULL if undamped: its
                   work in each half kick is the exact energy the damping removes; zeroed
                   where f is (the drift) */
    /* springs (internal row order) */
    uint32_t *row;   /* [n+1] */
    sf__spring *sp;  /* [ne] */
    sf__sgroup *sg;  /* [(ne + 3) / 4] ends, k, l0, lcrit (SF_SK, SF_SL0, SF_SLC) */
    double *k0;      /* [ne] original stiffness */
    double *eps_th;  /* [ne] breaking strain; NULL when all are eps_common (sf__sim_eps) */
    double eps_common;
    double *c;       /* [ne] dashpot coefficient zeta 2 sqrt(k mu), NULL if zeta == 0 */
    uint32_t *int_of; /* [ne] external -> internal */
    uint32_t *cand;  /* [ne] break candidates, partitioned by block */
    uint8_t *broken; /* [ne] external order */
    uint32_t *hinge_of; /* [ne] internal spring -> hinge or UINT32_MAX (NULL if none) */
    uint32_t *sp_tri;   /* [ne][2] internal spring -> adjacent triangles (bending only) */
    /* triangles */
    uint32_t *tri;     /* [nt][3] in the order of their lowest vertex (sf_sim_build.c) */
    uint32_t *tri_sp;  /* [nt][3] internal spring ids */
    uint8_t *tri_on;   /* [nt] pressure acts on it at the last force evaluation */
    /* pressure with threads (p0 > 0 and nthreads > 1, else NULL / empty): each block's
     * triangles (t_lo .. t_hi) computed with its springs, their forces added straight
     * to f of its interior nodes and stored for the boundary nodes, gathered after the
     * barrier (sf_sim_pbound.c); the work summed by chunks (SF__WORK_CHUNK) */
    sf__pbound pb;
    double *tri_wc;      /* [SF__WORK_CHUNKS(nt)][2] the sums of the work terms w, x by
                            chunk (tri_pressure) */
    /* The pressure work from the enclosed volume (sf_sim_step.c, tri_pressure): with
     * the triangles a closed surface (every spring an edge of two triangles, run in
     * opposite directions), [SF__WORK_CHUNKS(nt)] each chunk's sum of the triangles'
     * x_0 . n (3 times its tetrahedron's volume from the origin) at the last force
     * evaluation, else NULL; whether this evaluation uses it, whether the unloaded
     * triangles take their swept volumes back (mode intact, pressure_work_mode), the
     * weight of the step's two ends (how many of them were loaded). */
    double *vol_c;
    int press_vol, press_mixed;
    int press_all_on; /* every triangle loaded now and at the last evaluation */
    int press_none;   /* none loaded now or at the last evaluation (a pulse that ended) */
    double press_ends;
    double *whead;       /* [nblocks][SF__WORK_CHUNK][2] each block's terms w, x before its
                            first chunk start (that chunk's sums go on from the block
                            before) */
    uint8_t *sp_on;    /* [ne] internal order: k > 0 (unbroken), NULL without pressure: the
                          pressure test of a triangle reads 1 byte per spring, not a record */
    /* hinges: edge (a, b), wings c (triangle a b c) and d (triangle b a d) */
    uint32_t *hv;      /* [nh][4] */
    uint32_t *hs;      /* [nh] internal spring id */
    double *hk, *hth0; /* [nh] */
    uint8_t *h_on;     /* [nh] */
    uint32_t *hcand;   /* [nh] springs over the combined criterion (theta_c > 0) */
    uint32_t n_hcand;
    int oom;           /* the break log could not grow during a step */
    /* springs and hinges removed at the last force evaluation: their forces are taken
     * out of f after the half kick that completes the step (sf__sim_unload_fresh) */
    uint32_t *fresh_sp, *fresh_h;
    size_t n_fresh_sp, cap_fresh_sp, n_fresh_h, cap_fresh_h;
    sf__compaction cp; /* while a compaction runs */
    /* thread blocks */
    sf__block *blk;    /* [nblocks] */
    uint32_t *in_sp;   /* incoming cross springs of all blocks */
    size_t cap_in_sp;
    uint32_t *icand; /* each block's incoming candidates (sf__block n_icand) */
    size_t cap_icand;
    /* the cross springs of the partition (far end in a later block), in spring order:
     * a re-partition works on these lists, not on all springs (sf_sim_balance.c) */
    uint32_t *cross, n_cross;
    /* the other blocks' nodes whose positions each block reads (the far ends of its
     * outgoing and incoming cross springs), prefetched at the start of its force loop */
    uint32_t *rem;
    size_t cap_rem;
    /* ghosts (sf_sim_ghost.c): with ghosts set, the gcap slots after the n nodes of x, xn
     * and f hold copies of the nodes each block reads from other blocks (ng in use);
     * ex [gcap]: the exports (node << 32 | n + slot), sorted; in_g [cap_in_g]: the slot
     * (4 (n + slot)) of the near end of each incoming spring of in_sp.
     * With ghosts the nodes drift in place (xn = x): the drifts ahead export into one
     * of two staging areas of gcap slots after the ghost slots (in x: n + gcap (1 +
     * spar) + slot), which each block copies into its ghost slots at the start of its
     * next force loop (sf__sim_ghost_fetch, when ghosts_staged: from half gstaged) */
    int ghosts;
    uint32_t gcap, ng;
    uint64_t *ex;
    /* with dashpots, the ghosts' velocities [3 gcap][3], as the positions' ghost and
     * staging slots: slot n + k is vgh[k]; v + 3 n (the caller sees v's first n) */
    double *vgh;
    uint32_t *in_g;
    size_t cap_in_g;

    /* Written by thread 0 at every step (one_step, sf__sim_balance), on cache lines of
     * their own: on a line with what the other threads read every step (the sizes, the
     * time step, the kernels' settings) each such read had to fetch the line from
     * thread 0's core, and thread 0's next write to take it back (two threads, N =
     * 23,000, in one process taking turns: 3% faster, intact and fragmenting). First what
     * the other threads read in the step: its plan, the ghosts' staging, the time (pulse). */
    _Alignas(64) sf__step_plan plan; /* of the step the team is running */
    uint32_t spar, gstaged; /* ghosts: the half the next drifts ahead write; the one to fetch */
    int ghosts_staged;
    double t;
    /* then what only thread 0 reads */
    _Alignas(64) uint64_t steps;
    uint32_t balance_steps; /* steps since the last balance check */
    int predrifted;    /* the last step also did the next one's first half kick and
                          drift of every node (one_step: in the force loop or, not
                          fused, in the kick pass) */
    int predrift_bad;  /* and a node diverged in that drift: the next step reports it */
    uint64_t fused_steps; /* steps run with the kick fused (for the tests) */
    uint64_t ahead_steps; /* steps whose kick pass drifted ahead (for the tests) */
    uint64_t own_steps;   /* steps whose blocks did their own breaks (for the tests) */
    uint64_t n_broken;
    double w_press, e_broken, t_last_break;

    /* state */
    _Alignas(64) double dt;
    double dt_limit, omega_b, radius, z_wall, kwall;
    double x_limit;    /* runaway bound on |coordinate|: 1e6 times the initial extent */
    double p0_third;   /* P0 / 3: a loaded triangle's force on each vertex is p0_third n */
    int diverged;      /* a step ran away (SF_EUNSTABLE): every later step is SF_ESTATE */
    double e_input;
    int forces_valid, fused_ok;
    int fuse_unloaded; /* steps fuse their kick once a pulse has ended (1; tests: 0) */
    int kick_ahead;    /* unfused steps' kick pass drifts ahead (1; tests: 0) */
    int own_breaks;    /* the blocks' threads do their breaks' share (1; tests: 0) */
    uint32_t bk_max;   /* the largest sf__block bk buffer (UINT32_MAX; tests: 0, so that
                          thread 0 does each block's share, as when it cannot grow) */
    int simd;          /* 1: the AVX2 spring kernel (chosen at build time by the CPU) */
    int prefetch;      /* the AVX2 kernels prefetch the far ends: 0 no, 1 two springs of
                          four, 2 all four (SF__PREFETCH_NODES, SF__PREFETCH_ALL_NODES) */
    uint32_t kick_chunk; /* the AVX2 kernels' fused kick follows the springs in chunks of
                            this many (a multiple of 4: SF__KICK_CHUNK with one thread,
                            UINT32_MAX, no chunks, with more; tests lower it) */
    uint32_t compact_min; /* see SF__COMPACT_MIN */

    /* break log (the caller's sf_sim_break without the derived time = step dt and the
     * struct size: 24 bytes a break instead of 32) */
    sf__break *log;
    size_t n_log, cap_log;

    /* callbacks and output (not saved) */
    sf_progress_fn progress;
    void *progress_user;
    uint64_t progress_every;
    char *out_dir;
    uint64_t vtp_every, csv_every;
    double *pvd_times;
    uint64_t *pvd_steps;
    size_t n_pvd, cap_pvd;
};

/* The blocks' balance is checked after SF__BALANCE_FIRST steps, then after twice as
 * many each time up to every SF__BALANCE_EVERY steps: the equal first partition can
 * be far off (N = 10^6, two threads: one block 56% slower than the other in the first
 * 50 steps, a quarter of the benchmark's run), and a boundary moves halfway a check. */
#define SF__BALANCE_EVERY 50
#define SF__BALANCE_FIRST 8

/* The pressure work of a step is summed by chunks of SF__WORK_CHUNK triangles (in
 * triangle order within a chunk, then the chunks' sums in order), the same with any
 * thread count: with threads each sums a range of the chunks. A plain sum in triangle
 * order was one chain of dependent adds on one thread while the others waited (~50 us
 * of a 700 us two-thread pressure step at N = 23,000). */
#define SF__WORK_CHUNK 64u
#define SF__WORK_CHUNKS(nt) (((nt) + SF__WORK_CHUNK - 1) / SF__WORK_CHUNK)

/* The lowest of a triangle's three vertices: its place in the triangle order
 * (sf_sim_build.c) and the block it belongs to (sf_sim_balance.c). */
static inline uint32_t sf__min3(const uint32_t *v)
{
    const uint32_t m = v[0] < v[1] ? v[0] : v[1];
    return m < v[2] ? m : v[2];
}

/* Spring q's breaking strain: most runs have one for all (the common threshold), which
 * is then stored once instead of 8 bytes a spring. */
static inline double sf__sim_eps(const sf_sim_t *s, uint32_t q)
{
    return s->eps_th ? s->eps_th[q] : s->eps_common;
}

/* Node i's position in the internal [n][4] array y (s->x, s->xn). */
#define SF_X4(y, i) ((y) + 4 * (size_t)(i))
#define SF_X(s, i) SF_X4((s)->x, i)

/* Internal network description (external order), shared by the constructors and load. */
typedef struct sf__net {
    uint32_t n, ne, nt, pad_;
    const double *x, *m;
    const uint32_t *springs;
    const double *l0, *k, *eps; /* eps may be NULL: from options */
    const uint32_t *tri;        /* may be NULL if nt == 0 */
    double radius;              /* 0: mean |x| */
} sf__net;

int sf__sim_options_load(sf_sim_options *out, const sf_sim_options *user, char *err);
int sf__sim_build(sf_sim_t **out, const sf__net *net, const sf_sim_options *opt);
void sf__sim_compute_forces(sf_sim_t *s, int advanced);
/* The enclosed volume's chunk sums (vol_c) at the positions x, as a force evaluation
 * in the volume form leaves them (sf_sim_step.c): for a state loaded with its forces
 * (sf_sim_io.c), whose next step may book its work from them. */
void sf__sim_volume_sums(sf_sim_t *s);
/* Rows [B->lo, B->hi) of the undamped spring kernel with AVX2 (sf_sim_kernel_avx2.c):
 * bitwise the same as the scalar loop of sf_sim_step.c; returns the break candidates
 * written to cand. Only call when sf__sim_have_avx2(). */
uint32_t sf__sim_rows_avx2(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick,
                           int predrift);
/* The incoming springs of block B four at a time, undamped: f_j -= g d for our node j,
 * candidates' j flagged and listed (predrift: sf__sim_icand), bitwise as the scalar loop
 * of block_springs; returns
 * the index into in_sp where it stopped (the last < 4 are left to the scalar loop). */
uint32_t sf__sim_incoming_avx2(sf_sim_t *s, sf__block *B, int predrift);
/* The same with the dashpots (fd_j and f_j), with ghosts only. */
uint32_t sf__sim_incoming_damped_avx2(sf_sim_t *s, sf__block *B, int predrift);
/* The same for the damped loop (dashpots): f and fd as the scalar loop, then the fused
 * damped kick (and drift) when hkick != 0. */
uint32_t sf__sim_rows_damped_avx2(sf_sim_t *s, sf__block *B, uint32_t *cand, double hkick,
                                  int predrift);
int sf__sim_have_avx2(void);
/* The pressure geometry of the triangles t[0..3] with AVX2 (sf_sim_pressure_avx2.c; only
 * when s->simd): the force P0 n / 3 of triangle t[e] at x on each of its vertices,
 * added to f for the lanes whose bit is set in `on` (in lane order), or with f NULL
 * stored for every lane as rows fv[3 e .. 3 e + 2] (12 doubles); w[e] =
 * (P0 (sw / 18) / 2) ends[e], its swept-volume work from x - dt v to x weighted by the
 * ends it was loaded at (0.0 where ends[e] = 0; with s->press_vol x_0 . n), x[e] = 0
 * (with s->press_mixed -(2 - ends[e]) sw / 12 where not on; sf_sim_step.c
 * tri_pressure): the operations of the scalar tri_pressure and its force update
 * (sf_sim_step.c) in each lane, bitwise. */
void sf__sim_pressure4_avx2(const sf_sim_t *s, const uint32_t t[4], unsigned on,
                            const double ends[4], double *f, double *fv, double w[4],
                            double x[4]);
/* The blocks' node bounds bnd[0 .. nblocks] (0 = bnd[0] < bnd[1] < .. < bnd[nblocks] =
 * n) and their incoming springs; SF_ENOMEM leaves the old partition. Only between
 * steps: no deferred drift may be pending (one_step). */
int sf__sim_partition(sf_sim_t *s, const uint32_t *bnd);
/* Equal spring counts per block. */
int sf__sim_partition_equal(sf_sim_t *s);
/* Node bounds of equal spring counts per block (bnd[0 .. nblocks]). */
void sf__sim_equal_bounds(const sf_sim_t *s, uint32_t *bnd);
/* Block of node i under the node bounds bnd[0 .. nb] (bnd[0] = 0, bnd[nb] = n). */
static inline int sf__block_of(const uint32_t *bnd, int nb, uint32_t i)
{
    int lo = 0, hi = nb - 1;
    while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        if (i >= bnd[mid]) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}
/* The cross springs of the partition bnd (far end in a later block), in spring order:
 * malloc'ed (*m of them), NULL when out of memory (sf_sim_balance.c). */
uint32_t *sf__sim_cross_springs(const sf_sim_t *s, const uint32_t *bnd, uint32_t *m);
/* Ghosts (sf_sim_ghost.c). The sorted (block << 32 | node) pairs of the other-block
 * nodes each block of the partition bnd reads, from its m cross springs (*keys
 * malloc'ed, *nk of them); the exports of these slots (node << 32 | n + slot, sorted;
 * malloc'ed, NULL when out of memory); their layout on the current partition (made
 * from the same bnd and cross springs, which replace s->cross; the slots filled from x
 * and v); a block's exports of positions and, with dashpots, velocities into the
 * ghost slots or (staged: by the drifts ahead) the staging half s->spar; one node's;
 * all, into the ghost slots (and nothing staged is fetched). */
int sf__sim_ghost_keys(const sf_sim_t *s, const uint32_t *bnd, const uint32_t *cross, uint32_t m,
                       uint64_t **keys, uint32_t *nk);
uint64_t *sf__sim_ghost_exports(const sf_sim_t *s, const uint64_t *keys, uint32_t nk);
void sf__sim_ghost_apply(sf_sim_t *s, const uint64_t *keys, const uint64_t *ex, uint32_t nk,
                         const uint32_t *cross);
void sf__sim_ghost_export(const sf_sim_t *s, const sf__block *B, int staged);
void sf__sim_ghost_export_node(const sf_sim_t *s, uint32_t i, int staged);
void sf__sim_ghost_export_all(sf_sim_t *s);
/* Block B's ghost slots from the staging half the last step's drifts ahead wrote (its
 * own thread, before its force loop), if they did (s->ghosts_staged); 1 if it copied
 * (the slots are then in this core's cache). */
int sf__sim_ghost_fetch(const sf_sim_t *s, const sf__block *B);
/* The step team (sf_sim_team.c): wait until flag f is v; set it to v (waking sleepers);
 * a barrier of the s->team threads of the team. */
void sf__team_wait(sf_sim_t *s, const sf__team_flag *f, unsigned v);
void sf__team_post(sf_sim_t *s, sf__team_flag *f, unsigned v);
void sf__team_sync(sf_sim_t *s);
/* The threaded pressure's tables (sf_sim_pbound.c) for the partition bnd (SF_ENOMEM:
 * *pb empty); with a new partition installed, the blocks' triangle ranges and the
 * tables (the old ones freed); the tables' memory. */
int sf__sim_pbound_build(const sf_sim_t *s, const uint32_t *bnd, sf__pbound *pb);
void sf__sim_pbound_apply(sf_sim_t *s, sf__pbound *pb);
void sf__sim_pbound_free(sf__pbound *pb);
size_t sf__sim_pbound_bytes(const sf__pbound *pb);
/* Called before each step: every s->balance_window steps, move the boundaries toward
 * the speeds measured in the blocks' busy times. */
void sf__sim_balance(sf_sim_t *s);
/* Compaction (sf_sim_compact.c): whether it is due (checked before each step, when no
 * deferred drift or fresh break is pending; some broken spring is in the rows); the
 * broken springs of the rows to the tail (SF_ENOMEM: nothing moved). Results do not
 * change. In phases by block, shared by threads: begin (only with a broken spring in
 * the rows: the buffers and the blocks' starts; SF_ENOMEM: none kept, skip the
 * compaction), each phase 0 .. SF__COMPACT_PHASES - 1 for every block (a phase after all
 * blocks' previous one), end (frees the buffers); sf__sim_compact does it all. */
int sf__sim_compact_due(const sf_sim_t *s);
int sf__sim_compact(sf_sim_t *s);
int sf__sim_compact_begin(sf_sim_t *s);
void sf__sim_compact_phase(sf_sim_t *s, int phase, int b);
void sf__sim_compact_end(sf_sim_t *s);
/* Derived per-spring data (sp_on) from the records, after they were set wholesale
 * (build, checkpoint load). */
void sf__sim_springs_changed(sf_sim_t *s);
void sf__sim_unload_fresh(sf_sim_t *s);
/* The first half kick and drift of a deferred node (sf_sim_step.c); nonzero if it
 * diverged. */
int sf__sim_drift_deferred(sf_sim_t *s, uint32_t i);
/* A break's bookkeeping (sf_sim_breaks.c): the energy it carried away, its record, the
 * log. */
void sf__sim_book_break(sf_sim_t *s, uint32_t q, double strain, double energy);
/* Breaks by the blocks' own threads (sf_sim_breaks.c): block B's unloading and deferred
 * drifts right after its force loop, then thread 0's booking of all, in order. */
void sf__sim_block_breaks(sf_sim_t *s, sf__block *B);
void sf__sim_book_block_breaks(sf_sim_t *s);
/* x -> the caller's xpub, and back (after the caller's positions were set or loaded). */
void sf__sim_publish(sf_sim_t *s);
void sf__sim_unpublish(sf_sim_t *s);
int sf__sim_output_step(sf_sim_t *s);
void sf__sim_energy(const sf_sim_t *s, sf_sim_energy *e);
int sf__sim_log_push(sf_sim_t *s, uint32_t spring_ext, double strain);
/* Break k of the log as the caller's record. */
sf_sim_break sf__sim_log_get(const sf_sim_t *s, size_t k);
double sf__hinge_angle(const double *xa, const double *xb, const double *xc, const double *xd,
                       double *ga, double *gb, double *gc, double *gd);

/* The drift xn = x + dt v of one node after its kick (xn may be x); nonzero if it
 * diverged: a position NaN or beyond xl (a non-finite velocity makes the position
 * non-finite here). */
static inline int sf__sim_drift_only(double *xn, const double *x, const double *restrict v,
                                     double dt, double xl)
{
    xn[0] = x[0] + dt * v[0];
    xn[1] = x[1] + dt * v[1];
    xn[2] = x[2] + dt * v[2];
    return !((fabs(xn[0]) <= xl) & (fabs(xn[1]) <= xl) & (fabs(xn[2]) <= xl));
}

/* The first half kick (a = dt/2m) and drift of one node: v += a f, x += dt v. The
 * force comes in registers: the force loop has it there, and a reload right after its
 * vector store would wait for store forwarding. Returns nonzero if the node diverged: a
 * position NaN or beyond xl (a non-finite velocity makes the position non-finite in this
 * very drift). Used by the separate drift and inside the force loop (one_step), so both
 * give the same bits. */
static inline int sf__sim_drift_node(double *xn, const double *x, double *restrict v,
                                     double fx, double fy, double fz, double a, double dt,
                                     double xl)
{
    v[0] += a * fx;
    v[1] += a * fy;
    v[2] += a * fz;
    return sf__sim_drift_only(xn, x, v, dt, xl);
}

/* The damped half kick of one node (a = h/m, h = dt/2): v1 = v0 + a f; a kick changes
 * the kinetic energy by h F . (v0 + v1) / 2, so that term of the damping force fd is
 * the energy the damping removed (booked in dloss). Used by the separate kick and inside
 * the force loop, so both give the same bits. */
static inline void sf__sim_damped_kick_node(double *restrict v, const double *restrict f,
                                            const double *restrict fd, double a, double h,
                                            double *restrict dloss)
{
    double w = 0;
    for (int d = 0; d < 3; d++) {
        const double v0 = v[d], v1 = v0 + a * f[d];
        w += fd[d] * (v0 + v1);
        v[d] = v1;
    }
    *dloss -= 0.5 * h * w;
}

/* A break candidate (i, j) found in block [.., hi): its endpoints keep their position
 * until the breaks are applied (j >= hi is another block's node: its owner flags it when
 * it computes the same spring among its incoming ones). */
static inline void sf__sim_defer_pair(uint8_t *defer, uint32_t i, uint32_t j, uint32_t hi)
{
    defer[i] = 1;
    if (j < hi) defer[j] = 1;
}

/* The elastic force factor g (force g d on j's side) of spring q, whose ends are at xi
 * and xj: d = xj - xi, *r its length. The unloading of a broken spring's force uses it
 * both on one thread (sf__sim_unload_fresh) and by the blocks' threads
 * (sf_sim_breaks.c), which must agree bit for bit. */
static inline double sf__sim_unload_factor(const sf_sim_t *s, uint32_t q, const double *xi,
                                           const double *xj, double d[3], double *r)
{
    for (int e = 0; e < 3; e++) d[e] = xj[e] - xi[e];
    *r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return s->k0[q] * (*r - SF_SL0(s, q)) / *r;
}

/* An incoming spring (in_sp[p]) of block B found a candidate (predrift): listed for the
 * block's own breaks (sf__sim_block_breaks). */
static inline void sf__sim_icand(const sf_sim_t *s, sf__block *B, uint32_t p)
{
    s->icand[B->in_lo + B->n_icand++] = p;
}

#endif
