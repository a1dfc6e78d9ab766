/* store.c - building and reading hand.db (see store.h). */
#include "store_fail.h"
#include "store.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <sqlite3.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <signal.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hp_build.h"
#include "hp_collide.h"
#include "hp_entry.h"
#include "hp_views.h"
#include "store_pool.h"

static const char *schema =
    "PRAGMA application_id = 1213222468;" /* 0x48504e44 'HPND' */
    "PRAGMA user_version = 2;"
    "CREATE TABLE meta(key TEXT PRIMARY KEY, value) WITHOUT ROWID;"
    "CREATE TABLE views(id INTEGER PRIMARY KEY, dx REAL, dy REAL, dz REAL,"
    " ux REAL, uy REAL, uz REAL);"
    "CREATE TABLE parts(id INTEGER PRIMARY KEY, name TEXT NOT NULL, color TEXT NOT NULL);"
    "CREATE TABLE settings(part INTEGER NOT NULL, idx INTEGER NOT NULL, name TEXT NOT NULL,"
    " joints_json TEXT NOT NULL, PRIMARY KEY(part, idx)) WITHOUT ROWID;"
    "CREATE TABLE impossible(a_part INTEGER NOT NULL, a_setting INTEGER NOT NULL,"
    " b_part INTEGER NOT NULL, b_setting INTEGER NOT NULL,"
    " PRIMARY KEY(a_part, a_setting, b_part, b_setting)) WITHOUT ROWID;"
    "CREATE TABLE components(view INTEGER NOT NULL, part INTEGER NOT NULL,"
    " setting INTEGER NOT NULL, blob BLOB NOT NULL, PRIMARY KEY(view, part, setting)) WITHOUT "
    "ROWID;"
    "CREATE TABLE missing(view INTEGER NOT NULL, part INTEGER NOT NULL, setting INTEGER NOT NULL,"
    " message TEXT NOT NULL, PRIMARY KEY(view, part, setting)) WITHOUT ROWID;"
    "CREATE TABLE indexes(name TEXT PRIMARY KEY, data BLOB NOT NULL) WITHOUT ROWID;";

#if STORE_APPLICATION_ID != 1213222468 || STORE_FORMAT_VERSION != 2
#error "schema pragmas out of date"
#endif

/* ---- build ---- */

/* A failed write of the database being built: its file, SQLite's words and the system's (a full
 * disk or a file size limit say more than "disk I/O error"). */
static int build_fail(sqlite3 *db, const char *msg, char *err, size_t errlen) {
    const char *path = sqlite3_db_filename(db, "main");
    int e = sqlite3_system_errno(db);
    return store_fail(err, errlen, STORE_EIO, "sqlite: %s: %s%s%s%s", path && *path ? path : "?",
                      msg, e ? " (" : "", e ? strerror(e) : "", e ? ")" : "");
}

static int sql_exec(sqlite3 *db, const char *sql, char *err, size_t errlen) {
    char *msg = NULL;
    if (sqlite3_exec(db, sql, NULL, NULL, &msg) != SQLITE_OK) {
        int rc = build_fail(db, msg ? msg : sqlite3_errmsg(db), err, errlen);
        sqlite3_free(msg);
        return rc;
    }
    return 0;
}

static int step_done(sqlite3 *db, sqlite3_stmt *s, char *err, size_t errlen) {
    int rc = sqlite3_step(s);
    int e = rc == SQLITE_DONE ? 0 : build_fail(db, sqlite3_errmsg(db), err, errlen);
    sqlite3_reset(s);
    sqlite3_clear_bindings(s);
    return e;
}

static int meta_int(sqlite3 *db, sqlite3_stmt *s, const char *key, int64_t v, char *err,
                    size_t errlen) {
    sqlite3_bind_text(s, 1, key, -1, SQLITE_STATIC);
    sqlite3_bind_int64(s, 2, v);
    return step_done(db, s, err, errlen);
}

static int fsync_path(const char *path, int dir) {
    int fd = open(path, dir ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
    if (fd < 0) return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

/* Static tables: parts, settings, views, impossible pairs, build parameters. */
static int insert_tables(sqlite3 *db, const hp_view *views, int nviews, double radius,
                         const hp_collide_result *col, char *err, size_t errlen) {
    sqlite3_stmt *s = NULL;
    int rc = 0;
    char json[512];
#define PREP(sql)                                                                                  \
    do {                                                                                           \
        sqlite3_finalize(s);                                                                       \
        s = NULL;                                                                                  \
        if (sqlite3_prepare_v2(db, sql, -1, &s, NULL) != SQLITE_OK) {                              \
            rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(db));             \
            goto cleanup;                                                                          \
        }                                                                                          \
    } while (0)
    PREP("INSERT INTO parts VALUES(?,?,?)");
    for (int p = 0; p < HP_NPARTS; p++) {
        sqlite3_bind_int(s, 1, p);
        sqlite3_bind_text(s, 2, hp_hand_part_name(p), -1, SQLITE_STATIC);
        sqlite3_bind_text(s, 3, hp_hand_part_color(p), -1, SQLITE_STATIC);
        if ((rc = step_done(db, s, err, errlen))) goto cleanup;
    }
    PREP("INSERT INTO settings VALUES(?,?,?,?)");
    for (int p = 0; p < HP_NPARTS; p++)
        for (int i = 0; i < hp_hand_nsettings(p); i++) {
            const hp_hand_setting *hs = hp_hand_setting_get(p, i);
            size_t n = 1;
            json[0] = '{';
            for (int j = 0; j <= hs->njoints; j++) { /* the last round closes the object */
                int w = j < hs->njoints
                            ? snprintf(json + n, sizeof json - n, "%s\"%s\":%.17g", j ? "," : "",
                                       hs->joints[j].joint, hs->joints[j].deg)
                            : snprintf(json + n, sizeof json - n, "}");
                if (w < 0 || (size_t)w >= sizeof json - n) {
                    rc = store_fail(err, errlen, STORE_EINVAL,
                                    "the joints of %s setting %d do not fit %zu bytes",
                                    hp_hand_part_name(p), i, sizeof json);
                    goto cleanup;
                }
                n += (size_t)w;
            }
            sqlite3_bind_int(s, 1, p);
            sqlite3_bind_int(s, 2, i);
            sqlite3_bind_text(s, 3, hs->name ? hs->name : "", -1, SQLITE_STATIC);
            sqlite3_bind_text(s, 4, json, -1, SQLITE_TRANSIENT);
            if ((rc = step_done(db, s, err, errlen))) goto cleanup;
        }
    PREP("INSERT INTO views VALUES(?,?,?,?,?,?,?)");
    for (int v = 0; v < nviews; v++) {
        sqlite3_bind_int(s, 1, v);
        for (int k = 0; k < 3; k++) {
            sqlite3_bind_double(s, 2 + k, views[v].dir[k]);
            sqlite3_bind_double(s, 5 + k, views[v].up[k]);
        }
        if ((rc = step_done(db, s, err, errlen))) goto cleanup;
    }
    PREP("INSERT INTO impossible VALUES(?,?,?,?)");
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++) {
            const bool *m = col->incompatible[a][b];
            if (!m) continue;
            for (int ia = 0; ia < col->nsettings[a]; ia++)
                for (int ib = 0; ib < col->nsettings[b]; ib++) {
                    if (!m[ia * col->nsettings[b] + ib]) continue;
                    sqlite3_bind_int(s, 1, a);
                    sqlite3_bind_int(s, 2, ia);
                    sqlite3_bind_int(s, 3, b);
                    sqlite3_bind_int(s, 4, ib);
                    if ((rc = step_done(db, s, err, errlen))) goto cleanup;
                }
        }
    PREP("INSERT INTO meta VALUES('covering_radius_deg',?)");
    sqlite3_bind_double(s, 1, radius);
    if ((rc = step_done(db, s, err, errlen))) goto cleanup;
#undef PREP
cleanup:
    sqlite3_finalize(s);
    return rc;
}

