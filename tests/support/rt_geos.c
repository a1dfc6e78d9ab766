/* rt_geos.c - see rt_geos.h. */
#include "rt_geos.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

struct rt_geos {
    GEOSContextHandle_t ctx;
    char err[512];
};

static void on_error(const char *fmt, void *user) {
    /* GEOS hands over a finished message as "%s"-style text. */
    rt_geos *g = user;
    snprintf(g->err, sizeof g->err, "%s", fmt);
}

static void on_notice(const char *fmt, void *user) {
    (void)fmt;
    (void)user; /* validity notices are expected for the inputs we repair */
}

rt_geos *rt_geos_new(void) {
    rt_geos *g = calloc(1, sizeof *g);
    if (!g) return NULL;
    g->ctx = GEOS_init_r();
    GEOSContext_setErrorMessageHandler_r(g->ctx, on_error, g);
    GEOSContext_setNoticeMessageHandler_r(g->ctx, on_notice, g);
    return g;
}

void rt_geos_free(rt_geos *g) {
    if (!g) return;
    GEOS_finish_r(g->ctx);
    free(g);
}

GEOSContextHandle_t rt_geos_ctx(rt_geos *g) {
    return g->ctx;
}
const char *rt_geos_error(const rt_geos *g) {
    return g->err;
}

void rt_geos_destroy(rt_geos *g, GEOSGeometry *geom) {
    if (geom) GEOSGeom_destroy_r(g->ctx, geom);
}

GEOSGeometry *rt_geos_empty(rt_geos *g) {
    return GEOSGeom_createEmptyPolygon_r(g->ctx);
}

double rt_geos_area(rt_geos *g, const GEOSGeometry *a) {
    double v = 0;
    if (!a || !GEOSArea_r(g->ctx, a, &v)) return -1;
    return v;
}

/* Largest |coordinate| of a geometry's envelope (0 for an empty one or NULL). */
static double max_abs(rt_geos *g, const GEOSGeometry *a) {
    double b[4] = {0, 0, 0, 0};
    if (!a || GEOSisEmpty_r(g->ctx, a) != 0) return 0;
    if (!GEOSGeom_getXMin_r(g->ctx, a, &b[0]) || !GEOSGeom_getYMin_r(g->ctx, a, &b[1]) ||
        !GEOSGeom_getXMax_r(g->ctx, a, &b[2]) || !GEOSGeom_getYMax_r(g->ctx, a, &b[3]))
        return 0;
    double m = 0;
    for (int i = 0; i < 4; i++) m = fmax(m, fabs(b[i]));
    return m;
}

/*
 * Overlays are snap-rounded on a power-of-two grid, not computed with GEOS's floating overlay.
 * The two sides of a comparison are computed independently (the oracle's GEOS intersection
 * points against the renderer's), so they agree only to the last bits; edges that coincide up
 * to an ulp are exactly where the floating overlay silently mislabels faces (GEOS 3.11
 * returned a whole output triangle twice as the "difference" of two copies of it, and lost a
 * face of five slivers in the campaign's seed 500214062).
 *
 * Snapping moves each vertex by less than a cell, so it changes an area by up to about
 * perimeter * grid: the grid must be fine against the thinnest scene's area, not only its
 * size. A grid of 2^-40 of the largest coordinate was too coarse for long thin triangles near
 * x = -2^20 (seed 800328057: perimeter * grid = 1 against a bounding box of 8e6, and 1.7e-9 of
 * it by chance). 2^-46 of the largest coordinate is the finest grid that keeps the snapped
 * coordinates, as integers of the grid, 7 bits inside a double's precision, where the
 * intersections GEOS computes are accurate to a fraction of a cell (snap-rounding is robust
 * only there).
 */
#define RT_SNAP_BITS 46

/* The snap grid for coordinates up to m in magnitude; 0 (floating overlay) when m is 0. */
static double snap_grid(double m) {
    if (m <= 0) return 0;
    int e;
    frexp(m, &e); /* m < 2^e */
    return ldexp(1.0, e - RT_SNAP_BITS);
}

