/*
 * test_render.c — the render's public API: parameters, the asynchronous
 * protocol, determinism, the adaptive stop, the error estimate, passes.
 *
 * What is proved (scene: tests/c/render_scene.h, a Lambertian ground and
 * cube under a smooth sky):
 *   - every bad field of the render params is refused, the message naming
 *     it; NULL arguments, an uncommitted scene, start twice, wait before
 *     start are refused; a 1 x 1 image renders;
 *   - determinism, for each sampler (independent, Sobol): the same seed
 *     gives the same bits on a 1- and a 2-thread device, with 8- and
 *     64-pixel tiles, with samples_per_pass 1 and 4, and a border render
 *     equals the same pixels of the full one; so do adaptive renders given
 *     a noise_reference; another seed or the other sampler another image;
 *   - cancel at many random moments: wait returns OK or CANCELLED, the
 *     film holds whole passes only (every pixel the same sample count,
 *     passes_done x samples_per_pass), also when read while running;
 *   - two renders at once (two scenes, one device and two devices) give
 *     what they give alone;
 *   - the pixel limit: 16384 x 16385 is refused naming 2^28; 16384 x 8192
 *     is created (outside sanitizer runs, if the machine has the memory);
 *   - the noise threshold: sky pixels (zero variance) stop at min_samples,
 *     surface pixels go on; every stopped pixel is under the threshold;
 *     fewer samples in all;
 *   - the estimated relative error (progress) is within 1.5x of the error
 *     measured against a reference render of 4096 samples, under the
 *     smooth sky and with a small bright light in the map, with either
 *     sampler (the samples' variance for the independent one, the spread
 *     of the two replicates for Sobol); Sobol's samples' variance alone
 *     (what the estimate was before the replicates) is more than 1.5x off,
 *     so the check can fail;
 *   - the time limit stops a long render after the pass that crosses it;
 *   - readback: channels, stride and flip against the packed read; the EXR
 *     reads back; stats add up (depths = sources = total, camera rays =
 *     samples taken, recommended_max_bounces within max_bounces).
 */
#include "check.h"
#include "render_scene.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define UNDER_SANITIZER 1
#endif
#endif
#ifndef UNDER_SANITIZER
#define UNDER_SANITIZER 0
#endif

static sunlit_render_params small_params(int width, int height, int samples)
{
    return render_scene_params(width, height, samples, 7);
}

/* Render and read every pass into one buffer: combined (4), albedo (3),
 * normal (3), variance (3), count (1) per pixel. */
typedef struct passes {
    int pixels;
    float *data; /* 14 floats per pixel */
} passes;

/* No CHECK here: it runs on several threads at once in test_two_at_once,
 * and the check counters are plain ints. The first failure is returned. */
static sunlit_status read_all(const sunlit_render *render, int pixels, passes *out)
{
    out->pixels = pixels;
    out->data = calloc((size_t)pixels * 14, sizeof(float));
    if (!out->data)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    float *p = out->data;
    const sunlit_pass which[5] = {SUNLIT_PASS_COMBINED, SUNLIT_PASS_ALBEDO, SUNLIT_PASS_NORMAL,
                                  SUNLIT_PASS_VARIANCE, SUNLIT_PASS_SAMPLE_COUNT};
    const int channels[5] = {4, 3, 3, 3, 1};
    for (int k = 0; k < 5; ++k) {
        sunlit_status s = sunlit_render_read_pass(render, which[k], p, channels[k], 0, 0);
        if (s != SUNLIT_OK)
            return s;
        p += (size_t)channels[k] * pixels;
    }
    return SUNLIT_OK;
}

static sunlit_status render_passes(sunlit_scene *scene, const sunlit_render_params *p,
                                   passes *out)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render *render = NULL;
    sunlit_status s = sunlit_render_create(scene, &camera, p, &render);
    if (s != SUNLIT_OK)
        return s;
    s = sunlit_render_run(render);
    int w = p->border_width ? p->border_width : p->width;
    int h = p->border_height ? p->border_height : p->height;
    sunlit_status r = read_all(render, w * h, out);
    sunlit_render_destroy(render);
    return s != SUNLIT_OK ? s : r;
}

static int same_bits(const passes *a, const passes *b)
{
    return a->pixels == b->pixels &&
           memcmp(a->data, b->data, (size_t)a->pixels * 14 * sizeof(float)) == 0;
}

/* ---- parameters -------------------------------------------------------------- */

