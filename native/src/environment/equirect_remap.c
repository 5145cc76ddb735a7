/*
 * equirect_remap.c — a panorama resampled into the world frame through a
 * general (non-rigid) Mapping node (sunlit.h, sunlit_equirect_remap).
 *
 * Blender's Environment Texture looks a world direction d up at the image
 * direction normalize(M d + L), M and L the Mapping node's linear part and
 * offset (Cycles kernel/svm/mapping_util.h, svm_mapping; the texture
 * normalises its vector, kernel/svm/image.h). When M is not a positive
 * multiple of a rotation, or L is not 0, the panorama seen in world
 * directions is a warp no rotation of the map gives; resampling it at the
 * world directions of a panorama (of the map's size or finer) makes it a
 * map in the world frame (identity rotation), on which detection, the extraction and
 * the sampler then work as on any map, consistent with what Cycles shows
 * to within the resampling (docs/rendering.md, "The environment").
 */
#include "equirect_filter.h"

#include "../core/core.h"
#include "../image/image.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

sunlit_status sunlit_equirect_remap(const sunlit_image *map, const double linear[9],
                                    const double offset[3],
                                    sunlit_texture_interpolation interpolation_kind,
                                    int out_width, int out_height, sunlit_image **out)
{
    /* Read as the int a caller (or a binding) may have passed: an enum
     * parameter can hold any value of its size. */
    int interpolation = (int)interpolation_kind;
    const char *fn = "sunlit_equirect_remap";
    if (!map || !linear || !offset || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !map ? "map" : !linear ? "linear" : !offset ? "offset" : "out");
    for (int k = 0; k < 9; ++k)
        if (!isfinite(linear[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: linear[%d] is %g, expected a finite value", fn, k,
                                linear[k]);
    for (int k = 0; k < 3; ++k)
        if (!isfinite(offset[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: offset[%d] is %g, expected a finite value", fn, k,
                                offset[k]);
    if (interpolation < SUNLIT_INTERPOLATION_LINEAR || interpolation > SUNLIT_INTERPOLATION_SMART)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: interpolation is %d, expected a sunlit_texture_interpolation "
                            "(0 Linear, 1 Closest, 2 Cubic, 3 Smart)",
                            fn, interpolation);
    if (out_width < 0 || out_height < 0 || (out_width == 0) != (out_height == 0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the result's size is %d x %d, expected both > 0 or both 0 "
                            "(the map's)", fn, out_width, out_height);
    int w = map->width, h = map->height;
    int ow = out_width > 0 ? out_width : w, oh = out_height > 0 ? out_height : h;
    if ((int64_t)ow * oh > ((int64_t)1 << 31))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the result's size %d x %d is over 2^31 pixels", fn, ow, oh);
    size_t n = (size_t)w * h, out_n = (size_t)ow * oh;
    /* The source under the validity rule (image.h), as the environment
     * reads every map: invalid pixels black, negative channels 0. */
    float *valid = sunlit__alloc_table(n * 3, sizeof(float), "remap source");
    float *rgb = sunlit__alloc_table(out_n * 3, sizeof(float), "remap result");
    if (!valid || !rgb) {
        free(valid);
        free(rgb);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < n; ++i)
        sunlit__valid_rgb(map->rgb + 3 * i, valid + 3 * i);
    sunlit_texture_interpolation mode = (sunlit_texture_interpolation)interpolation;
    for (int r = 0; r < oh; ++r)
        for (int c = 0; c < ow; ++c) {
            double d[3], q[3];
            sunlit_equirect_direction((c + 0.5) / ow, (r + 0.5) / oh, d);
            for (int i = 0; i < 3; ++i)
                q[i] = linear[3 * i] * d[0] + linear[3 * i + 1] * d[1] +
                       linear[3 * i + 2] * d[2] + offset[i];
            double x, y;
            if (q[0] == 0.0 && q[1] == 0.0 && q[2] == 0.0) {
                /* Cycles gives a zero vector the (u, v) of (0, 0) (Blender's
                 * v = 0 the bottom edge: direction_to_equirectangular_range),
                 * our v = 1; Closest then reads the bottom row's first
                 * pixel, whose centre is half a pixel up. */
                x = 0.0;
                y = mode == SUNLIT_INTERPOLATION_CLOSEST ? h - 0.5 : (double)h;
            } else {
                double u, v;
                sunlit_equirect_uv(q, &u, &v);
                x = u * w;
                y = v * h;
            }
            sunlit__equirect_taps taps;
            sunlit__equirect_taps_at(mode, w, h, x, y, &taps);
            double sum[3] = {0.0, 0.0, 0.0};
            for (int j = 0; j < taps.count; ++j)
                for (int i = 0; i < taps.count; ++i) {
                    double weight = (double)taps.row_weight[j] * taps.column_weight[i];
                    const float *p = valid + 3 * ((size_t)taps.rows[j] * w + taps.columns[i]);
                    for (int k = 0; k < 3; ++k)
                        sum[k] += weight * p[k];
                }
            float *o = rgb + 3 * ((size_t)r * ow + c);
            for (int k = 0; k < 3; ++k)
                o[k] = (float)sum[k];
        }
    free(valid);
    sunlit_image *result = NULL;
    sunlit_status status = sunlit_image_create(ow, oh, rgb, &result);
    free(rgb);
    if (status != SUNLIT_OK)
        return status;
    result->nits_per_unit = map->nits_per_unit;
    result->nits_source = map->nits_source;
    *out = result;
    return SUNLIT_OK;
}
