/*
 * filter.c — the Blackman-Harris pixel filter and its sampling table.
 *
 * The window is the four-term Blackman-Harris of Harris, "On the Use of
 * Windows for Harmonic Analysis with the Discrete Fourier Transform",
 * Proc. IEEE 66(1), 1978, table 1 (-92 dB): over phase v in [0, 2 pi],
 *     w(v) = a0 - a1 cos v + a2 cos 2v - a3 cos 3v,
 *     a = (0.35875, 0.48829, 0.14128, 0.01168).
 * Cycles (intern/cycles/scene/film.cpp) spreads it over twice the user's
 * width, so a width of W pixels has the support [-W, W] on each axis; we
 * keep that so Blender's filter_width means the same here.
 *
 * The CDF is the window's integral in closed form,
 *     C(v) = a0 v - a1 sin v + a2 sin(2v) / 2 - a3 sin(3v) / 3,
 * C(2 pi) = 2 pi a0; the table holds its inverse at evenly spaced u, found
 * by bisection (C is increasing: w > 0 on (0, 2 pi), w(0) = 6e-5), and is
 * read with linear interpolation, as Cycles reads its filter table.
 */
#include "filter.h"

#include <math.h>

static const double BH_A0 = 0.35875, BH_A1 = 0.48829, BH_A2 = 0.14128, BH_A3 = 0.01168;

static double bh_window(double v)
{
    return BH_A0 - BH_A1 * cos(v) + BH_A2 * cos(2.0 * v) - BH_A3 * cos(3.0 * v);
}

static double bh_integral(double v)
{
    return BH_A0 * v - BH_A1 * sin(v) + BH_A2 * sin(2.0 * v) / 2.0 - BH_A3 * sin(3.0 * v) / 3.0;
}

/* Offset in pixels to phase: [-radius, radius] -> [0, 2 pi]. */
static double phase(double width_px, double offset_px)
{
    return 2.0 * SUNLIT__PI * (offset_px / (2.0 * width_px) + 0.5);
}

double sunlit__filter_density(double width_px, double offset_px)
{
    if (fabs(offset_px) > width_px)
        return 0.0;
    /* dv / dx = pi / width; the window's integral over [0, 2 pi] is 2 pi a0. */
    return bh_window(phase(width_px, offset_px)) * (SUNLIT__PI / width_px) /
           (2.0 * SUNLIT__PI * BH_A0);
}

double sunlit__filter_cdf(double width_px, double offset_px)
{
    if (offset_px <= -width_px)
        return 0.0;
    if (offset_px >= width_px)
        return 1.0;
    return bh_integral(phase(width_px, offset_px)) / (2.0 * SUNLIT__PI * BH_A0);
}

void sunlit__filter_prepare(sunlit__filter *filter, double width_px)
{
    filter->width_px = width_px;
    filter->radius_px = width_px;
    const double total = 2.0 * SUNLIT__PI * BH_A0;
    const int last = SUNLIT__FILTER_TABLE_SIZE - 1;
    for (int i = 0; i <= last; ++i) {
        double target = total * (double)i / last;
        double lo = 0.0, hi = 2.0 * SUNLIT__PI;
        /* 60 halvings take 2 pi below 1e-17: the double's resolution. */
        for (int k = 0; k < 60; ++k) {
            double mid = 0.5 * (lo + hi);
            if (bh_integral(mid) < target)
                lo = mid;
            else
                hi = mid;
        }
        double v = 0.5 * (lo + hi);
        filter->inverse_cdf[i] = (float)((v / (2.0 * SUNLIT__PI) - 0.5) * 2.0 * width_px);
    }
    /* Exactly symmetric ends, so no offset leaves the support. */
    filter->inverse_cdf[0] = (float)-width_px;
    filter->inverse_cdf[last] = (float)width_px;
}

float sunlit__filter_sample(const sunlit__filter *filter, float u)
{
    float x = u * (float)(SUNLIT__FILTER_TABLE_SIZE - 1);
    int i = (int)x;
    if (i >= SUNLIT__FILTER_TABLE_SIZE - 1)
        i = SUNLIT__FILTER_TABLE_SIZE - 2;
    if (i < 0)
        i = 0;
    float t = x - (float)i;
    return filter->inverse_cdf[i] + t * (filter->inverse_cdf[i + 1] - filter->inverse_cdf[i]);
}
