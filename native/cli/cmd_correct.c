/*
 * cmd_correct.c — `sunlit correct FILE (--compensate | --reconstruct ...)`:
 * the paper's two corrections of an underestimated sun (section 4), with
 * the best fitting CIE sky type and suggested calibration pixels, and
 * optionally the corrected lights and the residual map.
 */
#include "commands.h"
#include "correct_options.h"
#include "map_report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit correct FILE --compensate [--ratio fitted|ies|4|R] [--force]\n"
            "                          [options]\n"
            "       sunlit correct FILE --reconstruct (--lat DEG --lon DEG | --location NAME)\n"
            "                          --time ISO8601 [--azimuth DEG] [--fit]\n"
            "                          --sky-pixel U,V|auto [--sky-type N] [--force] [options]\n\n"
            "Corrects a sun the panorama underestimated (docs/correction.md). Only a\n"
            "daylight panorama with a sun is corrected: a studio, an interior, a night, an\n"
            "overcast day or a twilight whose disc is below the horizon keeps its sources\n"
            "as measured (warning not_daylight, exit status 0) unless --force is given.\n"
            "  --compensate        scale the sources so sun_h = ratio x sky_h, the sky\n"
            "                      untouched, never scaling down\n"
            "  --reconstruct       the model sun's flux (IES E_dn), the map calibrated on an\n"
            "                      open-sky pixel with the CIE sky\n"
            "%s"
            "  --residual OUT.exr  the residual map (reconstruction: with the calibrated\n"
            "                      whiteLuminance)\n"
            "  --lights OUT.json   the corrected sources as parallel lights\n"
            "  --json              one JSON object on stdout\n\n"
            "The place and time (reconstruction; --time alone sets compensation's day):\n%s\n"
            "Detection:\n%s",
            correct_options_help, place_options_help, map_options_help);
}

typedef struct options {
    map_options map;
    correct_options correct;
    const char *input, *residual_path, *lights_path;
    int compensate, reconstruct, json;
} options;

/* 0 ok, 2 usage error (reported), -1: --help was printed. */
static int parse(options *o, int argc, char **argv)
{
    for (int i = 1; i < argc; ++i) {
        int used = map_options_parse(&o->map, argc, argv, &i);
        if (used == 0)
            used = correct_options_parse(&o->correct, "correct", argc, argv, &i);
        if (used < 0)
            return 2;
        if (used)
            continue;
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            return -1;
        }
        if (!strcmp(a, "--compensate")) {
            o->compensate = 1;
            continue;
        }
        if (!strcmp(a, "--reconstruct")) {
            o->reconstruct = 1;
            continue;
        }
        if (!strcmp(a, "--json")) {
            o->json = 1;
            continue;
        }
        if (a[0] == '-' && a[1] != '\0') {
            if (i + 1 >= argc) {
                fprintf(stderr, "sunlit correct: %s needs a value\n", a);
                return 2;
            }
            const char *v = argv[++i];
            if (!strcmp(a, "--residual"))
                o->residual_path = v;
            else if (!strcmp(a, "--lights"))
                o->lights_path = v;
            else {
                fprintf(stderr, "sunlit correct: unknown option '%s'\n", a);
                return 2;
            }
            continue;
        }
        if (o->input) {
            fprintf(stderr, "sunlit correct: one input file at a time ('%s' and '%s')\n",
                    o->input, a);
            return 2;
        }
        o->input = a;
    }
    /* Ranges, checked before any file is read. */
    if (map_options_check(&o->map, "correct") || correct_options_check(&o->correct, "correct"))
        return 2;
    const char *problem = NULL;
    if (!o->input)
        problem = "FILE is required";
    else if (o->compensate == o->reconstruct)
        problem = "give exactly one of --compensate and --reconstruct";
    else if (o->reconstruct)
        problem = correct_options_reconstruction_problem(&o->correct, "--reconstruct");
    if (problem) {
        fprintf(stderr, "sunlit correct: %s\n", problem);
        help(stderr);
        return 2;
    }
    return 0;
}

