/*
 * lamps.c — Blender's lamps (sunlit_lamp_params): checked, prepared in the
 * world frame, sampled for next-event estimation and hit by BSDF-sampled
 * rays. Conventions are Cycles' (docs/rendering.md, "Lamps"):
 *
 *   POINT, SPOT  radiant intensity I = colour x power / (4 pi) per sr; a
 *                radius r > 0 spreads it over a sphere of uniform radiance
 *                L = I / (pi r^2), which seen from distance d >> r gives
 *                the irradiance I / d^2 (Cycles kernel/light/point.h and
 *                scene/light.cpp: eval_fac = 1 / (4 pi) x 1 / (pi r^2)).
 *   SPOT         the point lamp times Cycles' smoothstep mask about the
 *                lamp's -Z (kernel/light/spot.h, spot_light_attenuation):
 *                smoothstep((cos a - cos(h)) / ((1 - cos h) blend)), h half
 *                the spot size, a the angle from the axis of the direction
 *                from the lamp to the lit point; blend 0 = a hard edge.
 *   AREA         one-sided (towards the lamp's -Z), uniform radiance
 *                L = colour x power / (4 A), A its area (Cycles
 *                kernel/light/area.h: eval_fac = 0.25 / A, with the default
 *                spread of 180 degrees): a Lambertian emitter of flux
 *                pi A L = (pi / 4) power.
 *   SUN          a parallel light (environment.h) of irradiance
 *                colour x power at normal incidence, uniform in a cone of
 *                half-angle angle / 2 about the lamp's +Z.
 *
 * Sampling: a sphere lamp by the cone it subtends (uniform in solid angle,
 * PBRT 3rd ed. 14.2.2, as Cycles); an area lamp by area, uniform over the
 * rectangle or the disk (its solid-angle density dist^2 / (cos A)). Area
 * sampling is simple and exact; its variance grows only for points very
 * close to a large lamp, which car scenes (lamps metres away, headlights
 * small) rarely have.
 */
#include "scene_internal.h"
#include "../environment/environment.h"

#include <math.h>
#include <string.h>

#define PI_F 3.14159265358979323846f

/* The most a lamp's colour x power may be (see sunlit__lamp_check). */
#define LAMP_MAX_EMISSION 1e30

static int in_range(double x, double lo, double hi)
{
    return x >= lo && x <= hi; /* false for NaN */
}

void sunlit_lamp_params_init(sunlit_lamp_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->type = SUNLIT_LAMP_POINT;
    params->lamp_to_world[0] = params->lamp_to_world[5] = params->lamp_to_world[10] =
        params->lamp_to_world[15] = 1.0;
    params->color_rgb[0] = params->color_rgb[1] = params->color_rgb[2] = 1.0;
    params->power = 0.0;
    params->radius = 0.0;
    params->spot_size_deg = 45.0;
    params->spot_blend = 0.15;
    params->size_x = params->size_y = 1.0;
    params->angle_deg = 0.526; /* the sun's mean angular diameter, degrees */
    params->visible_to_camera = 0;
}

