/*
 * environment.c — the in-memory environment a renderer lights a scene with
 * (sunlit.h, "the environment"): the lighting map (residual or original),
 * what camera rays see (the original), the parallel lights in world space
 * and the importance sampler of the lighting map. Pure: no I/O, no Embree.
 *
 * The sampler is the marginal-conditional construction of Pharr, Jakob,
 * Humphreys, "Physically Based Rendering", 3rd ed., 13.6.7 (and 14.2.4 for
 * infinite area lights), with weights luminance x the exact solid angle of
 * the pixel (sunlit_equirect_pixel_solid_angle), so that the density per
 * steradian is the pixel's probability over its solid angle, constant over
 * the pixel and sampled uniformly in solid angle inside it (uniform in
 * azimuth and in z = sin(elevation), Archimedes' hat-box theorem). By
 * default the lookups take the nearest pixel (Cycles' Closest), so the
 * density matches them pixel for pixel. Under Linear or Cubic (Cycles'
 * Environment Texture interpolation, equirect_filter.h) every lookup -
 * camera rays, escaped rays, the sampler's own rgb - reads the same
 * interpolated radiance, and the sampler's weights are the pixel's
 * footprint: its luminance spread over the pixels whose directions it
 * reaches through the interpolation (build_sampler). The density stays
 * constant per pixel and exact (pdf and sample agree as before); an
 * estimator is unbiased wherever the density is positive where the
 * radiance is, and the footprint makes it so: a direction in pixel P
 * interpolates only pixels within the interpolation's radius of P, and
 * each of those gives P a weight > 0.
 */
#include "environment.h"
#include "equirect_filter.h"

#include "../image/image.h"

#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- geometry -------------------------------------------------------------- */

static void rotate(const double r[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i)
        out[i] = r[3 * i] * v[0] + r[3 * i + 1] * v[1] + r[3 * i + 2] * v[2];
}

/* R^T v: world to image (R is orthonormal). */
static void rotate_inverse(const double r[9], const double v[3], double out[3])
{
    for (int i = 0; i < 3; ++i)
        out[i] = r[i] * v[0] + r[3 + i] * v[1] + r[6 + i] * v[2];
}

/* The pixel a world direction falls in (nearest lookup). */
static int64_t pixel_of(const sunlit_environment *env, const double world[3], int *row_out,
                        int *column_out)
{
    double image[3], u, v;
    rotate_inverse(env->rotation, world, image);
    sunlit_equirect_uv(image, &u, &v);
    int column = (int)(u * env->width), row = (int)(v * env->height);
    if (column >= env->width)
        column = env->width - 1;
    if (column < 0)
        column = 0;
    if (row >= env->height)
        row = env->height - 1;
    if (row < 0)
        row = 0;
    *row_out = row;
    *column_out = column;
    return (int64_t)row * env->width + column;
}

/* An orthonormal basis around unit n (Duff et al. 2017, "Building an
 * Orthonormal Basis, Revisited", JCGT 6(1)). */
static void basis(const double n[3], double t[3], double b[3])
{
    double sign = copysign(1.0, n[2]);
    double a = -1.0 / (sign + n[2]);
    double c = n[0] * n[1] * a;
    t[0] = 1.0 + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}

/* ---- lookups and the sampler ------------------------------------------------ */

static const float *camera_pixel(const sunlit_environment *env, int64_t index)
{
    if (env->changed_count > 0 && index >= env->changed_index[0]) {
        int k = sunlit__search_sorted_i64(env->changed_index, env->changed_count, index);
        if (env->changed_index[k] == index)
            return env->changed_rgb + 3 * (size_t)k;
    }
    return env->lighting + 3 * (size_t)index;
}

static const float *lookup_pixel(const sunlit_environment *env, int64_t index, int camera_ray)
{
    return camera_ray ? camera_pixel(env, index) : env->lighting + 3 * (size_t)index;
}

/* The interpolated radiance at continuous pixel position (x, y), strength
 * applied, in double (the float paths round it once). Pixels are already
 * under the validity rule, and the weights are >= 0, so the result is >= 0
 * and finite (each channel a convex combination of finite pixels). */
static void filtered_rgb(const sunlit_environment *env, double x, double y, int camera_ray,
                         double rgb[3])
{
    sunlit__equirect_taps taps;
    sunlit__equirect_taps_at(env->interpolation, env->width, env->height, x, y, &taps);
    double sum[3] = {0.0, 0.0, 0.0};
    for (int j = 0; j < taps.count; ++j) {
        if (taps.row_weight[j] == 0.0f)
            continue;
        int64_t row_index = (int64_t)taps.rows[j] * env->width;
        for (int i = 0; i < taps.count; ++i) {
            double w = (double)taps.row_weight[j] * taps.column_weight[i];
            if (w == 0.0)
                continue;
            const float *p = lookup_pixel(env, row_index + taps.columns[i], camera_ray);
            for (int k = 0; k < 3; ++k)
                sum[k] += w * p[k];
        }
    }
    for (int k = 0; k < 3; ++k)
        rgb[k] = env->strength * sum[k];
}

static void filtered_rgb_f(const sunlit_environment *env, float x, float y, int camera_ray,
                           float rgb[3])
{
    double d[3];
    filtered_rgb(env, x, y, camera_ray, d);
    for (int k = 0; k < 3; ++k)
        rgb[k] = (float)d[k];
}

/* The double path's continuous position of a world direction. */
static void position_of(const sunlit_environment *env, const double world[3], double *x,
                        double *y)
{
    double image[3], u, v;
    rotate_inverse(env->rotation, world, image);
    sunlit_equirect_uv(image, &u, &v);
    *x = u * env->width;
    *y = v * env->height;
}

/* The sampler's density per steradian over pixel (row, column): its
 * ticks times the row's density per tick (build_sampler). */
static double pixel_pdf(const sunlit_environment *env, int row, int column)
{
    if (!(env->lighting_power > 0.0))
        return 0.0;
    const uint32_t *start = env->row_start + (size_t)row * env->width;
    double end = column + 1 < env->width ? (double)start[column + 1] : SUNLIT__CDF32_TICKS;
    return (end - start[column]) * env->row_pdf_per_tick[row];
}

