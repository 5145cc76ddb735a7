/*
 * test_terminator.c — white-box tests of the shadow terminator remedies
 * (scene/terminator.c): Hanika's lift of shadow-ray origins onto the
 * smooth surface of the vertex normals (zero on flat triangles, bounded by
 * the triangle, safe on degenerate and non-finite input), the blend that
 * limits it to grazing rays, Cycles' shading offset factor, the
 * per-instance API, and on a low-poly sphere the point of it all: shadow
 * rays that the neighbouring triangles block from the flat surface pass
 * from the lifted one.
 */
#include "check.h"
#include "scene/scene.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static float length3(const float v[3])
{
    return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static float dist3(const float a[3], const float b[3])
{
    float d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return length3(d);
}

static float longest_edge(const float v[3][3])
{
    return fmaxf(dist3(v[0], v[1]), fmaxf(dist3(v[1], v[2]), dist3(v[2], v[0])));
}

/* A reproducible uniform number in [0, 1) (a 64-bit LCG, Knuth's MMIX
 * constants). */
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;
static float uniform(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (float)(rng_state >> 40) * 0x1p-24f;
}

static void random_unit(float n[3])
{
    float z = 2.0f * uniform() - 1.0f, phi = 2.0f * (float)PI * uniform();
    float r = sqrtf(fmaxf(0.0f, 1.0f - z * z));
    n[0] = r * cosf(phi);
    n[1] = r * sinf(phi);
    n[2] = z;
}

static void face_normal(const float v[3][3], float n[3])
{
    float e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = v[1][k] - v[0][k];
        e2[k] = v[2][k] - v[0][k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    float l = length3(n);
    for (int k = 0; k < 3; ++k)
        n[k] /= l;
}

/* ---- the lift on its own ------------------------------------------------------ */

/* Vertex normals equal to the face normal describe the flat triangle: no
 * lift anywhere, on either side. */
static void test_flat_normals_give_no_lift(void)
{
    for (int trial = 0; trial < 200; ++trial) {
        float v[3][3], n[3][3], ng[3];
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                v[i][k] = 10.0f * uniform() - 5.0f;
        face_normal(v, ng);
        for (int i = 0; i < 3; ++i)
            memcpy(n[i], ng, sizeof ng);
        float b1 = uniform(), b2 = uniform() * (1.0f - b1), out[3];
        float tolerance = 1e-5f * longest_edge(v);
        for (int side = 0; side < 2; ++side) {
            sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, b1, b2, side,
                                        out);
            CHECK(length3(out) <= tolerance);
        }
    }
}

/* A triangle of a UV sphere (normals = positions): the lift is outward,
 * zero at the vertices, and of the size of the gap between the flat
 * triangle and the sphere. It overshoots the sphere a little (the
 * quadratic patch bulges more than a circle; measured 0.045 of the radius
 * at most on this triangle, whose sagitta at the centre is 0.057): the
 * lifted point stays within the sphere grown by that sagitta. */
static void test_sphere_triangle(void)
{
    /* Rings at 60 and 90 degrees from the pole, segments of 30 degrees:
     * a 12 x 6 sphere's triangle next to the equator. */
    const double th0 = PI / 3, th1 = PI / 2, ph0 = 0.0, ph1 = PI / 6;
    const double a[3][2] = {{th0, ph0}, {th1, ph0}, {th0, ph1}};
    float v[3][3], n[3][3];
    for (int i = 0; i < 3; ++i) {
        n[i][0] = (float)(sin(a[i][0]) * cos(a[i][1]));
        n[i][1] = (float)(sin(a[i][0]) * sin(a[i][1]));
        n[i][2] = (float)cos(a[i][0]);
        memcpy(v[i], n[i], sizeof n[i]);
    }
    float out[3];
    const float corners[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    for (int c = 0; c < 3; ++c) {
        sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, corners[c][0],
                                    corners[c][1], 1, out);
        CHECK(length3(out) <= 1e-6f);
    }
    float centroid[3];
    for (int k = 0; k < 3; ++k)
        centroid[k] = (v[0][k] + v[1][k] + v[2][k]) / 3.0f;
    float sagitta = 1.0f - length3(centroid);
    float largest = 0.0f;
    for (int trial = 0; trial < 500; ++trial) {
        float b1 = uniform(), b2 = uniform() * (1.0f - b1), b0 = 1.0f - b1 - b2;
        sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, b1, b2, 1, out);
        float p[3], q[3];
        for (int k = 0; k < 3; ++k) {
            p[k] = b0 * v[0][k] + b1 * v[1][k] + b2 * v[2][k];
            q[k] = p[k] + out[k];
        }
        /* Outward (the sphere's normal at p is p / |p|), and not past it. */
        CHECK(out[0] * p[0] + out[1] * p[1] + out[2] * p[2] >= 0.0f);
        CHECK(length3(q) <= 1.0f + sagitta);
        CHECK(length3(q) >= length3(p) - 1e-6f);
        largest = fmaxf(largest, length3(out));
    }
    /* At the centre the lift closes the gap to the sphere (0.077 for a
     * sagitta of 0.057). */
    CHECK(largest <= 2.0f * sagitta);
    sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, 1.0f / 3, 1.0f / 3, 1,
                                out);
    CHECK(length3(out) >= sagitta && length3(out) <= 2.0f * sagitta);
}

