/*
 * material.c — the BSDFs of the path tracer (conventions in material.h).
 *
 * Microfacets: GGX (Trowbridge-Reitz) distribution, Walter, Marschner, Li,
 * Torrance 2007, "Microfacet models for refraction through rough surfaces"
 * (EGSR), eq. 33:  D(h) = a^2 / (pi (h_z^2 (a^2 - 1) + 1)^2);
 * Smith masking Lambda(w) = (-1 + sqrt(1 + a^2 tan^2 theta)) / 2 (Heitz
 * 2014, "Understanding the masking-shadowing function in microfacet-based
 * BRDFs", JCGT 3(2), eq. 86), G1 = 1 / (1 + Lambda), and the
 * height-correlated G2 = 1 / (1 + Lambda(wo) + Lambda(wi)) (eq. 99) — the
 * same functions as the baked models (brdf/models.c), so a baked table and
 * its analytic material agree.
 *
 * Visible-normal sampling (Heitz 2018, "Sampling the GGX distribution of
 * visible normals", JCGT 7(4), listing 1): h is drawn with density
 * D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo_z (eq. 3 there), so
 *   reflection:   pdf_w(wi) = D_wo(h) / (4 wo.h),
 *                 weight = F G2 / G1(wo);
 *   transmission: pdf_w(wi) = D_wo(h) eta^2 |wi.h| / (eta wi.h + wo.h)^2
 *                 (the Jacobian of Walter et al. eq. 17, indices relative
 *                 to wo's side), weight = (1 - F) G2 / (G1(wo) eta^2)
 *                 before the Fresnel choice.
 * The rough dielectric's BSDF is Walter et al. eq. 20 (reflection) and
 * eq. 21 (transmission) with incident = wi and outgoing = wo (so the
 * radiance factor eta_o^2 / eta_i^2 is in it).
 *
 * Fresnel: conductors by the exact formula for a complex index n + i k
 * (Born & Wolf, "Principles of Optics", 7th ed., 14.2; the form in
 * brdf/models.c) or Schlick's approximation F = F0 + (1 - F0)(1 - cos)^5
 * (Schlick 1994, "An inexpensive BRDF model for physically-based
 * rendering", eq. 15); dielectrics by the exact unpolarised formula.
 *
 * Thin glass: a parallel sheet seen as one surface, both interfaces and
 * every internal bounce summed, no refraction offset (pbrt-v3's
 * ThinDielectricBSDF; Mitsuba's thindielectric): with F the reflectance of
 * one interface, R = F + (1 - F)^2 F / (1 - F^2) = 2F / (1 + F) and
 * T = 1 - R = (1 - F) / (1 + F); the tint multiplies T.
 *
 * Coat: a dielectric interface (smooth or GGX) over any opaque base, by
 * albedo scaling (Kulla & Conty 2017, "Revisiting physically based shading
 * at Imageworks", SIGGRAPH course, the layering section): the base is
 * weighted by (1 - E_c(wo)) (1 - E_c(wi)), E_c the coat's directional
 * albedo. Since the base's own albedo is <= 1 and 1 - E_c(wi) <= 1, the
 * total albedo is <= E_c(wo) + (1 - E_c(wo)) = 1: energy-conserving, and
 * reciprocal when the base is. It neglects the refraction of the base's
 * directions and the inter-reflections under the coat (the car paint model
 * of brdf/models.c keeps them).
 *
 * Over a Lambert base the inter-reflections are put back as in Kelemen and
 * Szirmay-Kalos's coupled specular-matte model (2001, "A microfacet based
 * coupled specular-matte BRDF model with importance sampling", Eurographics
 * short papers, eq. 4): the base's term is also divided by 1 - E_avg, with
 * E_avg = 2 Int_0^1 E_c(mu) mu dmu the coat's hemispherical albedo. A
 * diffuse base of albedo rho then reflects E_c(wo) + (1 - E_c(wo)) rho in
 * all, exactly 1 for a white one (a white furnace; the light a diffuse
 * base sends up is spread as the base's cosine, which is what the 1 - E_avg
 * of its escape assumes), still reciprocal, and what Cycles 4's Principled
 * BSDF gives for its dielectric layer over the diffuse one (its albedo
 * scaling, one-sided: 1 - E(wo) only). Other bases keep the factor 1: a
 * glossy base sends its light up in its own lobe, not as a cosine, and the
 * same division could make a mirror under a coat reflect more than it
 * receives.
 */
#include "material.h"
#include "../brdf/brdf.h"

#include <complex.h>
#include <math.h>
#include <pthread.h>
#include <string.h>

#define PI_F 3.14159265358979323846f
#define INV_PI_F 0.318309886183790671538f

static inline float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void normalize3(float v[3])
{
    float l = sqrtf(dot3(v, v));
    if (l > 0.0f) {
        v[0] /= l;
        v[1] /= l;
        v[2] /= l;
    }
}

