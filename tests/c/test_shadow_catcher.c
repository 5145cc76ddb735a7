/*
 * test_shadow_catcher.c — sunlit_scene_set_instance_shadow_catcher and
 * its passes (SUNLIT_PASS_SHADOW_CATCHER, _MATTE) on the render tests'
 * scene (render_scene.h: a ground quad and a cube under a sky), the ground
 * the catcher, lit by the sky and a sun lamp that casts the cube's shadow
 * towards the camera:
 *   - without a catcher the ratio reads 1 and the matte is the combined
 *     pass, bit for bit;
 *   - the sun's shadow where geometry puts it: the ratio under 0.5 on
 *     ground points whose whole pixel footprint the cube shades from the
 *     sun, over 0.85 on points it shades nowhere, never negative;
 *   - the two paths share their random numbers: most lit ground pixels
 *     far from the cube read exactly 1 (no noise), where two independent
 *     estimates would not, with either sampler;
 *   - the main path that met nothing but catchers stands for the second
 *     one: bit for bit what forcing the second trace gives (through the
 *     integrator, white-box), for far fewer rays;
 *   - the matte: the cube's pixels bit for bit the render without a
 *     catcher, the ground transparent black;
 *   - the combined pass as Cycles makes it: the matte with
 *     shadow_catcher_pass 1; with 0 and a transparent film, black with
 *     alpha 1 - mean(ratio) on the ground; with 0 and an opaque film, the
 *     background behind the ground (a render with the ground unseen by the
 *     camera) times mean(ratio);
 *   - a held-out catcher is a hole and splits nothing;
 *   - the cube casting no shadow (sunlit_scene_set_instance_shadow_visible):
 *     no sun shadow on the catcher, the cube still seen;
 *   - the film's bytes per pixel: 213, and 108 more with a catcher;
 *   - bad input refused naming the field.
 */
#include "check.h"
#include "render_scene.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/sampler.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 32, SAMPLES = 16, PIXELS = WIDTH * HEIGHT };
enum { GROUND = 0, CUBE = 1 }; /* render_scene.h's instance ids */

/* The sun: elevation 35 degrees, behind the cube and to the right as the
 * camera (at -y) sees it, irradiance 30 at normal incidence: about 3x the
 * sky's on the ground, so the umbra's ratio is about 0.25. */
#define SUN_ELEVATION_DEG 35.0
#define SUN_AZIMUTH_DEG 30.0
#define SUN_POWER 30.0

typedef struct film {
    float combined[PIXELS * 4];
    float ratio[PIXELS * 3];
    float matte[PIXELS * 4];
    size_t film_bytes; /* the render's stats */
} film;

static void sun_direction(double s[3])
{
    double e = SUN_ELEVATION_DEG * RENDER_SCENE_PI / 180.0;
    double a = SUN_AZIMUTH_DEG * RENDER_SCENE_PI / 180.0;
    s[0] = cos(e) * sin(a);
    s[1] = cos(e) * cos(a);
    s[2] = sin(e);
}

/* The render tests' scene with the sun lamp added (its +Z towards the sun:
 * a sun lamp shines down its -Z, Blender's convention). */
static sunlit_scene *scene_with_sun(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    double s[3], x[3], y[3];
    sun_direction(s);
    /* x: horizontal, perpendicular to s; y = s x x. */
    double h = sqrt(s[0] * s[0] + s[1] * s[1]);
    x[0] = s[1] / h;
    x[1] = -s[0] / h;
    x[2] = 0.0;
    y[0] = s[1] * x[2] - s[2] * x[1];
    y[1] = s[2] * x[0] - s[0] * x[2];
    y[2] = s[0] * x[1] - s[1] * x[0];
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.power = SUN_POWER;
    for (int r = 0; r < 3; ++r) {
        lamp.lamp_to_world[4 * r + 0] = x[r];
        lamp.lamp_to_world[4 * r + 1] = y[r];
        lamp.lamp_to_world[4 * r + 2] = s[r];
    }
    lamp.lamp_to_world[15] = 1.0;
    int lamp_id;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &lamp_id));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void set_switches(sunlit_scene *scene, int catcher, int holdout, int ground_seen)
{
    CHECK_OK(sunlit_scene_set_instance_shadow_catcher(scene, GROUND, catcher));
    CHECK_OK(sunlit_scene_set_instance_holdout(scene, GROUND, holdout));
    CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, GROUND, ground_seen));
    CHECK_OK(sunlit_scene_commit(scene));
}