static double number_of(const cJSON *o, const char *name)
{
    return cJSON_GetNumberValue(cJSON_GetObjectItem(o, name));
}

/* What the compensation aimed at, in words. */
static void print_target(const cJSON *o)
{
    const char *mode = cJSON_GetStringValue(cJSON_GetObjectItem(o, "ratio_mode"));
    const cJSON *type = cJSON_GetObjectItem(o, "sky_cie_type");
    char aim[96];
    if (mode && !strcmp(mode, "fitted") && cJSON_IsNumber(type))
        snprintf(aim, sizeof aim, "the fitted sky's: CIE type %d, %s",
                 (int)cJSON_GetNumberValue(type),
                 cJSON_GetStringValue(cJSON_GetObjectItem(o, "sky_cie_condition")));
    else if (mode && !strcmp(mode, "fitted"))
        snprintf(aim, sizeof aim, "the fitted sky's: no CIE type fitted, so the clear sky's");
    else if (mode && !strcmp(mode, "ies"))
        snprintf(aim, sizeof aim, "IES");
    else
        snprintf(aim, sizeof aim, "fixed");
    /* An overcast fitted sky, or a sun at or below the horizon, has no
     * direct-sun ratio (the library's 0). */
    char sky[32] = "none", target[32] = "none";
    if (number_of(o, "sky_ratio") > 0.0)
        snprintf(sky, sizeof sky, "%.4g", number_of(o, "sky_ratio"));
    if (number_of(o, "target_ratio") > 0.0)
        snprintf(target, sizeof target, "%.4g", number_of(o, "target_ratio"));
    printf("  target ratio %s (%s); fixed %.4g, IES %.4g, fitted sky %s at %.2f deg; "
           "ratio before %.4g, sky_h %.5g lx%s\n",
           target, aim, number_of(o, "fixed_ratio"),
           number_of(o, "ies_ratio"), sky,
           number_of(o, "sun_elevation_deg"), number_of(o, "ratio_before"),
           number_of(o, "sky_illuminance_h_lx"),
           cJSON_IsTrue(cJSON_GetObjectItem(o, "already_met"))
               ? "; the map already meets the target: unchanged"
               : "");
}

/* The suns at the given time and rotation, what the fit moved, and the
 * calibration. */
static void print_reconstruction(const cJSON *o)
{
    printf("  given time %s (UTC offset %s)\n",
           cJSON_GetStringValue(cJSON_GetObjectItem(o, "given_time")),
           cJSON_GetStringValue(cJSON_GetObjectItem(o, "utc_offset_note")));
    const cJSON *given = cJSON_GetObjectItem(o, "sun_position_given");
    if (cJSON_IsObject(given)) {
        printf("  at the given time and azimuth %.2f deg: model sun at elevation %.2f deg, "
               "azimuth %.2f deg; detected at elevation %.2f deg, azimuth %.2f deg",
               number_of(given, "hdri_azimuth_deg"), number_of(given, "model_elevation_deg"),
               number_of(given, "model_azimuth_deg"), number_of(given, "detected_elevation_deg"),
               number_of(given, "detected_azimuth_world_deg"));
        if (cJSON_IsNumber(cJSON_GetObjectItem(given, "angle_deg")))
            printf("; %.2f deg apart", number_of(given, "angle_deg"));
        printf("\n");
    }
    const cJSON *change = cJSON_GetObjectItem(o, "fit_change");
    if (cJSON_IsObject(change))
        printf("  fitted time %s (shift %s), azimuth %.3f deg (moved %+.3f deg), fit residual "
               "%.4f deg\n",
               cJSON_GetStringValue(cJSON_GetObjectItem(o, "fitted_time")),
               cJSON_GetStringValue(cJSON_GetObjectItem(change, "time_shift")),
               number_of(change, "hdri_azimuth_fitted_deg"),
               number_of(change, "azimuth_change_deg"), number_of(change, "residual_deg"));
    else if (cJSON_IsTrue(cJSON_GetObjectItem(o, "fitted")))
        printf("  the fit found no time at which the model sun meets the detected one\n");
    else
        printf("  the time and azimuth as given (--fit solves them)\n");
    if (cJSON_IsTrue(cJSON_GetObjectItem(o, "model_answered")))
        printf("  CIE type %d, sky pixel (%.4f, %.4f): nits_per_unit %.6g (was %.6g)\n",
               (int)number_of(o, "sky_type"), number_of(o, "sky_u"), number_of(o, "sky_v"),
               number_of(o, "nits_per_unit"), number_of(o, "nits_per_unit_before"));
    else
        printf("  the model has no daylight sun for this map at this place and time: nothing "
               "was reconstructed\n");
}

