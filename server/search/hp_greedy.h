/*
 * hp_greedy.h - a search that needs no global index: views first, then each finger in turn.
 *
 * Stage 1 renders every view of the library with a few reference hands (open, half closed,
 * fist; each the nearest valid combination), or, when the budget is under twice that, as many as
 * half the budget allows, taking the views in a stride that spreads them over the library. Stage
 * 2 descends from those starts, nearest first, until the budget is spent: for each
 * finger in turn (index, middle, ring, pinky, thumb) it tries every setting that keeps the
 * combination valid and keeps the best, and repeats until a round improves nothing. With no
 * budget it descends from every start.
 * Every pose rendered competes for the k best. Deterministic for a given query.
 *
 * Ownership: nothing is kept between calls; the caller brings the renderer.
 * Errors: 0 or a negative STORE_E* code with a message in (err, errlen).
 */
#ifndef HP_GREEDY_H
#define HP_GREEDY_H

#include "hp_poseset.h"
#include "hp_topk.h"
#include "hp_vptree.h"

int hp_greedy_search(const hp_complib *lib, const hp_poseset *ps, hp_renderer *r,
                     const hp_feature *q, int k, uint32_t budget, hp_match *out, int *nout,
                     hp_search_stats *stats, char *err, size_t errlen);

#endif
