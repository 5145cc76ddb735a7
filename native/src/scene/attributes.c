/*
 * attributes.c — what a material's shading program reads at a hit
 * (scene.h, sunlit__scene_shading_point): the hit's frame, the default UV
 * map, object and generated coordinates, and the mesh's named attributes
 * interpolated on the triangle, tangents brought to the world frame.
 */
#include "scene_internal.h"

#include <math.h>
#include <string.h>

static inline float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void normalise3(float v[3])
{
    float l = sqrtf(dot3(v, v));
    if (l > 0.0f && isfinite(l))
        for (int k = 0; k < 3; ++k)
            v[k] /= l;
}

static inline void xform_direction(const float m[12], const float d[3], float out[3])
{
    for (int r = 0; r < 3; ++r)
        out[r] = m[4 * r] * d[0] + m[4 * r + 1] * d[1] + m[4 * r + 2] * d[2];
}

/* The three corners' values of a per-vertex or per-corner array. */
static void corners(const float *data, sunlit_attribute_mode mode, int components,
                    const uint32_t idx[3], uint32_t tri, const float *c[3])
{
    for (int k = 0; k < 3; ++k)
        c[k] = mode == SUNLIT_ATTRIBUTE_PER_VERTEX
                   ? data + (size_t)components * idx[k]
                   : data + (size_t)components * (3 * (size_t)tri + (size_t)k);
}

static void interpolate(const float *data, sunlit_attribute_mode mode, int components,
                        const sunlit__hit *hit, float out[4])
{
    const scene_mesh_data *d = hit->mesh_data;
    const uint32_t *idx = d->indices + 3 * (size_t)hit->triangle;
    const float *c[3];
    corners(data, mode, components, idx, hit->triangle, c);
    float u = hit->barycentric[0], v = hit->barycentric[1], w = 1.0f - u - v;
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    for (int k = 0; k < components; ++k)
        out[k] = w * c[0][k] + u * c[1][k] + v * c[2][k];
}

static const scene_attribute *find(const scene_mesh_data *d, uint32_t hash, int kind)
{
    for (int k = 0; k < d->attribute_count; ++k)
        if (d->attributes[k].hash == hash && d->attributes[k].kind == kind)
            return &d->attributes[k];
    return NULL;
}

/* The UV corners of map `hash` on the hit's triangle (the default map for
 * 0, or a generic attribute of that name); 0 when there is none. */
static int uv_corners(const sunlit__hit *hit, uint32_t hash, float uv[3][2])
{
    const scene_mesh_data *d = hit->mesh_data;
    const uint32_t *idx = d->indices + 3 * (size_t)hit->triangle;
    const float *c[3];
    const scene_attribute *a = find(d, hash, SUNLIT_MESH_ATTRIBUTE_GENERIC);
    if (a && a->components >= 2)
        corners(a->data, a->mode, a->components, idx, hit->triangle, c);
    else if (hash == 0 && d->uv_mode != SUNLIT_ATTRIBUTE_NONE)
        corners(d->uvs, d->uv_mode, 2, idx, hit->triangle, c);
    else
        return 0;
    for (int k = 0; k < 3; ++k) {
        uv[k][0] = c[k][0];
        uv[k][1] = c[k][1];
    }
    return 1;
}

/* A per-face tangent from the UV map's derivatives, dP/du (object frame),
 * and the bitangent's sign: for meshes given without MikkTSpace tangents
 * (the standard derivation, e.g. Lengyel, "Mathematics for 3D Game
 * Programming and Computer Graphics", 3rd ed., 7.8.3). */
static int face_tangent(const sunlit__hit *hit, uint32_t hash, float t[4])
{
    float uv[3][2];
    if (!uv_corners(hit, hash, uv))
        return 0;
    const scene_mesh_data *d = hit->mesh_data;
    const uint32_t *idx = d->indices + 3 * (size_t)hit->triangle;
    const float *p0 = d->positions + 3 * (size_t)idx[0];
    const float *p1 = d->positions + 3 * (size_t)idx[1];
    const float *p2 = d->positions + 3 * (size_t)idx[2];
    float e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
        e1[k] = p1[k] - p0[k];
        e2[k] = p2[k] - p0[k];
    }
    float du1 = uv[1][0] - uv[0][0], dv1 = uv[1][1] - uv[0][1];
    float du2 = uv[2][0] - uv[0][0], dv2 = uv[2][1] - uv[0][1];
    float det = du1 * dv2 - du2 * dv1;
    if (!(fabsf(det) > 0.0f))
        return 0;
    float tangent[3], bitangent[3];
    for (int k = 0; k < 3; ++k) {
        tangent[k] = (e1[k] * dv2 - e2[k] * dv1) / det;
        bitangent[k] = (e2[k] * du1 - e1[k] * du2) / det;
    }
    float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                  e1[0] * e2[1] - e1[1] * e2[0]};
    float nxt[3] = {n[1] * tangent[2] - n[2] * tangent[1], n[2] * tangent[0] - n[0] * tangent[2],
                    n[0] * tangent[1] - n[1] * tangent[0]};
    memcpy(t, tangent, 3 * sizeof(float));
    t[3] = dot3(nxt, bitangent) < 0.0f ? -1.0f : 1.0f;
    return 1;
}

