/*
 * qi.c - runtime step 3: quantitative invisibility of every curve piece (Appel).
 *
 * In:  the arrangement graph (sweep.c) and the seed nodes where the region just west of the node
 *      is empty (the first event of every group of components whose bounding boxes overlap).
 * Out: q_above and q_below of every piece: the number of layers in front of the piece's sheet,
 *      measured just above and just below it (for a boundary, the side of its surface is its
 *      index in the depth-ordered surface list there).
 *
 * At a node, every piece end has a depth (its segment's z interpolated at the node, exact) and a
 * class: pieces of one component at one depth (the same 3-D point) form a class, and all
 * auxiliary pieces at one depth form one class behind the boundaries at that depth (an auxiliary
 * curve that starts on a boundary vertex dives behind its sheet). Classes are ordered by depth,
 * nearer first, ties by component name rank: the documented tie rule. For a class K, the QI in a
 * direction around the node changes only where a ray of a class in front of K is crossed (+1
 * entering its surface, -1 leaving it); between classes at the same depth it changes by the
 * layers of the nearer class present there. Folds (cusps) add their cover: a lap of the piece's
 * own sheet lying across the piece where it leaves the node.
 * So at each (node, depth) every piece end's QI is an unknown base plus a known offset. A
 * depth-first traversal from the seeds fixes bases from pieces already known (a piece's QI is
 * the same at both of its ends), and checks every redundant equation: a mismatch means
 * inconsistent depth data (surfaces that intersect, wrong folds) and is reported, not ignored.
 */
#include <stdlib.h>
#include <string.h>

#include "render_int.h"

typedef struct pend { /* one end of one piece */
    uint32_t level;
    int32_t c_above, c_below;
} pend;

typedef struct level {
    int32_t base; /* INT32_MIN while unknown */
    uint32_t node;
    uint32_t first, count; /* piece-end ids in lvl_members */
} level;

typedef struct at_node { /* scratch: one piece end at the node being prepared */
    uint32_t piece, slot, is_tail;
    hp_depth depth;
    uint32_t rank;
    int contrib; /* crossing its ray counter-clockwise: +1 enters a surface, -1 leaves one */
    uint32_t gap_above, gap_below;
    int cover; /* layers of the piece's own component folded over it here (folds) */
} at_node;

typedef struct qi_ws {
    pend *pe; /* 2 per piece: [2*p] at the tail, [2*p+1] at the head */
    size_t pe_cap;
    level *lv;
    size_t lv_cap;
    uint32_t nlv;
    uint32_t *members;
    size_t members_cap;
    uint32_t nmembers;
    at_node *an;
    size_t an_cap;
    int32_t *acc, *wsum;
    size_t acc_cap, wsum_cap;
    uint32_t *stack;
    size_t stack_cap;
    uint32_t nstack;
} qi_ws;

static int cmp_key(const void *pa, const void *pb) {
    const at_node *a = pa, *b = pb;
    int c = hp_depth_cmp(&a->depth, &b->depth);
    if (c) return -c; /* nearer (larger z) first */
    if (a->rank != b->rank) return a->rank < b->rank ? -1 : 1;
    return 0;
}

static int same_class(const at_node *a, const at_node *b) {
    return hp_depth_cmp(&a->depth, &b->depth) == 0 && a->rank == b->rank;
}

static int fold_cover(const hp_gcurve *g, uint32_t vertex, int before) {
    for (uint32_t i = 0; i < g->c->fold_count; i++)
        if (g->folds[i].vertex == vertex)
            return before ? g->folds[i].cover_before : g->folds[i].cover_after;
    return 0;
}

