/*
 * test_brdf_io.c — the DDR reader and writer, and the MERL reader: round
 * trips, a MERL file written here from an analytic model, spectral, BW and
 * intensity DDR files, and malformed input of every kind (each must fail
 * with a message naming the file and the line or offset). Files are written
 * in the working directory (ctest's build folder) and removed.
 */
#include "check.h"
#include "chi2.h"

#include "sunlit.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static double lum(const double rgb[3])
{
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
}

static void random_direction_above(test_rng *rng, double w[3])
{
    double z = 0.02 + 0.98 * test_rng_next(rng);
    double r = sqrt(1.0 - z * z), phi = 2.0 * PI * test_rng_next(rng);
    w[0] = r * cos(phi);
    w[1] = r * sin(phi);
    w[2] = z;
}

static int write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f);
}

/* ---- DDR ------------------------------------------------------------------ */

static void compare_tables(const sunlit_brdf *a, const sunlit_brdf *b, double tolerance)
{
    for (int axis = 0; axis < 3; ++axis) {
        int na = sunlit_brdf_axis_size(a, axis), nb = sunlit_brdf_axis_size(b, axis);
        CHECK(na == nb);
        if (na != nb)
            return;
        double va[1024], vb[1024];
        int count;
        CHECK_OK(sunlit_brdf_axis_values(a, axis, va, 1024, &count));
        CHECK_OK(sunlit_brdf_axis_values(b, axis, vb, 1024, &count));
        for (int k = 0; k < na; ++k)
            CHECK_NEAR(va[k], vb[k], 1e-9);
    }
    double worst = 0.0;
    int ns = sunlit_brdf_axis_size(a, 0), nt = sunlit_brdf_axis_size(a, 1),
        np = sunlit_brdf_axis_size(a, 2);
    for (int i = 0; i < ns; ++i)
        for (int j = 0; j < nt; ++j)
            for (int k = 0; k < np; ++k) {
                double x[3], y[3];
                CHECK_OK(sunlit_brdf_get_value(a, i, j, k, x));
                CHECK_OK(sunlit_brdf_get_value(b, i, j, k, y));
                for (int c = 0; c < 3; ++c)
                    worst = fmax(worst, fabs(x[c] - y[c]) / fmax(1e-12, fabs(x[c])));
            }
    printf("round trip: worst relative node difference %.3g\n", worst);
    CHECK(worst <= tolerance);
    /* Evaluations at random directions agree too. */
    test_rng rng = {3};
    for (int i = 0; i < 500; ++i) {
        double wi[3], wo[3], x[3], y[3];
        random_direction_above(&rng, wi);
        random_direction_above(&rng, wo);
        sunlit_brdf_evaluate(a, wi, wo, x);
        sunlit_brdf_evaluate(b, wi, wo, y);
        CHECK_REL(lum(y), lum(x), 1e-7);
    }
}

static void test_ddr_round_trip(void)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    p.model = SUNLIT_BRDF_CAR_PAINT;
    p.pearlescent = 1;
    sunlit_brdf *baked = NULL, *read = NULL;
    CHECK_OK(sunlit_brdf_bake(&p, 10, 20, 12, &baked));
    CHECK_OK(sunlit_brdf_save_ddr(baked, "test_brdf_io_paint.ddr"));
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_paint.ddr", &read));
    if (baked && read)
        compare_tables(baked, read, 1e-8);
    /* And again: written by the reader's table, same bytes of values. */
    CHECK_OK(sunlit_brdf_save_ddr(read, "test_brdf_io_paint2.ddr"));
    sunlit_brdf *again = NULL;
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_paint2.ddr", &again));
    if (read && again)
        compare_tables(read, again, 1e-8);
    sunlit_brdf_destroy(baked);
    sunlit_brdf_destroy(read);
    sunlit_brdf_destroy(again);

    /* A periodic (ASymmetrical) table with phi over the full circle and
     * values that differ on both sides of the plane of incidence. */
    const double sigma[3] = {0, 40, 80}, theta[4] = {0, 10, 60, 180};
    const double phi[5] = {0, 90, 180, 270, 360};
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_create(3, sigma, 4, theta, 5, phi, &b));
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 5; ++k) {
                double v = 0.1 * (i + 1) + 0.01 * j + (k == 1 ? 0.5 : 0.0);
                double rgb[3] = {v, 2 * v, 3 * v};
                CHECK_OK(sunlit_brdf_set_value(b, i, j, k, rgb));
            }
    CHECK_OK(sunlit_brdf_prepare(b));
    CHECK_OK(sunlit_brdf_save_ddr(b, "test_brdf_io_periodic.ddr"));
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_periodic.ddr", &read));
    if (b && read) {
        compare_tables(b, read, 1e-8);
        double x[3], y[3];
        sunlit_brdf_evaluate_angles(read, 40.0, 30.0, 90.0, x);
        sunlit_brdf_evaluate_angles(read, 40.0, 30.0, 270.0, y);
        CHECK(x[0] > y[0] + 0.1); /* not mirrored */
    }
    sunlit_brdf_destroy(b);
    sunlit_brdf_destroy(read);
    remove("test_brdf_io_paint.ddr");
    remove("test_brdf_io_paint2.ddr");
    remove("test_brdf_io_periodic.ddr");
}

