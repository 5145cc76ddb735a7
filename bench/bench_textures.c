/*
 * bench_textures.c — what image textures cost (docs/rendering.md,
 * "Textures"), through the public API:
 *
 *   memory  K image files (binary PPM, 8-bit RGB, side W) opened as
 *           textures and every one of them looked up: the texture cache's
 *           bytes (sunlit_texture_cache_memory) and the process's resident
 *           memory growth, each against the images' own bytes at their
 *           stored depth (the goal: at most 1.4x);
 *   scale   the same with textures of about 2 GB in all (--big), looked up
 *           from a render of a scene holding every one of them;
 *   time    a car-like scene (a ground and 24 blocks, coated paint over a
 *           Lambert base) rendered with textured materials (albedo image,
 *           roughness from an image's channel through Math, a tangent-space
 *           normal map) and with the same materials' constants, alternated
 *           in one run: seconds per sample and their ratio (the goal: at
 *           most 1.3x).
 *
 *   bench_textures [--quick] [--big] [--side S] [--folder DIR]
 *
 * --side S: the time figure's three images S x S instead of 1024 x 1024
 * (e.g. 16: they stay in the first-level cache, so the ratio is the
 * shading's arithmetic alone, without waiting for memory).
 *
 * Prints one line per figure and ends with texture_memory_ratio=X and
 * texture_time_ratio=Y.
 */
#include "bench_util.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

#define FAIL(...)                                                                              \
    do {                                                                                       \
        fprintf(stderr, "bench_textures: " __VA_ARGS__);                                       \
        fprintf(stderr, " (%s)\n", sunlit_last_error());                                       \
        exit(1);                                                                               \
    } while (0)

/* Resident memory now, bytes (/proc/self/statm's second field, pages). */
static double resident_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    long pages = 0, resident = 0;
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &resident) != 2)
            resident = 0;
        fclose(f);
    }
    return (double)resident * (double)sysconf(_SC_PAGESIZE);
}

static double peak_resident_bytes(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return (double)u.ru_maxrss * 1024.0; /* Linux: kilobytes */
}

/* A W x W binary PPM of a smooth pattern (each file its own phase). */
static void write_ppm(const char *path, int w, int seed)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        FAIL("cannot write %s", path);
    fprintf(f, "P6\n%d %d\n255\n", w, w);
    unsigned char *row = malloc((size_t)w * 3);
    for (int y = 0; y < w; ++y) {
        for (int x = 0; x < w; ++x) {
            double u = (double)x / w, v = (double)y / w;
            row[3 * x] = (unsigned char)(127.5 + 127.0 * sin(6.28318 * (3 * u + 0.1 * seed)));
            row[3 * x + 1] = (unsigned char)(127.5 + 127.0 * cos(6.28318 * (2 * v + 0.2 * seed)));
            row[3 * x + 2] = (unsigned char)((x ^ y ^ seed) & 0xFF);
        }
        fwrite(row, 1, (size_t)w * 3, f);
    }
    free(row);
    fclose(f);
}

static sunlit_texture *open_texture(const char *path, sunlit_texture_colorspace space)
{
    sunlit_texture_params p;
    sunlit_texture_params_init(&p);
    p.path = path;
    p.colorspace = space;
    sunlit_texture *t = NULL;
    if (sunlit_texture_create(&p, &t) != SUNLIT_OK)
        FAIL("cannot open %s", path);
    return t;
}

/* Open `count` files of side `side` and look each one up (every texture
 * is one tile of the whole image in the cache, so one lookup reads it).
 * Prints the images' bytes, the cache's and the resident growth. */
