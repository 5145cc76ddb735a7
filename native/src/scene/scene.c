/*
 * scene.c — the scene handle (sunlit.h, "scenes"): meshes copied from the
 * caller's arrays, instances, the material list, the environment, the
 * lamps, and the commit that turns the staged state into the live one the
 * integrator reads (scene_internal.h).
 *
 * Embree (Embree 3 API reference, "Scene Object", "Instances"): one
 * RTCScene per mesh holding one triangle geometry whose vertex and index
 * buffers are shared with the library's copies (stored once), and one
 * top-level RTCScene of RTC_GEOMETRY_TYPE_INSTANCE geometries, attached
 * with the instance id as geometry id, so a hit's instID[0] is our
 * instance id. Commit builds the BVH of added or replaced meshes only;
 * moving an instance updates its transform and rebuilds the top level,
 * whose BVH is over instances' boxes (cheap: no triangle is touched).
 */
#include "scene_internal.h"
#include "../environment/environment.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_COUNT ((int64_t)INT32_MAX) /* vertices or triangles per mesh */

/* The largest |coordinate| of a vertex, in the object frame and in the
 * world (scene units). Embree takes boxes and rays only within FLT_LARGE =
 * 1.844e18 (Embree 3, common/math/constants.h; RayK::valid()): past it a
 * primitive's box is invalid and Debian's Embree, which keeps its asserts,
 * aborts in the top-level builder (HeuristicArrayOpenMergeSAH, "diag[dim] >
 * 0", found by fuzz_scene with a vertex at 1.7e22), and a hit there would
 * start a ray Embree refuses. */
#define SCENE_MAX_COORDINATE 1e18

/* ---- small helpers ------------------------------------------------------------ */

static sunlit_status record(const sunlit_scene *scene, sunlit_status status)
{
    return sunlit__device_record(scene ? scene->device : NULL, status);
}

static sunlit_status embree_check(const sunlit_scene *scene, const char *what)
{
    enum RTCError code = rtcGetDeviceError(scene->rtc_device);
    if (code == RTC_ERROR_NONE)
        return SUNLIT_OK;
    return sunlit__fail(code == RTC_ERROR_OUT_OF_MEMORY ? SUNLIT_ERROR_OUT_OF_MEMORY
                                                        : SUNLIT_ERROR_INTERNAL,
                        "sunlit_scene_commit: Embree failed in %s (error %d)", what, (int)code);
}

/* Grow *array of *capacity elements of `size` bytes to hold `need`. */
static sunlit_status grow(void **array, int *capacity, int need, size_t size, const char *what)
{
    if (need <= *capacity)
        return SUNLIT_OK;
    int cap = *capacity ? *capacity : 8;
    while (cap < need)
        cap = cap > INT32_MAX / 2 ? INT32_MAX : cap * 2;
    void *grown = realloc(*array, (size_t)cap * size);
    if (!grown)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory growing to %d", what,
                            cap);
    memset((char *)grown + (size_t)*capacity * size, 0, (size_t)(cap - *capacity) * size);
    *array = grown;
    *capacity = cap;
    return SUNLIT_OK;
}

static void free_mesh_data(scene_mesh_data *d)
{
    if (!d)
        return;
    free(d->positions);
    free(d->indices);
    free(d->normals);
    free(d->uvs);
    free(d->material_indices);
    for (int k = 0; k < d->attribute_count; ++k)
        free(d->attributes[k].data);
    free(d->attributes);
    free(d);
}

/* ---- create / destroy ------------------------------------------------------------ */

sunlit_status sunlit_scene_create(sunlit_device *device, sunlit_scene **out)
{
    const char *fn = "sunlit_scene_create";
    if (!out)
        return sunlit__device_record(device,
                                     sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: out is NULL",
                                                  fn));
    if (!device) {
        device = sunlit__device_default();
        if (!device)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    RTCDevice rtc;
    sunlit_status status = sunlit__device_embree(device, &rtc);
    if (status != SUNLIT_OK)
        return sunlit__device_record(device, status);
    sunlit_scene *scene = sunlit__calloc_array(1, sizeof *scene, fn);
    if (!scene)
        return sunlit__device_record(device, SUNLIT_ERROR_OUT_OF_MEMORY);
    scene->device = device;
    scene->rtc_device = rtc;
    scene->staged_map_group = scene->staged_sun_group = -1;
    scene->map_group = scene->sun_group = -1;
    scene->top = rtcNewScene(rtc);
    if (!scene->top) {
        free(scene);
        return sunlit__device_record(device, sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY,
                                                          "%s: rtcNewScene failed", fn));
    }
    /* ROBUST: Embree's watertight, no-shortcut traversal, so that rays
     * through shared edges and vertices of adjacent triangles cannot slip
     * between them (a light leak); DYNAMIC with LOW quality: the top
     * level is rebuilt whenever an instance moves, and a fast build over a
     * few thousand instance boxes is what Embree recommends for that
     * (rtcSetSceneFlags, rtcSetSceneBuildQuality). CONTEXT_FILTER_FUNCTION:
     * shadow rays through cut-outs carry a filter (intersect.c). */
    rtcSetSceneFlags(scene->top, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_DYNAMIC |
                                     RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene->top, RTC_BUILD_QUALITY_LOW);
    *out = scene;
    return SUNLIT_OK;
}

void sunlit_scene_destroy(sunlit_scene *scene)
{
    if (!scene)
        return;
    for (int i = 0; i < scene->instance_count; ++i)
        if (scene->instances[i].geometry)
            rtcReleaseGeometry(scene->instances[i].geometry);
    if (scene->top)
        rtcReleaseScene(scene->top);
    if (scene->catchers)
        rtcReleaseScene(scene->catchers);
    for (int m = 0; m < scene->mesh_count; ++m) {
        scene_mesh *mesh = &scene->meshes[m];
        if (mesh->rtc)
            rtcReleaseScene(mesh->rtc);
        free_mesh_data(mesh->live);
        free_mesh_data(mesh->staged);
        free(mesh->emissive_rank);
    }
    free(scene->meshes);
    free(scene->instances);
    for (int i = 0; i < scene->material_count; ++i)
        sunlit_material_release(scene->materials[i]);
    for (int i = 0; i < scene->live_material_count; ++i)
        sunlit_material_release(scene->live_materials[i]);
    free(scene->materials);
    free(scene->live_materials);
    sunlit_environment_release(scene->environment);
    sunlit_environment_release(scene->live_environment);
    free(scene->lamps);
    free(scene->lamp_exists);
    free(scene->lamp_groups);
    free(scene->lamp_bounce_invisible);
    sunlit__scene_free_lights(scene);
    free(scene);
}

/* ---- meshes ------------------------------------------------------------------------ */

void sunlit_mesh_params_init(sunlit_mesh_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->normal_mode = SUNLIT_ATTRIBUTE_NONE;
    params->uv_mode = SUNLIT_ATTRIBUTE_NONE;
}

void sunlit_mesh_attribute_init(sunlit_mesh_attribute *attribute)
{
    if (!attribute)
        return;
    memset(attribute, 0, sizeof *attribute);
    attribute->size = sizeof *attribute;
    attribute->kind = SUNLIT_MESH_ATTRIBUTE_GENERIC;
    attribute->components = 2;
    attribute->mode = SUNLIT_ATTRIBUTE_PER_CORNER;
}

