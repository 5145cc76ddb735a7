/*
 * test_detect_lossy.c — detection and analysis on the defects of real,
 * lossily compressed maps (issue 7): suns made of pixels with a tiny
 * negative channel, a corrupted blue "sun", a sun of 3e38 over a sky of 1,
 * maps of unknown scale with an unclipped sun, the two radii of a source,
 * and maps with nothing valid in them. Each map is built with the property.
 */
#include "check.h"
#include "synthetic.h"

#include <string.h>

static sunlit_extraction *detect(const sunlit_image *map)
{
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    return ex;
}

static void set_pixel(sunlit_image *map, int x, int y, float r, float g, float b)
{
    float *p = sunlit_image_pixels_mutable(map) + ((size_t)y * sunlit_image_width(map) + x) * 3;
    p[0] = r;
    p[1] = g;
    p[2] = b;
}

static double luminance_d(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

/* The largest luminance the residual keeps within `radius_deg` of `dir`. */
static double residual_peak_near(const sunlit_extraction *ex, const sunlit_image *map,
                                 const double dir[3], double radius_deg)
{
    sunlit_image *residual = NULL;
    CHECK_OK(sunlit_extraction_residual(ex, map, &residual));
    if (!residual)
        return INFINITY;
    int w = sunlit_image_width(residual), h = sunlit_image_height(residual);
    const float *p = sunlit_image_pixels(residual);
    double peak = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double d[3];
            sunlit_equirect_direction((x + 0.5) / w, (y + 0.5) / h, d);
            if (syn_angle_deg(d, dir) > radius_deg)
                continue;
            double l = sunlit_luminance(p + ((size_t)y * w + x) * 3);
            if (!(l <= peak))
                peak = l; /* NaN counts as worst */
        }
    sunlit_image_destroy(residual);
    return peak;
}

/* A sun that is one pixel with one channel at -8e-7 and another at 15008
 * (what DWAB and cube-map conversions leave): it is found, its luminance
 * is the map's maximum, the pixel is counted as clamped, not negative. */
static void test_sun_of_one_clamped_pixel(void)
{
    sunlit_image *map = syn_uniform(1024, 512, 1.0f);
    set_pixel(map, 600, 140, 15008.0f, 1.0e3f, -8e-7f);
    double expected = 0.2126 * 15008.0 + 0.7152 * 1.0e3;
    sunlit_extraction *ex = detect(map);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.source_count == 1);
    CHECK(!(a.warnings & SUNLIT_WARN_NO_SOURCE));
    CHECK_REL(a.max_luminance, expected, 1e-6);
    CHECK(a.clamped_pixels == 1 && a.negative_pixels == 0);
    CHECK(a.warnings & SUNLIT_WARN_CLAMPED_CHANNELS);
    CHECK(!(a.warnings & SUNLIT_WARN_NEGATIVE_PIXELS));
    sunlit_source s;
    sunlit_source_init(&s);
    if (sunlit_extraction_source(ex, 0, &s) == SUNLIT_OK) {
        CHECK_REL(s.peak_luminance, expected, 1e-6);
        double dir[3];
        sunlit_equirect_direction(600.5 / 1024, 140.5 / 512, dir);
        CHECK(residual_peak_near(ex, map, dir, 2.0) <= 0.05 * s.peak_luminance);
    }
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* A sun of four pixels, two of them with a -8e-7 channel: the source takes
 * all four (their energy over the sky, clamped channels at 0), and no
 * residual pixel within 2 degrees keeps more than 5% of its peak. */
