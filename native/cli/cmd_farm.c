/*
 * cmd_farm.c — `sunlit farm ...`: hands over to the farm's Python tool,
 * `python3 -m sunlit.farm ...`, shipped inside the Blender add-on
 * (addon/sunlit/farm; docs/farm.md). Orchestrating a render farm (Slurm
 * job arrays, Blender processes, merges) is no job for this thin layer;
 * it only finds the tool and replaces itself with it (exec), so the exit
 * status and output are the tool's.
 *
 * The add-on's folder (the one holding sunlit/farm/__main__.py) is, in
 * order: $SUNLIT_ADDON_DIR; ../addon beside this executable (a build tree
 * inside the source tree); ../share/sunlit/addon beside it (an installed
 * layout, PREFIX/bin/sunlit); the source tree this program was built from.
 * The Python is $SUNLIT_PYTHON, else python3 on PATH. PYTHONPATH gets the
 * add-on's folder in front, SUNLIT_LIBRARY, when unset, the library this
 * program runs with, so that the tool and the Blenders it starts use the
 * same one, and SUNLIT_CLI, when unset, this program, which the tool runs
 * for the tile check and merge.
 *
 * One subcommand stays here: `sunlit farm merge --size WxH ...` (an option
 * after `merge`), the tile check and merge that the tool runs
 * (farm_merge.cpp), so that the tool needs no Python image module; `sunlit
 * farm merge DIR` is the tool's, merging a job's frames through it.
 */
#define _GNU_SOURCE /* dladdr */
#include "commands.h"

#include "sunlit.h"

#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define FARM_MAIN "sunlit/farm/__main__.py"

/* 1 when `folder` holds the farm tool. */
static int holds_tool(const char *folder)
{
    char path[PATH_MAX];
    struct stat info;
    if (snprintf(path, sizeof path, "%s/%s", folder, FARM_MAIN) >= (int)sizeof path)
        return 0;
    return stat(path, &info) == 0 && S_ISREG(info.st_mode);
}

