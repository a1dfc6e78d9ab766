/*
 * bench_space.c - the report's space and scaling sections: a stored-feature baseline (every
 * pose's feature kept in memory, searched by brute force and by the vantage-point tree with
 * those features) beside this system's structure-only tree, tree build and query time against
 * the number of poses, and the renderer's time over the render benchmark's scene family.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_bench.h"
#include "hp_ongrid.h"
#include "hp_preprocess.h"
#include "hp_views.h"
#include "scenegen.h"

static int fail(char *err, size_t errlen, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "%s", msg);
    return -1;
}

static uint32_t get32(const uint8_t *p) {
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The tree blob's structure (hp_vptree.h's layout), read for the stored-feature search. */
typedef struct stree {
    uint32_t n, ninternal;
    const uint8_t *ids, *bounds;
    uint32_t msize[128], mcount[128];
    int nm;
} stree;

static uint32_t internal_count(stree *t, uint32_t n) {
    if (n <= HP_VPTREE_LEAF) return 0;
    for (int i = 0; i < t->nm; i++)
        if (t->msize[i] == n) return t->mcount[i];
    uint32_t in = (n - 1) / 2, c = 1 + internal_count(t, in) + internal_count(t, n - 1 - in);
    if (t->nm < 128) t->msize[t->nm] = n, t->mcount[t->nm++] = c;
    return c;
}

static int stree_parse(const uint8_t *b, size_t len, stree *t) {
    memset(t, 0, sizeof *t);
    if (len < 36 || get32(b) != 0x54565048u) return -1;
    t->n = get32(b + 8), t->ninternal = get32(b + 16);
    if (get32(b + 12) != HP_VPTREE_LEAF || len < 32 + 4ull * t->n + 8ull * t->ninternal + 4)
        return -1;
    t->ids = b + 32, t->bounds = b + 32 + 4ull * t->n;
    return internal_count(t, t->n) == t->ninternal ? 0 : -1;
}

