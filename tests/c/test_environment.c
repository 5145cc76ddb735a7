/*
 * test_environment.c — the environment object (sunlit.h, "the
 * environment"): the panorama sampler against its own pdf (chi-square,
 * Mitsuba's chi2.py way, with pixels and their halves as bins), the pdf's
 * normalisation, sample/pdf/eval agreement, energy through detection ->
 * residual + lights, the world rotation, the pixel validity rule in the
 * weights and the lookups, the cone lights, extremes (1x1, one lit pixel,
 * the pole, a black map) and bad input.
 */
#include "check.h"
#include "chi2.h"
#include "synthetic.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* Significance 1e-2 over the chi-square tests of this file (Bonferroni). */
#define CHI2_TESTS 7
#define CHI2_ALPHA (0.01 / CHI2_TESTS)

static const double IDENTITY[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static void mat_t_vec(const double r[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i)
        out[i] = r[i] * v[0] + r[3 + i] * v[1] + r[6 + i] * v[2];
}

static void mat_vec(const double r[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i)
        out[i] = r[3 * i] * v[0] + r[3 * i + 1] * v[1] + r[3 * i + 2] * v[2];
}

/* World direction of pixel (row, column)'s centre. */
static void centre_dir(const double r[9], int w, int h, int row, int column, double out[3])
{
    double d[3];
    sunlit_equirect_direction((column + 0.5) / w, (row + 0.5) / h, d);
    mat_vec(r, d, out);
}

static sunlit_environment *make_env(const sunlit_image *map, const sunlit_extraction *ex,
                                    const double rotation[9], double strength)
{
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    memcpy(p.rotation, rotation, sizeof p.rotation);
    p.strength = strength;
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(map, ex, &p, &env));
    return env;
}

/* The sampler against its pdf. Bins: groups of gx x gy pixels of the
 * image frame, each pixel split into halves of equal solid angle in
 * azimuth and in z, so the test sees both which pixel is drawn and that the
 * point is uniform in solid angle inside it. Expected counts from the pdf
 * at pixel centres times the exact pixel solid angle (the pdf is constant
 * per pixel). Also: every sample's pdf equals sunlit_environment_pdf of
 * its direction and its rgb the lookup, bit for bit; no sample falls where
 * the pdf is 0. Returns the p-value. */
static double chi2_sampler(const sunlit_environment *env, const double r[9], int w, int h,
                           int gx, int gy, int samples, uint64_t seed)
{
    int bx = (w + gx - 1) / gx, by = (h + gy - 1) / gy, bins = bx * by * 4;
    double *observed = calloc((size_t)bins, sizeof(double));
    double *expected = calloc((size_t)bins, sizeof(double));
    double *pmf = calloc((size_t)w * h, sizeof(double));
    double pmf_total = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double d[3], pdf;
            centre_dir(r, w, h, y, x, d);
            CHECK_OK(sunlit_environment_pdf(env, d, &pdf));
            pmf[(size_t)y * w + x] = pdf * sunlit_equirect_pixel_solid_angle(w, h, y);
            pmf_total += pmf[(size_t)y * w + x];
            int b = ((y / gy) * bx + x / gx) * 4;
            for (int k = 0; k < 4; ++k)
                expected[b + k] += samples * pmf[(size_t)y * w + x] / 4.0;
        }
    CHECK_NEAR(pmf_total, 1.0, 1e-9);
    test_rng rng = {seed};
    int mismatch = 0, outside = 0, not_unit = 0;
    for (int i = 0; i < samples; ++i) {
        double u1 = test_rng_next(&rng), u2 = test_rng_next(&rng), d[3], rgb[3], pdf, pdf2;
        double look[3];
        sunlit_environment_sample(env, u1, u2, d, rgb, &pdf);
        sunlit_environment_pdf(env, d, &pdf2);
        sunlit_environment_eval(env, d, 0, look);
        if (pdf != pdf2 || memcmp(rgb, look, sizeof rgb) != 0)
            ++mismatch;
        if (fabs(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - 1.0) > 1e-12)
            ++not_unit;
        double img[3], u, v;
        mat_t_vec(r, d, img);
        sunlit_equirect_uv(img, &u, &v);
        int x = (int)(u * w), y = (int)(v * h);
        x = x >= w ? w - 1 : x;
        y = y >= h ? h - 1 : y;
        if (!(pmf[(size_t)y * w + x] > 0.0))
            ++outside;
        double z_top = sin(SYN_PI * (0.5 - (double)y / h));
        double z_bottom = sin(SYN_PI * (0.5 - (double)(y + 1) / h));
        int half_a = u * w - x >= 0.5;
        int half_b = (z_top - img[2]) / (z_top - z_bottom) >= 0.5;
        observed[((y / gy) * bx + x / gx) * 4 + 2 * half_a + half_b] += 1.0;
    }
    CHECK(mismatch == 0);
    CHECK(outside == 0);
    CHECK(not_unit == 0);
    int dof;
    double p = test_chi2_pvalue(observed, expected, bins, &dof);
    printf("  chi2 %dx%d map, %d bins: dof %d, p = %.4g\n", w, h, bins, dof, p);
    free(observed);
    free(expected);
    free(pmf);
    return p;
}

