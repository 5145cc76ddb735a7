/*
 * test_light_tree.c — the light tree that picks a local emitter for a
 * light sample (native/src/scene/light_tree.h; white-box), then a render of
 * a hundred lamps by it and by power alone.
 *
 * The tree, over 1000 emitters of every kind placed at random (point,
 * spot, area lamps, triangles; random powers, a tenth of them of zero
 * power), asked at random points with random receiver normals (and, for
 * half the samples, none):
 *   - at 200 random points the probabilities of all emitters sum to at
 *     most 1: less where a node's children both have importance 0 though
 *     the node has some (the bounds are conservative, not tight), which
 *     only emitters that cannot light the point lose, as in pbrt-v4's
 *     BVHLightSampler: every emitter with a point of its box from which
 *     the point lies within its cone (theta_o + theta_e) has a
 *     probability there (64 points of each box tried), unless its own
 *     importance is under 1e-6 of the root's: a share a float's 24 bits
 *     cannot draw (light_tree.h);
 *   - the probability a sample reports is bit for bit the one the
 *     MIS-side query gives that emitter at that point;
 *   - at 4 points, 200 000 samples' emitters pass a chi-square test
 *     against those probabilities (Pearson, cells under 5 pooled);
 *   - no emitter that can light a point has probability 0 there (each
 *     lamp sampled directly from the point: a sample with light means a
 *     probability > 0), and zero-power emitters have probability 0;
 *   - emitters whose centres coincide, one emitter, and no emitter;
 *   - rays: the closest lamp the tree's traversal finds is the one a loop
 *     over every lamp finds, for 20 000 random rays.
 * Lamps on a ray: every one, nearest first (two stacked lamps), and the
 * image of the pair equals the sum of each one's (within 4 standard
 * errors), which a ray that stopped at the first lamp it met would lose.
 * The render: a ground under a 10 x 10 grid of lamps (area, disk, sphere,
 * spot) and an emissive strip, no sky. The tree's image and the power
 * distribution's agree within their noise (both unbiased), and the tree's
 * pixel variance is under half of power's: most lamps are far from any
 * given ground point, and power alone spends its samples on them.
 */
#include "chi2.h"
#include "check.h"
#include "render_scene.h"

#include "scene/light_tree.h"
#include "scene/scene_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static float uniform(test_rng *rng, float lo, float hi)
{
    return lo + (hi - lo) * (float)test_rng_next(rng);
}

static void random_unit(test_rng *rng, float d[3])
{
    float z = uniform(rng, -1.0f, 1.0f), phi = uniform(rng, 0.0f, (float)(2.0 * PI));
    float r = sqrtf(fmaxf(0.0f, 1.0f - z * z));
    d[0] = r * cosf(phi);
    d[1] = r * sinf(phi);
    d[2] = z;
}

/* 1000 emitters in a 20 m cube: boxes from a point to 1 m, cones of every
 * kind, powers over six decades, a tenth at 0. */
static sunlit__light_bounds *random_emitters(int count, test_rng *rng)
{
    sunlit__light_bounds *l = calloc((size_t)count, sizeof *l);
    for (int k = 0; l && k < count; ++k) {
        float c[3], half = k % 5 == 0 ? 0.0f : uniform(rng, 0.0f, 0.5f);
        for (int i = 0; i < 3; ++i) {
            c[i] = uniform(rng, -10.0f, 10.0f);
            l[k].lo[i] = c[i] - half;
            l[k].hi[i] = c[i] + half;
        }
        random_unit(rng, l[k].axis);
        switch (k % 3) {
        case 0: /* omnidirectional */
            l[k].cos_theta_o = -1.0f;
            l[k].cos_theta_e = 0.0f;
            break;
        case 1: /* one-sided */
            l[k].cos_theta_o = 1.0f;
            l[k].cos_theta_e = 0.0f;
            break;
        default: /* a spot's cone */
            l[k].cos_theta_o = cosf(uniform(rng, 0.05f, 1.5f));
            l[k].cos_theta_e = 0.0f;
        }
        l[k].power = k % 10 == 7 ? 0.0f : powf(10.0f, uniform(rng, -3.0f, 3.0f));
        l[k].hittable = k % 2;
    }
    return l;
}

