/*
 * test_shading.c — textures and shading programs (module shading) through
 * the public API:
 *   - texture lookups against hand-computed texels: closest and linear
 *     interpolation, each extension, sRGB decoding after interpolation,
 *     premultiplied alpha, grey images; bad input named;
 *   - the opcodes against their formulas (Blender's Math, Mix blends, colour
 *     models, Map Range, Mapping, Normal Map, Layer Weight);
 *   - end to end: a textured Lambert quad under a uniform sky renders its
 *     texture (radiance = albedo x sky), a cut-out renders the blend its
 *     coverage asks for, and the shadow behind a cut-out sheet of coverage
 *     c keeps 1 - c of a sun's light.
 */
#include "check.h"
#include "render_scene.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double srgb_decode(double v)
{
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

/* A 4 x 2 RGBA float texture, rows from the bottom (Blender's order). */
static sunlit_texture *make_texture(sunlit_texture_colorspace space, sunlit_texture_alpha alpha,
                                    const float *pixels, int width, int height, int channels)
{
    sunlit_texture_params p;
    sunlit_texture_params_init(&p);
    p.width = width;
    p.height = height;
    p.channels = channels;
    p.bits_per_channel = 32;
    p.pixels = pixels;
    p.colorspace = space;
    p.alpha = alpha;
    sunlit_texture *t = NULL;
    CHECK(sunlit_texture_create(&p, &t) == SUNLIT_OK);
    return t;
}

static void test_texture_lookups(void)
{
    /* Texel (x, y) holds red = x / 4, green = y, blue 0.5, alpha 1. */
    float pixels[4 * 2 * 4];
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) {
            float *p = pixels + 4 * (y * 4 + x);
            p[0] = (float)x / 4.0f;
            p[1] = (float)y;
            p[2] = 0.5f;
            p[3] = 1.0f;
        }
    sunlit_texture *t = make_texture(SUNLIT_TEXTURE_LINEAR, SUNLIT_TEXTURE_ALPHA_STRAIGHT, pixels,
                                     4, 2, 4);
    if (!t)
        return;
    double rgba[4];
    /* Closest: the texel whose square holds (u, v); v = 0 is the bottom. */
    CHECK(sunlit_texture_lookup(t, 0.6, 0.2, SUNLIT_INTERPOLATION_CLOSEST, SUNLIT_EXTENSION_REPEAT,
                                rgba) == SUNLIT_OK);
    CHECK_NEAR(rgba[0], 0.5, 1e-6);
    CHECK_NEAR(rgba[1], 0.0, 1e-6);
    CHECK_NEAR(rgba[3], 1.0, 1e-6);
    CHECK(sunlit_texture_lookup(t, 0.6, 0.8, SUNLIT_INTERPOLATION_CLOSEST, SUNLIT_EXTENSION_REPEAT,
                                rgba) == SUNLIT_OK);
    CHECK_NEAR(rgba[1], 1.0, 1e-6);
    /* Linear at the midpoint between texel centres 1 and 2 of the bottom
     * row: red (0.25 + 0.5) / 2. */
    CHECK(sunlit_texture_lookup(t, 0.5, 0.25, SUNLIT_INTERPOLATION_LINEAR,
                                SUNLIT_EXTENSION_REPEAT, rgba) == SUNLIT_OK);
    CHECK_NEAR(rgba[0], 0.375, 1e-5);
    CHECK_NEAR(rgba[1], 0.0, 1e-5);
    /* Linear between the rows' centres: green 0.5. */
    CHECK(sunlit_texture_lookup(t, 0.375, 0.5, SUNLIT_INTERPOLATION_LINEAR,
                                SUNLIT_EXTENSION_REPEAT, rgba) == SUNLIT_OK);
    CHECK_NEAR(rgba[1], 0.5, 1e-5);
    /* Repeat: u + 1 is u. Extend: past the edge, the edge texel. Clip:
     * transparent black. Mirror: u = 1.1 reads u = 0.9. */
    double a[4], b[4];
    CHECK(sunlit_texture_lookup(t, 1.6, 0.2, SUNLIT_INTERPOLATION_CLOSEST,
                                SUNLIT_EXTENSION_REPEAT, a) == SUNLIT_OK);
    CHECK_NEAR(a[0], 0.5, 1e-6);
    CHECK(sunlit_texture_lookup(t, 1.6, 0.2, SUNLIT_INTERPOLATION_CLOSEST,
                                SUNLIT_EXTENSION_EXTEND, a) == SUNLIT_OK);
    CHECK_NEAR(a[0], 0.75, 1e-6);
    CHECK(sunlit_texture_lookup(t, 1.6, 0.2, SUNLIT_INTERPOLATION_CLOSEST, SUNLIT_EXTENSION_CLIP,
                                a) == SUNLIT_OK);
    CHECK_NEAR(a[0] + a[1] + a[2] + a[3], 0.0, 1e-6);
    /* Clip blends the border towards the transparent black outside (Cycles):
     * a quarter texel past the right edge, on a row's centre, reads a
     * quarter of the last texel. */
    CHECK(sunlit_texture_lookup(t, 1.0 + 0.25 / 4.0, 0.25, SUNLIT_INTERPOLATION_LINEAR,
                                SUNLIT_EXTENSION_CLIP, a) == SUNLIT_OK);
    CHECK_NEAR(a[0], 0.25 * 0.75, 1e-6);
    CHECK_NEAR(a[3], 0.25, 1e-6);
        CHECK(sunlit_texture_lookup(t, 1.1, 0.2, SUNLIT_INTERPOLATION_CLOSEST,
                                SUNLIT_EXTENSION_MIRROR, a) == SUNLIT_OK);
    CHECK(sunlit_texture_lookup(t, 0.9, 0.2, SUNLIT_INTERPOLATION_CLOSEST,
                                SUNLIT_EXTENSION_MIRROR, b) == SUNLIT_OK);
    CHECK_NEAR(a[0], b[0], 1e-6);
    /* Cubic keeps a constant channel constant (the B-spline's weights sum
     * to 1) and stays within the texels' range. */
    CHECK(sunlit_texture_lookup(t, 0.43, 0.61, SUNLIT_INTERPOLATION_CUBIC,
                                SUNLIT_EXTENSION_REPEAT, a) == SUNLIT_OK);
    CHECK_NEAR(a[2], 0.5, 1e-5);
    CHECK(a[0] >= 0.0 && a[0] <= 0.75 + 1e-6);
    sunlit_texture_info info;
    sunlit_texture_info_init(&info);
    CHECK(sunlit_texture_get_info(t, &info) == SUNLIT_OK);
    CHECK(info.width == 4 && info.height == 2 && info.channels == 4);
    CHECK(info.bits_per_channel == 32 && info.image_bytes == 4 * 2 * 4 * 4);
    sunlit_texture_destroy(t);

    /* sRGB is decoded after interpolation (Cycles' 8-bit path): the
     * midpoint of encoded 0 and 1 decodes 0.5, not (0 + 1) / 2. */
    const float ramp[2] = {0.0f, 1.0f};
    t = make_texture(SUNLIT_TEXTURE_SRGB, SUNLIT_TEXTURE_ALPHA_STRAIGHT, ramp, 2, 1, 1);
    if (t) {
        CHECK(sunlit_texture_lookup(t, 0.5, 0.5, SUNLIT_INTERPOLATION_LINEAR,
                                    SUNLIT_EXTENSION_EXTEND, a) == SUNLIT_OK);
        CHECK_NEAR(a[0], srgb_decode(0.5), 1e-5);
        CHECK_NEAR(a[1], a[0], 1e-7); /* grey: the one channel in all three */
        CHECK_NEAR(a[3], 1.0, 1e-7);
        sunlit_texture_destroy(t);
    }
    /* Premultiplied alpha is divided out; IGNORE reads alpha 1. */
    const float premultiplied[4] = {0.2f, 0.1f, 0.05f, 0.5f};
    t = make_texture(SUNLIT_TEXTURE_LINEAR, SUNLIT_TEXTURE_ALPHA_PREMULTIPLIED, premultiplied, 1,
                     1, 4);
    if (t) {
        CHECK(sunlit_texture_lookup(t, 0.5, 0.5, SUNLIT_INTERPOLATION_LINEAR,
                                    SUNLIT_EXTENSION_REPEAT, a) == SUNLIT_OK);
        CHECK_NEAR(a[0], 0.4, 1e-6);
        CHECK_NEAR(a[3], 0.5, 1e-6);
        sunlit_texture_destroy(t);
    }
    /* 8-bit pixels stay 8-bit. */
    const unsigned char bytes[3] = {255, 128, 0};
    sunlit_texture_params p;
    sunlit_texture_params_init(&p);
    p.width = 1, p.height = 1, p.channels = 3, p.bits_per_channel = 8, p.pixels = bytes;
    p.colorspace = SUNLIT_TEXTURE_DATA;
    t = NULL;
    CHECK(sunlit_texture_create(&p, &t) == SUNLIT_OK);
    if (t) {
        CHECK(sunlit_texture_lookup(t, 0.5, 0.5, SUNLIT_INTERPOLATION_CLOSEST,
                                    SUNLIT_EXTENSION_REPEAT, a) == SUNLIT_OK);
        CHECK_NEAR(a[1], 128.0 / 255.0, 1e-6);
        sunlit_texture_get_info(t, &info);
        CHECK(info.bits_per_channel == 8 && info.image_bytes == 3);
        sunlit_texture_destroy(t);
    }

    /* Bad input: a missing file is named; a file that is no image too. */
    sunlit_texture_params_init(&p);
    p.path = "/nonexistent/dir/paint_albedo.png";
    t = NULL;
    CHECK(sunlit_texture_create(&p, &t) == SUNLIT_ERROR_IO && !t);
    CHECK(strstr(sunlit_last_error(), "paint_albedo.png") != NULL);
    char path[512];
    snprintf(path, sizeof path, "%s/not_an_image.png", SUNLIT_TEST_OUTPUT_DIR);
    FILE *f = fopen(path, "wb");
    if (f) {
        fputs("this is text, not a PNG\n", f);
        fclose(f);
        p.path = path;
        CHECK(sunlit_texture_create(&p, &t) == SUNLIT_ERROR_FORMAT && !t);
        CHECK(strstr(sunlit_last_error(), "not_an_image.png") != NULL);
    }
    sunlit_texture_params_init(&p);
    p.width = 2, p.height = 2, p.channels = 5, p.bits_per_channel = 32, p.pixels = pixels;
    CHECK(sunlit_texture_create(&p, &t) == SUNLIT_ERROR_INVALID_ARGUMENT);
    int64_t bytes_held = -1;
    CHECK(sunlit_texture_cache_memory(&bytes_held) == SUNLIT_OK && bytes_held >= 0);
}

