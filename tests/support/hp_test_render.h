/*
 * hp_test_render.h - comparisons of renderer results for tests (header only).
 */
#ifndef HP_TEST_RENDER_H
#define HP_TEST_RENDER_H

#include <string.h>

#include "hp_render.h"

/* Whether two results hold the same polygons, rings and points, bit for bit. */
static inline int hp_test_same_result(const hp_result *a, const hp_result *b) {
    if (a->npolygons != b->npolygons || a->nrings != b->nrings || a->npoints != b->npoints)
        return 0;
    /* an empty result may hold NULL arrays, which memcmp must not be given */
    return (!a->npolygons ||
            !memcmp(a->polygons, b->polygons, a->npolygons * sizeof *a->polygons)) &&
           (!a->nrings || !memcmp(a->rings, b->rings, a->nrings * sizeof *a->rings)) &&
           (!a->npoints || !memcmp(a->xy, b->xy, 2 * (size_t)a->npoints * sizeof *a->xy));
}

#endif
