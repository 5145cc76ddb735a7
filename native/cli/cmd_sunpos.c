/*
 * cmd_sunpos.c — `sunlit sunpos`: the sun's topocentric position (NREL SPA)
 * and the day's sunrise, transit and sunset for a place and an instant, and
 * the list of built-in places.
 */
#include "commands.h"
#include "place_options.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit sunpos (--lat DEG --lon DEG | --location NAME) --time ISO8601\n"
            "                     [options]\n"
            "       sunlit sunpos --list-locations [--json]\n\n"
            "The sun's topocentric zenith and azimuth by NREL's Solar Position Algorithm\n"
            "(Reda & Andreas 2004), with refraction, and the local date's sunrise,\n"
            "transit and sunset. Azimuth is from north towards east, as for an unrotated\n"
            "panorama (+Y north, +X east).\n\n"
            "%s"
            "  --list-locations    print the built-in places and exit\n"
            "  --json              one JSON object per line\n"
            "  -h, --help          this text\n",
            place_options_help);
}

static int list_locations(int json)
{
    int count = sunlit_location_count();
    if (!json)
        printf("%-34s %-22s %9s %10s %7s %6s  %s\n", "name", "country", "lat", "lon",
               "elev_m", "utc", "time_zone");
    for (int i = 0; i < count; ++i) {
        sunlit_location place;
        sunlit_location_init(&place);
        sunlit_status status = sunlit_location_get(i, &place);
        if (status != SUNLIT_OK) {
            cli_report_failure("sunpos", status);
            return 1;
        }
        if (json) {
            cJSON *object = cJSON_CreateObject();
            cJSON_AddStringToObject(object, "name", place.name);
            cJSON_AddStringToObject(object, "country", place.country);
            cli_json_add_number(object, "latitude_deg", place.latitude_deg);
            cli_json_add_number(object, "longitude_deg", place.longitude_deg);
            cli_json_add_number(object, "elevation_m", place.elevation_m);
            cli_json_add_number(object, "utc_offset_hours", place.utc_offset_hours);
            cJSON_AddStringToObject(object, "time_zone", place.time_zone);
            cli_print_json_line(object);
            cJSON_Delete(object);
        } else {
            printf("%-34s %-22s %9.2f %10.2f %7.0f %+6.2f  %s\n", place.name, place.country,
                   place.latitude_deg, place.longitude_deg, place.elevation_m,
                   place.utc_offset_hours, place.time_zone);
        }
    }
    return 0;
}

/* The local clock time `hours` after the local midnight of `date`, as ISO
 * 8601 text; 0 or -1 (with the library's message reported). */
static int local_event(const sunlit_datetime *date, double hours, char *text, size_t capacity)
{
    sunlit_datetime midnight = *date;
    midnight.hour = midnight.minute = 0;
    midnight.second = 0.0;
    double jd = 0.0;
    sunlit_datetime event;
    sunlit_datetime_init(&event);
    sunlit_status status = sunlit_datetime_to_julian_day(&midnight, &jd);
    if (status == SUNLIT_OK)
        status = sunlit_datetime_from_julian_day(jd + hours / 24.0, date->utc_offset_hours,
                                                 &event);
    if (status == SUNLIT_OK)
        status = sunlit_datetime_format(&event, 0, text, capacity);
    if (status != SUNLIT_OK) {
        cli_report_failure("sunpos", status);
        return -1;
    }
    return 0;
}

