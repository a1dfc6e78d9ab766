/*
 * test_validate.c - what the renderer's validator demands of a component beyond well-formed
 * curves: a presplit flag that holds, a bounding box that is exactly its curves' box (the seeds of
 * QI come from groups of overlapping boxes), fold data where folds are counted, and a list of
 * vertex events that is the curves' own. Each case
 * also renders, so a scene the validator passes must render and one it refuses must not.
 */
#include <stdlib.h>
#include <string.h>

#include "hp_build.h"
#include "hp_render.h"
#include "hp_test.h"
#include "hp_test_render.h"

/* A square of `surf` with its lower left corner at (x0, y0), at depth z. */
static hp_component *square(const char *name, int32_t surf, int32_t x0, int32_t y0, int32_t z) {
    hp_builder *b = hp_builder_new(name);
    REQUIRE(b);
    char err[256] = "";
    hp_vertex p[4] = {{x0, y0, z}, {x0 + 100, y0, z}, {x0 + 100, y0 + 100, z}, {x0, y0 + 100, z}};
    REQUIRE(hp_builder_boundary(b, p, 4, 1, surf, HP_NONE, NULL, err, sizeof err) == 0);
    hp_component *k = NULL;
    REQUIRE(hp_builder_finish(b, &k, err, sizeof err) == 0);
    hp_builder_free(b);
    return k;
}

/* The validator's and the renderer's answers for the scene, with the message of the first. */
static int check_scene(const hp_component **cs, uint32_t n, uint32_t nsurf, int *render_rc,
                       uint32_t *npolygons, char *err, size_t errlen) {
    hp_scene sc = {cs, n, nsurf, NULL, NULL};
    int vrc = hp_validate(&sc, err, errlen);
    hp_renderer *r = hp_renderer_new();
    REQUIRE(r);
    hp_result res;
    char rerr[256] = "";
    *render_rc = hp_render(r, &sc, 0, &res, rerr, sizeof rerr);
    *npolygons = *render_rc ? 0 : res.npolygons;
    hp_renderer_free(r);
    return vrc;
}

/* Component "K": closed boundaries s1 of surface 0 and s2 of surface 1, each joined by an
 * auxiliary curve from (-10, -10) to its first vertex. */
static hp_component *two_sheets(const hp_vertex *s1, size_t n1, const hp_vertex *s2, size_t n2) {
    hp_builder *b = hp_builder_new("K");
    REQUIRE(b);
    char err[256] = "";
    hp_vertex a1[2] = {{-10, -10, 0}, s1[0]}, a2[2] = {{-10, -10, 0}, s2[0]};
    REQUIRE(hp_builder_boundary(b, s1, n1, 1, 0, HP_NONE, NULL, err, sizeof err) == 0);
    REQUIRE(hp_builder_boundary(b, s2, n2, 1, 1, HP_NONE, NULL, err, sizeof err) == 0);
    REQUIRE(hp_builder_aux(b, a1, 2, err, sizeof err) == 0);
    REQUIRE(hp_builder_aux(b, a2, 2, err, sizeof err) == 0);
    hp_component *k = NULL;
    REQUIRE(hp_builder_finish(b, &k, err, sizeof err) == 0);
    hp_builder_free(b);
    return k;
}

/* Two squares of one component that overlap: honest, it renders both; flagged presplit (so the
 * sweep would skip their crossings) it is refused, not drawn wrong. */
static void false_presplit_flag(void) {
    char err[256] = "";
    hp_vertex s1[4] = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {0, 100, 0}};
    hp_vertex s2[4] = {{50, 50, 4}, {150, 50, 4}, {150, 150, 4}, {50, 150, 4}};
    hp_component *k = two_sheets(s1, 4, s2, 4);
    CHECK(!(k->flags & HP_COMP_PRESPLIT));
    const hp_component *cs[1] = {k};
    int rrc;
    uint32_t np;
    CHECK(check_scene(cs, 1, 2, &rrc, &np, err, sizeof err) == 0);
    CHECKF(rrc == 0 && np == 2, "honest flag: render %d, %u polygons", rrc, np);
    k->flags |= HP_COMP_PRESPLIT;
    int vrc = check_scene(cs, 1, 2, &rrc, &np, err, sizeof err);
    CHECKF(vrc == HP_EINVAL && strstr(err, "marked presplit"), "false flag: %d '%s'", vrc, err);
    CHECKF(rrc == HP_EINVAL, "false flag rendered: %d, %u polygons", rrc, np);
    hp_component_free(k);
}

