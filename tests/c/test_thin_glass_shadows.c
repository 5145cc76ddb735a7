/*
 * test_thin_glass_shadows.c — light through thin sheets: a shadow ray
 * passes a thin glass sheet (SUNLIT_MATERIAL_THIN_GLASS; the add-on's
 * Transparent BSDF is one) weighted by its straight transmission
 * (1 - 2F / (1 + F)) x tint, F the Fresnel reflectance of one interface
 * at the ray's angle, and a BSDF ray going straight through scatters
 * nothing (integrator.c), so the two strategies agree. A Lambert ground of
 * albedo 0.5 under a sun 45 degrees from the zenith towards -y, seen
 * straight down by an orthographic camera over the shadow of sheets held
 * 2 m up (the camera's rays do not cross them):
 *   - a delta sun, direct light only: in the shadow of one sheet every
 *     pixel is the lit ground's times (1 - 2F / (1 + F)) x tint, per
 *     channel, to 1e-5; of two stacked sheets the square; of an opaque
 *     sheet 0; of a sheet at the smallest index (a Transparent BSDF) the
 *     tint;
 *   - a sun of 60 degrees, the BSDF half of direct light on (max_bounces
 *     0 traces the last vertex's BSDF ray) and both strategies weighed:
 *     the shadow's mean is the lit ground's times the disc's straight
 *     transmission (integrated over the disc) and the tint, within 4
 *     standard errors (counting the sheet's BSDF rays as a scattering,
 *     weight 1 after a delta bounce, would add their light on top of the
 *     shadow rays').
 */
#include "check.h"
#include "scene_parts.h"
#include "sunlit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

enum { W = 16, H = 16, PIXELS = W * H };

static const double TINT[3] = {0.9, 0.6, 0.3};

/* Fresnel reflectance of an unpolarised ray at cos_i on a dielectric of
 * index eta from air (Born & Wolf 1.5.3). */
static double fresnel(double cos_i, double eta)
{
    double sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
    if (sin_t2 >= 1.0)
        return 1.0;
    double cos_t = sqrt(1.0 - sin_t2);
    double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5 * (rs * rs + rp * rp);
}

/* What a sheet of index eta lets through of a uniform sun `angle_deg`
 * across, centred 45 degrees from the zenith, onto a horizontal ground
 * under a horizontal sheet: the integral over the disc of cos theta x
 * (1 - 2F / (1 + F)) over that of cos theta, theta from the zenith (the
 * sheet's normal and the ground's), by the midpoint rule in the disc's
 * (cos alpha, phi), where a uniform disc's solid angle is uniform. */
static double disc_transmission(double angle_deg, double eta)
{
    const double radius = 0.5 * angle_deg * PI / 180.0, tilt = 45.0 * PI / 180.0;
    const int n = 400;
    double through = 0.0, all = 0.0;
    for (int i = 0; i < n; ++i) {
        double cos_a = 1.0 - (1.0 - cos(radius)) * (i + 0.5) / n, sin_a = sqrt(1.0 - cos_a * cos_a);
        for (int j = 0; j < n; ++j) {
            double phi = 2.0 * PI * (j + 0.5) / n;
            /* The disc's axis (0, -sin tilt, cos tilt); the direction's
             * height over the ground is its z. */
            double y = sin_a * sin(phi), z = cos_a;
            double up = z * cos(tilt) + y * sin(tilt);
            if (up <= 0.0)
                continue;
            double f = fresnel(up, eta);
            through += up * (1.0 - 2.0 * f / (1.0 + f));
            all += up;
        }
    }
    return through / all;
}

/* A horizontal quad over [x0, x1] x [y0, y1] at height z, facing up. */
static int add_quad(sunlit_scene *scene, float x0, float x1, float y0, float y1, float z,
                    int material)
{
    const float corners[12] = {x0, y0, z, x1, y0, z, x1, y1, z, x0, y1, z};
    return parts_add_quad(scene, corners, material);
}

static sunlit_material *thin_glass(double ior)
{
    sunlit_material_params p;
    sunlit_material_params_init(&p);
    p.type = SUNLIT_MATERIAL_THIN_GLASS;
    p.ior = ior;
    for (int k = 0; k < 3; ++k)
        p.tint_rgb[k] = TINT[k];
    return parts_material(&p);
}

