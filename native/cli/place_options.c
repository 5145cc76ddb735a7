/*
 * place_options.c — see place_options.h.
 */
#include "place_options.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char place_options_help[] =
    "  --lat DEG           latitude, north positive, -90..90\n"
    "  --lon DEG           longitude, east positive, -180..180\n"
    "  --location NAME     a built-in place (sunlit sunpos --list-locations): sets\n"
    "                      latitude, longitude, elevation (explicit --lat/--lon/\n"
    "                      --elevation win) and its time zone\n"
    "  --time ISO8601      the instant, e.g. 2003-10-17T12:30:30-07:00 or\n"
    "                      2003-10-17T19:30:30Z; without an offset the local time\n"
    "                      of --time-zone or of the --location (daylight saving\n"
    "                      included, from the tz database); the offset used is\n"
    "                      printed\n"
    "  --time-zone ZONE    IANA zone for a --time without offset (Europe/Berlin)\n"
    "  --elevation M       height above sea level, m, >= -6500000 (default 0)\n"
    "  --pressure MBAR     mean air pressure, for refraction, (0, 5000]\n"
    "                      (default 1013.25)\n"
    "  --temperature C     mean air temperature, for refraction, (-273, 6000]\n"
    "                      (default 15)\n"
    "  --delta-t S         TT - UT, seconds, -8000..8000 (default 69, right for\n"
    "                      2020-2026)\n"
    "  --refraction DEG    refraction at the horizon for rise/set, -5..5\n"
    "                      (default 0.5667)\n";

void place_options_init(place_options *options)
{
    memset(options, 0, sizeof *options);
    sunlit_solar_params_init(&options->solar);
    sunlit_location_init(&options->place);
    sunlit_datetime_init(&options->when);
    options->offset_source = "given";
}

int place_check_int(const char *command, const char *option, int value, int lo, int hi,
                    const char *what)
{
    if (value >= lo && value <= hi)
        return 0;
    fprintf(stderr, "sunlit %s: %s %d is outside %d..%d%s%s%s\n", command, option, value, lo,
            hi, what ? " (" : "", what ? what : "", what ? ")" : "");
    return -1;
}

int place_check_double(const char *command, const char *option, double value, double lo,
                       int lo_open, double hi, int hi_open, const char *what)
{
    int ok = (lo_open ? value > lo : value >= lo) && (hi_open ? value < hi : value <= hi);
    if (ok)
        return 0;
    fprintf(stderr, "sunlit %s: %s %g is outside %c%g, %g%c%s%s%s\n", command, option, value,
            lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']', what ? " (" : "",
            what ? what : "", what ? ")" : "");
    return -1;
}

int place_check_date(const char *command, const char *option, const char *text)
{
    /* [-+]YYYY-MM-DD at the start; anything else is the parser's to judge. */
    const char *p = text;
    int sign = 1;
    if (*p == '-' || *p == '+')
        sign = *p++ == '-' ? -1 : 1;
    int year = 0, digits = 0;
    while (isdigit((unsigned char)*p) && digits < 5)
        year = year * 10 + (*p++ - '0'), ++digits;
    if (digits < 4 || *p != '-' || !isdigit((unsigned char)p[1]) ||
        !isdigit((unsigned char)p[2]) || p[3] != '-' || !isdigit((unsigned char)p[4]) ||
        !isdigit((unsigned char)p[5]))
        return 0;
    int month = (p[1] - '0') * 10 + (p[2] - '0'), day = (p[4] - '0') * 10 + (p[5] - '0');
    sunlit_datetime date = {sizeof(sunlit_datetime), sign * year, month, day, 12, 0, 0.0, 0.0};
    if (sunlit_datetime_validate(&date) == SUNLIT_OK)
        return 0;
    if (month < 1 || month > 12)
        fprintf(stderr, "sunlit %s: %s '%s': invalid date: month %d is outside 1..12\n",
                command, option, text, month);
    else
        fprintf(stderr,
                "sunlit %s: %s '%s': invalid date: %04d-%02d has no day %d (years "
                "-2000..6000; Gregorian from 1582-10-15, leap years included)\n",
                command, option, text, sign * year, month, day);
    return -1;
}

int place_options_parse(place_options *o, int argc, char **argv, int *i)
{
    static const char *const names[] = {"--lat",         "--lon",     "--elevation",
                                        "--location",    "--time",    "--pressure",
                                        "--temperature", "--delta-t", "--refraction",
                                        "--time-zone"};
    const char *name = argv[*i];
    int known = 0;
    for (size_t k = 0; k < sizeof names / sizeof names[0] && !known; ++k)
        known = !strcmp(name, names[k]);
    if (!known)
        return 0;
    const char *value = cli_option_value(argc, argv, i);
    if (!value)
        return -1;
    /* Each value is checked here, before any file is read; the ranges are
     * SPA's (Reda & Andreas 2004, table 1), as sunlit_solar_params says. */
    double v = 0.0;
    if (!strcmp(name, "--location"))
        return (o->location_name = value, 1);
    if (!strcmp(name, "--time"))
        return (o->time_text = value, 1);
    if (!strcmp(name, "--time-zone"))
        return (o->zone_name = value, 1);
    if (cli_parse_double(name, value, &v))
        return -1;
    if (!strcmp(name, "--lat")) {
        o->have_latitude = 1;
        o->latitude = v;
        return place_check_double(argv[0], name, v, -90.0, 0, 90.0, 0, "degrees, north positive")
                   ? -1
                   : 1;
    }
    if (!strcmp(name, "--lon")) {
        o->have_longitude = 1;
        o->longitude = v;
        return place_check_double(argv[0], name, v, -180.0, 0, 180.0, 0,
                                  "degrees, east positive")
                   ? -1
                   : 1;
    }
    if (!strcmp(name, "--elevation")) {
        o->have_elevation = 1;
        o->elevation = v;
        return place_check_double(argv[0], name, v, -6500000.0, 0, INFINITY, 0,
                                  "metres above sea level")
                   ? -1
                   : 1;
    }
    if (!strcmp(name, "--pressure")) {
        o->solar.pressure_mbar = v;
        return place_check_double(argv[0], name, v, 0.0, 1, 5000.0, 0, "mbar") ? -1 : 1;
    }
    if (!strcmp(name, "--temperature")) {
        o->solar.temperature_c = v;
        return place_check_double(argv[0], name, v, -273.0, 1, 6000.0, 0, "degrees Celsius")
                   ? -1
                   : 1;
    }
    if (!strcmp(name, "--delta-t")) {
        o->solar.delta_t_s = v;
        return place_check_double(argv[0], name, v, -8000.0, 0, 8000.0, 0, "seconds") ? -1
                                                                                         : 1;
    }
    o->solar.atmos_refraction_deg = v;
    return place_check_double(argv[0], name, v, -5.0, 0, 5.0, 0, "degrees") ? -1 : 1;
}

