/*
 * cie_sky.c — the CIE standard general sky: the table of the 15 types and
 * the relative luminance L / L_z of any direction.
 *
 * Source: CIE S 011/E:2003 = ISO 15469:2004, "Spatial distribution of
 * daylight — CIE standard general sky", as restated by Darula & Kittler,
 * "CIE general sky standard defining luminance distributions", Proc. eSim
 * 2002. The standard composes six gradation groups (a, b) with six
 * indicatrix groups (c, d, e) into 15 types:
 *   gradation   phi(Z) = 1 + a exp(b / cos Z)                       (eq. 1)
 *   indicatrix  f(chi) = 1 + c [exp(d chi) - exp(d pi/2)] + e cos^2 chi (eq. 2)
 *   L / L_z = f(chi) phi(Z) / (f(Z_s) phi(0))                         (eq. 3)
 *   cos chi = cos Z_s cos Z + sin Z_s sin Z cos(alpha - alpha_s)      (eq. 4)
 * All angles in radians inside; the public API speaks degrees.
 */
#include "sky.h"

#include <math.h>

typedef struct cie_type_row {
    double a, b, c, d, e;
    const char *description;
} cie_type_row;

/* CIE S 011/E:2003 table 1 (Darula & Kittler 2002, table 1). Dimensionless
 * coefficients; the descriptions paraphrase the standard's. */
static const cie_type_row cie_types[SUNLIT_CIE_SKY_TYPE_COUNT] = {
    {4.0, -0.70, 0.0, -1.0, 0.00,
     "overcast, steep gradation towards the zenith, azimuthally uniform (CIE overcast-like)"},
    {4.0, -0.70, 2.0, -1.5, 0.15,
     "overcast, steep gradation, slight brightening towards the sun"},
    {1.1, -0.80, 0.0, -1.0, 0.00,
     "overcast, moderate gradation, azimuthally uniform"},
    {1.1, -0.80, 2.0, -1.5, 0.15,
     "overcast, moderate gradation, slight brightening towards the sun"},
    {0.0, -1.00, 0.0, -1.0, 0.00, "sky of uniform luminance"},
    {0.0, -1.00, 2.0, -1.5, 0.15,
     "partly cloudy, no gradation towards the zenith, slight brightening towards the sun"},
    {0.0, -1.00, 5.0, -2.5, 0.30,
     "partly cloudy, no gradation towards the zenith, brighter circumsolar region"},
    {0.0, -1.00, 10.0, -3.0, 0.45,
     "partly cloudy, no gradation towards the zenith, distinct solar corona"},
    {-1.0, -0.55, 2.0, -1.5, 0.15, "partly cloudy, the sun obscured"},
    {-1.0, -0.55, 5.0, -2.5, 0.30, "partly cloudy, brighter circumsolar region"},
    {-1.0, -0.55, 10.0, -3.0, 0.45, "white-blue sky with a distinct solar corona"},
    {-1.0, -0.32, 10.0, -3.0, 0.45, "CIE standard clear sky, low atmospheric turbidity"},
    {-1.0, -0.32, 16.0, -3.0, 0.30, "CIE standard clear sky, polluted atmosphere"},
    {-1.0, -0.15, 16.0, -3.0, 0.30, "cloudless turbid sky with a broad solar corona"},
    {-1.0, -0.15, 24.0, -2.8, 0.15, "white-blue turbid sky with a broad solar corona"},
};

int sunlit_cie_sky_type_count(void)
{
    return SUNLIT_CIE_SKY_TYPE_COUNT;
}

sunlit_status sunlit_cie_sky_parameters(int type, double abcde[5], const char **description)
{
    if (type < 1 || type > SUNLIT_CIE_SKY_TYPE_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_cie_sky_parameters: sky type %d is not one of the CIE "
                            "standard's 1..%d",
                            type, SUNLIT_CIE_SKY_TYPE_COUNT);
    const cie_type_row *row = &cie_types[type - 1];
    if (abcde) {
        abcde[0] = row->a;
        abcde[1] = row->b;
        abcde[2] = row->c;
        abcde[3] = row->d;
        abcde[4] = row->e;
    }
    if (description)
        *description = row->description;
    return SUNLIT_OK;
}

double sunlit__cie_gradation(const sunlit__cie_sky *sky, double cos_z)
{
    /* Eq. 1. At the horizon b / cos Z -> -inf (b < 0 for every type), so the
     * exponential vanishes and phi -> 1; testing cos Z > 0 avoids the
     * division by zero and keeps the limit exact. */
    if (!(cos_z > 0.0))
        return 1.0;
    return 1.0 + sky->a * exp(sky->b / cos_z);
}

double sunlit__cie_indicatrix(const sunlit__cie_sky *sky, double chi, double cos_chi)
{
    /* Eq. 2; d < 0 for every type, so exp(d chi) is in (0, 1] over 0..pi. */
    return 1.0 + sky->c * (exp(sky->d * chi) - sky->exp_d_half_pi) + sky->e * cos_chi * cos_chi;
}