/* ---- programs ---------------------------------------------------------------- */

static sunlit_shader_op op(int opcode, int mode, int out, int i0, int i1, int i2, int i3)
{
    sunlit_shader_op o;
    sunlit_shader_op_init(&o);
    o.opcode = opcode;
    o.mode = mode;
    o.out = out;
    o.in[0] = i0, o.in[1] = i1, o.in[2] = i2, o.in[3] = i3;
    o.resource = 0;
    return o;
}

static sunlit_shader_op constant(int out, float x, float y, float z, float w)
{
    sunlit_shader_op o = op(SUNLIT_OP_CONSTANT, 0, out, -1, -1, -1, -1);
    o.constant[0] = x, o.constant[1] = y, o.constant[2] = z, o.constant[3] = w;
    return o;
}

/* Run ops on a default shading point; registers into regs[count x 4]. */
static int run(const sunlit_shader_op *ops, int op_count, int registers, double *regs,
               const sunlit_shading_point *point)
{
    sunlit_shader_program p;
    sunlit_shader_program_init(&p);
    p.ops = ops;
    p.op_count = op_count;
    p.register_count = registers;
    sunlit_shader *s = NULL;
    if (sunlit_shader_create(&p, &s) != SUNLIT_OK)
        return 0;
    sunlit_shading_point def;
    sunlit_shading_point_init(&def);
    int ok = sunlit_shader_evaluate(s, point ? point : &def, regs, registers) == SUNLIT_OK;
    sunlit_shader_destroy(s);
    return ok;
}

