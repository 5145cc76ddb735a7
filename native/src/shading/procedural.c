/*
 * procedural.c — Blender's procedural textures as Cycles computes them (see
 * procedural.h). File and function names in the comments are those of
 * Blender's intern/cycles/ (the kernel/svm/ headers, util/hash.h and the
 * util/math headers).
 *
 * Everything is float, evaluated in the order Cycles' x86 kernels evaluate
 * it (their SSE paths where they differ from the scalar ones, e.g. in the
 * Perlin interpolation), so the results agree with a Cycles render to a few
 * float ulps; exact bit equality is not to be had, since Blender's kernels
 * are built with fast-math and, on AVX2 machines, fused multiply-adds.
 */
#include "procedural.h"

#include <float.h>
#include <math.h>
#include <stdint.h>

/* ---- hashes (util/hash.h) ------------------------------------------------ */

/* Bob Jenkins' lookup3 (burtleburtle.net/bob/c/lookup3.c), as Cycles'
 * hash_uint* use it: the mix() and final() rounds, unsigned 32-bit. */
static uint32_t rotate_left(uint32_t x, int k)
{
    return (x << k) | (x >> (32 - k));
}

static void lookup3_mix(uint32_t *a, uint32_t *b, uint32_t *c)
{
    *a -= *c; *a ^= rotate_left(*c, 4);  *c += *b;
    *b -= *a; *b ^= rotate_left(*a, 6);  *a += *c;
    *c -= *b; *c ^= rotate_left(*b, 8);  *b += *a;
    *a -= *c; *a ^= rotate_left(*c, 16); *c += *b;
    *b -= *a; *b ^= rotate_left(*a, 19); *a += *c;
    *c -= *b; *c ^= rotate_left(*b, 4);  *b += *a;
}

static void lookup3_final(uint32_t *a, uint32_t *b, uint32_t *c)
{
    *c ^= *b; *c -= rotate_left(*b, 14);
    *a ^= *c; *a -= rotate_left(*c, 11);
    *b ^= *a; *b -= rotate_left(*a, 25);
    *c ^= *b; *c -= rotate_left(*b, 16);
    *a ^= *c; *a -= rotate_left(*c, 4);
    *b ^= *a; *b -= rotate_left(*a, 14);
    *c ^= *b; *c -= rotate_left(*b, 24);
}

/* hash_uint2, hash_uint3, hash_uint4: lookup3's hashword() of 2 to 4
 * words with initval 0 (the start value 0xdeadbeef + (words << 2) + 13;
 * the words enter in the order Cycles adds them). */
static uint32_t hash_uint2(uint32_t kx, uint32_t ky)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (2u << 2) + 13u;
    b += ky;
    a += kx;
    lookup3_final(&a, &b, &c);
    return c;
}

static uint32_t hash_uint3(uint32_t kx, uint32_t ky, uint32_t kz)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (3u << 2) + 13u;
    c += kz;
    b += ky;
    a += kx;
    lookup3_final(&a, &b, &c);
    return c;
}

static uint32_t hash_uint4(uint32_t kx, uint32_t ky, uint32_t kz, uint32_t kw)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (4u << 2) + 13u;
    a += kx;
    b += ky;
    c += kz;
    lookup3_mix(&a, &b, &c);
    a += kw;
    lookup3_final(&a, &b, &c);
    return c;
}

/* __float_as_uint: the bits of a float (hashes of float inputs hash their
 * representation, so -0 and +0 differ, as in Cycles). */
static uint32_t float_bits(float f)
{
    union {
        float f;
        uint32_t u;
    } pun;
    pun.f = f;
    return pun.u;
}

/* uint_to_float_incl: [0, 2^32 - 1] -> [0, 1]. Cycles writes the factor as
 * 1.0f / (float)0xFFFFFFFFu; the divisor rounds to 2^32 in float. */
static float uint_to_float_incl(uint32_t n)
{
    return (float)n * (1.0f / 4294967296.0f);
}

