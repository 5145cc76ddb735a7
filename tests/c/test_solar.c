/*
 * test_solar.c — the solar module: NREL SPA against the report's worked
 * example (Reda & Andreas 2004, NREL/TP-560-34302, table A5.1 and the
 * rise/transit/set it lists), independent invariants of the sun's apparent
 * motion, a long sweep for finiteness and ranges, calendars, the ISO 8601
 * parser and the table of places.
 */
#include "check.h"

#include <math.h>
#include <string.h>

static sunlit_solar_params report_site(void)
{
    /* The report's example: NREL's SRRL, Golden, Colorado. */
    sunlit_solar_params p;
    sunlit_solar_params_init(&p);
    p.latitude_deg = 39.742476;
    p.longitude_deg = -105.1786;
    p.elevation_m = 1830.14;
    p.pressure_mbar = 820.0;
    p.temperature_c = 11.0;
    p.delta_t_s = 67.0;
    p.delta_ut1_s = 0.0;
    p.atmos_refraction_deg = 0.5667;
    return p;
}

static const sunlit_datetime report_time = {sizeof(sunlit_datetime), 2003, 10, 17, 12, 30, 30.0, -7.0};

static void test_published_case(void)
{
    sunlit_solar_params p = report_site();
    sunlit_sun_position s;
    sunlit_sun_position_init(&s);
    CHECK_OK(sunlit_sun_position_compute(&p, &report_time, &s));
    /* The report's results (its table A5.1), to the digits it prints. */
    CHECK_NEAR(s.julian_day, 2452930.312847, 1e-6);
    CHECK_NEAR(s.earth_sun_distance_au, 0.9965422974, 1e-10);
    CHECK_NEAR(s.geocentric_right_ascension_deg, 202.22741, 1e-5);
    CHECK_NEAR(s.geocentric_declination_deg, -9.31434, 1e-5);
    CHECK_NEAR(s.right_ascension_deg, 202.22704, 1e-5);
    CHECK_NEAR(s.declination_deg, -9.316179, 1e-6);
    CHECK_NEAR(s.elevation_unrefracted_deg, 39.872046, 1e-6);
    CHECK_NEAR(s.zenith_deg, 50.11162, 1e-5);
    CHECK_NEAR(s.azimuth_deg, 194.34024, 1e-5);
    CHECK_NEAR(s.elevation_deg, 90.0 - 50.11162, 1e-5);
    CHECK_NEAR(s.equation_of_time_min, 14.641503, 1e-4);
    /* Incidence on a 30 deg slope with SPA's azimuth rotation -10 deg (from
     * south, east negative), i.e. facing 170 deg from north: 25.18700. */
    CHECK_NEAR(sunlit_sun_incidence_deg(&s, 30.0, 170.0), 25.18700, 1e-5);
    /* A horizontal plane sees the sun at its zenith angle. */
    CHECK_NEAR(sunlit_sun_incidence_deg(&s, 0.0, 123.0), s.zenith_deg, 1e-9);

    /* Rise and transit as the report lists them, 06:12:43 and 11:46:04
     * local: printed with the seconds cut, so each true value lies in
     * [t, t + 1 s). */
    sunlit_sun_day d;
    sunlit_sun_day_init(&d);
    CHECK_OK(sunlit_sun_day_compute(&p, &report_time, &d));
    CHECK(d.kind == SUNLIT_SUN_DAY_NORMAL);
    const double second_h = 1.0 / 3600.0;
    CHECK_NEAR(d.sunrise_hours, 6 + 12 / 60.0 + 43.5 * second_h, 0.5 * second_h + 1e-9);
    CHECK_NEAR(d.transit_hours, 11 + 46 / 60.0 + 4.5 * second_h, 0.5 * second_h + 1e-9);
    /* The report's sunset, 17:20 local = 00:20 UT of the 17th, lies in the
     * UT date SPA works in but on the previous LOCAL date: SPA keeps events
     * within the UT date. This library returns the events
     * of the local date asked for, so the report's sunset is our sunset of
     * 2003-10-16, and the 17th's is ~1.5 min earlier (October days shorten
     * by ~2.5 min a day at 40 N). */
    sunlit_sun_day before;
    sunlit_sun_day_init(&before);
    sunlit_datetime previous = report_time;
    previous.day = 16;
    CHECK_OK(sunlit_sun_day_compute(&p, &previous, &before));
    CHECK_NEAR(before.sunset_hours, 17 + 20 / 60.0 + 19.5 * second_h, 0.5 * second_h + 1e-9);
    CHECK_NEAR((before.sunset_hours - d.sunset_hours) * 60.0, 1.45, 0.2);

    /* The same instant given through its Julian day and through UTC. */
    sunlit_sun_position t;
    sunlit_sun_position_init(&t);
    CHECK_OK(sunlit_sun_position_at_julian_day(&p, s.julian_day, &t));
    CHECK_NEAR(t.zenith_deg, s.zenith_deg, 1e-9);
    sunlit_datetime utc = {sizeof(sunlit_datetime), 2003, 10, 17, 19, 30, 30.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &utc, &t));
    CHECK_NEAR(t.azimuth_deg, s.azimuth_deg, 1e-9);
}

