/*
 * eval.c — running a shading program: one function per opcode, each the
 * formula Blender's node has in Cycles (intern/cycles/kernel/svm/ and
 * util/color.h, math_float*.h; Blender 3.4 and 5.0 agree on all of them
 * unless a comment says otherwise), in float as Cycles computes them.
 */
#include "shading.h"
#include "procedural.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PI_F 3.14159265358979323846f

/* ---- helpers (Cycles util/math_float.h semantics) --------------------------- */

static inline float saturatef(float x)
{
    return fminf(fmaxf(x, 0.0f), 1.0f);
}

static inline float safe_divide(float a, float b)
{
    return b != 0.0f ? a / b : 0.0f;
}

/* Cycles' safe_powf: a negative base with a non-integer exponent is 0. */
static inline float safe_powf(float a, float b)
{
    if (a < 0.0f && b != floorf(b))
        return 0.0f;
    return powf(a, b);
}

static inline float safe_logf(float a, float b)
{
    if (a <= 0.0f || b <= 0.0f)
        return 0.0f;
    return safe_divide(logf(a), logf(b));
}

static inline float safe_modulo(float a, float b)
{
    return b != 0.0f ? fmodf(a, b) : 0.0f;
}

static inline float fractf(float a)
{
    return a - floorf(a);
}

/* Cycles' wrapf(value, max, min). */
static inline float wrapf(float value, float max, float min)
{
    float range = max - min;
    return range != 0.0f ? value - range * floorf((value - min) / range) : min;
}

static inline float pingpongf(float a, float b)
{
    return b != 0.0f ? fabsf(fractf((a - b) / (b * 2.0f)) * b * 2.0f - b) : 0.0f;
}

/* Cycles' smoothminf (polynomial smooth minimum, Quilez). */
static inline float smoothminf(float a, float b, float k)
{
    if (k != 0.0f) {
        float h = fmaxf(k - fabsf(a - b), 0.0f) / k;
        return fminf(a, b) - h * h * h * k * (1.0f / 6.0f);
    }
    return fminf(a, b);
}

static inline float signf(float a)
{
    return a > 0.0f ? 1.0f : (a < 0.0f ? -1.0f : 0.0f);
}