int place_options_given(const place_options *o)
{
    return o->have_latitude || o->have_longitude || o->location_name || o->time_text;
}

/* 1 when the text carries its own UTC offset ('Z', +HH[:MM], -HH[:MM]
 * after the clock time). */
static int has_offset(const char *text)
{
    const char *t = strpbrk(text, "Tt ");
    if (!t)
        return 0;
    return strpbrk(t, "Zz+-") != NULL;
}

static void format_offset(double hours, char *text, size_t capacity)
{
    int minutes = (int)floor(fabs(hours) * 60.0 + 0.5);
    snprintf(text, capacity, "%c%02d:%02d", hours < 0 ? '-' : '+', minutes / 60, minutes % 60);
}

/* Parse --time; without an offset, read it in `zone`, else at the
 * standard offset of `place`. */
static sunlit_status parse_time(place_options *o, const char *zone,
                                const sunlit_location *place)
{
    const char *text = o->time_text;
    sunlit_status status = sunlit_datetime_parse(text, &o->when);
    if (status == SUNLIT_OK || has_offset(text) || (!zone && !place) || strlen(text) > 200)
        return status;
    /* Parse the clock as if it were UTC, then give it the zone's offset. */
    char with_zone[256];
    snprintf(with_zone, sizeof with_zone, "%sZ", text);
    if (sunlit_datetime_parse(with_zone, &o->when) != SUNLIT_OK) {
        sunlit_datetime ignored;
        sunlit_datetime_init(&ignored);
        return sunlit_datetime_parse(text, &ignored); /* the problem as given */
    }
    if (zone) {
        sunlit_time_zone_offset offset;
        sunlit_time_zone_offset_init(&offset);
        status = sunlit_time_zone_localize(zone, &o->when, &offset);
        if (status == SUNLIT_OK) {
            char sign[16];
            format_offset(offset.utc_offset_hours, sign, sizeof sign);
            o->offset_source = "time zone";
            snprintf(o->offset_note, sizeof o->offset_note, "%s %s, %s%s%s", zone,
                     offset.abbreviation, sign,
                     offset.is_dst ? ", daylight saving time" : ", standard time",
                     offset.kind == SUNLIT_LOCAL_TIME_REPEATED
                         ? "; the clock shows this hour twice, the first is taken"
                     : offset.kind == SUNLIT_LOCAL_TIME_SKIPPED
                         ? "; the clock skips this hour, read with the offset before"
                         : "");
            return SUNLIT_OK;
        }
        if (!place || o->zone_name)
            return status;
    }
    /* A place whose zone cannot be read: its standard time, as before. */
    o->when.utc_offset_hours = place->utc_offset_hours;
    char sign[16];
    format_offset(place->utc_offset_hours, sign, sizeof sign);
    o->offset_source = "standard time";
    snprintf(o->offset_note, sizeof o->offset_note,
             "%s, standard time of %s (its time zone %s could not be read: %s)", sign,
             place->name, place->time_zone ? place->time_zone : "(none)",
             cli_error_message(SUNLIT_ERROR_IO));
    return SUNLIT_OK;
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
    return place_options_resolve_time(command, o);
}

int place_options_resolve_time(const char *command, place_options *o)
{
    if (o->location_name && !o->have_place) {
        sunlit_status status = sunlit_location_find(o->location_name, &o->place);
        if (status != SUNLIT_OK) {
            cli_report_failure(command, status);
            return -1;
        }
        o->have_place = 1;
    }
    if (place_check_date(command, "--time", o->time_text))
        return -1;
    const char *zone = o->zone_name ? o->zone_name
                       : o->have_place ? o->place.time_zone
                                       : NULL;
    sunlit_status status = parse_time(o, zone, o->have_place ? &o->place : NULL);
    if (status != SUNLIT_OK) {
        fprintf(stderr, "sunlit %s: --time '%s': %s\n", command, o->time_text,
                cli_error_message(status));
        return -1;
    }
    if (!strcmp(o->offset_source, "given")) {
        char sign[16];
        format_offset(o->when.utc_offset_hours, sign, sizeof sign);
        snprintf(o->offset_note, sizeof o->offset_note, "%s, as given", sign);
    }
    return 0;
}