static void test_sun_of_four_pixels(void)
{
    const int w = 1024, h = 512;
    sunlit_image *map = syn_uniform(w, h, 1.0f);
    set_pixel(map, 300, 100, 15008.0f, 15008.0f, 15008.0f);
    set_pixel(map, 301, 100, 15008.0f, 15008.0f, -8e-7f);
    set_pixel(map, 300, 101, -8e-7f, 15008.0f, 15008.0f);
    set_pixel(map, 301, 101, 15008.0f, 15008.0f, 15008.0f);
    double dw0 = sunlit_equirect_pixel_solid_angle(w, h, 100);
    double dw1 = sunlit_equirect_pixel_solid_angle(w, h, 101);
    /* Excess over the sky of 1 in each channel. */
    double expected_g = 15007.0 * 2 * (dw0 + dw1);
    sunlit_extraction *ex = detect(map);
    CHECK(sunlit_extraction_source_count(ex) == 1);
    sunlit_source s;
    sunlit_source_init(&s);
    if (sunlit_extraction_source(ex, 0, &s) == SUNLIT_OK) {
        CHECK_REL(s.irradiance_rgb[1], expected_g, 1e-6);
        /* Red: three pixels of 15008 over the sky of 1, and one clamped to 0
         * whose fill is lowered to it (0): it gives nothing. */
        CHECK_REL(s.irradiance_rgb[0], 15007.0 * (2 * dw0 + dw1), 1e-6);
        CHECK_REL(s.irradiance_rgb[2], 15007.0 * (dw0 + 2 * dw1), 1e-6);
        double dir[3];
        sunlit_equirect_direction(301.0 / w, 101.0 / h, dir);
        double kept = residual_peak_near(ex, map, dir, 2.0);
        if (kept > 0.05 * s.peak_luminance)
            fprintf(stderr, "four-pixel sun: the residual keeps %g of a peak of %g\n", kept,
                    s.peak_luminance);
        CHECK(kept <= 0.05 * s.peak_luminance);
    }
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.clamped_pixels == 2 && a.negative_pixels == 0);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* Which pixels count: clamped below a luminance of 0, kept out at it.
 * (-1, 1, 1) has luminance 0.574: clamped to (0, 1, 1); (-5, 1, 1) has
 * -0.276: negative. A channel down to -10% of the largest is always
 * clamped, whatever the colour (blue largest, green negative). */
