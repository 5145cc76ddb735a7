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


/* ---- robust origins ---------------------------------------------------------------- */

static void unit_random(test_rng *rng, double w[3])
{
    double z = 2 * test_rng_next(rng) - 1, ph = 2 * PI * test_rng_next(rng);
    w[0] = sqrt(1 - z * z) * cos(ph);
    w[1] = sqrt(1 - z * z) * sin(ph);
    w[2] = z;
}

/* At scale s: a sphere of radius s away from the origin and two parallel
 * squares 1e-4 s apart. Rays leaving the sphere outwards from many hit
 * points never hit it again; rays entering it from the inside side hit
 * its far side, not the triangle they left; a shadow ray from the lower
 * square's top towards a light above is blocked by the upper square. */
static void test_offsets_at_scale(double s)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material *m = lambert(0.5, 0.0);
    int mi;
    CHECK_STATUS(sunlit_scene_add_material(scene, m, &mi), SUNLIT_OK);
    int sphere = add_sphere(scene, 1.0f, 32, 64, 0);
    int square = add_square(scene, 1.0f, NULL, 0);
    double x[16];
    const double c[3] = {3.1 * s, -2.3 * s, 1.7 * s};
    translate_scale(x, s, c[0], c[1], c[2]);
    int a, lower, upper;
    CHECK_STATUS(sunlit_scene_add_instance(scene, sphere, x, &a), SUNLIT_OK);
    double gap = 1e-4 * s;
    translate_scale(x, 2 * s, -4.7 * s, 5.3 * s, -0.9 * s);
    CHECK_STATUS(sunlit_scene_add_instance(scene, square, x, &lower), SUNLIT_OK);
    x[11] += gap;
    CHECK_STATUS(sunlit_scene_add_instance(scene, square, x, &upper), SUNLIT_OK);
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);

    test_rng rng = {777};
    int self_out = 0, self_in = 0, leaks = 0, misses = 0;
    const int n = 4000;
    for (int k = 0; k < n; ++k) {
        double w[3];
        unit_random(&rng, w);
        float o[3], dir[3];
        for (int q = 0; q < 3; ++q) {
            o[q] = (float)(c[q] + 3 * s * w[q]);
            dir[q] = (float)-w[q];
        }
        sunlit__hit hit;
        if (!sunlit__scene_intersect(scene, o, dir, 0, 1e30f, &hit) || hit.instance_id != a) {
            ++misses;
            continue;
        }
        /* leave outwards in a random direction of the outer hemisphere */
        double v[3];
        unit_random(&rng, v);
        double side = v[0] * hit.geometric_normal[0] + v[1] * hit.geometric_normal[1] +
                      v[2] * hit.geometric_normal[2];
        float out_dir[3], origin[3];
        for (int q = 0; q < 3; ++q)
            out_dir[q] = (float)(side >= 0 ? v[q] : -v[q]);
        sunlit__offset_ray_origin(hit.position, hit.geometric_normal, out_dir, origin);
        sunlit__hit again;
        if (sunlit__scene_intersect(scene, origin, out_dir, 0, 1e30f, &again) &&
            again.instance_id == a)
            ++self_out;
        /* and inwards */
        float in_dir[3] = {-out_dir[0], -out_dir[1], -out_dir[2]};
        sunlit__offset_ray_origin(hit.position, hit.geometric_normal, in_dir, origin);
        if (!sunlit__scene_intersect(scene, origin, in_dir, 0, 1e30f, &again) ||
            again.triangle == hit.triangle)
            ++self_in;
    }
    /* the gap */
    for (int k = 0; k < n; ++k) {
        float o[3] = {(float)((-4.7 + 3.8 * (test_rng_next(&rng) - 0.5)) * s),
                      (float)((5.3 + 3.8 * (test_rng_next(&rng) - 0.5)) * s), (float)(10 * s)};
        const float down[3] = {0, 0, -1};
        sunlit__hit hit;
        CHECK(sunlit__scene_intersect(scene, o, down, 0, 1e30f, &hit));
        /* go past the upper square: start below it, hit the lower one */
        float below[3] = {o[0], o[1], (float)(-0.9 * s + 0.5 * gap)};
        if (!sunlit__scene_intersect(scene, below, down, 0, 1e30f, &hit) ||
            hit.instance_id != lower) {
            ++misses;
            continue;
        }
        double v[3];
        unit_random(&rng, v);
        float up[3] = {(float)(0.3 * v[0]), (float)(0.3 * v[1]), 1.0f};
        float l = sqrtf(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
        for (int q = 0; q < 3; ++q)
            up[q] /= l;
        float origin[3];
        sunlit__offset_ray_origin(hit.position, hit.geometric_normal, up, origin);
        /* a light far above: the upper square must block it (the ray
         * stays inside the squares' extent for most points) */
        sunlit__hit blocker;
        int blocked = sunlit__scene_intersect(scene, origin, up, 0, 1e30f, &blocker);
        float reach[3];
        float t_top = (float)(gap * 1.2f / up[2]);
        for (int q = 0; q < 2; ++q)
            reach[q] = origin[q] + t_top * up[q];
        int inside = fabs(reach[0] / s + 4.7) < 2 && fabs(reach[1] / s - 5.3) < 2;
        if (inside && (!blocked || blocker.instance_id != upper))
            ++leaks;
        if (inside && !sunlit__scene_occluded(scene, origin, up, 0, 1e30f))
            ++leaks;
    }
    if (self_out || self_in || leaks || misses)
        fprintf(stderr, "scale %g: %d outward self-hits, %d inward self-hits, %d leaks, %d "
                        "misses\n", s, self_out, self_in, leaks, misses);
    CHECK(self_out == 0);
    CHECK(self_in == 0);
    CHECK(leaks == 0);
    CHECK(misses == 0);
    sunlit_material_release(m);
    sunlit_scene_destroy(scene);
}

