/*
 * test_vptree.c - the structure-only vantage-point tree: exact search equals brute force, the
 * budget bounds the renders, the vantage cache changes nothing but the render count, builds
 * are deterministic, and damaged blobs are refused.
 */
#include "search_fixture.h"

#define DB "search_vptree.db"

static hp_complib *lib;
static hp_poseset ps;

static void test_exact_equals_brute(const hp_vptree *t, const hp_vptree *cached) {
    uint64_t s = 99;
    hp_renderer *r = hp_renderer_new();
    enum { SIDE = 256 };
    uint8_t *lab = malloc(SIDE * SIDE);
    char err[256];
    REQUIRE(lab && r);
    uint64_t renders = 0, nodes = 0;
    for (int q = 0; q < 12; q++) {
        /* queries from poses in and out of the tree, turned, through a raster */
        uint32_t id =
            hp_pose_id((int)(fixture_rand(&s) % 4), ps.codes[fixture_rand(&s) % ps.ncodes]);
        REQUIRE(!fixture_query(lib, r, id, (double)(fixture_rand(&s) % 360), SIDE, lab));
        hp_feature f;
        REQUIRE(!hp_feature_from_labels(lab, SIDE, SIDE, HP_NPARTS, &f, NULL));
        hp_match a[10], b[10], c[10];
        int na, nb, nc;
        hp_search_stats st, sc;
        REQUIRE(!hp_vptree_search(t, r, &f, 10, 0, a, &na, &st, err, sizeof err));
        REQUIRE(!hp_vptree_brute(t, r, &f, 10, b, &nb, err, sizeof err));
        REQUIRE(!hp_vptree_search(cached, r, &f, 10, 0, c, &nc, &sc, err, sizeof err));
        CHECK(st.exact && sc.exact);
        CHECK(na == 10 && nb == 10 && nc == 10);
        for (int i = 0; i < na && i < nb; i++) {
            CHECKF(a[i].distance == b[i].distance, "query %d rank %d: tree %u brute %u", q, i,
                   a[i].distance, b[i].distance);
            CHECK(a[i].id == b[i].id); /* ties resolve by id in both */
            CHECK(c[i].id == a[i].id && c[i].distance == a[i].distance);
        }
        CHECK(st.renders < hp_vptree_size(t)); /* the triangle inequality pruned something */
        CHECK(sc.cache_hits > 0 && sc.renders < st.renders);
        renders += st.renders, nodes += st.nodes;
    }
    printf("vptree: %u poses, exact 10-NN in %.0f renders per query on average\n",
           hp_vptree_size(t), (double)renders / 12);
    free(lab);
    hp_renderer_free(r);
}

static void test_budget(const hp_vptree *t) {
    hp_renderer *r = hp_renderer_new();
    char err[256];
    hp_feature f;
    REQUIRE(!hp_complib_feature(lib, r, hp_vptree_id(t, 5), &f, NULL, err, sizeof err));
    for (uint32_t budget = 1; budget <= 4096; budget *= 4) {
        hp_match m[5];
        int n;
        hp_search_stats st;
        REQUIRE(!hp_vptree_search(t, r, &f, 5, budget, m, &n, &st, err, sizeof err));
        CHECKF(st.renders <= budget, "budget %u: %u renders", budget, st.renders);
        CHECK(n >= 1);
        if (!st.exact) CHECK(st.renders == budget);
    }
    /* a pose in the tree is found at distance 0 by the exact search */
    hp_match m[3];
    int n;
    REQUIRE(!hp_vptree_search(t, r, &f, 3, 0, m, &n, NULL, err, sizeof err));
    CHECK(n == 3 && m[0].distance == 0);
    CHECK(hp_vptree_search(t, r, &f, 0, 0, m, &n, NULL, err, sizeof err) == STORE_EINVAL);
    CHECK(hp_vptree_search(t, r, &f, 65, 0, m, &n, NULL, err, sizeof err) == STORE_EINVAL);
    hp_renderer_free(r);
}

