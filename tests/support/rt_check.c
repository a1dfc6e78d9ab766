/* rt_check.c - see rt_check.h. */
#include "rt_check.h"

#include <stdlib.h>
#include <string.h>

typedef struct pt {
    double x, y;
} pt;

/*
 * Orientation sign of (a, b, c). Output points are doubles of modest range; 113-bit quad
 * arithmetic makes the products exact enough that a tolerance is not needed.
 */
static int orient(pt a, pt b, pt c) {
    __float128 d = ((__float128)b.x - a.x) * ((__float128)c.y - a.y) -
                   ((__float128)b.y - a.y) * ((__float128)c.x - a.x);
    return (d > 0) - (d < 0);
}

static int on_segment(pt a, pt b, pt p) { /* p collinear with a-b: inside its box? */
    return (p.x >= (a.x < b.x ? a.x : b.x)) && (p.x <= (a.x > b.x ? a.x : b.x)) &&
           (p.y >= (a.y < b.y ? a.y : b.y)) && (p.y <= (a.y > b.y ? a.y : b.y));
}

/* Closed segments a-b and c-d share at least one point. */
static int seg_touch(pt a, pt b, pt c, pt d) {
    int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (o1 * o2 < 0 && o3 * o4 < 0) return 1;
    if (o1 == 0 && on_segment(a, b, c)) return 1;
    if (o2 == 0 && on_segment(a, b, d)) return 1;
    if (o3 == 0 && on_segment(c, d, a)) return 1;
    if (o4 == 0 && on_segment(c, d, b)) return 1;
    return 0;
}

static int pt_less(pt a, pt b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

static int cmp_pt(const void *pa, const void *pb) {
    const pt *a = pa, *b = pb;
    return pt_less(*a, *b) ? -1 : pt_less(*b, *a) ? 1 : 0;
}

typedef struct seg {
    double xmin, xmax;
    size_t i;
} seg;

static int cmp_seg(const void *pa, const void *pb) {
    const seg *a = pa, *b = pb;
    return (a->xmin > b->xmin) - (a->xmin < b->xmin);
}

static double ring_area2(const pt *p, size_t n) {
    double a = 0;
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        a += p[i].x * p[j].y - p[j].x * p[i].y;
    }
    return a;
}

/*
 * Sign of the ring's area, exact: a product of two doubles is exact in quad precision, and the
 * products are summed into a nonoverlapping expansion of quads (Knuth's two-sum), whose largest
 * term has the sign of the sum. A plain floating sum says 0 for slivers of 1e-10 at 1e6.
 */
static int ring_area_sign(const pt *p, size_t n) {
    /* the renderer's doubles are multiples of 2^-96 below 2^20 (hp_render.h's grid), so the
     * products span fewer than 300 bits and so does the expansion, term by term */
    enum { EXP_MAX = 300 };
    __float128 h[EXP_MAX + 1];
    int m = 0;
    for (size_t i = 0; i < 2 * n; i++) {
        size_t a = i / 2, b = (a + 1) % n;
        __float128 q = i % 2 ? -(__float128)p[b].x * p[a].y : (__float128)p[a].x * p[b].y;
        int k = 0;
        for (int t = 0; t < m; t++) {
            __float128 s = q + h[t], bv = s - q, av = s - bv, err = (q - av) + (h[t] - bv);
            q = s;
            if (err != 0) h[k++] = err;
        }
        if (q != 0) h[k++] = q;
        m = k < EXP_MAX ? k : EXP_MAX;
    }
    return m ? (h[m - 1] > 0 ? 1 : -1) : 0;
}