static void random_point(test_rng *rng, float p[3])
{
    for (int i = 0; i < 3; ++i)
        p[i] = uniform(rng, -12.0f, 12.0f);
}

/* The importance of an emitter's bounds as a node of its own. */
static float own_importance(const sunlit__light_bounds *l, const float p[3], const float n[3])
{
    sunlit__light_tree_node own;
    memset(&own, 0, sizeof own);
    memcpy(own.lo, l->lo, sizeof own.lo);
    memcpy(own.hi, l->hi, sizeof own.hi);
    memcpy(own.axis, l->axis, sizeof own.axis);
    own.cos_theta_o = l->cos_theta_o;
    own.cos_theta_e = l->cos_theta_e;
    own.power = l->power;
    return sunlit__light_tree_importance(&own, p, n);
}

/* Whether some of 64 points of the emitter's box (its corners, the rest
 * at random) sees p within its cone widened by theta_e, with a margin of
 * 1e-3 rad for rounding. */
static int can_light(const sunlit__light_bounds *l, const float p[3], test_rng *rng)
{
    double reach = acos(fmax(-1.0, fmin(1.0, l->cos_theta_o))) +
                   acos(fmax(-1.0, fmin(1.0, l->cos_theta_e))) - 1e-3;
    if (reach >= PI)
        return 1;
    for (int s = 0; s < 64; ++s) {
        double x[3], d[3], len = 0.0, along = 0.0;
        for (int i = 0; i < 3; ++i) {
            double t = s < 8 ? (double)(s >> i & 1) : test_rng_next(rng);
            x[i] = l->lo[i] + t * (l->hi[i] - l->lo[i]);
            d[i] = p[i] - x[i];
            len += d[i] * d[i];
            along += d[i] * l->axis[i];
        }
        if (len > 0.0 && along / sqrt(len) > cos(reach))
            return 1;
    }
    return 0;
}

static void check_sums(const sunlit__light_tree *tree, const sunlit__light_bounds *lights,
                       int count, test_rng *rng, int points, const char *name)
{
    int bad_sum = 0, bad_zero = 0, lit_points = 0, whole = 0, lost = 0;
    double least = 1.0;
    for (int n = 0; n < points; ++n) {
        float p[3], nrm[3];
        random_point(rng, p);
        random_unit(rng, nrm);
        double sum = 0.0;
        float root =
            tree->node_count ? sunlit__light_tree_importance(&tree->nodes[0], p, nrm) : 0.0f;
        for (int k = 0; k < count; ++k) {
            float pmf = sunlit__light_tree_pmf(tree, p, nrm, k);
            sum += pmf;
            if (!(lights[k].power > 0.0f) && pmf != 0.0f)
                ++bad_zero;
            if (lights[k].power > 0.0f && !(pmf > 0.0f) && can_light(&lights[k], p, rng) &&
                own_importance(&lights[k], p, nrm) > 1e-6f * root)
                ++lost;
        }
        if (sum == 0.0)
            continue; /* nothing can light p */
        ++lit_points;
        least = fmin(least, sum);
        whole += fabs(sum - 1.0) <= 1e-5;
        if (!(sum <= 1.0 + 1e-5))
            ++bad_sum;
    }
    printf("%s: at %d of %d points some emitter has a probability; they sum to 1 within 1e-5 "
           "at %d, the least sum %.4f; %d emitters that can light it (a share of 1e-6 or "
           "more) at probability 0\n",
           name, lit_points, points, whole, least, lost);
    CHECK(bad_sum == 0);
    CHECK(bad_zero == 0);
    CHECK(lit_points > 0);
    CHECK(lost == 0);
}

