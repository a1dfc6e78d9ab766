/* cmd_store.c - `handpose build` and `handpose stats` (store_cli.h). Errors go to stderr. */
#include <errno.h>
#include <stdint.h>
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

static int parse_int(const char *s, int lo, int hi, int *out) {
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi) return -1;
    *out = (int)v;
    return 0;
}

static void build_usage(FILE *f) {
    fputs("usage: handpose build [--out hand.db] [--views N] [--jobs N] [--index-views N]\n"
          "                      [--index-stride K] [--no-index]\n"
          "  --out           database to write (default hand.db; replaced atomically)\n"
          "  --views         number of view directions (default 130, 4..10000)\n"
          "  --jobs          threads (default: the number of cores)\n"
          "  --index-views   the vantage-point tree covers views [0, N) (default: all)\n"
          "  --index-stride  ... and every K-th valid finger combination (default 1: all)\n"
          "  --no-index      build no tree (queries then use the greedy strategy only)\n",
          f);
}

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

int hp_cmd_build(int argc, char **argv) {
    const char *out = "hand.db";
    int views = 130, jobs = (int)sysconf(_SC_NPROCESSORS_ONLN), index = 1, iviews = 0, istride = 1;
    if (jobs < 1) jobs = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            build_usage(stdout);
            return 0;
        }
        if (!strcmp(a, "--no-index")) {
            index = 0;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "handpose build: unknown or incomplete option '%s'\n", a);
            build_usage(stderr);
            return 2;
        }
        const char *v = argv[++i];
        if (!strcmp(a, "--out") || !strcmp(a, "-o")) {
            out = v;
        } else if (!strcmp(a, "--views")) {
            if (parse_int(v, 4, 10000, &views)) {
                fprintf(stderr, "handpose build: --views wants an integer in 4..10000\n");
                return 2;
            }
        } else if (!strcmp(a, "--index-views")) {
            if (parse_int(v, 1, 10000, &iviews)) {
                fprintf(stderr, "handpose build: --index-views wants an integer in 1..10000\n");
                return 2;
            }
        } else if (!strcmp(a, "--index-stride")) {
            if (parse_int(v, 1, 40824, &istride)) {
                fprintf(stderr, "handpose build: --index-stride wants an integer in 1..40824\n");
                return 2;
            }
        } else if (!strcmp(a, "--jobs")) {
            if (parse_int(v, 1, 1024, &jobs)) {
                fprintf(stderr, "handpose build: --jobs wants an integer in 1..1024\n");
                return 2;
            }
        } else {
            fprintf(stderr, "handpose build: unknown option '%s'\n", a);
            build_usage(stderr);
            return 2;
        }
    }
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
    int rc = store_build_indexed(out, views, jobs, isatty(2) ? progress : NULL, NULL,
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

static void stats_usage(FILE *f) {
    fputs("usage: handpose stats [--db hand.db]\n", f);
}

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
    const char *path = "hand.db";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            stats_usage(stdout);
            return 0;
        }
        if (!strcmp(argv[i], "--db") && i + 1 < argc) {
            path = argv[++i];
            continue;
        }
        fprintf(stderr, "handpose stats: unknown or incomplete option '%s'\n", argv[i]);
        stats_usage(stderr);
        return 2;
    }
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
                if (e == STORE_ENOTFOUND) {
                    missing++;
                    continue;
                }
                hp_component *c = NULL;
                if (!e)
                    e = store_blob_decode_checked(b, n, hp_hand_part_name(p), HP_NPARTS, &c, err,
                                                  sizeof err);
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
