/*
 * polygons.c - runtime step 4: visible polygon reconstruction.
 *
 * In:  the arrangement graph with the QI of every piece (qi.c).
 * Out: the result polygons (r->out_*): one per connected visible region of a surface, outer ring
 *      counter-clockwise, holes clockwise, in canonical order.
 *
 * First the surface lists: the faces of the graph are the cycles of half-edges (the face on the
 * left of each; at a node the next half-edge is the one clockwise of the arriving one), and the
 * face west of each seed node has the empty list. Crossing an edge from one face to the next
 * removes the surfaces of the side left behind at their QI (deepest first) and inserts those of
 * the side entered at theirs (nearest first). A breadth-first traversal over faces computes every
 * face's list once and checks it on every other edge that reaches the face, so inconsistent
 * input is reported instead of drawn. The paper keeps a list per wedge around each node; a face is
 * a union of such wedges, which is the same information with less work.
 *
 * Then the rings: a face shows the first surface of its list that is not hidden (hp_scene), and a
 * half-edge bounds surface S when the face on its left shows S and the face on its right does
 * not. Walking such half-edges while keeping S on the left (turning as
 * far clockwise as possible at each node) traces each face-connected region's boundary; walks that
 * pass a node twice are split there into simple rings, and a ring's orientation is the sign of its
 * turn at its smallest vertex, which is exact. Regions are faces joined by edges with the same
 * visible surface on both sides (union-find); each has one counter-clockwise ring and its holes.
 */
#define _GNU_SOURCE /* qsort_r */
#include <stdlib.h>
#include <string.h>

#include "render_int.h"

typedef struct layer {
    int32_t surf;
    uint32_t comp;
} layer;

typedef struct ring_rec {
    uint32_t comp_root;
    uint32_t first, count; /* half-edges in rw->ring_he */
    uint32_t min_node;
    int ccw;
} ring_rec;

typedef struct poly_ws {
    uint32_t *face;    /* per half-edge: its left face */
    uint32_t *next;    /* per half-edge: next half-edge of its face */
    uint32_t *face_he; /* per face: one half-edge */
    size_t face_cap, next_cap, face_he_cap;
    uint32_t nfaces;
    uint32_t *list_off, *list_len;
    size_t list_off_cap, list_len_cap;
    layer *pool;
    size_t pool_cap;
    uint32_t npool;
    layer *tmp;
    size_t tmp_cap;
    uint32_t *queue;
    size_t queue_cap;
    uint8_t *face_done; /* per face: all its half-edges crossed */
    size_t face_done_cap;
    int32_t *top;
    size_t top_cap;
    uint32_t *uf;
    size_t uf_cap;
    uint8_t *used;
    size_t used_cap;
    uint32_t *walk, *stack, *node_pos;
    size_t walk_cap, stack_cap, node_pos_cap;
    uint32_t *ring_he;
    size_t ring_he_cap;
    uint32_t nring_he;
    ring_rec *rings;
    size_t rings_cap;
    uint32_t nrings;
    uint32_t *order;
    size_t order_cap;
    int resort; /* emit: an outer ring was rounded, so polygons are sorted again by doubles */
    struct poly_key *keys;
    size_t keys_cap;
    struct op *ops; /* cross_edge: a bundle's removals and insertions */
    size_t ops_cap;
    uint32_t *comp_mark; /* note_list: per component, the last face (+1) that holds it */
    size_t comp_mark_cap;
    uint32_t flat_face, flat_comp; /* the first face a planar component covers twice; which one */
    uint32_t *rounded;             /* emit_ring: positions of the ring's rounded points */
    size_t rounded_cap;
    double *check_xy; /* HP_RENDER_SELF_CHECK: two copies of a ring being repaired */
    size_t check_xy_cap;
} poly_ws;

/* ---- half-edges ---- */

static inline uint32_t he_origin(const hp_renderer_int *r, uint32_t h) {
    const hp_edge *e = &r->edges[h >> 1];
    return (h & 1) ? e->head : e->tail;
}

/* The half-edge leaving node v along rotation slot t. */
static inline uint32_t he_out(const hp_renderer_int *r, uint32_t v, uint32_t t) {
    uint32_t e = hp_rot_edge(r, &r->nodes[v], t);
    return 2 * e + (r->edges[e].tail == v ? 0 : 1);
}

static inline uint32_t he_next(const hp_renderer_int *r, uint32_t h) {
    const hp_edge *e = &r->edges[h >> 1];
    uint32_t v = (h & 1) ? e->tail : e->head;
    uint32_t s = (h & 1) ? e->slot_tail : e->slot_head;
    uint32_t d = r->nodes[v].deg;
    return he_out(r, v, s ? s - 1 : d - 1);
}

/* Direction of half-edge h where it leaves its origin, and where it arrives at its destination. */
static void he_dir_out(const hp_renderer_int *r, uint32_t h, int64_t *dx, int64_t *dy) {
    const hp_edge *e = &r->edges[h >> 1];
    *dx = (h & 1) ? -(int64_t)e->hdx : e->dx;
    *dy = (h & 1) ? -(int64_t)e->hdy : e->dy;
}
static void he_dir_in(const hp_renderer_int *r, uint32_t h, int64_t *dx, int64_t *dy) {
    const hp_edge *e = &r->edges[h >> 1];
    *dx = (h & 1) ? -(int64_t)e->dx : e->hdx;
    *dy = (h & 1) ? -(int64_t)e->dy : e->hdy;
}

