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

static const int refs[][HP_NPARTS] = {
    {0, 0, 0, 0, 0, 0}, /* open */
    {0, 2, 4, 4, 4, 4}, /* half closed */
    {0, 5, 7, 7, 7, 7}, /* fist */
};
#define NREFS (int)(sizeof refs / sizeof refs[0])

typedef struct view_score {
    uint32_t d, code;
    int view;
} view_score;

static int score_cmp(const void *a, const void *b) {
    const view_score *x = a, *y = b;
    if (x->d != y->d) return x->d < y->d ? -1 : 1;
    return x->view - y->view;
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
    /* stage 1: every (view, reference hand); stage 2 descends from them, nearest first, until
     * the budget is spent */
    size_t nstart = 0;
    for (int v = 0; v < nv && !rc; v++)
        for (int i = 0; i < NREFS && !rc; i++) {
            uint32_t c = hp_pose_code(refs[i]), d;
            if (!ps->valid[c]) continue;
            rc = measure(&g, v, c, &d);
            if (!rc && d != UINT32_MAX) vs[nstart++] = (view_score){d, c, v};
        }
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
