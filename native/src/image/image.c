/*
 * image.c — the image handle: creation, copies, accessors, nits_per_unit.
 */
#include "image.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

sunlit_status sunlit__image_new(int width, int height, sunlit_image **out)
{
    if (width <= 0 || height <= 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "image size %d x %d: both must be at least 1", width, height);
    sunlit_image *image = calloc(1, sizeof *image);
    if (!image)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "out of memory for an image handle");
    size_t pixels = (size_t)width * (size_t)height;
    image->rgb = sunlit__alloc_array(pixels, 3 * sizeof(float), "image pixels");
    if (!image->rgb) {
        free(image);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    image->width = width;
    image->height = height;
    image->nits_per_unit = 1.0;
    image->nits_source = SUNLIT_NITS_DEFAULT;
    sunlit_image_file_info_init(&image->file);
    image->file.display_width = image->file.data_width = width;
    image->file.display_height = image->file.data_height = height;
    *out = image;
    return SUNLIT_OK;
}

sunlit_status sunlit_image_create(int width, int height, const float *rgb, sunlit_image **out)
{
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_image_create: out is NULL");
    sunlit_image *image = NULL;
    sunlit_status status = sunlit__image_new(width, height, &image);
    if (status != SUNLIT_OK)
        return status;
    size_t bytes = (size_t)width * (size_t)height * 3 * sizeof(float);
    if (!rgb) {
        memset(image->rgb, 0, bytes);
        *out = image;
        return SUNLIT_OK;
    }
    /* The statistics are gathered as the pixels are copied, a band of rows
     * at a time while it is in cache (stats.c). Without memory for them the
     * image is still made, uncached. */
    sunlit__image_stats stats;
    int measured = sunlit__image_stats_begin(&stats, width, height) == SUNLIT_OK;
    const size_t row_floats = (size_t)width * 3;
    const int band = 16;
    for (int top = 0; top < height; top += band) {
        int end = top + band < height ? top + band : height;
        memcpy(image->rgb + (size_t)top * row_floats, rgb + (size_t)top * row_floats,
               (size_t)(end - top) * row_floats * sizeof(float));
        if (measured)
            sunlit__image_stats_add_rows(&stats, image->rgb, top, end);
    }
    if (measured)
        sunlit__image_stats_adopt(image, &stats);
    *out = image;
    return SUNLIT_OK;
}

sunlit_status sunlit_image_clone(const sunlit_image *src, sunlit_image **out)
{
    if (!src || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_image_clone: NULL argument");
    sunlit_image *image = NULL;
    sunlit_status status = sunlit_image_create(src->width, src->height, src->rgb, &image);
    if (status != SUNLIT_OK)
        return status;
    image->nits_per_unit = src->nits_per_unit;
    image->nits_source = src->nits_source;
    image->file = src->file;
    /* The pixels are the same: so are their statistics (a copy, or none
     * without memory for it; the clone is still whole). */
    sunlit__image_stats_invalidate(image);
    if (sunlit__image_stats_copy(image, src) != SUNLIT_OK)
        sunlit__image_stats_invalidate(image);
    *out = image;
    return SUNLIT_OK;
}

void sunlit_image_destroy(sunlit_image *image)
{
    if (!image)
        return;
    free(image->rgb);
    sunlit__image_stats_release(&image->stats);
    free(image);
}

int sunlit_image_width(const sunlit_image *image)
{
    return image ? image->width : 0;
}

int sunlit_image_height(const sunlit_image *image)
{
    return image ? image->height : 0;
}

const float *sunlit_image_pixels(const sunlit_image *image)
{
    return image ? image->rgb : NULL;
}

float *sunlit_image_pixels_mutable(sunlit_image *image)
{
    if (!image)
        return NULL;
    /* The caller may write through this pointer at any later time, unseen:
     * from now on every call measures the pixels afresh. */
    image->pixels_exposed = 1;
    sunlit__image_stats_invalidate(image);
    return image->rgb;
}

double sunlit_image_nits_per_unit(const sunlit_image *image, sunlit_nits_source *source)
{
    if (!image) {
        if (source)
            *source = SUNLIT_NITS_DEFAULT;
        return 1.0;
    }
    if (source)
        *source = image->nits_source;
    return image->nits_per_unit;
}

sunlit_status sunlit_image_set_nits_per_unit(sunlit_image *image, double nits_per_unit)
{
    if (!image)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_image_set_nits_per_unit: image is NULL");
    if (!(isfinite(nits_per_unit) && nits_per_unit > 0.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "nits_per_unit %g: must be finite and greater than 0", nits_per_unit);
    image->nits_per_unit = nits_per_unit;
    image->nits_source = SUNLIT_NITS_CALLER;
    return SUNLIT_OK;
}

void sunlit_image_file_info_init(sunlit_image_file_info *info)
{
    if (!info)
        return;
    memset(info, 0, sizeof *info);
    info->size = sizeof *info;
    info->bits_per_channel = 32;
}

sunlit_status sunlit_image_get_file_info(const sunlit_image *image, sunlit_image_file_info *info)
{
    if (!image || !info)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_image_get_file_info: NULL argument");
    /* Embree's byteSize idiom: a caller compiled against an older, shorter
     * struct gets the fields it knows. */
    size_t size = info->size;
    if (size < sizeof info->size || size > sizeof *info)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_image_get_file_info: info.size is %zu, expected at most "
                            "%zu (call sunlit_image_file_info_init first)",
                            size, sizeof *info);
    memcpy(info, &image->file, size);
    info->size = size;
    return SUNLIT_OK;
}