static void test_sampler_chi2(void)
{
    double r[9];
    sunlit_environment_rotation_z(23.0, r);

    /* A CIE clear sky with its sun (the sun pixel holds most of the power). */
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 128;
    sp.supersampling = 1;
    sp.threads = 1;
    sp.sun_elevation_deg = 35.0;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    sunlit_environment *env = make_env(sky, NULL, r, 2.0);
    CHECK(chi2_sampler(env, r, 128, 64, 4, 4, 400000, 11) > CHI2_ALPHA);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(sky);

    /* One lit pixel, off the pole. */
    sunlit_image *one = syn_uniform(32, 16, 0.0f);
    float *p = sunlit_image_pixels_mutable(one);
    p[(5 * 32 + 9) * 3 + 0] = 3.0f;
    p[(5 * 32 + 9) * 3 + 1] = 1.0f;
    env = make_env(one, NULL, r, 1.0);
    CHECK(chi2_sampler(env, r, 32, 16, 1, 1, 40000, 12) > CHI2_ALPHA);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(one);

    /* Black but for one pixel of the pole row (the zenith), and one of the
     * nadir row, whose solid angle is the smallest of the map. */
    for (int pole = 0; pole < 2; ++pole) {
        sunlit_image *m = syn_uniform(64, 32, 0.0f);
        float *q = sunlit_image_pixels_mutable(m);
        int row = pole ? 31 : 0;
        for (int k = 0; k < 3; ++k)
            q[(row * 64 + 40) * 3 + k] = 1e4f;
        env = make_env(m, NULL, IDENTITY, 1.0);
        CHECK(chi2_sampler(env, IDENTITY, 64, 32, 1, 1, 40000, 13 + pole) > CHI2_ALPHA);
        sunlit_environment_destroy(env);
        sunlit_image_destroy(m);
    }

    /* A 1x1 map: uniform over the sphere, pdf 1 / (4 pi). */
    sunlit_image *tiny = syn_uniform(1, 1, 0.5f);
    env = make_env(tiny, NULL, r, 1.0);
    CHECK(chi2_sampler(env, r, 1, 1, 1, 1, 20000, 15) > CHI2_ALPHA);
    double pdf, d[3] = {0.3, -0.2, -0.9};
    CHECK_OK(sunlit_environment_pdf(env, d, &pdf));
    CHECK_REL(pdf, 1.0 / (4.0 * SYN_PI), 1e-9);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(tiny);

    /* A graded sky with a dark band, rotated off the pixel grid. */
    sunlit_image *graded = syn_uniform(48, 24, 0.0f);
    float *g = sunlit_image_pixels_mutable(graded);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 48; ++x)
            for (int k = 0; k < 3; ++k)
                g[(y * 48 + x) * 3 + k] = (y >= 10 && y < 13) ? 0.0f : (float)(1 + x % 7 + y);
    env = make_env(graded, NULL, r, 1.0);
    CHECK(chi2_sampler(env, r, 48, 24, 2, 2, 200000, 16) > CHI2_ALPHA);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(graded);
}

/* The pdf integrates to 1 over the sphere, by a quadrature that knows
 * nothing of the pixels (an equal-area grid in azimuth and z, finer than
 * the map, under a rotation that takes the grid off the pixels). */