/* Collects the piece ends at node n into w->an. */
static int gather(hp_renderer_int *r, qi_ws *w, uint32_t n, uint32_t *count) {
    const hp_node *nd = &r->nodes[n];
    uint32_t k = 0;
    for (uint32_t s = 0; s < nd->deg; s++) {
        const hp_edge *e = &r->edges[hp_rot_edge(r, nd, s)];
        if (hp_grow(&w->an, &w->an_cap, k + e->npieces, sizeof *w->an)) return HP_ENOMEM;
        uint32_t is_tail = e->tail == n;
        for (uint32_t i = 0; i < e->npieces; i++) {
            uint32_t pid = e->piece_first + i;
            const hp_piece *pc = &r->pieces[pid];
            const hp_gcurve *g = &r->curves[pc->curve];
            const hp_vertex *a = g->v + (is_tail ? pc->seg : pc->seg_head);
            at_node *x = &w->an[k++];
            x->piece = pid;
            x->slot = s;
            x->is_tail = is_tail;
            x->depth = hp_depth_at(a, a + 1, &nd->p);
            x->rank = g->aux ? UINT32_MAX : g->comp;
            int32_t ccw = is_tail ? g->above : g->below, cw = is_tail ? g->below : g->above;
            x->contrib = (ccw != HP_NONE) - (cw != HP_NONE);
            uint32_t after = s + 1 < nd->deg ? s + 1 : 0; /* the gap counter-clockwise of s */
            x->gap_above = is_tail ? after : s;
            x->gap_below = is_tail ? s : after;
            x->cover = 0;
            if (g->c->fold_count) {
                const hp_vertex *at = is_tail ? a : a + 1;
                if (hp_vert_pt_cmp(at, &nd->p) == 0)
                    x->cover = fold_cover(g, is_tail ? pc->seg : pc->seg_head + 1, !is_tail);
            }
        }
    }
    *count = k;
    return 0;
}

static int self_overlap(hp_renderer_int *r, uint32_t piece, uint32_t node) {
    char name[160];
    hp_curve_name(r, r->pieces[piece].curve, name, sizeof name);
    const hp_pt *p = &r->nodes[node].p;
    return hp_fail(r, HP_ETOPOLOGY,
                   "%s: the surface overlaps itself at (%.6g, %.6g) (two sheets of one component "
                   "at the same depth)",
                   name, hp_ratio_to_double(p->x, p->w), hp_ratio_to_double(p->y, p->w));
}

/* Prefix sum of acc over slots [0, gap). */
static int32_t prefix(const int32_t *acc, uint32_t gap) {
    int32_t s = 0;
    for (uint32_t t = 0; t < gap; t++) s += acc[t];
    return s;
}

/* The common node of two piece ends of one class: one level, offsets are just the covers. */
static int prepare_pair(qi_ws *w, uint32_t n, hp_node *nd) {
    if (hp_grow(&w->lv, &w->lv_cap, w->nlv + 1, sizeof *w->lv) ||
        hp_grow(&w->members, &w->members_cap, w->nmembers + 2, sizeof *w->members))
        return HP_ENOMEM;
    nd->qi_first = w->nlv;
    w->lv[w->nlv] = (level){INT32_MIN, n, w->nmembers, 2};
    for (int m = 0; m < 2; m++) {
        const at_node *x = &w->an[m];
        uint32_t id = 2 * x->piece + (x->is_tail ? 0 : 1);
        w->pe[id] = (pend){w->nlv, x->cover, x->cover};
        w->members[w->nmembers++] = id;
    }
    w->nlv++;
    return 0;
}

/* The node of two curves crossing with one piece on each of its four slots (slots 0 and 2 on
 * one curve, 1 and 3 on the other, no folds): what prepare_node computes for it, without the
 * general gathering and sorting. A curve's two ends at the node are at one depth (one segment,
 * or a vertex whose z both segments give), so there are two classes: the nearer one's ends have
 * offset 0, the farther one's count the nearer surface's layers it lies under. 1 if the node is
 * not of this kind. */
