/*
 * test_film_transparent.c — sunlit_render_params.film_transparent (Blender's
 * Film > Transparent), on the render tests' scene (render_scene.h: a ground
 * quad and a cube under a sky whose top rows the camera sees), the cube
 * Lambertian and then a white mirror:
 *   - where alpha is 0 the combined pass is exactly (0, 0, 0, 0), and the
 *     opaque film shows the sky there;
 *   - where alpha is 1 every pass is bit for bit the opaque film's: the sky
 *     still lights the scene, and the mirror still reflects it;
 *   - pixels on the horizon's edge (0 < alpha < 1) lose the sky's share
 *     only: darker than the opaque film's, never negative;
 *   - the opaque film's alpha is 1 everywhere, the sky included (Cycles);
 *   - the stats: the background's energy is gone from a Lambertian scene,
 *     and depths and sources still add up to the image;
 *   - 2 is refused naming the field, and a caller's struct of 0.2's size
 *     (before the field) renders an opaque film;
 *   - holdout (sunlit_scene_set_instance_holdout) on the cube: a hole where
 *     the camera saw it, with either film, and nothing else changed;
 *   - the cube unseen by the camera (sunlit_scene_set_instance_camera_
 *     visible): the camera sees past it, and nothing else changed.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 32, SAMPLES = 8, PIXELS = WIDTH * HEIGHT };

typedef struct film {
    float combined[PIXELS * 4];
    float albedo[PIXELS * 3];
    sunlit_render_stats stats;
} film;

static sunlit_render_params params(int transparent)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 11);
    p.film_transparent = transparent;
    return p;
}

static void render(sunlit_scene *scene, const sunlit_render_params *p, film *out)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(sunlit_render_create(scene, &camera, p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_run(render));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_ALBEDO, out->albedo, 3, 0, 0));
    sunlit_render_stats_init(&out->stats);
    CHECK_OK(sunlit_render_get_stats(render, &out->stats));
    sunlit_render_destroy(render);
}

/* The checks on one scene; `mirror` when the cube reflects the sky. */
static void check_scene(sunlit_scene *scene, const char *name, int mirror)
{
    sunlit_render_params opaque_params = params(0), transparent_params = params(1);
    film *opaque = malloc(sizeof *opaque), *transparent = malloc(sizeof *transparent);
    CHECK(opaque && transparent);
    if (!opaque || !transparent) {
        free(opaque);
        free(transparent);
        return;
    }
    render(scene, &opaque_params, opaque);
    render(scene, &transparent_params, transparent);

    int sky = 0, covered = 0, edge = 0, sky_not_clear = 0, sky_black_when_opaque = 0;
    int covered_differ = 0, edge_not_darker = 0, negative = 0, opaque_alpha_not_one = 0;
    for (int i = 0; i < PIXELS; ++i) {
        const float *o = opaque->combined + 4 * i, *t = transparent->combined + 4 * i;
        opaque_alpha_not_one += o[3] != 1.0f;
        for (int c = 0; c < 4; ++c)
            negative += t[c] < 0.0f;
        if (t[3] == 0.0f) {
            ++sky;
            sky_not_clear += t[0] != 0.0f || t[1] != 0.0f || t[2] != 0.0f;
            sky_black_when_opaque += o[0] + o[1] + o[2] <= 0.0f;
        } else if (t[3] == 1.0f) {
            ++covered;
            covered_differ += memcmp(o, t, 4 * sizeof *o) != 0 ||
                              memcmp(opaque->albedo + 3 * i, transparent->albedo + 3 * i,
                                     3 * sizeof(float)) != 0;
        } else {
            ++edge;
            edge_not_darker += !(t[0] + t[1] + t[2] < o[0] + o[1] + o[2]);
        }
    }
    printf("%s: %d sky, %d covered, %d edge pixels\n", name, sky, covered, edge);
    CHECK(sky >= WIDTH && covered >= PIXELS / 2); /* the frame holds both */
    CHECK(sky_not_clear == 0);
    CHECK(sky_black_when_opaque == 0);
    CHECK(covered_differ == 0);
    CHECK(edge_not_darker == 0);
    CHECK(negative == 0);
    CHECK(opaque_alpha_not_one == 0); /* an opaque film's background is opaque, as in Cycles */

    /* The stats: what the film holds, by depth and by source. */
    const sunlit_render_stats *s = &transparent->stats;
    double depths = 0.0;
    for (int d = 0; d < SUNLIT_RENDER_MAX_DEPTHS; ++d)
        depths += s->energy_by_depth[d];
    double sources = s->energy_background + s->energy_environment + s->energy_parallel +
                     s->energy_lamps + s->energy_emission;
    CHECK_REL(depths, s->energy_total, 1e-9);
    CHECK_REL(sources, s->energy_total, 1e-4);
    CHECK(s->energy_by_depth[0] == 0.0); /* nothing a camera ray sees directly */
    CHECK(opaque->stats.energy_by_depth[0] > 0.0);
    if (mirror) /* the sky in the mirror is the background seen along a delta path */
        CHECK(s->energy_background > 0.0 &&
              s->energy_background < opaque->stats.energy_background);
    else
        CHECK(s->energy_background == 0.0 && opaque->stats.energy_background > 0.0);
    CHECK_REL(s->energy_environment, opaque->stats.energy_environment, 1e-9);
    free(opaque);
    free(transparent);
}

