/*
 * warnings.c — names and sentences of the correction warnings
 * (sunlit_correction_warning), for reports.
 */
#include "correct.h"

#include <stddef.h>

static const sunlit__flag_text entries[] = {
    {SUNLIT_CORRECT_WARN_SUN_ABOVE_EXTRATERRESTRIAL, "sun_above_extraterrestrial",
     "the measured sun exceeds the extraterrestrial illuminance of its date (IES E_xn, at most "
     "~132 klx), which is impossible: the map's absolute scale is wrong, either its "
     "nits_per_unit (the file's metadata or the one given) or, in a reconstruction, the sky "
     "pixel that calibrates it is not open sky (a facade or foliage darker than the sky)"},
    {SUNLIT_CORRECT_WARN_CLIPPED_SUN, "clipped_sun",
     "the sun is clipped in the map: its measured energy is only a lower bound"},
    {SUNLIT_CORRECT_WARN_CLIPPED_NOT_SCALED_DOWN, "clipped_not_scaled_down",
     "the correction asked to scale a clipped sun down; it was kept (scale 1), since its true "
     "energy is more than the map holds"},
    {SUNLIT_CORRECT_WARN_POOR_SKY_FIT, "poor_sky_fit",
     "the CIE sky type fits the open sky poorly (RMS log error above 0.5), so the model's "
     "level at the sky pixel is uncertain by a factor of 1.6 or more"},
    {SUNLIT_CORRECT_WARN_SKY_PIXEL_NOT_OPEN, "sky_pixel_not_open",
     "the sky pixel is not open sky (textured, not sky-coloured or far from the fitted sky); "
     "a given pixel should be moved to open sky, and when the pixel was chosen automatically "
     "no candidate qualified and the best one was used"},
    {SUNLIT_CORRECT_WARN_SKY_OBSTRUCTED, "sky_obstructed",
     "less than half of the sky is open (walls or trees hide the rest), so the sky's measured "
     "illuminance is too low and a sun:sky target is unreliable there: it can be met without "
     "the sun being right"},
    {SUNLIT_CORRECT_WARN_CORRECTED_ABOVE_EXTRATERRESTRIAL, "corrected_above_extraterrestrial",
     "the compensated sun exceeds the extraterrestrial illuminance of its date: the target "
     "ratio cannot hold on this map"},
    {SUNLIT_CORRECT_WARN_UNCALIBRATED, "uncalibrated",
     "the map's nits_per_unit was assumed (1), so the lux are relative and the sun cannot be "
     "checked against the solar constant"},
    {SUNLIT_CORRECT_WARN_NOT_DAYLIGHT, "not_daylight",
     "the panorama is not daylight with a sun (a studio, an interior, a night, an overcast "
     "day or a twilight without a disc): its sources were left as measured unless the "
     "correction was forced"},
    {SUNLIT_CORRECT_WARN_NO_SUN_TARGET, "no_sun_target",
     "the best fitting CIE sky is overcast, under which the sun is legitimately weak: the "
     "fitted-sky target has no direct sun, so the sources were left as measured"},
    {SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY, "ratio_far_from_sky",
     "the target sun:sky ratio is more than 3 times away from the fitted sky's own ratio at "
     "the sun's elevation: the correction imposes a sky the map does not show"},
    {SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH, "sun_position_mismatch",
     "at the given place, date, time and HDRI azimuth the model sun is more than 5 deg from "
     "the detected one: one of them is wrong, or the fit moved the time or the azimuth"},
};

#define ENTRY_COUNT (sizeof entries / sizeof entries[0])

const char *sunlit_correction_warning_name(sunlit_correction_warning warning)
{
    return sunlit__flag_text_of(entries, ENTRY_COUNT, warning, 0);
}

const char *sunlit_correction_warning_text(sunlit_correction_warning warning)
{
    return sunlit__flag_text_of(entries, ENTRY_COUNT, warning, 1);
}
