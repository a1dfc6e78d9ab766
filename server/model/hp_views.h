/*
 * hp_views.h - the viewpoints: n directions on the sphere forming a near-optimal covering
 * (the paper used Sloane's 130-point covering table; this computes an equivalent one at run
 * time, deterministically: same n, same bits).
 *
 * Each view: dir, the unit vector from the hand toward the viewer (hand frame); up, the hand
 * frame's +y projected onto the plane orthogonal to dir and normalised (when |dir.y| > 0.99,
 * +z projected instead, since +y is then nearly parallel to dir); rot, the row-major rotation
 * taking hand-frame vectors to view space: rows x = up cross dir, up, dir, so dir -> +z,
 * up -> +y, and x = y cross z (right-handed, det +1). The renderer's viewer sits at +z.
 *
 * Ownership: the caller provides out[n]. Errors: hp_views_generate returns 0, -1 (n outside
 * [4, 10000] or NULL out) or -2 (out of memory); there is no message to report beyond that.
 */
#ifndef HP_VIEWS_H
#define HP_VIEWS_H

typedef struct hp_view {
    double dir[3];
    double up[3];
    double rot[9];
} hp_view;

#define HP_VIEWS_COUNT 130

/* Fills out[0..n-1]; *covering_radius_deg (may be NULL) receives the covering radius. */
int hp_views_generate(int n, hp_view *out, double *covering_radius_deg);

/*
 * Covering radius in degrees of n unit directions (stride 3 doubles, e.g. &views[0].dir with
 * stride sizeof(hp_view)/sizeof(double)): the largest angular distance from any point of the
 * sphere to its nearest direction, computed exactly as the largest circumradius of the
 * spherical Delaunay triangles (hull faces). Negative on error.
 */
double hp_views_covering_radius(const double *dirs, int n, int stride);

#endif
