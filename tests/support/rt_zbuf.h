/*
 * rt_zbuf.h - a z-buffer rasteriser, the second oracle: triangles (grid units, larger z wins)
 * and render results (even-odd fill of each polygon) rasterised at pixel centres of the same
 * N x N window, then compared label by label.
 *
 * Pixel (i, j) (column i, row j, row 0 at the top, y up in the scene) has its centre at
 * x = x0 + (i + 0.5) (x1 - x0) / N, y = y1 - (j + 0.5) (y1 - y0) / N. A centre exactly on a
 * shared edge belongs to exactly one of the triangles (top-left rule), and even-odd polygon
 * fill uses half-open crossings, so that tilings leave neither gaps nor double coverage.
 *
 * Ownership: an rt_image owns its pixels (free with rt_image_free). Labels are >= 0;
 * RT_EMPTY marks uncovered pixels.
 *
 * Errors: rt_image_init returns 0, or -1 when out of memory.
 */
#ifndef RT_ZBUF_H
#define RT_ZBUF_H

#include <stddef.h>
#include <stdint.h>

#include "hp_render.h"
#include "rt_flat.h"

#define RT_EMPTY (-1)

typedef struct rt_image {
    int n;                 /* N x N pixels */
    double x0, y0, x1, y1; /* window */
    int32_t *label;        /* n * n, row-major from the top row */
    double *depth;         /* n * n, -inf where empty */
} rt_image;

int rt_image_init(rt_image *im, int n, double x0, double y0, double x1, double y1);
void rt_image_free(rt_image *im);

typedef struct rt_tri {
    double x[3], y[3], z[3];
    int32_t label;
} rt_tri;

/* Draws the triangles; a pixel takes the label of the nearest (largest z) at its centre. */
void rt_zbuf_triangles(rt_image *im, const rt_tri *t, size_t n);

/* Paints every polygon of the result with its surface (even-odd fill of its rings). */
void rt_zbuf_result(rt_image *im, const hp_result *res);

/*
 * Paints the polygons of a flat scene from the back (smallest z) to the front, each with its
 * surface (even-odd fill of its rings): the picture a correct render of it rasterises to.
 */
void rt_zbuf_flat(rt_image *im, const rt_flat *s);

typedef struct rt_zcmp {
    size_t covered;       /* pixels labelled in either image */
    size_t agree;         /* of those, pixels with equal labels */
    size_t disagree;      /* covered - agree */
    size_t interior;      /* disagreeing pixels that are not boundary pixels */
    double fraction;      /* agree / covered (1 when nothing is covered) */
    int first_i, first_j; /* first interior disagreement, -1 if none */
} rt_zcmp;

/*
 * Compares two images of the same window. A boundary pixel is one whose 3x3 neighbourhood in
 * either image holds a label different from its own in that image.
 */
rt_zcmp rt_zbuf_compare(const rt_image *a, const rt_image *b);

#endif
