/*
 * bench_sun_map.h — the panorama the environment benchmarks light with: a
 * graded sky with a small sun 1e5 times brighter (pixel values as a real
 * HDRI's), so that the sampler's rows are as uneven as a real map's.
 * Header-only (bench_environment.c).
 */
#ifndef SUNLIT_BENCH_SUN_MAP_H
#define SUNLIT_BENCH_SUN_MAP_H

#include "sunlit.h"

#include <math.h>
#include <stddef.h>

/* width x width/2, the sun at elevation 35 deg, azimuth 150 deg, its disc
 * the real sun's 0.2666 deg radius. NULL on failure (sunlit_last_error). */
static inline sunlit_image *bench_sun_map(int width)
{
    int height = width / 2;
    sunlit_image *map = NULL;
    if (sunlit_image_create(width, height, NULL, &map) != SUNLIT_OK)
        return NULL;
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
    return map;
}

#endif
