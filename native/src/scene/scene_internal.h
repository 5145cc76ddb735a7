/*
 * scene_internal.h — the scene handle's layout, shared by the files of the
 * scene module only (scene.c: the public calls and commit; intersect.c:
 * rays; lamps.c and lights.c: the emitters). Internal.
 *
 * Two states. What the public calls change is "staged" (mesh data waiting
 * for commit, instance transforms, the material list, the lamps, the
 * environment); what the integrator reads is "live", built from the staged
 * state by sunlit_scene_commit and immutable until the next commit. So a
 * change made before commit never shows half-applied to a reader of the
 * committed scene, and nothing the live state points at is freed before
 * the commit that replaces it.
 */
#ifndef SUNLIT_SCENE_INTERNAL_H
#define SUNLIT_SCENE_INTERNAL_H

#include "scene.h"
#include "../device/device.h"
#include "../shading/shading.h"
#include "../sampling/sampling.h"
#include "light_tree.h"

/* A named attribute of a mesh (sunlit_mesh_attribute), matched by the hash
 * of its name (shading.h, sunlit__attribute_hash). */
typedef struct scene_attribute {
    uint32_t hash;
    int kind;       /* sunlit_mesh_attribute_kind */
    int components; /* 1 .. 4 */
    sunlit_attribute_mode mode;
    float *data;
} scene_attribute;

/* One mesh's arrays, as copied from the caller. */
typedef struct scene_mesh_data {
    int64_t vertex_count, triangle_count;
    /* vertex_count x 3 floats and one more: Embree reads vertices with
     * 16-byte loads, so the buffer it shares must be readable 4 bytes past
     * the last vertex (rtcSetSharedGeometryBuffer, Embree 3 API reference). */
    float *positions;
    uint32_t *indices;          /* triangle_count x 3 */
    sunlit_attribute_mode normal_mode;
    float *normals;             /* unit; vertex_count x 3 or triangle_count x 9 */
    sunlit_attribute_mode uv_mode;
    float *uvs;                 /* vertex_count x 2 or triangle_count x 6 */
    uint32_t *material_indices; /* triangle_count, or NULL: all use `material` */
    uint32_t material;
    double largest_coordinate;  /* the largest |position component| */
    int attribute_count;
    scene_attribute *attributes;
    /* Generated coordinates: (p - texspace_location) * texspace_scale + 1/2,
     * texspace_scale = 1 / (2 size) per axis. */
    float texspace_location[3], texspace_scale[3];
} scene_mesh_data;

typedef struct scene_mesh {
    int exists;                 /* staged: not removed */
    scene_mesh_data *live;      /* what the committed Embree scene shares; NULL before */
    scene_mesh_data *staged;    /* replacement waiting for commit; NULL if none */
    RTCScene rtc;               /* the live mesh's BVH (one triangle geometry, id 0) */
    /* Per triangle, its rank among the mesh's emissive triangles
     * (SUNLIT__NOT_EMISSIVE for the others); NULL when none emits. Live. */
    uint32_t *emissive_rank;
    uint32_t emissive_count;
} scene_mesh;

typedef struct scene_instance {
    int exists;                 /* staged */
    int mesh_id;
    int dirty;                  /* staged transform differs from the live one */
    /* Rows 0..2 of the 4x4; after a commit also the live transform's
     * double-precision form (the emissive triangles are built from it). */
    double staged_to_world[12];
    /* Live: */
    int live;                   /* attached to the committed top level */
    float to_world[12];         /* object -> world, rows 0..2 */
    /* Normals: the inverse transpose of the 3x3 part (row-major), which
     * keeps the front side of a surface its front side under a mirroring
     * transform (det < 0) as well. */
    float normal_matrix[9];
    RTCGeometry geometry;       /* RTC_GEOMETRY_TYPE_INSTANCE, geomID = instance id */
    uint32_t emissive_base;     /* first emissive index of this instance */
    /* Cycles' Shadow Terminator settings (terminator.c): staged as set
     * (geometry offset, shading offset), live as used (the cut-off, and
     * the shading offset as its frequency multiplier). */
    double staged_terminator[2];
    float geometry_offset;
    float shading_offset_multiplier;
    /* sunlit_scene_set_instance_holdout and _camera_visible: staged as
     * set, live as used (the camera's as "invisible", so that a zeroed
     * instance is seen). */
    /* Bytes: an instance's record stays within 256 bytes (the budget
     * test_scene holds). */
    unsigned char staged_holdout;
    unsigned char holdout;
    unsigned char staged_camera_invisible;
    unsigned char camera_invisible;
    /* sunlit_scene_set_instance_shadow_catcher: staged as set, live as
     * used (the catcher view holds the live catchers). */
    unsigned char staged_shadow_catcher;
    unsigned char shadow_catcher;
    /* sunlit_scene_set_instance_shadow_visible, as "invisible" (a zeroed
     * instance casts its shadows). */
    unsigned char staged_shadow_invisible;
    unsigned char shadow_invisible;
    /* sunlit_scene_set_instance_bounce_visible, as the kinds of bounce ray
     * that do not see it (bit k: sunlit_bounce_ray k), staged and live. */
    unsigned char staged_bounce_invisible;
    unsigned char bounce_invisible;
    /* sunlit_scene_set_instance_light_group: its emission's group (-1:
     * none), staged and live. */
    signed char staged_light_group;
    signed char light_group;
} scene_instance;

