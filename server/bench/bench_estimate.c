/*
 * bench_estimate.c - `handpose bench estimate`: on-grid exact-search recall, then off-grid
 * photos for each strategy and budget (and the exact search's point), with query times and
 * renders, on one database. Prints markdown tables.
 */
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "hp_bench.h"

static const char usage[] =
    "usage: handpose bench estimate [--db hand.db] [--queries N] [--seed S]\n"
    "           [--budgets 100,300,600,2000] [--strategies vptree,greedy] [--exact-queries N]\n"
    "           [--exact-pool N] [--exact-offgrid N] [--vp-cache N] [--time-limit SEC]\n"
    "  --queries        off-grid synthetic photos (default 1000, seeds S, S+1, ...)\n"
    "  --exact-queries  on-grid queries for the exact search's recall (default 1000)\n"
    "  --exact-pool     coarse nearest the on-grid exact search finds and re-ranks (default 1)\n"
    "  --exact-offgrid  off-grid photos for the exact search's point (default 100)\n"
    "  --time-limit     seconds per configuration before it stops early (default 900)\n";

void hpb_print_ongrid(FILE *f, const hpb_ongrid *g, int wanted) {
    fprintf(f, "| on-grid queries | the pose | identical silhouette | recall | roll within 3 deg "
               "| median IoU on the query | median ms | p99 ms | median renders |\n"
               "|---|---|---|---|---|---|---|---|---|\n");
    fprintf(f, "| %d%s | %d | %d | %.1f%% | %d | %.4f | %.1f | %.1f | %.0f |\n", g->n,
            g->cut_short || g->n < wanted ? " (time limit)" : "", g->same, g->identical,
            100 * g->rate, g->roll_ok, g->iou_med, g->ms_med, g->ms_p99, g->renders_med);
}

void hpb_print_rows(FILE *f, const hpb_row *rows, int n) {
    fprintf(f, "| strategy | budget | photos | median view err (deg) | p90 view err | median roll "
               "err (deg) | thumb | index | middle | ring | pinky | all five | median IoU | "
               "median ms | p99 ms | search ms | median renders | p99 renders |\n");
    fprintf(f, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int i = 0; i < n; i++) {
        const hpb_row *r = &rows[i];
        char b[32];
        if (r->budget)
            snprintf(b, sizeof b, "%u", r->budget);
        else
            snprintf(b, sizeof b, "%s", r->strategy == HP_STRATEGY_VPTREE ? "exact" : "none");
        fprintf(f,
                "| %s | %s | %d%s | %.2f | %.2f | %.1f | %.0f%% | %.0f%% | %.0f%% | %.0f%% | "
                "%.0f%% | %.0f%% | %.3f | %.1f | %.1f | %.1f | %.0f | %.0f |\n",
                hp_strategy_name(r->strategy), b, r->n, r->cut_short ? " (time limit)" : "",
                r->view_med, r->view_p90, r->roll_med, 100 * r->finger[0], 100 * r->finger[1],
                100 * r->finger[2], 100 * r->finger[3], 100 * r->finger[4], 100 * r->all5,
                r->iou_med, r->ms_med, r->ms_p99, r->search_ms_med, r->renders_med, r->renders_p99);
    }
}

/* "vptree,greedy" into strategies (at most 2, each once, no empty item): 0 or -1. */
static int parse_strategies(const char *v, int *strategies, int *ns) {
    int n = 0;
    for (const char *t = v;; t++) {
        size_t len = strcspn(t, ",");
        char name[16];
        if (!len || len >= sizeof name || n == 2) return -1;
        memcpy(name, t, len);
        name[len] = 0;
        int s = hp_strategy_parse(name);
        if (s < 0 || (n == 1 && strategies[0] == s)) return -1;
        strategies[n++] = s;
        t += len;
        if (!*t) break;
    }
    *ns = n;
    return 0;
}

