/*
 * test_render_regression.c — regression renders against stored references
 * (public API only). The scenes are in regression_scenes.h; the references
 * are small EXRs in tests/data/render_references/: <case>.exr (the combined
 * pass, RGB) and <case>_variance.exr (the variance of each pixel's mean,
 * RGB), made by this program:
 *
 *     test_render_regression --update tests/data/render_references
 *
 * which renders every case at REFERENCE_SAMPLE_FACTOR times the test's
 * samples with another seed (REFERENCE_SEED). Run it again, and commit the
 * files, when a change of the renderer is meant to change its pictures.
 *
 * Why statistics and not bits: on one machine the renderer is deterministic,
 * but another compiler, libm or CPU changes the last bits of a few numbers
 * and then whole paths. The test therefore renders with another seed than
 * the reference and asks whether the two images differ by more than their
 * noise. Per pixel and channel
 *
 *     z = (a - b) / sqrt(var_a + var_b + floor^2),
 *
 * var the film's variance of the mean (s^2 / n), each taken as the larger
 * of the pixel's own and the mean over its 3 x 3 neighbours: a pixel whose
 * few samples missed a rare bright path (a caustic, a small lamp seen in a
 * glossy surface) shows a small own variance, the heavy-tail trap of the
 * t statistic (test_integrator.c's furnace notes the same). floor is
 * FLOOR_RELATIVE x the larger value plus FLOOR_ABSOLUTE x the image's mean:
 * float rounding of exact estimates (a pixel of sky seen directly) across
 * compilers. Three criteria, each with its false-alarm rate for a correct
 * renderer (z close to standard normal, pixels independent):
 *
 *   - bias: per channel, Z = sum(a - b) / sqrt(sum(var_a + var_b)) over the
 *     pixels, |Z| <= BIAS_SIGMAS (5: 5.7e-7 per channel under normality;
 *     the sum of ~1500 pixels is normal by the central limit theorem even
 *     when single pixels are not). It catches a change of brightness;
 *   - chi-square: the mean of z^2 over pixels and channels <= 1 +
 *     CHI2_SIGMAS sqrt(2 / N), N pixels. Its mean is <= 1 (the variances
 *     are taken large) and its standard deviation sqrt(2 / (3 N)) for
 *     independent channels, sqrt(2 / N) at worst (grey scenes: the three
 *     channels move together), so 6 such deviations are a false alarm
 *     below 1e-6 for normal z. It catches local changes (a moved shadow);
 *   - outliers: the fraction of pixels with a channel beyond 4 sigma <=
 *     OUTLIER_FRACTION (1%). For normal z that is 1.9e-4 per pixel (three
 *     channels), 0.3 pixels of 1536 expected; 1% leaves room for the heavy
 *     tails a few glossy pixels have, and is still exceeded by a shadow
 *     edge that moved.
 * `--seeds K` renders every case with K other seeds and prints the three
 * statistics for each (the false-alarm study of docs/rendering.md).
 *
 * The test proves the criteria can fail: every case's render scaled by 1.02
 * in its noisy pixels only (those with variance above the floor, so that
 * the exact sky pixels cannot give it away), and sun_sky re-rendered with
 * the sun moved by PERTURB_SUN_DEG (5) degrees of azimuth, must be refused.
 *
 * On a failure it writes, into a folder it names (under the build tree,
 * SUNLIT_TEST_OUTPUT_DIR): <case>_render.exr, <case>_render_variance.exr,
 * <case>_reference.exr and <case>_zscore.png, the render, the reference and
 * a heat map of the z-scores (the channel of largest |z|, red where the
 * render is brighter, blue where darker, white at 0, saturated at 6 sigma),
 * side by side with a title and a legend.
 */
#include "check.h"
#include "regression_scenes.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifndef SUNLIT_TEST_DATA_DIR
#define SUNLIT_TEST_DATA_DIR "tests/data"
#endif
#ifndef SUNLIT_TEST_OUTPUT_DIR
#define SUNLIT_TEST_OUTPUT_DIR "test_output"
#endif