static void test_pdf_normalised(void)
{
    sunlit_image *m = syn_uniform(40, 20, 0.0f);
    float *p = sunlit_image_pixels_mutable(m);
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 40; ++x)
            p[(y * 40 + x) * 3 + 1] = (float)(0.1 + (x * 7 + y * 3) % 11);
    double r[9];
    const double a = 0.4, b = 0.3;
    /* Rz(a) Rx(b): a rotation that tilts the poles too. */
    double rz[9] = {cos(a), -sin(a), 0, sin(a), cos(a), 0, 0, 0, 1};
    double rx[9] = {1, 0, 0, 0, cos(b), -sin(b), 0, sin(b), cos(b)};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            r[3 * i + j] = 0;
            for (int k = 0; k < 3; ++k)
                r[3 * i + j] += rz[3 * i + k] * rx[3 * k + j];
        }
    sunlit_environment *env = make_env(m, NULL, r, 1.0);
    const int nphi = 1600, nz = 800;
    double sum = 0.0;
    for (int i = 0; i < nz; ++i) {
        double z = 1.0 - 2.0 * (i + 0.5) / nz, s = sqrt(1 - z * z);
        for (int j = 0; j < nphi; ++j) {
            double phi = 2 * SYN_PI * (j + 0.5) / nphi, d[3] = {s * cos(phi), s * sin(phi), z};
            double pdf;
            sunlit_environment_pdf(env, d, &pdf);
            sum += pdf;
        }
    }
    sum *= 4.0 * SYN_PI / ((double)nphi * nz);
    CHECK_NEAR(sum, 1.0, 2e-3);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(m);
}

/* Horizontal irradiance of an environment's lighting (map at pixel
 * centres, times the exact projected solid angle of each row's band above
 * the horizon) plus its lights (each E cos(zenith), a cone being wholly
 * above the horizon). */
static double horizontal_irradiance(const sunlit_environment *env, const double r[9], int w,
                                    int h, int camera)
{
    double e = 0.0;
    for (int y = 0; y < h; ++y) {
        double top = SYN_PI * (0.5 - (double)y / h), bottom = SYN_PI * (0.5 - (double)(y + 1) / h);
        if (top <= 0.0)
            break;
        bottom = bottom < 0.0 ? 0.0 : bottom;
        double proj = SYN_PI / w * (sin(top) * sin(top) - sin(bottom) * sin(bottom));
        for (int x = 0; x < w; ++x) {
            double d[3], rgb[3];
            centre_dir(r, w, h, y, x, d);
            sunlit_environment_eval(env, d, camera, rgb);
            e += (0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]) * proj;
        }
    }
    if (camera)
        return e;
    for (int i = 0; i < sunlit_environment_light_count(env); ++i) {
        sunlit_environment_light l;
        sunlit_environment_light_init(&l);
        CHECK_OK(sunlit_environment_get_light(env, i, &l));
        double lum = 0.2126 * l.irradiance_rgb[0] + 0.7152 * l.irradiance_rgb[1] +
                     0.0722 * l.irradiance_rgb[2];
        e += lum * l.direction[2];
    }
    return e;
}

/* Energy through the chain: detection, residual + lights, the rotation,
 * the strength: the horizontal irradiance of the original map within 1e-4. */
static void test_energy(void)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 512;
    sp.supersampling = 2;
    sp.threads = 1;
    sp.sun_elevation_deg = 40.0;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    double lux;
    CHECK_OK(sunlit_image_horizontal_illuminance(sky, &lux)); /* nits_per_unit is 1 */
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(sky, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) >= 1);
    double r[9];
    sunlit_environment_rotation_z(-65.0, r);
    const double strength = 1.7;
    sunlit_environment *env = make_env(sky, ex, r, strength);
    CHECK(sunlit_environment_light_count(env) == sunlit_extraction_source_count(ex));
    double with_lights = horizontal_irradiance(env, r, 512, 256, 0);
    double camera = horizontal_irradiance(env, r, 512, 256, 1);
    printf("  energy: original %.8g lx, residual + lights %.8g, camera %.8g (x strength)\n",
           lux, with_lights / strength, camera / strength);
    CHECK_REL(with_lights, strength * lux, 1e-4);
    CHECK_REL(camera, strength * lux, 1e-9);
    /* The sun is the brightest light, a cone of the sun's radius. */
    sunlit_environment_light sun;
    sunlit_environment_light_init(&sun);
    CHECK_OK(sunlit_environment_get_light(env, 0, &sun));
    CHECK(sun.is_sun == 1);
    CHECK_NEAR(sun.cone_half_angle_deg, 0.2666, 1e-3);
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    CHECK_OK(sunlit_environment_get_info(env, &info));
    CHECK(info.uses_extraction == 1 && info.changed_pixels > 0);
    CHECK(info.lights_power > info.map_power); /* a clear sky's sun outshines it */
    CHECK(info.camera_map_power > info.map_power);
    /* Sampling data within 8 bytes per pixel. */
    CHECK((double)info.sampler_bytes / (512.0 * 256.0) <= 8.0);
    sunlit_environment_destroy(env);

    /* Extraction off: the original map lights the scene, with no light. */
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    p.use_extraction = 0;
    env = NULL;
    CHECK_OK(sunlit_environment_create(sky, ex, &p, &env));
    CHECK(sunlit_environment_light_count(env) == 0);
    CHECK_REL(horizontal_irradiance(env, IDENTITY, 512, 256, 0), lux, 1e-9);
    sunlit_environment_info_init(&info);
    CHECK_OK(sunlit_environment_get_info(env, &info));
    CHECK(info.uses_extraction == 0 && info.changed_pixels == 0);
    CHECK_REL(info.map_power, info.camera_map_power, 1e-12);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(sky);
}

