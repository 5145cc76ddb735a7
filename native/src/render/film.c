/*
 * film.c — accumulation, the published snapshots and pass readback
 * (film.h).
 *
 * Statistics: a pixel's n samples x_i give the mean m = sum / n, the
 * sample variance s^2 = (sum_sq - sum^2 / n) / (n - 1) and the variance of
 * the mean s^2 / n (the squared standard error). The samples of a pixel
 * are independent with the independent sampler (each starts its own
 * random stream, sampler.h, and the importance-sampled filter keeps each in
 * its own pixel), which is what makes s^2 / n an unbiased estimate of the
 * mean's variance.
 *
 * The Sobol sampler's samples are not independent, but its two replicates
 * (even and odd sample indices) are: with replicate means m_0, m_1 of n_0 =
 * ceil(n / 2) and n_1 = floor(n / 2) samples, m = (n_0 m_0 + n_1 m_1) / n
 * has Var(m) = (n_0^2 V_0 + n_1^2 V_1) / n^2, and with V_0 = V_1 = V
 * (replicates of nearly equal size) E[(m_0 - m_1)^2] = 2 V, so
 *     (m_0 - m_1)^2 / 2 x (n_0^2 + n_1^2) / n^2
 * is unbiased for Var(m): (m_0 - m_1)^2 / 4 for equal halves, the
 * randomised QMC estimate with R = 2 replicates, sum_r (m_r - m)^2 /
 * (R (R - 1)) (Owen 1997; L'Ecuyer, Lemieux 2002).
 */
#include "film.h"

#include <float.h>
#include <math.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>

void sunlit__film_free(sunlit__film *film)
{
    if (!film)
        return;
    sunlit__free_zeroed_block(film->block, film->block_bytes);
    if (film->catcher_block)
        sunlit__free_zeroed_block(film->catcher_block, film->catcher_block_bytes);
    if (film->data_block)
        sunlit__free_zeroed_block(film->data_block, film->data_block_bytes);
    if (film->group_block)
        sunlit__free_zeroed_block(film->group_block, film->group_block_bytes);
    if (film->light_block)
        sunlit__free_zeroed_block(film->light_block, film->light_block_bytes);
    if (film->id_block)
        sunlit__free_zeroed_block(film->id_block, film->id_block_bytes);
    if (film->mist_block)
        sunlit__free_zeroed_block(film->mist_block, film->mist_block_bytes);
    if (film->uv_block)
        sunlit__free_zeroed_block(film->uv_block, film->uv_block_bytes);
    if (film->ao_block)
        sunlit__free_zeroed_block(film->ao_block, film->ao_block_bytes);
    if (film->surface_normal_block)
        sunlit__free_zeroed_block(film->surface_normal_block, film->surface_normal_block_bytes);
    for (int k = 0; k < 2; ++k)
        if (film->snapshot[k].lock_ready)
            pthread_rwlock_destroy(&film->snapshot[k].lock);
    memset(film, 0, sizeof *film);
}

/* The film's arrays, one after the other in one block, each starting on
 * its own 64-byte cache line so that no two share one. */
#define FILM_ARRAY_ALIGNMENT 64
#define FILM_ARRAYS 20

typedef struct film_array {
    void **slot; /* the film's pointer to set */
    size_t bytes;
} film_array;

static size_t aligned_size(size_t bytes)
{
    return (bytes + FILM_ARRAY_ALIGNMENT - 1) / FILM_ARRAY_ALIGNMENT * FILM_ARRAY_ALIGNMENT;
}

