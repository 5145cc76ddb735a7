/*
 * test_environment_interpolation.c — the environment's Linear and Cubic
 * interpolation (sunlit_environment_params.interpolation, Cycles' kernels
 * of kernel/device/cpu/image.h) and the resampling of a panorama through a
 * non-rigid Mapping node (sunlit_equirect_remap). White-box (linked with
 * the library's objects, CMakeLists.txt SUNLIT_WHITEBOX_TESTS) to check the
 * tracer's float paths read the same interpolated radiance as the public
 * double calls.
 */

#include "environment/environment.h"

#include "check.h"
#include "test_random.h"

#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static sunlit_image *make_map(int w, int h, const float *rgb)
{
    sunlit_image *img = NULL;
    CHECK_OK(sunlit_image_create(w, h, rgb, &img));
    return img;
}

static sunlit_environment *make_env(const sunlit_image *map, int interpolation,
                                    const double *rotation)
{
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    p.interpolation = interpolation;
    if (rotation)
        memcpy(p.rotation, rotation, sizeof p.rotation);
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(map, NULL, &p, &env));
    return env;
}

/* The world (= image, identity rotation) direction of continuous pixel
 * position (x, y) of a w x h map. */
static void direction_at(int w, int h, double x, double y, double d[3])
{
    sunlit_equirect_direction(x / w, y / h, d);
}

static double eval_channel(const sunlit_environment *env, double x, double y, int w, int h,
                           int channel)
{
    double d[3], rgb[3];
    direction_at(w, h, x, y, d);
    CHECK_OK(sunlit_environment_eval(env, d, 0, rgb));
    return rgb[channel];
}

static float *random_pixels(int w, int h, uint64_t seed)
{
    float *rgb = malloc(sizeof(float) * 3 * (size_t)w * h);
    uint64_t s = seed;
    for (int i = 0; i < 3 * w * h; ++i)
        rgb[i] = (float)(0.1 + 4.0 * test_next_uniform(&s));
    return rgb;
}

/* Linear reproduces a pixel at its centre; the cubic B-spline gives the
 * (1, 4, 1) / 6 mix of it and its neighbours per axis (the B-spline's
 * values at the integers), with the wraps of both axes. */
static void test_pixel_centres(void)
{
    const int w = 16, h = 8;
    float *rgb = random_pixels(w, h, 7);
    sunlit_image *map = make_map(w, h, rgb);
    sunlit_environment *linear = make_env(map, SUNLIT_INTERPOLATION_LINEAR, NULL);
    sunlit_environment *cubic = make_env(map, SUNLIT_INTERPOLATION_CUBIC, NULL);
    sunlit_environment *smart = make_env(map, SUNLIT_INTERPOLATION_SMART, NULL);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c)
            for (int k = 0; k < 3; ++k) {
                double at = rgb[3 * (r * w + c) + k];
                CHECK_NEAR(eval_channel(linear, c + 0.5, r + 0.5, w, h, k), at, 1e-5 * at);
                double expected = 0.0;
                const double b[3] = {1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0};
                for (int j = -1; j <= 1; ++j)
                    for (int i = -1; i <= 1; ++i) {
                        int rr = (r + j + h) % h, cc = (c + i + w) % w;
                        expected += b[j + 1] * b[i + 1] * rgb[3 * (rr * w + cc) + k];
                    }
                CHECK_NEAR(eval_channel(cubic, c + 0.5, r + 0.5, w, h, k), expected,
                           1e-5 * expected);
                CHECK_NEAR(eval_channel(smart, c + 0.5, r + 0.5, w, h, k), expected,
                           1e-5 * expected);
            }
    /* Halfway between two centres of a row, Linear is their mean. */
    double mid = eval_channel(linear, 4.0, 3.5, w, h, 1);
    CHECK_NEAR(mid, 0.5 * (rgb[3 * (3 * w + 3) + 1] + rgb[3 * (3 * w + 4) + 1]), 1e-5);
    sunlit_environment_destroy(linear);
    sunlit_environment_destroy(cubic);
    sunlit_environment_destroy(smart);
    sunlit_image_destroy(map);
    free(rgb);
}

/* Continuous across u = 0 / 1 (the back of the panorama), where Closest
 * jumps from the last column to the first. */
