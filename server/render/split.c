/*
 * split.c - splitting a component's boundary curves where they meet each other (hp_build.h).
 *
 * A component whose own boundaries cross (a curled finger whose tip lies over its base) would
 * make every render find those crossings again and test every pair of its curves that come to
 * be neighbours. Splitting both curves at each meeting point once, here, lets the component
 * carry HP_COMP_PRESPLIT: the sweep then never tests two of its boundaries against each other.
 *
 * A crossing of two segments is a rational point; the shared vertex must be a grid point, so it
 * is the crossing rounded to the nearest one (at most half a unit away in x and in y), and each
 * curve gets a vertex there with its own depth, interpolated along its segment. Both curves
 * stay x-monotone because the vertex goes in only where it lies strictly between the segment's
 * ends in sweep order. An end of one segment lying inside another (a T-junction) becomes a
 * vertex of the other as it is. Moving a segment by the rounding can make it meet a third one,
 * so the split is repeated on its result; it gives up (returns no component) when a pass
 * leaves meetings it cannot split (collinear overlaps, a rounded point outside a segment's
 * range) or after a few passes.
 */
#include <stdlib.h>
#include <string.h>

#include "exact.h"
#include "hp_build.h"

#define SPLIT_PASSES 4

typedef struct cut { /* a vertex to insert into segment `seg` of curve `curve` */
    uint32_t curve, seg;
    hp_vertex v;
} cut;

typedef struct cuts {
    cut *a;
    size_t n, cap;
} cuts;

static int cut_cmp(const void *pa, const void *pb) {
    const cut *a = pa, *b = pb;
    if (a->curve != b->curve) return a->curve < b->curve ? -1 : 1;
    if (a->seg != b->seg) return a->seg < b->seg ? -1 : 1;
    return hp_vert_cmp(&a->v, &b->v);
}

/* Largest integer not above n / d (d > 0). */
static hp_i128 floor_div(hp_i128 n, hp_i128 d) {
    hp_i128 q = n / d;
    return n % d != 0 && n < 0 ? q - 1 : q;
}

/* Nearest integer to n / d (d > 0), halves rounded up. */
static int64_t round_div(hp_i128 n, hp_i128 d) {
    hp_i128 t = 2 * n + d, q = t / (2 * d);
    if (t % (2 * d) != 0 && t < 0) q--; /* floor */
    return (int64_t)q;
}

/* Point (x, y) on segment a->b, with the depth of the segment there. */
static hp_vertex on_segment(const hp_vertex *a, const hp_vertex *b, int32_t x, int32_t y) {
    int64_t ext = b->x != a->x ? (int64_t)b->x - a->x : (int64_t)b->y - a->y;
    int64_t at = b->x != a->x ? (int64_t)x - a->x : (int64_t)y - a->y;
    int64_t z = a->z + round_div((hp_i128)((int64_t)b->z - a->z) * at, ext);
    hp_vertex v = {x, y, (int32_t)z};
    return v;
}

/* Whether grid point (x, y) can be a vertex of segment a-b: strictly between its ends in sweep
 * order (so the curve stays x-monotone) or one of them. */
static int fits(const hp_vertex *a, const hp_vertex *b, int32_t x, int32_t y) {
    hp_vertex p = {x, y, 0};
    return hp_vert_cmp(a, &p) <= 0 && hp_vert_cmp(&p, b) <= 0;
}

/* The shared vertex for the crossing q of segments a-b and c-d: q rounded to the grid if that
 * fits both, else the nearest other corner of q's grid cell that does. Near the end of a steep
 * segment the rounded point can lie outside it in sweep order (the same x as its end, beyond it
 * in y) while the next column is inside. 0 and the point, or 1 if no corner fits. */
