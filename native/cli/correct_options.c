/*
 * correct_options.c — see correct_options.h. The code of the corrections
 * `correct` had; `probe` renders with the same ones.
 */
#include "correct_options.h"
#include "map_report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char correct_options_help[] =
    "  --ratio 4|ies|R     compensation: the paper's 4, the IES clear-sky ratio for\n"
    "                      the sun's elevation, or any number R > 0\n"
    "  --day N             day of the year 1..366 for the IES ratio (default: mean\n"
    "                      distance, or the date of --time when given)\n"
    "  --azimuth DEG       the HDRI's rotation about Z (Blender Mapping node, Z)\n"
    "  --fit               fit time and azimuth so the model sun meets the detected\n"
    "  --window H          search the time within +-H hours, (0, 24] (default 12)\n"
    "  --sky-pixel U,V     the calibration pixel, u, v in [0, 1], v = 0 at the top;\n"
    "                      auto: the best suggested one\n"
    "  --sky-type N        CIE type 1..15 (default: the best fitting one)\n"
    "  --condition C       clear (default) or partly_cloudy IES levels\n";

void correct_options_init(correct_options *o)
{
    memset(o, 0, sizeof *o);
    place_options_init(&o->where);
    sunlit_compensation_params_init(&o->comp);
    sunlit_reconstruction_params_init(&o->rec);
    sunlit_solar_params_init(&o->solar);
    sunlit_datetime_init(&o->time);
    sunlit_sun_fit_params_init(&o->fit_params);
}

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

int correct_options_parse(correct_options *o, const char *command, int argc, char **argv, int *i)
{
    int used = place_options_parse(&o->where, argc, argv, i);
    if (used)
        return used;
    const char *a = argv[*i];
    if (!strcmp(a, "--fit")) {
        o->fit = 1;
        return 1;
    }
    static const char *const with_value[] = {"--azimuth", "--window", "--sky-type", "--day",
                                             "--condition", "--ratio", "--sky-pixel"};
    int known = 0;
    for (size_t k = 0; k < sizeof with_value / sizeof with_value[0]; ++k)
        known = known || !strcmp(a, with_value[k]);
    if (!known)
        return 0;
    if (*i + 1 >= argc) {
        fprintf(stderr, "sunlit %s: %s needs a value\n", command, a);
        return -1;
    }
    const char *v = argv[++*i];
    int bad = 0;
    if (!strcmp(a, "--azimuth")) {
        bad = cli_parse_double(a, v, &o->fit_params.hdri_azimuth_deg);
        o->have_azimuth = 1;
    } else if (!strcmp(a, "--window")) {
        bad = cli_parse_double(a, v, &o->fit_params.window_hours);
    } else if (!strcmp(a, "--sky-type")) {
        bad = cli_parse_int(a, v, &o->rec.cie_type);
        if (!bad && o->rec.cie_type == 0)
            bad = place_check_int(command, a, 0, 1, SUNLIT_CIE_SKY_TYPE_COUNT,
                                  "CIE standard general sky types");
    } else if (!strcmp(a, "--day")) {
        bad = cli_parse_int(a, v, &o->day);
        if (!bad && o->day == 0)
            bad = place_check_int(command, a, 0, 1, 366, "day of the year");
    } else if (!strcmp(a, "--condition")) {
        if (!strcmp(v, "clear"))
            o->comp.condition = o->rec.condition = SUNLIT_SKY_CLEAR;
        else if (!strcmp(v, "partly_cloudy") || !strcmp(v, "partly"))
            o->comp.condition = o->rec.condition = SUNLIT_SKY_PARTLY_CLOUDY;
        else {
            fprintf(stderr, "sunlit %s: --condition expects clear or partly_cloudy, got '%s'\n",
                    command, v);
            bad = 1;
        }
    } else if (!strcmp(a, "--ratio")) {
        o->have_ratio = 1;
        if (!strcmp(v, "ies")) {
            o->comp.ratio_mode = SUNLIT_RATIO_IES;
        } else {
            o->comp.ratio_mode = SUNLIT_RATIO_FIXED;
            bad = cli_parse_double(a, v, &o->comp.fixed_ratio);
            if (!bad && !(o->comp.fixed_ratio > 0.0)) {
                fprintf(stderr, "sunlit %s: --ratio must be 'ies' or > 0\n", command);
                bad = 1;
            }
        }
    } else { /* --sky-pixel */
        o->have_sky_pixel = 1;
        if (!strcmp(v, "auto"))
            o->auto_pixel = 1;
        else if (parse_pair(v, &o->rec.sky_u, &o->rec.sky_v)) {
            fprintf(stderr, "sunlit %s: --sky-pixel expects U,V or auto, got '%s'\n", command,
                    v);
            bad = 1;
        } else if (!(o->rec.sky_u >= 0.0 && o->rec.sky_u <= 1.0 && o->rec.sky_v >= 0.0 &&
                     o->rec.sky_v <= 1.0)) {
            fprintf(stderr, "sunlit %s: --sky-pixel %s is outside [0, 1]\n", command, v);
            bad = 1;
        }
    }
    return bad ? -1 : 1;
}

