/*
 * correct_options.h — the sun correction as `correct` and `probe` both run
 * it: the options of the paper's compensation (--ratio, --day, --condition)
 * and reconstruction (the place and time of place_options.h, --azimuth,
 * --fit, --window, --sky-pixel, --sky-type), --force for both (correct a
 * panorama the classification says is not daylight with a sun), their
 * checks and resolution, and the two corrections with their JSON reports.
 */
#ifndef SUNLIT_CLI_CORRECT_OPTIONS_H
#define SUNLIT_CLI_CORRECT_OPTIONS_H

#include "place_options.h"

typedef struct correct_options {
    place_options where;
    int fit, have_azimuth, day, auto_pixel, have_sky_pixel;
    sunlit_compensation_params comp;
    sunlit_reconstruction_params rec;
    /* The reconstruction's sun fit: its parts are separate arguments
     * (filled by correct_options_resolve). */
    sunlit_solar_params solar;
    sunlit_datetime time;
    sunlit_sun_fit_params fit_params;
} correct_options;

void correct_options_init(correct_options *options);

/* If argv[*i] is one of the correction options (those of place_options.h
 * included), consume it and its value: returns 1; 0 if it is none of
 * them; -1 on a bad value (reported on stderr as "sunlit COMMAND: ..."). */
int correct_options_parse(correct_options *options, const char *command, int argc, char **argv,
                          int *i);

/* After parsing, before any file is read: the ranges of --sky-type, --day
 * and --window. 0, or 2 (usage) with a message on stderr. */
int correct_options_check(const correct_options *options, const char *command);

/* 1 when any option only a reconstruction uses was given: a place
 * (--lat, --lon, --location), --sky-pixel, --sky-type, --fit or --azimuth.
 * (--time alone dates the compensation's IES ratio.) */
int correct_options_reconstruction_given(const correct_options *options);

/* What a reconstruction lacks, as the sentence `correct` prints ("--reconstruct
 * needs --time"), `mode` naming the option that asked for it; NULL when it
 * has all it needs. */
const char *correct_options_reconstruction_problem(const correct_options *options,
                                                   const char *mode);

/* Resolve the place and time (a reconstruction's observer and instant;
 * for a compensation --time alone, which also gives the IES ratio's day of
 * the year when --day is not given). 0, or 2 with a message on stderr. */
int correct_options_resolve(correct_options *options, const char *command, int reconstruct);

/* The paper's compensation of the map's sun (section 4): the report as a
 * JSON object ("file" = input, "correction" = "compensation", the fluxes,
 * scale and scale_asked, the classification followed (scene_kind,
 * scene_confidence, force), ratios with the fitted sky's (sky_cie_type,
 * sky_ratio), open sky, warnings (name, text and, where the figures say
 * more, detail), sky advice), *scale the sources' scale. NULL on failure
 * (reported on stderr naming the input). */
cJSON *correct_run_compensation(correct_options *options, const char *command, const char *input,
                                const sunlit_image *map, const sunlit_extraction *extraction,
                                double *scale);

/* The paper's reconstruction: the same report with "correction" =
 * "reconstruction", the classification, the fit (with both suns at the
 * given time and rotation, sun_position_given, and what a fit changed,
 * fit_change), the calibration pixel and nits_per_unit;
 * *scale the sources' scale in the map's units before calibration, *nits
 * the calibrated nits_per_unit. NULL on failure (reported on stderr). */
cJSON *correct_run_reconstruction(correct_options *options, const char *command,
                                  const char *input, const sunlit_image *map,
                                  const sunlit_extraction *extraction, double *scale,
                                  double *nits);

/* 1 when the correction asked for another scale than it applied (a map
 * that is not daylight with a sun, an overcast fitted sky, a clipped sun
 * kept), with *asked the scale asked for (compensation's scale_asked,
 * reconstruction's scale_model); 0 otherwise. */
int correct_scale_not_applied(const cJSON *report, double *asked);

/* Print the "warnings" of a correction's report on stdout, one line each
 * after `indent`: "warning: NAME: " and its figures on this map when the
 * report has them ("detail"), else the library's general sentence. */
void correct_print_warnings(const cJSON *report, const char *indent);

/* The help lines of the correction options that are not place options. */
extern const char correct_options_help[];

#endif
