/*
 * bench_store.c - `bench_store DB [--poses N]`: render time of random valid poses including the
 * SQLite fetch and decode of every component (cold: no cache), against the same poses rendered
 * from components already decoded (warm), measured in the same run. Medians and p99.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "hp_hand.h"
#include "hp_build.h"
#include "hp_render.h"
#include "store.h"

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: bench_store DB [--poses N]\n");
        return 2;
    }
    int poses = argc > 3 && !strcmp(argv[2], "--poses") ? atoi(argv[3]) : 2000;
    char err[512];
    store *st = store_open(argv[1], err, sizeof err);
    if (!st) {
        fprintf(stderr, "bench_store: %s\n", err);
        return 1;
    }
    hp_renderer *r = hp_renderer_new();
    double *cold = malloc(poses * sizeof *cold), *warm = malloc(poses * sizeof *warm);
    double *fetch = malloc(poses * sizeof *fetch);
    uint64_t rng = 0x2545f4914f6cdd1dull;
    int done = 0, nviews = store_nviews(st);
    while (done < poses) {
        int set[HP_NPARTS] = {0};
        for (int p = 1; p < HP_NPARTS; p++) set[p] = (int)bench_rand(&rng, hp_hand_nsettings(p));
        if (store_pose_possible(st, set, NULL, 0) != 1) continue;
        int v = (int)bench_rand(&rng, (uint32_t)nviews);
        hp_component *c[HP_NPARTS];
        double t0 = bench_now_us();
        for (int p = 0; p < HP_NPARTS; p++)
            if (store_component(st, v, p, set[p], &c[p], err, sizeof err)) {
                fprintf(stderr, "bench_store: %s\n", err);
                return 1;
            }
        double t1 = bench_now_us();
        hp_scene sc = {(const hp_component *const *)c, HP_NPARTS, HP_NPARTS, NULL, NULL};
        hp_result res;
        if (hp_render(r, &sc, HP_RENDER_NO_VALIDATE, &res, err, sizeof err)) {
            fprintf(stderr, "bench_store: %s\n", err);
            return 1;
        }
        double t2 = bench_now_us();
        hp_render(r, &sc, HP_RENDER_NO_VALIDATE, &res, err, sizeof err);
        double t3 = bench_now_us();
        fetch[done] = t1 - t0;
        cold[done] = t2 - t0;
        warm[done++] = t3 - t2;
        for (int p = 0; p < HP_NPARTS; p++) hp_component_free(c[p]);
    }
    qsort(cold, done, sizeof *cold, bench_cmp_double);
    qsort(warm, done, sizeof *warm, bench_cmp_double);
    qsort(fetch, done, sizeof *fetch, bench_cmp_double);
    int p99 = (int)(0.99 * (done - 1));
    printf("# bench_store: %d random valid poses from %s\n", done, argv[1]);
    printf("fetch + decode of the 6 components: median %.1f us, p99 %.1f us\n", fetch[done / 2],
           fetch[p99]);
    printf("render including fetch and decode (cold): median %.1f us, p99 %.1f us\n",
           cold[done / 2], cold[p99]);
    printf("render from decoded components (warm, same poses): median %.1f us, p99 %.1f us\n",
           warm[done / 2], warm[p99]);
    free(cold);
    free(warm);
    free(fetch);
    hp_renderer_free(r);
    store_close(st);
    return 0;
}
