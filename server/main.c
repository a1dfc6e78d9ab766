/* main.c - `handpose SUBCOMMAND ...`: dispatch to the subcommands of cli.h. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static void usage(FILE *f) {
    fputs("usage: handpose COMMAND [options]\n"
          "commands:\n"
          "  render --scene FILE.json [--format json|svg] [-o OUT]\n"
          "                 visible polygons of a general scene file\n",
          f);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "render")) return hp_cmd_render(argc - 1, argv + 1);
    if (!strcmp(cmd, "help") || !strcmp(cmd, "--help") || !strcmp(cmd, "-h")) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "handpose: unknown command '%s'\n", cmd);
    usage(stderr);
    return 2;
}
