/*
 * test_sky.c — the sky module: the CIE general sky against a second,
 * independent evaluation of its definition, its invariants (zenith = 1,
 * symmetry about the solar meridian, finite at every edge), the hemisphere
 * integral against analytic values and brute-force quadrature, the IES
 * daylight formulas against the ratios of DESIGN.md, and the rendered map's
 * energy (sky illuminance vs E_kh, sun irradiance vs E_dn) at the seam, the
 * zenith and the horizon.
 */
#include "check.h"

#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* CIE S 011/E:2003 table 1 typed in again, row by row, independently of the
 * library's table (a, b, c, d, e). */
static const double reference_types[15][5] = {
    {4.0, -0.70, 0, -1.0, 0.00},   {4.0, -0.70, 2, -1.5, 0.15},  {1.1, -0.80, 0, -1.0, 0.00},
    {1.1, -0.80, 2, -1.5, 0.15},   {0.0, -1.00, 0, -1.0, 0.00},  {0.0, -1.00, 2, -1.5, 0.15},
    {0.0, -1.00, 5, -2.5, 0.30},   {0.0, -1.00, 10, -3.0, 0.45}, {-1.0, -0.55, 2, -1.5, 0.15},
    {-1.0, -0.55, 5, -2.5, 0.30},  {-1.0, -0.55, 10, -3.0, 0.45}, {-1.0, -0.32, 10, -3.0, 0.45},
    {-1.0, -0.32, 16, -3.0, 0.30}, {-1.0, -0.15, 16, -3.0, 0.30}, {-1.0, -0.15, 24, -2.8, 0.15},
};

/* The definition evaluated from angles, the way the standard writes it:
 * Z, alpha of the direction and Z_s, alpha_s of the sun, radians. */
static double reference_relative(int type, double z, double alpha, double zs, double alpha_s)
{
    const double *t = reference_types[type - 1];
    double a = t[0], b = t[1], c = t[2], d = t[3], e = t[4];
    double cos_chi = cos(zs) * cos(z) + sin(zs) * sin(z) * cos(alpha - alpha_s);
    if (cos_chi > 1.0)
        cos_chi = 1.0;
    if (cos_chi < -1.0)
        cos_chi = -1.0;
    double chi = acos(cos_chi);
    double f_chi = 1.0 + c * (exp(d * chi) - exp(d * PI / 2)) + e * cos_chi * cos_chi;
    double f_zs = 1.0 + c * (exp(d * zs) - exp(d * PI / 2)) + e * cos(zs) * cos(zs);
    double phi_z = cos(z) > 0 ? 1.0 + a * exp(b / cos(z)) : 1.0;
    double phi_0 = 1.0 + a * exp(b);
    return f_chi * phi_z / (f_zs * phi_0);
}

/* World direction of zenith angle z and azimuth alpha (from +Y towards +X). */
static void direction_of(double z, double alpha, double dir[3])
{
    dir[0] = sin(z) * sin(alpha);
    dir[1] = sin(z) * cos(alpha);
    dir[2] = cos(z);
}

static double relative(int type, double sun_elevation, double sun_azimuth, double z,
                       double alpha)
{
    double dir[3], value = NAN;
    direction_of(z, alpha, dir);
    CHECK_OK(sunlit_cie_relative_luminance(type, sun_elevation, sun_azimuth, dir, &value));
    return value;
}

