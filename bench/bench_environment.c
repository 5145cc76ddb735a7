/*
 * bench_environment.c — what the environment costs: for a panorama of
 * WIDTH x WIDTH/2 (default 8192 x 4096, the size the issue bounds), the
 * time to build the environment, its sampling data in bytes per pixel (the
 * handle's own count and the resident memory the build added), and the
 * speed of sample, pdf and eval. The map is a graded sky with a small
 * bright sun (pixel values as a real HDRI's: a sun 1e5 times its sky), so
 * the sampler's rows are as uneven as a real map's.
 * Usage: bench_environment [WIDTH] (even, >= 8).
 */
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

static double now_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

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

int main(int argc, char **argv)
{
    int width = argc > 1 ? atoi(argv[1]) : 8192;
    if (width < 8 || width % 2) {
        fprintf(stderr, "usage: bench_environment [WIDTH (even, >= 8)]\n");
        return 2;
    }
    int height = width / 2;
    sunlit_image *map = NULL;
    if (sunlit_image_create(width, height, NULL, &map) != SUNLIT_OK)
        fail("image");
    float *p = sunlit_image_pixels_mutable(map);
    double sun[3];
    sunlit_elevation_azimuth_to_direction(35.0, 150.0, sun);
    double cos_sun = cos(0.2666 * 3.14159265358979323846 / 180.0);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double d[3];
            sunlit_equirect_direction((x + 0.5) / width, (y + 0.5) / height, d);
            double c = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
            double sky = d[2] > 0 ? 1.0 + 3.0 * exp(-3.0 * (1.0 - c)) : 0.3;
            double l = c >= cos_sun ? 1e5 : sky;
            float *q = p + 3 * ((size_t)y * width + x);
            q[0] = (float)(l * 0.9);
            q[1] = (float)l;
            q[2] = (float)(l * 1.2);
        }

    double rss_before = resident_bytes();
    double t0 = now_seconds();
    sunlit_environment *env = NULL;
    if (sunlit_environment_create(map, NULL, NULL, &env) != SUNLIT_OK)
        fail("create");
    double build = now_seconds() - t0;
    double rss_after = resident_bytes();
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    if (sunlit_environment_get_info(env, &info) != SUNLIT_OK)
        fail("info");
    double pixels = (double)width * height;

    const int n = 2000000;
    double sum = 0.0, dir[3], rgb[3], pdf;
    t0 = now_seconds();
    for (int i = 0; i < n; ++i) {
        double u1 = (i + 0.5) / n, u2 = fmod(i * 0.6180339887498949, 1.0);
        sunlit_environment_sample(env, u1, u2, dir, rgb, &pdf);
        sum += pdf;
    }
    double t_sample = now_seconds() - t0;
    t0 = now_seconds();
    for (int i = 0; i < n; ++i) {
        double z = 1.0 - 2.0 * (i + 0.5) / n, s = sqrt(1.0 - z * z), phi = i * 2.399963;
        double d[3] = {s * cos(phi), s * sin(phi), z};
        sunlit_environment_pdf(env, d, &pdf);
        sum += pdf;
    }
    double t_pdf = now_seconds() - t0;
    t0 = now_seconds();
    for (int i = 0; i < n; ++i) {
        double z = 1.0 - 2.0 * (i + 0.5) / n, s = sqrt(1.0 - z * z), phi = i * 2.399963;
        double d[3] = {s * cos(phi), s * sin(phi), z};
        sunlit_environment_eval(env, d, 0, rgb);
        sum += rgb[1];
    }
    double t_eval = now_seconds() - t0;

    printf("map                        %d x %d\n", width, height);
    printf("build_seconds              %.3f\n", build);
    printf("sampler_bytes_per_pixel    %.4f\n", info.sampler_bytes / pixels);
    printf("total_bytes_per_pixel      %.4f  (lighting map 12 + sampler)\n",
           info.total_bytes / pixels);
    printf("resident_added_per_pixel   %.4f\n", (rss_after - rss_before) / pixels);
    printf("sample_ns                  %.1f\n", 1e9 * t_sample / n);
    printf("pdf_ns                     %.1f\n", 1e9 * t_pdf / n);
    printf("eval_ns                    %.1f\n", 1e9 * t_eval / n);
    printf("checksum                   %.6g\n", sum);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
    return 0;
}
