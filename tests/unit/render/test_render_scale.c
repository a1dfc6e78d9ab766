/*
 * test_render_scale.c - what the renderer's memory and work grow with, on scenes built to make
 * them grow, counted rather than timed.
 * - Memory: n squares, each shifted by one unit from the last and nearer, all cross each other:
 *   about 3n^2/2 crossings and faces, a face up to n surfaces deep. The test is linked with
 *   -Wl,--wrap for malloc, calloc, realloc and free and keeps the peak of live heap bytes during
 *   a render. Eight times the squares must take about 64 times the memory, not the 121 times
 *   (and 1.5 GB at n = 640) that the surface lists of every face, all kept at once, took.
 * - Depth ties: n unit squares of one depth in a diagonal row, each touching the next at a
 *   corner, where two components meet at one depth and nothing around decides their order. Each
 *   tie must be tested a bounded number of times (hp_stats.tie_checks); taken one per pass over
 *   all of them, they had cost n^2/2 tests (32,000 squares: 3.6 s).
 * Usage: test_render_scale [N...] (prints the memory peaks for those numbers of squares).
 */
#include <malloc.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_render.h"
#include "hp_test.h"
#include "scene_json.h"

/* signed: a block another library allocated and this program frees only lowers the count */
static long long live, peak;

void *__real_malloc(size_t n);
void *__real_calloc(size_t a, size_t b);
void *__real_realloc(void *p, size_t n);
void __real_free(void *p);

static void *counted(void *p) {
    if (p) {
        live += (long long)malloc_usable_size(p);
        if (live > peak) peak = live;
    }
    return p;
}
void *__wrap_malloc(size_t n) {
    return counted(__real_malloc(n));
}
void *__wrap_calloc(size_t a, size_t b) {
    return counted(__real_calloc(a, b));
}
void *__wrap_realloc(void *p, size_t n) {
    long long old = p ? (long long)malloc_usable_size(p) : 0;
    void *q = __real_realloc(p, n);
    if (!q) return NULL; /* p is still live */
    live -= old;
    return counted(q);
}
void __wrap_free(void *p) {
    if (p) live -= (long long)malloc_usable_size(p);
    __real_free(p);
}

typedef struct text {
    char *s;
    size_t len, cap;
} text;

static void put(text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(text *t, const char *fmt, ...) {
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->s + t->len, t->cap - t->len, fmt, ap);
        va_end(ap);
        if (n < 0) abort();
        if ((size_t)n < t->cap - t->len) {
            t->len += (size_t)n;
            return;
        }
        t->cap = 2 * (t->cap + (size_t)n);
        t->s = realloc(t->s, t->cap);
        if (!t->s) abort();
    }
}

/* n squares: square i has its corner at (i, i) and side `side`, at depth z = -step * i. With a
 * side of 1 and step 0 they touch corner to corner; else each has an auxiliary curve to one far
 * point behind them all, which joins every loop's graph. */
static hp_scenefile *squares(int n, long side, int step) {
    text t = {malloc(64), 0, 64};
    if (!t.s) abort();
    put(&t, "{\"grid\":{\"unit\":1,\"zunit\":1},\"components\":[");
    for (int i = 0; i < n; i++) {
        long x0 = i, x1 = i + side, z = -(long)step * i;
        put(&t,
            "%s{\"name\":\"c%06d\",\"boundaries\":[{\"points\":[[%ld,%ld,%ld],[%ld,%ld,%ld],"
            "[%ld,%ld,%ld],[%ld,%ld,%ld]],\"closed\":true,\"left\":\"S%d\"}]",
            i ? "," : "", i, x0, x0, z, x1, x0, z, x1, x1, z, x0, x1, z, step ? i : i % 2);
        if (step)
            put(&t, ",\"aux\":[{\"points\":[[%ld,%ld,%ld],[%ld,0,%ld]]}]", x0, x0, z, -5L * n,
                -10L * n);
        put(&t, "}");
    }
    put(&t, "]}");
    hp_scenefile *sf = NULL;
    char err[512] = "";
    int rc = hp_scenefile_parse(t.s, t.len, &sf, err, sizeof err);
    CHECKF(rc == 0, "%d squares: %s", n, err);
    REQUIRE(rc == 0);
    free(t.s);
    return sf;
}

/* Peak live heap bytes of a fresh renderer rendering n crossing squares. */
static long long render_peak(int n) {
    hp_scenefile *sf = squares(n, 10L * n, 1);
    long long before = live;
    peak = live;
    hp_renderer *r = hp_renderer_new();
    REQUIRE(r);
    hp_result res;
    char err[512] = "";
    int rc = hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err);
    CHECKF(rc == 0, "%d squares: %d %s", n, rc, err);
    /* every square shows: the nearest whole, each other one as the L beside its nearer one */
    CHECKF(rc || res.npolygons == (uint32_t)n, "%d squares: %u polygons", n, res.npolygons);
    hp_renderer_free(r);
    hp_scenefile_free(sf);
    long long used = peak - before;
    printf("%d crossing squares: peak %lld bytes during the render\n", n, used);
    return used;
}

static void memory_grows_with_the_arrangement(void) {
    long long small = render_peak(40), big = render_peak(320);
    double ratio = (double)big / (double)small;
    printf("eight times the squares: %.2f times the memory\n", ratio);
    /* quadratic: 61 (and 16 from 80 to 320); every face's list kept: 121 (27) */
    CHECKF(ratio < 90, "memory grew %.2f times for eight times the squares (want about 64)", ratio);
}

static void each_tie_tested_a_few_times(void) {
    const int n = 4000;
    hp_scenefile *sf = squares(n, 1, 0);
    hp_renderer *r = hp_renderer_new();
    REQUIRE(r);
    hp_result res;
    char err[512] = "";
    int rc = hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err);
    CHECKF(rc == 0, "touching squares: %d %s", rc, err);
    if (!rc) {
        const hp_stats *s = &res.stats;
        printf("%d touching squares: %u ties, %u tests of them, %u edges\n", n, s->ties,
               s->tie_checks, s->edges);
        CHECKF(s->ties == (uint32_t)n - 1, "%u ties (want one per touch)", s->ties);
        /* a test per piece that reaches a tie, and one for a tie that nothing decides */
        CHECKF(s->tie_checks <= s->ties + 2 * s->edges, "%u tests of %u ties, %u edges",
               s->tie_checks, s->ties, s->edges);
        /* the squares alternate between two surfaces, all at one depth: each shows whole */
        CHECKF(res.npolygons == (uint32_t)n, "%u polygons", res.npolygons);
    }
    hp_renderer_free(r);
    hp_scenefile_free(sf);
}

int main(int argc, char **argv) {
    if (argc > 1) {
        for (int i = 1; i < argc; i++) render_peak(atoi(argv[i]));
        return 0;
    }
    memory_grows_with_the_arrangement();
    each_tie_tested_a_few_times();
    return hp_test_report("render_scale");
}
