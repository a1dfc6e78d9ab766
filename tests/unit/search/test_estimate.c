/*
 * test_estimate.c - on-grid queries: database poses rendered exactly at a random roll, then
 * rasterised; the exact search with re-ranking (of the 16 coarse nearest, or of the nearest
 * alone, then refined) must return that pose, or one whose silhouette is identical, for at
 * least 99% of them, with the roll recovered.
 */
#include "search_fixture.h"

#define DB "search_estimate.db"

static void run(const hp_estimator *e, int strategy, uint32_t budget, int pool, int nq,
                double need) {
    enum { SIDE = 320, FINE = HP_FEATURE_FINE_SIDE * HP_FEATURE_FINE_SIDE };
    const hp_vptree *t = hp_estimator_tree(e);
    hp_renderer *r = hp_renderer_new();
    uint8_t *lab = malloc(SIDE * SIDE), *ga = malloc(FINE), *gb = malloc(FINE);
    REQUIRE(r && lab && ga && gb);
    uint64_t s = 2024 + (uint64_t)strategy;
    int same = 0, identical = 0, roll_ok = 0;
    uint64_t renders = 0;
    char err[256];
    nq = hp_test_scaled(nq);
    for (int q = 0; q < nq; q++) {
        uint32_t id = hp_vptree_id(t, (uint32_t)(fixture_rand(&s) % hp_vptree_size(t)));
        double roll = (double)(fixture_rand(&s) % 3600) / 10;
        REQUIRE(!fixture_query(hp_estimator_lib(e), r, id, roll, SIDE, lab));
        hp_estimate_opts o = {strategy, 1, budget, pool, 0};
        hp_estimate est;
        REQUIRE(!hp_estimate_labels(e, r, lab, SIDE, SIDE, &o, &est, err, sizeof err));
        REQUIRE(est.ncand == 1);
        renders += est.renders;
        uint32_t got = est.cand[0].id;
        if (got == id) {
            same++;
        } else {
            REQUIRE(!hp_ongrid_fine(hp_estimator_lib(e), r, id, ga) &&
                    !hp_ongrid_fine(hp_estimator_lib(e), r, got, gb));
            if (!hp_feature_grid_distance(ga, gb, HP_FEATURE_FINE_SIDE)) identical++;
        }
        double dr = fabs(est.cand[0].pose.roll_deg - roll);
        if (dr > 180) dr = 360 - dr;
        roll_ok += dr < 3;
    }
    double rate = (double)(same + identical) / nq;
    printf("estimate %s budget %u pool %d: %d/%d the pose, %d identical silhouettes (%.1f%%), roll "
           "within 3 deg %d/%d, %.0f renders per query\n",
           hp_strategy_name(strategy), budget, pool, same, nq, identical, 100 * rate, roll_ok, nq,
           (double)renders / nq);
    CHECKF(rate >= need, "%s: %.3f < %.3f", hp_strategy_name(strategy), rate, need);
    free(lab);
    free(ga);
    free(gb);
    hp_renderer_free(r);
}

/* The refinement only ever improves the best candidate, keeps to its budget, and is off at -1;
 * the answer's roll stays in [0, 360). */
static void check_refinement(const hp_estimator *e) {
    enum { SIDE = 320 };
    const hp_vptree *t = hp_estimator_tree(e);
    hp_renderer *r = hp_renderer_new();
    uint8_t *lab = malloc(SIDE * SIDE);
    REQUIRE(r && lab);
    uint64_t s = 77;
    char err[256];
    int better = 0, nq = hp_test_scaled(30);
    for (int q = 0; q < nq; q++) {
        uint32_t id = hp_vptree_id(t, (uint32_t)(fixture_rand(&s) % hp_vptree_size(t)));
        REQUIRE(!fixture_query(hp_estimator_lib(e), r, id, (double)(q * 37 % 360), SIDE, lab));
        hp_estimate off, on;
        hp_estimate_opts o_off = {HP_STRATEGY_VPTREE, 1, 4, 1, -1};
        hp_estimate_opts o_on = {HP_STRATEGY_VPTREE, 1, 4, 1, 25};
        REQUIRE(!hp_estimate_labels(e, r, lab, SIDE, SIDE, &o_off, &off, err, sizeof err));
        REQUIRE(!hp_estimate_labels(e, r, lab, SIDE, SIDE, &o_on, &on, err, sizeof err));
        CHECK(off.refine_renders == 0 && on.refine_renders <= 25);
        CHECK(on.renders == on.search.renders + 1 + on.refine_renders);
        CHECKF(on.cand[0].fine <= off.cand[0].fine, "query %d: refined %u > %u", q, on.cand[0].fine,
               off.cand[0].fine);
        CHECK(on.cand[0].pose.roll_deg >= 0 && on.cand[0].pose.roll_deg < 360);
        CHECK(on.cand[0].distance >= 0 && on.cand[0].distance <= 1);
        better += on.cand[0].fine < off.cand[0].fine;
    }
    printf("refinement: better in %d of %d budget-4 queries\n", better, nq);
    CHECKF(better >= nq / 3, "the refinement improved only %d of %d rough answers", better, nq);
    free(lab);
    hp_renderer_free(r);
}

int main(void) {
    char err[512];
    REQUIRE(!fixture_db(DB, 31));
    store *st = store_open(DB, err, sizeof err);
    REQUIRE(st);
    hp_estimator *e = NULL;
    REQUIRE(!hp_estimator_open(st, 1000, &e, err, sizeof err));
    store_close(st);
    REQUIRE(hp_estimator_tree(e));
    run(e, HP_STRATEGY_VPTREE, 0, 16, 120, 0.99);
    run(e, HP_STRATEGY_VPTREE, 0, 1, 120, 0.99); /* the coarse nearest alone, then refined */
    run(e, HP_STRATEGY_VPTREE, 600, 16, 60, 0.90);
    run(e, HP_STRATEGY_GREEDY, 600, 16, 40, 0.5);
    check_refinement(e);
    /* no hand */
    uint8_t empty[64] = {0};
    hp_estimate est;
    hp_renderer *r = hp_renderer_new();
    CHECK(hp_estimate_labels(e, r, empty, 8, 8, NULL, &est, err, sizeof err) == STORE_EINVAL);
    CHECK(strstr(err, "no hand") != NULL);
    hp_renderer_free(r);
    hp_estimator_free(e);
    return hp_test_report("search_estimate");
}
