/*
 * image.h — the image handle's layout and the equirect helpers the other
 * modules share. Internal.
 */
#ifndef SUNLIT__IMAGE_H
#define SUNLIT__IMAGE_H

#include "../core/core.h"

#include <math.h>
#ifndef __cplusplus
#include <stdatomic.h>
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Columns fall into 8 sectors of 45 degrees of u (detection's segments,
 * the paper section 2): column c is in sector c * 8 / width, rounded down. */
#define SUNLIT__SECTORS 8

/* First column of sector s (s = SUNLIT__SECTORS gives width): the least c
 * with c * SUNLIT__SECTORS / width >= s, i.e. ceil(s * width / SECTORS). */
static inline int sunlit__sector_begin(int width, int s)
{
    return (int)(((int64_t)s * width + SUNLIT__SECTORS - 1) / SUNLIT__SECTORS);
}

/* One row of the upper hemisphere, in map units; valid pixels only, their
 * negative channels clamped (the rule below), sums in column order. */
typedef struct sunlit__row_stats {
    double sum;                          /* luminance of the row's valid pixels */
    double sector_sum[SUNLIT__SECTORS];  /* the same per sector */
    double sector_max[SUNLIT__SECTORS];  /* largest luminance, -1 with no valid pixel */
    int64_t sector_valid[SUNLIT__SECTORS]; /* valid pixels */
} sunlit__row_stats;

/* What detection and analysis need of the whole map (stats.c). */
typedef struct sunlit__image_stats {
    int width, height, upper_rows;
    int64_t nan_pixels, inf_pixels, negative_pixels, clamped_pixels, valid_pixels;
    double max_luminance;          /* of valid pixels; 0 when none is above 0 */
    double min_positive_luminance; /* INFINITY when no valid pixel is above 0 */
    double min_valid_luminance;    /* INFINITY when no pixel is valid */
    double ceiling;                /* largest channel of a valid pixel, 0 if none */
    sunlit__row_stats *rows;       /* upper_rows (sunlit__upper_rows); owned */
} sunlit__image_stats;

struct sunlit_image {
    /* References (sunlit_image_retain / _release): 1 at creation; the image
     * is freed when the count reaches 0. C11 atomic in C; the C++ reader
     * (image_oiio.cpp) never touches it and sees a same-sized int. */
#ifdef __cplusplus
    int references;
#else
    atomic_int references;
#endif
    int width, height;
    float *rgb; /* width * height * 3, row-major, top row first; owned */
    double nits_per_unit;
    sunlit_nits_source nits_source;
    /* How the file became this image (sunlit_image_get_file_info); for an
     * image not read from a file, both windows are the image itself. */
    sunlit_image_file_info file;
    /* The pixels' statistics, trusted only while stats_valid: every writer
     * of rgb inside the library clears it. pixels_exposed is set for good
     * by sunlit_image_pixels_mutable, whose pointer may be written at any
     * later time: such an image is measured afresh by every call. */
    sunlit__image_stats stats;
    int stats_valid;
    int pixels_exposed;
};

/* Allocate an uninitialised image handle with pixel storage. */
sunlit_status sunlit__image_new(int width, int height, sunlit_image **out);

/* Elevation in radians of the top edge of row `row` (row 0 starts at pi/2). */
static inline double sunlit__row_top_elevation(int height, int row)
{
    return SUNLIT__PI * (0.5 - (double)row / height);
}

/* Elevation in radians of the centre of row `row`. */
static inline double sunlit__row_centre_elevation(int height, int row)
{
    return SUNLIT__PI * (0.5 - (row + 0.5) / height);
}

/* The cosine-weighted solid angle of one pixel of row `row`, integrated over
 * the part of its band above the horizon:
 *   int cos(theta) dw = (2 pi / W) int sin(e) cos(e) de
 *                     = (pi / W) (sin^2 e_top - sin^2 e_bottom),
 * so a uniform sky L gives E = pi L exactly (the Lambertian identity). */
double sunlit__pixel_projected_solid_angle_h(int width, int height, int row);

/* Number of rows whose band lies at least partly above the horizon. */
static inline int sunlit__upper_rows(int height)
{
    return (height + 1) / 2;
}

