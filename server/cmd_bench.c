/* cmd_bench.c - `handpose bench estimate|report ...`: the benchmarks of server/bench/. */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "hp_bench.h"

int hp_cmd_bench(int argc, char **argv) {
    const char *sub = argc > 1 ? argv[1] : NULL;
    if (sub && !strcmp(sub, "estimate")) return hp_bench_estimate_main(argc - 1, argv + 1);
    if (sub && !strcmp(sub, "report")) return hp_bench_report_main(argc - 1, argv + 1);
    FILE *f = sub && (!strcmp(sub, "--help") || !strcmp(sub, "-h")) ? stdout : stderr;
    fputs("usage: handpose bench estimate [options]   pose error against query time\n"
          "       handpose bench report [--out DIR] [--quick]   report.md and SVG plots\n",
          f);
    return f == stdout ? 0 : 2;
}
