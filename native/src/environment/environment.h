/*
 * environment.h — the environment handle's layout and the tracer's fast
 * paths (no validation, no status, no error message: the caller has
 * checked its handle and passes unit, finite directions). Internal.
 *
 * The public calls in sunlit.h validate their arguments and forward to the
 * same code, so the public and the fast paths give the same numbers.
 */
#ifndef SUNLIT_ENVIRONMENT_H
#define SUNLIT_ENVIRONMENT_H

#include "../core/core.h"
#include "../sampling/sampling.h"

#include <stdatomic.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One parallel source, in world space, ready to sample. */
typedef struct sunlit__environment_light {
    double direction[3];    /* world, unit, towards the source */
    double tangent[3];      /* with bitangent and direction: an orthonormal frame */
    double bitangent[3];
    double irradiance[3];   /* at normal incidence, strength and source scale applied */
    double radiance[3];     /* inside the cone: irradiance / (pi sin^2 alpha); 0 for a delta */
    double radius_deg;      /* cone half-angle; 0 = delta */
    double cos_radius;      /* cos(alpha) */
    double one_minus_cos;   /* 1 - cos(alpha) = 2 sin^2(alpha / 2), without cancellation */
    double solid_angle;     /* 2 pi (1 - cos alpha) */
    double power;           /* luminance of irradiance, clamped to >= 0 */
    int source_index;       /* in the extraction */
    int is_sun;
} sunlit__environment_light;

struct sunlit_environment {
    atomic_int references;  /* sunlit_environment_retain / _release; 1 at creation */
    int width, height;
    double rotation[9];   /* world = R * image, row-major */
    double strength;
    double nits_per_unit; /* the map's */
    int has_extraction;   /* 1: lighting uses the residual and the lights */

    /* The lighting map (the residual with an extraction, else the map),
     * pixels under the validity rule of image.h (invalid ones black,
     * negative channels of valid ones 0), strength NOT applied. */
    float *lighting;
    /* What camera rays see where it differs from `lighting`: the original
     * map's pixels (same rule) at the sorted pixel indices changed_index. */
    int changed_count;
    int64_t *changed_index;
    float *changed_rgb;

    /* The importance sampler of `lighting`: pixel weight = luminance x
     * exact pixel solid angle; marginal over rows (doubles, from
     * sampling/distribution.c) and one 32-bit fixed-point cdf per row. */
    sunlit__distribution_1d marginal;
    uint32_t *row_start;     /* height * width */
    double *row_solid_angle; /* height */
    double lighting_power;   /* sum of the weights, strength not applied */
    /* Search acceleration (sampling.h, guide tables, Chen & Asau 1974):
     * row_cuts + 1 cutpoints per row (row_cuts = width / 8: half a byte
     * per pixel) and marginal_cuts + 1 = height + 1 for the marginal. */
    int row_cuts;
    uint32_t *row_guide;     /* height * (row_cuts + 1) */
    int marginal_cuts;
    int *marginal_guide;     /* marginal_cuts + 1 */
    /* Per row: z = sin(elevation) of its top edge (height + 1 values, 1 at
     * the top and -1 at the bottom) in double, what sampling interpolates
     * between, and in float, the edges the float lookup compares z with;
     * and the density per tick, marginal pmf / (ticks x pixel solid angle),
     * so that a pixel's pdf is one product. */
    double *row_z;
    float *row_z_f;
    double *row_pdf_per_tick;
    /* The float paths: the rotation, and the fraction of a pixel on each
     * side that sample_f keeps clear so that the float direction it makes
     * looks up as the pixel drawn (environment.c, "float paths"). */
    float rotation_f[9];
    float column_margin, row_margin;
    /* The float rotation turns about Z only (exact 0 and 1 off the xy
     * block, as sunlit_environment_rotation_z makes): sample_f's point then
     * lies in the pixel drawn by construction and skips its lookup. */
    int rotation_about_z;
    /* What every lookup of the map reads (equirect_filter.h): Closest, the
     * pixel itself (the fast paths above), or Cycles' Linear or Cubic
     * interpolation, then the sampler's weights cover the interpolation's
     * footprint (build_sampler). Smart is stored as Cubic. */
    sunlit_texture_interpolation interpolation;
    double camera_power;     /* the same sum over what camera rays see */

    int light_count;
    sunlit__environment_light *lights;
    double lights_power;     /* sum of the lights' power */
};