static void test_seam(void)
{
    const int w = 12, h = 6;
    float *rgb = random_pixels(w, h, 11);
    for (int r = 0; r < h; ++r) { /* make the jump large */
        rgb[3 * (r * w)] = 10.0f;
        rgb[3 * (r * w + w - 1)] = 0.5f;
    }
    sunlit_image *map = make_map(w, h, rgb);
    const int modes[3] = {SUNLIT_INTERPOLATION_CLOSEST, SUNLIT_INTERPOLATION_LINEAR,
                          SUNLIT_INTERPOLATION_CUBIC};
    for (int m = 0; m < 3; ++m) {
        sunlit_environment *env = make_env(map, modes[m], NULL);
        for (double y = 0.25; y < h; y += 0.5) {
            double left = eval_channel(env, 1e-7, y, w, h, 0);
            double right = eval_channel(env, w - 1e-7, y, w, h, 0);
            if (modes[m] == SUNLIT_INTERPOLATION_CLOSEST)
                CHECK(fabs(left - right) > 1.0);
            else
                CHECK_NEAR(left, right, 1e-4 * left);
        }
        sunlit_environment_destroy(env);
    }
    sunlit_image_destroy(map);
    free(rgb);
}

/* A constant map interpolates to the constant everywhere (the weights sum
 * to 1 on each axis), at the poles and the seam too. */
static void test_constant(void)
{
    const int w = 10, h = 5;
    float *rgb = malloc(sizeof(float) * 3 * w * h);
    for (int i = 0; i < w * h; ++i) {
        rgb[3 * i] = 2.5f;
        rgb[3 * i + 1] = 1.25f;
        rgb[3 * i + 2] = 0.5f;
    }
    sunlit_image *map = make_map(w, h, rgb);
    uint64_t s = 3;
    for (int mode = SUNLIT_INTERPOLATION_LINEAR; mode <= SUNLIT_INTERPOLATION_CUBIC; ++mode) {
        if (mode == SUNLIT_INTERPOLATION_CLOSEST)
            continue;
        sunlit_environment *env = make_env(map, mode, NULL);
        for (int i = 0; i < 2000; ++i) {
            double d[3] = {test_next_uniform(&s) - 0.5, test_next_uniform(&s) - 0.5,
                           test_next_uniform(&s) - 0.5};
            if (i == 0)
                d[0] = d[1] = 0.0; /* a pole */
            double out[3];
            CHECK_OK(sunlit_environment_eval(env, d, 1, out));
            CHECK_NEAR(out[0], 2.5, 1e-5);
            CHECK_NEAR(out[1], 1.25, 1e-5);
            CHECK_NEAR(out[2], 0.5, 1e-5);
        }
        sunlit_environment_destroy(env);
    }
    sunlit_image_destroy(map);
    free(rgb);
}

/* f(d) = 1 + 0.5 x + 0.3 z^2: its integral over the sphere is
 * 4 pi (1 + 0.3 / 3) (x integrates to 0, z^2 to 4 pi / 3). */
static double smooth(const double d[3])
{
    return 1.0 + 0.5 * d[0] + 0.3 * d[2] * d[2];
}

/* The integral of the interpolated map over the sphere, by the midpoint
 * rule in (u, z) (d omega = 2 pi du dz), n x n points. */
static double sphere_integral(const sunlit_environment *env, int n)
{
    double sum = 0.0;
    for (int j = 0; j < n; ++j) {
        double z = 1.0 - 2.0 * (j + 0.5) / n, s = sqrt(1.0 - z * z);
        for (int i = 0; i < n; ++i) {
            double phi = 2.0 * PI * (i + 0.5) / n;
            double d[3] = {s * cos(phi), s * sin(phi), z}, rgb[3];
            sunlit_environment_eval(env, d, 0, rgb);
            sum += rgb[0];
        }
    }
    return sum * 4.0 * PI / ((double)n * n);
}

static void test_energy(void)
{
    const int w = 128, h = 64;
    float *rgb = malloc(sizeof(float) * 3 * w * h);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            double d[3];
            direction_at(w, h, c + 0.5, r + 0.5, d);
            float v = (float)smooth(d);
            for (int k = 0; k < 3; ++k)
                rgb[3 * (r * w + c) + k] = v;
        }
    sunlit_image *map = make_map(w, h, rgb);
    const double exact = 4.0 * PI * 1.1;
    sunlit_environment *linear = make_env(map, SUNLIT_INTERPOLATION_LINEAR, NULL);
    double integral = sphere_integral(linear, 1024);
    printf("energy: Linear %.6f, exact %.6f (relative %.2e)\n", integral, exact,
           integral / exact - 1.0);
    /* Bilinear interpolation of a smooth field errs by O(pixel^2): the
     * pixel is 2.8 degrees, so 1e-3 is tight and well above the
     * quadrature's own error (1024^2 points). */
    CHECK_REL(integral, exact, 1e-3);
    sunlit_environment_destroy(linear);
    sunlit_environment *cubic = make_env(map, SUNLIT_INTERPOLATION_CUBIC, NULL);
    CHECK_REL(sphere_integral(cubic, 512), exact, 3e-3);
    sunlit_environment_destroy(cubic);
    sunlit_image_destroy(map);
    free(rgb);
}