static double math1(int operation, double a, double b, double c)
{
    sunlit_shader_op ops[4] = {constant(0, (float)a, 0, 0, 0), constant(1, (float)b, 0, 0, 0),
                               constant(2, (float)c, 0, 0, 0),
                               op(SUNLIT_OP_MATH, operation, 3, 0, 1, 2, -1)};
    double regs[16];
    if (!run(ops, 4, 4, regs, NULL))
        return NAN;
    return regs[12];
}

static void test_math(void)
{
    CHECK_NEAR(math1(SUNLIT_MATH_ADD, 1.5, 2.25, 0), 3.75, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_DIVIDE, 1.0, 0.0, 0), 0.0, 0); /* Cycles' safe divide */
    CHECK_NEAR(math1(SUNLIT_MATH_POWER, -2.0, 0.5, 0), 0.0, 0); /* safe_powf */
    CHECK_NEAR(math1(SUNLIT_MATH_POWER, -2.0, 3.0, 0), -8.0, 1e-5);
    CHECK_NEAR(math1(SUNLIT_MATH_LOGARITHM, 8.0, 2.0, 0), 3.0, 1e-5);
    CHECK_NEAR(math1(SUNLIT_MATH_MULTIPLY_ADD, 2.0, 3.0, 4.0), 10.0, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_WRAP, 5.5, 2.0, 1.0), 1.5, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_PINGPONG, 2.5, 2.0, 0), 1.5, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_SNAP, 2.7, 0.5, 0), 2.5, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_COMPARE, 1.0, 1.05, 0.1), 1.0, 0);
    CHECK_NEAR(math1(SUNLIT_MATH_SMOOTH_MIN, 1.0, 1.0, 1.0), 1.0 - 1.0 / 6.0, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_TRUNC, -1.7, 0, 0), -1.0, 0);
    CHECK_NEAR(math1(SUNLIT_MATH_FLOORED_MODULO, -1.0, 3.0, 0), 2.0, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_MODULO, -1.0, 3.0, 0), -1.0, 1e-6);
    CHECK_NEAR(math1(SUNLIT_MATH_ARCSINE, 2.0, 0, 0), RENDER_SCENE_PI / 2, 1e-6); /* clamped */
    CHECK_NEAR(math1(SUNLIT_MATH_DEGREES, RENDER_SCENE_PI, 0, 0), 180.0, 1e-4);
    CHECK_NEAR(math1(SUNLIT_MATH_SIGN, -3.0, 0, 0), -1.0, 0);
}

static void blend_check(int mode, const float a[3], const float b[3], float t,
                        const double expected[3])
{
    sunlit_shader_op ops[4] = {constant(0, t, 0, 0, 0), constant(1, a[0], a[1], a[2], 1),
                               constant(2, b[0], b[1], b[2], 1),
                               op(SUNLIT_OP_MIX_COLOR, mode, 3, 0, 1, 2, -1)};
    ops[3].constant[0] = 1.0f; /* clamp the factor, as MixRGB does */
    double regs[16];
    CHECK(run(ops, 4, 4, regs, NULL));
    for (int k = 0; k < 3; ++k)
        CHECK_NEAR(regs[12 + k], expected[k], 1e-5);
}

