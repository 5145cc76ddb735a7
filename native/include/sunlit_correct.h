/*
 * sunlit_correct.h — sun correction (module correct; paper section 4): the
 * paper's two corrections of a sun the photograph underestimated (scaling
 * its flux to a target sun:sky ratio, and reconstructing it from a fit of
 * the CIE sky and the sun's position), and the fits they need.
 *
 * Ownership: results are plain data in the caller's structs (arrays of
 * result structs: every element's size set, the first one's the stride);
 * images and extractions are only read.
 *
 * Units: the "sun flux" is the sun's illuminance at normal incidence E_n in
 * lux; angles in degrees; the HDRI azimuth as Blender's world Mapping node
 * applies it (below).
 */
#ifndef SUNLIT_CORRECT_H
#define SUNLIT_CORRECT_H

#include "sunlit_detect.h"
#include "sunlit_sky.h"
#include "sunlit_solar.h"
#include "sunlit_classify.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- sun correction (module correct; paper section 4) ---- */

/* The paper's two corrections of a sun the photograph underestimated, and
 * the fits they need. docs/correction.md explains when to use which.
 *
 * "Sun flux" in this API is the sun's illuminance at normal incidence E_n
 * (lux): the flux density a parallel light carries, what a renderer's sun
 * lamp takes. Every result also gives the horizontal illuminance
 * E_h = E_n sin(h). The paper's "8916 lx measured, 70060 lx reconstructed"
 * is read as E_n (70060 lx is the IES clear-sky E_dn of a sun about 20 deg
 * high; as E_h it would need a sun about 47 deg high).
 *
 * HDRI azimuth: the rotation (degrees, right-handed about +Z) of the
 * panorama as Blender's world Mapping node (type Point, rotation Z) applies
 * it: a pixel seen along image direction d appears in the world along
 * Rz(-azimuth) d, so a source at image azimuth A (from north towards east)
 * appears at world azimuth A + azimuth. sunlit_sky_render's
 * hdri_rotation_deg is the same quantity. */

/* Warning flags of a correction (sunlit_compensation.warnings and
 * sunlit_reconstruction.warnings). A warning is not a failure: the result
 * is still given, and the flag says why it should not be trusted as is.
 * Values are pinned; sunlit_correction_warning_name/_text describe each. */
typedef enum sunlit_correction_warning {
    /* The measured sun's E_n exceeds the extraterrestrial illuminance of
     * its date (IES E_xn = 127.5 klx x eccentricity, at most ~132 klx at
     * perihelion): impossible, so the map's absolute scale is wrong: its
     * nits_per_unit, or in a reconstruction a sky pixel that is not open
     * sky. */
    SUNLIT_CORRECT_WARN_SUN_ABOVE_EXTRATERRESTRIAL = 1 << 0,
    /* The sun is flagged clipped: its energy is a lower bound. */
    SUNLIT_CORRECT_WARN_CLIPPED_SUN = 1 << 1,
    /* The correction would have scaled a clipped sun down; it was kept
     * (scale 1), since a clipped sun's true energy is more, not less. */
    SUNLIT_CORRECT_WARN_CLIPPED_NOT_SCALED_DOWN = 1 << 2,
    /* The CIE type used fits the open sky poorly: RMS log error above 0.5
     * (a factor of 1.65), so the model's level at the sky pixel is
     * uncertain by as much. */
    SUNLIT_CORRECT_WARN_POOR_SKY_FIT = 1 << 3,
    /* The sky pixel is not open sky (textured, not sky-coloured or more
     * than a factor of 1.5 from the fitted sky); with the automatic pixel:
     * no candidate qualified and the best one was used. */
    SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN = 1 << 4,
    /* Less than half of the sky (5-88 deg elevation) is open: walls or
     * trees hide the rest, so the sky's measured illuminance is too low
     * and a sun:sky target is met without the sun being right. */
    SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED = 1 << 5,
    /* The sun after compensation exceeds the extraterrestrial illuminance
     * (calibrated maps only): the target ratio cannot hold on this map. */
    SUNLIT_CORRECT_WARN_CORRECTED_ABOVE_EXTRATERRESTRIAL = 1 << 6,
    /* The map's nits_per_unit was assumed (1), so compensation's lux are
     * relative and cannot be checked against the solar constant. */
    SUNLIT_CORRECT_WARN_UNCALIBRATED = 1 << 7,
    /* The panorama is not daylight with a sun (sunlit_classify_scene: a
     * studio, an interior, a night, an overcast day, a twilight without a
     * disc): the sources were left as measured (scale 1) unless the caller
     * forced the correction, in which case it applied and this stays set. */
    SUNLIT_CORRECT_WARN_NOT_DAYLIGHT = 1 << 8,
    /* The best fitting CIE sky is an overcast type (1-5), under which the
     * sun is legitimately weak: the fitted-sky target has no direct sun,
     * so the sources were left as measured. */
    SUNLIT_CORRECT_WARN_NO_SUN_TARGET = 1 << 9,
    /* The target ratio (fixed or IES clear) is more than 3 times away from
     * the fitted sky's own ratio at the sun's elevation (IES, for the sky
     * condition of the fitted CIE type). */
    SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY = 1 << 10,
    /* Reconstruction: at the given time and rotation the model sun is more
     * than 5 deg from the detected one (sunlit_sun_fit.residual_before_deg):
     * the place, date, time or HDRI azimuth is wrong, or the fit moved
     * them (time_shift_minutes, hdri_azimuth_deg say how far). */
    SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH = 1 << 11
} sunlit_correction_warning;

