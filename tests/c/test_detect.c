/*
 * test_detect.c — detection and analysis on synthetic panoramas whose
 * answers are known: discs of known radiance at the seam, the zenith and
 * the horizon, two suns, one sun over two pixels, energy conservation in
 * both fill modes, extreme values, invalid pixels and degenerate maps.
 */
#include "check.h"
#include "synthetic.h"

#include <string.h>

static const float sky_level = 1.0f;

/* Energy of original = energy of residual + sum of source irradiances. */
static void check_conservation(const sunlit_image *map, const sunlit_extraction *ex,
                               double tolerance)
{
    double original[3], residual[3];
    syn_energy(map, original);
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_extraction_residual(ex, map, &image));
    syn_energy(image, residual);
    sunlit_image_destroy(image);
    for (int s = 0; s < sunlit_extraction_source_count(ex); ++s) {
        sunlit_source src;
        sunlit_source_init(&src);
        CHECK_OK(sunlit_extraction_source(ex, s, &src));
        for (int k = 0; k < 3; ++k)
            residual[k] += src.irradiance_rgb[k];
    }
    for (int k = 0; k < 3; ++k)
        CHECK_REL(residual[k], original[k], tolerance);
}

/* A disc of radiance l (well above its sky, like a real sun) at (elevation,
 * azimuth): one source, its direction within 0.1 degree, its irradiance
 * (l - sky) * omega within 0.5%, energy conserved within 1e-5. */
static void check_disc(int width, double elevation, double azimuth, double radius_deg, double l,
                       sunlit_fill_mode fill, const char *what)
{
    int height = width / 2;
    sunlit_image *map = syn_uniform(width, height, sky_level);
    double dir[3];
    sunlit_elevation_azimuth_to_direction(elevation, azimuth, dir);
    syn_add_disc(map, dir, radius_deg * SYN_DEG, l, 48);
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    params.fill = fill;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, &params, &ex));
    if (!ex) {
        sunlit_image_destroy(map);
        return;
    }
    int count = sunlit_extraction_source_count(ex);
    if (count != 1)
        fprintf(stderr, "%s: %d sources\n", what, count);
    CHECK(count == 1);
    sunlit_source src;
    sunlit_source_init(&src);
    if (count >= 1 && sunlit_extraction_source(ex, 0, &src) == SUNLIT_OK) {
        double error = syn_angle_deg(src.direction, dir);
        if (error > 0.1)
            fprintf(stderr, "%s: direction off by %g deg\n", what, error);
        CHECK(error <= 0.1);
        double omega = syn_cap_solid_angle(radius_deg * SYN_DEG);
        /* Surround fill: the source is the disc's excess over the sky.
         * Zero fill (the paper's): the disc plus the sky under the region. */
        double expected = fill == SUNLIT_FILL_SURROUND
                              ? (l - 0.0) * omega
                              : l * omega + sky_level * src.solid_angle_sr;
        if (fabs(src.irradiance_rgb[1] / expected - 1.0) > 0.005)
            fprintf(stderr, "%s: irradiance %.8g, expected %.8g\n", what,
                    src.irradiance_rgb[1], expected);
        CHECK_REL(src.irradiance_rgb[1], expected, 0.005);
        CHECK_REL(src.illuminance_normal_lx, expected, 0.005);
        /* Horizontal illuminance: E_n sin(elevation) for a small source. */
        if (elevation > radius_deg)
            CHECK_REL(src.illuminance_h_lx, src.illuminance_normal_lx * sin(elevation * SYN_DEG),
                      0.01);
        if (src.clipped)
            fprintf(stderr, "%s: taken for clipped\n", what);
        CHECK(!src.clipped);
        CHECK_NEAR(src.elevation_deg, elevation, 0.1);
    }
    check_conservation(map, ex, 1e-5);
    /* Surround fill leaves a sky without a hole or a bump. */
    if (fill == SUNLIT_FILL_SURROUND) {
        /* In place, this time. */
        CHECK_OK(sunlit_extraction_apply(ex, map));
        const float *r = sunlit_image_pixels(map);
        double worst = 0.0;
        for (size_t i = 0; i < (size_t)width * height * 3; ++i)
            worst = fmax(worst, fabs(r[i] - sky_level));
        if (worst >= 1e-5)
            fprintf(stderr, "%s: residual departs from the sky by %g\n", what, worst);
        CHECK(worst < 1e-5);
    }
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

