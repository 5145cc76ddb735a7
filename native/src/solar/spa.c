/*
 * spa.c — the NREL Solar Position Algorithm (Reda & Andreas, "Solar Position
 * Algorithm for Solar Radiation Applications", NREL/TP-560-34302, 2003,
 * revised 2008; "SPA" below): the Sun's apparent geocentric place (SPA
 * section 3.1-3.9) and its topocentric zenith and azimuth for an observer
 * (3.10-3.15). Equation numbers are the report's. Stated uncertainty:
 * +-0.0003 deg in zenith and azimuth for the years -2000 to 6000.
 */
#include "solar.h"

#include <math.h>
#include <string.h>

/* Days from J2000.0 (JD 2451545.0, 2000-01-01 12:00 TT) and the lengths of
 * the Julian century and millennium in days (SPA eq. 5-8). */
#define J2000_JD 2451545.0
#define JULIAN_CENTURY_DAYS 36525.0

/* Sun's mean angular radius, degrees (SPA A.2: 0.26667). */
#define SUN_RADIUS_DEG 0.26667

double sunlit__degrees_0_360(double degrees)
{
    double reduced = fmod(degrees, 360.0);
    if (reduced < 0.0)
        reduced += 360.0;
    return reduced >= 360.0 ? 0.0 : reduced;
}

double sunlit__degrees_pm180(double degrees)
{
    double reduced = sunlit__degrees_0_360(degrees);
    return reduced > 180.0 ? reduced - 360.0 : reduced;
}

/* Sum over one SPA Table A4.2 series: sum A cos(B + C tau) (eq. 9). */
static double series_sum(const sunlit__spa_series *series, double tau)
{
    double sum = 0.0;
    for (int i = 0; i < series->count; ++i) {
        const sunlit__spa_term *t = &series->terms[i];
        sum += t->a * cos(t->b + t->c * tau);
    }
    return sum;
}

/* The polynomial in tau of the series sums, divided by 1e8 (eq. 10-12). */
static double series_polynomial(const sunlit__spa_series *orders, int count, double tau)
{
    double value = 0.0;
    for (int order = count - 1; order >= 0; --order)
        value = value * tau + series_sum(&orders[order], tau);
    return value / 1e8;
}

static double polynomial3(double a, double b, double c, double d, double x)
{
    /* a x^3 + b x^2 + c x + d */
    return ((a * x + b) * x + c) * x + d;
}

