/*
 * test_data_passes.c — sunlit_render_params.data_passes and the passes it
 * keeps (SUNLIT_PASS_DEPTH, _INSTANCE_ID, _MATERIAL_INDEX: Cycles' Z,
 * IndexOB and IndexMA before the add-on maps ids to pass indices), on the
 * render tests' scene (render_scene.h: the ground, instance 0 of material
 * 0, and the cube, instance 1 of material 1, under a sky), rendered with a
 * 0.01 px filter so that each pixel's first sample goes through its centre:
 *   - on the ground, the depth is the ground point's distance along the
 *     camera's view axis (computed here from the camera alone), within the
 *     range the filter's 0.01 px reach gives it (and 1e-5 relative), the
 *     ids 0 and 0; on the cube's pixels the ids 1 and 1, and
 *     a depth nearer than the ground's behind it; where the sky is seen,
 *     1e10 and -1;
 *   - the camera not seeing the cube: the ground's depth and ids behind
 *     it, also where the camera ray meets the cube's bottom face, which
 *     lies on the ground (a pass-through from just past that face would
 *     miss the ground); the cube held out: 1e10 and -1 there;
 *   - the film's bytes: 36 a pixel more (213 + 36);
 *   - bad input: data_passes 2, and a data pass read from a render
 *     without them, refused naming the field;
 *   - the mist pass (params.mist): see test_mist; the UV pass: test_uv; the
 *     AO pass: test_ao; the normal pass: test_surface_normal.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 40, HEIGHT = 28, PIXELS = WIDTH * HEIGHT };
enum { GROUND = 0, CUBE = 1 };

typedef struct data {
    float depth[PIXELS], instance[PIXELS], material[PIXELS];
    size_t film_bytes;
} data;

static sunlit_render_params params(int data_passes)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, 2, 3);
    p.filter_width_px = 0.01;
    p.data_passes = data_passes;
    return p;
}

static void render(sunlit_scene *scene, data *out)
{
    sunlit_render_params p = params(1);
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_DEPTH, out->depth, 1, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_INSTANCE_ID, out->instance, 1, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_MATERIAL_INDEX, out->material, 1, 0,
                                     0));
    out->film_bytes = render_scene_film_bytes(render);
    sunlit_render_destroy(render);
}

static void test_scene(sunlit_scene *scene)
{
    data *seen = malloc(sizeof *seen), *unseen = malloc(sizeof *unseen);
    data *held = malloc(sizeof *held);
    CHECK(seen && unseen && held);
    if (!seen || !unseen || !held) {
        free(seen);
        free(unseen);
        free(held);
        return;
    }
    render(scene, seen);
    CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, CUBE, 0));
    CHECK_OK(sunlit_scene_commit(scene));
    render(scene, unseen);
    CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, CUBE, 1));
    CHECK_OK(sunlit_scene_set_instance_holdout(scene, CUBE, 1));
    CHECK_OK(sunlit_scene_commit(scene));
    render(scene, held);
    CHECK_OK(sunlit_scene_set_instance_holdout(scene, CUBE, 0));
    CHECK_OK(sunlit_scene_commit(scene));

    int ground = 0, depth_wrong = 0, ground_ids_wrong = 0, cube = 0, cube_wrong = 0;
    int sky = 0, sky_wrong = 0, unseen_wrong = 0, held_wrong = 0, other = 0;
    for (int y = 0; y < HEIGHT; ++y)
        for (int x = 0; x < WIDTH; ++x) {
            int i = y * WIDTH + x;
            double g[2], expected = 0.0, lo = 1e30, hi = -1e30;
            int on_ground = render_scene_ground_point(x + 0.5, y + 0.5, WIDTH, HEIGHT, g,
                                                      &expected);
            /* The first sample lands within the 0.01 px filter's reach of
             * the centre: the depths at its corners bound it. */
            for (int k = 0; k < 4; ++k) {
                double corner;
                if (render_scene_ground_point(x + 0.5 + (k & 1 ? 0.01 : -0.01),
                                              y + 0.5 + (k & 2 ? 0.01 : -0.01), WIDTH, HEIGHT,
                                              g, &corner)) {
                    lo = corner < lo ? corner : lo;
                    hi = corner > hi ? corner : hi;
                }
            }
            lo -= 1e-5 * lo;
            hi += 1e-5 * hi;
            if (seen->instance[i] == (float)GROUND) {
                ++ground;
                depth_wrong += !on_ground || !(seen->depth[i] >= lo && seen->depth[i] <= hi);
                ground_ids_wrong += seen->material[i] != 0.0f;
            } else if (seen->instance[i] == (float)CUBE) {
                ++cube;
                /* The ground the cube hides lies farther; with the camera
                 * not seeing the cube, it is what the pixel shows. */
                cube_wrong += seen->material[i] != 1.0f ||
                              !(on_ground && seen->depth[i] < expected);
                unseen_wrong += unseen->instance[i] != (float)GROUND ||
                                unseen->material[i] != 0.0f ||
                                !(unseen->depth[i] >= lo && unseen->depth[i] <= hi);
                held_wrong += held->instance[i] != -1.0f || held->material[i] != -1.0f ||
                              held->depth[i] != 1e10f;
            } else if (seen->instance[i] == -1.0f) {
                ++sky;
                sky_wrong += seen->depth[i] != 1e10f || seen->material[i] != -1.0f ||
                             on_ground;
            } else {
                ++other;
            }
        }
    printf("data passes: %d ground, %d cube and %d sky pixels\n", ground, cube, sky);
    CHECK(ground >= 300 && cube >= 30 && sky >= 40);
    CHECK(other == 0);
    CHECK(depth_wrong == 0);
    CHECK(ground_ids_wrong == 0);
    CHECK(cube_wrong == 0);
    CHECK(sky_wrong == 0);
    CHECK(unseen_wrong == 0);
    CHECK(held_wrong == 0);
    CHECK(seen->film_bytes == (size_t)PIXELS * (213u + 36u));
    free(seen);
    free(unseen);
    free(held);
}

