/*
 * bench_scenes.h — the scenes the tracer's benchmarks render, built through
 * the public API only: a ground plane with a sphere, a box and a second
 * sphere, the layout of a product shot under an HDRI (objects that cast
 * and receive sun shadows, open sky above). Header-only, like
 * bench_util.h: each benchmark is one program.
 *
 * Two material sets: "lambert" (every surface Lambertian, albedo 0.5: the
 * throughput goal's scene) and "glossy" (a GGX conductor, a coated car
 * paint table and a Lambertian ground: what car scenes cost).
 */
#ifndef SUNLIT_BENCH_SCENES_H
#define SUNLIT_BENCH_SCENES_H

#include "sunlit.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* pi, as C11 does not promise BENCH_PI. */
#define BENCH_PI 3.14159265358979323846

typedef enum bench_material_set { BENCH_LAMBERT = 0, BENCH_GLOSSY = 1 } bench_material_set;

/* Stop the benchmark with the library's message: a benchmark has nobody to
 * report to but its reader. */
static inline void bench_check(sunlit_status status, const char *what)
{
    if (status != SUNLIT_OK) {
        fprintf(stderr, "%s: %s (%s)\n", what, sunlit_last_error(), sunlit_status_name(status));
        exit(1);
    }
}

/* A mesh under construction: growable vertex, normal and index arrays. */
typedef struct bench_mesh {
    float *positions, *normals;
    uint32_t *indices;
    int64_t vertex_count, triangle_count, vertex_capacity, triangle_capacity;
} bench_mesh;

static inline void bench_mesh_reserve(bench_mesh *m, int64_t vertices, int64_t triangles)
{
    m->positions = (float *)realloc(m->positions, (size_t)vertices * 3 * sizeof(float));
    m->normals = (float *)realloc(m->normals, (size_t)vertices * 3 * sizeof(float));
    m->indices = (uint32_t *)realloc(m->indices, (size_t)triangles * 3 * sizeof(uint32_t));
    if (!m->positions || !m->normals || !m->indices) {
        fprintf(stderr, "bench: out of memory for a mesh of %lld triangles\n",
                (long long)triangles);
        exit(1);
    }
    m->vertex_capacity = vertices;
    m->triangle_capacity = triangles;
}

static inline void bench_mesh_free(bench_mesh *m)
{
    free(m->positions);
    free(m->normals);
    free(m->indices);
    memset(m, 0, sizeof *m);
}

/* A UV sphere of `rings` latitude bands and 2 x rings longitude segments,
 * per-vertex normals (smooth shading): 4 rings^2 triangles. */
static inline void bench_mesh_sphere(bench_mesh *m, int rings, double radius)
{
    const int segments = 2 * rings;
    const int64_t vertices = (int64_t)(rings + 1) * (segments + 1);
    bench_mesh_reserve(m, vertices, (int64_t)2 * rings * segments);
    m->vertex_count = 0;
    m->triangle_count = 0;
    for (int i = 0; i <= rings; ++i) {
        const double polar = BENCH_PI * i / rings;
        for (int j = 0; j <= segments; ++j) {
            const double azimuth = 2.0 * BENCH_PI * j / segments;
            const double n[3] = {sin(polar) * cos(azimuth), sin(polar) * sin(azimuth),
                                 cos(polar)};
            for (int k = 0; k < 3; ++k) {
                m->normals[3 * m->vertex_count + k] = (float)n[k];
                m->positions[3 * m->vertex_count + k] = (float)(radius * n[k]);
            }
            ++m->vertex_count;
        }
    }
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const uint32_t a = (uint32_t)(i * (segments + 1) + j), b = a + 1;
            const uint32_t c = a + (uint32_t)(segments + 1), d = c + 1;
            /* Counter-clockwise seen from outside (normals point out). */
            const uint32_t quad[6] = {a, c, b, b, c, d};
            memcpy(m->indices + 3 * m->triangle_count, quad, sizeof quad);
            m->triangle_count += 2;
        }
}

/* An axis-aligned box of half-extents (hx, hy, hz) about the origin, flat
 * faces (4 vertices per face, face normals), 12 triangles. */
