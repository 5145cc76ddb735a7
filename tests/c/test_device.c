/*
 * test_device.c — the thread pool, the device handle, reference counts and
 * caller buffers (a white-box test: it links the object library and calls
 * the pool through core/thread_pool.h).
 *
 * What is proved:
 *   - a parallel-for visits every index exactly once, and a sum reduced per
 *     chunk in chunk order is bit for bit the serial sum for 1, 2 and 7
 *     threads (dynamic scheduling, deterministic results);
 *   - a chunk failing on a worker thread returns its status and its
 *     message to the caller thread; a task's failure comes back from wait;
 *   - a cancellation flag stops a loop and a task early;
 *   - devices are created and destroyed many times (valgrind: no leak),
 *     bad parameters are refused with messages;
 *   - Embree is created lazily, and Embree's own errors (an invalid
 *     geometry type) reach the device's last error, also from another
 *     thread;
 *   - sky_render gives the same bytes on a 1- and a 2-thread device and
 *     through the old entry (default pool and 1 or 3 threads);
 *   - retain/release keep an image and a BRDF alive after the creator's
 *     destroy;
 *   - RGBA bottom-up buffers with a padded stride round-trip exactly, grey
 *     is replicated, alpha dropped and written as 1, the size query and the
 *     too-small buffer follow the one rule.
 */
#include "check.h"

#include "core/thread_pool.h"
#include "device/device.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* ---- the pool ------------------------------------------------------------------ */

typedef struct sum_job {
    int64_t n, chunk;
    double *partial;        /* one per chunk */
    atomic_int *visits;     /* one per index */
    atomic_int bad_thread;  /* a thread_index outside the pool */
    int thread_count;
} sum_job;

/* A term whose partial sums depend on the order of addition in double. */
static double term(int64_t i)
{
    return sin((double)i * 0.001) * 1e6 + 1.0 / (double)(i + 1);
}

static sunlit_status sum_chunk(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                               int thread_index)
{
    sum_job *job = context;
    if (thread_index < 0 || thread_index >= job->thread_count)
        atomic_store(&job->bad_thread, 1);
    double s = 0.0;
    for (int64_t i = begin; i < end; ++i) {
        s += term(i);
        atomic_fetch_add(&job->visits[i], 1);
    }
    job->partial[chunk_index] = s;
    return SUNLIT_OK;
}

