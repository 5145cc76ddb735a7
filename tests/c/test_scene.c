/*
 * test_scene.c — the scene API through the public header only: bad input
 * (each a clear error naming what is wrong, or a correct result),
 * ownership (materials, BRDF tables and environments retained), ids,
 * replace and move, many instances, and the info and memory figures.
 */
#include "check.h"

#include <stdlib.h>
#include <string.h>

static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
static const float square_pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
static const uint32_t square_idx[6] = {0, 1, 2, 0, 2, 3};

static void square_params(sunlit_mesh_params *p)
{
    sunlit_mesh_params_init(p);
    p->vertex_count = 4;
    p->positions = square_pos;
    p->triangle_count = 2;
    p->indices = square_idx;
}

static sunlit_material *grey(void)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    sunlit_material *m = NULL;
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_OK);
    return m;
}

static int message_has(const char *what)
{
    int ok = strstr(sunlit_last_error(), what) != NULL;
    if (!ok)
        fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", sunlit_last_error(), what);
    return ok;
}

static void test_bad_meshes(sunlit_scene *scene)
{
    sunlit_mesh_params p;
    int id = -7;
    float pos[12];
    memcpy(pos, square_pos, sizeof pos);
    /* NaN and Inf vertices name the vertex */
    pos[7] = NAN;
    square_params(&p);
    p.positions = pos;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("vertex 2"));
    CHECK(id == -7);
    pos[7] = 1;
    pos[9] = INFINITY;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("vertex 3"));
    /* an index past the vertices names the triangle */
    uint32_t idx[6] = {0, 1, 2, 0, 2, 4};
    square_params(&p);
    p.indices = idx;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("triangle 1"));
    /* a mode without its array */
    square_params(&p);
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("normals"));
    square_params(&p);
    p.uv_mode = SUNLIT_ATTRIBUTE_PER_CORNER;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* NaN normals name the vertex */
    float normals[12] = {0, 0, 1, 0, 0, 1, 0, NAN, 1, 0, 0, 1};
    square_params(&p);
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    p.normals = normals;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("vertex 2"));
    /* counts */
    square_params(&p);
    p.triangle_count = 0;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    square_params(&p);
    p.vertex_count = -1;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_add_mesh(scene, NULL, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* a wrong size field */
    square_params(&p);
    p.size = 3;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("sunlit_mesh_params"));
    /* bad transforms */
    square_params(&p);
    int mesh;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &mesh), SUNLIT_OK);
    double m[16];
    memcpy(m, identity, sizeof m);
    m[5] = 0; /* singular */
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, m, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("singular"));
    memcpy(m, identity, sizeof m);
    m[3] = NAN;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, m, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    memcpy(m, identity, sizeof m);
    m[12] = 1; /* projective */
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, m, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh + 100, identity, &id),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("no mesh"));
    CHECK_STATUS(sunlit_scene_remove_mesh(scene, mesh), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_remove_mesh(scene, mesh), SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void test_bad_lamps(sunlit_scene *scene)
{
    sunlit_lamp_params p;
    int id;
    sunlit_lamp_params_init(&p);
    p.power = -1;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("power"));
    sunlit_lamp_params_init(&p);
    p.type = SUNLIT_LAMP_SPOT;
    p.spot_size_deg = 0;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("spot_size_deg"));
    sunlit_lamp_params_init(&p);
    p.type = SUNLIT_LAMP_AREA_RECTANGLE;
    p.size_y = 0;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_lamp_params_init(&p);
    p.lamp_to_world[1] = 0.5; /* shear */
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("lamp_to_world"));
    sunlit_lamp_params_init(&p);
    p.type = SUNLIT_LAMP_SUN;
    p.angle_deg = 180;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* a zero-power lamp is accepted and gives nothing */
    sunlit_lamp_params_init(&p);
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_set_lamp(scene, id + 1, &p), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_remove_lamp(scene, id), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_remove_lamp(scene, id), SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void test_bad_input(void)
{
    sunlit_device *device = NULL;
    CHECK_STATUS(sunlit_device_create(NULL, &device), SUNLIT_OK);
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(device, &scene), SUNLIT_OK);
    CHECK(sunlit_device_has_embree(device));
    test_bad_meshes(scene);
    test_bad_lamps(scene);
    /* the device keeps the last failure too */
    sunlit_status s;
    CHECK(strlen(sunlit_device_last_error(device, &s)) > 0);
    CHECK(s == SUNLIT_ERROR_INVALID_ARGUMENT);

    /* an empty scene commits and is empty */
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.committed == 1 && info.mesh_count == 0 && info.instance_count == 0);
    CHECK(info.triangle_count == 0 && info.lamp_count == 0);

    /* material index out of range: named at commit */
    sunlit_mesh_params p;
    square_params(&p);
    uint32_t mats[2] = {0, 3};
    p.material_indices = mats;
    int mesh;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &mesh), SUNLIT_OK);
    sunlit_material *m = grey();
    int index;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &index), SUNLIT_OK);
    CHECK(index == 0);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("triangle 1"));
    CHECK(message_has("mesh"));
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.committed == 0);
    /* the uniform material is checked too */
    square_params(&p);
    p.material = 1;
    CHECK_STATUS(sunlit_scene_replace_mesh(scene, mesh, &p), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &index), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_set_material(scene, 5, m), SUNLIT_ERROR_INVALID_ARGUMENT);

    /* degenerate triangles are kept (and counted) */
    const float flat[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    const uint32_t tri[6] = {0, 1, 2, 1, 1, 1};
    sunlit_mesh_params_init(&p);
    p.vertex_count = 3;
    p.positions = flat;
    p.triangle_count = 2;
    p.indices = tri;
    int degenerate, inst;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &degenerate), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_instance(scene, degenerate, identity, &inst), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.triangle_count == 4 && info.instanced_triangle_count == 2);

    /* info's size field is checked */
    sunlit_scene_info_init(&info);
    info.size = 1;
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_material_destroy(m);
    sunlit_scene_destroy(scene);
    sunlit_device_destroy(device);
}

