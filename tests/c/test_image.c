/*
 * test_image.c — images and equirect geometry: Blender's mapping and its
 * inverse, per-pixel solid angles, the Lambertian identity E = pi L, file
 * I/O with metadata, and every kind of bad file.
 */
#include "check.h"
#include "synthetic.h"

#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char folder[256];

static const char *temp_path(const char *name)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", folder, name);
    return path;
}

static void write_bytes(const char *path, const void *bytes, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (f) {
        if (n)
            fwrite(bytes, 1, n, f);
        fclose(f);
    }
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void test_blender_convention(void)
{
    double d[3];
    /* The image centre looks along +X; u grows towards -Y; top row zenith. */
    sunlit_equirect_direction(0.5, 0.5, d);
    CHECK_NEAR(d[0], 1.0, 1e-12);
    CHECK_NEAR(d[1], 0.0, 1e-12);
    sunlit_equirect_direction(0.75, 0.5, d);
    CHECK_NEAR(d[1], -1.0, 1e-12);
    sunlit_equirect_direction(0.25, 0.5, d);
    CHECK_NEAR(d[1], 1.0, 1e-12);
    sunlit_equirect_direction(0.0, 0.5, d);
    CHECK_NEAR(d[0], -1.0, 1e-12);
    sunlit_equirect_direction(0.3, 0.0, d);
    CHECK_NEAR(d[2], 1.0, 1e-12);
    sunlit_equirect_direction(0.3, 1.0, d);
    CHECK_NEAR(d[2], -1.0, 1e-12);
    /* North (+Y) is azimuth 0, east (+X) 90. */
    double e, a;
    double north[3] = {0, 1, 0}, east[3] = {1, 0, 0}, south_west[3] = {-1, -1, 0};
    sunlit_direction_to_elevation_azimuth(north, &e, &a);
    CHECK_NEAR(a, 0.0, 1e-12);
    sunlit_direction_to_elevation_azimuth(east, &e, &a);
    CHECK_NEAR(a, 90.0, 1e-12);
    sunlit_direction_to_elevation_azimuth(south_west, &e, &a);
    CHECK_NEAR(a, 225.0, 1e-12);
    double zenith[3] = {0, 0, 1};
    sunlit_direction_to_elevation_azimuth(zenith, &e, &a);
    CHECK_NEAR(e, 90.0, 1e-12);
    CHECK(isfinite(a));
}

static void test_round_trips(void)
{
    double worst_uv = 0.0, worst_dir = 0.0;
    for (int i = 0; i < 2000; ++i) {
        double u = (i * 0.6180339887) - floor(i * 0.6180339887);
        double v = (i * 0.7548776662) - floor(i * 0.7548776662);
        double d[3], u2, v2;
        sunlit_equirect_direction(u, v, d);
        sunlit_equirect_uv(d, &u2, &v2);
        double du = fabs(u - u2);
        du = fmin(du, 1.0 - du); /* the seam: 0 and 1 are the same column */
        if (v > 1e-9 && v < 1 - 1e-9)
            worst_uv = fmax(worst_uv, fmax(du, fabs(v - v2)));
        double e, a, back[3];
        sunlit_direction_to_elevation_azimuth(d, &e, &a);
        sunlit_elevation_azimuth_to_direction(e, a, back);
        worst_dir = fmax(worst_dir, syn_angle_deg(d, back));
    }
    CHECK(worst_uv < 1e-12);
    CHECK(worst_dir < 1e-9);
    double zero[3] = {0, 0, 0}, u, v;
    sunlit_equirect_uv(zero, &u, &v);
    CHECK(isfinite(u) && isfinite(v));
}

static void test_solid_angles(void)
{
    const int sizes[][2] = {{4, 2}, {1024, 512}, {1000, 333}, {2, 1}, {1, 1}};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; ++s) {
        int w = sizes[s][0], h = sizes[s][1];
        double total = 0.0;
        for (int r = 0; r < h; ++r)
            total += w * sunlit_equirect_pixel_solid_angle(w, h, r);
        CHECK_NEAR(total, 4.0 * SYN_PI, 1e-12);
    }
    CHECK(sunlit_equirect_pixel_solid_angle(8, 4, -1) == 0.0);
    CHECK(sunlit_equirect_pixel_solid_angle(8, 4, 4) == 0.0);
}

