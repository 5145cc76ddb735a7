/*
 * fuzz_cli.c — the CLI's argument parsing on arbitrary command lines: the
 * options `sunpos`, `sky` and `correct` share (place_options.c: --lat, --lon,
 * --elevation, --location, --time, --time-zone, --pressure, --temperature,
 * --delta-t, --refraction), the strict number parsing of cli_util.c, the
 * date check, and what `sunlit sunpos` does with what parses (NREL SPA, the
 * day's events, the tz database for a zone given by name).
 *
 * The input is the command line after `sunlit sunpos`, its arguments
 * separated by NUL or newline bytes (so the seeds are readable text, one
 * argument a line). `sunpos` reads no file given by path and writes none,
 * so any command line is safe to run; its report goes to /dev/null (and
 * its messages too, with -close_fd_mask=2, as run.sh passes).
 * Whatever is parsed must agree with the parsers' contracts, checked below
 * with __builtin_trap (a crash for libFuzzer).
 */
#include "fuzz_util.h"

#include "commands.h"
#include "place_options.h"

#include <math.h>

enum { MAX_ARGUMENTS = 32, MAX_TEXT = 1024 };

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    /* The command's report is not the test, only that it returns. Its
     * messages on stderr are silenced by run.sh's -close_fd_mask=2 instead
     * (libFuzzer keeps a copy of stderr for its own output then). */
    if (!freopen("/dev/null", "w", stdout))
        return 0;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > MAX_TEXT)
        return 0;
    char text[MAX_TEXT + 1];
    memcpy(text, data, size);
    text[size] = '\0';
    char *argv[MAX_ARGUMENTS + 2];
    int argc = 0;
    argv[argc++] = "sunpos";
    char *start = text;
    for (size_t k = 0; k <= size && argc <= MAX_ARGUMENTS; ++k) {
        if (text[k] == '\n' || text[k] == '\0') {
            text[k] = '\0';
            argv[argc++] = start;
            start = text + k + 1;
        }
    }
    argv[argc] = NULL;

    /* The number parsers: success only for a whole, finite number. */
    for (int i = 1; i < argc; ++i) {
        double value = 0.0;
        if (cli_parse_double("--fuzz", argv[i], &value) == 0 && !isfinite(value))
            __builtin_trap();
        int whole = 0;
        if (cli_parse_int("--fuzz", argv[i], &whole) == 0) {
            double again = 0.0;
            if (cli_parse_double("--fuzz", argv[i], &again) != 0 || again != (double)whole)
                __builtin_trap(); /* a whole number is a number too */
        }
        (void)place_check_date("sunpos", "--time", argv[i]);
    }

    /* The shared options alone: what parses must be inside its range. */
    place_options options;
    place_options_init(&options);
    int refused = 0;
    for (int i = 1; i < argc && !refused; ++i)
        refused = place_options_parse(&options, argc, argv, &i) < 0;
    if (!refused) {
        if (options.have_latitude && !(fabs(options.latitude) <= 90.0))
            __builtin_trap();
        if (options.have_longitude && !(fabs(options.longitude) <= 180.0))
            __builtin_trap();
        if (place_options_resolve("sunpos", &options) == 0 &&
            sunlit_datetime_validate(&options.when) != SUNLIT_OK)
            __builtin_trap(); /* resolved to an instant the library refuses */
    }

    /* The whole command. */
    int status = sunlit_cmd_sunpos(argc, argv);
    if (status < 0 || status > 2)
        __builtin_trap(); /* 0, 1 or 2 (commands.h) */
    return 0;
}
