/*
 * bench_sampler.c — the error of the independent and the Sobol sampler
 * (sunlit_render_params.sampler) against a converged reference, at equal
 * samples and at equal time (public API only).
 *
 * Scene: bench_throughput's (bench_scenes.h, "lambert" by default, or
 * --scene glossy) under the CIE clear sky with its sun extracted, 160 x 90,
 * 8 bounces, through the public render. The reference: the independent
 * sampler at --reference-spp samples (4096; 1024 with --quick), another
 * seed. Its own error is taken out: with mse(N) = c (1/N + 1/N_ref) for
 * independent samples, c comes from the independent run at 16 spp and
 * c / N_ref is subtracted from every measured mean square error.
 *
 * Printed per sampler and sample count: the RMSE of the linear RGB against
 * the reference (over pixels and channels), its ratio to the independent
 * sampler's, the render's wall time; the slope of log RMSE against log N
 * (-0.5 for independent samples); the render's own estimated relative
 * error (the progress's relative_error_mean) against the measured one,
 * mean |Y - Y_ref| / max(Y_ref, floor) x sqrt(pi / 2) over pixels (the
 * mean sigma for normal errors; the reference's own estimated error taken
 * out in quadrature), and their ratio (docs/rendering.md, "The error
 * estimate"); then equal-time runs (time_limit_s T, samples 1e6, one
 * sample per pass) and their RMSE ratio. The last line:
 * `sobol_rmse_ratio=X` (Sobol / independent RMSE at equal time, the
 * largest T).
 *
 * usage: bench_sampler [--quick] [--threads N] [--scene lambert|glossy]
 *                      [--sampler independent|sobol|both] [--reference-spp N]
 */
#include "bench_scenes.h"
#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIDTH 160
#define HEIGHT 90
#define PIXELS (WIDTH * HEIGHT)

static const char *sampler_name(int s)
{
    return s == SUNLIT_SAMPLER_SOBOL ? "sobol" : "independent";
}

/* Render and return the RGB (3 floats a pixel), the wall time and (may be
 * NULL) the render's estimated mean relative error. */
static float *render_rgb(sunlit_scene *scene, int sampler, int samples, double time_limit,
                         uint64_t seed, int samples_per_pass, double *seconds, int *spp_done,
                         double *estimated_error)
{
    sunlit_camera_params camera;
    bench_camera(&camera);
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = WIDTH;
    p.height = HEIGHT;
    p.samples = samples;
    p.time_limit_s = time_limit;
    p.seed = seed;
    p.samples_per_pass = samples_per_pass;
    p.sampler = sampler;
    double start = bench_now();
    sunlit_render *render = NULL;
    bench_check(sunlit_render_create(scene, &camera, &p, &render), "render create");
    bench_check(sunlit_render_run(render), "render");
    float *rgba = (float *)malloc(sizeof(float) * 4 * PIXELS);
    float *count = (float *)malloc(sizeof(float) * PIXELS);
    if (!rgba || !count)
        exit(1);
    bench_check(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, rgba, 4, 0, 0), "read");
    bench_check(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0),
                "read count");
    *seconds = bench_now() - start;
    if (spp_done)
        *spp_done = (int)count[0];
    if (estimated_error) {
        sunlit_render_progress progress;
        sunlit_render_progress_init(&progress);
        bench_check(sunlit_render_get_progress(render, &progress), "progress");
        *estimated_error = progress.relative_error_mean;
    }
    sunlit_render_destroy(render);
    float *rgb = (float *)malloc(sizeof(float) * 3 * PIXELS);
    if (!rgb)
        exit(1);
    for (int i = 0; i < PIXELS; ++i)
        for (int k = 0; k < 3; ++k)
            rgb[3 * i + k] = rgba[4 * i + k];
    free(rgba);
    free(count);
    return rgb;
}

static double mse(const float *a, const float *ref)
{
    double s = 0.0;
    for (int i = 0; i < 3 * PIXELS; ++i) {
        double d = (double)a[i] - (double)ref[i];
        s += d * d;
    }
    return s / (3.0 * PIXELS);
}

/* The measured mean relative error of `a` against the reference: mean
 * |Y - Y_ref| / max(Y_ref, floor) x sqrt(pi / 2), the mean sigma if the
 * errors are normal (E|X| = sigma sqrt(2 / pi)), floor 1e-3 x the
 * reference's mean luminance (the render's noise floor). */
static double measured_relative_error(const float *a, const float *ref)
{
    double mean = 0.0;
    for (int i = 0; i < PIXELS; ++i)
        mean += sunlit_luminance(ref + 3 * i) / PIXELS;
    const double floor = 1e-3 * mean;
    double sum = 0.0;
    for (int i = 0; i < PIXELS; ++i) {
        double yr = sunlit_luminance(ref + 3 * i);
        sum += fabs(sunlit_luminance(a + 3 * i) - yr) / (yr > floor ? yr : floor);
    }
    return sum / PIXELS * sqrt(3.14159265358979 / 2.0);
}

