/*
 * bench_detect.c — the cost of detection and analysis against the cost of
 * reading the panorama, on an 8192 x 4096 map, and the two fill modes.
 *
 *   bench_detect [WIDTH] [FOLDER]     (default 8192, $TMPDIR or /tmp)
 *
 * It writes a synthetic panorama (a graded sky with noise, a sun of true
 * size at 1e5 times the sky, a second bright source, a ground) as a float
 * ZIP OpenEXR, then measures in one run, so the ratio holds on a busy
 * machine: reading it with OpenImageIO (sunlit_image_load), and
 * sunlit_detect + sunlit_analyze of the map in memory, each the median of
 * five runs. Memory is the process's peak resident set during detection and
 * analysis (Linux VmHWM, reset through /proc/self/clear_refs) over the
 * resident set before it. It also compares the fill modes: the light that
 * zero fill moves from the sky into the source, and the step the residual
 * shows at the region's border.
 */
#include "sunlit.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define PI 3.14159265358979323846
#define RUNS 5

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *values, int n)
{
    qsort(values, (size_t)n, sizeof *values, by_value);
    return values[n / 2];
}

/* kB of a /proc/self/status field ("VmRSS:", "VmHWM:"). */
static long status_kb(const char *field)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, field, strlen(field)))
            kb = atol(line + strlen(field));
    if (f)
        fclose(f);
    return kb;
}

static int reset_peak(void)
{
    FILE *f = fopen("/proc/self/clear_refs", "w");
    if (!f)
        return -1;
    int ok = fputs("5", f) >= 0;
    return fclose(f) == 0 && ok ? 0 : -1;
}

/* A small deterministic hash for the sky's noise (no libc rand state). */
static float noise(uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return (float)(x & 0xffffff) / 16777216.0f;
}

static sunlit_image *make_panorama(int width)
{
    int height = width / 2;
    sunlit_image *image = NULL;
    if (sunlit_image_create(width, height, NULL, &image) != SUNLIT_OK)
        return NULL;
    float *p = sunlit_image_pixels_mutable(image);
    double sun[3], lamp[3];
    sunlit_elevation_azimuth_to_direction(35.0, 150.0, sun);
    sunlit_elevation_azimuth_to_direction(20.0, 300.0, lamp);
    double cos_sun = cos(0.2665 * PI / 180.0), cos_lamp = cos(1.0 * PI / 180.0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            double d[3];
            sunlit_equirect_direction((x + 0.5) / width, (y + 0.5) / height, d);
            float *q = p + ((size_t)y * width + x) * 3;
            double n = 0.9 + 0.2 * noise((uint32_t)(y * width + x));
            double l;
            if (d[2] < 0.0) {
                l = 0.3 * n; /* ground */
            } else {
                double c = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
                l = (1.0 + 2.0 * pow(fmax(c, 0.0), 8.0)) * (1.2 - 0.5 * d[2]) * n;
                if (c >= cos_sun)
                    l = 1e5;
                if (d[0] * lamp[0] + d[1] * lamp[1] + d[2] * lamp[2] >= cos_lamp)
                    l = 300.0;
            }
            q[0] = (float)(l * 0.9);
            q[1] = (float)l;
            q[2] = (float)(l * 1.15);
        }
    }
    return image;
}

/* Mean |fill - nearest outside pixel| over the rim of source 0: how much of
 * a step the residual shows where the region ends, relative to the sky. */
static double border_step(const sunlit_extraction *ex, const sunlit_image *map)
{
    int64_t count = 0;
    if (sunlit_extraction_region(ex, 0, NULL, 0, &count) != SUNLIT_OK || count == 0)
        return 0.0;
    int64_t *pixels = malloc((size_t)count * sizeof *pixels);
    sunlit_image *residual = NULL;
    if (!pixels || sunlit_extraction_residual(ex, map, &residual) != SUNLIT_OK) {
        free(pixels);
        return 0.0;
    }
    sunlit_extraction_region(ex, 0, pixels, count, &count);
    int width = sunlit_image_width(map);
    const float *r = sunlit_image_pixels(residual);
    const float *m = sunlit_image_pixels(map);
    double step = 0.0, sky = 0.0;
    int64_t n = 0;
    /* Pixels just left of the region's leftmost pixel in each row vs it. */
    for (int64_t i = 0; i < count; ++i) {
        int64_t left = pixels[i] - 1;
        int in_region = 0;
        for (int64_t j = 0; j < count && !in_region; ++j)
            in_region = pixels[j] == left;
        if (in_region || pixels[i] % width == 0)
            continue;
        step += fabs(r[pixels[i] * 3 + 1] - m[left * 3 + 1]);
        sky += m[left * 3 + 1];
        ++n;
    }
    free(pixels);
    sunlit_image_destroy(residual);
    return n && sky > 0.0 ? step / sky : 0.0;
}

