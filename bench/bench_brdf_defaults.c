/*
 * bench_brdf_defaults.c — how the per-model default bake grids were chosen
 * (sunlit_brdf_bake_default_nodes): for every built-in model with its
 * default parameters (the car paint also pearlescent with the darker base
 * of bench_brdf.c), the albedo error of tables at 32^3, 48^3, 64^3 and at
 * grids with more theta nodes, against the model's own albedo quadrature.
 * One tab-separated row per case after a header line:
 *   albedo_80   largest |albedo_table / albedo_model - 1| (luminance) over
 *               sigma = 0, 10, ..., 80 degrees (the criterion: < 1%);
 *   albedo_85   the same including sigma = 85;
 *   bytes       sunlit_brdf_memory_bytes (table plus sampling tables);
 *   bake_ms     sunlit_brdf_bake, one thread.
 * "default" marks the grid the library uses.
 */
#include "sunlit.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <time.h>

static double lum(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

int main(void)
{
    const struct {
        const char *name;
        sunlit_brdf_model model;
        int pearlescent;
    } models[] = {{"lambert", SUNLIT_BRDF_LAMBERT, 0},
                  {"ggx-conductor", SUNLIT_BRDF_GGX_CONDUCTOR, 0},
                  {"ggx-dielectric", SUNLIT_BRDF_GGX_DIELECTRIC, 0},
                  {"car-paint", SUNLIT_BRDF_CAR_PAINT, 0},
                  {"car-paint-pearl", SUNLIT_BRDF_CAR_PAINT, 1}};
    const int grids[][3] = {{32, 32, 32}, {48, 48, 48}, {64, 64, 64}, {48, 64, 32},
                            {48, 128, 32}, {64, 128, 32}, {0, 0, 0}};
    const double sigmas[] = {0, 10, 20, 30, 40, 50, 60, 70, 80, 85};
    printf("# Sunlit %s, default bake grids\n", sunlit_version_string());
    printf("model\tgrid\tbytes\talbedo_80\talbedo_85\tbake_ms\n");
    for (size_t m = 0; m < sizeof models / sizeof *models; ++m) {
        sunlit_brdf_model_params p;
        sunlit_brdf_model_params_init(&p);
        p.model = models[m].model;
        p.pearlescent = models[m].pearlescent;
        if (p.pearlescent) {
            p.albedo_rgb[0] = 0.5;
            p.albedo_rgb[1] = 0.03;
            p.albedo_rgb[2] = 0.05;
        }
        double model_albedo[10];
        for (int s = 0; s < 10; ++s) {
            double rgb[3];
            if (sunlit_brdf_model_albedo(&p, sigmas[s], rgb) != SUNLIT_OK) {
                fprintf(stderr, "bench_brdf_defaults: %s\n", sunlit_last_error());
                return 1;
            }
            model_albedo[s] = lum(rgb);
        }
        for (size_t g = 0; g < sizeof grids / sizeof *grids; ++g) {
            int n[3] = {grids[g][0], grids[g][1], grids[g][2]};
            sunlit_brdf *b = NULL;
            double t0 = bench_now();
            if (sunlit_brdf_bake(&p, n[0], n[1], n[2], &b) != SUNLIT_OK) {
                fprintf(stderr, "bench_brdf_defaults: %s\n", sunlit_last_error());
                return 1;
            }
            double ms = (bench_now() - t0) * 1e3;
            double e80 = 0.0, e85 = 0.0;
            for (int s = 0; s < 10; ++s) {
                double rgb[3];
                sunlit_brdf_albedo(b, sigmas[s], rgb);
                double e = fabs(lum(rgb) / model_albedo[s] - 1.0);
                if (s < 9)
                    e80 = fmax(e80, e);
                e85 = fmax(e85, e);
            }
            printf("%s\t%dx%dx%d%s\t%zu\t%.5f\t%.5f\t%.0f\n", models[m].name,
                   sunlit_brdf_axis_size(b, SUNLIT_BRDF_AXIS_SIGMA),
                   sunlit_brdf_axis_size(b, SUNLIT_BRDF_AXIS_THETA),
                   sunlit_brdf_axis_size(b, SUNLIT_BRDF_AXIS_PHI), n[0] ? "" : " default",
                   sunlit_brdf_memory_bytes(b), e80, e85, ms);
            fflush(stdout);
            sunlit_brdf_destroy(b);
        }
    }
    return 0;
}
