/*
 * thread_pool.c — the fixed worker pool, its parallel-for and asynchronous
 * tasks (thread_pool.h).
 *
 * One parallel-for runs on a pool at a time (`submit` serialises callers).
 * The caller publishes the job and bumps `generation`; each worker wakes,
 * takes chunks from the job's atomic counter until none is left (or the job
 * stops), then reports itself idle; the caller works as thread 0 and waits
 * until every worker is idle again before the job (on its stack) goes away.
 * Worker threads block every signal, so that signals reach the host
 * application's own threads (Python's handlers run on its main thread).
 */
#include "thread_pool.h"

#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define POOL_MESSAGE_SIZE 1024

typedef struct pool_job {
    sunlit__chunk_fn fn;
    void *context;
    int64_t n, chunk, chunks;
    const sunlit__cancel_flag *cancel;
    atomic_llong next;   /* the next chunk to hand out */
    atomic_int stop;     /* a chunk failed or the loop was cancelled */
    atomic_llong completed; /* chunks that returned SUNLIT_OK */
    pthread_mutex_t lock;/* guards the fields below */
    int cancelled;
    int64_t error_chunk; /* lowest failing chunk index, or chunks when none */
    sunlit_status error_status;
    char error_message[POOL_MESSAGE_SIZE];
} pool_job;

struct sunlit__pool {
    int thread_count;        /* the caller's thread included */
    pid_t owner;             /* the process whose threads these are */
    int started;             /* worker pthreads running */
    pthread_t *threads;
    pthread_mutex_t submit;  /* one parallel-for at a time */
    pthread_mutex_t lock;    /* guards what follows */
    pthread_cond_t work;     /* a new generation, or shutdown */
    pthread_cond_t idle;     /* busy fell to 0 */
    pool_job *job;
    unsigned long generation;
    int busy;                /* workers still on the current job */
    int shutdown;
};

typedef struct worker_start {
    sunlit__pool *pool;
    int index;
} worker_start;

/* The pool and thread index of the chunk this thread is running, if any:
 * a nested parallel-for must not wait for workers that are busy running
 * its own caller. */
static _Thread_local int in_chunk = 0;
static _Thread_local int in_chunk_thread = 0;

int sunlit__online_processors(void)
{
    long online = sysconf(_SC_NPROCESSORS_ONLN);
    if (online < 1)
        return 1;
    return online > SUNLIT__POOL_MAX_THREADS ? SUNLIT__POOL_MAX_THREADS : (int)online;
}

static void run_chunks(pool_job *job, int thread_index)
{
    int outer = in_chunk, outer_thread = in_chunk_thread;
    in_chunk = 1;
    in_chunk_thread = thread_index;
    while (!atomic_load_explicit(&job->stop, memory_order_acquire)) {
        if (job->cancel && atomic_load_explicit(job->cancel, memory_order_acquire)) {
            pthread_mutex_lock(&job->lock);
            job->cancelled = 1;
            pthread_mutex_unlock(&job->lock);
            atomic_store_explicit(&job->stop, 1, memory_order_release);
            break;
        }
        int64_t c = atomic_fetch_add_explicit(&job->next, 1, memory_order_relaxed);
        if (c >= job->chunks)
            break;
        int64_t begin = c * job->chunk;
        int64_t end = begin + job->chunk < job->n ? begin + job->chunk : job->n;
        sunlit_status status = job->fn(job->context, begin, end, c, thread_index);
        if (status == SUNLIT_OK)
            atomic_fetch_add_explicit(&job->completed, 1, memory_order_relaxed);
        else {
            pthread_mutex_lock(&job->lock);
            if (c < job->error_chunk) {
                /* The worker's own message (sunlit__fail is per thread),
                 * carried back to the caller. */
                job->error_chunk = c;
                job->error_status = status;
                snprintf(job->error_message, sizeof job->error_message, "%s",
                         sunlit_last_error());
            }
            pthread_mutex_unlock(&job->lock);
            atomic_store_explicit(&job->stop, 1, memory_order_release);
        }
    }
    in_chunk = outer;
    in_chunk_thread = outer_thread;
}

