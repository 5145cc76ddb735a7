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
 *   - on an opaque film, alpha 1 less the share of the pixel's samples that
 *     met the held-out cube (of either kind, the two renders again equal
 *     bit for bit): 0 on it, 1 everywhere else, the sky in colour, as Cycles keeps a holdout's alpha without Film >
 *     Transparent;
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

static void render(sunlit_material *cube, int hold_instance, int film_transparent,
                   float *combined)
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
    p.film_transparent = film_transparent;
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
    float *held_opaque = malloc(sizeof(float) * PIXELS * 4);
    float *holdout_opaque = malloc(sizeof(float) * PIXELS * 4);
    sunlit_material *white = NULL, *black = NULL, *hole = NULL, *mixed = NULL;
    CHECK(lambert_img && held && holdout_img && quarter && held_opaque && holdout_opaque);
    CHECK_OK(render_scene_lambert(0.8, &white));
    CHECK_OK(render_scene_lambert(0.0, &black));
    hole = material(SUNLIT_MATERIAL_HOLDOUT, NULL, NULL, 0.5);
    mixed = white && hole ? material(SUNLIT_MATERIAL_MIX, white, hole, 0.25) : NULL;
    if (lambert_img && held && holdout_img && quarter && held_opaque && holdout_opaque && white &&
        black && hole && mixed) {
        /* The material alone: black, no emission. */
        const double wo[3] = {0.0, 0.6, 0.8}, wi[3] = {0.6, 0.0, 0.8};
        double value[3] = {1, 1, 1}, emitted[3] = {1, 1, 1};
        CHECK_OK(sunlit_material_evaluate(hole, wo, wi, value));
        CHECK_OK(sunlit_material_emission(hole, wo, emitted));
        CHECK(value[0] == 0.0 && value[1] == 0.0 && value[2] == 0.0);
        CHECK(emitted[0] == 0.0 && emitted[1] == 0.0 && emitted[2] == 0.0);

        render(white, 0, 1, lambert_img);
        render(black, 1, 1, held);
        render(hole, 0, 1, holdout_img);
        render(mixed, 0, 1, quarter);
        render(black, 1, 0, held_opaque);
        render(hole, 0, 0, holdout_opaque);
        CHECK(memcmp(held, holdout_img, sizeof(float) * PIXELS * 4) == 0);
        CHECK(memcmp(held_opaque, holdout_opaque, sizeof(float) * PIXELS * 4) == 0);

        /* The cube's image: pixels the held-out render leaves transparent
         * and the Lambert render covers. */
        int cube_pixels = 0, alpha_right = 0, sky_pixels = 0, opaque_wrong = 0, sky_dark = 0;
        double lit = 0.0, quartered = 0.0;
        for (int i = 0; i < PIXELS; ++i) {
            int in_cube = held[4 * i + 3] == 0.0f && lambert_img[4 * i + 3] == 1.0f;
            int in_sky = lambert_img[4 * i + 3] == 0.0f;
            const float *o = held_opaque + 4 * i;
            /* The share of the pixel's samples that met the cube: those
             * the Lambert render covers and the held-out one does not (the
             * renders draw the same camera rays). */
            float cube_share = lambert_img[4 * i + 3] - held[4 * i + 3];
            opaque_wrong += fabsf(o[3] - (1.0f - cube_share)) > 1e-6f;
            sky_pixels += in_sky;
            sky_dark += in_sky && !(o[0] > 0.0f && o[1] > 0.0f && o[2] > 0.0f);
            if (!in_cube)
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
        printf("holdout material, opaque film: %d pixels of wrong alpha (1 less the cube's "
               "share); %d sky pixels, %d of them black\n",
               opaque_wrong, sky_pixels, sky_dark);
        CHECK(cube_pixels > 20);
        CHECK(opaque_wrong == 0);
        CHECK(sky_pixels > 20 && sky_dark == 0);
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
    free(held_opaque);
    free(holdout_opaque);
    return check_report("test_holdout_material");
}
