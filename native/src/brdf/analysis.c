/*
 * analysis.c — albedo (directional-hemispherical reflectance) and the
 * reciprocity check of a table or of an analytic model.
 *
 * Albedo: rho(sigma) = (1/pi) Int_{H+} (pi f_r) cos(theta_o) dw_o. The
 * integral runs over the sphere about the mirror direction r, in the
 * table's own coordinates, where glossy lobes are compact:
 *   dw_o = sin(theta) dtheta dphi, cos(theta_o) = cos t cos s + sin t sin s cos f,
 * and the horizon is cut exactly: for a ring theta the visible phi are
 * |phi| < acos(-cot t cot s), so the integrand goes smoothly to 0 at the
 * ends of each phi range and no cell straddles the horizon. theta is cut
 * into rings with quadratic spacing (dense near r), each ring weighted by
 * its exact cos(t_a) - cos(t_b) and sampled at its mid-cosine; phi by the
 * midpoint rule over the visible range.
 */
#include "brdf.h"

#include <math.h>

void sunlit__albedo_quadrature(sunlit__angles_function f, const void *context, double sigma,
                               int theta_rings, int phi_points, double rgb[3])
{
    double cos_s = cos(sigma), sin_s = sin(sigma);
    double sum[3] = {0, 0, 0};
    for (int r = 0; r < theta_rings; ++r) {
        double xa = (double)r / theta_rings, xb = (double)(r + 1) / theta_rings;
        double ta = SUNLIT__PI * xa * xa, tb = SUNLIT__PI * xb * xb;
        double ring = cos(ta) - cos(tb);
        double theta = acos(0.5 * (cos(ta) + cos(tb)));
        double ct = cos(theta), st = sin(theta);
        double phi_max;
        double denominator = st * sin_s;
        if (denominator <= 1e-300) {
            if (ct * cos_s <= 0.0)
                continue;
            phi_max = SUNLIT__PI;
        } else {
            double c = -ct * cos_s / denominator;
            if (c >= 1.0)
                continue;
            phi_max = c <= -1.0 ? SUNLIT__PI : acos(c);
        }
        double step = 2.0 * phi_max / phi_points;
        double ring_sum[3] = {0, 0, 0};
        for (int j = 0; j < phi_points; ++j) {
            double phi = -phi_max + (j + 0.5) * step;
            double height = ct * cos_s + st * sin_s * cos(phi);
            if (height <= 0.0)
                continue;
            double v[3];
            f(context, sigma, theta, phi < 0.0 ? phi + 2.0 * SUNLIT__PI : phi, v);
            for (int c = 0; c < 3; ++c)
                ring_sum[c] += v[c] * height;
        }
        for (int c = 0; c < 3; ++c)
            sum[c] += ring * step * ring_sum[c];
    }
    for (int c = 0; c < 3; ++c)
        rgb[c] = sum[c] / SUNLIT__PI;
}

static void table_function(const void *context, double sigma, double theta, double phi,
                           double rgb[3])
{
    sunlit__brdf_lookup((const sunlit_brdf *)context, sigma, theta, phi, rgb);
}

sunlit_status sunlit_brdf_albedo(const sunlit_brdf *brdf, double sigma_deg, double rgb[3])
{
    if (!brdf || !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_albedo: NULL argument");
    if (!isfinite(sigma_deg) || sigma_deg < 0.0 || sigma_deg > 90.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_albedo: sigma %g degrees, expected [0, 90]", sigma_deg);
    int rings = 4 * brdf->n[1];
    if (rings < 256)
        rings = 256;
    sunlit__albedo_quadrature(table_function, brdf, sigma_deg * SUNLIT__DEG, rings, 128, rgb);
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_reciprocity_error(const sunlit_brdf *brdf, double *error)
{
    if (!brdf || !error)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_reciprocity_error: NULL argument");
    /* 9 x 9 polar angles (5 .. 85 degrees) x 10 azimuth differences
     * (0 .. 180 degrees): 810 pairs spread over the upper hemisphere. */
    double difference = 0.0, magnitude = 0.0;
    for (int a = 0; a < 9; ++a) {
        double ti = (5.0 + 10.0 * a) * SUNLIT__DEG;
        double wi[3] = {sin(ti), 0.0, cos(ti)};
        for (int b = 0; b < 9; ++b) {
            double to = (5.0 + 10.0 * b) * SUNLIT__DEG;
            for (int k = 0; k < 10; ++k) {
                double d = 20.0 * k * SUNLIT__DEG;
                double wo[3] = {sin(to) * cos(d), sin(to) * sin(d), cos(to)};
                double forward[3], backward[3];
                sunlit_brdf_evaluate(brdf, wi, wo, forward);
                sunlit_brdf_evaluate(brdf, wo, wi, backward);
                double x = sunlit__luminance_d(forward), y = sunlit__luminance_d(backward);
                difference += (x - y) * (x - y);
                magnitude += 0.25 * (x + y) * (x + y);
            }
        }
    }
    *error = magnitude > 0.0 ? sqrt(difference / magnitude) : 0.0;
    return SUNLIT_OK;
}
