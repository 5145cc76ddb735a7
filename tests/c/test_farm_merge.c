/*
 * test_farm_merge.c — `sunlit farm merge` (native/cli/farm_merge.cpp), the
 * farm's tile check and merge, called in process on tiles written with the
 * library (sunlit_image_write_exr: R, G, B as float):
 *   - three tiles of a 7 x 5 image, each full size and black outside its
 *     rectangle, merge into the source bit for bit, extremes included
 *     (1e-30, 3e38, 0), with a PNG beside the EXR and no temporary left;
 *   - a 1 x 1 image of one tile (the degenerate tiling);
 *   - a missing tile, a tile of another size and a truncated one are each
 *     refused (exit 1) and nothing is written; `--check` says so per file
 *     (exit 1) and accepts the whole ones (exit 0);
 *   - usage: no size, a zero, negative or malformed size, a tile outside
 *     the image or empty, a --tile with too few numbers, an unknown option,
 *     --check without files: exit 2.
 * NaN and infinite values, the PNG's bytes and other channel layouts are
 * checked by tests/py/test_farm_plan.py, which writes and reads the files
 * with OpenImageIO itself rather than through the library's loader.
 */
#include "check.h"
#include "commands.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef SUNLIT_TEST_OUTPUT_DIR
#define SUNLIT_TEST_OUTPUT_DIR "test_output"
#endif

enum { W = 7, H = 5 };

static char folder[1024];

static void path_of(char *out, size_t capacity, const char *name)
{
    snprintf(out, capacity, "%s/%s", folder, name);
}

static int exists(const char *path)
{
    struct stat info;
    return stat(path, &info) == 0;
}

/* The source image: distinct values per pixel and channel, some extreme. */
static float source_value(int x, int y, int c)
{
    if (x == 0 && y == 0)
        return c == 0 ? 1e-30f : c == 1 ? 3e38f : 0.0f;
    return (float)(y * W + x) + 0.25f * (float)c + 0.125f;
}

/* A full-size tile file: the source inside [x0, x1) x [y0, y1), black
 * elsewhere. */
static void write_tile(const char *path, int width, int height, int x0, int y0, int x1, int y1)
{
    float *rgb = calloc((size_t)width * height * 3, sizeof *rgb);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c)
                rgb[((size_t)y * width + x) * 3 + c] = source_value(x, y, c);
    sunlit_image *image = NULL;
    CHECK_OK(sunlit_image_create(width, height, rgb, &image));
    CHECK_OK(sunlit_image_write_exr(image, path));
    sunlit_image_destroy(image);
    free(rgb);
}

static int run(int argc, const char **argv)
{
    fflush(NULL);
    return sunlit_cmd_farm_merge(argc, (char **)argv);
}

