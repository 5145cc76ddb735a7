/*
 * test_classify.c — the panorama classification (sunlit_classify_scene) on
 * maps whose kind is known by construction, and the corrections that
 * follow it: CIE S 011 skies rendered by the library with and without
 * their IES sun, a sunset, a night with a street lamp, a studio of
 * softboxes over a lit floor, a room with ceiling lamps; compensation
 * leaves what is not daylight as measured (unless forced), aims at the
 * fitted sky's own ratio, and still restores a clear sky's dimmed sun.
 * tests/py/test_scene_kind.py runs the same on more realistic panoramas
 * and on Blender's bundled maps.
 */
#include "check.h"
#include "synthetic.h"
#include "sunlit.h"

#include <math.h>
#include <string.h>

#define WIDTH 512
#define HEIGHT (WIDTH / 2)

/* A CIE sky of the library, calibrated (cd/m^2), its sun drawn or not. */
static sunlit_image *cie_sky(int type, sunlit_sky_condition condition, double elevation_deg,
                             int include_sun, sunlit_sky_render_info *info)
{
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = WIDTH;
    p.cie_type = type;
    p.condition = condition;
    p.sun_elevation_deg = elevation_deg;
    p.sun_azimuth_deg = 180.0;
    p.include_sun = include_sun;
    p.supersampling = 2;
    sunlit_image *map = NULL;
    sunlit_sky_render_info local;
    sunlit_sky_render_info_init(&local);
    CHECK_OK(sunlit_sky_render(&p, &map, info ? info : &local, NULL));
    return map;
}

/* Multiply every pixel of rows [first, last) by (r, g, b): a colour cast. */
static void tint_rows(sunlit_image *map, int first, int last, float r, float g, float b)
{
    float *p = sunlit_image_pixels_mutable(map);
    for (size_t i = (size_t)first * WIDTH; i < (size_t)last * WIDTH; ++i) {
        p[3 * i] *= r;
        p[3 * i + 1] *= g;
        p[3 * i + 2] *= b;
    }
}

static void disc_at(sunlit_image *map, double elevation_deg, double azimuth_deg,
                    double radius_deg, double luminance)
{
    double dir[3];
    sunlit_elevation_azimuth_to_direction(elevation_deg, azimuth_deg, dir);
    syn_add_disc(map, dir, radius_deg * SYN_PI / 180.0, luminance, 4);
}

/* The map's own uniform value above and below the horizon. */
static sunlit_image *two_halves(float upper, float lower)
{
    sunlit_image *map = syn_uniform(WIDTH, HEIGHT, upper);
    float *p = sunlit_image_pixels_mutable(map);
    for (size_t i = (size_t)WIDTH * HEIGHT / 2; i < (size_t)WIDTH * HEIGHT; ++i)
        p[3 * i] = p[3 * i + 1] = p[3 * i + 2] = lower;
    return map;
}

typedef struct classified {
    sunlit_scene_class scene;
    sunlit_extraction *extraction;
} classified;

static classified classify(const char *name, const sunlit_image *map)
{
    classified c;
    sunlit_scene_class_init(&c.scene);
    c.extraction = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &c.extraction));
    CHECK_OK(sunlit_classify_scene(map, c.extraction, &c.scene));
    printf("%-28s %-16s %.2f  el %6.2f core %5.2f contrast %9.3g share2 %.2f open %5.2f "
           "type %2d sky %6.0f K ul %7.3g sky %8.3g cd/m^2 sources %.2f  evidence",
           name, sunlit_scene_kind_name(c.scene.kind), c.scene.confidence,
           c.scene.sun_elevation_deg, c.scene.sun_core_radius_deg, c.scene.sun_contrast,
           c.scene.second_source_share, c.scene.open_sky_fraction, c.scene.sky_cie_type,
           c.scene.sky_cct_k, c.scene.upper_lower_ratio, c.scene.sky_luminance_nits,
           c.scene.sources_share);
    for (int bit = 0; bit < 32; ++bit)
        if (c.scene.evidence & (1u << bit))
            printf(" %s", sunlit_scene_evidence_name((sunlit_scene_evidence)(1u << bit)));
    printf("\n");
    return c;
}

