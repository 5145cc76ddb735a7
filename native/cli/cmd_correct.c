/*
 * cmd_correct.c — `sunlit correct FILE (--compensate | --reconstruct ...)`:
 * the paper's two corrections of an underestimated sun (section 4), with
 * the best fitting CIE sky type and suggested calibration pixels, and
 * optionally the corrected lights and the residual map.
 */
#include "commands.h"
#include "map_report.h"
#include "place_options.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit correct FILE --compensate [--ratio 4|ies|R] [options]\n"
            "       sunlit correct FILE --reconstruct (--lat DEG --lon DEG | --location NAME)\n"
            "                          --time ISO8601 [--azimuth DEG] [--fit]\n"
            "                          --sky-pixel U,V|auto [--sky-type N] [options]\n\n"
            "Corrects a sun the panorama underestimated (docs/correction.md).\n"
            "  --compensate        scale the sources so sun_h = ratio x sky_h, the sky\n"
            "                      untouched, never scaling down\n"
            "  --ratio 4|ies|R     the paper's 4 (default), the IES clear-sky ratio for the\n"
            "                      sun's elevation, or any number R > 0\n"
            "  --day N             day of the year 1..366 for the IES ratio (default: mean\n"
            "                      distance, or the date of --time when given)\n"
            "  --reconstruct       the model sun's flux (IES E_dn), the map calibrated on an\n"
            "                      open-sky pixel with the CIE sky\n"
            "  --azimuth DEG       the HDRI's rotation about Z (Blender Mapping node, Z)\n"
            "  --fit               fit time and azimuth so the model sun meets the detected\n"
            "  --window H          search the time within +-H hours, (0, 24] (default 12)\n"
            "  --sky-pixel U,V     the calibration pixel, u, v in [0, 1], v = 0 at the top;\n"
            "                      auto: the best suggested one\n"
            "  --sky-type N        CIE type 1..15 (default: the best fitting one)\n"
            "  --condition C       clear (default) or partly_cloudy IES levels\n"
            "  --residual OUT.exr  the residual map (reconstruction: with the calibrated\n"
            "                      whiteLuminance)\n"
            "  --lights OUT.json   the corrected sources as parallel lights\n"
            "  --json              one JSON object on stdout\n\n"
            "The place and time (reconstruction; --time alone sets compensation's day):\n%s\n"
            "Detection:\n%s",
            place_options_help, map_options_help);
}

typedef struct options {
    map_options map;
    place_options where;
    const char *input, *residual_path, *lights_path;
    int compensate, reconstruct, json, fit, have_azimuth, day, auto_pixel;
    int have_sky_pixel;
    sunlit_compensation_params comp;
    sunlit_reconstruction_params rec;
    /* The reconstruction's sun fit: its parts are separate arguments. */
    sunlit_solar_params solar;
    sunlit_datetime time;
    sunlit_sun_fit_params fit_params;
} options;

static int parse_pair(const char *text, double *a, double *b)
{
    const char *comma = strchr(text, ',');
    if (!comma || comma - text > 60)
        return -1;
    char first[64];
    memcpy(first, text, (size_t)(comma - text));
    first[comma - text] = '\0';
    if (cli_parse_double("--sky-pixel", first, a) || cli_parse_double("--sky-pixel", comma + 1, b))
        return -1;
    return 0;
}