static inline void set3(float v[3], float x, float y, float z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

static inline float clampf(float x, float lo, float hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static void no_sample(sunlit__bsdf_sample *s)
{
    memset(s, 0, sizeof *s);
    s->wi[2] = 1.0f;
}

/* ---- GGX ----------------------------------------------------------------- */

/* Anisotropic GGX (Trowbridge-Reitz) in the lobe's frame, x along the
 * tangent: alpha_x along x, alpha_y along y (Heitz 2014, "Understanding the
 * Masking-Shadowing Function in Microfacet-Based BRDFs", eq. 85 for D and
 * eq. 86 for Lambda; isotropic when ax = ay). */
typedef struct ggx_alpha {
    float x, y;
} ggx_alpha;

static inline ggx_alpha isotropic(float alpha)
{
    ggx_alpha a = {alpha, alpha};
    return a;
}

static float ggx_d(const float h[3], ggx_alpha a)
{
    if (h[2] <= 0.0f)
        return 0.0f;
    float sx = h[0] / a.x, sy = h[1] / a.y;
    float x = sx * sx + sy * sy + h[2] * h[2];
    return 1.0f / (PI_F * a.x * a.y * x * x);
}

static float ggx_lambda(const float w[3], ggx_alpha a)
{
    float c2 = w[2] * w[2];
    if (c2 <= 0.0f)
        return INFINITY;
    float t2 = (a.x * a.x * w[0] * w[0] + a.y * a.y * w[1] * w[1]) / c2;
    return 0.5f * (-1.0f + sqrtf(1.0f + t2));
}

static float ggx_g1(const float w[3], ggx_alpha a)
{
    return 1.0f / (1.0f + ggx_lambda(w, a));
}

static float ggx_g2(const float wo[3], const float wi[3], ggx_alpha a)
{
    return 1.0f / (1.0f + ggx_lambda(wo, a) + ggx_lambda(wi, a));
}

/* Heitz 2018, "Sampling the GGX Distribution of Visible Normals", listing
 * 1 (anisotropic); wo.z > 0. */
static void ggx_sample_visible(const float wo[3], ggx_alpha a, float u1, float u2, float h[3])
{
    float v[3] = {a.x * wo[0], a.y * wo[1], wo[2]};
    normalize3(v);
    float lensq = v[0] * v[0] + v[1] * v[1];
    float t1[3];
    if (lensq > 0.0f) {
        float inv = 1.0f / sqrtf(lensq);
        set3(t1, -v[1] * inv, v[0] * inv, 0.0f);
    } else {
        set3(t1, 1.0f, 0.0f, 0.0f);
    }
    float t2[3] = {v[1] * t1[2] - v[2] * t1[1], v[2] * t1[0] - v[0] * t1[2],
                   v[0] * t1[1] - v[1] * t1[0]};
    float r = sqrtf(u1), phi = 2.0f * PI_F * u2;
    float p1 = r * cosf(phi), p2 = r * sinf(phi);
    float s = 0.5f * (1.0f + v[2]);
    p2 = (1.0f - s) * sqrtf(fmaxf(0.0f, 1.0f - p1 * p1)) + s * p2;
    float pz = sqrtf(fmaxf(0.0f, 1.0f - p1 * p1 - p2 * p2));
    float nh[3];
    for (int c = 0; c < 3; ++c)
        nh[c] = p1 * t1[c] + p2 * t2[c] + pz * v[c];
    set3(h, a.x * nh[0], a.y * nh[1], fmaxf(1e-7f, nh[2]));
    normalize3(h);
}

/* A direction reflected about a GGX visible normal (the mirror direction
 * when alpha is 0): wi, and c = wo . h for the Fresnel term. 0 when wi
 * falls below the surface (no sample). */
static int ggx_reflect_sample(const float wo[3], ggx_alpha a, float u1, float u2, float wi[3],
                              float *c)
{
    float h[3] = {0.0f, 0.0f, 1.0f};
    if (a.x > 0.0f)
        ggx_sample_visible(wo, a, u1, u2, h);
    *c = dot3(wo, h);
    for (int k = 0; k < 3; ++k)
        wi[k] = 2.0f * *c * h[k] - wo[k];
    return wi[2] > 0.0f;
}

/* D_wo(h): the density of visible normals (Heitz 2018, eq. 3). */
static float ggx_visible_pdf(const float wo[3], const float h[3], ggx_alpha a)
{
    float c = dot3(wo, h);
    if (c <= 0.0f || wo[2] <= 0.0f)
        return 0.0f;
    return ggx_g1(wo, a) * c * ggx_d(h, a) / wo[2];
}

/* The lobe's alphas: alpha / aspect along the tangent, alpha x aspect
 * across (material.h), whose product keeps alpha^2. */
static inline ggx_alpha lobe_alpha(const sunlit__material *m)
{
    if (m->aspect == 1.0f || !m->framed)
        return isotropic(m->alpha);
    ggx_alpha a = {m->alpha / m->aspect, m->alpha * m->aspect};
    return a;
}

/* ---- Fresnel -------------------------------------------------------------- */

float sunlit__fresnel_dielectric(float cos_i, float eta, float *cos_t)
{
    cos_i = clampf(cos_i, 0.0f, 1.0f);
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) {
        if (cos_t)
            *cos_t = 0.0f;
        return 1.0f;
    }
    float ct = sqrtf(1.0f - sin2_t);
    if (cos_t)
        *cos_t = ct;
    float rs = (cos_i - eta * ct) / (cos_i + eta * ct);
    float rp = (eta * cos_i - ct) / (eta * cos_i + ct);
    return 0.5f * (rs * rs + rp * rp);
}

static float fresnel_complex(float cos_i, float n, float k)
{
    double complex eta = (double)n + (double)k * I;
    double complex eta2 = eta * eta;
    double c = sunlit__clamp(cos_i, 0.0, 1.0);
    double complex t = csqrt(eta2 - 1.0 + c * c);
    double complex ds = c + t, dp = eta2 * c + t;
    if (cabs(ds) < 1e-300 || cabs(dp) < 1e-300)
        return 1.0f;
    double complex rs = (c - t) / ds, rp = (eta2 * c - t) / dp;
    double f = 0.5 * (creal(rs * conj(rs)) + creal(rp * conj(rp)));
    return (float)sunlit__clamp(f, 0.0, 1.0);
}

static void fresnel_conductor(const sunlit__material *m, float cos_i, float f[3])
{
    if (m->schlick == SUNLIT_FRESNEL_PRINCIPLED_3X) {
        /* Cycles 3.x Principled's specular colour (kernel/closure/
         * bsdf_util.h, interpolate_fresnel_color): the dielectric Fresnel
         * of index eta, normalised to 0 at normal incidence and 1 at
         * grazing, blends from cspec0 (rgb) to white. */
        float f0 = sunlit__fresnel_dielectric(1.0f, m->eta, NULL);
        float fh = (sunlit__fresnel_dielectric(clampf(cos_i, 0.0f, 1.0f), m->eta, NULL) - f0) /
                   (1.0f - f0);
        for (int c = 0; c < 3; ++c)
            f[c] = m->rgb[c] * (1.0f - fh) + fh;
        return;
    }
    if (m->schlick) {
        float x = 1.0f - clampf(cos_i, 0.0f, 1.0f);
        float x5 = x * x * x * x * x;
        for (int c = 0; c < 3; ++c)
            f[c] = m->rgb[c] + (1.0f - m->rgb[c]) * x5;
        return;
    }
    for (int c = 0; c < 3; ++c)
        f[c] = fresnel_complex(cos_i, m->n[c], m->k[c]);
}

/* ---- leaves, in the frame where wo.z > 0 for opaque ones ------------------ */

static void cosine_sample(float u1, float u2, float w[3])
{
    double d[3];
    sunlit__warp_cosine_hemisphere(u1, u2, d);
    set3(w, (float)d[0], (float)d[1], (float)d[2]);
}

/* How much of a diffuse lobe's light the true surface lets through under a
 * bent shading normal (+z), for light from wi; ng the geometric normal in
 * the frame the opaque lobes see (mirrored by the tracer when the surface
 * is seen from below, as the directions are). Model 1: Chiang, Kutz, Burley 2019 ("Taming the
 * Shadow Terminator", Ray Tracing Gems): g = (Ng.I) / ((N.I)(Ng.N)),
 * smoothed to -g^3 + g^2 + g below 1 (Cycles 3.x bump_shadowing_term).
 * Model 2: Estevez, Kulla, Ortiz 2019: Smith's G1 of a GGX of
 * alpha^2 = tan^2(d) / 8, d the angle between the bent and the unperturbed
 * normal, at the light's angle to the unperturbed one (Cycles 4's); for
 * it shadow_ng holds that unperturbed normal. */
static float shadow_term(const sunlit__material *m, const float wi[3])
{
    if (!m->shadow_model)
        return 1.0f;
    const float *ng = m->shadow_ng;
    if (m->shadow_model == 1) {
        float g = ng[2] * wi[2] != 0.0f ? dot3(ng, wi) / (wi[2] * ng[2]) : 1.0f;
        if (g >= 1.0f)
            return 1.0f;
        if (g < 0.0f)
            return 0.0f;
        return -g * g * g + g * g + g;
    }
    float cos_d = fminf(fabsf(ng[2]), 1.0f);
    if (!(cos_d > 0.0f))
        return 1.0f;
    float tan2_d = (1.0f - cos_d * cos_d) / (cos_d * cos_d);
    float alpha2 = clampf(0.125f * tan2_d, 0.0f, 1.0f);
    float cos_i = fmaxf(fabsf(dot3(ng, wi)), 1e-6f);
    float tan2_i = (1.0f - cos_i * cos_i) / (cos_i * cos_i);
    return 2.0f / (1.0f + sqrtf(1.0f + alpha2 * tan2_i));
}

static void lambert_eval(const sunlit__material *m, const float wi[3], float v[3])
{
    for (int c = 0; c < 3; ++c)
        v[c] = m->rgb[c] * INV_PI_F * wi[2];
}

/* ---- multiple scattering compensation (Turquin 2019) ----------------------- */

/* E(mu, r): the directional albedo of a white (F = 1) single-scattering
 * GGX lobe with height-correlated Smith masking at cos theta_o = mu and
 * perceptual roughness r (alpha = r^2), on a MS_POINTS x MS_POINTS grid,
 * made once per process. Each entry is a 64 x 64 stratified midpoint rule
 * over the visible-normal sampler, whose estimator is G2 / G1 (Heitz 2018),
 * so the table is what the sampler itself integrates. */
#define MS_POINTS 33
static float ms_albedo[MS_POINTS][MS_POINTS];
static pthread_once_t ms_once = PTHREAD_ONCE_INIT;

static void ms_prepare(void)
{
    for (int j = 0; j < MS_POINTS; ++j) {
        float r = (float)j / (MS_POINTS - 1);
        float alpha = fmaxf(r * r, 1e-4f);
        for (int k = 0; k < MS_POINTS; ++k) {
            float mu = fmaxf((float)k / (MS_POINTS - 1), 1e-3f);
            float wo[3] = {sqrtf(fmaxf(0.0f, 1.0f - mu * mu)), 0.0f, mu};
            double sum = 0.0;
            const int n = 64;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) {
                    float h[3];
                    ggx_sample_visible(wo, isotropic(alpha), (a + 0.5f) / n, (b + 0.5f) / n,
                                       h);
                    float c = dot3(wo, h);
                    float wi[3] = {2.0f * c * h[0] - wo[0], 2.0f * c * h[1] - wo[1],
                                   2.0f * c * h[2] - wo[2]};
                    if (wi[2] <= 0.0f)
                        continue;
                    sum += ggx_g2(wo, wi, isotropic(alpha)) / ggx_g1(wo, isotropic(alpha));
                }
            ms_albedo[j][k] = (float)(sum / (n * n));
        }
    }
}

