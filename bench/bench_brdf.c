/*
 * bench_brdf.c — the resolution study of tabular BRDFs: for each generator
 * and table resolution (nodes per axis), the error of the baked table
 * against the analytic model, its memory, and the cost of evaluation,
 * sampling and baking. Prints one tab-separated row per case (the format
 * bench/plot_brdf.py reads) after a header line.
 *
 * Errors (luminance of pi f_r):
 *   rms_all      relative RMS over 200 000 direction pairs uniform on the
 *                upper hemisphere: sqrt(sum (t - m)^2 / sum m^2);
 *   rms_30       the same over pairs with both directions within 72.5
 *                degrees of the normal (cos > 0.3), away from grazing;
 *   albedo_err   largest |albedo_table / albedo_model - 1| over sigma =
 *                0, 10, ..., 80 degrees.
 * Times are per call on one thread, from clock_gettime(CLOCK_MONOTONIC).
 */
#include "sunlit.h"

#include "bench_util.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define PAIRS 200000

static void hemisphere(double w[3])
{
    double z = bench_uniform();
    double r = sqrt(fmax(0.0, 1.0 - z * z)), phi = 2.0 * PI * bench_uniform();
    w[0] = r * cos(phi);
    w[1] = r * sin(phi);
    w[2] = z;
}

static double lum(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

int main(void)
{
    static double wi[PAIRS][3], wo[PAIRS][3], model[PAIRS];
    struct {
        const char *name;
        sunlit_brdf_model model;
        double roughness;
        int pearlescent;
    } generators[] = {
        {"lambert", SUNLIT_BRDF_LAMBERT, 0.2, 0},
        {"ggx-conductor", SUNLIT_BRDF_GGX_CONDUCTOR, 0.2, 0},
        {"ggx-dielectric", SUNLIT_BRDF_GGX_DIELECTRIC, 0.2, 0},
        {"car-paint", SUNLIT_BRDF_CAR_PAINT, 0.2, 1},
    };
    const int resolutions[] = {8, 16, 32, 64};
    for (int i = 0; i < PAIRS; ++i) {
        hemisphere(wi[i]);
        hemisphere(wo[i]);
    }
    printf("# Sunlit %s, tabular BRDF resolution study (ggx alpha 0.2 gold / ior 1.5; car paint: "
           "pearlescent, defaults)\n",
           sunlit_version_string());
    printf("model\tresolution\tbytes\trms_all\trms_30\talbedo_err\tns_eval\tns_sample\tbake_ms\n");
    for (size_t g = 0; g < sizeof generators / sizeof *generators; ++g) {
        sunlit_brdf_model_params p;
        sunlit_brdf_model_params_init(&p);
        p.model = generators[g].model;
        p.roughness = generators[g].roughness;
        p.pearlescent = generators[g].pearlescent;
        if (p.model == SUNLIT_BRDF_CAR_PAINT) {
            p.albedo_rgb[0] = 0.5;
            p.albedo_rgb[1] = 0.03;
            p.albedo_rgb[2] = 0.05;
        }
        for (int i = 0; i < PAIRS; ++i) {
            double rgb[3];
            if (sunlit_brdf_model_evaluate(&p, wi[i], wo[i], rgb) != SUNLIT_OK) {
                fprintf(stderr, "bench_brdf: %s\n", sunlit_last_error());
                return 1;
            }
            model[i] = lum(rgb);
        }
        double model_albedo[9];
        for (int s = 0; s < 9; ++s) {
            double rgb[3];
            sunlit_brdf_model_albedo(&p, 10.0 * s, rgb);
            model_albedo[s] = lum(rgb);
        }
        for (size_t r = 0; r < sizeof resolutions / sizeof *resolutions; ++r) {
            int n = resolutions[r];
            sunlit_brdf *b = NULL;
            double t0 = bench_now();
            if (sunlit_brdf_bake(&p, n, n, n, &b) != SUNLIT_OK) {
                fprintf(stderr, "bench_brdf: %s\n", sunlit_last_error());
                return 1;
            }
            double bake_ms = (bench_now() - t0) * 1e3;
            double num = 0, den = 0, num30 = 0, den30 = 0, checksum = 0;
            t0 = bench_now();
            for (int i = 0; i < PAIRS; ++i) {
                double rgb[3];
                sunlit_brdf_evaluate(b, wi[i], wo[i], rgb);
                double t = lum(rgb), d = t - model[i];
                checksum += t;
                num += d * d;
                den += model[i] * model[i];
                if (wi[i][2] > 0.3 && wo[i][2] > 0.3) {
                    num30 += d * d;
                    den30 += model[i] * model[i];
                }
            }
            double ns_eval = (bench_now() - t0) / PAIRS * 1e9;
            t0 = bench_now();
            for (int i = 0; i < PAIRS; ++i) {
                double out[3], pdf, rgb[3];
                sunlit_brdf_sample(b, wi[i], bench_uniform(), bench_uniform(), out, &pdf, rgb);
                checksum += pdf;
            }
            double ns_sample = (bench_now() - t0) / PAIRS * 1e9;
            double albedo_err = 0.0;
            for (int s = 0; s < 9; ++s) {
                double rgb[3];
                sunlit_brdf_albedo(b, 10.0 * s, rgb);
                albedo_err = fmax(albedo_err, fabs(lum(rgb) / model_albedo[s] - 1.0));
            }
            printf("%s\t%d\t%zu\t%.5f\t%.5f\t%.5f\t%.1f\t%.1f\t%.1f\n", generators[g].name, n,
                   sunlit_brdf_memory_bytes(b), sqrt(num / den), sqrt(num30 / den30), albedo_err,
                   ns_eval, ns_sample, bake_ms);
            fflush(stdout);
            if (!(checksum == checksum))
                fprintf(stderr, "bench_brdf: NaN in the results\n");
            sunlit_brdf_destroy(b);
        }
    }
    return 0;
}
