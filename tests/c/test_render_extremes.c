/*
 * test_render_extremes.c — the renderer at its numerical extremes and
 * under hostile scene input, through the public API only (issue 10).
 * Every case gives a correct, physically bounded result or a clear error
 * naming the field; never NaN or Inf in a pass, never a crash.
 *
 * The reference scene: a Lambertian plane of albedo RHO (z = 0, 2s x 2s)
 * with a square occluder of the same albedo (side 2a = 0.2 s at height
 * h = 0.05 s), lit by a delta sun lamp of irradiance E from THETA off the
 * zenith, with no environment, seen straight down by an orthographic
 * camera whose view spans s x s. With max_bounces 0 (direct light only)
 * and the filter at pixel centres, every pixel is exactly one of
 *   - lit: L = RHO E cos(THETA) / pi (a Lambertian surface under a
 *     parallel source; Pharr, Jakob & Humphreys, PBRT 4th ed., sec. 4.5
 *     and 12.4), on the plane or on the occluder's top;
 *   - shadowed: 0 (the occluder between the plane and the sun);
 * which is known per pixel centre by geometry, independently of the
 * renderer. That image must come out at s = 1e-3, 1 and 1e4 (the scale
 * range sunlit.h promises), the same up to scale.
 *
 * Also: 1 x 1, 1 x N and N x 1 renders; 1 sample, and 100 000 samples on
 * one pixel against the analytic furnace value with the render's own
 * variance; max_bounces 0 and 1024; clip_start 0 and clip_end 1e30 and
 * infinity; focal lengths from 1e-300 mm to 1e300 mm; sun irradiance 0,
 * 1e30 and colour x power 1e60 (past float); an environment of one lit
 * pixel and one of FLT_MAX; a mesh of one degenerate triangle; vertices
 * and translations of 1e30; NaN and nearly singular (det 1e-13)
 * transforms; 10^5 instances of one triangle against their covered area;
 * material indices out of range; cancel before start and right after;
 * destroy while running.
 */
#include "check.h"
#include "render_scene.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI RENDER_SCENE_PI
#define RHO 0.6
#define THETA_DEG 30.0

static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

static int message_has(const char *what)
{
    int ok = strstr(sunlit_last_error(), what) != NULL;
    if (!ok)
        fprintf(stderr, "  message \"%s\" lacks \"%s\"\n", sunlit_last_error(), what);
    return ok;
}

/* ---- building blocks ------------------------------------------------------------ */

static sunlit_material *lambert(double albedo)
{
    sunlit_material *m = NULL;
    CHECK_OK(render_scene_lambert(albedo, &m));
    return m;
}

/* A square of half-side `half` at height z (counter-clockwise from above:
 * front side up), as a mesh of material `material`; returns the mesh id or
 * -1. */
static int add_square(sunlit_scene *scene, double half, double z, uint32_t material)
{
    const float h = (float)half, zf = (float)z;
    const float pos[12] = {-h, -h, zf, h, -h, zf, h, h, zf, -h, h, zf};
    const uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 4;
    p.positions = pos;
    p.triangle_count = 2;
    p.indices = idx;
    p.material = material;
    int id = -1, instance;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &id));
    if (id >= 0)
        CHECK_OK(sunlit_scene_add_instance(scene, id, identity, &instance));
    return id;
}

/* A sun lamp shining from THETA_DEG off the zenith towards -y: its +Z axis
 * (towards the sun) is (0, -sin THETA, cos THETA), a rotation about X. */
static sunlit_lamp_params sun_lamp(double color, double power)
{
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.angle_deg = 0.0; /* a delta: sharp shadows, no noise */
    double t = THETA_DEG * PI / 180.0;
    double m[16] = {1, 0, 0, 0, 0, cos(t), -sin(t), 0, 0, sin(t), cos(t), 0, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, m, sizeof m);
    lamp.color_rgb[0] = lamp.color_rgb[1] = lamp.color_rgb[2] = color;
    lamp.power = power;
    return lamp;
}

/* The reference scene at scale s (see the top of the file). */
static sunlit_scene *sun_scene(double s, double color, double power)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    sunlit_material *m = lambert(RHO);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    add_square(scene, s, 0.0, 0);
    add_square(scene, 0.1 * s, 0.05 * s, 0);
    sunlit_lamp_params lamp = sun_lamp(color, power);
    int lamp_id;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &lamp_id));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

/* Orthographic, straight down from height s over the origin, s across. */
static sunlit_camera_params top_camera(double s)
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    camera.type = SUNLIT_CAMERA_ORTHOGRAPHIC;
    memcpy(camera.camera_to_world, identity, sizeof identity);
    camera.camera_to_world[11] = s;
    camera.ortho_scale = s;
    camera.clip_start = 0.01 * s;
    camera.clip_end = 100.0 * s;
    return camera;
}

static sunlit_render_params params_of(int width, int height, int samples, int max_bounces)
{
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = width;
    p.height = height;
    p.samples = samples;
    p.max_bounces = max_bounces;
    p.tile_size = 8;
    p.seed = 11;
    p.filter_width_px = 0.01; /* pixel centres */
    return p;
}