/* hash_float2_to_float. */
static float hash_float2_to_float(float x, float y)
{
    return uint_to_float_incl(hash_uint2(float_bits(x), float_bits(y)));
}

/* hash_float3_to_float3: three lookup3 hashes of the point, the 2nd and
 * 3rd with a fourth word 1.0 and 2.0. */
static void hash_float3_to_float3(const float k[3], float out[3])
{
    uint32_t x = float_bits(k[0]), y = float_bits(k[1]), z = float_bits(k[2]);
    out[0] = uint_to_float_incl(hash_uint3(x, y, z));
    out[1] = uint_to_float_incl(hash_uint4(x, y, z, float_bits(1.0f)));
    out[2] = uint_to_float_incl(hash_uint4(x, y, z, float_bits(2.0f)));
}

/* Arithmetic shift right of a 32-bit two's complement value, written
 * without relying on the implementation-defined >> of a negative int. */
static uint32_t shift_right_arithmetic(uint32_t v, int k)
{
    uint32_t shifted = v >> k;
    return (v & 0x80000000u) ? shifted | ~(0xFFFFFFFFu >> k) : shifted;
}

/* hash_pcg3d_i (Blender 5.0+): Jarzynski, Olano, "Hash Functions for GPU
 * Rendering", JCGT 9(3), 2020, pcg3d, in Cycles' signed variant: int
 * arithmetic wrapping modulo 2^32 (done here in uint32_t, which wraps by
 * definition), an arithmetic >> 16, and the sign bit cleared at the end. */
static void hash_pcg3d(const int32_t k[3], uint32_t out[3])
{
    uint32_t x = (uint32_t)k[0] * 1664525u + 1013904223u;
    uint32_t y = (uint32_t)k[1] * 1664525u + 1013904223u;
    uint32_t z = (uint32_t)k[2] * 1664525u + 1013904223u;
    x += y * z;
    y += z * x;
    z += x * y;
    x ^= shift_right_arithmetic(x, 16);
    y ^= shift_right_arithmetic(y, 16);
    z ^= shift_right_arithmetic(z, 16);
    x += y * z;
    y += z * x;
    z += x * y;
    out[0] = x & 0x7FFFFFFFu;
    out[1] = y & 0x7FFFFFFFu;
    out[2] = z & 0x7FFFFFFFu;
}

/* hash_int3_to_float3 (Blender 5.0+): pcg3d scaled by 1 / 0x7FFFFFFF,
 * whose float is 2^31. */
static void hash_int3_to_float3(const int32_t k[3], float out[3])
{
    uint32_t h[3];
    hash_pcg3d(k, h);
    for (int axis = 0; axis < 3; ++axis)
        out[axis] = (float)(int32_t)h[axis] * (1.0f / 2147483648.0f);
}

/* ---- Perlin noise (kernel/svm/noise.h) ----------------------------------- */

/* fade: Perlin's quintic 6t^5 - 15t^4 + 10t^3, in the SSE form's order
 * (fade(float4): (t t) (t (t (6 t - 15) + 10))). */
static float fade(float t)
{
    float a = t * 6.0f - 15.0f;
    float b = t * a + 10.0f;
    return (t * t) * (t * b);
}

static float negate_if(float value, int condition)
{
    return condition ? -value : value;
}

/* grad3: the dot product of (x, y, z) with one of Perlin's 12 edge
 * gradients (16 hash values, 4 of them repeated), chosen by the hash's low
 * 4 bits. */
static float grad3(uint32_t hash, float x, float y, float z)
{
    int h = (int)(hash & 15u);
    float u = h < 8 ? x : y;
    float vt = (h == 12 || h == 14) ? x : z;
    float v = h < 4 ? y : vt;
    return negate_if(u, h & 1) + negate_if(v, h & 2);
}

/* mix(a, b, t) = a + t (b - a) (util/math_base.h and the float4 one). */
static float lerp(float a, float b, float t)
{
    return a + t * (b - a);
}