/* Column k of the 3x3 part of a row-major 4x4. */
static void column(const double m[16], int k, double c[3])
{
    c[0] = m[k];
    c[1] = m[4 + k];
    c[2] = m[8 + k];
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

sunlit_status sunlit__lamp_check(const sunlit_lamp_params *p, const char *fn)
{
    if ((int)p->type < 0 || (int)p->type > SUNLIT_LAMP_SUN)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: unknown lamp type %d", fn,
                            (int)p->type);
    const double *m = p->lamp_to_world;
    for (int k = 0; k < 16; ++k)
        if (!isfinite(m[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: lamp_to_world[%d] = %g is not finite", fn, k, m[k]);
    if (fabs(m[12]) > 1e-9 || fabs(m[13]) > 1e-9 || fabs(m[14]) > 1e-9 ||
        fabs(m[15] - 1.0) > 1e-9)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: lamp_to_world's last row is not (0, 0, 0, 1)", fn);
    double c[3][3];
    for (int k = 0; k < 3; ++k)
        column(m, k, c[k]);
    double s = sqrt(dot3(c[0], c[0]));
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double want = i == j ? s * s : 0.0;
            if (!(s > 1e-12) || fabs(dot3(c[i], c[j]) - want) > 1e-4 * s * s)
                return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                    "%s: lamp_to_world is not a rotation with a uniform scale "
                                    "(columns %d and %d: dot %g, expected %g)",
                                    fn, i, j, dot3(c[i], c[j]), want);
        }
    for (int k = 0; k < 3; ++k)
        if (!in_range(p->color_rgb[k], 0.0, 1e30))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: color_rgb[%d] = %g, expected finite and >= 0", fn, k,
                                p->color_rgb[k]);
    if (!in_range(p->power, 0.0, 1e30))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: power = %g, expected finite and >= 0", fn, p->power);
    /* The emission itself is bounded too: the integrator carries radiance
     * in float (at most FLT_MAX = 3.4e38), and a term past it is dropped
     * (black, not bright). 1e30 leaves eight orders of magnitude for the
     * geometric factors (1 / r^2, 1 / pdf) of the paths that carry it. */
    for (int k = 0; k < 3; ++k)
        if (!(p->color_rgb[k] * p->power <= LAMP_MAX_EMISSION))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: color_rgb[%d] x power = %g x %g exceeds %g", fn, k,
                                p->color_rgb[k], p->power, LAMP_MAX_EMISSION);
    if ((p->type == SUNLIT_LAMP_POINT || p->type == SUNLIT_LAMP_SPOT) &&
        !in_range(p->radius, 0.0, 1e30))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: radius = %g, expected finite and >= 0", fn, p->radius);
    if (p->type == SUNLIT_LAMP_SPOT) {
        if (!(p->spot_size_deg > 0.0 && p->spot_size_deg <= 180.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: spot_size_deg = %g, expected (0, 180]", fn,
                                p->spot_size_deg);
        if (!in_range(p->spot_blend, 0.0, 1.0))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: spot_blend = %g, expected [0, 1]", fn, p->spot_blend);
    }
    if ((p->type == SUNLIT_LAMP_AREA_RECTANGLE || p->type == SUNLIT_LAMP_AREA_DISK) &&
        !(p->size_x > 0.0 && p->size_y > 0.0 && isfinite(p->size_x) && isfinite(p->size_y)))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: size_x, size_y = %g, %g, expected finite and > 0", fn, p->size_x,
                            p->size_y);
    if (p->type == SUNLIT_LAMP_SUN && !(p->angle_deg >= 0.0 && p->angle_deg < 180.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: angle_deg = %g, expected [0, 180)",
                            fn, p->angle_deg);
    if (p->visible_to_camera != 0 && p->visible_to_camera != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: visible_to_camera = %d, expected 0 or 1", fn,
                            p->visible_to_camera);
    return SUNLIT_OK;
}

void sunlit__lamp_prepare(const sunlit_lamp_params *p, scene_lamp *out)
{
    memset(out, 0, sizeof *out);
    const double *m = p->lamp_to_world;
    double c[3][3];
    for (int k = 0; k < 3; ++k)
        column(m, k, c[k]);
    double s = sqrt(dot3(c[0], c[0]));
    out->type = (int)p->type;
    for (int k = 0; k < 3; ++k) {
        out->position[k] = (float)m[4 * k + 3];
        out->axis_x[k] = (float)(c[0][k] / s);
        out->axis_y[k] = (float)(c[1][k] / s);
        out->normal[k] = (float)(-c[2][k] / s);
    }
    out->visible_to_camera = p->visible_to_camera;
    double rgb[3] = {p->color_rgb[0] * p->power, p->color_rgb[1] * p->power,
                     p->color_rgb[2] * p->power};
    double flux = sunlit__luminance_d(rgb);
    if (p->type == SUNLIT_LAMP_POINT || p->type == SUNLIT_LAMP_SPOT) {
        double r = p->radius * s;
        out->radius = (float)r;
        for (int k = 0; k < 3; ++k) {
            double intensity = rgb[k] / (4.0 * SUNLIT__PI);
            out->intensity[k] = (float)intensity;
            out->radiance[k] = r > 0.0 ? (float)(intensity / (SUNLIT__PI * r * r)) : 0.0f;
        }
        out->power = flux;
        if (p->type == SUNLIT_LAMP_SPOT) {
            double half = 0.5 * p->spot_size_deg * SUNLIT__DEG;
            out->cos_half_spot = (float)cos(half);
            double width = (1.0 - cos(half)) * p->spot_blend;
            out->spot_smooth = width > 0.0 ? (float)(1.0 / width) : 0.0f;
            /* Selection: the flux inside the cone, 2 pi (1 - cos h) I. */
            out->power = flux * 0.5 * (1.0 - cos(half));
        }
    } else {
        int disk = p->type == SUNLIT_LAMP_AREA_DISK;
        out->half_x = (float)(0.5 * p->size_x * s);
        out->half_y = (float)(0.5 * p->size_y * s);
        double area = p->size_x * p->size_y * s * s * (disk ? SUNLIT__PI / 4.0 : 1.0);
        out->area = (float)area;
        for (int k = 0; k < 3; ++k)
            out->radiance[k] = (float)(rgb[k] / (4.0 * area));
        out->power = flux * SUNLIT__PI / 4.0; /* pi A L */
    }
    if (!(out->power > 0.0))
        out->power = 0.0;
}

