/*
 * film.h — the render's film (internal): per-pixel accumulation over the
 * rendered sub-rectangle and the snapshot readers see.
 *
 * Accumulators (written by the pass that owns the pixel's tile, one
 * thread at a time per pixel): the radiance sum and its per-channel sum of
 * squares in double (the variance pass; double so that sum_sq - sum^2 / n
 * keeps its digits), the luminance's sum of squares (the relative error:
 * luminance variance needs the channels' covariance, which per-channel
 * sums cannot give), the luminance sum of replicate 0's samples (the even
 * sample indices: the Sobol sampler's first replicate, sampler.h, whose
 * mean against the other replicate's gives the honest error), the alpha,
 * albedo and normal sums, the sample count and the adaptive stop's mark.
 *
 * Snapshot: two published buffers of the finished passes (combined RGBA,
 * albedo, normal, variance, sample count, floats). A pass writes every
 * pixel of its tiles into the buffer readers are NOT looking at, and the
 * film flips to it only once the whole pass is there; a reader read-locks
 * the published buffer and checks it is still the published one, so it
 * never waits for a pass and never sees half of one.
 */
#ifndef SUNLIT_RENDER_FILM_H
#define SUNLIT_RENDER_FILM_H

#include "../core/core.h"

#include <pthread.h>
#include <stdatomic.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The most pixels one film holds: 2^28 (16384 x 16384), 213 bytes each
 * (accumulators, the relative error and the two snapshots: 55 GB at the
 * limit). */
#define SUNLIT__FILM_MAX_PIXELS ((int64_t)1 << 28)
/* Bytes per pixel of a film: sunlit__film_create allocates this many times
 * its pixels, in one block whose arrays each start on a 64-byte line. */
#define SUNLIT__FILM_BYTES_PER_PIXEL \
    (8 * sizeof(double) + 8 * sizeof(float) + sizeof(uint32_t) + sizeof(uint8_t) + \
     2 * 14 * sizeof(float))

/* The light passes (sunlit_render_params.light_passes), one slot each
 * from SUNLIT_PASS_DIFFUSE_DIRECT on, in the enum's order: for each kind
 * of lobe (material.h, SUNLIT__LOBE_*) k, its direct light at 3k, its
 * indirect light at 3k + 1 (both with the colour in them, as the film
 * adds them up) and its colour at 3k + 2; then emission and environment. */
#define SUNLIT__LIGHT_PASS_SLOTS (SUNLIT_PASS_ENVIRONMENT - SUNLIT_PASS_DIFFUSE_DIRECT + 1)
#define SUNLIT__LIGHT_SLOT_EMISSION (SUNLIT_PASS_EMISSION - SUNLIT_PASS_DIFFUSE_DIRECT)
#define SUNLIT__LIGHT_SLOT_ENVIRONMENT (SUNLIT_PASS_ENVIRONMENT - SUNLIT_PASS_DIFFUSE_DIRECT)

typedef struct sunlit__film_snapshot {
    pthread_rwlock_t lock;
    float *combined; /* 4 per pixel: the radiance mean and alpha */
    float *albedo;   /* 3 */
    float *normal;   /* 3 */
    float *variance; /* 3: the mean's variance per channel */
    float *count;    /* 1 */
    /* With a shadow catcher (sunlit__film_enable_catcher), else NULL: */
    float *shadow_catcher; /* 3: SUNLIT_PASS_SHADOW_CATCHER */
    float *matte;          /* 4: the matte alone (combined holds what the
                            * params ask: this or the approximate one) */
    /* With the data passes (sunlit__film_enable_data), else NULL: */
    float *depth, *instance_id, *material_index; /* 1 each */
    /* With the mist (sunlit__film_enable_mist), else NULL: 1 a pixel. */
    float *mist;
    /* With the UV pass (sunlit__film_enable_uv), else NULL: 3 a pixel. */
    float *uv;
    /* With the AO pass (sunlit__film_enable_ao), else NULL: 3 a pixel. */
    float *ao;
    /* With the normal pass (sunlit__film_enable_surface_normal), else
     * NULL: 3 a pixel. */
    float *surface_normal;
    /* With light groups (sunlit__film_enable_groups), else NULL: each
     * group's mean, 3 per group and pixel (group-major: a group's pixels
     * one after the other, as a pass). */
    float *groups;
    /* With the light passes (sunlit__film_enable_light_passes), else
     * NULL: SUNLIT__LIGHT_PASS_SLOTS of 3 per pixel, slot-major. */
    float *light;
    int passes;      /* passes it holds */
    int lock_ready;  /* `lock` was initialised */
} sunlit__film_snapshot;