static void *worker_main(void *argument)
{
    worker_start start = *(worker_start *)argument;
    free(argument);
    sunlit__pool *pool = start.pool;
    unsigned long seen = 0;
    pthread_mutex_lock(&pool->lock);
    for (;;) {
        while (!pool->shutdown && pool->generation == seen)
            pthread_cond_wait(&pool->work, &pool->lock);
        if (pool->shutdown)
            break;
        seen = pool->generation;
        pool_job *job = pool->job;
        pthread_mutex_unlock(&pool->lock);
        run_chunks(job, start.index);
        pthread_mutex_lock(&pool->lock);
        if (--pool->busy == 0)
            pthread_cond_signal(&pool->idle);
    }
    pthread_mutex_unlock(&pool->lock);
    return NULL;
}

/* Start a thread with every signal blocked (restoring the caller's mask). */
static int start_thread(pthread_t *thread, void *(*main)(void *), void *argument)
{
    sigset_t all, previous;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &previous);
    int error = pthread_create(thread, NULL, main, argument);
    pthread_sigmask(SIG_SETMASK, &previous, NULL);
    return error;
}

static void stop_workers(sunlit__pool *pool)
{
    pthread_mutex_lock(&pool->lock);
    pool->shutdown = 1;
    pthread_cond_broadcast(&pool->work);
    pthread_mutex_unlock(&pool->lock);
    for (int t = 0; t < pool->started; ++t)
        pthread_join(pool->threads[t], NULL);
    pool->started = 0;
}

sunlit_status sunlit__pool_create(int thread_count, sunlit__pool **out)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "thread pool: out is NULL");
    if (thread_count < 0 || thread_count > SUNLIT__POOL_MAX_THREADS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "thread pool: thread count %d must be 0 (one per processor) or "
                            "1..%d",
                            thread_count, SUNLIT__POOL_MAX_THREADS);
    if (thread_count == 0)
        thread_count = sunlit__online_processors();
    sunlit__pool *pool = sunlit__calloc_array(1, sizeof *pool, "thread pool");
    if (!pool)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    pool->thread_count = thread_count;
    pool->owner = getpid();
    pool->threads = sunlit__calloc_array((size_t)thread_count, sizeof(pthread_t),
                                         "thread pool: threads");
    if (!pool->threads) {
        free(pool);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    pthread_mutex_init(&pool->submit, NULL);
    pthread_mutex_init(&pool->lock, NULL);
    pthread_cond_init(&pool->work, NULL);
    pthread_cond_init(&pool->idle, NULL);
    for (int t = 1; t < thread_count; ++t) {
        worker_start *start = malloc(sizeof *start);
        int error = start ? 0 : -1;
        if (start) {
            start->pool = pool;
            start->index = t;
            error = start_thread(&pool->threads[pool->started], worker_main, start);
            if (error)
                free(start);
        }
        if (error) {
            int made = pool->started;
            sunlit__pool_destroy(pool);
            return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                                "thread pool: the system refused worker thread %d of %d (%s); "
                                "%d had started",
                                t, thread_count - 1, error > 0 ? strerror(error) : "no memory",
                                made);
        }
        ++pool->started;
    }
    *out = pool;
    return SUNLIT_OK;
}

void sunlit__pool_destroy(sunlit__pool *pool)
{
    if (!pool)
        return;
    if (getpid() == pool->owner) {
        stop_workers(pool);
        pthread_cond_destroy(&pool->idle);
        pthread_cond_destroy(&pool->work);
        pthread_mutex_destroy(&pool->lock);
        pthread_mutex_destroy(&pool->submit);
    }
    /* In a child of fork() the condition variables still count the
     * parent's sleeping workers as waiters, and destroying them would wait
     * for those forever: the memory is only freed. */
    free(pool->threads);
    free(pool);
}

int sunlit__pool_thread_count(const sunlit__pool *pool)
{
    return pool ? pool->thread_count : 1;
}

static pthread_once_t default_once = PTHREAD_ONCE_INIT;
static sunlit__pool *default_pool = NULL;
static sunlit_status default_status = SUNLIT_OK;
static char default_message[POOL_MESSAGE_SIZE];

static void make_default_pool(void)
{
    default_status = sunlit__pool_create(0, &default_pool);
    if (default_status != SUNLIT_OK)
        snprintf(default_message, sizeof default_message, "%s", sunlit_last_error());
}

sunlit__pool *sunlit__pool_default(void)
{
    pthread_once(&default_once, make_default_pool);
    if (!default_pool)
        sunlit__fail(default_status, "the default thread pool: %s", default_message);
    return default_pool;
}

