/*
 * test_node_frames.c — lobes in frames of their own (material.h, "node
 * frames"): anisotropic GGX along a per-hit tangent, and a node's own
 * normal (a BSDF's Normal input, Principled's Coat Normal). White box: the
 * per-hit copy is made from registers as the tracer makes it
 * (sunlit__material_at, sunlit__material_set_frames), in a shading frame
 * equal to the world's, so every expectation is a closed form:
 *   - anisotropic GGX: the sampler draws what pdf says (a chi-square test
 *     over a grid of directions), its weight is evaluate / pdf, the lobe is
 *     reciprocal, a white lobe reflects at most all the light, aspect 1 is
 *     the isotropic lobe, and the highlight is narrow along the tangent
 *     and wide across it, turned by the rotation;
 *   - a node normal: a Lambert lit by its own normal's cosine and dark
 *     below its own horizon; a smooth coat mirroring about its own normal;
 *     samples seen from below (the mirrored frame) agreeing with evaluate.
 */
#include "check.h"
#include "material/material.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PI 3.14159265358979323846

/* A 64-bit LCG's top bits: the test's own reproducible numbers. */
static double uniform(uint64_t *state)
{
    *state = *state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*state >> 11) * 0x1p-53;
}

static sunlit_material *create(sunlit_material_params *p)
{
    sunlit_material *m = NULL;
    CHECK_STATUS(sunlit_material_create(p, &m), SUNLIT_OK);
    return m;
}

/* A white Schlick conductor (F0 = 1: no Fresnel loss), GGX alpha, aspect,
 * rotation, its tangent read from register 0. */
static sunlit_material *white_metal(double alpha, double aspect, double rotation)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.fresnel_schlick = 1;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    p.roughness = alpha;
    p.anisotropy_aspect = aspect;
    p.anisotropic_rotation = rotation;
    p.tangent_input = 0;
    return create(&p);
}

/* The per-hit copy of m with registers 0 (tangent) and 1 (normal), in a
 * shading frame equal to the world's, seen from the front (mirrored 0) or
 * from below (1: the viewer under the surface, as the tracer's
 * wo_local.z < 0). */
typedef struct per_hit {
    sunlit__bsdf_storage storage;
    const sunlit__material *bsdf;
} per_hit;

static void bind(const sunlit_material *m, const float tangent[3], const float normal[3],
                 int mirrored, per_hit *out)
{
    float registers[2][4] = {{0}};
    memcpy(registers[0], tangent, 3 * sizeof(float));
    if (normal)
        memcpy(registers[1], normal, 3 * sizeof(float));
    out->bsdf = sunlit__material_at(sunlit__material_node(m), (const float(*)[4])registers,
                                    &out->storage);
    const float t[3] = {1, 0, 0}, b[3] = {0, 1, 0}, n[3] = {0, 0, 1};
    const float ng_viewer[3] = {0, 0, mirrored ? -1.0f : 1.0f};
    const float incoming[3] = {0, 0, mirrored ? -1.0f : 1.0f};
    sunlit__material_set_frames(&out->storage, t, b, n, mirrored ? -1.0f : 1.0f, mirrored,
                                ng_viewer, incoming);
}

static void spherical(double cos_theta, double phi, float w[3])
{
    double s = sqrt(fmax(0.0, 1.0 - cos_theta * cos_theta));
    w[0] = (float)(s * cos(phi));
    w[1] = (float)(s * sin(phi));
    w[2] = (float)cos_theta;
}

/* Chi-square of the sampler against pdf (pbrt-v4's and Mitsuba's test):
 * N samples binned over (cos theta, phi) on the sphere; each bin's
 * expected count is N x its pdf integrated by a 16 x 16 midpoint rule. Bins
 * expected below 5 are pooled. Returns the statistic over its degrees of
 * freedom in *dof; the test takes a 1e-4 significance through the
 * Wilson-Hilferty normal approximation. */
