/*
 * test_holdout_material.c — the Holdout shader (SUNLIT_MATERIAL_HOLDOUT) on
 * the render tests' scene (render_scene.h: a grey ground and a cube, here
 * of the material under test, under a sky):
 *   - a cube all Holdout renders bit for bit as a black cube held out as
 *     an instance (sunlit_scene_set_instance_holdout): alpha 0 and no light
 *     where the camera sees it, its shadow on the ground kept, black to
 *     every other ray (Cycles' holdout closure acts on camera rays only);
 *   - a cube a quarter Holdout (a MIX of a Lambert and a Holdout, weight
 *     0.25): alpha exactly 0.75 inside its image, its colour 0.75 of the
 *     all-Lambert cube's (within 2 % on the mean over its pixels, the two
 *     renders drawing their own paths), the ground unchanged far from it;
 *   - the material on its own: black (evaluate and sample give nothing),
 *     no emission.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 36, PIXELS = WIDTH * HEIGHT, SAMPLES = 64 };
enum { CUBE = 1 };

static sunlit_material *material(sunlit_material_type type, const sunlit_material *base,
                                 const sunlit_material *second, double weight)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = type;
    p.base = base;
    p.second = second;
    p.mix_weight = weight;
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(&p, &m));
    return m;
}

static void render(sunlit_material *cube, int hold_instance, float *combined)
{
    sunlit_scene *scene = NULL;
    memset(combined, 0, sizeof(float) * PIXELS * 4);
    CHECK_OK(render_scene_create_with(NULL, cube, &scene));
    if (!scene)
        return;
    if (hold_instance) {
        CHECK_OK(sunlit_scene_set_instance_holdout(scene, CUBE, 1));
        CHECK_OK(sunlit_scene_commit(scene));
    }
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 9);
    p.film_transparent = 1;
    sunlit_render *r = NULL;
    CHECK_OK(render_scene_run(scene, &p, &r));
    if (r) {
        CHECK_OK(sunlit_render_read_pass(r, SUNLIT_PASS_COMBINED, combined, 4, 0, 0));
        sunlit_render_destroy(r);
    }
    sunlit_scene_destroy(scene);
}

int main(void)
{
    float *lambert_img = malloc(sizeof(float) * PIXELS * 4);
    float *held = malloc(sizeof(float) * PIXELS * 4);
    float *holdout_img = malloc(sizeof(float) * PIXELS * 4);
    float *quarter = malloc(sizeof(float) * PIXELS * 4);
    sunlit_material *white = NULL, *black = NULL, *hole = NULL, *mixed = NULL;
    CHECK(lambert_img && held && holdout_img && quarter);
    CHECK_OK(render_scene_lambert(0.8, &white));
    CHECK_OK(render_scene_lambert(0.0, &black));
    hole = material(SUNLIT_MATERIAL_HOLDOUT, NULL, NULL, 0.5);
    mixed = white && hole ? material(SUNLIT_MATERIAL_MIX, white, hole, 0.25) : NULL;
    if (lambert_img && held && holdout_img && quarter && white && black && hole && mixed) {
        /* The material alone: black, no emission. */
        const double wo[3] = {0.0, 0.6, 0.8}, wi[3] = {0.6, 0.0, 0.8};
        double value[3] = {1, 1, 1}, emitted[3] = {1, 1, 1};
        CHECK_OK(sunlit_material_evaluate(hole, wo, wi, value));
        CHECK_OK(sunlit_material_emission(hole, wo, emitted));
        CHECK(value[0] == 0.0 && value[1] == 0.0 && value[2] == 0.0);
        CHECK(emitted[0] == 0.0 && emitted[1] == 0.0 && emitted[2] == 0.0);

        render(white, 0, lambert_img);
        render(black, 1, held);
        render(hole, 0, holdout_img);
        render(mixed, 0, quarter);
        CHECK(memcmp(held, holdout_img, sizeof(float) * PIXELS * 4) == 0);

        /* The cube's image: pixels the held-out render leaves transparent
         * and the Lambert render covers. */
        int cube_pixels = 0, alpha_right = 0;
        double lit = 0.0, quartered = 0.0;
        for (int i = 0; i < PIXELS; ++i) {
            if (!(held[4 * i + 3] == 0.0f && lambert_img[4 * i + 3] == 1.0f))
                continue;
            ++cube_pixels;
            alpha_right += quarter[4 * i + 3] == 0.75f;
            for (int c = 0; c < 3; ++c) {
                lit += lambert_img[4 * i + c];
                quartered += quarter[4 * i + c];
            }
        }
        double ratio = lit > 0.0 ? quartered / lit : 0.0;
        printf("holdout material: %d cube pixels, %d at alpha 0.75; colour ratio %.4f "
               "(want 0.75)\n",
               cube_pixels, alpha_right, ratio);
        CHECK(cube_pixels > 20);
        CHECK(alpha_right == cube_pixels);
        CHECK(fabs(ratio / 0.75 - 1.0) <= 0.02);
        /* The ground's bottom-left corner, far from the cube. */
        int corner = (HEIGHT - 2) * WIDTH + 2;
        CHECK(fabsf(quarter[4 * corner] - lambert_img[4 * corner]) <=
              0.05f * lambert_img[4 * corner]);
    }
    sunlit_material_destroy(white);
    sunlit_material_destroy(black);
    sunlit_material_destroy(hole);
    sunlit_material_destroy(mixed);
    free(lambert_img);
    free(held);
    free(holdout_img);
    free(quarter);
    return check_report("test_holdout_material");
}
