/*
 * bench_render_threads.c — the render's thread scaling: the same render
 * (tests/c/render_scene.h: a Lambertian ground and cube under a smooth
 * sky, 320 x 180, 16 samples, 4 bounces) on a 1-thread and a 2-thread
 * device in one run, the best of REPEATS each.
 *
 * Prints per thread count: render_s (the render's own time, start to end,
 * from sunlit_render_get_stats), call_s (the whole call as a client sees
 * it: create + run + read the combined pass), cpu_s and cores_used (CPU
 * time over call_s: below the thread count when the machine is shared,
 * which caps the scaling), rays/s, and last the line
 * thread_scaling=<render_s(1) / render_s(2)> (goal >= 1.8 on 2 cores).
 * Usage: bench_render_threads [REPEATS] (default 3).
 */
#include "sunlit.h"

#include "bench_util.h"
#include "../tests/c/render_scene.h"

#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>

/* CPU seconds this process has used (all threads): with render_s it shows
 * how many cores the render really had, which on a shared machine can be
 * fewer than its threads. */
static double cpu_seconds(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec + u.ru_stime.tv_sec +
           1e-6 * u.ru_stime.tv_usec;
}

static void ok(sunlit_status status, const char *what)
{
    if (status != SUNLIT_OK) {
        fprintf(stderr, "bench_render_threads: %s: %s: %s\n", what, sunlit_status_name(status),
                sunlit_last_error());
        exit(1);
    }
}

typedef struct figures {
    double render_s, call_s, cpu_s, rays_per_second;
    int64_t rays;
} figures;

static figures run_once(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params params;
    sunlit_render_params_init(&params);
    params.width = 320;
    params.height = 180;
    params.samples = 16;
    params.samples_per_pass = 4;
    params.max_bounces = 4;
    float *pixels = malloc(sizeof(float) * 4 * 320 * 180);
    double t0 = bench_now(), c0 = cpu_seconds();
    sunlit_render *render = NULL;
    ok(sunlit_render_create(scene, &camera, &params, &render), "create");
    ok(sunlit_render_run(render), "run");
    ok(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, pixels, 4, 0, 0), "read");
    double t1 = bench_now(), c1 = cpu_seconds();
    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    ok(sunlit_render_get_stats(render, &stats), "stats");
    sunlit_render_destroy(render);
    free(pixels);
    figures f = {stats.elapsed_s, t1 - t0, c1 - c0, stats.rays_per_second,
                 stats.intersection_rays + stats.occlusion_rays};
    return f;
}

int main(int argc, char **argv)
{
    int repeats = argc > 1 ? atoi(argv[1]) : 3;
    if (repeats < 1)
        repeats = 1;
    figures best[2];
    const int threads[2] = {1, 2};
    for (int k = 0; k < 2; ++k) {
        sunlit_device_params dp;
        sunlit_device_params_init(&dp);
        dp.thread_count = threads[k];
        sunlit_device *device = NULL;
        ok(sunlit_device_create(&dp, &device), "device");
        sunlit_scene *scene = NULL;
        ok(render_scene_create(device, &scene), "scene");
        run_once(scene); /* warm-up: page in the film, Embree's first use */
        for (int r = 0; r < repeats; ++r) {
            figures f = run_once(scene);
            if (r == 0 || f.render_s < best[k].render_s)
                best[k] = f;
        }
        printf("threads=%d render_s=%.4f call_s=%.4f cpu_s=%.4f cores_used=%.2f rays=%lld "
               "rays_per_s=%.4g\n",
               threads[k], best[k].render_s, best[k].call_s, best[k].cpu_s,
               best[k].cpu_s / best[k].call_s, (long long)best[k].rays,
               best[k].rays_per_second);
        sunlit_scene_destroy(scene);
        sunlit_device_destroy(device);
    }
    printf("thread_scaling=%.3f\n", best[0].render_s / best[1].render_s);
    return 0;
}