/* A source at image azimuth A appears at world azimuth A + theta, for the
 * lights and for the lookups, and sunlit_sky_render's hdri_rotation_deg
 * agrees: a sky drawn for a world sun azimuth comes back there. */
static void test_rotation(void)
{
    const double theta = 40.0, a = 70.0, e = 30.0;
    sunlit_image *m = syn_uniform(360, 180, 0.05f);
    double d[3];
    sunlit_elevation_azimuth_to_direction(e, a, d);
    syn_add_disc(m, d, 1.5 * SYN_DEG, 5e4, 8);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(m, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 1);
    sunlit_source s;
    sunlit_source_init(&s);
    CHECK_OK(sunlit_extraction_source(ex, 0, &s));
    double r[9];
    sunlit_environment_rotation_z(theta, r);
    sunlit_environment *env = make_env(m, ex, r, 1.0);
    sunlit_environment_light l;
    sunlit_environment_light_init(&l);
    CHECK_OK(sunlit_environment_get_light(env, 0, &l));
    double le, la;
    sunlit_direction_to_elevation_azimuth(l.direction, &le, &la);
    CHECK_NEAR(le, s.elevation_deg, 1e-9);
    CHECK_NEAR(la, s.azimuth_deg + theta, 1e-9);
    CHECK_NEAR(s.azimuth_deg, a, 0.05);
    /* Camera rays see the disc at the world azimuth, lighting rays its fill. */
    double w[3], cam[3], lit[3];
    sunlit_elevation_azimuth_to_direction(e, a + theta, w);
    CHECK_OK(sunlit_environment_eval(env, w, 1, cam));
    CHECK_OK(sunlit_environment_eval(env, w, 0, lit));
    CHECK(cam[1] > 1e4 && lit[1] < 1.0);
    sunlit_elevation_azimuth_to_direction(e, a, w); /* the unrotated place: sky */
    CHECK_OK(sunlit_environment_eval(env, w, 1, cam));
    CHECK(cam[1] < 1.0);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(m);

    /* The sky module's convention, through detection. */
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 256;
    sp.supersampling = 1;
    sp.threads = 1;
    sp.sun_azimuth_deg = 200.0;
    sp.hdri_rotation_deg = theta;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    CHECK_OK(sunlit_detect(sky, NULL, &ex));
    env = make_env(sky, ex, r, 1.0);
    CHECK_OK(sunlit_environment_get_light(env, 0, &l));
    CHECK_OK(sunlit_extraction_source(ex, 0, &s));
    sunlit_direction_to_elevation_azimuth(l.direction, &le, &la);
    CHECK_NEAR(la, s.azimuth_deg + theta, 1e-9);
    /* Detection's centroid on 1.4 degree pixels: within a pixel. */
    CHECK_NEAR(la, 200.0, 0.7);
    CHECK_NEAR(le, sp.sun_elevation_deg, 0.7);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(sky);
}

/* NaN, Inf and negative pixels: the same rule in the weights and the
 * lookups (black when invalid, negative channels clamped when valid). */