static double memory_figure(const char *folder, int count, int side, const char *what)
{
    char path[1024];
    for (int k = 0; k < count; ++k) {
        snprintf(path, sizeof path, "%s/texture-%d-%d.ppm", folder, side, k);
        if (access(path, R_OK) != 0)
            write_ppm(path, side, k);
    }
    int64_t cache_before = 0;
    sunlit_texture_cache_memory(&cache_before);
    double resident_before = resident_bytes();
    sunlit_texture **textures = calloc((size_t)count, sizeof *textures);
    double image_bytes = 0.0, t0 = bench_now();
    for (int k = 0; k < count; ++k) {
        snprintf(path, sizeof path, "%s/texture-%d-%d.ppm", folder, side, k);
        textures[k] = open_texture(path, SUNLIT_TEXTURE_SRGB);
        sunlit_texture_info info;
        sunlit_texture_info_init(&info);
        sunlit_texture_get_info(textures[k], &info);
        image_bytes += (double)info.image_bytes;
        double rgba[4];
        for (int s = 0; s < 16; ++s)
            sunlit_texture_lookup(textures[k], (s + 0.5) / 16, 0.37, SUNLIT_INTERPOLATION_LINEAR,
                                  SUNLIT_EXTENSION_REPEAT, rgba);
    }
    double seconds = bench_now() - t0;
    int64_t cache_after = 0;
    sunlit_texture_cache_memory(&cache_after);
    double resident_growth = resident_bytes() - resident_before;
    double cache = (double)(cache_after - cache_before);
    printf("%s: %d images of %d x %d x 3 (8-bit): %.1f MiB of pixels; texture cache %.1f MiB "
           "(%.3fx), resident growth %.1f MiB (%.3fx); opened and read in %.2f s; peak "
           "resident %.0f MiB\n",
           what, count, side, side, image_bytes / 1048576.0, cache / 1048576.0,
           cache / image_bytes, resident_growth / 1048576.0, resident_growth / image_bytes,
           seconds, peak_resident_bytes() / 1048576.0);
    for (int k = 0; k < count; ++k)
        sunlit_texture_destroy(textures[k]);
    free(textures);
    return fmax(cache, resident_growth) / image_bytes;
}

/* ---- time per sample ---------------------------------------------------- */

static sunlit_shader_op op(int opcode, int mode, int out, int i0, int i1)
{
    sunlit_shader_op o;
    sunlit_shader_op_init(&o);
    o.opcode = opcode;
    o.mode = mode;
    o.out = out;
    o.in[0] = i0;
    o.in[1] = i1;
    return o;
}

/* The mean over the texture of channel c (square: its square), from a
 * 64 x 64 grid of lookups: what the untextured scene's constants are, so
 * that both scenes scatter the same light on average and their paths are
 * as long. */
static double texture_mean(sunlit_texture *t, int c, int square)
{
    double sum = 0.0, rgba[4];
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            sunlit_texture_lookup(t, (x + 0.5) / 64, (y + 0.5) / 64, SUNLIT_INTERPOLATION_LINEAR,
                                  SUNLIT_EXTENSION_REPEAT, rgba);
            sum += square ? rgba[c] * rgba[c] : rgba[c];
        }
    return sum / 4096.0;
}

/* Coat (index 1.5) over Lambert: textured (albedo, roughness = G^2 of a
 * data image, a normal map) or the textures' means as constants. */
static sunlit_material *paint(sunlit_texture *albedo, sunlit_texture *data,
                              sunlit_texture *normals, int textured)
{
    sunlit_shader *shader = NULL;
    if (textured) {
        sunlit_shader_op ops[8];
        int n = 0;
        ops[n++] = op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1, -1);
        ops[n] = op(SUNLIT_OP_IMAGE, SUNLIT_INTERPOLATION_LINEAR, 1, 0, -1);
        ops[n++].resource = 0;
        ops[n] = op(SUNLIT_OP_IMAGE, SUNLIT_INTERPOLATION_LINEAR, 2, 0, -1);
        ops[n++].resource = 1;
        ops[n++] = op(SUNLIT_OP_SWIZZLE, 1 | 1 << 2 | 1 << 4 | 1 << 6, 3, 2, 2); /* G */
        ops[n - 1].in[2] = 2;
        ops[n - 1].in[3] = 2;
        ops[n++] = op(SUNLIT_OP_MATH, SUNLIT_MATH_MULTIPLY, 4, 3, 3);
        ops[n] = op(SUNLIT_OP_IMAGE, SUNLIT_INTERPOLATION_LINEAR, 5, 0, -1);
        ops[n++].resource = 2;
        ops[n] = op(SUNLIT_OP_NORMAL_MAP, 0, 6, 5, -1);
        ops[n++].resource = 0;
        sunlit_texture *textures[3] = {albedo, data, normals};
        const char *names[1] = {""};
        sunlit_shader_program p;
        sunlit_shader_program_init(&p);
        p.ops = ops;
        p.op_count = n;
        p.register_count = 7;
        p.textures = textures;
        p.texture_count = 3;
        p.attribute_names = names;
        p.attribute_count = 1;
        if (sunlit_shader_create(&p, &shader) != SUNLIT_OK)
            FAIL("the paint's program");
    }
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_LAMBERT;
    for (int c = 0; c < 3; ++c)
        mp.color_rgb[c] = texture_mean(albedo, c, 0);
    if (textured)
        mp.color_input = 1;
    sunlit_material *base = NULL, *coat = NULL;
    if (sunlit_material_create(&mp, &base) != SUNLIT_OK)
        FAIL("the paint's base");
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_COAT;
    mp.base = base;
    mp.ior = 1.5;
    mp.roughness = fmax(texture_mean(data, 1, 1), 1e-3);
    mp.coat_layering = 1;
    if (textured) {
        mp.roughness_input = 4;
        mp.shader = shader;
        mp.normal_input = 6;
    }
    if (sunlit_material_create(&mp, &coat) != SUNLIT_OK)
        FAIL("the paint");
    sunlit_material_destroy(base);
    sunlit_shader_destroy(shader);
    return coat;
}

