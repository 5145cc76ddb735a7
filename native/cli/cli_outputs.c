/*
 * cli_outputs.c — a command's output files: refused when they are inputs or
 * each other, staged beside their destinations, committed all or none. See
 * cli_util.h.
 */
/* realpath(3) is an X/Open function. */
#define _XOPEN_SOURCE 700

#include "cli_util.h"

#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

void cli_outputs_init(cli_outputs *set, const char *command)
{
    memset(set, 0, sizeof *set);
    set->command = command;
}

static void add(cli_outputs *set, const char *option, const char *path, int is_input)
{
    if (!path)
        return;
    if (set->count >= CLI_OUTPUTS_MAX) {
        /* A programming error in a command, not a user's: keep the first. */
        fprintf(stderr, "sunlit %s: more than %d files to check\n", set->command,
                CLI_OUTPUTS_MAX);
        return;
    }
    cli_output_file *f = &set->files[set->count++];
    f->option = option;
    f->path = path;
    f->is_input = is_input;
}

void cli_outputs_input(cli_outputs *set, const char *name, const char *path)
{
    add(set, name, path, 1);
}

void cli_outputs_add(cli_outputs *set, const char *option, const char *path)
{
    add(set, option, path, 0);
}

/* The folder part of `path` ("." when it has none) and its last name. */
static int split(const char *path, char *folder, size_t capacity, const char **name)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        *name = path;
        return snprintf(folder, capacity, ".") < (int)capacity ? 0 : -1;
    }
    *name = slash + 1;
    size_t n = slash == path ? 1 : (size_t)(slash - path);
    if (n >= capacity)
        return -1;
    memcpy(folder, path, n);
    folder[n] = '\0';
    return 0;
}

/* The real path of the folder plus the name: two spellings of one file
 * ("a.exr", "./a.exr", "dir/../a.exr", a linked folder) give one string.
 * -1 when the folder does not exist. */
static int canonical(const char *path, char *out, size_t capacity)
{
    char folder[CLI_PATH_MAX], real[PATH_MAX];
    const char *name;
    if (split(path, folder, sizeof folder, &name) || !realpath(folder, real))
        return -1;
    int n = snprintf(out, capacity, "%s/%s", strcmp(real, "/") ? real : "", name);
    return n >= 0 && (size_t)n < capacity ? 0 : -1;
}

static int same_file(const char *a, const char *b)
{
    char ca[CLI_PATH_MAX + PATH_MAX], cb[CLI_PATH_MAX + PATH_MAX];
    if (!canonical(a, ca, sizeof ca) && !canonical(b, cb, sizeof cb) && !strcmp(ca, cb))
        return 1;
    /* The same file under two names: a symbolic link to it (stat follows
     * it) or a hard link. */
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
}

int cli_outputs_check(const cli_outputs *set)
{
    for (int i = 0; i < set->count; ++i) {
        const cli_output_file *out = &set->files[i];
        if (out->is_input || !strcmp(out->path, "-"))
            continue;
        const char *name;
        char folder[CLI_PATH_MAX], real[PATH_MAX];
        if (*out->path == '\0' ||
            split(out->path, folder, sizeof folder, &name) || *name == '\0') {
            fprintf(stderr, "sunlit %s: %s '%s' is not a file name\n", set->command,
                    out->option, out->path);
            return 2;
        }
        /* The longest name written beside it: an image's staging name,
         * name.part<pid>.ext, given to the library's writer, which writes
         * its own temporary name.part<pid>.tmp<pid>.ext (".part", ".tmp"
         * and two pids of at most 7 digits: Linux's pid_max is at most
         * 2^22). The backup, name.old<pid>.ext, is shorter. */
        const size_t added = 5 + 4 + 2 * 7;
        if (strlen(name) + added > NAME_MAX) {
            fprintf(stderr, "sunlit %s: %s: the name of %s is too long (%zu bytes; at most %d)\n",
                    set->command, out->option, out->path, strlen(name), NAME_MAX - (int)added);
            return 2;
        }
        struct stat st;
        if (!realpath(folder, real) || stat(real, &st) != 0 || !S_ISDIR(st.st_mode)) {
            fprintf(stderr, "sunlit %s: %s %s: cannot write there: folder %s does not exist\n",
                    set->command, out->option, out->path, folder);
            return 1;
        }
        if (stat(out->path, &st) == 0 && S_ISDIR(st.st_mode)) {
            fprintf(stderr, "sunlit %s: %s %s is a folder, not a file\n", set->command,
                    out->option, out->path);
            return 2;
        }
        for (int j = 0; j < set->count; ++j) {
            const cli_output_file *other = &set->files[j];
            if (j == i || (!other->is_input && j > i) || !strcmp(other->path, "-"))
                continue;
            if (!same_file(out->path, other->path))
                continue;
            if (other->is_input)
                fprintf(stderr, "sunlit %s: %s %s is the input %s (%s): refusing to "
                        "overwrite it\n", set->command, out->option, out->path,
                        other->option, other->path);
            else
                fprintf(stderr, "sunlit %s: %s %s and %s %s are the same file: give each "
                        "output its own name\n", set->command, other->option, other->path,
                        out->option, out->path);
            return 2;
        }
    }
    return 0;
}

/* "dir/name.ext" -> "dir/name.<tag><pid>.ext": beside the destination, so
 * the final rename(2) is atomic, and with its extension last. */
