/*
 * test_brdf.c — tabular BRDFs through the public API: the coordinate
 * transform, baked models against their analytic form, albedo and the
 * white furnace, reciprocity, and chi-square tests of the table sampler
 * against its own pdf.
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

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void random_direction_above(test_rng *rng, double w[3])
{
    /* Uniform on the upper hemisphere, strictly above it. */
    double z = 1e-3 + (1.0 - 1e-3) * test_rng_next(rng);
    double r = sqrt(1.0 - z * z), phi = 2.0 * PI * test_rng_next(rng);
    w[0] = r * cos(phi);
    w[1] = r * sin(phi);
    w[2] = z;
}

static double lum(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

/* ---- coordinates -------------------------------------------------------- */

static void test_coordinates(void)
{
    /* The frame: phi = 0 turns r towards n; theta = sigma reaches n itself;
     * phi = 90 turns towards +y. */
    double wi[3], wo[3];
    sunlit_brdf_angles_to_directions(30.0, 30.0, 0.0, wi, wo);
    CHECK_NEAR(wi[0], sin(30 * DEG), 1e-15);
    CHECK_NEAR(wi[2], cos(30 * DEG), 1e-15);
    CHECK_NEAR(wo[0], 0.0, 1e-15);
    CHECK_NEAR(wo[1], 0.0, 1e-15);
    CHECK_NEAR(wo[2], 1.0, 1e-15);
    sunlit_brdf_angles_to_directions(30.0, 90.0, 90.0, wi, wo);
    CHECK_NEAR(wo[1], 1.0, 1e-15);
    sunlit_brdf_angles_to_directions(40.0, 0.0, 123.0, wi, wo);
    CHECK_NEAR(wo[0], -sin(40 * DEG), 1e-15); /* the mirror direction */
    CHECK_NEAR(wo[2], cos(40 * DEG), 1e-15);

    /* inverse(forward(x)) = x over a grid including the poles: sigma 0 and
     * 90, theta 0 (phi undefined: returned as 0) and 180. */
    const double sigmas[] = {0.0, 1e-7, 10.0, 45.0, 80.0, 89.999, 90.0};
    const double thetas[] = {0.0, 1e-6, 0.5, 20.0, 90.0, 135.0, 179.5, 180.0};
    const double phis[] = {0.0, 1e-5, 45.0, 180.0, 270.0, 359.9};
    double worst = 0.0;
    for (size_t a = 0; a < sizeof sigmas / sizeof *sigmas; ++a)
        for (size_t b = 0; b < sizeof thetas / sizeof *thetas; ++b)
            for (size_t c = 0; c < sizeof phis / sizeof *phis; ++c) {
                double s, t, f;
                sunlit_brdf_angles_to_directions(sigmas[a], thetas[b], phis[c], wi, wo);
                CHECK_NEAR(dot3(wo, wo), 1.0, 1e-14);
                sunlit_brdf_directions_to_angles(wi, wo, &s, &t, &f);
                worst = fmax(worst, fabs(s - sigmas[a]));
                worst = fmax(worst, fabs(t - thetas[b]));
                if (thetas[b] == 0.0 || thetas[b] == 180.0) {
                    CHECK(f == 0.0 || thetas[b] == 180.0);
                } else if (thetas[b] > 1e-4) {
                    double d = fabs(f - phis[c]);
                    worst = fmax(worst, fmin(d, 360.0 - d) * sin(thetas[b] * DEG));
                }
            }
    printf("coordinates: worst round-trip error %.3g degrees\n", worst);
    CHECK(worst < 1e-8);

    /* forward(inverse(w)) = w, and isotropy: turning both directions about
     * n changes no angle. */
    test_rng rng = {42};
    double worst_dir = 0.0, worst_turn = 0.0;
    for (int i = 0; i < 2000; ++i) {
        double a[3], b[3], s, t, f, s2, t2, f2, ai[3], bo[3];
        random_direction_above(&rng, a);
        random_direction_above(&rng, b);
        sunlit_brdf_directions_to_angles(a, b, &s, &t, &f);
        double psi = atan2(a[1], a[0]);
        double c = cos(-psi), sn = sin(-psi);
        double a0[3] = {c * a[0] - sn * a[1], sn * a[0] + c * a[1], a[2]};
        double b0[3] = {c * b[0] - sn * b[1], sn * b[0] + c * b[1], b[2]};
        sunlit_brdf_angles_to_directions(s, t, f, ai, bo);
        for (int k = 0; k < 3; ++k) {
            worst_dir = fmax(worst_dir, fabs(ai[k] - a0[k]));
            worst_dir = fmax(worst_dir, fabs(bo[k] - b0[k]));
        }
        sunlit_brdf_directions_to_angles(a0, b0, &s2, &t2, &f2);
        double df = fabs(f - f2);
        worst_turn = fmax(worst_turn, fmax(fabs(s - s2), fabs(t - t2)));
        worst_turn = fmax(worst_turn, fmin(df, 360.0 - df) * sin(t * DEG));
    }
    CHECK(worst_dir < 1e-12);
    CHECK(worst_turn < 1e-9);
}

/* ---- tables -------------------------------------------------------------- */

static void test_create_and_values(void)
{
    const double sigma[3] = {0, 45, 90}, theta[4] = {0, 10, 90, 180}, phi[3] = {0, 90, 180};
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_create(3, sigma, 4, theta, 3, phi, &b));
    CHECK(sunlit_brdf_axis_size(b, SUNLIT_BRDF_AXIS_THETA) == 4);
    double rgb[3] = {0.25, 0.5, 2.0}, back[3];
    CHECK_OK(sunlit_brdf_set_value(b, 1, 2, 1, rgb));
    CHECK_OK(sunlit_brdf_get_value(b, 1, 2, 1, back));
    CHECK(back[0] == 0.25 && back[1] == 0.5 && back[2] == 2.0);
    /* Stale sampling tables are reported, not used. */
    double wi[3] = {0, 0, 1}, wo[3], pdf;
    CHECK_STATUS(sunlit_brdf_sample(b, wi, 0.5, 0.5, wo, &pdf, back),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_OK(sunlit_brdf_prepare(b));
    CHECK_OK(sunlit_brdf_sample(b, wi, 0.5, 0.5, wo, &pdf, back));
    /* Bad values and indices. */
    double bad[3] = {NAN, 0, 0}, negative[3] = {-1, 0, 0};
    CHECK_STATUS(sunlit_brdf_set_value(b, 0, 0, 0, bad), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_brdf_set_value(b, 0, 0, 0, negative), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_brdf_set_value(b, 3, 0, 0, rgb), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_brdf_destroy(b);
    sunlit_brdf_destroy(NULL);

    /* Axes that do not increase, or leave their range, are refused. */
    const double down[3] = {0, 50, 40}, wide[3] = {0, 45, 95};
    b = NULL;
    CHECK_STATUS(sunlit_brdf_create(3, down, 4, theta, 3, phi, &b),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "increase") != NULL);
    CHECK_STATUS(sunlit_brdf_create(3, wide, 4, theta, 3, phi, &b),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_brdf_create(3, sigma, 1, theta, 3, phi, &b),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(b == NULL);
}

/* Continuity across theta = 0, where phi is undefined: a table whose first
 * theta row varies with phi evaluates, near the pole, to the row's average
 * from every side. */
static void test_pole_continuity(void)
{
    const double sigma[2] = {0, 90}, theta[3] = {0, 5, 180}, phi[5] = {0, 45, 90, 135, 180};
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_create(2, sigma, 3, theta, 5, phi, &b));
    for (int is = 0; is < 2; ++is)
        for (int it = 0; it < 3; ++it)
            for (int ip = 0; ip < 5; ++ip) {
                double v = 1.0 + ip; /* 1 .. 5 around the pole */
                double rgb[3] = {v, v, v};
                CHECK_OK(sunlit_brdf_set_value(b, is, it, ip, rgb));
            }
    double near[8];
    for (int k = 0; k < 8; ++k) {
        double rgb[3];
        sunlit_brdf_evaluate_angles(b, 30.0, 1e-9, 45.0 * k, rgb);
        near[k] = rgb[0];
    }
    for (int k = 1; k < 8; ++k)
        CHECK_NEAR(near[k], near[0], 1e-8);
    CHECK_NEAR(near[0], 3.0, 1e-8); /* trapezoid mean of 1..5 */
    /* Continuity in sigma up to grazing incidence. */
    double a[3], c[3];
    sunlit_brdf_evaluate_angles(b, 89.9999, 20.0, 10.0, a);
    sunlit_brdf_evaluate_angles(b, 89.99999, 20.0, 10.0, c);
    CHECK_NEAR(a[0], c[0], 1e-5);
    sunlit_brdf_destroy(b);
}

static void test_lambert(void)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    p.model = SUNLIT_BRDF_LAMBERT;
    p.albedo_rgb[0] = p.albedo_rgb[1] = p.albedo_rgb[2] = 1.0;
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_bake(&p, 9, 16, 9, &b));
    /* pi f_r = 1 everywhere above the surface, 0 below. */
    test_rng rng = {7};
    double worst = 0.0;
    for (int i = 0; i < 5000; ++i) {
        double wi[3], wo[3], rgb[3];
        random_direction_above(&rng, wi);
        random_direction_above(&rng, wo);
        sunlit_brdf_evaluate(b, wi, wo, rgb);
        for (int c = 0; c < 3; ++c)
            worst = fmax(worst, fabs(rgb[c] - 1.0));
        wo[2] = -wo[2];
        sunlit_brdf_evaluate(b, wi, wo, rgb);
        CHECK(rgb[0] == 0.0 && rgb[1] == 0.0 && rgb[2] == 0.0);
    }
    CHECK(worst < 1e-12);
    /* White furnace: albedo exactly 1 (to the quadrature's accuracy). */
    for (int s = 0; s <= 90; s += 10) {
        double albedo[3];
        CHECK_OK(sunlit_brdf_albedo(b, s == 90 ? 89.9 : s, albedo));
        CHECK_NEAR(albedo[1], 1.0, 2e-4);
    }
    /* ... and by Monte Carlo through the sampler: the estimator
     * value cos / (pi pdf) averages to 1. */
    for (int s = 0; s < 3; ++s) {
        double sig = (double[]){0.0, 40.0, 85.0}[s] * DEG;
        double wi[3] = {sin(sig), 0.0, cos(sig)};
        double sum = 0.0, sum2 = 0.0;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            double wo[3], pdf, rgb[3];
            CHECK_OK(sunlit_brdf_sample(b, wi, test_rng_next(&rng), test_rng_next(&rng), wo,
                                        &pdf, rgb));
            double x = pdf > 0.0 ? lum(rgb) * fmax(0.0, wo[2]) / (PI * pdf) : 0.0;
            sum += x;
            sum2 += x * x;
        }
        double mean = sum / n, sd = sqrt(fmax(0.0, sum2 / n - mean * mean) / n);
        printf("lambert furnace sigma %.0f: %.5f +- %.5f\n", sig / DEG, mean, sd);
        CHECK(fabs(mean - 1.0) < 4.0 * sd + 1e-3);
    }
    double error = -1.0;
    CHECK_OK(sunlit_brdf_reciprocity_error(b, &error));
    CHECK(error < 1e-12);
    sunlit_brdf_destroy(b);
}