static int finite3(const float *v)
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* Copy `count` attribute vectors of `dim` floats, normalising normals
 * (dim 3; a zero normal stays zero and shading falls back to the face). */
static sunlit_status copy_attribute(const float *in, int64_t count, int dim, int normalise,
                                    const char *fn, const char *name, const char *unit,
                                    float **out)
{
    float *a = sunlit__alloc_array((size_t)count * dim, sizeof(float), name);
    if (!a)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int64_t i = 0; i < count; ++i) {
        const float *v = in + (size_t)i * dim;
        for (int k = 0; k < dim; ++k)
            if (!isfinite(v[k])) {
                free(a);
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: %s of %s %lld is not finite (component %d = %g)", fn,
                                    name, unit, (long long)i, k, v[k]);
            }
        float *o = a + (size_t)i * dim;
        if (normalise) {
            double l = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
            for (int k = 0; k < 3; ++k)
                o[k] = l > 0.0 ? (float)(v[k] / l) : 0.0f;
        } else {
            memcpy(o, v, (size_t)dim * sizeof(float));
        }
    }
    *out = a;
    return SUNLIT_OK;
}

/* The named attributes (sunlit_mesh_attribute), each checked and copied;
 * the first bad one is named by its index and name. */
static sunlit_status copy_named_attributes(const sunlit_mesh_params *p, const char *fn,
                                           scene_mesh_data *d)
{
    if (p->attribute_count < 0 || p->attribute_count > 4096 ||
        (p->attribute_count > 0 && !p->attributes))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: attribute_count %d%s, expected 0 .. 4096 with an array", fn,
                            p->attribute_count, p->attributes ? "" : " (attributes NULL)");
    if (p->attribute_count == 0)
        return SUNLIT_OK;
    d->attributes = sunlit__calloc_array((size_t)p->attribute_count, sizeof *d->attributes,
                                         "mesh attributes");
    if (!d->attributes)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int k = 0; k < p->attribute_count; ++k) {
        sunlit_mesh_attribute a;
        sunlit_mesh_attribute_init(&a);
        sunlit_status status = SUNLIT__STRUCT_IN(sunlit_mesh_attribute, &a, &p->attributes[k],
                                                 fn);
        if (status != SUNLIT_OK)
            return status;
        const char *name = a.name ? a.name : "";
        if ((int)a.kind < 0 || (int)a.kind > SUNLIT_MESH_ATTRIBUTE_TANGENT ||
            a.components < 1 || a.components > 4 ||
            (a.kind == SUNLIT_MESH_ATTRIBUTE_TANGENT && a.components != 4) ||
            (a.mode != SUNLIT_ATTRIBUTE_PER_VERTEX && a.mode != SUNLIT_ATTRIBUTE_PER_CORNER) ||
            !a.data)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: attribute %d ('%s'): kind %d, %d components, mode %d%s: "
                                "expected GENERIC with 1 .. 4 or TANGENT with 4, per vertex or "
                                "per corner, with data",
                                fn, k, name, (int)a.kind, a.components, (int)a.mode,
                                a.data ? "" : ", no data");
        int per_vertex = a.mode == SUNLIT_ATTRIBUTE_PER_VERTEX;
        int64_t n = per_vertex ? p->vertex_count : p->triangle_count * 3;
        scene_attribute *o = &d->attributes[d->attribute_count];
        status = copy_attribute(a.data, n, a.components, 0, fn, name,
                                per_vertex ? "vertex" : "corner", &o->data);
        if (status != SUNLIT_OK)
            return status;
        o->hash = sunlit__attribute_hash(name);
        o->kind = (int)a.kind;
        o->components = a.components;
        o->mode = a.mode;
        ++d->attribute_count;
    }
    return SUNLIT_OK;
}

/* Blender's texture space: the one given, or the mesh's bounding box
 * (its "auto texture space": location the box's centre, size its half
 * extents, a flat axis given size 1, BKE_mesh_texspace_calc). */
static void set_texspace(const sunlit_mesh_params *p, scene_mesh_data *d)
{
    float loc[3], size[3];
    int given = p->texspace_size[0] != 0.0f || p->texspace_size[1] != 0.0f ||
                p->texspace_size[2] != 0.0f;
    if (given) {
        memcpy(loc, p->texspace_location, sizeof loc);
        memcpy(size, p->texspace_size, sizeof size);
    } else {
        float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int64_t v = 0; v < d->vertex_count; ++v)
            for (int k = 0; k < 3; ++k) {
                float x = d->positions[3 * (size_t)v + k];
                lo[k] = fminf(lo[k], x);
                hi[k] = fmaxf(hi[k], x);
            }
        for (int k = 0; k < 3; ++k) {
            loc[k] = 0.5f * (lo[k] + hi[k]);
            size[k] = 0.5f * (hi[k] - lo[k]);
        }
    }
    for (int k = 0; k < 3; ++k) {
        if (!(size[k] != 0.0f) || !isfinite(size[k]))
            size[k] = 1.0f;
        d->texspace_location[k] = isfinite(loc[k]) ? loc[k] : 0.0f;
        d->texspace_scale[k] = 0.5f / size[k];
    }
}

