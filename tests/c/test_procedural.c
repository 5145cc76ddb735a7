/*
 * test_procedural.c — Blender's procedural textures (shading/procedural.h)
 * against the values Cycles rendered for them in Blender 3.4 and 5.0
 * (tests/data/procedural_reference.tsv, made by
 * tests/data/make_procedural_reference.py, which says how), plus a few
 * properties that hold whatever the reference. The functions are internal,
 * so this white-box test links the library's object files
 * (CMakeLists.txt, SUNLIT_WHITEBOX_TESTS).
 *
 * Tolerance: both sides compute in float, in the same order where this
 * code could follow Cycles, but Blender's kernels are built with fast-math
 * and, on AVX2 machines, fused multiply-adds, so a value may be off by a few
 * ulps per operation; a noise value passes through some hundred operations
 * per octave, up to 16 octaves. 1e-4 absolute (relative for the unbounded
 * Musgrave values above 1) is that margin with room to spare, yet far below
 * any visible or formula-level difference (a wrong constant, octave count
 * or hash moves values by 1e-2 or more). The measured agreement is printed.
 *
 * Usage: test_procedural [TABLE.tsv]
 */
#include "shading/procedural.h"

#include "check.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef SUNLIT_TEST_DATA_DIR
#define SUNLIT_TEST_DATA_DIR "tests/data"
#endif

#define TOLERANCE 1e-4
#define MAX_NUMBERS 32

/* The textures of the table, and the worst error seen for each, per
 * Blender line (0: before 5.0, 1: 5.0+). */
static const char *const texture_names[] = {"noise", "voronoi_f1", "wave", "brick", "musgrave"};
#define TEXTURE_COUNT 5
static double worst_error[TEXTURE_COUNT][2];
static int row_count[TEXTURE_COUNT][2];

static int parse_numbers(char *text, double *out, int capacity)
{
    int count = 0;
    char *cursor = text;
    while (count < capacity) {
        char *end;
        double value = strtod(cursor, &end);
        if (end == cursor)
            break;
        out[count++] = value;
        cursor = end;
    }
    return count;
}

/* Compares the computed outputs with the row's; returns the worst error
 * (relative above magnitude 1 when `relative`). */
static double compare(const float *computed, const double *expected, int count, int relative,
                      int line)
{
    double worst = 0.0;
    for (int k = 0; k < count; ++k) {
        double error = fabs((double)computed[k] - expected[k]);
        if (relative && fabs(expected[k]) > 1.0)
            error /= fabs(expected[k]);
        if (error > worst)
            worst = error;
        ++check_count;
        if (!(error <= TOLERANCE)) {
            ++check_failures;
            fprintf(stderr, "line %d: output %d = %.9g, Cycles %.9g (error %.3g)\n", line, k,
                    (double)computed[k], expected[k], error);
        }
    }
    return worst;
}

