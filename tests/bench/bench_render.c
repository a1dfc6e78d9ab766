/*
 * bench_render.c - `bench_render [--quick] [--runs N]`: time per scene of the object-space renderer
 * over the scene family of scenegen.h, from 10 to about 100,000 curves. Prints, per size, the
 * median and p99 render time over many runs, the number of curves n, segments and crossings k,
 * and time / ((n + k) log2 n) relative to the smallest scene (the fitted growth; the goal is to
 * stay within 2x). The first row is the size of one hand pose (about 600 segments and 100
 * crossings). Baseline measured in the same run: testing every pair of segments for a crossing
 * (what a renderer without a sweep pays before any visibility work).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "hp_render.h"
#include "scenegen.h"

/* Brute force: counts properly crossing segment pairs over all components. */
static uint64_t brute_pairs(const hp_scene *s) {
    uint64_t hits = 0;
    typedef struct {
        int64_t ax, ay, bx, by;
    } seg;
    size_t n = 0, cap = 1024;
    seg *v = malloc(cap * sizeof *v);
    for (uint32_t c = 0; c < s->ncomponents; c++) {
        const hp_component *k = s->components[c];
        for (uint32_t i = 0; i < k->ncurves; i++)
            for (uint32_t j = 0; j + 1 < k->curves[i].count; j++) {
                const hp_vertex *p = &k->verts[k->curves[i].first + j];
                if (n == cap) v = realloc(v, (cap *= 2) * sizeof *v);
                v[n++] = (seg){p[0].x, p[0].y, p[1].x, p[1].y};
            }
    }
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            const seg *a = &v[i], *b = &v[j];
            int64_t d1 = (a->bx - a->ax) * (b->ay - a->ay) - (a->by - a->ay) * (b->ax - a->ax);
            int64_t d2 = (a->bx - a->ax) * (b->by - a->ay) - (a->by - a->ay) * (b->bx - a->ax);
            int64_t d3 = (b->bx - b->ax) * (a->ay - b->ay) - (b->by - b->ay) * (a->ax - b->ax);
            int64_t d4 = (b->bx - b->ax) * (a->by - b->ay) - (b->by - b->ay) * (a->bx - b->ax);
            hits += ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
        }
    free(v);
    return hits;
}

typedef struct size_row {
    uint32_t cx, cy, polys, verts;
    double wiggle;
} size_row;

int main(int argc, char **argv) {
    int quick = 0, runs = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick"))
            quick = 1;
        else if (!strcmp(argv[i], "--runs") && i + 1 < argc)
            runs = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_render [--quick] [--runs N]\n");
            return 2;
        }
    }
    const size_row rows[] = {
        {1, 1, 6, 100, 0.35}, /* one hand pose */
        {1, 1, 2, 8, 0.2},     {1, 1, 4, 16, 0.3},    {1, 1, 6, 50, 0.35},
        {2, 2, 6, 60, 0.35},   {4, 4, 6, 60, 0.35},   {8, 8, 6, 60, 0.35},
        {16, 16, 6, 60, 0.35}, {24, 24, 6, 60, 0.35}, {34, 34, 6, 60, 0.35},
    };
    size_t nrows = sizeof rows / sizeof rows[0];
    if (quick) nrows = 7;
    hp_renderer *r = hp_renderer_new();
    printf("# bench_render: object-space renderer, time per scene (median, p99 over runs)\n");
    printf("%-10s %8s %9s %9s %6s %10s %10s %12s %8s %12s\n", "scene", "curves", "segments",
           "crossings", "runs", "median_us", "p99_us", "ns/(n+k)lgn", "growth", "brute_us");
    double base = 0;
    for (size_t i = 0; i < nrows; i++) {
        hp_scenegen g = {rows[i].cx,    rows[i].cy,     rows[i].polys,
                         rows[i].verts, rows[i].wiggle, 1 + i};
        hp_genscene gs;
        if (hp_scenegen_make(&g, &gs)) {
            fprintf(stderr, "bench_render: scene generation failed\n");
            return 1;
        }
        hp_result res;
        char err[512];
        if (hp_render(r, &gs.scene, 0, &res, err, sizeof err)) {
            fprintf(stderr, "bench_render: render failed: %s\n", err);
            return 1;
        }
        hp_stats st = res.stats;
        double one = st.time_ns / 1e3;
        int n = runs ? runs : (int)fmin(2001, fmax(21, 2e5 / (one + 1)));
        if (quick && n > 201) n = 201;
        double *t = malloc(n * sizeof *t);
        for (int k = 0; k < n; k++) {
            double t0 = bench_now_us();
            hp_render(r, &gs.scene, HP_RENDER_NO_VALIDATE, &res, err, sizeof err);
            t[k] = bench_now_us() - t0;
        }
        qsort(t, n, sizeof *t, bench_cmp_double);
        double med = t[n / 2], p99 = t[(int)(0.99 * (n - 1))];
        double nn = st.curves, kk = st.crossings;
        double norm = med * 1e3 / ((nn + kk) * log2(nn > 2 ? nn : 2));
        if (i == 1) base = norm;
        double brute = -1;
        if (st.segments <= 20000) {
            double t0 = bench_now_us();
            volatile uint64_t h = brute_pairs(&gs.scene);
            (void)h;
            brute = bench_now_us() - t0;
        }
        char label[32];
        snprintf(label, sizeof label, i == 0 ? "hand-like" : "family-%zu", i);
        printf("%-10s %8u %9u %9u %6d %10.2f %10.2f %12.2f %8.2f %12.1f\n", label, st.curves,
               st.segments, st.crossings, n, med, p99, norm, i == 0 ? 0.0 : norm / base, brute);
        fflush(stdout);
        free(t);
        hp_scenegen_free(&gs);
    }
    hp_renderer_free(r);
    return 0;
}
