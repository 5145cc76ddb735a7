/*
 * sunlit_detect.h — detection of bright sources (module detect; paper
 * section 2): find the sun and other bright sources of a panorama's upper
 * hemisphere, measure each (direction, disc, solid angle, irradiance), and
 * keep the residual map without them, so that the sources become parallel
 * lights with exactly the energy they held.
 *
 * Ownership: sunlit_detect makes a sunlit_extraction that the caller
 * destroys (not reference counted); it keeps no reference to the map it was
 * found in. Results are copied into the caller's structs; region buffers
 * belong to the caller (pass NULL first to ask for the size).
 *
 * Units: angles in degrees, solid angles in steradians, irradiance in the
 * map's units times steradians, illuminance in lux (through the map's
 * nits_per_unit).
 */
#ifndef SUNLIT_DETECT_H
#define SUNLIT_DETECT_H

#include "sunlit_image.h"

#ifdef __cplusplus
extern "C" {
#endif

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
    size_t size; /* sizeof(sunlit_detect_params), set by its _init */
    /* T1 = t1_factor * mean luminance of the 45x45 degree segment holding the
     * pixel: the threshold above which a pixel may seed a source. */
    double t1_factor;
    /* T3 = t3_factor * mean luminance of the seed's segment: the minimal
     * luminance of a pixel that belongs to the source. */
    double t3_factor;
    /* R, the largest angular radius of one region, degrees. */
    double radius_deg;
    /* A seed must also exceed hemisphere_factor * the mean luminance of the
     * whole upper hemisphere (0 = off). The segment thresholds alone take a
     * patch of bright sky in a dark segment (a courtyard under a roof) for a
     * source; a sun or a lamp stands far above the whole sky as well. */
    double hemisphere_factor;
    /* A seed must also exceed this absolute luminance (map units, 0 = off). */
    double min_seed_luminance;
    /* At most this many sources, brightest first. */
    int max_sources;
    sunlit_fill_mode fill;
    /* Relative tolerance of "at the map's ceiling" (its largest channel
     * value) in the clipping test; generous because lossy codecs (OpenEXR
     * DWAA/DWAB) scatter a clamped plateau by several per cent. */
    double clip_tolerance;
} sunlit_detect_params;

/* Defaults: t1_factor 30, t3_factor 3, radius_deg 6, hemisphere_factor 100,
 * min_seed_luminance 0, max_sources 16, fill SUNLIT_FILL_SURROUND,
 * clip_tolerance 0.1. The reasons for each are in docs/detection.md. */
SUNLIT_API void sunlit_detect_params_init(sunlit_detect_params *params);

/* Check params (size field and every range) as sunlit_detect would, without
 * a map: SUNLIT_ERROR_INVALID_ARGUMENT with a message naming the field
 * ("t1_factor -3: must be > 0"), so that a caller can refuse bad settings
 * before it reads any file. Thread-safe, pure. */
SUNLIT_API sunlit_status sunlit_detect_params_validate(const sunlit_detect_params *params);

/* One detected source, as a parallel light. Illuminances use the map's
 * nits_per_unit at detection time. */
typedef struct sunlit_source {
    size_t size; /* sizeof(sunlit_source), set by its _init */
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
    /* 1: the source looks clipped: at least two of its pixels sit at the
     * map's ceiling, they hold at least 40% of its energy, and its peak is
     * less than 1e4 times the sky around it (a real sun is 4e4-1e5 times
     * its sky). Its energy is then a lower bound. Never set on the sun of
     * a map with a known scale that carries at least half the IES clear-sky
     * direct normal illuminance for its elevation: a clamp loses far more. */
    int clipped;
    /* Fields appended after the first release. */
    /* Angular radius of what casts the shadow, degrees: the sun's true
     * 0.2666 deg when the source is the sun (is_sun), otherwise the radius of
     * the source's measured core, the disc with the solid angle of the
     * region's pixels whose luminance excess over the fill is at least half
     * the region's peak excess (its full width at half maximum). A lamp
     * standing in for the source takes this radius and the whole region's
     * energy (irradiance_rgb). */
    double disc_radius_deg;
    /* Angular radius of the disc with the solid angle of the region the
     * energy was gathered from (angular_radius_deg is its deprecated alias,
     * kept for one release). */
    double region_radius_deg;
    /* 1: this source is taken as the sun: the brightest source above the
     * horizon whose colour is plausible daylight. */
    int is_sun;
    /* 0: the source's colour is implausible for daylight or a lamp (a
     * corrupted file); corrections and lamps then use its luminance with a
     * daylight white (daylight_rgb) instead of irradiance_rgb's colour.
     * Plausible: irradiance_rgb's chromaticity within 0.05 of the Planckian
     * locus from 1000 to 20000 K in CIE 1960 (u, v) (|colour_duv| <= 0.05;
     * the locus by Krystek 1985; docs/detection.md). */
    int colour_plausible;
    /* The colour a lamp should take, normalised to luminance 1 (Rec.709
     * weights): the source's own chromaticity when colour_plausible, else
     * the Rec.709 white (1, 1, 1), which is CIE D65 daylight. */
    double daylight_rgb[3];
    /* Signed distance of irradiance_rgb's chromaticity from the Planckian
     * locus (1000-20000 K) in CIE 1960 (u, v), positive towards green (the
     * Duv of CIE 15:2004 / ANSI C78.377); 1 when the source has no
     * chromaticity (zero or negative luminance). */
    double colour_duv;
} sunlit_source;

