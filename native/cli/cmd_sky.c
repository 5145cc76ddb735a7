/*
 * cmd_sky.c — `sunlit sky`: write a physically scaled CIE sky panorama
 * (cd/m^2, OpenEXR with whiteLuminance) for a sun given by its elevation and
 * azimuth, or by a place and an instant (through the solar module).
 */
#include "commands.h"
#include "place_options.h"

#include <stdlib.h>
#include <string.h>

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit sky -o OUT.exr (--sun-elevation DEG --sun-azimuth DEG |\n"
            "                  (--lat DEG --lon DEG | --location NAME) --time ISO8601)\n"
            "                  [options]\n\n"
            "Renders the CIE standard general sky (CIE S 011/E:2003) as an equirectangular\n"
            "map in cd/m^2, scaled so its horizontal illuminance is the IES daylight\n"
            "model's, optionally with the sun disc carrying the IES direct normal\n"
            "illuminance, over a grey ground of luminance albedo * E_global / pi.\n\n"
            "  -o, --output FILE      the .exr to write (replaced atomically)\n"
            "  --sun-elevation DEG    sun elevation above the horizon, -90..90\n"
            "  --sun-azimuth DEG      sun azimuth from north towards east\n"

            "  --type N               CIE sky type 1..15 (default 12, the CIE clear sky)\n"
            "  --width W              map width, even, 8..65536 (default 1024); height W/2\n"
            "  --sun                  draw the sun disc (default: the sky alone)\n"
            "  --condition C          clear | partly | overcast: IES levels (default clear)\n"
            "  --day-of-year N        1..366 for the Earth-Sun distance; 0 = mean distance\n"
            "                         (default 0, or the date of --time)\n"
            "  --albedo A             ground albedo 0..1 (default 0.2)\n"
            "  --rotation DEG         HDRI azimuth rotation the map will be shown with\n"
            "                         (Blender Mapping node, Point, Z; default 0)\n"
            "  --sun-radius DEG       sun angular radius (default 0.2665)\n"
            "  --supersampling N      sky samples per pixel N x N, 1..16 (default 4)\n"
            "  --threads N            worker threads, 0 = all processors (default 0)\n"
            "  --json                 print one JSON object: levels, sun, measured map\n"
            "  -h, --help             this text\n\n"
            "The sun of a place and an instant (NREL SPA):\n%s",
            place_options_help);
}

/* Day of the year (1..366) of a civil date, from Julian days so that every
 * calendar rule of the solar module applies. */
static int day_of_year(const sunlit_datetime *t, int *out)
{
    sunlit_datetime day = *t, first = *t;
    day.hour = day.minute = 0;
    day.second = 0.0;
    first.month = first.day = 1;
    first.hour = first.minute = 0;
    first.second = 0.0;
    double jd_day = 0.0, jd_first = 0.0;
    if (sunlit_datetime_to_julian_day(&day, &jd_day) != SUNLIT_OK ||
        sunlit_datetime_to_julian_day(&first, &jd_first) != SUNLIT_OK)
        return -1;
    *out = (int)(jd_day - jd_first + 0.5) + 1;
    return 0;
}

