/*
 * models.c — analytic BRDFs and their baking into tables.
 *
 * All values are pi * f_r (the paper's convention). Directions are unit, in
 * the local frame (n = +z), pointing away from the surface.
 *
 * GGX (Trowbridge-Reitz) microfacets, Walter, Marschner, Li, Torrance 2007,
 * "Microfacet models for refraction through rough surfaces":
 *   D(h) = alpha^2 / (pi ((n.h)^2 (alpha^2 - 1) + 1)^2)            (eq. 33)
 *   f_r  = F(w_i.h) D(h) G2(w_i, w_o) / (4 |n.w_i| |n.w_o|)        (eq. 20)
 * with the height-correlated Smith masking-shadowing of Heitz 2014,
 * "Understanding the masking-shadowing function in microfacet-based BRDFs":
 *   G2 = 1 / (1 + Lambda(w_i) + Lambda(w_o)),                       (eq. 99)
 *   Lambda(w) = (-1 + sqrt(1 + alpha^2 tan^2 theta)) / 2            (eq. 86)
 * Fresnel: the exact reflectance of a smooth interface from air into a
 * medium of complex index eta = n + i k, unpolarised light (Born & Wolf,
 * "Principles of Optics", 1.5.2 and 14.2): with c = cos(theta_i),
 * t = sqrt(eta^2 - 1 + c^2),
 *   r_s = (c - t) / (c + t),  r_p = (eta^2 c - t) / (eta^2 c + t),
 *   F = (|r_s|^2 + |r_p|^2) / 2.
 * A dielectric is k = 0. eta = 0 gives F = 1 (a perfect reflector), used
 * for the white-furnace tests.
 *
 * Car paint: a simplified layered model in the spirit of Ershov, Kolchin,
 * Myszkowski 2001, "Rendering pearlescent appearance based on paint-
 * composition modelling" / Ershov et al. 2004 "Reverse engineering
 * approach to appearance-based design of metallic and pearlescent paints",
 * and of X-Rite's AxF car-paint model (CPA2): a clear coat over a base.
 *   coat:  GGX dielectric reflection of index coat_ior, white;
 *   base:  seen through the smooth mean surface of the coat: directions are
 *          refracted (sin theta' = sin theta / eta), transmitted with
 *          (1 - F(theta_i)) (1 - F(theta_o)), and radiance leaving the
 *          denser layer is divided by eta^2 (the n^2 law of radiance), so
 *          f_under = T_i T_o f_base(w_i', w_o') / eta^2;
 *   f_base = (1 - w) rho / pi / (1 - rho F_int)   (Lambertian colour, with
 *            the geometric series of internal reflections at the coat of
 *            hemispherical average F_int = 1 - (1 - F_ext) / eta^2)
 *          + w C D_f(h') G2_f / (4 cos theta_i' cos theta_o')  (flakes: mirror
 *            platelets whose normals follow a GGX law of flake_roughness
 *            about n, i.e. a narrow lobe about the refracted mirror
 *            direction), w = flake_weight;
 *   C = flake_rgb (metallic) or, for pearlescent flakes, an interference
 *       colour blended from flake_rgb to flake_rgb_far with the angle
 *       between w_i' and the flake normal h' (0 .. 90 degrees).
 * Simplified against Ershov et al.: no pigment scattering (Kubelka-Munk)
 * layer, no spectral interference model, flakes see no multiple scattering,
 * the coat's roughness does not blur the transmitted lobe.
 */
#include "brdf.h"

#include <complex.h>
#include <math.h>
#include <string.h>

void sunlit_brdf_model_params_init(sunlit_brdf_model_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->model = SUNLIT_BRDF_LAMBERT;
    for (int c = 0; c < 3; ++c)
        params->albedo_rgb[c] = 0.8;
    params->roughness = 0.2;
    /* Gold at about 650, 550, 450 nm (Johnson & Christy 1972, "Optical
     * constants of the noble metals", as tabulated by refractiveindex.info). */
    const double gold_n[3] = {0.18, 0.42, 1.37}, gold_k[3] = {3.42, 2.35, 1.77};
    for (int c = 0; c < 3; ++c) {
        params->ior_n[c] = gold_n[c];
        params->ior_k[c] = gold_k[c];
    }
    params->ior = 1.5;
    params->coat_ior = 1.5;
    params->coat_roughness = 0.03;
    const double flake[3] = {0.9, 0.9, 0.9}, far[3] = {0.2, 0.5, 0.9};
    for (int c = 0; c < 3; ++c) {
        params->flake_rgb[c] = flake[c];
        params->flake_rgb_far[c] = far[c];
    }
    params->flake_roughness = 0.25;
    params->flake_weight = 0.4;
    params->pearlescent = 0;
}

