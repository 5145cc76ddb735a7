/*
 * analyze.c — the plausibility of a panorama (the paper, section 3):
 * dynamic range, raw and with values under 1 cd/m^2 set to 1 (the paper's
 * floor, which keeps sensor noise in the shadows from inflating the range),
 * horizontal illuminance from the sources and from the rest of the upper
 * hemisphere, and their ratio (about 4:1 for a CIE clear sky).
 */
#include "../detect/detect.h"
#include "../sky/sky.h"

#include <stdlib.h>
#include <string.h>

/* The paper's expected dynamic ranges (section 3): at least 1e6 for a map
 * with a visible sun, 1e5 for a partly cloudy sky. */
static const double visible_sun_range = 1e6;
static const double partly_cloudy_range = 1e5;

/* A pixel the residual changed: its index and its value there. */
typedef struct changed_pixel {
    int64_t index;
    const float *fill;
} changed_pixel;

static int by_index(const void *a, const void *b)
{
    const changed_pixel *x = a, *y = b;
    return (x->index > y->index) - (x->index < y->index);
}

/* The horizontal illuminance of the residual's upper hemisphere, map units,
 * summed from the residual's own pixels: the map's pixels outside every
 * region and the regions' fills. Never the map's total less the sources:
 * with a sun of 3e38 over a sky of 1, that difference is all rounding. */
static sunlit_status residual_sky(const sunlit_image *map, const sunlit_extraction *ex,
                                  const sunlit__image_stats *stats, double *out)
{
    int width = map->width, rows = sunlit__upper_rows(map->height);
    int64_t upper_end = (int64_t)rows * width, count = 0;
    for (int s = 0; s < ex->source_count; ++s)
        for (int64_t i = 0; i < ex->regions[s].count; ++i)
            count += ex->regions[s].pixels[i] < upper_end;
    changed_pixel *changed = NULL;
    if (count > 0) {
        changed = sunlit__alloc_array((size_t)count, sizeof *changed, "residual sky");
        if (!changed)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        int64_t n = 0;
        for (int s = 0; s < ex->source_count; ++s)
            for (int64_t i = 0; i < ex->regions[s].count; ++i)
                if (ex->regions[s].pixels[i] < upper_end) {
                    changed[n].index = ex->regions[s].pixels[i];
                    changed[n].fill = ex->regions[s].fill + i * 3;
                    ++n;
                }
        qsort(changed, (size_t)count, sizeof *changed, by_index);
    }
    double sum = 0.0;
    int64_t next = 0;
    for (int row = 0; row < rows; ++row) {
        int64_t base = (int64_t)row * width;
        /* A row no region touches is the map's own: its sum, in the same
         * column order, is in the statistics. Only the rows a source
         * crosses are summed again, with the fills in place. */
        double row_sum = stats->rows[row].sum;
        if (next < count && changed[next].index < base + width) {
            row_sum = 0.0;
            for (int x = 0; x < width; ++x) {
                const float *p = map->rgb + (size_t)(base + x) * 3;
                if (next < count && changed[next].index == base + x)
                    p = changed[next++].fill;
                double y = sunlit__valid_luminance(p);
                if (y > 0.0)
                    row_sum += y;
            }
        }
        sum += row_sum * sunlit__pixel_projected_solid_angle_h(width, map->height, row);
    }
    free(changed);
    *out = sum;
    return SUNLIT_OK;
}

/* The source taken as the sun (is_sun), or NULL. */
static const sunlit_source *sun_of(const sunlit_extraction *ex)
{
    for (int s = 0; s < ex->source_count; ++s)
        if (ex->sources[s].is_sun)
            return &ex->sources[s];
    return NULL;
}

/* The IES clear-sky daylight at the sun's elevation (Gillette 1984; module
 * sky), mean Earth-Sun distance; 0 with the sun at or below the horizon. */
static int clear_sky_at(const sunlit_source *sun, sunlit_daylight *daylight)
{
    sunlit_daylight_init(daylight);
    return sun->elevation_deg > 0.0 &&
           sunlit_daylight_compute(sun->elevation_deg, 0, SUNLIT_SKY_CLEAR, daylight) ==
               SUNLIT_OK;
}

/* The scale the map implies (see sunlit_analysis.implied_nits_per_unit):
 * an unclipped sun above the horizon, whose normal illuminance is taken to
 * be the IES clear-sky E_dn for its elevation (Gillette 1984; module sky). */
