/*
 * render.c — the render's control: parameters, tiles on the device's
 * pool, passes, the adaptive stop and the time limit, progress, stats,
 * pass readback and EXR output (sunlit.h, "camera and render";
 * docs/rendering.md, "Render").
 *
 * A render runs as an asynchronous task (its own thread, core/
 * thread_pool.h) that loops over passes; each pass is one parallel-for
 * over the sub-rectangle's tiles on the device's pool, in which every
 * pixel still sampling takes its next samples_per_pass samples, in sample
 * order, and then writes itself into the film's next snapshot (film.h).
 *
 * Determinism: sample s of pixel (x, y) draws from
 * sunlit__sampler_start_kind(params.sampler, x, y, s, seed) with (x, y) in
 * the FULL image (the Sobol sampler: dimensions 0..3 here), its
 * first two numbers place it in the pixel (the filter), the next two on
 * the lens, the integrator the rest; a pixel's samples are added in
 * sample order by one thread at a time. Nothing depends on the thread,
 * the tile or the sub-rectangle, so the film is bit for bit the same for
 * any of them. The adaptive stop keeps that: a pixel's decision depends
 * on its own samples and the noise floor, and the floor is one serial sum
 * in raster order (or the caller's noise_reference).
 */
#include "render.h"

#include "camera.h"
#include "film.h"
#include "filter.h"
#include "../device/device.h"
#include "../scene/scene.h"
#include "../scene/scene_internal.h" /* the scene's device and commit state */

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Largest image side and pixel filter width accepted. */
#define RENDER_MAX_SIDE 65536
#define RENDER_MAX_FILTER_WIDTH_PX 64.0
#define RENDER_MAX_BOUNCES 1024

/* The relative-error histogram for the 95th percentile: log-spaced bins
 * from 1e-7 to 1e3 (10 decades, 2.3% per bin), under- and overflow in the
 * end bins. */
#define ERROR_BINS 1000
#define ERROR_LOG_MIN (-7.0)
#define ERROR_LOG_MAX 3.0

/* The neighbourhood the reported error pools over: (2 r + 1)^2 pixels.
 * 5 x 5 gives the Sobol sampler's replicate estimate, one degree of
 * freedom a pixel, 25 together; 3 x 3 (9) left it 0.68-0.80 of the measured
 * error under a heavy-tailed map in test_render, 5 x 5 0.78-0.89 (and
 * 1.04-1.32 under the smooth sky, where pooling over edges overstates a
 * little in that 32 x 24 image; less in larger ones, whose neighbourhoods
 * are more alike). docs/rendering.md, "The error estimate". */
#define ERROR_POOL_RADIUS 2

/* The adaptive stop's floor: 1e-3 of the image's mean luminance (the
 * issue's definition: below it a pixel is black for the stop's purposes,
 * so near-black pixels do not sample for ever). */
#define NOISE_FLOOR_FRACTION 1e-3

/* Share of the energy recommended_max_bounces keeps. */
#define KEPT_ENERGY_FRACTION 0.995

/* Per-thread accumulations, padded apart so threads do not share lines. */
typedef struct thread_tally {
    double pass_depth[SUNLIT__MAX_DEPTHS];
    double pass_source[SUNLIT__SOURCE_KINDS];
    int64_t pass_camera_rays;
    int64_t pass_dropped;
    double error_sum;
    int64_t error_pixels;
    int64_t converged;
    double converged_remaining; /* samples the stopped pixels will not take */
    int32_t error_histogram[ERROR_BINS];
    char padding[64];
} thread_tally;

/* The integrator's per-thread counters, a cache line apart: they are
 * incremented on every ray, and two threads writing one line would make
 * every increment a cache miss. */
typedef struct padded_integrator_thread {
    sunlit__integrator_thread state;
    char padding[64];
} padded_integrator_thread;

struct sunlit_render {
    sunlit_scene *scene;
    sunlit_device *device;
    sunlit_render_params params;
    sunlit__camera camera;
    sunlit__filter filter;
    sunlit__film film;
    sunlit__integrator_params integrator;
    int tiles_x, tiles_y;
    int64_t tiles;
    int thread_count;
    padded_integrator_thread *integrator_threads;
    thread_tally *tallies;

    /* The pass being run (read by the tile function). */
    int pass;
    int pass_first_sample, pass_end_sample;
    int snapshot_target;
    int measure_in_tiles; /* the floor is known: tiles measure themselves */
    double noise_floor;
    int fail_pass;
    int64_t fail_tile;

    /* Control and results, guarded by `lock`. */
    pthread_mutex_t lock;
    sunlit__task *task;
    int started, waited;
    sunlit_status final_status;
    char final_message[SUNLIT__DEVICE_MESSAGE_SIZE];
    double start_time;
    double end_time;
    sunlit_render_progress progress;
    double energy_depth[SUNLIT__MAX_DEPTHS];
    double energy_source[SUNLIT__SOURCE_KINDS];
    int64_t samples_taken; /* camera rays of the complete passes */
    int64_t dropped_contributions; /* of the complete passes */
    int64_t camera_rays, intersection_rays, occlusion_rays; /* at the last pass's end */
    pthread_mutex_t wait_lock; /* one waiter joins the task */
};

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void sunlit_render_params_init(sunlit_render_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->width = 640;
    params->height = 360;
    params->samples = 64;
    params->noise_threshold = 0.0;
    params->noise_reference = 0.0;
    params->min_samples = 16;
    params->time_limit_s = 0.0;
    params->max_bounces = 8;
    params->rr_start_bounce = 3;
    params->tile_size = 32;
    params->seed = 0;
    /* Blender's default pixel filter width (Cycles' Blackman-Harris). */
    params->filter_width_px = 1.5;
    params->samples_per_pass = 1;
    /* Measured (docs/rendering.md, "Sampler"): at equal time its error is
     * 0.57 of the independent sampler's, and the adaptive stop only grows
     * conservative with it. */
    params->sampler = SUNLIT_SAMPLER_SOBOL;
    /* Cycles' Transparent Glass roughness threshold (its default). */
    params->transparent_glass_roughness = 0.1;
    /* Blender's world mist defaults (World > Mist Pass). */
    params->mist_start = 5.0;
    params->mist_depth = 25.0;
    params->mist_exponent = 2.0;
    /* Blender's World > Ambient Occlusion > Distance default. */
    params->ao_distance = 10.0;
    /* Caustics kept, no clamp, no glossy filter: unbiased. */
    params->caustics_reflective = 1;
    params->caustics_refractive = 1;
    params->light_tree = 1;
}

