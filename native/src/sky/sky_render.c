/*
 * sky_render.c — a physically scaled equirectangular sky in cd/m^2: the CIE
 * general sky (cie_sky.c) scaled to the IES horizontal sky illuminance
 * (daylight.c), a sun disc carrying the IES direct normal illuminance, and a
 * Lambertian ground.
 *
 * Sky pixels. Each pixel's value is the mean of L over its solid angle,
 * estimated on an s x s stratified grid that is uniform in (u, sin e): equal
 * steps in sin(elevation) are equal steps in solid angle (dw = dphi d(sin e)),
 * so the plain mean of the samples is the solid-angle mean and the map's
 * illuminance sum_pixels L dw converges to the model's. The indicatrix has a
 * cone-shaped peak at the sun, so pixels within a few degrees of it take 4x
 * as many samples per axis. The gradation depends on the sample row only and
 * is evaluated once per sub-row.
 *
 * Sun disc. The IES direct normal illuminance E_dn comes from a uniform disc
 * of angular radius r (no limb darkening: the IES model gives no profile),
 * solid angle W_sun = 2 pi (1 - cos r), luminance E_dn / W_sun. Its
 * coverage of each pixel it touches is computed exactly in azimuth and by
 * the midpoint rule in elevation over thin strips (sun_pixel_coverage), so
 * the drawn solid angle matches W_sun to ~1e-4 even for a disc much smaller
 * than a pixel; the luminance is then renormalised so that
 *   sum_pixels L_sun(pixel) dw(pixel) = E_dn
 * exactly (inside the disc cos(angle to the sun) >= cos r > 1 - 1.1e-5, so
 * this is the irradiance at normal incidence) and that residual area error
 * never reaches the energy. The
 * disc is added on top of the sky (the sky's own circumsolar luminance over
 * 6.8e-5 sr is ~1e-4 of E_kh), and drawn whole even where it dips below the
 * horizon, so the map always carries the model's E_dn.
 *
 * Ground. L_ground = albedo * E_global_h / pi: the luminance of a Lambertian
 * ground of that albedo lit by the model's sun and sky. An assumption of this
 * renderer (the CIE standard covers the sky only).
 */
#include "sky.h"

#include "../core/thread_pool.h"
#include "../device/device.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SKY_MAX_THREADS 64
#define SKY_NEAR_SUN_FACTOR 4 /* per axis, for pixels close to the sun */
#define SKY_NEAR_SUN_DEG 3.0  /* the circumsolar peak's steep part */
#define SUN_MIN_SUBDIVISION 64
#define SUN_MAX_SUBDIVISION 65536

void sunlit_sky_render_params_init(sunlit_sky_render_params *params)
{
    if (!params)
        return;
    memset(params, 0, sizeof *params);
    params->size = sizeof *params;
    params->width = 1024;
    params->cie_type = 12;
    params->sun_elevation_deg = 45.0;
    params->sun_azimuth_deg = 180.0;
    params->day_of_year = 0;
    params->condition = SUNLIT_SKY_CLEAR;
    params->include_sun = 1;
    params->sun_angular_radius_deg = 0.2665; /* DESIGN.md section 2 */
    params->hdri_rotation_deg = 0.0;
    params->ground_albedo = 0.2;
    params->supersampling = 4;
    params->threads = 0;
}

typedef struct sky_job {
    const sunlit__cie_sky *sky; /* sun in the image frame */
    int width, height, samples, near_samples;
    double cos_near;            /* pixel centres closer to the sun than this use near_samples */
    double sky_scale;           /* L_z / (f(Z_s) phi(0)): multiplies f(chi) phi(Z) */
    double ground_nits;
    int uniform_indicatrix;     /* c = e = 0: f = 1 everywhere, rows are constant */
    const double *column_cos, *column_sin; /* width * samples sub-column azimuths */
    float *rgb;
} sky_job;

static void store_grey(float *rgb, size_t pixel, double value)
{
    float v = (float)value;
    rgb[3 * pixel] = v;
    rgb[3 * pixel + 1] = v;
    rgb[3 * pixel + 2] = v;
}

