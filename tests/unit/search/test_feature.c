/*
 * test_feature.c - the feature and its distance: metric axioms on rendered and random grids,
 * polygon moments against pixel sums, the same grid from exact polygons and from their raster,
 * and the roll recovered from turned images.
 */
#include "search_fixture.h"

#define DB "search_feature.db"

static hp_complib *lib;
static hp_poseset ps;

static void random_feature(uint64_t *s, hp_feature *f) {
    for (int w = 0; w < HP_FEATURE_WORDS; w++) {
        uint64_t v = 0;
        for (int k = 0; k < 16; k++) v |= (fixture_rand(s) % 7) << (4 * k);
        f->cells[w] = v;
    }
}

/* Symmetry, identity and the triangle inequality on random triples. */
static void test_metric(void) {
    uint64_t s = 42;
    hp_renderer *r = hp_renderer_new();
    for (int i = 0; i < 2000; i++) {
        hp_feature a, b, c;
        if (i % 2) {
            random_feature(&s, &a), random_feature(&s, &b), random_feature(&s, &c);
        } else {
            char err[256];
            uint32_t ids[3];
            for (int k = 0; k < 3; k++)
                ids[k] =
                    hp_pose_id((int)(fixture_rand(&s) % 4), ps.codes[fixture_rand(&s) % ps.ncodes]);
            REQUIRE(!hp_complib_feature(lib, r, ids[0], &a, NULL, err, sizeof err));
            REQUIRE(!hp_complib_feature(lib, r, ids[1], &b, NULL, err, sizeof err));
            REQUIRE(!hp_complib_feature(lib, r, ids[2], &c, NULL, err, sizeof err));
        }
        uint32_t ab = hp_feature_distance(&a, &b), ba = hp_feature_distance(&b, &a);
        uint32_t bc = hp_feature_distance(&b, &c), ac = hp_feature_distance(&a, &c);
        CHECK(ab == ba);
        CHECK(hp_feature_distance(&a, &a) == 0);
        CHECK(ac <= ab + bc);
        CHECK(ab <= HP_FEATURE_CELLS);
        /* the distance counts exactly the differing cells */
        uint32_t n = 0;
        for (int j = 0; j < HP_FEATURE_SIDE; j++)
            for (int k = 0; k < HP_FEATURE_SIDE; k++)
                n += hp_feature_cell(&a, k, j) != hp_feature_cell(&b, k, j);
        CHECK(n == ab);
        CHECK((ab == 0) == !memcmp(&a, &b, sizeof a));
    }
    hp_renderer_free(r);
    /* every cell differing, by each of a nibble's bits: no lane of the count overflows */
    for (int bit = 0; bit < 4; bit++) {
        hp_feature a, b;
        memset(&a, 0, sizeof a);
        memset(&b, 0, sizeof b);
        for (int w = 0; w < HP_FEATURE_WORDS; w++) b.cells[w] = 0x1111111111111111ull << bit;
        CHECK(hp_feature_distance(&a, &b) == HP_FEATURE_CELLS);
        CHECK(hp_feature_distance(&b, &a) == HP_FEATURE_CELLS);
        b.cells[HP_FEATURE_WORDS - 1] = 0;
        CHECK(hp_feature_distance(&a, &b) == HP_FEATURE_CELLS - 16);
    }
}

/* A render's moments (exact polygon integrals) against the pixel sums of its fine raster. */
static void test_moments_and_roll(void) {
    uint64_t s = 7;
    hp_renderer *r = hp_renderer_new();
    enum { SIDE = 512 };
    uint8_t *lab = malloc(SIDE * SIDE);
    REQUIRE(lab);
    int worst_grid = 0;
    double worst_roll = 0;
    for (int i = 0; i < 60; i++) {
        uint32_t id =
            hp_pose_id((int)(fixture_rand(&s) % 4), ps.codes[fixture_rand(&s) % ps.ncodes]);
        double roll = (double)(fixture_rand(&s) % 3600) / 10;
        char err[256];
        hp_feature fe, fl;
        hp_feature_frame fre, frl;
        REQUIRE(!hp_complib_feature(lib, r, id, &fe, &fre, err, sizeof err));
        REQUIRE(!fixture_query(lib, r, id, roll, SIDE, lab));
        REQUIRE(!hp_feature_from_labels(lab, SIDE, SIDE, HP_NPARTS, &fl, &frl));
        /* the raster's area in pixels matches the exact area scaled */
        double k = SIDE / (5 * fre.rg);
        CHECKF(fabs(frl.area - fre.area * k * k) < 0.01 * frl.area, "area %g vs %g", frl.area,
               fre.area * k * k);
        CHECKF(fabs(frl.rg - fre.rg * k) < 0.01 * frl.rg, "rg %g vs %g", frl.rg, fre.rg * k);
        CHECK(frl.by_fingers == fre.by_fingers || fabs(hp_feature_roll_deg(&frl, &fre)) < 30);
        double err_roll = fabs(hp_feature_roll_deg(&frl, &fre) - (roll > 180 ? roll - 360 : roll));
        if (err_roll > 180) err_roll = 360 - err_roll;
        if (err_roll > worst_roll) worst_roll = err_roll;
        int d = (int)hp_feature_distance(&fe, &fl);
        if (d > worst_grid) worst_grid = d;
        /* turned images give nearly the same grid: only cells cut by a boundary may change */
        CHECKF(d <= 40, "pose %u roll %.1f: %d cells differ", id, roll, d);
        CHECKF(err_roll < 2 || !fre.by_fingers, "pose %u roll %.1f: roll error %.2f", id, roll,
               err_roll);
    }
    printf("feature: worst grid difference %d cells, worst roll error %.3f deg\n", worst_grid,
           worst_roll);
    free(lab);
    hp_renderer_free(r);
}

