/* estimate.c - the estimator: open, search with a strategy, re-rank finely (hp_estimate.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_estimate.h"
#include "hp_preprocess.h"

struct hp_estimator {
    hp_poseset ps;
    hp_complib *lib;
    hp_vptree *tree;
    double *dirs; /* 3 per view */
    int nviews;
};

static int fail(char *err, size_t errlen, int code, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "%s", msg);
    return code;
}

int hp_strategy_parse(const char *name) {
    if (!name) return -1;
    if (!strcmp(name, "vptree")) return HP_STRATEGY_VPTREE;
    if (!strcmp(name, "greedy")) return HP_STRATEGY_GREEDY;
    return -1;
}

const char *hp_strategy_name(int s) {
    return s == HP_STRATEGY_VPTREE ? "vptree" : s == HP_STRATEGY_GREEDY ? "greedy" : "?";
}

void hp_estimate_opts_default(hp_estimate_opts *o) {
    o->strategy = HP_STRATEGY_VPTREE;
    o->k = 5;
    o->budget = HP_ESTIMATE_DEFAULT_BUDGET;
}

static int load_tree(hp_estimator *e, store *st, size_t cache, char *err, size_t errlen) {
    uint8_t *blob = NULL;
    size_t len = 0;
    int rc = store_index(st, HP_VPTREE_NAME, &blob, &len, err, errlen);
    if (rc == STORE_ENOTFOUND) return 0; /* greedy only */
    if (!rc) rc = hp_vptree_load(blob, len, e->lib, &e->ps, cache, &e->tree, err, errlen);
    free(blob);
    return rc;
}

int hp_estimator_open(store *st, size_t cache_entries, hp_estimator **out, char *err,
                      size_t errlen) {
    *out = NULL;
    hp_estimator *e = calloc(1, sizeof *e);
    if (!e) return fail(err, errlen, STORE_ENOMEM, "estimator: out of memory");
    int rc = 0;
    e->nviews = store_nviews(st);
    e->dirs = malloc(3 * (size_t)(e->nviews > 0 ? e->nviews : 1) * sizeof *e->dirs);
    if (!e->dirs) {
        rc = fail(err, errlen, STORE_ENOMEM, "estimator: out of memory");
        goto done;
    }
    for (int v = 0; v < e->nviews && !rc; v++) {
        double up[3];
        rc = store_view(st, v, e->dirs + 3 * v, up, err, errlen);
    }
    if (rc || (rc = hp_poseset_load(st, &e->ps, err, errlen)) ||
        (rc = hp_complib_load(st, e->nviews, &e->lib, err, errlen)))
        goto done;
    rc = load_tree(e, st, cache_entries, err, errlen);
done:
    if (rc)
        hp_estimator_free(e);
    else
        *out = e;
    return rc;
}

void hp_estimator_free(hp_estimator *e) {
    if (!e) return;
    hp_vptree_free(e->tree);
    hp_complib_free(e->lib);
    hp_poseset_free(&e->ps);
    free(e->dirs);
    free(e);
}

const hp_complib *hp_estimator_lib(const hp_estimator *e) {
    return e ? e->lib : NULL;
}
const hp_poseset *hp_estimator_poses(const hp_estimator *e) {
    return e ? &e->ps : NULL;
}
const hp_vptree *hp_estimator_tree(const hp_estimator *e) {
    return e ? e->tree : NULL;
}
const double *hp_estimator_direction(const hp_estimator *e, int view) {
    return e && view >= 0 && view < e->nviews ? e->dirs + 3 * view : NULL;
}

static int cand_cmp(const void *pa, const void *pb) {
    const hp_candidate *a = pa, *b = pb;
    if (a->fine != b->fine) return a->fine < b->fine ? -1 : 1;
    if (a->coarse != b->coarse) return a->coarse < b->coarse ? -1 : 1;
    return (a->id > b->id) - (a->id < b->id);
}