static void test_mix_and_colour(void)
{
    const float a[3] = {0.2f, 0.4f, 0.8f}, b[3] = {0.6f, 0.5f, 0.1f};
    const float t = 0.25f;
    double e[3];
    for (int k = 0; k < 3; ++k)
        e[k] = (1 - t) * a[k] + t * b[k];
    blend_check(SUNLIT_BLEND_MIX, a, b, t, e);
    for (int k = 0; k < 3; ++k)
        e[k] = a[k] * ((1 - t) + t * b[k]);
    blend_check(SUNLIT_BLEND_MULTIPLY, a, b, t, e);
    for (int k = 0; k < 3; ++k)
        e[k] = 1 - ((1 - t) + t * (1 - b[k])) * (1 - a[k]);
    blend_check(SUNLIT_BLEND_SCREEN, a, b, t, e);
    for (int k = 0; k < 3; ++k)
        e[k] = a[k] < 0.5 ? a[k] * ((1 - t) + 2 * t * b[k])
                          : 1 - ((1 - t) + 2 * t * (1 - b[k])) * (1 - a[k]);
    blend_check(SUNLIT_BLEND_OVERLAY, a, b, t, e);
    for (int k = 0; k < 3; ++k)
        e[k] = a[k] + t * (2 * b[k] - 1);
    blend_check(SUNLIT_BLEND_LINEAR_LIGHT, a, b, t, e);
    /* A factor past 1 is clamped. */
    blend_check(SUNLIT_BLEND_MIX, a, b, 3.0f, (double[3]){b[0], b[1], b[2]});

    /* RGB -> HSV -> RGB and RGB -> HSL -> RGB are identities; pure red is
     * hue 0, saturation 1, value 1. */
    sunlit_shader_op ops[5] = {constant(0, 0.3f, 0.6f, 0.2f, 1),
                               op(SUNLIT_OP_COLOR_MODEL, 0, 1, 0, -1, -1, -1),
                               op(SUNLIT_OP_COLOR_MODEL, 1, 2, 1, -1, -1, -1),
                               op(SUNLIT_OP_COLOR_MODEL, 2, 3, 0, -1, -1, -1),
                               op(SUNLIT_OP_COLOR_MODEL, 3, 4, 3, -1, -1, -1)};
    double regs[20];
    CHECK(run(ops, 5, 5, regs, NULL));
    for (int k = 0; k < 3; ++k) {
        CHECK_NEAR(regs[8 + k], regs[k], 1e-6);
        CHECK_NEAR(regs[16 + k], regs[k], 1e-6);
    }
    CHECK_NEAR(regs[4], (2.0 + (0.2 - 0.3) / 0.4) / 6.0,
               1e-6); /* green is the largest: h = (2 + (b - r) / delta) / 6 */
    CHECK_NEAR(regs[5], 0.4 / 0.6, 1e-6);
    CHECK_NEAR(regs[6], 0.6, 1e-6);

    /* Map Range: linear 0.25 of [0, 2] onto [10, 20] is 11.25; smoothstep
     * of the midpoint is the midpoint. */
    sunlit_shader_op mr[4] = {constant(0, 0.25f, 0, 0, 0), constant(1, 0, 2, 10, 20),
                              op(SUNLIT_OP_MAP_RANGE, 0, 2, 0, 1, -1, -1),
                              op(SUNLIT_OP_MAP_RANGE, 2, 3, 0, 1, -1, -1)};
    CHECK(run(mr, 4, 4, regs, NULL));
    CHECK_NEAR(regs[8], 11.25, 1e-5);
    double x = 0.125, smooth = (3 - 2 * x) * x * x;
    CHECK_NEAR(regs[12], 10 + 10 * smooth, 1e-4);
}

static void test_mapping_and_normals(void)
{
    /* Point mapping: scale, then rotate 90 degrees about Z, then move. */
    sunlit_shader_op ops[5] = {constant(0, 1, 0, 0, 0), constant(1, 0.5f, 0, 0, 0),
                               constant(2, 0, 0, (float)(RENDER_SCENE_PI / 2), 0), constant(3, 2, 2, 2, 0),
                               op(SUNLIT_OP_MAPPING, 0, 4, 0, 1, 2, 3)};
    double regs[20];
    CHECK(run(ops, 5, 5, regs, NULL));
    CHECK_NEAR(regs[16], 0.5, 1e-5);
    CHECK_NEAR(regs[17], 2.0, 1e-5);
    CHECK_NEAR(regs[18], 0.0, 1e-5);
    /* Texture mapping is its inverse. */
    sunlit_shader_op inv[6] = {ops[0], ops[1], ops[2], ops[3], ops[4],
                               op(SUNLIT_OP_MAPPING, 1, 0, 4, 1, 2, 3)};
    double r6[20];
    CHECK(run(inv, 6, 5, r6, NULL));
    CHECK_NEAR(r6[0], 1.0, 1e-5);
    CHECK_NEAR(r6[1], 0.0, 1e-5);

    /* Tangent-space normal map: the flat colour (0.5, 0.5, 1) gives the
     * normal itself; (1, 0.5, 0.5) gives the tangent. */
    static const char *names[1] = {""};
    sunlit_shader_op nm[4] = {constant(0, 0.5f, 0.5f, 1, 1), constant(1, 1, 0.5f, 0.5f, 1),
                              op(SUNLIT_OP_NORMAL_MAP, 0, 2, 0, -1, -1, -1),
                              op(SUNLIT_OP_NORMAL_MAP, 0, 3, 1, -1, -1, -1)};
    sunlit_shader_program p;
    sunlit_shader_program_init(&p);
    p.ops = nm;
    p.op_count = 4;
    p.register_count = 4;
    p.attribute_names = names;
    p.attribute_count = 1;
    sunlit_shader *s = NULL;
    CHECK(sunlit_shader_create(&p, &s) == SUNLIT_OK);
    sunlit_shading_point point;
    sunlit_shading_point_init(&point);
    const double tangents[4] = {1, 0, 0, 1};
    point.tangents = tangents;
    double r4[16];
    if (s) {
        CHECK(sunlit_shader_evaluate(s, &point, r4, 4) == SUNLIT_OK);
        CHECK_NEAR(r4[8], 0.0, 1e-6);
        CHECK_NEAR(r4[10], 1.0, 1e-6);
        CHECK_NEAR(r4[12], 1.0, 1e-6);
        CHECK_NEAR(r4[14], 0.0, 1e-6);
        sunlit_shader_destroy(s);
    }

    /* Tangent (Cycles' svm_node_tangent): radial about Z through generated
     * (0.8, 0.5, 0.7) under the normal +z is the direction (0, 0.3, 0)
     * made perpendicular to the normal, +y; about X through (0.5, 0.5,
     * 0.9) it is (0, -0.4, 0) -> -y; a world direction along the normal
     * has no tangent (zero). */
    sunlit_shader_op tg[6] = {constant(0, 0.8f, 0.5f, 0.7f, 0), constant(1, 0.5f, 0.5f, 0.9f, 0),
                              op(SUNLIT_OP_TANGENT, 2, 2, 0, -1, -1, -1),
                              op(SUNLIT_OP_TANGENT, 0, 3, 1, -1, -1, -1),
                              constant(4, 0, 0, 2, 0), op(SUNLIT_OP_TANGENT, 3, 5, 4, -1, -1, -1)};
    double r6t[24];
    CHECK(run(tg, 6, 6, r6t, NULL));
    CHECK_NEAR(r6t[8], 0.0, 1e-6);
    CHECK_NEAR(r6t[9], 1.0, 1e-6);
    CHECK_NEAR(r6t[10], 0.0, 1e-6);
    CHECK_NEAR(r6t[13], -1.0, 1e-6);
    CHECK_NEAR(r6t[20] * r6t[20] + r6t[21] * r6t[21] + r6t[22] * r6t[22], 0.0, 1e-12);
    tg[2].mode = 4; /* no such mode */
    CHECK(!run(tg, 6, 6, r6t, NULL));

    /* Layer Weight's facing at normal incidence is 0, Fresnel of blend 0.5
     * (eta = 2) is ((2 - 1) / (2 + 1))^2. */
    sunlit_shader_op lw[2] = {constant(0, 0.5f, 0, 0, 0),
                              op(SUNLIT_OP_LAYER_WEIGHT, 0, 1, 0, -1, -1, -1)};
    double r2[8];
    CHECK(run(lw, 2, 2, r2, NULL));
    CHECK_NEAR(r2[4], 1.0 / 9.0, 1e-5);
    CHECK_NEAR(r2[5], 0.0, 1e-6);

    /* Checks at create: a register out of range and an unknown mode are
     * named by the op's index. */
    sunlit_shader_op bad[2] = {constant(0, 1, 1, 1, 1), op(SUNLIT_OP_MATH, 99, 1, 0, 0, -1, -1)};
    CHECK(!run(bad, 2, 2, r2, NULL));
    CHECK(strstr(sunlit_last_error(), "op 1") != NULL);
    bad[1] = op(SUNLIT_OP_MATH, 0, 7, 0, 0, -1, -1);
    CHECK(!run(bad, 2, 2, r2, NULL));
    CHECK(strstr(sunlit_last_error(), "register 7") != NULL);
}