int sunlit_cmd_sunpos(int argc, char **argv)
{
    place_options where;
    place_options_init(&where);
    int json = 0, list = 0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        int used = place_options_parse(&where, argc, argv, &i);
        if (used < 0)
            return 2;
        if (used)
            continue;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--list-locations")) {
            list = 1;
        } else {
            fprintf(stderr, "sunlit sunpos: unknown option or argument '%s'\n", a);
            return 2;
        }
    }
    if (list)
        return list_locations(json);
    if (place_options_resolve("sunpos", &where)) {
        help(stderr);
        return 2;
    }
    const sunlit_solar_params params = where.solar;
    const sunlit_datetime when = where.when;
    const int have_place = where.have_place;
    const sunlit_location place = where.place;

    sunlit_sun_position sun;
    sunlit_sun_day day;
    sunlit_sun_position_init(&sun);
    sunlit_sun_day_init(&day);
    sunlit_status status = sunlit_sun_position_compute(&params, &when, &sun);
    if (status == SUNLIT_OK)
        status = sunlit_sun_day_compute(&params, &when, &day);
    if (status != SUNLIT_OK) {
        cli_report_failure("sunpos", status);
        /* Every input came from the command line. */
        return status == SUNLIT_ERROR_INVALID_ARGUMENT ? 2 : 1;
    }

    char time_iso[48], rise[48] = "", transit[48] = "", set[48] = "";
    int normal = day.kind == SUNLIT_SUN_DAY_NORMAL;
    int decimals = when.second == floor(when.second) ? 0 : 3;
    if (sunlit_datetime_format(&when, decimals, time_iso, sizeof time_iso) != SUNLIT_OK ||
        local_event(&when, day.transit_hours, transit, sizeof transit) ||
        (normal && (local_event(&when, day.sunrise_hours, rise, sizeof rise) ||
                    local_event(&when, day.sunset_hours, set, sizeof set)))) {
        cli_report_failure("sunpos", SUNLIT_ERROR_INTERNAL);
        return 1;
    }

    if (json) {
        cJSON *o = cJSON_CreateObject();
        if (have_place)
            cJSON_AddStringToObject(o, "location", place.name);
        else
            cJSON_AddNullToObject(o, "location");
        cli_json_add_number(o, "latitude_deg", params.latitude_deg);
        cli_json_add_number(o, "longitude_deg", params.longitude_deg);
        cli_json_add_number(o, "elevation_m", params.elevation_m);
        cJSON_AddStringToObject(o, "time", time_iso);
        cli_json_add_number(o, "utc_offset_hours", when.utc_offset_hours);
        cJSON_AddStringToObject(o, "utc_offset_source", where.offset_source);
        cJSON_AddStringToObject(o, "utc_offset_note", where.offset_note);
        cli_json_add_number(o, "julian_day", sun.julian_day);
        cli_json_add_number(o, "zenith_deg", sun.zenith_deg);
        cli_json_add_number(o, "azimuth_deg", sun.azimuth_deg);
        cli_json_add_number(o, "elevation_deg", sun.elevation_deg);
        cli_json_add_number(o, "refraction_deg", sun.refraction_deg);
        cli_json_add_number(o, "declination_deg", sun.declination_deg);
        cli_json_add_number(o, "right_ascension_deg", sun.right_ascension_deg);
        cli_json_add_number(o, "hour_angle_deg", sun.hour_angle_deg);
        cli_json_add_number(o, "equation_of_time_min", sun.equation_of_time_min);
        cli_json_add_number(o, "earth_sun_distance_au", sun.earth_sun_distance_au);
        cJSON_AddStringToObject(o, "day_kind", sunlit_sun_day_kind_name(day.kind));
        if (normal) {
            cJSON_AddStringToObject(o, "sunrise", rise);
            cJSON_AddStringToObject(o, "sunset", set);
        } else {
            cJSON_AddNullToObject(o, "sunrise");
            cJSON_AddNullToObject(o, "sunset");
        }
        cJSON_AddStringToObject(o, "transit", transit);
        cli_json_add_number(o, "transit_elevation_deg", day.transit_elevation_deg);
        cli_json_add_number(o, "delta_t_s", params.delta_t_s);
        cli_print_json_line(o);
        cJSON_Delete(o);
        return 0;
    }

    printf("place        %.6f %c, %.6f %c, %.0f m%s%s%s\n", fabs(params.latitude_deg),
           params.latitude_deg < 0 ? 'S' : 'N', fabs(params.longitude_deg),
           params.longitude_deg < 0 ? 'W' : 'E', params.elevation_m, have_place ? "  (" : "",
           have_place ? place.name : "", have_place ? ")" : "");
    printf("time         %s  (JD %.6f UT, delta T %.1f s)\n", time_iso, sun.julian_day,
           params.delta_t_s);
    printf("utc offset   %s\n", where.offset_note);
    printf("zenith       %10.5f deg  (refraction %.5f deg included)\n", sun.zenith_deg,
           sun.refraction_deg);
    printf("elevation    %10.5f deg\n", sun.elevation_deg);
    printf("azimuth      %10.5f deg  (from north towards east)\n", sun.azimuth_deg);
    printf("declination  %10.5f deg  (topocentric; hour angle %.5f deg)\n",
           sun.declination_deg, sun.hour_angle_deg);
    printf("eq. of time  %10.4f min\n", sun.equation_of_time_min);
    if (normal)
        printf("sunrise      %s\n", rise);
    else
        printf("sunrise      none (%s)\n", sunlit_sun_day_kind_name(day.kind));
    printf("transit      %s  (elevation %.3f deg)\n", transit, day.transit_elevation_deg);
    if (normal)
        printf("sunset       %s\n", set);
    else
        printf("sunset       none (%s)\n", sunlit_sun_day_kind_name(day.kind));
    return 0;
}
