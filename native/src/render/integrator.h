/*
 * integrator.h — one camera path, traced backwards (internal): the
 * boundary between light transport (integrator.c, over the scene module)
 * and the render's control (render.c: camera, film, passes, threads).
 *
 * A path: camera ray -> hits -> at each non-delta hit next-event
 * estimation to the parallel lights (every one, every hit: the sun is
 * noise-free), to the panorama (its importance sampler) and to one local
 * emitter (lamps, emissive triangles); BSDF sampling to continue;
 * multiple importance sampling with the power heuristic (Veach 1997,
 * thesis, sec. 9.2) wherever both strategies reach a light; Russian
 * roulette from rr_start_bounce on.
 */
#ifndef SUNLIT_RENDER_INTEGRATOR_H
#define SUNLIT_RENDER_INTEGRATOR_H

#include "../core/core.h"
#include "film.h"
#include "sampler.h"
#include "../scene/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Mirrors SUNLIT_RENDER_MAX_DEPTHS of sunlit.h. */
#define SUNLIT__MAX_DEPTHS 33


/* Which strategies reach the panorama, the cone lights and the area
 * emitters. MIS is what renders use; the other two exist for the tests
 * (the three must agree within noise) and for the benchmarks (BSDF-only
 * is the naive renderer). Delta lights (a delta parallel light, a point
 * lamp of radius 0) are sampled by next-event estimation in every mode:
 * no other strategy can reach them. */
typedef enum sunlit__strategy {
    SUNLIT__STRATEGY_MIS = 0,
    SUNLIT__STRATEGY_LIGHTS_ONLY = 1,
    SUNLIT__STRATEGY_BSDF_ONLY = 2
} sunlit__strategy;

typedef struct sunlit__integrator_params {
    int max_bounces;      /* 0 = direct light only */
    int rr_start_bounce;
    sunlit__strategy strategy;
    /* The pixel's cone for a ray footprint (Bump's offsets): its width at
     * the camera (orthographic: the pixel; perspective: 0) and its growth
     * per unit of distance travelled (perspective: the pixel's angle). */
    float pixel_width;
    float pixel_spread;
    /* sunlit_render_params.film_transparent: camera rays that escape
     * bring back nothing. */
    int film_transparent;
    /* sunlit_render_params.light_groups: contributions of sources in
     * groups 0 .. light_groups - 1 are also booked per group. */
    int light_groups;
    /* sunlit_render_params.light_passes: the path books its light into
     * sunlit__path_result.light too. */
    int light_passes;
    /* sunlit_render_params.transparent_glass (with film_transparent) and
     * its roughness threshold (a GGX alpha). */
    int transparent_glass;
    float transparent_glass_roughness;
    /* sunlit_render_params.ao_distance with ao_pass, else 0 (no AO ray). */
    float ao_distance;
    /* The shadow catcher's second path traced for every split sample,
     * even where the main path met nothing but catchers and so already is
     * it (sunlit__integrate): 0 in renders; the tests set it to check that
     * shortcut bit for bit. */
    int trace_catchers_always;
    /* sunlit_render_params' clamps (3 x the setting: the limit of
     * |R| + |G| + |B|; 0 none), filter_glossy (0 off) and the kinds of
     * lobe (bit SUNLIT__LOBE_*) that caustics_reflective / _refractive 0
     * leave out at a surface a diffuse ray reached. */
    float clamp_direct;
    float clamp_indirect;
    float filter_glossy;
    unsigned caustics_excluded;
    /* sunlit_render_params.light_tree: 1 chooses the local emitter of a
     * light sample by the light tree, 0 by power alone. */
    int light_tree;
} sunlit__integrator_params;

/* Per-thread scratch and counters of the integrator (one per pool
 * thread; the render sums the counters). record, when not NULL, receives
 * every ray the integrator traces (for the throughput benchmark's replay);
 * NULL in renders. */