static int prepare_crossing(hp_renderer_int *r, qi_ws *w, uint32_t n, hp_node *nd) {
    const hp_piece *pc[4];
    for (uint32_t s = 0; s < 4; s++) {
        const hp_edge *e = &r->edges[hp_rot_edge(r, nd, s)];
        if (e->npieces != 1) return 1;
        pc[s] = &r->pieces[e->piece_first];
    }
    if (pc[0]->curve != pc[2]->curve || pc[1]->curve != pc[3]->curve ||
        pc[0]->curve == pc[1]->curve)
        return 1;
    const hp_gcurve *g[2] = {&r->curves[pc[0]->curve], &r->curves[pc[1]->curve]};
    if (g[0]->c->fold_count || g[1]->c->fold_count) return 1;
    hp_depth d[2];
    uint32_t rank[2];
    for (int i = 0; i < 2; i++) {
        const hp_vertex *a = g[i]->v + pc[i]->seg; /* slots 0 and 1 leave the node */
        d[i] = hp_depth_at(a, a + 1, &nd->p);
        rank[i] = g[i]->aux ? UINT32_MAX : g[i]->comp;
    }
    int c = hp_depth_cmp(&d[0], &d[1]);
    if (c == 0 && rank[0] == rank[1]) return 1;                  /* one class: the general path */
    uint32_t f = c > 0 || (c == 0 && rank[0] < rank[1]) ? 0 : 1; /* the nearer curve's slot */
    if (hp_grow(&w->lv, &w->lv_cap, w->nlv + 2, sizeof *w->lv) ||
        hp_grow(&w->members, &w->members_cap, w->nmembers + 4, sizeof *w->members))
        return HP_ENOMEM;
    int32_t t = (g[f]->above != HP_NONE) - (g[f]->below != HP_NONE); /* its tail's contribution */
    int32_t acc[4] = {0, 0, 0, 0};
    acc[f] = t;
    acc[f + 2] = -t;
    int32_t tsum = c != 0 ? 0 : (t < 0 ? -t : 0); /* the nearer layers at gap 0, same depth */
    nd->qi_first = w->nlv;
    w->lv[w->nlv++] = (level){INT32_MIN, n, w->nmembers, 0};
    for (uint32_t k = 0; k < 4; k++) { /* the nearer curve's ends, then the farther one's */
        uint32_t s = k < 2 ? f + 2 * k : (1 - f) + 2 * (k - 2), is_tail = s < 2;
        if (k == 2 && c != 0) w->lv[w->nlv++] = (level){INT32_MIN, n, w->nmembers, 0};
        uint32_t id = 2 * (uint32_t)(pc[s] - r->pieces) + !is_tail;
        int32_t ca = 0, cb = 0;
        if (k >= 2) {
            uint32_t ga = is_tail ? s + 1 : s, gb = is_tail ? s : (s + 1) & 3;
            ca = tsum + prefix(acc, ga);
            cb = tsum + prefix(acc, gb);
        }
        w->pe[id] = (pend){w->nlv - 1, ca, cb};
        w->members[w->nmembers++] = id;
        w->lv[w->nlv - 1].count++;
    }
    return 0;
}