void sunlit__lamp_prepare_sun(const sunlit_lamp_params *p, sunlit__environment_light *l)
{
    memset(l, 0, sizeof *l);
    const double *m = p->lamp_to_world;
    double z[3];
    column(m, 2, z);
    double n = sqrt(dot3(z, z));
    for (int k = 0; k < 3; ++k) {
        l->direction[k] = z[k] / n;
        l->irradiance[k] = p->color_rgb[k] * p->power;
    }
    /* Any orthonormal frame about the direction (Duff et al. 2017,
     * "Building an Orthonormal Basis, Revisited"). */
    const double *d = l->direction;
    double sign = d[2] >= 0.0 ? 1.0 : -1.0;
    double a = -1.0 / (sign + d[2]), b = d[0] * d[1] * a;
    l->tangent[0] = 1.0 + sign * d[0] * d[0] * a;
    l->tangent[1] = sign * b;
    l->tangent[2] = -sign * d[0];
    l->bitangent[0] = b;
    l->bitangent[1] = sign + d[1] * d[1] * a;
    l->bitangent[2] = -d[1];
    double radius = 0.5 * p->angle_deg;
    l->radius_deg = radius;
    double half = 0.5 * radius * SUNLIT__DEG;
    l->one_minus_cos = 2.0 * sin(half) * sin(half);
    l->cos_radius = 1.0 - l->one_minus_cos;
    l->solid_angle = 2.0 * SUNLIT__PI * l->one_minus_cos;
    double sin_r = sin(radius * SUNLIT__DEG);
    for (int k = 0; k < 3; ++k)
        l->radiance[k] = radius > 0.0 ? l->irradiance[k] / (SUNLIT__PI * sin_r * sin_r) : 0.0;
    l->power = fmax(0.0, sunlit__luminance_d(l->irradiance));
    l->source_index = -1;
    l->is_sun = 1;
}

/* ---- sampling -------------------------------------------------------------------------- */