int store_build(const char *path, int nviews, int jobs, store_progress_fn progress, void *ctx,
                store_build_stats *stats, char *err, size_t errlen) {
    return store_build_indexed(path, nviews, jobs, progress, ctx, NULL, stats, err, errlen);
}

/* Runs the hook over the committed components in `tmp` and stores its blob in `indexes`. */
static int run_index_hook(sqlite3 *db, const char *tmp, const store_index_hook *hook, char *err,
                          size_t errlen) {
    uint8_t *data = NULL;
    size_t len = 0;
    sqlite3_stmt *q = NULL;
    int rc = hook->build(hook->ctx, tmp, &data, &len, err, errlen);
    if (rc) return rc < 0 ? rc : STORE_EINVAL;
    if (len > 0x7fffffff) {
        free(data);
        return store_fail(err, errlen, STORE_EINVAL, "index %s too large", hook->name);
    }
    if (sqlite3_prepare_v2(db, "INSERT INTO indexes VALUES(?,?)", -1, &q, NULL) != SQLITE_OK) {
        free(data);
        return store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(db));
    }
    sqlite3_bind_text(q, 1, hook->name, -1, SQLITE_TRANSIENT);
    sqlite3_bind_blob(q, 2, data, (int)len, free);
    rc = step_done(db, q, err, errlen);
    sqlite3_finalize(q);
    return rc;
}

/* Inserts one view's entries (store_pool_run calls this in view order). */
typedef struct build_sink {
    sqlite3 *db;
    sqlite3_stmt *ins, *miss;
    store_build_stats *st;
    store_progress_fn progress;
    void *ctx;
} build_sink;

static int sink_view(void *ctx, int v, const store_pool_entry *e, int n, char *err, size_t errlen) {
    build_sink *b = ctx;
    int rc = 0;
    for (int i = 0; i < n && !rc; i++) {
        sqlite3_stmt *q = e[i].blob ? b->ins : b->miss;
        sqlite3_bind_int(q, 1, v);
        sqlite3_bind_int(q, 2, e[i].part);
        sqlite3_bind_int(q, 3, e[i].setting);
        if (e[i].blob) {
            sqlite3_bind_blob(q, 4, e[i].blob, (int)e[i].len, SQLITE_STATIC);
            b->st->nentries++;
            b->st->ncurves += e[i].ncurves;
            b->st->nverts += e[i].nverts;
            b->st->nfolds += e[i].nfolds;
            b->st->blob_bytes += e[i].len;
        } else {
            sqlite3_bind_text(q, 4, e[i].missing, -1, SQLITE_STATIC);
            b->st->nmissing++;
        }
        rc = step_done(b->db, q, err, errlen);
    }
    if (!rc && b->progress) b->progress(b->ctx, v + 1, b->st->nviews);
    return rc;
}

/* The suffixes of a build's temporary files after their pid: the files and the journals SQLite
 * keeps beside them (VACUUM INTO writes one next to its target). */
static const char *const tmp_suffixes[] = {".tmp", ".tmp-journal", ".tmp-wal", ".tmp-shm"};

/* The files of the build in progress in this process, for store_build_abandon: kept in fixed
 * buffers, so that a signal handler can remove them (unlink is async-signal-safe, free is not). */
#define ABANDON_MAX 9 /* two temporary files with three journals each, and the lock */
static char abandon_names[ABANDON_MAX][PATH_MAX];
static volatile sig_atomic_t abandon_count;

static void abandon_add(const char *name, const char *suffix) {
    int n = abandon_count;
    if (n < ABANDON_MAX &&
        snprintf(abandon_names[n], PATH_MAX, "%s%s", name, suffix) < (int)PATH_MAX)
        abandon_count = n + 1;
}

static void abandon_register(const char *tmp, const char *vac, const char *lock_path) {
    abandon_count = 0;
    for (size_t i = 1; i < sizeof tmp_suffixes / sizeof *tmp_suffixes; i++) {
        abandon_add(tmp, tmp_suffixes[i] + 4); /* after ".tmp" */
        abandon_add(vac, tmp_suffixes[i] + 4);
    }
    abandon_add(tmp, "");
    abandon_add(vac, "");
    abandon_add(lock_path, ""); /* last: the others are this build's while it is held */
}

void store_build_abandon(void) {
    for (int i = 0; i < abandon_count; i++) unlink(abandon_names[i]);
    abandon_count = 0;
}