void sunlit_render_progress_init(sunlit_render_progress *progress)
{
    if (!progress)
        return;
    memset(progress, 0, sizeof *progress);
    progress->size = sizeof *progress;
}

void sunlit_render_stats_init(sunlit_render_stats *stats)
{
    if (!stats)
        return;
    memset(stats, 0, sizeof *stats);
    stats->size = sizeof *stats;
}

/* ---- parameters ------------------------------------------------------------ */

static sunlit_status validate_params(sunlit_render_params *p, const char *fn)
{
    if (p->width < 1 || p->width > RENDER_MAX_SIDE || p->height < 1 ||
        p->height > RENDER_MAX_SIDE)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.width %d x params.height %d must each be 1..%d", fn,
                            p->width, p->height, RENDER_MAX_SIDE);
    if (p->border_width < 0 || p->border_height < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.border_width %d / border_height %d must be >= 0 (0 = "
                            "the whole image)",
                            fn, p->border_width, p->border_height);
    if (p->border_width == 0 || p->border_height == 0) {
        p->border_x = p->border_y = 0;
        p->border_width = p->width;
        p->border_height = p->height;
    } else if (p->border_x < 0 || p->border_y < 0 ||
               (int64_t)p->border_x + p->border_width > p->width ||
               (int64_t)p->border_y + p->border_height > p->height) {
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.border (x %d, y %d, %d x %d) is not inside the %d x %d "
                            "image",
                            fn, p->border_x, p->border_y, p->border_width, p->border_height,
                            p->width, p->height);
    }
    if (p->samples < 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: params.samples %d must be >= 1",
                            fn, p->samples);
    if (!isfinite(p->noise_threshold) || p->noise_threshold < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.noise_threshold %g must be finite and >= 0 (0 = off)", fn,
                            p->noise_threshold);
    if (!isfinite(p->noise_reference) || p->noise_reference < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.noise_reference %g must be finite and >= 0 (0 = from "
                            "the image)",
                            fn, p->noise_reference);
    if (p->min_samples < 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.min_samples %d must be >= 1", fn, p->min_samples);
    if (!isfinite(p->time_limit_s) || p->time_limit_s < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.time_limit_s %g must be finite and >= 0 (0 = none)", fn,
                            p->time_limit_s);
    if (p->max_bounces < 0 || p->max_bounces > RENDER_MAX_BOUNCES)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.max_bounces %d must be 0..%d", fn, p->max_bounces,
                            RENDER_MAX_BOUNCES);
    if (p->rr_start_bounce < 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.rr_start_bounce %d must be >= 0", fn, p->rr_start_bounce);
    if (p->tile_size < 8 || p->tile_size > 1024)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.tile_size %d must be 8..1024", fn, p->tile_size);
    if (!isfinite(p->filter_width_px) || p->filter_width_px <= 0.0 ||
        p->filter_width_px > RENDER_MAX_FILTER_WIDTH_PX)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.filter_width_px %g must be in (0, %g] (0.01 = pixel "
                            "centres)",
                            fn, p->filter_width_px, RENDER_MAX_FILTER_WIDTH_PX);
    if (p->samples_per_pass < 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.samples_per_pass %d must be >= 1", fn,
                            p->samples_per_pass);
    if (p->film_transparent != 0 && p->film_transparent != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.film_transparent %d must be 0 (opaque) or 1", fn,
                            p->film_transparent);
    if (p->shadow_catcher_pass != 0 && p->shadow_catcher_pass != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.shadow_catcher_pass %d must be 0 (the approximate "
                            "shadow catcher) or 1 (the matte and the ratio apart)",
                            fn, p->shadow_catcher_pass);
    if (p->light_groups < 0 || p->light_groups > SUNLIT_MAX_LIGHT_GROUPS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.light_groups %d is outside 0 .. %d", fn, p->light_groups,
                            SUNLIT_MAX_LIGHT_GROUPS);
    if (p->data_passes != 0 && p->data_passes != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.data_passes %d must be 0 (none) or 1 (depth, instance id "
                            "and material index)",
                            fn, p->data_passes);
    if (p->transparent_glass != 0 && p->transparent_glass != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.transparent_glass %d must be 0 or 1", fn,
                            p->transparent_glass);
    if (!(p->transparent_glass_roughness >= 0.0 && p->transparent_glass_roughness <= 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.transparent_glass_roughness %g is outside 0 .. 1 (a GGX "
                            "alpha)",
                            fn, p->transparent_glass_roughness);
    if (p->mist != 0 && p->mist != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: params.mist %d must be 0 or 1",
                            fn, p->mist);
    if (!(p->mist_start >= 0.0 && p->mist_start < 1e30) ||
        !(p->mist_depth > 0.0 && p->mist_depth < 1e30) ||
        !(p->mist_exponent > 0.0 && p->mist_exponent <= 16.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.mist_start %g must be >= 0, mist_depth %g > 0 and "
                            "mist_exponent %g in (0, 16] (finite)",
                            fn, p->mist_start, p->mist_depth, p->mist_exponent);
    if (p->ao_pass != 0 && p->ao_pass != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: params.ao_pass %d must be 0 or 1",
                            fn, p->ao_pass);
    if (!(p->ao_distance > 0.0 && p->ao_distance < 1e30))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.ao_distance %g must be > 0 and finite (scene units)", fn,
                            p->ao_distance);
    const struct {
        const char *name;
        double value;
    } biased[] = {{"clamp_direct", p->clamp_direct},
                  {"clamp_indirect", p->clamp_indirect},
                  {"filter_glossy", p->filter_glossy}};
    for (size_t k = 0; k < sizeof biased / sizeof biased[0]; ++k)
        if (!(biased[k].value >= 0.0) || !isfinite(biased[k].value) || biased[k].value > 1e30)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: params.%s %g must be >= 0 and finite (0: off)", fn,
                                biased[k].name, biased[k].value);
    if (p->caustics_reflective != 0 && p->caustics_reflective != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.caustics_reflective %d must be 0 or 1", fn,
                            p->caustics_reflective);
    if (p->caustics_refractive != 0 && p->caustics_refractive != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.caustics_refractive %d must be 0 or 1", fn,
                            p->caustics_refractive);
    if (p->light_tree != 0 && p->light_tree != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.light_tree %d must be 0 or 1", fn, p->light_tree);
    if (p->normal_pass != 0 && p->normal_pass != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.normal_pass %d must be 0 or 1", fn, p->normal_pass);
    if (p->uv_pass != 0 && p->uv_pass != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.uv_pass %d must be 0 or 1", fn, p->uv_pass);
    if (p->light_passes != 0 && p->light_passes != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.light_passes %d must be 0 (none) or 1 (diffuse, glossy "
                            "and transmission direct, indirect and colour, emission and "
                            "environment)",
                            fn, p->light_passes);
    if (p->cryptomatte_ranks < 0 || p->cryptomatte_ranks > SUNLIT_MAX_CRYPTOMATTE_RANKS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.cryptomatte_ranks %d is outside 0 (none) .. %d", fn,
                            p->cryptomatte_ranks, SUNLIT_MAX_CRYPTOMATTE_RANKS);
    if (p->sampler != SUNLIT_SAMPLER_INDEPENDENT && p->sampler != SUNLIT_SAMPLER_SOBOL)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: params.sampler %d must be SUNLIT_SAMPLER_INDEPENDENT (0) or "
                            "SUNLIT_SAMPLER_SOBOL (1)",
                            fn, (int)p->sampler);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_create(sunlit_scene *scene, const sunlit_camera_params *camera,
                                   const sunlit_render_params *params, sunlit_render **out)
{
    static const char fn[] = "sunlit_render_create";
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: out is NULL", fn);
    *out = NULL;
    if (!scene || !camera || !params)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !scene ? "scene" : !camera ? "camera" : "params");
    sunlit_camera_params cam;
    sunlit_camera_params_init(&cam);
    sunlit_status status = SUNLIT__STRUCT_IN(sunlit_camera_params, &cam, camera, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    status = SUNLIT__STRUCT_IN(sunlit_render_params, &p, params, fn);
    if (status != SUNLIT_OK)
        return status;
    status = validate_params(&p, fn);
    if (status != SUNLIT_OK)
        return status;
    if (!scene->ever_committed || !scene->committed)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: scene %s (call sunlit_scene_commit first)", fn,
                            scene->ever_committed ? "has changes not committed"
                                                  : "was never committed");

    sunlit_render *r = sunlit__calloc_array(1, sizeof *r, fn);
    if (!r)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    r->scene = scene;
    r->device = scene->device;
    r->params = p;
    status = sunlit__camera_prepare(&r->camera, &cam, p.width, p.height, fn);
    if (status != SUNLIT_OK) {
        free(r);
        return status;
    }
    sunlit__filter_prepare(&r->filter, p.filter_width_px);
    status = sunlit__film_create(&r->film, p.border_x, p.border_y, p.border_width,
                                 p.border_height, fn);
    if (status != SUNLIT_OK) {
        free(r);
        return status;
    }
    if (p.light_groups > 0) {
        status = sunlit__film_enable_groups(&r->film, p.light_groups, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.data_passes) {
        status = sunlit__film_enable_data(&r->film, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.ao_pass) {
        status = sunlit__film_enable_ao(&r->film, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.normal_pass) {
        status = sunlit__film_enable_surface_normal(&r->film, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.uv_pass) {
        status = sunlit__film_enable_uv(&r->film, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.mist) {
        status = sunlit__film_enable_mist(&r->film, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.cryptomatte_ranks > 0) {
        status = sunlit__film_enable_ids(&r->film, p.cryptomatte_ranks, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (p.light_passes) {
        status = sunlit__film_enable_light_passes(&r->film, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    if (sunlit__scene_has_catchers(scene)) {
        status = sunlit__film_enable_catcher(&r->film, p.shadow_catcher_pass,
                                             p.film_transparent, fn);
        if (status != SUNLIT_OK) {
            sunlit__film_free(&r->film);
            free(r);
            return status;
        }
    }
    r->integrator.max_bounces = p.max_bounces;
    r->integrator.rr_start_bounce = p.rr_start_bounce;
    r->integrator.strategy = SUNLIT__STRATEGY_MIS;
    r->integrator.film_transparent = p.film_transparent;
    r->integrator.light_groups = p.light_groups;
    r->integrator.light_passes = p.light_passes;
    r->integrator.ao_distance = p.ao_pass ? (float)p.ao_distance : 0.0f;
    r->integrator.transparent_glass = p.film_transparent && p.transparent_glass;
    r->integrator.transparent_glass_roughness = (float)p.transparent_glass_roughness;
    /* Cycles compares |R| + |G| + |B| with 3 x the setting. */
    r->integrator.clamp_direct = (float)(3.0 * p.clamp_direct);
    r->integrator.clamp_indirect = (float)(3.0 * p.clamp_indirect);
    r->integrator.filter_glossy = (float)p.filter_glossy;
    r->integrator.caustics_excluded =
        (p.caustics_reflective ? 0u : 1u << SUNLIT__LOBE_GLOSSY) |
        (p.caustics_refractive ? 0u : 1u << SUNLIT__LOBE_TRANSMISSION);
    r->integrator.light_tree = p.light_tree;
    if (r->camera.type == SUNLIT_CAMERA_ORTHOGRAPHIC) {
        r->integrator.pixel_width = (float)r->camera.pixel_size;
        r->integrator.pixel_spread = 0.0f;
    } else {
        r->integrator.pixel_width = 0.0f;
        r->integrator.pixel_spread = (float)r->camera.pixel_size;
    }
    r->tiles_x = (p.border_width + p.tile_size - 1) / p.tile_size;
    r->tiles_y = (p.border_height + p.tile_size - 1) / p.tile_size;
    r->tiles = (int64_t)r->tiles_x * r->tiles_y;
    sunlit__pool *pool = sunlit__device_pool(r->device);
    if (!pool) {
        sunlit__film_free(&r->film);
        free(r);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    r->thread_count = sunlit__pool_thread_count(pool);
    r->integrator_threads =
        sunlit__calloc_array((size_t)r->thread_count, sizeof *r->integrator_threads, fn);
    r->tallies = sunlit__calloc_array((size_t)r->thread_count, sizeof *r->tallies, fn);
    if (!r->integrator_threads || !r->tallies) {
        free(r->integrator_threads);
        free(r->tallies);
        sunlit__film_free(&r->film);
        free(r);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    r->fail_pass = -1;
    r->fail_tile = -1;
    pthread_mutex_init(&r->lock, NULL);
    pthread_mutex_init(&r->wait_lock, NULL);
    sunlit_render_progress_init(&r->progress);
    r->progress.state = SUNLIT_RENDER_CREATED;
    r->progress.pixels = r->film.pixels;
    r->progress.relative_error_mean = -1.0;
    r->progress.relative_error_p95 = -1.0;
    *out = r;
    return SUNLIT_OK;
}

void sunlit__render_inject_failure(sunlit_render *render, int pass, int64_t tile)
{
    if (render) {
        render->fail_pass = pass;
        render->fail_tile = tile;
    }
}

void sunlit__render_set_strategy(sunlit_render *render, sunlit__strategy strategy)
{
    if (render)
        render->integrator.strategy = strategy;
}

/* ---- one pass ---------------------------------------------------------------- */

static int error_bin(double e)
{
    if (!(e > 0.0))
        return 0;
    double b = (log10(e) - ERROR_LOG_MIN) / (ERROR_LOG_MAX - ERROR_LOG_MIN) * ERROR_BINS;
    if (b < 0.0)
        return 0;
    if (b >= ERROR_BINS)
        return ERROR_BINS - 1;
    return (int)b;
}

static double error_bin_centre(int bin)
{
    return pow(10.0, ERROR_LOG_MIN + (bin + 0.5) * (ERROR_LOG_MAX - ERROR_LOG_MIN) / ERROR_BINS);
}

/* The pixel's own relative error onto the film, and the adaptive stop's
 * decision, after a complete pass: from the pixel's own samples only, so
 * that the decision is the same in a border render.
 *
 * Two estimates (film.h). The one the progress pools and reports is the
 * honest one for the sampler: the samples' variance for independent
 * samples, the spread of the two replicates for Sobol (whose samples'
 * variance overstates its error 1.8-3x, docs/rendering.md, "The error
 * estimate"). The stop takes the samples' variance with either: it has
 * n - 1 degrees of freedom in the pixel alone, where the replicates have
 * one, and a one-degree estimate falls below a third of the truth in a
 * quarter of the pixels - they would stop at random, early. With Sobol
 * the stop is therefore conservative. */
static void measure_pixel(sunlit_render *r, int64_t index)
{
    double mean, sample_error, replicate_error;
    sunlit__film_pixel_error(&r->film, index, r->noise_floor, &mean, &sample_error,
                             &replicate_error);
    const double reported =
        r->params.sampler == SUNLIT_SAMPLER_SOBOL ? replicate_error : sample_error;
    r->film.error_sq[index] = reported < 0.0 ? -1.0f : (float)(reported * reported);
    if (sample_error < 0.0)
        return; /* fewer than 2 samples: unknown */
    if (r->params.noise_threshold > 0.0 && !r->film.converged[index] &&
        (int64_t)r->film.count[index] >= r->params.min_samples &&
        sample_error < r->params.noise_threshold)
        r->film.converged[index] = 1;
}

/* The error the progress reports for a pixel: the root mean square of the
 * own relative errors over its 5 x 5 neighbourhood (clipped to the film).
 * A pixel's own sample variance misses the rare large samples it has not
 * drawn yet (a bright light reached by few paths), and its neighbours,
 * which see nearly the same light, often have drawn them: pooled, the
 * estimate stays honest under heavy-tailed light (docs/rendering.md, "The
 * error estimate"). -1 while the pixel itself is unknown. */
static double pooled_error(const sunlit_render *r, int x, int y)
{
    const sunlit__film *f = &r->film;
    if (f->error_sq[(int64_t)y * f->width + x] < 0.0f)
        return -1.0;
    const int radius = ERROR_POOL_RADIUS;
    double sum = 0.0;
    int n = 0;
    for (int yy = y > radius ? y - radius : 0; yy <= y + radius && yy < f->height; ++yy)
        for (int xx = x > radius ? x - radius : 0; xx <= x + radius && xx < f->width; ++xx) {
            float e2 = f->error_sq[(int64_t)yy * f->width + xx];
            if (e2 >= 0.0f) {
                sum += e2;
                ++n;
            }
        }
    return sqrt(sum / n);
}

/* The pooled error and the stop's state into the thread's tally. */
static void tally_pixel(sunlit_render *r, int x, int y, thread_tally *tally)
{
    int64_t index = (int64_t)y * r->film.width + x;
    double error = pooled_error(r, x, y);
    if (error >= 0.0) {
        tally->error_sum += error;
        tally->error_pixels += 1;
        tally->error_histogram[error_bin(error)] += 1;
    }
    if (r->film.converged[index]) {
        tally->converged += 1;
        tally->converged_remaining += (double)r->params.samples - (double)r->film.count[index];
    }
}

static void tile_bounds(const sunlit_render *r, int64_t tile, int *x0, int *y0, int *x1,
                        int *y1)
{
    int tx = (int)(tile % r->tiles_x), ty = (int)(tile / r->tiles_x);
    int s = r->params.tile_size;
    *x0 = tx * s;
    *y0 = ty * s;
    *x1 = *x0 + s < r->film.width ? *x0 + s : r->film.width;
    *y1 = *y0 + s < r->film.height ? *y0 + s : r->film.height;
}

/* The data passes of a pixel's first sample (film.h): Cycles' Z, the
 * distance along the camera's view axis (its -Z in the world), and the
 * ids as floats (exact up to 2^24). */
static void record_data(sunlit_render *r, int64_t index, const sunlit__path_result *result)
{
    const sunlit__camera *c = &r->camera;
    double depth = 0.0;
    for (int k = 0; k < 3; ++k)
        depth -= (result->first_position[k] - c->position[k]) * c->rotation[k][2];
    r->film.depth[index] = (float)depth;
    r->film.instance_id[index] = (float)result->first_instance;
    r->film.material_index[index] = (float)result->first_material;
}

/* Cycles' mist of a sample's first surface (kernel/film/data_passes.h):
 * its camera distance (perspective: from the camera's position;
 * orthographic: along the view axis) mapped to 0..1 past mist_start over
 * mist_depth, raised to mist_exponent. The film sums 1 - m. */
static float mist_of(const sunlit_render *r, const sunlit__path_result *result)
{
    const sunlit__camera *c = &r->camera;
    double d = 0.0;
    if (c->type == SUNLIT_CAMERA_ORTHOGRAPHIC) {
        for (int k = 0; k < 3; ++k)
            d -= (result->first_position[k] - c->position[k]) * c->rotation[k][2];
        d = fabs(d);
    } else {
        for (int k = 0; k < 3; ++k) {
            double e = result->first_position[k] - c->position[k];
            d += e * e;
        }
        d = sqrt(d);
    }
    double m = (d - r->params.mist_start) / r->params.mist_depth;
    m = m < 0.0 ? 0.0 : m > 1.0 ? 1.0 : m;
    return (float)pow(m, r->params.mist_exponent);
}

static void trace_pixel(sunlit_render *r, int64_t index, int px, int py, int thread_index)
{
    sunlit__integrator_thread *it = &r->integrator_threads[thread_index].state;
    thread_tally *tally = &r->tallies[thread_index];
    const uint32_t ax = (uint32_t)(r->film.x0 + px), ay = (uint32_t)(r->film.y0 + py);
    for (int s = r->pass_first_sample; s < r->pass_end_sample; ++s) {
        sunlit__sampler sampler;
        sunlit__sampler_start_kind(&sampler, r->params.sampler, ax, ay, (uint32_t)s,
                                   r->params.seed);
        /* Always four numbers before the integrator's, so its stream is the
         * same with or without depth of field. */
        float fx = sunlit__filter_sample(&r->filter, sunlit__sampler_next(&sampler));
        float fy = sunlit__filter_sample(&r->filter, sunlit__sampler_next(&sampler));
        float lens0 = sunlit__sampler_next(&sampler);
        float lens1 = sunlit__sampler_next(&sampler);
        float origin[3], direction[3], t_min, t_max;
        sunlit__camera_generate_ray(&r->camera, ax + 0.5 + fx, ay + 0.5 + fy, lens0, lens1,
                                    origin, direction, &t_min, &t_max);
        sunlit__path_result result;
        sunlit__integrate(r->scene, &r->integrator, origin, direction, t_min, t_max, &sampler,
                          it, &result);
        sunlit__film_add(&r->film, index, sunlit__sobol_replicate((uint32_t)s), result.radiance,
                         result.alpha, result.albedo, result.normal);
        if (r->film.catcher_count)
            sunlit__film_add_catcher(&r->film, index, result.catcher_hit, result.matte,
                                     result.catcher, result.behind);
        if (r->film.group_count)
            sunlit__film_add_groups(&r->film, index, (const float(*)[3])result.groups);
        if (r->film.light_sum)
            sunlit__film_add_light_passes(&r->film, index, (const float(*)[3])result.light);
        if (r->film.ao_sum)
            r->film.ao_sum[index] += result.ao;
        if (r->film.surface_normal_sum && result.first_hit)
            for (int c = 0; c < 3; ++c)
                r->film.surface_normal_sum[3 * index + c] += result.first_normal[c];
        if (r->film.uv_sum && result.first_hit)
            for (int c = 0; c < 3; ++c)
                r->film.uv_sum[3 * index + c] += result.first_uv[c];
        if (r->film.mist_sum && result.first_hit)
            r->film.mist_sum[index] += 1.0f - mist_of(r, &result);
        if (r->film.id_ranks && result.first_hit)
            sunlit__film_add_ids(&r->film, index, result.first_instance, result.first_material);
        if (s == 0 && r->film.depth && result.first_hit)
            record_data(r, index, &result);
        for (int d = 0; d < SUNLIT__MAX_DEPTHS; ++d)
            tally->pass_depth[d] += result.energy_by_depth[d];
        for (int k = 0; k < SUNLIT__SOURCE_KINDS; ++k)
            tally->pass_source[k] += result.energy_by_source[k];
        tally->pass_camera_rays += 1;
        tally->pass_dropped += result.dropped;
    }
}

static sunlit_status tile_pass(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                               int thread_index)
{
    (void)chunk_index;
    sunlit_render *r = context;
    for (int64_t tile = begin; tile < end; ++tile) {
        if (r->pass == r->fail_pass && tile == r->fail_tile)
            return sunlit__fail(SUNLIT_ERROR_INTERNAL,
                                "sunlit_render: injected failure in pass %d, tile %lld", r->pass,
                                (long long)tile);
        int x0, y0, x1, y1;
        tile_bounds(r, tile, &x0, &y0, &x1, &y1);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                int64_t index = (int64_t)y * r->film.width + x;
                if (!r->film.converged[index])
                    trace_pixel(r, index, x, y, thread_index);
                sunlit__film_publish_pixel(&r->film, r->snapshot_target, index);
                if (r->measure_in_tiles)
                    measure_pixel(r, index);
            }
    }
    return SUNLIT_OK;
}

/* The pixels' own errors (the first pass, once the floor is known). */
static sunlit_status tile_measure(void *context, int64_t begin, int64_t end,
                                  int64_t chunk_index, int thread_index)
{
    (void)chunk_index;
    (void)thread_index;
    sunlit_render *r = context;
    for (int64_t tile = begin; tile < end; ++tile) {
        int x0, y0, x1, y1;
        tile_bounds(r, tile, &x0, &y0, &x1, &y1);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                measure_pixel(r, (int64_t)y * r->film.width + x);
    }
    return SUNLIT_OK;
}

/* The progress's figures, after every tile has measured itself (the pooled
 * error reads the neighbouring tiles). */
static sunlit_status tile_tally(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                                int thread_index)
{
    (void)chunk_index;
    sunlit_render *r = context;
    for (int64_t tile = begin; tile < end; ++tile) {
        int x0, y0, x1, y1;
        tile_bounds(r, tile, &x0, &y0, &x1, &y1);
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x)
                tally_pixel(r, x, y, &r->tallies[thread_index]);
    }
    return SUNLIT_OK;
}

/* The image's mean luminance, one serial sum in raster order (the same
 * for any thread count and tile size). */
static double film_mean_luminance(const sunlit__film *film)
{
    double sum = 0.0;
    for (int64_t i = 0; i < film->pixels; ++i) {
        uint32_t n = film->count[i];
        if (n)
            sum += sunlit__luminance_d(film->sum + 3 * i) / n;
    }
    return sum / (double)film->pixels;
}

static void reset_measures(sunlit_render *r)
{
    for (int t = 0; t < r->thread_count; ++t) {
        thread_tally *k = &r->tallies[t];
        k->error_sum = 0.0;
        k->error_pixels = 0;
        k->converged = 0;
        k->converged_remaining = 0.0;
        memset(k->error_histogram, 0, sizeof k->error_histogram);
    }
}

static void reset_pass_energy(sunlit_render *r)
{
    for (int t = 0; t < r->thread_count; ++t) {
        memset(r->tallies[t].pass_depth, 0, sizeof r->tallies[t].pass_depth);
        memset(r->tallies[t].pass_source, 0, sizeof r->tallies[t].pass_source);
        r->tallies[t].pass_camera_rays = 0;
        r->tallies[t].pass_dropped = 0;
    }
}

/* After a complete pass: merge what the threads measured into the
 * progress and the stats (caller holds the lock). */
static void merge_pass(sunlit_render *r, int passes_done, int samples_done)
{
    double error_sum = 0.0, remaining = 0.0;
    int64_t error_pixels = 0, converged = 0;
    int64_t histogram[ERROR_BINS];
    memset(histogram, 0, sizeof histogram);
    for (int t = 0; t < r->thread_count; ++t) {
        thread_tally *k = &r->tallies[t];
        error_sum += k->error_sum;
        error_pixels += k->error_pixels;
        converged += k->converged;
        remaining += k->converged_remaining;
        r->samples_taken += k->pass_camera_rays;
        r->dropped_contributions += k->pass_dropped;
        for (int b = 0; b < ERROR_BINS; ++b)
            histogram[b] += k->error_histogram[b];
        for (int d = 0; d < SUNLIT__MAX_DEPTHS; ++d)
            r->energy_depth[d] += k->pass_depth[d];
        for (int s = 0; s < SUNLIT__SOURCE_KINDS; ++s)
            r->energy_source[s] += k->pass_source[s];
    }
    sunlit_render_progress *p = &r->progress;
    p->passes_done = passes_done;
    p->samples_done = samples_done;
    p->pixels_converged = converged;
    if (error_pixels == r->film.pixels && error_pixels > 0) {
        p->relative_error_mean = error_sum / (double)error_pixels;
        int64_t rank = (int64_t)ceil(0.95 * (double)error_pixels), cumulative = 0;
        int bin = ERROR_BINS - 1;
        for (int b = 0; b < ERROR_BINS; ++b) {
            cumulative += histogram[b];
            if (cumulative >= rank) {
                bin = b;
                break;
            }
        }
        p->relative_error_p95 = error_bin_centre(bin);
    } else {
        p->relative_error_mean = -1.0;
        p->relative_error_p95 = -1.0;
    }
    /* Samples taken, and those the stopped pixels will never take. */
    double most = (double)r->film.pixels * (double)r->params.samples;
    double done = (double)r->samples_taken + remaining;
    p->fraction_done = most > 0.0 ? done / most : 1.0;
    if (p->fraction_done > 1.0)
        p->fraction_done = 1.0;
}

/* The ray counters, summed while no pass runs (caller holds the lock). */
static void take_counters(sunlit_render *r)
{
    r->camera_rays = r->intersection_rays = r->occlusion_rays = 0;
    for (int t = 0; t < r->thread_count; ++t) {
        r->intersection_rays += r->integrator_threads[t].state.intersection_rays;
        r->occlusion_rays += r->integrator_threads[t].state.occlusion_rays;
    }
    r->camera_rays = r->samples_taken;
}

static sunlit_status render_main(void *context, const sunlit__cancel_flag *cancel)
{
    sunlit_render *r = context;
    const sunlit_render_params *p = &r->params;
    const int passes = (p->samples + p->samples_per_pass - 1) / p->samples_per_pass;
    sunlit_status status = SUNLIT_OK;
    r->noise_floor = p->noise_reference;
    r->measure_in_tiles = p->noise_reference > 0.0;
    for (int pass = 0; pass < passes; ++pass) {
        if (atomic_load(cancel)) {
            status = SUNLIT_ERROR_CANCELLED;
            break;
        }
        r->pass = pass;
        r->pass_first_sample = pass * p->samples_per_pass;
        r->pass_end_sample = r->pass_first_sample + p->samples_per_pass;
        if (r->pass_end_sample > p->samples)
            r->pass_end_sample = p->samples;
        reset_measures(r);
        reset_pass_energy(r);
        r->snapshot_target = sunlit__film_begin_pass(&r->film);
        status = sunlit__device_parallel_for(r->device, r->tiles, 1, tile_pass, r, cancel);
        if (status == SUNLIT_OK && !r->measure_in_tiles) {
            /* The first pass fixes the floor; from now on the tiles measure
             * themselves as they publish. */
            r->noise_floor = NOISE_FLOOR_FRACTION * film_mean_luminance(&r->film);
            r->measure_in_tiles = 1;
            status = sunlit__device_parallel_for(r->device, r->tiles, 1, tile_measure, r, NULL);
        }
        if (status == SUNLIT_OK)
            status = sunlit__device_parallel_for(r->device, r->tiles, 1, tile_tally, r, NULL);
        double t1 = now_seconds();
        int complete = status == SUNLIT_OK;
        pthread_mutex_lock(&r->lock);
        if (complete) {
            merge_pass(r, pass + 1, r->pass_end_sample);
            take_counters(r);
        }
        pthread_mutex_unlock(&r->lock);
        sunlit__film_end_pass(&r->film, r->snapshot_target, pass + 1, complete);
        if (!complete)
            break;
        if (p->noise_threshold > 0.0 && r->progress.pixels_converged == r->film.pixels)
            break;
        if (p->time_limit_s > 0.0 && t1 - r->start_time >= p->time_limit_s)
            break;
    }
    pthread_mutex_lock(&r->lock);
    r->end_time = now_seconds();
    int state = status == SUNLIT_OK                ? SUNLIT_RENDER_FINISHED
                : status == SUNLIT_ERROR_CANCELLED ? SUNLIT_RENDER_CANCELLED
                                                   : SUNLIT_RENDER_FAILED;
    take_counters(r);
    r->progress.state = state;
    pthread_mutex_unlock(&r->lock);
    /* The last touch of the scene: from here on it may be committed. */
    atomic_fetch_sub(&r->scene->running_renders, 1);
    if (status == SUNLIT_ERROR_CANCELLED)
        return sunlit__fail(SUNLIT_ERROR_CANCELLED,
                            "sunlit_render: cancelled after %d complete passes",
                            r->progress.passes_done);
    return status;
}

/* ---- control ----------------------------------------------------------------- */

sunlit_status sunlit_render_start(sunlit_render *render)
{
    if (!render)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_render_start: render is NULL");
    pthread_mutex_lock(&render->lock);
    if (render->started) {
        pthread_mutex_unlock(&render->lock);
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_render_start: the render was started already (a render "
                            "starts once)");
    }
    render->started = 1;
    render->start_time = now_seconds();
    render->progress.state = SUNLIT_RENDER_RUNNING;
    /* Counted before the task can run, so a commit can never slip in
     * between; render_main uncounts it when it ends. */
    atomic_fetch_add(&render->scene->running_renders, 1);
    sunlit_status status = sunlit__task_start(render_main, render, &render->task);
    if (status != SUNLIT_OK) {
        atomic_fetch_sub(&render->scene->running_renders, 1);
        render->task = NULL;
        render->waited = 1;
        render->final_status = status;
        snprintf(render->final_message, sizeof render->final_message, "%s", sunlit_last_error());
        render->progress.state = SUNLIT_RENDER_FAILED;
    }
    pthread_mutex_unlock(&render->lock);
    return sunlit__device_record(render->device, status);
}

sunlit_status sunlit_render_cancel(sunlit_render *render)
{
    if (!render)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_render_cancel: render is NULL");
    pthread_mutex_lock(&render->lock);
    if (render->task && !render->waited)
        sunlit__task_cancel(render->task);
    pthread_mutex_unlock(&render->lock);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_wait(sunlit_render *render)
{
    if (!render)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_render_wait: render is NULL");
    pthread_mutex_lock(&render->wait_lock);
    pthread_mutex_lock(&render->lock);
    int started = render->started, waited = render->waited;
    sunlit__task *task = render->task;
    pthread_mutex_unlock(&render->lock);
    if (!started) {
        pthread_mutex_unlock(&render->wait_lock);
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_render_wait: the render was never started");
    }
    if (!waited) {
        sunlit_status status = sunlit__task_wait(task);
        pthread_mutex_lock(&render->lock);
        render->task = NULL;
        render->waited = 1;
        render->final_status = status;
        snprintf(render->final_message, sizeof render->final_message, "%s",
                 status == SUNLIT_OK ? "" : sunlit_last_error());
        pthread_mutex_unlock(&render->lock);
        if (status != SUNLIT_OK && status != SUNLIT_ERROR_CANCELLED)
            sunlit__device_record(render->device, status);
    }
    sunlit_status status = render->final_status;
    pthread_mutex_unlock(&render->wait_lock);
    if (status != SUNLIT_OK)
        return sunlit__fail(status, "%s", render->final_message);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_run(sunlit_render *render)
{
    sunlit_status status = sunlit_render_start(render);
    if (status != SUNLIT_OK)
        return status;
    return sunlit_render_wait(render);
}

void sunlit_render_destroy(sunlit_render *render)
{
    if (!render)
        return;
    if (render->started) {
        sunlit_render_cancel(render);
        sunlit_render_wait(render);
    }
    sunlit__film_free(&render->film);
    free(render->integrator_threads);
    free(render->tallies);
    pthread_mutex_destroy(&render->lock);
    pthread_mutex_destroy(&render->wait_lock);
    free(render);
}

/* Seconds since the render started: up to now while it runs, up to its end
 * after; 0 before it starts. Called with r->lock held. */
static double elapsed_locked(const sunlit_render *r)
{
    if (!r->started)
        return 0.0;
    double end = r->progress.state == SUNLIT_RENDER_RUNNING ? now_seconds() : r->end_time;
    return end - r->start_time;
}

sunlit_status sunlit_render_get_progress(const sunlit_render *render,
                                         sunlit_render_progress *progress)
{
    static const char fn[] = "sunlit_render_get_progress";
    if (!render || !progress)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !render ? "render" : "progress");
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_render_progress, progress, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit_render *r = (sunlit_render *)render;
    pthread_mutex_lock(&r->lock);
    sunlit_render_progress local = r->progress;
    local.elapsed_s = elapsed_locked(r);
    pthread_mutex_unlock(&r->lock);
    return SUNLIT__STRUCT_OUT(sunlit_render_progress, progress, &local, fn);
}

sunlit_status sunlit_render_get_stats(const sunlit_render *render, sunlit_render_stats *stats)
{
    static const char fn[] = "sunlit_render_get_stats";
    if (!render || !stats)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !render ? "render" : "stats");
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_render_stats, stats, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit_render *r = (sunlit_render *)render;
    sunlit_render_stats s;
    sunlit_render_stats_init(&s);
    pthread_mutex_lock(&r->lock);
    double total = 0.0;
    for (int d = 0; d < SUNLIT__MAX_DEPTHS; ++d) {
        s.energy_by_depth[d] = r->energy_depth[d];
        total += r->energy_depth[d];
    }
    s.energy_background = r->energy_source[SUNLIT__SOURCE_BACKGROUND];
    s.energy_environment = r->energy_source[SUNLIT__SOURCE_ENVIRONMENT];
    s.energy_parallel = r->energy_source[SUNLIT__SOURCE_PARALLEL];
    s.energy_lamps = r->energy_source[SUNLIT__SOURCE_LAMPS];
    s.energy_emission = r->energy_source[SUNLIT__SOURCE_EMISSION];
    s.energy_total = total;
    /* max_bounces B keeps depths 0 .. B + 1 (integrator.c: B + 1
     * scatterings), so the smallest B whose depths hold 99.5%. */
    int recommended = 0;
    if (total > 0.0) {
        double kept = 0.0;
        for (int d = 0; d < SUNLIT__MAX_DEPTHS; ++d) {
            kept += r->energy_depth[d];
            if (kept >= KEPT_ENERGY_FRACTION * total) {
                recommended = d > 0 ? d - 1 : 0;
                break;
            }
        }
    }
    s.recommended_max_bounces = recommended;
    s.camera_rays = r->camera_rays;
    s.intersection_rays = r->intersection_rays;
    s.occlusion_rays = r->occlusion_rays;
    s.elapsed_s = elapsed_locked(r);
    s.dropped_contributions = r->dropped_contributions;
    pthread_mutex_unlock(&r->lock);
    int64_t isect = s.intersection_rays, occl = s.occlusion_rays;
    s.rays_per_second = s.elapsed_s > 0.0 ? (double)(isect + occl) / s.elapsed_s : 0.0;
    s.film_bytes = r->film.bytes;
    return SUNLIT__STRUCT_OUT(sunlit_render_stats, stats, &s, fn);
}

/* ---- passes ---------------------------------------------------------------------- */

static sunlit_status check_pass(const sunlit_render *render, sunlit_pass pass, const char *fn)
{
    if (sunlit__film_pass_channels(pass) == 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d is not a sunlit_pass (0..%d)", fn, (int)pass,
                            (int)SUNLIT_PASS_SURFACE_NORMAL);
    int data = pass == SUNLIT_PASS_DEPTH || pass == SUNLIT_PASS_INSTANCE_ID ||
               pass == SUNLIT_PASS_MATERIAL_INDEX;
    if (data && !render->film.depth)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d (a data pass) was not rendered: set "
                            "params.data_passes to 1",
                            fn, (int)pass);
    if (pass == SUNLIT_PASS_SURFACE_NORMAL && !render->film.surface_normal_sum)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d (the surface normal) was not rendered: set "
                            "params.normal_pass to 1",
                            fn, (int)pass);
    if (pass == SUNLIT_PASS_AO && !render->film.ao_sum)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d (ambient occlusion) was not rendered: set params.ao_pass "
                            "to 1",
                            fn, (int)pass);
    if (pass == SUNLIT_PASS_UV && !render->film.uv_sum)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d (the UVs) was not rendered: set params.uv_pass to 1", fn,
                            (int)pass);
    if (pass == SUNLIT_PASS_MIST && !render->film.mist_sum)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d (the mist) was not rendered: set params.mist to 1", fn,
                            (int)pass);
    int light = pass >= SUNLIT_PASS_DIFFUSE_DIRECT && pass <= SUNLIT_PASS_ENVIRONMENT;
    if (light && !render->film.light_sum)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: pass %d (a light pass) was not rendered: set "
                            "params.light_passes to 1",
                            fn, (int)pass);
    return SUNLIT_OK;
}

/* A caller buffer's channels (1 .. 4) and row stride (0: packed; else a
 * whole number of floats, at least a row). */
static sunlit_status check_buffer_layout(const sunlit_render *render, int channels,
                                         size_t row_stride_bytes, const char *fn)
{
    if (channels < 1 || channels > 4)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: channels %d must be 1..4", fn,
                            channels);
    size_t packed = (size_t)render->film.width * (size_t)channels * sizeof(float);
    if (row_stride_bytes != 0 &&
        (row_stride_bytes < packed || row_stride_bytes % sizeof(float) != 0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: row_stride_bytes %zu must be 0 (packed) or a multiple of %zu "
                            "of at least %zu (a row of %d pixels x %d channels)",
                            fn, row_stride_bytes, sizeof(float), packed, render->film.width,
                            channels);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_read_pass(const sunlit_render *render, sunlit_pass pass,
                                      float *buffer, int channels, size_t row_stride_bytes,
                                      int flip_vertical)
{
    static const char fn[] = "sunlit_render_read_pass";
    if (!render || !buffer)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !render ? "render" : "buffer");
    sunlit_status status = check_pass(render, pass, fn);
    if (status == SUNLIT_OK)
        status = check_buffer_layout(render, channels, row_stride_bytes, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit__film_read((sunlit__film *)&render->film, pass, buffer, channels, row_stride_bytes,
                      flip_vertical);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_read_light_group(const sunlit_render *render, int group,
                                             float *buffer, int channels,
                                             size_t row_stride_bytes, int flip_vertical)
{
    static const char fn[] = "sunlit_render_read_light_group";
    if (!render || !buffer)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !render ? "render" : "buffer");
    if (group < 0 || group >= render->film.group_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: light group %d is not kept by this render (params.light_groups "
                            "%d: groups 0 .. %d)",
                            fn, group, render->film.group_count, render->film.group_count - 1);
    sunlit_status status = check_buffer_layout(render, channels, row_stride_bytes, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit__film_read_group((sunlit__film *)&render->film, group, buffer, channels,
                            row_stride_bytes, flip_vertical);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_read_cryptomatte(const sunlit_render *render, sunlit_id_kind kind,
                                             int32_t *ids, float *coverage, int flip_vertical)
{
    static const char fn[] = "sunlit_render_read_cryptomatte";
    if (!render || !ids || !coverage)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !render ? "render" : !ids ? "ids" : "coverage");
    if (kind != SUNLIT_ID_INSTANCE && kind != SUNLIT_ID_MATERIAL)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: kind %d is not a sunlit_id_kind (0 instance, 1 material)", fn,
                            (int)kind);
    if (!render->film.id_ranks)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the render keeps no Cryptomatte coverage: set "
                            "params.cryptomatte_ranks to 1 .. %d",
                            fn, SUNLIT_MAX_CRYPTOMATTE_RANKS);
    sunlit_render *r = (sunlit_render *)render;
    pthread_mutex_lock(&r->lock);
    sunlit_render_state state = r->progress.state;
    pthread_mutex_unlock(&r->lock);
    if (state == SUNLIT_RENDER_RUNNING)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: the render is running: read the coverage once it has ended",
                            fn);
    sunlit__film_read_ids(&render->film, kind, ids, coverage, flip_vertical);
    return SUNLIT_OK;
}

sunlit_status sunlit_render_write_exr(const sunlit_render *render, sunlit_pass pass,
                                      const char *path)
{
    static const char fn[] = "sunlit_render_write_exr";
    if (!render || !path)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !render ? "render" : "path");
    sunlit_status status = check_pass(render, pass, fn);
    if (status != SUNLIT_OK)
        return status;
    int channels = sunlit__film_pass_channels(pass);
    float *pixels = sunlit__alloc_array((size_t)render->film.pixels * (size_t)channels,
                                        sizeof(float), fn);
    if (!pixels)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    sunlit__film_read((sunlit__film *)&render->film, pass, pixels, channels, 0, 0);
    sunlit_image *image = NULL;
    status = sunlit_image_create_from_buffer(render->film.width, render->film.height, channels,
                                             0, 0, pixels, &image);
    free(pixels);
    if (status != SUNLIT_OK)
        return status;
    status = sunlit_image_write_exr(image, path);
    sunlit_image_destroy(image);
    return status;
}
