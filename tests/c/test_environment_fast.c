/*
 * test_environment_fast.c — the tracer's float fast paths of the
 * environment (environment.h), which the shared library does not export:
 * a white-box test, linked with the library's object files
 * (CMakeLists.txt, SUNLIT_WHITEBOX_TESTS). The float path must agree with
 * itself exactly (a sample's pdf is pdf_f of the float direction returned,
 * its rgb eval_f of it; the combined eval_pdf_f is eval_f and pdf_f), with
 * the public double path to float precision, and be distributed as its pdf
 * says (chi-square).
 */

#include "environment/environment.h"
#include "image/image.h"
#include "sampling/sampling.h"

#include "check.h"
#include "chi2.h"

#include <stdlib.h>
#include <string.h>

/* Bonferroni over this file's 2 chi-square tests at 1 %. */
#define CHI2_ALPHA (0.01 / 2)

static sunlit_image *sky_map(int width)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = width;
    sp.supersampling = 1;
    sp.threads = 1;
    sp.sun_elevation_deg = 35.0;
    sunlit_image *sky = NULL;
    CHECK(sunlit_sky_render(&sp, &sky, NULL, NULL) == SUNLIT_OK);
    return sky;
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

static float unit_float(test_rng *rng)
{
    float u = (float)test_rng_next(rng);
    return u >= 1.0f ? 0x1.fffffep-1f : u;
}

/* Samples of the float path against themselves and the double path.
 * Counts: self_mismatch, a sample whose pdf or rgb is not pdf_f / eval_f /
 * eval_pdf_f of its direction; zero, pdf 0; far, a density off the double
 * sample's of the same numbers (the float lookup of the direction found
 * another pixel than the one drawn) or a point off it by more than a
 * pixel. Returns the number whose float direction lies in another pixel
 * than the one drawn, by the double lookup of that direction (which has
 * 1e-9 of a pixel to spare against the float margin). */
static int float_against_double(const sunlit_environment *env, int samples, uint64_t seed,
                                int *self_mismatch, int *zero, int *far)
{
    test_rng rng = {seed};
    int moved = 0;
    for (int i = 0; i < samples; ++i) {
        float u1 = unit_float(&rng), u2 = unit_float(&rng);
        float d[3], rgb[3], look[3], rgb2[3], pdf2;
        float pdf = sunlit__environment_sample_f(env, u1, u2, d, rgb);
        sunlit__environment_eval_f(env, d, 0, look);
        sunlit__environment_eval_pdf_f(env, d, 0, rgb2, &pdf2);
        if (pdf != sunlit__environment_pdf_f(env, d) || memcmp(rgb, look, sizeof rgb) != 0 ||
            pdf2 != pdf || memcmp(rgb2, rgb, sizeof rgb) != 0)
            ++*self_mismatch;
        if (!(pdf > 0.0f))
            ++*zero;
        /* The double path on the same numbers draws the same pixel, so the
         * same density to float rounding, at a point within the pixel. */
        double dd[3], rgb_d[3];
        double pdf_d = sunlit__environment_sample(env, u1, u2, dd, rgb_d);
        double gap = fmax(fabs(dd[0] - d[0]), fmax(fabs(dd[1] - d[1]), fabs(dd[2] - d[2])));
        if (fabs(pdf - pdf_d) > 1e-6 * pdf_d || gap > 2.0 * SUNLIT__PI / env->width)
            ++*far;
        double df[3] = {d[0], d[1], d[2]};
        if (sunlit__environment_pdf(env, df) != pdf_d)
            ++moved;
    }
    return moved;
}