static void expect_refused(sunlit_scene *scene, const sunlit_render_params *p, const char *field)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render *render = (sunlit_render *)1;
    CHECK_STATUS(sunlit_render_create(scene, &camera, p, &render), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(render == NULL);
    ++check_count;
    if (!strstr(sunlit_last_error(), field)) {
        ++check_failures;
        fprintf(stderr, "message \"%s\" does not name %s\n", sunlit_last_error(), field);
    }
}

static void test_bad_params(sunlit_scene *scene)
{
    sunlit_render_params base = small_params(32, 16, 4), p;
    p = base; p.width = 0; expect_refused(scene, &p, "params.width");
    p = base; p.sampler = 2; expect_refused(scene, &p, "params.sampler");
    p = base; p.sampler = -1; expect_refused(scene, &p, "params.sampler");
    p = base; p.height = 70000; expect_refused(scene, &p, "params.height");
    p = base; p.border_width = -1; expect_refused(scene, &p, "params.border_width");
    p = base; p.border_x = 30; p.border_width = 8; p.border_height = 4;
    expect_refused(scene, &p, "params.border");
    p = base; p.border_y = -1; p.border_width = 8; p.border_height = 4;
    expect_refused(scene, &p, "params.border");
    p = base; p.samples = 0; expect_refused(scene, &p, "params.samples");
    p = base; p.noise_threshold = -0.1; expect_refused(scene, &p, "params.noise_threshold");
    p = base; p.noise_threshold = NAN; expect_refused(scene, &p, "params.noise_threshold");
    p = base; p.noise_reference = INFINITY; expect_refused(scene, &p, "params.noise_reference");
    p = base; p.min_samples = 0; expect_refused(scene, &p, "params.min_samples");
    p = base; p.time_limit_s = -1; expect_refused(scene, &p, "params.time_limit_s");
    p = base; p.max_bounces = -1; expect_refused(scene, &p, "params.max_bounces");
    p = base; p.max_bounces = 2000; expect_refused(scene, &p, "params.max_bounces");
    p = base; p.rr_start_bounce = -3; expect_refused(scene, &p, "params.rr_start_bounce");
    p = base; p.tile_size = 4; expect_refused(scene, &p, "params.tile_size");
    p = base; p.tile_size = 2048; expect_refused(scene, &p, "params.tile_size");
    p = base; p.filter_width_px = 0; expect_refused(scene, &p, "params.filter_width_px");
    p = base; p.filter_width_px = NAN; expect_refused(scene, &p, "params.filter_width_px");
    p = base; p.samples_per_pass = 0; expect_refused(scene, &p, "params.samples_per_pass");
    p = base; p.size = 3; expect_refused(scene, &p, "sunlit_render_params");
    /* A bad camera reaches the same call. */
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    camera.focal_length_mm = -5;
    sunlit_render *render = NULL;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &base, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "camera.focal_length_mm") != NULL);
    /* NULLs. */
    render_scene_camera(&camera);
    CHECK_STATUS(sunlit_render_create(NULL, &camera, &base, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_create(scene, NULL, &base, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_create(scene, &camera, NULL, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_create(scene, &camera, &base, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_start(NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_wait(NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_cancel(NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_destroy(NULL);

    /* An uncommitted scene. */
    sunlit_scene *empty = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &empty));
    CHECK_STATUS(sunlit_render_create(empty, &camera, &base, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_scene_destroy(empty);

    /* Protocol: wait before start, start twice, wait twice, bad pass. */
    CHECK_OK(sunlit_render_create(scene, &camera, &base, &render));
    CHECK_STATUS(sunlit_render_wait(render), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_OK(sunlit_render_cancel(render)); /* not running: a no-op */
    CHECK_OK(sunlit_render_start(render));
    CHECK_STATUS(sunlit_render_start(render), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_OK(sunlit_render_wait(render));
    CHECK_OK(sunlit_render_wait(render));
    float pixel[4 * 32 * 16];
    CHECK_STATUS(sunlit_render_read_pass(render, (sunlit_pass)9, pixel, 4, 0, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, pixel, 5, 0, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, pixel, 4, 8, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "row_stride_bytes") != NULL);
    CHECK_STATUS(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, NULL, 4, 0, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    CHECK_OK(sunlit_render_get_progress(render, &progress));
    CHECK(progress.state == SUNLIT_RENDER_FINISHED);
    CHECK(progress.passes_done == 4 && progress.samples_done == 4);
    CHECK_NEAR(progress.fraction_done, 1.0, 1e-12);
    sunlit_render_destroy(render);
}

static void test_one_pixel(sunlit_scene *scene)
{
    sunlit_render_params p = small_params(1, 1, 8);
    passes out;
    CHECK_OK(render_passes(scene, &p, &out));
    CHECK(out.data[13] == 8.0f);
    CHECK(isfinite(out.data[0]) && out.data[0] >= 0.0f);
    free(out.data);
}

/* ---- determinism ---------------------------------------------------------------- */

static void test_determinism(int sampler)
{
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    sunlit_device *one = NULL, *two = NULL;
    dp.thread_count = 1;
    CHECK_OK(sunlit_device_create(&dp, &one));
    dp.thread_count = 2;
    CHECK_OK(sunlit_device_create(&dp, &two));
    sunlit_scene *s1 = NULL, *s2 = NULL;
    CHECK_OK(render_scene_create(one, &s1));
    CHECK_OK(render_scene_create(two, &s2));

    sunlit_render_params p = small_params(40, 24, 6);
    p.sampler = sampler;
    p.tile_size = 8;
    passes a, b, c, d, e;
    CHECK_OK(render_passes(s1, &p, &a));
    p.tile_size = 64;
    CHECK_OK(render_passes(s2, &p, &b));
    CHECK(same_bits(&a, &b));
    p.samples_per_pass = 4; /* passes of 4, 2 */
    CHECK_OK(render_passes(s2, &p, &c));
    CHECK(same_bits(&a, &c));
    p.samples_per_pass = 1;
    /* A border render: its pixels are those of the full render. */
    p.border_x = 13;
    p.border_y = 5;
    p.border_width = 17;
    p.border_height = 11;
    p.tile_size = 8;
    CHECK_OK(render_passes(s2, &p, &d));
    int mismatches = 0;
    for (int y = 0; y < 11; ++y)
        for (int x = 0; x < 17; ++x) {
            int bi = y * 17 + x, fi = (y + 5) * 40 + (x + 13);
            const int offsets[5] = {0, 4, 7, 10, 13}, widths[5] = {4, 3, 3, 3, 1};
            for (int k = 0; k < 5; ++k)
                if (memcmp(d.data + offsets[k] * d.pixels + widths[k] * bi,
                           a.data + offsets[k] * a.pixels + widths[k] * fi,
                           (size_t)widths[k] * sizeof(float)) != 0)
                    ++mismatches;
        }
    CHECK(mismatches == 0);
    /* Adaptive renders too, given one noise reference: 1 against 2
     * threads, and the border against the full image. */
    passes f, g, k;
    p = small_params(40, 24, 64);
    p.sampler = sampler;
    p.noise_threshold = 0.05;
    p.noise_reference = 0.01;
    p.min_samples = 4;
    p.samples_per_pass = 2;
    CHECK_OK(render_passes(s1, &p, &f));
    CHECK_OK(render_passes(s2, &p, &g));
    CHECK(same_bits(&f, &g));
    int stopped_early = 0;
    for (int i = 0; i < f.pixels; ++i)
        stopped_early += f.data[13 * f.pixels + i] < 64.0f;
    CHECK(stopped_early > 0);
    p.border_x = 13;
    p.border_y = 5;
    p.border_width = 17;
    p.border_height = 11;
    CHECK_OK(render_passes(s2, &p, &k));
    int adaptive_mismatches = 0;
    for (int y = 0; y < 11; ++y)
        for (int x = 0; x < 17; ++x)
            adaptive_mismatches += memcmp(k.data + 4 * (y * 17 + x),
                                          f.data + 4 * ((y + 5) * 40 + x + 13),
                                          4 * sizeof(float)) != 0 ||
                                   k.data[13 * k.pixels + y * 17 + x] !=
                                       f.data[13 * f.pixels + (y + 5) * 40 + x + 13];
    CHECK(adaptive_mismatches == 0);
    free(f.data);
    free(g.data);
    free(k.data);

    /* Another seed gives another image (the test can fail). */
    p = small_params(40, 24, 6);
    p.sampler = sampler;
    p.seed = 8;
    CHECK_OK(render_passes(s1, &p, &e));
    CHECK(!same_bits(&a, &e));
    /* And the other sampler another image. */
    p.seed = 7;
    p.sampler = sampler == SUNLIT_SAMPLER_SOBOL ? SUNLIT_SAMPLER_INDEPENDENT : SUNLIT_SAMPLER_SOBOL;
    free(e.data);
    CHECK_OK(render_passes(s1, &p, &e));
    CHECK(!same_bits(&a, &e));
    free(a.data);
    free(b.data);
    free(c.data);
    free(d.data);
    free(e.data);
    sunlit_scene_destroy(s1);
    sunlit_scene_destroy(s2);
    sunlit_device_destroy(one);
    sunlit_device_destroy(two);
}

/* ---- cancel and concurrency ------------------------------------------------------ */

/* Every pixel's sample count equals the first, and that is a whole number
 * of passes. */
static int whole_passes(const float *count, int pixels, int samples_per_pass, int passes_done)
{
    for (int i = 0; i < pixels; ++i)
        if (count[i] != count[0])
            return 0;
    if (passes_done >= 0 && count[0] != (float)(passes_done * samples_per_pass))
        return 0;
    return (int)count[0] % samples_per_pass == 0;
}

static void sleep_us(long us)
{
    struct timespec ts = {us / 1000000, (us % 1000000) * 1000};
    nanosleep(&ts, NULL);
}

static void test_cancel(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = small_params(48, 32, 400);
    p.samples_per_pass = 2;
    const int pixels = 48 * 32;
    float *count = malloc(sizeof(float) * pixels);
    uint64_t state = 0x1234567ull;
    int cancelled = 0, finished = 0, half = 0, reads_while_running = 0;
    for (int trial = 0; trial < 25; ++trial) {
        /* Every fifth render is short enough to finish before its cancel. */
        p.samples = trial % 5 == 4 ? 2 : 400;
        sunlit_render *render = NULL;
        CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
        CHECK_OK(sunlit_render_start(render));
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        long wait_us = (long)((state >> 33) % 60000); /* 0 .. 60 ms */
        if (p.samples == 2)
            wait_us = 200000;
        long waited = 0;
        while (waited < wait_us) {
            CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0));
            if (!whole_passes(count, pixels, p.samples_per_pass, -1))
                ++half;
            ++reads_while_running;
            sleep_us(3000);
            waited += 3000;
        }
        CHECK_OK(sunlit_render_cancel(render));
        sunlit_status s = sunlit_render_wait(render);
        CHECK(s == SUNLIT_OK || s == SUNLIT_ERROR_CANCELLED);
        sunlit_render_progress progress;
        sunlit_render_progress_init(&progress);
        CHECK_OK(sunlit_render_get_progress(render, &progress));
        if (s == SUNLIT_ERROR_CANCELLED) {
            ++cancelled;
            CHECK(progress.state == SUNLIT_RENDER_CANCELLED);
        } else {
            ++finished;
            CHECK(progress.state == SUNLIT_RENDER_FINISHED);
        }
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0));
        if (!whole_passes(count, pixels, p.samples_per_pass, progress.passes_done))
            ++half;
        CHECK(sunlit_render_wait(render) == s); /* the same status again */
        sunlit_render_destroy(render);
    }
    /* Destroy while running cancels and waits. */
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    CHECK_OK(sunlit_render_start(render));
    sunlit_render_destroy(render);
    CHECK(half == 0);
    CHECK(cancelled > 0 && finished > 0);
    printf("cancel: %d cancelled, %d finished, %d reads while running, %d half passes\n",
           cancelled, finished, reads_while_running, half);
    free(count);
}

typedef struct concurrent_job {
    sunlit_scene *scene;
    sunlit_render_params params;
    passes out;
    sunlit_status status;
} concurrent_job;

static void *concurrent_main(void *argument)
{
    concurrent_job *job = argument;
    job->status = render_passes(job->scene, &job->params, &job->out);
    return NULL;
}

static void test_two_at_once(void)
{
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = 2;
    sunlit_device *d1 = NULL, *d2 = NULL;
    CHECK_OK(sunlit_device_create(&dp, &d1));
    CHECK_OK(sunlit_device_create(&dp, &d2));
    sunlit_scene *a = NULL, *b = NULL, *c = NULL;
    CHECK_OK(render_scene_create(d1, &a));
    CHECK_OK(render_scene_create(d1, &b));
    CHECK_OK(render_scene_create(d2, &c));
    sunlit_render_params p = small_params(32, 24, 8);
    sunlit_render_params q = p;
    q.seed = 99;
    passes alone_p, alone_q;
    CHECK_OK(render_passes(a, &p, &alone_p));
    CHECK_OK(render_passes(a, &q, &alone_q));
    /* Same device, two scenes; then two devices. */
    for (int round = 0; round < 2; ++round) {
        concurrent_job jobs[2] = {{a, p, {0, NULL}, SUNLIT_OK},
                                  {round == 0 ? b : c, q, {0, NULL}, SUNLIT_OK}};
        pthread_t threads[2];
        for (int k = 0; k < 2; ++k)
            pthread_create(&threads[k], NULL, concurrent_main, &jobs[k]);
        for (int k = 0; k < 2; ++k)
            pthread_join(threads[k], NULL);
        CHECK(jobs[0].status == SUNLIT_OK && jobs[1].status == SUNLIT_OK);
        CHECK(same_bits(&jobs[0].out, &alone_p));
        CHECK(same_bits(&jobs[1].out, &alone_q));
        free(jobs[0].out.data);
        free(jobs[1].out.data);
    }
    free(alone_p.data);
    free(alone_q.data);
    sunlit_scene_destroy(a);
    sunlit_scene_destroy(b);
    sunlit_scene_destroy(c);
    sunlit_device_destroy(d1);
    sunlit_device_destroy(d2);
}

/* ---- limits ---------------------------------------------------------------------- */

static void test_pixel_limit(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = small_params(16384, 16385, 1);
    sunlit_render *render = NULL;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &render), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "2^28") != NULL);
    /* A border of it is fine. */
    p.border_x = 16000;
    p.border_y = 16000;
    p.border_width = 64;
    p.border_height = 32;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    sunlit_render_destroy(render);
    /* Valgrind's allocator zeroes what calloc returns, touching all 27 GB:
     * its preload library in LD_PRELOAD tells it is there. */
    const char *preload = getenv("LD_PRELOAD");
    int under_valgrind = preload && strstr(preload, "vgpreload") != NULL;
    if (UNDER_SANITIZER || under_valgrind) {
        printf("pixel limit: 16384 x 8192 not created under a sanitizer or valgrind\n");
        return;
    }
    p = small_params(16384, 8192, 1);
    sunlit_status s = sunlit_render_create(scene, &camera, &p, &render);
    CHECK(s == SUNLIT_OK || s == SUNLIT_ERROR_OUT_OF_MEMORY);
    if (s == SUNLIT_OK) {
        sunlit_render_stats stats;
        sunlit_render_stats_init(&stats);
        CHECK_OK(sunlit_render_get_stats(render, &stats));
        printf("pixel limit: 16384 x 8192 film created, %zu bytes\n", stats.film_bytes);
        CHECK(stats.film_bytes >= (size_t)16384 * 8192 * 100);
        sunlit_render_destroy(render);
    } else {
        CHECK(strstr(sunlit_last_error(), "film") != NULL);
        printf("pixel limit: 16384 x 8192 refused here: %s\n", sunlit_last_error());
    }
}

/* ---- the adaptive stop, the error estimate, the time limit ------------------------- */

static void test_noise_threshold(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = small_params(32, 24, 256);
    /* The adaptive stop's figures assume independent samples. */
    p.sampler = SUNLIT_SAMPLER_INDEPENDENT;
    p.noise_threshold = 0.02;
    p.min_samples = 8;
    p.samples_per_pass = 4;
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    CHECK_OK(sunlit_render_run(render));
    const int pixels = 32 * 24;
    float count[32 * 24], albedo[32 * 24 * 3], variance[32 * 24 * 3];
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0));
    /* The albedo pass tells the sky (0: no camera ray hit) from surfaces
     * (an opaque film's alpha is 1 on both). */
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_ALBEDO, albedo, 3, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, variance, 3, 0, 0));
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    CHECK_OK(sunlit_render_get_progress(render, &progress));
    int sky_pixels = 0, sky_at_min = 0, surface_pixels = 0, surface_more = 0;
    double total = 0.0;
    for (int i = 0; i < pixels; ++i) {
        total += count[i];
        int flat = variance[3 * i] == 0.0f && variance[3 * i + 1] == 0.0f &&
                   variance[3 * i + 2] == 0.0f;
        float seen = albedo[3 * i] + albedo[3 * i + 1] + albedo[3 * i + 2];
        if (seen == 0.0f && flat) {
            /* Sky seen directly, every sample the same map pixel: no
             * variance, so it stops at min_samples (8: whole passes of 4). */
            ++sky_pixels;
            sky_at_min += count[i] == 8.0f;
        } else if (seen > 0.0f) {
            ++surface_pixels;
            surface_more += count[i] > 8.0f;
        }
    }
    CHECK(sky_pixels > 0 && sky_at_min == sky_pixels);
    CHECK(surface_pixels > 0 && surface_more > surface_pixels / 2);
    CHECK(total < 0.8 * pixels * 256.0);
    CHECK(progress.pixels_converged > sky_pixels);
    CHECK_NEAR(progress.fraction_done, 1.0, 1e-9);
    printf("noise threshold 0.02: %.1f samples per pixel on average (of 256), %lld of %d "
           "pixels stopped, %d sky pixels at min_samples\n",
           total / pixels, (long long)progress.pixels_converged, pixels, sky_pixels);
    sunlit_render_destroy(render);
}