/* Any triangle, any unit normals, either side: never longer than twice the
 * longest edge (the envelope's bound), always finite. */
static void test_lift_bounded_by_triangle(void)
{
    for (int trial = 0; trial < 2000; ++trial) {
        float v[3][3], n[3][3];
        float scale = powf(10.0f, 8.0f * uniform() - 4.0f);
        for (int i = 0; i < 3; ++i) {
            for (int k = 0; k < 3; ++k)
                v[i][k] = scale * (2.0f * uniform() - 1.0f);
            random_unit(n[i]);
        }
        float b1 = uniform(), b2 = uniform() * (1.0f - b1), out[3];
        sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, b1, b2,
                                    trial & 1, out);
        CHECK(isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2]));
        CHECK(length3(out) <= 2.0f * longest_edge(v) * (1.0f + 1e-5f));
    }
}

/* Degenerate triangles (a point, a segment) and non-finite input. */
static void test_lift_degenerate_and_nan(void)
{
    float v[3][3] = {{1, 2, 3}, {1, 2, 3}, {1, 2, 3}};
    float n[3][3] = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
    float out[3];
    sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, 0.3f, 0.3f, 1, out);
    CHECK(length3(out) == 0.0f);
    float seg[3][3] = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    sunlit__smooth_surface_lift((const float(*)[3])seg, (const float(*)[3])n, 0.3f, 0.3f, 1,
                                out);
    CHECK(isfinite(length3(out)) && length3(out) <= 2.0f * 2.0f);
    sunlit__smooth_surface_lift((const float(*)[3])seg, (const float(*)[3])n, 0.3f, 0.3f, 0,
                                out);
    CHECK(isfinite(length3(out)) && length3(out) <= 2.0f * 2.0f);

    float tri[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    float bad[3][3] = {{0, 0, 1}, {NAN, 0, 1}, {0, 0, 1}};
    sunlit__smooth_surface_lift((const float(*)[3])tri, (const float(*)[3])bad, 0.3f, 0.3f, 1,
                                out);
    CHECK(out[0] == 0.0f && out[1] == 0.0f && out[2] == 0.0f);
    float inf[3][3] = {{0, 0, 1}, {0, INFINITY, 1}, {0, 0, 1}};
    sunlit__smooth_surface_lift((const float(*)[3])tri, (const float(*)[3])inf, 0.3f, 0.3f, 0,
                                out);
    CHECK(out[0] == 0.0f && out[1] == 0.0f && out[2] == 0.0f);
    sunlit__smooth_surface_lift((const float(*)[3])tri, (const float(*)[3])n, NAN, 0.3f, 1, out);
    CHECK(out[0] == 0.0f && out[1] == 0.0f && out[2] == 0.0f);
}

/* ---- the blend and the shading factor ----------------------------------------- */

