/*
 * hp_build.h - turning boundary loops into a renderer component (the paper's preprocessing
 * step 4: decomposition into lexicographically sorted x-monotone curves with side annotations).
 *
 * Ownership: an hp_builder owns what it has been given (copied); hp_builder_finish hands the
 * caller a newly allocated hp_component (one block: name, curves, vertices, folds) that the
 * caller frees with hp_component_free. hp_builder_free(NULL) and hp_component_free(NULL) are
 * safe.
 *
 * Errors: 0 or a negative HP_E* code, with a message in the caller's buffer.
 */
#ifndef HP_BUILD_H
#define HP_BUILD_H

#include "hp_render.h"

typedef struct hp_builder hp_builder;

hp_builder *hp_builder_new(const char *name);
void hp_builder_free(hp_builder *b);

/*
 * Adds a boundary given as a walk of grid points: `left`/`right` are the surfaces on each side
 * when walking the points in order in the x-y plane (y up), HP_NONE for none. Consecutive
 * repeated points (equal x and y) are dropped. A closed boundary closes from the last point back
 * to the first. qi_step, if not NULL, has one entry per input point: the change of QI along the
 * walk at that point (a fold of the sheet, +1: the boundary leaving the point runs under the
 * component's own sheet, -1: the one arriving there did). Returns HP_EINVAL for fewer than two
 * distinct points (three for a closed boundary), off-grid coordinates, no surface, equal
 * surfaces on both sides, or a qi_step on a two-sided boundary.
 */
int hp_builder_boundary(hp_builder *b, const hp_vertex *pts, size_t n, int closed, int32_t left,
                        int32_t right, const int8_t *qi_step, char *err, size_t errlen);

/*
 * As hp_builder_boundary, with the folds given as absolute covers: cover_in[i] (cover_out[i]) is
 * the number of layers of the component's own sheet at point i that cover the walk's segment
 * arriving at (leaving) point i on its surface side. Either array may be NULL.
 */
int hp_builder_boundary_covers(hp_builder *b, const hp_vertex *pts, size_t n, int closed,
                               int32_t left, int32_t right, const int8_t *cover_in,
                               const int8_t *cover_out, char *err, size_t errlen);

/* Adds an auxiliary polyline (no surface). */
int hp_builder_aux(hp_builder *b, const hp_vertex *pts, size_t n, char *err, size_t errlen);

/* An auxiliary polyline with covers, as in hp_builder_boundary_covers: where it passes through a
 * front-facing sheet at point i, the segment behind the sheet is covered by it. */
int hp_builder_aux_covers(hp_builder *b, const hp_vertex *pts, size_t n, const int8_t *cover_in,
                          const int8_t *cover_out, char *err, size_t errlen);

/*
 * Sorts the curves by first vertex (ties broken by the whole curve, so the result does not
 * depend on the order boundaries were added), checks that the component's own curves cross only
 * at shared vertices (then it is marked HP_COMP_PRESPLIT) and hands over the component.
 */
int hp_builder_finish(hp_builder *b, hp_component **out, char *err, size_t errlen);

void hp_component_free(hp_component *c);

/* 1 when the component's boundary curves cross only at shared points (then it may carry
 * HP_COMP_PRESPLIT and the sweep skips tests between them; auxiliary curves are always tested),
 * 0 otherwise: also when a curve leaves the grid or is not x-monotone; HP_ENOMEM when out of
 * memory. Any component may be asked; decoders must not take the flag on trust. */
int hp_component_presplit(const hp_component *k);

/* Calls fn for every two segments of different boundary curves of k whose bounding boxes meet
 * (each pair once, the one with the smaller x first; pairs whose x ranges alone overlap may be
 * called too, unless there are more than 16 per segment) until it returns non-zero, and returns
 * that (0 after all pairs; HP_ENOMEM if out of memory). The curves must be x-monotone: segments
 * of one curve meet only at their shared ends, so they are not paired. The order of the pairs is
 * unspecified. Time O(m log m + pairs called) for m segments. */
typedef int hp_segment_pair_fn(void *ctx, uint32_t curve_a, uint32_t seg_a, uint32_t curve_b,
                               uint32_t seg_b);
int hp_component_segment_pairs(const hp_component *k, hp_segment_pair_fn *fn, void *ctx);

/*
 * Component k with its boundary curves split where they meet each other (split.c), so that it
 * is presplit: each crossing becomes a vertex of both curves at the nearest grid point, each
 * with its own curve's depth there, and an end of one curve inside another becomes a vertex of
 * that one (a component with nothing to split comes back as a copy carrying HP_COMP_PRESPLIT).
 * *out is NULL when k carries HP_COMP_PRESPLIT already or when the split cannot make it so
 * (collinear overlaps; a nearest grid point outside a steep segment's range, where a vertex
 * would turn the curve back; the rounding making new meetings pass after pass); else a new
 * component the caller frees. The rounding moves a curve by at most about a grid unit at a
 * crossing, so the caller should check that the result still renders. 0 or HP_ENOMEM.
 */
int hp_component_split(const hp_component *k, hp_component **out);

/* Number of boundary (non-aux) curves and of vertices of the builder so far, for statistics. */
size_t hp_builder_ncurves(const hp_builder *b);

#endif
