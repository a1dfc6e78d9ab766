/*
 * hp_preprocess.h - preprocessing of one closed part mesh in one view into a renderer component
 * (paper, section III.A): rotate, cull back faces, drop internal edges, chain the boundary into
 * loops, mark folds (QI steps at vertices where the front-facing fan sweeps more than a full
 * turn), quantise, leave out loop points within a grid unit of the line through their
 * neighbours (hp_simplify.h), decompose into sorted x-monotone curves, and add auxiliary curves
 * through the solid's core so that every loop's QI is known.
 *
 * Grid: view-space millimetres times HP_MODEL_SCALE (2^12 grid units per mm, so the grid's
 * +-2^20 units span +-256 mm); x, y and z alike.
 *
 * Ownership: an hp_pre_topo is built once per mesh topology (the twin of every triangle edge)
 * and freed with hp_pre_topo_free (NULL-safe). hp_preprocess hands back a new component
 * (hp_component_free) and, if asked, the loops' vertices as anchors (free()).
 *
 * Errors: 0 or a negative HP_E* code with a message in the caller's buffer.
 */
#ifndef HP_PREPROCESS_H
#define HP_PREPROCESS_H

#include <stddef.h>
#include <stdint.h>

#include "hp_build.h"
#include "hp_mesh.h"
#include "hp_render.h"

#define HP_MODEL_SCALE_BITS 12
#define HP_MODEL_SCALE 4096.0

typedef struct hp_pre_topo {
    uint32_t nt, nv;
    uint32_t *twin; /* per triangle edge (3*t + e, edge from vertex e to e+1): the twin's 3*t'+e' */
} hp_pre_topo;

int hp_pre_topo_build(const hp_mesh *m, hp_pre_topo *out, char *err, size_t errlen);
void hp_pre_topo_free(hp_pre_topo *t);

/* A boundary vertex with its loop neighbours (the surface lies left of prev -> v -> next). */
typedef struct hp_pre_anchor {
    hp_vertex v, prev, next;
} hp_pre_anchor;

typedef struct hp_pre_input {
    const hp_mesh *mesh; /* in its own frame (millimetres) */
    const hp_pre_topo *topo;
    const double *rot; /* 3x3 row-major: mesh frame -> view space; NULL = identity */
    int32_t surface;
    const char *name;
    /* core tree inside the solid (may be absent: then no auxiliary curves) */
    const double *core; /* 3 per core point, mesh frame */
    uint32_t ncore;
    const int32_t *core_parent; /* -1 at the root */
    const uint32_t *vertex_core;
    const uint32_t *extra_core; /* core points that must be joined to the root too (palm hubs) */
    uint32_t nextra;
    /* anchors of another component to connect to through free space (finger -> palm) */
    const hp_pre_anchor *anchors;
    uint32_t nanchors;
    const hp_mesh *anchor_mesh; /* that component's mesh (mesh frame), to keep the link clear */
    const double *anchor_hubs;  /* points of that component's auxiliary curves inside it (mesh
                                   frame, 3 each): where a link through both solids may end,
                                   tried in order */
    uint32_t nanchor_hubs;
    /* solids any link must stay clear of: every setting of the other parts it can be combined
     * with (mesh frame) */
    const hp_mesh *const *obstacles;
    uint32_t nobstacles;
    /* loop points within this many grid units of the chord of their neighbours are left out
     * (hp_simplify.h); 0 keeps every point. A component that then fails to build, does not
     * render alone, or loses the HP_COMP_PRESPLIT its full form has, is built with every point
     * (hp_preprocess). */
    int32_t simplify_tol;
} hp_pre_input;

/* The tolerance the hand's database is built with: one grid unit (1/4096 mm), the size of the
 * quantisation's own rounding. */
#define HP_PRE_SIMPLIFY_TOL 1

typedef struct hp_pre_stats {
    uint32_t front, loops, folds, folds_skipped;
    uint32_t dropped;        /* loop points left out by the simplification */
    uint32_t unsimplified;   /* 1 when the component was built with every point instead */
    uint32_t split_vertices; /* vertices added where the component's own boundaries meet */
    int32_t through_hub;     /* the anchor_hubs entry a link through both solids ends at, or -1 */
} hp_pre_stats;

/* Quantises a mesh-frame point into view-space grid units; a coordinate beyond the grid (or NaN)
 * becomes INT32_MAX, which the builder refuses. */
void hp_pre_quantise(const double *rot, const double p[3], hp_vertex *out);

int hp_preprocess(const hp_pre_input *in, hp_component **out, hp_pre_anchor **anchors,
                  uint32_t *nanchors, hp_pre_stats *stats, char *err, size_t errlen);

#endif
