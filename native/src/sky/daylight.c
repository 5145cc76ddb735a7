/*
 * daylight.c — absolute daylight levels from the IES daylight availability
 * formulas: IES RP-21 "Recommended practice for the calculation of daylight
 * availability", J. Illum. Eng. Soc. 13(4), 381-392 (1984), built on Gillette
 * (1983/1984), and the IESNA Lighting Handbook's daylighting chapter.
 *
 *   eccentricity   (r0/r)^2 = 1 + 0.034 cos(2 pi (J - 2) / 365)
 *   extraterrestrial  E_xn = 127.5 klx (r0/r)^2    (solar illuminance constant)
 *   direct normal  E_dn = E_xn exp(-c m)            (Bouguer-Lambert law)
 *   direct horizontal E_dh = E_dn sin h
 *   sky horizontal E_kh = A + B sin(h)^C  klx
 *   air mass       m (Kasten & Young 1989, below)
 *
 * Constants by sky condition (IES RP-21 tables):
 *                    c (extinction)   A (klx)   B (klx)   C
 *   clear            0.21             0.8       15.5      0.5
 *   partly cloudy    0.80             0.3       45.0      1.0
 *   overcast         no sun           0.3       21.0      1.0
 * The clear-sky row is the one DESIGN.md and the tests check (its
 * E_dh / E_kh ratios: 0.94 at 10 deg ... 6.3 at 90 deg).
 */
#include "sky.h"

#include <math.h>
#include <string.h>

/* IES solar illuminance constant, lux (RP-21 1984): the illuminance of the
 * sun at the mean Earth-Sun distance outside the atmosphere. */
#define IES_SOLAR_ILLUMINANCE_CONSTANT_LX 127500.0

typedef struct ies_condition {
    int has_sun;       /* overcast: the sun is not seen */
    double extinction; /* c, per unit air mass */
    double sky_a_klx, sky_b_klx, sky_exponent;
    const char *name;
} ies_condition;

static const ies_condition ies_conditions[3] = {
    {1, 0.21, 0.8, 15.5, 0.5, "clear"},
    {1, 0.80, 0.3, 45.0, 1.0, "partly_cloudy"},
    {0, 0.00, 0.3, 21.0, 1.0, "overcast"},
};

const char *sunlit_sky_condition_name(sunlit_sky_condition condition)
{
    if ((int)condition < 0 || (int)condition > 2)
        return NULL;
    return ies_conditions[condition].name;
}

double sunlit_air_mass(double zenith_deg)
{
    /* Kasten & Young, "Revised optical air mass tables and approximation
     * formula", Applied Optics 28(22), 4735-4738 (1989), eq. 3:
     *   m = 1 / (cos z + 0.50572 (96.07995 - z)^-1.6364), z in degrees.
     * Its pole is at z = 96.08 deg; clamping to 0..90 keeps it finite and
     * gives the horizon value (about 37.92) for a sun at or below it. NaN
     * becomes the horizon too, so the result is always finite. */
    double z = isnan(zenith_deg) ? 90.0 : sunlit__clamp(zenith_deg, 0.0, 90.0);
    return 1.0 / (cos(z * SUNLIT__DEG) + 0.50572 * pow(96.07995 - z, -1.6364));
}

double sunlit_eccentricity_factor(int day_of_year)
{
    if (day_of_year <= 0)
        return 1.0; /* 0: the mean distance, by this API's definition */
    if (day_of_year > 366)
        day_of_year = 366;
    /* IES RP-21 / Lighting Handbook form: perihelion near 3 January, the
     * amplitude 0.034 = 2 e with the orbit's eccentricity e = 0.0167. */
    return 1.0 + 0.034 * cos(2.0 * SUNLIT__PI * (day_of_year - 2) / 365.0);
}

sunlit_status sunlit_daylight_compute(double sun_elevation_deg, int day_of_year,
                                      sunlit_sky_condition condition, sunlit_daylight *out)
{
    sunlit_status checked = SUNLIT__STRUCT_CHECK(sunlit_daylight, out, "sunlit_daylight_compute");
    if (checked != SUNLIT_OK)
        return checked;
    if (!isfinite(sun_elevation_deg) || sun_elevation_deg < -90.0 || sun_elevation_deg > 90.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_daylight_compute: sun elevation %g deg is outside -90..90",
                            sun_elevation_deg);
    if (day_of_year < 0 || day_of_year > 366)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_daylight_compute: day of year %d is outside 1..366 (0 = "
                            "mean Earth-Sun distance)",
                            day_of_year);
    if ((int)condition < 0 || (int)condition > 2)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_daylight_compute: unknown sky condition %d", (int)condition);
    const ies_condition *ies = &ies_conditions[condition];
    sunlit_daylight d;
    sunlit_daylight_init(&d);
    d.sun_elevation_deg = sun_elevation_deg;
    d.day_of_year = day_of_year;
    d.condition = condition;
    d.eccentricity_factor = sunlit_eccentricity_factor(day_of_year);
    d.e_extraterrestrial_lx = IES_SOLAR_ILLUMINANCE_CONSTANT_LX * d.eccentricity_factor;
    d.air_mass = sunlit_air_mass(90.0 - sun_elevation_deg);
    if (sun_elevation_deg >= 0.0) {
        double sin_h = sin(sun_elevation_deg * SUNLIT__DEG);
        if (ies->has_sun) {
            d.e_direct_normal_lx = d.e_extraterrestrial_lx * exp(-ies->extinction * d.air_mass);
            d.e_direct_horizontal_lx = d.e_direct_normal_lx * sin_h;
        }
        d.e_sky_horizontal_lx =
            1000.0 * (ies->sky_a_klx + ies->sky_b_klx * pow(sin_h, ies->sky_exponent));
    }
    /* Below the horizon the IES formulas have no branch (no twilight): all
     * illuminances stay 0, as initialised. */
    d.e_global_horizontal_lx = d.e_direct_horizontal_lx + d.e_sky_horizontal_lx;
    d.ratio = d.e_sky_horizontal_lx > 0.0 ? d.e_direct_horizontal_lx / d.e_sky_horizontal_lx
                                          : 0.0;
    return SUNLIT__STRUCT_OUT(sunlit_daylight, out, &d, "sunlit_daylight_compute");
}

void sunlit_daylight_init(sunlit_daylight *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}

double sunlit__extraterrestrial_max_lx(void)
{
    double largest = 0.0;
    for (int day = 1; day <= 366; ++day)
        largest = fmax(largest, sunlit_eccentricity_factor(day));
    return IES_SOLAR_ILLUMINANCE_CONSTANT_LX * largest;
}