static void test_discs(void)
{
    /* A real sun's luminance is ~1e5 times its sky. */
    const double sun = 1e5;
    check_disc(1024, 35.0, 140.0, 1.0, sun, SUNLIT_FILL_SURROUND, "mid-sky");
    check_disc(1024, 35.0, 140.0, 1.0, sun, SUNLIT_FILL_ZERO, "mid-sky, zero fill");
    /* The seam: azimuth 270 (west, -X) is u = 0 = 1. */
    check_disc(1024, 20.0, 270.0, 1.0, sun, SUNLIT_FILL_SURROUND, "seam");
    check_disc(1024, 20.0, 270.0, 1.0, sun, SUNLIT_FILL_ZERO, "seam, zero fill");
    /* The zenith: the disc covers the pole and whole rows. */
    check_disc(1024, 89.6, 10.0, 1.0, sun, SUNLIT_FILL_SURROUND, "zenith");
    check_disc(1024, 90.0, 0.0, 1.0, sun, SUNLIT_FILL_ZERO, "zenith exactly");
    /* The horizon: half the disc below it; the region follows it down. */
    check_disc(1024, 0.5, 200.0, 1.0, sun, SUNLIT_FILL_SURROUND, "horizon");
    /* The true sun, 0.2665 degree, smaller than a pixel of a 1K map. */
    check_disc(1024, 45.0, 100.0, 0.2665, 1e6, SUNLIT_FILL_SURROUND, "true-size sun 1K");
    check_disc(2048, 12.0, 300.0, 0.2665, 1e6, SUNLIT_FILL_SURROUND, "true-size sun 2K");
}

/* Two suns far apart are two sources; one of two pixels is one source. */
static void test_counts(void)
{
    sunlit_image *map = syn_uniform(512, 256, sky_level);
    double a[3], b[3];
    sunlit_elevation_azimuth_to_direction(30.0, 90.0, a);
    sunlit_elevation_azimuth_to_direction(50.0, 250.0, b);
    syn_add_disc(map, a, 1.0 * SYN_DEG, 1e5, 16);
    syn_add_disc(map, b, 1.0 * SYN_DEG, 3e5, 16);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 2);
    sunlit_source first, second;
    sunlit_source_init(&first);
    sunlit_source_init(&second);
    if (sunlit_extraction_source_count(ex) == 2) {
        CHECK_OK(sunlit_extraction_source(ex, 0, &first));
        CHECK_OK(sunlit_extraction_source(ex, 1, &second));
        /* Brightest first. */
        CHECK(syn_angle_deg(first.direction, b) < 0.1);
        CHECK(syn_angle_deg(second.direction, a) < 0.1);
    }
    check_conservation(map, ex, 1e-5);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);

    /* One sun over exactly two pixels of equal value. */
    map = syn_uniform(256, 128, sky_level);
    float *p = sunlit_image_pixels_mutable(map);
    for (int k = 0; k < 3; ++k) {
        p[(40 * 256 + 100) * 3 + k] = 5e4f;
        p[(40 * 256 + 101) * 3 + k] = 5e4f;
    }
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 1);
    if (sunlit_extraction_source_count(ex) == 1) {
        sunlit_source s;
        sunlit_source_init(&s);
        CHECK_OK(sunlit_extraction_source(ex, 0, &s));
        /* The two pixels and their ring of ten neighbours. */
        CHECK(s.pixels == 12);
        double centre[3];
        sunlit_equirect_direction(101.0 / 256, 40.5 / 128, centre);
        CHECK(syn_angle_deg(s.direction, centre) < 0.01);
        CHECK_REL(s.irradiance_rgb[0],
                  2 * (5e4 - sky_level) * sunlit_equirect_pixel_solid_angle(256, 128, 40), 1e-6);
        int64_t count = 0, indices[16];
        CHECK_OK(sunlit_extraction_region(ex, 0, NULL, 0, &count));
        CHECK(count == 12);
        CHECK_OK(sunlit_extraction_region(ex, 0, indices, 16, &count));
        int both = 0;
        for (int64_t i = 0; i < count; ++i)
            both += indices[i] == 40 * 256 + 100 || indices[i] == 40 * 256 + 101;
        CHECK(count == 12 && both == 2);
        /* A smaller buffer gets the first entries, and says how many. */
        CHECK_OK(sunlit_extraction_region(ex, 0, indices, 3, &count));
        CHECK(count == 3);
    }
    sunlit_extraction_destroy(ex);

    /* A sun of one pixel. */
    for (int k = 0; k < 3; ++k)
        p[(40 * 256 + 101) * 3 + k] = sky_level;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 1);
    check_conservation(map, ex, 1e-6);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* A uniform sky has no source and, in the analysis, E = pi L from the sky. */
