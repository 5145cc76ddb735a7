/*
 * test_render_parts.c — the render's camera, pixel filter and film on their
 * own (a white-box test: it links the object library and calls
 * render/camera.h, filter.h and film.h).
 *
 * What is proved:
 *   - a world point lands on the pixel Blender shows it at: frame edges for
 *     a 50 mm lens on a 36 mm sensor under AUTO fit (landscape and
 *     portrait), HORIZONTAL and VERTICAL fit, shift in units of the larger
 *     side, orthographic scale, and a camera rotated by Blender's Euler
 *     angles; expected positions are worked out from Blender's definitions
 *     (field of view = 2 atan(sensor / 2 / focal) across the fitted side),
 *     not from the code;
 *   - a camera ray through a raster position projects back onto it; clip
 *     start and end are depths along the view axis;
 *   - thin lens: every lens ray of one raster position meets the others on
 *     the plane of focus, lens points fill the disc of radius f / (2 N);
 *   - bad camera fields are refused, the message naming the field;
 *   - the filter: width 0.01 keeps every sample within 0.01 px of the pixel
 *     centre; width 1.5 draws offsets that pass a chi-square test against
 *     the Blackman-Harris density over [-1.5, 1.5] and have its variance;
 *   - the film: means, per-channel variances of the mean and the luminance
 *     relative error are those of the samples; readback drops and pads
 *     channels, honours a stride (padding untouched) and the vertical flip;
 *     a pass abandoned half way is never seen, and readers racing a writer
 *     that publishes pass after pass never see two passes mixed;
 *   - a film past 2^28 pixels is refused, naming the limit;
 *   - a render whose worker fails (an injected failure in one tile of the
 *     second pass) returns that error from wait, records it on the device,
 *     ends FAILED and keeps the first pass whole on its film;
 *   - the strategy a render is given reaches the integrator: BSDF-only
 *     sampling gives other pixels than MIS but the same image mean within
 *     5 standard errors (from the variance passes).
 */
#include "check.h"
#include "chi2.h"

#include "core/core.h"
#include "render/camera.h"
#include "render/film.h"
#include "render/filter.h"
#include "render/render.h"
#include "render_scene.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

/* ---- camera ------------------------------------------------------------------ */

static void check_projects(const sunlit__camera *camera, double x, double y, double z,
                           double expected_x, double expected_y)
{
    double world[3] = {x, y, z}, raster[2];
    CHECK(sunlit__camera_project(camera, world, raster));
    CHECK_NEAR(raster[0], expected_x, 1e-6);
    CHECK_NEAR(raster[1], expected_y, 1e-6);
}

static sunlit__camera prepared(const sunlit_camera_params *p, int width, int height)
{
    sunlit__camera camera;
    CHECK_OK(sunlit__camera_prepare(&camera, p, width, height, "test"));
    return camera;
}

static void test_perspective_fit_and_shift(void)
{
    sunlit_camera_params p;
    sunlit_camera_params_init(&p);
    /* Landscape 1920 x 1080, AUTO: the 36 mm width spans the 1920 px, so a
     * point at tan = 18 / 50 to the right is on the right edge, and the
     * vertical half-extent is 18 * 1080 / 1920 mm at 50 mm. */
    sunlit__camera c = prepared(&p, 1920, 1080);
    check_projects(&c, 0.0, 0.0, -10.0, 960.0, 540.0);
    check_projects(&c, 10.0 * 18.0 / 50.0, 0.0, -10.0, 1920.0, 540.0);
    check_projects(&c, -10.0 * 18.0 / 50.0, 0.0, -10.0, 0.0, 540.0);
    check_projects(&c, 0.0, 10.0 * 18.0 * 1080.0 / 1920.0 / 50.0, -10.0, 960.0, 0.0);
    /* Behind the camera: no projection. */
    double behind[3] = {0.0, 0.0, 1.0}, raster[2];
    CHECK(!sunlit__camera_project(&c, behind, raster));

    /* Portrait 1080 x 1920, AUTO: the 36 mm now spans the height. */
    c = prepared(&p, 1080, 1920);
    check_projects(&c, 0.0, 10.0 * 18.0 / 50.0, -10.0, 540.0, 0.0);
    check_projects(&c, 10.0 * 18.0 * 1080.0 / 1920.0 / 50.0, 0.0, -10.0, 1080.0, 960.0);

    /* HORIZONTAL on the portrait image: 36 mm spans the 1080 px width. */
    p.sensor_fit = SUNLIT_SENSOR_FIT_HORIZONTAL;
    c = prepared(&p, 1080, 1920);
    check_projects(&c, 10.0 * 18.0 / 50.0, 0.0, -10.0, 1080.0, 960.0);

    /* VERTICAL on the landscape image: the 24 mm height spans 1080 px. */
    p.sensor_fit = SUNLIT_SENSOR_FIT_VERTICAL;
    c = prepared(&p, 1920, 1080);
    check_projects(&c, 0.0, 10.0 * 12.0 / 50.0, -10.0, 960.0, 0.0);
    check_projects(&c, 10.0 * 12.0 * 1920.0 / 1080.0 / 50.0, 0.0, -10.0, 1920.0, 540.0);

    /* Shift, AUTO landscape: shift_x 0.25 moves the frame right by a
     * quarter of the larger side (480 px), shift_y 0.1 moves it up by
     * 0.1 x 1920 px, so a point on the axis is seen left of and below the
     * centre. */
    p.sensor_fit = SUNLIT_SENSOR_FIT_AUTO;
    p.shift_x = 0.25;
    p.shift_y = 0.1;
    c = prepared(&p, 1920, 1080);
    check_projects(&c, 0.0, 0.0, -10.0, 960.0 - 480.0, 540.0 + 192.0);
    /* Portrait: the larger side is the height (1920 px), so the same shifts
     * are 480 and 192 px again. */
    c = prepared(&p, 1080, 1920);
    check_projects(&c, 0.0, 0.0, -7.0, 540.0 - 480.0, 960.0 + 192.0);
}