static void print_text(const cJSON *o)
{
    const char *mode = cJSON_GetStringValue(cJSON_GetObjectItem(o, "correction"));
    int compensation = !strcmp(mode, "compensation");
    double scale = number_of(o, "scale"), asked = 1.0;
    char kept[64] = "";
    if (correct_scale_not_applied(o, &asked))
        snprintf(kept, sizeof kept, "; the correction asked %.4g", asked);
    printf("%s: %s: sun E_n %.5g lx -> %.5g lx (scale %.4g%s)\n",
           cJSON_GetStringValue(cJSON_GetObjectItem(o, "file")), mode,
           number_of(o, "sun_flux_measured_lx"), number_of(o, "sun_flux_corrected_lx"), scale,
           kept);
    const char *kind = cJSON_GetStringValue(cJSON_GetObjectItem(o, "scene_kind"));
    printf("  panorama: %s (confidence %.2f)%s\n", kind ? kind : "unknown",
           number_of(o, "scene_confidence"),
           cJSON_IsTrue(cJSON_GetObjectItem(o, "force")) &&
                   !(kind && (!strcmp(kind, "daylight_sun") || !strcmp(kind, "twilight")))
               ? "; --force: treated as daylight with a sun"
               : "");
    if (compensation) {
        print_target(o);
        const cJSON *open = cJSON_GetObjectItem(o, "open_sky_fraction");
        if (cJSON_IsTrue(cJSON_GetObjectItem(o, "already_met")) && cJSON_IsNumber(open) &&
            cJSON_GetNumberValue(open) < SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION)
            printf("  the target is unreliable here: only %.0f%% of the sky is open, so the "
                   "sky's light is cut and the ratio is met too easily\n",
                   100.0 * cJSON_GetNumberValue(open));
        if (cJSON_IsTrue(cJSON_GetObjectItem(o, "sun_clipped")))
            printf("  the sun is clipped: its measured energy is a lower bound\n");
    } else {
        print_reconstruction(o);
    }
    const cJSON *open = cJSON_GetObjectItem(o, "open_sky_fraction");
    if (cJSON_IsNumber(open) && cJSON_GetNumberValue(open) >= 0.0)
        printf("  open sky: %.0f%% of the sky from 5 to 88 deg elevation\n",
               100.0 * cJSON_GetNumberValue(open));
    const cJSON *best = cJSON_GetObjectItem(o, "best_sky_type");
    if (cJSON_IsNumber(best))
        printf("  best fitting CIE sky type %d\n", (int)cJSON_GetNumberValue(best));
    const cJSON *pixels = cJSON_GetObjectItem(o, "suggested_sky_pixels");
    const cJSON *p;
    int n = 0;
    cJSON_ArrayForEach(p, pixels)
    {
        printf("%s(%.4f, %.4f)", n++ ? " " : "  suggested sky pixels: ",
               cJSON_GetNumberValue(cJSON_GetObjectItem(p, "u")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(p, "v")));
    }
    if (n)
        printf("\n");
    correct_print_warnings(o, "  ");
}

/* Write --lights and --residual to their staging files in `outputs`; 0 or
 * 1. The caller commits both or neither. */