sunlit_status sunlit__film_create(sunlit__film *film, int x0, int y0, int width, int height,
                                  const char *function)
{
    memset(film, 0, sizeof *film);
    int64_t pixels = (int64_t)width * height;
    if (width < 1 || height < 1 || pixels > SUNLIT__FILM_MAX_PIXELS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: a film of %d x %d pixels is outside 1 .. %lld pixels (2^28; "
                            "render a border of it instead)",
                            function, width, height, (long long)SUNLIT__FILM_MAX_PIXELS);
    film->x0 = x0;
    film->y0 = y0;
    film->width = width;
    film->height = height;
    film->pixels = pixels;
    size_t n = (size_t)pixels;
    film_array arrays[FILM_ARRAYS] = {
        {(void **)&film->sum, 3 * n * sizeof(double)},
        {(void **)&film->sum_sq, 3 * n * sizeof(double)},
        {(void **)&film->lum_sq, n * sizeof(double)},
        {(void **)&film->lum_even, n * sizeof(double)},
        {(void **)&film->alpha, n * sizeof(float)},
        {(void **)&film->albedo, 3 * n * sizeof(float)},
        {(void **)&film->normal, 3 * n * sizeof(float)},
        {(void **)&film->count, n * sizeof(uint32_t)},
        {(void **)&film->converged, n * sizeof(uint8_t)},
        {(void **)&film->error_sq, n * sizeof(float)},
    };
    int count = 10;
    for (int k = 0; k < 2; ++k) {
        sunlit__film_snapshot *s = &film->snapshot[k];
        arrays[count++] = (film_array){(void **)&s->combined, 4 * n * sizeof(float)};
        arrays[count++] = (film_array){(void **)&s->albedo, 3 * n * sizeof(float)};
        arrays[count++] = (film_array){(void **)&s->normal, 3 * n * sizeof(float)};
        arrays[count++] = (film_array){(void **)&s->variance, 3 * n * sizeof(float)};
        arrays[count++] = (film_array){(void **)&s->count, n * sizeof(float)};
    }
    /* One zeroed block (core.h, zeroed_block.c): lazily zero, so a film
     * costs what its render touches, and faulted in 2 MiB at a time by the
     * threads that write it. n < 2^28 keeps every size far from overflow. */
    size_t bytes = 0;
    for (int i = 0; i < count; ++i)
        bytes += aligned_size(arrays[i].bytes);
    char *block = sunlit__alloc_zeroed_block(bytes, "film");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for a film of %d x %d pixels (%zu bytes)", function,
                            width, height, bytes);
    film->block = block;
    film->block_bytes = bytes;
    size_t offset = 0;
    for (int i = 0; i < count; ++i) {
        *arrays[i].slot = block + offset;
        offset += aligned_size(arrays[i].bytes);
    }
    for (int k = 0; k < 2; ++k) {
        pthread_rwlock_init(&film->snapshot[k].lock, NULL);
        film->snapshot[k].lock_ready = 1;
    }
    atomic_init(&film->published, 0);
    film->bytes = n * SUNLIT__FILM_BYTES_PER_PIXEL;
    return SUNLIT_OK;
}

sunlit_status sunlit__film_enable_catcher(sunlit__film *film, int separate, int transparent,
                                          const char *function)
{
    size_t n = (size_t)film->pixels;
    film_array arrays[] = {
        {(void **)&film->matte_sum, 3 * n * sizeof(double)},
        {(void **)&film->catcher_sum, 3 * n * sizeof(float)},
        {(void **)&film->behind_sum, 3 * n * sizeof(float)},
        {(void **)&film->catcher_count, n * sizeof(uint32_t)},
        {(void **)&film->snapshot[0].shadow_catcher, 3 * n * sizeof(float)},
        {(void **)&film->snapshot[0].matte, 4 * n * sizeof(float)},
        {(void **)&film->snapshot[1].shadow_catcher, 3 * n * sizeof(float)},
        {(void **)&film->snapshot[1].matte, 4 * n * sizeof(float)},
    };
    const int count = (int)(sizeof arrays / sizeof *arrays);
    size_t bytes = 0;
    for (int i = 0; i < count; ++i)
        bytes += aligned_size(arrays[i].bytes);
    char *block = sunlit__alloc_zeroed_block(bytes, "film (shadow catcher)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for the shadow catcher's passes of a film of %d x %d "
                            "pixels (%zu bytes)",
                            function, film->width, film->height, bytes);
    film->catcher_block = block;
    film->catcher_block_bytes = bytes;
    size_t offset = 0;
    for (int i = 0; i < count; ++i) {
        *arrays[i].slot = block + offset;
        offset += aligned_size(arrays[i].bytes);
    }
    film->catcher_separate = separate;
    film->film_transparent = transparent;
    film->bytes += n * SUNLIT__FILM_CATCHER_BYTES_PER_PIXEL;
    return SUNLIT_OK;
}

