/*
 * integrator.c — unidirectional path tracing with next-event estimation
 * and multiple importance sampling (integrator.h; docs/rendering.md,
 * "Integrator").
 *
 * The estimator is Veach's (1997, thesis, ch. 9; PBRT 3rd ed. 14.5.4, 4th
 * ed. 13.4, PathIntegrator): at every vertex with a non-delta lobe, each
 * light is reached by two strategies, its own sampler (next-event
 * estimation) and the BSDF sample that continues the path, and each
 * strategy's contribution is weighted by the power heuristic (beta = 2,
 * Veach eq. 9.13) between the two densities of that light. The lights,
 * each with its own pair of strategies:
 *   - every parallel light, every vertex (a cone light: uniform in its
 *     cone, pdf 1 / solid angle; a delta light: NEE only, weight 1);
 *   - the lighting map (the residual with an extraction): its importance
 *     sampler, pdf sunlit__environment_pdf_f (with the radiance, for an
 *     escaped ray, by sunlit__environment_eval_pdf_f), at every vertex;
 *   - the local emitters (lamps, emissive triangles): one drawn per vertex
 *     by the scene in proportion to power (pdf with the selection
 *     probability); delta lamps NEE only.
 * After a delta bounce (mirror, smooth glass) no light was sampled at the
 * vertex, so whatever the ray reaches counts in full, and an escaping ray
 * sees what the camera sees: the original map, whose sun is the one the
 * extraction turned into a parallel light, so that light is not added
 * again (docs/rendering.md, "Which path picks up which light").
 *
 * Depth: a contribution's depth is the number of surface scatterings on
 * its path (0 for what the camera sees directly, 1 for direct light on the
 * first surface). max_bounces B allows B + 1 scatterings (B = 0: direct
 * light only, Cycles' convention).
 */
#include "integrator.h"
#include "ray_record.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* Russian roulette's smallest survival probability: a path is never
 * divided by more than 20 (PBRT 4th ed. 13.4.3 uses the throughput's
 * largest component; the floor keeps the variance a killed path adds
 * bounded). */
#define RR_MIN_SURVIVAL 0.05f

/* At most this many scatterings are reported in their own depth bin. */
#define LAST_DEPTH (SUNLIT__MAX_DEPTHS - 1)

/* ---- small vector helpers -------------------------------------------------- */

static inline float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void copy3(float d[3], const float s[3])
{
    d[0] = s[0];
    d[1] = s[1];
    d[2] = s[2];
}

static inline float max3(const float v[3])
{
    return fmaxf(v[0], fmaxf(v[1], v[2]));
}