/* "sun_above_extraterrestrial", "clipped_sun", "clipped_not_scaled_down",
 * "poor_sky_fit", "sky_pixel_not_open", "sky_obstructed",
 * "corrected_above_extraterrestrial", "uncalibrated", "not_daylight",
 * "no_sun_target", "ratio_far_from_sky", "sun_position_mismatch"; NULL for
 * anything but one flag. Static storage, thread-safe. */
SUNLIT_API const char *sunlit_correction_warning_name(sunlit_correction_warning warning);
/* One sentence: what the flag means and its likely cause. NULL as above. */
SUNLIT_API const char *sunlit_correction_warning_text(sunlit_correction_warning warning);

/* The RMS log error above which SUNLIT_CORRECT_WARN_POOR_SKY_FIT is set,
 * and the open-sky fraction below which SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED
 * is. */
#define SUNLIT_CORRECT_POOR_FIT_RMS_LOG 0.5
#define SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION 0.5
/* A fixed target further than this factor from the fitted sky's own ratio
 * sets SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY; a model sun further than
 * this many degrees from the detected one sets
 * SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH. */
#define SUNLIT_CORRECT_RATIO_FAR_FACTOR 3.0
#define SUNLIT_CORRECT_SUN_MISMATCH_DEG 5.0

/* Which sun:sky ratio compensation aims at. Values are pinned. */
typedef enum sunlit_ratio_mode {
    SUNLIT_RATIO_FIXED = 0, /* fixed_ratio: the paper's 4 */
    SUNLIT_RATIO_IES = 1,   /* IES E_dh / E_kh for the sun's elevation (sunlit_daylight) */
    /* The fitted sky's own ratio: the best fitting CIE type's IES condition
     * (types 11-15 clear, 6-10 partly cloudy) at the sun's elevation; an
     * overcast type (1-5) has no direct-sun target and leaves the sources
     * as measured (SUNLIT_CORRECT_WARN_NO_SUN_TARGET). A sky that cannot be
     * fitted takes the clear sky's. */
    SUNLIT_RATIO_FITTED_SKY = 2
} sunlit_ratio_mode;

typedef struct sunlit_compensation_params {
    size_t size; /* sizeof(sunlit_compensation_params), set by its _init */
    sunlit_ratio_mode ratio_mode;
    double fixed_ratio;             /* > 0, finite */
    /* The source taken as the sun (its elevation sets the IES ratio and its
     * flux is reported): -1 = the one detection marked is_sun, else the
     * brightest; 0.. = that source. Every source is scaled. */
    int sun_index;
    int day_of_year;                /* for the IES ratio; 0 = mean distance, else 1..366 */
    sunlit_sky_condition condition; /* for the IES ratio; not OVERCAST */
    /* Fields appended after the first release. */
    /* 1: scale the sources whatever the classification says (the
     * not_daylight warning is kept); 0: only a daylight_sun map, or a
     * twilight one with a solar disc above the horizon, is scaled. */
    int force;
} sunlit_compensation_params;