/* ---- end to end ---------------------------------------------------------------- */

/* A uniform environment of radiance `level`. */
static sunlit_environment *uniform_sky(float level)
{
    float rgb[16 * 8 * 3];
    for (int k = 0; k < 16 * 8 * 3; ++k)
        rgb[k] = level;
    sunlit_image *image = NULL;
    sunlit_environment *env = NULL;
    if (sunlit_image_create_from_buffer(16, 8, 3, 0, 0, rgb, &image) == SUNLIT_OK)
        sunlit_environment_create(image, NULL, NULL, &env);
    sunlit_image_destroy(image);
    return env;
}

/* The unit quad [-1, 1]^2 at height z, UVs [0, 1]^2, material `material`. */
static int add_quad(sunlit_scene *scene, float z, float half, uint32_t material)
{
    const float positions[] = {-half, -half, z, half, -half, z, half, half, z, -half, half, z};
    const float uvs[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const uint32_t indices[] = {0, 1, 2, 0, 2, 3};
    sunlit_mesh_params m;
    sunlit_mesh_params_init(&m);
    m.vertex_count = 4;
    m.positions = positions;
    m.triangle_count = 2;
    m.indices = indices;
    m.uv_mode = SUNLIT_ATTRIBUTE_PER_VERTEX;
    m.uvs = uvs;
    m.material = material;
    int mesh = -1, instance = -1;
    const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    if (sunlit_scene_add_mesh(scene, &m, &mesh) != SUNLIT_OK ||
        sunlit_scene_add_instance(scene, mesh, identity, &instance) != SUNLIT_OK)
        return 0;
    return 1;
}

/* Render `scene` from above (looking down -Z at the origin), w x h, on a
 * transparent film or an opaque one. */
static float *render_top_film(sunlit_scene *scene, int w, int h, int samples, double height,
                              int film_transparent)
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    const double eye[3] = {0.0, 0.0, height};
    memset(camera.camera_to_world, 0, sizeof camera.camera_to_world);
    /* Looking down: camera -Z is world -Z, camera +Y is world +Y. */
    camera.camera_to_world[0] = 1;
    camera.camera_to_world[5] = 1;
    camera.camera_to_world[10] = 1;
    camera.camera_to_world[3] = eye[0];
    camera.camera_to_world[7] = eye[1];
    camera.camera_to_world[11] = eye[2];
    camera.camera_to_world[15] = 1;
    camera.focal_length_mm = 36.0; /* a 36 mm sensor: 53 degrees across */
    sunlit_render_params params;
    sunlit_render_params_init(&params);
    params.width = w;
    params.height = h;
    params.samples = samples;
    params.max_bounces = 4;
    params.film_transparent = film_transparent;
    sunlit_render *render = NULL;
    float *pixels = malloc((size_t)w * h * 4 * sizeof *pixels);
    if (!pixels || sunlit_render_create(scene, &camera, &params, &render) != SUNLIT_OK ||
        sunlit_render_run(render) != SUNLIT_OK ||
        sunlit_render_read_pass(render, SUNLIT_PASS_COMBINED, pixels, 4, 0, 0) != SUNLIT_OK) {
        free(pixels);
        pixels = NULL;
    }
    sunlit_render_destroy(render);
    return pixels;
}