static inline int finite3(const float v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* The power heuristic with beta = 2 (Veach 1997, eq. 9.13), for one sample
 * of each strategy: the weight of the strategy of density `a` against the
 * one of density `b`. */
static inline float power_heuristic(float a, float b)
{
    float a2 = a * a, b2 = b * b;
    if (!(a2 > 0.0f))
        return 0.0f;
    if (isinf(a2))
        return 1.0f;
    return a2 / (a2 + b2);
}

/* ---- the shading frame ------------------------------------------------------ */

/* An orthonormal frame (t, b, n) around a unit n (sampling.h,
 * sunlit__orthonormal_basis). */
typedef struct frame {
    float t[3], b[3], n[3];
} frame;

static void frame_from_normal(const float n[3], frame *f)
{
    sunlit__orthonormal_basis(n, f->t, f->b);
    copy3(f->n, n);
}

static inline void to_local(const frame *f, const float w[3], float l[3])
{
    l[0] = dot3(f->t, w);
    l[1] = dot3(f->b, w);
    l[2] = dot3(f->n, w);
}

static inline void to_world(const frame *f, const float l[3], float w[3])
{
    for (int k = 0; k < 3; ++k)
        w[k] = l[0] * f->t[k] + l[1] * f->b[k] + l[2] * f->n[k];
}

/* ---- the path ---------------------------------------------------------------- */

typedef struct path {
    const sunlit_scene *scene;
    const sunlit_environment *env; /* NULL: black, no environment lights */
    int env_light_count;           /* the first parallel lights are the environment's */
    int parallel_count;
    const sunlit__environment_light *parallel;
    int has_local;
    int light_tree;                /* the local emitters' selection (integrator.h) */
    int env_sampled;               /* the lighting map has a sampler with power */
    sunlit__strategy strategy;
    sunlit__integrator_thread *thread;
    sunlit__sampler *sampler;
    uint32_t dim_base;             /* the current bounce's first Sobol dimension */
    sunlit__path_result *out;
    int film_transparent;          /* escaping camera rays bring back nothing */
    /* The path still sees the background as the film does: a camera ray
     * with film_transparent, and after it only crossings of glass under
     * Transparent Glass (trace_path); escaping, it brings back nothing and
     * takes its throughput out of alpha. */
    int see_through;
    /* The shadow catcher (sunlit__integrate): the view rays are traced
     * in, whether this is the catcher view's path, and whether the path
     * has reached its catcher (contributions from then on are the
     * catcher's: not the matte's in the main path, the catcher pass's in
     * the catcher view's). */
    sunlit__scene_view view;
    int catcher_run;
    int split;
    /* Light groups (sunlit_scene_set_*_light_group): how many the film
     * keeps, the map's group and each parallel light's. */
    int light_groups;
    int map_group;
    const int *parallel_groups;
    /* Bounce visibility (sunlit_scene_set_lamp_bounce_visible): each
     * parallel light's kinds of lobe that do not see it, and the kind of
     * the ray being traced (SUNLIT__RAY_KIND_CAMERA or a sunlit_bounce_ray,
     * which the lobe kinds equal). */
    const unsigned *parallel_invisible;
    int ray;
    /* sunlit_render_params' clamps: the largest |R| + |G| + |B| of one
     * contribution at depth 0 or 1 (direct) and beyond (indirect); 0 none. */
    float clamp_direct;
    float clamp_indirect;
    /* The main path, from its split on, met something of the scene that
     * the catcher view lacks: a ray's closest hit on another instance, a
     * shadow ray not wholly through (blocked or dimmed: by what, Embree's
     * occlusion query does not say), or a draw of another instance's
     * emitter. Until then the catcher view's path, with the same numbers,
     * would trace the same rays to the same ends (sunlit__integrate). */
    int met_scene;
    /* The light passes (params.light_passes): whether the path books its
     * light by kind of lobe, and the kind that drew it on from its first
     * scattering (SUNLIT__LOBE_*; -1 before it). */
    int light_passes;
    int first_lobe;
} path;

/* The Sobol sampler's dimensions (sampler.h), fixed per bounce so that a
 * dimension is the same draw in every sample of a pixel whatever the path
 * did before: the camera takes 0..3 (render.c), bounce b (the vertex after
 * b scatterings) starts at CAMERA_DIMS + b * stride, with stride =
 * BOUNCE_DIMS + 2 x the parallel lights (fixed per scene), and within it:
 *   0, 1  the BSDF's lobe direction (u0, u1)    2  the BSDF's lobe choice
 *   3     Russian roulette                      4, 5  the lighting map
 *   6..8  the local emitter                     9  the first cut-out crossing
 *   10 + 2 i, + 1  parallel light i
 * Pairs start on even dimensions, so each 2D draw is one Sobol pair. The
 * independent sampler ignores the counter (its stream is unchanged). */
#define CAMERA_DIMS 4u
#define BOUNCE_DIMS 10u
#define DIM_BSDF 0u
#define DIM_ROULETTE 3u
#define DIM_MAP 4u
#define DIM_LOCAL 6u
#define DIM_CUTOUT 9u
#define DIM_PARALLEL 10u

static inline void at_dimension(path *p, uint32_t offset)
{
    sunlit__sampler_set_dimension(p->sampler, p->dim_base + offset);
}

/* The path's next uniform number. Never call it twice in one function
 * call's arguments: their order of evaluation is unspecified (C11
 * 6.5.2.2p10; gcc on x86-64 evaluates right to left, clang left to right),
 * so the same seed would give another image with another compiler. Draw
 * into named locals, in the order they are written. */
static inline float next(path *p)
{
    return sunlit__sampler_next(p->sampler);
}

/* The light passes' booking of a contribution c (film.h, "The light
 * passes"): what the camera sees directly as emission or environment; past
 * the first scattering, direct (one scattering) or indirect light under
 * the kind of lobe there: split by `shares` (next-event estimation at that
 * vertex: each kind's part of the BSDF's value, per channel), else under
 * the kind that drew the path on (Cycles books a BSDF-sampled path by the
 * closure it sampled at its first bounce). */
static void book_light_pass(path *p, const float c[3], int depth, int source,
                            const float (*shares)[3])
{
    float(*slot)[3] = p->out->light;
    if (depth == 0) {
        int at = source == SUNLIT__SOURCE_BACKGROUND ? SUNLIT__LIGHT_SLOT_ENVIRONMENT
                                                     : SUNLIT__LIGHT_SLOT_EMISSION;
        for (int k = 0; k < 3; ++k)
            slot[at][k] += c[k];
        return;
    }
    int part = depth == 1 ? 0 : 1;
    if (shares) {
        for (int kind = 0; kind < SUNLIT__LOBE_KINDS; ++kind)
            for (int k = 0; k < 3; ++k)
                slot[3 * kind + part][k] += c[k] * shares[kind][k];
        return;
    }
    int kind = p->first_lobe >= 0 ? p->first_lobe : SUNLIT__LOBE_DIFFUSE;
    for (int k = 0; k < 3; ++k)
        slot[3 * kind + part][k] += c[k];
}

/* Add throughput x radiance x weight to the result, booked under a depth,
 * a source and a light group (-1: none); a non-finite contribution is
 * dropped on its own, so one bad term cannot poison the others, and
 * counted, so that light too
 * bright for float (a lamp of 1e30 seen from 1e-5, a map pixel near
 * FLT_MAX times a large strength) is reported instead of silently black.
 * A zero weight is no contribution: MIS and cones give it to terms that
 * were never meant to count, and 0 x Inf is NaN there. */
static void add_light_split(path *p, const float throughput[3], const float radiance[3],
                            float weight, int depth, int source, int group,
                            const float (*shares)[3])
{
    float c[3];
    for (int k = 0; k < 3; ++k)
        c[k] = throughput[k] * radiance[k] * weight;
    if (!finite3(c)) {
        if (weight != 0.0f)
            ++p->out->dropped;
        return;
    }
    /* Clamp Direct / Indirect as Cycles' film_clamp_light: the camera's
     * view and the first surface's light are direct (its bounce - 1 <= 0),
     * the rest indirect; the whole contribution is scaled, so its colour
     * and its shares of the passes stay. */
    float limit = depth <= 1 ? p->clamp_direct : p->clamp_indirect;
    if (limit > 0.0f) {
        float sum = fabsf(c[0]) + fabsf(c[1]) + fabsf(c[2]);
        if (sum > limit)
            for (int k = 0; k < 3; ++k)
                c[k] *= limit / sum;
    }
    if (p->catcher_run) {
        /* The catcher view's path counts the catcher's light alone: what
         * it met before the catcher is the main path's. */
        if (p->split)
            for (int k = 0; k < 3; ++k)
                p->out->catcher[k] += c[k];
        return;
    }
    ++p->out->contributions;
    for (int k = 0; k < 3; ++k)
        p->out->radiance[k] += c[k];
    if (!p->split)
        for (int k = 0; k < 3; ++k)
            p->out->matte[k] += c[k];
    else
        for (int k = 0; k < 3; ++k)
            p->out->catcher[k] += c[k]; /* the catcher's, until the scene is met */
    if (group >= 0 && group < p->light_groups)
        for (int k = 0; k < 3; ++k)
            p->out->groups[group][k] += c[k];
    if (p->light_passes)
        book_light_pass(p, c, depth, source, shares);
    float y = (float)sunlit__luminance_f(c);
    p->out->energy_by_depth[depth < LAST_DEPTH ? depth : LAST_DEPTH] += y;
    p->out->energy_by_source[source] += y;
}

/* A contribution booked in the light passes by the path's first lobe. */
static inline void add_light(path *p, const float throughput[3], const float radiance[3],
                             float weight, int depth, int source, int group)
{
    add_light_split(p, throughput, radiance, weight, depth, source, group, NULL);
}

/* A lobe's kind names the bounce ray it draws. */
_Static_assert(SUNLIT__LOBE_DIFFUSE == (int)SUNLIT_BOUNCE_DIFFUSE &&
                   SUNLIT__LOBE_GLOSSY == (int)SUNLIT_BOUNCE_GLOSSY &&
                   SUNLIT__LOBE_TRANSMISSION == (int)SUNLIT_BOUNCE_TRANSMISSION,
               "the lobe kinds are the sunlit_bounce_ray values");

/* The closest hit of a ray; ray: SUNLIT__RAY_KIND_CAMERA for one of the
 * camera's, else the kind of lobe that drew it (SUNLIT__LOBE_*, the
 * sunlit_bounce_ray of the same value), for which the instances such rays
 * do not see are not there. */
static int trace(path *p, int ray, const float origin[3], const float direction[3],
                 float t_min, float t_max, sunlit__hit *hit)
{
    ++p->thread->intersection_rays;
    if (p->thread->record)
        sunlit__ray_record_add(p->thread->record, origin, direction, t_min, t_max,
                               SUNLIT__RAY_INTERSECT);
    int found = ray == SUNLIT__RAY_KIND_CAMERA
                    ? sunlit__scene_intersect_camera(p->scene, p->view, origin, direction,
                                                     t_min, t_max, hit)
                    : sunlit__scene_intersect_bounce(p->scene, p->view, (sunlit_bounce_ray)ray,
                                                     origin, direction, t_min, t_max, hit);
    if (p->split && !p->catcher_run && found > 0 && !hit->shadow_catcher)
        p->met_scene = 1;
    return found;
}

/* The fraction of light a shadow ray lets through, per channel into
 * through[3]: 0 or 1, or between them behind cut-outs and thin sheets
 * (scene.h, sunlit__scene_visibility); returns the largest channel. */
static float visibility(path *p, const float origin[3], const float direction[3], float t_max,
                        float through[3])
{
    ++p->thread->occlusion_rays;
    if (p->thread->record)
        sunlit__ray_record_add(p->thread->record, origin, direction, 0.0f, t_max,
                               SUNLIT__RAY_OCCLUDED);
    float largest = sunlit__scene_visibility_in(p->scene, p->view, origin, direction, 0.0f,
                                                t_max, through);
    if (p->split && !p->catcher_run &&
        (through[0] < 1.0f || through[1] < 1.0f || through[2] < 1.0f))
        p->met_scene = 1;
    return largest;
}

/* The lighting map is sampled at every vertex, beside every parallel
 * light. Sampling it with probability q by its share of the power (one-
 * sample light selection, Veach 1997, 9.2.4) was tried and measured: it
 * makes a sample cheaper, but under a smooth sky the map's estimate at a
 * vertex is nearly exact, so the choice's own variance, (1/q - 1) x its
 * square, becomes the pixel's noise. On the car under the CIE clear sky
 * with its sun extracted (bench/blender/bench_speed.py --quick), relative
 * RMSE at 128 samples 0.57% with q = 1/4, 0.43% with q = 0.9, 0.35% with
 * the map at every vertex, for 1.50, 2.03 and 1.82 s: the map every time
 * is 2x as efficient (docs/rendering.md, "The estimator"). */

/* Radiance of parallel light `l` along unit direction d (0 outside its
 * cone; a delta light is never reached by a direction). The containment
 * test is in double: the sun's cone has 1 - cos alpha = 1.08e-5, which a
 * float dot product would resolve to 1 %. */
static int cone_radiance(const sunlit__environment_light *l, const float d[3], float rgb[3])
{
    if (!(l->solid_angle > 0.0))
        return 0;
    double x = d[0], y = d[1], z = d[2];
    double n = sqrt(x * x + y * y + z * z);
    double c = (x * l->direction[0] + y * l->direction[1] + z * l->direction[2]) / n;
    if (c < l->cos_radius)
        return 0;
    for (int k = 0; k < 3; ++k)
        rgb[k] = (float)l->radiance[k];
    return 1;
}

/* One surface vertex: where it is and how directions are seen there. */
typedef struct vertex {
    sunlit__hit hit;
    frame shading;
    float ng[3];   /* geometric normal, front side */
    float wo[3];   /* world, towards where the path came from */
    float wo_local[3];
    /* The kinds of lobe left out here (bit SUNLIT__LOBE_*: the caustics
     * switches, at a surface a diffuse ray reached): no light sample
     * reaches them, and a path they draw ends. */
    unsigned excluded;
} vertex;

/* The shading frame of a hit. A shading normal that puts wo on the other
 * side than the geometric normal does (grazing views of smooth-shaded
 * meshes) is replaced by the geometric one for this vertex: the material
 * would otherwise see the surface from the wrong side. */
static void vertex_setup(vertex *v, const float ray_dir[3])
{
    copy3(v->ng, v->hit.geometric_normal);
    for (int k = 0; k < 3; ++k)
        v->wo[k] = -ray_dir[k];
    const float *ns = v->hit.shading_normal;
    float cg = dot3(v->wo, v->ng), cs = dot3(v->wo, ns);
    if ((cg > 0.0f) != (cs > 0.0f) || cs == 0.0f)
        ns = v->ng;
    frame_from_normal(ns, &v->shading);
    to_local(&v->shading, v->wo, v->wo_local);
}

/* A direction wi (world) is usable at v when the shading frame and the
 * geometry agree on which side of the surface it lies: a direction below
 * the geometric surface is never lit through it as a reflection, nor one
 * above it as a transmission (Veach 1997, sec. 5.3; PBRT 3rd ed. 9.1's
 * reflect test). wi_local receives it in the shading frame. */
static int direction_consistent(const vertex *v, const float wi[3], float wi_local[3])
{
    to_local(&v->shading, wi, wi_local);
    float cg = dot3(wi, v->ng);
    return cg != 0.0f && wi_local[2] != 0.0f && (cg > 0.0f) == (wi_local[2] > 0.0f);
}

/* A light direction (wi_local, shading frame) that the shading normal
 * reflects but the flat face does not see (below it), on a smooth-shaded
 * triangle of an instance with a geometry offset: Cycles evaluates the
 * BSDF against the shading normal alone (closure/bsdf.h, bsdf_eval: light
 * "leaks" through the flat geometry near the terminator on purpose) and
 * lets the shadow ray from the lifted origin decide, which is what removes
 * the faceted terminator (scene.h, sunlit__shadow_ray_origin; without the
 * offset a closed mesh shadows these points itself). Without a geometry
 * offset such light stays rejected (direction_consistent), so scenes that
 * do not ask for the offset render as before. */
static inline int terminator_light(const vertex *v, const float wi_local[3])
{
    return v->hit.terminator_offset > 0.0f && wi_local[2] != 0.0f &&
           (wi_local[2] > 0.0f) == (v->wo_local[2] > 0.0f);
}

/* The shading offset's factor (scene.h, sunlit__shading_offset_factor) for
 * a direction wi_local (shading frame) leaving v: Cycles shifts the cosine
 * of reflections only (closure/bsdf.h, bsdf_eval and bsdf_sample: the
 * directions on the viewer's side of the closure's normal); 1 for a
 * transmission and for an instance without a shading offset. */
static inline float shading_offset(const vertex *v, const float wi_local[3])
{
    float m = v->hit.shading_offset_multiplier;
    if (!(m > 1.0f) || (wi_local[2] > 0.0f) != (v->wo_local[2] > 0.0f))
        return 1.0f;
    return sunlit__shading_offset_factor(fabsf(wi_local[2]), m);
}

/* Each kind of lobe's share of a BSDF value per channel (0 where the
 * value is), for the light passes' split of next-event estimation, the
 * kinds in `invisible` (bit SUNLIT__LOBE_*) left out of the value and at
 * share 0; shares may be NULL. visible_value, when not NULL, receives the
 * value of the kinds left in. */
static void lobe_shares(const sunlit__material *m, const float wo[3], const float wi[3],
                        unsigned invisible, float (*shares)[3], float visible_value[3])
{
    float lobes[SUNLIT__LOBE_KINDS][3];
    sunlit__material_eval_lobes(m, wo, wi, lobes);
    for (int k = 0; k < 3; ++k) {
        float total = 0.0f;
        for (int kind = 0; kind < SUNLIT__LOBE_KINDS; ++kind)
            if (!(invisible >> kind & 1u))
                total += lobes[kind][k];
        if (visible_value)
            visible_value[k] = total;
        for (int kind = 0; shares && kind < SUNLIT__LOBE_KINDS; ++kind)
            shares[kind][k] =
                total > 0.0f && !(invisible >> kind & 1u) ? lobes[kind][k] / total : 0.0f;
    }
}

/* Whether rays of kind `ray` see a light whose bounce_invisible is
 * `invisible` (the camera's visibility is the lamps' own flag). */
static inline int ray_sees(int ray, unsigned invisible)
{
    return ray < 0 || !(invisible >> ray & 1u);
}

/* f |cos| at v for world direction wi (with the shading offset's shift),
 * and the BSDF's density of it (0 for an inconsistent direction). The
 * shift changes the value only, not the density, as in Cycles. shares,
 * when not NULL, receives each kind of lobe's share of the value.
 * invisible: the kinds of lobe the light does not reach (bit k: SUNLIT__
 * LOBE_ k), left out of the value as Cycles' light visibility excludes
 * closures from bsdf_eval; the density stays the whole BSDF's, which is
 * what a BSDF-sampled ray of a visible kind is weighted against. */
static int vertex_eval(const vertex *v, const float wi[3], unsigned invisible, float value[3],
                       float *pdf, float (*shares)[3])
{
    float l[3];
    if (!direction_consistent(v, wi, l) && !terminator_light(v, l))
        return 0;
    invisible |= v->excluded;
    if (invisible) {
        lobe_shares(v->hit.material, v->wo_local, l, invisible, shares, value);
    } else {
        sunlit__material_eval(v->hit.material, v->wo_local, l, value);
        if (shares)
            lobe_shares(v->hit.material, v->wo_local, l, 0u, shares, NULL);
    }
    float shift = shading_offset(v, l);
    if (shift != 1.0f)
        for (int k = 0; k < 3; ++k)
            value[k] *= shift;
    if (!(max3(value) > 0.0f))
        return 0;
    *pdf = sunlit__material_pdf(v->hit.material, v->wo_local, l);
    return 1;
}

/* At most this many parallel lights have their shadow rays deferred past
 * the map's draw (sample_lights); more are traced at once. Extraction
 * gives one to a few. */
#define DEFERRED_PARALLEL 8

/* A parallel light's estimate, waiting for its shadow ray. */
typedef struct parallel_pending {
    float wi[3], weight[3], value[3], mis;
    int group;
    float shares[SUNLIT__LOBE_KINDS][3]; /* the light passes' split, when split */
    int split;
} parallel_pending;

static void parallel_finish(path *p, const vertex *v, const parallel_pending *q,
                            const float throughput[3], int depth)
{
    float origin[3];
    sunlit__shadow_ray_origin(&v->hit, q->wi, origin);
    float through[3];
    if (!(visibility(p, origin, q->wi, INFINITY, through) > 0.0f))
        return;
    float t[3];
    for (int k = 0; k < 3; ++k)
        t[k] = throughput[k] * q->value[k] * through[k];
    add_light_split(p, t, q->weight, q->mis, depth, SUNLIT__SOURCE_PARALLEL, q->group,
                    q->split ? (const float(*)[3])q->shares : NULL);
}

/* Next-event estimation at v, whose path carries `throughput` and whose
 * contributions count at `depth` scatterings.
 *
 * Order of work. The map's draw is three dependent loads from tables too
 * big for the caches (environment.h, sample_begin_f); each is started as
 * early as it can be and waited for as late: the row's guide entry before
 * the parallel lights' shadow rays, the pixel's rgb before the map's own
 * shadow ray. The random numbers are drawn, and the contributions added,
 * in the order of a straight loop (parallel lights, map, local emitter),
 * so the estimate is bit for bit that of doing each light in turn. */
static void sample_lights(path *p, const vertex *v, const float throughput[3], int depth)
{
    const int mis = p->strategy == SUNLIT__STRATEGY_MIS;
    const int bsdf_only = p->strategy == SUNLIT__STRATEGY_BSDF_ONLY;
    float value[3], pdf_b, origin[3];
    /* At the first scattering the light passes split the estimate by kind
     * of lobe; further on a contribution follows the path's first lobe. */
    const int split = p->light_passes && depth == 1;
    float shares[SUNLIT__LOBE_KINDS][3];
    float(*want)[3] = split ? shares : NULL;

    /* Every parallel light, every vertex: a sun's direct light is then
     * exact for a delta and nearly noise-free for a cone. */
    parallel_pending pending[DEFERRED_PARALLEL];
    int pending_count = 0;
    for (int i = 0; i < p->parallel_count; ++i) {
        const sunlit__environment_light *l = &p->parallel[i];
        int delta = !(l->solid_angle > 0.0);
        if (!delta && bsdf_only)
            continue;
        double dd[3], wd[3], pdf_l;
        at_dimension(p, DIM_PARALLEL + 2u * (uint32_t)i);
        /* Two statements: the order of a call's arguments is unspecified
         * (gcc and clang differ), and the image must not depend on it. */
        const float u0 = next(p), u1 = next(p);
        sunlit__environment_light_sample(l, u0, u1, dd, wd, &pdf_l);
        parallel_pending q;
        q.wi[0] = (float)dd[0];
        q.wi[1] = (float)dd[1];
        q.wi[2] = (float)dd[2];
        q.weight[0] = (float)wd[0];
        q.weight[1] = (float)wd[1];
        q.weight[2] = (float)wd[2];
        q.split = split;
        unsigned invisible = p->parallel_invisible ? p->parallel_invisible[i] : 0u;
        if (!(max3(q.weight) > 0.0f) ||
            !vertex_eval(v, q.wi, invisible, q.value, &pdf_b, split ? q.shares : NULL))
            continue;
        q.mis = (delta || !mis) ? 1.0f : power_heuristic((float)pdf_l, pdf_b);
        q.group = p->parallel_groups[i];
        if (pending_count < DEFERRED_PARALLEL)
            pending[pending_count++] = q;
        else
            parallel_finish(p, v, &q, throughput, depth);
    }

    /* The lighting map through its importance sampler. */
    const int map = p->env_sampled && !bsdf_only;
    sunlit__environment_draw draw;
    if (map) {
        at_dimension(p, DIM_MAP);
        const float u0 = next(p), u1 = next(p);
        sunlit__environment_sample_begin_f(p->env, u0, u1, &draw);
    }
    for (int i = 0; i < pending_count; ++i)
        parallel_finish(p, v, &pending[i], throughput, depth);
    if (map) {
        float wi[3], rgb[3];
        float pdf_e = sunlit__environment_sample_end_f(p->env, &draw, wi);
        /* A pixel the sampler draws has weight, so light (pdf > 0 implies
         * rgb > 0 with env_sampled's strength > 0); the rgb is read after
         * the shadow ray, which hides its fetch. */
        if (pdf_e > 0.0f && vertex_eval(v, wi, 0u, value, &pdf_b, want)) {
            sunlit__shadow_ray_origin(&v->hit, wi, origin);
            float through[3];
            if (visibility(p, origin, wi, INFINITY, through) > 0.0f) {
                sunlit__environment_pixel_rgb_f(p->env, &draw, rgb);
                float w = mis ? power_heuristic(pdf_e, pdf_b) : 1.0f;
                float t[3];
                for (int k = 0; k < 3; ++k)
                    t[k] = throughput[k] * value[k] / pdf_e * through[k];
                if (max3(rgb) > 0.0f)
                    add_light_split(p, t, rgb, w, depth, SUNLIT__SOURCE_ENVIRONMENT,
                                    p->map_group, (const float(*)[3])want);
            }
        }
    }

    /* One local emitter. */
    if (p->has_local) {
        sunlit__local_light_sample s;
        at_dimension(p, DIM_LOCAL);
        float u0 = next(p), u1 = next(p), u2 = next(p);
        /* The catcher view has no emission but its catchers' (Cycles'
         * light.h: mesh lights of other objects are skipped on the shadow
         * catcher's path): another instance's triangle, once drawn, gives
         * nothing, which leaves the estimate of the rest unbiased. */
        int drawn = sunlit__scene_sample_local_light(p->scene, v->hit.position, v->ng, p->light_tree,
                                                     u0, u1, u2, &s);
        int other = drawn && s.instance_id >= 0 &&
                    !sunlit__scene_instance_is_catcher(p->scene, s.instance_id);
        if (other && p->split && !p->catcher_run)
            p->met_scene = 1;
        if (drawn && !(p->catcher_run && other)) {
            int delta = !(s.pdf_w > 0.0f);
            if ((delta || !bsdf_only) &&
                vertex_eval(v, s.direction, s.bounce_invisible, value, &pdf_b, want)) {
                sunlit__shadow_ray_origin(&v->hit, s.direction, origin);
                /* Stop short of the emitter itself: 1e-4 of the distance
                 * clears its own surface at any scene scale. */
                float through[3];
                if (visibility(p, origin, s.direction, s.distance * (1.0f - 1e-4f), through) >
                    0.0f) {
                    float w = (delta || !mis) ? 1.0f : power_heuristic(s.pdf_w, pdf_b);
                    float t[3];
                    for (int k = 0; k < 3; ++k)
                        t[k] = throughput[k] * value[k] * through[k];
                    add_light_split(p, t, s.weight, w, depth, s.source_kind, s.light_group,
                                    (const float(*)[3])want);
                }
            }
        }
    }
}

/* The weight of a BSDF-sampled ray's light of NEE density pdf_l, the ray
 * drawn with density pdf_b (delta_bounce: drawn by a delta lobe, which NEE
 * cannot reach). */
static inline float bsdf_weight(const path *p, int delta_bounce, float pdf_b, float pdf_l)
{
    if (delta_bounce)
        return 1.0f;
    switch (p->strategy) {
    case SUNLIT__STRATEGY_MIS:
        return power_heuristic(pdf_b, pdf_l);
    case SUNLIT__STRATEGY_BSDF_ONLY:
        return 1.0f;
    case SUNLIT__STRATEGY_LIGHTS_ONLY:
        return pdf_l > 0.0f ? 0.0f : 1.0f;
    }
    return 0.0f;
}

/* What a ray that escapes the scene sees. camera_view: a camera ray or
 * one after a delta bounce (the original map; the sun lamps' discs), else
 * the lighting map and every cone light containing the direction, each
 * weighted against its own sampler. */
static void escape(path *p, const float throughput[3], const float d[3], int camera_view,
                   int delta_bounce, float pdf_b, int depth,
                   const sunlit__environment_pixel *located)
{
    float rgb[3];
    if (camera_view) {
        if (p->env) {
            sunlit__environment_eval_f(p->env, d, 1, rgb);
            add_light(p, throughput, rgb, 1.0f, depth, SUNLIT__SOURCE_BACKGROUND, p->map_group);
        }
        /* The environment's own lights are inside the original map; the
         * sun lamps are not, and a mirror shows their discs. Camera rays
         * do not see sun lamps (Cycles' default). */
        if (depth > 0)
            for (int i = p->env_light_count; i < p->parallel_count; ++i)
                if (ray_sees(p->ray, p->parallel_invisible[i]) &&
                    cone_radiance(&p->parallel[i], d, rgb))
                    add_light(p, throughput, rgb, 1.0f, depth, SUNLIT__SOURCE_PARALLEL,
                              p->parallel_groups[i]);
        return;
    }
    if (p->env) {
        /* Radiance and the sampler's density from one pixel lookup, the
         * pixel located before the ray was traced (sunlit__integrate). */
        float pdf_e;
        sunlit__environment_eval_pdf_located_f(p->env, located, 0, rgb, &pdf_e);
        if (max3(rgb) > 0.0f) {
            if (!p->env_sampled)
                pdf_e = 0.0f;
            add_light(p, throughput, rgb, bsdf_weight(p, delta_bounce, pdf_b, pdf_e), depth,
                      SUNLIT__SOURCE_ENVIRONMENT, p->map_group);
        }
    }
    for (int i = 0; i < p->parallel_count; ++i) {
        const sunlit__environment_light *l = &p->parallel[i];
        if (ray_sees(p->ray, p->parallel_invisible[i]) && cone_radiance(l, d, rgb))
            add_light(p, throughput, rgb,
                      bsdf_weight(p, delta_bounce, pdf_b, (float)(1.0 / l->solid_angle)),
                      depth, SUNLIT__SOURCE_PARALLEL, p->parallel_groups[i]);
    }
}

/* The most lamps one ray picks up (the nearest ones). */
#define MAX_LAMPS_ON_RAY 16

/* Lamps with a surface on the ray between t_min and t_end. They are not
 * Embree geometry and do not stop the ray (as in Cycles): shadow rays pass
 * them too, so both strategies see the same scene. The lamp query has no
 * t_min, so a camera ray's clip start moves its origin. */
static void pick_up_lamps(path *p, const float origin[3], const float dir[3], float t_min,
                          float t_end, const float throughput[3], int depth, int delta_bounce,
                          float pdf_b, const float from[3], const float from_normal[3])
{
    if (!p->has_local)
        return;
    const int camera_ray = depth == 0;
    const int camera_view = camera_ray || delta_bounce;
    float lo[3];
    for (int k = 0; k < 3; ++k)
        lo[k] = origin[k] + t_min * dir[k];
    float reach = t_end - t_min;
    if (!(reach > 0.0f))
        return;
    /* Every lamp on the ray, not only the nearest: lamps do not stop
     * rays, and next-event estimation reaches a lamp behind another, so
     * MIS needs the BSDF ray to find it too. */
    sunlit__lamp_hit hits[MAX_LAMPS_ON_RAY];
    int n = sunlit__scene_lamps_on_ray(p->scene, lo, dir, reach, p->ray, from, from_normal,
                                       p->light_tree, hits, MAX_LAMPS_ON_RAY);
    for (int i = 0; i < n; ++i)
        add_light(p, throughput, hits[i].radiance,
                  camera_view ? 1.0f : bsdf_weight(p, 0, pdf_b, hits[i].pdf_w), depth,
                  SUNLIT__SOURCE_LAMPS, hits[i].light_group);
}

/* Light the current ray reaches at its end (lamps in front of the hit, the
 * hit's emission, or the sky when it escapes), booked at `depth`. */
/* The environment a camera ray sees through a transparent film: not in
 * the combined pass, but in the Environment pass (Cycles writes it so that
 * the background can be composited back). */
static void book_background(path *p, const float throughput[3], const float dir[3])
{
    float rgb[3], c[3];
    sunlit__environment_eval_f(p->env, dir, 1, rgb);
    for (int k = 0; k < 3; ++k)
        c[k] = throughput[k] * rgb[k];
    if (finite3(c))
        book_light_pass(p, c, 0, SUNLIT__SOURCE_BACKGROUND, NULL);
}

static void pick_up(path *p, const float origin[3], const float dir[3], float t_min,
                    float t_max, int hit_any, const sunlit__hit *hit, const float throughput[3],
                    int depth, int delta_bounce, float pdf_b, const float prev_position[3],
                    const float prev_normal[3],
                    const sunlit__environment_pixel *located)
{
    const int camera_ray = depth == 0;
    const int camera_view = camera_ray || delta_bounce;

    pick_up_lamps(p, origin, dir, t_min, hit_any ? hit->t : t_max, throughput, depth,
                  delta_bounce, pdf_b, prev_position, prev_normal);

    if (!hit_any) {
        /* A transparent film shows no background: alpha (the share of
         * camera rays that hit) carries what covers it; through glass
         * (Transparent Glass) alpha loses what the glass lets through. */
        if (!p->see_through) {
            escape(p, throughput, dir, camera_view, delta_bounce, pdf_b, depth, located);
            return;
        }
        if (!camera_ray) {
            float through = (throughput[0] + throughput[1] + throughput[2]) / 3.0f;
            if (isfinite(through))
                p->out->alpha = fmaxf(0.0f, p->out->alpha - through);
        }
        if (p->light_passes && !p->catcher_run && p->env)
            book_background(p, throughput, dir);
        return;
    }

    /* Emission towards the ray, from the front side of the geometry (the
     * side the emitter sampler lights). */
    /* Emission a program drives is not in the emitter sampler (lights.c):
     * BSDF rays alone find it, with full weight. */
    const int emission_bound = hit->material->input[SUNLIT__INPUT_EMISSION] >= 0;
    if (hit->emissive_index != SUNLIT__NOT_EMISSIVE || emission_bound) {
        float le[3], wo_g[3] = {0.0f, 0.0f, -dot3(dir, hit->geometric_normal)};
        sunlit__material_emission(hit->material, wo_g, le);
        if (max3(le) > 0.0f) {
            float w = 1.0f;
            if (!camera_view && !emission_bound) {
                float pdf_l = sunlit__scene_emissive_pdf(p->scene, prev_position, prev_normal,
                                                         p->light_tree, dir, hit);
                w = bsdf_weight(p, 0, pdf_b, pdf_l);
            }
            add_light(p, throughput, le, w, depth, SUNLIT__SOURCE_EMISSION, hit->light_group);
        }
    }
}

/* ---- materials evaluated at the hit ------------------------------------------ */

/* At most this many cut-out surfaces are passed between two scatterings
 * (as shadow rays do, intersect.c); the next one is treated as opaque. */
#define MAX_CUTOUT_CROSSINGS 64

/* A number in [0, 1) for the k-th cut-out crossing after the first, drawn
 * from the first's (a 32-bit integer hash, Jarzynski & Olano, "Hash
 * Functions for GPU Rendering", JCGT 9(3), 2020, PCG): the sampler's
 * dimensions are fixed per bounce, and these decisions are rare. */
static float crossing_number(float first, int k)
{
    uint32_t bits;
    memcpy(&bits, &first, sizeof bits);
    uint32_t state = bits * 747796405u + 2891336453u + (uint32_t)k * 2654435769u;
    uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    word = (word >> 22u) ^ word;
    return (float)(word >> 8) * 0x1p-24f;
}

/* A material whose inputs a program drives, at `hit` seen along `dir`:
 * the program runs, the coverage decides whether the ray passes (0: a hole
 * here, stochastically with probability 1 - coverage, an unbiased estimate
 * of the blend Cycles makes with a Transparent BSDF), the normal input
 * replaces the shading normal (bent by Cycles' ensure_valid_reflection so
 * no reflection leaves below the surface), and the BSDF gets the values
 * (material.h, sunlit__material_at). Returns 1 for a surface to scatter on. */
static int shade_hit(path *p, sunlit__hit *hit, const float dir[3], float footprint,
                     sunlit__bsdf_storage *storage, int *crossings, float *first_number)
{
    const sunlit__material *m = hit->material;
    if (!m->shader)
        return 1;
    sunlit__shading_point sp;
    sunlit__scene_shading_point(hit, dir, footprint * m->shader->bump_filter_width,
                                m->shader->needs, &sp);
    float registers[SUNLIT__MAX_REGISTERS][4];
    sunlit__shader_run(m->shader, &sp, registers);
    if (m->alpha_input >= 0 && *crossings < MAX_CUTOUT_CROSSINGS) {
        float coverage = registers[m->alpha_input][0];
        coverage = coverage > 0.0f ? coverage : 0.0f; /* NaN: a hole */
        if (coverage < 1.0f) {
            float u;
            if (*crossings == 0) {
                at_dimension(p, DIM_CUTOUT);
                u = next(p);
                *first_number = u;
            } else {
                u = crossing_number(*first_number, *crossings);
            }
            if (u >= coverage) {
                ++*crossings;
                return 0;
            }
        }
    }
    if (m->normal_input >= 0) {
        float n[3];
        copy3(n, registers[m->normal_input]);
        float len = sqrtf(dot3(n, n));
        if (len > 0.0f && isfinite(len)) {
            for (int k = 0; k < 3; ++k)
                n[k] /= len;
            /* The program's normal faces the viewer (Cycles' sd->N); the
             * hit's faces the front of the triangle. */
            sunlit__ensure_valid_reflection(sp.geometric_normal, sp.incoming, n);
            float side = sp.backfacing ? -1.0f : 1.0f;
            for (int k = 0; k < 3; ++k)
                hit->shading_normal[k] = side * n[k];
        }
    }
    hit->material = sunlit__material_at(m, (const float(*)[4])registers, storage);
    return 1;
}

/* The AO pass's sample at the camera path's first surface v (Cycles'
 * integrate_surface_ao_pass): one cosine-distributed direction about the
 * shading normal turned to the viewer (Malley's method: a uniform point of
 * the unit disc, r = sqrt(u0), lifted to the hemisphere), 1 when a shadow
 * ray meets nothing within `distance`. Its numbers come from a dimension
 * past every one the path can take (the bounce after the last; the
 * independent sampler's next two, its state then put back), so that the
 * path draws what it draws without the AO pass. */
static float ambient_occlusion(path *p, const vertex *v, uint32_t unused_dimension,
                               float distance)
{
    /* The sampler as it was, after: the independent sampler has no
     * dimensions, and its stream must go on as without the AO ray. */
    sunlit__sampler saved_sampler = *p->sampler;
    uint32_t saved = p->dim_base;
    p->dim_base = unused_dimension;
    at_dimension(p, 0);
    const float u0 = next(p), u1 = next(p);
    p->dim_base = saved;
    *p->sampler = saved_sampler;
    float r = sqrtf(u0), phi = 6.28318531f * u1;
    float local[3] = {r * cosf(phi), r * sinf(phi), sqrtf(fmaxf(0.0f, 1.0f - u0))};
    if (v->wo_local[2] < 0.0f)
        local[2] = -local[2];
    float wi[3], check[3], origin[3];
    to_world(&v->shading, local, wi);
    if (!direction_consistent(v, wi, check))
        return 0.0f;
    sunlit__shadow_ray_origin(&v->hit, wi, origin);
    float through[3];
    return visibility(p, origin, wi, distance, through) > 0.0f ? 1.0f : 0.0f;
}

/* The denoising passes from the first vertex with a smooth lobe (or an
 * emitter): its shading normal turned towards the viewer and its albedo. */
static void record_albedo(sunlit__path_result *out, const vertex *v,
                          const sunlit__bsdf_sample *s)
{
    const float *ns = v->shading.n;
    float side = dot3(ns, v->wo) < 0.0f ? -1.0f : 1.0f;
    for (int k = 0; k < 3; ++k)
        out->normal[k] = side * ns[k];
    sunlit__bsdf_albedo(v->hit.material, v->wo_local[2], s, out->albedo);
}

/* One path of a camera sample in `view` (the whole scene, or the
 * catchers alone for catcher_run), its light into *out; returns the path's
 * met_scene. */
static int trace_path(const sunlit_scene *scene, const sunlit__integrator_params *params,
                       const float origin_in[3], const float direction_in[3], float t_min,
                       float t_max, sunlit__sampler *sampler, sunlit__integrator_thread *thread,
                       sunlit__scene_view view, sunlit__path_result *out)
{
    path p;
    p.scene = scene;
    p.env = sunlit__scene_environment(scene);
    p.env_light_count = p.env ? p.env->light_count : 0;
    p.parallel_count = sunlit__scene_parallel_light_count(scene);
    p.parallel = sunlit__scene_parallel_lights(scene);
    p.has_local = sunlit__scene_has_local_lights(scene);
    p.light_tree = params->light_tree;
    p.env_sampled = p.env && p.env->lighting_power > 0.0 && p.env->strength > 0.0;
    p.strategy = params->strategy;
    p.thread = thread;
    p.sampler = sampler;
    p.dim_base = CAMERA_DIMS;
    p.out = out;
    p.film_transparent = params->film_transparent;
    p.see_through = params->film_transparent;
    p.view = view;
    p.light_groups = params->light_groups;
    p.map_group = sunlit__scene_map_light_group(scene);
    p.parallel_groups = sunlit__scene_parallel_light_groups(scene);
    p.parallel_invisible = sunlit__scene_parallel_invisible(scene);
    p.ray = SUNLIT__RAY_KIND_CAMERA;
    p.clamp_direct = params->clamp_direct;
    p.clamp_indirect = params->clamp_indirect;
    p.catcher_run = view == SUNLIT__VIEW_CATCHERS;
    p.split = 0;
    p.met_scene = 0;
    p.light_passes = params->light_passes && !p.catcher_run;
    p.first_lobe = -1;
    const int catchers = sunlit__scene_has_catchers(scene);
    const uint32_t dim_stride = BOUNCE_DIMS + 2u * (uint32_t)p.parallel_count;

    const int max_scatterings = (params->max_bounces < 0 ? 0 : params->max_bounces) + 1;
    float throughput[3] = {1.0f, 1.0f, 1.0f};
    float origin[3], dir[3];
    copy3(origin, origin_in);
    copy3(dir, direction_in);
    float ray_t_min = t_min, ray_t_max = t_max;

    int depth = 0;        /* scatterings before the current ray */
    int delta_bounce = 0; /* the current ray left a delta lobe */
    int ray_lobe = SUNLIT__LOBE_DIFFUSE; /* the kind of lobe that drew it */
    float pdf_b = 0.0f;   /* the density that drew the current ray */
    /* The smallest density of the path's non-delta bounces (Cycles'
     * min_ray_pdf), for Filter Glossy. */
    float min_ray_pdf = INFINITY;
    float prev_position[3] = {0.0f, 0.0f, 0.0f};
    /* Its geometric normal, which the light tree weighed its sample by. */
    float prev_normal[3] = {0.0f, 0.0f, 1.0f};
    int albedo_done = 0;
    /* The per-hit BSDF of a material with inputs (its storage outlives the
     * vertex that points at it), and the cut-outs passed since the last
     * scattering. */
    float eta_scale = 1.0f; /* the product of the crossed interfaces' (eta_t / eta_i)^2 */
    float travelled = 0.0f; /* path length to the current ray's origin */
    sunlit__bsdf_storage bsdf_storage;
    int crossings = 0;
    int straight_run = 0; /* thin sheets passed straight since the last scattering */
    float crossing_first = 0.0f;

    for (;;) {
        /* A ray that sees the lighting map if it escapes: find its pixel
         * now, so that the lookup's cache miss overlaps the trace. */
        sunlit__environment_pixel located;
        if (p.env && depth > 0 && !delta_bounce)
            sunlit__environment_locate_f(p.env, dir, &located);
        sunlit__hit hit;
        p.ray = depth == 0 ? SUNLIT__RAY_KIND_CAMERA : ray_lobe;
        int hit_any = trace(&p, p.ray, origin, dir,
                            ray_t_min, ray_t_max, &hit);
        if (hit_any == SUNLIT__RAY_REFUSED) {
            /* A ray past Embree's range (scene.h): the path ends, and what
             * it would have gathered counts as dropped. */
            out->dropped += 1;
            break;
        }
        /* Alpha as Cycles has it: on a transparent film the share of
         * camera rays that hit something; on an opaque film the background
         * is opaque too, and only holdouts (below) take alpha away. */
        if (depth == 0)
            out->alpha = hit_any || !p.film_transparent ? 1.0f : 0.0f;
        if (depth == 0 && hit_any > 0 && hit.holdout) {
            /* A held-out instance seen by the camera (sunlit_scene_set_
             * instance_holdout): the lamps before it, then a hole: no
             * light, no coverage. Other rays see it as it is, and no
             * camera ray meets it if the camera does not see it (trace). */
            pick_up_lamps(&p, origin, dir, ray_t_min, hit.t, throughput, depth, delta_bounce,
                          pdf_b, prev_position, prev_normal);
            out->alpha = 0.0f;
            break;
        }
        p.dim_base = CAMERA_DIMS + (uint32_t)depth * dim_stride;
        /* The ray's footprint at the hit: the pixel's cone over the
         * distance the path has travelled (a cone-width estimate; curved
         * surfaces, which widen it, are ignored). */
        float footprint = 0.0f;
        if (hit_any > 0)
            footprint = params->pixel_width + params->pixel_spread * (travelled + hit.t);
        const sunlit__material *bump_root = hit_any > 0 ? hit.material : NULL;
        float unbent[3] = {0.0f, 0.0f, 1.0f}; /* the interpolated normal, before any map */
        if (hit_any > 0)
            copy3(unbent, hit.shading_normal);
        int bump_shadowing = hit_any > 0 && bump_root->shader && bump_root->normal_input >= 0
                                 ? bump_root->bump_shadowing
                                 : 0;
        /* A hit past the last scattering only brings back its emission:
         * its program runs only if the emission or the coverage read it. */
        const sunlit__material *hm = hit_any > 0 ? hit.material : NULL;
        /* Past the last scattering a thin sheet can still be passed
         * straight (below): the ray that reaches it goes on. */
        const int straight_capable = hm && depth > 0 && sunlit__bsdf_has_straight(hm);
        int shade = hm && hm->shader &&
                    (depth < max_scatterings || hm->alpha_input >= 0 ||
                     hm->input[SUNLIT__INPUT_EMISSION] >= 0 || straight_capable);
        /* A hole in a cut-out: the lamps before it, then the same ray
         * goes on from just past the surface, with the same depth,
         * throughput and density (nothing scattered). */
        if (shade && !shade_hit(&p, &hit, dir, footprint, &bsdf_storage, &crossings,
                                &crossing_first)) {
            pick_up_lamps(&p, origin, dir, ray_t_min, hit.t, throughput, depth, delta_bounce,
                          pdf_b, prev_position, prev_normal);
            float through[3];
            sunlit__offset_ray_origin(hit.position, hit.geometric_normal, dir, through);
            copy3(origin, through);
            ray_t_max = isinf(ray_t_max) ? ray_t_max : fmaxf(ray_t_max - hit.t, 0.0f);
            ray_t_min = 0.0f;
            travelled += hit.t;
            continue;
        }
        if (depth == 0 && hit_any > 0) {
            /* The Holdout shader the camera sees (sunlit.h,
             * SUNLIT_MATERIAL_HOLDOUT): its weight leaves the alpha, the
             * rest of the material renders (its holdout leaves are black);
             * held out entirely, the surface is a hole as a held-out
             * instance is. */
            float held = sunlit__bsdf_holdout_weight(hit.material);
            if (held > 0.0f) {
                out->alpha = 1.0f - held;
                if (held >= 1.0f) {
                    pick_up_lamps(&p, origin, dir, ray_t_min, hit.t, throughput, depth,
                                  delta_bounce, pdf_b, prev_position, prev_normal);
                    break;
                }
            }
        }
        if (depth == 0 && hit_any > 0 && !p.catcher_run) {
            out->first_hit = 1;
            copy3(out->first_position, hit.position);
            out->first_instance = hit.instance_id;
            out->first_material = hit.material_index;
            {
                /* The shading normal as the hit has it (after the
                 * program's normal map), turned to the viewer. */
                const float *n = hit.shading_normal;
                float side = dot3(n, dir) > 0.0f ? -1.0f : 1.0f;
                for (int k = 0; k < 3; ++k)
                    out->first_normal[k] = side * n[k];
            }
            if (hit.has_uv) {
                out->first_uv[0] = hit.uv[0];
                out->first_uv[1] = hit.uv[1];
                out->first_uv[2] = 1.0f;
            }
        }
        if (catchers && depth == 0 && hit_any > 0 && hit.shadow_catcher && !p.split) {
            /* The camera ray's first surface is a shadow catcher: from
             * here on the light is the catcher's (its own emission too, as
             * Cycles splits before shading). */
            p.split = 1;
            if (!p.catcher_run) {
                out->catcher_hit = 1;
                if (p.env && !p.film_transparent)
                    sunlit__environment_eval_f(p.env, dir, 1, out->behind);
            }
        }
        pick_up(&p, origin, dir, ray_t_min, ray_t_max, hit_any, &hit, throughput, depth,
                delta_bounce, pdf_b, prev_position, prev_normal, &located);
        /* The hit would be scattering depth + 1: beyond max_bounces + 1 the
         * ray only brought back what it reached (the BSDF half of the last
         * vertex's direct light), or, at a thin sheet, what lies past it
         * (a straight transmission is no scattering; any other lobe the
         * sheet draws ends the path there). */
        const int at_limit = depth >= max_scatterings;
        if (!hit_any || (at_limit && !straight_capable))
            break;

        /* Filter Glossy (Cycles' shade_surface: blur_pdf = filter_glossy
         * x min_ray_pdf, the kernel's filter_glossy being 1 / blur_glossy):
         * after bounces whose smallest density p is under the setting, the
         * glossy lobes take alpha >= 0.5 sqrt(1 - p / setting). */
        if (params->filter_glossy > 0.0f && min_ray_pdf < params->filter_glossy) {
            if (hit.material == bump_root)
                bsdf_storage.used = 0; /* nothing of this hit's there yet */
            float alpha_min = 0.5f * sqrtf(1.0f - min_ray_pdf / params->filter_glossy);
            hit.material = sunlit__material_blur(hit.material, alpha_min, &bsdf_storage);
        }
        vertex v;
        v.hit = hit;
        vertex_setup(&v, dir);
        v.excluded = depth > 0 && p.ray == SUNLIT__LOBE_DIFFUSE ? params->caustics_excluded : 0u;
        if (bump_shadowing && hit.material != bump_root) {
            /* The diffuse copies take the geometric normal in the shading
             * frame, mirrored as the opaque lobes mirror the directions
             * when the surface is seen from below. */
            /* Chiang et al. measure against the geometric normal, Estevez
             * et al. against the unperturbed shading normal. */
            float ng_local[3];
            to_local(&v.shading, bump_shadowing == 1 ? v.ng : unbent, ng_local);
            if (v.wo_local[2] < 0.0f)
                ng_local[2] = -ng_local[2];
            sunlit__material_set_shadowing(&bsdf_storage, bump_shadowing, ng_local);
        }
        if (hit_any > 0 && hit.material != bump_root) {
            /* Nodes with a normal or a tangent of their own take their
             * frames in this vertex's shading frame (material.h). */
            float side = dot3(v.wo, v.ng) < 0.0f ? -1.0f : 1.0f;
            float ng_viewer[3];
            for (int k = 0; k < 3; ++k)
                ng_viewer[k] = side * v.ng[k];
            sunlit__material_set_frames(&bsdf_storage, v.shading.t, v.shading.b, v.shading.n,
                                        side, v.wo_local[2] < 0.0f, ng_viewer, v.wo);
        }
        if (depth == 0 && params->ao_distance > 0.0f && !p.catcher_run)
            out->ao = ambient_occlusion(&p, &v,
                                        CAMERA_DIMS + (uint32_t)(max_scatterings + 1) *
                                                          dim_stride,
                                        params->ao_distance);
        const sunlit__material *m = hit.material;
        const int smooth = sunlit__bsdf_has_smooth_lobe(m);
        crossings = 0;
        if (smooth && !at_limit)
            sample_lights(&p, &v, throughput, depth + 1);

        sunlit__bsdf_sample s;
        at_dimension(&p, DIM_BSDF);
        float u0 = next(&p), u1 = next(&p), u2 = next(&p);
        if (straight_run > 0) {
            /* A sheet past another at the same depth: the dimensions are
             * the first's, so its choices take numbers of their own (else
             * stacked sheets would all choose alike). */
            u0 = crossing_number(u0, straight_run);
            u1 = crossing_number(u1, straight_run);
            u2 = crossing_number(u2, straight_run);
        }
        sunlit__material_sample(m, v.wo_local, u0, u1, u2, &s);
        if (!albedo_done && (smooth || sunlit__bsdf_is_emitter_only(m))) {
            albedo_done = 1;
            record_albedo(out, &v, &s);
        }
        if (p.light_passes && depth == 0) {
            /* The colours of the first scattering (Cycles writes them at
             * the camera path's first surface) and the kind of lobe its
             * path goes on by. */
            float colour[SUNLIT__LOBE_KINDS][3];
            sunlit__bsdf_albedo_lobes(m, fabsf(v.wo_local[2]), &s, colour);
            for (int kind = 0; kind < SUNLIT__LOBE_KINDS; ++kind)
                copy3(out->light[3 * kind + 2], colour[kind]);
            p.first_lobe = s.flags ? s.lobe : -1;
        }
        if (!s.flags)
            break;
        /* A thin sheet's straight transmission (thin glass, a Transparent
         * BSDF) past the camera's first surface scatters nothing: the ray
         * goes on from just past the sheet with its depth, kind and density,
         * as through a cut-out's hole, so that the light it meets is weighed
         * against the previous vertex's next-event estimate, whose shadow
         * ray passed the sheet by the same share (sunlit__bsdf_straight_
         * through: that share is this sample's expected weight), whatever
         * the caustics switches. At most MAX_CUTOUT_CROSSINGS a ray, as a
         * shadow ray. */
        if ((s.flags & SUNLIT__BSDF_STRAIGHT) && depth > 0) {
            if (++straight_run > MAX_CUTOUT_CROSSINGS)
                break;
            for (int k = 0; k < 3; ++k)
                throughput[k] *= s.weight[k];
            if (!finite3(throughput) || !(max3(throughput) > 0.0f))
                break;
            float past[3];
            sunlit__offset_ray_origin(hit.position, v.ng, dir, past);
            copy3(origin, past);
            ray_t_min = 0.0f;
            ray_t_max = INFINITY;
            travelled += hit.t;
            continue;
        }
        if (at_limit)
            break;
        straight_run = 0;
        /* Not a scattering, the straight transmission above is no caustic;
         * the lobes the caustics switches leave out end the path here. */
        if (v.excluded >> s.lobe & 1u)
            break;

        float wi[3], wi_local[3];
        to_world(&v.shading, s.wi, wi);
        float len = sqrtf(dot3(wi, wi));
        if (!(len > 0.0f))
            break;
        for (int k = 0; k < 3; ++k)
            wi[k] /= len;
        if (!direction_consistent(&v, wi, wi_local))
            break;
        /* The shading offset shifts a sampled reflection's value as it
         * does a light's (vertex_eval); its density stays. */
        float shift = shading_offset(&v, wi_local);
        for (int k = 0; k < 3; ++k)
            throughput[k] *= s.weight[k] * shift;
        if (!finite3(throughput) || !(max3(throughput) > 0.0f))
            break;
        ++depth;
        delta_bounce = (s.flags & SUNLIT__BSDF_DELTA) != 0;
        pdf_b = s.pdf_w;
        if (!delta_bounce)
            min_ray_pdf = fminf(min_ray_pdf, pdf_b);
        ray_lobe = s.lobe;
        /* Cycles' Transparent Glass: the background stays transparent
         * through refractions no rougher than the threshold. */
        p.see_through = p.see_through && params->transparent_glass &&
                        s.lobe == SUNLIT__LOBE_TRANSMISSION &&
                        s.roughness <= params->transparent_glass_roughness;

        if ((s.flags & SUNLIT__BSDF_TRANSMISSION) && s.eta_scale > 0.0f)
            eta_scale *= s.eta_scale;

        /* Russian roulette on the ray leaving scattering number `depth`,
         * from rr_start_bounce on (PBRT 4th ed. 13.4.3): survive with
         * q = max throughput component times the paths' eta scale
         * (radiance's 1/eta^2 inside glass is no loss of energy, so it must
         * not kill paths: pbrt-v4's etaScale), floored, and carry 1 / q. */
        if (depth >= params->rr_start_bounce) {
            float q = fminf(1.0f, fmaxf(RR_MIN_SURVIVAL, max3(throughput) * eta_scale));
            if (q < 1.0f) {
                at_dimension(&p, DIM_ROULETTE);
                if (next(&p) >= q)
                    break;
                for (int k = 0; k < 3; ++k)
                    throughput[k] /= q;
            }
        }

        travelled += hit.t;
        copy3(prev_position, hit.position);
        copy3(prev_normal, v.ng);
        sunlit__offset_ray_origin(hit.position, v.ng, wi, origin);
        copy3(dir, wi);
        ray_t_min = 0.0f;
        ray_t_max = INFINITY;
    }

    return p.met_scene;
}

void sunlit__integrate(const sunlit_scene *scene, const sunlit__integrator_params *params,
                       const float origin[3], const float direction[3], float t_min,
                       float t_max, sunlit__sampler *sampler, sunlit__integrator_thread *thread,
                       sunlit__path_result *out)
{
    memset(out, 0, sizeof *out);
    /* The shadow catcher's second path takes the same random numbers as
     * the first (a copy of the sampler as the camera ray left it): where
     * nothing of the scene is in the way the two paths are one, and the
     * pass's ratio is exactly 1 instead of the ratio of two noisy
     * estimates (Cycles' split paths draw their own). */
    const int catchers = sunlit__scene_has_catchers(scene);
    sunlit__sampler at_camera;
    if (catchers)
        at_camera = *sampler;
    int met_scene = trace_path(scene, params, origin, direction, t_min, t_max, sampler, thread,
                               SUNLIT__VIEW_ALL, out);
    /* A main path that met nothing but catchers after its split is the
     * catcher's path already: the same rays to the same ends with the same
     * numbers, and its light from the split on (out->catcher) is what the
     * second trace would give, bit for bit (test_shadow_catcher.c checks
     * it against forcing the second trace). Open ground costs one path. */
    if (out->catcher_hit && (met_scene || params->trace_catchers_always)) {
        memset(out->catcher, 0, sizeof out->catcher);
        sunlit__path_result alone;
        memset(&alone, 0, sizeof alone);
        trace_path(scene, params, origin, direction, t_min, t_max, &at_camera, thread,
                   SUNLIT__VIEW_CATCHERS, &alone);
        copy3(out->catcher, alone.catcher);
        out->dropped += alone.dropped;
        if (!finite3(out->catcher)) {
            out->dropped += 1;
            memset(out->catcher, 0, sizeof out->catcher);
        }
    }
    if (!finite3(out->radiance) || !finite3(out->matte)) {
        /* Each term was finite but their sum is not: the whole path goes. */
        out->dropped += out->contributions;
        out->contributions = 0;
        memset(out->radiance, 0, sizeof out->radiance);
        memset(out->matte, 0, sizeof out->matte);
        memset(out->groups, 0, sizeof out->groups);
        memset(out->energy_by_depth, 0, sizeof out->energy_by_depth);
        memset(out->energy_by_source, 0, sizeof out->energy_by_source);
        memset(out->light, 0, sizeof out->light);
    }
}