static void test_float_paths(void)
{
    sunlit_image *sky = sky_map(256);
    if (!sky)
        return;
    /* A rotation about Z (what Blender's HDRI rotation gives): every float
     * sample lands inside the pixel drawn, by construction. */
    double r[9];
    sunlit_environment_rotation_z(33.0, r);
    sunlit_environment *env = make_env(sky, NULL, r, 0.75);
    int self_mismatch = 0, zero = 0, far = 0;
    int moved = float_against_double(env, 100000, 21, &self_mismatch, &zero, &far);
    printf("  rotation about Z: %d of 100000 float samples left their pixel\n", moved);
    CHECK(self_mismatch == 0);
    CHECK(zero == 0);
    CHECK(far == 0);
    CHECK(moved == 0);
    sunlit_environment_destroy(env);

    /* A tilted rotation (the sky's light is mostly away from the poles:
     * every sample lands inside), and a map whose light is all in the
     * zenith and nadir rows under it, where the float rotation's rounding
     * (2^-24 of the z it mixes into x and y) is largest against the
     * narrow azimuth and z range of a pixel: there the float lookup of a
     * sample may find a neighbour. The promise (pdf and rgb those of the
     * returned direction's own lookup) holds for every sample; how many
     * found a neighbour is printed and bounded (1 %), and a pdf of 0 (a
     * black neighbour: the integrator drops the sample) only among them. */
    const double c = cos(0.4), s = sin(0.4);
    const double tilt[9] = {1, 0, 0, 0, c, -s, 0, s, c};
    env = make_env(sky, NULL, tilt, 1.0);
    self_mismatch = zero = far = 0;
    moved = float_against_double(env, 100000, 22, &self_mismatch, &zero, &far);
    printf("  tilted rotation: %d of 100000 float samples left their pixel\n", moved);
    CHECK(self_mismatch == 0);
    CHECK(zero == 0);
    CHECK(far == 0);
    CHECK(moved == 0);
    sunlit_environment_destroy(env);

    sunlit_image *poles = NULL;
    CHECK_OK(sunlit_image_create(256, 128, NULL, &poles));
    float *p = sunlit_image_pixels_mutable(poles);
    for (int x = 0; x < 256; ++x)
        for (int k = 0; k < 3; ++k) {
            p[3 * x + k] = 1.0f + (x % 3);
            p[3 * ((size_t)127 * 256 + x) + k] = 2.0f;
        }
    /* The same map under a rotation about Z, where sample_f skips its
     * lookup (the point lies in the pixel drawn by construction) but at
     * the poles themselves: every sample must still be its own lookup's. */
    env = make_env(poles, NULL, r, 1.0);
    self_mismatch = zero = far = 0;
    moved = float_against_double(env, 100000, 24, &self_mismatch, &zero, &far);
    printf("  rotation about Z, light in the pole rows: %d of 100000 float samples looked "
           "up as a neighbour; %d left their pixel\n", far, moved);
    CHECK(self_mismatch == 0);
    CHECK(zero == 0);
    CHECK(far == 0);
    CHECK(moved == 0);
    sunlit_environment_destroy(env);

    env = make_env(poles, NULL, tilt, 1.0);
    self_mismatch = zero = far = 0;
    moved = float_against_double(env, 100000, 23, &self_mismatch, &zero, &far);
    printf("  tilted rotation, light in the pole rows: %d of 100000 float samples looked "
           "up as a neighbour (%d with pdf 0); %d left their pixel\n", far, zero, moved);
    CHECK(self_mismatch == 0);
    CHECK(far < 1000);
    CHECK(zero <= far);
    CHECK(moved == 0);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(poles);

    /* Light sampling helper on a delta built by hand. */
    sunlit__environment_light l;
    memset(&l, 0, sizeof l);
    l.direction[2] = 1.0;
    l.irradiance[0] = l.irradiance[1] = l.irradiance[2] = 2.0;
    double w[3], weight[3], pdf;
    sunlit__environment_light_sample(&l, 0.3, 0.6, w, weight, &pdf);
    CHECK(pdf == 0.0 && w[2] == 1.0 && weight[1] == 2.0);
    sunlit_image_destroy(sky);
}

/* The combined call of an escaped ray against the two separate ones, bit
 * for bit, on directions all over the sphere (and on the axes, the poles
 * and the seam), for lighting and camera rays, with an extraction so that
 * the two maps differ; and the float lookups against the double ones: the
 * same pixel but within float rounding of an edge. */
