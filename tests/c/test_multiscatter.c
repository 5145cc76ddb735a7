/*
 * test_multiscatter.c — the Multiscatter GGX conductor (Turquin 2019
 * energy compensation) through the public API: a white furnace, where a
 * white rough metal must reflect all the light at every roughness and
 * every angle (within 1 %, the bound), while the single-scattering
 * lobe loses up to 60 % at roughness 1 (so the test can fail); and the
 * sampler's weight agreeing with evaluate / pdf.
 */
#include "check.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>

static sunlit_material *white_metal(double alpha, int multiscatter)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.fresnel_schlick = 1;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    p.roughness = alpha;
    p.multiscatter = multiscatter;
    sunlit_material *m = NULL;
    CHECK(sunlit_material_create(&p, &m) == SUNLIT_OK);
    return m;
}

/* The directional albedo at cos theta_o = mu: the mean sample weight over
 * a stratified n x n grid (the sampler's own estimator). */
static double albedo(const sunlit_material *m, double mu, int n)
{
    double wo[3] = {sqrt(1.0 - mu * mu), 0.0, mu}, sum = 0.0;
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            if (sunlit_material_sample_direction(m, wo, (a + 0.5) / n, (b + 0.5) / n, 0.5, &s) !=
                SUNLIT_OK)
                return NAN;
            if (s.flags)
                sum += s.weight[1];
        }
    return sum / ((double)n * n);
}

int main(void)
{
    const double roughness[] = {0.1, 0.2, 0.3, 0.5, 0.7, 0.85, 1.0};
    const double cosines[] = {0.1, 0.3, 0.6, 1.0};
    double worst = 0.0, single_at_1 = 1.0;
    for (size_t r = 0; r < sizeof roughness / sizeof *roughness; ++r) {
        double alpha = roughness[r] * roughness[r];
        sunlit_material *ms = white_metal(alpha, 1), *ss = white_metal(alpha, 0);
        if (!ms || !ss)
            break;
        for (size_t c = 0; c < sizeof cosines / sizeof *cosines; ++c) {
            double e = albedo(ms, cosines[c], 128);
            double e_ss = albedo(ss, cosines[c], 128);
            CHECK_NEAR(e, 1.0, 0.01);
            if (fabs(e - 1.0) > worst)
                worst = fabs(e - 1.0);
            if (roughness[r] == 1.0 && cosines[c] == 1.0)
                single_at_1 = e_ss;
            CHECK(e_ss <= e + 1e-9);
        }
        /* evaluate / pdf is the sample weight (the compensation is in
         * both). */
        double wo[3] = {0.6, 0.0, 0.8};
        sunlit_material_sample s;
        sunlit_material_sample_init(&s);
        CHECK(sunlit_material_sample_direction(ms, wo, 0.3, 0.7, 0.5, &s) == SUNLIT_OK);
        if (s.flags) {
            double v[3], pdf = 0.0;
            CHECK(sunlit_material_evaluate(ms, wo, s.wi, v) == SUNLIT_OK);
            CHECK(sunlit_material_pdf(ms, wo, s.wi, &pdf) == SUNLIT_OK);
            CHECK_REL(v[1] / pdf, s.weight[1], 1e-4);
        }
        sunlit_material_destroy(ms);
        sunlit_material_destroy(ss);
    }
    printf("  white furnace, Multiscatter GGX: worst |E - 1| = %.4f over roughness 0.1 .. 1; "
           "single scattering at roughness 1, normal incidence: E = %.3f\n",
           worst, single_at_1);
    /* The single-scattering lobe really loses energy there: without the
     * compensation this test's first check would fail. */
    CHECK(single_at_1 < 0.8);
    return check_report("test_multiscatter");
}