double rt_geos_symdiff_area(rt_geos *g, const GEOSGeometry *a, const GEOSGeometry *b) {
    if (!a || !b) return -1;
    double grid = snap_grid(fmax(max_abs(g, a), max_abs(g, b)));
    GEOSGeometry *d =
        grid > 0 ? GEOSSymDifferencePrec_r(g->ctx, a, b, grid) : GEOSSymDifference_r(g->ctx, a, b);
    if (!d) return -1;
    double v = rt_geos_area(g, d);
    GEOSGeom_destroy_r(g->ctx, d);
    return v;
}

GEOSGeometry *rt_geos_polygonal(rt_geos *g, GEOSGeometry *in) {
    if (!in) return NULL;
    int t = GEOSGeomTypeId_r(g->ctx, in);
    if (t == GEOS_POLYGON || t == GEOS_MULTIPOLYGON) return in;
    GEOSGeometry *acc = rt_geos_empty(g);
    if (t == GEOS_GEOMETRYCOLLECTION) {
        int n = GEOSGetNumGeometries_r(g->ctx, in);
        for (int i = 0; i < n && acc; i++) {
            const GEOSGeometry *part = GEOSGetGeometryN_r(g->ctx, in, i);
            int pt = GEOSGeomTypeId_r(g->ctx, part);
            if (pt != GEOS_POLYGON && pt != GEOS_MULTIPOLYGON) continue;
            GEOSGeometry *u = GEOSUnion_r(g->ctx, acc, part);
            GEOSGeom_destroy_r(g->ctx, acc);
            acc = u;
        }
    }
    GEOSGeom_destroy_r(g->ctx, in);
    return acc;
}

/* A polygon of one ring (closed here), valid or repaired; NULL-free empty for < 3 points. */
static GEOSGeometry *ring_polygon(rt_geos *g, const double *xy, size_t n, double scale) {
    /* Drop a repeated closing point so that every ring is closed exactly once. */
    while (n > 1 && xy[0] == xy[2 * (n - 1)] && xy[1] == xy[2 * (n - 1) + 1]) n--;
    if (n < 3) return rt_geos_empty(g);
    GEOSCoordSequence *cs = GEOSCoordSeq_create_r(g->ctx, (unsigned)(n + 1), 2);
    if (!cs) return NULL;
    for (size_t i = 0; i <= n; i++) {
        size_t k = i % n;
        GEOSCoordSeq_setXY_r(g->ctx, cs, (unsigned)i, xy[2 * k] * scale, xy[2 * k + 1] * scale);
    }
    GEOSGeometry *lr = GEOSGeom_createLinearRing_r(g->ctx, cs);
    if (!lr) return NULL;
    GEOSGeometry *poly = GEOSGeom_createPolygon_r(g->ctx, lr, NULL, 0);
    if (!poly) return NULL;
    if (GEOSisValid_r(g->ctx, poly) == 1) return poly;
    GEOSGeometry *v = GEOSMakeValid_r(g->ctx, poly);
    GEOSGeom_destroy_r(g->ctx, poly);
    return rt_geos_polygonal(g, v);
}

GEOSGeometry *rt_geos_evenodd(rt_geos *g, const double *const *rings, const size_t *counts,
                              size_t nrings, double scale) {
    GEOSGeometry *acc = rt_geos_empty(g);
    for (size_t r = 0; r < nrings && acc; r++) {
        GEOSGeometry *p = ring_polygon(g, rings[r], counts[r], scale);
        if (!p) {
            GEOSGeom_destroy_r(g->ctx, acc);
            return NULL;
        }
        GEOSGeometry *x = rt_geos_polygonal(g, GEOSSymDifference_r(g->ctx, acc, p));
        GEOSGeom_destroy_r(g->ctx, acc);
        GEOSGeom_destroy_r(g->ctx, p);
        acc = x;
    }
    return acc;
}

GEOSGeometry *rt_geos_poly(rt_geos *g, const rt_poly *p) {
    double **rings = calloc(p->nrings ? p->nrings : 1, sizeof *rings);
    size_t *counts = calloc(p->nrings ? p->nrings : 1, sizeof *counts);
    for (size_t r = 0; r < p->nrings; r++) {
        rings[r] = malloc((2 * p->rings[r].n + 1) * sizeof **rings);
        for (size_t k = 0; k < 2 * p->rings[r].n; k++) rings[r][k] = p->rings[r].xy[k];
        counts[r] = p->rings[r].n;
    }
    GEOSGeometry *out = rt_geos_evenodd(g, (const double *const *)rings, counts, p->nrings, 1.0);
    for (size_t r = 0; r < p->nrings; r++) free(rings[r]);
    free(rings);
    free(counts);
    return out;
}