/* The sampler of the renders (the Sobol sampler, the default, unless a
 * test says otherwise). */
static sunlit_sampler sampler = SUNLIT_SAMPLER_SOBOL;

static void render(sunlit_scene *scene, int transparent, int separate, film *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 5);
    p.sampler = sampler;
    p.film_transparent = transparent;
    p.shadow_catcher_pass = separate;
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SHADOW_CATCHER, out->ratio, 3, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SHADOW_CATCHER_MATTE, out->matte, 4,
                                     0, 0));
    out->film_bytes = render_scene_film_bytes(render);
    sunlit_render_destroy(render);
}

/* ---- where the geometry puts the shadow ------------------------------------ */

/* The ground point seen through image point (u, v) (render_scene.h). */
static int ground_point(double u, double v, double g[2])
{
    double t;
    return render_scene_ground_point(u, v, WIDTH, HEIGHT, g, &t);
}

/* 1 when the segment o + t d, 0 < t < t_max, meets the cube
 * [-0.5, 0.5]^2 x [0, 1] (the slab test). */
static int meets_cube(const double o[3], const double d[3], double t_max)
{
    double lo = 1e-9, hi = t_max;
    const double box_lo[3] = {-0.5, -0.5, 0.0}, box_hi[3] = {0.5, 0.5, 1.0};
    for (int k = 0; k < 3; ++k) {
        double a = (box_lo[k] - o[k]) / d[k], b = (box_hi[k] - o[k]) / d[k];
        if (a > b) {
            double t = a;
            a = b;
            b = t;
        }
        lo = a > lo ? a : lo;
        hi = b < hi ? b : hi;
    }
    return lo < hi;
}

/* The cube shades ground point g from the sun. */
static int cube_shades(const double g[2])
{
    double s[3], o[3] = {g[0], g[1], 0.0};
    sun_direction(s);
    return meets_cube(o, s, 1e30);
}

/* The cube hides ground point g from the camera. */
static int cube_hides(const double g[2])
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    const double *m = camera.camera_to_world;
    double eye[3] = {m[3], m[7], m[11]}, d[3] = {g[0] - m[3], g[1] - m[7], -m[11]};
    return meets_cube(eye, d, 1.0);
}

/* A pixel's ground footprint: its centre and points 1.5 pixels around it
 * (the filter's reach). *shaded / *lit: the cube shades all / none of
 * them from the sun; *near: some point within 2 units of the cube. 0
 * when a point misses the ground or the cube hides it from the camera:
 * the pixel's samples all reach the ground first. */
static int footprint(int px, int py, int *shaded, int *lit, int *near)
{
    int hits = 0, points = 0;
    *near = 0;
    for (int k = -1; k < 9; ++k) {
        double du = k < 0 ? 0.0 : 1.5 * cos(k * RENDER_SCENE_PI / 4.0);
        double dv = k < 0 ? 0.0 : 1.5 * sin(k * RENDER_SCENE_PI / 4.0);
        double g[2];
        if (!ground_point(px + 0.5 + du, py + 0.5 + dv, g) || cube_hides(g))
            return 0;
        ++points;
        hits += cube_shades(g);
        if (fabs(g[0]) < 2.0 && fabs(g[1]) < 2.0)
            *near = 1;
    }
    *shaded = hits == points;
    *lit = hits == 0;
    return 1;
}

/* ---- the checks ------------------------------------------------------------- */

static void test_without_catcher(sunlit_scene *scene, film *plain)
{
    set_switches(scene, 0, 0, 1);
    render(scene, 1, 0, plain);
    int ratio_not_one = 0, matte_differs = 0;
    for (int i = 0; i < PIXELS; ++i) {
        for (int c = 0; c < 3; ++c)
            ratio_not_one += plain->ratio[3 * i + c] != 1.0f;
        for (int c = 0; c < 4; ++c)
            matte_differs += plain->matte[4 * i + c] != plain->combined[4 * i + c];
    }
    CHECK(ratio_not_one == 0);
    CHECK(matte_differs == 0);
    /* docs/rendering.md's budget: 213 bytes a pixel, 108 more with a catcher. */
    CHECK(plain->film_bytes == (size_t)PIXELS * 213u);
}

