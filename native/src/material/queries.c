/*
 * queries.c — what the tracer asks of a BSDF besides eval, pdf and sample
 * (material.h): whether next-event estimation can reach it, whether it
 * only emits, and its denoising albedo. The integrator asks these, never a
 * material's kind.
 */
#include "material.h"

#include <math.h>
#include <string.h>

int sunlit__bsdf_has_smooth_lobe(const sunlit__material *m)
{
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT:
    case SUNLIT__MAT_DISNEY_DIFFUSE:
    case SUNLIT__MAT_TABLE:
    case SUNLIT__MAT_SHEEN_3X:
        return 1;
    case SUNLIT__MAT_CONDUCTOR:
    case SUNLIT__MAT_DIELECTRIC:
        return m->alpha > 0.0f;
    case SUNLIT__MAT_THIN_GLASS:
    case SUNLIT__MAT_EMISSION:
    case SUNLIT__MAT_HOLDOUT:
        return 0;
    case SUNLIT__MAT_COAT:
        return m->alpha > 0.0f || sunlit__bsdf_has_smooth_lobe(m->base);
    case SUNLIT__MAT_MIX:
    case SUNLIT__MAT_ADD:
        return sunlit__bsdf_has_smooth_lobe(m->base) || sunlit__bsdf_has_smooth_lobe(m->second);
    }
    return 0;
}

float sunlit__bsdf_holdout_weight(const sunlit__material *m)
{
    float w;
    switch (m->kind) {
    case SUNLIT__MAT_HOLDOUT:
        return 1.0f;
    case SUNLIT__MAT_MIX:
        w = (1.0f - m->weight) * sunlit__bsdf_holdout_weight(m->base) +
            m->weight * sunlit__bsdf_holdout_weight(m->second);
        break;
    case SUNLIT__MAT_ADD:
        w = sunlit__bsdf_holdout_weight(m->base) +
            m->weight * sunlit__bsdf_holdout_weight(m->second);
        break;
    default: /* a coat's base is opaque and lit: no holdout under it */
        return 0.0f;
    }
    return w < 1.0f ? w : 1.0f;
}

int sunlit__bsdf_has_straight(const sunlit__material *m)
{
    switch (m->kind) {
    case SUNLIT__MAT_THIN_GLASS:
        return 1;
    case SUNLIT__MAT_MIX:
    case SUNLIT__MAT_ADD:
        return sunlit__bsdf_has_straight(m->base) || sunlit__bsdf_has_straight(m->second);
    default:
        return 0;
    }
}

int sunlit__bsdf_straight_through(const sunlit__material *m, float mu, float rgb[3])
{
    float a[3], b[3];
    rgb[0] = rgb[1] = rgb[2] = 0.0f;
    switch (m->kind) {
    case SUNLIT__MAT_THIN_GLASS: {
        /* The sample's transmission: probability 1 - r, weight the tint. */
        float f = sunlit__fresnel_dielectric(mu, m->eta, NULL);
        float t = 1.0f - 2.0f * f / (1.0f + f);
        for (int k = 0; k < 3; ++k)
            rgb[k] = t * m->rgb[k];
        break;
    }
    case SUNLIT__MAT_MIX:
        sunlit__bsdf_straight_through(m->base, mu, a);
        sunlit__bsdf_straight_through(m->second, mu, b);
        for (int k = 0; k < 3; ++k)
            rgb[k] = (1.0f - m->weight) * a[k] + m->weight * b[k];
        break;
    case SUNLIT__MAT_ADD:
        sunlit__bsdf_straight_through(m->base, mu, a);
        sunlit__bsdf_straight_through(m->second, mu, b);
        for (int k = 0; k < 3; ++k)
            rgb[k] = a[k] + m->weight * b[k];
        break;
    default:
        return 0;
    }
    return rgb[0] > 0.0f || rgb[1] > 0.0f || rgb[2] > 0.0f;
}

