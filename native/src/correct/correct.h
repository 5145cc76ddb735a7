/*
 * correct.h — internal helpers of the sun correction module (paper section
 * 4): rotations of the panorama, angles between directions, the open-sky
 * sample shared by the CIE type fit and the sky pixel suggestions, and the
 * neighbourhood mean of a calibration pixel. Nothing here is exported.
 */
#ifndef SUNLIT__CORRECT_H
#define SUNLIT__CORRECT_H

#include "../core/core.h"
#include "../solar/solar.h"

#include <stdint.h>

/* Angle between two non-zero vectors, degrees, by atan2(|a x b|, a . b):
 * accurate for tiny and for near-opposite angles, where acos of the dot
 * product loses half the digits. */
double sunlit__correct_angle_deg(const double a[3], const double b[3]);

/* out = Rz(angle_deg) in: a right-handed rotation about +Z. A panorama
 * shown with HDRI azimuth theta puts its image direction d at world
 * direction Rz(-theta) d (the convention of sunlit.h). in and out may
 * alias. */
void sunlit__correct_rotate_z(const double in[3], double angle_deg, double out[3]);

/* An angle wrapped to (-180, 180] degrees. */
double sunlit__correct_wrap_deg(double angle_deg);

/* The luminance of a source's irradiance (map units * sr) and the factor
 * that turns the source's stored lux figures (made with the map's
 * nits_per_unit at detection time) into lux at nits_per_unit `nits`. */
double sunlit__correct_source_luminance(const sunlit_source *source);

/* The source a correction takes as the sun: `requested` when >= 0, else
 * the one detection marked is_sun, else the brightest (0). Checks the
 * range: SUNLIT_ERROR_INVALID_ARGUMENT naming `function`, or
 * SUNLIT_ERROR_NO_SOLUTION with no source at all. */
sunlit_status sunlit__correct_sun_index(const sunlit_extraction *extraction, int requested,
                                        const char *function, int *index);
double sunlit__correct_source_rescale(const sunlit_source *source, double nits);

/* True when direction `dir` (unit) lies within margin_deg outside the disc
 * of any source of the extraction. */
int sunlit__correct_near_source(const sunlit_extraction *extraction, const double dir[3],
                                double margin_deg);

/* Classify the map into *scene (sunlit_classify_scene) and say whether the
 * corrections' premise holds: daylight with a sun, or twilight with its
 * solar disc (`sun`) above the horizon (premise.c). 0 with *status set
 * when the classification fails. */
int sunlit__correct_premise_holds(const sunlit_image *map, const sunlit_extraction *extraction,
                                  const sunlit_source *sun, sunlit_scene_class *scene,
                                  sunlit_status *status);

/* Open-sky tests of one pixel (open_sky.c). A sky colour: no negative
 * channel and blue at least 0.55 of green (foliage, brick, soil fail).
 * Texture: the standard deviation of ln(luminance) over a 5 x 5 window of
 * about 1.8 deg around (row, col), INFINITY when a window pixel is not
 * positive and finite. */
int sunlit__sky_colour_ok(const float *rgb);
double sunlit__sky_texture(const sunlit_image *image, int row, int col);

/* A pixel whose texture exceeds this (ln units: about 8 % RMS) is not open
 * sky: a CIE sky changes by at most ~3 % across the 1.8 deg window even
 * 5 deg from the sun (type 12's indicatrix is steepest there), facades and
 * foliage by tens of percent. */
#define SUNLIT__SKY_MAX_TEXTURE 0.08
/* A pixel within this factor of the fitted CIE sky (|ln(map / model)| <=
 * ln 2) counts as open sky in the open-sky fraction; a sky pixel for the
 * calibration must agree within ln 1.5. */
#define SUNLIT__OPEN_SKY_MAX_LOG_ERROR 0.6931471805599453
#define SUNLIT__SKY_PIXEL_MAX_LOG_ERROR 0.4054651081081644

/* The robust CIE type fit (sky_fit.c). Obstacles that pass the sample's
 * texture and colour tests (smooth, grey-blue walls) are almost always
 * DARKER than the sky they hide, so k is fitted to the upper envelope of
 * ln(map / model): started at this quantile of the sample's ratios (the
 * open sky must be more than 25 % of the sample, and brighter outliers such
 * as sunlit clouds less than 25 %), refitted on the pixels within the
 * tolerance (ln 1.3: a clear sky fits its own type within a few percent, a
 * wall at 0.3x the sky is ln 3.3 away, a cloud at 1.6x ln 1.6) until the
 * kept set stops changing, at most MAX_PASSES times (2-4 in practice).
 * Types are ranked by the same truncated loss over the whole sample (see
 * sky_fit.c): at ln 1.5 a wrong type that bends through 1.6x clouds won on
 * a partly cloudy sky, at ln 1.3 the clear sky's own type does. */
#define SUNLIT__SKY_FIT_START_QUANTILE 0.75
#define SUNLIT__SKY_FIT_LOG_TOLERANCE 0.26236426446749106
#define SUNLIT__SKY_FIT_MAX_PASSES 10

/* The open sky of a residual map as used by the CIE type fit: directions
 * (image frame) and luminances (map units) of an even sample of pixels
 * that are bright enough, sky-coloured and smooth. */
