/*
 * test_material.c — the path tracer's materials through the public API:
 * chi-square of every non-delta sampler against its own pdf (bins over the
 * whole sphere in (cos theta, phi) plus one cell for "no sample", several
 * wo including grazing 89 degrees; Mitsuba's chi2.py procedure), the
 * sample weight against evaluate / pdf, white furnaces (albedo <= 1; R + T
 * = 1 for lossless smooth glass; GGX with F = 1 against an independent
 * numerical integral of the baked model's code), reciprocity of
 * reflection and Helmholtz with the eta^2 factor for transmission, the
 * table's conversion from pi f_r and its two sampling strategies, NaN-free
 * values at theta = 0 and 89.99 degrees, and bad input.
 */
#include "check.h"
#include "chi2.h"

#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static double lum(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

static void direction_at(double theta_deg, double phi_deg, double w[3])
{
    double t = theta_deg * DEG, p = phi_deg * DEG;
    w[0] = sin(t) * cos(p);
    w[1] = sin(t) * sin(p);
    w[2] = cos(t);
}

/* ---- materials used by several tests ---------------------------------- */

static sunlit_material *make(const sunlit_material_params *p)
{
    sunlit_material *m = NULL;
    CHECK_OK(sunlit_material_create(p, &m));
    return m;
}

static sunlit_material *lambert(double albedo)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = albedo;
    return make(&p);
}

static sunlit_material *conductor(double alpha, int white)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.roughness = alpha;
    if (white) { /* Schlick with F0 = 1: F = 1 at every angle */
        p.fresnel_schlick = 1;
        p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    } else {
        CHECK_OK(sunlit_metal_ior(SUNLIT_METAL_CHROMIUM, p.ior_n, p.ior_k));
    }
    return make(&p);
}

static sunlit_material *dielectric(double alpha, double ior)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_DIELECTRIC;
    p.roughness = alpha;
    p.ior = ior; /* tint_rgb defaults to 1: lossless */
    return make(&p);
}

static sunlit_material *coat(const sunlit_material *base, double alpha)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_COAT;
    p.roughness = alpha;
    p.ior = 1.5;
    p.base = base;
    return make(&p);
}

static sunlit_material *mix(const sunlit_material *a, const sunlit_material *b, double w)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_MIX;
    p.base = a;
    p.second = b;
    p.mix_weight = w;
    return make(&p);
}

static sunlit_material *table_material(const sunlit_brdf *b)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_TABLE;
    p.table = b;
    return make(&p);
}

/* A table that is far from reciprocal: pi f_r grows with the incidence
 * angle only (a function of w_i alone), so f(a, b) != f(b, a). */
static sunlit_brdf *skewed_table(void)
{
    double sigma[7], theta[9], phi[5];
    CHECK_OK(sunlit_brdf_default_axes(7, 9, 5, sigma, theta, phi));
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_create(7, sigma, 9, theta, 5, phi, &b));
    if (!b)
        return NULL;
    static double values[7 * 9 * 5 * 3];
    for (int s = 0; s < 7; ++s)
        for (int k = 0; k < 9 * 5 * 3; ++k)
            values[s * 9 * 5 * 3 + k] = 0.2 + 0.9 * sigma[s] / 90.0;
    CHECK_OK(sunlit_brdf_set_values(b, values, sizeof values / sizeof *values));
    return b;
}

/* ---- chi-square --------------------------------------------------------- */

#define NT 24 /* cos theta bins over [-1, 1] */
#define NP 48 /* phi bins over [0, 2 pi) */
#define SUB_Z 48   /* sub-grid per bin in cos theta for the expected counts */
#define SUB_PHI 12 /* and in phi */

static int chi2_tests = 0, chi2_failed = 0;

/* The phi sub-grid's cosines and sines, the same for every material and
 * row: made once (they were a third of this test's time). */
typedef struct sub_grid_phi {
    int count; /* sub-points per phi bin */
    double cos_phi[NP * 10 * SUB_PHI], sin_phi[NP * 10 * SUB_PHI];
} sub_grid_phi;

static sub_grid_phi coarse_phi, fine_phi;

static void sub_grid_phi_init(sub_grid_phi *grid, int count)
{
    grid->count = count;
    for (int c = 0; c < NP; ++c)
        for (int b = 0; b < count; ++b) {
            double phi = (c + (b + 0.5) / count) * (2.0 * PI / NP);
            grid->cos_phi[c * count + b] = cos(phi);
            grid->sin_phi[c * count + b] = sin(phi);
        }
}

/* The number of chi-square tests main() runs (for Bonferroni). */
#define CHI2_TESTS_TOTAL 44

