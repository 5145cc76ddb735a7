/*
 * test_correct.c — the sun corrections (module correct; paper section 4).
 *
 * Round trip: a CIE type 12 sky with the sun of a known place and time is
 * rendered in cd/m^2 (module sky), its sun is scaled down by 8 the way real
 * HDRIs underestimate it (residual + sources / 8), and both corrections
 * must bring the sun's E_n back to the model's E_dn within 2 %, the fit the
 * time within 2 minutes and the HDRI azimuth within 0.2 deg.
 *
 * Extremes of the sun fit, with no map: polar night and day, a sun too high
 * for the date, the zenith (azimuth undefined), a sun below the horizon,
 * the date line, a leap day, a fitted time on another date, the poles; and
 * of the calibration: a sky pixel at the horizon or next to the sun, a
 * model sun below the horizon, CIE Z_s = 0 and 90 deg. Every answer is
 * finite or a clear error.
 */
#include "check.h"

#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static double wrap_deg(double a)
{
    a = fmod(a, 360.0);
    return a > 180.0 ? a - 360.0 : (a <= -180.0 ? a + 360.0 : a);
}

static int all_finite(const double *values, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(values[i]))
            return 0;
    return 1;
}

static int fit_finite(const sunlit_sun_fit *f)
{
    double v[] = {f->julian_day,           f->time_shift_minutes,
                  f->hdri_azimuth_deg,     f->model_elevation_deg,
                  f->model_azimuth_deg,    f->detected_elevation_deg,
                  f->detected_azimuth_image_deg, f->detected_azimuth_world_deg,
                  f->residual_deg,         f->residual_before_deg,
                  f->window_max_elevation_deg, f->window_min_elevation_deg};
    return all_finite(v, (int)(sizeof v / sizeof v[0]));
}

static sunlit_datetime make_time(int y, int mo, int d, int h, int mi, double s, double offset)
{
    sunlit_datetime t = {sizeof(sunlit_datetime), y, mo, d, h, mi, s, offset};
    return t;
}

/* The model sun at `time` for `solar`, seen in a panorama of HDRI azimuth
 * theta: image azimuth = world azimuth - theta. */
static void model_sun_image(const sunlit_solar_params *solar, const sunlit_datetime *time,
                            double theta, double dir[3], sunlit_sun_position *pos)
{
    sunlit_sun_position p;
    sunlit_sun_position_init(&p);
    CHECK_OK(sunlit_sun_position_compute(solar, time, &p));
    sunlit_elevation_azimuth_to_direction(p.elevation_deg, p.azimuth_deg - theta, dir);
    if (pos)
        *pos = p;
}

/* The fit's three inputs, which the API takes as separate arguments (no
 * public struct nests another). */
typedef struct fit_case {
    sunlit_solar_params solar;
    sunlit_datetime time;
    sunlit_sun_fit_params fit;
} fit_case;

static void fit_case_init(fit_case *c)
{
    sunlit_solar_params_init(&c->solar);
    sunlit_datetime_init(&c->time);
    sunlit_sun_fit_params_init(&c->fit);
}

static sunlit_status fit_sun(const fit_case *c, const double dir[3], sunlit_sun_fit *f)
{
    return sunlit_correct_fit_sun(&c->solar, &c->time, &c->fit, dir, f);
}

/* The fitted instant on the given clock, as the header says to get it. */
static sunlit_datetime fitted_time(const sunlit_sun_fit *f, const fit_case *c)
{
    sunlit_datetime t;
    sunlit_datetime_init(&t);
    CHECK_OK(sunlit_datetime_from_julian_day(f->julian_day, c->time.utc_offset_hours, &t));
    return t;
}

/* Minutes from `b` to the fitted instant. */
static double fit_minutes_from(const sunlit_sun_fit *f, const sunlit_datetime *b)
{
    double jb = 0;
    sunlit_datetime_to_julian_day(b, &jb);
    return (f->julian_day - jb) * 1440.0;
}

/* ---- the sun fit without a map ------------------------------------------ */