static int pick_point(const hp_pt *q, const hp_vertex *a, const hp_vertex *b, const hp_vertex *c,
                      const hp_vertex *d, int32_t *x, int32_t *y) {
    *x = (int32_t)round_div(q->x, q->w);
    *y = (int32_t)round_div(q->y, q->w);
    if (fits(a, b, *x, *y) && fits(c, d, *x, *y)) return 0;
    hp_i128 fx = floor_div(q->x, q->w), fy = floor_div(q->y, q->w);
    int32_t cx[4], cy[4];
    hp_i128 d2[4];
    int n = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            hp_i128 px = fx + i, py = fy + j;
            hp_i128 ex = px * q->w - q->x, ey = py * q->w - q->y;
            if ((i && fx * q->w == q->x) || (j && fy * q->w == q->y)) continue; /* on the line */
            cx[n] = (int32_t)px, cy[n] = (int32_t)py, d2[n] = ex * ex + ey * ey;
            n++;
        }
    int best = -1;
    for (int k = 0; k < n; k++)
        if (fits(a, b, cx[k], cy[k]) && fits(c, d, cx[k], cy[k]) && (best < 0 || d2[k] < d2[best]))
            best = k;
    if (best < 0) return 1;
    *x = cx[best];
    *y = cy[best];
    return 0;
}

static int add_cut(cuts *c, uint32_t curve, uint32_t s, hp_vertex v) {
    if (c->n == c->cap) {
        size_t cap = c->cap ? 2 * c->cap : 64;
        cut *na = realloc(c->a, cap * sizeof *na);
        if (!na) return HP_ENOMEM;
        c->a = na;
        c->cap = cap;
    }
    c->a[c->n++] = (cut){curve, s, v};
    return 0;
}

/* The cuts for one pair of segments a-b and c-d of different curves: 0, HP_ENOMEM, or 1 when
 * they meet in a way this file cannot split. */
static int pair_cuts(cuts *out, uint32_t ci, uint32_t si, uint32_t cj, uint32_t sj,
                     const hp_vertex *a, const hp_vertex *c) {
    const hp_vertex *b = a + 1, *d = c + 1;
    hp_pt q;
    if (!hp_seg_intersect(a, b, c, d, &q)) {
        /* parallel: collinear overlaps cannot be split into shared points here */
        int64_t cr = hp_cross((int64_t)b->x - a->x, (int64_t)b->y - a->y, (int64_t)d->x - c->x,
                              (int64_t)d->y - c->y);
        if (cr != 0) return 0;
        hp_pt pc = hp_pt_of(c->x, c->y);
        if (hp_orient(a, b, &pc) != 0) return 0;
        int disjoint = hp_vert_cmp(b, c) <= 0 || hp_vert_cmp(d, a) <= 0;
        return disjoint ? 0 : 1;
    }
    int32_t x, y;
    if (pick_point(&q, a, b, c, d, &x, &y)) return 1;
    hp_vertex p = {x, y, 0};
    int at_ab = hp_vert_cmp(&p, a) == 0 || hp_vert_cmp(&p, b) == 0;
    int at_cd = hp_vert_cmp(&p, c) == 0 || hp_vert_cmp(&p, d) == 0;
    if (at_ab && at_cd) return 0; /* a shared end: nothing to split */
    if (!at_ab && add_cut(out, ci, si, on_segment(a, b, x, y))) return HP_ENOMEM;
    if (!at_cd && add_cut(out, cj, sj, on_segment(c, d, x, y))) return HP_ENOMEM;
    return 0;
}

typedef struct find_ctx {
    const hp_component *k;
    cuts *out;
} find_ctx;

static int pair_fn(void *vctx, uint32_t ci, uint32_t si, uint32_t cj, uint32_t sj) {
    const find_ctx *f = vctx;
    const hp_vertex *a = &f->k->verts[f->k->curves[ci].first + si];
    const hp_vertex *c = &f->k->verts[f->k->curves[cj].first + sj];
    return pair_cuts(f->out, ci, si, cj, sj, a, c);
}

/* Every cut that the component's boundary curves need; 1 if some meeting cannot be split. */
static int find_cuts(const hp_component *k, cuts *out) {
    find_ctx f = {k, out};
    return hp_component_segment_pairs(k, pair_fn, &f);
}

