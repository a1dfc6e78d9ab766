/*
 * rt_geojson.h - reading the external polygon-boolean fixtures (GeoJSON (Multi)Polygons in a
 * FeatureCollection, GeometryCollection, Feature or bare geometry) with cJSON, quantising
 * them onto the renderer's grid as flat scenes, and handing them to GEOS.
 *
 * Ownership: an rt_gfile owns its geometries (free with rt_gfile_free, safe when zeroed).
 *
 * Errors: rt_geojson_load returns 0, or -1 with a message in the caller's buffer.
 */
#ifndef RT_GEOJSON_H
#define RT_GEOJSON_H

#include <stddef.h>

#include "rt_flat.h"
#include "rt_geos.h"

typedef struct rt_gring {
    double *xy; /* without the repeated closing point */
    size_t n;
    int closed; /* the file repeated the first point at the end */
} rt_gring;

typedef struct rt_gpoly {
    rt_gring *rings; /* outer ring, then holes */
    size_t nrings;
} rt_gpoly;

typedef struct rt_ggeom {
    rt_gpoly *polys;
    size_t npolys;
    char op[32];      /* properties.operation of its feature, "" if none */
    double precision; /* properties.options.precision (the library snapped to it), or 0 */
    int known_wrong;  /* properties.comment says the library's result is wrong */
} rt_ggeom;

typedef struct rt_gfile {
    rt_ggeom *geoms;
    size_t ngeoms;
} rt_gfile;

int rt_geojson_load(const char *path, rt_gfile *out, char *err, size_t errlen);
void rt_gfile_free(rt_gfile *g);

/*
 * The frame of geometries [first, first + count): the centre of their bounding box and the
 * largest |x - ox| or |y - oy|. Quantising relative to the centre keeps the grid's resolution
 * for data far from the origin (longitude/latitude cases).
 */
void rt_gfile_frame(const rt_gfile *g, size_t first, size_t count, double *ox, double *oy,
                    double *maxabs);
/* Largest |x| or |y| of geometries [first, first + count). */
double rt_gfile_maxabs(const rt_gfile *g, size_t first, size_t count);
/* Sum of the ring perimeters of geometries [first, first + count), times scale. */
double rt_gfile_perimeter(const rt_gfile *g, size_t first, size_t count, double scale);

/*
 * Geometries [first, first + count) as a flat scene: geometry k is polygon k (z = 4k, surface
 * k), every coordinate llround((v - origin) / unit); rings not closed in the file stay open.
 */
void rt_gfile_to_flat(const rt_gfile *g, size_t first, size_t count, double ox, double oy,
                      double unit, rt_flat *out);

/* A geometry in GEOS, (v - origin) * scale, unquantised: union of its parts' even-odd fill. */
GEOSGeometry *rt_geos_ggeom(rt_geos *g, const rt_ggeom *geom, double ox, double oy, double scale);

#endif