/* Render and read the combined and variance passes (caller frees both). */
static sunlit_status render_read(sunlit_scene *scene, const sunlit_camera_params *camera,
                                 const sunlit_render_params *p, float **combined,
                                 float **variance)
{
    *combined = *variance = NULL;
    sunlit_render *render = NULL;
    sunlit_status s = sunlit_render_create(scene, camera, p, &render);
    if (s != SUNLIT_OK)
        return s;
    s = sunlit_render_run(render);
    size_t n = (size_t)p->width * p->height;
    *combined = calloc(4 * n, sizeof(float));
    *variance = calloc(3 * n, sizeof(float));
    if (!*combined || !*variance) {
        sunlit_render_destroy(render);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    sunlit_status r = sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, *combined, 4, 0, 0);
    if (r == SUNLIT_OK)
        r = sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, *variance, 3, 0, 0);
    sunlit_render_destroy(render);
    return s != SUNLIT_OK ? s : r;
}

/* Every value finite and >= 0; counts one check, prints the first bad one. */
static void check_finite_nonnegative(const float *v, size_t count, const char *what)
{
    ++check_count;
    for (size_t i = 0; i < count; ++i)
        if (!(isfinite(v[i]) && v[i] >= 0.0f)) {
            ++check_failures;
            fprintf(stderr, "%s: value %zu is %g (finite and >= 0 expected)\n", what, i,
                    (double)v[i]);
            return;
        }
}

/* Render, then check the combined and variance passes are finite and >= 0. */
static sunlit_status render_checked(sunlit_scene *scene, const sunlit_camera_params *camera,
                                    const sunlit_render_params *p, const char *what,
                                    float **combined_out)
{
    float *combined = NULL, *variance = NULL;
    sunlit_status s = render_read(scene, camera, p, &combined, &variance);
    if (s == SUNLIT_OK) {
        size_t n = (size_t)p->width * p->height;
        check_finite_nonnegative(combined, 4 * n, what);
        check_finite_nonnegative(variance, 3 * n, what);
    }
    free(variance);
    if (combined_out)
        *combined_out = combined;
    else
        free(combined);
    return s;
}

/* ---- the reference scene at every scale --------------------------------------- */

/* What the pixel centre (i, j) of a W x W view of s x s sees, by geometry:
 * 1 lit, 0 shadowed, -1 within `margin` (in pixels) of an edge, where a
 * pixel centre's rounding may go either way. */
static int expected_lit(int i, int j, int w, double margin)
{
    /* In units of s: x right, y up, pixel centres. */
    double x = -0.5 + (i + 0.5) / w, y = 0.5 - (j + 0.5) / w;
    const double a = 0.1, h = 0.05, e = margin / w;
    double t = tan(THETA_DEG * PI / 180.0);
    if (fabs(fabs(x) - a) < e || fabs(fabs(y) - a) < e)
        return -1; /* on the occluder's outline as seen from above */
    if (fabs(x) < a && fabs(y) < a)
        return 1; /* the occluder's top, lit */
    /* From the plane towards the sun, (0, -sin, cos): at z = h the ray is
     * at (x, y - h tan THETA). */
    double ys = y - h * t;
    if (fabs(fabs(x) - a) < e || fabs(fabs(ys) - a) < e)
        return -1; /* on the shadow's outline */
    return fabs(x) < a && fabs(ys) < a ? 0 : 1;
}

static void test_scales(void)
{
    const double scales[3] = {1e-3, 1.0, 1e4};
    const double E = 1000.0; /* irradiance at normal incidence, scene units */
    const double lit = RHO * E * cos(THETA_DEG * PI / 180.0) / PI;
    const int w = 64;
    float *image[3] = {NULL, NULL, NULL};
    for (int k = 0; k < 3; ++k) {
        sunlit_scene *scene = sun_scene(scales[k], 1.0, E);
        sunlit_camera_params camera = top_camera(scales[k]);
        sunlit_render_params p = params_of(w, w, 1, 0);
        CHECK_OK(render_checked(scene, &camera, &p, "scale", &image[k]));
        sunlit_scene_destroy(scene);
        if (!image[k])
            continue;
        int wrong = 0, shadowed = 0;
        for (int j = 0; j < w; ++j)
            for (int i = 0; i < w; ++i) {
                const float *px = image[k] + 4 * ((size_t)j * w + i);
                int want = expected_lit(i, j, w, 0.05);
                /* Alpha: every sample hits the plane or the occluder. */
                if (px[3] != 1.0f)
                    ++wrong;
                if (want < 0)
                    continue;
                shadowed += want == 0;
                for (int c = 0; c < 3; ++c) {
                    double expected = want ? lit : 0.0;
                    /* float film: a few float ULPs of the value */
                    if (fabs(px[c] - expected) > 1e-5 * lit) {
                        if (wrong < 5)
                            fprintf(stderr,
                                    "scale %g: pixel (%d, %d) channel %d = %g, expected %g\n",
                                    scales[k], i, j, c, (double)px[c], expected);
                        ++wrong;
                    }
                }
            }
        CHECK(wrong == 0);
        /* The visible shadow: 2a wide and h tan THETA deep, about 12.8 x
         * 1.8 pixels; at least one row of it is away from the margins. */
        CHECK(shadowed >= 12);
    }
    /* The same image up to scale, pixel for pixel (the edge pixels too:
     * the geometry is the same in units of s up to float rounding of the
     * vertices, far below a pixel's 1/64). */
    for (int k = 1; k < 3; ++k) {
        if (!image[0] || !image[k])
            continue;
        int differ = 0;
        for (size_t i = 0; i < (size_t)w * w * 4; ++i)
            differ += fabs(image[k][i] - image[0][i]) > 1e-5 * lit;
        CHECK(differ == 0);
        if (differ)
            fprintf(stderr, "scale %g: %d values differ from scale %g\n", scales[k], differ,
                    scales[0]);
    }
    for (int k = 0; k < 3; ++k)
        free(image[k]);
}

