/*
 * scene.h — what the integrator asks of a committed scene (internal):
 * closest hits and occlusion through Embree, robust ray origins, and the
 * scene's lights (the environment's parallel lights and sun lamps; local
 * emitters: lamps and emissive triangles), in float, without validation.
 *
 * Everything here reads a committed scene only and is safe from any
 * number of threads at once.
 */
#ifndef SUNLIT_SCENE_H
#define SUNLIT_SCENE_H

#include "../core/core.h"
#include "../environment/environment.h"
#include "../material/material.h"
#include "../shading/shading.h"

#include <embree3/rtcore.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SUNLIT__NOT_EMISSIVE UINT32_MAX

/* Where a path's light came from (sunlit_render_stats' energy_*). */
enum {
    SUNLIT__SOURCE_BACKGROUND = 0, /* the panorama seen by camera rays (and after delta bounces) */
    SUNLIT__SOURCE_ENVIRONMENT,    /* the panorama lighting a surface */
    SUNLIT__SOURCE_PARALLEL,       /* parallel lights: the environment's and sun lamps */
    SUNLIT__SOURCE_LAMPS,
    SUNLIT__SOURCE_EMISSION,       /* emissive triangles */
    SUNLIT__SOURCE_KINDS
};

struct scene_mesh_data;
struct scene_instance;

/* A closest hit, in the world frame. */
typedef struct sunlit__hit {
    float t;                    /* along the ray's (unit) direction */
    float position[3];
    /* The triangle's face normal, unit, on its front side (counter-
     * clockwise winding as seen from the front, corrected for mirroring
     * instance transforms). Not flipped towards the ray. */
    float geometric_normal[3];
    /* Interpolated shading normal (the geometric one without normals),
     * unit, in the same hemisphere as geometric_normal. */
    float shading_normal[3];
    float uv[2];                /* interpolated UVs (barycentrics without UVs) */
    int has_uv;                 /* the mesh has UVs (uv is theirs) */
    const sunlit__material *material;
    int material_index;         /* in the scene's list */
    int instance_id;
    int mesh_id;
    uint32_t triangle;
    /* The triangle's index in the emissive-triangle distribution
     * (SUNLIT__NOT_EMISSIVE when its material emits nothing). */
    uint32_t emissive_index;
    /* Where on the triangle (Embree's u, v) and whose, for the shading
     * program's attributes (sunlit__scene_shading_point). */
    float barycentric[2];
    const struct scene_mesh_data *mesh_data;
    const struct scene_instance *instance;
    /* The barycentric steps of the shading point's two surface offsets
     * (set by sunlit__scene_shading_point). */
    float barycentric_step[2];
    /* The instance's shading offset as Cycles' frequency multiplier
     * m = 1 / (1 - s / 2) (1: none; sunlit__shading_offset_factor). */
    float shading_offset_multiplier;
    /* The instance's geometry offset when the triangle is smooth-shaded
     * (its mesh has normals), else 0: > 0 lifts shadow-ray origins
     * (sunlit__shadow_ray_origin) and lets light below the face but above
     * the shading normal be sampled, as Cycles does (integrator.c). */
    float terminator_offset;
    int holdout;                /* the instance is held out (camera rays) */
    int shadow_catcher;         /* the instance is a shadow catcher */
    int light_group;            /* the instance's emission's light group; -1: none */
} sunlit__hit;

/* The shading point of a hit seen along ray direction `direction` (what a
 * material's program reads, shading.h): positions, normals on the viewer's
 * side, the default UV map, object and generated coordinates, and the
 * mesh's named attributes through its reader. footprint: about the width
 * of the pixel's cone at the hit (world units; 0 when unknown), the length
 * of the two surface offsets Bump samples its height at. needs
 * (SUNLIT__NEEDS_*): the parts to fill beyond the hit's frame and UVs (the
 * others are left zero). */
void sunlit__scene_shading_point(sunlit__hit *hit, const float direction[3], float footprint,
                                 int needs, sunlit__shading_point *out);

