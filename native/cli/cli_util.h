/*
 * cli_util.h — what the subcommands share: strict number parsing, atomic
 * text output, JSON helpers over cJSON, and error reporting in one format.
 */
#ifndef SUNLIT_CLI_UTIL_H
#define SUNLIT_CLI_UTIL_H

#include "sunlit.h"

#include <cjson/cJSON.h>
#include <stdio.h>

/* The subcommand now running ("probe"; NULL: none), so that the helpers'
 * messages start "sunlit probe: " like the command's own. main() sets it. */
void cli_set_command(const char *command);

/* Parse the whole of `text` as a finite double / an int; 0 on success, -1
 * with a message on stderr naming `option` otherwise. */
int cli_parse_double(const char *option, const char *text, double *out);
int cli_parse_int(const char *option, const char *text, int *out);

/* The value of option argv[*i]: advances *i and returns argv[*i + 1], or
 * NULL with "sunlit COMMAND: OPTION needs a value" on stderr. */
const char *cli_option_value(int argc, char **argv, int *i);

/* The library's last error as the CLI shows it: without a leading
 * "sunlit_<function>: " (an API name a CLI user never called); the status's
 * name when there is no message. Points into the library's thread-local
 * message (valid until the next library call on this thread). */
const char *cli_error_message(sunlit_status status);

/* Report a library failure: "sunlit COMMAND: <message>" on stderr, the
 * message as cli_error_message gives it. */
void cli_report_failure(const char *command, sunlit_status status);

/* Write `text` to `path` through a temporary file renamed over it, so a
 * failure never leaves a partial file. "-" writes to stdout. 0 or -1 (with
 * a message on stderr). */
int cli_write_text_atomic(const char *command, const char *path, const char *text);

/* ---- a command's output files (cli_outputs.c) ------------------------------
 *
 * Every command that writes files declares its inputs and outputs first, so
 * that before any work it can refuse an output that is an input or another
 * output (same path, or the same file through a symbolic or hard link:
 * compared by the real path of the parent folder plus the name, and by
 * device and inode when the file exists), and an output whose folder does
 * not exist. Then it writes each output to the temporary the set names
 * beside its destination, and either commits (all temporaries renamed over
 * their destinations) or aborts (all removed): all or none, and an existing
 * destination is never damaged by a failure. Typical use:
 *
 *     cli_outputs out;
 *     cli_outputs_init(&out, "extract");
 *     cli_outputs_input(&out, "FILE", input);
 *     cli_outputs_add(&out, "--residual", residual_path);   // NULL: skipped
 *     cli_outputs_add(&out, "--lights", lights_path);
 *     int refused = cli_outputs_check(&out);         // reported on stderr
 *     if (refused)
 *         return refused;
 *     ... sunlit_image_write_exr(map, cli_outputs_staging(&out, residual_path)) ...
 *     failed = failed || cli_outputs_write_text(&out, lights_path, text);
 *     return failed ? cli_outputs_abort(&out), 1 : cli_outputs_commit(&out) ? 1 : 0;
 *
 * "-" as an output means stdout: it is not staged and is never a conflict.
 * Not thread-safe (one set per command). */
#define CLI_OUTPUTS_MAX 8
#define CLI_PATH_MAX 4096

typedef struct cli_output_file {
    const char *option; /* "--residual", for messages */
    const char *path;   /* as given */
    char staging[CLI_PATH_MAX]; /* the temporary the command writes */
    char backup[CLI_PATH_MAX];  /* during commit: the destination's old file */
    int is_input;
} cli_output_file;

typedef struct cli_outputs {
    const char *command;
    int count;
    cli_output_file files[CLI_OUTPUTS_MAX];
} cli_outputs;

void cli_outputs_init(cli_outputs *set, const char *command);
/* Declare an input (`name` for messages: "FILE", "--from"); NULL path: none. */
void cli_outputs_input(cli_outputs *set, const char *name, const char *path);
/* Declare an output given by option `option`; NULL path: not asked for. */
void cli_outputs_add(cli_outputs *set, const char *option, const char *path);
/* 0 when every output is distinct from every input and from every other
 * output and its folder exists; otherwise the command's exit status with
 * one message on stderr: 2 (usage) for an output that is an input, another
 * output or a folder ("sunlit extract: --residual a.exr is the input FILE
 * (a.exr)"), 1 for a folder that does not exist. Call before any work. */
int cli_outputs_check(const cli_outputs *set);
/* The temporary to write instead of output `path` (as given to _add); the
 * extension is kept last so writers that pick a format by name still do.
 * "-" and unknown paths are returned unchanged. */
const char *cli_outputs_staging(const cli_outputs *set, const char *path);
/* Write `text` to the staging file of output `path` ("-": stdout). 0 or -1
 * with a message on stderr. */
int cli_outputs_write_text(const cli_outputs *set, const char *path, const char *text);
/* Rename every staged output over its destination. If one rename fails the
 * ones done are undone (old files put back), the rest removed: 0 or -1 with
 * a message on stderr. */
int cli_outputs_commit(cli_outputs *set);
/* Remove every staging file (after a failure). */
void cli_outputs_abort(cli_outputs *set);
/* The check alone for a command with one output and at most one input,
 * which the library's atomic writers write directly (no staging needed):
 * cli_outputs_check's exit status. `input` may be NULL. */
int cli_check_output(const char *command, const char *input_name, const char *input,
                     const char *option, const char *output);
/* Report a library failure writing output `path` (cli_report_failure's
 * format), naming `path` where the library named its staging file. */
void cli_outputs_report_failure(const cli_outputs *set, const char *path, sunlit_status status);

/* An HDR map output (`option` PATH) must be named .exr: the library writes
 * OpenEXR only, and a usage error now beats a failure after the work.
 * 0, or 2 with a message on stderr. NULL path: nothing asked, 0. */
int cli_require_exr(const char *command, const char *option, const char *path);

/* Print a cJSON value as one compact line on stdout. */
void cli_print_json_line(const cJSON *value);

/* Add an array of n doubles named `name` to `object`. */
cJSON *cli_json_add_doubles(cJSON *object, const char *name, const double *values, int n);

/* Add a number that may be NaN/Inf: JSON has no such numbers, so those
 * become null. */
cJSON *cli_json_add_number(cJSON *object, const char *name, double value);

/* The same, or null when `measured` is 0: a figure the library left at a
 * sentinel (0, -1) because it could not measure it, which would otherwise
 * read as a measured value. */
cJSON *cli_json_add_number_if(cJSON *object, const char *name, double value, int measured);

#endif