static void test_blend(void)
{
    const float c = 0.1f;
    CHECK(sunlit__terminator_blend(0.5f, 0.5f, 0.0f) == 0.0f);  /* off */
    CHECK(sunlit__terminator_blend(0.5f, 0.5f, -1.0f) == 0.0f);
    CHECK(sunlit__terminator_blend(0.5f, 0.5f, NAN) == 0.0f);
    CHECK(sunlit__terminator_blend(NAN, 0.5f, c) == 0.0f);
    CHECK(sunlit__terminator_blend(0.5f, NAN, c) == 0.0f);
    CHECK(sunlit__terminator_blend(1.0f, 1.0f, c) == 0.0f);    /* light overhead */
    CHECK(sunlit__terminator_blend(0.5f, 0.2f, c) == 0.0f);    /* well lit */
    CHECK(sunlit__terminator_blend(0.5f, 0.0f, c) == 1.0f);    /* face grazing */
    CHECK(sunlit__terminator_blend(0.5f, -0.3f, c) == 1.0f);   /* face turned away */
    CHECK(sunlit__terminator_blend(0.02f, 0.01f, c) == 1.0f);  /* both grazing */
    CHECK_NEAR(sunlit__terminator_blend(0.5f, 0.05f, c), 0.5, 1e-6); /* the ramp */
    CHECK_NEAR(sunlit__terminator_blend(0.05f, 0.1f, c), 0.5, 1e-6);
    /* Continuous across cos_s = c. */
    CHECK_NEAR(sunlit__terminator_blend(c * 0.99999f, 0.05f, c),
               sunlit__terminator_blend(c * 1.00001f, 0.05f, c), 1e-3);
    /* The full range of the property (5.0 allows any value >= 0). */
    CHECK(sunlit__terminator_blend(0.9f, 0.9f, 1e6f) == 1.0f);
}

static void test_shading_offset_factor(void)
{
    CHECK(sunlit__shading_offset_factor(0.3f, 1.0f) == 1.0f);
    CHECK(sunlit__shading_offset_factor(0.3f, 0.5f) == 1.0f);
    CHECK(sunlit__shading_offset_factor(0.3f, -2.0f) == 1.0f);
    CHECK(sunlit__shading_offset_factor(0.3f, INFINITY) == 1.0f);
    CHECK(sunlit__shading_offset_factor(0.3f, NAN) == 1.0f);
    /* m = 2 (offset 1): 30 degrees becomes 60, 45 degrees is black. */
    CHECK_NEAR(sunlit__shading_offset_factor((float)cos(PI / 6), 2.0f),
               cos(PI / 3) / cos(PI / 6), 1e-5);
    CHECK_NEAR(sunlit__shading_offset_factor((float)cos(PI / 4) - 1e-4f, 2.0f), 0.0, 1e-3);
    CHECK(sunlit__shading_offset_factor(0.5f, 2.0f) == 0.0f);  /* 60 degrees */
    CHECK_NEAR(sunlit__shading_offset_factor(1.0f, 2.0f), 1.0, 1e-6); /* at the normal */
    CHECK(sunlit__shading_offset_factor(1.5f, 2.0f) == 1.0f);  /* clamped to 1 */
    CHECK(sunlit__shading_offset_factor(0.0f, 1.5f) == 0.0f);  /* no 0 / 0 */
    CHECK(sunlit__shading_offset_factor(-0.2f, 1.5f) == 0.0f);
    CHECK(sunlit__shading_offset_factor(NAN, 1.5f) == 0.0f);
    /* Never more than 1 (the shift only darkens), monotone in m. */
    for (int i = 1; i <= 100; ++i) {
        float c = i / 100.0f;
        float f1 = sunlit__shading_offset_factor(c, 1.2f), f2 = sunlit__shading_offset_factor(c, 1.6f);
        CHECK(f1 <= 1.0f + 1e-6f && f2 <= f1 + 1e-6f && f2 >= 0.0f);
    }
}

/* ---- scenes ---------------------------------------------------------------------- */

static sunlit_material *lambert(void)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 0.5;
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(&p, &m));
    return m;
}

/* A UV sphere of unit radius, outward CCW, with per-vertex normals or
 * without (flat). */
static int add_sphere(sunlit_scene *scene, int rings, int segments, int smooth)
{
    int vc = (rings + 1) * (segments + 1), tc = 2 * rings * segments;
    float *pos = malloc(sizeof(float) * 3 * vc);
    uint32_t *idx = malloc(sizeof(uint32_t) * 3 * tc);
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segments; ++j) {
            double th = PI * i / rings, ph = 2 * PI * j / segments;
            int v = i * (segments + 1) + j;
            pos[3 * v] = (float)(sin(th) * cos(ph));
            pos[3 * v + 1] = (float)(sin(th) * sin(ph));
            pos[3 * v + 2] = (float)cos(th);
        }
    int t = 0;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            uint32_t a = i * (segments + 1) + j, b = a + segments + 1;
            idx[3 * t] = a, idx[3 * t + 1] = b, idx[3 * t + 2] = a + 1, ++t;
            idx[3 * t] = a + 1, idx[3 * t + 1] = b, idx[3 * t + 2] = b + 1, ++t;
        }
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = vc;
    p.positions = pos;
    p.triangle_count = tc;
    p.indices = idx;
    if (smooth) {
        p.normal_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
        p.normals = pos; /* unit sphere: the normal is the position */
    }
    int id = -1;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &id));
    free(pos);
    free(idx);
    return id;
}

