/*
 * sunlit_classify.h — what kind of panorama a map is (module classify):
 * daylight with a sun, daylight without one, twilight, night, an interior
 * or a studio, from measurements of the map and its extraction, with the
 * evidence behind the verdict. The corrections (sunlit_correct.h) follow it.
 *
 * Ownership: plain data in the caller's struct; the image and the
 * extraction are only read.
 *
 * Units: angles in degrees, colour temperatures in kelvin, luminance in
 * cd/m^2; confidences and fractions in [0, 1].
 */
#ifndef SUNLIT_CLASSIFY_H
#define SUNLIT_CLASSIFY_H

#include "sunlit_detect.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- what kind of panorama it is (module classify) ---- */

/* The paper's corrections (section 4) assume an outdoor daylight panorama
 * whose brightest source is the sun. Studios, interiors, night scenes and
 * sunsets break that premise: their brightest source is a lamp, or a sun
 * whose weakness is real. The classification tells them apart from the
 * measurements below (docs/correction.md, "What kind of panorama"), and the
 * corrections follow it. Values are pinned. */
typedef enum sunlit_scene_kind {
    SUNLIT_SCENE_DAYLIGHT_SUN = 0,    /* a sun in an open daylight sky */
    SUNLIT_SCENE_DAYLIGHT_NO_SUN = 1, /* overcast, or the sun hidden or out of the map */
    SUNLIT_SCENE_TWILIGHT = 2,        /* the sun's centre below 5 deg, the sky still bright */
    SUNLIT_SCENE_NIGHT = 3,           /* a dark sky, lamps */
    SUNLIT_SCENE_INTERIOR = 4,        /* a room: sky, if any, only through windows */
    SUNLIT_SCENE_STUDIO = 5           /* lamps and softboxes over a dark surround */
} sunlit_scene_kind;
#define SUNLIT_SCENE_KIND_COUNT 6

/* "daylight_sun", "daylight_no_sun", "twilight", "night", "interior",
 * "studio"; NULL for an unknown value. Static storage, thread-safe. */
SUNLIT_API const char *sunlit_scene_kind_name(sunlit_scene_kind kind);

/* The evidence a classification rests on (sunlit_scene_class.evidence):
 * each flag is one measured fact that passed its threshold; the fields of
 * sunlit_scene_class hold the figures. Values are pinned. */