/* E at (mu, alpha), bilinear in (r, mu). */
static float ms_single_albedo(float mu, float alpha)
{
    pthread_once(&ms_once, ms_prepare);
    float x = clampf(sqrtf(alpha), 0.0f, 1.0f) * (MS_POINTS - 1);
    float y = clampf(mu, 0.0f, 1.0f) * (MS_POINTS - 1);
    int j = (int)x, k = (int)y;
    if (j > MS_POINTS - 2)
        j = MS_POINTS - 2;
    if (k > MS_POINTS - 2)
        k = MS_POINTS - 2;
    float tx = x - (float)j, ty = y - (float)k;
    float e0 = ms_albedo[j][k] + ty * (ms_albedo[j][k + 1] - ms_albedo[j][k]);
    float e1 = ms_albedo[j + 1][k] + ty * (ms_albedo[j + 1][k + 1] - ms_albedo[j + 1][k]);
    return e0 + tx * (e1 - e0);
}

/* The factor by which a conductor's single-scattering lobe is scaled for
 * the light its microfacets scatter more than once: 1 + F0 (1 - E) / E
 * (Turquin, "Practical multiple scattering compensation for microfacet
 * models", 2019, eq. 18; the form Cycles 4's Multiscatter GGX uses), E the
 * white lobe's albedo at wo. A white lobe (F0 = 1) then reflects all the
 * light at every roughness; a coloured one its F0 times that, more
 * saturated, as multiple bounces are. */
static void ms_factor(const sunlit__material *m, float mu_o, float factor[3])
{
    factor[0] = factor[1] = factor[2] = 1.0f;
    if (!m->multiscatter || !(m->alpha > 0.0f))
        return;
    float e = ms_single_albedo(mu_o, m->alpha);
    if (!(e > 1e-3f))
        return;
    float f0[3];
    fresnel_conductor(m, 1.0f, f0);
    for (int c = 0; c < 3; ++c)
        factor[c] = 1.0f + f0[c] * (1.0f - e) / e;
}

void sunlit__material_multiscatter_prepare(void)
{
    pthread_once(&ms_once, ms_prepare);
}

float sunlit__ggx_single_albedo(float mu, float alpha)
{
    return ms_single_albedo(mu, alpha);
}

/* Cycles 3.x Principled's diffuse (kernel/closure/bsdf_principled_diffuse.h,
 * PRINCIPLED_DIFFUSE_FULL: Burley 2012, "Physically-based shading at
 * Disney", sec. 5.3, in Cycles' split form): the Lambertian part
 * (1 - FV/2)(1 - FL/2) and the retro-reflection R (FL + FV + FL FV (R - 1)),
 * R = roughness (1 + L.V), F = (1 - cos)^5, times colour / pi. roughness
 * is Blender's (perceptual), the square root of the node's alpha. */
static float disney_diffuse_factor(const sunlit__material *m, const float wo[3],
                                   const float wi[3])
{
    float fv = powf(1.0f - clampf(wo[2], 0.0f, 1.0f), 5.0f);
    float fl = powf(1.0f - clampf(wi[2], 0.0f, 1.0f), 5.0f);
    float f = (1.0f - 0.5f * fv) * (1.0f - 0.5f * fl);
    float r = sqrtf(m->alpha) * (dot3(wi, wo) + 1.0f);
    f += r * (fl + fv + fl * fv * (r - 1.0f));
    return f;
}

/* Cycles 3.x's sheen factor (bsdf_principled_sheen.h): Schlick's weight
 * (1 - wi.h)^5 of the half vector, the lobe's f without 1/pi. */
static float sheen_factor(const float wo[3], const float wi[3])
{
    float h[3] = {wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]};
    normalize3(h);
    float x = 1.0f - clampf(dot3(wi, h), 0.0f, 1.0f);
    float x2 = x * x;
    return x2 * x2 * x;
}

static void conductor_eval(const sunlit__material *m, const float wo[3], const float wi[3],
                           float v[3])
{
    float h[3] = {wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]};
    normalize3(h);
    float f[3];
    fresnel_conductor(m, dot3(wo, h), f);
    ggx_alpha a = lobe_alpha(m);
    float s = ggx_d(h, a) * ggx_g2(wo, wi, a) / (4.0f * wo[2]);
    float ms[3];
    ms_factor(m, wo[2], ms);
    for (int c = 0; c < 3; ++c)
        v[c] = f[c] * s * ms[c];
}

static float conductor_pdf(const sunlit__material *m, const float wo[3], const float wi[3])
{
    float h[3] = {wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]};
    normalize3(h);
    float c = dot3(wo, h);
    if (c <= 0.0f)
        return 0.0f;
    return ggx_visible_pdf(wo, h, lobe_alpha(m)) / (4.0f * c);
}

static void table_eval(const sunlit__material *m, const float wo[3], const float wi[3],
                       float v[3])
{
    double i[3] = {wi[0], wi[1], wi[2]}, o[3] = {wo[0], wo[1], wo[2]}, rgb[3];
    sunlit_brdf_evaluate(m->table, i, o, rgb);
    for (int c = 0; c < 3; ++c)
        v[c] = (float)(sunlit__brdf_table_to_fr(rgb[c]) * wi[2]);
}

/* The table draws its "outgoing" direction for a given "incident" one; by
 * reciprocity we hand it wo as the incident direction and take what it
 * draws as wi. */
