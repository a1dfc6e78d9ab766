/*
 * test_render_threads.c - renders from several threads at once, one hp_renderer per thread (the
 * way the search code uses it), and compares every result byte for byte with the same scene
 * rendered on a single thread: the renderer keeps no mutable state outside its hp_renderer.
 *
 * Scenes: random valid whole hand poses from three views (curved components with folds, many
 * crossings), a few with fingers that collide (rendered or rejected the same way on every
 * thread), and random flat scenes of star-shaped polygons. The two threads walk the scenes in
 * different orders for several rounds, so each renders while the other is mid-render on a
 * different scene and each renderer's buffers are reused across scene sizes.
 */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_collide.h"
#include "hp_entry.h"
#include "hp_hand.h"
#include "hp_render.h"
#include "hp_test.h"
#include "hp_views.h"
#include "rt_flat.h"

enum { NVIEWS = 3, NPOSES = 160, NCOLLIDE = 12, NFLAT = 120, NTHREADS = 2, ROUNDS = 3 };

static uint64_t rng = 0x2545f4914f6cdd1dull;
static uint32_t rnd(uint32_t n) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng % n);
}

typedef struct scene_case {
    const hp_component *comps[HP_NPARTS + 8];
    hp_scene scene;
    unsigned options;
    unsigned char *ref; /* the single-thread result, serialised */
    size_t ref_len;
} scene_case;

static scene_case cases[NPOSES + NCOLLIDE + NFLAT];
static size_t ncases;

typedef struct buf {
    unsigned char *p;
    size_t n, cap;
} buf;

static void put(buf *b, const void *src, size_t n) {
    if (b->n + n > b->cap) {
        b->cap = 2 * (b->n + n) + 256;
        b->p = realloc(b->p, b->cap);
        if (!b->p) { /* called from the workers too: no shared test counters here */
            fprintf(stderr, "out of memory\n");
            abort();
        }
    }
    memcpy(b->p + b->n, src, n);
    b->n += n;
}

/* Everything a render returns except its timing: code, message, polygons, rings, points. */
static void render_case(hp_renderer *r, const scene_case *c, buf *out) {
    char err[512] = "";
    hp_result res;
    out->n = 0;
    int rc = hp_render(r, &c->scene, c->options, &res, err, sizeof err);
    put(out, &rc, sizeof rc);
    if (rc) {
        put(out, err, strlen(err) + 1);
        return;
    }
    put(out, &res.npolygons, sizeof res.npolygons);
    put(out, &res.nrings, sizeof res.nrings);
    put(out, &res.npoints, sizeof res.npoints);
    put(out, res.polygons, res.npolygons * sizeof *res.polygons);
    put(out, res.rings, res.nrings * sizeof *res.rings);
    put(out, res.xy, 2 * (size_t)res.npoints * sizeof *res.xy);
    uint32_t counts[5] = {res.stats.components, res.stats.curves, res.stats.segments,
                          res.stats.crossings, res.stats.events};
    put(out, counts, sizeof counts);
}

typedef struct worker {
    int id;
    pthread_barrier_t *start;
    size_t renders, mismatches, first_bad;
} worker;

static void *run_worker(void *arg) {
    worker *w = arg;
    hp_renderer *r = hp_renderer_new();
    buf out = {0};
    w->first_bad = SIZE_MAX;
    if (r) pthread_barrier_wait(w->start);
    for (int round = 0; r && round < ROUNDS; round++)
        for (size_t k = 0; k < ncases; k++) {
            /* thread 0 forward, thread 1 backward from a shifted start */
            size_t i = w->id == 0 ? k : (2 * ncases - 1 - k - (size_t)round * 7) % ncases;
            render_case(r, &cases[i], &out);
            w->renders++;
            if (out.n != cases[i].ref_len || memcmp(out.p, cases[i].ref, out.n)) {
                if (!w->mismatches) w->first_bad = i;
                w->mismatches++;
            }
        }
    free(out.p);
    hp_renderer_free(r);
    return NULL;
}

/* A star-shaped polygon around (cx, cy): never self-intersecting. */
static void add_star(rt_flat *s, int32_t cx, int32_t cy) {
    rt_poly *p = rt_flat_add_poly(s);
    int n = 3 + (int)rnd(10);
    int32_t xy[2 * 16];
    for (int k = 0; k < n; k++) {
        double a = 6.283185307179586 * (k + 0.1 + 0.8 * rnd(1000) / 1000.0) / n;
        double rad = 200 + rnd(1800);
        xy[2 * k] = cx + (int32_t)(rad * cos(a));
        xy[2 * k + 1] = cy + (int32_t)(rad * sin(a));
    }
    rt_poly_add_ring(p, xy, (size_t)n, 0);
}

