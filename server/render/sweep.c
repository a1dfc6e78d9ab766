/*
 * sweep.c - runtime step 2: the graph of boundary intersections (Bentley-Ottmann).
 *
 * In:  r->curves in order of first vertex (merge.c).
 * Out: the arrangement graph of render_int.h: nodes at every event point in lexicographic order,
 *      edges (bundles of collinear curve pieces) between them, and each node's rotation.
 *
 * X-structure: the merged start list, the merged list of vertex events (every curve vertex but
 * the first: changes of direction and ends, integer points; merge.c) and a binary heap of
 * crossings of neighbouring curves (rational points). Every event at one point is handled as a
 * group: the active curves through the point are contiguous in the Y-structure, found from any
 * one of them (curve -> position back-pointers) by growing the range while neighbours pass
 * through the point, so only a group made of curve starts alone needs a search. The group is
 * replaced by its continuing and starting curves sorted by outgoing direction (the paper's small
 * sort of the relevant subsequence), and only the group's two outer neighbours are tested for new
 * crossings. Curves of one component are not tested against each other when the component is
 * presplit, and curves of components in different bounding-box groups (merge.c) never are.
 *
 * The Y-structure is an array of curve ids from bottom to top with a position per curve, between
 * two sentinel lines (ids ncurves and ncurves + 1) outside the grid. The crossing heap is ordered
 * by hp_pt_key, so the next crossing is compared with the next vertex as two integers.
 */
#define _GNU_SOURCE /* qsort_r */
#include <stdlib.h>
#include <string.h>

#include "render_int.h"

static inline hp_pt vkey_pt(int64_t k) {
    /* y + 2^31 is in [0, 2^32): the high half is x (arithmetic shift), the low half y + 2^31 */
    return hp_pt_of((int32_t)(k >> 32), (int32_t)((k & 0xffffffff) - 2147483648));
}

typedef struct xevent {
    hp_pt p;
    int64_t k; /* hp_pt_key(p): the heap orders by it, then exactly */
    uint32_t a, b;
} xevent;

typedef struct cstate {
    const hp_vertex *a; /* the current segment's first vertex (hot: every comparison reads it) */
    int32_t ylo, yhi;   /* the current segment's y range: the pair test's box */
    uint32_t seg;       /* current segment: vertices seg, seg+1 */
    uint32_t piece_seg; /* segment the current piece began on */
    uint32_t pos;       /* position in the Y array while active */
    uint32_t last_node; /* node where the current piece began */
    uint32_t last_slot; /* rotation slot of that node reserved for the piece's edge */
    uint32_t last_seg;  /* index of the curve's last segment */
    uint32_t cluster;   /* bounding-box group of its component: other groups are never tested */
    uint32_t self;      /* component rank for a presplit component's boundary, else NO_SELF */
    uint32_t nfolds;
} cstate;

#define NO_SELF UINT32_MAX

typedef struct sweep_ws {
    const hp_gevent *ev; /* r->events */
    uint32_t nev, evn;   /* their number; the next one */
    xevent *xh;
    size_t xh_cap;
    uint32_t nxh;
    cstate *cs;
    size_t cs_cap;
    uint32_t *y;
    size_t y_cap;
    uint32_t ny;
    uint32_t *block, *list; /* scratch for one event group */
    size_t block_cap, list_cap;
} sweep_ws;

/* ---- the crossing heap ---- */

static inline int xless(const xevent *a, const xevent *b) {
    if (a->k != b->k) return a->k < b->k;
    return hp_pt_cmp(&a->p, &b->p) < 0;
}

static int xpush(sweep_ws *w, const hp_pt *p, uint32_t a, uint32_t b) {
    if (hp_grow(&w->xh, &w->xh_cap, w->nxh + 1, sizeof *w->xh)) return HP_ENOMEM;
    uint32_t i = w->nxh++;
    xevent e = {*p, hp_pt_key(p), a, b};
    while (i > 0) {
        uint32_t q = (i - 1) / 2;
        if (!xless(&e, &w->xh[q])) break;
        w->xh[i] = w->xh[q];
        i = q;
    }
    w->xh[i] = e;
    return 0;
}