int sunlit_cmd_sky(int argc, char **argv)
{
    sunlit_sky_render_params params;
    sunlit_sky_render_params_init(&params);
    params.include_sun = 0;
    const char *output = NULL, *condition_text = "clear";
    int have_elevation = 0, have_azimuth = 0, have_day = 0;
    int json = 0;
    place_options where;
    place_options_init(&where);
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        int used = place_options_parse(&where, argc, argv, &i);
        if (used < 0)
            return 2;
        if (used)
            continue;
        const char *value = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(a, "--sun")) {
            params.include_sun = 1;
            continue;
        } else if (!strcmp(a, "--json")) {
            json = 1;
            continue;
        }
        if (a[0] != '-' || a[1] == '\0') {
            fprintf(stderr, "sunlit sky: unexpected argument '%s'\n", a);
            return 2;
        }
        if (!value) {
            fprintf(stderr, "sunlit sky: %s needs a value\n", a);
            return 2;
        }
        ++i;
        if (!strcmp(a, "-o") || !strcmp(a, "--output"))
            output = value;
        else if (!strcmp(a, "--sun-elevation")) {
            have_elevation = 1;
            bad = cli_parse_double(a, value, &params.sun_elevation_deg);
        } else if (!strcmp(a, "--sun-azimuth")) {
            have_azimuth = 1;
            bad = cli_parse_double(a, value, &params.sun_azimuth_deg);
        } else if (!strcmp(a, "--type"))
            bad = cli_parse_int(a, value, &params.cie_type);
        else if (!strcmp(a, "--width"))
            bad = cli_parse_int(a, value, &params.width);
        else if (!strcmp(a, "--condition"))
            condition_text = value;
        else if (!strcmp(a, "--day-of-year")) {
            have_day = 1;
            bad = cli_parse_int(a, value, &params.day_of_year);
        } else if (!strcmp(a, "--albedo"))
            bad = cli_parse_double(a, value, &params.ground_albedo);
        else if (!strcmp(a, "--rotation"))
            bad = cli_parse_double(a, value, &params.hdri_rotation_deg);
        else if (!strcmp(a, "--sun-radius"))
            bad = cli_parse_double(a, value, &params.sun_angular_radius_deg);
        else if (!strcmp(a, "--supersampling"))
            bad = cli_parse_int(a, value, &params.supersampling);
        else if (!strcmp(a, "--threads"))
            bad = cli_parse_int(a, value, &params.threads);
        else {
            fprintf(stderr, "sunlit sky: unknown option '%s'\n", a);
            return 2;
        }
        if (bad)
            return 2;
    }
    /* Ranges (those of sunlit_sky_render_params), checked here so that the
     * message names the option rather than the library's function. */
    const char *c = "sky";
    if (place_check_int(c, "--type", params.cie_type, 1, SUNLIT_CIE_SKY_TYPE_COUNT,
                        "CIE standard general sky types") ||
        place_check_int(c, "--width", params.width, 8, 65536, "pixels, even") ||
        place_check_int(c, "--day-of-year", params.day_of_year, 0, 366,
                        "0 = mean Earth-Sun distance") ||
        place_check_double(c, "--albedo", params.ground_albedo, 0.0, 0, 1.0, 0, NULL) ||
        place_check_double(c, "--sun-elevation", params.sun_elevation_deg, -90.0, 0, 90.0, 0,
                           "degrees") ||
        place_check_double(c, "--sun-radius", params.sun_angular_radius_deg, 0.0, 1, 5.0, 0,
                           "degrees") ||
        place_check_int(c, "--supersampling", params.supersampling, 1, 16, "N x N samples") ||
        place_check_int(c, "--threads", params.threads, 0, 64, "0 = all processors"))
        return 2;
    if (params.width % 2) {
        fprintf(stderr, "sunlit sky: --width %d must be even (the height is width / 2)\n",
                params.width);
        return 2;
    }
    if (!output) {
        fprintf(stderr, "sunlit sky: -o OUT.exr is required\n");
        help(stderr);
        return 2;
    }
    if (!strcmp(condition_text, "clear"))
        params.condition = SUNLIT_SKY_CLEAR;
    else if (!strcmp(condition_text, "partly") || !strcmp(condition_text, "partly_cloudy"))
        params.condition = SUNLIT_SKY_PARTLY_CLOUDY;
    else if (!strcmp(condition_text, "overcast"))
        params.condition = SUNLIT_SKY_OVERCAST;
    else {
        fprintf(stderr, "sunlit sky: --condition expects clear, partly or overcast, got '%s'\n",
                condition_text);
        return 2;
    }
    int by_angles = have_elevation || have_azimuth;
    int by_place = place_options_given(&where);
    if (by_angles == by_place || (by_angles && !(have_elevation && have_azimuth))) {
        fprintf(stderr, "sunlit sky: give either --sun-elevation and --sun-azimuth, or a place "
                        "(--lat and --lon, or --location) and --time\n");
        return 2;
    }

    sunlit_status status;
    sunlit_datetime when;
    sunlit_sun_position position;
    sunlit_datetime_init(&when);
    sunlit_sun_position_init(&position);
    if (by_place) {
        if (place_options_resolve("sky", &where))
            return 2;
        when = where.when;
        status = sunlit_sun_position_compute(&where.solar, &when, &position);
        if (status != SUNLIT_OK) {
            cli_report_failure("sky", status);
            return 2;
        }
        params.sun_elevation_deg = position.elevation_deg;
        params.sun_azimuth_deg = position.azimuth_deg;
        if (!have_day && day_of_year(&when, &params.day_of_year)) {
            cli_report_failure("sky", SUNLIT_ERROR_INVALID_ARGUMENT);
            return 2;
        }
    }

    /* After the usage checks (a usage error is said first) and before the
     * render: an output that cannot be written is known now. */
    if (cli_require_exr("sky", "-o", output))
        return 2;
    int refused = cli_check_output("sky", NULL, NULL, "-o", output);
    if (refused)
        return refused;
    sunlit_image *map = NULL;
    sunlit_sky_render_info info;
    sunlit_daylight levels;
    sunlit_sky_render_info_init(&info);
    sunlit_daylight_init(&levels);
    status = sunlit_sky_render(&params, &map, &info, &levels);
    if (status != SUNLIT_OK) {
        cli_report_failure("sky", status);
        /* Every input of the render came from the command line. */
        return status == SUNLIT_ERROR_INVALID_ARGUMENT ? 2 : 1;
    }
    double map_horizontal = 0.0;
    status = sunlit_image_horizontal_illuminance(map, &map_horizontal);
    if (status == SUNLIT_OK)
        status = sunlit_image_write_exr(map, output);
    if (status != SUNLIT_OK) {
        cli_report_failure("sky", status);
        sunlit_image_destroy(map);
        return 1;
    }

    const sunlit_daylight *d = &levels;
    double world[3];
    sunlit_elevation_azimuth_to_direction(params.sun_elevation_deg, params.sun_azimuth_deg,
                                          world);
    if (json) {
        cJSON *root = cJSON_CreateObject();
        cJSON_AddStringToObject(root, "output", output);
        cJSON_AddNumberToObject(root, "width", sunlit_image_width(map));
        cJSON_AddNumberToObject(root, "height", sunlit_image_height(map));
        cJSON_AddNumberToObject(root, "cie_type", params.cie_type);
        cJSON_AddStringToObject(root, "condition", sunlit_sky_condition_name(params.condition));
        cJSON_AddNumberToObject(root, "day_of_year", params.day_of_year);
        cJSON_AddNumberToObject(root, "nits_per_unit", 1.0);
        cJSON *sun = cJSON_AddObjectToObject(root, "sun");
        cJSON_AddStringToObject(sun, "from", by_place ? "solar_position" : "given");
        if (by_place) {
            cJSON_AddStringToObject(sun, "time", where.time_text);
            cli_json_add_number(sun, "utc_offset_hours", when.utc_offset_hours);
            cJSON_AddStringToObject(sun, "utc_offset_note", where.offset_note);
            cli_json_add_number(sun, "latitude_deg", where.solar.latitude_deg);
            cli_json_add_number(sun, "longitude_deg", where.solar.longitude_deg);
            cli_json_add_number(sun, "zenith_deg", position.zenith_deg);
        }
        cli_json_add_number(sun, "elevation_deg", params.sun_elevation_deg);
        cli_json_add_number(sun, "azimuth_deg", params.sun_azimuth_deg);
        cli_json_add_number(sun, "hdri_rotation_deg", params.hdri_rotation_deg);
        cli_json_add_doubles(sun, "direction_world", world, 3);
        cli_json_add_doubles(sun, "direction_image", info.sun_direction_image, 3);
        cli_json_add_number(sun, "angular_radius_deg", params.sun_angular_radius_deg);
        cJSON_AddBoolToObject(sun, "drawn", params.include_sun && d->e_direct_normal_lx > 0.0);
        cJSON *levels = cJSON_AddObjectToObject(root, "daylight");
        cli_json_add_number(levels, "eccentricity_factor", d->eccentricity_factor);
        cli_json_add_number(levels, "e_extraterrestrial_lx", d->e_extraterrestrial_lx);
        cli_json_add_number(levels, "air_mass", d->air_mass);
        cli_json_add_number(levels, "e_direct_normal_lx", d->e_direct_normal_lx);
        cli_json_add_number(levels, "e_direct_horizontal_lx", d->e_direct_horizontal_lx);
        cli_json_add_number(levels, "e_sky_horizontal_lx", d->e_sky_horizontal_lx);
        cli_json_add_number(levels, "e_global_horizontal_lx", d->e_global_horizontal_lx);
        cli_json_add_number(levels, "ratio", d->ratio);
        cli_json_add_number(root, "zenith_luminance_nits", info.zenith_luminance_nits);
        cli_json_add_number(root, "ground_luminance_nits", info.ground_luminance_nits);
        cli_json_add_number(root, "sun_luminance_nits", info.sun_luminance_nits);
        cJSON *measured = cJSON_AddObjectToObject(root, "map");
        cli_json_add_number(measured, "horizontal_illuminance_lx", map_horizontal);
        cli_json_add_number(measured, "sun_irradiance_lx", info.map_sun_irradiance_lx);
        cJSON_AddNumberToObject(measured, "sun_pixels", (double)info.sun_pixels);
        cli_print_json_line(root);
        cJSON_Delete(root);
    } else {
        printf("%s: %dx%d CIE type %d, %s, sun at %.3f deg elevation, %.3f deg azimuth%s\n",
               output, sunlit_image_width(map), sunlit_image_height(map), params.cie_type,
               sunlit_sky_condition_name(params.condition), params.sun_elevation_deg,
               params.sun_azimuth_deg, params.include_sun ? " (drawn)" : "");
        if (by_place)
            printf("  time %s, UTC offset %s\n", where.time_text, where.offset_note);
        printf("  IES: sky %.1f lx, sun normal %.1f lx, sun horizontal %.1f lx, ratio %.3f\n",
               d->e_sky_horizontal_lx, d->e_direct_normal_lx, d->e_direct_horizontal_lx,
               d->ratio);
        printf("  map: horizontal %.1f lx, sun irradiance %.1f lx; zenith %.1f cd/m^2\n",
               map_horizontal, info.map_sun_irradiance_lx, info.zenith_luminance_nits);
    }
    sunlit_image_destroy(map);
    return 0;
}