/* The context of every ray the scene traces: Embree's, and for shadow
 * rays through cut-outs the scene (NULL otherwise: every hit blocks) and
 * the light that got through so far (intersect.c). */
typedef struct shadow_context {
    struct RTCIntersectContext base; /* first: Embree hands this pointer back */
    const struct sunlit_scene *scene;
    float transmittance[3]; /* per channel: cut-outs and thin sheets passed */
    int crossings;
    /* The crossings counted so far (instance, distance): a ray through the
     * edge two triangles share meets both at one distance, and the surface
     * must count once. 64 = intersect.c's MAX_CUTOUT_CROSSINGS. */
    unsigned crossed_instance[64];
    float crossed_t[64];
    unsigned char bounce_bit; /* a bounce ray's kind (intersect.c), else 0 */
} shadow_context;

/* The context filter of shadow rays in a scene with cut-outs or thin
 * sheets (intersect.c): a hit on a material with an alpha input lets
 * (1 - coverage) through, one with a straight transmission (thin glass, a
 * Transparent BSDF) that share of the covered part. */
void sunlit__occlusion_filter(const struct RTCFilterFunctionNArguments *args);

/* A lamp prepared for sampling, world frame. */
typedef struct scene_lamp {
    int type;                   /* sunlit_lamp_type */
    float position[3];          /* centre */
    float axis_x[3], axis_y[3]; /* unit: the lamp's X and Y */
    float normal[3];            /* unit: the emitting side, the lamp's -Z */
    float radius;               /* POINT, SPOT: world radius */
    float half_x, half_y;       /* AREA: half extents, world */
    float area;                 /* AREA: world area */
    float cos_half_spot;        /* SPOT */
    float spot_smooth;          /* SPOT: 1 / ((1 - cos_half_spot) blend); 0 = hard edge */
    /* POINT, SPOT: radiant intensity I (per sr); AREA, and POINT/SPOT of
     * radius > 0: the surface's radiance L. */
    float intensity[3];
    float radiance[3];
    int visible_to_camera;
    int light_group;            /* sunlit_scene_set_lamp_light_group; -1: none */
    /* sunlit_scene_set_lamp_bounce_visible: bit k set, rays and lobes of
     * kind k (sunlit_bounce_ray) do not see the lamp. */
    unsigned bounce_invisible;
    double power;               /* flux's luminance: selection weight */
} scene_lamp;

/* An emissive triangle, world frame. */
typedef struct scene_emissive {
    float p0[3], e1[3], e2[3];  /* p0, p1 - p0, p2 - p0 */
    float normal[3];            /* unit, front side (the side that emits) */
    float area;
    float radiance[3];
    int instance_id;            /* whose triangle (the catcher view keeps catchers' only) */
    int two_sided;              /* emits from its back too (emission_two_sided) */
} scene_emissive;

struct sunlit_scene {
    sunlit_device *device;
    RTCDevice rtc_device;
    RTCScene top;               /* instances; NULL until the first commit */
    /* The catcher view: a top level of the live shadow catchers alone,
     * each attached under its instance id (its own instance geometry: an
     * Embree geometry belongs to one scene); NULL without catchers. The
     * shadow catcher's second path traces in it (integrator.c). */
    RTCScene catchers;

