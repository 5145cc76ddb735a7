/*
 * regression_scenes.h — the small scenes of the regression renders
 * (tests/c/test_render_regression.c), through the public API only. Each
 * case covers a group of the renderer's features at 48 x 32 pixels:
 *
 *   sun_sky    Lambert ground, box and sphere under a CIE clear sky from
 *              sunlit_sky_render, its sun extracted by sunlit_detect into a
 *              delta parallel light (the sharp shadow) over the residual;
 *   specular   a chrome, a glass, a coated and a mixed sphere on a ground
 *              under a smooth synthetic sky (delta lobes, rough GGX,
 *              Fresnel, coat and mix);
 *   car_paint  the layered car-paint model baked into a table (TABLE
 *              material) and a GGX table, lit by a sun lamp with a cone
 *              and the sky;
 *   lamps      no environment: a rectangle and a disk area lamp, a spot, a
 *              sphere point lamp and an emissive triangle;
 *   dof        the specular scene through a thin lens focused on the glass
 *              sphere;
 *   ortho      the sun_sky scene from above through an orthographic camera;
 *   border     a sub-rectangle of sun_sky, compared with the same pixels of
 *              sun_sky's reference (no reference of its own).
 *
 * The scene functions take the options the test uses to make a real change
 * (the sun moved) and report the render parameters with the camera.
 */
#ifndef SUNLIT_TEST_REGRESSION_SCENES_H
#define SUNLIT_TEST_REGRESSION_SCENES_H

#include "render_scene.h"
#include "sunlit.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define REGRESSION_WIDTH 48
#define REGRESSION_HEIGHT 32

typedef struct regression_options {
    /* Added to the sun's azimuth (sun_sky, ortho and border's sky, and
     * car_paint's sun lamp): the test's "moved shadow". */
    double sun_azimuth_offset_deg;
} regression_options;

typedef struct regression_setup {
    sunlit_scene *scene;
    sunlit_camera_params camera;
    sunlit_render_params params;
    /* The case whose reference this one is compared with ("border" reads
     * sun_sky's), and where its pixels sit in that reference. */
    const char *reference_name;
    int reference_x, reference_y;
} regression_setup;

typedef sunlit_status (*regression_build_fn)(const regression_options *options,
                                             regression_setup *setup);

/* ---- geometry ----------------------------------------------------------------- */

static inline sunlit_status regression_add(sunlit_scene *scene, const float *positions,
                                           int64_t vertex_count, const uint32_t *indices,
                                           int64_t triangle_count, const float *normals,
                                           uint32_t material, const double transform[16])
{
    sunlit_mesh_params mesh;
    sunlit_mesh_params_init(&mesh);
    mesh.vertex_count = vertex_count;
    mesh.positions = positions;
    mesh.triangle_count = triangle_count;
    mesh.indices = indices;
    if (normals) {
        mesh.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
        mesh.normals = normals;
    }
    mesh.material = material;
    int mesh_id, instance_id;
    const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    sunlit_status s = sunlit_scene_add_mesh(scene, &mesh, &mesh_id);
    if (s == SUNLIT_OK)
        s = sunlit_scene_add_instance(scene, mesh_id, transform ? transform : identity,
                                      &instance_id);
    return s;
}

/* A ground square of half side h at z = 0. */
static inline sunlit_status regression_ground(sunlit_scene *scene, double h, uint32_t material)
{
    const float f = (float)h;
    const float quad[] = {-f, -f, 0, f, -f, 0, f, f, 0, -f, f, 0};
    const uint32_t indices[] = {0, 1, 2, 0, 2, 3};
    return regression_add(scene, quad, 4, indices, 2, NULL, material, NULL);
}

/* An axis-aligned box [lo, hi], counter-clockwise from outside. */
static inline sunlit_status regression_box(sunlit_scene *scene, const double lo[3],
                                           const double hi[3], uint32_t material)
{
    float v[24];
    for (int i = 0; i < 8; ++i) {
        v[3 * i + 0] = (float)((i & 1) ? hi[0] : lo[0]);
        v[3 * i + 1] = (float)((i & 2) ? hi[1] : lo[1]);
        v[3 * i + 2] = (float)((i & 4) ? hi[2] : lo[2]);
    }
    /* Corner i has x from bit 0, y from bit 1, z from bit 2. */
    const uint32_t indices[] = {0, 2, 3, 0, 3, 1, /* z = lo */ 4, 5, 7, 4, 7, 6, /* z = hi */
                                0, 1, 5, 0, 5, 4, /* y = lo */ 2, 6, 7, 2, 7, 3, /* y = hi */
                                0, 4, 6, 0, 6, 2, /* x = lo */ 1, 3, 7, 1, 7, 5 /* x = hi */};
    return regression_add(scene, v, 8, indices, 12, NULL, material, NULL);
}

