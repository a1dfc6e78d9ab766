/*
 * scenegen.h - the synthetic scene family of the render benchmark (and of stress tests):
 * clusters of overlapping star-shaped flat polygons at distinct depths, each cluster joined by
 * auxiliary curves to its own hub. One cluster of six polygons is the size of one hand pose.
 *
 * Ownership: hp_scenegen_make allocates the components and the scene's array; hp_scenegen_free
 * releases them. Returns 0 or a negative HP_E* code.
 */
#ifndef HP_SCENEGEN_H
#define HP_SCENEGEN_H

#include "hp_render.h"

typedef struct hp_scenegen {
    uint32_t clusters_x, clusters_y; /* grid of clusters */
    uint32_t polys;                  /* polygons per cluster */
    uint32_t verts;                  /* vertices per polygon */
    double wiggle; /* radial noise amplitude (0..0.5): more gives more crossings */
    uint64_t seed;
} hp_scenegen;

typedef struct hp_genscene {
    hp_component **comps;
    const hp_component **ptrs;
    uint32_t ncomps;
    hp_scene scene;
} hp_genscene;

int hp_scenegen_make(const hp_scenegen *g, hp_genscene *out);
void hp_scenegen_free(hp_genscene *s);

#endif