#define CHI_THETA 16
#define CHI_PHI 32
static double chi_square(const sunlit__material *m, const float wo[3], int samples, int *dof)
{
    static double observed[CHI_THETA][CHI_PHI], expected[CHI_THETA][CHI_PHI];
    memset(observed, 0, sizeof observed);
    uint64_t state = 12345;
    for (int k = 0; k < samples; ++k) {
        sunlit__bsdf_sample s;
        sunlit__material_sample(m, wo, (float)uniform(&state), (float)uniform(&state),
                                (float)uniform(&state), &s);
        if (!s.flags)
            continue;
        double ct = fmin(fmax(s.wi[2], -1.0f), 1.0f);
        int i = (int)((ct + 1.0) * 0.5 * CHI_THETA);
        double phi = atan2(s.wi[1], s.wi[0]);
        if (phi < 0.0)
            phi += 2.0 * PI;
        int j = (int)(phi / (2.0 * PI) * CHI_PHI);
        i = i < CHI_THETA ? i : CHI_THETA - 1;
        j = j < CHI_PHI ? j : CHI_PHI - 1;
        observed[i][j] += 1.0;
    }
    const int sub = 16;
    for (int i = 0; i < CHI_THETA; ++i)
        for (int j = 0; j < CHI_PHI; ++j) {
            double sum = 0.0;
            double d_ct = 2.0 / CHI_THETA / sub, d_phi = 2.0 * PI / CHI_PHI / sub;
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    double ct = -1.0 + (i * sub + a + 0.5) * d_ct;
                    double phi = (j * sub + b + 0.5) * d_phi;
                    float wi[3];
                    spherical(ct, phi, wi);
                    sum += sunlit__material_pdf(m, wo, wi) * d_ct * d_phi;
                }
            expected[i][j] = sum * samples;
        }
    double chi = 0.0, pool_o = 0.0, pool_e = 0.0;
    *dof = -1;
    for (int i = 0; i < CHI_THETA; ++i)
        for (int j = 0; j < CHI_PHI; ++j) {
            if (expected[i][j] < 5.0) {
                pool_o += observed[i][j];
                pool_e += expected[i][j];
                continue;
            }
            double d = observed[i][j] - expected[i][j];
            chi += d * d / expected[i][j];
            ++*dof;
        }
    if (pool_e >= 5.0) {
        chi += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        ++*dof;
    }
    return chi;
}

/* The chi-square value a statistic of dof degrees stays under with
 * probability 1 - 1e-4 (Wilson & Hilferty 1931: (X/k)^(1/3) is about
 * normal with mean 1 - 2/(9k) and variance 2/(9k); z = 3.719). */
static double chi_square_bound(int dof)
{
    double k = dof, v = 2.0 / (9.0 * k);
    double c = 1.0 - v + 3.719 * sqrt(v);
    return k * c * c * c;
}

