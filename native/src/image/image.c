/*
 * image.c — the image handle: creation, copies, accessors, nits_per_unit,
 * reference counting, and pixels from and to caller buffers.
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
    atomic_init(&image->references, 1);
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

void sunlit_image_retain(sunlit_image *image)
{
    if (image)
        atomic_fetch_add_explicit(&image->references, 1, memory_order_relaxed);
}

void sunlit_image_release(sunlit_image *image)
{
    if (!image)
        return;
    /* acq_rel: every holder's writes happen before the free (the usual
     * reference-count ordering; C11 7.17.7.5). */
    if (atomic_fetch_sub_explicit(&image->references, 1, memory_order_acq_rel) != 1)
        return;
    free(image->rgb);
    sunlit__image_stats_release(&image->stats);
    free(image);
}

void sunlit_image_destroy(sunlit_image *image)
{
    sunlit_image_release(image);
}

int sunlit_image_reference_count(const sunlit_image *image)
{
    return image ? atomic_load(&((sunlit_image *)image)->references) : 0;
}

/* ---- caller buffers ------------------------------------------------------- */

/* Bytes from the first float of row 0 to the end of the last row's pixels:
 * (height - 1) strides plus one packed row (the last row needs no padding). */
static sunlit_status buffer_layout(const char *fn, int width, int height, int channels,
                                   size_t row_stride_bytes, size_t *stride, size_t *bytes)
{
    if (width <= 0 || height <= 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: image size %d x %d: both must be at least 1", fn, width, height);
    size_t packed = (size_t)width * (size_t)channels * sizeof(float);
    size_t s = row_stride_bytes ? row_stride_bytes : packed;
    if (s < packed)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: row stride %zu bytes is shorter than a row of %d pixels x %d "
                            "channels (%zu bytes)",
                            fn, row_stride_bytes, width, channels, packed);
    if (s % sizeof(float) != 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: row stride %zu bytes is not a multiple of %zu (whole floats)", fn,
                            row_stride_bytes, sizeof(float));
    if ((size_t)(height - 1) > (SUNLIT__MAX_ALLOCATION - packed) / s)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %d rows of stride %zu bytes exceed the %zu GiB limit", fn, height,
                            s, SUNLIT__MAX_ALLOCATION >> 30);
    *stride = s;
    *bytes = (size_t)(height - 1) * s + packed;
    return SUNLIT_OK;
}

sunlit_status sunlit_image_create_from_buffer(int width, int height, int channels,
                                              size_t row_stride_bytes, int flip_vertical,
                                              const float *data, sunlit_image **out)
{
    const char *fn = "sunlit_image_create_from_buffer";
    if (!data || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !data ? "data" : "out");
    if (channels != 1 && channels != 3 && channels != 4)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %d channels, expected 1 (grey), 3 (RGB) or 4 (RGBA)", fn,
                            channels);
    size_t stride, bytes;
    sunlit_status status =
        buffer_layout(fn, width, height, channels, row_stride_bytes, &stride, &bytes);
    if (status != SUNLIT_OK)
        return status;
    sunlit_image *image = NULL;
    status = sunlit__image_new(width, height, &image);
    if (status != SUNLIT_OK)
        return status;
    const size_t step = stride / sizeof(float);
    for (int row = 0; row < height; ++row) {
        /* flip_vertical: the buffer's first row is the image's bottom row. */
        int source_row = flip_vertical ? height - 1 - row : row;
        const float *in = data + (size_t)source_row * step;
        float *to = image->rgb + (size_t)row * width * 3;
        if (channels == 3) {
            memcpy(to, in, (size_t)width * 3 * sizeof(float));
        } else if (channels == 4) {
            for (int i = 0; i < width; ++i) { /* alpha dropped */
                to[3 * i] = in[4 * i];
                to[3 * i + 1] = in[4 * i + 1];
                to[3 * i + 2] = in[4 * i + 2];
            }
        } else {
            for (int i = 0; i < width; ++i) /* grey replicated */
                to[3 * i] = to[3 * i + 1] = to[3 * i + 2] = in[i];
        }
    }
    *out = image;
    return SUNLIT_OK;
}

sunlit_status sunlit_image_copy_to_buffer(const sunlit_image *image, int channels,
                                          size_t row_stride_bytes, int flip_vertical, float *out,
                                          size_t capacity_bytes, size_t *needed_bytes)
{
    const char *fn = "sunlit_image_copy_to_buffer";
    if (!image)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: image is NULL", fn);
    if (channels != 3 && channels != 4)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %d channels, expected 3 (RGB) or 4 (RGBA, alpha 1)", fn,
                            channels);
    size_t stride, bytes;
    sunlit_status status = buffer_layout(fn, image->width, image->height, channels,
                                         row_stride_bytes, &stride, &bytes);
    if (status != SUNLIT_OK)
        return status;
    if (needed_bytes)
        *needed_bytes = bytes;
    if (!out)
        return SUNLIT_OK; /* the size query */
    if (capacity_bytes < bytes)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the buffer holds %zu bytes, %zu are needed for %d x %d pixels "
                            "x %d channels at a row stride of %zu bytes",
                            fn, capacity_bytes, bytes, image->width, image->height, channels,
                            stride);
    const int width = image->width, height = image->height;
    const size_t step = stride / sizeof(float);
    for (int row = 0; row < height; ++row) {
        int target_row = flip_vertical ? height - 1 - row : row;
        const float *from = image->rgb + (size_t)row * width * 3;
        float *to = out + (size_t)target_row * step;
        if (channels == 3) {
            memcpy(to, from, (size_t)width * 3 * sizeof(float));
        } else {
            for (int i = 0; i < width; ++i) {
                to[4 * i] = from[3 * i];
                to[4 * i + 1] = from[3 * i + 1];
                to[4 * i + 2] = from[3 * i + 2];
                to[4 * i + 3] = 1.0f;
            }
        }
    }
    return SUNLIT_OK;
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
    /* core.h's size rule: a caller compiled against an older, shorter
     * struct gets the fields it knows. */
    return SUNLIT__STRUCT_OUT(sunlit_image_file_info, info, &image->file,
                              "sunlit_image_get_file_info");
}
