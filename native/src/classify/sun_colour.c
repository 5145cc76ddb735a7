/*
 * sun_colour.c — the colour of the direct sun at a given elevation through
 * a clear atmosphere, to compare a sun candidate's colour with: air mass
 * reddens the sun from about 5500 K overhead to about 2000 K on the
 * horizon, so a warm "sun" high in the sky is a lamp.
 *
 * The model is the textbook one of spectral direct irradiance (Iqbal, "An
 * Introduction to Solar Radiation", 1983, chapter 6; Bird and Riordan,
 * J. Climate Appl. Meteor. 25, 1986), kept to the two terms that set the
 * colour:
 *   E(l) = B(l, 5772 K) exp(-m (tau_R(l) + tau_a(l)))
 *   - B: Planck's law at the Sun's effective temperature, 5772 K (IAU 2015
 *     Resolution B3), standing for the extraterrestrial spectrum, whose
 *     chromaticity it matches within the precision needed here;
 *   - tau_R = 0.008735 l^-4.08 (l in um), Rayleigh scattering of the
 *     standard atmosphere at sea level (Leckner 1978, in Iqbal eq. 6.9.3);
 *   - tau_a = beta l^-alpha, Angstrom's aerosol law with alpha = 1.3 and
 *     beta = 0.1, a clear sky (Iqbal 6.12; beta 0.0-0.5 runs from very
 *     clear to turbid);
 *   - m: the Kasten-Young air mass (sunlit_air_mass).
 * Ozone's Chappuis band and water vapour are left out: at m = 10 they move
 * the colour by under 100 K against the 120 mired the classification
 * allows for white balance.
 * The spectrum is weighed with the CIE 1931 colour-matching functions
 * (brdf/spectral.c) from 380 to 780 nm in 5 nm steps, and its correlated
 * colour temperature taken on the Planckian locus (detect/colour.c).
 */
#include "classify.h"

#include "../brdf/brdf.h"
#include "../detect/detect.h"

#include <math.h>

#define SUN_EFFECTIVE_TEMPERATURE_K 5772.0
#define RAYLEIGH_COEFFICIENT 0.008735 /* Leckner 1978, wavelength in um */
#define RAYLEIGH_EXPONENT 4.08
#define ANGSTROM_ALPHA 1.3
#define ANGSTROM_BETA 0.1
/* Planck's second radiation constant c2 = h c / k, m K (CODATA 2018). */
#define PLANCK_C2_M_K 1.438776877e-2

double sunlit__direct_sun_cct_k(double elevation_deg)
{
    if (!(elevation_deg > 0.0))
        return 0.0;
    double m = sunlit_air_mass(90.0 - elevation_deg);
    double xyz[3] = {0.0, 0.0, 0.0};
    for (double nm = 380.0; nm <= 780.0; nm += 5.0) {
        double um = nm * 1e-3, metres = nm * 1e-9;
        double planck = 1.0 / (pow(metres, 5.0) *
                               (exp(PLANCK_C2_M_K / (metres * SUN_EFFECTIVE_TEMPERATURE_K)) - 1.0));
        double tau = RAYLEIGH_COEFFICIENT * pow(um, -RAYLEIGH_EXPONENT) +
                     ANGSTROM_BETA * pow(um, -ANGSTROM_ALPHA);
        double e = planck * exp(-m * tau), cmf[3];
        sunlit__cie1931_xyz(nm, cmf);
        for (int k = 0; k < 3; ++k)
            xyz[k] += e * cmf[k];
    }
    /* To linear Rec.709 (IEC 61966-2-1), where the locus search works; a
     * very red colour has a negative blue channel, which the linear
     * round trip back to XYZ keeps exactly. */
    double scale = xyz[1] > 0.0 ? 1.0 / xyz[1] : 0.0;
    double rgb[3] = {
        (3.2404542 * xyz[0] - 1.5371385 * xyz[1] - 0.4985314 * xyz[2]) * scale,
        (-0.9692660 * xyz[0] + 1.8760108 * xyz[1] + 0.0415560 * xyz[2]) * scale,
        (0.0556434 * xyz[0] - 0.2040259 * xyz[1] + 1.0572252 * xyz[2]) * scale};
    double cct = 0.0;
    return sunlit__planckian_cct(rgb, &cct, NULL) ? cct : 0.0;
}
