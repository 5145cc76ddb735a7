/*
 * lights.c — the committed scene's lights (scene.h): the parallel lights
 * (the environment's, then the sun lamps), and the local emitters — point,
 * spot and area lamps and every emissive triangle of every instance, in
 * the world frame — in one distribution by power for next-event
 * estimation (sampling/distribution.c).
 *
 * Power, the selection weight, is the luminance of each emitter's flux:
 * a lamp's (lamps.c), and for a triangle of area A emitting radiance L
 * from its front side, pi A L (a Lambertian emitter: the integral of
 * L cos over the hemisphere is pi L), twice that for a two-sided one. Selecting by power puts the samples
 * where the light is, whatever the emitter (PBRT 3rd ed. 14.6.5).
 *
 * A triangle is sampled uniformly by area (PBRT 3rd ed. 13.6.5: the
 * square-root warp), so its density per steradian at a point p is
 * selection x dist^2 / (cos_l A), cos_l the cosine at the light.
 *
 * The same emitters, by the same power, are also the leaves of a light
 * tree (light_tree.h), which chooses by importance at the shading point:
 * near, facing emitters first. It is the default selection
 * (sunlit_render_params.light_tree), and for both selections the
 * hierarchy that finds the lamps a ray meets.
 */
#include "scene_internal.h"
#include "../environment/environment.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void sunlit__scene_free_lights(sunlit_scene *scene)
{
    free(scene->live_lamps);
    scene->live_lamps = NULL;
    scene->live_lamp_count = 0;
    free(scene->parallel);
    scene->parallel = NULL;
    free(scene->parallel_groups);
    scene->parallel_groups = NULL;
    free(scene->parallel_invisible);
    scene->parallel_invisible = NULL;
    scene->parallel_count = 0;
    free(scene->emissive);
    scene->emissive = NULL;
    scene->emissive_count = 0;
    if (scene->has_local || scene->local.cdf)
        sunlit__distribution_1d_free(&scene->local);
    memset(&scene->local, 0, sizeof scene->local);
    scene->has_local = 0;
    sunlit__light_tree_free(&scene->light_tree);
}

/* The front-side emission of a material node (zero when it emits nothing).
 * Emission that a shading program drives is zero here: it varies over the
 * triangle, so the emitter sampler cannot weigh it, and BSDF-sampled rays
 * alone find it (the integrator then gives it full weight). */
