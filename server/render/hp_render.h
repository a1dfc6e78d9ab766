/*
 * hp_render.h - the object-space visible-polygon renderer (paper, section III.B).
 *
 * Ownership: a scene only points at components; components, their curves, vertices and folds
 * are owned by the caller (a decoded-component cache, a test, the CLI) and are never written.
 * An hp_renderer owns every buffer of the pipeline and the last result; it is reused across
 * renders so that a steady stream of renders allocates nothing. Results stay valid until the
 * next hp_render() on the same renderer or hp_renderer_free().
 *
 * Errors: fallible calls return 0 or a negative HP_E* code and write a one-line message naming
 * the component and curve at fault into the caller's buffer (err, errlen; err may be NULL).
 *
 * The grid. Every topological decision is made on integer coordinates: x, y and z are integers
 * with |v| <= HP_GRID_MAX = 2^20 - 1. Orientation of three grid points fits in 64 bits; a
 * crossing point is a rational (X/W, Y/W) with |W| < 2^43 and |X|,|Y| < 2^65, so comparisons of
 * crossings with each other, with vertices and depth comparisons at crossings fit in 128 bits
 * (see exact.h). Nothing uses an epsilon. Callers map their units onto the grid (the model in
 * millimetres times 2^HP_MODEL_SCALE_BITS, the scene-file CLI by a power-of-two unit chosen from
 * the scene's extent); output coordinates are in grid units, rounded to double only at the end.
 *
 * View space: image plane z = 0, x right, y up, the viewer at +z (larger z is nearer),
 * orthographic projection by dropping z.
 */
#ifndef HP_RENDER_H
#define HP_RENDER_H

#include <stddef.h>
#include <stdint.h>

#define HP_GRID_BITS 20
#define HP_GRID_MAX ((1 << HP_GRID_BITS) - 1)
#define HP_NONE (-1)

enum {
    HP_OK = 0,
    HP_EINVAL = -1,    /* invalid scene: message names component and curve */
    HP_ENOMEM = -2,    /* allocation failed */
    HP_ETOPOLOGY = -3, /* inconsistent depth order or QI: surfaces intersect, bad folds */
    HP_ECONNECT = -4,  /* a boundary loop no curve connects to the rest: QI unknowable */
    HP_EINTERNAL = -5, /* a broken invariant of the renderer itself (a bug) */
};

typedef struct hp_vertex {
    int32_t x, y, z;
} hp_vertex;

/* Curve flags. */
enum {
    HP_CURVE_AUX = 1, /* auxiliary curve: no surface, carries QI through free space */
};

/*
 * A curve: an x-monotone polyline with vertices in strictly increasing lexicographic order
 * (x, then y). `above` is the surface on its upper side (its left when walking the vertices in
 * order), `below` the surface on its lower/right side; HP_NONE where there is none. A boundary
 * has at least one surface, an auxiliary curve none.
 */
typedef struct hp_curve {
    uint32_t first; /* index of the first vertex in the component's vertex array */
    uint32_t count; /* number of vertices, >= 2 */
    int32_t above;  /* surface index or HP_NONE */
    int32_t below;  /* surface index or HP_NONE */
    uint32_t flags; /* HP_CURVE_* */
    uint32_t
        fold_first; /* this curve's folds: component folds [fold_first, fold_first+fold_count) */
    uint32_t fold_count;
} hp_curve;

/*
 * A fold (Appel's cusp): at vertex `vertex` of curve `curve` the front-facing sheet of the
 * component folds over itself, so a piece of boundary leaving that vertex runs under the
 * component's own sheet with no crossing in the graph. `cover_before` (`cover_after`) is the
 * number of layers of the component's own sheet at that vertex lying across the segment ending
 * (starting) there, in front of it, beyond what any crossing accounts for. Only preprocessing,
 * which still has the triangles, can know it. Folds of a curve are sorted by vertex. A fold is
 * not allowed on a two-sided boundary. An auxiliary curve may carry folds too: where it passes
 * through a front-facing sheet at a vertex, the segment on the sheet's far side is covered by it.
 */
typedef struct hp_fold {
    uint32_t curve;  /* index of the curve in its component */
    uint32_t vertex; /* index of the vertex within the curve (0 .. count-1) */
    int8_t cover_before;
    int8_t cover_after;
} hp_fold;