static sunlit_status copy_mesh(const sunlit_mesh_params *given, const char *fn,
                               scene_mesh_data **out)
{
    if (!given)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: params is NULL", fn);
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    sunlit_status status = SUNLIT__STRUCT_IN(sunlit_mesh_params, &p, given, fn);
    if (status != SUNLIT_OK)
        return status;
    if (p.vertex_count < 1 || p.vertex_count > MAX_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: vertex_count %lld, expected 1 .. 2^31 - 1", fn,
                            (long long)p.vertex_count);
    if (p.triangle_count < 1 || p.triangle_count > MAX_COUNT)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: triangle_count %lld, expected 1 .. 2^31 - 1", fn,
                            (long long)p.triangle_count);
    if (!p.positions || !p.indices)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !p.positions ? "positions" : "indices");
    if ((int)p.normal_mode < 0 || (int)p.normal_mode > 2 || (int)p.uv_mode < 0 ||
        (int)p.uv_mode > 2)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: normal_mode %d or uv_mode %d is not a sunlit_attribute_mode", fn,
                            (int)p.normal_mode, (int)p.uv_mode);
    if (p.normal_mode != SUNLIT_ATTRIBUTE_NONE && !p.normals)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: normal_mode %d without normals", fn, (int)p.normal_mode);
    if (p.uv_mode != SUNLIT_ATTRIBUTE_NONE && !p.uvs)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: uv_mode %d without uvs", fn,
                            (int)p.uv_mode);
    /* Positions first: the first offending vertex is named. */
    double largest = 0.0;
    for (int64_t v = 0; v < p.vertex_count; ++v) {
        const float *x = p.positions + 3 * (size_t)v;
        if (!finite3(x))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: vertex %lld has a NaN or infinite position (%g, %g, %g)", fn,
                                (long long)v, x[0], x[1], x[2]);
        double m = fmax(fabs((double)x[0]), fmax(fabs((double)x[1]), fabs((double)x[2])));
        if (m > SCENE_MAX_COORDINATE)
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: vertex %lld at (%g, %g, %g) is past %g scene units", fn,
                                (long long)v, x[0], x[1], x[2], SCENE_MAX_COORDINATE);
        largest = fmax(largest, m);
    }
    for (int64_t t = 0; t < p.triangle_count; ++t)
        for (int k = 0; k < 3; ++k)
            if ((int64_t)p.indices[3 * t + k] >= p.vertex_count)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: triangle %lld: index %u (corner %d) is past vertex_count "
                                    "%lld",
                                    fn, (long long)t, p.indices[3 * t + k], k,
                                    (long long)p.vertex_count);

    scene_mesh_data *d = sunlit__calloc_array(1, sizeof *d, fn);
    if (!d)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    d->vertex_count = p.vertex_count;
    d->triangle_count = p.triangle_count;
    d->normal_mode = p.normal_mode;
    d->uv_mode = p.uv_mode;
    d->material = p.material;
    d->largest_coordinate = largest;
    d->positions = sunlit__alloc_array((size_t)p.vertex_count * 3 + 1, sizeof(float),
                                       "mesh positions");
    d->indices = sunlit__alloc_array((size_t)p.triangle_count * 3, sizeof(uint32_t),
                                     "mesh indices");
    if (!d->positions || !d->indices) {
        free_mesh_data(d);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    memcpy(d->positions, p.positions, (size_t)p.vertex_count * 3 * sizeof(float));
    d->positions[(size_t)p.vertex_count * 3] = 0.0f; /* Embree's padding */
    memcpy(d->indices, p.indices, (size_t)p.triangle_count * 3 * sizeof(uint32_t));
    if (p.normal_mode != SUNLIT_ATTRIBUTE_NONE) {
        int per_vertex = p.normal_mode == SUNLIT_ATTRIBUTE_PER_VERTEX;
        int64_t n = per_vertex ? p.vertex_count : p.triangle_count * 3;
        status = copy_attribute(p.normals, n, 3, 1, fn, "normal",
                                per_vertex ? "vertex" : "corner", &d->normals);
    }
    if (status == SUNLIT_OK && p.uv_mode != SUNLIT_ATTRIBUTE_NONE) {
        int per_vertex = p.uv_mode == SUNLIT_ATTRIBUTE_PER_VERTEX;
        int64_t n = per_vertex ? p.vertex_count : p.triangle_count * 3;
        status = copy_attribute(p.uvs, n, 2, 0, fn, "uv", per_vertex ? "vertex" : "corner",
                                &d->uvs);
    }
    if (status == SUNLIT_OK && p.material_indices) {
        d->material_indices = sunlit__alloc_array((size_t)p.triangle_count, sizeof(uint32_t),
                                                  "mesh material indices");
        if (!d->material_indices)
            status = SUNLIT_ERROR_OUT_OF_MEMORY;
        else
            memcpy(d->material_indices, p.material_indices,
                   (size_t)p.triangle_count * sizeof(uint32_t));
    }
    if (status == SUNLIT_OK)
        status = copy_named_attributes(&p, fn, d);
    if (status == SUNLIT_OK)
        set_texspace(&p, d);
    if (status != SUNLIT_OK) {
        free_mesh_data(d);
        return status;
    }
    *out = d;
    return SUNLIT_OK;
}

static scene_mesh *find_mesh(sunlit_scene *scene, int mesh_id, const char *fn,
                             sunlit_status *status)
{
    if (mesh_id < 0 || mesh_id >= scene->mesh_count || !scene->meshes[mesh_id].exists) {
        *status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: no mesh %d in the scene", fn,
                               mesh_id);
        return NULL;
    }
    *status = SUNLIT_OK;
    return &scene->meshes[mesh_id];
}

sunlit_status sunlit_scene_add_mesh(sunlit_scene *scene, const sunlit_mesh_params *params,
                                    int *mesh_id)
{
    const char *fn = "sunlit_scene_add_mesh";
    if (!scene || !mesh_id)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                                          !scene ? "scene" : "mesh_id"));
    if (scene->mesh_count == INT32_MAX)
        return record(scene, sunlit__fail(SUNLIT_ERROR_UNSUPPORTED, "%s: too many meshes", fn));
    scene_mesh_data *d = NULL;
    sunlit_status status = copy_mesh(params, fn, &d);
    if (status == SUNLIT_OK)
        status = grow((void **)&scene->meshes, &scene->mesh_capacity, scene->mesh_count + 1,
                      sizeof *scene->meshes, fn);
    if (status != SUNLIT_OK) {
        free_mesh_data(d);
        return record(scene, status);
    }
    int id = scene->mesh_count++;
    memset(&scene->meshes[id], 0, sizeof scene->meshes[id]);
    scene->meshes[id].exists = 1;
    scene->meshes[id].staged = d;
    scene->committed = 0;
    *mesh_id = id;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_replace_mesh(sunlit_scene *scene, int mesh_id,
                                        const sunlit_mesh_params *params)
{
    const char *fn = "sunlit_scene_replace_mesh";
    if (!scene)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: scene is NULL", fn);
    sunlit_status status;
    scene_mesh *mesh = find_mesh(scene, mesh_id, fn, &status);
    if (!mesh)
        return record(scene, status);
    scene_mesh_data *d = NULL;
    status = copy_mesh(params, fn, &d);
    if (status != SUNLIT_OK)
        return record(scene, status);
    free_mesh_data(mesh->staged);
    mesh->staged = d;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_remove_mesh(sunlit_scene *scene, int mesh_id)
{
    const char *fn = "sunlit_scene_remove_mesh";
    if (!scene)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: scene is NULL", fn);
    sunlit_status status;
    scene_mesh *mesh = find_mesh(scene, mesh_id, fn, &status);
    if (!mesh)
        return record(scene, status);
    mesh->exists = 0;
    free_mesh_data(mesh->staged); /* never live: nothing refers to it */
    mesh->staged = NULL;
    for (int i = 0; i < scene->instance_count; ++i)
        if (scene->instances[i].mesh_id == mesh_id)
            scene->instances[i].exists = 0;
    scene->committed = 0;
    return SUNLIT_OK;
}

/* ---- instances ------------------------------------------------------------------------ */

static sunlit_status check_transform(const double m[16], const char *fn, const char *name)
{
    if (!m)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn, name);
    for (int k = 0; k < 16; ++k)
        if (!isfinite(m[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: %s[%d] = %g is not finite", fn, name, k, m[k]);
    if (fabs(m[12]) > 1e-9 || fabs(m[13]) > 1e-9 || fabs(m[14]) > 1e-9 ||
        fabs(m[15] - 1.0) > 1e-9)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %s's last row is (%g, %g, %g, %g), expected (0, 0, 0, 1): an "
                            "affine matrix, row-major",
                            fn, name, m[12], m[13], m[14], m[15]);
    double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                 m[2] * (m[4] * m[9] - m[5] * m[8]);
    if (!(fabs(det) > 1e-12))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: %s is singular (det of its 3x3 part %g, expected |det| > 1e-12)",
                            fn, name, det);
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_add_instance(sunlit_scene *scene, int mesh_id,
                                        const double object_to_world[16], int *instance_id)
{
    const char *fn = "sunlit_scene_add_instance";
    if (!scene || !instance_id)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                                          !scene ? "scene" : "instance_id"));
    sunlit_status status;
    if (!find_mesh(scene, mesh_id, fn, &status))
        return record(scene, status);
    if ((status = check_transform(object_to_world, fn, "object_to_world")) != SUNLIT_OK)
        return record(scene, status);
    if (scene->instance_count == INT32_MAX)
        return record(scene,
                      sunlit__fail(SUNLIT_ERROR_UNSUPPORTED, "%s: too many instances", fn));
    status = grow((void **)&scene->instances, &scene->instance_capacity,
                  scene->instance_count + 1, sizeof *scene->instances, fn);
    if (status != SUNLIT_OK)
        return record(scene, status);
    int id = scene->instance_count++;
    scene_instance *in = &scene->instances[id];
    memset(in, 0, sizeof *in);
    in->exists = 1;
    in->staged_light_group = in->light_group = -1;
    in->mesh_id = mesh_id;
    in->dirty = 1;
    memcpy(in->staged_to_world, object_to_world, 12 * sizeof(double));
    scene->committed = 0;
    *instance_id = id;
    return SUNLIT_OK;
}