/* 1 if the ring is simple: no repeated vertex, no two edges meeting except neighbours. */
static int ring_simple(const pt *p, size_t n, char *why, size_t whylen) {
    pt *s = malloc(n * sizeof *s);
    memcpy(s, p, n * sizeof *s);
    qsort(s, n, sizeof *s, cmp_pt);
    for (size_t i = 1; i < n; i++)
        if (s[i].x == s[i - 1].x && s[i].y == s[i - 1].y) {
            snprintf(why, whylen, "repeated vertex (%.17g, %.17g)", s[i].x, s[i].y);
            free(s);
            return 0;
        }
    free(s);
    /* Sweep the edges by x so that only edges with overlapping x ranges are compared. */
    seg *e = malloc(n * sizeof *e);
    for (size_t i = 0; i < n; i++) {
        pt a = p[i], b = p[(i + 1) % n];
        e[i] = (seg){a.x < b.x ? a.x : b.x, a.x < b.x ? b.x : a.x, i};
    }
    qsort(e, n, sizeof *e, cmp_seg);
    int ok = 1;
    for (size_t u = 0; u < n && ok; u++)
        for (size_t v = u + 1; v < n && e[v].xmin <= e[u].xmax && ok; v++) {
            size_t i = e[u].i, j = e[v].i;
            pt a = p[i], b = p[(i + 1) % n], c = p[j], d = p[(j + 1) % n];
            if ((i + 1) % n == j || (j + 1) % n == i) {
                /* Neighbours share one vertex; they must not fold back onto each other. */
                pt shared = (i + 1) % n == j ? b : a;
                pt x = (i + 1) % n == j ? a : b, y = (i + 1) % n == j ? d : c;
                if (n > 2 && orient(x, shared, y) == 0 &&
                    (x.x - shared.x) * (y.x - shared.x) + (x.y - shared.y) * (y.y - shared.y) > 0) {
                    snprintf(why, whylen, "edges %zu and %zu fold back at (%.17g, %.17g)", i, j,
                             shared.x, shared.y);
                    ok = 0;
                }
                continue;
            }
            if (seg_touch(a, b, c, d)) {
                snprintf(why, whylen, "edges %zu and %zu meet (near (%.17g, %.17g))", i, j, c.x,
                         c.y);
                ok = 0;
            }
        }
    free(e);
    return ok;
}

int rt_check_rings(const hp_result *res, char *msg, size_t msglen) {
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        if (pg->ring_count == 0) {
            snprintf(msg, msglen, "polygon %u: no rings", p);
            return 0;
        }
        if (pg->ring_first + pg->ring_count > res->nrings) {
            snprintf(msg, msglen, "polygon %u: rings beyond the result", p);
            return 0;
        }
        for (uint32_t r = 0; r < pg->ring_count; r++) {
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            if (ring->first + (uint64_t)ring->count > res->npoints) {
                snprintf(msg, msglen, "polygon %u ring %u: points beyond the result", p, r);
                return 0;
            }
            const pt *q = (const pt *)&res->xy[2 * (size_t)ring->first];
            size_t n = ring->count;
            char why[200];
            if (n < 3) {
                snprintf(msg, msglen, "polygon %u ring %u: %zu points", p, r, n);
                return 0;
            }
            if (q[0].x == q[n - 1].x && q[0].y == q[n - 1].y) {
                snprintf(msg, msglen, "polygon %u ring %u: last point repeats the first", p, r);
                return 0;
            }
            if (!ring_simple(q, n, why, sizeof why)) {
                snprintf(msg, msglen, "polygon %u ring %u: not simple: %s", p, r, why);
                return 0;
            }
            int sign = ring_area_sign(q, n);
            if (r == 0 ? sign <= 0 : sign >= 0) { /* the floating area, for the message only */
                snprintf(msg, msglen, "polygon %u ring %u: %s ring has signed area %.6g", p, r,
                         r == 0 ? "outer" : "hole", ring_area2(q, n) / 2);
                return 0;
            }
            for (size_t k = 1; k < n; k++)
                if (pt_less(q[k], q[0])) {
                    snprintf(msg, msglen,
                             "polygon %u ring %u: does not start at its smallest "
                             "vertex",
                             p, r);
                    return 0;
                }
        }
        if (p > 0) {
            const hp_polygon *pp = &res->polygons[p - 1];
            pt a = *(const pt *)&res->xy[2 * (size_t)res->rings[pp->ring_first].first];
            pt b = *(const pt *)&res->xy[2 * (size_t)res->rings[pg->ring_first].first];
            /* Equal smallest vertices (regions touching there) may come in either order. */
            if (pp->surface > pg->surface || (pp->surface == pg->surface && pt_less(b, a))) {
                snprintf(msg, msglen,
                         "polygons %u and %u: not sorted by (surface, smallest "
                         "vertex)",
                         p - 1, p);
                return 0;
            }
        }
    }
    return 1;
}