#define REFERENCE_SAMPLE_FACTOR 4
#define REFERENCE_SEED 1001u
#define BIAS_SIGMAS 5.0
#define CHI2_SIGMAS 6.0
#define OUTLIER_SIGMAS 4.0
#define OUTLIER_FRACTION 0.01
#define FLOOR_RELATIVE 1e-4
#define FLOOR_ABSOLUTE 1e-6
#define PERTURB_SCALE 1.02
#define PERTURB_SUN_DEG 5.0

/* An RGB picture and the variance of each pixel's mean. */
typedef struct picture {
    int width, height;
    float *rgb, *variance;
} picture;

static void picture_free(picture *p)
{
    free(p->rgb);
    free(p->variance);
    p->rgb = p->variance = NULL;
}

typedef struct comparison {
    double bias_z[3];   /* per channel */
    double chi2_mean;   /* mean z^2 */
    double chi2_limit;
    double outlier_fraction;
    double worst_z;     /* largest |z| */
    int pass;
} comparison;

/* ---- rendering ---------------------------------------------------------------- */

static sunlit_status render_case(const regression_case *c, const regression_options *options,
                                 int sample_factor, uint64_t seed, const char *write_folder,
                                 picture *out, regression_setup *setup_out)
{
    regression_setup setup;
    memset(&setup, 0, sizeof setup);
    sunlit_status s = c->build(options, &setup);
    if (s != SUNLIT_OK) {
        fprintf(stderr, "%s: building the scene failed: %s\n", c->name, sunlit_last_error());
        return s;
    }
    setup.params.samples *= sample_factor;
    if (seed)
        setup.params.seed = seed;
    sunlit_render *render = NULL;
    s = sunlit_render_create(setup.scene, &setup.camera, &setup.params, &render);
    if (s == SUNLIT_OK)
        s = sunlit_render_run(render);
    int w = setup.params.border_width ? setup.params.border_width : setup.params.width;
    int h = setup.params.border_height ? setup.params.border_height : setup.params.height;
    out->width = w;
    out->height = h;
    out->rgb = malloc((size_t)w * h * 3 * sizeof(float));
    out->variance = malloc((size_t)w * h * 3 * sizeof(float));
    if (s == SUNLIT_OK && (!out->rgb || !out->variance))
        s = SUNLIT_ERROR_OUT_OF_MEMORY;
    if (s == SUNLIT_OK)
        s = sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->rgb, 3, 0, 0);
    if (s == SUNLIT_OK)
        s = sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, out->variance, 3, 0, 0);
    if (s == SUNLIT_OK && write_folder) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s.exr", write_folder, c->name);
        s = sunlit_render_write_exr(render, SUNLIT_PASS_COMBINED, path);
        if (s == SUNLIT_OK) {
            snprintf(path, sizeof path, "%s/%s_variance.exr", write_folder, c->name);
            s = sunlit_render_write_exr(render, SUNLIT_PASS_VARIANCE, path);
        }
    }
    if (s != SUNLIT_OK)
        fprintf(stderr, "%s: rendering failed: %s\n", c->name, sunlit_last_error());
    sunlit_render_destroy(render);
    sunlit_scene_destroy(setup.scene);
    if (setup_out) {
        setup.scene = NULL;
        *setup_out = setup;
    }
    if (s != SUNLIT_OK)
        picture_free(out);
    return s;
}