static void test_orthographic(void)
{
    sunlit_camera_params p;
    sunlit_camera_params_init(&p);
    p.type = SUNLIT_CAMERA_ORTHOGRAPHIC;
    p.ortho_scale = 6.0; /* the larger side spans 6 units */
    sunlit__camera c = prepared(&p, 1920, 1080);
    check_projects(&c, 3.0, 0.0, -5.0, 1920.0, 540.0);
    check_projects(&c, 3.0, 0.0, -50.0, 1920.0, 540.0); /* depth does not matter */
    check_projects(&c, 0.0, 3.0 * 1080.0 / 1920.0, -5.0, 960.0, 0.0);
    c = prepared(&p, 1080, 1920);
    check_projects(&c, 0.0, 3.0, -5.0, 540.0, 0.0);
    /* Rays are parallel to the view axis and start on the camera plane. */
    float o[3], d[3], t0, t1;
    sunlit__camera_generate_ray(&c, 0.0, 0.0, 0.5, 0.5, o, d, &t0, &t1);
    CHECK_NEAR(d[2], -1.0, 1e-7);
    CHECK_NEAR(o[0], -3.0 * 1080.0 / 1920.0, 1e-6);
    CHECK_NEAR(o[1], 3.0, 1e-6);
    CHECK_NEAR(t0, p.clip_start, 1e-6);
}

/* Blender's Euler XYZ rotation (rotation_mode 'XYZ': R = Rz Ry Rx). */
static void blender_matrix(double rx_deg, double ry_deg, double rz_deg, const double loc[3],
                           double m[16])
{
    double a = rx_deg * SUNLIT__DEG, b = ry_deg * SUNLIT__DEG, g = rz_deg * SUNLIT__DEG;
    double Rx[3][3] = {{1, 0, 0}, {0, cos(a), -sin(a)}, {0, sin(a), cos(a)}};
    double Ry[3][3] = {{cos(b), 0, sin(b)}, {0, 1, 0}, {-sin(b), 0, cos(b)}};
    double Rz[3][3] = {{cos(g), -sin(g), 0}, {sin(g), cos(g), 0}, {0, 0, 1}};
    double T[3][3], R[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            T[i][j] = 0.0;
            for (int k = 0; k < 3; ++k)
                T[i][j] += Ry[i][k] * Rx[k][j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            R[i][j] = 0.0;
            for (int k = 0; k < 3; ++k)
                R[i][j] += Rz[i][k] * T[k][j];
        }
    memset(m, 0, 16 * sizeof *m);
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            m[i * 4 + j] = R[i][j];
        m[i * 4 + 3] = loc[i];
    }
    m[15] = 1.0;
}

static void test_rotated_camera(void)
{
    sunlit_camera_params p;
    sunlit_camera_params_init(&p);
    /* Blender: a camera at (0, -10, 0) rotated 90 degrees about X looks
     * along world +Y with world +Z up and +X to the right. */
    const double loc[3] = {0.0, -10.0, 0.0};
    blender_matrix(90.0, 0.0, 0.0, loc, p.camera_to_world);
    sunlit__camera c = prepared(&p, 1920, 1080);
    double px = 1920.0 * (1.0 / 10.0) / (36.0 / 50.0);
    check_projects(&c, 0.0, 0.0, 0.0, 960.0, 540.0);
    check_projects(&c, 1.0, 0.0, 0.0, 960.0 + px, 540.0);
    check_projects(&c, 0.0, 0.0, 1.0, 960.0, 540.0 - px);
    /* Scale on the camera object is ignored (Cycles clears it). */
    for (int r = 0; r < 3; ++r)
        p.camera_to_world[r * 4 + 1] *= 2.5;
    c = prepared(&p, 1920, 1080);
    check_projects(&c, 1.0, 0.0, 0.0, 960.0 + px, 540.0);

    /* Rotation (90, 0, 90) degrees: X first, then Z (Blender's XYZ
     * order), so the camera looks along world -X, with +Y to its right and
     * +Z up; from (10, 0, 0) the origin is at the centre. */
    const double side[3] = {10.0, 0.0, 0.0};
    blender_matrix(90.0, 0.0, 90.0, side, p.camera_to_world);
    c = prepared(&p, 1920, 1080);
    check_projects(&c, 0.0, 0.0, 0.0, 960.0, 540.0);
    check_projects(&c, 0.0, 1.0, 0.0, 960.0 + px, 540.0);
    check_projects(&c, 0.0, 0.0, 1.0, 960.0, 540.0 - px);
}