/* The azimuth angle p of Blender's mapping for u (sunlit.h: p = 2 pi (0.5 - u)). */
static double mapping_angle(double u)
{
    return 2.0 * SUNLIT__PI * (0.5 - u);
}

/* The stratified sum of f(chi) phi(Z) (or the ground) over one pixel with
 * its own sub-grid: used near the sun. */
static double pixel_mean_fine(const sky_job *job, int row, int column, int n)
{
    double z_top = sin(SUNLIT__PI * (0.5 - (double)row / job->height));
    double z_bottom = sin(SUNLIT__PI * (0.5 - (double)(row + 1) / job->height));
    const sunlit__cie_sky *sky = job->sky;
    /* n <= 16 * SKY_NEAR_SUN_FACTOR = 64 (supersampling is validated). */
    double column_cos[64], column_sin[64];
    for (int m = 0; m < n; ++m) {
        double p = mapping_angle((column + (m + 0.5) / n) / job->width);
        column_cos[m] = cos(p);
        column_sin[m] = sin(p);
    }
    double sum = 0.0;
    for (int k = 0; k < n; ++k) {
        double z = z_top - (k + 0.5) * (z_top - z_bottom) / n;
        if (z < 0.0) {
            sum += n * job->ground_nits;
            continue;
        }
        double rho = sqrt(fmax(0.0, 1.0 - z * z));
        double phi = sunlit__cie_gradation(sky, z);
        double sx = sky->sun[0] * rho, sy = sky->sun[1] * rho, sz = sky->sun[2] * z;
        double row_sum = 0.0;
        for (int m = 0; m < n; ++m) {
            double dot = sx * column_cos[m] + sy * column_sin[m] + sz;
            double chi = acos(sunlit__clamp(dot, -1.0, 1.0));
            row_sum += sunlit__cie_indicatrix(sky, chi, dot);
        }
        sum += row_sum * phi * job->sky_scale;
    }
    return sum / ((double)n * n);
}

static void render_row(const sky_job *job, int row, double *z, double *rho, double *phi)
{
    const int width = job->width, s = job->samples;
    const sunlit__cie_sky *sky = job->sky;
    float *out = job->rgb;
    size_t first = (size_t)row * width;
    double z_top = sin(SUNLIT__PI * (0.5 - (double)row / job->height));
    double z_bottom = sin(SUNLIT__PI * (0.5 - (double)(row + 1) / job->height));
    if (z_top <= 0.0) { /* the whole row is below the horizon */
        for (int i = 0; i < width; ++i)
            store_grey(out, first + i, job->ground_nits);
        return;
    }
    int any_ground = 0;
    for (int k = 0; k < s; ++k) {
        z[k] = z_top - (k + 0.5) * (z_top - z_bottom) / s;
        rho[k] = sqrt(fmax(0.0, 1.0 - z[k] * z[k]));
        phi[k] = sunlit__cie_gradation(sky, z[k]);
        any_ground |= z[k] < 0.0;
    }
    if (job->uniform_indicatrix) {
        /* f(chi) = 1: the pixel mean depends on the row only. */
        double sum = 0.0;
        for (int k = 0; k < s; ++k)
            sum += z[k] < 0.0 ? job->ground_nits : phi[k] * job->sky_scale;
        for (int i = 0; i < width; ++i)
            store_grey(out, first + i, sum / s);
        return;
    }
    double centre_z = sin(SUNLIT__PI * (0.5 - (row + 0.5) / job->height));
    double centre_rho = sqrt(fmax(0.0, 1.0 - centre_z * centre_z));
    for (int i = 0; i < width; ++i) {
        double pc = mapping_angle((i + 0.5) / width);
        double centre_dot = sky->sun[0] * centre_rho * cos(pc) +
                            sky->sun[1] * centre_rho * sin(pc) + sky->sun[2] * centre_z;
        if (centre_dot > job->cos_near) {
            store_grey(out, first + i, pixel_mean_fine(job, row, i, job->near_samples));
            continue;
        }
        const double *cs = job->column_cos + (size_t)i * s;
        const double *sn = job->column_sin + (size_t)i * s;
        double sum = 0.0;
        for (int k = 0; k < s; ++k) {
            if (any_ground && z[k] < 0.0) {
                sum += s * job->ground_nits;
                continue;
            }
            double sx = sky->sun[0] * rho[k], sy = sky->sun[1] * rho[k], sz = sky->sun[2] * z[k];
            double row_sum = 0.0;
            for (int m = 0; m < s; ++m) {
                double dot = sx * cs[m] + sy * sn[m] + sz;
                double chi = acos(sunlit__clamp(dot, -1.0, 1.0));
                row_sum += sunlit__cie_indicatrix(sky, chi, dot);
            }
            sum += row_sum * phi[k] * job->sky_scale;
        }
        store_grey(out, first + i, sum / ((double)s * s));
    }
}

