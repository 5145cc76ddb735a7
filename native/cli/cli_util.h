/*
 * cli_util.h — what the subcommands share: strict number parsing, atomic
 * text output, JSON helpers over cJSON, and error reporting in one format.
 */
#ifndef SUNLIT_CLI_UTIL_H
#define SUNLIT_CLI_UTIL_H

#include "sunlit.h"

#include <cjson/cJSON.h>
#include <stdio.h>

/* Parse the whole of `text` as a finite double / an int; 0 on success, -1
 * with a message on stderr naming `option` otherwise. */
int cli_parse_double(const char *option, const char *text, double *out);
int cli_parse_int(const char *option, const char *text, int *out);

/* The value of option argv[*i]: advances *i and returns argv[*i + 1], or
 * NULL with "sunlit: OPTION needs a value" on stderr. */
const char *cli_option_value(int argc, char **argv, int *i);

/* Report a library failure: "sunlit COMMAND: <message>" on stderr. */
void cli_report_failure(const char *command, sunlit_status status);

/* Write `text` to `path` through a temporary file renamed over it, so a
 * failure never leaves a partial file. "-" writes to stdout. 0 or -1 (with
 * a message on stderr). */
int cli_write_text_atomic(const char *command, const char *path, const char *text);

/* Print a cJSON value as one compact line on stdout. */
void cli_print_json_line(const cJSON *value);

/* Add an array of n doubles named `name` to `object`. */
cJSON *cli_json_add_doubles(cJSON *object, const char *name, const double *values, int n);

/* Add a number that may be NaN/Inf: JSON has no such numbers, so those
 * become null. */
cJSON *cli_json_add_number(cJSON *object, const char *name, double value);

#endif
