/*
 * store.h - the SQLite component database (hand.db): building it atomically, reading it, and a
 * decoded-component cache shared by threads.
 *
 * File: SQLite, PRAGMA application_id = STORE_APPLICATION_ID ('HPND'), user_version =
 * STORE_FORMAT_VERSION. Tables:
 *   meta(key TEXT PRIMARY KEY, value)             build parameters and totals (no timestamps)
 *   views(id INTEGER PRIMARY KEY, dx,dy,dz, ux,uy,uz)   direction toward the viewer, up vector
 *   parts(id INTEGER PRIMARY KEY, name, color)
 *   settings(part, idx, name, joints_json)        PRIMARY KEY(part, idx)
 *   impossible(a_part, a_setting, b_part, b_setting)    pairs of finger settings that touch
 *   components(view, part, setting, blob)         PRIMARY KEY(view, part, setting) WITHOUT ROWID;
 *                                                 blob = store_blob_encode (blob.h)
 *   missing(view, part, setting, message)         entries that failed to preprocess
 *   indexes(name TEXT PRIMARY KEY, data)          search indexes built over the components
 *                                                 (the vantage-point tree: structure only)
 *
 * Ownership: store_open returns a handle owning one read-only SQLite connection and its prepared
 * statements; one handle per thread (SQLite connections are opened NOMUTEX). store_close(NULL) is
 * safe. store_component hands over a new component (hp_component_free). A store_cache owns the
 * components it decoded; store_cache_get lends one out until store_cache_release with the same key,
 * and lent components are never evicted. store_cache_free(NULL) is safe.
 *
 * Errors: 0 or a negative STORE_E* code (blob.h) with a one-line message in (err, errlen); err
 * may be NULL.
 */
#ifndef STORE_STORE_H
#define STORE_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "blob.h"
#include "hp_hand.h"

#define STORE_APPLICATION_ID 0x48504e44 /* 'HPND' */
#define STORE_FORMAT_VERSION 2

/* Progress: called after each view with (done, total) views. */
typedef void (*store_progress_fn)(void *ctx, int done, int total);

typedef struct store_build_stats {
    int nviews;
    uint32_t nentries; /* components stored */
    uint32_t nmissing; /* entries recorded in `missing` */
    uint64_t ncurves, nverts, nfolds;
    uint64_t blob_bytes; /* sum of blob sizes */
    uint64_t file_bytes; /* size of the finished database */
    uint32_t nvalid;     /* valid finger combinations (hp_collide_count_valid) */
} store_build_stats;

/*
 * Builds the database at `path`: nviews views (hp_views_generate), every part's entries in every
 * view, the collision table. Builds into a temporary file in path's folder, checks it (PRAGMA
 * integrity_check), VACUUM INTO a second temporary file, fsyncs it and renames it over `path`,
 * then fsyncs the folder: a build that stops midway leaves the previous file (or none). Identical
 * parameters give a byte-identical file. Views are preprocessed on `jobs`
 * threads and stored in view order, so the file does not depend on `jobs`. A build holds the
 * lock file PATH.lock (flock) from start to end and removes it when done; a second build of the
 * same path meanwhile, from any process, container or thread, fails at once with STORE_EBUSY.
 * Holding the lock, it first removes the temporary files an earlier, killed build left (they
 * are judged by the lock, not by process ids, which other PID namespaces reuse). progress and
 * stats may be NULL.
 */
int store_build(const char *path, int nviews, int jobs, store_progress_fn progress, void *ctx,
                store_build_stats *stats, char *err, size_t errlen);

typedef struct store store;

/* An index built after the components: `build` reads the committed components at db_path (open
 * it with store_open) and hands over a malloc'd blob that is stored as indexes(name). Any
 * nonzero return fails the whole build, leaving no database behind. */
typedef struct store_index_hook {
    const char *name;
    int (*build)(void *ctx, const char *db_path, uint8_t **data, size_t *len, char *err,
                 size_t errlen);
    void *ctx;
} store_index_hook;