static void test_ray_round_trip_and_clip(void)
{
    sunlit_camera_params p;
    sunlit_camera_params_init(&p);
    const double loc[3] = {1.0, 2.0, 3.0};
    blender_matrix(70.0, 10.0, -30.0, loc, p.camera_to_world);
    p.shift_x = -0.1;
    p.clip_start = 0.5;
    p.clip_end = 40.0;
    sunlit__camera c = prepared(&p, 800, 600);
    const double positions[4][2] = {{0.0, 0.0}, {800.0, 600.0}, {123.25, 456.5}, {400, 10}};
    for (int i = 0; i < 4; ++i) {
        float o[3], d[3], t0, t1;
        sunlit__camera_generate_ray(&c, positions[i][0], positions[i][1], 0.3, 0.7, o, d, &t0,
                                    &t1);
        CHECK_NEAR(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), 1.0, 1e-6);
        double point[3], near_point[3], far_point[3];
        for (int k = 0; k < 3; ++k) {
            point[k] = o[k] + 7.0 * d[k];
            near_point[k] = o[k] + t0 * d[k];
            far_point[k] = o[k] + t1 * d[k];
        }
        double raster[2];
        CHECK(sunlit__camera_project(&c, point, raster));
        CHECK_NEAR(raster[0], positions[i][0], 1e-3);
        CHECK_NEAR(raster[1], positions[i][1], 1e-3);
        /* Depth along the view axis (-Z of the camera: -column 2). */
        double dn = 0.0, df = 0.0;
        for (int k = 0; k < 3; ++k) {
            dn -= (near_point[k] - loc[k]) * p.camera_to_world[k * 4 + 2];
            df -= (far_point[k] - loc[k]) * p.camera_to_world[k * 4 + 2];
        }
        CHECK_NEAR(dn, 0.5, 1e-5);
        CHECK_NEAR(df, 40.0, 1e-4);
    }
}

