/*
 * sky_fit.c — which of the 15 CIE standard general skies (CIE S 011/E:2003)
 * fits a panorama's open sky best.
 *
 * Each type gives the sky's luminance relative to the zenith, L/L_z, so a
 * map agrees with type t when ln Y = ln k + ln(L/L_z)_t for one zenith value
 * k. Obstacles that pass the sample's tests (smooth, grey-blue walls) are
 * darker than the sky they hide, so ln k is fitted to the upper envelope of
 * ln Y - ln(L/L_z)_t (robust_zenith below), and the RMS of what is left on
 * the kept pixels measures the misfit in ln units (0.1 = about 10 %). The
 * fit is in logarithms because sky luminance spans a factor of 10-50 from
 * the aureole to the darkest part of a clear sky: a linear fit would be the
 * aureole's alone. The paper leaves the choice of the type to the user
 * (section 4); this gives the user a ranking.
 */
#include "correct.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The open-sky band, degrees: above 5 deg the horizon's obstacles and the
 * model's steep gradation are mostly out; above 88 deg the equirect rows
 * crowd into the pole. */
#define SKY_MIN_ELEVATION_DEG 5.0
#define SKY_MAX_ELEVATION_DEG 88.0
/* Margin outside every source's disc, degrees (its fill and rim). */
#define SOURCE_MARGIN_DEG 5.0
/* Plausibility floor: a fraction of the 90th percentile of the band's
 * luminance. A clear sky's darkest point is about 1/6 of its brightest
 * part away from the sun (CIE type 12 at h = 30 deg); trees, walls and
 * roofs are usually 20-100 times darker than the sky behind them. */
#define PLAUSIBLE_FRACTION 0.05
#define PLAUSIBLE_PERCENTILE 0.90
/* The sample's size: enough for a smooth ranking, cheap for 15 types. */
#define SAMPLE_TARGET 20000
#define SAMPLE_MINIMUM 50

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void sunlit__sky_sample_free(sunlit__sky_sample *sample)
{
    if (!sample)
        return;
    free(sample->direction);
    free(sample->luminance);
    free(sample->weight);
    memset(sample, 0, sizeof *sample);
}