/* A DDR header for sigma {0, 60}, phi {0, 180}, theta {0, 90, 180}. */
#define SMALL_AXES "sigma 2\n 0 60\nphi 2\n 0 180\ntheta 3\n 0 90 180\n"
#define SMALL_BLOCK(name, v) name "\n kbdf\n 1 1\n def\n" v "\n enddef\n"
#define TWELVE(x) " " x " " x " " x " " x " " x " " x " " x " " x " " x " " x " " x " " x

static void test_ddr_variants(void)
{
    sunlit_brdf *b = NULL;
    /* BW, PlaneSymmetrical, kbdf scaling: 0.25 * 2 = 0.5 everywhere. */
    const char *bw = ";; a grey plane-symmetrical file\nSource Measured\nTypeSym "
                     "PlaneSymmetrical\nTypeColorModel BW\nTypeData Luminance Absolute\n" SMALL_AXES
                     "bw\n kbdf\n 2 2\n def\n" TWELVE("0.25") "\n enddef\n";
    CHECK(write_text("test_brdf_io_bw.ddr", bw) == 0);
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_bw.ddr", &b));
    if (b) {
        double rgb[3];
        sunlit_brdf_evaluate_angles(b, 30.0, 20.0, 45.0, rgb);
        CHECK_NEAR(rgb[0], 0.5, 1e-12);
        CHECK_NEAR(rgb[2], 0.5, 1e-12);
    }
    sunlit_brdf_destroy(b);
    b = NULL;

    /* Spectral: a flat spectrum of 0.3 at 5 wavelengths is grey 0.3; a
     * spectrum high only at long wavelengths is red. */
    char spectral[8192];
    int n = snprintf(spectral, sizeof spectral,
                     "TypeSym ASymmetrical\nTypeColorModel spectral 5\nTypeData Luminance "
                     "Absolute\n" SMALL_AXES);
    const double wl[5] = {400, 480, 560, 640, 720};
    for (int k = 0; k < 5; ++k)
        n += snprintf(spectral + n, sizeof spectral - n, "wl %g\n def\n%s\n enddef\n", wl[k],
                      TWELVE("0.3"));
    CHECK(write_text("test_brdf_io_spectral.ddr", spectral) == 0);
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_spectral.ddr", &b));
    if (b) {
        double rgb[3];
        sunlit_brdf_evaluate_angles(b, 30.0, 20.0, 45.0, rgb);
        for (int c = 0; c < 3; ++c)
            CHECK_NEAR(rgb[c], 0.3, 1e-9);
    }
    sunlit_brdf_destroy(b);
    b = NULL;
    n = snprintf(spectral, sizeof spectral,
                 "TypeColorModel spectral 5\nTypeData Luminance Absolute\n" SMALL_AXES);
    for (int k = 0; k < 5; ++k)
        n += snprintf(spectral + n, sizeof spectral - n, "wl %g\n def\n%s\n enddef\n", wl[k],
                      k >= 3 ? TWELVE("0.8") : TWELVE("0.0"));
    CHECK(write_text("test_brdf_io_spectral.ddr", spectral) == 0);
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_spectral.ddr", &b));
    if (b) {
        double rgb[3];
        sunlit_brdf_evaluate_angles(b, 30.0, 20.0, 45.0, rgb);
        CHECK(rgb[0] > 2.0 * rgb[1] && rgb[0] > 2.0 * rgb[2]);
    }
    sunlit_brdf_destroy(b);
    b = NULL;

    /* Intensity data of a white Lambertian: v = f_r cos(theta_o) =
     * cos(theta_o) / pi; read back as pi f_r = 1 wherever cos > 0. */
    const double sig[2] = {0, 60}, phi[2] = {0, 180}, th[3] = {0, 30, 60};
    char intensity[8192];
    n = snprintf(intensity, sizeof intensity,
                 "TypeSym PlaneSymmetrical\nTypeColorModel RGB\nTypeData Intensity Absolute\n"
                 "sigma 2\n 0 60\nphi 2\n 0 180\ntheta 3\n 0 30 60\n");
    for (int c = 0; c < 3; ++c) {
        n += snprintf(intensity + n, sizeof intensity - n, "%s\n def\n",
                      c == 0 ? "red" : c == 1 ? "gre" : "blu");
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 3; ++k) {
                    double wi[3], wo[3];
                    sunlit_brdf_angles_to_directions(sig[i], th[k], phi[j], wi, wo);
                    n += snprintf(intensity + n, sizeof intensity - n, " %.17g",
                                  fmax(0.0, wo[2]) / PI);
                }
        n += snprintf(intensity + n, sizeof intensity - n, "\n enddef\n");
    }
    CHECK(write_text("test_brdf_io_intensity.ddr", intensity) == 0);
    CHECK_OK(sunlit_brdf_load_ddr("test_brdf_io_intensity.ddr", &b));
    if (b) {
        double rgb[3];
        CHECK_OK(sunlit_brdf_get_value(b, 1, 1, 0, rgb));
        CHECK_NEAR(rgb[1], 1.0, 1e-12);
        CHECK_OK(sunlit_brdf_get_value(b, 0, 2, 1, rgb));
        CHECK_NEAR(rgb[1], 1.0, 1e-12);
    }
    sunlit_brdf_destroy(b);
    remove("test_brdf_io_bw.ddr");
    remove("test_brdf_io_spectral.ddr");
    remove("test_brdf_io_intensity.ddr");
}

