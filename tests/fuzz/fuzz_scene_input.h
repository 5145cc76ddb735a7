/*
 * fuzz_scene_input.h — what the scene fuzz targets (fuzz_scene.c,
 * fuzz_scene_update.c) share: the input read as numbers from a table of
 * extremes, a transform, a mesh, and the tiny render whose passes must be
 * finite. The order in which bytes are read is part of each target's input
 * format (the committed seeds depend on it): append, never reorder.
 */
#ifndef SUNLIT_FUZZ_SCENE_INPUT_H
#define SUNLIT_FUZZ_SCENE_INPUT_H

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <sunlit.h>

typedef struct reader {
    const uint8_t *data;
    size_t size, at;
} reader;

static inline uint8_t next_byte(reader *r)
{
    return r->at < r->size ? r->data[r->at++] : 0;
}

static inline float next_raw_float(reader *r)
{
    uint8_t b[4];
    for (int k = 0; k < 4; ++k)
        b[k] = next_byte(r);
    float f;
    memcpy(&f, b, sizeof f);
    return f;
}

/* A number: one byte picks a value of the table of extremes, a small
 * ordinary value, or a raw float that follows. */
static inline double next_number(reader *r)
{
    static const double extremes[] = {0.0,     -0.0,    1.0,    -1.0,     0.5,      2.0,
                                      1e-300,  DBL_MIN, 1e-45,  1e-13,    1e-6,     1e-3,
                                      1e4,     1e6,     1e18,   1e20,     1e30,     1e38,
                                      FLT_MAX, 1e300,   DBL_MAX, -1e30,   -DBL_MAX, INFINITY,
                                      -INFINITY, NAN,   89.999, 90.0,     179.99,   180.0,
                                      1.000001, 0.999999};
    const int n = (int)(sizeof extremes / sizeof *extremes);
    uint8_t b = next_byte(r);
    if (b < 2 * n)
        return extremes[b % n];
    if (b < 224)
        return (b - 2 * n) / 16.0; /* 0 .. 10, in sixteenths */
    return next_raw_float(r);
}

static inline void trap_unless_finite(const float *v, size_t count, int nonnegative)
{
    for (size_t i = 0; i < count; ++i)
        if (!isfinite(v[i]) || (nonnegative && v[i] < 0.0f))
            __builtin_trap();
}

/* A status other than OK must come with a message. */
static inline void trap_unless_clean(sunlit_status s)
{
    if (s != SUNLIT_OK && sunlit_last_error()[0] == '\0')
        __builtin_trap();
}

static inline void transform(reader *r, double m[16])
{
    static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    memcpy(m, identity, sizeof identity);
    /* Up to 4 elements replaced (translations most often). */
    int changes = next_byte(r) % 5;
    for (int k = 0; k < changes; ++k)
        m[next_byte(r) % 16] = next_number(r);
}

/* A mesh read from the input: up to 16 vertices and 8 triangles, indices
 * sometimes past the end, normals and UVs none, per vertex or per corner,
 * per-triangle material indices up to 4. p points into the arrays. */
typedef struct mesh_input {
    float positions[16 * 3], normals[8 * 9], uvs[8 * 6];
    uint32_t indices[8 * 3], materials[8];
    sunlit_mesh_params p;
} mesh_input;

static inline void read_mesh(reader *r, mesh_input *m)
{
    sunlit_mesh_params *p = &m->p;
    sunlit_mesh_params_init(p);
    p->vertex_count = 1 + next_byte(r) % 16;
    p->triangle_count = 1 + next_byte(r) % 8;
    for (int i = 0; i < p->vertex_count * 3; ++i)
        m->positions[i] = (float)next_number(r);
    for (int i = 0; i < p->triangle_count * 3; ++i)
        m->indices[i] = next_byte(r) % (uint32_t)(p->vertex_count + 1); /* sometimes past the end */
    p->positions = m->positions;
    p->indices = m->indices;
    p->normal_mode = (sunlit_attribute_mode)(next_byte(r) % 3);
    if (p->normal_mode != SUNLIT_ATTRIBUTE_NONE) {
        int64_t count = p->normal_mode == SUNLIT_ATTRIBUTE_PER_VERTEX ? p->vertex_count * 3
                                                                      : p->triangle_count * 9;
        for (int64_t i = 0; i < count; ++i)
            m->normals[i] = (float)next_number(r);
        p->normals = m->normals;
    }
    p->uv_mode = (sunlit_attribute_mode)(next_byte(r) % 3);
    if (p->uv_mode != SUNLIT_ATTRIBUTE_NONE) {
        int64_t count = p->uv_mode == SUNLIT_ATTRIBUTE_PER_VERTEX ? p->vertex_count * 2
                                                                  : p->triangle_count * 6;
        for (int64_t i = 0; i < count; ++i)
            m->uvs[i] = (float)next_number(r);
        p->uvs = m->uvs;
    }
    if (next_byte(r) & 1) {
        for (int i = 0; i < p->triangle_count; ++i)
            m->materials[i] = next_byte(r) % 5; /* the list has up to 3 */
        p->material_indices = m->materials;
    }
}

/* A material's fields after its type: a byte of flags, then the values
 * it selects (colour, tint, roughness, ior, complex index, Schlick, mix
 * weight, emission). */
