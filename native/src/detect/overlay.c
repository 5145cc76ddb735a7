/*
 * overlay.c — a picture of a detection, like the paper's figures 2 and 5:
 * the panorama tone-mapped, the 45 degree segments of the upper hemisphere,
 * every region tinted and every source marked with a cross and its radius R.
 */
#include "detect.h"

#include <stdlib.h>
#include <string.h>

/* Overlays wider than this are drawn at this width (nearest pixel), which
 * keeps an 8K map's picture at a few MB. */
#define OVERLAY_MAX_WIDTH 2048

/* Region tints, one per source in turn. */
static const uint8_t tints[6][3] = {
    {255, 40, 40}, {40, 220, 255}, {255, 200, 0}, {80, 255, 80}, {255, 80, 255}, {255, 140, 0},
};

static uint8_t srgb_encode(double linear)
{
    /* IEC 61966-2-1 sRGB transfer function. */
    double v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
    return (uint8_t)lround(sunlit__clamp(v, 0.0, 1.0) * 255.0);
}

static void put(uint8_t *rgb, int width, int height, int x, int y, const uint8_t colour[3])
{
    x = ((x % width) + width) % width;
    if (y < 0 || y >= height)
        return;
    memcpy(rgb + ((size_t)y * width + x) * 3, colour, 3);
}

/* A cone of half-angle `radius` around `axis`, drawn as points. */
static void draw_circle(uint8_t *rgb, int width, int height, const double axis[3], double radius,
                        const uint8_t colour[3])
{
    double helper[3] = {fabs(axis[2]) < 0.9 ? 0.0 : 1.0, 0.0, fabs(axis[2]) < 0.9 ? 1.0 : 0.0};
    double a[3] = {axis[1] * helper[2] - axis[2] * helper[1],
                   axis[2] * helper[0] - axis[0] * helper[2],
                   axis[0] * helper[1] - axis[1] * helper[0]};
    double n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (int k = 0; k < 3; ++k)
        a[k] /= n;
    double b[3] = {axis[1] * a[2] - axis[2] * a[1], axis[2] * a[0] - axis[0] * a[2],
                   axis[0] * a[1] - axis[1] * a[0]};
    int steps = 720;
    for (int i = 0; i < steps; ++i) {
        double t = 2.0 * SUNLIT__PI * i / steps;
        double d[3];
        for (int k = 0; k < 3; ++k)
            d[k] = cos(radius) * axis[k] + sin(radius) * (cos(t) * a[k] + sin(t) * b[k]);
        double u, v;
        sunlit_equirect_uv(d, &u, &v);
        put(rgb, width, height, (int)(u * width), (int)(v * height), colour);
    }
}

sunlit_status sunlit_extraction_write_overlay(const sunlit_extraction *extraction,
                                              const sunlit_image *map, const char *path)
{
    if (!extraction || !map || !path)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_extraction_write_overlay: NULL argument");
    if (map->width != extraction->width || map->height != extraction->height)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the map (%d x %d) is not the one detected (%d x %d)", path,
                            map->width, map->height, extraction->width, extraction->height);
    int scale = 1;
    while (map->width / scale > OVERLAY_MAX_WIDTH)
        scale *= 2;
    int width = map->width / scale, height = map->height / scale;
    if (width < 1 || height < 1) {
        width = map->width;
        height = map->height;
        scale = 1;
    }
    uint8_t *rgb = sunlit__alloc_array((size_t)width * height, 3, "overlay");
    uint8_t *tint = sunlit__calloc_array((size_t)width * height, 1, "overlay tint");
    if (!rgb || !tint) {
        free(rgb);
        free(tint);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }

    /* Exposure: the mean of the upper-hemisphere segments maps to 0.18, then
     * Reinhard's x / (1 + x) compresses the highlights (Reinhard et al.
     * 2002), so sky, ground and sun all stay readable. */
    double mean = 0.0;
    for (int i = 0; i < SUNLIT__SEGMENTS; ++i)
        mean += extraction->segment_means[i] / SUNLIT__SEGMENTS;
    double exposure = mean > 0.0 ? 0.18 / mean : 1.0;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const float *p = map->rgb + ((size_t)y * scale * map->width + (size_t)x * scale) * 3;
            uint8_t *o = rgb + ((size_t)y * width + x) * 3;
            for (int k = 0; k < 3; ++k) {
                double v = isfinite(p[k]) && p[k] > 0.0f ? p[k] * exposure : 0.0;
                o[k] = srgb_encode(v / (1.0 + v));
            }
        }
    }

    /* Regions: blend the tint of their source. */
    for (int s = 0; s < extraction->source_count; ++s) {
        const sunlit__region *region = &extraction->regions[s];
        for (int64_t i = 0; i < region->count; ++i) {
            int64_t index = region->pixels[i];
            int y = (int)(index / map->width) / scale, x = (int)(index % map->width) / scale;
            if (y < height && x < width)
                tint[(size_t)y * width + x] = (uint8_t)(s % 6 + 1);
        }
    }
    for (size_t i = 0; i < (size_t)width * height; ++i) {
        if (!tint[i])
            continue;
        const uint8_t *t = tints[tint[i] - 1];
        for (int k = 0; k < 3; ++k)
            rgb[i * 3 + k] = (uint8_t)((rgb[i * 3 + k] + 2 * t[k]) / 3);
    }

    /* Segments: the horizon, the 45 degree ring and the 8 sectors. */
    const uint8_t grid[3] = {255, 255, 255};
    for (int x = 0; x < width; x += 2) {
        put(rgb, width, height, x, height / 2, grid);
        put(rgb, width, height, x, height / 4, grid);
    }
    for (int s = 0; s < SUNLIT__SEGMENT_SECTORS; ++s)
        for (int y = 0; y < height / 2; y += 2)
            put(rgb, width, height, s * width / SUNLIT__SEGMENT_SECTORS, y, grid);

    /* Sources: a cross at the direction and the circle of radius R. */
    for (int s = 0; s < extraction->source_count; ++s) {
        const sunlit_source *src = &extraction->sources[s];
        const uint8_t *t = tints[s % 6];
        double u, v;
        sunlit_equirect_uv(src->direction, &u, &v);
        int cx = (int)(u * width), cy = (int)(v * height);
        int arm = width / 128 + 3;
        for (int d = -arm; d <= arm; ++d) {
            put(rgb, width, height, cx + d, cy, t);
            put(rgb, width, height, cx, cy + d, t);
        }
        draw_circle(rgb, width, height, src->direction, extraction->params.radius_deg * SUNLIT__DEG,
                    t);
    }

    sunlit_status status = sunlit_image_write_ldr(path, width, height, rgb);
    free(rgb);
    free(tint);
    return status;
}