static int is_tmp_suffix(const char *s) {
    for (size_t i = 0; i < sizeof tmp_suffixes / sizeof *tmp_suffixes; i++)
        if (!strcmp(s, tmp_suffixes[i])) return 1;
    return 0;
}

/* Removes name and the journals SQLite may have left beside it (name-journal, -wal, -shm). */
static void unlink_with_journals(const char *name) {
    size_t n = strlen(name);
    char *j = malloc(n + 16);
    unlink(name);
    if (!j) return;
    for (size_t i = 1; i < sizeof tmp_suffixes / sizeof *tmp_suffixes; i++) {
        snprintf(j, n + 16, "%s%s", name, tmp_suffixes[i] + 4); /* after ".tmp" */
        unlink(j);
    }
    free(j);
}

/* Removes the temporary files of earlier builds of `path`: PATH.build-PID.tmp and
 * PATH.vacuum-PID.tmp, with their journals. Under the build lock every one is stale (its builder
 * let go of the lock, so it is gone). Without it (a file system that has no locks) only those whose
 * pid is not a live process here: the best guess left, blind to other PID namespaces. */
static void remove_stale(const char *path, int locked) {
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    size_t dl = slash ? (size_t)(slash - path) : 0, bl = strlen(base);
    char *dname = slash ? strndup(path, dl ? dl : 1) : strdup(".");
    DIR *d = dname ? opendir(dname) : NULL;
    struct dirent *de;
    while (d && (de = readdir(d))) {
        const char *n = de->d_name, *rest;
        if (strncmp(n, base, bl) || n[bl] != '.') continue;
        if (!strncmp(n + bl, ".build-", 7))
            rest = n + bl + 7;
        else if (!strncmp(n + bl, ".vacuum-", 8))
            rest = n + bl + 8;
        else
            continue;
        char *end;
        long pid = strtol(rest, &end, 10);
        if (end == rest || !is_tmp_suffix(end) || pid <= 0) continue;
        if (!locked && (kill((pid_t)pid, 0) == 0 || errno != ESRCH)) continue;
        char *full = malloc(strlen(dname) + strlen(n) + 2);
        if (full) {
            sprintf(full, "%s/%s", dname, n);
            unlink(full);
            free(full);
        }
    }
    if (d) closedir(d);
    free(dname);
}

/*
 * Takes the build lock PATH.lock (flock, exclusive, not waited for) into *fd: -1 when the file
 * system has no locks. A finished builder removes the lock file while it still holds it, so a
 * lock taken on a file that is no longer at lock_path is taken again on the new one.
 */