/* The reference of `name`, cropped to w x h at (x0, y0). */
static sunlit_status load_reference(const char *name, int x0, int y0, int w, int h,
                                    picture *out)
{
    const char *suffix[2] = {"", "_variance"};
    float **dest[2] = {&out->rgb, &out->variance};
    out->width = w;
    out->height = h;
    out->rgb = out->variance = NULL;
    for (int k = 0; k < 2; ++k) {
        char path[1024];
        snprintf(path, sizeof path, "%s/render_references/%s%s.exr", SUNLIT_TEST_DATA_DIR,
                 name, suffix[k]);
        sunlit_image *image = NULL;
        sunlit_status s = sunlit_image_load(path, &image);
        if (s != SUNLIT_OK) {
            fprintf(stderr, "%s: %s\n", name, sunlit_last_error());
            picture_free(out);
            return s;
        }
        int iw = sunlit_image_width(image), ih = sunlit_image_height(image);
        if (x0 + w > iw || y0 + h > ih) {
            fprintf(stderr, "%s: reference %s is %d x %d, smaller than the render\n", name,
                    path, iw, ih);
            sunlit_image_destroy(image);
            picture_free(out);
            return SUNLIT_ERROR_FORMAT;
        }
        *dest[k] = malloc((size_t)w * h * 3 * sizeof(float));
        if (!*dest[k]) {
            sunlit_image_destroy(image);
            picture_free(out);
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        }
        const float *px = sunlit_image_pixels(image);
        for (int y = 0; y < h; ++y)
            memcpy(*dest[k] + (size_t)y * w * 3, px + ((size_t)(y + y0) * iw + x0) * 3,
                   (size_t)w * 3 * sizeof(float));
        sunlit_image_destroy(image);
    }
    return SUNLIT_OK;
}

/* ---- the statistics ------------------------------------------------------------- */

/* max(own variance, mean of the 3 x 3 neighbourhood clipped to the image). */
static double robust_variance(const picture *p, int x, int y, int c)
{
    double sum = 0.0;
    int n = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= p->width || yy >= p->height)
                continue;
            sum += p->variance[((size_t)yy * p->width + xx) * 3 + c];
            ++n;
        }
    double own = p->variance[((size_t)y * p->width + x) * 3 + c];
    return fmax(own, sum / n);
}

static double picture_mean(const picture *p)
{
    double sum = 0.0;
    size_t n = (size_t)p->width * p->height * 3;
    for (size_t i = 0; i < n; ++i)
        sum += p->rgb[i];
    return sum / (double)n;
}

/* z of every pixel and channel into z (may be NULL), and the criteria. */
static comparison compare(const picture *a, const picture *b, float *z_out)
{
    comparison r;
    memset(&r, 0, sizeof r);
    const int n = a->width * a->height;
    const double level = fabs(picture_mean(b));
    double diff[3] = {0, 0, 0}, var[3] = {0, 0, 0}, chi2 = 0.0;
    int outliers = 0;
    for (int y = 0; y < a->height; ++y)
        for (int x = 0; x < a->width; ++x) {
            size_t i = (size_t)y * a->width + x;
            int outlier = 0;
            for (int c = 0; c < 3; ++c) {
                double va = a->rgb[i * 3 + c], vb = b->rgb[i * 3 + c];
                double floor = FLOOR_RELATIVE * fmax(fabs(va), fabs(vb)) +
                               FLOOR_ABSOLUTE * level + 1e-30;
                double v = robust_variance(a, x, y, c) + robust_variance(b, x, y, c);
                double z = (va - vb) / sqrt(v + floor * floor);
                diff[c] += va - vb;
                var[c] += v + floor * floor;
                chi2 += z * z;
                r.worst_z = fmax(r.worst_z, fabs(z));
                outlier |= fabs(z) > OUTLIER_SIGMAS;
                if (z_out)
                    z_out[i * 3 + c] = (float)z;
            }
            outliers += outlier;
        }
    r.pass = 1;
    for (int c = 0; c < 3; ++c) {
        r.bias_z[c] = diff[c] / sqrt(var[c]);
        r.pass &= fabs(r.bias_z[c]) <= BIAS_SIGMAS;
    }
    r.chi2_mean = chi2 / (3.0 * n);
    r.chi2_limit = 1.0 + CHI2_SIGMAS * sqrt(2.0 / n);
    r.pass &= r.chi2_mean <= r.chi2_limit;
    r.outlier_fraction = (double)outliers / n;
    r.pass &= r.outlier_fraction <= OUTLIER_FRACTION;
    return r;
}

