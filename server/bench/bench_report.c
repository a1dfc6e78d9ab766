/*
 * bench_report.c - `handpose bench report [--out DIR] [--quick] [--tiny] [--db hand.db]`: the
 * four sections of the error-against-run-time report measured in one run, written as
 * DIR/report.md and DIR/<name>.svg. Without --db it builds its databases into DIR first (--quick
 * and
 * --tiny: small ones; otherwise the full default database, which takes long).
 */
#include <errno.h>
#include <stdarg.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <time.h>

#include "cli.h"
#include "hp_bench.h"
#include "hp_index.h"
#include "hp_svgplot.h"

typedef struct plan {
    int views, index_views;
    uint32_t index_stride;
    int ongrid, queries, exact_off, raster_poses, raster_reps, stored_views, tree_queries, families;
    int stored_queries; /* photos for the stored-feature baseline (its exact search by rendering
                         * over every pose of the stored views takes seconds per photo) */
    uint32_t budgets[8];
    int nbudgets;
    size_t caches[6];
    int ncaches;
    int scale_views[6];
    uint32_t scale_stride[6];
    int nscale;
    double limit; /* seconds per off-grid configuration */
} plan;

static const plan full_plan = {.views = 130,
                               .index_stride = 1,
                               .ongrid = 200,
                               .queries = 1000,
                               .exact_off = 100,
                               .raster_poses = 40,
                               .raster_reps = 7,
                               .stored_views = 8,
                               .stored_queries = 100,
                               .tree_queries = 100,
                               .families = 10,
                               .budgets = {100, 300, 600, 2000},
                               .nbudgets = 4,
                               .caches = {0, 1024, 4096, 16384, 65536},
                               .ncaches = 5,
                               .scale_views = {1, 1, 2, 4, 8, 16},
                               .scale_stride = {16, 1, 1, 1, 1, 1},
                               .nscale = 6,
                               .limit = 900};
static const plan quick_plan = {.views = 16,
                                .index_stride = 8,
                                .ongrid = 30,
                                .queries = 40,
                                .exact_off = 10,
                                .raster_poses = 6,
                                .raster_reps = 3,
                                .stored_views = 2,
                                .stored_queries = 40,
                                .tree_queries = 30,
                                .families = 8,
                                .budgets = {100, 300, 600},
                                .nbudgets = 3,
                                .caches = {0, 1024, 4096},
                                .ncaches = 3,
                                .scale_views = {1, 1, 2, 4},
                                .scale_stride = {16, 4, 2, 2},
                                .nscale = 4,
                                .limit = 90};
static const plan tiny_plan = {.views = 8,
                               .index_stride = 32,
                               .ongrid = 8,
                               .queries = 12,
                               .exact_off = 6,
                               .raster_poses = 2,
                               .raster_reps = 2,
                               .stored_views = 1,
                               .stored_queries = 12,
                               .tree_queries = 10,
                               .families = 6,
                               .budgets = {100, 600},
                               .nbudgets = 2,
                               .caches = {0, 256},
                               .ncaches = 2,
                               .scale_views = {1, 1, 2},
                               .scale_stride = {64, 16, 16},
                               .nscale = 3,
                               .limit = 60};

typedef struct sbuf {
    char *d;
    size_t n, cap;
} sbuf;

static void out(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void out(sbuf *b, const char *fmt, ...) {
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(b->d ? b->d + b->n : NULL, b->d ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) return;
        if (b->d && (size_t)k < b->cap - b->n) {
            b->n += (size_t)k;
            return;
        }
        size_t nc = (b->cap + (size_t)k + 1) * 2;
        char *nd = realloc(b->d, nc);
        if (!nd) return;
        b->d = nd, b->cap = nc;
    }
}

/* Appends a FILE-printed table (hpb_print_*) to the buffer. */
static void out_file(sbuf *b, FILE *f) {
    long n = ftell(f);
    if (n <= 0) return;
    rewind(f);
    char *t = malloc((size_t)n + 1);
    if (t && fread(t, 1, (size_t)n, f) == (size_t)n) {
        t[n] = 0;
        out(b, "%s", t);
    }
    free(t);
    fclose(f);
}