typedef struct model {
    sunlit_brdf_model_params p;
    double coat_internal_reflectance; /* F_int of the car paint's coat */
} model;

static double fresnel_complex(double cos_i, double n, double k)
{
    double complex eta = n + k * I;
    double complex eta2 = eta * eta;
    double c = sunlit__clamp(cos_i, 0.0, 1.0);
    double complex t = csqrt(eta2 - 1.0 + c * c);
    double complex ds = c + t, dp = eta2 * c + t;
    if (cabs(ds) < 1e-300 || cabs(dp) < 1e-300)
        return 1.0; /* grazing incidence on an index-matched medium */
    double complex rs = (c - t) / ds, rp = (eta2 * c - t) / dp;
    double f = 0.5 * (creal(rs * conj(rs)) + creal(rp * conj(rp)));
    return sunlit__clamp(f, 0.0, 1.0);
}

static double ggx_d(double cos_h, double alpha)
{
    double a2 = alpha * alpha;
    double x = cos_h * cos_h * (a2 - 1.0) + 1.0;
    return a2 / (SUNLIT__PI * x * x);
}

static double smith_lambda(double cos_t, double alpha)
{
    double c2 = cos_t * cos_t;
    if (c2 <= 0.0)
        return INFINITY;
    double tan2 = (1.0 - c2) / c2;
    return 0.5 * (-1.0 + sqrt(1.0 + alpha * alpha * tan2));
}

/* D G2 / (4 cos_i cos_o) for the half vector of w_i, w_o. */
static double ggx_lobe(const double wi[3], const double wo[3], double alpha, double *cos_d)
{
    double h[3] = {wi[0] + wo[0], wi[1] + wo[1], wi[2] + wo[2]};
    double len = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    if (!(len > 0.0))
        return 0.0;
    double cos_h = h[2] / len;
    *cos_d = sunlit__clamp((wi[0] * h[0] + wi[1] * h[1] + wi[2] * h[2]) / len, 0.0, 1.0);
    double g2 = 1.0 / (1.0 + smith_lambda(wi[2], alpha) + smith_lambda(wo[2], alpha));
    return ggx_d(cos_h, alpha) * g2 / (4.0 * wi[2] * wo[2]);
}

/* Direction inside a layer of index eta under a smooth interface. */
static void refract_in(const double w[3], double eta, double out[3])
{
    out[0] = w[0] / eta;
    out[1] = w[1] / eta;
    out[2] = sqrt(fmax(0.0, 1.0 - out[0] * out[0] - out[1] * out[1]));
}