static inline float dot3(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void safe_normalize3(float v[3])
{
    float l = sqrtf(dot3(v, v));
    if (l > 0.0f && isfinite(l))
        for (int k = 0; k < 3; ++k)
            v[k] /= l;
    else
        v[0] = v[1] = v[2] = 0.0f;
}

static inline void set4(float o[4], float x, float y, float z, float w)
{
    o[0] = x;
    o[1] = y;
    o[2] = z;
    o[3] = w;
}

/* ---- colour models (Cycles util/color.h) ------------------------------------ */

static void rgb_to_hsv(const float rgb[3], float hsv[3])
{
    float cmax = fmaxf(rgb[0], fmaxf(rgb[1], rgb[2]));
    float cmin = fminf(rgb[0], fminf(rgb[1], rgb[2]));
    float cdelta = cmax - cmin;
    float h = 0.0f, s = 0.0f, v = cmax;
    if (cmax != 0.0f)
        s = cdelta / cmax;
    if (s != 0.0f) {
        float c[3];
        for (int k = 0; k < 3; ++k)
            c[k] = (cmax - rgb[k]) / cdelta;
        if (rgb[0] == cmax)
            h = c[2] - c[1];
        else if (rgb[1] == cmax)
            h = 2.0f + c[0] - c[2];
        else
            h = 4.0f + c[1] - c[0];
        h /= 6.0f;
        if (h < 0.0f)
            h += 1.0f;
    }
    hsv[0] = h;
    hsv[1] = s;
    hsv[2] = v;
}

static void hsv_to_rgb(const float hsv[3], float rgb[3])
{
    float h = hsv[0], s = hsv[1], v = hsv[2];
    if (s == 0.0f) {
        rgb[0] = rgb[1] = rgb[2] = v;
        return;
    }
    if (h == 1.0f)
        h = 0.0f;
    h *= 6.0f;
    float i = floorf(h), f = h - i;
    float p = v * (1.0f - s), q = v * (1.0f - s * f), t = v * (1.0f - s * (1.0f - f));
    switch ((int)i) {
    case 0: rgb[0] = v, rgb[1] = t, rgb[2] = p; break;
    case 1: rgb[0] = q, rgb[1] = v, rgb[2] = p; break;
    case 2: rgb[0] = p, rgb[1] = v, rgb[2] = t; break;
    case 3: rgb[0] = p, rgb[1] = q, rgb[2] = v; break;
    case 4: rgb[0] = t, rgb[1] = p, rgb[2] = v; break;
    default: rgb[0] = v, rgb[1] = p, rgb[2] = q; break;
    }
}

static void rgb_to_hsl(const float rgb[3], float hsl[3])
{
    float cmax = fmaxf(rgb[0], fmaxf(rgb[1], rgb[2]));
    float cmin = fminf(rgb[0], fminf(rgb[1], rgb[2]));
    float l = fminf(1.0f, (cmax + cmin) / 2.0f), h = 0.0f, s = 0.0f;
    if (cmax != cmin) {
        float d = cmax - cmin;
        s = l > 0.5f ? d / (2.0f - cmax - cmin) : d / (cmax + cmin);
        if (cmax == rgb[0])
            h = (rgb[1] - rgb[2]) / d + (rgb[1] < rgb[2] ? 6.0f : 0.0f);
        else if (cmax == rgb[1])
            h = (rgb[2] - rgb[0]) / d + 2.0f;
        else
            h = (rgb[0] - rgb[1]) / d + 4.0f;
        h /= 6.0f;
    }
    hsl[0] = h;
    hsl[1] = s;
    hsl[2] = l;
}

static void hsl_to_rgb(const float hsl[3], float rgb[3])
{
    float h = hsl[0], s = hsl[1], l = hsl[2];
    if (s == 0.0f) {
        rgb[0] = rgb[1] = rgb[2] = l;
        return;
    }
    float n[3] = {fabsf(h * 6.0f - 3.0f) - 1.0f, 2.0f - fabsf(h * 6.0f - 2.0f),
                  2.0f - fabsf(h * 6.0f - 4.0f)};
    float chroma = (1.0f - fabsf(2.0f * l - 1.0f)) * s;
    for (int k = 0; k < 3; ++k)
        rgb[k] = (saturatef(n[k]) - 0.5f) * chroma + l;
}

/* ---- Math (Cycles svm_math_func) ------------------------------------------ */

static float math_op(int op, float a, float b, float c)
{
    switch (op) {
    case SUNLIT_MATH_ADD: return a + b;
    case SUNLIT_MATH_SUBTRACT: return a - b;
    case SUNLIT_MATH_MULTIPLY: return a * b;
    case SUNLIT_MATH_DIVIDE: return safe_divide(a, b);
    case SUNLIT_MATH_MULTIPLY_ADD: return a * b + c;
    case SUNLIT_MATH_POWER: return safe_powf(a, b);
    case SUNLIT_MATH_LOGARITHM: return safe_logf(a, b);
    case SUNLIT_MATH_SQRT: return a > 0.0f ? sqrtf(a) : 0.0f;
    case SUNLIT_MATH_INVERSE_SQRT: return a > 0.0f ? 1.0f / sqrtf(a) : 0.0f;
    case SUNLIT_MATH_ABSOLUTE: return fabsf(a);
    case SUNLIT_MATH_EXPONENT: return expf(a);
    case SUNLIT_MATH_MINIMUM: return fminf(a, b);
    case SUNLIT_MATH_MAXIMUM: return fmaxf(a, b);
    case SUNLIT_MATH_LESS_THAN: return a < b ? 1.0f : 0.0f;
    case SUNLIT_MATH_GREATER_THAN: return a > b ? 1.0f : 0.0f;
    case SUNLIT_MATH_SIGN: return signf(a);
    case SUNLIT_MATH_COMPARE: return fabsf(a - b) <= fmaxf(c, 1e-5f) ? 1.0f : 0.0f;
    case SUNLIT_MATH_SMOOTH_MIN: return smoothminf(a, b, c);
    case SUNLIT_MATH_SMOOTH_MAX: return -smoothminf(-a, -b, c);
    case SUNLIT_MATH_ROUND: return floorf(a + 0.5f);
    case SUNLIT_MATH_FLOOR: return floorf(a);
    case SUNLIT_MATH_CEIL: return ceilf(a);
    case SUNLIT_MATH_TRUNC: return a >= 0.0f ? floorf(a) : ceilf(a);
    case SUNLIT_MATH_FRACT: return fractf(a);
    case SUNLIT_MATH_MODULO: return safe_modulo(a, b);
    case SUNLIT_MATH_FLOORED_MODULO: return b != 0.0f ? a - floorf(a / b) * b : 0.0f;
    case SUNLIT_MATH_WRAP: return wrapf(a, b, c);
    case SUNLIT_MATH_SNAP: return floorf(safe_divide(a, b)) * b;
    case SUNLIT_MATH_PINGPONG: return pingpongf(a, b);
    case SUNLIT_MATH_SINE: return sinf(a);
    case SUNLIT_MATH_COSINE: return cosf(a);
    case SUNLIT_MATH_TANGENT: return tanf(a);
    case SUNLIT_MATH_ARCSINE: return asinf(fminf(fmaxf(a, -1.0f), 1.0f));
    case SUNLIT_MATH_ARCCOSINE: return acosf(fminf(fmaxf(a, -1.0f), 1.0f));
    case SUNLIT_MATH_ARCTANGENT: return atanf(a);
    case SUNLIT_MATH_ARCTAN2: return atan2f(a, b);
    case SUNLIT_MATH_SINH: return sinhf(a);
    case SUNLIT_MATH_COSH: return coshf(a);
    case SUNLIT_MATH_TANH: return tanhf(a);
    case SUNLIT_MATH_RADIANS: return a * (PI_F / 180.0f);
    case SUNLIT_MATH_DEGREES: return a * (180.0f / PI_F);
    default: return 0.0f;
    }
}

/* ---- Vector Math (Cycles svm_vector_math) -------------------------------- */

static void vector_math(int op, const float a[4], const float b[4], const float c[4],
                        float scale, float out[4])
{
    float r[3] = {0.0f, 0.0f, 0.0f}, value = 0.0f;
    int scalar = 0;
    switch (op) {
    case SUNLIT_VMATH_ADD:
        for (int k = 0; k < 3; ++k) r[k] = a[k] + b[k];
        break;
    case SUNLIT_VMATH_SUBTRACT:
        for (int k = 0; k < 3; ++k) r[k] = a[k] - b[k];
        break;
    case SUNLIT_VMATH_MULTIPLY:
        for (int k = 0; k < 3; ++k) r[k] = a[k] * b[k];
        break;
    case SUNLIT_VMATH_DIVIDE:
        for (int k = 0; k < 3; ++k) r[k] = safe_divide(a[k], b[k]);
        break;
    case SUNLIT_VMATH_MULTIPLY_ADD:
        for (int k = 0; k < 3; ++k) r[k] = a[k] * b[k] + c[k];
        break;
    case SUNLIT_VMATH_CROSS_PRODUCT:
        r[0] = a[1] * b[2] - a[2] * b[1];
        r[1] = a[2] * b[0] - a[0] * b[2];
        r[2] = a[0] * b[1] - a[1] * b[0];
        break;
    case SUNLIT_VMATH_PROJECT: {
        float bb = dot3(b, b);
        float f = bb != 0.0f ? dot3(a, b) / bb : 0.0f;
        for (int k = 0; k < 3; ++k) r[k] = b[k] * f;
        break;
    }
    case SUNLIT_VMATH_REFLECT: {
        float n[3] = {b[0], b[1], b[2]};
        safe_normalize3(n);
        float d = dot3(a, n);
        for (int k = 0; k < 3; ++k) r[k] = a[k] - 2.0f * d * n[k];
        break;
    }
    case SUNLIT_VMATH_REFRACT: {
        /* Cycles' refract(incident, normal, eta) with the normal made unit
         * and eta the node's IOR (its Scale socket). */
        float n[3] = {b[0], b[1], b[2]};
        safe_normalize3(n);
        float d = dot3(n, a), eta = scale;
        float k2 = 1.0f - eta * eta * (1.0f - d * d);
        if (k2 >= 0.0f)
            for (int k = 0; k < 3; ++k) r[k] = eta * a[k] - (eta * d + sqrtf(k2)) * n[k];
        break;
    }
    case SUNLIT_VMATH_FACEFORWARD: {
        float s = dot3(c, b) < 0.0f ? 1.0f : -1.0f;
        for (int k = 0; k < 3; ++k) r[k] = s * a[k];
        break;
    }
    case SUNLIT_VMATH_DOT_PRODUCT:
        value = dot3(a, b), scalar = 1;
        break;
    case SUNLIT_VMATH_DISTANCE: {
        float d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
        value = sqrtf(dot3(d, d)), scalar = 1;
        break;
    }
    case SUNLIT_VMATH_LENGTH:
        value = sqrtf(dot3(a, a)), scalar = 1;
        break;
    case SUNLIT_VMATH_SCALE:
        for (int k = 0; k < 3; ++k) r[k] = a[k] * scale;
        break;
    case SUNLIT_VMATH_NORMALIZE:
        for (int k = 0; k < 3; ++k) r[k] = a[k];
        safe_normalize3(r);
        break;
    case SUNLIT_VMATH_ABSOLUTE:
        for (int k = 0; k < 3; ++k) r[k] = fabsf(a[k]);
        break;
    case SUNLIT_VMATH_POWER:
        for (int k = 0; k < 3; ++k) r[k] = safe_powf(a[k], b[k]);
        break;
    case SUNLIT_VMATH_SIGN:
        for (int k = 0; k < 3; ++k) r[k] = signf(a[k]);
        break;
    case SUNLIT_VMATH_MINIMUM:
        for (int k = 0; k < 3; ++k) r[k] = fminf(a[k], b[k]);
        break;
    case SUNLIT_VMATH_MAXIMUM:
        for (int k = 0; k < 3; ++k) r[k] = fmaxf(a[k], b[k]);
        break;
    case SUNLIT_VMATH_FLOOR:
        for (int k = 0; k < 3; ++k) r[k] = floorf(a[k]);
        break;
    case SUNLIT_VMATH_CEIL:
        for (int k = 0; k < 3; ++k) r[k] = ceilf(a[k]);
        break;
    case SUNLIT_VMATH_FRACTION:
        for (int k = 0; k < 3; ++k) r[k] = fractf(a[k]);
        break;
    case SUNLIT_VMATH_MODULO:
        for (int k = 0; k < 3; ++k) r[k] = safe_modulo(a[k], b[k]);
        break;
    case SUNLIT_VMATH_WRAP:
        for (int k = 0; k < 3; ++k) r[k] = wrapf(a[k], b[k], c[k]);
        break;
    case SUNLIT_VMATH_SNAP:
        for (int k = 0; k < 3; ++k) r[k] = floorf(safe_divide(a[k], b[k])) * b[k];
        break;
    case SUNLIT_VMATH_SINE:
        for (int k = 0; k < 3; ++k) r[k] = sinf(a[k]);
        break;
    case SUNLIT_VMATH_COSINE:
        for (int k = 0; k < 3; ++k) r[k] = cosf(a[k]);
        break;
    case SUNLIT_VMATH_TANGENT:
        for (int k = 0; k < 3; ++k) r[k] = tanf(a[k]);
        break;
    default:
        break;
    }
    /* The node's Value output carries the scalar results; its Vector output
     * is then zero (and the Value of a vector result is zero). */
    if (scalar)
        set4(out, value, 0.0f, 0.0f, 0.0f);
    else
        set4(out, r[0], r[1], r[2], 0.0f);
}

/* ---- Mix colour (Cycles svm_mix, kernel/svm/color_util.h) ------------------ */

static void blend(int mode, float t, const float a[3], const float b[3], float out[3])
{
    float tm = 1.0f - t;
    float hsv[3], hsv2[3], tmp[3];
    switch (mode) {
    case SUNLIT_BLEND_MIX:
        for (int k = 0; k < 3; ++k) out[k] = tm * a[k] + t * b[k];
        return;
    case SUNLIT_BLEND_ADD:
        for (int k = 0; k < 3; ++k) out[k] = a[k] + t * b[k];
        return;
    case SUNLIT_BLEND_MULTIPLY:
        for (int k = 0; k < 3; ++k) out[k] = a[k] * (tm + t * b[k]);
        return;
    case SUNLIT_BLEND_SUBTRACT:
        for (int k = 0; k < 3; ++k) out[k] = a[k] - t * b[k];
        return;
    case SUNLIT_BLEND_SCREEN:
        for (int k = 0; k < 3; ++k) out[k] = 1.0f - (tm + t * (1.0f - b[k])) * (1.0f - a[k]);
        return;
    case SUNLIT_BLEND_DIVIDE:
        for (int k = 0; k < 3; ++k) out[k] = b[k] != 0.0f ? tm * a[k] + t * a[k] / b[k] : a[k];
        return;
    case SUNLIT_BLEND_DIFFERENCE:
        for (int k = 0; k < 3; ++k) out[k] = tm * a[k] + t * fabsf(a[k] - b[k]);
        return;
    case SUNLIT_BLEND_EXCLUSION:
        for (int k = 0; k < 3; ++k)
            out[k] = fmaxf(tm * a[k] + t * (a[k] + b[k] - 2.0f * a[k] * b[k]), 0.0f);
        return;
    case SUNLIT_BLEND_DARKEN:
        for (int k = 0; k < 3; ++k) out[k] = tm * a[k] + t * fminf(a[k], b[k]);
        return;
    case SUNLIT_BLEND_LIGHTEN:
        for (int k = 0; k < 3; ++k) out[k] = tm * a[k] + t * fmaxf(a[k], b[k]);
        return;
    case SUNLIT_BLEND_DODGE:
        for (int k = 0; k < 3; ++k) {
            out[k] = a[k];
            if (a[k] != 0.0f) {
                float d = 1.0f - t * b[k];
                out[k] = d <= 0.0f ? 1.0f : fminf(a[k] / d, 1.0f);
            }
        }
        return;
    case SUNLIT_BLEND_BURN:
        for (int k = 0; k < 3; ++k) {
            float d = tm + t * b[k];
            out[k] = d <= 0.0f ? 0.0f : saturatef(1.0f - (1.0f - a[k]) / d);
        }
        return;
    case SUNLIT_BLEND_HUE:
        rgb_to_hsv(b, hsv2);
        memcpy(out, a, 3 * sizeof(float));
        if (hsv2[1] != 0.0f) {
            rgb_to_hsv(a, hsv);
            hsv[0] = hsv2[0];
            hsv_to_rgb(hsv, tmp);
            for (int k = 0; k < 3; ++k) out[k] = tm * a[k] + t * tmp[k];
        }
        return;
    case SUNLIT_BLEND_SATURATION:
        rgb_to_hsv(a, hsv);
        memcpy(out, a, 3 * sizeof(float));
        if (hsv[1] != 0.0f) {
            rgb_to_hsv(b, hsv2);
            hsv[1] = tm * hsv[1] + t * hsv2[1];
            hsv_to_rgb(hsv, out);
        }
        return;
    case SUNLIT_BLEND_VALUE:
        rgb_to_hsv(a, hsv);
        rgb_to_hsv(b, hsv2);
        hsv[2] = tm * hsv[2] + t * hsv2[2];
        hsv_to_rgb(hsv, out);
        return;
    case SUNLIT_BLEND_COLOR:
        rgb_to_hsv(b, hsv2);
        memcpy(out, a, 3 * sizeof(float));
        if (hsv2[1] != 0.0f) {
            rgb_to_hsv(a, hsv);
            hsv[0] = hsv2[0];
            hsv[1] = hsv2[1];
            hsv_to_rgb(hsv, tmp);
            for (int k = 0; k < 3; ++k) out[k] = tm * a[k] + t * tmp[k];
        }
        return;
    case SUNLIT_BLEND_SOFT_LIGHT:
        for (int k = 0; k < 3; ++k) {
            float scr = 1.0f - (1.0f - b[k]) * (1.0f - a[k]);
            out[k] = tm * a[k] + t * ((1.0f - a[k]) * b[k] * a[k] + a[k] * scr);
        }
        return;
    case SUNLIT_BLEND_LINEAR_LIGHT:
        for (int k = 0; k < 3; ++k) out[k] = a[k] + t * (2.0f * b[k] - 1.0f);
        return;
    case SUNLIT_BLEND_OVERLAY:
        for (int k = 0; k < 3; ++k)
            out[k] = a[k] < 0.5f ? a[k] * (tm + 2.0f * t * b[k])
                                 : 1.0f - (tm + 2.0f * t * (1.0f - b[k])) * (1.0f - a[k]);
        return;
    default:
        memcpy(out, a, 3 * sizeof(float));
    }
}

/* ---- smooth steps (Cycles util/math_float.h) ------------------------------ */

static float smoothstep(float e0, float e1, float x)
{
    if (x < e0)
        return 0.0f;
    if (x >= e1)
        return 1.0f;
    float t = (x - e0) / (e1 - e0);
    return (3.0f - 2.0f * t) * (t * t);
}

static float smootherstep(float e0, float e1, float x)
{
    x = saturatef(safe_divide(x - e0, e1 - e0));
    return x * x * x * (x * (x * 6.0f - 15.0f) + 10.0f);
}

/* Map Range, float (Cycles svm_node_map_range). */
static float map_range(int mode, float value, const float r[4], float steps, int clamp)
{
    float from_min = r[0], from_max = r[1], to_min = r[2], to_max = r[3], factor;
    switch (mode) {
    case 1:
        factor = safe_divide(value - from_min, from_max - from_min);
        factor = steps > 0.0f ? floorf(factor * (steps + 1.0f)) / steps : 0.0f;
        break;
    case 2:
        factor = from_min > from_max ? 1.0f - smoothstep(from_max, from_min, value)
                                     : smoothstep(from_min, from_max, value);
        break;
    case 3:
        factor = from_min > from_max ? 1.0f - smootherstep(from_max, from_min, value)
                                     : smootherstep(from_min, from_max, value);
        break;
    default:
        factor = safe_divide(value - from_min, from_max - from_min);
    }
    float result = to_min + factor * (to_max - to_min);
    if (clamp && mode <= 1)
        result = to_max > to_min ? fminf(fmaxf(result, to_min), to_max)
                                 : fminf(fmaxf(result, to_max), to_min);
    return result;
}

/* ---- tables (Cycles rgb_ramp_lookup, kernel/svm/ramp.h) -------------------- */

static void table_lookup(const float *table, int size, float f, int interpolate,
                         int extrapolate, int channel, float *out)
{
    if (extrapolate && (f < 0.0f || f > 1.0f)) {
        float t0, dy;
        if (f < 0.0f) {
            t0 = table[channel];
            dy = t0 - table[4 + channel];
            f = -f;
        } else {
            t0 = table[4 * (size - 1) + channel];
            dy = t0 - table[4 * (size - 2) + channel];
            f = f - 1.0f;
        }
        *out = t0 + dy * f * (float)(size - 1);
        return;
    }
    f = saturatef(f) * (float)(size - 1);
    int i = (int)f;
    if (i < 0)
        i = 0;
    if (i > size - 1)
        i = size - 1;
    float t = f - (float)i;
    float r = table[4 * i + channel];
    if (interpolate && t > 0.0f && i + 1 < size)
        r = (1.0f - t) * r + t * table[4 * (i + 1) + channel];
    *out = r;
}

/* ---- Mapping (Cycles svm_mapping, util/transform.h euler_to_transform) ------ */

/* The rotation matrix of XYZ Euler angles (applied X, then Y, then Z). */
static void euler_matrix(const float e[3], float m[9])
{
    float cx = cosf(e[0]), cy = cosf(e[1]), cz = cosf(e[2]);
    float sx = sinf(e[0]), sy = sinf(e[1]), sz = sinf(e[2]);
    m[0] = cy * cz, m[1] = sy * sx * cz - cx * sz, m[2] = sy * cx * cz + sx * sz;
    m[3] = cy * sz, m[4] = sy * sx * sz + cx * cz, m[5] = sy * cx * sz - sx * cz;
    m[6] = -sy, m[7] = cy * sx, m[8] = cy * cx;
}

static void mapping(int mode, const float v[4], const float loc[4], const float rot[4],
                    const float scale[4], float out[4])
{
    float m[9], t[3], r[3];
    euler_matrix(rot, m);
    switch (mode) {
    case 1: /* texture: the inverse of point */
        for (int k = 0; k < 3; ++k)
            t[k] = v[k] - loc[k];
        for (int k = 0; k < 3; ++k) /* transposed rotation */
            r[k] = safe_divide(m[k] * t[0] + m[3 + k] * t[1] + m[6 + k] * t[2], scale[k]);
        break;
    case 2: /* vector */
    case 0: /* point */
        for (int k = 0; k < 3; ++k)
            t[k] = v[k] * scale[k];
        for (int k = 0; k < 3; ++k)
            r[k] = m[3 * k] * t[0] + m[3 * k + 1] * t[1] + m[3 * k + 2] * t[2] +
                   (mode == 0 ? loc[k] : 0.0f);
        break;
    default: /* normal */
        for (int k = 0; k < 3; ++k)
            t[k] = safe_divide(v[k], scale[k]);
        for (int k = 0; k < 3; ++k)
            r[k] = m[3 * k] * t[0] + m[3 * k + 1] * t[1] + m[3 * k + 2] * t[2];
        safe_normalize3(r);
    }
    set4(out, r[0], r[1], r[2], 0.0f);
}

/* ---- Fresnel and Layer Weight (Cycles svm/fresnel.h) ----------------------- */

/* Cycles' fresnel_dielectric_cos (unpolarised, exact). */
static float fresnel_dielectric_cos(float cosi, float eta)
{
    float c = fabsf(cosi);
    float g = eta * eta - 1.0f + c * c;
    if (g > 0.0f) {
        g = sqrtf(g);
        float a = (g - c) / (g + c);
        float b = (c * (g + c) - 1.0f) / (c * (g - c) + 1.0f);
        return 0.5f * a * a * (1.0f + b * b);
    }
    return 1.0f;
}

static const float *normal_or_shading(const sunlit__shading_point *sp, const float *reg)
{
    return reg ? reg : sp->normal;
}

/* ---- Normal Map (Cycles svm_node_normal_map) ------------------------------- */

/* Cycles' Tangent node (kernel/svm/tex_coord.h, svm_node_tangent): a
 * direction D (radial about an object axis through the generated
 * coordinates g, taken to the world as normals are, or a world direction
 * as given), made perpendicular to the interpolated normal N:
 * N x normalize(D x N). */
static void tangent(const sunlit__shading_point *sp, int mode, const float g[4], float out[4])
{
    float d[3];
    if (mode == 3) {
        memcpy(d, g, sizeof d);
    } else {
        float o[3];
        if (mode == 0)
            o[0] = 0.0f, o[1] = -(g[2] - 0.5f), o[2] = g[1] - 0.5f;
        else if (mode == 1)
            o[0] = -(g[2] - 0.5f), o[1] = 0.0f, o[2] = g[0] - 0.5f;
        else
            o[0] = -(g[1] - 0.5f), o[1] = g[0] - 0.5f, o[2] = 0.0f;
        const float *m = sp->object_normal_to_world;
        for (int k = 0; k < 3; ++k)
            d[k] = m[3 * k] * o[0] + m[3 * k + 1] * o[1] + m[3 * k + 2] * o[2];
    }
    const float *n = sp->normal;
    float c[3] = {d[1] * n[2] - d[2] * n[1], d[2] * n[0] - d[0] * n[2],
                  d[0] * n[1] - d[1] * n[0]};
    float len = sqrtf(dot3(c, c));
    if (!(len > 0.0f) || !isfinite(len)) {
        set4(out, 0.0f, 0.0f, 0.0f, 0.0f);
        return;
    }
    for (int k = 0; k < 3; ++k)
        c[k] /= len;
    set4(out, n[1] * c[2] - n[2] * c[1], n[2] * c[0] - n[0] * c[2], n[0] * c[1] - n[1] * c[0],
         0.0f);
}

static void normal_map(const sunlit__shading_point *sp, const sunlit_shader *s,
                       const sunlit_shader_op *op, const float colour[4], float strength,
                       float out[4])
{
    float c[3], n[3];
    for (int k = 0; k < 3; ++k)
        c[k] = 2.0f * (colour[k] - 0.5f);
    /* The normal on the face's front side: Cycles builds the map's frame
     * from the unflipped interpolated normal, then flips for backfaces. */
    float front[3];
    float side = sp->backfacing ? -1.0f : 1.0f;
    for (int k = 0; k < 3; ++k)
        front[k] = side * sp->normal[k];
    if (op->mode == 0) {
        float t[4];
        if (!sp->read_attribute ||
            !sp->read_attribute(sp->attribute_context, s->attribute_hashes[op->resource], 1, 0,
                                t)) {
            /* No tangent: Cycles outputs a zero normal, which its closure
             * setup replaces by the shading normal. */
            set4(out, sp->normal[0], sp->normal[1], sp->normal[2], 0.0f);
            return;
        }
        float sign = t[3] < 0.0f ? -1.0f : 1.0f;
        float b[3] = {sign * (front[1] * t[2] - front[2] * t[1]),
                      sign * (front[2] * t[0] - front[0] * t[2]),
                      sign * (front[0] * t[1] - front[1] * t[0])};
        for (int k = 0; k < 3; ++k)
            n[k] = c[0] * t[k] + c[1] * b[k] + c[2] * front[k];
    } else {
        if (op->mode == 3 || op->mode == 4) { /* Blender's own convention */
            c[1] = -c[1];
            c[2] = -c[2];
        }
        if (op->mode == 1 || op->mode == 3) { /* object space -> world */
            const float *m = sp->object_normal_to_world;
            for (int k = 0; k < 3; ++k)
                n[k] = m[3 * k] * c[0] + m[3 * k + 1] * c[1] + m[3 * k + 2] * c[2];
        } else {
            memcpy(n, c, sizeof n);
        }
    }
    safe_normalize3(n);
    if (sp->backfacing)
        for (int k = 0; k < 3; ++k)
            n[k] = -n[k];
    if (strength != 1.0f) {
        strength = fmaxf(strength, 0.0f);
        for (int k = 0; k < 3; ++k)
            n[k] = sp->normal[k] + (n[k] - sp->normal[k]) * strength;
        safe_normalize3(n);
    }
    if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f)
        memcpy(n, sp->normal, sizeof n);
    set4(out, n[0], n[1], n[2], 0.0f);
}