/* The pixel and the in-pixel position (a: across the column, azimuth; b:
 * down the row, z) the sampler draws from (u1, u2): the row from the
 * marginal and u1's remainder in it, the column from the row's ticks and
 * u2's remainder, both searches guided (sampling.h). */
static void draw_pixel(const sunlit_environment *env, double u1, double u2, int *row,
                       int *column, double *a, double *b)
{
    int r = sunlit__distribution_1d_sample_discrete_guided(&env->marginal, env->marginal_guide,
                                                           env->marginal_cuts, u1, b);
    *row = r;
    *column = sunlit__cdf32_sample_guided(env->row_start + (size_t)r * env->width, env->width,
                                          env->row_guide + (size_t)r * (env->row_cuts + 1),
                                          env->row_cuts, u2, a);
}

/* ---- double paths (the public calls) ---------------------------------------- */

void sunlit__environment_eval(const sunlit_environment *env, const double world_dir[3],
                              int camera_ray, double rgb[3])
{
    if (env->interpolation != SUNLIT_INTERPOLATION_CLOSEST) {
        double x, y;
        position_of(env, world_dir, &x, &y);
        filtered_rgb(env, x, y, camera_ray, rgb);
        return;
    }
    int row, column;
    const float *p = lookup_pixel(env, pixel_of(env, world_dir, &row, &column), camera_ray);
    for (int k = 0; k < 3; ++k)
        rgb[k] = env->strength * p[k];
}

double sunlit__environment_pdf(const sunlit_environment *env, const double world_dir[3])
{
    int row, column;
    pixel_of(env, world_dir, &row, &column);
    return pixel_pdf(env, row, column);
}

/* The double path keeps this fraction of a pixel (1e-6) clear on each
 * side: its round trip through sin, cos, the rotation and atan2 is good to
 * about 1e-15 rad, 3.4e-7 of the narrowest column a map may have (2^31
 * pixels in one row); the lookup after it covers anything beyond. */
#define DOUBLE_MARGIN 0x1p-20

/* Uniform in solid angle inside the pixel: azimuth linear in a, z =
 * sin(elevation) linear in b between the row's edges (Archimedes'
 * hat-box theorem). */
double sunlit__environment_sample(const sunlit_environment *env, double u1, double u2,
                                  double dir[3], double rgb[3])
{
    if (!(env->lighting_power > 0.0)) {
        dir[0] = dir[1] = 0.0;
        dir[2] = 1.0;
        rgb[0] = rgb[1] = rgb[2] = 0.0;
        return 0.0;
    }
    int row, column;
    double a, b;
    draw_pixel(env, u1, u2, &row, &column, &a, &b);
    a = sunlit__clamp(a, DOUBLE_MARGIN, 1.0 - DOUBLE_MARGIN);
    b = sunlit__clamp(b, DOUBLE_MARGIN, 1.0 - DOUBLE_MARGIN);
    double phi = 2.0 * SUNLIT__PI * (0.5 - (column + a) / env->width);
    double z = env->row_z[row] - b * (env->row_z[row] - env->row_z[row + 1]);
    double s = sqrt(fmax(0.0, (1.0 - z) * (1.0 + z)));
    double image[3] = {s * cos(phi), s * sin(phi), z};
    rotate(env->rotation, image, dir);
    /* The margin keeps the point inside its pixel; the one lookup makes
     * rgb and pdf those of eval and pdf at dir whatever happens. */
    int r, c;
    int64_t index = pixel_of(env, dir, &r, &c);
    if (env->interpolation != SUNLIT_INTERPOLATION_CLOSEST) {
        sunlit__environment_eval(env, dir, 0, rgb);
        return pixel_pdf(env, r, c);
    }
    const float *p = env->lighting + 3 * (size_t)index;
    for (int k = 0; k < 3; ++k)
        rgb[k] = env->strength * p[k];
    return pixel_pdf(env, r, c);
}

/* ---- float paths (the tracer's) --------------------------------------------- */

#define PI_F 3.14159265358979323846f

/* The pixel a float world direction falls in; the one lookup of the four
 * float calls. Column: the azimuth by atan2f, u = 1/2 - phi / (2 pi) as
 * sunlit_equirect_uv. Row: by z = sin(elevation) against the float row
 * edges, the row r with row_z_f[r + 1] < z <= row_z_f[r] (the double
 * path's convention, v in [r/H, (r+1)/H)), found from an asinf estimate
 * by a walk of a step or two: exact for z itself, so a sample whose image
 * z is kept inside its row's float range looks up in that row. */
static int64_t pixel_of_f(const sunlit_environment *env, const float world[3], int *row_out,
                          int *column_out, float *x_out, float *y_out)
{
    const float *m = env->rotation_f; /* image = R^T world */
    float x = m[0] * world[0] + m[3] * world[1] + m[6] * world[2];
    float y = m[1] * world[0] + m[4] * world[1] + m[7] * world[2];
    float z = m[2] * world[0] + m[5] * world[1] + m[8] * world[2];
    /* An interpolated map also needs the continuous position (x_out,
     * y_out non-NULL): what the taps of the lookup are placed by. */
    if (x_out)
        sunlit__equirect_position_f(env->width, env->height, x, y, z, x_out, y_out);
    int w = env->width, h = env->height;
    float u = 0.5f - atan2f(y, x) * (0.5f / PI_F);
    int column = (int)(u * (float)w);
    column = column < 0 ? 0 : (column >= w ? w - 1 : column);
    float zc = z > 1.0f ? 1.0f : (z < -1.0f ? -1.0f : z);
    int row = (int)((0.5f - asinf(zc) * (1.0f / PI_F)) * (float)h);
    row = row < 0 ? 0 : (row >= h ? h - 1 : row);
    const float *edge = env->row_z_f;
    while (row > 0 && z > edge[row])
        --row;
    while (row < h - 1 && z <= edge[row + 1])
        ++row;
    *row_out = row;
    *column_out = column;
    return (int64_t)row * w + column;
}

static void scaled_rgb_f(const sunlit_environment *env, const float *p, float rgb[3])
{
    for (int k = 0; k < 3; ++k)
        rgb[k] = (float)(env->strength * p[k]); /* as eval, rounded once */
}