/* Handles destroyed right after they are given to a scene keep working:
 * the scene (and a TABLE material) retain them. */
static void test_ownership(void)
{
    sunlit_brdf_model_params bp;
    sunlit_brdf_model_params_init(&bp);
    bp.model = SUNLIT_BRDF_GGX_CONDUCTOR;
    bp.roughness = 0.3;
    sunlit_brdf *table = NULL;
    CHECK_STATUS(sunlit_brdf_bake(&bp, 8, 12, 8, &table), SUNLIT_OK);
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_TABLE;
    mp.table = table;
    sunlit_material *paint = NULL;
    CHECK_STATUS(sunlit_material_create(&mp, &paint), SUNLIT_OK);
    CHECK(sunlit_brdf_reference_count(table) == 2);
    const double wo[3] = {0, 0.6, 0.8}, wi[3] = {0.6, 0, 0.8};
    double before[3], after[3];
    CHECK_STATUS(sunlit_material_evaluate(paint, wo, wi, before), SUNLIT_OK);
    sunlit_brdf_destroy(table); /* the material keeps it */
    CHECK_STATUS(sunlit_material_evaluate(paint, wo, wi, after), SUNLIT_OK);
    CHECK(before[0] == after[0] && before[1] == after[1] && after[0] > 0);

    /* a coat over the table: the copy retains it as well */
    sunlit_material_params cp;
    sunlit_material_params_init(&cp);
    cp.type = SUNLIT_MATERIAL_COAT;
    cp.base = paint;
    sunlit_material *coated = NULL;
    CHECK_STATUS(sunlit_material_create(&cp, &coated), SUNLIT_OK);

    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    int a, b;
    CHECK_STATUS(sunlit_scene_add_material(scene, paint, &a), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_material(scene, coated, &b), SUNLIT_OK);
    sunlit_material_destroy(paint);
    sunlit_material_destroy(coated);
    sunlit_mesh_params p;
    square_params(&p);
    p.material = 1;
    int mesh, inst;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &mesh), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, identity, &inst), SUNLIT_OK);

    /* an environment destroyed after set_environment */
    sunlit_image *map = NULL;
    CHECK_STATUS(sunlit_image_create(8, 4, NULL, &map), SUNLIT_OK);
    sunlit_environment *env = NULL;
    CHECK_STATUS(sunlit_environment_create(map, NULL, NULL, &env), SUNLIT_OK);
    sunlit_image_destroy(map);
    CHECK_STATUS(sunlit_scene_set_environment(scene, env), SUNLIT_OK);
    sunlit_environment_destroy(env);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    /* replacing the environment and a material after commit, then
     * committing again, releases the old ones exactly once */
    CHECK_STATUS(sunlit_scene_set_environment(scene, NULL), SUNLIT_OK);
    sunlit_material *other = grey();
    CHECK_STATUS(sunlit_scene_set_material(scene, 0, other), SUNLIT_OK);
    sunlit_material_release(other);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.material_count == 2 && info.instance_count == 1);
    sunlit_scene_destroy(scene);
}

/* 1000 instances of one mesh, a replaced mesh and a moved instance, and
 * the figures info reports for them. */