static void test_invalid_pixels(void)
{
    const int w = 16, h = 8;
    sunlit_image *m = syn_uniform(w, h, 1.0f);
    float *p = sunlit_image_pixels_mutable(m);
    float *nan_px = p + (2 * w + 3) * 3, *neg_px = p + (3 * w + 5) * 3,
          *clamp_px = p + (4 * w + 7) * 3, *inf_px = p + (5 * w + 1) * 3;
    nan_px[1] = NAN;
    neg_px[0] = neg_px[1] = neg_px[2] = -2.0f;
    clamp_px[0] = 4.0f;
    clamp_px[1] = 2.0f;
    clamp_px[2] = -0.1f; /* luminance stays positive: clamped to (4, 2, 0) */
    inf_px[0] = INFINITY;
    sunlit_environment *env = make_env(m, NULL, IDENTITY, 1.0);
    /* Expected weights under the rule. */
    double total = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float *q = p + (y * w + x) * 3;
            double lum = 0.7152 * 1.0 + 0.2126 + 0.0722;
            if (q == nan_px || q == neg_px || q == inf_px)
                lum = 0.0;
            else if (q == clamp_px)
                lum = 0.2126 * 4.0 + 0.7152 * 2.0;
            total += lum * sunlit_equirect_pixel_solid_angle(w, h, y);
        }
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    CHECK_OK(sunlit_environment_get_info(env, &info));
    CHECK_REL(info.map_power, total, 1e-12);
    struct {
        int row, column;
        double rgb[3];
    } cases[] = {{2, 3, {0, 0, 0}}, {3, 5, {0, 0, 0}}, {4, 7, {4, 2, 0}}, {5, 1, {0, 0, 0}},
                 {6, 6, {1, 1, 1}}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; ++i) {
        double d[3], rgb[3], cam[3], pdf;
        centre_dir(IDENTITY, w, h, cases[i].row, cases[i].column, d);
        CHECK_OK(sunlit_environment_eval(env, d, 0, rgb));
        CHECK_OK(sunlit_environment_eval(env, d, 1, cam));
        CHECK_OK(sunlit_environment_pdf(env, d, &pdf));
        double lum = 0.2126 * cases[i].rgb[0] + 0.7152 * cases[i].rgb[1] +
                     0.0722 * cases[i].rgb[2];
        for (int k = 0; k < 3; ++k) {
            CHECK(rgb[k] == cases[i].rgb[k]);
            CHECK(cam[k] == cases[i].rgb[k]);
        }
        /* pdf = weight / total / solid angle = luminance / total. */
        CHECK_REL(pdf + 1e-300, lum / total + 1e-300, 1e-8);
    }
    /* No sample is ever drawn in an invalid pixel, and nothing is NaN. */
    test_rng rng = {99};
    int bad = 0;
    for (int i = 0; i < 20000; ++i) {
        double d[3], rgb[3], pdf;
        sunlit_environment_sample(env, test_rng_next(&rng), test_rng_next(&rng), d, rgb, &pdf);
        if (!(pdf > 0.0) || !isfinite(rgb[0] + rgb[1] + rgb[2]) || !(rgb[0] + rgb[1] > 0.0))
            ++bad;
    }
    CHECK(bad == 0);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(m);
}

/* A black map (and one of invalid pixels only): zero power, pdf 0, no NaN. */
static void test_black(void)
{
    for (int variant = 0; variant < 2; ++variant) {
        sunlit_image *m = syn_uniform(8, 4, variant ? NAN : 0.0f);
        sunlit_environment *env = make_env(m, NULL, IDENTITY, 1.0);
        sunlit_environment_info info;
        sunlit_environment_info_init(&info);
        CHECK_OK(sunlit_environment_get_info(env, &info));
        CHECK(info.map_power == 0.0);
        double d[3], rgb[3], pdf = -1.0;
        CHECK_OK(sunlit_environment_sample(env, 0.3, 0.7, d, rgb, &pdf));
        CHECK(pdf == 0.0 && rgb[0] == 0.0 && rgb[1] == 0.0 && rgb[2] == 0.0);
        CHECK(d[2] == 1.0);
        CHECK_OK(sunlit_environment_pdf(env, d, &pdf));
        CHECK(pdf == 0.0);
        CHECK_OK(sunlit_environment_eval(env, d, 1, rgb));
        CHECK(rgb[0] == 0.0 && rgb[1] == 0.0 && rgb[2] == 0.0);
        sunlit_environment_destroy(env);
        sunlit_image_destroy(m);
    }
}

/* Cone lights: directions inside the cone, uniform in solid angle
 * (chi-square over 1 - cos and the azimuth), weight x pdf = radiance, and
 * the cone delivers exactly the irradiance at normal incidence; deltas. */