/* The Lambertian identity: a uniform sky L lights a horizontal plane with
 * E = pi L, exactly, at every resolution and for odd heights too. */
static void test_uniform_sky_illuminance(void)
{
    const int sizes[][2] = {{64, 32}, {1024, 512}, {999, 501}, {4, 2}, {2, 1}, {1, 1}};
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; ++s) {
        sunlit_image *sky = syn_uniform(sizes[s][0], sizes[s][1], 2.5f);
        double lux = 0.0;
        CHECK_OK(sunlit_image_horizontal_illuminance(sky, &lux));
        CHECK_REL(lux, SYN_PI * 2.5, 1e-6);
        CHECK_OK(sunlit_image_set_nits_per_unit(sky, 100.0));
        CHECK_OK(sunlit_image_horizontal_illuminance(sky, &lux));
        CHECK_REL(lux, SYN_PI * 250.0, 1e-6);
        sunlit_image_destroy(sky);
    }
}

static void test_write_and_load(void)
{
    sunlit_image *image = syn_uniform(16, 8, 0.0f);
    float *p = sunlit_image_pixels_mutable(image);
    for (int i = 0; i < 16 * 8 * 3; ++i)
        p[i] = (float)(i * 1e-3) * ((i % 7) ? 1.0f : 1e30f);
    const char *path = temp_path("a.exr");
    /* Default scale: not written as if known. */
    CHECK_OK(sunlit_image_write_exr(image, path));
    sunlit_image *back = NULL;
    CHECK_OK(sunlit_image_load(path, &back));
    sunlit_nits_source source;
    if (back) {
        CHECK(sunlit_image_width(back) == 16 && sunlit_image_height(back) == 8);
        CHECK(memcmp(sunlit_image_pixels(back), p, 16 * 8 * 3 * sizeof(float)) == 0);
        CHECK(sunlit_image_nits_per_unit(back, &source) == 1.0);
        CHECK(source == SUNLIT_NITS_DEFAULT);
        sunlit_image_destroy(back);
        back = NULL;
    }
    /* A known scale travels as whiteLuminance. */
    CHECK_OK(sunlit_image_set_nits_per_unit(image, 179.0));
    CHECK_OK(sunlit_image_write_exr(image, path));
    CHECK_OK(sunlit_image_load(path, &back));
    if (back) {
        CHECK_NEAR(sunlit_image_nits_per_unit(back, &source), 179.0, 1e-4);
        CHECK(source == SUNLIT_NITS_FILE);
        sunlit_image_destroy(back);
        back = NULL;
    }
    /* No temporary left beside it. */
    char listing[600];
    snprintf(listing, sizeof listing, "ls %s | grep -c tmp > /dev/null", folder);
    CHECK(system(listing) != 0);

    /* Radiance EXPOSURE: 179 / EXPOSURE cd/m^2 per unit. A 4 x 2 flat RLE-free
     * file: header, resolution line, then 4-byte RGBE pixels (128,128,128,129 =
     * 1.0 each). */
    const char *hdr = temp_path("e.hdr");
    FILE *f = fopen(hdr, "wb");
    if (f) {
        fputs("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\nEXPOSURE=2.0\n\n-Y 2 +X 4\n", f);
        for (int i = 0; i < 8; ++i)
            fputs("\x80\x80\x80\x81", f);
        fclose(f);
    }
    CHECK_OK(sunlit_image_load(hdr, &back));
    if (back) {
        CHECK_NEAR(sunlit_image_nits_per_unit(back, &source), 89.5, 1e-9);
        CHECK(source == SUNLIT_NITS_FILE);
        CHECK_NEAR(sunlit_image_pixels(back)[0], 1.0, 1e-6);
        sunlit_image_destroy(back);
        back = NULL;
    }
    sunlit_image_destroy(image);
}

