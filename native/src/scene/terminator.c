/*
 * terminator.c — the shadow terminator of smooth-shaded low-poly meshes
 * (scene.h; docs/rendering.md, "Where shadow rays start"): Cycles' two
 * per-object remedies, the geometry offset (shadow rays start on a smooth
 * surface lifted off the flat triangle) and the shading offset (the cosine
 * of diffuse-like reflection shifted towards the light).
 *
 * The artefact. A smooth-shaded triangle's interpolated normal faces the
 * light where the flat triangle itself is already turned away from it or
 * shadowed by its neighbours, so the shadow ray from the flat surface is
 * blocked while the shading says "lit": a staircase along the terminator,
 * one step per triangle.
 *
 * Geometry offset: Hanika, "Hacking the Shadow Terminator", Ray Tracing
 * Gems II (2021), ch. 4. The shadow ray's origin is moved from the flat
 * triangle to a curved surface through its three vertices whose tangent
 * planes there are the vertex normals' planes, approximated by the
 * quadratic patch of the normals' differences (sec. 4.3) and bounded by the
 * vertices' tangent planes (the "local linear envelope", sec. 4.4) so it
 * never leaves the triangle's neighbourhood. Only rays at grazing angles
 * are moved (the blend of Cycles' shadow_ray_offset, light/sample.h):
 * with the cut-off c (Blender's Geometry Offset, default 0.1), the fraction
 * of the lift applied is
 *     cos_s < c:  clamp(2 - (cos_g + cos_s) / c, 0, 1)
 *     otherwise:  clamp(1 - cos_g / c, 0, 1)
 * with cos_s = |N_s . L| against the interpolated normal and cos_g = N_g . L
 * against the face normal on the light's side of N_s.
 *
 * Shading offset: Cycles' shift_cos_in (closure/bsdf.h, after appleseed,
 * Beaune 2019): a reflected direction at angle theta from the shading
 * normal has its cosine replaced by cos(m theta) (0 past pi / (2 m)), with
 * m = 1 / (1 - s / 2) for Blender's Shading Offset s in [0, 1] (Cycles'
 * object.cpp): m = 1 leaves the BSDF alone, m = 2 (s = 1) darkens the
 * surface to black at 45 degrees from the normal.
 */
#include "scene_internal.h"

#include <math.h>

static inline float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void sub3(const float a[3], const float b[3], float out[3])
{
    for (int k = 0; k < 3; ++k)
        out[k] = a[k] - b[k];
}

/* How far the other two vertices stand on vertex i's side `sign` of its
 * tangent plane (0 when neither does): the height the envelope of vertex i
 * is raised by, so that it lies above the whole triangle. */
static float vertex_plane_rise(const float v[3][3], const float n[3][3], int i, float sign)
{
    float rise = 0.0f;
    for (int j = 0; j < 3; ++j) {
        if (j == i)
            continue;
        float d[3];
        sub3(v[j], v[i], d);
        rise = fmaxf(rise, sign * dot3(d, n[i]));
    }
    return rise;
}

void sunlit__smooth_surface_lift(const float v[3][3], const float n[3][3], float b1, float b2,
                                 int towards_normals, float out[3])
{
    out[0] = out[1] = out[2] = 0.0f;
    const float w[3] = {1.0f - b1 - b2, b1, b2};
    float p[3], ni[3];
    for (int k = 0; k < 3; ++k) {
        p[k] = w[0] * v[0][k] + w[1] * v[1][k] + w[2] * v[2][k];
        /* Not normalised, as in Cycles: inside the triangle the
         * interpolation of unit normals is at most 1 long, which keeps the
         * lift within the envelope's height. */
        ni[k] = w[0] * n[0][k] + w[1] * n[1][k] + w[2] * n[2][k];
    }

    /* The quadratic patch (Hanika 2021, eq. 4.3): along each edge the
     * height of a curve with the end points' normals is the product of the
     * barycentrics times the normals' difference projected on the edge. */
    float dn20[3], dn21[3], dn10[3], e02[3], e12[3], e01[3];
    sub3(n[2], n[0], dn20);
    sub3(n[2], n[1], dn21);
    sub3(n[1], n[0], dn10);
    sub3(v[0], v[2], e02);
    sub3(v[1], v[2], e12);
    sub3(v[1], v[0], e01);
    float a = dot3(dn20, e02), b = dot3(dn21, e12), c = dot3(dn10, e01);
    float patch = a * w[0] * (w[0] - 1.0f) + (a + b + c) * w[0] * w[1] +
                  b * w[1] * (w[1] - 1.0f);

    /* The envelope (Hanika 2021, sec. 4.4): each vertex's tangent plane,
     * raised until the triangle lies under it; the lowest of the three
     * above p bounds the lift, on the side of the normals or against it. */
    float sign = towards_normals ? 1.0f : -1.0f;
    float envelope = INFINITY;
    for (int i = 0; i < 3; ++i) {
        float d[3];
        sub3(v[i], p, d);
        float height = fmaxf(sign * dot3(d, n[i]) + vertex_plane_rise(v, n, i, sign), 0.0f);
        envelope = fminf(envelope, height);
    }
    float h = towards_normals ? fmaxf(envelope, 0.5f * patch)
                              : fminf(-envelope, 0.5f * patch);
    if (!isfinite(h))
        return;
    for (int k = 0; k < 3; ++k)
        out[k] = ni[k] * h;
    if (!(isfinite(out[0]) && isfinite(out[1]) && isfinite(out[2])))
        out[0] = out[1] = out[2] = 0.0f;
}