static void test_fit_recovers_time_and_azimuth(void)
{
    fit_case p;
    fit_case_init(&p);
    p.solar.latitude_deg = 48.8566;
    p.solar.longitude_deg = 2.3522;
    sunlit_datetime truth = make_time(2025, 5, 14, 9, 12, 30, 2.0);
    double dir[3];
    model_sun_image(&p.solar, &truth, 40.0, dir, NULL);
    p.time = make_time(2025, 5, 14, 10, 12, 30, 2.0); /* an hour late */
    p.fit.hdri_azimuth_deg = 25.0;                        /* 15 deg off */
    p.fit.fit_time = p.fit.fit_azimuth = 1;
    sunlit_sun_fit f;
    sunlit_sun_fit_init(&f);
    CHECK_OK(fit_sun(&p, dir, &f));
    CHECK_NEAR(fit_minutes_from(&f, &truth), 0.0, 0.01);
    CHECK_NEAR(f.hdri_azimuth_deg, 40.0, 1e-4);
    CHECK_NEAR(f.residual_deg, 0.0, 1e-4);
    CHECK_NEAR(f.time_shift_minutes, -60.0, 0.01);
    CHECK(f.residual_before_deg > 5.0);
    CHECK(f.day_shift == 0);
    CHECK(f.azimuth_defined);
    CHECK(f.solutions >= 2); /* morning and afternoon */
    CHECK(fit_finite(&f));

    /* Without the fit: the residual of a pure rotation error, analytic:
     * cos(gamma) = sin^2 e + cos^2 e cos(delta). */
    p.time = truth;
    p.fit.fit_time = p.fit.fit_azimuth = 0;
    p.fit.hdri_azimuth_deg = 50.0;
    CHECK_OK(fit_sun(&p, dir, &f));
    double e = f.detected_elevation_deg * DEG;
    double expected = acos(sin(e) * sin(e) + cos(e) * cos(e) * cos(10.0 * DEG)) / DEG;
    CHECK_NEAR(f.residual_deg, expected, 1e-6);
    CHECK_NEAR(f.residual_before_deg, expected, 1e-6);
    CHECK_NEAR(f.hdri_azimuth_deg, 50.0, 1e-12);

    /* The afternoon root when the given time is nearer the afternoon. */
    sunlit_datetime afternoon = make_time(2025, 5, 14, 18, 0, 0, 2.0);
    model_sun_image(&p.solar, &afternoon, 0.0, dir, NULL);
    p.time = make_time(2025, 5, 14, 16, 0, 0, 2.0);
    p.fit.fit_time = p.fit.fit_azimuth = 1;
    CHECK_OK(fit_sun(&p, dir, &f));
    CHECK_NEAR(fit_minutes_from(&f, &afternoon), 0.0, 0.01);
}

static void test_fit_polar_night_and_day(void)
{
    fit_case p;
    fit_case_init(&p);
    p.solar.latitude_deg = 78.22; /* Longyearbyen */
    p.solar.longitude_deg = 15.65;
    p.fit.fit_time = p.fit.fit_azimuth = 1;
    double dir[3];
    sunlit_elevation_azimuth_to_direction(5.0, 180.0, dir);
    sunlit_sun_fit f;
    sunlit_sun_fit_init(&f);
    memset(&f, 0x5a, sizeof f);

    f.size = sizeof f;
    sunlit_sun_fit before = f;
    p.time = make_time(2024, 12, 21, 12, 0, 0, 1.0);
    CHECK_STATUS(fit_sun(&p, dir, &f), SUNLIT_ERROR_NO_SOLUTION);
    CHECK(strstr(sunlit_last_error(), "polar night") != NULL);
    CHECK(strstr(sunlit_last_error(), "highest") != NULL);
    CHECK(memcmp(&f, &before, sizeof f) == 0); /* untouched on failure */

    /* Midnight sun: the elevation stays above the horizon; a sun detected at
     * the elevation of 03:00 is found at 03:00, not at the evening root. */
    sunlit_datetime truth = make_time(2024, 6, 21, 3, 0, 0, 1.0);
    model_sun_image(&p.solar, &truth, 0.0, dir, NULL);
    p.time = make_time(2024, 6, 21, 1, 30, 0, 1.0);
    CHECK_OK(fit_sun(&p, dir, &f));
    CHECK(fit_finite(&f));
    CHECK(f.window_min_elevation_deg > 0.0);
    CHECK_NEAR(fit_minutes_from(&f, &truth), 0.0, 0.05);
    CHECK_NEAR(f.residual_deg, 0.0, 1e-3);

    /* The lowest point of the midnight sun, detected 0.2 deg lower still:
     * within the tolerance, matched at the lowest point, finite. */
    sunlit_elevation_azimuth_to_direction(f.window_min_elevation_deg - 0.2, 0.0, dir);
    CHECK_OK(fit_sun(&p, dir, &f));
    CHECK(fit_finite(&f));
    CHECK_NEAR(f.residual_deg, 0.2, 0.01);
}

