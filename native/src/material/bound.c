/*
 * bound.c — materials whose inputs vary over the surface (material.h,
 * "per-hit inputs"): at each hit the nodes that read registers are copied
 * and given the program's values, clamped to the ranges the public API
 * checks at create, so the BSDF code sees an ordinary material.
 */
#include "material.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The library's smallest rough alpha (sunlit.h: roughness 0 or [0.001, 1]). */
#define MIN_ROUGH_ALPHA 1e-3f

static inline float clamp01(float x)
{
    return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; /* NaN -> 0 */
}

int sunlit__material_prepare_coat_grid(sunlit__material *m)
{
    float *grid = malloc(sizeof(float) * SUNLIT__COAT_GRID * SUNLIT__COAT_GRID_ROW);
    if (!grid)
        return 0;
    sunlit__material probe = *m;
    for (int k = 0; k < SUNLIT__COAT_GRID; ++k) {
        float r = (float)k / (SUNLIT__COAT_GRID - 1);
        float alpha = r * r;
        probe.alpha = alpha < MIN_ROUGH_ALPHA ? 0.0f : alpha;
        sunlit__material_prepare_coat(&probe);
        float *row = grid + k * SUNLIT__COAT_GRID_ROW;
        memcpy(row, probe.coat_albedo, sizeof probe.coat_albedo);
        row[SUNLIT__COAT_ALBEDO_POINTS] = probe.coat_base_scale;
    }
    m->coat_grid = grid;
    return 1;
}

/* A coat's albedo table and base scale at its (new) alpha, linear in
 * r = sqrt(alpha) between the grid's rows. */
static void coat_from_grid(sunlit__material *m)
{
    float x = sqrtf(m->alpha) * (SUNLIT__COAT_GRID - 1);
    int k = (int)x;
    if (k >= SUNLIT__COAT_GRID - 1)
        k = SUNLIT__COAT_GRID - 2;
    float t = x - (float)k;
    const float *a = m->coat_grid + k * SUNLIT__COAT_GRID_ROW;
    const float *b = a + SUNLIT__COAT_GRID_ROW;
    for (int i = 0; i < SUNLIT__COAT_GRID_ROW - 1; ++i)
        m->coat_albedo[i] = a[i] + t * (b[i] - a[i]);
    m->coat_base_scale = a[SUNLIT__COAT_GRID_ROW - 1] +
                         t * (b[SUNLIT__COAT_GRID_ROW - 1] - a[SUNLIT__COAT_GRID_ROW - 1]);
}

static const sunlit__material *copy_bound(const sunlit__material *m, const float (*r)[4],
                                          sunlit__bsdf_storage *st)
{
    if (!m || !m->bound || st->used >= SUNLIT__MAX_BOUND_NODES)
        return m;
    sunlit__material *c = &st->nodes[st->used++];
    *c = *m;
    const int *in = m->input;
    if (in[SUNLIT__INPUT_COLOR] >= 0 &&
        (m->kind == SUNLIT__MAT_LAMBERT || m->kind == SUNLIT__MAT_DISNEY_DIFFUSE ||
         (m->kind == SUNLIT__MAT_CONDUCTOR && m->schlick)))
        for (int k = 0; k < 3; ++k)
            c->rgb[k] = clamp01(r[in[SUNLIT__INPUT_COLOR]][k]);
    if (in[SUNLIT__INPUT_TINT] >= 0 &&
        (m->kind == SUNLIT__MAT_DIELECTRIC || m->kind == SUNLIT__MAT_THIN_GLASS ||
         m->kind == SUNLIT__MAT_COAT))
        for (int k = 0; k < 3; ++k)
            c->rgb[k] = clamp01(r[in[SUNLIT__INPUT_TINT]][k]);
    if (in[SUNLIT__INPUT_ROUGHNESS] >= 0 &&
        (m->kind == SUNLIT__MAT_CONDUCTOR || m->kind == SUNLIT__MAT_DIELECTRIC ||
         m->kind == SUNLIT__MAT_COAT || m->kind == SUNLIT__MAT_DISNEY_DIFFUSE)) {
        float alpha = clamp01(r[in[SUNLIT__INPUT_ROUGHNESS]][0]);
        c->alpha = alpha < MIN_ROUGH_ALPHA ? 0.0f : alpha;
        if (m->kind == SUNLIT__MAT_COAT && m->coat_grid)
            coat_from_grid(c);
    }
    if (in[SUNLIT__INPUT_WEIGHT] >= 0 && (m->kind == SUNLIT__MAT_MIX || m->kind == SUNLIT__MAT_ADD))
        c->weight = clamp01(r[in[SUNLIT__INPUT_WEIGHT]][0]);
    if (in[SUNLIT__INPUT_EMISSION] >= 0)
        for (int k = 0; k < 3; ++k) {
            float e = r[in[SUNLIT__INPUT_EMISSION]][k];
            c->emission[k] = e > 0.0f && isfinite(e) ? e : 0.0f;
        }
    c->base = copy_bound(m->base, r, st);
    c->second = copy_bound(m->second, r, st);
    return c;
}

const sunlit__material *sunlit__material_at(const sunlit__material *m,
                                            const float (*registers)[4],
                                            sunlit__bsdf_storage *storage)
{
    storage->used = 0;
    return copy_bound(m, registers, storage);
}

void sunlit__material_set_shadowing(sunlit__bsdf_storage *storage, int model,
                                    const float ng_local[3])
{
    for (int k = 0; k < storage->used; ++k) {
        sunlit__material *n = &storage->nodes[k];
        if (n->kind != SUNLIT__MAT_LAMBERT && n->kind != SUNLIT__MAT_DISNEY_DIFFUSE)
            continue;
        n->shadow_model = model;
        memcpy(n->shadow_ng, ng_local, sizeof n->shadow_ng);
    }
}
