/*
 * test_build.c - decomposition of boundary walks into sorted x-monotone curves: monotone runs,
 * sides, dropped repeats, fold covers, canonical order, presplit detection and rejected input.
 */
#include "hp_build.h"
#include "hp_test.h"

static hp_component *finish(hp_builder *b) {
    hp_component *c = NULL;
    char err[256];
    CHECKF(hp_builder_finish(b, &c, err, sizeof err) == 0, "%s", err);
    hp_builder_free(b);
    return c;
}

static void test_runs_and_sides(void) {
    hp_builder *b = hp_builder_new("T");
    /* a counter-clockwise diamond: two curves, lower one with the surface above */
    hp_vertex p[5] = {{0, 0, 0}, {10, -10, 0}, {20, 0, 0}, {10, 10, 0}, {10, 10, 0}};
    char err[256];
    CHECK(hp_builder_boundary(b, p, 5, 1, 3, HP_NONE, NULL, err, sizeof err) == 0);
    hp_component *c = finish(b);
    REQUIRE(c && c->ncurves == 2);
    /* both start at (0,0); the lower (towards (10,-10)) sorts first */
    CHECK(c->verts[c->curves[0].first + 1].y == -10 && c->curves[0].above == 3 &&
          c->curves[0].below == HP_NONE);
    CHECK(c->verts[c->curves[1].first + 1].y == 10 && c->curves[1].below == 3 &&
          c->curves[1].above == HP_NONE);
    CHECK(c->flags & HP_COMP_PRESPLIT);
    CHECK(c->bbox[0] == 0 && c->bbox[1] == -10 && c->bbox[2] == 20 && c->bbox[3] == 10);
    hp_component_free(c);
}

static void test_order_independent(void) {
    hp_vertex s1[4] = {{0, 0, 0}, {5, 0, 0}, {5, 5, 0}, {0, 5, 0}};
    hp_vertex s2[4] = {{2, 2, 1}, {9, 2, 1}, {9, 9, 1}, {2, 9, 1}};
    char err[256];
    hp_builder *b1 = hp_builder_new("X"), *b2 = hp_builder_new("X");
    hp_builder_boundary(b1, s1, 4, 1, 0, HP_NONE, NULL, err, sizeof err);
    hp_builder_boundary(b1, s2, 4, 1, 0, HP_NONE, NULL, err, sizeof err);
    hp_builder_boundary(b2, s2, 4, 1, 0, HP_NONE, NULL, err, sizeof err);
    hp_builder_boundary(b2, s1, 4, 1, 0, HP_NONE, NULL, err, sizeof err);
    hp_component *c1 = finish(b1), *c2 = finish(b2);
    REQUIRE(c1 && c2 && c1->ncurves == c2->ncurves && c1->nverts == c2->nverts);
    int same = 1;
    for (uint32_t i = 0; i < c1->nverts; i++)
        same &= c1->verts[i].x == c2->verts[i].x && c1->verts[i].y == c2->verts[i].y;
    CHECK(same);
    CHECK(!(c1->flags & HP_COMP_PRESPLIT)); /* the two squares cross */
    hp_component_free(c1);
    hp_component_free(c2);
}

static void test_folds(void) {
    hp_builder *b = hp_builder_new("F");
    hp_vertex p[4] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
    int8_t st[4] = {0, 0, 1, 0}; /* the walk leaving (10,10) runs under the sheet */
    char err[256];
    CHECK(hp_builder_boundary(b, p, 4, 1, 0, HP_NONE, st, err, sizeof err) == 0);
    hp_component *c = finish(b);
    REQUIRE(c && c->nfolds == 1);
    /* (10,10)->(0,10) is walked backwards: stored as (0,10)->(10,10), covered at its end */
    const hp_fold *f = &c->folds[0];
    const hp_curve *cv = &c->curves[f->curve];
    CHECK(c->verts[cv->first + f->vertex].x == 10 && c->verts[cv->first + f->vertex].y == 10);
    CHECK(f->cover_before == 1 && f->cover_after == 0);
    hp_component_free(c);
}

static void test_rejects(void) {
    char err[256];
    hp_builder *b = hp_builder_new("R");
    hp_vertex p[3] = {{0, 0, 0}, {0, 0, 0}, {5, 0, 0}};
    CHECK(hp_builder_boundary(b, p, 3, 1, 0, HP_NONE, NULL, err, sizeof err) == HP_EINVAL);
    CHECK(hp_builder_boundary(b, p, 3, 0, 0, 0, NULL, err, sizeof err) == HP_EINVAL);
    CHECK(hp_builder_boundary(b, p, 3, 0, HP_NONE, HP_NONE, NULL, err, sizeof err) == HP_EINVAL);
    hp_vertex off[2] = {{0, 0, 0}, {HP_GRID_MAX + 1, 0, 0}};
    CHECK(hp_builder_aux(b, off, 2, err, sizeof err) == HP_EINVAL);
    hp_builder_free(b);
    hp_builder_free(NULL);
    hp_component_free(NULL);
}

int main(void) {
    test_runs_and_sides();
    test_order_independent();
    test_folds();
    test_rejects();
    return hp_test_report("test_build");
}
