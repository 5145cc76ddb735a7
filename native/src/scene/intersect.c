/*
 * intersect.c — rays against a committed scene (scene.h): closest hits
 * and occlusion through Embree's rtcIntersect1 / rtcOccluded1 on the
 * top-level scene, the hit's surface data from the library's own copies,
 * and robust ray origins.
 *
 * Frames. Embree hands back, for a hit inside an instance, the instance id
 * (instID[0]), the triangle (primID) and its barycentrics (u, v); its Ng
 * is in the instanced mesh's object space and not normalised (RTCHit,
 * Embree 3 API reference), so it is not used: the face normal is computed
 * here from the object-space vertices, counter-clockwise = front
 * (n = (p1 - p0) x (p2 - p0)), and carried to the world by the inverse
 * transpose of the instance's 3x3 part. That matrix maps a side's normal
 * to the same side's normal, so a mirroring instance (det < 0, which
 * reverses the winding seen in the world) keeps its front side the front.
 */
#include "scene_internal.h"

#include <math.h>
#include <string.h>

static inline void xform_point(const float m[12], const float p[3], float out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
}

static inline void xform_normal(const float m[9], const float n[3], float out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[3 * r] * n[0] + m[3 * r + 1] * n[1] + m[3 * r + 2] * n[2];
}

/* v scaled to unit length; returns 1 when it was, 0 when v is 0 or not
 * finite (v unchanged). Scaled by its largest component first: the normal
 * of a large triangle (edges near the 1e18 limit give components near
 * 4e36) squares past FLT_MAX, and its float length would be infinite (found
 * by fuzz_scene: such a normal was kept unnormalised, the next ray's origin
 * was pushed to 1.6e26 and Embree aborted on it). */
static inline int normalise(float v[3])
{
    if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]))
        return 0;
    float m = fmaxf(fmaxf(fabsf(v[0]), fabsf(v[1])), fabsf(v[2]));
    if (!(m > 0.0f))
        return 0;
    float x = v[0] / m, y = v[1] / m, z = v[2] / m;
    float l = sqrtf(x * x + y * y + z * z); /* in [1, sqrt 3] */
    v[0] = x / l;
    v[1] = y / l;
    v[2] = z / l;
    return 1;
}

/* Embree's bound on ray origins and directions: FLT_LARGE = 1.844e18 of
 * its ray.h, which Ray::valid() checks, with NaN-free tnear and tfar.
 * Debian's Embree asserts it, so a ray past it would abort the process
 * (inside Blender, the artist's session). The scene keeps geometry within
 * 1e18 and the camera within its own 1e18 (scene.c, camera.c), so no ray
 * the integrator makes should fail this; it is the last guard. */
#define EMBREE_FLT_LARGE 1.844e18f

static inline int embree_takes(const float origin[3], const float direction[3], float t_min,
                               float t_max)
{
    for (int k = 0; k < 3; ++k)
        if (!(fabsf(origin[k]) <= EMBREE_FLT_LARGE) || !(fabsf(direction[k]) <= EMBREE_FLT_LARGE))
            return 0;
    return !isnan(t_min) && !isnan(t_max);
}

static void init_ray(struct RTCRay *ray, const float origin[3], const float direction[3],
                     float t_min, float t_max)
{
    ray->org_x = origin[0];
    ray->org_y = origin[1];
    ray->org_z = origin[2];
    ray->tnear = t_min;
    ray->dir_x = direction[0];
    ray->dir_y = direction[1];
    ray->dir_z = direction[2];
    ray->time = 0.0f;
    ray->tfar = t_max;
    ray->mask = 0xFFFFFFFFu;
    ray->id = 0;
    ray->flags = 0;
}

/* The hit on triangle prim_id of instance inst_id at Embree's (u, v), found
 * at distance t along `direction`. */
