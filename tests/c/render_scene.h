/*
 * render_scene.h — a small scene for the render's tests and benchmarks,
 * through the public API only: a grey Lambertian ground quad and a
 * lighter cube on it, under a smooth synthetic sky (an equirectangular
 * map whose radiance grows with elevation, dim below the horizon), seen
 * by a perspective camera from above and in front.
 */
#ifndef SUNLIT_TEST_RENDER_SCENE_H
#define SUNLIT_TEST_RENDER_SCENE_H

#include "sunlit.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define RENDER_SCENE_PI 3.14159265358979323846

/* The common ending of the tests' scene builders: commit `scene` if `s` is
 * still SUNLIT_OK and hand it out in *out; otherwise destroy it and pass the
 * first failure on. */
static inline sunlit_status render_scene_commit_or_destroy(sunlit_scene *scene, sunlit_status s,
                                                           sunlit_scene **out)
{
    if (s == SUNLIT_OK)
        s = sunlit_scene_commit(scene);
    if (s != SUNLIT_OK) {
        sunlit_scene_destroy(scene);
        return s;
    }
    *out = scene;
    return SUNLIT_OK;
}

/* A row-major camera-to-world matrix in Blender's convention (looks down
 * its -Z, +Y up) at `eye` looking at `target`, world +Z up. */
static inline void render_scene_look_at(const double eye[3], const double target[3],
                                        double m[16])
{
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int i = 0; i < 3; ++i)
        f[i] /= fl;
    const double up[3] = {0.0, 0.0, 1.0};
    double r[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2],
                   f[0] * up[1] - f[1] * up[0]};
    double rl = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int i = 0; i < 3; ++i)
        r[i] /= rl;
    double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                   r[0] * f[1] - r[1] * f[0]};
    memset(m, 0, 16 * sizeof *m);
    for (int i = 0; i < 3; ++i) {
        m[i * 4 + 0] = r[i];
        m[i * 4 + 1] = u[i];
        m[i * 4 + 2] = -f[i];
        m[i * 4 + 3] = eye[i];
    }
    m[15] = 1.0;
}

/* The sky: width x height equirect, radiance 0.5 + 1.5 sin(elevation) above
 * the horizon (bluish), 0.1 below; sun > 0 makes pixel (20, 10) a small
 * bright light of that radiance (not extracted: lit by the map itself). */
static inline sunlit_status render_scene_sky_sun(int width, int height, double sun,
                                                 sunlit_environment **out)
{
    float *rgb = malloc((size_t)width * height * 3 * sizeof *rgb);
    if (!rgb)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int y = 0; y < height; ++y) {
        double elevation = RENDER_SCENE_PI / 2 - (y + 0.5) * RENDER_SCENE_PI / height;
        double v = elevation > 0 ? 0.5 + 1.5 * sin(elevation) : 0.1;
        for (int x = 0; x < width; ++x) {
            float *p = rgb + ((size_t)y * width + x) * 3;
            p[0] = (float)(0.8 * v);
            p[1] = (float)(0.9 * v);
            p[2] = (float)(1.0 * v);
            if (sun > 0.0 && x == 20 && y == 10)
                p[0] = p[1] = p[2] = (float)sun;
        }
    }
    sunlit_image *image = NULL;
    sunlit_status status = sunlit_image_create_from_buffer(width, height, 3, 0, 0, rgb, &image);
    free(rgb);
    if (status != SUNLIT_OK)
        return status;
    status = sunlit_environment_create(image, NULL, NULL, out);
    sunlit_image_destroy(image);
    return status;
}

static inline sunlit_status render_scene_sky(int width, int height, sunlit_environment **out)
{
    return render_scene_sky_sun(width, height, 0.0, out);
}

static inline sunlit_status render_scene_lambert(double albedo, sunlit_material **out)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = albedo;
    return sunlit_material_create(&p, out);
}