sunlit_status sunlit__film_enable_data(sunlit__film *film, const char *function)
{
    size_t n = (size_t)film->pixels;
    float **slots[] = {&film->depth,
                       &film->instance_id,
                       &film->material_index,
                       &film->snapshot[0].depth,
                       &film->snapshot[0].instance_id,
                       &film->snapshot[0].material_index,
                       &film->snapshot[1].depth,
                       &film->snapshot[1].instance_id,
                       &film->snapshot[1].material_index};
    const int count = (int)(sizeof slots / sizeof *slots);
    size_t each = aligned_size(n * sizeof(float)), bytes = each * (size_t)count;
    char *block = sunlit__alloc_zeroed_block(bytes, "film (data passes)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for the data passes of a film of %d x %d pixels "
                            "(%zu bytes)",
                            function, film->width, film->height, bytes);
    film->data_block = block;
    film->data_block_bytes = bytes;
    for (int i = 0; i < count; ++i)
        *slots[i] = (float *)(block + (size_t)i * each);
    /* What a pixel holds before its first sample, and what a miss gives. */
    for (size_t i = 0; i < n; ++i) {
        film->depth[i] = film->snapshot[0].depth[i] = film->snapshot[1].depth[i] =
            SUNLIT__FILM_NO_DEPTH;
        film->instance_id[i] = film->snapshot[0].instance_id[i] =
            film->snapshot[1].instance_id[i] = -1.0f;
        film->material_index[i] = film->snapshot[0].material_index[i] =
            film->snapshot[1].material_index[i] = -1.0f;
    }
    film->bytes += n * SUNLIT__FILM_DATA_BYTES_PER_PIXEL;
    return SUNLIT_OK;
}

sunlit_status sunlit__film_enable_groups(sunlit__film *film, int count, const char *function)
{
    size_t each = aligned_size((size_t)count * 3 * (size_t)film->pixels * sizeof(float));
    size_t bytes = 3 * each;
    char *block = sunlit__alloc_zeroed_block(bytes, "film (light groups)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for %d light groups of a film of %d x %d pixels "
                            "(%zu bytes)",
                            function, count, film->width, film->height, bytes);
    film->group_block = block;
    film->group_block_bytes = bytes;
    film->group_count = count;
    film->group_sum = (float *)block;
    film->snapshot[0].groups = (float *)(block + each);
    film->snapshot[1].groups = (float *)(block + 2 * each);
    film->bytes += (size_t)film->pixels * (size_t)count * 3 * 3 * sizeof(float);
    return SUNLIT_OK;
}

sunlit_status sunlit__film_enable_mist(sunlit__film *film, const char *function)
{
    size_t each = aligned_size((size_t)film->pixels * sizeof(float));
    size_t bytes = 3 * each;
    char *block = sunlit__alloc_zeroed_block(bytes, "film (mist)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for the mist pass of a film of %d x %d pixels "
                            "(%zu bytes)",
                            function, film->width, film->height, bytes);
    film->mist_block = block;
    film->mist_block_bytes = bytes;
    film->mist_sum = (float *)block;
    film->snapshot[0].mist = (float *)(block + each);
    film->snapshot[1].mist = (float *)(block + 2 * each);
    for (int64_t i = 0; i < film->pixels; ++i) /* what a reader sees first: nothing hit */
        film->snapshot[0].mist[i] = film->snapshot[1].mist[i] = 1.0f;
    film->bytes += 3 * (size_t)film->pixels * sizeof(float);
    return SUNLIT_OK;
}