static void expect_kind(const char *name, sunlit_image *map, sunlit_scene_kind kind)
{
    classified c = classify(name, map);
    CHECK(c.scene.kind == kind);
    CHECK(c.scene.confidence >= 0.5 && c.scene.confidence <= 1.0);
    sunlit_extraction_destroy(c.extraction);
    sunlit_image_destroy(map);
}

/* A night: a calibrated sky far under 1 cd/m^2 with one street lamp. */
static sunlit_image *night_with_lamp(void)
{
    sunlit_image *map = two_halves(0.02f, 0.005f);
    disc_at(map, 3.0, 40.0, 0.6, 3e4);
    tint_rows(map, 0, HEIGHT, 1.0f, 0.8f, 0.45f); /* a sodium lamp and its glow */
    CHECK_OK(sunlit_image_set_nits_per_unit(map, 1.0));
    return map;
}

/* A studio: three softboxes over a black surround and a lit floor. */
static sunlit_image *studio(void)
{
    sunlit_image *map = two_halves(0.004f, 0.6f);
    disc_at(map, 30.0, 20.0, 4.0, 6000.0);
    disc_at(map, 35.0, 150.0, 3.5, 5000.0);
    disc_at(map, 20.0, 260.0, 3.0, 4000.0);
    return map;
}

/* A room: warm walls and ceiling, three ceiling lamps. */
static sunlit_image *room(void)
{
    sunlit_image *map = two_halves(0.35f, 0.25f);
    disc_at(map, 60.0, 0.0, 1.5, 3000.0);
    disc_at(map, 60.0, 120.0, 1.5, 2600.0);
    disc_at(map, 60.0, 240.0, 1.5, 2200.0);
    tint_rows(map, 0, HEIGHT, 1.0f, 0.85f, 0.6f);
    return map;
}

static void test_kinds(void)
{
    expect_kind("CIE 12, its sun at 40 deg", cie_sky(12, SUNLIT_SKY_CLEAR, 40.0, 1, NULL),
                SUNLIT_SCENE_DAYLIGHT_SUN);
    expect_kind("CIE 12, the sun hidden", cie_sky(12, SUNLIT_SKY_CLEAR, 40.0, 0, NULL),
                SUNLIT_SCENE_DAYLIGHT_NO_SUN);
    expect_kind("CIE 8, its sun at 30 deg", cie_sky(8, SUNLIT_SKY_PARTLY_CLOUDY, 30.0, 1, NULL),
                SUNLIT_SCENE_DAYLIGHT_SUN);
    expect_kind("CIE 8, the sun hidden", cie_sky(8, SUNLIT_SKY_PARTLY_CLOUDY, 30.0, 0, NULL),
                SUNLIT_SCENE_DAYLIGHT_NO_SUN);
    expect_kind("CIE 1, overcast", cie_sky(1, SUNLIT_SKY_OVERCAST, 40.0, 0, NULL),
                SUNLIT_SCENE_DAYLIGHT_NO_SUN);
    sunlit_image *sunset = cie_sky(12, SUNLIT_SKY_CLEAR, 2.0, 1, NULL);
    tint_rows(sunset, 0, HEIGHT / 2, 1.0f, 0.75f, 0.5f); /* air mass 20 reddens it all */
    expect_kind("CIE 12, a sunset at 2 deg", sunset, SUNLIT_SCENE_TWILIGHT);
    expect_kind("night, one street lamp", night_with_lamp(), SUNLIT_SCENE_NIGHT);
    expect_kind("studio, three softboxes", studio(), SUNLIT_SCENE_STUDIO);
    expect_kind("room, three ceiling lamps", room(), SUNLIT_SCENE_INTERIOR);
}

