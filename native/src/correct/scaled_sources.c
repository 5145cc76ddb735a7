/*
 * scaled_sources.c — the extraction's sources multiplied by a correction's
 * scale, for writing the corrected parallel lights, in a daylight colour
 * when their own is implausible.
 */
#include "correct.h"

#include <math.h>
#include <stdlib.h>

sunlit_status sunlit_correct_scaled_sources(const sunlit_extraction *extraction, double scale,
                                            sunlit_source *sources, int capacity, int *count)
{
    if (!extraction || !count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_scaled_sources: NULL extraction or count");
    if (!isfinite(scale) || scale < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_scaled_sources: scale %g must be finite and >= 0",
                            scale);
    int n = sunlit_extraction_source_count(extraction);
    if (!sources) {
        *count = n;
        return SUNLIT_OK;
    }
    if (capacity < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_correct_scaled_sources: capacity %d is negative", capacity);
    int written = n < capacity ? n : capacity;
    if (written == 0) {
        *count = 0;
        return SUNLIT_OK;
    }
    sunlit_source *scaled = sunlit__alloc_array((size_t)written, sizeof *scaled, "scaled sources");
    if (!scaled)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int i = 0; i < written; ++i) {
        sunlit_source s;
        sunlit_source_init(&s);
        sunlit_status status = sunlit_extraction_source(extraction, i, &s);
        if (status != SUNLIT_OK) {
            free(scaled);
            return status;
        }
        /* A source whose colour is not plausible daylight (a corrupted
         * file's blue "sun") keeps its luminance but takes the daylight
         * white detection chose for it (daylight_rgb, luminance 1). */
        double white = s.daylight_rgb[0] * 0.2126 + s.daylight_rgb[1] * 0.7152 +
                       s.daylight_rgb[2] * 0.0722;
        if (!s.colour_plausible && white > 0.0) {
            double y = sunlit__correct_source_luminance(&s);
            for (int c = 0; c < 3; ++c)
                s.irradiance_rgb[c] = y * s.daylight_rgb[c] / white;
        }
        for (int c = 0; c < 3; ++c)
            s.irradiance_rgb[c] *= scale;
        s.illuminance_normal_lx *= scale;
        s.illuminance_h_lx *= scale;
        s.peak_luminance *= scale;
        scaled[i] = s;
    }
    /* Each element's size set by sunlit_source_init; the first one's is
     * the caller's stride (core.h). */
    sunlit_status status = SUNLIT__STRUCT_OUT_ARRAY(sunlit_source, sources, scaled, written,
                                                    "sunlit_correct_scaled_sources");
    free(scaled);
    if (status == SUNLIT_OK)
        *count = written;
    return status;
}
