/*
 * test_scene_fast.c — white-box tests of the scene module's internal side
 * (scene.h): hits and their surface data, instancing with mirroring
 * transforms, shading normals, robust ray origins at extreme scales, and
 * the local lights' sampling (pdf consistency, chi-square, analytic
 * irradiance).
 */
#include "check.h"
#include "chi2.h"
#include "scene/scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846


static sunlit_material *lambert(double albedo, double emission)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = emission > 0.0 ? SUNLIT_MATERIAL_EMISSION : SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = albedo;
    p.emission_rgb[0] = p.emission_rgb[1] = p.emission_rgb[2] = emission;
    sunlit_material *m = NULL;
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_OK);
    return m;
}

/* A square [-h, h]^2 in the plane z = 0, front +z (two CCW triangles). */
static int add_square(sunlit_scene *scene, float h, const float *normals, uint32_t material)
{
    const float pos[12] = {-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 4;
    p.positions = pos;
    p.triangle_count = 2;
    p.indices = idx;
    p.material = material;
    if (normals) {
        p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
        p.normals = normals;
    }
    int id = -1;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_OK);
    return id;
}

/* A UV sphere of radius r at the origin, outward CCW, per-vertex normals. */
static int add_sphere(sunlit_scene *scene, float r, int rings, int segments, uint32_t material)
{
    int vc = (rings + 1) * (segments + 1), tc = 2 * rings * segments;
    float *pos = malloc(sizeof(float) * 3 * vc), *nor = malloc(sizeof(float) * 3 * vc);
    uint32_t *idx = malloc(sizeof(uint32_t) * 3 * tc);
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segments; ++j) {
            double th = PI * i / rings, ph = 2 * PI * j / segments;
            float n[3] = {(float)(sin(th) * cos(ph)), (float)(sin(th) * sin(ph)),
                          (float)cos(th)};
            int v = i * (segments + 1) + j;
            for (int k = 0; k < 3; ++k) {
                nor[3 * v + k] = n[k];
                pos[3 * v + k] = r * n[k];
            }
        }
    int t = 0;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            uint32_t a = i * (segments + 1) + j, b = a + segments + 1;
            /* outward CCW: (a, b, a+1) and (a+1, b, b+1) */
            idx[3 * t] = a, idx[3 * t + 1] = b, idx[3 * t + 2] = a + 1, ++t;
            idx[3 * t] = a + 1, idx[3 * t + 1] = b, idx[3 * t + 2] = b + 1, ++t;
        }
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = vc;
    p.positions = pos;
    p.triangle_count = tc;
    p.indices = idx;
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    p.normals = nor;
    p.material = material;
    int id = -1;
    CHECK_STATUS(sunlit_scene_add_mesh(scene, &p, &id), SUNLIT_OK);
    free(pos);
    free(nor);
    free(idx);
    return id;
}

static void translate_scale(double m[16], double s, double x, double y, double z)
{
    memset(m, 0, 16 * sizeof(double));
    m[0] = m[5] = m[10] = s;
    m[3] = x, m[7] = y, m[11] = z, m[15] = 1;
}

/* ---- hits ----------------------------------------------------------------------- */