/* The fraction of light that passes from origin along direction for t in
 * (t_min, t_max), per channel into through[3]: 0 when an opaque surface
 * blocks it, else the product over the surfaces it crosses of what each
 * lets pass: (1 - coverage) + coverage x straight for a material with an
 * alpha input (sunlit_material_params), straight for one without, where
 * straight is the material's straight transmission at the crossing's angle
 * (sunlit__bsdf_straight_through: thin glass, Transparent BSDF; 0 for
 * other materials, which block); 1 when nothing is in the way. At most 64
 * such surfaces, and light under 1e-4 of a channel stops there (blocked).
 * A ray Embree cannot take passes nothing. Returns the largest channel. */
float sunlit__scene_visibility(const sunlit_scene *scene, const float origin[3],
                               const float direction[3], float t_min, float t_max,
                               float through[3]);

/* Closest hit of origin + t direction (direction unit) with t in
 * (t_min, t_max); 1 and *hit filled, or 0; SUNLIT__RAY_REFUSED for a ray
 * Embree cannot take (a coordinate past its 1.844e18, or NaN), which the
 * caller must treat as neither a hit nor a miss. */
#define SUNLIT__RAY_REFUSED (-1)
int sunlit__scene_intersect(const sunlit_scene *scene, const float origin[3],
                            const float direction[3], float t_min, float t_max,
                            sunlit__hit *hit);

/* Which instances a ray sees: all of them, or the shadow catchers alone
 * (the catcher view, sunlit_scene_set_instance_shadow_catcher: the second
 * path of a camera sample that reached a catcher; integrator.c). */
typedef enum sunlit__scene_view {
    SUNLIT__VIEW_ALL = 0,
    SUNLIT__VIEW_CATCHERS = 1
} sunlit__scene_view;

/* sunlit__scene_visibility and sunlit__scene_intersect in a view; in the
 * catcher view of a scene without catchers nothing is there. */
float sunlit__scene_visibility_in(const sunlit_scene *scene, sunlit__scene_view view,
                                  const float origin[3], const float direction[3], float t_min,
                                  float t_max, float through[3]);
int sunlit__scene_intersect_in(const sunlit_scene *scene, sunlit__scene_view view,
                               const float origin[3], const float direction[3], float t_min,
                               float t_max, sunlit__hit *hit);

/* sunlit__scene_intersect_in for a camera ray: the instances the camera
 * does not see (sunlit_scene_set_instance_camera_visible) are not there
 * for it. */
int sunlit__scene_intersect_camera(const sunlit_scene *scene, sunlit__scene_view view,
                                   const float origin[3], const float direction[3],
                                   float t_min, float t_max, sunlit__hit *hit);

/* The kinds of ray intersect takes (scene.h's callers): any ray (every
 * instance there), a camera ray, or a bounce ray's sunlit_bounce_ray
 * (0 .. 2). */
#define SUNLIT__RAY_KIND_ANY (-1)
#define SUNLIT__RAY_KIND_CAMERA (-2)

/* sunlit__scene_intersect_in for a ray a lobe of kind `ray` drew: the
 * instances such rays do not see (sunlit_scene_set_instance_bounce_visible)
 * are not there for it. */
int sunlit__scene_intersect_bounce(const sunlit_scene *scene, sunlit__scene_view view,
                                   sunlit_bounce_ray ray, const float origin[3],
                                   const float direction[3], float t_min, float t_max,
                                   sunlit__hit *hit);

/* 1 when the committed scene has a shadow catcher (its catcher view). */
int sunlit__scene_has_catchers(const sunlit_scene *scene);
/* 1 when live instance `instance_id` is a shadow catcher. */
int sunlit__scene_instance_is_catcher(const sunlit_scene *scene, int instance_id);

/* 1 when anything blocks origin + t direction for t in (t_min, t_max), and
 * for a ray Embree cannot take (no light arrives along it). */
int sunlit__scene_occluded(const sunlit_scene *scene, const float origin[3],
                           const float direction[3], float t_min, float t_max);

