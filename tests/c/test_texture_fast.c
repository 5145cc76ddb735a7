/*
 * test_texture_fast.c — the textured hit's fast paths (white-box,
 * native/src/shading/): the 8-bit bilinear lookup inside the image gives
 * the very floats of Cycles' formula summed in its order (the generic
 * filter's), for 1 to 4 channels and on the border where the generic
 * path takes over; the prefetch addresses stay inside the pinned pixels
 * for every (u, v), finite or not, and name the texels the lookup reads;
 * and a program lists exactly the image ops that read the hit's own UVs.
 */
#include "check.h"
#include "shading/shading.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define W 37
#define H 23

static uint32_t lcg_state = 12345u;

/* Numerical Recipes' 32-bit LCG: deterministic test data. */
static uint32_t lcg(void)
{
    lcg_state = lcg_state * 1664525u + 1013904223u;
    return lcg_state;
}

static float uniform(void)
{
    return (float)(lcg() >> 8) * 0x1p-24f;
}

/* bytes: rows from the bottom (the API's order), `channels` a texel. */
static sunlit_texture *make_texture(const unsigned char *bytes, int channels)
{
    sunlit_texture_params p;
    sunlit_texture_params_init(&p);
    p.width = W;
    p.height = H;
    p.channels = channels;
    p.bits_per_channel = 8;
    p.pixels = bytes;
    p.colorspace = SUNLIT_TEXTURE_DATA;
    sunlit_texture *t = NULL;
    CHECK(sunlit_texture_create(&p, &t) == SUNLIT_OK);
    return t;
}

static int wrap(int i, int size, int extension)
{
    if (extension == SUNLIT_EXTENSION_EXTEND)
        return i < 0 ? 0 : (i >= size ? size - 1 : i);
    i %= size; /* repeat */
    return i < 0 ? i + size : i;
}

/* Cycles' bilinear lookup (kernel/device/cpu/image.h) in float, summed in
 * the generic filter's order: texels (x0, y0), (x1, y0), (x0, y1),
 * (x1, y1), each weight wx * wy; then Blender's channel rule. */
static void reference(const unsigned char *bytes, int channels, float u, float v,
                      int extension, float rgba[4])
{
    float fx = u * (float)W - 0.5f, fy = v * (float)H - 0.5f;
    int ix = (int)floorf(fx), iy = (int)floorf(fy);
    float tx = fx - (float)ix, ty = fy - (float)iy;
    float wx[2] = {1.0f - tx, tx}, wy[2] = {1.0f - ty, ty};
    float value[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            int x = wrap(ix + i, W, extension), y = wrap(iy + j, H, extension);
            const unsigned char *p = bytes + ((size_t)y * W + (size_t)x) * (size_t)channels;
            float w = wx[i] * wy[j];
            for (int c = 0; c < channels; ++c)
                value[c] += w * ((float)p[c] * (1.0f / 255.0f));
        }
    switch (channels) {
    case 1:
        rgba[0] = rgba[1] = rgba[2] = value[0], rgba[3] = 1.0f;
        break;
    case 2:
        rgba[0] = rgba[1] = rgba[2] = value[0], rgba[3] = value[1];
        break;
    case 3:
        memcpy(rgba, value, 3 * sizeof(float)), rgba[3] = 1.0f;
        break;
    default:
        memcpy(rgba, value, 4 * sizeof(float));
    }
}