/* The figures a reader checks against the physics. */
static void test_figures(void)
{
    sunlit_sky_render_info info;
    sunlit_sky_render_info_init(&info);
    sunlit_image *map = cie_sky(12, SUNLIT_SKY_CLEAR, 40.0, 1, &info);
    classified c = classify("CIE 12 figures", map);
    /* A real solar disc, drawn 0.2665 deg in radius on 0.7 deg pixels. */
    CHECK(c.scene.sun_core_radius_deg < 1.0);
    CHECK(c.scene.sun_contrast > 1e3);
    CHECK_NEAR(c.scene.sun_elevation_deg, 40.0, 0.5);
    /* The direct sun at 40 deg through a clear atmosphere: between the
     * horizon's red and the extraterrestrial 5772 K. */
    CHECK(c.scene.sun_expected_cct_k > 4300.0 && c.scene.sun_expected_cct_k < 5772.0);
    /* A grey map is the Rec.709 white, D65: on the daylight locus. */
    CHECK_NEAR(c.scene.sky_cct_k, 6504.0, 120.0);
    CHECK(c.scene.sky_daylight_distance < 0.005);
    CHECK(c.scene.sky_cie_type >= 11);
    CHECK(c.scene.open_sky_fraction > 0.9);
    CHECK(c.scene.calibrated);
    CHECK(c.scene.second_source_share == 0.0);
    CHECK(c.scene.evidence & SUNLIT_EVIDENCE_DAYLIGHT_LEVEL);
    sunlit_extraction_destroy(c.extraction);
    sunlit_image_destroy(map);

    /* Air mass reddens the sun: overhead, at 10 deg, at 2 deg. */
    double ccts[3], elevations[3] = {80.0, 10.0, 2.0};
    for (int i = 0; i < 3; ++i) {
        map = cie_sky(12, SUNLIT_SKY_CLEAR, elevations[i], 1, NULL);
        c = classify("CIE 12 sun colour", map);
        ccts[i] = c.scene.sun_expected_cct_k;
        sunlit_extraction_destroy(c.extraction);
        sunlit_image_destroy(map);
    }
    printf("direct sun: %.0f K at 80 deg, %.0f K at 10 deg, %.0f K at 2 deg\n", ccts[0],
           ccts[1], ccts[2]);
    /* Measured direct-beam temperatures run 5000-5800 K near noon and
     * 2000-3000 K at a low sun (Wyszecki & Stiles 1982, 1.2); the model's
     * clear aerosol load puts its figures at the warm end. */
    CHECK(ccts[0] > 4700.0 && ccts[0] < 5772.0);
    CHECK(ccts[1] < ccts[0] && ccts[2] < ccts[1]);
    CHECK(ccts[2] > 1400.0 && ccts[2] < 3000.0);
}

static double compensate_scale(const sunlit_image *map, sunlit_ratio_mode mode, double fixed,
                               int force, sunlit_compensation *out)
{
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_compensation_params p;
    sunlit_compensation_params_init(&p);
    p.ratio_mode = mode;
    p.fixed_ratio = fixed;
    p.force = force;
    sunlit_compensation_init(out);
    CHECK_OK(sunlit_correct_compensate(map, ex, &p, out));
    sunlit_extraction_destroy(ex);
    printf("compensation: kind %s, target %.4g (sky's own %.4g, type %d), scale %.4g (asked "
           "%.4g), warnings",
           sunlit_scene_kind_name(out->scene_kind), out->target_ratio, out->sky_ratio,
           out->sky_cie_type, out->scale, out->scale_asked);
    for (int bit = 0; bit < 32; ++bit)
        if (out->warnings & (1u << bit))
            printf(" %s", sunlit_correction_warning_name((sunlit_correction_warning)(1u << bit)));
    printf("\n");
    return out->scale;
}