static void test_instances_and_figures(void)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material *m = grey();
    int mi;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &mi), SUNLIT_OK);
    sunlit_material_release(m);
    /* a grid mesh of 2 n^2 triangles, per-vertex normals */
    const int n = 50, vc = (n + 1) * (n + 1), tc = 2 * n * n;
    float *pos = malloc(sizeof(float) * 3 * vc), *nor = malloc(sizeof(float) * 3 * vc);
    uint32_t *idx = malloc(sizeof(uint32_t) * 3 * tc);
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            int v = i * (n + 1) + j;
            pos[3 * v] = (float)j / n, pos[3 * v + 1] = (float)i / n, pos[3 * v + 2] = 0;
            nor[3 * v] = 0, nor[3 * v + 1] = 0, nor[3 * v + 2] = 1;
        }
    for (int i = 0, t = 0; i < n; ++i)
        for (int j = 0; j < n; ++j, t += 2) {
            uint32_t a = i * (n + 1) + j, b = a + n + 1;
            uint32_t q[6] = {a, a + 1, b + 1, a, b + 1, b};
            memcpy(idx + 3 * t, q, sizeof q);
        }
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = vc;
    p.positions = pos;
    p.triangle_count = tc;
    p.indices = idx;
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    p.normals = nor;
    int mesh;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &mesh), SUNLIT_OK);
    free(pos);
    free(nor);
    free(idx); /* copied */
    int last = -1;
    for (int k = 0; k < 1000; ++k) {
        double x[16];
        memcpy(x, identity, sizeof x);
        x[3] = 2.0 * (k % 40), x[7] = 2.0 * (k / 40);
        if (k % 2)
            x[0] = -1.0, x[3] += 1.0; /* mirrored */
        int id;
        CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, x, &id), SUNLIT_OK);
        CHECK(id == last + 1);
        last = id;
    }
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.committed == 0);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.committed == 1);
    CHECK(info.mesh_count == 1 && info.instance_count == 1000);
    CHECK(info.triangle_count == tc);
    CHECK(info.instanced_triangle_count == 1000LL * tc);
    /* the budgets: <= 64 bytes per triangle for positions, indices,
     * per-vertex normals and material ids; <= 256 per instance */
    CHECK((double)info.mesh_bytes / tc <= 64.0);
    CHECK(info.mesh_bytes >= (size_t)vc * 24 + (size_t)tc * 12); /* at least the arrays */
    CHECK((double)info.instance_bytes / 1000 <= 256.0);
    CHECK(info.corner_attribute_bytes == 0);
    CHECK(info.embree_bytes > 0);
    CHECK_NEAR(info.bounds_min[0], 0.0, 1e-6);
    CHECK_NEAR(info.bounds_max[0], 2.0 * 39 + 1.0, 1e-5);
    CHECK_NEAR(info.bounds_max[1], 2.0 * 24 + 1.0, 1e-5);

    /* move one instance: only the bounds change */
    double far[16];
    memcpy(far, identity, sizeof far);
    far[11] = 100.0;
    CHECK_STATUS(sunlit_scene_set_instance_transform(scene, 17, far), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info moved;
    sunlit_scene_info_init(&moved);
    CHECK_STATUS(sunlit_scene_get_info(scene, &moved), SUNLIT_OK);
    CHECK_NEAR(moved.bounds_max[2], 100.0, 1e-4);
    CHECK(moved.triangle_count == info.triangle_count);

    /* replace the mesh by a square: every instance shows it */
    square_params(&p);
    CHECK_STATUS(sunlit_scene_replace_mesh(scene, mesh, &p), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.triangle_count == 2 && info.instanced_triangle_count == 2000);
    CHECK_NEAR(info.bounds_min[0], -1.0, 1e-6); /* the square spans [-1, 1] */
    CHECK(info.mesh_bytes < moved.mesh_bytes);

    /* remove instances and the mesh: ids are not reused */
    CHECK_STATUS(sunlit_scene_remove_instance(scene, 3), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_remove_instance(scene, 3), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_set_instance_transform(scene, 3, identity),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    int again;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, identity, &again), SUNLIT_OK);
    CHECK(again == 1000);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.instance_count == 1000);
    CHECK_STATUS(sunlit_scene_remove_mesh(scene, mesh), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.instance_count == 0 && info.mesh_count == 0 && info.triangle_count == 0);
    sunlit_scene_destroy(scene);
}

/* Lamps and emissive triangles are counted; a sun lamp is a parallel
 * light, not a local one. */
static void test_lamps_and_emission(void)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_EMISSION;
    mp.emission_rgb[0] = mp.emission_rgb[1] = mp.emission_rgb[2] = 2.0;
    sunlit_material *glow = NULL;
    CHECK_STATUS(sunlit_material_create(&mp, &glow), SUNLIT_OK);
    sunlit_material *m = grey();
    int a, b;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &a), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_material(scene, glow, &b), SUNLIT_OK);
    sunlit_material_release(m);
    sunlit_material_release(glow);
    sunlit_mesh_params p;
    square_params(&p);
    uint32_t mats[2] = {0, 1}; /* one of its two triangles glows */
    p.material_indices = mats;
    int mesh, i1, i2;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &mesh), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, identity, &i1), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, identity, &i2), SUNLIT_OK);
    sunlit_lamp_params lp;
    sunlit_lamp_params_init(&lp);
    lp.power = 10;
    int l1, l2;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &lp, &l1), SUNLIT_OK);
    lp.type = SUNLIT_LAMP_SUN;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &lp, &l2), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.lamp_count == 2);
    CHECK(info.emissive_triangle_count == 2);
    CHECK(info.light_bytes > 0);
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_bad_input();
    test_ownership();
    test_instances_and_figures();
    test_lamps_and_emission();
    printf("test_scene: %d checks, %d failed\n", check_count, check_failures);
    return check_failures != 0;
}
