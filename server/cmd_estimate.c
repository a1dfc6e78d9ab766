/*
 * cmd_estimate.c - `handpose estimate [--db hand.db] [--k N] [--budget N] [--strategy S]
 * [--vp-cache N] IMAGE`: the pose estimate of a glove photograph, printed as the JSON that
 * POST /estimate answers. Exit 0, 1 (internal failure) or 2 (bad input, no hand).
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "hp_estimate_image.h"

static const char usage[] =
    "usage: handpose estimate [--db hand.db] [--k N] [--budget N] [--strategy vptree|greedy]\n"
    "                         [--vp-cache N] IMAGE\n"
    "  --k         candidates reported (1..16, default 5)\n"
    "  --budget    most renders for the search (0 = exact, default 300)\n"
    "  --strategy  vptree (default) or greedy\n"
    "  --vp-cache  vantage-point features kept in memory (default 4096)\n";

#define MAX_IMAGE ((size_t)64 << 20)

int hp_cmd_estimate(int argc, char **argv) {
    const char *db = NULL, *image = NULL, *sk = NULL, *sbudget = NULL, *scache = NULL,
               *sstrategy = NULL;
    const hp_cli_opt opts[] = {{"--db", NULL, &db, NULL},
                               {"--k", NULL, &sk, NULL},
                               {"--budget", NULL, &sbudget, NULL},
                               {"--vp-cache", NULL, &scache, NULL},
                               {"--strategy", NULL, &sstrategy, NULL}};
    int prc = hp_cli_parse("estimate", argc, argv, opts, sizeof opts / sizeof *opts, usage, &image);
    if (prc) return prc == 1 ? 0 : 2;
    if (!db) db = "hand.db";
    uint64_t k = 5, budget = HP_ESTIMATE_DEFAULT_BUDGET, cache = HP_ESTIMATE_DEFAULT_CACHE;
    int strategy = sstrategy ? hp_strategy_parse(sstrategy) : HP_STRATEGY_VPTREE;
    if (strategy < 0) fprintf(stderr, "handpose estimate: --strategy wants vptree or greedy\n");
    if (strategy < 0 || (sk && hp_cli_uint("estimate", "--k", sk, 1, HP_ESTIMATE_RERANK, &k)) ||
        (sbudget && hp_cli_uint("estimate", "--budget", sbudget, 0, 100000000, &budget)) ||
        (scache && hp_cli_uint("estimate", "--vp-cache", scache, 0, 1u << 24, &cache))) {
        fputs(usage, stderr);
        return 2;
    }
    if (!image) {
        fputs(usage, stderr);
        return 2;
    }
    size_t len = 0;
    char err[512], code[64], *json = NULL;
    char *bytes = hp_cli_read_file(image, MAX_IMAGE, "an image", &len, err, sizeof err);
    if (!bytes) {
        fprintf(stderr, "handpose estimate: %s: %s\n", image, err);
        return 2;
    }
    int rc = 1;
    hp_estimator *e = NULL;
    hp_renderer *r = NULL;
    store *st = store_open(db, err, sizeof err);
    if (!st || hp_estimator_open(st, cache, &e, err, sizeof err)) {
        fprintf(stderr, "handpose estimate: %s\n", err);
        goto done;
    }
    if (!(r = hp_renderer_new())) {
        fprintf(stderr, "handpose estimate: out of memory\n");
        goto done;
    }
    hp_estimate_opts o = {strategy, (int)k, (uint32_t)budget, 0, 0};
    int status =
        hp_estimate_image_json(e, r, bytes, len, &o, 0, &json, code, sizeof code, err, sizeof err);
    if (status != 200) {
        fprintf(stderr, "handpose estimate: %s: %s\n", image, err);
        rc = status >= 500 ? 1 : 2;
        goto done;
    }
    printf("%s\n", json);
    rc = 0;
done:
    free(json);
    hp_renderer_free(r);
    hp_estimator_free(e);
    store_close(st);
    free(bytes);
    return rc;
}