static int lock_build(const char *path, const char *lock_path, int *fd, char *err, size_t errlen) {
    *fd = -1;
    for (int tries = 0; tries < 16; tries++) {
        int f = open(lock_path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (f < 0)
            return store_fail(err, errlen, STORE_EIO, "cannot create %s: %s", lock_path,
                              strerror(errno));
        if (flock(f, LOCK_EX | LOCK_NB)) {
            int e = errno;
            close(f);
            if (e == EWOULDBLOCK)
                return store_fail(err, errlen, STORE_EBUSY,
                                  "another build of %s is running (it holds %s)", path, lock_path);
            if (e == ENOLCK || e == EOPNOTSUPP || e == EINVAL) {
                unlink(lock_path);
                return 0;
            }
            return store_fail(err, errlen, STORE_EIO, "cannot lock %s: %s", lock_path, strerror(e));
        }
        struct stat held, now;
        if (fstat(f, &held) == 0 && stat(lock_path, &now) == 0 && held.st_dev == now.st_dev &&
            held.st_ino == now.st_ino) {
            *fd = f;
            return 0;
        }
        close(f);
    }
    return store_fail(err, errlen, STORE_EIO, "cannot lock %s: it keeps being replaced", lock_path);
}

static void unlock_build(const char *lock_path, int fd) {
    if (fd < 0) return;
    unlink(lock_path); /* before letting go: see lock_build */
    close(fd);
}

int store_build_indexed(const char *path, int nviews, int jobs, store_progress_fn progress,
                        void *ctx, const store_index_hook *hook, store_build_stats *stats,
                        char *err, size_t errlen) {
    if (!path || !*path || nviews < 4 || nviews > 10000)
        return store_fail(err, errlen, STORE_EINVAL, "need a path and 4 <= views <= 10000");
    /* A symbolic link is followed: the file it names is replaced and the link stays. */
    struct stat sb;
    char *real = NULL;
    if (lstat(path, &sb) == 0 && S_ISLNK(sb.st_mode)) {
        if (!(real = realpath(path, NULL)))
            return store_fail(err, errlen, STORE_EIO, "%s: a link to nothing: %s", path,
                              strerror(errno));
        path = real;
    }
    int exists = stat(path, &sb) == 0;
    if (exists && !S_ISREG(sb.st_mode)) { /* found now, not at the final rename */
        free(real);
        return store_fail(err, errlen, STORE_EINVAL, "%s exists and is not a file", path);
    }
    mode_t keep_mode = exists ? sb.st_mode & 0777 : 0; /* the replaced file's permission bits */
    int rc = 0;
    sqlite3 *db = NULL;
    sqlite3_stmt *ins = NULL, *miss = NULL, *meta = NULL;
    hp_view *views = NULL;
    hp_hand_meshes *hm = NULL;
    hp_collide_result col = {0};
    char *tmp = NULL, *vac = NULL, *dir = NULL, *lock_path = NULL;
    int built_meshes = 0, lock_fd = -1, owns_tmp = 0;
    store_build_stats st = {0};
    st.nviews = nviews;
    char emsg[512];

    size_t pl = strlen(path);
    tmp = malloc(pl + 64);
    vac = malloc(pl + 64);
    lock_path = malloc(pl + 8);
    dir = malloc(pl + 2);
    views = malloc((size_t)nviews * sizeof *views);
    hm = calloc(1, sizeof *hm);
    if (!tmp || !vac || !lock_path || !dir || !views || !hm) {
        rc = store_fail(err, errlen, STORE_ENOMEM, "out of memory");
        goto cleanup;
    }
    memcpy(dir, path, pl + 1);
    char *slash = strrchr(dir, '/');
    if (!slash)
        strcpy(dir, ".");
    else if (slash == dir)
        dir[1] = 0;
    else
        *slash = 0;
    /* SQLite opens a name that starts with "file:" as a URI (Debian builds it with URIs on), so
     * such a relative path is spelt from "./" where SQLite opens it */
    const char *dot = strncmp(path, "file:", 5) ? "" : "./";
    snprintf(tmp, pl + 64, "%s%s.build-%ld.tmp", dot, path, (long)getpid());
    snprintf(vac, pl + 64, "%s%s.vacuum-%ld.tmp", dot, path, (long)getpid());
    snprintf(lock_path, pl + 8, "%s.lock", path);
    if ((rc = lock_build(path, lock_path, &lock_fd, err, errlen))) goto cleanup;
    owns_tmp = 1; /* from here the temporary names are this build's */
    abandon_register(tmp, vac, lock_path);
    unlink_with_journals(tmp);
    unlink_with_journals(vac);
    remove_stale(path, lock_fd >= 0);

    double radius = 0;
    if (hp_views_generate(nviews, views, &radius)) {
        rc = store_fail(err, errlen, STORE_EINVAL, "cannot generate %d views", nviews);
        goto cleanup;
    }
    if (hp_hand_meshes_build(hm, NULL, emsg, sizeof emsg)) {
        rc = store_fail(err, errlen, STORE_EINVAL, "hand meshes: %s", emsg);
        goto cleanup;
    }
    built_meshes = 1;
    if (hp_collide_table(NULL, &col, emsg, sizeof emsg)) {
        rc = store_fail(err, errlen, STORE_EINVAL, "collision table: %s", emsg);
        goto cleanup;
    }
    st.nvalid = hp_collide_count_valid(&col);

    if (sqlite3_open_v2(tmp, &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                        NULL) != SQLITE_OK) {
        rc = store_fail(err, errlen, STORE_EIO, "cannot create %s: %s", tmp,
                        db ? sqlite3_errmsg(db) : "out of memory");
        goto cleanup;
    }
    if ((rc = sql_exec(db, "PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF; BEGIN;", err,
                       errlen)) ||
        (rc = sql_exec(db, schema, err, errlen)))
        goto cleanup;
    if (sqlite3_prepare_v2(db, "INSERT INTO components VALUES(?,?,?,?)", -1, &ins, NULL) ||
        sqlite3_prepare_v2(db, "INSERT INTO missing VALUES(?,?,?,?)", -1, &miss, NULL) ||
        sqlite3_prepare_v2(db, "INSERT INTO meta VALUES(?,?)", -1, &meta, NULL)) {
        rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(db));
        goto cleanup;
    }
    if ((rc = insert_tables(db, views, nviews, radius, &col, err, errlen))) goto cleanup;

    {
        build_sink bs = {db, ins, miss, &st, progress, ctx};
        if ((rc = store_pool_run(hm, views, nviews, jobs, sink_view, &bs, err, errlen)))
            goto cleanup;
    }
    if ((rc = meta_int(db, meta, "format", STORE_FORMAT_VERSION, err, errlen)) ||
        (rc = meta_int(db, meta, "blob_version", STORE_BLOB_VERSION, err, errlen)) ||
        (rc = meta_int(db, meta, "grid_units_per_mm_bits", 12, err, errlen)) ||
        (rc = meta_int(db, meta, "simplify_tolerance_units", HP_PRE_SIMPLIFY_TOL, err, errlen)) ||
        (rc = meta_int(db, meta, "nviews", nviews, err, errlen)) ||
        (rc = meta_int(db, meta, "entries", st.nentries, err, errlen)) ||
        (rc = meta_int(db, meta, "missing", st.nmissing, err, errlen)) ||
        (rc = meta_int(db, meta, "curves", (int64_t)st.ncurves, err, errlen)) ||
        (rc = meta_int(db, meta, "vertices", (int64_t)st.nverts, err, errlen)) ||
        (rc = meta_int(db, meta, "folds", (int64_t)st.nfolds, err, errlen)) ||
        (rc = meta_int(db, meta, "blob_bytes", (int64_t)st.blob_bytes, err, errlen)) ||
        (rc = meta_int(db, meta, "valid_combinations", st.nvalid, err, errlen)))
        goto cleanup;
    sqlite3_finalize(ins);
    sqlite3_finalize(miss);
    sqlite3_finalize(meta);
    ins = miss = meta = NULL;
    if ((rc = sql_exec(db, "COMMIT;", err, errlen))) goto cleanup;
    if (hook && hook->build && hook->name && (rc = run_index_hook(db, tmp, hook, err, errlen)))
        goto cleanup;

    /* integrity check */
    {
        sqlite3_stmt *q = NULL;
        int ok = 0;
        if (sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &q, NULL) == SQLITE_OK &&
            sqlite3_step(q) == SQLITE_ROW) {
            const unsigned char *t = sqlite3_column_text(q, 0);
            ok = t && !strcmp((const char *)t, "ok");
            if (!ok) snprintf(emsg, sizeof emsg, "%s", t ? (const char *)t : "?");
        } else {
            snprintf(emsg, sizeof emsg, "%s", sqlite3_errmsg(db));
        }
        sqlite3_finalize(q);
        if (!ok) {
            rc = store_fail(err, errlen, STORE_ECORRUPT, "integrity_check: %s", emsg);
            goto cleanup;
        }
    }
    {
        sqlite3_stmt *q = NULL;
        if (sqlite3_prepare_v2(db, "VACUUM INTO ?", -1, &q, NULL) != SQLITE_OK) {
            rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(db));
            goto cleanup;
        }
        sqlite3_bind_text(q, 1, vac, -1, SQLITE_STATIC);
        int s = sqlite3_step(q);
        sqlite3_finalize(q);
        if (s != SQLITE_DONE) {
            rc = store_fail(err, errlen, STORE_EIO, "VACUUM INTO %s: %s", vac, sqlite3_errmsg(db));
            goto cleanup;
        }
    }
    sqlite3_close(db);
    db = NULL;
    unlink(tmp);
    if (fsync_path(vac, 0)) {
        rc = store_fail(err, errlen, STORE_EIO, "fsync %s: %s", vac, strerror(errno));
        goto cleanup;
    }
    if (stat(vac, &sb) == 0) st.file_bytes = (uint64_t)sb.st_size;
    if (exists && chmod(vac, keep_mode)) {
        rc = store_fail(err, errlen, STORE_EIO, "chmod %s: %s", vac, strerror(errno));
        goto cleanup;
    }
    if (rename(vac, path)) {
        rc = store_fail(err, errlen, STORE_EIO, "rename %s -> %s: %s", vac, path, strerror(errno));
        goto cleanup;
    }
    fsync_path(dir, 1); /* best effort: some file systems refuse fsync on directories */
    if (stats) *stats = st;

