/*
 * rt_flat.h - test scenes of flat polygons (with holes) on distinct planes parallel to the
 * image, turned into renderer components, and written as scene files to replay failures.
 *
 * Ownership: an rt_flat owns its polygons and rings (copied in); an rt_built owns the
 * components it built and the scene pointing at them. Free both with their _free functions
 * (safe on zeroed structs).
 *
 * Errors: rt_flat_build returns 0 or the negative HP_E* code of the builder with its message
 * (prefixed by the polygon and ring) in the caller's buffer.
 *
 * Construction (the design the renderer's tie rules expect): polygon i is component "P%03d"
 * with surface poly->surface at depth poly->z (rt_flat_add_poly sets 4*i; larger z is nearer).
 * A ring is one closed boundary with the surface on the side of the polygon's interior (outer
 * ring CCW -> left, CW -> right; holes the opposite). Each ring gets an auxiliary polyline from
 * its lexicographically smallest vertex (x0, y0, z) left to (xf, y0, z - 2), xf = xmin - 8 of
 * the scene, then to the hub H = (xf - 8, ymin - 8, 0) shared by all rings: H is the scene's
 * first point, and z - 2 keeps the aux behind its own plane and in front of the next one back.
 */
#ifndef RT_FLAT_H
#define RT_FLAT_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "hp_build.h"

typedef struct rt_ring {
    int32_t *xy; /* x0, y0, x1, y1, ... (grid units) */
    size_t n;
    int hole; /* a hole of the polygon (the surface lies on its outside) */
    int open; /* not closed: given to the builder as an open boundary (invalid input tests) */
} rt_ring;

typedef struct rt_poly {
    rt_ring *rings;
    size_t nrings;
    int32_t z;
    int32_t surface;
} rt_poly;

typedef struct rt_flat {
    rt_poly *polys;
    size_t npolys;
    /* When set, the aux curves use this (xmin, ymin) instead of the scene's: lets a shrinker
     * remove polygons without moving every other polygon's aux curve. */
    int fixed_frame;
    int32_t frame_xmin, frame_ymin;
} rt_flat;

/* Appends an empty polygon with z = 4 * index and surface = index. */
rt_poly *rt_flat_add_poly(rt_flat *s);
/* Appends a ring of n points (xy pairs); returns the ring. */
rt_ring *rt_poly_add_ring(rt_poly *p, const int32_t *xy, size_t n, int hole);
void rt_flat_free(rt_flat *s);
void rt_flat_copy(rt_flat *dst, const rt_flat *src);
/* xmin, ymin, xmax, ymax of all ring points (0s for an empty scene). */
void rt_flat_bbox(const rt_flat *s, int32_t bb[4]);
/* Twice the signed area of a ring (positive: counter-clockwise). */
int64_t rt_ring_area2(const int32_t *xy, size_t n);
/* The three points of the auxiliary polyline of a ring (see above). */
void rt_flat_ring_aux(const rt_flat *s, const rt_poly *p, const rt_ring *r, hp_vertex out[3]);

typedef struct rt_built {
    hp_component **comps;
    const hp_component **cptrs;
    size_t n;
    hp_scene scene;
} rt_built;

enum { RT_NO_AUX = 1 }; /* rt_flat_build option: leave the auxiliary curves out */

int rt_flat_build(const rt_flat *s, unsigned options, rt_built *out, char *err, size_t errlen);
void rt_built_free(rt_built *b);

/* The scene in the scene-file format (grid units: "grid": {"unit": 1, "zunit": 1}). */
int rt_flat_write_scene(FILE *f, const rt_flat *s, unsigned options);
int rt_flat_save(const char *path, const rt_flat *s, unsigned options);

#endif
