/*
 * test_lamp_bounce_visibility.c — a light unseen by one kind of bounce
 * (sunlit_scene_set_lamp_bounce_visible for lamps, sunlit_scene_set_
 * instance_bounce_visible for an emissive quad; Blender's Ray Visibility >
 * Diffuse, Glossy on a light) on the render tests' scene (render_scene.h)
 * with the sky taken away, a Lambertian ground and a rough metal cube, lit
 * by one light at a time: an area lamp, a sun lamp, an emissive quad.
 * Cycles leaves the closures of the unseen kind out of the light's
 * evaluation (next-event estimation) and lets rays of that kind pass it
 * (BSDF sampling), so for each light:
 *   - unseen by diffuse: the ground's direct diffuse light is exactly 0
 *     (by both strategies), the image loses most of its light, and the
 *     cube's direct glossy light is bit for bit what it was;
 *   - unseen by glossy: the cube's direct glossy light is exactly 0 and
 *     the ground's direct diffuse light bit for bit what it was;
 *   - seen again: bit for bit the first image;
 * and bad input is refused naming the problem.
 */
#include "check.h"
#include "render_scene.h"
#include "scene_parts.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 32, HEIGHT = 24, PIXELS = WIDTH * HEIGHT, SAMPLES = 16 };
enum { GROUND = 0, CUBE = 1 };

typedef struct frame {
    float combined[PIXELS * 4];
    float diffuse_direct[PIXELS * 3];
    float glossy_direct[PIXELS * 3];
} frame;

static void render(sunlit_scene *scene, frame *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 7);
    p.light_passes = 1;
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_DIFFUSE_DIRECT, out->diffuse_direct, 3,
                                     0, 0));
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_GLOSSY_DIRECT, out->glossy_direct, 3, 0,
                                     0));
    sunlit_render_destroy(render);
}

static double sum(const float *values, int count)
{
    double s = 0.0;
    for (int i = 0; i < count; ++i)
        s += values[i];
    return s;
}

static double luminance_sum(const frame *f)
{
    double s = 0.0;
    for (int i = 0; i < PIXELS; ++i)
        s += f->combined[4 * i] + f->combined[4 * i + 1] + f->combined[4 * i + 2];
    return s;
}

/* The light's kind-of-bounce visibility switch under test. */
typedef sunlit_status (*set_visible_fn)(sunlit_scene *scene, int id, sunlit_bounce_ray ray,
                                        int visible);

static void check_light(sunlit_scene *scene, const char *name, set_visible_fn set_visible,
                        int id)
{
    frame *seen = malloc(sizeof *seen), *no_diffuse = malloc(sizeof *no_diffuse);
    frame *no_glossy = malloc(sizeof *no_glossy), *again = malloc(sizeof *again);
    CHECK(seen && no_diffuse && no_glossy && again);
    if (seen && no_diffuse && no_glossy && again) {
        render(scene, seen);

        CHECK_OK(set_visible(scene, id, SUNLIT_BOUNCE_DIFFUSE, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, no_diffuse);
        CHECK_OK(set_visible(scene, id, SUNLIT_BOUNCE_DIFFUSE, 1));
        CHECK_OK(set_visible(scene, id, SUNLIT_BOUNCE_GLOSSY, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, no_glossy);
        CHECK_OK(set_visible(scene, id, SUNLIT_BOUNCE_GLOSSY, 1));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, again);

        double diffuse_seen = sum(seen->diffuse_direct, 3 * PIXELS);
        double glossy_seen = sum(seen->glossy_direct, 3 * PIXELS);
        printf("%s: direct diffuse %.4g seen, %.4g unseen by diffuse; direct glossy %.4g seen, "
               "%.4g unseen by glossy; image %.4g seen, %.4g unseen by diffuse\n",
               name, diffuse_seen, sum(no_diffuse->diffuse_direct, 3 * PIXELS), glossy_seen,
               sum(no_glossy->glossy_direct, 3 * PIXELS), luminance_sum(seen),
               luminance_sum(no_diffuse));
        /* The scene is lit both ways to begin with. */
        CHECK(diffuse_seen > 0.0 && glossy_seen > 0.0);
        CHECK(sum(no_diffuse->diffuse_direct, 3 * PIXELS) == 0.0);
        CHECK(luminance_sum(no_diffuse) < 0.5 * luminance_sum(seen));
        CHECK(memcmp(seen->glossy_direct, no_diffuse->glossy_direct,
                     sizeof seen->glossy_direct) == 0);
        CHECK(sum(no_glossy->glossy_direct, 3 * PIXELS) == 0.0);
        CHECK(memcmp(seen->diffuse_direct, no_glossy->diffuse_direct,
                     sizeof seen->diffuse_direct) == 0);
        CHECK(memcmp(seen->combined, again->combined, sizeof seen->combined) == 0);
    }
    free(seen);
    free(no_diffuse);
    free(no_glossy);
    free(again);
}

static void look_down(double height, double lamp_to_world[16])
{
    const double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, height, 0, 0, 0, 1};
    memcpy(lamp_to_world, m, sizeof m);
}

