/*
 * test_integrator_chain.c — energy through the whole chain (white-box):
 * on a Lambertian scene and on the probe spheres (Lambert, chrome, glossy),
 * the image lit by the residual panorama and the
 * parallel lights that detection extracted has the mean of the image lit
 * by the original map (use_extraction 0) within 1 %, for a CIE clear sky
 * with its sun and for Blender's forest.exr (skipped with a message when
 * Blender's worlds are not installed). Both renders use the same rays and
 * seeds; the tolerance is checked to be larger than four standard errors
 * of the ratio, so the test can fail.
 */
#include "integrator_scenes.h"

#include <stdio.h>

/* The ratio's standard error times this must stay under the 1 % bound. */
#define MEAN_SIGMAS_CHAIN 4.0

/* A Lambertian scene (probe 0), or the probe scene the CLI renders
 * (probe 1): a grey Lambertian sphere, a chrome one and a glossy one on a
 * grey plane, where the extracted sun is reached by cone sampling and by
 * the glossy lobe (MIS) and the chrome sphere shows the original map. */
static sunlit_scene *chain_scene(sunlit_environment *env, int probe)
{
    sunlit_material *mats[4] = {it_lambert(0.5, 0.0), it_lambert(0.7, 0.0),
                                it_conductor(0.0, 0.95), it_conductor(0.2, 0.9)};
    sunlit_scene *scene = it_scene(mats, 4);
    it_mesh mesh = {0};
    double lo[2] = {-30.0, -30.0}, hi[2] = {30.0, 30.0};
    it_mesh_rectangle(&mesh, 2, 0.0, lo, hi, 1, 0);
    if (probe) {
        for (int i = 0; i < 3; ++i) {
            double c[3] = {2.2 * (i - 1), 0.0, 1.0};
            it_mesh_sphere(&mesh, c, 1.0, 16, 32, 0, (uint32_t)(i + 1));
        }
    } else {
        double c[3] = {0.0, 0.0, 1.0};
        it_mesh_sphere(&mesh, c, 1.0, 16, 32, 0, 1);
        double blo[3] = {1.5, -0.5, 0.0}, bhi[3] = {2.5, 0.5, 1.0};
        uint32_t mats6[6] = {1, 1, 1, 1, 1, 1};
        it_mesh_box(&mesh, blo, bhi, 0, mats6);
    }
    it_scene_add(scene, &mesh, NULL);
    it_mesh_free(&mesh);
    CHECK_OK(sunlit_scene_set_environment(scene, env));
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

/* Mean luminance over the rays' paths and its standard error. */
static void image_mean(sunlit_scene *scene, int max_bounces, const it_ray *rays, int count,
                       int spp, double *mean, double *se, double *parallel)
{
    it_pixel *px = calloc(count, sizeof *px);
    sunlit__integrator_params ip = it_params(max_bounces, SUNLIT__STRATEGY_MIS);
    it_trace(scene, &ip, rays, count, spp, 99, px, NULL);
    double sum = 0.0, var = 0.0;
    *parallel = 0.0;
    for (int i = 0; i < count; ++i) {
        sum += it_mean(&px[i].y);
        var += it_variance(&px[i].y) / px[i].y.n;
        *parallel += px[i].by_source[SUNLIT__SOURCE_PARALLEL] / px[i].y.n / count;
    }
    *mean = sum / count;
    *se = sqrt(var) / count;
    free(px);
}

static void chain_case(const char *name, const sunlit_image *map)
{
    sunlit_extraction *ex = NULL;
    CHECK_OK(sunlit_detect(map, NULL, &ex));
    if (!ex)
        return;
    sunlit_environment *extracted = it_environment(map, ex, 1, 1.0);
    sunlit_environment *original = it_environment(map, ex, 0, 1.0);
    const int nx = 24, ny = 16, count = nx * ny;
    for (int probe = 0; probe < 2; ++probe) {
        double eye[3] = {0.5, -5.0, 6.0}, target[3] = {0.5, 0.0, 0.3};
        if (probe) {
            eye[0] = target[0] = 0.0;
            eye[1] = -7.0;
            eye[2] = 4.0;
            target[2] = 0.8;
        }
        it_ray *rays = it_pinhole_rays(eye, target, 55.0, nx, ny);
        double m[2], se[2], parallel[2];
        sunlit_environment *envs[2] = {extracted, original};
        for (int i = 0; i < 2; ++i) {
            sunlit_scene *scene = chain_scene(envs[i], probe);
            /* The probe scene with direct light only: one more bounce adds
             * the chrome sphere's caustic of the sun on the plane, which
             * both renders find only by chance (plane -> mirror -> sun). */
            image_mean(scene, probe ? 0 : 2, rays, count, probe ? 512 : 384, &m[i], &se[i],
                       &parallel[i]);
            sunlit_scene_destroy(scene);
        }
        double ratio = m[0] / m[1];
        double ratio_se =
            ratio * sqrt(se[0] * se[0] / (m[0] * m[0]) + se[1] * se[1] / (m[1] * m[1]));
        printf("  %s, %s: %d sources; mean with extraction %.6g (se %.1e; %.0f%% from the "
               "parallel lights), original %.6g (se %.1e), ratio - 1 = %+.4f (se %.4f)\n",
               name, probe ? "probe spheres" : "Lambertian", sunlit_extraction_source_count(ex),
               m[0], se[0], 100.0 * parallel[0] / m[0], m[1], se[1], ratio - 1.0, ratio_se);
        CHECK(sunlit_extraction_source_count(ex) >= 1);
        CHECK(parallel[0] > 0.0 && parallel[1] == 0.0);
        CHECK(fabs(ratio - 1.0) <= 0.01);
        CHECK(MEAN_SIGMAS_CHAIN * ratio_se < 0.01);
        free(rays);
    }
    sunlit_environment_destroy(extracted);
    sunlit_environment_destroy(original);
    sunlit_extraction_destroy(ex);
}

int main(void)
{
    sunlit_sky_render_params sp;
    sunlit_sky_render_params_init(&sp);
    sp.width = 512;
    sp.supersampling = 1;
    sp.sun_elevation_deg = 40.0;
    sp.hdri_rotation_deg = 0.0;
    sunlit_image *sky = NULL;
    CHECK_OK(sunlit_sky_render(&sp, &sky, NULL, NULL));
    if (sky)
        chain_case("CIE clear sky, sun at 40 deg", sky);
    sunlit_image_destroy(sky);

    const char *forest = "/usr/share/blender/datafiles/studiolights/world/forest.exr";
    sunlit_image *map = NULL;
    if (sunlit_image_load(forest, &map) == SUNLIT_OK) {
        chain_case("Blender's forest.exr", map);
        sunlit_image_destroy(map);
    } else {
        /* "SKIPPED: " lines are listed at the end of ./build.sh test. */
        printf("SKIPPED: the chain under forest.exr: not installed (%s)\n", sunlit_last_error());
    }
    return check_report("test_integrator_chain");
}
