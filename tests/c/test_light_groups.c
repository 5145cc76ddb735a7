/*
 * test_light_groups.c — light groups (sunlit_scene_set_lamp_light_group,
 * _instance_light_group, _environment_light_groups; params.light_groups;
 * sunlit_render_read_light_group) on the render tests' scene
 * (render_scene.h: a ground and a cube under a sky) with a sun lamp, a
 * point lamp and a cube that glows: the map in group 0, the sun lamp in 1,
 * the point lamp in 2, the cube's emission in 3.
 *   - every source in a group: the four groups add up to the combined pass
 *     on every pixel (1e-5 relative);
 *   - each group against a render of its source alone (the others' light
 *     switched off: the sky black, the lamps at power 0, the cube without
 *     emission): the frame's mean within 2 % (the two renders draw
 *     differently, so the same light by other samples);
 *   - a source in no group (the point lamp at -1) is in combined only: the
 *     groups add up to combined less the point lamp's light alone;
 *   - a group the render does not keep (light_groups 2: groups 2 and 3
 *     dropped) is refused when read, and combined is unchanged;
 *   - the film's bytes: 36 a pixel per group;
 *   - bad input: group 32, -2, params.light_groups 33, a missing lamp.
 */
#include "check.h"
#include "render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 40, HEIGHT = 30, PIXELS = WIDTH * HEIGHT, SAMPLES = 64, GROUPS = 4 };
enum { GROUND = 0, CUBE = 1 };

typedef struct sources {
    int sky, sun, point, glow; /* each on (1) or off (0) */
} sources;

typedef struct frame {
    float combined[PIXELS * 4];
    float groups[GROUPS][PIXELS * 3];
    size_t film_bytes;
} frame;

/* The scene with the chosen sources lit, its lamps' ids in sun / point. */
static sunlit_scene *build(sources on, int *sun, int *point)
{
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_LAMBERT;
    mp.color_rgb[0] = mp.color_rgb[1] = mp.color_rgb[2] = 0.6;
    mp.emission_rgb[0] = on.glow ? 2.0 : 0.0;
    mp.emission_rgb[1] = on.glow ? 1.2 : 0.0;
    mp.emission_rgb[2] = on.glow ? 0.4 : 0.0;
    sunlit_material *glow = NULL;
    CHECK_OK(sunlit_material_create(&mp, &glow));
    sunlit_scene *scene = NULL;
    CHECK_OK(render_scene_create_with(NULL, glow, &scene));
    sunlit_material_destroy(glow);
    if (!scene)
        return NULL;
    if (!on.sky)
        CHECK_OK(sunlit_scene_set_environment(scene, NULL));
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.power = on.sun ? 3.0 : 0.0;
    /* Its +Z (towards the sun) tilted 40 degrees from the zenith. */
    const double t = 40.0 * RENDER_SCENE_PI / 180.0;
    const double rotation[16] = {1, 0, 0, 0, 0, cos(t), -sin(t), 0,
                                 0, sin(t), cos(t), 0, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, rotation, sizeof rotation);
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, sun));
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_POINT;
    lamp.power = on.point ? 400.0 : 0.0;
    lamp.radius = 0.2;
    lamp.color_rgb[0] = 0.6;
    lamp.color_rgb[2] = 1.0;
    lamp.lamp_to_world[3] = 2.0;
    lamp.lamp_to_world[7] = -1.5;
    lamp.lamp_to_world[11] = 2.0;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lamp, point));
    CHECK_OK(sunlit_scene_set_environment_light_groups(scene, 0, 0));
    CHECK_OK(sunlit_scene_set_lamp_light_group(scene, *sun, 1));
    CHECK_OK(sunlit_scene_set_lamp_light_group(scene, *point, 2));
    CHECK_OK(sunlit_scene_set_instance_light_group(scene, CUBE, 3));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

static void render(sunlit_scene *scene, int groups, uint64_t seed, frame *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, seed);
    p.light_groups = groups;
    sunlit_render *render = NULL;
    memset(out, 0, sizeof *out);
    CHECK_OK(render_scene_run(scene, &p, &render));
    if (!render)
        return;
    CHECK_OK(sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, out->combined, 4, 0, 0));
    for (int g = 0; g < groups; ++g)
        CHECK_OK(sunlit_render_read_light_group(render, g, out->groups[g], 3, 0, 0));
    if (groups < GROUPS) {
        float scratch[PIXELS * 3];
        CHECK_STATUS(sunlit_render_read_light_group(render, groups, scratch, 3, 0, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "light group") != NULL);
    }
    out->film_bytes = render_scene_film_bytes(render);
    sunlit_render_destroy(render);
}

