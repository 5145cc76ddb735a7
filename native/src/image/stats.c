/*
 * stats.c — the whole-map statistics that detection and analysis need,
 * gathered in one pass and cached in the image.
 *
 * Detection needs the segment means and the map's ceiling, analysis the
 * pixel counts by class, the extreme luminances and the sky's row sums.
 * Each used to walk the map itself: about four memory-bound passes over a
 * map of 384 MiB at 8192 x 4096. The loader gathers them instead, strip by
 * strip as it reads (beside the decoding of the next strip), and the image
 * keeps them until its pixels change. Every sum runs in the order the passes it replaces used
 * (columns left to right, within a row or a sector of one row), so cached
 * and recomputed figures are the same doubles, bit for bit.
 */
#include "image.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

void sunlit__image_stats_release(sunlit__image_stats *stats)
{
    if (!stats)
        return;
    free(stats->rows);
    memset(stats, 0, sizeof *stats);
}

sunlit_status sunlit__image_stats_begin(sunlit__image_stats *stats, int width, int height)
{
    int upper = sunlit__upper_rows(height);
    sunlit__row_stats *rows = sunlit__alloc_array((size_t)upper, sizeof *rows, "map statistics");
    if (!rows)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    memset(stats, 0, sizeof *stats);
    stats->rows = rows;
    stats->width = width;
    stats->height = height;
    stats->upper_rows = upper;
    stats->min_positive_luminance = INFINITY;
    stats->min_valid_luminance = INFINITY;
    return SUNLIT_OK;
}

void sunlit__image_stats_add_rows(sunlit__image_stats *stats, const float *rgb, int first,
                                  int end)
{
    const int width = stats->width;
    int64_t nan_pixels = 0, inf_pixels = 0, negative = 0, clamped = 0, valid = 0;
    double max_y = stats->max_luminance, min_positive = stats->min_positive_luminance;
    double min_valid = stats->min_valid_luminance, ceiling = stats->ceiling;
    for (int r = first; r < end; ++r) {
        const float *row = rgb + (size_t)r * width * 3;
        sunlit__row_stats *rs = r < stats->upper_rows ? &stats->rows[r] : NULL;
        double row_sum = 0.0;
        for (int s = 0; s < SUNLIT__SECTORS; ++s) {
            int begin = sunlit__sector_begin(width, s), stop = sunlit__sector_begin(width, s + 1);
            double sector_sum = 0.0, sector_max = -1.0;
            int64_t sector_valid = 0;
            for (int c = begin; c < stop; ++c) {
                const float *p = row + (size_t)c * 3;
                double y;
                if (p[0] >= 0.0f && p[1] >= 0.0f && p[2] >= 0.0f && p[0] <= FLT_MAX &&
                    p[1] <= FLT_MAX && p[2] <= FLT_MAX) {
                    /* The common case, valid as it is (NaN fails every
                     * comparison): sunlit__valid_luminance's value, with
                     * -0 read as 0 as its clamp does. */
                    y = sunlit__luminance_f(p) + 0.0;
                } else {
                    sunlit__pixel_class k = sunlit__classify_pixel(p);
                    if (k == SUNLIT__PIXEL_NONFINITE) {
                        if (isnan(p[0]) || isnan(p[1]) || isnan(p[2]))
                            ++nan_pixels;
                        else
                            ++inf_pixels;
                        continue;
                    }
                    if (k == SUNLIT__PIXEL_NEGATIVE) {
                        ++negative;
                        continue;
                    }
                    ++clamped;
                    y = sunlit__valid_luminance(p);
                }
                ++valid;
                /* fmax would be a library call per pixel; the channels are
                 * finite here, so plain comparisons give the same value. */
                float top = p[0] > p[1] ? p[0] : p[1];
                top = top > p[2] ? top : p[2];
                if (top > ceiling)
                    ceiling = top;
                if (y > max_y)
                    max_y = y;
                if (y > 0.0 && y < min_positive)
                    min_positive = y;
                if (y < min_valid)
                    min_valid = y;
                if (y > 0.0)
                    row_sum += y;
                sector_sum += y;
                ++sector_valid;
                if (y > sector_max)
                    sector_max = y;
            }
            if (rs) {
                rs->sector_sum[s] = sector_sum;
                rs->sector_max[s] = sector_max;
                rs->sector_valid[s] = sector_valid;
            }
        }
        if (rs)
            rs->sum = row_sum;
    }
    stats->nan_pixels += nan_pixels;
    stats->inf_pixels += inf_pixels;
    stats->negative_pixels += negative;
    stats->clamped_pixels += clamped;
    stats->valid_pixels += valid;
    stats->max_luminance = max_y;
    stats->min_positive_luminance = min_positive;
    stats->min_valid_luminance = min_valid;
    stats->ceiling = ceiling;
}

sunlit_status sunlit__image_stats_compute(const sunlit_image *image, sunlit__image_stats *out)
{
    sunlit_status status = sunlit__image_stats_begin(out, image->width, image->height);
    if (status != SUNLIT_OK)
        return status;
    sunlit__image_stats_add_rows(out, image->rgb, 0, image->height);
    return SUNLIT_OK;
}

sunlit_status sunlit__image_stats_get(const sunlit_image *image, sunlit__image_stats *local,
                                      const sunlit__image_stats **out)
{
    memset(local, 0, sizeof *local);
    if (image->stats_valid) {
        *out = &image->stats;
        return SUNLIT_OK;
    }
    /* Not stored: a const caller may run beside other readers of the image,
     * so only the image's owner (loader, create, clone) writes the cache. */
    sunlit_status status = sunlit__image_stats_compute(image, local);
    if (status != SUNLIT_OK)
        return status;
    *out = local;
    return SUNLIT_OK;
}

void sunlit__image_stats_adopt(sunlit_image *image, sunlit__image_stats *stats)
{
    sunlit__image_stats_release(&image->stats);
    image->stats = *stats;
    memset(stats, 0, sizeof *stats);
    /* Writes through a pointer from sunlit_image_pixels_mutable cannot be
     * seen, so such an image is never trusted to a cache again. */
    image->stats_valid = !image->pixels_exposed;
}

void sunlit__image_stats_invalidate(sunlit_image *image)
{
    image->stats_valid = 0;
}

sunlit_status sunlit__image_stats_copy(sunlit_image *dst, const sunlit_image *src)
{
    if (!src->stats_valid || dst->pixels_exposed)
        return SUNLIT_OK;
    sunlit__image_stats copy = src->stats;
    copy.rows = sunlit__alloc_array((size_t)copy.upper_rows, sizeof *copy.rows, "map statistics");
    if (!copy.rows)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    memcpy(copy.rows, src->stats.rows, (size_t)copy.upper_rows * sizeof *copy.rows);
    sunlit__image_stats_adopt(dst, &copy);
    return SUNLIT_OK;
}