/* 0 ok, 2 usage error (reported), -1: --help was printed. */
static int parse(options *o, int argc, char **argv)
{
    for (int i = 1; i < argc; ++i) {
        int used = map_options_parse(&o->map, argc, argv, &i);
        if (used == 0)
            used = place_options_parse(&o->where, argc, argv, &i);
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
        if (!strcmp(a, "--fit")) {
            o->fit = 1;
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
            int bad = 0;
            if (!strcmp(a, "--residual"))
                o->residual_path = v;
            else if (!strcmp(a, "--lights"))
                o->lights_path = v;
            else if (!strcmp(a, "--azimuth"))
                bad = cli_parse_double(a, v, &o->fit_params.hdri_azimuth_deg), o->have_azimuth = 1;
            else if (!strcmp(a, "--window"))
                bad = cli_parse_double(a, v, &o->fit_params.window_hours);
            else if (!strcmp(a, "--sky-type")) {
                bad = cli_parse_int(a, v, &o->rec.cie_type);
                if (!bad && o->rec.cie_type == 0)
                    bad = place_check_int("correct", a, 0, 1, SUNLIT_CIE_SKY_TYPE_COUNT,
                                          "CIE standard general sky types");
            } else if (!strcmp(a, "--day")) {
                bad = cli_parse_int(a, v, &o->day);
                if (!bad && o->day == 0)
                    bad = place_check_int("correct", a, 0, 1, 366, "day of the year");
            }
            else if (!strcmp(a, "--condition")) {
                if (!strcmp(v, "clear"))
                    o->comp.condition = o->rec.condition = SUNLIT_SKY_CLEAR;
                else if (!strcmp(v, "partly_cloudy") || !strcmp(v, "partly"))
                    o->comp.condition = o->rec.condition = SUNLIT_SKY_PARTLY_CLOUDY;
                else {
                    fprintf(stderr, "sunlit correct: --condition expects clear or "
                                    "partly_cloudy, got '%s'\n", v);
                    bad = 1;
                }
            } else if (!strcmp(a, "--ratio")) {
                if (!strcmp(v, "ies")) {
                    o->comp.ratio_mode = SUNLIT_RATIO_IES;
                } else {
                    o->comp.ratio_mode = SUNLIT_RATIO_FIXED;
                    bad = cli_parse_double(a, v, &o->comp.fixed_ratio);
                    if (!bad && !(o->comp.fixed_ratio > 0.0)) {
                        fprintf(stderr, "sunlit correct: --ratio must be 'ies' or > 0\n");
                        bad = 1;
                    }
                }
            } else if (!strcmp(a, "--sky-pixel")) {
                o->have_sky_pixel = 1;
                if (!strcmp(v, "auto"))
                    o->auto_pixel = 1;
                else if (parse_pair(v, &o->rec.sky_u, &o->rec.sky_v)) {
                    fprintf(stderr, "sunlit correct: --sky-pixel expects U,V or auto, got "
                                    "'%s'\n", v);
                    bad = 1;
                } else if (!(o->rec.sky_u >= 0.0 && o->rec.sky_u <= 1.0 &&
                             o->rec.sky_v >= 0.0 && o->rec.sky_v <= 1.0)) {
                    fprintf(stderr, "sunlit correct: --sky-pixel %s is outside [0, 1]\n", v);
                    bad = 1;
                }
            } else {
                fprintf(stderr, "sunlit correct: unknown option '%s'\n", a);
                return 2;
            }
            if (bad)
                return 2;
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
    if (map_options_check(&o->map, "correct"))
        return 2;
    if ((o->rec.cie_type &&
         place_check_int("correct", "--sky-type", o->rec.cie_type, 1,
                         SUNLIT_CIE_SKY_TYPE_COUNT, "CIE standard general sky types")) ||
        (o->day && place_check_int("correct", "--day", o->day, 1, 366, "day of the year")) ||
        place_check_double("correct", "--window", o->fit_params.window_hours, 0.0, 1, 24.0, 0,
                           "hours"))
        return 2;
    const char *problem = NULL;
    if (!o->input)
        problem = "FILE is required";
    else if (o->compensate == o->reconstruct)
        problem = "give exactly one of --compensate and --reconstruct";
    else if (o->reconstruct && !o->where.time_text)
        problem = "--reconstruct needs --time";
    else if (o->reconstruct && !o->where.location_name &&
             !(o->where.have_latitude && o->where.have_longitude))
        problem = "--reconstruct needs --lat and --lon, or --location";
    else if (o->reconstruct && !o->have_sky_pixel)
        problem = "--reconstruct needs --sky-pixel U,V (or --sky-pixel auto)";
    if (problem) {
        fprintf(stderr, "sunlit correct: %s\n", problem);
        help(stderr);
        return 2;
    }
    return 0;
}

/* The place and time of a reconstruction into o->solar and o->time; 0 or 2. With
 * compensation, --time alone (no place) only dates the IES ratio. */
static int resolve_place_and_time(options *o)
{
    if (o->reconstruct) {
        if (place_options_resolve("correct", &o->where))
            return 2;
        o->solar = o->where.solar;
        o->time = o->where.when;
    } else if (o->where.time_text) {
        if (place_options_resolve_time("correct", &o->where))
            return 2;
        o->time = o->where.when;
    }
    o->fit_params.fit_time = o->fit_params.fit_azimuth = o->fit;
    if (o->auto_pixel)
        o->rec.sky_u = o->rec.sky_v = -1.0;
    return 0;
}

static void add_iso_time(cJSON *object, const char *name, const sunlit_datetime *time)
{
    char text[48];
    if (sunlit_datetime_format(time, 0, text, sizeof text) == SUNLIT_OK)
        cJSON_AddStringToObject(object, name, text);
}

/* The best CIE type and suggested pixels for the sun at (e, a) in the
 * panorama's frame, added to `o` (skipped quietly when the sky has too few
 * open pixels: the correction itself does not need them). */
static void add_sky_advice(cJSON *o, const sunlit_image *map, const sunlit_extraction *ex,
                           double elevation, double azimuth, int type_used)
{
    sunlit_sky_type_fit fit;
    sunlit_sky_type_fit_init(&fit);
    if (sunlit_correct_fit_sky_type(map, ex, elevation, azimuth, &fit) != SUNLIT_OK) {
        cJSON_AddNullToObject(o, "best_sky_type");
        return;
    }
    cJSON_AddNumberToObject(o, "best_sky_type", fit.best_type);
    cli_json_add_doubles(o, "sky_type_rms_log_error", fit.rms_log_error,
                         SUNLIT_CIE_SKY_TYPE_COUNT);
    cJSON_AddNumberToObject(o, "sky_fit_pixels", (double)fit.pixels_used);
    sunlit_sky_pixel pixels[5];
    for (int i = 0; i < 5; ++i)
        sunlit_sky_pixel_init(&pixels[i]);
    int count = 0;
    int type = type_used ? type_used : fit.best_type;
    cJSON *list = cJSON_AddArrayToObject(o, "suggested_sky_pixels");
    if (sunlit_correct_suggest_sky_pixels(map, ex, type, elevation, azimuth, pixels, 5,
                                          &count) != SUNLIT_OK)
        return;
    for (int i = 0; i < count; ++i) {
        cJSON *p = cJSON_CreateObject();
        cli_json_add_number(p, "u", pixels[i].u);
        cli_json_add_number(p, "v", pixels[i].v);
        cli_json_add_number(p, "elevation_deg", pixels[i].elevation_deg);
        cli_json_add_number(p, "sun_distance_deg", pixels[i].sun_distance_deg);
        cli_json_add_number(p, "score", pixels[i].score);
        cJSON_AddItemToArray(list, p);
    }
}

/* The correction's warnings as an array of {name, text}; always present
 * (empty when all is well): a warning is not a failure. */
static void add_warnings(cJSON *o, unsigned flags)
{
    cJSON *list = cJSON_AddArrayToObject(o, "warnings");
    for (int bit = 0; bit < 32; ++bit) {
        sunlit_correction_warning flag = (sunlit_correction_warning)(1u << bit);
        if (!(flags & (1u << bit)) || !sunlit_correction_warning_name(flag))
            continue;
        cJSON *w = cJSON_CreateObject();
        cJSON_AddStringToObject(w, "name", sunlit_correction_warning_name(flag));
        cJSON_AddStringToObject(w, "text", sunlit_correction_warning_text(flag));
        cJSON_AddItemToArray(list, w);
    }
}

/* The open-sky fraction (null when it could not be measured) and the
 * warnings, which both corrections report. */
static void add_open_sky_and_warnings(cJSON *o, double open_sky_fraction, unsigned flags)
{
    if (open_sky_fraction >= 0.0)
        cli_json_add_number(o, "open_sky_fraction", open_sky_fraction);
    else
        cJSON_AddNullToObject(o, "open_sky_fraction");
    add_warnings(o, flags);
}

static void print_warnings(const cJSON *o)
{
    const cJSON *w;
    cJSON_ArrayForEach(w, cJSON_GetObjectItem(o, "warnings"))
    {
        printf("  warning: %s: %s\n", cJSON_GetStringValue(cJSON_GetObjectItem(w, "name")),
               cJSON_GetStringValue(cJSON_GetObjectItem(w, "text")));
    }
}

static void print_text(const cJSON *o)
{
    const char *mode = cJSON_GetStringValue(cJSON_GetObjectItem(o, "correction"));
    double measured = cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sun_flux_measured_lx"));
    double corrected = cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sun_flux_corrected_lx"));
    double scale = cJSON_GetNumberValue(cJSON_GetObjectItem(o, "scale"));
    printf("%s: %s: sun E_n %.5g lx -> %.5g lx (scale %.4g)\n",
           cJSON_GetStringValue(cJSON_GetObjectItem(o, "file")), mode, measured, corrected,
           scale);
    if (!strcmp(mode, "compensation")) {
        printf("  target ratio %.4g (fixed %.4g, IES %.4g at %.2f deg); ratio before %.4g, "
               "sky_h %.5g lx%s\n",
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "target_ratio")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "fixed_ratio")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "ies_ratio")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sun_elevation_deg")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "ratio_before")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sky_illuminance_h_lx")),
               cJSON_IsTrue(cJSON_GetObjectItem(o, "already_met"))
                   ? "; the map already meets the target: unchanged"
                   : "");
        const cJSON *open = cJSON_GetObjectItem(o, "open_sky_fraction");
        if (cJSON_IsTrue(cJSON_GetObjectItem(o, "already_met")) && cJSON_IsNumber(open) &&
            cJSON_GetNumberValue(open) < SUNLIT_CORRECT_MIN_OPEN_SKY_FRACTION)
            printf("  the target is unreliable here: only %.0f%% of the sky is open, so the "
                   "sky's light is cut and the ratio is met too easily\n",
                   100.0 * cJSON_GetNumberValue(open));
        if (cJSON_IsTrue(cJSON_GetObjectItem(o, "sun_clipped")))
            printf("  the sun is clipped: its measured energy is a lower bound\n");
    } else {
        printf("  given time %s (UTC offset %s)\n",
               cJSON_GetStringValue(cJSON_GetObjectItem(o, "given_time")),
               cJSON_GetStringValue(cJSON_GetObjectItem(o, "utc_offset_note")));
        printf("  time %s (shift %.2f min), azimuth %.3f deg, fit residual %.4f deg "
               "(before %.4f)\n",
               cJSON_GetStringValue(cJSON_GetObjectItem(o, "fitted_time")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "time_shift_minutes")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "hdri_azimuth_deg")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "fit_residual_deg")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "residual_before_deg")));
        printf("  CIE type %d, sky pixel (%.4f, %.4f): nits_per_unit %.6g (was %.6g)\n",
               (int)cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sky_type")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sky_u")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "sky_v")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "nits_per_unit")),
               cJSON_GetNumberValue(cJSON_GetObjectItem(o, "nits_per_unit_before")));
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
    print_warnings(o);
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