/* A ray origin for leaving the surface point p (geometric normal n, any
 * orientation) on the side of `direction`: p pushed along +-n by a few
 * ULPs of its coordinates (integer steps far from the origin, a fixed
 * epsilon near it), Waechter & Binder, "A Fast and Robust Method for
 * Avoiding Self-Intersection", Ray Tracing Gems (2019), ch. 6. Scale-free:
 * correct for scenes from 1e-3 to 1e4 units across. */
void sunlit__offset_ray_origin(const float p[3], const float n[3], const float direction[3],
                               float out[3]);

/* The origin of a shadow ray (next-event estimation) from `hit` towards
 * unit direction wi: on a smooth-shaded triangle (vertex normals) of an
 * instance with a geometry offset > 0 (sunlit_scene_set_instance_shadow_
 * terminator), the hit point lifted onto Hanika's smooth surface by the
 * fraction of the lift Cycles applies at wi's angle (terminator.c), then
 * pushed off the face like every other origin (sunlit__offset_ray_origin);
 * otherwise just that push. */
void sunlit__shadow_ray_origin(const sunlit__hit *hit, const float wi[3], float out[3]);

/* The lift of Hanika, "Hacking the Shadow Terminator", Ray Tracing Gems II
 * (2021), ch. 4, in the triangle's own frame: from the point of
 * barycentrics (1 - b1 - b2, b1, b2) of triangle v[0..2] with unit vertex
 * normals n[0..2] to the smooth surface the normals describe, towards the
 * side the normals face (towards_normals 1) or against it (0); the
 * interpolated normal times the height. 0 0 0 when the normals are the
 * face normal, for a degenerate triangle and for any non-finite input or
 * result; never longer than twice the triangle's longest edge. */
void sunlit__smooth_surface_lift(const float v[3][3], const float n[3][3], float b1, float b2,
                                 int towards_normals, float out[3]);

/* The fraction of the lift applied (Cycles' shadow_ray_offset): 0 .. 1
 * from cos_shading = |N_s . L| (interpolated normal), cos_geometric = N_g .
 * L (face normal on the light's side of N_s) and the cut-off (the geometry
 * offset, > 0; else 0). NaN gives 0. */
float sunlit__terminator_blend(float cos_shading, float cos_geometric, float cutoff);

/* The shading offset's factor on a reflection's BSDF value, for the cosine
 * cos_in of the reflected direction against the shading normal and the
 * frequency multiplier m: cos(m acos(cos_in)) / cos_in, clamped at 0 (1
 * for m <= 1 or not finite; 0 for cos_in <= 0 or NaN). */
float sunlit__shading_offset_factor(float cos_in, float multiplier);

/* The environment (NULL = black, no parallel lights). */
const sunlit_environment *sunlit__scene_environment(const sunlit_scene *scene);

/* Parallel lights: the environment's lights followed by the sun lamps,
 * in the world frame (sunlit__environment_light_sample draws from each). */
int sunlit__scene_parallel_light_count(const sunlit_scene *scene);
const sunlit__environment_light *sunlit__scene_parallel_lights(const sunlit_scene *scene);

/* A sample of the local emitters (point, spot and area lamps, emissive
 * triangles) for next-event estimation from point p of geometric normal n
 * (NULL: none): one emitter picked by the light tree's importance at p, n
 * (light_tree 1) or in proportion to its power (0), then a point on it. */
typedef struct sunlit__local_light_sample {
    float direction[3]; /* unit, from p towards the sampled point */
    float distance;     /* from p to it (the shadow ray stops short of it) */
    /* The estimator's weight: emitted radiance towards p / pdf_w (for a
     * delta lamp, intensity / distance^2 / selection probability);
     * spot cone and blend applied. */
    float weight[3];
    /* Density per steradian at p, the selection probability included;
     * 0 for a delta (a point lamp of radius 0: no other strategy reaches
     * it). */
    float pdf_w;
    int source_kind;    /* SUNLIT__SOURCE_LAMPS or SUNLIT__SOURCE_EMISSION */
    int instance_id;    /* an emissive triangle's instance; -1 for a lamp */
    int light_group;    /* the lamp's or the instance's light group; -1: none */
    /* Bit k set: lobes of kind k (sunlit_bounce_ray) do not see it
     * (sunlit_scene_set_lamp_bounce_visible, _instance_bounce_visible). */
    unsigned bounce_invisible;
} sunlit__local_light_sample;

