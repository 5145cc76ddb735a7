/*
 * cmd_analyze.c — `sunlit analyze FILE... [--json] [--overlay OUT.png]
 * [detection options]`: the plausibility report of each panorama (the
 * paper, section 3) and what kind of panorama it is (daylight with a sun,
 * without, twilight, night, interior, studio), one line (or one JSON
 * object) per file, and for a single file optionally the picture of its
 * detection. A file that fails is reported and the others go on; the exit
 * status is 1 if any failed.
 */
#include "commands.h"
#include "map_report.h"

#include <stdlib.h>
#include <string.h>

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit analyze FILE... [--json] [--overlay OUT.png] [options]\n\n"
            "Finds the bright sources of each equirectangular panorama and reports its\n"
            "dynamic range, the horizontal illuminance of the sources and of the sky, their\n"
            "ratio and the verdict against the paper's ranges (needs_calibration when the\n"
            "map has no absolute scale; implied_nits_per_unit offers the sun's), and what\n"
            "kind of panorama it is with the classification's confidence (0.5..1):\n"
            "daylight_sun, daylight_no_sun, twilight, night, interior or studio. `sunlit\n"
            "correct` scales the sun of daylight_sun maps only, and of twilight ones\n"
            "while their disc is above the horizon (docs/correction.md);\n"
            "sun_underestimated is said of those kinds only.\n\n"
            "  --json              one JSON object per file and line\n"
            "  --overlay OUT.png   with one FILE: also draw what was found over the map\n"
            "                      (segments, regions, sources), as `sunlit extract` does\n%s",
            map_options_help);
}

/* The name column: as wide as the longest file name of the run, at least
 * 28, so that names sharing a long prefix stay apart. The rows are printed
 * as the files are done, so the width is fixed from the argument list. */
enum { NAME_WIDTH_MIN = 28 };

static const char *base_name(const char *path)
{
    const char *name = strrchr(path, '/');
    return name ? name + 1 : path;
}

static int name_width(char **files, int count)
{
    size_t width = NAME_WIDTH_MIN;
    for (int f = 0; f < count; ++f) {
        size_t n = strlen(base_name(files[f]));
        if (n > width)
            width = n;
    }
    return width > 4096 ? 4096 : (int)width;
}

/* The kind column holds "daylight_no_sun 0.87", its longest. It comes after
 * every older column, so they keep their places counted from the left, and
 * before the flags, which stay last (a list of any length). */
enum { KIND_WIDTH = 20 };

static void print_header(int width)
{
    printf("%-*s %11s %9s %9s %-17s %3s %7s %7s %6s %6s %10s %10s %8s %-12s %-*s %s\n", width,
           "file", "size", "DR", "DR>=1nit", "verdict", "src", "elev", "azim", "r_disc", "r_reg",
           "E_h src", "E_h sky", "ratio", "nits/u", KIND_WIDTH, "kind", "flags");
}

/* A file that failed gets its own row in the table: its name, then the
 * reason (the library's message without the path it starts with). */
static void print_error_row(int width, const char *path, const char *message)
{
    size_t n = strlen(path);
    if (!strncmp(message, path, n) && message[n] == ':')
        message += n + 1;
    while (*message == ' ')
        ++message;
    printf("%-*s error: %s\n", width, base_name(path), message);
}

/* scene NULL: the classification failed (said on stderr), its column "-". */
static void print_row(int width, const char *path, const sunlit_analysis *a,
                      const sunlit_extraction *ex, const sunlit_scene_class *scene)
{
    const char *name = base_name(path);
    char size[32];
    snprintf(size, sizeof size, "%dx%d", a->width, a->height);
    sunlit_source sun;
    sunlit_source_init(&sun);
    int has_sun = sunlit_extraction_source(ex, 0, &sun) == SUNLIT_OK;
    char elevation[16] = "-", azimuth[16] = "-", disc[16] = "-", region[16] = "-";
    if (has_sun) {
        snprintf(elevation, sizeof elevation, "%.2f", sun.elevation_deg);
        snprintf(azimuth, sizeof azimuth, "%.2f", sun.azimuth_deg);
        snprintf(disc, sizeof disc, "%.3f", sun.disc_radius_deg);
        snprintf(region, sizeof region, "%.2f", sun.region_radius_deg);
    }
    /* The scale used and where from: "1(default)", "179(file)", "3.2e+04(sun)". */
    char scale[40];
    snprintf(scale, sizeof scale, "%.3g(%s)", a->nits_per_unit, map_calibration_name(a));
    char kind[48] = "-";
    if (scene)
        map_scene_label(scene->kind, scene->confidence, kind, sizeof kind);
    /* Every ratio in %g, so a ratio of 3e4 keeps the column's width as the
     * dynamic ranges do (at most 8 characters: 1.23e+45). */
    printf("%-*s %11s %9.3g %9.3g %-17s %3d %7s %7s %6s %6s %10.4g %10.4g %8.3g %-12s %-*s ",
           width, name, size, a->dynamic_range, a->dynamic_range_floored,
           sunlit_verdict_name(a->verdict), a->source_count, elevation, azimuth, disc, region,
           a->sources_illuminance_h, a->sky_illuminance_h, a->sun_sky_ratio, scale, KIND_WIDTH,
           kind);
    /* The flags: one comma-separated list, the implied scale an item of it,
     * and "-" only when the list is empty. */
    int first = 1;
    if (a->implied_nits_per_unit > 0.0 && strcmp(map_calibration_name(a), "sun") != 0) {
        printf("implied_nits_per_unit=%.4g", a->implied_nits_per_unit);
        first = 0;
    }
    for (unsigned bit = 1; bit && bit <= a->warnings; bit <<= 1) {
        if (a->warnings & bit) {
            printf("%s%s", first ? "" : ",", sunlit_warning_name((sunlit_warning)bit));
            first = 0;
        }
    }
    printf("%s\n", first ? "-" : "");
}

