/*
 * bench_device.c — what the device and the caller-buffer calls cost:
 *   - device creation and destruction (threads started and joined), with
 *     and without its Embree device;
 *   - the thread pool's scaling on the sky renderer (sunlit_sky_render_on,
 *     2048 x 1024, defaults) on 1 and 2 threads: speed-up and efficiency;
 *   - pixels in and out of caller buffers, 4096 x 2048 RGBA floats bottom
 *     row first (Blender's order), in GB/s of caller-side floats.
 * Usage: bench_device [REPEATS] (default 5; the best time is reported).
 */
#include "sunlit.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void ok(sunlit_status status)
{
    if (status != SUNLIT_OK) {
        fprintf(stderr, "bench_device: %s: %s\n", sunlit_status_name(status),
                sunlit_last_error());
        exit(1);
    }
}

static sunlit_device *make_device(int threads)
{
    sunlit_device_params params;
    sunlit_device_params_init(&params);
    params.thread_count = threads;
    sunlit_device *device = NULL;
    ok(sunlit_device_create(&params, &device));
    return device;
}

int main(int argc, char **argv)
{
    int repeats = argc > 1 ? atoi(argv[1]) : 5;
    if (repeats < 1)
        repeats = 1;

    for (int embree = 0; embree < 2; ++embree) {
        const int count = embree ? 10 : 200;
        double start = now_seconds();
        for (int k = 0; k < count; ++k) {
            sunlit_device *device = make_device(2);
            if (embree)
                ok(sunlit_device_init_embree(device));
            sunlit_device_destroy(device);
        }
        printf("device create + destroy, 2 threads%s: %.3f ms\n",
               embree ? ", with Embree" : "", 1e3 * (now_seconds() - start) / count);
    }

    sunlit_sky_render_params sky;
    sunlit_sky_render_params_init(&sky);
    sky.width = 2048;
    double best[3] = {1e30, 1e30, 1e30};
    for (int threads = 1; threads <= 2; ++threads) {
        sunlit_device *device = make_device(threads);
        for (int r = 0; r < repeats; ++r) {
            sunlit_image *map = NULL;
            double start = now_seconds();
            ok(sunlit_sky_render_on(device, &sky, &map, NULL, NULL));
            double seconds = now_seconds() - start;
            if (seconds < best[threads])
                best[threads] = seconds;
            sunlit_image_destroy(map);
        }
        sunlit_device_destroy(device);
        printf("sky 2048 x 1024 on %d thread%s: %.3f s\n", threads, threads > 1 ? "s" : "",
               best[threads]);
    }
    printf("thread_scaling=%.2f (efficiency %.0f%%)\n", best[1] / best[2],
           50.0 * best[1] / best[2]);

    const int w = 4096, h = 2048;
    size_t floats = (size_t)w * h * 4;
    float *rgba = malloc(floats * sizeof(float));
    if (!rgba)
        return 1;
    for (size_t i = 0; i < floats; ++i)
        rgba[i] = (float)(i % 1000) * 0.5f;
    double in = 1e30, out = 1e30;
    for (int r = 0; r < repeats; ++r) {
        sunlit_image *image = NULL;
        double start = now_seconds();
        ok(sunlit_image_create_from_buffer(w, h, 4, 0, 1, rgba, &image));
        double t_in = now_seconds() - start;
        start = now_seconds();
        ok(sunlit_image_copy_to_buffer(image, 4, 0, 1, rgba, floats * sizeof(float), NULL));
        double t_out = now_seconds() - start;
        sunlit_image_destroy(image);
        in = t_in < in ? t_in : in;
        out = t_out < out ? t_out : out;
    }
    double gb = floats * sizeof(float) / 1e9;
    printf("from buffer, 4096 x 2048 RGBA bottom-up: %.1f ms (%.2f GB/s)\n", 1e3 * in, gb / in);
    printf("to buffer,   4096 x 2048 RGBA bottom-up: %.1f ms (%.2f GB/s)\n", 1e3 * out,
           gb / out);
    free(rgba);
    return 0;
}