/* ---- faces and surface lists ---- */

static int label_faces(hp_renderer_int *r, poly_ws *w) {
    uint32_t nh = 2 * r->nedges;
    if (hp_grow(&w->face, &w->face_cap, nh + 1, sizeof *w->face) ||
        hp_grow(&w->next, &w->next_cap, nh + 1, sizeof *w->next))
        return HP_ENOMEM;
    for (uint32_t h = 0; h < nh; h++) {
        w->face[h] = UINT32_MAX;
        w->next[h] = he_next(r, h);
    }
    w->nfaces = 0;
    for (uint32_t h = 0; h < nh; h++) {
        if (w->face[h] != UINT32_MAX) continue;
        if (hp_grow(&w->face_he, &w->face_he_cap, w->nfaces + 1, sizeof *w->face_he))
            return HP_ENOMEM;
        w->face_he[w->nfaces] = h;
        for (uint32_t g = h; w->face[g] == UINT32_MAX; g = w->next[g]) w->face[g] = w->nfaces;
        w->nfaces++;
    }
    return 0;
}

static int bad_list(hp_renderer_int *r, uint32_t h, const char *what) {
    const hp_edge *e = &r->edges[h >> 1];
    char name[HP_CURVE_NAME_LEN], at[64];
    hp_curve_name(r, r->pieces[e->piece_first].curve, name, sizeof name);
    return hp_fail(r, HP_ETOPOLOGY, "inconsistent surface list at the edge from %s on %s: %s",
                   hp_node_xy(r, e->tail, at, sizeof at), name, what);
}

/* A face no path from outside reaches: named by a curve on its boundary and a node there. */
static int unreachable(hp_renderer_int *r, uint32_t h) {
    const hp_edge *e = &r->edges[h >> 1];
    char name[HP_CURVE_NAME_LEN], at[64];
    hp_curve_name(r, r->pieces[e->piece_first].curve, name, sizeof name);
    return hp_fail(r, HP_ECONNECT,
                   "the region beside %s at %s is not reachable from outside the scene", name,
                   hp_node_xy(r, he_origin(r, h), at, sizeof at));
}

typedef struct op {
    int32_t q;
    uint32_t idx; /* position in the bundle: equal depths keep the bundle's order */
    layer l;
} op;