sunlit_status sunlit__sky_sample_collect(const sunlit_image *residual,
                                         const sunlit_extraction *extraction,
                                         sunlit__sky_sample *sample)
{
    memset(sample, 0, sizeof *sample);
    int w = sunlit_image_width(residual), h = sunlit_image_height(residual);
    const float *rgb = sunlit_image_pixels(residual);
    /* Rows of the band: elevation of row centre e = 90 - 180 (row + 0.5) / h. */
    int row_first = (int)ceil((90.0 - SKY_MAX_ELEVATION_DEG) * h / 180.0 - 0.5);
    int row_last = (int)floor((90.0 - SKY_MIN_ELEVATION_DEG) * h / 180.0 - 0.5);
    if (row_first < 0)
        row_first = 0;
    if (row_last > h - 1)
        row_last = h - 1;
    if (row_last < row_first)
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "CIE sky fit: the %dx%d map has no row between %g and %g deg "
                            "elevation",
                            w, h, SKY_MIN_ELEVATION_DEG, SKY_MAX_ELEVATION_DEG);
    double band = (double)(row_last - row_first + 1) * w;
    int stride = (int)ceil(sqrt(band / SAMPLE_TARGET));
    if (stride < 1)
        stride = 1;
    size_t capacity = (size_t)((row_last - row_first) / stride + 1) * (size_t)(w / stride + 1);
    sample->direction = sunlit__alloc_array(capacity * 3, sizeof(double), "CIE sky fit sample");
    sample->luminance = sunlit__alloc_array(capacity, sizeof(double), "CIE sky fit sample");
    sample->weight = sunlit__alloc_array(capacity, sizeof(double), "CIE sky fit sample");
    if (!sample->direction || !sample->luminance || !sample->weight) {
        sunlit__sky_sample_free(sample);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    int64_t n = 0;
    for (int row = row_first; row <= row_last; row += stride) {
        double dw = sunlit_equirect_pixel_solid_angle(w, h, row);
        /* Stagger the columns from row to row so the sample does not form
         * vertical stripes. */
        for (int col = (row / stride) % stride; col < w; col += stride) {
            double dir[3];
            sunlit_equirect_direction((col + 0.5) / w, (row + 0.5) / h, dir);
            if (sunlit__correct_near_source(extraction, dir, SOURCE_MARGIN_DEG))
                continue;
            sample->band_weight += dw;
            const float *p = rgb + ((size_t)row * w + col) * 3;
            double y = sunlit_luminance(p);
            if (!isfinite(y) || !(y > 0.0) || !sunlit__sky_colour_ok(p))
                continue;
            /* Facades and foliage: textured where sky is smooth. */
            if (!(sunlit__sky_texture(residual, row, col) <= SUNLIT__SKY_MAX_TEXTURE))
                continue;
            if ((size_t)n >= capacity)
                break;
            memcpy(sample->direction + 3 * n, dir, sizeof dir);
            sample->weight[n] = dw;
            sample->luminance[n++] = y;
        }
    }
    if (n < SAMPLE_MINIMUM) {
        sunlit__sky_sample_free(sample);
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "CIE sky fit: only %lld usable open-sky pixels (need %d) between "
                            "%g and %g deg elevation outside the sources (pixels that are "
                            "textured, like facades and foliage, or not sky-coloured are left "
                            "out)",
                            (long long)n, SAMPLE_MINIMUM, SKY_MIN_ELEVATION_DEG,
                            SKY_MAX_ELEVATION_DEG);
    }

    double *sorted = sunlit__alloc_array((size_t)n, sizeof(double), "CIE sky fit percentile");
    if (!sorted) {
        sunlit__sky_sample_free(sample);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    memcpy(sorted, sample->luminance, (size_t)n * sizeof(double));
    qsort(sorted, (size_t)n, sizeof(double), compare_doubles);
    sample->threshold = PLAUSIBLE_FRACTION * sorted[(size_t)(PLAUSIBLE_PERCENTILE * (n - 1))];
    free(sorted);

    int64_t kept = 0;
    for (int64_t i = 0; i < n; ++i) {
        if (sample->luminance[i] < sample->threshold)
            continue;
        memmove(sample->direction + 3 * kept, sample->direction + 3 * i, 3 * sizeof(double));
        sample->weight[kept] = sample->weight[i];
        sample->luminance[kept++] = sample->luminance[i];
    }
    sample->count = kept;
    if (kept < SAMPLE_MINIMUM) {
        sunlit__sky_sample_free(sample);
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "CIE sky fit: only %lld open-sky pixels above the plausibility "
                            "floor (need %d)",
                            (long long)kept, SAMPLE_MINIMUM);
    }
    return SUNLIT_OK;
}

/* ln(map / (L/L_z)) of every sample pixel for one type, NAN where the
 * model gives no positive luminance. */
static sunlit_status log_ratios(const sunlit__sky_sample *sample, int type,
                                double sun_elevation_deg, double sun_azimuth_deg, double *d)
{
    for (int64_t i = 0; i < sample->count; ++i) {
        double rel;
        sunlit_status status = sunlit_cie_relative_luminance(
            type, sun_elevation_deg, sun_azimuth_deg, sample->direction + 3 * i, &rel);
        if (status != SUNLIT_OK)
            return status;
        d[i] = rel > 0.0 ? log(sample->luminance[i]) - log(rel) : NAN;
    }
    return SUNLIT_OK;
}

/* The robust zenith value of one type (see SKY_FIT_* in correct.h): start
 * ln k at the upper-envelope quantile of the ratios, keep the pixels within
 * the tolerance of it, refit ln k as their mean, until the kept set stops
 * changing. This is the iteratively reweighted solution of the truncated
 * quadratic loss sum min(r^2, tol^2) (Torr and Zisserman's MSAC, CVIU 78,
 * 2000), started from the top so that a darker majority (walls, trees)
 * cannot own it. `sorted` is scratch of sample->count doubles. */