sunlit_status sunlit__film_enable_ao(sunlit__film *film, const char *function)
{
    size_t sum = aligned_size((size_t)film->pixels * sizeof(float));
    size_t each = aligned_size(3 * (size_t)film->pixels * sizeof(float));
    size_t bytes = sum + 2 * each;
    char *block = sunlit__alloc_zeroed_block(bytes, "film (AO pass)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for the AO pass of a film of %d x %d pixels "
                            "(%zu bytes)",
                            function, film->width, film->height, bytes);
    film->ao_block = block;
    film->ao_block_bytes = bytes;
    film->ao_sum = (float *)block;
    film->snapshot[0].ao = (float *)(block + sum);
    film->snapshot[1].ao = (float *)(block + sum + each);
    film->bytes += 7 * (size_t)film->pixels * sizeof(float);
    return SUNLIT_OK;
}

/* A pass of 3 floats a pixel, its sum and both snapshots in one block. */
static sunlit_status enable_vector(sunlit__film *film, float **sum, float **snapshot0,
                                   float **snapshot1, void **block_out, size_t *bytes_out,
                                   const char *what, const char *function)
{
    size_t each = aligned_size(3 * (size_t)film->pixels * sizeof(float));
    size_t bytes = 3 * each;
    char *block = sunlit__alloc_zeroed_block(bytes, what);
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for the %s of a film of %d x %d pixels (%zu bytes)",
                            function, what, film->width, film->height, bytes);
    *block_out = block;
    *bytes_out = bytes;
    *sum = (float *)block;
    *snapshot0 = (float *)(block + each);
    *snapshot1 = (float *)(block + 2 * each);
    film->bytes += 9 * (size_t)film->pixels * sizeof(float);
    return SUNLIT_OK;
}

sunlit_status sunlit__film_enable_uv(sunlit__film *film, const char *function)
{
    return enable_vector(film, &film->uv_sum, &film->snapshot[0].uv, &film->snapshot[1].uv,
                         &film->uv_block, &film->uv_block_bytes, "UV pass", function);
}

sunlit_status sunlit__film_enable_surface_normal(sunlit__film *film, const char *function)
{
    return enable_vector(film, &film->surface_normal_sum, &film->snapshot[0].surface_normal,
                         &film->snapshot[1].surface_normal, &film->surface_normal_block,
                         &film->surface_normal_block_bytes, "normal pass", function);
}

sunlit_status sunlit__film_enable_light_passes(sunlit__film *film, const char *function)
{
    size_t values = (size_t)SUNLIT__LIGHT_PASS_SLOTS * 3 * (size_t)film->pixels;
    size_t each = aligned_size(values * sizeof(float));
    size_t bytes = 3 * each;
    char *block = sunlit__alloc_zeroed_block(bytes, "film (light passes)");
    if (!block)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                            "%s: no memory for the light passes of a film of %d x %d pixels "
                            "(%zu bytes)",
                            function, film->width, film->height, bytes);
    film->light_block = block;
    film->light_block_bytes = bytes;
    film->light_sum = (float *)block;
    film->snapshot[0].light = (float *)(block + each);
    film->snapshot[1].light = (float *)(block + 2 * each);
    film->bytes += 3 * values * sizeof(float);
    return SUNLIT_OK;
}

/* Variance of the pixel's sample values from n, their sum and the sum of
 * their squares; 0 below two samples and never negative (rounding). */
static double sample_variance(uint32_t n, double sum, double sum_sq)
{
    if (n < 2)
        return 0.0;
    double v = (sum_sq - sum * sum / n) / (n - 1.0);
    return v > 0.0 ? v : 0.0;
}

/* The variance of the mean of n samples from the means of its even and
 * odd ones (the file's comment); n >= 2. */
