/*
 * bench_sky.c — the speed / accuracy trade of the sky renderer's
 * supersampling: for s = 1, 2, 4, 8 (s x s stratified samples per pixel),
 * the render time per megapixel and
 *   - the relative error of the map's horizontal sky illuminance vs the IES
 *     E_kh it was scaled to (what the map is for),
 *   - the RMS and largest relative pixel error against an s = 16 reference
 *     of the same map (how faithful each pixel is, the circumsolar peak and
 *     the horizon band included).
 * Usage: bench_sky [WIDTH [REPEATS]] (defaults 2048 and 3; the best time of
 * the repeats is reported). Prints one table per CIE type.
 */
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static sunlit_image *render(const sunlit_sky_render_params *p, double *seconds,
                            sunlit_sky_render_info *info, sunlit_daylight *daylight)
{
    sunlit_image *map = NULL;
    double start = now_seconds();
    sunlit_status status = sunlit_sky_render(p, &map, info, daylight);
    *seconds = now_seconds() - start;
    if (status != SUNLIT_OK) {
        fprintf(stderr, "bench_sky: %s\n", sunlit_last_error());
        exit(1);
    }
    return map;
}

int main(int argc, char **argv)
{
    int width = argc > 1 ? atoi(argv[1]) : 2048;
    int repeats = argc > 2 ? atoi(argv[2]) : 3;
    if (width < 8 || width % 2 || repeats < 1) {
        fprintf(stderr, "usage: bench_sky [WIDTH (even, >= 8) [REPEATS]]\n");
        return 2;
    }
    const int types[] = {12, 1, 8};
    const double elevations[] = {35.0, 35.0, 60.0};
    double megapixels = (double)width * (width / 2) / 1e6;
    printf("sky render, %d x %d (%.2f Mpixel), best of %d, all threads\n", width, width / 2,
           megapixels, repeats);
    for (int t = 0; t < 3; ++t) {
        sunlit_sky_render_params p;
        sunlit_sky_render_params_init(&p);
        p.width = width;
        p.cie_type = types[t];
        p.sun_elevation_deg = elevations[t];
        p.include_sun = 0;
        p.supersampling = 16;
        double seconds;
        sunlit_sky_render_info info;
        sunlit_sky_render_info_init(&info);
        sunlit_daylight daylight;
        sunlit_daylight_init(&daylight);
        sunlit_image *reference = render(&p, &seconds, &info, &daylight);
        const float *ref = sunlit_image_pixels(reference);
        int height = width / 2;
        printf("\nCIE type %d, sun at %.0f deg; E_kh %.2f lx; reference s = 16 took %.3f s\n",
               types[t], elevations[t], daylight.e_sky_horizontal_lx, seconds);
        printf("   s   s/Mpixel   E_h rel. error   pixel RMS rel.   pixel max rel.\n");
        for (int s = 1; s <= 8; s *= 2) {
            p.supersampling = s;
            double best = INFINITY;
            sunlit_image *map = NULL;
            for (int r = 0; r < repeats; ++r) {
                sunlit_image_destroy(map);
                map = render(&p, &seconds, &info, &daylight);
                if (seconds < best)
                    best = seconds;
            }
            double lux = 0.0;
            sunlit_image_horizontal_illuminance(map, &lux);
            const float *px = sunlit_image_pixels(map);
            double sum_sq = 0.0, worst = 0.0;
            size_t count = 0;
            for (int row = 0; row < height / 2; ++row) /* the sky half */
                for (int col = 0; col < width; ++col) {
                    size_t i = 3 * ((size_t)row * width + col) + 1;
                    double rel = fabs((double)px[i] / ref[i] - 1.0);
                    sum_sq += rel * rel;
                    if (rel > worst)
                        worst = rel;
                    ++count;
                }
            printf("  %2d   %8.3f   %14.2e   %14.2e   %14.2e\n", s, best / megapixels,
                   lux / daylight.e_sky_horizontal_lx - 1.0, sqrt(sum_sq / count), worst);
            sunlit_image_destroy(map);
        }
        sunlit_image_destroy(reference);
    }
    /* The sun disc's own cost: the same map with and without it. */
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = width;
    const double sun_elevations[] = {35.0, 89.9};
    for (int k = 0; k < 2; ++k) {
        p.sun_elevation_deg = sun_elevations[k];
        double with_sun = INFINITY, without_sun = INFINITY, seconds;
        sunlit_sky_render_info info;
        sunlit_sky_render_info_init(&info);
        sunlit_daylight daylight;
        sunlit_daylight_init(&daylight);
        for (int r = 0; r < repeats; ++r) {
            p.include_sun = 1;
            sunlit_image_destroy(render(&p, &seconds, &info, &daylight));
            with_sun = fmin(with_sun, seconds);
            p.include_sun = 0;
            sunlit_image_destroy(render(&p, &seconds, &info, &daylight));
            without_sun = fmin(without_sun, seconds);
        }
        p.include_sun = 1;
        sunlit_image_destroy(render(&p, &seconds, &info, &daylight));
        printf("\nsun at %.1f deg, s = %d: %.3f s with the disc, %.3f s without; disc %lld "
               "pixels, drawn/true solid angle %.6f, map E_dn error %.1e\n",
               sun_elevations[k], p.supersampling, with_sun, without_sun,
               (long long)info.sun_pixels, info.sun_drawn_solid_angle_sr / info.sun_solid_angle_sr,
               info.map_sun_irradiance_lx / daylight.e_direct_normal_lx - 1.0);
    }
    return 0;
}