static void test_parallel_for_deterministic(void)
{
    const int64_t n = 200003, chunk = 97; /* the last chunk is short */
    const int64_t chunks = sunlit__pool_chunk_count(n, chunk);
    CHECK(chunks == (n + chunk - 1) / chunk);
    /* The serial reference: the same per-chunk sums, reduced in order. */
    double reference = 0.0;
    for (int64_t c = 0; c < chunks; ++c) {
        double s = 0.0;
        for (int64_t i = c * chunk; i < n && i < (c + 1) * chunk; ++i)
            s += term(i);
        reference += s;
    }
    const int counts[3] = {1, 2, 7};
    for (int k = 0; k < 3; ++k) {
        sunlit__pool *pool = NULL;
        CHECK_OK(sunlit__pool_create(counts[k], &pool));
        if (!pool)
            continue;
        CHECK(sunlit__pool_thread_count(pool) == counts[k]);
        for (int repeat = 0; repeat < 3; ++repeat) {
            sum_job job;
            job.n = n;
            job.chunk = chunk;
            job.thread_count = counts[k];
            job.partial = calloc((size_t)chunks, sizeof(double));
            job.visits = calloc((size_t)n, sizeof(atomic_int));
            atomic_init(&job.bad_thread, 0);
            CHECK_OK(sunlit__pool_parallel_for(pool, n, chunk, sum_chunk, &job, NULL));
            double total = 0.0;
            for (int64_t c = 0; c < chunks; ++c)
                total += job.partial[c];
            CHECK(memcmp(&total, &reference, sizeof total) == 0); /* bit for bit */
            int once = 1;
            for (int64_t i = 0; i < n; ++i)
                once &= atomic_load(&job.visits[i]) == 1;
            CHECK(once);
            CHECK(atomic_load(&job.bad_thread) == 0);
            free(job.partial);
            free(job.visits);
        }
        sunlit__pool_destroy(pool);
    }
    /* n = 0 does nothing; a bad chunk size is refused. */
    sunlit__pool *pool = NULL;
    CHECK_OK(sunlit__pool_create(2, &pool));
    CHECK_OK(sunlit__pool_parallel_for(pool, 0, 8, sum_chunk, NULL, NULL));
    CHECK_STATUS(sunlit__pool_parallel_for(pool, 10, 0, sum_chunk, NULL, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "chunk size") != NULL);
    sunlit__pool_destroy(pool);
    CHECK_STATUS(sunlit__pool_create(-1, &pool), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit__pool_create(SUNLIT__POOL_MAX_THREADS + 1, &pool),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit__pool_destroy(NULL);
    /* The default pool exists and is the same pool every time. */
    CHECK(sunlit__pool_default() != NULL);
    CHECK(sunlit__pool_default() == sunlit__pool_default());
    CHECK(sunlit__pool_thread_count(sunlit__pool_default()) == sunlit__online_processors());
}

static void sleep_ms(int ms)
{
    struct timespec t = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

typedef struct fail_job {
    atomic_int failed;    /* a worker failed once */
    atomic_int processed;
    pthread_t caller;
} fail_job;

/* The caller's thread (index 0) dawdles so that the workers take chunks;
 * the first chunk a worker (index > 0) takes fails, with a message only
 * that worker's thread-local error holds. Every chunk that starts after
 * the failure dawdles too: between the failing chunk's return and the
 * pool's stop flag the failing thread may be preempted (a loaded machine
 * does it for milliseconds), and chunks that returned at once would then
 * run the whole loop out before the stop is seen. Dawdling, the rest of
 * the loop takes about a second of the two other threads, far more than
 * any preemption of that one thread. */
static sunlit_status fail_on_worker(void *context, int64_t begin, int64_t end,
                                    int64_t chunk_index, int thread_index)
{
    (void)begin;
    (void)end;
    fail_job *job = context;
    atomic_fetch_add(&job->processed, 1);
    if (thread_index == 0) {
        sleep_ms(2);
        return SUNLIT_OK;
    }
    if (atomic_load(&job->failed)) {
        sleep_ms(1);
        return SUNLIT_OK;
    }
    int expected = 0;
    if (atomic_compare_exchange_strong(&job->failed, &expected, 1)) {
        if (pthread_equal(pthread_self(), job->caller))
            return sunlit__fail(SUNLIT_ERROR_INTERNAL, "ran on the caller's thread");
        return sunlit__fail(SUNLIT_ERROR_FORMAT, "chunk %lld failed on worker %d",
                            (long long)chunk_index, thread_index);
    }
    return SUNLIT_OK;
}

static void test_worker_error(void)
{
    sunlit__pool *pool = NULL;
    CHECK_OK(sunlit__pool_create(3, &pool));
    fail_job job;
    atomic_init(&job.failed, 0);
    atomic_init(&job.processed, 0);
    job.caller = pthread_self();
    sunlit_clear_error();
    CHECK_STATUS(sunlit__pool_parallel_for(pool, 2000, 1, fail_on_worker, &job, NULL),
                 SUNLIT_ERROR_FORMAT);
    /* The worker's message, now on the caller's thread. */
    CHECK(strstr(sunlit_last_error(), "failed on worker") != NULL);
    CHECK(atomic_load(&job.failed) == 1);
    /* The loop stopped soon after the failure: not all 2000 chunks ran. */
    CHECK(atomic_load(&job.processed) < 2000);
    sunlit__pool_destroy(pool);

    /* On a device: the worker's message is kept on the device as well. */
    sunlit_device_params params;
    sunlit_device_params_init(&params);
    params.thread_count = 3;
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(&params, &device));
    atomic_init(&job.failed, 0);
    atomic_init(&job.processed, 0);
    sunlit_clear_error();
    CHECK_STATUS(sunlit__device_parallel_for(device, 2000, 1, fail_on_worker, &job, NULL),
                 SUNLIT_ERROR_FORMAT);
    sunlit_status status = SUNLIT_OK;
    CHECK(strstr(sunlit_device_last_error(device, &status), "failed on worker") != NULL);
    CHECK(status == SUNLIT_ERROR_FORMAT);
    CHECK(strstr(sunlit_last_error(), "failed on worker") != NULL);
    sunlit_device_destroy(device);
}

typedef struct cancel_job {
    sunlit__cancel_flag *flag;
    atomic_int processed;
} cancel_job;

static sunlit_status cancel_at_ten(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                                   int thread_index)
{
    (void)begin;
    (void)end;
    (void)thread_index;
    cancel_job *job = context;
    atomic_fetch_add(&job->processed, 1);
    if (chunk_index == 10)
        atomic_store(job->flag, 1);
    sleep_ms(1);
    return SUNLIT_OK;
}

/* A task: loops over parallel-fors until cancelled (or 10 s pass). */
typedef struct spin_task {
    sunlit__pool *pool;
    atomic_int loops;
    int fail;
} spin_task;

static sunlit_status busy_chunk(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                                int thread_index)
{
    (void)context;
    (void)chunk_index;
    (void)thread_index;
    /* Work the compiler cannot drop: the sum is stored through a volatile
     * (clang warns of a volatile local only ever written). */
    double s = 0.0;
    for (int64_t i = begin; i < end; ++i)
        s += term(i);
    volatile double sink = s;
    (void)sink;
    return SUNLIT_OK;
}

static sunlit_status spin(void *context, const sunlit__cancel_flag *cancel)
{
    spin_task *task = context;
    if (task->fail)
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION, "the task's own failure, on its thread");
    for (int loop = 0; loop < 10000; ++loop) {
        sunlit_status status =
            sunlit__pool_parallel_for(task->pool, 4096, 64, busy_chunk, NULL, cancel);
        if (status != SUNLIT_OK)
            return status;
        atomic_fetch_add(&task->loops, 1);
        sleep_ms(1);
    }
    return SUNLIT_OK;
}