/* The ground (material 0) and `sheets` sheets of material 1 at z = 2,
 * 2.2, ... over |x|, |y| <= 20, under a sun of irradiance 4 from 45
 * degrees towards -y, `angle_deg` across: from the ground around (0, 2) the
 * whole sun, 60 degrees across included, is seen through the sheets, from
 * around (80, 2) none of it is (they lie within 2 degrees of its horizon). */
static sunlit_scene *sheet_scene(sunlit_material *sheet, int sheets, double angle_deg)
{
    sunlit_scene *scene = NULL;
    CHECK_OK(sunlit_scene_create(NULL, &scene));
    if (!scene)
        return NULL;
    sunlit_material *ground = parts_lambert(0.5);
    int index;
    CHECK_OK(sunlit_scene_add_material(scene, ground, &index));
    CHECK_OK(sunlit_scene_add_material(scene, sheet, &index));
    sunlit_material_destroy(ground);
    add_quad(scene, -100, 100, -100, 100, 0.0f, 0);
    for (int k = 0; k < sheets; ++k)
        add_quad(scene, -20, 20, -20, 20, 2.0f + 0.2f * k, 1);
    parts_add_sun(scene, 45.0, 4.0, angle_deg);
    CHECK_OK(sunlit_scene_commit(scene));
    return scene;
}

/* The mean colour and its standard error over an orthographic top view of
 * (x0, y0), 0.8 m across (16 x 16 pixel centres). */
static void view_mean(sunlit_scene *scene, double x0, double y0, int samples, double mean[3],
                      double se[3])
{
    sunlit_camera_params camera;
    sunlit_camera_params_init(&camera);
    camera.type = SUNLIT_CAMERA_ORTHOGRAPHIC;
    memcpy(camera.camera_to_world, parts_identity, sizeof parts_identity);
    camera.camera_to_world[3] = x0;
    camera.camera_to_world[7] = y0;
    camera.camera_to_world[11] = 1.0; /* under the sheets: its rays cross none */
    camera.ortho_scale = 0.8;
    sunlit_render_params p;
    sunlit_render_params_init(&p);
    p.width = W;
    p.height = H;
    p.samples = samples;
    p.max_bounces = 0;
    p.filter_width_px = 0.01;
    p.sampler = SUNLIT_SAMPLER_INDEPENDENT;
    float combined[PIXELS * 4], variance[PIXELS * 3];
    sunlit_render *r = NULL;
    memset(mean, 0, 3 * sizeof *mean);
    memset(se, 0, 3 * sizeof *se);
    CHECK_OK(sunlit_render_create(scene, &camera, &p, &r));
    if (!r)
        return;
    CHECK_OK(sunlit_render_run(r));
    CHECK_OK(sunlit_render_read_pass(r, SUNLIT_PASS_COMBINED, combined, 4, 0, 0));
    CHECK_OK(sunlit_render_read_pass(r, SUNLIT_PASS_VARIANCE, variance, 3, 0, 0));
    sunlit_render_destroy(r);
    for (int c = 0; c < 3; ++c) {
        double v = 0.0;
        for (int i = 0; i < PIXELS; ++i) {
            mean[c] += combined[4 * i + c] / PIXELS;
            v += variance[3 * i + c];
        }
        /* The variance pass is each pixel's variance of its mean. */
        se[c] = sqrt(v) / PIXELS;
    }
}

/* The shadow's colour over the lit ground's, per channel (delta sun). */
static void shadow_ratio(sunlit_material *sheet, int sheets, double ratio[3], int *uniform)
{
    sunlit_scene *scene = sheet_scene(sheet, sheets, 0.0);
    double lit[3], shadow[3], se[3];
    view_mean(scene, 80.0, 2.0, 1, lit, se);
    view_mean(scene, 0.0, 2.0, 1, shadow, se);
    for (int c = 0; c < 3; ++c)
        ratio[c] = lit[c] > 0.0 ? shadow[c] / lit[c] : -1.0;
    /* Delta sun, one sample a pixel centre: no noise to average away. */
    *uniform = se[0] == 0.0 && se[1] == 0.0 && se[2] == 0.0;
    sunlit_scene_destroy(scene);
}

