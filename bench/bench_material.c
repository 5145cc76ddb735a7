/*
 * bench_material.c — cost of the materials through the public API
 * (sunlit_material_evaluate, _pdf, _sample_direction; each call validates
 * its directions, which the tracer's float fast path does not), per call on
 * one thread, over 200 000 random direction pairs of the upper hemisphere.
 * One tab-separated row per material after a header line.
 */
#include "sunlit.h"

#include "bench_util.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>

#define PI 3.14159265358979323846
#define PAIRS 200000

static sunlit_material *make(sunlit_material_params *p)
{
    sunlit_material *m = NULL;
    if (sunlit_material_create(p, &m) != SUNLIT_OK)
        fprintf(stderr, "bench_material: %s\n", sunlit_last_error());
    return m;
}

int main(void)
{
    static double wo[PAIRS][3], wi[PAIRS][3], u[PAIRS][3];
    for (int i = 0; i < PAIRS; ++i) {
        for (int k = 0; k < 2; ++k) {
            double z = bench_uniform(), r = sqrt(fmax(0.0, 1.0 - z * z));
            double phi = 2.0 * PI * bench_uniform();
            double *w = k ? wi[i] : wo[i];
            w[0] = r * cos(phi);
            w[1] = r * sin(phi);
            w[2] = z;
        }
        for (int k = 0; k < 3; ++k)
            u[i][k] = bench_uniform();
    }
    sunlit_material_params p;
    sunlit_material *m[9];
    const char *names[9] = {"lambert", "conductor a=0.2", "rough dielectric a=0.2",
                            "smooth dielectric", "thin glass", "coat a=0.05 over lambert",
                            "mix lambert/conductor", "table ggx 48x48x24",
                            "table car-paint 48x160x32"};
    sunlit_material_params_init(&p);
    m[0] = make(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    m[1] = make(&p);
    p.type = SUNLIT_MATERIAL_DIELECTRIC;
    m[2] = make(&p);
    p.roughness = 0.0;
    m[3] = make(&p);
    p.type = SUNLIT_MATERIAL_THIN_GLASS;
    m[4] = make(&p);
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_COAT;
    p.roughness = 0.05;
    p.base = m[0];
    m[5] = make(&p);
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_MIX;
    p.base = m[0];
    p.second = m[1];
    m[6] = make(&p);
    sunlit_brdf_model_params bp;
    sunlit_brdf_model_params_init(&bp);
    sunlit_brdf *tables[2] = {NULL, NULL};
    bp.model = SUNLIT_BRDF_GGX_CONDUCTOR;
    sunlit_brdf_bake(&bp, 0, 0, 0, &tables[0]);
    bp.model = SUNLIT_BRDF_CAR_PAINT;
    sunlit_brdf_bake(&bp, 0, 0, 0, &tables[1]);
    for (int k = 0; k < 2; ++k) {
        sunlit_material_params_init(&p);
        p.type = SUNLIT_MATERIAL_TABLE;
        p.table = tables[k];
        m[7 + k] = make(&p);
    }
    printf("# Sunlit %s, material costs per call (public API, one thread)\n",
           sunlit_version_string());
    printf("material\tns_evaluate\tns_pdf\tns_sample\n");
    double checksum = 0.0;
    for (int k = 0; k < 9; ++k) {
        if (!m[k])
            return 1;
        double f[3], pdf, t0 = bench_now();
        for (int i = 0; i < PAIRS; ++i) {
            sunlit_material_evaluate(m[k], wo[i], wi[i], f);
            checksum += f[1];
        }
        double t_eval = (bench_now() - t0) / PAIRS * 1e9;
        t0 = bench_now();
        for (int i = 0; i < PAIRS; ++i) {
            sunlit_material_pdf(m[k], wo[i], wi[i], &pdf);
            checksum += pdf;
        }
        double t_pdf = (bench_now() - t0) / PAIRS * 1e9;
        sunlit_material_sample s;
        sunlit_material_sample_init(&s);
        t0 = bench_now();
        for (int i = 0; i < PAIRS; ++i) {
            sunlit_material_sample_direction(m[k], wo[i], u[i][0], u[i][1], u[i][2], &s);
            checksum += s.weight[1];
        }
        double t_sample = (bench_now() - t0) / PAIRS * 1e9;
        printf("%s\t%.0f\t%.0f\t%.0f\n", names[k], t_eval, t_pdf, t_sample);
        fflush(stdout);
    }
    if (!(checksum == checksum))
        fprintf(stderr, "bench_material: NaN in the results\n");
    for (int k = 0; k < 9; ++k)
        sunlit_material_destroy(m[k]);
    sunlit_brdf_destroy(tables[0]);
    sunlit_brdf_destroy(tables[1]);
    return 0;
}
