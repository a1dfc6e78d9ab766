/*
 * test_split.c - hp_component_split: a component whose own boundaries meet, split there. Checks
 * the result against the input: presplit, every input vertex kept in its curve and order, each
 * new vertex within half a unit (x and y) of an exact crossing of the input's segments (or the
 * T-junction point itself; the next grid column at a steep segment's end) with its own sheet's
 * depth, and folds still on their points. That split components render as their originals do is
 * checked on the hand's entries (the preprocessing keeps a split only if it renders alone;
 * model_pose_render holds every entry and thousands of poses to the z-buffer of the meshes).
 */
#include <math.h>
#include <string.h>

#include "hp_build.h"
#include "hp_test.h"

typedef struct loop {
    int n;
    hp_vertex v[6];
    int8_t step[6];
} loop;

static hp_component *build(const char *name, const loop *l, int nl) {
    hp_builder *b = hp_builder_new(name);
    char err[256];
    for (int i = 0; i < nl; i++)
        CHECKF(hp_builder_boundary(b, l[i].v, (size_t)l[i].n, 1, 0, HP_NONE, l[i].step, err,
                                   sizeof err) == 0,
               "%s", err);
    hp_component *c = NULL;
    CHECKF(hp_builder_finish(b, &c, err, sizeof err) == 0, "%s", err);
    hp_builder_free(b);
    return c;
}

/* Every vertex of curve i of k appears, in order, among the vertices of curve i of s. */
static int keeps_vertices(const hp_component *k, const hp_component *s) {
    if (k->ncurves != s->ncurves) return 0;
    for (uint32_t i = 0; i < k->ncurves; i++) {
        const hp_vertex *a = k->verts + k->curves[i].first, *b = s->verts + s->curves[i].first;
        uint32_t j = 0;
        for (uint32_t m = 0; m < s->curves[i].count && j < k->curves[i].count; m++)
            if (memcmp(&a[j], &b[m], sizeof *a) == 0) j++;
        if (j != k->curves[i].count) return 0;
    }
    return 1;
}

/* Splits k, which must need it, and checks what every split gives: a presplit component with
 * every input vertex in its curve and order, and `added` vertices more. */
static hp_component *split_checked(const hp_component *k, uint32_t added) {
    hp_component *s = NULL;
    REQUIRE(k && !(k->flags & HP_COMP_PRESPLIT));
    CHECK(hp_component_split(k, &s) == 0);
    REQUIRE(s);
    CHECK(s->flags & HP_COMP_PRESPLIT);
    CHECK(keeps_vertices(k, s));
    CHECK(s->nverts == k->nverts + added);
    return s;
}

/* Distance in x and in y (the larger) from v to the nearest meeting of k's segments. */
static double to_meeting(const hp_component *k, const hp_vertex *v) {
    double best = INFINITY;
    for (uint32_t i = 0; i < k->ncurves; i++)
        for (uint32_t j = i + 1; j < k->ncurves; j++)
            for (uint32_t s = 0; s + 1 < k->curves[i].count; s++)
                for (uint32_t t = 0; t + 1 < k->curves[j].count; t++) {
                    const hp_vertex *a = k->verts + k->curves[i].first + s,
                                    *c = k->verts + k->curves[j].first + t;
                    double d1x = a[1].x - a[0].x, d1y = a[1].y - a[0].y;
                    double d2x = c[1].x - c[0].x, d2y = c[1].y - c[0].y;
                    double den = d1x * d2y - d1y * d2x;
                    if (den == 0) continue;
                    double u = ((c[0].x - a[0].x) * d2y - (c[0].y - a[0].y) * d2x) / den;
                    double w = ((c[0].x - a[0].x) * d1y - (c[0].y - a[0].y) * d1x) / den;
                    if (u < 0 || u > 1 || w < 0 || w > 1) continue;
                    double x = a[0].x + u * d1x, y = a[0].y + u * d1y;
                    double d = fmax(fabs(x - v->x), fabs(y - v->y));
                    if (d < best) best = d;
                }
    return best;
}

/* A square at depth 0 and a triangle in front of it at depth 40, crossing at rational points. */
static void test_crossings_rounded(void) {
    loop l[2] = {{4, {{0, 0, 0}, {70, 0, 0}, {70, 70, 0}, {0, 70, 0}}, {0}},
                 {3, {{31, 23, 40}, {113, 51, 40}, {43, 97, 40}}, {0}}};
    /* two crossings, a vertex of each curve at both */
    hp_component *k = build("K", l, 2), *s = split_checked(k, 4);
    int near = 1, depth = 1;
    for (uint32_t i = 0; i < s->ncurves; i++)
        for (uint32_t m = 0; m < s->curves[i].count; m++) {
            const hp_vertex *v = s->verts + s->curves[i].first + m;
            int32_t sheet = k->verts[k->curves[i].first].z; /* both loops are flat */
            depth &= v->z == sheet;
            int input = 0;
            for (uint32_t j = 0; j < k->nverts; j++) input |= !memcmp(v, &k->verts[j], sizeof *v);
            if (!input) near &= to_meeting(k, v) <= 0.5;
        }
    CHECK(near);
    CHECK(depth);
    hp_component_free(s);
    hp_component_free(k);
}