int correct_options_check(const correct_options *o, const char *command)
{
    if ((o->rec.cie_type && place_check_int(command, "--sky-type", o->rec.cie_type, 1,
                                            SUNLIT_CIE_SKY_TYPE_COUNT,
                                            "CIE standard general sky types")) ||
        (o->day && place_check_int(command, "--day", o->day, 1, 366, "day of the year")) ||
        place_check_double(command, "--window", o->fit_params.window_hours, 0.0, 1, 24.0, 0,
                           "hours"))
        return 2;
    return 0;
}

int correct_options_reconstruction_given(const correct_options *o)
{
    return o->where.location_name || o->where.have_latitude || o->where.have_longitude ||
           o->have_sky_pixel || o->rec.cie_type || o->fit || o->have_azimuth;
}

const char *correct_options_reconstruction_problem(const correct_options *o, const char *mode)
{
    static char message[160];
    const char *missing = NULL;
    if (!o->where.time_text)
        missing = "--time";
    else if (!o->where.location_name && !(o->where.have_latitude && o->where.have_longitude))
        missing = "--lat and --lon, or --location";
    else if (!o->have_sky_pixel)
        missing = "--sky-pixel U,V (or --sky-pixel auto)";
    if (!missing)
        return NULL;
    snprintf(message, sizeof message, "%s needs %s", mode, missing);
    return message;
}

int correct_options_resolve(correct_options *o, const char *command, int reconstruct)
{
    if (reconstruct) {
        if (place_options_resolve(command, &o->where))
            return 2;
        o->solar = o->where.solar;
        o->time = o->where.when;
    } else if (o->where.time_text) {
        if (place_options_resolve_time(command, &o->where))
            return 2;
        o->time = o->where.when;
    }
    o->fit_params.fit_time = o->fit_params.fit_azimuth = o->fit;
    if (o->auto_pixel)
        o->rec.sky_u = o->rec.sky_v = -1.0;
    if (!reconstruct && o->where.time_text && !o->day) {
        /* The IES eccentricity factor wants the day of the year of --time:
         * the whole days since 1 January 00:00 on the same clock, plus 1. */
        sunlit_datetime january = o->time;
        january.month = january.day = 1;
        january.hour = january.minute = 0;
        january.second = 0.0;
        double jd_time = 0.0, jd_january = 0.0;
        if (sunlit_datetime_to_julian_day(&o->time, &jd_time) == SUNLIT_OK &&
            sunlit_datetime_to_julian_day(&january, &jd_january) == SUNLIT_OK)
            o->day = (int)floor(jd_time - jd_january) + 1;
    }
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

cJSON *correct_run_compensation(correct_options *o, const char *command, const char *input,
                                const sunlit_image *map, const sunlit_extraction *ex,
                                double *scale)
{
    if (o->day)
        o->comp.day_of_year = o->day;
    sunlit_compensation c;
    sunlit_compensation_init(&c);
    sunlit_status status = sunlit_correct_compensate(map, ex, &o->comp, &c);
    if (status != SUNLIT_OK) {
        fprintf(stderr, "sunlit %s: %s: %s\n", command, input, cli_error_message(status));
        return NULL;
    }
    cJSON *j = result_json(input, "compensation", c.sun_flux_measured_lx,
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

cJSON *correct_run_reconstruction(correct_options *o, const char *command,
                                  const char *input, const sunlit_image *map,
                                  const sunlit_extraction *ex, double *scale, double *nits)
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
        fprintf(stderr, "sunlit %s: %s: %s\n", command, input, cli_error_message(status));
        return NULL;
    }
    cJSON *j = result_json(input, "reconstruction", r.sun_flux_measured_lx,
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