static void test_uniform_analysis(void)
{
    sunlit_image *map = syn_uniform(256, 128, 3.0f);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 0);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK_REL(a.sky_illuminance_h, SYN_PI * 3.0, 1e-6);
    CHECK(a.sources_illuminance_h == 0.0);
    CHECK_NEAR(a.dynamic_range, 1.0, 1e-6);
    CHECK(a.warnings & SUNLIT_WARN_NO_SOURCE);
    CHECK(a.warnings & SUNLIT_WARN_NITS_ASSUMED);
    CHECK(!(a.warnings & SUNLIT_WARN_NOT_2_TO_1));
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* The paper's ranges, with a calibrated map: sky 5000 cd/m^2, sun
 * 1.6e9 cd/m^2 (a clear noon) -> range >= 1e6, visible sun, ratio sun:sky
 * = E_sun,h / (pi * 5000). */
static void test_verdicts(void)
{
    sunlit_image *map = syn_uniform(1024, 512, 5000.0f);
    CHECK_OK(sunlit_image_set_nits_per_unit(map, 1.0));
    /* A ground of 100 cd/m^2 (about 6000 lx of sunlit grass... in shade). */
    float *ground = sunlit_image_pixels_mutable(map) + (size_t)1024 * 256 * 3;
    for (size_t i = 0; i < (size_t)1024 * 256 * 3; ++i)
        ground[i] = 100.0f;
    double dir[3];
    sunlit_elevation_azimuth_to_direction(40.0, 180.0, dir);
    syn_add_disc(map, dir, 0.2665 * SYN_DEG, 1.6e9, 48);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.verdict == SUNLIT_VERDICT_VISIBLE_SUN);
    CHECK(!(a.warnings & SUNLIT_WARN_NITS_ASSUMED));
    CHECK(a.nits_source == SUNLIT_NITS_CALLER);
    double e_sun = 1.6e9 * syn_cap_solid_angle(0.2665 * SYN_DEG) * sin(40.0 * SYN_DEG);
    CHECK_REL(a.sources_illuminance_h, e_sun, 0.01);
    CHECK_REL(a.sky_illuminance_h, SYN_PI * 5000.0, 1e-4);
    CHECK_REL(a.sun_sky_ratio, e_sun / (SYN_PI * 5000.0), 0.01);
    CHECK(a.source_count == 1);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);

    /* An overcast-like map: range < 1e5. */
    map = syn_uniform(256, 128, 2000.0f);
    CHECK_OK(sunlit_image_set_nits_per_unit(map, 1.0));
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.verdict == SUNLIT_VERDICT_LOW_RANGE);
    CHECK(a.warnings & SUNLIT_WARN_LOW_DYNAMIC_RANGE);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* A clipped sun: a plateau at the map's ceiling, only ~1000x its sky. */