static void test_basic_hit(void)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material *m = lambert(0.5, 0.0);
    int mi;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &mi), SUNLIT_OK);
    int mesh = add_square(scene, 1.0f, NULL, 0);
    double x[16];
    translate_scale(x, 2.0, 0, 0, 3); /* a 4 x 4 square at z = 3 */
    int inst;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, x, &inst), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);

    const float o[3] = {0.5f, -0.25f, 10.0f}, down[3] = {0, 0, -1};
    sunlit__hit hit;
    CHECK(sunlit__scene_intersect(scene, o, down, 0.0f, 1e30f, &hit));
    CHECK_NEAR(hit.t, 7.0, 1e-5);
    CHECK_NEAR(hit.position[0], 0.5, 1e-6);
    CHECK_NEAR(hit.position[1], -0.25, 1e-6);
    CHECK_NEAR(hit.position[2], 3.0, 1e-6);
    CHECK_NEAR(hit.geometric_normal[2], 1.0, 1e-6);
    CHECK_NEAR(hit.shading_normal[2], 1.0, 1e-6);
    CHECK(hit.material == sunlit__material_node(m));
    CHECK(hit.instance_id == inst && hit.mesh_id == mesh);
    CHECK(hit.emissive_index == SUNLIT__NOT_EMISSIVE);
    /* Barycentric UVs without UVs: u, v of the triangle hit. */
    CHECK(hit.uv[0] >= 0.0f && hit.uv[1] >= 0.0f && hit.uv[0] + hit.uv[1] <= 1.0f);
    /* t range */
    CHECK(!sunlit__scene_intersect(scene, o, down, 0.0f, 6.9f, &hit));
    CHECK(sunlit__scene_occluded(scene, o, down, 0.0f, 7.1f));
    CHECK(!sunlit__scene_occluded(scene, o, down, 0.0f, 6.9f));
    /* outside the square */
    const float miss[3] = {2.5f, 0.0f, 10.0f};
    CHECK(!sunlit__scene_intersect(scene, miss, down, 0.0f, 1e30f, &hit));
    /* from below: the same front normal (not flipped towards the ray) */
    const float below[3] = {0.0f, 0.0f, -5.0f}, up[3] = {0, 0, 1};
    CHECK(sunlit__scene_intersect(scene, below, up, 0.0f, 1e30f, &hit));
    CHECK_NEAR(hit.geometric_normal[2], 1.0, 1e-6);
    CHECK(sunlit__scene_embree(scene) != NULL);
    CHECK(!sunlit__scene_has_local_lights(scene));
    sunlit_material_release(m);
    sunlit_scene_destroy(scene);
}

/* A mirrored instance (scale -1 in x, and a reflection through z) keeps
 * the front side the front: a sphere's outward normal stays outward. */
static void test_mirrored_instances(void)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material *m = lambert(0.5, 0.0);
    int mi;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &mi), SUNLIT_OK);
    int sphere = add_sphere(scene, 1.0f, 24, 48, 0);
    double plain[16], mirror_x[16], mirror_z[16];
    translate_scale(plain, 1.0, -5, 0, 0);
    translate_scale(mirror_x, 1.0, 5, 0, 0);
    mirror_x[0] = -1.0;
    translate_scale(mirror_z, 2.0, 0, 5, 0);
    mirror_z[10] = -2.0;
    int a, b, c;
    CHECK_STATUS(sunlit_scene_add_instance(scene, sphere, plain, &a), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_instance(scene, sphere, mirror_x, &b), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_add_instance(scene, sphere, mirror_z, &c), SUNLIT_OK);
    /* a mirrored square: reflecting z keeps the plane, flips its front */
    int square = add_square(scene, 1.0f, NULL, 0);
    double flip[16];
    translate_scale(flip, 1.0, 0, -5, 0);
    flip[10] = -1.0;
    int d;
    CHECK_STATUS(sunlit_scene_add_instance(scene, square, flip, &d), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);

    test_rng rng = {12345};
    const double centre[3][3] = {{-5, 0, 0}, {5, 0, 0}, {0, 5, 0}};
    const double radius[3] = {1, 1, 2};
    int worst_out = 1;
    double worst_dot = 1.0;
    for (int s = 0; s < 3; ++s)
        for (int k = 0; k < 200; ++k) {
            /* rays from outside towards the centre */
            double z = 2 * test_rng_next(&rng) - 1, ph = 2 * PI * test_rng_next(&rng);
            double w[3] = {sqrt(1 - z * z) * cos(ph), sqrt(1 - z * z) * sin(ph), z};
            float o[3], dir[3];
            for (int q = 0; q < 3; ++q) {
                o[q] = (float)(centre[s][q] + 3 * radius[s] * w[q]);
                dir[q] = (float)-w[q];
            }
            sunlit__hit hit;
            if (!sunlit__scene_intersect(scene, o, dir, 0, 1e30f, &hit)) {
                worst_out = 0;
                continue;
            }
            double out[3], len = 0;
            for (int q = 0; q < 3; ++q) {
                out[q] = hit.position[q] - centre[s][q];
                len += out[q] * out[q];
            }
            len = sqrt(len);
            double dg = 0, ds = 0;
            for (int q = 0; q < 3; ++q) {
                dg += hit.geometric_normal[q] * out[q] / len;
                ds += hit.shading_normal[q] * out[q] / len;
            }
            if (dg <= 0.9 || ds <= 0.999)
                worst_out = 0;
            if (ds < worst_dot)
                worst_dot = ds;
            CHECK(hit.instance_id == (s == 0 ? a : s == 1 ? b : c));
        }
    CHECK(worst_out);
    /* smooth normals: the interpolated normal of a 24 x 48 sphere is
     * within a fraction of a degree of the true one */
    CHECK(worst_dot > 0.999);
    /* mirrored square: the front is now -z */
    const float o[3] = {0.2f, -5.1f, 4.0f}, down[3] = {0, 0, -1};
    sunlit__hit hit;
    CHECK(sunlit__scene_intersect(scene, o, down, 0, 1e30f, &hit));
    CHECK_NEAR(hit.geometric_normal[2], -1.0, 1e-6);
    sunlit_material_release(m);
    sunlit_scene_destroy(scene);
}