cleanup:
    sqlite3_finalize(ins);
    sqlite3_finalize(miss);
    sqlite3_finalize(meta);
    if (db) sqlite3_close(db);
    if (owns_tmp) abandon_count = 0; /* removed below, or renamed into place */
    if (rc && owns_tmp) {
        unlink_with_journals(tmp);
        unlink_with_journals(vac);
    }
    unlock_build(lock_path, lock_fd);
    hp_collide_result_free(&col);
    if (built_meshes) hp_hand_meshes_free(hm);
    free(hm);
    free(views);
    free(tmp);
    free(vac);
    free(lock_path);
    free(dir);
    free(real);
    return rc;
}

/* ---- reader ---- */

struct store {
    sqlite3 *db;
    sqlite3_stmt *get, *why, *view;
    int nviews;
};

static int pragma_int(sqlite3 *db, const char *sql, int64_t *v) {
    sqlite3_stmt *q = NULL;
    int ok =
        sqlite3_prepare_v2(db, sql, -1, &q, NULL) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW;
    if (ok) *v = sqlite3_column_int64(q, 0);
    sqlite3_finalize(q);
    return ok ? 0 : -1;
}

/* Percent-encodes a path for a file: URI. An absolute path gets an empty authority, so that
 * one starting with "//" is not read as a host. */
static char *file_uri(const char *path) {
    size_t n = strlen(path);
    char *u = malloc(3 * n + 32);
    if (!u) return NULL;
    size_t k = 0;
    k += (size_t)sprintf(u, path[0] == '/' ? "file://" : "file:");
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)path[i];
        if (c == '%' || c == '?' || c == '#' || c <= ' ' || c >= 0x7F)
            k += (size_t)sprintf(u + k, "%%%02X", c);
        else
            u[k++] = (char)c;
    }
    strcpy(u + k, "?immutable=1");
    return u;
}

/* The SQLite header must be intact and the file exactly as long as it says (a truncated or
 * extended file is refused before SQLite reads it with immutable=1). */
static int check_header(const char *path, char *err, size_t errlen) {
    uint8_t h[100];
    struct stat sb;
    /* not blocking: a FIFO would wait for a writer for ever */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return store_fail(err, errlen, STORE_EIO, "%s: %s", path, strerror(errno));
    int st_ok = fstat(fd, &sb) == 0;
    if (st_ok && !S_ISREG(sb.st_mode)) {
        close(fd);
        return store_fail(err, errlen, STORE_EFORMAT,
                          "%s: not a regular file; create a database with `handpose build`", path);
    }
    size_t got = 0;
    while (got < sizeof h) {
        ssize_t n = read(fd, h + got, sizeof h - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += (size_t)n;
    }
    close(fd);
    if (got != sizeof h || memcmp(h, "SQLite format 3", 16))
        return store_fail(
            err, errlen, STORE_EFORMAT,
            "%s: not a handpose database (not SQLite); create it with `handpose build`", path);
    uint32_t psize = (uint32_t)h[16] << 8 | h[17];
    if (psize == 1) psize = 65536;
    uint32_t npages = (uint32_t)h[28] << 24 | (uint32_t)h[29] << 16 | (uint32_t)h[30] << 8 | h[31];
    uint32_t change = (uint32_t)h[24] << 24 | (uint32_t)h[25] << 16 | (uint32_t)h[26] << 8 | h[27];
    uint32_t valid = (uint32_t)h[92] << 24 | (uint32_t)h[93] << 16 | (uint32_t)h[94] << 8 | h[95];
    if (!st_ok || psize < 512 || (psize & (psize - 1)) || change != valid ||
        (uint64_t)psize * npages != (uint64_t)sb.st_size)
        return store_fail(err, errlen, STORE_ECORRUPT,
                          "%s: damaged database (%llu bytes, header says %llu); rebuild it with "
                          "`handpose build`",
                          path, (unsigned long long)(st_ok ? sb.st_size : 0),
                          (unsigned long long)psize * npages);
    return 0;
}

store *store_open(const char *path, char *err, size_t errlen) {
    store *st = NULL;
    char *uri = NULL;
    int ok = 0;
    if (!path) {
        store_fail(err, errlen, STORE_EINVAL, "open: no path");
        goto cleanup;
    }
    struct stat sb;
    if (access(path, R_OK)) {
        store_fail(err, errlen, STORE_EIO, "%s: %s (create it with `handpose build`)", path,
                   strerror(errno));
        goto cleanup;
    }
    if (!stat(path, &sb) && S_ISDIR(sb.st_mode)) {
        store_fail(err, errlen, STORE_EIO, "%s: %s", path, strerror(EISDIR));
        goto cleanup;
    }
    if (check_header(path, err, errlen)) goto cleanup;
    st = calloc(1, sizeof *st);
    uri = file_uri(path);
    if (!st || !uri) {
        store_fail(err, errlen, STORE_ENOMEM, "open: out of memory");
        goto cleanup;
    }
    if (sqlite3_open_v2(uri, &st->db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX | SQLITE_OPEN_URI,
                        NULL) != SQLITE_OK) {
        store_fail(err, errlen, STORE_EIO, "%s: %s", path,
                   st->db ? sqlite3_errmsg(st->db) : "out of memory");
        goto cleanup;
    }
    int64_t app = 0, ver = 0, nv = 0;
    if (pragma_int(st->db, "PRAGMA application_id", &app) ||
        pragma_int(st->db, "PRAGMA user_version", &ver)) {
        store_fail(err, errlen, STORE_EFORMAT,
                   "%s: not a handpose database (%s); rebuild it with `handpose build`", path,
                   sqlite3_errmsg(st->db));
        goto cleanup;
    }
    if (app != STORE_APPLICATION_ID) {
        store_fail(
            err, errlen, STORE_EFORMAT,
            "%s: not a handpose database (application_id 0x%08llx); rebuild it with `handpose "
            "build`",
            path, (unsigned long long)(uint32_t)app);
        goto cleanup;
    }
    if (ver != STORE_FORMAT_VERSION) {
        store_fail(
            err, errlen, STORE_EFORMAT,
            "%s: database format %lld, this program reads %d; rebuild it with `handpose build`",
            path, (long long)ver, STORE_FORMAT_VERSION);
        goto cleanup;
    }
    if (pragma_int(st->db, "SELECT count(*) FROM views", &nv) ||
        sqlite3_prepare_v2(st->db,
                           "SELECT blob FROM components WHERE view=? AND part=? AND setting=?", -1,
                           &st->get, NULL) != SQLITE_OK ||
        sqlite3_prepare_v2(st->db,
                           "SELECT message FROM missing WHERE view=? AND part=? AND setting=?", -1,
                           &st->why, NULL) != SQLITE_OK ||
        sqlite3_prepare_v2(st->db, "SELECT dx,dy,dz,ux,uy,uz FROM views WHERE id=?", -1, &st->view,
                           NULL) != SQLITE_OK) {
        store_fail(err, errlen, STORE_ECORRUPT,
                   "%s: damaged database (%s); rebuild it with `handpose build`", path,
                   sqlite3_errmsg(st->db));
        goto cleanup;
    }
    st->nviews = (int)nv;
    ok = 1;
cleanup:
    free(uri);
    if (!ok) {
        store_close(st);
        st = NULL;
    }
    return st;
}

void store_close(store *st) {
    if (!st) return;
    sqlite3_finalize(st->get);
    sqlite3_finalize(st->why);
    sqlite3_finalize(st->view);
    sqlite3_close(st->db);
    free(st);
}

int store_meta_int(store *st, const char *key, int64_t *value, char *err, size_t errlen) {
    sqlite3_stmt *q = NULL;
    int rc;
    if (!st || !key) return store_fail(err, errlen, STORE_EINVAL, "meta: bad argument");
    if (sqlite3_prepare_v2(st->db, "SELECT value FROM meta WHERE key=?", -1, &q, NULL) != SQLITE_OK)
        return store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC);
    int s = sqlite3_step(q);
    if (s == SQLITE_ROW && sqlite3_column_type(q, 0) == SQLITE_INTEGER) {
        *value = sqlite3_column_int64(q, 0);
        rc = 0;
    } else if (s == SQLITE_ROW) { /* text or NULL would read as 0: say it is damaged */
        rc = store_fail(err, errlen, STORE_ECORRUPT,
                        "meta: '%s' is not an integer (damaged database)", key);
    } else if (s == SQLITE_DONE) {
        rc = store_fail(err, errlen, STORE_ENOTFOUND, "meta: no key '%s'", key);
    } else {
        rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    }
    sqlite3_finalize(q);
    return rc;
}

