/*
 * main.c — the `sunlit` executable: everything is in sunlit_cli_main
 * (cli_main.c), which the tests' fork server calls as well.
 */
#include "commands.h"

int main(int argc, char **argv)
{
    return sunlit_cli_main(argc, argv);
}