int main(int argc, char **argv)
{
    int width = argc > 1 ? atoi(argv[1]) : 8192;
    const char *folder = argc > 2 ? argv[2] : (getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    if (width < 64 || width % 2) {
        fprintf(stderr, "bench_detect: width must be even and at least 64\n");
        return 2;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/sunlit-bench-%d.exr", folder, width);

    sunlit_image *made = make_panorama(width);
    if (!made || sunlit_image_write_exr(made, path) != SUNLIT_OK) {
        fprintf(stderr, "bench_detect: cannot write %s: %s\n", path, sunlit_last_error());
        return 1;
    }
    sunlit_image_destroy(made);
    double image_mb = (double)width * (width / 2) * 3 * sizeof(float) / (1 << 20);

    double read_s[RUNS], detect_s[RUNS];
    sunlit_image *map = NULL;
    for (int run = 0; run < RUNS; ++run) {
        sunlit_image_destroy(map);
        map = NULL;
        double t0 = bench_now();
        if (sunlit_image_load(path, &map) != SUNLIT_OK) {
            fprintf(stderr, "bench_detect: %s\n", sunlit_last_error());
            return 1;
        }
        read_s[run] = bench_now() - t0;
    }

    long rss_before = status_kb("VmRSS:");
    int peak_ok = reset_peak() == 0;
    sunlit_analysis analysis;
    sunlit_analysis_init(&analysis);
    int sources = 0;
    for (int run = 0; run < RUNS; ++run) {
        sunlit_extraction *ex = NULL;
        double t0 = bench_now();
        if (sunlit_detect(map, NULL, &ex) != SUNLIT_OK ||
            sunlit_analyze(map, ex, &analysis) != SUNLIT_OK) {
            fprintf(stderr, "bench_detect: %s\n", sunlit_last_error());
            return 1;
        }
        detect_s[run] = bench_now() - t0;
        sources = sunlit_extraction_source_count(ex);
        sunlit_extraction_destroy(ex);
    }
    long peak = status_kb("VmHWM:");
    double extra_mb = peak_ok ? (peak - rss_before) / 1024.0 : -1.0;

    double read = median(read_s, RUNS), detect = median(detect_s, RUNS);
    printf("panorama %d x %d, float RGB %.0f MiB in memory, file %s\n", width, width / 2,
           image_mb, path);
    printf("read (OpenImageIO)        %8.3f s   (median of %d)\n", read, RUNS);
    printf("detect + analyze          %8.3f s   (median of %d), %d sources\n", detect, RUNS,
           sources);
    printf("ratio detect / read       %8.3f     (goal: < 1)\n", detect / read);
    if (extra_mb >= 0)
        printf("memory beyond the map     %8.1f MiB = %.3f x the map; peak = %.3f x the map "
               "(goal: < 2)\n",
               extra_mb, extra_mb / image_mb, 1.0 + extra_mb / image_mb);
    else
        printf("memory: /proc/self/clear_refs unavailable, not measured\n");

    /* The fill modes (the paper zeroes the region; Sunlit fills it). */
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    double taken[2] = {0, 0}, step[2] = {0, 0}, sky[2] = {0, 0};
    for (int mode = 0; mode < 2; ++mode) {
        params.fill = mode == 0 ? SUNLIT_FILL_ZERO : SUNLIT_FILL_SURROUND;
        sunlit_extraction *ex = NULL;
        sunlit_source s;
        sunlit_source_init(&s);
        if (sunlit_detect(map, &params, &ex) != SUNLIT_OK ||
            sunlit_extraction_source(ex, 0, &s) != SUNLIT_OK ||
            sunlit_analyze(map, ex, &analysis) != SUNLIT_OK) {
            fprintf(stderr, "bench_detect: %s\n", sunlit_last_error());
            return 1;
        }
        taken[mode] = s.illuminance_normal_lx;
        sky[mode] = analysis.sky_illuminance_h;
        step[mode] = border_step(ex, map);
        sunlit_extraction_destroy(ex);
    }
    printf("fill zero vs surround: the sun takes %+.3f%% more light with zero fill; the sky's "
           "E_h %+.4f%%; residual step at the border %.3f (zero) vs %.3f (surround) of the sky\n",
           100.0 * (taken[0] / taken[1] - 1.0), 100.0 * (sky[0] / sky[1] - 1.0), step[0],
           step[1]);
    sunlit_image_destroy(map);
    remove(path);
    return 0;
}