sunlit_status sunlit__cie_sky_init(sunlit__cie_sky *sky, int type, double sun_elevation_deg,
                                   double sun_azimuth_deg, const char *caller)
{
    if (type < 1 || type > SUNLIT_CIE_SKY_TYPE_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sky type %d is not one of the CIE standard's 1..%d", caller,
                            type, SUNLIT_CIE_SKY_TYPE_COUNT);
    if (!isfinite(sun_elevation_deg) || sun_elevation_deg < -90.0 || sun_elevation_deg > 90.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sun elevation %g deg is outside -90..90", caller,
                            sun_elevation_deg);
    if (!isfinite(sun_azimuth_deg))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sun azimuth is not a finite number of degrees", caller);
    const cie_type_row *row = &cie_types[type - 1];
    sky->type = type;
    sky->a = row->a;
    sky->b = row->b;
    sky->c = row->c;
    sky->d = row->d;
    sky->e = row->e;
    sunlit_elevation_azimuth_to_direction(sun_elevation_deg, sun_azimuth_deg, sky->sun);
    sky->sun_zenith_rad = (90.0 - sun_elevation_deg) * SUNLIT__DEG;
    sky->exp_d_half_pi = exp(sky->d * SUNLIT__PI / 2.0);
    /* Eq. 3's denominator: at the zenith chi = Z_s and Z = 0, so L / L_z = 1
     * there by construction. f > 0 for all types and all Z_s in 0..pi (its
     * smallest value, type 15 at chi = pi, is about 0.86), so this is finite
     * for a sun anywhere, below the horizon included. */
    double f_sun = sunlit__cie_indicatrix(sky, sky->sun_zenith_rad, cos(sky->sun_zenith_rad));
    double phi_zenith = 1.0 + sky->a * exp(sky->b);
    sky->inv_norm = 1.0 / (f_sun * phi_zenith);
    return SUNLIT_OK;
}

double sunlit__cie_relative(const sunlit__cie_sky *sky, const double dir[3])
{
    double cos_z = dir[2];
    if (cos_z < 0.0)
        return 0.0; /* the standard describes the upper hemisphere only */
    const double *s = sky->sun;
    double dot = s[0] * dir[0] + s[1] * dir[1] + s[2] * dir[2];
    double cx = s[1] * dir[2] - s[2] * dir[1];
    double cy = s[2] * dir[0] - s[0] * dir[2];
    double cz = s[0] * dir[1] - s[1] * dir[0];
    /* atan2 of |cross| and dot keeps chi accurate near 0, where acos(dot)
     * loses half the digits. */
    double chi = atan2(sqrt(cx * cx + cy * cy + cz * cz), dot);
    double f = sunlit__cie_indicatrix(sky, chi, cos(chi));
    return f * sunlit__cie_gradation(sky, cos_z) * sky->inv_norm;
}

sunlit_status sunlit_cie_relative_luminance(int type, double sun_elevation_deg,
                                            double sun_azimuth_deg, const double direction[3],
                                            double *relative)
{
    if (!direction || !relative)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_cie_relative_luminance: NULL argument");
    double length = sqrt(direction[0] * direction[0] + direction[1] * direction[1] +
                         direction[2] * direction[2]);
    if (!(length > 0.0) || !isfinite(length))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_cie_relative_luminance: the direction must be a finite, "
                            "non-zero vector");
    sunlit__cie_sky sky;
    sunlit_status status = sunlit__cie_sky_init(&sky, type, sun_elevation_deg, sun_azimuth_deg,
                                                "sunlit_cie_relative_luminance");
    if (status != SUNLIT_OK)
        return status;
    double unit[3] = {direction[0] / length, direction[1] / length, direction[2] / length};
    *relative = sunlit__cie_relative(&sky, unit);
    return SUNLIT_OK;
}

sunlit_status sunlit_cie_horizontal_integral(int type, double sun_elevation_deg,
                                             double *integral_sr)
{
    if (!integral_sr)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_cie_horizontal_integral: NULL argument");
    sunlit__cie_sky sky;
    sunlit_status status =
        sunlit__cie_sky_init(&sky, type, sun_elevation_deg, 0.0, "sunlit_cie_horizontal_integral");
    if (status != SUNLIT_OK)
        return status;
    *integral_sr = sunlit__cie_horizontal_integral(&sky);
    return SUNLIT_OK;
}

sunlit_status sunlit_cie_zenith_luminance(int type, double sun_elevation_deg,
                                          double e_sky_horizontal_lx, double *zenith_nits)
{
    if (!zenith_nits)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_cie_zenith_luminance: NULL argument");
    if (!isfinite(e_sky_horizontal_lx) || e_sky_horizontal_lx < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_cie_zenith_luminance: the sky illuminance %g lx must be "
                            "finite and >= 0",
                            e_sky_horizontal_lx);
    double integral = 0.0;
    sunlit_status status = sunlit_cie_horizontal_integral(type, sun_elevation_deg, &integral);
    if (status != SUNLIT_OK)
        return status;
    /* integral > 0 always: f > 0 and phi >= 1 + a exp(b / cos Z) > 0 over
     * the hemisphere for every type (a >= -1 and b < 0). */
    *zenith_nits = e_sky_horizontal_lx / integral;
    return SUNLIT_OK;
}