/* ---- image sizes, samples, bounces ------------------------------------------------ */

/* A uniform environment of radiance L (a furnace: a convex Lambertian
 * surface under it has radiance RHO x L, PBRT 4th ed. sec. 13.1). */
static sunlit_environment *uniform_environment(double radiance)
{
    float rgb[8 * 4 * 3];
    for (int i = 0; i < 8 * 4 * 3; ++i)
        rgb[i] = (float)radiance;
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create_from_buffer(8, 4, 3, 0, 0, rgb, &image));
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(image, NULL, NULL, &env));
    sunlit_image_destroy(image);
    return env;
}

/* A plane of albedo RHO under a uniform environment, no lamp. */
static sunlit_scene *furnace_scene(double radiance)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert(RHO);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    add_square(scene, 1.0, 0.0, 0);
    sunlit_environment *env = uniform_environment(radiance);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void test_sizes_and_samples(void)
{
    const double L = 2.0;
    sunlit_scene *scene = furnace_scene(L);
    sunlit_camera_params camera = top_camera(1.0);
    float *combined = NULL;

    /* 1 x 1, 1 x N and N x 1. */
    const int sizes[3][2] = {{1, 1}, {1, 301}, {301, 1}};
    for (int k = 0; k < 3; ++k) {
        sunlit_render_params p = params_of(sizes[k][0], sizes[k][1], 4, 2);
        CHECK_OK(render_checked(scene, &camera, &p, "thin image", &combined));
        free(combined);
    }

    /* One sample: no variance estimate (0, not NaN). */
    sunlit_render_params p = params_of(16, 16, 1, 2);
    float *c1 = NULL, *v1 = NULL;
    CHECK_OK(render_read(scene, &camera, &p, &c1, &v1));
    if (c1 && v1) {
        check_finite_nonnegative(c1, 4 * 256, "1 sample");
        int zero = 1;
        for (int i = 0; i < 3 * 256; ++i)
            zero &= v1[i] == 0.0f;
        CHECK(zero);
    }
    free(c1);
    free(v1);

    /* 100 000 samples on one pixel, 1000 per pass: the furnace value RHO x
     * L within 5 standard errors of the render's own estimate, and that
     * estimate below 1% of the value. */
    p = params_of(1, 1, 100000, 2);
    p.samples_per_pass = 1000;
    float *c = NULL, *v = NULL;
    CHECK_OK(render_read(scene, &camera, &p, &c, &v));
    if (c && v) {
        for (int ch = 0; ch < 3; ++ch) {
            CHECK(isfinite(v[ch]) && v[ch] >= 0.0f);
            CHECK_NEAR(c[ch], RHO * L, 5.0 * sqrt(v[ch]) + 1e-6);
            CHECK(sqrt(v[ch]) < 0.01 * RHO * L);
        }
    }
    free(c);
    free(v);

    /* max_bounces 0 and 1024: a single plane's top sees only the sky, so
     * both give RHO x L; the image mean within 5 of its standard errors. */
    const int bounces[2] = {0, 1024};
    for (int k = 0; k < 2; ++k) {
        p = params_of(16, 16, 16, bounces[k]);
        CHECK_OK(render_read(scene, &camera, &p, &c, &v));
        if (c && v) {
            check_finite_nonnegative(c, 4 * 256, "bounces");
            double mean = 0.0, var = 0.0;
            for (int i = 0; i < 256; ++i) {
                mean += c[4 * i] / 256.0;
                var += v[3 * i] / (256.0 * 256.0);
            }
            CHECK_NEAR(mean, RHO * L, 5.0 * sqrt(var) + 1e-6);
        }
        free(c);
        free(v);
    }
    sunlit_scene_destroy(scene);

    /* max_bounces 1024 where light does bounce: inside a closed box of
     * albedo 0.9 (a white furnace with one open side towards the sky, the
     * camera looking in). Radiance never exceeds the sky's L (albedo < 1):
     * the mean stays under L, and everything is finite. */
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert(0.9);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    const float box[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0,
                         -1, -1, 2, 1, -1, 2, 1, 1, 2, -1, 1, 2};
    /* A floor and four walls (Lambert is two-sided, so their winding does
     * not matter), open at the top (z = 2), where the sky comes in. */
    const uint32_t idx[] = {0, 1, 2, 0, 2, 3, 0, 4, 5, 0, 5, 1, 1, 5, 6, 1, 6, 2,
                            2, 6, 7, 2, 7, 3, 3, 7, 4, 3, 4, 0};
    sunlit_mesh_params mp;
    sunlit_mesh_params_init(&mp);
    mp.vertex_count = 8;
    mp.positions = box;
    mp.triangle_count = 10;
    mp.indices = idx;
    int mesh, inst;
    CHECK_OK(sunlit_scene_add_mesh(scene, &mp, &mesh));
    CHECK_OK(sunlit_scene_add_instance(scene, mesh, identity, &inst));
    sunlit_environment *env = uniform_environment(L);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    CHECK_OK(sunlit_scene_commit(scene));
    camera = top_camera(1.0);
    camera.camera_to_world[11] = 1.9;
    camera.ortho_scale = 1.8;
    p = params_of(8, 8, 8, 1024);
    p.rr_start_bounce = 1024; /* no roulette: all 1024 bounces may happen */
    CHECK_OK(render_read(scene, &camera, &p, &c, &v));
    if (c && v) {
        check_finite_nonnegative(c, 4 * 64, "1024 bounces");
        check_finite_nonnegative(v, 3 * 64, "1024 bounces variance");
        double mean = 0.0, var = 0.0;
        for (int i = 0; i < 64; ++i) {
            mean += c[4 * i] / 64.0;
            var += v[3 * i] / (64.0 * 64.0);
        }
        CHECK(mean > 0.0);
        CHECK(mean <= L + 5.0 * sqrt(var));
    }
    free(c);
    free(v);
    sunlit_scene_destroy(scene);
}