void sunlit__spa_geocentric_at(double jd, double delta_t_s, sunlit__spa_geocentric *out)
{
    /* 3.1: ephemeris time. */
    double jde = jd + delta_t_s / 86400.0;                     /* eq. 5 */
    double jc = (jd - J2000_JD) / JULIAN_CENTURY_DAYS;        /* eq. 6 */
    double jce = (jde - J2000_JD) / JULIAN_CENTURY_DAYS;      /* eq. 7 */
    double jme = jce / 10.0;                                  /* eq. 8 */

    /* 3.2: Earth heliocentric longitude L, latitude B (rad) and radius
     * vector R (au), VSOP87 as truncated in Table A4.2. */
    double l_rad = series_polynomial(sunlit__spa_longitude, SUNLIT__SPA_L_ORDERS, jme);
    double b_rad = series_polynomial(sunlit__spa_latitude, SUNLIT__SPA_B_ORDERS, jme);
    double radius = series_polynomial(sunlit__spa_radius, SUNLIT__SPA_R_ORDERS, jme);
    double l_deg = sunlit__degrees_0_360(l_rad / SUNLIT__DEG);
    double b_deg = b_rad / SUNLIT__DEG;

    /* 3.3: geocentric longitude and latitude (eq. 13-14). */
    double theta = sunlit__degrees_0_360(l_deg + 180.0);
    double beta = -b_deg;

    /* 3.4: nutation. Fundamental arguments in degrees (eq. 15-19; the cubic
     * coefficients are Meeus' 1/189474, -1/300000, 1/56250, 1/327270,
     * 1/450000). */
    double x[5];
    x[0] = polynomial3(1.0 / 189474.0, -0.0019142, 445267.11148, 297.85036, jce);
    x[1] = polynomial3(-1.0 / 300000.0, -0.0001603, 35999.05034, 357.52772, jce);
    x[2] = polynomial3(1.0 / 56250.0, 0.0086972, 477198.867398, 134.96298, jce);
    x[3] = polynomial3(1.0 / 327270.0, -0.0036825, 483202.017538, 93.27191, jce);
    x[4] = polynomial3(1.0 / 450000.0, 0.0020708, -1934.136261, 125.04452, jce);
    double sum_psi = 0.0, sum_eps = 0.0;
    for (int i = 0; i < SUNLIT__SPA_NUTATION_TERMS; ++i) {
        const sunlit__spa_nutation_term *t = &sunlit__spa_nutation[i];
        double argument = 0.0;
        for (int j = 0; j < 5; ++j)
            argument += x[j] * t->multiplier[j];
        argument *= SUNLIT__DEG;
        sum_psi += (t->psi_a + t->psi_b * jce) * sin(argument);  /* eq. 20 */
        sum_eps += (t->eps_c + t->eps_d * jce) * cos(argument);  /* eq. 21 */
    }
    /* 0.0001 arc second to degrees: 1 / (3600 * 10000) (eq. 22-23). */
    double delta_psi = sum_psi / 36000000.0;
    double delta_eps = sum_eps / 36000000.0;

    /* 3.5: true obliquity of the ecliptic; eq. 24 (Laskar 1986, arc
     * seconds, U in units of 10000 years), eq. 25. */
    double u = jme / 10.0;
    double eps0 = 84381.448 +
                  u * (-4680.93 +
                       u * (-1.55 +
                            u * (1999.25 +
                                 u * (-51.38 +
                                      u * (-249.67 +
                                           u * (-39.05 +
                                                u * (7.12 +
                                                     u * (27.87 + u * (5.79 + u * 2.45)))))))));
    double epsilon = eps0 / 3600.0 + delta_eps;

    /* 3.6: aberration, -20.4898" / R (eq. 26); 3.7: apparent longitude
     * (eq. 27). */
    double delta_tau = -20.4898 / (3600.0 * radius);
    double lambda = theta + delta_psi + delta_tau;

    /* 3.8: apparent sidereal time at Greenwich: the IAU 1982 mean
     * sidereal time (eq. 28, degrees) plus the equation of the equinoxes
     * (eq. 29). */
    double nu0 = sunlit__degrees_0_360(280.46061837 + 360.98564736629 * (jd - J2000_JD) +
                                       jc * jc * (0.000387933 - jc / 38710000.0));
    double nu = nu0 + delta_psi * cos(epsilon * SUNLIT__DEG);

    /* 3.9: geocentric right ascension and declination (eq. 30-31). */
    double lambda_rad = lambda * SUNLIT__DEG, eps_rad = epsilon * SUNLIT__DEG;
    double beta_rad = beta * SUNLIT__DEG;
    double alpha = sunlit__degrees_0_360(
        atan2(sin(lambda_rad) * cos(eps_rad) - tan(beta_rad) * sin(eps_rad), cos(lambda_rad)) /
        SUNLIT__DEG);
    double delta = asin(sin(beta_rad) * cos(eps_rad) +
                        cos(beta_rad) * sin(eps_rad) * sin(lambda_rad)) /
                   SUNLIT__DEG;

    /* Appendix A.1: equation of time. M is the Sun's mean longitude
     * (degrees, jme in millennia); E = M - 0.0057183 - alpha +
     * delta_psi cos(epsilon), times 4 minutes per degree, brought
     * into [-20, 20] minutes. */
    double mean_longitude = sunlit__degrees_0_360(
        280.4664567 +
        jme * (360007.6982779 +
               jme * (0.03032028 + jme * (1.0 / 49931.0 + jme * (-1.0 / 15300.0 +
                                                                 jme * (-1.0 / 2000000.0))))));
    double eot_deg = sunlit__degrees_pm180(mean_longitude - 0.0057183 - alpha +
                                           delta_psi * cos(eps_rad));
    double eot_min = 4.0 * eot_deg;

    out->jd = jd;
    out->jde = jde;
    out->radius_au = radius;
    out->nutation_longitude_deg = delta_psi;
    out->obliquity_deg = epsilon;
    out->right_ascension_deg = alpha;
    out->declination_deg = delta;
    out->sidereal_time_deg = sunlit__degrees_0_360(nu);
    out->equation_of_time_min = eot_min;
}