static void xpop(sweep_ws *w) {
    xevent e = w->xh[--w->nxh];
    uint32_t n = w->nxh, i = 0;
    for (;;) {
        uint32_t l = 2 * i + 1;
        if (l >= n) break;
        if (l + 1 < n && xless(&w->xh[l + 1], &w->xh[l])) l++;
        if (!xless(&w->xh[l], &e)) break;
        w->xh[i] = w->xh[l];
        i = l;
    }
    if (n) w->xh[i] = e;
}

/* ---- segments of curves ---- */

/* Makes the segment from vertex a the curve's current one. */
static inline void set_segment(cstate *cs, const hp_vertex *a) {
    cs->a = a;
    cs->ylo = a[0].y < a[1].y ? a[0].y : a[1].y;
    cs->yhi = a[0].y ^ a[1].y ^ cs->ylo;
}

static inline const hp_vertex *seg_a(const hp_renderer_int *r, const sweep_ws *w, uint32_t c) {
    (void)r;
    return w->cs[c].a;
}

static inline int through(const hp_renderer_int *r, const sweep_ws *w, uint32_t c, const hp_pt *p) {
    const hp_vertex *a = seg_a(r, w, c);
    return hp_orient(a, a + 1, p) == 0;
}

static void seg_dir(const hp_renderer_int *r, const sweep_ws *w, uint32_t c, int64_t *dx,
                    int64_t *dy) {
    const hp_vertex *a = seg_a(r, w, c);
    *dx = (int64_t)a[1].x - a[0].x;
    *dy = (int64_t)a[1].y - a[0].y;
}

/* The segments' intersection, if after p, scheduled as a crossing of a (below) and b (above). */
static __attribute__((noinline)) int schedule_crossing(sweep_ws *w, uint32_t a, uint32_t b,
                                                       const hp_vertex *sa, const hp_vertex *sb,
                                                       const hp_pt *p) {
    hp_pt q;
    if (!hp_seg_intersect(sa, sa + 1, sb, sb + 1, &q)) return 0;
    if (hp_pt_cmp(&q, p) <= 0) return 0;
    return xpush(w, &q, a, b) ? HP_ENOMEM : 0;
}

/* Tests neighbours a (below) and b (above) for a crossing after p and schedules it. Inline: most
 * pairs are rejected by the filters or the segments' y ranges. Their x ranges need no test: both
 * segments are active at p, so both hold p's x. */
static inline int test_pair(sweep_ws *w, uint32_t a, uint32_t b, const hp_pt *p) {
    const cstate *ca = &w->cs[a], *cb = &w->cs[b];
    /* one unpredictable decision instead of four: the bitwise operators evaluate every test */
    int skip = ((ca->self == cb->self) & (ca->self != NO_SELF)) | (ca->cluster != cb->cluster) |
               (ca->yhi < cb->ylo) | (cb->yhi < ca->ylo);
    if (skip) return 0;
    return schedule_crossing(w, a, b, ca->a, cb->a, p);
}

/* ---- one event group ---- */

typedef struct sort_ctx {
    const hp_renderer_int *r;
    const sweep_ws *w;
} sort_ctx;

/* Renders run in parallel on separate renderers: comparators take their context (qsort_r). */
static int by_direction(const void *pa, const void *pb, void *ctx) {
    const sort_ctx *sc = ctx;
    uint32_t a = *(const uint32_t *)pa, b = *(const uint32_t *)pb;
    int64_t ax, ay, bx, by;
    seg_dir(sc->r, sc->w, a, &ax, &ay);
    seg_dir(sc->r, sc->w, b, &bx, &by);
    int c = hp_dir_cmp(ax, ay, bx, by);
    if (c) return c;
    return (a > b) - (a < b);
}

