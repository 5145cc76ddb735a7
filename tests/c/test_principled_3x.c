/*
 * test_principled_3x.c — the pieces of Cycles 3.x's Principled BSDF that
 * Blender 3.x scenes render with (sunlit.h: DISNEY_DIFFUSE, ADD,
 * SUNLIT_FRESNEL_PRINCIPLED_3X), each against its formula evaluated here
 * in double, independently of the library's float code:
 *   - the diffuse's directional albedo (its sampler's estimate against a
 *     quadrature of Cycles' formula), brighter than Lambert at grazing for
 *     a rough surface (the retro-reflection), darker for a smooth one;
 *   - ADD: evaluate is the sum, the sample weight is evaluate / pdf, and the
 *     albedo of two Lambert lobes is their weighted sum;
 *   - the interpolated Fresnel of a smooth conductor: cspec0 at normal
 *     incidence, the normalised dielectric curve towards white at grazing;
 *   - the sheen: evaluate = colour (1 - wi.h)^5 cos (no 1/pi), the
 *     sampler's estimate of its albedo against a quadrature of that, dark
 *     at normal incidence and bright at grazing.
 */
#include "check.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>

#define PI 3.14159265358979323846

static sunlit_material *make(sunlit_material_type type, double colour, double alpha)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = type;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = colour;
    p.roughness = alpha;
    sunlit_material *m = NULL;
    CHECK(sunlit_material_create(&p, &m) == SUNLIT_OK);
    return m;
}

/* Cycles' principled diffuse factor (bsdf_principled_diffuse.h, FULL). */
static double diffuse_factor(double r, const double wo[3], const double wi[3])
{
    double fv = pow(1.0 - wo[2], 5.0), fl = pow(1.0 - wi[2], 5.0);
    double f = (1.0 - 0.5 * fv) * (1.0 - 0.5 * fl);
    double rr = r * (wi[0] * wo[0] + wi[1] * wo[1] + wi[2] * wo[2] + 1.0);
    return f + rr * (fl + fv + fl * fv * (rr - 1.0));
}

/* Albedo of colour x factor / pi by a midpoint rule over the hemisphere. */
static double diffuse_albedo_reference(double r, double mu)
{
    double wo[3] = {sqrt(1.0 - mu * mu), 0.0, mu}, sum = 0.0;
    const int nt = 256, np = 256;
    for (int a = 0; a < nt; ++a) {
        double ct = (a + 0.5) / nt, st = sqrt(1.0 - ct * ct); /* uniform in cos theta */
        for (int b = 0; b < np; ++b) {
            double phi = 2.0 * PI * (b + 0.5) / np;
            double wi[3] = {st * cos(phi), st * sin(phi), ct};
            sum += diffuse_factor(r, wo, wi) / PI * ct;
        }
    }
    return sum * 2.0 * PI / ((double)nt * np);
}

static double sampled_albedo(const sunlit_material *m, double mu, int n)
{
    double wo[3] = {sqrt(1.0 - mu * mu), 0.0, mu}, sum = 0.0;
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            sunlit_material_sample_direction(m, wo, (a + 0.5) / n, (b + 0.5) / n,
                                             ((a * 7 + b * 13) % 64 + 0.5) / 64.0, &s);
            if (s.flags)
                sum += s.weight[0];
        }
    return sum / ((double)n * n);
}

static void test_diffuse(void)
{
    const double rough[] = {0.0, 0.5, 1.0};
    const double mus[] = {0.1, 0.5, 1.0};
    for (int i = 0; i < 3; ++i) {
        sunlit_material *m = make(SUNLIT_MATERIAL_DISNEY_DIFFUSE, 1.0, rough[i] * rough[i]);
        if (!m)
            return;
        for (int k = 0; k < 3; ++k) {
            double reference = diffuse_albedo_reference(rough[i], mus[k]);
            double sampled = sampled_albedo(m, mus[k], 128);
            CHECK_REL(sampled, reference, 0.005);
            if (mus[k] == 0.1)
                printf("  principled diffuse, roughness %.1f, cos 0.1: albedo %.4f (Lambert 1)\n",
                       rough[i], sampled);
        }
        /* Retro-reflection: at grazing view a rough surface outshines
         * Lambert, a smooth one falls short (Burley 2012, fig. 13). */
        double grazing = diffuse_albedo_reference(rough[i], 0.1);
        CHECK(rough[i] == 1.0 ? grazing > 1.0 : rough[i] == 0.0 ? grazing < 1.0 : 1);
        sunlit_material_destroy(m);
    }
}

