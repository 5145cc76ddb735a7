/*
 * bench_extraction.c — the paper's central claim, measured: under a
 * panorama with a real sun, rendering with the sun extracted (residual map
 * + a parallel light, every hit samples the sun) against rendering the
 * original map importance sampled alone (luminance x solid angle, with
 * MIS), at equal wall time, both compared with one converged render of
 * the original map. Also the naive renderer (the original map, BSDF
 * sampling only) and the error against samples for max_bounces 1, 2, 4, 8.
 *
 * Maps: the CIE clear sky (type 12) with its IES sun at 45 degrees, made
 * by the sky module as `sunlit sky --sun` makes it, and Blender's
 * forest.exr when Blender's data files are installed (or --map FILE).
 *
 * Error: relative RMSE of the image, sqrt(mean over pixels and channels of
 * (x - ref)^2) / mean(ref), with the reference's own variance (its
 * variance pass, honest for the reference's independent sampler)
 * subtracted from the mean square so a finite reference does not flatter
 * the slower method. The compared renders use the default sampler.
 *
 * Output: a TSV on stdout (map, method, time_s, spp, rmse) for
 * plot_tracer.py, then per map the ratio at equal time, and a last line
 * `extraction_rmse_ratio=Y` for the CIE clear sky.
 *
 * usage: bench_extraction [--quick] [--map FILE] [--threads N]
 */
#include "bench_scenes.h"
#include "bench_util.h"

#include "render/integrator.h"
#include "render/render.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIDTH 160
#define HEIGHT 90
#define MAX_TIMES 8

typedef struct method {
    const char *name;
    int use_extraction;
    sunlit__strategy strategy;
} method;

static const method METHODS[] = {
    {"original_mis", 0, SUNLIT__STRATEGY_MIS},
    {"extracted_mis", 1, SUNLIT__STRATEGY_MIS},
    {"original_bsdf_only", 0, SUNLIT__STRATEGY_BSDF_ONLY},
};
#define METHOD_COUNT 3

typedef struct image_result {
    float *rgba;     /* WIDTH x HEIGHT x 4 */
    float *variance; /* WIDTH x HEIGHT x 3 */
    double seconds;  /* the whole call: create, run, read */
    int samples;     /* samples per pixel reached */
} image_result;

static void render_image(sunlit_scene *scene, const sunlit_render_params *params,
                         sunlit__strategy strategy, image_result *out)
{
    sunlit_camera_params camera;
    bench_camera(&camera);
    const double start = bench_now();
    sunlit_render *render = NULL;
    bench_check(sunlit_render_create(scene, &camera, params, &render), "render create");
    sunlit__render_set_strategy(render, strategy);
    bench_check(sunlit_render_run(render), "render");
    out->rgba = (float *)malloc(sizeof(float) * WIDTH * HEIGHT * 4);
    out->variance = (float *)malloc(sizeof(float) * WIDTH * HEIGHT * 3);
    if (!out->rgba || !out->variance) {
        fprintf(stderr, "bench_extraction: out of memory\n");
        exit(1);
    }
    bench_check(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->rgba, 4, 0, 0),
                "read");
    bench_check(sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, out->variance, 3, 0, 0),
                "read variance");
    out->seconds = bench_now() - start;
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    bench_check(sunlit_render_get_progress(render, &progress), "progress");
    out->samples = progress.passes_done;
    sunlit_render_destroy(render);
}

static void free_image(image_result *r)
{
    free(r->rgba);
    free(r->variance);
    r->rgba = r->variance = NULL;
}

/* Relative RMSE against the reference, the reference's variance removed. */
static double relative_rmse(const image_result *x, const image_result *ref)
{
    double square = 0.0, ref_variance = 0.0, mean = 0.0;
    const int n = WIDTH * HEIGHT;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            const double d = (double)x->rgba[4 * i + k] - ref->rgba[4 * i + k];
            square += d * d;
            ref_variance += ref->variance[3 * i + k];
            mean += ref->rgba[4 * i + k];
        }
    square /= 3.0 * n;
    ref_variance /= 3.0 * n;
    mean /= 3.0 * n;
    const double corrected = square - ref_variance;
    return sqrt(corrected > 0.0 ? corrected : 0.0) / mean;
}

static void base_params(sunlit_render_params *p, int max_bounces)
{
    sunlit_render_params_init(p);
    p->width = WIDTH;
    p->height = HEIGHT;
    p->max_bounces = max_bounces;
    p->seed = 1;
}

/* Log-log interpolation of curve (t, e) at time t0; NAN outside it. */
static double interpolate(const double *t, const double *e, int n, double t0)
{
    for (int i = 0; i + 1 < n; ++i)
        if (t[i] <= t0 && t0 <= t[i + 1]) {
            const double a = (log(t0) - log(t[i])) / (log(t[i + 1]) - log(t[i]));
            return exp((1.0 - a) * log(e[i]) + a * log(e[i + 1]));
        }
    return NAN;
}

