/*
 * hp_hull.h - convex hull of points on the unit sphere (= their spherical Delaunay
 * triangulation), for the view-direction covering. Internal to server/model.
 *
 * Ownership: the caller owns the points; hp_hull_build allocates *faces (3 indices per face,
 * counter-clockwise seen from outside) which the caller frees with free().
 *
 * Errors: returns the number of faces (> 0), -1 for fewer than 4 points or all points coplanar,
 * -2 out of memory.
 */
#ifndef HP_HULL_H
#define HP_HULL_H

#include <stdint.h>

int hp_hull_build(const double *pts, int n, uint32_t **faces);

#endif