static double implied_scale(const sunlit_extraction *ex)
{
    const sunlit_source *sun = sun_of(ex);
    sunlit_daylight daylight;
    if (!sun || sun->clipped)
        return 0.0;
    double e_map = sunlit__luminance_d(sun->irradiance_rgb);
    if (!(e_map > 0.0) || !clear_sky_at(sun, &daylight))
        return 0.0;
    return daylight.e_direct_normal_lx / e_map;
}

/* The sun:sky ratio below which the sun is called underestimated: 90% of the
 * IES clear-sky E_dh / E_kh for the sun's elevation (the compensation's
 * target; Gillette 1984), since a physically right sun low in the sky has a
 * ratio below 1 (0.94 at 10 deg); 1 when there is no sun above the horizon
 * to take it from (lamps). */
static double underestimated_below(const sunlit_extraction *ex)
{
    const sunlit_source *sun = sun_of(ex);
    sunlit_daylight daylight;
    if (!sun || !clear_sky_at(sun, &daylight) || !(daylight.e_sky_horizontal_lx > 0.0))
        return 1.0;
    return 0.9 * daylight.e_direct_horizontal_lx / daylight.e_sky_horizontal_lx;
}

/* A real solar disc is about 4e8 cd/m^2 at 8 deg above the horizon and
 * 1.6e9 at noon (IES Lighting Handbook). A pixel of a 1K map (3.7e-5 sr)
 * may hold only part of the 6.8e-5 sr disc, so the map's peak reads down to
 * about 5e7 for a low sun (measured on CIE skies at 1K): an unclipped sun of at
 * least 3e7 cd/m^2 is a visible sun whatever the darkest pixel, which on an
 * open sky over bright ground keeps the paper's range (section 3) under
 * 1e6 (a CIE clear sky with its IES sun reads 4e5 to 9e5). */
static const double visible_sun_luminance_nits = 3e7;

/* What the file itself says about the map (how it was read, see
 * sunlit_image_get_file_info): a display picture, or a data window that is
 * not the whole panorama. */
static unsigned file_warnings(const sunlit_image *map)
{
    unsigned warnings = 0;
    if (map->file.low_dynamic_range)
        warnings |= SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE;
    if (map->file.partial_data_window)
        warnings |= SUNLIT_WARN_PARTIAL_DATA_WINDOW;
    return warnings;
}