/* Relative RMS of table vs model (luminance) over random pairs, as
 * bench_brdf measures it: over all pairs, and over pairs with both
 * directions at cos > 0.3. */
static void table_error(const sunlit_brdf *b, const sunlit_brdf_model_params *p, int n,
                        double *all, double *away)
{
    test_rng rng = {12345};
    double num = 0.0, den = 0.0, num30 = 0.0, den30 = 0.0;
    for (int i = 0; i < n; ++i) {
        double wi[3], wo[3], t[3], m[3];
        random_direction_above(&rng, wi);
        random_direction_above(&rng, wo);
        sunlit_brdf_evaluate(b, wi, wo, t);
        CHECK_OK(sunlit_brdf_model_evaluate(p, wi, wo, m));
        double d = lum(t) - lum(m);
        num += d * d;
        den += lum(m) * lum(m);
        if (wi[2] > 0.3 && wo[2] > 0.3) {
            num30 += d * d;
            den30 += lum(m) * lum(m);
        }
    }
    *all = sqrt(num / den);
    *away = sqrt(num30 / den30);
}

static void test_ggx(void)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    p.model = SUNLIT_BRDF_GGX_CONDUCTOR;
    p.roughness = 0.2; /* gold, as in the resolution study */
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_bake(&p, 32, 32, 32, &b));
    double all, away;
    table_error(b, &p, 50000, &all, &away);
    printf("ggx conductor alpha 0.2 at 32^3: relative RMS %.4f (all), %.4f (cos > 0.3)\n", all,
           away);
    /* The resolution study (docs/brdf.md) measured 0.063 and 0.0098 at 32^3
     * over 200 000 pairs; allow 30 % for the smaller sample. */
    CHECK(all < 1.3 * 0.063);
    CHECK(away < 1.3 * 0.0098);
    for (int s = 0; s <= 80; s += 20) {
        double at[3], am[3];
        CHECK_OK(sunlit_brdf_albedo(b, s, at));
        CHECK_OK(sunlit_brdf_model_albedo(&p, s, am));
        CHECK_REL(at[1], am[1], 0.02);
    }
    double error;
    CHECK_OK(sunlit_brdf_reciprocity_error(b, &error));
    printf("ggx reciprocity error %.4f\n", error);
    CHECK(error < 0.05);
    sunlit_brdf_destroy(b);

    /* Energy: a perfect reflector (n = k = 0, F = 1) with GGX reflects at
     * most 1 (single scattering loses the energy of multiple bounces). */
    p.ior_n[0] = p.ior_n[1] = p.ior_n[2] = 0.0;
    p.ior_k[0] = p.ior_k[1] = p.ior_k[2] = 0.0;
    const double alphas[3] = {0.05, 0.3, 1.0};
    for (int a = 0; a < 3; ++a) {
        p.roughness = alphas[a];
        /* A sharp lobe needs finer theta nodes: linear interpolation of its
         * convex tails overestimates (see the resolution study). */
        int n = alphas[a] < 0.1 ? 64 : 24;
        CHECK_OK(sunlit_brdf_bake(&p, 24, n, 24, &b));
        double high = 0.0;
        for (int s = 0; s <= 88; s += 8) {
            double m[3], t[3];
            CHECK_OK(sunlit_brdf_model_albedo(&p, s, m));
            CHECK_OK(sunlit_brdf_albedo(b, s, t));
            CHECK(m[0] <= 1.0 + 1e-3);
            CHECK(t[0] <= 1.0 + 1e-2);
            /* Little is lost by a smooth mirror (0.997 at alpha 0.05, 0.877 at
             * alpha 0.3 and normal incidence, by an independent numerical
             * integration of the same formulas). */
            if (alphas[a] <= 0.3 && s <= 60)
                CHECK(m[0] > (alphas[a] < 0.1 ? 0.99 : 0.82));
            high = fmax(high, t[0]);
        }
        printf("ggx F=1 alpha %.2f: highest table albedo %.4f\n", alphas[a], high);
        sunlit_brdf_destroy(b);
    }

    /* A dielectric's normal-incidence albedo is close to F0 = 0.04 (ior 1.5). */
    p.model = SUNLIT_BRDF_GGX_DIELECTRIC;
    p.roughness = 0.1;
    double m[3];
    CHECK_OK(sunlit_brdf_model_albedo(&p, 0.0, m));
    CHECK_NEAR(m[0], 0.04, 0.004);
    /* Bad parameters. */
    p.roughness = 0.0;
    CHECK_STATUS(sunlit_brdf_bake(&p, 8, 8, 8, &b), SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void test_car_paint(void)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    p.model = SUNLIT_BRDF_CAR_PAINT;
    p.albedo_rgb[0] = 0.6;
    p.albedo_rgb[1] = 0.05;
    p.albedo_rgb[2] = 0.05;
    for (int pearl = 0; pearl < 2; ++pearl) {
        p.pearlescent = pearl;
        for (int s = 0; s <= 85; s += 17) {
            double m[3];
            CHECK_OK(sunlit_brdf_model_albedo(&p, s, m));
            for (int c = 0; c < 3; ++c)
                CHECK(m[c] <= 1.0 && m[c] > 0.0);
        }
        /* Reciprocity of the model itself (refraction and Fresnel factors
         * are symmetric in w_i, w_o). */
        test_rng rng = {5};
        for (int i = 0; i < 200; ++i) {
            double a[3], b[3], x[3], y[3];
            random_direction_above(&rng, a);
            random_direction_above(&rng, b);
            CHECK_OK(sunlit_brdf_model_evaluate(&p, a, b, x));
            CHECK_OK(sunlit_brdf_model_evaluate(&p, b, a, y));
            CHECK_REL(x[1], y[1], 1e-9);
        }
    }
    /* Pearlescent flakes change colour with the angle between the refracted
     * incident direction and the flake normal: at mirror geometry the flake
     * normal is n, so the blend weight is theta_i' / 90 degrees with
     * sin theta_i' = sin sigma / coat_ior. Isolate the flake term by removing
     * the base colour and subtracting the paint without flakes. */
    p.albedo_rgb[0] = p.albedo_rgb[1] = p.albedo_rgb[2] = 0.0;
    for (int k = 0; k < 2; ++k) {
        double sig = (k ? 70.0 : 10.0) * DEG;
        double wi[3] = {sin(sig), 0, cos(sig)}, wo[3] = {-sin(sig), 0, cos(sig)};
        double pearl[3], metal[3], bare[3];
        p.pearlescent = 1;
        CHECK_OK(sunlit_brdf_model_evaluate(&p, wi, wo, pearl));
        p.pearlescent = 0;
        CHECK_OK(sunlit_brdf_model_evaluate(&p, wi, wo, metal));
        double weight = p.flake_weight;
        p.flake_weight = 0.0;
        CHECK_OK(sunlit_brdf_model_evaluate(&p, wi, wo, bare));
        p.flake_weight = weight;
        double flake_metal = metal[0] - bare[0], flake_pearl = pearl[0] - bare[0];
        double t = (1.0 - flake_pearl / flake_metal) /
                   (1.0 - p.flake_rgb_far[0] / p.flake_rgb[0]);
        double expected = asin(sin(sig) / p.coat_ior) / (PI / 2.0);
        CHECK(flake_metal > 0.0);
        CHECK_NEAR(t, expected, 1e-6);
    }
}

