/*
 * merge.c - runtime step 1: combine the presorted curve lists of the scene's components.
 *
 * In:  a scene (components whose curves are each sorted by first vertex).
 * Out: r->comps in canonical order (component names, so that nothing depends on input order),
 *      r->comp_cluster (the connected groups of components whose bounding boxes overlap: curves of
 *      different groups are never intersected with each other, and each group's first event is
 *      a point of known QI), r->curves, every curve of the scene in lexicographic order of its
 *      first vertex - the sweep's start events - and r->events, every other curve vertex in
 *      lexicographic order - its vertex events. The components are only read (non-destructive):
 *      the curves by a k-way merge over per-component cursors kept in a small binary heap, the
 *      vertices by merging the components' sorted event lists pairwise.
 */
#include <stdlib.h>
#include <string.h>

#include "render_int.h"

typedef struct cursor {
    uint32_t comp, next; /* next curve index in that component */
    uint32_t base;       /* the component's first slot in r->gcurve_of */
} cursor;

static const hp_vertex *cursor_vertex(const hp_renderer_int *r, const cursor *c) {
    const hp_component *k = r->comps[c->comp];
    return &k->verts[k->curves[c->next].first];
}

/* Heap order: first vertex, then component rank (deterministic ties). */
static int cursor_less(const hp_renderer_int *r, const cursor *a, const cursor *b) {
    int c = hp_vert_cmp(cursor_vertex(r, a), cursor_vertex(r, b));
    if (c) return c < 0;
    return a->comp < b->comp;
}

static void sift_down(const hp_renderer_int *r, cursor *h, uint32_t n, uint32_t i) {
    for (;;) {
        uint32_t l = 2 * i + 1, m = i;
        if (l < n && cursor_less(r, &h[l], &h[m])) m = l;
        if (l + 1 < n && cursor_less(r, &h[l + 1], &h[m])) m = l + 1;
        if (m == i) return;
        cursor t = h[i];
        h[i] = h[m];
        h[m] = t;
        i = m;
    }
}

/* A render reads every curve and vertex of its components, which a stream of renders over many
 * poses finds in no cache; asking for all of them up front overlaps the misses that the sweep
 * would otherwise take one after another (about 4% of a cold hand pose's time in bench_pose). */
static void prefetch_components(const hp_component *const *comps, uint32_t n) {
    for (uint32_t i = 0; i < n; i++) {
        const hp_component *k = comps[i];
        const char *spans[3] = {(const char *)k->curves, (const char *)k->verts,
                                (const char *)k->folds};
        size_t sizes[3] = {k->ncurves * sizeof *k->curves, k->nverts * sizeof *k->verts,
                           k->nfolds * sizeof *k->folds};
        for (int s = 0; s < 3; s++)
            for (size_t o = 0; o < sizes[s]; o += 64) __builtin_prefetch(spans[s] + o);
        __builtin_prefetch(k->name);
    }
}

/* A planar component (every boundary vertex at one depth) can never cover a point twice. */
static uint8_t is_flat(const hp_component *k) {
    int have = 0;
    int32_t z = 0;
    for (uint32_t i = 0; i < k->ncurves; i++) {
        const hp_curve *c = &k->curves[i];
        if (c->flags & HP_CURVE_AUX) continue;
        for (uint32_t j = 0; j < c->count; j++) {
            int32_t vz = k->verts[c->first + j].z;
            if (have && vz != z) return 0;
            z = vz;
            have = 1;
        }
    }
    return 1;
}

static int comp_name_cmp(const void *a, const void *b) {
    const hp_component *x = *(const hp_component *const *)a, *y = *(const hp_component *const *)b;
    return strcmp(x->name, y->name);
}

static int bbox_overlap(const int32_t *a, const int32_t *b) {
    return a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3];
}

typedef struct xspan {
    int32_t xmin;
    uint32_t comp;
} xspan;

static int xspan_cmp(const void *a, const void *b) {
    const xspan *x = a, *y = b;
    if (x->xmin != y->xmin) return x->xmin < y->xmin ? -1 : 1;
    return (x->comp > y->comp) - (x->comp < y->comp);
}

static uint32_t find(uint32_t *uf, uint32_t x) {
    while (uf[x] != x) {
        uf[x] = uf[uf[x]];
        x = uf[x];
    }
    return x;
}