/* ---- Bump (Cycles svm_node_set_bump, kernel/svm/bump.h) --------------------- */

/* The surface gradient of the height sampled at the hit and at the two
 * offsets dP (Mikkelsen, "Bump Mapping Unparametrized Surfaces on the GPU",
 * 2010, as Cycles does): heights (h, h_x, h_y) in h[0..2], (strength,
 * distance) in sd[0..1], the normal to perturb (NULL: the shading normal);
 * mode 1 inverts. The result is bent by the tracer's
 * ensure_valid_reflection like every program normal. */
static void bump(const sunlit__shading_point *sp, const sunlit_shader_op *op, const float h[4],
                 const float sd[4], const float *normal, float out[4])
{
    const float *n = normal ? normal : sp->normal;
    const float *dx = sp->dP[0], *dy = sp->dP[1];
    float rx[3] = {dy[1] * n[2] - dy[2] * n[1], dy[2] * n[0] - dy[0] * n[2],
                   dy[0] * n[1] - dy[1] * n[0]};
    float ry[3] = {n[1] * dx[2] - n[2] * dx[1], n[2] * dx[0] - n[0] * dx[2],
                   n[0] * dx[1] - n[1] * dx[0]};
    float det = dot3(dx, rx);
    float g[3];
    for (int k = 0; k < 3; ++k)
        g[k] = (h[1] - h[0]) * rx[k] + (h[2] - h[0]) * ry[k];
    float strength = fmaxf(sd[0], 0.0f), distance = (op->mode & 1) ? -sd[1] : sd[1];
    float r[3];
    for (int k = 0; k < 3; ++k)
        r[k] = fabsf(det) * n[k] - distance * signf(det) * g[k];
    safe_normalize3(r);
    if (r[0] == 0.0f && r[1] == 0.0f && r[2] == 0.0f) {
        set4(out, n[0], n[1], n[2], 0.0f);
        return;
    }
    for (int k = 0; k < 3; ++k)
        r[k] = strength * r[k] + (1.0f - strength) * n[k];
    safe_normalize3(r);
    set4(out, r[0], r[1], r[2], 0.0f);
}