/* Run one map; returns the equal-time RMSE ratio original / extracted. */
static double bench_map(sunlit_device *device, const char *name, sunlit_image *map,
                        int quick)
{
    sunlit_detect_params dp;
    sunlit_detect_params_init(&dp);
    sunlit_extraction *extraction = NULL;
    bench_check(sunlit_detect(map, &dp, &extraction), "detect");
    fprintf(stderr, "%s: %d source(s) extracted\n", name,
            sunlit_extraction_source_count(extraction));

    sunlit_environment *envs[2] = {NULL, NULL};
    sunlit_scene *scenes[2] = {NULL, NULL};
    for (int use = 0; use < 2; ++use) {
        sunlit_environment_params ep;
        sunlit_environment_params_init(&ep);
        ep.use_extraction = use;
        bench_check(sunlit_environment_create(map, extraction, &ep, &envs[use]), "environment");
        scenes[use] = bench_scene_create(device, envs[use], BENCH_LAMBERT, 48);
        sunlit_environment_destroy(envs[use]);
    }
    sunlit_extraction_destroy(extraction);

    /* The converged reference: the original map, MIS, many samples, with
     * the independent sampler, whose variance pass is an honest estimate of
     * its own error (with the default Sobol sampler the pass overstates the
     * error 2.6-3.2 times, docs/rendering.md "Sampler", and subtracting it
     * drove the compared renders' corrected errors below 0). The compared
     * renders keep the default sampler, as users render; their error per
     * sample is about half the independent sampler's, hence the reference's
     * 4 times more samples than when both were independent. */
    sunlit_render_params p;
    base_params(&p, 8);
    p.sampler = SUNLIT_SAMPLER_INDEPENDENT;
    p.samples = quick ? 2048 : 16384;
    image_result reference;
    render_image(scenes[0], &p, SUNLIT__STRATEGY_MIS, &reference);
    fprintf(stderr, "%s: reference %d spp in %.1f s\n", name, reference.samples,
            reference.seconds);

    const double times_full[] = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0};
    const double times_quick[] = {0.25, 0.5, 1.0};
    const double *times = quick ? times_quick : times_full;
    const int time_count = quick ? 3 : 6;
    double t[METHOD_COUNT][MAX_TIMES], e[METHOD_COUNT][MAX_TIMES];
    for (int m = 0; m < METHOD_COUNT; ++m)
        for (int i = 0; i < time_count; ++i) {
            base_params(&p, 8);
            p.samples = 1 << 20;
            p.time_limit_s = times[i];
            image_result r;
            render_image(scenes[METHODS[m].use_extraction], &p, METHODS[m].strategy, &r);
            t[m][i] = r.seconds;
            e[m][i] = relative_rmse(&r, &reference);
            printf("%s\t%s\t%.4f\t%d\t%.6g\n", name, METHODS[m].name, t[m][i], r.samples,
                   e[m][i]);
            free_image(&r);
        }

    /* Equal time: the geometric mean, over the extracted curve's points
     * inside the other's range, of the interpolated ratio. */
    double ratio[METHOD_COUNT] = {0};
    for (int m = 0; m < METHOD_COUNT; ++m) {
        if (m == 1)
            continue;
        double sum = 0.0;
        int count = 0;
        for (int i = 0; i < time_count; ++i) {
            const double other = interpolate(t[m], e[m], time_count, t[1][i]);
            if (isfinite(other) && e[1][i] > 0.0) {
                sum += log(other / e[1][i]);
                ++count;
            }
        }
        ratio[m] = count ? exp(sum / count) : NAN;
    }
    printf("# %s: RMSE original MIS / extracted at equal time = %.3f\n", name, ratio[0]);
    printf("# %s: RMSE original BSDF-only / extracted at equal time = %.3f\n", name, ratio[2]);

    /* Error against samples for max_bounces 1, 2, 4, 8 (extracted, MIS),
     * against the 8-bounce reference: where fewer bounces level off. */
    const int bounces[] = {1, 2, 4, 8};
    for (int b = 0; b < 4; ++b)
        for (int spp = 1; spp <= (quick ? 16 : 256); spp *= 4) {
            base_params(&p, bounces[b]);
            p.samples = spp;
            image_result r;
            render_image(scenes[1], &p, SUNLIT__STRATEGY_MIS, &r);
            printf("%s\tbounces_%d\t%.4f\t%d\t%.6g\n", name, bounces[b], r.seconds, r.samples,
                   relative_rmse(&r, &reference));
            free_image(&r);
        }

    free_image(&reference);
    sunlit_scene_destroy(scenes[0]);
    sunlit_scene_destroy(scenes[1]);
    return ratio[0];
}

int main(int argc, char **argv)
{
    int quick = 0, threads = 0;
    const char *extra_map = NULL;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (!strcmp(argv[i], "--map") && i + 1 < argc)
            extra_map = argv[++i];
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_extraction [--quick] [--map FILE] [--threads N]\n");
            return 2;
        }
    }
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = threads;
    sunlit_device *device = NULL;
    bench_check(sunlit_device_create(&dp, &device), "device");
    printf("map\tmethod\ttime_s\tspp\trelative_rmse\n");

    /* The CIE clear sky with its sun, as `sunlit sky --sun` draws it. */
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 1024;
    sp.include_sun = 1;
    sunlit_image *sky = NULL;
    bench_check(sunlit_sky_render(&sp, &sky, NULL, NULL), "sky");
    const double cie_ratio = bench_map(device, "cie_clear_sky", sky, quick);
    sunlit_image_destroy(sky);

    const char *forest = extra_map ? extra_map
                                   : "/usr/share/blender/datafiles/studiolights/world/forest.exr";
    sunlit_image *map = NULL;
    if (sunlit_image_load(forest, &map) == SUNLIT_OK) {
        const char *base = strrchr(forest, '/');
        bench_map(device, base ? base + 1 : forest, map, quick);
        sunlit_image_destroy(map);
    } else {
        fprintf(stderr, "bench_extraction: %s not read (%s): skipped\n", forest,
                sunlit_last_error());
    }
    sunlit_device_destroy(device);
    printf("extraction_rmse_ratio=%.3f\n", cie_ratio);
    return 0;
}