void sunlit__environment_eval_f(const sunlit_environment *env, const float world_dir[3],
                                int camera_ray, float rgb[3])
{
    int row, column;
    if (env->interpolation != SUNLIT_INTERPOLATION_CLOSEST) {
        float x, y;
        pixel_of_f(env, world_dir, &row, &column, &x, &y);
        filtered_rgb_f(env, x, y, camera_ray, rgb);
        return;
    }
    scaled_rgb_f(env, lookup_pixel(env, pixel_of_f(env, world_dir, &row, &column, NULL, NULL),
                                   camera_ray),
                 rgb);
}

float sunlit__environment_pdf_f(const sunlit_environment *env, const float world_dir[3])
{
    int row, column;
    pixel_of_f(env, world_dir, &row, &column, NULL, NULL);
    return (float)pixel_pdf(env, row, column);
}

void sunlit__environment_locate_f(const sunlit_environment *env, const float world_dir[3],
                                  sunlit__environment_pixel *pixel)
{
    int filtered = env->interpolation != SUNLIT_INTERPOLATION_CLOSEST;
    pixel->index = pixel_of_f(env, world_dir, &pixel->row, &pixel->column,
                              filtered ? &pixel->x : NULL, filtered ? &pixel->y : NULL);
#if defined(__GNUC__)
    /* What eval_pdf_located_f reads: the lighting rgb and the pixel's
     * ticks. Hints only. */
    __builtin_prefetch(env->lighting + 3 * (size_t)pixel->index);
    __builtin_prefetch(env->row_start + (size_t)pixel->index);
#endif
}

void sunlit__environment_eval_pdf_located_f(const sunlit_environment *env,
                                            const sunlit__environment_pixel *pixel,
                                            int camera_ray, float rgb[3], float *pdf)
{
    if (env->interpolation != SUNLIT_INTERPOLATION_CLOSEST)
        filtered_rgb_f(env, pixel->x, pixel->y, camera_ray, rgb);
    else
        scaled_rgb_f(env, lookup_pixel(env, pixel->index, camera_ray), rgb);
    *pdf = (float)pixel_pdf(env, pixel->row, pixel->column);
}

void sunlit__environment_eval_pdf_f(const sunlit_environment *env, const float world_dir[3],
                                    int camera_ray, float rgb[3], float *pdf)
{
    sunlit__environment_pixel pixel;
    sunlit__environment_locate_f(env, world_dir, &pixel);
    sunlit__environment_eval_pdf_located_f(env, &pixel, camera_ray, rgb, pdf);
}

/* A sample lands inside its pixel by construction: the in-pixel position
 * is kept column_margin / row_margin of a pixel away from the edges (the
 * float round trip azimuth -> sinf, cosf -> rotation -> atan2f -> u * W
 * is good to a few 2^-24 of the azimuth range, and the margin is 16 of
 * them, build_sampler), and the image z is rounded into the row's own
 * float range (row_z_f), which pixel_of_f compares z with. Under a
 * rotation about Z the image z is the world z exactly, so the row cannot
 * change; the column cannot change but near the poles, where a float
 * direction no longer resolves the azimuth of a pixel under a tilted
 * rotation. The one lookup that checks the point covers that case: rgb and
 * pdf are those of the pixel the returned direction looks up as (what
 * pdf_f and eval_f give), so the promise holds without a loop. The clamp
 * moves a 2 x margin share of the pixel's samples by under a margin: a
 * change of density of that order inside the pixel, none in which pixel
 * is drawn. */
void sunlit__environment_sample_begin_f(const sunlit_environment *env, float u1, float u2,
                                       sunlit__environment_draw *draw)
{
    draw->u2 = u2;
    draw->index = 0;
    draw->x = draw->y = 0.0f;
    if (!(env->lighting_power > 0.0)) {
        draw->row = -1;
        return;
    }
    draw->row = sunlit__distribution_1d_sample_discrete_guided(&env->marginal, env->marginal_guide,
                                                               env->marginal_cuts, u1, &draw->b);
#if defined(__GNUC__)
    /* The row's guide entry of u2's tick (the cut sunlit__cdf32_sample_guided
     * reads), the first of the draw's dependent loads from the big tables:
     * a hint, started here so that it overlaps what the caller does before
     * sample_end_f. */
    uint32_t x = (uint32_t)sunlit__cdf32_tick(u2);
    int j = (int)(((uint64_t)x * (uint64_t)env->row_cuts) >> 32);
    __builtin_prefetch(env->row_guide + (size_t)draw->row * (env->row_cuts + 1) + j);
#endif
}

float sunlit__environment_sample_end_f(const sunlit_environment *env,
                                       sunlit__environment_draw *draw, float dir[3])
{
    if (draw->row < 0) {
        dir[0] = dir[1] = 0.0f;
        dir[2] = 1.0f;
        return 0.0f;
    }
    int row = draw->row;
    double a, b = draw->b;
    int column = sunlit__cdf32_sample_guided(env->row_start + (size_t)row * env->width, env->width,
                                             env->row_guide + (size_t)row * (env->row_cuts + 1),
                                             env->row_cuts, draw->u2, &a);
    /* The drawn pixel is almost always the one looked up below: start the
     * fetch of its rgb (a cache miss in a map of hundreds of MiB) now, so
     * that it overlaps the direction's arithmetic and whatever the caller
     * does before sunlit__environment_pixel_rgb_f. A hint only. */
#if defined(__GNUC__)
    __builtin_prefetch(env->lighting + 3 * ((size_t)row * env->width + column));
#endif
    float fa = (float)sunlit__clamp(a, env->column_margin, 1.0 - env->column_margin);
    double fb = sunlit__clamp(b, env->row_margin, 1.0 - env->row_margin);
    float phi = PI_F - ((float)column + fa) * (2.0f * PI_F / (float)env->width);
    float z = (float)(env->row_z[row] - fb * (env->row_z[row] - env->row_z[row + 1]));
    if (z > env->row_z_f[row])
        z = env->row_z_f[row];
    if (z <= env->row_z_f[row + 1])
        z = nextafterf(env->row_z_f[row + 1], 2.0f);
    float s = sqrtf(fmaxf(0.0f, (1.0f - z) * (1.0f + z)));
    float image[3] = {s * cosf(phi), s * sinf(phi), z};
    const float *m = env->rotation_f;
    for (int i = 0; i < 3; ++i)
        dir[i] = m[3 * i] * image[0] + m[3 * i + 1] * image[1] + m[3 * i + 2] * image[2];
    /* Under a rotation about Z the direction looks up as the pixel drawn
     * (the comment above sample_begin_f), but at a pole (s = 0: +-Z has no
     * azimuth, atan2f(0, 0) picks a column of its own): there, and under
     * any other rotation, the lookup decides. An interpolated map always
     * looks up: its rgb is read at the direction's continuous position. */
    int filtered = env->interpolation != SUNLIT_INTERPOLATION_CLOSEST;
    if (env->rotation_about_z && s > 0.0f && !filtered) {
        draw->index = (int64_t)row * env->width + column;
        return (float)pixel_pdf(env, row, column);
    }
    int r, c;
    draw->index = pixel_of_f(env, dir, &r, &c, filtered ? &draw->x : NULL,
                             filtered ? &draw->y : NULL);
    return (float)pixel_pdf(env, r, c);
}

