/*
 * test_dropped_light.c — light too bright for the integrator's float
 * (issue 10): sunlit_render_stats.dropped_contributions counts the terms
 * it leaves out, and the environment's strength has an upper bound.
 *
 * The integrator carries radiance in float (FLT_MAX = 3.4e38). The lamps'
 * and the map's own bounds keep every emitter within it, but the path's
 * factors can still pass it: a point lamp of power 1e30 (intensity
 * I = 1e30 / (4 pi) = 8e28 W/sr, lamps.c) gives a surface 1e-5 away the
 * term I / d^2 = 8e38 (past float within d < 1.5e-5 of it), and
 * a map pixel of FLT_MAX times a strength of 1e30 is 3.4e68. Such terms
 * are dropped (the pixel stays finite, and black where nothing else
 * lights it) and counted. Checked here:
 *   - ordinary scenes (the test sky over a ground and a cube; the same
 *     point lamp 1e-2 away) drop nothing;
 *   - the lamp 1e-5 away drops terms, leaves the pixels under it black,
 *     every pass finite;
 *   - a map of FLT_MAX at strength 1e30 seen by the camera alone drops
 *     exactly one term per sample (the background), and with a ground
 *     plane under it more than that;
 *   - every count is the same on devices of 1, 2 and 4 threads and in a
 *     second run;
 *   - strength 1e30 is taken, anything larger (and DBL_MAX) refused
 *     naming the strength.
 */
#include "check.h"
#include "render_scene.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

static const int thread_counts[3] = {1, 2, 4};

/* What one render gave: the dropped count, whether every combined value
 * was finite and >= 0, and the combined pass (caller frees). */
typedef struct outcome {
    int64_t dropped;
    int finite;
    float *combined;
} outcome;

/* A scene builder on a device: 0 on success. */
typedef sunlit_status (*scene_builder)(sunlit_device *device, double parameter,
                                       sunlit_scene **out);

static sunlit_status add_plane(sunlit_scene *scene, float half)
{
    sunlit_material *grey = NULL;
    int index, mesh, instance;
    sunlit_status s = render_scene_lambert(0.5, &grey);
    if (s == SUNLIT_OK)
        s = sunlit_scene_add_material(scene, grey, &index);
    sunlit_material_destroy(grey);
    if (s != SUNLIT_OK)
        return s;
    const float quad[12] = {-half, -half, 0, half, -half, 0, half, half, 0, -half, half, 0};
    const uint32_t indices[6] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params mesh_params;
    sunlit_mesh_params_init(&mesh_params);
    mesh_params.vertex_count = 4;
    mesh_params.positions = quad;
    mesh_params.triangle_count = 2;
    mesh_params.indices = indices;
    mesh_params.material = (uint32_t)index;
    s = sunlit_scene_add_mesh(scene, &mesh_params, &mesh);
    if (s == SUNLIT_OK)
        s = sunlit_scene_add_instance(scene, mesh, identity, &instance);
    return s;
}

/* A grey plane of half-side 1e-3 at z = 0 under a point lamp (radius 0,
 * power 1e30, the largest a lamp takes) at height `height`. */
static sunlit_status lamp_scene(sunlit_device *device, double height, sunlit_scene **out)
{
    sunlit_scene *scene = NULL;
    sunlit_status s = sunlit_scene_create(device, &scene);
    if (s != SUNLIT_OK)
        return s;
    s = add_plane(scene, 1e-3f);
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_POINT;
    lamp.radius = 0.0;
    lamp.power = 1e30;
    lamp.lamp_to_world[11] = height;
    int lamp_id;
    if (s == SUNLIT_OK)
        s = sunlit_scene_add_lamp(scene, &lamp, &lamp_id);
    return render_scene_commit_or_destroy(scene, s, out);
}

/* A uniform 8 x 4 map of FLT_MAX at strength `strength`; with_plane adds a
 * grey plane of half-side 1e-3 under it. */