/* A vertex event of a component: a vertex of one of its curves other than the curve's first
 * (curve: index of the curve in the component; at: index of the vertex in its verts). */
typedef struct hp_vevent {
    uint32_t curve, at;
} hp_vevent;

/* Component flags. */
enum {
    HP_COMP_PRESPLIT = 1, /* no two boundary curves cross except at shared points */
};

/*
 * A component: the preprocessed boundary of one part in one view and setting - its curves
 * sorted by first vertex (the paper's presorted priority queue, here a sorted array).
 * Auxiliary curves that start at a boundary vertex (same x, y and z) join that boundary's QI;
 * they must leave it behind the boundary's own surface (into the solid), which is the tie rule
 * the renderer applies at such a junction.
 */
typedef struct hp_component {
    const char *name; /* unique within a scene; also the depth tie order (see below) */
    const hp_curve *curves;
    const hp_vertex *verts;
    const hp_fold *folds;
    uint32_t ncurves, nverts, nfolds;
    uint32_t flags;  /* HP_COMP_* */
    int32_t bbox[4]; /* xmin, ymin, xmax, ymax of its curves' vertices (hp_component_bbox) */
    /* NULL, or every vertex event of the component sorted by point (x, then y), then curve: the
     * presorted curves carried down to their vertices, so that a render merges a few sorted lists
     * where it would keep a priority queue of vertices. Written by hp_component_events; a render
     * merges the curves themselves when NULL. A copy whose curves or vertices change must set it
     * to NULL (the validator refuses a list that is not its curves'; HP_RENDER_NO_VALIDATE trusts
     * it). Last in the struct, so that a renderer built without it (the A/B benchmark's baseline)
     * reads the fields before it unchanged. */
    const hp_vevent *events;
    uint32_t nevents;
} hp_component;

/* Fills c->bbox from the vertices of its curves: the validator wants exactly that box. */
void hp_component_bbox(hp_component *c);

/* The number of vertex events of c: its curves' vertices but each curve's first. */
size_t hp_component_nevents(const hp_component *c);

/* Writes c's vertex events (hp_component_nevents of them) into out in the order of
 * hp_component.events: for each point the curves in index order (a valid curve has one vertex
 * at a point). Its curves' vertex ranges must lie inside c->verts. 0 or HP_ENOMEM. */
int hp_component_events(const hp_component *c, hp_vevent *out);

/*
 * A scene: any subset of components. Surfaces are indices 0 .. nsurfaces-1 shared by all
 * components (the parts of the hand, or the surfaces of a scene file). Depth ties: where two
 * boundaries of different components meet at exactly the same x, y and z, the one in front is
 * the one the depth order around that point puts there (surfaces that touch at a single crossing
 * keep their order), and where nothing around decides, the component whose name sorts first
 * (strcmp); output never depends on the order of components or curves in the arrays.
 */
/* For messages only: how the caller's data reads. A point in a message is its grid values in
 * the caller's units (hp_grid_to_units with unit for x and y, zunit for z); a surface is named by
 * surface_names[i] (nsurfaces of them; NULL: by index). */
typedef struct hp_scene_labels {
    double unit, zunit;
    const char *const *surface_names;
    uint32_t nsurfaces;
} hp_scene_labels;

typedef struct hp_scene {
    const hp_component *const *components;
    uint32_t ncomponents;
    uint32_t nsurfaces;
    /* NULL, or a flag per surface: a hidden surface takes part in visibility (its curves join
     * the scene and its sheets count in every depth order) but is not drawn: where it is nearest,
     * the nearest drawn surface behind it shows. So parts joined to the rest only through a
     * component can be drawn without it. */
    const uint8_t *hidden;
    /* NULL, or the labels error messages use: else they give grid values and surface indices */
    const hp_scene_labels *labels;
} hp_scene;

/* 1 / unit when that is a whole number (up to 2^53), else 0. */
static inline double hp_unit_whole_inverse(double unit) {
    double inv = 1.0 / unit;
    return inv >= 1 && inv <= 9007199254740992.0 && inv == (double)(int64_t)inv ? inv : 0;
}

/* Grid value g in a caller's unit (caller's value per grid unit): divided by 1 / unit where that
 * is a whole number, so that a unit of 0.1 gives 3 -> 0.3 and not 0.30000000000000004; else
 * multiplied (exact for a power of two). */