int main(void)
{
    sunlit_material *metal = NULL;
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_CONDUCTOR;
    mp.fresnel_schlick = 1;
    mp.roughness = 0.3;
    mp.color_rgb[0] = mp.color_rgb[1] = mp.color_rgb[2] = 0.9;
    CHECK_OK(sunlit_material_create(&mp, &metal));
    sunlit_scene *scene = NULL;
    if (metal)
        CHECK_OK(render_scene_create_with(NULL, metal, &scene));
    if (scene) {
        /* No sky: each light alone. */
        CHECK_OK(sunlit_scene_set_environment(scene, NULL));

        /* An area lamp 4 m above the cube, facing down, unseen by the
         * camera (Cycles' default for the camera is seen; the image's
         * figures are then about what it lights). */
        sunlit_lamp_params lamp;
        sunlit_lamp_params_init(&lamp);
        lamp.type = SUNLIT_LAMP_AREA_RECTANGLE;
        lamp.power = 400.0;
        lamp.size_x = lamp.size_y = 2.0;
        lamp.visible_to_camera = 0;
        look_down(4.0, lamp.lamp_to_world);
        int area;
        CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &area));
        CHECK_OK(sunlit_scene_commit(scene));
        check_light(scene, "area lamp", sunlit_scene_set_lamp_bounce_visible, area);

        /* A sun straight above, 10 degrees across (a parallel light with a
         * disc that BSDF-sampled rays can meet). */
        CHECK_OK(sunlit_scene_remove_lamp(scene, area));
        sunlit_lamp_params_init(&lamp);
        lamp.type = SUNLIT_LAMP_SUN;
        lamp.power = 3.0;
        lamp.angle_deg = 10.0;
        look_down(0.0, lamp.lamp_to_world);
        int sun;
        CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &sun));
        CHECK_OK(sunlit_scene_commit(scene));
        check_light(scene, "sun lamp", sunlit_scene_set_lamp_bounce_visible, sun);

        /* An emissive quad 4 m up, facing down. */
        CHECK_OK(sunlit_scene_remove_lamp(scene, sun));
        sunlit_material_params ep;
        sunlit_material_params_init(&ep);
        ep.type = SUNLIT_MATERIAL_EMISSION;
        ep.emission_rgb[0] = ep.emission_rgb[1] = ep.emission_rgb[2] = 30.0;
        sunlit_material *glow = parts_material(&ep);
        int glow_index = -1;
        CHECK_OK(sunlit_scene_add_material(scene, glow, &glow_index));
        sunlit_material_destroy(glow);
        /* Counter-clockwise seen from below: it faces down. */
        const float facing_down[] = {-1, -1, 4, -1, 1, 4, 1, 1, 4, 1, -1, 4};
        int quad_id = parts_add_quad(scene, facing_down, glow_index);
        CHECK_OK(sunlit_scene_set_instance_camera_visible(scene, quad_id, 0));
        CHECK_OK(sunlit_scene_commit(scene));
        check_light(scene, "emissive quad", sunlit_scene_set_instance_bounce_visible, quad_id);

        /* Bad input. */
        int lamp_id;
        sunlit_lamp_params_init(&lamp);
        CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, &lamp_id));
        CHECK_STATUS(sunlit_scene_set_lamp_bounce_visible(scene, lamp_id, (sunlit_bounce_ray)3, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "ray 3") != NULL);
        CHECK_STATUS(sunlit_scene_set_lamp_bounce_visible(scene, lamp_id, SUNLIT_BOUNCE_GLOSSY, 2),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "visible 2") != NULL);
        CHECK_STATUS(sunlit_scene_set_lamp_bounce_visible(scene, 99, SUNLIT_BOUNCE_GLOSSY, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "no lamp 99") != NULL);
        CHECK_STATUS(sunlit_scene_set_lamp_bounce_visible(NULL, 0, SUNLIT_BOUNCE_GLOSSY, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK_OK(sunlit_scene_remove_lamp(scene, lamp_id));
        CHECK_STATUS(sunlit_scene_set_lamp_bounce_visible(scene, lamp_id, SUNLIT_BOUNCE_GLOSSY, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
    }
    sunlit_scene_destroy(scene);
    sunlit_material_destroy(metal);
    return check_report("test_lamp_bounce_visibility");
}