/* The component with the (sorted, distinct) cuts inserted; folds keep their vertices. */
static hp_component *apply_cuts(const hp_component *k, const cut *c, size_t nc) {
    size_t nv = k->nverts + nc, nl = strlen(k->name) + 1;
    size_t size = sizeof(hp_component) + k->ncurves * sizeof(hp_curve) + nv * sizeof(hp_vertex) +
                  k->nfolds * sizeof(hp_fold) + nv * sizeof(hp_vevent) + nl + 16;
    char *blk = calloc(1, size);
    if (!blk) return NULL;
    hp_component *o = (hp_component *)blk;
    hp_curve *curves = (hp_curve *)(o + 1);
    hp_vertex *verts = (hp_vertex *)(curves + k->ncurves);
    hp_fold *folds = (hp_fold *)(verts + nv);
    hp_vevent *events = (hp_vevent *)(folds + k->nfolds);
    char *name = (char *)(events + nv);
    memcpy(name, k->name, nl);
    memcpy(folds, k->folds, k->nfolds * sizeof *folds);
    uint32_t w = 0;
    size_t ci = 0;
    for (uint32_t i = 0; i < k->ncurves; i++) {
        const hp_curve *q = &k->curves[i];
        curves[i] = *q;
        curves[i].first = w;
        uint32_t f = 0; /* a curve's folds are in vertex order, at most one per vertex */
        for (uint32_t j = 0; j < q->count; j++) {
            uint32_t before = w - curves[i].first - j; /* vertices inserted before vertex j */
            for (; f < q->fold_count && k->folds[q->fold_first + f].vertex <= j; f++)
                folds[q->fold_first + f].vertex = j + before;
            verts[w++] = k->verts[q->first + j];
            for (; ci < nc && c[ci].curve == i && c[ci].seg == j; ci++) verts[w++] = c[ci].v;
        }
        curves[i].count = w - curves[i].first;
    }
    o->name = name;
    o->curves = curves;
    o->verts = verts;
    o->folds = folds;
    o->ncurves = k->ncurves;
    o->nverts = w;
    o->nfolds = k->nfolds;
    hp_component_bbox(o);
    /* out of memory (HP_ENOMEM) gives no flag: the sweep then tests every pair */
    o->flags = hp_component_presplit(o) == 1 ? HP_COMP_PRESPLIT : 0;
    if (hp_component_events(o, events) == 0) { /* else a render merges the curves themselves */
        o->events = events;
        o->nevents = (uint32_t)hp_component_nevents(o);
    }
    return o;
}

/* One pass: the component with this pass's cuts (or a copy of it without any); NULL on a meeting
 * that cannot be split or out of memory (*rc says which). */
static hp_component *split_pass(const hp_component *k, int *rc) {
    cuts c = {0};
    *rc = find_cuts(k, &c);
    hp_component *o = NULL;
    if (*rc == 0) {
        qsort(c.a, c.n, sizeof *c.a, cut_cmp);
        size_t n = 0; /* distinct cuts: two meetings can round to one point */
        for (size_t i = 0; i < c.n; i++)
            if (n == 0 || cut_cmp(&c.a[n - 1], &c.a[i]) != 0) c.a[n++] = c.a[i];
        o = apply_cuts(k, c.a, n);
        if (!o) *rc = HP_ENOMEM;
    }
    free(c.a);
    return o;
}

int hp_component_split(const hp_component *k, hp_component **out) {
    *out = NULL;
    if (k->flags & HP_COMP_PRESPLIT) return 0;
    const hp_component *cur = k;
    hp_component *next = NULL;
    int rc = 0;
    for (int pass = 0; pass < SPLIT_PASSES; pass++) {
        next = split_pass(cur, &rc);
        if (cur != k) hp_component_free((hp_component *)cur);
        if (!next) break;
        if (next->flags & HP_COMP_PRESPLIT) {
            *out = next;
            return 0;
        }
        cur = next;
    }
    if (next) hp_component_free(next);
    return rc == HP_ENOMEM ? HP_ENOMEM : 0;
}