static inline double hp_grid_to_units(double g, double unit) {
    double inv = hp_unit_whole_inverse(unit);
    return inv ? g / inv : g * unit;
}

/* Output: polygons in grid units; the region of a polygon is the even-odd fill of its rings. */
typedef struct hp_ring {
    uint32_t first; /* index of the first point in hp_result.xy (pairs of doubles) */
    uint32_t count; /* number of points; the ring closes from the last back to the first */
} hp_ring;

/* The sign of the area of a ring of an output's points (xy: its first point, pairs of
 * doubles): +1 counter-clockwise, -1 clockwise, 0 none. Exact for every ring a render returns
 * (its doubles are multiples of 2^-96 below 2^20); a shoelace sum in doubles is not, and can
 * give 0 or the wrong sign for a sliver far from the origin. */
int hp_ring_area_sign(const double *xy, uint32_t count);

typedef struct hp_polygon {
    int32_t surface;
    uint32_t
        ring_first; /* rings [ring_first, ring_first+ring_count): outer (CCW) then holes (CW) */
    uint32_t ring_count;
} hp_polygon;

typedef struct hp_stats {
    uint32_t components, curves, segments, crossings, events;
    uint32_t nodes, edges, faces;
    /* levels where two components meet at one depth, and how often one was tested against the
     * pieces around it (resolve_ties in qi.c: at most once per piece end and tie) */
    uint32_t ties, tie_checks;
    uint64_t time_ns;
    uint64_t step_ns[4]; /* of it: merge, sweep, QI, polygons (the rest is validation) */
} hp_stats;

/* A piece of the visible boundary (HP_RENDER_BOUNDARY): a polyline of hp_result.bxy points,
 * an edge of the arrangement from node to node, with the surface shown on its left and the one
 * on its right (HP_NONE: nothing). Every edge whose two sides show different things is one. */
typedef struct hp_bedge {
    uint32_t first, count; /* points [first, first + count) of bxy, count >= 2 */
    int32_t left, right;
} hp_bedge;

typedef struct hp_result {
    const hp_polygon *polygons;
    const hp_ring *rings;
    const double *xy; /* x0, y0, x1, y1, ... */
    uint32_t npolygons, nrings, npoints;
    hp_stats stats;
    /* with HP_RENDER_BOUNDARY only (boundary = 1; else 0, NULL and 0) */
    int boundary;
    const hp_bedge *bedges;
    const double *bxy; /* the edges' points, pairs of doubles as in xy */
    uint32_t nbedges, nbpoints;
} hp_result;

/* Render options. */
enum {
    HP_RENDER_NO_VALIDATE = 1, /* skip the input validator (data already validated at build) */
    /* for tests: also take the long way where the renderer takes a shortcut whose equivalence
     * rests on an argument (the ring repair beside rounded points only, the sweep's integer key
     * of its next crossing), and fail with HP_EINTERNAL where the two differ */
    HP_RENDER_SELF_CHECK = 2,
    /* also return the visible boundary as labelled edges (hp_bedge): what the pose feature
     * reads. The edges' node points are the doubles the rings have there. */
    HP_RENDER_BOUNDARY = 4,
    /* with HP_RENDER_BOUNDARY: the edges only, no polygons (a feature needs no rings) */
    HP_RENDER_NO_POLYGONS = 8,
};

typedef struct hp_renderer hp_renderer;

hp_renderer *hp_renderer_new(void);
void hp_renderer_free(hp_renderer *r);

/*
 * Renders the visible polygons of `scene`. One polygon per connected visible region of a surface:
 * outer ring counter-clockwise, holes clockwise, rings closed (last point != first) and simple,
 * polygons sorted by (surface, lexicographically smallest vertex), each ring starting at its
 * smallest vertex. A ring has a vertex where it turns, and where it runs straight through a point
 * at which another ring turns (rings that touch share the point); nowhere else, so auxiliary
 * curves never show in the output. Returns 0 and fills *out, or a negative HP_E* code with a
 * message.
 */
int hp_render(hp_renderer *r, const hp_scene *scene, unsigned options, hp_result *out, char *err,
              size_t errlen);

/* Checks a scene without rendering it (what hp_render checks unless HP_RENDER_NO_VALIDATE). */
int hp_validate(const hp_scene *scene, char *err, size_t errlen);

const char *hp_strerror(int code);

#endif