static void test_clipped(void)
{
    sunlit_image *map = syn_uniform(1024, 512, 20.0f);
    float *p = sunlit_image_pixels_mutable(map);
    for (int y = 150; y < 153; ++y)
        for (int x = 600; x < 603; ++x)
            for (int k = 0; k < 3; ++k)
                p[((size_t)y * 1024 + x) * 3 + k] = 32000.0f;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_source s;
    sunlit_source_init(&s);
    CHECK_OK(sunlit_extraction_source(ex, 0, &s));
    CHECK(s.clipped);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.warnings & SUNLIT_WARN_CLIPPED_SOURCE);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

/* NaN, Inf and pixels of negative luminance are counted and kept out of
 * every sum (those far from any source here). */
static void test_invalid_pixels(void)
{
    sunlit_image *map = syn_uniform(512, 256, sky_level);
    double dir[3];
    sunlit_elevation_azimuth_to_direction(30.0, 60.0, dir);
    syn_add_disc(map, dir, 1.5 * SYN_DEG, 1e5, 16);
    sunlit_extraction *clean = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &clean));
    sunlit_source reference;
    sunlit_source_init(&reference);
    CHECK_OK(sunlit_extraction_source(clean, 0, &reference));

    float *p = sunlit_image_pixels_mutable(map);
    /* Far from the sun: one of each. */
    p[(200 * 512 + 10) * 3 + 0] = NAN;
    p[(20 * 512 + 300) * 3 + 1] = INFINITY;
    p[(30 * 512 + 400) * 3 + 2] = -INFINITY;
    p[(40 * 512 + 20) * 3 + 0] = -5.0f;
    p[(41 * 512 + 20) * 3 + 1] = -1e30f;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.nan_pixels == 1);
    CHECK(a.inf_pixels == 2);
    CHECK(a.negative_pixels == 2);
    CHECK(a.warnings & SUNLIT_WARN_NONFINITE_PIXELS);
    CHECK(a.warnings & SUNLIT_WARN_NEGATIVE_PIXELS);
    CHECK(isfinite(a.sky_illuminance_h) && isfinite(a.sun_sky_ratio));
    CHECK(sunlit_extraction_source_count(ex) == 1);
    sunlit_source s;
    sunlit_source_init(&s);
    CHECK_OK(sunlit_extraction_source(ex, 0, &s));
    CHECK_REL(s.irradiance_rgb[1], reference.irradiance_rgb[1], 1e-9);
    check_conservation(map, ex, 1e-5);
    /* Invalid pixels are kept as they were in the residual. */
    sunlit_image *residual = NULL;
    CHECK_OK(sunlit_extraction_residual(ex, map, &residual));
    CHECK(isnan(sunlit_image_pixels(residual)[(200 * 512 + 10) * 3]));
    sunlit_image_destroy(residual);
    sunlit_extraction_destroy(ex);
    sunlit_extraction_destroy(clean);
    sunlit_image_destroy(map);

    /* A map of nothing but NaN, or of negative luminance: an error, not a
     * report of zeros. */
    const float nothing[] = {NAN, -1.0f};
    for (int i = 0; i < 2; ++i) {
        map = syn_uniform(64, 32, nothing[i]);
        ex = NULL;
        CHECK_STATUS(sunlit_detect(map, NULL, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(ex == NULL);
        CHECK(strstr(sunlit_last_error(), "no valid pixels") != NULL);
        sunlit_image_destroy(map);
    }
}

/* Values from 1e-15 to 3e38: the same relative answers, nothing overflows. */
static void test_extreme_values(void)
{
    const double scales[] = {1e-15, 1e-10, 1.0, 1e20};
    for (size_t i = 0; i < sizeof scales / sizeof scales[0]; ++i) {
        double base = scales[i];
        sunlit_image *map = syn_uniform(512, 256, (float)base);
        double dir[3];
        sunlit_elevation_azimuth_to_direction(25.0, 10.0, dir);
        syn_add_disc(map, dir, 1.0 * SYN_DEG, 1e5 * base, 16);
        sunlit_extraction *ex = NULL;
        CHECK_OK(sunlit_detect(map, NULL, &ex));
        CHECK(sunlit_extraction_source_count(ex) == 1);
        sunlit_source s;
        sunlit_source_init(&s);
        if (sunlit_extraction_source(ex, 0, &s) == SUNLIT_OK)
            CHECK_REL(s.irradiance_rgb[0], 1e5 * base * syn_cap_solid_angle(SYN_DEG), 0.005);
        check_conservation(map, ex, 1e-5);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(map);
    }
    /* The largest floats: a sun of 3e38 on a sky of 1e-15. */
    sunlit_image *map = syn_uniform(256, 128, 1e-15f);
    float *p = sunlit_image_pixels_mutable(map);
    for (int k = 0; k < 3; ++k)
        p[(30 * 256 + 70) * 3 + k] = 3e38f;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.source_count == 1);
    CHECK(isfinite(a.dynamic_range) && a.dynamic_range > 1e50);
    CHECK(isfinite(a.sources_illuminance_h) && isfinite(a.sun_sky_ratio));
    check_conservation(map, ex, 1e-5);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

static void test_degenerate_maps(void)
{
    sunlit_extraction *ex = NULL;
    /* Each refusal says what is wrong: too narrow, too short or both. */
    const int sizes[][2] = {{1, 1}, {2, 1}, {3, 2}, {2, 20000}, {4000, 1}};
    const char *says[] = {"too small", "too small", "too narrow", "too narrow", "too short"};
    for (size_t i = 0; i < 5; ++i) {
        sunlit_image *map = syn_uniform(sizes[i][0], sizes[i][1], 1.0f);
        CHECK_STATUS(sunlit_detect(map, NULL, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(ex == NULL);
        if (!strstr(sunlit_last_error(), says[i]))
            fprintf(stderr, "%d x %d: '%s' does not say %s\n", sizes[i][0], sizes[i][1],
                    sunlit_last_error(), says[i]);
        CHECK(strstr(sunlit_last_error(), says[i]) != NULL);
        sunlit_image_destroy(map);
    }
    /* The smallest map accepted, and one that is not 2:1. */
    sunlit_image *map = syn_uniform(4, 2, 1.0f);
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
    map = syn_uniform(300, 100, 1.0f);
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    CHECK_OK(sunlit_analyze(map, ex, &a));
    CHECK(a.warnings & SUNLIT_WARN_NOT_2_TO_1);
    sunlit_extraction_destroy(ex);
    /* Bad parameters. */
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    params.t3_factor = params.t1_factor * 2;
    CHECK_STATUS(sunlit_detect(map, &params, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_detect_params_init(&params);
    params.radius_deg = 0.0;
    CHECK_STATUS(sunlit_detect(map, &params, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_detect_params_init(&params);
    params.fill = (sunlit_fill_mode)7;
    CHECK_STATUS(sunlit_detect(map, &params, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_detect(NULL, NULL, &ex), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_extraction_source(NULL, 0, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_extraction_destroy(NULL);
    sunlit_image_destroy(map);
}

/* max_sources = 0 finds nothing and leaves the map untouched. */
static void test_max_sources(void)
{
    sunlit_image *map = syn_uniform(256, 128, 1.0f);
    double dir[3];
    sunlit_elevation_azimuth_to_direction(30.0, 30.0, dir);
    syn_add_disc(map, dir, 2.0 * SYN_DEG, 1e4, 8);
    sunlit_detect_params params;
    sunlit_detect_params_init(&params);
    params.max_sources = 0;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, &params, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 0);
    sunlit_image *residual = NULL;
    CHECK_OK(sunlit_extraction_residual(ex, map, &residual));
    CHECK(memcmp(sunlit_image_pixels(residual), sunlit_image_pixels(map),
                 256 * 128 * 3 * sizeof(float)) == 0);
    sunlit_image_destroy(residual);
    sunlit_image *other = syn_uniform(128, 64, 1.0f);
    CHECK_STATUS(sunlit_extraction_apply(ex, other), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_extraction_residual(ex, other, &residual), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_image_destroy(other);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
}

int main(void)
{
    test_discs();
    test_counts();
    test_uniform_analysis();
    test_verdicts();
    test_clipped();
    test_invalid_pixels();
    test_extreme_values();
    test_degenerate_maps();
    test_max_sources();
    return check_report("test_detect");
}