/* Renders a candidate again and measures it on the fine grid in its own frame. */
static int rerank_one(const hp_estimator *e, hp_renderer *r, const hp_match *m,
                      const hp_feature_frame *qf, const uint8_t *qfine, hp_candidate *c, char *err,
                      size_t errlen) {
    static const int cells = HP_FEATURE_FINE_SIDE * HP_FEATURE_FINE_SIDE;
    uint8_t grid[HP_FEATURE_FINE_SIDE * HP_FEATURE_FINE_SIDE];
    hp_result res;
    hp_pose_of_id(m->id, &c->pose);
    int rc = hp_complib_render(e->lib, r, &c->pose, (1u << HP_NPARTS) - 1, &res, err, errlen);
    if (rc) return rc;
    if (hp_feature_sample_result(&res, 1 / HP_MODEL_SCALE, &m->frame, HP_FEATURE_FINE_SIDE, grid))
        return fail(err, errlen, STORE_ENOMEM, "estimate: out of memory");
    c->id = m->id;
    c->coarse = m->distance;
    c->frame = m->frame;
    c->fine = hp_feature_grid_distance(grid, qfine, HP_FEATURE_FINE_SIDE);
    c->distance = (double)c->fine / cells;
    double roll = hp_feature_roll_deg(qf, &m->frame);
    c->pose.roll_deg = roll < 0 ? roll + 360 : roll;
    return 0;
}

int hp_estimate_feature(const hp_estimator *e, hp_renderer *r, const hp_feature *q,
                        const hp_feature_frame *qf, const uint8_t *qfine, const hp_estimate_opts *o,
                        hp_estimate *out, char *err, size_t errlen) {
    hp_estimate_opts def;
    if (!o) hp_estimate_opts_default(&def), o = &def;
    if (!e || !r || !q || !qf || !qfine || !out || o->k < 1 || o->k > HP_ESTIMATE_RERANK)
        return fail(err, errlen, STORE_EINVAL, "estimate: bad arguments");
    hp_match m[HP_ESTIMATE_RERANK];
    int n = 0, rc;
    memset(out, 0, sizeof *out);
    out->query = *qf;
    if (o->strategy == HP_STRATEGY_VPTREE) {
        if (!e->tree)
            return fail(err, errlen, STORE_ENOTFOUND,
                        "the database has no vantage-point tree; use strategy=greedy or rebuild "
                        "it with `handpose build`");
        rc = hp_vptree_search(e->tree, r, q, HP_ESTIMATE_RERANK, o->budget, m, &n, &out->search,
                              err, errlen);
    } else if (o->strategy == HP_STRATEGY_GREEDY)
        rc = hp_greedy_search(e->lib, &e->ps, r, q, HP_ESTIMATE_RERANK, o->budget, m, &n,
                              &out->search, err, errlen);
    else
        return fail(err, errlen, STORE_EINVAL, "estimate: unknown strategy");
    if (rc) return rc;
    int kept = 0;
    for (int i = 0; i < n; i++) {
        rc = rerank_one(e, r, &m[i], qf, qfine, &out->cand[kept], err, errlen);
        if (rc && rc != STORE_ECORRUPT) return rc;
        kept += !rc;
    }
    if (!kept && n) return rc; /* every candidate damaged */
    n = kept;
    qsort(out->cand, (size_t)n, sizeof *out->cand, cand_cmp);
    out->ncand = n < o->k ? n : o->k;
    out->renders = out->search.renders + (uint32_t)n;
    return 0;
}

int hp_estimate_labels(const hp_estimator *e, hp_renderer *r, const uint8_t *labels, int width,
                       int height, const hp_estimate_opts *o, hp_estimate *out, char *err,
                       size_t errlen) {
    hp_feature q;
    hp_feature_frame qf;
    uint8_t fine[HP_FEATURE_FINE_SIDE * HP_FEATURE_FINE_SIDE];
    if (hp_feature_from_labels(labels, width, height, HP_NPARTS, &q, &qf))
        return fail(err, errlen, STORE_EINVAL, "no hand: no glove pixel in the image");
    hp_feature_sample_labels(labels, width, height, &qf, HP_FEATURE_FINE_SIDE, fine);
    return hp_estimate_feature(e, r, &q, &qf, fine, o, out, err, errlen);
}
