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
 * nearer first, ties by component name rank (a tie of two components waits for the pieces
 * around it to decide, resolve_ties: the documented tie rule). For a class K, the QI in a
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
    uint32_t deferred;     /* a tie of two components whose order the neighbours decide: TIE_* */
} level;

enum { TIE_NONE, TIE_WAITING, TIE_QUEUED }; /* queued: a piece of the tie got its QI since */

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
    int32_t *acc, *wsum; /* wsum: d slots' own winding, then d + 1 prefix sums of acc */
    size_t acc_cap, wsum_cap;
    uint32_t *stack;
    size_t stack_cap;
    uint32_t nstack;
    /* depth ties (see resolve_ties): per member of a tied level, its offsets with the two
     * classes' order swapped; the tied levels; the winding before the level */
    int32_t *alt;
    size_t alt_cap;
    uint32_t *ties;
    size_t ties_cap;
    uint32_t nties;
    uint32_t *tie_queue; /* tied levels to look at again, each at most once (TIE_QUEUED) */
    size_t tie_queue_cap;
    uint32_t ntie_queue;
    uint8_t *seed; /* per node: a seed */
    size_t seed_cap;
    int32_t *acc_alt;
    size_t acc_alt_cap;
    int32_t *offs; /* one class's offsets, 2 per member */
    size_t offs_cap;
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
    const hp_fold *f = hp_fold_at(g->folds, g->c->fold_count, vertex);
    return !f ? 0 : before ? f->cover_before : f->cover_after;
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
    char name[HP_CURVE_NAME_LEN], at[64];
    hp_curve_name(r, r->pieces[piece].curve, name, sizeof name);
    return hp_fail(r, HP_ETOPOLOGY,
                   "%s: the surface overlaps itself at %s (two sheets of one component at the "
                   "same depth)",
                   name, hp_node_xy(r, node, at, sizeof at));
}

/* The common node of two piece ends of one class: one level, offsets are just the covers. */
static int prepare_pair(qi_ws *w, uint32_t n, hp_node *nd) {
    if (hp_grow(&w->lv, &w->lv_cap, w->nlv + 1, sizeof *w->lv) ||
        hp_grow(&w->members, &w->members_cap, w->nmembers + 2, sizeof *w->members))
        return HP_ENOMEM;
    nd->qi_first = w->nlv;
    w->lv[w->nlv] = (level){INT32_MIN, n, w->nmembers, 2, 0};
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
    if (c == 0) return 1; /* one class, or a tie of two: the general path */
    uint32_t f = c > 0 || (c == 0 && rank[0] < rank[1]) ? 0 : 1; /* the nearer curve's slot */
    if (hp_grow(&w->lv, &w->lv_cap, w->nlv + 2, sizeof *w->lv) ||
        hp_grow(&w->members, &w->members_cap, w->nmembers + 4, sizeof *w->members))
        return HP_ENOMEM;
    /* its tail's contribution at slot f, the head's (-t) at slot f + 2: the winding of the
     * slots before gap g is t (g > f) - t (g > f + 2) */
    int32_t t = (g[f]->above != HP_NONE) - (g[f]->below != HP_NONE);
    int32_t tsum = c != 0 ? 0 : (t < 0 ? -t : 0); /* the nearer layers at gap 0, same depth */
    nd->qi_first = w->nlv;
    w->lv[w->nlv++] = (level){INT32_MIN, n, w->nmembers, 0, 0};
    for (uint32_t k = 0; k < 4; k++) { /* the nearer curve's ends, then the farther one's */
        uint32_t s = k < 2 ? f + 2 * k : (1 - f) + 2 * (k - 2), is_tail = s < 2;
        if (k == 2 && c != 0) w->lv[w->nlv++] = (level){INT32_MIN, n, w->nmembers, 0, 0};
        uint32_t id = 2 * (uint32_t)(pc[s] - r->pieces) + !is_tail;
        int32_t ca = 0, cb = 0;
        if (k >= 2) {
            uint32_t ga = is_tail ? s + 1 : s, gb = is_tail ? s : (s + 1) & 3;
            ca = tsum + t * ((ga > f) - (ga > f + 2));
            cb = tsum + t * ((gb > f) - (gb > f + 2));
        }
        w->pe[id] = (pend){w->nlv - 1, ca, cb};
        w->members[w->nmembers++] = id;
        w->lv[w->nlv - 1].count++;
    }
    return 0;
}