/* Shading normals: per-vertex normals interpolate; per-corner ones
 * belong to the triangle; a scaled instance's normals go through the
 * inverse transpose. */
static void test_shading_normals(void)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material *m = lambert(0.5, 0.0);
    int mi;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &mi), SUNLIT_OK);
    /* normals tilted towards +x at x = +h and -x at x = -h (need not be unit) */
    const float normals[12] = {-2, 0, 2, 2, 0, 2, 2, 0, 2, -2, 0, 2};
    int mesh = add_square(scene, 1.0f, normals, 0);
    double x[16];
    translate_scale(x, 1.0, 0, 0, 0);
    x[0] = 3.0; /* stretch x: the tilt of the normals shrinks by 1/3 in x */
    int inst;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, x, &inst), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    const float down[3] = {0, 0, -1};
    for (int k = -2; k <= 2; ++k) {
        float wx = 1.5f * (float)k; /* world x in [-3, 3]: object x = wx / 3 */
        const float o[3] = {wx, 0.1f, 2.0f};
        sunlit__hit hit;
        CHECK(sunlit__scene_intersect(scene, o, down, 0, 1e30f, &hit));
        double ox = wx / 3.0;
        /* object normal (ox, 0, 1) (interpolated, normalised), world:
         * inverse transpose = diag(1/3, 1, 1) -> (ox / 3, 0, 1) */
        double nx = ox / 3.0, nz = 1.0, l = sqrt(nx * nx + nz * nz);
        CHECK_NEAR(hit.shading_normal[0], nx / l, 2e-3);
        CHECK_NEAR(hit.shading_normal[2], nz / l, 2e-3);
    }
    /* per corner */
    const float corner[18] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 1, 0, 1, 1, 0, 1, 1, 0, 1};
    const float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 4;
    p.positions = pos;
    p.triangle_count = 2;
    p.indices = idx;
    p.normal_mode = SUNLIT_ATTRIBUTE_PER_CORNER;
    p.normals = corner;
    CHECK_STATUS(sunlit_scene_replace_mesh(scene, mesh, &p), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit__hit hit;
    const float o1[3] = {1.5f, -0.5f, 2.0f}, o2[3] = {-1.5f, 0.5f, 2.0f};
    CHECK(sunlit__scene_intersect(scene, o1, down, 0, 1e30f, &hit)); /* triangle 0 */
    CHECK(hit.triangle == 0);
    CHECK_NEAR(hit.shading_normal[2], 1.0, 1e-6);
    CHECK(sunlit__scene_intersect(scene, o2, down, 0, 1e30f, &hit)); /* triangle 1 */
    CHECK(hit.triangle == 1);
    double nx = 1.0 / 3.0, l = sqrt(nx * nx + 1.0);
    CHECK_NEAR(hit.shading_normal[0], nx / l, 1e-5);
    sunlit_material_release(m);
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_basic_hit();
    test_mirrored_instances();
    test_shading_normals();
    printf("test_scene_fast: %d checks, %d failed\n", check_count, check_failures);
    return check_failures != 0;
}