static void chi2_material(const sunlit_material *m, const char *name, double theta_o_deg)
{
    const int samples = 200000;
    static double observed[NT * NP + 1], expected[NT * NP + 1];
    memset(observed, 0, sizeof observed);
    memset(expected, 0, sizeof expected);
    double wo[3];
    direction_at(theta_o_deg, 30.0, wo);
    test_rng rng = {0x9E3779B97F4A7C15ULL ^ (uint64_t)(theta_o_deg * 1000.0)};
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    int bad_weight = 0, delta = 0;
    for (int i = 0; i < samples; ++i) {
        double u1 = test_rng_next(&rng), u2 = test_rng_next(&rng), u3 = test_rng_next(&rng);
        if (sunlit_material_sample_direction(m, wo, u1, u2, u3, &s) != SUNLIT_OK) {
            ++bad_weight;
            continue;
        }
        if (!s.flags) {
            observed[NT * NP] += 1.0;
            continue;
        }
        if (s.flags & SUNLIT_MATERIAL_DELTA) {
            ++delta;
            continue;
        }
        double z = s.wi[2] < -1.0 ? -1.0 : (s.wi[2] > 1.0 ? 1.0 : s.wi[2]);
        int r = (int)((z + 1.0) * 0.5 * NT);
        if (r >= NT)
            r = NT - 1;
        double phi = atan2(s.wi[1], s.wi[0]);
        if (phi < 0.0)
            phi += 2.0 * PI;
        int c = (int)(phi / (2.0 * PI) * NP);
        if (c >= NP)
            c = NP - 1;
        observed[r * NP + c] += 1.0;
        /* weight == f cos / pdf (every 50th sample, through the API) */
        if (i % 50 == 0) {
            double f[3], pdf;
            CHECK_OK(sunlit_material_evaluate(m, wo, s.wi, f));
            CHECK_OK(sunlit_material_pdf(m, wo, s.wi, &pdf));
            if (!(fabs(pdf - s.pdf_w) <= 2e-3 * pdf + 1e-6))
                ++bad_weight;
            for (int k = 0; k < 3; ++k)
                if (!(fabs(f[k] / pdf - s.weight[k]) <= 2e-3 * fabs(s.weight[k]) + 1e-6))
                    ++bad_weight;
        }
    }
    CHECK(delta == 0);
    if (bad_weight)
        fprintf(stderr, "%s at %g deg: %d samples whose weight or pdf disagrees with "
                        "evaluate / pdf\n",
                name, theta_o_deg, bad_weight);
    CHECK(bad_weight == 0);
    /* Expected counts: the pdf integrated over each bin by a SUB_Z x SUB_PHI
     * midpoint rule in (cos theta, phi), where d omega = d cos d phi. */
    double mass = 0.0;
    double dz = 2.0 / NT, dphi = 2.0 * PI / NP;
    for (int r = 0; r < NT; ++r)
        for (int c = 0; c < NP; ++c) {
            double sum = 0.0;
            /* Lobes are thinnest in cos theta at the poles (a lobe about
             * the normal) and in phi at the horizon (about a grazing
             * mirror direction): finer sub-grids there. */
            int pole = r == 0 || r == NT - 1, equator = r == NT / 2 - 1 || r == NT / 2;
            int sub_z = pole ? 10 * SUB_Z : (equator ? 2 * SUB_Z : SUB_Z);
            const sub_grid_phi *grid = equator ? &fine_phi : &coarse_phi;
            const double *cos_phi = grid->cos_phi + c * grid->count;
            const double *sin_phi = grid->sin_phi + c * grid->count;
            for (int a = 0; a < sub_z; ++a) {
                double z = -1.0 + (r + (a + 0.5) / sub_z) * dz;
                double st = sqrt(fmax(0.0, 1.0 - z * z));
                for (int b = 0; b < grid->count; ++b) {
                    double wi[3] = {st * cos_phi[b], st * sin_phi[b], z}, pdf;
                    sunlit_material_pdf(m, wo, wi, &pdf);
                    sum += pdf;
                }
            }
            double p = sum / (sub_z * grid->count) * dz * dphi;
            expected[r * NP + c] = p * samples;
            mass += p;
        }
    CHECK(mass <= 1.0 + 2e-3);
    /* The pdf integrates to the fraction of draws that gave a direction. */
    CHECK_NEAR(mass, 1.0 - observed[NT * NP] / samples, 0.01);
    expected[NT * NP] = fmax(0.0, 1.0 - mass) * samples;
    int dof;
    double p = test_chi2_pvalue(observed, expected, NT * NP + 1, &dof);
    ++chi2_tests;
    double threshold = 0.01 / CHI2_TESTS_TOTAL;
    printf("chi2 %-26s theta_o %5.2f: p = %.4f (dof %d), pdf mass %.5f, no sample %.4f\n", name,
           theta_o_deg, p, dof, mass, observed[NT * NP] / samples);
    if (!(p > threshold))
        ++chi2_failed;
    CHECK(p > threshold);
}