/* The mean relative error of a render's pixels from its samples' variance
 * alone (the variance pass, s^2 / n per channel), sqrt(s_Y^2 / n) /
 * max(Y, floor), the luminance's standard error taken as the weighted sum
 * of the channels' (channels moving together: close for these grey and
 * bluish pixels). What the Sobol sampler's estimate was before its
 * replicates, kept to show that the check below can fail. */
static double sample_variance_error(sunlit_render *render, const float *combined, int pixels,
                                    double floor)
{
    float *variance = malloc(sizeof(float) * 3 * (size_t)pixels);
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, variance, 3, 0, 0));
    double sum = 0.0;
    for (int i = 0; i < pixels; ++i) {
        const float *v = variance + 3 * i;
        const float channel_sd[3] = {sqrtf(v[0]), sqrtf(v[1]), sqrtf(v[2])};
        double y = sunlit_luminance(combined + 4 * i);
        sum += sunlit_luminance(channel_sd) / (y > floor ? y : floor) / pixels;
    }
    free(variance);
    return sum;
}

enum { ESTIMATE_W = 32, ESTIMATE_H = 24, ESTIMATE_PIXELS = ESTIMATE_W * ESTIMATE_H };

/* The converged picture the estimates are measured against. */
typedef struct estimate_reference {
    float rgba[ESTIMATE_PIXELS * 4];
    double error;     /* its own estimated mean relative error */
    double floor;     /* 1e-3 x its mean luminance */
} estimate_reference;

