/*
 * measure.c — the figures a panorama's classification rests on
 * (sunlit_scene_class; docs/correction.md, "What kind of panorama"). Each
 * is a physical quantity a person would check by eye and a physicist would
 * measure:
 *   - the sun candidate: the width of its core, its contrast with the sky
 *     around it, its colour against the sun's at its elevation;
 *   - how the sources relate to each other (one sun outshines every other
 *     source of a daylight map) and to the sky (no real sun exceeds the
 *     clear sky's sun:sky ratio for its elevation by much);
 *   - the sky: its open share and best CIE S 011 type (module correct), its
 *     colour against the CIE daylight locus, its level where the map is
 *     calibrated, and how the upper hemisphere compares with the lower.
 */
#include "classify.h"

#include "../correct/correct.h"
#include "../detect/detect.h"
#include "../sky/sky.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The ring around the sun candidate its contrast is measured against,
 * degrees from its centre: past the lens's blur of the disc (about 1 deg on
 * the bundled maps) and the detection's region (radius up to R = 6 deg),
 * yet inside the aureole a real sun lights. */
#define CONTRAST_RING_INNER_DEG 5.0
#define CONTRAST_RING_OUTER_DEG 10.0
/* The hemispheres compared leave out the 5 deg either side of the horizon,
 * where sky, ground and the camera's horizon blur mix. */
#define HORIZON_BAND_DEG 5.0
/* Every source this close to the horizon, degrees, is "at the horizon":
 * street lamps and a town's lights seen from a distance. */
#define NEAR_HORIZON_DEG 15.0
/* At most this many pixels go into the sky's median and concentration (an
 * even subsample of larger maps: the median of 250 000 samples is within
 * 0.3% of the whole). */
#define HEMISPHERE_SAMPLES 250000
/* The share of the upper hemisphere's solid angle whose light the
 * concentration measures: the brightest 5%. */
#define CONCENTRATION_SOLID_ANGLE_SHARE 0.05