static uint32_t class_end(const qi_ws *w, uint32_t i, uint32_t e) {
    uint32_t j = i + 1;
    while (j < e && same_class(&w->an[i], &w->an[j])) j++;
    return j;
}

/* The offsets of class an[i, j) given the winding `acc` of the nearer classes and `tsum`, the
 * layers of nearer classes at the same depth at gap 0; 2 per member into out. Then adds its own
 * winding to acc and tsum. */
static inline __attribute__((always_inline)) void class_offsets(qi_ws *w, uint32_t d, uint32_t i,
                                                                uint32_t j, int32_t *acc,
                                                                int32_t *tsum, int32_t *out,
                                                                int32_t *lowest, int32_t *highest) {
    int32_t *pre = w->wsum + d; /* pre[g]: the winding of slots [0, g) */
    pre[0] = 0;
    for (uint32_t t = 0; t < d; t++) pre[t + 1] = pre[t] + acc[t];
    for (uint32_t m = i; m < j; m++) {
        const at_node *x = &w->an[m];
        /* a fold's lap lies across the piece's ray: it covers both sides */
        out[2 * (m - i)] = *tsum + pre[x->gap_above] + x->cover;
        out[2 * (m - i) + 1] = *tsum + pre[x->gap_below] + x->cover;
    }
    /* this class's own winding, for the classes behind it at the same depth */
    memset(w->wsum, 0, d * sizeof *w->wsum);
    for (uint32_t m = i; m < j; m++) w->wsum[w->an[m].slot] += w->an[m].contrib;
    int32_t run = 0;
    *lowest = *highest = 0;
    for (uint32_t t = 0; t < d; t++) {
        run += w->wsum[t];
        if (run < *lowest) *lowest = run;
        if (run > *highest) *highest = run;
    }
    *tsum += -*lowest;
    for (uint32_t m = i; m < j; m++) acc[w->an[m].slot] += w->an[m].contrib;
}

/* Appends class an[i, j) to the node's last level. */
static int add_class(hp_renderer_int *r, qi_ws *w, uint32_t n, uint32_t d, uint32_t i, uint32_t j,
                     int32_t *tsum) {
    uint32_t L = w->nlv - 1;
    int32_t *out = w->offs, lowest, highest;
    class_offsets(w, d, i, j, w->acc, tsum, out, &lowest, &highest);
    /* two sheets of a planar component overlap (a curved one may: its folds say so) */
    if (highest - lowest > 1 && w->an[i].rank != UINT32_MAX && r->comp_flat[w->an[i].rank])
        return self_overlap(r, w->an[i].piece, n);
    for (uint32_t m = i; m < j; m++) {
        const at_node *x = &w->an[m];
        uint32_t id = 2 * x->piece + (x->is_tail ? 0 : 1);
        w->pe[id] = (pend){L, out[2 * (m - i)], out[2 * (m - i) + 1]};
        w->members[w->nmembers++] = id;
        w->lv[L].count++;
    }
    return 0;
}

/* The node's last level holds exactly two classes, an[i, j1) and an[j1, e). If they are of two
 * components (not auxiliary), the documented tie rule puts the name that sorts first in front,
 * but where their surfaces only touch at this point the order around it may be the other one:
 * records, per member of the level (in its member order), the offsets with the two classes
 * swapped, and defers the level to resolve_ties. Not at a seed, whose QI is fixed. */
