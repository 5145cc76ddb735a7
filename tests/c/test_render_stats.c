/*
 * test_render_stats.c — "model only what the scene requires": the render's
 * account of where its image's energy came from (sunlit_render_stats), on
 * scenes whose answer is known in closed form.
 *
 *   - A closed Lambertian box of albedo rho whose walls emit Le, seen from
 *     inside: light reaches the eye after k scatterings with radiance
 *     Le rho^k (the Neumann series of L = Le + rho L, total Le / (1 - rho)),
 *     so energy_by_depth[k] / energy_total = (1 - rho) rho^k, and the
 *     smallest max_bounces that keeps 99.5% is the smallest B with
 *     1 - rho^(B + 2) >= 0.995 (max_bounces B keeps depths 0 .. B + 1):
 *     for rho = 0.5, B = 6. All of it is "emission".
 *   - A plane under a sun lamp only, the camera seeing nothing but the
 *     plane: all energy at depth 1 ("direct light"), all of it parallel,
 *     recommended max_bounces 0.
 *   - The same plane under a uniform map only: all of it "environment".
 * And the rule that keeps a running render's scene alive: commit is
 * refused with SUNLIT_ERROR_BUSY while a render of the scene runs, and
 * accepted once it ended.
 */
#include "check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double IDENTITY4[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

/* The six faces of the cube [-1, 1]^3 as 12 triangles, wound so that their
 * front side faces inwards. */
static void inward_cube(float positions[24], uint32_t indices[36])
{
    for (int i = 0; i < 8; ++i) {
        positions[3 * i] = (i & 1) ? 1.0f : -1.0f;
        positions[3 * i + 1] = (i & 2) ? 1.0f : -1.0f;
        positions[3 * i + 2] = (i & 4) ? 1.0f : -1.0f;
    }
    /* Outward-facing quads (counter-clockwise seen from outside), then
     * each triangle reversed. */
    static const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; ++f) {
        const uint32_t *q = quads[f];
        const uint32_t tri[6] = {q[0], q[2], q[1], q[0], q[3], q[2]};
        memcpy(indices + 6 * f, tri, sizeof tri);
    }
}

static sunlit_material *lambert(double albedo, double emission)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    for (int k = 0; k < 3; ++k) {
        p.color_rgb[k] = albedo;
        p.emission_rgb[k] = emission;
    }
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(&p, &m));
    return m;
}

static void add_mesh(sunlit_scene *scene, const float *positions, int64_t vertices,
                     const uint32_t *indices, int64_t triangles)
{
    sunlit_mesh_params mp;
    sunlit_mesh_params_init(&mp);
    mp.vertex_count = vertices;
    mp.positions = positions;
    mp.triangle_count = triangles;
    mp.indices = indices;
    int mesh = -1, instance = -1;
    CHECK_OK(sunlit_scene_add_mesh(scene, &mp, &mesh));
    CHECK_OK(sunlit_scene_add_instance(scene, mesh, IDENTITY4, &instance));
}

static void run(sunlit_scene *scene, const sunlit_camera_params *camera, int max_bounces,
                int samples, sunlit_render_stats *stats)
{
    sunlit_render_params rp;
    sunlit_render_params_init(&rp);
    rp.width = 24;
    rp.height = 16;
    rp.samples = samples;
    rp.max_bounces = max_bounces;
    rp.rr_start_bounce = 3;
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, camera, &rp, &render));
    CHECK_OK(sunlit_render_run(render));
    sunlit_render_stats_init(stats);
    CHECK_OK(sunlit_render_get_stats(render, stats));
    sunlit_render_destroy(render);
}

static void test_closed_box(void)
{
    const double rho = 0.5, le = 1.0;
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert(rho, le);
    int index = -1;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    float positions[24];
    uint32_t indices[36];
    inward_cube(positions, indices);
    add_mesh(scene, positions, 8, indices, 12);
    CHECK_OK(sunlit_scene_commit(scene));

    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera); /* at the centre, looking down -Z */
    camera.clip_start = 0.01;
    sunlit_render_stats stats;
    run(scene, &camera, 16, 64, &stats);

    CHECK(stats.energy_total > 0.0);
    /* Emission only: nothing else lights the box. */
    CHECK_NEAR(stats.energy_emission / stats.energy_total, 1.0, 1e-9);
    CHECK(stats.energy_environment == 0.0 && stats.energy_parallel == 0.0 &&
          stats.energy_lamps == 0.0 && stats.energy_background == 0.0);
    /* The depth profile (1 - rho) rho^k. Depth 0 (the walls' own emission,
     * seen directly) is exact; deeper ones are Monte Carlo estimates with
     * a relative error of a few per cent at this sample count. */
    CHECK_NEAR(stats.energy_by_depth[0] / stats.energy_total, 1.0 - rho, 0.02);
    for (int k = 1; k <= 4; ++k)
        CHECK_NEAR(stats.energy_by_depth[k] / stats.energy_total, (1.0 - rho) * pow(rho, k),
                   0.15 * (1.0 - rho) * pow(rho, k) + 0.003);
    /* 1 - rho^(B + 2) >= 0.995 first at B = 6 for rho = 1/2 (0.9961; B = 5
     * keeps 0.9922, far enough from 0.995 for the noise above). */
    CHECK(stats.recommended_max_bounces == 6);
    sunlit_scene_destroy(scene);
}

