/* test_store.c - hand.db: build a small database (4 views) through `handpose build`, reopen it,
 * fetch every entry and compare with a freshly preprocessed component, refuse a wrong
 * application_id and a truncated file, report damaged tables as read failures, two builds
 * byte-identical, a second build of one path refused while the first holds its lock, rows that
 * are valid SQLite but not what a build writes, the shared cache. */
#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <unistd.h>

#include <sqlite3.h>

#include "hp_build.h"
#include "hp_entry.h"
#include "hp_test.h"
#include "hp_views.h"
#include "store.h"
#include "store_cli.h"

#define NV 4

static char dir[256], db1[300], db2[300], bad[300];

static uint8_t *slurp(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc(len > 0 ? (size_t)len : 1);
    *n = fread(b, 1, (size_t)len, f);
    fclose(f);
    return b;
}

static void spit(const char *path, const uint8_t *b, size_t n) {
    FILE *f = fopen(path, "wb");
    REQUIRE(f);
    REQUIRE(fwrite(b, 1, n, f) == n);
    fclose(f);
}

static void test_build_identical(void) {
    char *argv[] = {"build", "--out", db1, "--views", "4", "--jobs", "2", "--no-index", NULL};
    REQUIRE(hp_cmd_build(8, argv) == 0);
    store_build_stats st;
    char err[512];
    REQUIRE(store_build(db2, NV, 1, NULL, NULL, &st, err, sizeof err) == 0);
    printf("build: %u entries, %u missing, %llu vertices, %llu blob bytes (%.2f per vertex), "
           "%llu file bytes\n",
           st.nentries, st.nmissing, (unsigned long long)st.nverts,
           (unsigned long long)st.blob_bytes, (double)st.blob_bytes / (double)st.nverts,
           (unsigned long long)st.file_bytes);
    CHECK(st.nentries + st.nmissing == NV * 43u);
    size_t n1 = 0, n2 = 0;
    uint8_t *a = slurp(db1, &n1), *b = slurp(db2, &n2);
    REQUIRE(a && b);
    CHECKF(n1 == n2 && !memcmp(a, b, n1), "builds differ (%zu vs %zu bytes)", n1, n2);
    free(a);
    free(b);
    /* no temporary files left behind */
    char cmd[600];
    snprintf(cmd, sizeof cmd, "test $(ls -A '%s' | wc -l) -eq 2", dir);
    CHECK(system(cmd) == 0);
    /* bad usage */
    char *bad1[] = {"build", "--views", "two", NULL};
    CHECK(hp_cmd_build(3, bad1) == 2);
    char *bad2[] = {"build", "--frobnicate", NULL};
    CHECK(hp_cmd_build(2, bad2) == 2);
    char *stats[] = {"stats", "--db", db1, NULL};
    CHECK(hp_cmd_stats(3, stats) == 0);
    char *stats2[] = {"stats", "--db", "/nonexistent/hand.db", NULL};
    CHECK(hp_cmd_stats(3, stats2) == 1);
}

/* Another builder holds b.db's lock: the build is refused at once and leaves that builder's
 * files alone, even a temporary file whose pid is alive (pid 1 always is), because pids say
 * nothing across PID namespaces. Once the lock is free, that file is stale and goes. */
