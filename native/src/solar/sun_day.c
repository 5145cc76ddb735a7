/*
 * sun_day.c — sunrise, sun transit and sunset of one date: SPA appendix A.2
 * (Reda & Andreas 2004, after Meeus, Astronomical Algorithms, ch. 15), with
 * the polar cases reported instead of left as sentinels.
 */
#include "solar.h"

#include <math.h>
#include <string.h>

/* Sun's mean angular radius, degrees (SPA A.2). */
#define SUN_RADIUS_DEG 0.26667

/* Sidereal degrees per solar day: 360.985647 (SPA A.2). */
#define SIDEREAL_DEG_PER_DAY 360.985647

static double fraction_of_day(double value)
{
    double f = value - floor(value);
    return f >= 1.0 ? 0.0 : f;
}

/* Three-point interpolation of a daily quantity at day fraction n, the
 * values taken at 0 TT of the day before, the day and the day after (SPA
 * A.2, Meeus eq. 3.3). Differences are wrapped into (-180, 180] so a
 * right ascension crossing 360 interpolates smoothly (SPA does the same by
 * reducing differences larger than 2 degrees). */
static double interpolate(const double value[3], double n)
{
    double a = sunlit__degrees_pm180(value[1] - value[0]);
    double b = sunlit__degrees_pm180(value[2] - value[1]);
    double c = b - a;
    return value[1] + n * (a + b + c * n) / 2.0;
}

const char *sunlit_sun_day_kind_name(sunlit_sun_day_kind kind)
{
    switch (kind) {
    case SUNLIT_SUN_DAY_NORMAL: return "normal";
    case SUNLIT_SUN_DAY_POLAR_DAY: return "polar_day";
    case SUNLIT_SUN_DAY_POLAR_NIGHT: return "polar_night";
    }
    return "unknown";
}