/* Zero every field and set size (results: call before passing it). */
SUNLIT_API void sunlit_source_init(sunlit_source *value);

typedef struct sunlit_extraction sunlit_extraction;

/* Find the bright sources of the upper hemisphere of an equirectangular map
 * and decide the residual map (see sunlit_fill_mode). params may be NULL for
 * the defaults. *out receives a new extraction the caller destroys; it does
 * not refer to `map` afterwards. The extraction keeps the residual as the
 * changed pixels only: memory is about half a byte per map pixel during the
 * call and 20 bytes per region pixel after it. Maps that are not 2:1 are
 * accepted (and flagged by sunlit_analyze); maps narrower than 4 or shorter
 * than 2 pixels, and maps with no valid pixel (all NaN, Inf or of negative
 * luminance), are refused with SUNLIT_ERROR_INVALID_ARGUMENT. Pixels of
 * negative luminance within R of a seed (a lossy codec's ringing) join its
 * region: the residual gets the fill there and the source their signed
 * energy. */
SUNLIT_API sunlit_status sunlit_detect(const sunlit_image *map,
                                       const sunlit_detect_params *params,
                                       sunlit_extraction **out);

SUNLIT_API void sunlit_extraction_destroy(sunlit_extraction *extraction);

SUNLIT_API int sunlit_extraction_source_count(const sunlit_extraction *extraction);

/* Copy source `index` (0 = brightest by illuminance_normal_lx) to *out. */
SUNLIT_API sunlit_status sunlit_extraction_source(const sunlit_extraction *extraction,
                                                  int index, sunlit_source *out);

/* The residual map: a new image (the caller destroys it) equal to `map`,
 * the map that was detected, with every region's pixels replaced. */
SUNLIT_API sunlit_status sunlit_extraction_residual(const sunlit_extraction *extraction,
                                                    const sunlit_image *map, sunlit_image **out);

/* The same in place: turns `map` (the map that was detected) into the
 * residual, with no memory beyond it. The map's measured statistics are
 * dropped with its old pixels: later calls read the residual afresh. */
SUNLIT_API sunlit_status sunlit_extraction_apply(const sunlit_extraction *extraction,
                                                 sunlit_image *map);

/* Pixel indices (row * width + column) of source `index`'s region. Size
 * query first: with indices NULL, *count receives the number; otherwise up to
 * capacity indices are written and *count receives the number written. */
SUNLIT_API sunlit_status sunlit_extraction_region(const sunlit_extraction *extraction,
                                                  int index, int64_t *indices,
                                                  int64_t capacity, int64_t *count);

/* Rebuild the extraction a detection made, from what it saved, without
 * detecting again (a render farm detects once per job and its tasks
 * rebuild): `map`, the map that was detected, with the nits_per_unit it
 * had then; `params`, the detection's parameters (NULL = the defaults; the
 * fill mode decides the residual, radius_deg the overlay); its sources
 * (sunlit_extraction_source, brightest first) and each one's region
 * (sunlit_extraction_region): region_sizes[i] pixel indices for source i,
 * all of them one after another in region_pixels (pixel_count in all).
 * The residual is made from the map and the regions as sunlit_detect makes
 * it, so it equals the detection's bit for bit, and so do the sources
 * (copied), the regions (in the order given), the segment means and
 * everything built on them: sunlit_analyze, sunlit_environment_create,
 * the corrections. The sources are taken as given, after these checks:
 *   - source_count in [0, params.max_sources] (0: a detection that found
 *     nothing; the residual is the map); sources, region_sizes and
 *     region_pixels may be NULL only when they hold nothing; each element
 *     of `sources` set by sunlit_source_init (the first one's size is the
 *     stride);
 *   - region_sizes[i] >= 1 (a region holds its seed) and equal to
 *     sources[i].pixels; the sizes add up to pixel_count;
 *   - every index in [0, width * height), and none twice, within a region
 *     or across regions (regions are disjoint);
 *   - every field of every source a number (no NaN), all finite except the
 *     illuminances when the map's nits_per_unit made them overflow;
 *     direction of unit length (1e-9), elevation_deg in [-90, 90],
 *     azimuth_deg in [0, 360), radii in [0, 180], solid_angle_sr equal
 *     (1e-9 relative) to the solid angle of the region's pixels,
 *     illuminance_normal_lx the luminance of irradiance_rgb times the map's
 *     nits_per_unit (1e-12 relative: a map of another scale is refused),
 *     the flags 0 or 1, at most one is_sun, illuminance_normal_lx not
 *     increasing from one source to the next;
 *   - the map as sunlit_detect takes it: at least 4 x 2 pixels, at least
 *     one valid pixel.
 * Each failure is SUNLIT_ERROR_INVALID_ARGUMENT with a message naming the
 * source, the field or the index (SUNLIT_ERROR_OUT_OF_MEMORY when memory
 * runs out); *out is then left untouched. On success *out receives a new
 * extraction the caller destroys; it does not refer to the map or the
 * arrays afterwards. Memory: one byte per map pixel of the rows the
 * regions reach during the call, 20 bytes per region pixel after it.
 * Thread-safe; reads its inputs only. */
SUNLIT_API sunlit_status sunlit_extraction_create(const sunlit_image *map,
                                                  const sunlit_detect_params *params,
                                                  const sunlit_source *sources, int source_count,
                                                  const int64_t *region_sizes,
                                                  const int64_t *region_pixels,
                                                  int64_t pixel_count, sunlit_extraction **out);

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

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_DETECT_H */