static void test_add(void)
{
    sunlit_material *a = make(SUNLIT_MATERIAL_LAMBERT, 0.5, 0.2);
    sunlit_material *b = make(SUNLIT_MATERIAL_CONDUCTOR, 0.9, 0.09);
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_ADD;
    p.base = a;
    p.second = b;
    p.mix_weight = 0.5;
    sunlit_material *sum = NULL;
    CHECK(sunlit_material_create(&p, &sum) == SUNLIT_OK);
    if (!sum || !a || !b)
        return;
    const double wo[3] = {0.3, 0.1, sqrt(1.0 - 0.1)}, wi[3] = {-0.2, 0.0, sqrt(1.0 - 0.04)};
    double va[3], vb[3], vs[3];
    sunlit_material_evaluate(a, wo, wi, va);
    sunlit_material_evaluate(b, wo, wi, vb);
    sunlit_material_evaluate(sum, wo, wi, vs);
    CHECK_REL(vs[0], va[0] + 0.5 * vb[0], 1e-5);
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    for (int k = 0; k < 16; ++k) {
        CHECK(sunlit_material_sample_direction(sum, wo, (k + 0.3) / 16, 0.6, (k + 0.5) / 16,
                                               &s) == SUNLIT_OK);
        if (!s.flags)
            continue;
        double v[3], pdf;
        sunlit_material_evaluate(sum, wo, s.wi, v);
        sunlit_material_pdf(sum, wo, s.wi, &pdf);
        CHECK_REL(s.weight[1], v[1] / pdf, 1e-4);
    }
    sunlit_material_destroy(sum);
    /* Two Lambert lobes: albedo 0.5 + 0.5 x 0.3. */
    sunlit_material *c = make(SUNLIT_MATERIAL_LAMBERT, 0.3, 0.2);
    p.second = c;
    CHECK(sunlit_material_create(&p, &sum) == SUNLIT_OK);
    if (sum) {
        CHECK_REL(sampled_albedo(sum, 0.7, 64), 0.65, 0.005);
        sunlit_material_destroy(sum);
    }
    sunlit_material_destroy(a);
    sunlit_material_destroy(b);
    sunlit_material_destroy(c);
}

static double fresnel_dielectric(double c, double eta)
{
    double g = eta * eta - 1.0 + c * c;
    if (g < 0.0)
        return 1.0;
    g = sqrt(g);
    double a = (g - c) / (g + c), b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    return 0.5 * a * a * (1.0 + b * b);
}

static void test_interpolated_fresnel(void)
{
    /* Cycles 3.x's specular 0.5: cspec0 = 0.08 x 0.5 = 0.04, index
     * 2 / (1 - sqrt(0.04)) - 1 = 1.5. */
    const double cspec0 = 0.04, ior = 2.0 / (1.0 - sqrt(0.08 * 0.5)) - 1.0;
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.fresnel_schlick = SUNLIT_FRESNEL_PRINCIPLED_3X;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = cspec0;
    p.roughness = 0.0; /* a mirror: the sample's weight is F itself */
    p.ior = ior;
    sunlit_material *m = NULL;
    CHECK(sunlit_material_create(&p, &m) == SUNLIT_OK);
    if (!m)
        return;
    const double cosines[] = {1.0, 0.5, 0.2, 0.05};
    double f0 = fresnel_dielectric(1.0, ior);
    for (int k = 0; k < 4; ++k) {
        double c = cosines[k], wo[3] = {sqrt(1.0 - c * c), 0.0, c};
        sunlit_material_sample s;
        sunlit_material_sample_init(&s);
        CHECK(sunlit_material_sample_direction(m, wo, 0.5, 0.5, 0.5, &s) == SUNLIT_OK);
        double fh = (fresnel_dielectric(c, ior) - f0) / (1.0 - f0);
        CHECK_NEAR(s.weight[0], cspec0 * (1.0 - fh) + fh, 2e-5);
    }
    sunlit_material_destroy(m);
    p.fresnel_schlick = 3;
    CHECK(sunlit_material_create(&p, &m) == SUNLIT_ERROR_INVALID_ARGUMENT);
}

static double sheen_reference(const double wo[3], const double wi[3])
{
    double h[3] = {wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]};
    double l = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    double c = (wi[0] * h[0] + wi[1] * h[1] + wi[2] * h[2]) / l;
    return pow(1.0 - c, 5.0) * wi[2];
}

static void test_sheen(void)
{
    sunlit_material *m = make(SUNLIT_MATERIAL_SHEEN_3X, 0.5, 0.2);
    const double mus[] = {1.0, 0.5, 0.1};
    double albedo[3];
    for (int k = 0; k < 3; ++k) {
        double mu = mus[k], wo[3] = {sqrt(1.0 - mu * mu), 0.0, mu};
        const double wi[3] = {-0.6, 0.3, sqrt(1.0 - 0.45)};
        double v[3];
        CHECK(sunlit_material_evaluate(m, wo, wi, v) == SUNLIT_OK);
        CHECK_REL(v[0], 0.5 * sheen_reference(wo, wi), 1e-4);
        double sum = 0.0;
        const int nt = 256, np = 256;
        for (int a = 0; a < nt; ++a) {
            double ct = (a + 0.5) / nt, st = sqrt(1.0 - ct * ct);
            for (int b = 0; b < np; ++b) {
                double phi = 2.0 * PI * (b + 0.5) / np;
                double w[3] = {st * cos(phi), st * sin(phi), ct};
                sum += 0.5 * sheen_reference(wo, w);
            }
        }
        albedo[k] = sum * 2.0 * PI / ((double)nt * np);
        CHECK_NEAR(sampled_albedo(m, mu, 128), albedo[k], 2e-3 + 0.02 * albedo[k]);
    }
    /* Grazing retro-reflection: the lobe grows towards the horizon. */
    CHECK(albedo[0] < 0.02 && albedo[2] > 5.0 * albedo[0]);
    sunlit_material_destroy(m);
}

int main(void)
{
    test_sheen();
    test_diffuse();
    test_add();
    test_interpolated_fresnel();
    return check_report("test_principled_3x");
}