static void test_thin_lens(void)
{
    sunlit_camera_params p;
    sunlit_camera_params_init(&p);
    p.aperture_fstop = 2.8;
    p.focus_distance = 5.0;
    sunlit__camera c = prepared(&p, 640, 480);
    const double radius = 0.050 / (2.0 * 2.8);
    double max_r = 0.0, mean[2] = {0, 0};
    test_rng rng = {0x9E3779B97F4A7C15ull};
    const int n = 2000;
    double focus_ref[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        float o[3], d[3], t0, t1;
        sunlit__camera_generate_ray(&c, 200.5, 100.5, test_rng_next(&rng), test_rng_next(&rng),
                                    o, d, &t0, &t1);
        double r = sqrt(o[0] * o[0] + o[1] * o[1]);
        CHECK(r <= radius * (1.0 + 1e-5));
        CHECK_NEAR(o[2], 0.0, 1e-7);
        if (r > max_r)
            max_r = r;
        mean[0] += o[0] / n;
        mean[1] += o[1] / n;
        /* The ray's point at depth 5 (the focus plane). */
        double t = 5.0 / -d[2];
        double f[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
        if (i == 0)
            memcpy(focus_ref, f, sizeof f);
        CHECK_NEAR(f[0], focus_ref[0], 1e-5);
        CHECK_NEAR(f[1], focus_ref[1], 1e-5);
    }
    /* A uniform disc: the largest of 2000 radii is within 0.1% of the edge
     * with probability 1 - (1 - 0.002)^2000 > 0.98; 2% is a sure margin.
     * The mean is the centre within 5 standard errors (sigma = R / 2 per
     * axis, / sqrt(n)). */
    CHECK(max_r > 0.98 * radius);
    CHECK_NEAR(mean[0], 0.0, 5.0 * 0.5 * radius / sqrt(n));
    CHECK_NEAR(mean[1], 0.0, 5.0 * 0.5 * radius / sqrt(n));
    /* The pinhole's ray through the same position meets the same point. */
    p.aperture_fstop = 0.0;
    sunlit__camera pin = prepared(&p, 640, 480);
    double raster[2];
    CHECK(sunlit__camera_project(&pin, focus_ref, raster));
    CHECK_NEAR(raster[0], 200.5, 1e-3);
    CHECK_NEAR(raster[1], 100.5, 1e-3);
}

static void expect_refused(const sunlit_camera_params *p, const char *field)
{
    sunlit__camera c;
    CHECK_STATUS(sunlit__camera_prepare(&c, p, 64, 64, "test"), SUNLIT_ERROR_INVALID_ARGUMENT);
    if (!strstr(sunlit_last_error(), field)) {
        ++check_failures;
        fprintf(stderr, "camera message \"%s\" does not name %s\n", sunlit_last_error(), field);
    }
}

static void test_bad_camera(void)
{
    sunlit_camera_params base, p;
    sunlit_camera_params_init(&base);
    p = base; p.type = (sunlit_camera_type)7; expect_refused(&p, "camera.type");
    p = base; p.sensor_fit = (sunlit_sensor_fit)5; expect_refused(&p, "camera.sensor_fit");
    p = base; p.focal_length_mm = 0.0; expect_refused(&p, "camera.focal_length_mm");
    p = base; p.focal_length_mm = NAN; expect_refused(&p, "camera.focal_length_mm");
    p = base; p.sensor_width_mm = -1.0; expect_refused(&p, "camera.sensor_width_mm");
    p = base; p.sensor_fit = SUNLIT_SENSOR_FIT_VERTICAL; p.sensor_height_mm = 0.0;
    expect_refused(&p, "camera.sensor_height_mm");
    p = base; p.type = SUNLIT_CAMERA_ORTHOGRAPHIC; p.ortho_scale = 0.0;
    expect_refused(&p, "camera.ortho_scale");
    p = base; p.shift_x = INFINITY; expect_refused(&p, "camera.shift_x");
    p = base; p.clip_start = -1.0; expect_refused(&p, "camera.clip_start");
    p = base; p.clip_end = p.clip_start; expect_refused(&p, "camera.clip_start");
    p = base; p.aperture_fstop = -2.0; expect_refused(&p, "camera.aperture_fstop");
    p = base; p.aperture_fstop = 2.0; p.focus_distance = 0.0;
    expect_refused(&p, "camera.focus_distance");
    p = base; p.camera_to_world[3] = NAN; expect_refused(&p, "camera.camera_to_world[3]");
    p = base; p.camera_to_world[14] = 1.0; expect_refused(&p, "last row");
    p = base; p.camera_to_world[0] = 0.0; expect_refused(&p, "column 0");
    p = base; p.camera_to_world[1] = 0.5; expect_refused(&p, "not orthogonal");
    p = base; p.camera_to_world[10] = -1.0; expect_refused(&p, "mirrors");
    /* An orthographic camera needs no focal length. */
    p = base; p.type = SUNLIT_CAMERA_ORTHOGRAPHIC; p.focal_length_mm = 0.0;
    sunlit__camera c;
    CHECK_OK(sunlit__camera_prepare(&c, &p, 8, 8, "test"));
    /* Infinite clip end is allowed. */
    p = base; p.clip_end = INFINITY;
    CHECK_OK(sunlit__camera_prepare(&c, &p, 8, 8, "test"));
}

/* ---- filter ------------------------------------------------------------------ */

static void test_filter_centres(void)
{
    sunlit__filter f;
    sunlit__filter_prepare(&f, 0.01);
    test_rng rng = {12345};
    double max_abs = 0.0;
    for (int i = 0; i < 100000; ++i) {
        float d = sunlit__filter_sample(&f, (float)test_rng_next(&rng));
        if (fabs(d) > max_abs)
            max_abs = fabs(d);
    }
    CHECK(max_abs <= 0.01 + 1e-7);
    /* u just below 1 stays inside too. */
    CHECK(fabsf(sunlit__filter_sample(&f, 0x1.fffffep-1f)) <= 0.01f);
    CHECK(fabsf(sunlit__filter_sample(&f, 0.0f)) <= 0.01f);
}

static void test_filter_distribution(void)
{
    const double width = 1.5;
    sunlit__filter f;
    sunlit__filter_prepare(&f, width);
    /* The density integrates to 1 and the CDF is its integral. */
    double integral = 0.0, second = 0.0;
    const int steps = 20000;
    for (int i = 0; i < steps; ++i) {
        double x = -width + (i + 0.5) * 2.0 * width / steps;
        integral += sunlit__filter_density(width, x) * 2.0 * width / steps;
        second += x * x * sunlit__filter_density(width, x) * 2.0 * width / steps;
    }
    CHECK_NEAR(integral, 1.0, 1e-9);
    CHECK_NEAR(sunlit__filter_cdf(width, 0.0), 0.5, 1e-12);
    CHECK_NEAR((sunlit__filter_cdf(width, 0.25 + 1e-4) - sunlit__filter_cdf(width, 0.25 - 1e-4)) /
                   2e-4,
               sunlit__filter_density(width, 0.25), 1e-6);

    /* Bins of equal probability under the true density (edges from its
     * CDF, inverted by bisection): the table is exact at its nodes and
     * linear between them, so the test sees what the table's resolution
     * does to the distribution where the samples are, not inside its first
     * and last 1/1023 of probability (the far tails, where linear
     * interpolation spreads that mass evenly). */
    enum { BINS = 64, N = 1000000 };
    double edges[BINS + 1], observed[BINS] = {0}, expected[BINS];
    edges[0] = -width;
    edges[BINS] = width;
    for (int b = 1; b < BINS; ++b) {
        double lo = -width, hi = width;
        for (int k = 0; k < 60; ++k) {
            double mid = 0.5 * (lo + hi);
            if (sunlit__filter_cdf(width, mid) < (double)b / BINS)
                lo = mid;
            else
                hi = mid;
        }
        edges[b] = 0.5 * (lo + hi);
    }
    test_rng rng = {987654321};
    double sum = 0.0, sum_sq = 0.0;
    for (int i = 0; i < N; ++i) {
        double d = sunlit__filter_sample(&f, (float)test_rng_next(&rng));
        CHECK(fabs(d) <= width + 1e-6);
        int lo = 0, hi = BINS; /* the bin with edges[lo] <= d < edges[lo + 1] */
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (d >= edges[mid])
                lo = mid;
            else
                hi = mid;
        }
        observed[lo] += 1.0;
        sum += d;
        sum_sq += d * d;
    }
    for (int b = 0; b < BINS; ++b)
        expected[b] = (double)N / BINS;
    int dof;
    double pvalue = test_chi2_pvalue(observed, expected, BINS, &dof);
    if (!(pvalue > 0.01 / 3)) {
        ++check_failures;
        fprintf(stderr, "filter chi-square p = %g (dof %d)\n", pvalue, dof);
    }
    ++check_count;
    /* Mean 0 and the density's variance, within 5 standard errors. */
    double mean = sum / N, variance = sum_sq / N - mean * mean;
    CHECK_NEAR(mean, 0.0, 5.0 * sqrt(second / N));
    /* Var of the sample variance ~ (m4 - m2^2) / N < m2^2 * 2 / N for a
     * light-tailed window: 5 sigma of that. */
    CHECK_NEAR(variance, second, 5.0 * second * sqrt(2.0 / N));
}

