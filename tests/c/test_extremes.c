/*
 * test_extremes.c — every module at the ends of its ranges, with the answer
 * each must give written down beside the call: either a correct value,
 * bounded by the physics (checked against the analytic one where there is
 * one), or a clear error (a status and a message). Never NaN out, never a
 * crash; under ./build.sh sanitize also never undefined behaviour (a float
 * converted to an int it does not fit, a shift, an overflow).
 *
 *   maps        1x1, 2x1, 1x2, 4x2 and 8x4 of: FLT_MAX, denormals, all
 *               negative, all zero, all NaN, 1e-15 .. 3e38 in one map, a
 *               NaN row through a sky with a sun, one lit pixel at the
 *               zenith row and at the nadir row; through detect, analyze,
 *               horizontal illuminance, compensation and the environment
 *               sampler;
 *   detection   every parameter at its documented bounds, and just past;
 *   solar, time years -2000 and 6000, latitudes +-90, longitudes +-180 (the
 *               date line on both sides), polar day and night, offsets
 *               +-18 h, leap seconds, 24:00;
 *   sky         CIE skies and IES daylight with the sun at -90, -1, -0.0,
 *               0, 0.001, 45, 89.999 and 90 degrees;
 *   BRDF        tables of zeros and of huge values, evaluated and sampled
 *               at sigma 0 and 89.99, theta 0 and 180.
 */
#include "check.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

/* A failure is "clear" when it has a status other than OK and a message. */
#define CHECK_CLEAR_ERROR(status)                                  \
    do {                                                           \
        CHECK((status) != SUNLIT_OK);                              \
        CHECK(sunlit_last_error()[0] != '\0');                     \
    } while (0)

static int all_finite(const double *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* ---- maps ----------------------------------------------------------------- */

typedef enum map_kind {
    MAP_FLT_MAX,
    MAP_DENORMAL,
    MAP_ALL_NEGATIVE,
    MAP_ZERO,
    MAP_NAN,
    MAP_SPAN,
    MAP_NAN_ROW,
    MAP_LIT_ZENITH,
    MAP_LIT_NADIR,
    MAP_KINDS
} map_kind;

static const char *const kind_names[MAP_KINDS] = {
    "FLT_MAX",  "denormal", "all negative", "zero", "NaN", "1e-15..3e38", "NaN row",
    "lit zenith row", "lit nadir row"};

/* 1 when the map has at least one pixel of positive, finite luminance. */
static int has_light(map_kind kind)
{
    return kind != MAP_ALL_NEGATIVE && kind != MAP_ZERO && kind != MAP_NAN;
}

static sunlit_image *make_map(map_kind kind, int w, int h)
{
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(w, h, NULL, &map));
    if (!map)
        return NULL;
    float *p = sunlit_image_pixels_mutable(map);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float *px = p + 3 * ((size_t)y * w + x);
            float v = 0.0f;
            switch (kind) {
            case MAP_FLT_MAX: v = FLT_MAX; break;
            case MAP_DENORMAL: v = 1e-40f; break;
            case MAP_ALL_NEGATIVE: v = -1.0f - (float)x; break;
            case MAP_ZERO: v = 0.0f; break;
            case MAP_NAN: v = NAN; break;
            case MAP_SPAN: /* from 1e-15 at the first pixel to 3e38 at the last */
                v = (float)(1e-15 * pow(3e53, (double)(y * w + x) / fmax(1.0, w * h - 1.0)));
                break;
            case MAP_NAN_ROW: v = y == h / 2 ? NAN : (x == 0 && y == 0 ? 1e5f : 1.0f); break;
            case MAP_LIT_ZENITH: v = y == 0 && x == w / 2 ? 1e6f : 0.0f; break;
            case MAP_LIT_NADIR: v = y == h - 1 && x == w / 2 ? 1e6f : 0.0f; break;
            default: break;
            }
            px[0] = px[1] = px[2] = v;
        }
    /* The pixels changed after creation: a fresh copy re-measures them (the
     * statistics are taken as an image is made). */
    sunlit_image *measured = NULL;
    CHECK_OK(sunlit_image_clone(map, &measured));
    sunlit_image_destroy(map);
    return measured;
}