static void test_tree_probabilities(void)
{
    enum { COUNT = 1000 };
    test_rng rng = {2024};
    sunlit__light_bounds *lights = random_emitters(COUNT, &rng);
    CHECK(lights != NULL);
    if (!lights)
        return;
    sunlit__light_tree tree;
    CHECK_OK(sunlit__light_tree_build(&tree, lights, COUNT));
    int absent = 0, deepest = 0;
    for (int k = 0; k < COUNT; ++k) {
        if (tree.depth[k] == SUNLIT__LIGHT_TREE_ABSENT)
            ++absent;
        else if (tree.depth[k] > deepest)
            deepest = tree.depth[k];
    }
    printf("1000 emitters: %d nodes, %d left out (zero power), deepest leaf %d\n",
           tree.node_count, absent, deepest);
    CHECK(absent == COUNT / 10);
    CHECK(tree.node_count == 2 * (COUNT - absent) - 1);
    CHECK(deepest < 40);
    check_sums(&tree, lights, COUNT, &rng, 200, "1000 emitters");

    /* A sample's probability is the query's, bit for bit. */
    int mismatches = 0, samples = 0;
    for (int n = 0; n < 20000; ++n) {
        float p[3], nrm[3], pmf;
        int light;
        random_point(&rng, p);
        random_unit(&rng, nrm);
        const float *n_or_none = n % 2 ? nrm : NULL;
        if (!sunlit__light_tree_sample(&tree, p, n_or_none, (float)test_rng_next(&rng), &light,
                                       &pmf))
            continue;
        ++samples;
        if (pmf != sunlit__light_tree_pmf(&tree, p, n_or_none, light) ||
            !(lights[light].power > 0.0f))
            ++mismatches;
    }
    CHECK(samples > 19000);
    CHECK(mismatches == 0);

    /* The emitters chosen follow the probabilities. */
    static double observed[COUNT], expected[COUNT];
    for (int n = 0; n < 4; ++n) {
        float p[3], nrm[3];
        random_point(&rng, p);
        random_unit(&rng, nrm);
        memset(observed, 0, sizeof observed);
        const int draws = 200000;
        for (int k = 0; k < COUNT; ++k)
            expected[k] = draws * (double)sunlit__light_tree_pmf(&tree, p, nrm, k);
        for (int s = 0; s < draws; ++s) {
            float pmf;
            int light;
            if (sunlit__light_tree_sample(&tree, p, nrm, (float)test_rng_next(&rng), &light,
                                          &pmf))
                observed[light] += 1.0;
        }
        int dof;
        double pvalue = test_chi2_pvalue(observed, expected, COUNT, &dof);
        printf("point %d: chi-square p = %.3g (%d degrees of freedom)\n", n, pvalue, dof);
        CHECK(pvalue >= 1e-3 / 4);
    }
    sunlit__light_tree_free(&tree);

    /* Coinciding centres (split by count), one emitter, none. */
    for (int k = 0; k < COUNT; ++k)
        for (int i = 0; i < 3; ++i) {
            lights[k].lo[i] = 1.0f;
            lights[k].hi[i] = 1.0f;
        }
    CHECK_OK(sunlit__light_tree_build(&tree, lights, COUNT));
    check_sums(&tree, lights, COUNT, &rng, 20, "coinciding emitters");
    sunlit__light_tree_free(&tree);
    lights[0].power = 2.0f;
    CHECK_OK(sunlit__light_tree_build(&tree, lights, 1));
    const float far[3] = {5.0f, -3.0f, 2.0f};
    CHECK(sunlit__light_tree_pmf(&tree, far, NULL, 0) == 1.0f);
    sunlit__light_tree_free(&tree);
    CHECK_OK(sunlit__light_tree_build(&tree, lights, 0));
    float pmf;
    int light;
    CHECK(!sunlit__light_tree_sample(&tree, far, NULL, 0.5f, &light, &pmf));
    sunlit__light_tree_free(&tree);
    free(lights);
}

/* ---- a scene's lamps --------------------------------------------------------- */