/* ---- lights ----------------------------------------------------------------------- */

static int add_lamp(sunlit_scene *scene, sunlit_lamp_type type, const double m[16], double power,
                    double radius, double size_x, double size_y)
{
    sunlit_lamp_params p;
    sunlit_lamp_params_init(&p);
    p.type = type;
    memcpy(p.lamp_to_world, m, sizeof p.lamp_to_world);
    p.power = power;
    p.radius = radius;
    p.size_x = size_x;
    p.size_y = size_y;
    int id = -1;
    CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_OK);
    return id;
}

/* Irradiance at p on a plane facing +z, by next-event estimation with n
 * samples; *sigma its standard error. */
/* The local emitters' selection the sampling checks use: the light tree
 * (1) or power alone (0); main runs them under both. */
static int selection = 1;

static double irradiance(const sunlit_scene *scene, const float p[3], int n, double *sigma)
{
    test_rng rng = {4242};
    double sum = 0, sum2 = 0;
    for (int k = 0; k < n; ++k) {
        sunlit__local_light_sample ls;
        double e = 0;
        if (sunlit__scene_sample_local_light(scene, p, NULL, selection, (float)test_rng_next(&rng),
                                             (float)test_rng_next(&rng),
                                             (float)test_rng_next(&rng), &ls))
            e = ls.weight[1] * fmax(0.0, ls.direction[2]);
        sum += e;
        sum2 += e * e;
    }
    double mean = sum / n;
    *sigma = sqrt(fmax(0.0, sum2 / n - mean * mean) / n);
    return mean;
}

