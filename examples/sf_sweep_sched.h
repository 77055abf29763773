/* Job scheduling of sf-sweep: one process, W forked workers, or MPI ranks. Every
 * scheme is dynamic (a free worker takes the next undone job), because run times vary
 * strongly near the critical point. Public headers only. */
#ifndef SF_SWEEP_SCHED_H
#define SF_SWEEP_SCHED_H
#include <errno.h>
#include <signal.h>
#include <stdlib.h>
#include <stdio.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef SF_USE_MPI
#include <mpi.h>
#endif
#include "shellfrag.h"

/* Run one job; returns 1 on failure (reported on stderr), 0 on success. */
static int run_one(const sf_sweep_t *sw, const char *out, size_t job, unsigned threads,
                   sf_progress_fn fn, void *user)
{
    uint32_t k = 0, r = 0;
    int rc = sf_sweep_job(sw, job, &k, &r);
    if (!rc) rc = sf_sweep_run_job(sw, k, r, out, threads, fn, 20, user, NULL);
    if (rc)
        fprintf(stderr, "sf-sweep: job %zu (value %u, realization %u): %s: %s\n", job, k, r,
                sf_strerror(rc), sf_last_error());
    return rc != 0;
}

/* W worker processes read job numbers from one pipe, so a free worker takes the next.
 * Each 4-byte write and read is atomic (PIPE_BUF), so no job is split or taken twice.
 * Returns the number of failed workers. */
static int run_pool(const sf_sweep_t *sw, const char *out, const uint32_t *todo, size_t n,
                    int w, unsigned threads)
{
    int fd[2], failed = 0, st;
    pid_t pid[1024];
    if (pipe(fd) != 0) return w;
    signal(SIGPIPE, SIG_IGN); /* workers that died must not kill the feeder */
    for (int i = 0; i < w; i++) {
        if ((pid[i] = fork()) < 0) { failed++; continue; }
        if (pid[i] == 0) {
            uint32_t job;
            close(fd[1]);
            while (read(fd[0], &job, sizeof job) == (ssize_t)sizeof job)
                failed += run_one(sw, out, job, threads, NULL, NULL);
            _exit(failed ? 1 : 0);
        }
    }
    close(fd[0]);
    for (size_t i = 0; i < n; i++)
        if (write(fd[1], &todo[i], sizeof todo[i]) != (ssize_t)sizeof todo[i]) break;
    close(fd[1]);
    /* wait for our workers only: an MPI build run without mpirun has a helper child
     * (OpenMPI's singleton orted) that lives as long as we do */
    for (int i = 0; i < w; i++) {
        pid_t got;
        if (pid[i] < 0) continue;
        while ((got = waitpid(pid[i], &st, 0)) < 0 && errno == EINTR) continue;
        failed += got < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0;
    }
    return failed;
}

#ifdef SF_USE_MPI
/* Whether an MPI launcher (mpirun, mpiexec, srun) started us: OpenMPI, PMI-1/2 and
 * PMIx set these. Without one, MPI_Init would only make a one-rank world (and OpenMPI
 * would spend about half a second starting a helper daemon), so we run as a plain
 * program instead. */
static int mpi_launched(void)
{
    const char *var[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "PMI_FD"};
    for (size_t i = 0; i < sizeof var / sizeof var[0]; i++)
        if (getenv(var[i])) return 1;
    return 0;
}

/* Complete req, testing every `ns` nanoseconds: OpenMPI's blocking calls spin, and a
 * waiting rank that spins takes a core from the ranks (or other programs) still
 * computing on the same machine. */
static void wait_sleeping(MPI_Request *req, long ns)
{
    struct timespec ts = {0, ns};
    for (int done = 0;; nanosleep(&ts, NULL)) {
        MPI_Test(req, &done, MPI_STATUS_IGNORE);
        if (done) return;
    }
}

/* Every rank waits here, asleep, for the others before MPI_Finalize (which would spin). */
static void barrier_sleeping(void)
{
    MPI_Request req;
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    wait_sleeping(&req, 1000000);
}

typedef struct {
    const uint32_t *todo;
    size_t n, next;
    int active, failed;
} master_t;

/* Rank 0: answer every waiting worker with its next job (-1: stop). With block, wait
 * until every worker has stopped, sleeping between polls so as not to take a core. */
static void serve(master_t *m, int block)
{
    while (m->active > 0) {
        int flag = 0, msg[2], job;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, 1, MPI_COMM_WORLD, &flag, &st);
        if (!flag) {
            struct timespec ts = {0, 1000000};
            if (!block) return;
            nanosleep(&ts, NULL);
            continue;
        }
        MPI_Recv(msg, 2, MPI_INT, st.MPI_SOURCE, 1, MPI_COMM_WORLD, &st);
        m->failed += msg[1];
        job = m->next < m->n ? (int)m->todo[m->next++] : -1;
        m->active -= job < 0;
        MPI_Send(&job, 1, MPI_INT, st.MPI_SOURCE, 2, MPI_COMM_WORLD);
    }
}

/* Progress callback of rank 0's own simulations: serve workers between steps. */
static int serve_cb(const sf_progress *p, void *user)
{
    (void)p;
    serve(user, 0);
    return 0;
}

/* Rank 0 hands out the jobs in todo and computes some itself; the other ranks ask for a
 * job, run it, report and ask again (their first message carries no result). Returns
 * the number of failed jobs (on rank 0). */
static int run_mpi(const sf_sweep_t *sw, const char *out, const uint32_t *todo, size_t n,
                   int rank, int size, unsigned threads)
{
    int failed = 0, msg[2] = {0, 0}, job;
    if (rank == 0) {
        master_t m = {todo, n, 0, size - 1, 0};
        for (serve(&m, 0); m.next < m.n; serve(&m, 0))
            failed += run_one(sw, out, m.todo[m.next++], threads, serve_cb, &m);
        serve(&m, 1);
        barrier_sleeping();
        return failed + m.failed;
    }
    for (;;) {
        MPI_Request req;
        MPI_Send(msg, 2, MPI_INT, 0, 1, MPI_COMM_WORLD);
        /* rank 0 answers between two of its steps (every 20): a few ms */
        MPI_Irecv(&job, 1, MPI_INT, 0, 2, MPI_COMM_WORLD, &req);
        wait_sleeping(&req, 100000);
        if (job < 0) break;
        msg[1] = run_one(sw, out, (size_t)job, threads, NULL, NULL);
    }
    barrier_sleeping(); /* rank 0 may still be computing its last job */
    return 0;
}
#endif
#endif