/* Compensation changes only a daylight sun; force overrides, warned. */
static void test_compensation_follows_kind(void)
{
    sunlit_compensation c;
    sunlit_image *maps[] = {studio(), room(), night_with_lamp()};
    for (int i = 0; i < 3; ++i) {
        /* A target no lamp meets, so that a correction would scale. */
        CHECK(compensate_scale(maps[i], SUNLIT_RATIO_FIXED, 1e4, 0, &c) == 1.0);
        CHECK(c.warnings & SUNLIT_CORRECT_WARN_NOT_DAYLIGHT);
        CHECK(c.scene_kind != SUNLIT_SCENE_DAYLIGHT_SUN);
        CHECK(c.sun_flux_corrected_lx == c.sun_flux_measured_lx);
        double asked = c.scale_asked;
        CHECK(asked > 1.0);
        /* Forced: the scale the target asked, the warning kept. */
        CHECK_REL(compensate_scale(maps[i], SUNLIT_RATIO_FIXED, 1e4, 1, &c), asked, 1e-12);
        CHECK(c.warnings & SUNLIT_CORRECT_WARN_NOT_DAYLIGHT);
        sunlit_image_destroy(maps[i]);
    }
}

/* The fitted sky's own target, per CIE type; the fixed 4 warned where it
 * is far from it; the dimmed clear-sky sun still restored. */
static void test_fitted_targets(void)
{
    sunlit_compensation c;
    sunlit_daylight clear, partly;
    sunlit_daylight_init(&clear);
    sunlit_daylight_init(&partly);

    /* A clear sky whose sun the photograph took 8 times too dim. */
    sunlit_image *map = cie_sky(12, SUNLIT_SKY_CLEAR, 35.0, 0, NULL);
    CHECK_OK(sunlit_daylight_compute(35.0, 0, SUNLIT_SKY_CLEAR, &clear));
    double disc_sr = syn_cap_solid_angle(0.2665 * SYN_PI / 180.0);
    disc_at(map, 35.0, 180.0, 0.2665, clear.e_direct_normal_lx / disc_sr / 8.0);
    compensate_scale(map, SUNLIT_RATIO_FITTED_SKY, 4.0, 0, &c);
    CHECK_OK(sunlit_daylight_compute(c.sun_elevation_deg, 0, SUNLIT_SKY_CLEAR, &clear));
    CHECK(c.scene_kind == SUNLIT_SCENE_DAYLIGHT_SUN);
    CHECK(c.sky_cie_type >= 11);
    CHECK_REL(c.target_ratio, clear.ratio, 1e-12);
    CHECK_REL(c.sky_ratio, clear.ratio, 1e-12);
    CHECK_REL(c.scale, 8.0, 0.02);
    CHECK_REL(c.sun_flux_corrected_lx, clear.e_direct_normal_lx, 0.02);
    CHECK(!(c.warnings & (SUNLIT_CORRECT_WARN_NOT_DAYLIGHT | SUNLIT_CORRECT_WARN_NO_SUN_TARGET |
                          SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY)));
    sunlit_image_destroy(map);

    /* A partly cloudy sky takes the IES partly cloudy ratio, which the
     * fixed 4 misses by more than 3 times. */
    map = cie_sky(8, SUNLIT_SKY_PARTLY_CLOUDY, 45.0, 1, NULL);
    compensate_scale(map, SUNLIT_RATIO_FITTED_SKY, 4.0, 0, &c);
    CHECK_OK(sunlit_daylight_compute(c.sun_elevation_deg, 0, SUNLIT_SKY_PARTLY_CLOUDY, &partly));
    CHECK(c.sky_cie_type >= 6 && c.sky_cie_type <= 10);
    CHECK_REL(c.target_ratio, partly.ratio, 1e-12);
    /* The map carries its IES sun: met, nothing to scale. */
    CHECK_REL(c.scale, 1.0, 0.03);
    compensate_scale(map, SUNLIT_RATIO_FIXED, 4.0, 0, &c);
    CHECK(c.warnings & SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY);
    CHECK(c.scale > 3.0);
    sunlit_image_destroy(map);

    /* An overcast sky with a sun seen through it: no direct-sun target. */
    map = cie_sky(1, SUNLIT_SKY_OVERCAST, 40.0, 0, NULL);
    disc_at(map, 40.0, 180.0, 0.2665, 2e8);
    compensate_scale(map, SUNLIT_RATIO_FITTED_SKY, 4.0, 0, &c);
    CHECK(c.sky_cie_type >= 1 && c.sky_cie_type <= 5);
    CHECK(c.warnings & SUNLIT_CORRECT_WARN_NO_SUN_TARGET);
    CHECK(c.scale == 1.0 && c.scale_asked == 1.0 && c.target_ratio == 0.0);
    sunlit_image_destroy(map);

    /* A sunset: its own (small) clear-sky ratio, the fixed 4 far from it. */
    map = cie_sky(12, SUNLIT_SKY_CLEAR, 2.0, 1, NULL);
    compensate_scale(map, SUNLIT_RATIO_FIXED, 4.0, 0, &c);
    CHECK(c.scene_kind == SUNLIT_SCENE_TWILIGHT);
    CHECK(!(c.warnings & SUNLIT_CORRECT_WARN_NOT_DAYLIGHT)); /* a disc above the horizon */
    CHECK(c.warnings & SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY);
    compensate_scale(map, SUNLIT_RATIO_FITTED_SKY, 4.0, 0, &c);
    CHECK_REL(c.scale, 1.0, 0.05);
    sunlit_image_destroy(map);
}

