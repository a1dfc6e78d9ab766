/*
 * render_int.h - the renderer's internal state, shared by the pipeline steps (internal).
 *
 * The hp_renderer owns every array here; each step appends to arrays that were cleared at the
 * start of a render and grows them with hp_grow, so steady-state renders do not allocate.
 * Steps return 0 or a negative HP_E* code and write their message with hp_fail.
 *
 * The arrangement graph the sweep produces:
 *  - nodes in lexicographic order of their points (node id order is sweep order);
 *  - edges from a node to a lexicographically larger node, each a bundle of one or more pieces of
 *    collinear curves (overlapping pieces of curves from different components share an edge), or
 *    a single curve's run of segments through vertices where nothing else happens (a pure change
 *    of direction makes no node);
 *  - at every node the rotation: its edge ends sorted counter-clockwise starting just after
 *    straight down: first the edges leaving to larger nodes (bottom to top), then the edges
 *    arriving from smaller nodes (top to bottom).
 */
#ifndef HP_RENDER_INT_H
#define HP_RENDER_INT_H

#include <stddef.h>
#include <stdint.h>

#include "exact.h"
#include "hp_render.h"

/* A curve of the scene, after the merge: points at the component's data. */
typedef struct hp_gcurve {
    const hp_vertex *v; /* its first vertex */
    const hp_curve *c;
    const hp_fold *folds; /* its folds, c->fold_count of them */
    uint32_t comp;        /* canonical rank of its component (name order) */
    uint32_t local;       /* index within its component */
    int32_t above, below;
    uint8_t aux;
} hp_gcurve;

/* A vertex event keyed by its point packed into one integer, lexicographic (x, then y; hp_vkey):
 * in the renderer's list (merge.c), curve is a global curve; in hp_component_events, a curve of
 * the component and `at` its vertex. */
typedef struct hp_gevent {
    int64_t key;
    uint32_t curve, at;
} hp_gevent;

static inline int64_t hp_vkey(int32_t x, int32_t y) {
    return (int64_t)x * 4294967296 + ((int64_t)y + 2147483648);
}

/* floor(n / w) for w > 0 and a quotient far inside int64: a double's estimate, made exact. */
static inline int64_t hp_floor_div(hp_i128 n, int64_t w) {
    int64_t f = (int64_t)((double)n / (double)w);
    while ((hp_i128)f * w > n) f--;
    while ((hp_i128)(f + 1) * w <= n) f++;
    return f;
}

/*
 * A sweep point (on the grid's range) as one integer that compares with a grid point's key v as
 * the points do: 2 v + 1 for a grid point; otherwise 2 hp_vkey of the smallest grid point after
 * it, which no grid point's 2 v + 1 equals. Keys of two points are in the points' order or
 * equal, so the sweep's crossing heap orders by key and then exactly, and the sweep compares its
 * next vertex with its next crossing without 128-bit arithmetic or a branch on the kind of point.
 */
static inline int64_t hp_pt_key(const hp_pt *q) {
    if (q->w == 1) return 2 * hp_vkey((int32_t)q->x, (int32_t)q->y) + 1;
    int64_t fx = hp_floor_div(q->x, q->w);
    if ((hp_i128)fx * q->w != q->x) return 2 * hp_vkey((int32_t)(fx + 1), INT32_MIN);
    int64_t fy = hp_floor_div(q->y, q->w);
    if ((hp_i128)fy * q->w != q->y) return 2 * hp_vkey((int32_t)fx, (int32_t)(fy + 1));
    return 2 * hp_vkey((int32_t)fx, (int32_t)fy) + 1;
}

/* Merges the sorted runs a[run[i] .. run[i + 1]), i < nruns, pairwise through b (as large as a);
 * returns whichever of a and b holds the result. Equal keys keep the order of their runs. The
 * run bounds are overwritten. */
hp_gevent *hp_merge_runs(hp_gevent *a, hp_gevent *b, size_t *run, size_t nruns);

typedef struct hp_node {
    hp_pt p;
    uint32_t rot_first; /* rotation slots rot[rot_first .. rot_first+deg) */
    uint32_t deg;
    uint32_t nfwd;     /* the first nfwd slots are edges leaving to larger nodes */
    uint32_t qi_first; /* QI bookkeeping of this node (qi.c), UINT32_MAX until touched */
} hp_node;

typedef struct hp_edge {
    uint32_t tail, head; /* tail < head */
    uint32_t slot_tail;  /* index of this edge in the tail's rotation (0-based within node) */
    uint32_t slot_head;
    uint32_t piece_first, npieces;
    int32_t dx, dy;   /* direction of the first segment, leaving the tail */
    int32_t hdx, hdy; /* direction of the last segment, arriving at the head */
} hp_edge;

typedef struct hp_piece {
    uint32_t curve;           /* global curve id */
    uint32_t seg;             /* segment index within the curve at the tail */
    uint32_t seg_head;        /* at the head: > seg only for a single curve's bends */
    int32_t q_above, q_below; /* QI on each side (qi.c); INT32_MIN unknown */
} hp_piece;