/* Defaults: SUNLIT_RATIO_FIXED, fixed_ratio 4, sun_index -1, day_of_year 0,
 * SUNLIT_SKY_CLEAR, force 0. */
SUNLIT_API void sunlit_compensation_params_init(sunlit_compensation_params *params);

/* What compensation found. Illuminances in lux with the map's current
 * nits_per_unit. */
typedef struct sunlit_compensation {
    size_t size; /* sizeof(sunlit_compensation), set by its _init */
    double sun_elevation_deg;          /* of the sun source, image frame */
    double fixed_ratio;                /* as given */
    double ies_ratio;                  /* IES E_dh / E_kh at that elevation (0 at h <= 0) */
    double target_ratio;               /* the one applied (fixed or IES) */
    double sky_illuminance_h_lx;       /* E_sky,h of the residual upper hemisphere */
    double sources_illuminance_h_lx;   /* all sources, before */
    double ratio_before;               /* sources / sky, before */
    /* s >= 1: every source is multiplied by it, the sky is untouched. */
    double scale;
    /* 1 when the map already met the target (ratio_before >= target): the
     * correction only ever scales up, so scale is then exactly 1. */
    int already_met;
    double sun_flux_measured_lx;       /* the sun's E_n before */
    double sun_flux_corrected_lx;      /* scale * measured */
    double sun_illuminance_h_measured_lx;
    double sun_illuminance_h_corrected_lx;
    double sources_illuminance_h_corrected_lx; /* = target_ratio * sky unless already met */
    /* Fields appended after the first release. */
    unsigned warnings;                 /* sunlit_correction_warning flags */
    /* Share of the sky's solid angle from 5 to 88 deg elevation (outside
     * the sources) that is open sky: smooth, sky-coloured and within a
     * factor of 2 of the best fitting CIE sky. -1 when the sky could not
     * be fitted (too few open pixels); SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED
     * is then set too. */
    double open_sky_fraction;
    double extraterrestrial_lx;        /* IES E_xn for day_of_year, lux */
    int sun_clipped;                   /* the sun source's clipped flag */
    int sun_index;                     /* the source taken as the sun */
    /* The classification the correction followed (sunlit_classify_scene). */
    sunlit_scene_kind scene_kind;
    double scene_confidence;
    /* The best fitting CIE type (0 when the sky could not be fitted) and
     * its own sun:sky ratio at the sun's elevation (IES, the type's
     * condition; 0 for an overcast type or a sun at or below the horizon). */
    int sky_cie_type;
    double sky_ratio;
    /* The scale the target asked for (>= 1), applied or not: scale is 1
     * when the classification (or an overcast fitted sky) kept the sources
     * as measured. */
    double scale_asked;
} sunlit_compensation;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_compensation_init(sunlit_compensation *value);

/* The paper's first correction: scale the sources of `extraction` (from
 * sunlit_detect on `map`) so that their horizontal illuminance is
 * target_ratio times the residual sky's. params NULL: the defaults.
 * The map is classified first (sunlit_classify_scene, reported in
 * scene_kind): only a daylight_sun map, or a twilight one whose solar disc
 * is above the horizon, is scaled unless params->force; any other keeps
 * scale 1 (scale_asked says what the target asked) with
 * SUNLIT_CORRECT_WARN_NOT_DAYLIGHT. `warnings` also reports a clipped sun,
 * a sun above the extraterrestrial illuminance (before or after;
 * calibrated maps only), an assumed nits_per_unit, an obstructed sky (the
 * target is then unreliable: walls or trees cut the sky's light, so the
 * ratio is met too easily), an overcast fitted sky without a target, and
 * a target more than 3 times from the fitted sky's own ratio.
 * SUNLIT_ERROR_NO_SOLUTION when there is no source, no sky light, or (IES
 * mode, a correction that applies) the sun at or below the horizon where
 * IES has no ratio. Pure, thread-safe; one detection-sized pass over the
 * map and one CIE type fit. */
