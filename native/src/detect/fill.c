/*
 * fill.c — what the residual map holds where a region was taken out (the
 * paper, section 2: region pixels are removed from the map used for
 * lighting). Shared by detection, which decides the regions, and by the
 * rebuild of an extraction from saved regions (rebuild.c), which must give
 * the same residual bit for bit: both run this code on the same map and the
 * same set of region pixels.
 */
#include "detect.h"

#include <stdlib.h>

/* The nearest valid pixel outside every region along a row (step +-1,
 * wrapping) or a column (step +-1, stopping at the top and bottom edges),
 * its channels as the sums take them (clamped) into found[3]. Returns the
 * distance in pixels, or 0 when there is none within `limit`. */
static int nearest_outside(const sunlit_image *map, const sunlit__label_map *labels, int row,
                           int column, int d_row, int d_column, int limit, float found[3])
{
    int width = map->width, height = map->height;
    for (int step = 1; step <= limit; ++step) {
        int r = row + d_row * step;
        int c = column + d_column * step;
        if (r < 0 || r >= height)
            return 0;
        c = ((c % width) + width) % width;
        if (sunlit__label_of(labels, r, c))
            continue;
        const float *p = map->rgb + ((size_t)r * width + c) * 3;
        if (sunlit__valid_rgb(p, found) < 0.0)
            continue;
        return step;
    }
    return 0;
}

/* The surrounding-sky estimate at a region pixel: linear interpolation
 * between the nearest outside pixels to its left and right, and likewise
 * above and below, the two combined with weights inversely proportional to
 * their spans (the shorter span is the better local estimate). Continuous
 * at the region's border; no estimate at all leaves 0 (the paper's zero). */
static void surround_fill(const sunlit_image *map, const sunlit__label_map *labels, int64_t index,
                          float fill[3])
{
    int width = map->width;
    int row = (int)(index / width), column = (int)(index % width);
    int limit = width / 2;
    float left[3], right[3], up[3], down[3];
    int dl = nearest_outside(map, labels, row, column, 0, -1, limit, left);
    int dr = nearest_outside(map, labels, row, column, 0, +1, limit, right);
    int du = nearest_outside(map, labels, row, column, -1, 0, map->height, up);
    int dd = nearest_outside(map, labels, row, column, +1, 0, map->height, down);
    double acc[3] = {0, 0, 0}, weight = 0.0;
    if (dl && dr) {
        double w = 1.0 / (dl + dr);
        for (int k = 0; k < 3; ++k)
            acc[k] += w * ((double)left[k] * dr + (double)right[k] * dl) / (dl + dr);
        weight += w;
    }
    if (du && dd) {
        double w = 1.0 / (du + dd);
        for (int k = 0; k < 3; ++k)
            acc[k] += w * ((double)up[k] * dd + (double)down[k] * du) / (du + dd);
        weight += w;
    }
    if (weight == 0.0) {
        /* Only one side (a region at the top edge): take the nearest. */
        const float *any = dl ? left : dr ? right : du ? up : dd ? down : NULL;
        for (int k = 0; k < 3; ++k)
            fill[k] = any ? any[k] : 0.0f;
        return;
    }
    for (int k = 0; k < 3; ++k)
        fill[k] = (float)(acc[k] / weight);
}

/* Decide the residual's value at each of the region's pixels: the
 * surrounding-sky estimate (surround_fill), or 0 in SUNLIT_FILL_ZERO, never
 * above the pixel itself. Fills are read from the map and the labels, never
 * from other fills, so the result depends neither on the order of the
 * pixels nor on the order of the regions. */
sunlit_status sunlit__region_fill(const sunlit_image *map, const sunlit__label_map *labels,
                                  sunlit__region *region, sunlit_fill_mode fill_mode,
                                  double *surround_sum)
{
    float *fills = sunlit__alloc_array((size_t)region->count, 3 * sizeof(float), "region fill");
    if (!fills)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    free(region->fill);
    region->fill = fills;
    double sum = 0.0;
    for (int64_t i = 0; i < region->count; ++i) {
        float *f = fills + i * 3;
        surround_fill(map, labels, region->pixels[i], f);
        sum += sunlit__luminance_f(f);
        if (fill_mode == SUNLIT_FILL_ZERO)
            f[0] = f[1] = f[2] = 0.0f;
        /* A valid pixel gives the source no negative energy: a fill brighter
         * than the pixel (a bright sky just outside R) is lowered to the
         * pixel. A pixel of negative luminance (ringing) keeps the fill: the
         * residual gets sky there and the source takes the lobe's negative
         * energy, which cancels the positive lobes it also took. */
        float v[3];
        if (sunlit__valid_rgb(map->rgb + (size_t)region->pixels[i] * 3, v) >= 0.0)
            for (int k = 0; k < 3; ++k)
                if (f[k] > v[k])
                    f[k] = v[k];
    }
    *surround_sum = sum;
    return SUNLIT_OK;
}