/* A camera 2 units above the plane z = 0 looking straight down, seeing
 * only the plane (a 20 x 20 square under a 50 mm lens). */
static void camera_down(sunlit_camera_params *camera)
{
    sunlit_camera_params_init(camera);
    memcpy(camera->camera_to_world, IDENTITY4, sizeof IDENTITY4);
    camera->camera_to_world[11] = 2.0; /* looks down -Z from z = 2 */
}

static sunlit_scene *plane_scene(void)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    sunlit_material *m = lambert(0.8, 0.0);
    int index = -1;
    CHECK_OK(sunlit_scene_add_material(scene, m, &index));
    sunlit_material_destroy(m);
    static const float positions[12] = {-10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0};
    static const uint32_t indices[6] = {0, 1, 2, 0, 2, 3};
    add_mesh(scene, positions, 4, indices, 2);
    return scene;
}

static void test_plane_under_sun(void)
{
    sunlit_scene *scene = plane_scene();
    sunlit_lamp_params lp;
    sunlit_lamp_params_init(&lp);
    lp.type = SUNLIT_LAMP_SUN;
    lp.power = 3.0;
    lp.angle_deg = 0.0;
    memcpy(lp.lamp_to_world, IDENTITY4, sizeof IDENTITY4); /* from the zenith */
    int lamp = -1;
    CHECK_OK(sunlit_scene_add_lamp(scene, &lp, &lamp));
    CHECK_OK(sunlit_scene_commit(scene));
    sunlit_camera_params camera;
    camera_down(&camera);
    sunlit_render_stats stats;
    run(scene, &camera, 8, 4, &stats);
    CHECK(stats.energy_total > 0.0);
    CHECK_NEAR(stats.energy_parallel / stats.energy_total, 1.0, 1e-9);
    CHECK_NEAR(stats.energy_by_depth[1] / stats.energy_total, 1.0, 1e-9);
    CHECK(stats.recommended_max_bounces == 0);
    /* Every pixel sees rho E / pi of a delta sun at the zenith: the total
     * is that luminance times the pixel count times the samples. */
    CHECK_NEAR(stats.energy_total / (24.0 * 16.0 * 4.0), 0.8 * 3.0 / 3.14159265358979323846,
               1e-4);
    sunlit_scene_destroy(scene);
}

static void test_plane_under_map(void)
{
    sunlit_scene *scene = plane_scene();
    float *rgb = malloc(64 * 32 * 3 * sizeof *rgb);
    CHECK(rgb != NULL);
    for (int i = 0; i < 64 * 32 * 3; ++i)
        rgb[i] = 1.0f;
    sunlit_image *map = NULL;
    CHECK_OK(sunlit_image_create(64, 32, rgb, &map));
    free(rgb);
    sunlit_environment *env = NULL;
    CHECK_OK(sunlit_environment_create(map, NULL, NULL, &env));
    sunlit_image_destroy(map);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    sunlit_environment_destroy(env);
    CHECK_OK(sunlit_scene_commit(scene));
    sunlit_camera_params camera;
    camera_down(&camera);
    sunlit_render_stats stats;
    run(scene, &camera, 8, 16, &stats);
    CHECK(stats.energy_total > 0.0);
    CHECK_NEAR(stats.energy_environment / stats.energy_total, 1.0, 1e-9);
    /* The plane sees only the sky: direct light, nothing deeper. */
    CHECK_NEAR(stats.energy_by_depth[1] / stats.energy_total, 1.0, 1e-9);
    CHECK(stats.recommended_max_bounces == 0);
    sunlit_scene_destroy(scene);
}

static void test_commit_while_rendering(void)
{
    sunlit_scene *scene = plane_scene();
    CHECK_OK(sunlit_scene_commit(scene));
    sunlit_camera_params camera;
    camera_down(&camera);
    sunlit_render_params rp;
    sunlit_render_params_init(&rp);
    rp.width = 64;
    rp.height = 64;
    rp.samples = 1 << 20; /* runs until cancelled */
    sunlit_render *render = NULL;
    CHECK_OK(sunlit_render_create(scene, &camera, &rp, &render));
    CHECK_OK(sunlit_render_start(render));
    /* Staging is allowed (the render does not see it); commit is not. */
    double moved[16];
    memcpy(moved, IDENTITY4, sizeof moved);
    moved[11] = 0.5;
    CHECK_OK(sunlit_scene_set_instance_transform(scene, 0, moved));
    /* BUSY, not a bad argument: the same call succeeds once the render
     * has ended. */
    CHECK_STATUS(sunlit_scene_commit(scene), SUNLIT_ERROR_BUSY);
    CHECK(strstr(sunlit_last_error(), "running") != NULL);
    CHECK(strcmp(sunlit_status_name(SUNLIT_ERROR_BUSY), "SUNLIT_ERROR_BUSY") == 0);
    CHECK_OK(sunlit_render_cancel(render));
    CHECK_STATUS(sunlit_render_wait(render), SUNLIT_ERROR_CANCELLED);
    CHECK_OK(sunlit_scene_commit(scene)); /* the render has ended */
    sunlit_render_destroy(render);
    sunlit_scene_destroy(scene);
}

int main(void)
{
    test_commit_while_rendering();
    test_closed_box();
    test_plane_under_sun();
    test_plane_under_map();
    return check_report("test_render_stats");
}