static void test_shadow(sunlit_scene *scene, const film *plain)
{
    film *f = malloc(sizeof *f);
    CHECK(f != NULL);
    if (!f)
        return;
    set_switches(scene, 1, 0, 1);
    render(scene, 1, 1, f);
    int shaded = 0, lit = 0, far_lit = 0, far_exact = 0, shaded_bright = 0, lit_dark = 0;
    int negative = 0, ground_in_matte = 0, cube_differs = 0, combined_not_matte = 0;
    double shaded_mean = 0.0;
    for (int py = 0; py < HEIGHT; ++py)
        for (int px = 0; px < WIDTH; ++px) {
            int i = py * WIDTH + px;
            const float *r = f->ratio + 3 * i;
            double mean = (r[0] + r[1] + r[2]) / 3.0;
            for (int c = 0; c < 3; ++c)
                negative += !(r[c] >= 0.0f);
            for (int c = 0; c < 4; ++c)
                combined_not_matte += f->combined[4 * i + c] != f->matte[4 * i + c];
            int in_shadow, in_light, near;
            if (footprint(px, py, &in_shadow, &in_light, &near)) {
                /* Every sample of the pixel reached the ground first: it is
                 * all catcher, transparent black in the matte. */
                ground_in_matte += f->matte[4 * i + 3] != 0.0f || f->matte[4 * i] != 0.0f ||
                                   f->matte[4 * i + 1] != 0.0f || f->matte[4 * i + 2] != 0.0f;
                if (in_shadow) {
                    ++shaded;
                    shaded_mean += mean;
                    shaded_bright += !(mean < 0.5);
                }
                if (in_light) {
                    ++lit;
                    lit_dark += !(mean > 0.85);
                    if (!near) {
                        ++far_lit;
                        far_exact += fabs(r[0] - 1.0f) < 1e-6f && fabs(r[1] - 1.0f) < 1e-6f &&
                                     fabs(r[2] - 1.0f) < 1e-6f;
                    }
                }
            }
            /* Pixels all cube (the render without a catcher: alpha 1 and
             * the cube's colour) keep their colour in the matte. */
            if (plain->combined[4 * i + 3] == 1.0f && f->matte[4 * i + 3] == 1.0f)
                for (int c = 0; c < 4; ++c)
                    cube_differs += f->matte[4 * i + c] != plain->combined[4 * i + c];
        }
    printf("shadow catcher (%s sampler): %d shaded pixels (ratio mean %.3f, %d not under 0.5), %d lit (%d "
           "not over 0.85), %d of %d far lit pixels exactly 1\n",
           sampler == SUNLIT_SAMPLER_SOBOL ? "Sobol" : "independent", shaded,
           shaded ? shaded_mean / shaded : 0.0, shaded_bright, lit, lit_dark,
           far_exact, far_lit);
    CHECK(shaded >= 12);
    CHECK(lit >= 100);
    CHECK(shaded_bright == 0);
    CHECK(lit_dark == 0);
    CHECK(negative == 0);
    /* Exactly 1 where no ray of the pixel met the cube: more than half of
     * the far pixels (two independent estimates would give none). */
    CHECK(far_exact * 2 > far_lit);
    CHECK(ground_in_matte == 0);
    CHECK(cube_differs == 0);
    CHECK(combined_not_matte == 0);
    CHECK(f->film_bytes == (size_t)PIXELS * (213u + 108u));
    free(f);
}

/* The cube casting no shadow (sunlit_scene_set_instance_shadow_visible 0):
 * where its sun shadow fell the ratio is that of the lit ground (above
 * 0.85: the cube still hides some sky from the rays that hit it), and the
 * cube itself is still in the image (the matte holds it). */