/* ---- film -------------------------------------------------------------------- */

/* The zeroed blocks films live in (core/zeroed_block.c): zero, writable,
 * 2 MiB-aligned from 2 MiB on (what a huge page needs), a block of 0 bytes
 * usable, one past the library's ceiling refused naming what it was for. */
static void test_zeroed_block(void)
{
    const size_t sizes[] = {0, 1, 4095, 4097, ((size_t)2 << 20) - 1, (size_t)2 << 20,
                            ((size_t)3 << 20) + 5};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; ++k) {
        size_t bytes = sizes[k];
        unsigned char *block = sunlit__alloc_zeroed_block(bytes, "test block");
        CHECK(block != NULL);
        if (!block)
            continue;
        if (bytes >= ((size_t)2 << 20))
            CHECK((uintptr_t)block % ((uintptr_t)2 << 20) == 0);
        int zero = 1;
        for (size_t i = 0; i < bytes; i += 509)
            zero = zero && block[i] == 0;
        if (bytes)
            zero = zero && block[bytes - 1] == 0;
        CHECK(zero);
        block[0] = 1;
        if (bytes)
            block[bytes - 1] = 2;
        sunlit__free_zeroed_block(block, bytes);
    }
    sunlit__free_zeroed_block(NULL, 5); /* as free(NULL) */
    void *huge = sunlit__alloc_zeroed_block(SUNLIT__MAX_ALLOCATION + 1, "test huge block");
    CHECK(huge == NULL);
    CHECK(strstr(sunlit_last_error(), "test huge block") != NULL);
}

/* The film's arrays in their one block (film.c, core/zeroed_block.c): each
 * starts on its own 64-byte line, none overlaps the next, all read zero
 * before the first sample, and the block holds them all; at sizes below,
 * at and past the 2 MiB from which huge pages are asked for. */
static void test_film_layout(void)
{
    const int sides[][2] = {{1, 1}, {3, 2}, {100, 101}, {1000, 600}};
    for (size_t k = 0; k < sizeof sides / sizeof sides[0]; ++k) {
        sunlit__film film;
        CHECK_OK(sunlit__film_create(&film, 0, 0, sides[k][0], sides[k][1], "test"));
        size_t n = (size_t)film.pixels;
        struct {
            const void *data;
            size_t bytes;
        } arrays[] = {
            {film.sum, 3 * n * sizeof(double)},  {film.sum_sq, 3 * n * sizeof(double)},
            {film.lum_sq, n * sizeof(double)},   {film.lum_even, n * sizeof(double)},
            {film.alpha, n * sizeof(float)},
            {film.albedo, 3 * n * sizeof(float)}, {film.normal, 3 * n * sizeof(float)},
            {film.count, n * sizeof(uint32_t)},  {film.converged, n},
            {film.error_sq, n * sizeof(float)},
            {film.snapshot[0].combined, 4 * n * sizeof(float)},
            {film.snapshot[0].albedo, 3 * n * sizeof(float)},
            {film.snapshot[0].normal, 3 * n * sizeof(float)},
            {film.snapshot[0].variance, 3 * n * sizeof(float)},
            {film.snapshot[0].count, n * sizeof(float)},
            {film.snapshot[1].combined, 4 * n * sizeof(float)},
            {film.snapshot[1].albedo, 3 * n * sizeof(float)},
            {film.snapshot[1].normal, 3 * n * sizeof(float)},
            {film.snapshot[1].variance, 3 * n * sizeof(float)},
            {film.snapshot[1].count, n * sizeof(float)},
        };
        const int count = (int)(sizeof arrays / sizeof arrays[0]);
        const char *block = film.block;
        size_t total = 0;
        int zero = 1, inside = 1, apart = 1;
        for (int i = 0; i < count; ++i) {
            const char *a = arrays[i].data;
            total += arrays[i].bytes;
            CHECK((uintptr_t)a % 64 == 0);
            inside = inside && a >= block && a + arrays[i].bytes <= block + film.block_bytes;
            for (int j = 0; j < count; ++j) {
                const char *b = arrays[j].data;
                if (j != i && a <= b && b < a + arrays[i].bytes)
                    apart = 0;
            }
            for (size_t byte = 0; byte < arrays[i].bytes; byte += 997)
                zero = zero && a[byte] == 0;
            zero = zero && a[arrays[i].bytes - 1] == 0;
        }
        CHECK(zero && inside && apart);
        CHECK(total == film.bytes && film.bytes == n * SUNLIT__FILM_BYTES_PER_PIXEL);
        CHECK(film.block_bytes >= total && film.block_bytes <= total + 64 * (size_t)count);
        /* Every byte writable: the last sample of the last pixel lands. */
        const float one[3] = {1, 1, 1};
        sunlit__film_add(&film, film.pixels - 1, 0, one, 1.0f, one, one);
        CHECK(film.count[film.pixels - 1] == 1 && film.sum[3 * n - 1] == 1.0);
        sunlit__film_free(&film);
        CHECK(film.block == NULL);
    }
}