/* Two squares far apart render; an empty component, or a box wider than a square's curves that
 * reaches the other, must not join them into one group that then lacks a seed. */
static void boxes(void) {
    hp_component *a = square("A", 0, 0, 0, 0), *b = square("B", 1, 1000, 0, 0);
    const hp_component *cs[3] = {a, b, NULL};
    char err[256] = "";
    int rrc;
    uint32_t np;
    CHECK(check_scene(cs, 2, 2, &rrc, &np, err, sizeof err) == 0);
    CHECKF(rrc == 0 && np == 2, "two squares: render %d, %u polygons", rrc, np);

    hp_component e = {.name = "E", .bbox = {0, 0, 1000, 100}}; /* empty, its box never filled */
    cs[2] = &e;
    CHECK(check_scene(cs, 3, 2, &rrc, &np, err, sizeof err) == 0);
    CHECKF(rrc == 0 && np == 2, "with an empty component: render %d, %u polygons", rrc, np);

    int32_t keep = a->bbox[2];
    a->bbox[2] = 1000; /* still holds A's curves, but is not their box */
    int vrc = check_scene(cs, 2, 2, &rrc, &np, err, sizeof err);
    CHECKF(vrc == HP_EINVAL && strstr(err, "bounding box"), "wide box: %d '%s'", vrc, err);
    CHECK(rrc == HP_EINVAL);
    a->bbox[2] = keep;

    /* hp_component_bbox: the curves' vertices only (a spare vertex far away is not drawn) */
    hp_vertex v[5];
    memcpy(v, a->verts, 4 * sizeof *v);
    v[4] = (hp_vertex){5000, 5000, 0};
    hp_component spare = *a;
    spare.verts = v;
    spare.nverts = 5;
    hp_component_bbox(&spare);
    CHECK(memcmp(spare.bbox, a->bbox, sizeof a->bbox) == 0);
    CHECK(a->bbox[0] == 0 && a->bbox[1] == 0 && a->bbox[2] == 100 && a->bbox[3] == 100);
    hp_component_free(a);
    hp_component_free(b);
}

/* A square beyond the grid rendered as trusted (HP_RENDER_NO_VALIDATE): refused by the merge
 * with a message, never swept past the sentinel lines that bound the sweep's Y-structure (it
 * read and wrote outside that array when its top edge lay on the upper sentinel). */
static void off_grid_trusted(void) {
    const int32_t ys[3] = {1 << 22, (1 << 22) + 6, HP_GRID_MAX + 1};
    for (int t = 0; t < 3; t++) {
        int32_t y = ys[t];
        hp_vertex v[4] = {{0, y - 10, 0}, {10, y - 10, 0}, {0, y, 0}, {10, y, 0}};
        hp_curve c[2] = {{.first = 0, .count = 2, .above = 0, .below = HP_NONE},
                         {.first = 2, .count = 2, .above = HP_NONE, .below = 0}};
        hp_component k = {.name = "sq",
                          .curves = c,
                          .verts = v,
                          .ncurves = 2,
                          .nverts = 4,
                          .flags = HP_COMP_PRESPLIT,
                          .bbox = {0, y - 10, 10, y}};
        const hp_component *cs[1] = {&k};
        hp_scene sc = {cs, 1, 1, NULL, NULL};
        hp_renderer *r = hp_renderer_new();
        REQUIRE(r);
        hp_result res;
        char err[256] = "";
        int rc = hp_render(r, &sc, HP_RENDER_NO_VALIDATE, &res, err, sizeof err);
        CHECKF(rc == HP_EINVAL && strstr(err, "beyond the grid"), "y = %d: %d '%s'", y, rc, err);
        hp_renderer_free(r);
    }
}

/* Folds counted without fold data: refused with a message, not read through NULL. */
static void folds_without_data(void) {
    hp_component *a = square("A", 0, 0, 0, 0);
    hp_component k = *a;
    k.nfolds = 1;
    k.folds = NULL;
    const hp_component *cs[1] = {&k};
    char err[256] = "";
    hp_scene sc = {cs, 1, 1, NULL, NULL};
    int vrc = hp_validate(&sc, err, sizeof err);
    CHECKF(vrc == HP_EINVAL && strstr(err, "no fold data"), "%d '%s'", vrc, err);
    hp_component_free(a);
}

/* An event list against the oracle: every curve vertex but the first exactly once, in order of
 * (x, y), then curve. */