/* Groups components by bounding-box overlap: sort by xmin, scan forward, union-find. */
static int mark_clusters(hp_renderer_int *r, uint32_t n) {
    uint32_t *uf = r->comp_cluster;
    for (uint32_t i = 0; i < n; i++) uf[i] = i;
    if (n < 2) return 0;
    if (hp_grow(&r->merge_tmp, &r->merge_tmp_cap, n * sizeof(xspan), 1))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    xspan *s = r->merge_tmp;
    uint32_t ns = 0;
    for (uint32_t i = 0; i < n; i++) /* an empty component joins nothing (its box is empty) */
        if (r->comps[i]->ncurves) s[ns++] = (xspan){r->comps[i]->bbox[0], i};
    if (ns > 16) {
        qsort(s, ns, sizeof *s, xspan_cmp);
    } else { /* a hand pose has six components: insertion sort */
        for (uint32_t i = 1; i < ns; i++) {
            xspan x = s[i];
            uint32_t j = i;
            for (; j > 0 && xspan_cmp(&s[j - 1], &x) > 0; j--) s[j] = s[j - 1];
            s[j] = x;
        }
    }
    for (uint32_t i = 0; i < ns; i++) {
        const int32_t *a = r->comps[s[i].comp]->bbox;
        for (uint32_t j = i + 1; j < ns && s[j].xmin <= a[2]; j++) {
            const int32_t *b = r->comps[s[j].comp]->bbox;
            if (!bbox_overlap(a, b)) continue;
            uint32_t x = find(uf, s[i].comp), y = find(uf, s[j].comp);
            if (x != y) uf[x > y ? x : y] = x < y ? x : y;
        }
    }
    for (uint32_t i = 0; i < n; i++) uf[i] = find(uf, i);
    return 0;
}

/* Merges sorted runs a and b into out; on equal keys a's event comes first. Each step picks its
 * source without a branch: which list holds a random pose's next vertex is a coin toss that a
 * priority queue of vertices mispredicts at every level. */
static void merge_two(const hp_gevent *a, size_t na, const hp_gevent *b, size_t nb,
                      hp_gevent *out) {
    size_t i = 0, j = 0, k = 0;
    while (i < na && j < nb) {
        int from_b = b[j].key < a[i].key;
        const hp_gevent *s = from_b ? &b[j] : &a[i];
        out[k++] = *s;
        j += from_b;
        i += !from_b;
    }
    memcpy(out + k, a + i, (na - i) * sizeof *out);
    memcpy(out + k + (na - i), b + j, (nb - j) * sizeof *out);
}

hp_gevent *hp_merge_runs(hp_gevent *a, hp_gevent *b, size_t *run, size_t nruns) {
    size_t end = run[nruns];
    while (nruns > 1) {
        size_t out = 0;
        for (size_t i = 0; i < nruns; i += 2) {
            size_t lo = run[i], mid = run[i + 1];
            if (i + 1 == nruns)
                memcpy(b + lo, a + lo, (mid - lo) * sizeof *b);
            else
                merge_two(a + lo, mid - lo, a + mid, run[i + 2] - mid, b + lo);
            run[out++] = lo; /* out <= i: the bounds still to be read lie beyond */
        }
        run[out] = end;
        nruns = out;
        hp_gevent *t = a;
        a = b;
        b = t;
    }
    return a;
}

/* Appends component k's vertex events to a as global events, one run if the component has its
 * sorted list, otherwise one run per curve (each curve's vertices are in order). */
static void add_runs(hp_renderer_int *r, const hp_component *k, const uint32_t *gcurve,
                     hp_gevent *a, size_t *at, size_t *nruns) {
    if (k->events) {
        r->runs[(*nruns)++] = *at;
        for (uint32_t j = 0; j < k->nevents; j++) {
            const hp_vertex *v = &k->verts[k->events[j].at];
            a[(*at)++] = (hp_gevent){hp_vkey(v->x, v->y), gcurve[k->events[j].curve], 0};
        }
        return;
    }
    for (uint32_t i = 0; i < k->ncurves; i++) {
        const hp_curve *c = &k->curves[i];
        r->runs[(*nruns)++] = *at;
        for (uint32_t j = 1; j < c->count; j++) {
            const hp_vertex *v = &k->verts[c->first + j];
            a[(*at)++] = (hp_gevent){hp_vkey(v->x, v->y), gcurve[i], 0};
        }
    }
}

/* r->events: every vertex event of the scene in key order, then a sentinel. */
static int merge_events(hp_renderer_int *r, uint32_t n) {
    size_t total = 0, maxruns = 1;
    for (uint32_t i = 0; i < n; i++) {
        const hp_component *k = r->comps[i];
        total += k->events ? k->nevents : hp_component_nevents(k);
        maxruns += k->events ? 1 : k->ncurves;
    }
    if (total >= UINT32_MAX)
        return hp_fail(r, HP_EINVAL, "the scene has %zu curve vertices, more than 2^32 - 2", total);
    if (hp_grow(&r->events, &r->events_cap, total + 1, sizeof *r->events) ||
        hp_grow(&r->events_tmp, &r->events_tmp_cap, total + 1, sizeof *r->events_tmp) ||
        hp_grow(&r->runs, &r->runs_cap, maxruns, sizeof *r->runs))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    size_t at = 0, base = 0, nruns = 0;
    for (uint32_t i = 0; i < n; i++) {
        add_runs(r, r->comps[i], r->gcurve_of + base, r->events, &at, &nruns);
        base += r->comps[i]->ncurves;
    }
    r->runs[nruns] = at;
    hp_gevent *done = hp_merge_runs(r->events, r->events_tmp, r->runs, nruns);
    if (done != r->events) { /* the result is in the scratch array: trade the two */
        size_t cap = r->events_cap;
        r->events_tmp = r->events;
        r->events_cap = r->events_tmp_cap;
        r->events_tmp_cap = cap;
        r->events = done;
    }
    r->events[total] = (hp_gevent){INT64_MAX, UINT32_MAX, 0};
    r->nevents = (uint32_t)total;
    return 0;
}

