/*
 * image.h — the image handle's layout and the equirect helpers the other
 * modules share. Internal.
 */
#ifndef SUNLIT_IMAGE_H
#define SUNLIT_IMAGE_H

#include "../core/core.h"

#include <math.h>
#ifndef __cplusplus
#include <stdatomic.h>
#endif

#ifdef __cplusplus
extern "C" {
#endif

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

#ifdef __cplusplus
}
#endif

#endif