static void test_bad_input(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = params(2);
    sunlit_render *render = NULL;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &render),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "data_passes 2") != NULL);
    p = params(0);
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &render));
    float buffer[PIXELS];
    CHECK_STATUS(sunlit_render_read_pass(render, SUNLIT_PASS_DEPTH, buffer, 1, 0, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "params.data_passes") != NULL);
    CHECK_STATUS(sunlit_render_write_exr(render, SUNLIT_PASS_INSTANCE_ID, "unused.exr"),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_render_destroy(render);
}

/* The mist pass (params.mist; start 3, depth 6, linear): on each ground
 * pixel, clamp((distance from the camera - 3) / 6, 0, 1) of the ground
 * point through its centre, within what the 0.01 px filter's reach gives;
 * 1 where the sky is seen (instance -1 in the data passes); quadratic is
 * the square of linear (the same samples); bad input refused. */
static void test_mist(sunlit_scene *scene)
{
    sunlit_render_params p = params(1);
    p.mist = 1;
    p.mist_start = 3.0;
    p.mist_depth = 6.0;
    p.mist_exponent = 1.0;
    float *linear = malloc(sizeof(float) * PIXELS), *square = malloc(sizeof(float) * PIXELS);
    float *ids = malloc(sizeof(float) * PIXELS);
    sunlit_render *render = NULL;
    CHECK(linear && square && ids);
    if (!linear || !square || !ids) {
        free(linear);
        free(square);
        free(ids);
        return;
    }
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (render) {
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_MIST, linear, 1, 0, 0));
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_INSTANCE_ID, ids, 1, 0, 0));
        sunlit_render_destroy(render);
    }
    p.mist_exponent = 2.0;
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (render) {
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_MIST, square, 1, 0, 0));
        sunlit_render_destroy(render);
    }
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    const double eye[3] = {camera.camera_to_world[3], camera.camera_to_world[7],
                           camera.camera_to_world[11]};
    int ground = 0, ground_wrong = 0, sky = 0, sky_wrong = 0, square_wrong = 0;
    for (int y = 0; y < HEIGHT; ++y)
        for (int x = 0; x < WIDTH; ++x) {
            int i = y * WIDTH + x;
            /* The mist over the filter's reach: its corners bound it. */
            double lo = 1.0, hi = 0.0, g[2], depth;
            int corners = 0;
            for (int k = 0; k < 4; ++k)
                if (render_scene_ground_point(x + 0.5 + (k & 1 ? 0.01 : -0.01),
                                              y + 0.5 + (k & 2 ? 0.01 : -0.01), WIDTH, HEIGHT,
                                              g, &depth)) {
                    double dx = g[0] - eye[0], dy = g[1] - eye[1], dz = -eye[2];
                    double m = (sqrt(dx * dx + dy * dy + dz * dz) - 3.0) / 6.0;
                    m = m < 0.0 ? 0.0 : m > 1.0 ? 1.0 : m;
                    lo = m < lo ? m : lo;
                    hi = m > hi ? m : hi;
                    ++corners;
                }
            if (ids[i] == (float)GROUND && corners == 4) {
                ++ground;
                ground_wrong += !(linear[i] >= lo - 1e-5 && linear[i] <= hi + 1e-5);
            } else if (ids[i] < 0.0f) {
                ++sky;
                sky_wrong += linear[i] != 1.0f;
            }
            square_wrong += fabsf(square[i] - linear[i] * linear[i]) > 1e-5f;
        }
    printf("mist: %d ground pixels (%d wrong), %d sky (%d wrong), quadratic %d wrong\n", ground,
           ground_wrong, sky, sky_wrong, square_wrong);
    CHECK(ground > 100 && ground_wrong == 0);
    CHECK(sky > 10 && sky_wrong == 0);
    CHECK(square_wrong == 0);
    sunlit_render *bad = NULL;
    p.mist_depth = 0.0;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &bad), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "mist_depth 0") != NULL);
    p = params(0);
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &bad));
    if (bad) {
        CHECK_STATUS(sunlit_render_read_pass(bad, SUNLIT_PASS_MIST, linear, 1, 0, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "params.mist") != NULL);
        sunlit_render_destroy(bad);
    }
    free(linear);
    free(square);
    free(ids);
}

