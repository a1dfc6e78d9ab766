/* greedy.c - views first, then each finger in turn (hp_greedy.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_greedy.h"

typedef struct greedy {
    const hp_complib *lib;
    const hp_poseset *ps;
    hp_renderer *r;
    const hp_feature *q;
    uint32_t budget;
    hp_search_stats st;
    hp_topk best;
    uint8_t *seen; /* HP_POSE_NCODES flags for the view being descended */
    char *err;
    size_t errlen;
} greedy;

static int gcd(int a, int b) {
    while (b) {
        int t = a % b;
        a = b, b = t;
    }
    return a;
}

/* Distance of pose (view, code): 1 when the budget is spent, <0 on error. */
static int measure(greedy *g, int view, uint32_t code, uint32_t *d) {
    if (g->budget && g->st.renders >= g->budget) return 1;
    hp_match m = {.id = hp_pose_id(view, code)};
    hp_feature f;
    int rc = hp_complib_feature(g->lib, g->r, m.id, &f, &m.frame, g->err, g->errlen);
    g->st.renders++;
    if (rc == STORE_ECORRUPT) { /* a damaged pose is no candidate */
        g->st.skipped++;
        *d = UINT32_MAX;
        return 0;
    }
    if (rc) return rc;
    m.distance = *d = hp_feature_distance(g->q, &f);
    hp_topk_offer(&g->best, &m);
    return 0;
}

/* Valid in the hand model; a library without one of them starts from its nearest valid code. */
static const int refs[][HP_NPARTS] = {
    {0, 0, 0, 0, 0, 0}, /* open */
    {0, 2, 4, 4, 4, 4}, /* half closed */
    {0, 4, 7, 7, 7, 7}, /* fist (thumb 5 would touch the bent index and middle) */
};
#define NREFS (int)(sizeof refs / sizeof refs[0])

/* The valid code nearest to ref in summed setting steps (the lowest code of equals); UINT32_MAX
 * when none is valid. */
static uint32_t nearest_valid(const hp_poseset *ps, const int *ref) {
    uint32_t c = hp_pose_code(ref), best = UINT32_MAX;
    if (ps->valid[c]) return c;
    int best_d = INT32_MAX;
    for (uint32_t k = 0; k < HP_POSE_NCODES; k++) {
        if (!ps->valid[k]) continue;
        int s[HP_NPARTS], d = 0;
        hp_pose_of_code(k, s);
        for (int p = 1; p < HP_NPARTS; p++) d += abs(s[p] - ref[p]);
        if (d < best_d) best_d = d, best = k;
    }
    return best;
}

/* The i-th view of stage 1: a golden-ratio stride through the indices, so that a stage cut short
 * by the budget has looked all around the library rather than at its first views only. */
static int spread_view(int i, int nv) {
    int stride = (int)(nv * 0.6180339887498949) | 1;
    while (stride > 1 && gcd(stride, nv) != 1) stride -= 2;
    return (int)(((long long)i * stride) % nv);
}

typedef struct view_score {
    uint32_t d, code;
    int view;
} view_score;

static int score_cmp(const void *a, const void *b) {
    const view_score *x = a, *y = b;
    if (x->d != y->d) return x->d < y->d ? -1 : 1;
    if (x->view != y->view) return x->view - y->view;
    return (x->code > y->code) - (x->code < y->code); /* a total order: qsort is not stable */
}

/* One finger: every valid setting with the others fixed; 1 = budget spent. */
static int try_finger(greedy *g, int view, int part, uint32_t *code, uint32_t *d) {
    int s[HP_NPARTS];
    hp_pose_of_code(*code, s);
    for (int v = 0; v < hp_hand_nsettings(part); v++) {
        s[part] = v;
        uint32_t c = hp_pose_code(s), dc;
        if (!g->ps->valid[c] || g->seen[c]) continue;
        g->seen[c] = 1;
        int rc = measure(g, view, c, &dc);
        if (rc) return rc;
        if (dc < *d) *d = dc, *code = c;
    }
    return 0;
}

static int descend(greedy *g, const view_score *vs) {
    static const int order[] = {HP_PART_INDEX, HP_PART_MIDDLE, HP_PART_RING, HP_PART_PINKY,
                                HP_PART_THUMB};
    uint32_t code = vs->code, d = vs->d;
    memset(g->seen, 0, HP_POSE_NCODES);
    g->seen[code] = 1;
    for (int round = 0; round < 8; round++) {
        uint32_t before = d;
        for (int i = 0; i < 5; i++) {
            int rc = try_finger(g, vs->view, order[i], &code, &d);
            if (rc) return rc;
        }
        if (d >= before) break;
    }
    return 0;
}

int hp_greedy_search(const hp_complib *lib, const hp_poseset *ps, hp_renderer *r,
                     const hp_feature *q, int k, uint32_t budget, hp_match *out, int *nout,
                     hp_search_stats *stats, char *err, size_t errlen) {
    int nv = hp_complib_nviews(lib), rc = 0;
    if (!lib || !ps || !r || !q || !out || !nout || k < 1 || k > HP_TOPK_MAX || nv < 1) {
        if (err) snprintf(err, errlen, "search: bad arguments");
        return STORE_EINVAL;
    }
    greedy g = {
        .lib = lib, .ps = ps, .r = r, .q = q, .budget = budget, .err = err, .errlen = errlen};
    hp_topk_init(&g.best, k);
    view_score *vs = malloc((size_t)nv * NREFS * sizeof *vs);
    g.seen = malloc(HP_POSE_NCODES);
    if (!vs || !g.seen) {
        rc = STORE_ENOMEM;
        if (err) snprintf(err, errlen, "search: out of memory");
        goto done;
    }
    /* stage 1: every (view, reference hand), or as many as half the budget allows when it is
     * short; stage 2 descends from them, nearest first, until the budget is spent */
    uint32_t codes[NREFS];
    int nref = 0;
    for (int i = 0; i < NREFS; i++) {
        uint32_t c = nearest_valid(ps, refs[i]);
        int dup = c == UINT32_MAX;
        for (int j = 0; j < nref && !dup; j++) dup = codes[j] == c;
        if (!dup) codes[nref++] = c;
    }
    uint64_t stage1 = (uint64_t)nv * (uint64_t)nref;
    g.budget = budget && budget < 2 * stage1 ? (budget + 1) / 2 : budget;
    size_t nstart = 0;
    for (int j = 0; j < nref && !rc; j++) /* one hand at every view before the next hand */
        for (int i = 0; i < nv && !rc; i++) {
            int v = spread_view(i, nv);
            uint32_t d;
            rc = measure(&g, v, codes[j], &d);
            if (!rc && d != UINT32_MAX) vs[nstart++] = (view_score){d, codes[j], v};
        }
    g.budget = budget;
    if (rc == 1) rc = 0; /* stage 1 cut short: descend from what it measured */
    if (!rc) {
        qsort(vs, nstart, sizeof *vs, score_cmp);
        for (size_t i = 0; i < nstart && !rc; i++) rc = descend(&g, &vs[i]);
    }
    g.st.exact = 0;
    if (rc == 1) rc = 0;
    if (!rc) {
        *nout = hp_topk_sorted(&g.best, out);
        if (stats) *stats = g.st;
    }
done:
    free(vs);
    free(g.seen);
    return rc;
}