static uint32_t bound_of(const stree *t, uint32_t idx, int k) {
    const uint8_t *p = t->bounds + 8ull * idx + 2 * k;
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

typedef struct snode {
    uint32_t bound, lo, n, idx;
} snode;

/* Exact nearest neighbour by the tree with features stored in tree order (feats[pos]). */
static uint32_t stree_search(stree *t, const hp_feature *feats, const hp_feature *q,
                             uint32_t *best_pos, snode *heap, size_t cap) {
    size_t nh = 0;
    uint32_t best = UINT32_MAX, nodes = 0;
    heap[nh++] = (snode){0, 0, t->n, 0};
    while (nh) {
        snode top = heap[0];
        heap[0] = heap[--nh];
        for (size_t i = 0;;) { /* sift down */
            size_t l = 2 * i + 1, r = l + 1, w = i;
            if (l < nh && heap[l].bound < heap[w].bound) w = l;
            if (r < nh && heap[r].bound < heap[w].bound) w = r;
            if (w == i) break;
            snode x = heap[i];
            heap[i] = heap[w], heap[w] = x, i = w;
        }
        if (top.bound >= best) break;
        nodes++;
        uint32_t cnt = top.n <= HP_VPTREE_LEAF ? top.n : 1;
        for (uint32_t i = 0; i < cnt; i++) {
            uint32_t d = hp_feature_distance(q, &feats[top.lo + i]);
            if (d < best || (d == best && get32(t->ids + 4ull * (top.lo + i)) <
                                              get32(t->ids + 4ull * *best_pos)))
                best = d, *best_pos = top.lo + i;
        }
        if (top.n <= HP_VPTREE_LEAF) continue;
        uint32_t d = hp_feature_distance(q, &feats[top.lo]), in = (top.n - 1) / 2;
        int64_t b0 = bound_of(t, top.idx, 0), b1 = bound_of(t, top.idx, 1);
        int64_t b2 = bound_of(t, top.idx, 2), b3 = bound_of(t, top.idx, 3);
        int64_t la = (int64_t)d - b1 > b0 - (int64_t)d ? (int64_t)d - b1 : b0 - (int64_t)d;
        int64_t lb = (int64_t)d - b3 > b2 - (int64_t)d ? (int64_t)d - b3 : b2 - (int64_t)d;
        snode kids[2] = {
            {(uint32_t)(la > (int64_t)top.bound ? la : top.bound), top.lo + 1, in, top.idx + 1},
            {(uint32_t)(lb > (int64_t)top.bound ? lb : top.bound), top.lo + 1 + in, top.n - 1 - in,
             top.idx + 1 + internal_count(t, in)}};
        for (int k = 0; k < 2; k++) {
            if (kids[k].bound >= best || nh == cap) continue;
            size_t i = nh++;
            heap[i] = kids[k];
            while (i > 0 && heap[(i - 1) / 2].bound > heap[i].bound) {
                snode x = heap[i];
                heap[i] = heap[(i - 1) / 2], heap[(i - 1) / 2] = x, i = (i - 1) / 2;
            }
        }
    }
    return nodes;
}

static double dir_err(const hp_view *views, uint32_t id, const hpb_query *q) {
    return hpb_angle_deg(views[id / HP_POSE_NCODES].dir, q->truth.dir);
}

int hpb_run_stored(const hp_complib *lib, const hp_poseset *ps, int views, uint64_t full_poses,
                   const hpb_queryset *qs, uint32_t budget, hpb_stored *out, char *err,
                   size_t errlen) {
    memset(out, 0, sizeof *out);
    out->views = views, out->full_poses = full_poses, out->budget = budget;
    uint8_t *blob = NULL;
    size_t len = 0;
    hp_vptree *tree = NULL;
    hp_feature *feats = NULL;
    hp_renderer *r = hp_renderer_new();
    int nview = hp_complib_nviews(lib), rc = -1, nq = qs->n > 0 ? qs->n : 1;
    hp_view *vw = malloc((size_t)nview * sizeof *vw);
    double *t[4], *v[4], *rn[2];
    for (int i = 0; i < 4; i++)
        t[i] = malloc((size_t)nq * sizeof(double)), v[i] = malloc((size_t)nq * sizeof(double));
    rn[0] = malloc((size_t)nq * sizeof(double)), rn[1] = malloc((size_t)nq * sizeof(double));
    size_t cap = 0;
    snode *heap = NULL;
    hpb_method *ms[4] = {&out->brute, &out->tree, &out->curves_exact, &out->curves_budget};
    if (!r || !vw || !t[3] || !v[3] || !rn[1] || hp_views_generate(nview, vw, NULL)) {
        fail(err, errlen, "stored baseline: out of memory");
        goto done;
    }
    hp_vptree_build_stats bs;
    hp_vptree_build_opts o = {.nviews = views, .stride = 1, .threads = 2, .seed = 1};
    if (hp_vptree_build(lib, ps, &o, &blob, &len, &bs, err, errlen)) goto done;
    out->tree_build_s = bs.render_seconds + bs.tree_seconds;
    out->tree_bytes = len;
    stree st;
    if (stree_parse(blob, len, &st)) {
        fail(err, errlen, "stored baseline: unreadable tree blob");
        goto done;
    }
    out->nposes = st.n;
    cap = 2 * (size_t)st.ninternal + 2; /* every node at most once: the search stays exact */
    if (!(heap = malloc(cap * sizeof *heap))) {
        fail(err, errlen, "stored baseline: out of memory");
        goto done;
    }
    long rss0 = hpb_rss_kb();
    double t0 = hpb_now();
    if (!(feats = malloc((size_t)st.n * sizeof *feats))) {
        fail(err, errlen, "stored baseline: the features do not fit in memory");
        goto done;
    }
    for (uint32_t i = 0; i < st.n; i++)
        if (hp_complib_feature(lib, r, get32(st.ids + 4ull * i), &feats[i], NULL, err, errlen))
            goto done;
    out->render_s = hpb_now() - t0;
    out->rss_kb = hpb_rss_kb() - rss0;
    out->feature_bytes = (uint64_t)st.n * sizeof *feats;
    out->full_bytes = full_poses * sizeof *feats;
    if (hp_vptree_load(blob, len, lib, ps, 0, &tree, err, errlen)) goto done;
    int m = 0;
    for (int i = 0; i < qs->n; i++) {
        const hpb_query *q = &qs->q[i];
        hp_feature qf;
        hp_feature_frame fr;
        if (!q->labels ||
            hp_feature_from_labels(q->labels, HPB_QUERY_SIDE, HPB_QUERY_SIDE, HP_NPARTS, &qf, &fr))
            continue;
        uint32_t bd = UINT32_MAX, bp = 0;
        double s0 = hpb_now();
        for (uint32_t k = 0; k < st.n; k++) {
            uint32_t d = hp_feature_distance(&qf, &feats[k]);
            if (d < bd || (d == bd && get32(st.ids + 4ull * k) < get32(st.ids + 4ull * bp)))
                bd = d, bp = k;
        }
        t[0][m] = (hpb_now() - s0) * 1e3;
        uint32_t brute_id = get32(st.ids + 4ull * bp);
        v[0][m] = dir_err(vw, brute_id, q);
        uint32_t tp = 0;
        s0 = hpb_now();
        stree_search(&st, feats, &qf, &tp, heap, cap);
        t[1][m] = (hpb_now() - s0) * 1e3;
        uint32_t tid = get32(st.ids + 4ull * tp);
        v[1][m] = dir_err(vw, tid, q);
        out->tree.agree += hp_feature_distance(&qf, &feats[tp]) == bd;
        out->brute.agree++;
        for (int k = 0; k < 2; k++) {
            hp_match mt;
            int nout = 0;
            hp_search_stats ss;
            s0 = hpb_now();
            if (hp_vptree_search(tree, r, &qf, 1, k ? budget : 0, &mt, &nout, &ss, err, errlen))
                goto done;
            t[2 + k][m] = (hpb_now() - s0) * 1e3;
            v[2 + k][m] = dir_err(vw, mt.id, q);
            rn[k][m] = ss.renders;
            ms[2 + k]->agree += mt.distance == bd;
        }
        m++;
    }
    out->nq = m;
    for (int k = 0; k < 4; k++) {
        ms[k]->ms_med = hpb_quantile(t[k], (size_t)m, 0.5);
        ms[k]->view_med = hpb_quantile(v[k], (size_t)m, 0.5);
    }
    out->curves_exact.renders_med = hpb_quantile(rn[0], (size_t)m, 0.5);
    out->curves_budget.renders_med = hpb_quantile(rn[1], (size_t)m, 0.5);
    rc = 0;
done:
    for (int i = 0; i < 4; i++) free(t[i]), free(v[i]);
    free(rn[0]), free(rn[1]), free(heap), free(vw), free(feats), free(blob);
    hp_vptree_free(tree);
    hp_renderer_free(r);
    return rc;
}

int hpb_time_tree(const hp_vptree *t, const hp_complib *lib, int nq, uint32_t budget,
                  hpb_scale *out, char *err, size_t errlen) {
    hp_renderer *r = hp_renderer_new();
    uint8_t *lab = malloc(HPB_QUERY_SIDE * HPB_QUERY_SIDE);
    double *te = malloc((size_t)(nq > 0 ? nq : 1) * sizeof(double) * 3);
    int rc = -1;
    if (!r || !lab || !te) {
        fail(err, errlen, "out of memory");
        goto done;
    }
    uint64_t s = 4242;
    for (int i = 0; i < nq; i++) {
        uint32_t id = hp_vptree_id(t, (uint32_t)(hpb_rand(&s) % hp_vptree_size(t)));
        hp_feature qf;
        hp_feature_frame fr;
        if (hp_ongrid_query(lib, r, id, (double)(hpb_rand(&s) % 360), HPB_QUERY_SIDE, lab) ||
            hp_feature_from_labels(lab, HPB_QUERY_SIDE, HPB_QUERY_SIDE, HP_NPARTS, &qf, &fr)) {
            fail(err, errlen, "on-grid query failed");
            goto done;
        }
        for (int k = 0; k < 2; k++) {
            hp_match m;
            int nout;
            hp_search_stats ss;
            double t0 = hpb_now();
            if (hp_vptree_search(t, r, &qf, 1, k ? budget : 0, &m, &nout, &ss, err, errlen))
                goto done;
            te[k * nq + i] = (hpb_now() - t0) * 1e3;
            if (!k) te[2 * nq + i] = ss.renders;
        }
    }
    out->exact_ms = hpb_quantile(te, (size_t)nq, 0.5);
    out->budget_ms = hpb_quantile(te + nq, (size_t)nq, 0.5);
    out->exact_renders = hpb_quantile(te + 2 * nq, (size_t)nq, 0.5);
    out->nposes = hp_vptree_size(t);
    rc = 0;
done:
    free(lab), free(te);
    hp_renderer_free(r);
    return rc;
}

int hpb_run_scale(const hp_complib *lib, const hp_poseset *ps, int views, uint32_t stride, int nq,
                  uint32_t budget, hpb_scale *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    out->views = views, out->stride = stride;
    uint8_t *blob = NULL;
    size_t len = 0;
    hp_vptree *t = NULL;
    hp_vptree_build_stats bs;
    hp_vptree_build_opts o = {.nviews = views, .stride = stride, .threads = 2, .seed = 1};
    int rc = hp_vptree_build(lib, ps, &o, &blob, &len, &bs, err, errlen);
    if (!rc) rc = hp_vptree_load(blob, len, lib, ps, 0, &t, err, errlen);
    if (!rc) rc = hpb_time_tree(t, lib, nq, budget, out, err, errlen);
    out->views = views, out->stride = stride;
    out->render_s = bs.render_seconds, out->tree_s = bs.tree_seconds, out->blob_bytes = len;
    hp_vptree_free(t);
    free(blob);
    return rc ? -1 : 0;
}

int hpb_run_family(int n, int quick, hpb_family *rows, char *err, size_t errlen) {
    static const uint32_t spec[10][4] = {
        {1, 1, 6, 100}, {1, 1, 2, 8},  {1, 1, 4, 16},   {1, 1, 6, 50},   {2, 2, 6, 60},
        {4, 4, 6, 60},  {8, 8, 6, 60}, {16, 16, 6, 60}, {24, 24, 6, 60}, {34, 34, 6, 60}};
    static const double wiggle[10] = {0.35, 0.2, 0.3, 0.35, 0.35, 0.35, 0.35, 0.35, 0.35, 0.35};
    hp_renderer *r = hp_renderer_new();
    if (!r || n > 10) return fail(err, errlen, "scene family: bad arguments");
    int rc = 0;
    for (int i = 0; i < n && !rc; i++) {
        hp_scenegen g = {spec[i][0], spec[i][1], spec[i][2],
                         spec[i][3], wiggle[i],  1 + (uint64_t)i};
        hp_genscene gs;
        hp_result res;
        if (hp_scenegen_make(&g, &gs)) {
            rc = fail(err, errlen, "scene generation failed");
            break;
        }
        if (hp_render(r, &gs.scene, 0, &res, err, errlen)) {
            rc = -1;
        } else {
            double one = res.stats.time_ns / 1e3;
            int runs = (int)fmin(quick ? 101 : 1001, fmax(11, (quick ? 3e4 : 2e5) / (one + 1)));
            double *t = malloc((size_t)runs * sizeof *t);
            rows[i].curves = res.stats.curves, rows[i].segments = res.stats.segments;
            rows[i].crossings = res.stats.crossings, rows[i].runs = runs;
            for (int k = 0; t && k < runs; k++) {
                double t0 = hpb_now();
                hp_render(r, &gs.scene, HP_RENDER_NO_VALIDATE, &res, err, errlen);
                t[k] = (hpb_now() - t0) * 1e6;
            }
            if (!t)
                rc = fail(err, errlen, "out of memory");
            else {
                rows[i].p99_us = hpb_quantile(t, (size_t)runs, 0.99);
                rows[i].med_us = hpb_quantile(t, (size_t)runs, 0.5);
            }
            free(t);
        }
        hp_scenegen_free(&gs);
    }
    hp_renderer_free(r);
    return rc;
}