/* Insertion sort for the usual tiny groups; qsort beyond. */
static void sort_group(const hp_renderer_int *r, const sweep_ws *w, uint32_t *v, uint32_t n) {
    sort_ctx sc = {r, w};
    if (n > 16) {
        qsort_r(v, n, sizeof *v, by_direction, &sc);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        uint32_t x = v[i], j = i;
        while (j > 0 && by_direction(&v[j - 1], &x, &sc) > 0) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
}

/* Whether curve c's vertex at p is a plain change of direction: not its end, no fold there, and
 * no curve starting at p. */
static int pure_bend(const hp_renderer_int *r, const sweep_ws *w, uint32_t c, const hp_pt *p,
                     uint32_t next_start) {
    const hp_gcurve *g = &r->curves[c];
    uint32_t k = w->cs[c].seg + 1; /* the vertex at p */
    if (k + 1 >= g->c->count || hp_vert_pt_cmp(g->v + k, p) != 0) return 0;
    if (next_start < r->ncurves && hp_vert_pt_cmp(r->curves[next_start].v, p) == 0) return 0;
    return hp_fold_at(g->folds, g->c->fold_count, k) == NULL;
}

static uint32_t find_lower(const hp_renderer_int *r, const sweep_ws *w, const hp_pt *p) {
    uint32_t lo = 1, hi = w->ny - 1; /* first position whose segment p is not above */
    while (lo < hi) {
        uint32_t mid = (lo + hi) / 2;
        const hp_vertex *a = seg_a(r, w, w->y[mid]);
        if (hp_orient(a, a + 1, p) > 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static int add_node(hp_renderer_int *r, const hp_pt *p, uint32_t deg, uint32_t nfwd, uint32_t *id) {
    if (hp_grow(&r->nodes, &r->nodes_cap, r->nnodes + 1, sizeof *r->nodes) ||
        hp_grow(&r->rot, &r->rot_cap, r->nrot + deg, sizeof *r->rot))
        return HP_ENOMEM;
    hp_node *n = &r->nodes[r->nnodes];
    n->p = *p;
    n->rot_first = r->nrot;
    n->deg = deg;
    n->nfwd = nfwd;
    n->qi_first = UINT32_MAX;
    for (uint32_t i = 0; i < deg; i++) r->rot[r->nrot + i] = UINT32_MAX;
    r->nrot += deg;
    *id = r->nnodes++;
    return 0;
}

/* Creates the edges arriving at the new node from the block (top to bottom = rotation order). */
static int add_incoming(hp_renderer_int *r, sweep_ws *w, uint32_t lo, uint32_t hi, uint32_t node,
                        uint32_t nfwd) {
    const uint32_t *oldseg = w->block; /* segments the pieces lie on, before advancing */
    uint32_t slot = nfwd;
    /* at most one edge and one piece per arriving curve */
    if (hp_grow(&r->edges, &r->edges_cap, r->nedges + (hi - lo), sizeof *r->edges) ||
        hp_grow(&r->pieces, &r->pieces_cap, r->npieces + (hi - lo), sizeof *r->pieces))
        return HP_ENOMEM;
    for (uint32_t i = hi; i > lo;) {
        uint32_t c = w->y[i - 1];
        uint32_t tail = w->cs[c].last_node, tslot = w->cs[c].last_slot;
        const hp_vertex *t = r->curves[c].v + w->cs[c].piece_seg;
        hp_edge *e = &r->edges[r->nedges];
        e->tail = tail;
        e->head = node;
        e->slot_tail = tslot;
        e->slot_head = slot;
        e->piece_first = r->npieces;
        e->npieces = 0;
        const hp_vertex *a = r->curves[c].v + oldseg[i - 1 - lo];
        e->dx = t[1].x - t[0].x;
        e->dy = t[1].y - t[0].y;
        e->hdx = a[1].x - a[0].x;
        e->hdy = a[1].y - a[0].y;
        while (i > lo && w->cs[w->y[i - 1]].last_node == tail &&
               w->cs[w->y[i - 1]].last_slot == tslot) {
            uint32_t cc = w->y[--i];
            r->pieces[r->npieces++] =
                (hp_piece){cc, w->cs[cc].piece_seg, oldseg[i - lo], INT32_MIN, INT32_MIN};
            e->npieces++;
        }
        r->rot[r->nodes[tail].rot_first + tslot] = r->nedges;
        r->rot[r->nodes[node].rot_first + slot] = r->nedges;
        r->nedges++;
        slot++;
    }
    return 0;
}

static uint32_t count_groups(const hp_renderer_int *r, const sweep_ws *w, const uint32_t *v,
                             uint32_t n, int outgoing) {
    uint32_t g = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (i == 0) {
            g++;
            continue;
        }
        if (outgoing) {
            int64_t ax, ay, bx, by;
            seg_dir(r, w, v[i - 1], &ax, &ay);
            seg_dir(r, w, v[i], &bx, &by);
            if (hp_cross(ax, ay, bx, by) != 0) g++;
        } else if (w->cs[v[i - 1]].last_node != w->cs[v[i]].last_node ||
                   w->cs[v[i - 1]].last_slot != w->cs[v[i]].last_slot) {
            g++;
        }
    }
    return g;
}

/* Two curves cross inside a segment of each and nothing else happens at p: the general group
 * below reduced to what it computes for them (the most common node of a hand pose). They swap in
 * the Y-structure; the lower one, a, leaves above b. 1 if handled, 0 if the general path must
 * take it, or a negative error. */
static int cross_two(hp_renderer_int *r, sweep_ws *w, const hp_pt *p, uint32_t lo) {
    uint32_t a = w->y[lo], b = w->y[lo + 1];
    cstate *ca = &w->cs[a], *cb = &w->cs[b];
    int64_t ax, ay, bx, by;
    seg_dir(r, w, a, &ax, &ay);
    seg_dir(r, w, b, &bx, &by);
    if (hp_cross(bx, by, ax, ay) <= 0) return 0; /* not a crossing from a below to a above */
    if (hp_grow(&w->block, &w->block_cap, 2, sizeof *w->block)) return HP_ENOMEM;
    w->block[0] = ca->seg;
    w->block[1] = cb->seg;
    uint32_t node;
    if (add_node(r, p, 4, 2, &node) || add_incoming(r, w, lo, lo + 2, node, 2)) return HP_ENOMEM;
    w->y[lo] = b;
    w->y[lo + 1] = a;
    cb->pos = lo;
    ca->pos = lo + 1;
    cb->last_node = ca->last_node = node;
    cb->last_slot = 0;
    ca->last_slot = 1;
    cb->piece_seg = cb->seg;
    ca->piece_seg = ca->seg;
    r->ncrossings++;
    int rc = test_pair(w, w->y[lo - 1], b, p);
    if (!rc) rc = test_pair(w, a, w->y[lo + 2], p);
    return rc ? rc : 1;
}

/* crossing: 0 none at p, 1 crossings with vertices or starts at p, 2 crossings alone. */
static int handle_group(hp_renderer_int *r, sweep_ws *w, const hp_pt *p, uint32_t known,
                        uint32_t *next_start, int crossing) {
    uint32_t lo, hi;
    if (known != UINT32_MAX) {
        lo = w->cs[known].pos;
        hi = lo + 1;
        /* the bounds are asked after through(), which is false at a sentinel for a scene on
         * the grid, so they are predictable and keep an unvalidated scene off it in bounds */
        while (through(r, w, w->y[lo - 1], p) && lo > 1) lo--;
        while (through(r, w, w->y[hi], p) && hi + 1 < w->ny) hi++;
        if (crossing == 2 && hi - lo == 2) {
            int rc = cross_two(r, w, p, lo);
            if (rc) return rc < 0 ? rc : 0;
        }
        if (hi - lo == 1 && !crossing && pure_bend(r, w, known, p, *next_start)) {
            /* one curve changes direction and nothing else happens here: no node */
            cstate *cs = &w->cs[known];
            cs->seg++;
            set_segment(cs, cs->a + 1);
            int rc = test_pair(w, w->y[lo - 1], known, p);
            if (!rc) rc = test_pair(w, known, w->y[hi], p);
            return rc;
        }
    } else {
        lo = hi = find_lower(r, w, p);
        while (through(r, w, w->y[hi], p) && hi + 1 < w->ny) hi++;
    }

    /* incoming block, bottom to top, for the rotation (reversed there) */
    uint32_t nin = count_groups(r, w, w->y + lo, hi - lo, 0);

    /* continuing curves and new starts */
    uint32_t n = 0;
    if (hp_grow(&w->list, &w->list_cap, (hi - lo) + 1, sizeof *w->list) ||
        hp_grow(&w->block, &w->block_cap, (hi - lo) + 1, sizeof *w->block))
        return HP_ENOMEM;
    for (uint32_t i = lo; i < hi; i++) {
        uint32_t c = w->y[i];
        w->block[i - lo] = w->cs[c].seg;
        const hp_vertex *a = seg_a(r, w, c);
        if (hp_vert_pt_cmp(a + 1, p) == 0) {
            if (w->cs[c].seg + 2 == r->curves[c].c->count) continue; /* ends here */
            w->cs[c].seg++;
            set_segment(&w->cs[c], a + 1);
        }
        w->list[n++] = c;
    }
    while (*next_start < r->ncurves && hp_vert_pt_cmp(r->curves[*next_start].v, p) == 0) {
        if (hp_grow(&w->list, &w->list_cap, n + 1, sizeof *w->list)) return HP_ENOMEM;
        uint32_t c = (*next_start)++;
        const hp_gcurve *g = &r->curves[c];
        cstate *cs = &w->cs[c];
        cs->seg = 0;
        set_segment(cs, g->v);
        cs->last_seg = g->c->count - 2;
        cs->cluster = r->comp_cluster[g->comp];
        cs->self = !g->aux && (r->comps[g->comp]->flags & HP_COMP_PRESPLIT) ? g->comp : NO_SELF;
        cs->nfolds = g->c->fold_count;
        w->list[n++] = c;
        uint32_t cl = r->comp_cluster[r->curves[c].comp];
        if (!r->cluster_seen[cl]) { /* nothing of another group covers its first point */
            r->cluster_seen[cl] = 1;
            if (hp_grow(&r->seed_nodes, &r->seeds_cap, r->nseeds + 1, sizeof *r->seed_nodes))
                return HP_ENOMEM;
            r->seed_nodes[r->nseeds++] = r->nnodes; /* the node made below */
        }
    }
    sort_group(r, w, w->list, n);
    uint32_t nout = count_groups(r, w, w->list, n, 1);

    uint32_t node;
    if (add_node(r, p, nout + nin, nout, &node)) return HP_ENOMEM;
    if (add_incoming(r, w, lo, hi, node, nout)) return HP_ENOMEM;

    /* replace y[lo, hi) by list[0, n) */
    uint32_t old = hi - lo;
    if (n != old) {
        if (hp_grow(&w->y, &w->y_cap, w->ny - old + n, sizeof *w->y)) return HP_ENOMEM;
        memmove(w->y + lo + n, w->y + hi, (w->ny - hi) * sizeof *w->y);
        w->ny = w->ny - old + n;
        for (uint32_t i = lo + n; i < w->ny; i++) w->cs[w->y[i]].pos = i;
    }
    uint32_t slot = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t c = w->list[i];
        if (i > 0) {
            int64_t ax, ay, bx, by;
            seg_dir(r, w, w->list[i - 1], &ax, &ay);
            seg_dir(r, w, c, &bx, &by);
            if (hp_cross(ax, ay, bx, by) != 0) slot++;
        }
        w->y[lo + i] = c;
        w->cs[c].pos = lo + i;
        w->cs[c].last_node = node;
        w->cs[c].last_slot = slot;
        w->cs[c].piece_seg = w->cs[c].seg;
    }
    if (crossing) r->ncrossings++;

    /* new neighbours */
    int rc = 0;
    rc = test_pair(w, w->y[lo - 1], w->y[lo], p);
    if (!rc && n) rc = test_pair(w, w->y[lo + n - 1], w->y[lo + n], p);
    return rc;
}

/* The smallest event is the only one at p: a vertex of one curve, no start, no crossing. If it is
 * a plain change of direction with no other curve through p, advances the curve in place (no
 * node) and returns 1; otherwise returns 0 and the event is handled as a group. */
static int lone_bend(hp_renderer_int *r, sweep_ws *w, const hp_pt *p) {
    uint32_t c = w->ev[w->evn].curve;
    cstate *cs = &w->cs[c];
    uint32_t k = cs->seg + 1; /* the vertex at p */
    if (cs->seg >= cs->last_seg || hp_vkey(cs->a[1].x, cs->a[1].y) != w->ev[w->evn].key) return 0;
    if (cs->nfolds && hp_fold_at(r->curves[c].folds, cs->nfolds, k)) return 0;
    uint32_t lo = cs->pos;
    if (through(r, w, w->y[lo - 1], p) | through(r, w, w->y[lo + 1], p)) return 0;
    cs->seg++;
    set_segment(cs, cs->a + 1);
    w->evn++;
    int rc = test_pair(w, w->y[lo - 1], c, p);
    if (!rc) rc = test_pair(w, c, w->y[lo + 1], p);
    return rc ? rc : 1;
}

/* Lines below and above the whole grid, never tested against a curve (clusters of their own) and
 * never through an event point, at the two ends of the Y-structure: every active curve has a
 * neighbour on either side, and the loops need no bounds tests. */
static const hp_vertex sentinel_v[2][2] = {
    {{.x = -(1 << 22), .y = -(1 << 22)}, {.x = 1 << 22, .y = -(1 << 22)}},
    {{.x = -(1 << 22), .y = 1 << 22}, {.x = 1 << 22, .y = 1 << 22}}};

static void add_sentinels(const hp_renderer_int *r, sweep_ws *w) {
    for (uint32_t i = 0; i < 2; i++) {
        cstate *cs = &w->cs[r->ncurves + i];
        memset(cs, 0, sizeof *cs);
        set_segment(cs, sentinel_v[i]);
        cs->cluster = UINT32_MAX - i;
        cs->self = NO_SELF;
        cs->pos = i;
        w->y[i] = r->ncurves + i;
    }
    w->ny = 2;
}

int hp_sweep(hp_renderer_int *r) {
    sweep_ws *w = r->sweep;
    if (!w) {
        w = r->sweep = calloc(1, sizeof *w);
        if (!w) return hp_fail(r, HP_ENOMEM, "out of memory");
    }
    w->nxh = 0;
    w->ev = r->events;
    w->nev = r->nevents;
    w->evn = 0;
    r->nnodes = r->nedges = r->npieces = r->nrot = r->ncrossings = r->nseeds = 0;
    r->nsegments = 0;
    if (hp_grow(&w->cs, &w->cs_cap, (size_t)r->ncurves + 2, sizeof *w->cs) ||
        hp_grow(&w->y, &w->y_cap, (size_t)r->ncurves + 2, sizeof *w->y))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    add_sentinels(r, w);
    for (uint32_t i = 0; i < r->ncurves; i++) r->nsegments += r->curves[i].c->count - 1;

    uint32_t next_start = 0, ks_of = UINT32_MAX;
    int64_t ks = INT64_MAX;
    for (;;) {
        /* the smallest pending point among starts, vertex events (integer keys) and crossings */
        if (ks_of != next_start) { /* the next start's key, recomputed when a curve starts */
            ks_of = next_start;
            ks = next_start < r->ncurves
                     ? hp_vkey(r->curves[next_start].v->x, r->curves[next_start].v->y)
                     : INT64_MAX;
        }
        int64_t kv = ks, ke = w->ev[w->evn].key; /* INT64_MAX past the last */
        if (ke < kv) kv = ke;
        hp_pt p;
        int xc; /* sign of (next crossing - p) */
        if (kv != INT64_MAX) {
            p = vkey_pt(kv);
            int64_t pk = 2 * kv + 1, xk = w->nxh ? w->xh[0].k : INT64_MAX;
            xc = (xk > pk) - (xk < pk);
            if ((r->options & HP_RENDER_SELF_CHECK) && w->nxh && xc != hp_pt_cmp(&w->xh[0].p, &p))
                return hp_fail(r, HP_EINTERNAL, "sweep: a crossing's key misorders it");
            if (xc < 0) p = w->xh[0].p;
        } else if (w->nxh) {
            p = w->xh[0].p;
            xc = 0;
        } else {
            break;
        }
        if (xc > 0 && ks != kv && ke == kv && w->ev[w->evn + 1].key != kv) {
            int rc = lone_bend(r, w, &p);
            if (rc < 0) return hp_fail(r, rc, "out of memory in the sweep");
            if (rc) continue;
        }

        uint32_t known = UINT32_MAX;
        int crossing = 0, alone = kv == INT64_MAX || xc < 0; /* no vertex, no start at p */
        while (w->evn < w->nev && xc >= 0 && w->ev[w->evn].key == kv) {
            known = w->ev[w->evn].curve;
            w->evn++;
        }
        while (w->nxh && hp_pt_cmp(&w->xh[0].p, &p) == 0) {
            known = w->xh[0].a;
            crossing = 1;
            xpop(w);
        }
        int rc = handle_group(r, w, &p, known, &next_start, crossing ? 1 + alone : 0);
        if (rc) return hp_fail(r, rc, "out of memory in the sweep");
    }
    for (uint32_t i = 0; i < r->nrot; i++)
        if (r->rot[i] == UINT32_MAX) return hp_fail(r, HP_EINTERNAL, "sweep left an open edge");
    return 0;
}

void hp_sweep_free(hp_renderer_int *r) {
    sweep_ws *w = r->sweep;
    if (!w) return;
    free(w->xh);
    free(w->cs);
    free(w->y);
    free(w->block);
    free(w->list);
    free(w);
    r->sweep = NULL;
}