static double replicate_variance(uint32_t n, double sum, double even_sum)
{
    const double n0 = (n + 1u) / 2u, n1 = n / 2u;
    const double d = even_sum / n0 - (sum - even_sum) / n1;
    return d * d * 0.5 * (n0 * n0 + n1 * n1) / ((double)n * n);
}

void sunlit__film_pixel_error(const sunlit__film *film, int64_t index, double noise_floor,
                              double *mean_luminance, double *sample_error,
                              double *replicate_error)
{
    uint32_t n = film->count[index];
    double lum_sum = sunlit__luminance_d(film->sum + 3 * index);
    double mean = n ? lum_sum / n : 0.0;
    *mean_luminance = mean;
    if (n < 2) {
        *sample_error = *replicate_error = -1.0;
        return;
    }
    double scale = mean > noise_floor ? mean : noise_floor;
    if (!(scale > 0.0)) {
        *sample_error = *replicate_error = 0.0;
        return;
    }
    double variance = sample_variance(n, lum_sum, film->lum_sq[index]);
    *sample_error = sqrt(variance / n) / scale;
    *replicate_error = sqrt(replicate_variance(n, lum_sum, film->lum_even[index])) / scale;
}

int sunlit__film_begin_pass(sunlit__film *film)
{
    int target = 1 - atomic_load_explicit(&film->published, memory_order_acquire);
    pthread_rwlock_wrlock(&film->snapshot[target].lock);
    return target;
}

/* A double mean or variance as a pass's float. Past FLT_MAX a plain
 * conversion gives Inf (C11 6.3.1.5 with IEEE 754), which a pass must never
 * hold: the value saturates at FLT_MAX, "at least this much", as sunlit.h
 * documents for the passes. Radiance samples are finite floats, but their
 * squares (the variance) pass FLT_MAX from 1.8e19 on. */
static float to_pass(double v)
{
    return v < (double)FLT_MAX ? (float)v : FLT_MAX;
}

/* The light passes' means: a kind's direct and indirect light divided by
 * its colour, as Cycles' film divides them (film/read.h, the passes with a
 * divide pass), so that (direct + indirect) x colour gives back the mean
 * light; 0 where the colour is 0. The ratio of the sums is the ratio of the
 * means. */
static void publish_light_passes(sunlit__film *film, sunlit__film_snapshot *s, int64_t index,
                                 double inv)
{
    const size_t plane = 3 * (size_t)film->pixels;
    const float *sum = film->light_sum + 3 * (size_t)index;
    float *out = s->light + 3 * (size_t)index;
    for (int kind = 0; kind < SUNLIT__LIGHT_SLOT_EMISSION / 3; ++kind) {
        const float *colour = sum + (size_t)(3 * kind + 2) * plane;
        for (int c = 0; c < 3; ++c) {
            double divisor = colour[c];
            for (int part = 0; part < 2; ++part) {
                size_t at = (size_t)(3 * kind + part) * plane + (size_t)c;
                out[at] = divisor > 0.0 ? to_pass(sum[at] / divisor) : 0.0f;
            }
            out[(size_t)(3 * kind + 2) * plane + (size_t)c] = to_pass(colour[c] * inv);
        }
    }
    for (int slot = SUNLIT__LIGHT_SLOT_EMISSION; slot < SUNLIT__LIGHT_PASS_SLOTS; ++slot)
        for (int c = 0; c < 3; ++c) {
            size_t at = (size_t)slot * plane + (size_t)c;
            out[at] = to_pass(sum[at] * inv);
        }
}