/* The fields both corrections report first: the sun's flux (E_n) and its
 * horizontal illuminance before and after, and the scale between them. */
static cJSON *result_json(const char *input, const char *correction, double flux_measured,
                          double flux_corrected, double h_measured, double h_corrected,
                          double scale)
{
    cJSON *j = cJSON_CreateObject();
    cJSON_AddStringToObject(j, "file", input);
    cJSON_AddStringToObject(j, "correction", correction);
    cli_json_add_number(j, "sun_flux_measured_lx", flux_measured);
    cli_json_add_number(j, "sun_flux_corrected_lx", flux_corrected);
    cli_json_add_number(j, "sun_illuminance_h_measured_lx", h_measured);
    cli_json_add_number(j, "sun_illuminance_h_corrected_lx", h_corrected);
    cli_json_add_number(j, "scale", scale);
    return j;
}

static cJSON *compensate(options *o, const sunlit_image *map, const sunlit_extraction *ex,
                         double *scale)
{
    if (o->day)
        o->comp.day_of_year = o->day;
    sunlit_compensation c;
    sunlit_compensation_init(&c);
    sunlit_status status = sunlit_correct_compensate(map, ex, &o->comp, &c);
    if (status != SUNLIT_OK) {
        fprintf(stderr, "sunlit correct: %s: %s\n", o->input, cli_error_message(status));
        return NULL;
    }
    cJSON *j = result_json(o->input, "compensation", c.sun_flux_measured_lx,
                           c.sun_flux_corrected_lx, c.sun_illuminance_h_measured_lx,
                           c.sun_illuminance_h_corrected_lx, c.scale);
    cJSON_AddBoolToObject(j, "already_met", c.already_met);
    cJSON_AddStringToObject(j, "ratio_mode",
                            o->comp.ratio_mode == SUNLIT_RATIO_IES ? "ies" : "fixed");
    cli_json_add_number(j, "target_ratio", c.target_ratio);
    cli_json_add_number(j, "fixed_ratio", c.fixed_ratio);
    cli_json_add_number(j, "ies_ratio", c.ies_ratio);
    cli_json_add_number(j, "ratio_before", c.ratio_before);
    cli_json_add_number(j, "sun_elevation_deg", c.sun_elevation_deg);
    cli_json_add_number(j, "sky_illuminance_h_lx", c.sky_illuminance_h_lx);
    cli_json_add_number(j, "sources_illuminance_h_lx", c.sources_illuminance_h_lx);
    cli_json_add_number(j, "sources_illuminance_h_corrected_lx",
                        c.sources_illuminance_h_corrected_lx);
    cli_json_add_number(j, "nits_per_unit", sunlit_image_nits_per_unit(map, NULL));
    cJSON_AddBoolToObject(j, "sun_clipped", c.sun_clipped);
    cli_json_add_number(j, "extraterrestrial_lx", c.extraterrestrial_lx);
    add_open_sky_and_warnings(j, c.open_sky_fraction, c.warnings);
    if (o->where.time_text) {
        cli_json_add_number(j, "utc_offset_hours", o->time.utc_offset_hours);
        cJSON_AddStringToObject(j, "utc_offset_note", o->where.offset_note);
    }
    sunlit_source sun;
    sunlit_source_init(&sun);
    if (sunlit_extraction_source(ex, c.sun_index, &sun) == SUNLIT_OK)
        add_sky_advice(j, map, ex, sun.elevation_deg, sun.azimuth_deg, 0);
    *scale = c.scale;
    return j;
}