static float table_swap_pdf(const sunlit__material *m, const float wo[3], const float wi[3])
{
    double i[3] = {wi[0], wi[1], wi[2]}, o[3] = {wo[0], wo[1], wo[2]};
    return (float)sunlit__brdf_pdf_unchecked(m->table, o, i);
}

static float table_pdf(const sunlit__material *m, const float wo[3], const float wi[3])
{
    float swap = table_swap_pdf(m, wo, wi);
    if (m->table_swap)
        return swap;
    /* Fallback: one-sample MIS of the cosine lobe and the swapped sampler
     * (balance heuristic = the mixture density). */
    return 0.5f * (fmaxf(0.0f, wi[2]) * INV_PI_F) + 0.5f * swap;
}

float sunlit__material_coat_albedo(const sunlit__material *m, float mu)
{
    mu = fabsf(mu);
    if (m->alpha <= 0.0f)
        return sunlit__fresnel_dielectric(fminf(mu, 1.0f), m->eta, NULL);
    float x = clampf(mu, 0.0f, 1.0f) * (SUNLIT__COAT_ALBEDO_POINTS - 1);
    int k = (int)x;
    if (k >= SUNLIT__COAT_ALBEDO_POINTS - 1)
        return m->coat_albedo[SUNLIT__COAT_ALBEDO_POINTS - 1];
    float t = x - (float)k;
    return m->coat_albedo[k] + t * (m->coat_albedo[k + 1] - m->coat_albedo[k]);
}

/* The rough coat's reflection lobe, f cos (white: the coat is clear). */
static float coat_lobe_eval(const sunlit__material *m, const float wo[3], const float wi[3])
{
    float h[3] = {wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2]};
    normalize3(h);
    float f = sunlit__fresnel_dielectric(dot3(wo, h), m->eta, NULL);
    ggx_alpha a = lobe_alpha(m);
    return f * ggx_d(h, a) * ggx_g2(wo, wi, a) / (4.0f * wo[2]);
}

/* E_avg = 2 Int_0^1 E_c(mu) mu dmu of what sunlit__material_coat_albedo
 * evaluates, for the coupled model's 1 / (1 - E_avg) (the file's comment), so that
 * Int (1 - E_c) 2 mu dmu is 1 - E_avg to rounding and the white furnace
 * holds to it. A smooth coat's albedo is the exact Fresnel
 * reflectance: a 4096-point midpoint rule (error ~1e-7). A rough coat's is
 * the table, linear between nodes: integrated exactly segment by segment,
 * with E linear from e0 at mu0 to e1 at mu1,
 * Int E 2 mu dmu = (mu1 - mu0) (e0 (2 mu0 + mu1) + e1 (mu0 + 2 mu1)) / 3. */
static double coat_hemispherical_albedo(const sunlit__material *m)
{
    double e_avg = 0.0;
    if (m->alpha <= 0.0f) {
        const int n = 4096;
        for (int k = 0; k < n; ++k) {
            double mu = (k + 0.5) / n;
            e_avg += 2.0 * mu * sunlit__fresnel_dielectric((float)mu, m->eta, NULL) / n;
        }
        return e_avg;
    }
    const int last = SUNLIT__COAT_ALBEDO_POINTS - 1;
    for (int k = 0; k < last; ++k) {
        double mu0 = (double)k / last, mu1 = (double)(k + 1) / last;
        double e0 = m->coat_albedo[k], e1 = m->coat_albedo[k + 1];
        e_avg += (mu1 - mu0) * (e0 * (2.0 * mu0 + mu1) + e1 * (mu0 + 2.0 * mu1)) / 3.0;
    }
    return e_avg;
}

/* The base's weight under the coat for cosines mu_o and mu_i: the albedo
 * scaling (1 - E_c(wo)) (1 - E_c(wi)) times the coupled model's factor. */
static float coat_base_weight(const sunlit__material *m, float mu_o, float mu_i)
{
    return (1.0f - sunlit__material_coat_albedo(m, mu_o)) *
           (1.0f - sunlit__material_coat_albedo(m, mu_i)) * m->coat_base_scale;
}

/* The base's per-channel weight under the coat, its absorption included.
 * Reciprocal layering (coat_layering 0): the albedo scaling above times the
 * tint. Cycles 4's (1): the base keeps 1 - max(reflection tint) E_c(wo) of
 * the light (closure_layering_weight: the view direction only, so a white
 * base under any coat reflects exactly 1, at every angle), and the tint is
 * Beer's law over the coat's path for the refracted view direction,
 * tint^(1 / cos theta_t) (kernel/svm/closure.h, Principled coat). */
static void coat_base_attenuation(const sunlit__material *m, float mu_o, float mu_i,
                                  float att[3])
{
    if (!m->coat_layering) {
        float a = coat_base_weight(m, mu_o, mu_i);
        for (int c = 0; c < 3; ++c)
            att[c] = a * m->rgb[c];
        return;
    }
    float tint_max = fmaxf(m->reflection_tint[0],
                           fmaxf(m->reflection_tint[1], m->reflection_tint[2]));
    float a = clampf(1.0f - tint_max * sunlit__material_coat_albedo(m, mu_o), 0.0f, 1.0f);
    float mu = fabsf(mu_o);
    float cos_t = sqrtf(fmaxf(0.0f, 1.0f - (1.0f - mu * mu) / (m->eta * m->eta)));
    for (int c = 0; c < 3; ++c)
        att[c] = a * (m->rgb[c] >= 1.0f ? 1.0f
                                        : (cos_t > 0.0f ? powf(m->rgb[c], 1.0f / cos_t) : 0.0f));
}

void sunlit__material_prepare_coat(sunlit__material *m)
{
    /* E_c(mu) = Int F G2 / G1 over visible normals: a 64 x 64 stratified
     * midpoint rule in the sampler's (u1, u2), exact for the pdf used. */
    for (int k = 0; k < SUNLIT__COAT_ALBEDO_POINTS; ++k) {
        float mu = (float)k / (SUNLIT__COAT_ALBEDO_POINTS - 1);
        if (m->alpha <= 0.0f) {
            m->coat_albedo[k] = sunlit__fresnel_dielectric(mu, m->eta, NULL);
            continue;
        }
        mu = fmaxf(mu, 1e-3f); /* the grazing node: its limit, just above */
        float wo[3] = {sqrtf(fmaxf(0.0f, 1.0f - mu * mu)), 0.0f, mu};
        double sum = 0.0;
        const int n = 64;
        for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b) {
                float h[3];
                ggx_sample_visible(wo, isotropic(m->alpha), (a + 0.5f) / n, (b + 0.5f) / n, h);
                float c = dot3(wo, h);
                float wi[3] = {2.0f * c * h[0] - wo[0], 2.0f * c * h[1] - wo[1],
                               2.0f * c * h[2] - wo[2]};
                if (wi[2] <= 0.0f)
                    continue;
                sum += sunlit__fresnel_dielectric(c, m->eta, NULL) *
                       ggx_g2(wo, wi, isotropic(m->alpha)) / ggx_g1(wo, isotropic(m->alpha));
            }
        m->coat_albedo[k] = (float)(sum / (n * n));
    }
    m->coat_base_scale = 1.0f;
    if (m->base && m->base->kind == SUNLIT__MAT_LAMBERT) {
        double e_avg = coat_hemispherical_albedo(m);
        if (e_avg < 1.0)
            m->coat_base_scale = (float)(1.0 / (1.0 - e_avg));
    }
}

