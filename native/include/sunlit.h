/*
 * sunlit.h — the public C API of Sunlit, and its reference.
 *
 * Sunlit finds the sun and other bright sources in an equirectangular HDR
 * panorama, takes them out of the map as parallel (directional) sources with
 * the energy they held, checks the map against physical daylight models and
 * corrects a sun the photograph underestimated. The method is that of
 * Valiev, Voloboy, Galaktionov, "Improved model of IBL sunlight simulation"
 * (called "the paper" below).
 *
 * Conventions (see docs/api.md for the long form):
 *   - Every fallible call returns sunlit_status; SUNLIT_OK is 0 and values are
 *     never renumbered. Results come back through out-pointers, which are left
 *     untouched on failure.
 *   - When a call fails, sunlit_last_error() returns a message with the detail
 *     (the file, the offset or line, what was expected). The message belongs to
 *     the calling thread, like errno: each thread sees its own last failure.
 *   - Handles are opaque; each create/load has a destroy, and destroy(NULL) is
 *     a no-op.
 *   - Parameter structs are plain data, filled with defaults by
 *     sunlit_<x>_params_init() so that new fields never break old callers.
 *   - The library never prints, exits or aborts.
 *   - Thread safety: functions taking a const handle may run concurrently on
 *     the same handle; functions taking a non-const handle must not overlap
 *     with any other call on that handle.
 *
 * Geometry and units:
 *   - World is Z-up, right-handed (Blender). North is +Y, east is +X for an
 *     unrotated panorama; azimuth is measured from north towards east.
 *   - Equirectangular mapping is Blender's: the image centre looks along +X,
 *     u grows towards -Y, row 0 (the top row) is the zenith.
 *   - Pixels are linear Rec.709 RGB. Luminance Y = 0.2126 R + 0.7152 G +
 *     0.0722 B (ITU-R BT.709). Luminance in cd/m^2 = Y * nits_per_unit.
 *   - Illuminance in lux; solid angle in steradians; angles in the API are
 *     degrees unless a name ends in _rad.
 */
#ifndef SUNLIT_H
#define SUNLIT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- visibility ---------------------------------------------------------- */

#if defined(SUNLIT_BUILDING_LIBRARY) && defined(__GNUC__)
#define SUNLIT_API __attribute__((visibility("default")))
#else
#define SUNLIT_API
#endif

/* ---- version ------------------------------------------------------------- */

#define SUNLIT_VERSION_MAJOR 0
#define SUNLIT_VERSION_MINOR 1
#define SUNLIT_VERSION_PATCH 0
#define SUNLIT_VERSION_NUMBER \
    (SUNLIT_VERSION_MAJOR * 10000 + SUNLIT_VERSION_MINOR * 100 + SUNLIT_VERSION_PATCH)

/* The version the library was built as: compare with SUNLIT_VERSION_NUMBER to
 * detect a header/library mismatch. Thread-safe. */
SUNLIT_API unsigned sunlit_version_number(void);
/* "MAJOR.MINOR.PATCH"; static storage, never freed. Thread-safe. */
SUNLIT_API const char *sunlit_version_string(void);

/* ---- status and errors --------------------------------------------------- */

/* Values are pinned: new codes are appended, none is ever renumbered. */
typedef enum sunlit_status {
    SUNLIT_OK = 0,
    SUNLIT_ERROR_INVALID_ARGUMENT = 1, /* NULL pointer, out-of-range value */
    SUNLIT_ERROR_OUT_OF_MEMORY = 2,
    SUNLIT_ERROR_IO = 3,          /* a file could not be opened, read or written */
    SUNLIT_ERROR_FORMAT = 4,      /* a file's content is malformed or truncated */
    SUNLIT_ERROR_UNSUPPORTED = 5, /* valid input this version does not handle */
    SUNLIT_ERROR_NO_SOLUTION = 6, /* a fit or a model has no answer for the input */
    SUNLIT_ERROR_CANCELLED = 7,
    SUNLIT_ERROR_INTERNAL = 8     /* a bug: please report the message */
} sunlit_status;

/* The enum's name as a string ("SUNLIT_ERROR_IO"); static storage. Unknown
 * values give "SUNLIT_ERROR_UNKNOWN". Thread-safe. */
SUNLIT_API const char *sunlit_status_name(sunlit_status status);

/* The message of the last call that failed on this thread, or "" if none has.
 * The pointer stays valid until the next failing call on this thread. */
SUNLIT_API const char *sunlit_last_error(void);

/* Forget this thread's last error message. */
SUNLIT_API void sunlit_clear_error(void);

/* ---- images (module image) ----------------------------------------------- */

typedef struct sunlit_image sunlit_image;