static void test_validity_rule(void)
{
    sunlit_image *map = syn_uniform(64, 32, 1.0f);
    set_pixel(map, 3, 20, -1.0f, 1.0f, 1.0f);
    set_pixel(map, 4, 20, -5.0f, 1.0f, 1.0f);
    set_pixel(map, 5, 20, 0.0f, -0.1f, 1.0f);
    set_pixel(map, 6, 20, NAN, 1.0f, 1.0f);
    sunlit_extraction *ex = detect(map);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.clamped_pixels == 2);
    CHECK(a.negative_pixels == 1);
    CHECK(a.nan_pixels == 1);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* The sky is summed from the residual itself: a uniform sky of 1 with one
 * pixel at 3e38, 1e20 or 1e16 has E_h = pi (it was 0 or 3.05 as the map's
 * total less the source's). */
static void test_sky_beside_huge_sun(void)
{
    const float suns[] = {3e38f, 1e20f, 1e16f};
    for (int i = 0; i < 3; ++i) {
        sunlit_image *map = syn_uniform(512, 256, 1.0f);
        set_pixel(map, 100, 60, suns[i], suns[i], suns[i]);
        sunlit_extraction *ex = detect(map);
        sunlit_analysis a;
        sunlit_analysis_init(&a);
        CHECK_OK(sunlit_analyze(map, ex, &a));
        CHECK(a.source_count == 1);
        if (fabs(a.sky_illuminance_h / SYN_PI - 1.0) > 1e-6)
            fprintf(stderr, "sun %g: sky E_h %.9g, expected pi\n", suns[i],
                    a.sky_illuminance_h);
        CHECK_REL(a.sky_illuminance_h, SYN_PI, 1e-6);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(map);
    }
}

/* A colour on the Planckian locus at temperature t (Krystek 1985 in CIE
 * 1960 uv), moved by duv along the normal, as Rec.709 RGB of luminance 1. */
static void locus_rgb(double t, double duv, double rgb[3])
{
    double u = (0.860117757 + 1.54118254e-4 * t + 1.28641212e-7 * t * t) /
               (1.0 + 8.42420235e-4 * t + 7.08145163e-7 * t * t);
    double v = (0.317398726 + 4.22806245e-5 * t + 4.20481691e-8 * t * t) /
               (1.0 - 2.89741816e-5 * t + 1.61456053e-7 * t * t);
    double t2 = t * 1.01;
    double u2 = (0.860117757 + 1.54118254e-4 * t2 + 1.28641212e-7 * t2 * t2) /
                (1.0 + 8.42420235e-4 * t2 + 7.08145163e-7 * t2 * t2);
    double v2 = (0.317398726 + 4.22806245e-5 * t2 + 4.20481691e-8 * t2 * t2) /
                (1.0 - 2.89741816e-5 * t2 + 1.61456053e-7 * t2 * t2);
    /* The normal pointing above the locus (towards green). */
    double du = u - u2, dv = v - v2, n = hypot(du, dv);
    u += -dv / n * duv;
    v += du / n * duv;
    double x = 3.0 * u / (2.0 * u - 8.0 * v + 4.0), y = 2.0 * v / (2.0 * u - 8.0 * v + 4.0);
    double X = x / y, Y = 1.0, Z = (1.0 - x - y) / y;
    rgb[0] = 3.2406 * X - 1.5372 * Y - 0.4986 * Z;
    rgb[1] = -0.9689 * X + 1.8758 * Y + 0.0415 * Z;
    rgb[2] = 0.0557 * X - 0.2040 * Y + 1.0570 * Z;
}

/* One disc of colour rgb (radiance scale l) at 30 degrees: its source. */
static int coloured_sun(const double rgb[3], double l, sunlit_source *s, unsigned *warnings)
{
    sunlit_image *map = syn_uniform(512, 256, 0.0f);
    float *p = sunlit_image_pixels_mutable(map);
    for (size_t i = 0; i < (size_t)512 * 256 * 3; ++i)
        p[i] = 0.5f;
    double dir[3];
    sunlit_elevation_azimuth_to_direction(30.0, 200.0, dir);
    sunlit_image *disc = syn_uniform(512, 256, 0.0f);
    syn_add_disc(disc, dir, 1.0 * SYN_DEG, l, 16);
    const float *d = sunlit_image_pixels(disc);
    for (size_t i = 0; i < (size_t)512 * 256; ++i)
        for (int k = 0; k < 3; ++k)
            p[i * 3 + k] += (float)(d[i * 3] * rgb[k]);
    sunlit_image_destroy(disc);
    sunlit_extraction *ex = detect(map);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    *warnings = a.warnings;
    int ok = sunlit_extraction_source(ex, 0, s) == SUNLIT_OK;
    CHECK(ok);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
    return ok;
}

/* The corrupted blue "sun" (RGB 0.136, 0.113, 3.63) is flagged, is not the
 * sun, and its lamp colour is the D65 white; daylight from a 1900 K sunset
 * to 20000 K sky light, and warm lamps down to 1000 K, are plausible and
 * keep their own colour; 0.08 off the locus is not plausible. */
static void test_colour_plausibility(void)
{
    sunlit_source s;
    sunlit_source_init(&s);
    unsigned warnings;
    const double blue[3] = {0.136, 0.113, 3.63};
    if (coloured_sun(blue, 1e4, &s, &warnings)) {
        CHECK(!s.colour_plausible);
        CHECK(!s.is_sun);
        CHECK(warnings & SUNLIT_WARN_IMPLAUSIBLE_COLOUR);
        CHECK(fabs(s.colour_duv) > 0.1);
        for (int k = 0; k < 3; ++k)
            CHECK_NEAR(s.daylight_rgb[k], 1.0, 1e-12);
        /* Its energy is kept whatever its colour. */
        double y = 0.2126 * blue[0] + 0.7152 * blue[1] + 0.0722 * blue[2];
        CHECK_REL(s.illuminance_normal_lx, 1e4 * y * syn_cap_solid_angle(SYN_DEG), 0.01);
    }
    const double temperatures[] = {1000.0, 1900.0, 3000.0, 5500.0, 10000.0, 20000.0};
    for (int i = 0; i < 6; ++i) {
        double rgb[3];
        locus_rgb(temperatures[i], 0.0, rgb);
        /* Keep to colours a Rec.709 file can hold. */
        for (int k = 0; k < 3; ++k)
            rgb[k] = fmax(rgb[k], 0.0);
        if (!coloured_sun(rgb, 1e4, &s, &warnings))
            continue;
        if (!s.colour_plausible || fabs(s.colour_duv) > 0.02)
            fprintf(stderr, "%g K: duv %g, plausible %d\n", temperatures[i], s.colour_duv,
                    s.colour_plausible);
        CHECK(s.colour_plausible && s.is_sun);
        CHECK(!(warnings & SUNLIT_WARN_IMPLAUSIBLE_COLOUR));
        double y = luminance_d(s.irradiance_rgb);
        for (int k = 0; k < 3; ++k)
            CHECK_NEAR(s.daylight_rgb[k], s.irradiance_rgb[k] / y, 1e-9);
        CHECK_NEAR(luminance_d(s.daylight_rgb), 1.0, 1e-9);
    }
    const double off[] = {0.08, -0.08};
    for (int i = 0; i < 2; ++i) {
        double rgb[3];
        locus_rgb(5000.0, off[i], rgb);
        if (!coloured_sun(rgb, 1e4, &s, &warnings))
            continue;
        CHECK(!s.colour_plausible);
        CHECK_NEAR(s.colour_duv, off[i], 0.01);
    }
}

/* Uncalibrated maps: an unclipped sun 1e5 times its sky at 40 degrees gets
 * needs_calibration, not low_range, and the scale it implies is E_dn(40)
 * over its illuminance in map units; at that scale the paper's verdict is
 * a visible sun. A clipped sun implies nothing. */
static void test_calibration_from_sun(void)
{
    sunlit_image *map = syn_uniform(1024, 512, 1.0f);
    float *ground = sunlit_image_pixels_mutable(map) + (size_t)1024 * 256 * 3;
    for (size_t i = 0; i < (size_t)1024 * 256 * 3; ++i)
        ground[i] = 0.02f;
    double dir[3];
    sunlit_elevation_azimuth_to_direction(40.0, 150.0, dir);
    syn_add_disc(map, dir, 0.2665 * SYN_DEG, 1e5, 48);
    sunlit_extraction *ex = detect(map);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.verdict == SUNLIT_VERDICT_NEEDS_CALIBRATION);
    CHECK(strcmp(sunlit_verdict_name(a.verdict), "needs_calibration") == 0);
    CHECK(!(a.warnings & SUNLIT_WARN_LOW_DYNAMIC_RANGE));
    CHECK(a.warnings & SUNLIT_WARN_NITS_ASSUMED);
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    CHECK_OK(sunlit_daylight_compute(40.0, 0, SUNLIT_SKY_CLEAR, &daylight));
    double e_map = 1e5 * syn_cap_solid_angle(0.2665 * SYN_DEG);
    CHECK_REL(a.implied_nits_per_unit, daylight.e_direct_normal_lx / e_map, 0.01);
    double implied = a.implied_nits_per_unit;
    sunlit_extraction_destroy(ex);

    CHECK_OK(sunlit_image_set_nits_per_unit(map, implied));
    ex = detect(map);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.verdict == SUNLIT_VERDICT_VISIBLE_SUN);
    CHECK_REL(a.implied_nits_per_unit, implied, 1e-12);
    sunlit_source s;
    sunlit_source_init(&s);
    CHECK_OK(sunlit_extraction_source(ex, 0, &s));
    CHECK_REL(s.illuminance_normal_lx, daylight.e_direct_normal_lx, 0.01);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);

    /* Clipped: a plateau at the ceiling, ~1000x its sky: no implied scale. */
    map = syn_uniform(1024, 512, 20.0f);
    for (int y = 150; y < 153; ++y)
        for (int x = 600; x < 603; ++x)
            set_pixel(map, x, y, 32000.0f, 32000.0f, 32000.0f);
    ex = detect(map);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.warnings & SUNLIT_WARN_CLIPPED_SOURCE);
    CHECK(a.implied_nits_per_unit == 0.0);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* Both radii: the sun (brightest, daylight colour, above the horizon)
 * casts the shadow of the true solar disc whatever its region; a lamp of 2
 * degrees casts its own measured core; both keep the region's energy. */
