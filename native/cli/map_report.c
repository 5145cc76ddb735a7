/*
 * map_report.c — see map_report.h.
 */
#include "map_report.h"

#include <stdlib.h>
#include <string.h>

const char map_options_help[] =
    "  --nits-per-unit K   cd/m^2 per unit of pixel luminance (default: an OpenEXR's\n"
    "                      whiteLuminance; for a Radiance .hdr 179 / EXPOSURE, and\n"
    "                      179 without an EXPOSURE line; else 1, marked assumed)\n"
    "  --t1-factor F       seed threshold T1 = F x segment mean (default 30)\n"
    "  --t3-factor F       region threshold T3 = F x segment mean (default 3)\n"
    "  --radius-deg R      largest angular radius of a source, degrees (default 6)\n"
    "  --max-sources N     at most N sources (default 16)\n"
    "  --fill MODE         surround (default) or zero (the paper's)\n"
    "  --calibrate-from-sun  set nits_per_unit to the scale the map implies (an\n"
    "                      unclipped sun taken at the IES clear-sky direct normal\n"
    "                      illuminance for its elevation), over any other scale\n";

void map_options_init(map_options *options)
{
    memset(options, 0, sizeof *options);
    sunlit_detect_params_init(&options->detect);
}

int map_options_parse(map_options *options, int argc, char **argv, int *i)
{
    const char *name = argv[*i];
    if (!strcmp(name, "--calibrate-from-sun")) {
        options->calibrate_from_sun = 1;
        return 1;
    }
    int takes_value = !strcmp(name, "--t1-factor") || !strcmp(name, "--t3-factor") ||
                      !strcmp(name, "--radius-deg") || !strcmp(name, "--max-sources") ||
                      !strcmp(name, "--fill") || !strcmp(name, "--nits-per-unit");
    if (!takes_value)
        return 0;
    const char *value = cli_option_value(argc, argv, i);
    if (!value)
        return -1;
    sunlit_detect_params *d = &options->detect;
    if (!strcmp(name, "--t1-factor"))
        return cli_parse_double(name, value, &d->t1_factor) ? -1 : 1;
    if (!strcmp(name, "--t3-factor"))
        return cli_parse_double(name, value, &d->t3_factor) ? -1 : 1;
    if (!strcmp(name, "--radius-deg"))
        return cli_parse_double(name, value, &d->radius_deg) ? -1 : 1;
    if (!strcmp(name, "--max-sources"))
        return cli_parse_int(name, value, &d->max_sources) ? -1 : 1;
    if (!strcmp(name, "--nits-per-unit")) {
        if (cli_parse_double(name, value, &options->nits_per_unit))
            return -1;
        if (options->nits_per_unit <= 0.0) {
            fprintf(stderr, "sunlit: --nits-per-unit must be greater than 0\n");
            return -1;
        }
        return 1;
    }
    if (!strcmp(value, "zero"))
        d->fill = SUNLIT_FILL_ZERO;
    else if (!strcmp(value, "surround"))
        d->fill = SUNLIT_FILL_SURROUND;
    else {
        fprintf(stderr, "sunlit: --fill expects zero or surround, got '%s'\n", value);
        return -1;
    }
    return 1;
}

/* The library names a detection parameter by its field; the user gave it
 * as an option. */
static const struct {
    const char *field, *option;
} option_of_field[] = {
    {"t1_factor", "--t1-factor"},
    {"t3_factor", "--t3-factor"},
    {"radius_deg", "--radius-deg"},
    {"max_sources", "--max-sources"},
};

