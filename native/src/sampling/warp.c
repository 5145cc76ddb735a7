/*
 * warp.c — maps from the unit square to directions (see sampling.h). Each
 * pdf is per unit solid angle (pdf_w).
 */
#include "sampling.h"

#include <math.h>

void sunlit__warp_uniform_sphere(double u0, double u1, double w[3])
{
    /* z uniform in [-1, 1] gives equal area (Archimedes' hat-box theorem). */
    double z = 1.0 - 2.0 * u0;
    double r = sqrt(fmax(0.0, 1.0 - z * z));
    double phi = 2.0 * SUNLIT__PI * u1;
    w[0] = r * cos(phi);
    w[1] = r * sin(phi);
    w[2] = z;
}

double sunlit__warp_uniform_sphere_pdf_w(void)
{
    return 1.0 / (4.0 * SUNLIT__PI);
}

void sunlit__warp_uniform_hemisphere(double u0, double u1, double w[3])
{
    double z = u0;
    double r = sqrt(fmax(0.0, 1.0 - z * z));
    double phi = 2.0 * SUNLIT__PI * u1;
    w[0] = r * cos(phi);
    w[1] = r * sin(phi);
    w[2] = z;
}

double sunlit__warp_uniform_hemisphere_pdf_w(const double w[3])
{
    return w[2] >= 0.0 ? 1.0 / (2.0 * SUNLIT__PI) : 0.0;
}

void sunlit__warp_concentric_disc(double u0, double u1, double p[2])
{
    /* Shirley & Chiu 1997: squares around the centre map to rings, so
     * strata stay compact and the map is area-preserving up to pi/4. */
    double a = 2.0 * u0 - 1.0, b = 2.0 * u1 - 1.0;
    if (a == 0.0 && b == 0.0) {
        p[0] = p[1] = 0.0;
        return;
    }
    double r, phi;
    if (fabs(a) > fabs(b)) {
        r = a;
        phi = (SUNLIT__PI / 4.0) * (b / a);
    } else {
        r = b;
        phi = SUNLIT__PI / 2.0 - (SUNLIT__PI / 4.0) * (a / b);
    }
    p[0] = r * cos(phi);
    p[1] = r * sin(phi);
}

void sunlit__warp_concentric_disc_invert(const double p[2], double u[2])
{
    double r = hypot(p[0], p[1]);
    double phi = atan2(p[1], p[0]);
    if (phi < -SUNLIT__PI / 4.0)
        phi += 2.0 * SUNLIT__PI; /* phi in [-pi/4, 7 pi/4) */
    double a, b;
    if (phi < SUNLIT__PI / 4.0) { /* right wedge: r = a */
        a = r;
        b = phi * a / (SUNLIT__PI / 4.0);
    } else if (phi < 3.0 * SUNLIT__PI / 4.0) { /* top wedge: r = b */
        b = r;
        a = -(phi - SUNLIT__PI / 2.0) * b / (SUNLIT__PI / 4.0);
    } else if (phi < 5.0 * SUNLIT__PI / 4.0) { /* left wedge: r = -a */
        a = -r;
        b = (phi - SUNLIT__PI) * a / (SUNLIT__PI / 4.0);
    } else { /* bottom wedge: r = -b */
        b = -r;
        a = -(phi - 3.0 * SUNLIT__PI / 2.0) * b / (SUNLIT__PI / 4.0);
    }
    u[0] = sunlit__clamp(0.5 * (a + 1.0), 0.0, 1.0);
    u[1] = sunlit__clamp(0.5 * (b + 1.0), 0.0, 1.0);
}

void sunlit__warp_cosine_hemisphere(double u0, double u1, double w[3])
{
    /* Malley's method: uniform points on the disc, lifted to the sphere,
     * have density cos(theta) / pi per solid angle. */
    double p[2];
    sunlit__warp_concentric_disc(u0, u1, p);
    w[0] = p[0];
    w[1] = p[1];
    w[2] = sqrt(fmax(0.0, 1.0 - p[0] * p[0] - p[1] * p[1]));
}

double sunlit__warp_cosine_hemisphere_pdf_w(const double w[3])
{
    return w[2] > 0.0 ? w[2] / SUNLIT__PI : 0.0;
}

void sunlit__warp_cosine_hemisphere_invert(const double w[3], double u[2])
{
    double p[2] = {w[0], w[1]};
    sunlit__warp_concentric_disc_invert(p, u);
}

void sunlit__orthonormal_basis(const float n[3], float t[3], float b[3])
{
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float c = n[0] * n[1] * a;
    t[0] = 1.0f + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}
