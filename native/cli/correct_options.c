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
    "  --ratio fitted|ies|4|R  compensation's sun:sky target. fitted (default): the\n"
    "                      CIE sky fitted to the map, its own ratio at the sun's\n"
    "                      elevation (IES clear for types 11-15, partly cloudy for\n"
    "                      6-10; an overcast type 1-5 leaves the sun as measured:\n"
    "                      no_sun_target); ies: the IES clear-sky ratio; 4: the\n"
    "                      paper's fixed ratio; or any number R > 0\n"
    "  --force             correct a panorama that is not daylight with a sun (studio,\n"
    "                      interior, night, overcast, twilight without a disc), which\n"
    "                      is otherwise left as measured (warning not_daylight)\n"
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
    /* The library's default is the paper's fixed 4, which holds for a clear
     * sky with the sun near 35-40 deg only; the fitted sky's own ratio
     * follows the sky the map shows (docs/correction.md, "Compensation"). */
    o->comp.ratio_mode = SUNLIT_RATIO_FITTED_SKY;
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
    if (!strcmp(a, "--force")) {
        o->comp.force = o->rec.force = 1;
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
        if (!strcmp(v, "ies")) {
            o->comp.ratio_mode = SUNLIT_RATIO_IES;
        } else if (!strcmp(v, "fitted")) {
            o->comp.ratio_mode = SUNLIT_RATIO_FITTED_SKY;
        } else {
            /* One message for every wrong value, naming the words too
             * (cli_parse_double's would ask for a number only). */
            char *end = NULL;
            double ratio = strtod(v, &end);
            if (end == v || *end != '\0' || !isfinite(ratio) || !(ratio > 0.0)) {
                fprintf(stderr, "sunlit %s: --ratio expects fitted, ies or a number > 0, got "
                                "'%s'\n",
                        command, v);
                bad = 1;
            } else {
                o->comp.ratio_mode = SUNLIT_RATIO_FIXED;
                o->comp.fixed_ratio = ratio;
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

/* What a warning says of this map in particular (its figures), beside the
 * library's general sentence: indexed by the flag's bit, "" for none. */
enum { WARNING_BITS = 32, WARNING_DETAIL_MAX = 480 };

typedef struct warning_details {
    char text[WARNING_BITS][WARNING_DETAIL_MAX];
} warning_details;

static char *detail_of(warning_details *details, sunlit_correction_warning flag)
{
    int bit = 0;
    while (bit < WARNING_BITS - 1 && !((unsigned)flag & (1u << bit)))
        ++bit;
    return details->text[bit];
}

/* The correction's warnings as an array of {name, text} and, where the
 * figures say more, "detail"; always present (empty when all is well): a
 * warning is not a failure. */
static void add_warnings(cJSON *o, unsigned flags, const warning_details *details)
{
    cJSON *list = cJSON_AddArrayToObject(o, "warnings");
    for (int bit = 0; bit < WARNING_BITS; ++bit) {
        sunlit_correction_warning flag = (sunlit_correction_warning)(1u << bit);
        if (!(flags & (1u << bit)) || !sunlit_correction_warning_name(flag))
            continue;
        cJSON *w = cJSON_CreateObject();
        cJSON_AddStringToObject(w, "name", sunlit_correction_warning_name(flag));
        cJSON_AddStringToObject(w, "text", sunlit_correction_warning_text(flag));
        if (details->text[bit][0])
            cJSON_AddStringToObject(w, "detail", details->text[bit]);
        cJSON_AddItemToArray(list, w);
    }
}

int correct_scale_not_applied(const cJSON *report, double *asked)
{
    const char *correction = cJSON_GetStringValue(cJSON_GetObjectItem(report, "correction"));
    int compensation = correction && !strcmp(correction, "compensation");
    const cJSON *wanted = cJSON_GetObjectItem(report, compensation ? "scale_asked" : "scale_model");
    double scale = cJSON_GetNumberValue(cJSON_GetObjectItem(report, "scale"));
    if (!cJSON_IsNumber(wanted))
        return 0;
    *asked = cJSON_GetNumberValue(wanted);
    /* Equal within rounding: the same scale reached by another product. */
    return fabs(*asked - scale) > 1e-9 * fabs(*asked);
}

void correct_print_warnings(const cJSON *report, const char *indent)
{
    const cJSON *w;
    cJSON_ArrayForEach(w, cJSON_GetObjectItem(report, "warnings"))
    {
        const char *detail = cJSON_GetStringValue(cJSON_GetObjectItem(w, "detail"));
        printf("%swarning: %s: %s\n", indent,
               cJSON_GetStringValue(cJSON_GetObjectItem(w, "name")),
               detail ? detail : cJSON_GetStringValue(cJSON_GetObjectItem(w, "text")));
    }
}

/* The open-sky fraction (null when it could not be measured) and the
 * warnings, which both corrections report. */
static void add_open_sky_and_warnings(cJSON *o, double open_sky_fraction, unsigned flags,
                                      const warning_details *details)
{
    if (open_sky_fraction >= 0.0)
        cli_json_add_number(o, "open_sky_fraction", open_sky_fraction);
    else
        cJSON_AddNullToObject(o, "open_sky_fraction");
    add_warnings(o, flags, details);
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

/* The classification both corrections followed, and whether --force
 * overrode it. */
static void add_scene(cJSON *j, sunlit_scene_kind kind, double confidence, int force)
{
    const char *name = sunlit_scene_kind_name(kind);
    if (name)
        cJSON_AddStringToObject(j, "scene_kind", name);
    else
        cJSON_AddNullToObject(j, "scene_kind");
    cli_json_add_number(j, "scene_confidence", confidence);
    cJSON_AddBoolToObject(j, "force", force);
}

static void describe_not_daylight(warning_details *details, sunlit_scene_kind kind,
                                  double confidence, int force)
{
    const char *name = sunlit_scene_kind_name(kind);
    snprintf(detail_of(details, SUNLIT_CORRECT_WARN_NOT_DAYLIGHT), WARNING_DETAIL_MAX,
             "the panorama is %s (confidence %.2f): %s", name ? name : "not daylight",
             confidence,
             force ? "--force treats it as daylight with a sun"
                   : "the sources were left as measured; --force corrects them anyway");
}

static const char *ratio_mode_name(sunlit_ratio_mode mode)
{
    switch (mode) {
    case SUNLIT_RATIO_FIXED: return "fixed";
    case SUNLIT_RATIO_IES: return "ies";
    case SUNLIT_RATIO_FITTED_SKY: return "fitted";
    }
    return "fixed";
}

/* The IES condition whose ratio a CIE type stands for (the rule of
 * SUNLIT_RATIO_FITTED_SKY: types 11-15 clear, 6-10 partly cloudy, 1-5
 * overcast, after CIE S 011/E:2003's grouping); NULL without a type. */
static const char *cie_type_condition(int type)
{
    if (type >= 11)
        return sunlit_sky_condition_name(SUNLIT_SKY_CLEAR);
    if (type >= 6)
        return sunlit_sky_condition_name(SUNLIT_SKY_PARTLY_CLOUDY);
    if (type >= 1)
        return sunlit_sky_condition_name(SUNLIT_SKY_OVERCAST);
    return NULL;
}

static void describe_compensation(warning_details *details, const sunlit_compensation *c,
                                  const sunlit_compensation_params *params)
{
    if (c->warnings & SUNLIT_CORRECT_WARN_NOT_DAYLIGHT)
        describe_not_daylight(details, c->scene_kind, c->scene_confidence, params->force);
    if (c->warnings & SUNLIT_CORRECT_WARN_NO_SUN_TARGET)
        snprintf(detail_of(details, SUNLIT_CORRECT_WARN_NO_SUN_TARGET), WARNING_DETAIL_MAX,
                 "the fitted sky is CIE type %d, an overcast type, under which the sun is "
                 "legitimately weak: it has no direct-sun ratio, so the sources were left as "
                 "measured; --ratio ies or a number aims at a clear sky's anyway",
                 c->sky_cie_type);
    if ((c->warnings & SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY) && c->sky_ratio > 0.0 &&
        c->target_ratio > 0.0) {
        int larger = c->target_ratio > c->sky_ratio;
        double factor = larger ? c->target_ratio / c->sky_ratio : c->sky_ratio / c->target_ratio;
        char sky[96];
        if (c->sky_cie_type > 0)
            snprintf(sky, sizeof sky, "CIE type %d, IES %s", c->sky_cie_type,
                     cie_type_condition(c->sky_cie_type));
        else
            snprintf(sky, sizeof sky, "no CIE type fitted: IES clear");
        snprintf(detail_of(details, SUNLIT_CORRECT_WARN_RATIO_FAR_FROM_SKY), WARNING_DETAIL_MAX,
                 "the target ratio %.3g (%s) is %.2g times %s than the fitted sky's own %.3g "
                 "(%s, the sun at %.2f deg); --ratio fitted aims at the sky's own",
                 c->target_ratio, params->ratio_mode == SUNLIT_RATIO_IES ? "IES" : "fixed",
                 factor, larger ? "larger" : "smaller", c->sky_ratio, sky,
                 c->sun_elevation_deg);
    }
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
    cli_json_add_number(j, "scale_asked", c.scale_asked);
    cJSON_AddBoolToObject(j, "already_met", c.already_met);
    add_scene(j, c.scene_kind, c.scene_confidence, o->comp.force);
    cJSON_AddStringToObject(j, "ratio_mode", ratio_mode_name(o->comp.ratio_mode));
    cli_json_add_number(j, "target_ratio", c.target_ratio);
    cli_json_add_number(j, "fixed_ratio", c.fixed_ratio);
    cli_json_add_number(j, "ies_ratio", c.ies_ratio);
    if (c.sky_cie_type > 0) {
        cJSON_AddNumberToObject(j, "sky_cie_type", c.sky_cie_type);
        cJSON_AddStringToObject(j, "sky_cie_condition", cie_type_condition(c.sky_cie_type));
    } else {
        cJSON_AddNullToObject(j, "sky_cie_type");
        cJSON_AddNullToObject(j, "sky_cie_condition");
    }
    cli_json_add_number(j, "sky_ratio", c.sky_ratio);
    cli_json_add_number(j, "ratio_before", c.ratio_before);
    cli_json_add_number(j, "sun_elevation_deg", c.sun_elevation_deg);
    cli_json_add_number(j, "sky_illuminance_h_lx", c.sky_illuminance_h_lx);
    cli_json_add_number(j, "sources_illuminance_h_lx", c.sources_illuminance_h_lx);
    cli_json_add_number(j, "sources_illuminance_h_corrected_lx",
                        c.sources_illuminance_h_corrected_lx);
    cli_json_add_number(j, "nits_per_unit", sunlit_image_nits_per_unit(map, NULL));
    cJSON_AddBoolToObject(j, "sun_clipped", c.sun_clipped);
    cli_json_add_number(j, "extraterrestrial_lx", c.extraterrestrial_lx);
    warning_details details;
    memset(&details, 0, sizeof details);
    describe_compensation(&details, &c, &o->comp);
    add_open_sky_and_warnings(j, c.open_sky_fraction, c.warnings, &details);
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

/* An azimuth difference in (-180, 180], degrees. */
static double azimuth_difference(double to, double from)
{
    double d = fmod(to - from, 360.0);
    if (d > 180.0)
        d -= 360.0;
    else if (d <= -180.0)
        d += 360.0;
    return d;
}

/* "+1 h 23 min": a time shift to the nearest minute, as a clock is read. */
static void format_time_shift(double minutes, char *text, size_t size)
{
    long total = (long)floor(fabs(minutes) + 0.5);
    snprintf(text, size, "%c%ld h %02ld min", minutes < 0.0 && total > 0 ? '-' : '+',
             total / 60, total % 60);
}

/* The two suns before any fit: the model's at the given time (the same SPA
 * call on the same Julian day as sunlit_correct_fit_sun's) and the detected
 * one seen through the given rotation. What sun_position_mismatch compares;
 * shown even when the fit found no solution. */
typedef struct given_suns {
    int known;
    double model_elevation_deg, model_azimuth_deg;
    double detected_elevation_deg, detected_azimuth_world_deg;
} given_suns;

static given_suns suns_as_given(const correct_options *o, const sunlit_source *sun)
{
    given_suns g;
    memset(&g, 0, sizeof g);
    double jd = 0.0;
    sunlit_sun_position position;
    sunlit_sun_position_init(&position);
    if (sunlit_datetime_to_julian_day(&o->time, &jd) != SUNLIT_OK ||
        sunlit_sun_position_at_julian_day(&o->solar, jd, &position) != SUNLIT_OK)
        return g;
    g.known = 1;
    g.model_elevation_deg = position.elevation_deg;
    g.model_azimuth_deg = position.azimuth_deg;
    g.detected_elevation_deg = sun->elevation_deg;
    /* A source at image azimuth A appears at world azimuth A + rotation
     * (sunlit.h, "HDRI azimuth"). */
    g.detected_azimuth_world_deg =
        fmod(fmod(sun->azimuth_deg + o->fit_params.hdri_azimuth_deg, 360.0) + 360.0, 360.0);
    return g;
}

/* What the library could compute: a correction that does not apply (not
 * daylight, not forced) is no failure when the model has no answer (a sun
 * the model never raises that high, a model sun below the horizon), and
 * then comes back with the model's figures unset (scale_model 0), and the
 * fit's too when the fit itself found no solution (julian_day 0, never a
 * date of SPA's range). Those figures are reported as null, not zeros. */
typedef struct reconstruction_known {
    int fit, model;
} reconstruction_known;

static void add_sun_positions(cJSON *j, const correct_options *o, const sunlit_sun_fit *fit,
                              const sunlit_reconstruction *r, const given_suns *given,
                              reconstruction_known known)
{
    cli_json_add_number_if(j, "sun_position_mismatch_deg", r->sun_position_mismatch_deg,
                           known.fit);
    if (given->known) {
        cJSON *g = cJSON_AddObjectToObject(j, "sun_position_given");
        add_iso_time(g, "time", &o->time);
        cli_json_add_number(g, "hdri_azimuth_deg", o->fit_params.hdri_azimuth_deg);
        cli_json_add_number(g, "model_elevation_deg", given->model_elevation_deg);
        cli_json_add_number(g, "model_azimuth_deg", given->model_azimuth_deg);
        cli_json_add_number(g, "detected_elevation_deg", given->detected_elevation_deg);
        cli_json_add_number(g, "detected_azimuth_world_deg", given->detected_azimuth_world_deg);
        cli_json_add_number_if(g, "angle_deg", r->sun_position_mismatch_deg, known.fit);
    } else {
        cJSON_AddNullToObject(j, "sun_position_given");
    }
    if (!o->fit || !known.fit) {
        cJSON_AddNullToObject(j, "fit_change");
        return;
    }
    char shift[48];
    format_time_shift(fit->time_shift_minutes, shift, sizeof shift);
    cJSON *c = cJSON_AddObjectToObject(j, "fit_change");
    cli_json_add_number(c, "time_shift_minutes", fit->time_shift_minutes);
    cJSON_AddStringToObject(c, "time_shift", shift);
    cJSON_AddNumberToObject(c, "day_shift", fit->day_shift);
    cli_json_add_number(c, "hdri_azimuth_given_deg", o->fit_params.hdri_azimuth_deg);
    cli_json_add_number(c, "hdri_azimuth_fitted_deg", fit->hdri_azimuth_deg);
    cli_json_add_number(c, "azimuth_change_deg",
                        azimuth_difference(fit->hdri_azimuth_deg, o->fit_params.hdri_azimuth_deg));
    cli_json_add_number(c, "residual_deg", fit->residual_deg);
}

static void describe_reconstruction(warning_details *details, const correct_options *o,
                                    const sunlit_reconstruction *r, const sunlit_sun_fit *fit,
                                    const given_suns *given)
{
    if (r->warnings & SUNLIT_CORRECT_WARN_NOT_DAYLIGHT)
        describe_not_daylight(details, r->scene_kind, r->scene_confidence, o->rec.force);
    if (!(r->warnings & SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH) || !given->known)
        return;
    char *text = detail_of(details, SUNLIT_CORRECT_WARN_SUN_POSITION_MISMATCH);
    char when[48] = "";
    sunlit_datetime_format(&o->time, 0, when, sizeof when);
    int n = snprintf(text, WARNING_DETAIL_MAX,
                     "at the given time %s and azimuth %.2f deg the model sun is at elevation "
                     "%.2f deg, azimuth %.2f deg, the detected one at elevation %.2f deg, "
                     "azimuth %.2f deg: %.2f deg apart",
                     when, o->fit_params.hdri_azimuth_deg, given->model_elevation_deg,
                     given->model_azimuth_deg, given->detected_elevation_deg,
                     given->detected_azimuth_world_deg, r->sun_position_mismatch_deg);
    if (n < 0 || n >= WARNING_DETAIL_MAX)
        return;
    if (o->fit) {
        char shift[48];
        format_time_shift(fit->time_shift_minutes, shift, sizeof shift);
        snprintf(text + n, (size_t)(WARNING_DETAIL_MAX - n),
                 "; the fit moved the time by %s and the azimuth by %+.2f deg (to %.2f deg), "
                 "leaving %.2f deg",
                 shift, azimuth_difference(fit->hdri_azimuth_deg, o->fit_params.hdri_azimuth_deg),
                 fit->hdri_azimuth_deg, fit->residual_deg);
    } else {
        snprintf(text + n, (size_t)(WARNING_DETAIL_MAX - n),
                 "; the place, date, time or --azimuth is wrong (--fit solves the time and "
                 "azimuth)");
    }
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
    sunlit_source sun;
    sunlit_source_init(&sun);
    if (status == SUNLIT_OK)
        status = sunlit_extraction_source(ex, r.sun_index, &sun);
    if (status != SUNLIT_OK) {
        fprintf(stderr, "sunlit %s: %s: %s\n", command, input, cli_error_message(status));
        return NULL;
    }
    reconstruction_known known = {fit.julian_day != 0.0, r.scale_model > 0.0};
    /* Kept as measured without a model: the detected sun at the map's own
     * scale (nits_per_unit is then the map's). */
    double measured_n = known.model ? r.sun_flux_measured_lx : sun.illuminance_normal_lx;
    double measured_h = known.model ? r.sun_illuminance_h_measured_lx : sun.illuminance_h_lx;
    cJSON *j = result_json(input, "reconstruction", measured_n,
                           known.model ? r.sun_flux_corrected_lx : measured_n, measured_h,
                           known.model ? r.sun_illuminance_h_corrected_lx : measured_h, r.scale);
    cJSON_AddBoolToObject(j, "model_answered", known.model);
    add_scene(j, r.scene_kind, r.scene_confidence, o->rec.force);
    cJSON_AddBoolToObject(j, "fitted", o->fit);
    add_iso_time(j, "given_time", &o->time);
    cli_json_add_number(j, "utc_offset_hours", o->time.utc_offset_hours);
    cJSON_AddStringToObject(j, "utc_offset_source", o->where.offset_source);
    cJSON_AddStringToObject(j, "utc_offset_note", o->where.offset_note);
    sunlit_datetime fitted;
    sunlit_datetime_init(&fitted);
    if (known.fit && sunlit_datetime_from_julian_day(fit.julian_day, o->time.utc_offset_hours,
                                                     &fitted) == SUNLIT_OK)
        add_iso_time(j, "fitted_time", &fitted);
    else
        cJSON_AddNullToObject(j, "fitted_time");
    cli_json_add_number_if(j, "time_shift_minutes", fit.time_shift_minutes, known.fit);
    cli_json_add_number_if(j, "day_shift", fit.day_shift, known.fit);
    cli_json_add_number_if(j, "hdri_azimuth_deg", fit.hdri_azimuth_deg, known.fit);
    cJSON_AddBoolToObject(j, "azimuth_defined", fit.azimuth_defined);
    cli_json_add_number_if(j, "fit_residual_deg", fit.residual_deg, known.fit);
    cli_json_add_number_if(j, "residual_before_deg", fit.residual_before_deg, known.fit);
    cli_json_add_number_if(j, "model_sun_elevation_deg", fit.model_elevation_deg, known.fit);
    cli_json_add_number_if(j, "model_sun_azimuth_deg", fit.model_azimuth_deg, known.fit);
    cli_json_add_number_if(j, "detected_sun_elevation_deg", fit.detected_elevation_deg,
                           known.fit);
    cli_json_add_number_if(j, "detected_sun_azimuth_world_deg", fit.detected_azimuth_world_deg,
                           known.fit);
    given_suns given = suns_as_given(o, &sun);
    add_sun_positions(j, o, &fit, &r, &given, known);
    cli_json_add_number_if(j, "sky_type", r.cie_type, known.model);
    cli_json_add_number_if(j, "sky_type_rms_log_error_used", r.cie_rms_log_error, known.model);
    cli_json_add_number_if(j, "sky_u", r.sky_u, known.model);
    cli_json_add_number_if(j, "sky_v", r.sky_v, known.model);
    cli_json_add_number_if(j, "sky_pixel_elevation_deg", r.sky_elevation_deg, known.model);
    cli_json_add_number_if(j, "sky_pixel_sun_distance_deg", r.sky_sun_distance_deg,
                           known.model);
    cli_json_add_number_if(j, "sky_pixel_model_nits", r.sky_model_nits, known.model);
    cli_json_add_number_if(j, "sky_pixel_map_value", r.sky_map_value, known.model);
    cli_json_add_number_if(j, "zenith_luminance_nits", r.zenith_luminance_nits, known.model);
    cli_json_add_number(j, "nits_per_unit_before", r.nits_per_unit_before);
    cli_json_add_number(j, "nits_per_unit", r.nits_per_unit);
    cli_json_add_number_if(j, "sky_illuminance_h_measured_lx", r.sky_illuminance_h_measured_lx,
                           known.model);
    cli_json_add_number_if(j, "sky_illuminance_h_model_lx", r.sky_illuminance_h_model_lx,
                           known.model);
    cli_json_add_number_if(j, "day_of_year", r.day_of_year, known.model);
    cJSON_AddStringToObject(j, "condition", sunlit_sky_condition_name(o->rec.condition));
    cJSON_AddBoolToObject(j, "sun_clipped", r.sun_clipped);
    cli_json_add_number_if(j, "scale_model", r.scale_model, known.model);
    cli_json_add_number_if(j, "extraterrestrial_lx", daylight.e_extraterrestrial_lx,
                           known.model);
    cli_json_add_number_if(j, "sky_pixel_log_error", r.sky_pixel_log_error, known.model);
    cli_json_add_number_if(j, "sky_pixel_texture", r.sky_pixel_texture, known.model);
    warning_details details;
    memset(&details, 0, sizeof details);
    describe_reconstruction(&details, o, &r, &fit, &given);
    add_open_sky_and_warnings(j, known.model ? r.open_sky_fraction : -1.0, r.warnings, &details);
    /* The advice is for the model sun; without one, for the detected sun
     * (as compensation gives it). */
    if (known.model) {
        double image_azimuth = fmod(fit.model_azimuth_deg - fit.hdri_azimuth_deg + 720.0, 360.0);
        add_sky_advice(j, map, ex, fit.model_elevation_deg, image_azimuth, r.cie_type);
    } else {
        add_sky_advice(j, map, ex, sun.elevation_deg, sun.azimuth_deg, 0);
    }
    *scale = r.scale;
    *nits = r.nits_per_unit;
    return j;
}