/* floorfrac: the cell index and the position inside it. */
static float floor_fraction(float x, int32_t *cell)
{
    float f = floorf(x);
    *cell = (int32_t)f;
    return x - f;
}

/* perlin_3d: gradient noise at a point. The trilinear blend follows the SSE
 * version's tri_mix: along x first, then y, then z. */
static float perlin_3d(float x, float y, float z)
{
    int32_t X, Y, Z;
    float fx = floor_fraction(x, &X);
    float fy = floor_fraction(y, &Y);
    float fz = floor_fraction(z, &Z);
    float u = fade(fx), v = fade(fy), w = fade(fz);
    uint32_t X0 = (uint32_t)X, Y0 = (uint32_t)Y, Z0 = (uint32_t)Z;
    uint32_t X1 = X0 + 1u, Y1 = Y0 + 1u, Z1 = Z0 + 1u;
    float gx1 = fx - 1.0f, gy1 = fy - 1.0f, gz1 = fz - 1.0f;

    /* Corners (i, j, k) = offsets along x, y, z. */
    float g000 = grad3(hash_uint3(X0, Y0, Z0), fx, fy, fz);
    float g100 = grad3(hash_uint3(X1, Y0, Z0), gx1, fy, fz);
    float g010 = grad3(hash_uint3(X0, Y1, Z0), fx, gy1, fz);
    float g110 = grad3(hash_uint3(X1, Y1, Z0), gx1, gy1, fz);
    float g001 = grad3(hash_uint3(X0, Y0, Z1), fx, fy, gz1);
    float g101 = grad3(hash_uint3(X1, Y0, Z1), gx1, fy, gz1);
    float g011 = grad3(hash_uint3(X0, Y1, Z1), fx, gy1, gz1);
    float g111 = grad3(hash_uint3(X1, Y1, Z1), gx1, gy1, gz1);

    float x00 = lerp(g000, g100, u), x10 = lerp(g010, g110, u);
    float x01 = lerp(g001, g101, u), x11 = lerp(g011, g111, u);
    float y0 = lerp(x00, x10, v), y1 = lerp(x01, x11, v);
    return lerp(y0, y1, w);
}

/* The wrap of snoise_3d (Blender 4.2+, fix of issue 119797 and 121969):
 * coordinates repeat every 1e5, as fmod(float3, float)'s SSE4.2 form
 * computes it (a - trunc(a / b) b, exact for |a| < b), and beyond 1e6 -
 * where a float has no fraction bits left - the point is moved by half a
 * cell so the noise is not stuck at a lattice value. */
static float wrap_noise_coordinate(float a)
{
    float correction = fabsf(a) >= 1000000.0f ? 0.5f : 0.0f;
    return (a - truncf(a / 100000.0f) * 100000.0f) + correction;
}

/* snoise_3d: signed noise, about [-1, 1]: Perlin noise times the scale the
 * OSL authors measured for 3D (noise_scale3, 0.9820). */
static float signed_noise_3d(const float p[3])
{
    float value = perlin_3d(wrap_noise_coordinate(p[0]), wrap_noise_coordinate(p[1]),
                            wrap_noise_coordinate(p[2]));
    return 0.9820f * value;
}

/* ---- fractal noise (kernel/svm/fractal_noise.h) -------------------------- */

/* noise_fbm (float3): detail + 1 octaves of signed noise, each at
 * lacunarity times the frequency and roughness times the amplitude of the
 * one before; a fractional detail blends in one more octave. Normalized:
 * mapped to [0, 1] by the amplitudes' sum (what Blender 3.x's
 * fractal_noise_3d computes, with unsigned noise, in another order). The
 * caller clamps detail to [0, 15]. */
