/*
 * sunlit_analyze.h — the plausibility analysis of a map (module analyze;
 * paper section 3): its dynamic range, absolute scale and invalid pixels,
 * the sun:sky illuminance ratio against the IES clear sky, the warnings and
 * the verdict on whether it can light a scene as it is.
 *
 * Ownership: the analysis is plain data in the caller's struct; the image
 * and the extraction are only read.
 *
 * Units: luminance in cd/m^2 (Y times nits_per_unit), illuminance in lux,
 * ratios without unit.
 */
#ifndef SUNLIT_ANALYZE_H
#define SUNLIT_ANALYZE_H

#include "sunlit_detect.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- analysis (module analyze; paper section 3) -------------------------- */

/* Warning flags of an analysis; sunlit_warning_text() names each. */
typedef enum sunlit_warning {
    SUNLIT_WARN_NOT_2_TO_1 = 1 << 0,        /* width != 2 * height */
    /* Pixels of negative luminance: counted; a source takes those within R
     * of its seed (codec ringing), every other sum leaves them out. */
    SUNLIT_WARN_NEGATIVE_PIXELS = 1 << 1,
    SUNLIT_WARN_NONFINITE_PIXELS = 1 << 2,  /* NaN or Inf: counted, kept out */
    SUNLIT_WARN_CLIPPED_SOURCE = 1 << 3,    /* a source sits on a plateau */
    SUNLIT_WARN_NO_SOURCE = 1 << 4,         /* nothing bright enough was found */
    SUNLIT_WARN_LOW_DYNAMIC_RANGE = 1 << 5, /* below the paper's ranges */
    SUNLIT_WARN_NITS_ASSUMED = 1 << 6,      /* nits_per_unit defaulted to 1 */
    /* sun:sky ratio below 90% of the IES clear-sky ratio at the sun's
     * elevation (below 1 when no source is taken as the sun) */
    SUNLIT_WARN_SUN_UNDERESTIMATED = 1 << 7,
    /* A source's colour is far from any daylight or lamp colour (see
     * sunlit_source.colour_plausible): lamps use daylight_rgb instead. */
    SUNLIT_WARN_IMPLAUSIBLE_COLOUR = 1 << 8,
    /* Pixels with negative channels but non-negative luminance (lossy
     * codecs, cube-map conversions): counted, their negative channels
     * clamped to 0, and used. */
    SUNLIT_WARN_CLAMPED_CHANNELS = 1 << 9,
    SUNLIT_WARN_LOW_DYNAMIC_RANGE_FILE = 1 << 10, /* 8-bit or sRGB file, see file info */
    SUNLIT_WARN_PARTIAL_DATA_WINDOW = 1 << 11,    /* data window != display window */
    /* With a known scale (not SUNLIT_NITS_DEFAULT): a source brighter at
     * normal incidence, or a sky giving more on a horizontal plane, than the
     * sun outside the atmosphere at perihelion (IES 127.5 klx x 1.034): the
     * map's nits_per_unit is wrong. */
    SUNLIT_WARN_SUN_ABOVE_EXTRATERRESTRIAL = 1 << 12,
    SUNLIT_WARN_SKY_ABOVE_EXTRATERRESTRIAL = 1 << 13
} sunlit_warning;

/* The paper's verdict from the floored dynamic range (section 3). The floor
 * is 1 cd/m^2, so the range means something only in absolute units: when
 * nits_per_unit was only assumed (SUNLIT_NITS_DEFAULT) the verdict is
 * SUNLIT_VERDICT_NEEDS_CALIBRATION instead. */
typedef enum sunlit_verdict {
    SUNLIT_VERDICT_LOW_RANGE = 0,     /* < 1e5: the sun or sky is clipped or missing */
    SUNLIT_VERDICT_PARTLY_CLOUDY = 1, /* >= 1e5: enough for a partly cloudy sky */
    /* >= 1e6: enough for a visible sun; also an unclipped sun whose peak
     * is at least 3e7 cd/m^2 (a real solar disc, even a low one spread over
     * the pixels of a 1K map), whatever the range */
    SUNLIT_VERDICT_VISIBLE_SUN = 2,
    /* No absolute scale: no judgement (see implied_nits_per_unit). */
    SUNLIT_VERDICT_NEEDS_CALIBRATION = 3
} sunlit_verdict;

typedef struct sunlit_analysis {
    size_t size; /* sizeof(sunlit_analysis), set by its _init */
    int width, height;
    double nits_per_unit;
    sunlit_nits_source nits_source;
    double max_luminance;            /* cd/m^2 */
    double min_positive_luminance;   /* cd/m^2, smallest value > 0 */
    double dynamic_range;            /* max / min_positive */
    double dynamic_range_floored;    /* max / min, values under 1 cd/m^2 set to 1 */
    double sources_illuminance_h;    /* lux on a horizontal plane, all sources */
    double sky_illuminance_h;        /* lux from the residual upper hemisphere */
    double sun_sky_ratio;            /* sources / sky (0 with no source, +inf over a black sky) */
    int source_count;
    /* Invalid pixels: negative luminance, NaN, +-Inf (a pixel with both NaN
     * and Inf channels counts as NaN). */
    int64_t negative_pixels, nan_pixels, inf_pixels;
    sunlit_verdict verdict;
    unsigned warnings;               /* sunlit_warning flags */
    /* Fields appended after the first release. */
    /* Valid pixels that had negative channels, clamped to 0 and used. */
    int64_t clamped_pixels;
    /* The scale the map implies, cd/m^2 per unit: the IES clear-sky direct
     * normal illuminance E_dn at the sun's elevation (sunlit_daylight_compute,
     * mean Earth-Sun distance) over the sun's normal illuminance in map units
     * (luminance of irradiance_rgb). From the source with is_sun when it is
     * unclipped and above the horizon; 0 otherwise. Reported whatever the
     * map's own scale; applying it is the caller's choice. */
    double implied_nits_per_unit;
} sunlit_analysis;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_analysis_init(sunlit_analysis *value);

/* Analyse a map and its extraction (from sunlit_detect on the same map).
 * The sky's illuminance is summed from the residual's own pixels. Fails
 * with SUNLIT_ERROR_INVALID_ARGUMENT when the map has no valid pixel.
 * Thread-safe on distinct outputs; reads map and extraction only. */
SUNLIT_API sunlit_status sunlit_analyze(const sunlit_image *map,
                                        const sunlit_extraction *extraction,
                                        sunlit_analysis *out);

/* A stable lower-case identifier for one warning flag ("clipped_source"),
 * for JSON and scripts; static storage. */
SUNLIT_API const char *sunlit_warning_name(sunlit_warning warning);
/* A short English sentence for one warning flag; static storage. */
SUNLIT_API const char *sunlit_warning_text(sunlit_warning warning);
/* "low_range", "partly_cloudy", "visible_sun", "needs_calibration"; static
 * storage. */
SUNLIT_API const char *sunlit_verdict_name(sunlit_verdict verdict);

/* Horizontal illuminance (lux) of the upper hemisphere of a map, excluding
 * NaN, Inf and pixels of negative luminance, with the negative channels of
 * the other pixels clamped to 0 (the rule of docs/detection.md, "Which
 * pixels count"): E = sum L cos(theta) dw (paper section 3). */
SUNLIT_API sunlit_status sunlit_image_horizontal_illuminance(const sunlit_image *map,
                                                             double *lux);

/* ==== modules added by later work append their sections below ============ */

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_ANALYZE_H */