static scene_instance *find_instance(sunlit_scene *scene, int id, const char *fn,
                                     sunlit_status *status)
{
    if (id < 0 || id >= scene->instance_count || !scene->instances[id].exists) {
        *status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                               "%s: no instance %d in the scene", fn, id);
        return NULL;
    }
    *status = SUNLIT_OK;
    return &scene->instances[id];
}

/* Whether a setter named `fn` may change lamp `lamp_id`: a clear error
 * (recorded against the scene, when there is one) for a NULL scene or a
 * lamp that does not exist. */
static sunlit_status lamp_to_set(sunlit_scene *scene, int lamp_id, const char *fn)
{
    if (!scene)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: scene is NULL", fn);
    if (lamp_id < 0 || lamp_id >= scene->lamp_count || !scene->lamp_exists[lamp_id])
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                          "%s: no lamp %d in the scene", fn, lamp_id));
    return SUNLIT_OK;
}

/* The instance a setter named `fn` changes: NULL with *status set (and
 * recorded against the scene, when there is one) for a NULL scene or an
 * instance that does not exist. */
static scene_instance *instance_to_set(sunlit_scene *scene, int id, const char *fn,
                                       sunlit_status *status)
{
    if (!scene) {
        *status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: scene is NULL", fn);
        return NULL;
    }
    scene_instance *in = find_instance(scene, id, fn, status);
    if (!in)
        *status = record(scene, *status);
    return in;
}

sunlit_status sunlit_scene_set_instance_transform(sunlit_scene *scene, int instance_id,
                                                  const double object_to_world[16])
{
    const char *fn = "sunlit_scene_set_instance_transform";
    sunlit_status status;
    scene_instance *in = instance_to_set(scene, instance_id, fn, &status);
    if (!in)
        return status;
    if ((status = check_transform(object_to_world, fn, "object_to_world")) != SUNLIT_OK)
        return record(scene, status);
    memcpy(in->staged_to_world, object_to_world, 12 * sizeof(double));
    in->dirty = 1;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_instance_shadow_terminator(sunlit_scene *scene, int instance_id,
                                                          double geometry_offset,
                                                          double shading_offset)
{
    const char *fn = "sunlit_scene_set_instance_shadow_terminator";
    sunlit_status status;
    scene_instance *in = instance_to_set(scene, instance_id, fn, &status);
    if (!in)
        return status;
    if (!(geometry_offset >= 0.0 && geometry_offset <= SUNLIT_TERMINATOR_OFFSET_MAX) ||
        !(shading_offset >= 0.0 && shading_offset <= SUNLIT_TERMINATOR_OFFSET_MAX))
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                          "%s: instance %d's geometry_offset %g or "
                                          "shading_offset %g is outside 0 .. %g",
                                          fn, instance_id, geometry_offset, shading_offset,
                                          SUNLIT_TERMINATOR_OFFSET_MAX));
    in->staged_terminator[0] = geometry_offset;
    in->staged_terminator[1] = shading_offset;
    scene->committed = 0;
    return SUNLIT_OK;
}

/* The 0-or-1 settings of an instance, staged for the next commit. */
typedef enum instance_switch {
    SWITCH_HOLDOUT,
    SWITCH_CAMERA_VISIBLE,
    SWITCH_SHADOW_VISIBLE,
    SWITCH_SHADOW_CATCHER
} instance_switch;

/* Stages `value` (the setting `name`, as the caller gave it) for `which`. */
static sunlit_status stage_instance_switch(sunlit_scene *scene, int instance_id, const char *fn,
                                           instance_switch which, const char *name, int value)
{
    sunlit_status status;
    scene_instance *in = instance_to_set(scene, instance_id, fn, &status);
    if (!in)
        return status;
    if (value != 0 && value != 1)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                          "%s: instance %d's %s %d must be 0 or 1", fn,
                                          instance_id, name, value));
    switch (which) {
    case SWITCH_HOLDOUT: in->staged_holdout = value; break;
    case SWITCH_CAMERA_VISIBLE: in->staged_camera_invisible = !value; break;
    case SWITCH_SHADOW_VISIBLE: in->staged_shadow_invisible = !value; break;
    case SWITCH_SHADOW_CATCHER: in->staged_shadow_catcher = value; break;
    }
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_instance_holdout(sunlit_scene *scene, int instance_id,
                                                int holdout)
{
    return stage_instance_switch(scene, instance_id, "sunlit_scene_set_instance_holdout",
                                 SWITCH_HOLDOUT, "holdout", holdout);
}

sunlit_status sunlit_scene_set_instance_camera_visible(sunlit_scene *scene, int instance_id,
                                                       int visible)
{
    return stage_instance_switch(scene, instance_id, "sunlit_scene_set_instance_camera_visible",
                                 SWITCH_CAMERA_VISIBLE, "visible", visible);
}

/* The checks of a bounce-visibility switch's ray kind and value, for
 * `what` (an instance or a lamp) number `id`. */
