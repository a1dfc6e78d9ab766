/*
 * hp_ongrid.h - on-grid queries: a database pose rendered exactly, turned by a roll and painted
 * into a label image (the query a perfect camera and segmentation would give), and a pose's fine
 * grid in its own canonical frame (to tell whether two poses' silhouettes are identical). Used
 * by the search tests and `handpose bench`.
 *
 * Ownership: the caller owns the buffers (side * side bytes; HP_FEATURE_FINE_SIDE^2 for grids).
 * Errors: 0, or -1 when the pose cannot be rendered or shows nothing.
 */
#ifndef HP_ONGRID_H
#define HP_ONGRID_H

#include <stdint.h>

#include "hp_poseset.h"

/* Pose id turned counter-clockwise by roll_deg, the hand spanning about 60% of the image. */
int hp_ongrid_query(const hp_complib *lib, hp_renderer *r, uint32_t id, double roll_deg, int side,
                    uint8_t *labels);

/* The HP_FEATURE_FINE_SIDE^2 fine grid of pose id in its own canonical frame. */
int hp_ongrid_fine(const hp_complib *lib, hp_renderer *r, uint32_t id, uint8_t *grid);

#endif
