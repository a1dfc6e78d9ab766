/*
 * rt_geos.h - the polygon-boolean oracle (GEOS, reentrant API): for flat polygons on distinct
 * planes, the visible region of polygon i is P_i minus the union of all nearer P_j, and the
 * renderer's polygons of that surface must cover exactly it.
 *
 * Ownership: an rt_geos owns its GEOS context; every GEOSGeometry returned by an rt_geos_*
 * function belongs to the caller (free with rt_geos_destroy). Nothing retains the inputs.
 *
 * Errors: functions that build geometry return NULL when GEOS fails and keep GEOS's last error
 * message in rt_geos_error(); the comparisons return 1 (equal), 0 (different) or -1 (GEOS
 * failed), with a one-line description in the caller's buffer.
 */
#ifndef RT_GEOS_H
#define RT_GEOS_H

#define GEOS_USE_ONLY_R_API
#include <geos_c.h>

#include "hp_render.h"
#include "rt_flat.h"

typedef struct rt_geos rt_geos;

rt_geos *rt_geos_new(void);
void rt_geos_free(rt_geos *g);
GEOSContextHandle_t rt_geos_ctx(rt_geos *g);
const char *rt_geos_error(const rt_geos *g);
void rt_geos_destroy(rt_geos *g, GEOSGeometry *geom); /* NULL is fine */

/* The even-odd region of rings (xy pairs in `unit`s), as a valid (multi)polygon. */
GEOSGeometry *rt_geos_evenodd(rt_geos *g, const double *const *rings, const size_t *counts,
                              size_t nrings, double scale);
/* A flat polygon: even-odd fill of its rings (open rings taken as closed). */
GEOSGeometry *rt_geos_poly(rt_geos *g, const rt_poly *p);
/* The union of the result's polygons of `surface` (all of them for HP_NONE). */
GEOSGeometry *rt_geos_result(rt_geos *g, const hp_result *res, int32_t surface);
/* One result polygon: the even-odd fill of its rings. */
GEOSGeometry *rt_geos_result_polygon(rt_geos *g, const hp_result *res, uint32_t polygon);
/* Keeps the polygonal parts of a geometry, taking ownership (MakeValid and GEOS's floating
 * overlay may leave collapsed slivers as lines and points beside the area); NULL stays NULL. */
GEOSGeometry *rt_geos_polygonal(rt_geos *g, GEOSGeometry *in);
GEOSGeometry *rt_geos_empty(rt_geos *g);
double rt_geos_area(rt_geos *g, const GEOSGeometry *a);
/* Area of the symmetric difference, or -1 when GEOS fails. */
double rt_geos_symdiff_area(rt_geos *g, const GEOSGeometry *a, const GEOSGeometry *b);

/* Expected visible region of each polygon of s (array of s->npolys; free with _visible_free). */
GEOSGeometry **rt_geos_visible(rt_geos *g, const rt_flat *s);
void rt_geos_visible_free(rt_geos *g, GEOSGeometry **v, size_t n);

typedef struct rt_oracle {
    double tol;     /* allowed symmetric difference per surface, relative to the bbox area */
    double max_rel; /* largest relative symmetric difference seen (kept across calls) */
    int32_t worst;  /* surface of the largest difference of the last call */
    int raster;     /* rt_case_run: also compare with a painter's raster of N x N (0: off) */
} rt_oracle;

/*
 * Compares the result with the expected visible regions of the flat scene, surface by surface.
 * Returns 1 if every surface agrees within o->tol, 0 if not, -1 if GEOS failed.
 */
int rt_geos_oracle(rt_geos *g, const rt_flat *s, const hp_result *res, rt_oracle *o, char *msg,
                   size_t msglen);

/*
 * 1 if every polygon of s is a valid surface: each ring closed, simple, of >= 3 distinct
 * points; rings of one polygon meeting at most in points; and the even-odd area equal to the
 * outer rings' areas minus the holes' (so outer rings do not overlap and every hole lies in
 * exactly one outer ring). 0 with the reason otherwise, -1 if GEOS failed.
 */
int rt_geos_flat_valid(rt_geos *g, const rt_flat *s, char *why, size_t whylen);

/* Bounding-box area of the scene in grid units (at least 1). */
double rt_flat_bbox_area(const rt_flat *s);

#endif