static sunlit_status check_bounce_switch(sunlit_scene *scene, const char *fn, const char *what,
                                         int id, sunlit_bounce_ray ray, int visible)
{
    if ((int)ray < SUNLIT_BOUNCE_DIFFUSE || (int)ray > SUNLIT_BOUNCE_TRANSMISSION)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                          "%s: ray %d is not a sunlit_bounce_ray (0 diffuse, 1 "
                                          "glossy, 2 transmission)",
                                          fn, (int)ray));
    if (visible != 0 && visible != 1)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                          "%s: %s %d's visible %d must be 0 or 1", fn, what, id,
                                          visible));
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_instance_bounce_visible(sunlit_scene *scene, int instance_id,
                                                       sunlit_bounce_ray ray, int visible)
{
    static const char fn[] = "sunlit_scene_set_instance_bounce_visible";
    sunlit_status status;
    scene_instance *in = instance_to_set(scene, instance_id, fn, &status);
    if (!in)
        return status;
    status = check_bounce_switch(scene, fn, "instance", instance_id, ray, visible);
    if (status != SUNLIT_OK)
        return status;
    unsigned char bit = (unsigned char)(1u << (unsigned)ray);
    in->staged_bounce_invisible = visible ? (unsigned char)(in->staged_bounce_invisible & ~bit)
                                          : (unsigned char)(in->staged_bounce_invisible | bit);
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_lamp_bounce_visible(sunlit_scene *scene, int lamp_id,
                                                   sunlit_bounce_ray ray, int visible)
{
    static const char fn[] = "sunlit_scene_set_lamp_bounce_visible";
    sunlit_status status = lamp_to_set(scene, lamp_id, fn);
    if (status != SUNLIT_OK)
        return status;
    status = check_bounce_switch(scene, fn, "lamp", lamp_id, ray, visible);
    if (status != SUNLIT_OK)
        return status;
    unsigned bit = 1u << (unsigned)ray;
    unsigned *invisible = &scene->lamp_bounce_invisible[lamp_id];
    *invisible = visible ? *invisible & ~bit : *invisible | bit;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_instance_shadow_visible(sunlit_scene *scene, int instance_id,
                                                       int visible)
{
    return stage_instance_switch(scene, instance_id, "sunlit_scene_set_instance_shadow_visible",
                                 SWITCH_SHADOW_VISIBLE, "visible", visible);
}

sunlit_status sunlit_scene_set_instance_shadow_catcher(sunlit_scene *scene, int instance_id,
                                                       int shadow_catcher)
{
    return stage_instance_switch(scene, instance_id, "sunlit_scene_set_instance_shadow_catcher",
                                 SWITCH_SHADOW_CATCHER, "shadow_catcher", shadow_catcher);
}

/* The live shadow terminator settings from the staged ones: the shading
 * offset s as Cycles' frequency multiplier 1 / (1 - s / 2) (object.cpp),
 * which is 1 (none) at s = 0 and 2 at s = 1; past s = 2 it is negative or
 * infinite, which Cycles' "> 1" test and sunlit__shading_offset_factor
 * both take as no shift. */
static void prepare_terminator(scene_instance *in)
{
    in->geometry_offset = (float)in->staged_terminator[0];
    double s = in->staged_terminator[1];
    double m = s < 2.0 ? 1.0 / (1.0 - 0.5 * s) : 1.0;
    in->shading_offset_multiplier = (float)m;
}

sunlit_status sunlit_scene_remove_instance(sunlit_scene *scene, int instance_id)
{
    const char *fn = "sunlit_scene_remove_instance";
    sunlit_status status;
    scene_instance *in = instance_to_set(scene, instance_id, fn, &status);
    if (!in)
        return status;
    in->exists = 0;
    scene->committed = 0;
    return SUNLIT_OK;
}

/* ---- materials, environment ----------------------------------------------------------- */

sunlit_status sunlit_scene_add_material(sunlit_scene *scene, sunlit_material *material,
                                        int *index)
{
    const char *fn = "sunlit_scene_add_material";
    if (!scene || !material || !index)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                                          !scene ? "scene" : !material ? "material" : "index"));
    sunlit_status status = grow((void **)&scene->materials, &scene->material_capacity,
                                scene->material_count + 1, sizeof *scene->materials, fn);
    if (status != SUNLIT_OK)
        return record(scene, status);
    sunlit_material_retain(material);
    scene->materials[scene->material_count] = material;
    *index = scene->material_count++;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_material(sunlit_scene *scene, int index,
                                        sunlit_material *material)
{
    const char *fn = "sunlit_scene_set_material";
    if (!scene || !material)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                                          !scene ? "scene" : "material"));
    if (index < 0 || index >= scene->material_count)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                          "%s: material index %d out of range [0, %d)", fn,
                                          index, scene->material_count));
    sunlit_material_retain(material);
    sunlit_material_release(scene->materials[index]);
    scene->materials[index] = material;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_environment(sunlit_scene *scene, sunlit_environment *environment)
{
    if (!scene)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_scene_set_environment: scene is NULL");
    sunlit_environment_retain(environment);
    sunlit_environment_release(scene->environment);
    scene->environment = environment;
    scene->committed = 0;
    return SUNLIT_OK;
}

/* ---- lamps ------------------------------------------------------------------------------ */

sunlit_status sunlit_scene_add_lamp(sunlit_scene *scene, const sunlit_lamp_params *params,
                                    int *lamp_id)
{
    const char *fn = "sunlit_scene_add_lamp";
    if (!scene || !params || !lamp_id)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                                          !scene ? "scene" : !params ? "params" : "lamp_id"));
    sunlit_lamp_params p;
    sunlit_lamp_params_init(&p);
    sunlit_status status = SUNLIT__STRUCT_IN(sunlit_lamp_params, &p, params, fn);
    if (status == SUNLIT_OK)
        status = sunlit__lamp_check(&p, fn);
    int capacity = scene->lamp_capacity;
    if (status == SUNLIT_OK)
        status = grow((void **)&scene->lamps, &scene->lamp_capacity, scene->lamp_count + 1,
                      sizeof *scene->lamps, fn);
    if (status == SUNLIT_OK && scene->lamp_capacity != capacity) {
        int *exists = realloc(scene->lamp_exists, (size_t)scene->lamp_capacity * sizeof(int));
        if (exists)
            scene->lamp_exists = exists;
        int *groups = realloc(scene->lamp_groups, (size_t)scene->lamp_capacity * sizeof(int));
        if (groups)
            scene->lamp_groups = groups;
        unsigned *invisible = realloc(scene->lamp_bounce_invisible,
                                      (size_t)scene->lamp_capacity * sizeof(unsigned));
        if (invisible)
            scene->lamp_bounce_invisible = invisible;
        if (!exists || !groups || !invisible)
            status = sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory", fn);
    }
    if (status != SUNLIT_OK)
        return record(scene, status);
    int id = scene->lamp_count++;
    scene->lamps[id] = p;
    scene->lamp_exists[id] = 1;
    scene->lamp_groups[id] = -1;
    scene->lamp_bounce_invisible[id] = 0;
    scene->committed = 0;
    *lamp_id = id;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_lamp(sunlit_scene *scene, int lamp_id,
                                    const sunlit_lamp_params *params)
{
    const char *fn = "sunlit_scene_set_lamp";
    if (!scene || !params)
        return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                                          !scene ? "scene" : "params"));
    sunlit_status status = lamp_to_set(scene, lamp_id, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit_lamp_params p;
    sunlit_lamp_params_init(&p);
    status = SUNLIT__STRUCT_IN(sunlit_lamp_params, &p, params, fn);
    if (status == SUNLIT_OK)
        status = sunlit__lamp_check(&p, fn);
    if (status != SUNLIT_OK)
        return record(scene, status);
    scene->lamps[lamp_id] = p;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_remove_lamp(sunlit_scene *scene, int lamp_id)
{
    const char *fn = "sunlit_scene_remove_lamp";
    sunlit_status status = lamp_to_set(scene, lamp_id, fn);
    if (status != SUNLIT_OK)
        return status;
    scene->lamp_exists[lamp_id] = 0;
    scene->committed = 0;
    return SUNLIT_OK;
}

/* ---- light groups ------------------------------------------------------------------------ */

/* A light group as given: -1 (none) or 0 .. SUNLIT_MAX_LIGHT_GROUPS - 1. */
static sunlit_status check_group(const sunlit_scene *scene, const char *fn, const char *what,
                                 int group)
{
    if (group >= -1 && group < SUNLIT_MAX_LIGHT_GROUPS)
        return SUNLIT_OK;
    return record(scene, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                      "%s: %s light group %d is outside -1 (none) .. %d", fn,
                                      what, group, SUNLIT_MAX_LIGHT_GROUPS - 1));
}