void sunlit__environment_pixel_rgb_f(const sunlit_environment *env,
                                     const sunlit__environment_draw *draw, float rgb[3])
{
    if (draw->row < 0) {
        rgb[0] = rgb[1] = rgb[2] = 0.0f;
        return;
    }
    if (env->interpolation != SUNLIT_INTERPOLATION_CLOSEST)
        filtered_rgb_f(env, draw->x, draw->y, 0, rgb);
    else
        scaled_rgb_f(env, env->lighting + 3 * (size_t)draw->index, rgb);
}

float sunlit__environment_sample_f(const sunlit_environment *env, float u1, float u2,
                                   float dir[3], float rgb[3])
{
    sunlit__environment_draw draw;
    sunlit__environment_sample_begin_f(env, u1, u2, &draw);
    float pdf = sunlit__environment_sample_end_f(env, &draw, dir);
    sunlit__environment_pixel_rgb_f(env, &draw, rgb);
    return pdf;
}

/* ---- lights ------------------------------------------------------------------ */

void sunlit__environment_light_sample(const sunlit__environment_light *light, double u1,
                                      double u2, double dir[3], double weight[3],
                                      double *pdf_w)
{
    if (light->solid_angle <= 0.0) {
        memcpy(dir, light->direction, 3 * sizeof(double));
        memcpy(weight, light->irradiance, 3 * sizeof(double));
        *pdf_w = 0.0;
        return;
    }
    /* Uniform in the cone: 1 - cos(theta) uniform in [0, 1 - cos(alpha)]
     * (PBRT 3rd ed. 13.6.4), kept as the small difference it is. */
    double h = sunlit__clamp(u1, 0.0, 1.0) * light->one_minus_cos;
    double cos_t = 1.0 - h, sin_t = sqrt(fmax(0.0, h * (2.0 - h)));
    double phi = 2.0 * SUNLIT__PI * u2;
    double x = sin_t * cos(phi), y = sin_t * sin(phi);
    for (int k = 0; k < 3; ++k) {
        dir[k] = x * light->tangent[k] + y * light->bitangent[k] + cos_t * light->direction[k];
        weight[k] = light->radiance[k] * light->solid_angle;
    }
    *pdf_w = 1.0 / light->solid_angle;
}

static sunlit_status build_lights(sunlit_environment *env, const sunlit_extraction *extraction,
                                  double source_scale)
{
    int count = 0;
    sunlit_status status = sunlit_correct_scaled_sources(extraction, source_scale, NULL, 0,
                                                         &count);
    if (status != SUNLIT_OK || count == 0)
        return status;
    sunlit_source *sources = sunlit__calloc_array((size_t)count, sizeof *sources,
                                                  "environment sources");
    env->lights = sunlit__calloc_array((size_t)count, sizeof *env->lights,
                                       "environment lights");
    if (!sources || !env->lights) {
        free(sources);
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    for (int i = 0; i < count; ++i)
        sunlit_source_init(&sources[i]);
    status = sunlit_correct_scaled_sources(extraction, source_scale, sources, count, &count);
    for (int i = 0; i < count && status == SUNLIT_OK; ++i) {
        const sunlit_source *s = &sources[i];
        sunlit__environment_light *l = &env->lights[i];
        /* The one place a source's direction is turned into the world. */
        double d[3];
        rotate(env->rotation, s->direction, d);
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!(n > 0.0) || !isfinite(n)) {
            status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                  "sunlit_environment_create: source %d has no direction", i);
            break;
        }
        for (int k = 0; k < 3; ++k) {
            l->direction[k] = d[k] / n;
            l->irradiance[k] = env->strength * s->irradiance_rgb[k];
        }
        basis(l->direction, l->tangent, l->bitangent);
        double radius = s->disc_radius_deg;
        if (!(radius > 0.0))
            radius = 0.0; /* NaN or none: a delta */
        if (radius > 90.0)
            radius = 90.0;
        l->radius_deg = radius;
        double half = 0.5 * radius * SUNLIT__DEG;
        l->one_minus_cos = 2.0 * sin(half) * sin(half);
        l->cos_radius = 1.0 - l->one_minus_cos;
        l->solid_angle = 2.0 * SUNLIT__PI * l->one_minus_cos;
        double sin_r = sin(radius * SUNLIT__DEG);
        for (int k = 0; k < 3; ++k)
            l->radiance[k] = radius > 0.0 ? l->irradiance[k] / (SUNLIT__PI * sin_r * sin_r) : 0.0;
        l->power = fmax(0.0, sunlit__luminance_d(l->irradiance));
        l->source_index = i;
        l->is_sun = s->is_sun;
        env->lights_power += l->power;
    }
    free(sources);
    if (status == SUNLIT_OK)
        env->light_count = count;
    return status;
}

/* ---- building ----------------------------------------------------------------- */