static void render_estimate_reference(sunlit_scene *scene, estimate_reference *out)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params ref = small_params(ESTIMATE_W, ESTIMATE_H, 4096);
    ref.sampler = SUNLIT_SAMPLER_SOBOL;
    ref.seed = 1000;
    ref.samples_per_pass = 256;
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &ref, &render));
    CHECK_OK(sunlit_render_run(render));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->rgba, 4, 0, 0));
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    CHECK_OK(sunlit_render_get_progress(render, &progress));
    sunlit_render_destroy(render);
    out->error = progress.relative_error_mean;
    double mean_lum = 0.0;
    for (int i = 0; i < ESTIMATE_PIXELS; ++i) {
        const float *c = out->rgba + 4 * i;
        mean_lum += sunlit_luminance(c) / ESTIMATE_PIXELS;
    }
    out->floor = 1e-3 * mean_lum;
}

/* The estimate against the error measured on a reference render of 4096
 * Sobol samples per pixel (another seed), at `count` sample counts: within
 * 1.5x either way, with either sampler. The reference's own error is a few
 * tenths of a percent of the renders' (its estimate is taken out in
 * quadrature: the estimate under test, but a correction far below the
 * tolerance). */
static void check_error_estimate(sunlit_scene *scene, const char *name,
                                 const estimate_reference *reference, const int *samples,
                                 int count, int sampler)
{
    enum { W = ESTIMATE_W, H = ESTIMATE_H, PIXELS = ESTIMATE_PIXELS };
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    const double floor = reference->floor;
    const char *sampler_name = sampler == SUNLIT_SAMPLER_SOBOL ? "sobol" : "independent";
    for (int k = 0; k < count; ++k) {
        sunlit_render_params p = small_params(W, H, samples[k]);
        p.sampler = sampler;
        p.seed = 5 + k;
        p.samples_per_pass = 4;
        sunlit_render *render = NULL;
        CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
        CHECK_OK(sunlit_render_run(render));
        sunlit_render_progress progress;
        sunlit_render_progress_init(&progress);
        CHECK_OK(sunlit_render_get_progress(render, &progress));
        static float combined[PIXELS * 4];
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, combined, 4, 0, 0));
        /* Measured: E|X - mu| = sigma sqrt(2 / pi) for a normal error, so
         * mean |error| x sqrt(pi / 2) estimates the mean sigma that the
         * render's figure estimates. */
        double measured = 0.0;
        for (int i = 0; i < PIXELS; ++i) {
            const float *c = combined + 4 * i, *r = reference->rgba + 4 * i;
            double y = sunlit_luminance(c), yr = sunlit_luminance(r);
            measured += fabs(y - yr) / (yr > floor ? yr : floor) / PIXELS;
        }
        measured *= sqrt(3.14159265358979 / 2.0);
        double ref_error = reference->error;
        double measured_sigma = sqrt(fmax(measured * measured - ref_error * ref_error, 0.0));
        double ratio = progress.relative_error_mean / measured_sigma;
        printf("error estimate, %s, %s, %d spp: estimated mean %.4f (p95 %.4f), measured %.4f "
               "(reference's own %.4f): ratio %.3f\n",
               name, sampler_name, samples[k], progress.relative_error_mean,
               progress.relative_error_p95, measured_sigma, ref_error, ratio);
        CHECK(ratio > 1.0 / 1.5 && ratio < 1.5);
        CHECK(progress.relative_error_p95 >= progress.relative_error_mean * 0.5);
        if (sampler == SUNLIT_SAMPLER_SOBOL) {
            /* The samples' variance of a scrambled sequence overstates
             * its error: this check would fail without the replicates. */
            double naive = sample_variance_error(render, combined, PIXELS, floor);
            printf("error estimate, %s, sobol, %d spp: from the samples' variance %.4f, "
                   "ratio %.3f\n",
                   name, samples[k], naive, naive / measured_sigma);
            if (!strcmp(name, "smooth sky"))
                CHECK(naive / measured_sigma > 1.5);
        }
        sunlit_render_destroy(render);
    }
}