int hp_bench_estimate_main(int argc, char **argv) {
    const char *db = "hand.db";
    uint64_t nq = 1000, seed = 1, exact_q = 1000, exact_off = 100, pool = 1,
             cache = HP_ESTIMATE_DEFAULT_CACHE, limit = 900;
    uint32_t budgets[16] = {100, 300, 600, 2000};
    int nb = 4, strategies[2] = {HP_STRATEGY_VPTREE, HP_STRATEGY_GREEDY}, ns = 2;
    const char *sdb = NULL, *snq = NULL, *sseed = NULL, *sexq = NULL, *spool = NULL, *soff = NULL,
               *scache = NULL, *slimit = NULL, *sbudgets = NULL, *sstrat = NULL;
    const hp_cli_opt opts[] = {
        {"--db", NULL, &sdb, NULL},           {"--queries", NULL, &snq, NULL},
        {"--seed", NULL, &sseed, NULL},       {"--exact-queries", NULL, &sexq, NULL},
        {"--exact-pool", NULL, &spool, NULL}, {"--exact-offgrid", NULL, &soff, NULL},
        {"--vp-cache", NULL, &scache, NULL},  {"--time-limit", NULL, &slimit, NULL},
        {"--budgets", NULL, &sbudgets, NULL}, {"--strategies", NULL, &sstrat, NULL}};
    const char *cmd = "bench estimate";
    int prc = hp_cli_parse(cmd, argc, argv, opts, sizeof opts / sizeof *opts, usage, NULL);
    if (prc) return prc == 1 ? 0 : 2;
    if (sdb) db = sdb;
    int bad = (snq && hp_cli_uint(cmd, "--queries", snq, 0, 1000000, &nq)) ||
              (sseed && hp_cli_uint(cmd, "--seed", sseed, 0, 1ul << 62, &seed)) ||
              (sexq && hp_cli_uint(cmd, "--exact-queries", sexq, 0, 1000000, &exact_q)) ||
              (spool && hp_cli_uint(cmd, "--exact-pool", spool, 1, HP_ESTIMATE_RERANK, &pool)) ||
              (soff && hp_cli_uint(cmd, "--exact-offgrid", soff, 0, 1000000, &exact_off)) ||
              (scache && hp_cli_uint(cmd, "--vp-cache", scache, 0, 1ul << 24, &cache)) ||
              (slimit && hp_cli_uint(cmd, "--time-limit", slimit, 0, 1ul << 30, &limit));
    if (!bad && sbudgets && (nb = hpb_parse_list(sbudgets, budgets, 16)) < 0) {
        fprintf(stderr, "handpose bench estimate: --budgets wants distinct numbers like 100,600\n");
        bad = 1;
    }
    if (!bad && sstrat && parse_strategies(sstrat, strategies, &ns)) {
        fprintf(stderr, "handpose bench estimate: --strategies wants vptree, greedy or both, "
                        "each once: vptree,greedy\n");
        bad = 1;
    }
    if (bad) {
        fputs(usage, stderr);
        return 2;
    }
    char err[512];
    int rc = 1;
    hp_estimator *e = NULL;
    hpb_queryset qs = {0};
    hpb_row *rows = calloc((size_t)(2 * nb + 1), sizeof *rows);
    uint8_t *blob = NULL;
    size_t blen = 0;
    double t0 = hpb_now();
    long rss0 = hpb_rss_kb();
    store *st = store_open(db, err, sizeof err);
    if (!rows || !st || hp_estimator_open(st, cache, &e, err, sizeof err)) goto fail;
    double t_open = hpb_now() - t0;
    if (store_index(st, HP_VPTREE_NAME, &blob, &blen, err, sizeof err) && hp_estimator_tree(e))
        goto fail;
    store_close(st);
    st = NULL;
    struct stat sb;
    long long fbytes = stat(db, &sb) == 0 ? (long long)sb.st_size : -1;
    const hp_vptree *tree = hp_estimator_tree(e);
    printf("# handpose bench estimate\n\ndatabase %s: %lld bytes, %d views, %u valid finger "
           "combinations; vantage-point tree over %u poses, %zu bytes (structure only), %zu "
           "vantage features cached; open %.2f s, resident %ld MB\n\n",
           db, fbytes, hp_complib_nviews(hp_estimator_lib(e)), hp_estimator_poses(e)->ncodes,
           hp_vptree_size(tree), blen, hp_vptree_cached(tree), t_open,
           (hpb_rss_kb() - rss0) / 1024);
    fflush(stdout);
    if (tree && exact_q) {
        hpb_ongrid g;
        if (hpb_run_ongrid(e, (int)exact_q, (int)pool, seed * 7919 + 17, (double)limit, &g, err,
                           sizeof err))
            goto fail;
        printf("## On-grid queries, exact search (budget 0, %d coarse nearest, refined)\n\n",
               (int)pool);
        hpb_print_ongrid(stdout, &g, (int)exact_q);
        printf("\n");
        fflush(stdout);
    }
    if (hpb_queries_make((int)(nq > exact_off ? nq : exact_off), seed, NULL, 0, 0, &qs, err,
                         sizeof err))
        goto fail;
    int nrows = 0;
    for (int s = 0; nq && s < ns; s++) {
        if (strategies[s] == HP_STRATEGY_VPTREE && !tree) continue;
        for (int b = 0; b < nb; b++) {
            if (!budgets[b] && strategies[s] == HP_STRATEGY_VPTREE) continue;
            hpb_queryset sub = {qs.q, (int)nq};
            if (hpb_run_offgrid(e, &sub, strategies[s], budgets[b], (double)limit, &rows[nrows],
                                err, sizeof err))
                goto fail;
            fprintf(stderr, "bench estimate: %s budget %u done\n", hp_strategy_name(strategies[s]),
                    budgets[b]);
            nrows++;
        }
    }
    if (tree && exact_off) {
        hpb_queryset sub = {qs.q, (int)exact_off};
        if (hpb_run_offgrid(e, &sub, HP_STRATEGY_VPTREE, 0, (double)limit, &rows[nrows], err,
                            sizeof err))
            goto fail;
        nrows++;
    }
    /* --queries 0 --exact-offgrid 0: the on-grid section alone, no table of empty rows */
    if (nrows) {
        printf("## Off-grid synthetic photos (seeds %" PRIu64 "..%" PRIu64
               "; 320 px, clutter, blur 0.7, noise 3)\n\n",
               seed, seed + (nq > exact_off ? nq : exact_off) - 1);
        hpb_print_rows(stdout, rows, nrows);
    }
    int nv = hp_complib_nviews(hp_estimator_lib(e));
    double radius = NAN;
    hp_view *vw = malloc((size_t)nv * sizeof *vw);
    if (!vw || hp_views_generate(nv, vw, &radius)) radius = NAN;
    free(vw);
    if (nrows)
        printf(
            "\nview error: angle between the answer view's direction and the true direction "
            "(covering radius of the %d views: %.2f deg); fingers: answer setting == the truth's "
            "nearest setting; IoU: the answer placed by its overlay on the photo against the "
            "drawn silhouette; ms: segmentation + search + re-ranking + refinement, one thread; "
            "the exact point: the exact coarse nearest, then refined.\n",
            nv, radius);
    for (int i = 0; i < nrows; i++)
        if (rows[i].strategy == HP_STRATEGY_VPTREE &&
            rows[i].budget == HP_ESTIMATE_DEFAULT_BUDGET && rows[i].n)
            printf("\nGoal with the defaults (vptree, budget %u): median query %.1f ms (goal <= "
                   "100: %s), median view error %.2f deg (goal <= %.2f: %s).\n",
                   rows[i].budget, rows[i].ms_med, rows[i].ms_med <= 100 ? "met" : "not met",
                   rows[i].view_med, radius, rows[i].view_med <= radius ? "met" : "not met");
    printf("\nTotal run %.1f s.\n", hpb_now() - t0);
    rc = 0;
    goto done;
fail:
    fprintf(stderr, "handpose bench estimate: %s\n", err);
done:
    free(blob);
    free(rows);
    hpb_queries_free(&qs);
    hp_estimator_free(e);
    store_close(st);
    return rc;
}