static void test_bilinear_exact(void)
{
    for (int channels = 1; channels <= 4; ++channels) {
        unsigned char bytes[W * H * 4];
        for (int k = 0; k < W * H * channels; ++k)
            bytes[k] = (unsigned char)(lcg() >> 24);
        sunlit_texture *t = make_texture(bytes, channels);
        int mismatches = 0;
        for (int n = 0; n < 4000; ++n) {
            /* Half inside, half past the border (where the generic path,
             * with its wraps, serves the lookup). */
            float u = n % 2 ? uniform() : 1.6f * uniform() - 0.3f;
            float v = n % 2 ? uniform() : 1.6f * uniform() - 0.3f;
            int extension = n % 4 < 2 ? SUNLIT_EXTENSION_REPEAT : SUNLIT_EXTENSION_EXTEND;
            float got[4], want[4];
            sunlit__texture_lookup_f(t, u, v, SUNLIT_INTERPOLATION_LINEAR, extension, got);
            reference(bytes, channels, u, v, extension, want);
            if (memcmp(got, want, sizeof got) != 0 && ++mismatches <= 3)
                fprintf(stderr, "channels %d (%.9g, %.9g): got %.9g %.9g %.9g %.9g, "
                                "expected %.9g %.9g %.9g %.9g\n",
                        channels, u, v, got[0], got[1], got[2], got[3], want[0], want[1],
                        want[2], want[3]);
        }
        CHECK(mismatches == 0);
        sunlit_texture_destroy(t);
    }
}

static void test_prefetch_addresses(void)
{
    unsigned char bytes[W * H * 3];
    for (int k = 0; k < W * H * 3; ++k)
        bytes[k] = (unsigned char)k;
    sunlit_texture *t = make_texture(bytes, 3);
    const void *lines[8], *pixels = NULL;
    size_t size = 0;
    /* Extremes: nothing asked, nothing converted out of range. */
    const float odd[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 3e9f};
    for (int k = 0; k < 6; ++k) {
        CHECK(sunlit__texture_prefetch_lines(t, odd[k], 0.5f, SUNLIT_INTERPOLATION_LINEAR,
                                             SUNLIT_EXTENSION_REPEAT, lines, &pixels,
                                             &size) == 0);
        CHECK(sunlit__texture_prefetch_lines(t, 0.5f, odd[k], SUNLIT_INTERPOLATION_CUBIC,
                                             SUNLIT_EXTENSION_MIRROR, lines, &pixels,
                                             &size) == 0);
        sunlit__texture_prefetch(t, odd[k], odd[k], SUNLIT_INTERPOLATION_LINEAR,
                                 SUNLIT_EXTENSION_CLIP); /* must not fault */
    }
    CHECK(pixels != NULL && size == (size_t)W * H * 3);
    int outside = 0, wrong_first = 0, inside_linear = 0, uncovered = 0;
    for (int n = 0; n < 20000; ++n) {
        /* Half inside the image, half far around it. */
        float span = n % 8 < 4 ? 1.0f : 40.0f, u = span * (uniform() - 0.5f) + 0.5f,
              v = span * (uniform() - 0.5f) + 0.5f;
        int interpolation = n % 4, extension = (n / 4) % 4;
        int count = sunlit__texture_prefetch_lines(t, u, v, interpolation, extension, lines,
                                                   &pixels, &size);
        CHECK(count >= 0 && count <= 8);
        for (int k = 0; k < count; ++k) {
            const unsigned char *a = lines[k], *base = pixels;
            if (a < base || a >= base + size)
                ++outside;
        }
        /* Inside the image, linear: one address or two a row (the lines
         * of its texel pair), the first texel
         * (floor(x - 1/2), floor(y - 1/2)), rows stored top first. */
        float x = u * W - 0.5f, y = v * H - 0.5f;
        if (interpolation == SUNLIT_INTERPOLATION_LINEAR && x >= 0.0f && x < W - 1 &&
            y >= 0.0f && y < H - 1) {
            int ix = (int)floorf(x), iy = (int)floorf(y);
            const unsigned char *want =
                (const unsigned char *)pixels + ((size_t)(H - 1 - iy) * W + (size_t)ix) * 3;
            ++inside_linear;
            if (count < 2 || lines[0] != want)
                ++wrong_first;
            /* Every byte of the four texels lies in a line asked for. */
            for (int j = 0; j < 2; ++j)
                for (int b = 0; b < 6; ++b) {
                    uintptr_t line = ((uintptr_t)want - (size_t)j * W * 3 + (size_t)b) >> 6;
                    int found = 0;
                    for (int k = 0; k < count; ++k)
                        found |= ((uintptr_t)lines[k] >> 6) == line;
                    if (!found)
                        ++uncovered;
                }
        }
    }
    CHECK(outside == 0);
    CHECK(wrong_first == 0);
    CHECK(inside_linear > 1000);
    CHECK(uncovered == 0);
    sunlit_texture_destroy(t);
}

