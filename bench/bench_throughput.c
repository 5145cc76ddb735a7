/*
 * bench_throughput.c — rays per second through the whole integrator
 * against raw Embree on the same rays (white-box: links the object
 * library for the integrator and its ray record).
 *
 * One run, per scene (bench_scenes.h: all-Lambertian, then glossy with a
 * GGX conductor and a car-paint table), under the CIE clear sky with its
 * sun extracted:
 *   1. record: trace every path once with a ray record on each pool
 *      thread (every intersection and occlusion ray, in order);
 *   2. integrator: trace the same paths again without recording, timed;
 *      rays = the integrator's own counters;
 *   3. raw Embree: replay each thread's recorded rays through rtcIntersect1
 *      / rtcOccluded1 on the same pool, timed;
 * throughput ratio = (integrator rays / s) / (raw rays / s): the share of
 * the time the integrator spends tracing rather than shading, sampling and
 * bookkeeping (goal >= 0.6 on the Lambertian scene). Then the whole public
 * render of the same image, create to readback, for the rays/s a user sees.
 *
 * Prints each scene's figures and ends with `throughput_ratio=X` (the
 * Lambertian scene's).
 *
 * The sky is 1024 x 512 by default; --sky-width 8192 takes the environment
 * to the size of a production HDRI, where its tables no longer fit in the
 * caches. --sphere-rings R tessellates the two spheres with 4 R^2
 * triangles each (48 by default: 9216; 512 gives a million, a car's
 * worth), which makes each ray dearer to Embree and the integrator's
 * share smaller.
 *
 * --scene lambert|glossy runs one scene only (for a profiler; the last line
 * is then that scene's ratio). Phases 2 and 3 run alternately --repeat N
 * times (3 by default) and the fastest of each counts: the machine may be
 * shared, and time lost to other work is no property of the tracer. The
 * ratio over CPU time (process CPU seconds per phase) is printed beside
 * the wall-time one; throughput_ratio is the wall-time one.
 *
 * usage: bench_throughput [--quick] [--threads N] [--sky-width W] [--sphere-rings R]
 *                         [--scene lambert|glossy] [--repeat N]
 */
#include "bench_scenes.h"
#include "bench_util.h"

#include "device/device.h"
#include "render/integrator.h"
#include "render/ray_record.h"
#include "render/sampler.h"
#include "scene/scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIDTH 160
#define HEIGHT 90

typedef struct job {
    const sunlit_scene *scene;
    sunlit__integrator_params params;
    int spp;
    double camera[16];
    double tan_half_fov;
    sunlit__integrator_thread threads[SUNLIT__POOL_MAX_THREADS];
    sunlit__ray_record records[SUNLIT__POOL_MAX_THREADS];
    double radiance_sum; /* per chunk would be deterministic; a checksum only */
    int replay;          /* phase 3: replay records instead of integrating */
    int64_t replay_hits[SUNLIT__POOL_MAX_THREADS];
} job;

/* A pinhole ray through pixel (x, y)'s centre plus a jitter, world frame. */
static void camera_ray(const job *j, int x, int y, float jx, float jy, float origin[3],
                       float direction[3])
{
    const double aspect = (double)WIDTH / HEIGHT;
    const double px = (2.0 * (x + jx) / WIDTH - 1.0) * j->tan_half_fov;
    const double py = (1.0 - 2.0 * (y + jy) / HEIGHT) * j->tan_half_fov / aspect;
    const double local[3] = {px, py, -1.0};
    double d[3], len = 0.0;
    for (int r = 0; r < 3; ++r) {
        d[r] = j->camera[4 * r] * local[0] + j->camera[4 * r + 1] * local[1] +
               j->camera[4 * r + 2] * local[2];
        len += d[r] * d[r];
    }
    len = sqrt(len);
    for (int r = 0; r < 3; ++r) {
        direction[r] = (float)(d[r] / len);
        origin[r] = (float)j->camera[4 * r + 3];
    }
}