/* A UV sphere with per-vertex normals (smooth shading). */
static inline sunlit_status regression_sphere(sunlit_scene *scene, const double centre[3],
                                              double radius, uint32_t material)
{
    enum { RINGS = 16, SEGMENTS = 32 };
    const int vertex_count = (RINGS + 1) * (SEGMENTS + 1);
    const int triangle_count = RINGS * SEGMENTS * 2;
    float *v = malloc((size_t)vertex_count * 3 * sizeof *v);
    float *n = malloc((size_t)vertex_count * 3 * sizeof *n);
    uint32_t *t = malloc((size_t)triangle_count * 3 * sizeof *t);
    if (!v || !n || !t) {
        free(v);
        free(n);
        free(t);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    int k = 0;
    for (int r = 0; r <= RINGS; ++r) {
        double theta = RENDER_SCENE_PI * r / RINGS;
        for (int s = 0; s <= SEGMENTS; ++s, ++k) {
            double phi = 2.0 * RENDER_SCENE_PI * s / SEGMENTS;
            double d[3] = {sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta)};
            for (int i = 0; i < 3; ++i) {
                n[3 * k + i] = (float)d[i];
                v[3 * k + i] = (float)(centre[i] + radius * d[i]);
            }
        }
    }
    k = 0;
    for (int r = 0; r < RINGS; ++r)
        for (int s = 0; s < SEGMENTS; ++s) {
            uint32_t a = (uint32_t)(r * (SEGMENTS + 1) + s), b = a + SEGMENTS + 1;
            /* Outward counter-clockwise: theta grows downwards, phi east. */
            t[k++] = a, t[k++] = b, t[k++] = a + 1;
            t[k++] = a + 1, t[k++] = b, t[k++] = b + 1;
        }
    sunlit_status status = regression_add(scene, v, vertex_count, t, triangle_count, n,
                                          material, NULL);
    free(v);
    free(n);
    free(t);
    return status;
}

/* Hand a material over to the scene (which retains it). */
static inline sunlit_status regression_material(sunlit_scene *scene,
                                                const sunlit_material_params *p)
{
    sunlit_material *m = NULL;
    int index;
    sunlit_status s = sunlit_material_create(p, &m);
    if (s == SUNLIT_OK)
        s = sunlit_scene_add_material(scene, m, &index);
    sunlit_material_destroy(m);
    return s;
}

static inline sunlit_status regression_lambert(sunlit_scene *scene, double r, double g,
                                               double b)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = r, p.color_rgb[1] = g, p.color_rgb[2] = b;
    return regression_material(scene, &p);
}

/* ---- lighting ----------------------------------------------------------------- */

/* The sun of sun_sky: 35 degrees up, azimuth 250 degrees from +Y towards +X
 * (plus the options' offset), on the camera's left: the shadows fall to the
 * right, in view. */
static inline sunlit_status regression_cie_environment(const regression_options *o,
                                                       sunlit_environment **out)
{
    sunlit_sky_render_params sky;
    sunlit_sky_render_params_init(&sky);
    sky.width = 128;
    sky.sun_elevation_deg = 35.0;
    sky.sun_azimuth_deg = 250.0 + o->sun_azimuth_offset_deg;
    sky.supersampling = 2;
    sunlit_image *map = NULL;
    sunlit_extraction *extraction = NULL;
    sunlit_status s = sunlit_sky_render(&sky, &map, NULL, NULL);
    if (s == SUNLIT_OK)
        s = sunlit_detect(map, NULL, &extraction);
    if (s == SUNLIT_OK && sunlit_extraction_source_count(extraction) < 1)
        s = SUNLIT_ERROR_INVALID_ARGUMENT; /* the sun must have been found */
    if (s == SUNLIT_OK) {
        /* cd/m^2 are ~1e4: scale the whole environment to ~1 so the
         * pictures of a failure read without exposure. */
        sunlit_environment_params p;
        sunlit_environment_params_init(&p);
        p.strength = 1e-4;
        s = sunlit_environment_create(map, extraction, &p, out);
    }
    sunlit_extraction_destroy(extraction);
    sunlit_image_destroy(map);
    return s;
}