/* The triangle's corner lies exactly on the square's edge: that point joins the edge's curve. */
static void test_t_junction(void) {
    loop l[2] = {{4, {{0, 0, 0}, {80, 0, 0}, {80, 80, 0}, {0, 80, 0}}, {0}},
                 {3, {{40, 0, 9}, {60, 40, 9}, {20, 40, 9}}, {0}}};
    hp_component *k = build("T", l, 2), *s = split_checked(k, 1);
    int found = 0;
    for (uint32_t i = 0; i < s->ncurves; i++)
        for (uint32_t m = 0; m < s->curves[i].count; m++) {
            const hp_vertex *v = s->verts + s->curves[i].first + m;
            found +=
                v->x == 40 && v->y == 0 && v->z == 0; /* the square's depth, not the corner's */
        }
    CHECK(found == 1);
    hp_component_free(s);
    hp_component_free(k);
}

/* The crossing at (10.3, 2) is near the top of a steep edge (10,5)-(12,-15): rounded to (10, 2)
 * it would lie before the edge's first point in sweep order, so the split takes the next column,
 * (11, 2), which is inside both edges. The other crossing, (19, 2), is a grid point. */
static void test_steep_end(void) {
    loop l[2] = {{3, {{10, 5, 0}, {12, -15, 0}, {40, -5, 0}}, {0}},
                 {3, {{0, 2, 50}, {30, 2, 50}, {15, 20, 50}}, {0}}};
    hp_component *k = build("S", l, 2), *s = split_checked(k, 4);
    int at11 = 0, at10 = 0, at19 = 0;
    for (uint32_t i = 0; i < s->nverts; i++) {
        at11 += s->verts[i].x == 11 && s->verts[i].y == 2;
        at10 += s->verts[i].x == 10 && s->verts[i].y == 2;
        at19 += s->verts[i].x == 19 && s->verts[i].y == 2;
    }
    CHECK(at11 == 2 && at10 == 0 && at19 == 2); /* a vertex of both curves at each crossing */
    hp_component_free(s);
    hp_component_free(k);
}

/* A fold after a crossing on the same curve stays on its point. */
static void test_folds_follow(void) {
    loop l[2] = {{4, {{0, 0, 0}, {70, 0, 0}, {70, 70, 0}, {0, 70, 0}}, {0, 0, 1, 0}},
                 {3, {{31, 23, 40}, {113, 51, 40}, {43, 97, 40}}, {0}}};
    hp_component *k = build("F", l, 2), *s = NULL;
    REQUIRE(k && k->nfolds > 0);
    CHECK(hp_component_split(k, &s) == 0);
    REQUIRE(s && s->nfolds == k->nfolds);
    int same = 1;
    for (uint32_t f = 0; f < k->nfolds; f++) {
        const hp_fold *a = &k->folds[f], *b = &s->folds[f];
        const hp_vertex *va = k->verts + k->curves[a->curve].first + a->vertex;
        const hp_vertex *vb = s->verts + s->curves[b->curve].first + b->vertex;
        same &= a->curve == b->curve && !memcmp(va, vb, sizeof *va) &&
                a->cover_before == b->cover_before && a->cover_after == b->cover_after;
    }
    CHECK(same);
    hp_component_free(s);
    hp_component_free(k);
}

static void test_nothing_to_split(void) {
    loop l[1] = {{4, {{0, 0, 0}, {70, 0, 0}, {70, 70, 0}, {0, 70, 0}}, {0}}};
    hp_component *k = build("P", l, 1), *s = (hp_component *)&s;
    REQUIRE(k && (k->flags & HP_COMP_PRESPLIT));
    CHECK(hp_component_split(k, &s) == 0 && s == NULL);
    hp_component_free(k);
}

/* Two loops along one line over a stretch: no shared points can make that presplit. */
static void test_collinear_overlap_refused(void) {
    loop l[2] = {{4, {{0, 0, 0}, {80, 0, 0}, {80, 80, 0}, {0, 80, 0}}, {0}},
                 {4, {{40, 0, 5}, {120, 0, 5}, {120, -30, 5}, {40, -30, 5}}, {0}}};
    hp_component *k = build("C", l, 2), *s = (hp_component *)&s;
    REQUIRE(k && !(k->flags & HP_COMP_PRESPLIT));
    CHECK(hp_component_split(k, &s) == 0 && s == NULL);
    hp_component_free(k);
}

int main(void) {
    test_crossings_rounded();
    test_t_junction();
    test_steep_end();
    test_folds_follow();
    test_nothing_to_split();
    test_collinear_overlap_refused();
    return hp_test_report("test_split");
}
