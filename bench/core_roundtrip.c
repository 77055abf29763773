/* The time for a cache line to go from core 0 to core 1 and back: two threads, one pinned
 * to each core, take turns writing a counter the other waits for. A step with two
 * threads hands such lines over a few times (its start and end flags, the ghost copies
 * of the blocks' boundary nodes), so a host that places the two vCPUs far apart (another
 * core complex, another socket) slows two threads but not two one-thread processes.
 * bench_sim.sh prints it before and after its runs, to read its two-thread figures by.
 *
 * usage: core_roundtrip [ROUNDS]   (default 200000)
 * One JSON line: the median over 5 batches of the mean round trip in ns; -1 when there
 * are not two cores to pin to. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static _Alignas(64) atomic_long ping;
static _Alignas(64) atomic_long pong;
static long rounds = 200000;

static int pin(int core)
{
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(core, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

/* core 1: answers every ping of the 5 batches */
static void *answer(void *arg)
{
    (void)arg;
    (void)pin(1); /* main checked that there is a core 1 */
    for (long i = 1; i <= 5 * rounds; i++) {
        while (atomic_load_explicit(&ping, memory_order_acquire) != i) {
        }
        atomic_store_explicit(&pong, i, memory_order_release);
    }
    return NULL;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if (argc > 1) rounds = atol(argv[1]);
    if (rounds < 1) { fprintf(stderr, "usage: core_roundtrip [ROUNDS >= 1]\n"); return 2; }
    cpu_set_t all;
    pthread_t t;
    if (sched_getaffinity(0, sizeof all, &all) || !CPU_ISSET(0, &all) || !CPU_ISSET(1, &all) ||
        pin(0) || pthread_create(&t, NULL, answer, NULL)) {
        printf("{\"roundtrip_ns\":-1}\n");
        return 0;
    }
    double batch[5];
    long i = 0;
    for (int b = 0; b < 5; b++) {
        const double t0 = now();
        for (long k = 0; k < rounds; k++) {
            atomic_store_explicit(&ping, ++i, memory_order_release);
            while (atomic_load_explicit(&pong, memory_order_acquire) != i) {
            }
        }
        batch[b] = 1e9 * (now() - t0) / (double)rounds;
    }
    pthread_join(t, NULL);
    qsort(batch, 5, sizeof *batch, by_value);
    printf("{\"roundtrip_ns\":%.0f,\"min_ns\":%.0f,\"max_ns\":%.0f}\n", batch[2], batch[0],
           batch[4]);
    return 0;
}