static int write_outputs(const options *o, cli_outputs *outputs, sunlit_image *map,
                         const sunlit_extraction *ex, const cJSON *report, double scale,
                         double nits_after)
{
    if (o->lights_path) {
        int n = 0;
        sunlit_status status = sunlit_correct_scaled_sources(ex, scale, NULL, 0, &n);
        sunlit_source *sources = n > 0 ? calloc((size_t)n, sizeof *sources) : NULL;
        if (status == SUNLIT_OK && n > 0 && !sources) {
            fprintf(stderr, "sunlit correct: out of memory\n");
            return 1;
        }
        for (int i = 0; sources && i < n; ++i)
            sunlit_source_init(&sources[i]);
        if (status == SUNLIT_OK && n > 0)
            status = sunlit_correct_scaled_sources(ex, scale, sources, n, &n);
        if (status != SUNLIT_OK) {
            free(sources);
            cli_report_failure("correct", status);
            return 1;
        }
        /* The sources' lux were measured at the map's nits_per_unit; after a
         * reconstruction the map is read at the calibrated one. */
        double nits_before = sunlit_image_nits_per_unit(map, NULL);
        double k = nits_before > 0.0 ? nits_after / nits_before : 1.0;
        cJSON *lights = cJSON_Duplicate(report, 1);
        cli_json_add_number(lights, "nits_per_unit", nits_after);
        if (o->residual_path)
            cJSON_AddStringToObject(lights, "residual", o->residual_path);
        cJSON *list = cJSON_AddArrayToObject(lights, "sources");
        for (int i = 0; i < n; ++i) {
            sources[i].illuminance_normal_lx *= k;
            sources[i].illuminance_h_lx *= k;
            cJSON_AddItemToArray(list, map_source_json(&sources[i]));
        }
        free(sources);
        char *text = cJSON_Print(lights);
        cJSON_Delete(lights);
        int failed = !text || cli_outputs_write_text(outputs, o->lights_path, text);
        if (text)
            cJSON_free(text);
        if (failed)
            return 1;
    }
    if (o->residual_path) {
        sunlit_status status = sunlit_extraction_apply(ex, map);
        if (status == SUNLIT_OK)
            status = sunlit_image_set_nits_per_unit(map, nits_after);
        if (status == SUNLIT_OK)
            status = sunlit_image_write_exr(map, cli_outputs_staging(outputs, o->residual_path));
        if (status != SUNLIT_OK) {
            cli_outputs_report_failure(outputs, o->residual_path, status);
            return 1;
        }
    }
    return 0;
}

int sunlit_cmd_correct(int argc, char **argv)
{
    options o;
    memset(&o, 0, sizeof o);
    map_options_init(&o.map);
    correct_options_init(&o.correct);
    int code = parse(&o, argc, argv);
    if (code)
        return code < 0 ? 0 : code;
    if (correct_options_resolve(&o.correct, "correct", o.reconstruct))
        return 2;

    if (cli_require_exr("correct", "--residual", o.residual_path))
        return 2;
    /* Before any work: no output may be the input or the other output. */
    cli_outputs outputs;
    cli_outputs_init(&outputs, "correct");
    cli_outputs_input(&outputs, "FILE", o.input);
    cli_outputs_add(&outputs, "--lights", o.lights_path);
    cli_outputs_add(&outputs, "--residual", o.residual_path);
    int refused = cli_outputs_check(&outputs);
    if (refused)
        return refused;

    sunlit_image *map = NULL;
    sunlit_extraction *ex = NULL;
    if (map_load_and_detect("correct", o.input, &o.map, &map, &ex, NULL))
        return 1;
    double scale = 1.0, nits = sunlit_image_nits_per_unit(map, NULL);
    cJSON *report =
        o.compensate
            ? correct_run_compensation(&o.correct, "correct", o.input, map, ex, &scale)
            : correct_run_reconstruction(&o.correct, "correct", o.input, map, ex, &scale, &nits);
    int failed = report == NULL;
    if (!failed)
        failed = write_outputs(&o, &outputs, map, ex, report, scale, nits);
    /* All or none: a failing --residual leaves no --lights behind. */
    if (failed)
        cli_outputs_abort(&outputs);
    else if (cli_outputs_commit(&outputs))
        failed = 1;
    if (!failed) {
        if (o.json)
            cli_print_json_line(report);
        else
            print_text(report);
    }
    cJSON_Delete(report);
    sunlit_extraction_destroy(ex);
    sunlit_image_destroy(map);
    return failed;
}