static void fill_hit(const sunlit_scene *scene, unsigned inst_id, unsigned prim_id, float u,
                     float v, float t, const float direction[3], sunlit__hit *hit)
{
    int instance_id = (int)inst_id;
    const scene_instance *in = &scene->instances[instance_id];
    const scene_mesh *mesh = &scene->meshes[in->mesh_id];
    const scene_mesh_data *d = mesh->live;
    uint32_t tri = prim_id;
    const uint32_t *idx = d->indices + 3 * (size_t)tri;
    const float *p0 = d->positions + 3 * (size_t)idx[0];
    const float *p1 = d->positions + 3 * (size_t)idx[1];
    const float *p2 = d->positions + 3 * (size_t)idx[2];
    float w = 1.0f - u - v;

    if (d->uv_mode != SUNLIT_ATTRIBUTE_NONE) {
        const float *a, *b, *c;
        if (d->uv_mode == SUNLIT_ATTRIBUTE_PER_VERTEX) {
            a = d->uvs + 2 * (size_t)idx[0];
            b = d->uvs + 2 * (size_t)idx[1];
            c = d->uvs + 2 * (size_t)idx[2];
        } else {
            a = d->uvs + 6 * (size_t)tri;
            b = a + 2;
            c = a + 4;
        }
        hit->uv[0] = w * a[0] + u * b[0] + v * c[0];
        hit->uv[1] = w * a[1] + u * b[1] + v * c[1];
        hit->has_uv = 1;
    } else {
        hit->uv[0] = u;
        hit->uv[1] = v;
        hit->has_uv = 0;
    }
    uint32_t material = d->material_indices ? d->material_indices[tri] : d->material;
    hit->material = sunlit__material_node(scene->live_materials[material]);
    hit->material_index = (int)material;
    /* The program's first lookups will read the texels at this UV: ask
     * for them first (their DRAM misses overlap the rest of the hit's
     * set-up, the position and the normals below). */
    if (hit->material->shader)
        sunlit__shader_prefetch_uv(hit->material->shader, hit->uv);

    /* Position from the barycentrics rather than origin + t direction: its
     * error is that of the triangle's own coordinates, whatever the
     * ray's length (Waechter & Binder 2019, sec. 6.2.1). */
    float p_obj[3], e1[3], e2[3], n_obj[3];
    for (int k = 0; k < 3; ++k) {
        p_obj[k] = w * p0[k] + u * p1[k] + v * p2[k];
        e1[k] = p1[k] - p0[k];
        e2[k] = p2[k] - p0[k];
    }
    n_obj[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n_obj[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n_obj[2] = e1[0] * e2[1] - e1[1] * e2[0];

    hit->t = t;
    xform_point(in->to_world, p_obj, hit->position);
    xform_normal(in->normal_matrix, n_obj, hit->geometric_normal);
    if (!normalise(hit->geometric_normal)) {
        /* A sliver Embree hit although its float normal underflows: face
         * the ray. */
        for (int k = 0; k < 3; ++k)
            hit->geometric_normal[k] = -direction[k];
    }
    const float *ng = hit->geometric_normal;

    /* Shading normal. */
    int smooth = 0;
    if (d->normal_mode != SUNLIT_ATTRIBUTE_NONE) {
        const float *a, *b, *c;
        if (d->normal_mode == SUNLIT_ATTRIBUTE_PER_VERTEX) {
            a = d->normals + 3 * (size_t)idx[0];
            b = d->normals + 3 * (size_t)idx[1];
            c = d->normals + 3 * (size_t)idx[2];
        } else {
            a = d->normals + 9 * (size_t)tri;
            b = a + 3;
            c = a + 6;
        }
        float ns_obj[3];
        for (int k = 0; k < 3; ++k)
            ns_obj[k] = w * a[k] + u * b[k] + v * c[k];
        xform_normal(in->normal_matrix, ns_obj, hit->shading_normal);
        if (normalise(hit->shading_normal)) {
            smooth = 1;
            float dot = hit->shading_normal[0] * ng[0] + hit->shading_normal[1] * ng[1] +
                        hit->shading_normal[2] * ng[2];
            if (dot < 0.0f) /* the same hemisphere as the face normal */
                for (int k = 0; k < 3; ++k)
                    hit->shading_normal[k] = -hit->shading_normal[k];
        }
    }
    if (!smooth)
        memcpy(hit->shading_normal, ng, sizeof hit->shading_normal);

    hit->instance_id = instance_id;
    hit->mesh_id = in->mesh_id;
    hit->triangle = tri;
    hit->barycentric[0] = u;
    hit->barycentric[1] = v;
    hit->mesh_data = d;
    hit->instance = in;
    hit->shading_offset_multiplier = in->shading_offset_multiplier;
    hit->terminator_offset = d->normal_mode != SUNLIT_ATTRIBUTE_NONE ? in->geometry_offset : 0.0f;
    hit->holdout = in->holdout;
    hit->shadow_catcher = in->shadow_catcher;
    hit->light_group = in->light_group;
    hit->emissive_index = SUNLIT__NOT_EMISSIVE;
    if (mesh->emissive_rank && mesh->emissive_rank[tri] != SUNLIT__NOT_EMISSIVE)
        hit->emissive_index = in->emissive_base + mesh->emissive_rank[tri];
}

/* The top level a view traces (NULL: nothing there). */
static RTCScene view_top(const sunlit_scene *scene, sunlit__scene_view view)
{
    return view == SUNLIT__VIEW_CATCHERS ? scene->catchers : scene->top;
}

int sunlit__scene_intersect(const sunlit_scene *scene, const float origin[3],
                            const float direction[3], float t_min, float t_max,
                            sunlit__hit *hit)
{
    return sunlit__scene_intersect_in(scene, SUNLIT__VIEW_ALL, origin, direction, t_min, t_max,
                                      hit);
}

/* The context filter of camera rays and of bounce rays in a scene with
 * instances they do not see: a hit on one is no hit, and Embree's
 * traversal goes on, so the ray finds what lies behind it at any distance,
 * a surface coplanar with it included (as Cycles' visibility masks skip
 * such objects). A bounce ray's context carries its kind's bit in
 * `bounce_bit`, a camera ray's none. */
static void visibility_filter(const struct RTCFilterFunctionNArguments *args)
{
    const shadow_context *context = (const shadow_context *)args->context;
    if (args->N != 1 || !args->valid[0])
        return;
    const struct RTCHit *h = (const struct RTCHit *)args->hit;
    unsigned inst = h->instID[0];
    const sunlit_scene *scene = context->scene;
    if (inst >= (unsigned)scene->instance_count)
        return;
    const scene_instance *in = &scene->instances[inst];
    if (context->bounce_bit ? (in->bounce_invisible & context->bounce_bit) != 0
                            : in->camera_invisible)
        args->valid[0] = 0;
}

/* ray: SUNLIT__RAY_KIND_CAMERA, or a bounce ray's sunlit_bounce_ray. */
static int intersect(const sunlit_scene *scene, sunlit__scene_view view, int ray,
                     const float origin[3], const float direction[3], float t_min, float t_max,
                     sunlit__hit *hit)
{
    if (!embree_takes(origin, direction, t_min, t_max))
        return SUNLIT__RAY_REFUSED;
    RTCScene top = view_top(scene, view);
    if (!top)
        return 0;
    shadow_context context;
    rtcInitIntersectContext(&context.base);
    context.scene = scene;
    context.bounce_bit = 0;
    if (ray == SUNLIT__RAY_KIND_CAMERA) {
        if (scene->has_camera_invisible)
            context.base.filter = visibility_filter;
    } else if (ray >= 0 && (scene->bounce_invisible & (1 << ray))) {
        context.bounce_bit = (unsigned char)(1u << (unsigned)ray);
        context.base.filter = visibility_filter;
    }
    struct RTCRayHit rh;
    init_ray(&rh.ray, origin, direction, t_min, t_max);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(top, &context.base, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.instID[0] == RTC_INVALID_GEOMETRY_ID)
        return 0;
    fill_hit(scene, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar, direction,
             hit);
    return 1;
}

int sunlit__scene_intersect_in(const sunlit_scene *scene, sunlit__scene_view view,
                               const float origin[3], const float direction[3], float t_min,
                               float t_max, sunlit__hit *hit)
{
    return intersect(scene, view, SUNLIT__RAY_KIND_ANY, origin, direction, t_min, t_max, hit);
}

int sunlit__scene_intersect_camera(const sunlit_scene *scene, sunlit__scene_view view,
                                   const float origin[3], const float direction[3],
                                   float t_min, float t_max, sunlit__hit *hit)
{
    return intersect(scene, view, SUNLIT__RAY_KIND_CAMERA, origin, direction, t_min, t_max, hit);
}

int sunlit__scene_intersect_bounce(const sunlit_scene *scene, sunlit__scene_view view,
                                   sunlit_bounce_ray ray, const float origin[3],
                                   const float direction[3], float t_min, float t_max,
                                   sunlit__hit *hit)
{
    return intersect(scene, view, (int)ray, origin, direction, t_min, t_max, hit);
}

/* ---- shadow rays through cut-outs --------------------------------------------------- */

/* At most this many cut-out surfaces are crossed by one shadow ray; past
 * them it is blocked (Cycles' Transparent max bounces plays this part). */
#define MAX_CUTOUT_CROSSINGS 64
_Static_assert(sizeof(((shadow_context *)0)->crossed_t) == MAX_CUTOUT_CROSSINGS * sizeof(float),
               "shadow_context keeps every crossing a shadow ray counts");
/* Light below this fraction is not worth more traversal. */
#define MIN_TRANSMITTANCE 1e-4f

void sunlit__occlusion_filter(const struct RTCFilterFunctionNArguments *args)
{
    /* Only sunlit__scene_visibility's rays carry this filter, in its
     * shadow_context: instances that cast no shadow are passed, cut-outs
     * let (1 - coverage) through. */
    shadow_context *context = (shadow_context *)args->context;
    if (args->N != 1 || !args->valid[0])
        return;
    /* With N = 1 the SOA packets are laid out as one RTCRay and one RTCHit
     * (rtcore_ray.h's RTCRayN_* / RTCHitN_* accessors, C++ only, index
     * them so). */
    const struct RTCHit *h = (const struct RTCHit *)args->hit;
    const struct RTCRay *r = (const struct RTCRay *)args->ray;
    unsigned inst = h->instID[0], prim = h->primID;
    const sunlit_scene *scene = context->scene;
    if (inst >= (unsigned)scene->instance_count)
        return;
    const scene_instance *in = &scene->instances[inst];
    if (in->shadow_invisible) {
        args->valid[0] = 0; /* casts no shadow: traversal goes on, nothing counted */
        return;
    }
    const scene_mesh_data *d = scene->meshes[in->mesh_id].live;
    uint32_t material = d->material_indices ? d->material_indices[prim] : d->material;
    const sunlit__material *m = sunlit__material_node(scene->live_materials[material]);
    const int cutout = m->shader && m->alpha_input >= 0, straight = sunlit__bsdf_has_straight(m);
    if (!cutout && !straight)
        return; /* opaque: blocks */
    /* The same surface met again at the same distance (the other triangle
     * of an edge the ray passes through): already counted. */
    for (int k = 0; k < context->crossings && k < MAX_CUTOUT_CROSSINGS; ++k)
        if (context->crossed_instance[k] == inst &&
            fabsf(context->crossed_t[k] - r->tfar) <= 1e-6f * fmaxf(r->tfar, 1e-30f)) {
            args->valid[0] = 0;
            return;
        }
    float direction[3] = {r->dir_x, r->dir_y, r->dir_z};
    sunlit__hit hit;
    fill_hit(scene, inst, prim, h->u, h->v, r->tfar, direction, &hit);
    float registers[SUNLIT__MAX_REGISTERS][4];
    float coverage = 1.0f;
    const sunlit__material *at = m;
    sunlit__bsdf_storage storage;
    if (m->shader) {
        sunlit__shading_point sp;
        sunlit__scene_shading_point(&hit, direction, 0.0f, m->shader->needs, &sp);
        sunlit__shader_run(m->shader, &sp, registers);
        if (cutout) {
            coverage = registers[m->alpha_input][0];
            coverage = coverage > 0.0f ? (coverage < 1.0f ? coverage : 1.0f) : 0.0f;
        }
        if (straight)
            at = sunlit__material_at(m, (const float(*)[4])registers, &storage);
    }
    /* What the covered part lets straight through (a thin sheet: exact, as
     * its BSDF ray goes on unchanged; integrator.c passes that ray as it
     * passes a hole), at the angle to the shading normal. */
    float pass[3] = {0.0f, 0.0f, 0.0f};
    if (straight) {
        float mu = fabsf(direction[0] * hit.shading_normal[0] +
                         direction[1] * hit.shading_normal[1] +
                         direction[2] * hit.shading_normal[2]) /
                   sqrtf(direction[0] * direction[0] + direction[1] * direction[1] +
                         direction[2] * direction[2]);
        sunlit__bsdf_straight_through(at, fminf(mu, 1.0f), pass);
    }
    float largest = 0.0f;
    for (int k = 0; k < 3; ++k) {
        context->transmittance[k] *= (1.0f - coverage) + coverage * fminf(pass[k], 1.0f);
        largest = fmaxf(largest, context->transmittance[k]);
    }
    if (largest > MIN_TRANSMITTANCE && context->crossings < MAX_CUTOUT_CROSSINGS) {
        context->crossed_instance[context->crossings] = inst;
        context->crossed_t[context->crossings] = r->tfar;
        ++context->crossings;
        args->valid[0] = 0; /* passed through: traversal goes on */
    }
}

float sunlit__scene_visibility(const sunlit_scene *scene, const float origin[3],
                               const float direction[3], float t_min, float t_max,
                               float through[3])
{
    return sunlit__scene_visibility_in(scene, SUNLIT__VIEW_ALL, origin, direction, t_min, t_max,
                                       through);
}

float sunlit__scene_visibility_in(const sunlit_scene *scene, sunlit__scene_view view,
                                  const float origin[3], const float direction[3], float t_min,
                                  float t_max, float through[3])
{
    through[0] = through[1] = through[2] = 0.0f;
    if (!embree_takes(origin, direction, t_min, t_max))
        return 0.0f;
    through[0] = through[1] = through[2] = 1.0f;
    RTCScene top = view_top(scene, view);
    if (!top)
        return 1.0f;
    shadow_context context;
    rtcInitIntersectContext(&context.base);
    context.scene = scene;
    if (scene->has_cutouts || scene->has_shadow_invisible)
        context.base.filter = sunlit__occlusion_filter;
    context.transmittance[0] = context.transmittance[1] = context.transmittance[2] = 1.0f;
    context.crossings = 0;
    struct RTCRay ray;
    init_ray(&ray, origin, direction, t_min, t_max);
    rtcOccluded1(top, &context.base, &ray);
    if (ray.tfar < 0.0f) {
        through[0] = through[1] = through[2] = 0.0f;
        return 0.0f;
    }
    for (int k = 0; k < 3; ++k)
        through[k] = context.transmittance[k];
    return fmaxf(through[0], fmaxf(through[1], through[2]));
}

int sunlit__scene_occluded(const sunlit_scene *scene, const float origin[3],
                           const float direction[3], float t_min, float t_max)
{
    if (!embree_takes(origin, direction, t_min, t_max))
        return 1; /* no light along a ray that cannot be traced */
    shadow_context context;
    rtcInitIntersectContext(&context.base);
    context.scene = NULL;
    struct RTCRay ray;
    init_ray(&ray, origin, direction, t_min, t_max);
    rtcOccluded1(scene->top, &context.base, &ray);
    /* Embree marks an occluded ray by setting tfar to -inf. */
    return ray.tfar < 0.0f;
}

/* ---- robust ray origins ------------------------------------------------------------ */

/* How far, in units in the last place of the point's largest coordinate,
 * a new origin is pushed off the surface. The world-space hit point's
 * error is a few rounding errors of that magnitude (the barycentric sum of
 * the object-space vertices and the instance transform: about 10 ulps);
 * 32 leaves a margin of 3 (test_scene_fast finds no self-intersection at
 * scales 1e-3 to 1e4 down to 8), and keeps the push at 4e-6 of the
 * coordinates, so that gaps of 1.5e-5 of them stay closed. Waechter & Binder, "A Fast and
 * Robust Method for Avoiding Self-Intersection", Ray Tracing Gems (2019),
 * ch. 6, push each coordinate by 256 ulps of itself; the push here is
 * measured in ulps of the largest coordinate and applied along the normal,
 * so that a coordinate near zero (a point on a plane through an axis) is
 * moved as far as the others and the new origin stays on the normal. */
#define OFFSET_ULPS 5 /* log2(32) */
/* Below this magnitude of the largest coordinate the push stops
 * shrinking (the fixed epsilon of Waechter & Binder near the origin):
 * 2^-12 scene units gives a push of 2^-30 = 9.3e-10, a few times the error
 * of a hit on a triangle 1e-3 units across, and 1e-6 of such a
 * scene, so thin gaps of 1 mm scenes stay closed. */
#define OFFSET_FLOOR 0x1p-12f

void sunlit__offset_ray_origin(const float p[3], const float n[3], const float direction[3],
                               float out[3])
{
    float m = fmaxf(fmaxf(fabsf(p[0]), fabsf(p[1])), fabsf(p[2]));
    if (!(m > OFFSET_FLOOR))
        m = OFFSET_FLOOR;
    int e;
    frexpf(m, &e); /* m = f 2^e, f in [0.5, 1): one ulp is 2^(e - 24) */
    float push = ldexpf(1.0f, e - 24 + OFFSET_ULPS);
    float side = n[0] * direction[0] + n[1] * direction[1] + n[2] * direction[2];
    if (side < 0.0f)
        push = -push;
    for (int k = 0; k < 3; ++k)
        out[k] = p[k] + push * n[k];
}

/* ---- accessors --------------------------------------------------------------------------- */

const sunlit_environment *sunlit__scene_environment(const sunlit_scene *scene)
{
    return scene->live_environment;
}

int sunlit__scene_parallel_light_count(const sunlit_scene *scene)
{
    return scene->parallel_count;
}

const sunlit__environment_light *sunlit__scene_parallel_lights(const sunlit_scene *scene)
{
    return scene->parallel;
}

RTCScene sunlit__scene_embree(const sunlit_scene *scene)
{
    return scene->top;
}

int sunlit__scene_has_local_lights(const sunlit_scene *scene)
{
    return scene->has_local;
}

int sunlit__scene_map_light_group(const sunlit_scene *scene)
{
    return scene->map_group;
}

const int *sunlit__scene_parallel_light_groups(const sunlit_scene *scene)
{
    return scene->parallel_groups;
}

const unsigned *sunlit__scene_parallel_invisible(const sunlit_scene *scene)
{
    return scene->parallel_invisible;
}

int sunlit__scene_has_catchers(const sunlit_scene *scene)
{
    return scene->catchers != NULL;
}

int sunlit__scene_instance_is_catcher(const sunlit_scene *scene, int instance_id)
{
    return instance_id >= 0 && instance_id < scene->instance_count &&
           scene->instances[instance_id].live && scene->instances[instance_id].shadow_catcher;
}