static sunlit_status check_params(const sunlit_environment_params *p)
{
    const char *fn = "sunlit_environment_create";
    for (int k = 0; k < 9; ++k)
        if (!isfinite(p->rotation[k]))
            return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                                "%s: rotation[%d] is %g, expected a finite value", fn, k,
                                p->rotation[k]);
    const double *r = p->rotation;
    double worst = 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double dot = r[3 * i] * r[3 * j] + r[3 * i + 1] * r[3 * j + 1] +
                         r[3 * i + 2] * r[3 * j + 2];
            worst = fmax(worst, fabs(dot - (i == j ? 1.0 : 0.0)));
        }
    double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                 r[2] * (r[3] * r[7] - r[4] * r[6]);
    if (worst > 1e-6 || det < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: rotation is not a rotation (|R R^T - I| = %g, det %g; "
                            "expected an orthonormal matrix with determinant +1)",
                            fn, worst, det);
    if (!isfinite(p->strength) || p->strength < 0.0 ||
        p->strength > SUNLIT_ENVIRONMENT_MAX_STRENGTH)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: strength is %g, expected a finite value in [0, %g]", fn,
                            p->strength, SUNLIT_ENVIRONMENT_MAX_STRENGTH);
    if (!isfinite(p->source_scale) || p->source_scale < 0.0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: source_scale is %g, expected a finite value >= 0", fn,
                            p->source_scale);
    if (p->use_extraction != 0 && p->use_extraction != 1)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: use_extraction is %d, expected 0 or 1", fn, p->use_extraction);
    if ((int)p->interpolation < (int)SUNLIT_INTERPOLATION_LINEAR ||
        (int)p->interpolation > (int)SUNLIT_INTERPOLATION_SMART)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: interpolation is %d, expected a sunlit_texture_interpolation "
                            "(0 Linear, 1 Closest, 2 Cubic, 3 Smart)",
                            fn, (int)p->interpolation);
    return SUNLIT_OK;
}

/* Copy n pixels under the validity rule (image.h): invalid ones black,
 * negative channels of valid ones 0. */
static void sanitize(const float *in, float *out, size_t n)
{
    for (size_t i = 0; i < n; ++i)
        sunlit__valid_rgb(in + 3 * i, out + 3 * i);
}

/* Cells per guide cut in a row: half a byte per pixel for the guide
 * (4-byte entries), and about 1 + 8 cells searched per draw (Chen & Asau's
 * expected count, 1 + cells / cuts). */
#define ROW_CELLS_PER_CUT 8

/* The float round trip of an azimuth (sample_f -> pixel_of_f) is good to a
 * few 2^-24 of its range (float sinf/cosf/atan2f are within 1-2 ulp, the
 * rotation and u * W add a few more); the margin kept clear is 16 of them,
 * as a fraction of a pixel: 16 x 2^-24 x W, 0.008 of a pixel at W = 8192.
 * A quarter of the pixel at most (a map 2^18 wide): beyond it, the lookup
 * check of sample_f does the work. */
static float float_margin(int cells)
{
    double m = 16.0 * 0x1p-24 * cells;
    return (float)(m < 0.25 ? m : 0.25);
}

/* The tracer's tables (environment.h): guides, row edges in z, the
 * density per tick, the float rotation and the margins. */
static sunlit_status build_fast_tables(sunlit_environment *env)
{
    int w = env->width, h = env->height;
    env->row_cuts = w / ROW_CELLS_PER_CUT > 1 ? w / ROW_CELLS_PER_CUT : 1;
    env->marginal_cuts = h;
    env->row_guide = sunlit__alloc_table((size_t)h * (env->row_cuts + 1), sizeof(uint32_t),
                                         "environment row guides");
    env->marginal_guide = sunlit__alloc_array((size_t)h + 1, sizeof(int),
                                              "environment marginal guide");
    env->row_z = sunlit__alloc_array((size_t)h + 1, sizeof(double), "environment row edges");
    env->row_z_f = sunlit__alloc_array((size_t)h + 1, sizeof(float), "environment row edges");
    env->row_pdf_per_tick = sunlit__alloc_array((size_t)h, sizeof(double),
                                                "environment row densities");
    if (!env->row_guide || !env->marginal_guide || !env->row_z || !env->row_z_f ||
        !env->row_pdf_per_tick)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int r = 0; r < h; ++r)
        sunlit__cdf32_guide_build(env->row_start + (size_t)r * w, w, env->row_cuts,
                                  env->row_guide + (size_t)r * (env->row_cuts + 1));
    sunlit__distribution_1d_guide_build(&env->marginal, env->marginal_cuts, env->marginal_guide);
    for (int r = 0; r <= h; ++r) {
        /* The ends exactly +-1 (sin(+-pi/2) is 1 in double anyway). */
        double z = r == 0 ? 1.0 : (r == h ? -1.0 : sin(sunlit__row_top_elevation(h, r)));
        env->row_z[r] = z;
        env->row_z_f[r] = (float)z;
    }
    for (int r = 0; r < h; ++r)
        env->row_pdf_per_tick[r] = sunlit__distribution_1d_pmf(&env->marginal, r) /
                                   (SUNLIT__CDF32_TICKS * env->row_solid_angle[r]);
    for (int k = 0; k < 9; ++k)
        env->rotation_f[k] = (float)env->rotation[k];
    /* Exact zeros and one: the float rotation then leaves z bit for bit
     * (0 x + 0 y + 1 z = z), so a sample's row is its lookup's. */
    const float *m = env->rotation_f;
    env->rotation_about_z = m[2] == 0.0f && m[5] == 0.0f && m[6] == 0.0f && m[7] == 0.0f &&
                            m[8] == 1.0f;
    env->column_margin = float_margin(w);
    env->row_margin = float_margin(h);
    return SUNLIT_OK;
}

/* The luminance of every pixel spread over the interpolation's footprint
 * (equirect_filter.h, sunlit__equirect_footprint), wrapped as the lookups
 * wrap: footprint[i] is the integral over pixel i of the interpolated
 * luminance in (u, v) measure, and > 0 wherever a lookup inside the pixel
 * reads a pixel of light (the kernel is > 0 over the whole radius the taps
 * reach: 1 pixel for Linear, 2 for Cubic). One float per pixel, freed by
 * the caller; NULL when out of memory. */
/* A sum >= 0 in float, kept > 0 when it is > 0: a faint pixel (luminance
 * near FLT_TRUE_MIN, 1.4e-45) times a kernel weight of 1/384 would round
 * to 0 and leave a lit direction without density. */
static float positive_float(double sum)
{
    float f = (float)sum;
    return (sum > 0.0 && !(f > 0.0f)) ? FLT_TRUE_MIN : f;
}