static sunlit_status chunk(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                           int thread_index)
{
    (void)chunk_index;
    job *j = (job *)context;
    if (j->replay) {
        for (int64_t t = begin; t < end; ++t)
            j->replay_hits[t] = sunlit__ray_record_replay(sunlit__scene_embree(j->scene),
                                                          &j->records[t]);
        return SUNLIT_OK;
    }
    sunlit__integrator_thread *thread = &j->threads[thread_index];
    for (int64_t pixel = begin; pixel < end; ++pixel) {
        const int x = (int)(pixel % WIDTH), y = (int)(pixel / WIDTH);
        for (int s = 0; s < j->spp; ++s) {
            sunlit__sampler sampler;
            sunlit__sampler_start(&sampler, (uint32_t)x, (uint32_t)y, (uint32_t)s, 7);
            const float jx = sunlit__sampler_next(&sampler), jy = sunlit__sampler_next(&sampler);
            float origin[3], direction[3];
            camera_ray(j, x, y, jx, jy, origin, direction);
            sunlit__path_result result;
            sunlit__integrate(j->scene, &j->params, origin, direction, 0.0f, INFINITY,
                              &sampler, thread, &result);
        }
    }
    return SUNLIT_OK;
}

static int64_t thread_rays(const job *j, int threads)
{
    int64_t total = 0;
    for (int t = 0; t < threads; ++t)
        total += j->threads[t].intersection_rays + j->threads[t].occlusion_rays;
    return total;
}

static int sphere_rings = 48;
static int repeats = 3;
static double run_scene(sunlit_device *device, sunlit_environment *env, bench_material_set set,
                        const char *name, int spp)
{
    sunlit_scene *scene = bench_scene_create(device, env, set, sphere_rings);
    const int threads = sunlit_device_thread_count(device);
    job *j = (job *)calloc(1, sizeof *j);
    if (!j) {
        fprintf(stderr, "bench_throughput: out of memory\n");
        exit(1);
    }
    j->scene = scene;
    j->params.max_bounces = 8;
    j->params.rr_start_bounce = 3;
    j->params.strategy = SUNLIT__STRATEGY_MIS;
    j->spp = spp;
    sunlit_camera_params camera;
    bench_camera(&camera);
    memcpy(j->camera, camera.camera_to_world, sizeof j->camera);
    /* 35 mm on a 36 mm sensor, horizontal fit (the width is the larger side). */
    j->tan_half_fov = 0.5 * camera.sensor_width_mm / camera.focal_length_mm;
    const int64_t pixels = (int64_t)WIDTH * HEIGHT;

    /* 1. Record. A path traces at most 2 (max_bounces + 1) rays plus one
     * shadow ray per light per hit; the capacity takes a generous bound. */
    const size_t capacity = (size_t)pixels * (size_t)spp * 24u;
    for (int t = 0; t < threads; ++t) {
        bench_check(sunlit__ray_record_init(&j->records[t], capacity / (size_t)threads + capacity / 4u),
                    "ray record");
        j->threads[t].record = &j->records[t];
    }
    bench_check(sunlit__device_parallel_for(device, pixels, 64, chunk, j, NULL), "record");
    int64_t recorded = 0, dropped = 0;
    for (int t = 0; t < threads; ++t) {
        recorded += (int64_t)j->records[t].count;
        dropped += j->records[t].dropped;
        j->threads[t].record = NULL;
        j->threads[t].intersection_rays = j->threads[t].occlusion_rays = 0;
    }
    if (dropped)
        fprintf(stderr, "%s: %lld rays past the record's capacity were not replayed\n", name,
                (long long)dropped);

    /* 2. and 3., alternating, `repeats` times each; the fastest of each
     * counts (on a shared machine the others lost time to other work).
     * 2. The integrator, timed, on the same paths. 3. Raw Embree on the
     * recorded rays, one record per chunk. Wall and CPU time both. */
    double integrator_s = INFINITY, raw_s = INFINITY;
    double integrator_cpu = INFINITY, raw_cpu = INFINITY;
    int64_t integrator_rays = 0;
    for (int r = 0; r < repeats; ++r) {
        for (int t = 0; t < threads; ++t)
            j->threads[t].intersection_rays = j->threads[t].occlusion_rays = 0;
        j->replay = 0;
        double cpu = bench_cpu_now(), start = bench_now();
        bench_check(sunlit__device_parallel_for(device, pixels, 64, chunk, j, NULL), "integrate");
        integrator_s = fmin(integrator_s, bench_now() - start);
        integrator_cpu = fmin(integrator_cpu, bench_cpu_now() - cpu);
        integrator_rays = thread_rays(j, threads);

        j->replay = 1;
        cpu = bench_cpu_now();
        start = bench_now();
        bench_check(sunlit__device_parallel_for(device, threads, 1, chunk, j, NULL), "replay");
        raw_s = fmin(raw_s, bench_now() - start);
        raw_cpu = fmin(raw_cpu, bench_cpu_now() - cpu);
    }

    const double integrator_rate = integrator_rays / integrator_s;
    const double raw_rate = recorded / raw_s;
    const double ratio = integrator_rate / raw_rate;
    const double cpu_ratio = (integrator_rays / integrator_cpu) / (recorded / raw_cpu);
    printf("%s: %d threads, %d x %d px x %d spp, %lld rays (%lld replayed), best of %d\n", name,
           threads, WIDTH, HEIGHT, spp, (long long)integrator_rays, (long long)recorded, repeats);
    printf("%s: integrator %.3f s, %.2f Mrays/s; raw Embree %.3f s, %.2f Mrays/s; ratio %.3f "
           "(over CPU time %.3f)\n",
           name, integrator_s, integrator_rate * 1e-6, raw_s, raw_rate * 1e-6, ratio, cpu_ratio);

    /* The whole public render of the same image: what a user runs. */
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = WIDTH;
    p.height = HEIGHT;
    p.samples = spp;
    double start = bench_now();
    sunlit_render *render = NULL;
    bench_check(sunlit_render_create(scene, &camera, &p, &render), "render create");
    bench_check(sunlit_render_run(render), "render");
    float *rgba = (float *)malloc(sizeof(float) * 4 * (size_t)pixels);
    if (!rgba)
        exit(1);
    bench_check(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, rgba, 4, 0, 0), "read");
    const double whole_s = bench_now() - start;
    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    bench_check(sunlit_render_get_stats(render, &stats), "stats");
    printf("%s: whole render (create, run, read) %.3f s, %.2f Mrays/s over the call, "
           "%.2f Mrays/s over its passes\n",
           name, whole_s, (stats.intersection_rays + stats.occlusion_rays) / whole_s * 1e-6,
           stats.rays_per_second * 1e-6);
    free(rgba);
    sunlit_render_destroy(render);

    for (int t = 0; t < threads; ++t)
        sunlit__ray_record_free(&j->records[t]);
    free(j);
    sunlit_scene_destroy(scene);
    return ratio;
}