GEOSGeometry *rt_geos_result_polygon(rt_geos *g, const hp_result *res, uint32_t polygon) {
    const hp_polygon *pg = &res->polygons[polygon];
    const double **rings = calloc(pg->ring_count ? pg->ring_count : 1, sizeof *rings);
    size_t *counts = calloc(pg->ring_count ? pg->ring_count : 1, sizeof *counts);
    for (uint32_t r = 0; r < pg->ring_count; r++) {
        const hp_ring *ring = &res->rings[pg->ring_first + r];
        rings[r] = &res->xy[2 * (size_t)ring->first];
        counts[r] = ring->count;
    }
    GEOSGeometry *out = rt_geos_evenodd(g, rings, counts, pg->ring_count, 1.0);
    free(rings);
    free(counts);
    return out;
}

GEOSGeometry *rt_geos_result(rt_geos *g, const hp_result *res, int32_t surface) {
    GEOSGeometry *acc = rt_geos_empty(g);
    for (uint32_t p = 0; p < res->npolygons && acc; p++) {
        if (surface != HP_NONE && res->polygons[p].surface != surface) continue;
        GEOSGeometry *pg = rt_geos_result_polygon(g, res, p);
        if (!pg) {
            GEOSGeom_destroy_r(g->ctx, acc);
            return NULL;
        }
        GEOSGeometry *u = rt_geos_polygonal(g, GEOSUnion_r(g->ctx, acc, pg));
        GEOSGeom_destroy_r(g->ctx, acc);
        GEOSGeom_destroy_r(g->ctx, pg);
        acc = u;
    }
    return acc;
}

GEOSGeometry **rt_geos_visible(rt_geos *g, const rt_flat *s) {
    size_t n = s->npolys;
    GEOSGeometry **vis = calloc(n ? n : 1, sizeof *vis);
    GEOSGeometry **own = calloc(n ? n : 1, sizeof *own);
    size_t *order = malloc((n ? n : 1) * sizeof *order);
    for (size_t i = 0; i < n; i++) {
        own[i] = rt_geos_poly(g, &s->polys[i]);
        order[i] = i;
    }
    /* Nearest first (insertion sort: scenes are small). */
    for (size_t i = 1; i < n; i++)
        for (size_t j = i; j > 0 && s->polys[order[j]].z > s->polys[order[j - 1]].z; j--) {
            size_t t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    /* Snap-rounded overlays, as in rt_geos_symdiff_area: the floating overlay of many thin
     * slivers can lose a face outright (seed 500214062 of the campaign: a visible region 0.92
     * too large, where exact rational areas agree with the renderer). */
    double m = 0;
    for (size_t i = 0; i < n; i++) m = fmax(m, max_abs(g, own[i]));
    double grid = snap_grid(m);
    GEOSGeometry *nearer = rt_geos_empty(g);
    int ok = 1;
    for (size_t a = 0; a < n && ok;) {
        size_t b = a; /* a group of equal depth: none hides another */
        while (b < n && s->polys[order[b]].z == s->polys[order[a]].z) b++;
        for (size_t k = a; k < b && ok; k++) {
            size_t i = order[k];
            /* GEOS's floating overlay can leave collapsed slivers as lines beside the area */
            vis[i] = own[i]
                         ? rt_geos_polygonal(g, GEOSDifferencePrec_r(g->ctx, own[i], nearer, grid))
                         : NULL;
            ok = vis[i] != NULL;
        }
        for (size_t k = a; k < b && ok; k++) {
            /* snapping can collapse a sliver of the union into a line */
            GEOSGeometry *u =
                rt_geos_polygonal(g, GEOSUnionPrec_r(g->ctx, nearer, own[order[k]], grid));
            GEOSGeom_destroy_r(g->ctx, nearer);
            nearer = u;
            ok = u != NULL;
        }
        a = b;
    }
    rt_geos_destroy(g, nearer);
    for (size_t i = 0; i < n; i++) rt_geos_destroy(g, own[i]);
    free(own);
    free(order);
    if (!ok) {
        rt_geos_visible_free(g, vis, n);
        return NULL;
    }
    return vis;
}

void rt_geos_visible_free(rt_geos *g, GEOSGeometry **v, size_t n) {
    if (!v) return;
    for (size_t i = 0; i < n; i++) rt_geos_destroy(g, v[i]);
    free(v);
}

double rt_flat_bbox_area(const rt_flat *s) {
    int32_t bb[4];
    rt_flat_bbox(s, bb);
    double a = (double)(bb[2] - bb[0]) * (double)(bb[3] - bb[1]);
    return a >= 1 ? a : 1;
}

/*
 * The polygons of one surface are disjoint in area (their areas add up to their union's) and
 * each is one connected region (as many parts in the union as polygons). With every surface
 * equal to its expected region, and those disjoint, polygons of different surfaces cannot
 * overlap either: that pairwise check of rt_check_result is implied.
 */
static int same_surface_checks(rt_geos *g, const hp_result *res, int32_t sf,
                               const GEOSGeometry *got, double limit, char *msg, size_t msglen) {
    double sum = 0;
    uint32_t n = 0;
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        if (pg->surface != sf) continue;
        for (uint32_t r = 0; r < pg->ring_count; r++) { /* signed: holes are clockwise */
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            const double *q = &res->xy[2 * (size_t)ring->first];
            for (uint32_t k = 0; k < ring->count; k++) {
                uint32_t j = (k + 1) % ring->count;
                sum += 0.5 * (q[2 * k] * q[2 * j + 1] - q[2 * j] * q[2 * k + 1]);
            }
        }
        n++;
    }
    double u = rt_geos_area(g, got);
    int parts = GEOSisEmpty_r(g->ctx, got) == 1 ? 0 : GEOSGetNumGeometries_r(g->ctx, got);
    if (u < 0 || parts < 0) {
        snprintf(msg, msglen, "surface %d: GEOS failed: %s", (int)sf, g->err);
        return -1;
    }
    if (sum - u > limit) {
        snprintf(msg, msglen, "surface %d: its polygons overlap in area %.6g", (int)sf, sum - u);
        return 0;
    }
    if ((uint32_t)parts != n) {
        snprintf(msg, msglen,
                 "surface %d: %u polygons form %d connected regions (polygons sharing an edge "
                 "should be one)",
                 (int)sf, n, parts);
        return 0;
    }
    return 1;
}