static int defer_tie(qi_ws *w, uint32_t n, uint32_t d, uint32_t i, uint32_t j1, uint32_t e) {
    if (w->an[i].rank == UINT32_MAX || w->an[j1].rank == UINT32_MAX || w->seed[n]) return 0;
    uint32_t L = w->nlv - 1, first = w->lv[L].first;
    if (hp_grow(&w->alt, &w->alt_cap, 2 * ((size_t)first + (e - i)), sizeof *w->alt) ||
        hp_grow(&w->acc_alt, &w->acc_alt_cap, d, sizeof *w->acc_alt) ||
        hp_grow(&w->ties, &w->ties_cap, w->nties + 1, sizeof *w->ties))
        return HP_ENOMEM;
    memset(w->acc_alt, 0, d * sizeof *w->acc_alt); /* the winding of the nearer levels */
    for (uint32_t m = 0; m < i; m++) w->acc_alt[w->an[m].slot] += w->an[m].contrib;
    int32_t tsum = 0, lo, hi;
    /* the second class first: its members sit behind the first class's in the level */
    class_offsets(w, d, j1, e, w->acc_alt, &tsum, w->alt + 2 * (first + (j1 - i)), &lo, &hi);
    class_offsets(w, d, i, j1, w->acc_alt, &tsum, w->alt + 2 * first, &lo, &hi);
    w->lv[L].deferred = TIE_WAITING;
    w->ties[w->nties++] = L;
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
        hp_grow(&w->wsum, &w->wsum_cap, 2 * (size_t)d + 1, sizeof *w->wsum) ||
        hp_grow(&w->offs, &w->offs_cap, 2 * (size_t)k, sizeof *w->offs))
        return HP_ENOMEM;
    memset(w->acc, 0, d * sizeof *w->acc);
    /* at most one level per piece end, one member per piece end */
    if (hp_grow(&w->lv, &w->lv_cap, w->nlv + k, sizeof *w->lv) ||
        hp_grow(&w->members, &w->members_cap, w->nmembers + k, sizeof *w->members))
        return HP_ENOMEM;
    nd->qi_first = w->nlv;

    int32_t tsum = 0; /* layers of nearer classes at this depth present at gap 0 */
    uint32_t level_start = 0, second = 0, nclasses = 0; /* the current level's classes */
    for (uint32_t i = 0; i < k;) {
        uint32_t j = class_end(w, i, k);
        int new_level = i == 0 || hp_depth_cmp(&w->an[i].depth, &w->an[i - 1].depth) != 0;
        if (new_level) {
            if (nclasses == 2 && (rc = defer_tie(w, n, d, level_start, second, i))) return rc;
            w->lv[w->nlv++] = (level){INT32_MIN, n, w->nmembers, 0, 0};
            tsum = 0;
            level_start = i;
            nclasses = 0;
        }
        if (++nclasses == 2) second = i;
        rc = add_class(r, w, n, d, i, j, &tsum);
        if (rc) return rc;
        i = j;
    }
    return nclasses == 2 ? defer_tie(w, n, d, level_start, second, k) : 0;
}

static int push_level(qi_ws *w, uint32_t L) {
    if (hp_grow(&w->stack, &w->stack_cap, w->nstack + 1, sizeof *w->stack)) return HP_ENOMEM;
    w->stack[w->nstack++] = L;
    return 0;
}