/* Position at `hours` local time on a date. */
static sunlit_sun_position position_at(const sunlit_solar_params *p, const sunlit_datetime *date,
                                       double hours)
{
    sunlit_datetime midnight = *date;
    midnight.hour = midnight.minute = 0;
    midnight.second = 0.0;
    double jd = 0.0;
    sunlit_sun_position s;
    sunlit_sun_position_init(&s);
    memset(&s, 0, sizeof s);

    s.size = sizeof s;
    CHECK_OK(sunlit_datetime_to_julian_day(&midnight, &jd));
    CHECK_OK(sunlit_sun_position_at_julian_day(p, jd + hours / 24.0, &s));
    return s;
}

static void test_day_invariants(void)
{
    /* Across latitudes, seasons and years: at transit the hour angle is 0
     * and the unrefracted zenith is |latitude - declination| (the meridian
     * geometry); at rise and set the centre is at h0' = -(0.26667 + 0.5667)
     * deg (SPA A.2, geocentric; parallax adds < 0.003 deg); the transit's
     * UT is 12 h - longitude/15 - EoT/60 (apparent solar time is noon). */
    const double latitudes[] = {-65.0, -45.0, -23.0, -5.0, 0.0, 12.0, 39.7, 52.0, 64.0};
    const sunlit_datetime dates[] = {
        {sizeof(sunlit_datetime), 1903, 1, 15, 0, 0, 0.0, 0.0},  {sizeof(sunlit_datetime), 1955, 3, 20, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 1988, 6, 21, 0, 0, 0.0, 0.0},  {sizeof(sunlit_datetime), 2003, 10, 17, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 2024, 2, 29, 0, 0, 0.0, 0.0},  {sizeof(sunlit_datetime), 2050, 9, 23, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 2099, 12, 22, 0, 0, 0.0, 0.0},
    };
    const double longitudes[] = {-150.0, -75.0, 0.0, 30.0, 120.0, 179.0};
    int tested = 0;
    for (size_t i = 0; i < sizeof latitudes / sizeof *latitudes; ++i)
        for (size_t j = 0; j < sizeof dates / sizeof *dates; ++j) {
            sunlit_solar_params p;
            sunlit_solar_params_init(&p);
            p.latitude_deg = latitudes[i];
            p.longitude_deg = longitudes[(i + j) % 6];
            sunlit_datetime date = dates[j];
            /* a local clock near the longitude's solar time */
            date.utc_offset_hours = round(p.longitude_deg / 15.0);
            sunlit_sun_day d;
            sunlit_sun_day_init(&d);
            CHECK_OK(sunlit_sun_day_compute(&p, &date, &d));
            sunlit_sun_position at = position_at(&p, &date, d.transit_hours);
            CHECK_NEAR(at.hour_angle_deg, 0.0, 0.01);
            CHECK_NEAR(90.0 - at.elevation_unrefracted_deg,
                       fabs(p.latitude_deg - at.declination_deg), 1e-4);
            CHECK_NEAR(d.transit_elevation_deg, at.elevation_unrefracted_deg, 0.01);
            double transit_ut = d.transit_hours - date.utc_offset_hours;
            double expected_ut = 12.0 - p.longitude_deg / 15.0 - at.equation_of_time_min / 60.0;
            double gap = fmod(transit_ut - expected_ut + 36.0, 24.0) - 12.0;
            CHECK_NEAR(gap * 60.0, 0.0, 0.1);
            if (d.kind != SUNLIT_SUN_DAY_NORMAL)
                continue;
            ++tested;
            sunlit_sun_position rise = position_at(&p, &date, d.sunrise_hours);
            sunlit_sun_position set = position_at(&p, &date, d.sunset_hours);
            CHECK_NEAR(rise.elevation_unrefracted_deg, -0.83337, 0.02);
            CHECK_NEAR(set.elevation_unrefracted_deg, -0.83337, 0.02);
            CHECK(rise.azimuth_deg < 180.0); /* rises in the east */
            CHECK(set.azimuth_deg > 180.0);  /* sets in the west */
            if (fabs(p.latitude_deg) <= 52.0) {
                /* Rise and set are symmetric about transit up to the change of
                 * declination over the day (< 1 min below 52 deg). */
                double middle = 0.5 * (d.sunrise_hours + d.sunset_hours);
                if (d.sunset_hours < d.sunrise_hours)
                    middle = fmod(middle + 12.0, 24.0);
                CHECK_NEAR(middle * 60.0, d.transit_hours * 60.0, 1.0);
            }
        }
    CHECK(tested >= 55);

    /* Equator at the March equinox: a day of 12 h plus the refraction and
     * semi-diameter margin, 2 x 0.8334 deg / (15 deg/h) = 6.7 min. */
    sunlit_solar_params p;
    sunlit_solar_params_init(&p);
    sunlit_datetime equinox = {sizeof(sunlit_datetime), 2024, 3, 20, 0, 0, 0.0, 0.0};
    sunlit_sun_day d;
    sunlit_sun_day_init(&d);
    CHECK_OK(sunlit_sun_day_compute(&p, &equinox, &d));
    CHECK_NEAR((d.sunset_hours - d.sunrise_hours) * 60.0, 720.0 + 6.7, 0.3);
}

