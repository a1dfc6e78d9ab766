/*
 * store_pool.h - the build's per-view preprocessing on several threads, handed to one consumer
 * in view order so that the database comes out byte-identical for any number of jobs. Internal
 * to store/.
 *
 * Workers share the read-only hand meshes and views; each preprocesses whole views (the palm,
 * then every finger setting linked to that palm) into encoded blobs. At most a few views run
 * ahead of the consumer, which bounds the memory held in finished views.
 *
 * Ownership: the entries passed to the sink, their blobs and messages belong to the pool and are
 * freed when the sink returns. Errors: 0, or the first negative code in view order (a failing
 * encode, or the sink's own code) with its message in (err, errlen); the remaining workers stop.
 */
#ifndef STORE_POOL_H
#define STORE_POOL_H

#include <stddef.h>
#include <stdint.h>

#include "hp_entry.h"
#include "hp_views.h"

typedef struct store_pool_entry {
    int part, setting;
    uint8_t *blob; /* NULL when the entry failed to preprocess: then `missing` says why */
    size_t len;
    char *missing;
    uint32_t ncurves, nverts, nfolds;
} store_pool_entry;

/* Called on the calling thread for views 0, 1, ... in order. */
typedef int (*store_pool_sink)(void *ctx, int view, const store_pool_entry *entries, int n,
                               char *err, size_t errlen);

int store_pool_run(const hp_hand_meshes *hm, const hp_view *views, int nviews, int jobs,
                   store_pool_sink sink, void *ctx, char *err, size_t errlen);

#endif
