/*
 * test_damaged.c - one component blob damaged in the database, or one entry the build recorded
 * as not preprocessed: the estimator still opens, the poses needing that component fail alone
 * (STORE_ECORRUPT, the message saying which), and searches skip them and answer.
 */
#include <sqlite3.h>

#include "search_fixture.h"

#define DB "search_damaged_src.db"
#define BAD "search_damaged.db"

/* Copies DB to BAD with entry (view, part, setting) damaged: one byte of its blob flipped, or
 * (missing 1) the entry moved to the table of entries the build could not preprocess, or
 * (missing 2) the entry deleted. */
static int damage(int view, int part, int setting, int missing) {
    sqlite3 *db = NULL;
    sqlite3_stmt *q = NULL;
    int ok = 0;
    FILE *in = fopen(DB, "rb"), *out = fopen(BAD, "wb");
    char buf[65536];
    size_t n;
    while (in && out && (n = fread(buf, 1, sizeof buf, in)) > 0) fwrite(buf, 1, n, out);
    if (in) fclose(in);
    if (out) fclose(out);
    if (sqlite3_open(BAD, &db) != SQLITE_OK) goto done;
    if (missing) { /* 2: deleted and recorded nowhere */
        char sql[256], rec[128] = "";
        if (missing == 1)
            snprintf(rec, sizeof rec, "INSERT INTO missing VALUES(%d,%d,%d,'test: left out');",
                     view, part, setting);
        snprintf(sql, sizeof sql,
                 "%sDELETE FROM components WHERE view=%d AND part=%d AND setting=%d;", rec, view,
                 part, setting);
        ok = sqlite3_exec(db, sql, NULL, NULL, NULL) == SQLITE_OK && sqlite3_changes(db) == 1;
        goto done;
    }
    if (sqlite3_prepare_v2(db, "SELECT blob FROM components WHERE view=? AND part=? AND setting=?",
                           -1, &q, NULL) != SQLITE_OK)
        goto done;
    sqlite3_bind_int(q, 1, view), sqlite3_bind_int(q, 2, part), sqlite3_bind_int(q, 3, setting);
    if (sqlite3_step(q) != SQLITE_ROW) goto done;
    int len = sqlite3_column_bytes(q, 0);
    unsigned char *b = malloc((size_t)len);
    if (!b) goto done;
    memcpy(b, sqlite3_column_blob(q, 0), (size_t)len);
    sqlite3_finalize(q);
    q = NULL;
    b[len / 2] ^= 0x40;
    if (sqlite3_prepare_v2(db, "UPDATE components SET blob=? WHERE view=? AND part=? AND setting=?",
                           -1, &q, NULL) == SQLITE_OK) {
        sqlite3_bind_blob(q, 1, b, len, free);
        sqlite3_bind_int(q, 2, view), sqlite3_bind_int(q, 3, part), sqlite3_bind_int(q, 4, setting);
        ok = sqlite3_step(q) == SQLITE_DONE;
    } else
        free(b);
done:
    sqlite3_finalize(q);
    sqlite3_close(db);
    return ok ? 0 : -1;
}

/* Overwrites the page type byte of table's root page in BAD (it then reads as corrupt). */
static int damage_root(const char *table) {
    sqlite3 *db = NULL;
    sqlite3_stmt *q = NULL;
    int root = 0, page = 0;
    if (sqlite3_open(BAD, &db) == SQLITE_OK &&
        sqlite3_prepare_v2(db, "SELECT rootpage FROM sqlite_master WHERE name=?", -1, &q, NULL) ==
            SQLITE_OK) {
        sqlite3_bind_text(q, 1, table, -1, SQLITE_STATIC);
        if (sqlite3_step(q) == SQLITE_ROW) root = sqlite3_column_int(q, 0);
        sqlite3_finalize(q);
        if (sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &q, NULL) == SQLITE_OK &&
            sqlite3_step(q) == SQLITE_ROW)
            page = sqlite3_column_int(q, 0);
        sqlite3_finalize(q);
    }
    sqlite3_close(db);
    FILE *f = root > 1 && page > 0 ? fopen(BAD, "r+b") : NULL;
    int ok = f && !fseek(f, (long)(root - 1) * page, SEEK_SET) && fputc(0xFF, f) != EOF;
    if (f && fclose(f)) ok = 0;
    return ok ? 0 : -1;
}

