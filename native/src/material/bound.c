/*
 * bound.c — materials whose inputs vary over the surface (material.h,
 * "per-hit inputs"): at each hit the nodes that read registers are copied
 * and given the program's values, clamped to the ranges the public API
 * checks at create, so the BSDF code sees an ordinary material.
 */
#include "material.h"
#include "../sampling/sampling.h"
#include "../shading/shading.h"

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
         m->kind == SUNLIT__MAT_SHEEN_3X || (m->kind == SUNLIT__MAT_CONDUCTOR && m->schlick)))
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
    if (in[SUNLIT__INPUT_WEIGHT] >= 0 && m->kind == SUNLIT__MAT_MIX)
        c->weight = clamp01(r[in[SUNLIT__INPUT_WEIGHT]][0]);
    if (in[SUNLIT__INPUT_WEIGHT] >= 0 && m->kind == SUNLIT__MAT_ADD) {
        float w = r[in[SUNLIT__INPUT_WEIGHT]][0];
        c->weight = w > 0.0f ? (w < SUNLIT__MAX_ADD_SCALE ? w : SUNLIT__MAX_ADD_SCALE) : 0.0f;
    }
    if (in[SUNLIT__INPUT_EMISSION] >= 0)
        for (int k = 0; k < 3; ++k) {
            float e = r[in[SUNLIT__INPUT_EMISSION]][k];
            c->emission[k] = e > 0.0f && isfinite(e) ? e : 0.0f;
        }
    c->framed = 0;
    if (in[SUNLIT__INPUT_TANGENT] >= 0)
        memcpy(c->world_tangent, r[in[SUNLIT__INPUT_TANGENT]], sizeof c->world_tangent);
    if (in[SUNLIT__INPUT_NODE_NORMAL] >= 0)
        memcpy(c->world_normal, r[in[SUNLIT__INPUT_NODE_NORMAL]], sizeof c->world_normal);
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