int map_options_check(const map_options *options, const char *command)
{
    if (sunlit_detect_params_validate(&options->detect) == SUNLIT_OK)
        return 0;
    /* Each field name of the message becomes the option that set it. */
    const char *message = sunlit_last_error();
    char said[1024];
    size_t n = 0;
    while (*message && n + 1 < sizeof said) {
        int replaced = 0;
        for (size_t k = 0; k < sizeof option_of_field / sizeof option_of_field[0]; ++k) {
            size_t length = strlen(option_of_field[k].field);
            if (!strncmp(message, option_of_field[k].field, length)) {
                int written = snprintf(said + n, sizeof said - n, "%s",
                                       option_of_field[k].option);
                n = written < 0 ? n : n + (size_t)written;
                if (n >= sizeof said)
                    n = sizeof said - 1;
                message += length;
                replaced = 1;
                break;
            }
        }
        if (!replaced)
            said[n++] = *message++;
    }
    said[n] = '\0';
    fprintf(stderr, "sunlit %s: %s\n", command, said);
    return 2;
}

int map_load_and_detect(const char *command, const char *path, const map_options *options,
                        sunlit_image **map, sunlit_extraction **extraction,
                        sunlit_analysis *analysis)
{
    sunlit_image *image = NULL;
    sunlit_extraction *ex = NULL;
    sunlit_status status = sunlit_image_load(path, &image);
    if (status == SUNLIT_OK && options->nits_per_unit > 0.0)
        status = sunlit_image_set_nits_per_unit(image, options->nits_per_unit);
    if (status == SUNLIT_OK)
        status = sunlit_detect(image, &options->detect, &ex);
    sunlit_analysis local;
    sunlit_analysis_init(&local);
    if (!analysis && options->calibrate_from_sun)
        analysis = &local;
    if (status == SUNLIT_OK && analysis)
        status = sunlit_analyze(image, ex, analysis);
    if (status == SUNLIT_OK && options->calibrate_from_sun) {
        if (analysis->implied_nits_per_unit > 0.0) {
            /* Detection is relative to the map's own levels, so only the
             * absolute figures change: detect again at the implied scale. */
            sunlit_extraction_destroy(ex);
            ex = NULL;
            status = sunlit_image_set_nits_per_unit(image, analysis->implied_nits_per_unit);
            if (status == SUNLIT_OK)
                status = sunlit_detect(image, &options->detect, &ex);
            if (status == SUNLIT_OK)
                status = sunlit_analyze(image, ex, analysis);
        } else {
            fprintf(stderr,
                    "sunlit %s: %s: no unclipped sun above the horizon, so "
                    "--calibrate-from-sun is not applied (scale: %s)\n",
                    command, path, map_calibration_name(analysis));
        }
    }
    if (status != SUNLIT_OK) {
        const char *message = sunlit_last_error();
        /* Library messages about files start with the path already. */
        if (strncmp(message, path, strlen(path)) == 0)
            fprintf(stderr, "sunlit %s: %s\n", command, message);
        else
            fprintf(stderr, "sunlit %s: %s: %s\n", command, path, message);
        sunlit_extraction_destroy(ex);
        sunlit_image_destroy(image);
        return 1;
    }
    *map = image;
    *extraction = ex;
    return 0;
}