static inline sunlit_status regression_set_environment(sunlit_scene *scene,
                                                       sunlit_environment *env,
                                                       sunlit_status s)
{
    if (s == SUNLIT_OK)
        s = sunlit_scene_set_environment(scene, env);
    sunlit_environment_destroy(env);
    return s;
}

static inline void regression_params(regression_setup *setup, int samples, int max_bounces,
                                     uint64_t seed)
{
    sunlit_render_params_init(&setup->params);
    setup->params.width = REGRESSION_WIDTH;
    setup->params.height = REGRESSION_HEIGHT;
    setup->params.samples = samples;
    setup->params.max_bounces = max_bounces;
    setup->params.seed = seed;
    setup->params.tile_size = 16;
    setup->reference_name = NULL;
    setup->reference_x = setup->reference_y = 0;
}

static inline void regression_look(sunlit_camera_params *camera, double ex, double ey,
                                   double ez, double tx, double ty, double tz, double focal)
{
    sunlit_camera_params_init(camera);
    const double eye[3] = {ex, ey, ez}, target[3] = {tx, ty, tz};
    render_scene_look_at(eye, target, camera->camera_to_world);
    camera->focal_length_mm = focal;
}

/* ---- the cases ---------------------------------------------------------------- */

static inline sunlit_status regression_sun_sky_scene(const regression_options *o,
                                                     sunlit_scene **out)
{
    sunlit_scene *scene = NULL;
    sunlit_status s = sunlit_scene_create(NULL, &scene);
    if (s != SUNLIT_OK)
        return s;
    const double lo[3] = {-1.4, -0.5, 0.0}, hi[3] = {-0.4, 0.5, 1.0};
    const double centre[3] = {0.7, 0.2, 0.6};
    sunlit_environment *env = NULL;
    if ((s = regression_lambert(scene, 0.5, 0.5, 0.5)) == SUNLIT_OK &&
        (s = regression_lambert(scene, 0.8, 0.6, 0.3)) == SUNLIT_OK &&
        (s = regression_lambert(scene, 0.3, 0.5, 0.8)) == SUNLIT_OK &&
        (s = regression_ground(scene, 8.0, 0)) == SUNLIT_OK &&
        (s = regression_box(scene, lo, hi, 1)) == SUNLIT_OK &&
        (s = regression_sphere(scene, centre, 0.6, 2)) == SUNLIT_OK) {
        s = regression_cie_environment(o, &env);
        s = regression_set_environment(scene, env, s);
    }
    return render_scene_commit_or_destroy(scene, s, out);
}

static inline sunlit_status regression_sun_sky(const regression_options *o,
                                               regression_setup *setup)
{
    regression_params(setup, 64, 2, 7);
    regression_look(&setup->camera, 1.5, -5.0, 2.6, 0.0, 0.0, 0.4, 35.0);
    return regression_sun_sky_scene(o, &setup->scene);
}

static inline sunlit_status regression_ortho(const regression_options *o,
                                             regression_setup *setup)
{
    regression_params(setup, 64, 2, 7);
    regression_look(&setup->camera, 0.8, -3.0, 6.0, -0.2, 0.0, 0.0, 35.0);
    setup->camera.type = SUNLIT_CAMERA_ORTHOGRAPHIC;
    setup->camera.ortho_scale = 5.0;
    return regression_sun_sky_scene(o, &setup->scene);
}

static inline sunlit_status regression_border(const regression_options *o,
                                              regression_setup *setup)
{
    sunlit_status s = regression_sun_sky(o, setup);
    setup->params.border_x = 14;
    setup->params.border_y = 9;
    setup->params.border_width = 23;
    setup->params.border_height = 17;
    setup->reference_name = "sun_sky";
    setup->reference_x = 14;
    setup->reference_y = 9;
    return s;
}

