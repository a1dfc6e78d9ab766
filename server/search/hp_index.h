/*
 * hp_index.h - the vantage-point tree as a store build hook: `handpose build` passes
 * hp_index_hook() to store_build_indexed, which calls it over the finished components.
 *
 * Ownership: the context is caller-owned and outlives the build; it receives the stats.
 * Errors: the hook returns 0 or a negative STORE_E* code with a message.
 */
#ifndef HP_INDEX_H
#define HP_INDEX_H

#include "hp_vptree.h"
#include "store.h"

typedef struct hp_index_ctx {
    hp_vptree_build_opts opts; /* nviews 0 = every view of the database */
    hp_vptree_build_stats stats;
} hp_index_ctx;

/* A hook named HP_VPTREE_NAME over ctx. */
store_index_hook hp_index_hook(hp_index_ctx *ctx);

#endif