/* The polygon as shell + holes, to let GEOS judge that the holes lie inside the shell. */
static GEOSGeometry *shell_holes(rt_geos *g, const hp_result *res, uint32_t p) {
    GEOSContextHandle_t ctx = rt_geos_ctx(g);
    const hp_polygon *pg = &res->polygons[p];
    GEOSGeometry **rings = malloc(pg->ring_count * sizeof *rings);
    for (uint32_t r = 0; r < pg->ring_count; r++) {
        const hp_ring *ring = &res->rings[pg->ring_first + r];
        GEOSCoordSequence *cs = GEOSCoordSeq_create_r(ctx, ring->count + 1, 2);
        for (uint32_t k = 0; k <= ring->count; k++) {
            const double *q = &res->xy[2 * (size_t)(ring->first + k % ring->count)];
            GEOSCoordSeq_setXY_r(ctx, cs, k, q[0], q[1]);
        }
        rings[r] = GEOSGeom_createLinearRing_r(ctx, cs);
    }
    GEOSGeometry *poly = GEOSGeom_createPolygon_r(
        ctx, rings[0], pg->ring_count > 1 ? rings + 1 : NULL, pg->ring_count - 1);
    free(rings);
    return poly;
}

/* Polygon p as a GEOS polygon in *out (NULL if GEOS failed), checked valid by GEOS. */
static int polygon_valid(rt_geos *g, const hp_result *res, uint32_t p, GEOSGeometry **out,
                         char *msg, size_t msglen) {
    GEOSContextHandle_t ctx = rt_geos_ctx(g);
    GEOSGeometry *sh = *out = shell_holes(g, res, p);
    if (!sh) {
        snprintf(msg, msglen, "polygon %u: GEOS could not build it: %s", p, rt_geos_error(g));
        return -1;
    }
    if (GEOSisValid_r(ctx, sh) == 1) return 1;
    char *reason = GEOSisValidReason_r(ctx, sh);
    snprintf(msg, msglen,
             "polygon %u: not a valid polygon (holes outside or crossing the outer ring?): %s", p,
             reason ? reason : "?");
    GEOSFree_r(ctx, reason);
    return 0;
}

int rt_check_valid(rt_geos *g, const hp_result *res, char *msg, size_t msglen) {
    int rc = rt_check_rings(res, msg, msglen);
    for (uint32_t p = 0; p < res->npolygons && rc == 1; p++) {
        GEOSGeometry *sh = NULL;
        rc = polygon_valid(g, res, p, &sh, msg, msglen);
        rt_geos_destroy(g, sh);
    }
    return rc;
}