SUNLIT_API sunlit_status sunlit_correct_compensate(const sunlit_image *map,
                                                   const sunlit_extraction *extraction,
                                                   const sunlit_compensation_params *params,
                                                   sunlit_compensation *out);

/* The extraction's sources with irradiance_rgb, illuminance_normal_lx,
 * illuminance_h_lx and peak_luminance multiplied by scale (finite, >= 0),
 * for writing corrected lights. A source whose colour_plausible is 0 gets
 * irradiance_rgb = its luminance times daylight_rgb (its colour is not
 * trusted; its energy is). Size query first: with sources NULL,
 * *count receives the number of sources; otherwise up to capacity are
 * written and *count receives the number written. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_scaled_sources(const sunlit_extraction *extraction,
                                                       double scale, sunlit_source *sources,
                                                       int capacity, int *count);

/* Fitting the model sun (NREL SPA) to a detected one. The place and air
 * (sunlit_solar_params) and the given clock time (sunlit_datetime) are
 * separate arguments of the fit, not fields: no public struct nests another
 * (docs/api.md). */
typedef struct sunlit_sun_fit_params {
    size_t size; /* sizeof(sunlit_sun_fit_params), set by its _init */
    double hdri_azimuth_deg;     /* the panorama's rotation (see above) */
    int fit_time;                /* 1: solve the time so the elevations match */
    int fit_azimuth;             /* 1: solve the rotation so the azimuths match */
    /* The time is searched within +- window_hours of the given time
     * (0 < w <= 24);
     * the answer may fall on the neighbouring date. */
    double window_hours;
    /* A detected sun up to this much above the highest model elevation of
     * the window is matched at the culmination (detection scatter at
     * noon); beyond it the fit fails. Degrees, >= 0. */
    double elevation_tolerance_deg;
} sunlit_sun_fit_params;

/* Defaults: azimuth 0, fit_time and fit_azimuth 0, window_hours 12,
 * elevation_tolerance_deg 0.5. */
SUNLIT_API void sunlit_sun_fit_params_init(sunlit_sun_fit_params *params);

typedef struct sunlit_sun_fit {
    size_t size; /* sizeof(sunlit_sun_fit), set by its _init */
    /* The fitted (or given) instant, UT. Its clock time on the given UTC
     * offset is sunlit_datetime_from_julian_day(julian_day, offset), and the
     * model sun's whole position sunlit_sun_position_at_julian_day(solar,
     * julian_day): the very calls the fit makes, so they agree exactly. */
    double julian_day;
    double time_shift_minutes;       /* fitted - given */
    int day_shift;                   /* local date of the answer - given date: -1, 0, 1 */
    double hdri_azimuth_deg;         /* fitted (or given), (-180, 180] */
    /* The model sun at julian_day, world frame (sunlit_sun_position's
     * elevation_deg, refraction included, and azimuth_deg). */
    double model_elevation_deg;
    double model_azimuth_deg;
    double detected_elevation_deg;
    double detected_azimuth_image_deg; /* in the panorama's own frame, [0, 360) */
    double detected_azimuth_world_deg; /* + hdri_azimuth_deg, [0, 360) */
    /* Angle between the model sun and the detected one seen in the world,
     * degrees, after the fit and before it (given time and azimuth). */
    double residual_deg;
    double residual_before_deg;
    /* 0 when the detected or the model sun is within 0.01 deg of the zenith:
     * the azimuth is then undefined and the given rotation is kept. */
    int azimuth_defined;
    int solutions;                   /* times in the window reaching the elevation */
    double window_max_elevation_deg; /* highest model elevation in the window */
    double window_min_elevation_deg; /* lowest */
} sunlit_sun_fit;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sun_fit_init(sunlit_sun_fit *value);