/* ---- sampling ------------------------------------------------------------ */

#define CHI2_COUNT 16
#define CHI2_ALPHA (0.01 / CHI2_COUNT)

/* The sampler's cell edges along one axis, as sunlit.h documents them:
 * the table's nodes completed to the full range, each interval split into
 * ceil(64 / intervals) equal parts. Returns the number of cells. */
static int sampler_edges(const double *nodes, int count, double *edges)
{
    int intervals = count - 1, k = (64 + intervals - 1) / intervals, e = 0;
    if (k < 1)
        k = 1;
    for (int i = 0; i < intervals; ++i)
        for (int j = 0; j < k; ++j)
            edges[e++] = nodes[i] + (nodes[i + 1] - nodes[i]) * j / k;
    edges[e] = nodes[intervals];
    return e;
}

static void push(double *list, int *count, double x)
{
    if (*count == 0 || x > list[*count - 1] + 1e-9)
        list[(*count)++] = x;
}

/* Chi-square of sunlit_brdf_sample against sunlit_brdf_pdf for incidence
 * sigma. The bins are the sampler's cells about the mirror direction, each
 * halved in cos(theta) and in phi: the pdf is constant per cell, so each
 * bin's expected count is pdf * solid angle exactly (no quadrature error),
 * and the halves test that samples are uniform in solid angle inside a
 * cell. The pdf must sum to 1 over the sphere. */