/* A box from (x0, y0, 0) to (x1, y1, h), UVs per face, material 0. */
static void add_box(sunlit_scene *scene, float x0, float y0, float x1, float y1, float h)
{
    float p[8][3] = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0},
                     {x0, y0, h}, {x1, y0, h}, {x1, y1, h}, {x0, y1, h}};
    static const int faces[6][4] = {{4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5},
                                    {2, 3, 7, 6}, {3, 0, 4, 7}, {0, 3, 2, 1}};
    float positions[6 * 4 * 3], uvs[6 * 4 * 2];
    uint32_t indices[6 * 6];
    for (int f = 0; f < 6; ++f) {
        static const float corner_uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int c = 0; c < 4; ++c) {
            memcpy(positions + 3 * (4 * f + c), p[faces[f][c]], 3 * sizeof(float));
            memcpy(uvs + 2 * (4 * f + c), corner_uv[c], 2 * sizeof(float));
        }
        uint32_t b = (uint32_t)(4 * f);
        uint32_t tri[6] = {b, b + 1, b + 2, b, b + 2, b + 3};
        memcpy(indices + 6 * f, tri, sizeof tri);
    }
    sunlit_mesh_params m;
    sunlit_mesh_params_init(&m);
    m.vertex_count = 24;
    m.positions = positions;
    m.triangle_count = 12;
    m.indices = indices;
    m.uv_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    m.uvs = uvs;
    int mesh, instance;
    const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    if (sunlit_scene_add_mesh(scene, &m, &mesh) != SUNLIT_OK ||
        sunlit_scene_add_instance(scene, mesh, identity, &instance) != SUNLIT_OK)
        FAIL("a box");
}

static sunlit_scene *car_like(sunlit_material *material)
{
    sunlit_scene *scene = NULL;
    if (sunlit_scene_create(NULL, &scene) != SUNLIT_OK)
        FAIL("the scene");
    int index;
    sunlit_scene_add_material(scene, material, &index);
    add_box(scene, -6, -6, 6, 6, -0.01f); /* the ground, a flat box */
    for (int k = 0; k < 24; ++k) {
        float x = -2.5f + (float)(k % 6), y = -1.5f + (float)(k / 6);
        add_box(scene, x, y, x + 0.7f, y + 0.7f, 0.3f + 0.1f * (float)(k % 5));
    }
    float sky[32 * 16 * 3];
    for (int k = 0; k < 32 * 16 * 3; ++k)
        sky[k] = k / 3 < 32 * 8 ? 1.0f : 0.2f;
    sunlit_image *image = NULL;
    sunlit_environment *env = NULL;
    if (sunlit_image_create_from_buffer(32, 16, 3, 0, 0, sky, &image) != SUNLIT_OK ||
        sunlit_environment_create(image, NULL, NULL, &env) != SUNLIT_OK)
        FAIL("the sky");
    sunlit_scene_set_environment(scene, env);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(image);
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.power = 4.0;
    lamp.angle_deg = 0.5;
    const double c = sqrt(0.5);
    const double sun[16] = {c, 0, c, 0, 0, 1, 0, 0, -c, 0, c, 0, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, sun, sizeof sun);
    sunlit_scene_add_lamp(scene, &lamp, &index);
    if (sunlit_scene_commit(scene) != SUNLIT_OK)
        FAIL("commit");
    return scene;
}

static double last_rays_per_sample;