static void test_params(sunlit_scene *scene)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render_params p = params(2);
    sunlit_render *refused = (sunlit_render *)1;
    CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &refused),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(refused == NULL);
    CHECK(strstr(sunlit_last_error(), "film_transparent") != NULL);

    /* A caller built against 0.2 passes the struct without the field: the
     * library reads an opaque film, whatever lies past the size it gave. */
    p = params(0);
    film *opaque = malloc(sizeof *opaque), *old = malloc(sizeof *old);
    CHECK(opaque && old);
    if (opaque && old) {
        render(scene, &p, opaque);
        p.film_transparent = 1;
        p.size = offsetof(sunlit_render_params, film_transparent);
        render(scene, &p, old);
        CHECK(memcmp(opaque->combined, old->combined, sizeof old->combined) == 0);
    }
    free(opaque);
    free(old);
}

/* Holdout (sunlit_scene_set_instance_holdout) on the cube, instance 1:
 * where the camera saw only the cube (its albedo before) the image is a
 * hole, (0, 0, 0, 0) with either film; where it saw only the ground it is
 * bit for bit as before (the cube still casts its shadow and lights the
 * ground); its outline loses coverage; a bad value or instance is
 * refused. */
static void test_holdout(sunlit_scene *scene)
{
    sunlit_render_params opaque_params = params(0), transparent_params = params(1);
    film *before = malloc(sizeof *before), *opaque = malloc(sizeof *opaque),
         *transparent = malloc(sizeof *transparent);
    CHECK(before && opaque && transparent);
    if (before && opaque && transparent) {
        render(scene, &transparent_params, before);
        CHECK_OK(sunlit_scene_set_instance_holdout(scene, 1, 1));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, &opaque_params, opaque);
        render(scene, &transparent_params, transparent);
        int held = 0, kept = 0, wrong = 0, partly = 0, misplaced = 0;
        for (int i = 0; i < PIXELS; ++i) {
            const float *b = before->combined + 4 * i, *o = opaque->combined + 4 * i,
                        *t = transparent->combined + 4 * i;
            int differs = memcmp(b, t, 4 * sizeof *b) != 0;
            /* Where each pixel looked, from its albedo before: the cube's
             * 0.8 alone (a hole now) or the ground's 0.5 alone (as it was). */
            float albedo = before->albedo[3 * i];
            if (fabsf(albedo - 0.8f) < 1e-5f)
                misplaced += !(differs && t[3] == 0.0f);
            else if (fabsf(albedo - 0.5f) < 1e-5f)
                misplaced += differs;
            if (differs && t[3] == 0.0f) {
                ++held; /* the cube's pixels: a hole in both films */
                wrong += t[0] != 0.0f || t[1] != 0.0f || t[2] != 0.0f || o[3] != 0.0f ||
                         o[0] != 0.0f || o[1] != 0.0f || o[2] != 0.0f;
            } else if (differs) {
                ++partly; /* its outline: some samples on it */
                wrong += !(t[3] < b[3]);
            } else {
                ++kept;
            }
        }
        printf("holdout: %d pixels held out, %d partly, %d kept\n", held, partly, kept);
        CHECK(held >= 50 && kept >= PIXELS / 2);
        CHECK(wrong == 0);
        CHECK(misplaced == 0);
        CHECK_OK(sunlit_scene_set_instance_holdout(scene, 1, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, &transparent_params, transparent);
        CHECK(memcmp(before->combined, transparent->combined, sizeof before->combined) == 0);
    }
    free(before);
    free(opaque);
    free(transparent);
    CHECK_STATUS(sunlit_scene_set_instance_holdout(scene, 1, 2), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "holdout") != NULL);
    CHECK_STATUS(sunlit_scene_set_instance_holdout(scene, 99, 1), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_scene_set_instance_holdout(NULL, 1, 1), SUNLIT_ERROR_INVALID_ARGUMENT);
}