static sunlit_status bright_map_scene(sunlit_device *device, double strength, int with_plane,
                                      sunlit_scene **out)
{
    float rgb[8 * 4 * 3];
    for (int i = 0; i < 8 * 4 * 3; ++i)
        rgb[i] = FLT_MAX;
    sunlit_image *image = NULL;
    sunlit_status s = sunlit_image_create_from_buffer(8, 4, 3, 0, 0, rgb, &image);
    if (s != SUNLIT_OK)
        return s;
    sunlit_environment_params ep;
    sunlit_environment_params_init(&ep);
    ep.strength = strength;
    sunlit_environment *env = NULL;
    s = sunlit_environment_create(image, NULL, &ep, &env);
    sunlit_image_destroy(image);
    if (s != SUNLIT_OK)
        return s;
    sunlit_scene *scene = NULL;
    s = sunlit_scene_create(device, &scene);
    if (s == SUNLIT_OK && with_plane)
        s = add_plane(scene, 1e-3f);
    if (s == SUNLIT_OK)
        s = sunlit_scene_set_environment(scene, env);
    sunlit_environment_destroy(env);
    return render_scene_commit_or_destroy(scene, s, out);
}

static sunlit_status map_sky_only(sunlit_device *device, double strength, sunlit_scene **out)
{
    return bright_map_scene(device, strength, 0, out);
}

static sunlit_status map_over_plane(sunlit_device *device, double strength, sunlit_scene **out)
{
    return bright_map_scene(device, strength, 1, out);
}

static sunlit_status test_scene(sunlit_device *device, double unused, sunlit_scene **out)
{
    (void)unused;
    return render_scene_create(device, out);
}

/* Orthographic, straight down from z = 1e-2 onto the middle of the plane,
 * 2e-5 across: pixels of 1.25e-6, so the centre ones lie within 2e-6 of
 * the lamp's axis and the corners 1.3e-5 from it. */
static sunlit_camera_params top_camera(void)
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    camera.type = SUNLIT_CAMERA_ORTHOGRAPHIC;
    memcpy(camera.camera_to_world, identity, sizeof identity);
    camera.camera_to_world[11] = 1e-2;
    camera.ortho_scale = 2e-5;
    camera.clip_start = 1e-4;
    camera.clip_end = 1.0;
    return camera;
}

#define SIDE 16
#define SAMPLES 4

static sunlit_render_params render_params(int max_bounces)
{
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = SIDE;
    p.height = SIDE;
    p.samples = SAMPLES;
    p.max_bounces = max_bounces;
    p.seed = 7;
    return p;
}

/* Build with `build` on a device of `threads` threads, render, collect. */
static outcome render_once(scene_builder build, double parameter, int threads,
                           const sunlit_camera_params *camera, const sunlit_render_params *params)
{
    outcome o = {-1, 0, NULL};
    sunlit_device_params dp;
    sunlit_device_params_init(&dp);
    dp.thread_count = threads;
    sunlit_device *device = NULL;
    CHECK_OK(sunlit_device_create(&dp, &device));
    if (!device)
        return o;
    sunlit_scene *scene = NULL;
    CHECK_OK(build(device, parameter, &scene));
    sunlit_render *render = NULL;
    if (scene)
        CHECK_OK(sunlit_render_create(scene, camera, params, &render));
    if (render) {
        CHECK_OK(sunlit_render_run(render));
        size_t n = (size_t)params->width * (size_t)params->height * 4;
        o.combined = malloc(n * sizeof *o.combined);
        if (o.combined) {
            CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, o.combined, 4, 0, 0));
            o.finite = 1;
            for (size_t i = 0; i < n; ++i)
                o.finite &= isfinite(o.combined[i]) && o.combined[i] >= 0.0f;
        }
        sunlit_render_stats stats;
        sunlit_render_stats_init(&stats);
        CHECK_OK(sunlit_render_get_stats(render, &stats));
        o.dropped = stats.dropped_contributions;
    }
    sunlit_render_destroy(render);
    sunlit_scene_destroy(scene);
    sunlit_device_destroy(device);
    return o;
}

/* The count on 1, 2 and 4 threads and once more on 2: all equal, passes
 * finite. Returns the count (-1 when a render failed); keeps the first
 * combined pass in *combined when not NULL. */
static int64_t count_everywhere(const char *what, scene_builder build, double parameter,
                                const sunlit_camera_params *camera,
                                const sunlit_render_params *params, float **combined)
{
    int64_t first = -1;
    for (int k = 0; k < 4; ++k) {
        int threads = k < 3 ? thread_counts[k] : 2;
        outcome o = render_once(build, parameter, threads, camera, params);
        CHECK(o.finite);
        if (k == 0) {
            first = o.dropped;
            printf("%s: %lld terms dropped\n", what, (long long)first);
        } else if (o.dropped != first) {
            printf("  %s: %lld dropped on %d threads, %lld on 1\n", what, (long long)o.dropped,
                   threads, (long long)first);
            CHECK(o.dropped == first);
        }
        if (k == 0 && combined)
            *combined = o.combined;
        else
            free(o.combined);
    }
    return first;
}