/* Where an image's nits_per_unit (cd/m^2 per pixel unit of luminance) came
 * from. Reports say which, since every absolute figure depends on it. */
typedef enum sunlit_nits_source {
    SUNLIT_NITS_DEFAULT = 0,  /* nothing said: 1 nit per unit was assumed */
    SUNLIT_NITS_FILE = 1,     /* OpenEXR whiteLuminance or Radiance EXPOSURE */
    SUNLIT_NITS_CALLER = 2    /* set by sunlit_image_set_nits_per_unit() */
} sunlit_nits_source;

/* Read any format OpenImageIO reads (.exr, .hdr, .tif, .pfm, ...) as linear
 * float RGB: grey images are replicated, alpha and extra channels dropped.
 * nits_per_unit is taken from the file's metadata when present (OpenEXR
 * whiteLuminance; Radiance EXPOSURE, whose pixels are divided by it, so
 * nits_per_unit = 179 / EXPOSURE with Radiance's 179 lm/W efficacy).
 * *out receives a new image the caller destroys. Pixel values are kept as
 * read, NaN, Inf and negative values included: the analyses count them and
 * keep them out of every sum. */
SUNLIT_API sunlit_status sunlit_image_load(const char *path, sunlit_image **out);

/* A new width x height image. rgb, if not NULL, holds width*height*3 floats
 * in row-major order, top row first, and is copied; otherwise the image is
 * black. nits_per_unit starts at 1 (SUNLIT_NITS_DEFAULT). */
SUNLIT_API sunlit_status sunlit_image_create(int width, int height, const float *rgb,
                                             sunlit_image **out);

/* A deep copy of src (pixels and nits_per_unit). */
SUNLIT_API sunlit_status sunlit_image_clone(const sunlit_image *src, sunlit_image **out);

SUNLIT_API void sunlit_image_destroy(sunlit_image *image);

SUNLIT_API int sunlit_image_width(const sunlit_image *image);
SUNLIT_API int sunlit_image_height(const sunlit_image *image);

/* Borrowed pointer to width*height*3 floats, top row first; valid until the
 * image is destroyed. The mutable form is for callers that build images. */
SUNLIT_API const float *sunlit_image_pixels(const sunlit_image *image);
SUNLIT_API float *sunlit_image_pixels_mutable(sunlit_image *image);

/* cd/m^2 per unit of pixel luminance and where that figure came from
 * (source may be NULL). */
SUNLIT_API double sunlit_image_nits_per_unit(const sunlit_image *image,
                                             sunlit_nits_source *source);
/* Set by the caller; nits_per_unit must be finite and > 0. */
SUNLIT_API sunlit_status sunlit_image_set_nits_per_unit(sunlit_image *image,
                                                        double nits_per_unit);

/* Write the image as a float OpenEXR (ZIP compression) with whiteLuminance
 * set to nits_per_unit. The file is written beside its destination and
 * renamed over it only when complete, so a failure never leaves a partial
 * file and never damages an existing one. */
SUNLIT_API sunlit_status sunlit_image_write_exr(const sunlit_image *image, const char *path);

/* Write 8-bit sRGB pixels (width*height*3 bytes, top row first) in the format
 * the extension names (.png, .jpg, .tif). Same atomic replacement. */
SUNLIT_API sunlit_status sunlit_image_write_ldr(const char *path, int width, int height,
                                                const uint8_t *srgb);

/* ---- equirectangular geometry (module image) ----------------------------- */

/* Blender's mapping (Cycles direction_to_equirectangular), with u, v in
 * [0, 1] over the image: u = 0 is the left edge, v = 0 the TOP edge.
 *   direction: x = cos(e) cos(p), y = cos(e) sin(p), z = sin(e),
 *   with p = 2 pi (0.5 - u) and elevation e = pi (0.5 - v).
 * dir is unit length. Thread-safe, pure. */
SUNLIT_API void sunlit_equirect_direction(double u, double v, double dir[3]);

/* The inverse: u in [0, 1), v in [0, 1]. dir need not be unit length but must
 * not be zero (a zero vector gives u = v = 0.5). Thread-safe, pure. */
SUNLIT_API void sunlit_equirect_uv(const double dir[3], double *u, double *v);

/* Solid angle in sr of any pixel of row `row` of a width x height map,
 * integrated exactly over the row's band of elevation:
 * (2 pi / W) * (sin e_top - sin e_bottom). The map sums to 4 pi exactly; the
 * midpoint form (2 pi / W)(pi / H) sin(theta_row) differs by O(1/H^2). */
SUNLIT_API double sunlit_equirect_pixel_solid_angle(int width, int height, int row);