/* ---- camera extremes --------------------------------------------------------------- */

static void test_camera_extremes(void)
{
    sunlit_scene *scene = furnace_scene(1.0);
    sunlit_render_params p = params_of(8, 8, 2, 1);
    p.film_transparent = 1; /* alpha: what the camera rays hit */
    float *c = NULL;
    /* clip_start 0 and clip_end 1e30 and infinity: the plane is seen. */
    const double ends[2] = {1e30, INFINITY};
    for (int k = 0; k < 2; ++k) {
        sunlit_camera_params camera = top_camera(1.0);
        camera.type = SUNLIT_CAMERA_PERSPECTIVE;
        camera.clip_start = 0.0;
        camera.clip_end = ends[k];
        CHECK_OK(render_checked(scene, &camera, &p, "clip", &c));
        if (c)
            CHECK(c[3] == 1.0f); /* the centre pixel's samples hit the plane */
        free(c);
        camera.clip_start = 1e-300;
        CHECK_OK(render_checked(scene, &camera, &p, "clip", NULL));
    }
    /* clip_start past the plane: everything is (transparent) sky. */
    sunlit_camera_params camera = top_camera(1.0);
    camera.clip_start = 2.0;
    camera.clip_end = 1e30;
    CHECK_OK(render_checked(scene, &camera, &p, "clip past", &c));
    if (c)
        CHECK(c[3] == 0.0f && c[0] == 0.0f);
    free(c);

    /* A clip start or a camera position past what a float ray can start
     * from: refused, naming the field. */
    camera = top_camera(1.0);
    camera.clip_start = 1e300;
    camera.clip_end = INFINITY;
    CHECK_STATUS(render_checked(scene, &camera, &p, "clip 1e300", NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("clip_start"));
    camera = top_camera(1.0);
    camera.camera_to_world[3] = 1e30;
    CHECK_STATUS(render_checked(scene, &camera, &p, "camera at 1e30", NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("camera_to_world"));

    /* Focal lengths from 1e-300 mm (a field of view of almost 180 deg) to
     * 1e300 mm (a pencil of rays): a finite image or an error naming the
     * field. */
    const double focal[6] = {1e-300, DBL_MIN, 1e-6, 1e6, 1e300, DBL_MAX};
    for (int k = 0; k < 6; ++k) {
        camera = top_camera(1.0);
        camera.type = SUNLIT_CAMERA_PERSPECTIVE;
        camera.focal_length_mm = focal[k];
        sunlit_status s = render_checked(scene, &camera, &p, "focal length", NULL);
        CHECK(s == SUNLIT_OK || (s == SUNLIT_ERROR_INVALID_ARGUMENT &&
                                 message_has("focal_length_mm")));
        /* And with depth of field (lens radius = focal / (2 fstop)). */
        camera.aperture_fstop = 2.8;
        camera.focus_distance = 1.0;
        s = render_checked(scene, &camera, &p, "focal length, depth of field", NULL);
        CHECK(s == SUNLIT_OK || (s == SUNLIT_ERROR_INVALID_ARGUMENT &&
                                 message_has("focal_length_mm")));
    }
    /* Depth of field on a plane of focus DBL_MIN away, through a lens of
     * denormal radius (focal length and sensor DBL_MIN mm, f/0.999999),
     * both camera types (found by fuzz_scene_update): the lens ray's
     * components were about 1e-308, their squares underflowed, and the
     * normalised direction was 0 / 0, a NaN ray (UBSan: a NaN converted
     * to int in the map lookup; Embree asserts on such rays). Now a finite
     * image that sees the plane. */
    for (int k = 0; k < 2; ++k) {
        camera = top_camera(1.0);
        camera.type = k ? SUNLIT_CAMERA_ORTHOGRAPHIC : SUNLIT_CAMERA_PERSPECTIVE;
        camera.focal_length_mm = DBL_MIN;
        camera.sensor_width_mm = DBL_MIN;
        camera.aperture_fstop = 0.999999;
        camera.focus_distance = DBL_MIN;
        CHECK_OK(render_checked(scene, &camera, &p, "focus at DBL_MIN", &c));
        if (c)
            CHECK(c[4 * (4 * 8 + 4) + 3] == 1.0f); /* a centre pixel hits the plane */
        free(c);
    }
    /* The sensor and the orthographic scale at extremes. */
    const double sizes[4] = {1e-300, 1e-6, 1e6, 1e300};
    for (int k = 0; k < 4; ++k) {
        camera = top_camera(1.0);
        camera.type = SUNLIT_CAMERA_PERSPECTIVE;
        camera.sensor_width_mm = sizes[k];
        sunlit_status s = render_checked(scene, &camera, &p, "sensor", NULL);
        CHECK(s == SUNLIT_OK ||
              (s == SUNLIT_ERROR_INVALID_ARGUMENT && message_has("sensor_width_mm")));
        camera = top_camera(1.0);
        camera.ortho_scale = sizes[k];
        s = render_checked(scene, &camera, &p, "ortho scale", NULL);
        CHECK(s == SUNLIT_OK ||
              (s == SUNLIT_ERROR_INVALID_ARGUMENT && message_has("ortho_scale")));
        camera = top_camera(1.0);
        camera.type = SUNLIT_CAMERA_PERSPECTIVE;
        camera.shift_x = sizes[k];
        s = render_checked(scene, &camera, &p, "shift", NULL);
        CHECK(s == SUNLIT_OK || (s == SUNLIT_ERROR_INVALID_ARGUMENT && message_has("shift")));
    }
    sunlit_scene_destroy(scene);
}

/* ---- lights at extremes ------------------------------------------------------------- */

static void test_light_extremes(void)
{
    const double lit_factor = RHO * cos(THETA_DEG * PI / 180.0) / PI;
    sunlit_camera_params camera = top_camera(1.0);
    sunlit_render_params p = params_of(16, 16, 2, 2);
    float *c = NULL;

    /* Irradiance 0: black everywhere, exactly. */
    sunlit_scene *scene = sun_scene(1.0, 1.0, 0.0);
    CHECK_OK(render_checked(scene, &camera, &p, "sun 0", &c));
    if (c) {
        int black = 1;
        for (int i = 0; i < 256; ++i)
            black &= c[4 * i] == 0.0f && c[4 * i + 1] == 0.0f && c[4 * i + 2] == 0.0f;
        CHECK(black);
    }
    free(c);
    sunlit_scene_destroy(scene);

    /* Irradiance 1e30 (the largest power a lamp takes): lit pixels RHO E
     * cos / pi = 1.65e29, within float. Direct light only: that is exact,
     * while light bounced off the raised square's underside adds to some
     * ground pixels, more or less as the samples fall. */
    scene = sun_scene(1.0, 1.0, 1e30);
    sunlit_render_params direct = p;
    direct.max_bounces = 0;
    CHECK_OK(render_checked(scene, &camera, &direct, "sun 1e30", &c));
    if (c) {
        float most = 0.0f;
        for (int i = 0; i < 256; ++i)
            most = c[4 * i] > most ? c[4 * i] : most;
        CHECK_REL(most, lit_factor * 1e30, 1e-5);
    }
    free(c);
    sunlit_scene_destroy(scene);

    /* Colour 1e30 x power 1e30: 1e60, past the float the integrator
     * carries radiance in (it would drop every term: a black image, not a
     * bright one). Refused at the lamp, naming colour and power; so are
     * 1e16 x 1e16 and 1e30 x 2, and 1e15 x 1e15 is taken. */
    sunlit_scene *big = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &big));
    const double products[4][2] = {{1e30, 1e30}, {1e16, 1e16}, {1e30, 2.0}, {1e15, 1e15}};
    int lamp_id;
    for (int k = 0; k < 4; ++k) {
        sunlit_lamp_params lamp = sun_lamp(products[k][0], products[k][1]);
        sunlit_status s = sunlit_scene_add_lamp(big, &lamp, &lamp_id);
        if (k < 3) {
            CHECK(s == SUNLIT_ERROR_INVALID_ARGUMENT);
            CHECK(message_has("color_rgb[0] x power"));
        } else {
            CHECK_OK(s);
        }
    }
    sunlit_scene_destroy(big);
    sunlit_lamp_params lamp;

    /* Every lamp kind at the largest power, seen by the camera, several
     * bounces: the passes (the variance too, whose squares pass 1e58)
     * stay finite. */
    const sunlit_lamp_type kinds[5] = {SUNLIT_LAMP_POINT, SUNLIT_LAMP_SPOT,
                                       SUNLIT_LAMP_AREA_RECTANGLE, SUNLIT_LAMP_AREA_DISK,
                                       SUNLIT_LAMP_SUN};
    for (int k = 0; k < 5; ++k) {
        scene = NULL;
        CHECK_OK(sunlit_scene_create(NULL, &scene));
        sunlit_material *m = lambert(RHO);
        int index;
        CHECK_OK(sunlit_scene_add_material(scene, m, &index));
        sunlit_material_destroy(m);
        add_square(scene, 1.0, 0.0, 0);
        sunlit_lamp_params_init(&lamp);
        lamp.type = kinds[k];
        lamp.lamp_to_world[11] = 0.5;
        lamp.power = 1e30;
        lamp.radius = 0.1;
        lamp.size_x = lamp.size_y = 0.2;
        lamp.angle_deg = kinds[k] == SUNLIT_LAMP_SUN ? 10.0 : lamp.angle_deg;
        lamp.visible_to_camera = 1;
        CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &lamp_id));
        CHECK_OK(sunlit_scene_commit(scene));
        sunlit_render_params q = params_of(16, 16, 8, 4);
        q.filter_width_px = 1.5;
        CHECK_OK(render_checked(scene, &camera, &q, "lamp 1e30", NULL));
        sunlit_scene_destroy(scene);
    }

    /* Environments: one lit pixel of 1 in a black 64 x 32 map, and one
     * pixel of FLT_MAX (camera rays and lighting both see it). */
    const float values[2] = {1.0f, FLT_MAX};
    for (int k = 0; k < 2; ++k) {
        float *rgb = calloc(64 * 32 * 3, sizeof *rgb);
        if (!rgb)
            continue;
        for (int ch = 0; ch < 3; ++ch)
            rgb[(5 * 64 + 20) * 3 + ch] = values[k];
        sunlit_image *image = NULL;
        CHECK_OK(sunlit_image_create_from_buffer(64, 32, 3, 0, 0, rgb, &image));
        free(rgb);
        sunlit_environment *env = NULL;
        CHECK_OK(sunlit_environment_create(image, NULL, NULL, &env));
        sunlit_image_destroy(image);
        scene = NULL;
        CHECK_OK(sunlit_scene_create(NULL, &scene));
        sunlit_material *m = lambert(RHO);
        int index;
        CHECK_OK(sunlit_scene_add_material(scene, m, &index));
        sunlit_material_destroy(m);
        add_square(scene, 1.0, 0.0, 0);
        CHECK_OK(sunlit_scene_set_environment(scene, env));
        sunlit_environment_destroy(env);
        CHECK_OK(sunlit_scene_commit(scene));
        /* A perspective camera with a wide view, from the side: it sees the
         * plane and the sky. */
        sunlit_camera_params side;
        sunlit_camera_params_init(&side);
        const double eye[3] = {0.0, -3.0, 1.0}, target[3] = {0.0, 0.0, 0.5};
        render_scene_look_at(eye, target, side.camera_to_world);
        side.focal_length_mm = 8.0;
        sunlit_render_params q = params_of(32, 16, 8, 3);
        q.filter_width_px = 1.5;
        CHECK_OK(render_checked(scene, &side, &q, k ? "FLT_MAX map" : "one-pixel map", NULL));
        sunlit_scene_destroy(scene);
    }
}

