/*
 * st_util.h - helpers of the stress suite: a seeded generator, exact checks of output vertices
 * against rational crossings, canonical forms of render results (to compare a result with the
 * transformed result of a transformed scene), the lattice maps of the metamorphic tests, and
 * scenes of tilted triangles for the depth-tie and z-buffer cases.
 *
 * Ownership: an st_canon owns its copy of the polygons (st_canon_free; safe when zeroed). An
 * st_tris owns its triangles; st_tris_build hands back an rt_built the caller frees with
 * rt_built_free.
 *
 * Errors: st_tris_build returns 0 or the builder's negative HP_E* code with its message;
 * the comparisons return 1 (equal) or 0 with a one-line description in the caller's buffer.
 */
#ifndef ST_UTIL_H
#define ST_UTIL_H

#include <stddef.h>
#include <stdint.h>

#include "hp_build.h"
#include "rt_flat.h"

/* splitmix64: fixed seeds give the same sequence everywhere. */
uint64_t st_rnd(uint64_t *state);
int64_t st_rndi(uint64_t *state, int64_t lo, int64_t hi); /* uniform in [lo, hi] */

/* 1 if v is the rational x / w (w > 0) rounded to double within two units in the last place (the
 * renderer rounds X to double, then divides). */
int st_is_rational(double v, __int128 x, __int128 w);

/* A proper crossing of segments a-b and c-d (interiors cross at one point): 1 and the point as
 * (X/W, Y/W) with W > 0; 0 when they do not cross properly. */
int st_cross(const int32_t a[2], const int32_t b[2], const int32_t c[2], const int32_t d[2],
             __int128 *x, __int128 *y, __int128 *w);

/* A lattice map: p -> M p + t with M one of the 8 symmetries of the square. */
typedef struct st_map {
    int m[4]; /* row-major 2x2, entries in {-1, 0, 1} */
    int32_t t[2];
} st_map;

st_map st_map_make(int rot90, int mirror, int32_t tx, int32_t ty);
int st_map_det(const st_map *m);
void st_map_flat(const st_map *m, rt_flat *s); /* in place: every ring point */

/* Canonical form of a result: rings start at their smallest vertex, holes sorted, polygons
 * sorted by (surface, outer ring, holes); optionally mapped first (orientation kept). */
typedef struct st_cpoly {
    int32_t surface;
    uint32_t nrings;
    uint32_t *count; /* points per ring */
    double **xy;
} st_cpoly;

typedef struct st_canon {
    st_cpoly *polys;
    uint32_t n;
} st_canon;

void st_canon_make(st_canon *out, const hp_result *res, const st_map *map);
void st_canon_free(st_canon *c);
/* 1 if equal: every coordinate bitwise equal, or (when loose) within the output's rounding
 * (2^-31 in absolute terms: outputs are below 2^21; a crossing may round onto an integer). */
int st_canon_equal(const st_canon *a, const st_canon *b, int loose, char *msg, size_t msglen);

/* Triangles in 3-D (grid units), one component each ("T%04d" or a given prefix), one surface
 * each unless given; an auxiliary curve links each to a hub left of and below the scene. */
typedef struct st_tri3 {
    hp_vertex v[3];
    int32_t surface;
} st_tri3;

typedef struct st_tris {
    st_tri3 *t;
    size_t n, cap;
} st_tris;

void st_tris_add(st_tris *s, hp_vertex a, hp_vertex b, hp_vertex c, int32_t surface);
void st_tris_free(st_tris *s);
/* names[i] (NULL: "T%04zu") names triangle i's component. */
int st_tris_build(const st_tris *s, const char *const *names, rt_built *out, char *err,
                  size_t errlen);

/* ---- random flat scenes and the metamorphic build ------------------------------------------ */

#include "rt_geos.h"

enum { ST_FAMILIES = 4 }; /* general, coarse grid, slivers, fans */
const char *st_family_name(int family);

/* A random scene of `family` (each polygon valid alone; retried until GEOS agrees). */
void st_gen_flat(uint64_t *rng, rt_geos *g, int family, rt_flat *out);

/*
 * Builds the flat scene as rt_flat_build does (same names, surfaces, depths and auxiliary
 * curves), then maps every 3-D point of every curve, aux curves included, by `map` (depth kept):
 * the transformed scene is the same solid scene seen rotated, mirrored or shifted. perm (NULL:
 * identity) gives the order of the components in the scene array; reverse_rings adds each
 * polygon's rings in reverse order and walks each ring from a different start.
 */
int st_build_mapped(const rt_flat *s, const st_map *map, const size_t *perm, int reverse_rings,
                    rt_built *out, char *err, size_t errlen);

/*
 * One metamorphic check: renders s, and s under map (with a random component permutation and
 * ring order from *rng), and compares the canonical forms (loose for translations, see
 * st_canon_equal). 1 equal, 0 different (message), -1 a render failed (message), 2 equal only
 * up to the output's rounding of crossings under a rotation or mirror (pending/README.md).
 */
int st_metamorphic(hp_renderer *r, const rt_flat *s, const st_map *map, uint64_t *rng, char *msg,
                   size_t msglen);

#endif