int main(void) {
    char err[512];
    static hp_hand_meshes hm;
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    hp_view views[130];
    double radius;
    REQUIRE(hp_views_generate(130, views, &radius) == 0);
    hp_collide_result col;
    REQUIRE(hp_collide_table(NULL, &col, err, sizeof err) == 0);

    static hp_entry_view ev[NVIEWS];
    for (int v = 0; v < NVIEWS; v++) {
        REQUIRE(hp_entry_view_build(&hm, views[v].rot, &ev[v], err, sizeof err) == 0);
        for (int p = 0; p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) REQUIRE(ev[v].entry[p][s]);
    }

    /* hand poses: valid ones, then some whose fingers collide */
    for (int k = 0; k < NPOSES + NCOLLIDE; k++) {
        int set[HP_NPARTS] = {0};
        int want = k < NPOSES ? 1 : 0;
        do {
            for (int p = 1; p < HP_NPARTS; p++) set[p] = (int)rnd((uint32_t)hp_hand_nsettings(p));
        } while (hp_collide_combination_ok(&col, set, NULL, 0) != want);
        int v = (int)rnd(NVIEWS);
        scene_case *c = &cases[ncases++];
        for (int p = 0; p < HP_NPARTS; p++) c->comps[p] = ev[v].entry[p][set[p]];
        c->scene = (hp_scene){c->comps, HP_NPARTS, HP_NPARTS, NULL, NULL};
        c->options = k % 2 ? HP_RENDER_NO_VALIDATE : 0;
    }

    /* flat scenes of 1 to 8 overlapping star polygons */
    rt_built built[NFLAT];
    memset(built, 0, sizeof built);
    for (int k = 0; k < NFLAT; k++) {
        rt_flat s = {0};
        int n = 1 + (int)rnd(8);
        for (int i = 0; i < n; i++) add_star(&s, (int32_t)rnd(3000), (int32_t)rnd(3000));
        REQUIRE(rt_flat_build(&s, 0, &built[k], err, sizeof err) == 0);
        rt_flat_free(&s);
        scene_case *c = &cases[ncases++];
        c->scene = built[k].scene;
        c->options = 0;
    }

    /* the single-thread reference */
    hp_renderer *r = hp_renderer_new();
    REQUIRE(r != NULL);
    size_t ok = 0;
    for (size_t i = 0; i < ncases; i++) {
        buf out = {0};
        render_case(r, &cases[i], &out);
        cases[i].ref = out.p;
        cases[i].ref_len = out.n;
        int rc;
        memcpy(&rc, out.p, sizeof rc);
        if (i < NPOSES || i >= NPOSES + NCOLLIDE) CHECKF(rc == 0, "scene %zu: %d", i, rc);
        ok += rc == 0;
    }
    /* the same renderer again gives the same bytes: reuse of its buffers changes nothing */
    for (size_t i = 0; i < ncases; i += 17) {
        buf out = {0};
        render_case(r, &cases[i], &out);
        CHECKF(out.n == cases[i].ref_len && !memcmp(out.p, cases[i].ref, out.n),
               "scene %zu differs on a second render", i);
        free(out.p);
    }
    hp_renderer_free(r);

    pthread_barrier_t start;
    REQUIRE(pthread_barrier_init(&start, NULL, NTHREADS) == 0);
    pthread_t th[NTHREADS];
    worker ws[NTHREADS];
    for (int t = 0; t < NTHREADS; t++) {
        ws[t] = (worker){t, &start, 0, 0, 0};
        REQUIRE(pthread_create(&th[t], NULL, run_worker, &ws[t]) == 0);
    }
    for (int t = 0; t < NTHREADS; t++) REQUIRE(pthread_join(th[t], NULL) == 0);
    pthread_barrier_destroy(&start);
    for (int t = 0; t < NTHREADS; t++) {
        CHECKF(ws[t].renders == (size_t)ROUNDS * ncases, "thread %d rendered %zu of %zu", t,
               ws[t].renders, (size_t)ROUNDS * ncases);
        CHECKF(ws[t].mismatches == 0,
               "thread %d: %zu results differ from one thread's (first: scene %zu)", t,
               ws[t].mismatches, ws[t].first_bad);
    }
    printf("%zu scenes (%zu render), %d threads x %d rounds: every result equals the "
           "single-thread one\n",
           ncases, ok, NTHREADS, ROUNDS);

    for (size_t i = 0; i < ncases; i++) free(cases[i].ref);
    for (int k = 0; k < NFLAT; k++) rt_built_free(&built[k]);
    for (int v = 0; v < NVIEWS; v++) hp_entry_view_free(&ev[v]);
    hp_collide_result_free(&col);
    hp_hand_meshes_free(&hm);
    return hp_test_report("render_threads");
}