/* The shadow catcher's passes of a pixel, from its sums, as Cycles reads
 * its own (kernel/film/read.h, film_calculate_shadow_catcher and
 * film_calculate_shadow_catcher_matte_with_shadow), with `inv` = 1 / n
 * samples; the combined pass (already the plain mean) is then replaced by
 * what the params ask for.
 *   The ratio: (combined - matte) / catcher per channel over the pixel's
 * samples (the counts cancel: the catcher's samples are the ones whose
 * combined part is not matte), 1 where no sample split or the catcher
 * alone is black, then alpha-overed onto 1 by the combined alpha (Cycles
 * does it to hide the edge of a catcher against a transparent film).
 *   The matte: its mean, alpha = the share of samples that the combined
 * alpha counts and that did not split (with a transparent film: that hit
 * something other than a catcher; on an opaque film: all but the held-out
 * and the split ones).
 *   The approximate combined: the matte over the shadow, alpha_m =
 * (1 - alpha) (1 - clamp(mean of the ratio)) + alpha; without a
 * transparent film, the background behind the catcher under it, with the
 * combined alpha (1 but for holdouts). */
static void publish_catcher(sunlit__film *film, sunlit__film_snapshot *s, int64_t index,
                            double inv)
{
    uint32_t split = film->catcher_count[index];
    /* The combined alpha as Cycles has it: on an opaque film 1 but where
     * holdouts took it away. A split sample is transparent in the matte;
     * the others are opaque where alpha counted them. */
    double alpha = film->alpha[index] * inv;
    double matte_alpha = ((double)film->alpha[index] - split) * inv;
    matte_alpha = matte_alpha > 0.0 ? (matte_alpha < 1.0 ? matte_alpha : 1.0) : 0.0;
    double ratio[3] = {1.0, 1.0, 1.0}, matte[3];
    for (int c = 0; c < 3; ++c) {
        matte[c] = film->matte_sum[3 * index + c] * inv;
        double catcher = film->catcher_sum[3 * index + c];
        double with_scene = film->sum[3 * index + c] - film->matte_sum[3 * index + c];
        if (split && catcher != 0.0)
            ratio[c] = with_scene / catcher;
        ratio[c] = (1.0 - alpha) + alpha * ratio[c];
        if (!(ratio[c] >= 0.0))
            ratio[c] = 0.0; /* rounding of combined - matte below 0 */
        s->shadow_catcher[3 * index + c] = to_pass(ratio[c]);
        s->matte[4 * index + c] = to_pass(matte[c]);
    }
    s->matte[4 * index + 3] = (float)matte_alpha;
    float *combined = s->combined + 4 * index;
    if (film->catcher_separate) {
        memcpy(combined, s->matte + 4 * index, 4 * sizeof(float));
        return;
    }
    double mean = (ratio[0] + ratio[1] + ratio[2]) / 3.0;
    mean = mean > 0.0 ? (mean < 1.0 ? mean : 1.0) : 0.0;
    double shadow_alpha = (1.0 - matte_alpha) * (1.0 - mean) + matte_alpha;
    for (int c = 0; c < 3; ++c) {
        double v = matte[c];
        if (!film->film_transparent)
            v += film->behind_sum[3 * index + c] * inv * (1.0 - shadow_alpha);
        combined[c] = to_pass(v);
    }
    combined[3] = film->film_transparent ? (float)shadow_alpha : (float)alpha;
}

void sunlit__film_publish_pixel(sunlit__film *film, int target, int64_t index)
{
    sunlit__film_snapshot *s = &film->snapshot[target];
    uint32_t n = film->count[index];
    double inv = n ? 1.0 / n : 0.0;
    for (int c = 0; c < 3; ++c) {
        double sum = film->sum[3 * index + c];
        s->combined[4 * index + c] = to_pass(sum * inv);
        s->albedo[3 * index + c] = (float)(film->albedo[3 * index + c] * inv);
        s->normal[3 * index + c] = (float)(film->normal[3 * index + c] * inv);
        s->variance[3 * index + c] =
            to_pass(sample_variance(n, sum, film->sum_sq[3 * index + c]) * inv);
    }
    s->combined[4 * index + 3] = (float)(film->alpha[index] * inv);
    s->count[index] = (float)n;
    if (film->catcher_count)
        publish_catcher(film, s, index, inv);
    for (int g = 0; g < film->group_count; ++g) {
        size_t at = 3 * ((size_t)g * (size_t)film->pixels + (size_t)index);
        for (int c = 0; c < 3; ++c)
            s->groups[at + c] = (float)(film->group_sum[at + c] * inv);
    }
    if (film->light_sum)
        publish_light_passes(film, s, index, inv);
    if (film->ao_sum)
        for (int c = 0; c < 3; ++c)
            s->ao[3 * index + c] = (float)(film->ao_sum[index] * inv);
    if (film->uv_sum)
        for (int c = 0; c < 3; ++c)
            s->uv[3 * index + c] = (float)(film->uv_sum[3 * index + c] * inv);
    if (film->surface_normal_sum)
        for (int c = 0; c < 3; ++c)
            s->surface_normal[3 * index + c] =
                (float)(film->surface_normal_sum[3 * index + c] * inv);
    if (film->mist_sum) /* Cycles' mist pass: 1 - the mean of (1 - m) */
        s->mist[index] = n ? (float)(1.0 - film->mist_sum[index] * inv) : 1.0f;
    if (film->depth) {
        s->depth[index] = film->depth[index];
        s->instance_id[index] = film->instance_id[index];
        s->material_index[index] = film->material_index[index];
    }
}