/* ---- Checker and Gradient (Cycles svm/checker.h, gradient.h) ---------------- */

static float checker(const float v[4], float scale)
{
    float p[3];
    for (int k = 0; k < 3; ++k) /* Cycles' guard against unit-coordinate flicker */
        p[k] = (v[k] * scale + 0.000001f) * 0.999999f;
    int xi = abs((int)floorf(p[0])), yi = abs((int)floorf(p[1])), zi = abs((int)floorf(p[2]));
    return ((xi % 2 == yi % 2) == (zi % 2)) ? 1.0f : 0.0f;
}

static float gradient(int mode, const float p[4])
{
    float x = p[0], y = p[1], z = p[2], r;
    switch (mode) {
    case 0: return x;
    case 1: r = fmaxf(x, 0.0f); return r * r;
    case 2: {
        r = fminf(fmaxf(x, 0.0f), 1.0f);
        float t = r * r;
        return 3.0f * t - 2.0f * t * r;
    }
    case 3: return (x + y) * 0.5f;
    case 4: r = fmaxf(0.999999f - sqrtf(x * x + y * y + z * z), 0.0f); return r;
    case 5: r = fmaxf(0.999999f - sqrtf(x * x + y * y + z * z), 0.0f); return r * r;
    default: return atan2f(y, x) / (2.0f * PI_F) + 0.5f;
    }
}

