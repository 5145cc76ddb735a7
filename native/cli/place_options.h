/*
 * place_options.h — the observer and instant options that `sunpos`, `sky`
 * and `correct` share: --lat, --lon, --elevation, --location, --time,
 * --time-zone and the atmosphere of NREL SPA (--pressure, --temperature,
 * --delta-t, --refraction), their range checks, and their resolution into
 * solar parameters and an instant.
 */
#ifndef SUNLIT_CLI_PLACE_OPTIONS_H
#define SUNLIT_CLI_PLACE_OPTIONS_H

#include "cli_util.h"

typedef struct place_options {
    /* As given on the command line. */
    const char *time_text, *location_name, *zone_name;
    int have_latitude, have_longitude, have_elevation;
    double latitude, longitude, elevation;
    /* Atmosphere and the resolved observer (place_options_resolve). */
    sunlit_solar_params solar;
    int have_place;           /* a --location was given and found */
    sunlit_location place;
    sunlit_datetime when;     /* valid after a successful resolve */
    /* Where the UTC offset of `when` came from, for the report: "given",
     * "time zone", or "standard time" (a place whose zone could not be
     * read); offset_note says it in words ("Europe/Berlin, CEST, daylight
     * saving time"). */
    const char *offset_source;
    char offset_note[160];
} place_options;

void place_options_init(place_options *options);

/* If argv[*i] is one of the options above, consume it and its value:
 * returns 1; 0 if it is none of them; -1 on a bad value or one out of its
 * range (reported on stderr naming the option and the range). */
int place_options_parse(place_options *options, int argc, char **argv, int *i);

/* 1 if any of --lat, --lon, --location, --time was given. */
int place_options_given(const place_options *options);

/* Fill options->solar (a --location first, explicit --lat/--lon/--elevation
 * over it) and parse --time into options->when. A time without an offset
 * is read in --time-zone, else in the --location's zone with its daylight
 * saving rules (tz database), else, when that zone cannot be read, at the
 * place's standard offset. An invalid date is reported as such. Reports
 * problems on stderr as `sunlit COMMAND: ...` and returns non-zero (a
 * usage error). */
int place_options_resolve(const char *command, place_options *options);

/* Only the time part of place_options_resolve: --time (required) read
 * as described there, with --location's zone when one was given. */
int place_options_resolve_time(const char *command, place_options *options);

/* Range checks for the commands' own options: 0 when lo <= value <= hi
 * (an int) or value in the interval (a double; open ends where
 * lo_open/hi_open), else -1 with "sunlit COMMAND: OPTION VALUE is outside
 * RANGE[ (what)]" on stderr. */
int place_check_int(const char *command, const char *option, int value, int lo, int hi,
                    const char *what);
int place_check_double(const char *command, const char *option, double value, double lo,
                       int lo_open, double hi, int hi_open, const char *what);

/* Check a date-time text's calendar date (its first ten characters,
 * YYYY-MM-DD) and report "OPTION TEXT: invalid date ..." when it names no
 * day; 0 when the date is valid or the text is not of that form (the
 * parser reports the rest). */
int place_check_date(const char *command, const char *option, const char *text);

/* The options' help lines. */
extern const char place_options_help[];

#endif