static cJSON *reconstruct(options *o, const sunlit_image *map, const sunlit_extraction *ex,
                          double *scale, double *nits)
{
    sunlit_reconstruction r;
    sunlit_sun_fit fit;
    sunlit_daylight daylight;
    sunlit_reconstruction_init(&r);
    sunlit_sun_fit_init(&fit);
    sunlit_daylight_init(&daylight);
    sunlit_status status = sunlit_correct_reconstruct(map, ex, &o->solar, &o->time,
                                                      &o->fit_params, &o->rec, &r, &fit,
                                                      &daylight);
    if (status != SUNLIT_OK) {
        fprintf(stderr, "sunlit correct: %s: %s\n", o->input, cli_error_message(status));
        return NULL;
    }
    cJSON *j = result_json(o->input, "reconstruction", r.sun_flux_measured_lx,
                           r.sun_flux_corrected_lx, r.sun_illuminance_h_measured_lx,
                           r.sun_illuminance_h_corrected_lx, r.scale);
    cJSON_AddBoolToObject(j, "fitted", o->fit);
    add_iso_time(j, "given_time", &o->time);
    cli_json_add_number(j, "utc_offset_hours", o->time.utc_offset_hours);
    cJSON_AddStringToObject(j, "utc_offset_source", o->where.offset_source);
    cJSON_AddStringToObject(j, "utc_offset_note", o->where.offset_note);
    sunlit_datetime fitted;
    sunlit_datetime_init(&fitted);
    if (sunlit_datetime_from_julian_day(fit.julian_day, o->time.utc_offset_hours, &fitted) ==
        SUNLIT_OK)
        add_iso_time(j, "fitted_time", &fitted);
    cli_json_add_number(j, "time_shift_minutes", fit.time_shift_minutes);
    cJSON_AddNumberToObject(j, "day_shift", fit.day_shift);
    cli_json_add_number(j, "hdri_azimuth_deg", fit.hdri_azimuth_deg);
    cJSON_AddBoolToObject(j, "azimuth_defined", fit.azimuth_defined);
    cli_json_add_number(j, "fit_residual_deg", fit.residual_deg);
    cli_json_add_number(j, "residual_before_deg", fit.residual_before_deg);
    cli_json_add_number(j, "model_sun_elevation_deg", fit.model_elevation_deg);
    cli_json_add_number(j, "model_sun_azimuth_deg", fit.model_azimuth_deg);
    cli_json_add_number(j, "detected_sun_elevation_deg", fit.detected_elevation_deg);
    cli_json_add_number(j, "detected_sun_azimuth_world_deg", fit.detected_azimuth_world_deg);
    cJSON_AddNumberToObject(j, "sky_type", r.cie_type);
    cli_json_add_number(j, "sky_type_rms_log_error_used", r.cie_rms_log_error);
    cli_json_add_number(j, "sky_u", r.sky_u);
    cli_json_add_number(j, "sky_v", r.sky_v);
    cli_json_add_number(j, "sky_pixel_elevation_deg", r.sky_elevation_deg);
    cli_json_add_number(j, "sky_pixel_sun_distance_deg", r.sky_sun_distance_deg);
    cli_json_add_number(j, "sky_pixel_model_nits", r.sky_model_nits);
    cli_json_add_number(j, "sky_pixel_map_value", r.sky_map_value);
    cli_json_add_number(j, "zenith_luminance_nits", r.zenith_luminance_nits);
    cli_json_add_number(j, "nits_per_unit_before", r.nits_per_unit_before);
    cli_json_add_number(j, "nits_per_unit", r.nits_per_unit);
    cli_json_add_number(j, "sky_illuminance_h_measured_lx", r.sky_illuminance_h_measured_lx);
    cli_json_add_number(j, "sky_illuminance_h_model_lx", r.sky_illuminance_h_model_lx);
    cJSON_AddNumberToObject(j, "day_of_year", r.day_of_year);
    cJSON_AddStringToObject(j, "condition", sunlit_sky_condition_name(o->rec.condition));
    cJSON_AddBoolToObject(j, "sun_clipped", r.sun_clipped);
    cli_json_add_number(j, "scale_model", r.scale_model);
    cli_json_add_number(j, "extraterrestrial_lx", daylight.e_extraterrestrial_lx);
    cli_json_add_number(j, "sky_pixel_log_error", r.sky_pixel_log_error);
    cli_json_add_number(j, "sky_pixel_texture", r.sky_pixel_texture);
    add_open_sky_and_warnings(j, r.open_sky_fraction, r.warnings);
    double image_azimuth = fmod(fit.model_azimuth_deg - fit.hdri_azimuth_deg + 720.0, 360.0);
    add_sky_advice(j, map, ex, fit.model_elevation_deg, image_azimuth, r.cie_type);
    *scale = r.scale;
    *nits = r.nits_per_unit;
    return j;
}