/* Radiance (strength applied) along a unit world direction: the lighting
 * map (camera_ray 0) or what the camera sees (1), under the map's
 * interpolation (the nearest pixel by default). */
void sunlit__environment_eval(const sunlit_environment *env, const double world_dir[3],
                              int camera_ray, double rgb[3]);
/* The sampler's density per steradian at a unit world direction; exactly
 * what sunlit__environment_sample returns for the directions it draws. */
double sunlit__environment_pdf(const sunlit_environment *env, const double world_dir[3]);
/* A direction drawn in proportion to luminance x solid angle; returns its
 * pdf_w (0, with dir +Z and rgb 0, for a map that gives no light). */
double sunlit__environment_sample(const sunlit_environment *env, double u1, double u2,
                                  double dir[3], double rgb[3]);

/* The same in float for the tracer: float arithmetic, one pixel lookup
 * (pixel_of_f in environment.c) shared by all four calls, so sample_f's
 * pdf and rgb are exactly pdf_f and eval_f of the float direction it
 * returns. Not bit-equal to the double calls: the same pixel but for
 * directions within float rounding of a pixel's edge. */
void sunlit__environment_eval_f(const sunlit_environment *env, const float world_dir[3],
                                int camera_ray, float rgb[3]);
float sunlit__environment_pdf_f(const sunlit_environment *env, const float world_dir[3]);
float sunlit__environment_sample_f(const sunlit_environment *env, float u1, float u2,
                                   float dir[3], float rgb[3]);
/* sample_f in three steps, bit for bit the same, for a caller with other
 * work to overlap with the draw's cache misses (the tables of a large map
 * do not fit in any cache, and each step's loads depend on the last's):
 * begin_f draws the row (the marginal is small) and starts the fetch of
 * the row's guide entry; end_f draws the column, makes the direction and
 * its pdf and starts the fetch of the pixel's rgb; pixel_rgb_f reads it.
 * The calls between the steps may be anything that leaves env alone. */
typedef struct sunlit__environment_draw {
    int row;       /* -1: a map without light (pdf 0, dir +Z, rgb 0) */
    double b;      /* u1's remainder in the row */
    float u2;
    int64_t index; /* the pixel the direction looks up as (end_f) */
    float x, y;    /* its continuous pixel position (interpolated maps only) */
} sunlit__environment_draw;
void sunlit__environment_sample_begin_f(const sunlit_environment *env, float u1, float u2,
                                        sunlit__environment_draw *draw);
float sunlit__environment_sample_end_f(const sunlit_environment *env,
                                       sunlit__environment_draw *draw, float dir[3]);
void sunlit__environment_pixel_rgb_f(const sunlit_environment *env,
                                     const sunlit__environment_draw *draw, float rgb[3]);
/* An escaped ray: eval_f and pdf_f from one lookup (bit for bit what the
 * two calls give). The pdf is the sampler's, of the lighting map, for
 * either value of camera_ray. */
void sunlit__environment_eval_pdf_f(const sunlit_environment *env, const float world_dir[3],
                                    int camera_ray, float rgb[3], float *pdf);

/* eval_pdf_f in two steps, bit for bit the same: locate_f finds the pixel
 * of a direction and starts the fetch of what the lookup reads (a miss in
 * a large map); eval_pdf_located_f reads it. The tracer locates a ray's
 * direction before tracing it, so that the fetch overlaps the trace and
 * an escaped ray finds its pixel in the cache. */
typedef struct sunlit__environment_pixel {
    int64_t index;
    int row, column;
    float x, y; /* the continuous pixel position (interpolated maps only) */
} sunlit__environment_pixel;
void sunlit__environment_locate_f(const sunlit_environment *env, const float world_dir[3],
                                  sunlit__environment_pixel *pixel);
void sunlit__environment_eval_pdf_located_f(const sunlit_environment *env,
                                            const sunlit__environment_pixel *pixel,
                                            int camera_ray, float rgb[3], float *pdf);

/* Light `i` (valid index): a direction in its cone (uniform in solid
 * angle), the estimator's weight radiance / pdf_w (for a delta: the
 * irradiance itself) and pdf_w (0 for a delta). */
void sunlit__environment_light_sample(const sunlit__environment_light *light, double u1,
                                      double u2, double dir[3], double weight[3],
                                      double *pdf_w);

#ifdef __cplusplus
}
#endif

#endif