/* NaN, Inf and negative pixels read as the validity rule says (black;
 * negative channels of a valid pixel 0) inside the interpolation: the
 * result is finite and equals the interpolation of the cleaned map. */
static void test_validity(void)
{
    const int w = 8, h = 4;
    float *bad = random_pixels(w, h, 5);
    float *clean = malloc(sizeof(float) * 3 * w * h);
    memcpy(clean, bad, sizeof(float) * 3 * w * h);
    bad[3 * (1 * w + 2) + 0] = NAN;
    clean[3 * (1 * w + 2) + 0] = clean[3 * (1 * w + 2) + 1] = clean[3 * (1 * w + 2) + 2] = 0.0f;
    bad[3 * (2 * w + 5) + 1] = INFINITY;
    clean[3 * (2 * w + 5) + 0] = clean[3 * (2 * w + 5) + 1] = clean[3 * (2 * w + 5) + 2] = 0.0f;
    bad[3 * (2 * w + 3) + 2] = -3.0f; /* luminance stays positive: channel to 0 */
    clean[3 * (2 * w + 3) + 2] = 0.0f;
    bad[3 * (0 * w + 6) + 0] = bad[3 * (0 * w + 6) + 1] = bad[3 * (0 * w + 6) + 2] = -1.0f;
    clean[3 * (0 * w + 6) + 0] = clean[3 * (0 * w + 6) + 1] = clean[3 * (0 * w + 6) + 2] = 0.0f;
    sunlit_image *a = make_map(w, h, bad), *b = make_map(w, h, clean);
    for (int mode = SUNLIT_INTERPOLATION_LINEAR; mode <= SUNLIT_INTERPOLATION_CUBIC; ++mode) {
        sunlit_environment *ea = make_env(a, mode, NULL), *eb = make_env(b, mode, NULL);
        for (double y = 0.1; y < h; y += 0.37)
            for (double x = 0.05; x < w; x += 0.41)
                for (int k = 0; k < 3; ++k) {
                    double va = eval_channel(ea, x, y, w, h, k);
                    CHECK(isfinite(va) && va >= 0.0);
                    CHECK_NEAR(va, eval_channel(eb, x, y, w, h, k), 1e-6);
                }
        sunlit_environment_destroy(ea);
        sunlit_environment_destroy(eb);
    }
    sunlit_image_destroy(a);
    sunlit_image_destroy(b);
    free(bad);
    free(clean);
}

/* The sampler of an interpolated map: every direction with radiance has a
 * density > 0 (the footprint), sample's rgb and pdf are eval's and pdf's
 * at the direction drawn (double and float paths), and the estimator of
 * the map's integral, mean of L / pdf, is unbiased. A single lit pixel is
 * the hard case: its interpolated light reaches a pixel or two beyond it,
 * where per-pixel weights would give density 0 and the estimate would
 * miss that light. */
static void test_sampler(int mode, const double *rotation)
{
    const int w = 32, h = 16;
    float *rgb = calloc(3 * (size_t)w * h, sizeof(float));
    for (int k = 0; k < 3; ++k) {
        rgb[3 * (5 * w + 9) + k] = 50.0f;
        rgb[3 * (12 * w + 30) + k] = 5.0f;
    }
    sunlit_image *map = make_map(w, h, rgb);
    sunlit_environment *env = make_env(map, mode, rotation);
    const int n = 400;
    int lit = 0, zero_pdf = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double z = 1.0 - 2.0 * (j + 0.5) / n, s = sqrt(1.0 - z * z);
            double phi = 2.0 * PI * (i + 0.5) / n;
            double d[3] = {s * cos(phi), s * sin(phi), z}, out[3], pdf;
            sunlit_environment_eval(env, d, 0, out);
            sunlit_environment_pdf(env, d, &pdf);
            if (out[0] > 0.0) {
                ++lit;
                zero_pdf += !(pdf > 0.0);
            }
        }
    CHECK(lit > 0);
    CHECK(zero_pdf == 0);
    double exact = sphere_integral(env, 1024);
    uint64_t s = 99;
    double sum = 0.0;
    const int samples = 200000;
    int mismatch = 0, mismatch_f = 0;
    for (int i = 0; i < samples; ++i) {
        double u1 = test_next_uniform(&s), u2 = test_next_uniform(&s), d[3], out[3], pdf;
        CHECK_OK(sunlit_environment_sample(env, u1, u2, d, out, &pdf));
        double again[3], pdf_again;
        sunlit_environment_eval(env, d, 0, again);
        sunlit_environment_pdf(env, d, &pdf_again);
        mismatch += again[0] != out[0] || pdf_again != pdf;
        if (pdf > 0.0)
            sum += out[0] / pdf;
        float df[3], rf[3], ef[3], pe;
        float pf = sunlit__environment_sample_f(env, (float)u1 * 0.999999f, (float)u2, df, rf);
        sunlit__environment_eval_pdf_f(env, df, 0, ef, &pe);
        mismatch_f += ef[0] != rf[0] || pe != pf;
    }
    CHECK(mismatch == 0);
    CHECK(mismatch_f == 0);
    double estimate = sum / samples;
    printf("sampler (interpolation %d): estimate %.5f, quadrature %.5f\n", mode, estimate,
           exact);
    CHECK_REL(estimate, exact, 0.02);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
    free(rgb);
}

