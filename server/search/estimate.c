/* estimate.c - the estimator: open, search with a strategy, re-rank finely (hp_estimate.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_estimate.h"
#include "hp_polyfill.h"
#include "hp_preprocess.h"

struct hp_estimator {
    hp_poseset ps;
    hp_complib *lib;
    hp_vptree *tree;
    double *dirs; /* 3 per view */
    double *ups;  /* 3 per view */
    int *near;    /* HP_ESTIMATE_NEAR_VIEWS per view: the nearest other views, nearest first */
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
    o->pool = HP_ESTIMATE_RERANK;
    o->refine = HP_ESTIMATE_DEFAULT_REFINE;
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

/* For each view its HP_ESTIMATE_NEAR_VIEWS nearest other directions (ties: lower index). */
static int near_views(hp_estimator *e) {
    int n = e->nviews, k = n - 1 < HP_ESTIMATE_NEAR_VIEWS ? n - 1 : HP_ESTIMATE_NEAR_VIEWS;
    e->near = malloc((size_t)(n > 0 ? n : 1) * HP_ESTIMATE_NEAR_VIEWS * sizeof *e->near);
    if (!e->near) return -1;
    for (int v = 0; v < n; v++) {
        int *row = e->near + (size_t)v * HP_ESTIMATE_NEAR_VIEWS, m = 0;
        double dot[HP_ESTIMATE_NEAR_VIEWS];
        for (int w = 0; w < n; w++) {
            if (w == v) continue;
            const double *a = e->dirs + 3 * v, *b = e->dirs + 3 * w;
            double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            if (m == k && (k == 0 || d <= dot[k - 1])) continue; /* no nearer than the last */
            int i = m < k ? m++ : k - 1;                         /* append, or drop the last */
            for (; i > 0 && dot[i - 1] < d; i--) dot[i] = dot[i - 1], row[i] = row[i - 1];
            dot[i] = d, row[i] = w;
        }
        for (int i = m; i < HP_ESTIMATE_NEAR_VIEWS; i++) row[i] = -1;
    }
    return 0;
}