static void front_emission(const sunlit__material *m, float rgb[3])
{
    const float up[3] = {0.0f, 0.0f, 1.0f};
    if (m->shader && m->input[SUNLIT__INPUT_EMISSION] >= 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    sunlit__material_emission(m, up, rgb);
}

static int emits(const float rgb[3])
{
    return rgb[0] > 0.0f || rgb[1] > 0.0f || rgb[2] > 0.0f;
}

/* Per mesh, the rank of each emissive triangle. */
static sunlit_status rank_emissive(sunlit_scene *scene, scene_mesh *mesh)
{
    free(mesh->emissive_rank);
    mesh->emissive_rank = NULL;
    mesh->emissive_count = 0;
    const scene_mesh_data *d = mesh->live;
    if (!d)
        return SUNLIT_OK;
    /* Which of the scene's materials emit. */
    int any = 0;
    for (int k = 0; k < scene->live_material_count && !any; ++k) {
        float e[3];
        front_emission(sunlit__material_node(scene->live_materials[k]), e);
        any = emits(e);
    }
    if (!any)
        return SUNLIT_OK;
    uint32_t count = 0;
    uint32_t *rank = NULL;
    for (int64_t t = 0; t < d->triangle_count; ++t) {
        uint32_t mi = d->material_indices ? d->material_indices[t] : d->material;
        float e[3];
        front_emission(sunlit__material_node(scene->live_materials[mi]), e);
        if (!emits(e))
            continue;
        if (!rank) {
            rank = sunlit__alloc_array((size_t)d->triangle_count, sizeof *rank,
                                       "emissive triangle ranks");
            if (!rank)
                return SUNLIT_ERROR_OUT_OF_MEMORY;
            for (int64_t k = 0; k < d->triangle_count; ++k)
                rank[k] = SUNLIT__NOT_EMISSIVE;
        }
        rank[t] = count++;
    }
    mesh->emissive_rank = rank;
    mesh->emissive_count = count;
    return SUNLIT_OK;
}

static void world_point(const double m[12], const float p[3], double out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
}

/* ---- the light tree's leaves ----------------------------------------------------- */

static void box_add(sunlit__light_bounds *b, const float q[3])
{
    for (int k = 0; k < 3; ++k) {
        b->lo[k] = fminf(b->lo[k], q[k]);
        b->hi[k] = fmaxf(b->hi[k], q[k]);
    }
}

static void box_start(sunlit__light_bounds *b)
{
    for (int k = 0; k < 3; ++k) {
        b->lo[k] = INFINITY;
        b->hi[k] = -INFINITY;
    }
}

/* A lamp's leaf: its surface's box (a point lamp's position), and the
 * directions it emits in. Boxes of lamps a ray can hit are widened by a
 * little more than float rounding, so the traversal's slab test never
 * rejects a ray the lamp's own test accepts (a flat area lamp's box has no
 * thickness). */
static sunlit__light_bounds lamp_bounds(const scene_lamp *l)
{
    sunlit__light_bounds b;
    box_start(&b);
    b.power = (float)fmin(l->power, (double)FLT_MAX);
    b.axis[0] = l->normal[0];
    b.axis[1] = l->normal[1];
    b.axis[2] = l->normal[2];
    if (l->type == SUNLIT_LAMP_POINT || l->type == SUNLIT_LAMP_SPOT) {
        for (int k = 0; k < 3; ++k) {
            b.lo[k] = l->position[k] - l->radius;
            b.hi[k] = l->position[k] + l->radius;
        }
        b.hittable = l->radius > 0.0f;
        /* Omnidirectional, or the spot's cone; the spread pi / 2 covers
         * the sphere's surface leaving the cone at any angle. */
        b.cos_theta_o = l->type == SUNLIT_LAMP_SPOT ? l->cos_half_spot : -1.0f;
        b.cos_theta_e = 0.0f;
    } else {
        /* The rectangle's corners, or those of the disk's square. */
        for (int i = -1; i <= 1; i += 2)
            for (int j = -1; j <= 1; j += 2) {
                float q[3];
                for (int k = 0; k < 3; ++k)
                    q[k] = l->position[k] + (float)i * l->half_x * l->axis_x[k] +
                           (float)j * l->half_y * l->axis_y[k];
                box_add(&b, q);
            }
        b.hittable = 1;
        b.cos_theta_o = 1.0f; /* one-sided: about its normal, */
        b.cos_theta_e = 0.0f; /* to the horizon */
    }
    if (b.hittable) {
        float scale = 0.0f;
        for (int k = 0; k < 3; ++k)
            scale = fmaxf(scale, fmaxf(fabsf(b.lo[k]), fabsf(b.hi[k])));
        float pad = 1e-5f * scale + 1e-30f;
        for (int k = 0; k < 3; ++k) {
            b.lo[k] -= pad;
            b.hi[k] += pad;
        }
    }
    return b;
}

/* An emissive triangle's leaf: one-sided about its front normal, or
 * every direction for a two-sided emitter. */
static sunlit__light_bounds triangle_bounds(const scene_emissive *e, double power)
{
    sunlit__light_bounds b;
    box_start(&b);
    float q[3];
    box_add(&b, e->p0);
    for (int k = 0; k < 3; ++k)
        q[k] = e->p0[k] + e->e1[k];
    box_add(&b, q);
    for (int k = 0; k < 3; ++k)
        q[k] = e->p0[k] + e->e2[k];
    box_add(&b, q);
    for (int k = 0; k < 3; ++k)
        b.axis[k] = e->normal[k];
    b.cos_theta_o = e->two_sided ? -1.0f : 1.0f;
    b.cos_theta_e = 0.0f;
    b.power = (float)fmin(power, (double)FLT_MAX);
    b.hittable = 0; /* Embree finds triangles */
    return b;
}

static sunlit_status build_light_tree(sunlit_scene *scene, const double *power, int count)
{
    sunlit__light_bounds *leaves =
        sunlit__alloc_array((size_t)count, sizeof *leaves, "light tree leaves");
    if (!leaves)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int k = 0; k < count; ++k)
        leaves[k] = k < scene->live_lamp_count
                        ? lamp_bounds(&scene->live_lamps[k])
                        : triangle_bounds(&scene->emissive[k - scene->live_lamp_count],
                                          power[k]);
    sunlit_status status = sunlit__light_tree_build(&scene->light_tree, leaves, count);
    free(leaves);
    return status;
}