/* ---- hostile geometry --------------------------------------------------------------- */

/* A scene of one Lambertian (RHO) triangle at `positions` under a uniform
 * sky of L = 1, committed; its mesh id in *mesh. */
static sunlit_scene *one_triangle_scene(const float positions[9], int *mesh)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert(RHO);
    int index, inst;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    sunlit_environment *env = uniform_environment(1.0);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    static const uint32_t tri[3] = {0, 1, 2};
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 3;
    p.positions = positions;
    p.triangle_count = 1;
    p.indices = tri;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, mesh));
    CHECK_OK(sunlit_scene_add_instance(scene, *mesh, identity, &inst));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void test_hostile_geometry(void)
{
    /* One degenerate triangle only: kept, never hit; the camera sees the
     * sky (radiance 1, alpha 1 on the opaque film). */
    const float line[9] = {0, 0, 0, 0.5f, 0.5f, 0, 1, 1, 0};
    const uint32_t tri[3] = {0, 1, 2};
    int mesh, inst;
    sunlit_scene *scene = one_triangle_scene(line, &mesh);
    sunlit_mesh_params p;
    sunlit_camera_params camera = top_camera(1.0);
    sunlit_render_params rp = params_of(8, 8, 2, 2);
    float *c = NULL;
    CHECK_OK(render_checked(scene, &camera, &rp, "degenerate", &c));
    if (c) {
        int sky = 1;
        for (int i = 0; i < 64; ++i)
            sky &= c[4 * i + 3] == 1.0f && fabsf(c[4 * i] - 1.0f) < 1e-6f;
        CHECK(sky);
    }
    free(c);

    /* A mesh whose one triangle is a single point, instanced twice at one
     * place (found by fuzz_scene: Embree's top-level builder asserted on
     * the two point boxes and aborted): commits, renders the sky. */
    const float point[3] = {0.25f, 0.25f, 0.0f};
    const uint32_t same[3] = {0, 0, 0};
    sunlit_mesh_params_init(&p);
    p.vertex_count = 1;
    p.positions = point;
    p.triangle_count = 1;
    p.indices = same;
    int point_mesh, point_a, point_b;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &point_mesh));
    CHECK_OK(sunlit_scene_add_instance(scene, point_mesh, identity, &point_a));
    CHECK_OK(sunlit_scene_add_instance(scene, point_mesh, identity, &point_b));
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK_OK(render_checked(scene, &camera, &rp, "point mesh", &c));
    if (c)
        CHECK(c[3] == 1.0f && fabsf(c[0] - 1.0f) < 1e-6f);
    free(c);
    CHECK_OK(sunlit_scene_remove_mesh(scene, point_mesh));
    sunlit_mesh_params_init(&p);
    p.vertex_count = 3;
    p.positions = line;
    p.triangle_count = 1;
    p.indices = tri;

    /* Vertices past 1e18 scene units (finite floats: 1e30, 1.7e22 as the
     * fuzzer found, 2e18): refused naming the vertex; 1e18 itself is
     * taken. Embree takes no box or ray past 1.844e18 (sunlit.h). */
    const float limits[4] = {1e30f, 1.7e22f, 2e18f, 1e18f};
    for (int k = 0; k < 4; ++k) {
        const float far_pos[9] = {-limits[k], 0, 0, 1, 0, 0, 0, 1, 0};
        p.positions = far_pos;
        int far_mesh = -1;
        sunlit_status s = sunlit_scene_add_mesh(scene, &p, &far_mesh);
        if (k < 3) {
            CHECK_STATUS(s, SUNLIT_ERROR_INVALID_ARGUMENT);
            CHECK(message_has("vertex 0"));
        } else {
            CHECK_OK(s);
            CHECK_OK(sunlit_scene_remove_mesh(scene, far_mesh));
        }
    }
    p.positions = line;
    /* Instances that take a mesh past 1e18 in the world: a translation of
     * 1e30, a scale of 1e20 (whose 3x3 determinant is fine). Taken by
     * add_instance, refused by the commit naming the instance; the scene
     * commits again once they are gone. */
    double far[16];
    memcpy(far, identity, sizeof far);
    far[3] = 1e30;
    double scaled[16];
    memcpy(scaled, identity, sizeof scaled);
    scaled[0] = scaled[5] = scaled[10] = 1e20;
    const double *placements[2] = {far, scaled};
    for (int k = 0; k < 2; ++k) {
        int far_instance;
        CHECK_OK(sunlit_scene_add_instance(scene, mesh, placements[k], &far_instance));
        CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(message_has("instance"));
        CHECK_OK(sunlit_scene_remove_instance(scene, far_instance));
        CHECK_OK(sunlit_scene_commit(scene));
    }
    CHECK_OK(render_checked(scene, &camera, &rp, "after far instances", NULL));

    /* NaN and Inf in a transform: refused, naming the element. */
    double bad[16];
    memcpy(bad, identity, sizeof bad);
    bad[6] = NAN;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, bad, &inst),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("object_to_world[6]"));
    bad[6] = -INFINITY;
    CHECK_STATUS(sunlit_scene_set_instance_transform(scene, 0, bad),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("object_to_world[6]"));
    /* det 1e-13: refused as singular (the documented bound is 1e-12). */
    memcpy(bad, identity, sizeof bad);
    bad[0] = 1e-13;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, bad, &inst),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("singular"));
    /* A uniform scale of 1e-4.5 (det 3e-14) as well: the bound is on the
     * determinant, so an object shrunk 30 000 times is refused too. */
    memcpy(bad, identity, sizeof bad);
    bad[0] = bad[5] = bad[10] = 3.1e-5;
    CHECK_STATUS(sunlit_scene_add_instance(scene, mesh, bad, &inst),
                 SUNLIT_ERROR_INVALID_ARGUMENT);

    /* Material indices out of range, the largest one included: named at
     * commit, and the scene stays renderable once fixed. */
    const float sq[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    const uint32_t sq_idx[6] = {0, 1, 2, 0, 2, 3};
    const uint32_t mats[2] = {0, UINT32_MAX};
    sunlit_mesh_params_init(&p);
    p.vertex_count = 4;
    p.positions = sq;
    p.triangle_count = 2;
    p.indices = sq_idx;
    p.material_indices = mats;
    int bad_mesh;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &bad_mesh));
    CHECK_OK(sunlit_scene_add_instance(scene, bad_mesh, identity, &inst));
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("triangle 1"));
    sunlit_render *render = NULL;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &rp, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(render == NULL);
    p.material_indices = NULL;
    p.material = 1;
    CHECK_OK(sunlit_scene_replace_mesh(scene, bad_mesh, &p));
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(message_has("material"));
    p.material = 0;
    CHECK_OK(sunlit_scene_replace_mesh(scene, bad_mesh, &p));
    CHECK_OK(sunlit_scene_commit(scene));
    CHECK_OK(render_checked(scene, &camera, &rp, "fixed", NULL));
    sunlit_scene_destroy(scene);
}