static void test_greedy(void) {
    hp_renderer *r = hp_renderer_new();
    char err[256];
    hp_feature f;
    uint32_t id = hp_pose_id(2, ps.codes[1234]);
    REQUIRE(!hp_complib_feature(lib, r, id, &f, NULL, err, sizeof err));
    hp_match m[5];
    int n;
    hp_search_stats st;
    REQUIRE(!hp_greedy_search(lib, &ps, r, &f, 5, 300, m, &n, &st, err, sizeof err));
    CHECK(st.renders <= 300 && n == 5);
    for (int i = 1; i < n; i++) CHECK(m[i - 1].distance <= m[i].distance);
    REQUIRE(!hp_greedy_search(lib, &ps, r, &f, 5, 0, m, &n, &st, err, sizeof err));
    CHECK(n == 5 && m[0].distance <= 60);

    /* a budget too short for stage 1 (4 views x 3 hands): half of it looks around the views,
     * not at the first ones only, and the rest descends. The open hand of the last view is one
     * of the starts it measures (the first 6 renders in view order never reach view 3). */
    static const int open[HP_NPARTS] = {0}, fist[HP_NPARTS] = {0, 4, 7, 7, 7, 7};
    id = hp_pose_id(3, hp_pose_code(open));
    REQUIRE(!hp_complib_feature(lib, r, id, &f, NULL, err, sizeof err));
    REQUIRE(!hp_greedy_search(lib, &ps, r, &f, 1, 6, m, &n, &st, err, sizeof err));
    CHECKF(n == 1 && m[0].id == id && m[0].distance == 0, "budget 6: best %u at %u", m[0].id,
           m[0].distance);
    CHECK(st.renders == 6);
    /* the fist is a valid start: stage 1 finds it at once (thumb 5 made it invalid before, and
     * 16 renders of descent do not bend all five fingers) */
    REQUIRE(ps.valid[hp_pose_code(fist)]);
    id = hp_pose_id(1, hp_pose_code(fist));
    REQUIRE(!hp_complib_feature(lib, r, id, &f, NULL, err, sizeof err));
    REQUIRE(!hp_greedy_search(lib, &ps, r, &f, 1, 24, m, &n, &st, err, sizeof err));
    CHECKF(n == 1 && m[0].id == id && m[0].distance == 0, "fist: best %u at %u", m[0].id,
           m[0].distance);
    hp_renderer_free(r);
}

static void test_damage(const uint8_t *blob, size_t len) {
    char err[256];
    hp_vptree *t = NULL;
    uint8_t *copy = malloc(len);
    REQUIRE(copy);
    memcpy(copy, blob, len);
    copy[len / 2] ^= 1;
    CHECK(hp_vptree_load(copy, len, lib, &ps, 0, &t, err, sizeof err) == STORE_ECORRUPT && !t);
    CHECK(hp_vptree_load(blob, len - 1, lib, &ps, 0, &t, err, sizeof err) == STORE_ECORRUPT);
    CHECK(hp_vptree_load(blob, 10, lib, &ps, 0, &t, err, sizeof err) == STORE_ECORRUPT);
    memcpy(copy, blob, len);
    copy[0] = 'X';
    CHECK(hp_vptree_load(copy, len, lib, &ps, 0, &t, err, sizeof err) == STORE_EFORMAT);
    /* an id outside the loaded views, with a valid checksum */
    memcpy(copy, blob, len);
    uint32_t bad = hp_pose_id(100, ps.codes[0]);
    memcpy(copy + 32, &bad, 4);
    uint32_t crc = store_crc32(0, copy, len - 4);
    memcpy(copy + len - 4, &crc, 4);
    CHECK(hp_vptree_load(copy, len, lib, &ps, 0, &t, err, sizeof err) == STORE_ECORRUPT);
    CHECK(strstr(err, "not a loaded") != NULL);
    free(copy);
}

int main(void) {
    char err[512];
    REQUIRE(!fixture_db(DB, 29));
    store *st = store_open(DB, err, sizeof err);
    REQUIRE(st);
    REQUIRE(!hp_poseset_load(st, &ps, err, sizeof err));
    REQUIRE(!hp_complib_load(st, 4, &lib, err, sizeof err));
    uint8_t *blob = NULL, *again = NULL;
    size_t len = 0, len2 = 0;
    REQUIRE(!store_index(st, HP_VPTREE_NAME, &blob, &len, err, sizeof err));
    store_close(st);
    /* the same options build the same bytes */
    hp_vptree_build_opts o = {.stride = 29, .threads = 2, .seed = 1};
    REQUIRE(!hp_vptree_build(lib, &ps, &o, &again, &len2, NULL, err, sizeof err));
    CHECK(len == len2 && !memcmp(blob, again, len));
    hp_vptree *t = NULL, *cached = NULL;
    REQUIRE(!hp_vptree_load(blob, len, lib, &ps, 0, &t, err, sizeof err));
    REQUIRE(!hp_vptree_load(blob, len, lib, &ps, 300, &cached, err, sizeof err));
    CHECK(hp_vptree_size(t) == 4 * ((ps.ncodes + 28) / 29));
    CHECK(hp_vptree_cached(cached) == 300 && hp_vptree_cached(t) == 0);
    test_exact_equals_brute(t, cached);
    test_budget(t);
    test_greedy();
    test_damage(blob, len);
    hp_vptree_free(t);
    hp_vptree_free(cached);
    hp_vptree_free(NULL);
    free(blob);
    free(again);
    hp_complib_free(lib);
    hp_poseset_free(&ps);
    return hp_test_report("search_vptree");
}
