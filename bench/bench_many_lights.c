/*
 * bench_many_lights.c — the render loop with 1, 10, 100 and 1000 lamps, by
 * the light tree and by power alone: CPU time per sample and the pixels'
 * noise, through the public API, without Blender's export and film
 * transfer (bench/blender/bench_many_lights.py measures the whole render).
 *
 *   bench_many_lights [--quick]     (--quick: 1 and 100 lamps, fewer samples)
 *
 * The scene: the render tests' ground and cube (tests/c/render_scene.h)
 * without their sky, under N area lamps of 0.4 m facing down, 2 to 3 m up,
 * scattered over 20 x 20 m with a fixed seed, 4000 W in all whatever N;
 * 160 x 120 pixels, 4 bounces, the Sobol sampler. Each (N, selection)
 * renders once untimed (commit and the film), then `samples` samples
 * timed by the process's CPU clock (all threads; a shared machine moves
 * CPU time less than wall time). Prints per case the CPU microseconds per
 * path, the mean relative standard error of the pixels (from the
 * variance pass) and the image mean, then
 *   tree_cpu_growth=   tree's CPU per path at the most lamps / at one,
 *   power_cpu_growth=  the same for power,
 *   tree_noise_vs_power_<N>=  noise ratio at equal samples.
 */
#include "sunlit.h"

#include "bench_util.h"
#include "../tests/c/render_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { WIDTH = 160, HEIGHT = 120, PIXELS = WIDTH * HEIGHT };

static int fail(const char *what)
{
    fprintf(stderr, "bench_many_lights: %s: %s\n", what, sunlit_last_error());
    return 1;
}

static int add_lamps(sunlit_scene *scene, int count)
{
    uint64_t state = 7;
    for (int k = 0; k < count; ++k) {
        double u[3];
        for (int i = 0; i < 3; ++i) {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            u[i] = (double)((state * 0x2545F4914F6CDD1DULL) >> 11) * 0x1.0p-53;
        }
        sunlit_lamp_params lamp;
        sunlit_lamp_params_init(&lamp);
        lamp.type = SUNLIT_LAMP_AREA_RECTANGLE;
        lamp.power = 4000.0 / count;
        lamp.size_x = lamp.size_y = 0.4;
        const double m[16] = {1, 0, 0, -10.0 + 20.0 * u[0], 0, 1, 0, -10.0 + 20.0 * u[1],
                              0, 0, 1, 2.0 + u[2],        0, 0, 0, 1};
        memcpy(lamp.lamp_to_world, m, sizeof m);
        int id;
        if (sunlit_scene_add_lamp(scene, &lamp, &id) != SUNLIT_OK)
            return 0;
    }
    return sunlit_scene_commit(scene) == SUNLIT_OK;
}

typedef struct result {
    double us_per_path, noise, mean;
} result;

static int render(sunlit_scene *scene, int light_tree, int samples, result *out)
{
    sunlit_render_params p = render_scene_params(WIDTH, HEIGHT, samples, 3);
    p.max_bounces = 4;
    p.light_tree = light_tree;
    sunlit_camera_params camera;
    render_scene_camera(&camera);
    sunlit_render *r = NULL;
    if (sunlit_render_create(scene, &camera, &p, &r) != SUNLIT_OK)
        return 0;
    double cpu = bench_cpu_now();
    if (sunlit_render_run(r) != SUNLIT_OK) {
        sunlit_render_destroy(r);
        return 0;
    }
    cpu = bench_cpu_now() - cpu;
    float *rgba = malloc(sizeof(float) * 4 * PIXELS), *var = malloc(sizeof(float) * 3 * PIXELS);
    int ok = rgba && var &&
             sunlit_render_read_pass(r, SUNLIT_PASS_COMBINED, rgba, 4, 0, 0) == SUNLIT_OK &&
             sunlit_render_read_pass(r, SUNLIT_PASS_VARIANCE, var, 3, 0, 0) == SUNLIT_OK;
    if (ok) {
        double sum = 0.0, rel = 0.0;
        int lit = 0;
        for (int i = 0; i < PIXELS; ++i) {
            double y = (rgba[4 * i] + rgba[4 * i + 1] + rgba[4 * i + 2]) / 3.0;
            double v = (var[3 * i] + var[3 * i + 1] + var[3 * i + 2]) / 3.0;
            sum += y;
            if (y > 1e-4) {
                rel += sqrt(v) / y;
                ++lit;
            }
        }
        out->mean = sum / PIXELS;
        out->noise = lit ? rel / lit : 0.0;
        out->us_per_path = 1e6 * cpu / ((double)samples * PIXELS);
    }
    free(rgba);
    free(var);
    sunlit_render_destroy(r);
    return ok;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    const int all_counts[] = {1, 10, 100, 1000}, quick_counts[] = {1, 100};
    const int *counts = quick ? quick_counts : all_counts;
    int n_counts = quick ? 2 : 4, samples = quick ? 8 : 32;
    printf("bench_many_lights: %d x %d, %d samples, 4 bounces, area lamps of 0.4 m, 4000 W in "
           "all\n", WIDTH, HEIGHT, samples);
    result first[2] = {{0, 0, 0}, {0, 0, 0}}, last[2] = {{0, 0, 0}, {0, 0, 0}};
    for (int c = 0; c < n_counts; ++c) {
        sunlit_scene *scene = NULL;
        if (render_scene_create(NULL, &scene) != SUNLIT_OK)
            return fail("the scene");
        if (sunlit_scene_set_environment(scene, NULL) != SUNLIT_OK ||
            !add_lamps(scene, counts[c])) {
            sunlit_scene_destroy(scene);
            return fail("the lamps");
        }
        result r[2];
        for (int tree = 1; tree >= 0; --tree) {
            result warm;
            if (!render(scene, tree, 1, &warm) || !render(scene, tree, samples, &r[tree])) {
                sunlit_scene_destroy(scene);
                return fail("a render");
            }
            printf("%5d lamps  %-5s %7.3f us CPU a path, mean relative error %6.2f%%, image "
                   "mean %.5f\n", counts[c], tree ? "tree" : "power", r[tree].us_per_path,
                   100 * r[tree].noise, r[tree].mean);
        }
        printf("tree_noise_vs_power_%d=%.3f\n", counts[c], r[1].noise / r[0].noise);
        if (c == 0)
            memcpy(first, r, sizeof r);
        memcpy(last, r, sizeof r);
        sunlit_scene_destroy(scene);
    }
    printf("tree_cpu_growth=%.3f (%d lamps over %d)\n", last[1].us_per_path / first[1].us_per_path,
           counts[n_counts - 1], counts[0]);
    printf("power_cpu_growth=%.3f\n", last[0].us_per_path / first[0].us_per_path);
    return 0;
}
