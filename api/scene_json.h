/*
 * scene_json.h - the scene-file format of `handpose render --scene FILE.json`: parsing into
 * renderer components and writing a render result back as JSON.
 *
 * Ownership: an hp_scenefile owns everything it was parsed into (components, surface names and
 * colours); pointers handed out by the accessors (the hp_scene, names, colours) stay valid until
 * hp_scenefile_free(). hp_scenefile_free(NULL) is safe. The caller owns the FILE streams.
 *
 * Errors: hp_scenefile_parse returns 0 or a negative HP_E* code and writes a one-line message
 * into the caller's buffer (err, errlen; err may be NULL) with the JSON path of the fault, e.g.
 * `components[2].boundaries[0].points[5]: ...`, and the component's name when it has one. The
 * writers return 0, or -1 when the stream reports a write error.
 *
 * Input format (strict: unknown or duplicate keys, wrong types, non-finite numbers and trailing
 * text are errors):
 *   {"surfaces": [{"id": "A", "color": "#e41a1c"}],              optional, colour optional
 *    "components": [{"name": "A",                                required, unique, non-empty
 *                    "boundaries": [{"points": [[x,y,z], ...],   2 or 3 coordinates (z = 0)
 *                                    "closed": true,             optional, default false
 *                                    "left": "A", "right": null, surfaces (id or null/absent)
 *                                    "qi_step": [0, 1, ...]}],   optional, one per point
 *                    "aux": [{"points": [[x,y,z], ...]}]}],      optional
 *    "grid": {"unit": u, "zunit": uz}}                           optional, each > 0
 * left/right are the surfaces on each side when walking the points in the x-y plane (y up).
 * Surfaces named by boundaries but not listed in "surfaces" are added in order of first use
 * and get a default colour. Surface indices are: listed surfaces in order, then those others.
 *
 * Quantisation: x and y map to the grid as llround(v / unit), z as llround(v / zunit). Without
 * "grid", unit is the smallest power of two 2^k (k may be negative) such that every |x| and |y|
 * of the file divided by it is <= HP_GRID_MAX, and zunit the same for every |z| (1 when all
 * values are zero). A given unit that puts a coordinate beyond HP_GRID_MAX is an error, and so
 * is a coordinate beyond +-HP_SCENE_COORD_MAX (an output extent must stay finite). The input must
 * be UTF-8 (names reach JSON and SVG output), a string may not hold the escape \u0000, a name
 * (component or surface) has at most HP_SCENE_NAME_MAX bytes and no control characters or line
 * breaks (C0, DEL, C1, U+2028, U+2029), and a file at most HP_SCENE_VALUES_MAX values.
 */
#ifndef HP_SCENE_JSON_H
#define HP_SCENE_JSON_H

#define HP_SCENE_COORD_MAX 1e300
/* Component names and surface ids: at most this many bytes, no control characters. */
#define HP_SCENE_NAME_MAX 255
/* Values in a file at most (about a million points of three coordinates): parsing takes about
 * 80 bytes per value. */
#define HP_SCENE_VALUES_MAX (1 << 22)

#include <stdint.h>
#include <stdio.h>

#include "hp_render.h"

typedef struct hp_scenefile hp_scenefile;

/* Parses `len` bytes of `json` (need not be NUL-terminated) into a new scene file. */
int hp_scenefile_parse(const char *json, size_t len, hp_scenefile **out, char *err, size_t errlen);
void hp_scenefile_free(hp_scenefile *sf);

/* The scene to pass to hp_render(): every component of the file. */
const hp_scene *hp_scenefile_scene(const hp_scenefile *sf);

uint32_t hp_scenefile_nsurfaces(const hp_scenefile *sf);
const char *hp_scenefile_surface_name(const hp_scenefile *sf, uint32_t surface);
/* "#rrggbb" (a listed colour is normalised to lower-case six digits). */
const char *hp_scenefile_surface_color(const hp_scenefile *sf, uint32_t surface);
/* Index of the surface called `name`, or HP_NONE. */
int32_t hp_scenefile_surface_index(const hp_scenefile *sf, const char *name);
/* Input units per grid unit, for x and y and for z. */
double hp_scenefile_unit(const hp_scenefile *sf);
double hp_scenefile_zunit(const hp_scenefile *sf);

/* The default unit rule above: the smallest power of two u with maxabs / u <= HP_GRID_MAX. */
double hp_scenefile_default_unit(double maxabs);

/*
 * Writes {"polygons": [{"surface": NAME, "rings": [[[x,y], ...], ...]}], "stats": {...}}: the
 * result's polygons in input units (hp_grid_to_units; printed %.17g, or for a unit of 1/n with n
 * not a power of two in the fewest digits that read back exactly) and its statistics
 * (components, curves, segments, crossings, events, time_us).
 */
int hp_scenefile_write_json(FILE *f, const hp_scenefile *sf, const hp_result *res);

/* The same JSON for any result: coordinates times `unit`, surface i named names[i]. */
int hp_result_write_json(FILE *f, const hp_result *res, double unit, uint32_t nnames,
                         const char *const *names);

/* The result as a standalone SVG in input units, filled with the file's surface colours. */
int hp_scenefile_write_svg(FILE *f, const hp_scenefile *sf, const hp_result *res);

#endif