/* The UV pass (params.uv_pass) of meshes without UVs (the render tests'
 * scene has none): 0, 0, 0 everywhere, as Cycles gives; refused when not
 * rendered. (Real UVs against Cycles: tests/blender/test_data_passes.py.) */
static void test_uv(sunlit_scene *scene)
{
    sunlit_render_params p = params(0);
    p.uv_pass = 1;
    float *uv = malloc(sizeof(float) * 3 * PIXELS);
    sunlit_render *render = NULL;
    CHECK(uv != NULL);
    if (!uv)
        return;
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (render) {
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_UV, uv, 3, 0, 0));
        int nonzero = 0;
        for (int i = 0; i < 3 * PIXELS; ++i)
            nonzero += uv[i] != 0.0f;
        CHECK(nonzero == 0);
        sunlit_render_destroy(render);
    }
    p.uv_pass = 0;
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (render) {
        CHECK_STATUS(sunlit_render_read_pass(render, SUNLIT_PASS_UV, uv, 3, 0, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "params.uv_pass") != NULL);
        sunlit_render_destroy(render);
    }
    free(uv);
}

/* The AO pass (params.ao_pass, ao_distance 1): the combined pass bit for
 * bit the render's without it, with either sampler; 0 where the sky is
 * seen; 1 exactly on open ground far from the cube (nothing within 1 unit
 * above a flat ground), below 1 beside the cube's foot; bad input refused. */
