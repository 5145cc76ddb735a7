/*
 * names.c — names and sentences of the scene kinds and of the evidence a
 * classification rests on (sunlit_scene_kind, sunlit_scene_evidence), for
 * reports, JSON and the add-on's panel.
 */
#include "classify.h"

#include <stddef.h>

static const char *const kind_names[SUNLIT_SCENE_KIND_COUNT] = {
    "daylight_sun", "daylight_no_sun", "twilight", "night", "interior", "studio"};

const char *sunlit_scene_kind_name(sunlit_scene_kind kind)
{
    return (int)kind >= 0 && (int)kind < SUNLIT_SCENE_KIND_COUNT ? kind_names[kind] : NULL;
}

static const sunlit__flag_text entries[] = {
    {SUNLIT_EVIDENCE_SOLAR_DISC, "solar_disc",
     "the brightest source is a solar disc: a core no wider than 1.5 deg in radius (or "
     "clipped) at least 30 times brighter than the sky 5-10 deg around it"},
    {SUNLIT_EVIDENCE_NO_SOLAR_DISC, "no_solar_disc",
     "no source is a solar disc (none at all, or an aureole, a bright cloud or a lamp wider "
     "than the sun's blur)"},
    {SUNLIT_EVIDENCE_OPEN_SKY, "open_sky",
     "at least a quarter of the sky from 5 to 88 deg is open sky (smooth, sky-coloured and "
     "within a factor of 2 of the best fitting CIE sky)"},
    {SUNLIT_EVIDENCE_LITTLE_OPEN_SKY, "little_open_sky",
     "less than a quarter of the sky from 5 to 88 deg is open sky (a ceiling, a studio's "
     "black, dense foliage)"},
    {SUNLIT_EVIDENCE_COMPARABLE_SOURCES, "comparable_sources",
     "several sources of comparable power (the second carries a tenth of the first's light "
     "or more), where a daylight sun outshines every other source a hundredfold"},
    {SUNLIT_EVIDENCE_DARK_SURROUND, "dark_surround",
     "the upper hemisphere is darker than the lower outside the sources, which carry most of "
     "the light from above: lamps over a dark surround and a lit floor"},
    {SUNLIT_EVIDENCE_LOW_SUN, "low_sun", "the solar disc's centre is below 5 deg of elevation"},
    {SUNLIT_EVIDENCE_DARK_SKY, "dark_sky",
     "the calibrated sky is darker than 1 cd/m^2 (a twilight sky is brighter)"},
    {SUNLIT_EVIDENCE_DAYLIGHT_LEVEL, "daylight_level",
     "the calibrated sky is brighter than 200 cd/m^2, a daylight level"},
    {SUNLIT_EVIDENCE_LAMPS_AT_HORIZON, "lamps_at_horizon",
     "every source lies within 15 deg of the horizon (street lamps, a town's lights)"},
    {SUNLIT_EVIDENCE_DAYLIGHT_SKY_COLOUR, "daylight_sky_colour",
     "the upper hemisphere's mean colour lies within 0.02 of the CIE daylight locus "
     "(4000-25000 K, CIE 15:2004)"},
    {SUNLIT_EVIDENCE_SKY_COLOUR_NOT_DAYLIGHT, "sky_colour_not_daylight",
     "the upper hemisphere's mean colour is not daylight's (warm walls, a lamp-lit or "
     "sodium-lit sky)"},
    {SUNLIT_EVIDENCE_SUN_COLOUR_FITS_ELEVATION, "sun_colour_fits_elevation",
     "the sun candidate's colour is that of the direct sun at its elevation (within 120 "
     "mired of a clear atmosphere's, on the Planckian locus)"},
    {SUNLIT_EVIDENCE_LAMP_COLOUR, "lamp_colour",
     "the sun candidate's colour is not the direct sun's at its elevation (too warm or too "
     "cold for its air mass, or off the Planckian locus as LEDs and discharge lamps are)"},
    {SUNLIT_EVIDENCE_OVERCAST_SKY, "overcast_sky",
     "the best fitting CIE sky is an overcast type (1-5)"},
    {SUNLIT_EVIDENCE_SUNNY_SKY, "sunny_sky",
     "the best fitting CIE sky is a clear or partly cloudy type (6-15)"},
    {SUNLIT_EVIDENCE_SOURCES_OUTSHINE_SKY, "sources_outshine_sky",
     "the sources outshine the sky more than 3 times as much as the IES clear sky's sun "
     "does at the candidate's elevation, which no sun can"},
    {SUNLIT_EVIDENCE_CONCENTRATED_LIGHT, "concentrated_light",
     "the brightest 5% of the upper hemisphere carries more than 65% of its light over a "
     "surround whose median is under a tenth of its mean: bright panels (softboxes) over a "
     "dark surround, not a sky"},
};

#define ENTRY_COUNT (sizeof entries / sizeof entries[0])

const char *sunlit_scene_evidence_name(sunlit_scene_evidence evidence)
{
    return sunlit__flag_text_of(entries, ENTRY_COUNT, evidence, 0);
}

const char *sunlit_scene_evidence_text(sunlit_scene_evidence evidence)
{
    return sunlit__flag_text_of(entries, ENTRY_COUNT, evidence, 1);
}