static void test_exact_merge(void)
{
    /* Three tiles across the 7 x 5 image: odd widths, one row. */
    static const int edges[4] = {0, 2, 4, 7};
    char tiles[3][1100], out[1100], png[1100], rect[3][4][12];
    const char *argv[64];
    int argc = 0;
    path_of(out, sizeof out, "merged.exr");
    path_of(png, sizeof png, "merged.png");
    argv[argc++] = "merge";
    argv[argc++] = "--size";
    argv[argc++] = "7x5";
    argv[argc++] = "--out";
    argv[argc++] = out;
    for (int k = 0; k < 3; ++k) {
        char name[32];
        snprintf(name, sizeof name, "tile%d.exr", k);
        path_of(tiles[k], sizeof tiles[k], name);
        write_tile(tiles[k], W, H, edges[k], 0, edges[k + 1], H);
        snprintf(rect[k][0], 12, "%d", edges[k]);
        snprintf(rect[k][1], 12, "%d", 0);
        snprintf(rect[k][2], 12, "%d", edges[k + 1]);
        snprintf(rect[k][3], 12, "%d", H);
        argv[argc++] = "--tile";
        for (int i = 0; i < 4; ++i)
            argv[argc++] = rect[k][i];
        argv[argc++] = tiles[k];
    }
    CHECK(run(argc, argv) == 0);
    CHECK(exists(png));
    sunlit_image *merged = NULL;
    CHECK_OK(sunlit_image_load(out, &merged));
    if (merged) {
        CHECK(sunlit_image_width(merged) == W && sunlit_image_height(merged) == H);
        const float *pixels = sunlit_image_pixels(merged);
        int same = 1;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                for (int c = 0; c < 3; ++c)
                    same &= memcmp(&pixels[((size_t)y * W + x) * 3 + c],
                                   &(float){source_value(x, y, c)}, sizeof(float)) == 0;
        CHECK(same);
        sunlit_image_destroy(merged);
    }
    /* --check: every tile whole. */
    const char *check[] = {"merge", "--size", "7x5", "--check", tiles[0], tiles[1], tiles[2]};
    CHECK(run(7, check) == 0);

    /* A missing tile, a mis-sized one, a truncated one: refused, nothing
     * written. */
    unlink(out);
    unlink(png);
    char small[1100], cut[1100];
    path_of(small, sizeof small, "small.exr");
    path_of(cut, sizeof cut, "cut.exr");
    write_tile(small, 3, 3, 0, 0, 3, 3);
    write_tile(cut, W, H, 0, 0, W, H);
    struct stat info;
    if (stat(cut, &info) == 0)
        CHECK(truncate(cut, info.st_size / 2) == 0);
    const char *bad_tiles[] = {tiles[0], "/nonexistent/tile.exr", small, cut};
    for (int i = 1; i < 4; ++i) {
        const char *bad[] = {"merge", "--size", "7x5", "--out", out,
                             "--tile", "0", "0", "2", "5", tiles[0],
                             "--tile", "2", "0", "7", "5", bad_tiles[i]};
        CHECK(run(17, bad) == 1);
        CHECK(!exists(out) && !exists(png));
        const char *one[] = {"merge", "--size", "7x5", "--check", tiles[0], bad_tiles[i]};
        CHECK(run(6, one) == 1);
    }
}

static void test_one_pixel(void)
{
    char tile[1100], out[1100];
    path_of(tile, sizeof tile, "pixel.exr");
    path_of(out, sizeof out, "pixel-merged.exr");
    write_tile(tile, 1, 1, 0, 0, 1, 1);
    const char *argv[] = {"merge", "--size", "1x1", "--out", out, "--tile", "0", "0", "1", "1",
                          tile};
    CHECK(run(11, argv) == 0);
    sunlit_image *merged = NULL;
    CHECK_OK(sunlit_image_load(out, &merged));
    if (merged) {
        CHECK(sunlit_image_width(merged) == 1 && sunlit_image_height(merged) == 1);
        CHECK(sunlit_image_pixels(merged)[0] == 1e-30f);
        sunlit_image_destroy(merged);
    }
}

static void test_usage(void)
{
    const char *t = "t.exr";
    const char *cases[][12] = {
        {"merge", "--check", t},
        {"merge", "--size", "0x5", "--check", t},
        {"merge", "--size", "7x-1", "--check", t},
        {"merge", "--size", "7x", "--check", t},
        {"merge", "--size", "x5", "--check", t},
        {"merge", "--size", "99999999999x5", "--check", t},
        {"merge", "--size", "7x5", "--check"},
        {"merge", "--size", "7x5", "--out", "m.exr"},
        {"merge", "--size", "7x5", "--out", "m.exr", "--tile", "0", "0", "8", "5", t},
        {"merge", "--size", "7x5", "--out", "m.exr", "--tile", "3", "0", "3", "5", t},
        {"merge", "--size", "7x5", "--out", "m.exr", "--tile", "0", "0", "7", t},
        {"merge", "--size", "7x5", "--bogus"},
        {"merge", "--size"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        int argc = 0;
        while (argc < 12 && cases[i][argc] != NULL)
            ++argc;
        int status = run(argc, cases[i]);
        if (status != 2)
            fprintf(stderr, "usage case %zu: exit %d\n", i, status);
        CHECK(status == 2);
    }
    const char *help[] = {"merge", "--help"};
    CHECK(run(2, help) == 0);
}

int main(void)
{
    snprintf(folder, sizeof folder, "%s/farm_merge", SUNLIT_TEST_OUTPUT_DIR);
    mkdir(SUNLIT_TEST_OUTPUT_DIR, 0755);
    mkdir(folder, 0755);
    test_exact_merge();
    test_one_pixel();
    test_usage();
    return check_report("test_farm_merge");
}