static void test_shadow_invisible(sunlit_scene *scene)
{
    film *f = malloc(sizeof *f);
    CHECK(f != NULL);
    if (!f)
        return;
    set_switches(scene, 1, 0, 1);
    CHECK_OK(sunlit_scene_set_instance_shadow_visible(scene, CUBE, 0));
    CHECK_OK(sunlit_scene_commit(scene));
    render(scene, 1, 1, f);
    CHECK_OK(sunlit_scene_set_instance_shadow_visible(scene, CUBE, 1));
    CHECK_OK(sunlit_scene_commit(scene));
    int shaded = 0, dark = 0, cube_pixels = 0;
    double mean_sum = 0.0;
    for (int py = 0; py < HEIGHT; ++py)
        for (int px = 0; px < WIDTH; ++px) {
            int i = py * WIDTH + px, in_shadow, in_light, near;
            cube_pixels += f->matte[4 * i + 3] == 1.0f;
            if (!footprint(px, py, &in_shadow, &in_light, &near) || !in_shadow)
                continue;
            const float *r = f->ratio + 3 * i;
            double mean = (r[0] + r[1] + r[2]) / 3.0;
            ++shaded;
            mean_sum += mean;
            dark += !(mean > 0.85);
        }
    printf("shadow catcher, the cube casting no shadow: %d pixels of its shadow, ratio mean "
           "%.3f\n", shaded, shaded ? mean_sum / shaded : 0.0);
    CHECK(shaded >= 12);
    CHECK(dark == 0);
    CHECK(cube_pixels >= 20);
    CHECK_STATUS(sunlit_scene_set_instance_shadow_visible(scene, CUBE, 3),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    free(f);
}

/* The approximate shadow catcher, both films, against its definition. */
static void test_approximate(sunlit_scene *scene)
{
    film *transparent = malloc(sizeof *transparent), *opaque = malloc(sizeof *opaque);
    film *behind = malloc(sizeof *behind);
    CHECK(transparent && opaque && behind);
    if (!transparent || !opaque || !behind) {
        free(transparent);
        free(opaque);
        free(behind);
        return;
    }
    set_switches(scene, 1, 0, 1);
    render(scene, 1, 0, transparent);
    render(scene, 0, 0, opaque);
    /* What the camera sees behind the ground: the ground unseen (and no
     * catcher, the same camera rays). */
    set_switches(scene, 0, 0, 0);
    render(scene, 0, 0, behind);
    int ground = 0, alpha_wrong = 0, colour_wrong = 0, opaque_wrong = 0;
    for (int i = 0; i < PIXELS; ++i) {
        if (transparent->matte[4 * i + 3] != 0.0f)
            continue; /* some sample hit the cube or the sky */
        int py = i / WIDTH, px = i % WIDTH, in_shadow, in_light, near;
        if (!footprint(px, py, &in_shadow, &in_light, &near))
            continue;
        ++ground;
        const float *r = transparent->ratio + 3 * i;
        double mean = (r[0] + r[1] + r[2]) / 3.0;
        mean = mean < 0.0 ? 0.0 : (mean > 1.0 ? 1.0 : mean);
        alpha_wrong += fabs(transparent->combined[4 * i + 3] - (1.0 - mean)) > 1e-6;
        for (int c = 0; c < 3; ++c) {
            colour_wrong += transparent->combined[4 * i + c] != 0.0f;
            double want = behind->combined[4 * i + c] * mean;
            opaque_wrong += fabs(opaque->combined[4 * i + c] - want) > 1e-5 * (want + 1e-3);
        }
        opaque_wrong += opaque->combined[4 * i + 3] != 1.0f;
    }
    CHECK(ground >= 200);
    CHECK(alpha_wrong == 0);
    CHECK(colour_wrong == 0);
    CHECK(opaque_wrong == 0);
    free(transparent);
    free(opaque);
    free(behind);
}

/* The main path that met nothing but catchers after its split stands for
 * the catcher view's path (integrator.c): over every pixel's samples, the
 * catcher's light with that shortcut equals, bit for bit, what the second
 * trace forced every time gives, and the shortcut is taken for most
 * ground samples (the render above costs one path there). */
static void test_shortcut(sunlit_scene *scene, int kind)
{
    set_switches(scene, 1, 0, 1);
    sunlit_camera_params params;
    render_scene_camera(&params);
    sunlit__camera camera;
    CHECK_OK(sunlit__camera_prepare(&camera, &params, WIDTH, HEIGHT, "test_shortcut"));
    sunlit__integrator_params shortcut;
    memset(&shortcut, 0, sizeof shortcut);
    shortcut.max_bounces = 3;
    shortcut.rr_start_bounce = 3;
    shortcut.strategy = SUNLIT__STRATEGY_MIS;
    sunlit__integrator_params forced = shortcut;
    forced.trace_catchers_always = 1;
    sunlit__integrator_thread thread;
    memset(&thread, 0, sizeof thread);
    int split = 0, differ = 0;
    int64_t rays_shortcut = 0, rays_forced = 0;
    for (int y = 0; y < HEIGHT; ++y)
        for (int x = 0; x < WIDTH; ++x)
            for (uint32_t k = 0; k < 4; ++k) {
                sunlit__path_result a, b;
                const sunlit__integrator_params *which[2] = {&shortcut, &forced};
                sunlit__path_result *out[2] = {&a, &b};
                for (int m = 0; m < 2; ++m) {
                    sunlit__sampler sampler;
                    sunlit__sampler_start_kind(&sampler, kind, (uint32_t)x, (uint32_t)y, k, 9);
                    float fx = sunlit__sampler_next(&sampler) - 0.5f;
                    float fy = sunlit__sampler_next(&sampler) - 0.5f;
                    (void)sunlit__sampler_next(&sampler);
                    (void)sunlit__sampler_next(&sampler);
                    float origin[3], direction[3], t_min, t_max;
                    sunlit__camera_generate_ray(&camera, x + 0.5 + fx, y + 0.5 + fy, 0.5, 0.5,
                                                origin, direction, &t_min, &t_max);
                    int64_t before = thread.intersection_rays + thread.occlusion_rays;
                    sunlit__integrate(scene, which[m], origin, direction, t_min, t_max,
                                      &sampler, &thread, out[m]);
                    int64_t rays = thread.intersection_rays + thread.occlusion_rays - before;
                    if (m == 0)
                        rays_shortcut += rays;
                    else
                        rays_forced += rays;
                }
                split += a.catcher_hit;
                differ += memcmp(a.catcher, b.catcher, sizeof a.catcher) != 0 ||
                          memcmp(a.radiance, b.radiance, sizeof a.radiance) != 0 ||
                          memcmp(a.matte, b.matte, sizeof a.matte) != 0;
            }
    printf("shadow catcher shortcut (%s sampler): %d split samples, %lld rays against %lld "
           "with the second path always traced\n",
           kind == SUNLIT__SAMPLER_SOBOL ? "Sobol" : "independent", split,
           (long long)rays_shortcut, (long long)rays_forced);
    CHECK(split >= PIXELS);
    CHECK(differ == 0);
    /* The ground is most of the frame: a third fewer rays or better. */
    CHECK(rays_shortcut * 3 < rays_forced * 2);
}

static void test_holdout(sunlit_scene *scene)
{
    film *f = malloc(sizeof *f);
    CHECK(f != NULL);
    if (!f)
        return;
    set_switches(scene, 1, 1, 1);
    render(scene, 1, 1, f);
    int ground = 0, not_hole = 0, ratio_not_one = 0;
    for (int py = 0; py < HEIGHT; ++py)
        for (int px = 0; px < WIDTH; ++px) {
            int i = py * WIDTH + px, in_shadow, in_light, near;
            if (!footprint(px, py, &in_shadow, &in_light, &near) || near)
                continue;
            ++ground;
            for (int c = 0; c < 4; ++c)
                not_hole += f->combined[4 * i + c] != 0.0f;
            for (int c = 0; c < 3; ++c)
                ratio_not_one += f->ratio[3 * i + c] != 1.0f;
        }
    CHECK(ground >= 100);
    CHECK(not_hole == 0);
    CHECK(ratio_not_one == 0);
    free(f);
}

static void test_bad_input(sunlit_scene *scene)
{
    CHECK_STATUS(sunlit_scene_set_instance_shadow_catcher(scene, GROUND, 2),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "shadow_catcher 2") != NULL);
    CHECK_STATUS(sunlit_scene_set_instance_shadow_catcher(scene, 99, 1),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_set_instance_shadow_catcher(NULL, GROUND, 1),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 5);
    p.shadow_catcher_pass = 2;
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render *render = NULL;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "shadow_catcher_pass 2") != NULL);
    CHECK(render == NULL);
    p.shadow_catcher_pass = 0;
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    float pixel[4];
    CHECK_STATUS(sunlit_render_read_pass(render, (sunlit_pass)7, pixel, 4, 0, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_destroy(render);
}

int main(void)
{
    sunlit_scene *scene = scene_with_sun();
    film *plain = malloc(sizeof *plain);
    CHECK(scene && plain);
    if (scene && plain) {
        test_without_catcher(scene, plain);
        test_shadow(scene, plain);
        /* The independent sampler's stream is a state, not dimensions
         * addressed per bounce: the catcher's path gets the same numbers
         * from a copy of it. */
        sampler = SUNLIT_SAMPLER_INDEPENDENT;
        test_without_catcher(scene, plain);
        test_shadow(scene, plain);
        sampler = SUNLIT_SAMPLER_SOBOL;
        test_shortcut(scene, SUNLIT__SAMPLER_SOBOL);
        test_shortcut(scene, SUNLIT__SAMPLER_INDEPENDENT);
        test_approximate(scene);
        test_shadow_invisible(scene);
        test_holdout(scene);
        test_bad_input(scene);
    }
    free(plain);
    sunlit_scene_destroy(scene);
    return check_report("test_shadow_catcher");
}