/* The cube unseen by the camera (sunlit_scene_set_instance_camera_visible):
 * where the camera saw only the cube it now sees what lies behind, the
 * ground (its albedo, over the coverage) or the sky; where it saw only the
 * ground
 * nothing changes, bit for bit (the cube still shadows it); holdout on an
 * unseen instance makes no hole; a bad value is refused. */
static void test_camera_invisible(sunlit_scene *scene)
{
    sunlit_render_params p = params(1);
    film *before = malloc(sizeof *before), *after = malloc(sizeof *after),
         *held = malloc(sizeof *held);
    CHECK(before && after && held);
    if (before && after && held) {
        render(scene, &p, before);
        CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, 1, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, &p, after);
        CHECK_OK(sunlit_scene_set_instance_holdout(scene, 1, 1));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, &p, held);
        int behind = 0, wrong = 0;
        for (int i = 0; i < PIXELS; ++i) {
            float albedo = before->albedo[3 * i];
            const float *a = after->combined + 4 * i;
            if (fabsf(albedo - 0.8f) < 1e-5f) {
                ++behind;
                float now = after->albedo[3 * i];
                /* the ground's albedo over the share of samples that hit it
                 * (a miss's albedo is 0): ground, sky, or both */
                wrong += !(fabsf(now - 0.5f * a[3]) < 1e-5f);
            } else if (fabsf(albedo - 0.5f) < 1e-5f) {
                wrong += memcmp(before->combined + 4 * i, a, 4 * sizeof *a) != 0;
            }
        }
        printf("camera-invisible cube: %d pixels see past it\n", behind);
        CHECK(behind >= 50);
        CHECK(wrong == 0);
        CHECK(memcmp(after->combined, held->combined, sizeof held->combined) == 0);
        CHECK_OK(sunlit_scene_set_instance_holdout(scene, 1, 0));
        CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, 1, 1));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, &p, after);
        CHECK(memcmp(before->combined, after->combined, sizeof after->combined) == 0);
    }
    free(before);
    free(after);
    free(held);
    CHECK_STATUS(sunlit_scene_set_instance_camera_visible(scene, 1, 2),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "visible") != NULL);
    CHECK_STATUS(sunlit_scene_set_instance_camera_visible(scene, 99, 0),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
}

static sunlit_status white_mirror(sunlit_material **out)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.roughness = 0.0;
    p.fresnel_schlick = 1; /* F0 = 1: F = 1 at every angle */
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    return sunlit_material_create(&p, out);
}

int main(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (scene) {
        check_scene(scene, "lambertian cube", 0);
        test_params(scene);
        test_holdout(scene);
        test_camera_invisible(scene);
        sunlit_scene_destroy(scene);
    }
    sunlit_material *mirror = NULL;
    CHECK_OK(white_mirror(&mirror));
    scene = NULL;
    if (mirror)
        CHECK_OK(render_scene_create_with(NULL, mirror, &scene));
    sunlit_material_destroy(mirror);
    if (scene) {
        check_scene(scene, "mirror cube", 1);
        sunlit_scene_destroy(scene);
    }
    return check_report("test_film_transparent");
}