static void print_comparison(const char *name, const char *what, const comparison *r)
{
    printf("  %-10s %-22s bias z %+6.2f %+6.2f %+6.2f, mean z^2 %.3f (limit %.3f), "
           "beyond 4 sigma %.2f%%, worst %.1f sigma: %s\n",
           name, what, r->bias_z[0], r->bias_z[1], r->bias_z[2], r->chi2_mean, r->chi2_limit,
           100.0 * r->outlier_fraction, r->worst_z, r->pass ? "same" : "DIFFERENT");
}

/* ---- the failure's pictures ------------------------------------------------------ */

static int make_folder(const char *path)
{
    char buffer[1024];
    snprintf(buffer, sizeof buffer, "%s", path);
    for (char *p = buffer + 1; *p; ++p)
        if (*p == '/') {
            *p = '\0';
            if (mkdir(buffer, 0777) != 0 && errno != EEXIST)
                return -1;
            *p = '/';
        }
    return mkdir(buffer, 0777) != 0 && errno != EEXIST ? -1 : 0;
}

static sunlit_status write_rgb_exr(const char *folder, const char *name, const char *what,
                                   int w, int h, const float *rgb)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s_%s.exr", folder, name, what);
    sunlit_image *image = NULL;
    sunlit_status s = sunlit_image_create(w, h, rgb, &image);
    if (s == SUNLIT_OK)
        s = sunlit_image_write_exr(image, path);
    sunlit_image_destroy(image);
    return s;
}

static uint8_t srgb_byte(double v)
{
    v = v <= 0.0 ? 0.0 : v >= 1.0 ? 1.0 : v;
    v = v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055; /* IEC 61966-2-1 */
    return (uint8_t)(v * 255.0 + 0.5);
}

/* z in [-6, 6] on a diverging scale: blue (darker than the reference),
 * white (0), red (brighter). */
static void heat(double z, uint8_t rgb[3])
{
    double t = fmin(1.0, fabs(z) / 6.0);
    uint8_t full = 255, fade = (uint8_t)(255.0 * (1.0 - t) + 0.5);
    rgb[0] = z > 0 ? full : fade;
    rgb[1] = fade;
    rgb[2] = z < 0 ? full : fade;
}

/* The render, the reference and the z map side by side, each scaled 4x,
 * under a title and over a legend bar. */