int sunlit__bsdf_is_emitter_only(const sunlit__material *m)
{
    return m->kind == SUNLIT__MAT_EMISSION;
}

static int contains_table(const sunlit__material *m)
{
    switch (m->kind) {
    case SUNLIT__MAT_TABLE:
        return 1;
    case SUNLIT__MAT_COAT:
        return contains_table(m->base);
    case SUNLIT__MAT_MIX:
    case SUNLIT__MAT_ADD:
        return contains_table(m->base) || contains_table(m->second);
    default:
        return 0;
    }
}

/* Closed forms, cheap and deterministic: Lambert: its colour; conductor:
 * its reflectance at normal incidence (Schlick's F0, or ((n-1)^2 + k^2) /
 * ((n+1)^2 + k^2), Born & Wolf 14.2); dielectric: its tint; coat: E_c +
 * (1 - E_c) tint base (the albedo scaling of material.c); mix: the weighted
 * mean; emission: 0. */
static void analytic_albedo(const sunlit__material *m, float mu, float out[3])
{
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT:
    case SUNLIT__MAT_DISNEY_DIFFUSE: /* its albedo is near its colour */
        memcpy(out, m->rgb, 3 * sizeof(float));
        return;
    case SUNLIT__MAT_CONDUCTOR:
        if (m->schlick) { /* Schlick and Cycles 3.x: F0 is the colour */
            memcpy(out, m->rgb, 3 * sizeof(float));
        } else {
            for (int c = 0; c < 3; ++c) {
                float n = m->n[c], k = m->k[c];
                out[c] = ((n - 1.0f) * (n - 1.0f) + k * k) / ((n + 1.0f) * (n + 1.0f) + k * k);
            }
        }
        return;
    case SUNLIT__MAT_DIELECTRIC:
    case SUNLIT__MAT_THIN_GLASS:
        memcpy(out, m->rgb, 3 * sizeof(float));
        return;
    case SUNLIT__MAT_COAT: {
        float base[3];
        analytic_albedo(m->base, mu, base);
        float e = sunlit__material_coat_albedo(m, mu);
        for (int c = 0; c < 3; ++c)
            out[c] = e * m->reflection_tint[c] + (1.0f - e) * m->rgb[c] * base[c];
        return;
    }
    case SUNLIT__MAT_MIX: {
        float a[3], b[3];
        analytic_albedo(m->base, mu, a);
        analytic_albedo(m->second, mu, b);
        for (int c = 0; c < 3; ++c)
            out[c] = (1.0f - m->weight) * a[c] + m->weight * b[c];
        return;
    }
    case SUNLIT__MAT_ADD: {
        float a[3], b[3];
        analytic_albedo(m->base, mu, a);
        analytic_albedo(m->second, mu, b);
        for (int c = 0; c < 3; ++c)
            out[c] = a[c] + m->weight * b[c];
        return;
    }
    case SUNLIT__MAT_SHEEN_3X: {
        /* Cycles' estimate of the lobe (its avg_value, the half vector
         * taken at the normal): (1 - mu)^5 mu, times pi for this lobe's
         * missing 1/pi. */
        float f = 1.0f - fminf(fmaxf(mu, 0.0f), 1.0f);
        float e = 3.14159265f * f * f * f * f * f * fmaxf(mu, 0.0f);
        for (int c = 0; c < 3; ++c)
            out[c] = e * m->rgb[c];
        return;
    }
    case SUNLIT__MAT_EMISSION:
    case SUNLIT__MAT_TABLE:
    case SUNLIT__MAT_HOLDOUT:
        out[0] = out[1] = out[2] = 0.0f;
        return;
    }
}

void sunlit__bsdf_albedo(const sunlit__material *m, float mu, const sunlit__bsdf_sample *s,
                         float out[3])
{
    if (contains_table(m)) {
        /* A table has no closed form and integrating it per hit costs too
         * much: the path's sample weight is an unbiased estimate. */
        out[0] = out[1] = out[2] = 0.0f;
        if (s && s->flags && isfinite(s->weight[0]) && isfinite(s->weight[1]) &&
            isfinite(s->weight[2]))
            memcpy(out, s->weight, 3 * sizeof(float));
        return;
    }
    analytic_albedo(m, mu, out);
}