/* A non-rigid mapping resampled into the world frame: each pixel holds
 * the map at normalize(M d + L) of its centre's world direction d. */
static void test_remap(void)
{
    const int w = 16, h = 8;
    float *rgb = random_pixels(w, h, 21);
    sunlit_image *map = make_map(w, h, rgb), *out = NULL;
    /* Identity: a copy. */
    const double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, zero[3] = {0, 0, 0};
    CHECK_OK(sunlit_equirect_remap(map, identity, zero, SUNLIT_INTERPOLATION_CLOSEST, 0, 0,
                                   &out));
    CHECK(memcmp(sunlit_image_pixels(out), rgb, sizeof(float) * 3 * w * h) == 0);
    sunlit_image_destroy(out);
    /* Scale (1, 1, -1), a mirror no rotation gives: the rows flip. */
    const double flip[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
    CHECK_OK(sunlit_equirect_remap(map, flip, zero, SUNLIT_INTERPOLATION_CLOSEST, 0, 0,
                                   &out));
    const float *p = sunlit_image_pixels(out);
    int wrong = 0;
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c)
            wrong += memcmp(p + 3 * (r * w + c), rgb + 3 * ((h - 1 - r) * w + c),
                            3 * sizeof(float)) != 0;
    CHECK(wrong == 0);
    sunlit_image_destroy(out);
    /* Non-uniform scale and a location (a Point mapping): against the
     * formula, pixel by pixel, under Linear. */
    const double stretch[9] = {2, 0, 0, 0, 1, 0, 0, 0, 0.5}, location[3] = {0.3, -0.2, 0.4};
    CHECK_OK(sunlit_equirect_remap(map, stretch, location, SUNLIT_INTERPOLATION_LINEAR, 0, 0,
                                   &out));
    sunlit_environment *env = make_env(map, SUNLIT_INTERPOLATION_LINEAR, NULL);
    p = sunlit_image_pixels(out);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            double d[3], q[3], expected[3];
            direction_at(w, h, c + 0.5, r + 0.5, d);
            for (int i = 0; i < 3; ++i)
                q[i] = stretch[3 * i] * d[0] + stretch[3 * i + 1] * d[1] +
                       stretch[3 * i + 2] * d[2] + location[i];
            sunlit_environment_eval(env, q, 0, expected);
            for (int k = 0; k < 3; ++k)
                CHECK_NEAR(p[3 * (r * w + c) + k], expected[k], 1e-5 * expected[k]);
        }
    sunlit_environment_destroy(env);
    sunlit_image_destroy(out);
    /* A rigid mapping: the resampled map under the identity shows what the
     * rotation (the transpose) shows, for a quarter turn that takes pixel
     * centres to pixel centres. */
    const double quarter[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, transpose[9] = {0, 1, 0, -1, 0, 0,
                                                                           0, 0, 1};
    CHECK_OK(sunlit_equirect_remap(map, quarter, zero, SUNLIT_INTERPOLATION_CLOSEST, 0, 0, &out));
    sunlit_environment *a = make_env(out, SUNLIT_INTERPOLATION_CLOSEST, NULL);
    sunlit_environment *b = make_env(map, SUNLIT_INTERPOLATION_CLOSEST, transpose);
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            double d[3], va[3], vb[3];
            direction_at(w, h, c + 0.5, r + 0.5, d);
            sunlit_environment_eval(a, d, 1, va);
            sunlit_environment_eval(b, d, 1, vb);
            CHECK(va[0] == vb[0] && va[1] == vb[1] && va[2] == vb[2]);
        }
    sunlit_environment_destroy(a);
    sunlit_environment_destroy(b);
    sunlit_image_destroy(out);
    /* A singular mapping (scale 0 on every axis, no location): every
     * vector is 0, every pixel Cycles' zero-vector lookup. */
    const double none[9] = {0};
    CHECK_OK(sunlit_equirect_remap(map, none, zero, SUNLIT_INTERPOLATION_CLOSEST, 0, 0, &out));
    p = sunlit_image_pixels(out);
    CHECK(p[0] == rgb[3 * ((h - 1) * w)] && p[3 * (w * h - 1)] == rgb[3 * ((h - 1) * w)]);
    sunlit_image_destroy(out);
    /* A finer result: 3 x the size, each pixel the formula at its own
     * centre (identity under Closest: the source pixel containing it). */
    CHECK_OK(sunlit_equirect_remap(map, identity, zero, SUNLIT_INTERPOLATION_CLOSEST, 3 * w,
                                   3 * h, &out));
    CHECK(sunlit_image_width(out) == 3 * w && sunlit_image_height(out) == 3 * h);
    p = sunlit_image_pixels(out);
    wrong = 0;
    for (int r = 0; r < 3 * h; ++r)
        for (int c = 0; c < 3 * w; ++c)
            wrong += memcmp(p + 3 * (r * 3 * w + c), rgb + 3 * ((r / 3) * w + c / 3),
                            3 * sizeof(float)) != 0;
    CHECK(wrong == 0);
    sunlit_image_destroy(out);
    CHECK_STATUS(sunlit_equirect_remap(map, identity, zero, 0, 8, 0, &out),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_equirect_remap(map, identity, zero, 0, -2, -1, &out),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    /* Errors. */
    const double nan_matrix[9] = {NAN, 0, 0, 0, 1, 0, 0, 0, 1};
    CHECK_STATUS(sunlit_equirect_remap(map, nan_matrix, zero, 0, 0, 0, &out),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_equirect_remap(map, identity, zero, 7, 0, 0, &out),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_equirect_remap(NULL, identity, zero, 0, 0, 0, &out),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_image_destroy(map);
    free(rgb);
}

static void test_params(void)
{
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    CHECK(p.interpolation == SUNLIT_INTERPOLATION_CLOSEST);
    float one[3] = {1, 1, 1};
    sunlit_image *map = make_map(1, 1, one);
    sunlit_environment *env = NULL;
    p.interpolation = 4;
    CHECK_STATUS(sunlit_environment_create(map, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "interpolation") != NULL);
    p.interpolation = -1;
    CHECK_STATUS(sunlit_environment_create(map, NULL, &p, &env), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* A 1 x 1 map interpolates to its one pixel. */
    p.interpolation = SUNLIT_INTERPOLATION_CUBIC;
    CHECK_OK(sunlit_environment_create(map, NULL, &p, &env));
    double d[3] = {0.3, -0.2, 0.9}, out[3];
    CHECK_OK(sunlit_environment_eval(env, d, 0, out));
    CHECK_NEAR(out[0], 1.0, 1e-6);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
    /* The faintest light (float's smallest subnormal) still has density
     * over its footprint, and the map's power is the pixels' integral. */
    float faint[3 * 8 * 4] = {0};
    faint[3 * (1 * 8 + 2) + 1] = 1e-45f;
    sunlit_image *dim = make_map(8, 4, faint);
    p.interpolation = SUNLIT_INTERPOLATION_CUBIC;
    CHECK_OK(sunlit_environment_create(dim, NULL, &p, &env));
    sunlit_environment_info info;
    sunlit_environment_info_init(&info);
    CHECK_OK(sunlit_environment_get_info(env, &info));
    CHECK(info.map_power > 0.0);
    double neighbour[3], pdf = 0.0;
    sunlit_equirect_direction(3.5 / 8.0, 1.5 / 4.0, neighbour);
    CHECK_OK(sunlit_environment_pdf(env, neighbour, &pdf));
    CHECK(pdf > 0.0);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(dim);
}

int main(void)
{
    test_params();
    test_pixel_centres();
    test_seam();
    test_constant();
    test_energy();
    test_validity();
    test_sampler(SUNLIT_INTERPOLATION_LINEAR, NULL);
    test_sampler(SUNLIT_INTERPOLATION_CUBIC, NULL);
    const double c = cos(0.7), s = sin(0.7);
    const double tilt[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    test_sampler(SUNLIT_INTERPOLATION_LINEAR, tilt);
    test_remap();
    return check_report("test_environment_interpolation");
}