/* Removes the temporary files and the lock of the build running in this process, if any, and
 * forgets them: async-signal-safe, for a handler of SIGINT or SIGTERM that then ends the process
 * (the build's own cleanup does not run then). An earlier database at the path is untouched. */
void store_build_abandon(void);

/* store_build, then the hook (may be NULL) before the database is checked and renamed. */
int store_build_indexed(const char *path, int nviews, int jobs, store_progress_fn progress,
                        void *ctx, const store_index_hook *hook, store_build_stats *stats,
                        char *err, size_t errlen);

/* The blob of index `name` (malloc'd, free()); STORE_ENOTFOUND when the database has none. */
int store_index(store *st, const char *name, uint8_t **out, size_t *len, char *err, size_t errlen);

/* Calls fn for every impossible pair of finger settings (a_part < b_part). */
int store_impossible_pairs(store *st,
                           void (*fn)(void *ctx, int a_part, int a_setting, int b_part,
                                      int b_setting),
                           void *ctx, char *err, size_t errlen);

/* Opens file:PATH?immutable=1 read-only and checks application_id and user_version. NULL on
 * failure with the message in err. */
store *store_open(const char *path, char *err, size_t errlen);
void store_close(store *st);

int store_nviews(const store *st);
/* The view's direction toward the viewer and up vector (3 doubles each); 0, STORE_ENOTFOUND,
 * or STORE_ECORRUPT when the row is not two orthogonal unit vectors. */
int store_view(store *st, int view, double dir[3], double up[3], char *err, size_t errlen);

/* Fetches and decodes one entry; the component is named by its part ("palm", "thumb", ...) as
 * the preprocessing names it, so depth ties render the same.
 * STORE_ENOTFOUND when there is no such entry (the message carries the `missing` reason). */
int store_component(store *st, int view, int part, int setting, hp_component **out, char *err,
                    size_t errlen);

/* 1 if every curve of k bounds part's surface or none, else 0. A blob's checksum covers its
 * bytes, not its key: a valid blob stored under another part's key would decode and render that
 * other part, which store_component and `handpose stats` refuse as damage. */
int store_component_of_part(const hp_component *k, int part);

/* 1 if the build recorded the entry in `missing` (it could not be preprocessed), 0 if not (an
 * entry neither stored nor recorded is a damaged database), or a negative code. */
int store_entry_missing(store *st, int view, int part, int setting, char *err, size_t errlen);

/* An integer from the meta table (entries, missing, vertices, valid_combinations, ...). */
int store_meta_int(store *st, const char *key, int64_t *value, char *err, size_t errlen);

/* Raw blob of an entry (malloc'd copy, free()). */
int store_blob(store *st, int view, int part, int setting, uint8_t **out, size_t *len, char *err,
               size_t errlen);

/* ---- the decoded-component cache (thread-safe, mutex-protected, LRU) ---- */

/* 1 if the finger settings (setting[1..5]; setting[0], the palm, ignored) can be combined, 0 if
 * some fingers collide (named in `why`, e.g. "index-middle"), or a negative code. */
int store_pose_possible(store *st, const int setting[HP_NPARTS], char *why, size_t whylen);

typedef struct store_cache store_cache;

store_cache *store_cache_new(size_t capacity); /* NULL when out of memory or capacity 0 */
void store_cache_free(store_cache *c);         /* every lent component must be released */

/* Looks (view, part, setting) up, decoding it through `st` (the calling thread's handle) on a
 * miss. On success *out is lent to the caller until store_cache_release. */
int store_cache_get(store_cache *c, store *st, int view, int part, int setting,
                    const hp_component **out, char *err, size_t errlen);
void store_cache_release(store_cache *c, int view, int part, int setting);
void store_cache_counts(store_cache *c, uint64_t *hits, uint64_t *misses, size_t *size);

#endif