static void test_combined(void)
{
    sunlit_image *sky = sky_map(512);
    if (!sky)
        return;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(sky, NULL, &ex));
    double r[9];
    sunlit_environment_rotation_z(-65.0, r);
    sunlit_environment *env = make_env(sky, ex, r, 1.7);
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    CHECK_OK(sunlit_environment_get_info(env, &info));
    CHECK(info.changed_pixels > 0);
    test_rng rng = {31};
    int differ = 0, off_double = 0, camera_sun = 0;
    const int n = 200000;
    for (int i = 0; i < n + 6; ++i) {
        float d[3];
        if (i < 6) {
            d[0] = d[1] = d[2] = 0.0f;
            d[i / 2] = (i % 2) ? -1.0f : 1.0f;
        } else {
            double z = 2.0 * test_rng_next(&rng) - 1.0, phi = 2.0 * SUNLIT__PI * test_rng_next(&rng);
            double q = sqrt(1.0 - z * z);
            d[0] = (float)(q * cos(phi));
            d[1] = (float)(q * sin(phi));
            d[2] = (float)z;
        }
        for (int camera = 0; camera < 2; ++camera) {
            float rgb[3], rgb2[3], pdf;
            sunlit__environment_eval_f(env, d, camera, rgb);
            sunlit__environment_eval_pdf_f(env, d, camera, rgb2, &pdf);
            if (memcmp(rgb, rgb2, sizeof rgb) != 0 || pdf != sunlit__environment_pdf_f(env, d))
                ++differ;
            double dd[3] = {d[0], d[1], d[2]}, rgb_d[3];
            sunlit__environment_eval(env, dd, camera, rgb_d);
            double pdf_d = sunlit__environment_pdf(env, dd);
            if (fabs(pdf - pdf_d) > 1e-6 * pdf_d || fabs(rgb[1] - rgb_d[1]) > 1e-6 * rgb_d[1])
                ++off_double;
            if (camera && rgb[1] > 1e3f * rgb2[1] + 1.0f)
                ++camera_sun;
        }
    }
    printf("  combined call: %d of %d lookups differ from eval_f + pdf_f; %d off the double "
           "lookups' pixel\n", differ, 2 * (n + 6), off_double);
    CHECK(differ == 0);
    /* A point within float rounding of an edge: about 2 x 1e-7 x (W + H)
     * per pixel width of the lookups, 1e-4 of them at most. */
    CHECK(off_double < 40);
    sunlit_environment_destroy(env);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(sky);
}

/* The float sampler against its pdf: bins are the pixels of a 128 x 64
 * sky under a rotation about Z, each split in halves of equal solid angle
 * in azimuth and in z (as test_environment.c's chi-square), so the test
 * sees which pixel is drawn and that the clamped point is still uniform
 * inside it to the resolution of halves. The pixel of a sample is its
 * float lookup's (pdf_f and eval_f agree with it, test above); the halves
 * from the double geometry of the float direction. */
static void test_float_chi2(const double rotation[9], uint64_t seed)
{
    const int w = 128, h = 64, samples = 400000;
    sunlit_image *sky = sky_map(w);
    if (!sky)
        return;
    sunlit_environment *env = make_env(sky, NULL, rotation, 2.0);
    double *observed = calloc((size_t)w * h * 4, sizeof(double));
    double *expected = calloc((size_t)w * h * 4, sizeof(double));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double d[3], world[3];
            sunlit_equirect_direction((x + 0.5) / w, (y + 0.5) / h, d);
            for (int i = 0; i < 3; ++i)
                world[i] = rotation[3 * i] * d[0] + rotation[3 * i + 1] * d[1] +
                           rotation[3 * i + 2] * d[2];
            double pmf = sunlit__environment_pdf(env, world) *
                         sunlit_equirect_pixel_solid_angle(w, h, y);
            for (int k = 0; k < 4; ++k)
                expected[((size_t)y * w + x) * 4 + k] = samples * pmf / 4.0;
        }
    test_rng rng = {seed};
    for (int i = 0; i < samples; ++i) {
        float d[3], rgb[3];
        sunlit__environment_sample_f(env, unit_float(&rng), unit_float(&rng), d, rgb);
        double img[3], u, v;
        for (int k = 0; k < 3; ++k)
            img[k] = rotation[k] * d[0] + rotation[3 + k] * d[1] + rotation[6 + k] * d[2];
        sunlit_equirect_uv(img, &u, &v);
        int x = (int)(u * w), y = (int)(v * h);
        x = x >= w ? w - 1 : x;
        y = y >= h ? h - 1 : y;
        double z_top = sin(SUNLIT__PI * (0.5 - (double)y / h));
        double z_bottom = sin(SUNLIT__PI * (0.5 - (double)(y + 1) / h));
        int half_a = u * w - x >= 0.5;
        int half_b = (z_top - img[2]) / (z_top - z_bottom) >= 0.5;
        observed[((size_t)y * w + x) * 4 + 2 * half_a + half_b] += 1.0;
    }
    int dof;
    double p = test_chi2_pvalue(observed, expected, w * h * 4, &dof);
    printf("  float sampler chi2 %dx%d map: dof %d, p = %.4g\n", w, h, dof, p);
    CHECK(p > CHI2_ALPHA);
    free(observed);
    free(expected);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(sky);
}

int main(void)
{
    test_float_paths();
    test_combined();
    double r[9];
    sunlit_environment_rotation_z(23.0, r);
    test_float_chi2(r, 41);
    const double c = cos(0.7), s = sin(0.7);
    const double tilt[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    test_float_chi2(tilt, 42);
    return check_report("test_environment_fast");
}
