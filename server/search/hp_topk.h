/*
 * hp_topk.h - the k best matches seen so far (a bounded max-heap ordered by distance, then id,
 * so that ties resolve the same way in every search). Caller-owned, no allocation.
 */
#ifndef HP_TOPK_H
#define HP_TOPK_H

#include <stdint.h>

#include "hp_feature.h"

#define HP_TOPK_MAX 64

/* A candidate: a pose id, its distance to the query, and the frame of its render. */
typedef struct hp_match {
    uint32_t id;
    uint32_t distance;
    hp_feature_frame frame;
} hp_match;

typedef struct hp_topk {
    hp_match h[HP_TOPK_MAX];
    int k, n;
} hp_topk;

void hp_topk_init(hp_topk *t, int k); /* 1 <= k <= HP_TOPK_MAX */
void hp_topk_offer(hp_topk *t, const hp_match *m);
/* The distance a match must beat to enter: the worst kept once full, else UINT32_MAX. */
uint32_t hp_topk_tau(const hp_topk *t);
/* Sorts the kept matches nearest first into out (up to k); returns how many. */
int hp_topk_sorted(hp_topk *t, hp_match *out);

#endif
