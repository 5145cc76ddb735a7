/*
 * cmd_sunpos.c — `sunlit sunpos`: the sun's topocentric position (NREL SPA)
 * and the day's sunrise, transit and sunset for a place and an instant, and
 * the list of built-in places.
 */
#include "commands.h"
#include "cli_util.h"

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
            "  --lat DEG           latitude, north positive, -90..90\n"
            "  --lon DEG           longitude, east positive, -180..180\n"
            "  --location NAME     a built-in place: sets latitude, longitude, elevation\n"
            "                      (explicit --lat/--lon/--elevation win); with it --time\n"
            "                      may omit its offset (the place's standard time is used)\n"
            "  --time ISO8601      the instant with its UTC offset, e.g.\n"
            "                      2003-10-17T12:30:30-07:00, 2003-10-17T19:30:30Z\n"
            "  --elevation M       height above sea level, m (default 0)\n"
            "  --pressure MBAR     mean air pressure, for refraction (default 1013.25)\n"
            "  --temperature C     mean air temperature, for refraction (default 15)\n"
            "  --delta-t S         TT - UT, seconds (default 69, right for 2020-2026)\n"
            "  --refraction DEG    refraction at the horizon for rise/set (default 0.5667)\n"
            "  --list-locations    print the built-in places and exit\n"
            "  --json              one JSON object per line\n"
            "  -h, --help          this text\n");
}

static int list_locations(int json)
{
    int count = sunlit_location_count();
    if (!json)
        printf("%-34s %-22s %9s %10s %7s %6s\n", "name", "country", "lat", "lon",
               "elev_m", "utc");
    for (int i = 0; i < count; ++i) {
        sunlit_location place;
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
            cli_print_json_line(object);
            cJSON_Delete(object);
        } else {
            printf("%-34s %-22s %9.2f %10.2f %7.0f %+6.2f\n", place.name, place.country,
                   place.latitude_deg, place.longitude_deg, place.elevation_m,
                   place.utc_offset_hours);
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

/* Parse --time; with a place, a time without an offset takes the place's
 * standard offset. */
static sunlit_status parse_time(const char *text, const sunlit_location *place,
                                sunlit_datetime *out)
{
    sunlit_status status = sunlit_datetime_parse(text, out);
    if (status == SUNLIT_OK || !place || strlen(text) > 200)
        return status;
    char first_error[1024];
    snprintf(first_error, sizeof first_error, "%s", sunlit_last_error());
    double offset = place->utc_offset_hours;
    int minutes = (int)floor(fabs(offset) * 60.0 + 0.5);
    char with_zone[256];
    snprintf(with_zone, sizeof with_zone, "%s%c%02d:%02d", text, offset < 0 ? '-' : '+',
             minutes / 60, minutes % 60);
    if (sunlit_datetime_parse(with_zone, out) == SUNLIT_OK)
        return SUNLIT_OK;
    /* Report the problem of the text as given. */
    sunlit_datetime ignored;
    return sunlit_datetime_parse(text, &ignored);
}

int sunlit_cmd_sunpos(int argc, char **argv)
{
    sunlit_solar_params params;
    sunlit_solar_params_init(&params);
    const char *time_text = NULL, *location_name = NULL;
    int have_lat = 0, have_lon = 0, have_elevation = 0, json = 0, list = 0;
    double latitude = 0.0, longitude = 0.0, elevation = 0.0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const char *value = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            help(stdout);
            return 0;
        } else if (!strcmp(a, "--json")) {
            json = 1;
            continue;
        } else if (!strcmp(a, "--list-locations")) {
            list = 1;
            continue;
        }
        if (a[0] != '-' || a[1] == '\0') {
            fprintf(stderr, "sunlit sunpos: unexpected argument '%s'\n", a);
            return 2;
        }
        if (!value) {
            fprintf(stderr, "sunlit sunpos: %s needs a value\n", a);
            return 2;
        }
        ++i;
        if (!strcmp(a, "--lat"))
            bad = cli_parse_double(a, value, &latitude), have_lat = 1;
        else if (!strcmp(a, "--lon"))
            bad = cli_parse_double(a, value, &longitude), have_lon = 1;
        else if (!strcmp(a, "--elevation"))
            bad = cli_parse_double(a, value, &elevation), have_elevation = 1;
        else if (!strcmp(a, "--time"))
            time_text = value;
        else if (!strcmp(a, "--location"))
            location_name = value;
        else if (!strcmp(a, "--pressure"))
            bad = cli_parse_double(a, value, &params.pressure_mbar);
        else if (!strcmp(a, "--temperature"))
            bad = cli_parse_double(a, value, &params.temperature_c);
        else if (!strcmp(a, "--delta-t"))
            bad = cli_parse_double(a, value, &params.delta_t_s);
        else if (!strcmp(a, "--refraction"))
            bad = cli_parse_double(a, value, &params.atmos_refraction_deg);
        else {
            fprintf(stderr, "sunlit sunpos: unknown option '%s'\n", a);
            return 2;
        }
        if (bad)
            return 2;
    }
    if (list)
        return list_locations(json);

    sunlit_location place;
    int have_place = 0;
    if (location_name) {
        sunlit_status status = sunlit_location_find(location_name, &place);
        if (status != SUNLIT_OK) {
            cli_report_failure("sunpos", status);
            return 2;
        }
        have_place = 1;
        params.latitude_deg = place.latitude_deg;
        params.longitude_deg = place.longitude_deg;
        params.elevation_m = place.elevation_m;
    }
    if (have_lat)
        params.latitude_deg = latitude;
    if (have_lon)
        params.longitude_deg = longitude;
    if (have_elevation)
        params.elevation_m = elevation;
    if (!time_text || (!have_place && !(have_lat && have_lon))) {
        fprintf(stderr, "sunlit sunpos: give --time and either --lat and --lon or --location\n");
        help(stderr);
        return 2;
    }

    sunlit_datetime when;
    sunlit_status status = parse_time(time_text, have_place ? &place : NULL, &when);
    sunlit_sun_position sun;
    sunlit_sun_day day;
    if (status == SUNLIT_OK)
        status = sunlit_sun_position_compute(&params, &when, &sun);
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