static void chi2_table(const sunlit_brdf *b, double sigma_deg, const char *name)
{
    static double theta_nodes[4200], phi_nodes[8400], te[8400], pe[16800];
    static double tb[16801], pb[33601];
    int nt = 0, np = 0, count = 0;
    double axis[4096];
    CHECK_OK(sunlit_brdf_axis_values(b, SUNLIT_BRDF_AXIS_THETA, axis, 4096, &count));
    push(theta_nodes, &nt, 0.0);
    for (int k = 0; k < count; ++k)
        push(theta_nodes, &nt, axis[k]);
    push(theta_nodes, &nt, 180.0);
    CHECK_OK(sunlit_brdf_axis_values(b, SUNLIT_BRDF_AXIS_PHI, axis, 4096, &count));
    push(phi_nodes, &np, 0.0);
    for (int k = 0; k < count; ++k)
        push(phi_nodes, &np, axis[k]);
    if (axis[count - 1] <= 180.0) {
        push(phi_nodes, &np, 180.0);
        for (int k = count - 1; k >= 0; --k)
            push(phi_nodes, &np, 360.0 - axis[k]);
    }
    push(phi_nodes, &np, 360.0);
    int tc = sampler_edges(theta_nodes, nt, te), pc = sampler_edges(phi_nodes, np, pe);
    /* Halve each cell: in cos(theta) and in phi. */
    for (int k = 0; k < tc; ++k) {
        tb[2 * k] = te[k];
        tb[2 * k + 1] = acos(0.5 * (cos(te[k] * DEG) + cos(te[k + 1] * DEG))) / DEG;
    }
    tb[2 * tc] = te[tc];
    for (int k = 0; k < pc; ++k) {
        pb[2 * k] = pe[k];
        pb[2 * k + 1] = 0.5 * (pe[k] + pe[k + 1]);
    }
    pb[2 * pc] = pe[pc];
    const int NT = 2 * tc, NP = 2 * pc;
    double *observed = calloc((size_t)NT * NP, sizeof(double));
    double *expected = calloc((size_t)NT * NP, sizeof(double));
    if (!observed || !expected) {
        free(observed);
        free(expected);
        CHECK(0);
        return;
    }
    const int n = 400000;
    double s = sigma_deg * DEG;
    /* An incidence azimuth away from 0 exercises isotropy. */
    double psi = 1.1, cp = cos(psi), sp = sin(psi);
    double wi[3] = {sin(s) * cp, sin(s) * sp, cos(s)};
    double total = 0.0;
    for (int a = 0; a < NT; ++a) {
        double ca = cos(tb[a] * DEG), cb = cos(tb[a + 1] * DEG);
        double theta = acos(0.5 * (ca + cb)) / DEG;
        for (int c = 0; c < NP; ++c) {
            double phi = 0.5 * (pb[c] + pb[c + 1]);
            double ai[3], wo[3], pdf;
            sunlit_brdf_angles_to_directions(sigma_deg, theta, phi, ai, wo);
            double wo_r[3] = {cp * wo[0] - sp * wo[1], sp * wo[0] + cp * wo[1], wo[2]};
            CHECK_OK(sunlit_brdf_pdf(b, wi, wo_r, &pdf));
            double mass = pdf * (ca - cb) * (pb[c + 1] - pb[c]) * DEG;
            expected[(size_t)a * NP + c] = mass * n;
            total += mass;
        }
    }
    CHECK_NEAR(total, 1.0, 1e-6);
    test_rng rng = {0x5eed0000ULL + (uint64_t)(sigma_deg * 1000)};
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        double wo[3], pdf, rgb[3];
        CHECK_OK(sunlit_brdf_sample(b, wi, test_rng_next(&rng), test_rng_next(&rng), wo, &pdf,
                                    rgb));
        double st, t, f;
        sunlit_brdf_directions_to_angles(wi, wo, &st, &t, &f);
        int lo = 0, hi = NT;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (tb[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
        int a = lo;
        lo = 0;
        hi = NP;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (pb[mid] <= f)
                lo = mid;
            else
                hi = mid;
        }
        observed[(size_t)a * NP + lo] += 1.0;
        if (i % 97 == 0) {
            double pdf_check;
            CHECK_OK(sunlit_brdf_pdf(b, wi, wo, &pdf_check));
            CHECK_REL(pdf_check, pdf, 1e-6);
        }
        if (pdf > 0.0)
            sum += lum(rgb) * fmax(0.0, wo[2]) / (PI * pdf);
    }
    int dof;
    double p = test_chi2_pvalue(observed, expected, NT * NP, &dof);
    double albedo[3];
    CHECK_OK(sunlit_brdf_albedo(b, sigma_deg, albedo));
    printf("chi2 %-22s sigma %5.1f: p = %.4f (dof %d); pdf mass %.9f; MC albedo %.4f vs "
           "quadrature %.4f\n",
           name, sigma_deg, p, dof, total, sum / n, lum(albedo));
    CHECK(p > CHI2_ALPHA);
    CHECK_REL(sum / n, lum(albedo), 0.03);
    free(observed);
    free(expected);
}

