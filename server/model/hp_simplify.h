/*
 * hp_simplify.h - leaving out the boundary points that change nothing at the grid's resolution.
 *
 * A silhouette loop of a faceted tube runs along straight generators for long stretches: mesh
 * vertices that are collinear in space, which quantisation leaves within a grid unit of the line
 * through their neighbours (about a third of all loop points of the hand). They add segments,
 * and so events and output points, to every render, and nothing to the picture. A loop point is
 * dropped when it lies within a tolerance of the chord of the kept points around it, in x, y and
 * depth alike (Douglas-Peucker within each run between fixed points).
 *
 * Fixed points are never dropped: lexicographic turning points (so the decomposition into
 * x-monotone curves is unchanged), points with a fold, and points that repeat a neighbour's x and
 * y. The tests are exact integer arithmetic on the grid, so the result is the same on every
 * machine.
 *
 * Ownership: the caller owns every array. Errors: 0 or HP_ENOMEM.
 */
#ifndef HP_SIMPLIFY_H
#define HP_SIMPLIFY_H

#include <stddef.h>
#include <stdint.h>

#include "hp_render.h"

/*
 * The closed loop pts[0..n): writes to keep[] the indices of the points to keep, in order, and
 * their number to *nkeep. fixed[i] != 0 marks a point to keep besides the fixed points above (a
 * fold, for instance); fixed may be NULL. tol is in grid units; tol <= 0 keeps every point, and so
 * does a loop with a coordinate of magnitude 2^29 or more (the exact tests' range).
 */
int hp_simplify_loop(const hp_vertex *pts, size_t n, const uint8_t *fixed, int32_t tol,
                     uint32_t *keep, size_t *nkeep);

#endif