static int sibling(const char *path, const char *tag, char *out, size_t capacity)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    if (!dot || (slash && dot < slash) || dot == (slash ? slash + 1 : path))
        dot = path + strlen(path);
    int n = snprintf(out, capacity, "%.*s.%s%ld%s", (int)(dot - path), path, tag,
                     (long)getpid(), dot);
    return n >= 0 && (size_t)n < capacity ? 0 : -1;
}

static cli_output_file *find(const cli_outputs *set, const char *path)
{
    for (int i = 0; i < set->count; ++i)
        if (!set->files[i].is_input && set->files[i].path == path)
            return (cli_output_file *)&set->files[i];
    for (int i = 0; i < set->count; ++i)
        if (!set->files[i].is_input && !strcmp(set->files[i].path, path))
            return (cli_output_file *)&set->files[i];
    return NULL;
}

const char *cli_outputs_staging(const cli_outputs *set, const char *path)
{
    cli_output_file *f = path && strcmp(path, "-") ? find(set, path) : NULL;
    if (!f)
        return path;
    if (!f->staging[0] && sibling(f->path, "part", f->staging, sizeof f->staging))
        return f->path; /* too long to stage: written in place, atomically */
    return f->staging;
}

int cli_outputs_write_text(const cli_outputs *set, const char *path, const char *text)
{
    if (!strcmp(path, "-")) {
        fputs(text, stdout);
        return 0;
    }
    const char *staging = cli_outputs_staging(set, path);
    FILE *file = fopen(staging, "w");
    if (!file) {
        fprintf(stderr, "sunlit %s: %s: cannot create: %s\n", set->command, path,
                strerror(errno));
        return -1;
    }
    size_t length = strlen(text);
    int failed = fwrite(text, 1, length, file) != length;
    int e = errno;
    if (fclose(file) != 0 && !failed) {
        failed = 1;
        e = errno;
    }
    if (failed) {
        fprintf(stderr, "sunlit %s: %s: write failed: %s\n", set->command, path, strerror(e));
        remove(staging);
        return -1;
    }
    return 0;
}

static int staged(const cli_output_file *f)
{
    struct stat st;
    return !f->is_input && f->staging[0] && lstat(f->staging, &st) == 0;
}

void cli_outputs_abort(cli_outputs *set)
{
    for (int i = 0; i < set->count; ++i)
        if (staged(&set->files[i]))
            remove(set->files[i].staging);
}

int cli_outputs_commit(cli_outputs *set)
{
    int renamed[CLI_OUTPUTS_MAX] = {0}, existed[CLI_OUTPUTS_MAX] = {0};
    int failed_at = -1, error = 0;
    for (int i = 0; i < set->count; ++i) {
        cli_output_file *f = &set->files[i];
        if (!staged(f))
            continue;
        /* Keep the old file under a second name until every output is in
         * place, so a late failure can put it back. */
        f->backup[0] = '\0';
        struct stat st;
        existed[i] = lstat(f->path, &st) == 0;
        if (existed[i] && (sibling(f->path, "old", f->backup, sizeof f->backup) ||
                           link(f->path, f->backup) != 0))
            f->backup[0] = '\0';
        if (rename(f->staging, f->path) != 0) {
            error = errno;
            failed_at = i;
            if (f->backup[0])
                remove(f->backup);
            f->backup[0] = '\0';
            break;
        }
        renamed[i] = 1;
    }
    if (failed_at >= 0) {
        fprintf(stderr, "sunlit %s: %s: cannot replace: %s; no output was written\n",
                set->command, set->files[failed_at].path, strerror(error));
        for (int i = 0; i < set->count; ++i) {
            cli_output_file *f = &set->files[i];
            if (!renamed[i])
                continue;
            if (f->backup[0])
                rename(f->backup, f->path);
            else if (!existed[i])
                remove(f->path);
            else /* no hard links here: the old file is gone, keep the new one */
                fprintf(stderr, "sunlit %s: %s was replaced and could not be put back\n",
                        set->command, f->path);
        }
        cli_outputs_abort(set);
        return -1;
    }
    for (int i = 0; i < set->count; ++i)
        if (renamed[i] && set->files[i].backup[0])
            remove(set->files[i].backup);
    return 0;
}

void cli_outputs_report_failure(const cli_outputs *set, const char *path, sunlit_status status)
{
    const char *message = cli_error_message(status);
    const char *staging = path ? cli_outputs_staging(set, path) : NULL;
    const char *at = staging && staging != path ? strstr(message, staging) : NULL;
    if (!at) {
        fprintf(stderr, "sunlit %s: %s\n", set->command, message);
        return;
    }
    /* The library names the file it was given: name the user's instead. */
    fprintf(stderr, "sunlit %s: ", set->command);
    size_t n = strlen(staging);
    for (; at; message = at + n, at = strstr(message, staging))
        fprintf(stderr, "%.*s%s", (int)(at - message), message, path);
    fprintf(stderr, "%s\n", message);
}

int cli_check_output(const char *command, const char *input_name, const char *input,
                     const char *option, const char *output)
{
    cli_outputs set;
    cli_outputs_init(&set, command);
    cli_outputs_input(&set, input_name, input);
    cli_outputs_add(&set, option, output);
    return cli_outputs_check(&set);
}

int cli_require_exr(const char *command, const char *option, const char *path)
{
    if (!path)
        return 0;
    size_t length = strlen(path);
    if (length >= 4 && strcasecmp(path + length - 4, ".exr") == 0)
        return 0;
    fprintf(stderr, "sunlit %s: %s %s: an HDR map is written as OpenEXR, so the name must end "
                    "in .exr\n",
            command, option, path);
    return 2;
}
