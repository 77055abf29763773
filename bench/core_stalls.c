/* How much of the time each core is taken away (the host running something else on it):
 * one thread pinned to each core reads the clock in a loop for the same SECONDS, and
 * every gap longer than GAP_US between two readings counts as a stall. Two threads in
 * lock step (each step of sf_sim waits for both) lose the time in which either core
 * stalls; one thread, or two independent processes, only their own core's. So with
 * stall fractions p0, p1 and p_either (the union of both cores' stall intervals), two
 * threads can do at most about (1 - p_either) / (1 - p_fast) of the ideal 2x.
 *
 * usage: core_stalls [SECONDS [GAP_US]]   (defaults 1 and 5)
 * One JSON line: p0, p1, p_either (fractions of the time), the stalls per second of
 * each core; p values of -1 when there are not two cores to pin to. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

enum { MAX_STALLS = 1 << 16 };

typedef struct {
    int core;
    double seconds, gap, t0;
    double *from, *to; /* the stall intervals, in time order */
    int n;
} probe;

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void *watch(void *arg)
{
    probe *p = arg;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(p->core, &set);
    (void)pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    const double end = p->t0 + p->seconds;
    while (now() < p->t0) {
    }
    for (double last = now(), t; (t = now()) < end; last = t)
        if (t - last > p->gap && p->n < MAX_STALLS) {
            p->from[p->n] = last;
            p->to[p->n++] = t;
        }
    return NULL;
}

static double total(const probe *p)
{
    double s = 0;
    for (int k = 0; k < p->n; k++) s += p->to[k] - p->from[k];
    return s;
}

/* the length of the union of both probes' intervals (each list in time order) */
static double either(const probe *a, const probe *b)
{
    double s = 0, lo = 0, hi = -1;
    for (int i = 0, j = 0; i < a->n || j < b->n;) {
        const int take_a = j >= b->n || (i < a->n && a->from[i] < b->from[j]);
        const double f = take_a ? a->from[i] : b->from[j], t = take_a ? a->to[i++] : b->to[j++];
        if (f > hi) {
            if (hi > lo) s += hi - lo;
            lo = f;
            hi = t;
        } else if (t > hi) {
            hi = t;
        }
    }
    if (hi > lo) s += hi - lo;
    return s;
}

int main(int argc, char **argv)
{
    const double seconds = argc > 1 ? atof(argv[1]) : 1.0, gap_us = argc > 2 ? atof(argv[2]) : 5.0;
    if (!(seconds > 0 && seconds <= 60) || !(gap_us > 0)) {
        fprintf(stderr, "usage: core_stalls [SECONDS in (0, 60] [GAP_US > 0]]\n");
        return 2;
    }
    cpu_set_t all;
    if (sched_getaffinity(0, sizeof all, &all) || !CPU_ISSET(0, &all) || !CPU_ISSET(1, &all)) {
        printf("{\"p0\":-1,\"p1\":-1,\"p_either\":-1}\n");
        return 0;
    }
    probe p[2];
    pthread_t t[2];
    const double t0 = now() + 0.01;
    for (int c = 0; c < 2; c++) {
        p[c] = (probe){c, seconds, 1e-6 * gap_us, t0, malloc(sizeof(double) * MAX_STALLS),
                       malloc(sizeof(double) * MAX_STALLS), 0};
        if (!p[c].from || !p[c].to || pthread_create(&t[c], NULL, watch, &p[c])) {
            fprintf(stderr, "core_stalls: cannot start the probes\n");
            return 1;
        }
    }
    for (int c = 0; c < 2; c++) pthread_join(t[c], NULL);
    printf("{\"p0\":%.4f,\"p1\":%.4f,\"p_either\":%.4f,\"stalls_per_s_0\":%.0f,"
           "\"stalls_per_s_1\":%.0f}\n",
           total(&p[0]) / seconds, total(&p[1]) / seconds, either(&p[0], &p[1]) / seconds,
           p[0].n / seconds, p[1].n / seconds);
    for (int c = 0; c < 2; c++) {
        free(p[c].from);
        free(p[c].to);
    }
    return 0;
}