/* The committed scene on `device` (NULL = the default device), its cube
 * of `cube_material` (NULL: Lambertian 0.8; the caller keeps its own). */
static inline sunlit_status render_scene_create_with(sunlit_device *device,
                                                     sunlit_material *cube_material,
                                                     sunlit_scene **out)
{
    sunlit_scene *scene = NULL;
    sunlit_status s = sunlit_scene_create(device, &scene);
    if (s != SUNLIT_OK)
        return s;
    sunlit_material *ground = NULL, *box = NULL;
    int index;
    if ((s = render_scene_lambert(0.5, &ground)) != SUNLIT_OK ||
        (s = sunlit_scene_add_material(scene, ground, &index)) != SUNLIT_OK ||
        (!cube_material && (s = render_scene_lambert(0.8, &box)) != SUNLIT_OK) ||
        (s = sunlit_scene_add_material(scene, cube_material ? cube_material : box, &index)) !=
            SUNLIT_OK)
        goto done;
    /* Ground: 20 x 20 at z = 0, material 0. */
    const float quad[] = {-10, -10, 0, 10, -10, 0, 10, 10, 0, -10, 10, 0};
    const uint32_t quad_indices[] = {0, 1, 2, 0, 2, 3};
    /* Unit cube [-0.5, 0.5]^2 x [0, 1], material 1, counter-clockwise from
     * outside. */
    const float cube[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0,
                          -0.5f, -0.5f, 1, 0.5f, -0.5f, 1, 0.5f, 0.5f, 1, -0.5f, 0.5f, 1};
    const uint32_t cube_indices[] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                     1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    sunlit_mesh_params mesh;
    int mesh_id, instance_id;
    const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    sunlit_mesh_params_init(&mesh);
    mesh.vertex_count = 4;
    mesh.positions = quad;
    mesh.triangle_count = 2;
    mesh.indices = quad_indices;
    mesh.material = 0;
    if ((s = sunlit_scene_add_mesh(scene, &mesh, &mesh_id)) != SUNLIT_OK ||
        (s = sunlit_scene_add_instance(scene, mesh_id, identity, &instance_id)) != SUNLIT_OK)
        goto done;
    sunlit_mesh_params_init(&mesh);
    mesh.vertex_count = 8;
    mesh.positions = cube;
    mesh.triangle_count = 12;
    mesh.indices = cube_indices;
    mesh.material = 1;
    if ((s = sunlit_scene_add_mesh(scene, &mesh, &mesh_id)) != SUNLIT_OK ||
        (s = sunlit_scene_add_instance(scene, mesh_id, identity, &instance_id)) != SUNLIT_OK)
        goto done;
    sunlit_environment *sky = NULL;
    if ((s = render_scene_sky(64, 32, &sky)) != SUNLIT_OK)
        goto done;
    s = sunlit_scene_set_environment(scene, sky);
    sunlit_environment_destroy(sky);
done:
    sunlit_material_destroy(ground);
    sunlit_material_destroy(box);
    return render_scene_commit_or_destroy(scene, s, out);
}

/* The committed scene on `device` (NULL = the default device). */
static inline sunlit_status render_scene_create(sunlit_device *device, sunlit_scene **out)
{
    return render_scene_create_with(device, NULL, out);
}

/* The render tests' parameters: width x height at `samples`, 3 bounces,
 * 16-pixel tiles, seed `seed`, the library's defaults otherwise. */
static inline sunlit_render_params render_scene_params(int width, int height, int samples,
                                                       uint64_t seed)
{
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = width;
    p.height = height;
    p.samples = samples;
    p.max_bounces = 3;
    p.tile_size = 16;
    p.seed = seed;
    return p;
}

/* The camera: 50 mm from (0, -5, 2.5) at (0, 0, 0.4); the top rows of the
 * image see the sky. */