static void test_ordinary_scenes_drop_nothing(void)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = render_params(4);
    CHECK(count_everywhere("test sky, ground and cube", test_scene, 0.0, &camera, &p, NULL) ==
          0);

    /* The largest lamp at 1e-2: I / d^2 = 8e32, within float. */
    sunlit_camera_params top = top_camera();
    CHECK(count_everywhere("lamp 1e30 at 1e-2", lamp_scene, 1e-2, &top, &p, NULL) == 0);

    /* FLT_MAX pixels at strength 1: the camera sees them, finite. */
    sunlit_render_params direct = render_params(0);
    CHECK(count_everywhere("map of FLT_MAX, strength 1, sky only", map_sky_only, 1.0, &top,
                           &direct, NULL) == 0);
}

static void test_close_lamp_drops_and_counts(void)
{
    sunlit_camera_params top = top_camera();
    sunlit_render_params p = render_params(2);
    float *combined = NULL;
    int64_t dropped = count_everywhere("lamp 1e30 at 1e-5", lamp_scene, 1e-5, &top, &p,
                                       &combined);
    CHECK(dropped > 0);
    /* At most the samples' every term: per vertex one lamp term each way
     * and three vertices (max_bounces 2). */
    CHECK(dropped <= (int64_t)SIDE * SIDE * SAMPLES * 2 * 3);
    if (combined) {
        /* Under the lamp the direct light overflows: the four centre
         * pixels (d < 1.1e-5 for every sample, I / d^2 > 6e38) are
         * black, not saturated, while the corners (d = 1.7e-5, I / d^2 =
         * 2.8e38, times cos and albedo / pi) are lit. */
        int c = SIDE / 2;
        for (int y = c - 1; y <= c; ++y)
            for (int x = c - 1; x <= c; ++x) {
                const float *px = combined + 4 * ((size_t)y * SIDE + x);
                if (px[0] != 0.0f)
                    printf("  centre pixel (%d, %d) = %g, expected 0\n", x, y, px[0]);
                CHECK(px[0] == 0.0f && px[1] == 0.0f && px[2] == 0.0f);
            }
        CHECK(combined[0] > 1e20f);
    }
    free(combined);
}

static void test_bright_map_drops_and_counts(void)
{
    sunlit_camera_params top = top_camera();
    /* No geometry, direct light only: every sample is one camera ray
     * that sees the map, one term of 3.4e68, dropped. */
    sunlit_render_params direct = render_params(0);
    int64_t sky = count_everywhere("map of FLT_MAX x strength 1e30, sky only", map_sky_only,
                                   1e30, &top, &direct, NULL);
    CHECK(sky == (int64_t)SIDE * SIDE * SAMPLES);

    /* Over a plane the map's light on it overflows too. */
    sunlit_render_params p = render_params(2);
    int64_t lit = count_everywhere("map of FLT_MAX x strength 1e30 over a plane",
                                   map_over_plane, 1e30, &top, &p, NULL);
    CHECK(lit > 0);
}

static void test_strength_bound(void)
{
    CHECK(SUNLIT_ENVIRONMENT_MAX_STRENGTH == 1e30);
    float rgb[3] = {1.0f, 1.0f, 1.0f};
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create_from_buffer(1, 1, 3, 0, 0, rgb, &image));
    if (!image)
        return;
    const double strengths[4] = {1e30, 1.0000001e30, 1e300, DBL_MAX};
    for (int k = 0; k < 4; ++k) {
        sunlit_environment_params ep;
        sunlit_environment_params_init(&ep);
        ep.strength = strengths[k];
        sunlit_environment *env = NULL;
        sunlit_status s = sunlit_environment_create(image, NULL, &ep, &env);
        if (k == 0) {
            CHECK_OK(s);
        } else {
            CHECK(s == SUNLIT_ERROR_INVALID_ARGUMENT && env == NULL);
            CHECK(strstr(sunlit_last_error(), "strength") != NULL);
        }
        sunlit_environment_destroy(env);
    }
    sunlit_image_destroy(image);
}

int main(void)
{
    test_ordinary_scenes_drop_nothing();
    test_close_lamp_drops_and_counts();
    test_bright_map_drops_and_counts();
    test_strength_bound();
    return check_report("test_dropped_light");
}