static void test_chi2(void)
{
    sub_grid_phi_init(&coarse_phi, SUB_PHI);
    sub_grid_phi_init(&fine_phi, 10 * SUB_PHI);
    sunlit_material *white = lambert(0.8);
    sunlit_material *rough_metal = conductor(0.3, 0);
    sunlit_material *glossy_metal = conductor(0.1, 0);
    sunlit_material *rough_glass = dielectric(0.3, 1.5);
    sunlit_material *clearcoat = coat(white, 0.2);
    sunlit_material *partial = mix(white, rough_metal, 0.4);
    sunlit_brdf_model_params bp;
    sunlit_brdf_model_params_init(&bp);
    bp.model = SUNLIT_BRDF_GGX_CONDUCTOR;
    bp.roughness = 0.3;
    sunlit_brdf *baked = NULL;
    CHECK_OK(sunlit_brdf_bake(&bp, 16, 24, 16, &baked));
    sunlit_material *swap = table_material(baked);
    sunlit_brdf *skew = skewed_table();
    sunlit_material *fallback = table_material(skew);
    const struct {
        const sunlit_material *m;
        const char *name;
    } cases[] = {
        {white, "lambert"},
        {rough_metal, "conductor a=0.3"},
        {glossy_metal, "conductor a=0.1"},
        {rough_glass, "rough dielectric a=0.3"},
        {clearcoat, "coat a=0.2 over lambert"},
        {partial, "mix lambert/conductor"},
        {swap, "table (reciprocity swap)"},
        {fallback, "table (cosine+swap MIS)"},
    };
    const double angles[] = {0.0, 30.0, 60.0, 89.0};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k)
        for (size_t a = 0; a < sizeof angles / sizeof *angles; ++a)
            chi2_material(cases[k].m, cases[k].name, angles[a]);
    /* The dielectric from inside, where total internal reflection starts
     * at 41.8 degrees, and a few more angles across it. */
    sunlit_material *glass_inside = rough_glass;
    const double inside[] = {180.0, 160.0, 140.0, 130.0, 120.0, 100.0, 91.0};
    for (size_t a = 0; a < sizeof inside / sizeof *inside; ++a)
        chi2_material(glass_inside, "rough dielectric inside", inside[a]);
    /* Seen from below, opaque materials are two-sided. */
    chi2_material(rough_metal, "conductor from below", 150.0);
    chi2_material(clearcoat, "coat from below", 120.0);
    chi2_material(swap, "table from below", 135.0);
    chi2_material(white, "lambert from below", 179.0);
    chi2_material(partial, "mix from below", 100.0);
    CHECK(chi2_tests == CHI2_TESTS_TOTAL);
    sunlit_material_destroy(white);
    sunlit_material_destroy(rough_metal);
    sunlit_material_destroy(glossy_metal);
    sunlit_material_destroy(rough_glass);
    sunlit_material_destroy(clearcoat);
    sunlit_material_destroy(partial);
    sunlit_material_destroy(swap);
    sunlit_material_destroy(fallback);
    sunlit_brdf_destroy(baked);
    sunlit_brdf_destroy(skew);
}

/* ---- furnaces ------------------------------------------------------------ */

/* Monte Carlo albedo through the sampler: E[weight]; for transmission the
 * weight is scaled by eta_rel^2 (the radiance factor) when energy is
 * wanted instead of radiance. */
static void mc_albedo(const sunlit_material *m, const double wo[3], int samples,
                      double energy_eta, double out[3], double *reflected_fraction)
{
    test_rng rng = {0xD1B54A32D192ED03ULL};
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    double sum[3] = {0, 0, 0};
    int reflected = 0;
    for (int i = 0; i < samples; ++i) {
        double u1 = test_rng_next(&rng), u2 = test_rng_next(&rng), u3 = test_rng_next(&rng);
        CHECK_OK(sunlit_material_sample_direction(m, wo, u1, u2, u3, &s));
        if (!s.flags)
            continue;
        double scale = 1.0;
        if (s.flags & SUNLIT_MATERIAL_TRANSMISSION) {
            double e = wo[2] > 0.0 ? energy_eta : 1.0 / energy_eta;
            scale = e * e;
        } else {
            ++reflected;
        }
        for (int c = 0; c < 3; ++c)
            sum[c] += s.weight[c] * scale;
    }
    for (int c = 0; c < 3; ++c)
        out[c] = sum[c] / samples;
    if (reflected_fraction)
        *reflected_fraction = (double)reflected / samples;
}

/* Quadrature of evaluate over the sphere: Int f |cos| d omega. */
static double quadrature_albedo(const sunlit_material *m, const double wo[3], int n)
{
    double sum = 0.0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < 2 * n; ++b) {
            double z = -1.0 + (a + 0.5) * 2.0 / n;
            double phi = (b + 0.5) * PI / n;
            double st = sqrt(1.0 - z * z);
            double wi[3] = {st * cos(phi), st * sin(phi), z}, f[3];
            sunlit_material_evaluate(m, wo, wi, f);
            sum += lum(f);
        }
    return sum * (2.0 / n) * (PI / n);
}

static double fresnel_exact(double cos_i, double eta)
{
    double s2 = (1.0 - cos_i * cos_i) / (eta * eta);
    if (s2 >= 1.0)
        return 1.0;
    double ct = sqrt(1.0 - s2);
    double rs = (cos_i - eta * ct) / (cos_i + eta * ct);
    double rp = (eta * cos_i - ct) / (eta * cos_i + ct);
    return 0.5 * (rs * rs + rp * rp);
}