/* One chunk of rows of the pool's parallel-for. Each pixel is computed by
 * the same code from the same inputs whichever thread takes its row, so the
 * map is bit for bit the same for any thread count. */
static sunlit_status render_rows(void *context, int64_t begin, int64_t end, int64_t chunk_index,
                                 int thread_index)
{
    (void)chunk_index;
    (void)thread_index;
    const sky_job *job = context;
    /* s <= 16 (validated), so these fit on the stack. */
    double z[16], rho[16], phi[16];
    for (int64_t row = begin; row < end; ++row)
        render_row(job, (int)row, z, rho, phi);
    return SUNLIT_OK;
}

/* Rows per chunk: small enough that the rows near the sun (several times
 * dearer) spread over the threads, large enough that handing out chunks
 * costs nothing next to a row of width x supersampling^2 samples. */
#define SKY_ROWS_PER_CHUNK 4

/* ---- the sun disc ---------------------------------------------------------- */

typedef struct sun_raster {
    int width, height, n;
    double sun[3];      /* unit, image frame */
    double sin_h, cos_h;/* of the sun's elevation */
    double p_sun;       /* the sun's mapping angle atan2(y, x) */
    double cos_radius;  /* cos r */
    double radius;      /* r, radians */
    double reach;       /* bound on the angle from a pixel centre to its corners */
} sun_raster;

/* Length of [a, b] inside [-half, half]. */
static double overlap(double a, double b, double half)
{
    double lo = a > -half ? a : -half, hi = b < half ? b : half;
    return hi > lo ? hi - lo : 0.0;
}

/* The fraction of pixel (row, column)'s solid angle inside the disc; 0 when
 * the disc misses it.
 *
 * The pixel is cut into n strips of equal elevation height. On the parallel
 * at elevation e the disc is an exact azimuth interval: a point at mapping
 * angle p is inside when
 *   sin e sin h + cos e cos h cos(p - p_sun) >= cos r
 * (spherical law of cosines), i.e. |p - p_sun| <= acos((cos r - sin e sin h)
 * / (cos e cos h)). Each strip contributes its solid angle
 * (sin e_top - sin e_bottom) times the covered share of the pixel's azimuth
 * range, so only the elevation direction is discretised (midpoint rule). */
