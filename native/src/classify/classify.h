/*
 * classify.h — internal parts of the panorama classification (module
 * classify): the measurements (measure.c), the colour of the direct sun at
 * an elevation (sun_colour.c), and the decision (classify.c). Nothing here
 * is exported.
 */
#ifndef SUNLIT__CLASSIFY_H
#define SUNLIT__CLASSIFY_H

#include "../core/core.h"

/* What the decision reads: the public figures and a few more. */
typedef struct sunlit__scene_figures {
    sunlit_scene_class c;  /* kind, confidence and evidence not yet set */
    int source_count;
    /* The sources' horizontal illuminance over the residual sky's
     * (sunlit_analysis.sun_sky_ratio; +inf over a black sky), and the IES
     * clear-sky ratio at the candidate's elevation (0 at or below the
     * horizon or without a candidate). */
    double sun_sky_ratio;
    double clear_sky_ratio;
} sunlit__scene_figures;

/* Measure every figure of `map` and its extraction (sunlit.h,
 * sunlit_scene_class). SUNLIT_ERROR_INVALID_ARGUMENT for a map without a
 * valid pixel or not the one detected; SUNLIT_ERROR_OUT_OF_MEMORY. */
sunlit_status sunlit__scene_measure(const sunlit_image *map, const sunlit_extraction *extraction,
                                    sunlit__scene_figures *out);

/* The correlated colour temperature (K) of the direct sun at
 * elevation_deg through a clear atmosphere; 0 at or below the horizon. */
double sunlit__direct_sun_cct_k(double elevation_deg);

#endif
