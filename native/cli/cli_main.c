/*
 * cli_main.c — `sunlit`: dispatches to a subcommand. The CLI uses the public
 * API only (sunlit.h); everything it prints is its own. main.c calls it, and
 * so does the tests' fork server (tests/fork_server/), which runs it in a
 * forked child per command.
 */
#include "cli_util.h"
#include "commands.h"

#include "sunlit.h"

#include <stdio.h>
#include <string.h>

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"analyze", sunlit_cmd_analyze, "dynamic range, sources, sun:sky ratio of HDR panoramas"},
    {"extract", sunlit_cmd_extract, "write the residual map, the sources and an overlay"},
    {"sky", sunlit_cmd_sky, "write a CIE sky panorama in cd/m^2 scaled to IES daylight"},
    {"sunpos", sunlit_cmd_sunpos, "sun position (NREL SPA), sunrise, transit, sunset; places"},
    {"brdf", sunlit_cmd_brdf, "tabular BRDFs: info, bake, convert (MERL), plot"},
    {"correct", sunlit_cmd_correct, "correct an underestimated sun: compensation, reconstruction"},
    {"probe", sunlit_cmd_probe, "render grey, chrome and car-paint spheres under a panorama"},
    {"farm", sunlit_cmd_farm, "render farms: submit a .blend to Slurm (the add-on's Python tool)"},
};

static void usage(FILE *stream)
{
    fprintf(stream, "usage: sunlit COMMAND [options]  (sunlit COMMAND --help for each)\n\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
        fprintf(stream, "  %-10s %s\n", commands[i].name, commands[i].summary);
}

int sunlit_cli_main(int argc, char **argv)
{
    if (sunlit_version_number() != SUNLIT_VERSION_NUMBER) {
        fprintf(stderr, "sunlit: library %s does not match this program (built for %d)\n",
                sunlit_version_string(), SUNLIT_VERSION_NUMBER);
        return 1;
    }
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("sunlit %s\n", sunlit_version_string());
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
        if (!strcmp(argv[1], commands[i].name)) {
            cli_set_command(commands[i].name);
            return commands[i].run(argc - 1, argv + 1);
        }
    fprintf(stderr, "sunlit: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return 2;
}