/* The hit moved by its barycentric step `shift` (1: along u, 2: along v):
 * the position and default UVs there; the rest is the hit's. */
static void shifted(const sunlit__hit *hit, int shift, sunlit__hit *out)
{
    *out = *hit;
    if (shift == 1)
        out->barycentric[0] += hit->barycentric_step[0];
    else if (shift == 2)
        out->barycentric[1] += hit->barycentric_step[1];
    else
        return;
    const scene_mesh_data *d = hit->mesh_data;
    float p[4];
    interpolate(d->positions, SUNLIT_ATTRIBUTE_PER_VERTEX, 3, out, p);
    const float *m = hit->instance->to_world;
    for (int r = 0; r < 3; ++r)
        out->position[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] +
                           m[4 * r + 3];
    if (d->uv_mode != SUNLIT_ATTRIBUTE_NONE) {
        float uv[4];
        interpolate(d->uvs, d->uv_mode, 2, out, uv);
        out->uv[0] = uv[0];
        out->uv[1] = uv[1];
    }
}

static void object_coordinates(const sunlit__hit *hit, float object[3], float generated[3])
{
    const scene_mesh_data *d = hit->mesh_data;
    float p[4];
    interpolate(d->positions, SUNLIT_ATTRIBUTE_PER_VERTEX, 3, hit, p);
    for (int k = 0; k < 3; ++k) {
        object[k] = p[k];
        generated[k] = (p[k] - d->texspace_location[k]) * d->texspace_scale[k] + 0.5f;
    }
}

static void read_shifted_input(const void *context, int which, int shift, float out[4])
{
    sunlit__hit h;
    shifted(context, shift, &h);
    float object[3], generated[3];
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    switch (which) {
    case SUNLIT_INPUT_POSITION:
        memcpy(out, h.position, 3 * sizeof(float));
        return;
    case SUNLIT_INPUT_UV:
        out[0] = h.uv[0];
        out[1] = h.uv[1];
        return;
    case SUNLIT_INPUT_OBJECT:
    case SUNLIT_INPUT_GENERATED:
        object_coordinates(&h, object, generated);
        memcpy(out, which == SUNLIT_INPUT_OBJECT ? object : generated, 3 * sizeof(float));
        return;
    default: {
        /* Normals, the view and the face's side: the hit's own (Cycles
         * shifts only the position for a bump's samples). */
        sunlit__shading_point sp;
        float direction[3] = {-h.shading_normal[0], -h.shading_normal[1],
                              -h.shading_normal[2]};
        sunlit__scene_shading_point(&h, direction, 0.0f, SUNLIT__NEEDS_OBJECT_NORMAL, &sp);
        const float *v = which == SUNLIT_INPUT_NORMAL             ? sp.normal
                         : which == SUNLIT_INPUT_GEOMETRIC_NORMAL ? sp.geometric_normal
                         : which == SUNLIT_INPUT_OBJECT_NORMAL    ? sp.object_normal
                                                                  : sp.incoming;
        memcpy(out, v, 3 * sizeof(float));
    }
    }
}

static int read_attribute(const void *context, uint32_t hash, int kind, int shift,
                          float out[4])
{
    sunlit__hit moved;
    const sunlit__hit *hit = context;
    if (shift) {
        shifted(hit, shift, &moved);
        hit = &moved;
    }
    const scene_mesh_data *d = hit->mesh_data;
    out[0] = out[1] = out[2] = out[3] = 0.0f;
    if (kind == 0) {
        const scene_attribute *a = find(d, hash, SUNLIT_MESH_ATTRIBUTE_GENERIC);
        if (a) {
            interpolate(a->data, a->mode, a->components, hit, out);
            return 1;
        }
        if (hash == 0) { /* the default UV map */
            out[0] = hit->uv[0];
            out[1] = hit->uv[1];
            return d->uv_mode != SUNLIT_ATTRIBUTE_NONE;
        }
        return 0;
    }
    float t[4];
    const scene_attribute *a = find(d, hash, SUNLIT_MESH_ATTRIBUTE_TANGENT);
    if (a)
        interpolate(a->data, a->mode, 4, hit, t);
    else if (!face_tangent(hit, hash, t))
        return 0;
    /* A tangent lies in the surface: it transforms as a direction. Made
     * orthogonal to the shading normal (the interpolation of per-corner
     * tangents leaves it slightly off). */
    float w[3];
    xform_direction(hit->instance->to_world, t, w);
    const float *n = hit->shading_normal;
    float along = dot3(w, n);
    for (int k = 0; k < 3; ++k)
        w[k] -= along * n[k];
    normalise3(w);
    /* A mirroring instance flips the bitangent's handedness. */
    const float *m = hit->instance->to_world;
    float det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                m[2] * (m[4] * m[9] - m[5] * m[8]);
    out[0] = w[0];
    out[1] = w[1];
    out[2] = w[2];
    out[3] = (t[3] < 0.0f) != (det < 0.0f) ? -1.0f : 1.0f;
    return 1;
}

