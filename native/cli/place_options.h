/*
 * place_options.h — the observer and instant options that `sunpos`, `sky`
 * and `correct` share: --lat, --lon, --elevation, --location, --time and the
 * atmosphere of NREL SPA (--pressure, --temperature, --delta-t,
 * --refraction), and their resolution into solar parameters and an instant.
 */
#ifndef SUNLIT_CLI_PLACE_OPTIONS_H
#define SUNLIT_CLI_PLACE_OPTIONS_H

#include "cli_util.h"

typedef struct place_options {
    /* As given on the command line. */
    const char *time_text, *location_name;
    int have_latitude, have_longitude, have_elevation;
    double latitude, longitude, elevation;
    /* Atmosphere and the resolved observer (place_options_resolve). */
    sunlit_solar_params solar;
    int have_place;           /* a --location was given and found */
    sunlit_location place;
    sunlit_datetime when;     /* valid after a successful resolve */
} place_options;

void place_options_init(place_options *options);

/* If argv[*i] is one of the options above, consume it and its value:
 * returns 1; 0 if it is none of them; -1 on a bad value (reported). */
int place_options_parse(place_options *options, int argc, char **argv, int *i);

/* 1 if any of --lat, --lon, --location, --time was given. */
int place_options_given(const place_options *options);

/* Fill options->solar (a --location first, explicit --lat/--lon/--elevation
 * over it) and parse --time into options->when; with a --location, a time
 * without an offset takes the place's standard offset. Reports problems on
 * stderr as `sunlit COMMAND: ...` and returns non-zero. */
int place_options_resolve(const char *command, place_options *options);

/* The options' help lines. */
extern const char place_options_help[];

#endif
