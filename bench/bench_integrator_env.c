/*
 * bench_integrator_env.c — the path tracer's throughput where the
 * environment is most of the work: the probe scene (a grey Lambertian, a
 * chrome and a glossy sphere on a grey plane) lit by bench_sun_map.h's
 * WIDTH x WIDTH/2 sky with its sun left in the map (no extraction), so
 * that every vertex samples the map and every escaped ray looks it up.
 * One thread; pinhole camera rays of tests/c/integrator_scenes.h, MIS, 4
 * bounces. Prints rays per second (Embree intersection + occlusion rays
 * over the wall-clock time of the tracing loop), the same rays replayed
 * through raw rtcIntersect1 / rtcOccluded1 (ray_record.h) and the ratio
 * of the two rates, paths per second and the image's mean luminance (a
 * checksum: equal between builds that sample the same). White-box
 * (CMakeLists.txt, SUNLIT_WHITEBOX_BENCHES).
 * Usage: bench_integrator_env [WIDTH [SPP]].
 */
#include "integrator_scenes.h"

#include "bench_sun_map.h"
#include "bench_util.h"

#include <stdio.h>

int main(int argc, char **argv)
{
    int width = argc > 1 ? atoi(argv[1]) : 8192;
    int spp = argc > 2 ? atoi(argv[2]) : 16;
    if (width < 8 || width % 2 || spp < 1) {
        fprintf(stderr, "usage: bench_integrator_env [WIDTH (even, >= 8) [SPP (>= 1)]]\n");
        return 2;
    }
    sunlit_image *map = bench_sun_map(width);
    if (!map) {
        fprintf(stderr, "bench_integrator_env: image: %s\n", sunlit_last_error());
        return 1;
    }
    sunlit_environment *env = it_environment(map, NULL, 1, 1.0);
    sunlit_material *mats[4] = {it_lambert(0.5, 0.0), it_lambert(0.7, 0.0),
                                it_conductor(0.0, 0.95), it_conductor(0.2, 0.9)};
    sunlit_scene *scene = it_scene(mats, 4);
    it_mesh mesh = {0};
    double lo[2] = {-30.0, -30.0}, hi[2] = {30.0, 30.0};
    it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
    for (int i = 0; i < 3; ++i) {
        double c[3] = {2.2 * (i - 1), 0.0, 1.0};
        it_mesh_sphere(&mesh, c, 1.0, 16, 32, 0, (uint32_t)(i + 1));
    }
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    CHECK_OK(sunlit_scene_commit(scene));
    if (check_failures) {
        fprintf(stderr, "bench_integrator_env: scene: %s\n", sunlit_last_error());
        return 1;
    }

    const int nx = 96, ny = 64, count = nx * ny;
    double eye[3] = {0.0, -7.0, 2.5}, target[3] = {0.0, 0.0, 0.8};
    it_ray *rays = it_pinhole_rays(eye, target, 60.0, nx, ny);
    it_pixel *px = calloc((size_t)count, sizeof *px);
    if (!rays || !px) {
        fprintf(stderr, "bench_integrator_env: out of memory\n");
        return 1;
    }
    sunlit__integrator_params ip = it_params(4, SUNLIT__STRATEGY_MIS);
    /* Room for every ray: at most 2 per bounce and one for the camera. */
    sunlit__ray_record record;
    if (sunlit__ray_record_init(&record, (size_t)count * spp * (2 * 5 + 1)) != SUNLIT_OK) {
        fprintf(stderr, "bench_integrator_env: record: %s\n", sunlit_last_error());
        return 1;
    }
    sunlit__integrator_thread thread = {0, 0, &record};
    double t0 = bench_now();
    it_trace(scene, &ip, rays, count, spp, 7, px, &thread);
    double seconds = bench_now() - t0;
    t0 = bench_now();
    int64_t hits = sunlit__ray_record_replay(sunlit__scene_embree(scene), &record);
    double replay_seconds = bench_now() - t0;
    double mean = 0.0;
    for (int i = 0; i < count; ++i)
        mean += it_mean(&px[i].y) / count;
    double rays_traced = (double)thread.intersection_rays + (double)thread.occlusion_rays;
    printf("map                        %d x %d\n", width, width / 2);
    printf("paths                      %d x %d spp\n", count, spp);
    printf("seconds                    %.3f\n", seconds);
    printf("rays_per_second            %.4g  (%lld intersection + %lld occlusion)\n",
           rays_traced / seconds, (long long)thread.intersection_rays,
           (long long)thread.occlusion_rays);
    printf("raw_embree_rays_per_second %.4g  (the same %zu rays replayed, %lld hits, %lld "
           "not recorded)\n", (double)record.count / replay_seconds, record.count,
           (long long)hits, (long long)record.dropped);
    printf("ratio_to_raw_embree        %.3f\n",
           (rays_traced / seconds) / ((double)record.count / replay_seconds));
    printf("paths_per_second           %.4g\n", (double)count * spp / seconds);
    printf("mean_luminance             %.6g\n", mean);
    sunlit__ray_record_free(&record);
    free(rays);
    free(px);
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(env);
    sunlit_image_destroy(map);
    return 0;
}