int store_nviews(const store *st) {
    return st ? st->nviews : 0;
}

/* What the build writes (hp_views.h), to far better than 1e-9; a damaged row would flatten or
 * shear every mesh and render of its view. NaN fails every comparison. */
static int orthonormal(const double d[3], const double u[3]) {
    double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2],
           uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    double du = d[0] * u[0] + d[1] * u[1] + d[2] * u[2];
    return fabs(dd - 1) < 1e-9 && fabs(uu - 1) < 1e-9 && fabs(du) < 1e-9;
}

int store_view(store *st, int view, double dir[3], double up[3], char *err, size_t errlen) {
    if (!st || !dir || !up) return store_fail(err, errlen, STORE_EINVAL, "view: bad argument");
    sqlite3_bind_int(st->view, 1, view);
    int rc = sqlite3_step(st->view);
    if (rc == SQLITE_ROW) {
        int typed = 1;
        for (int k = 0; k < 3; k++) {
            typed &= sqlite3_column_type(st->view, k) == SQLITE_FLOAT &&
                     sqlite3_column_type(st->view, 3 + k) == SQLITE_FLOAT;
            dir[k] = sqlite3_column_double(st->view, k);
            up[k] = sqlite3_column_double(st->view, 3 + k);
        }
        rc = typed && orthonormal(dir, up)
                 ? 0
                 : store_fail(err, errlen, STORE_ECORRUPT,
                              "view %d: its direction and up vector are not two orthogonal unit "
                              "vectors (damaged database)",
                              view);
    } else if (rc == SQLITE_DONE) {
        rc = store_fail(err, errlen, STORE_ENOTFOUND, "no view %d", view);
    } else {
        rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    }
    sqlite3_reset(st->view);
    return rc;
}

int store_blob(store *st, int view, int part, int setting, uint8_t **out, size_t *len, char *err,
               size_t errlen) {
    *out = NULL;
    *len = 0;
    if (!st) return store_fail(err, errlen, STORE_EINVAL, "no store");
    sqlite3_bind_int(st->get, 1, view);
    sqlite3_bind_int(st->get, 2, part);
    sqlite3_bind_int(st->get, 3, setting);
    int rc = sqlite3_step(st->get);
    if (rc == SQLITE_ROW) {
        const void *b = sqlite3_column_blob(st->get, 0);
        int n = sqlite3_column_bytes(st->get, 0);
        uint8_t *copy = (size_t)n > STORE_BLOB_MAX ? NULL : malloc(n > 0 ? (size_t)n : 1);
        if ((size_t)n > STORE_BLOB_MAX) { /* no copy of what no decode accepts */
            rc = store_fail(err, errlen, STORE_ECORRUPT,
                            "view %d part %d setting %d: blob of %d bytes, more than %u (damaged "
                            "database)",
                            view, part, setting, n, STORE_BLOB_MAX);
        } else if (!copy) {
            rc = store_fail(err, errlen, STORE_ENOMEM, "out of memory");
        } else {
            if (n > 0) memcpy(copy, b, (size_t)n);
            *out = copy;
            *len = (size_t)n;
            rc = 0;
        }
    } else if (rc == SQLITE_DONE) {
        const char *pn = hp_hand_part_name(part);
        sqlite3_bind_int(st->why, 1, view);
        sqlite3_bind_int(st->why, 2, part);
        sqlite3_bind_int(st->why, 3, setting);
        int s = sqlite3_step(st->why);
        const char *reason = s == SQLITE_ROW ? (const char *)sqlite3_column_text(st->why, 0) : NULL;
        if (s == SQLITE_ROW)
            rc = store_fail(err, errlen, STORE_ENOTFOUND,
                            "view %d %s setting %d: not preprocessed: %s", view, pn ? pn : "?",
                            setting, reason ? reason : "(no reason recorded)");
        else if (s == SQLITE_DONE)
            rc = store_fail(err, errlen, STORE_ENOTFOUND,
                            "view %d part %d setting %d: no such entry", view, part, setting);
        else /* a damaged table is not a missing entry */
            rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
        sqlite3_reset(st->why);
    } else {
        rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    }
    sqlite3_reset(st->get);
    return rc;
}