static void test_build_locked(void) {
    char lock[320], other[320], err[512];
    snprintf(lock, sizeof lock, "%s.lock", db2);
    snprintf(other, sizeof other, "%s.build-1.tmp", db2);
    size_t n0 = 0, n1 = 0;
    uint8_t *before = slurp(db2, &n0);
    REQUIRE(before);
    int fd = open(lock, O_RDWR | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(flock(fd, LOCK_EX | LOCK_NB) == 0);
    spit(other, (const uint8_t *)"x", 1);
    /* the journal VACUUM INTO keeps beside its target, as a build killed then leaves it */
    char journal[340];
    snprintf(journal, sizeof journal, "%s.vacuum-1.tmp-journal", db2);
    spit(journal, (const uint8_t *)"j", 1);
    /* a folder in the way is refused before any work, not at the final rename */
    CHECK(store_build(dir, NV, 1, NULL, NULL, NULL, err, sizeof err) == STORE_EINVAL &&
          strstr(err, "not a file"));
    int rc = store_build(db2, NV, 1, NULL, NULL, NULL, err, sizeof err);
    CHECKF(rc == STORE_EBUSY && strstr(err, "another build"), "locked build: %d %s", rc, err);
    CHECK(access(other, F_OK) == 0 && access(lock, F_OK) == 0 && access(journal, F_OK) == 0);
    uint8_t *after = slurp(db2, &n1);
    CHECK(after && n1 == n0 && !memcmp(before, after, n0));
    free(after);
    close(fd); /* the holder is gone, its lock file stays behind as after a kill -9 */
    CHECKF(store_build(db2, NV, 1, NULL, NULL, NULL, err, sizeof err) == 0, "%s", err);
    CHECK(access(other, F_OK) != 0 && access(lock, F_OK) != 0 && access(journal, F_OK) != 0);
    after = slurp(db2, &n1);
    CHECK(after && n1 == n0 && !memcmp(before, after, n0));
    free(after);
    free(before);
}

/* Paths SQLite would take for URIs: a relative one starting with "file:" (SQLite opens such
 * names as URIs), and an absolute one starting with "//" (a URI's authority). Both build and
 * open as the plain paths they are, and the build leaves nothing else behind. */
static void test_uri_like_paths(void) {
    char err[512], cwd[512], slashed[320];
    REQUIRE(getcwd(cwd, sizeof cwd));
    REQUIRE(chdir(dir) == 0);
    int rc = store_build("file:c.db", NV, 1, NULL, NULL, NULL, err, sizeof err);
    CHECKF(rc == 0, "build file:c.db: %s", err);
    store *st = store_open("file:c.db", err, sizeof err);
    CHECKF(st && store_nviews(st) == NV, "open file:c.db: %s", err);
    store_close(st);
    CHECK(system("test \"$(ls -A | grep -c '^file:c\\.db')\" -eq 1") == 0);
    unlink("file:c.db");
    REQUIRE(chdir(cwd) == 0);
    char *abs = realpath(db1, NULL);
    REQUIRE(abs);
    snprintf(slashed, sizeof slashed, "/%s", abs);
    free(abs);
    st = store_open(slashed, err, sizeof err);
    CHECKF(st && store_nviews(st) == NV, "open %s: %s", slashed, err);
    store_close(st);
}

static void test_entries(void) {
    static hp_hand_meshes hm;
    char err[512];
    hp_view views[NV];
    REQUIRE(hp_views_generate(NV, views, NULL) == 0);
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    store *st = store_open(db1, err, sizeof err);
    REQUIRE(st);
    CHECK(store_nviews(st) == NV);
    int same = 0, missing = 0, total = 0;
    for (int v = 0; v < NV; v++) {
        double d[3], u[3];
        CHECK(store_view(st, v, d, u, err, sizeof err) == 0);
        CHECK(!memcmp(d, views[v].dir, sizeof d) && !memcmp(u, views[v].up, sizeof u));
        hp_entry_view ev;
        REQUIRE(hp_entry_view_build(&hm, views[v].rot, &ev, err, sizeof err) == 0);
        for (int p = 0; p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) {
                hp_component *c = ev.entry[p][s], *d2 = NULL;
                char e2[512] = "";
                int rc2 = store_component(st, v, p, s, &d2, e2, sizeof e2);
                total++;
                if (!c) {
                    missing++;
                    CHECKF(rc2 == STORE_ENOTFOUND && strstr(e2, "not preprocessed"),
                           "view %d part %d setting %d: %s", v, p, s, e2);
                } else {
                    CHECKF(rc2 == 0, "view %d part %d setting %d: %s", v, p, s, e2);
                    if (!rc2) {
                        int eq = store_component_equal(c, d2) && !strcmp(c->name, d2->name);
                        CHECKF(eq, "view %d part %d setting %d differs", v, p, s);
                        same += eq;
                    }
                }
                hp_component_free(d2);
            }
        hp_entry_view_free(&ev);
    }
    printf("entries: %d of %d identical, %d missing\n", same, total, missing);
    hp_component *x = NULL;
    CHECK(store_component(st, NV, 0, 0, &x, err, sizeof err) == STORE_ENOTFOUND && !x);
    int64_t valid = 0;
    CHECK(store_meta_int(st, "valid_combinations", &valid, err, sizeof err) == 0 && valid > 0);
    store_close(st);
    store_close(NULL);
    hp_hand_meshes_free(&hm);
}

static void test_refused(void) {
    char err[512];
    size_t n = 0;
    uint8_t *b = slurp(db1, &n);
    REQUIRE(b && n > 4096);
    /* wrong application_id (header offset 68) */
    uint8_t *c = malloc(n);
    memcpy(c, b, n);
    c[68] ^= 0x01;
    spit(bad, c, n);
    err[0] = 0;
    store *st = store_open(bad, err, sizeof err);
    CHECKF(!st && strstr(err, "handpose build") && strstr(err, "application_id"), "%s", err);
    store_close(st);
    /* wrong user_version (offset 60) */
    memcpy(c, b, n);
    c[63] = 7;
    spit(bad, c, n);
    st = store_open(bad, err, sizeof err);
    CHECKF(!st && strstr(err, "handpose build"), "%s", err);
    store_close(st);
    /* truncated */
    size_t cuts[] = {0, 50, 100, 4096, n / 2, n - 1};
    for (size_t i = 0; i < sizeof cuts / sizeof *cuts; i++) {
        spit(bad, b, cuts[i]);
        err[0] = 0;
        st = store_open(bad, err, sizeof err);
        CHECKF(!st && strstr(err, "handpose build"), "cut %zu: %s", cuts[i], err);
        store_close(st);
    }
    /* not SQLite at all */
    spit(bad,
         (const uint8_t *)"hello world, this is not a database at all, not even close......"
                          "......................................",
         100);
    st = store_open(bad, err, sizeof err);
    CHECKF(!st && strstr(err, "handpose build"), "%s", err);
    store_close(st);
    st = store_open("/nonexistent/x.db", err, sizeof err);
    CHECK(!st && err[0]);
    unlink(bad);
    free(c);
    free(b);
}

/* The root page of `table` in db1, and the page size. */
static int root_page(const char *table, int *page_size) {
    sqlite3 *db = NULL;
    sqlite3_stmt *q = NULL;
    int root = -1;
    REQUIRE(sqlite3_open_v2(db1, &db, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK);
    REQUIRE(sqlite3_prepare_v2(db, "SELECT rootpage FROM sqlite_master WHERE name=?", -1, &q,
                               NULL) == SQLITE_OK);
    sqlite3_bind_text(q, 1, table, -1, SQLITE_STATIC);
    if (sqlite3_step(q) == SQLITE_ROW) root = sqlite3_column_int(q, 0);
    sqlite3_finalize(q);
    REQUIRE(sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &q, NULL) == SQLITE_OK);
    REQUIRE(sqlite3_step(q) == SQLITE_ROW);
    *page_size = sqlite3_column_int(q, 0);
    sqlite3_finalize(q);
    sqlite3_close(db);
    return root;
}

/* A copy of db1 whose `table` has a damaged root page (its page type byte). */
static void damage_table(const char *table) {
    size_t n = 0;
    uint8_t *b = slurp(db1, &n);
    int ps = 0, root = root_page(table, &ps);
    REQUIRE(b && root > 1 && (size_t)root * (size_t)ps <= n);
    b[(size_t)(root - 1) * (size_t)ps] = 0xFF;
    spit(bad, b, n);
    free(b);
}

/* Lookups that meet a damaged table report a read failure: the collision table damaged used to
 * read as "no collision" (an impossible pose served), the table of missing entries as "no such
 * entry". */
static void test_damaged_tables(void) {
    char err[512] = "";
    int setting[HP_NPARTS] = {0};
    damage_table("impossible");
    store *st = store_open(bad, err, sizeof err);
    REQUIRE(st);
    err[0] = 0;
    int rc = store_pose_possible(st, setting, err, sizeof err);
    CHECKF(rc == STORE_EIO && strstr(err, "sqlite"), "damaged collisions: %d '%s'", rc, err);
    store_close(st);
    damage_table("missing");
    st = store_open(bad, err, sizeof err);
    REQUIRE(st);
    uint8_t *blob = NULL;
    size_t len = 0;
    err[0] = 0;
    rc = store_blob(st, 0, 0, 999, &blob, &len, err, sizeof err); /* no such setting */
    CHECKF(rc == STORE_EIO && !blob && strstr(err, "sqlite"), "damaged missing: %d '%s'", rc, err);
    store_close(st);
    /* the intact database answers the same questions */
    st = store_open(db1, err, sizeof err);
    REQUIRE(st);
    setting[HP_PART_THUMB] = 0, setting[HP_PART_INDEX] = 2;
    rc = store_pose_possible(st, setting, err, sizeof err);
    CHECKF(rc == 0 || rc == 1, "intact collisions: %d '%s'", rc, err);
    rc = store_blob(st, 0, 0, 999, &blob, &len, err, sizeof err);
    CHECKF(rc == STORE_ENOTFOUND && !blob, "intact missing: %d '%s'", rc, err);
    store_close(st);
    unlink(bad);
}

/* A view row that is not two orthogonal unit vectors (edited, or text where a number belongs)
 * is refused: it used to flatten the OBJ of `handpose mesh` into a plane, exit 0. */
/* bad: a copy of db1 with one SQL edit applied, opened. */
static store *edited_copy(const char *sql, char *err, size_t errlen) {
    size_t n = 0;
    uint8_t *b = slurp(db1, &n);
    REQUIRE(b);
    spit(bad, b, n);
    free(b);
    sqlite3 *db = NULL;
    REQUIRE(sqlite3_open(bad, &db) == SQLITE_OK);
    REQUIRE(sqlite3_exec(db, sql, NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    store *st = store_open(bad, err, errlen);
    REQUIRE(st);
    return st;
}

static void test_damaged_views(void) {
    static const char *const edits[] = {
        "UPDATE views SET dx = 0.5 WHERE id = 1",                  /* not a unit vector */
        "UPDATE views SET ux = dx, uy = dy, uz = dz WHERE id = 1", /* up along the direction */
        "UPDATE views SET dz = 'abc' WHERE id = 1",                /* text, read as 0 */
        "UPDATE views SET uy = NULL WHERE id = 1",
    };
    char err[512];
    double d[3], u[3];
    for (size_t i = 0; i < sizeof edits / sizeof *edits; i++) {
        store *st = edited_copy(edits[i], err, sizeof err);
        CHECK(store_view(st, 0, d, u, err, sizeof err) == 0);
        int rc = store_view(st, 1, d, u, err, sizeof err);
        CHECKF(rc == STORE_ECORRUPT && strstr(err, "view 1"), "%s: %d '%s'", edits[i], rc, err);
        store_close(st);
    }
    CHECK(store_view(NULL, 0, d, u, err, sizeof err) == STORE_EINVAL);
    unlink(bad);
}

/* Rows that are valid SQLite but not what a build writes. */
static void test_damaged_rows(void) {
    char err[512];
    hp_component *c = NULL;
    /* the palm's valid blob under the thumb's key: its checksum holds, its surfaces do not */
    store *st = edited_copy("UPDATE components SET blob = (SELECT blob FROM components WHERE "
                            "view = 0 AND part = 0 AND setting = 0) WHERE view = 0 AND part = 1 "
                            "AND setting = 0",
                            err, sizeof err);
    int rc = store_component(st, 0, 1, 0, &c, err, sizeof err);
    CHECKF(rc == STORE_ECORRUPT && !c && strstr(err, "another part"), "%d '%s'", rc, err);
    CHECK(store_component(st, 0, 0, 0, &c, err, sizeof err) == 0 && c);
    CHECK(c && store_component_of_part(c, 0) && !store_component_of_part(c, 1));
    hp_component_free(c);
    c = NULL;
    store_close(st);
    /* far beyond any blob a build writes: refused before it is copied */
    st = edited_copy("UPDATE components SET blob = zeroblob(1000000) WHERE view = 0 AND part = 2 "
                     "AND setting = 0",
                     err, sizeof err);
    uint8_t *b = (uint8_t *)"x";
    size_t n = 1;
    rc = store_blob(st, 0, 2, 0, &b, &n, err, sizeof err);
    CHECKF(rc == STORE_ECORRUPT && !b && !n && strstr(err, "1000000 bytes"), "%d '%s'", rc, err);
    rc = store_component(st, 0, 2, 0, &c, err, sizeof err);
    CHECKF(rc == STORE_ECORRUPT && !c, "%d '%s'", rc, err);
    store_close(st);
    /* a meta value that is not an integer reads as damage, not as 0 */
    st = edited_copy("UPDATE meta SET value = 'garbage' WHERE key = 'valid_combinations'", err,
                     sizeof err);
    int64_t v = -1;
    rc = store_meta_int(st, "valid_combinations", &v, err, sizeof err);
    CHECKF(rc == STORE_ECORRUPT && v == -1 && strstr(err, "valid_combinations"), "%d '%s'", rc,
           err);
    CHECK(store_meta_int(st, "entries", &v, err, sizeof err) == 0 && v > 0);
    store_close(st);
    /* `handpose stats` decodes every blob itself: the swapped blob fails it too */
    store_close(edited_copy("UPDATE components SET blob = (SELECT blob FROM components WHERE "
                            "view = 1 AND part = 0 AND setting = 0) WHERE view = 1 AND part = 3 "
                            "AND setting = 2",
                            err, sizeof err));
    char *stats[] = {"stats", "--db", bad, NULL};
    CHECK(hp_cmd_stats(3, stats) == 1);
    unlink(bad);
}

typedef struct worker {
    store_cache *cache;
    int id, errors;
} worker;

static void *work(void *arg) {
    worker *w = arg;
    char err[512];
    store *st = store_open(db1, err, sizeof err);
    if (!st) {
        w->errors++;
        return NULL;
    }
    for (int k = 0; k < 400; k++) {
        int v = (k * 7 + w->id) % NV, p = (k / 3) % HP_NPARTS, s = k % hp_hand_nsettings(p);
        const hp_component *c = NULL;
        int rc = store_cache_get(w->cache, st, v, p, s, &c, err, sizeof err);
        if (rc == STORE_ENOTFOUND) continue;
        if (rc || !c || c->nverts == 0) {
            w->errors++;
            continue;
        }
        store_cache_release(w->cache, v, p, s);
    }
    store_close(st);
    return NULL;
}

static void test_cache(void) {
    char err[512];
    store *st = store_open(db1, err, sizeof err);
    REQUIRE(st);
    store_cache *cache = store_cache_new(3);
    REQUIRE(cache);
    const hp_component *a = NULL, *b = NULL;
    CHECK(store_cache_get(cache, st, 0, 0, 0, &a, err, sizeof err) == 0 && a);
    CHECK(store_cache_get(cache, st, 0, 0, 0, &b, err, sizeof err) == 0 && b == a);
    store_cache_release(cache, 0, 0, 0);
    store_cache_release(cache, 0, 0, 0);
    uint64_t hits = 0, misses = 0;
    size_t size = 0;
    store_cache_counts(cache, &hits, &misses, &size);
    CHECK(hits == 1 && misses == 1 && size == 1);
    /* fill past capacity; a lent entry survives */
    CHECK(store_cache_get(cache, st, 1, 0, 0, &a, err, sizeof err) == 0);
    for (int s = 0; s < 5; s++) {
        const hp_component *t = NULL;
        if (store_cache_get(cache, st, 0, HP_PART_MIDDLE, s, &t, err, sizeof err) == 0)
            store_cache_release(cache, 0, HP_PART_MIDDLE, s);
    }
    store_cache_counts(cache, NULL, NULL, &size);
    CHECK(size <= 3);
    CHECK(store_cache_get(cache, st, 1, 0, 0, &b, err, sizeof err) == 0 && b == a);
    store_cache_release(cache, 1, 0, 0);
    store_cache_release(cache, 1, 0, 0);
    store_cache_free(cache);
    store_close(st);

    cache = store_cache_new(20);
    worker w[4];
    pthread_t th[4];
    for (int i = 0; i < 4; i++) {
        w[i] = (worker){cache, i, 0};
        REQUIRE(pthread_create(&th[i], NULL, work, &w[i]) == 0);
    }
    int errors = 0;
    for (int i = 0; i < 4; i++) {
        pthread_join(th[i], NULL);
        errors += w[i].errors;
    }
    CHECK(errors == 0);
    store_cache_counts(cache, &hits, &misses, &size);
    printf("cache: %llu hits, %llu misses, %zu held\n", (unsigned long long)hits,
           (unsigned long long)misses, size);
    CHECK(hits > 0 && size <= 20);
    store_cache_free(cache);
    store_cache_free(NULL);
}

int main(void) {
    snprintf(dir, sizeof dir, "%s/store_test_XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    REQUIRE(mkdtemp(dir));
    snprintf(db1, sizeof db1, "%s/a.db", dir);
    snprintf(db2, sizeof db2, "%s/b.db", dir);
    snprintf(bad, sizeof bad, "%s/bad.db", dir);
    test_build_identical();
    test_build_locked();
    test_uri_like_paths();
    test_entries();
    test_refused();
    test_damaged_tables();
    test_damaged_views();
    test_damaged_rows();
    test_cache();
    unlink(db1);
    unlink(db2);
    rmdir(dir);
    return hp_test_report("store_test_store");
}