static void test_lamp_irradiance(void)
{
    /* A point lamp of power P (white): I = P / (4 pi), E = I / d^2 exactly. */
    double up5[16];
    translate_scale(up5, 1.0, 0, 0, 5);
    const float origin[3] = {0, 0, 0};
    double sigma;
    {
        sunlit_scene *scene = NULL;
        CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
        add_lamp(scene, SUNLIT_LAMP_POINT, up5, 100.0, 0.0, 1, 1);
        CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
        CHECK(sunlit__scene_has_local_lights(scene));
        double e = irradiance(scene, origin, 100, &sigma);
        CHECK_REL(e, 100.0 / (4 * PI) / 25.0, 1e-5);
        sunlit__local_light_sample ls;
        CHECK(sunlit__scene_sample_local_light(scene, origin, NULL, selection, 0.5f, 0.5f, 0.5f, &ls));
        CHECK(ls.pdf_w == 0.0f);
        CHECK_NEAR(ls.distance, 5.0, 1e-5);
        sunlit_scene_destroy(scene);
    }
    /* A sphere lamp of radius 1: the same I / d^2 (a uniform sphere acts as
     * a point outside it), by sampling its cone. */
    {
        sunlit_scene *scene = NULL;
        CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
        add_lamp(scene, SUNLIT_LAMP_POINT, up5, 100.0, 1.0, 1, 1);
        CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
        double e = irradiance(scene, origin, 200000, &sigma);
        CHECK_NEAR(e, 100.0 / (4 * PI) / 25.0, 4 * sigma + 1e-6);
        sunlit_scene_destroy(scene);
    }
    /* A disk lamp of radius r facing the point at distance d: Cycles'
     * radiance L = P / (4 A), irradiance E = L pi r^2 / (r^2 + d^2). */
    {
        double facing[16];
        translate_scale(facing, 1.0, 0, 0, 2); /* emits towards -z: down */
        sunlit_scene *scene = NULL;
        CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
        double r = 1.5, d = 2.0, power = 50.0;
        add_lamp(scene, SUNLIT_LAMP_AREA_DISK, facing, power, 0, 2 * r, 2 * r);
        CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
        double L = power / (4 * PI * r * r);
        double e = irradiance(scene, origin, 200000, &sigma);
        CHECK_NEAR(e, L * PI * r * r / (r * r + d * d), 4 * sigma);
        CHECK(sigma < 0.01 * e);
        /* behind the lamp: nothing */
        const float above[3] = {0, 0, 3};
        CHECK(irradiance(scene, above, 100, &sigma) == 0.0);
        sunlit_scene_destroy(scene);
    }
    /* A rectangle a x b (half sides) facing the point on its axis:
     * E = 2 L [X / sqrt(1 + X^2) atan(Y / sqrt(1 + X^2)) + (X <-> Y)],
     * X = a / d, Y = b / d (the parallel-rectangle form factor, Howell's
     * catalogue C-11, over four quadrants). */
    {
        double facing[16];
        translate_scale(facing, 1.0, 0, 0, 1.5);
        sunlit_scene *scene = NULL;
        CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
        double a = 1.0, b = 0.5, d = 1.5, power = 20.0;
        add_lamp(scene, SUNLIT_LAMP_AREA_RECTANGLE, facing, power, 0, 2 * a, 2 * b);
        CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
        double L = power / (4 * (2 * a) * (2 * b));
        double X = a / d, Y = b / d;
        double expect = 2 * L *
                        (X / sqrt(1 + X * X) * atan(Y / sqrt(1 + X * X)) +
                         Y / sqrt(1 + Y * Y) * atan(X / sqrt(1 + Y * Y)));
        double e = irradiance(scene, origin, 200000, &sigma);
        CHECK_NEAR(e, expect, 4 * sigma);
        sunlit_scene_destroy(scene);
    }
}

/* A scene with a sphere lamp, a disk lamp, a spot and an emissive square:
 * (an emissive square, and a two-sided one seen from its back)
 * every sample's pdf_w equals the density the hit-side functions give for
 * its direction, its weight equals radiance / pdf_w, and the sampled
 * directions pass a chi-square test against that density. */
static double hit_pdf(const sunlit_scene *scene, const float p[3], const float dir[3],
                      float radiance[3])
{
    float t_lamp = 1e30f, rgb[3] = {0, 0, 0}, pdf = 0;
    int group;
    int lamp = sunlit__scene_intersect_lamps(scene, p, dir, 1e30f, SUNLIT__RAY_KIND_ANY, p,
                                             NULL, selection, &t_lamp, rgb, &pdf, &group);
    sunlit__hit hit;
    int geo = sunlit__scene_intersect(scene, p, dir, 0, 1e30f, &hit);
    if (geo && (!lamp || hit.t < t_lamp)) {
        if (hit.emissive_index == SUNLIT__NOT_EMISSIVE)
            return 0.0;
        float wo[3] = {0, 0, (hit.geometric_normal[0] * -dir[0] +
                              hit.geometric_normal[1] * -dir[1] +
                              hit.geometric_normal[2] * -dir[2]) > 0 ? 1.0f : -1.0f};
        if (radiance)
            sunlit__material_emission(hit.material, wo, radiance);
        return sunlit__scene_emissive_pdf(scene, p, NULL, selection, dir, &hit);
    }
    if (radiance)
        memcpy(radiance, rgb, sizeof rgb);
    return lamp ? pdf : 0.0;
}