static void check_events_oracle(const hp_component *k) {
    size_t n = 0;
    for (uint32_t i = 0; i < k->ncurves; i++) n += k->curves[i].count - 1;
    CHECKF(k->events && k->nevents == n, "%u events for %zu vertices", k->nevents, n);
    if (!k->events || k->nevents != n) return;
    uint8_t *seen = calloc(k->nverts ? k->nverts : 1, 1);
    REQUIRE(seen);
    for (size_t j = 0; j < n; j++) {
        const hp_vevent *e = &k->events[j];
        REQUIRE(e->curve < k->ncurves);
        const hp_curve *c = &k->curves[e->curve];
        CHECKF(e->at > c->first && e->at < c->first + c->count && !seen[e->at]++,
               "event %zu: vertex %u of curve %u", j, e->at, e->curve);
        if (j == 0) continue;
        const hp_vevent *d = &k->events[j - 1];
        const hp_vertex *u = &k->verts[d->at], *v = &k->verts[e->at];
        int order = u->x != v->x   ? (u->x < v->x ? -1 : 1)
                    : u->y != v->y ? (u->y < v->y ? -1 : 1)
                                   : 0;
        CHECKF(order < 0 || (order == 0 && d->curve < e->curve), "events %zu and %zu out of order",
               j - 1, j);
    }
    free(seen);
}

/* The builder gives a component its vertex events; the validator refuses a list that is not the
 * curves' own (the sweep would then never reach a curve's vertex), and a scene renders the same
 * with the list as without it. */
static void event_lists(void) {
    char err[256] = "";
    /* two boundaries meeting at shared points: ties of one point on two curves */
    hp_vertex s1[5] = {{0, 0, 0}, {100, 0, 0}, {100, 100, 0}, {50, 150, 0}, {0, 100, 0}};
    hp_vertex s2[4] = {{100, 0, 2}, {200, 0, 2}, {200, 100, 2}, {100, 100, 2}};
    hp_component *k = two_sheets(s1, 5, s2, 4);
    check_events_oracle(k);
    int tie = 0; /* the case the order's second key is for */
    for (uint32_t j = 1; j < k->nevents; j++) {
        const hp_vertex *u = &k->verts[k->events[j - 1].at], *v = &k->verts[k->events[j].at];
        tie |= u->x == v->x && u->y == v->y;
    }
    CHECK(tie);

    const hp_component *cs[1] = {k};
    int rrc;
    uint32_t np;
    CHECK(check_scene(cs, 1, 2, &rrc, &np, err, sizeof err) == 0);
    CHECKF(rrc == 0 && np == 2, "with its events: render %d, %u polygons", rrc, np);
    /* without its list the render merges the curves themselves, to the same output */
    hp_component plain = *k;
    plain.events = NULL;
    plain.nevents = 0;
    const hp_component *pcs[1] = {&plain};
    hp_scene with = {cs, 1, 2, NULL, NULL}, without = {pcs, 1, 2, NULL, NULL};
    hp_renderer *r1 = hp_renderer_new(), *r2 = hp_renderer_new();
    REQUIRE(r1 && r2);
    hp_result res1, res2;
    CHECK(hp_render(r1, &with, 0, &res1, NULL, 0) == 0);
    CHECK(hp_render(r2, &without, 0, &res2, NULL, 0) == 0);
    CHECK(res1.npolygons == 2 && hp_test_same_result(&res1, &res2));
    hp_renderer_free(r1);
    hp_renderer_free(r2);

    hp_vevent *bad = malloc(k->nevents * sizeof *bad);
    REQUIRE(bad && k->nevents >= 2);
    hp_component wrong = *k;
    wrong.events = bad;
    cs[0] = &wrong;
    memcpy(bad, k->events, k->nevents * sizeof *bad);
    wrong.nevents = k->nevents - 1; /* one left out */
    int vrc = check_scene(cs, 1, 2, &rrc, &np, err, sizeof err);
    CHECKF(vrc == HP_EINVAL && strstr(err, "vertex events"), "short list: %d '%s'", vrc, err);
    CHECK(rrc == HP_EINVAL);
    wrong.nevents = k->nevents;
    bad[0] = k->events[1]; /* two swapped */
    bad[1] = k->events[0];
    vrc = check_scene(cs, 1, 2, &rrc, &np, err, sizeof err);
    CHECKF(vrc == HP_EINVAL && strstr(err, "vertex event 0"), "swapped: %d '%s'", vrc, err);
    CHECK(rrc == HP_EINVAL);
    free(bad);
    hp_component_free(k);
}

int main(void) {
    event_lists();
    false_presplit_flag();
    boxes();
    folds_without_data();
    off_grid_trusted();
    return hp_test_report("render_validate");
}
