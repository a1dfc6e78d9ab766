/* Bounding-volume hierarchy over mesh triangles (see hp_aabb.h). */
#include "hp_aabb.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LEAF_SIZE 4

typedef struct keyed {
    double key;
    uint32_t idx;
} keyed;

static int cmp_keyed(const void *x, const void *y) {
    const keyed *a = x, *b = y;
    if (a->key != b->key) return a->key < b->key ? -1 : 1;
    return a->idx < b->idx ? -1 : (a->idx > b->idx); /* total order: deterministic trees */
}

typedef struct build {
    hp_aabb *t;
    double *lo, *hi, *cen; /* per triangle, 3 each */
    keyed *key;            /* scratch for sorting one range */
} build;

static uint32_t build_node(build *b, uint32_t first, uint32_t count) {
    hp_aabb *t = b->t;
    uint32_t id = t->nnodes++;
    hp_aabb_node *n = &t->nodes[id];
    double clo[3], chi[3];
    for (int a = 0; a < 3; a++) {
        n->lo[a] = clo[a] = 1e300;
        n->hi[a] = chi[a] = -1e300;
    }
    for (uint32_t i = first; i < first + count; i++) {
        uint32_t tri = t->order[i];
        for (int a = 0; a < 3; a++) {
            if (b->lo[3 * tri + a] < n->lo[a]) n->lo[a] = b->lo[3 * tri + a];
            if (b->hi[3 * tri + a] > n->hi[a]) n->hi[a] = b->hi[3 * tri + a];
            if (b->cen[3 * tri + a] < clo[a]) clo[a] = b->cen[3 * tri + a];
            if (b->cen[3 * tri + a] > chi[a]) chi[a] = b->cen[3 * tri + a];
        }
    }
    if (count <= LEAF_SIZE) {
        n->first = first;
        n->count = count;
        n->right = 0;
        return id;
    }
    int axis = 0;
    for (int a = 1; a < 3; a++)
        if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
    for (uint32_t i = 0; i < count; i++) {
        b->key[i].idx = t->order[first + i];
        b->key[i].key = b->cen[3 * b->key[i].idx + axis];
    }
    qsort(b->key, count, sizeof *b->key, cmp_keyed);
    for (uint32_t i = 0; i < count; i++) t->order[first + i] = b->key[i].idx;
    uint32_t half = count / 2;
    n->count = 0;
    uint32_t l = build_node(b, first, half);
    uint32_t r = build_node(b, first + half, count - half);
    t->nodes[id].first = l;
    t->nodes[id].right = r;
    return id;
}

int hp_aabb_build(hp_aabb *t, const hp_mesh *m, char *err, size_t errlen) {
    memset(t, 0, sizeof *t);
    if (!m || m->nt == 0) {
        if (err) snprintf(err, errlen, "aabb: empty mesh");
        return -1;
    }
    build b = {t, NULL, NULL, NULL, NULL};
    size_t n = m->nt;
    /* A binary tree with at most n leaves has fewer than 2n nodes. */
    t->nodes = malloc(sizeof *t->nodes * 2 * n);
    t->order = malloc(sizeof *t->order * n);
    b.lo = malloc(sizeof(double) * 9 * n);
    b.key = malloc(sizeof *b.key * n);
    if (!t->nodes || !t->order || !b.lo || !b.key) {
        free(b.lo);
        free(b.key);
        hp_aabb_free(t);
        if (err) snprintf(err, errlen, "aabb: out of memory");
        return -2;
    }
    b.hi = b.lo + 3 * n;
    b.cen = b.lo + 6 * n;
    for (uint32_t i = 0; i < m->nt; i++) {
        t->order[i] = i;
        for (int a = 0; a < 3; a++) {
            double x0 = m->v[3 * m->tri[3 * i] + a], x1 = m->v[3 * m->tri[3 * i + 1] + a],
                   x2 = m->v[3 * m->tri[3 * i + 2] + a];
            double lo = x0 < x1 ? x0 : x1, hi = x0 > x1 ? x0 : x1;
            if (x2 < lo) lo = x2;
            if (x2 > hi) hi = x2;
            b.lo[3 * i + a] = lo;
            b.hi[3 * i + a] = hi;
            b.cen[3 * i + a] = (x0 + x1 + x2) / 3;
        }
    }
    t->ntri = m->nt;
    build_node(&b, 0, m->nt);
    free(b.lo);
    free(b.key);
    return 0;
}

void hp_aabb_free(hp_aabb *t) {
    if (!t) return;
    free(t->nodes);
    free(t->order);
    memset(t, 0, sizeof *t);
}

static int near(const hp_aabb_node *x, const hp_aabb_node *y, double margin) {
    for (int a = 0; a < 3; a++)
        if (x->lo[a] > y->hi[a] + margin || y->lo[a] > x->hi[a] + margin) return 0;
    return 1;
}

typedef struct walk {
    const hp_aabb *a, *b;
    double margin;
    hp_aabb_pair_fn fn;
    void *ctx;
    int self;
} walk;

static int visit(const walk *w, uint32_t ia, uint32_t ib) {
    const hp_aabb_node *na = &w->a->nodes[ia], *nb = &w->b->nodes[ib];
    if (!near(na, nb, w->margin)) return 0;
    if (w->self && ia == ib) {
        if (na->count) {
            for (uint32_t i = 0; i < na->count; i++)
                for (uint32_t j = i + 1; j < na->count; j++) {
                    uint32_t ta = w->a->order[na->first + i], tb = w->a->order[na->first + j];
                    int r = ta < tb ? w->fn(w->ctx, ta, tb) : w->fn(w->ctx, tb, ta);
                    if (r) return r;
                }
            return 0;
        }
        int r = visit(w, na->first, na->first);
        if (!r) r = visit(w, na->right, na->right);
        if (!r) r = visit(w, na->first, na->right);
        return r;
    }
    if (na->count && nb->count) {
        for (uint32_t i = 0; i < na->count; i++)
            for (uint32_t j = 0; j < nb->count; j++) {
                uint32_t ta = w->a->order[na->first + i], tb = w->b->order[nb->first + j];
                int r;
                if (w->self)
                    r = ta < tb ? w->fn(w->ctx, ta, tb) : w->fn(w->ctx, tb, ta);
                else
                    r = w->fn(w->ctx, ta, tb);
                if (r) return r;
            }
        return 0;
    }
    /* Descend the larger (or the only inner) node to keep the boxes balanced. */
    int split_a =
        nb->count ||
        (!na->count && (na->hi[0] - na->lo[0] + na->hi[1] - na->lo[1] + na->hi[2] - na->lo[2] >=
                        nb->hi[0] - nb->lo[0] + nb->hi[1] - nb->lo[1] + nb->hi[2] - nb->lo[2]));
    int r;
    if (split_a) {
        r = visit(w, na->first, ib);
        if (!r) r = visit(w, na->right, ib);
    } else {
        r = visit(w, ia, nb->first);
        if (!r) r = visit(w, ia, nb->right);
    }
    return r;
}

int hp_aabb_pairs(const hp_aabb *a, const hp_aabb *b, double margin, hp_aabb_pair_fn fn,
                  void *ctx) {
    if (!a || !b || !a->nnodes || !b->nnodes) return 0;
    walk w = {a, b, margin, fn, ctx, a == b};
    return visit(&w, 0, 0);
}
