/*
 * test_image_stats.c — the whole-map statistics an image keeps
 * (native/src/image/stats.c): detection and analysis of a map measured
 * while it was read or created must not walk its pixels again, must agree
 * bit for bit with a map measured afresh, and must never use figures its
 * pixels no longer have.
 *
 * The image's layout comes from the library's internal header: one check
 * writes pixels behind the library's back (no caller can), to prove which
 * pixels a call reads.
 */
#include "../../native/src/image/image.h"

#include "check.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Odd height and a width that is no multiple of 8 (segments of unequal
 * widths, a middle row across the horizon); taller than the loader's strip
 * for this width (768 rows), so loading takes two strips. */
enum { W = 2050, H = 1025 };

/* A hostile map: a graded, noisy sky, a true-size sun of 1e5, a lamp below
 * the horizon, and every pixel class the statistics count (NaN, Inf,
 * negative luminance, a negative channel to clamp, black). */
static float *hostile_pixels(void)
{
    float *rgb = malloc((size_t)W * H * 3 * sizeof *rgb);
    if (!rgb)
        return NULL;
    uint32_t state = 12345u;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            state = state * 1664525u + 1013904223u;
            float noise = 1.0f + 0.05f * (float)(state >> 8) / 16777216.0f;
            float *p = rgb + ((size_t)y * W + x) * 3;
            float sky = (1.5f - (float)y / H) * noise;
            p[0] = 0.8f * sky;
            p[1] = sky;
            p[2] = 1.3f * sky;
        }
    for (int y = 200; y < 203; ++y)
        for (int x = 700; x < 703; ++x) {
            float *p = rgb + ((size_t)y * W + x) * 3;
            p[0] = p[1] = p[2] = 1e5f;
        }
    float *lamp = rgb + ((size_t)800 * W + 300) * 3;
    lamp[0] = lamp[1] = lamp[2] = 500.0f;
    rgb[((size_t)10 * W + 10) * 3 + 1] = NAN;
    rgb[((size_t)600 * W + 2049) * 3 + 2] = INFINITY;
    rgb[((size_t)20 * W + 1500) * 3 + 0] = -INFINITY;
    float *negative = rgb + ((size_t)30 * W + 30) * 3;
    negative[0] = negative[1] = negative[2] = -2.0f;
    float *clamp = rgb + ((size_t)40 * W + 1000) * 3;
    clamp[0] = -1e-3f;
    float *black = rgb + ((size_t)50 * W + 2000) * 3;
    black[0] = black[1] = black[2] = 0.0f;
    return rgb;
}

typedef struct measured {
    sunlit_analysis analysis;
    int sources;
    sunlit_source source[4];
    double means[16];
    double horizontal_lx;
} measured;

static measured measure(sunlit_image *image)
{
    measured m;
    memset(&m, 0, sizeof m);
    sunlit_analysis_init(&m.analysis);
    for (int s = 0; s < 4; ++s)
        sunlit_source_init(&m.source[s]);
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(image, NULL, &ex));
    if (!ex)
        return m;
    CHECK_OK(sunlit_analyze(image, ex, &m.analysis));
    m.sources = sunlit_extraction_source_count(ex);
    for (int s = 0; s < m.sources && s < 4; ++s)
        CHECK_OK(sunlit_extraction_source(ex, s, &m.source[s]));
    CHECK_OK(sunlit_extraction_segment_means(ex, m.means));
    CHECK_OK(sunlit_image_horizontal_illuminance(image, &m.horizontal_lx));
    sunlit_extraction_destroy(ex);
    return m;
}

/* The same doubles, bit for bit (both structs are zeroed before filling,
 * so their padding agrees too). */
static void check_same(const measured *a, const measured *b, const char *what)
{
    int same = memcmp(a, b, sizeof *a) == 0;
    if (!same)
        fprintf(stderr, "%s: max %.17g / %.17g, sky %.17g / %.17g, nan %lld / %lld\n", what,
                a->analysis.max_luminance, b->analysis.max_luminance,
                a->analysis.sky_illuminance_h, b->analysis.sky_illuminance_h,
                (long long)a->analysis.nan_pixels, (long long)b->analysis.nan_pixels);
    CHECK(same);
}

/* An image made from pixels is measured as they are copied; one whose
 * pixels were handed out for writing is measured by every call: the two
 * give the same report. So does the file, read back in strips. */
