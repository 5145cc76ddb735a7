/*
 * correct.h — internal helpers of the sun correction module (paper section
 * 4): rotations of the panorama, angles between directions, the open-sky
 * sample shared by the CIE type fit and the sky pixel suggestions, and the
 * neighbourhood mean of a calibration pixel. Nothing here is exported.
 */
#ifndef SUNLIT_CORRECT_H
#define SUNLIT_CORRECT_H

#include "../core/core.h"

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
double sunlit__correct_source_rescale(const sunlit_source *source, double nits);

/* True when direction `dir` (unit) lies within margin_deg outside the disc
 * of any source of the extraction. */
int sunlit__correct_near_source(const sunlit_extraction *extraction, const double dir[3],
                                double margin_deg);

/* The open sky of a residual map as used by the CIE type fit: directions
 * (image frame) and luminances (map units) of an even sample of pixels. */
typedef struct sunlit__sky_sample {
    int64_t count;
    double *direction; /* 3 * count */
    double *luminance; /* count, > 0 */
    double threshold;  /* the plausibility floor applied (map units) */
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

/* Means over the pixels of `residual` whose centres lie within radius_deg
 * of `dir` (image frame; the nearest pixel when none does): the map's
 * luminance and the CIE type's L/L_z, both weighted by pixel solid angle,
 * and the standard deviation of ln(luminance). Non-finite, negative and
 * below-horizon pixels are skipped; *valid_fraction receives the share of
 * pixels kept. Returns 0, or -1 when no pixel is usable. */
int sunlit__sky_neighbourhood(const sunlit_image *residual, const double dir[3],
                              double radius_deg, int cie_type, double sun_elevation_deg,
                              double sun_azimuth_deg, double *map_mean, double *relative_mean,
                              double *log_spread, double *valid_fraction);

/* The suggestions of sunlit_correct_suggest_sky_pixels on a residual whose
 * type fit gave zenith value k. Writes up to `capacity` (may be 0) and the
 * number found (<= SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS) to *found. */
sunlit_status sunlit__suggest_on_residual(const sunlit_image *residual,
                                          const sunlit_extraction *extraction, int cie_type,
                                          double zenith_map_value, double sun_elevation_deg,
                                          double sun_azimuth_deg, sunlit_sky_pixel *pixels,
                                          int capacity, int *found);

/* Day of the year (1..366) of a civil date, leap years included. */
int sunlit__correct_day_of_year(const sunlit_datetime *time);

#endif