int main(int argc, char **argv)
{
    int quick = 0, threads = 0, reference_spp = 0, which = -1;
    bench_material_set set = BENCH_LAMBERT;
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--reference-spp") && i + 1 < argc && atoi(argv[i + 1]) > 0)
            reference_spp = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--scene") && i + 1 < argc &&
                 (!strcmp(argv[i + 1], "lambert") || !strcmp(argv[i + 1], "glossy")))
            set = !strcmp(argv[++i], "glossy") ? BENCH_GLOSSY : BENCH_LAMBERT;
        else if (!strcmp(argv[i], "--sampler") && i + 1 < argc &&
                 (!strcmp(argv[i + 1], "independent") || !strcmp(argv[i + 1], "sobol") ||
                  !strcmp(argv[i + 1], "both"))) {
            ++i;
            which = !strcmp(argv[i], "both") ? -1
                    : !strcmp(argv[i], "sobol") ? SUNLIT_SAMPLER_SOBOL
                                                : SUNLIT_SAMPLER_INDEPENDENT;
        } else {
            fprintf(stderr, "usage: bench_sampler [--quick] [--threads N] "
                            "[--scene lambert|glossy] [--sampler independent|sobol|both] "
                            "[--reference-spp N]\n");
            return 2;
        }
    }
    if (!reference_spp)
        reference_spp = quick ? 1024 : 4096;
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = threads;
    sunlit_device *device = NULL;
    bench_check(sunlit_device_create(&dp, &device), "device");

    sunlit_environment *env = bench_clear_sky_environment(1024);
    sunlit_scene *scene = bench_scene_create(device, env, set, 48);
    printf("scene: %s under the CIE clear sky (sun extracted), %d x %d, 8 bounces\n",
           set == BENCH_GLOSSY ? "glossy" : "lambert", WIDTH, HEIGHT);

    double ref_s, ref_error;
    float *ref = render_rgb(scene, SUNLIT_SAMPLER_INDEPENDENT, reference_spp, 0.0, 1000003u, 64,
                            &ref_s, NULL, &ref_error);
    printf("reference: independent, %d spp, %.1f s\n", reference_spp, ref_s);

    /* The reference's own error, from the independent sampler at 16 spp. */
    double t16;
    float *i16 = render_rgb(scene, SUNLIT_SAMPLER_INDEPENDENT, 16, 0.0, 1u, 4, &t16, NULL, NULL);
    const double c = mse(i16, ref) / (1.0 / 16.0 + 1.0 / reference_spp);
    const double ref_mse = c / reference_spp;
    free(i16);
    printf("reference's own RMSE (estimated): %.5f\n", sqrt(ref_mse));

    const int counts_full[5] = {4, 16, 64, 256, 1024};
    const int ncounts = quick ? 4 : 5;
    const int samplers[2] = {SUNLIT_SAMPLER_INDEPENDENT, SUNLIT_SAMPLER_SOBOL};
    double rmse[2][5] = {{0}}, secs[2][5] = {{0}};
    for (int si = 0; si < 2; ++si) {
        if (which >= 0 && samplers[si] != which)
            continue;
        for (int n = 0; n < ncounts; ++n) {
            double estimated;
            float *img = render_rgb(scene, samplers[si], counts_full[n], 0.0, 1u, 4,
                                    &secs[si][n], NULL, &estimated);
            double m = mse(img, ref) - ref_mse;
            rmse[si][n] = sqrt(m > 0.0 ? m : 0.0);
            double measured = measured_relative_error(img, ref);
            measured = sqrt(fmax(measured * measured - ref_error * ref_error, 0.0));
            free(img);
            printf("equal samples: %-11s %5d spp: RMSE %.5f, %.3f s", sampler_name(samplers[si]),
                   counts_full[n], rmse[si][n], secs[si][n]);
            if (si == 1 && rmse[0][n] > 0.0)
                printf(", ratio to independent %.3f", rmse[1][n] / rmse[0][n]);
            printf("; error estimate %.5f against measured %.5f, ratio %.3f\n", estimated,
                   measured, measured > 0.0 ? estimated / measured : 0.0);
        }
        /* Least-squares slope of log RMSE on log N. */
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (int n = 0; n < ncounts; ++n) {
            double x = log((double)counts_full[n]), y = log(rmse[si][n]);
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
        }
        double slope = (ncounts * sxy - sx * sy) / (ncounts * sxx - sx * sx);
        printf("%s: RMSE ~ N^%.3f (%d to %d spp)\n", sampler_name(samplers[si]), slope,
               counts_full[0], counts_full[ncounts - 1]);
    }

    /* Equal time. */
    const double limits[2] = {0.5, 2.0};
    double ratio = 0.0;
    for (int l = 0; l < 2; ++l) {
        double r[2] = {0, 0};
        for (int si = 0; si < 2; ++si) {
            if (which >= 0 && samplers[si] != which)
                continue;
            double s;
            int done = 0;
            float *img =
                render_rgb(scene, samplers[si], 1000000, limits[l], 1u, 1, &s, &done, NULL);
            double m = mse(img, ref) - ref_mse;
            r[si] = sqrt(m > 0.0 ? m : 0.0);
            free(img);
            printf("equal time %.1f s: %-11s %5d spp in %.3f s: RMSE %.5f\n", limits[l],
                   sampler_name(samplers[si]), done, s, r[si]);
        }
        if (r[0] > 0.0 && r[1] > 0.0) {
            ratio = r[1] / r[0];
            printf("equal time %.1f s: sobol / independent RMSE %.3f\n", limits[l], ratio);
        }
    }
    free(ref);
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_device_destroy(device);
    printf("sobol_rmse_ratio=%.3f\n", ratio);
    return 0;
}