typedef struct hp_renderer {
    unsigned options; /* of the render under way: HP_RENDER_* */
    /* scene after merge */
    const hp_scene *scene;
    const hp_component **comps; /* canonical (name) order */
    uint32_t *comp_cluster;     /* connected group of the bbox-overlap graph, as its least rank */
    uint8_t *cluster_seen;      /* per cluster: its first event has been made a seed */
    uint8_t *comp_flat;         /* all boundary vertices at one depth: no face may hold it twice */
    hp_gcurve *curves;
    uint32_t ncurves;
    size_t comps_cap, curves_cap, comp_cluster_cap, cluster_seen_cap, comp_flat_cap;
    void *merge_tmp; /* merge.c scratch (bounding-box spans, then the cursor heap) */
    size_t merge_tmp_cap;
    /* every vertex event of the scene in key order, then one with key INT64_MAX (merge.c) */
    hp_gevent *events;
    uint32_t nevents;
    hp_gevent *events_tmp; /* merge.c scratch: the runs being merged */
    uint32_t *gcurve_of;   /* merge.c scratch: global curve id by (component offset + local) */
    size_t *runs;          /* merge.c scratch: run bounds */
    size_t events_cap, events_tmp_cap, gcurve_of_cap, runs_cap;

    /* arrangement */
    hp_node *nodes;
    hp_edge *edges;
    hp_piece *pieces;
    uint32_t *rot; /* edge id per rotation slot */
    uint32_t nnodes, nedges, npieces, nrot;
    size_t nodes_cap, edges_cap, pieces_cap, rot_cap;
    uint32_t ncrossings, nsegments;
    uint32_t *seed_nodes; /* nodes where QI is known to be 0 to the west */
    uint32_t nseeds;
    size_t seeds_cap;

    /* sweep workspace (sweep.c) */
    void *sweep;

    /* QI workspace (qi.c) */
    void *qi;
    uint32_t nties, ntie_checks; /* for hp_stats */

    /* faces and polygons (polygons.c) */
    void *poly;
    uint32_t nfaces; /* for hp_stats */

    /* result */
    hp_polygon *out_polys;
    hp_ring *out_rings;
    double *out_xy;
    uint32_t nout_polys, nout_rings, nout_xy;
    size_t out_polys_cap, out_rings_cap, out_xy_cap;
    hp_bedge *out_bedges; /* HP_RENDER_BOUNDARY */
    double *out_bxy;
    uint32_t nout_bedges, nout_bxy;
    size_t out_bedges_cap, out_bxy_cap;

    char *err;
    size_t errlen;
} hp_renderer_int;

/* Grows *arr (element size esz) so that it holds at least `need` elements. 0 or HP_ENOMEM. */
int hp_grow_slow(void *arr, size_t *cap, size_t need, size_t esz);
static inline int hp_grow(void *arr, size_t *cap, size_t need, size_t esz) {
    return need <= *cap ? 0 : hp_grow_slow(arr, cap, need, esz);
}

/* Writes a message into the renderer's error buffer and returns code. */
int hp_fail(hp_renderer_int *r, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Names a global curve for messages: "component 'palm' curve 12". */
#define HP_CURVE_NAME_LEN 256 /* at least HP_MSG_CURVE_LEN (msg.h) */
void hp_curve_name(const hp_renderer_int *r, uint32_t gcurve, char *buf, size_t len);
/* A node's point for messages, in the caller's units (msg.h). */
const char *hp_node_xy(const hp_renderer_int *r, uint32_t node, char *buf, size_t len);

/* The pipeline steps, in order. */
int hp_merge(hp_renderer_int *r, const hp_scene *scene); /* merge.c */
int hp_sweep(hp_renderer_int *r);                        /* sweep.c */
int hp_qi(hp_renderer_int *r);                           /* qi.c */
int hp_polygons(hp_renderer_int *r);                     /* polygons.c */
/* round.c: repairs an output ring of *count points after rounding (repeats and fold-back
 * spikes removed, *count updated; with `tight`, also a pair of points that rounding swapped);
 * 1 if it keeps an area of its orientation (counter-clockwise when outer), 0 if it collapsed and
 * must be left out. at[0 .. nat) are the positions of the rounded points of a ring that is simple
 * before its rounding, so that repeats and spikes are looked for beside them only; with at NULL,
 * anywhere. */
int hp_round_ring(double *xy, uint32_t *count, int outer, int tight, const uint32_t *at,
                  uint32_t nat);
/* Whether rounding can have swapped two points of a ring of m points: an edge at one of its
 * rounded points (positions at[0 .. n)) is short enough (between grid points, edges are 1 or
 * longer). The `tight` of hp_round_ring. */
int hp_round_tight(const double *xy, uint32_t m, const uint32_t *at, uint32_t n);
void hp_sweep_free(hp_renderer_int *r);
void hp_qi_free(hp_renderer_int *r);
void hp_polygons_free(hp_renderer_int *r);

/* Vertex k of global curve g. */
static inline const hp_vertex *hp_cv(const hp_renderer_int *r, uint32_t g, uint32_t k) {
    return r->curves[g].v + k;
}

/* A curve's fold at `vertex`, or NULL: its folds are sorted by vertex (the validator's rule), so
 * a curve with a fold at every one of many vertices costs a logarithm per lookup, not a scan. */
static inline const hp_fold *hp_fold_at(const hp_fold *f, uint32_t n, uint32_t vertex) {
    uint32_t lo = 0, hi = n;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (f[mid].vertex < vertex)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && f[lo].vertex == vertex ? &f[lo] : NULL;
}

/* The edge end at rotation slot s of node n: edge id. */
static inline uint32_t hp_rot_edge(const hp_renderer_int *r, const hp_node *n, uint32_t s) {
    return r->rot[n->rot_first + s];
}

#endif