sunlit_status sunlit__pool_parallel_for(sunlit__pool *pool, int64_t n, int64_t chunk,
                                        sunlit__chunk_fn fn, void *context,
                                        const sunlit__cancel_flag *cancel)
{
    if (!fn || chunk < 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "parallel-for: %s", !fn ? "no chunk function" : "chunk size below 1");
    if (n <= 0)
        return SUNLIT_OK;
    pool_job job;
    job.fn = fn;
    job.context = context;
    job.n = n;
    job.chunk = chunk;
    job.chunks = sunlit__pool_chunk_count(n, chunk);
    job.cancel = cancel;
    atomic_init(&job.next, 0);
    atomic_init(&job.stop, 0);
    atomic_init(&job.completed, 0);
    pthread_mutex_init(&job.lock, NULL);
    job.cancelled = 0;
    job.error_chunk = job.chunks;
    job.error_status = SUNLIT_OK;
    job.error_message[0] = '\0';

    if (in_chunk || !pool || pool->started == 0 || job.chunks == 1 || getpid() != pool->owner) {
        /* Nested, single-threaded, one chunk, or in a child of fork()
         * (which has none of the parent's workers): run here, in order. */
        run_chunks(&job, in_chunk ? in_chunk_thread : 0);
    } else {
        pthread_mutex_lock(&pool->submit);
        pthread_mutex_lock(&pool->lock);
        pool->job = &job;
        pool->busy = pool->started;
        ++pool->generation;
        pthread_cond_broadcast(&pool->work);
        pthread_mutex_unlock(&pool->lock);
        run_chunks(&job, 0);
        pthread_mutex_lock(&pool->lock);
        while (pool->busy > 0)
            pthread_cond_wait(&pool->idle, &pool->lock);
        pool->job = NULL;
        pthread_mutex_unlock(&pool->lock);
        pthread_mutex_unlock(&pool->submit);
    }
    pthread_mutex_destroy(&job.lock);
    if (job.error_status != SUNLIT_OK)
        return sunlit__fail(job.error_status, "%s", job.error_message);
    if (job.cancelled)
        return sunlit__fail(SUNLIT_ERROR_CANCELLED, "cancelled after %lld of %lld chunks",
                            (long long)atomic_load(&job.completed), (long long)job.chunks);
    return SUNLIT_OK;
}

/* ---- asynchronous tasks -------------------------------------------------- */

struct sunlit__task {
    pthread_t thread;
    sunlit__task_fn fn;
    void *context;
    sunlit__cancel_flag cancel;
    atomic_int done;
    sunlit_status status;
    char message[POOL_MESSAGE_SIZE];
};

static void *task_main(void *argument)
{
    sunlit__task *task = argument;
    sunlit_status status = task->fn(task->context, &task->cancel);
    task->status = status;
    if (status != SUNLIT_OK)
        snprintf(task->message, sizeof task->message, "%s", sunlit_last_error());
    atomic_store_explicit(&task->done, 1, memory_order_release);
    return NULL;
}

sunlit_status sunlit__task_start(sunlit__task_fn fn, void *context, sunlit__task **out)
{
    if (!fn || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "task: NULL function or out");
    sunlit__task *task = sunlit__calloc_array(1, sizeof *task, "task");
    if (!task)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    task->fn = fn;
    task->context = context;
    atomic_init(&task->cancel, 0);
    atomic_init(&task->done, 0);
    int error = start_thread(&task->thread, task_main, task);
    if (error) {
        free(task);
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "task: the system refused a thread (%s)",
                            strerror(error));
    }
    *out = task;
    return SUNLIT_OK;
}

int sunlit__task_done(const sunlit__task *task)
{
    return task ? atomic_load_explicit(&task->done, memory_order_acquire) : 1;
}

void sunlit__task_cancel(sunlit__task *task)
{
    if (task)
        atomic_store_explicit(&task->cancel, 1, memory_order_release);
}

sunlit_status sunlit__task_wait(sunlit__task *task)
{
    if (!task)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "task: NULL task");
    pthread_join(task->thread, NULL);
    sunlit_status status = task->status;
    if (status != SUNLIT_OK)
        sunlit__fail(status, "%s", task->message);
    free(task);
    return status;
}