static void test_table(void)
{
    CHECK(sunlit_cie_sky_type_count() == 15);
    for (int type = 1; type <= 15; ++type) {
        double abcde[5];
        const char *text = NULL;
        CHECK_OK(sunlit_cie_sky_parameters(type, abcde, &text));
        for (int k = 0; k < 5; ++k)
            CHECK_NEAR(abcde[k], reference_types[type - 1][k], 0.0);
        CHECK(text && strlen(text) > 5);
    }
    double keep[5] = {7, 7, 7, 7, 7};
    CHECK_STATUS(sunlit_cie_sky_parameters(0, keep, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_cie_sky_parameters(16, keep, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(keep[0] == 7);
    CHECK(strstr(sunlit_last_error(), "16") != NULL);
}

static void test_formula_against_definition(void)
{
    const double sun_elevations[] = {-10, 0, 5, 30, 60, 89.9, 90};
    int compared = 0;
    double worst = 0.0;
    for (int type = 1; type <= 15; ++type)
        for (size_t s = 0; s < sizeof sun_elevations / sizeof sun_elevations[0]; ++s) {
            double sun_az = 37.0 + 11.0 * type;
            double zs = (90.0 - sun_elevations[s]) * DEG;
            for (int iz = 0; iz <= 18; ++iz)
                for (int ia = 0; ia < 24; ++ia) {
                    double z = iz * 5.0 * DEG - (iz == 18 ? 1e-9 : 0.0);
                    double alpha = (ia * 15.0 + 3.0) * DEG;
                    double got = relative(type, sun_elevations[s], sun_az, z, alpha);
                    double want = reference_relative(type, z, alpha, zs, sun_az * DEG);
                    double err = fabs(got / want - 1.0);
                    if (err > worst)
                        worst = err;
                    ++compared;
                }
        }
    printf("formula vs definition: %d points, worst relative difference %.2e\n", compared, worst);
    /* acos in the reference loses half the digits where chi -> 0 (the grid
     * passes through the sun): |d chi| ~ 1.5e-8 rad, |f'| / f <= 3. */
    CHECK(worst < 1e-7);
}

static void test_zenith_and_symmetry(void)
{
    const double up[3] = {0, 0, 1};
    for (int type = 1; type <= 15; ++type)
        for (double h = -30.0; h <= 90.0; h += 7.5) {
            double v = NAN;
            CHECK_OK(sunlit_cie_relative_luminance(type, h, 123.0, up, &v));
            CHECK_NEAR(v, 1.0, 1e-14);
            /* Mirror pairs about the solar meridian alpha_s +- delta. */
            for (double delta = 10.0; delta < 180.0; delta += 40.0)
                for (double z = 5.0; z < 90.0; z += 20.0) {
                    double left = relative(type, h, 123.0, z * DEG, (123.0 - delta) * DEG);
                    double right = relative(type, h, 123.0, z * DEG, (123.0 + delta) * DEG);
                    CHECK_REL(left, right, 1e-12);
                }
        }
}

static void test_edges(void)
{
    /* The horizon: cos Z = 0 exactly and denormal-small; below it, 0. */
    const double horizon[3] = {1, 0, 0}, grazing[3] = {1, 0, 1e-300}, below[3] = {1, 0, -1e-6};
    for (int type = 1; type <= 15; ++type) {
        double at = NAN, near = NAN, under = NAN;
        CHECK_OK(sunlit_cie_relative_luminance(type, 30.0, 90.0, horizon, &at));
        CHECK_OK(sunlit_cie_relative_luminance(type, 30.0, 90.0, grazing, &near));
        CHECK_OK(sunlit_cie_relative_luminance(type, 30.0, 90.0, below, &under));
        CHECK(isfinite(at) && at > 0.0);
        CHECK_REL(near, at, 1e-12);
        CHECK(under == 0.0);
        /* phi(pi/2) = 1: the horizon value is f(chi) / (f(Z_s) phi(0)). */
        CHECK_REL(at, reference_relative(type, PI / 2, 90.0 * DEG, 60.0 * DEG, 90.0 * DEG), 1e-9);
        /* chi = 0 (looking at the sun), Z_s = 0 and 90 deg, sun below: finite. */
        const double elevations[] = {90.0, 0.0, -5.0, -90.0, 45.0};
        for (int k = 0; k < 5; ++k) {
            double sun[3];
            sunlit_elevation_azimuth_to_direction(elevations[k], 200.0, sun);
            double v = NAN, integral = NAN;
            CHECK_OK(sunlit_cie_relative_luminance(type, elevations[k], 200.0, sun, &v));
            CHECK(isfinite(v) && v >= 0.0);
            CHECK_OK(sunlit_cie_horizontal_integral(type, elevations[k], &integral));
            CHECK(isfinite(integral) && integral > 0.0);
        }
    }
    const double zero[3] = {0, 0, 0};
    double keep = 5.0;
    CHECK_STATUS(sunlit_cie_relative_luminance(12, 30, 0, zero, &keep),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_cie_relative_luminance(12, 91, 0, horizon, &keep),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_cie_relative_luminance(12, NAN, 0, horizon, &keep),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(keep == 5.0);
}

/* Midpoint rule on an nz x na grid of (Z, alpha) over the upper hemisphere. */
static double brute_force_integral(int type, double sun_elevation, int nz)
{
    int na = 2 * nz;
    double dz = (PI / 2) / nz, da = 2 * PI / na, sum = 0.0;
    double sun_az = 250.0;
    for (int i = 0; i < nz; ++i) {
        double z = (i + 0.5) * dz;
        double row = 0.0;
        for (int j = 0; j < na; ++j)
            row += reference_relative(type, z, (j + 0.5) * da, (90.0 - sun_elevation) * DEG,
                                      sun_az * DEG);
        sum += row * cos(z) * sin(z);
    }
    return sum * dz * da;
}

static void test_integrals(void)
{
    /* Type 5 is the uniform sky: I = int cos(theta) dw = pi exactly. */
    for (double h = -20.0; h <= 90.0; h += 22.0) {
        double integral = 0.0;
        CHECK_OK(sunlit_cie_horizontal_integral(5, h, &integral));
        CHECK_NEAR(integral, PI, 1e-11);
    }
    /* Types 1 and 3 are azimuthally uniform: I = 2 pi int phi(Z)/phi(0) cos Z sin Z dZ,
     * here by composite Simpson with 20000 panels. */
    for (int type = 1; type <= 3; type += 2) {
        const double *t = reference_types[type - 1];
        int n = 20000;
        double h = (PI / 2) / n, sum = 0.0;
        for (int i = 0; i <= n; ++i) {
            double z = i * h;
            double phi = cos(z) > 1e-300 ? 1.0 + t[0] * exp(t[1] / cos(z)) : 1.0;
            double g = phi * cos(z) * sin(z);
            sum += g * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
        }
        double want = 2 * PI * sum * h / 3 / (1.0 + t[0] * exp(t[1]));
        double integral = 0.0;
        CHECK_OK(sunlit_cie_horizontal_integral(type, 40.0, &integral));
        CHECK_REL(integral, want, 1e-10);
    }
    /* The circumsolar types against brute force at two resolutions: the
     * finer grid must be closer, and close. */
    const int types[] = {2, 8, 12, 15};
    const double elevations[] = {30.0, 90.0, 0.0, 65.0};
    for (int k = 0; k < 4; ++k) {
        double integral = 0.0;
        CHECK_OK(sunlit_cie_horizontal_integral(types[k], elevations[k], &integral));
        double coarse = brute_force_integral(types[k], elevations[k], 100);
        double fine = brute_force_integral(types[k], elevations[k], 300);
        double e_coarse = fabs(coarse / integral - 1), e_fine = fabs(fine / integral - 1);
        printf("type %2d h %4.0f: I = %.10f sr; brute force err %.2e (100) %.2e (300)\n",
               types[k], elevations[k], integral, e_coarse, e_fine);
        CHECK(e_fine < e_coarse);
        CHECK(e_fine < 1e-4);
    }
    /* Zenith luminance: L_z * I = E. */
    double integral = 0.0, lz = 0.0;
    CHECK_OK(sunlit_cie_horizontal_integral(12, 35.0, &integral));
    CHECK_OK(sunlit_cie_zenith_luminance(12, 35.0, 15000.0, &lz));
    CHECK_REL(lz * integral, 15000.0, 1e-14);
    CHECK_STATUS(sunlit_cie_zenith_luminance(12, 35.0, -1.0, &lz), SUNLIT_ERROR_INVALID_ARGUMENT);
}

static void test_ies(void)
{
    /* DESIGN.md section 3: E_sun,h / E_sky,h for the clear IES sky. */
    const double h[] = {10, 20, 30, 40, 60, 90};
    const double ratio[] = {0.94, 2.4, 3.6, 4.5, 5.7, 6.3};
    for (int k = 0; k < 6; ++k) {
        sunlit_daylight d;
        sunlit_daylight_init(&d);
        CHECK_OK(sunlit_daylight_compute(h[k], 0, SUNLIT_SKY_CLEAR, &d));
        printf("h %2.0f: m %.4f E_dn %.0f E_dh %.0f E_kh %.0f ratio %.3f\n", h[k], d.air_mass,
               d.e_direct_normal_lx, d.e_direct_horizontal_lx, d.e_sky_horizontal_lx, d.ratio);
        CHECK_NEAR(d.ratio, ratio[k], 0.1);
        CHECK_REL(d.e_sky_horizontal_lx, 800.0 + 15500.0 * sqrt(sin(h[k] * DEG)), 1e-12);
        CHECK_REL(d.e_direct_horizontal_lx, d.e_direct_normal_lx * sin(h[k] * DEG), 1e-12);
        CHECK_REL(d.e_global_horizontal_lx, d.e_direct_horizontal_lx + d.e_sky_horizontal_lx,
                  1e-12);
    }
    /* Kasten & Young: m(0) = 1 to 3e-4, m(90) = 37.92. */
    CHECK_NEAR(sunlit_air_mass(0.0), 1.0, 5e-4);
    CHECK_NEAR(sunlit_air_mass(90.0), 37.92, 0.01);
    CHECK_NEAR(sunlit_air_mass(60.0), 1.9947, 0.002); /* near 1 / cos 60 = 2 */
    CHECK(sunlit_air_mass(120.0) == sunlit_air_mass(90.0));
    CHECK(isfinite(sunlit_air_mass(NAN)));
    /* Eccentricity: perihelion on 2 January, mean distance near day 93. */
    CHECK_NEAR(sunlit_eccentricity_factor(2), 1.034, 1e-12);
    CHECK_NEAR(sunlit_eccentricity_factor(184), 1.0 + 0.034 * cos(2 * PI * 182 / 365), 1e-12);
    CHECK(sunlit_eccentricity_factor(184) < 0.967); /* aphelion, early July */
    CHECK_NEAR(sunlit_eccentricity_factor(93), 1.0, 0.001);
    CHECK(sunlit_eccentricity_factor(0) == 1.0);
    sunlit_daylight d;
    sunlit_daylight_init(&d);
    CHECK_OK(sunlit_daylight_compute(90.0, 2, SUNLIT_SKY_CLEAR, &d));
    CHECK_REL(d.e_extraterrestrial_lx, 127500.0 * 1.034, 1e-12);
    CHECK_REL(d.e_direct_normal_lx, 127500.0 * 1.034 * exp(-0.21 * d.air_mass), 1e-12);
    /* Partly cloudy and overcast. */
    CHECK_OK(sunlit_daylight_compute(30.0, 0, SUNLIT_SKY_PARTLY_CLOUDY, &d));
    CHECK_REL(d.e_sky_horizontal_lx, 300.0 + 45000.0 * 0.5, 1e-12);
    CHECK_REL(d.e_direct_normal_lx, 127500.0 * exp(-0.80 * sunlit_air_mass(60.0)), 1e-12);
    CHECK_OK(sunlit_daylight_compute(30.0, 0, SUNLIT_SKY_OVERCAST, &d));
    CHECK_REL(d.e_sky_horizontal_lx, 300.0 + 21000.0 * 0.5, 1e-12);
    CHECK(d.e_direct_normal_lx == 0.0 && d.ratio == 0.0);
    /* At and below the horizon: finite, night below. */
    CHECK_OK(sunlit_daylight_compute(0.0, 0, SUNLIT_SKY_CLEAR, &d));
    CHECK_NEAR(d.e_sky_horizontal_lx, 800.0, 1e-9);
    CHECK_NEAR(d.e_direct_horizontal_lx, 0.0, 1e-9);
    CHECK(d.e_direct_normal_lx > 0.0 && d.e_direct_normal_lx < 100.0);
    CHECK_OK(sunlit_daylight_compute(-3.0, 0, SUNLIT_SKY_CLEAR, &d));
    CHECK(d.e_sky_horizontal_lx == 0.0 && d.e_direct_normal_lx == 0.0 && d.ratio == 0.0);
    CHECK(isfinite(d.air_mass));
    CHECK_STATUS(sunlit_daylight_compute(30.0, 367, SUNLIT_SKY_CLEAR, &d),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_daylight_compute(30.0, 0, (sunlit_sky_condition)7, &d),
                 SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strcmp(sunlit_sky_condition_name(SUNLIT_SKY_PARTLY_CLOUDY), "partly_cloudy") == 0);
}

/* Sum over the map of (with - without) * cos(angle to sun) * dw: the sun's
 * irradiance at normal incidence, measured from the pixels with each pixel
 * seen from its centre (sun == NULL: no cosine, the integral of L dw). */
static double sun_irradiance(const sunlit_image *with, const sunlit_image *without,
                             const double sun[3])
{
    int w = sunlit_image_width(with), h = sunlit_image_height(with);
    const float *a = sunlit_image_pixels(with), *b = sunlit_image_pixels(without);
    double sum = 0.0;
    for (int row = 0; row < h; ++row) {
        double dw = sunlit_equirect_pixel_solid_angle(w, h, row);
        for (int col = 0; col < w; ++col) {
            size_t i = 3 * ((size_t)row * w + col);
            double diff = (double)a[i + 1] - (double)b[i + 1];
            if (diff == 0.0)
                continue;
            double dir[3], cosine = 1.0;
            sunlit_equirect_direction((col + 0.5) / w, (row + 0.5) / h, dir);
            if (sun)
                cosine = dir[0] * sun[0] + dir[1] * sun[1] + dir[2] * sun[2];
            sum += diff * cosine * dw;
        }
    }
    return sum;
}

static void render_pair(const sunlit_sky_render_params *p, sunlit_image **with,
                        sunlit_image **without, sunlit_sky_render_info *info,
                        sunlit_daylight *daylight)
{
    sunlit_sky_render_params q = *p;
    q.include_sun = 1;
    CHECK_OK(sunlit_sky_render(&q, with, info, daylight));
    q.include_sun = 0;
    CHECK_OK(sunlit_sky_render(&q, without, NULL, NULL));
}

static void check_sun_case(const char *name, int width, double elevation, double azimuth,
                           double rotation)
{
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = width;
    p.sun_elevation_deg = elevation;
    p.sun_azimuth_deg = azimuth;
    p.hdri_rotation_deg = rotation;
    p.supersampling = 2;
    sunlit_image *with = NULL, *without = NULL;
    sunlit_sky_render_info info;
    sunlit_sky_render_info_init(&info);
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    render_pair(&p, &with, &without, &info, &daylight);
    if (!with || !without)
        return;
    double sun[3];
    sunlit_elevation_azimuth_to_direction(elevation, azimuth - rotation, sun);
    double measured = sun_irradiance(with, without, NULL);
    double centred = sun_irradiance(with, without, sun);
    printf("sun %-9s W %5d: E_dn %.3f lx, map %.3f lx (rel %.1e), centre-cosine %.1e, "
           "%lld pixels\n",
           name, width, daylight.e_direct_normal_lx, measured,
           measured / daylight.e_direct_normal_lx - 1,
           centred / daylight.e_direct_normal_lx - 1, (long long)info.sun_pixels);
    CHECK_REL(measured, daylight.e_direct_normal_lx, 1e-3);
    CHECK_REL(info.map_sun_irradiance_lx, daylight.e_direct_normal_lx, 1e-4);
    /* Seen from the pixel centres the disc still holds E_dn when pixels are
     * small (their centres lie within a pixel of the sun). */
    if (width >= 1024)
        CHECK_REL(centred, daylight.e_direct_normal_lx, 1e-3);
    for (int k = 0; k < 3; ++k)
        CHECK_NEAR(info.sun_direction_image[k], sun[k], 1e-12);
    /* The coverage sub-grid resolves the disc's area before any
     * renormalisation: 1% even for a disc 1.5 pixels wide. */
    printf("          drawn solid angle / true %.5f\n",
           info.sun_drawn_solid_angle_sr / info.sun_solid_angle_sr);
    CHECK_REL(info.sun_drawn_solid_angle_sr, info.sun_solid_angle_sr, 0.01);
    /* Where the disc was drawn: the luminance-weighted mean direction of the
     * sun's pixels points at the sun (across the seam and over the pole). */
    if (width >= 256) {
        int h = width / 2;
        const float *a = sunlit_image_pixels(with), *b = sunlit_image_pixels(without);
        double mean[3] = {0, 0, 0};
        for (int row = 0; row < h; ++row)
            for (int col = 0; col < width; ++col) {
                size_t i = 3 * ((size_t)row * width + col);
                double diff = (double)a[i + 1] - (double)b[i + 1], dir[3];
                sunlit_equirect_direction((col + 0.5) / width, (row + 0.5) / h, dir);
                for (int k = 0; k < 3; ++k)
                    mean[k] += diff * sunlit_equirect_pixel_solid_angle(width, h, row) * dir[k];
            }
        double norm = sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]);
        double cosine = (mean[0] * sun[0] + mean[1] * sun[1] + mean[2] * sun[2]) / norm;
        double off = acos(fmin(1.0, cosine)) / DEG;
        printf("          centroid %.4f deg from the sun\n", off);
        /* Pixel centres stand for the pixels here, so allow a sixth of one. */
        CHECK(off < 0.15 * 180.0 / h);
    }
    sunlit_image_destroy(with);
    sunlit_image_destroy(without);
}

static void test_render(void)
{
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = 1024;
    p.cie_type = 12;
    p.sun_elevation_deg = 35.0;
    p.sun_azimuth_deg = 150.0;
    p.day_of_year = 172;
    sunlit_image *with = NULL, *without = NULL;
    sunlit_sky_render_info info;
    sunlit_sky_render_info_init(&info);
    sunlit_daylight daylight;
    sunlit_daylight_init(&daylight);
    render_pair(&p, &with, &without, &info, &daylight);
    if (!with || !without)
        return;
    CHECK(sunlit_image_width(with) == 1024 && sunlit_image_height(with) == 512);
    sunlit_nits_source source;
    CHECK(sunlit_image_nits_per_unit(with, &source) == 1.0 && source == SUNLIT_NITS_CALLER);
    /* The sky alone: its horizontal illuminance is the IES E_kh. */
    double sky_lux = 0.0, all_lux = 0.0;
    CHECK_OK(sunlit_image_horizontal_illuminance(without, &sky_lux));
    CHECK_OK(sunlit_image_horizontal_illuminance(with, &all_lux));
    printf("sky W 1024: E_kh %.2f lx, map %.2f lx (rel %.1e)\n", daylight.e_sky_horizontal_lx,
           sky_lux, sky_lux / daylight.e_sky_horizontal_lx - 1);
    CHECK_REL(sky_lux, daylight.e_sky_horizontal_lx, 5e-3);
    /* The sun on the horizontal plane: E_dn sin h. */
    CHECK_REL(all_lux - sky_lux, daylight.e_direct_horizontal_lx, 5e-3);
    double sun[3];
    sunlit_elevation_azimuth_to_direction(35.0, 150.0, sun);
    CHECK_REL(sun_irradiance(with, without, sun), daylight.e_direct_normal_lx, 1e-3);
    CHECK_REL(info.sun_luminance_nits * info.sun_solid_angle_sr,
              daylight.e_direct_normal_lx, 1e-12);
    CHECK_NEAR(info.sun_solid_angle_sr, 6.8e-5, 0.1e-5);
    /* The ground: albedo * E_global / pi, every pixel of the lower half. */
    const float *px = sunlit_image_pixels(without);
    double ground = 0.2 * daylight.e_global_horizontal_lx / PI;
    CHECK_REL(info.ground_luminance_nits, ground, 1e-12);
    CHECK_REL(px[3 * (400 * 1024 + 17)], ground, 1e-6);
    CHECK_REL(px[3 * (511 * 1024 + 1023) + 2], ground, 1e-6);
    /* The zenith row approaches L_z. */
    CHECK_REL(px[3 * 5], info.zenith_luminance_nits, 0.01);
    /* The brightest pixel of the map sits at the sun. */
    const float *pw = sunlit_image_pixels(with);
    size_t best = 0;
    for (size_t i = 0; i < (size_t)1024 * 512; ++i)
        if (pw[3 * i + 1] > pw[3 * best + 1])
            best = i;
    double dir[3], e, a;
    sunlit_equirect_direction(((best % 1024) + 0.5) / 1024, ((best / 1024) + 0.5) / 512, dir);
    sunlit_direction_to_elevation_azimuth(dir, &e, &a);
    CHECK_NEAR(e, 35.0, 0.36);
    CHECK_NEAR(a, 150.0, 0.36 / cos(35.0 * DEG));
    sunlit_image_destroy(with);
    sunlit_image_destroy(without);

    /* Other conditions and types: the sky still integrates to E_kh. */
    const int types[] = {1, 5, 8, 15};
    const sunlit_sky_condition conditions[] = {SUNLIT_SKY_OVERCAST, SUNLIT_SKY_OVERCAST,
                                               SUNLIT_SKY_PARTLY_CLOUDY, SUNLIT_SKY_CLEAR};
    for (int k = 0; k < 4; ++k) {
        sunlit_sky_render_params q;
        sunlit_sky_render_params_init(&q);
        q.width = 512;
        q.cie_type = types[k];
        q.condition = conditions[k];
        q.sun_elevation_deg = 20.0 + 15.0 * k;
        q.include_sun = 0;
        q.threads = 1 + k % 2;
        sunlit_image *map = NULL;
        CHECK_OK(sunlit_sky_render(&q, &map, &info, &daylight));
        if (!map)
            continue;
        CHECK_OK(sunlit_image_horizontal_illuminance(map, &sky_lux));
        CHECK_REL(sky_lux, daylight.e_sky_horizontal_lx, 5e-3);
        sunlit_image_destroy(map);
    }

    check_sun_case("high", 1024, 35.0, 150.0, 0.0);
    check_sun_case("seam", 1024, 20.0, 270.0, 0.0);    /* u = 0 / 1 is azimuth 270 */
    check_sun_case("seam-rot", 512, 50.0, 300.0, 30.0); /* image azimuth 270 */
    check_sun_case("zenith", 1024, 89.9, 10.0, 0.0);
    check_sun_case("pole", 256, 90.0, 0.0, 0.0);
    check_sun_case("horizon", 1024, 0.1, 80.0, 0.0);
    check_sun_case("sub-pixel", 64, 40.0, 123.0, 0.0);
    check_sun_case("tiny map", 8, 40.0, 200.0, 0.0);
}

/* Rows are shared out over the workers: any thread count gives the same
 * floats, bit for bit. */
static void test_threads_agree(void)
{
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    p.width = 256;
    p.cie_type = 11;
    p.sun_elevation_deg = 52.0;
    sunlit_image *one = NULL, *three = NULL;
    p.threads = 1;
    CHECK_OK(sunlit_sky_render(&p, &one, NULL, NULL));
    p.threads = 3;
    CHECK_OK(sunlit_sky_render(&p, &three, NULL, NULL));
    if (one && three)
        CHECK(memcmp(sunlit_image_pixels(one), sunlit_image_pixels(three),
                     sizeof(float) * 3 * 256 * 128) == 0);
    sunlit_image_destroy(one);
    sunlit_image_destroy(three);
}

static void test_render_errors(void)
{
    sunlit_sky_render_params p;
    sunlit_sky_render_params_init(&p);
    sunlit_image *keep = (sunlit_image *)&p; /* must stay untouched */
    sunlit_image *out = keep;
    p.width = 1023;
    CHECK_STATUS(sunlit_sky_render(&p, &out, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_sky_render_params_init(&p);
    p.cie_type = 0;
    CHECK_STATUS(sunlit_sky_render(&p, &out, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_sky_render_params_init(&p);
    p.ground_albedo = 1.5;
    CHECK_STATUS(sunlit_sky_render(&p, &out, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_sky_render_params_init(&p);
    p.sun_angular_radius_deg = 0.0;
    CHECK_STATUS(sunlit_sky_render(&p, &out, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_sky_render_params_init(&p);
    p.day_of_year = 400;
    CHECK_STATUS(sunlit_sky_render(&p, &out, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "400") != NULL);
    CHECK(out == keep);
    CHECK_STATUS(sunlit_sky_render(NULL, NULL, NULL, NULL), SUNLIT_ERROR_INVALID_ARGUMENT);
    /* A sun below the horizon: a black, finite map. */
    sunlit_sky_render_params_init(&p);
    p.width = 64;
    p.sun_elevation_deg = -10.0;
    CHECK_OK(sunlit_sky_render(&p, &out, NULL, NULL));
    if (out != keep) {
        const float *px = sunlit_image_pixels(out);
        int finite_black = 1;
        for (int i = 0; i < 64 * 32 * 3; ++i)
            finite_black &= px[i] == 0.0f;
        CHECK(finite_black);
        sunlit_image_destroy(out);
    }
}

int main(void)
{
    test_table();
    test_formula_against_definition();
    test_zenith_and_symmetry();
    test_edges();
    test_integrals();
    test_ies();
    test_render();
    test_threads_agree();
    test_render_errors();
    return check_report("test_sky");
}
