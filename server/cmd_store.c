/* cmd_store.c - `handpose build` and `handpose stats` (store_cli.h). Errors go to stderr. */
#include <errno.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "hp_build.h"
#include "hp_hand.h"
#include "hp_index.h"
#include "store.h"
#include "store_cli.h"
#include "cli.h"

static const char build_usage[] =
    "usage: handpose build [--out hand.db] [--views N] [--jobs N] [--index-views N]\n"
    "                      [--index-stride K] [--no-index]\n"
    "  --out           database to write (default hand.db; replaced atomically)\n"
    "  --views         number of view directions (default 130, 4..10000)\n"
    "  --jobs          threads (default: the number of cores)\n"
    "  --index-views   the vantage-point tree covers views [0, N) (default: all)\n"
    "  --index-stride  ... and every K-th valid finger combination (default 1: all)\n"
    "  --no-index      build no tree (queries then use the greedy strategy only)\n";

static void progress(void *ctx, int done, int total) {
    (void)ctx;
    fprintf(stderr, "\rbuild: view %d/%d", done, total);
    if (done == total) fputc('\n', stderr);
    fflush(stderr);
}

static void index_progress(void *ctx, uint64_t done, uint64_t total) {
    (void)ctx;
    fprintf(stderr, "\rindex: pose %llu/%llu", (unsigned long long)done, (unsigned long long)total);
    if (done == total) fputc('\n', stderr);
    fflush(stderr);
}

/* An option's integer value, or its default when not given. 0 or -1 (message printed). */
static int int_opt(const char *cmd, const char *name, const char *v, int lo, int hi, int *out) {
    uint64_t x;
    if (!v) return 0;
    if (hp_cli_uint(cmd, name, v, (uint64_t)lo, (uint64_t)hi, &x)) return -1;
    *out = (int)x;
    return 0;
}

/* A build stopped by a signal removes its temporary files and lock, then ends as the signal
 * would have ended it (its exit status tells the shell so). */
static void on_stop(int sig) {
    store_build_abandon();
    signal(sig, SIG_DFL);
    raise(sig); /* delivered when the handler returns */
}

static void catch_stops(void) {
    static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++) {
        struct sigaction sa, old;
        if (sigaction(sigs[i], NULL, &old) || old.sa_handler == SIG_IGN)
            continue; /* ignored (nohup, a background job's SIGINT) stays ignored */
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_stop;
        sigemptyset(&sa.sa_mask);
        sigaction(sigs[i], &sa, NULL);
    }
}

int hp_cmd_build(int argc, char **argv) {
    const char *out = NULL, *sviews = NULL, *sjobs = NULL, *siviews = NULL, *sstride = NULL;
    int no_index = 0;
    const hp_cli_opt opts[] = {{"--out", "-o", &out, NULL},
                               {"--views", NULL, &sviews, NULL},
                               {"--jobs", NULL, &sjobs, NULL},
                               {"--index-views", NULL, &siviews, NULL},
                               {"--index-stride", NULL, &sstride, NULL},
                               {"--no-index", NULL, NULL, &no_index}};
    int rc = hp_cli_parse("build", argc, argv, opts, sizeof opts / sizeof *opts, build_usage, NULL);
    if (rc) return rc == 1 ? 0 : 2;
    int views = 130, jobs = (int)sysconf(_SC_NPROCESSORS_ONLN), iviews = 0, istride = 1;
    if (jobs < 1) jobs = 1;
    if (int_opt("build", "--views", sviews, 4, 10000, &views) ||
        int_opt("build", "--jobs", sjobs, 1, 1024, &jobs) ||
        int_opt("build", "--index-views", siviews, 1, 10000, &iviews) ||
        int_opt("build", "--index-stride", sstride, 1, 40824, &istride))
        return 2;
    if (!out) out = "hand.db";
    int index = !no_index;
    char err[1024];
    store_build_stats st;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (iviews > views) {
        fprintf(stderr, "handpose build: --index-views %d exceeds --views %d\n", iviews, views);
        return 2;
    }
    hp_index_ctx ictx = {.opts = {.nviews = iviews,
                                  .stride = (uint32_t)istride,
                                  .threads = jobs,
                                  .progress = isatty(2) ? index_progress : NULL}};
    store_index_hook hook = hp_index_hook(&ictx);
    catch_stops();
    rc = store_build_indexed(out, views, jobs, isatty(2) ? progress : NULL, NULL,
                             index ? &hook : NULL, &st, err, sizeof err);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (rc) {
        fprintf(stderr, "handpose build: %s\n", err);
        return 1; /* arguments were checked above: anything else is a failure */
    }
    double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    fprintf(stderr,
            "handpose build: %s: %d views, %u entries, %u missing (no link to the palm), "
            "%llu bytes, %.1f s\n",
            out, st.nviews, st.nentries, st.nmissing, (unsigned long long)st.file_bytes, secs);
    if (index)
        fprintf(stderr,
                "handpose build: vantage-point tree over %llu poses (%llu internal nodes, %llu "
                "bytes): rendering %.1f s, tree %.1f s\n",
                (unsigned long long)ictx.stats.nposes, (unsigned long long)ictx.stats.ninternal,
                (unsigned long long)ictx.stats.blob_bytes, ictx.stats.render_seconds,
                ictx.stats.tree_seconds);
    return 0;
}

static const char stats_usage[] = "usage: handpose stats [--db hand.db]\n";

static int vertex_cmp(const void *pa, const void *pb) {
    const hp_vertex *a = pa, *b = pb;
    if (a->x != b->x) return a->x < b->x ? -1 : 1;
    if (a->y != b->y) return a->y < b->y ? -1 : 1;
    return (a->z > b->z) - (a->z < b->z);
}