static void test_lights(void)
{
    sunlit_image *m = syn_uniform(720, 360, 0.02f);
    double d[3];
    sunlit_elevation_azimuth_to_direction(50.0, 120.0, d);
    syn_add_disc(m, d, 2.0 * SYN_DEG, 2e4, 4);
    /* A second, dimmer disc: not the sun, so its cone is its measured core
     * (the sun's is the true solar radius). */
    sunlit_elevation_azimuth_to_direction(25.0, 300.0, d);
    syn_add_disc(m, d, 2.0 * SYN_DEG, 1e4, 4);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(m, NULL, &ex));
    CHECK(sunlit_extraction_source_count(ex) == 2);
    if (sunlit_extraction_source_count(ex) != 2) {
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(m);
        return;
    }
    const int lamp = 1;
    sunlit_source s;
    sunlit_source_init(&s);
    CHECK_OK(sunlit_extraction_source(ex, lamp, &s));
    CHECK(s.is_sun == 0);
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    p.strength = 0.5;
    p.source_scale = 3.0;
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(m, ex, &p, &env));
    sunlit_environment_light l;
    sunlit_environment_light_init(&l);
    CHECK_OK(sunlit_environment_get_light(env, lamp, &l));
    CHECK(l.cone_half_angle_deg > 1.0 && l.is_sun == 0);
    CHECK_NEAR(l.cone_half_angle_deg, s.disc_radius_deg, 1e-12);
    for (int k = 0; k < 3; ++k)
        CHECK_REL(l.irradiance_rgb[k], 1.5 * s.irradiance_rgb[k], 1e-12);
    double alpha = l.cone_half_angle_deg * SYN_DEG;
    CHECK_REL(l.solid_angle_sr, syn_cap_solid_angle(alpha), 1e-9);
    CHECK_REL(l.radiance_rgb[1] * SYN_PI * sin(alpha) * sin(alpha), l.irradiance_rgb[1], 1e-12);
    enum { NB = 10 };
    double observed[NB * NB] = {0}, expected[NB * NB];
    for (int k = 0; k < NB * NB; ++k)
        expected[k] = 50000.0 / (NB * NB);
    double t[3], b[3];
    /* A frame around the axis for the azimuth inside the cone. */
    double up[3] = {0, 0, 1}, n = 0;
    t[0] = up[1] * l.direction[2] - up[2] * l.direction[1];
    t[1] = up[2] * l.direction[0] - up[0] * l.direction[2];
    t[2] = up[0] * l.direction[1] - up[1] * l.direction[0];
    n = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (int k = 0; k < 3; ++k)
        t[k] /= n;
    b[0] = l.direction[1] * t[2] - l.direction[2] * t[1];
    b[1] = l.direction[2] * t[0] - l.direction[0] * t[2];
    b[2] = l.direction[0] * t[1] - l.direction[1] * t[0];
    test_rng rng = {5};
    double irradiance = 0.0;
    int outside = 0, inconsistent = 0;
    for (int i = 0; i < 50000; ++i) {
        double w[3], weight[3], pdf, rad[3], pdf2;
        CHECK_OK(sunlit_environment_light_sample(env, lamp, test_rng_next(&rng),
                                                 test_rng_next(&rng), w, weight, &pdf));
        double c = w[0] * l.direction[0] + w[1] * l.direction[1] + w[2] * l.direction[2];
        if (c < cos(alpha) - 1e-12)
            ++outside;
        sunlit_environment_light_eval(env, lamp, w, rad, &pdf2);
        if (fabs(pdf - pdf2) > 1e-12 * pdf ||
            fabs(weight[1] * pdf - l.radiance_rgb[1]) > 1e-9 * l.radiance_rgb[1])
            ++inconsistent;
        irradiance += weight[1] * c / 50000.0;
        double x = w[0] * t[0] + w[1] * t[1] + w[2] * t[2];
        double y = w[0] * b[0] + w[1] * b[1] + w[2] * b[2];
        int i_h = (int)((1.0 - c) / (1.0 - cos(alpha)) * NB);
        int i_phi = (int)((atan2(y, x) + SYN_PI) / (2 * SYN_PI) * NB);
        i_h = i_h >= NB ? NB - 1 : i_h;
        i_phi = i_phi >= NB ? NB - 1 : i_phi;
        observed[i_h * NB + i_phi] += 1.0;
    }
    CHECK(outside == 0);
    CHECK(inconsistent == 0);
    CHECK_REL(irradiance, l.irradiance_rgb[1], 1e-5);
    int dof;
    double pv = test_chi2_pvalue(observed, expected, NB * NB, &dof);
    printf("  chi2 cone sampling: dof %d, p = %.4g\n", dof, pv);
    CHECK(pv > CHI2_ALPHA);
    /* Outside the cone: no radiance, no density. */
    double far[3] = {-l.direction[0], -l.direction[1], -l.direction[2]}, rad[3], pdf;
    CHECK_OK(sunlit_environment_light_eval(env, lamp, far, rad, &pdf));
    CHECK(rad[0] == 0.0 && pdf == 0.0);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(m);

    /* The real sun of a CIE sky: a cone of 0.2666 deg that still delivers its
     * irradiance exactly (1 - cos alpha kept without cancellation). */
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 256;
    sp.supersampling = 1;
    sp.threads = 1;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    CHECK_OK(sunlit_detect(sky, NULL, &ex));
    env = make_env(sky, ex, IDENTITY, 1.0);
    CHECK_OK(sunlit_environment_get_light(env, 0, &l));
    double sum = 0.0;
    for (int i = 0; i < 4096; ++i) {
        double w[3], weight[3];
        sunlit_environment_light_sample(env, 0, (i + 0.5) / 4096, (i * 0.618034) - floor(i * 0.618034), w, weight, &pdf);
        sum += weight[0] * (w[0] * l.direction[0] + w[1] * l.direction[1] + w[2] * l.direction[2]);
    }
    CHECK_REL(sum / 4096, l.irradiance_rgb[0], 1e-9);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(sky);
}

