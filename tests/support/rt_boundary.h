/*
 * rt_boundary.h - the labelled boundary of a render (HP_RENDER_BOUNDARY) against its polygons:
 * every edge separates two different things and has at least two points, and each surface's
 * area summed over the edges (added on an edge's left, taken away on its right) equals the area
 * of its polygons. A wrong side, a missing edge or a stray one changes some surface's area.
 *
 * Ownership: nothing is retained. Errors: 1 when everything holds, 0 at the first violation,
 * with a one-line description in the caller's buffer.
 */
#ifndef RT_BOUNDARY_H
#define RT_BOUNDARY_H

#include <stddef.h>

#include "hp_render.h"

/* res must hold both (rendered with HP_RENDER_BOUNDARY, without HP_RENDER_NO_POLYGONS). */
int rt_check_boundary(const hp_result *res, uint32_t nsurfaces, char *msg, size_t msglen);

/* 1 when two renders' boundaries are identical, edge for edge and bit for bit. */
int rt_same_boundary(const hp_result *a, const hp_result *b);

#endif
