/*
 * test_emission_sides.c — which sides of a surface emit
 * (sunlit_material_params.emission_two_sided): the render tests' ground and
 * cube (render_scene.h) without their sky, lit only by a 2 m emissive
 * card 2 m up:
 *   - a one-sided card facing up (its back to the ground) lights nothing:
 *     the image is exactly black;
 *   - a two-sided card facing up lights the ground as a card facing down
 *     does, within 4 standard errors of the image mean (its back emits the
 *     same radiance, and the light sample and the BSDF rays that hit its
 *     back both count it, with MIS);
 *   - a two-sided card facing down gives the one-sided card's image too;
 *   - emission_two_sided other than 0 or 1 is refused naming the field.
 */
#include "check.h"
#include "render_scene.h"
#include "scene_parts.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

enum { WIDTH = 48, HEIGHT = 32, SAMPLES = 32 };

/* The scene with one card of radiance 5, front up or down, one- or
 * two-sided. */
static sunlit_scene *card_scene(int facing_up, int two_sided)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    CHECK_OK(sunlit_scene_set_environment(scene, NULL));
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_EMISSION;
    p.emission_rgb[0] = p.emission_rgb[1] = p.emission_rgb[2] = 5.0;
    p.emission_two_sided = two_sided;
    sunlit_material *glow = parts_material(&p);
    int index = -1;
    CHECK_OK(sunlit_scene_add_material(scene, glow, &index));
    sunlit_material_destroy(glow);
    /* Counter-clockwise seen from the side it faces. */
    const float up[] = {-1, -1, 2, 1, -1, 2, 1, 1, 2, -1, 1, 2};
    const float down[] = {-1, -1, 2, -1, 1, 2, 1, 1, 2, 1, -1, 2};
    int instance = parts_add_quad(scene, facing_up ? up : down, index);
    /* The camera looks at the ground, not at the card. */
    CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, instance, 0));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void image_mean(sunlit_scene *scene, double *mean, double *var_of_mean)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 9);
    *mean = *var_of_mean = 0.0;
    if (scene)
        CHECK_OK(render_scene_image_mean(scene, &p, mean, var_of_mean));
}

int main(void)
{
    double facing[2], facing_var[2], away[2], away_var[2];
    for (int two = 0; two <= 1; ++two) {
        sunlit_scene *down = card_scene(0, two), *up = card_scene(1, two);
        image_mean(down, &facing[two], &facing_var[two]);
        image_mean(up, &away[two], &away_var[two]);
        sunlit_scene_destroy(down);
        sunlit_scene_destroy(up);
    }
    printf("card facing the ground: image mean %.5f one-sided, %.5f two-sided; facing away: "
           "%.5f one-sided, %.5f two-sided\n",
           facing[0], facing[1], away[0], away[1]);
    CHECK(facing[0] > 0.01);
    CHECK(away[0] == 0.0);
    double z = (away[1] - facing[0]) / sqrt(away_var[1] + facing_var[0]);
    double z_down = (facing[1] - facing[0]) / sqrt(facing_var[1] + facing_var[0]);
    printf("two-sided facing away against one-sided facing the ground: z = %.2f; two-sided "
           "facing it: z = %.2f\n", z, z_down);
    CHECK(fabs(z) < 4.0);
    CHECK(fabs(z_down) < 4.0);

    sunlit_material_params bad;
    sunlit_material_params_init(&bad);
    bad.type = SUNLIT_MATERIAL_EMISSION;
    bad.emission_two_sided = 2;
    sunlit_material *m = NULL;
    CHECK_STATUS(sunlit_material_create(&bad, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(m == NULL);
    CHECK(strstr(sunlit_last_error(), "emission_two_sided") != NULL);
    return check_report("test_emission_sides");
}