static void scaled(double m[16], double s)
{
    memset(m, 0, 16 * sizeof(double));
    m[0] = m[5] = m[10] = s;
    m[15] = 1;
}

/* Rays from a grid of points towards the sphere; for every hit whose
 * shading normal faces the light L (cos > 0.02, so the shading calls it
 * lit), whether the shadow ray from the default origin, and from the
 * terminator origin, is blocked. */
static void count_blocked(const sunlit_scene *scene, const float light[3], int *lit,
                          int *blocked_flat, int *blocked_lifted, float *largest_move)
{
    *lit = *blocked_flat = *blocked_lifted = 0;
    *largest_move = 0.0f;
    const int n = 120;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            /* Camera on +x looking at the sphere, so its terminator
             * (light along +y, grazing) is in view. */
            float o[3] = {5.0f, 2.4f * (i + 0.5f) / n - 1.2f, 2.4f * (j + 0.5f) / n - 1.2f};
            const float d[3] = {-1.0f, 0.0f, 0.0f};
            sunlit__hit hit;
            if (sunlit__scene_intersect(scene, o, d, 0.0f, INFINITY, &hit) != 1)
                continue;
            const float *ns = hit.shading_normal;
            if (!(ns[0] * light[0] + ns[1] * light[1] + ns[2] * light[2] > 0.02f))
                continue;
            ++*lit;
            float flat[3], lifted[3];
            sunlit__offset_ray_origin(hit.position, hit.geometric_normal, light, flat);
            sunlit__shadow_ray_origin(&hit, light, lifted);
            *largest_move = fmaxf(*largest_move, dist3(flat, lifted));
            *blocked_flat += sunlit__scene_occluded(scene, flat, light, 0.0f, INFINITY);
            *blocked_lifted += sunlit__scene_occluded(scene, lifted, light, 0.0f, INFINITY);
        }
}

static void test_sphere_terminator(void)
{
    /* A light a little past the sphere's side: the band of shading-lit
     * points the flat triangles shadow is along the terminator. */
    float light[3] = {0.0f, 1.0f, 0.25f};
    float l = length3(light);
    for (int k = 0; k < 3; ++k)
        light[k] /= l;
    for (int smooth = 0; smooth < 2; ++smooth) {
        for (int scale = 1; scale <= 4; scale *= 4) {
            sunlit_scene *scene = NULL;
            CHECK_OK(sunlit_scene_create(NULL, &scene));
            sunlit_material *m = lambert();
            int mi, inst;
            CHECK_OK(sunlit_scene_add_material(scene, m, &mi));
            sunlit_material_release(m);
            double x[16];
            scaled(x, scale);
            CHECK_OK(sunlit_scene_add_instance(scene, add_sphere(scene, 6, 12, smooth), x,
                                               &inst));
            /* Off (the library's default): the origins are today's. */
            CHECK_OK(sunlit_scene_commit(scene));
            int lit, flat, lifted;
            float moved;
            count_blocked(scene, light, &lit, &flat, &lifted, &moved);
            CHECK(lit > 1000);
            CHECK(moved == 0.0f && lifted == flat);
            if (smooth)
                CHECK(flat > 50); /* the artefact exists */

            /* Staged, then live at commit. */
            CHECK_OK(sunlit_scene_set_instance_shadow_terminator(scene, inst, 0.1, 0.0));
            CHECK_OK(sunlit_scene_commit(scene));
            count_blocked(scene, light, &lit, &flat, &lifted, &moved);
            if (!smooth) {
                /* No vertex normals, no lift. */
                CHECK(moved == 0.0f && lifted == flat);
            } else {
                /* Most of the wrongly shadowed points see the light from
                 * the lifted origin; the move stays within a triangle's
                 * size (edge 0.52 scene units x scale). */
                CHECK(lifted * 5 < flat);
                CHECK(moved > 0.0f && moved <= 2.0f * 0.52f * scale);
                printf("sphere x%d: %d lit points, %d shadowed from the flat surface, %d from "
                       "the lifted one; largest move %.4g\n",
                       scale, lit, flat, lifted, moved);
            }
            sunlit_scene_destroy(scene);
        }
    }
}

/* The scale of the lift follows the instance's transform (the offset is
 * computed in the object frame and carried to the world). */