static int op_deeper_first(const void *pa, const void *pb) {
    const op *a = pa, *b = pb;
    if (a->q != b->q) return a->q > b->q ? -1 : 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

static int op_nearer_first(const void *pa, const void *pb) {
    const op *a = pa, *b = pb;
    if (a->q != b->q) return a->q < b->q ? -1 : 1;
    return (a->idx > b->idx) - (a->idx < b->idx);
}

/* Insertion sort for the usual bundle of two or three pieces; qsort for the long bundles of
 * many collinear curves, which would otherwise cost the square of their size per edge. */
static void sort_ops(op *o, uint32_t n, int (*cmp)(const void *, const void *)) {
    if (n > 16) {
        qsort(o, n, sizeof *o, cmp);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        op x = o[i];
        uint32_t j = i;
        for (; j > 0 && cmp(&o[j - 1], &x) > 0; j--) o[j] = o[j - 1];
        o[j] = x;
    }
}

/* Whether the list w->tmp of len layers holds the removed layer at its depth. */
static int removal_fits(const poly_ws *w, const op *o, uint32_t len) {
    return o->q >= 0 && (uint32_t)o->q < len && w->tmp[o->q].surf == o->l.surf &&
           w->tmp[o->q].comp == o->l.comp;
}

static int distinct_depths(const op *o, uint32_t n) {
    for (uint32_t i = 1; i < n; i++)
        if (o[i].q == o[i - 1].q) return 0;
    return 1;
}

/* The same result in one pass each: with distinct depths, removals taken deepest first never
 * move a shallower one, and insertions taken nearest first land exactly at their depth. */
static int apply_merged(poly_ws *w, const op *rm, uint32_t nr, const op *is, uint32_t ni,
                        uint32_t *len) {
    for (uint32_t i = 0; i < nr; i++)
        if (!removal_fits(w, &rm[i], *len)) return 1;
    uint32_t k = 0, next = nr; /* rm[next - 1] is the shallowest removal left */
    for (uint32_t i = 0; i < *len; i++) {
        if (next > 0 && (uint32_t)rm[next - 1].q == i) {
            next--;
            continue;
        }
        w->tmp[k++] = w->tmp[i];
    }
    for (uint32_t i = 0; i < ni; i++)
        if (is[i].q < 0 || (uint32_t)is[i].q > k + i) return 2;
    for (uint32_t dst = k + ni, src = k, j = ni; j > 0;) { /* merge from the back */
        dst--;
        if ((uint32_t)is[j - 1].q == dst)
            w->tmp[dst] = is[--j].l;
        else
            w->tmp[dst] = w->tmp[--src];
    }
    *len = k + ni;
    return 0;
}

/* Crossing half-edge h from its left face to its right face: list `in` (n) -> w->tmp. */
static int cross_edge(hp_renderer_int *r, poly_ws *w, uint32_t h, const layer *in, uint32_t n,
                      uint32_t *nout) {
    const hp_edge *e = &r->edges[h >> 1];
    int forward = !(h & 1); /* the left of a forward half-edge is the pieces' above side */
    if (hp_grow(&w->tmp, &w->tmp_cap, n + e->npieces + 1, sizeof *w->tmp)) return HP_ENOMEM;
    uint32_t len = n;
    if (e->npieces == 1) { /* the usual edge: one curve, at most one removal and one insertion */
        const hp_piece *pc = &r->pieces[e->piece_first];
        const hp_gcurve *g = &r->curves[pc->curve];
        int32_t leave = forward ? g->above : g->below, enter = forward ? g->below : g->above;
        int32_t ql = forward ? pc->q_above : pc->q_below, qe = forward ? pc->q_below : pc->q_above;
        uint32_t skip = UINT32_MAX;
        if (leave != HP_NONE) {
            if (ql < 0 || (uint32_t)ql >= n || in[ql].surf != leave || in[ql].comp != g->comp)
                return bad_list(r, h, "a boundary leaves a surface that is not at its depth there");
            skip = (uint32_t)ql;
        }
        /* lists are a few layers deep: plain loops, not library calls sized at run time */
        len = 0;
        for (uint32_t i = 0; i < n; i++)
            if (i != skip) w->tmp[len++] = in[i];
        if (enter != HP_NONE) {
            if (qe < 0 || (uint32_t)qe > len)
                return bad_list(r, h, "a boundary enters a surface below the bottom of the list");
            for (uint32_t i = len; i > (uint32_t)qe; i--) w->tmp[i] = w->tmp[i - 1];
            w->tmp[qe] = (layer){enter, g->comp};
            len++;
        }
        *nout = len;
        return 0;
    }
    if (n) memcpy(w->tmp, in, n * sizeof *in);
    if (hp_grow(&w->ops, &w->ops_cap, 2 * (size_t)e->npieces, sizeof *w->ops)) return HP_ENOMEM;
    op *rm = w->ops, *is = w->ops + e->npieces;
    uint32_t nr = 0, ni = 0;
    for (uint32_t i = 0; i < e->npieces; i++) {
        const hp_piece *pc = &r->pieces[e->piece_first + i];
        const hp_gcurve *g = &r->curves[pc->curve];
        int32_t leave = forward ? g->above : g->below, enter = forward ? g->below : g->above;
        int32_t ql = forward ? pc->q_above : pc->q_below, qe = forward ? pc->q_below : pc->q_above;
        if (leave != HP_NONE) rm[nr++] = (op){ql, i, {leave, g->comp}};
        if (enter != HP_NONE) is[ni++] = (op){qe, i, {enter, g->comp}};
    }
    /* removals deepest first, insertions nearest first */
    sort_ops(rm, nr, op_deeper_first);
    sort_ops(is, ni, op_nearer_first);
    /* Two surfaces entering (or leaving) at one depth along a shared edge are two sheets that
     * meet there with nothing to order them: applied one after the other, the answer would
     * depend on the order of the curves. */
    if (!distinct_depths(rm, nr) || !distinct_depths(is, ni))
        return bad_list(r, h, "two surfaces at one depth along a shared edge");
    int rc = apply_merged(w, rm, nr, is, ni, &len);
    if (rc == 1) rc = bad_list(r, h, "a boundary leaves a surface that is not at its depth there");
    if (rc == 2) rc = bad_list(r, h, "a boundary enters a surface below the bottom of the list");
    *nout = len;
    return rc;
}

static int same_list(const layer *a, const layer *b, uint32_t n) {
    for (uint32_t i = 0; i < n; i++)
        if (a[i].surf != b[i].surf || a[i].comp != b[i].comp) return 0;
    return 1;
}

/* What a face's list decides once it is known: the surface the face shows (the first of its list
 * that is not hidden), and whether a planar component covers it twice (one stamp per component
 * and face, so linear in the lists' total length however deep they are; the first such face in
 * face order is reported once every face is known, as other defects come first). */
static void note_list(hp_renderer_int *r, poly_ws *w, uint32_t f, const layer *l, uint32_t n) {
    const uint8_t *hidden = r->scene->hidden;
    uint32_t k = 0;
    if (hidden)
        while (k < n && hidden[l[k].surf]) k++;
    w->top[f] = k < n ? l[k].surf : HP_NONE;
    if (f >= w->flat_face) return;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t c = l[i].comp;
        if (!r->comp_flat[c]) continue;
        if (w->comp_mark[c] == f + 1) {
            w->flat_face = f;
            w->flat_comp = c;
            return;
        }
        w->comp_mark[c] = f + 1;
    }
}

static int set_list(hp_renderer_int *r, poly_ws *w, uint32_t f, const layer *l, uint32_t n) {
    if (hp_grow(&w->pool, &w->pool_cap, w->npool + n + 1, sizeof *w->pool)) return HP_ENOMEM;
    if (n) memcpy(w->pool + w->npool, l, n * sizeof *l);
    w->list_off[f] = w->npool;
    w->list_len[f] = n;
    w->npool += n;
    note_list(r, w, f, l, n);
    return 0;
}