/* ---- UDIM tiles (Blender's tiled images) ----------------------------------- */

/* The tile of (u, v) is 1001 + floor(u) + 10 floor(v) (Blender's UDIM
 * numbering: ten tiles a row, u in [0, 10)); its texture is read at the
 * fractional UV. No such tile: (0, 0, 0, 0), as Cycles reads a missing
 * tile. */
static void udim_lookup(const sunlit_shader *s, const sunlit_shader_op *op, float u, float v,
                        float out[4])
{
    set4(out, 0.0f, 0.0f, 0.0f, 0.0f);
    float fu = floorf(u), fv = floorf(v);
    if (!(fu >= 0.0f && fu < 10.0f && fv >= 0.0f && fv < 10.0f))
        return;
    float tile = 1001.0f + fu + 10.0f * fv;
    const float *table = s->data + op->resource;
    int n = (int)table[0];
    for (int k = 0; k < n; ++k)
        if (table[1 + 2 * k] == tile) {
            sunlit__texture_lookup_f(s->textures[(int)table[2 + 2 * k]], u - fu, v - fv,
                                     sunlit__image_interpolation(op->mode),
                                     sunlit__image_extension(op->mode), out);
            return;
        }
}

/* ---- the interpreter -------------------------------------------------------- */

static const float zero4[4] = {0.0f, 0.0f, 0.0f, 0.0f};