static double mean3(const float *image, int stride)
{
    double sum = 0.0;
    for (int i = 0; i < PIXELS; ++i)
        sum += image[stride * i] + image[stride * i + 1] + image[stride * i + 2];
    return sum / (3.0 * PIXELS);
}

int main(void)
{
    frame *all = malloc(sizeof *all), *alone = malloc(sizeof *alone);
    frame *dropped = malloc(sizeof *dropped);
    CHECK(all && alone && dropped);
    int sun, point;
    sunlit_scene *scene = all && alone && dropped ? build((sources){1, 1, 1, 1}, &sun, &point)
                                                  : NULL;
    if (scene) {
        render(scene, GROUPS, 7, all);
        /* The groups add up to combined. */
        int differ = 0;
        for (int i = 0; i < PIXELS; ++i)
            for (int c = 0; c < 3; ++c) {
                double sum = 0.0;
                for (int g = 0; g < GROUPS; ++g)
                    sum += all->groups[g][3 * i + c];
                double want = all->combined[4 * i + c];
                differ += fabs(sum - want) > 1e-5 * want + 1e-7;
            }
        CHECK(differ == 0);
        CHECK(all->film_bytes == (size_t)PIXELS * (213u + 36u * GROUPS));
        /* Each group against its source alone. */
        const sources single[GROUPS] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
        for (int g = 0; g < GROUPS; ++g) {
            int s2, p2;
            sunlit_scene *lone = build(single[g], &s2, &p2);
            if (!lone)
                continue;
            render(lone, GROUPS, 21, alone);
            double group_mean = mean3(all->groups[g], 3), lone_mean = mean3(alone->combined, 4);
            printf("light group %d: mean %.5f, its source alone %.5f (ratio %.4f)\n", g,
                   group_mean, lone_mean, group_mean / lone_mean);
            CHECK(lone_mean > 0.0);
            CHECK(fabs(group_mean / lone_mean - 1.0) <= 0.02);
            sunlit_scene_destroy(lone);
        }
        /* The point lamp in no group: combined keeps it, the groups not. */
        CHECK_OK(sunlit_scene_set_lamp_light_group(scene, point, -1));
        CHECK_OK(sunlit_scene_commit(scene));
        render(scene, GROUPS, 7, dropped);
        int combined_same = memcmp(dropped->combined, all->combined, sizeof all->combined) == 0;
        CHECK(combined_same);
        double point_alone = mean3(all->groups[2], 3), sum_groups = 0.0;
        for (int g = 0; g < GROUPS; ++g)
            sum_groups += mean3(dropped->groups[g], 3);
        CHECK(mean3(dropped->groups[2], 3) == 0.0);
        CHECK(fabs(sum_groups - (mean3(all->combined, 4) - point_alone)) <=
              1e-5 * mean3(all->combined, 4));
        /* A render that keeps two groups: the others unread, combined the same. */
        render(scene, 2, 7, dropped);
        CHECK(memcmp(dropped->combined, all->combined, sizeof all->combined) == 0);
        CHECK(dropped->film_bytes == (size_t)PIXELS * (213u + 36u * 2u));
        /* Bad input. */
        CHECK_STATUS(sunlit_scene_set_lamp_light_group(scene, sun, SUNLIT_MAX_LIGHT_GROUPS),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "light group 32") != NULL);
        CHECK_STATUS(sunlit_scene_set_instance_light_group(scene, CUBE, -2),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK_STATUS(sunlit_scene_set_environment_light_groups(scene, 0, 40),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "sun's") != NULL);
        CHECK_STATUS(sunlit_scene_set_lamp_light_group(scene, 77, 0),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, SAMPLES, 7);
        p.light_groups = SUNLIT_MAX_LIGHT_GROUPS + 1;
        sunlit_camera_params camera;
        render_scene_camera(&camera);
        sunlit_render *render_bad = NULL;
        CHECK_STATUS(sunlit_render_create(scene, &camera, &p, &render_bad),
                     SUNLIT_ERROR_INVALID_ARGUMENT);
        CHECK(strstr(sunlit_last_error(), "light_groups 33") != NULL);
    }
    sunlit_scene_destroy(scene);
    free(all);
    free(alone);
    free(dropped);
    return check_report("test_light_groups");
}