static void test_disc_and_region_radii(void)
{
    sunlit_image *map = syn_uniform(1024, 512, 1.0f);
    double sun_dir[3], lamp_dir[3];
    sunlit_elevation_azimuth_to_direction(35.0, 100.0, sun_dir);
    sunlit_elevation_azimuth_to_direction(20.0, 250.0, lamp_dir);
    syn_add_disc(map, sun_dir, 0.2665 * SYN_DEG, 2e6, 48);
    syn_add_disc(map, lamp_dir, 2.0 * SYN_DEG, 1e4, 16);
    sunlit_extraction *ex = detect(map);
    if (sunlit_extraction_source_count(ex) != 2)
        for (int i = 0; i < sunlit_extraction_source_count(ex); ++i) {
            sunlit_source s;
            sunlit_source_init(&s);
            CHECK_OK(sunlit_extraction_source(ex, i, &s));
            fprintf(stderr, "source %d: elevation %g azimuth %g E_n %g pixels %lld\n", i,
                    s.elevation_deg, s.azimuth_deg, s.illuminance_normal_lx,
                    (long long)s.pixels);
        }
    CHECK(sunlit_extraction_source_count(ex) == 2);
    sunlit_source sun, lamp;
    sunlit_source_init(&sun);
    sunlit_source_init(&lamp);
    if (sunlit_extraction_source(ex, 0, &sun) == SUNLIT_OK &&
        sunlit_extraction_source(ex, 1, &lamp) == SUNLIT_OK) {
        CHECK(sun.is_sun && !lamp.is_sun);
        CHECK_NEAR(sun.disc_radius_deg, 0.2666, 1e-9);
        CHECK(sun.region_radius_deg > sun.disc_radius_deg);
        CHECK(sun.angular_radius_deg == sun.region_radius_deg);
        CHECK_REL(sun.irradiance_rgb[1], 2e6 * syn_cap_solid_angle(0.2665 * SYN_DEG), 0.005);
        if (fabs(lamp.disc_radius_deg - 2.0) > 0.1)
            fprintf(stderr, "lamp: disc radius %g, region %g\n", lamp.disc_radius_deg,
                    lamp.region_radius_deg);
        CHECK_NEAR(lamp.disc_radius_deg, 2.0, 0.1);
        CHECK(lamp.region_radius_deg > lamp.disc_radius_deg);
        CHECK_REL(lamp.irradiance_rgb[1], 9999.0 * syn_cap_solid_angle(2.0 * SYN_DEG), 0.005);
    }
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);

    /* A brighter source below the horizon is not the sun; the daylight
     * one above it is. */
    map = syn_uniform(1024, 512, 1.0f);
    set_pixel(map, 700, 200, 5e5f, 5e5f, 5e5f); /* above */
    double low[3];
    sunlit_elevation_azimuth_to_direction(-3.0, 40.0, low);
    syn_add_disc(map, low, 3.5 * SYN_DEG, 1e5, 16); /* seeds above, centre below */
    ex = detect(map);
    int suns = 0;
    for (int i = 0; i < sunlit_extraction_source_count(ex); ++i) {
        sunlit_source s;
        sunlit_source_init(&s);
        CHECK_OK(sunlit_extraction_source(ex, i, &s));
        suns += s.is_sun;
        if (s.is_sun)
            CHECK(s.elevation_deg > 0.0);
        else
            CHECK(s.disc_radius_deg > 0.0 && s.disc_radius_deg <= s.region_radius_deg);
    }
    CHECK(suns == 1);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

int main(void)
{
    test_sun_of_one_clamped_pixel();
    test_sun_of_four_pixels();
    test_validity_rule();
    test_sky_beside_huge_sun();
    test_colour_plausibility();
    test_calibration_from_sun();
    test_disc_and_region_radii();
    return check_report("test_detect_lossy");
}