float sunlit__terminator_blend(float cos_shading, float cos_geometric, float cutoff)
{
    if (!(cutoff > 0.0f))
        return 0.0f;
    float x = cos_shading < cutoff ? 2.0f - (cos_geometric + cos_shading) / cutoff
                                   : 1.0f - cos_geometric / cutoff;
    return x > 0.0f ? (x < 1.0f ? x : 1.0f) : 0.0f; /* NaN: no lift */
}

static inline void xform_vector(const float m[12], const float d[3], float out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * d[0] + m[4 * r + 1] * d[1] + m[4 * r + 2] * d[2];
}

static inline void xform_normal(const float m[9], const float n[3], float out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[3 * r] * n[0] + m[3 * r + 1] * n[1] + m[3 * r + 2] * n[2];
}

/* The world-space lift of `hit`'s shadow ray origin for unit direction wi,
 * or 0 0 0: no vertex normals, no geometry offset, a ray not grazing
 * enough, or normals too broken to say (zero, which the scene keeps for a
 * zero input). */
static int shadow_lift(const sunlit__hit *hit, const float wi[3], float lift[3])
{
    const scene_instance *in = hit->instance;
    const scene_mesh_data *d = hit->mesh_data;
    if (!in || !d || !(hit->terminator_offset > 0.0f))
        return 0;
    const uint32_t *idx = d->indices + 3 * (size_t)hit->triangle;
    float v[3][3], n[3][3];
    for (int i = 0; i < 3; ++i) {
        const float *pi = d->positions + 3 * (size_t)idx[i];
        const float *ni = d->normal_mode == SUNLIT_ATTRIBUTE_PER_VERTEX
                              ? d->normals + 3 * (size_t)idx[i]
                              : d->normals + 9 * (size_t)hit->triangle + 3 * (size_t)i;
        for (int k = 0; k < 3; ++k) {
            v[i][k] = pi[k];
            n[i][k] = ni[k];
        }
        if (!(dot3(n[i], n[i]) > 0.5f)) /* a zero normal (unit otherwise) */
            return 0;
    }
    const float b1 = hit->barycentric[0], b2 = hit->barycentric[1], b0 = 1.0f - b1 - b2;
    float ns_obj[3], ng_obj[3], e1[3], e2[3], ns[3];
    for (int k = 0; k < 3; ++k)
        ns_obj[k] = b0 * n[0][k] + b1 * n[1][k] + b2 * n[2][k];
    sub3(v[1], v[0], e1);
    sub3(v[2], v[0], e2);
    ng_obj[0] = e1[1] * e2[2] - e1[2] * e2[1];
    ng_obj[1] = e1[2] * e2[0] - e1[0] * e2[2];
    ng_obj[2] = e1[0] * e2[1] - e1[1] * e2[0];

    /* The cosines in the world, against the interpolated normal (unit) and
     * the face normal on the side of the light the shading sees. */
    xform_normal(in->normal_matrix, ns_obj, ns);
    float len = sqrtf(dot3(ns, ns));
    if (!(len > 0.0f) || !isfinite(len))
        return 0;
    float cos_s = dot3(ns, wi) / len;
    float light_side = cos_s < 0.0f ? -1.0f : 1.0f;
    float cos_g = light_side * dot3(hit->geometric_normal, wi);
    float amount = sunlit__terminator_blend(fabsf(cos_s), cos_g, hit->terminator_offset);
    if (!(amount > 0.0f))
        return 0;

    /* Lift towards the normals when the light is on their side of the
     * face, else lower against them (Cycles' "flipped normals" case); the
     * sign of ns . ng does not change under the instance's transform (its
     * normal matrix is the inverse transpose of the one that carries
     * vectors). */
    int towards = (light_side * dot3(ns_obj, ng_obj)) > 0.0f;
    float lift_obj[3];
    sunlit__smooth_surface_lift((const float(*)[3])v, (const float(*)[3])n, b1, b2, towards,
                                lift_obj);
    for (int k = 0; k < 3; ++k)
        lift_obj[k] *= amount;
    xform_vector(in->to_world, lift_obj, lift);
    return isfinite(lift[0]) && isfinite(lift[1]) && isfinite(lift[2]);
}

void sunlit__shadow_ray_origin(const sunlit__hit *hit, const float wi[3], float out[3])
{
    float lift[3], p[3];
    if (shadow_lift(hit, wi, lift)) {
        for (int k = 0; k < 3; ++k)
            p[k] = hit->position[k] + lift[k];
        sunlit__offset_ray_origin(p, hit->geometric_normal, wi, out);
        return;
    }
    sunlit__offset_ray_origin(hit->position, hit->geometric_normal, wi, out);
}

float sunlit__shading_offset_factor(float cos_in, float multiplier)
{
    if (!(multiplier > 1.0f) || isinf(multiplier))
        return 1.0f;
    if (!(cos_in > 0.0f))
        return 0.0f;
    if (cos_in > 1.0f)
        cos_in = 1.0f;
    float shifted = cosf(acosf(cos_in) * multiplier);
    return shifted > 0.0f ? shifted / cos_in : 0.0f;
}