sunlit_status sunlit_scene_set_lamp_light_group(sunlit_scene *scene, int lamp_id, int group)
{
    const char *fn = "sunlit_scene_set_lamp_light_group";
    sunlit_status status = lamp_to_set(scene, lamp_id, fn);
    if (status != SUNLIT_OK)
        return status;
    status = check_group(scene, fn, "the lamp's", group);
    if (status != SUNLIT_OK)
        return status;
    scene->lamp_groups[lamp_id] = group;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_instance_light_group(sunlit_scene *scene, int instance_id,
                                                    int group)
{
    const char *fn = "sunlit_scene_set_instance_light_group";
    sunlit_status status;
    scene_instance *in = instance_to_set(scene, instance_id, fn, &status);
    if (!in)
        return status;
    status = check_group(scene, fn, "the instance's", group);
    if (status != SUNLIT_OK)
        return status;
    in->staged_light_group = (signed char)group;
    scene->committed = 0;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_set_environment_light_groups(sunlit_scene *scene, int map_group,
                                                        int sun_group)
{
    const char *fn = "sunlit_scene_set_environment_light_groups";
    if (!scene)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: scene is NULL", fn);
    sunlit_status status = check_group(scene, fn, "the map's", map_group);
    if (status == SUNLIT_OK)
        status = check_group(scene, fn, "the sun's", sun_group);
    if (status != SUNLIT_OK)
        return status;
    scene->staged_map_group = map_group;
    scene->staged_sun_group = sun_group;
    scene->committed = 0;
    return SUNLIT_OK;
}

/* ---- commit ------------------------------------------------------------------------------ */

/* Every instance to be built must keep its mesh within SCENE_MAX_COORDINATE
 * in the world: a bound on |R x + t| from the mesh's largest coordinate c,
 * |t_i| + c (|r_i0| + |r_i1| + |r_i2|) per row i. */
static sunlit_status check_extents(const sunlit_scene *scene)
{
    for (int i = 0; i < scene->instance_count; ++i) {
        const scene_instance *in = &scene->instances[i];
        if (!in->exists)
            continue;
        const scene_mesh *mesh = &scene->meshes[in->mesh_id];
        const scene_mesh_data *d = mesh->staged ? mesh->staged : mesh->live;
        if (!d)
            continue;
        const double *m = in->staged_to_world;
        for (int r = 0; r < 3; ++r) {
            double reach = fabs(m[4 * r + 3]) + d->largest_coordinate * (fabs(m[4 * r]) +
                                                                         fabs(m[4 * r + 1]) +
                                                                         fabs(m[4 * r + 2]));
            if (!(reach <= SCENE_MAX_COORDINATE))
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "sunlit_scene_commit: instance %d of mesh %d reaches %g "
                                    "scene units (object_to_world row %d on a mesh of "
                                    "coordinates up to %g); the most is %g",
                                    i, in->mesh_id, reach, r, d->largest_coordinate,
                                    SCENE_MAX_COORDINATE);
        }
    }
    return SUNLIT_OK;
}

/* Every triangle's material index against the staged list. */
static sunlit_status check_materials(const sunlit_scene *scene)
{
    for (int m = 0; m < scene->mesh_count; ++m) {
        const scene_mesh *mesh = &scene->meshes[m];
        if (!mesh->exists)
            continue;
        const scene_mesh_data *d = mesh->staged ? mesh->staged : mesh->live;
        if (!d->material_indices) {
            if (d->material >= (uint32_t)scene->material_count)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "sunlit_scene_commit: mesh %d: material %u is out of range "
                                    "(the scene has %d materials)",
                                    m, d->material, scene->material_count);
            continue;
        }
        for (int64_t t = 0; t < d->triangle_count; ++t)
            if (d->material_indices[t] >= (uint32_t)scene->material_count)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "sunlit_scene_commit: mesh %d, triangle %lld: material index "
                                    "%u is out of range (the scene has %d materials)",
                                    m, (long long)t, d->material_indices[t],
                                    scene->material_count);
    }
    return SUNLIT_OK;
}

/* 1 when some triangle of `d` has a non-zero area (its edge vectors'
 * cross product, in double, is not 0). */
static int has_area(const scene_mesh_data *d)
{
    for (int64_t t = 0; t < d->triangle_count; ++t) {
        const float *a = d->positions + 3 * (size_t)d->indices[3 * t];
        const float *b = d->positions + 3 * (size_t)d->indices[3 * t + 1];
        const float *c = d->positions + 3 * (size_t)d->indices[3 * t + 2];
        double u[3], v[3];
        for (int k = 0; k < 3; ++k) {
            u[k] = (double)b[k] - a[k];
            v[k] = (double)c[k] - a[k];
        }
        if (u[1] * v[2] - u[2] * v[1] != 0.0 || u[2] * v[0] - u[0] * v[2] != 0.0 ||
            u[0] * v[1] - u[1] * v[0] != 0.0)
            return 1;
    }
    return 0;
}

/* A mesh's BVH over the shared buffers of `d`. A mesh whose triangles all
 * have zero area can never be hit (sunlit.h), and its bounds may be a
 * single point; two instances of such a point at one place make Embree's
 * top-level builder fail an assertion (Debian's Embree 3.13 keeps its
 * asserts: HeuristicArrayOpenMergeSAH, "diag[dim] > 0", an abort). So its
 * Embree scene holds no geometry: empty bounds, which the top level skips. */
static sunlit_status build_mesh(sunlit_scene *scene, const scene_mesh_data *d, RTCScene *out)
{
    if (!has_area(d)) {
        RTCScene empty = rtcNewScene(scene->rtc_device);
        if (!empty)
            return embree_check(scene, "rtcNewScene");
        rtcCommitScene(empty);
        sunlit_status status = embree_check(scene, "building an empty mesh BVH");
        if (status != SUNLIT_OK) {
            rtcReleaseScene(empty);
            return status;
        }
        *out = empty;
        return SUNLIT_OK;
    }
    RTCGeometry g = rtcNewGeometry(scene->rtc_device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!g)
        return embree_check(scene, "rtcNewGeometry");
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, d->positions, 0,
                               3 * sizeof(float), (size_t)d->vertex_count);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, d->indices, 0,
                               3 * sizeof(uint32_t), (size_t)d->triangle_count);
    rtcCommitGeometry(g);
    RTCScene s = rtcNewScene(scene->rtc_device);
    if (!s) {
        rtcReleaseGeometry(g);
        return embree_check(scene, "rtcNewScene");
    }
    /* The context filter: shadow rays through cut-outs pass their own
     * (intersect.c, sunlit__scene_visibility); other rays none. */
    rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_MEDIUM);
    rtcAttachGeometryByID(s, g, 0);
    rtcReleaseGeometry(g);
    rtcCommitScene(s);
    sunlit_status status = embree_check(scene, "building a mesh BVH");
    if (status != SUNLIT_OK) {
        rtcReleaseScene(s);
        return status;
    }
    *out = s;
    return SUNLIT_OK;
}