static double sun_pixel_coverage(const sun_raster *r, int row, int column)
{
    double zc = sin(SUNLIT__PI * (0.5 - (row + 0.5) / r->height));
    double rc = sqrt(fmax(0.0, 1.0 - zc * zc));
    double pc = mapping_angle((column + 0.5) / r->width);
    double dot = r->sun[0] * rc * cos(pc) + r->sun[1] * rc * sin(pc) + r->sun[2] * zc;
    double distance = acos(sunlit__clamp(dot, -1.0, 1.0));
    if (distance - r->reach > r->radius)
        return 0.0;
    if (distance + r->reach < r->radius) /* wholly inside the disc */
        return 1.0;
    const int n = r->n;
    const double two_pi = 2.0 * SUNLIT__PI;
    double half_width = SUNLIT__PI / r->width; /* half the pixel's azimuth range */
    double offset = remainder(pc - r->p_sun, two_pi); /* pixel centre from the sun, (-pi, pi] */
    double a = offset - half_width, b = offset + half_width;
    double e_top = SUNLIT__PI * (0.5 - (double)row / r->height);
    double e_step = (SUNLIT__PI / r->height) / n;
    double covered = 0.0, sin_upper = sin(e_top);
    for (int k = 0; k < n; ++k) {
        double sin_lower = sin(e_top - (k + 1) * e_step);
        double e = e_top - (k + 0.5) * e_step;
        double weight = sin_upper - sin_lower;
        sin_upper = sin_lower;
        double se = sin(e), ce = cos(e);
        double numerator = r->cos_radius - se * r->sin_h;
        double denominator = ce * r->cos_h;
        double share; /* of the strip's azimuth range inside the disc */
        if (denominator <= 1e-300) {
            /* The sun or the strip at a pole: the test no longer depends on
             * the azimuth. */
            share = numerator <= 0.0 ? 1.0 : 0.0;
        } else {
            double t = numerator / denominator;
            if (t >= 1.0)
                continue;
            if (t <= -1.0) {
                share = 1.0; /* the parallel lies wholly inside the disc */
            } else {
                double half = acos(t);
                /* The disc's interval is centred on 0; the pixel's may sit
                 * across +-pi (the seam), hence the shifted copies. */
                share = (overlap(a, b, half) + overlap(a - two_pi, b - two_pi, half) +
                         overlap(a + two_pi, b + two_pi, half)) /
                        (2.0 * half_width);
            }
        }
        covered += weight * share;
    }
    double total = sin(e_top) - sin(e_top - n * e_step);
    return covered / total;
}

typedef struct sun_pass {
    double scale;        /* pass 1: luminance per unit coverage */
    float *rgb;          /* pass 1: where to add */
    double weighted_sum; /* pass 0: sum of coverage * dw, sr */
    double measured;     /* pass 1: irradiance of the stored floats */
    int64_t pixels;
} sun_pass;

static void sun_visit_pixel(const sun_raster *r, int row, int column, int add, sun_pass *pass)
{
    double fraction = sun_pixel_coverage(r, row, column);
    if (fraction <= 0.0)
        return;
    double dw = sunlit_equirect_pixel_solid_angle(r->width, r->height, row);
    if (!add) {
        pass->weighted_sum += fraction * dw;
        ++pass->pixels;
        return;
    }
    float *p = pass->rgb + 3 * ((size_t)row * r->width + column);
    float before = p[1];
    float after = (float)((double)before + pass->scale * fraction);
    p[0] = (float)((double)p[0] + pass->scale * fraction);
    p[1] = after;
    p[2] = (float)((double)p[2] + pass->scale * fraction);
    pass->measured += ((double)after - (double)before) * dw;
}

/* Visit every pixel the disc may touch: the rows of its elevation band and,
 * unless it holds a pole, the columns of its azimuth span (wrapping at the
 * seam u = 0 / 1), each padded by one pixel. */
static void sun_visit(const sun_raster *r, int add, sun_pass *pass)
{
    double elevation = asin(sunlit__clamp(r->sun[2], -1.0, 1.0));
    double e_high = elevation + r->radius, e_low = elevation - r->radius;
    int row_first = (int)floor((0.5 - e_high / SUNLIT__PI) * r->height) - 1;
    int row_last = (int)floor((0.5 - e_low / SUNLIT__PI) * r->height) + 1;
    if (row_first < 0)
        row_first = 0;
    if (row_last > r->height - 1)
        row_last = r->height - 1;
    int column_first = 0, column_count = r->width;
    double reach_sin = sin(r->radius) / cos(elevation);
    if (e_high < SUNLIT__PI / 2.0 && e_low > -SUNLIT__PI / 2.0 && reach_sin < 1.0) {
        double half_span = asin(reach_sin) / (2.0 * SUNLIT__PI); /* in u */
        double u_sun, v_sun;
        sunlit_equirect_uv(r->sun, &u_sun, &v_sun);
        column_first = (int)floor((u_sun - half_span) * r->width) - 1;
        int column_last = (int)floor((u_sun + half_span) * r->width) + 1;
        column_count = column_last - column_first + 1;
        if (column_count > r->width) {
            column_first = 0;
            column_count = r->width;
        }
    }
    for (int row = row_first; row <= row_last; ++row)
        for (int c = 0; c < column_count; ++c) {
            int column = ((column_first + c) % r->width + r->width) % r->width;
            sun_visit_pixel(r, row, column, add, pass);
        }
}