/* A malformed file must fail with `status`, and the message must name the
 * file and contain `detail` (for DDR, the line: "line N"). */
static void expect_bad_ddr(const char *text, sunlit_status status, const char *detail)
{
    const char *path = "test_brdf_io_bad.ddr";
    CHECK(write_text(path, text) == 0);
    sunlit_brdf *b = (sunlit_brdf *)0;
    sunlit_status got = sunlit_brdf_load_ddr(path, &b);
    CHECK(got == status);
    CHECK(b == NULL);
    const char *message = sunlit_last_error();
    int ok = strstr(message, path) != NULL && strstr(message, detail) != NULL;
    if (!ok || got != status)
        fprintf(stderr, "  message was: %s (%s), expected '%s'\n", message,
                sunlit_status_name(got), detail);
    CHECK(ok);
    remove(path);
}

static void test_ddr_bad_input(void)
{
    const char *head = "TypeColorModel RGB\nTypeData Luminance Absolute\n";
    char text[4096];
    /* Truncated in the values. */
    snprintf(text, sizeof text, "%s" SMALL_AXES "red\n def\n 1 1 1\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 12: the file ends where a BRDF value");
    /* Wrong counts: 13 values where 12 belong. */
    snprintf(text, sizeof text, "%s" SMALL_AXES SMALL_BLOCK("red", TWELVE("1") " 1"), head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 13: expected 'enddef'");
    /* NaN and negative values. */
    snprintf(text, sizeof text, "%s" SMALL_AXES "red\n def\n 1 nan 1\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 11: expected a BRDF value, found 'nan'");
    snprintf(text, sizeof text, "%s" SMALL_AXES "red\n def\n 1 -0.5 1\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 11: negative BRDF value");
    /* Axes not increasing, out of range, absurd counts. */
    snprintf(text, sizeof text, "%ssigma 3\n 0 50 40\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 4: sigma angles must increase");
    snprintf(text, sizeof text, "%stheta 2\n 0 200\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 4: theta angle 2 is 200");
    snprintf(text, sizeof text, "%stheta 999999999\n 0 1\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 3: 'theta' count 999999999");
    snprintf(text, sizeof text, "%stheta 2.5\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 3: 'theta' count 2.5");
    /* Missing channel, unknown keyword, missing axis, mismatched block. */
    snprintf(text, sizeof text, "%s" SMALL_AXES SMALL_BLOCK("red", TWELVE("1"))
                                    SMALL_BLOCK("gre", TWELVE("1")), head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "the blu channel missing");
    snprintf(text, sizeof text, "%sColour blue\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 3: unknown keyword 'Colour'");
    snprintf(text, sizeof text, "%ssigma 1\n 0\ntheta 2\n 0 90\nred\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "lacks the phi axis");
    snprintf(text, sizeof text, "%s" SMALL_AXES "bw\n def\n", head);
    expect_bad_ddr(text, SUNLIT_ERROR_FORMAT, "line 9: data block 'bw' does not match");
    snprintf(text, sizeof text, "TypeSym PlaneSymmetrical\n%s" SMALL_AXES, head);
    expect_bad_ddr("TypeSym PlaneSymmetrical\nsigma 1\n 0\nphi 2\n 0 270\ntheta 2\n 0 9\nbw\n",
                   SUNLIT_ERROR_FORMAT, "PlaneSymmetrical data must have phi within [0, 180]");
    /* Valid but unsupported. */
    expect_bad_ddr("TypeSym ASymmetrical 4D\n", SUNLIT_ERROR_UNSUPPORTED, "line 1: anisotropic");
    expect_bad_ddr("psi 2\n 0 90\n", SUNLIT_ERROR_UNSUPPORTED, "line 1: 2 incidence azimuths");
    expect_bad_ddr("TypeData Luminance Relative\n", SUNLIT_ERROR_UNSUPPORTED,
                   "line 1: Relative data");
    expect_bad_ddr("", SUNLIT_ERROR_FORMAT, "the file ends where a data block");
    /* A number longer than any real one is not silently cut. */
    char long_number[400] = "sigma 1\n 1";
    for (int k = 0; k < 300; ++k)
        strcat(long_number, "0");
    expect_bad_ddr(long_number, SUNLIT_ERROR_FORMAT, "line 2: expected an angle in degrees");
    /* A file that does not exist. */
    sunlit_brdf *b = NULL;
    CHECK_STATUS(sunlit_brdf_load_ddr("test_brdf_io_missing.ddr", &b), SUNLIT_ERROR_IO);
    CHECK(strstr(sunlit_last_error(), "test_brdf_io_missing.ddr") != NULL);
}

/* ---- MERL ----------------------------------------------------------------- */

static void put_le32(FILE *f, int32_t v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    unsigned char b[4] = {u & 0xff, (u >> 8) & 0xff, (u >> 16) & 0xff, (u >> 24) & 0xff};
    fwrite(b, 1, 4, f);
}

static void put_le_double(FILE *f, double v)
{
    uint64_t u;
    memcpy(&u, &v, 8);
    unsigned char b[8];
    for (int k = 0; k < 8; ++k)
        b[k] = (unsigned char)(u >> (8 * k));
    fwrite(b, 1, 8, f);
}

/* Rotate v about a unit axis (Rodrigues). */
static void rotate(const double v[3], const double a[3], double angle, double out[3])
{
    double c = cos(angle), s = sin(angle), d = a[0] * v[0] + a[1] * v[1] + a[2] * v[2];
    double x[3] = {a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2],
                   a[0] * v[1] - a[1] * v[0]};
    for (int k = 0; k < 3; ++k)
        out[k] = v[k] * c + a[k] * d * (1 - c) + x[k] * s;
}

/* Write a MERL file of the model: at each sample (theta_h, theta_d, phi_d)
 * build w_i, w_o from the half and difference vectors (phi_h = 0) and store
 * f_r divided by the channel scale; below the horizon MERL's -1 marker. */
static int write_merl(const char *path, const sunlit_brdf_model_params *p, int nh, int nd,
                      int np)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    put_le32(f, nh);
    put_le32(f, nd);
    put_le32(f, np);
    const double scale[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};
    const double binormal[3] = {0, 1, 0};
    size_t count = (size_t)nh * nd * np;
    double *values = malloc(count * 3 * sizeof(double));
    if (!values) {
        fclose(f);
        return -1;
    }
    for (int i = 0; i < nh; ++i) {
        double th = ((double)i / nh) * ((double)i / nh) * (PI / 2.0);
        for (int j = 0; j < nd; ++j) {
            double td = (double)j / nd * (PI / 2.0);
            for (int k = 0; k < np; ++k) {
                double pd = (double)k / np * PI;
                double d[3] = {sin(td) * cos(pd), sin(td) * sin(pd), cos(td)};
                double wi[3], h[3] = {sin(th), 0, cos(th)}, wo[3], rgb[3] = {-1, -1, -1};
                rotate(d, binormal, th, wi);
                double dot = wi[0] * h[0] + wi[1] * h[1] + wi[2] * h[2];
                for (int q = 0; q < 3; ++q)
                    wo[q] = 2.0 * dot * h[q] - wi[q];
                if (wi[2] > 0.0 && wo[2] > 0.0) {
                    sunlit_brdf_model_evaluate(p, wi, wo, rgb);
                    for (int c = 0; c < 3; ++c)
                        rgb[c] = rgb[c] / PI / scale[c];
                }
                size_t index = ((size_t)i * nd + j) * np + k;
                for (int c = 0; c < 3; ++c)
                    values[(size_t)c * count + index] = rgb[c];
            }
        }
    }
    for (size_t k = 0; k < count * 3; ++k)
        put_le_double(f, values[k]);
    free(values);
    return fclose(f);
}