static inline void read_material_fields(reader *r, sunlit_material_params *p)
{
    uint8_t fields = next_byte(r);
    if (fields & 1)
        for (int c = 0; c < 3; ++c)
            p->color_rgb[c] = next_number(r);
    if (fields & 2)
        for (int c = 0; c < 3; ++c)
            p->tint_rgb[c] = next_number(r);
    if (fields & 4)
        p->roughness = next_number(r);
    if (fields & 8)
        p->ior = next_number(r);
    if (fields & 16)
        for (int c = 0; c < 3; ++c) {
            p->ior_n[c] = next_number(r);
            p->ior_k[c] = next_number(r);
        }
    if (fields & 32)
        p->fresnel_schlick = next_byte(r) % 3;
    if (fields & 64)
        p->mix_weight = next_number(r);
    if (fields & 128)
        for (int c = 0; c < 3; ++c)
            p->emission_rgb[c] = next_number(r);
}

/* A lamp: its kind (5: not one), transform, colour, power, then a byte of
 * flags for the fields it selects and the camera visibility. */
static inline void read_lamp(reader *r, sunlit_lamp_params *p)
{
    sunlit_lamp_params_init(p);
    p->type = (sunlit_lamp_type)(next_byte(r) % 6); /* 5: not a kind */
    transform(r, p->lamp_to_world);
    for (int c = 0; c < 3; ++c)
        p->color_rgb[c] = next_number(r);
    p->power = next_number(r);
    uint8_t fields = next_byte(r);
    if (fields & 1)
        p->radius = next_number(r);
    if (fields & 2)
        p->spot_size_deg = next_number(r);
    if (fields & 4)
        p->spot_blend = next_number(r);
    if (fields & 8) {
        p->size_x = next_number(r);
        p->size_y = next_number(r);
    }
    if (fields & 16)
        p->angle_deg = next_number(r);
    p->visible_to_camera = (fields >> 5) % 3;
}

/* A camera (both types and one past them, every field) and render
 * parameters (bounces, roulette, seed, filter, border) from the input; the
 * scene rendered at 4 x 4, 1 sample; every value of the combined and
 * variance passes finite and >= 0, of albedo and normal finite, every
 * refusal with a message (traps otherwise). */
static inline void render_and_check(reader *r, sunlit_scene *scene)
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    camera.type = (sunlit_camera_type)(next_byte(r) % 3); /* 2: not a type */
    /* Back from the origin along +Z (looking down -Z at it), then wild. */
    camera.camera_to_world[11] = 3.0;
    transform(r, camera.camera_to_world);
    uint8_t fields = next_byte(r);
    if (fields & 1)
        camera.focal_length_mm = next_number(r);
    if (fields & 2)
        camera.sensor_width_mm = next_number(r);
    if (fields & 4) {
        camera.shift_x = next_number(r);
        camera.shift_y = next_number(r);
    }
    if (fields & 8)
        camera.ortho_scale = next_number(r);
    if (fields & 16) {
        camera.clip_start = next_number(r);
        camera.clip_end = next_number(r);
    }
    if (fields & 32) {
        camera.aperture_fstop = next_number(r);
        camera.focus_distance = next_number(r);
    }
    if (fields & 64)
        camera.sensor_fit = (sunlit_sensor_fit)(next_byte(r) % 4);

    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = p.height = 4;
    p.samples = 1;
    p.tile_size = 8;
    p.max_bounces = next_byte(r) % 5;
    p.rr_start_bounce = next_byte(r) % 4;
    p.seed = next_byte(r);
    uint8_t more = next_byte(r);
    if (more & 1)
        p.filter_width_px = next_number(r);
    if (more & 2) {
        p.border_x = next_byte(r) % 6;
        p.border_y = next_byte(r) % 6;
        p.border_width = next_byte(r) % 6;
        p.border_height = next_byte(r) % 6;
    }
    sunlit_render *job = NULL;
    sunlit_status s = sunlit_render_create(scene, &camera, &p, &job);
    trap_unless_clean(s);
    if (s != SUNLIT_OK)
        return;
    s = sunlit_render_run(job);
    trap_unless_clean(s);
    if (s == SUNLIT_OK) {
        float combined[4 * 16], albedo[3 * 16], normal[3 * 16], variance[3 * 16];
        /* A border of width or height 0 is the whole image. */
        int whole = p.border_width == 0 || p.border_height == 0;
        int w = whole ? p.width : p.border_width;
        int h = whole ? p.height : p.border_height;
        size_t n = (size_t)w * h;
        if (sunlit_render_read_pass(job, SUNLIT_PASS_COMBINED, combined, 4, 0, 0) != SUNLIT_OK ||
            sunlit_render_read_pass(job, SUNLIT_PASS_ALBEDO, albedo, 3, 0, 0) != SUNLIT_OK ||
            sunlit_render_read_pass(job, SUNLIT_PASS_NORMAL, normal, 3, 0, 0) != SUNLIT_OK ||
            sunlit_render_read_pass(job, SUNLIT_PASS_VARIANCE, variance, 3, 0, 0) != SUNLIT_OK)
            __builtin_trap(); /* a finished render always reads back */
        trap_unless_finite(combined, 4 * n, 1);
        trap_unless_finite(variance, 3 * n, 1);
        trap_unless_finite(albedo, 3 * n, 0);
        trap_unless_finite(normal, 3 * n, 0);
    }
    sunlit_render_destroy(job);
}

/* One device of one thread for the whole run (still reachable at exit, so
 * not a leak); NULL if it cannot be made. With more threads, which thread
 * takes which tile and how long the render thread waits vary from run to
 * run, and the coverage with them, so the deterministic --ci run would not
 * be. */
static inline sunlit_device *fuzz_scene_device(void)
{
    static sunlit_device *device = NULL;
    if (!device) {
        sunlit_device_params dp;
        sunlit_device_params_init(&dp);
        dp.thread_count = 1;
        if (sunlit_device_create(&dp, &device) != SUNLIT_OK)
            device = NULL;
    }
    return device;
}

#endif
