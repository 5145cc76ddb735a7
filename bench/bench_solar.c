/*
 * bench_solar.c — speed of the solar module, and a comparison of its NREL SPA
 * with an independent, simpler algorithm over 1900-2100.
 *
 * The simpler algorithm is the low-accuracy solar theory of Meeus,
 * "Astronomical Algorithms" (2nd ed., 1998), ch. 25 (the formulas of NOAA's
 * solar calculator): mean longitude and anomaly, the equation of centre,
 * one nutation/aberration term, and the IAU 1982 sidereal time of ch. 12.
 * Meeus quotes ~0.01 deg for it. It lives only here, as a check: agreement
 * at that level over the sweep is evidence that SPA's tables and steps are
 * right (a wrong term of SPA would show as a larger, structured difference),
 * not a proof of SPA's own 0.0003 deg.
 */
#include "sunlit.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static double seconds_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static double wrap360(double x)
{
    x = fmod(x, 360.0);
    return x < 0 ? x + 360.0 : x;
}

/* Meeus ch. 25 (low accuracy) + ch. 12: the sun's unrefracted topocentric
 * elevation and azimuth (north towards east), degrees. jd is UT; TT = UT +
 * delta_t_s. Parallax: the elevation is lowered by 8.794" cos(e) / R. */
static void meeus_low_accuracy(double jd, double delta_t_s, double latitude_deg,
                               double longitude_deg, double *elevation_deg,
                               double *azimuth_deg)
{
    double t = (jd + delta_t_s / 86400.0 - 2451545.0) / 36525.0; /* TT centuries */
    double l0 = wrap360(280.46646 + t * (36000.76983 + t * 0.0003032));        /* eq. 25.2 */
    double m = 357.52911 + t * (35999.05029 - t * 0.0001537);                  /* eq. 25.3 */
    double e = 0.016708634 - t * (0.000042037 + t * 0.0000001267);             /* eq. 25.4 */
    double c = sin(m * DEG) * (1.914602 - t * (0.004817 + t * 0.000014)) +
               sin(2 * m * DEG) * (0.019993 - t * 0.000101) + sin(3 * m * DEG) * 0.000289;
    double true_longitude = l0 + c;
    double true_anomaly = m + c;
    double radius = 1.000001018 * (1 - e * e) / (1 + e * cos(true_anomaly * DEG)); /* 25.5 */
    double omega = 125.04 - 1934.136 * t;
    double lambda = true_longitude - 0.00569 - 0.00478 * sin(omega * DEG);     /* apparent */
    double eps0 = 23.0 + (26.0 + (21.448 - t * (46.8150 + t * (0.00059 - t * 0.001813))) / 60.0) /
                             60.0;                                             /* eq. 22.2 */
    double eps = eps0 + 0.00256 * cos(omega * DEG);                            /* eq. 25.8 */
    double alpha = atan2(cos(eps * DEG) * sin(lambda * DEG), cos(lambda * DEG)) / DEG;
    double delta = asin(sin(eps * DEG) * sin(lambda * DEG)) / DEG;
    double tu = (jd - 2451545.0) / 36525.0;
    double theta0 = wrap360(280.46061837 + 360.98564736629 * (jd - 2451545.0) +
                            tu * tu * (0.000387933 - tu / 38710000.0));       /* eq. 12.4 */
    double h = (theta0 + longitude_deg - alpha) * DEG;
    double phi = latitude_deg * DEG, d = delta * DEG;
    double el = asin(sin(phi) * sin(d) + cos(phi) * cos(d) * cos(h));
    el -= (8.794 / 3600.0) * DEG * cos(el) / radius;
    double az = atan2(sin(h), cos(h) * sin(phi) - tan(d) * cos(phi)) / DEG + 180.0;
    *elevation_deg = el / DEG;
    *azimuth_deg = wrap360(az);
}

/* Angle between two sky directions given as elevation/azimuth, degrees. */
static double separation_deg(double e1, double a1, double e2, double a2)
{
    double v1[3], v2[3];
    sunlit_elevation_azimuth_to_direction(e1, a1, v1);
    sunlit_elevation_azimuth_to_direction(e2, a2, v2);
    double dot = v1[0] * v2[0] + v1[1] * v2[1] + v1[2] * v2[2];
    double cross[3] = {v1[1] * v2[2] - v1[2] * v2[1], v1[2] * v2[0] - v1[0] * v2[2],
                       v1[0] * v2[1] - v1[1] * v2[0]};
    double sine = sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]);
    return atan2(sine, dot) / DEG;
}