static void test_fit_too_high_and_zenith(void)
{
    fit_case p;
    fit_case_init(&p);
    p.solar.latitude_deg = 52.52;
    p.solar.longitude_deg = 13.40;
    p.time = make_time(2024, 12, 21, 12, 0, 0, 1.0);
    p.fit.fit_time = p.fit.fit_azimuth = 1;
    double dir[3];
    sunlit_elevation_azimuth_to_direction(60.0, 180.0, dir);
    sunlit_sun_fit f;
    sunlit_sun_fit_init(&f);
    CHECK_STATUS(fit_sun(&p, dir, &f), SUNLIT_ERROR_NO_SOLUTION);
    /* Berlin's highest winter-solstice sun: 90 - 52.52 - 23.44 = 14.0 deg. */
    CHECK(strstr(sunlit_last_error(), "highest 14.") != NULL);

    /* The sun straight overhead on the Tropic of Cancer at the June
     * solstice's local noon: no azimuth, the given rotation is kept. */
    p.solar.latitude_deg = 23.44;
    p.solar.longitude_deg = 0.0;
    p.time = make_time(2024, 6, 20, 11, 0, 0, 0.0);
    p.fit.hdri_azimuth_deg = 33.0;
    double up[3] = {0.0, 0.0, 1.0};
    CHECK_OK(fit_sun(&p, up, &f));
    CHECK(fit_finite(&f));
    CHECK(!f.azimuth_defined);
    CHECK_NEAR(f.hdri_azimuth_deg, 33.0, 1e-12);
    CHECK(f.window_max_elevation_deg > 89.5);
    CHECK_NEAR(f.residual_deg, 90.0 - f.model_elevation_deg, 1e-6);
    CHECK(f.residual_deg < 0.5);

    /* A sun detected below the horizon (e.g. a refracted sunset sun): the
     * evening root, finite. */
    sunlit_elevation_azimuth_to_direction(-2.0, 290.0, dir);
    p.time = make_time(2024, 6, 20, 19, 0, 0, 0.0);
    CHECK_OK(fit_sun(&p, dir, &f));
    CHECK(fit_finite(&f));
    CHECK_NEAR(f.model_elevation_deg, -2.0, 1e-4);
    sunlit_datetime ft = fitted_time(&f, &p);
    CHECK(ft.hour >= 18 && ft.hour <= 20);
}

static void test_fit_date_line_and_leap_day(void)
{
    fit_case p;
    fit_case_init(&p);
    /* The clock 12 h behind UTC at longitude 0: local midnight is solar
     * noon, so a morning sun (11:20 UTC, 2024-02-29) is found on the leap
     * day when the given time is 00:10 on 1 March. */
    p.solar.latitude_deg = 45.0;
    p.solar.longitude_deg = 0.0;
    sunlit_datetime truth = make_time(2024, 2, 29, 23, 20, 0, -12.0);
    double dir[3];
    model_sun_image(&p.solar, &truth, 0.0, dir, NULL);
    p.time = make_time(2024, 3, 1, 0, 10, 0, -12.0);
    p.fit.fit_time = p.fit.fit_azimuth = 1;
    sunlit_sun_fit f;
    sunlit_sun_fit_init(&f);
    CHECK_OK(fit_sun(&p, dir, &f));
    CHECK(fit_finite(&f));
    CHECK(f.day_shift == -1);
    sunlit_datetime ft = fitted_time(&f, &p);
    CHECK(ft.month == 2 && ft.day == 29 && ft.year == 2024);
    CHECK_NEAR(fit_minutes_from(&f, &truth), 0.0, 0.02);
    CHECK_NEAR(f.time_shift_minutes, -50.0, 0.02);

    /* The date line: 179.9 E on UTC+12 and 179.9 W on UTC-12 see the same
     * sun at the same clock time one date apart; the fits agree to the
     * 0.2 deg of longitude between them (48 s of time: 179.9 W lies 0.2 deg
     * east of 179.9 E, so it sees the morning sun that much earlier). */
    p.solar.latitude_deg = -17.7;
    p.solar.longitude_deg = 179.9;
    truth = make_time(2024, 3, 1, 9, 30, 0, 12.0);
    model_sun_image(&p.solar, &truth, 0.0, dir, NULL);
    p.time = make_time(2024, 3, 1, 10, 0, 0, 12.0);
    sunlit_sun_fit east, west;
    sunlit_sun_fit_init(&east);
    sunlit_sun_fit_init(&west);
    CHECK_OK(fit_sun(&p, dir, &east));
    p.solar.longitude_deg = -179.9;
    p.time = make_time(2024, 2, 29, 10, 0, 0, -12.0);
    CHECK_OK(fit_sun(&p, dir, &west));
    CHECK(fit_finite(&east) && fit_finite(&west));
    CHECK_NEAR(fit_minutes_from(&east, &truth), 0.0, 0.02);
    /* west's clock is -12 h: fitted_time reads p.time's offset, set for west. */
    sunlit_datetime west_time = fitted_time(&west, &p);
    p.time.utc_offset_hours = 12.0;
    sunlit_datetime east_time = fitted_time(&east, &p);
    CHECK(west_time.day == 29 && west_time.month == 2);
    CHECK_NEAR((west.julian_day - east.julian_day) * 1440.0, -0.8, 0.1);
    CHECK_NEAR(east_time.hour * 60 + east_time.minute + east_time.second / 60,
               west_time.hour * 60 + west_time.minute + west_time.second / 60 + 0.8, 0.1);
    CHECK_NEAR(wrap_deg(east.hdri_azimuth_deg - west.hdri_azimuth_deg), 0.0, 0.01);
}