static void test_almanac_events(void)
{
    /* Published instants of the 2024 equinox, solstices and apsides (USNO
     * Data Services / the Astronomical Almanac, to the minute): the
     * declination crosses 0 (moving 0.0003 deg a minute), reaches +-epsilon,
     * and R is extreme. */
    sunlit_solar_params p;
    sunlit_solar_params_init(&p);
    sunlit_sun_position s;
    sunlit_sun_position_init(&s);
    sunlit_datetime march = {sizeof(sunlit_datetime), 2024, 3, 20, 3, 6, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &march, &s));
    CHECK_NEAR(s.geocentric_declination_deg, 0.0, 0.0006);
    sunlit_datetime june = {sizeof(sunlit_datetime), 2024, 6, 20, 20, 51, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &june, &s));
    CHECK_NEAR(s.geocentric_declination_deg, 23.4385, 0.003);
    sunlit_datetime december = {sizeof(sunlit_datetime), 2024, 12, 21, 9, 20, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &december, &s));
    CHECK_NEAR(s.geocentric_declination_deg, -23.4385, 0.003);
    sunlit_datetime perihelion = {sizeof(sunlit_datetime), 2024, 1, 3, 0, 39, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &perihelion, &s));
    CHECK_NEAR(s.earth_sun_distance_au, 0.983307, 2e-5);
    sunlit_datetime aphelion = {sizeof(sunlit_datetime), 2024, 7, 5, 5, 6, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &aphelion, &s));
    CHECK_NEAR(s.earth_sun_distance_au, 1.016725, 2e-5);
    /* The March equinox of 2000 (2000-03-20 07:35 UT). */
    sunlit_datetime march2000 = {sizeof(sunlit_datetime), 2000, 3, 20, 7, 35, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(&p, &march2000, &s));
    CHECK_NEAR(s.geocentric_declination_deg, 0.0, 0.0006);
}

static void test_meeus_example(void)
{
    /* Meeus, Astronomical Algorithms (2nd ed.), example 25.b: the sun on
     * 1992-10-13 0h TD from the complete VSOP87 with the FK5 correction:
     * alpha = 13h13m30.749s, delta = -7 deg 47' 01.74", R = 0.99760775 au.
     * SPA's truncated series should agree within its +-0.0003 deg. */
    sunlit_solar_params p;
    sunlit_solar_params_init(&p);
    p.delta_t_s = 0.0; /* the instant is given in dynamical time */
    sunlit_sun_position s;
    sunlit_sun_position_init(&s);
    CHECK_OK(sunlit_sun_position_at_julian_day(&p, 2448908.5, &s));
    CHECK_NEAR(s.geocentric_right_ascension_deg,
               15.0 * (13.0 + 13.0 / 60.0 + 30.749 / 3600.0), 3e-4);
    CHECK_NEAR(s.geocentric_declination_deg, -(7.0 + 47.0 / 60.0 + 1.74 / 3600.0), 3e-4);
    CHECK_NEAR(s.earth_sun_distance_au, 0.99760775, 1e-8);
}

static void test_sweep(void)
{
    /* 1900-2100, all latitudes with the poles, longitudes with the date
     * line, hours through the day: every value finite and in range. */
    int bad = 0, count = 0;
    double max_eot = 0.0, max_declination = 0.0;
    for (int lat = -90; lat <= 90; lat += 15)
        for (int lon = -180; lon <= 180; lon += 45) {
            sunlit_solar_params p;
            sunlit_solar_params_init(&p);
            p.latitude_deg = lat;
            p.longitude_deg = lon;
            p.elevation_m = (lat + 90) * 20.0;
            double jd0 = 0.0;
            sunlit_datetime start = {sizeof(sunlit_datetime), 1900, 1, 1, 0, 0, 0.0, 0.0};
            CHECK_OK(sunlit_datetime_to_julian_day(&start, &jd0));
            /* 73049 days to 2100-01-01, in steps of 211.37 days plus a
             * drifting hour. */
            for (double jd = jd0; jd < jd0 + 73413.0; jd += 211.37 + 0.0421 * lon) {
                sunlit_sun_position s;
                sunlit_sun_position_init(&s);
                if (sunlit_sun_position_at_julian_day(&p, jd, &s) != SUNLIT_OK) {
                    ++bad;
                    continue;
                }
                ++count;
                int ok = isfinite(s.zenith_deg) && s.zenith_deg >= 0.0 && s.zenith_deg <= 180.0 &&
                         isfinite(s.azimuth_deg) && s.azimuth_deg >= 0.0 &&
                         s.azimuth_deg < 360.0 && fabs(s.declination_deg) <= 23.46 &&
                         fabs(s.elevation_deg + s.zenith_deg - 90.0) < 1e-9 &&
                         isfinite(s.hour_angle_deg) && fabs(s.equation_of_time_min) < 17.0 &&
                         s.earth_sun_distance_au > 0.983 && s.earth_sun_distance_au < 1.017;
                if (!ok) {
                    ++bad;
                    fprintf(stderr, "sweep: lat %d lon %d jd %.4f zenith %g azimuth %g\n", lat,
                            lon, jd, s.zenith_deg, s.azimuth_deg);
                }
                if (fabs(s.equation_of_time_min) > max_eot)
                    max_eot = fabs(s.equation_of_time_min);
                if (fabs(s.geocentric_declination_deg) > max_declination)
                    max_declination = fabs(s.geocentric_declination_deg);
                sunlit_datetime date;
                sunlit_datetime_init(&date);
                CHECK_OK(sunlit_datetime_from_julian_day(jd, 0.0, &date));
                sunlit_sun_day d;
                sunlit_sun_day_init(&d);
                if (sunlit_sun_day_compute(&p, &date, &d) != SUNLIT_OK) {
                    ++bad;
                    continue;
                }
                int normal = d.kind == SUNLIT_SUN_DAY_NORMAL;
                int day_ok = isfinite(d.transit_hours) && d.transit_hours >= 0.0 &&
                             d.transit_hours < 24.0 && isfinite(d.transit_elevation_deg) &&
                             (normal ? d.sunrise_hours >= 0.0 && d.sunrise_hours < 24.0 &&
                                           d.sunset_hours >= 0.0 && d.sunset_hours < 24.0
                                     : d.sunrise_hours == -1.0 && d.sunset_hours == -1.0);
                if (!day_ok) {
                    ++bad;
                    fprintf(stderr, "sweep day: lat %d lon %d %04d-%02d-%02d kind %d\n", lat,
                            lon, date.year, date.month, date.day, d.kind);
                }
            }
        }
    CHECK(count > 30000);
    CHECK(bad == 0);
    /* The equation of time peaks at +16.4 min (early November) and the
     * declination at the obliquity, 23.44 deg. */
    CHECK_NEAR(max_eot, 16.4, 0.25);
    CHECK_NEAR(max_declination, 23.44, 0.02);
}