static float *render_top(sunlit_scene *scene, int w, int h, int samples, double height)
{
    return render_top_film(scene, w, h, samples, height, 0);
}

/* Mean of channel c over the pixel box [x0, x1) x [y0, y1) (rows from the top). */
static double box_mean(const float *px, int w, int x0, int x1, int y0, int y1, int c)
{
    double sum = 0.0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            sum += px[4 * (y * w + x) + c];
    return sum / ((x1 - x0) * (y1 - y0));
}

static void test_textured_quad(void)
{
    /* A 2 x 2 texture: bottom-left red-ish, bottom-right green-ish,
     * top-left blue-ish, top-right grey (Blender rows: bottom first). */
    const float texels[2 * 2 * 4] = {0.8f, 0.2f, 0.1f, 1, 0.1f, 0.7f, 0.2f, 1,
                                     0.2f, 0.3f, 0.9f, 1, 0.5f, 0.5f, 0.5f, 1};
    sunlit_texture *tex = make_texture(SUNLIT_TEXTURE_LINEAR, SUNLIT_TEXTURE_ALPHA_STRAIGHT,
                                       texels, 2, 2, 4);
    sunlit_shader_op ops[2] = {op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1, -1, -1, -1),
                               op(SUNLIT_OP_IMAGE, SUNLIT_INTERPOLATION_CLOSEST |
                                                       (SUNLIT_EXTENSION_EXTEND << 4),
                                  1, 0, -1, -1, -1)};
    sunlit_shader_program prog;
    sunlit_shader_program_init(&prog);
    prog.ops = ops;
    prog.op_count = 2;
    prog.register_count = 2;
    prog.textures = &tex;
    prog.texture_count = 1;
    sunlit_shader *shader = NULL;
    CHECK(sunlit_shader_create(&prog, &shader) == SUNLIT_OK);
    sunlit_texture_destroy(tex); /* the program holds it */
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_LAMBERT;
    mp.color_input = 1;
    mp.shader = shader;
    sunlit_material *material = NULL;
    CHECK(sunlit_material_create(&mp, &material) == SUNLIT_OK);
    /* A register past the shader's is refused, naming it. */
    sunlit_material *bad = NULL;
    mp.color_input = 5;
    CHECK(sunlit_material_create(&mp, &bad) == SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "register 5") != NULL);

    sunlit_scene *scene = NULL;
    sunlit_environment *sky = uniform_sky(1.0f);
    int index = -1;
    CHECK(sunlit_scene_create(NULL, &scene) == SUNLIT_OK);
    if (!scene || !material || !sky)
        goto done;
    CHECK(sunlit_scene_add_material(scene, material, &index) == SUNLIT_OK);
    CHECK(add_quad(scene, 0.0f, 1.0f, 0));
    CHECK(sunlit_scene_set_environment(scene, sky) == SUNLIT_OK);
    CHECK(sunlit_scene_commit(scene) == SUNLIT_OK);
    /* From height 2 with 53 degrees the view spans [-1, 1]: the quad fills
     * it, each texel a quadrant. Under a uniform sky of 1 (the quad sees
     * the upper half, and nothing else is there), radiance = albedo. */
    const int w = 32, h = 32;
    float *px = render_top(scene, w, h, 64, 2.0);
    CHECK(px != NULL);
    if (px) {
        const struct { int x0, y0, texel; } quadrants[4] = {
            {2, 18, 0}, {18, 18, 1}, {2, 2, 2}, {18, 2, 3}};
        for (int q = 0; q < 4; ++q)
            for (int c = 0; c < 3; ++c) {
                double mean = box_mean(px, w, quadrants[q].x0, quadrants[q].x0 + 12,
                                       quadrants[q].y0, quadrants[q].y0 + 12, c);
                CHECK_REL(mean, texels[4 * quadrants[q].texel + c], 0.02);
            }
        free(px);
    }
done:
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(sky);
    sunlit_material_destroy(material);
    sunlit_shader_destroy(shader);
}

/* A material of constant colour and coverage `coverage` through a
 * program. */
static sunlit_material *cutout(double albedo, float coverage)
{
    sunlit_shader_op ops[1] = {constant(0, coverage, 0, 0, 0)};
    sunlit_shader_program prog;
    sunlit_shader_program_init(&prog);
    prog.ops = ops;
    prog.op_count = 1;
    prog.register_count = 1;
    sunlit_shader *shader = NULL;
    if (sunlit_shader_create(&prog, &shader) != SUNLIT_OK)
        return NULL;
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_LAMBERT;
    for (int k = 0; k < 3; ++k)
        mp.color_rgb[k] = albedo;
    mp.shader = shader;
    mp.alpha_input = 0;
    sunlit_material *m = NULL;
    sunlit_material_create(&mp, &m);
    sunlit_shader_destroy(shader);
    return m;
}