/* The float matrices of an instance from its staged transform. */
static void prepare_instance(scene_instance *in)
{
    const double *m = in->staged_to_world;
    for (int k = 0; k < 12; ++k)
        in->to_world[k] = (float)m[k];
    /* inverse transpose = cofactor matrix / det */
    double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9],
           i = m[10];
    double cof[9] = {e * i - f * h, -(d * i - f * g), d * h - e * g,
                     -(b * i - c * h), a * i - c * g, -(a * h - b * g),
                     b * f - c * e, -(a * f - c * d), a * e - b * d};
    double det = a * cof[0] + b * cof[1] + c * cof[2];
    for (int k = 0; k < 9; ++k)
        in->normal_matrix[k] = (float)(cof[k] / det);
}

/* The catcher view (scene_internal.h), rebuilt at every commit from the
 * live catchers: a handful of instance boxes, which costs nothing beside
 * the top level's own build. */
static sunlit_status build_catcher_view(sunlit_scene *scene)
{
    if (scene->catchers) {
        rtcReleaseScene(scene->catchers);
        scene->catchers = NULL;
    }
    int count = 0;
    for (int i = 0; i < scene->instance_count; ++i)
        count += scene->instances[i].live && scene->instances[i].shadow_catcher;
    if (count == 0)
        return SUNLIT_OK;
    RTCScene view = rtcNewScene(scene->rtc_device);
    if (!view)
        return embree_check(scene, "rtcNewScene (the catcher view)");
    rtcSetSceneFlags(view, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    for (int i = 0; i < scene->instance_count; ++i) {
        const scene_instance *in = &scene->instances[i];
        if (!in->live || !in->shadow_catcher)
            continue;
        RTCGeometry g = rtcNewGeometry(scene->rtc_device, RTC_GEOMETRY_TYPE_INSTANCE);
        if (!g) {
            rtcReleaseScene(view);
            return embree_check(scene, "rtcNewGeometry (a catcher's instance)");
        }
        rtcSetGeometryInstancedScene(g, scene->meshes[in->mesh_id].rtc);
        rtcSetGeometryTimeStepCount(g, 1);
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, in->to_world);
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(view, g, (unsigned)i);
        rtcReleaseGeometry(g); /* the view holds it */
    }
    rtcCommitScene(view);
    sunlit_status status = embree_check(scene, "building the catcher view");
    if (status != SUNLIT_OK) {
        rtcReleaseScene(view);
        return status;
    }
    scene->catchers = view;
    return SUNLIT_OK;
}

sunlit_status sunlit_scene_commit(sunlit_scene *scene)
{
    const char *fn = "sunlit_scene_commit";
    if (!scene)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: scene is NULL", fn);
    int running = atomic_load(&scene->running_renders);
    if (running > 0)
        return record(scene, sunlit__fail(SUNLIT_ERROR_BUSY,
                                          "%s: %d render%s of this scene %s running: cancel or "
                                          "wait for %s first (the staged changes are kept)",
                                          fn, running, running == 1 ? "" : "s",
                                          running == 1 ? "is" : "are",
                                          running == 1 ? "it" : "them"));
    sunlit_status status = check_materials(scene);
    if (status == SUNLIT_OK)
        status = check_extents(scene);
    if (status != SUNLIT_OK)
        return record(scene, status);
    pthread_mutex_lock(&scene->device->build_lock);
    int64_t bytes_before = sunlit__device_embree_bytes(scene->device);

    /* Old BVHs and arrays live until the top level no longer uses them. */
    int old_count = 0;
    RTCScene *old_rtc = sunlit__calloc_array((size_t)scene->mesh_count + 1, sizeof *old_rtc, fn);
    scene_mesh_data **old_data =
        sunlit__calloc_array((size_t)scene->mesh_count + 1, sizeof *old_data, fn);
    int *rebuilt = sunlit__calloc_array((size_t)scene->mesh_count + 1, sizeof *rebuilt, fn);
    if (!old_rtc || !old_data || !rebuilt)
        status = SUNLIT_ERROR_OUT_OF_MEMORY;

    for (int m = 0; m < scene->mesh_count && status == SUNLIT_OK; ++m) {
        scene_mesh *mesh = &scene->meshes[m];
        if (!mesh->exists && mesh->live) {
            old_rtc[old_count] = mesh->rtc;
            old_data[old_count++] = mesh->live;
            mesh->rtc = NULL;
            mesh->live = NULL;
            free(mesh->emissive_rank);
            mesh->emissive_rank = NULL;
            mesh->emissive_count = 0;
        } else if (mesh->exists && mesh->staged) {
            RTCScene s = NULL;
            status = build_mesh(scene, mesh->staged, &s);
            if (status != SUNLIT_OK)
                break;
            if (mesh->live) {
                old_rtc[old_count] = mesh->rtc;
                old_data[old_count++] = mesh->live;
            }
            mesh->rtc = s;
            mesh->live = mesh->staged;
            mesh->staged = NULL;
            rebuilt[m] = 1;
        }
    }

    for (int i = 0; i < scene->instance_count && status == SUNLIT_OK; ++i) {
        scene_instance *in = &scene->instances[i];
        if (!in->exists) {
            if (in->live) {
                rtcDetachGeometry(scene->top, (unsigned)i);
                rtcReleaseGeometry(in->geometry);
                in->geometry = NULL;
                in->live = 0;
            }
            continue;
        }
        prepare_terminator(in); /* no rebuild: only hits read it */
        in->holdout = in->staged_holdout;
        in->camera_invisible = in->staged_camera_invisible;
        in->shadow_catcher = in->staged_shadow_catcher;
        in->shadow_invisible = in->staged_shadow_invisible;
        in->bounce_invisible = in->staged_bounce_invisible;
        in->light_group = in->staged_light_group;
        if (in->live && !in->dirty && !rebuilt[in->mesh_id])
            continue;
        if (!in->geometry) {
            in->geometry = rtcNewGeometry(scene->rtc_device, RTC_GEOMETRY_TYPE_INSTANCE);
            if (!in->geometry) {
                status = embree_check(scene, "rtcNewGeometry (instance)");
                break;
            }
        }
        prepare_instance(in);
        rtcSetGeometryInstancedScene(in->geometry, scene->meshes[in->mesh_id].rtc);
        rtcSetGeometryTimeStepCount(in->geometry, 1);
        rtcSetGeometryTransform(in->geometry, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, in->to_world);
        rtcCommitGeometry(in->geometry);
        if (!in->live) {
            rtcAttachGeometryByID(scene->top, in->geometry, (unsigned)i);
            in->live = 1;
        }
        in->dirty = 0;
        status = embree_check(scene, "setting up an instance");
    }
    if (status == SUNLIT_OK) {
        rtcCommitScene(scene->top);
        status = embree_check(scene, "building the top level");
    }
    if (status == SUNLIT_OK)
        status = build_catcher_view(scene);
    scene->has_camera_invisible = scene->has_shadow_invisible = scene->bounce_invisible = 0;
    for (int i = 0; i < scene->instance_count; ++i) {
        const scene_instance *in = &scene->instances[i];
        scene->has_camera_invisible |= in->live && in->camera_invisible;
        scene->has_shadow_invisible |= in->live && in->shadow_invisible;
        scene->bounce_invisible |= in->live ? in->bounce_invisible : 0;
    }
    for (int k = 0; k < old_count; ++k) {
        if (old_rtc[k])
            rtcReleaseScene(old_rtc[k]);
        free_mesh_data(old_data[k]);
    }
    free(old_rtc);
    free(old_data);
    free(rebuilt);

    if (status == SUNLIT_OK) {
        /* Materials and environment: the live lists take their own
         * references, then drop the previous ones. */
        sunlit_material **live = NULL;
        if (scene->material_count > 0) {
            live = sunlit__alloc_array((size_t)scene->material_count, sizeof *live, fn);
            if (!live)
                status = SUNLIT_ERROR_OUT_OF_MEMORY;
        }
        if (status == SUNLIT_OK) {
            for (int k = 0; k < scene->material_count; ++k) {
                live[k] = scene->materials[k];
                sunlit_material_retain(live[k]);
            }
            for (int k = 0; k < scene->live_material_count; ++k)
                sunlit_material_release(scene->live_materials[k]);
            free(scene->live_materials);
            scene->live_materials = live;
            scene->live_material_count = scene->material_count;
            scene->has_cutouts = 0;
            for (int k = 0; k < scene->live_material_count; ++k)
                if (sunlit__material_node(live[k])->alpha_input >= 0 ||
                    sunlit__bsdf_has_straight(sunlit__material_node(live[k])))
                    scene->has_cutouts = 1;
            sunlit_environment_retain(scene->environment);
            sunlit_environment_release(scene->live_environment);
            scene->live_environment = scene->environment;
        }
    }
    if (status == SUNLIT_OK) {
        scene->map_group = scene->staged_map_group;
        scene->sun_group = scene->staged_sun_group;
        status = sunlit__scene_build_lights(scene);
    }
    if (status == SUNLIT_OK) {
        struct RTCBounds b;
        rtcGetSceneBounds(scene->top, &b);
        int any = 0;
        for (int i = 0; i < scene->instance_count; ++i)
            any |= scene->instances[i].live;
        scene->bounds_min[0] = any ? b.lower_x : 0.0;
        scene->bounds_min[1] = any ? b.lower_y : 0.0;
        scene->bounds_min[2] = any ? b.lower_z : 0.0;
        scene->bounds_max[0] = any ? b.upper_x : 0.0;
        scene->bounds_max[1] = any ? b.upper_y : 0.0;
        scene->bounds_max[2] = any ? b.upper_z : 0.0;
        scene->committed = 1;
        scene->ever_committed = 1;
    }
    scene->embree_bytes += sunlit__device_embree_bytes(scene->device) - bytes_before;
    pthread_mutex_unlock(&scene->device->build_lock);
    return record(scene, status);
}

