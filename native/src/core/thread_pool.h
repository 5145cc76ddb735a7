/*
 * thread_pool.h — the library's one thread pool (internal): a fixed set of
 * worker pthreads, a parallel-for over [0, n) in chunks, a cancellation
 * flag, and asynchronous tasks that are started, polled, cancelled and
 * waited for. Every module that runs in parallel does so here (a device
 * owns one pool; calls without a device use the process's default pool).
 *
 * Determinism: the split of [0, n) into chunks depends on n and the chunk
 * size only, never on the thread count, and chunks are handed out
 * dynamically (an atomic counter). A caller that needs a reduction keeps
 * one result per chunk (indexed by chunk_index) and combines them in chunk
 * order afterwards, so sums come out bit for bit the same for any thread
 * count.
 *
 * fork(): a child process has none of its parent's worker threads, so in
 * a child every pool (the default one included) runs its loops serially on
 * the calling thread, and destroying a pool there frees it without joining.
 *
 * Errors: a chunk function that fails returns its status after recording
 * its message with sunlit__fail on the worker's thread. The pool copies the
 * message of the failing chunk with the lowest index (deterministic again),
 * stops handing out chunks, and sunlit__pool_parallel_for re-records that
 * message on the caller's thread before returning the status. Workers never
 * print and never call back into anything but the chunk function.
 */
#ifndef SUNLIT_THREAD_POOL_H
#define SUNLIT_THREAD_POOL_H

#include "core.h"

#include <stdatomic.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The most threads one pool runs, the caller's included. */
#define SUNLIT__POOL_MAX_THREADS 256

typedef struct sunlit__pool sunlit__pool;

/* A cancellation flag: 0 = run, non-zero = stop. Set it from any thread
 * with atomic_store; loops and tasks poll it. */
typedef atomic_int sunlit__cancel_flag;

/* Process one chunk [begin, end) of a parallel-for. chunk_index counts
 * chunks from 0 in order of begin; thread_index is 0..thread_count-1 of the
 * pool (0 is the calling thread) and names per-thread scratch space. Return
 * SUNLIT_OK, or a status after sunlit__fail. Runs on any of the pool's
 * threads, concurrently with other chunks. */
typedef sunlit_status (*sunlit__chunk_fn)(void *context, int64_t begin, int64_t end,
                                          int64_t chunk_index, int thread_index);

/* The number of online processors, 1..SUNLIT__POOL_MAX_THREADS. */
int sunlit__online_processors(void);

/* A pool of thread_count threads in all (1..SUNLIT__POOL_MAX_THREADS, 0 =
 * sunlit__online_processors()): the caller of a parallel-for works as
 * thread 0, so thread_count - 1 pthreads are started here. If the system
 * refuses a thread the call fails (SUNLIT_ERROR_OUT_OF_MEMORY) and
 * starts nothing. */
sunlit_status sunlit__pool_create(int thread_count, sunlit__pool **out);

/* Stop and join the workers; NULL is a no-op. No parallel-for and no task
 * may be running on the pool. */
void sunlit__pool_destroy(sunlit__pool *pool);

/* The pool's thread count (the caller's thread included); 1 for NULL. */
int sunlit__pool_thread_count(const sunlit__pool *pool);

/* The process's default pool, one thread per online processor, created on
 * first use and kept for the life of the process (what calls without a
 * device run on). NULL with the last error set if it cannot be made. */
sunlit__pool *sunlit__pool_default(void);

/* ceil(n / chunk): the number of chunks a parallel-for of n items makes. */
static inline int64_t sunlit__pool_chunk_count(int64_t n, int64_t chunk)
{
    return n <= 0 ? 0 : (n + chunk - 1) / chunk;
}

/* Run fn over [0, n) in chunks of `chunk` items (the last may be shorter),
 * on every thread of the pool including the caller's, and return when all
 * chunks are done. Returns SUNLIT_OK; the status of the failing chunk with
 * the lowest index, its message recorded on the caller's thread; or
 * SUNLIT_ERROR_CANCELLED once *cancel (may be NULL) is seen set before a
 * chunk starts (chunks already running finish). n <= 0 does nothing.
 * Concurrent calls on one pool from different threads take turns; a call
 * made from inside a chunk function (nested) runs its chunks serially on
 * the calling worker, as thread_index of that worker. */
sunlit_status sunlit__pool_parallel_for(sunlit__pool *pool, int64_t n, int64_t chunk,
                                        sunlit__chunk_fn fn, void *context,
                                        const sunlit__cancel_flag *cancel);

/* ---- asynchronous tasks -------------------------------------------------- */

typedef struct sunlit__task sunlit__task;

/* The body of a task: runs on the task's own thread (which may then use
 * the pool's parallel-for; the pool's workers stay free for it). It polls
 * *cancel and returns SUNLIT_ERROR_CANCELLED when it stops early. */
typedef sunlit_status (*sunlit__task_fn)(void *context, const sunlit__cancel_flag *cancel);

/* Start fn(context) on a new thread; *out receives the task handle, which
 * sunlit__task_wait (and only it) frees. */
sunlit_status sunlit__task_start(sunlit__task_fn fn, void *context, sunlit__task **out);

/* 1 once the task's function has returned, else 0; never blocks. */
int sunlit__task_done(const sunlit__task *task);

/* Ask the task to stop: sets its cancellation flag. Any thread; returns at
 * once. */
void sunlit__task_cancel(sunlit__task *task);

/* Block until the task has returned, free it and return its status, its
 * message recorded on the caller's thread. */
sunlit_status sunlit__task_wait(sunlit__task *task);

#ifdef __cplusplus
}
#endif

#endif