static void check_source(const sunlit_source *s)
{
    const double values[] = {s->direction[0],        s->direction[1],
                             s->direction[2],        s->elevation_deg,
                             s->azimuth_deg,         s->solid_angle_sr,
                             s->irradiance_rgb[0],   s->irradiance_rgb[1],
                             s->irradiance_rgb[2],   s->illuminance_normal_lx,
                             s->illuminance_h_lx,    s->peak_luminance,
                             s->disc_radius_deg,     s->region_radius_deg,
                             s->daylight_rgb[0],     s->daylight_rgb[1],
                             s->daylight_rgb[2],     s->colour_duv};
    CHECK(all_finite(values, (int)(sizeof values / sizeof values[0])));
    CHECK(s->elevation_deg >= -90.0 && s->elevation_deg <= 90.0);
    CHECK(s->azimuth_deg >= 0.0 && s->azimuth_deg < 360.0);
    CHECK_NEAR(sqrt(s->direction[0] * s->direction[0] + s->direction[1] * s->direction[1] +
                    s->direction[2] * s->direction[2]),
               1.0, 1e-9);
    CHECK(s->solid_angle_sr > 0.0 && s->solid_angle_sr <= 4.0 * PI);
    CHECK(s->pixels >= 1);
}

static void check_analysis(const sunlit_analysis *a)
{
    /* Infinity is documented for the two ratios over a zero denominator;
     * NaN never. */
    const double values[] = {a->nits_per_unit, a->max_luminance, a->min_positive_luminance,
                             a->sources_illuminance_h, a->sky_illuminance_h,
                             a->implied_nits_per_unit};
    CHECK(all_finite(values, (int)(sizeof values / sizeof values[0])));
    CHECK(!isnan(a->dynamic_range) && !isnan(a->dynamic_range_floored) &&
          !isnan(a->sun_sky_ratio));
    CHECK(a->sources_illuminance_h >= 0.0 && a->sky_illuminance_h >= 0.0);
    CHECK(a->negative_pixels >= 0 && a->nan_pixels >= 0 && a->inf_pixels >= 0);
}

/* The environment of any map: a sampler whose draws are finite and whose
 * pdf agrees with sunlit_environment_pdf; a map without light gives pdf 0
 * (never NaN), as sunlit.h documents. */
static void check_environment(const sunlit_image *map, const sunlit_extraction *extraction,
                              map_kind kind)
{
    sunlit_environment *environment = NULL;
    CHECK_OK(sunlit_environment_create(map, extraction, NULL, &environment));
    if (!environment)
        return;
    const double u[][2] = {{0.0, 0.0}, {0.5, 0.5}, {0.999999, 0.25}, {1.0, 1.0}};
    for (int i = 0; i < 4; ++i) {
        double dir[3], rgb[3], pdf = -1.0, pdf_again = -1.0;
        CHECK_OK(sunlit_environment_sample(environment, u[i][0], u[i][1], dir, rgb, &pdf));
        CHECK(all_finite(dir, 3) && !isnan(rgb[0]) && !isnan(rgb[1]) && !isnan(rgb[2]));
        CHECK(isfinite(pdf) && pdf >= 0.0);
        CHECK_OK(sunlit_environment_pdf(environment, dir, &pdf_again));
        CHECK(pdf_again == pdf);
        if (!has_light(kind))
            CHECK(pdf == 0.0);
    }
    const double up[3] = {0, 0, 1}, down[3] = {0, 0, -1};
    double rgb[3];
    CHECK_OK(sunlit_environment_eval(environment, up, 0, rgb));
    CHECK_OK(sunlit_environment_eval(environment, down, 1, rgb));
    sunlit_environment_destroy(environment);
}

static void test_map(map_kind kind, int w, int h)
{
    sunlit_image *map = make_map(kind, w, h);
    if (!map)
        return;
    double lux = -1.0;
    sunlit_status status = sunlit_image_horizontal_illuminance(map, &lux);
    /* The upper hemisphere's illuminance: finite and >= 0 for every map
     * (FLT_MAX pixels are summed in double: 3.4e38 x 2 pi is far below
     * DBL_MAX); or a clear error. */
    if (status == SUNLIT_OK)
        CHECK(isfinite(lux) && lux >= 0.0);
    else
        CHECK_CLEAR_ERROR(status);

    sunlit_extraction *extraction = NULL;
    status = sunlit_detect(map, NULL, &extraction);
    /* Detection refuses maps narrower than 4 or shorter than 2 and maps
     * with no valid pixel (documented); everything else is detected. */
    int refusable = w < 4 || h < 2 || !has_light(kind);
    if (status != SUNLIT_OK) {
        if (!refusable)
            fprintf(stderr, "detect %s %dx%d: %s\n", kind_names[kind], w, h, sunlit_last_error());
        CHECK(refusable || kind == MAP_DENORMAL);
        CHECK_CLEAR_ERROR(status);
        CHECK(extraction == NULL);
    } else {
        int count = sunlit_extraction_source_count(extraction);
        CHECK(count >= 0 && count <= 16);
        for (int i = 0; i < count; ++i) {
            sunlit_source source;
            sunlit_source_init(&source);
            CHECK_OK(sunlit_extraction_source(extraction, i, &source));
            check_source(&source);
        }
        sunlit_analysis analysis;
        sunlit_analysis_init(&analysis);
        status = sunlit_analyze(map, extraction, &analysis);
        if (status == SUNLIT_OK)
            check_analysis(&analysis);
        else
            CHECK_CLEAR_ERROR(status);
        sunlit_compensation compensation;
        sunlit_compensation_init(&compensation);
        status = sunlit_correct_compensate(map, extraction, NULL, &compensation);
        if (status == SUNLIT_OK) {
            CHECK(isfinite(compensation.scale) && compensation.scale >= 1.0);
            CHECK(isfinite(compensation.sky_illuminance_h_lx));
            CHECK(isfinite(compensation.sun_flux_corrected_lx));
        } else {
            /* No source or no sky light: the documented NO_SOLUTION. */
            CHECK(status == SUNLIT_ERROR_NO_SOLUTION);
            CHECK_CLEAR_ERROR(status);
        }
    }
    check_environment(map, extraction, kind);
    sunlit_extraction_destroy(extraction);
    sunlit_image_destroy(map);
}