/* Fit (or just compare) the model sun for params against the sun detected
 * along detected_direction (image frame, need not be unit, not zero). With
 * fit_time, the time nearest `time` within the window at which the
 * model's apparent (refracted) elevation equals the detected one; with
 * fit_azimuth, the rotation bringing the detected azimuth onto the model's.
 * SUNLIT_ERROR_NO_SOLUTION when the elevation is never reached in the
 * window, with a message giving the window's highest and lowest elevation
 * (polar night, a sun too high for the date and latitude).
 * solar: the place and air (NULL: sunlit_solar_params_init's defaults);
 * time: the given local clock time with its UTC offset (required); params:
 * NULL for the defaults. Every struct given must have its size set by its
 * _init. Pure, thread-safe; about 300 SPA evaluations. */
SUNLIT_API sunlit_status sunlit_correct_fit_sun(const sunlit_solar_params *solar,
                                                const sunlit_datetime *time,
                                                const sunlit_sun_fit_params *params,
                                                const double detected_direction[3],
                                                sunlit_sun_fit *out);

/* Fitting the CIE type to the open sky of a map. */
typedef struct sunlit_sky_type_fit {
    size_t size; /* sizeof(sunlit_sky_type_fit), set by its _init */
    int best_type;                                  /* 1..15 */
    /* RMS of ln(map / (k * L/L_z)) over the pixels each type keeps (index
     * type - 1). k is fitted per type to the sample's upper envelope, which
     * is the open sky (obstacles are darker than the sky they hide): from the
     * 75th percentile of ln(map / model), the pixels within ln 1.3 are
     * kept and k refitted as their least-squares value in ln, until the
     * kept set is stable. best_type minimises the truncated loss
     * sum min(r^2, ln(1.3)^2) over the WHOLE sample (MSAC, Torr and
     * Zisserman 2000), so a type keeping a sliver pays for what it drops. */
    double rms_log_error[SUNLIT_CIE_SKY_TYPE_COUNT];
    /* k: the fitted zenith luminance in map units, per type. */
    double zenith_map_value[SUNLIT_CIE_SKY_TYPE_COUNT];
    int64_t pixels_used; /* pixels best_type kept (the open sky) */
} sunlit_sky_type_fit;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sky_type_fit_init(sunlit_sky_type_fit *value);

/* Fit the 15 CIE types to the open sky of the residual of `extraction` (on
 * `map`), the sun at sun_elevation_deg / sun_azimuth_deg in the PANORAMA's
 * frame. Open sky: finite pixels from 5 to 88 deg elevation, 5 deg or more
 * outside every source's disc, sky-coloured (no negative channel, blue at
 * least 0.55 of green: foliage, brick and soil are not), smooth (the
 * standard deviation of ln luminance over the ~1.8 deg window around the
 * pixel at most 0.08: facades and foliage are textured, a CIE sky is not),
 * and at least 5% of the 90th percentile of those (darker ones are taken
 * for ground and shade); at most ~20000 pixels, sampled evenly.
 * SUNLIT_ERROR_NO_SOLUTION with fewer than 50 such pixels. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_fit_sky_type(const sunlit_image *map,
                                                     const sunlit_extraction *extraction,
                                                     double sun_elevation_deg,
                                                     double sun_azimuth_deg,
                                                     sunlit_sky_type_fit *out);

/* A suggested calibration pixel. */
typedef struct sunlit_sky_pixel {
    size_t size; /* sizeof(sunlit_sky_pixel), set by its _init */
    double u, v;               /* [0, 1], v = 0 the top edge */
    double elevation_deg;      /* above the horizon */
    double azimuth_deg;        /* panorama frame */
    double sun_distance_deg;   /* angle to the sun */
    /* |ln(map / model)| of the 1-degree neighbourhood, plus the spread of
     * ln(map / model) in it, plus 0.15 (1 - sin(elevation)): small where
     * the map agrees with the fitted type, is smooth and high. */
    double score;
} sunlit_sky_pixel;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_sky_pixel_init(sunlit_sky_pixel *value);

#define SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS 16