static void test_anisotropic_sampling(void)
{
    const float tangent[3] = {1, 0, 0};
    const double aspects[3] = {1.0 / 3.0, 1.0, 2.5};
    const double thetas[2] = {0.0, 60.0};
    for (int a = 0; a < 3; ++a)
        for (int t = 0; t < 2; ++t) {
            sunlit_material *m = white_metal(0.5, aspects[a], 0.1);
            per_hit h;
            bind(m, tangent, NULL, 0, &h);
            float wo[3];
            spherical(cos(thetas[t] * PI / 180.0), 0.7, wo);
            int dof = 0;
            double chi = chi_square(h.bsdf, wo, 400000, &dof);
            double bound = chi_square_bound(dof);
            if (!(chi < bound))
                fprintf(stderr, "aspect %.3g, theta %g: chi2 %.1f over %d dof, bound %.1f\n",
                        aspects[a], thetas[t], chi, dof, bound);
            CHECK(chi < bound);

            /* Weight = evaluate / pdf, and the white lobe's albedo <= 1. */
            uint64_t state = 99;
            double albedo = 0.0;
            const int n = 20000;
            for (int k = 0; k < n; ++k) {
                sunlit__bsdf_sample s;
                sunlit__material_sample(h.bsdf, wo, (float)uniform(&state),
                                        (float)uniform(&state), (float)uniform(&state), &s);
                if (!s.flags)
                    continue;
                albedo += s.weight[0] / n;
                float v[3];
                sunlit__material_eval(h.bsdf, wo, s.wi, v);
                float pdf = sunlit__material_pdf(h.bsdf, wo, s.wi);
                if (k < 200) {
                    CHECK_REL(pdf, s.pdf_w, 2e-3);
                    CHECK_REL(v[0] / pdf, s.weight[0], 2e-3);
                }
            }
            /* ... and the sampler's estimate of it is the integral of
             * evaluate (a 256 x 512 midpoint rule). */
            double integral = 0.0;
            for (int i = 0; i < 256; ++i)
                for (int j = 0; j < 512; ++j) {
                    float wi[3], v[3];
                    spherical((i + 0.5) / 256.0, (j + 0.5) * PI / 256.0, wi);
                    sunlit__material_eval(h.bsdf, wo, wi, v);
                    integral += v[0] / 256.0 * (PI / 256.0);
                }
            CHECK(albedo <= 1.0 + 1e-3);
            CHECK_NEAR(albedo, integral, 0.01);
            sunlit_material_destroy(m);
        }
}

static void test_anisotropic_shape(void)
{
    const float along_x[3] = {1, 0, 0}, along_y[3] = {0, 1, 0};
    /* Reciprocity: f(wo, wi) / cos_i = f(wi, wo) / cos_o. */
    sunlit_material *m = white_metal(0.4, 3.0, 0.0);
    per_hit h;
    bind(m, along_x, NULL, 0, &h);
    uint64_t state = 7;
    for (int k = 0; k < 50; ++k) {
        float wo[3], wi[3];
        spherical(0.1 + 0.9 * uniform(&state), 2.0 * PI * uniform(&state), wo);
        spherical(0.1 + 0.9 * uniform(&state), 2.0 * PI * uniform(&state), wi);
        float a[3], b[3];
        sunlit__material_eval(h.bsdf, wo, wi, a);
        sunlit__material_eval(h.bsdf, wi, wo, b);
        CHECK_REL(a[0] / wi[2], b[0] / wo[2], 1e-3);
    }

    /* Alpha 0.4 / 3 along the tangent (x), 0.4 x 3 across: seen from
     * above, a direction 25 degrees off the mirror towards x lies outside
     * the narrow side of the highlight, the same towards y inside its wide
     * side. */
    const float up[3] = {0, 0, 1};
    float off_x[3], off_y[3];
    spherical(cos(25.0 * PI / 180.0), 0.0, off_x);
    spherical(cos(25.0 * PI / 180.0), PI / 2, off_y);
    float fx[3], fy[3];
    sunlit__material_eval(h.bsdf, up, off_x, fx);
    sunlit__material_eval(h.bsdf, up, off_y, fy);
    CHECK(fy[0] > 5.0f * fx[0]);
    /* A quarter turn, or the tangent along y, swaps them. */
    sunlit_material *turned = white_metal(0.4, 3.0, 0.25);
    per_hit ht;
    bind(turned, along_x, NULL, 0, &ht);
    float tx[3], ty[3];
    sunlit__material_eval(ht.bsdf, up, off_x, tx);
    sunlit__material_eval(ht.bsdf, up, off_y, ty);
    CHECK_REL(tx[0], fy[0], 1e-4);
    CHECK_REL(ty[0], fx[0], 1e-4);
    per_hit hy;
    bind(m, along_y, NULL, 0, &hy);
    sunlit__material_eval(hy.bsdf, up, off_x, tx);
    CHECK_REL(tx[0], fy[0], 1e-4);
    /* A tangent with a component along the normal is projected first; a
     * zero one leaves the lobe in some frame, finite. */
    const float tilted[3] = {1, 0, 5};
    bind(m, tilted, NULL, 0, &hy);
    sunlit__material_eval(hy.bsdf, up, off_x, tx);
    CHECK_REL(tx[0], fx[0], 1e-4);
    const float zero[3] = {0, 0, 0};
    bind(m, zero, NULL, 0, &hy);
    sunlit__material_eval(hy.bsdf, up, off_x, tx);
    CHECK(isfinite(tx[0]) && tx[0] >= 0.0f);

    /* Aspect 1 is the isotropic lobe, frame or not. */
    sunlit_material *iso = white_metal(0.4, 1.0, 0.3);
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.fresnel_schlick = 1;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 1.0;
    p.roughness = 0.4;
    sunlit_material *plain = create(&p);
    per_hit hi;
    bind(iso, along_x, NULL, 0, &hi);
    for (int k = 0; k < 20; ++k) {
        float wo[3], wi[3];
        spherical(0.05 + 0.95 * uniform(&state), 2.0 * PI * uniform(&state), wo);
        spherical(0.05 + 0.95 * uniform(&state), 2.0 * PI * uniform(&state), wi);
        float a[3], b[3];
        sunlit__material_eval(hi.bsdf, wo, wi, a);
        sunlit__material_eval(sunlit__material_node(plain), wo, wi, b);
        CHECK_REL(a[0], b[0], 1e-5);
    }
    sunlit_material_destroy(plain);
    sunlit_material_destroy(iso);
    sunlit_material_destroy(turned);
    sunlit_material_destroy(m);
}