int main(void)
{
    const double eta = 1.5, mu = cos(45.0 * PI / 180.0);
    const double f = fresnel(mu, eta), transmission = 1.0 - 2.0 * f / (1.0 + f);
    double expected_lit = 0.5 / PI * 4.0 * mu;
    int uniform = 0;

    sunlit_material *glass = thin_glass(eta);
    if (glass) {
        double ratio[3];
        shadow_ratio(glass, 1, ratio, &uniform);
        printf("thin glass (ior 1.5) at 45 degrees: F %.6f, straight transmission %.6f; "
               "shadow / lit %.6f %.6f %.6f (expected %.6f x tint)\n",
               f, transmission, ratio[0], ratio[1], ratio[2], transmission);
        CHECK(uniform);
        for (int c = 0; c < 3; ++c)
            CHECK_REL(ratio[c], transmission * TINT[c], 1e-5);
        shadow_ratio(glass, 2, ratio, &uniform);
        for (int c = 0; c < 3; ++c)
            CHECK_REL(ratio[c], pow(transmission * TINT[c], 2.0), 1e-5);
    }

    /* The lit ground is rho E cos / pi. */
    {
        sunlit_scene *scene = glass ? sheet_scene(glass, 1, 0.0) : NULL;
        if (scene) {
            double lit[3], se[3];
            view_mean(scene, 80.0, 2.0, 1, lit, se);
            CHECK_REL(lit[0], expected_lit, 1e-5);
            sunlit_scene_destroy(scene);
        }
    }

    /* A Transparent BSDF (the add-on's: thin glass at the smallest index):
     * the tint. */
    sunlit_material_params lp;
    sunlit_material_params_init(&lp);
    lp.type = SUNLIT_MATERIAL_THIN_GLASS;
    lp.ior = 1.0001;
    for (int k = 0; k < 3; ++k)
        lp.tint_rgb[k] = TINT[k];
    sunlit_material *transparent = parts_material(&lp);
    if (transparent) {
        double ratio[3];
        shadow_ratio(transparent, 1, ratio, &uniform);
        for (int c = 0; c < 3; ++c)
            CHECK_REL(ratio[c], TINT[c], 1e-5);
    }

    /* An opaque sheet still blocks. */
    sunlit_material *black = parts_lambert(0.0);
    if (black) {
        double ratio[3];
        shadow_ratio(black, 1, ratio, &uniform);
        CHECK(ratio[0] == 0.0 && ratio[1] == 0.0 && ratio[2] == 0.0);
    }

    /* A sun of 60 degrees: next-event estimation through the sheet and
     * BSDF rays passing it, weighed against each other (max_bounces 0 still
     * traces the ground's BSDF ray, which goes on past the sheet), the BSDF
     * rays' share about 3 %. The ratio of the shadow's mean to the lit
     * ground's is the straight transmission over the disc, within 4
     * standard errors: a BSDF ray counted as a scattering would add its light on
     * top of the shadow ray's, one stopped at the sheet would lose it. */
    if (glass) {
        sunlit_scene *scene = sheet_scene(glass, 1, 60.0);
        double lit[3], shadow[3], se_lit[3], se_shadow[3];
        view_mean(scene, 80.0, 2.0, 256, lit, se_lit);
        view_mean(scene, 0.0, 2.0, 256, shadow, se_shadow);
        const double wide = disc_transmission(60.0, eta);
        printf("60 degree sun: the disc's straight transmission %.6f (at its centre %.6f)\n",
               wide, transmission);
        for (int c = 0; c < 3; ++c) {
            double want = wide * TINT[c] * lit[c];
            double se = sqrt(se_shadow[c] * se_shadow[c] + pow(wide * TINT[c] * se_lit[c], 2.0));
            printf("60 degree sun, channel %d: shadow %.6f, expected %.6f (se %.2g, %.1f "
                   "sigma)\n",
                   c, shadow[c], want, se, fabs(shadow[c] - want) / se);
            CHECK(se > 0.0 && se < 0.01 * want);
            CHECK(fabs(shadow[c] - want) <= 4.0 * se);
        }
        sunlit_scene_destroy(scene);
    }

    sunlit_material_destroy(glass);
    sunlit_material_destroy(transparent);
    sunlit_material_destroy(black);
    return check_report("test_thin_glass_shadows");
}