static inline sunlit_status regression_specular_scene(sunlit_scene **out)
{
    sunlit_scene *scene = NULL;
    sunlit_status s = sunlit_scene_create(NULL, &scene);
    if (s != SUNLIT_OK)
        return s;
    sunlit_material_params p;
    sunlit_material *red = NULL, *gold = NULL;
    /* 0: ground. */
    s = regression_lambert(scene, 0.45, 0.45, 0.4);
    /* 1: chrome mirror. */
    if (s == SUNLIT_OK) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_CONDUCTOR;
        p.roughness = 0.0;
        s = sunlit_metal_ior(SUNLIT_METAL_CHROMIUM, p.ior_n, p.ior_k);
        if (s == SUNLIT_OK)
            s = regression_material(scene, &p);
    }
    /* 2: smooth glass, slightly green. */
    if (s == SUNLIT_OK) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_DIELECTRIC;
        p.roughness = 0.0;
        p.ior = 1.5;
        p.tint_rgb[0] = 0.9, p.tint_rgb[1] = 1.0, p.tint_rgb[2] = 0.9;
        s = regression_material(scene, &p);
    }
    /* 3: a rough coat over a red Lambert base. */
    if (s == SUNLIT_OK) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_LAMBERT;
        p.color_rgb[0] = 0.7, p.color_rgb[1] = 0.08, p.color_rgb[2] = 0.05;
        s = sunlit_material_create(&p, &red);
    }
    if (s == SUNLIT_OK) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_COAT;
        p.roughness = 0.05;
        p.ior = 1.5;
        p.base = red;
        s = regression_material(scene, &p);
    }
    /* 4: a mix of that red Lambert and rough gold (partial metallic). */
    if (s == SUNLIT_OK) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_CONDUCTOR;
        p.roughness = 0.25;
        s = sunlit_metal_ior(SUNLIT_METAL_GOLD, p.ior_n, p.ior_k);
        if (s == SUNLIT_OK)
            s = sunlit_material_create(&p, &gold);
    }
    if (s == SUNLIT_OK) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_MIX;
        p.base = red;
        p.second = gold;
        p.mix_weight = 0.6;
        s = regression_material(scene, &p);
    }
    sunlit_material_destroy(red);
    sunlit_material_destroy(gold);
    const double c[4][3] = {{-1.5, 0.3, 0.5}, {-0.5, -0.4, 0.5}, {0.5, 0.3, 0.5}, {1.5, -0.3, 0.5}};
    if (s == SUNLIT_OK)
        s = regression_ground(scene, 8.0, 0);
    for (int i = 0; i < 4 && s == SUNLIT_OK; ++i)
        s = regression_sphere(scene, c[i], 0.5, (uint32_t)(1 + i));
    sunlit_environment *env = NULL;
    if (s == SUNLIT_OK) {
        s = render_scene_sky(64, 32, &env);
        s = regression_set_environment(scene, env, s);
    }
    return render_scene_commit_or_destroy(scene, s, out);
}

static inline sunlit_status regression_specular(const regression_options *o,
                                                regression_setup *setup)
{
    (void)o;
    regression_params(setup, 64, 6, 7);
    regression_look(&setup->camera, 0.0, -5.0, 2.0, 0.0, 0.0, 0.5, 40.0);
    return regression_specular_scene(&setup->scene);
}

/* Thin lens of radius 50 mm / (2 x 0.08) = 0.31 units focused on the glass
 * sphere: the outer spheres blur over several pixels. */
static inline sunlit_status regression_dof(const regression_options *o,
                                           regression_setup *setup)
{
    (void)o;
    regression_params(setup, 64, 6, 7);
    regression_look(&setup->camera, 0.0, -5.0, 2.0, 0.0, 0.0, 0.5, 50.0);
    setup->camera.aperture_fstop = 0.08;
    setup->camera.focus_distance = 5.0;
    return regression_specular_scene(&setup->scene);
}

