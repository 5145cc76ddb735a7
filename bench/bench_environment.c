/*
 * bench_environment.c — what the environment costs: for a panorama of
 * WIDTH x WIDTH/2 (default 8192 x 4096, the size the issue bounds), the
 * time to build the environment, its sampling data in bytes per pixel (the
 * handle's own count and the resident memory the build added), and the
 * speed of the public double calls (sample, pdf, eval) and of the tracer's
 * float fast paths (environment.h: sample_f, pdf_f, eval_f, the combined
 * eval_pdf_f of an escaped ray, and eval_f then pdf_f, what an escaped ray
 * cost before the combined call). The map is bench_sun_map.h's graded sky
 * with a sun 1e5 times brighter. Directions for the lookups are a
 * Fibonacci spiral over the sphere, visited in a shuffled order so that
 * they hit the tables at random, as escaped rays do.
 * White-box (CMakeLists.txt, SUNLIT_WHITEBOX_BENCHES).
 * Usage: bench_environment [WIDTH] (even, >= 8).
 */
#include "environment/environment.h"

#include "bench_sun_map.h"
#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* Resident memory of the process, bytes (/proc/self/statm, second field). */
static double resident_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, resident = 0;
    if (!f)
        return 0.0;
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2)
        resident = 0;
    fclose(f);
    return (double)resident * sysconf(_SC_PAGESIZE);
}

static void fail(const char *what)
{
    fprintf(stderr, "bench_environment: %s: %s\n", what, sunlit_last_error());
    exit(1);
}

#define COUNT 2000000

int main(int argc, char **argv)
{
    int width = argc > 1 ? atoi(argv[1]) : 8192;
    if (width < 8 || width % 2) {
        fprintf(stderr, "usage: bench_environment [WIDTH (even, >= 8)]\n");
        return 2;
    }
    int height = width / 2;
    sunlit_image *map = bench_sun_map(width);
    if (!map)
        fail("image");

    double rss_before = resident_bytes();
    double t0 = bench_now();
    sunlit_environment *env = NULL;
    if (sunlit_environment_create(map, NULL, NULL, &env) != SUNLIT_OK)
        fail("create");
    double build = bench_now() - t0;
    double rss_after = resident_bytes();
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    if (sunlit_environment_get_info(env, &info) != SUNLIT_OK)
        fail("info");
    double pixels = (double)width * height;

    /* The inputs, made before any clock starts: uniform pairs, and unit
     * directions of a Fibonacci sphere in a shuffled order. */
    float *u = malloc(2 * (size_t)COUNT * sizeof *u);
    float *dirs = malloc(3 * (size_t)COUNT * sizeof *dirs);
    double *dird = malloc(3 * (size_t)COUNT * sizeof *dird);
    int *order = malloc((size_t)COUNT * sizeof *order);
    if (!u || !dirs || !dird || !order) {
        fprintf(stderr, "bench_environment: out of memory\n");
        return 1;
    }
    for (int i = 0; i < COUNT; ++i) {
        u[2 * i] = (float)bench_uniform();
        u[2 * i + 1] = (float)bench_uniform();
        order[i] = i;
    }
    for (int i = COUNT - 1; i > 0; --i) { /* Fisher-Yates */
        int j = (int)(bench_uniform() * (i + 1)), t = order[i];
        order[i] = order[j];
        order[j] = t;
    }
    for (int i = 0; i < COUNT; ++i) {
        int k = order[i];
        double z = 1.0 - 2.0 * (k + 0.5) / COUNT, s = sqrt(1.0 - z * z), phi = k * 2.399963;
        double d[3] = {s * cos(phi), s * sin(phi), z};
        for (int c = 0; c < 3; ++c) {
            dird[3 * i + c] = d[c];
            dirs[3 * i + c] = (float)d[c];
        }
    }

    double sum = 0.0, dir[3], rgb[3], pdf;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        sunlit_environment_sample(env, u[2 * i], u[2 * i + 1], dir, rgb, &pdf);
        sum += pdf;
    }
    double t_sample = bench_now() - t0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        sunlit_environment_pdf(env, dird + 3 * i, &pdf);
        sum += pdf;
    }
    double t_pdf = bench_now() - t0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        sunlit_environment_eval(env, dird + 3 * i, 0, rgb);
        sum += rgb[1];
    }
    double t_eval = bench_now() - t0;

    float fd[3], frgb[3], fpdf;
    double sum_f = 0.0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        fpdf = sunlit__environment_sample_f(env, u[2 * i], u[2 * i + 1], fd, frgb);
        sum_f += fpdf;
    }
    double t_sample_f = bench_now() - t0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i)
        sum_f += sunlit__environment_pdf_f(env, dirs + 3 * i);
    double t_pdf_f = bench_now() - t0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        sunlit__environment_eval_f(env, dirs + 3 * i, 0, frgb);
        sum_f += frgb[1];
    }
    double t_eval_f = bench_now() - t0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        sunlit__environment_eval_f(env, dirs + 3 * i, 0, frgb);
        sum_f += frgb[1] + sunlit__environment_pdf_f(env, dirs + 3 * i);
    }
    double t_separate_f = bench_now() - t0;
    t0 = bench_now();
    for (int i = 0; i < COUNT; ++i) {
        sunlit__environment_eval_pdf_f(env, dirs + 3 * i, 0, frgb, &fpdf);
        sum_f += frgb[1] + fpdf;
    }
    double t_combined_f = bench_now() - t0;

    printf("map                        %d x %d\n", width, height);
    printf("build_seconds              %.3f\n", build);
    printf("sampler_bytes_per_pixel    %.4f\n", info.sampler_bytes / pixels);
    printf("total_bytes_per_pixel      %.4f  (lighting map 12 + sampler)\n",
           info.total_bytes / pixels);
    printf("resident_added_per_pixel   %.4f\n", (rss_after - rss_before) / pixels);
    printf("sample_ns                  %.1f\n", 1e9 * t_sample / COUNT);
    printf("pdf_ns                     %.1f\n", 1e9 * t_pdf / COUNT);
    printf("eval_ns                    %.1f\n", 1e9 * t_eval / COUNT);
    printf("sample_f_ns                %.1f\n", 1e9 * t_sample_f / COUNT);
    printf("pdf_f_ns                   %.1f\n", 1e9 * t_pdf_f / COUNT);
    printf("eval_f_ns                  %.1f\n", 1e9 * t_eval_f / COUNT);
    printf("eval_f_then_pdf_f_ns       %.1f\n", 1e9 * t_separate_f / COUNT);
    printf("eval_pdf_f_ns              %.1f\n", 1e9 * t_combined_f / COUNT);
    printf("checksum                   %.6g %.6g\n", sum, sum_f);
    free(u);
    free(dirs);
    free(dird);
    free(order);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
    return 0;
}
