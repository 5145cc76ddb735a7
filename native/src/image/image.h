/*
 * image.h — the image handle's layout and the equirect helpers the other
 * modules share. Internal.
 */
#ifndef SUNLIT_IMAGE_H
#define SUNLIT_IMAGE_H

#include "../core/core.h"

#include <math.h>

#ifdef __cplusplus
extern "C" {
#endif

struct sunlit_image {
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

/* Luminance of a pixel, or -1 when any channel is NaN, Inf or negative, so
 * callers can skip invalid pixels with one test. */
static inline double sunlit__valid_luminance(const float *p)
{
    if (!(isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2])))
        return -1.0;
    if (p[0] < 0.0f || p[1] < 0.0f || p[2] < 0.0f)
        return -1.0;
    return sunlit__luminance_f(p);
}

#ifdef __cplusplus
}
#endif

#endif