/* ---- dispatch ------------------------------------------------------------- */

/* Opaque materials see the side of wo as the outside. */
static int flip_for(const sunlit__material *m, const float wo[3], float o[3], const float wi[3],
                    float i[3])
{
    int flip = m->opaque && wo[2] < 0.0f;
    o[0] = wo[0];
    o[1] = wo[1];
    o[2] = flip ? -wo[2] : wo[2];
    if (wi) {
        i[0] = wi[0];
        i[1] = wi[1];
        i[2] = flip ? -wi[2] : wi[2];
    }
    return flip;
}

/* The opaque leaves, which turn their own directions into their frame
 * (node_directions); a dielectric turns its own, a coat its lobe only. */
static inline int frames_its_lobe(const sunlit__material *m)
{
    return m->kind == SUNLIT__MAT_LAMBERT || m->kind == SUNLIT__MAT_DISNEY_DIFFUSE ||
           m->kind == SUNLIT__MAT_CONDUCTOR || m->kind == SUNLIT__MAT_SHEEN_3X;
}

/* A leaf evaluated in its own frame (material.h, "node frames"): its
 * directions, already on the side flip_for chose, turned into the frame.
 * 0 when either falls below the node's own horizon (opaque leaves). */
static int node_directions(const sunlit__material *m, float o[3], float i[3])
{
    if (!m->framed)
        return 1;
    sunlit__material_to_node(m, o, o);
    if (i)
        sunlit__material_to_node(m, i, i);
    return o[2] > 0.0f && (!i || i[2] > 0.0f);
}

/* Rough dielectric helpers: everything relative to wo's side (o.z > 0),
 * e = eta(wi's side) / eta(wo's side) for transmission. */
static float side_eta(const sunlit__material *m, float wo_z)
{
    return wo_z > 0.0f ? m->eta : 1.0f / m->eta;
}

/* The half vector of a refraction from o (outside, z > 0) to i (inside)
 * with relative index e (Walter et al. 2007, eq. 16: h = -(o + e i),
 * turned to the outside), and its cosines with o and i; 0 when the pair is
 * not a refraction through that microfacet (o . h <= 0 or i . h >= 0). */
static int transmission_half(const float o[3], const float i[3], float e, float h[3], float *co,
                             float *ci)
{
    set3(h, -(o[0] + e * i[0]), -(o[1] + e * i[1]), -(o[2] + e * i[2]));
    normalize3(h);
    if (h[2] < 0.0f)
        set3(h, -h[0], -h[1], -h[2]);
    *co = dot3(o, h);
    *ci = dot3(i, h);
    return *co > 0.0f && *ci < 0.0f;
}

static void dielectric_eval(const sunlit__material *m, const float wo[3], const float wi[3],
                            float v[3])
{
    set3(v, 0.0f, 0.0f, 0.0f);
    if (m->alpha <= 0.0f || wo[2] == 0.0f || wi[2] == 0.0f)
        return;
    float e = side_eta(m, wo[2]);
    float s = wo[2] > 0.0f ? 1.0f : -1.0f;
    float o[3] = {wo[0], wo[1], s * wo[2]}, i[3] = {wi[0], wi[1], s * wi[2]};
    ggx_alpha a = isotropic(m->alpha);
    if (i[2] > 0.0f) {
        float h[3] = {o[0] + i[0], o[1] + i[1], o[2] + i[2]};
        normalize3(h);
        float f = sunlit__fresnel_dielectric(dot3(o, h), e, NULL);
        float r = f * ggx_d(h, a) * ggx_g2(o, i, a) / (4.0f * o[2]);
        set3(v, r, r, r);
        return;
    }
    float h[3], co, ci;
    if (!transmission_half(o, i, e, h, &co, &ci))
        return;
    float f = sunlit__fresnel_dielectric(co, e, NULL);
    float denom = e * ci + co;
    float t = fabsf(ci) * co * (1.0f - f) * ggx_d(h, a) * ggx_g2(o, i, a) /
              (o[2] * denom * denom);
    for (int c = 0; c < 3; ++c)
        v[c] = t * m->rgb[c];
}

static float dielectric_pdf(const sunlit__material *m, const float wo[3], const float wi[3])
{
    if (m->alpha <= 0.0f || wo[2] == 0.0f || wi[2] == 0.0f)
        return 0.0f;
    float e = side_eta(m, wo[2]);
    float s = wo[2] > 0.0f ? 1.0f : -1.0f;
    float o[3] = {wo[0], wo[1], s * wo[2]}, i[3] = {wi[0], wi[1], s * wi[2]};
    ggx_alpha a = isotropic(m->alpha);
    if (i[2] > 0.0f) {
        float h[3] = {o[0] + i[0], o[1] + i[1], o[2] + i[2]};
        normalize3(h);
        float co = dot3(o, h);
        float f = sunlit__fresnel_dielectric(co, e, NULL);
        return f * ggx_visible_pdf(o, h, a) / (4.0f * co);
    }
    float h[3], co, ci;
    if (!transmission_half(o, i, e, h, &co, &ci))
        return 0.0f;
    float f = sunlit__fresnel_dielectric(co, e, NULL);
    float denom = e * ci + co;
    return (1.0f - f) * ggx_visible_pdf(o, h, a) * e * e * fabsf(ci) / (denom * denom);
}

void sunlit__material_eval(const sunlit__material *m, const float wo[3], const float wi[3],
                           float v[3])
{
    set3(v, 0.0f, 0.0f, 0.0f);
    float o[3], i[3];
    flip_for(m, wo, o, wi, i);
    if (m->opaque && (!(o[2] > 0.0f) || !(i[2] > 0.0f)))
        return;
    int leaf = frames_its_lobe(m);
    if (leaf && !node_directions(m, o, i))
        return;
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT: {
        lambert_eval(m, i, v);
        float t = shadow_term(m, i);
        for (int c = 0; c < 3; ++c)
            v[c] *= t;
        return;
    }
    case SUNLIT__MAT_DISNEY_DIFFUSE: {
        float f = disney_diffuse_factor(m, o, i) * shadow_term(m, i);
        for (int c = 0; c < 3; ++c)
            v[c] = m->rgb[c] * f * INV_PI_F * i[2];
        return;
    }
    case SUNLIT__MAT_SHEEN_3X: {
        float f = sheen_factor(o, i) * i[2];
        for (int c = 0; c < 3; ++c)
            v[c] = m->rgb[c] * f;
        return;
    }
    case SUNLIT__MAT_CONDUCTOR:
        if (m->alpha > 0.0f)
            conductor_eval(m, o, i, v);
        return;
    case SUNLIT__MAT_TABLE:
        table_eval(m, o, i, v);
        return;
    case SUNLIT__MAT_DIELECTRIC: {
        float dn[3], din[3];
        sunlit__material_to_node(m, wo, dn);
        sunlit__material_to_node(m, wi, din);
        dielectric_eval(m, dn, din, v);
        return;
    }
    case SUNLIT__MAT_THIN_GLASS:
    case SUNLIT__MAT_EMISSION:
    case SUNLIT__MAT_HOLDOUT:
        return;
    case SUNLIT__MAT_COAT: {
        /* The base in the shading frame, the coat's lobe and layering in
         * the coat's own. */
        float b[3], att[3], oc[3], ic[3];
        sunlit__material_eval(m->base, o, i, b);
        sunlit__material_to_node(m, o, oc);
        sunlit__material_to_node(m, i, ic);
        coat_base_attenuation(m, fabsf(oc[2]), fabsf(ic[2]), att);
        float lobe = m->alpha > 0.0f && oc[2] > 0.0f && ic[2] > 0.0f ? coat_lobe_eval(m, oc, ic)
                                                                      : 0.0f;
        for (int c = 0; c < 3; ++c)
            v[c] = lobe * m->reflection_tint[c] + att[c] * b[c];
        return;
    }
    case SUNLIT__MAT_MIX: {
        float a[3], b[3];
        sunlit__material_eval(m->base, wo, wi, a);
        sunlit__material_eval(m->second, wo, wi, b);
        for (int c = 0; c < 3; ++c)
            v[c] = (1.0f - m->weight) * a[c] + m->weight * b[c];
        return;
    }
    case SUNLIT__MAT_ADD: {
        float a[3], b[3];
        sunlit__material_eval(m->base, wo, wi, a);
        sunlit__material_eval(m->second, wo, wi, b);
        for (int c = 0; c < 3; ++c)
            v[c] = a[c] + m->weight * b[c];
        return;
    }
    }
}