int store_entry_missing(store *st, int view, int part, int setting, char *err, size_t errlen) {
    if (!st) return store_fail(err, errlen, STORE_EINVAL, "no store");
    sqlite3_bind_int(st->why, 1, view);
    sqlite3_bind_int(st->why, 2, part);
    sqlite3_bind_int(st->why, 3, setting);
    int s = sqlite3_step(st->why), rc = s == SQLITE_ROW ? 1 : 0;
    if (s != SQLITE_ROW && s != SQLITE_DONE)
        rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    sqlite3_reset(st->why);
    return rc;
}

int store_component_of_part(const hp_component *k, int part) {
    for (uint32_t i = 0; i < k->ncurves; i++) {
        int32_t a = k->curves[i].above, b = k->curves[i].below;
        if ((a != HP_NONE && a != part) || (b != HP_NONE && b != part)) return 0;
    }
    return 1;
}

int store_component(store *st, int view, int part, int setting, hp_component **out, char *err,
                    size_t errlen) {
    *out = NULL;
    uint8_t *b = NULL;
    size_t n = 0;
    int rc = store_blob(st, view, part, setting, &b, &n, err, errlen);
    if (rc) return rc;
    char em[256];
    rc = store_blob_decode_checked(b, n, hp_hand_part_name(part), HP_NPARTS, out, em, sizeof em);
    if (rc) store_fail(err, errlen, rc, "view %d setting %d: %s", view, setting, em);
    free(b);
    if (!rc && !store_component_of_part(*out, part)) {
        hp_component_free(*out);
        *out = NULL;
        rc = store_fail(err, errlen, STORE_ECORRUPT,
                        "view %d %s setting %d: the blob bounds another part's surface (a blob "
                        "stored under the wrong key: damaged database)",
                        view, hp_hand_part_name(part), setting);
    }
    return rc;
}

/* ---- cache ---- */

typedef struct centry {
    int view, part, setting;
    hp_component *comp;
    int refs;
    struct centry *prev, *next; /* LRU list, most recent first */
    struct centry *hnext;       /* hash chain */
} centry;

struct store_cache {
    pthread_mutex_t mu;
    size_t capacity, size, nbuckets;
    centry **buckets;
    centry *head, *tail;
    uint64_t hits, misses;
};

static size_t chash(const store_cache *c, int v, int p, int s) {
    uint64_t h = ((uint64_t)(uint32_t)v * 0x9E3779B97F4A7C15ull) ^ ((uint64_t)(uint32_t)p << 40) ^
                 ((uint64_t)(uint32_t)s * 0xC2B2AE3D27D4EB4Full);
    h ^= h >> 29;
    return (size_t)(h & (c->nbuckets - 1));
}

store_cache *store_cache_new(size_t capacity) {
    if (capacity == 0 || capacity > ((size_t)1 << 28)) return NULL;
    store_cache *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->capacity = capacity;
    c->nbuckets = 16;
    while (c->nbuckets < 2 * capacity) c->nbuckets *= 2;
    c->buckets = calloc(c->nbuckets, sizeof *c->buckets);
    if (!c->buckets || pthread_mutex_init(&c->mu, NULL)) {
        free(c->buckets);
        free(c);
        return NULL;
    }
    return c;
}

static void lru_unlink(store_cache *c, centry *e) {
    if (e->prev)
        e->prev->next = e->next;
    else
        c->head = e->next;
    if (e->next)
        e->next->prev = e->prev;
    else
        c->tail = e->prev;
    e->prev = e->next = NULL;
}

static void lru_front(store_cache *c, centry *e) {
    e->next = c->head;
    e->prev = NULL;
    if (c->head) c->head->prev = e;
    c->head = e;
    if (!c->tail) c->tail = e;
}

static void hash_remove(store_cache *c, centry *e) {
    centry **pp = &c->buckets[chash(c, e->view, e->part, e->setting)];
    while (*pp && *pp != e) pp = &(*pp)->hnext;
    if (*pp) *pp = e->hnext;
}

/* Evicts unreferenced least-recently-used entries while over capacity. */
static void evict(store_cache *c) {
    centry *e = c->tail;
    while (c->size > c->capacity && e) {
        centry *prev = e->prev;
        if (e->refs == 0) {
            lru_unlink(c, e);
            hash_remove(c, e);
            hp_component_free(e->comp);
            free(e);
            c->size--;
        }
        e = prev;
    }
}

void store_cache_free(store_cache *c) {
    if (!c) return;
    for (centry *e = c->head, *n; e; e = n) {
        n = e->next;
        hp_component_free(e->comp);
        free(e);
    }
    pthread_mutex_destroy(&c->mu);
    free(c->buckets);
    free(c);
}

