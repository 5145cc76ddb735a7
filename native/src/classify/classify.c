/*
 * classify.c — what kind of panorama a map is: daylight with a sun,
 * daylight without one, twilight, night, an interior or a studio
 * (sunlit_classify_scene; docs/correction.md, "What kind of panorama").
 *
 * The paper's corrections (section 4) assume an outdoor daylight panorama
 * whose brightest source is the sun. The decision below turns the
 * measurements of measure.c into named evidence and takes the first rule
 * the evidence meets, in an order that puts the most decisive physics
 * first:
 *   1. a calibrated sky under 1 cd/m^2 is night, whatever else it holds;
 *   2. artificial light: several sources of comparable power (a daylight
 *      map's sun outshines any other source a hundredfold), or sources
 *      brighter against their sky than any sun can be at that elevation,
 *      or a dark surround over a lit floor with no solar disc: a studio (dark surround, or
 *      lamps carrying most of the light in a closed space), a night (every
 *      lamp at the horizon under an open sky), else an interior;
 *   3. a solar disc: twilight below 5 deg, else daylight with a sun;
 *   4. no disc: a studio when the light from above comes from a few bright
 *      patches over a dark surround (softboxes too wide to be sources), an
 *      interior when there is neither open sky nor a daylight sky colour,
 *      else daylight without a sun.
 * The thresholds are the sunlit_scene_evidence definitions in sunlit.h.
 */
#include "classify.h"

#include <math.h>
#include <string.h>

/* sunlit_scene_evidence's thresholds (sunlit.h states each with its
 * reason). */
#define DISC_MIN_CONTRAST 30.0
#define DISC_MAX_CORE_RADIUS_DEG 1.5
#define OPEN_SKY_MIN_FRACTION 0.25
#define COMPARABLE_MIN_SHARE 0.1
#define SURROUND_MAX_UPPER_LOWER 1.0
#define SURROUND_MIN_SOURCES_SHARE 0.5
#define STUDIO_MIN_SOURCES_SHARE 0.75
#define NIGHT_MIN_UPPER_LOWER 3.0
#define NIGHT_MAX_SKY_NITS 1.0
#define DAYLIGHT_MIN_SKY_NITS 200.0
#define LOW_SUN_MAX_ELEVATION_DEG 5.0
#define DAYLIGHT_LOCUS_MAX_DISTANCE 0.02
#define DAYLIGHT_LOCUS_MIN_K 4000.0
#define DAYLIGHT_LOCUS_MAX_K 25000.0
#define SUN_COLOUR_MAX_MIRED 120.0
#define SUN_COLOUR_MAX_DUV 0.012
#define OUTSHINE_FACTOR 3.0
#define CONCENTRATED_MIN_SHARE 0.65
#define CONCENTRATED_MAX_MEDIAN_OVER_MEAN 0.1

/* How clearly a measured value passed its threshold, 0.5 (on it) to 1:
 * 0.5 + 0.5 tanh(distance / scale), with the distance in ln units for
 * ratios (a factor of 3 past the threshold gives 0.88) or in the value's
 * own units otherwise. */
static double clarity_ratio(double value, double threshold)
{
    if (!(value > 0.0))
        return 1.0; /* 0 or nothing measured: as far below as can be */
    if (!isfinite(value))
        return 1.0;
    return 0.5 + 0.5 * tanh(fabs(log(value / threshold)) / log(3.0));
}

static double clarity_linear(double value, double threshold, double scale)
{
    return 0.5 + 0.5 * tanh(fabs(value - threshold) / scale);
}

typedef struct decision {
    sunlit_scene_kind kind;
    double confidence;
} decision;

/* The deciding measurement's clarity lowers the decision's confidence to
 * its own when smaller: a decision is as clear as its least clear step. */
static void rests_on(decision *d, double clarity)
{
    if (clarity < d->confidence)
        d->confidence = clarity;
}