static void test_film_statistics(void)
{
    sunlit__film film;
    CHECK_OK(sunlit__film_create(&film, 10, 20, 3, 2, "test"));
    CHECK(film.bytes == 6 * SUNLIT__FILM_BYTES_PER_PIXEL);
    /* Pixel 4 (x 1, y 1) gets three samples. */
    const float rad[3][3] = {{1, 2, 3}, {3, 2, 1}, {2, 5, 2}};
    const float alb[3] = {0.5f, 0.25f, 1.0f}, nrm[3] = {0, 0, 1};
    for (int s = 0; s < 3; ++s)
        sunlit__film_add(&film, 4, (uint32_t)s % 2u, rad[s], s == 2 ? 0.0f : 1.0f, alb, nrm);
    int target = sunlit__film_begin_pass(&film);
    for (int64_t i = 0; i < film.pixels; ++i)
        sunlit__film_publish_pixel(&film, target, i);
    sunlit__film_end_pass(&film, target, 1, 1);

    float combined[6 * 4], variance[6 * 3], count[6];
    sunlit__film_read(&film, SUNLIT_PASS_COMBINED, combined, 4, 0, 0);
    sunlit__film_read(&film, SUNLIT_PASS_VARIANCE, variance, 3, 0, 0);
    sunlit__film_read(&film, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0);
    CHECK(count[4] == 3.0f && count[0] == 0.0f);
    for (int c = 0; c < 3; ++c) {
        double m = (rad[0][c] + rad[1][c] + rad[2][c]) / 3.0;
        double v = 0.0;
        for (int s = 0; s < 3; ++s)
            v += (rad[s][c] - m) * (rad[s][c] - m);
        v /= 2.0;
        CHECK_NEAR(combined[4 * 4 + c], m, 1e-6);
        CHECK_NEAR(variance[4 * 3 + c], v / 3.0, 1e-6);
    }
    CHECK_NEAR(combined[4 * 4 + 3], 2.0 / 3.0, 1e-6);
    CHECK(combined[0] == 0.0f && combined[3] == 0.0f);

    /* Luminance relative error: sqrt(s_Y^2 / n) / max(mean_Y, floor). */
    double y[3], my = 0.0;
    for (int s = 0; s < 3; ++s) {
        y[s] = sunlit__luminance_f(rad[s]);
        my += y[s] / 3.0;
    }
    double vy = 0.0;
    for (int s = 0; s < 3; ++s)
        vy += (y[s] - my) * (y[s] - my) / 2.0;
    /* Replicates: the even samples 0 and 2 (n_0 = 2) against the odd
     * sample 1 (n_1 = 1): (m_0 - m_1)^2 / 2 x (n_0^2 + n_1^2) / n^2. */
    double d = (y[0] + y[2]) / 2.0 - y[1];
    double v_rep = d * d / 2.0 * (4.0 + 1.0) / 9.0;
    double mean, error, rep_error;
    sunlit__film_pixel_error(&film, 4, 0.0, &mean, &error, &rep_error);
    CHECK_NEAR(mean, my, 1e-12);
    CHECK_NEAR(error, sqrt(vy / 3.0) / my, 1e-12);
    CHECK_NEAR(rep_error, sqrt(v_rep) / my, 1e-12);
    sunlit__film_pixel_error(&film, 4, 100.0, &mean, &error, &rep_error);
    CHECK_NEAR(error, sqrt(vy / 3.0) / 100.0, 1e-12);
    CHECK_NEAR(rep_error, sqrt(v_rep) / 100.0, 1e-12);
    sunlit__film_pixel_error(&film, 0, 0.0, &mean, &error, &rep_error);
    CHECK(error == -1.0 && rep_error == -1.0); /* no samples: unknown */
    /* Two equal halves: (m_0 - m_1)^2 / 4, the R = 2 replicate estimate
     * sum_r (m_r - m)^2 / (R (R - 1)). */
    const float dark[3] = {1, 1, 1}, bright[3] = {3, 3, 3}; /* luminance 1 and 3 */
    for (uint32_t s = 0; s < 4; ++s)
        sunlit__film_add(&film, 5, s % 2u, s % 2u ? bright : dark, 1.0f, alb, nrm);
    /* Even samples 1, 1, odd 3, 3: mean 2, replicate variance (1 - 3)^2 / 4
     * = 1; the samples' variance 4 / 3, over n = 4: 1 / 3. */
    sunlit__film_pixel_error(&film, 5, 0.0, &mean, &error, &rep_error);
    CHECK_NEAR(mean, 2.0, 1e-12);
    CHECK_NEAR(rep_error, 1.0 / 2.0, 1e-12);
    CHECK_NEAR(error, sqrt(1.0 / 3.0) / 2.0, 1e-12);
    sunlit__film_free(&film);
}