/* 300 lamps of every kind with random places, orientations and sizes. */
static sunlit_scene *random_lamp_scene(test_rng *rng)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    for (int k = 0; k < 300; ++k) {
        sunlit_lamp_params lamp;
        sunlit_lamp_params_init(&lamp);
        lamp.type = (sunlit_lamp_type)(k % 4 == 3 ? SUNLIT_LAMP_AREA_DISK
                                                  : k % 4 == 2 ? SUNLIT_LAMP_AREA_RECTANGLE
                                                               : k % 4 == 1 ? SUNLIT_LAMP_SPOT
                                                                            : SUNLIT_LAMP_POINT);
        lamp.power = pow(10.0, uniform(rng, -1.0f, 3.0f));
        lamp.radius = k % 8 == 0 ? 0.0 : uniform(rng, 0.05f, 0.6f);
        lamp.size_x = uniform(rng, 0.1f, 2.0f);
        lamp.size_y = uniform(rng, 0.1f, 2.0f);
        lamp.spot_size_deg = uniform(rng, 10.0f, 170.0f);
        /* A random rotation: a random unit axis as the lamp's Z, the rest
         * of the frame from it. */
        float z[3], t[3], b[3];
        random_unit(rng, z);
        sunlit__orthonormal_basis(z, t, b);
        double m[16] = {t[0], b[0], z[0], uniform(rng, -8.0f, 8.0f),
                        t[1], b[1], z[1], uniform(rng, -8.0f, 8.0f),
                        t[2], b[2], z[2], uniform(rng, -8.0f, 8.0f),
                        0,    0,    0,    1};
        memcpy(lamp.lamp_to_world, m, sizeof m);
        int id;
        CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &id));
    }
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void test_scene_lamps(void)
{
    test_rng rng = {77};
    sunlit_scene *scene = random_lamp_scene(&rng);
    if (!scene)
        return;
    CHECK(scene->live_lamp_count == 300);
    /* No lamp that lights a point is left out there. */
    int lit = 0, missed = 0;
    for (int n = 0; n < 200; ++n) {
        float p[3], nrm[3];
        random_point(&rng, p);
        random_unit(&rng, nrm);
        for (int k = 0; k < scene->live_lamp_count; ++k)
            for (int s = 0; s < 4; ++s) {
                float dir[3], distance, weight[3], pdf;
                if (!sunlit__lamp_sample(&scene->live_lamps[k], p, (float)test_rng_next(&rng),
                                         (float)test_rng_next(&rng), dir, &distance, weight,
                                         &pdf) ||
                    !(weight[0] + weight[1] + weight[2] > 0.0f))
                    continue;
                ++lit;
                if (!(sunlit__light_tree_pmf(&scene->light_tree, p, nrm, k) > 0.0f))
                    ++missed;
            }
    }
    printf("300 lamps: %d lit (point, lamp) samples, %d of them with probability 0\n", lit,
           missed);
    CHECK(lit > 1000);
    CHECK(missed == 0);

    /* The closest lamp on a ray: the traversal against every lamp. */
    int hits = 0, differ = 0;
    for (int n = 0; n < 20000; ++n) {
        float o[3], d[3];
        random_point(&rng, o);
        random_unit(&rng, d);
        if (n % 10 == 0) {
            /* Axis-aligned rays meet the flat boxes edge-on. */
            d[0] = d[1] = d[2] = 0.0f;
            d[n / 10 % 3] = n % 20 == 0 ? 1.0f : -1.0f;
        }
        float best = 1e30f;
        int expect = -1;
        for (int k = 0; k < scene->live_lamp_count; ++k) {
            float t, rgb[3], pdf;
            if (scene->live_lamps[k].power > 0.0 &&
                sunlit__lamp_intersect(&scene->live_lamps[k], o, d, best, &t, rgb, &pdf)) {
                best = t;
                expect = k;
            }
        }
        float t = 0.0f, rgb[3], pdf;
        int group;
        int found = sunlit__scene_intersect_lamps(scene, o, d, 1e30f, SUNLIT__RAY_KIND_ANY, o,
                                                  NULL, 1, &t, rgb, &pdf, &group);
        hits += expect >= 0;
        if (found != (expect >= 0) || (found && t != best))
            ++differ;
    }
    printf("20000 rays: %d meet a lamp, %d differ from the loop over every lamp\n", hits,
           differ);
    CHECK(hits > 1000);
    CHECK(differ == 0);
    sunlit_scene_destroy(scene);
}