static void evaluate_row(int line, const char *blender, const char *texture, const double *point,
                         int point_count, const double *params, int param_count,
                         const double *expected, int expected_count)
{
    int texture_index = -1;
    for (int t = 0; t < TEXTURE_COUNT; ++t)
        if (strcmp(texture, texture_names[t]) == 0)
            texture_index = t;
    CHECK(texture_index >= 0 && point_count == 3);
    if (texture_index < 0 || point_count != 3)
        return;
    int blender5 = atoi(blender) >= 5;
    float p[3] = {(float)point[0], (float)point[1], (float)point[2]};
    float got[8];
    int want = 0, relative = 0;
    if (texture_index == 0 && param_count == 6) {
        sunlit__noise_texture(p, (float)params[0], (float)params[1], (float)params[2],
                              (float)params[3], (float)params[4], (int)params[5], &got[0],
                              &got[1]);
        want = 4;
    } else if (texture_index == 1 && param_count == 4) {
        if (blender5)
            sunlit__voronoi_f1_blender5(p, (float)params[0], (float)params[1], (float)params[2],
                                        (int)params[3], &got[0], &got[1], &got[4]);
        else
            sunlit__voronoi_f1(p, (float)params[0], (float)params[1], (float)params[2],
                               (int)params[3], &got[0], &got[1], &got[4]);
        want = 7;
    } else if (texture_index == 2 && param_count == 9) {
        got[0] = sunlit__wave_texture(p, (int)params[0], (int)params[1], (int)params[2],
                                      (float)params[3], (float)params[4], (float)params[5],
                                      (float)params[6], (float)params[7], (float)params[8]);
        got[1] = got[2] = got[3] = got[0];
        want = 4;
    } else if (texture_index == 3 && param_count == 19) {
        float colours[9];
        for (int k = 0; k < 9; ++k)
            colours[k] = (float)params[k];
        sunlit__brick_texture(p, colours, colours + 3, colours + 6, (float)params[9],
                              (float)params[10], (float)params[11], (float)params[12],
                              (float)params[13], (float)params[14], (float)params[15],
                              (int)params[16], (float)params[17], (int)params[18], got, &got[3]);
        want = 4;
    } else if (texture_index == 4 && param_count == 7) {
        got[0] = sunlit__musgrave_texture(p, (int)params[0], (float)params[1], (float)params[2],
                                          (float)params[3], (float)params[4], (float)params[5],
                                          (float)params[6]);
        want = 1;
        relative = 1;
    }
    CHECK(want > 0 && expected_count == want);
    if (want == 0 || expected_count != want) {
        fprintf(stderr, "line %d: %d parameters, %d outputs do not fit %s\n", line, param_count,
                expected_count, texture);
        return;
    }
    double error = compare(got, expected, want, relative, line);
    if (error > worst_error[texture_index][blender5])
        worst_error[texture_index][blender5] = error;
    ++row_count[texture_index][blender5];
}

static void test_reference_table(const char *path)
{
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        return;
    }
    char buffer[4096];
    int line = 0, rows = 0;
    while (fgets(buffer, sizeof buffer, f)) {
        ++line;
        if (buffer[0] == '#' || buffer[0] == '\n' || buffer[0] == '\0')
            continue;
        char *fields[5];
        int field_count = 0;
        char *cursor = buffer;
        while (field_count < 5) {
            fields[field_count++] = cursor;
            char *tab = strchr(cursor, '\t');
            if (!tab)
                break;
            *tab = '\0';
            cursor = tab + 1;
        }
        CHECK(field_count == 5);
        if (field_count != 5)
            continue;
        double point[MAX_NUMBERS], params[MAX_NUMBERS], expected[MAX_NUMBERS];
        int point_count = parse_numbers(fields[2], point, MAX_NUMBERS);
        int param_count = parse_numbers(fields[3], params, MAX_NUMBERS);
        int expected_count = parse_numbers(fields[4], expected, MAX_NUMBERS);
        evaluate_row(line, fields[0], fields[1], point, point_count, params, param_count,
                     expected, expected_count);
        ++rows;
    }
    fclose(f);
    /* Every texture is covered, Musgrave by Blender 3.4 only (5.0 has no
     * Musgrave node). */
    for (int t = 0; t < TEXTURE_COUNT; ++t) {
        CHECK(row_count[t][0] > 0);
        if (t != 4)
            CHECK(row_count[t][1] > 0);
    }
    printf("%d reference rows; worst error (absolute; Musgrave relative above 1):\n", rows);
    for (int t = 0; t < TEXTURE_COUNT; ++t)
        for (int v = 0; v < 2; ++v)
            if (row_count[t][v])
                printf("  %-10s %s: %4d rows, %.3g\n", texture_names[t],
                       v ? "Blender 5.x" : "Blender 3.x/4.x", row_count[t][v], worst_error[t][v]);
}