static void test_cancel_and_tasks(void)
{
    sunlit__pool *pool = NULL;
    CHECK_OK(sunlit__pool_create(2, &pool));
    sunlit__cancel_flag flag;
    atomic_init(&flag, 0);
    cancel_job job;
    job.flag = &flag;
    atomic_init(&job.processed, 0);
    CHECK_STATUS(sunlit__pool_parallel_for(pool, 1000, 1, cancel_at_ten, &job, &flag),
                 SUNLIT_ERROR_CANCELLED);
    CHECK(strstr(sunlit_last_error(), "cancelled") != NULL);
    /* Chunk 10 set the flag; at most the chunks already started finish. */
    CHECK(atomic_load(&job.processed) >= 11);
    CHECK(atomic_load(&job.processed) <= 11 + 2);
    /* A flag set beforehand stops the loop before any chunk. */
    atomic_init(&job.processed, 0);
    CHECK_STATUS(sunlit__pool_parallel_for(pool, 1000, 1, cancel_at_ten, &job, &flag),
                 SUNLIT_ERROR_CANCELLED);
    CHECK(atomic_load(&job.processed) == 0);

    /* A task started, polled, cancelled, waited. */
    spin_task spinner;
    spinner.pool = pool;
    atomic_init(&spinner.loops, 0);
    spinner.fail = 0;
    sunlit__task *task = NULL;
    CHECK_OK(sunlit__task_start(spin, &spinner, &task));
    if (task) {
        for (int wait = 0; wait < 5000 && atomic_load(&spinner.loops) < 3; ++wait)
            sleep_ms(1);
        CHECK(atomic_load(&spinner.loops) >= 3);
        CHECK(sunlit__task_done(task) == 0);
        sunlit__task_cancel(task);
        CHECK_STATUS(sunlit__task_wait(task), SUNLIT_ERROR_CANCELLED);
        CHECK(atomic_load(&spinner.loops) < 10000);
    }
    /* A task's failure and its message come back through wait. */
    spinner.fail = 1;
    task = NULL;
    CHECK_OK(sunlit__task_start(spin, &spinner, &task));
    if (task) {
        for (int wait = 0; wait < 5000 && !sunlit__task_done(task); ++wait)
            sleep_ms(1);
        CHECK(sunlit__task_done(task) == 1);
        sunlit_clear_error();
        CHECK_STATUS(sunlit__task_wait(task), SUNLIT_ERROR_NO_SOLUTION);
        CHECK(strstr(sunlit_last_error(), "the task's own failure") != NULL);
    }
    sunlit__pool_destroy(pool);
}

/* A parallel-for from inside a chunk runs serially where it is, and the
 * outer loop still completes. */