/* The largest triangle the scene takes, vertices at +-1e18 (found by
 * fuzz_scene): its float normal's squares overflow, the normal stayed
 * unnormalised (4e36 long), the first bounce's origin was pushed to
 * 1.6e26 and Debian's Embree aborted the process on it. The plane now
 * renders as any Lambertian plane under a uniform sky of L = 1: rho L. */
static void test_largest_triangle(void)
{
    const float huge[9] = {-1e18f, -1e18f, 0, 1e18f, -1e18f, 0, 0, 1e18f, 0};
    int mesh;
    sunlit_scene *scene = one_triangle_scene(huge, &mesh);
    sunlit_camera_params camera = top_camera(1.0);
    sunlit_render_params rp = params_of(8, 8, 16, 4);
    float *c = NULL;
    CHECK_OK(render_checked(scene, &camera, &rp, "largest triangle", &c));
    if (c) {
        double mean = 0.0;
        int covered = 1;
        for (int i = 0; i < 64; ++i) {
            mean += c[4 * i + 1] / 64.0;
            covered &= c[4 * i + 3] == 1.0f;
        }
        printf("largest triangle: alpha 1 everywhere %d, mean green %.4f (rho L = %.2f)\n",
               covered, mean, RHO);
        CHECK(covered);
        CHECK_NEAR(mean, RHO, 0.1 * RHO);
    }
    free(c);
    sunlit_scene_destroy(scene);
}