/* The kind of a leaf's lobe that lights wi from wo (a dielectric's by the
 * side wi lies on in its own frame). */
static int leaf_lobe(const sunlit__material *m, const float wo[3], const float wi[3])
{
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT:
    case SUNLIT__MAT_DISNEY_DIFFUSE:
    case SUNLIT__MAT_SHEEN_3X:
        return SUNLIT__LOBE_DIFFUSE;
    case SUNLIT__MAT_DIELECTRIC: {
        float o[3], i[3];
        sunlit__material_to_node(m, wo, o);
        sunlit__material_to_node(m, wi, i);
        return (o[2] > 0.0f) == (i[2] > 0.0f) ? SUNLIT__LOBE_GLOSSY : SUNLIT__LOBE_TRANSMISSION;
    }
    default: /* conductor, table; thin glass and emission eval to 0 */
        return SUNLIT__LOBE_GLOSSY;
    }
}

/* The composites as sunlit__material_eval combines them, each kind of lobe
 * on its own; a leaf's whole value goes to its kind. */
void sunlit__material_eval_lobes(const sunlit__material *m, const float wo[3],
                                 const float wi[3], float lobes[SUNLIT__LOBE_KINDS][3])
{
    memset(lobes, 0, SUNLIT__LOBE_KINDS * sizeof lobes[0]);
    float o[3], i[3];
    flip_for(m, wo, o, wi, i);
    if (m->opaque && (!(o[2] > 0.0f) || !(i[2] > 0.0f)))
        return;
    switch (m->kind) {
    case SUNLIT__MAT_COAT: {
        float b[SUNLIT__LOBE_KINDS][3], att[3], oc[3], ic[3];
        sunlit__material_eval_lobes(m->base, o, i, b);
        sunlit__material_to_node(m, o, oc);
        sunlit__material_to_node(m, i, ic);
        coat_base_attenuation(m, fabsf(oc[2]), fabsf(ic[2]), att);
        float lobe = m->alpha > 0.0f && oc[2] > 0.0f && ic[2] > 0.0f ? coat_lobe_eval(m, oc, ic)
                                                                      : 0.0f;
        for (int k = 0; k < SUNLIT__LOBE_KINDS; ++k)
            for (int c = 0; c < 3; ++c)
                lobes[k][c] = att[c] * b[k][c];
        for (int c = 0; c < 3; ++c)
            lobes[SUNLIT__LOBE_GLOSSY][c] += lobe * m->reflection_tint[c];
        return;
    }
    case SUNLIT__MAT_MIX:
    case SUNLIT__MAT_ADD: {
        float a[SUNLIT__LOBE_KINDS][3], b[SUNLIT__LOBE_KINDS][3];
        sunlit__material_eval_lobes(m->base, wo, wi, a);
        sunlit__material_eval_lobes(m->second, wo, wi, b);
        float ka = m->kind == SUNLIT__MAT_MIX ? 1.0f - m->weight : 1.0f;
        for (int k = 0; k < SUNLIT__LOBE_KINDS; ++k)
            for (int c = 0; c < 3; ++c)
                lobes[k][c] = ka * a[k][c] + m->weight * b[k][c];
        return;
    }
    default:
        sunlit__material_eval(m, wo, wi, lobes[leaf_lobe(m, wo, wi)]);
        return;
    }
}

/* Probability that the coat's sampler picks the coat lobe. */
static float coat_choice(const sunlit__material *m, float mu)
{
    return clampf(sunlit__material_coat_albedo(m, mu), 0.0f, 1.0f);
}

/* An ADD's probability of sampling its second lobe: in proportion to each
 * side's reflectance estimate at wo (the closed-form denoising albedo's
 * luminance, queries.c), the second weighted; an even split when both
 * are black. One-sample MIS over the two (Veach 1997, 9.2.4): the pdf is
 * the mixture, so any choice is unbiased, a good one less noisy. */
static float add_choice(const sunlit__material *m, const float wo[3])
{
    float a[3], b[3];
    float mu = fabsf(wo[2]);
    sunlit__bsdf_albedo(m->base, mu, NULL, a);
    sunlit__bsdf_albedo(m->second, mu, NULL, b);
    float ya = 0.2126f * a[0] + 0.7152f * a[1] + 0.0722f * a[2];
    float yb = m->weight * (0.2126f * b[0] + 0.7152f * b[1] + 0.0722f * b[2]);
    if (!(ya + yb > 0.0f))
        return 0.5f;
    return clampf(yb / (ya + yb), 0.05f, 0.95f);
}

float sunlit__material_pdf(const sunlit__material *m, const float wo[3], const float wi[3])
{
    float o[3], i[3];
    flip_for(m, wo, o, wi, i);
    if (m->opaque && (!(o[2] > 0.0f) || !(i[2] > 0.0f)))
        return 0.0f;
    int leaf = frames_its_lobe(m);
    if (leaf && !node_directions(m, o, i))
        return 0.0f;
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT:
    case SUNLIT__MAT_DISNEY_DIFFUSE:
    case SUNLIT__MAT_SHEEN_3X:
        return i[2] * INV_PI_F;
    case SUNLIT__MAT_CONDUCTOR:
        return m->alpha > 0.0f ? conductor_pdf(m, o, i) : 0.0f;
    case SUNLIT__MAT_TABLE:
        return table_pdf(m, o, i);
    case SUNLIT__MAT_DIELECTRIC: {
        float dn[3], din[3];
        sunlit__material_to_node(m, wo, dn);
        sunlit__material_to_node(m, wi, din);
        return dielectric_pdf(m, dn, din);
    }
    case SUNLIT__MAT_THIN_GLASS:
    case SUNLIT__MAT_EMISSION:
    case SUNLIT__MAT_HOLDOUT:
        return 0.0f;
    case SUNLIT__MAT_COAT: {
        float oc[3], ic[3];
        sunlit__material_to_node(m, o, oc);
        sunlit__material_to_node(m, i, ic);
        float pc = coat_choice(m, fabsf(oc[2]));
        float p = (1.0f - pc) * sunlit__material_pdf(m->base, o, i);
        if (m->alpha > 0.0f && oc[2] > 0.0f && ic[2] > 0.0f)
            p += pc * conductor_pdf(m, oc, ic); /* same visible-normal lobe */
        return p;
    }
    case SUNLIT__MAT_MIX:
        return (1.0f - m->weight) * sunlit__material_pdf(m->base, wo, wi) +
               m->weight * sunlit__material_pdf(m->second, wo, wi);
    case SUNLIT__MAT_ADD: {
        float q = add_choice(m, wo);
        return (1.0f - q) * sunlit__material_pdf(m->base, wo, wi) +
               q * sunlit__material_pdf(m->second, wo, wi);
    }
    }
    return 0.0f;
}

