/*
 * synthetic.h — panoramas the tests build: a uniform or graded sky and
 * discs of known radiance at known directions, rasterised with their exact
 * pixel coverage (by solid angle), so every expected figure is analytic.
 */
#ifndef SUNLIT_TEST_SYNTHETIC_H
#define SUNLIT_TEST_SYNTHETIC_H

#include "sunlit.h"

#include <math.h>
#include <stdlib.h>

#define SYN_PI 3.14159265358979323846
#define SYN_DEG (SYN_PI / 180.0)

/* A map of uniform radiance `l` (grey). */
static inline sunlit_image *syn_uniform(int width, int height, float l)
{
    sunlit_image *image = NULL;
    if (sunlit_image_create(width, height, NULL, &image) != SUNLIT_OK)
        return NULL;
    float *p = sunlit_image_pixels_mutable(image);
    for (size_t i = 0; i < (size_t)width * height * 3; ++i)
        p[i] = l;
    return image;
}

/* Solid angle of a cone of half-angle r: 2 pi (1 - cos r). */
static inline double syn_cap_solid_angle(double radius_rad)
{
    return 2.0 * SYN_PI * (1.0 - cos(radius_rad));
}

/* Add a disc of radiance `l` (grey, added over what is there), centre
 * `dir`, angular radius `radius_rad`. Pixels the disc may touch are
 * supersampled n x n (at least), each subsample weighted by its solid angle (cos e),
 * so a pixel gets l * (its covered solid angle / its solid angle). */
static inline void syn_add_disc(sunlit_image *image, const double dir[3], double radius_rad,
                                double l, int n)
{
    int w = sunlit_image_width(image), h = sunlit_image_height(image);
    float *p = sunlit_image_pixels_mutable(image);
    double cos_r = cos(radius_rad);
    /* The coverage error of an n x n grid falls only as 1/n along the edge:
     * keep the disc's radius at 200 subsamples or more (0.1% or better). */
    double radius_pixels = radius_rad / (2.0 * SYN_PI / w);
    int needed = (int)ceil(200.0 / radius_pixels);
    if (n < needed)
        n = needed > 512 ? 512 : needed;
    /* A pixel can only be touched if its centre is within r + its diagonal. */
    double pixel_diag = sqrt(2.0) * 2.0 * SYN_PI / w;
    double cos_reach = cos(fmin(radius_rad + pixel_diag, SYN_PI));
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            double c[3];
            sunlit_equirect_direction((x + 0.5) / w, (y + 0.5) / h, c);
            /* Rows at a pole that the disc reaches are all touched, whatever
             * their centres' distance. */
            double margin = SYN_PI / 2 - radius_rad - 2 * SYN_PI / h;
            int near_pole = fabs(asin(c[2])) > margin && fabs(asin(dir[2])) > margin &&
                            c[2] * dir[2] > 0.0;
            if (!near_pole && c[0] * dir[0] + c[1] * dir[1] + c[2] * dir[2] < cos_reach)
                continue;
            /* The subsample grid is shifted per pixel (a Weyl sequence), so a
             * disc edge that follows a row or a column (a disc at the pole)
             * does not meet the same grid in every pixel. */
            double shift_u = fmod((x + 1) * 0.6180339887498949 + y * 0.7548776662466927, 1.0);
            double shift_v = fmod((x + 1) * 0.5698402909980532 + y * 0.6180339887498949, 1.0);
            double covered = 0.0, total = 0.0;
            for (int j = 0; j < n; ++j) {
                double v = (y + (j + shift_v) / n) / h;
                double weight = cos(SYN_PI * (0.5 - v));
                for (int i = 0; i < n; ++i) {
                    double d[3];
                    sunlit_equirect_direction((x + (i + shift_u) / n) / w, v, d);
                    total += weight;
                    if (d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2] >= cos_r)
                        covered += weight;
                }
            }
            if (covered > 0.0) {
                float add = (float)(l * covered / total);
                float *q = p + ((size_t)y * w + x) * 3;
                q[0] += add;
                q[1] += add;
                q[2] += add;
            }
        }
    }
}

/* The energy a map holds, per channel: sum of value * pixel solid angle,
 * valid (finite, non-negative) pixels only. */
static inline void syn_energy(const sunlit_image *image, double out[3])
{
    int w = sunlit_image_width(image), h = sunlit_image_height(image);
    const float *p = sunlit_image_pixels(image);
    out[0] = out[1] = out[2] = 0.0;
    for (int y = 0; y < h; ++y) {
        double dw = sunlit_equirect_pixel_solid_angle(w, h, y);
        for (int x = 0; x < w; ++x) {
            const float *q = p + ((size_t)y * w + x) * 3;
            if (!(isfinite(q[0]) && isfinite(q[1]) && isfinite(q[2])))
                continue;
            if (q[0] < 0 || q[1] < 0 || q[2] < 0)
                continue;
            for (int k = 0; k < 3; ++k)
                out[k] += q[k] * dw;
        }
    }
}

static inline double syn_angle_deg(const double a[3], const double b[3])
{
    double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};
    double s = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return atan2(s, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / SYN_DEG;
}

#endif