void sunlit__film_end_pass(sunlit__film *film, int target, int passes, int complete)
{
    if (complete)
        film->snapshot[target].passes = passes;
    pthread_rwlock_unlock(&film->snapshot[target].lock);
    if (complete)
        atomic_store_explicit(&film->published, target, memory_order_release);
}

int sunlit__film_pass_channels(sunlit_pass pass)
{
    switch (pass) {
    case SUNLIT_PASS_COMBINED: return 4;
    case SUNLIT_PASS_ALBEDO:
    case SUNLIT_PASS_NORMAL:
    case SUNLIT_PASS_VARIANCE: return 3;
    case SUNLIT_PASS_SAMPLE_COUNT: return 1;
    case SUNLIT_PASS_SHADOW_CATCHER: return 3;
    case SUNLIT_PASS_SHADOW_CATCHER_MATTE: return 4;
    case SUNLIT_PASS_DEPTH:
    case SUNLIT_PASS_INSTANCE_ID:
    case SUNLIT_PASS_MATERIAL_INDEX: return 1;
    case SUNLIT_PASS_DIFFUSE_DIRECT:
    case SUNLIT_PASS_DIFFUSE_INDIRECT:
    case SUNLIT_PASS_DIFFUSE_COLOR:
    case SUNLIT_PASS_GLOSSY_DIRECT:
    case SUNLIT_PASS_GLOSSY_INDIRECT:
    case SUNLIT_PASS_GLOSSY_COLOR:
    case SUNLIT_PASS_TRANSMISSION_DIRECT:
    case SUNLIT_PASS_TRANSMISSION_INDIRECT:
    case SUNLIT_PASS_TRANSMISSION_COLOR:
    case SUNLIT_PASS_EMISSION:
    case SUNLIT_PASS_ENVIRONMENT: return 3;
    case SUNLIT_PASS_MIST: return 1;
    case SUNLIT_PASS_UV: return 3;
    case SUNLIT_PASS_AO: return 3;
    case SUNLIT_PASS_SURFACE_NORMAL: return 3;
    }
    return 0;
}

