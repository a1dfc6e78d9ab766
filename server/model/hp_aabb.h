/*
 * hp_aabb.h - a bounding-volume hierarchy over the triangles of one mesh, and a dual traversal
 * that reports every pair of triangles whose boxes come within a margin.
 *
 * Ownership: an hp_aabb owns its node and order arrays; it refers to the mesh only while being
 * built (boxes are copied), so the mesh may be freed afterwards. hp_aabb_free(NULL) is safe.
 *
 * Errors: hp_aabb_build returns 0, -1 (empty mesh / bad argument) or -2 (out of memory) with a
 * message in (err, errlen).
 */
#ifndef HP_AABB_H
#define HP_AABB_H

#include <stddef.h>
#include <stdint.h>

#include "hp_mesh.h"

typedef struct hp_aabb_node {
    double lo[3], hi[3];
    uint32_t first; /* leaf: first index into order; inner: index of the left child */
    uint32_t count; /* leaf: number of triangles (> 0); inner: 0 */
    uint32_t right; /* inner: index of the right child */
} hp_aabb_node;

typedef struct hp_aabb {
    hp_aabb_node *nodes; /* nodes[0] is the root */
    uint32_t *order;     /* triangle indices, leaves own contiguous runs */
    uint32_t nnodes, ntri;
} hp_aabb;

int hp_aabb_build(hp_aabb *t, const hp_mesh *m, char *err, size_t errlen);
void hp_aabb_free(hp_aabb *t);

/* Called per candidate pair; a non-zero return stops the traversal and is passed back. */
typedef int (*hp_aabb_pair_fn)(void *ctx, uint32_t ta, uint32_t tb);

/*
 * Calls fn for every triangle pair (ta from a, tb from b) whose boxes are within `margin`
 * (per axis). When a == b each unordered pair of distinct triangles is reported once, ta < tb.
 * Returns 0, or the first non-zero value fn returned.
 */
int hp_aabb_pairs(const hp_aabb *a, const hp_aabb *b, double margin, hp_aabb_pair_fn fn, void *ctx);

#endif