typedef struct nested_job {
    sunlit__pool *pool;
    atomic_llong total;
} nested_job;

static sunlit_status count_chunk(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                                 int thread_index)
{
    (void)chunk_index;
    (void)thread_index;
    atomic_llong *total = context;
    atomic_fetch_add(total, end - begin);
    return SUNLIT_OK;
}

static sunlit_status outer_chunk(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                                 int thread_index)
{
    (void)begin;
    (void)end;
    (void)chunk_index;
    (void)thread_index;
    nested_job *job = context;
    return sunlit__pool_parallel_for(job->pool, 100, 7, count_chunk, &job->total, NULL);
}

static void test_nested(void)
{
    nested_job job;
    CHECK_OK(sunlit__pool_create(3, &job.pool));
    atomic_init(&job.total, 0);
    CHECK_OK(sunlit__pool_parallel_for(job.pool, 50, 1, outer_chunk, &job, NULL));
    CHECK(atomic_load(&job.total) == 50 * 100);
    sunlit__pool_destroy(job.pool);
}

/* A child of fork() has none of the parent's workers: its loops run
 * serially (same sums) instead of waiting forever. The child gives up after
 * 30 s (alarm), so a hang shows as a failure, not a stuck test. */
static void test_fork(void)
{
    sunlit__pool *pool = NULL;
    CHECK_OK(sunlit__pool_create(3, &pool));
    CHECK(sunlit__pool_default() != NULL); /* made in the parent */
    const int64_t n = 5000, chunk = 16;
    const int64_t chunks = sunlit__pool_chunk_count(n, chunk);
    double reference = 0.0;
    for (int64_t c = 0; c < chunks; ++c) {
        double s = 0.0;
        for (int64_t i = c * chunk; i < n && i < (c + 1) * chunk; ++i)
            s += term(i);
        reference += s;
    }
    /* The child's verdict comes through a pipe, not its exit status, which
     * valgrind replaces with its own when it runs the test. */
    int verdict[2];
    CHECK(pipe(verdict) == 0);
    pid_t child = fork();
    CHECK(child >= 0);
    if (child == 0) {
        close(verdict[0]);
        alarm(30);
        sum_job job;
        job.n = n;
        job.chunk = chunk;
        job.thread_count = 3;
        job.partial = calloc((size_t)chunks, sizeof(double));
        job.visits = calloc((size_t)n, sizeof(atomic_int));
        atomic_init(&job.bad_thread, 0);
        int good = sunlit__pool_parallel_for(pool, n, chunk, sum_chunk, &job, NULL) == SUNLIT_OK;
        double total = 0.0;
        for (int64_t c = 0; c < chunks; ++c)
            total += job.partial[c];
        good &= memcmp(&total, &reference, sizeof total) == 0;
        sunlit_sky_render_params p;
        sunlit_sky_render_params_init(&p);
        p.width = 64;
        sunlit_image *sky = NULL;
        good &= sunlit_sky_render(&p, &sky, NULL, NULL) == SUNLIT_OK; /* the default pool */
        sunlit_image_destroy(sky);
        sunlit__pool_destroy(pool);
        char byte = good ? 'y' : 'n';
        ssize_t written = write(verdict[1], &byte, 1);
        _exit(written == 1 ? 0 : 1);
    }
    close(verdict[1]);
    char byte = 0;
    CHECK(read(verdict[0], &byte, 1) == 1); /* 0 bytes if the child died or hung */
    CHECK(byte == 'y');
    close(verdict[0]);
    if (child > 0)
        waitpid(child, NULL, 0);
    /* The parent's pool still works. */
    atomic_llong total;
    atomic_init(&total, 0);
    CHECK_OK(sunlit__pool_parallel_for(pool, 1000, 10, count_chunk, &total, NULL));
    CHECK(atomic_load(&total) == 1000);
    sunlit__pool_destroy(pool);
}

/* ---- the device ----------------------------------------------------------------- */