cJSON *map_source_json(const sunlit_source *s)
{
    cJSON *o = cJSON_CreateObject();
    cli_json_add_doubles(o, "direction", s->direction, 3);
    cli_json_add_number(o, "elevation_deg", s->elevation_deg);
    cli_json_add_number(o, "azimuth_deg", s->azimuth_deg);
    cli_json_add_number(o, "disc_radius_deg", s->disc_radius_deg);
    cli_json_add_number(o, "region_radius_deg", s->region_radius_deg);
    /* Deprecated alias of region_radius_deg, kept for one release. */
    cli_json_add_number(o, "angular_radius_deg", s->angular_radius_deg);
    cJSON_AddBoolToObject(o, "is_sun", s->is_sun);
    cli_json_add_number(o, "solid_angle_sr", s->solid_angle_sr);
    cli_json_add_number(o, "pixels", (double)s->pixels);
    cli_json_add_doubles(o, "irradiance_rgb", s->irradiance_rgb, 3);
    cli_json_add_number(o, "illuminance_normal", s->illuminance_normal_lx);
    cli_json_add_number(o, "illuminance_h", s->illuminance_h_lx);
    cli_json_add_number(o, "peak_luminance", s->peak_luminance);
    cJSON_AddBoolToObject(o, "clipped", s->clipped);
    cJSON_AddBoolToObject(o, "colour_plausible", s->colour_plausible);
    cli_json_add_number(o, "colour_duv", s->colour_duv);
    cli_json_add_doubles(o, "daylight_rgb", s->daylight_rgb, 3);
    /* What a lamp standing in for the source carries: the source's energy
     * (luminance of irradiance_rgb) in the daylight_rgb colour. */
    /* Rec.709 luminance (ITU-R BT.709-6), as everywhere in Sunlit. */
    double y = 0.2126 * s->irradiance_rgb[0] + 0.7152 * s->irradiance_rgb[1] +
               0.0722 * s->irradiance_rgb[2];
    double lamp[3];
    for (int k = 0; k < 3; ++k)
        lamp[k] = y * s->daylight_rgb[k];
    cli_json_add_doubles(o, "lamp_rgb", lamp, 3);
    if (!s->colour_plausible)
        cJSON_AddStringToObject(o, "note",
                                "colour implausible for daylight or a lamp (a corrupted "
                                "file?): lamp_rgb is the source's luminance in a D65 white, "
                                "not irradiance_rgb's colour");
    return o;
}

static const char *nits_source_name(sunlit_nits_source source)
{
    switch (source) {
    case SUNLIT_NITS_FILE: return "file";
    case SUNLIT_NITS_CALLER: return "caller";
    case SUNLIT_NITS_DEFAULT: break;
    }
    return "default";
}

const char *map_calibration_name(const sunlit_analysis *a)
{
    /* --calibrate-from-sun sets exactly the implied scale; a caller's own
     * scale equal to it is the same calibration. */
    if (a->nits_source == SUNLIT_NITS_CALLER && a->implied_nits_per_unit > 0.0 &&
        a->nits_per_unit == a->implied_nits_per_unit)
        return "sun";
    return nits_source_name(a->nits_source);
}

/* How the file became the image (sunlit_image_get_file_info): what the
 * partial_data_window and ldr_file warnings stand on. */
static cJSON *file_info_json(const sunlit_image *map)
{
    sunlit_image_file_info info;
    sunlit_image_file_info_init(&info);
    if (sunlit_image_get_file_info(map, &info) != SUNLIT_OK)
        return cJSON_CreateNull();
    cJSON *o = cJSON_CreateObject();
    int display[4] = {info.display_x, info.display_y, info.display_width, info.display_height};
    int data[4] = {info.data_x, info.data_y, info.data_width, info.data_height};
    cJSON_AddItemToObject(o, "display_window", cJSON_CreateIntArray(display, 4));
    cJSON_AddItemToObject(o, "data_window", cJSON_CreateIntArray(data, 4));
    cJSON_AddBoolToObject(o, "partial_data_window", info.partial_data_window);
    cJSON_AddNumberToObject(o, "uncovered_pixels", (double)info.uncovered_pixels);
    cJSON_AddNumberToObject(o, "dropped_pixels", (double)info.dropped_pixels);
    cJSON_AddBoolToObject(o, "low_dynamic_range", info.low_dynamic_range);
    cJSON_AddBoolToObject(o, "decoded_to_linear", info.decoded_to_linear);
    cJSON_AddNumberToObject(o, "bits_per_channel", info.bits_per_channel);
    return o;
}