/* Prepares node n: levels, and every piece end's offset from its level's base. */
static int prepare_node(hp_renderer_int *r, qi_ws *w, uint32_t n) {
    hp_node *nd = &r->nodes[n];
    if (nd->qi_first != UINT32_MAX) return 0;
    if (nd->deg == 4 && nd->nfwd == 2) {
        int rc = prepare_crossing(r, w, n, nd);
        if (rc <= 0) return rc;
    }
    uint32_t k;
    int rc = gather(r, w, n, &k);
    if (rc) return rc;
    if (k == 2 && same_class(&w->an[0], &w->an[1])) /* a loop's turn: one 3-D point, no front */
        return prepare_pair(w, n, nd);
    if (k <= 16) { /* the usual small node: insertion sort */
        for (uint32_t i = 1; i < k; i++) {
            at_node x = w->an[i];
            uint32_t j = i;
            while (j > 0 && cmp_key(&w->an[j - 1], &x) > 0) {
                w->an[j] = w->an[j - 1];
                j--;
            }
            w->an[j] = x;
        }
    } else {
        qsort(w->an, k, sizeof *w->an, cmp_key);
    }
    uint32_t d = nd->deg;
    if (hp_grow(&w->acc, &w->acc_cap, d, sizeof *w->acc) ||
        hp_grow(&w->wsum, &w->wsum_cap, d, sizeof *w->wsum))
        return HP_ENOMEM;
    memset(w->acc, 0, d * sizeof *w->acc);
    /* at most one level per piece end, one member per piece end */
    if (hp_grow(&w->lv, &w->lv_cap, w->nlv + k, sizeof *w->lv) ||
        hp_grow(&w->members, &w->members_cap, w->nmembers + k, sizeof *w->members))
        return HP_ENOMEM;
    nd->qi_first = w->nlv;

    int32_t tsum = 0; /* layers of nearer classes at this depth present at gap 0 */
    for (uint32_t i = 0; i < k;) {
        uint32_t j = i + 1;
        while (j < k && same_class(&w->an[i], &w->an[j])) j++;
        int new_level = i == 0 || hp_depth_cmp(&w->an[i].depth, &w->an[i - 1].depth) != 0;
        if (new_level) {
            w->lv[w->nlv++] = (level){INT32_MIN, n, w->nmembers, 0};
            tsum = 0;
        }
        uint32_t L = w->nlv - 1;
        for (uint32_t m = i; m < j; m++) {
            const at_node *x = &w->an[m];
            pend *pe = &w->pe[2 * x->piece + (x->is_tail ? 0 : 1)];
            pe->level = L;
            /* a fold's lap lies across the piece's ray: it covers both sides */
            pe->c_above = tsum + prefix(w->acc, x->gap_above) + x->cover;
            pe->c_below = tsum + prefix(w->acc, x->gap_below) + x->cover;
            w->members[w->nmembers++] = 2 * x->piece + (x->is_tail ? 0 : 1);
            w->lv[L].count++;
        }
        /* this class's own winding, for the classes behind it at the same depth */
        memset(w->wsum, 0, d * sizeof *w->wsum);
        for (uint32_t m = i; m < j; m++) w->wsum[w->an[m].slot] += w->an[m].contrib;
        int32_t run = 0, lowest = 0, highest = 0;
        for (uint32_t t = 0; t < d; t++) {
            run += w->wsum[t];
            if (run < lowest) lowest = run;
            if (run > highest) highest = run;
        }
        /* two sheets of a planar component overlap (a curved one may: its folds say so) */
        if (highest - lowest > 1 && w->an[i].rank != UINT32_MAX && r->comp_flat[w->an[i].rank])
            return self_overlap(r, w->an[i].piece, n);
        tsum += -lowest;
        for (uint32_t m = i; m < j; m++) w->acc[w->an[m].slot] += w->an[m].contrib;
        i = j;
    }
    return 0;
}

static int push_level(qi_ws *w, uint32_t L) {
    if (hp_grow(&w->stack, &w->stack_cap, w->nstack + 1, sizeof *w->stack)) return HP_ENOMEM;
    w->stack[w->nstack++] = L;
    return 0;
}

static int mismatch(hp_renderer_int *r, uint32_t piece, uint32_t node) {
    char name[160];
    hp_curve_name(r, r->pieces[piece].curve, name, sizeof name);
    const hp_pt *p = &r->nodes[node].p;
    return hp_fail(r, HP_ETOPOLOGY,
                   "inconsistent depth order at (%.6g, %.6g) on %s: surfaces intersect or the "
                   "curve data (depths, folds) contradict each other",
                   hp_ratio_to_double(p->x, p->w), hp_ratio_to_double(p->y, p->w), name);
}