static int by_value(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* A pixel of the upper hemisphere: its luminance and solid angle. */
typedef struct weighted_value {
    float value, weight;
} weighted_value;

static int by_weighted_value(const void *a, const void *b)
{
    float x = ((const weighted_value *)a)->value, y = ((const weighted_value *)b)->value;
    return (x > y) - (x < y);
}

/* The solid-angle-weighted median of the samples and the share of their
 * light (value times weight) held by the brightest `share` of their solid
 * angle; the samples end sorted. */
static void weighted_median_and_concentration(weighted_value *samples, size_t count,
                                              double share, double *median,
                                              double *concentration)
{
    *median = 0.0;
    *concentration = 0.0;
    if (count == 0)
        return;
    qsort(samples, count, sizeof *samples, by_weighted_value);
    double total_weight = 0.0, total_light = 0.0;
    for (size_t i = 0; i < count; ++i) {
        total_weight += samples[i].weight;
        total_light += (double)samples[i].value * samples[i].weight;
    }
    double below = 0.0;
    for (size_t i = 0; i < count; ++i) {
        below += samples[i].weight;
        if (below >= 0.5 * total_weight) {
            *median = samples[i].value;
            break;
        }
    }
    double above = 0.0, light = 0.0;
    for (size_t i = count; i-- > 0 && above < share * total_weight;) {
        above += samples[i].weight;
        light += (double)samples[i].value * samples[i].weight;
    }
    *concentration = total_light > 0.0 ? light / total_light : 0.0;
}

static double median_of(float *values, size_t count)
{
    if (count == 0)
        return 0.0;
    qsort(values, count, sizeof *values, by_value);
    return count % 2 ? values[count / 2]
                     : 0.5 * ((double)values[count / 2 - 1] + values[count / 2]);
}

/* The CIE daylight locus (CIE 15:2004, eq. 3.3 and 3.4): the chromaticity
 * (x, y) of daylight of correlated colour temperature t, 4000-25000 K. */
static void daylight_locus_xy(double t, double *x, double *y)
{
    double t2 = t * t, t3 = t2 * t;
    *x = t <= 7000.0 ? -4.6070e9 / t3 + 2.9678e6 / t2 + 0.09911e3 / t + 0.244063
                     : -2.0064e9 / t3 + 1.9018e6 / t2 + 0.24748e3 / t + 0.237040;
    *y = -3.000 * *x * *x + 2.870 * *x - 0.275;
}

/* Distance in CIE 1960 (u, v) from the daylight locus, searched in steps of
 * 1 mired from 25000 to 4000 K (the locus moves by under 0.001 a step). */
static double daylight_locus_distance(const double rgb[3])
{
    double u, v;
    sunlit__rec709_to_uv(rgb, &u, &v);
    double best = INFINITY;
    for (double mired = 40.0; mired <= 250.0; mired += 1.0) {
        double x, y;
        daylight_locus_xy(1e6 / mired, &x, &y);
        double d = -2.0 * x + 12.0 * y + 3.0; /* CIE 1960 from (x, y) */
        double lu = 4.0 * x / d, lv = 6.0 * y / d;
        double dist = hypot(u - lu, v - lv);
        if (dist < best)
            best = dist;
    }
    return best;
}

/* The candidate for the sun: the source detection marked, else the
 * brightest above the horizon; -1 when there is none. */
static int sun_candidate(const sunlit_extraction *ex)
{
    for (int s = 0; s < ex->source_count; ++s)
        if (ex->sources[s].is_sun)
            return s;
    for (int s = 0; s < ex->source_count; ++s)
        if (ex->sources[s].elevation_deg > 0.0)
            return s;
    return -1;
}

/* The radius of the disc holding the candidate's pixels whose excess over
 * the fill is at least half the peak excess (its full width at half
 * maximum), degrees. detect.c measures the same core for lamps, and
 * replaces it by the true solar radius once a source is taken as the sun;
 * the classification needs the measured one. */
static double core_radius_deg(const sunlit_image *map, const sunlit__region *region)
{
    int width = map->width;
    double peak = 0.0;
    for (int64_t i = 0; i < region->count; ++i) {
        double y = sunlit__valid_luminance(map->rgb + (size_t)region->pixels[i] * 3);
        double excess = y - sunlit__luminance_f(region->fill + i * 3);
        if (excess > peak)
            peak = excess;
    }
    double solid_angle = 0.0;
    for (int64_t i = 0; i < region->count; ++i) {
        double y = sunlit__valid_luminance(map->rgb + (size_t)region->pixels[i] * 3);
        double excess = y - sunlit__luminance_f(region->fill + i * 3);
        if (peak > 0.0 && excess >= 0.5 * peak)
            solid_angle += sunlit_equirect_pixel_solid_angle(
                width, map->height, (int)(region->pixels[i] / width));
    }
    /* The cap of that solid angle: omega = 2 pi (1 - cos r). */
    double c = 1.0 - solid_angle / (2.0 * SUNLIT__PI);
    return acos(c < -1.0 ? -1.0 : c) / SUNLIT__DEG;
}

/* The candidate's peak over the median luminance of the map 5-10 deg from
 * its centre, outside every source (`in_source`); 0 when the ring holds no
 * valid pixel, +inf over a black ring. */
static sunlit_status ring_contrast(const sunlit_image *map, const uint8_t *in_source,
                                   const sunlit_source *sun, double *contrast)
{
    int width = map->width, height = map->height;
    double centre = (90.0 - sun->elevation_deg) * SUNLIT__DEG; /* polar angle */
    double outer = CONTRAST_RING_OUTER_DEG * SUNLIT__DEG;
    double cos_inner = cos(CONTRAST_RING_INNER_DEG * SUNLIT__DEG), cos_outer = cos(outer);
    int first = (int)floor((centre - outer) / SUNLIT__PI * height) - 1;
    int last = (int)ceil((centre + outer) / SUNLIT__PI * height) + 1;
    first = first < 0 ? 0 : first;
    last = last >= height ? height - 1 : last;
    size_t capacity = (size_t)(last - first + 1) * (size_t)width;
    float *values = sunlit__alloc_array(capacity, sizeof *values, "the sun's surround");
    if (!values)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    size_t count = 0;
    for (int row = first; row <= last; ++row)
        for (int column = 0; column < width; ++column) {
            size_t index = (size_t)row * width + column;
            if (in_source[index])
                continue;
            double dir[3];
            sunlit_equirect_direction((column + 0.5) / width, (row + 0.5) / height, dir);
            double c = dir[0] * sun->direction[0] + dir[1] * sun->direction[1] +
                       dir[2] * sun->direction[2];
            if (c > cos_inner || c < cos_outer)
                continue;
            double y = sunlit__valid_luminance(map->rgb + index * 3);
            if (y >= 0.0)
                values[count++] = (float)y;
        }
    double median = median_of(values, count);
    free(values);
    *contrast = count == 0 ? 0.0 : median > 0.0 ? sun->peak_luminance / median : INFINITY;
    return SUNLIT_OK;
}

/* One pass over the map outside the sources: the luminance-weighted colour
 * and the mean luminance of the upper hemisphere, the mean of the lower,
 * and a subsample of the upper one's luminances for its median and the
 * concentration of its light. */
static sunlit_status hemispheres(const sunlit_image *map, const uint8_t *in_source,
                                 sunlit__scene_figures *f)
{
    int width = map->width, height = map->height;
    size_t upper_pixels = (size_t)width * (size_t)sunlit__upper_rows(height);
    size_t stride = upper_pixels / HEMISPHERE_SAMPLES + 1;
    weighted_value *samples = sunlit__alloc_array(upper_pixels / stride + 1, sizeof *samples,
                                                  "the sky's median");
    if (!samples)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    size_t count = 0, seen = 0;
    double colour[3] = {0.0, 0.0, 0.0}, upper_sum = 0.0, upper_weight = 0.0;
    double lower_sum = 0.0, lower_weight = 0.0;
    double band = HORIZON_BAND_DEG * SUNLIT__DEG;
    for (int row = 0; row < height; ++row) {
        double elevation = sunlit__row_centre_elevation(height, row);
        int upper = elevation > band, lower = elevation < -band;
        if (!upper && !lower)
            continue;
        double weight = sunlit_equirect_pixel_solid_angle(width, height, row);
        for (int column = 0; column < width; ++column) {
            size_t index = (size_t)row * width + column;
            if (in_source[index])
                continue;
            float rgb[3];
            double y = sunlit__valid_rgb(map->rgb + index * 3, rgb);
            if (y < 0.0)
                continue;
            if (lower) {
                lower_sum += y * weight;
                lower_weight += weight;
                continue;
            }
            upper_sum += y * weight;
            upper_weight += weight;
            for (int k = 0; k < 3; ++k)
                colour[k] += rgb[k] * weight;
            if (seen++ % stride == 0) {
                samples[count].value = (float)y;
                samples[count++].weight = (float)weight;
            }
        }
    }
    double median = 0.0;
    weighted_median_and_concentration(samples, count, CONCENTRATION_SOLID_ANGLE_SHARE, &median,
                                      &f->c.light_concentration);
    free(samples);
    f->c.sky_luminance_nits = median * map->nits_per_unit;
    double upper_mean = upper_weight > 0.0 ? upper_sum / upper_weight : 0.0;
    f->c.median_over_mean = upper_mean > 0.0 ? median / upper_mean : 0.0;
    double lower_mean = lower_weight > 0.0 ? lower_sum / lower_weight : 0.0;
    f->c.upper_lower_ratio = lower_mean > 0.0 ? upper_mean / lower_mean
                             : upper_mean > 0.0 ? 1e30 : 1.0;
    double cct = 0.0;
    if (sunlit__planckian_cct(colour, &cct, NULL)) {
        f->c.sky_cct_k = cct;
        f->c.sky_daylight_distance = daylight_locus_distance(colour);
    } else {
        f->c.sky_daylight_distance = 1.0; /* a black sky has no daylight colour */
    }
    return SUNLIT_OK;
}

sunlit_status sunlit__scene_measure(const sunlit_image *map, const sunlit_extraction *ex,
                                    sunlit__scene_figures *out)
{
    if (map->width != ex->width || map->height != ex->height)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_classify_scene: the map (%d x %d) is not the one detected "
                            "(%d x %d)",
                            map->width, map->height, ex->width, ex->height);
    sunlit__scene_figures f;
    memset(&f, 0, sizeof f);
    sunlit_scene_class_init(&f.c);
    f.c.sun_index = -1;
    f.c.open_sky_fraction = -1.0;
    f.source_count = ex->source_count;

    sunlit_analysis analysis;
    sunlit_analysis_init(&analysis);
    sunlit_status status = sunlit_analyze(map, ex, &analysis);
    if (status != SUNLIT_OK)
        return status;
    f.sun_sky_ratio = analysis.sun_sky_ratio;
    double above = analysis.sources_illuminance_h + analysis.sky_illuminance_h;
    f.c.sources_share = above > 0.0 ? analysis.sources_illuminance_h / above : 0.0;
    f.c.calibrated = map->nits_source != SUNLIT_NITS_DEFAULT;

    size_t pixels = (size_t)map->width * (size_t)map->height;
    uint8_t *in_source = calloc(pixels, 1);
    if (!in_source)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "sunlit_classify_scene: out of memory for the source mask (%zu bytes)",
                            pixels);
    for (int s = 0; s < ex->source_count; ++s)
        for (int64_t i = 0; i < ex->regions[s].count; ++i)
            in_source[ex->regions[s].pixels[i]] = 1;

    int near_horizon = ex->source_count > 0;
    for (int s = 0; s < ex->source_count; ++s)
        near_horizon = near_horizon && fabs(ex->sources[s].elevation_deg) < NEAR_HORIZON_DEG;
    f.c.sources_near_horizon = near_horizon;
    if (ex->source_count >= 2 && ex->sources[0].illuminance_normal_lx > 0.0)
        f.c.second_source_share =
            ex->sources[1].illuminance_normal_lx / ex->sources[0].illuminance_normal_lx;

    int candidate = sun_candidate(ex);
    double sun_elevation = 90.0, sun_azimuth = 0.0; /* the fit's sun without a candidate */
    if (candidate >= 0) {
        const sunlit_source *sun = &ex->sources[candidate];
        f.c.sun_index = candidate;
        f.c.sun_elevation_deg = sun->elevation_deg;
        f.c.sun_clipped = sun->clipped;
        f.c.sun_core_radius_deg = core_radius_deg(map, &ex->regions[candidate]);
        status = ring_contrast(map, in_source, sun, &f.c.sun_contrast);
        if (status != SUNLIT_OK)
            goto done;
        /* JSON and the add-on's read-outs want a number: a black ring is
         * as clear a contrast as any. */
        if (!isfinite(f.c.sun_contrast))
            f.c.sun_contrast = 1e30;
        double cct = 0.0, duv = 0.0;
        if (sunlit__planckian_cct(sun->irradiance_rgb, &cct, &duv)) {
            f.c.sun_cct_k = cct;
            f.c.sun_duv = duv;
        }
        f.c.sun_expected_cct_k = sunlit__direct_sun_cct_k(sun->elevation_deg);
        sunlit_daylight daylight;
        sunlit_daylight_init(&daylight);
        if (sun->elevation_deg > 0.0 &&
            sunlit_daylight_compute(sun->elevation_deg, 0, SUNLIT_SKY_CLEAR, &daylight) ==
                SUNLIT_OK)
            f.clear_sky_ratio = daylight.ratio;
        sun_elevation = sun->elevation_deg;
        sun_azimuth = sun->azimuth_deg;
    }

    status = hemispheres(map, in_source, &f);
    if (status != SUNLIT_OK) {
        status = sunlit__fail(status, "sunlit_classify_scene: out of memory for the sky");
        goto done;
    }
    /* The open sky and the best CIE type, with the sun where the candidate
     * is (at the zenith without one: the overcast types, the ones a sunless
     * sky is fitted by, hardly depend on the sun's place). A sky with too
     * few open pixels to fit keeps -1 and type 0. */
    status = sunlit__correct_open_sky(map, ex, sun_elevation, sun_azimuth, &f.c.open_sky_fraction,
                                      &f.c.sky_cie_type, &f.c.sky_cie_rms_log_error);
    if (status == SUNLIT_ERROR_NO_SOLUTION)
        status = SUNLIT_OK;
    if (f.c.sky_cie_type == 0)
        f.c.open_sky_fraction = -1.0;

done:
    free(in_source);
    if (status == SUNLIT_OK)
        *out = f;
    return status;
}
