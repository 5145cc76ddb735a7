/*
 * spectral.c — spectral samples to linear Rec.709 RGB, for spectral DDR
 * files.
 *
 * The CIE 1931 2-degree colour-matching functions are taken from the
 * multi-lobe analytic fit of Wyman, Sloan, Shirley 2013, "Simple analytic
 * approximations to the CIE XYZ color matching functions" (JCGT 2(2),
 * eq. 2 and table 1): piecewise Gaussians g(l; mu, s1, s2) with s1 below mu
 * and s2 above; the fit is within about 1% of the tabulated functions.
 * XYZ goes to linear Rec.709 with the matrix of IEC 61966-2-1 (sRGB, D65).
 * The spectrum (a reflectance-like quantity, pi f_r per wavelength) is
 * interpolated linearly between its samples and held constant beyond them;
 * the integral runs from 360 to 830 nm in 1 nm steps. Each channel is then
 * divided by that of a flat spectrum of 1, so a grey spectrum stays grey
 * with its value (white point = equal-energy white; a simplification that
 * keeps a white Lambertian file white).
 */
#include "brdf.h"

#include <math.h>

static double lobe(double l, double mu, double s1, double s2)
{
    double s = l < mu ? s1 : s2;
    double t = (l - mu) / s;
    return exp(-0.5 * t * t);
}

void sunlit__cie1931_xyz(double l, double xyz[3])
{
    xyz[0] = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
             0.065 * lobe(l, 501.1, 20.4, 26.2);
    xyz[1] = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
    xyz[2] = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
}

static void xyz_to_rec709(const double xyz[3], double rgb[3])
{
    rgb[0] = 3.2404542 * xyz[0] - 1.5371385 * xyz[1] - 0.4985314 * xyz[2];
    rgb[1] = -0.9692660 * xyz[0] + 1.8760108 * xyz[1] + 0.0415560 * xyz[2];
    rgb[2] = 0.0556434 * xyz[0] - 0.2040259 * xyz[1] + 1.0572252 * xyz[2];
}

static double spectrum_at(const double *wavelength, const double *value, int count, double l)
{
    if (count == 1 || l <= wavelength[0])
        return value[0];
    if (l >= wavelength[count - 1])
        return value[count - 1];
    int k = 0;
    while (k < count - 2 && wavelength[k + 1] <= l)
        ++k;
    double t = (l - wavelength[k]) / (wavelength[k + 1] - wavelength[k]);
    return value[k] + t * (value[k + 1] - value[k]);
}

void sunlit__spectrum_to_rgb(const double *wavelength_nm, const double *value, int count,
                             double rgb[3])
{
    double xyz[3] = {0, 0, 0}, white[3] = {0, 0, 0};
    for (int l = 360; l <= 830; ++l) {
        double cmf[3];
        sunlit__cie1931_xyz(l, cmf);
        double s = spectrum_at(wavelength_nm, value, count, l);
        for (int c = 0; c < 3; ++c) {
            xyz[c] += s * cmf[c];
            white[c] += cmf[c];
        }
    }
    double rgb_s[3], rgb_w[3];
    xyz_to_rec709(xyz, rgb_s);
    xyz_to_rec709(white, rgb_w);
    for (int c = 0; c < 3; ++c)
        rgb[c] = rgb_w[c] > 0.0 ? fmax(0.0, rgb_s[c] / rgb_w[c]) : 0.0;
}

void sunlit__spectrum_rgb_weights(const double *wavelength_nm, int count, double *weights)
{
    /* The conversion is linear in the samples (before the final clamp), so
     * each sample's contribution is the unclamped image of a unit spectrum. */
    double white[3] = {0, 0, 0};
    for (int k = 0; k < count * 3; ++k)
        weights[k] = 0.0;
    for (int l = 360; l <= 830; ++l) {
        double cmf[3], rgb[3];
        sunlit__cie1931_xyz(l, cmf);
        xyz_to_rec709(cmf, rgb);
        for (int c = 0; c < 3; ++c)
            white[c] += rgb[c];
        /* Hat-function weights of linear interpolation at l. */
        if (count == 1 || l <= wavelength_nm[0]) {
            for (int c = 0; c < 3; ++c)
                weights[c] += rgb[c];
        } else if (l >= wavelength_nm[count - 1]) {
            for (int c = 0; c < 3; ++c)
                weights[(count - 1) * 3 + c] += rgb[c];
        } else {
            int k = 0;
            while (k < count - 2 && wavelength_nm[k + 1] <= l)
                ++k;
            double t = (l - wavelength_nm[k]) / (wavelength_nm[k + 1] - wavelength_nm[k]);
            for (int c = 0; c < 3; ++c) {
                weights[k * 3 + c] += (1.0 - t) * rgb[c];
                weights[(k + 1) * 3 + c] += t * rgb[c];
            }
        }
    }
    for (int k = 0; k < count; ++k)
        for (int c = 0; c < 3; ++c)
            weights[k * 3 + c] = white[c] > 0.0 ? weights[k * 3 + c] / white[c] : 0.0;
}