/* Only the lists of faces not yet done are read again, and faces get their lists in the order
 * they are queued, so the pool is a queue too: the lists before the face being done are dropped
 * once they are at least as many entries as the rest and as the faces queued. The pool then
 * holds the traversal's front, not every face's list (n squares that all cross each other have
 * n^2 faces up to n deep). */
static void drop_done_lists(poly_ws *w, uint32_t f, uint32_t qh, uint32_t qt) {
    uint32_t dead = w->list_off[f];
    if (dead < 4096 || dead < w->npool - dead || dead < qt - qh) return;
    memmove(w->pool, w->pool + dead, (w->npool - dead) * sizeof *w->pool);
    w->npool -= dead;
    w->list_off[f] -= dead;
    for (uint32_t i = qh; i < qt; i++) w->list_off[w->queue[i]] -= dead;
}

static int surface_lists(hp_renderer_int *r, poly_ws *w) {
    uint32_t nf = w->nfaces, nc = r->scene->ncomponents;
    if (hp_grow(&w->list_off, &w->list_off_cap, nf + 1, sizeof *w->list_off) ||
        hp_grow(&w->list_len, &w->list_len_cap, nf + 1, sizeof *w->list_len) ||
        hp_grow(&w->queue, &w->queue_cap, nf + 1, sizeof *w->queue) ||
        hp_grow(&w->face_done, &w->face_done_cap, nf + 1, 1) ||
        hp_grow(&w->top, &w->top_cap, nf + 1, sizeof *w->top) ||
        hp_grow(&w->comp_mark, &w->comp_mark_cap, nc + 1, sizeof *w->comp_mark))
        return HP_ENOMEM;
    for (uint32_t f = 0; f < nf; f++) w->list_len[f] = UINT32_MAX;
    memset(w->face_done, 0, nf);
    memset(w->comp_mark, 0, nc * sizeof *w->comp_mark);
    w->flat_face = UINT32_MAX;
    w->npool = 0;
    uint32_t qh = 0, qt = 0;
    for (uint32_t s = 0; s < r->nseeds; s++) {
        uint32_t v = r->seed_nodes[s];
        uint32_t f = w->face[he_out(r, v, r->nodes[v].deg - 1)];
        if (w->list_len[f] == UINT32_MAX) {
            if (set_list(r, w, f, NULL, 0)) return HP_ENOMEM;
            w->queue[qt++] = f;
        } else if (w->list_len[f] != 0) {
            return bad_list(r, he_out(r, v, r->nodes[v].deg - 1), "the outside is covered");
        }
    }
    while (qh < qt) {
        uint32_t f = w->queue[qh++];
        drop_done_lists(w, f, qh, qt);
        uint32_t h = w->face_he[f];
        do {
            uint32_t g = w->face[h ^ 1], n = 0;
            /* Crossing back over an edge undoes crossing it (the same surfaces at the same
             * depths), so an edge already crossed from its other face has nothing to check. */
            if (w->face_done[g]) {
                h = w->next[h];
                continue;
            }
            int rc = cross_edge(r, w, h, w->pool + w->list_off[f], w->list_len[f], &n);
            if (rc) return rc;
            if (w->list_len[g] == UINT32_MAX) {
                if (set_list(r, w, g, w->tmp, n)) return HP_ENOMEM;
                w->queue[qt++] = g;
            } else if (w->list_len[g] != n || !same_list(w->pool + w->list_off[g], w->tmp, n)) {
                return bad_list(r, h, "two paths give different depth orders");
            }
            h = w->next[h];
        } while (h != w->face_he[f]);
        w->face_done[f] = 1;
    }
    for (uint32_t f = 0; f < nf; f++)
        if (w->list_len[f] == UINT32_MAX) return unreachable(r, w->face_he[f]);
    if (w->flat_face != UINT32_MAX)
        return hp_fail(r, HP_ETOPOLOGY,
                       "component '%s': its surface overlaps itself (a planar component covers a "
                       "region twice)",
                       r->comps[w->flat_comp]->name);
    return 0;
}

/* ---- regions and rings ---- */

static uint32_t uf_find(uint32_t *uf, uint32_t x) {
    while (uf[x] != x) {
        uf[x] = uf[uf[x]];
        x = uf[x];
    }
    return x;
}

static int is_boundary(const poly_ws *w, uint32_t h) {
    int32_t s = w->top[w->face[h]];
    return s != HP_NONE && w->top[w->face[h ^ 1]] != s;
}

/* Next half-edge of the region's boundary walk: turn clockwise from the twin at the node. */
static uint32_t walk_next(const hp_renderer_int *r, const poly_ws *w, uint32_t h) {
    const hp_edge *e = &r->edges[h >> 1];
    uint32_t v = (h & 1) ? e->tail : e->head;
    uint32_t s = (h & 1) ? e->slot_tail : e->slot_head;
    uint32_t d = r->nodes[v].deg;
    for (uint32_t k = 1; k < d; k++) { /* slots s-1, s-2, ... clockwise, wrapping once */
        uint32_t g = he_out(r, v, s >= k ? s - k : s + d - k);
        if (is_boundary(w, g)) return g;
    }
    return UINT32_MAX;
}