static inline sunlit_status regression_car_paint(const regression_options *o,
                                                 regression_setup *setup)
{
    regression_params(setup, 64, 3, 7);
    regression_look(&setup->camera, 0.0, -4.5, 1.8, 0.0, 0.0, 0.5, 40.0);
    sunlit_scene *scene = NULL;
    sunlit_status s = sunlit_scene_create(NULL, &scene);
    if (s != SUNLIT_OK)
        return s;
    s = regression_lambert(scene, 0.4, 0.4, 0.4);
    /* 1: a deep red metallic car paint at the model's default nodes (albedo
     * within 1% of the model, docs/brdf.md); 2: a GGX conductor table. */
    sunlit_brdf_model_params models[2];
    sunlit_brdf_model_params_init(&models[0]);
    models[0].model = SUNLIT_BRDF_CAR_PAINT;
    models[0].albedo_rgb[0] = 0.5, models[0].albedo_rgb[1] = 0.03, models[0].albedo_rgb[2] = 0.05;
    sunlit_brdf_model_params_init(&models[1]);
    models[1].model = SUNLIT_BRDF_GGX_CONDUCTOR;
    models[1].roughness = 0.15;
    for (int i = 0; i < 2 && s == SUNLIT_OK; ++i) {
        int nodes[3] = {0, 0, 0};
        sunlit_brdf *table = NULL;
        s = sunlit_brdf_bake_default_nodes(models[i].model, &nodes[0], &nodes[1], &nodes[2]);
        if (s == SUNLIT_OK)
            s = sunlit_brdf_bake(&models[i], nodes[0], nodes[1], nodes[2], &table);
        if (s == SUNLIT_OK) {
            sunlit_material_params p;
            sunlit_material_params_init(&p);
            p.type = SUNLIT_MATERIAL_TABLE;
            p.table = table;
            s = regression_material(scene, &p);
        }
        sunlit_brdf_destroy(table);
    }
    const double c0[3] = {-0.65, 0.0, 0.6}, c1[3] = {0.65, 0.0, 0.6};
    if (s == SUNLIT_OK)
        s = regression_ground(scene, 8.0, 0);
    if (s == SUNLIT_OK)
        s = regression_sphere(scene, c0, 0.6, 1);
    if (s == SUNLIT_OK)
        s = regression_sphere(scene, c1, 0.6, 2);
    /* A sun lamp of 2 degrees from the camera's left (shadows in view). */
    if (s == SUNLIT_OK) {
        sunlit_lamp_params lamp;
        sunlit_lamp_params_init(&lamp);
        lamp.type = SUNLIT_LAMP_SUN;
        double az = (250.0 + o->sun_azimuth_offset_deg) * RENDER_SCENE_PI / 180.0;
        double el = 35.0 * RENDER_SCENE_PI / 180.0;
        double from[3] = {cos(el) * sin(az), cos(el) * cos(az), sin(el)};
        double target[3] = {0.0, 0.0, 0.0};
        /* The lamp shines down its -Z: place its frame looking at the origin. */
        render_scene_look_at(from, target, lamp.lamp_to_world);
        lamp.color_rgb[0] = 1.0, lamp.color_rgb[1] = 0.95, lamp.color_rgb[2] = 0.9;
        lamp.power = 3.0;
        lamp.angle_deg = 2.0;
        int id;
        s = sunlit_scene_add_lamp(scene, &lamp, &id);
    }
    sunlit_environment *env = NULL;
    if (s == SUNLIT_OK) {
        s = render_scene_sky(64, 32, &env);
        s = regression_set_environment(scene, env, s);
    }
    return render_scene_commit_or_destroy(scene, s, &setup->scene);
}

/* A lamp at `from` whose -Z points at `at` (Blender's lamp frame). */
static inline void regression_lamp(sunlit_lamp_type type, const double from[3],
                                   const double at[3], double r, double g, double b,
                                   double power, sunlit_lamp_params *lamp)
{
    sunlit_lamp_params_init(lamp);
    lamp->type = type;
    render_scene_look_at(from, at, lamp->lamp_to_world);
    lamp->color_rgb[0] = r, lamp->color_rgb[1] = g, lamp->color_rgb[2] = b;
    lamp->power = power;
}

