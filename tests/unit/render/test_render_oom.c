/*
 * test_render_oom.c - the renderer and the component builder when an allocation fails. The test
 * is linked with -Wl,--wrap for malloc, calloc and realloc, so the Nth allocation made by the
 * render library can be made to fail, for every N a render reaches. Each failure must return
 * HP_ENOMEM with a message and no output; the same renderer must then render exactly what a
 * fresh one does. A builder whose boundary failed half-way must hold none of it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_build.h"
#include "hp_render.h"
#include "hp_test.h"
#include "scene_json.h"

static long counter, fail_at = -1;

void *__real_malloc(size_t n);
void *__real_calloc(size_t a, size_t b);
void *__real_realloc(void *p, size_t n);
static int fail_now(void) {
    return fail_at >= 0 && ++counter == fail_at;
}
void *__wrap_malloc(size_t n) {
    return fail_now() ? NULL : __real_malloc(n);
}
void *__wrap_calloc(size_t a, size_t b) {
    return fail_now() ? NULL : __real_calloc(a, b);
}
void *__wrap_realloc(void *p, size_t n) {
    return fail_now() ? NULL : __real_realloc(p, n);
}

static int same_result(const hp_result *a, const hp_result *b) {
    return a->npolygons == b->npolygons && a->nrings == b->nrings && a->npoints == b->npoints &&
           (!a->npolygons ||
            !memcmp(a->polygons, b->polygons, a->npolygons * sizeof *a->polygons)) &&
           (!a->nrings || !memcmp(a->rings, b->rings, a->nrings * sizeof *a->rings)) &&
           (!a->npoints || !memcmp(a->xy, b->xy, 2 * (size_t)a->npoints * sizeof *a->xy)) &&
           a->nbedges == b->nbedges && a->nbpoints == b->nbpoints &&
           (!a->nbedges || !memcmp(a->bedges, b->bedges, a->nbedges * sizeof *a->bedges)) &&
           (!a->nbpoints || !memcmp(a->bxy, b->bxy, 2 * (size_t)a->nbpoints * sizeof *a->bxy));
}

static hp_scenefile *load(const char *name) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", RT_SCENES, name);
    FILE *f = fopen(path, "rb");
    REQUIRE(f);
    static char buf[1 << 20];
    size_t len = fread(buf, 1, sizeof buf, f);
    fclose(f);
    hp_scenefile *sf = NULL;
    char err[512];
    REQUIRE(hp_scenefile_parse(buf, len, &sf, err, sizeof err) == 0);
    return sf;
}

/* Every allocation of a render of `scene` with options opt (polygons and labelled boundary, or
 * the boundary alone) made to fail in turn, on a fresh renderer and on one that rendered `warmup`
 * first (its buffers then fail to grow rather than to be made). */
static void render_failing_with(const char *name, const hp_scene *scene, const hp_scene *warmup,
                                unsigned opt) {
    hp_renderer *r0 = hp_renderer_new();
    REQUIRE(r0);
    hp_result base;
    char err[512] = "";
    REQUIRE(hp_render(r0, scene, opt, &base, err, sizeof err) == 0);
    int points = 0, bad = 0;
    for (int warm = 0; warm < 2; warm++) {
        for (long n = 1;; n++) {
            hp_renderer *r = hp_renderer_new();
            REQUIRE(r);
            hp_result res, again;
            if (warm) REQUIRE(hp_render(r, warmup, opt, &res, err, sizeof err) == 0);
            err[0] = '\0';
            counter = 0;
            fail_at = n;
            int rc = hp_render(r, scene, opt, &res, err, sizeof err);
            long reached = counter;
            fail_at = -1;
            points++;
            if (rc == HP_ENOMEM) {
                bad += !err[0];
                CHECKF(err[0], "%s: allocation %ld failed without a message", name, n);
            } else {
                bad += rc != 0 || !same_result(&base, &res);
                CHECKF(rc == 0 && same_result(&base, &res), "%s: allocation %ld: %d '%s'", name, n,
                       rc, err);
            }
            int rc2 = hp_render(r, scene, opt, &again, err, sizeof err);
            bad += rc2 != 0 || !same_result(&base, &again);
            CHECKF(rc2 == 0 && same_result(&base, &again),
                   "%s: after allocation %ld failed (warm %d) the renderer drew something else",
                   name, n, warm);
            hp_renderer_free(r);
            if (reached < n) break; /* the render made fewer allocations: all were tried */
        }
    }
    printf("%s%s: %d failing allocations tried, %d wrong\n", name,
           opt & HP_RENDER_NO_POLYGONS ? " (boundary only)" : "", points, bad);
    hp_renderer_free(r0);
}