static float noise_fbm(const float p[3], float detail, float roughness, float lacunarity,
                       int normalize)
{
    float frequency = 1.0f, amplitude = 1.0f, amplitude_sum = 0.0f, sum = 0.0f;
    int octaves = (int)detail;
    for (int i = 0; i <= octaves; ++i) {
        float q[3] = {frequency * p[0], frequency * p[1], frequency * p[2]};
        sum += signed_noise_3d(q) * amplitude;
        amplitude_sum += amplitude;
        amplitude *= roughness;
        frequency *= lacunarity;
    }
    float remainder = detail - floorf(detail);
    if (remainder != 0.0f) {
        float q[3] = {frequency * p[0], frequency * p[1], frequency * p[2]};
        float sum_more = sum + signed_noise_3d(q) * amplitude;
        if (normalize)
            return lerp(0.5f * sum / amplitude_sum + 0.5f,
                        0.5f * sum_more / (amplitude_sum + amplitude) + 0.5f, remainder);
        return lerp(sum, sum_more, remainder);
    }
    return normalize ? 0.5f * sum / amplitude_sum + 0.5f : sum;
}

/* ---- Noise Texture (kernel/svm/noisetex.h) ------------------------------- */

/* random_float3_offset: a fixed offset in [100, 200]^3 per seed, since
 * Perlin noise has no seed: it decorrelates the distortion's three noises
 * and the colour's extra channels from the value. */
static void random_offset(float seed, float offset[3])
{
    for (int axis = 0; axis < 3; ++axis)
        offset[axis] = 100.0f + hash_float2_to_float(seed, (float)axis) * 100.0f;
}

