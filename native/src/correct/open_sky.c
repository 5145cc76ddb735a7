/*
 * open_sky.c — is a pixel of a residual map open sky? Street canyons and
 * forests hide much of a panorama's sky behind facades and foliage that are
 * often only 3-7 times darker than the sky (luminance 0.07-0.21 against
 * 0.5 on real maps), too bright for a plain luminance floor. What sets
 * them apart is that they are textured (windows, joints, leaves: the
 * luminance changes from pixel to pixel by tens of percent, where a clear
 * or overcast sky changes by a few percent per degree, CIE S 011/E:2003's
 * gradations being smooth) and, for foliage, brick and earth, coloured
 * unlike any sky (blue well below green). The calibration of the paper's
 * reconstruction (section 4) needs a pixel of open sky, and the CIE type
 * fit needs a sample of it.
 */
#include "correct.h"

#include <math.h>

/* Blue / green below this is not sky: clear skies have B > G, overcast
 * ones B ~ G, and even a low sun's yellowed sky keeps B/G around 0.6-0.8
 * away from the horizon; foliage (B/G ~ 0.3), brick and soil (~0.5) do
 * not reach it. */
#define SKY_MIN_BLUE_OVER_GREEN 0.55
/* Half width of the texture window in steps, and the step in pixels (one
 * step is 360/1024 deg whatever the map's width, so the window covers
 * about 1.8 deg on every map and costs 25 pixels). */
#define TEXTURE_HALF_STEPS 2
#define TEXTURE_REFERENCE_WIDTH 1024

int sunlit__sky_colour_ok(const float *p)
{
    if (!(p[0] >= 0.0f && p[1] >= 0.0f && p[2] >= 0.0f))
        return 0;
    if (!(p[1] > 0.0f))
        return p[2] > 0.0f || p[0] > 0.0f ? p[2] >= p[0] * 0.5f : 0;
    return (double)p[2] >= SKY_MIN_BLUE_OVER_GREEN * (double)p[1];
}

double sunlit__sky_texture(const sunlit_image *image, int row, int col)
{
    int w = sunlit_image_width(image), h = sunlit_image_height(image);
    const float *rgb = sunlit_image_pixels(image);
    int step = w / TEXTURE_REFERENCE_WIDTH;
    if (step < 1)
        step = 1;
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (int dr = -TEXTURE_HALF_STEPS; dr <= TEXTURE_HALF_STEPS; ++dr) {
        int r = row + dr * step;
        if (r < 0 || r >= h)
            continue;
        for (int dc = -TEXTURE_HALF_STEPS; dc <= TEXTURE_HALF_STEPS; ++dc) {
            int c = ((col + dc * step) % w + w) % w;
            const float *p = rgb + ((size_t)r * w + c) * 3;
            double y = sunlit_luminance(p);
            /* A dead or invalid pixel inside the window is texture too. */
            if (!isfinite(y) || !(y > 0.0))
                return INFINITY;
            double l = log(y);
            sum += l;
            sum2 += l * l;
            ++n;
        }
    }
    if (n < 2)
        return INFINITY;
    double mean = sum / n, var = sum2 / n - mean * mean;
    return var > 0.0 ? sqrt(var) : 0.0;
}