static inline void bench_mesh_box(bench_mesh *m, double hx, double hy, double hz)
{
    bench_mesh_reserve(m, 24, 12);
    m->vertex_count = 0;
    m->triangle_count = 0;
    const double h[3] = {hx, hy, hz};
    for (int axis = 0; axis < 3; ++axis)
        for (int sign = -1; sign <= 1; sign += 2) {
            /* u, v span the face so that u x v = the outward normal. */
            const int u = (axis + (sign > 0 ? 1 : 2)) % 3, v = (axis + (sign > 0 ? 2 : 1)) % 3;
            const uint32_t base = (uint32_t)m->vertex_count;
            for (int corner = 0; corner < 4; ++corner) {
                const double su = (corner == 1 || corner == 2) ? 1.0 : -1.0;
                const double sv = (corner >= 2) ? 1.0 : -1.0;
                float *p = m->positions + 3 * m->vertex_count, *n = m->normals + 3 * m->vertex_count;
                for (int k = 0; k < 3; ++k) {
                    p[k] = 0.0f;
                    n[k] = 0.0f;
                }
                p[axis] = (float)(sign * h[axis]);
                p[u] = (float)(su * h[u]);
                p[v] = (float)(sv * h[v]);
                n[axis] = (float)sign;
                ++m->vertex_count;
            }
            const uint32_t quad[6] = {base, base + 1, base + 2, base, base + 2, base + 3};
            memcpy(m->indices + 3 * m->triangle_count, quad, sizeof quad);
            m->triangle_count += 2;
        }
}

/* A square of side 2 x half in the z = 0 plane facing +z. */
static inline void bench_mesh_ground(bench_mesh *m, double half)
{
    bench_mesh_reserve(m, 4, 2);
    const float p[12] = {(float)-half, (float)-half, 0, (float)half, (float)-half, 0,
                         (float)half,  (float)half,  0, (float)-half, (float)half, 0};
    memcpy(m->positions, p, sizeof p);
    for (int i = 0; i < 4; ++i) {
        m->normals[3 * i] = 0.0f;
        m->normals[3 * i + 1] = 0.0f;
        m->normals[3 * i + 2] = 1.0f;
    }
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    memcpy(m->indices, idx, sizeof idx);
    m->vertex_count = 4;
    m->triangle_count = 2;
}

static inline int bench_add_mesh(sunlit_scene *scene, const bench_mesh *m, uint32_t material)
{
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = m->vertex_count;
    p.positions = m->positions;
    p.triangle_count = m->triangle_count;
    p.indices = m->indices;
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    p.normals = m->normals;
    p.material = material;
    int id = -1;
    bench_check(sunlit_scene_add_mesh(scene, &p, &id), "add mesh");
    return id;
}

static inline void bench_translation(double x, double y, double z, double out[16])
{
    const double t[16] = {1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, z, 0, 0, 0, 1};
    memcpy(out, t, sizeof t);
}

static inline int bench_add_material(sunlit_scene *scene, const sunlit_material_params *p)
{
    sunlit_material *material = NULL;
    bench_check(sunlit_material_create(p, &material), "material");
    int index = -1;
    bench_check(sunlit_scene_add_material(scene, material, &index), "add material");
    sunlit_material_destroy(material); /* the scene retains it */
    return index;
}

/* The benchmarks' lighting: the CIE clear sky with its sun (the library's
 * sky renderer, `sky_width` x sky_width/2), the sun detected and extracted
 * with the default parameters, as one environment. Caller destroys it. */
static inline sunlit_environment *bench_clear_sky_environment(int sky_width)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = sky_width;
    sp.include_sun = 1;
    sunlit_image *sky = NULL;
    bench_check(sunlit_sky_render(&sp, &sky, NULL, NULL), "sky");
    sunlit_detect_params detect;
    sunlit_detect_params_init(&detect);
    sunlit_extraction *extraction = NULL;
    bench_check(sunlit_detect(sky, &detect, &extraction), "detect");
    sunlit_environment *env = NULL;
    bench_check(sunlit_environment_create(sky, extraction, NULL, &env), "environment");
    sunlit_extraction_destroy(extraction);
    sunlit_image_destroy(sky);
    return env;
}

/* The benchmark scene on `device`, lit by `environment` (retained),
 * committed. sphere_rings sets the spheres' tessellation (4 rings^2
 * triangles each). */