static void read_input(const sunlit__shading_point *sp, int which, float out[4])
{
    const float *v = zero4;
    switch (which) {
    case SUNLIT_INPUT_POSITION: v = sp->position; break;
    case SUNLIT_INPUT_NORMAL: v = sp->normal; break;
    case SUNLIT_INPUT_GEOMETRIC_NORMAL: v = sp->geometric_normal; break;
    case SUNLIT_INPUT_INCOMING: v = sp->incoming; break;
    case SUNLIT_INPUT_UV: set4(out, sp->uv[0], sp->uv[1], 0.0f, 0.0f); return;
    case SUNLIT_INPUT_OBJECT: v = sp->object_position; break;
    case SUNLIT_INPUT_GENERATED: v = sp->generated; break;
    case SUNLIT_INPUT_OBJECT_NORMAL: v = sp->object_normal; break;
    case SUNLIT_INPUT_BACKFACING: {
        float b = sp->backfacing ? 1.0f : 0.0f;
        set4(out, b, b, b, b);
        return;
    }
    default: break;
    }
    set4(out, v[0], v[1], v[2], 0.0f);
}

void sunlit__shader_run(const sunlit_shader *s, const sunlit__shading_point *sp,
                        float (*regs)[4])
{
    memset(regs, 0, (size_t)s->register_count * sizeof *regs);
    for (int i = 0; i < s->op_count; ++i) {
        const sunlit_shader_op *op = &s->ops[i];
        const float *a = op->in[0] >= 0 ? regs[op->in[0]] : zero4;
        const float *b = op->in[1] >= 0 ? regs[op->in[1]] : zero4;
        const float *c = op->in[2] >= 0 ? regs[op->in[2]] : zero4;
        const float *d = op->in[3] >= 0 ? regs[op->in[3]] : zero4;
        float out[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        switch (op->opcode) {
        case SUNLIT_OP_CONSTANT:
            memcpy(out, op->constant, sizeof out);
            break;
        case SUNLIT_OP_INPUT: {
            int shift = (int)op->constant[0];
            if (shift && sp->read_shifted_input)
                sp->read_shifted_input(sp->attribute_context, op->mode, shift, out);
            else
                read_input(sp, op->mode, out);
            break;
        }
        case SUNLIT_OP_ATTRIBUTE:
            if (sp->read_attribute)
                sp->read_attribute(sp->attribute_context, s->attribute_hashes[op->resource],
                                   op->mode, (int)op->constant[0], out);
            break;
        case SUNLIT_OP_BUMP:
            bump(sp, op, a, b, op->in[2] >= 0 ? c : NULL, out);
            break;
        case SUNLIT_OP_IMAGE:
            if (sunlit__image_is_udim(op->mode))
                udim_lookup(s, op, a[0], a[1], out);
            else
                sunlit__texture_lookup_f(s->textures[op->resource], a[0], a[1],
                                         sunlit__image_interpolation(op->mode),
                                         sunlit__image_extension(op->mode), out);
            break;
        case SUNLIT_OP_MATH: {
            float v = math_op(op->mode, a[0], b[0], c[0]);
            if (op->constant[0] != 0.0f)
                v = saturatef(v);
            set4(out, v, v, v, v);
            break;
        }
        case SUNLIT_OP_VECTOR_MATH:
            vector_math(op->mode, a, b, c, d[0], out);
            break;
        case SUNLIT_OP_MIX_COLOR: {
            float t = op->constant[0] != 0.0f ? saturatef(a[0]) : a[0];
            blend(op->mode, t, b, c, out);
            if (op->constant[1] != 0.0f)
                for (int k = 0; k < 3; ++k)
                    out[k] = saturatef(out[k]);
            out[3] = b[3];
            break;
        }
        case SUNLIT_OP_MIX_LINEAR:
            for (int k = 0; k < 4; ++k)
                out[k] = b[k] + (c[k] - b[k]) * a[k];
            break;
        case SUNLIT_OP_SWIZZLE:
            for (int k = 0; k < 4; ++k)
                out[k] = op->in[k] >= 0 ? regs[op->in[k]][(op->mode >> (2 * k)) & 3] : 0.0f;
            break;
        case SUNLIT_OP_COLOR_MODEL:
            switch (op->mode) {
            case 0: rgb_to_hsv(a, out); break;
            case 1: hsv_to_rgb(a, out); break;
            case 2: rgb_to_hsl(a, out); break;
            default: hsl_to_rgb(a, out); break;
            }
            out[3] = a[3];
            break;
        case SUNLIT_OP_HUE_SATURATION: {
            /* Cycles svm_node_hsv: the factor mixes with the input, and
             * the result is kept non-negative (oversaturation). */
            float hsv[3], rgb[3];
            rgb_to_hsv(b, hsv);
            hsv[0] = fractf(hsv[0] + a[0] + 0.5f);
            hsv[1] = saturatef(hsv[1] * a[1]);
            hsv[2] *= a[2];
            hsv_to_rgb(hsv, rgb);
            for (int k = 0; k < 3; ++k)
                out[k] = fmaxf(a[3] * rgb[k] + (1.0f - a[3]) * b[k], 0.0f);
            out[3] = b[3];
            break;
        }
        case SUNLIT_OP_BRIGHT_CONTRAST: {
            float m = 1.0f + b[1], o = b[0] - b[1] * 0.5f;
            for (int k = 0; k < 3; ++k)
                out[k] = fmaxf(m * a[k] + o, 0.0f);
            out[3] = a[3];
            break;
        }
        case SUNLIT_OP_GAMMA:
            for (int k = 0; k < 3; ++k)
                out[k] = b[0] == 0.0f ? 1.0f : (a[k] > 0.0f ? powf(a[k], b[0]) : a[k]);
            out[3] = a[3];
            break;
        case SUNLIT_OP_INVERT:
            for (int k = 0; k < 3; ++k)
                out[k] = (1.0f - a[0]) * b[k] + a[0] * (1.0f - b[k]);
            out[3] = b[3];
            break;
        case SUNLIT_OP_MAP_RANGE: {
            float v = map_range(op->mode, a[0], b, c[0], op->constant[0] != 0.0f);
            set4(out, v, v, v, v);
            break;
        }
        case SUNLIT_OP_CLAMP: {
            float lo = b[0], hi = b[1];
            if (op->mode == 1 && lo > hi) {
                float t = lo;
                lo = hi;
                hi = t;
            }
            float v = fminf(fmaxf(a[0], lo), hi);
            set4(out, v, v, v, v);
            break;
        }
        case SUNLIT_OP_COLOR_RAMP: {
            int n = (int)op->constant[0];
            const float *table = s->data + op->resource;
            for (int k = 0; k < 4; ++k)
                table_lookup(table, n, a[0], op->mode == 0, 0, k, &out[k]);
            break;
        }
        case SUNLIT_OP_CURVES: {
            int n = (int)op->constant[0];
            const float *table = s->data + op->resource;
            float lo = op->constant[1], range = op->constant[2] - op->constant[1];
            for (int k = 0; k < 3; ++k) {
                float curve;
                table_lookup(table, n, (b[k] - lo) / range, 1, 1, k, &curve);
                out[k] = b[k] + a[0] * (curve - b[k]);
            }
            out[3] = b[3];
            break;
        }
        case SUNLIT_OP_NORMAL_MAP:
            normal_map(sp, s, op, a, op->in[1] >= 0 ? b[0] : 1.0f, out);
            break;
        case SUNLIT_OP_TANGENT:
            tangent(sp, op->mode, a, out);
            break;
        case SUNLIT_OP_FRESNEL: {
            const float *n = normal_or_shading(sp, op->in[1] >= 0 ? b : NULL);
            float eta = fmaxf(a[0], 1e-5f);
            eta = sp->backfacing ? 1.0f / eta : eta;
            float f = fresnel_dielectric_cos(dot3(sp->incoming, n), eta);
            set4(out, f, f, f, f);
            break;
        }
        case SUNLIT_OP_LAYER_WEIGHT: {
            const float *n = normal_or_shading(sp, op->in[1] >= 0 ? b : NULL);
            float blend_in = a[0];
            float eta = fmaxf(1.0f - blend_in, 1e-5f);
            eta = sp->backfacing ? eta : 1.0f / eta;
            float cosi = dot3(sp->incoming, n);
            float fresnel = fresnel_dielectric_cos(cosi, eta);
            float facing = fabsf(cosi);
            if (blend_in != 0.5f) {
                float bl = fminf(fmaxf(blend_in, 0.0f), 1.0f - 1e-5f);
                bl = bl < 0.5f ? 2.0f * bl : 0.5f / (1.0f - bl);
                facing = powf(facing, bl);
            }
            set4(out, fresnel, 1.0f - facing, 0.0f, 0.0f);
            break;
        }
        case SUNLIT_OP_MAPPING:
            mapping(op->mode, a, b, c, d, out);
            break;
        case SUNLIT_OP_CHECKER: {
            float f = checker(a, d[0]);
            const float *col = f == 1.0f ? b : c;
            set4(out, col[0], col[1], col[2], f);
            break;
        }
        case SUNLIT_OP_GRADIENT: {
            float f = saturatef(gradient(op->mode, a));
            set4(out, f, f, f, f);
            break;
        }
        case SUNLIT_OP_NOISE: {
            float fac, col[3];
            float lacunarity = op->in[2] >= 0 ? c[0] : 2.0f;
            sunlit__noise_texture(a, b[0], b[1], b[2], lacunarity, b[3], op->mode & 1, &fac,
                                  col);
            set4(out, col[0], col[1], col[2], fac);
            break;
        }
        case SUNLIT_OP_VORONOI: {
            float distance, col[3], pos[3];
            /* Blender 5.0 changed the cells' hash (procedural.h). */
            if ((op->mode >> 8) & 1)
                sunlit__voronoi_f1_blender5(a, b[0], b[1], b[2], op->mode & 15, &distance, col,
                                            pos);
            else
                sunlit__voronoi_f1(a, b[0], b[1], b[2], op->mode & 15, &distance, col, pos);
            const float *v = ((op->mode >> 4) & 15) ? pos : col;
            set4(out, v[0], v[1], v[2], distance);
            break;
        }
        case SUNLIT_OP_WAVE: {
            float f = sunlit__wave_texture(a, op->mode & 15, (op->mode >> 4) & 15,
                                           op->mode >> 8, b[0], b[1], b[2], b[3], c[0], c[1]);
            set4(out, f, f, f, f);
            break;
        }
        case SUNLIT_OP_BRICK: {
            const float *q = s->data + op->resource;
            float col[3], fac;
            sunlit__brick_texture(a, b, c, d, q[0], q[1], q[2], q[3], q[4], q[5],
                                  op->constant[0], (int)op->constant[1], op->constant[2],
                                  (int)op->constant[3], col, &fac);
            set4(out, col[0], col[1], col[2], fac);
            break;
        }
        case SUNLIT_OP_MUSGRAVE: {
            float f = sunlit__musgrave_texture(a, op->mode, b[0], b[1], b[2], b[3], c[0], c[1]);
            set4(out, f, f, f, f);
            break;
        }
        default:
            break;
        }
        memcpy(regs[op->out], out, sizeof out);
    }
}

void sunlit__shader_prefetch_uv(const sunlit_shader *s, const float uv[2])
{
    for (int k = 0; k < s->uv_image_count; ++k) {
        const sunlit_shader_op *op = &s->ops[s->uv_images[k]];
        sunlit__texture_prefetch(s->textures[op->resource], uv[0], uv[1],
                                 sunlit__image_interpolation(op->mode),
                                 sunlit__image_extension(op->mode));
    }
}

/* ---- bent normals (Cycles ensure_valid_reflection) ------------------------- */

void sunlit__ensure_valid_reflection(const float ng[3], const float wo[3], float n[3])
{
    /* The reflection of wo about n must lie at least this far above the
     * surface (Cycles: min(0.9 ng.wo, 0.01)): never shallower than the
     * view itself, and a little margin. */
    float ndi = dot3(n, wo);
    float r_z = 2.0f * ndi * dot3(n, ng) - dot3(wo, ng);
    float threshold = fminf(0.9f * dot3(ng, wo), 0.01f);
    if (r_z >= threshold)
        return;
    /* In the frame with z = ng and n in the x-z plane, find the n' (unit,
     * in that plane, rotated towards ng) whose reflection of wo has height
     * exactly `threshold`: with a = ix^2 + iz^2 the quartic
     * 4 a z^4 - 2 b z^2 + c = 0 in z = n'.z gives
     * z^2 = (c +- sqrt(ix^2 (a - t^2))) / (2 a), c = iz t + a. */
    float nz = dot3(n, ng);
    float x[3] = {n[0] - nz * ng[0], n[1] - nz * ng[1], n[2] - nz * ng[2]};
    safe_normalize3(x);
    float ix = dot3(wo, x), iz = dot3(wo, ng);
    float a = ix * ix + iz * iz;
    if (!(a > 0.0f)) {
        memcpy(n, ng, 3 * sizeof(float));
        return;
    }
    float root = ix * ix * (a - threshold * threshold);
    root = root > 0.0f ? sqrtf(root) : 0.0f;
    float cc = iz * threshold + a;
    float fac = 0.5f / a;
    float z1 = fac * (root + cc), z2 = fac * (-root + cc);
    int valid1 = z1 > 1e-5f && z1 <= 1.0f + 1e-5f;
    int valid2 = z2 > 1e-5f && z2 <= 1.0f + 1e-5f;
    float nx_new, nz_new;
    if (valid1 && valid2) {
        float n1x = sqrtf(fmaxf(1.0f - z1, 0.0f)), n1z = sqrtf(z1);
        float n2x = sqrtf(fmaxf(1.0f - z2, 0.0f)), n2z = sqrtf(z2);
        float r1 = 2.0f * (n1x * ix + n1z * iz) * n1z - iz;
        float r2 = 2.0f * (n2x * ix + n2z * iz) * n2z - iz;
        valid1 = r1 >= 1e-5f;
        valid2 = r2 >= 1e-5f;
        /* Both lift the reflection: the one that bends least; else the
         * one that lifts it most. */
        int first = (valid1 && valid2) ? r1 < r2 : r1 > r2;
        nx_new = first ? n1x : n2x;
        nz_new = first ? n1z : n2z;
    } else if (valid1 || valid2) {
        float z = valid1 ? z1 : z2;
        nx_new = sqrtf(fmaxf(1.0f - z, 0.0f));
        nz_new = sqrtf(z);
    } else {
        memcpy(n, ng, 3 * sizeof(float));
        return;
    }
    for (int k = 0; k < 3; ++k)
        n[k] = nx_new * x[k] + nz_new * ng[k];
    safe_normalize3(n);
}