int sunlit_cmd_correct(int argc, char **argv)
{
    options o;
    memset(&o, 0, sizeof o);
    map_options_init(&o.map);
    place_options_init(&o.where);
    sunlit_compensation_params_init(&o.comp);
    sunlit_reconstruction_params_init(&o.rec);
    sunlit_solar_params_init(&o.solar);
    sunlit_datetime_init(&o.time);
    sunlit_sun_fit_params_init(&o.fit_params);
    int code = parse(&o, argc, argv);
    if (code)
        return code < 0 ? 0 : code;
    if (resolve_place_and_time(&o))
        return 2;
    if (o.compensate && o.where.time_text && !o.day) {
        /* The IES eccentricity factor wants the day of the year of --time:
         * the whole days since 1 January 00:00 on the same clock, plus 1. */
        sunlit_datetime january = o.time;
        january.month = january.day = 1;
        january.hour = january.minute = 0;
        january.second = 0.0;
        double jd_time = 0.0, jd_january = 0.0;
        if (sunlit_datetime_to_julian_day(&o.time, &jd_time) == SUNLIT_OK &&
            sunlit_datetime_to_julian_day(&january, &jd_january) == SUNLIT_OK)
            o.day = (int)floor(jd_time - jd_january) + 1;
    }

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
    cJSON *report = o.compensate ? compensate(&o, map, ex, &scale)
                                 : reconstruct(&o, map, ex, &scale, &nits);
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