sunlit_status sunlit_analyze(const sunlit_image *map, const sunlit_extraction *extraction,
                             sunlit_analysis *out)
{
    if (!map || !extraction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_analyze: NULL argument");
    sunlit_status checked = SUNLIT__STRUCT_CHECK(sunlit_analysis, out, "sunlit_analyze");
    if (checked != SUNLIT_OK)
        return checked;
    if (map->width != extraction->width || map->height != extraction->height)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_analyze: the map (%d x %d) is not the one detected (%d x %d)",
                            map->width, map->height, extraction->width, extraction->height);
    sunlit_analysis a;
    sunlit_analysis_init(&a);
    a.width = map->width;
    a.height = map->height;
    a.nits_per_unit = map->nits_per_unit;
    a.nits_source = map->nits_source;

    /* The counts and extremes of the whole map (image/stats.c): cached by
     * the loader, or one pass over a map the caller may have changed. */
    sunlit__image_stats local_stats;
    const sunlit__image_stats *stats = NULL;
    sunlit_status status = sunlit__image_stats_get(map, &local_stats, &stats);
    if (status != SUNLIT_OK)
        return sunlit__fail(status, "sunlit_analyze: out of memory for the map's statistics");
    a.nan_pixels = stats->nan_pixels;
    a.inf_pixels = stats->inf_pixels;
    a.negative_pixels = stats->negative_pixels;
    a.clamped_pixels = stats->clamped_pixels;
    double max_y = stats->max_luminance, min_positive = stats->min_positive_luminance;
    double min_valid = stats->min_valid_luminance;
    if (!isfinite(min_valid)) {
        sunlit__image_stats_release(&local_stats);
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_analyze: the map (%d x %d) has no valid pixels (%lld NaN, "
                            "%lld infinite, %lld of negative luminance)",
                            map->width, map->height, (long long)a.nan_pixels,
                            (long long)a.inf_pixels, (long long)a.negative_pixels);
    }
    double k = map->nits_per_unit;
    a.max_luminance = max_y * k;
    a.min_positive_luminance = isfinite(min_positive) ? min_positive * k : 0.0;
    a.dynamic_range = a.min_positive_luminance > 0.0 ? a.max_luminance / a.min_positive_luminance
                                                     : 0.0;
    double floor_min = isfinite(min_valid) ? fmax(min_valid * k, 1.0) : 1.0;
    a.dynamic_range_floored = fmax(a.max_luminance, 1.0) / floor_min;

    a.source_count = extraction->source_count;
    for (int s = 0; s < extraction->source_count; ++s)
        a.sources_illuminance_h += extraction->sources[s].illuminance_h_lx;
    /* The sources were measured with the map's scale at detection time;
     * rescale if the caller changed nits_per_unit since. */
    if (extraction->nits_per_unit > 0.0)
        a.sources_illuminance_h *= k / extraction->nits_per_unit;
    double sky_units = 0.0;
    status = residual_sky(map, extraction, stats, &sky_units);
    sunlit__image_stats_release(&local_stats);
    if (status != SUNLIT_OK)
        return sunlit__fail(status, "sunlit_analyze: out of memory for the residual sky");
    a.sky_illuminance_h = sky_units * k;
    /* A sun over a black sky has no finite ratio (and is not underestimated). */
    a.sun_sky_ratio = a.sky_illuminance_h > 0.0 ? a.sources_illuminance_h / a.sky_illuminance_h
                    : a.sources_illuminance_h > 0.0 ? INFINITY
                                                    : 0.0;

    a.implied_nits_per_unit = implied_scale(extraction);
    /* The paper's floor of 1 cd/m^2 needs absolute units: in assumed units
     * a sun 1e5 times its sky still reads as low range. */
    if (map->nits_source == SUNLIT_NITS_DEFAULT)
        a.verdict = SUNLIT_VERDICT_NEEDS_CALIBRATION;
    else
    {
        const sunlit_source *sun = sun_of(extraction);
        int solar_disc = sun && !sun->clipped &&
                         sun->peak_luminance * k >= visible_sun_luminance_nits;
        a.verdict = a.dynamic_range_floored >= visible_sun_range || solar_disc
                        ? SUNLIT_VERDICT_VISIBLE_SUN
                  : a.dynamic_range_floored >= partly_cloudy_range ? SUNLIT_VERDICT_PARTLY_CLOUDY
                                                                    : SUNLIT_VERDICT_LOW_RANGE;
    }
    if (map->width != 2 * map->height)
        a.warnings |= SUNLIT_WARN_NOT_2_TO_1;
    if (a.negative_pixels)
        a.warnings |= SUNLIT_WARN_NEGATIVE_PIXELS;
    if (a.nan_pixels || a.inf_pixels)
        a.warnings |= SUNLIT_WARN_NONFINITE_PIXELS;
    if (a.clamped_pixels)
        a.warnings |= SUNLIT_WARN_CLAMPED_CHANNELS;
    for (int s = 0; s < extraction->source_count; ++s) {
        if (extraction->sources[s].clipped)
            a.warnings |= SUNLIT_WARN_CLIPPED_SOURCE;
        if (!extraction->sources[s].colour_plausible)
            a.warnings |= SUNLIT_WARN_IMPLAUSIBLE_COLOUR;
    }
    if (extraction->source_count == 0)
        a.warnings |= SUNLIT_WARN_NO_SOURCE;
    if (a.verdict == SUNLIT_VERDICT_LOW_RANGE)
        a.warnings |= SUNLIT_WARN_LOW_DYNAMIC_RANGE;
    if (map->nits_source == SUNLIT_NITS_DEFAULT)
        a.warnings |= SUNLIT_WARN_NITS_ASSUMED;
    if (extraction->source_count > 0 && a.sky_illuminance_h > 0.0 &&
        a.sun_sky_ratio < underestimated_below(extraction))
        a.warnings |= SUNLIT_WARN_SUN_UNDERESTIMATED;
    if (map->nits_source != SUNLIT_NITS_DEFAULT) {
        /* Physical bounds hold only in absolute units. */
        double bound = sunlit__extraterrestrial_max_lx();
        double rescale = extraction->nits_per_unit > 0.0 ? k / extraction->nits_per_unit : 1.0;
        for (int s = 0; s < extraction->source_count; ++s)
            if (extraction->sources[s].illuminance_normal_lx * rescale > bound)
                a.warnings |= SUNLIT_WARN_SUN_ABOVE_EXTRATERRESTRIAL;
        if (a.sky_illuminance_h > bound)
            a.warnings |= SUNLIT_WARN_SKY_ABOVE_EXTRATERRESTRIAL;
    }
    a.warnings |= file_warnings(map);
    return SUNLIT__STRUCT_OUT(sunlit_analysis, out, &a, "sunlit_analyze");
}