cJSON *map_analysis_json(const char *path, const sunlit_image *map, const sunlit_analysis *a,
                         const sunlit_extraction *extraction)
{
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "file", path);
    cJSON_AddNumberToObject(o, "width", a->width);
    cJSON_AddNumberToObject(o, "height", a->height);
    cli_json_add_number(o, "nits_per_unit", a->nits_per_unit);
    cJSON_AddStringToObject(o, "nits_per_unit_source", map_calibration_name(a));
    /* Offered always; applied only with --calibrate-from-sun. */
    cli_json_add_number(o, "implied_nits_per_unit", a->implied_nits_per_unit);
    cli_json_add_number(o, "max_luminance", a->max_luminance);
    cli_json_add_number(o, "min_positive_luminance", a->min_positive_luminance);
    cli_json_add_number(o, "dynamic_range", a->dynamic_range);
    cli_json_add_number(o, "dynamic_range_floored", a->dynamic_range_floored);
    cli_json_add_number(o, "sources_illuminance_h", a->sources_illuminance_h);
    cli_json_add_number(o, "sky_illuminance_h", a->sky_illuminance_h);
    cli_json_add_number(o, "sun_sky_ratio", a->sun_sky_ratio);
    cJSON_AddStringToObject(o, "verdict", sunlit_verdict_name(a->verdict));
    cJSON_AddNumberToObject(o, "negative_pixels", (double)a->negative_pixels);
    cJSON_AddNumberToObject(o, "nan_pixels", (double)a->nan_pixels);
    cJSON_AddNumberToObject(o, "inf_pixels", (double)a->inf_pixels);
    cJSON_AddNumberToObject(o, "clamped_pixels", (double)a->clamped_pixels);
    cJSON_AddItemToObject(o, "file_info", file_info_json(map));
    cJSON *warnings = cJSON_AddArrayToObject(o, "warnings");
    for (unsigned bit = 1; bit && bit <= a->warnings; bit <<= 1)
        if (a->warnings & bit)
            cJSON_AddItemToArray(warnings,
                                 cJSON_CreateString(sunlit_warning_name((sunlit_warning)bit)));
    cJSON *sources = cJSON_AddArrayToObject(o, "sources");
    for (int i = 0; i < sunlit_extraction_source_count(extraction); ++i) {
        sunlit_source s;
        sunlit_source_init(&s);
        if (sunlit_extraction_source(extraction, i, &s) == SUNLIT_OK)
            cJSON_AddItemToArray(sources, map_source_json(&s));
    }
    return o;
}

cJSON *map_scene_evidence_json(unsigned evidence)
{
    cJSON *names = cJSON_CreateArray();
    for (unsigned bit = 1; bit && bit <= evidence; bit <<= 1) {
        const char *name = (evidence & bit)
                               ? sunlit_scene_evidence_name((sunlit_scene_evidence)bit)
                               : NULL;
        if (name)
            cJSON_AddItemToArray(names, cJSON_CreateString(name));
    }
    return names;
}

void map_scene_label(sunlit_scene_kind kind, double confidence, char *text, size_t size)
{
    const char *name = sunlit_scene_kind_name(kind);
    if (name)
        snprintf(text, size, "%s %.2f", name, confidence);
    else
        snprintf(text, size, "-");
}

static void add_kind_name(cJSON *object, const char *name, sunlit_scene_kind kind)
{
    const char *text = sunlit_scene_kind_name(kind);
    if (text)
        cJSON_AddStringToObject(object, name, text);
    else
        cJSON_AddNullToObject(object, name);
}

/* Every field of sunlit_scene_class under its own name; sunlit.h says what
 * each measures and in which unit. */