static int add_ring(hp_renderer_int *r, poly_ws *w, uint32_t root, const uint32_t *he, uint32_t n) {
    if (hp_grow(&w->rings, &w->rings_cap, w->nrings + 1, sizeof *w->rings) ||
        hp_grow(&w->ring_he, &w->ring_he_cap, w->nring_he + n, sizeof *w->ring_he))
        return HP_ENOMEM;
    ring_rec *rr = &w->rings[w->nrings++];
    rr->comp_root = root;
    rr->first = w->nring_he;
    rr->count = n;
    memcpy(w->ring_he + w->nring_he, he, n * sizeof *he);
    w->nring_he += n;
    /* orientation from the turn at the smallest vertex (node ids are in lexicographic order) */
    uint32_t best = 0;
    for (uint32_t i = 1; i < n; i++)
        if (he_origin(r, he[i]) < he_origin(r, he[best])) best = i;
    rr->min_node = he_origin(r, he[best]);
    int64_t ix, iy, ox, oy;
    he_dir_in(r, he[best ? best - 1 : n - 1], &ix, &iy);
    he_dir_out(r, he[best], &ox, &oy);
    /* No bend inside an edge can be smaller: an edge is a run of one x-monotone curve from its
     * tail to its head, and its bends lie strictly between them in lexicographic order. */
    rr->ccw = hp_cross(ix, iy, ox, oy) > 0;
    return 0;
}

/* Splits one closed walk at repeated nodes into simple rings. */
static int split_walk(hp_renderer_int *r, poly_ws *w, uint32_t root, uint32_t n) {
    uint32_t top = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t h = w->walk[i];
        uint32_t v = he_origin(r, h);
        if (w->node_pos[v] != UINT32_MAX) {
            uint32_t at = w->node_pos[v];
            int rc = add_ring(r, w, root, w->stack + at, top - at);
            if (rc) return rc;
            for (uint32_t j = at; j < top; j++) w->node_pos[he_origin(r, w->stack[j])] = UINT32_MAX;
            top = at;
        }
        w->node_pos[v] = top;
        w->stack[top++] = h;
    }
    int rc = top ? add_ring(r, w, root, w->stack, top) : 0;
    for (uint32_t j = 0; j < top; j++) w->node_pos[he_origin(r, w->stack[j])] = UINT32_MAX;
    return rc;
}

static int trace_rings(hp_renderer_int *r, poly_ws *w) {
    uint32_t nh = 2 * r->nedges, nf = w->nfaces;
    if (hp_grow(&w->uf, &w->uf_cap, nf + 1, sizeof *w->uf) ||
        hp_grow(&w->used, &w->used_cap, nh + 1, 1) ||
        hp_grow(&w->walk, &w->walk_cap, nh + 1, sizeof *w->walk) ||
        hp_grow(&w->stack, &w->stack_cap, nh + 1, sizeof *w->stack) ||
        hp_grow(&w->node_pos, &w->node_pos_cap, r->nnodes + 1, sizeof *w->node_pos))
        return HP_ENOMEM;
    for (uint32_t f = 0; f < nf; f++) w->uf[f] = f;
    for (uint32_t e = 0; e < r->nedges; e++) {
        uint32_t a = w->face[2 * e], b = w->face[2 * e + 1];
        if (w->top[a] == w->top[b]) {
            a = uf_find(w->uf, a);
            b = uf_find(w->uf, b);
            if (a != b) w->uf[a < b ? b : a] = a < b ? a : b;
        }
    }
    memset(w->used, 0, nh);
    for (uint32_t v = 0; v < r->nnodes; v++) w->node_pos[v] = UINT32_MAX;
    w->nrings = w->nring_he = 0;
    for (uint32_t h0 = 0; h0 < nh; h0++) {
        if (w->used[h0] || !is_boundary(w, h0)) continue;
        uint32_t n = 0, h = h0;
        do {
            if (h == UINT32_MAX || w->used[h] || n > nh)
                return hp_fail(r, HP_EINTERNAL, "a region boundary does not close");
            w->used[h] = 1;
            w->walk[n++] = h;
            h = walk_next(r, w, h);
        } while (h != h0);
        int rc = split_walk(r, w, uf_find(w->uf, w->face[h0]), n);
        if (rc) return rc;
    }
    return 0;
}

/* ---- output ---- */

static int ring_order(const void *pa, const void *pb, void *ctx) {
    const poly_ws *w = ctx;
    const ring_rec *a = &w->rings[*(const uint32_t *)pa], *b = &w->rings[*(const uint32_t *)pb];
    if (a->comp_root != b->comp_root) return a->comp_root < b->comp_root ? -1 : 1;
    if (a->ccw != b->ccw) return a->ccw ? -1 : 1; /* outer ring first */
    return (a->min_node > b->min_node) - (a->min_node < b->min_node);
}