static void test_names_and_refusals(void)
{
    static const char *const kinds[] = {"daylight_sun", "daylight_no_sun", "twilight",
                                        "night",        "interior",        "studio"};
    for (int k = 0; k < SUNLIT_SCENE_KIND_COUNT; ++k)
        CHECK(!strcmp(sunlit_scene_kind_name((sunlit_scene_kind)k), kinds[k]));
    CHECK(sunlit_scene_kind_name((sunlit_scene_kind)SUNLIT_SCENE_KIND_COUNT) == NULL);
    CHECK(sunlit_scene_kind_name((sunlit_scene_kind)-1) == NULL);
    int named = 0;
    for (int bit = 0; bit < 32; ++bit) {
        sunlit_scene_evidence e = (sunlit_scene_evidence)(1u << bit);
        const char *name = sunlit_scene_evidence_name(e), *text = sunlit_scene_evidence_text(e);
        CHECK((name == NULL) == (text == NULL));
        if (name) {
            ++named;
            CHECK(bit <= 17 && strlen(text) > 30);
        }
    }
    CHECK(named == 18);
    CHECK(sunlit_scene_evidence_name((sunlit_scene_evidence)3) == NULL);

    sunlit_image *map = cie_sky(12, SUNLIT_SKY_CLEAR, 40.0, 1, NULL);
    sunlit_image *other = syn_uniform(WIDTH / 2, HEIGHT / 2, 1.0f);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    sunlit_scene_class c;
    sunlit_scene_class_init(&c);
    CHECK(sunlit_classify_scene(NULL, ex, &c) == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(sunlit_classify_scene(map, NULL, &c) == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(sunlit_classify_scene(map, ex, NULL) == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(sunlit_classify_scene(other, ex, &c) == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "not the one detected") != NULL);
    /* A force that is neither 0 nor 1 is refused, naming it. */
    sunlit_compensation_params p;
    sunlit_compensation_params_init(&p);
    CHECK(p.force == 0);
    p.force = 2;
    sunlit_compensation out;
    sunlit_compensation_init(&out);
    CHECK(sunlit_correct_compensate(map, ex, &p, &out) == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "force") != NULL);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(other);
    sunlit_image_destroy(map);
}

int main(void)
{
    test_kinds();
    test_figures();
    test_compensation_follows_kind();
    test_fitted_targets();
    test_names_and_refusals();
    return check_report("test_classify");
}