/* Add the disc to rgb; returns the measured irradiance and pixel count. */
static void draw_sun(int width, int height, const double sun[3], double radius,
                     double e_direct_normal, float *rgb, double *measured, int64_t *pixels,
                     double *drawn_solid_angle)
{
    sun_raster r;
    r.width = width;
    r.height = height;
    r.sun[0] = sun[0];
    r.sun[1] = sun[1];
    r.sun[2] = sun[2];
    r.radius = radius;
    r.cos_radius = cos(radius);
    r.sin_h = sun[2];
    r.cos_h = sqrt(sun[0] * sun[0] + sun[1] * sun[1]);
    r.p_sun = (sun[0] == 0.0 && sun[1] == 0.0) ? 0.0 : atan2(sun[1], sun[0]);
    double pixel_angle = SUNLIT__PI / height;
    /* From a pixel's centre to any point of it: at most half its height
     * along the meridian plus half its width along the parallel, each at most
     * pi / (2 H) on a 2:1 map; a hair more against rounding. */
    r.reach = pixel_angle * (0.5 + 0.5 * (2.0 * height / width)) * 1.0001;
    /* Strips no taller than r / 256: the chord length has a square-root
     * shape at the disc's top and bottom, where the midpoint rule's error
     * falls as (strip / r)^1.5, so this keeps the drawn area within ~1e-4
     * of the true one, even for a disc far smaller than a pixel. */
    double wanted = ceil(pixel_angle / (radius / 256.0));
    r.n = wanted < SUN_MIN_SUBDIVISION ? SUN_MIN_SUBDIVISION
                                       : (wanted > SUN_MAX_SUBDIVISION ? SUN_MAX_SUBDIVISION
                                                                       : (int)wanted);
    sun_pass pass = {0.0, rgb, 0.0, 0.0, 0};
    sun_visit(&r, 0, &pass);
    *drawn_solid_angle = pass.weighted_sum;
    if (pass.weighted_sum > 0.0) {
        pass.scale = e_direct_normal / pass.weighted_sum;
        sun_visit(&r, 1, &pass);
    } else {
        /* Unreachable with the sub-grid above; kept so the energy is never
         * lost: the whole disc goes to the pixel holding its centre. */
        double u, v;
        sunlit_equirect_uv(sun, &u, &v);
        int column = (int)(u * width) % width;
        int row = (int)(v * height);
        if (row > height - 1)
            row = height - 1;
        double dw = sunlit_equirect_pixel_solid_angle(width, height, row);
        float *p = rgb + 3 * ((size_t)row * width + column);
        float before = p[1];
        for (int ch = 0; ch < 3; ++ch)
            p[ch] = (float)((double)p[ch] + e_direct_normal / dw);
        pass.measured = ((double)p[1] - (double)before) * dw;
        pass.pixels = 1;
    }
    *measured = pass.measured;
    *pixels = pass.pixels;
}

/* ---- the entry point --------------------------------------------------------- */

static sunlit_status validate(const sunlit_sky_render_params *p)
{
    const char *fn = "sunlit_sky_render";
    if (p->width < 8 || p->width > 65536 || p->width % 2 != 0)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: width %d must be even and within 8..65536 (height = width / 2)",
                            fn, p->width);
    if (!isfinite(p->sun_azimuth_deg) || !isfinite(p->hdri_rotation_deg))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sun azimuth and HDRI rotation must be finite degrees", fn);
    if (!(p->sun_angular_radius_deg > 0.0 && p->sun_angular_radius_deg <= 5.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: sun angular radius %g deg must be in (0, 5]", fn,
                            p->sun_angular_radius_deg);
    if (!(p->ground_albedo >= 0.0 && p->ground_albedo <= 1.0))
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: ground albedo %g must be in 0..1", fn, p->ground_albedo);
    if (p->supersampling < 1 || p->supersampling > 16)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: supersampling %d must be within 1..16", fn, p->supersampling);
    if (p->threads < 0 || p->threads > SKY_MAX_THREADS)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                            "%s: threads %d must be 0 (automatic) or 1..%d", fn, p->threads,
                            SKY_MAX_THREADS);
    return SUNLIT_OK;
}