static void test_merl(void)
{
    sunlit_brdf_model_params p;
    sunlit_brdf_model_params_init(&p);
    p.model = SUNLIT_BRDF_GGX_DIELECTRIC;
    p.roughness = 0.3;
    CHECK(write_merl("test_brdf_io.binary", &p, 90, 90, 180) == 0);
    sunlit_brdf *b = NULL;
    CHECK_OK(sunlit_brdf_load_merl("test_brdf_io.binary", 24, 32, 24, &b));
    if (b) {
        /* Against the analytic model away from grazing angles (where both
         * the MERL grid and the table are coarse). */
        test_rng rng = {77};
        double num = 0.0, den = 0.0;
        for (int i = 0; i < 20000; ++i) {
            double wi[3], wo[3], t[3], m[3];
            random_direction_above(&rng, wi);
            random_direction_above(&rng, wo);
            if (wi[2] < 0.2 || wo[2] < 0.2)
                continue;
            sunlit_brdf_evaluate(b, wi, wo, t);
            CHECK_OK(sunlit_brdf_model_evaluate(&p, wi, wo, m));
            num += (lum(t) - lum(m)) * (lum(t) - lum(m));
            den += lum(m) * lum(m);
        }
        double e = sqrt(num / den);
        printf("MERL from GGX dielectric alpha 0.3, read into 24x32x24: relative RMS %.4f\n", e);
        CHECK(e < 0.05);
        double at[3], am[3];
        CHECK_OK(sunlit_brdf_albedo(b, 30.0, at));
        CHECK_OK(sunlit_brdf_model_albedo(&p, 30.0, am));
        CHECK_REL(at[1], am[1], 0.05);
    }
    sunlit_brdf_destroy(b);
    b = NULL;

    /* Malformed MERL: truncated, absurd sizes, NaN. */
    FILE *f = fopen("test_brdf_io_bad.binary", "wb");
    put_le32(f, 90);
    put_le32(f, 90);
    put_le32(f, 180);
    for (int k = 0; k < 100; ++k)
        put_le_double(f, 1.0);
    fclose(f);
    CHECK_STATUS(sunlit_brdf_load_merl("test_brdf_io_bad.binary", 8, 8, 8, &b),
                 SUNLIT_ERROR_FORMAT);
    CHECK(strstr(sunlit_last_error(), "test_brdf_io_bad.binary") &&
          strstr(sunlit_last_error(), "truncated"));
    f = fopen("test_brdf_io_bad.binary", "wb");
    put_le32(f, 2000000000);
    put_le32(f, 90);
    put_le32(f, 180);
    fclose(f);
    CHECK_STATUS(sunlit_brdf_load_merl("test_brdf_io_bad.binary", 8, 8, 8, &b),
                 SUNLIT_ERROR_FORMAT);
    CHECK(strstr(sunlit_last_error(), "offset 0: size 2000000000") != NULL);
    f = fopen("test_brdf_io_bad.binary", "wb");
    fwrite("abc", 1, 3, f);
    fclose(f);
    CHECK_STATUS(sunlit_brdf_load_merl("test_brdf_io_bad.binary", 8, 8, 8, &b),
                 SUNLIT_ERROR_FORMAT);
    f = fopen("test_brdf_io_bad.binary", "wb");
    put_le32(f, 2);
    put_le32(f, 2);
    put_le32(f, 2);
    for (int k = 0; k < 24; ++k)
        put_le_double(f, k == 13 ? NAN : 0.5);
    fclose(f);
    CHECK_STATUS(sunlit_brdf_load_merl("test_brdf_io_bad.binary", 8, 8, 8, &b),
                 SUNLIT_ERROR_FORMAT);
    CHECK(strstr(sunlit_last_error(), "offset 116") != NULL);
    CHECK(b == NULL);
    remove("test_brdf_io.binary");
    remove("test_brdf_io_bad.binary");
}

int main(void)
{
    test_ddr_round_trip();
    test_ddr_variants();
    test_ddr_bad_input();
    test_merl();
    return check_report("test_brdf_io");
}