/* Insertion sort for the usual few elements, qsort_r beyond (stable enough: keys are unique). */
static void sort_small(void *base, size_t n, size_t size,
                       int (*cmp)(const void *, const void *, void *), void *ctx) {
    if (n > 16) {
        qsort_r(base, n, size, cmp, ctx);
        return;
    }
    char *b = base, tmp[32];
    for (size_t i = 1; i < n; i++) {
        memcpy(tmp, b + i * size, size);
        size_t j = i;
        for (; j > 0 && cmp(b + (j - 1) * size, tmp, ctx) > 0; j--)
            memcpy(b + j * size, b + (j - 1) * size, size);
        memcpy(b + j * size, tmp, size);
    }
}

typedef struct poly_key {
    int32_t surface;
    uint32_t min_node;
    uint32_t ring_first; /* into order[] */
    uint32_t nrings;
} poly_key;

static int poly_order(const void *pa, const void *pb, void *ctx) {
    (void)ctx;
    const poly_key *a = pa, *b = pb;
    if (a->surface != b->surface) return a->surface < b->surface ? -1 : 1;
    return (a->min_node > b->min_node) - (a->min_node < b->min_node);
}

static void reverse_points(double *xy, uint32_t a, uint32_t b) { /* points [a, b) */
    while (b > a + 1) {
        b--;
        double x = xy[2 * a], y = xy[2 * a + 1];
        xy[2 * a] = xy[2 * b];
        xy[2 * a + 1] = xy[2 * b + 1];
        xy[2 * b] = x;
        xy[2 * b + 1] = y;
        a++;
    }
}

/* Rotates m points so that point `lo` comes first. */
static void rotate_points(double *xy, uint32_t m, uint32_t lo) {
    reverse_points(xy, 0, lo);
    reverse_points(xy, lo, m);
    reverse_points(xy, 0, m);
}

/* How many vertices lie inside half-edge h's curve run (its bends, turns or not). */
static uint32_t bend_room(const hp_renderer_int *r, uint32_t h) {
    const hp_piece *pc = &r->pieces[r->edges[h >> 1].piece_first];
    return pc->seg_head - pc->seg;
}

/* The vertices inside a single curve's edge, in the half-edge's direction (turns only), into
 * dst (room for bend_room of them); returns how many. */
static uint32_t put_bends(const hp_renderer_int *r, uint32_t h, double *dst) {
    const hp_piece *pc = &r->pieces[r->edges[h >> 1].piece_first];
    uint32_t nb = pc->seg_head - pc->seg, n = 0;
    const hp_vertex *v = r->curves[pc->curve].v;
    for (uint32_t j = 0; j < nb; j++) {
        uint32_t k = (h & 1) ? pc->seg_head - j : pc->seg + 1 + j;
        const hp_vertex *a = &v[k - 1], *b = &v[k], *c = &v[k + 1];
        if (hp_cross(b->x - a->x, b->y - a->y, c->x - b->x, c->y - b->y) == 0) continue;
        dst[2 * n] = b->x;
        dst[2 * n + 1] = b->y;
        n++;
    }
    return n;
}

static int emit_bends(hp_renderer_int *r, uint32_t h, hp_ring *ring) {
    uint32_t nb = bend_room(r, h);
    if (!nb) return 0;
    if (hp_grow(&r->out_xy, &r->out_xy_cap, r->nout_xy + 2 * (size_t)nb, sizeof *r->out_xy))
        return HP_ENOMEM;
    uint32_t n = put_bends(r, h, r->out_xy + r->nout_xy);
    r->nout_xy += 2 * n;
    ring->count += n;
    return 0;
}

/* HP_RENDER_SELF_CHECK: the repair of a rounded ring of m points, searched beside its rounded
 * points only, against the same repair searched over the whole ring. */
static int check_round(hp_renderer_int *r, poly_ws *w, const double *xy, uint32_t m, int outer,
                       int tight, uint32_t nrounded) {
    if (hp_grow(&w->check_xy, &w->check_xy_cap, 4 * (size_t)m, sizeof *w->check_xy))
        return HP_ENOMEM;
    double *local = w->check_xy, *full = w->check_xy + 2 * (size_t)m;
    memcpy(local, xy, 2 * (size_t)m * sizeof *xy);
    memcpy(full, xy, 2 * (size_t)m * sizeof *xy);
    uint32_t nl = m, nf = m;
    int kl = hp_round_ring(local, &nl, outer, tight, w->rounded, nrounded);
    int kf = hp_round_ring(full, &nf, outer, tight, NULL, 0);
    if (kl != kf || nl != nf || memcmp(local, full, 2 * (size_t)nl * sizeof *xy))
        return hp_fail(r, HP_EINTERNAL,
                       "a ring's repair beside its rounded points differs from the full search");
    return 0;
}

/*
 * Emits one ring, rounded to doubles. A ring with a crossing among its points is repaired after
 * the rounding (round.c); *kept is 0 when it collapsed, and then nothing of it is emitted.
 */