static void robust_zenith(const double *d, int64_t count, double *sorted, double *log_k,
                          double *kept_rms, int64_t *kept, double *score)
{
    int64_t valid = 0;
    for (int64_t i = 0; i < count; ++i)
        if (!isnan(d[i]))
            sorted[valid++] = d[i];
    *kept = 0;
    *kept_rms = INFINITY;
    *score = INFINITY;
    if (valid == 0)
        return;
    qsort(sorted, (size_t)valid, sizeof(double), compare_doubles);
    double centre = sorted[(size_t)(SUNLIT__SKY_FIT_START_QUANTILE * (valid - 1))];
    int64_t previous = -1;
    double previous_sum = NAN;
    for (int pass = 0; pass < SUNLIT__SKY_FIT_MAX_PASSES; ++pass) {
        double sum = 0.0;
        int64_t n = 0;
        for (int64_t i = 0; i < count; ++i)
            if (!isnan(d[i]) && fabs(d[i] - centre) <= SUNLIT__SKY_FIT_LOG_TOLERANCE) {
                sum += d[i];
                ++n;
            }
        if (n == 0)
            break;
        /* The same kept set as the pass before: converged. */
        if (n == previous && sum == previous_sum)
            break;
        previous = n;
        previous_sum = sum;
        centre = sum / n;
    }
    double squares = 0.0, truncated = 0.0;
    int64_t n = 0;
    for (int64_t i = 0; i < count; ++i) {
        if (isnan(d[i]))
            continue;
        double r = d[i] - centre;
        if (fabs(r) <= SUNLIT__SKY_FIT_LOG_TOLERANCE) {
            squares += r * r;
            truncated += r * r;
            ++n;
        } else {
            truncated += SUNLIT__SKY_FIT_LOG_TOLERANCE * SUNLIT__SKY_FIT_LOG_TOLERANCE;
        }
    }
    if (n == 0)
        return;
    *log_k = centre;
    *kept = n;
    *kept_rms = sqrt(squares / n);
    /* Over the WHOLE sample: a type that keeps only a sliver pays the full
     * tolerance for every pixel it drops, so it cannot win on the sliver's
     * small RMS. */
    *score = sqrt(truncated / valid);
}

sunlit_status sunlit__sky_type_fit_sample(const sunlit__sky_sample *sample,
                                          double sun_elevation_deg, double sun_azimuth_deg,
                                          sunlit_sky_type_fit *out)
{
    sunlit_sky_type_fit r;
    memset(&r, 0, sizeof r);
    double *d = sunlit__alloc_array((size_t)sample->count, sizeof(double), "CIE sky fit");
    double *sorted = sunlit__alloc_array((size_t)sample->count, sizeof(double), "CIE sky fit");
    if (!d || !sorted) {
        free(d);
        free(sorted);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    double best = INFINITY;
    for (int type = 1; type <= SUNLIT_CIE_SKY_TYPE_COUNT; ++type) {
        sunlit_status status = log_ratios(sample, type, sun_elevation_deg, sun_azimuth_deg, d);
        if (status != SUNLIT_OK) {
            free(d);
            free(sorted);
            return status;
        }
        double log_k = 0.0, rms, score;
        int64_t kept;
        robust_zenith(d, sample->count, sorted, &log_k, &rms, &kept, &score);
        r.rms_log_error[type - 1] = rms;
        if (kept == 0)
            continue;
        r.zenith_map_value[type - 1] = exp(log_k);
        if (score < best) {
            best = score;
            r.best_type = type;
            r.pixels_used = kept;
        }
    }
    free(d);
    free(sorted);
    if (r.best_type == 0)
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "CIE sky fit: no type gives a positive luminance on the sample");
    *out = r;
    return SUNLIT_OK;
}

double sunlit__sky_sample_rms(const sunlit__sky_sample *sample, int cie_type,
                              double zenith_map_value, double sun_elevation_deg,
                              double sun_azimuth_deg)
{
    double squares = 0.0;
    int64_t n = 0;
    for (int64_t i = 0; i < sample->count; ++i) {
        double rel;
        if (sunlit_cie_relative_luminance(cie_type, sun_elevation_deg, sun_azimuth_deg,
                                          sample->direction + 3 * i, &rel) != SUNLIT_OK ||
            !(rel > 0.0))
            continue;
        double e = log(sample->luminance[i] / (zenith_map_value * rel));
        squares += e * e;
        ++n;
    }
    return n ? sqrt(squares / n) : INFINITY;
}

/* Sample pixel i is open sky: within a factor of 2 of CIE type `cie_type`
 * scaled by zenith value k. */
static int sample_open(const sunlit__sky_sample *sample, int64_t i, int cie_type,
                       double zenith_map_value, double sun_elevation_deg, double sun_azimuth_deg)
{
    double rel;
    if (sunlit_cie_relative_luminance(cie_type, sun_elevation_deg, sun_azimuth_deg,
                                      sample->direction + 3 * i, &rel) != SUNLIT_OK ||
        !(rel > 0.0))
        return 0;
    return fabs(log(sample->luminance[i] / (zenith_map_value * rel))) <=
           SUNLIT__OPEN_SKY_MAX_LOG_ERROR;
}