static void test_device_lifetime(void)
{
    for (int k = 0; k < 200; ++k) {
        sunlit_device_params p;
        sunlit_device_params_init(&p);
        p.thread_count = 1 + k % 4;
        sunlit_device *device = NULL;
        CHECK_OK(sunlit_device_create(&p, &device));
        CHECK(sunlit_device_thread_count(device) == 1 + k % 4);
        if (k % 50 == 0) /* now and then with its Embree device */
            CHECK_OK(sunlit_device_init_embree(device));
        sunlit_device_destroy(device);
    }
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(NULL, &device));
    CHECK(sunlit_device_thread_count(device) == sunlit__online_processors());
    sunlit_status status = SUNLIT_ERROR_INTERNAL;
    CHECK(strcmp(sunlit_device_last_error(device, &status), "") == 0);
    CHECK(status == SUNLIT_OK);
    sunlit_device_destroy(device);
    sunlit_device_destroy(NULL);

    /* Bad input. */
    sunlit_device_params p;
    sunlit_device_params_init(&p);
    CHECK(p.size == sizeof p);
    CHECK(p.thread_count == 0);
    device = NULL;
    p.thread_count = -2;
    CHECK_STATUS(sunlit_device_create(&p, &device), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "thread_count -2") != NULL);
    p.thread_count = 257;
    CHECK_STATUS(sunlit_device_create(&p, &device), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(device == NULL);
    p.thread_count = 1;
    p.size = 0; /* never initialised */
    CHECK_STATUS(sunlit_device_create(&p, &device), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "sunlit_device_params.size") != NULL);
    CHECK_STATUS(sunlit_device_create(NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(sunlit_device_thread_count(NULL) == 0);
    CHECK(strcmp(sunlit_device_last_error(NULL, NULL), "") == 0);
    CHECK_STATUS(sunlit_device_init_embree(NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void *invalid_rtc_call(void *argument)
{
    RTCDevice rtc = argument;
    /* Attaching no geometry: Embree reports RTC_ERROR_INVALID_ARGUMENT
     * through the device's error function. */
    RTCScene scene = rtcNewScene(rtc);
    if (!scene)
        return NULL;
    rtcAttachGeometryByID(scene, NULL, 3);
    rtcReleaseScene(scene);
    return argument;
}

static void test_embree_errors(void)
{
    sunlit_device_params p;
    sunlit_device_params_init(&p);
    p.thread_count = 2;
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(&p, &device));
    if (!device)
        return;
    CHECK(sunlit_device_has_embree(device) == 0); /* lazy */
    RTCDevice rtc = NULL;
    CHECK_OK(sunlit__device_embree(device, &rtc));
    CHECK(rtc != NULL);
    CHECK(sunlit_device_has_embree(device) == 1);
    RTCDevice again = NULL;
    CHECK_OK(sunlit_device_init_embree(device));
    CHECK_OK(sunlit__device_embree(device, &again));
    CHECK(again == rtc); /* one Embree device per device */

    /* On this thread: the device and the thread both hold Embree's error. */
    sunlit_clear_error();
    CHECK(invalid_rtc_call(rtc) == rtc);
    sunlit_status status = SUNLIT_OK;
    const char *message = sunlit_device_last_error(device, &status);
    CHECK(status == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(message, "Embree: RTC_ERROR_INVALID_ARGUMENT") != NULL);
    CHECK(strstr(sunlit_last_error(), "RTC_ERROR_INVALID_ARGUMENT") != NULL);
    /* An unknown geometry type is Embree's RTC_ERROR_UNKNOWN, which the
     * library reports as its own bug (SUNLIT_ERROR_INTERNAL), with Embree's
     * text. */
    CHECK(rtcNewGeometry(rtc, (enum RTCGeometryType)12345) == NULL);
    message = sunlit_device_last_error(device, &status);
    CHECK(status == SUNLIT_ERROR_INTERNAL);
    CHECK(strstr(message, "RTC_ERROR_UNKNOWN: invalid geometry type") != NULL);

    /* On another thread: the device records it, this thread's error does
     * not change. */
    sunlit_device_clear_error(device);
    CHECK(strcmp(sunlit_device_last_error(device, &status), "") == 0);
    CHECK(status == SUNLIT_OK);
    sunlit__fail(SUNLIT_ERROR_IO, "this thread's own error");
    pthread_t thread;
    void *result = NULL;
    CHECK(pthread_create(&thread, NULL, invalid_rtc_call, rtc) == 0);
    pthread_join(thread, &result);
    CHECK(result == rtc);
    CHECK(strstr(sunlit_device_last_error(device, &status), "RTC_ERROR_INVALID_ARGUMENT") !=
          NULL);
    CHECK(status == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strcmp(sunlit_last_error(), "this thread's own error") == 0);
    sunlit_device_destroy(device);
}

static int same_pixels(const sunlit_image *a, const sunlit_image *b)
{
    if (!a || !b || sunlit_image_width(a) != sunlit_image_width(b) ||
        sunlit_image_height(a) != sunlit_image_height(b))
        return 0;
    size_t bytes = (size_t)sunlit_image_width(a) * sunlit_image_height(a) * 3 * sizeof(float);
    return memcmp(sunlit_image_pixels(a), sunlit_image_pixels(b), bytes) == 0;
}

static void test_sky_render_on_devices(void)
{
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = 256;
    p.sun_elevation_deg = 30.0; /* the sun's fine pixels fall in some chunks only */
    p.supersampling = 3;
    sunlit_device *one = NULL, *two = NULL;
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = 1;
    CHECK_OK(sunlit_device_create(&dp, &one));
    dp.thread_count = 2;
    CHECK_OK(sunlit_device_create(&dp, &two));
    sunlit_image *on_one = NULL, *on_two = NULL, *old_default = NULL, *old_one = NULL,
                 *old_three = NULL;
    sunlit_sky_render_info info_one, info_two;
    sunlit_sky_render_info_init(&info_one);
    sunlit_sky_render_info_init(&info_two);
    CHECK_OK(sunlit_sky_render_on(one, &p, &on_one, &info_one, NULL));
    CHECK_OK(sunlit_sky_render_on(two, &p, &on_two, &info_two, NULL));
    CHECK_OK(sunlit_sky_render(&p, &old_default, NULL, NULL));
    p.threads = 1;
    CHECK_OK(sunlit_sky_render(&p, &old_one, NULL, NULL));
    p.threads = 3;
    CHECK_OK(sunlit_sky_render(&p, &old_three, NULL, NULL));
    CHECK(same_pixels(on_one, on_two));
    CHECK(same_pixels(on_one, old_default));
    CHECK(same_pixels(on_one, old_one));
    CHECK(same_pixels(on_one, old_three));
    CHECK(memcmp(&info_one, &info_two, sizeof info_one) == 0);
    /* Not a black map that would agree trivially. */
    CHECK(on_one && sunlit_image_pixels(on_one)[3 * 256 * 32] > 0.0f);

    /* threads is the old entry's; a device render refuses it, recording the
     * error on the device too. */
    sunlit_image *keep = NULL;
    p.threads = 2;
    CHECK_STATUS(sunlit_sky_render_on(two, &p, &keep, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(keep == NULL);
    sunlit_status status = SUNLIT_OK;
    CHECK(strstr(sunlit_device_last_error(two, &status), "params.threads is 2") != NULL);
    CHECK(status == SUNLIT_ERROR_INVALID_ARGUMENT);
    p.threads = 0;
    p.width = 7;
    CHECK_STATUS(sunlit_sky_render_on(one, &p, &keep, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_device_last_error(one, NULL), "width 7") != NULL);
    CHECK_STATUS(sunlit_sky_render_on(NULL, &p, &keep, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_image_destroy(on_one);
    sunlit_image_destroy(on_two);
    sunlit_image_destroy(old_default);
    sunlit_image_destroy(old_one);
    sunlit_image_destroy(old_three);
    sunlit_device_destroy(one);
    sunlit_device_destroy(two);
}

/* ---- reference counts ----------------------------------------------------------- */

static void test_reference_counts(void)
{
    float rgb[2 * 1 * 3] = {1, 2, 3, 4, 5, 6};
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create(2, 1, rgb, &image));
    CHECK(sunlit_image_reference_count(image) == 1);
    sunlit_image_retain(image);          /* a scene keeps it */
    CHECK(sunlit_image_reference_count(image) == 2);
    sunlit_image_destroy(image);         /* the caller lets go early */
    CHECK(sunlit_image_reference_count(image) == 1);
    CHECK(sunlit_image_pixels(image)[5] == 6.0f); /* still alive (valgrind: no use after free) */
    sunlit_image_release(image);         /* the scene lets go: freed */
    sunlit_image_retain(NULL);
    sunlit_image_release(NULL);
    CHECK(sunlit_image_reference_count(NULL) == 0);

    /* A clone is its own image with its own count. */
    CHECK_OK(sunlit_image_create(2, 1, rgb, &image));
    sunlit_image *copy = NULL;
    CHECK_OK(sunlit_image_clone(image, &copy));
    CHECK(sunlit_image_reference_count(copy) == 1);
    sunlit_image_destroy(image);
    sunlit_image_destroy(copy);

    double sigma[2] = {0, 90}, theta[2] = {0, 180}, phi[2] = {0, 180};
    sunlit_brdf *brdf = NULL;
    CHECK_OK(sunlit_brdf_create(2, sigma, 2, theta, 2, phi, &brdf));
    CHECK(sunlit_brdf_reference_count(brdf) == 1);
    sunlit_brdf_retain(brdf);
    sunlit_brdf_retain(brdf);
    CHECK(sunlit_brdf_reference_count(brdf) == 3);
    sunlit_brdf_destroy(brdf);
    sunlit_brdf_release(brdf);
    CHECK(sunlit_brdf_reference_count(brdf) == 1);
    CHECK(sunlit_brdf_axis_size(brdf, SUNLIT_BRDF_AXIS_THETA) == 2);
    sunlit_brdf_release(brdf);
    sunlit_brdf_retain(NULL);
    sunlit_brdf_release(NULL);
    CHECK(sunlit_brdf_reference_count(NULL) == 0);
}

/* Retain and release from several threads at once: the count ends where it
 * started (atomic), and the last release frees. */
static void *churn(void *argument)
{
    sunlit_image *image = argument;
    for (int k = 0; k < 100000; ++k) {
        sunlit_image_retain(image);
        sunlit_image_release(image);
    }
    return NULL;
}

static void test_reference_counts_threads(void)
{
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create(1, 1, NULL, &image));
    pthread_t threads[4];
    for (int t = 0; t < 4; ++t)
        CHECK(pthread_create(&threads[t], NULL, churn, image) == 0);
    for (int t = 0; t < 4; ++t)
        pthread_join(threads[t], NULL);
    CHECK(sunlit_image_reference_count(image) == 1);
    sunlit_image_destroy(image);
}

/* ---- caller buffers ------------------------------------------------------------- */

static void test_buffers(void)
{
    enum { W = 5, H = 3, STRIDE_FLOATS = W * 4 + 3 }; /* 3 floats of padding per row */
    const size_t stride = STRIDE_FLOATS * sizeof(float);
    float blender[H * STRIDE_FLOATS];
    /* Blender's order: buffer row 0 is the image's bottom row. Every value
     * distinct; padding and alpha marked. */
    for (int r = 0; r < H; ++r)
        for (int k = 0; k < STRIDE_FLOATS; ++k)
            blender[r * STRIDE_FLOATS + k] =
                k < W * 4 ? (k % 4 == 3 ? 0.25f : 100.0f * r + k + 0.5f) : -7.0f;
    blender[1 * STRIDE_FLOATS + 4 * 2 + 1] = NAN; /* kept as given */
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create_from_buffer(W, H, 4, stride, 1, blender, &image));
    if (!image)
        return;
    CHECK(sunlit_image_width(image) == W && sunlit_image_height(image) == H);
    const float *px = sunlit_image_pixels(image);
    int placed = 1;
    for (int row = 0; row < H; ++row)
        for (int i = 0; i < W; ++i)
            for (int c = 0; c < 3; ++c) {
                float want = blender[(H - 1 - row) * STRIDE_FLOATS + 4 * i + c];
                float got = px[3 * (row * W + i) + c];
                placed &= isnan(want) ? isnan(got) : got == want;
            }
    CHECK(placed);
    CHECK(sunlit_image_nits_per_unit(image, NULL) == 1.0);

    /* Back out the same way: the same floats, alpha 1, padding untouched. */
    size_t needed = 0;
    CHECK_OK(sunlit_image_copy_to_buffer(image, 4, stride, 1, NULL, 0, &needed));
    CHECK(needed == (H - 1) * stride + W * 4 * sizeof(float));
    float back[H * STRIDE_FLOATS];
    for (int k = 0; k < H * STRIDE_FLOATS; ++k)
        back[k] = -7.0f;
    /* One byte short fails, writes nothing and says how much is needed. */
    size_t told = 0;
    CHECK_STATUS(sunlit_image_copy_to_buffer(image, 4, stride, 1, back, needed - 1, &told),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(told == needed);
    char needed_text[32];
    snprintf(needed_text, sizeof needed_text, "%zu are needed", needed);
    CHECK(strstr(sunlit_last_error(), needed_text) != NULL);
    CHECK(back[0] == -7.0f);
    CHECK_OK(sunlit_image_copy_to_buffer(image, 4, stride, 1, back, needed, NULL));
    int round_trip = 1;
    for (int k = 0; k < H * STRIDE_FLOATS; ++k) {
        float want = (k % STRIDE_FLOATS) < W * 4 && (k % STRIDE_FLOATS) % 4 == 3 ? 1.0f
                                                                                 : blender[k];
        round_trip &= isnan(want) ? isnan(back[k]) : back[k] == want;
    }
    CHECK(round_trip);

    /* Top-down, packed RGB, exactly the image's own pixels. */
    float packed[W * H * 3];
    CHECK_OK(sunlit_image_copy_to_buffer(image, 3, 0, 0, packed, sizeof packed, &needed));
    CHECK(needed == sizeof packed);
    CHECK(memcmp(packed, px, sizeof packed) == 0);
    sunlit_image *again = NULL;
    CHECK_OK(sunlit_image_create_from_buffer(W, H, 3, 0, 0, packed, &again));
    CHECK(again && memcmp(sunlit_image_pixels(again), px, sizeof packed) == 0);
    sunlit_image_destroy(again);

    /* Grey, replicated; a 1x1 image; the pole row of a 2x1. */
    float grey[2] = {3.5f, -1.0f};
    CHECK_OK(sunlit_image_create_from_buffer(2, 1, 1, 0, 1, grey, &again));
    if (again) {
        const float *g = sunlit_image_pixels(again);
        CHECK(g[0] == 3.5f && g[1] == 3.5f && g[2] == 3.5f);
        CHECK(g[3] == -1.0f && g[4] == -1.0f && g[5] == -1.0f);
        sunlit_image_destroy(again);
    }
    float one[4] = {1, 2, 3, 4}, out1[4] = {0, 0, 0, 0};
    CHECK_OK(sunlit_image_create_from_buffer(1, 1, 4, 0, 1, one, &again));
    CHECK_OK(sunlit_image_copy_to_buffer(again, 4, 0, 1, out1, sizeof out1, NULL));
    CHECK(out1[0] == 1 && out1[1] == 2 && out1[2] == 3 && out1[3] == 1.0f);
    sunlit_image_destroy(again);

    /* Bad input, each with its reason. */
    again = NULL;
    CHECK_STATUS(sunlit_image_create_from_buffer(W, H, 2, 0, 0, packed, &again),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "2 channels") != NULL);
    CHECK_STATUS(sunlit_image_create_from_buffer(W, H, 4, W * 4 * 4 - 4, 0, blender, &again),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "shorter than a row") != NULL);
    CHECK_STATUS(sunlit_image_create_from_buffer(W, H, 4, stride + 2, 0, blender, &again),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "multiple of 4") != NULL);
    CHECK_STATUS(sunlit_image_create_from_buffer(0, H, 4, 0, 0, blender, &again),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_image_create_from_buffer(W, H, 4, 0, 0, NULL, &again),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "data is NULL") != NULL);
    CHECK_STATUS(sunlit_image_create_from_buffer(W, H, 4, 0, 0, blender, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(again == NULL);
    CHECK_STATUS(sunlit_image_copy_to_buffer(image, 1, 0, 0, packed, sizeof packed, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_image_copy_to_buffer(NULL, 3, 0, 0, packed, sizeof packed, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    /* A stride so large that the rows pass the allocation ceiling. */
    CHECK_STATUS(sunlit_image_create_from_buffer(W, 1 << 20, 4, (size_t)1 << 20, 0, blender,
                                                 &again),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "limit") != NULL);
    sunlit_image_destroy(image);
}

int main(void)
{
    test_parallel_for_deterministic();
    test_worker_error();
    test_cancel_and_tasks();
    test_nested();
    test_fork();
    test_device_lifetime();
    test_embree_errors();
    test_sky_render_on_devices();
    test_reference_counts();
    test_reference_counts_threads();
    test_buffers();
    return check_report("test_device");
}