/* Distinct points (x, y, z) of a component: a loop's curves share their ends, and the paper
 * counts such a point once. 0 if out of memory (the table then shows a low count). */
static uint64_t unique_vertices(const hp_component *c) {
    hp_vertex *v = malloc((c->nverts + 1) * sizeof *v);
    if (!v) return 0;
    memcpy(v, c->verts, c->nverts * sizeof *v);
    qsort(v, c->nverts, sizeof *v, vertex_cmp);
    uint64_t n = 0;
    for (uint32_t i = 0; i < c->nverts; i++) n += i == 0 || vertex_cmp(&v[i - 1], &v[i]) != 0;
    free(v);
    return n;
}

int hp_cmd_stats(int argc, char **argv) {
    const char *path = NULL;
    const hp_cli_opt opts[] = {{"--db", NULL, &path, NULL}};
    int prc = hp_cli_parse("stats", argc, argv, opts, 1, stats_usage, NULL);
    if (prc) return prc == 1 ? 0 : 2;
    if (!path) path = "hand.db";
    char err[1024];
    int rc = 1;
    store *st = store_open(path, err, sizeof err);
    if (!st) {
        fprintf(stderr, "handpose stats: %s\n", err);
        return 1;
    }
    int nviews = store_nviews(st);
    uint64_t entries = 0, missing = 0, verts = 0, uverts = 0, curves = 0, folds = 0, bytes = 0;
    uint64_t per_part[HP_NPARTS] = {0};
    for (int v = 0; v < nviews; v++)
        for (int p = 0; p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) {
                uint8_t *b = NULL;
                size_t n = 0;
                int e = store_blob(st, v, p, s, &b, &n, err, sizeof err);
                if (e == STORE_ENOTFOUND) { /* recorded as not preprocessed, or damage */
                    int m = store_entry_missing(st, v, p, s, err, sizeof err);
                    if (m == 1) {
                        missing++;
                        continue;
                    }
                    if (m == 0)
                        snprintf(err, sizeof err,
                                 "no such entry, and none recorded as not preprocessed: a damaged "
                                 "database; rebuild it with `handpose build`");
                    e = m ? m : STORE_ECORRUPT;
                }
                hp_component *c = NULL;
                if (!e)
                    e = store_blob_decode_checked(b, n, hp_hand_part_name(p), HP_NPARTS, &c, err,
                                                  sizeof err);
                if (!e && !store_component_of_part(c, p)) {
                    snprintf(err, sizeof err,
                             "the blob bounds another part's surface (stored under the wrong "
                             "key: a damaged database)");
                    e = STORE_ECORRUPT;
                    hp_component_free(c);
                }
                free(b);
                if (e) {
                    fprintf(stderr, "handpose stats: view %d %s setting %d: %s\n", v,
                            hp_hand_part_name(p), s, err);
                    goto cleanup;
                }
                entries++;
                per_part[p]++;
                verts += c->nverts;
                uverts += unique_vertices(c);
                curves += c->ncurves;
                folds += c->nfolds;
                bytes += n;
                hp_component_free(c);
            }
    int64_t valid = 0;
    if (store_meta_int(st, "valid_combinations", &valid, err, sizeof err)) valid = 0;
    struct stat sb;
    uint64_t fbytes = stat(path, &sb) == 0 ? (uint64_t)sb.st_size : 0;
    uint64_t poses = (uint64_t)nviews * (uint64_t)valid;
    printf("database            %s\n", path);
    printf("%-34s %14s %14s\n", "", "this database", "paper");
    printf("%-34s %14d %14d\n", "views", nviews, 130);
    printf("%-34s %14llu %14s\n", "component entries", (unsigned long long)entries, "5460 + 130");
    printf("%-34s %14llu %14s\n", "  entries not preprocessed", (unsigned long long)missing, "-");
    printf("%-34s %14llu %14d\n", "vertices", (unsigned long long)verts, 542937);
    printf("%-34s %14llu %14d\n", "unique vertices", (unsigned long long)uverts, 305271);
    printf("%-34s %14llu %14d\n", "curves", (unsigned long long)curves, 197948);
    printf("%-34s %14llu %14s\n", "folds", (unsigned long long)folds, "-");
    printf("%-34s %14.2f %14.2f\n", "vertices per curve", curves ? (double)verts / curves : 0.0,
           2.74);
    printf("%-34s %14llu %14s\n", "blob bytes", (unsigned long long)bytes, "-");
    printf("%-34s %14llu %14s\n", "total bytes (file)", (unsigned long long)fbytes, "< 20 MB");
    printf("%-34s %14.2f %14s\n", "blob bytes per vertex", verts ? (double)bytes / verts : 0.0,
           "-");
    printf("%-34s %14.2f %14s\n", "blob bytes per unique vertex",
           uverts ? (double)bytes / uverts : 0.0, "24 + curves");
    printf("%-34s %14.2f %14s\n", "file bytes per vertex", verts ? (double)fbytes / verts : 0.0,
           "-");
    printf("%-34s %14lld %14s\n", "valid finger combinations", (long long)valid, "-");
    printf("%-34s %14llu %14s\n", "valid poses (views x valid)", (unsigned long long)poses, "-");
    printf("%-34s %14llu %14s\n", "stored features, 204 B per pose",
           (unsigned long long)(poses * 204), "-");
    printf("%-34s %14.1f %14s\n", "  ratio to this database",
           fbytes ? (double)(poses * 204) / (double)fbytes : 0.0, "-");
    rc = 0;
cleanup:
    store_close(st);
    return rc;
}