static unsigned evidence_of(const sunlit__scene_figures *f)
{
    const sunlit_scene_class *c = &f->c;
    unsigned e = 0;
    int candidate = c->sun_index >= 0;
    int disc = candidate && c->sun_contrast >= DISC_MIN_CONTRAST &&
               (c->sun_clipped || c->sun_core_radius_deg <= DISC_MAX_CORE_RADIUS_DEG);
    e |= disc ? SUNLIT_EVIDENCE_SOLAR_DISC : SUNLIT_EVIDENCE_NO_SOLAR_DISC;
    e |= c->open_sky_fraction >= OPEN_SKY_MIN_FRACTION ? SUNLIT_EVIDENCE_OPEN_SKY
                                                       : SUNLIT_EVIDENCE_LITTLE_OPEN_SKY;
    if (c->second_source_share >= COMPARABLE_MIN_SHARE)
        e |= SUNLIT_EVIDENCE_COMPARABLE_SOURCES;
    if (c->upper_lower_ratio < SURROUND_MAX_UPPER_LOWER &&
        c->sources_share >= SURROUND_MIN_SOURCES_SHARE)
        e |= SUNLIT_EVIDENCE_DARK_SURROUND;
    if (disc && c->sun_elevation_deg < LOW_SUN_MAX_ELEVATION_DEG)
        e |= SUNLIT_EVIDENCE_LOW_SUN;
    if (c->calibrated && c->sky_luminance_nits < NIGHT_MAX_SKY_NITS)
        e |= SUNLIT_EVIDENCE_DARK_SKY;
    if (c->calibrated && c->sky_luminance_nits > DAYLIGHT_MIN_SKY_NITS)
        e |= SUNLIT_EVIDENCE_DAYLIGHT_LEVEL;
    if (c->sources_near_horizon)
        e |= SUNLIT_EVIDENCE_LAMPS_AT_HORIZON;
    e |= c->sky_daylight_distance <= DAYLIGHT_LOCUS_MAX_DISTANCE &&
                 c->sky_cct_k >= DAYLIGHT_LOCUS_MIN_K && c->sky_cct_k <= DAYLIGHT_LOCUS_MAX_K
             ? SUNLIT_EVIDENCE_DAYLIGHT_SKY_COLOUR
             : SUNLIT_EVIDENCE_SKY_COLOUR_NOT_DAYLIGHT;
    if (candidate && c->sun_cct_k > 0.0 && c->sun_expected_cct_k > 0.0) {
        double mired = fabs(1e6 / c->sun_cct_k - 1e6 / c->sun_expected_cct_k);
        e |= mired <= SUN_COLOUR_MAX_MIRED && fabs(c->sun_duv) <= SUN_COLOUR_MAX_DUV
                 ? SUNLIT_EVIDENCE_SUN_COLOUR_FITS_ELEVATION
                 : SUNLIT_EVIDENCE_LAMP_COLOUR;
    }
    if (c->sky_cie_type >= 1 && c->sky_cie_type <= 5)
        e |= SUNLIT_EVIDENCE_OVERCAST_SKY;
    else if (c->sky_cie_type >= 6)
        e |= SUNLIT_EVIDENCE_SUNNY_SKY;
    if (c->light_concentration > CONCENTRATED_MIN_SHARE &&
        c->median_over_mean < CONCENTRATED_MAX_MEDIAN_OVER_MEAN)
        e |= SUNLIT_EVIDENCE_CONCENTRATED_LIGHT;
    if (candidate && f->clear_sky_ratio > 0.0 &&
        !(f->sun_sky_ratio <= OUTSHINE_FACTOR * f->clear_sky_ratio))
        e |= SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY;
    return e;
}

