/*
 * hp_feature.h - the pose feature: a 32 x 32 grid of part labels in a frame normalised for
 * translation, scale and in-plane roll, computed identically from a query's label image and
 * from a rendered pose's exact visible boundary.
 *
 * Normalisation, from the label moments (exact integrals over a render's visible boundary,
 * pixel sums for an image): the origin is the hand's centroid, the unit its radius of gyration
 * rg = sqrt((mu20 + mu02) / area), and the frame is turned so that the direction from the palm's
 * centroid to the centroid of every finger pixel points up (+y). When either the palm or the
 * fingers cover under 3% of the hand, or that direction is shorter than 5% of rg, the principal
 * axis (sign: toward the larger third moment) is used instead; a shape with no principal axis
 * keeps the image's own orientation. The grid spans [-2 rg, 2 rg]^2; a cell takes the label at
 * its centre (0 = background, 1 + part otherwise), so both sides sample the same way.
 *
 * Distance: the number of cells whose labels differ (a Hamming distance over a 7-letter
 * alphabet, a true metric on features: symmetric, zero only between equal grids, and obeying the
 * triangle inequality), 0 .. HP_FEATURE_CELLS. Different poses with equal grids are at distance
 * 0, so on poses it is a pseudometric, which the vantage-point tree handles the same way.
 *
 * Ownership: features are plain caller-owned structs. Errors: hp_feature_from_* return 0, or
 * -1 when there is nothing to describe (no labelled area) or an argument is bad.
 */
#ifndef HP_FEATURE_H
#define HP_FEATURE_H

#include <stddef.h>
#include <stdint.h>

#include "hp_render.h"

#define HP_FEATURE_SIDE 32
#define HP_FEATURE_CELLS (HP_FEATURE_SIDE * HP_FEATURE_SIDE)
#define HP_FEATURE_WORDS (HP_FEATURE_CELLS / 16) /* 4 bits per cell */
#define HP_FEATURE_BYTES (HP_FEATURE_WORDS * 8)
#define HP_FEATURE_MAX_LABELS 15

typedef struct hp_feature {
    uint64_t cells[HP_FEATURE_WORDS]; /* cell (i, j), j = row from the top: nibble j * SIDE + i */
} hp_feature;

/* How the grid sits on the source: what the estimate needs to report roll and placement. */
typedef struct hp_feature_frame {
    double cx, cy;  /* hand centroid, source units, y up */
    double rg;      /* radius of gyration, source units */
    double angle;   /* radians: the canonical "up" direction's angle from +x in the source */
    double area;    /* labelled area, source units squared */
    int by_fingers; /* 1: orientation from palm -> fingers, 0: principal axis or none */
} hp_feature_frame;

/* Label moments in a y-up frame: per label area and first moments; second moments in total. */
typedef struct hp_feature_moments {
    double a[HP_FEATURE_MAX_LABELS + 1], sx[HP_FEATURE_MAX_LABELS + 1],
        sy[HP_FEATURE_MAX_LABELS + 1];
    double sxx, syy, sxy, sxxx, syyy, sxxy, sxyy; /* of the whole labelled area */
} hp_feature_moments;

/* The canonical frame from moments; label 1 is the palm, 2.. the fingers. -1 if no area. */
int hp_feature_frame_of(const hp_feature_moments *m, int nlabels, hp_feature_frame *f);

/*
 * From a rendered pose: surface s gets label s + 1. A result rendered with HP_RENDER_BOUNDARY is
 * read through its labelled boundary edges alone (moments by Green's theorem over the edges,
 * the grid by hp_polyfill_boundary), which every database pose's render carries; any other
 * result through its polygons. The two agree up to rounding. `scale` converts result units to
 * the caller's (unused by the grid, which is scale-free; it sets frame units).
 */
int hp_feature_from_result(const hp_result *res, double scale, hp_feature *out,
                           hp_feature_frame *frame);

/*
 * From a label image (row 0 at the top, labels 0 .. nlabels, stride = width): pixel (x, row)
 * has its centre at (x + 0.5, height - row - 0.5) in the y-up source frame.
 */
int hp_feature_from_labels(const uint8_t *labels, int width, int height, int nlabels,
                           hp_feature *out, hp_feature_frame *frame);

/*
 * The same frame sampled on a finer side x side grid of bytes (row-major from the top), for
 * re-ranking candidates: the coarse grid decides the index, the fine one separates poses whose
 * coarse grids tie. A result's grid comes from its boundary when it has one, as above.
 */
#define HP_FEATURE_FINE_SIDE 96
int hp_feature_sample_result(const hp_result *res, double scale, const hp_feature_frame *frame,
                             int side, uint8_t *grid);
int hp_feature_sample_labels(const uint8_t *labels, int width, int height,
                             const hp_feature_frame *frame, int side, uint8_t *grid);
uint32_t hp_feature_grid_distance(const uint8_t *a, const uint8_t *b, int side);

/* Label of cell (i, j). */
static inline int hp_feature_cell(const hp_feature *f, int i, int j) {
    int k = j * HP_FEATURE_SIDE + i;
    return (int)(f->cells[k >> 4] >> ((k & 15) * 4) & 15);
}

/* Number of cells with different labels. */
uint32_t hp_feature_distance(const hp_feature *a, const hp_feature *b);

/* Rotation (degrees, counter-clockwise, in (-180, 180]) turning frame b's source onto a's. */
double hp_feature_roll_deg(const hp_feature_frame *a, const hp_feature_frame *b);

#endif
