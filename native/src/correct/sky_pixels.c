/*
 * sky_pixels.c — the calibration pixel of the paper's reconstruction: the
 * mean of a small neighbourhood (one pixel alone carries a lossy codec's
 * noise), and suggestions of where to put it (the paper leaves the choice
 * to the user).
 */
#include "correct.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Suggestion rules, degrees: far enough from the sun that the aureole's
 * steep gradient and the detection's fill are out, high enough that the
 * horizon's obstacles are, and spread over the sky so the user can check
 * one against another. */
#define SUGGEST_MIN_SUN_DISTANCE_DEG 30.0
#define SUGGEST_MIN_ELEVATION_DEG 10.0
#define SUGGEST_MAX_ELEVATION_DEG 85.0
#define SUGGEST_SEPARATION_DEG 20.0
#define SUGGEST_GRID_STEP_DEG 4.0
#define SUGGEST_RADIUS_DEG 1.0
#define SUGGEST_SOURCE_MARGIN_DEG 5.0
/* Share of a patch's pixels that must be valid and sky-coloured. */
#define SUGGEST_MIN_VALID 0.9
/* Preference for high sky, added to the score as WEIGHT (1 - sin e): at
 * equal agreement a patch at 60 deg beats one at 15 deg by 0.1, the
 * agreement of a 10 % better fit. Low sky is where walls, trees and haze
 * are, and where the model's gradation is steepest. */
#define SUGGEST_HIGH_SKY_WEIGHT 0.15

int sunlit__sky_neighbourhood(const sunlit_image *residual, const double dir[3],
                              double radius_deg, int cie_type, double sun_elevation_deg,
                              double sun_azimuth_deg, double *map_mean, double *relative_mean,
                              double *log_spread, double *valid_fraction)
{
    int w = sunlit_image_width(residual), h = sunlit_image_height(residual);
    const float *rgb = sunlit_image_pixels(residual);
    double u, v, elevation, azimuth;
    sunlit_equirect_uv(dir, &u, &v);
    sunlit_direction_to_elevation_azimuth(dir, &elevation, &azimuth);
    int centre_row = (int)sunlit__clamp(floor(v * h), 0, h - 1);
    int centre_col = (int)floor(u * w) % w;
    if (centre_col < 0)
        centre_col += w;

    /* The rows the cap touches, and per row the columns: the cap's half
     * width in azimuth is radius / cos(elevation), capped at the full
     * circle near the poles. */
    double rows_per_deg = h / 180.0, cols_per_deg = w / 360.0;
    int row_lo = (int)floor(centre_row - radius_deg * rows_per_deg - 1);
    int row_hi = (int)ceil(centre_row + radius_deg * rows_per_deg + 1);
    if (row_lo < 0)
        row_lo = 0;
    if (row_hi > h - 1)
        row_hi = h - 1;

    double sum_w = 0.0, sum_y = 0.0, sum_rel = 0.0, sum_log = 0.0, sum_log2 = 0.0;
    int64_t seen = 0, kept = 0;
    double cos_radius = cos(radius_deg * SUNLIT__DEG);
    for (int row = row_lo; row <= row_hi; ++row) {
        double row_elevation = 90.0 - 180.0 * (row + 0.5) / h;
        double c = cos(row_elevation * SUNLIT__DEG);
        int half = c > 1e-6 ? (int)ceil(radius_deg / c * cols_per_deg) + 1 : w / 2;
        if (half > w / 2)
            half = w / 2;
        double dw = sunlit_equirect_pixel_solid_angle(w, h, row);
        for (int k = -half; k <= half; ++k) {
            int col = ((centre_col + k) % w + w) % w;
            if (2 * half >= w && k == half && (w % 2 == 0))
                continue; /* the full circle: do not visit one column twice */
            double pd[3];
            sunlit_equirect_direction((col + 0.5) / w, (row + 0.5) / h, pd);
            int centre = row == centre_row && col == centre_col;
            double dot = pd[0] * dir[0] + pd[1] * dir[1] + pd[2] * dir[2];
            if (!centre && dot < cos_radius)
                continue;
            ++seen;
            const float *p = rgb + ((size_t)row * w + col) * 3;
            double y = sunlit_luminance(p);
            if (!isfinite(y) || !(y > 0.0) || !sunlit__sky_colour_ok(p) || pd[2] <= 0.0)
                continue;
            double rel;
            if (sunlit_cie_relative_luminance(cie_type, sun_elevation_deg, sun_azimuth_deg, pd,
                                              &rel) != SUNLIT_OK ||
                !(rel > 0.0))
                continue;
            ++kept;
            sum_w += dw;
            sum_y += dw * y;
            sum_rel += dw * rel;
            /* The spread about the model, not about a constant: near the sun
             * the indicatrix itself varies across the patch. */
            double l = log(y / rel);
            sum_log += l;
            sum_log2 += l * l;
        }
    }
    if (kept == 0 || !(sum_w > 0.0))
        return -1;
    *map_mean = sum_y / sum_w;
    *relative_mean = sum_rel / sum_w;
    double mean_log = sum_log / kept;
    double var = sum_log2 / kept - mean_log * mean_log;
    *log_spread = var > 0.0 ? sqrt(var) : 0.0;
    *valid_fraction = seen ? (double)kept / seen : 0.0;
    return 0;
}