/* The render on `pool` (params validated). */
static sunlit_status render_on_pool(sunlit__pool *pool, sunlit_sky_render_params p,
                                    sunlit_image **out, sunlit_sky_render_info *info,
                                    sunlit_daylight *daylight_out, const char *f)
{
    sunlit_status status;
    /* The sky is drawn in the panorama's own frame (see hdri_rotation_deg in
     * sunlit.h): image azimuth = world azimuth - rotation. */
    double image_azimuth = fmod(p.sun_azimuth_deg - p.hdri_rotation_deg, 360.0);
    sunlit__cie_sky sky;
    status = sunlit__cie_sky_init(&sky, p.cie_type, p.sun_elevation_deg, image_azimuth,
                                  "sunlit_sky_render");
    if (status != SUNLIT_OK)
        return status;
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    status = sunlit_daylight_compute(p.sun_elevation_deg, p.day_of_year, p.condition, &daylight);
    if (status != SUNLIT_OK)
        return status;
    double integral = sunlit__cie_horizontal_integral(&sky);
    double zenith_nits = daylight.e_sky_horizontal_lx / integral;
    double ground_nits = p.ground_albedo * daylight.e_global_horizontal_lx / SUNLIT__PI;

    const int width = p.width, height = p.width / 2, s = p.supersampling;
    double *column_trig =
        sunlit__alloc_array((size_t)2 * width * s, sizeof(double), "sunlit_sky_render: columns");
    if (!column_trig)
        return SUNLIT_ERROR_OUT_OF_MEMORY;
    for (int i = 0; i < width; ++i)
        for (int m = 0; m < s; ++m) {
            double angle = mapping_angle((i + (m + 0.5) / s) / width);
            column_trig[(size_t)i * s + m] = cos(angle);
            column_trig[(size_t)width * s + (size_t)i * s + m] = sin(angle);
        }
    sunlit_image *image = NULL;
    status = sunlit_image_create(width, height, NULL, &image);
    if (status != SUNLIT_OK) {
        free(column_trig);
        return status;
    }
    status = sunlit_image_set_nits_per_unit(image, 1.0);
    if (status != SUNLIT_OK) {
        free(column_trig);
        sunlit_image_destroy(image);
        return status;
    }
    float *rgb = sunlit_image_pixels_mutable(image);

    sky_job base;
    base.sky = &sky;
    base.width = width;
    base.height = height;
    base.samples = s;
    base.near_samples = s * SKY_NEAR_SUN_FACTOR;
    double near_deg = fmax(SKY_NEAR_SUN_DEG, 4.0 * 180.0 / height) + p.sun_angular_radius_deg;
    base.cos_near = cos(near_deg * SUNLIT__DEG);
    base.sky_scale = zenith_nits * sky.inv_norm;
    base.ground_nits = ground_nits;
    base.uniform_indicatrix = sky.c == 0.0 && sky.e == 0.0;
    base.column_cos = column_trig;
    base.column_sin = column_trig + (size_t)width * s;
    base.rgb = rgb;

    status = sunlit__pool_parallel_for(pool, height, SKY_ROWS_PER_CHUNK, render_rows, &base, NULL);
    free(column_trig);
    if (status != SUNLIT_OK) {
        sunlit_image_destroy(image);
        return status;
    }

    double sun_solid_angle = 2.0 * SUNLIT__PI * (1.0 - cos(p.sun_angular_radius_deg * SUNLIT__DEG));
    double measured = 0.0, drawn_solid_angle = 0.0;
    int64_t sun_pixels = 0;
    int draw = p.include_sun && daylight.e_direct_normal_lx > 0.0;
    if (draw)
        draw_sun(width, height, sky.sun, p.sun_angular_radius_deg * SUNLIT__DEG,
                 daylight.e_direct_normal_lx, rgb, &measured, &sun_pixels, &drawn_solid_angle);

    /* The sizes were checked on entry: these copies cannot fail. */
    if (info) {
        sunlit_sky_render_info r;
        sunlit_sky_render_info_init(&r);
        r.zenith_luminance_nits = zenith_nits;
        r.ground_luminance_nits = ground_nits;
        r.sun_solid_angle_sr = sun_solid_angle;
        r.sun_drawn_solid_angle_sr = drawn_solid_angle;
        r.sun_luminance_nits = draw ? daylight.e_direct_normal_lx / sun_solid_angle : 0.0;
        r.sun_direction_image[0] = sky.sun[0];
        r.sun_direction_image[1] = sky.sun[1];
        r.sun_direction_image[2] = sky.sun[2];
        r.sun_pixels = sun_pixels;
        r.map_sun_irradiance_lx = measured;
        SUNLIT__STRUCT_OUT(sunlit_sky_render_info, info, &r, f);
    }
    if (daylight_out)
        SUNLIT__STRUCT_OUT(sunlit_daylight, daylight_out, &daylight, f);
    *out = image;
    return SUNLIT_OK;
}