static void test_fit_poles_and_bad_input(void)
{
    fit_case p;
    fit_case_init(&p);
    p.fit.fit_time = p.fit.fit_azimuth = 1;
    double dir[3];
    sunlit_sun_fit f;
    sunlit_sun_fit_init(&f);
    /* At the North Pole in June the sun circles at about 23.4 deg: any
     * answer must be finite, or no solution. */
    p.solar.latitude_deg = 90.0;
    p.time = make_time(2024, 6, 21, 12, 0, 0, 0.0);
    sunlit_elevation_azimuth_to_direction(23.4, 100.0, dir);
    sunlit_status s = fit_sun(&p, dir, &f);
    CHECK(s == SUNLIT_OK || s == SUNLIT_ERROR_NO_SOLUTION);
    if (s == SUNLIT_OK)
        CHECK(fit_finite(&f) && f.residual_deg < 0.6);
    p.solar.latitude_deg = -90.0;
    s = fit_sun(&p, dir, &f);
    CHECK(s == SUNLIT_ERROR_NO_SOLUTION); /* the South Pole's polar night */

    double zero[3] = {0, 0, 0}, nan_dir[3] = {NAN, 0, 1};
    p.solar.latitude_deg = 40.0;
    CHECK_STATUS(fit_sun(&p, zero, &f), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(fit_sun(&p, nan_dir, &f), SUNLIT_ERROR_INVALID_ARGUMENT);
    p.fit.window_hours = 0.0;
    CHECK_STATUS(fit_sun(&p, dir, &f), SUNLIT_ERROR_INVALID_ARGUMENT);
    p.fit.window_hours = 12.0;
    p.time.month = 13;
    CHECK_STATUS(fit_sun(&p, dir, &f), SUNLIT_ERROR_INVALID_ARGUMENT);
    p.time = make_time(2023, 2, 29, 12, 0, 0, 0.0); /* not a leap year */
    CHECK_STATUS(fit_sun(&p, dir, &f), SUNLIT_ERROR_INVALID_ARGUMENT);
}

/* ---- maps ----------------------------------------------------------------- */

/* The place and instant of the round trip: Denver, a June morning. */
static void round_trip_truth(sunlit_solar_params *solar, sunlit_datetime *truth,
                             sunlit_sun_position *pos)
{
    sunlit_solar_params_init(solar);
    solar->latitude_deg = 39.742476;
    solar->longitude_deg = -105.1786;
    *truth = make_time(2024, 6, 21, 8, 40, 0, -6.0);
    CHECK_OK(sunlit_sun_position_compute(solar, truth, pos));
}

#define ROUND_TRIP_DAY 173 /* 2024-06-21 in a leap year */
#define ROUND_TRIP_THETA 30.0

/* map = residual + sources / 8, the detected sun's energy underestimated
 * eight times, as in real HDRIs (the paper's 8916 vs 70060 lx). */
static sunlit_image *underestimate(const sunlit_image *map, double factor)
{
    sunlit_extraction *ex = NULL;
    sunlit_image *residual = NULL, *out = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK_OK(sunlit_extraction_residual(ex, map, &residual));
    CHECK_OK(sunlit_image_clone(map, &out));
    if (!residual || !out)
        return NULL;
    int w = sunlit_image_width(map), h = sunlit_image_height(map);
    const float *m = sunlit_image_pixels(map), *r = sunlit_image_pixels(residual);
    float *o = sunlit_image_pixels_mutable(out);
    for (size_t i = 0; i < (size_t)w * h * 3; ++i)
        o[i] = (float)(r[i] + (m[i] - r[i]) / factor);
    sunlit_image_destroy(residual);
    sunlit_extraction_destroy(ex);
    return out;
}

static sunlit_image *render(int type, double elevation, double azimuth, double theta, int day,
                            sunlit_daylight *daylight)
{
    sunlit_sky_render_params rp;
    sunlit_sky_render_params_init(&rp);
    rp.width = 1024;
    rp.cie_type = type;
    rp.sun_elevation_deg = elevation;
    rp.sun_azimuth_deg = azimuth;
    rp.hdri_rotation_deg = theta;
    rp.day_of_year = day;
    rp.supersampling = 2;
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_sky_render(&rp, &map, NULL, daylight));
    return map;
}