typedef struct sunlit__film {
    int x0, y0, width, height; /* the sub-rectangle, pixels of the full image */
    int64_t pixels;
    double *sum;        /* 3 per pixel */
    double *sum_sq;     /* 3 */
    double *lum_sq;     /* 1 */
    double *lum_even;   /* 1: the luminance sum of the even samples (replicate 0) */
    float *alpha;       /* 1 */
    float *albedo;      /* 3 */
    float *normal;      /* 3 */
    uint32_t *count;    /* 1 */
    uint8_t *converged; /* 1: the adaptive stop's mark */
    /* The pixel's own squared relative error after the last complete
     * pass (one of sunlit__film_pixel_error's, squared; -1 = unknown),
     * which the render pools over neighbours for its error estimate. */
    float *error_sq;
    /* The shadow catcher's accumulators (sunlit__film_enable_catcher;
     * NULL without): the sums of the samples' matte, catcher light and
     * background behind the catcher (3 each), and the samples that split
     * at a catcher (1). */
    double *matte_sum; /* double as `sum`, which the ratio subtracts it from */
    float *catcher_sum;
    float *behind_sum;
    uint32_t *catcher_count;
    /* The data passes of each pixel's first sample (sunlit__film_
     * enable_data; NULL without), set once, copied into the snapshots. */
    float *depth, *instance_id, *material_index;
    void *data_block;
    size_t data_block_bytes;
    /* The light groups' sums (sunlit__film_enable_groups; NULL without):
     * group_count groups of 3 per pixel, group-major. */
    int group_count;
    float *group_sum;
    void *group_block;
    size_t group_block_bytes;
    /* The mist's sum of 1 - m over the samples that hit
     * (sunlit__film_enable_mist; NULL without). */
    float *mist_sum;
    void *mist_block;
    size_t mist_block_bytes;
    /* The AO pass's sum (sunlit__film_enable_ao; NULL without). */
    float *ao_sum;
    void *ao_block;
    size_t ao_block_bytes;
    /* The normal pass's sums (sunlit__film_enable_surface_normal; NULL
     * without). */
    float *surface_normal_sum;
    void *surface_normal_block;
    size_t surface_normal_block_bytes;
    /* The UV pass's sums (sunlit__film_enable_uv; NULL without). */
    float *uv_sum;
    void *uv_block;
    size_t uv_block_bytes;
    /* The light passes' sums (sunlit__film_enable_light_passes; NULL
     * without): SUNLIT__LIGHT_PASS_SLOTS of 3 per pixel, slot-major. */
    float *light_sum;
    void *light_block;
    size_t light_block_bytes;
    /* Cryptomatte coverage (sunlit__film_enable_ids; NULL without): for
     * each kind of id (sunlit_id_kind), id_ranks slots per pixel of an id
     * (-1: empty) and the samples that met it. */
    int id_ranks;
    int32_t *id_slot[2];
    uint32_t *id_count[2];
    void *id_block;
    size_t id_block_bytes;
    int catcher_separate;  /* sunlit_render_params.shadow_catcher_pass */
    int film_transparent;  /* sunlit_render_params.film_transparent */
    void *catcher_block;
    size_t catcher_block_bytes;
    sunlit__film_snapshot snapshot[2];
    atomic_int published; /* the snapshot readers see */
    size_t bytes;         /* pixels x SUNLIT__FILM_BYTES_PER_PIXEL */
    void *block;          /* every array above, one zeroed block (core.h) */
    size_t block_bytes;   /* its size, for sunlit__free_zeroed_block */
} sunlit__film;

/* A film of width x height pixels whose top-left is (x0, y0) of the full
 * image; both snapshots black with count 0 (what a reader sees before the
 * first pass). Fails naming `function` past SUNLIT__FILM_MAX_PIXELS or
 * when memory runs out. */
sunlit_status sunlit__film_create(sunlit__film *film, int x0, int y0, int width, int height,
                                  const char *function);
void sunlit__film_free(sunlit__film *film);

/* Bytes per pixel the shadow catcher adds: its accumulators and its two
 * passes in each snapshot. */