/* Finish a non-delta sample of a composite or of a leaf whose weight is
 * value / pdf. */
static void finish_from_eval(const sunlit__material *m, const float wo[3], unsigned flags,
                             sunlit__bsdf_sample *s)
{
    sunlit__material_eval(m, wo, s->wi, s->value);
    s->pdf_w = sunlit__material_pdf(m, wo, s->wi);
    if (!(s->pdf_w > 0.0f) || !isfinite(s->pdf_w)) {
        no_sample(s);
        return;
    }
    for (int c = 0; c < 3; ++c)
        s->weight[c] = s->value[c] / s->pdf_w;
    s->flags = flags;
}

static void sample_dielectric(const sunlit__material *m, const float wo[3], float u1, float u2,
                              float u3, sunlit__bsdf_sample *s)
{
    if (wo[2] == 0.0f) {
        no_sample(s);
        return;
    }
    float e = side_eta(m, wo[2]);
    float sgn = wo[2] > 0.0f ? 1.0f : -1.0f;
    float o[3] = {wo[0], wo[1], sgn * wo[2]};
    float h[3] = {0.0f, 0.0f, 1.0f};
    if (m->alpha > 0.0f)
        ggx_sample_visible(o, isotropic(m->alpha), u1, u2, h);
    float co = dot3(o, h), ct;
    float f = sunlit__fresnel_dielectric(co, e, &ct);
    float i[3];
    int reflect = u3 < f;
    if (reflect) {
        for (int c = 0; c < 3; ++c)
            i[c] = 2.0f * co * h[c] - o[c];
    } else {
        for (int c = 0; c < 3; ++c)
            i[c] = -o[c] / e + (co / e - ct) * h[c];
        normalize3(i);
    }
    if (reflect ? !(i[2] > 0.0f) : !(i[2] < 0.0f)) {
        no_sample(s);
        return;
    }
    set3(s->wi, i[0], i[1], sgn * i[2]);
    s->eta_scale = reflect ? 1.0f : e * e;
    if (m->alpha <= 0.0f) {
        s->flags = SUNLIT__BSDF_DELTA | (reflect ? SUNLIT__BSDF_REFLECTION
                                                 : SUNLIT__BSDF_TRANSMISSION);
        s->pdf_w = reflect ? f : 1.0f - f;
        for (int c = 0; c < 3; ++c) {
            s->weight[c] = reflect ? 1.0f : m->rgb[c] / (e * e);
            s->value[c] = s->weight[c] * s->pdf_w;
        }
        return;
    }
    ggx_alpha a = isotropic(m->alpha);
    /* Lambda reads the cosine squared: the refracted i (below) as is. */
    float g = reflect ? ggx_g2(o, i, a) / ggx_g1(o, a) : ggx_g2(o, i, a) / (ggx_g1(o, a) * e * e);
    s->flags = reflect ? SUNLIT__BSDF_REFLECTION : SUNLIT__BSDF_TRANSMISSION;
    s->pdf_w = dielectric_pdf(m, wo, s->wi);
    if (!(s->pdf_w > 0.0f)) {
        no_sample(s);
        return;
    }
    for (int c = 0; c < 3; ++c) {
        s->weight[c] = g * (reflect ? 1.0f : m->rgb[c]);
        s->value[c] = s->weight[c] * s->pdf_w;
    }
}

/* A MIX or ADD: one child drawn, the second with probability q, and the
 * sample's value the pair's (k_first f_base + k_second f_second: a mix's
 * weights, an add's 1 and scale). A delta child's lobe is the pair's
 * directly (the other child has no delta at that direction); a smooth
 * one's value and density come from the whole pair (one-sample MIS,
 * Veach 1997, 9.2.4). */
static void sample_pair(const sunlit__material *m, const float wo[3], float u1, float u2,
                        float u3, float q, float k_first, float k_second,
                        sunlit__bsdf_sample *s)
{
    int second = u3 < q;
    float v = second ? u3 / q : (u3 - q) / (1.0f - q);
    const sunlit__material *child = second ? m->second : m->base;
    sunlit__bsdf_sample b;
    sunlit__material_sample(child, wo, u1, u2, clampf(v, 0.0f, 0x1.fffffep-1f), &b);
    if (!b.flags) {
        no_sample(s);
        return;
    }
    if (b.flags & SUNLIT__BSDF_DELTA) {
        float k = second ? k_second : k_first, p = second ? q : 1.0f - q;
        *s = b;
        s->pdf_w = p * b.pdf_w;
        for (int c = 0; c < 3; ++c) {
            s->value[c] = k * b.value[c];
            s->weight[c] = s->value[c] / s->pdf_w;
        }
        return;
    }
    memcpy(s->wi, b.wi, sizeof s->wi);
    finish_from_eval(m, wo, b.flags, s);
    s->eta_scale = b.eta_scale;
    s->lobe = b.lobe;
    s->roughness = b.roughness;
}