int main(int argc, char **argv)
{
    int quick = 0, threads = 0, sky_width = 1024;
    const char *only = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--sky-width") && i + 1 < argc)
            sky_width = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--sphere-rings") && i + 1 < argc)
            sphere_rings = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc && atoi(argv[i + 1]) > 0)
            repeats = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--scene") && i + 1 < argc &&
                 (!strcmp(argv[i + 1], "lambert") || !strcmp(argv[i + 1], "glossy")))
            only = argv[++i];
        else {
            fprintf(stderr, "usage: bench_throughput [--quick] [--threads N] [--sky-width W] "
                            "[--sphere-rings R] [--scene lambert|glossy] [--repeat N]\n");
            return 2;
        }
    }
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = threads;
    sunlit_device *device = NULL;
    bench_check(sunlit_device_create(&dp, &device), "device");

    sunlit_environment *env = bench_clear_sky_environment(sky_width);
    printf("sky: CIE clear sky with its sun, %d x %d, sun extracted\n", sky_width, sky_width / 2);

    const int spp = quick ? 4 : 16;
    double lambert = 0.0;
    if (!only || !strcmp(only, "lambert"))
        lambert = run_scene(device, env, BENCH_LAMBERT, "lambert", spp);
    if (!only || !strcmp(only, "glossy")) {
        double glossy = run_scene(device, env, BENCH_GLOSSY, "glossy_table", spp);
        if (only)
            lambert = glossy;
    }
    sunlit_environment_destroy(env);
    sunlit_device_destroy(device);
    printf("throughput_ratio=%.3f\n", lambert);
    return 0;
}