/* Properties independent of the table. */
static void test_properties(void)
{
    /* Perlin noise is 0 on the lattice, so a normalized single octave is
     * 0.5 there (the lattice is 1 apart after the scale). */
    float lattice[3] = {3.0f, -2.0f, 7.0f};
    float fac, colour[3];
    sunlit__noise_texture(lattice, 1.0f, 0.0f, 0.5f, 2.0f, 0.0f, 1, &fac, colour);
    CHECK(fac == 0.5f);
    CHECK(colour[0] == fac);
    /* Unnormalized, the same is the signed sum, 0. */
    sunlit__noise_texture(lattice, 1.0f, 0.0f, 0.5f, 2.0f, 0.0f, 0, &fac, NULL);
    CHECK(fac == 0.0f);

    /* Voronoi with randomness 0: the points are the cells' corners, so the
     * distance is that to the nearest lattice point. */
    float p[3] = {0.3f, 1.8f, -0.6f}, distance, position[3];
    sunlit__voronoi_f1(p, 1.0f, 0.0f, 1.0f, SUNLIT__VORONOI_EUCLIDEAN, &distance, colour,
                       position);
    CHECK_NEAR(distance, sqrtf(0.3f * 0.3f + 0.2f * 0.2f + 0.4f * 0.4f), 1e-6);
    CHECK_NEAR(position[0], 0.0, 1e-6);
    CHECK_NEAR(position[1], 2.0, 1e-6);
    CHECK_NEAR(position[2], -1.0, 1e-6);
    sunlit__voronoi_f1_blender5(p, 1.0f, 0.0f, 1.0f, SUNLIT__VORONOI_MANHATTAN, &distance,
                                NULL, NULL);
    CHECK_NEAR(distance, 0.9, 1e-6);

    /* Wave bands along X with the sine profile: 0 at n = 0 (the nudge of
     * svm_wave moves it by 2e-5 in n only). */
    float origin[3] = {0.0f, 0.0f, 0.0f};
    float wave = sunlit__wave_texture(origin, SUNLIT__WAVE_BANDS, SUNLIT__WAVE_DIRECTION_X,
                                      SUNLIT__WAVE_SINE, 1.0f, 0.0f, 2.0f, 1.0f, 0.5f, 0.0f);
    CHECK_NEAR(wave, 0.0, 1e-8);

    /* Brick: a point on a row's lower edge is mortar; the middle of a
     * brick is brick, its colour between color1 and color2. */
    const float c1[3] = {1.0f, 0.0f, 0.0f}, c2[3] = {0.0f, 0.0f, 1.0f}, mortar[3] = {0, 1, 0};
    float edge[3] = {0.25f, 0.0f, 0.0f}, middle[3] = {0.3f, 0.125f, 0.0f}, out[3], weight;
    sunlit__brick_texture(edge, c1, c2, mortar, 1.0f, 0.02f, 0.1f, 0.0f, 0.5f, 0.25f, 0.5f, 2,
                          1.0f, 2, out, &weight);
    CHECK(weight == 1.0f);
    CHECK(out[1] == 1.0f);
    sunlit__brick_texture(middle, c1, c2, mortar, 1.0f, 0.02f, 0.1f, 0.0f, 0.5f, 0.25f, 0.5f,
                          2, 1.0f, 2, out, &weight);
    CHECK(weight == 0.0f);
    CHECK(out[1] == 0.0f);
    CHECK_NEAR(out[0] + out[2], 1.0, 1e-6);

    /* Musgrave fBM with detail 1 is one octave of signed noise: 0 on the
     * lattice. */
    CHECK(sunlit__musgrave_texture(lattice, SUNLIT__MUSGRAVE_FBM, 1.0f, 1.0f, 2.0f, 2.0f, 0.0f,
                                   1.0f) == 0.0f);
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : SUNLIT_TEST_DATA_DIR "/procedural_reference.tsv";
    test_properties();
    test_reference_table(path);
    return check_report("test_procedural");
}