int store_cache_get(store_cache *c, store *st, int view, int part, int setting,
                    const hp_component **out, char *err, size_t errlen) {
    *out = NULL;
    if (!c) return store_fail(err, errlen, STORE_EINVAL, "no cache");
    pthread_mutex_lock(&c->mu);
    for (centry *e = c->buckets[chash(c, view, part, setting)]; e; e = e->hnext)
        if (e->view == view && e->part == part && e->setting == setting) {
            e->refs++;
            c->hits++;
            lru_unlink(c, e);
            lru_front(c, e);
            *out = e->comp;
            pthread_mutex_unlock(&c->mu);
            return 0;
        }
    c->misses++;
    pthread_mutex_unlock(&c->mu);

    /* decode outside the lock */
    hp_component *comp = NULL;
    int rc = store_component(st, view, part, setting, &comp, err, errlen);
    if (rc) return rc;
    centry *ne = calloc(1, sizeof *ne);
    if (!ne) {
        hp_component_free(comp);
        return store_fail(err, errlen, STORE_ENOMEM, "out of memory");
    }
    pthread_mutex_lock(&c->mu);
    /* another thread may have inserted it meanwhile: use theirs */
    for (centry *e = c->buckets[chash(c, view, part, setting)]; e; e = e->hnext)
        if (e->view == view && e->part == part && e->setting == setting) {
            e->refs++;
            lru_unlink(c, e);
            lru_front(c, e);
            *out = e->comp;
            pthread_mutex_unlock(&c->mu);
            hp_component_free(comp);
            free(ne);
            return 0;
        }
    *ne = (centry){view, part, setting, comp, 1, NULL, NULL, NULL};
    size_t h = chash(c, view, part, setting);
    ne->hnext = c->buckets[h];
    c->buckets[h] = ne;
    lru_front(c, ne);
    c->size++;
    evict(c);
    *out = comp;
    pthread_mutex_unlock(&c->mu);
    return 0;
}

void store_cache_release(store_cache *c, int view, int part, int setting) {
    if (!c) return;
    pthread_mutex_lock(&c->mu);
    for (centry *e = c->buckets[chash(c, view, part, setting)]; e; e = e->hnext)
        if (e->view == view && e->part == part && e->setting == setting) {
            if (e->refs > 0) e->refs--;
            break;
        }
    evict(c);
    pthread_mutex_unlock(&c->mu);
}

void store_cache_counts(store_cache *c, uint64_t *hits, uint64_t *misses, size_t *size) {
    if (!c) return;
    pthread_mutex_lock(&c->mu);
    if (hits) *hits = c->hits;
    if (misses) *misses = c->misses;
    if (size) *size = c->size;
    pthread_mutex_unlock(&c->mu);
}

int store_pose_possible(store *st, const int setting[HP_NPARTS], char *why, size_t whylen) {
    sqlite3_stmt *q = NULL;
    if (!st) return store_fail(why, whylen, STORE_EINVAL, "pose: bad argument");
    if (sqlite3_prepare_v2(st->db,
                           "SELECT 1 FROM impossible WHERE a_part=? AND a_setting=? AND b_part=? "
                           "AND b_setting=?",
                           -1, &q, NULL) != SQLITE_OK)
        return store_fail(why, whylen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    int possible = 1;
    size_t used = 0;
    if (why && whylen) why[0] = 0;
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++) {
            sqlite3_reset(q);
            sqlite3_bind_int(q, 1, a);
            sqlite3_bind_int(q, 2, setting[a]);
            sqlite3_bind_int(q, 3, b);
            sqlite3_bind_int(q, 4, setting[b]);
            int s = sqlite3_step(q);
            if (s == SQLITE_DONE) continue;
            if (s != SQLITE_ROW) { /* a damaged table must not read as "no collision" */
                int rc = store_fail(why, whylen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
                sqlite3_finalize(q);
                return rc;
            }
            possible = 0; /* name every colliding pair: "index-middle, thumb-index" */
            if (why && used < whylen)
                used += (size_t)snprintf(why + used, whylen - used, "%s%s-%s", used ? ", " : "",
                                         hp_hand_part_name(a), hp_hand_part_name(b));
        }
    sqlite3_finalize(q);
    return possible;
}

int store_index(store *st, const char *name, uint8_t **out, size_t *len, char *err, size_t errlen) {
    sqlite3_stmt *q = NULL;
    if (!st || !name || !out || !len)
        return store_fail(err, errlen, STORE_EINVAL, "index: bad argument");
    *out = NULL, *len = 0;
    if (sqlite3_prepare_v2(st->db, "SELECT data FROM indexes WHERE name=?", -1, &q, NULL) !=
        SQLITE_OK)
        return store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    sqlite3_bind_text(q, 1, name, -1, SQLITE_STATIC);
    int rc = 0, s = sqlite3_step(q);
    if (s == SQLITE_ROW) {
        int n = sqlite3_column_bytes(q, 0);
        const void *d = sqlite3_column_blob(q, 0);
        *out = malloc(n > 0 ? (size_t)n : 1);
        if (!*out)
            rc = store_fail(err, errlen, STORE_ENOMEM, "index %s: out of memory", name);
        else {
            if (n > 0) memcpy(*out, d, (size_t)n);
            *len = (size_t)n;
        }
    } else if (s == SQLITE_DONE)
        rc = store_fail(err, errlen, STORE_ENOTFOUND,
                        "the database has no %s index; rebuild it with `handpose build`", name);
    else
        rc = store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    sqlite3_finalize(q);
    return rc;
}

int store_impossible_pairs(store *st,
                           void (*fn)(void *ctx, int a_part, int a_setting, int b_part,
                                      int b_setting),
                           void *ctx, char *err, size_t errlen) {
    sqlite3_stmt *q = NULL;
    if (!st || !fn) return store_fail(err, errlen, STORE_EINVAL, "impossible: bad argument");
    if (sqlite3_prepare_v2(st->db, "SELECT a_part, a_setting, b_part, b_setting FROM impossible",
                           -1, &q, NULL) != SQLITE_OK)
        return store_fail(err, errlen, STORE_EIO, "sqlite: %s", sqlite3_errmsg(st->db));
    int s;
    while ((s = sqlite3_step(q)) == SQLITE_ROW)
        fn(ctx, sqlite3_column_int(q, 0), sqlite3_column_int(q, 1), sqlite3_column_int(q, 2),
           sqlite3_column_int(q, 3));
    sqlite3_finalize(q);
    if (s != SQLITE_DONE)
        return store_fail(err, errlen, STORE_EIO, "sqlite: impossible: %s", sqlite3_errmsg(st->db));
    return 0;
}
