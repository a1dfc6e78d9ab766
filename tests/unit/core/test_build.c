/*
 * test_build.c - decomposition of boundary walks into sorted x-monotone curves: monotone runs,
 * sides, dropped repeats, fold covers, canonical order, presplit detection and rejected input;
 * the segment pairs that presplit detection and splitting test, against all pairs.
 */
#include <stdlib.h>
#include <string.h>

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

/* Pairs reported by hp_component_segment_pairs, counted by global segment id. */
typedef struct pair_count {
    const hp_component *k;
    uint32_t *seg0; /* per curve: the id of its first segment */
    uint32_t nseg;
    uint8_t *count; /* nseg * nseg, [smaller id][larger id] */
    long calls;
} pair_count;

static int count_pair(void *ctx, uint32_t ca, uint32_t sa, uint32_t cb, uint32_t sb) {
    pair_count *pc = ctx;
    pc->calls++;
    if (pc->count) {
        uint32_t a = pc->seg0[ca] + sa, b = pc->seg0[cb] + sb, lo = a < b ? a : b;
        uint32_t hi = a < b ? b : a;
        if (pc->count[(size_t)lo * pc->nseg + hi] < 255) pc->count[(size_t)lo * pc->nseg + hi]++;
    }
    return 0;
}

static void seg_box(const hp_component *k, uint32_t c, uint32_t s, int32_t box[4]) {
    const hp_vertex *v = &k->verts[k->curves[c].first + s];
    box[0] = v[0].x < v[1].x ? v[0].x : v[1].x;
    box[1] = v[0].y < v[1].y ? v[0].y : v[1].y;
    box[2] = v[0].x < v[1].x ? v[1].x : v[0].x;
    box[3] = v[0].y < v[1].y ? v[1].y : v[0].y;
}

/* Every two segments of different boundary curves whose boxes meet are reported exactly once,
 * and no others but pairs that overlap in x; with more than 16 of those per segment, none. */
/* Returns whether the pairs were found by boxes (many pairs overlap in x). */
static int check_pairs_against_all(const hp_component *k, const char *what) {
    pair_count pc = {k, calloc(k->ncurves + 1, sizeof(uint32_t)), 0, NULL, 0};
    REQUIRE(pc.seg0);
    for (uint32_t c = 0; c < k->ncurves; c++) {
        pc.seg0[c] = pc.nseg;
        if (!(k->curves[c].flags & HP_CURVE_AUX) && k->curves[c].count)
            pc.nseg += k->curves[c].count - 1;
    }
    pc.count = calloc((size_t)pc.nseg * pc.nseg + 1, 1);
    REQUIRE(pc.count);
    CHECK(hp_component_segment_pairs(k, count_pair, &pc) == 0);
    /* pairs of segments (of any curves) whose x ranges overlap: the plain loop's steps */
    long xpairs = 0;
    for (uint32_t c = 0; c < k->ncurves; c++)
        for (uint32_t d = c; d < k->ncurves; d++) {
            if ((k->curves[c].flags | k->curves[d].flags) & HP_CURVE_AUX) continue;
            for (uint32_t s = 0; s + 1 < k->curves[c].count; s++)
                for (uint32_t t = c == d ? s + 1 : 0; t + 1 < k->curves[d].count; t++) {
                    int32_t a[4], b[4];
                    seg_box(k, c, s, a);
                    seg_box(k, d, t, b);
                    xpairs += a[0] <= b[2] && b[0] <= a[2];
                }
        }
    int dense = xpairs > 16L * pc.nseg;
    long missed = 0, twice = 0, extra = 0, boxes = 0;
    for (uint32_t c = 0; c < k->ncurves; c++)
        for (uint32_t d = c + 1; d < k->ncurves; d++) {
            if ((k->curves[c].flags | k->curves[d].flags) & HP_CURVE_AUX) continue;
            for (uint32_t s = 0; s + 1 < k->curves[c].count; s++)
                for (uint32_t t = 0; t + 1 < k->curves[d].count; t++) {
                    int32_t a[4], b[4];
                    seg_box(k, c, s, a);
                    seg_box(k, d, t, b);
                    int xs = a[0] <= b[2] && b[0] <= a[2];
                    int meet = xs && a[1] <= b[3] && b[1] <= a[3];
                    uint8_t n = pc.count[(size_t)(pc.seg0[c] + s) * pc.nseg + pc.seg0[d] + t];
                    boxes += meet;
                    missed += meet && n == 0;
                    twice += n > 1;
                    extra += !meet && n && (dense || !xs);
                }
        }
    printf("%s: %u segments, %ld pairs overlapping in x (%s), %ld of meeting boxes, %ld calls\n",
           what, pc.nseg, xpairs, dense ? "by boxes" : "the plain loop", boxes, pc.calls);
    CHECKF(boxes > 0 && missed == 0 && twice == 0 && extra == 0,
           "%s: %ld of %ld meeting pairs missed, %ld twice, %ld not meeting", what, missed, boxes,
           twice, extra);
    free(pc.seg0);
    free(pc.count);
    return dense;
}

