/*
 * rt_check.h - invariants every render result must satisfy, whatever the scene: rings closed
 * (last point != first, >= 3 points) and simple (no self-intersection, no repeated vertex),
 * outer rings counter-clockwise and holes clockwise, holes inside their outer ring, polygons
 * sorted by (surface, smallest vertex) with each ring starting at its smallest vertex, polygons
 * pairwise disjoint in area, one polygon per connected region of a surface, and the union of
 * all polygons equal to the union of the surfaces' footprints.
 *
 * Ownership: nothing is retained; the caller owns the result and the footprint.
 *
 * Errors: the checks return 1 when every invariant holds, 0 at the first violation and -1 when
 * GEOS failed, with a one-line description (polygon and ring index) in the caller's buffer.
 */
#ifndef RT_CHECK_H
#define RT_CHECK_H

#include "hp_render.h"
#include "rt_flat.h"
#include "rt_geos.h"

/* The purely combinatorial ring checks (no GEOS): closed, simple, oriented, sorted. */
int rt_check_rings(const hp_result *res, char *msg, size_t msglen);

/*
 * rt_check_rings, then each polygon valid for GEOS (holes inside their outer ring, rings meeting
 * at most in points). What rt_geos_oracle does not check itself.
 */
int rt_check_valid(rt_geos *g, const hp_result *res, char *msg, size_t msglen);

/*
 * Everything: rt_check_rings, then the area invariants with tolerance tol * bbox_area (grid
 * units squared). footprint is the union of all surfaces over the image (NULL: not checked).
 */
int rt_check_result(rt_geos *g, const hp_result *res, const GEOSGeometry *footprint,
                    double bbox_area, double tol, char *msg, size_t msglen);

/* rt_check_result with the footprint of a flat scene (the union of its polygons). */
int rt_check_flat(rt_geos *g, const rt_flat *s, const hp_result *res, double tol, char *msg,
                  size_t msglen);

#endif