static void test_cutouts(void)
{
    /* Seen through: a sheet of coverage 0.25 and albedo 0.2 under a
     * uniform sky of 1, nothing behind it but the sky: the camera sees
     * 0.25 x 0.2 + 0.75 x 1. */
    sunlit_material *sheet = cutout(0.2, 0.25f);
    sunlit_environment *sky = uniform_sky(1.0f);
    sunlit_scene *scene = NULL;
    int index;
    CHECK(sheet && sky && sunlit_scene_create(NULL, &scene) == SUNLIT_OK);
    if (scene && sheet && sky) {
        sunlit_scene_add_material(scene, sheet, &index);
        CHECK(add_quad(scene, 0.0f, 1.0f, 0));
        sunlit_scene_set_environment(scene, sky);
        CHECK(sunlit_scene_commit(scene) == SUNLIT_OK);
        float *px = render_top(scene, 16, 16, 256, 2.0);
        CHECK(px != NULL);
        if (px) {
            double mean = box_mean(px, 16, 2, 14, 2, 14, 1);
            CHECK_REL(mean, 0.25 * 0.2 + 0.75, 0.02);
            /* An opaque film's sky is opaque: alpha 1 (Cycles). */
            CHECK_NEAR(box_mean(px, 16, 2, 14, 2, 14, 3), 1.0, 1e-6);
            free(px);
        }
        /* On a transparent film alpha is the sheet's coverage. */
        px = render_top_film(scene, 16, 16, 256, 2.0, 1);
        CHECK(px != NULL);
        if (px) {
            CHECK_REL(box_mean(px, 16, 2, 14, 2, 14, 1), 0.25 * 0.2, 0.04);
            CHECK_NEAR(box_mean(px, 16, 2, 14, 2, 14, 3), 0.25, 0.03);
            free(px);
        }
    }
    sunlit_scene_destroy(scene);
    sunlit_environment_destroy(sky);

    /* Shadow: a ground of albedo 0.5 lit by a sun straight above (a delta
     * light: no noise), under a sheet of coverage c at height 1 that the
     * camera (at height 0.9, below the sheet) does not see. The lit ground
     * keeps 1 - c of the light: the shadow ray's transmittance. */
    double lit[2];
    const float coverages[2] = {0.0f, 0.7f};
    for (int run_index = 0; run_index < 2; ++run_index) {
        lit[run_index] = -1.0;
        scene = NULL;
        sunlit_material *ground = NULL, *cut = cutout(0.3, coverages[run_index]);
        render_scene_lambert(0.5, &ground);
        if (sunlit_scene_create(NULL, &scene) != SUNLIT_OK || !ground || !cut)
            goto next;
        sunlit_scene_add_material(scene, ground, &index);
        sunlit_scene_add_material(scene, cut, &index);
        CHECK(add_quad(scene, 0.0f, 4.0f, 0));
        CHECK(add_quad(scene, 1.0f, 4.0f, 1));
        sunlit_lamp_params lamp;
        sunlit_lamp_params_init(&lamp);
        lamp.type = SUNLIT_LAMP_SUN;
        lamp.power = 3.0;
        lamp.angle_deg = 0.0;
        int lamp_id;
        CHECK(sunlit_scene_add_lamp(scene, &lamp, &lamp_id) == SUNLIT_OK);
        CHECK(sunlit_scene_commit(scene) == SUNLIT_OK);
        float *px = render_top(scene, 16, 16, 16, 0.9);
        if (px) {
            lit[run_index] = box_mean(px, 16, 2, 14, 2, 14, 1);
            free(px);
        }
    next:
        sunlit_scene_destroy(scene);
        sunlit_material_destroy(ground);
        sunlit_material_destroy(cut);
    }
    CHECK(lit[0] > 0.0);
    /* The sun reaches the ground through the sheet with 1 - c = 0.3; the
     * light the ground sends up comes back from the sheet's underside
     * (coverage 0.7 x albedo 0.3), and again, for the nearly infinite
     * planes: E = 0.3 / (1 - 0.7 x 0.3 x 0.5). A shadow ray that ignored
     * coverage would give 0 (or 1 with the sheet ignored). */
    if (lit[0] > 0.0) {
        double ratio = lit[1] / lit[0], expected = 0.3 / (1.0 - 0.7 * 0.3 * 0.5);
        printf("  cut-out shadow: lit %.5g open, %.5g under coverage 0.7 (ratio %.4f, "
               "expected %.4f)\n",
               lit[0], lit[1], ratio, expected);
        CHECK_REL(ratio, expected, 0.03);
    }
    sunlit_material_destroy(sheet);
}

/* A Bump of height s x (INPUT position, its x scaled) on a plane lit by a
 * sun 45 degrees up from +x: the bumped normal is (-s, 0, 1) / |.| (for
 * strength 1, distance 1: Cycles' svm_node_set_bump on a linear height),
 * so a Lambert plane's radiance falls by (sin 45 - s cos 45) / sqrt(1 + s^2)
 * / sin 45 against the flat one's. The heights at the two offsets come from
 * shifted INPUT ops, as the add-on emits them. */