static void test_lift_follows_transform(void)
{
    const float light[3] = {0.0f, 1.0f, 0.0f};
    float moves[2];
    for (int s = 0; s < 2; ++s) {
        sunlit_scene *scene = NULL;
        CHECK_OK(sunlit_scene_create(NULL, &scene));
        sunlit_material *m = lambert();
        int mi, inst;
        CHECK_OK(sunlit_scene_add_material(scene, m, &mi));
        sunlit_material_release(m);
        double x[16];
        scaled(x, s ? 3.0 : 1.0);
        CHECK_OK(sunlit_scene_add_instance(scene, add_sphere(scene, 6, 12, 1), x, &inst));
        CHECK_OK(sunlit_scene_set_instance_shadow_terminator(scene, inst, 1.0, 0.0));
        CHECK_OK(sunlit_scene_commit(scene));
        /* The same surface point (direction from the centre) at both
         * scales. */
        const float o[3] = {10.0f, 0.3f, 0.11f}, d[3] = {-1.0f, 0.0f, 0.0f};
        float oo[3];
        for (int k = 0; k < 3; ++k)
            oo[k] = o[k] * (s ? 3.0f : 1.0f);
        sunlit__hit hit;
        CHECK(sunlit__scene_intersect(scene, oo, d, 0.0f, INFINITY, &hit) == 1);
        float lifted[3];
        sunlit__shadow_ray_origin(&hit, light, lifted);
        moves[s] = dist3(lifted, hit.position);
        sunlit_scene_destroy(scene);
    }
    CHECK(moves[0] > 1e-4f);
    CHECK_REL(moves[1], 3.0 * moves[0], 1e-3);
}

static void test_api(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert();
    int mi, inst;
    CHECK_OK(sunlit_scene_add_material(scene, m, &mi));
    sunlit_material_release(m);
    double x[16];
    scaled(x, 1.0);
    CHECK_OK(sunlit_scene_add_instance(scene, add_sphere(scene, 6, 12, 1), x, &inst));
    CHECK_STATUS(sunlit_scene_set_instance_shadow_terminator(NULL, inst, 0.1, 0.0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_set_instance_shadow_terminator(scene, inst + 1, 0.1, 0.0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_set_instance_shadow_terminator(scene, -1, 0.1, 0.0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    const double bad[] = {-0.1, NAN, INFINITY, -INFINITY, 2e6};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        CHECK_STATUS(sunlit_scene_set_instance_shadow_terminator(scene, inst, bad[i], 0.0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "geometry_offset") != NULL);
        CHECK_STATUS(sunlit_scene_set_instance_shadow_terminator(scene, inst, 0.1, bad[i]),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
    }
    const float o[3] = {5.0f, 0.1f, 0.2f}, d[3] = {-1.0f, 0.0f, 0.0f};
    sunlit__hit hit;
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK(sunlit__scene_intersect(scene, o, d, 0.0f, INFINITY, &hit) == 1);
    CHECK(hit.shading_offset_multiplier == 1.0f); /* a new instance: none */
    /* Staged until commit; the multiplier is Cycles' 1 / (1 - s / 2). */
    CHECK_OK(sunlit_scene_set_instance_shadow_terminator(scene, inst, 0.1, 1.0));
    CHECK(sunlit__scene_intersect(scene, o, d, 0.0f, INFINITY, &hit) == 1);
    CHECK(hit.shading_offset_multiplier == 1.0f);
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK(sunlit__scene_intersect(scene, o, d, 0.0f, INFINITY, &hit) == 1);
    CHECK_NEAR(hit.shading_offset_multiplier, 2.0, 1e-6);
    CHECK_OK(sunlit_scene_set_instance_shadow_terminator(scene, inst, 0.1, 0.5));
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK(sunlit__scene_intersect(scene, o, d, 0.0f, INFINITY, &hit) == 1);
    CHECK_NEAR(hit.shading_offset_multiplier, 4.0 / 3.0, 1e-6);
    /* At 2 and beyond Cycles' multiplier is infinite or negative: no shift. */
    CHECK_OK(sunlit_scene_set_instance_shadow_terminator(scene, inst, 0.1, 3.0));
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK(sunlit__scene_intersect(scene, o, d, 0.0f, INFINITY, &hit) == 1);
    CHECK(!(hit.shading_offset_multiplier > 1.0f));
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_flat_normals_give_no_lift();
    test_sphere_triangle();
    test_lift_bounded_by_triangle();
    test_lift_degenerate_and_nan();
    test_blend();
    test_shading_offset_factor();
    test_sphere_terminator();
    test_lift_follows_transform();
    test_api();
    return check_report("test_terminator");
}
