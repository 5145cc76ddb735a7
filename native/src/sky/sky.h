/*
 * sky.h — internal interface of the sky module: a CIE general sky prepared
 * for one sun position (so the per-direction work is a dot product, an acos
 * and two exponentials), the hemisphere quadrature, and the IES constants the
 * renderer shares. Nothing here is exported.
 */
#ifndef SUNLIT__SKY_H
#define SUNLIT__SKY_H

#include "../core/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One CIE S 011/E:2003 sky type with the sun fixed. */
typedef struct sunlit__cie_sky {
    int type;               /* 1..15 */
    double a, b, c, d, e;   /* the standard's gradation (a, b) and indicatrix (c, d, e) */
    double sun[3];          /* unit vector towards the sun, in the frame of the caller */
    double sun_zenith_rad;  /* Z_s, 0..pi (a sun below the horizon has Z_s > pi/2) */
    double exp_d_half_pi;   /* exp(d pi / 2), a constant of the indicatrix */
    double inv_norm;        /* 1 / (f(Z_s) phi(0)): the zenith normalisation */
} sunlit__cie_sky;

/* Prepare `sky` for `type` and a sun at sun_elevation_deg / sun_azimuth_deg
 * (world convention: azimuth from +Y towards +X). Fails with
 * SUNLIT_ERROR_INVALID_ARGUMENT (message naming `caller`) for a type outside
 * 1..15 or an elevation that is not finite or outside -90..90. */
sunlit_status sunlit__cie_sky_init(sunlit__cie_sky *sky, int type, double sun_elevation_deg,
                                   double sun_azimuth_deg, const char *caller);

/* The gradation phi(Z) = 1 + a exp(b / cos Z) for cos Z > 0; its limit 1 at
 * and below the horizon (every b of the standard is negative, so
 * exp(b / cos Z) -> 0 as cos Z -> 0+). */
double sunlit__cie_gradation(const sunlit__cie_sky *sky, double cos_z);

/* The scattering indicatrix f(chi) = 1 + c (exp(d chi) - exp(d pi/2))
 * + e cos^2(chi), chi in radians, 0..pi. Positive for every type. */
double sunlit__cie_indicatrix(const sunlit__cie_sky *sky, double chi, double cos_chi);

/* L / L_z for the unit direction `dir`: 0 strictly below the horizon.
 * chi is computed with atan2(|sun x dir|, sun . dir), accurate near the sun. */
double sunlit__cie_relative(const sunlit__cie_sky *sky, const double dir[3]);

/* The integral over the upper hemisphere of (L / L_z) cos(theta) d(omega),
 * steradians (nested adaptive Gauss-Kronrod, see sky_integral.c). */
double sunlit__cie_horizontal_integral(const sunlit__cie_sky *sky);

/* One-dimensional adaptive Gauss-Kronrod (7-point Gauss, 15-point Kronrod)
 * integration of fn over [lo, hi] to an absolute tolerance; shared so that
 * the nested integral and the tests of the module use one rule. */
typedef double (*sunlit__integrand)(double x, void *context);
double sunlit__integrate_adaptive(sunlit__integrand fn, void *context, double lo, double hi,
                                  double tolerance);

#ifdef __cplusplus
}
#endif

/* The most the sun can deliver at normal incidence on any day, lux: the IES
 * solar illuminance constant (RP-21 1984) at perihelion, the largest
 * Earth-Sun distance factor of the year (daylight.c). No measured sun, and
 * no sky on a horizontal plane, can exceed it. */
double sunlit__extraterrestrial_max_lx(void);

#endif