double sunlit__open_sky_fraction(const sunlit__sky_sample *sample, int cie_type,
                                 double zenith_map_value, double sun_elevation_deg,
                                 double sun_azimuth_deg)
{
    if (!(sample->band_weight > 0.0) || !(zenith_map_value > 0.0))
        return 0.0;
    double open = 0.0;
    for (int64_t i = 0; i < sample->count; ++i)
        if (sample_open(sample, i, cie_type, zenith_map_value, sun_elevation_deg,
                        sun_azimuth_deg))
            open += sample->weight[i];
    return sunlit__clamp(open / sample->band_weight, 0.0, 1.0);
}

/* The open-sky sample of the residual of `extraction` on `map` (the
 * residual is built for the collection and freed). */
static sunlit_status residual_sky_sample(const sunlit_image *map,
                                         const sunlit_extraction *extraction,
                                         sunlit__sky_sample *sample)
{
    sunlit_image *residual = NULL;
    sunlit_status status = sunlit_extraction_residual(extraction, map, &residual);
    if (status != SUNLIT_OK)
        return status;
    status = sunlit__sky_sample_collect(residual, extraction, sample);
    sunlit_image_destroy(residual);
    return status;
}

/* The residual's open-sky sample and the CIE types fitted to it; on
 * failure nothing is left to free. */
static sunlit_status fitted_residual_sample(const sunlit_image *map,
                                            const sunlit_extraction *extraction,
                                            double sun_elevation_deg, double sun_azimuth_deg,
                                            sunlit__sky_sample *sample, sunlit_sky_type_fit *fit)
{
    sunlit_status status = residual_sky_sample(map, extraction, sample);
    if (status != SUNLIT_OK)
        return status;
    sunlit_sky_type_fit_init(fit);
    status = sunlit__sky_type_fit_sample(sample, sun_elevation_deg, sun_azimuth_deg, fit);
    if (status != SUNLIT_OK)
        sunlit__sky_sample_free(sample);
    return status;
}

sunlit_status sunlit__correct_open_sky(const sunlit_image *map,
                                       const sunlit_extraction *extraction,
                                       double sun_elevation_deg, double sun_azimuth_deg,
                                       double *fraction, int *type, double *rms)
{
    sunlit__sky_sample sample;
    sunlit_sky_type_fit fit;
    sunlit_status status = fitted_residual_sample(map, extraction, sun_elevation_deg,
                                                  sun_azimuth_deg, &sample, &fit);
    if (status != SUNLIT_OK)
        return status;
    *fraction = sunlit__open_sky_fraction(&sample, fit.best_type,
                                          fit.zenith_map_value[fit.best_type - 1],
                                          sun_elevation_deg, sun_azimuth_deg);
    if (type)
        *type = fit.best_type;
    if (rms)
        *rms = fit.rms_log_error[fit.best_type - 1];
    sunlit__sky_sample_free(&sample);
    return SUNLIT_OK;
}

static sunlit_status check_sun(const char *function, double elevation, double azimuth)
{
    if (!isfinite(elevation) || elevation < -90.0 || elevation > 90.0 || !isfinite(azimuth))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sun elevation %g must be in -90..90 and azimuth %g finite",
                            function, elevation, azimuth);
    return SUNLIT_OK;
}

sunlit_status sunlit_correct_open_sky_points(const sunlit_image *map,
                                             const sunlit_extraction *extraction,
                                             double sun_elevation_deg, double sun_azimuth_deg,
                                             double *points, int64_t capacity, int64_t *count,
                                             int *best_type)
{
    const char *f = "sunlit_correct_open_sky_points";
    if (!map || !extraction || !count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL map, extraction or count",
                            f);
    if (points && capacity < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: capacity %lld is negative", f,
                            (long long)capacity);
    sunlit_status status = check_sun(f, sun_elevation_deg, sun_azimuth_deg);
    if (status != SUNLIT_OK)
        return status;
    sunlit__sky_sample sample;
    sunlit_sky_type_fit fit;
    status = fitted_residual_sample(map, extraction, sun_elevation_deg, sun_azimuth_deg, &sample,
                                    &fit);
    if (status != SUNLIT_OK)
        return status;
    int64_t written = points ? (sample.count < capacity ? sample.count : capacity) : sample.count;
    double k = fit.zenith_map_value[fit.best_type - 1];
    for (int64_t i = 0; points && i < written; ++i) {
        double u, v;
        sunlit_equirect_uv(sample.direction + 3 * i, &u, &v);
        points[3 * i] = u;
        points[3 * i + 1] = v;
        /* The open-sky fraction's own test. */
        points[3 * i + 2] =
            sample_open(&sample, i, fit.best_type, k, sun_elevation_deg, sun_azimuth_deg);
    }
    sunlit__sky_sample_free(&sample);
    *count = written;
    if (best_type)
        *best_type = fit.best_type;
    return SUNLIT_OK;
}