static int write_plot(const char *dir, const char *name, hp_svgplot *p, sbuf *md,
                      const char *caption) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    char *svg = hp_svgplot_render(p);
    int rc = svg ? hp_cli_write_file(path, svg, strlen(svg)) : -1;
    if (!svg) fprintf(stderr, "handpose bench report: plot %s has no points\n", name);
    free(svg);
    hp_svgplot_free(p);
    if (!rc) out(md, "\n![%s](%s)\n", caption, name);
    return rc;
}

static void machine(sbuf *md) {
    char model[256] = "unknown", line[512];
    long mem_kb = 0;
    int cpus = 0;
    FILE *f = fopen("/proc/cpuinfo", "r");
    while (f && fgets(line, sizeof line, f)) {
        if (!strncmp(line, "model name", 10) && strchr(line, ':')) {
            snprintf(model, sizeof model, "%s", strchr(line, ':') + 2);
            model[strcspn(model, "\n")] = 0;
        }
        cpus += !strncmp(line, "processor", 9);
    }
    if (f) fclose(f);
    f = fopen("/proc/meminfo", "r");
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "MemTotal:", 9)) mem_kb = strtol(line + 9, NULL, 10);
    if (f) fclose(f);
    struct utsname u;
    uname(&u);
    time_t now = time(NULL);
    char date[64];
    strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", gmtime(&now));
    out(md, "Machine: %s, %d logical CPUs, %.1f GiB RAM, %s %s %s. Date: %s.\n", model, cpus,
        mem_kb / 1048576.0, u.sysname, u.release, u.machine, date);
}

static long long file_bytes(const char *path) {
    struct stat sb;
    return stat(path, &sb) == 0 ? (long long)sb.st_size : -1;
}

static int build_db(const char *path, const plan *pl, char *err, size_t errlen) {
    if (file_bytes(path) > 0) return 0;
    hp_index_ctx ctx = {
        .opts = {.nviews = pl->index_views, .stride = pl->index_stride, .threads = 2, .seed = 1}};
    store_index_hook hook = hp_index_hook(&ctx);
    fprintf(stderr, "bench report: building %s (%d views)\n", path, pl->views);
    return store_build_indexed(path, pl->views, 2, NULL, NULL, &hook, NULL, err, errlen);
}

static const char usage[] =
    "usage: handpose bench report [--out DIR] [--quick | --tiny] [--db hand.db]\n"
    "  --out    folder for report.md and the SVG plots (default bench-report)\n"
    "  --quick  smaller samples and databases (under 10 minutes)\n"
    "  --tiny   the smallest run that still fills every table (CI under sanitizers)\n"
    "  --db     an existing database with its tree (default: built into --out)\n";

static const char *strat(int s) {
    return hp_strategy_name(s);
}