static float *footprint_luminance(const sunlit_environment *env)
{
    int w = env->width, h = env->height, radius;
    double kernel[5];
    sunlit__equirect_footprint(env->interpolation, &radius, kernel);
    size_t n = (size_t)w * h;
    float *across = sunlit__alloc_table(n, sizeof(float), "environment footprint");
    float *out = sunlit__alloc_table(n, sizeof(float), "environment footprint");
    if (!across || !out) {
        free(across);
        free(out);
        return NULL;
    }
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            double sum = 0.0;
            for (int k = -radius; k <= radius; ++k) {
                int cc = ((c + k) % w + w) % w;
                sum += kernel[k + radius] *
                       sunlit__luminance_f(env->lighting + 3 * ((size_t)r * w + cc));
            }
            across[(size_t)r * w + c] = positive_float(sum);
        }
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            double sum = 0.0;
            for (int k = -radius; k <= radius; ++k) {
                int rr = ((r + k) % h + h) % h;
                sum += kernel[k + radius] * across[(size_t)rr * w + c];
            }
            out[(size_t)r * w + c] = positive_float(sum);
        }
    free(across);
    return out;
}

static sunlit_status build_sampler(sunlit_environment *env)
{
    int w = env->width, h = env->height;
    env->row_start = sunlit__alloc_table((size_t)w * h, sizeof(uint32_t), "environment sampler");
    env->row_solid_angle = sunlit__alloc_array((size_t)h, sizeof(double),
                                               "environment row solid angles");
    double *weights = sunlit__alloc_array((size_t)w, sizeof(double), "environment row weights");
    double *row_power = sunlit__alloc_array((size_t)h, sizeof(double), "environment rows");
    /* An interpolated map: weights over the footprint (footprint_luminance). */
    float *footprint = NULL;
    sunlit_status status = SUNLIT_OK;
    if (env->interpolation != SUNLIT_INTERPOLATION_CLOSEST) {
        footprint = footprint_luminance(env);
        if (!footprint)
            status = SUNLIT_ERROR_OUT_OF_MEMORY;
    }
    if (!env->row_start || !env->row_solid_angle || !weights || !row_power)
        status = SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int r = 0; r < h && status == SUNLIT_OK; ++r) {
        double dw = sunlit_equirect_pixel_solid_angle(w, h, r);
        env->row_solid_angle[r] = dw;
        const float *p = env->lighting + 3 * (size_t)r * w;
        for (int c = 0; c < w; ++c)
            weights[c] = sunlit__luminance_f(p + 3 * c) * dw; /* >= 0: sanitized */
        if (footprint) {
            /* The map's power stays the pixels' integral (the interpolated
             * map's to second order in the pixel size; 3.6e-5 relative for
             * a smooth 128 x 64 map under Linear, test_environment_
             * interpolation.c): what light selection and info report. */
            double plain = 0.0;
            for (int c = 0; c < w; ++c) {
                plain += weights[c];
                weights[c] = footprint[(size_t)r * w + c] * dw;
            }
            row_power[r] = sunlit__cdf32_build(weights, w, env->row_start + (size_t)r * w);
            env->lighting_power += plain;
        } else {
            row_power[r] = sunlit__cdf32_build(weights, w, env->row_start + (size_t)r * w);
            env->lighting_power += row_power[r];
        }
    }
    if (status == SUNLIT_OK && !isfinite(env->lighting_power))
        status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                              "sunlit_environment_create: the map's power overflows (pixels "
                              "near the float maximum)");
    if (status == SUNLIT_OK)
        status = sunlit__distribution_1d_init(&env->marginal, row_power, h);
    free(weights);
    free(row_power);
    free(footprint);
    if (status == SUNLIT_OK)
        status = build_fast_tables(env);
    return status;
}

void sunlit_environment_params_init(sunlit_environment_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->rotation[0] = params->rotation[4] = params->rotation[8] = 1.0;
    params->strength = 1.0;
    params->use_extraction = 1;
    params->source_scale = 1.0;
    params->interpolation = SUNLIT_INTERPOLATION_CLOSEST;
}

void sunlit_environment_rotation_z(double hdri_rotation_deg, double rotation[9])
{
    if (!rotation)
        return;
    /* Rz(-theta): a source at image azimuth A (from +Y towards +X, i.e.
     * clockwise seen from above) moves to A + theta. */
    double t = -hdri_rotation_deg * SUNLIT__DEG, c = cos(t), s = sin(t);
    const double r[9] = {c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0};
    memcpy(rotation, r, sizeof r);
}

void sunlit_environment_retain(sunlit_environment *env)
{
    if (env)
        atomic_fetch_add_explicit(&env->references, 1, memory_order_relaxed);
}

void sunlit_environment_destroy(sunlit_environment *env)
{
    sunlit_environment_release(env);
}

static void free_environment(sunlit_environment *env)
{
    free(env->lighting);
    free(env->changed_index);
    free(env->changed_rgb);
    free(env->row_start);
    free(env->row_solid_angle);
    free(env->row_guide);
    free(env->marginal_guide);
    free(env->row_z);
    free(env->row_z_f);
    free(env->row_pdf_per_tick);
    sunlit__distribution_1d_free(&env->marginal);
    free(env->lights);
    free(env);
}

void sunlit_environment_release(sunlit_environment *env)
{
    if (!env)
        return;
    /* acq_rel: every holder's use happens before the free. */
    if (atomic_fetch_sub_explicit(&env->references, 1, memory_order_acq_rel) != 1)
        return;
    free_environment(env);
}

/* A corrected source must also look corrected: what camera rays (and rays
 * after a mirror or a pane of glass) see where the extraction took the
 * source out is the residual plus `scale` times what was taken, the same
 * scale the parallel light carries, so a chrome sphere reflects the sun
 * that lights the scene. Negative differences (ringing lobes joined to a
 * region) scale too; the result is clamped to the validity rule's >= 0. */
static void scale_camera_sources(sunlit_environment *env, double scale)
{
    for (int k = 0; k < env->changed_count; ++k) {
        const float *residual = env->lighting + 3 * (size_t)env->changed_index[k];
        float *camera = env->changed_rgb + 3 * (size_t)k;
        for (int c = 0; c < 3; ++c) {
            double v = residual[c] + scale * ((double)camera[c] - residual[c]);
            camera[c] = v > 0.0 ? (float)v : 0.0f;
        }
    }
}