/* ---- parameters ------------------------------------------------------------- */

void sunlit_solar_params_init(sunlit_solar_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->latitude_deg = 0.0;
    params->longitude_deg = 0.0;
    params->elevation_m = 0.0;
    params->pressure_mbar = 1013.25;  /* ISO 2533 standard atmosphere at sea level */
    params->temperature_c = 15.0;     /* ISO 2533 standard atmosphere at sea level */
    params->delta_t_s = 69.0;         /* IERS: TT - UT1 = 69.2 s in 2020-2025 */
    params->delta_ut1_s = 0.0;
    params->atmos_refraction_deg = 0.5667; /* SPA's typical refraction at sunrise */
}

sunlit_status sunlit__solar_params_in(const sunlit_solar_params *given,
                                      sunlit_solar_params *local, const char *function)
{
    sunlit_solar_params_init(local);
    if (given) {
        sunlit_status status = SUNLIT__STRUCT_IN(sunlit_solar_params, local, given, function);
        if (status != SUNLIT_OK)
            return status;
    }
    return sunlit__solar_params_check(local, function);
}

sunlit_status sunlit__solar_params_check(const sunlit_solar_params *p, const char *function)
{
    /* The bounds are SPA's own input checks (spa.h of the reference code
     * and section 3 of the report). */
    if (!(p->latitude_deg >= -90.0 && p->latitude_deg <= 90.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: latitude %g deg is outside [-90, 90]", function,
                            p->latitude_deg);
    if (!(p->longitude_deg >= -180.0 && p->longitude_deg <= 180.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: longitude %g deg is outside [-180, 180]", function,
                            p->longitude_deg);
    if (!(p->elevation_m >= -6500000.0 && p->elevation_m <= 1e8))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: elevation %g m is outside [-6500000, 1e8]", function,
                            p->elevation_m);
    if (!(p->pressure_mbar > 0.0 && p->pressure_mbar <= 5000.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pressure %g mbar is outside (0, 5000]", function,
                            p->pressure_mbar);
    if (!(p->temperature_c > -273.0 && p->temperature_c <= 6000.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: temperature %g C is outside (-273, 6000]", function,
                            p->temperature_c);
    if (!(fabs(p->delta_t_s) <= 8000.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: delta T %g s is outside [-8000, 8000]", function,
                            p->delta_t_s);
    if (!(p->delta_ut1_s > -1.0 && p->delta_ut1_s < 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: delta UT1 %g s is outside (-1, 1)", function, p->delta_ut1_s);
    if (!(fabs(p->atmos_refraction_deg) <= 5.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: atmospheric refraction %g deg is outside [-5, 5]", function,
                            p->atmos_refraction_deg);
    return SUNLIT_OK;
}

/* ---- topocentric position ---------------------------------------------------- */

/* Earth's equatorial radius, m, and polar/equatorial axis ratio b/a
 * (SPA eq. 34-35: 6378140 m and 0.99664719, the IAU 1976 ellipsoid). */
#define EARTH_EQUATORIAL_RADIUS_M 6378140.0
#define EARTH_AXIS_RATIO 0.99664719

static void topocentric(const sunlit_solar_params *p, const sunlit__spa_geocentric *g,
                        sunlit_sun_position *out)
{
    double phi = p->latitude_deg * SUNLIT__DEG;

    /* 3.10: observer local hour angle (eq. 32), west positive. */
    double hour_angle = sunlit__degrees_0_360(g->sidereal_time_deg + p->longitude_deg -
                                              g->right_ascension_deg);

    /* 3.11: topocentric right ascension and declination. xi is the Sun's
     * equatorial horizontal parallax, 8.794" at 1 au (eq. 33); u, x, y place
     * the observer on the ellipsoid (eq. 34-36). At a pole tan(phi) is huge
     * but finite and atan() returns +-pi/2, so nothing becomes NaN. */
    double xi = (8.794 / (3600.0 * g->radius_au)) * SUNLIT__DEG;
    double u = atan(EARTH_AXIS_RATIO * tan(phi));
    double x = cos(u) + p->elevation_m / EARTH_EQUATORIAL_RADIUS_M * cos(phi);
    double y = EARTH_AXIS_RATIO * sin(u) + p->elevation_m / EARTH_EQUATORIAL_RADIUS_M * sin(phi);
    double h_rad = hour_angle * SUNLIT__DEG;
    double delta_rad = g->declination_deg * SUNLIT__DEG;
    double denominator = cos(delta_rad) - x * sin(xi) * cos(h_rad);
    double delta_alpha = atan2(-x * sin(xi) * sin(h_rad), denominator);           /* eq. 37 */
    double delta_prime = atan2((sin(delta_rad) - y * sin(xi)) * cos(delta_alpha),
                               denominator);                                        /* eq. 39 */
    double alpha_prime = g->right_ascension_deg + delta_alpha / SUNLIT__DEG;      /* eq. 38 */
    double h_prime = h_rad - delta_alpha;                                          /* eq. 40 */

    /* 3.12: topocentric elevation without refraction (eq. 41). The argument
     * is clamped because rounding can push it past +-1 at the zenith. */
    double e0 = asin(sunlit__clamp(sin(phi) * sin(delta_prime) +
                                       cos(phi) * cos(delta_prime) * cos(h_prime),
                                   -1.0, 1.0)) /
                SUNLIT__DEG;

    /* Refraction (eq. 42): Saemundsson's formula (Meeus ch. 16) scaled by
     * P/1010 mbar and 283 K/(273 + T), in degrees (the 1.02 is in arc
     * minutes, hence /60); applied only while the sun's upper limb is above
     * -(radius + refraction) (SPA 3.12.2). */
    double refraction = 0.0;
    if (e0 >= -(SUN_RADIUS_DEG + p->atmos_refraction_deg))
        refraction = (p->pressure_mbar / 1010.0) * (283.0 / (273.0 + p->temperature_c)) * 1.02 /
                     (60.0 * tan((e0 + 10.3 / (e0 + 5.11)) * SUNLIT__DEG));
    double elevation = e0 + refraction;                                            /* eq. 43 */

    /* 3.13-3.14: zenith (eq. 44) and azimuth. Gamma is the astronomers'
     * azimuth, westward from south (eq. 45); + 180 gives the navigators'
     * azimuth, eastward from north (eq. 46). With the sun at the zenith
     * both atan2 arguments vanish and atan2(0, 0) = 0 gives 180: defined,
     * not NaN. */
    double gamma = atan2(sin(h_prime),
                         cos(h_prime) * sin(phi) - tan(delta_prime) * cos(phi)) / SUNLIT__DEG;
    double azimuth = sunlit__degrees_0_360(gamma + 180.0);

    out->zenith_deg = 90.0 - elevation;
    out->azimuth_deg = azimuth;
    out->elevation_deg = elevation;
    out->elevation_unrefracted_deg = e0;
    out->refraction_deg = refraction;
    out->right_ascension_deg = sunlit__degrees_0_360(alpha_prime);
    out->declination_deg = delta_prime / SUNLIT__DEG;
    out->hour_angle_deg = sunlit__degrees_pm180(h_prime / SUNLIT__DEG);
    out->geocentric_right_ascension_deg = g->right_ascension_deg;
    out->geocentric_declination_deg = g->declination_deg;
    out->equation_of_time_min = g->equation_of_time_min;
    out->earth_sun_distance_au = g->radius_au;
    out->julian_day = g->jd;
}

/* The topocentric position at a Julian day of the clock (UTC), for checked
 * parameters: SPA eq. 4 adds Delta UT1 to the clock to get UT1. */
static void position_at(const sunlit_solar_params *params, double jd, sunlit_sun_position *out)
{
    sunlit__spa_geocentric g;
    sunlit__spa_geocentric_at(jd + params->delta_ut1_s / 86400.0, params->delta_t_s, &g);
    topocentric(params, &g, out);
}

/* Julian days of -2000-01-01 00:00 and 6000-12-31 24:00 UT (Julian calendar
 * before 1582; computed with SPA eq. 4): SPA's supported span. */
#define SPA_JD_FIRST 990557.5
#define SPA_JD_LAST 3912880.5

sunlit_status sunlit_sun_position_at_julian_day(const sunlit_solar_params *params, double jd,
                                                sunlit_sun_position *out)
{
    const char *f = "sunlit_sun_position_at_julian_day";
    sunlit_solar_params p;
    sunlit_status status = sunlit__solar_params_in(params, &p, f);
    if (status == SUNLIT_OK)
        status = SUNLIT__STRUCT_CHECK(sunlit_sun_position, out, f);
    if (status != SUNLIT_OK)
        return status;
    if (!(jd >= SPA_JD_FIRST && jd <= SPA_JD_LAST))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_sun_position_at_julian_day: JD %.6f is outside %.1f..%.1f "
                            "(the years -2000..6000 of NREL SPA)",
                            jd, SPA_JD_FIRST, SPA_JD_LAST);
    sunlit_sun_position r;
    sunlit_sun_position_init(&r);
    position_at(&p, jd, &r);
    return SUNLIT__STRUCT_OUT(sunlit_sun_position, out, &r, f);
}

sunlit_status sunlit_sun_position_compute(const sunlit_solar_params *params,
                                          const sunlit_datetime *time,
                                          sunlit_sun_position *out)
{
    const char *f = "sunlit_sun_position_compute";
    sunlit_solar_params p;
    sunlit_datetime t;
    sunlit_status status = sunlit__solar_params_in(params, &p, f);
    if (status == SUNLIT_OK)
        status = sunlit__datetime_in(time, &t, f);
    if (status == SUNLIT_OK)
        status = SUNLIT__STRUCT_CHECK(sunlit_sun_position, out, f);
    if (status != SUNLIT_OK)
        return status;
    sunlit_sun_position r;
    sunlit_sun_position_init(&r);
    position_at(&p, sunlit__julian_day(&t), &r);
    return SUNLIT__STRUCT_OUT(sunlit_sun_position, out, &r, f);
}

double sunlit_sun_incidence_deg(const sunlit_sun_position *position, double slope_deg,
                                double surface_azimuth_deg)
{
    if (!position)
        return 0.0;
    /* SPA eq. 47: cos I = cos(zenith) cos(omega) + sin(omega) sin(zenith)
     * cos(Gamma - gamma), Gamma and gamma both measured from south; their
     * difference equals the difference of the north-based azimuths. */
    double zenith = position->zenith_deg * SUNLIT__DEG;
    double slope = slope_deg * SUNLIT__DEG;
    double relative = (position->azimuth_deg - surface_azimuth_deg) * SUNLIT__DEG;
    double c = cos(zenith) * cos(slope) + sin(slope) * sin(zenith) * cos(relative);
    return acos(sunlit__clamp(c, -1.0, 1.0)) / SUNLIT__DEG;
}

void sunlit_sun_position_init(sunlit_sun_position *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