int hp_bench_report_main(int argc, char **argv) {
    const char *dir = NULL, *db = NULL, *mode = "full";
    int quick = 0, tiny = 0;
    const hp_cli_opt opts[] = {{"--quick", NULL, NULL, &quick},
                               {"--tiny", NULL, NULL, &tiny},
                               {"--out", NULL, &dir, NULL},
                               {"--db", NULL, &db, NULL}};
    int prc =
        hp_cli_parse("bench report", argc, argv, opts, sizeof opts / sizeof *opts, usage, NULL);
    if (prc) return prc == 1 ? 0 : 2;
    if (quick && tiny) {
        fprintf(stderr, "handpose bench report: give --quick or --tiny, not both\n%s", usage);
        return 2;
    }
    const plan *pl = quick ? &quick_plan : tiny ? &tiny_plan : &full_plan;
    if (quick || tiny) mode = quick ? "quick" : "tiny";
    if (!dir) dir = "bench-report";
    double t_start = hpb_now();
    char err[1024], dbpath[4096];
    struct stat dst;
    int bad_dir = (mkdir(dir, 0755) && errno != EEXIST) || stat(dir, &dst);
    if (!bad_dir && !S_ISDIR(dst.st_mode)) bad_dir = 1, errno = ENOTDIR;
    if (bad_dir) { /* a file in the way would otherwise fail only when the report is written */
        fprintf(stderr, "handpose bench report: %s: %s\n", dir, strerror(errno));
        return 1;
    }
    if (!db) {
        snprintf(dbpath, sizeof dbpath, "%s/%s.db", dir, mode);
        if (build_db(dbpath, pl, err, sizeof err)) {
            fprintf(stderr, "handpose bench report: %s\n", err);
            return 1;
        }
        db = dbpath;
    }
    int rc = 1, nviews = 0;
    sbuf md = {0};
    hp_estimator *e = NULL;
    hpb_queryset qs = {0}, qsub = {0};
    hp_view *views = NULL;
    hpb_row rows[24];
    int nrows = 0;
    double t_build = hpb_now() - t_start;
    long rss0 = hpb_rss_kb();
    double t0 = hpb_now();
    store *st = store_open(db, err, sizeof err);
    if (!st || hp_estimator_open(st, HP_ESTIMATE_DEFAULT_CACHE, &e, err, sizeof err)) goto fail;
    double t_open = hpb_now() - t0;
    long rss_open = hpb_rss_kb() - rss0;
    uint8_t *tblob = NULL;
    size_t tree_bytes = 0;
    if (store_index(st, HP_VPTREE_NAME, &tblob, &tree_bytes, err, sizeof err)) goto fail;
    uint32_t tree_views = 0, tree_stride = 0; /* header words 6 and 7 (hp_vptree.h) */
    if (tree_bytes >= 32)
        for (int k = 0; k < 4; k++)
            tree_views |= (uint32_t)tblob[24 + k] << 8 * k,
                tree_stride |= (uint32_t)tblob[28 + k] << 8 * k;
    free(tblob);
    store_close(st);
    st = NULL;
    const hp_complib *lib = hp_estimator_lib(e);
    const hp_poseset *ps = hp_estimator_poses(e);
    const hp_vptree *tree = hp_estimator_tree(e);
    nviews = hp_complib_nviews(lib);
    if (!tree) {
        snprintf(err, sizeof err, "%.900s has no vantage-point tree", db);
        goto fail;
    }
    if (!(views = malloc((size_t)nviews * sizeof *views)) ||
        hp_views_generate(nviews, views, NULL)) {
        snprintf(err, sizeof err, "views");
        goto fail;
    }
    for (int v = 0; v < nviews; v++)
        if (hpb_angle_deg(views[v].dir, hp_estimator_direction(e, v)) > 1e-6) {
            snprintf(err, sizeof err, "view %d of %.900s differs from the generated views", v, db);
            goto fail;
        }
    uint64_t full_poses = (uint64_t)HP_VIEWS_COUNT * ps->ncodes;
    out(&md, "# handpose: error against run time\n\n");
    machine(&md);
    out(&md,
        "\nMode: %s. Database `%s`: %lld bytes, %d views, %u valid finger combinations, "
        "vantage-point tree over %u poses (full pose set: %llu).\n",
        mode, db, file_bytes(db), nviews, ps->ncodes, hp_vptree_size(tree),
        (unsigned long long)full_poses);

    /* ---- 1 ---- */
    fprintf(stderr, "bench report: section 1\n");
    hpb_raster ra;
    if (hpb_run_raster(lib, ps, pl->raster_poses, HPB_RASTER_SIZES, pl->raster_reps, 77, &ra, err,
                       sizeof err))
        goto fail;
    out(&md,
        "\n## 1. Renderer accuracy against run time\n\n%d random valid poses, medians of %d "
        "runs each. Error: share of the exact polygons' area that the z-buffer image of the "
        "full meshes labels wrongly (exact per-pixel coverage of the polygons; coverage sums "
        "agree with the polygons' shoelace area to %.1e).\n\n",
        ra.nposes, ra.reps, ra.area_check);
    out(&md, "| method | time per pose (us) | median error | worst error |\n|---|---|---|---|\n");
    out(&md, "| object-space renderer (exact polygons) | %.1f | 0 | 0 |\n", ra.exact_us);
    for (int s = 0; s < ra.nsizes; s++)
        out(&md, "| z-buffer %d x %d px | %.1f | %.3f%% | %.3f%% |\n", ra.side[s], ra.side[s],
            ra.zbuf_us[s], 100 * ra.err_med[s], 100 * ra.err_max[s]);
    out(&md,
        "\nExact polygons to the query's grids: 32 x 32 feature %.1f us, 96 x 96 re-ranking "
        "grid %.1f us, %d x %d label image %.1f us (medians per pose).\n",
        ra.coarse_us, ra.fine_us, HPB_QUERY_SIDE, HPB_QUERY_SIDE, ra.fill_us);
    hp_svgplot *p = hp_svgplot_new("Renderer: error against time per pose", "time per pose (us)",
                                   "wrongly labelled area (%)", 1, 1);
    int sz = hp_svgplot_series(p, "z-buffer, full meshes", 1);
    int sx = hp_svgplot_series(p, "object-space (exact, 0 error)", 0);
    for (int s = 0; s < ra.nsizes; s++) {
        char l[32];
        snprintf(l, sizeof l, "%d px", ra.side[s]);
        hp_svgplot_point(p, sz, ra.zbuf_us[s], 100 * ra.err_med[s], l);
    }
    hp_svgplot_point(p, sx, ra.exact_us, 0, "exact: 0 error");
    if (write_plot(dir, "renderer_error_time.svg", p, &md, "renderer error against time"))
        goto fail;

    /* ---- 2 ---- */
    fprintf(stderr, "bench report: section 2\n");
    int nq = pl->queries > pl->exact_off ? pl->queries : pl->exact_off;
    if (hpb_queries_make(nq, 1, NULL, 0, 0, &qs, err, sizeof err)) goto fail;
    for (int s = 0; s < 2; s++)
        for (int b = 0; b < pl->nbudgets; b++) {
            hpb_queryset sub = {qs.q, pl->queries};
            if (hpb_run_offgrid(e, &sub, s, pl->budgets[b], pl->limit, &rows[nrows], err,
                                sizeof err))
                goto fail;
            nrows++;
        }
    hpb_queryset sub = {qs.q, pl->exact_off};
    if (hpb_run_offgrid(e, &sub, HP_STRATEGY_VPTREE, 0, pl->limit, &rows[nrows], err, sizeof err))
        goto fail;
    nrows++;
    out(&md,
        "\n## 2. Pose error against query time\n\nOff-grid synthetic photos (seeds 1..%d, "
        "%d px, clutter, blur 0.7, noise 3), segmented like uploads; vantage cache %d "
        "entries. The exact search's point (the exact coarse nearest, then refined) uses the "
        "first %d photos. View error: angle "
        "between the answer view's direction and the true one; fingers: the answer's "
        "setting is the truth's nearest; IoU: the answer placed by its overlay on the "
        "photo against the drawn silhouette; time: segmentation + search + re-ranking + "
        "refinement on one thread; renders: all three.\n\n",
        nq, HPB_QUERY_SIDE, HP_ESTIMATE_DEFAULT_CACHE, pl->exact_off);
    FILE *tf = tmpfile();
    if (!tf) goto fail;
    hpb_print_rows(tf, rows, nrows);
    out_file(&md, tf);
    hpb_ongrid og;
    if (hpb_run_ongrid(e, pl->ongrid, 1, 7919 + 17, pl->limit, &og, err, sizeof err)) goto fail;
    out(&md,
        "\nOn-grid queries (database poses rendered exactly at a random roll, painted into "
        "%d px label images), exact search for the coarse nearest, then refined: the pose or "
        "one with an identical silhouette; IoU of the answer placed on the query itself (a "
        "check of the placement).\n\n",
        HPB_QUERY_SIDE);
    if (!(tf = tmpfile())) goto fail;
    hpb_print_ongrid(tf, &og, pl->ongrid);
    out_file(&md, tf);
    static const char *what[3] = {"median view error (deg)", "all five fingers right (%)",
                                  "median silhouette IoU"};
    static const char *files[3] = {"pose_view_error.svg", "pose_fingers.svg", "pose_iou.svg"};
    for (int k = 0; k < 3; k++) {
        p = hp_svgplot_new("Pose error against query time", "median query time (ms)", what[k], 1,
                           0);
        int se[3] = {hp_svgplot_series(p, "vptree, budgets", 1),
                     hp_svgplot_series(p, "greedy, budgets", 1),
                     hp_svgplot_series(p, "vptree exact", 0)};
        for (int i = 0; i < nrows; i++) {
            const hpb_row *r = &rows[i];
            double y = k == 0 ? r->view_med : k == 1 ? 100 * r->all5 : r->iou_med;
            char l[32];
            snprintf(l, sizeof l, r->budget ? "%u" : "exact", r->budget);
            hp_svgplot_point(p, r->budget ? se[r->strategy] : se[2], r->ms_med, y, l);
        }
        if (write_plot(dir, files[k], p, &md, what[k])) goto fail;
    }

    /* ---- 3 ---- */
    fprintf(stderr, "bench report: section 3\n");
    out(&md,
        "\n## 3. Space against time\n\n(a, b) This system: the database holds boundary "
        "curves only; the vantage-point tree stores structure only; the cache keeps the "
        "features of the top vantage points. Resident memory is the growth of this "
        "process while the estimator opens. Queries: the first %d photos of section 2, "
        "vptree, budget %d.\n\n",
        pl->queries, HP_ESTIMATE_DEFAULT_BUDGET);
    out(&md, "| configuration | database bytes | resident MB | open s | median ms | median "
             "view err (deg) | all five | median renders |\n|---|---|---|---|---|---|---|---|\n");
    p = hp_svgplot_new("Space against query time", "memory (MB)", "median query time (ms)", 1, 1);
    int s_this = hp_svgplot_series(p, "this system: cache size", 1);
    int s_stored = hp_svgplot_series(p, "stored features", 0);
    for (int c = 0; c < pl->ncaches; c++) {
        hp_estimator *ec = NULL;
        long r0 = hpb_rss_kb();
        double o0 = hpb_now();
        st = store_open(db, err, sizeof err);
        if (!st || hp_estimator_open(st, pl->caches[c], &ec, err, sizeof err)) goto fail;
        double topen = hpb_now() - o0;
        long rmb = (hpb_rss_kb() - r0) / 1024;
        store_close(st);
        st = NULL;
        hpb_row r;
        hpb_queryset s3 = {qs.q, pl->queries};
        int erc = hpb_run_offgrid(ec, &s3, HP_STRATEGY_VPTREE, HP_ESTIMATE_DEFAULT_BUDGET,
                                  pl->limit, &r, err, sizeof err);
        size_t cached = hp_vptree_cached(hp_estimator_tree(ec));
        hp_estimator_free(ec);
        if (erc) goto fail;
        out(&md, "| %s, cache %zu features | %lld | %ld | %.2f | %.1f | %.2f | %.0f%% | %.0f |\n",
            pl->caches[c] ? "(b) curves + vantage cache" : "(a) curves only", cached,
            file_bytes(db), rmb, topen, r.ms_med, r.view_med, 100 * r.all5, r.renders_med);
        char l[48];
        snprintf(l, sizeof l, "cache %zu", cached);
        hp_svgplot_point(p, s_this, rmb > 0 ? (double)rmb : 0.5, r.ms_med, l);
    }
    if (hpb_queries_make(pl->stored_queries, 100001, views, nviews, pl->stored_views, &qsub, err,
                         sizeof err))
        goto fail;
    hpb_stored sb;
    if (hpb_run_stored(lib, ps, pl->stored_views, full_poses, &qsub, HP_ESTIMATE_DEFAULT_BUDGET,
                       &sb, err, sizeof err))
        goto fail;
    out(&md,
        "\n(c) A stored-feature baseline of the conventional kind: every pose of views "
        "0..%d (%llu poses) rendered once (%.1f s) and its %d-byte feature kept in memory "
        "(%llu bytes, resident growth %ld MB), searched by brute force and by a "
        "vantage-point tree over the same poses (built in %.1f s, %llu bytes), beside this "
        "system searching the same tree by rendering. %d photos whose nearest view is "
        "among those views (seeds from 100001); the coarse nearest pose, no re-ranking.\n\n",
        pl->stored_views - 1, (unsigned long long)sb.nposes, sb.render_s, (int)sizeof(hp_feature),
        (unsigned long long)sb.feature_bytes, sb.rss_kb / 1024, sb.tree_build_s,
        (unsigned long long)sb.tree_bytes, sb.nq);
    out(&md, "| search | memory for the poses | median ms | median view err (deg) | same "
             "distance as brute force | median renders |\n|---|---|---|---|---|---|\n");
    const hpb_method *mt[4] = {&sb.brute, &sb.tree, &sb.curves_exact, &sb.curves_budget};
    static const char *mname[4] = {"stored features, brute force", "stored features, VP-tree",
                                   "curves, same VP-tree, exact", "curves, same VP-tree, budget"};
    for (int k = 0; k < 4; k++) {
        double mb = k < 2 ? (double)(sb.feature_bytes + (k ? sb.tree_bytes : 0)) / 1048576
                          : (double)sb.tree_bytes / 1048576;
        char bl[24] = "";
        if (k == 3) snprintf(bl, sizeof bl, " %u", sb.budget);
        out(&md, "| %s%s | %.1f MB%s | %.2f | %.2f | %d/%d | %.0f |\n", mname[k], bl, mb,
            k < 2 ? "" : " (tree) + the database", mt[k]->ms_med, mt[k]->view_med, mt[k]->agree,
            sb.nq, k >= 2 ? mt[k]->renders_med : 0.0);
        if (k < 2)
            hp_svgplot_point(p, s_stored, mb, mt[k]->ms_med, k ? "stored, tree" : "stored, brute");
    }
    out(&md,
        "\nExtrapolated to the full pose set (%llu poses): stored features %.0f MB "
        "(%llu bytes), against the paper's stored-feature baseline of 477 MB and this "
        "database's %.1f MB of curves plus the tree.\n",
        (unsigned long long)sb.full_poses, sb.full_bytes / 1048576.0,
        (unsigned long long)sb.full_bytes, file_bytes(db) / 1048576.0);
    if (write_plot(dir, "space_time.svg", p, &md, "space against time")) goto fail;

    /* ---- 4 ---- */
    fprintf(stderr, "bench report: section 4\n");
    hpb_family fam[10];
    if (hpb_run_family(pl->families, pl != &full_plan, fam, err, sizeof err)) goto fail;
    out(&md, "\n## 4. Scaling\n\nObject-space render time over the render benchmark's scene "
             "family (tests/bench/scenegen.h; the first row is the size of one hand pose).\n\n"
             "| curves n | segments | crossings k | runs | median us | p99 us | ns per (n+k) "
             "log2 n |\n|---|---|---|---|---|---|---|\n");
    p = hp_svgplot_new("Render time against scene size", "curves + crossings (n + k)",
                       "median render time (us)", 1, 1);
    int sf = hp_svgplot_series(p, "scene family", 0);
    for (int i = 0; i < pl->families; i++) {
        double nk = (double)fam[i].curves + fam[i].crossings;
        out(&md, "| %u | %u | %u | %d | %.1f | %.1f | %.2f |\n", fam[i].curves, fam[i].segments,
            fam[i].crossings, fam[i].runs, fam[i].med_us, fam[i].p99_us,
            fam[i].med_us * 1e3 / (nk * log2(fam[i].curves > 2 ? fam[i].curves : 2)));
        hp_svgplot_point(p, sf, nk, fam[i].med_us, NULL);
    }
    if (write_plot(dir, "render_scaling.svg", p, &md, "render scaling")) goto fail;
    out(&md,
        "\nVantage-point tree build (rendering every pose's feature on 2 threads, then "
        "the tree) and on-grid query time (%d queries, medians) against the number of "
        "poses; the last row is the database's own tree (built by `handpose build`, not "
        "rebuilt here).\n\n| views | stride | poses | render s | tree s | tree bytes | exact "
        "ms | exact renders | budget %d ms |\n|---|---|---|---|---|---|---|---|---|\n",
        pl->tree_queries, HP_ESTIMATE_DEFAULT_BUDGET);
    hp_svgplot *pb = hp_svgplot_new("Tree build and query time against poses", "poses",
                                    "seconds (build) / milliseconds (query)", 1, 1);
    int sbld = hp_svgplot_series(pb, "build, s", 1),
        sqx = hp_svgplot_series(pb, "exact query, ms", 1);
    char sqname[48];
    snprintf(sqname, sizeof sqname, "budget %u query, ms", HP_ESTIMATE_DEFAULT_BUDGET);
    int sqb = hp_svgplot_series(pb, sqname, 1);
    for (int i = 0; i <= pl->nscale; i++) {
        hpb_scale sc;
        if (i < pl->nscale) {
            if (hpb_run_scale(lib, ps, pl->scale_views[i], pl->scale_stride[i], pl->tree_queries,
                              HP_ESTIMATE_DEFAULT_BUDGET, &sc, err, sizeof err))
                goto fail;
            out(&md, "| %d | %u | %llu | %.1f | %.1f | %llu | %.2f | %.0f | %.2f |\n", sc.views,
                sc.stride, (unsigned long long)sc.nposes, sc.render_s, sc.tree_s,
                (unsigned long long)sc.blob_bytes, sc.exact_ms, sc.exact_renders, sc.budget_ms);
            hp_svgplot_point(pb, sbld, (double)sc.nposes, sc.render_s + sc.tree_s, NULL);
        } else {
            memset(&sc, 0, sizeof sc);
            if (hpb_time_tree(tree, lib, pl->tree_queries, HP_ESTIMATE_DEFAULT_BUDGET, &sc, err,
                              sizeof err))
                goto fail;
            out(&md,
                "| %u (database's own) | %u | %llu | not rebuilt | not rebuilt | %zu | %.2f | "
                "%.0f | %.2f |\n",
                tree_views, tree_stride, (unsigned long long)sc.nposes, tree_bytes, sc.exact_ms,
                sc.exact_renders, sc.budget_ms);
        }
        hp_svgplot_point(pb, sqx, (double)sc.nposes, sc.exact_ms, NULL);
        hp_svgplot_point(pb, sqb, (double)sc.nposes, sc.budget_ms, NULL);
    }
    if (write_plot(dir, "tree_scaling.svg", pb, &md, "tree scaling")) goto fail;

    out(&md,
        "\nDatabase build into the report folder: %.1f s; estimator open: %.2f s (resident "
        "growth %ld MB). This report took %.1f s in all (`handpose bench report%s`).\n",
        t_build, t_open, rss_open / 1024, hpb_now() - t_start,
        pl == &quick_plan  ? " --quick"
        : pl == &tiny_plan ? " --tiny"
                           : "");
    (void)strat;
    char path[4096];
    snprintf(path, sizeof path, "%s/report.md", dir);
    if (!md.d || hp_cli_write_file(path, md.d, md.n)) goto fail;
    fprintf(stderr, "bench report: wrote %s (%.1f s)\n", path, hpb_now() - t_start);
    rc = 0;
    goto done;
fail:
    fprintf(stderr, "handpose bench report: %s\n", err);
done:
    free(md.d);
    free(views);
    hpb_queries_free(&qs);
    hpb_queries_free(&qsub);
    hp_estimator_free(e);
    store_close(st);
    return rc;
}