#define SUNLIT__FILM_CATCHER_BYTES_PER_PIXEL \
    (3 * sizeof(double) + 6 * sizeof(float) + sizeof(uint32_t) + 2 * 7 * sizeof(float))

/* Give a created film the shadow catcher's accumulators and passes (a
 * scene with a catcher): `separate` and `transparent` are the render
 * params' shadow_catcher_pass and film_transparent, which decide what the
 * combined pass holds (sunlit_render.h). Fails naming `function` when
 * memory runs out. */
sunlit_status sunlit__film_enable_catcher(sunlit__film *film, int separate, int transparent,
                                          const char *function);

/* The depth pass where the camera ray met no surface: Cycles' 1e10. */
#define SUNLIT__FILM_NO_DEPTH 1e10f

/* Bytes per pixel the data passes add: three floats and their copies in
 * both snapshots. */
#define SUNLIT__FILM_DATA_BYTES_PER_PIXEL (3 * 3 * sizeof(float))

/* Give a created film the data passes (params.data_passes): depth 1e10,
 * ids -1 until the first sample sets them. Fails naming `function` when
 * memory runs out. */
sunlit_status sunlit__film_enable_data(sunlit__film *film, const char *function);

/* Give a created film `count` light groups (1 .. SUNLIT_MAX_LIGHT_GROUPS):
 * 36 bytes a pixel each (the sums and both snapshots' means). Fails naming
 * `function` when memory runs out. */
sunlit_status sunlit__film_enable_groups(sunlit__film *film, int count, const char *function);

/* A sample's light per group (its first film->group_count), after
 * sunlit__film_add of the same sample. */
static inline void sunlit__film_add_groups(sunlit__film *film, int64_t index,
                                           const float groups[][3])
{
    for (int g = 0; g < film->group_count; ++g) {
        float *sum = film->group_sum + 3 * ((size_t)g * (size_t)film->pixels + (size_t)index);
        for (int c = 0; c < 3; ++c)
            sum[c] += groups[g][c];
    }
}

/* Copy light group `group`'s pass of the published snapshot (the
 * contract of sunlit__film_read, 3 channels). */
void sunlit__film_read_group(sunlit__film *film, int group, float *buffer, int channels,
                             size_t row_stride_bytes, int flip_vertical);

/* Bytes per pixel a rank of Cryptomatte coverage costs: an id and a count
 * for each of the two kinds of id. */
#define SUNLIT__FILM_ID_BYTES_PER_RANK (2 * (sizeof(int32_t) + sizeof(uint32_t)))

/* Give a created film `ranks` ranks of Cryptomatte coverage (1 ..
 * SUNLIT_MAX_CRYPTOMATTE_RANKS; every id -1). Fails naming `function` when
 * memory runs out. */
sunlit_status sunlit__film_enable_ids(sunlit__film *film, int ranks, const char *function);

/* A sample whose first surface had instance `instance` and material
 * `material` (the data passes' ids), after sunlit__film_add of the same
 * sample: each kind's id counted in its slot, or in the first empty one;
 * dropped when the pixel's slots hold other ids (film_ids.c). */
void sunlit__film_add_ids(sunlit__film *film, int64_t index, int32_t instance,
                          int32_t material);

/* The coverage of `kind` (sunlit_render_read_cryptomatte's contract). */
void sunlit__film_read_ids(const sunlit__film *film, sunlit_id_kind kind, int32_t *ids,
                           float *coverage, int flip_vertical);

/* Give a created film the mist pass (params.mist): 12 bytes a pixel (the
 * sum and both snapshots' passes). Fails naming `function` when memory runs
 * out. */
sunlit_status sunlit__film_enable_mist(sunlit__film *film, const char *function);

/* Give a created film the AO pass (params.ao_pass): 28 bytes a pixel (the
 * sum and both snapshots' grey passes). Fails naming `function` when
 * memory runs out. */
sunlit_status sunlit__film_enable_ao(sunlit__film *film, const char *function);

/* Give a created film the UV pass (params.uv_pass), or the normal pass
 * (params.normal_pass): 36 bytes a pixel each (the sums and both
 * snapshots' passes). Fail naming `function` when memory runs out. */
sunlit_status sunlit__film_enable_uv(sunlit__film *film, const char *function);
sunlit_status sunlit__film_enable_surface_normal(sunlit__film *film, const char *function);