/* One finger alone: with no palm the frame falls back to the principal axis, whose sign the
 * third moments decide. The exact polygons' frame turned by a roll must agree with the frame of
 * their turned raster, sign included (a wrong sign is a half-turn). */
static void test_principal_axis(void) {
    uint64_t s = 11;
    hp_renderer *r = hp_renderer_new();
    enum { SIDE = 512 };
    uint8_t *lab = malloc(SIDE * SIDE);
    REQUIRE(lab);
    double worst = 0;
    for (int i = 0; i < 40; i++) {
        hp_pose pose;
        hp_pose_of_id(
            hp_pose_id((int)(fixture_rand(&s) % 4), ps.codes[fixture_rand(&s) % ps.ncodes]), &pose);
        double roll = (double)(fixture_rand(&s) % 3600) / 10;
        unsigned finger = 1 + (unsigned)(fixture_rand(&s) % (HP_NPARTS - 1));
        char err[256];
        hp_result res;
        hp_feature fe, fl;
        hp_feature_frame fre, frl;
        int rc = hp_complib_render(lib, r, &pose, 1u << finger, &res, err, sizeof err);
        CHECKF(!rc, "pose %d, part %u alone: %s", i, finger, err);
        if (rc) continue;
        REQUIRE(!hp_feature_from_result(&res, 1 / HP_MODEL_SCALE, &fe, &fre));
        hp_polyfill_map m = {fre.cx, fre.cy, -roll * M_PI / 180, SIDE / (5 * fre.rg)};
        memset(lab, 0, SIDE * SIDE);
        REQUIRE(!hp_polyfill_result(&res, 1 / HP_MODEL_SCALE, &m, lab, SIDE, SIDE));
        REQUIRE(!hp_feature_from_labels(lab, SIDE, SIDE, HP_NPARTS, &fl, &frl));
        CHECK(!fre.by_fingers && !frl.by_fingers);
        double e = fabs(hp_feature_roll_deg(&frl, &fre) - (roll > 180 ? roll - 360 : roll));
        if (e > 180) e = 360 - e;
        if (e > worst) worst = e;
        CHECKF(e < 2, "pose %d, part %u alone, roll %.1f: roll error %.2f", i, finger, roll, e);
    }
    printf("feature: principal axis of one finger, worst roll error %.3f deg\n", worst);
    free(lab);
    hp_renderer_free(r);
}

static void test_bad_input(void) {
    hp_feature f;
    uint8_t empty[16] = {0};
    CHECK(hp_feature_from_labels(empty, 4, 4, HP_NPARTS, &f, NULL) == -1);
    uint8_t bad[4] = {0, 9, 0, 0};
    CHECK(hp_feature_from_labels(bad, 2, 2, HP_NPARTS, &f, NULL) == -1);
    CHECK(hp_feature_from_labels(NULL, 2, 2, HP_NPARTS, &f, NULL) == -1);
}

int main(void) {
    char err[512];
    REQUIRE(!fixture_db(DB, 97));
    store *st = store_open(DB, err, sizeof err);
    REQUIRE(st);
    REQUIRE(!hp_poseset_load(st, &ps, err, sizeof err));
    REQUIRE(!hp_complib_load(st, 4, &lib, err, sizeof err));
    store_close(st);
    CHECK(ps.ncodes > 20000 && ps.ncodes < HP_POSE_NCODES);
    test_metric();
    test_moments_and_roll();
    test_principal_axis();
    test_bad_input();
    hp_complib_free(lib);
    hp_poseset_free(&ps);
    return hp_test_report("search_feature");
}
