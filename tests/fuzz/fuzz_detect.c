/*
 * fuzz_detect.c — detection, analysis and compensation on arbitrary pixel
 * data and sizes, and the rebuild of the extraction from its saved sources
 * and regions. Byte 0 gives the width (1..64), byte 1 the height (1..32),
 * byte 2 the options (bit 0: the IES ratio instead of the fixed one; bit 1:
 * a calibrated map, nits_per_unit 1000; bits 2-3: what the rebuild gets,
 * below); the rest are the pixels as raw floats, so NaN, Inf, negatives,
 * denormals and 3e38 all occur. Pixels the input does not cover are zero.
 *
 * The rebuild (sunlit_extraction_create) gets the detection's sources and
 * regions (bits 2-3 = 0), which it must accept and turn into the same
 * residual bit for bit and the same sources (the target aborts otherwise,
 * which libFuzzer reports as a crash); or the same with one region index
 * (1), one double field of a source (2) or one region size (3) replaced by
 * bytes of the input, which it must refuse or accept without a memory error,
 * a leak or undefined behaviour.
 */
#include "fuzz_util.h"

#include <sunlit.h>

#include <math.h>
#include <stddef.h>

/* The bytes of `data` from `at` on (wrapping), as a value of `size` bytes;
 * zero for an empty input. */
static void input_bytes(const uint8_t *data, size_t length, size_t at, void *value, size_t size)
{
    memset(value, 0, size);
    for (size_t k = 0; k < size && length > 0; ++k)
        ((uint8_t *)value)[k] = data[(at + k) % length];
}

static int same_source(const sunlit_source *a, const sunlit_source *b)
{
    /* Runs of doubles and each integer on its own: the padding after the
     * integers is not compared. */
    return memcmp(a->direction, b->direction, 7 * sizeof(double)) == 0 &&
           a->pixels == b->pixels &&
           memcmp(a->irradiance_rgb, b->irradiance_rgb, 6 * sizeof(double)) == 0 &&
           a->clipped == b->clipped &&
           memcmp(&a->disc_radius_deg, &b->disc_radius_deg, 2 * sizeof(double)) == 0 &&
           a->is_sun == b->is_sun && a->colour_plausible == b->colour_plausible &&
           memcmp(a->daylight_rgb, b->daylight_rgb, 4 * sizeof(double)) == 0;
}

/* Save the extraction's sources and regions, rebuild it (perturbed by
 * `mode`, from the input's bytes) and, unperturbed, compare. */