static void test_sampling_chi2(void)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    const double sigmas[4] = {0.0, 35.0, 70.0, 89.5};
    struct {
        const char *name;
        sunlit_brdf_model model;
        double roughness;
        int n;
    } cases[4] = {{"lambert 16^3", SUNLIT_BRDF_LAMBERT, 0.2, 16},
                  {"ggx alpha 0.3 24^3", SUNLIT_BRDF_GGX_CONDUCTOR, 0.3, 24},
                  {"ggx alpha 0.02 32^3", SUNLIT_BRDF_GGX_CONDUCTOR, 0.02, 32},
                  {"car paint 24^3", SUNLIT_BRDF_CAR_PAINT, 0.2, 24}};
    for (int k = 0; k < 4; ++k) {
        p.model = cases[k].model;
        p.roughness = cases[k].roughness;
        sunlit_brdf *b = NULL;
        CHECK_OK(sunlit_brdf_bake(&p, cases[k].n, cases[k].n, cases[k].n, &b));
        if (!b)
            continue;
        for (int s = 0; s < 4; ++s)
            chi2_table(b, sigmas[s], cases[k].name);
        sunlit_brdf_destroy(b);
    }
}

/* ---- default bake resolution --------------------------------------------- */

/* Every built-in bake at its default grid (0, 0, 0) keeps the albedo within
 * 1% of the analytic model at sigma = 0..80 degrees (luminance), with the
 * default parameters; the car paint also pearlescent. */