sunlit_status sunlit_correct_fit_sky_type(const sunlit_image *map,
                                          const sunlit_extraction *extraction,
                                          double sun_elevation_deg, double sun_azimuth_deg,
                                          sunlit_sky_type_fit *out)
{
    if (!map || !extraction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_fit_sky_type: NULL map or extraction");
    sunlit_status status =
        SUNLIT__STRUCT_CHECK(sunlit_sky_type_fit, out, "sunlit_correct_fit_sky_type");
    if (status == SUNLIT_OK)
        status = check_sun("sunlit_correct_fit_sky_type", sun_elevation_deg, sun_azimuth_deg);
    if (status != SUNLIT_OK)
        return status;
    sunlit__sky_sample sample;
    sunlit_sky_type_fit r;
    status = fitted_residual_sample(map, extraction, sun_elevation_deg, sun_azimuth_deg, &sample,
                                    &r);
    if (status != SUNLIT_OK)
        return status;
    sunlit__sky_sample_free(&sample);
    return SUNLIT__STRUCT_OUT(sunlit_sky_type_fit, out, &r, "sunlit_correct_fit_sky_type");
}

sunlit_status sunlit_correct_suggest_sky_pixels(const sunlit_image *map,
                                                const sunlit_extraction *extraction,
                                                int cie_type, double sun_elevation_deg,
                                                double sun_azimuth_deg,
                                                sunlit_sky_pixel *pixels, int capacity,
                                                int *count)
{
    if (!map || !extraction || !count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_suggest_sky_pixels: NULL map, extraction or count");
    if (cie_type < 1 || cie_type > SUNLIT_CIE_SKY_TYPE_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_suggest_sky_pixels: CIE type %d is outside 1..15",
                            cie_type);
    if (pixels && capacity < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_suggest_sky_pixels: capacity %d is negative",
                            capacity);
    sunlit_status status =
        check_sun("sunlit_correct_suggest_sky_pixels", sun_elevation_deg, sun_azimuth_deg);
    if (status != SUNLIT_OK)
        return status;
    sunlit_image *residual = NULL;
    status = sunlit_extraction_residual(extraction, map, &residual);
    if (status != SUNLIT_OK)
        return status;
    sunlit__sky_sample sample;
    sunlit_sky_type_fit fit;
    status = sunlit__sky_sample_collect(residual, extraction, &sample);
    if (status == SUNLIT_OK) {
        status = sunlit__sky_type_fit_sample(&sample, sun_elevation_deg, sun_azimuth_deg, &fit);
        sunlit__sky_sample_free(&sample);
    }
    /* Into the library's own array (at most SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS
     * are ever given), then copied at the caller's stride (core.h). */
    sunlit_sky_pixel local[SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS];
    for (int i = 0; i < SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS; ++i)
        sunlit_sky_pixel_init(&local[i]);
    int room = capacity < SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS ? capacity
                                                           : SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS;
    int found = 0;
    if (status == SUNLIT_OK)
        status = sunlit__suggest_on_residual(
            residual, extraction, cie_type, fit.zenith_map_value[cie_type - 1],
            sun_elevation_deg, sun_azimuth_deg, local, pixels ? room : 0, &found, 0, NULL);
    sunlit_image_destroy(residual);
    if (status != SUNLIT_OK)
        return status;
    int written = pixels ? (found < room ? found : room) : found;
    if (pixels) {
        status = SUNLIT__STRUCT_OUT_ARRAY(sunlit_sky_pixel, pixels, local, written,
                                          "sunlit_correct_suggest_sky_pixels");
        if (status != SUNLIT_OK)
            return status;
    }
    *count = written;
    return SUNLIT_OK;
}

void sunlit_sky_type_fit_init(sunlit_sky_type_fit *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
