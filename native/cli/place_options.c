/*
 * place_options.c — see place_options.h.
 */
#include "place_options.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const char place_options_help[] =
    "  --lat DEG           latitude, north positive, -90..90\n"
    "  --lon DEG           longitude, east positive, -180..180\n"
    "  --location NAME     a built-in place (sunlit sunpos --list-locations): sets\n"
    "                      latitude, longitude, elevation (explicit --lat/--lon/\n"
    "                      --elevation win); with it --time may omit its offset\n"
    "                      (the place's standard time is used)\n"
    "  --time ISO8601      the instant with its UTC offset, e.g.\n"
    "                      2003-10-17T12:30:30-07:00, 2003-10-17T19:30:30Z\n"
    "  --elevation M       height above sea level, m (default 0)\n"
    "  --pressure MBAR     mean air pressure, for refraction (default 1013.25)\n"
    "  --temperature C     mean air temperature, for refraction (default 15)\n"
    "  --delta-t S         TT - UT, seconds (default 69, right for 2020-2026)\n"
    "  --refraction DEG    refraction at the horizon for rise/set (default 0.5667)\n";

void place_options_init(place_options *options)
{
    memset(options, 0, sizeof *options);
    sunlit_solar_params_init(&options->solar);
}

int place_options_parse(place_options *o, int argc, char **argv, int *i)
{
    static const char *const names[] = {"--lat",      "--lon",         "--elevation",
                                        "--location", "--time",        "--pressure",
                                        "--temperature", "--delta-t",  "--refraction"};
    const char *name = argv[*i];
    int known = 0;
    for (size_t k = 0; k < sizeof names / sizeof names[0] && !known; ++k)
        known = !strcmp(name, names[k]);
    if (!known)
        return 0;
    const char *value = cli_option_value(argc, argv, i);
    if (!value)
        return -1;
    if (!strcmp(name, "--lat"))
        return (o->have_latitude = 1, cli_parse_double(name, value, &o->latitude)) ? -1 : 1;
    if (!strcmp(name, "--lon"))
        return (o->have_longitude = 1, cli_parse_double(name, value, &o->longitude)) ? -1 : 1;
    if (!strcmp(name, "--elevation"))
        return (o->have_elevation = 1, cli_parse_double(name, value, &o->elevation)) ? -1 : 1;
    if (!strcmp(name, "--location"))
        return (o->location_name = value, 1);
    if (!strcmp(name, "--time"))
        return (o->time_text = value, 1);
    if (!strcmp(name, "--pressure"))
        return cli_parse_double(name, value, &o->solar.pressure_mbar) ? -1 : 1;
    if (!strcmp(name, "--temperature"))
        return cli_parse_double(name, value, &o->solar.temperature_c) ? -1 : 1;
    if (!strcmp(name, "--delta-t"))
        return cli_parse_double(name, value, &o->solar.delta_t_s) ? -1 : 1;
    return cli_parse_double(name, value, &o->solar.atmos_refraction_deg) ? -1 : 1;
}

int place_options_given(const place_options *o)
{
    return o->have_latitude || o->have_longitude || o->location_name || o->time_text;
}

/* Parse --time; with a place, a time without an offset takes the place's
 * standard offset. */
static sunlit_status parse_time(const char *text, const sunlit_location *place,
                                sunlit_datetime *out)
{
    sunlit_status status = sunlit_datetime_parse(text, out);
    if (status == SUNLIT_OK || !place || strlen(text) > 200)
        return status;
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

int place_options_resolve(const char *command, place_options *o)
{
    if (o->location_name) {
        sunlit_status status = sunlit_location_find(o->location_name, &o->place);
        if (status != SUNLIT_OK) {
            cli_report_failure(command, status);
            return -1;
        }
        o->have_place = 1;
        o->solar.latitude_deg = o->place.latitude_deg;
        o->solar.longitude_deg = o->place.longitude_deg;
        o->solar.elevation_m = o->place.elevation_m;
    }
    if (o->have_latitude)
        o->solar.latitude_deg = o->latitude;
    if (o->have_longitude)
        o->solar.longitude_deg = o->longitude;
    if (o->have_elevation)
        o->solar.elevation_m = o->elevation;
    if (!o->time_text || (!o->have_place && !(o->have_latitude && o->have_longitude))) {
        fprintf(stderr, "sunlit %s: give --time and either --lat and --lon or --location\n",
                command);
        return -1;
    }
    sunlit_status status = parse_time(o->time_text, o->have_place ? &o->place : NULL, &o->when);
    if (status != SUNLIT_OK) {
        cli_report_failure(command, status);
        return -1;
    }
    return 0;
}