/* Give a created film the light passes (params.light_passes): 396 bytes a
 * pixel (the sums and both snapshots' passes). Fails naming `function`
 * when memory runs out. */
sunlit_status sunlit__film_enable_light_passes(sunlit__film *film, const char *function);

/* A sample's light passes (integrator.h, sunlit__path_result.light), after
 * sunlit__film_add of the same sample. */
static inline void sunlit__film_add_light_passes(sunlit__film *film, int64_t index,
                                                 const float light[][3])
{
    for (int k = 0; k < SUNLIT__LIGHT_PASS_SLOTS; ++k) {
        float *sum = film->light_sum + 3 * ((size_t)k * (size_t)film->pixels + (size_t)index);
        for (int c = 0; c < 3; ++c)
            sum[c] += light[k][c];
    }
}

/* A sample's shadow catcher parts (integrator.h's sunlit__path_result),
 * after sunlit__film_add of the same sample. */
static inline void sunlit__film_add_catcher(sunlit__film *film, int64_t index, int catcher_hit,
                                            const float matte[3], const float catcher[3],
                                            const float behind[3])
{
    for (int c = 0; c < 3; ++c) {
        film->matte_sum[3 * index + c] += matte[c];
        film->catcher_sum[3 * index + c] += catcher[c];
        film->behind_sum[3 * index + c] += behind[c];
    }
    film->catcher_count[index] += (uint32_t)catcher_hit;
}

/* Add a sample of replicate `replicate` (0 or 1, sampler.h's
 * sunlit__sobol_replicate of its index) to the film's pixel `index`
 * (row-major in the sub-rectangle). A pixel's samples arrive in the order
 * of their indices from 0 and the replicates alternate, so of its n
 * samples ceil(n / 2) are replicate 0's. */
static inline void sunlit__film_add(sunlit__film *film, int64_t index, uint32_t replicate,
                                    const float radiance[3], float alpha, const float albedo[3],
                                    const float normal[3])
{
    double *sum = film->sum + 3 * index, *sum_sq = film->sum_sq + 3 * index;
    for (int c = 0; c < 3; ++c) {
        double v = radiance[c];
        sum[c] += v;
        sum_sq[c] += v * v;
        film->albedo[3 * index + c] += albedo[c];
        film->normal[3 * index + c] += normal[c];
    }
    double y = sunlit__luminance_f(radiance);
    film->lum_sq[index] += y * y;
    if (replicate == 0)
        film->lum_even[index] += y;
    film->alpha[index] += alpha;
    film->count[index] += 1u;
}

/* The pixel's mean luminance and two estimates of its relative standard
 * error, sqrt(variance of the mean) / max(mean, noise_floor):
 *   - *sample_error from the samples' variance, s^2 / n: unbiased when
 *     the samples are independent (the independent sampler), an
 *     overstatement for a low-discrepancy sequence, whose mean converges
 *     faster than s^2 / n says;
 *   - *replicate_error from the spread of the means of the even and the
 *     odd samples: unbiased when the two halves are independent replicates
 *     (the Sobol sampler's, sampler.h), with one degree of freedom (pool
 *     it over neighbours).
 * Each is -1 with fewer than 2 samples (unknown yet) and 0 for a black
 * pixel under a zero floor. */
void sunlit__film_pixel_error(const sunlit__film *film, int64_t index, double noise_floor,
                              double *mean_luminance, double *sample_error,
                              double *replicate_error);

/* The snapshot the next pass writes (not the published one): take it
 * before the pass (waits only for readers still copying from it) ... */
int sunlit__film_begin_pass(sunlit__film *film);
/* ... write pixels into it ... */
void sunlit__film_publish_pixel(sunlit__film *film, int target, int64_t index);
/* ... and make it the one readers see, holding `passes` passes; or
 * abandon it (a cancelled pass: readers keep the last complete one). */
void sunlit__film_end_pass(sunlit__film *film, int target, int passes, int complete);

/* Copy a pass of the published snapshot (sunlit_render_read_pass's
 * contract: channels 1..4, stride, vertical flip; arguments checked by
 * the caller). */
void sunlit__film_read(sunlit__film *film, sunlit_pass pass, float *buffer, int channels,
                       size_t row_stride_bytes, int flip_vertical);
/* Channels a pass has. */
int sunlit__film_pass_channels(sunlit_pass pass);

#ifdef __cplusplus
}
#endif

#endif
