/*
 * filter.h — the pixel filter (internal): Blackman-Harris, importance
 * sampled (Cycles' filter table): a sample's offset from its pixel's
 * centre is drawn from the filter itself, so every sample counts with
 * weight 1 in its own pixel only and pixels stay independent (what makes
 * the per-pixel variance honest and a border render exact).
 */
#ifndef SUNLIT_RENDER_FILTER_H
#define SUNLIT_RENDER_FILTER_H

#include "../core/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Entries of the tabulated inverse CDF (Cycles uses 1024 too). */
#define SUNLIT__FILTER_TABLE_SIZE 1024

typedef struct sunlit__filter {
    double width_px;  /* the user's width, pixels */
    double radius_px; /* the support is [-radius, radius] on each axis */
    float inverse_cdf[SUNLIT__FILTER_TABLE_SIZE]; /* offsets, pixels, at u = i / (size - 1) */
} sunlit__filter;

/* Build the table for a width in pixels (finite, > 0; checked by the
 * caller). */
void sunlit__filter_prepare(sunlit__filter *filter, double width_px);

/* The offset from the pixel centre, in pixels, for u in [0, 1): one axis;
 * the 2-D filter is the product of two (separable). */
float sunlit__filter_sample(const sunlit__filter *filter, float u);

/* The 1-D density the samples follow, normalised over [-radius, radius],
 * and its CDF (for the tests). */
double sunlit__filter_density(double width_px, double offset_px);
double sunlit__filter_cdf(double width_px, double offset_px);

#ifdef __cplusplus
}
#endif

#endif