static void test_furnaces(void)
{
    const int n = 100000;
    double wo[3], a[3], refl;
    /* Lambert: exactly the albedo; quadrature agrees. */
    sunlit_material *white = lambert(1.0);
    direction_at(40.0, 0.0, wo);
    mc_albedo(white, wo, n, 1.0, a, NULL);
    CHECK_NEAR(a[1], 1.0, 1e-6);
    CHECK_NEAR(quadrature_albedo(white, wo, 200), 1.0, 1e-3);

    /* Smooth dielectric, lossless: every sample carries R or T with
     * R + T = 1, reflection chosen with the exact Fresnel probability
     * (binomial 4 sigma), the normal-incidence value ((eta-1)/(eta+1))^2. */
    sunlit_material *glass = dielectric(0.0, 1.5);
    const double angles[] = {0.0, 45.0, 80.0, 89.0, 180.0, 150.0, 135.0, 100.0};
    for (size_t k = 0; k < sizeof angles / sizeof *angles; ++k) {
        direction_at(angles[k], 10.0, wo);
        mc_albedo(glass, wo, n, 1.5, a, &refl);
        CHECK_NEAR(a[0], 1.0, 1e-5);
        CHECK_NEAR(a[2], 1.0, 1e-5);
        double f = fresnel_exact(fabs(wo[2]), wo[2] > 0.0 ? 1.5 : 1.0 / 1.5);
        CHECK_NEAR(refl, f, 4.0 * sqrt(f * (1.0 - f) / n) + 1e-6);
        if (angles[k] == 0.0)
            CHECK_NEAR(f, 0.04, 1e-12);
        if (angles[k] == 135.0)
            CHECK_NEAR(refl, 1.0, 0.0); /* beyond the critical angle 41.8 */
    }
    /* Thin glass: R + T = 1 and R = 2F / (1 + F). */
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_THIN_GLASS;
    sunlit_material *window = make(&p);
    for (int k = 0; k < 3; ++k) {
        direction_at(30.0 * k + (k == 2 ? 29.0 : 0.0), 0.0, wo);
        mc_albedo(window, wo, n, 1.0, a, &refl);
        CHECK_NEAR(a[1], 1.0, 1e-6);
        double f = fresnel_exact(wo[2], 1.5), r = 2.0 * f / (1.0 + f);
        CHECK_NEAR(refl, r, 4.0 * sqrt(r * (1.0 - r) / n) + 1e-6);
    }
    /* Thin glass transmits straight through. */
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    direction_at(60.0, 45.0, wo);
    CHECK_OK(sunlit_material_sample_direction(window, wo, 0.5, 0.5, 0.999, &s));
    CHECK(s.flags == (SUNLIT_MATERIAL_TRANSMISSION | SUNLIT_MATERIAL_DELTA));
    CHECK_NEAR(s.wi[0], -wo[0], 1e-6);
    CHECK_NEAR(s.wi[2], -wo[2], 1e-6);

    /* GGX with F = 1: the albedo is 1 minus the single-scattering loss of
     * the model; the sampler (mean of G2/G1), the quadrature of evaluate,
     * and the baked-model code (brdf/models.c, double precision, its own
     * quadrature about the mirror direction; eta = 0 gives F = 1) agree. */
    const double alphas[] = {0.1, 0.3, 0.6, 1.0};
    const double thetas[] = {0.0, 60.0, 85.0};
    for (size_t k = 0; k < sizeof alphas / sizeof *alphas; ++k) {
        sunlit_material *mirror = conductor(alphas[k], 1);
        sunlit_brdf_model_params bp;
        sunlit_brdf_model_params_init(&bp);
        bp.model = SUNLIT_BRDF_GGX_CONDUCTOR;
        bp.roughness = alphas[k];
        for (int c = 0; c < 3; ++c)
            bp.ior_n[c] = bp.ior_k[c] = 0.0;
        for (size_t t = 0; t < sizeof thetas / sizeof *thetas; ++t) {
            direction_at(thetas[t], 0.0, wo);
            mc_albedo(mirror, wo, n, 1.0, a, NULL);
            double model[3];
            CHECK_OK(sunlit_brdf_model_albedo(&bp, thetas[t], model));
            printf("furnace GGX F=1 alpha %.2f theta %4.1f: sampler %.5f, model %.5f\n",
                   alphas[k], thetas[t], a[1], model[1]);
            CHECK(a[1] <= 1.0 + 1e-6);
            CHECK_NEAR(a[1], model[1], 0.005);
            if (alphas[k] >= 0.3)
                CHECK_NEAR(quadrature_albedo(mirror, wo, 400), model[1], 0.01);
        }
        /* The loss grows with roughness (the single-scattering model). */
        direction_at(0.0, 0.0, wo);
        mc_albedo(mirror, wo, n, 1.0, a, NULL);
        if (alphas[k] <= 0.1)
            CHECK(a[1] > 0.98); /* the model loses 1.2% at alpha 0.1 */
        if (alphas[k] >= 1.0)
            CHECK(a[1] < 0.9);
        sunlit_material_destroy(mirror);
    }

    /* Energy bounds: albedo <= 1 for every material at many angles. */
    sunlit_material *rough_glass = dielectric(0.3, 1.5);
    sunlit_material *smooth_coat = coat(white, 0.0);
    sunlit_material *rough_coat = coat(white, 0.3);
    sunlit_material *metal = conductor(0.2, 1);
    sunlit_material *coated_metal = coat(metal, 0.05);
    sunlit_material *blend = mix(white, metal, 0.5);
    const sunlit_material *all[] = {white, glass, window, rough_glass, smooth_coat,
                                    rough_coat, coated_metal, blend};
    const char *names[] = {"lambert", "glass", "thin glass", "rough glass", "smooth coat",
                           "rough coat", "coated metal", "mix"};
    /* energy: transmission through one interface of index 1.5 carries
     * eta^2 more energy than its radiance weight; thin glass none */
    const double energy_eta[] = {1.0, 1.5, 1.0, 1.5, 1.0, 1.0, 1.0, 1.0};
    for (size_t k = 0; k < sizeof all / sizeof *all; ++k) {
        double highest = 0.0;
        for (int t = 0; t <= 9; ++t) {
            direction_at(t == 9 ? 89.0 : 10.0 * t, 0.0, wo);
            mc_albedo(all[k], wo, 40000, energy_eta[k], a, NULL);
            highest = fmax(highest, a[1]);
        }
        printf("furnace %-12s: highest albedo %.5f\n", names[k], highest);
        CHECK(highest <= 1.0 + 0.01);
    }
    /* A coat over a Lambert base keeps the coupled model's energy
     * (material.c, Kelemen and Szirmay-Kalos 2001): over white it is a
     * white furnace, 1 at every angle, smooth or rough; over a base of
     * albedo rho it reflects E_c + (1 - E_c) rho, E_c the coat alone (the
     * coat over black). By quadrature of evaluate (the smooth coat's mirror
     * is a delta: its mass F(wo) is added), and through the sampler. */
    {
        sunlit_material *black = lambert(0.0), *half = lambert(0.5);
        const double coat_alphas[] = {0.0, 0.15, 0.3, 1.0};
        const double coat_thetas[] = {0.0, 45.0, 75.0, 88.0};
        double worst_white = 0.0, worst_half = 0.0;
        for (int ka = 0; ka < 4; ++ka) {
            sunlit_material *on_white = coat(white, coat_alphas[ka]);
            sunlit_material *on_black = coat(black, coat_alphas[ka]);
            sunlit_material *on_half = coat(half, coat_alphas[ka]);
            for (int kt = 0; kt < 4; ++kt) {
                direction_at(coat_thetas[kt], 30.0, wo);
                double e_white, e_black, e_half;
                if (coat_alphas[ka] > 0.0) {
                    e_white = quadrature_albedo(on_white, wo, 400);
                    e_black = quadrature_albedo(on_black, wo, 400);
                    e_half = quadrature_albedo(on_half, wo, 400);
                } else {
                    double mirror = fresnel_exact(wo[2], 1.5);
                    e_white = mirror + quadrature_albedo(on_white, wo, 400);
                    e_black = mirror;
                    e_half = mirror + quadrature_albedo(on_half, wo, 400);
                }
                worst_white = fmax(worst_white, fabs(e_white - 1.0));
                worst_half = fmax(worst_half, fabs(e_half - (e_black + (1.0 - e_black) * 0.5)));
                double sampled[3];
                mc_albedo(on_white, wo, n, 1.0, sampled, NULL);
                CHECK_NEAR(sampled[1], 1.0, 0.01);
            }
            sunlit_material_destroy(on_white);
            sunlit_material_destroy(on_black);
            sunlit_material_destroy(on_half);
        }
        printf("coat over Lambert: white furnace off by at most %.5f, rho 0.5 off the coupled "
               "model by at most %.5f\n", worst_white, worst_half);
        CHECK(worst_white < 0.004);
        CHECK(worst_half < 0.004);
        sunlit_material_destroy(black);
        sunlit_material_destroy(half);
    }
    direction_at(0.0, 0.0, wo);
    /* The rough dielectric loses only by masking: within 5% of 1 at
     * alpha 0.3, normal incidence, R + T in energy. */
    mc_albedo(rough_glass, wo, n, 1.5, a, NULL);
    CHECK(a[1] <= 1.0 + 0.005 && a[1] > 0.95);
    /* The mix is the weighted sum of its parts. */
    double am[3], aw[3], ab[3];
    direction_at(50.0, 0.0, wo);
    mc_albedo(white, wo, n, 1.0, aw, NULL);
    mc_albedo(metal, wo, n, 1.0, am, NULL);
    mc_albedo(blend, wo, 4 * n, 1.0, ab, NULL);
    CHECK_NEAR(ab[1], 0.5 * aw[1] + 0.5 * am[1], 0.01);

    sunlit_material_destroy(white);
    sunlit_material_destroy(glass);
    sunlit_material_destroy(window);
    sunlit_material_destroy(rough_glass);
    sunlit_material_destroy(smooth_coat);
    sunlit_material_destroy(rough_coat);
    sunlit_material_destroy(metal);
    sunlit_material_destroy(coated_metal);
    sunlit_material_destroy(blend);
}

