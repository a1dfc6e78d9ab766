/*
 * hp_polyfill.h - paints exact visible polygons into a label image by scanlines through pixel
 * centres (even-odd fill; a centre on an edge goes to the side below or right of it, so that
 * polygons tiling the plane leave neither gaps nor double cover). Used for the feature grid
 * and to make on-grid query images from rendered poses.
 *
 * The map places the image on the source plane: the image centre sits at (cx, cy), the
 * image's +x axis points along angle `angle` (radians from the source's +x), rows run down
 * (toward -y' of that rotated frame), and k pixels span one source unit.
 *
 * Errors: 0, or -1 for bad arguments or out of memory. Labels are surface + 1; pixels no
 * polygon covers keep their value.
 */
#ifndef HP_POLYFILL_H
#define HP_POLYFILL_H

#include <stdint.h>

#include "hp_feature.h"
#include "hp_render.h"

typedef struct hp_polyfill_map {
    double cx, cy, angle, k;
} hp_polyfill_map;

/* The map that paints a render whose frame is b (source units, roll 0), turned counter-clockwise
 * by roll_deg and scaled, so that b lands on the query frame q, into an image whose centre sits at
 * (wx, wy) of q's source (y up): how a candidate is placed on its query. */
hp_polyfill_map hp_polyfill_place(const hp_feature_frame *q, const hp_feature_frame *b,
                                  double roll_deg, double wx, double wy);

/* The widest and tallest image either fill paints (-1 beyond: no caller's image comes near). */
#define HP_POLYFILL_MAX_SIDE (1 << 16)

/* -1 for a polygon whose rings or points lie beyond the result's arrays or whose surface is not
 * 0 .. 254. */
int hp_polyfill_result(const hp_result *res, double scale, const hp_polyfill_map *m,
                       uint8_t *labels, int width, int height);

/* The same picture from a render's labelled boundary (HP_RENDER_BOUNDARY; -1 without it, or
 * for an edge of under two points or a surface beyond 254): each surface filled even-odd by the
 * edges that have it on one side, surfaces painted in index order. */
int hp_polyfill_boundary(const hp_result *res, double scale, const hp_polyfill_map *m,
                         uint8_t *labels, int width, int height);

#endif