void sunlit__material_sample(const sunlit__material *m, const float wo[3], float u1, float u2,
                             float u3, sunlit__bsdf_sample *s)
{
    float o[3];
    int flip = flip_for(m, wo, o, NULL, NULL);
    if (m->opaque && !(o[2] > 0.0f)) {
        no_sample(s);
        return;
    }
    /* A framed leaf samples in its own frame (on: o there) and turns the
     * direction back below. */
    int leaf = frames_its_lobe(m);
    float on[3] = {o[0], o[1], o[2]};
    if (leaf && !node_directions(m, on, NULL)) {
        no_sample(s);
        return;
    }
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT:
    case SUNLIT__MAT_DISNEY_DIFFUSE: {
        cosine_sample(u1, u2, s->wi);
        if (!(s->wi[2] > 0.0f)) {
            no_sample(s);
            return;
        }
        s->pdf_w = s->wi[2] * INV_PI_F;
        /* Cosine sampling: the weight is the colour times the lobe's
         * factor (1 for Lambert) and its bump shadowing. */
        float f = shadow_term(m, s->wi);
        if (m->kind == SUNLIT__MAT_DISNEY_DIFFUSE)
            f *= disney_diffuse_factor(m, on, s->wi);
        for (int c = 0; c < 3; ++c) {
            s->weight[c] = m->rgb[c] * f;
            s->value[c] = s->weight[c] * s->pdf_w;
        }
        s->flags = SUNLIT__BSDF_REFLECTION;
        s->lobe = SUNLIT__LOBE_DIFFUSE;
        break;
    }
    case SUNLIT__MAT_CONDUCTOR: {
        float c;
        ggx_alpha a = lobe_alpha(m);
        if (!ggx_reflect_sample(on, a, u1, u2, s->wi, &c)) {
            no_sample(s);
            return;
        }
        float f[3];
        fresnel_conductor(m, c, f);
        if (m->alpha > 0.0f) {
            float g = ggx_g2(on, s->wi, a) / ggx_g1(on, a);
            float ms[3];
            ms_factor(m, on[2], ms);
            s->pdf_w = conductor_pdf(m, on, s->wi);
            for (int k = 0; k < 3; ++k) {
                s->weight[k] = f[k] * g * ms[k];
                s->value[k] = s->weight[k] * s->pdf_w;
            }
            s->flags = SUNLIT__BSDF_REFLECTION;
        } else {
            s->pdf_w = 1.0f;
            for (int k = 0; k < 3; ++k)
                s->weight[k] = s->value[k] = f[k];
            s->flags = SUNLIT__BSDF_REFLECTION | SUNLIT__BSDF_DELTA;
        }
        if (!(s->pdf_w > 0.0f)) {
            no_sample(s);
            return;
        }
        s->lobe = SUNLIT__LOBE_GLOSSY;
        break;
    }
    case SUNLIT__MAT_SHEEN_3X: {
        cosine_sample(u1, u2, s->wi);
        if (!(s->wi[2] > 0.0f)) {
            no_sample(s);
            return;
        }
        s->pdf_w = s->wi[2] * INV_PI_F;
        float f = PI_F * sheen_factor(on, s->wi); /* f cos / (cos / pi) */
        for (int c = 0; c < 3; ++c) {
            s->weight[c] = m->rgb[c] * f;
            s->value[c] = s->weight[c] * s->pdf_w;
        }
        s->flags = SUNLIT__BSDF_REFLECTION;
        s->lobe = SUNLIT__LOBE_DIFFUSE;
        break;
    }
    case SUNLIT__MAT_TABLE: {
        int cosine = !m->table_swap && u3 < 0.5f;
        if (cosine) {
            cosine_sample(u1, u2, s->wi);
        } else {
            double i[3], od[3] = {o[0], o[1], o[2]}, pdf;
            sunlit__brdf_sample_unchecked(m->table, od, u1, u2, i, &pdf);
            set3(s->wi, (float)i[0], (float)i[1], (float)i[2]);
        }
        if (!(s->wi[2] > 0.0f)) {
            no_sample(s);
            return;
        }
        finish_from_eval(m, o, SUNLIT__BSDF_REFLECTION, s);
        s->lobe = SUNLIT__LOBE_GLOSSY;
        break;
    }
    case SUNLIT__MAT_DIELECTRIC: {
        float dn[3];
        sunlit__material_to_node(m, wo, dn);
        sample_dielectric(m, dn, u1, u2, u3, s);
        if (s->flags)
            sunlit__material_from_node(m, s->wi, s->wi);
        s->lobe = s->flags & SUNLIT__BSDF_TRANSMISSION ? SUNLIT__LOBE_TRANSMISSION
                                                       : SUNLIT__LOBE_GLOSSY;
        s->roughness = m->alpha;
        return; /* knows its own side */
    }
    case SUNLIT__MAT_THIN_GLASS: {
        float f = sunlit__fresnel_dielectric(fabsf(wo[2]), m->eta, NULL);
        float r = 2.0f * f / (1.0f + f);
        if (u3 < r) {
            set3(s->wi, -wo[0], -wo[1], wo[2]);
            s->pdf_w = r;
            set3(s->weight, 1.0f, 1.0f, 1.0f);
            s->flags = SUNLIT__BSDF_REFLECTION | SUNLIT__BSDF_DELTA;
            s->lobe = SUNLIT__LOBE_GLOSSY;
        } else {
            set3(s->wi, -wo[0], -wo[1], -wo[2]);
            s->pdf_w = 1.0f - r;
            for (int c = 0; c < 3; ++c)
                s->weight[c] = m->rgb[c];
            s->flags = SUNLIT__BSDF_TRANSMISSION | SUNLIT__BSDF_DELTA | SUNLIT__BSDF_STRAIGHT;
            s->lobe = SUNLIT__LOBE_TRANSMISSION;
        }
        s->roughness = 0.0f;
        for (int c = 0; c < 3; ++c)
            s->value[c] = s->weight[c] * s->pdf_w;
        return;
    }
    case SUNLIT__MAT_EMISSION:
    case SUNLIT__MAT_HOLDOUT:
        no_sample(s);
        return;
    case SUNLIT__MAT_COAT: {
        float oc[3];
        sunlit__material_to_node(m, o, oc);
        float pc = coat_choice(m, fabsf(oc[2]));
        if (u3 < pc) {
            float c;
            if (!(oc[2] > 0.0f) || !ggx_reflect_sample(oc, lobe_alpha(m), u1, u2, s->wi, &c)) {
                no_sample(s);
                return;
            }
            sunlit__material_from_node(m, s->wi, s->wi);
            if (!(s->wi[2] > 0.0f)) {
                no_sample(s);
                return;
            }
            if (m->alpha > 0.0f) {
                finish_from_eval(m, o, SUNLIT__BSDF_REFLECTION, s);
            } else {
                /* The smooth coat's mirror: mass F, chosen with probability F. */
                s->pdf_w = pc;
                for (int c = 0; c < 3; ++c) {
                    s->value[c] = pc * m->reflection_tint[c];
                    s->weight[c] = m->reflection_tint[c];
                }
                s->flags = SUNLIT__BSDF_REFLECTION | SUNLIT__BSDF_DELTA;
            }
            s->lobe = SUNLIT__LOBE_GLOSSY;
        } else {
            float v = pc < 1.0f ? (u3 - pc) / (1.0f - pc) : 0.0f;
            sunlit__bsdf_sample b;
            sunlit__material_sample(m->base, o, u1, u2, clampf(v, 0.0f, 0x1.fffffep-1f), &b);
            if (!b.flags || !(b.wi[2] > 0.0f)) {
                no_sample(s);
                return;
            }
            memcpy(s->wi, b.wi, sizeof s->wi);
            if (b.flags & SUNLIT__BSDF_DELTA) {
                float att[3];
                float ic[3];
                sunlit__material_to_node(m, b.wi, ic);
                coat_base_attenuation(m, fabsf(oc[2]), fabsf(ic[2]), att);
                s->pdf_w = (1.0f - pc) * b.pdf_w;
                for (int c = 0; c < 3; ++c) {
                    s->value[c] = att[c] * b.value[c];
                    s->weight[c] = s->value[c] / s->pdf_w;
                }
                s->flags = b.flags;
            } else {
                finish_from_eval(m, o, b.flags, s);
            }
            s->lobe = b.lobe;
            s->roughness = b.roughness;
        }
        break;
    }
    case SUNLIT__MAT_MIX:
        sample_pair(m, wo, u1, u2, u3, m->weight, 1.0f - m->weight, m->weight, s);
        return;
    case SUNLIT__MAT_ADD:
        sample_pair(m, wo, u1, u2, u3, add_choice(m, wo), 1.0f, m->weight, s);
        return;
    }
    if (leaf && m->framed && s->flags) {
        sunlit__material_from_node(m, s->wi, s->wi);
        if (!(s->wi[2] > 0.0f)) {
            no_sample(s);
            return;
        }
    }
    if (flip && s->flags)
        s->wi[2] = -s->wi[2];
}

void sunlit__material_emission(const sunlit__material *m, const float wo[3], float rgb[3])
{
    int seen = wo[2] > 0.0f || (m->emission_two_sided && wo[2] < 0.0f);
    for (int c = 0; c < 3; ++c)
        rgb[c] = seen ? m->emission[c] : 0.0f;
}
