/*
 * test_races.c — Sunlit's thread-safety promises (sunlit.h, "Thread
 * safety") exercised from several threads at once, for ThreadSanitizer
 * (./build.sh tsan) as much as for the plain run: each part compares what
 * the threads computed with the same work done on one thread, so a race
 * that corrupts a result fails here even without the sanitizer.
 *
 *   - sky renders on one shared device, and on two devices, at once: bit
 *     for bit the serial map (sunlit_sky_render_on's promise);
 *   - devices created, used and destroyed in quick succession on several
 *     threads, each with its own pool;
 *   - detection, analysis and environments built from one shared const
 *     image, while other threads retain and release it (C11 atomics): the
 *     same sources and the reference count back to 1;
 *   - each thread sees its own last error (thread-local), and a device's
 *     last error is whole (one thread's message, never a mix).
 */
#include "check.h"
#include "synthetic.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>

enum { THREADS = 4, SKY_WIDTH = 64 };

static sunlit_sky_render_params sky_params(int cie_type)
{
    sunlit_sky_render_params params;
    sunlit_sky_render_params_init(&params);
    params.width = SKY_WIDTH;
    params.cie_type = cie_type;
    params.sun_elevation_deg = 20.0 + 5.0 * cie_type;
    params.supersampling = 2;
    return params;
}

/* 1 when the two maps hold the same floats (both non-NULL, same size). */
static int same_pixels(const sunlit_image *a, const sunlit_image *b)
{
    if (!a || !b || sunlit_image_width(a) != sunlit_image_width(b) ||
        sunlit_image_height(a) != sunlit_image_height(b))
        return 0;
    size_t n = (size_t)sunlit_image_width(a) * (size_t)sunlit_image_height(a) * 3;
    return memcmp(sunlit_image_pixels(a), sunlit_image_pixels(b), n * sizeof(float)) == 0;
}

/* ---- sky renders on shared and separate devices --------------------------- */

typedef struct sky_job {
    sunlit_device *device; /* NULL: a device of its own, made and destroyed here */
    int cie_type;
    int rounds;
    const sunlit_image *expected;
    int mismatches, failures;
} sky_job;

static void *sky_worker(void *context)
{
    sky_job *job = context;
    for (int round = 0; round < job->rounds; ++round) {
        sunlit_device *device = job->device;
        if (!device) {
            sunlit_device_params dp;
            sunlit_device_params_init(&dp);
            dp.thread_count = 2;
            if (sunlit_device_create(&dp, &device) != SUNLIT_OK) {
                ++job->failures;
                continue;
            }
        }
        sunlit_sky_render_params params = sky_params(job->cie_type);
        sunlit_image *map = NULL;
        if (sunlit_sky_render_on(device, &params, &map, NULL, NULL) != SUNLIT_OK)
            ++job->failures;
        else if (!same_pixels(map, job->expected))
            ++job->mismatches;
        sunlit_image_destroy(map);
        if (!job->device)
            sunlit_device_destroy(device);
    }
    return NULL;
}

static void run_sky_jobs(sunlit_device *shared, int rounds, const char *what)
{
    sunlit_image *expected[THREADS] = {NULL};
    for (int t = 0; t < THREADS; ++t) {
        sunlit_sky_render_params params = sky_params(1 + 3 * t);
        params.threads = 1;
        CHECK_OK(sunlit_sky_render(&params, &expected[t], NULL, NULL));
    }
    sky_job jobs[THREADS];
    pthread_t threads[THREADS];
    for (int t = 0; t < THREADS; ++t) {
        jobs[t] = (sky_job){shared, 1 + 3 * t, rounds, expected[t], 0, 0};
        CHECK(pthread_create(&threads[t], NULL, sky_worker, &jobs[t]) == 0);
    }
    for (int t = 0; t < THREADS; ++t) {
        pthread_join(threads[t], NULL);
        if (jobs[t].failures || jobs[t].mismatches)
            fprintf(stderr, "%s: thread %d: %d failures, %d maps unlike the serial one\n", what,
                    t, jobs[t].failures, jobs[t].mismatches);
        CHECK(jobs[t].failures == 0);
        CHECK(jobs[t].mismatches == 0);
        sunlit_image_destroy(expected[t]);
    }
}

static void test_sky_renders(void)
{
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = 3;
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(&dp, &device));
    run_sky_jobs(device, 6, "one shared device");
    sunlit_device_destroy(device);
    /* A device per render: creation, the pool's start and its join race
     * with the other threads' renders. */
    run_sky_jobs(NULL, 4, "a device per render");
}

/* ---- one shared image ----------------------------------------------------- */

typedef struct image_job {
    sunlit_image *map; /* shared; only const calls, retain and release */
    sunlit_source expected;
    int expected_count;
    int rounds;
    int failures, mismatches;
    char failure[256]; /* the first failure's message */
} image_job;

static void image_job_failed(image_job *job)
{
    if (!job->failures++)
        snprintf(job->failure, sizeof job->failure, "%s", sunlit_last_error());
}