static float clampf(float x, float lo, float hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

void sunlit__noise_texture(const float p[3], float scale, float detail, float roughness,
                           float lacunarity, float distortion, int normalize, float *fac,
                           float color[3])
{
    /* svm_node_tex_noise: the clamps, then the point scaled. */
    detail = clampf(detail, 0.0f, 15.0f);
    roughness = fmaxf(roughness, 0.0f);
    float q[3] = {p[0] * scale, p[1] * scale, p[2] * scale};

    /* noise_texture_3d: distortion moves the point by three noises. */
    if (distortion != 0.0f) {
        float shift[3];
        for (int axis = 0; axis < 3; ++axis) {
            float offset[3];
            random_offset((float)axis, offset);
            float r[3] = {q[0] + offset[0], q[1] + offset[1], q[2] + offset[2]};
            shift[axis] = signed_noise_3d(r) * distortion;
        }
        for (int axis = 0; axis < 3; ++axis)
            q[axis] += shift[axis];
    }
    float value = noise_fbm(q, detail, roughness, lacunarity, normalize);
    if (fac)
        *fac = value;
    if (color) {
        color[0] = value;
        for (int channel = 1; channel < 3; ++channel) {
            float offset[3];
            random_offset((float)(channel + 2), offset); /* seeds 3 and 4 */
            float r[3] = {q[0] + offset[0], q[1] + offset[1], q[2] + offset[2]};
            color[channel] = noise_fbm(r, detail, roughness, lacunarity, normalize);
        }
    }
}

/* ---- Voronoi Texture (kernel/svm/voronoi.h) ------------------------------ */

/* voronoi_distance_3d (Blender 3.x) / voronoi_distance (4.0+). */
static float voronoi_distance(const float a[3], const float b[3], int metric, float exponent)
{
    float dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    switch (metric) {
    case SUNLIT__VORONOI_EUCLIDEAN:
        return sqrtf(dx * dx + dy * dy + dz * dz);
    case SUNLIT__VORONOI_MANHATTAN:
        return fabsf(dx) + fabsf(dy) + fabsf(dz);
    case SUNLIT__VORONOI_CHEBYCHEV:
        return fmaxf(fabsf(dx), fmaxf(fabsf(dy), fabsf(dz)));
    case SUNLIT__VORONOI_MINKOWSKI:
        return powf(powf(fabsf(dx), exponent) + powf(fabsf(dy), exponent) +
                        powf(fabsf(dz), exponent),
                    1.0f / exponent);
    default:
        return 0.0f;
    }
}

/* A cell's feature point (in [0, 1)^3 of the cell before randomness) and
 * colour: Blender up to 4.5 hashes the cell's float coordinates with
 * lookup3 (hash_float3_to_float3), 5.0+ its integer coordinates with pcg3d
 * (hash_int3_to_float3), the same hash giving point and colour. */
static void voronoi_cell_hash(const float cell[3], int pcg, float out[3])
{
    if (pcg) {
        int32_t k[3] = {(int32_t)cell[0], (int32_t)cell[1], (int32_t)cell[2]};
        hash_int3_to_float3(k, out);
    } else {
        hash_float3_to_float3(cell, out);
    }
}

/* svm_node_tex_voronoi with voronoi_f1_3d: the nearest feature point among
 * the 3 x 3 x 3 cells around the point. Blender 3.x starts the search at a
 * distance of 8 (so it reports at most 8; fixed in 4.0, issue 109254), this
 * at FLT_MAX: they differ only for a Minkowski exponent below about 0.6 far
 * from every point. Blender 4.5+ compares a cheaper monotone form of the
 * distance (voronoi_distance_bound), which picks the same point. */
static void voronoi_f1(const float p[3], float scale, float randomness, float exponent,
                       int metric, int pcg, float *distance, float color[3], float position[3])
{
    randomness = clampf(randomness, 0.0f, 1.0f);
    float coord[3] = {p[0] * scale, p[1] * scale, p[2] * scale};
    float cell[3] = {floorf(coord[0]), floorf(coord[1]), floorf(coord[2])};
    float local[3] = {coord[0] - cell[0], coord[1] - cell[1], coord[2] - cell[2]};

    float min_distance = FLT_MAX;
    float target_offset[3] = {0.0f, 0.0f, 0.0f};
    float target_position[3] = {0.0f, 0.0f, 0.0f};
    for (int k = -1; k <= 1; ++k) {
        for (int j = -1; j <= 1; ++j) {
            for (int i = -1; i <= 1; ++i) {
                float offset[3] = {(float)i, (float)j, (float)k};
                float neighbour[3] = {cell[0] + offset[0], cell[1] + offset[1],
                                      cell[2] + offset[2]};
                float jitter[3];
                voronoi_cell_hash(neighbour, pcg, jitter);
                float point[3] = {offset[0] + jitter[0] * randomness,
                                  offset[1] + jitter[1] * randomness,
                                  offset[2] + jitter[2] * randomness};
                float d = voronoi_distance(point, local, metric, exponent);
                if (d < min_distance) {
                    min_distance = d;
                    for (int axis = 0; axis < 3; ++axis) {
                        target_offset[axis] = offset[axis];
                        target_position[axis] = point[axis];
                    }
                }
            }
        }
    }
    if (distance)
        *distance = min_distance;
    if (color) {
        float target_cell[3] = {cell[0] + target_offset[0], cell[1] + target_offset[1],
                                cell[2] + target_offset[2]};
        voronoi_cell_hash(target_cell, pcg, color);
    }
    if (position) {
        /* safe_divide(position, scale): 0 for scale 0. */
        for (int axis = 0; axis < 3; ++axis)
            position[axis] =
                scale != 0.0f ? (target_position[axis] + cell[axis]) / scale : 0.0f;
    }
}

void sunlit__voronoi_f1(const float p[3], float scale, float randomness, float exponent,
                        int metric, float *distance, float color[3], float position[3])
{
    voronoi_f1(p, scale, randomness, exponent, metric, 0, distance, color, position);
}

void sunlit__voronoi_f1_blender5(const float p[3], float scale, float randomness,
                                 float exponent, int metric, float *distance, float color[3],
                                 float position[3])
{
    voronoi_f1(p, scale, randomness, exponent, metric, 1, distance, color, position);
}

/* ---- Wave Texture (kernel/svm/wave.h) ------------------------------------ */

/* M_PI_2_F and M_2PI_F of util/math_base.h. */
#define HALF_PI_F 1.57079632679489661923f
#define TWO_PI_F 6.28318530717958647692f

float sunlit__wave_texture(const float p[3], int type, int direction, int profile, float scale,
                           float distortion, float detail, float detail_scale,
                           float detail_roughness, float phase)
{
    /* svm_node_tex_wave passes co * scale; svm_wave nudges it off the unit
     * lattice ("prevent precision issues on unit coordinates"). */
    float q[3];
    for (int axis = 0; axis < 3; ++axis)
        q[axis] = (p[axis] * scale + 0.000001f) * 0.999999f;

    float n;
    if (type == SUNLIT__WAVE_BANDS) {
        if (direction == SUNLIT__WAVE_DIRECTION_X)
            n = q[0] * 20.0f;
        else if (direction == SUNLIT__WAVE_DIRECTION_Y)
            n = q[1] * 20.0f;
        else if (direction == SUNLIT__WAVE_DIRECTION_Z)
            n = q[2] * 20.0f;
        else
            n = (q[0] + q[1] + q[2]) * 10.0f;
    } else {
        /* Rings around an axis drop that axis; spherical keeps all three. */
        float r[3] = {q[0], q[1], q[2]};
        if (direction == SUNLIT__WAVE_DIRECTION_X)
            r[0] = 0.0f;
        else if (direction == SUNLIT__WAVE_DIRECTION_Y)
            r[1] = 0.0f;
        else if (direction == SUNLIT__WAVE_DIRECTION_Z)
            r[2] = 0.0f;
        n = sqrtf(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) * 20.0f;
    }
    n += phase;

    if (distortion != 0.0f) {
        /* fractal_noise_3d (3.x) / noise_fbm(..., 2, normalized) (4.0+). */
        float d[3] = {q[0] * detail_scale, q[1] * detail_scale, q[2] * detail_scale};
        float fbm = noise_fbm(d, clampf(detail, 0.0f, 15.0f), clampf(detail_roughness, 0.0f, 1.0f),
                              2.0f, 1);
        n += distortion * (fbm * 2.0f - 1.0f);
    }

    if (profile == SUNLIT__WAVE_SINE)
        return 0.5f + 0.5f * sinf(n - HALF_PI_F);
    n /= TWO_PI_F;
    if (profile == SUNLIT__WAVE_SAW)
        return n - floorf(n);
    return fabsf(n - floorf(n + 0.5f)) * 2.0f; /* triangle */
}

/* ---- Brick Texture (kernel/svm/brick.h) ---------------------------------- */

/* brick_noise: the node's "fast integer noise" of a brick's number, in
 * [0, 1): a polynomial hash modulo 2^31 (unsigned arithmetic). */
static float brick_noise(uint32_t n)
{
    n = (n + 1013u) & 0x7fffffffu;
    n = (n >> 13) ^ n;
    uint32_t nn = (n * (n * n * 60493u + 19990303u) + 1376312589u) & 0x7fffffffu;
    return 0.5f * ((float)nn / 1073741824.0f);
}

/* smoothstepf: 3 f^2 - 2 f^3 (Blender 4.0+ clamps f to [0, 1] inside it;
 * the caller below never passes f outside). */
static float smoothstep(float f)
{
    float ff = f * f;
    return 3.0f * ff - 2.0f * ff * f;
}

void sunlit__brick_texture(const float p[3], const float color1[3], const float color2[3],
                           const float mortar[3], float scale, float mortar_size,
                           float mortar_smooth, float bias, float brick_width, float row_height,
                           float offset, int offset_frequency, float squash,
                           int squash_frequency, float color_out[3], float *fac)
{
    /* svm_brick on co * scale. */
    float x = p[0] * scale, y = p[1] * scale;
    int32_t row = (int32_t)floorf(y / row_height);
    float shift = 0.0f;
    if (offset_frequency && squash_frequency) {
        /* C's % as Cycles': rows below 0 have a remainder <= 0. */
        brick_width *= (row % squash_frequency) ? 1.0f : squash;
        shift = (row % offset_frequency) ? 0.0f : brick_width * offset;
    }
    int32_t brick = (int32_t)floorf((x + shift) / brick_width);
    float bx = (x + shift) - brick_width * (float)brick;
    float by = y - row_height * (float)row;

    /* The brick's number (rownum << 16) + (bricknum & 0xFFFF), in the
     * unsigned arithmetic it is hashed in. */
    uint32_t number = ((uint32_t)row << 16) + ((uint32_t)brick & 0xFFFFu);
    float tint = clampf(brick_noise(number) + bias, 0.0f, 1.0f);
    float min_dist = fminf(fminf(bx, by), fminf(brick_width - bx, row_height - by));

    /* The mortar weight (the form of Blender 4.0+, fix of issue 109945,
     * which 3.x's agrees with: 1 in the mortar, a smoothstep ramp over the
     * inner mortar_smooth part of it). */
    float weight;
    if (min_dist >= mortar_size) {
        weight = 0.0f;
    } else if (mortar_smooth == 0.0f) {
        weight = 1.0f;
    } else {
        float depth = 1.0f - min_dist / mortar_size;
        weight = depth < mortar_smooth ? smoothstep(depth / mortar_smooth) : 1.0f;
    }

    /* svm_node_tex_brick: the brick colour blends color1 to color2 by the
     * tint, then the mortar over it. */
    if (color_out) {
        for (int c = 0; c < 3; ++c) {
            float brick_colour = color1[c];
            if (weight != 1.0f)
                brick_colour = (1.0f - tint) * color1[c] + tint * color2[c];
            color_out[c] = brick_colour * (1.0f - weight) + mortar[c] * weight;
        }
    }
    if (fac)
        *fac = weight;
}

/* ---- Musgrave Texture (kernel/svm/musgrave.h, Blender < 4.1) ------------- */

static void scale_point(float q[3], float factor)
{
    q[0] *= factor;
    q[1] *= factor;
    q[2] *= factor;
}

/* noise_musgrave_fBm_3d (Musgrave, in Ebert et al., "Texturing and
 * Modeling: A Procedural Approach"): H is the fractal increment, each
 * octave's weight lacunarity^-H times the last. Note the loop runs
 * (int)octaves times, one fewer than the Noise Texture's. */
static float musgrave_fbm(const float co[3], float H, float lacunarity, float octaves)
{
    float q[3] = {co[0], co[1], co[2]};
    float value = 0.0f, power = 1.0f, step = powf(lacunarity, -H);
    for (int i = 0; i < (int)octaves; ++i) {
        value += signed_noise_3d(q) * power;
        power *= step;
        scale_point(q, lacunarity);
    }
    float remainder = octaves - floorf(octaves);
    if (remainder != 0.0f)
        value += remainder * signed_noise_3d(q) * power;
    return value;
}

/* noise_musgrave_multi_fractal_3d: the octaves multiply. */
static float musgrave_multifractal(const float co[3], float H, float lacunarity, float octaves)
{
    float q[3] = {co[0], co[1], co[2]};
    float value = 1.0f, power = 1.0f, step = powf(lacunarity, -H);
    for (int i = 0; i < (int)octaves; ++i) {
        value *= power * signed_noise_3d(q) + 1.0f;
        power *= step;
        scale_point(q, lacunarity);
    }
    float remainder = octaves - floorf(octaves);
    if (remainder != 0.0f)
        value *= remainder * power * signed_noise_3d(q) + 1.0f;
    return value;
}

/* noise_musgrave_hetero_terrain_3d: each octave is scaled by the value so
 * far, so smooth low areas stay smooth. */
static float musgrave_hetero_terrain(const float co[3], float H, float lacunarity,
                                     float octaves, float offset)
{
    float q[3] = {co[0], co[1], co[2]};
    float step = powf(lacunarity, -H);
    float power = step;
    float value = offset + signed_noise_3d(q);
    scale_point(q, lacunarity);
    for (int i = 1; i < (int)octaves; ++i) {
        float increment = (signed_noise_3d(q) + offset) * power * value;
        value += increment;
        power *= step;
        scale_point(q, lacunarity);
    }
    float remainder = octaves - floorf(octaves);
    if (remainder != 0.0f) {
        float increment = (signed_noise_3d(q) + offset) * power * value;
        value += remainder * increment;
    }
    return value;
}

/* noise_musgrave_hybrid_multi_fractal_3d: additive, each octave weighted by
 * gain times the signal before it (capped at 1), stopping once the weight
 * is negligible. */
static float musgrave_hybrid_multifractal(const float co[3], float H, float lacunarity,
                                          float octaves, float offset, float gain)
{
    float q[3] = {co[0], co[1], co[2]};
    float step = powf(lacunarity, -H);
    float power = 1.0f, value = 0.0f, weight = 1.0f;
    for (int i = 0; weight > 0.001f && i < (int)octaves; ++i) {
        if (weight > 1.0f)
            weight = 1.0f;
        float signal = (signed_noise_3d(q) + offset) * power;
        power *= step;
        value += weight * signal;
        weight *= gain * signal;
        scale_point(q, lacunarity);
    }
    float remainder = octaves - floorf(octaves);
    if (remainder != 0.0f && weight > 0.001f) {
        if (weight > 1.0f)
            weight = 1.0f;
        float signal = (signed_noise_3d(q) + offset) * power;
        value += remainder * weight * signal;
    }
    return value;
}

/* noise_musgrave_ridged_multi_fractal_3d: ridges where the noise crosses 0
 * ((offset - |noise|)^2), each octave weighted by the last signal times
 * gain, clamped to [0, 1]. No fractional octave (as in Cycles). */
static float musgrave_ridged_multifractal(const float co[3], float H, float lacunarity,
                                          float octaves, float offset, float gain)
{
    float q[3] = {co[0], co[1], co[2]};
    float step = powf(lacunarity, -H);
    float power = step;
    float signal = offset - fabsf(signed_noise_3d(q));
    signal *= signal;
    float value = signal;
    for (int i = 1; i < (int)octaves; ++i) {
        scale_point(q, lacunarity);
        float weight = clampf(signal * gain, 0.0f, 1.0f);
        signal = offset - fabsf(signed_noise_3d(q));
        signal *= signal;
        signal *= weight;
        value += signal * power;
        power *= step;
    }
    return value;
}

float sunlit__musgrave_texture(const float p[3], int type, float scale, float detail,
                               float dimension, float lacunarity, float offset, float gain)
{
    /* svm_node_tex_musgrave: the clamps, then co * scale. */
    dimension = fmaxf(dimension, 1e-5f);
    detail = clampf(detail, 0.0f, 15.0f);
    lacunarity = fmaxf(lacunarity, 1e-5f);
    float q[3] = {p[0] * scale, p[1] * scale, p[2] * scale};
    switch (type) {
    case SUNLIT__MUSGRAVE_FBM:
        return musgrave_fbm(q, dimension, lacunarity, detail);
    case SUNLIT__MUSGRAVE_MULTIFRACTAL:
        return musgrave_multifractal(q, dimension, lacunarity, detail);
    case SUNLIT__MUSGRAVE_RIDGED_MULTIFRACTAL:
        return musgrave_ridged_multifractal(q, dimension, lacunarity, detail, offset, gain);
    case SUNLIT__MUSGRAVE_HYBRID_MULTIFRACTAL:
        return musgrave_hybrid_multifractal(q, dimension, lacunarity, detail, offset, gain);
    case SUNLIT__MUSGRAVE_HETERO_TERRAIN:
        return musgrave_hetero_terrain(q, dimension, lacunarity, detail, offset);
    default:
        return 0.0f;
    }
}