int rt_check_result(rt_geos *g, const hp_result *res, const GEOSGeometry *footprint,
                    double bbox_area, double tol, char *msg, size_t msglen) {
    int rc = rt_check_rings(res, msg, msglen);
    if (rc != 1) return rc;
    GEOSContextHandle_t ctx = rt_geos_ctx(g);
    double limit = tol * (bbox_area > 1 ? bbox_area : 1);
    uint32_t n = res->npolygons;
    GEOSGeometry **geo = calloc(n ? n : 1, sizeof *geo);
    double(*env)[4] = calloc(n ? n : 1, sizeof *env);
    rc = 1;
    for (uint32_t p = 0; p < n && rc == 1; p++) {
        GEOSGeometry *sh = NULL;
        rc = polygon_valid(g, res, p, &sh, msg, msglen);
        if (!sh) break;
        geo[p] = sh;
        const hp_polygon *pg = &res->polygons[p];
        const hp_ring *outer = &res->rings[pg->ring_first];
        env[p][0] = env[p][2] = res->xy[2 * (size_t)outer->first];
        env[p][1] = env[p][3] = res->xy[2 * (size_t)outer->first + 1];
        for (uint32_t k = 0; k < outer->count; k++) {
            const double *q = &res->xy[2 * (size_t)(outer->first + k)];
            if (q[0] < env[p][0]) env[p][0] = q[0];
            if (q[1] < env[p][1]) env[p][1] = q[1];
            if (q[0] > env[p][2]) env[p][2] = q[0];
            if (q[1] > env[p][3]) env[p][3] = q[1];
        }
    }
    /* Pairwise disjoint in area (whatever the surfaces). */
    for (uint32_t a = 0; a < n && rc == 1; a++)
        for (uint32_t b = a + 1; b < n && rc == 1; b++) {
            if (env[a][0] >= env[b][2] || env[b][0] >= env[a][2] || env[a][1] >= env[b][3] ||
                env[b][1] >= env[a][3])
                continue;
            GEOSGeometry *x = GEOSIntersection_r(ctx, geo[a], geo[b]);
            double ar = x ? rt_geos_area(g, x) : -1;
            rt_geos_destroy(g, x);
            if (ar < 0) {
                snprintf(msg, msglen, "polygons %u, %u: GEOS failed: %s", a, b, rt_geos_error(g));
                rc = -1;
            } else if (ar > limit) {
                snprintf(msg, msglen,
                         "polygons %u (surface %d) and %u (surface %d) overlap in "
                         "area %.6g",
                         a, (int)res->polygons[a].surface, b, (int)res->polygons[b].surface, ar);
                rc = 0;
            }
        }
    /* One polygon per connected region: same-surface polygons may touch only at points. */
    for (uint32_t a = 0; a < n && rc == 1;) {
        uint32_t b = a;
        while (b < n && res->polygons[b].surface == res->polygons[a].surface) b++;
        GEOSGeometry *u = rt_geos_empty(g);
        for (uint32_t k = a; k < b && u; k++) {
            GEOSGeometry *v = GEOSUnion_r(ctx, u, geo[k]);
            GEOSGeom_destroy_r(ctx, u);
            u = v;
        }
        int parts = u ? GEOSGetNumGeometries_r(ctx, u) : -1;
        rt_geos_destroy(g, u);
        if (parts >= 0 && (uint32_t)parts != b - a) {
            snprintf(msg, msglen,
                     "surface %d: %u polygons form %d connected regions (polygons "
                     "sharing an edge should be one)",
                     (int)res->polygons[a].surface, b - a, parts);
            rc = 0;
        }
        a = b;
    }
    if (rc == 1 && footprint) {
        GEOSGeometry *all = rt_geos_result(g, res, HP_NONE);
        double d = rt_geos_symdiff_area(g, all, footprint);
        rt_geos_destroy(g, all);
        if (d < 0) {
            snprintf(msg, msglen, "union of the output: GEOS failed: %s", rt_geos_error(g));
            rc = -1;
        } else if (d > limit) {
            snprintf(msg, msglen,
                     "the union of the output differs from the union of the "
                     "footprints by area %.6g",
                     d);
            rc = 0;
        }
    }
    for (uint32_t p = 0; p < n; p++) rt_geos_destroy(g, geo[p]);
    free(geo);
    free(env);
    return rc;
}

int rt_check_flat(rt_geos *g, const rt_flat *s, const hp_result *res, double tol, char *msg,
                  size_t msglen) {
    GEOSGeometry *fp = rt_geos_empty(g);
    for (size_t i = 0; i < s->npolys && fp; i++) {
        GEOSGeometry *p = rt_geos_poly(g, &s->polys[i]);
        GEOSGeometry *u = p ? rt_geos_polygonal(g, GEOSUnion_r(rt_geos_ctx(g), fp, p)) : NULL;
        rt_geos_destroy(g, p);
        rt_geos_destroy(g, fp);
        fp = u;
    }
    if (!fp) {
        snprintf(msg, msglen, "footprint: GEOS failed: %s", rt_geos_error(g));
        return -1;
    }
    int rc = rt_check_result(g, res, fp, rt_flat_bbox_area(s), tol, msg, msglen);
    rt_geos_destroy(g, fp);
    return rc;
}
