/*
 * cli_util.c — see cli_util.h.
 */
#include "cli_util.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The subcommand running, for the messages of the helpers below. */
static const char *current_command;

void cli_set_command(const char *command)
{
    current_command = command;
}

/* "sunlit COMMAND: " when a subcommand runs, else "sunlit: ". */
static void print_prefix(void)
{
    if (current_command)
        fprintf(stderr, "sunlit %s: ", current_command);
    else
        fputs("sunlit: ", stderr);
}

int cli_parse_double(const char *option, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    double value = text ? strtod(text, &end) : 0.0;
    if (!text || end == text || *end != '\0' || errno == ERANGE || !isfinite(value)) {
        print_prefix();
        fprintf(stderr, "%s expects a finite number, got '%s'\n", option,
                text ? text : "(nothing)");
        return -1;
    }
    *out = value;
    return 0;
}

int cli_parse_int(const char *option, const char *text, int *out)
{
    char *end = NULL;
    errno = 0;
    long value = text ? strtol(text, &end, 10) : 0;
    if (!text || end == text || *end != '\0' || errno == ERANGE || value < INT_MIN ||
        value > INT_MAX) {
        print_prefix();
        fprintf(stderr, "%s expects a whole number, got '%s'\n", option,
                text ? text : "(nothing)");
        return -1;
    }
    *out = (int)value;
    return 0;
}

const char *cli_option_value(int argc, char **argv, int *i)
{
    if (*i + 1 >= argc) {
        print_prefix();
        fprintf(stderr, "%s needs a value\n", argv[*i]);
        return NULL;
    }
    return argv[++*i];
}

const char *cli_error_message(sunlit_status status)
{
    const char *message = sunlit_last_error();
    if (!message || !*message)
        return sunlit_status_name(status);
    /* "sunlit_correct_fit_sun: ..." names the API function for an API
     * caller; a CLI user did not call it, so the name is dropped. */
    if (strncmp(message, "sunlit_", 7) != 0)
        return message;
    const char *p = message + 7;
    while ((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '_')
        ++p;
    if (p == message + 7 || p[0] != ':' || p[1] != ' ' || !p[2])
        return message;
    return p + 2;
}

void cli_report_failure(const char *command, sunlit_status status)
{
    fprintf(stderr, "sunlit %s: %s\n", command, cli_error_message(status));
}

int cli_write_text_atomic(const char *command, const char *path, const char *text)
{
    if (!strcmp(path, "-")) {
        fputs(text, stdout);
        return 0;
    }
    char temporary[4096];
    int n = snprintf(temporary, sizeof temporary, "%s.tmp%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= sizeof temporary) {
        fprintf(stderr, "sunlit %s: %s: path too long\n", command, path);
        return -1;
    }
    FILE *file = fopen(temporary, "w");
    if (!file) {
        fprintf(stderr, "sunlit %s: %s: cannot create: %s\n", command, path, strerror(errno));
        return -1;
    }
    size_t length = strlen(text);
    int failed = fwrite(text, 1, length, file) != length;
    failed |= fclose(file) != 0;
    if (failed || rename(temporary, path) != 0) {
        fprintf(stderr, "sunlit %s: %s: write failed: %s\n", command, path, strerror(errno));
        remove(temporary);
        return -1;
    }
    return 0;
}

void cli_print_json_line(const cJSON *value)
{
    char *text = cJSON_PrintUnformatted(value);
    if (text) {
        puts(text);
        cJSON_free(text);
    }
}

cJSON *cli_json_add_number(cJSON *object, const char *name, double value)
{
    if (isfinite(value))
        return cJSON_AddNumberToObject(object, name, value);
    return cJSON_AddNullToObject(object, name);
}

cJSON *cli_json_add_number_if(cJSON *object, const char *name, double value, int measured)
{
    return measured ? cli_json_add_number(object, name, value)
                    : cJSON_AddNullToObject(object, name);
}

cJSON *cli_json_add_doubles(cJSON *object, const char *name, const double *values, int n)
{
    cJSON *array = cJSON_AddArrayToObject(object, name);
    for (int i = 0; array && i < n; ++i)
        cJSON_AddItemToArray(array, isfinite(values[i]) ? cJSON_CreateNumber(values[i])
                                                        : cJSON_CreateNull());
    return array;
}