int hp_estimator_open(store *st, size_t cache_entries, hp_estimator **out, char *err,
                      size_t errlen) {
    *out = NULL;
    hp_estimator *e = calloc(1, sizeof *e);
    if (!e) return fail(err, errlen, STORE_ENOMEM, "estimator: out of memory");
    int rc = 0;
    e->nviews = store_nviews(st);
    e->dirs = malloc(3 * (size_t)(e->nviews > 0 ? e->nviews : 1) * sizeof *e->dirs);
    e->ups = malloc(3 * (size_t)(e->nviews > 0 ? e->nviews : 1) * sizeof *e->ups);
    if (!e->dirs || !e->ups) {
        rc = fail(err, errlen, STORE_ENOMEM, "estimator: out of memory");
        goto done;
    }
    for (int v = 0; v < e->nviews && !rc; v++)
        rc = store_view(st, v, e->dirs + 3 * v, e->ups + 3 * v, err, errlen);
    if (!rc && near_views(e)) rc = fail(err, errlen, STORE_ENOMEM, "estimator: out of memory");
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
    free(e->ups);
    free(e->near);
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

const double *hp_estimator_up(const hp_estimator *e, int view) {
    return e && view >= 0 && view < e->nviews ? e->ups + 3 * view : NULL;
}

static int cand_cmp(const void *pa, const void *pb) {
    const hp_candidate *a = pa, *b = pb;
    if (a->fine != b->fine) return a->fine < b->fine ? -1 : 1;
    if (a->coarse != b->coarse) return a->coarse < b->coarse ? -1 : 1;
    return (a->id > b->id) - (a->id < b->id);
}

/* A query as the scoring sees it: its coarse feature and frame, its labels, and the window
 * (its hand's bounding box with a margin) in which candidates are painted and compared. */
typedef struct query {
    const hp_feature *f;
    hp_feature_frame frame;
    const uint8_t *labels;
    int width, height;
    int x0, r0, ww, wh; /* window: columns x0 .. x0 + ww - 1, rows r0 .. r0 + wh - 1 */
    uint8_t *paint;     /* ww * wh */
} query;

static int query_window(query *qy) {
    int x1 = -1, r1 = -1, x0 = qy->width, r0 = qy->height;
    for (int r = 0; r < qy->height; r++)
        for (int x = 0; x < qy->width; x++)
            if (qy->labels[(size_t)r * qy->width + x]) {
                x0 = x < x0 ? x : x0, x1 = x > x1 ? x : x1;
                r0 = r < r0 ? r : r0, r1 = r;
            }
    if (x1 < 0) return -1;
    /* a candidate placed by its frame overlaps the query's box; the margin catches what sticks
     * out of it, the rest of the image is background on both sides when the frames agree */
    int m = 2 + (x1 - x0 > r1 - r0 ? x1 - x0 : r1 - r0) / 8;
    qy->x0 = x0 - m < 0 ? 0 : x0 - m;
    qy->r0 = r0 - m < 0 ? 0 : r0 - m;
    qy->ww = (x1 + m >= qy->width ? qy->width - 1 : x1 + m) - qy->x0 + 1;
    qy->wh = (r1 + m >= qy->height ? qy->height - 1 : r1 + m) - qy->r0 + 1;
    qy->paint = malloc((size_t)qy->ww * (size_t)qy->wh);
    return qy->paint ? 0 : -2;
}

/* Paints a candidate rendered at roll 0 (frame b) into the query's window, turned by roll_deg
 * and scaled so that its frame lands on the query's: the pixels a camera at the query's
 * resolution would see, sampled at the same pixel centres as the query. */
static int paint_candidate(const query *qy, const hp_result *res, const hp_feature_frame *b,
                           double roll_deg) {
    double wx = qy->x0 + qy->ww / 2.0, wy = qy->height - qy->r0 - qy->wh / 2.0;
    hp_polyfill_map m = hp_polyfill_place(&qy->frame, b, roll_deg, wx, wy);
    memset(qy->paint, 0, (size_t)qy->ww * (size_t)qy->wh);
    return hp_polyfill_result(res, 1 / HP_MODEL_SCALE, &m, qy->paint, qy->ww, qy->wh);
}

/* Pixels of the window whose labels differ, and those labelled on either side. */
static void compare_window(const query *qy, uint32_t *differ, uint32_t *either) {
    uint32_t d = 0, u = 0;
    for (int r = 0; r < qy->wh; r++) {
        const uint8_t *a = qy->paint + (size_t)r * qy->ww;
        const uint8_t *b = qy->labels + (size_t)(qy->r0 + r) * qy->width + qy->x0;
        for (int x = 0; x < qy->ww; x++) d += a[x] != b[x], u += (a[x] | b[x]) != 0;
    }
    *differ = d, *either = u;
}

/* Pixels differing with the candidate painted at roll_deg; UINT32_MAX when painting fails. */
static uint32_t differ_at(const query *qy, const hp_result *res, const hp_feature_frame *b,
                          double roll_deg, uint32_t *either) {
    uint32_t d;
    if (paint_candidate(qy, res, b, roll_deg)) return UINT32_MAX;
    compare_window(qy, &d, either);
    return d;
}

/*
 * The roll from the frames is off by a fraction of a degree (pixel moments against exact
 * ones), which moves fingertips by a pixel and can rank a near twin above the pose itself:
 * hill-climb the roll in halving steps to the placement that fits the query best.
 */
static uint32_t polish_roll(const query *qy, const hp_result *res, const hp_feature_frame *b,
                            double *roll_deg, uint32_t *either) {
    uint32_t best = differ_at(qy, res, b, *roll_deg, either), u;
    for (double step = 0.4; step > 0.04 && best != UINT32_MAX; step /= 2)
        for (int dir = -1; dir <= 1; dir += 2) {
            uint32_t d = differ_at(qy, res, b, *roll_deg + dir * step, &u);
            if (d < best) {
                best = d, *either = u, *roll_deg += dir * step;
                break;
            }
        }
    return best;
}

/* Renders pose id and measures it against the query: coarse cells, then pixels. */
static int score_pose(const hp_estimator *e, hp_renderer *r, uint32_t id, const query *qy,
                      hp_candidate *c, char *err, size_t errlen) {
    hp_result res;
    hp_feature f;
    hp_pose_of_id(id, &c->pose);
    int rc = hp_complib_render(e->lib, r, &c->pose, (1u << HP_NPARTS) - 1, &res, err, errlen);
    if (rc) return rc;
    if (hp_feature_from_result(&res, 1 / HP_MODEL_SCALE, &f, &c->frame))
        return fail(err, errlen, STORE_ECORRUPT, "estimate: a candidate renders empty");
    double roll = hp_feature_roll_deg(&qy->frame, &c->frame);
    uint32_t either = 0;
    c->id = id;
    c->coarse = hp_feature_distance(qy->f, &f);
    c->fine = polish_roll(qy, &res, &c->frame, &roll, &either);
    if (c->fine == UINT32_MAX) return fail(err, errlen, STORE_ENOMEM, "estimate: out of memory");
    roll = fmod(roll, 360);
    if (roll < 0) roll += 360;
    c->pose.roll_deg = roll < 360 ? roll : 0; /* -1e-14 + 360 rounds to 360 */
    c->distance = either ? (double)c->fine / either : 0;
    return 0;
}

static int has_id(const hp_candidate *c, int n, uint32_t id) {
    for (int i = 0; i < n; i++)
        if (c[i].id == id) return 1;
    return 0;
}

/* Keeps c among the HP_ESTIMATE_RERANK best of out (sorted), dropping the worst when full. */
static void keep_candidate(hp_estimate *out, int *n, const hp_candidate *c) {
    if (*n == HP_ESTIMATE_RERANK) {
        if (cand_cmp(c, &out->cand[*n - 1]) >= 0) return;
        --*n;
    }
    out->cand[(*n)++] = *c;
    qsort(out->cand, (size_t)*n, sizeof *out->cand, cand_cmp);
}

/* Scores pose id unless it is among the candidates already, keeping it if it ranks; *better
 * is set when it beats the best. 1 when the budget is spent, else 0 or a negative code. */
static int try_pose(const hp_estimator *e, hp_renderer *r, const query *qy, uint32_t id,
                    uint32_t budget, hp_estimate *out, int *n, uint32_t *renders, int *better,
                    char *err, size_t errlen) {
    if (has_id(out->cand, *n, id)) return 0;
    if (*renders == budget) return 1;
    ++*renders;
    hp_candidate c;
    int rc = score_pose(e, r, id, qy, &c, err, errlen);
    if (rc == STORE_ECORRUPT) return 0;
    if (rc) return rc;
    *better |= cand_cmp(&c, &out->cand[0]) < 0;
    keep_candidate(out, n, &c);
    return 0;
}

/*
 * Coordinate descent in the query's pixels from the best candidate: the same fingers seen from
 * the nearest views, then every other valid setting of one finger at a time in the same view;
 * the round repeats from the new best until none improves or `budget` renders are spent. The
 * coarse grid ties neighbouring settings of a finger that the pixels still separate, and the
 * budgeted search may stop one view short.
 */
static int refine(const hp_estimator *e, hp_renderer *r, const query *qy, uint32_t budget,
                  hp_estimate *out, int *n, uint32_t *renders, char *err, size_t errlen) {
    int rc = 0;
    *renders = 0;
    for (int better = 1; better && *n > 0 && !rc;) {
        better = 0;
        int view = out->cand[0].pose.view, set[HP_NPARTS];
        uint32_t code = out->cand[0].id % HP_POSE_NCODES;
        hp_pose_of_code(code, set);
        const int *near = e->near + (size_t)view * HP_ESTIMATE_NEAR_VIEWS;
        for (int i = 0; i < HP_ESTIMATE_NEAR_VIEWS && near[i] >= 0 && !rc; i++)
            rc = try_pose(e, r, qy, hp_pose_id(near[i], code), budget, out, n, renders, &better,
                          err, errlen);
        for (int f = 1; f < HP_NPARTS && !rc; f++) {
            int was = set[f];
            for (int s = 0; s < hp_hand_nsettings(f) && !rc; s++) {
                set[f] = s;
                uint32_t c = hp_pose_code(set);
                if (s != was && e->ps.valid[c])
                    rc = try_pose(e, r, qy, hp_pose_id(view, c), budget, out, n, renders, &better,
                                  err, errlen);
            }
            set[f] = was;
        }
    }
    return rc < 0 ? rc : 0;
}

static int search(const hp_estimator *e, hp_renderer *r, const query *qy, const hp_estimate_opts *o,
                  int pool, hp_estimate *out, int *kept, char *err, size_t errlen) {
    hp_match m[HP_ESTIMATE_RERANK];
    int n = 0, rc;
    if (o->strategy == HP_STRATEGY_VPTREE) {
        if (!e->tree)
            return fail(err, errlen, STORE_ENOTFOUND,
                        "the database has no vantage-point tree; use strategy=greedy or rebuild "
                        "it with `handpose build`");
        rc = hp_vptree_search(e->tree, r, qy->f, pool, o->budget, m, &n, &out->search, err, errlen);
    } else if (o->strategy == HP_STRATEGY_GREEDY)
        rc = hp_greedy_search(e->lib, &e->ps, r, qy->f, pool, o->budget, m, &n, &out->search, err,
                              errlen);
    else
        return fail(err, errlen, STORE_EINVAL, "estimate: unknown strategy");
    if (rc) return rc;
    *kept = 0;
    for (int i = 0; i < n; i++) {
        rc = score_pose(e, r, m[i].id, qy, &out->cand[*kept], err, errlen);
        if (rc && rc != STORE_ECORRUPT) return rc;
        *kept += !rc;
    }
    if (!*kept && n) return rc; /* every candidate damaged */
    out->renders = out->search.renders + (uint32_t)n;
    qsort(out->cand, (size_t)*kept, sizeof *out->cand, cand_cmp);
    return 0;
}

int hp_estimate_labels(const hp_estimator *e, hp_renderer *r, const uint8_t *labels, int width,
                       int height, const hp_estimate_opts *o, hp_estimate *out, char *err,
                       size_t errlen) {
    hp_estimate_opts def;
    if (!o) hp_estimate_opts_default(&def), o = &def;
    int pool = o->pool ? o->pool : HP_ESTIMATE_RERANK, kept = 0, rc;
    uint32_t refine_budget = o->refine < 0   ? 0
                             : o->refine > 0 ? (uint32_t)o->refine
                                             : HP_ESTIMATE_DEFAULT_REFINE;
    if (!e || !r || !labels || width < 1 || height < 1 || !out || o->k < 1 ||
        o->k > HP_ESTIMATE_RERANK || pool < o->k || pool > HP_ESTIMATE_RERANK)
        return fail(err, errlen, STORE_EINVAL, "estimate: bad arguments");
    memset(out, 0, sizeof *out);
    hp_feature qf;
    query qy = {.f = &qf, .labels = labels, .width = width, .height = height};
    if (hp_feature_from_labels(labels, width, height, HP_NPARTS, &qf, &qy.frame))
        return fail(err, errlen, STORE_EINVAL, "no hand: no glove pixel in the image");
    out->query = qy.frame;
    if (query_window(&qy)) return fail(err, errlen, STORE_ENOMEM, "estimate: out of memory");
    uint32_t extra = 0;
    if (!(rc = search(e, r, &qy, o, pool, out, &kept, err, errlen)) &&
        !(rc = refine(e, r, &qy, refine_budget, out, &kept, &extra, err, errlen))) {
        out->refine_renders = extra;
        out->renders += extra;
        out->ncand = kept < o->k ? kept : o->k;
    }
    free(qy.paint);
    return rc;
}