static void test_local_light_pdfs(void)
{
    sunlit_scene *scene = NULL;
    CHECK_STATUS(sunlit_scene_create(NULL, &scene), SUNLIT_OK);
    sunlit_material *glow = lambert(0.0, 3.0);
    int mi;
    CHECK_STATUS(sunlit_scene_add_material(scene, glow, &mi), SUNLIT_OK);
    int square = add_square(scene, 1.0f, NULL, 0);
    double x[16];
    translate_scale(x, 1.0, 3, 0, 0);
    /* rotate so the front (+z) faces -x, towards the origin */
    memset(x, 0, sizeof x);
    x[2] = 1, x[3] = 3;  /* object z -> world x... rows: world = M obj */
    x[4] = 0, x[5] = 1;  /* y -> y */
    x[8] = -1;           /* object x -> world -z */
    x[15] = 1;
    /* M = [[0,0,1],[0,1,0],[-1,0,0]]: object +z -> world +x; flip it */
    x[2] = -1, x[8] = 1; /* object +z -> world -x, det = +1 */
    int inst;
    CHECK_STATUS(sunlit_scene_add_instance(scene, square, x, &inst), SUNLIT_OK);
    /* A two-sided emitter 3 m along +y whose front faces away (+y): p
     * sees its back, which emits too. */
    sunlit_material_params two;
    sunlit_material_params_init(&two);
    two.type = SUNLIT_MATERIAL_EMISSION;
    two.emission_rgb[0] = two.emission_rgb[1] = two.emission_rgb[2] = 2.0;
    two.emission_two_sided = 1;
    sunlit_material *glow2 = NULL;
    CHECK_STATUS(sunlit_material_create(&two, &glow2), SUNLIT_OK);
    int mi2;
    CHECK_STATUS(sunlit_scene_add_material(scene, glow2, &mi2), SUNLIT_OK);
    int square2 = add_square(scene, 0.8f, NULL, (uint32_t)mi2);
    {
        /* object z -> world +y (rows: world = M obj), det +1. */
        const double y[16] = {1, 0, 0, 0, 0, 0, 1, 3, 0, -1, 0, 0, 0, 0, 0, 1};
        int inst2;
        CHECK_STATUS(sunlit_scene_add_instance(scene, square2, y, &inst2), SUNLIT_OK);
    }
    double m[16];
    translate_scale(m, 1.0, 0, 0, 3);
    add_lamp(scene, SUNLIT_LAMP_POINT, m, 200.0, 1.0, 1, 1);
    translate_scale(m, 1.0, 0, 0, -2);
    m[5] = -1, m[10] = -1; /* lamp -z -> world +z: emits upwards towards the origin */
    add_lamp(scene, SUNLIT_LAMP_AREA_DISK, m, 30.0, 0, 2, 2);
    translate_scale(m, 1.0, -3, 0, 0);
    /* a spot at -x pointing its -z towards +x: lamp z -> world -x */
    memset(m, 0, sizeof m);
    m[2] = -1, m[3] = -3, m[5] = 1, m[8] = 1, m[15] = 1;
    {
        sunlit_lamp_params p;
        sunlit_lamp_params_init(&p);
        p.type = SUNLIT_LAMP_SPOT;
        memcpy(p.lamp_to_world, m, sizeof m);
        p.power = 500;
        p.radius = 0.8;
        p.spot_size_deg = 60;
        p.spot_blend = 0.5;
        int id;
        CHECK_STATUS(sunlit_scene_add_lamp(scene, &p, &id), SUNLIT_OK);
    }
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_OK);
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    CHECK_STATUS(sunlit_scene_get_info(scene, &info), SUNLIT_OK);
    CHECK(info.emissive_triangle_count == 4);

    const float p[3] = {0.1f, 0.05f, 0.0f};
    enum { ZB = 24, PB = 48 };
    static double observed[ZB * PB], expected[ZB * PB];
    memset(observed, 0, sizeof observed);
    test_rng rng = {99};
    const int n = 200000;
    int bad_pdf = 0, bad_weight = 0, drawn = 0;
    for (int k = 0; k < n; ++k) {
        sunlit__local_light_sample ls;
        if (!sunlit__scene_sample_local_light(scene, p, NULL, selection, (float)test_rng_next(&rng),
                                              (float)test_rng_next(&rng),
                                              (float)test_rng_next(&rng), &ls))
            continue;
        ++drawn;
        float rgb[3];
        double pdf = hit_pdf(scene, p, ls.direction, rgb);
        if (!(fabs(pdf - ls.pdf_w) <= 2e-3 * ls.pdf_w))
            ++bad_pdf;
        if (!(fabs(ls.weight[1] * ls.pdf_w - rgb[1]) <= 2e-3 * rgb[1] + 1e-6))
            ++bad_weight;
        double z = ls.direction[2], ph = atan2(ls.direction[1], ls.direction[0]);
        int zi = (int)((z + 1) / 2 * ZB), pi_ = (int)((ph + PI) / (2 * PI) * PB);
        zi = zi < 0 ? 0 : zi >= ZB ? ZB - 1 : zi;
        pi_ = pi_ < 0 ? 0 : pi_ >= PB ? PB - 1 : pi_;
        observed[zi * PB + pi_] += 1;
    }
    if (bad_pdf || bad_weight)
        fprintf(stderr, "local lights: %d pdf mismatches, %d weight mismatches of %d\n", bad_pdf,
                bad_weight, drawn);
    /* The spot's mask cuts its sphere's light: some samples are rejected
     * (weight 0), and the density counts them too. */
    CHECK(bad_pdf == 0);
    CHECK(bad_weight == 0);
    CHECK(drawn > n / 2);
    /* Expected counts: the density integrated over each cell (stratified
     * midpoints, 40 x 40 per cell; the cells' solid angles are equal,
     * 4 pi / (ZB PB), by Archimedes), times all draws. Rejected samples
     * were never binned, but their density is part of the integral: scale
     * to the draws that were kept. */
    double total = 0;
    const int sub = 40;
    for (int zi = 0; zi < ZB; ++zi)
        for (int pj = 0; pj < PB; ++pj) {
            double acc = 0;
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    double z = -1 + 2 * (zi + (a + 0.5) / sub) / ZB;
                    double ph = -PI + 2 * PI * (pj + (b + 0.5) / sub) / PB;
                    double r = sqrt(fmax(0, 1 - z * z));
                    float dir[3] = {(float)(r * cos(ph)), (float)(r * sin(ph)), (float)z};
                    float rgb[3];
                    double pdf = hit_pdf(scene, p, dir, rgb);
                    /* only directions that carry light are ever kept */
                    if (rgb[0] > 0 || rgb[1] > 0 || rgb[2] > 0)
                        acc += pdf;
                }
            expected[zi * PB + pj] = acc / (sub * sub) * (4 * PI / (ZB * PB));
            total += expected[zi * PB + pj];
        }
    for (int k = 0; k < ZB * PB; ++k)
        expected[k] *= drawn / total;
    int dof;
    double pvalue = test_chi2_pvalue(observed, expected, ZB * PB, &dof);
    if (pvalue < 1e-3)
        fprintf(stderr, "local lights chi-square: p = %g (dof %d), kept fraction of the density "
                        "%g\n", pvalue, dof, total);
    CHECK(pvalue >= 1e-3);
    /* the kept fraction of the density is the fraction of draws kept */
    CHECK_NEAR(total, (double)drawn / n, 0.01);
    sunlit_material_release(glow);
    sunlit_material_release(glow2);
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_basic_hit();
    test_mirrored_instances();
    test_shading_normals();
    test_offsets_at_scale(1e-3);
    test_offsets_at_scale(1.0);
    test_offsets_at_scale(1e4);
    for (selection = 0; selection <= 1; ++selection) {
        test_lamp_irradiance();
        test_local_light_pdfs();
    }
    printf("test_scene_fast: %d checks, %d failed\n", check_count, check_failures);
    return check_failures != 0;
}