typedef enum sunlit_scene_evidence {
    /* The sun candidate is a solar disc: unclipped with a core (full width
     * at half maximum) no wider than 1.5 deg in radius, or clipped, and at
     * least 30 times the median of the sky 5-10 deg around it. */
    SUNLIT_EVIDENCE_SOLAR_DISC = 1 << 0,
    /* No source, or none that is a solar disc (an aureole, a bright cloud,
     * a lamp wider than the sun's blur). */
    SUNLIT_EVIDENCE_NO_SOLAR_DISC = 1 << 1,
    /* At least 25% of the sky from 5 to 88 deg is open sky (smooth,
     * sky-coloured, within a factor of 2 of the best fitting CIE sky). */
    SUNLIT_EVIDENCE_OPEN_SKY = 1 << 2,
    /* Less than 25% is (a ceiling, a studio's black, dense foliage). */
    SUNLIT_EVIDENCE_LITTLE_OPEN_SKY = 1 << 3,
    /* Several sources of comparable power: the second carries at least a
     * tenth of the first's normal illuminance. The sun outshines every
     * other source of a daylight map a hundredfold. */
    SUNLIT_EVIDENCE_COMPARABLE_SOURCES = 1 << 4,
    /* The upper hemisphere outside the sources is darker than the lower
     * (a studio's black above a lit floor) while the sources carry most of
     * the light from above. */
    SUNLIT_EVIDENCE_DARK_SURROUND = 1 << 5,
    /* The solar disc's centre is below 5 deg of elevation. */
    SUNLIT_EVIDENCE_LOW_SUN = 1 << 6,
    /* A calibrated map whose sky (the median of the upper hemisphere
     * outside the sources) is below 1 cd/m^2: night. */
    SUNLIT_EVIDENCE_DARK_SKY = 1 << 7,
    /* A calibrated map whose sky is above 200 cd/m^2: daylight (a sunset
     * sky is a few thousand, an overcast day's ten thousand). */
    SUNLIT_EVIDENCE_DAYLIGHT_LEVEL = 1 << 8,
    /* Every source lies within 15 deg of the horizon (street lamps, the
     * lights of a town) and the sky holds no solar disc. */
    SUNLIT_EVIDENCE_LAMPS_AT_HORIZON = 1 << 9,
    /* The sky's mean colour is daylight: within 0.02 of the CIE daylight
     * locus in CIE 1960 (u, v), 4000-25000 K (CIE 15:2004). */
    SUNLIT_EVIDENCE_DAYLIGHT_SKY_COLOUR = 1 << 10,
    /* It is not (a room's warm walls, a sodium-lit night sky). */
    SUNLIT_EVIDENCE_SKY_COLOUR_NOT_DAYLIGHT = 1 << 11,
    /* The sun candidate's colour is that of the direct sun at its
     * elevation (a Planckian colour whose reciprocal temperature is within
     * 120 mired of the clear-sky model's), so air mass may have reddened
     * it as measured. */
    SUNLIT_EVIDENCE_SUN_COLOUR_FITS_ELEVATION = 1 << 12,
    /* The brightest source's colour is a lamp's and not the sun's at its
     * elevation: warm (2700-5000 K) high in the sky, or off the Planckian
     * locus by more than 0.012 (LEDs, discharge lamps). */
    SUNLIT_EVIDENCE_LAMP_COLOUR = 1 << 13,
    /* The best fitting CIE sky is an overcast type (1-5). */
    SUNLIT_EVIDENCE_OVERCAST_SKY = 1 << 14,
    /* The best fitting CIE sky is a clear or partly cloudy type (6-15). */
    SUNLIT_EVIDENCE_SUNNY_SKY = 1 << 15,
    /* The sources give more than 3 times the horizontal illuminance, over
     * the sky's, that the IES clear sky's sun gives at the candidate's
     * elevation: no sun outshines its sky that much (the clearest sky has
     * the highest ratio), lamps over a dark surround do. */
    SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY = 1 << 16,
    /* The light from above comes from a few bright patches over a dark
     * surround that detection did not take as sources (softboxes wider than
     * its R): the brightest 5% of the upper hemisphere's solid angle carries
     * more than 65% of its light and the hemisphere's median is under a
     * tenth of its mean. A sky's brightest 5% carry 7-35%. */
    SUNLIT_EVIDENCE_CONCENTRATED_LIGHT = 1 << 17
} sunlit_scene_evidence;

/* "solar_disc", "no_solar_disc", "open_sky", "little_open_sky",
 * "comparable_sources", "dark_surround", "low_sun", "dark_sky",
 * "daylight_level", "lamps_at_horizon", "daylight_sky_colour",
 * "sky_colour_not_daylight", "sun_colour_fits_elevation", "lamp_colour",
 * "overcast_sky", "sunny_sky", "sources_outshine_sky", "concentrated_light";
 * NULL for anything but one flag. Static
 * storage, thread-safe. */
SUNLIT_API const char *sunlit_scene_evidence_name(sunlit_scene_evidence evidence);
/* One sentence saying what the flag measured. NULL as above. */
SUNLIT_API const char *sunlit_scene_evidence_text(sunlit_scene_evidence evidence);