/* ---- reciprocity ----------------------------------------------------------- */

static void test_reciprocity(void)
{
    sunlit_material *white = lambert(0.7);
    sunlit_material *metal = conductor(0.25, 0);
    sunlit_material *rough_glass = dielectric(0.25, 1.5);
    sunlit_material *rough_coat = coat(white, 0.2);
    sunlit_material *blend = mix(white, metal, 0.3);
    const sunlit_material *reflecting[] = {white, metal, rough_glass, rough_coat, blend};
    test_rng rng = {12345};
    int bad = 0, tested = 0;
    for (size_t k = 0; k < sizeof reflecting / sizeof *reflecting; ++k)
        for (int i = 0; i < 2000; ++i) {
            double a[3], b[3];
            direction_at(89.0 * test_rng_next(&rng), 360.0 * test_rng_next(&rng), a);
            direction_at(89.0 * test_rng_next(&rng), 360.0 * test_rng_next(&rng), b);
            double fab[3], fba[3];
            CHECK_OK(sunlit_material_evaluate(reflecting[k], a, b, fab));
            CHECK_OK(sunlit_material_evaluate(reflecting[k], b, a, fba));
            /* f(b -> a) = f(a -> b): divide the cosines out. */
            for (int c = 0; c < 3; ++c) {
                double x = fab[c] / b[2], y = fba[c] / a[2];
                ++tested;
                if (!(fabs(x - y) <= 2e-4 * fmax(x, y) + 1e-7))
                    ++bad;
            }
        }
    CHECK(tested > 0 && bad == 0);
    /* Transmission (Veach 1997, eq. 5.14): f(wi -> wo) / eta_o^2 =
     * f(wo -> wi) / eta_i^2, eta the index on each direction's side. */
    bad = 0;
    tested = 0;
    const double eta = 1.5;
    for (int i = 0; i < 4000; ++i) {
        double a[3], b[3];
        direction_at(89.0 * test_rng_next(&rng), 360.0 * test_rng_next(&rng), a);
        direction_at(180.0 - 89.0 * test_rng_next(&rng), 360.0 * test_rng_next(&rng), b);
        double fab[3], fba[3];
        CHECK_OK(sunlit_material_evaluate(rough_glass, a, b, fab)); /* light from b to a */
        CHECK_OK(sunlit_material_evaluate(rough_glass, b, a, fba));
        double x = fab[1] / fabs(b[2]) / 1.0;   /* eta_o = 1 (a outside) */
        double y = fba[1] / fabs(a[2]) / (eta * eta); /* eta_o = eta (b inside) */
        if (x == 0.0 && y == 0.0)
            continue;
        ++tested;
        if (!(fabs(x - y) <= 2e-3 * fmax(x, y) + 1e-6)) { /* float */
            ++bad;
            fprintf(stderr, "Helmholtz: a (%g %g %g) b (%g %g %g): %g vs %g\n", a[0], a[1],
                    a[2], b[0], b[1], b[2], x, y);
        }
    }
    printf("Helmholtz with eta^2: %d of %d transmission pairs off\n", bad, tested);
    CHECK(tested > 1000 && bad == 0);
    sunlit_material_destroy(white);
    sunlit_material_destroy(metal);
    sunlit_material_destroy(rough_glass);
    sunlit_material_destroy(rough_coat);
    sunlit_material_destroy(blend);
}