static void test_ao(sunlit_scene *scene)
{
    float *ao = malloc(sizeof(float) * 3 * PIXELS);
    float *with = malloc(sizeof(float) * 4 * PIXELS), *without = malloc(sizeof(float) * 4 * PIXELS);
    float *ids = malloc(sizeof(float) * PIXELS);
    CHECK(ao && with && without && ids);
    for (int sampler = 0; ao && with && without && ids && sampler < 2; ++sampler) {
        sunlit_render_params p = params(1);
        p.samples = 16;
        p.sampler = sampler ? SUNLIT_SAMPLER_SOBOL : SUNLIT_SAMPLER_INDEPENDENT;
        sunlit_render *render = NULL;
        CHECK_OK(render_scene_run(scene, &p, &render));
        if (render) {
            CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, without, 4, 0, 0));
            sunlit_render_destroy(render);
        }
        p.ao_pass = 1;
        p.ao_distance = 1.0;
        CHECK_OK(render_scene_run(scene, &p, &render));
        if (!render)
            continue;
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, with, 4, 0, 0));
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_AO, ao, 3, 0, 0));
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_INSTANCE_ID, ids, 1, 0, 0));
        sunlit_render_destroy(render);
        CHECK(memcmp(with, without, sizeof(float) * 4 * PIXELS) == 0);
        int sky = 0, sky_wrong = 0, open_ground = 0, occluded = 0;
        double g[2], depth;
        for (int y = 0; y < HEIGHT; ++y)
            for (int x = 0; x < WIDTH; ++x) {
                int i = y * WIDTH + x;
                if (ids[i] < 0.0f) {
                    ++sky;
                    sky_wrong += ao[3 * i] != 0.0f;
                } else if (ids[i] == (float)GROUND &&
                           render_scene_ground_point(x + 0.5, y + 0.5, WIDTH, HEIGHT, g,
                                                     &depth)) {
                    /* The cube's footprint is |x|, |y| <= 0.5. */
                    double far = fmax(fabs(g[0]), fabs(g[1]));
                    if (far > 2.0)
                        open_ground += ao[3 * i] == 1.0f;
                    else if (far < 0.7)
                        occluded += ao[3 * i] < 1.0f;
                }
            }
        printf("ao (%s): %d sky pixels (%d wrong), %d open ground at 1, %d beside the cube "
               "below 1\n",
               sampler ? "sobol" : "independent", sky, sky_wrong, open_ground, occluded);
        CHECK(sky > 10 && sky_wrong == 0);
        CHECK(open_ground > 100);
        CHECK(occluded > 3);
    }
    sunlit_render_params p = params(0);
    p.ao_pass = 1;
    p.ao_distance = 0.0;
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render *bad = NULL;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &bad), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "ao_distance 0") != NULL);
    free(ao);
    free(with);
    free(without);
    free(ids);
}

/* The normal pass (params.normal_pass): (0, 0, 1) on every ground pixel
 * (its normal faces the camera above it), a unit axis on the cube's
 * pixels, 0 where the sky is seen; refused when not rendered. */
static void test_surface_normal(sunlit_scene *scene)
{
    sunlit_render_params p = params(1);
    p.normal_pass = 1;
    float *normal = malloc(sizeof(float) * 3 * PIXELS), *ids = malloc(sizeof(float) * PIXELS);
    sunlit_render *render = NULL;
    CHECK(normal && ids);
    if (normal && ids)
        CHECK_OK(render_scene_run(scene, &p, &render));
    if (render) {
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_SURFACE_NORMAL, normal, 3, 0, 0));
        CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_INSTANCE_ID, ids, 1, 0, 0));
        sunlit_render_destroy(render);
        int ground = 0, ground_wrong = 0, cube = 0, cube_wrong = 0, sky_wrong = 0;
        for (int i = 0; i < PIXELS; ++i) {
            const float *n = normal + 3 * i;
            float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            if (ids[i] == (float)GROUND) {
                /* Every sample of the pixel on the ground: its normal exact. */
                ++ground;
                ground_wrong += !(n[0] == 0.0f && n[1] == 0.0f && n[2] == 1.0f) &&
                                len > 0.999f; /* an outline pixel averages two */
            } else if (ids[i] == (float)CUBE) {
                ++cube;
                cube_wrong += !(len > 0.999f ? fmaxf(fabsf(n[0]), fmaxf(fabsf(n[1]),
                                                                      fabsf(n[2]))) > 0.999f
                                             : 1);
            } else {
                sky_wrong += n[0] != 0.0f || n[1] != 0.0f || n[2] != 0.0f;
            }
        }
        printf("surface normal: %d ground pixels (%d wrong), %d cube (%d wrong), sky %d wrong\n",
               ground, ground_wrong, cube, cube_wrong, sky_wrong);
        CHECK(ground > 100 && ground_wrong == 0);
        CHECK(cube > 10 && cube_wrong == 0);
        CHECK(sky_wrong == 0);
    }
    p.normal_pass = 0;
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (render && normal) {
        CHECK_STATUS(sunlit_render_read_pass(render, SUNLIT_PASS_SURFACE_NORMAL, normal, 3, 0, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "params.normal_pass") != NULL);
    }
    sunlit_render_destroy(render);
    free(normal);
    free(ids);
}

int main(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (scene) {
        test_scene(scene);
        test_bad_input(scene);
        test_mist(scene);
        test_uv(scene);
        test_ao(scene);
        test_surface_normal(scene);
    }
    sunlit_scene_destroy(scene);
    return check_report("test_data_passes");
}