int rt_geos_oracle(rt_geos *g, const rt_flat *s, const hp_result *res, rt_oracle *o, char *msg,
                   size_t msglen) {
    GEOSGeometry **vis = rt_geos_visible(g, s);
    if (!vis) {
        snprintf(msg, msglen, "GEOS failed on the expected regions: %s", g->err);
        return -1;
    }
    int32_t nsurf = 0;
    for (size_t i = 0; i < s->npolys; i++)
        if (s->polys[i].surface + 1 > nsurf) nsurf = s->polys[i].surface + 1;
    for (uint32_t p = 0; p < res->npolygons; p++)
        if (res->polygons[p].surface + 1 > nsurf) nsurf = res->polygons[p].surface + 1;
    double bbox = rt_flat_bbox_area(s), worst = 0;
    int rc = 1;
    o->worst = HP_NONE;
    for (int32_t sf = 0; sf < nsurf && rc >= 0; sf++) {
        GEOSGeometry *want = rt_geos_empty(g);
        for (size_t i = 0; i < s->npolys && want; i++) {
            if (s->polys[i].surface != sf) continue;
            GEOSGeometry *u = rt_geos_polygonal(g, GEOSUnion_r(g->ctx, want, vis[i]));
            GEOSGeom_destroy_r(g->ctx, want);
            want = u;
        }
        GEOSGeometry *got = rt_geos_result(g, res, sf);
        if (want && got && rc == 1)
            rc = same_surface_checks(g, res, sf, got, o->tol * bbox, msg, msglen);
        double d = want && got ? rt_geos_symdiff_area(g, want, got) : -1;
        if (d < 0) {
            snprintf(msg, msglen, "GEOS failed comparing surface %d: %s", (int)sf, g->err);
            rc = -1;
        } else {
            double rel = d / bbox;
            if (rel > o->max_rel) o->max_rel = rel;
            if (rel > worst) worst = rel, o->worst = sf;
            if (rel > o->tol && rc == 1) {
                snprintf(msg, msglen,
                         "surface %d: visible region differs from the oracle: symmetric "
                         "difference %.6g (%.3g of the bbox; expected area %.6g, got %.6g)",
                         (int)sf, d, rel, rt_geos_area(g, want), rt_geos_area(g, got));
                rc = 0;
            }
        }
        rt_geos_destroy(g, want);
        rt_geos_destroy(g, got);
    }
    rt_geos_visible_free(g, vis, s->npolys);
    return rc;
}