typedef struct sunlit_scene_class {
    size_t size; /* sizeof(sunlit_scene_class), set by its _init */
    sunlit_scene_kind kind;
    /* 0.5..1: how clearly the deciding measurements passed their
     * thresholds (1 far past every one, 0.5 on a threshold). */
    double confidence;
    unsigned evidence; /* sunlit_scene_evidence flags that were measured true */
    /* The sun candidate: the source detection marked is_sun, else the
     * brightest above the horizon; -1 when there is none. The figures
     * below are 0 without one. */
    int sun_index;
    double sun_elevation_deg;    /* panorama frame */
    /* Radius of the disc with the solid angle of the candidate's pixels at
     * least half its peak excess over the fill (its full width at half
     * maximum), degrees: the sun's 0.27 deg blurred by the lens to about a
     * degree; a ceiling lamp or a softbox is wider. */
    double sun_core_radius_deg;
    /* Its peak luminance over the median of the map 5-10 deg from its
     * centre (outside every source): 1e3-1e5 for a real sun, a few for an
     * aureole or a bright cloud. */
    double sun_contrast;
    int sun_clipped;
    /* Its correlated colour temperature (K, on the Planckian locus from
     * 1000 to 20000 K, CIE 15:2004 9.5) and signed distance Duv from it,
     * and the temperature of the direct sun at its elevation through a
     * clear atmosphere (a 5772 K black body attenuated by Rayleigh and
     * aerosol extinction over the Kasten-Young air mass; 0 below the
     * horizon). */
    double sun_cct_k, sun_duv, sun_expected_cct_k;
    /* The second brightest source's normal illuminance over the first's,
     * 0..1 (0 with fewer than two sources). */
    double second_source_share;
    /* Every source within 15 deg of the horizon (0 without sources). */
    int sources_near_horizon;
    /* Open-sky share of the sky from 5 to 88 deg (see
     * sunlit_compensation.open_sky_fraction), -1 when no CIE sky could be
     * fitted; the best fitting CIE type (0 when none) and its RMS log
     * error over the open sky. */
    double open_sky_fraction;
    int sky_cie_type;
    double sky_cie_rms_log_error;
    /* The luminance-weighted mean colour of the upper hemisphere outside
     * the sources: its correlated colour temperature (K) and its distance
     * from the CIE daylight locus (CIE 15:2004 eq. 3.3-3.4, 4000-25000 K)
     * in CIE 1960 (u, v). */
    double sky_cct_k, sky_daylight_distance;
    /* Mean luminance of the upper hemisphere (above 5 deg) over that of
     * the lower (below -5 deg), sources excluded. */
    double upper_lower_ratio;
    /* Median luminance of the upper hemisphere outside the sources (over
     * solid angle), cd/m^2 with the map's nits_per_unit; meaningful when
     * calibrated is 1 (the scale came from the file or the caller). */
    double sky_luminance_nits;
    int calibrated;
    /* The sources' share of the horizontal illuminance from above,
     * sources / (sources + residual sky), 0..1. */
    double sources_share;
    /* The share of the upper hemisphere's light (luminance times solid
     * angle above 5 deg, outside the sources) that its brightest 5% of
     * solid angle carries, 0..1, and the hemisphere's median luminance over
     * its mean (about 0.4-1.2 for a sky, under 0.1 for a dark surround). */
    double light_concentration;
    double median_over_mean;
} sunlit_scene_class;

/* Zero every field but sun_index and open_sky_fraction (-1: none), and set
 * size (results: call before passing it). */
SUNLIT_API void sunlit_scene_class_init(sunlit_scene_class *value);

/* Classify `map` from its extraction (sunlit_detect on the same map).
 * Fails with SUNLIT_ERROR_INVALID_ARGUMENT for NULL arguments, a map that
 * is not the one detected or has no valid pixel. About as costly as one
 * CIE type fit (sunlit_correct_fit_sky_type). Thread-safe; reads its
 * inputs only. */
SUNLIT_API sunlit_status sunlit_classify_scene(const sunlit_image *map,
                                               const sunlit_extraction *extraction,
                                               sunlit_scene_class *out);

#ifdef __cplusplus
}
#endif

#endif /* SUNLIT_CLASSIFY_H */
