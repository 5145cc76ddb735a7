/*
 * commands.h — the subcommands of the `sunlit` CLI. Each lives in its own
 * cmd_<name>.c, parses its own options and returns the process exit status:
 * 0 success, 1 a file or a computation failed, 2 a usage error.
 */
#ifndef SUNLIT_CLI_COMMANDS_H
#define SUNLIT_CLI_COMMANDS_H

/* The whole program: argv[1] names the subcommand (cli_main.c). */
int sunlit_cli_main(int argc, char **argv);

int sunlit_cmd_analyze(int argc, char **argv);
int sunlit_cmd_extract(int argc, char **argv);
int sunlit_cmd_sky(int argc, char **argv);
int sunlit_cmd_sunpos(int argc, char **argv);
int sunlit_cmd_brdf(int argc, char **argv);
int sunlit_cmd_correct(int argc, char **argv);
int sunlit_cmd_probe(int argc, char **argv);
int sunlit_cmd_farm(int argc, char **argv);
/* `sunlit farm merge --size WxH ...`: the farm's tile check and merge
 * (farm_merge.cpp); argv[0] is "merge". */
int sunlit_cmd_farm_merge(int argc, char **argv);

#endif