static void test_bake_defaults(void)
{
    const struct {
        sunlit_brdf_model model;
        int pearlescent;
        const char *name;
    } cases[] = {{SUNLIT_BRDF_LAMBERT, 0, "lambert"},
                 {SUNLIT_BRDF_GGX_CONDUCTOR, 0, "ggx-conductor"},
                 {SUNLIT_BRDF_GGX_DIELECTRIC, 0, "ggx-dielectric"},
                 {SUNLIT_BRDF_CAR_PAINT, 0, "car-paint"},
                 {SUNLIT_BRDF_CAR_PAINT, 1, "car-paint pearlescent"}};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k) {
        sunlit_brdf_model_params p;
        sunlit_brdf_model_params_init(&p);
        p.model = cases[k].model;
        p.pearlescent = cases[k].pearlescent;
        int n[3];
        CHECK_OK(sunlit_brdf_bake_default_nodes(p.model, &n[0], &n[1], &n[2]));
        sunlit_brdf *b = NULL;
        CHECK_OK(sunlit_brdf_bake(&p, 0, 0, 0, &b));
        if (!b)
            continue;
        for (int a = 0; a < 3; ++a)
            CHECK(sunlit_brdf_axis_size(b, (sunlit_brdf_axis)a) == n[a]);
        double worst = 0.0;
        for (int s = 0; s <= 8; ++s) {
            double table[3], model[3];
            CHECK_OK(sunlit_brdf_albedo(b, 10.0 * s, table));
            CHECK_OK(sunlit_brdf_model_albedo(&p, 10.0 * s, model));
            worst = fmax(worst, fabs(lum(table) / lum(model) - 1.0));
        }
        printf("default bake %-22s %d x %d x %d: worst albedo error %.4f\n", cases[k].name,
               n[0], n[1], n[2], worst);
        CHECK(worst < 0.01);
        sunlit_brdf_destroy(b);
    }
    int n[3];
    CHECK_STATUS(sunlit_brdf_bake_default_nodes((sunlit_brdf_model)7, &n[0], &n[1], &n[2]),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_brdf_bake_default_nodes(SUNLIT_BRDF_LAMBERT, NULL, &n[1], &n[2]),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    /* Zero for only some axes is still refused. */
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    sunlit_brdf *b = NULL;
    CHECK_STATUS(sunlit_brdf_bake(&p, 0, 8, 8, &b), SUNLIT_ERROR_INVALID_ARGUMENT);
}

int main(void)
{
    test_coordinates();
    test_create_and_values();
    test_pole_continuity();
    test_lambert();
    test_ggx();
    test_car_paint();
    test_sampling_chi2();
    test_bake_defaults();
    return check_report("test_brdf");
}