static void test_bad_input(void)
{
    sunlit_image *m = syn_uniform(8, 4, 1.0f);
    sunlit_environment *env = NULL;
    sunlit_environment_params p;
    CHECK_STATUS(sunlit_environment_create(NULL, NULL, NULL, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "map") != NULL);
    CHECK_STATUS(sunlit_environment_create(m, NULL, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_params_init(&p);
    p.rotation[0] = 2.0;
    CHECK_STATUS(sunlit_environment_create(m, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "rotation") != NULL);
    sunlit_environment_params_init(&p);
    p.rotation[0] = -1.0; /* a mirror: orthonormal, determinant -1 */
    CHECK_STATUS(sunlit_environment_create(m, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_params_init(&p);
    p.rotation[4] = NAN;
    CHECK_STATUS(sunlit_environment_create(m, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_params_init(&p);
    p.strength = NAN;
    CHECK_STATUS(sunlit_environment_create(m, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "strength") != NULL);
    sunlit_environment_params_init(&p);
    p.source_scale = -1.0;
    CHECK_STATUS(sunlit_environment_create(m, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_params_init(&p);
    p.size = 0; /* never initialised */
    CHECK_STATUS(sunlit_environment_create(m, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "size") != NULL);
    CHECK(env == NULL);
    /* An extraction of another map. */
    sunlit_image *other = syn_uniform(256, 128, 0.02f);
    double sun[3] = {0.5, 0.5, 0.7071};
    syn_add_disc(other, sun, 2 * SYN_DEG, 2e4, 4);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(other, NULL, &ex));
    CHECK_STATUS(sunlit_environment_create(m, ex, NULL, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(env == NULL);

    CHECK_OK(sunlit_environment_create(m, NULL, NULL, &env));
    double d[3] = {NAN, 0, 1}, zero[3] = {0, 0, 0}, rgb[3], pdf, w[3];
    CHECK_STATUS(sunlit_environment_eval(env, d, 0, rgb), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_eval(env, zero, 0, rgb), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_eval(env, NULL, 0, rgb), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_pdf(env, zero, &pdf), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_pdf(NULL, sun, &pdf), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_sample(env, NAN, 0.5, w, rgb, &pdf),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_sample(env, 0.5, 1.5, w, rgb, &pdf),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_sample(env, 0.5, 0.5, NULL, rgb, &pdf),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_light l;
    sunlit_environment_light_init(&l);
    CHECK(sunlit_environment_light_count(env) == 0);
    CHECK(sunlit_environment_light_count(NULL) == 0);
    CHECK_STATUS(sunlit_environment_get_light(env, 0, &l), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "out of range") != NULL);
    CHECK_STATUS(sunlit_environment_light_sample(env, 0, 0.5, 0.5, w, rgb, &pdf),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    info.size = 3;
    CHECK_STATUS(sunlit_environment_get_info(env, &info), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_get_info(NULL, &info), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_destroy(env);
    sunlit_environment_destroy(NULL);

    /* A light index check on an environment that has one. */
    env = make_env(other, ex, IDENTITY, 1.0);
    CHECK(sunlit_environment_light_count(env) == 1);
    CHECK_STATUS(sunlit_environment_get_light(env, 1, &l), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_get_light(env, -1, &l), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_environment_light_eval(env, 0, zero, rgb, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    l.size = 0;
    CHECK_STATUS(sunlit_environment_get_light(env, 0, &l), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(other);
    sunlit_image_destroy(m);
}

/* Blender's bundled worlds (blender-data, CC0; lossy DWAB: negative
 * channels, and in some maps pixels of negative luminance): energy through
 * detection and the environment, and a sampler that never draws a pixel of
 * no density nor returns NaN. */
static void test_blender_worlds(void)
{
    const char *dir = "/usr/share/blender/datafiles/studiolights/world";
    const char *names[] = {"forest", "sunrise", "city", "courtyard"};
    for (size_t i = 0; i < sizeof names / sizeof *names; ++i) {
        char path[256];
        snprintf(path, sizeof path, "%s/%s.exr", dir, names[i]);
        sunlit_image *map = NULL;
        if (sunlit_image_load(path, &map) != SUNLIT_OK) {
            printf("  %s: not installed (%s)\n", names[i], sunlit_last_error());
            continue;
        }
        int w = sunlit_image_width(map), h = sunlit_image_height(map);
        double lux;
        CHECK_OK(sunlit_image_horizontal_illuminance(map, &lux));
        lux /= sunlit_image_nits_per_unit(map, NULL);
        sunlit_extraction *ex = NULL;
        CHECK_OK(sunlit_detect(map, NULL, &ex));
        double r[9];
        sunlit_environment_rotation_z(120.0, r);
        sunlit_environment *env = make_env(map, ex, r, 1.0);
        double chain = horizontal_irradiance(env, r, w, h, 0);
        double camera = horizontal_irradiance(env, r, w, h, 1);
        printf("  %s: %d sources, E_h original %.8g, residual + lights %.8g (%.2e), camera %.8g\n",
               names[i], sunlit_extraction_source_count(ex), lux, chain, chain / lux - 1.0,
               camera);
        CHECK_REL(camera, lux, 1e-9);
        CHECK_REL(chain, lux, 1e-4);
        test_rng rng = {7 + i};
        int bad = 0;
        for (int k = 0; k < 20000; ++k) {
            double d[3], rgb[3], pdf;
            sunlit_environment_sample(env, test_rng_next(&rng), test_rng_next(&rng), d, rgb, &pdf);
            if (!(pdf > 0.0) || !isfinite(pdf) || !isfinite(rgb[0] + rgb[1] + rgb[2]))
                ++bad;
        }
        CHECK(bad == 0);
        sunlit_environment_destroy(env);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(map);
    }
}

/* A corrected source looks corrected: with source_scale s, what camera
 * rays see of the sun (and mirrors reflect) is residual + s (original -
 * residual), the same s as the parallel light's irradiance; the camera's
 * integral over the sphere then equals the lighting map's plus the
 * scaled lights'. */
static void test_scaled_camera_sources(void)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 256;
    sp.supersampling = 1;
    sp.threads = 1;
    sp.sun_elevation_deg = 30.0;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(sky, NULL, &ex));
    sunlit_source sun;
    sunlit_source_init(&sun);
    CHECK_OK(sunlit_extraction_source(ex, 0, &sun));
    const double scale = 4.0;
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    sunlit_environment *plain = NULL, *scaled = NULL;
    CHECK_OK(sunlit_environment_create(sky, ex, &p, &plain));
    p.source_scale = scale;
    CHECK_OK(sunlit_environment_create(sky, ex, &p, &scaled));
    double original[3], residual[3], seen[3], far[3], far_plain[3];
    CHECK_OK(sunlit_environment_eval(plain, sun.direction, 1, original));
    CHECK_OK(sunlit_environment_eval(plain, sun.direction, 0, residual));
    CHECK_OK(sunlit_environment_eval(scaled, sun.direction, 1, seen));
    for (int c = 0; c < 3; ++c)
        CHECK_REL(seen[c], residual[c] + scale * (original[c] - residual[c]), 1e-6);
    CHECK(seen[1] > 3.0 * original[1]); /* the sun holds nearly all of its pixel */
    /* Away from the sun nothing changes. */
    const double zenith[3] = {0.0, 0.0, 1.0};
    CHECK_OK(sunlit_environment_eval(scaled, zenith, 1, far));
    CHECK_OK(sunlit_environment_eval(plain, zenith, 1, far_plain));
    for (int c = 0; c < 3; ++c)
        CHECK(far[c] == far_plain[c]);
    sunlit_environment_info a, b;
    sunlit_environment_info_init(&a);
    sunlit_environment_info_init(&b);
    CHECK_OK(sunlit_environment_get_info(plain, &a));
    CHECK_OK(sunlit_environment_get_info(scaled, &b));
    CHECK_REL(b.lights_power, scale * a.lights_power, 1e-9);
    CHECK_REL(b.camera_map_power - b.map_power, scale * (a.camera_map_power - a.map_power),
              1e-5);
    sunlit_environment_destroy(plain);
    sunlit_environment_destroy(scaled);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(sky);
}

int main(void)
{
    test_sampler_chi2();
    test_pdf_normalised();
    test_energy();
    test_scaled_camera_sources();
    test_rotation();
    test_invalid_pixels();
    test_black();
    test_lights();
    test_bad_input();
    test_blender_worlds();
    return check_report("test_environment");
}