/* analytic_albedo's closed forms, each lobe under its kind: a dielectric's
 * reflection (its Fresnel reflectance at mu, untinted as its lobe is) apart
 * from its tinted transmission, thin glass's likewise with its two-sided
 * reflectance 2F / (1 + F). */
static void analytic_lobes(const sunlit__material *m, float mu, float out[SUNLIT__LOBE_KINDS][3])
{
    memset(out, 0, SUNLIT__LOBE_KINDS * sizeof out[0]);
    switch (m->kind) {
    case SUNLIT__MAT_LAMBERT:
    case SUNLIT__MAT_DISNEY_DIFFUSE:
    case SUNLIT__MAT_SHEEN_3X:
        analytic_albedo(m, mu, out[SUNLIT__LOBE_DIFFUSE]);
        return;
    case SUNLIT__MAT_CONDUCTOR:
        analytic_albedo(m, mu, out[SUNLIT__LOBE_GLOSSY]);
        return;
    case SUNLIT__MAT_DIELECTRIC:
    case SUNLIT__MAT_THIN_GLASS: {
        float f = sunlit__fresnel_dielectric(fminf(fabsf(mu), 1.0f), m->eta, NULL);
        float r = m->kind == SUNLIT__MAT_THIN_GLASS ? 2.0f * f / (1.0f + f) : f;
        for (int c = 0; c < 3; ++c) {
            out[SUNLIT__LOBE_GLOSSY][c] = r;
            out[SUNLIT__LOBE_TRANSMISSION][c] = (1.0f - r) * m->rgb[c];
        }
        return;
    }
    case SUNLIT__MAT_COAT: {
        float base[SUNLIT__LOBE_KINDS][3];
        analytic_lobes(m->base, mu, base);
        float e = sunlit__material_coat_albedo(m, mu);
        for (int k = 0; k < SUNLIT__LOBE_KINDS; ++k)
            for (int c = 0; c < 3; ++c)
                out[k][c] = (1.0f - e) * m->rgb[c] * base[k][c];
        for (int c = 0; c < 3; ++c)
            out[SUNLIT__LOBE_GLOSSY][c] += e * m->reflection_tint[c];
        return;
    }
    case SUNLIT__MAT_MIX:
    case SUNLIT__MAT_ADD: {
        float a[SUNLIT__LOBE_KINDS][3], b[SUNLIT__LOBE_KINDS][3];
        analytic_lobes(m->base, mu, a);
        analytic_lobes(m->second, mu, b);
        float ka = m->kind == SUNLIT__MAT_MIX ? 1.0f - m->weight : 1.0f;
        for (int k = 0; k < SUNLIT__LOBE_KINDS; ++k)
            for (int c = 0; c < 3; ++c)
                out[k][c] = ka * a[k][c] + m->weight * b[k][c];
        return;
    }
    case SUNLIT__MAT_EMISSION:
    case SUNLIT__MAT_TABLE:
    case SUNLIT__MAT_HOLDOUT:
        return;
    }
}

void sunlit__bsdf_albedo_lobes(const sunlit__material *m, float mu,
                               const sunlit__bsdf_sample *s, float out[SUNLIT__LOBE_KINDS][3])
{
    if (contains_table(m)) {
        memset(out, 0, SUNLIT__LOBE_KINDS * sizeof out[0]);
        float whole[3];
        sunlit__bsdf_albedo(m, mu, s, whole);
        if (s && s->flags && s->lobe >= 0 && s->lobe < SUNLIT__LOBE_KINDS)
            memcpy(out[s->lobe], whole, sizeof whole);
        return;
    }
    analytic_lobes(m, mu, out);
}
