/*
 * equirect_filter.c — the taps and footprints of equirect_filter.h.
 *
 * The kernels are Cycles' (kernel/device/cpu/image.h): Closest reads the
 * pixel containing the point; Linear is bilinear between the four pixel
 * centres around it; Cubic (and Smart, which Cycles' CPU kernel reads as
 * Cubic) is the uniform cubic B-spline over the 4 x 4 centres around it
 * (de Boor, "A Practical Guide to Splines", the cardinal cubic B-spline;
 * the weights below are its four pieces at the fraction t). The B-spline
 * smooths: at a pixel centre it gives (1/6, 4/6, 1/6) of the pixel and its
 * neighbours per axis, not the pixel itself.
 */
#include "equirect_filter.h"

#include <math.h>

#define PI_F 3.14159265358979323846f

static int wrap(long long i, int n)
{
    long long m = i % n;
    return (int)(m < 0 ? m + n : m);
}

/* The first tap and the fraction of a point past it: Cycles centres the
 * linear and cubic samples with an offset of half a pixel. */
static long long split(double x, double offset, double *t)
{
    double shifted = x - offset;
    double f = floor(shifted);
    *t = shifted - f;
    /* A fraction rounded up to 1 (x just below an integer) is the next
     * pixel's 0: the same value, by continuity. */
    if (*t >= 1.0) {
        *t = 0.0;
        f += 1.0;
    }
    return (long long)f;
}

static void cubic_weights(double t, float w[4])
{
    /* The cubic B-spline's pieces at t in [0, 1): (1 - t)^3 / 6,
     * (3t^3 - 6t^2 + 4) / 6, (-3t^3 + 3t^2 + 3t + 1) / 6, t^3 / 6. */
    double s = 1.0 - t;
    w[0] = (float)(s * s * s / 6.0);
    w[1] = (float)((3.0 * t * t * t - 6.0 * t * t + 4.0) / 6.0);
    w[2] = (float)((-3.0 * t * t * t + 3.0 * t * t + 3.0 * t + 1.0) / 6.0);
    w[3] = (float)(t * t * t / 6.0);
}

static void axis(sunlit_texture_interpolation interpolation, int n, double x, int index[4],
                 float weight[4])
{
    double t;
    if (interpolation == SUNLIT_INTERPOLATION_CLOSEST) {
        index[0] = wrap(split(x, 0.0, &t), n);
        weight[0] = 1.0f;
    } else if (interpolation == SUNLIT_INTERPOLATION_LINEAR) {
        long long i = split(x, 0.5, &t);
        index[0] = wrap(i, n);
        index[1] = wrap(i + 1, n);
        weight[0] = (float)(1.0 - t);
        weight[1] = (float)t;
    } else {
        long long i = split(x, 0.5, &t);
        for (int k = 0; k < 4; ++k)
            index[k] = wrap(i - 1 + k, n);
        cubic_weights(t, weight);
    }
}

void sunlit__equirect_taps_at(sunlit_texture_interpolation interpolation, int width, int height,
                              double x, double y, sunlit__equirect_taps *taps)
{
    /* Far outside the map (an unchecked caller): one period's position,
     * so that the integer conversion below cannot overflow. */
    if (!(fabs(x) < 1e15))
        x = isfinite(x) ? fmod(x, (double)width) : 0.0;
    if (!(fabs(y) < 1e15))
        y = isfinite(y) ? fmod(y, (double)height) : 0.0;
    taps->count = interpolation == SUNLIT_INTERPOLATION_CLOSEST  ? 1
                  : interpolation == SUNLIT_INTERPOLATION_LINEAR ? 2
                                                                 : 4;
    axis(interpolation, width, x, taps->columns, taps->column_weight);
    axis(interpolation, height, y, taps->rows, taps->row_weight);
}

void sunlit__equirect_position_f(int width, int height, float x_dir, float y_dir, float z_dir,
                                 float *x, float *y)
{
    /* u = 1/2 - phi / (2 pi), v = 1/2 - elevation / pi (sunlit_equirect_uv),
     * the elevation by atan2 against the horizontal length, which keeps
     * its precision near the poles (asin of z does not). */
    float phi = atan2f(y_dir, x_dir);
    float elevation = atan2f(z_dir, hypotf(x_dir, y_dir));
    *x = (0.5f - phi * (0.5f / PI_F)) * (float)width;
    *y = (0.5f - elevation * (1.0f / PI_F)) * (float)height;
}

void sunlit__equirect_footprint(sunlit_texture_interpolation interpolation, int *radius,
                                double kernel[5])
{
    /* The integral over a unit pixel of the interpolant's basis function
     * centred k pixels away: for the tent (linear B-spline) the quadratic
     * B-spline's values at the integers, (1, 6, 1) / 8; for the cubic
     * B-spline the quartic's, (1, 76, 230, 76, 1) / 384 (a B-spline of
     * degree n convolved with the unit box is the one of degree n + 1). */
    if (interpolation == SUNLIT_INTERPOLATION_CLOSEST) {
        *radius = 0;
        kernel[0] = 1.0;
    } else if (interpolation == SUNLIT_INTERPOLATION_LINEAR) {
        *radius = 1;
        kernel[0] = kernel[2] = 1.0 / 8.0;
        kernel[1] = 6.0 / 8.0;
    } else {
        *radius = 2;
        kernel[0] = kernel[4] = 1.0 / 384.0;
        kernel[1] = kernel[3] = 76.0 / 384.0;
        kernel[2] = 230.0 / 384.0;
    }
}