sunlit_status sunlit_environment_create(const sunlit_image *map,
                                        const sunlit_extraction *extraction,
                                        const sunlit_environment_params *params,
                                        sunlit_environment **out)
{
    const char *fn = "sunlit_environment_create";
    if (!map || !out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", fn,
                            !map ? "map" : "out");
    sunlit_environment_params p;
    sunlit_environment_params_init(&p);
    if (params) {
        sunlit_status s = sunlit__struct_in(&p, sizeof p, params,
                                            sizeof(sunlit_environment_params),
                                            "sunlit_environment_params", fn);
        if (s != SUNLIT_OK)
            return s;
    }
    sunlit_status status = check_params(&p);
    if (status != SUNLIT_OK)
        return status;
    int w = map->width, h = map->height;
    if (w < 1 || h < 1 || (int64_t)w * h > ((int64_t)1 << 31))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: map is %d x %d, expected 1 to 2^31 pixels", fn, w, h);

    sunlit_environment *env = calloc(1, sizeof *env);
    if (!env)
        return sunlit__fail(SUNLIT_ERROR_OUT_OF_MEMORY, "%s: out of memory", fn);
    atomic_init(&env->references, 1);
    env->width = w;
    env->height = h;
    memcpy(env->rotation, p.rotation, sizeof env->rotation);
    env->strength = p.strength;
    /* Smart is Cubic for an environment, as Cycles' CPU kernel reads it. */
    env->interpolation = p.interpolation == SUNLIT_INTERPOLATION_SMART
                             ? SUNLIT_INTERPOLATION_CUBIC
                             : (sunlit_texture_interpolation)p.interpolation;
    env->nits_per_unit = map->nits_per_unit;
    env->has_extraction = extraction && p.use_extraction;

    size_t n = (size_t)w * h;
    env->lighting = sunlit__alloc_table(n * 3, sizeof(float), "environment lighting map");
    if (!env->lighting)
        status = SUNLIT_ERROR_OUT_OF_MEMORY;
    if (status == SUNLIT_OK && env->has_extraction) {
        sunlit_image *residual = NULL;
        status = sunlit_extraction_residual(extraction, map, &residual);
        if (status == SUNLIT_OK) {
            /* The pixels the extraction changed, in index order: what camera
             * rays see there (the original) is kept beside the residual. */
            int64_t changed = 0;
            for (size_t i = 0; i < n; ++i)
                changed += memcmp(map->rgb + 3 * i, residual->rgb + 3 * i, 3 * sizeof(float)) != 0;
            if (changed > INT_MAX)
                status = sunlit__fail(SUNLIT_ERROR_UNSUPPORTED,
                                      "%s: the extraction changed %lld pixels, more than %d",
                                      fn, (long long)changed, INT_MAX);
            if (status == SUNLIT_OK && changed > 0) {
                env->changed_index = sunlit__alloc_array((size_t)changed, sizeof(int64_t),
                                                         "environment changed pixels");
                env->changed_rgb = sunlit__alloc_array((size_t)changed * 3, sizeof(float),
                                                       "environment camera pixels");
                if (!env->changed_index || !env->changed_rgb)
                    status = SUNLIT_ERROR_OUT_OF_MEMORY;
            }
            if (status == SUNLIT_OK) {
                int k = 0;
                for (size_t i = 0; i < n && k < changed; ++i)
                    if (memcmp(map->rgb + 3 * i, residual->rgb + 3 * i, 3 * sizeof(float))) {
                        env->changed_index[k] = (int64_t)i;
                        sunlit__valid_rgb(map->rgb + 3 * i, env->changed_rgb + 3 * (size_t)k);
                        ++k;
                    }
                env->changed_count = (int)changed;
                sanitize(residual->rgb, env->lighting, n);
                if (p.source_scale != 1.0)
                    scale_camera_sources(env, p.source_scale);
            }
        }
        sunlit_image_destroy(residual);
        if (status == SUNLIT_OK)
            status = build_lights(env, extraction, p.source_scale);
    } else if (status == SUNLIT_OK) {
        sanitize(map->rgb, env->lighting, n);
    }
    if (status == SUNLIT_OK)
        status = build_sampler(env);
    if (status == SUNLIT_OK) {
        /* What camera rays see: the lighting map with the changed pixels
         * put back. */
        double power = env->lighting_power;
        for (int k = 0; k < env->changed_count; ++k) {
            int64_t i = env->changed_index[k];
            double dw = env->row_solid_angle[i / w];
            power += (sunlit__luminance_f(env->changed_rgb + 3 * (size_t)k) -
                      sunlit__luminance_f(env->lighting + 3 * i)) * dw;
        }
        env->camera_power = power;
    }
    if (status != SUNLIT_OK) {
        sunlit_environment_destroy(env);
        return status;
    }
    *out = env;
    return SUNLIT_OK;
}

/* ---- queries --------------------------------------------------------------------- */

void sunlit_environment_info_init(sunlit_environment_info *info)
{
    if (!info)
        return;
    memset(info, 0, sizeof *info);
    info->size = sizeof *info;
}

sunlit_status sunlit_environment_get_info(const sunlit_environment *env,
                                          sunlit_environment_info *info)
{
    if (!env)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "sunlit_environment_get_info: environment is NULL");
    sunlit_environment_info local;
    sunlit_environment_info_init(&local);
    local.width = env->width;
    local.height = env->height;
    local.light_count = env->light_count;
    local.uses_extraction = env->has_extraction;
    local.nits_per_unit = env->nits_per_unit;
    local.map_power = env->strength * env->lighting_power;
    local.lights_power = env->lights_power;
    local.camera_map_power = env->strength * env->camera_power;
    local.changed_pixels = env->changed_count;
    size_t n = (size_t)env->width * env->height;
    size_t h = (size_t)env->height;
    local.sampler_bytes = n * sizeof(uint32_t) + h * sizeof(double) +
                          (size_t)env->marginal.count * sizeof(double) +
                          ((size_t)env->marginal.count + 1) * sizeof(double) +
                          h * ((size_t)env->row_cuts + 1) * sizeof(uint32_t) +
                          ((size_t)env->marginal_cuts + 1) * sizeof(int) +
                          (h + 1) * (sizeof(double) + sizeof(float)) + h * sizeof(double);
    local.total_bytes = sizeof *env + local.sampler_bytes + n * 3 * sizeof(float) +
                        (size_t)env->changed_count * (sizeof(int64_t) + 3 * sizeof(float)) +
                        (size_t)env->light_count * sizeof(sunlit__environment_light);
    return sunlit__struct_out(info, &local, sizeof local, sizeof(sunlit_environment_info),
                              "sunlit_environment_info", "sunlit_environment_get_info");
}

