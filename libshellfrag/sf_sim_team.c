/*
 * The step team's flags and barrier (sf_sim_step.c, team_steps: one parallel region over
 * a run of steps instead of one a step).
 *
 * Why not OpenMP's: libgomp's fork and join each wake the other threads with a futex
 * system call, about 2 us each on the VM this was tuned on (4.3 of a 2-thread step's
 * 130 us at N = 23,000), where a cache line moves between the cores in about 0.25 us.
 * A flag is a counter on a cache line of its own, advanced by one thread and waited for
 * by the others. A wait spins first (the steps' waits are a few microseconds), then
 * sleeps on the condition variable: a thread that only spun or yielded would, on a core
 * shared with another process, get the core only in its time slices (a 2-thread step
 * took 1.3 ms instead of 0.13 beside a compiler), where a sleeper runs as soon as it is
 * woken. The writer of a flag wakes the sleepers, if any: the seq_cst store of the flag
 * and load of the sleeper count pair with the sleeper's increment and check, so either
 * the writer sees the sleeper or the sleeper sees the new value. The release/acquire
 * pairs order everything written before a flag.
 */
#include "sf_sim_internal.h"

#define SF__TEAM_SPINS 4096

void sf__team_wait(sf_sim_t *s, const sf__team_flag *f, unsigned v)
{
    for (int spins = 0; spins < SF__TEAM_SPINS; spins++) {
        if (atomic_load_explicit(&f->seq, memory_order_acquire) == v) return;
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
    }
    pthread_mutex_lock(&s->team_mu);
    atomic_fetch_add(&s->team_sleepers, 1);
    while (atomic_load_explicit(&f->seq, memory_order_acquire) != v)
        pthread_cond_wait(&s->team_cv, &s->team_mu);
    atomic_fetch_sub(&s->team_sleepers, 1);
    pthread_mutex_unlock(&s->team_mu);
}

void sf__team_post(sf_sim_t *s, sf__team_flag *f, unsigned v)
{
    atomic_store(&f->seq, v);
    if (atomic_load(&s->team_sleepers)) {
        pthread_mutex_lock(&s->team_mu);
        pthread_cond_broadcast(&s->team_cv);
        pthread_mutex_unlock(&s->team_mu);
    }
}

/* flag[nthreads]: threads arrived at the barrier; flag[nthreads + 1]: barriers passed.
 * The last to arrive resets the count before it lets the others pass, so none can
 * arrive at the next barrier before the reset. */
void sf__team_sync(sf_sim_t *s)
{
    sf__team_flag *arrived = &s->flag[s->nthreads], *passed = &s->flag[s->nthreads + 1];
    const unsigned g = atomic_load_explicit(&passed->seq, memory_order_acquire);
    if (atomic_fetch_add_explicit(&arrived->seq, 1, memory_order_acq_rel) + 1 == (unsigned)s->team) {
        atomic_store_explicit(&arrived->seq, 0, memory_order_relaxed);
        sf__team_post(s, passed, g + 1);
    } else {
        sf__team_wait(s, passed, g + 1);
    }
}