static GEOSGeometry *ring_line(rt_geos *g, const rt_ring *r) {
    GEOSCoordSequence *cs = GEOSCoordSeq_create_r(g->ctx, (unsigned)r->n + 1, 2);
    if (!cs) return NULL;
    for (size_t k = 0; k <= r->n; k++)
        GEOSCoordSeq_setXY_r(g->ctx, cs, (unsigned)k, r->xy[2 * (k % r->n)],
                             r->xy[2 * (k % r->n) + 1]);
    return GEOSGeom_createLineString_r(g->ctx, cs);
}

/* Points of a ring without consecutive repeats (the builder drops them). */
static size_t distinct_points(const rt_ring *r) {
    size_t n = 0;
    for (size_t k = 0; k < r->n; k++) {
        size_t j = (k + 1) % r->n;
        if (r->xy[2 * k] != r->xy[2 * j] || r->xy[2 * k + 1] != r->xy[2 * j + 1]) n++;
    }
    return n;
}

int rt_geos_flat_valid(rt_geos *g, const rt_flat *s, char *why, size_t whylen) {
    for (size_t i = 0; i < s->npolys; i++) {
        const rt_poly *p = &s->polys[i];
        double want = 0;
        GEOSGeometry **lines = calloc(p->nrings ? p->nrings : 1, sizeof *lines);
        int rc = 1;
        for (size_t r = 0; r < p->nrings && rc == 1; r++) {
            const rt_ring *ring = &p->rings[r];
            if (ring->open) {
                snprintf(why, whylen, "polygon %zu ring %zu: not closed", i, r);
                rc = 0;
            } else if (distinct_points(ring) < 3) {
                snprintf(why, whylen, "polygon %zu ring %zu: fewer than 3 distinct points", i, r);
                rc = 0;
            } else if (!(lines[r] = ring_line(g, ring))) {
                rc = -1;
            } else if (GEOSisSimple_r(g->ctx, lines[r]) != 1) {
                snprintf(why, whylen, "polygon %zu ring %zu: not simple", i, r);
                rc = 0;
            } else {
                double a = (double)rt_ring_area2(ring->xy, ring->n) / 2;
                if (a == 0) {
                    snprintf(why, whylen, "polygon %zu ring %zu: zero area", i, r);
                    rc = 0;
                }
                want += ring->hole ? -fabs(a) : fabs(a);
            }
        }
        for (size_t a = 0; a < p->nrings && rc == 1; a++)
            for (size_t b = a + 1; b < p->nrings && rc == 1; b++) {
                GEOSGeometry *x = GEOSIntersection_r(g->ctx, lines[a], lines[b]);
                double len = 0; /* (an empty result may still be typed as a line) */
                if (!x) {
                    rc = -1;
                } else if (GEOSLength_r(g->ctx, x, &len) && len > 0) {
                    snprintf(why, whylen, "polygon %zu rings %zu and %zu share a segment", i, a, b);
                    rc = 0;
                }
                rt_geos_destroy(g, x);
            }
        if (rc == 1) {
            GEOSGeometry *eo = rt_geos_poly(g, p);
            double got = eo ? rt_geos_area(g, eo) : -1;
            rt_geos_destroy(g, eo);
            if (got < 0) {
                rc = -1;
            } else if (fabs(got - want) > 1e-9 * fabs(want) + 1e-9) {
                snprintf(why, whylen,
                         "polygon %zu: rings overlap or a hole is not inside one outer ring "
                         "(even-odd area %.17g, outer minus holes %.17g)",
                         i, got, want);
                rc = 0;
            }
        }
        for (size_t r = 0; r < p->nrings; r++) rt_geos_destroy(g, lines[r]);
        free(lines);
        if (rc != 1) {
            if (rc < 0) snprintf(why, whylen, "polygon %zu: GEOS failed: %s", i, g->err);
            return rc;
        }
    }
    return 1;
}