sunlit_status sunlit_sun_day_compute(const sunlit_solar_params *params,
                                     const sunlit_datetime *date, sunlit_sun_day *out)
{
    const char *f = "sunlit_sun_day_compute";
    sunlit_solar_params p;
    sunlit_datetime d;
    sunlit_status status = sunlit__solar_params_in(params, &p, f);
    if (status == SUNLIT_OK)
        status = sunlit__datetime_in(date, &d, f);
    if (status == SUNLIT_OK)
        status = SUNLIT__STRUCT_CHECK(sunlit_sun_day, out, f);
    if (status != SUNLIT_OK)
        return status;
    params = &p;
    date = &d;

    /* 0 h UT of the date (SPA A.2 step 1). */
    sunlit_datetime midnight = *date;
    midnight.hour = 0;
    midnight.minute = 0;
    midnight.second = 0.0;
    midnight.utc_offset_hours = 0.0;
    double jd0 = sunlit__julian_day(&midnight);

    /* Apparent sidereal time at Greenwich at 0 UT (SPA eq. 28-29)
     * and the sun's geocentric alpha, delta at 0 TT of the days before, of
     * and after the date (Delta T = 0, SPA A.2 steps 2-3). */
    sunlit__spa_geocentric g;
    sunlit__spa_geocentric_at(jd0, params->delta_t_s, &g);
    double nu = g.sidereal_time_deg;
    double equation_of_time = g.equation_of_time_min;
    double alpha[3], delta[3];
    for (int i = 0; i < 3; ++i) {
        sunlit__spa_geocentric day;
        sunlit__spa_geocentric_at(jd0 + (i - 1), 0.0, &day);
        alpha[i] = day.right_ascension_deg;
        delta[i] = day.declination_deg;
    }

    double phi = params->latitude_deg * SUNLIT__DEG;
    double sigma = params->longitude_deg;
    /* Altitude of the sun's centre at rise and set: the upper limb on the
     * refracted horizon, h0' = -(0.26667 + refraction) (SPA A.2 step 5). */
    double h0_prime = -(SUN_RADIUS_DEG + params->atmos_refraction_deg);

    /* SPA keeps each event's day fraction m in [0, 1) of the UT day. With a
     * clock far from UT (Tokyo, +9 h) that picks an event of the next or the
     * previous local date, so here the fractions are reduced to the local
     * date instead: m + offset in [0, 1). For the report's example (-7 h)
     * both choices agree. */
    double offset_days = date->utc_offset_hours / 24.0;

    /* Approximate transit, day fraction of the UT date. */
    double m[3];
    m[0] = fraction_of_day((alpha[1] - sigma - nu) / 360.0 + offset_days) - offset_days;

    /* Local hour angle of rise and set. |argument| > 1: the sun
     * never crosses h0' on this date. */
    double cos_phi = cos(phi), sin_phi = sin(phi);
    double d1 = delta[1] * SUNLIT__DEG;
    double argument_denominator = cos_phi * cos(d1);
    double argument = argument_denominator != 0.0
                          ? (sin(h0_prime * SUNLIT__DEG) - sin_phi * sin(d1)) /
                                argument_denominator
                          : (sin(h0_prime * SUNLIT__DEG) - sin_phi * sin(d1) < 0 ? -2.0 : 2.0);
    sunlit_sun_day_kind kind = SUNLIT_SUN_DAY_NORMAL;
    double h0_hour_angle = 0.0;
    if (argument < -1.0)
        kind = SUNLIT_SUN_DAY_POLAR_DAY;
    else if (argument > 1.0)
        kind = SUNLIT_SUN_DAY_POLAR_NIGHT;
    else
        h0_hour_angle = acos(argument) / SUNLIT__DEG; /* [0, 180] */

    /* Approximate rise and set, on the local date. */
    m[1] = fraction_of_day(m[0] - h0_hour_angle / 360.0 + offset_days) - offset_days;
    m[2] = fraction_of_day(m[0] + h0_hour_angle / 360.0 + offset_days) - offset_days;

    /* Refine each event with the interpolated place. */
    double hour_angle[3], altitude[3], delta_prime[3];
    for (int i = 0; i < 3; ++i) {
        double nu_i = nu + SIDEREAL_DEG_PER_DAY * m[i];
        double n = m[i] + params->delta_t_s / 86400.0;
        double alpha_prime = interpolate(alpha, n);
        delta_prime[i] = interpolate(delta, n);
        hour_angle[i] = sunlit__degrees_pm180(nu_i + sigma - alpha_prime);
        double dp = delta_prime[i] * SUNLIT__DEG;
        double s = sin_phi * sin(dp) + cos_phi * cos(dp) * cos(hour_angle[i] * SUNLIT__DEG);
        altitude[i] = asin(sunlit__clamp(s, -1.0, 1.0)) / SUNLIT__DEG;
    }

    double transit = m[0] - hour_angle[0] / 360.0;
    double rise = -1.0, set = -1.0;
    if (kind == SUNLIT_SUN_DAY_NORMAL) {
        double event[2];
        for (int k = 1; k <= 2; ++k) {
            /* Newton step on the altitude. Where the sun
             * barely reaches h0' (sin H' ~ 0 near the polar boundary) the
             * step is ill-conditioned and is skipped. */
            double denominator = 360.0 * cos(delta_prime[k] * SUNLIT__DEG) * cos_phi *
                                 sin(hour_angle[k] * SUNLIT__DEG);
            double correction = 0.0;
            if (fabs(denominator) > 1e-9)
                correction = (altitude[k] - h0_prime) / denominator;
            if (!(fabs(correction) < 0.5))
                correction = 0.0;
            event[k - 1] = m[k] + correction;
        }
        rise = 24.0 * fraction_of_day(event[0] + offset_days);
        set = 24.0 * fraction_of_day(event[1] + offset_days);
    }

    sunlit_sun_day result;
    sunlit_sun_day_init(&result);
    result.kind = kind;
    result.sunrise_hours = rise;
    result.transit_hours = 24.0 * fraction_of_day(transit + offset_days);
    result.sunset_hours = set;
    result.transit_elevation_deg = altitude[0];
    result.equation_of_time_min = equation_of_time;
    return SUNLIT__STRUCT_OUT(sunlit_sun_day, out, &result, f);
}

void sunlit_sun_day_init(sunlit_sun_day *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