static void test_parameters_checked(void)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    sunlit_material *m = NULL;
    p.type = SUNLIT_MATERIAL_CONDUCTOR;
    p.anisotropy_aspect = 2.0; /* no tangent */
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "tangent_input") != NULL);
    p.tangent_input = 0;
    p.anisotropy_aspect = 1000.0;
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "anisotropy_aspect") != NULL);
    p.anisotropy_aspect = 2.0;
    p.anisotropic_rotation = NAN;
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "anisotropic_rotation") != NULL);
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_THIN_GLASS;
    p.node_normal_input = 1;
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "node_normal_input") != NULL);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.anisotropy_aspect = 2.0;
    p.tangent_input = 0;
    CHECK_STATUS(sunlit_material_create(&p, &m), SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void test_node_normal(void)
{
    /* A Lambert whose own normal leans 40 degrees towards +x. */
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_LAMBERT;
    p.color_rgb[0] = p.color_rgb[1] = p.color_rgb[2] = 0.5;
    p.node_normal_input = 1;
    sunlit_material *m = create(&p);
    const double lean = 40.0 * PI / 180.0;
    const float nn[3] = {(float)sin(lean), 0.0f, (float)cos(lean)};
    const float unused[3] = {0, 0, 0};
    per_hit h;
    bind(m, unused, nn, 0, &h);
    const float wo[3] = {0, 0, 1};
    float wi[3];
    spherical(cos(30.0 * PI / 180.0), 0.0, wi); /* towards the lean */
    float v[3];
    sunlit__material_eval(h.bsdf, wo, wi, v);
    double cos_n = wi[0] * nn[0] + wi[2] * nn[2];
    CHECK_REL(v[0], 0.5 / PI * cos_n, 1e-4);
    /* 60 degrees away from the lean: above the shading horizon, below the
     * node's own (cos with it = cos(100 deg) < 0): dark. */
    spherical(cos(60.0 * PI / 180.0), PI, wi);
    sunlit__material_eval(h.bsdf, wo, wi, v);
    CHECK(v[0] == 0.0f);
    CHECK(sunlit__material_pdf(h.bsdf, wo, wi) == 0.0f);
    /* Samples: above both horizons, weight the albedo, pdf the node's
     * cosine over pi. */
    uint64_t state = 3;
    for (int k = 0; k < 100; ++k) {
        sunlit__bsdf_sample s;
        sunlit__material_sample(h.bsdf, wo, (float)uniform(&state), (float)uniform(&state),
                                (float)uniform(&state), &s);
        if (!s.flags)
            continue;
        double c = s.wi[0] * nn[0] + s.wi[1] * nn[1] + s.wi[2] * nn[2];
        CHECK(c > 0.0 && s.wi[2] > 0.0f);
        CHECK_REL(s.weight[0], 0.5, 1e-5);
        CHECK_REL(s.pdf_w, c / PI, 1e-3);
    }
    /* Seen from below (the mirrored frame): samples still agree with
     * evaluate and pdf. */
    const float nb[3] = {(float)sin(lean), 0.0f, -(float)cos(lean)};
    per_hit hb;
    bind(m, unused, nb, 1, &hb);
    const float wo_below[3] = {0.2f, 0.1f, -0.974679f};
    int drawn = 0;
    for (int k = 0; k < 200; ++k) {
        sunlit__bsdf_sample s;
        sunlit__material_sample(hb.bsdf, wo_below, (float)uniform(&state),
                                (float)uniform(&state), (float)uniform(&state), &s);
        if (!s.flags)
            continue;
        ++drawn;
        CHECK(s.wi[2] < 0.0f);
        /* Lit by the cosine with its own (viewer-side) normal. */
        double c = s.wi[0] * nb[0] + s.wi[1] * nb[1] + s.wi[2] * nb[2];
        CHECK(c > 0.0);
        CHECK_REL(s.pdf_w, c / PI, 1e-3);
        float e[3];
        sunlit__material_eval(hb.bsdf, wo_below, s.wi, e);
        CHECK_REL(e[0] / s.pdf_w, s.weight[0], 1e-3);
        CHECK_REL(sunlit__material_pdf(hb.bsdf, wo_below, s.wi), s.pdf_w, 1e-3);
    }
    CHECK(drawn > 100);
    sunlit_material_destroy(m);

    /* A smooth coat over grey with its own normal: its mirror reflects
     * about that normal, not the shading one. */
    sunlit_material_params base;
    sunlit_material_params_init(&base);
    sunlit_material *grey = create(&base);
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_COAT;
    p.roughness = 0.0;
    p.base = grey;
    p.node_normal_input = 1;
    sunlit_material *coat = create(&p);
    const double tilt = 10.0 * PI / 180.0;
    const float cn[3] = {0.0f, (float)sin(tilt), (float)cos(tilt)};
    per_hit hc;
    bind(coat, unused, cn, 0, &hc);
    int mirrors = 0;
    for (int k = 0; k < 200; ++k) {
        sunlit__bsdf_sample s;
        sunlit__material_sample(hc.bsdf, wo, (float)uniform(&state), (float)uniform(&state),
                                (float)uniform(&state), &s);
        if (!(s.flags & SUNLIT__BSDF_DELTA))
            continue;
        ++mirrors;
        /* reflect (0, 0, 1) about cn: 2 (wo . n) n - wo. */
        CHECK_NEAR(s.wi[0], 0.0, 1e-5);
        CHECK_NEAR(s.wi[1], 2.0 * cn[2] * cn[1], 1e-5);
        CHECK_NEAR(s.wi[2], 2.0 * cn[2] * cn[2] - 1.0, 1e-5);
    }
    CHECK(mirrors > 0);
    sunlit_material_destroy(coat);
    sunlit_material_destroy(grey);
}

int main(void)
{
    test_parameters_checked();
    test_anisotropic_shape();
    test_anisotropic_sampling();
    test_node_normal();
    return check_report("test_node_frames");
}