static inline sunlit_scene *bench_scene_create(sunlit_device *device,
                                               sunlit_environment *environment,
                                               bench_material_set set, int sphere_rings)
{
    sunlit_scene *scene = NULL;
    bench_check(sunlit_scene_create(device, &scene), "scene");

    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_LAMBERT;
    for (int k = 0; k < 3; ++k)
        mp.color_rgb[k] = 0.5;
    const int lambert = bench_add_material(scene, &mp);
    int shiny = lambert, paint = lambert;
    if (set == BENCH_GLOSSY) {
        sunlit_material_params_init(&mp);
        mp.type = SUNLIT_MATERIAL_CONDUCTOR;
        mp.roughness = 0.15;
        bench_check(sunlit_metal_ior(SUNLIT_METAL_ALUMINIUM, mp.ior_n, mp.ior_k), "metal");
        shiny = bench_add_material(scene, &mp);

        /* Car paint: the built-in model baked at its default nodes. */
        sunlit_brdf_model_params bp;
        sunlit_brdf_model_params_init(&bp);
        bp.model = SUNLIT_BRDF_CAR_PAINT;
        sunlit_brdf *table = NULL;
        bench_check(sunlit_brdf_bake(&bp, 0, 0, 0, &table), "car paint bake");
        sunlit_material_params_init(&mp);
        mp.type = SUNLIT_MATERIAL_TABLE;
        mp.table = table;
        paint = bench_add_material(scene, &mp);
        sunlit_brdf_destroy(table); /* the material retains it */
    }

    bench_mesh m;
    memset(&m, 0, sizeof m);
    double xform[16];
    bench_mesh_ground(&m, 50.0);
    int id = bench_add_mesh(scene, &m, (uint32_t)lambert), instance = -1;
    bench_translation(0, 0, 0, xform);
    bench_check(sunlit_scene_add_instance(scene, id, xform, &instance), "ground");

    bench_mesh_sphere(&m, sphere_rings, 1.0);
    id = bench_add_mesh(scene, &m, (uint32_t)paint);
    bench_translation(0, 0, 1, xform);
    bench_check(sunlit_scene_add_instance(scene, id, xform, &instance), "sphere");
    id = bench_add_mesh(scene, &m, (uint32_t)shiny);
    bench_translation(-2.4, 0.6, 1, xform);
    bench_check(sunlit_scene_add_instance(scene, id, xform, &instance), "second sphere");

    bench_mesh_box(&m, 0.7, 0.7, 0.7);
    id = bench_add_mesh(scene, &m, (uint32_t)lambert);
    bench_translation(2.3, 0.8, 0.7, xform);
    bench_check(sunlit_scene_add_instance(scene, id, xform, &instance), "box");
    bench_mesh_free(&m);

    bench_check(sunlit_scene_set_environment(scene, environment), "environment");
    bench_check(sunlit_scene_commit(scene), "commit");
    return scene;
}

/* A camera 8.5 units south of the scene, 2.5 up, looking at (0, 0, 0.8):
 * Blender's convention (local -Z forward, +Y up). */
static inline void bench_camera(sunlit_camera_params *c)
{
    sunlit_camera_params_init(c);
    const double eye[3] = {0.0, -8.5, 2.5}, target[3] = {0.0, 0.0, 0.8};
    double f[3], r[3], u[3];
    double len = 0.0;
    for (int k = 0; k < 3; ++k) {
        f[k] = target[k] - eye[k];
        len += f[k] * f[k];
    }
    len = sqrt(len);
    for (int k = 0; k < 3; ++k)
        f[k] /= len;
    /* right = forward x world up, up = right x forward */
    r[0] = f[1];
    r[1] = -f[0];
    r[2] = 0.0;
    len = sqrt(r[0] * r[0] + r[1] * r[1]);
    r[0] /= len;
    r[1] /= len;
    u[0] = r[1] * f[2] - r[2] * f[1];
    u[1] = r[2] * f[0] - r[0] * f[2];
    u[2] = r[0] * f[1] - r[1] * f[0];
    /* Columns: camera +X = right, +Y = up, +Z = -forward; then the eye. */
    const double m[16] = {r[0], u[0], -f[0], eye[0], r[1], u[1], -f[1], eye[1],
                          r[2], u[2], -f[2], eye[2], 0,    0,    0,     1};
    memcpy(c->camera_to_world, m, sizeof m);
    c->focal_length_mm = 35.0;
}

#endif
