/*
 * equirect_filter.h — Cycles' image interpolation over an equirectangular
 * panorama: which pixels a lookup reads and with what weights, and the
 * footprint a pixel's value spreads over. Internal, pure.
 *
 * Coordinates are continuous pixel positions: x = u * width across the
 * columns, y = v * height down the rows (v = 0 the top edge, as
 * sunlit_equirect_uv), pixel (r, c) covering [c, c + 1) x [r, r + 1), its
 * centre at (c + 1/2, r + 1/2). Both axes wrap periodically, as Cycles'
 * Environment Texture does: its image is read with EXTENSION_REPEAT
 * (scene/shader_nodes.cpp, EnvironmentTextureNode; the wrap of
 * kernel/device/cpu/image.h), so u is seamless across the back and,
 * within half a pixel of a pole, the top row blends with the bottom row
 * (what Cycles shows there; a sliver of 1/(2 height) of the polar cap).
 */
#ifndef SUNLIT_ENVIRONMENT_EQUIRECT_FILTER_H
#define SUNLIT_ENVIRONMENT_EQUIRECT_FILTER_H

#include "sunlit.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The taps of one lookup: count x count pixels, columns[i] with weight
 * column_weight[i], rows[j] with row_weight[j]; the value is the sum of
 * column_weight[i] row_weight[j] pixel(rows[j], columns[i]). Weights are
 * >= 0 and sum to 1 on each axis, so a map of pixels >= 0 interpolates
 * to >= 0 and a constant map to the constant. */
typedef struct sunlit__equirect_taps {
    int count; /* 1 closest, 2 linear, 4 cubic */
    int columns[4], rows[4];
    float column_weight[4], row_weight[4];
} sunlit__equirect_taps;

/* The taps of a lookup at (x, y) (any finite values; wrapped) under
 * `interpolation` (Smart reads as Cubic, as Cycles' CPU kernel does). */
void sunlit__equirect_taps_at(sunlit_texture_interpolation interpolation, int width, int height,
                              double x, double y, sunlit__equirect_taps *taps);

/* The continuous pixel position of an image-frame direction (non-zero,
 * finite): x = u * width, y = v * height of sunlit_equirect_uv, in float
 * for the tracer. */
void sunlit__equirect_position_f(int width, int height, float x_dir, float y_dir, float z_dir,
                                 float *x, float *y);

/* The footprint of a pixel under `interpolation`: the weight with which
 * pixel k away (|k| <= *radius) contributes to the integral of the
 * interpolated map over a pixel, per axis (separable). kernel has
 * 2 * radius + 1 entries, all > 0 inside the radius, summing to 1. */
void sunlit__equirect_footprint(sunlit_texture_interpolation interpolation, int *radius,
                                double kernel[5]);

#ifdef __cplusplus
}
#endif

#endif