static void test_round_trip(void)
{
    sunlit_solar_params solar;
    sunlit_datetime truth;
    sunlit_datetime_init(&truth);
    sunlit_sun_position pos;
    sunlit_sun_position_init(&pos);
    round_trip_truth(&solar, &truth, &pos);
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    sunlit_image *full = render(12, pos.elevation_deg, pos.azimuth_deg, ROUND_TRIP_THETA,
                                ROUND_TRIP_DAY, &daylight);
    sunlit_image *map = full ? underestimate(full, 8.0) : NULL;
    if (!map)
        return;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    if (!ex)
        return;
    double e_dn = daylight.e_direct_normal_lx;
    printf("round trip: sun at %.3f deg elevation, %.3f deg azimuth; E_dn %.1f lx, E_kh %.1f lx\n",
           pos.elevation_deg, pos.azimuth_deg, e_dn, daylight.e_sky_horizontal_lx);

    /* Compensation with the IES ratio the sky was rendered with. */
    sunlit_compensation_params cp;
    sunlit_compensation_params_init(&cp);
    cp.ratio_mode = SUNLIT_RATIO_IES;
    cp.day_of_year = ROUND_TRIP_DAY;
    sunlit_compensation c;
    sunlit_compensation_init(&c);
    CHECK_OK(sunlit_correct_compensate(map, ex, &cp, &c));
    printf("compensation: measured %.1f lx, corrected %.1f lx, scale %.4f, IES ratio %.4f\n",
           c.sun_flux_measured_lx, c.sun_flux_corrected_lx, c.scale, c.ies_ratio);
    CHECK_REL(c.sun_flux_measured_lx, e_dn / 8.0, 0.02);
    CHECK_REL(c.sun_flux_corrected_lx, e_dn, 0.02);
    CHECK_REL(c.scale, 8.0, 0.02);
    CHECK(!c.already_met);
    /* The rendered map is in cd/m^2 (nits set by the renderer): the sun is
     * checked against E_xn, and nothing is wrong with this one. */
    /* Detection may take the sun divided by 8 (two equal pixels at the
     * map's maximum, 1/8 of a real sun's contrast) for a clipped one; that
     * flag aside, nothing is wrong with this map. */
    CHECK((c.warnings & ~(unsigned)SUNLIT_CORRECT_WARN_CLIPPED_SUN) == 0);
    CHECK(c.open_sky_fraction > 0.95);
    /* 127.5 klx x (r0/r)^2, 0.967 at aphelion to 1.034 at perihelion. */
    CHECK(c.extraterrestrial_lx > 123200.0 && c.extraterrestrial_lx < 131900.0);
    printf("compensation warnings %#x, open sky %.3f\n", c.warnings, c.open_sky_fraction);
    CHECK_REL(c.ies_ratio, daylight.ratio, 0.01);
    CHECK_REL(c.sun_illuminance_h_corrected_lx, daylight.e_direct_horizontal_lx, 0.02);
    /* The fixed ratio: sources_h = 4 sky_h exactly. */
    cp.ratio_mode = SUNLIT_RATIO_FIXED;
    CHECK_OK(sunlit_correct_compensate(map, ex, &cp, &c));
    CHECK_REL(c.sources_illuminance_h_corrected_lx, 4.0 * c.sky_illuminance_h_lx, 1e-12);
    CHECK_REL(c.target_ratio, 4.0, 0);

    /* The corrected lights. */
    int n = 0;
    CHECK_OK(sunlit_correct_scaled_sources(ex, c.scale, NULL, 0, &n));
    CHECK(n == sunlit_extraction_source_count(ex));
    sunlit_source scaled[16], original;
    for (int init_ = 0; init_ < (int)(sizeof scaled / sizeof scaled[0]); ++init_)
        sunlit_source_init(&scaled[init_]);
    sunlit_source_init(&original);
    CHECK_OK(sunlit_correct_scaled_sources(ex, c.scale, scaled, 16, &n));
    CHECK_OK(sunlit_extraction_source(ex, 0, &original));
    CHECK_REL(scaled[0].illuminance_normal_lx, c.scale * original.illuminance_normal_lx, 1e-12);
    CHECK_REL(scaled[0].irradiance_rgb[1], c.scale * original.irradiance_rgb[1], 1e-12);
    CHECK(scaled[0].direction[2] == original.direction[2]);

    /* Reconstruction: an hour late and 7 deg off in azimuth, fitted. */
    sunlit_reconstruction_params rp;
    sunlit_reconstruction_params_init(&rp);
    fit_case fc;
    fit_case_init(&fc);
    fc.solar = solar;
    fc.time = make_time(2024, 6, 21, 9, 40, 0, -6.0);
    fc.fit.hdri_azimuth_deg = ROUND_TRIP_THETA + 7.0;
    fc.fit.fit_time = fc.fit.fit_azimuth = 1;
    sunlit_sun_fit rfit;
    sunlit_sun_fit_init(&rfit);
    /* Open sky 90 deg of azimuth from the sun, 40 deg up (image frame). */
    double sky[3];
    sunlit_elevation_azimuth_to_direction(40.0, pos.azimuth_deg - ROUND_TRIP_THETA + 90.0, sky);
    sunlit_equirect_uv(sky, &rp.sky_u, &rp.sky_v);
    rp.cie_type = 12;
    sunlit_reconstruction r;
    sunlit_reconstruction_init(&r);
    CHECK_OK(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL));
    printf("reconstruction: time shift %.3f min (truth -60), azimuth %.4f (truth %.1f), "
           "residual %.4f deg, nits/unit %.5f, measured %.1f lx, corrected %.1f lx\n",
           rfit.time_shift_minutes, rfit.hdri_azimuth_deg, ROUND_TRIP_THETA,
           rfit.residual_deg, r.nits_per_unit, r.sun_flux_measured_lx,
           r.sun_flux_corrected_lx);
    CHECK_NEAR(fit_minutes_from(&rfit, &truth), 0.0, 2.0);
    CHECK_NEAR(rfit.hdri_azimuth_deg, ROUND_TRIP_THETA, 0.2);
    CHECK(rfit.residual_deg < 0.1);
    CHECK_REL(r.nits_per_unit, 1.0, 0.02);
    CHECK_REL(r.sun_flux_corrected_lx, e_dn, 0.02);
    CHECK_REL(r.sun_flux_measured_lx, e_dn / 8.0, 0.02);
    CHECK_REL(r.scale, 8.0, 0.03);
    CHECK(r.day_of_year == ROUND_TRIP_DAY);
    CHECK_REL(r.sky_illuminance_h_model_lx, daylight.e_sky_horizontal_lx, 0.01);
    CHECK_REL(r.sky_illuminance_h_measured_lx, daylight.e_sky_horizontal_lx, 0.03);

    /* The best type, and the best suggested pixel, reconstruct as well. */
    rp.cie_type = 0;
    rp.sky_u = rp.sky_v = -1.0;
    CHECK_OK(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL));
    printf("auto: type %d (rms %.4f), pixel (%.3f, %.3f), nits/unit %.5f\n", r.cie_type,
           r.cie_rms_log_error, r.sky_u, r.sky_v, r.nits_per_unit);
    CHECK(r.cie_type == 12);
    /* Open sky, a calibration within bounds: no warning but the clip flag
     * (see compensation above). */
    printf("reconstruction warnings %#x, clipped %d, scale %g model %g\n", r.warnings, r.sun_clipped, r.scale, r.scale_model);
    /* The given time and azimuth put the model sun far from the detected
     * one, which the fit put right: said, not hidden. */
    CHECK((r.warnings & ~(unsigned)(SUNLIT_CORRECT_WARN_CLIPPED_SUN |
                                    SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH)) == 0);
    CHECK(r.warnings & SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH);
    CHECK_NEAR(r.sun_position_mismatch_deg, rfit.residual_before_deg, 1e-12);
    CHECK(r.sun_position_mismatch_deg > SUNLIT_CORRECT_SUN_MISMATCH_DEG);
    CHECK(r.scene_kind == SUNLIT_SCENE_DAYLIGHT_SUN);
    CHECK(r.open_sky_fraction > 0.95);
    CHECK(r.scale == r.scale_model); /* scaled up: nothing held back */
    CHECK(r.sky_pixel_log_error < 0.05 && r.sky_pixel_texture < 0.05);
    CHECK_REL(r.nits_per_unit, 1.0, 0.02);
    CHECK(r.sky_sun_distance_deg >= 30.0 && r.sky_elevation_deg >= 10.0);

    /* A map calibrated in other units (x 1000 per nit): nits_per_unit
     * follows, the fluxes do not move. */
    sunlit_image *scaled_map = NULL;
    CHECK_OK(sunlit_image_clone(map, &scaled_map));
    float *px = sunlit_image_pixels_mutable(scaled_map);
    for (size_t i = 0; i < 1024 * 512 * 3; ++i)
        px[i] *= 1000.0f;
    sunlit_extraction *ex2 = NULL;
    CHECK_OK(sunlit_detect(scaled_map, NULL, &ex2));
    sunlit_reconstruction r2;
    sunlit_reconstruction_init(&r2);
    rp.cie_type = 12;
    sunlit_equirect_uv(sky, &rp.sky_u, &rp.sky_v);
    CHECK_OK(sunlit_correct_reconstruct(scaled_map, ex2, &fc.solar, &fc.time, &fc.fit, &rp, &r2, &rfit, NULL));
    CHECK_REL(r2.nits_per_unit, 1e-3, 0.02);
    CHECK_REL(r2.sun_flux_measured_lx, e_dn / 8.0, 0.02);
    sunlit_extraction_destroy(ex2);
    sunlit_image_destroy(scaled_map);

    /* The sky pixel at the horizon, next to the sun, outside the map. */
    sunlit_reconstruction untouched;
    sunlit_reconstruction_init(&untouched);
    memset(&untouched, 0x33, sizeof untouched);

    untouched.size = sizeof untouched;
    untouched.size = sizeof untouched; /* a valid struct whose fields must not move */
    r = untouched;
    rp.sky_v = 0.5;
    CHECK_STATUS(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "horizon") != NULL);
    CHECK(memcmp(&r, &untouched, sizeof r) == 0);
    double near_sun[3];
    sunlit_elevation_azimuth_to_direction(pos.elevation_deg + 3.0,
                                          pos.azimuth_deg - ROUND_TRIP_THETA, near_sun);
    sunlit_equirect_uv(near_sun, &rp.sky_u, &rp.sky_v);
    CHECK_STATUS(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "from the sun") != NULL);
    /* ... but allowed when the caller lowers the minimum: finite. */
    rp.min_sun_distance_deg = 0.0;
    CHECK_OK(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL));
    CHECK(isfinite(r.nits_per_unit) && isfinite(r.scale) && r.scale > 0.0);
    rp.min_sun_distance_deg = 10.0;
    rp.sky_u = 1.5;
    CHECK_STATUS(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);

    /* A model sun below the horizon at the given time (no fit): no
     * daylight to calibrate with. */
    sunlit_equirect_uv(sky, &rp.sky_u, &rp.sky_v);
    fc.fit.fit_time = 0;
    fc.time = make_time(2024, 6, 21, 2, 0, 0, -6.0);
    CHECK_STATUS(sunlit_correct_reconstruct(map, ex, &fc.solar, &fc.time, &fc.fit, &rp, &r, &rfit, NULL), SUNLIT_ERROR_NO_SOLUTION);
    CHECK(strstr(sunlit_last_error(), "horizon") != NULL);

    /* The sun already strong enough: compensation never scales down. */
    sunlit_extraction_destroy(ex);
    ex = NULL;
    CHECK_OK(sunlit_detect(full, NULL, &ex));
    cp.ratio_mode = SUNLIT_RATIO_FIXED;
    cp.fixed_ratio = 0.5;
    CHECK_OK(sunlit_correct_compensate(full, ex, &cp, &c));
    CHECK(c.already_met && c.scale == 1.0);
    CHECK(c.sun_flux_corrected_lx == c.sun_flux_measured_lx);
    CHECK_REL(c.sun_flux_measured_lx, e_dn, 0.02);
    cp.fixed_ratio = -1.0;
    CHECK_STATUS(sunlit_correct_compensate(full, ex, &cp, &c), SUNLIT_ERROR_INVALID_ARGUMENT);

    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
    sunlit_image_destroy(full);
}