static void test_maps(void)
{
    const int sizes[][2] = {{1, 1}, {2, 1}, {1, 2}, {4, 2}, {8, 4}, {16, 8}};
    for (int k = 0; k < MAP_KINDS; ++k)
        for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; ++s) {
            int before = check_failures;
            test_map((map_kind)k, sizes[s][0], sizes[s][1]);
            if (check_failures != before)
                fprintf(stderr, "  (map %s, %d x %d)\n", kind_names[k], sizes[s][0],
                        sizes[s][1]);
        }
}

/* One lit pixel at the zenith of a 2:1 map holds energy L x its solid
 * angle; as a source it must carry exactly that (FILL_ZERO: the region
 * takes all), at elevation above 80 degrees. */
static void test_one_lit_pixel(void)
{
    const int w = 64, h = 32;
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(w, h, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    for (int i = 0; i < w * h * 3; ++i)
        p[i] = 1.0f;
    p[3 * (w / 3)] = p[3 * (w / 3) + 1] = p[3 * (w / 3) + 2] = 1e6f;
    sunlit_image *measured = NULL;
    CHECK_OK(sunlit_image_clone(map, &measured));
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    params.fill = SUNLIT_FILL_ZERO;
    sunlit_extraction *extraction = NULL;
    CHECK_OK(sunlit_detect(measured, &params, &extraction));
    CHECK(sunlit_extraction_source_count(extraction) >= 1);
    sunlit_source source;
    sunlit_source_init(&source);
    CHECK_OK(sunlit_extraction_source(extraction, 0, &source));
    check_source(&source);
    double omega = sunlit_equirect_pixel_solid_angle(w, h, 0);
    /* The region holds the lit pixel and perhaps sky pixels of luminance 1
     * around it (at most R = 6 deg: under 0.05 sr), so the energy is 1e6
     * omega to within 0.05 / (1e6 omega). */
    CHECK_REL(source.irradiance_rgb[1], 1e6 * omega, 0.05 / (1e6 * omega) + 1e-9);
    CHECK(source.elevation_deg > 80.0);
    sunlit_extraction_destroy(extraction);
    sunlit_image_destroy(measured);
    sunlit_image_destroy(map);
}

/* ---- detection parameters at their bounds -------------------------------- */

static void test_detect_bounds(void)
{
    sunlit_image *map = make_map(MAP_NAN_ROW, 32, 16);
    sunlit_detect_params params;
    /* At the bound: accepted and detected; just past: refused naming the
     * field (sunlit_detect_params_validate's messages). */
#define BOUND(field, at, past_value) BOUND2(field, field, at, past_value)
#define BOUND2(field, also, at, past_value)                                              \
    do {                                                                                 \
        sunlit_detect_params_init(&params);                                              \
        params.field = (at);                                                             \
        params.also = (at);                                                              \
        sunlit_extraction *e = NULL;                                                     \
        CHECK_OK(sunlit_detect(map, &params, &e));                                       \
        for (int i = 0; e && i < sunlit_extraction_source_count(e); ++i) {               \
            sunlit_source s;                                                             \
            sunlit_source_init(&s);                                                      \
            CHECK_OK(sunlit_extraction_source(e, i, &s));                                \
            check_source(&s);                                                            \
        }                                                                                \
        sunlit_extraction_destroy(e);                                                    \
        params.field = (past_value);                                                     \
        e = NULL;                                                                        \
        CHECK_STATUS(sunlit_detect(map, &params, &e), SUNLIT_ERROR_INVALID_ARGUMENT);    \
        CHECK(strstr(sunlit_last_error(), #field) != NULL);                              \
        CHECK(e == NULL);                                                                \
    } while (0)
    /* t3_factor <= t1_factor (3 <= 30 by default): at t1's smallest, t3
     * takes the same value. */
    BOUND2(t1_factor, t3_factor, DBL_MIN, 0.0);
    BOUND(t1_factor, DBL_MAX, INFINITY);
    BOUND(t3_factor, DBL_MIN, -DBL_MIN);
    BOUND(t3_factor, 30.0, 30.000001); /* t3 <= t1 (30 by default) */
    BOUND(radius_deg, 1e-9, 0.0);
    BOUND(radius_deg, 90.0, 90.000001);
    BOUND(hemisphere_factor, 0.0, -1e-300);
    BOUND(hemisphere_factor, DBL_MAX, NAN);
    BOUND(min_seed_luminance, 0.0, -1e-300);
    BOUND(min_seed_luminance, DBL_MAX, INFINITY);
    BOUND(max_sources, 0, -1);
    BOUND(max_sources, 254, 255);
    BOUND(clip_tolerance, 0.0, -1e-300);
    BOUND(clip_tolerance, 0.999999, 1.0);
#undef BOUND
#undef BOUND2
    sunlit_image_destroy(map);
}

/* ---- solar and time at the ends of their ranges --------------------------- */

static sunlit_datetime instant(int year, int month, int day, int hour, int minute,
                               double second, double offset)
{
    sunlit_datetime t;
    sunlit_datetime_init(&t);
    t.year = year, t.month = month, t.day = day, t.hour = hour, t.minute = minute;
    t.second = second, t.utc_offset_hours = offset;
    return t;
}

static void check_position(const sunlit_sun_position *s)
{
    const double v[] = {s->zenith_deg,          s->azimuth_deg,
                        s->elevation_deg,       s->elevation_unrefracted_deg,
                        s->refraction_deg,      s->right_ascension_deg,
                        s->declination_deg,     s->hour_angle_deg,
                        s->equation_of_time_min, s->earth_sun_distance_au,
                        s->julian_day};
    CHECK(all_finite(v, (int)(sizeof v / sizeof v[0])));
    CHECK(s->zenith_deg >= 0.0 && s->zenith_deg <= 180.0);
    CHECK(s->azimuth_deg >= 0.0 && s->azimuth_deg < 360.0);
    /* The declination never leaves the tropics' band by more than the
     * parallax (Earth's obliquity 23.44 deg, ~24.2 deg 4000 years ago);
     * the distance stays within 0.98 .. 1.02 AU. */
    CHECK(fabs(s->declination_deg) < 24.5);
    CHECK(s->earth_sun_distance_au > 0.98 && s->earth_sun_distance_au < 1.02);
    CHECK(s->equation_of_time_min >= -20.0 && s->equation_of_time_min <= 20.0);
}

static void check_day(const sunlit_sun_day *d)
{
    CHECK(d->kind == SUNLIT_SUN_DAY_NORMAL || d->kind == SUNLIT_SUN_DAY_POLAR_DAY ||
          d->kind == SUNLIT_SUN_DAY_POLAR_NIGHT);
    CHECK(isfinite(d->transit_hours) && d->transit_hours >= 0.0 && d->transit_hours < 24.0);
    CHECK(isfinite(d->transit_elevation_deg) && fabs(d->transit_elevation_deg) <= 90.0);
    if (d->kind == SUNLIT_SUN_DAY_NORMAL) {
        CHECK(d->sunrise_hours >= 0.0 && d->sunrise_hours < 24.0);
        CHECK(d->sunset_hours >= 0.0 && d->sunset_hours < 24.0);
    } else {
        CHECK(d->sunrise_hours == -1.0 && d->sunset_hours == -1.0);
    }
}

static void test_solar(void)
{
    const double latitudes[] = {-90.0, -89.999999, -66.56, 0.0, 66.56, 89.999999, 90.0};
    const double longitudes[] = {-180.0, -179.999999, 0.0, 179.999999, 180.0};
    const sunlit_datetime times[] = {
        instant(-2000, 1, 1, 0, 0, 0.0, 0.0),    /* SPA's first instant */
        instant(-2000, 1, 1, 0, 0, 0.0, -18.0),  /* ... on the clock furthest west */
        instant(6000, 12, 31, 23, 59, 59.999, 0.0), /* its last */
        instant(6000, 12, 31, 24, 0, 0.0, 18.0), /* 24:00 at +18 h */
        instant(1582, 10, 15, 0, 0, 0.0, 0.0),   /* the first Gregorian day */
        instant(1582, 10, 4, 23, 59, 59.0, 0.0), /* the last Julian one */
        instant(2016, 12, 31, 23, 59, 60.0, 0.0), /* a leap second */
        instant(2024, 6, 21, 12, 0, 0.0, 14.0),  /* Kiribati's clock, the date line */
        instant(2024, 6, 21, 12, 0, 0.0, -12.0), /* Baker Island's */
        instant(2024, 12, 21, 12, 0, 0.0, 0.0)};
    int polar_day = 0, polar_night = 0;
    for (size_t a = 0; a < sizeof latitudes / sizeof latitudes[0]; ++a)
        for (size_t o = 0; o < sizeof longitudes / sizeof longitudes[0]; ++o)
            for (size_t t = 0; t < sizeof times / sizeof times[0]; ++t) {
                sunlit_solar_params params;
                sunlit_solar_params_init(&params);
                params.latitude_deg = latitudes[a];
                params.longitude_deg = longitudes[o];
                sunlit_sun_position sun;
                sunlit_sun_position_init(&sun);
                sunlit_status status = sunlit_sun_position_compute(&params, &times[t], &sun);
                int before = check_failures;
                CHECK(status == SUNLIT_OK);
                if (status == SUNLIT_OK)
                    check_position(&sun);
                sunlit_sun_day day;
                sunlit_sun_day_init(&day);
                status = sunlit_sun_day_compute(&params, &times[t], &day);
                /* The day's events of the first and last dates may need the
                 * day before or after, outside SPA's years: an error then is
                 * the documented one. */
                if (status == SUNLIT_OK) {
                    check_day(&day);
                    polar_day += day.kind == SUNLIT_SUN_DAY_POLAR_DAY;
                    polar_night += day.kind == SUNLIT_SUN_DAY_POLAR_NIGHT;
                } else {
                    CHECK(status == SUNLIT_ERROR_INVALID_ARGUMENT && times[t].year != 2024);
                    CHECK_CLEAR_ERROR(status);
                }
                if (check_failures != before)
                    fprintf(stderr, "  (solar at %.6f, %.6f, time %zu: %s)\n", latitudes[a],
                            longitudes[o], t, sunlit_last_error());
            }
    /* At the poles in June and December one is polar day and the other
     * polar night, whatever the longitude. */
    CHECK(polar_day > 0 && polar_night > 0);
    {
        sunlit_solar_params params;
        sunlit_solar_params_init(&params);
        params.latitude_deg = 90.0;
        sunlit_datetime june = instant(2024, 6, 21, 12, 0, 0.0, 0.0);
        sunlit_datetime december = instant(2024, 12, 21, 12, 0, 0.0, 0.0);
        sunlit_sun_day day;
        sunlit_sun_day_init(&day);
        CHECK_OK(sunlit_sun_day_compute(&params, &june, &day));
        CHECK(day.kind == SUNLIT_SUN_DAY_POLAR_DAY);
        /* The sun's elevation at the North Pole is its declination (23.44
         * deg at the June solstice), to within refraction (< 0.1 deg). */
        sunlit_sun_position sun;
        sunlit_sun_position_init(&sun);
        CHECK_OK(sunlit_sun_position_compute(&params, &june, &sun));
        CHECK_NEAR(sun.elevation_deg, 23.44, 0.12);
        CHECK_OK(sunlit_sun_day_compute(&params, &december, &day));
        CHECK(day.kind == SUNLIT_SUN_DAY_POLAR_NIGHT);
        params.latitude_deg = -90.0;
        CHECK_OK(sunlit_sun_day_compute(&params, &december, &day));
        CHECK(day.kind == SUNLIT_SUN_DAY_POLAR_DAY);
    }
    /* The date line: the same instant seen from 180 E and 180 W is the same
     * place, so the same sun. */
    {
        sunlit_solar_params east, west;
        sunlit_solar_params_init(&east);
        sunlit_solar_params_init(&west);
        east.latitude_deg = west.latitude_deg = -17.0;
        east.longitude_deg = 180.0;
        west.longitude_deg = -180.0;
        sunlit_datetime t = instant(2024, 3, 1, 23, 30, 0.0, 12.0);
        sunlit_sun_position a, b;
        sunlit_sun_position_init(&a);
        sunlit_sun_position_init(&b);
        CHECK_OK(sunlit_sun_position_compute(&east, &t, &a));
        CHECK_OK(sunlit_sun_position_compute(&west, &t, &b));
        CHECK_NEAR(a.zenith_deg, b.zenith_deg, 1e-9);
        CHECK_NEAR(a.azimuth_deg, b.azimuth_deg, 1e-9);
    }
    /* Just past each end: refused naming the field, *out untouched. */
    const sunlit_datetime outside[] = {instant(-2001, 12, 31, 23, 59, 59.0, 0.0),
                                       instant(6001, 1, 1, 0, 0, 0.0, 0.0),
                                       instant(2024, 1, 1, 24, 0, 0.5, 0.0),
                                       instant(2024, 1, 1, 12, 0, 60.5, 0.0),
                                       instant(2024, 1, 1, 12, 0, 0.0, 18.01),
                                       instant(1582, 10, 10, 12, 0, 0.0, 0.0),
                                       instant(2024, 1, 1, 12, 0, NAN, 0.0)};
    for (size_t i = 0; i < sizeof outside / sizeof outside[0]; ++i) {
        sunlit_sun_position sun;
        sunlit_sun_position_init(&sun);
        sun.zenith_deg = 123.0;
        sunlit_status status = sunlit_sun_position_compute(NULL, &outside[i], &sun);
        CHECK(status == SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK_CLEAR_ERROR(status);
        CHECK(sun.zenith_deg == 123.0);
    }
    sunlit_solar_params bad;
    sunlit_solar_params_init(&bad);
    const double bad_latitudes[] = {90.000001, -90.000001, NAN, INFINITY};
    for (int i = 0; i < 4; ++i) {
        bad.latitude_deg = bad_latitudes[i];
        sunlit_sun_position sun;
        sunlit_sun_position_init(&sun);
        CHECK_STATUS(sunlit_sun_position_compute(&bad, &times[7], &sun),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "latitude") != NULL);
    }
    /* Julian days at the ends of the years SPA takes, both ways. */
    double jd = 0.0;
    CHECK_OK(sunlit_datetime_to_julian_day(&times[0], &jd));
    sunlit_datetime back;
    sunlit_datetime_init(&back);
    CHECK_OK(sunlit_datetime_from_julian_day(jd, 0.0, &back));
    CHECK(back.year == -2000 && back.month == 1 && back.day == 1 && back.hour == 0);
    CHECK_CLEAR_ERROR(sunlit_datetime_from_julian_day(jd - 1.0, 0.0, &back));
    CHECK_CLEAR_ERROR(sunlit_datetime_from_julian_day(NAN, 0.0, &back));
    CHECK_CLEAR_ERROR(sunlit_datetime_from_julian_day(1e300, 0.0, &back));
    CHECK_CLEAR_ERROR(sunlit_datetime_from_julian_day(-1e300, 0.0, &back));
}

/* ---- skies and daylight ---------------------------------------------------- */

static void test_skies(void)
{
    const double elevations[] = {-90.0, -1.0, -0.0, 0.0, 0.001, 45.0, 89.999, 90.0};
    const double directions[][3] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 1e-12}, {0, -1, -1e-12},
                                    {0.3, 0.4, 0.5}, {0, 0, -1}};
    for (int type = 1; type <= SUNLIT_CIE_SKY_TYPE_COUNT; ++type)
        for (size_t e = 0; e < sizeof elevations / sizeof elevations[0]; ++e) {
            double h = elevations[e];
            int before = check_failures;
            for (size_t d = 0; d < sizeof directions / sizeof directions[0]; ++d) {
                double relative = -1.0;
                CHECK_OK(sunlit_cie_relative_luminance(type, h, 180.0, directions[d],
                                                       &relative));
                CHECK(isfinite(relative) && relative >= 0.0);
                if (d == 0)
                    CHECK_NEAR(relative, 1.0, 1e-12); /* exactly 1 at the zenith */
                if (d == 5)
                    CHECK(relative == 0.0); /* below the horizon */
            }
            double integral = -1.0;
            CHECK_OK(sunlit_cie_horizontal_integral(type, h, &integral));
            /* A relative sky is positive and, with every gradation and
             * indicatrix of the standard bounded, below a few pi (the
             * brightest, type 15 circumsolar, peaks near 12 L_z). */
            CHECK(isfinite(integral) && integral > 0.0 && integral < 40.0);
            double zenith = -1.0;
            CHECK_OK(sunlit_cie_zenith_luminance(type, h, 10000.0, &zenith));
            CHECK(isfinite(zenith) && zenith > 0.0);
            CHECK_REL(zenith * integral, 10000.0, 1e-12);
            if (check_failures != before)
                fprintf(stderr, "  (CIE type %d, sun at %g deg)\n", type, h);
        }
    /* -0.0 and +0.0 are the same sun. */
    for (int type = 1; type <= SUNLIT_CIE_SKY_TYPE_COUNT; ++type) {
        double a = 0.0, b = 1.0;
        CHECK_OK(sunlit_cie_horizontal_integral(type, 0.0, &a));
        CHECK_OK(sunlit_cie_horizontal_integral(type, -0.0, &b));
        CHECK(a == b);
    }
    for (size_t e = 0; e < sizeof elevations / sizeof elevations[0]; ++e)
        for (int c = SUNLIT_SKY_CLEAR; c <= SUNLIT_SKY_OVERCAST; ++c)
            for (int day = 0; day <= 366; day += 183) {
                sunlit_daylight d;
                sunlit_daylight_init(&d);
                CHECK_OK(sunlit_daylight_compute(elevations[e], day,
                                                 (sunlit_sky_condition)c, &d));
                const double v[] = {d.eccentricity_factor, d.e_extraterrestrial_lx,
                                    d.air_mass,            d.e_direct_normal_lx,
                                    d.e_direct_horizontal_lx, d.e_sky_horizontal_lx,
                                    d.e_global_horizontal_lx, d.ratio};
                CHECK(all_finite(v, 8));
                /* Nothing exceeds the sun outside the atmosphere. */
                CHECK(d.e_direct_normal_lx >= 0.0 &&
                      d.e_direct_normal_lx <= d.e_extraterrestrial_lx);
                CHECK(d.e_global_horizontal_lx >= 0.0 &&
                      d.e_global_horizontal_lx <= d.e_extraterrestrial_lx);
                if (elevations[e] <= 0.0) /* at and below the horizon, no daylight */
                    CHECK(d.e_direct_horizontal_lx == 0.0);
                /* Kasten & Young: 0.9997 at the zenith, 37.92 at the horizon. */
                CHECK(d.air_mass >= 0.999 && d.air_mass < 38.0);
            }
    /* Out of range: refused. */
    sunlit_daylight d;
    sunlit_daylight_init(&d);
    CHECK_CLEAR_ERROR(sunlit_daylight_compute(90.000001, 0, SUNLIT_SKY_CLEAR, &d));
    CHECK_CLEAR_ERROR(sunlit_daylight_compute(NAN, 0, SUNLIT_SKY_CLEAR, &d));
    CHECK_CLEAR_ERROR(sunlit_daylight_compute(45.0, 367, SUNLIT_SKY_CLEAR, &d));
    double r = 0.0;
    const double up[3] = {0, 0, 1}, zero[3] = {0, 0, 0};
    CHECK_CLEAR_ERROR(sunlit_cie_relative_luminance(0, 45.0, 0.0, up, &r));
    CHECK_CLEAR_ERROR(sunlit_cie_relative_luminance(16, 45.0, 0.0, up, &r));
    CHECK_CLEAR_ERROR(sunlit_cie_relative_luminance(1, NAN, 0.0, up, &r));
    CHECK_CLEAR_ERROR(sunlit_cie_relative_luminance(1, 45.0, 0.0, zero, &r));
    /* Air mass at the ends: 1 at the zenith, Kasten & Young's 37.9 at the
     * horizon, clamped beyond. */
    CHECK_NEAR(sunlit_air_mass(0.0), 1.0, 1e-3);
    CHECK_NEAR(sunlit_air_mass(90.0), 37.92, 0.05);
    CHECK(sunlit_air_mass(-1e300) == sunlit_air_mass(0.0));
    CHECK(sunlit_air_mass(1e300) == sunlit_air_mass(90.0));
    CHECK(!isnan(sunlit_air_mass(NAN)));
}

/* ---- BRDF tables of zeros and of huge values ------------------------------ */

static void test_brdf_values(double value)
{
    double sigma[4], theta[5], phi[3];
    CHECK_OK(sunlit_brdf_default_axes(4, 5, 3, sigma, theta, phi));
    sunlit_brdf *brdf = NULL;
    CHECK_OK(sunlit_brdf_create(4, sigma, 5, theta, 3, phi, &brdf));
    if (!brdf)
        return;
    double *values = malloc(4 * 5 * 3 * 3 * sizeof *values);
    for (int i = 0; i < 4 * 5 * 3 * 3; ++i)
        values[i] = value;
    sunlit_status status = sunlit_brdf_set_values(brdf, values, 4 * 5 * 3 * 3);
    free(values);
    /* Zero (a black surface) and DBL_MAX are finite, >= 0: accepted. */
    CHECK(status == SUNLIT_OK);
    const double sigmas[] = {0.0, 45.0, 89.99, 90.0};
    const double thetas[] = {0.0, 1e-9, 90.0, 179.999, 180.0};
    for (size_t s = 0; s < 4; ++s)
        for (size_t t = 0; t < 5; ++t) {
            double rgb[3];
            sunlit_brdf_evaluate_angles(brdf, sigmas[s], thetas[t], 0.0, rgb);
            CHECK(!isnan(rgb[0]) && rgb[0] >= 0.0 && rgb[0] <= value);
            double wi[3], wo[3];
            sunlit_brdf_angles_to_directions(sigmas[s], thetas[t], 0.0, wi, wo);
            CHECK(all_finite(wi, 3) && all_finite(wo, 3));
        }
    for (size_t s = 0; s < 4; ++s) {
        double wi[3], wo[3], pdf = -1.0, rgb[3];
        sunlit_brdf_angles_to_directions(sigmas[s], 0.0, 0.0, wi, wo);
        const double u[][2] = {{0.0, 0.0}, {0.5, 0.5}, {0.999999, 0.999999}};
        for (int k = 0; k < 3; ++k) {
            status = sunlit_brdf_sample(brdf, wi, u[k][0], u[k][1], wo, &pdf, rgb);
            CHECK(status == SUNLIT_OK);
            /* A black table has nothing to importance-sample: the
             * sampler still returns a direction with a finite density
             * (or 0), never NaN. */
            CHECK(all_finite(wo, 3) && isfinite(pdf) && pdf >= 0.0);
            CHECK(!isnan(rgb[0]) && !isnan(rgb[1]) && !isnan(rgb[2]));
            double again = -1.0;
            CHECK_OK(sunlit_brdf_pdf(brdf, wi, wo, &again));
            CHECK(isfinite(again) && again >= 0.0);
        }
        double albedo[3];
        status = sunlit_brdf_albedo(brdf, sigmas[s], albedo);
        if (status == SUNLIT_OK)
            CHECK(!isnan(albedo[0]) && albedo[0] >= 0.0);
        else
            CHECK_CLEAR_ERROR(status);
        if (value == 0.0 && status == SUNLIT_OK)
            CHECK(albedo[0] == 0.0);
    }
    sunlit_brdf_destroy(brdf);
}

static void test_brdf_extremes(void)
{
    test_brdf_values(0.0);
    test_brdf_values(SUNLIT_BRDF_MAX_VALUE);
    /* Past the largest value (DBL_MAX overflowed the sampler's sums and
     * the interpolation, giving NaN): refused, and the table keeps its
     * values. */
    {
        double sigma[2] = {0, 90}, theta[2] = {0, 180}, phi[1] = {0};
        sunlit_brdf *brdf = NULL;
        CHECK_OK(sunlit_brdf_create(2, sigma, 2, theta, 1, phi, &brdf));
        const double huge[] = {SUNLIT_BRDF_MAX_VALUE * 1.000001, 1e300, DBL_MAX};
        for (int i = 0; i < 3; ++i) {
            double values[12];
            for (int k = 0; k < 12; ++k)
                values[k] = huge[i];
            CHECK_STATUS(sunlit_brdf_set_values(brdf, values, 12), SUNLIT_ERROR_INVALID_ARGUMENT);
            const double one[3] = {huge[i], 0, 0};
            CHECK_STATUS(sunlit_brdf_set_value(brdf, 0, 0, 0, one), SUNLIT_ERROR_INVALID_ARGUMENT);
        }
        double rgb[3] = {-1, -1, -1};
        sunlit_brdf_evaluate_angles(brdf, 30.0, 10.0, 0.0, rgb);
        CHECK(rgb[0] == 0.0 && rgb[1] == 0.0 && rgb[2] == 0.0);
        sunlit_brdf_destroy(brdf);
    }
    /* Values that are not finite or are negative: refused. */
    double sigma[2] = {0, 90}, theta[2] = {0, 180}, phi[1] = {0};
    sunlit_brdf *brdf = NULL;
    CHECK_OK(sunlit_brdf_create(2, sigma, 2, theta, 1, phi, &brdf));
    const double bad[][3] = {{NAN, 0, 0}, {INFINITY, 0, 0}, {-1e-300, 0, 0}};
    for (int i = 0; i < 3; ++i)
        CHECK_CLEAR_ERROR(sunlit_brdf_set_value(brdf, 0, 0, 0, bad[i]));
    sunlit_brdf_destroy(brdf);
}

int main(void)
{
    test_maps();
    test_one_lit_pixel();
    test_detect_bounds();
    test_solar();
    test_skies();
    test_brdf_extremes();
    return check_report("test_extremes");
}