static const float *pass_data(const sunlit__film_snapshot *s, sunlit_pass pass, int64_t pixels)
{
    switch (pass) {
    case SUNLIT_PASS_COMBINED: return s->combined;
    case SUNLIT_PASS_ALBEDO: return s->albedo;
    case SUNLIT_PASS_NORMAL: return s->normal;
    case SUNLIT_PASS_VARIANCE: return s->variance;
    case SUNLIT_PASS_SAMPLE_COUNT: return s->count;
    /* Without a catcher the matte is the combined pass, and the ratio is
     * 1 everywhere (NULL: sunlit__film_read's filler). */
    case SUNLIT_PASS_SHADOW_CATCHER: return s->shadow_catcher;
    case SUNLIT_PASS_SHADOW_CATCHER_MATTE: return s->matte ? s->matte : s->combined;
    /* Read only with the data passes (render.c refuses them otherwise). */
    case SUNLIT_PASS_DEPTH: return s->depth;
    case SUNLIT_PASS_INSTANCE_ID: return s->instance_id;
    case SUNLIT_PASS_MATERIAL_INDEX: return s->material_index;
    case SUNLIT_PASS_MIST: return s->mist;
    case SUNLIT_PASS_UV: return s->uv;
    case SUNLIT_PASS_AO: return s->ao;
    case SUNLIT_PASS_SURFACE_NORMAL: return s->surface_normal;
    default: /* the light passes, read only with them (render.c) */
        break;
    }
    if (pass >= SUNLIT_PASS_DIFFUSE_DIRECT && pass <= SUNLIT_PASS_ENVIRONMENT && s->light)
        return s->light + 3 * (size_t)(pass - SUNLIT_PASS_DIFFUSE_DIRECT) * (size_t)pixels;
    return NULL;
}

static void read_snapshot(sunlit__film *film, int pass, int have, float *buffer, int channels,
                          size_t row_stride_bytes, int flip_vertical);

/* The snapshot array sunlit__film_read reads: a pass, or (pass < 0) light
 * group -1 - pass. */
static const float *snapshot_data(const sunlit__film *film, const sunlit__film_snapshot *s,
                                  int pass)
{
    if (pass >= 0)
        return pass_data(s, (sunlit_pass)pass, film->pixels);
    return s->groups + 3 * (size_t)(-1 - pass) * (size_t)film->pixels;
}

void sunlit__film_read(sunlit__film *film, sunlit_pass pass, float *buffer, int channels,
                       size_t row_stride_bytes, int flip_vertical)
{
    read_snapshot(film, (int)pass, sunlit__film_pass_channels(pass), buffer, channels,
                  row_stride_bytes, flip_vertical);
}

void sunlit__film_read_group(sunlit__film *film, int group, float *buffer, int channels,
                             size_t row_stride_bytes, int flip_vertical)
{
    read_snapshot(film, -1 - group, 3, buffer, channels, row_stride_bytes, flip_vertical);
}

static void read_snapshot(sunlit__film *film, int pass, int have, float *buffer, int channels,
                          size_t row_stride_bytes, int flip_vertical)
{
    size_t stride = row_stride_bytes ? row_stride_bytes
                                     : (size_t)film->width * (size_t)channels * sizeof(float);
    for (;;) {
        int index = atomic_load_explicit(&film->published, memory_order_acquire);
        sunlit__film_snapshot *s = &film->snapshot[index];
        /* The pass may have flipped between the load and the lock, and the
         * next pass may have taken this buffer: a try-lock never waits for
         * that pass, and the buffer is read only if it is still the
         * published one (then no writer can hold it). */
        if (pthread_rwlock_tryrdlock(&s->lock) != 0) {
            sched_yield();
            continue;
        }
        if (atomic_load_explicit(&film->published, memory_order_acquire) != index) {
            pthread_rwlock_unlock(&s->lock);
            continue;
        }
        const float *data = snapshot_data(film, s, pass);
        for (int y = 0; y < film->height; ++y) {
            int out_row = flip_vertical ? film->height - 1 - y : y;
            float *row = (float *)((char *)buffer + (size_t)out_row * stride);
            const float *src = data ? data + (size_t)y * film->width * have : NULL;
            for (int x = 0; x < film->width; ++x) {
                for (int c = 0; c < channels; ++c) {
                    float v;
                    if (!data)
                        v = 1.0f; /* a catcher's ratio without a catcher */
                    else if (c < have)
                        v = src[(size_t)x * have + c];
                    else /* padding: alpha 1 (a 4th channel), others 0 */
                        v = c == 3 ? 1.0f : 0.0f;
                    row[(size_t)x * channels + c] = v;
                }
            }
        }
        pthread_rwlock_unlock(&s->lock);
        return;
    }
}