static cJSON *scene_json(const sunlit_scene_class *c)
{
    cJSON *o = cJSON_CreateObject();
    add_kind_name(o, "kind", c->kind);
    cli_json_add_number(o, "confidence", c->confidence);
    cJSON_AddItemToObject(o, "evidence", map_scene_evidence_json(c->evidence));
    /* Without a sun candidate (sun_index -1) its figures are 0 by the
     * library's convention, which would read as a measured 0 K or 0 deg. */
    int sun = c->sun_index >= 0;
    cli_json_add_number_if(o, "sun_index", c->sun_index, sun);
    cli_json_add_number_if(o, "sun_elevation_deg", c->sun_elevation_deg, sun);
    cli_json_add_number_if(o, "sun_core_radius_deg", c->sun_core_radius_deg, sun);
    cli_json_add_number_if(o, "sun_contrast", c->sun_contrast, sun);
    if (sun)
        cJSON_AddBoolToObject(o, "sun_clipped", c->sun_clipped);
    else
        cJSON_AddNullToObject(o, "sun_clipped");
    cli_json_add_number_if(o, "sun_cct_k", c->sun_cct_k, sun);
    cli_json_add_number_if(o, "sun_duv", c->sun_duv, sun);
    cli_json_add_number_if(o, "sun_expected_cct_k", c->sun_expected_cct_k, sun);
    cli_json_add_number(o, "second_source_share", c->second_source_share);
    cJSON_AddBoolToObject(o, "sources_near_horizon", c->sources_near_horizon);
    /* -1 and type 0: no CIE sky could be fitted (too few open pixels). */
    cli_json_add_number_if(o, "open_sky_fraction", c->open_sky_fraction, c->open_sky_fraction >= 0.0);
    cli_json_add_number_if(o, "sky_cie_type", c->sky_cie_type, c->sky_cie_type > 0);
    cli_json_add_number_if(o, "sky_cie_rms_log_error", c->sky_cie_rms_log_error,
                       c->sky_cie_type > 0);
    cli_json_add_number(o, "sky_cct_k", c->sky_cct_k);
    cli_json_add_number(o, "sky_daylight_distance", c->sky_daylight_distance);
    cli_json_add_number(o, "upper_lower_ratio", c->upper_lower_ratio);
    cli_json_add_number(o, "sky_luminance_nits", c->sky_luminance_nits);
    cJSON_AddBoolToObject(o, "calibrated", c->calibrated);
    cli_json_add_number(o, "sources_share", c->sources_share);
    cli_json_add_number(o, "light_concentration", c->light_concentration);
    cli_json_add_number(o, "median_over_mean", c->median_over_mean);
    return o;
}

sunlit_status map_add_scene_json(cJSON *report, const sunlit_image *map,
                                 const sunlit_extraction *extraction, sunlit_scene_class *scene)
{
    sunlit_scene_class_init(scene);
    sunlit_status status = sunlit_classify_scene(map, extraction, scene);
    if (status != SUNLIT_OK) {
        cJSON_AddNullToObject(report, "scene_kind");
        cJSON_AddNullToObject(report, "scene_confidence");
        cJSON_AddNullToObject(report, "scene_evidence");
        cJSON_AddNullToObject(report, "scene");
        cJSON_AddStringToObject(report, "scene_error", cli_error_message(status));
        return status;
    }
    add_kind_name(report, "scene_kind", scene->kind);
    cli_json_add_number(report, "scene_confidence", scene->confidence);
    cJSON_AddItemToObject(report, "scene_evidence", map_scene_evidence_json(scene->evidence));
    cJSON_AddItemToObject(report, "scene", scene_json(scene));
    return SUNLIT_OK;
}

void map_drop_daylight_warnings(cJSON *report, sunlit_analysis *analysis,
                                const sunlit_scene_class *scene)
{
    /* sun_underestimated compares the sources with a daylight sky's sun
     * (the IES clear sky at the sun's elevation): said of a lamp, it is
     * wrong, and the corrections leave a lamp alone anyway. */
    if (scene->kind == SUNLIT_SCENE_DAYLIGHT_SUN || scene->kind == SUNLIT_SCENE_TWILIGHT)
        return;
    analysis->warnings &= ~(unsigned)SUNLIT_WARN_SUN_UNDERESTIMATED;
    cJSON *warnings = cJSON_GetObjectItem(report, "warnings");
    const char *name = sunlit_warning_name(SUNLIT_WARN_SUN_UNDERESTIMATED);
    for (int i = cJSON_GetArraySize(warnings) - 1; i >= 0; --i) {
        const char *item = cJSON_GetStringValue(cJSON_GetArrayItem(warnings, i));
        if (item && !strcmp(item, name))
            cJSON_DeleteItemFromArray(warnings, i);
    }
}