/* The sky type fit picks the type a map was rendered with, and stays
 * finite with the sun at the zenith (Z_s = 0) and at the horizon
 * (Z_s = 90 deg). */
static void test_sky_type_fit(void)
{
    static const int types[] = {1, 7, 12, 15};
    for (size_t k = 0; k < sizeof types / sizeof types[0]; ++k) {
        sunlit_image *map = render(types[k], 35.0, 120.0, 0.0, 0, NULL);
        sunlit_extraction *ex = NULL;
        CHECK_OK(sunlit_detect(map, NULL, &ex));
        sunlit_sky_type_fit fit;
        sunlit_sky_type_fit_init(&fit);
        CHECK_OK(sunlit_correct_fit_sky_type(map, ex, 35.0, 120.0, &fit));
        printf("type %2d rendered: best %2d, rms %.4f (type 12: %.4f), %lld pixels\n", types[k],
               fit.best_type, fit.rms_log_error[fit.best_type - 1], fit.rms_log_error[11],
               (long long)fit.pixels_used);
        CHECK(fit.best_type == types[k]);
        CHECK(fit.rms_log_error[types[k] - 1] < 0.02);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(map);
    }
    static const double elevations[] = {90.0, 0.0};
    for (size_t k = 0; k < 2; ++k) {
        /* A disc at 0.5 deg elevation so that the detector (upper
         * hemisphere) sees one; the fit is asked for Z_s exactly 0 / 90. */
        double drawn = elevations[k] > 45.0 ? 89.5 : 0.5;
        sunlit_image *map = render(12, drawn, 200.0, 0.0, 0, NULL);
        sunlit_extraction *ex = NULL;
        CHECK_OK(sunlit_detect(map, NULL, &ex));
        sunlit_sky_type_fit fit;
        sunlit_sky_type_fit_init(&fit);
        CHECK_OK(sunlit_correct_fit_sky_type(map, ex, elevations[k], 200.0, &fit));
        CHECK(all_finite(fit.rms_log_error, 15) && all_finite(fit.zenith_map_value, 15));
        CHECK(fit.best_type >= 1 && fit.best_type <= 15);
        sunlit_sky_pixel pixels[4];
        for (int init_ = 0; init_ < (int)(sizeof pixels / sizeof pixels[0]); ++init_)
            sunlit_sky_pixel_init(&pixels[init_]);
        int count = 0;
        CHECK_OK(sunlit_correct_suggest_sky_pixels(map, ex, 12, elevations[k], 200.0, NULL, 0,
                                                   &count));
        CHECK(count >= 1 && count <= SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS);
        CHECK_OK(sunlit_correct_suggest_sky_pixels(map, ex, 12, elevations[k], 200.0, pixels, 4,
                                                   &count));
        CHECK(count >= 1 && count <= 4);
        for (int i = 0; i < count; ++i) {
            CHECK(pixels[i].elevation_deg >= 10.0 && pixels[i].sun_distance_deg >= 30.0);
            CHECK(isfinite(pixels[i].score) && pixels[i].u >= 0 && pixels[i].u <= 1);
        }
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(map);
    }
}

