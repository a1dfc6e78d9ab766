/*
 * hp_vptree.h - a vantage-point tree (Yianilos) over pose ids that stores structure only: the
 * ids in tree order and four distance bounds per internal node, never a feature. Features are
 * rendered while a query runs, except those of the top vantage points, which a cache of
 * configurable size keeps (the space-time balance of the index made tunable).
 *
 * Layout. A node covers ids[lo, lo + n). When n <= leaf size it is a bucket scanned directly.
 * Otherwise ids[lo] is its vantage point, the m = (n - 1) / 2 ids nearest to it follow (the
 * inside child), then the rest (the outside child); the node stores the smallest and largest
 * distance to the vantage point of each child. Internal nodes are numbered in pre-order, so a
 * node's bounds are found from its position and size alone.
 *
 * Blob (little-endian): "HPVT", u32 version, u32 n, u32 leaf, u32 ninternal, u32 feature side,
 * u32 nviews covered, u32 stride of the codes covered, then n u32 ids, then ninternal x 4 u16
 * bounds (in_min, in_max, out_min, out_max), then a u32 CRC-32 of everything before it.
 *
 * A pose whose render fails with STORE_ECORRUPT (a damaged component) is skipped: it is no
 * candidate, and a node whose vantage point it is keeps both children.
 *
 * Ownership: a hp_vptree owns its arrays and its vantage cache (hp_vptree_free, NULL-safe);
 * it borrows the hp_complib given to hp_vptree_load, which must outlive it. Searches are
 * reentrant: each call brings its own renderer; the cache is filled at load and then read-only.
 *
 * Errors: 0 or a negative STORE_E* code with a message in (err, errlen).
 */
#ifndef HP_VPTREE_H
#define HP_VPTREE_H

#include <stddef.h>
#include <stdint.h>

#include "hp_feature.h"
#include "hp_poseset.h"
#include "hp_topk.h"

#define HP_VPTREE_NAME "vptree"
#define HP_VPTREE_LEAF 8

typedef struct hp_vptree_build_opts {
    int nviews;      /* views [0, nviews) of the library; 0 = all */
    uint32_t stride; /* every stride-th valid finger combination; 0 or 1 = all */
    int threads;     /* feature rendering threads; 0 = 1 */
    uint64_t seed;   /* vantage point choice */
    void (*progress)(void *ctx, uint64_t done, uint64_t total); /* may be NULL */
    void *progress_ctx;
} hp_vptree_build_opts;

typedef struct hp_vptree_build_stats {
    uint64_t nposes, ninternal, blob_bytes;
    double render_seconds, tree_seconds;
} hp_vptree_build_stats;

/* Renders every covered pose once, builds the tree, and hands over its blob (free()). */
int hp_vptree_build(const hp_complib *lib, const hp_poseset *ps, const hp_vptree_build_opts *o,
                    uint8_t **blob, size_t *len, hp_vptree_build_stats *stats, char *err,
                    size_t errlen);

typedef struct hp_vptree hp_vptree;

/* Parses a blob (checking its CRC and every id against the library and pose set), then renders
 * the vantage features of the top nodes, breadth first, until `cache_entries` are cached. */
int hp_vptree_load(const uint8_t *blob, size_t len, const hp_complib *lib, const hp_poseset *ps,
                   size_t cache_entries, hp_vptree **out, char *err, size_t errlen);
void hp_vptree_free(hp_vptree *t);
uint32_t hp_vptree_size(const hp_vptree *t);
size_t hp_vptree_cached(const hp_vptree *t);
uint32_t hp_vptree_id(const hp_vptree *t, uint32_t i); /* the i-th id in tree order */

typedef struct hp_search_stats {
    uint32_t renders;    /* features rendered for this query */
    uint32_t cache_hits; /* features taken from the vantage cache */
    uint32_t nodes;      /* nodes visited */
    uint32_t skipped;    /* poses left out: a component of theirs is damaged */
    int exact;           /* 1 when the answer is provably the k nearest */
} hp_search_stats;

/*
 * The k nearest poses to q (k <= HP_TOPK_MAX), nearest first, in out[0 .. *nout). budget = the most
 * renders allowed (0 = unlimited, an exact search); the queue is ordered by lower bound, so a
 * budgeted search stops with the best found so far. r is the caller's renderer.
 */
int hp_vptree_search(const hp_vptree *t, hp_renderer *r, const hp_feature *q, int k,
                     uint32_t budget, hp_match *out, int *nout, hp_search_stats *stats, char *err,
                     size_t errlen);

/* Brute force over the same ids (the oracle of the tree's exact search). */
int hp_vptree_brute(const hp_vptree *t, hp_renderer *r, const hp_feature *q, int k, hp_match *out,
                    int *nout, char *err, size_t errlen);

#endif