typedef struct sunlit__sky_sample {
    int64_t count;
    double *direction; /* 3 * count */
    double *luminance; /* count, > 0 */
    double *weight;    /* count: solid angle of the pixel, sr */
    double threshold;  /* the plausibility floor applied (map units) */
    /* Solid angle of every sampled position of the band (5-88 deg, outside
     * the sources), open or not, sr: the open-sky fraction's denominator. */
    double band_weight;
} sunlit__sky_sample;

/* Collect the open-sky sample of `residual` (see sunlit_correct_fit_sky_type
 * in sunlit.h for the rules). The caller frees with
 * sunlit__sky_sample_free. */
sunlit_status sunlit__sky_sample_collect(const sunlit_image *residual,
                                         const sunlit_extraction *extraction,
                                         sunlit__sky_sample *sample);
void sunlit__sky_sample_free(sunlit__sky_sample *sample);

/* Fit the 15 types on a collected sample. */
sunlit_status sunlit__sky_type_fit_sample(const sunlit__sky_sample *sample,
                                          double sun_elevation_deg, double sun_azimuth_deg,
                                          sunlit_sky_type_fit *out);

/* RMS of ln(map / (k * L/L_z)) over the WHOLE sample about the given k
 * (obstacles included): how much of the band the fitted sky fails to
 * explain, the poor-fit warning's measure. INFINITY for no pixel. */
double sunlit__sky_sample_rms(const sunlit__sky_sample *sample, int cie_type,
                              double zenith_map_value, double sun_elevation_deg,
                              double sun_azimuth_deg);

/* The share of the band's solid angle (5-88 deg elevation, outside the
 * sources) that is open sky: sample pixels within a factor of 2 of CIE
 * type `cie_type` scaled by zenith value k. 0..1. */
double sunlit__open_sky_fraction(const sunlit__sky_sample *sample, int cie_type,
                                 double zenith_map_value, double sun_elevation_deg,
                                 double sun_azimuth_deg);

/* The open-sky fraction of `map`'s residual with the sun at (elevation,
 * azimuth) in the panorama's frame, on the best fitting CIE type; also
 * that type and its RMS log error when type and rms are not NULL. A map whose sky cannot
 * be fitted (too few open pixels) gives SUNLIT_ERROR_NO_SOLUTION and
 * leaves *fraction alone. */
sunlit_status sunlit__correct_open_sky(const sunlit_image *map,
                                       const sunlit_extraction *extraction,
                                       double sun_elevation_deg, double sun_azimuth_deg,
                                       double *fraction, int *type, double *rms);

/* Means over the pixels of `residual` whose centres lie within radius_deg
 * of `dir` (image frame; the nearest pixel when none does): the map's
 * luminance and the CIE type's L/L_z, both weighted by pixel solid angle,
 * and the standard deviation of ln(luminance / (L/L_z)) (the texture left
 * once the model's own gradation is taken out). Non-finite, negative,
 * below-horizon and not sky-coloured pixels are skipped; *valid_fraction
 * receives the share of pixels kept. Returns 0, or -1 when no pixel is
 * usable. */
int sunlit__sky_neighbourhood(const sunlit_image *residual, const double dir[3],
                              double radius_deg, int cie_type, double sun_elevation_deg,
                              double sun_azimuth_deg, double *map_mean, double *relative_mean,
                              double *log_spread, double *valid_fraction);

/* 1 when a neighbourhood (sunlit__sky_neighbourhood's figures, k the
 * fitted zenith value) is open sky fit to calibrate on: nearly all of its
 * pixels valid and sky-coloured, smooth, and within a factor of 1.5 of the
 * fitted model. */
int sunlit__sky_patch_qualifies(double map_mean, double relative_mean, double log_spread,
                                double valid_fraction, double zenith_map_value);

/* The suggestions of sunlit_correct_suggest_sky_pixels on a residual whose
 * type fit gave zenith value k. Writes up to `capacity` (may be 0) and the
 * number found (<= SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS) to *found. With
 * `fallback` set and no patch qualifying, the best-scoring patch that is
 * at least valid is given instead and *fell_back is set to 1 (else 0);
 * without it that case is SUNLIT_ERROR_NO_SOLUTION. fell_back may be NULL
 * when fallback is 0. */
sunlit_status sunlit__suggest_on_residual(const sunlit_image *residual,
                                          const sunlit_extraction *extraction, int cie_type,
                                          double zenith_map_value, double sun_elevation_deg,
                                          double sun_azimuth_deg, sunlit_sky_pixel *pixels,
                                          int capacity, int *found, int fallback,
                                          int *fell_back);

/* Day of the year (1..366) of a civil date, leap years included. */
int sunlit__correct_day_of_year(const sunlit_datetime *time);

/* The fit's inputs read through the size rule: solar (NULL: defaults),
 * time (required) and params (NULL: defaults) into the locals, every value
 * checked; failures name `function`. */
sunlit_status sunlit__correct_fit_inputs(const sunlit_solar_params *solar,
                                         const sunlit_datetime *time,
                                         const sunlit_sun_fit_params *params,
                                         sunlit_solar_params *solar_local,
                                         sunlit_datetime *time_local,
                                         sunlit_sun_fit_params *params_local,
                                         const char *function);

/* sunlit_correct_fit_sun on inputs already read (the locals above) into an
 * out whose size is checked. */
sunlit_status sunlit__correct_fit_sun(const sunlit_solar_params *solar,
                                      const sunlit_datetime *time,
                                      const sunlit_sun_fit_params *params,
                                      const double detected_direction[3], sunlit_sun_fit *out);

#endif