sunlit_status sunlit__scene_build_lights(sunlit_scene *scene)
{
    const char *fn = "sunlit_scene_commit";
    sunlit__scene_free_lights(scene);
    sunlit_status status = SUNLIT_OK;

    /* Parallel lights: the environment's first, then the sun lamps. */
    int env_lights = scene->live_environment ? scene->live_environment->light_count : 0;
    int suns = 0, locals = 0;
    for (int k = 0; k < scene->lamp_count; ++k)
        if (scene->lamp_exists[k]) {
            if (scene->lamps[k].type == SUNLIT_LAMP_SUN)
                ++suns;
            else
                ++locals;
        }
    if (env_lights + suns > 0) {
        scene->parallel = sunlit__alloc_array((size_t)(env_lights + suns),
                                              sizeof *scene->parallel, "parallel lights");
        if (!scene->parallel)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        scene->parallel_groups = sunlit__alloc_array((size_t)(env_lights + suns),
                                                     sizeof *scene->parallel_groups,
                                                     "parallel lights' groups");
        scene->parallel_invisible = sunlit__alloc_array((size_t)(env_lights + suns),
                                                        sizeof *scene->parallel_invisible,
                                                        "parallel lights' visibility");
        if (!scene->parallel_groups || !scene->parallel_invisible)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        if (env_lights)
            memcpy(scene->parallel, scene->live_environment->lights,
                   (size_t)env_lights * sizeof *scene->parallel);
        for (int i = 0; i < env_lights; ++i) {
            scene->parallel_groups[i] = scene->sun_group;
            scene->parallel_invisible[i] = 0;
        }
        int n = env_lights;
        for (int k = 0; k < scene->lamp_count; ++k)
            if (scene->lamp_exists[k] && scene->lamps[k].type == SUNLIT_LAMP_SUN) {
                sunlit__lamp_prepare_sun(&scene->lamps[k], &scene->parallel[n]);
                scene->parallel[n].source_index = -1 - k; /* a lamp, not an extracted source */
                scene->parallel_groups[n] = scene->lamp_groups[k];
                scene->parallel_invisible[n] = scene->lamp_bounce_invisible[k];
                ++n;
            }
        scene->parallel_count = n;
    }
    if (locals > 0) {
        scene->live_lamps = sunlit__alloc_array((size_t)locals, sizeof *scene->live_lamps,
                                                "lamps");
        if (!scene->live_lamps)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        int n = 0;
        for (int k = 0; k < scene->lamp_count; ++k)
            if (scene->lamp_exists[k] && scene->lamps[k].type != SUNLIT_LAMP_SUN) {
                sunlit__lamp_prepare(&scene->lamps[k], &scene->live_lamps[n]);
                scene->live_lamps[n].bounce_invisible = scene->lamp_bounce_invisible[k];
                scene->live_lamps[n++].light_group = scene->lamp_groups[k];
            }
        scene->live_lamp_count = n;
    }

    /* Emissive triangles. */
    for (int m = 0; m < scene->mesh_count && status == SUNLIT_OK; ++m)
        status = rank_emissive(scene, &scene->meshes[m]);
    if (status != SUNLIT_OK)
        return status;
    int64_t total = 0;
    for (int i = 0; i < scene->instance_count; ++i) {
        scene_instance *in = &scene->instances[i];
        in->emissive_base = (uint32_t)total;
        if (in->live)
            total += scene->meshes[in->mesh_id].emissive_count;
    }
    if (total + scene->live_lamp_count > INT32_MAX)
        return sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                            "%s: %lld emissive triangles over the instances, more than the "
                            "light distribution holds (2^31 - 1)",
                            fn, (long long)total);
    if (total > 0) {
        scene->emissive = sunlit__alloc_array((size_t)total, sizeof *scene->emissive,
                                              "emissive triangles");
        if (!scene->emissive)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        for (int i = 0; i < scene->instance_count; ++i) {
            const scene_instance *in = &scene->instances[i];
            const scene_mesh *mesh = &scene->meshes[in->mesh_id];
            if (!in->live || !mesh->emissive_rank)
                continue;
            const scene_mesh_data *d = mesh->live;
            const double *x = in->staged_to_world; /* = the live one after commit */
            double det = x[0] * (x[5] * x[10] - x[6] * x[9]) -
                         x[1] * (x[4] * x[10] - x[6] * x[8]) +
                         x[2] * (x[4] * x[9] - x[5] * x[8]);
            for (int64_t t = 0; t < d->triangle_count; ++t) {
                uint32_t r = mesh->emissive_rank[t];
                if (r == SUNLIT__NOT_EMISSIVE)
                    continue;
                scene_emissive *e = &scene->emissive[in->emissive_base + r];
                e->instance_id = i;
                const uint32_t *idx = d->indices + 3 * (size_t)t;
                double p[3][3];
                for (int c = 0; c < 3; ++c)
                    world_point(x, d->positions + 3 * (size_t)idx[c], p[c]);
                double e1[3], e2[3], n[3];
                for (int k = 0; k < 3; ++k) {
                    e1[k] = p[1][k] - p[0][k];
                    e2[k] = p[2][k] - p[0][k];
                }
                n[0] = e1[1] * e2[2] - e1[2] * e2[1];
                n[1] = e1[2] * e2[0] - e1[0] * e2[2];
                n[2] = e1[0] * e2[1] - e1[1] * e2[0];
                double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                /* A mirroring instance reverses the world winding; the
                 * front stays the side the object-space winding names. */
                double sign = det < 0.0 ? -1.0 : 1.0;
                for (int k = 0; k < 3; ++k) {
                    e->p0[k] = (float)p[0][k];
                    e->e1[k] = (float)e1[k];
                    e->e2[k] = (float)e2[k];
                    e->normal[k] = len > 0.0 ? (float)(sign * n[k] / len) : 0.0f;
                }
                e->area = (float)(0.5 * len);
                uint32_t mi = d->material_indices ? d->material_indices[t] : d->material;
                const sunlit__material *node = sunlit__material_node(scene->live_materials[mi]);
                front_emission(node, e->radiance);
                e->two_sided = node->emission_two_sided;
            }
        }
    }
    scene->emissive_count = total;

    /* One distribution over lamps then triangles. */
    int count = scene->live_lamp_count + (int)total;
    if (count == 0)
        return SUNLIT_OK;
    double *w = sunlit__alloc_array((size_t)count, sizeof *w, "local light weights");
    if (!w)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int k = 0; k < scene->live_lamp_count; ++k)
        w[k] = scene->live_lamps[k].power;
    for (int64_t k = 0; k < total; ++k) {
        const scene_emissive *e = &scene->emissive[k];
        double l = sunlit__luminance_f(e->radiance);
        double power = SUNLIT__PI * e->area * l * (e->two_sided ? 2.0 : 1.0);
        w[scene->live_lamp_count + k] = isfinite(power) && power > 0.0 ? power : 0.0;
    }
    status = sunlit__distribution_1d_init(&scene->local, w, count);
    if (status == SUNLIT_OK)
        status = build_light_tree(scene, w, count);
    free(w);
    if (status != SUNLIT_OK)
        return status;
    scene->has_local = scene->local.total > 0.0;
    return SUNLIT_OK;
}