static sunlit_status prepare_model(const sunlit_brdf_model_params *params, const char *fn,
                                   model *m)
{
    sunlit_brdf_model_params local;
    sunlit_brdf_model_params_init(&local);
    sunlit_status status = SUNLIT__STRUCT_IN(sunlit_brdf_model_params, &local, params, fn);
    if (status != SUNLIT_OK)
        return status;
    const sunlit_brdf_model_params *p = &local;
    for (int c = 0; c < 3; ++c) {
        if (!(p->albedo_rgb[c] >= 0.0 && p->albedo_rgb[c] <= 10.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: albedo_rgb[%d] = %g, expected [0, 10]", fn, c,
                                p->albedo_rgb[c]);
        if (!(p->ior_n[c] >= 0.0 && p->ior_n[c] <= 100.0 && p->ior_k[c] >= 0.0 &&
              p->ior_k[c] <= 100.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: ior n, k [%d] = %g, %g, expected [0, 100]", fn, c,
                                p->ior_n[c], p->ior_k[c]);
        if (!(p->flake_rgb[c] >= 0.0 && p->flake_rgb[c] <= 1.0 && p->flake_rgb_far[c] >= 0.0 &&
              p->flake_rgb_far[c] <= 1.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: flake colours must be within [0, 1]", fn);
    }
    if (!(p->roughness >= 1e-3 && p->roughness <= 2.0) ||
        !(p->coat_roughness >= 1e-3 && p->coat_roughness <= 2.0) ||
        !(p->flake_roughness >= 1e-3 && p->flake_roughness <= 2.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: GGX alpha must be within [0.001, 2] (roughness %g, coat %g, "
                            "flakes %g)",
                            fn, p->roughness, p->coat_roughness, p->flake_roughness);
    if (!(p->ior > 1.0 && p->ior <= 4.0) || !(p->coat_ior > 1.0 && p->coat_ior <= 4.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: dielectric indices must be within (1, 4] (ior %g, coat %g)", fn,
                            p->ior, p->coat_ior);
    if (!(p->flake_weight >= 0.0 && p->flake_weight <= 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: flake_weight = %g, expected [0, 1]", fn, p->flake_weight);
    if ((int)p->model < 0 || (int)p->model > 3)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: unknown model %d", fn,
                            (int)p->model);
    m->p = *p;
    /* Cosine-weighted hemispherical average of the external reflectance,
     * F_ext = Int_0^1 F(mu) 2 mu dmu = Int_0^1 F(sqrt(x)) dx (midpoint, 64
     * points), and the internal one by reciprocity and energy balance:
     * 1 - F_int = (1 - F_ext) / eta^2. */
    m->coat_internal_reflectance = 0.0;
    if (p->model != SUNLIT_BRDF_CAR_PAINT)
        return SUNLIT_OK;
    double f_ext = 0.0;
    for (int j = 0; j < 64; ++j)
        f_ext += fresnel_complex(sqrt((j + 0.5) / 64.0), p->coat_ior, 0.0);
    f_ext /= 64.0;
    m->coat_internal_reflectance = 1.0 - (1.0 - f_ext) / (p->coat_ior * p->coat_ior);
    return SUNLIT_OK;
}

static void model_eval(const model *m, const double wi[3], const double wo[3], double rgb[3])
{
    rgb[0] = rgb[1] = rgb[2] = 0.0;
    if (!(wi[2] > 0.0) || !(wo[2] > 0.0))
        return;
    const sunlit_brdf_model_params *p = &m->p;
    double cos_d = 1.0, lobe;
    switch (p->model) {
    case SUNLIT_BRDF_LAMBERT:
        for (int c = 0; c < 3; ++c)
            rgb[c] = p->albedo_rgb[c];
        return;
    case SUNLIT_BRDF_GGX_CONDUCTOR:
        lobe = SUNLIT__PI * ggx_lobe(wi, wo, p->roughness, &cos_d);
        for (int c = 0; c < 3; ++c)
            rgb[c] = lobe * fresnel_complex(cos_d, p->ior_n[c], p->ior_k[c]);
        return;
    case SUNLIT_BRDF_GGX_DIELECTRIC:
        lobe = SUNLIT__PI * ggx_lobe(wi, wo, p->roughness, &cos_d);
        lobe *= fresnel_complex(cos_d, p->ior, 0.0);
        for (int c = 0; c < 3; ++c)
            rgb[c] = lobe;
        return;
    case SUNLIT_BRDF_CAR_PAINT: {
        double eta = p->coat_ior;
        double coat = SUNLIT__PI * ggx_lobe(wi, wo, p->coat_roughness, &cos_d);
        coat *= fresnel_complex(cos_d, eta, 0.0);
        double ti = 1.0 - fresnel_complex(wi[2], eta, 0.0);
        double to = 1.0 - fresnel_complex(wo[2], eta, 0.0);
        double wi_in[3], wo_in[3];
        refract_in(wi, eta, wi_in);
        refract_in(wo, eta, wo_in);
        double cos_fd = 1.0;
        double flakes = SUNLIT__PI * ggx_lobe(wi_in, wo_in, p->flake_roughness, &cos_fd);
        double t = p->pearlescent ? acos(cos_fd) / (SUNLIT__PI / 2.0) : 0.0;
        double through = ti * to / (eta * eta);
        for (int c = 0; c < 3; ++c) {
            double rho = p->albedo_rgb[c];
            double diffuse = (1.0 - p->flake_weight) * rho /
                             (1.0 - fmin(0.999, rho * m->coat_internal_reflectance));
            double colour = p->flake_rgb[c] + t * (p->flake_rgb_far[c] - p->flake_rgb[c]);
            rgb[c] = coat + through * (diffuse + p->flake_weight * colour * flakes);
        }
        return;
    }
    }
}

sunlit_status sunlit_brdf_model_evaluate(const sunlit_brdf_model_params *params,
                                         const double wi[3], const double wo[3], double rgb[3])
{
    model m;
    sunlit_status status = prepare_model(params, "sunlit_brdf_model_evaluate", &m);
    if (status != SUNLIT_OK)
        return status;
    if (!wi || !wo || !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_model_evaluate: NULL direction or output");
    model_eval(&m, wi, wo, rgb);
    return SUNLIT_OK;
}

static void model_at_angles_exact(const void *context, double sigma, double theta, double phi,
                                  double rgb[3])
{
    double wi[3], wo[3];
    sunlit__brdf_from_angles(sigma, 0.0, theta, phi, wi, wo);
    model_eval((const model *)context, wi, wo, rgb);
}

sunlit_status sunlit_brdf_model_albedo(const sunlit_brdf_model_params *params, double sigma_deg,
                                       double rgb[3])
{
    model m;
    sunlit_status status = prepare_model(params, "sunlit_brdf_model_albedo", &m);
    if (status != SUNLIT_OK)
        return status;
    if (!rgb || !isfinite(sigma_deg) || sigma_deg < 0.0 || sigma_deg > 90.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_model_albedo: sigma %g degrees, expected [0, 90]",
                            sigma_deg);
    sunlit__albedo_quadrature(model_at_angles_exact, &m, sigma_deg * SUNLIT__DEG, 1024, 256,
                              rgb);
    return SUNLIT_OK;
}

/* Per-model default nodes (sigma, theta, phi): the smallest grids of the
 * resolution study (docs/brdf.md, bench/bench_brdf.c) whose baked albedo
 * stays within 1% of the model's at sigma = 0..80 degrees with the default
 * parameters (car paint: both the metallic default and the pearlescent
 * variant). The sampling tables dominate the memory (docs/brdf.md). */
sunlit_status sunlit_brdf_bake_default_nodes(sunlit_brdf_model model, int *n_sigma,
                                             int *n_theta, int *n_phi)
{
    static const int nodes[4][3] = {
        {16, 16, 16},  /* Lambert: exact at any size (3e-5, the quadrature's own) */
        {48, 48, 24},  /* GGX conductor, gold alpha 0.2: 0.79% */
        {56, 64, 32},  /* GGX dielectric, alpha 0.2: 0.81% */
        {48, 160, 32}, /* car paint, coat alpha 0.03: 0.60% metallic, 0.96% pearlescent */
    };
    if (!n_sigma || !n_theta || !n_phi || (int)model < 0 || (int)model > 3)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_bake_default_nodes: unknown model %d or NULL output",
                            (int)model);
    *n_sigma = nodes[model][0];
    *n_theta = nodes[model][1];
    *n_phi = nodes[model][2];
    return SUNLIT_OK;
}

sunlit_status sunlit_brdf_bake(const sunlit_brdf_model_params *params, int n_sigma, int n_theta,
                               int n_phi, sunlit_brdf **out)
{
    model m;
    sunlit_status status = prepare_model(params, "sunlit_brdf_bake", &m);
    if (status != SUNLIT_OK)
        return status;
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_brdf_bake: NULL output");
    if (n_sigma == 0 && n_theta == 0 && n_phi == 0)
        sunlit_brdf_bake_default_nodes(params->model, &n_sigma, &n_theta, &n_phi);
    if (n_sigma < 2 || n_theta < 2 || n_phi < 2 || n_sigma > 1024 || n_theta > 1024 ||
        n_phi > 1024)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_brdf_bake: %d x %d x %d nodes, expected 2 to 1024 per axis",
                            n_sigma, n_theta, n_phi);
    double sigma[1024], theta[1024], phi[1024];
    status = sunlit_brdf_default_axes(n_sigma, n_theta, n_phi, sigma, theta, phi);
    if (status != SUNLIT_OK)
        return status;
    sunlit_brdf *b = NULL;
    status = sunlit_brdf_create(n_sigma, sigma, n_theta, theta, n_phi, phi, &b);
    if (status != SUNLIT_OK)
        return status;
    double lift = sunlit__brdf_node_lift(b);
    for (int is = 0; is < b->n[0]; ++is)
        for (int it = 0; it < b->n[1]; ++it)
            for (int ip = 0; ip < b->n[2]; ++ip) {
                double wi[3], wo[3];
                sunlit__brdf_node_directions(b->axis[0][is], b->axis[1][it], b->axis[2][ip], lift,
                                             wi, wo);
                model_eval(&m, wi, wo, b->value + sunlit__brdf_index(b, is, it, ip));
            }
    status = sunlit_brdf_prepare(b);
    if (status != SUNLIT_OK) {
        sunlit_brdf_destroy(b);
        return status;
    }
    *out = b;
    return SUNLIT_OK;
}