const char *sunlit_warning_text(sunlit_warning warning)
{
    switch (warning) {
    case SUNLIT_WARN_NOT_2_TO_1:
        return "the map is not 2:1, so it may not be a full equirectangular panorama";
    case SUNLIT_WARN_NEGATIVE_PIXELS:
        return "pixels of negative luminance (lossy compression or a bad conversion): those "
               "around a source were counted in it as its ringing, the rest left out of the sums";
    case SUNLIT_WARN_NONFINITE_PIXELS:
        return "NaN or infinite pixels were left out of the sums";
    case SUNLIT_WARN_CLIPPED_SOURCE:
        return "a source is clipped (a plateau at the map's maximum): its energy is a lower bound";
    case SUNLIT_WARN_NO_SOURCE:
        return "no bright source was found";
    case SUNLIT_WARN_LOW_DYNAMIC_RANGE:
        return "dynamic range below 1e5: a real sun or sky would give more";
    case SUNLIT_WARN_NITS_ASSUMED:
        return "no absolute scale in the file: 1 cd/m^2 per unit was assumed";
    case SUNLIT_WARN_SUN_UNDERESTIMATED:
        return "the sources give less light than the IES clear sky would at the sun's "
               "elevation (under 90% of its sun:sky ratio; 1 without a sun): the sun is likely "
               "underestimated";
    case SUNLIT_WARN_IMPLAUSIBLE_COLOUR:
        return "a source's colour is not that of daylight or a lamp (a corrupted file?): its "
               "lamp uses its luminance with a D65 white";
    case SUNLIT_WARN_CLAMPED_CHANNELS:
        return "pixels with slightly negative channels (lossy compression) were clamped to 0 "
               "and used";
    case SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE:
        return "an 8-bit or sRGB-encoded file: decoded to linear, but a display picture clips "
               "the sun and sky, so its range and energy are lower bounds";
    case SUNLIT_WARN_SUN_ABOVE_EXTRATERRESTRIAL:
        return "a source is brighter than the sun outside the atmosphere (about 132 klx at "
               "normal incidence): the map's absolute scale (nits_per_unit) is wrong";
    case SUNLIT_WARN_SKY_ABOVE_EXTRATERRESTRIAL:
        return "the sky gives more light on a horizontal plane than the sun outside the "
               "atmosphere could (about 132 klx): the map's absolute scale (nits_per_unit) is "
               "wrong";
    case SUNLIT_WARN_PARTIAL_DATA_WINDOW:
        return "the file's data window is not its display window: the panorama was read in its "
               "display window, black where there was no data, cropped where data overhung";
    }
    return "unknown warning";
}

const char *sunlit_warning_name(sunlit_warning warning)
{
    switch (warning) {
    case SUNLIT_WARN_NOT_2_TO_1: return "not_2_to_1";
    case SUNLIT_WARN_NEGATIVE_PIXELS: return "negative_pixels";
    case SUNLIT_WARN_NONFINITE_PIXELS: return "nonfinite_pixels";
    case SUNLIT_WARN_CLIPPED_SOURCE: return "clipped_source";
    case SUNLIT_WARN_NO_SOURCE: return "no_source";
    case SUNLIT_WARN_LOW_DYNAMIC_RANGE: return "low_dynamic_range";
    case SUNLIT_WARN_NITS_ASSUMED: return "nits_assumed";
    case SUNLIT_WARN_SUN_UNDERESTIMATED: return "sun_underestimated";
    case SUNLIT_WARN_IMPLAUSIBLE_COLOUR: return "implausible_colour";
    case SUNLIT_WARN_CLAMPED_CHANNELS: return "clamped_channels";
    case SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE: return "ldr_file";
    case SUNLIT_WARN_SUN_ABOVE_EXTRATERRESTRIAL: return "sun_above_extraterrestrial";
    case SUNLIT_WARN_SKY_ABOVE_EXTRATERRESTRIAL: return "sky_above_extraterrestrial";
    case SUNLIT_WARN_PARTIAL_DATA_WINDOW: return "partial_data_window";
    }
    return "unknown";
}

const char *sunlit_verdict_name(sunlit_verdict verdict)
{
    switch (verdict) {
    case SUNLIT_VERDICT_LOW_RANGE: return "low_range";
    case SUNLIT_VERDICT_PARTLY_CLOUDY: return "partly_cloudy";
    case SUNLIT_VERDICT_VISIBLE_SUN: return "visible_sun";
    case SUNLIT_VERDICT_NEEDS_CALIBRATION: return "needs_calibration";
    }
    return "unknown";
}

void sunlit_analysis_init(sunlit_analysis *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