static decision classify(const sunlit__scene_figures *f, unsigned e)
{
    const sunlit_scene_class *c = &f->c;
    decision d = {SUNLIT_SCENE_DAYLIGHT_NO_SUN, 1.0};
    double open = c->open_sky_fraction > 0.0 ? c->open_sky_fraction : 0.0;
    if (e & SUNLIT_EVIDENCE_DARK_SKY) {
        d.kind = SUNLIT_SCENE_NIGHT;
        rests_on(&d, clarity_ratio(c->sky_luminance_nits, NIGHT_MAX_SKY_NITS));
        return d;
    }
    /* A dark sky over a bright floor is a studio's only when no solar
     * disc lights the floor: a high sun over snow or concrete makes the
     * ground brighter than the sky too (0.6 under a CIE clear sky at 80 deg
     * over albedo 0.2, about 0.15 over snow). */
    unsigned artificial = SUNLIT_EVIDENCE_COMPARABLE_SOURCES |
                          SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY;
    if (!(e & SUNLIT_EVIDENCE_SOLAR_DISC))
        artificial |= SUNLIT_EVIDENCE_DARK_SURROUND;
    if (e & artificial) {
        /* The artificial light's clearest sign. */
        double sign = 0.5;
        if (e & SUNLIT_EVIDENCE_COMPARABLE_SOURCES)
            sign = fmax(sign, clarity_ratio(c->second_source_share, COMPARABLE_MIN_SHARE));
        if (e & SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY)
            sign = fmax(sign, clarity_ratio(f->sun_sky_ratio,
                                            OUTSHINE_FACTOR * f->clear_sky_ratio));
        if (e & SUNLIT_EVIDENCE_DARK_SURROUND)
            sign = fmax(sign, clarity_ratio(c->upper_lower_ratio, SURROUND_MAX_UPPER_LOWER));
        rests_on(&d, sign);
        if (e & SUNLIT_EVIDENCE_DARK_SURROUND) {
            /* A lit floor under a dark surround, lamps giving the light. */
            d.kind = SUNLIT_SCENE_STUDIO;
        } else if ((e & SUNLIT_EVIDENCE_LAMPS_AT_HORIZON) &&
                   ((e & SUNLIT_EVIDENCE_OPEN_SKY) ||
                    c->upper_lower_ratio >= NIGHT_MIN_UPPER_LOWER)) {
            d.kind = SUNLIT_SCENE_NIGHT;
            rests_on(&d, fmax(clarity_ratio(open, OPEN_SKY_MIN_FRACTION),
                              clarity_ratio(c->upper_lower_ratio, NIGHT_MIN_UPPER_LOWER)));
        } else if (c->sources_share >= STUDIO_MIN_SOURCES_SHARE &&
                   (e & SUNLIT_EVIDENCE_LITTLE_OPEN_SKY)) {
            d.kind = SUNLIT_SCENE_STUDIO;
            rests_on(&d, clarity_linear(c->sources_share, STUDIO_MIN_SOURCES_SHARE, 0.1));
        } else {
            d.kind = SUNLIT_SCENE_INTERIOR;
        }
        return d;
    }
    if (e & SUNLIT_EVIDENCE_SOLAR_DISC) {
        rests_on(&d, clarity_ratio(c->sun_contrast, DISC_MIN_CONTRAST));
        if (!c->sun_clipped)
            rests_on(&d, clarity_ratio(c->sun_core_radius_deg, DISC_MAX_CORE_RADIUS_DEG));
        d.kind = (e & SUNLIT_EVIDENCE_LOW_SUN) ? SUNLIT_SCENE_TWILIGHT : SUNLIT_SCENE_DAYLIGHT_SUN;
        rests_on(&d, clarity_linear(c->sun_elevation_deg, LOW_SUN_MAX_ELEVATION_DEG, 3.0));
        return d;
    }
    if (c->sun_index >= 0)
        rests_on(&d, clarity_ratio(c->sun_contrast, DISC_MIN_CONTRAST));
    if (e & SUNLIT_EVIDENCE_CONCENTRATED_LIGHT) {
        d.kind = SUNLIT_SCENE_STUDIO;
        rests_on(&d, fmin(clarity_linear(c->light_concentration, CONCENTRATED_MIN_SHARE, 0.1),
                          clarity_ratio(c->median_over_mean, CONCENTRATED_MAX_MEDIAN_OVER_MEAN)));
    } else if ((e & SUNLIT_EVIDENCE_LITTLE_OPEN_SKY) &&
               (e & SUNLIT_EVIDENCE_SKY_COLOUR_NOT_DAYLIGHT)) {
        d.kind = SUNLIT_SCENE_INTERIOR;
        rests_on(&d, clarity_ratio(open, OPEN_SKY_MIN_FRACTION));
    } else {
        d.kind = SUNLIT_SCENE_DAYLIGHT_NO_SUN;
    }
    return d;
}

sunlit_status sunlit_classify_scene(const sunlit_image *map, const sunlit_extraction *extraction,
                                    sunlit_scene_class *out)
{
    const char *function = "sunlit_classify_scene";
    if (!map || !extraction)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL map or extraction",
                            function);
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_scene_class, out, function);
    if (status != SUNLIT_OK)
        return status;
    sunlit__scene_figures figures;
    status = sunlit__scene_measure(map, extraction, &figures);
    if (status != SUNLIT_OK)
        return status;
    unsigned evidence = evidence_of(&figures);
    decision d = classify(&figures, evidence);
    figures.c.kind = d.kind;
    figures.c.confidence = d.confidence;
    figures.c.evidence = evidence;
    return SUNLIT__STRUCT_OUT(sunlit_scene_class, out, &figures.c, function);
}

void sunlit_scene_class_init(sunlit_scene_class *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
    value->sun_index = -1;
    value->open_sky_fraction = -1.0;
}