int sunlit_cmd_analyze(int argc, char **argv)
{
    map_options options;
    map_options_init(&options);
    int json = 0;
    const char *overlay_path = NULL;
    char **files = calloc((size_t)argc, sizeof *files);
    int file_count = 0;
    if (!files) {
        fprintf(stderr, "sunlit analyze: out of memory\n");
        return 1;
    }
    for (int i = 1; i < argc; ++i) {
        int used = map_options_parse(&options, argc, argv, &i);
        if (used < 0) {
            free(files);
            return 2;
        }
        if (used)
            continue;
        if (!strcmp(argv[i], "--json")) {
            json = 1;
        } else if (!strcmp(argv[i], "--overlay")) {
            overlay_path = cli_option_value(argc, argv, &i);
            if (!overlay_path) {
                free(files);
                return 2;
            }
        } else if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            help(stdout);
            free(files);
            return 0;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "sunlit analyze: unknown option '%s'\n", argv[i]);
            help(stderr);
            free(files);
            return 2;
        } else {
            files[file_count++] = argv[i];
        }
    }
    if (map_options_check(&options, "analyze")) {
        free(files);
        return 2;
    }
    if (file_count == 0) {
        help(stderr);
        free(files);
        return 2;
    }
    /* One overlay names one picture: with several files it would be
     * overwritten by each, so that is a usage error, said before any work. */
    if (overlay_path && file_count > 1) {
        fprintf(stderr, "sunlit analyze: --overlay draws one map; %d files were given\n",
                file_count);
        free(files);
        return 2;
    }
    if (overlay_path) {
        int refused = cli_check_output("analyze", "FILE", files[0], "--overlay", overlay_path);
        if (refused) {
            free(files);
            return refused;
        }
    }
    int width = name_width(files, file_count);
    if (!json)
        print_header(width);
    /* Rows and the messages on stderr stay in order when both streams go
     * to one terminal or file. */
    fflush(stdout);
    int failures = 0;
    for (int f = 0; f < file_count; ++f) {
        sunlit_image *map = NULL;
        sunlit_extraction *ex = NULL;
        sunlit_analysis analysis;
        sunlit_analysis_init(&analysis);
        int failed = map_load_and_detect("analyze", files[f], &options, &map, &ex, &analysis);
        /* The library's overlay writer is atomic: a failure leaves no
         * picture, and the file is then reported as failed, not analysed. */
        if (!failed && overlay_path) {
            sunlit_status status = sunlit_extraction_write_overlay(ex, map, overlay_path);
            if (status != SUNLIT_OK) {
                cli_report_failure("analyze", status);
                sunlit_extraction_destroy(ex);
                sunlit_image_destroy(map);
                failed = 1;
            }
        }
        if (failed) {
            ++failures;
            if (json) {
                cJSON *o = cJSON_CreateObject();
                cJSON_AddStringToObject(o, "file", files[f]);
                cJSON_AddStringToObject(o, "error", cli_error_message(SUNLIT_ERROR_INTERNAL));
                cli_print_json_line(o);
                cJSON_Delete(o);
            } else {
                print_error_row(width, files[f], cli_error_message(SUNLIT_ERROR_INTERNAL));
            }
            fflush(stdout);
            continue;
        }
        cJSON *o = map_analysis_json(files[f], map, &analysis, ex);
        sunlit_scene_class scene;
        sunlit_status classified = map_add_scene_json(o, map, ex, &scene);
        /* The analysis stands without the classification, so it is still
         * reported; the file counts as failed, as any computation that did
         * not complete. */
        if (classified != SUNLIT_OK) {
            ++failures;
            fprintf(stderr, "sunlit analyze: %s: what kind of panorama it is: %s\n", files[f],
                    cJSON_GetStringValue(cJSON_GetObjectItem(o, "scene_error")));
        } else {
            map_drop_daylight_warnings(o, &analysis, &scene);
        }
        if (json)
            cli_print_json_line(o);
        else
            print_row(width, files[f], &analysis, ex, classified == SUNLIT_OK ? &scene : NULL);
        cJSON_Delete(o);
        fflush(stdout);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(map);
    }
    free(files);
    if (failures && file_count > 1)
        fprintf(stderr, "sunlit analyze: %d of %d files failed\n", failures, file_count);
    return failures ? 1 : 0;
}