static double bump_radiance(float slope, int with_bump)
{
    sunlit_shader_op ops[12];
    int n = 0;
    for (int shift = 0; shift < 3; ++shift) {
        ops[n] = op(SUNLIT_OP_INPUT, SUNLIT_INPUT_POSITION, shift, -1, -1, -1, -1);
        ops[n++].constant[0] = (float)shift;
    }
    ops[n++] = constant(3, slope, 0, 0, 0);
    ops[n++] = op(SUNLIT_OP_MATH, SUNLIT_MATH_MULTIPLY, 4, 0, 3, -1, -1);
    ops[n++] = op(SUNLIT_OP_MATH, SUNLIT_MATH_MULTIPLY, 5, 1, 3, -1, -1);
    ops[n++] = op(SUNLIT_OP_MATH, SUNLIT_MATH_MULTIPLY, 6, 2, 3, -1, -1);
    ops[n] = op(SUNLIT_OP_SWIZZLE, 0, 7, 4, 5, 6, -1); /* (h, h_x, h_y) */
    ops[n++].mode = 0;
    ops[n++] = constant(8, 1.0f, 1.0f, 0, 0); /* strength 1, distance 1 */
    ops[n++] = op(SUNLIT_OP_BUMP, 0, 9, 7, 8, -1, -1);
    sunlit_shader_program prog;
    sunlit_shader_program_init(&prog);
    prog.ops = ops;
    prog.op_count = n;
    prog.register_count = 10;
    sunlit_shader *shader = NULL;
    CHECK(sunlit_shader_create(&prog, &shader) == SUNLIT_OK);
    sunlit_material_params mp;
    sunlit_material_params_init(&mp);
    mp.type = SUNLIT_MATERIAL_LAMBERT;
    mp.color_rgb[0] = mp.color_rgb[1] = mp.color_rgb[2] = 0.5;
    if (with_bump) {
        mp.shader = shader;
        mp.normal_input = 9;
    }
    sunlit_material *m = NULL;
    CHECK(sunlit_material_create(&mp, &m) == SUNLIT_OK);
    sunlit_shader_destroy(shader);
    sunlit_scene *scene = NULL;
    double level = -1.0;
    int index, lamp_id;
    if (!m || sunlit_scene_create(NULL, &scene) != SUNLIT_OK)
        goto done;
    sunlit_scene_add_material(scene, m, &index);
    CHECK(add_quad(scene, 0.0f, 4.0f, 0));
    sunlit_lamp_params lamp;
    sunlit_lamp_params_init(&lamp);
    lamp.type = SUNLIT_LAMP_SUN;
    lamp.power = 2.0;
    /* The lamp shines along its -Z: rotated 45 degrees about Y, its +Z
     * points to (sin 45, 0, cos 45), up and towards +x. */
    const double c = sqrt(0.5);
    const double to_world[16] = {c, 0, c, 0, 0, 1, 0, 0, -c, 0, c, 0, 0, 0, 0, 1};
    memcpy(lamp.lamp_to_world, to_world, sizeof to_world);
    CHECK(sunlit_scene_add_lamp(scene, &lamp, &lamp_id) == SUNLIT_OK);
    CHECK(sunlit_scene_commit(scene) == SUNLIT_OK);
    float *px = render_top(scene, 16, 16, 4, 2.0);
    if (px) {
        level = box_mean(px, 16, 2, 14, 2, 14, 1);
        free(px);
    }
done:
    sunlit_scene_destroy(scene);
    sunlit_material_destroy(m);
    return level;
}

static void test_bump(void)
{
    const float slope = 0.5f;
    double flat = bump_radiance(slope, 0), bumped = bump_radiance(slope, 1);
    double c = sqrt(0.5);
    double expected = (c - slope * c) / sqrt(1.0 + slope * slope) / c;
    printf("  bump of slope %.1f under a 45-degree sun: radiance ratio %.4f (expected %.4f)\n",
           slope, bumped / flat, expected);
    CHECK(flat > 0.0);
    CHECK_REL(bumped / flat, expected, 0.01);
}

/* UDIM: two tiles, 1001 red and 1012 (u in [1, 2), v in [1, 2)) green;
 * (0.5, 0.5) reads red, (1.5, 1.5) green, (2.5, 0.5) no tile (zero). */
static void test_udim(void)
{
    const float red[4] = {1, 0, 0, 1}, green[4] = {0, 1, 0, 1};
    sunlit_texture *t[2] = {
        make_texture(SUNLIT_TEXTURE_LINEAR, SUNLIT_TEXTURE_ALPHA_STRAIGHT, red, 1, 1, 4),
        make_texture(SUNLIT_TEXTURE_LINEAR, SUNLIT_TEXTURE_ALPHA_STRAIGHT, green, 1, 1, 4)};
    const float table[5] = {2, 1001, 0, 1012, 1};
    sunlit_shader_op ops[2] = {op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1, -1, -1, -1),
                               op(SUNLIT_OP_IMAGE, SUNLIT_INTERPOLATION_CLOSEST | 1 << 8, 1, 0,
                                  -1, -1, -1)};
    ops[1].resource = 0;
    sunlit_shader_program p;
    sunlit_shader_program_init(&p);
    p.ops = ops;
    p.op_count = 2;
    p.register_count = 2;
    p.textures = t;
    p.texture_count = 2;
    p.data = table;
    p.data_count = 5;
    sunlit_shader *s = NULL;
    CHECK(sunlit_shader_create(&p, &s) == SUNLIT_OK);
    const double uvs[3][2] = {{0.5, 0.5}, {1.5, 1.5}, {2.5, 0.5}};
    const double expected[3][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 0, 0}};
    for (int k = 0; s && k < 3; ++k) {
        sunlit_shading_point point;
        sunlit_shading_point_init(&point);
        point.uv[0] = uvs[k][0];
        point.uv[1] = uvs[k][1];
        double regs[8];
        CHECK(sunlit_shader_evaluate(s, &point, regs, 2) == SUNLIT_OK);
        for (int c = 0; c < 4; ++c)
            CHECK_NEAR(regs[4 + c], expected[k][c], 1e-6);
    }
    sunlit_shader_destroy(s);
    /* A table naming a texture the program lacks is refused. */
    const float bad[3] = {1, 1001, 5};
    p.data = bad;
    p.data_count = 3;
    CHECK(sunlit_shader_create(&p, &s) == SUNLIT_ERROR_INVALID_ARGUMENT);
    for (int k = 0; k < 2; ++k)
        sunlit_texture_destroy(t[k]);
}

int main(void)
{
    test_udim();
    test_bump();
    test_texture_lookups();
    test_math();
    test_mix_and_colour();
    test_mapping_and_normals();
    test_textured_quad();
    test_cutouts();
    return check_report("test_shading");
}