/* Suggest open-sky pixels for calibration, best first: 10 deg or more above
 * the horizon, 30 deg or more from the sun, 20 deg or more apart, where the
 * residual agrees best with CIE type `cie_type` (1..15) scaled by
 * sunlit_correct_fit_sky_type's k. Only patches that qualify as open sky
 * are given: at least 90% of their pixels valid and sky-coloured, the
 * spread of ln(map / model) at most 0.08 (not textured), and within a
 * factor of 1.5 of the fitted model. Sun in the panorama's frame. Size
 * query first: with pixels NULL, *count receives how many would be given
 * (at most SUNLIT_SKY_PIXEL_MAX_SUGGESTIONS); otherwise up to capacity are
 * written. SUNLIT_ERROR_NO_SOLUTION when no pixel qualifies. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_suggest_sky_pixels(const sunlit_image *map,
                                                           const sunlit_extraction *extraction,
                                                           int cie_type, double sun_elevation_deg,
                                                           double sun_azimuth_deg,
                                                           sunlit_sky_pixel *pixels,
                                                           int capacity, int *count);

/* The open-sky sample behind open_sky_fraction (sunlit_compensation), for
 * pictures and checks: the sampled pixels of the sky from 5 to 88 deg that
 * are sky-coloured and smooth (see sunlit_correct_fit_sky_type), each as
 * three doubles (u, v, open) with u, v the pixel centre in [0, 1] (v = 0
 * the top) and open 1 when the pixel lies within a factor of 2 of the best
 * fitting CIE type (open sky), 0 when it does not (a smooth wall, a cloud).
 * The sun at (sun_elevation_deg, sun_azimuth_deg) in the panorama's frame.
 * Size query first: with points NULL, *count receives the number of
 * sampled pixels; otherwise up to capacity are written (3 * capacity
 * doubles) and *count receives the number written. *best_type (may be
 * NULL) receives the fitted type. SUNLIT_ERROR_NO_SOLUTION when the sky
 * has too few open pixels to fit. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_open_sky_points(const sunlit_image *map,
                                                        const sunlit_extraction *extraction,
                                                        double sun_elevation_deg,
                                                        double sun_azimuth_deg, double *points,
                                                        int64_t capacity, int64_t *count,
                                                        int *best_type);

typedef struct sunlit_reconstruction_params {
    size_t size; /* sizeof(sunlit_reconstruction_params), set by its _init */
    /* The open-sky pixel calibrating the model (u, v in [0, 1], v = 0 top);
     * a negative sky_u takes the best of sunlit_correct_suggest_sky_pixels,
     * or, when none qualifies, the best-scoring patch with
     * SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN. */
    double sky_u, sky_v;
    double sky_radius_deg;          /* neighbourhood averaged, (0, 10] */
    int cie_type;                   /* 1..15, or 0: the best fitting type */
    sunlit_sky_condition condition; /* the IES levels; not OVERCAST */
    int sun_index;                  /* the sun: -1 = is_sun, else the brightest */
    /* The sky pixel must be at least this far from the sun (its aureole
     * changes fast and holds the detection's fill) and this high above the
     * horizon (obstacles; the model's steep gradation), degrees. */
    double min_sun_distance_deg;
    double min_sky_elevation_deg;
    /* Fields appended after the first release. */
    int force; /* as in sunlit_compensation_params */
} sunlit_reconstruction_params;

/* Defaults: sky pixel (-1, -1) (the best suggestion), sky_radius_deg 1, cie_type 0, SUNLIT_SKY_CLEAR,
 * sun_index -1, min_sun_distance_deg 10, min_sky_elevation_deg 2, force 0. */
SUNLIT_API void sunlit_reconstruction_params_init(sunlit_reconstruction_params *params);

