/*
 * detect.h — the extraction handle's layout, shared by detection, overlay
 * and analysis. Internal.
 */
#ifndef SUNLIT__DETECT_H
#define SUNLIT__DETECT_H

#include "../image/image.h"

#define SUNLIT__SEGMENT_RINGS 2
#define SUNLIT__SEGMENT_SECTORS 8
#define SUNLIT__SEGMENTS (SUNLIT__SEGMENT_RINGS * SUNLIT__SEGMENT_SECTORS)
/* The image's cached statistics are kept per sector of this size. */
_Static_assert(SUNLIT__SEGMENT_SECTORS == SUNLIT__SECTORS, "segment sectors are image sectors");

/* One region: the pixel indices (row * width + column) it took, and the
 * residual's value at each (3 floats a pixel). */
typedef struct sunlit__region {
    int64_t *pixels;
    float *fill;
    int64_t count, capacity;
} sunlit__region;

struct sunlit_extraction {
    int width, height;
    sunlit_detect_params params;
    double nits_per_unit;
    double segment_means[SUNLIT__SEGMENTS];
    int source_count;
    sunlit_source *sources;         /* source_count, brightest first */
    sunlit__region *regions;        /* source_count, same order */
    /* The residual is the map with each region's pixels replaced by its fill:
     * kept as that sparse difference, never as a second full-size map. */
};

/* Segment of a pixel: ring 0 holds elevations [0, 45) degrees, ring 1
 * [45, 90]; sectors are 45 degrees of u starting at u = 0. Rows below the
 * horizon belong to ring 0 of their sector (used only for thresholds of
 * regions that reach below the horizon from a seed above it). */
static inline int sunlit__segment_of(int width, int height, int row, int column)
{
    double elevation = sunlit__row_centre_elevation(height, row);
    int ring = elevation >= SUNLIT__PI / 4 ? 1 : 0;
    int sector = (int)((int64_t)column * SUNLIT__SEGMENT_SECTORS / width);
    return ring * SUNLIT__SEGMENT_SECTORS + sector;
}

/* Which region holds a pixel (0: none). Regions start in the upper
 * hemisphere and reach at most R below it, so detection keeps labels only
 * for the rows [0, rows): about half the map, one byte a pixel; rows below
 * hold no region. */
typedef struct sunlit__label_map {
    uint8_t *label;
    int width, rows;
} sunlit__label_map;

static inline uint8_t sunlit__label_of(const sunlit__label_map *labels, int row, int column)
{
    return row < labels->rows ? labels->label[(size_t)row * labels->width + column] : 0;
}

/* fill.c: the residual's value at each pixel of `region` into region->fill
 * (allocated here, 3 floats a pixel, replacing any earlier one): the sky
 * around the regions of `labels` (every region of the extraction labelled),
 * or 0 in SUNLIT_FILL_ZERO, never above the pixel. *surround_sum receives
 * the sum of the surround estimate's luminance over the pixels (before the
 * zero fill and the lowering), which the clipping test compares with. */
sunlit_status sunlit__region_fill(const sunlit_image *map, const sunlit__label_map *labels,
                                  sunlit__region *region, sunlit_fill_mode fill_mode,
                                  double *surround_sum);

/* detect.c: the 16 segment means of luminance (weighted by solid angle,
 * valid pixels of the upper hemisphere; 0 for a segment with none) from the
 * map's statistics, and the mean of the whole upper hemisphere. */
void sunlit__segment_means(const sunlit__image_stats *stats, double means[SUNLIT__SEGMENTS],
                           double *hemisphere_mean);

/* detect.c: frees every region's pixels and fill, then the array. */
void sunlit__free_regions(sunlit__region *regions, int count);

/* colour.c: 1 when a source's irradiance rgb (Rec.709, any scale) is
 * plausible for daylight or a lamp: within a set distance of the Planckian
 * locus (1000-20000 K) in CIE 1960 (u, v). *duv receives the signed
 * distance (positive towards green; 1 for a colour with no chromaticity),
 * daylight_rgb the lamp colour at luminance 1: rgb's own when plausible,
 * else the D65 white (1, 1, 1). Pure. */
int sunlit__daylight_colour(const double rgb[3], double *duv, double daylight_rgb[3]);

/* The correlated colour temperature (K, 1000-20000, to 1 mired) and the
 * signed distance Duv from the Planckian locus in CIE 1960 (u, v) of a
 * linear Rec.709 colour (CIE 15:2004, 9.5); 0 when the colour has no
 * chromaticity (black, or not finite), the outputs then untouched. Either
 * output may be NULL. colour.c. */
int sunlit__planckian_cct(const double rgb[3], double *cct_k, double *duv);

/* CIE 1960 (u, v) of a linear Rec.709 colour ((0, 0) for black). */
void sunlit__rec709_to_uv(const double rgb[3], double *u, double *v);

#endif