/* missing: the entry is recorded as not preprocessed instead of damaged */
static void damaged_entry(int missing) {
    char err[512];
    REQUIRE(!damage(1, HP_PART_INDEX, 3, missing));
    store *st = store_open(BAD, err, sizeof err);
    REQUIRE(st);
    hp_estimator *e = NULL;
    REQUIRE(!hp_estimator_open(st, 200, &e, err, sizeof err));
    store_close(st);
    const hp_complib *lib = hp_estimator_lib(e);
    const char *first = NULL;
    CHECK(hp_complib_broken(lib, &first) == 1 && first &&
          strstr(first, missing ? "not preprocessed: test: left out" : "checksum"));
    hp_renderer *r = hp_renderer_new();
    REQUIRE(r);
    hp_pose pose = {.view = 1, .setting = {0, 0, 3, 3, 3, 3}};
    hp_result res;
    CHECK(hp_complib_render(lib, r, &pose, (1u << HP_NPARTS) - 1, &res, err, sizeof err) ==
          STORE_ECORRUPT);
    CHECKF(strstr(err, missing ? "missing from the database" : "damaged") != NULL, "%s", err);
    pose.setting[HP_PART_INDEX] = 4;
    CHECK(!hp_complib_render(lib, r, &pose, (1u << HP_NPARTS) - 1, &res, err, sizeof err));
    /* queries near the damaged poses still answer, and never with one of them */
    enum { SIDE = 256 };
    uint8_t *lab = malloc(SIDE * SIDE);
    REQUIRE(lab);
    int skipped = 0;
    for (int i = 0; i < 20; i++) {
        pose.setting[HP_PART_THUMB] = i % 7;
        const hp_poseset *ps = hp_estimator_poses(e);
        if (!ps->valid[hp_pose_code(pose.setting)]) continue;
        REQUIRE(
            !fixture_query(lib, r, hp_pose_id(1, hp_pose_code(pose.setting)), 10.0 * i, SIDE, lab));
        for (int strategy = 0; strategy < 2; strategy++) {
            hp_estimate_opts o = {strategy, 5, strategy ? 400 : 0, 0, 0};
            hp_estimate est;
            REQUIRE(!hp_estimate_labels(e, r, lab, SIDE, SIDE, &o, &est, err, sizeof err));
            CHECK(est.ncand == 5);
            skipped += (int)est.search.skipped;
            for (int c = 0; c < est.ncand; c++)
                CHECK(
                    !(est.cand[c].pose.view == 1 && est.cand[c].pose.setting[HP_PART_INDEX] == 3));
        }
    }
    printf("%s: %d poses skipped by the searches\n", missing ? "missing" : "damaged", skipped);
    CHECK(skipped > 0);
    free(lab);
    hp_renderer_free(r);
    hp_estimator_free(e);
}

int main(void) {
    REQUIRE(!fixture_db(DB, 53));
    damaged_entry(0);
    damaged_entry(1);
    /* an entry neither stored nor recorded as missing: the database lost a row, refused */
    char err[512];
    REQUIRE(!damage(1, HP_PART_INDEX, 3, 2));
    store *st = store_open(BAD, err, sizeof err);
    REQUIRE(st);
    hp_estimator *e = NULL;
    int rc = hp_estimator_open(st, 200, &e, err, sizeof err);
    CHECKF(rc == STORE_ENOTFOUND && !e && strstr(err, "no such entry"), "%d %s", rc, err);
    hp_estimator_free(e);
    store_close(st);
    /* the same, with the table of missing entries unreadable: a read failure, not "no such
     * entry" (store_blob meets it first; hp_complib_load passes on store_entry_missing's too) */
    REQUIRE(!damage(1, HP_PART_INDEX, 3, 2) && !damage_root("missing"));
    st = store_open(BAD, err, sizeof err);
    REQUIRE(st);
    rc = hp_estimator_open(st, 200, &e, err, sizeof err);
    CHECKF(rc == STORE_EIO && !e && strstr(err, "sqlite"), "%d %s", rc, err);
    hp_estimator_free(e);
    store_close(st);
    return hp_test_report("search_damaged");
}