/* 10^5 instances of one triangle: a 400 x 250 grid of cells 0.005 x 0.008
 * over a 2 x 2 square, each holding the lower-right half-cell triangle.
 * Seen from above, they cover half of the view: alpha averages 0.5 (one
 * sample per pixel centre is in or out; 64 x 64 centres on a grid
 * incommensurate with the cells sample the fraction to within a few
 * per cent). */
static void test_many_instances(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert(RHO);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    const double cx = 2.0 / 400, cy = 2.0 / 250;
    const float tri[9] = {0, 0, 0, (float)cx, 0, 0, (float)cx, (float)cy, 0};
    const uint32_t idx[3] = {0, 1, 2};
    sunlit_mesh_params p;
    sunlit_mesh_params_init(&p);
    p.vertex_count = 3;
    p.positions = tri;
    p.triangle_count = 1;
    p.indices = idx;
    int mesh;
    CHECK_OK(sunlit_scene_add_mesh(scene, &p, &mesh));
    int failed = 0;
    for (int j = 0; j < 250 && !failed; ++j)
        for (int i = 0; i < 400; ++i) {
            double t[16];
            memcpy(t, identity, sizeof t);
            t[3] = -1.0 + i * cx;
            t[7] = -1.0 + j * cy;
            int inst;
            if (sunlit_scene_add_instance(scene, mesh, t, &inst) != SUNLIT_OK) {
                failed = 1;
                break;
            }
        }
    CHECK(!failed);
    sunlit_environment *env = uniform_environment(1.0);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    CHECK_OK(sunlit_scene_commit(scene));
    sunlit_scene_info info;
    sunlit_scene_info_init(&info);
    CHECK_OK(sunlit_scene_get_info(scene, &info));
    CHECK(info.instance_count == 100000 && info.instanced_triangle_count == 100000);
    /* 256 bytes per instance at most (issue 8's memory goal). */
    CHECK(info.instance_bytes <= 256u * 100000u);
    sunlit_camera_params camera = top_camera(1.0);
    camera.ortho_scale = 1.9;
    sunlit_render_params rp = params_of(64, 64, 1, 1);
    rp.film_transparent = 1; /* alpha: the share the instances cover */
    float *c = NULL;
    CHECK_OK(render_checked(scene, &camera, &rp, "10^5 instances", &c));
    if (c) {
        double alpha = 0.0;
        for (int i = 0; i < 64 * 64; ++i)
            alpha += c[4 * i + 3] / (64.0 * 64.0);
        CHECK_NEAR(alpha, 0.5, 0.05);
    }
    free(c);
    sunlit_scene_destroy(scene);
}