/* ---- sampling ------------------------------------------------------------------------ */

static inline float dotf(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The probability that the selection `light_tree` names picks emitter k
 * for a point p of normal n (NULL: none). */
static float selection_pmf(const sunlit_scene *scene, int light_tree, const float p[3],
                           const float n[3], int k)
{
    if (light_tree)
        return sunlit__light_tree_pmf(&scene->light_tree, p, n, k);
    return (float)sunlit__distribution_1d_pmf(&scene->local, k);
}

int sunlit__scene_sample_local_light(const sunlit_scene *scene, const float p[3],
                                     const float n[3], int light_tree, float u_select, float u1,
                                     float u2, sunlit__local_light_sample *out)
{
    if (!scene->has_local)
        return 0;
    int k;
    float select;
    if (light_tree) {
        if (!sunlit__light_tree_sample(&scene->light_tree, p, n, u_select, &k, &select))
            return 0;
    } else {
        k = sunlit__distribution_1d_sample_discrete(&scene->local, u_select, NULL);
        select = (float)sunlit__distribution_1d_pmf(&scene->local, k);
    }
    if (!(select > 0.0f))
        return 0;
    if (k < scene->live_lamp_count) {
        float weight[3], pdf;
        if (!sunlit__lamp_sample(&scene->live_lamps[k], p, u1, u2, out->direction,
                                 &out->distance, weight, &pdf))
            return 0;
        for (int c = 0; c < 3; ++c)
            out->weight[c] = weight[c] / select;
        out->pdf_w = pdf * select;
        out->source_kind = SUNLIT__SOURCE_LAMPS;
        out->instance_id = -1;
        out->light_group = scene->live_lamps[k].light_group;
        out->bounce_invisible = scene->live_lamps[k].bounce_invisible;
        return out->weight[0] > 0.0f || out->weight[1] > 0.0f || out->weight[2] > 0.0f;
    }
    const scene_emissive *e = &scene->emissive[k - scene->live_lamp_count];
    /* Uniform on the triangle: the square-root warp (PBRT 3rd ed. 13.6.5). */
    float su = sqrtf(u1), b1 = su * (1.0f - u2), b2 = su * u2;
    float q[3];
    for (int c = 0; c < 3; ++c)
        q[c] = e->p0[c] + b1 * e->e1[c] + b2 * e->e2[c] - p[c];
    float d2 = dotf(q, q), d = sqrtf(d2);
    if (!(d > 0.0f))
        return 0;
    for (int c = 0; c < 3; ++c)
        out->direction[c] = q[c] / d;
    float cos_l = -dotf(out->direction, e->normal);
    if (e->two_sided)
        cos_l = fabsf(cos_l);
    if (!(cos_l > 0.0f) || !(e->area > 0.0f))
        return 0; /* the back of a one-sided emitter, which emits nothing */
    float pdf = select * d2 / (cos_l * e->area);
    if (!(pdf > 0.0f) || !isfinite(pdf))
        return 0;
    for (int c = 0; c < 3; ++c)
        out->weight[c] = e->radiance[c] / pdf;
    out->distance = d;
    out->pdf_w = pdf;
    out->source_kind = SUNLIT__SOURCE_EMISSION;
    out->instance_id = e->instance_id;
    out->light_group = scene->instances[e->instance_id].light_group;
    out->bounce_invisible = scene->instances[e->instance_id].bounce_invisible;
    return 1;
}

float sunlit__scene_emissive_pdf(const sunlit_scene *scene, const float p[3],
                                 const float n[3], int light_tree, const float direction[3],
                                 const sunlit__hit *hit)
{
    if (!scene->has_local || hit->emissive_index == SUNLIT__NOT_EMISSIVE ||
        (int64_t)hit->emissive_index >= scene->emissive_count)
        return 0.0f;
    const scene_emissive *e = &scene->emissive[hit->emissive_index];
    float cos_l = -dotf(direction, e->normal);
    if (e->two_sided)
        cos_l = fabsf(cos_l);
    if (!(cos_l > 0.0f) || !(e->area > 0.0f))
        return 0.0f;
    float q[3] = {hit->position[0] - p[0], hit->position[1] - p[1], hit->position[2] - p[2]};
    float select = selection_pmf(scene, light_tree, p, n,
                                 scene->live_lamp_count + (int)hit->emissive_index);
    return select * dotf(q, q) / (cos_l * e->area);
}

/* Every lamp on a ray, nearest kept first when there are more than fit. */
typedef struct lamps_query {
    const sunlit_scene *scene;
    const float *origin, *direction;
    int ray;
    float t_max;
    int count, capacity;
    sunlit__lamp_hit *hits;
} lamps_query;

static void collect_lamp(void *context, int k, float *t_max)
{
    lamps_query *q = context;
    const scene_lamp *lamp = &q->scene->live_lamps[k];
    (void)t_max; /* a lamp does not stop the ray: every one behind it counts too */
    if (q->ray == SUNLIT__RAY_KIND_CAMERA ? !lamp->visible_to_camera
                                          : q->ray >= 0 && (lamp->bounce_invisible >> q->ray & 1u))
        return;
    sunlit__lamp_hit h;
    if (!sunlit__lamp_intersect(lamp, q->origin, q->direction, q->t_max, &h.t, h.radiance,
                                &h.pdf_w))
        return;
    h.lamp = k;
    h.light_group = lamp->light_group;
    int at;
    if (q->count < q->capacity) {
        at = q->count++;
    } else {
        if (h.t >= q->hits[q->capacity - 1].t)
            return; /* full, and no nearer than the farthest kept */
        at = q->capacity - 1;
    }
    /* Insertion by distance. */
    while (at > 0 && q->hits[at - 1].t > h.t) {
        q->hits[at] = q->hits[at - 1];
        --at;
    }
    q->hits[at] = h;
}

int sunlit__scene_lamps_on_ray(const sunlit_scene *scene, const float origin[3],
                               const float direction[3], float t_max, int ray,
                               const float from[3], const float from_normal[3], int light_tree,
                               sunlit__lamp_hit *hits, int capacity)
{
    if (capacity <= 0)
        return 0;
    lamps_query q = {.scene = scene, .origin = origin, .direction = direction, .ray = ray,
                     .t_max = t_max, .capacity = capacity, .hits = hits};
    float reach = t_max;
    sunlit__light_tree_traverse(&scene->light_tree, origin, direction, &reach, collect_lamp, &q);
    for (int i = 0; i < q.count; ++i)
        hits[i].pdf_w *= selection_pmf(scene, light_tree, from, from_normal, hits[i].lamp);
    return q.count;
}

int sunlit__scene_intersect_lamps(const sunlit_scene *scene, const float origin[3],
                                  const float direction[3], float t_max, int ray,
                                  const float from[3], const float from_normal[3],
                                  int light_tree, float *t, float radiance[3], float *pdf_w,
                                  int *light_group)
{
    /* The nearest of the lamps on the ray: room for one keeps it. */
    sunlit__lamp_hit hit;
    if (!sunlit__scene_lamps_on_ray(scene, origin, direction, t_max, ray, from, from_normal,
                                    light_tree, &hit, 1))
        return 0;
    *t = hit.t;
    for (int c = 0; c < 3; ++c)
        radiance[c] = hit.radiance[c];
    *pdf_w = hit.pdf_w;
    *light_group = hit.light_group;
    return 1;
}