static int emit_ring(hp_renderer_int *r, poly_ws *w, const ring_rec *rr, int outer, int *kept) {
    const uint32_t *he = w->ring_he + rr->first;
    uint32_t n = rr->count, start = 0;
    for (uint32_t i = 0; i < n; i++)
        if (he_origin(r, he[i]) == rr->min_node) start = i;
    if (hp_grow(&r->out_rings, &r->out_rings_cap, r->nout_rings + 1, sizeof *r->out_rings) ||
        hp_grow(&r->out_xy, &r->out_xy_cap, r->nout_xy + 2 * (size_t)n, sizeof *r->out_xy))
        return HP_ENOMEM;
    hp_ring *ring = &r->out_rings[r->nout_rings++];
    ring->first = r->nout_xy / 2;
    ring->count = 0;
    uint32_t nrounded = 0; /* the ring's points that are rounded crossings: w->rounded */
    for (uint32_t k = 0; k < n; k++) {
        uint32_t i = start + k < n ? start + k : start + k - n;
        uint32_t v = he_origin(r, he[i]);
        /* a vertex where some ring turns (this one counted in emit), else straight through */
        if (w->node_pos[v] > 0) {
            if (hp_grow(&r->out_xy, &r->out_xy_cap, r->nout_xy + 2, sizeof *r->out_xy))
                return HP_ENOMEM;
            const hp_pt *p = &r->nodes[v].p;
            if (p->w != 1) {
                if (hp_grow(&w->rounded, &w->rounded_cap, nrounded + 1, sizeof *w->rounded))
                    return HP_ENOMEM;
                w->rounded[nrounded++] = ring->count;
            }
            r->out_xy[r->nout_xy++] = hp_ratio_to_double(p->x, p->w);
            r->out_xy[r->nout_xy++] = hp_ratio_to_double(p->y, p->w);
            ring->count++;
        }
        if (emit_bends(r, he[i], ring)) return HP_ENOMEM;
    }
    double *xy = r->out_xy + 2 * (size_t)ring->first;
    *kept = 1;
    if (nrounded) {
        int tight = hp_round_tight(xy, ring->count, w->rounded, nrounded);
        int rc = r->options & HP_RENDER_SELF_CHECK
                     ? check_round(r, w, xy, ring->count, outer, tight, nrounded)
                     : 0;
        if (rc) return rc;
        *kept = hp_round_ring(xy, &ring->count, outer, tight, w->rounded, nrounded);
        r->nout_xy = 2 * (size_t)(ring->first + ring->count);
        if (!*kept) {
            r->nout_xy = 2 * (size_t)ring->first;
            r->nout_rings--;
            return 0;
        }
        /* the exact order of smallest points may not survive rounding (two within an ulp) */
        if (outer) w->resort = 1;
    }
    /* start at the smallest point, which may be a bend */
    uint32_t m = ring->count, lo = 0;
    for (uint32_t i = 1; i < m; i++)
        if (xy[2 * i] < xy[2 * lo] || (xy[2 * i] == xy[2 * lo] && xy[2 * i + 1] < xy[2 * lo + 1]))
            lo = i;
    if (lo) rotate_points(xy, m, lo);
    return 0;
}

static int first_point_order(const void *pa, const void *pb, void *ctx) {
    const hp_renderer_int *r = ctx;
    const hp_polygon *a = pa, *b = pb;
    if (a->surface != b->surface) return a->surface < b->surface ? -1 : 1;
    const double *p = r->out_xy + 2 * (size_t)r->out_rings[a->ring_first].first,
                 *q = r->out_xy + 2 * (size_t)r->out_rings[b->ring_first].first;
    if (p[0] != q[0]) return p[0] < q[0] ? -1 : 1;
    return (p[1] > q[1]) - (p[1] < q[1]);
}

/* A repair removed the smallest point of an outer ring: its polygon may have to move. */
static void resort_polygons(hp_renderer_int *r) {
    hp_polygon *pg = r->out_polys;
    for (uint32_t i = 1; i < r->nout_polys; i++) {
        hp_polygon t = pg[i];
        uint32_t j = i;
        for (; j > 0 && first_point_order(&pg[j - 1], &t, r) > 0; j--) pg[j] = pg[j - 1];
        pg[j] = t;
    }
}