static inline float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void cross3(const float a[3], const float b[3], float out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* v / |v|; 0 when v is zero or not finite. */
static int normalize_or_fail(float v[3])
{
    float l = sqrtf(dot3(v, v));
    if (!(l > 0.0f) || !isfinite(l))
        return 0;
    for (int k = 0; k < 3; ++k)
        v[k] /= l;
    return 1;
}

/* Some unit vector perpendicular to unit n. */
static void any_perpendicular(const float n[3], float x[3])
{
    float unused[3];
    sunlit__orthonormal_basis(n, x, unused);
}

void sunlit__material_set_frames(sunlit__bsdf_storage *storage, const float t[3],
                                 const float b[3], const float n[3], float side, int mirrored,
                                 const float ng_viewer[3], const float incoming[3])
{
    for (int k = 0; k < storage->used; ++k) {
        sunlit__material *node = &storage->nodes[k];
        int has_normal = node->input[SUNLIT__INPUT_NODE_NORMAL] >= 0;
        int has_tangent = node->input[SUNLIT__INPUT_TANGENT] >= 0 && node->aspect != 1.0f;
        if (!has_normal && !has_tangent)
            continue;
        /* The node's normal in the shading frame: the register's (bent as
         * the root's, then on the front as the shading normal is) or the
         * shading normal itself. A zero or non-finite one is the latter. */
        float z[3] = {0.0f, 0.0f, 1.0f};
        float w[3];
        memcpy(w, node->world_normal, sizeof w);
        if (has_normal && normalize_or_fail(w)) {
            sunlit__ensure_valid_reflection(ng_viewer, incoming, w);
            for (int c = 0; c < 3; ++c)
                w[c] *= side;
            z[0] = dot3(w, t);
            z[1] = dot3(w, b);
            z[2] = dot3(w, n);
            if (!normalize_or_fail(z))
                z[0] = z[1] = 0.0f, z[2] = 1.0f;
        }
        /* The tangent: projected onto the plane of z (Cycles'
         * make_orthonormals_tangent), turned about z by the rotation
         * (about the viewer's normal: the other way seen from the back). */
        float x[3];
        int tangent_ok = 0;
        if (has_tangent) {
            float tw[3];
            memcpy(tw, node->world_tangent, sizeof tw);
            float tl[3] = {dot3(tw, t), dot3(tw, b), dot3(tw, n)};
            float along = dot3(tl, z);
            for (int c = 0; c < 3; ++c)
                x[c] = tl[c] - along * z[c];
            tangent_ok = normalize_or_fail(x);
        }
        if (!tangent_ok)
            any_perpendicular(z, x);
        float y[3];
        cross3(z, x, y);
        if (has_tangent && node->rotation != 0.0f) {
            float angle = 6.28318530718f * node->rotation * side;
            float c = cosf(angle), s = sinf(angle);
            float xr[3];
            for (int i = 0; i < 3; ++i)
                xr[i] = c * x[i] + s * y[i];
            memcpy(x, xr, sizeof x);
            cross3(z, x, y);
        }
        memcpy(node->frame, x, sizeof x);
        memcpy(node->frame + 3, y, sizeof y);
        memcpy(node->frame + 6, z, sizeof z);
        if (mirrored && node->opaque)
            /* Seen from below, an opaque node mirrors its directions
             * through the surface (material.c, flip_for: z negated) before
             * it turns them, and sees the surface from its viewer's side:
             * its normal there is the mirror image of the viewer-side
             * normal -z_front, (-x, -y, z) of z_front; the tangent's sign
             * does not matter to the lobe, so the whole frame takes that
             * half turn about z (a rotation: the frame stays right-handed). */
            for (int r = 0; r < 3; ++r) {
                node->frame[3 * r] = -node->frame[3 * r];
                node->frame[3 * r + 1] = -node->frame[3 * r + 1];
            }
        node->framed = 1;
        if (node->shadow_model) {
            /* The bump shadowing's reference normal, into the node's frame,
             * where its diffuse lobe now reads it. */
            sunlit__material_to_node(node, node->shadow_ng, node->shadow_ng);
        }
    }
}

/* ---- Filter Glossy ---------------------------------------------------------- */

static int has_ggx_alpha(const sunlit__material *m)
{
    return m->kind == SUNLIT__MAT_CONDUCTOR || m->kind == SUNLIT__MAT_DIELECTRIC ||
           m->kind == SUNLIT__MAT_COAT;
}

/* The GGX alphas along the node frame's x and y (material.h: aspect). */
static void axis_alphas(const sunlit__material *m, float *ax, float *ay)
{
    *ax = m->alpha / m->aspect;
    *ay = m->alpha * m->aspect;
}

/* Whether m or a node below it has a GGX lobe with an alpha under
 * alpha_min (a delta lobe's is 0). */
static int needs_blur(const sunlit__material *m, float alpha_min)
{
    if (!m)
        return 0;
    if (has_ggx_alpha(m)) {
        float ax, ay;
        axis_alphas(m, &ax, &ay);
        if (ax < alpha_min || ay < alpha_min)
            return 1;
    }
    return needs_blur(m->base, alpha_min) || needs_blur(m->second, alpha_min);
}

static int in_storage(const sunlit__material *m, const sunlit__bsdf_storage *st)
{
    return m >= st->nodes && m < st->nodes + SUNLIT__MAX_BOUND_NODES;
}

static const sunlit__material *blur_node(const sunlit__material *m, float alpha_min,
                                         sunlit__bsdf_storage *st)
{
    if (!needs_blur(m, alpha_min))
        return m;
    sunlit__material *c;
    if (in_storage(m, st)) {
        c = (sunlit__material *)m; /* this hit's own copy: changed in place */
    } else {
        if (st->used >= SUNLIT__MAX_BOUND_NODES)
            return m; /* no room: this hit keeps the lobe as it is */
        c = &st->nodes[st->used++];
        *c = *m;
    }
    if (has_ggx_alpha(c) && c->aspect == 1.0f) {
        c->alpha = fmaxf(c->alpha, alpha_min);
    } else if (has_ggx_alpha(c)) {
        /* Cycles' bsdf_blur: alpha_x = max(alpha_x, r), alpha_y the same. */
        float ax, ay;
        axis_alphas(c, &ax, &ay);
        ax = fmaxf(ax, alpha_min);
        ay = fmaxf(ay, alpha_min);
        c->alpha = sqrtf(ax * ay);
        c->aspect = sqrtf(ay / ax);
        /* A coat's albedo table stays its own roughness's, as Cycles blurs
         * closures after their layering weights are set. */
    }
    c->base = blur_node(c->base, alpha_min, st);
    c->second = blur_node(c->second, alpha_min, st);
    return c;
}

const sunlit__material *sunlit__material_blur(const sunlit__material *m, float alpha_min,
                                              sunlit__bsdf_storage *storage)
{
    if (!(alpha_min >= MIN_ROUGH_ALPHA))
        return m;
    return blur_node(m, fminf(alpha_min, 1.0f), storage);
}
