/*
 * fuzz_scene.c — scene building and rendering from arbitrary input: the
 * bytes become a small scene (a mesh of up to 16 vertices and 8 triangles
 * with normals and UVs per vertex, per corner or none and per-triangle
 * material indices, up to 3 instances, up to 3 materials of every type,
 * up to 3 lamps of every kind, an optional 4 x 2 environment map with a
 * rotation and a strength, a camera and render parameters), every number
 * drawn from a table of extremes (0, -0, denormals, 1e-13, 1e18, 1e30,
 * DBL_MAX, +-Inf, NaN, ...) or read raw from the input. What the library
 * accepts is committed and rendered at 4 x 4 with 1 sample; every value of
 * the combined and variance passes must then be finite and >= 0, and of
 * the albedo and normal passes finite (the harness traps otherwise). Any
 * refusal must be a clean status with a message. The readers and the
 * render it shares with fuzz_scene_update.c are in fuzz_scene_input.h;
 * that target covers what this one leaves out (tabular BRDFs, an extracted
 * environment, a scene changed between commits).
 */
#include "fuzz_scene_input.h"

static void add_mesh(reader *r, sunlit_scene *scene)
{
    mesh_input m;
    read_mesh(r, &m);
    int mesh;
    sunlit_status s = sunlit_scene_add_mesh(scene, &m.p, &mesh);
    trap_unless_clean(s);
    if (s != SUNLIT_OK)
        return;
    int instances = next_byte(r) % 4;
    for (int k = 0; k < instances; ++k) {
        double m[16];
        transform(r, m);
        int id;
        trap_unless_clean(sunlit_scene_add_instance(scene, mesh, m, &id));
    }
}

static void add_materials(reader *r, sunlit_scene *scene)
{
    int count = next_byte(r) % 4;
    sunlit_material *previous = NULL;
    for (int k = 0; k < count; ++k) {
        sunlit_material_params p;
        sunlit_material_params_init(&p);
        p.type = (sunlit_material_type)(next_byte(r) % 8);
        read_material_fields(r, &p);
        p.base = previous;
        p.second = previous;
        sunlit_material *m = NULL;
        sunlit_status s = sunlit_material_create(&p, &m);
        trap_unless_clean(s);
        if (s != SUNLIT_OK)
            continue;
        int index;
        trap_unless_clean(sunlit_scene_add_material(scene, m, &index));
        sunlit_material_destroy(previous);
        previous = m;
    }
    sunlit_material_destroy(previous);
}

static void add_lamps(reader *r, sunlit_scene *scene)
{
    int count = next_byte(r) % 4;
    for (int k = 0; k < count; ++k) {
        sunlit_lamp_params p;
        read_lamp(r, &p);
        int id;
        trap_unless_clean(sunlit_scene_add_lamp(scene, &p, &id));
    }
}

static void set_environment(reader *r, sunlit_scene *scene)
{
    if (!(next_byte(r) & 1))
        return;
    float rgb[4 * 2 * 3];
    for (int i = 0; i < 4 * 2 * 3; ++i)
        rgb[i] = (float)next_number(r);
    sunlit_image *image = NULL;
    sunlit_status s = sunlit_image_create_from_buffer(4, 2, 3, 0, 0, rgb, &image);
    trap_unless_clean(s);
    if (s != SUNLIT_OK)
        return;
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    sunlit_environment_rotation_z(next_number(r), p.rotation);
    p.strength = next_number(r);
    sunlit_environment *env = NULL;
    s = sunlit_environment_create(image, NULL, &p, &env);
    trap_unless_clean(s);
    sunlit_image_destroy(image);
    if (s != SUNLIT_OK)
        return;
    trap_unless_clean(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sunlit_device *device = fuzz_scene_device();
    if (!device)
        return 0;
    reader r = {data, size, 0};
    sunlit_scene *scene = NULL;
    if (sunlit_scene_create(device, &scene) != SUNLIT_OK)
        return 0;
    add_materials(&r, scene);
    add_mesh(&r, scene);
    add_lamps(&r, scene);
    set_environment(&r, scene);
    sunlit_status s = sunlit_scene_commit(scene);
    trap_unless_clean(s);
    if (s == SUNLIT_OK)
        render_and_check(&r, scene);
    sunlit_scene_destroy(scene);
    return 0;
}