int sunlit__sky_patch_qualifies(double map_mean, double relative_mean, double log_spread,
                                double valid_fraction, double zenith_map_value)
{
    if (!(valid_fraction >= SUGGEST_MIN_VALID) || !(log_spread <= SUNLIT__SKY_MAX_TEXTURE))
        return 0;
    double error = fabs(log(map_mean / (zenith_map_value * relative_mean)));
    return error <= SUNLIT__SKY_PIXEL_MAX_LOG_ERROR;
}

typedef struct candidate {
    double dir[3];
    double elevation, azimuth, sun_distance, score;
    int qualifies;
} candidate;

/* Qualifying patches first, then by score. */
static int compare_score(const void *a, const void *b)
{
    const candidate *p = a, *q = b;
    if (p->qualifies != q->qualifies)
        return q->qualifies - p->qualifies;
    return (p->score > q->score) - (p->score < q->score);
}

sunlit_status sunlit__suggest_on_residual(const sunlit_image *residual,
                                          const sunlit_extraction *extraction, int cie_type,
                                          double zenith_map_value, double sun_elevation_deg,
                                          double sun_azimuth_deg, sunlit_sky_pixel *pixels,
                                          int capacity, int *found, int fallback,
                                          int *fell_back)
{
    if (fell_back)
        *fell_back = 0;
    double sun[3];
    sunlit_elevation_azimuth_to_direction(sun_elevation_deg, sun_azimuth_deg, sun);
    int rings = (int)((SUGGEST_MAX_ELEVATION_DEG - SUGGEST_MIN_ELEVATION_DEG) /
                      SUGGEST_GRID_STEP_DEG) + 1;
    int per_ring = (int)(360.0 / SUGGEST_GRID_STEP_DEG);
    candidate *list =
        sunlit__alloc_array((size_t)rings * per_ring, sizeof *list, "sky pixel candidates");
    if (!list)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    int n = 0;
    for (int i = 0; i < rings; ++i) {
        double e = SUGGEST_MIN_ELEVATION_DEG + i * SUGGEST_GRID_STEP_DEG;
        /* Fewer azimuths towards the zenith keep the grid roughly even. */
        int count = (int)ceil(per_ring * cos(e * SUNLIT__DEG));
        if (count < 1)
            count = 1;
        for (int j = 0; j < count; ++j) {
            candidate c;
            c.elevation = e;
            c.azimuth = 360.0 * j / count;
            sunlit_elevation_azimuth_to_direction(e, c.azimuth, c.dir);
            c.sun_distance = sunlit__correct_angle_deg(c.dir, sun);
            if (c.sun_distance < SUGGEST_MIN_SUN_DISTANCE_DEG ||
                sunlit__correct_near_source(extraction, c.dir, SUGGEST_SOURCE_MARGIN_DEG))
                continue;
            double map_mean, rel_mean, spread, valid;
            if (sunlit__sky_neighbourhood(residual, c.dir, SUGGEST_RADIUS_DEG, cie_type,
                                          sun_elevation_deg, sun_azimuth_deg, &map_mean,
                                          &rel_mean, &spread, &valid) ||
                !(valid > 0.0))
                continue;
            /* |ln(map / model)|, the spread of ln(map / model) within the
             * patch (texture, or a gradient unlike the model's gradation and
             * indicatrix), a preference for high sky, and the share of its
             * pixels that are not valid sky (only a fallback patch has
             * many). */
            c.score = fabs(log(map_mean / (zenith_map_value * rel_mean))) + spread +
                      SUGGEST_HIGH_SKY_WEIGHT * (1.0 - sin(e * SUNLIT__DEG)) + (1.0 - valid);
            if (!isfinite(c.score))
                continue;
            c.qualifies = sunlit__sky_patch_qualifies(map_mean, rel_mean, spread, valid,
                                                      zenith_map_value);
            if (!c.qualifies && !fallback)
                continue;
            list[n++] = c;
        }
    }
    qsort(list, (size_t)n, sizeof *list, compare_score);
    int chosen = 0;
    candidate picked[SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS];
    /* Without a qualifying patch, only the single best one is given. */
    int unqualified = n > 0 && !list[0].qualifies;
    int limit = unqualified ? 1 : SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS;
    for (int i = 0; i < n && chosen < limit; ++i) {
        if (!unqualified && !list[i].qualifies)
            break;
        int far = 1;
        for (int k = 0; k < chosen && far; ++k)
            if (sunlit__correct_angle_deg(list[i].dir, picked[k].dir) < SUGGEST_SEPARATION_DEG)
                far = 0;
        if (far)
            picked[chosen++] = list[i];
    }
    free(list);
    if (chosen == 0)
        return sunlit__fail(SUNLIT_ERROR_NO_SOLUTION,
                            "sky pixel suggestion: no patch %g deg or more above the horizon "
                            "and %g deg or more from the sun is open sky (smooth, sky-coloured "
                            "and within a factor of 1.5 of the fitted CIE sky)",
                            SUGGEST_MIN_ELEVATION_DEG, SUGGEST_MIN_SUN_DISTANCE_DEG);
    if (unqualified && fell_back)
        *fell_back = 1;
    for (int i = 0; i < chosen && i < capacity; ++i) {
        sunlit_sky_pixel *p = &pixels[i];
        sunlit_equirect_uv(picked[i].dir, &p->u, &p->v);
        p->elevation_deg = picked[i].elevation;
        p->azimuth_deg = picked[i].azimuth;
        p->sun_distance_deg = picked[i].sun_distance;
        p->score = picked[i].score;
    }
    *found = chosen;
    return SUNLIT_OK;
}

void sunlit_sky_pixel_init(sunlit_sky_pixel *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