static inline void render_scene_camera(sunlit_camera_params *camera)
{
    sunlit_camera_params_init(camera);
    const double eye[3] = {0.0, -5.0, 2.5}, target[3] = {0.0, 0.0, 0.4};
    render_scene_look_at(eye, target, camera->camera_to_world);
    camera->focal_length_mm = 30.0;
}

/* A render of `scene` through render_scene_camera with `params`, run to
 * its end: *out the render (the caller destroys it), or NULL and the
 * first failure. */
static inline sunlit_status render_scene_run(sunlit_scene *scene,
                                             const sunlit_render_params *params,
                                             sunlit_render **out)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    *out = NULL;
    sunlit_status s = sunlit_render_create(scene, &camera, params, out);
    if (s == SUNLIT_OK && (s = sunlit_render_run(*out)) != SUNLIT_OK) {
        sunlit_render_destroy(*out);
        *out = NULL;
    }
    return s;
}

/* The film's bytes of a render (sunlit_render_stats.film_bytes), 0 when
 * the stats cannot be read. */
static inline size_t render_scene_film_bytes(const sunlit_render *render)
{
    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    return sunlit_render_get_stats(render, &stats) == SUNLIT_OK ? stats.film_bytes : 0;
}

/* A render of `scene` through render_scene_camera with `params`: *mean the
 * mean of its Combined colour over pixels and channels, *var_of_mean that
 * mean's variance from the Variance pass (the pixels' variances of their
 * means, the pixels independent); both 0 when the render fails, whose
 * status is returned. */
static inline sunlit_status render_scene_image_mean(sunlit_scene *scene,
                                                    const sunlit_render_params *params,
                                                    double *mean, double *var_of_mean)
{
    size_t pixels = (size_t)params->width * (size_t)params->height;
    float *rgba = malloc(sizeof(float) * 4 * pixels), *var = malloc(sizeof(float) * 3 * pixels);
    sunlit_render *render = NULL;
    sunlit_status s = rgba && var ? render_scene_run(scene, params, &render)
                                  : SUNLIT_ERROR_OUT_OF_MEMORY;
    *mean = *var_of_mean = 0.0;
    if (s == SUNLIT_OK &&
        (s = sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, rgba, 4, 0, 0)) == SUNLIT_OK &&
        (s = sunlit_render_read_pass(render, SUNLIT_PASS_VARIANCE, var, 3, 0, 0)) == SUNLIT_OK) {
        for (size_t i = 0; i < pixels; ++i)
            for (int c = 0; c < 3; ++c) {
                *mean += rgba[4 * i + c];
                *var_of_mean += var[3 * i + c];
            }
        *mean /= 3.0 * (double)pixels;
        *var_of_mean /= 9.0 * (double)pixels * (double)pixels;
    }
    sunlit_render_destroy(render);
    free(rgba);
    free(var);
    return s;
}

/* The ground point (z = 0, within the quad's 9.5 of its 10 half-width)
 * seen through image point (u, v) in pixels, top row first, of a width x
 * height render through render_scene_camera (30 mm on the default 36 mm
 * wide sensor, width-fit): g its x and y, *depth its distance along the
 * camera's view axis. 0 when the ray misses the ground ahead. */
static inline int render_scene_ground_point(double u, double v, int width, int height,
                                            double g[2], double *depth)
{
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    const double *m = camera.camera_to_world;
    double half = 0.5 * 36.0 / 30.0;
    double cx = (u / width * 2.0 - 1.0) * half;
    double cy = (1.0 - v / height * 2.0) * half * height / width;
    double d[3];
    for (int r = 0; r < 3; ++r)
        d[r] = m[4 * r] * cx + m[4 * r + 1] * cy - m[4 * r + 2];
    if (!(d[2] < 0.0))
        return 0;
    double t = -m[11] / d[2];
    g[0] = m[3] + t * d[0];
    g[1] = m[7] + t * d[1];
    *depth = t; /* d's component along the view axis is 1 */
    return fabs(g[0]) < 9.5 && fabs(g[1]) < 9.5;
}

#endif