static void rebuild(const sunlit_image *map, const sunlit_extraction *detected, unsigned mode,
                    const uint8_t *data, size_t length)
{
    int count = sunlit_extraction_source_count(detected);
    size_t slots = count > 0 ? (size_t)count : 1u;
    sunlit_source *sources = calloc(slots, sizeof *sources);
    int64_t *sizes = calloc(slots, sizeof *sizes), total = 0;
    if (!sources || !sizes)
        goto done;
    for (int i = 0; i < count; ++i) {
        sunlit_source_init(&sources[i]);
        if (sunlit_extraction_source(detected, i, &sources[i]) != SUNLIT_OK ||
            sunlit_extraction_region(detected, i, NULL, 0, &sizes[i]) != SUNLIT_OK)
            abort(); /* the accessors of a valid extraction cannot fail */
        total += sizes[i];
    }
    int64_t *pixels = calloc(total > 0 ? (size_t)total : 1u, sizeof *pixels);
    if (!pixels)
        goto done;
    for (int i = 0, offset = 0; i < count; offset += (int)sizes[i], ++i) {
        int64_t written = 0;
        if (sunlit_extraction_region(detected, i, pixels + offset, sizes[i], &written) !=
                SUNLIT_OK ||
            written != sizes[i])
            abort();
    }
    uint16_t where = 0;
    input_bytes(data, length, 7, &where, sizeof where);
    if (mode == 1 && total > 0)
        input_bytes(data, length, 11, &pixels[where % total], sizeof *pixels);
    if (mode == 2 && count > 0) {
        /* One of the 7 doubles of a source after its size field (direction
         * to solid_angle_sr). */
        char *fields = (char *)&sources[where % count] + offsetof(sunlit_source, direction);
        input_bytes(data, length, 19, fields + (where >> 8) % 7 * sizeof(double),
                    sizeof(double));
    }
    if (mode == 3 && count > 0)
        input_bytes(data, length, 11, &sizes[where % count], sizeof *sizes);

    sunlit_extraction *rebuilt = NULL;
    sunlit_status status =
        sunlit_extraction_create(map, NULL, sources, count, sizes, pixels, total, &rebuilt);
    if (status != SUNLIT_OK && rebuilt)
        abort(); /* a refusal leaves the out-pointer untouched */
    if (mode == 0) {
        if (status != SUNLIT_OK || sunlit_extraction_source_count(rebuilt) != count)
            abort();
        for (int i = 0; i < count; ++i) {
            sunlit_source again;
            sunlit_source_init(&again);
            if (sunlit_extraction_source(rebuilt, i, &again) != SUNLIT_OK ||
                !same_source(&again, &sources[i]))
                abort();
        }
        sunlit_image *a = NULL, *b = NULL;
        if (sunlit_extraction_residual(detected, map, &a) == SUNLIT_OK &&
            sunlit_extraction_residual(rebuilt, map, &b) == SUNLIT_OK &&
            memcmp(sunlit_image_pixels(a), sunlit_image_pixels(b),
                   (size_t)sunlit_image_width(map) * sunlit_image_height(map) * 3 *
                       sizeof(float)) != 0)
            abort();
        sunlit_image_release(a);
        sunlit_image_release(b);
    } else if (status == SUNLIT_OK) {
        sunlit_analysis analysis;
        sunlit_analysis_init(&analysis);
        (void)sunlit_analyze(map, rebuilt, &analysis);
        sunlit_environment *environment = NULL;
        if (sunlit_environment_create(map, rebuilt, NULL, &environment) == SUNLIT_OK)
            sunlit_environment_release(environment);
    }
    sunlit_extraction_destroy(rebuilt);
    free(pixels);
done:
    free(sources);
    free(sizes);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 3)
        return 0;
    int width = 1 + data[0] % 64, height = 1 + data[1] % 32;
    unsigned options = data[2];
    data += 3;
    size -= 3;
    size_t count = (size_t)width * height * 3;
    float *rgb = calloc(count, sizeof *rgb);
    if (!rgb)
        return 0;
    size_t bytes = size < count * sizeof *rgb ? size : count * sizeof *rgb;
    memcpy(rgb, data, bytes);

    sunlit_image *map = NULL;
    if (sunlit_image_create(width, height, rgb, &map) != SUNLIT_OK) {
        free(rgb);
        return 0;
    }
    free(rgb);
    if (options & 2)
        (void)sunlit_image_set_nits_per_unit(map, 1000.0);

    sunlit_extraction *extraction = NULL;
    if (sunlit_detect(map, NULL, &extraction) == SUNLIT_OK) {
        sunlit_analysis analysis;
        sunlit_analysis_init(&analysis);
        (void)sunlit_analyze(map, extraction, &analysis);

        /* The classification of anything: a kind, a confidence in
         * [0.5, 1], and every figure a number (NaN would reach the JSON
         * and the add-on's panel). */
        sunlit_scene_class scene;
        sunlit_scene_class_init(&scene);
        if (sunlit_classify_scene(map, extraction, &scene) == SUNLIT_OK) {
            const double figures[] = {
                scene.confidence, scene.sun_elevation_deg, scene.sun_core_radius_deg,
                scene.sun_contrast, scene.sun_cct_k, scene.sun_duv, scene.sun_expected_cct_k,
                scene.second_source_share, scene.open_sky_fraction,
                scene.sky_cie_rms_log_error, scene.sky_cct_k, scene.sky_daylight_distance,
                scene.upper_lower_ratio, scene.sky_luminance_nits, scene.sources_share,
                scene.light_concentration, scene.median_over_mean};
            for (size_t i = 0; i < sizeof figures / sizeof figures[0]; ++i)
                if (isnan(figures[i]))
                    abort();
            if (!sunlit_scene_kind_name(scene.kind) ||
                !(scene.confidence >= 0.5 && scene.confidence <= 1.0))
                abort();
        }

        sunlit_compensation_params params;
        sunlit_compensation_params_init(&params);
        /* The CLI's default target, or the IES clear sky's. */
        params.ratio_mode = options & 1 ? SUNLIT_RATIO_IES : SUNLIT_RATIO_FITTED_SKY;
        sunlit_compensation compensation;
        sunlit_compensation_init(&compensation);
        (void)sunlit_correct_compensate(map, extraction, &params, &compensation);

        sunlit_image *residual = NULL;
        if (sunlit_extraction_residual(extraction, map, &residual) == SUNLIT_OK)
            sunlit_image_release(residual);
        rebuild(map, extraction, (options >> 2) & 3, data, size);
        sunlit_extraction_destroy(extraction);
    }
    sunlit_image_release(map);
    return 0;
}