/* The per-pixel validity rule, shared by detection, analysis and the
 * illuminance sums (docs/detection.md, "Which pixels count"):
 * - NaN or Inf in any channel: the pixel is invalid (counted, kept out);
 * - luminance of the stored channels below zero: the pixel is invalid
 *   (truly negative: codec ringing or a bad conversion; counted, kept out
 *   of every sum except a source's, which takes the ringing around it);
 * - otherwise the pixel is valid and its negative channels, if any, are
 *   clamped to 0 (counted). Lossy codecs (OpenEXR DWAA/DWAB) and cube-map
 *   conversions leave such channels beside bright ones (-8e-7 next to
 *   15008). The tolerance is relative to the pixel's largest channel: as
 *   the smallest Rec.709 weight over the largest is 0.0722 / 0.7152 =
 *   0.101, a channel down to -10% of the largest never makes the luminance
 *   negative, so it is always clamped; on Blender's DWAB maps clamping adds
 *   at most 1.2e-7 of a map's energy. */
typedef enum sunlit__pixel_class {
    SUNLIT__PIXEL_VALID = 0,   /* every channel finite and >= 0 */
    SUNLIT__PIXEL_CLAMPED = 1, /* valid once its negative channels are set to 0 */
    SUNLIT__PIXEL_NEGATIVE = 2,
    SUNLIT__PIXEL_NONFINITE = 3
} sunlit__pixel_class;

static inline sunlit__pixel_class sunlit__classify_pixel(const float *p)
{
    if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])))
        return SUNLIT__PIXEL_NONFINITE;
    if (p[0] >= 0.0f && p[1] >= 0.0f && p[2] >= 0.0f)
        return SUNLIT__PIXEL_VALID;
    return sunlit__luminance_f(p) < 0.0 ? SUNLIT__PIXEL_NEGATIVE : SUNLIT__PIXEL_CLAMPED;
}

/* The pixel's channels as the sums take them (negative channels of a valid
 * pixel clamped to 0) into out[3]; returns its luminance, or -1 when the
 * pixel is invalid (out is then zero). */
static inline double sunlit__valid_rgb(const float *p, float out[3])
{
    sunlit__pixel_class c = sunlit__classify_pixel(p);
    if (c == SUNLIT__PIXEL_NEGATIVE || c == SUNLIT__PIXEL_NONFINITE) {
        out[0] = out[1] = out[2] = 0.0f;
        return -1.0;
    }
    for (int k = 0; k < 3; ++k)
        out[k] = p[k] > 0.0f ? p[k] : 0.0f;
    return sunlit__luminance_f(out);
}

/* Luminance of a pixel under the rule above, or -1 when it is invalid, so
 * callers can skip invalid pixels with one test. */
static inline double sunlit__valid_luminance(const float *p)
{
    float clamped[3];
    return sunlit__valid_rgb(p, clamped);
}

/* ---- statistics (stats.c) ----------------------------------------------- */

/* Start empty statistics of a width x height map (allocates the rows). */
sunlit_status sunlit__image_stats_begin(sunlit__image_stats *stats, int width, int height);
/* Add rows [first, end) of the map's pixels rgb; call in row order, each row
 * once. */
void sunlit__image_stats_add_rows(sunlit__image_stats *stats, const float *rgb, int first,
                                  int end);
/* One pass over the whole image into *out (the caller releases it). */
sunlit_status sunlit__image_stats_compute(const sunlit_image *image, sunlit__image_stats *out);
/* The image's statistics: its cache when valid, otherwise computed into
 * *local and not stored (const callers may run side by side). *out points
 * at one of the two; release *local afterwards either way. */
sunlit_status sunlit__image_stats_get(const sunlit_image *image, sunlit__image_stats *local,
                                      const sunlit__image_stats **out);
void sunlit__image_stats_release(sunlit__image_stats *stats);
/* Store *stats (taken over, left empty) as the image's cache; the image's
 * owner only. */
void sunlit__image_stats_adopt(sunlit_image *image, sunlit__image_stats *stats);
/* The pixels changed: forget the cache. */
void sunlit__image_stats_invalidate(sunlit_image *image);
/* dst (a copy of src's pixels) takes a copy of src's cache, if valid. */
sunlit_status sunlit__image_stats_copy(sunlit_image *dst, const sunlit_image *src);

#ifdef __cplusplus
}
#endif

#endif