static void test_error_estimate(sunlit_scene *scene)
{
    static estimate_reference reference;
    const int smooth[2] = {16, 64};
    render_estimate_reference(scene, &reference);
    check_error_estimate(scene, "smooth sky", &reference, smooth, 2, SUNLIT_SAMPLER_INDEPENDENT);
    check_error_estimate(scene, "smooth sky", &reference, smooth, 2, SUNLIT_SAMPLER_SOBOL);
    /* One map pixel of radiance 50000 (0.0083 sr at 31 degrees elevation:
     * 98% of the map's power), not extracted: heavy-tailed pixels, where a
     * pixel's own variance runs low. */
    sunlit_scene *sunny = NULL;
    sunlit_environment *sky = NULL;
    CHECK_OK(render_scene_create(NULL, &sunny));
    CHECK_OK(render_scene_sky_sun(64, 32, 50000.0, &sky));
    CHECK_OK(sunlit_scene_set_environment(sunny, sky));
    sunlit_environment_destroy(sky);
    CHECK_OK(sunlit_scene_commit(sunny));
    const int bright[1] = {64};
    render_estimate_reference(sunny, &reference);
    check_error_estimate(sunny, "sun in the map", &reference, bright, 1,
                         SUNLIT_SAMPLER_INDEPENDENT);
    check_error_estimate(sunny, "sun in the map", &reference, bright, 1, SUNLIT_SAMPLER_SOBOL);
    sunlit_scene_destroy(sunny);
}