/* A map with no source at all: both corrections say so. */
/* Every flag has a name and a sentence; anything else has neither. */
static void test_warning_names(void)
{
    const char *names[] = {"sun_above_extraterrestrial", "clipped_sun",
                           "clipped_not_scaled_down",    "poor_sky_fit",
                           "sky_pixel_not_open",         "sky_obstructed",
                           "corrected_above_extraterrestrial", "uncalibrated",
                           "not_daylight",               "no_sun_target",
                           "ratio_far_from_sky",         "sun_position_mismatch"};
    for (int bit = 0; bit < 12; ++bit) {
        sunlit_correction_warning flag = (sunlit_correction_warning)(1 << bit);
        const char *name = sunlit_correction_warning_name(flag);
        CHECK(name && !strcmp(name, names[bit]));
        const char *text = sunlit_correction_warning_text(flag);
        CHECK(text && strlen(text) > 20);
    }
    CHECK(sunlit_correction_warning_name((sunlit_correction_warning)(1 << 12)) == NULL);
    CHECK(sunlit_correction_warning_name((sunlit_correction_warning)3) == NULL);
    CHECK(sunlit_correction_warning_text((sunlit_correction_warning)0) == NULL);
}

static void test_no_source(void)
{
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(64, 32, NULL, &map));
    float *p = sunlit_image_pixels_mutable(map);
    for (int i = 0; i < 64 * 32 * 3; ++i)
        p[i] = 100.0f;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 0);
    sunlit_compensation c;
    sunlit_compensation_init(&c);
    CHECK_STATUS(sunlit_correct_compensate(map, ex, NULL, &c), SUNLIT_ERROR_NO_SOLUTION);
    sunlit_reconstruction_params rp;
    sunlit_reconstruction_params_init(&rp);
    sunlit_reconstruction r;
    sunlit_reconstruction_init(&r);
    sunlit_datetime noon;
    sunlit_datetime_init(&noon);
    CHECK_STATUS(sunlit_correct_reconstruct(map, ex, NULL, &noon, NULL, &rp, &r, NULL, NULL),
                 SUNLIT_ERROR_NO_SOLUTION);
    CHECK_STATUS(sunlit_correct_compensate(NULL, ex, NULL, &c), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

int main(void)
{
    test_fit_recovers_time_and_azimuth();
    test_fit_polar_night_and_day();
    test_fit_too_high_and_zenith();
    test_fit_date_line_and_leap_day();
    test_fit_poles_and_bad_input();
    test_round_trip();
    test_sky_type_fit();
    test_no_source();
    test_warning_names();
    return check_report("test_correct");
}
