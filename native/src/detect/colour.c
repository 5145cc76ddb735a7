/*
 * colour.c — is a source's colour plausible for daylight or a lamp? Its
 * chromaticity is compared with the Planckian locus in the CIE 1960 UCS
 * (u, v) diagram, the plane in which correlated colour temperature and the
 * distance Duv from the locus are defined (CIE 15:2004, section 9.5;
 * ANSI C78.377 uses the same Duv for white lamps).
 */
#include "detect.h"

/* Rec.709 / sRGB primaries with the D65 white to CIE 1931 XYZ (ITU-R
 * BT.709-6, IEC 61966-2-1); its middle row is the luminance weights. */
static void rec709_to_xyz(const double rgb[3], double xyz[3])
{
    xyz[0] = 0.4124 * rgb[0] + 0.3576 * rgb[1] + 0.1805 * rgb[2];
    xyz[1] = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
    xyz[2] = 0.0193 * rgb[0] + 0.1192 * rgb[1] + 0.9505 * rgb[2];
}

/* The Planckian locus in CIE 1960 (u, v): Krystek's rational approximation
 * (M. Krystek, "An algorithm to calculate correlated colour temperature",
 * Color Research & Application 10(1), 1985), within 1e-4 of the exact locus
 * from 1000 to 15000 K; up to 20000 K it stays within 5e-4 of Robertson's
 * table (Wyszecki & Stiles, Color Science, 2nd ed., table 1(3.11)). */
static void planckian_uv(double t, double *u, double *v)
{
    *u = (0.860117757 + 1.54118254e-4 * t + 1.28641212e-7 * t * t) /
         (1.0 + 8.42420235e-4 * t + 7.08145163e-7 * t * t);
    *v = (0.317398726 + 4.22806245e-5 * t + 4.20481691e-8 * t * t) /
         (1.0 - 2.89741816e-5 * t + 1.61456053e-7 * t * t);
}

/* The locus searched: 1000 K (candle and sodium lamps, the warmest lamps
 * photographed) to 20000 K (blue sky light, the coldest light a panorama's
 * source holds); a sun at sunset is about 1700-2000 K, at noon 5000-6000 K. */
static const double coldest_k = 20000.0, warmest_k = 1000.0;

/* A source is plausible within 0.05 of the locus in (u, v). White lamps are
 * held to 0.006 (ANSI C78.377), but a photographed source also carries the
 * camera's white balance, the sky's scattering and discharge lamps' own
 * tints: on Blender's bundled maps the suns lie within 0.012 of the locus
 * and the street lamps of night.exr within 0.038 (docs/detection.md). The
 * corrupted colours this guards against (a blue "sun" of RGB 0.136, 0.113,
 * 3.63) are 0.1 or more away. */
static const double plausible_duv = 0.05;

int sunlit__planckian_cct(const double rgb[3], double *cct_k, double *duv)
{
    double xyz[3];
    rec709_to_xyz(rgb, xyz);
    double denominator = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    if (!(xyz[1] > 0.0) || !(denominator > 0.0) || !isfinite(denominator))
        return 0;
    double u = 4.0 * xyz[0] / denominator, v = 6.0 * xyz[1] / denominator;
    /* The nearest point of the locus, searched in steps of 1 mired
     * (1e6 / T), a step along which the locus moves by at most 0.0012. */
    double best = INFINITY, sign = 1.0, best_mired = 1e6 / coldest_k;
    for (double mired = 1e6 / coldest_k; mired <= 1e6 / warmest_k; mired += 1.0) {
        double lu, lv, nu, nv;
        planckian_uv(1e6 / mired, &lu, &lv);
        double d = hypot(u - lu, v - lv);
        if (d < best) {
            best = d;
            best_mired = mired;
            /* Positive above the locus (towards green), as Duv is. */
            planckian_uv(1e6 / (mired + 1.0), &nu, &nv);
            double cross = (nu - lu) * (v - lv) - (nv - lv) * (u - lu);
            sign = cross >= 0.0 ? 1.0 : -1.0;
        }
    }
    if (cct_k)
        *cct_k = 1e6 / best_mired;
    if (duv)
        *duv = sign * best;
    return 1;
}

void sunlit__rec709_to_uv(const double rgb[3], double *u, double *v)
{
    double xyz[3];
    rec709_to_xyz(rgb, xyz);
    double denominator = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    *u = denominator > 0.0 ? 4.0 * xyz[0] / denominator : 0.0;
    *v = denominator > 0.0 ? 6.0 * xyz[1] / denominator : 0.0;
}

int sunlit__daylight_colour(const double rgb[3], double *duv, double daylight_rgb[3])
{
    double y = sunlit__luminance_d(rgb), distance = INFINITY;
    int plausible = 0;
    if (y > 0.0 && sunlit__planckian_cct(rgb, NULL, &distance))
        plausible = fabs(distance) <= plausible_duv;
    if (duv)
        *duv = isfinite(distance) ? distance : 1.0;
    /* A lamp's colour at luminance 1: the source's own when plausible, else
     * the Rec.709 white, which is CIE D65 (ITU-R BT.709-6), the standard
     * daylight of a sun with its sky. */
    for (int k = 0; k < 3; ++k)
        daylight_rgb[k] = plausible ? rgb[k] / y : 1.0;
    return plausible;
}