static sunlit_status check_direction(const double d[3], const char *fn)
{
    if (!d)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: direction is NULL", fn);
    if (!(isfinite(d[0]) && isfinite(d[1]) && isfinite(d[2])) ||
        (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: direction (%g, %g, %g) is zero or not finite", fn, d[0], d[1],
                            d[2]);
    return SUNLIT_OK;
}

sunlit_status sunlit_environment_eval(const sunlit_environment *env, const double world_dir[3],
                                      int camera_ray, double rgb[3])
{
    const char *fn = "sunlit_environment_eval";
    if (!env || !rgb)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL argument", fn);
    sunlit_status s = check_direction(world_dir, fn);
    if (s != SUNLIT_OK)
        return s;
    sunlit__environment_eval(env, world_dir, camera_ray != 0, rgb);
    return SUNLIT_OK;
}

static sunlit_status check_u(double u1, double u2, const char *fn)
{
    if (!(u1 >= 0.0 && u1 <= 1.0 && u2 >= 0.0 && u2 <= 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: (u1, u2) = (%g, %g), expected numbers in [0, 1]", fn, u1, u2);
    return SUNLIT_OK;
}

sunlit_status sunlit_environment_sample(const sunlit_environment *env, double u1, double u2,
                                        double dir_out[3], double rgb_out[3],
                                        double *pdf_w_out)
{
    const char *fn = "sunlit_environment_sample";
    if (!env || !dir_out || !rgb_out || !pdf_w_out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL argument", fn);
    sunlit_status s = check_u(u1, u2, fn);
    if (s != SUNLIT_OK)
        return s;
    *pdf_w_out = sunlit__environment_sample(env, u1, u2, dir_out, rgb_out);
    return SUNLIT_OK;
}

sunlit_status sunlit_environment_pdf(const sunlit_environment *env, const double world_dir[3],
                                     double *pdf_w)
{
    const char *fn = "sunlit_environment_pdf";
    if (!env || !pdf_w)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL argument", fn);
    sunlit_status s = check_direction(world_dir, fn);
    if (s != SUNLIT_OK)
        return s;
    *pdf_w = sunlit__environment_pdf(env, world_dir);
    return SUNLIT_OK;
}

void sunlit_environment_light_init(sunlit_environment_light *light)
{
    if (!light)
        return;
    memset(light, 0, sizeof *light);
    light->size = sizeof *light;
}

int sunlit_environment_light_count(const sunlit_environment *env)
{
    return env ? env->light_count : 0;
}

static sunlit_status check_light(const sunlit_environment *env, int index, const char *fn)
{
    if (!env)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: environment is NULL", fn);
    if (index < 0 || index >= env->light_count)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: light index %d out of range [0, %d)", fn, index,
                            env->light_count);
    return SUNLIT_OK;
}

sunlit_status sunlit_environment_get_light(const sunlit_environment *env, int index,
                                       sunlit_environment_light *out)
{
    const char *fn = "sunlit_environment_get_light";
    sunlit_status s = check_light(env, index, fn);
    if (s != SUNLIT_OK)
        return s;
    const sunlit__environment_light *l = &env->lights[index];
    sunlit_environment_light local;
    sunlit_environment_light_init(&local);
    memcpy(local.direction, l->direction, sizeof local.direction);
    memcpy(local.irradiance_rgb, l->irradiance, sizeof local.irradiance_rgb);
    memcpy(local.radiance_rgb, l->radiance, sizeof local.radiance_rgb);
    local.cone_half_angle_deg = l->radius_deg;
    local.solid_angle_sr = l->solid_angle;
    local.power = l->power;
    local.source_index = l->source_index;
    local.is_sun = l->is_sun;
    return sunlit__struct_out(out, &local, sizeof local, sizeof(sunlit_environment_light),
                              "sunlit_environment_light", fn);
}

sunlit_status sunlit_environment_light_sample(const sunlit_environment *env, int index,
                                              double u1, double u2, double dir_out[3],
                                              double weight_rgb[3], double *pdf_w)
{
    const char *fn = "sunlit_environment_light_sample";
    sunlit_status s = check_light(env, index, fn);
    if (s == SUNLIT_OK && (!dir_out || !weight_rgb || !pdf_w))
        s = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: NULL argument", fn);
    if (s == SUNLIT_OK)
        s = check_u(u1, u2, fn);
    if (s != SUNLIT_OK)
        return s;
    sunlit__environment_light_sample(&env->lights[index], u1, u2, dir_out, weight_rgb, pdf_w);
    return SUNLIT_OK;
}

sunlit_status sunlit_environment_light_eval(const sunlit_environment *env, int index,
                                            const double world_dir[3], double radiance_rgb[3],
                                            double *pdf_w)
{
    const char *fn = "sunlit_environment_light_eval";
    sunlit_status s = check_light(env, index, fn);
    if (s == SUNLIT_OK && !radiance_rgb)
        s = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "%s: radiance_rgb is NULL", fn);
    if (s == SUNLIT_OK)
        s = check_direction(world_dir, fn);
    if (s != SUNLIT_OK)
        return s;
    const sunlit__environment_light *l = &env->lights[index];
    double n = sqrt(world_dir[0] * world_dir[0] + world_dir[1] * world_dir[1] +
                    world_dir[2] * world_dir[2]);
    double cos_t = (world_dir[0] * l->direction[0] + world_dir[1] * l->direction[1] +
                    world_dir[2] * l->direction[2]) / n;
    int inside = l->solid_angle > 0.0 && cos_t >= l->cos_radius;
    for (int k = 0; k < 3; ++k)
        radiance_rgb[k] = inside ? l->radiance[k] : 0.0;
    if (pdf_w)
        *pdf_w = inside ? 1.0 / l->solid_angle : 0.0;
    return SUNLIT_OK;
}
