/*
 * coords.c — the transform between a pair of directions (w_i, w_o) and the
 * paper's table coordinates (sigma, theta, phi); the frame is defined in
 * brdf.h and sunlit.h. Angles come from atan2 of a sine and a cosine rather
 * than acos, so they stay accurate near 0 and 180 degrees.
 */
#include "brdf.h"

#include <math.h>

void sunlit__brdf_to_angles(const double wi[3], const double wo[3], double *sigma,
                            double *theta, double *phi)
{
    double li = sqrt(wi[0] * wi[0] + wi[1] * wi[1] + wi[2] * wi[2]);
    double lo = sqrt(wo[0] * wo[0] + wo[1] * wo[1] + wo[2] * wo[2]);
    if (!(li > 0.0) || !(lo > 0.0)) {
        *sigma = *theta = *phi = 0.0;
        return;
    }
    double i[3] = {wi[0] / li, wi[1] / li, wi[2] / li};
    double o[3] = {wo[0] / lo, wo[1] / lo, wo[2] / lo};
    double rho = hypot(i[0], i[1]); /* sin(sigma) */
    double s = atan2(rho, i[2]);
    /* Below the surface sigma would exceed 90 degrees; the table ends there. */
    if (s > SUNLIT__PI / 2.0)
        s = SUNLIT__PI / 2.0;
    double cos_s = cos(s), sin_s = sin(s);
    /* Incidence azimuth: 0 at normal incidence (isotropy makes any value
     * equivalent; 0 keeps the transform continuous with from_angles). */
    double cp = 1.0, sp = 0.0;
    if (rho > 0.0) {
        cp = i[0] / rho;
        sp = i[1] / rho;
    }
    double r[3] = {-sin_s * cp, -sin_s * sp, cos_s};
    double t0[3] = {cos_s * cp, cos_s * sp, sin_s};
    double b[3] = {-sp, cp, 0.0};
    double x = o[0] * t0[0] + o[1] * t0[1] + o[2] * t0[2];
    double y = o[0] * b[0] + o[1] * b[1];
    double z = o[0] * r[0] + o[1] * r[1] + o[2] * r[2];
    double transverse = hypot(x, y); /* sin(theta) */
    *sigma = s;
    *theta = atan2(transverse, z);
    if (transverse > 0.0) {
        double f = atan2(y, x);
        if (f < 0.0)
            f += 2.0 * SUNLIT__PI;
        if (f >= 2.0 * SUNLIT__PI)
            f = 0.0;
        *phi = f;
    } else {
        *phi = 0.0;
    }
}

void sunlit__brdf_from_angles(double sigma, double psi, double theta, double phi,
                              double wi[3], double wo[3])
{
    double cos_s = cos(sigma), sin_s = sin(sigma);
    double cp = cos(psi), sp = sin(psi);
    wi[0] = sin_s * cp;
    wi[1] = sin_s * sp;
    wi[2] = cos_s;
    double ct = cos(theta), st = sin(theta), cf = cos(phi), sf = sin(phi);
    double r[3] = {-sin_s * cp, -sin_s * sp, cos_s};
    double t0[3] = {cos_s * cp, cos_s * sp, sin_s};
    double b[3] = {-sp, cp, 0.0};
    for (int k = 0; k < 3; ++k)
        wo[k] = ct * r[k] + st * (cf * t0[k] + sf * b[k]);
}

void sunlit_brdf_directions_to_angles(const double wi[3], const double wo[3], double *sigma_deg,
                                      double *theta_deg, double *phi_deg)
{
    double s, t, f;
    sunlit__brdf_to_angles(wi, wo, &s, &t, &f);
    if (sigma_deg)
        *sigma_deg = s / SUNLIT__DEG;
    if (theta_deg)
        *theta_deg = t / SUNLIT__DEG;
    if (phi_deg)
        *phi_deg = f / SUNLIT__DEG;
}

void sunlit_brdf_angles_to_directions(double sigma_deg, double theta_deg, double phi_deg,
                                      double wi[3], double wo[3])
{
    double dummy_i[3], dummy_o[3];
    sunlit__brdf_from_angles(sigma_deg * SUNLIT__DEG, 0.0, theta_deg * SUNLIT__DEG,
                             phi_deg * SUNLIT__DEG, wi ? wi : dummy_i, wo ? wo : dummy_o);
}

void sunlit__brdf_node_directions(double sigma, double theta, double phi, double lift,
                                  double wi[3], double wo[3])
{
    double s = fmin(sigma, SUNLIT__PI / 2.0 - lift);
    sunlit__brdf_from_angles(s, 0.0, theta, phi, wi, wo);
    if (wo[2] < sin(lift)) {
        double horizontal = hypot(wo[0], wo[1]);
        double ce = cos(lift), se = sin(lift);
        if (horizontal > 0.0) {
            wo[0] = wo[0] / horizontal * ce;
            wo[1] = wo[1] / horizontal * ce;
        } else {
            wo[0] = ce;
            wo[1] = 0.0;
        }
        wo[2] = se;
    }
}

double sunlit__brdf_node_lift(const sunlit_brdf *b)
{
    double last = SUNLIT__PI / 2.0 - (b->n[0] >= 2 ? b->axis[0][b->n[0] - 2] : 0.0);
    return sunlit__clamp(0.5 * last, 1e-3, 0.05);
}
