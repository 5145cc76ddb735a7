/*
 * test_transparent_glass.c — Cycles' Transparent Glass
 * (params.transparent_glass, transparent_glass_roughness, with
 * film_transparent) on the render tests' scene (render_scene.h: a ground and
 * a cube, here of glass, under a sky):
 *   - a cube of thin glass: the pixels that see the sky through it lose
 *     alpha, none gains colour (the same paths, bit for bit, with the
 *     background they reach through glass taken out), and no pixel gains
 *     alpha;
 *   - a rough dielectric cube (GGX alpha 0.3, above the 0.1 threshold):
 *     bit for bit the render without Transparent Glass; with the threshold
 *     at 0.5 it lets the sky through;
 *   - Transparent Glass without film_transparent changes nothing;
 *   - bad input: transparent_glass 2, a threshold of 1.5.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 36, PIXELS = WIDTH * HEIGHT, SAMPLES = 16 };

static sunlit_scene *glass_scene(sunlit_material_type type, double roughness)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = type;
    p.roughness = roughness;
    sunlit_material *glass = NULL;
    CHECK_OK(sunlit_material_create(&p, &glass));
    sunlit_scene *scene = NULL;
    if (glass)
        CHECK_OK(render_scene_create_with(NULL, glass, &scene));
    sunlit_material_destroy(glass);
    return scene;
}

static void render(sunlit_scene *scene, int transparent, int glass, double threshold,
                   float *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 4);
    p.film_transparent = transparent;
    p.transparent_glass = glass;
    p.transparent_glass_roughness = threshold;
    sunlit_render *r = NULL;
    memset(out, 0, sizeof(float) * PIXELS * 4);
    CHECK_OK(render_scene_run(scene, &p, &r));
    if (r) {
        CHECK_OK(sunlit_render_read_pass(r, SUNLIT_PASS_COMBINED, out, 4, 0, 0));
        sunlit_render_destroy(r);
    }
}

int main(void)
{
    float *off = malloc(sizeof(float) * PIXELS * 4), *on = malloc(sizeof(float) * PIXELS * 4);
    CHECK(off && on);
    sunlit_scene *thin = off && on ? glass_scene(SUNLIT_MATERIAL_THIN_GLASS, 0.0) : NULL;
    if (thin) {
        render(thin, 1, 0, 0.1, off);
        render(thin, 1, 1, 0.1, on);
        int clearer = 0, brighter = 0, alpha_up = 0;
        for (int i = 0; i < PIXELS; ++i) {
            clearer += on[4 * i + 3] < off[4 * i + 3];
            alpha_up += on[4 * i + 3] > off[4 * i + 3];
            for (int c = 0; c < 3; ++c)
                brighter += on[4 * i + c] > off[4 * i + c];
        }
        printf("transparent glass: %d pixels see the sky through the glass\n", clearer);
        CHECK(clearer > 20);
        CHECK(brighter == 0);
        CHECK(alpha_up == 0);
        /* Without a transparent film it changes nothing. */
        render(thin, 0, 0, 0.1, off);
        render(thin, 0, 1, 0.1, on);
        CHECK(memcmp(off, on, sizeof(float) * PIXELS * 4) == 0);
        sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 4);
        sunlit_camera_params camera;
        render_scene_camera(&camera);
        sunlit_render *bad = NULL;
        p.transparent_glass = 2;
        CHECK_STATUS(sunlit_render_create(thin, &camera, &p, &bad),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "transparent_glass 2") != NULL);
        p.transparent_glass = 1;
        p.transparent_glass_roughness = 1.5;
        CHECK_STATUS(sunlit_render_create(thin, &camera, &p, &bad),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "transparent_glass_roughness 1.5") != NULL);
    }
    sunlit_scene_destroy(thin);
    sunlit_scene *rough = off && on ? glass_scene(SUNLIT_MATERIAL_DIELECTRIC, 0.3) : NULL;
    if (rough) {
        render(rough, 1, 0, 0.1, off);
        render(rough, 1, 1, 0.1, on);
        CHECK(memcmp(off, on, sizeof(float) * PIXELS * 4) == 0);
        render(rough, 1, 1, 0.5, on);
        int clearer = 0;
        for (int i = 0; i < PIXELS; ++i)
            clearer += on[4 * i + 3] < off[4 * i + 3];
        CHECK(clearer > 20);
    }
    sunlit_scene_destroy(rough);
    free(off);
    free(on);
    return check_report("test_transparent_glass");
}