/* A small deterministic generator (SplitMix64) for the sweep. */
static uint64_t rng_state = 0x5eed5eedULL;
static double uniform(void)
{
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

int main(void)
{
    sunlit_solar_params params;
    sunlit_solar_params_init(&params);
    sunlit_datetime start = {sizeof(sunlit_datetime), 1900, 1, 1, 0, 0, 0.0, 0.0}, end = {sizeof(sunlit_datetime), 2100, 12, 31, 0, 0, 0.0, 0.0};
    double jd_start = 0.0, jd_end = 0.0;
    if (sunlit_datetime_to_julian_day(&start, &jd_start) != SUNLIT_OK ||
        sunlit_datetime_to_julian_day(&end, &jd_end) != SUNLIT_OK) {
        fprintf(stderr, "bench_solar: %s\n", sunlit_last_error());
        return 1;
    }

    /* ---- speed ---- */
    const int runs = 200000;
    double sink = 0.0;
    double t0 = seconds_now();
    for (int i = 0; i < runs; ++i) {
        sunlit_sun_position s;
        sunlit_sun_position_init(&s);
        params.latitude_deg = -89.0 + 178.0 * (i % 1000) / 999.0;
        if (sunlit_sun_position_at_julian_day(&params, jd_start + i * 0.3671, &s) == SUNLIT_OK)
            sink += s.zenith_deg;
    }
    double t1 = seconds_now();
    const int day_runs = 20000;
    for (int i = 0; i < day_runs; ++i) {
        sunlit_sun_day d;
        sunlit_sun_day_init(&d);
        sunlit_datetime date = {sizeof(sunlit_datetime), 1950 + i % 100, 1 + i % 12, 1 + i % 28, 0, 0, 0.0, 0.0};
        if (sunlit_sun_day_compute(&params, &date, &d) == SUNLIT_OK)
            sink += d.transit_hours;
    }
    double t2 = seconds_now();
    printf("solar position (NREL SPA): %.0f positions/s (%.2f us each, 1 thread)\n",
           runs / (t1 - t0), 1e6 * (t1 - t0) / runs);
    printf("sunrise/transit/sunset:    %.0f days/s (%.2f us each)\n", day_runs / (t2 - t1),
           1e6 * (t2 - t1) / day_runs);

    /* ---- SPA versus the low-accuracy theory, daytime sky ---- */
    const int samples = 200000;
    double max_all = 0.0, sum2 = 0.0;
    double max_band[3] = {0, 0, 0}; /* 1900-1950, 1950-2050, 2050-2100 */
    double worst_jd = 0.0, worst_lat = 0.0, worst_lon = 0.0;
    int counted = 0;
    for (int i = 0; i < samples; ++i) {
        double jd = jd_start + uniform() * (jd_end - jd_start);
        double lat = -90.0 + 180.0 * uniform();
        double lon = -180.0 + 360.0 * uniform();
        if (i % 50 == 0)
            lat = (i / 50) % 2 ? 90.0 : -90.0; /* the poles too */
        params.latitude_deg = lat;
        params.longitude_deg = lon;
        sunlit_sun_position s;
        sunlit_sun_position_init(&s);
        if (sunlit_sun_position_at_julian_day(&params, jd, &s) != SUNLIT_OK) {
            fprintf(stderr, "bench_solar: %s\n", sunlit_last_error());
            return 1;
        }
        double e_simple, a_simple;
        meeus_low_accuracy(jd, params.delta_t_s, lat, lon, &e_simple, &a_simple);
        double gap = separation_deg(s.elevation_unrefracted_deg, s.azimuth_deg, e_simple, a_simple);
        sum2 += gap * gap;
        ++counted;
        if (gap > max_all) {
            max_all = gap;
            worst_jd = jd;
            worst_lat = lat;
            worst_lon = lon;
        }
        double year = 2000.0 + (jd - 2451545.0) / 365.25;
        int band = year < 1950 ? 0 : year < 2050 ? 1 : 2;
        if (gap > max_band[band])
            max_band[band] = gap;
    }
    sunlit_datetime worst;
    sunlit_datetime_init(&worst);
    char worst_text[48] = "?";
    if (sunlit_datetime_from_julian_day(worst_jd, 0.0, &worst) == SUNLIT_OK)
        sunlit_datetime_format(&worst, 0, worst_text, sizeof worst_text);
    printf("SPA vs Meeus ch. 25 low-accuracy theory, %d random instants 1900-2100, all\n"
           "latitudes (poles included), unrefracted topocentric direction:\n", counted);
    printf("  angular difference: rms %.5f deg, max %.5f deg (at %s, lat %.2f, lon %.2f)\n",
           sqrt(sum2 / counted), max_all, worst_text, worst_lat, worst_lon);
    printf("  max by period: 1900-1950 %.5f, 1950-2050 %.5f, 2050-2100 %.5f deg\n",
           max_band[0], max_band[1], max_band[2]);

    /* ---- sensitivity to Delta T, the input users most often get wrong ---- */
    params.latitude_deg = 39.742476;
    params.longitude_deg = -105.1786;
    double max_dt = 0.0;
    for (int i = 0; i < 2000; ++i) {
        double jd = jd_start + uniform() * (jd_end - jd_start);
        sunlit_sun_position a, b;
        sunlit_sun_position_init(&a);
        sunlit_sun_position_init(&b);
        params.delta_t_s = 69.0;
        sunlit_sun_position_at_julian_day(&params, jd, &a);
        params.delta_t_s = 70.0;
        sunlit_sun_position_at_julian_day(&params, jd, &b);
        double gap = separation_deg(a.elevation_unrefracted_deg, a.azimuth_deg,
                                    b.elevation_unrefracted_deg, b.azimuth_deg);
        if (gap > max_dt)
            max_dt = gap;
    }
    double max_ut = 0.0;
    params.delta_t_s = 69.0;
    for (int i = 0; i < 2000; ++i) {
        double jd = jd_start + uniform() * (jd_end - jd_start);
        sunlit_sun_position a, b;
        sunlit_sun_position_init(&a);
        sunlit_sun_position_init(&b);
        sunlit_sun_position_at_julian_day(&params, jd, &a);
        sunlit_sun_position_at_julian_day(&params, jd + 1.0 / 86400.0, &b);
        double gap = separation_deg(a.elevation_unrefracted_deg, a.azimuth_deg,
                                    b.elevation_unrefracted_deg, b.azimuth_deg);
        if (gap > max_ut)
            max_ut = gap;
    }
    printf("an error of 1 s in Delta T moves the sun by up to %.6f deg; 1 s in the clock\n"
           "(UT) by up to %.5f deg (Golden, CO)\n", max_dt, max_ut);
    if (sink == 42.0)
        printf("\n");
    return 0;
}