static void test_cached_equals_recomputed(const float *rgb, const char *folder)
{
    sunlit_image *cached = NULL, *fresh = NULL, *loaded = NULL;
    CHECK_OK(sunlit_image_create(W, H, rgb, &cached));
    CHECK_OK(sunlit_image_clone(cached, &fresh));
    if (!cached || !fresh)
        return;
    CHECK(cached->stats_valid);
    CHECK(fresh->stats_valid); /* a clone keeps them: same pixels */
    CHECK(sunlit_image_pixels_mutable(fresh) != NULL);
    CHECK(!fresh->stats_valid);

    measured a = measure(cached), b = measure(fresh);
    check_same(&a, &b, "created vs measured afresh");
    CHECK(a.sources == 1);
    CHECK(a.analysis.nan_pixels == 1 && a.analysis.inf_pixels == 2);
    CHECK(a.analysis.negative_pixels == 1 && a.analysis.clamped_pixels == 1);

    char path[512];
    snprintf(path, sizeof path, "%s/hostile.exr", folder);
    CHECK_OK(sunlit_image_write_exr(cached, path));
    CHECK_OK(sunlit_image_load(path, &loaded));
    if (loaded) {
        CHECK(loaded->stats_valid);
        measured c = measure(loaded);
        check_same(&a, &c, "created vs loaded");
        sunlit_image_destroy(loaded);
    }
    remove(path);
    sunlit_image_destroy(cached);
    sunlit_image_destroy(fresh);
}

/* Detection and analysis of a measured map read no pixel beyond the
 * sources' neighbourhoods: NaNs written behind the library's back (which
 * no caller can do) into the sky far from every source go unseen. This is
 * what makes `sunlit analyze` cost little more than the read. */
static void test_no_second_pass(const float *rgb)
{
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create(W, H, rgb, &image));
    if (!image)
        return;
    measured before = measure(image);
    for (int y = 500; y < 520; ++y)
        for (int x = 1500; x < 1600; ++x)
            image->rgb[((size_t)y * W + x) * 3] = NAN;
    measured after = measure(image);
    check_same(&before, &after, "sky pixels are not read again");
    sunlit_image_destroy(image);
}

/* A mutated image is never analysed with its old figures: through
 * sunlit_image_pixels_mutable, even through a pointer taken before an
 * earlier analysis, and by sunlit_extraction_apply. Each is compared with
 * a new image made from the changed pixels. */
static void test_mutations_are_seen(const float *rgb)
{
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create(W, H, rgb, &image));
    if (!image)
        return;
    measured original = measure(image);
    float *p = sunlit_image_pixels_mutable(image);
    for (int x = 0; x < 50; ++x)
        p[((size_t)100 * W + x) * 3 + 2] = NAN;
    measured first = measure(image);
    CHECK(first.analysis.nan_pixels == original.analysis.nan_pixels + 50);

    /* Written after that analysis through the same old pointer: a brighter
     * sun and a new lamp. */
    for (int y = 200; y < 203; ++y)
        for (int x = 700; x < 703; ++x) {
            float *q = p + ((size_t)y * W + x) * 3;
            q[0] = q[1] = q[2] = 4e5f;
        }
    float *lamp = p + ((size_t)150 * W + 1800) * 3;
    lamp[0] = lamp[1] = lamp[2] = 3000.0f;
    measured second = measure(image);
    CHECK_NEAR(second.analysis.max_luminance, 4e5, 1.0);
    CHECK(second.sources == original.sources + 1);
    sunlit_image *copy = NULL;
    CHECK_OK(sunlit_image_create(W, H, p, &copy));
    if (copy) {
        measured expected = measure(copy);
        check_same(&expected, &second, "written through an old pointer");
        sunlit_image_destroy(copy);
    }
    sunlit_image_destroy(image);

    /* In place: the residual has no sun, and its report is that of a map
     * made from the residual's pixels. */
    image = NULL;
    CHECK_OK(sunlit_image_create(W, H, rgb, &image));
    if (!image)
        return;
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(image, NULL, &ex));
    sunlit_image *residual = NULL;
    if (ex) {
        CHECK_OK(sunlit_extraction_residual(ex, image, &residual));
        CHECK_OK(sunlit_extraction_apply(ex, image));
        sunlit_extraction_destroy(ex);
    }
    CHECK(!image->stats_valid);
    measured applied = measure(image);
    CHECK(applied.analysis.max_luminance < 1e3);
    if (residual) {
        CHECK(!residual->stats_valid);
        sunlit_image *remade = NULL;
        CHECK_OK(sunlit_image_create(W, H, sunlit_image_pixels(residual), &remade));
        if (remade) {
            measured expected = measure(remade);
            check_same(&expected, &applied, "applied in place");
            measured cloned = measure(residual);
            check_same(&expected, &cloned, "residual copy");
            sunlit_image_destroy(remade);
        }
        sunlit_image_destroy(residual);
    }
    sunlit_image_destroy(image);
}

int main(void)
{
    char folder[] = "/tmp/sunlit-test-stats-XXXXXX";
    if (!mkdtemp(folder)) {
        fprintf(stderr, "cannot make a temporary folder\n");
        return 1;
    }
    float *rgb = hostile_pixels();
    CHECK(rgb != NULL);
    if (rgb) {
        test_cached_equals_recomputed(rgb, folder);
        test_no_second_pass(rgb);
        test_mutations_are_seen(rgb);
    }
    free(rgb);
    rmdir(folder);
    return check_report("test_image_stats");
}