/* ---- a render of many lamps -------------------------------------------------- */

enum { WIDTH = 48, HEIGHT = 32, SAMPLES = 16 };

/* The render scene (its ground and cube) without its sky, under a 10 x 10
 * grid of lamps 2.5 m up, 2 m apart, and an emissive strip of 40
 * triangles 2 m up facing down. */
static sunlit_scene *many_lamps_scene(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    CHECK_OK(sunlit_scene_set_environment(scene, NULL));
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j) {
            sunlit_lamp_params lamp;
            sunlit_lamp_params_init(&lamp);
            int kind = (i + j) % 4;
            lamp.type = kind == 0   ? SUNLIT_LAMP_AREA_RECTANGLE
                        : kind == 1 ? SUNLIT_LAMP_AREA_DISK
                        : kind == 2 ? SUNLIT_LAMP_POINT
                                    : SUNLIT_LAMP_SPOT;
            lamp.power = 40.0;
            lamp.radius = 0.1;
            lamp.size_x = lamp.size_y = 0.4;
            lamp.spot_size_deg = 90.0;
            /* Lamp -Z (area lamps' and spots' emitting side) down. */
            const double m[16] = {1, 0, 0, -9.0 + 2.0 * i, 0, 1, 0, -9.0 + 2.0 * j,
                                  0, 0, 1, 2.5,             0, 0, 0, 1};
            memcpy(lamp.lamp_to_world, m, sizeof m);
            int id;
            CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &id));
        }
    sunlit_material_params ep;
    sunlit_material_params_init(&ep);
    ep.type = SUNLIT_MATERIAL_EMISSION;
    ep.emission_rgb[0] = ep.emission_rgb[1] = ep.emission_rgb[2] = 4.0;
    sunlit_material *glow = NULL;
    int glow_index = -1, mesh_id = -1, strip_id = -1;
    CHECK_OK(sunlit_material_create(&ep, &glow));
    CHECK_OK(sunlit_scene_add_material(scene, glow, &glow_index));
    sunlit_material_destroy(glow);
    float strip[42 * 3];
    uint32_t indices[40 * 3];
    for (int v = 0; v < 21; ++v) {
        for (int side = 0; side < 2; ++side) {
            float *q = strip + 3 * (2 * v + side);
            q[0] = -9.0f + 0.9f * (float)v;
            q[1] = 3.0f + 0.3f * (float)side;
            q[2] = 2.0f;
        }
    }
    for (int t = 0; t < 20; ++t) {
        /* Wound clockwise from above: the front faces down. */
        uint32_t a = 2u * (uint32_t)t, b = a + 1, c = a + 2, d = a + 3;
        uint32_t *tri = indices + 6 * t;
        tri[0] = a, tri[1] = b, tri[2] = c;
        tri[3] = c, tri[4] = b, tri[5] = d;
    }
    const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    sunlit_mesh_params mesh;
    sunlit_mesh_params_init(&mesh);
    mesh.vertex_count = 42;
    mesh.positions = strip;
    mesh.triangle_count = 40;
    mesh.indices = indices;
    mesh.material = glow_index;
    CHECK_OK(sunlit_scene_add_mesh(scene, &mesh, &mesh_id));
    CHECK_OK(sunlit_scene_add_instance(scene, mesh_id, identity, &strip_id));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

/* The image mean and its variance of a render with the selection
 * `light_tree`. */
static void image_mean(sunlit_scene *scene, int light_tree, double *mean, double *var_of_mean)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 11);
    p.light_tree = light_tree;
    CHECK_OK(render_scene_image_mean(scene, &p, mean, var_of_mean));
}