typedef struct sunlit__ray_record sunlit__ray_record;
typedef struct sunlit__integrator_thread {
    int64_t intersection_rays;
    int64_t occlusion_rays;
    sunlit__ray_record *record;
} sunlit__integrator_thread;

/* What one path gives the film. */
typedef struct sunlit__path_result {
    float radiance[3];     /* RGB, the environment's units; finite, >= 0 */
    /* Alpha as Cycles has it: on a transparent film 1 when the camera
     * ray hit geometry, else 0; on an opaque film 1, the background
     * counting as opaque. Either way a holdout takes its weight away. */
    float alpha;
    float albedo[3];       /* first non-delta surface's albedo (0 on a miss) */
    float normal[3];       /* its world shading normal (0 on a miss) */
    /* Luminance of the radiance by depth (sunlit_render_stats'
     * energy_by_depth) and by source kind; each sums to the luminance of
     * `radiance`. */
    float energy_by_depth[SUNLIT__MAX_DEPTHS];
    float energy_by_source[SUNLIT__SOURCE_KINDS];
    /* Light terms left out because they were not finite in float
     * (sunlit_render_stats' dropped_contributions): each term whose
     * product overflowed or was NaN, every term of a path whose sum
     * overflowed, and one for a path ended by a ray Embree cannot take. */
    int contributions;     /* finite terms added to radiance */
    int dropped;
    /* The shadow catcher's parts (sunlit_scene_set_instance_shadow_
     * catcher), all 0 in a scene without one:
     *   catcher_hit  1 when the camera ray's first surface is a catcher
     *                (the sample split there), else 0;
     *   matte        what the radiance holds from before the split: the
     *                whole radiance of a sample that did not split;
     *   catcher      the catcher's light in the catcher view, from the
     *                split on (the same random numbers as the main path);
     *   behind       the background the camera sees behind the catcher
     *                (the original map along the camera ray; 0 with
     *                film_transparent). */
    int catcher_hit;
    /* The radiance per light group (params.light_groups of them; the
     * others untouched): each contribution of a source in such a group,
     * also in `radiance`. */
    float groups[SUNLIT_MAX_LIGHT_GROUPS][3];
    /* The data passes' first surface (sunlit_render_params.data_passes):
     * first_hit 1 when the camera ray scattered on a surface (not a
     * held-out one), its position, instance id and material index. */
    int first_hit;
    float first_position[3];
    int first_instance;
    int first_material;
    /* Its UVs and 1 when its mesh has UVs, else 0, 0, 0 (the UV pass). */
    float first_uv[3];
    /* Its shading normal turned to the viewer (the normal pass). */
    float first_normal[3];
    /* The AO pass's sample: 1 when its ray at the first surface met
     * nothing within ao_distance, else 0. */
    float ao;
    float matte[3];
    float catcher[3];
    float behind[3];
    /* The light passes (params.light_passes; SUNLIT__LIGHT_PASS_SLOTS):
     * the radiance booked by kind of lobe at the first scattering, direct
     * or indirect, that scattering's colours, the emission and the
     * environment the camera sees (the latter also with film_transparent,
     * where it is not in `radiance`). */
    float light[SUNLIT__LIGHT_PASS_SLOTS][3];
} sunlit__path_result;

/* Trace one path from a camera ray (origin, unit direction, the clip
 * range along it) with the sample's random numbers. Never fails: a NaN
 * or infinite estimate is dropped (radiance 0) so one bad sample cannot
 * poison a pixel. The scene is committed and read-only; safe from any
 * number of threads, each with its own `thread`. What was dropped is
 * counted in out->dropped. */
void sunlit__integrate(const sunlit_scene *scene, const sunlit__integrator_params *params,
                       const float origin[3], const float direction[3], float t_min,
                       float t_max, sunlit__sampler *sampler, sunlit__integrator_thread *thread,
                       sunlit__path_result *out);

#ifdef __cplusplus
}
#endif

#endif