/* ---- the table at the tracer's boundary ------------------------------------ */

static void test_table(void)
{
    /* One conversion: a white Lambert table stores pi f_r = 1, so
     * f cos = cos / pi. */
    sunlit_brdf_model_params bp;
    sunlit_brdf_model_params_init(&bp);
    for (int c = 0; c < 3; ++c)
        bp.albedo_rgb[c] = 1.0;
    sunlit_brdf *flat = NULL;
    CHECK_OK(sunlit_brdf_bake(&bp, 8, 8, 8, &flat));
    sunlit_material *m = table_material(flat);
    double wo[3], wi[3], f[3], pdf;
    direction_at(20.0, 0.0, wo);
    direction_at(50.0, 120.0, wi);
    CHECK_OK(sunlit_material_evaluate(m, wo, wi, f));
    CHECK_NEAR(f[0], cos(50.0 * DEG) / PI, 1e-6);
    /* Reciprocal table: sampled by the swap, pdf = the table's own with the
     * roles exchanged. */
    double table_pdf;
    CHECK_OK(sunlit_material_pdf(m, wo, wi, &pdf));
    CHECK_OK(sunlit_brdf_pdf(flat, wo, wi, &table_pdf));
    CHECK_NEAR(pdf, table_pdf, 1e-5 * table_pdf);
    sunlit_material_destroy(m);

    /* A non-reciprocal table: the fallback mixes cosine sampling in. */
    sunlit_brdf *skew = skewed_table();
    double error;
    CHECK_OK(sunlit_brdf_reciprocity_error(skew, &error));
    CHECK(error > SUNLIT_MATERIAL_TABLE_SWAP_TOLERANCE);
    m = table_material(skew);
    CHECK_OK(sunlit_material_pdf(m, wo, wi, &pdf));
    CHECK_OK(sunlit_brdf_pdf(skew, wo, wi, &table_pdf));
    CHECK_NEAR(pdf, 0.5 * cos(50.0 * DEG) / PI + 0.5 * table_pdf, 1e-5);
    /* Its value is the table's f(wi -> wo), the table's own orientation. */
    double rgb[3];
    sunlit_brdf_evaluate(skew, wi, wo, rgb);
    CHECK_OK(sunlit_material_evaluate(m, wo, wi, f));
    CHECK_NEAR(f[1], rgb[1] / PI * wi[2], 1e-6);
    /* The estimate of its albedo through the sampler matches the table's
     * own quadrature (unbiased whichever strategy). */
    double a[3];
    direction_at(35.0, 0.0, wo);
    mc_albedo(m, wo, 200000, 1.0, a, NULL);
    /* the albedo of wo as the *outgoing* direction: Int f(wi -> wo) cos_i */
    double q = quadrature_albedo(m, wo, 300);
    CHECK_NEAR(a[1], q, 0.01 * q);
    sunlit_material_destroy(m);
    sunlit_brdf_destroy(skew);
    sunlit_brdf_destroy(flat);
}