static void test_many_lamps_render(void)
{
    sunlit_scene *scene = many_lamps_scene();
    if (!scene)
        return;
    CHECK(scene->live_lamp_count == 100 && scene->emissive_count == 40);
    double mean[2], var_of_mean[2];
    image_mean(scene, 1, &mean[0], &var_of_mean[0]);
    image_mean(scene, 0, &mean[1], &var_of_mean[1]);
    double z = (mean[0] - mean[1]) / sqrt(var_of_mean[0] + var_of_mean[1]);
    printf("100 lamps and 40 emissive triangles, %d samples: image mean %.5g (tree) and %.5g "
           "(power), z = %.2f; the tree's variance %.3f of power's\n",
           SAMPLES, mean[0], mean[1], z, var_of_mean[0] / var_of_mean[1]);
    CHECK(mean[0] > 0.0);
    CHECK(fabs(z) < 4.0);
    CHECK(var_of_mean[0] < 0.5 * var_of_mean[1]);
    sunlit_scene_destroy(scene);
}

/* Two 2 m square lamps facing down, one 1 m above the other: lamps do not
 * stop rays, so a ray up through both meets both, and the image of the
 * pair is the sum of each one's image (next-event estimation reaches the
 * upper one through the lower one; MIS needs the BSDF rays to as well). */
static void add_square_lamp(sunlit_scene *scene, double height, int *id)
{
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_AREA_RECTANGLE;
    lamp.power = 300.0;
    lamp.size_x = lamp.size_y = 2.0;
    const double m[16] = {1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, height, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, m, sizeof m);
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, id));
}

static void committed_image_mean(sunlit_scene *scene, double *mean, double *var_of_mean)
{
    CHECK_OK(sunlit_scene_commit(scene));
    image_mean(scene, 1, mean, var_of_mean);
}

static void test_stacked_lamps(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (!scene)
        return;
    CHECK_OK(sunlit_scene_set_environment(scene, NULL));
    int lower, upper;
    add_square_lamp(scene, 2.0, &lower);
    add_square_lamp(scene, 3.0, &upper);
    CHECK_OK(sunlit_scene_commit(scene));
    /* Straight up from under both: both, nearest first. */
    const float from[3] = {0.5f, 0.0f, 0.5f}, up[3] = {0.0f, 0.0f, 1.0f};
    sunlit__lamp_hit hits[4];
    int n = sunlit__scene_lamps_on_ray(scene, from, up, 1e30f, SUNLIT__RAY_KIND_ANY, from,
                                       NULL, 1, hits, 4);
    CHECK(n == 2);
    if (n == 2) {
        CHECK_NEAR(hits[0].t, 1.5, 1e-5);
        CHECK_NEAR(hits[1].t, 2.5, 1e-5);
        CHECK(hits[0].pdf_w > 0.0f && hits[1].pdf_w > 0.0f);
    }
    /* Room for one: the nearer. */
    CHECK(sunlit__scene_lamps_on_ray(scene, from, up, 1e30f, SUNLIT__RAY_KIND_ANY, from,
                                     NULL, 1, hits, 1) == 1);
    CHECK_NEAR(hits[0].t, 1.5, 1e-5);
    double both, both_var, alone[2], alone_var[2];
    committed_image_mean(scene, &both, &both_var);
    CHECK_OK(sunlit_scene_remove_lamp(scene, upper));
    committed_image_mean(scene, &alone[0], &alone_var[0]);
    CHECK_OK(sunlit_scene_remove_lamp(scene, lower));
    add_square_lamp(scene, 3.0, &upper);
    committed_image_mean(scene, &alone[1], &alone_var[1]);
    double z = (both - alone[0] - alone[1]) / sqrt(both_var + alone_var[0] + alone_var[1]);
    printf("stacked lamps: the pair's image mean %.5g, the lower's %.5g + the upper's %.5g, "
           "z = %.2f\n", both, alone[0], alone[1], z);
    CHECK(alone[1] > 0.1 * alone[0]);
    CHECK(fabs(z) < 4.0);
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_tree_probabilities();
    test_scene_lamps();
    test_many_lamps_render();
    test_stacked_lamps();
    return check_report("test_light_tree");
}