static int mismatch(hp_renderer_int *r, uint32_t piece, uint32_t node) {
    char name[HP_CURVE_NAME_LEN], at[64];
    hp_curve_name(r, r->pieces[piece].curve, name, sizeof name);
    return hp_fail(r, HP_ETOPOLOGY,
                   "inconsistent depth order at %s on %s: surfaces intersect or the curve data "
                   "(depths, folds) contradict each other",
                   hp_node_xy(r, node, at, sizeof at), name);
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
        const pend *oe = &w->pe[id ^ 1];       /* the piece's far end */
        if (oe->level == UINT32_MAX) continue; /* filled in when that node is prepared */
        level *ol = &w->lv[oe->level];
        if (ol->deferred == TIE_WAITING) { /* resolve_ties checks it against this piece */
            if (hp_grow(&w->tie_queue, &w->tie_queue_cap, w->ntie_queue + 1, sizeof *w->tie_queue))
                return HP_ENOMEM;
            w->tie_queue[w->ntie_queue++] = oe->level;
            ol->deferred = TIE_QUEUED;
        }
        if (ol->deferred) continue;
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

static int drain(hp_renderer_int *r, qi_ws *w) {
    while (w->nstack) {
        int rc = visit_level(r, w, w->stack[--w->nstack]);
        if (rc) return rc;
    }
    return 0;
}

/* Whether tied level L fits the pieces known so far with its classes in the prepared order
 * (swapped 0) or the other (1); *base is the base they imply, INT32_MIN if none is known. */
static int tie_fits(const hp_renderer_int *r, const qi_ws *w, uint32_t L, int swapped,
                    int32_t *base) {
    const level *lv = &w->lv[L];
    *base = INT32_MIN;
    for (uint32_t m = 0; m < lv->count; m++) {
        uint32_t id = w->members[lv->first + m];
        const hp_piece *pc = &r->pieces[id / 2];
        if (pc->q_above == INT32_MIN) continue;
        const int32_t *o = w->alt + 2 * (size_t)(lv->first + m);
        int32_t ca = swapped ? o[0] : w->pe[id].c_above, cb = swapped ? o[1] : w->pe[id].c_below;
        int32_t b = pc->q_above - ca;
        if (pc->q_below - cb != b || (*base != INT32_MIN && b != *base)) return 0;
        *base = b;
    }
    return 1;
}

static int tie_commit(qi_ws *w, uint32_t L, int swapped, int32_t base) {
    level *lv = &w->lv[L];
    for (uint32_t m = 0; swapped && m < lv->count; m++) {
        pend *pe = &w->pe[w->members[lv->first + m]];
        pe->c_above = w->alt[2 * (size_t)(lv->first + m)];
        pe->c_below = w->alt[2 * (size_t)(lv->first + m) + 1];
    }
    lv->deferred = TIE_NONE;
    lv->base = base;
    return base != INT32_MIN ? push_level(w, L) : 0;
}

/*
 * Two components at exactly one depth at a node: the documented tie rule (the name that sorts
 * first is in front) holds there unless the pieces around decide otherwise. Where two surfaces
 * touch at a single crossing, the order everywhere around it is the one that makes the
 * equations consistent; the rule's order would contradict it. So a tied level waits until the
 * traversal has reached some of its pieces from elsewhere, then takes the one order that fits
 * them (none: inconsistent input, reported), and only levels that nothing decides take the
 * rule's. Consistent input that the rule alone renders is decided exactly as before: the
 * pieces reached elsewhere carry the same QI either way, so the rule's order always fits.
 */
static int resolve_ties(hp_renderer_int *r, qi_ws *w) {
    uint32_t next = 0; /* ties before it are decided */
    for (;;) {
        /* A tie's fit changes only when one of its pieces gets its QI, which queues it. */
        while (w->ntie_queue) {
            uint32_t L = w->tie_queue[--w->ntie_queue];
            if (w->lv[L].deferred != TIE_QUEUED) continue;
            w->lv[L].deferred = TIE_WAITING;
            r->ntie_checks++;
            int32_t b0, b1;
            int f0 = tie_fits(r, w, L, 0, &b0), f1 = tie_fits(r, w, L, 1, &b1);
            if (!f0 && !f1) return mismatch(r, w->members[w->lv[L].first] / 2, w->lv[L].node);
            if (f0 && f1) continue;
            int rc = tie_commit(w, L, f1, f1 ? b1 : b0);
            if (!rc) rc = drain(r, w);
            if (rc) return rc;
        }
        /* Nothing decides the ties left: the first takes the rule's order. */
        while (next < w->nties && !w->lv[w->ties[next]].deferred) next++;
        if (next == w->nties) return 0;
        uint32_t L = w->ties[next];
        int32_t b0;
        r->ntie_checks++;
        tie_fits(r, w, L, 0, &b0);
        int rc = tie_commit(w, L, 0, b0);
        if (!rc) rc = drain(r, w);
        if (rc) return rc;
    }
}

int hp_qi(hp_renderer_int *r) {
    qi_ws *w = r->qi;
    if (!w) {
        w = r->qi = calloc(1, sizeof *w);
        if (!w) return hp_fail(r, HP_ENOMEM, "out of memory");
    }
    w->nlv = w->nmembers = w->nstack = w->nties = w->ntie_queue = 0;
    r->nties = r->ntie_checks = 0;
    if (hp_grow(&w->pe, &w->pe_cap, 2 * (size_t)r->npieces + 2, sizeof *w->pe))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    for (uint32_t i = 0; i < 2 * r->npieces; i++) w->pe[i].level = UINT32_MAX;
    if (hp_grow(&w->seed, &w->seed_cap, (size_t)r->nnodes + 1, 1))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    memset(w->seed, 0, r->nnodes);
    for (uint32_t s = 0; s < r->nseeds; s++) w->seed[r->seed_nodes[s]] = 1;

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
        int rc = drain(r, w);
        if (rc) return rc == HP_ENOMEM ? hp_fail(r, rc, "out of memory") : rc;
    }
    r->nties = w->nties;
    int rc = resolve_ties(r, w);
    if (rc) return rc == HP_ENOMEM ? hp_fail(r, rc, "out of memory") : rc;
    for (uint32_t i = 0; i < r->npieces; i++) {
        if (r->pieces[i].q_above == INT32_MIN) {
            char name[HP_CURVE_NAME_LEN];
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
    free(w->alt);
    free(w->ties);
    free(w->tie_queue);
    free(w->seed);
    free(w->acc_alt);
    free(w->offs);
    free(w);
    r->qi = NULL;
}