/* ---- extremes and bad input ---------------------------------------------------- */

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static void test_extremes(void)
{
    sunlit_material *white = lambert(0.5);
    sunlit_material *mirror = conductor(0.0, 0);
    sunlit_material *metal = conductor(0.001, 0);
    sunlit_material *glass = dielectric(0.0, 1.5);
    sunlit_material *rough_glass = dielectric(0.001, 1.5);
    sunlit_material *clearcoat = coat(metal, 0.0);
    sunlit_material *rough_coat = coat(white, 0.001);
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_THIN_GLASS;
    sunlit_material *window = make(&p);
    p.type = SUNLIT_MATERIAL_EMISSION;
    p.emission_rgb[0] = 5.0;
    p.emission_rgb[1] = 4.0;
    p.emission_rgb[2] = 3.0;
    sunlit_material *lamp = make(&p);
    const sunlit_material *all[] = {white, mirror, metal, glass, rough_glass,
                                    clearcoat, rough_coat, window, lamp};
    const double thetas[] = {0.0, 89.99, 90.0 - 1e-6, 180.0, 90.01};
    const double us[] = {0.0, 0.5, 0.999999};
    int bad = 0;
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    for (size_t k = 0; k < sizeof all / sizeof *all; ++k)
        for (size_t t = 0; t < sizeof thetas / sizeof *thetas; ++t) {
            double wo[3];
            direction_at(thetas[t], 17.0, wo);
            for (size_t a = 0; a < 3; ++a)
                for (size_t b = 0; b < 3; ++b)
                    for (size_t c = 0; c < 3; ++c) {
                        CHECK_OK(sunlit_material_sample_direction(all[k], wo, us[a], us[b],
                                                                  us[c], &s));
                        if (!finite3(s.wi) || !finite3(s.weight) || !isfinite(s.pdf_w) ||
                            s.pdf_w < 0.0 || (s.flags && !(s.pdf_w > 0.0)))
                            ++bad;
                        double f[3], pdf;
                        CHECK_OK(sunlit_material_evaluate(all[k], wo, s.wi, f));
                        CHECK_OK(sunlit_material_pdf(all[k], wo, s.wi, &pdf));
                        if (!finite3(f) || !isfinite(pdf))
                            ++bad;
                        /* and at the pole and the horizon as wi */
                        double wi[3];
                        direction_at(thetas[(t + a) % 5], 200.0, wi);
                        CHECK_OK(sunlit_material_evaluate(all[k], wo, wi, f));
                        CHECK_OK(sunlit_material_pdf(all[k], wo, wi, &pdf));
                        if (!finite3(f) || !isfinite(pdf))
                            ++bad;
                    }
        }
    CHECK(bad == 0);
    /* Mirror: the exact reflection with the complex Fresnel of chromium. */
    double wo[3];
    direction_at(0.0, 0.0, wo);
    CHECK_OK(sunlit_material_sample_direction(mirror, wo, 0.3, 0.3, 0.3, &s));
    CHECK(s.flags == (SUNLIT_MATERIAL_REFLECTION | SUNLIT_MATERIAL_DELTA));
    double n[3], kk[3];
    CHECK_OK(sunlit_metal_ior(SUNLIT_METAL_CHROMIUM, n, kk));
    double r0 = ((n[1] - 1) * (n[1] - 1) + kk[1] * kk[1]) / ((n[1] + 1) * (n[1] + 1) + kk[1] * kk[1]);
    CHECK_NEAR(s.weight[1], r0, 1e-5);
    CHECK(r0 > 0.5 && r0 < 0.7); /* chrome reflects about 60% at normal incidence */
    /* Emission: one-sided. */
    double e[3];
    CHECK_OK(sunlit_material_emission(lamp, wo, e));
    CHECK_NEAR(e[0], 5.0, 1e-6);
    direction_at(120.0, 0.0, wo);
    CHECK_OK(sunlit_material_emission(lamp, wo, e));
    CHECK_NEAR(e[0], 0.0, 0.0);
    CHECK_OK(sunlit_material_emission(white, wo, e));
    CHECK_NEAR(e[1], 0.0, 0.0);
    for (size_t k = 0; k < sizeof all / sizeof *all; ++k)
        sunlit_material_destroy((sunlit_material *)all[k]);
}