static int emit(hp_renderer_int *r, poly_ws *w) {
    r->nout_polys = r->nout_rings = r->nout_xy = 0;
    w->resort = 0;
    uint32_t nr = w->nrings;
    if (hp_grow(&w->order, &w->order_cap, nr + 1, sizeof *w->order)) return HP_ENOMEM;
    for (uint32_t i = 0; i < nr; i++) w->order[i] = i;
    /* How many rings turn at each node. Where one does, rings touch, and the point stays a vertex
     * of every ring through it. Where all go straight through (a node inside an edge two rings
     * share, made by a curve crossing under it, often an auxiliary one), it is no vertex of any:
     * the output then does not depend on curves that are not drawn. */
    memset(w->node_pos, 0, r->nnodes * sizeof *w->node_pos);
    for (uint32_t q = 0; q < nr; q++) {
        const uint32_t *he = w->ring_he + w->rings[q].first;
        uint32_t n = w->rings[q].count;
        for (uint32_t k = 0; k < n; k++) {
            int64_t ix, iy, ox, oy;
            he_dir_in(r, he[k ? k - 1 : n - 1], &ix, &iy);
            he_dir_out(r, he[k], &ox, &oy);
            if (hp_cross(ix, iy, ox, oy) != 0) w->node_pos[he_origin(r, he[k])]++;
        }
    }
    sort_small(w->order, nr, sizeof *w->order, ring_order, w);
    if (hp_grow(&w->keys, &w->keys_cap, nr + 1, sizeof *w->keys)) return HP_ENOMEM;
    poly_key *keys = w->keys;
    uint32_t np = 0;
    for (uint32_t i = 0; i < nr;) {
        uint32_t j = i + 1;
        while (j < nr && w->rings[w->order[j]].comp_root == w->rings[w->order[i]].comp_root) j++;
        const ring_rec *outer = &w->rings[w->order[i]];
        if (!outer->ccw || (j > i + 1 && w->rings[w->order[i + 1]].ccw)) {
            return hp_fail(r, HP_EINTERNAL, "a visible region has %s outer ring",
                           outer->ccw ? "more than one" : "no");
        }
        uint32_t f = w->face[w->ring_he[outer->first]];
        keys[np++] = (poly_key){w->top[f], outer->min_node, i, j - i};
        i = j;
    }
    sort_small(keys, np, sizeof *keys, poly_order, NULL);
    int rc = 0;
    for (uint32_t k = 0; k < np && !rc; k++) {
        if (hp_grow(&r->out_polys, &r->out_polys_cap, r->nout_polys + 1, sizeof *r->out_polys)) {
            rc = HP_ENOMEM;
            break;
        }
        hp_polygon *pg = &r->out_polys[r->nout_polys++];
        pg->surface = keys[k].surface;
        pg->ring_first = r->nout_rings;
        pg->ring_count = 0;
        for (uint32_t i = 0; i < keys[k].nrings && !rc; i++) {
            int kept = 1;
            rc = emit_ring(r, w, &w->rings[w->order[keys[k].ring_first + i]], i == 0, &kept);
            if (kept) {
                pg->ring_count++;
            } else if (i == 0) { /* the region collapsed: its holes go with it */
                r->nout_polys--;
                break;
            }
        }
    }
    if (!rc && w->resort) resort_polygons(r);
    return rc;
}

static void put_node(const hp_renderer_int *r, uint32_t v, double *dst) {
    const hp_pt *p = &r->nodes[v].p;
    dst[0] = hp_ratio_to_double(p->x, p->w);
    dst[1] = hp_ratio_to_double(p->y, p->w);
}

/* HP_RENDER_BOUNDARY: every edge whose sides show different surfaces, tail to head, with its
 * node points and its turning bends. No rounding repair: a feature sums and samples these, and
 * needs no simple rings. */
static int emit_boundary(hp_renderer_int *r, const poly_ws *w) {
    for (uint32_t e = 0; e < r->nedges; e++) {
        int32_t left = w->top[w->face[2 * e]], right = w->top[w->face[2 * e + 1]];
        if (left == right) continue;
        size_t room = 2 * ((size_t)bend_room(r, 2 * e) + 2);
        if (hp_grow(&r->out_bedges, &r->out_bedges_cap, r->nout_bedges + 1,
                    sizeof *r->out_bedges) ||
            hp_grow(&r->out_bxy, &r->out_bxy_cap, r->nout_bxy + room, sizeof *r->out_bxy))
            return HP_ENOMEM;
        double *xy = r->out_bxy + r->nout_bxy;
        put_node(r, r->edges[e].tail, xy);
        uint32_t n = 1 + put_bends(r, 2 * e, xy + 2);
        put_node(r, r->edges[e].head, xy + 2 * n++);
        r->out_bedges[r->nout_bedges++] = (hp_bedge){r->nout_bxy / 2, n, left, right};
        r->nout_bxy += 2 * n;
    }
    return 0;
}

int hp_polygons(hp_renderer_int *r) {
    poly_ws *w = r->poly;
    if (!w) {
        w = r->poly = calloc(1, sizeof *w);
        if (!w) return hp_fail(r, HP_ENOMEM, "out of memory");
    }
    r->nout_polys = r->nout_rings = r->nout_xy = 0;
    r->nout_bedges = r->nout_bxy = 0;
    r->nfaces = 0;
    if (r->nedges == 0) return 0;
    int rc = label_faces(r, w);
    r->nfaces = w->nfaces;
    if (!rc) rc = surface_lists(r, w);
    if (!rc && (r->options & HP_RENDER_BOUNDARY)) rc = emit_boundary(r, w);
    if (!rc && !(r->options & HP_RENDER_BOUNDARY && r->options & HP_RENDER_NO_POLYGONS)) {
        rc = trace_rings(r, w);
        if (!rc) rc = emit(r, w);
    }
    if (rc == HP_ENOMEM) return hp_fail(r, rc, "out of memory");
    return rc;
}

void hp_polygons_free(hp_renderer_int *r) {
    poly_ws *w = r->poly;
    if (!w) return;
    free(w->face);
    free(w->next);
    free(w->face_he);
    free(w->list_off);
    free(w->list_len);
    free(w->pool);
    free(w->tmp);
    free(w->queue);
    free(w->face_done);
    free(w->top);
    free(w->uf);
    free(w->used);
    free(w->walk);
    free(w->stack);
    free(w->node_pos);
    free(w->ring_he);
    free(w->rings);
    free(w->order);
    free(w->keys);
    free(w->ops);
    free(w->comp_mark);
    free(w->rounded);
    free(w->check_xy);
    free(w);
    r->poly = NULL;
}