/* ---- cancel and destroy --------------------------------------------------------------- */

static void test_cancel_and_destroy(void)
{
    sunlit_scene *scene = furnace_scene(1.0);
    sunlit_camera_params camera = top_camera(1.0);
    sunlit_render_params p = params_of(32, 32, 64, 4);
    float combined[4 * 32 * 32], count[32 * 32];

    /* Cancelled before it starts: a no-op; the render then runs whole. */
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    CHECK_OK(sunlit_render_cancel(render));
    CHECK_OK(sunlit_render_start(render));
    CHECK_OK(sunlit_render_wait(render));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0));
    CHECK(count[0] == 64.0f && count[32 * 32 - 1] == 64.0f);
    sunlit_render_destroy(render);

    /* Cancelled right after start: OK or CANCELLED, whole passes only,
     * finite (a film of no pass reads as zeros). */
    for (int round = 0; round < 10; ++round) {
        p.seed = (uint64_t)round;
        CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
        CHECK_OK(sunlit_render_start(render));
        CHECK_OK(sunlit_render_cancel(render));
        sunlit_status s = sunlit_render_wait(render);
        CHECK(s == SUNLIT_OK || s == SUNLIT_ERROR_CANCELLED);
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, combined, 4, 0, 0));
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SAMPLE_COUNT, count, 1, 0, 0));
        check_finite_nonnegative(combined, 4 * 32 * 32, "cancelled");
        int same = 1;
        for (int i = 1; i < 32 * 32; ++i)
            same &= count[i] == count[0];
        CHECK(same);
        sunlit_render_progress progress;
        sunlit_render_progress_init(&progress);
        CHECK_OK(sunlit_render_get_progress(render, &progress));
        CHECK(progress.state == (s == SUNLIT_OK ? SUNLIT_RENDER_FINISHED
                                                : SUNLIT_RENDER_CANCELLED));
        CHECK(isfinite(progress.relative_error_mean) && isfinite(progress.relative_error_p95));
        sunlit_render_destroy(render);
    }

    /* Destroyed while running (documented: cancel, wait, free), at once
     * and after it has begun; then the scene is destroyed. */
    sunlit_render_params big = params_of(128, 128, 100000, 8);
    for (int round = 0; round < 4; ++round) {
        CHECK_OK(sunlit_render_create(scene, &camera, &big, &render));
        CHECK_OK(sunlit_render_start(render));
        if (round & 1) {
            sunlit_render_progress progress;
            sunlit_render_progress_init(&progress);
            for (int spin = 0; spin < 100000; ++spin) {
                CHECK_OK(sunlit_render_get_progress(render, &progress));
                if (progress.passes_done > 0)
                    break;
            }
        }
        sunlit_render_destroy(render);
    }
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_scales();
    test_sizes_and_samples();
    test_camera_extremes();
    test_light_extremes();
    test_hostile_geometry();
    test_largest_triangle();
    test_many_instances();
    test_cancel_and_destroy();
    return check_report("test_render_extremes");
}