static void render_failing(const char *name, const hp_scene *scene, const hp_scene *warmup) {
    render_failing_with(name, scene, warmup, HP_RENDER_BOUNDARY);
    render_failing_with(name, scene, warmup, HP_RENDER_BOUNDARY | HP_RENDER_NO_POLYGONS);
}

/* Field by field: an hp_fold has padding, which memcmp would read uninitialised. */
static int same_folds(const hp_component *a, const hp_component *b) {
    for (uint32_t i = 0; i < a->nfolds; i++) {
        const hp_fold *x = &a->folds[i], *y = &b->folds[i];
        if (x->curve != y->curve || x->vertex != y->vertex || x->cover_before != y->cover_before ||
            x->cover_after != y->cover_after)
            return 0;
    }
    return 1;
}

/* A boundary whose curves or folds could not all be stored leaves the builder as it was. */
static void builder_failing(void) {
    hp_vertex sq[4] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
    hp_vertex tri[3] = {{20, 0, 0}, {30, 0, 0}, {25, 10, 0}};
    int8_t step[3] = {1, 0, -1};
    char err[256] = "";
    hp_component *want = NULL;
    hp_builder *b = hp_builder_new("x");
    REQUIRE(b && hp_builder_boundary(b, sq, 4, 1, 0, HP_NONE, NULL, err, sizeof err) == 0);
    REQUIRE(hp_builder_boundary(b, tri, 3, 1, 0, HP_NONE, step, err, sizeof err) == 0);
    REQUIRE(hp_builder_finish(b, &want, err, sizeof err) == 0);
    hp_builder_free(b);
    int failures = 0;
    for (long n = 1;; n++) {
        b = hp_builder_new("x");
        REQUIRE(b && hp_builder_boundary(b, sq, 4, 1, 0, HP_NONE, NULL, err, sizeof err) == 0);
        size_t before = hp_builder_ncurves(b);
        counter = 0;
        fail_at = n;
        int rc = hp_builder_boundary(b, tri, 3, 1, 0, HP_NONE, step, err, sizeof err);
        fail_at = -1;
        if (rc == 0) {
            hp_builder_free(b);
            break;
        }
        failures++;
        CHECKF(rc == HP_ENOMEM && hp_builder_ncurves(b) == before,
               "allocation %ld: rc %d, %zu curves kept of a failed boundary", n, rc,
               hp_builder_ncurves(b) - before);
        /* the same boundary again, now with memory: the component is the whole one */
        REQUIRE(hp_builder_boundary(b, tri, 3, 1, 0, HP_NONE, step, err, sizeof err) == 0);
        hp_component *k = NULL;
        REQUIRE(hp_builder_finish(b, &k, err, sizeof err) == 0);
        CHECKF(
            k->ncurves == want->ncurves && k->nverts == want->nverts && k->nfolds == want->nfolds &&
                !memcmp(k->verts, want->verts, k->nverts * sizeof *k->verts) && same_folds(k, want),
            "allocation %ld: the retried boundary gave %u curves, %u folds (want %u, %u)", n,
            k->ncurves, k->nfolds, want->ncurves, want->nfolds);
        hp_component_free(k);
        hp_builder_free(b);
    }
    CHECK(failures > 0);
    hp_component_free(want);
}

int main(void) {
    static const char *const scenes[] = {
        "ring-whose-two-points-within-an-ulp-swap-when-rounded.json",
        "touching-at-one-crossing-nearer-surface-named-last.json",
        "six-triangles-output-union-equal-to-footprint-up-to-ulps.json",
    };
    hp_scenefile *small = load("crossing-on-vertical-edge-two-triangles.json");
    for (size_t i = 0; i < sizeof scenes / sizeof *scenes; i++) {
        hp_scenefile *sf = load(scenes[i]);
        render_failing(scenes[i], hp_scenefile_scene(sf), hp_scenefile_scene(small));
        hp_scenefile_free(sf);
    }
    hp_scenefile_free(small);
    builder_failing();
    return hp_test_report("render_oom");
}
