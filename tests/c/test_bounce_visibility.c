/*
 * test_bounce_visibility.c — an instance unseen by one kind of bounce ray
 * (sunlit_scene_set_instance_bounce_visible; Blender's Ray Visibility >
 * Diffuse, Glossy, Transmission) on the render tests' scene
 * (render_scene.h: a grey ground and a cube under a sky), with a sun lamp:
 *   - the cube unseen by diffuse rays: the camera still sees it, bit for bit
 *     as before on its own pixels' alpha, and it still casts its shadow (the
 *     shadowed ground stays darker than the median), but the ground's bounce rays pass it, so
 *     the light the cube sends the ground (the ground's diffuse indirect
 *     light) goes, and the sky behind it is seen instead;
 *   - unseen by glossy and by transmission rays only, in a scene that has
 *     no such lobes: the image is bit for bit the visible one;
 *   - visible again: bit for bit the first image;
 *   - bad input: a kind that is not a sunlit_bounce_ray, visible 2, an
 *     instance that does not exist.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 40, HEIGHT = 30, PIXELS = WIDTH * HEIGHT, SAMPLES = 32 };
enum { GROUND = 0, CUBE = 1 };

typedef struct frame {
    float combined[PIXELS * 4];
    float indirect[PIXELS * 3]; /* the diffuse indirect light, colour in */
} frame;

static void render(sunlit_scene *scene, frame *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 5);
    p.light_passes = 1;
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    float colour[PIXELS * 3];
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_DIFFUSE_INDIRECT, out->indirect, 3, 0,
                                     0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_DIFFUSE_COLOR, colour, 3, 0, 0));
    for (int i = 0; i < 3 * PIXELS; ++i)
        out->indirect[i] *= colour[i];
    sunlit_render_destroy(render);
}

int main(void)
{
    frame *seen = malloc(sizeof *seen), *unseen = malloc(sizeof *unseen);
    frame *other = malloc(sizeof *other), *again = malloc(sizeof *again);
    sunlit_scene *scene = NULL;
    CHECK(seen && unseen && other && again);
    if (seen && unseen && other && again)
        CHECK_OK(render_scene_create(NULL, &scene));
    if (scene) {
        sunlit_lamp_params lamp;
        sunlit_lamp_params_init(&lamp);
        lamp.type = SUNLIT_LAMP_SUN;
        lamp.power = 30.0; /* well above the sky, for a dark shadow */
        /* Its +Z (towards the sun) 40 degrees from the zenith towards +y,
         * behind the cube: the shadow falls towards the camera. */
        const double t = -40.0 * RENDER_SCENE_PI / 180.0;
        const double rotation[16] = {1, 0, 0, 0, 0, cos(t), -sin(t), 0,
                                     0, sin(t), cos(t), 0, 0, 0, 0, 1};
        memcpy(lamp.lamp_to_world, rotation, sizeof rotation);
        int sun;
        CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &sun));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, seen);

        CHECK_OK(sunlit_scene_set_instance_bounce_visible(scene, CUBE, SUNLIT_BOUNCE_DIFFUSE, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, unseen);
        int alpha_same = 1, shadow_kept = 1, shadowed = 0;
        double indirect_seen = 0.0, indirect_unseen = 0.0;
        for (int i = 0; i < PIXELS; ++i) {
            alpha_same &= seen->combined[4 * i + 3] == unseen->combined[4 * i + 3];
            for (int c = 0; c < 3; ++c) {
                indirect_seen += seen->indirect[3 * i + c];
                indirect_unseen += unseen->indirect[3 * i + c];
            }
        }
        /* The shadow: pixels whose combined light is below half the
         * median's in the visible render; they stay below three quarters
         * of it (the bounce rays that pass the cube now see some sky
         * behind it, as in Cycles). */
        float lums[PIXELS];
        int lit = 0;
        for (int i = 0; i < PIXELS; ++i)
            if (seen->combined[4 * i + 3] == 1.0f)
                lums[lit++] = seen->combined[4 * i] + seen->combined[4 * i + 1] +
                              seen->combined[4 * i + 2];
        float median = 0.0f, worst = 0.0f;
        if (lit > 0) {
            for (int a = 0; a < lit; ++a)
                for (int b = a + 1; b < lit; ++b)
                    if (lums[b] < lums[a]) {
                        float x = lums[a];
                        lums[a] = lums[b];
                        lums[b] = x;
                    }
            median = lums[lit / 2];
        }
        for (int i = 0; i < PIXELS; ++i) {
            float a = seen->combined[4 * i] + seen->combined[4 * i + 1] + seen->combined[4 * i + 2];
            float b = unseen->combined[4 * i] + unseen->combined[4 * i + 1] +
                      unseen->combined[4 * i + 2];
            if (seen->combined[4 * i + 3] == 1.0f && a < 0.5f * median) {
                ++shadowed;
                shadow_kept &= b < 0.75f * median;
                worst = fmaxf(worst, b / median);
            }
        }
        printf("bounce visibility: diffuse indirect light %.4f seen, %.4f unseen; %d shadowed "
               "pixels (below half the median), unseen at most %.3f of the median\n",
               indirect_seen, indirect_unseen, shadowed, worst);
        CHECK(alpha_same);
        CHECK(shadowed > 0 && shadow_kept);
        CHECK(indirect_unseen < 0.9 * indirect_seen);
        CHECK(memcmp(seen->combined, unseen->combined, sizeof seen->combined) != 0);

        CHECK_OK(sunlit_scene_set_instance_bounce_visible(scene, CUBE, SUNLIT_BOUNCE_DIFFUSE, 1));
        CHECK_OK(sunlit_scene_set_instance_bounce_visible(scene, CUBE, SUNLIT_BOUNCE_GLOSSY, 0));
        CHECK_OK(sunlit_scene_set_instance_bounce_visible(scene, GROUND,
                                                          SUNLIT_BOUNCE_TRANSMISSION, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, other);
        CHECK(memcmp(seen->combined, other->combined, sizeof seen->combined) == 0);
        CHECK_OK(sunlit_scene_set_instance_bounce_visible(scene, CUBE, SUNLIT_BOUNCE_GLOSSY, 1));
        CHECK_OK(sunlit_scene_set_instance_bounce_visible(scene, GROUND,
                                                          SUNLIT_BOUNCE_TRANSMISSION, 1));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, again);
        CHECK(memcmp(seen->combined, again->combined, sizeof seen->combined) == 0);

        CHECK_STATUS(sunlit_scene_set_instance_bounce_visible(scene, CUBE, (sunlit_bounce_ray)3,
                                                              0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "ray 3") != NULL);
        CHECK_STATUS(sunlit_scene_set_instance_bounce_visible(scene, CUBE, SUNLIT_BOUNCE_GLOSSY,
                                                              2),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "visible 2") != NULL);
        CHECK_STATUS(sunlit_scene_set_instance_bounce_visible(scene, 99, SUNLIT_BOUNCE_GLOSSY, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
    }
    sunlit_scene_destroy(scene);
    free(seen);
    free(unseen);
    free(other);
    free(again);
    return check_report("test_bounce_visibility");
}
