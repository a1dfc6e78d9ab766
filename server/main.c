/* main.c - `handpose SUBCOMMAND ...`: dispatch to the subcommands of cli.h. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "store_cli.h"

static void usage(FILE *f) {
    fputs("usage: handpose COMMAND [options]\n"
          "commands:\n"
          "  render --scene FILE.json [--format json|svg] [-o OUT]\n"
          "                 visible polygons of a general scene file\n"
          "  render [--db hand.db] --pose view=V,roll=R,thumb=T,index=I,middle=M,ring=G,pinky=P\n"
          "         [--parts palm,index,...] [--format json|svg] [-o OUT]\n"
          "                 visible polygons of a pose, in view-space millimetres\n"
          "  mesh [--db hand.db] --pose POSE [-o pose.obj]\n"
          "                 the pose's full meshes as Wavefront OBJ in the same view space\n"
          "  serve [--db hand.db] [--listen 127.0.0.1:8080] [--threads N] [--web DIR]\n"
          "                 the HTTP service (GET /render, /model, /views, /healthz, /metrics)\n"
          "  healthcheck [--url http://127.0.0.1:8080/healthz] [--timeout SEC]\n"
          "                 exit 0 if the URL answers HTTP 200 in time (the container's check)\n"
          "  synth (--pose POSE | --random SEED) [--seed S] [--size 320] [--noise SIGMA]\n"
          "        [--blur SIGMA] [--jpeg QUALITY] [--no-clutter] [--roll DEG] [--orthographic]\n"
          "        [--distance MM] -o IMG.png|IMG.jpg\n"
          "                 a synthetic glove photograph; its ground truth as JSON on stdout\n"
          "  estimate [--db hand.db] [--k N] [--budget N] [--strategy vptree|greedy] IMAGE\n"
          "                 the pose of a glove photograph, as JSON (what POST /estimate answers)\n"
          "  bench estimate [--db hand.db] [--queries N] [--budgets 100,600] [--strategies ...]\n"
          "                 pose error against query time (on-grid recall, off-grid photos)\n"
          "  bench report [--out DIR] [--quick] [--db hand.db]\n"
          "                 error against run time: report.md and SVG plots\n"
          "  build [--out hand.db] [--views N] [--jobs N]\n"
          "                 build the component database (atomically replaces --out)\n"
          "  stats [--db hand.db]\n"
          "                 database figures beside the paper's\n",
          f);
}

/* What a command printed with stdio (stats, --help) is only known to be written once flushed:
 * a full disk or a closed descriptor must not exit 0. */
static int finish(int code) {
    errno = 0;
    if ((fflush(stdout) || ferror(stdout)) && !code) { /* a failed command has said why */
        fprintf(stderr, "handpose: cannot write to stdout%s%s\n", errno ? ": " : "",
                errno ? strerror(errno) : "");
        return 1;
    }
    return code;
}

static int dispatch(int argc, char **argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "render")) return hp_cmd_render(argc - 1, argv + 1);
    if (!strcmp(cmd, "mesh")) return hp_cmd_mesh(argc - 1, argv + 1);
    if (!strcmp(cmd, "serve")) return hp_cmd_serve(argc - 1, argv + 1);
    if (!strcmp(cmd, "estimate")) return hp_cmd_estimate(argc - 1, argv + 1);
    if (!strcmp(cmd, "synth")) return hp_cmd_synth(argc - 1, argv + 1);
    if (!strcmp(cmd, "build")) return hp_cmd_build(argc - 1, argv + 1);
    if (!strcmp(cmd, "stats")) return hp_cmd_stats(argc - 1, argv + 1);
    if (!strcmp(cmd, "healthcheck")) return hp_cmd_healthcheck(argc - 1, argv + 1);
    if (!strcmp(cmd, "bench")) return hp_cmd_bench(argc - 1, argv + 1);
    if (!strcmp(cmd, "help") || !strcmp(cmd, "--help") || !strcmp(cmd, "-h")) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "handpose: unknown command '%s'\n", cmd);
    usage(stderr);
    return 2;
}

int main(int argc, char **argv) {
    return finish(dispatch(argc, argv));
}