static void *image_worker(void *context)
{
    image_job *job = context;
    for (int round = 0; round < job->rounds; ++round) {
        sunlit_image_retain(job->map);
        sunlit_extraction *extraction = NULL;
        if (sunlit_detect(job->map, NULL, &extraction) != SUNLIT_OK) {
            image_job_failed(job);
        } else {
            sunlit_source source;
            sunlit_source_init(&source);
            int count = sunlit_extraction_source_count(extraction);
            if (count != job->expected_count ||
                sunlit_extraction_source(extraction, 0, &source) != SUNLIT_OK ||
                memcmp(source.irradiance_rgb, job->expected.irradiance_rgb,
                       sizeof source.irradiance_rgb) != 0 ||
                memcmp(source.direction, job->expected.direction, sizeof source.direction) != 0)
                ++job->mismatches;
            sunlit_environment *environment = NULL;
            if (sunlit_environment_create(job->map, extraction, NULL, &environment) !=
                SUNLIT_OK)
                image_job_failed(job);
            sunlit_environment_destroy(environment);
            sunlit_analysis analysis;
            sunlit_analysis_init(&analysis);
            if (sunlit_analyze(job->map, extraction, &analysis) != SUNLIT_OK)
                image_job_failed(job);
        }
        sunlit_extraction_destroy(extraction);
        sunlit_image_release(job->map);
    }
    return NULL;
}

static void test_shared_image(void)
{
    sunlit_image *map = syn_uniform(128, 64, 0.5f);
    double sun[3];
    sunlit_elevation_azimuth_to_direction(35.0, 120.0, sun);
    syn_add_disc(map, sun, 2.0 * 3.14159265358979323846 / 180.0, 5e4, 4); /* 2 deg */
    sunlit_extraction *serial = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &serial));
    image_job jobs[THREADS];
    pthread_t threads[THREADS];
    for (int t = 0; t < THREADS; ++t) {
        memset(&jobs[t], 0, sizeof jobs[t]);
        jobs[t].map = map;
        jobs[t].rounds = 6;
        jobs[t].expected_count = sunlit_extraction_source_count(serial);
        sunlit_source_init(&jobs[t].expected);
        CHECK_OK(sunlit_extraction_source(serial, 0, &jobs[t].expected));
        CHECK(pthread_create(&threads[t], NULL, image_worker, &jobs[t]) == 0);
    }
    for (int t = 0; t < THREADS; ++t) {
        pthread_join(threads[t], NULL);
        if (jobs[t].failures)
            fprintf(stderr, "shared image: thread %d: %d failures, the first: %s\n", t,
                    jobs[t].failures, jobs[t].failure);
        CHECK(jobs[t].failures == 0);
        CHECK(jobs[t].mismatches == 0);
    }
    CHECK(sunlit_extraction_source_count(serial) == 1);
    CHECK(sunlit_image_reference_count(map) == 1);
    sunlit_extraction_destroy(serial);
    sunlit_image_destroy(map);
}

/* ---- last errors ------------------------------------------------------------ */

typedef struct error_job {
    sunlit_device *device;
    int width; /* an invalid sky width, different per thread */
    int own_message_kept;
    int device_message_whole;
} error_job;

static void *error_worker(void *context)
{
    error_job *job = context;
    char expected[32];
    snprintf(expected, sizeof expected, "%d", job->width);
    job->own_message_kept = 1;
    job->device_message_whole = 1;
    for (int round = 0; round < 50; ++round) {
        sunlit_sky_render_params params = sky_params(1);
        params.width = job->width;
        sunlit_image *map = NULL;
        if (sunlit_sky_render_on(job->device, &params, &map, NULL, NULL) !=
            SUNLIT_ERROR_INVALID_ARGUMENT) {
            job->own_message_kept = 0;
            sunlit_image_destroy(map);
            continue;
        }
        /* This thread's message names this thread's width, whatever the
         * others failed with meanwhile. */
        if (!strstr(sunlit_last_error(), expected))
            job->own_message_kept = 0;
    }
    return NULL;
}

static void test_last_errors(void)
{
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(NULL, &device));
    error_job jobs[THREADS];
    pthread_t threads[THREADS];
    for (int t = 0; t < THREADS; ++t) {
        jobs[t] = (error_job){device, 1001 + 2 * t, 0, 0}; /* odd: refused */
        CHECK(pthread_create(&threads[t], NULL, error_worker, &jobs[t]) == 0);
    }
    for (int t = 0; t < THREADS; ++t) {
        pthread_join(threads[t], NULL);
        CHECK(jobs[t].own_message_kept);
    }
    /* The device's message is one thread's, whole. */
    sunlit_status status = SUNLIT_OK;
    const char *message = sunlit_device_last_error(device, &status);
    CHECK(status == SUNLIT_ERROR_INVALID_ARGUMENT);
    int matches = 0;
    for (int t = 0; t < THREADS; ++t) {
        char width[32];
        snprintf(width, sizeof width, "%d", jobs[t].width);
        matches += strstr(message, width) != NULL;
    }
    CHECK(matches == 1);
    sunlit_device_destroy(device);
}

int main(void)
{
    test_sky_renders();
    test_shared_image();
    test_last_errors();
    return check_report("test_races");
}