static void test_date_line_and_poles(void)
{
    sunlit_solar_params east, west;
    sunlit_solar_params_init(&east);
    east.latitude_deg = -17.7;
    east.longitude_deg = 180.0;
    west = east;
    west.longitude_deg = -180.0;
    sunlit_datetime t = {sizeof(sunlit_datetime), 2010, 7, 1, 22, 15, 0.0, 12.0};
    sunlit_sun_position a, b;
    sunlit_sun_position_init(&a);
    sunlit_sun_position_init(&b);
    CHECK_OK(sunlit_sun_position_compute(&east, &t, &a));
    CHECK_OK(sunlit_sun_position_compute(&west, &t, &b));
    CHECK_NEAR(a.zenith_deg, b.zenith_deg, 1e-9);
    CHECK_NEAR(a.azimuth_deg, b.azimuth_deg, 1e-9);

    /* At a pole the elevation is the declination (+ refraction), the same
     * at every longitude, and the day is polar half the year. */
    for (int sign = -1; sign <= 1; sign += 2) {
        sunlit_solar_params pole;
        sunlit_solar_params_init(&pole);
        pole.latitude_deg = 90.0 * sign;
        sunlit_datetime june = {sizeof(sunlit_datetime), 2021, 6, 21, 12, 0, 0.0, 0.0};
        sunlit_datetime december = {sizeof(sunlit_datetime), 2021, 12, 21, 12, 0, 0.0, 0.0};
        sunlit_sun_position s;
        sunlit_sun_position_init(&s);
        CHECK_OK(sunlit_sun_position_compute(&pole, &june, &s));
        CHECK(isfinite(s.azimuth_deg) && s.azimuth_deg >= 0.0 && s.azimuth_deg < 360.0);
        CHECK_NEAR(s.elevation_unrefracted_deg, sign * s.declination_deg, 1e-6);
        pole.longitude_deg = 123.0;
        sunlit_sun_position s2;
        sunlit_sun_position_init(&s2);
        CHECK_OK(sunlit_sun_position_compute(&pole, &june, &s2));
        CHECK_NEAR(s2.elevation_deg, s.elevation_deg, 1e-4);
        sunlit_sun_day d;
        sunlit_sun_day_init(&d);
        CHECK_OK(sunlit_sun_day_compute(&pole, &june, &d));
        CHECK(d.kind == (sign > 0 ? SUNLIT_SUN_DAY_POLAR_DAY : SUNLIT_SUN_DAY_POLAR_NIGHT));
        CHECK_OK(sunlit_sun_day_compute(&pole, &december, &d));
        CHECK(d.kind == (sign > 0 ? SUNLIT_SUN_DAY_POLAR_NIGHT : SUNLIT_SUN_DAY_POLAR_DAY));
        CHECK(d.sunrise_hours == -1.0 && d.sunset_hours == -1.0);
        CHECK(d.transit_hours >= 0.0 && d.transit_hours < 24.0);
    }

    /* Longyearbyen (78.22 N): midnight sun in June, polar night in
     * December, an ordinary day at the March equinox. */
    sunlit_location place;
    sunlit_location_init(&place);
    CHECK_OK(sunlit_location_find("Longyearbyen", &place));
    sunlit_solar_params p;
    sunlit_solar_params_init(&p);
    p.latitude_deg = place.latitude_deg;
    p.longitude_deg = place.longitude_deg;
    p.elevation_m = place.elevation_m;
    sunlit_sun_day d;
    sunlit_sun_day_init(&d);
    sunlit_datetime june = {sizeof(sunlit_datetime), 2024, 6, 21, 0, 0, 0.0, place.utc_offset_hours};
    CHECK_OK(sunlit_sun_day_compute(&p, &june, &d));
    CHECK(d.kind == SUNLIT_SUN_DAY_POLAR_DAY);
    CHECK_STATUS(sunlit_sun_day_compute(&p, &june, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_datetime december = {sizeof(sunlit_datetime), 2024, 12, 21, 0, 0, 0.0, place.utc_offset_hours};
    CHECK_OK(sunlit_sun_day_compute(&p, &december, &d));
    CHECK(d.kind == SUNLIT_SUN_DAY_POLAR_NIGHT);
    CHECK(d.transit_elevation_deg < -10.0);
    sunlit_datetime march = {sizeof(sunlit_datetime), 2024, 3, 20, 0, 0, 0.0, place.utc_offset_hours};
    CHECK_OK(sunlit_sun_day_compute(&p, &march, &d));
    CHECK(d.kind == SUNLIT_SUN_DAY_NORMAL);
    CHECK(!strcmp(sunlit_sun_day_kind_name(SUNLIT_SUN_DAY_POLAR_DAY), "polar_day"));

    /* The sun at the zenith: put the observer under the subsolar point
     * (two fixed-point steps on latitude and longitude). Azimuth is then
     * degenerate but must be a defined number. */
    sunlit_solar_params under;
    sunlit_solar_params_init(&under);
    sunlit_datetime noon = {sizeof(sunlit_datetime), 2015, 5, 1, 12, 0, 0.0, 0.0};
    sunlit_sun_position s;
    sunlit_sun_position_init(&s);
    for (int step = 0; step < 4; ++step) {
        CHECK_OK(sunlit_sun_position_compute(&under, &noon, &s));
        under.latitude_deg = s.geocentric_declination_deg;
        under.longitude_deg = fmod(under.longitude_deg - s.hour_angle_deg + 540.0, 360.0) - 180.0;
    }
    CHECK_OK(sunlit_sun_position_compute(&under, &noon, &s));
    CHECK(s.zenith_deg < 0.01);
    CHECK(isfinite(s.azimuth_deg) && s.azimuth_deg >= 0.0 && s.azimuth_deg < 360.0);
}

static void test_calendar(void)
{
    /* Julian days from Meeus, Astronomical Algorithms (2nd ed.), ch. 7. */
    struct {
        sunlit_datetime t;
        double jd;
    } cases[] = {
        {{sizeof(sunlit_datetime), 2000, 1, 1, 12, 0, 0.0, 0.0}, 2451545.0},
        {{sizeof(sunlit_datetime), 1987, 1, 27, 0, 0, 0.0, 0.0}, 2446822.5},
        {{sizeof(sunlit_datetime), 1987, 6, 19, 12, 0, 0.0, 0.0}, 2446966.0},
        {{sizeof(sunlit_datetime), 1988, 1, 27, 0, 0, 0.0, 0.0}, 2447187.5},
        {{sizeof(sunlit_datetime), 1900, 1, 1, 0, 0, 0.0, 0.0}, 2415020.5},
        {{sizeof(sunlit_datetime), 1600, 1, 1, 0, 0, 0.0, 0.0}, 2305447.5},
        {{sizeof(sunlit_datetime), 1600, 12, 31, 0, 0, 0.0, 0.0}, 2305812.5},
        {{sizeof(sunlit_datetime), 837, 4, 10, 7, 12, 0.0, 0.0}, 2026871.8},
        {{sizeof(sunlit_datetime), -123, 12, 31, 0, 0, 0.0, 0.0}, 1676496.5},
        {{sizeof(sunlit_datetime), -1000, 7, 12, 12, 0, 0.0, 0.0}, 1356001.0},
        {{sizeof(sunlit_datetime), -1000, 2, 29, 0, 0, 0.0, 0.0}, 1355866.5},
        {{sizeof(sunlit_datetime), 1582, 10, 4, 0, 0, 0.0, 0.0}, 2299159.5},
        {{sizeof(sunlit_datetime), 1582, 10, 15, 0, 0, 0.0, 0.0}, 2299160.5},
        {{sizeof(sunlit_datetime), 2003, 10, 17, 12, 30, 30.0, -7.0}, 2452930.312847222},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; ++i) {
        double jd = 0.0;
        CHECK_OK(sunlit_datetime_to_julian_day(&cases[i].t, &jd));
        CHECK_NEAR(jd, cases[i].jd, 1e-6);
        sunlit_datetime back;
        sunlit_datetime_init(&back);
        CHECK_OK(sunlit_datetime_from_julian_day(jd, cases[i].t.utc_offset_hours, &back));
        CHECK(back.year == cases[i].t.year && back.month == cases[i].t.month &&
              back.day == cases[i].t.day && back.hour == cases[i].t.hour &&
              back.minute == cases[i].t.minute);
        CHECK_NEAR(back.second, cases[i].t.second, 1e-4);
    }
    /* Round trips through every month boundary of a span of years. */
    int mismatches = 0;
    for (int year = -2000; year <= 6000; year += 37)
        for (int month = 1; month <= 12; ++month) {
            sunlit_datetime t = {sizeof(sunlit_datetime), year, month, 1, 23, 59, 59.5, 5.5};
            t.day = year == 1582 && month == 10 ? 15 : 1;
            double jd = 0.0;
            sunlit_datetime back;
            sunlit_datetime_init(&back);
            if (sunlit_datetime_to_julian_day(&t, &jd) != SUNLIT_OK ||
                sunlit_datetime_from_julian_day(jd, 5.5, &back) != SUNLIT_OK ||
                back.year != t.year || back.month != t.month || back.day != t.day ||
                back.hour != 23 || back.minute != 59 || fabs(back.second - 59.5) > 1e-3)
                ++mismatches;
        }
    CHECK(mismatches == 0);

    /* Leap days: Gregorian rule from 1582, Julian before. */
    sunlit_datetime t = {sizeof(sunlit_datetime), 2000, 2, 29, 12, 0, 0.0, 0.0};
    CHECK_OK(sunlit_datetime_validate(&t));
    t.year = 2024;
    CHECK_OK(sunlit_datetime_validate(&t));
    t.year = 1500; /* Julian calendar: every 4th year */
    CHECK_OK(sunlit_datetime_validate(&t));
    t.year = 1900;
    CHECK_STATUS(sunlit_datetime_validate(&t), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "not a leap year") != NULL);
    t.year = 2100;
    CHECK_STATUS(sunlit_datetime_validate(&t), SUNLIT_ERROR_INVALID_ARGUMENT);
    t.year = 2023;
    CHECK_STATUS(sunlit_datetime_validate(&t), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* A leap day gives a position, the day after it continues smoothly. */
    sunlit_sun_position a, b;
    sunlit_sun_position_init(&a);
    sunlit_sun_position_init(&b);
    sunlit_datetime leap = {sizeof(sunlit_datetime), 2000, 2, 29, 23, 59, 59.0, 0.0};
    sunlit_datetime next = {sizeof(sunlit_datetime), 2000, 3, 1, 0, 0, 0.0, 0.0};
    CHECK_OK(sunlit_sun_position_compute(NULL, &leap, &a));
    CHECK_OK(sunlit_sun_position_compute(NULL, &next, &b));
    CHECK_NEAR(b.julian_day - a.julian_day, 1.0 / 86400.0, 1e-8);
    CHECK_NEAR(b.geocentric_right_ascension_deg - a.geocentric_right_ascension_deg, 0.0, 1e-4);

    /* Invalid fields: refused, *out untouched. */
    const sunlit_datetime invalid[] = {
        {sizeof(sunlit_datetime), 1900, 2, 29, 0, 0, 0.0, 0.0}, {sizeof(sunlit_datetime), 2023, 4, 31, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 2023, 13, 1, 0, 0, 0.0, 0.0}, {sizeof(sunlit_datetime), 2023, 0, 1, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 2023, 1, 0, 0, 0, 0.0, 0.0},  {sizeof(sunlit_datetime), 2023, 1, 32, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 2023, 1, 1, 25, 0, 0.0, 0.0}, {sizeof(sunlit_datetime), 2023, 1, 1, 24, 1, 0.0, 0.0},
        {sizeof(sunlit_datetime), 2023, 1, 1, 12, 60, 0.0, 0.0}, {sizeof(sunlit_datetime), 2023, 1, 1, 12, 0, 60.5, 0.0},
        {sizeof(sunlit_datetime), 2023, 1, 1, 12, 0, -0.1, 0.0}, {sizeof(sunlit_datetime), 2023, 1, 1, 12, 0, NAN, 0.0},
        {sizeof(sunlit_datetime), 2023, 1, 1, 12, 0, 0.0, 18.5}, {sizeof(sunlit_datetime), 2023, 1, 1, 12, 0, 0.0, NAN},
        {sizeof(sunlit_datetime), 6001, 1, 1, 0, 0, 0.0, 0.0},  {sizeof(sunlit_datetime), -2001, 1, 1, 0, 0, 0.0, 0.0},
        {sizeof(sunlit_datetime), 1582, 10, 10, 0, 0, 0.0, 0.0},
    };
    for (size_t i = 0; i < sizeof invalid / sizeof *invalid; ++i) {
        sunlit_sun_position s;
        sunlit_sun_position_init(&s);
        memset(&s, 0x5a, sizeof s);

        s.size = sizeof s;
        unsigned char before[sizeof s];
        memcpy(before, &s, sizeof s);
        CHECK_STATUS(sunlit_sun_position_compute(NULL, &invalid[i], &s),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(memcmp(before, &s, sizeof s) == 0);
        CHECK(strlen(sunlit_last_error()) > 10);
    }
    /* Valid extremes. */
    sunlit_datetime ok[] = {{sizeof(sunlit_datetime), 2023, 1, 1, 24, 0, 0.0, 0.0}, {sizeof(sunlit_datetime), 2016, 12, 31, 23, 59, 60.0, 0.0},
                            {sizeof(sunlit_datetime), -2000, 1, 1, 0, 0, 0.0, 0.0}, {sizeof(sunlit_datetime), 6000, 12, 31, 12, 0, 0.0, 0.0},
                            {sizeof(sunlit_datetime), 2023, 6, 1, 12, 0, 0.0, -18.0}};
    for (size_t i = 0; i < sizeof ok / sizeof *ok; ++i) {
        sunlit_sun_position s;
        sunlit_sun_position_init(&s);
        CHECK_OK(sunlit_sun_position_compute(NULL, &ok[i], &s));
        CHECK(isfinite(s.zenith_deg) && isfinite(s.azimuth_deg));
    }
}

static void test_params(void)
{
    sunlit_solar_params p;
    sunlit_solar_params_init(&p);
    CHECK(p.pressure_mbar == 1013.25 && p.temperature_c == 15.0 && p.delta_t_s == 69.0 &&
          p.atmos_refraction_deg == 0.5667 && p.latitude_deg == 0.0);
    struct {
        double *field;
        double value;
    } bad[] = {
        {&p.latitude_deg, 90.01},   {&p.latitude_deg, -91.0},   {&p.latitude_deg, NAN},
        {&p.longitude_deg, 180.5},  {&p.longitude_deg, -181.0}, {&p.pressure_mbar, 0.0},
        {&p.pressure_mbar, -5.0},   {&p.temperature_c, -300.0}, {&p.delta_t_s, 9000.0},
        {&p.delta_ut1_s, 1.0},      {&p.atmos_refraction_deg, 7.0},
        {&p.elevation_m, -7e6},     {&p.elevation_m, INFINITY},
    };
    const sunlit_datetime t = {sizeof(sunlit_datetime), 2020, 5, 5, 10, 0, 0.0, 2.0};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; ++i) {
        sunlit_solar_params_init(&p);
        *bad[i].field = bad[i].value;
        sunlit_sun_position s;
        sunlit_sun_position_init(&s);
        sunlit_sun_day d;
        sunlit_sun_day_init(&d);
        CHECK_STATUS(sunlit_sun_position_compute(&p, &t, &s), SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK_STATUS(sunlit_sun_day_compute(&p, &t, &d), SUNLIT_ERROR_INVALID_ARGUMENT);
    }
    sunlit_solar_params_init(&p);
    sunlit_sun_position s;
    sunlit_sun_position_init(&s);
    CHECK_STATUS(sunlit_sun_position_compute(&p, NULL, &s), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_sun_position_compute(&p, &t, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_sun_position_at_julian_day(&p, 5e6, &s), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_sun_position_at_julian_day(&p, NAN, &s), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_datetime_from_julian_day(NAN, 0.0, &(sunlit_datetime){.size = sizeof(sunlit_datetime), .year = 2000}),
                 SUNLIT_ERROR_INVALID_ARGUMENT);

    /* Refraction lifts the sun by ~0.5 deg at the horizon, by nothing deep
     * below it, and less under lower pressure (it scales with P / T). */
    sunlit_solar_params site = report_site();
    sunlit_datetime evening = {sizeof(sunlit_datetime), 2003, 10, 17, 17, 15, 0.0, -7.0};
    CHECK_OK(sunlit_sun_position_compute(&site, &evening, &s));
    CHECK(s.refraction_deg > 0.3 && s.refraction_deg < 0.7);
    site.pressure_mbar = 410.0;
    sunlit_sun_position thin;
    sunlit_sun_position_init(&thin);
    CHECK_OK(sunlit_sun_position_compute(&site, &evening, &thin));
    CHECK_NEAR(thin.refraction_deg / s.refraction_deg, 0.5, 0.01);
    sunlit_datetime night = {sizeof(sunlit_datetime), 2003, 10, 17, 23, 0, 0.0, -7.0};
    CHECK_OK(sunlit_sun_position_compute(&site, &night, &s));
    CHECK(s.refraction_deg == 0.0 && s.elevation_deg < -10.0);
}

static void test_iso8601(void)
{
    struct {
        const char *text;
        sunlit_datetime expected;
    } good[] = {
        {"2003-10-17T12:30:30-07:00", {sizeof(sunlit_datetime), 2003, 10, 17, 12, 30, 30.0, -7.0}},
        {"2003-10-17T19:30:30Z", {sizeof(sunlit_datetime), 2003, 10, 17, 19, 30, 30.0, 0.0}},
        {"2003-10-17t19:30:30z", {sizeof(sunlit_datetime), 2003, 10, 17, 19, 30, 30.0, 0.0}},
        {"2003-10-17 19:30Z", {sizeof(sunlit_datetime), 2003, 10, 17, 19, 30, 0.0, 0.0}},
        {"2024-02-29T06:00:00+05:30", {sizeof(sunlit_datetime), 2024, 2, 29, 6, 0, 0.0, 5.5}},
        {"2024-02-29T06:00:00+0545", {sizeof(sunlit_datetime), 2024, 2, 29, 6, 0, 0.0, 5.75}},
        {"2024-02-29T06:00:00-03", {sizeof(sunlit_datetime), 2024, 2, 29, 6, 0, 0.0, -3.0}},
        {"2024-02-29T06:00:12.125+01:00", {sizeof(sunlit_datetime), 2024, 2, 29, 6, 0, 12.125, 1.0}},
        {"2024-02-29T06:00:12,5Z", {sizeof(sunlit_datetime), 2024, 2, 29, 6, 0, 12.5, 0.0}},
        {"2016-12-31T23:59:60Z", {sizeof(sunlit_datetime), 2016, 12, 31, 23, 59, 60.0, 0.0}},
        {"-0500-03-01T12:00:00Z", {sizeof(sunlit_datetime), -500, 3, 1, 12, 0, 0.0, 0.0}},
    };
    for (size_t i = 0; i < sizeof good / sizeof *good; ++i) {
        sunlit_datetime t;
        sunlit_datetime_init(&t);
        CHECK_OK(sunlit_datetime_parse(good[i].text, &t));
        const sunlit_datetime *e = &good[i].expected;
        CHECK(t.year == e->year && t.month == e->month && t.day == e->day &&
              t.hour == e->hour && t.minute == e->minute);
        CHECK_NEAR(t.second, e->second, 1e-12);
        CHECK_NEAR(t.utc_offset_hours, e->utc_offset_hours, 1e-12);
    }
    const char *bad[] = {
        "", "hello", "2003-10-17", "2003-10-17T12:30:30", "2003-10-17T12:30:30+5:30",
        "2003-10-17T12:30:30.Z", "2003-10-17T12:30:30Zjunk", "2003-13-17T12:30:30Z",
        "2003-02-29T12:00:00Z", "2003-10-17T25:00:00Z", "2003-10-17T12:60:00Z",
        "2003-10-17T12:30:61Z", "2003-10-17T12:30:30+19:00", "2003-10-17T12:30:30+05:75",
        "03-10-17T12:30:30Z", "2003/10/17T12:30:30Z", "2003-10-17T1230Z", "2003-1-17T12:30Z",
        "2003-10-17T12:30:30 +01:00",
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; ++i) {
        sunlit_datetime t = {sizeof(sunlit_datetime), 1, 2, 3, 4, 5, 6.0, 7.0};
        CHECK_STATUS(sunlit_datetime_parse(bad[i], &t), SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(t.year == 1 && t.month == 2 && t.second == 6.0);
        CHECK(strstr(sunlit_last_error(), "date-time") != NULL);
    }
    sunlit_datetime t;
    sunlit_datetime_init(&t);
    CHECK_STATUS(sunlit_datetime_parse("2003-10-17T12:30:30", &t), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "expected a UTC offset") != NULL);

    /* Formatting: the text parses back; rounding carries into the year. */
    char text[40];
    CHECK_OK(sunlit_datetime_format(&report_time, 0, text, sizeof text));
    CHECK(!strcmp(text, "2003-10-17T12:30:30-07:00"));
    sunlit_datetime end = {sizeof(sunlit_datetime), 2003, 12, 31, 23, 59, 59.9996, 0.0};
    CHECK_OK(sunlit_datetime_format(&end, 3, text, sizeof text));
    CHECK(!strcmp(text, "2004-01-01T00:00:00.000Z"));
    sunlit_datetime kathmandu = {sizeof(sunlit_datetime), 2024, 2, 29, 6, 0, 12.125, 5.75};
    CHECK_OK(sunlit_datetime_format(&kathmandu, 3, text, sizeof text));
    CHECK(!strcmp(text, "2024-02-29T06:00:12.125+05:45"));
    CHECK_OK(sunlit_datetime_parse(text, &t));
    CHECK(t.day == 29 && t.utc_offset_hours == 5.75 && t.second == 12.125);
    CHECK_STATUS(sunlit_datetime_format(&kathmandu, 3, text, 10), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_datetime_format(&kathmandu, 9, text, sizeof text),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void test_locations(void)
{
    int count = sunlit_location_count();
    CHECK(count >= 40);
    int north_america = 0, south_america = 0, europe = 0, africa = 0, asia = 0, oceania = 0,
        antarctica = 0;
    for (int i = 0; i < count; ++i) {
        sunlit_location place;
        sunlit_location_init(&place);
        CHECK_OK(sunlit_location_get(i, &place));
        CHECK(place.name && *place.name && place.country && *place.country);
        CHECK(fabs(place.latitude_deg) <= 90.0 && fabs(place.longitude_deg) <= 180.0);
        CHECK(place.elevation_m > -500.0 && place.elevation_m < 5000.0);
        CHECK(fabs(place.utc_offset_hours) <= 14.0);
        /* The standard offset is within ~3 h of the longitude's solar time. */
        if (fabs(place.latitude_deg) < 85.0)
            CHECK(fabs(place.utc_offset_hours - place.longitude_deg / 15.0) < 3.5);
        /* Each place is found by its own name, and finds itself first. */
        sunlit_location found;
        sunlit_location_init(&found);
        CHECK_OK(sunlit_location_find(place.name, &found));
        CHECK(!strcmp(found.name, place.name));
        double lat = place.latitude_deg, lon = place.longitude_deg;
        if (lat < -60.0)
            ++antarctica;
        else if (lon < -30.0 && lat > 12.0)
            ++north_america;
        else if (lon < -30.0)
            ++south_america;
        else if (lon > 110.0 && lat < -10.0)
            ++oceania;
        else if (lon < 45.0 && lat > 36.0)
            ++europe;
        else if (lon < 52.0 && lat < 36.0 && !(lon > 34.0 && lat > 29.0))
            ++africa;
        else
            ++asia;
    }
    CHECK(north_america >= 3 && south_america >= 3 && europe >= 3 && africa >= 3 &&
          asia >= 3 && oceania >= 2 && antarctica >= 1);

    sunlit_location a, b;
    sunlit_location_init(&a);
    sunlit_location_init(&b);
    CHECK_OK(sunlit_location_find("washington dc", &a));
    CHECK_OK(sunlit_location_find("Washington, D.C.", &b));
    CHECK(!strcmp(a.name, "Washington, D.C.") && !strcmp(b.name, a.name));
    CHECK_OK(sunlit_location_find("  WASHINGTON-d.c. ", &b));
    CHECK(!strcmp(b.name, a.name));
    CHECK_NEAR(a.latitude_deg, 38.90, 0.01);
    CHECK_NEAR(a.longitude_deg, -77.04, 0.01);
    const char *required[] = {"Moscow", "Tokyo", "Sydney", "Reykjavik", "Singapore", "golden",
                              "Nairobi", "cape town", "Buenos Aires", "longyearbyen",
                              "McMurdo"};
    for (size_t i = 0; i < sizeof required / sizeof *required; ++i)
        CHECK_OK(sunlit_location_find(required[i], &b));
    CHECK_OK(sunlit_location_find("Golden CO", &b));
    CHECK_NEAR(b.latitude_deg, 39.742476, 0.01);
    CHECK_NEAR(b.longitude_deg, -105.1786, 0.01);
    CHECK_STATUS(sunlit_location_find("Atlantis", &b), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "Atlantis") != NULL);
    CHECK_STATUS(sunlit_location_find(" ,. ", &b), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_location_get(count, &b), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_location_get(-1, &b), SUNLIT_ERROR_INVALID_ARGUMENT);
}

int main(void)
{
    test_published_case();
    test_day_invariants();
    test_almanac_events();
    test_meeus_example();
    test_sweep();
    test_date_line_and_poles();
    test_calendar();
    test_params();
    test_iso8601();
    test_locations();
    return check_report("test_solar");
}