void sunlit__scene_shading_point(sunlit__hit *hit, const float direction[3], float footprint,
                                 int needs, sunlit__shading_point *sp)
{
    const scene_mesh_data *d = hit->mesh_data;
    const scene_instance *in = hit->instance;
    memcpy(sp->position, hit->position, sizeof sp->position);
    float side = dot3(direction, hit->geometric_normal) > 0.0f ? -1.0f : 1.0f;
    sp->backfacing = side < 0.0f;
    for (int k = 0; k < 3; ++k) {
        sp->normal[k] = side * hit->shading_normal[k];
        sp->geometric_normal[k] = side * hit->geometric_normal[k];
        sp->incoming[k] = -direction[k];
    }
    sp->uv[0] = hit->uv[0];
    sp->uv[1] = hit->uv[1];
    const uint32_t *idx = d->indices + 3 * (size_t)hit->triangle;
    float u = hit->barycentric[0], v = hit->barycentric[1], w = 1.0f - u - v;
    memset(sp->object_position, 0, sizeof sp->object_position);
    memset(sp->generated, 0, sizeof sp->generated);
    memset(sp->object_normal, 0, sizeof sp->object_normal);
    memset(sp->dP, 0, sizeof sp->dP);
    hit->barycentric_step[0] = hit->barycentric_step[1] = 0.0f;
    for (int k = 0; (needs & SUNLIT__NEEDS_OBJECT) && k < 3; ++k) {
        float p = w * d->positions[3 * (size_t)idx[0] + k] +
                  u * d->positions[3 * (size_t)idx[1] + k] +
                  v * d->positions[3 * (size_t)idx[2] + k];
        sp->object_position[k] = p;
        sp->generated[k] = (p - d->texspace_location[k]) * d->texspace_scale[k] + 0.5f;
    }
    if (!(needs & SUNLIT__NEEDS_OBJECT_NORMAL)) {
        /* not read */
    } else if (d->normal_mode != SUNLIT_ATTRIBUTE_NONE) {
        float n[4];
        interpolate(d->normals, d->normal_mode, 3, hit, n);
        memcpy(sp->object_normal, n, sizeof sp->object_normal);
    } else {
        const float *p0 = d->positions + 3 * (size_t)idx[0];
        const float *p1 = d->positions + 3 * (size_t)idx[1];
        const float *p2 = d->positions + 3 * (size_t)idx[2];
        float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        sp->object_normal[0] = e1[1] * e2[2] - e1[2] * e2[1];
        sp->object_normal[1] = e1[2] * e2[0] - e1[0] * e2[2];
        sp->object_normal[2] = e1[0] * e2[1] - e1[1] * e2[0];
    }
    normalise3(sp->object_normal);
    for (int k = 0; k < 3; ++k)
        sp->object_normal[k] *= side;
    memcpy(sp->object_normal_to_world, in->normal_matrix, sizeof sp->object_normal_to_world);
    /* The two surface offsets: `footprint` along each of the triangle's
     * edges from its first corner, as barycentric steps (the tracer passes
     * the ray's footprint times the program's bump filter width). */
    float e[2][3];
    for (int k = 0; (needs & SUNLIT__NEEDS_OFFSETS) && k < 3; ++k) {
        float a = d->positions[3 * (size_t)idx[0] + k];
        e[0][k] = d->positions[3 * (size_t)idx[1] + k] - a;
        e[1][k] = d->positions[3 * (size_t)idx[2] + k] - a;
    }
    for (int j = 0; (needs & SUNLIT__NEEDS_OFFSETS) && j < 2; ++j) {
        float world[3];
        xform_direction(in->to_world, e[j], world);
        float length = sqrtf(dot3(world, world));
        float step = footprint > 0.0f && length > 0.0f ? footprint / length : 0.0f;
        hit->barycentric_step[j] = step;
        for (int k = 0; k < 3; ++k)
            sp->dP[j][k] = step * world[k];
    }
    sp->read_attribute = read_attribute;
    sp->read_shifted_input = read_shifted_input;
    sp->attribute_context = hit;
}