static void test_time_limit(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = small_params(32, 24, 1000000);
    p.time_limit_s = 0.3;
    p.samples_per_pass = 2;
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    CHECK_OK(sunlit_render_run(render));
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    CHECK_OK(sunlit_render_get_progress(render, &progress));
    CHECK(progress.state == SUNLIT_RENDER_FINISHED);
    CHECK(progress.elapsed_s >= 0.3);
    /* It stopped on the limit, not on the sample count: far from the
     * million samples asked. How soon after the limit it stopped is a
     * time, which a shared machine makes no verdict of (it is printed;
     * bench_render_threads measures pass times). */
    CHECK(progress.passes_done >= 1 && progress.passes_done < 500000);
    CHECK(progress.fraction_done < 0.01);
    printf("time limit 0.3 s: stopped at %.3f s after %d passes\n", progress.elapsed_s,
           progress.passes_done);
    sunlit_render_destroy(render);
}

/* ---- passes and stats --------------------------------------------------------------- */

static void test_readback_and_stats(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    const int w = 24, h = 16;
    sunlit_render_params p = small_params(w, h, 8);
    p.max_bounces = 6;
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    CHECK_OK(sunlit_render_run(render));
    float packed[24 * 16 * 4];
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, packed, 4, 0, 0));
    /* RGB, flipped, rows of 80 floats (72 used). */
    enum { STRIDE = 80 };
    float strided[16 * STRIDE];
    for (int i = 0; i < 16 * STRIDE; ++i)
        strided[i] = -1.0f;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, strided, 3,
                                     STRIDE * sizeof(float), 1));
    int wrong = 0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                wrong += strided[(h - 1 - y) * STRIDE + 3 * x + c] != packed[(y * w + x) * 4 + c];
        for (int k = 3 * w; k < STRIDE; ++k)
            wrong += strided[y * STRIDE + k] != -1.0f;
    }
    CHECK(wrong == 0);

    /* EXR: written atomically, read back equal. */
    /* A fresh folder in the working directory (the build folder under
     * ctest). */
    char folder[] = "sunlit-test-render-XXXXXX", path[64];
    CHECK(mkdtemp(folder) != NULL);
    snprintf(path, sizeof path, "%s/combined.exr", folder);
    CHECK_OK(sunlit_render_write_exr(render, SUNLIT_PASS_COMBINED, path));
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_load(path, &image));
    if (image) {
        CHECK(sunlit_image_width(image) == w && sunlit_image_height(image) == h);
        const float *rgb = sunlit_image_pixels(image);
        int differ = 0;
        for (int i = 0; i < w * h; ++i)
            for (int c = 0; c < 3; ++c)
                differ += rgb[3 * i + c] != packed[4 * i + c];
        CHECK(differ == 0);
        sunlit_image_destroy(image);
    }
    remove(path);
    rmdir(folder);
    CHECK_STATUS(sunlit_render_write_exr(render, SUNLIT_PASS_COMBINED,
                                         "/nonexistent-dir/x.exr"),
                 SUNLIT_ERROR_IO);

    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    CHECK_OK(sunlit_render_get_stats(render, &stats));
    double depth_sum = 0.0;
    for (int d = 0; d < SUNLIT_RENDER_MAX_DEPTHS; ++d)
        depth_sum += stats.energy_by_depth[d];
    double source_sum = stats.energy_background + stats.energy_environment +
                        stats.energy_parallel + stats.energy_lamps + stats.energy_emission;
    CHECK_REL(depth_sum, stats.energy_total, 1e-9);
    CHECK_REL(source_sum, stats.energy_total, 1e-4);
    CHECK(stats.energy_background > 0.0 && stats.energy_environment > 0.0);
    CHECK(stats.energy_lamps == 0.0 && stats.energy_emission == 0.0);
    CHECK(stats.energy_by_depth[8] == 0.0); /* max_bounces 6: depths 0..7 */
    CHECK(stats.recommended_max_bounces >= 0 && stats.recommended_max_bounces <= 6);
    CHECK(stats.camera_rays == (int64_t)w * h * 8);
    CHECK(stats.intersection_rays >= stats.camera_rays);
    CHECK(stats.occlusion_rays > 0);
    CHECK(stats.rays_per_second > 0.0);
    CHECK(stats.film_bytes > (size_t)w * h * 100);
    /* The energy the depths report is the image's: the sum over pixels of
     * the mean's luminance, times the samples. */
    double image_energy = 0.0;
    for (int i = 0; i < w * h; ++i)
        image_energy += (0.2126 * packed[4 * i] + 0.7152 * packed[4 * i + 1] +
                         0.0722 * packed[4 * i + 2]) * 8.0;
    CHECK_REL(stats.energy_total, image_energy, 1e-4);
    /* Struct sizes are checked. */
    stats.size = 1;
    CHECK_STATUS(sunlit_render_get_stats(render, &stats), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    progress.size = 1;
    CHECK_STATUS(sunlit_render_get_progress(render, &progress), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_destroy(render);
}

int main(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (!scene)
        return check_report("test_render");
    test_bad_params(scene);
    test_one_pixel(scene);
    test_determinism(SUNLIT_SAMPLER_INDEPENDENT);
    test_determinism(SUNLIT_SAMPLER_SOBOL);
    test_cancel(scene);
    test_two_at_once();
    test_pixel_limit(scene);
    test_noise_threshold(scene);
    test_error_estimate(scene);
    test_time_limit(scene);
    test_readback_and_stats(scene);
    sunlit_scene_destroy(scene);
    return check_report("test_render");
}