static inline float dotf(const float a[3], const float b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Cycles' spot mask for the direction from the lamp towards the lit point
 * (`out`, unit). */
static float spot_mask(const scene_lamp *lamp, const float out[3])
{
    if (lamp->type != SUNLIT_LAMP_SPOT)
        return 1.0f;
    float x = dotf(out, lamp->normal) - lamp->cos_half_spot;
    if (lamp->spot_smooth == 0.0f)
        return x > 0.0f ? 1.0f : 0.0f;
    x *= lamp->spot_smooth;
    if (x <= 0.0f)
        return 0.0f;
    if (x >= 1.0f)
        return 1.0f;
    return x * x * (3.0f - 2.0f * x);
}

/* 1 - cos of the half-angle a sphere of radius r subtends at distance d >
 * r, without cancellation: sin^2 / (1 + cos). */
static float sphere_one_minus_cos(float r, float d)
{
    float sin2 = (r / d) * (r / d);
    return sin2 / (1.0f + sqrtf(fmaxf(0.0f, 1.0f - sin2)));
}

int sunlit__lamp_sample(const scene_lamp *lamp, const float p[3], float u1, float u2,
                        float dir[3], float *distance, float weight[3], float *pdf_w)
{
    float to[3] = {lamp->position[0] - p[0], lamp->position[1] - p[1], lamp->position[2] - p[2]};
    float d2 = dotf(to, to), d = sqrtf(d2);
    if (!(d > 0.0f))
        return 0;
    if (lamp->type == SUNLIT_LAMP_POINT || lamp->type == SUNLIT_LAMP_SPOT) {
        if (lamp->radius <= 0.0f) {
            for (int k = 0; k < 3; ++k)
                dir[k] = to[k] / d;
            float out[3] = {-dir[0], -dir[1], -dir[2]};
            float mask = spot_mask(lamp, out);
            for (int k = 0; k < 3; ++k)
                weight[k] = lamp->intensity[k] * mask / d2;
            *distance = d;
            *pdf_w = 0.0f;
            return mask > 0.0f;
        }
        if (d <= lamp->radius)
            return 0; /* inside the lamp: it lights nothing there */
        float omc = sphere_one_minus_cos(lamp->radius, d);
        float axis[3] = {to[0] / d, to[1] / d, to[2] / d}, t[3], b[3];
        sunlit__orthonormal_basis(axis, t, b);
        float h = u1 * omc, cos_t = 1.0f - h, sin_t = sqrtf(fmaxf(0.0f, h * (2.0f - h)));
        float phi = 2.0f * PI_F * u2, x = sin_t * cosf(phi), y = sin_t * sinf(phi);
        for (int k = 0; k < 3; ++k)
            dir[k] = x * t[k] + y * b[k] + cos_t * axis[k];
        float l = sqrtf(dotf(dir, dir));
        for (int k = 0; k < 3; ++k)
            dir[k] /= l;
        /* The near intersection with the sphere (law of cosines). */
        float r2 = lamp->radius * lamp->radius;
        float along = d * cos_t, disc = r2 - d2 * sin_t * sin_t;
        *distance = along - sqrtf(fmaxf(0.0f, disc));
        float out[3] = {-dir[0], -dir[1], -dir[2]};
        float mask = spot_mask(lamp, out);
        float pdf = 1.0f / (2.0f * PI_F * omc);
        for (int k = 0; k < 3; ++k)
            weight[k] = lamp->radiance[k] * mask / pdf;
        *pdf_w = pdf;
        return mask > 0.0f;
    }
    /* Area lamps: one-sided, emitting along `normal`. */
    if (dotf(to, lamp->normal) >= 0.0f)
        return 0; /* p is behind the lamp's plane */
    float a, b;
    if (lamp->type == SUNLIT_LAMP_AREA_RECTANGLE) {
        a = 2.0f * u1 - 1.0f;
        b = 2.0f * u2 - 1.0f;
    } else {
        double disc[2];
        sunlit__warp_concentric_disc(u1, u2, disc);
        a = (float)disc[0];
        b = (float)disc[1];
    }
    float q[3];
    for (int k = 0; k < 3; ++k)
        q[k] = lamp->position[k] + a * lamp->half_x * lamp->axis_x[k] +
               b * lamp->half_y * lamp->axis_y[k] - p[k];
    float q2 = dotf(q, q), qd = sqrtf(q2);
    if (!(qd > 0.0f))
        return 0;
    for (int k = 0; k < 3; ++k)
        dir[k] = q[k] / qd;
    float cos_l = -dotf(dir, lamp->normal);
    if (!(cos_l > 0.0f))
        return 0;
    float pdf = q2 / (cos_l * lamp->area);
    for (int k = 0; k < 3; ++k)
        weight[k] = lamp->radiance[k] / pdf;
    *distance = qd;
    *pdf_w = pdf;
    return 1;
}

int sunlit__lamp_intersect(const scene_lamp *lamp, const float origin[3], const float dir[3],
                           float t_max, float *t, float radiance[3], float *pdf_w)
{
    if (lamp->type == SUNLIT_LAMP_POINT || lamp->type == SUNLIT_LAMP_SPOT) {
        if (lamp->radius <= 0.0f)
            return 0;
        float oc[3] = {lamp->position[0] - origin[0], lamp->position[1] - origin[1],
                       lamp->position[2] - origin[2]};
        float d2 = dotf(oc, oc), d = sqrtf(d2), r2 = lamp->radius * lamp->radius;
        if (d <= lamp->radius)
            return 0;
        float along = dotf(oc, dir);
        if (along <= 0.0f)
            return 0;
        float disc = r2 - (d2 - along * along);
        if (disc < 0.0f)
            return 0;
        float hit = along - sqrtf(disc);
        if (!(hit > 0.0f) || !(hit < t_max))
            return 0;
        float out[3] = {-dir[0], -dir[1], -dir[2]};
        float mask = spot_mask(lamp, out);
        for (int k = 0; k < 3; ++k)
            radiance[k] = lamp->radiance[k] * mask;
        *t = hit;
        *pdf_w = 1.0f / (2.0f * PI_F * sphere_one_minus_cos(lamp->radius, d));
        return 1;
    }
    float cos_l = -dotf(dir, lamp->normal);
    if (!(cos_l > 0.0f))
        return 0; /* parallel, or arriving at the dark side */
    float oc[3] = {lamp->position[0] - origin[0], lamp->position[1] - origin[1],
                   lamp->position[2] - origin[2]};
    float hit = -dotf(oc, lamp->normal) / cos_l;
    if (!(hit > 0.0f) || !(hit < t_max))
        return 0;
    float q[3];
    for (int k = 0; k < 3; ++k)
        q[k] = origin[k] + hit * dir[k] - lamp->position[k];
    float a = dotf(q, lamp->axis_x) / lamp->half_x, b = dotf(q, lamp->axis_y) / lamp->half_y;
    int inside = lamp->type == SUNLIT_LAMP_AREA_RECTANGLE ? fabsf(a) <= 1.0f && fabsf(b) <= 1.0f
                                                          : a * a + b * b <= 1.0f;
    if (!inside)
        return 0;
    for (int k = 0; k < 3; ++k)
        radiance[k] = lamp->radiance[k];
    *t = hit;
    *pdf_w = hit * hit / (cos_l * lamp->area);
    return 1;
}
