/*
 * sky_integral.c — the horizontal illuminance of a relative CIE sky,
 *   I = int_{upper hemisphere} (L / L_z) cos(theta) d(omega)   [sr],
 * by nested adaptive Gauss-Kronrod quadrature.
 *
 * Why this shape: in zenith-angle / relative-azimuth coordinates (Z, dA)
 * the gradation depends on Z alone, so
 *   I = (1 / (f(Z_s) phi(0))) int_0^{pi/2} phi(Z) cos Z sin Z
 *         [ 2 int_0^pi f(chi(Z, dA)) d(dA) ] dZ,
 * using the symmetry of the sky about the solar meridian (dA -> -dA). The
 * indicatrix has a cone-shaped kink at the sun (exp(d chi), chi = |angle|),
 * which in these coordinates sits at dA = 0 (an end of the inner range) and
 * at Z = Z_s (where the outer range is split), so every panel the adaptive
 * rule refines is smooth inside and the rule converges quickly.
 *
 * The rule: Gauss-Kronrod 7/15 (Kronrod 1965; the nodes and weights are the
 * standard ones tabulated in QUADPACK, Piessens et al. 1983), the difference
 * between the 15- and 7-point results serving as the error estimate, panels
 * bisected until it meets the tolerance.
 */
#include "sky.h"

#include <math.h>

/* Abscissae on [-1, 1] of the 15-point Kronrod rule (positive half, the
 * centre last); the odd-indexed ones are the 7-point Gauss nodes. */
static const double kronrod_nodes[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
static const double kronrod_weights[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
/* Weights of the 7-point Gauss rule at kronrod_nodes[1], [3], [5], [7]. */
static const double gauss_weights[4] = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

/* Deep enough for a kink at a panel end to be resolved far below any
 * tolerance used here; bounded so a wild integrand cannot recurse forever. */
#define SKY_MAX_DEPTH 40

static double gauss_kronrod_panel(sunlit__integrand fn, void *context, double lo, double hi,
                                  double *error)
{
    double centre = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    double f_centre = fn(centre, context);
    double kronrod = kronrod_weights[7] * f_centre;
    double gauss = gauss_weights[3] * f_centre;
    for (int k = 0; k < 7; ++k) {
        double dx = half * kronrod_nodes[k];
        double pair = fn(centre - dx, context) + fn(centre + dx, context);
        kronrod += kronrod_weights[k] * pair;
        if (k & 1)
            gauss += gauss_weights[k >> 1] * pair;
    }
    *error = fabs((kronrod - gauss) * half);
    return kronrod * half;
}

static double adaptive(sunlit__integrand fn, void *context, double lo, double hi,
                       double tolerance, double whole, double error, int depth)
{
    if (error <= tolerance || depth >= SKY_MAX_DEPTH)
        return whole;
    double mid = 0.5 * (lo + hi);
    double error_left, error_right;
    double left = gauss_kronrod_panel(fn, context, lo, mid, &error_left);
    double right = gauss_kronrod_panel(fn, context, mid, hi, &error_right);
    return adaptive(fn, context, lo, mid, 0.5 * tolerance, left, error_left, depth + 1) +
           adaptive(fn, context, mid, hi, 0.5 * tolerance, right, error_right, depth + 1);
}

double sunlit__integrate_adaptive(sunlit__integrand fn, void *context, double lo, double hi,
                                  double tolerance)
{
    if (!(hi > lo))
        return 0.0;
    double error;
    double whole = gauss_kronrod_panel(fn, context, lo, hi, &error);
    return adaptive(fn, context, lo, hi, tolerance, whole, error, 0);
}

typedef struct hemisphere_context {
    const sunlit__cie_sky *sky;
    double sin_zs, zs;
    /* Set per outer node: the zenith angle being integrated over azimuth. */
    double z, sin_z;
} hemisphere_context;

/* f(chi) at relative azimuth dA for the current Z. chi from the haversine
 * form sin^2(chi/2) = sin^2((Z - Z_s)/2) + sin Z sin Z_s sin^2(dA/2), exact
 * to rounding near the sun where acos of a dot product is not. */
static double indicatrix_over_azimuth(double d_azimuth, void *context)
{
    hemisphere_context *h = context;
    double s1 = sin(0.5 * (h->z - h->zs));
    double s2 = sin(0.5 * d_azimuth);
    double haversine = s1 * s1 + h->sin_z * h->sin_zs * s2 * s2;
    double chi = 2.0 * asin(sqrt(sunlit__clamp(haversine, 0.0, 1.0)));
    return sunlit__cie_indicatrix(h->sky, chi, cos(chi));
}

static double ring_over_zenith(double z, void *context)
{
    hemisphere_context *h = context;
    h->z = z;
    h->sin_z = sin(z);
    /* The inner integrand is O(1..30). The |G7 - K15| estimate is very
     * pessimistic for smooth panels (the K15 result is far better than it
     * says), so 1e-9 absolute already gives ring values good to ~1e-12. */
    double ring = 2.0 * sunlit__integrate_adaptive(indicatrix_over_azimuth, h, 0.0, SUNLIT__PI,
                                                   1e-9);
    double cos_z = cos(z);
    return ring * sunlit__cie_gradation(h->sky, cos_z) * cos_z * h->sin_z;
}

double sunlit__cie_horizontal_integral(const sunlit__cie_sky *sky)
{
    hemisphere_context h = {sky, sin(sky->sun_zenith_rad), sky->sun_zenith_rad, 0.0, 0.0};
    const double top = 0.0, horizon = SUNLIT__PI / 2.0;
    /* I is 0.7..7 sr. With 1e-9 here and for the rings, every type at sun
     * elevations -10..90 deg agrees with a run at 1e-13 to 1.4e-11
     * (relative), at about 3.5 ms a call instead of 12 ms on the test
     * machine: far beyond what any caller needs. */
    const double tolerance = 1e-9;
    double sum;
    if (sky->sun_zenith_rad > top && sky->sun_zenith_rad < horizon) {
        sum = sunlit__integrate_adaptive(ring_over_zenith, &h, top, sky->sun_zenith_rad,
                                         0.5 * tolerance) +
              sunlit__integrate_adaptive(ring_over_zenith, &h, sky->sun_zenith_rad, horizon,
                                         0.5 * tolerance);
    } else {
        sum = sunlit__integrate_adaptive(ring_over_zenith, &h, top, horizon, tolerance);
    }
    return sum * sky->inv_norm;
}