static inline sunlit_status regression_lamps(const regression_options *o,
                                             regression_setup *setup)
{
    (void)o;
    regression_params(setup, 512, 3, 7); /* small lamps: noisier */
    regression_look(&setup->camera, 0.0, -5.5, 3.0, 0.0, 0.0, 0.4, 35.0);
    sunlit_scene *scene = NULL;
    sunlit_status s = sunlit_scene_create(NULL, &scene);
    if (s != SUNLIT_OK)
        return s;
    const double lo[3] = {-0.5, -0.5, 0.0}, hi[3] = {0.5, 0.5, 1.0};
    const double centre[3] = {1.4, 0.4, 0.5};
    s = regression_lambert(scene, 0.6, 0.6, 0.6);
    if (s == SUNLIT_OK)
        s = regression_lambert(scene, 0.8, 0.8, 0.8);
    if (s == SUNLIT_OK) { /* 2: the emitter, orange */
        sunlit_material_params p;
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_EMISSION;
        p.emission_rgb[0] = 6.0, p.emission_rgb[1] = 3.0, p.emission_rgb[2] = 1.0;
        s = regression_material(scene, &p);
    }
    if (s == SUNLIT_OK)
        s = regression_ground(scene, 6.0, 0);
    if (s == SUNLIT_OK)
        s = regression_box(scene, lo, hi, 1);
    if (s == SUNLIT_OK)
        s = regression_sphere(scene, centre, 0.5, 1);
    if (s == SUNLIT_OK) {
        /* An upright emissive triangle behind the box, facing the camera. */
        const float tri[] = {-2.2f, 1.5f, 0.1f, -0.8f, 1.5f, 0.1f, -1.5f, 1.5f, 1.4f};
        const uint32_t idx[] = {0, 2, 1};
        s = regression_add(scene, tri, 3, idx, 1, NULL, 2, NULL);
    }
    sunlit_lamp_params lamp;
    int id;
    const double origin[3] = {0.0, 0.0, 0.0};
    if (s == SUNLIT_OK) { /* a rectangle overhead, white */
        const double from[3] = {0.0, -0.5, 3.0};
        regression_lamp(SUNLIT_LAMP_AREA_RECTANGLE, from, origin, 1, 1, 1, 60.0, &lamp);
        lamp.size_x = 1.0, lamp.size_y = 0.6;
        s = sunlit_scene_add_lamp(scene, &lamp, &id);
    }
    if (s == SUNLIT_OK) { /* a blue disk on the left, seen by the camera */
        const double from[3] = {-2.5, -1.0, 1.5}, at[3] = {-0.5, 0.0, 0.3};
        regression_lamp(SUNLIT_LAMP_AREA_DISK, from, at, 0.3, 0.5, 1.0, 40.0, &lamp);
        lamp.size_x = lamp.size_y = 0.5;
        lamp.visible_to_camera = 1;
        s = sunlit_scene_add_lamp(scene, &lamp, &id);
    }
    if (s == SUNLIT_OK) { /* a green spot on the right, blended edge */
        const double from[3] = {2.5, -1.5, 2.5}, at[3] = {1.2, 0.3, 0.0};
        regression_lamp(SUNLIT_LAMP_SPOT, from, at, 0.4, 1.0, 0.4, 150.0, &lamp);
        lamp.radius = 0.05;
        lamp.spot_size_deg = 40.0;
        lamp.spot_blend = 0.3;
        s = sunlit_scene_add_lamp(scene, &lamp, &id);
    }
    if (s == SUNLIT_OK) { /* a warm sphere point lamp in front of the box */
        const double from[3] = {-0.3, -1.5, 1.2};
        regression_lamp(SUNLIT_LAMP_POINT, from, origin, 1.0, 0.8, 0.6, 30.0, &lamp);
        lamp.radius = 0.1;
        s = sunlit_scene_add_lamp(scene, &lamp, &id);
    }
    return render_scene_commit_or_destroy(scene, s, &setup->scene);
}

typedef struct regression_case {
    const char *name;
    regression_build_fn build;
    int has_reference; /* 0: compared with another case's (its setup names it) */
} regression_case;

static const regression_case regression_cases[] = {
    {"sun_sky", regression_sun_sky, 1},     {"specular", regression_specular, 1},
    {"car_paint", regression_car_paint, 1}, {"lamps", regression_lamps, 1},
    {"dof", regression_dof, 1},             {"ortho", regression_ortho, 1},
    {"border", regression_border, 0},
};
#define REGRESSION_CASE_COUNT ((int)(sizeof regression_cases / sizeof regression_cases[0]))

#endif