static void test_film_readback(void)
{
    sunlit__film film;
    CHECK_OK(sunlit__film_create(&film, 0, 0, 4, 3, "test"));
    /* Pixel i gets radiance (i, 10 i, 100 i), alpha 1, albedo/normal i. */
    for (int64_t i = 0; i < film.pixels; ++i) {
        float r[3] = {(float)i, 10.0f * i, 100.0f * i}, a[3] = {(float)i, 0, 0};
        sunlit__film_add(&film, i, 0, r, 1.0f, a, a);
    }
    int target = sunlit__film_begin_pass(&film);
    for (int64_t i = 0; i < film.pixels; ++i)
        sunlit__film_publish_pixel(&film, target, i);
    sunlit__film_end_pass(&film, target, 1, 1);

    /* 2 channels of combined, flipped, rows padded to 11 floats. */
    enum { STRIDE = 11 };
    float buffer[3 * STRIDE];
    for (int i = 0; i < 3 * STRIDE; ++i)
        buffer[i] = -7.0f;
    sunlit__film_read(&film, SUNLIT_PASS_COMBINED, buffer, 2, STRIDE * sizeof(float), 1);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 4; ++x) {
            int i = y * 4 + x, row = 2 - y;
            CHECK(buffer[row * STRIDE + 2 * x] == (float)i);
            CHECK(buffer[row * STRIDE + 2 * x + 1] == 10.0f * i);
        }
    for (int row = 0; row < 3; ++row)
        for (int k = 8; k < STRIDE; ++k)
            CHECK(buffer[row * STRIDE + k] == -7.0f);
    /* 4 channels of a 3-channel pass: alpha padded with 1. A 1-channel pass
     * read as 3: zeros. */
    float four[12 * 4], three[12 * 3];
    sunlit__film_read(&film, SUNLIT_PASS_ALBEDO, four, 4, 0, 0);
    sunlit__film_read(&film, SUNLIT_PASS_SAMPLE_COUNT, three, 3, 0, 0);
    for (int i = 0; i < 12; ++i) {
        CHECK(four[4 * i] == (float)i && four[4 * i + 3] == 1.0f && four[4 * i + 1] == 0.0f);
        CHECK(three[3 * i] == 1.0f && three[3 * i + 1] == 0.0f && three[3 * i + 2] == 0.0f);
    }

    /* A pass abandoned half way is never seen. */
    target = sunlit__film_begin_pass(&film);
    float big[3] = {1000, 1000, 1000};
    sunlit__film_add(&film, 0, 0, big, 1.0f, big, big);
    sunlit__film_publish_pixel(&film, target, 0);
    sunlit__film_end_pass(&film, target, 2, 0);
    float c1[12];
    sunlit__film_read(&film, SUNLIT_PASS_SAMPLE_COUNT, c1, 1, 0, 0);
    CHECK(c1[0] == 1.0f);
    sunlit__film_free(&film);

    CHECK_STATUS(sunlit__film_create(&film, 0, 0, 16384, 16385, "test"),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "2^28") != NULL);
}

/* A writer publishes pass after pass with every pixel equal to the pass
 * number; readers check every read is one pass throughout. */
typedef struct race {
    sunlit__film *film;
    atomic_int stop;
    atomic_int mixed;
    atomic_int reads;
} race;

static void *race_reader(void *argument)
{
    race *r = argument;
    int64_t n = r->film->pixels;
    float *buffer = malloc((size_t)n * sizeof(float));
    while (!atomic_load(&r->stop)) {
        sunlit__film_read(r->film, SUNLIT_PASS_SAMPLE_COUNT, buffer, 1, 0, 0);
        for (int64_t i = 1; i < n; ++i)
            if (buffer[i] != buffer[0]) {
                atomic_store(&r->mixed, 1);
                break;
            }
        atomic_fetch_add(&r->reads, 1);
    }
    free(buffer);
    return NULL;
}