static void test_bad_input(void)
{
    sunlit_material *m = NULL;
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    CHECK_STATUS(sunlit_material_create(NULL, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_material_create(&p, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_material_params q = p;
    q.size = 0; /* never initialised */
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "size") != NULL);
    q = p;
    q.color_rgb[1] = NAN;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "color_rgb[1]") != NULL);
    q = p;
    q.type = SUNLIT_MATERIAL_THIN_GLASS;
    q.tint_rgb[2] = 1.5;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "tint_rgb[2]") != NULL);
    q = p;
    q.type = SUNLIT_MATERIAL_CONDUCTOR;
    q.roughness = NAN;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    q.roughness = 1e-4;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    q.roughness = 0.2;
    q.ior_k[2] = -1.0;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    q = p;
    q.type = SUNLIT_MATERIAL_DIELECTRIC;
    q.ior = 0.5;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "ior") != NULL);
    q = p;
    q.type = SUNLIT_MATERIAL_MIX;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    q.type = (sunlit_material_type)42;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    q = p;
    q.type = SUNLIT_MATERIAL_TABLE;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    q = p;
    q.emission_rgb[0] = INFINITY;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* A coat over glass is refused: the coat needs an opaque base. */
    sunlit_material *glass = dielectric(0.0, 1.5);
    q = p;
    q.type = SUNLIT_MATERIAL_COAT;
    q.base = glass;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "opaque") != NULL);
    /* A stale table is refused. */
    sunlit_brdf_model_params bp;
    sunlit_brdf_model_params_init(&bp);
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_bake(&bp, 4, 4, 4, &b));
    double one[3] = {1, 1, 1};
    CHECK_OK(sunlit_brdf_set_value(b, 0, 0, 0, one));
    q = p;
    q.type = SUNLIT_MATERIAL_TABLE;
    q.table = b;
    CHECK_STATUS(sunlit_material_create(&q, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_brdf_destroy(b);
    /* Nesting is limited and children are copied. */
    sunlit_material *white = lambert(0.5);
    sunlit_material *level = coat(white, 0.1);
    for (int k = 0; k < 6; ++k) {
        sunlit_material *next = coat(level, 0.1);
        sunlit_material_destroy(level);
        level = next;
    }
    q = p;
    q.type = SUNLIT_MATERIAL_COAT;
    q.base = level;
    sunlit_material *deep = NULL;
    CHECK_STATUS(sunlit_material_create(&q, &deep), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_material_destroy(level);
    sunlit_material *owned = coat(white, 0.1);
    sunlit_material_destroy(white); /* the coat keeps its copy */
    double wo[3] = {0, 0, 1}, wi[3] = {0.6, 0, 0.8}, f[3], pdf;
    CHECK_OK(sunlit_material_evaluate(owned, wo, wi, f));
    CHECK(f[0] > 0.0);
    /* Directions and random numbers. */
    double nan3[3] = {NAN, 0, 1}, longer[3] = {0, 0, 2};
    CHECK_STATUS(sunlit_material_evaluate(owned, nan3, wi, f), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_material_evaluate(owned, wo, longer, f), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "unit") != NULL);
    CHECK_STATUS(sunlit_material_evaluate(NULL, wo, wi, f), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_material_pdf(owned, wo, NULL, &pdf), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_material_sample s;
    sunlit_material_sample_init(&s);
    CHECK_STATUS(sunlit_material_sample_direction(owned, wo, 1.5, 0, 0, &s),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_material_sample_direction(owned, wo, NAN, 0, 0, &s),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_material_sample_direction(owned, wo, 0, 0, 0, NULL),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    s.size = 3;
    CHECK_STATUS(sunlit_material_sample_direction(owned, wo, 0, 0, 0, &s),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_metal_ior((sunlit_metal)9, wi, wo), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_material_destroy(owned);
    sunlit_material_destroy(glass);
    sunlit_material_destroy(NULL);
}

int main(void)
{
    test_bad_input();
    test_extremes();
    test_table();
    test_reciprocity();
    test_furnaces();
    test_chi2();
    return check_report("test_material");
}