static double seconds_per_sample(sunlit_scene *scene, int samples)
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    /* From (0, -8, 5) looking at the origin. */
    double f[3] = {0, 8, -5}, l = sqrt(64.0 + 25.0);
    for (int k = 0; k < 3; ++k)
        f[k] /= l;
    double r[3] = {1, 0, 0}, u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2],
                                     r[0] * f[1] - r[1] * f[0]};
    double m[16] = {r[0], u[0], -f[0], 0, r[1], u[1], -f[1], -8, r[2], u[2], -f[2], 5,
                    0, 0, 0, 1};
    memcpy(camera.camera_to_world, m, sizeof m);
    camera.focal_length_mm = 35.0;
    sunlit_render_params params;
    sunlit_render_params_init(&params);
    params.width = 160;
    params.height = 90;
    params.samples = samples;
    params.max_bounces = 4;
    sunlit_render *render = NULL;
    if (sunlit_render_create(scene, &camera, &params, &render) != SUNLIT_OK)
        FAIL("render");
    double t0 = bench_now();
    if (sunlit_render_run(render) != SUNLIT_OK)
        FAIL("render run");
    double t = bench_now() - t0;
    sunlit_render_stats stats;
    sunlit_render_stats_init(&stats);
    sunlit_render_get_stats(render, &stats);
    last_rays_per_sample = (double)(stats.intersection_rays + stats.occlusion_rays) / samples;
    sunlit_render_destroy(render);
    return t / samples;
}

int main(int argc, char **argv)
{
    int quick = 0, big = 0, side = 1024;
    const char *folder = "/tmp";
    for (int k = 1; k < argc; ++k) {
        if (!strcmp(argv[k], "--quick"))
            quick = 1;
        else if (!strcmp(argv[k], "--big"))
            big = 1;
        else if (!strcmp(argv[k], "--folder") && k + 1 < argc)
            folder = argv[++k];
        else if (!strcmp(argv[k], "--side") && k + 1 < argc)
            side = atoi(argv[++k]);
    }
    double memory_ratio = memory_figure(folder, quick ? 4 : 16, 1024, "memory");
    if (big)
        memory_figure(folder, 160, 2048, "scale (about 2 GB)");

    if (side < 2 || side > 16384) {
        fprintf(stderr, "bench_textures: --side %d, expected 2 .. 16384\n", side);
        return 2;
    }
    char path[1024];
    for (int k = 0; k < 3; ++k) {
        snprintf(path, sizeof path, "%s/texture-%d-%d.ppm", folder, side, k);
        if (access(path, R_OK) != 0)
            write_ppm(path, side, k);
    }
    snprintf(path, sizeof path, "%s/texture-%d-0.ppm", folder, side);
    sunlit_texture *albedo = open_texture(path, SUNLIT_TEXTURE_SRGB);
    snprintf(path, sizeof path, "%s/texture-%d-1.ppm", folder, side);
    sunlit_texture *data = open_texture(path, SUNLIT_TEXTURE_DATA);
    snprintf(path, sizeof path, "%s/texture-%d-2.ppm", folder, side);
    sunlit_texture *normals = open_texture(path, SUNLIT_TEXTURE_DATA);
    sunlit_material *textured = paint(albedo, data, normals, 1);
    sunlit_material *plain = paint(albedo, data, normals, 0);
    sunlit_scene *textured_scene = car_like(textured), *plain_scene = car_like(plain);
    int samples = quick ? 8 : 32, rounds = quick ? 2 : 4;
    double best_textured = INFINITY, best_plain = INFINITY, rays_plain = 0, rays_textured = 0;
    seconds_per_sample(textured_scene, 2); /* the cache and the tables, warm */
    for (int k = 0; k < rounds; ++k) {
        best_plain = fmin(best_plain, seconds_per_sample(plain_scene, samples));
        rays_plain = last_rays_per_sample;
        best_textured = fmin(best_textured, seconds_per_sample(textured_scene, samples));
        rays_textured = last_rays_per_sample;
    }
    double ratio = best_textured / best_plain;
    printf("time: 160 x 90, %d samples, best of %d alternated, images of %d x %d: the textures' "
           "means as constants %.2f ms a sample (%.0f rays), textured (albedo, roughness "
           "channel, normal map) %.2f ms (%.0f rays): %.3fx a sample, %.3fx a ray\n",
           samples, rounds, side, side, 1e3 * best_plain, rays_plain, 1e3 * best_textured,
           rays_textured, ratio, ratio * rays_plain / rays_textured);
    printf("texture_memory_ratio=%.3f\n", memory_ratio);
    printf("texture_time_ratio=%.3f\n", ratio);
    sunlit_scene_destroy(textured_scene);
    sunlit_scene_destroy(plain_scene);
    sunlit_material_destroy(textured);
    sunlit_material_destroy(plain);
    sunlit_texture_destroy(albedo);
    sunlit_texture_destroy(data);
    sunlit_texture_destroy(normals);
    return 0;
}