/* A Radiance file with no EXPOSURE line is in the format's own unit, as
 * one with EXPOSURE=1: the same picture, the same scale. */
static void test_radiance_without_exposure(void)
{
    const char *plain = temp_path("plain.hdr");
    FILE *f = fopen(plain, "wb");
    if (f) {
        fputs("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n", f);
        for (int i = 0; i < 8; ++i)
            fputs("\x80\x80\x80\x81", f);
        fclose(f);
    }
    sunlit_image *image = NULL;
    sunlit_nits_source source;
    CHECK_OK(sunlit_image_load(plain, &image));
    if (image) {
        CHECK_NEAR(sunlit_image_nits_per_unit(image, &source), 179.0, 1e-9);
        CHECK(source == SUNLIT_NITS_FILE);
        sunlit_image_destroy(image);
    }
}

/* What an image made in memory reports about its "file", and the size
 * field's checks. */
static void test_file_info(void)
{
    sunlit_image *image = syn_uniform(16, 8, 1.0f);
    sunlit_image_file_info info;
    sunlit_image_file_info_init(&info);
    sunlit_image_file_info_init(&info);
    CHECK(info.size == sizeof info);
    CHECK_OK(sunlit_image_get_file_info(image, &info));
    CHECK(info.display_width == 16 && info.display_height == 8);
    CHECK(info.data_width == 16 && info.data_height == 8);
    CHECK(!info.partial_data_window && !info.low_dynamic_range && !info.decoded_to_linear);
    CHECK(info.uncovered_pixels == 0 && info.bits_per_channel == 32);
    sunlit_image *copy = NULL;
    CHECK_OK(sunlit_image_clone(image, &copy));
    sunlit_image_file_info again;
    sunlit_image_file_info_init(&again);
    sunlit_image_file_info_init(&again);
    CHECK_OK(sunlit_image_get_file_info(copy, &again));
    CHECK(memcmp(&again, &info, sizeof info) == 0);
    /* Shorter than the struct's minimum (its size in 0.2, where every
     * struct got its size field): refused, naming it, and left untouched. */
    sunlit_image_file_info shorter;
    sunlit_image_file_info_init(&shorter);
    memset(&shorter, 0x55, sizeof shorter);
    shorter.size = offsetof(sunlit_image_file_info, partial_data_window);
    CHECK_STATUS(sunlit_image_get_file_info(image, &shorter), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK(strstr(sunlit_last_error(), "sunlit_image_file_info.size") != NULL);
    CHECK(shorter.data_height == 0x55555555);
    info.size = sizeof info + 8;
    CHECK_STATUS(sunlit_image_get_file_info(image, &info), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_image_get_file_info(NULL, &info), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_image_destroy(copy);
    sunlit_image_destroy(image);
}

static int message_names(const char *path)
{
    return strstr(sunlit_last_error(), path) != NULL;
}

static void test_bad_files(void)
{
    sunlit_image *image = NULL;
    const char *missing = temp_path("missing.exr");
    CHECK_STATUS(sunlit_image_load(missing, &image), SUNLIT_ERROR_IO);
    CHECK(message_names(missing));
    CHECK(image == NULL);

    const char *empty = temp_path("empty.exr");
    write_bytes(empty, "", 0);
    CHECK_STATUS(sunlit_image_load(empty, &image), SUNLIT_ERROR_FORMAT);
    CHECK(message_names(empty) && strstr(sunlit_last_error(), "empty"));

    const char *text = temp_path("notes.hdr");
    write_bytes(text, "this is not an image\n", 21);
    CHECK_STATUS(sunlit_image_load(text, &image), SUNLIT_ERROR_FORMAT);
    CHECK(message_names(text));

    CHECK_STATUS(sunlit_image_load(folder, &image), SUNLIT_ERROR_IO);

    /* A truncated EXR: the header survives, the pixels do not. */
    sunlit_image *big = syn_uniform(256, 128, 1.0f);
    float *p = sunlit_image_pixels_mutable(big);
    for (int i = 0; i < 256 * 128 * 3; ++i)
        p[i] = (float)((i * 7919) % 1000);
    const char *whole = temp_path("whole.exr");
    CHECK_OK(sunlit_image_write_exr(big, whole));
    FILE *f = fopen(whole, "rb");
    char *bytes = malloc(1 << 20);
    size_t n = f && bytes ? fread(bytes, 1, 1 << 20, f) : 0;
    if (f)
        fclose(f);
    const char *cut = temp_path("cut.exr");
    write_bytes(cut, bytes, n / 2);
    free(bytes);
    CHECK_STATUS(sunlit_image_load(cut, &image), SUNLIT_ERROR_FORMAT);
    CHECK(message_names(cut));
    CHECK(image == NULL);

    /* Writes that cannot happen leave nothing behind, and never damage an
     * existing file. */
    const char *nowhere = temp_path("no/such/folder/x.exr");
    CHECK_STATUS(sunlit_image_write_exr(big, nowhere), SUNLIT_ERROR_IO);
    CHECK(message_names(nowhere));
    CHECK(!file_exists(nowhere));
    const char *bad_format = temp_path("x.unknown-format");
    CHECK(sunlit_image_write_exr(big, bad_format) != SUNLIT_OK);
    CHECK(!file_exists(bad_format));
    sunlit_image_destroy(big);

    /* Argument checks. */
    CHECK_STATUS(sunlit_image_create(0, 5, NULL, &image), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_image_create(5, -1, NULL, &image), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_image_create(1 << 30, 1 << 30, NULL, &image), SUNLIT_ERROR_OUT_OF_MEMORY);
    CHECK_STATUS(sunlit_image_load(NULL, &image), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_image *one = syn_uniform(1, 1, 1.0f);
    CHECK_STATUS(sunlit_image_set_nits_per_unit(one, 0.0), SUNLIT_ERROR_INVALID_ARGUMENT);
    CHECK_STATUS(sunlit_image_set_nits_per_unit(one, NAN), SUNLIT_ERROR_INVALID_ARGUMENT);
    sunlit_image_destroy(one);
    sunlit_image_destroy(NULL);
}

static void test_status_and_version(void)
{
    CHECK(sunlit_version_number() == SUNLIT_VERSION_NUMBER);
    CHECK(strcmp(sunlit_status_name(SUNLIT_OK), "SUNLIT_OK") == 0);
    CHECK(strcmp(sunlit_status_name(SUNLIT_ERROR_IO), "SUNLIT_ERROR_IO") == 0);
    CHECK(strcmp(sunlit_status_name((sunlit_status)999), "SUNLIT_ERROR_UNKNOWN") == 0);
    /* Pinned values. */
    CHECK(SUNLIT_ERROR_INVALID_ARGUMENT == 1 && SUNLIT_ERROR_FORMAT == 4 &&
          SUNLIT_ERROR_INTERNAL == 8);
    sunlit_clear_error();
    CHECK(sunlit_last_error()[0] == '\0');
}

int main(void)
{
    snprintf(folder, sizeof folder, "/tmp/sunlit-test-image-XXXXXX");
    if (!mkdtemp(folder)) {
        perror("mkdtemp");
        return 1;
    }
    test_status_and_version();
    test_blender_convention();
    test_round_trips();
    test_solid_angles();
    test_uniform_sky_illuminance();
    test_write_and_load();
    test_bad_files();
    test_radiance_without_exposure();
    test_file_info();
    char command[300];
    snprintf(command, sizeof command, "rm -rf %s", folder);
    if (system(command) != 0)
        fprintf(stderr, "could not remove %s\n", folder);
    return check_report("test_image");
}