static uint32_t next_rand(unsigned *seed, uint32_t below) {
    *seed = *seed * 1103515245u + 12345u;
    return (*seed >> 8) % below;
}

/* n triangles up to 200 units across, scattered over a square `span` wide. */
static hp_component *random_triangles(unsigned *seed, int n, uint32_t span) {
    hp_builder *b = hp_builder_new("P");
    char err[256];
    for (int i = 0; i < n;) {
        int32_t bx = (int32_t)next_rand(seed, span), by = (int32_t)next_rand(seed, span);
        hp_vertex t[3];
        for (int j = 0; j < 3; j++)
            t[j] = (hp_vertex){bx + (int32_t)next_rand(seed, 200),
                               by + (int32_t)next_rand(seed, 200), 0};
        int64_t o = (int64_t)(t[1].x - t[0].x) * (t[2].y - t[0].y) -
                    (int64_t)(t[1].y - t[0].y) * (t[2].x - t[0].x);
        if (o == 0) continue;
        if (o < 0) { /* counter-clockwise: the surface on the left */
            hp_vertex x = t[1];
            t[1] = t[2];
            t[2] = x;
        }
        REQUIRE(hp_builder_boundary(b, t, 3, 1, 0, HP_NONE, NULL, err, sizeof err) == 0);
        i++;
    }
    return finish(b);
}

static void test_segment_pairs(void) {
    unsigned seed = 7;
    int by_boxes = 0;
    for (int round = 0; round < 6; round++) {
        /* dense ones by boxes, sparse ones by the plain loop */
        hp_component *big = random_triangles(&seed, 300, 200u << round);
        hp_component *small = random_triangles(&seed, 60, 100u << round);
        REQUIRE(big && small);
        by_boxes += check_pairs_against_all(big, "300 random triangles");
        by_boxes += check_pairs_against_all(small, "60 random triangles");
        hp_component_free(big);
        hp_component_free(small);
    }
    CHECKF(by_boxes > 2 && by_boxes < 10, "%d of 12 components by boxes", by_boxes);
    /* thousands of stacked strips, all overlapping in x: a pair per strip's two corners, not
     * every pair of their 8,000 segments */
    hp_builder *b = hp_builder_new("S");
    char err[256];
    const int strips = 2000;
    for (int i = 0; i < strips; i++) {
        hp_vertex r[4] = {{0, 3 * i, 0}, {1000, 3 * i, 0}, {1000, 3 * i + 1, 0}, {0, 3 * i + 1, 0}};
        REQUIRE(hp_builder_boundary(b, r, 4, 1, 0, HP_NONE, NULL, err, sizeof err) == 0);
    }
    hp_component *k = finish(b);
    REQUIRE(k);
    pair_count pc = {k, NULL, 0, NULL, 0};
    CHECK(hp_component_segment_pairs(k, count_pair, &pc) == 0);
    CHECKF(pc.calls == 2 * strips, "%d strips: %ld pairs", strips, pc.calls);
    CHECK(k->flags & HP_COMP_PRESPLIT);
    hp_component_free(k);
}

int main(void) {
    test_runs_and_sides();
    test_order_independent();
    test_folds();
    test_rejects();
    test_segment_pairs();
    return hp_test_report("test_build");
}