    int mesh_count, mesh_capacity;
    scene_mesh *meshes;
    int instance_count, instance_capacity;
    scene_instance *instances;

    /* Materials: the staged list (retained) and the live one (retained
     * separately, so that replacing a staged material never frees one the
     * committed scene still hands out). */
    int material_count, material_capacity;
    sunlit_material **materials;
    int live_material_count;
    sunlit_material **live_materials;
    /* Live: 1 when a live material has an alpha input or lets light
     * straight through (sunlit__bsdf_has_straight), so shadow rays
     * evaluate what passes (sunlit__scene_visibility); 0 keeps them binary. */
    int has_cutouts;
    /* Live: 1 when a live instance is unseen by the camera, so camera rays
     * carry the filter that passes it (sunlit__scene_intersect_camera). */
    int has_camera_invisible;
    /* Live: 1 when a live instance casts no shadow, so shadow rays carry
     * the filter that passes it (sunlit__scene_visibility). */
    int has_shadow_invisible;
    /* The kinds of bounce ray some live instance is invisible to (bits of
     * scene_instance.bounce_invisible). */
    int bounce_invisible;

    sunlit_environment *environment;      /* staged, retained */
    sunlit_environment *live_environment; /* retained */

    int lamp_count, lamp_capacity;        /* staged */
    sunlit_lamp_params *lamps;
    int *lamp_exists;
    int *lamp_groups;                     /* per lamp id: its light group, -1 none */
    unsigned *lamp_bounce_invisible;      /* per lamp id: scene_lamp.bounce_invisible */
    /* sunlit_scene_set_environment_light_groups: staged, and live. */
    int staged_map_group, staged_sun_group;
    int map_group, sun_group;

    /* Live lights. */
    int live_lamp_count;                  /* point, spot, area */
    scene_lamp *live_lamps;
    int parallel_count;                   /* environment's + sun lamps */
    sunlit__environment_light *parallel;
    int *parallel_groups;                 /* each one's light group, -1 none */
    unsigned *parallel_invisible;         /* each one's bounce_invisible (0: the map's) */
    int64_t emissive_count;
    scene_emissive *emissive;
    /* One distribution over the local emitters: the lamps first, then the
     * emissive triangles, weights = the luminance of their flux. */
    sunlit__distribution_1d local;
    int has_local;
    /* The same emitters in a light tree (light_tree.h): the default
     * sampler (sunlit_render_params.light_tree), and for every sampler the
     * hierarchy that finds the lamps a BSDF-sampled ray meets. */
    sunlit__light_tree light_tree;

    /* Renders of this scene started and not yet ended (render.c counts
     * them): commit refuses to replace the live data while one reads it. */
    atomic_int running_renders;
    int committed;              /* nothing changed since the last commit */
    int ever_committed;
    int64_t embree_bytes;       /* the device's Embree bytes gained over our commits */
    double bounds_min[3], bounds_max[3];
};

/* lights.c: rebuild the live lamps, sun lamps and emissive triangles from
 * the staged lamps and the live meshes, instances and materials. */
sunlit_status sunlit__scene_build_lights(sunlit_scene *scene);
void sunlit__scene_free_lights(sunlit_scene *scene);

/* lamps.c: a lamp's parameters checked (a message naming the field) and
 * prepared in the world frame. */
sunlit_status sunlit__lamp_check(const sunlit_lamp_params *p, const char *fn);
void sunlit__lamp_prepare(const sunlit_lamp_params *p, scene_lamp *out);
void sunlit__lamp_prepare_sun(const sunlit_lamp_params *p, sunlit__environment_light *out);

/* lamps.c: sampling of one lamp from p (see sunlit__local_light_sample;
 * the selection probability is NOT applied: weight = L / pdf_w or I / d^2,
 * pdf_w the lamp's own density). 0 when it gives nothing. */
int sunlit__lamp_sample(const scene_lamp *lamp, const float p[3], float u1, float u2,
                        float dir[3], float *distance, float weight[3], float *pdf_w);
/* lamps.c: the ray origin + t dir (dir unit) against the lamp's surface:
 * 1 with *t (t_min < t < t_max), the radiance towards the ray and the
 * lamp's own density for that direction. */
int sunlit__lamp_intersect(const scene_lamp *lamp, const float origin[3], const float dir[3],
                           float t_max, float *t, float radiance[3], float *pdf_w);

#endif