/* Applies a known base to every piece end of level L and follows the pieces to their far ends. */
static int visit_level(hp_renderer_int *r, qi_ws *w, uint32_t L) {
    int32_t base = w->lv[L].base;
    for (uint32_t m = 0; m < w->lv[L].count; m++) {
        uint32_t id = w->members[w->lv[L].first + m];
        uint32_t pid = id / 2;
        hp_piece *pc = &r->pieces[pid];
        const pend *me = &w->pe[id];
        int32_t qa = base + me->c_above, qb = base + me->c_below;
        if (pc->q_above != INT32_MIN) {
            if (pc->q_above != qa || pc->q_below != qb) return mismatch(r, pid, w->lv[L].node);
            continue;
        }
        pc->q_above = qa;
        pc->q_below = qb;
        const hp_edge *e = NULL;
        /* find the far end's node: the piece's edge is the one whose pieces contain pid */
        (void)e;
        uint32_t other = id ^ 1;
        const pend *oe = &w->pe[other];
        if (oe->level == UINT32_MAX) continue; /* filled in when that node is prepared */
        level *ol = &w->lv[oe->level];
        if (ol->base == INT32_MIN) {
            ol->base = qa - oe->c_above;
            if (ol->base + oe->c_below != qb) return mismatch(r, pid, ol->node);
            if (push_level(w, oe->level)) return HP_ENOMEM;
        } else if (ol->base + oe->c_above != qa || ol->base + oe->c_below != qb) {
            return mismatch(r, pid, ol->node);
        }
    }
    return 0;
}

int hp_qi(hp_renderer_int *r) {
    qi_ws *w = r->qi;
    if (!w) {
        w = r->qi = calloc(1, sizeof *w);
        if (!w) return hp_fail(r, HP_ENOMEM, "out of memory");
    }
    w->nlv = w->nmembers = w->nstack = 0;
    if (hp_grow(&w->pe, &w->pe_cap, 2 * (size_t)r->npieces + 2, sizeof *w->pe))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    for (uint32_t i = 0; i < 2 * r->npieces; i++) w->pe[i].level = UINT32_MAX;

    /* Every node is prepared up front: simple, and each is needed anyway. */
    for (uint32_t n = 0; n < r->nnodes; n++) {
        int rc = prepare_node(r, w, n);
        if (rc) return rc == HP_ENOMEM ? hp_fail(r, rc, "out of memory") : rc;
    }

    for (uint32_t s = 0; s < r->nseeds; s++) {
        const hp_node *nd = &r->nodes[r->seed_nodes[s]];
        for (uint32_t L = nd->qi_first; L < w->nlv && w->lv[L].node == r->seed_nodes[s]; L++) {
            if (w->lv[L].base == INT32_MIN) {
                w->lv[L].base = 0;
                if (push_level(w, L)) return hp_fail(r, HP_ENOMEM, "out of memory");
            } else if (w->lv[L].base != 0) {
                return mismatch(r, w->members[w->lv[L].first] / 2, w->lv[L].node);
            }
        }
        while (w->nstack) {
            int rc = visit_level(r, w, w->stack[--w->nstack]);
            if (rc) return rc == HP_ENOMEM ? hp_fail(r, rc, "out of memory") : rc;
        }
    }
    for (uint32_t i = 0; i < r->npieces; i++) {
        if (r->pieces[i].q_above == INT32_MIN) {
            char name[160];
            hp_curve_name(r, r->pieces[i].curve, name, sizeof name);
            return hp_fail(r, HP_ECONNECT,
                           "%s is not connected to the rest of the scene, so its quantitative "
                           "invisibility is unknowable: add an auxiliary curve that joins it",
                           name);
        }
    }
    return 0;
}

void hp_qi_free(hp_renderer_int *r) {
    qi_ws *w = r->qi;
    if (!w) return;
    free(w->pe);
    free(w->lv);
    free(w->members);
    free(w->an);
    free(w->acc);
    free(w->wsum);
    free(w->stack);
    free(w);
    r->qi = NULL;
}