typedef struct sunlit_reconstruction {
    size_t size; /* sizeof(sunlit_reconstruction), set by its _init */
    int cie_type;                    /* used (given or best fitting) */
    /* RMS of ln(map / model) of that type over the whole fit sample about
     * the open sky's k (smooth obstacles included, so a sky no type
     * describes is reported), 0 if not fitted. */
    double cie_rms_log_error;
    int day_of_year;                 /* of the fitted local date */
    double zenith_luminance_nits;    /* L_z making the CIE sky give E_kh */
    double sky_u, sky_v;             /* the pixel used */
    double sky_elevation_deg, sky_sun_distance_deg;
    double sky_relative_luminance;   /* model L / L_z there (neighbourhood mean) */
    double sky_model_nits;           /* model L there, cd/m^2 */
    double sky_map_value;            /* map luminance there, map units */
    double nits_per_unit_before;     /* the map's */
    double nits_per_unit;            /* calibrated: sky_model_nits / sky_map_value */
    double sun_flux_measured_lx;     /* detected E_n * calibrated nits_per_unit */
    double sun_flux_corrected_lx;    /* IES E_dn */
    double sun_illuminance_h_measured_lx;
    double sun_illuminance_h_corrected_lx; /* IES E_dh */
    double sky_illuminance_h_measured_lx;  /* residual sky, calibrated */
    double sky_illuminance_h_model_lx;     /* IES E_kh */
    /* corrected / measured: multiply the sources by it in the calibrated
     * map (set nits_per_unit on the residual). */
    double scale;
    /* Fields appended after the first release. */
    unsigned warnings;                 /* sunlit_correction_warning flags */
    double open_sky_fraction;          /* as in sunlit_compensation */
    /* The sky pixel's neighbourhood: |ln(map / fitted model)| and the
     * spread of ln(map / model) (texture) in ln units. */
    double sky_pixel_log_error;
    double sky_pixel_texture;
    int sun_clipped;                   /* the sun source's clipped flag */
    /* The scale the model asked for; differs from scale only when a
     * clipped sun was kept instead of scaled down. */
    double scale_model;
    int sun_index;                   /* the source taken as the sun */
    /* The classification the correction followed; when it is not daylight
     * (and force is 0) scale is 1 and scale_model says what the model asked
     * (SUNLIT_CORRECT_WARN_NOT_DAYLIGHT). */
    sunlit_scene_kind scene_kind;
    double scene_confidence;
    /* Angle between the model sun at the given time and rotation and the
     * detected sun, degrees (SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH above
     * SUNLIT_CORRECT_SUN_MISMATCH_DEG). */
    double sun_position_mismatch_deg;
} sunlit_reconstruction;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_reconstruction_init(sunlit_reconstruction *value);

/* The paper's second correction. The map is classified first, as for
 * compensation: a map that is not daylight with a sun keeps scale 1 (and
 * SUNLIT_CORRECT_WARN_NOT_DAYLIGHT) unless params->force, and when the
 * model has no answer for it (a lamp higher than the sun gets on the
 * date, a night) the result is still given, with scale_model 0 and the
 * map's own nits_per_unit. With the given time and rotation putting the
 * model sun more than SUNLIT_CORRECT_SUN_MISMATCH_DEG from the detected
 * one, SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH (the fit, if asked, then
 * moved them: see fit). SUNLIT_ERROR_NO_SOLUTION when the fit has
 * none, the model sun is at or below the horizon at the time used (IES has
 * no daylight), or the sky pixel's map value is not positive, for a map the
 * correction applies to;
 * SUNLIT_ERROR_INVALID_ARGUMENT for a sky pixel outside [0, 1], too low or
 * too near the sun. Physical bounds are always checked and reported in
 * `warnings`, not as failures: a measured sun above the date's
 * extraterrestrial illuminance, a clipped sun (never scaled down: scale
 * is then at least 1), an RMS log error of the CIE type above
 * SUNLIT_CORRECT_POOR_FIT_RMS_LOG, a sky pixel that is not open sky, and
 * an open-sky fraction below SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION.
 * The parts are separate arguments (no public struct nests another): solar
 * (NULL: defaults), time (required) and fit_params (NULL: defaults) as for
 * sunlit_correct_fit_sun, params (NULL: defaults); fit (may be NULL)
 * receives the sun fit and daylight (may be NULL) the IES levels at the
 * model sun (sunlit_daylight_compute of its elevation, day_of_year and
 * params->condition). Every struct given must have its size set by its
 * _init; on failure no output is touched. Thread-safe. */
SUNLIT_API sunlit_status sunlit_correct_reconstruct(const sunlit_image *map,
                                                    const sunlit_extraction *extraction,
                                                    const sunlit_solar_params *solar,
                                                    const sunlit_datetime *time,
                                                    const sunlit_sun_fit_params *fit_params,
                                                    const sunlit_reconstruction_params *params,
                                                    sunlit_reconstruction *out,
                                                    sunlit_sun_fit *fit,
                                                    sunlit_daylight *daylight);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_CORRECT_H */