/* 0 (nothing drawn) when the scene has no local emitter or the sample
 * carries no light. */
int sunlit__scene_sample_local_light(const sunlit_scene *scene, const float p[3],
                                     const float n[3], int light_tree, float u_select, float u1,
                                     float u2, sunlit__local_light_sample *out);

/* For MIS when a BSDF-sampled ray from p hits an emissive triangle
 * (`hit`, emissive_index set): the density per steradian with which
 * sunlit__scene_sample_local_light would have drawn that point. */
float sunlit__scene_emissive_pdf(const sunlit_scene *scene, const float p[3],
                                 const float n[3], int light_tree, const float direction[3],
                                 const sunlit__hit *hit);

/* The lamps with a surface (point and spot of radius > 0, area lamps),
 * which BSDF-sampled rays can hit: the closest such lamp along the ray
 * with t < t_max (1; *t, its emitted radiance towards the ray in
 * radiance[3], and the density sunlit__scene_sample_local_light(from,
 * from_normal, light_tree) would give that direction in *pdf_w), else 0, among the
 * lamps that rays of kind `ray` see: SUNLIT__RAY_KIND_CAMERA those with
 * visible_to_camera, a sunlit_bounce_ray those visible to it,
 * SUNLIT__RAY_KIND_ANY all. `from` is the vertex the ray left (its origin
 * before the offset), the point the light sample would have been drawn
 * at. */
int sunlit__scene_intersect_lamps(const sunlit_scene *scene, const float origin[3],
                                  const float direction[3], float t_max, int ray,
                                  const float from[3], const float from_normal[3],
                                  int light_tree, float *t, float radiance[3], float *pdf_w,
                                  int *light_group);

/* One lamp a ray meets (sunlit__scene_lamps_on_ray). */
typedef struct sunlit__lamp_hit {
    float t;            /* along the ray */
    float radiance[3];  /* emitted towards the ray */
    float pdf_w;        /* the light sample's density for the direction, from `from` */
    int lamp;           /* live lamp index */
    int light_group;
} sunlit__lamp_hit;

/* Every lamp with a surface the ray meets with t < t_max, among those
 * rays of kind `ray` see (as sunlit__scene_intersect_lamps), nearest
 * first: at most `capacity` (the nearest ones), their count returned. A
 * lamp does not stop a ray, so each adds its light (as Cycles continues a
 * ray through a light it meets, integrator/shade_light.h). */
int sunlit__scene_lamps_on_ray(const sunlit_scene *scene, const float origin[3],
                               const float direction[3], float t_max, int ray,
                               const float from[3], const float from_normal[3], int light_tree,
                               sunlit__lamp_hit *hits, int capacity);

/* The light groups of the environment's map and of each parallel light
 * (sunlit_scene_set_environment_light_groups, _lamp_light_group): -1 none. */
int sunlit__scene_map_light_group(const sunlit_scene *scene);
const int *sunlit__scene_parallel_light_groups(const sunlit_scene *scene);

/* Each parallel light's bounce invisibility (bit k: lobes and rays of
 * sunlit_bounce_ray k do not see it; 0 for the environment's lights). */
const unsigned *sunlit__scene_parallel_invisible(const sunlit_scene *scene);

/* The committed Embree top-level scene (for the throughput benchmark,
 * which replays the integrator's rays through rtcIntersect1 and
 * rtcOccluded1 directly). */
RTCScene sunlit__scene_embree(const sunlit_scene *scene);

/* 1 when the scene has local emitters (lamps other than sun lamps, or
 * emissive triangles): a scene without them pays nothing for them. */
int sunlit__scene_has_local_lights(const sunlit_scene *scene);

#ifdef __cplusplus
}
#endif

#endif