/* ---- info ---------------------------------------------------------------------------------- */

void sunlit_scene_info_init(sunlit_scene_info *info)
{
    if (!info)
        return;
    memset(info, 0, sizeof *info);
    info->size = sizeof *info;
}

sunlit_status sunlit_scene_get_info(const sunlit_scene *scene, sunlit_scene_info *info)
{
    const char *fn = "sunlit_scene_get_info";
    if (!scene || !info)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !scene ? "scene" : "info");
    sunlit_status status = SUNLIT__STRUCT_CHECK(sunlit_scene_info, info, fn);
    if (status != SUNLIT_OK)
        return status;
    sunlit_scene_info local;
    sunlit_scene_info_init(&local);
    for (int m = 0; m < scene->mesh_count; ++m) {
        const scene_mesh *mesh = &scene->meshes[m];
        const scene_mesh_data *d = mesh->live;
        if (!d)
            continue;
        ++local.mesh_count;
        local.triangle_count += d->triangle_count;
        local.mesh_bytes += sizeof *mesh + sizeof *d +
                            ((size_t)d->vertex_count * 3 + 1) * sizeof(float) +
                            (size_t)d->triangle_count * 3 * sizeof(uint32_t);
        if (d->material_indices)
            local.mesh_bytes += (size_t)d->triangle_count * sizeof(uint32_t);
        size_t normals = d->normal_mode == SUNLIT_ATTRIBUTE_PER_VERTEX
                             ? (size_t)d->vertex_count * 3
                             : (d->normal_mode == SUNLIT_ATTRIBUTE_PER_CORNER
                                    ? (size_t)d->triangle_count * 9
                                    : 0);
        if (d->normal_mode == SUNLIT_ATTRIBUTE_PER_VERTEX)
            local.mesh_bytes += normals * sizeof(float);
        else
            local.corner_attribute_bytes += normals * sizeof(float);
        size_t uvs = d->uv_mode == SUNLIT_ATTRIBUTE_PER_VERTEX
                         ? (size_t)d->vertex_count * 2
                         : (d->uv_mode == SUNLIT_ATTRIBUTE_PER_CORNER
                                ? (size_t)d->triangle_count * 6
                                : 0);
        local.corner_attribute_bytes += uvs * sizeof(float);
    }
    for (int i = 0; i < scene->instance_count; ++i) {
        const scene_instance *in = &scene->instances[i];
        if (!in->live)
            continue;
        ++local.instance_count;
        local.instanced_triangle_count += scene->meshes[in->mesh_id].live->triangle_count;
    }
    /* Every id handed out keeps its record, removed ones too (ids are not
     * reused); the array's spare capacity (under 2x) is not counted. */
    local.instance_bytes = (size_t)scene->instance_count * sizeof(scene_instance);
    local.material_count = scene->live_material_count;
    local.lamp_count = 0;
    for (int k = 0; k < scene->lamp_count; ++k)
        local.lamp_count += scene->lamp_exists[k];
    local.emissive_triangle_count = scene->emissive_count;
    local.light_bytes = (size_t)scene->live_lamp_count * sizeof(scene_lamp) +
                        (size_t)scene->parallel_count * sizeof(sunlit__environment_light) +
                        (size_t)scene->emissive_count * sizeof(scene_emissive) +
                        (scene->has_local ? (size_t)scene->local.count * 2 * sizeof(double) : 0) +
                        (size_t)scene->light_tree.node_count * sizeof(sunlit__light_tree_node) +
                        (size_t)scene->light_tree.light_count *
                            (sizeof *scene->light_tree.trail + sizeof *scene->light_tree.depth);
    for (int m = 0; m < scene->mesh_count; ++m)
        if (scene->meshes[m].emissive_rank)
            local.light_bytes += (size_t)scene->meshes[m].live->triangle_count * sizeof(uint32_t);
    local.embree_bytes = scene->embree_bytes > 0 ? (size_t)scene->embree_bytes : 0;
    memcpy(local.bounds_min, scene->bounds_min, sizeof local.bounds_min);
    memcpy(local.bounds_max, scene->bounds_max, sizeof local.bounds_max);
    local.committed = scene->committed && scene->ever_committed;
    return SUNLIT__STRUCT_OUT(sunlit_scene_info, info, &local, fn);
}