static sunlit_shader_op make_op(int opcode, int mode, int out, int in0)
{
    sunlit_shader_op o;
    sunlit_shader_op_init(&o);
    o.opcode = opcode;
    o.mode = mode;
    o.out = out;
    o.in[0] = in0;
    return o;
}

static int uv_images_of(const sunlit_shader_op *ops, int count, sunlit_texture *t)
{
    sunlit_shader_program p;
    sunlit_shader_program_init(&p);
    p.ops = ops;
    p.op_count = count;
    p.register_count = 4;
    p.textures = &t;
    p.texture_count = 1;
    sunlit_shader *s = NULL;
    CHECK(sunlit_shader_create(&p, &s) == SUNLIT_OK);
    if (!s)
        return -1;
    int n = s->uv_image_count;
    sunlit_shader_destroy(s);
    return n;
}

static void test_uv_images(void)
{
    unsigned char bytes[W * H * 3] = {0};
    sunlit_texture *t = make_texture(bytes, 3);
    const int linear = SUNLIT_INTERPOLATION_LINEAR;
    /* UV straight into two images, with other ops between. */
    sunlit_shader_op a[4] = {make_op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1),
                             make_op(SUNLIT_OP_IMAGE, linear, 1, 0),
                             make_op(SUNLIT_OP_MATH, SUNLIT_MATH_ADD, 2, 1),
                             make_op(SUNLIT_OP_IMAGE, linear, 3, 0)};
    CHECK(uv_images_of(a, 4, t) == 2);
    /* The UV at a bump's shifted point: not the hit's. */
    sunlit_shader_op b[2] = {make_op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1),
                             make_op(SUNLIT_OP_IMAGE, linear, 1, 0)};
    b[0].constant[0] = 1.0f;
    CHECK(uv_images_of(b, 2, t) == 0);
    /* Coordinates moved by an op: not the UV. */
    sunlit_shader_op c[3] = {make_op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1),
                             make_op(SUNLIT_OP_VECTOR_MATH, SUNLIT_VMATH_ADD, 1, 0),
                             make_op(SUNLIT_OP_IMAGE, linear, 2, 1)};
    c[1].in[1] = 0;
    CHECK(uv_images_of(c, 3, t) == 0);
    /* The UV register overwritten before the image reads it. */
    sunlit_shader_op d[3] = {make_op(SUNLIT_OP_INPUT, SUNLIT_INPUT_UV, 0, -1),
                             make_op(SUNLIT_OP_CONSTANT, 0, 0, -1),
                             make_op(SUNLIT_OP_IMAGE, linear, 1, 0)};
    CHECK(uv_images_of(d, 3, t) == 0);
    /* Another input (position) as coordinates; a register nothing wrote. */
    sunlit_shader_op e[2] = {make_op(SUNLIT_OP_INPUT, SUNLIT_INPUT_POSITION, 0, -1),
                             make_op(SUNLIT_OP_IMAGE, linear, 1, 0)};
    CHECK(uv_images_of(e, 2, t) == 0);
    sunlit_shader_op f[1] = {make_op(SUNLIT_OP_IMAGE, linear, 1, 2)};
    CHECK(uv_images_of(f, 1, t) == 0);
    sunlit_texture_destroy(t);
}

int main(void)
{
    test_bilinear_exact();
    test_prefetch_addresses();
    test_uv_images();
    return check_report("test_texture_fast");
}
