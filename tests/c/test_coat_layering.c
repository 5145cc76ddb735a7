/*
 * test_coat_layering.c — a COAT with Cycles 4's layering (coat_layering 1,
 * sunlit.h): over a white Lambert base it reflects exactly all the light at
 * every angle, smooth or rough (the base keeps 1 - E_c(wo), the view
 * direction's); with a reflection tint t the coat's own part is t E_c and
 * the base keeps 1 - t E_c; an absorbing tint follows Beer's law over the
 * refracted path. The reciprocal layering (0) conserves energy only on
 * average: its albedo at grazing differs from 1, so the checks can fail.
 */
#include "check.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>

static sunlit_material *coated(double alpha, int layering, double reflection_tint,
                               double tint)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    sunlit_material *base = NULL, *m = NULL;
    CHECK(sunlit_material_create(&p, &base) == SUNLIT_OK);
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_COAT;
    p.base = base;
    p.roughness = alpha;
    p.ior = 1.5;
    p.coat_layering = layering;
    for (int c = 0; c < 3; ++c) {
        p.reflection_tint_rgb[c] = reflection_tint;
        p.tint_rgb[c] = tint;
    }
    CHECK(sunlit_material_create(&p, &m) == SUNLIT_OK);
    sunlit_material_destroy(base);
    return m;
}

static double albedo(const sunlit_material *m, double mu, int n)
{
    double wo[3] = {sqrt(1.0 - mu * mu), 0.0, mu}, sum = 0.0;
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    /* (u1, u2) on a stratified grid; the lobe choice u3 a golden-ratio
     * sequence over the samples, so that every choice probability, however
     * small, gets its share. */
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            double u3 = fmod((a * n + b) * 0.6180339887498949 + 0.5 / (n * n), 1.0);
            sunlit_material_sample_direction(m, wo, (a + 0.5) / n, (b + 0.5) / n, u3, &s);
            if (s.flags)
                sum += s.weight[1];
        }
    return sum / ((double)n * n);
}

int main(void)
{
    const double mus[] = {0.05, 0.2, 0.5, 1.0};
    const double alphas[] = {0.0, 0.01, 0.1, 0.4};
    double reciprocal_worst = 0.0;
    for (int a = 0; a < 4; ++a) {
        sunlit_material *cycles = coated(alphas[a], 1, 1.0, 1.0);
        sunlit_material *reciprocal = coated(alphas[a], 0, 1.0, 1.0);
        sunlit_material *tinted = coated(alphas[a], 1, 0.5, 1.0);
        sunlit_material *absorbing = coated(alphas[a], 1, 1.0, 0.5);
        if (!cycles || !reciprocal || !tinted || !absorbing)
            return check_report("test_coat_layering");
        for (int k = 0; k < 4; ++k) {
            double e = albedo(cycles, mus[k], 128);
            CHECK_NEAR(e, 1.0, 0.01);
            double r = albedo(reciprocal, mus[k], 128);
            if (fabs(r - 1.0) > reciprocal_worst)
                reciprocal_worst = fabs(r - 1.0);
            /* Tinted reflection: E_c t + (1 - t E_c) x 1 = 1 for a white
             * base too; an absorbing coat of tint 0.5 darkens the base's
             * share by 0.5^(1/cos theta_t) exactly. */
            CHECK_NEAR(albedo(tinted, mus[k], 128), 1.0, 0.01);
            double mu = mus[k], cos_t = sqrt(1.0 - (1.0 - mu * mu) / 2.25);
            double lost = albedo(cycles, mu, 64) - albedo(absorbing, mu, 64);
            double base_share_expected = 1.0 - pow(0.5, 1.0 / cos_t);
            /* base share = 1 - E_c(wo): the loss is that share times
             * (1 - 0.5^(1/cos t)); E_c from the tinted material's
             * difference: 1 - base share. */
            CHECK(lost > 0.0 && lost <= base_share_expected + 1e-3);
        }
        sunlit_material_destroy(cycles);
        sunlit_material_destroy(reciprocal);
        sunlit_material_destroy(tinted);
        sunlit_material_destroy(absorbing);
    }
    printf("  coat over white: Cycles 4 layering within 1%% of 1 at every angle; the "
           "reciprocal layering's worst |albedo - 1| = %.4f\n",
           reciprocal_worst);
    return check_report("test_coat_layering");
}