/* The folder of this executable (/proc/self/exe), or "" when unknown. */
static void executable_folder(char *out, size_t capacity)
{
    char path[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
    out[0] = '\0';
    if (n <= 0)
        return;
    path[n] = '\0';
    char *slash = strrchr(path, '/');
    if (slash == NULL)
        return;
    *slash = '\0';
    snprintf(out, capacity, "%s", path);
}

/* Finds the add-on's folder into `out`; 0, or -1 with the places looked at
 * in `looked`. */
static int find_addon(char *out, size_t capacity, char *looked, size_t looked_capacity)
{
    char candidates[4][PATH_MAX];
    int count = 0;
    const char *explicit_dir = getenv("SUNLIT_ADDON_DIR");
    if (explicit_dir != NULL && explicit_dir[0] != '\0') {
        /* Given: the only place looked at, so a wrong value is said. */
        snprintf(candidates[count++], PATH_MAX, "%s", explicit_dir);
    } else {
        char exe[PATH_MAX];
        executable_folder(exe, sizeof exe);
        if (exe[0] != '\0') {
            snprintf(candidates[count++], PATH_MAX, "%.*s/../addon", PATH_MAX - 16, exe);
            snprintf(candidates[count++], PATH_MAX, "%.*s/../share/sunlit/addon", PATH_MAX - 32,
                     exe);
        }
#ifdef SUNLIT_SOURCE_ADDON_DIR
        snprintf(candidates[count++], PATH_MAX, "%s", SUNLIT_SOURCE_ADDON_DIR);
#endif
    }
    looked[0] = '\0';
    for (int i = 0; i < count; ++i) {
        char resolved[PATH_MAX];
        const char *folder = realpath(candidates[i], resolved) ? resolved : candidates[i];
        size_t length = strlen(folder);
        if (length < capacity && holds_tool(folder)) {
            memcpy(out, folder, length + 1);
            return 0;
        }
        size_t used = strlen(looked);
        snprintf(looked + used, looked_capacity - used, "  %s\n", folder);
    }
    return -1;
}

static void help(FILE *stream)
{
    fprintf(stream,
            "usage: sunlit farm COMMAND [options]\n\n"
            "Render farms (docs/farm.md): hands over to `python3 -m sunlit.farm`, the\n"
            "add-on's farm tool (submit, status, cancel, task, finish, local, merge).\n"
            "`sunlit farm merge --size WxH ...` is the tool's own tile check and merge.\n"
            "`sunlit farm --help` lists its commands when the tool is found.\n\n"
            "Environment: SUNLIT_ADDON_DIR, the folder holding the add-on's sunlit/ folder;\n"
            "SUNLIT_PYTHON, the Python to run it with (default python3).\n");
}

int sunlit_cmd_farm(int argc, char **argv)
{
    if (argc >= 3 && strcmp(argv[1], "merge") == 0 && argv[2][0] == '-')
        return sunlit_cmd_farm_merge(argc - 1, argv + 1);

    char addon[PATH_MAX], looked[4 * PATH_MAX + 64];
    if (find_addon(addon, sizeof addon, looked, sizeof looked) != 0) {
        fprintf(stderr,
                "sunlit farm: the add-on's farm tool (%s) is not found; looked in:\n%s"
                "Set SUNLIT_ADDON_DIR to the folder that holds the add-on's sunlit/ folder.\n",
                FARM_MAIN, looked);
        if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")))
            help(stderr);
        return 1;
    }

    /* PYTHONPATH: the add-on's folder first. */
    const char *before = getenv("PYTHONPATH");
    size_t size = strlen(addon) + (before ? strlen(before) : 0) + 2;
    char *python_path = malloc(size);
    if (python_path == NULL) {
        fprintf(stderr, "sunlit farm: out of memory\n");
        return 1;
    }
    snprintf(python_path, size, "%s%s%s", addon, before && before[0] ? ":" : "",
             before && before[0] ? before : "");
    if (setenv("PYTHONPATH", python_path, 1) != 0) {
        fprintf(stderr, "sunlit farm: cannot set PYTHONPATH: %s\n", strerror(errno));
        free(python_path);
        return 1;
    }
    free(python_path);

    /* SUNLIT_LIBRARY: the library this program runs with, unless set. */
    const char *library = getenv("SUNLIT_LIBRARY");
    if (library == NULL || library[0] == '\0') {
        Dl_info info;
        char resolved[PATH_MAX];
        if (dladdr((void *)sunlit_version_string, &info) != 0 && info.dli_fname != NULL &&
            realpath(info.dli_fname, resolved) != NULL)
            setenv("SUNLIT_LIBRARY", resolved, 1);
    }

    /* SUNLIT_CLI: this program, unless set. */
    const char *cli = getenv("SUNLIT_CLI");
    if (cli == NULL || cli[0] == '\0') {
        char self[PATH_MAX];
        ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
        if (n > 0) {
            self[n] = '\0';
            setenv("SUNLIT_CLI", self, 1);
        }
    }

    const char *python = getenv("SUNLIT_PYTHON");
    if (python == NULL || python[0] == '\0')
        python = "python3";
    char **child = calloc((size_t)argc + 3, sizeof *child);
    if (child == NULL) {
        fprintf(stderr, "sunlit farm: out of memory\n");
        return 1;
    }
    child[0] = (char *)python;
    child[1] = "-m";
    child[2] = "sunlit.farm";
    for (int i = 1; i < argc; ++i)
        child[i + 2] = argv[i];
    child[argc + 2] = NULL;
    fflush(NULL);
    execvp(python, child);
    fprintf(stderr, "sunlit farm: cannot run %s: %s (set SUNLIT_PYTHON to a Python 3)\n", python,
            strerror(errno));
    free(child);
    return 1;
}