/* Elevation (degrees above the horizon) and azimuth (degrees from north, +Y,
 * towards east, +X, in [0, 360)) of a direction. Thread-safe, pure. */
SUNLIT_API void sunlit_direction_to_elevation_azimuth(const double dir[3],
                                                      double *elevation_deg,
                                                      double *azimuth_deg);
SUNLIT_API void sunlit_elevation_azimuth_to_direction(double elevation_deg,
                                                      double azimuth_deg, double dir[3]);

/* Rec.709 luminance of a linear RGB triple (ITU-R BT.709 coefficients). */
SUNLIT_API double sunlit_luminance(const float rgb[3]);

/* ---- detection of bright sources (module detect; paper section 2) -------- */

/* How the pixels of a detected region are replaced in the residual map. In
 * both modes residual + sources holds exactly the energy of the original. */
typedef enum sunlit_fill_mode {
    /* The paper's choice: region pixels become 0 and the source takes all
     * their energy, sky background included. */
    SUNLIT_FILL_ZERO = 0,
    /* Region pixels are filled from the sky around the region (row and
     * column interpolation between the nearest pixels outside it), and only
     * the excess over that fill goes into the source. Keeps the background
     * continuous and the source free of sky (the default). */
    SUNLIT_FILL_SURROUND = 1
} sunlit_fill_mode;

typedef struct sunlit_detect_params {
    /* T1 = t1_factor * mean luminance of the 45x45 degree segment holding the
     * pixel: the threshold above which a pixel may seed a source. */
    double t1_factor;
    /* T3 = t3_factor * mean luminance of the seed's segment: the minimal
     * luminance of a pixel that belongs to the source. */
    double t3_factor;
    /* R, the largest angular radius of one region, degrees. */
    double radius_deg;
    /* A seed must also exceed this absolute luminance (map units, 0 = off). */
    double min_seed_luminance;
    /* At most this many sources, brightest first. */
    int max_sources;
    sunlit_fill_mode fill;
    /* Relative tolerance of "at the map's maximum" for the clipping test. */
    double clip_tolerance;
} sunlit_detect_params;

/* Defaults: t1_factor 30, t3_factor 3, radius_deg 6, min_seed_luminance 0,
 * max_sources 16, fill SUNLIT_FILL_SURROUND, clip_tolerance 0.01. The
 * reasons for each are in docs/algorithms.md. */
SUNLIT_API void sunlit_detect_params_init(sunlit_detect_params *params);

/* One detected source, as a parallel light. Illuminances use the map's
 * nits_per_unit at detection time. */
typedef struct sunlit_source {
    double direction[3];        /* unit, luminance-weighted mean over the region */
    double elevation_deg;       /* above the horizon */
    double azimuth_deg;         /* from north (+Y) towards east (+X), [0, 360) */
    double angular_radius_deg;  /* of the disc with the region's solid angle */
    double solid_angle_sr;      /* of the region's pixels */
    int64_t pixels;             /* pixels in the region */
    /* Irradiance at normal incidence, per channel, in map units * sr (W/m^2
     * when the map is in W/(m^2 sr)): the energy the parallel light carries. */
    double irradiance_rgb[3];
    double illuminance_normal_lx; /* luminance of irradiance_rgb * nits_per_unit */
    double illuminance_h_lx;      /* on a horizontal plane: sum of L cos(theta) dw */
    double peak_luminance;        /* brightest pixel of the region, map units */
    int clipped;                  /* 1: a plateau at the map's maximum */
} sunlit_source;

typedef struct sunlit_extraction sunlit_extraction;

/* Find the bright sources of the upper hemisphere of an equirectangular map
 * and build the residual map (see sunlit_fill_mode). params may be NULL for
 * the defaults. *out receives a new extraction the caller destroys; it does
 * not refer to `map` afterwards. Memory: one residual copy of the map plus
 * a few bytes per region pixel. Maps that are not 2:1 are accepted (and
 * flagged by sunlit_analyze); maps narrower than 4 or shorter than 2 pixels
 * are refused with SUNLIT_ERROR_INVALID_ARGUMENT. */
SUNLIT_API sunlit_status sunlit_detect(const sunlit_image *map,
                                       const sunlit_detect_params *params,
                                       sunlit_extraction **out);

SUNLIT_API void sunlit_extraction_destroy(sunlit_extraction *extraction);

SUNLIT_API int sunlit_extraction_source_count(const sunlit_extraction *extraction);

/* Copy source `index` (0 = brightest by illuminance_normal_lx) to *out. */
SUNLIT_API sunlit_status sunlit_extraction_source(const sunlit_extraction *extraction,
                                                  int index, sunlit_source *out);