static void test_film_race(void)
{
    sunlit__film film;
    CHECK_OK(sunlit__film_create(&film, 0, 0, 64, 64, "test"));
    race r = {&film, 0, 0, 0};
    pthread_t readers[2];
    for (int k = 0; k < 2; ++k)
        pthread_create(&readers[k], NULL, race_reader, &r);
    const float z[3] = {0, 0, 0};
    for (int pass = 1; pass <= 300; ++pass) {
        int target = sunlit__film_begin_pass(&film);
        for (int64_t i = 0; i < film.pixels; ++i) {
            sunlit__film_add(&film, i, (uint32_t)(pass - 1) % 2u, z, 0.0f, z, z);
            sunlit__film_publish_pixel(&film, target, i);
        }
        sunlit__film_end_pass(&film, target, pass, 1);
    }
    atomic_store(&r.stop, 1);
    for (int k = 0; k < 2; ++k)
        pthread_join(readers[k], NULL);
    CHECK(!atomic_load(&r.mixed));
    CHECK(atomic_load(&r.reads) > 0);
    printf("film race: %d reads, none mixed\n", atomic_load(&r.reads));
    sunlit__film_free(&film);
}

static void test_worker_failure(void)
{
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = 2;
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(&dp, &device));
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(device, &scene));
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = 40;
    p.height = 24;
    p.samples = 5;
    p.tile_size = 8;
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    sunlit__render_inject_failure(render, 1, 7);
    CHECK_STATUS(sunlit_render_run(render), SUNLIT_ERROR_INTERNAL);
    CHECK(strstr(sunlit_last_error(), "tile 7") != NULL);
    sunlit_status device_status;
    const char *message = sunlit_device_last_error(device, &device_status);
    CHECK(device_status == SUNLIT_ERROR_INTERNAL);
    CHECK(strstr(message, "tile 7") != NULL);
    /* Waiting again gives the same status and message. */
    CHECK_STATUS(sunlit_render_wait(render), SUNLIT_ERROR_INTERNAL);
    CHECK(strstr(sunlit_last_error(), "tile 7") != NULL);
    sunlit_render_progress progress;
    sunlit_render_progress_init(&progress);
    CHECK_OK(sunlit_render_get_progress(render, &progress));
    CHECK(progress.state == SUNLIT_RENDER_FAILED);
    CHECK(progress.passes_done == 1);
    float count[40 * 24];
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0));
    int whole = 1;
    for (int i = 0; i < 40 * 24; ++i)
        whole &= count[i] == 1.0f;
    CHECK(whole);
    sunlit_render_destroy(render);
    sunlit_scene_destroy(scene);
    sunlit_device_destroy(device);
}

/* The image's mean luminance and its variance, from the combined and
 * variance passes of a finished render (pixels are independent). */
static void image_mean(sunlit_render *render, int pixels, double *mean, double *variance)
{
    float *combined = malloc(sizeof(float) * 4 * pixels);
    float *var = malloc(sizeof(float) * 3 * pixels);
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, var, 3, 0, 0));
    *mean = 0.0;
    *variance = 0.0;
    for (int i = 0; i < pixels; ++i) {
        *mean += sunlit__luminance_f(combined + 4 * i) / pixels;
        /* Channels are correlated: bound the luminance's variance by the
         * fully correlated case, (sum_c w_c sigma_c)^2. */
        double sigma = 0.2126 * sqrt(var[3 * i]) + 0.7152 * sqrt(var[3 * i + 1]) +
                       0.0722 * sqrt(var[3 * i + 2]);
        *variance += sigma * sigma / ((double)pixels * pixels);
    }
    free(combined);
    free(var);
}

static void test_strategy_reaches_integrator(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = 32;
    p.height = 24;
    p.samples = 32;
    p.samples_per_pass = 8;
    p.max_bounces = 2;
    double mean[2], variance[2];
    float first[2];
    for (int k = 0; k < 2; ++k) {
        sunlit_render *render = NULL;
        CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
        if (k == 1)
            sunlit__render_set_strategy(render, SUNLIT__STRATEGY_BSDF_ONLY);
        CHECK_OK(sunlit_render_run(render));
        image_mean(render, 32 * 24, &mean[k], &variance[k]);
        float c[32 * 24 * 4];
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, c, 4, 0, 0));
        first[k] = c[4 * (20 * 32 + 16)]; /* a ground pixel */
        sunlit_render_destroy(render);
    }
    CHECK(first[0] != first[1]);
    CHECK_NEAR(mean[1], mean[0], 5.0 * sqrt(variance[0] + variance[1]));
    printf("strategy: MIS mean %.5f, BSDF-only mean %.5f (5 sigma %.5f)\n", mean[0], mean[1],
           5.0 * sqrt(variance[0] + variance[1]));
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_perspective_fit_and_shift();
    test_orthographic();
    test_rotated_camera();
    test_ray_round_trip_and_clip();
    test_thin_lens();
    test_bad_camera();
    test_filter_centres();
    test_filter_distribution();
    test_zeroed_block();
    test_film_layout();
    test_film_statistics();
    test_film_readback();
    test_film_race();
    test_worker_failure();
    test_strategy_reaches_integrator();
    return check_report("test_render_parts");
}