static sunlit_status write_heat_map(const char *folder, const char *name, const picture *a,
                                    const picture *b, const float *z, const comparison *r)
{
    const int scale = 4, pw = a->width * scale, ph = a->height * scale, gap = 8;
    const int title = 44, legend = 40;
    const int w = 3 * pw + 4 * gap, h = title + ph + legend;
    uint8_t *pixels = calloc((size_t)w * h * 3, 1);
    if (!pixels)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    memset(pixels, 40, (size_t)w * h * 3);
    /* Exposure: the reference's mean maps to 0.18 (middle grey). */
    double mean = picture_mean(b), exposure = mean > 0.0 ? 0.18 / mean : 1.0;
    for (int panel = 0; panel < 3; ++panel)
        for (int y = 0; y < ph; ++y)
            for (int x = 0; x < pw; ++x) {
                size_t i = (size_t)(y / scale) * a->width + x / scale;
                uint8_t *o = pixels + ((size_t)(title + y) * w + gap + panel * (pw + gap) + x) * 3;
                if (panel < 2) {
                    const float *rgb = (panel == 0 ? a : b)->rgb + i * 3;
                    for (int c = 0; c < 3; ++c)
                        o[c] = srgb_byte(rgb[c] * exposure);
                } else {
                    double zc = 0.0;
                    for (int c = 0; c < 3; ++c)
                        if (fabs(z[i * 3 + c]) > fabs(zc))
                            zc = z[i * 3 + c];
                    heat(zc, o);
                }
            }
    /* The legend: a bar from -6 to +6 sigma under the z panel. */
    const int bar_x = gap + 2 * (pw + gap), bar_y = title + ph + 6;
    for (int x = 0; x < pw; ++x)
        for (int y = 0; y < 10; ++y)
            heat(-6.0 + 12.0 * (x + 0.5) / pw, pixels + ((size_t)(bar_y + y) * w + bar_x + x) * 3);
    const uint8_t white[3] = {235, 235, 235};
    char text[256];
    snprintf(text, sizeof text, "%s: render | reference | z (bias %+.1f %+.1f %+.1f, z^2 %.2f)",
             name, r->bias_z[0], r->bias_z[1], r->bias_z[2], r->chi2_mean);
    /* Labels are a help, not the result: a machine without a font still
     * gets the picture. */
    sunlit_status label = sunlit_ldr_draw_text(pixels, w, h, gap, 18, 13, white, text, NULL);
    if (label == SUNLIT_OK) {
        snprintf(text, sizeof text, "%.2f%% of pixels beyond 4 sigma, worst %.1f sigma",
                 100.0 * r->outlier_fraction, r->worst_z);
        sunlit_ldr_draw_text(pixels, w, h, gap, 38, 13, white, text, NULL);
        sunlit_ldr_draw_text(pixels, w, h, bar_x, bar_y + 28, 12, white,
                             "-6 sigma      0      +6 sigma", NULL);
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s_zscore.png", folder, name);
    sunlit_status s = sunlit_image_write_ldr(path, w, h, pixels);
    free(pixels);
    return s;
}

static void report_failure(const char *name, const picture *a, const picture *b,
                           const comparison *r, int unexpected)
{
    const char *folder = SUNLIT_TEST_OUTPUT_DIR "/render_regression";
    float *z = malloc((size_t)a->width * a->height * 3 * sizeof *z);
    if (!z || make_folder(folder) != 0) {
        fprintf(stderr, "%s: differs from its reference; could not make %s\n", name, folder);
        free(z);
        return;
    }
    compare(a, b, z);
    sunlit_status s = write_rgb_exr(folder, name, "render", a->width, a->height, a->rgb);
    if (s == SUNLIT_OK)
        s = write_rgb_exr(folder, name, "render_variance", a->width, a->height, a->variance);
    if (s == SUNLIT_OK)
        s = write_rgb_exr(folder, name, "reference", b->width, b->height, b->rgb);
    if (s == SUNLIT_OK)
        s = write_heat_map(folder, name, a, b, z, r);
    free(z);
    if (s != SUNLIT_OK)
        fprintf(stderr, "%s: differs from its reference; writing the pictures into %s "
                "failed: %s\n", name, folder, sunlit_last_error());
    else
        fprintf(unexpected ? stderr : stdout, "%s: differs from its reference%s: render, "
                "reference and z-score picture in %s/%s_*\n", name,
                unexpected ? "" : " (as it must)", folder, name);
}

/* ---- the modes ------------------------------------------------------------------- */

static int update(const char *folder)
{
    if (make_folder(folder) != 0) {
        fprintf(stderr, "cannot make %s\n", folder);
        return 1;
    }
    const regression_options none = {0.0};
    for (int k = 0; k < REGRESSION_CASE_COUNT; ++k) {
        const regression_case *c = &regression_cases[k];
        if (!c->has_reference)
            continue; /* compared with another case's reference */
        picture p = {0, 0, NULL, NULL};
        if (render_case(c, &none, REFERENCE_SAMPLE_FACTOR, REFERENCE_SEED, folder, &p, NULL) !=
            SUNLIT_OK)
            return 1;
        printf("%s: %d x %d, reference written to %s\n", c->name, p.width, p.height, folder);
        picture_free(&p);
    }
    return 0;
}

/* One case against its reference; when it matches, *rendered and
 * *reference (may be NULL) keep the two pictures for the caller. */
static int check_case(const regression_case *c, const regression_options *options,
                      uint64_t seed, const char *what, int expect_same, picture *rendered,
                      picture *reference)
{
    regression_setup setup;
    picture a = {0, 0, NULL, NULL}, b = {0, 0, NULL, NULL};
    if (render_case(c, options, 1, seed, NULL, &a, &setup) != SUNLIT_OK) {
        CHECK(0);
        return 0;
    }
    const char *ref = setup.reference_name ? setup.reference_name : c->name;
    sunlit_status s = load_reference(ref, setup.reference_x, setup.reference_y, a.width,
                                     a.height, &b);
    CHECK_OK(s);
    if (s != SUNLIT_OK) {
        picture_free(&a);
        return 0;
    }
    comparison r = compare(&a, &b, NULL);
    print_comparison(c->name, what, &r);
    CHECK(r.pass == expect_same);
    /* The pictures of a failure; of an expected one too (the moved sun),
     * under its own name, to show what a refused change looks like. */
    if (!r.pass) {
        char name[128];
        snprintf(name, sizeof name, "%s%s", c->name, expect_same ? "" : "_changed");
        report_failure(name, &a, &b, &r, expect_same);
    }
    if (rendered && reference && r.pass) {
        *rendered = a;
        *reference = b;
        a.rgb = a.variance = b.rgb = b.variance = NULL;
    }
    picture_free(&a);
    picture_free(&b);
    return r.pass;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--update") == 0)
        return update(argv[2]);
    int seeds = 0;
    if (argc == 3 && strcmp(argv[1], "--seeds") == 0)
        seeds = atoi(argv[2]);
    else if (argc != 1) {
        fprintf(stderr, "usage: %s [--update FOLDER | --seeds K]\n", argv[0]);
        return 2;
    }
    const regression_options none = {0.0};
    if (seeds > 0) {
        int failures = 0;
        for (int s = 0; s < seeds; ++s)
            for (int k = 0; k < REGRESSION_CASE_COUNT; ++k) {
                char what[32];
                snprintf(what, sizeof what, "seed %d", 100 + s);
                failures += !check_case(&regression_cases[k], &none, (uint64_t)(100 + s), what,
                                        1, NULL, NULL);
            }
        printf("false alarms: %d of %d comparisons\n", failures, seeds * REGRESSION_CASE_COUNT);
        return failures ? 1 : 0;
    }

    const regression_options moved = {PERTURB_SUN_DEG};
    for (int k = 0; k < REGRESSION_CASE_COUNT; ++k) {
        const regression_case *c = &regression_cases[k];
        picture a = {0, 0, NULL, NULL}, b = {0, 0, NULL, NULL};
        if (!check_case(c, &none, 0, "", 1, &a, &b))
            continue;
        /* A 2% brighter render in its noisy pixels must be refused. */
        const double level = fabs(picture_mean(&b));
        int noisy = 0;
        for (size_t i = 0; i < (size_t)a.width * a.height * 3; ++i) {
            double floor = FLOOR_RELATIVE * fabs(a.rgb[i]) + FLOOR_ABSOLUTE * level;
            if (a.variance[i] > floor * floor) {
                a.rgb[i] = (float)(a.rgb[i] * PERTURB_SCALE);
                ++noisy;
            }
        }
        comparison r = compare(&a, &b, NULL);
        char what[64];
        snprintf(what, sizeof what, "x%.2f (%d values)", PERTURB_SCALE, noisy);
        print_comparison(c->name, what, &r);
        CHECK(!r.pass);
        picture_free(&a);
        picture_free(&b);
    }
    /* A real change of the scene: the sun PERTURB_SUN_DEG further round. */
    for (int k = 0; k < REGRESSION_CASE_COUNT; ++k)
        if (strcmp(regression_cases[k].name, "sun_sky") == 0)
            check_case(&regression_cases[k], &moved, 0, "sun moved", 0, NULL, NULL);
    return check_report("test_render_regression");
}