/* Borrowed: the residual map, valid until the extraction is destroyed. */
SUNLIT_API const sunlit_image *sunlit_extraction_residual(const sunlit_extraction *extraction);

/* Pixel indices (row * width + column) of source `index`'s region. Size
 * query first: with indices NULL, *count receives the number; otherwise up to
 * capacity indices are written and *count receives the number written. */
SUNLIT_API sunlit_status sunlit_extraction_region(const sunlit_extraction *extraction,
                                                  int index, int64_t *indices,
                                                  int64_t capacity, int64_t *count);

/* The 16 segment means (2 rings of elevation [0,45) and [45,90] degrees by 8
 * sectors of 45 degrees of u, ring-major, u from 0), in map units, that the
 * thresholds were derived from. means must hold 16 doubles. */
SUNLIT_API sunlit_status sunlit_extraction_segment_means(const sunlit_extraction *extraction,
                                                         double means[16]);

/* Write a picture of the panorama (tone-mapped, 8-bit) with the 45 degree
 * segments, each region tinted and each source marked, like the paper's
 * figures 2 and 5; format from the extension (.png advised). Atomic. */
SUNLIT_API sunlit_status sunlit_extraction_write_overlay(const sunlit_extraction *extraction,
                                                         const sunlit_image *map,
                                                         const char *path);

/* ---- analysis (module analyze; paper section 3) -------------------------- */

/* Warning flags of an analysis; sunlit_warning_text() names each. */
typedef enum sunlit_warning {
    SUNLIT_WARN_NOT_2_TO_1 = 1 << 0,        /* width != 2 * height */
    SUNLIT_WARN_NEGATIVE_PIXELS = 1 << 1,   /* counted, kept out of every sum */
    SUNLIT_WARN_NONFINITE_PIXELS = 1 << 2,  /* NaN or Inf: counted, kept out */
    SUNLIT_WARN_CLIPPED_SOURCE = 1 << 3,    /* a source sits on a plateau */
    SUNLIT_WARN_NO_SOURCE = 1 << 4,         /* nothing bright enough was found */
    SUNLIT_WARN_LOW_DYNAMIC_RANGE = 1 << 5, /* below the paper's ranges */
    SUNLIT_WARN_NITS_ASSUMED = 1 << 6,      /* nits_per_unit defaulted to 1 */
    SUNLIT_WARN_SUN_UNDERESTIMATED = 1 << 7 /* sun:sky ratio below 1 */
} sunlit_warning;

/* The paper's verdict from the floored dynamic range (section 3). */
typedef enum sunlit_verdict {
    SUNLIT_VERDICT_LOW_RANGE = 0,     /* < 1e5: the sun or sky is clipped or missing */
    SUNLIT_VERDICT_PARTLY_CLOUDY = 1, /* >= 1e5: enough for a partly cloudy sky */
    SUNLIT_VERDICT_VISIBLE_SUN = 2    /* >= 1e6: enough for a visible sun */
} sunlit_verdict;

typedef struct sunlit_analysis {
    int width, height;
    double nits_per_unit;
    sunlit_nits_source nits_source;
    double max_luminance;            /* cd/m^2 */
    double min_positive_luminance;   /* cd/m^2, smallest value > 0 */
    double dynamic_range;            /* max / min_positive */
    double dynamic_range_floored;    /* max / min, values under 1 cd/m^2 set to 1 */
    double sources_illuminance_h;    /* lux on a horizontal plane, all sources */
    double sky_illuminance_h;        /* lux from the residual upper hemisphere */
    double sun_sky_ratio;            /* sources / sky (0 with no source) */
    int source_count;
    int64_t negative_pixels, nan_pixels, inf_pixels;
    sunlit_verdict verdict;
    unsigned warnings;               /* sunlit_warning flags */
} sunlit_analysis;

/* Analyse a map and its extraction (from sunlit_detect on the same map). */
SUNLIT_API sunlit_status sunlit_analyze(const sunlit_image *map,
                                        const sunlit_extraction *extraction,
                                        sunlit_analysis *out);

/* A short English sentence for one warning flag; static storage. */
SUNLIT_API const char *sunlit_warning_text(sunlit_warning warning);
/* "low_range", "partly_cloudy", "visible_sun"; static storage. */
SUNLIT_API const char *sunlit_verdict_name(sunlit_verdict verdict);

/* Horizontal illuminance (lux) of the upper hemisphere of a map, excluding
 * NaN, Inf and negative pixels: E = sum L cos(theta) dw (paper section 3). */
SUNLIT_API sunlit_status sunlit_image_horizontal_illuminance(const sunlit_image *map,
                                                             double *lux);

/* ==== modules added by later work append their sections below ============ */

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_H */