/* The caller's params over the defaults, and the output structs' sizes
 * checked before any work (core.h's size rule). */
static sunlit_status read_params(const sunlit_sky_render_params *params,
                                 const sunlit_sky_render_info *info,
                                 const sunlit_daylight *daylight_out,
                                 sunlit_sky_render_params *p, const char *f)
{
    sunlit_sky_render_params_init(p);
    sunlit_status status = SUNLIT_OK;
    if (params)
        status = SUNLIT__STRUCT_IN(sunlit_sky_render_params, p, params, f);
    if (status == SUNLIT_OK && info)
        status = SUNLIT__STRUCT_CHECK(sunlit_sky_render_info, info, f);
    if (status == SUNLIT_OK && daylight_out)
        status = SUNLIT__STRUCT_CHECK(sunlit_daylight, daylight_out, f);
    if (status == SUNLIT_OK)
        status = validate(p);
    return status;
}

sunlit_status sunlit_sky_render(const sunlit_sky_render_params *params, sunlit_image **out,
                                sunlit_sky_render_info *info, sunlit_daylight *daylight_out)
{
    const char *f = "sunlit_sky_render";
    if (!out)
        return sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_sky_render: NULL out");
    sunlit_sky_render_params p;
    sunlit_status status = read_params(params, info, daylight_out, &p, f);
    if (status != SUNLIT_OK)
        return status;
    if (p.threads == 0) {
        sunlit__pool *pool = sunlit__pool_default();
        if (!pool)
            return SUNLIT_ERROR_OUT_OF_MEMORY;
        return render_on_pool(pool, p, out, info, daylight_out, f);
    }
    /* An explicit thread count: a pool of that many threads for this call
     * (what the entry has always done with its own threads). */
    sunlit__pool *pool = NULL;
    status = sunlit__pool_create(p.threads, &pool);
    if (status != SUNLIT_OK)
        return status;
    status = render_on_pool(pool, p, out, info, daylight_out, f);
    sunlit__pool_destroy(pool);
    return status;
}

sunlit_status sunlit_sky_render_on(sunlit_device *device, const sunlit_sky_render_params *params,
                                   sunlit_image **out, sunlit_sky_render_info *info,
                                   sunlit_daylight *daylight_out)
{
    const char *f = "sunlit_sky_render_on";
    if (!device || !out)
        return sunlit__device_record(
            device, sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT, "sunlit_sky_render_on: NULL %s",
                                 !device ? "device" : "out"));
    sunlit_sky_render_params p;
    sunlit_status status = read_params(params, info, daylight_out, &p, f);
    if (status == SUNLIT_OK && p.threads != 0)
        status = sunlit__fail(SUNLIT_ERROR_INVALID_ARGUMENT,
                              "sunlit_sky_render_on: params.threads is %d, expected 0 (a render "
                              "on a device runs on the device's %d threads)",
                              p.threads, device->thread_count);
    if (status == SUNLIT_OK)
        status = render_on_pool(device->pool, p, out, info, daylight_out, f);
    return sunlit__device_record(device, status);
}

void sunlit_sky_render_info_init(sunlit_sky_render_info *value)
{
    if (!value)
        return;
    memset(value, 0, sizeof *value);
    value->size = sizeof *value;
}