int hp_merge(hp_renderer_int *r, const hp_scene *scene) {
    uint32_t n = scene->ncomponents;
    uint64_t total = 0; /* components may share curve arrays: the sum can pass 2^32 */
    r->scene = scene;
    size_t m = n ? n : 1;
    if (hp_grow(&r->comps, &r->comps_cap, m, sizeof *r->comps) ||
        hp_grow(&r->comp_cluster, &r->comp_cluster_cap, m, sizeof *r->comp_cluster) ||
        hp_grow(&r->cluster_seen, &r->cluster_seen_cap, m, 1) ||
        hp_grow(&r->comp_flat, &r->comp_flat_cap, m, 1))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    memset(r->cluster_seen, 0, n ? n : 1);
    for (uint32_t i = 0; i < n; i++) {
        const hp_component *k = r->comps[i] = scene->components[i];
        total += k->ncurves;
        /* asked even of a trusted scene: the sweep's sentinel lines lie just outside the grid */
        if (k->ncurves && (k->bbox[0] < -HP_GRID_MAX || k->bbox[1] < -HP_GRID_MAX ||
                           k->bbox[2] > HP_GRID_MAX || k->bbox[3] > HP_GRID_MAX))
            return hp_fail(r, HP_EINVAL, "component '%s' reaches beyond the grid (|x|, |y| <= %d)",
                           k->name ? k->name : "", HP_GRID_MAX);
    }
    if (total > UINT32_MAX - 2) /* the sweep's two sentinel lines take the next two ids */
        return hp_fail(r, HP_EINVAL, "the scene has %llu curves, more than 2^32 - 3",
                       (unsigned long long)total);
    prefetch_components(r->comps, n);
    if (n > 16) {
        qsort(r->comps, n, sizeof *r->comps, comp_name_cmp);
    } else {
        for (uint32_t i = 1; i < n; i++) {
            const hp_component *x = r->comps[i];
            uint32_t j = i;
            for (; j > 0 && strcmp(r->comps[j - 1]->name, x->name) > 0; j--)
                r->comps[j] = r->comps[j - 1];
            r->comps[j] = x;
        }
    }
    for (uint32_t i = 0; i < n; i++) r->comp_flat[i] = is_flat(r->comps[i]);
    int rc = mark_clusters(r, n);
    if (rc) return rc;
    if (hp_grow(&r->curves, &r->curves_cap, total ? total : 1, sizeof *r->curves) ||
        hp_grow(&r->gcurve_of, &r->gcurve_of_cap, total ? total : 1, sizeof *r->gcurve_of))
        return hp_fail(r, HP_ENOMEM, "out of memory");

    if (hp_grow(&r->merge_tmp, &r->merge_tmp_cap, (n ? n : 1) * sizeof(cursor), 1))
        return hp_fail(r, HP_ENOMEM, "out of memory");
    cursor *heap = r->merge_tmp;
    uint32_t hn = 0, base = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (r->comps[i]->ncurves) heap[hn++] = (cursor){i, 0, base};
        base += r->comps[i]->ncurves;
    }
    for (uint32_t i = hn / 2; i-- > 0;) sift_down(r, heap, hn, i);

    uint32_t out = 0;
    while (hn) {
        cursor *top = &heap[0];
        const hp_component *k = r->comps[top->comp];
        const hp_curve *c = &k->curves[top->next];
        hp_gcurve *g = &r->curves[out++];
        g->v = &k->verts[c->first];
        g->c = c;
        g->folds = c->fold_count ? &k->folds[c->fold_first] : NULL;
        g->comp = top->comp;
        g->local = top->next;
        g->above = c->above;
        g->below = c->below;
        g->aux = (c->flags & HP_CURVE_AUX) != 0;
        r->gcurve_of[top->base + top->next] = out - 1;
        if (++top->next == k->ncurves) heap[0] = heap[--hn];
        sift_down(r, heap, hn, 0);
    }
    r->ncurves = out;
    return merge_events(r, n);
}
