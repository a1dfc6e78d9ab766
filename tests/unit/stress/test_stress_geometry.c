/*
 * test_stress_geometry.c - stiff flat scenes, each against the GEOS oracle, the output
 * invariants and (for small scenes) an exact oracle of the output vertices: every output vertex
 * is an input vertex or the exact rational crossing of two input edges rounded to double, and
 * every proper crossing of the front polygon's boundary with another's is an output vertex
 * unless no output ring turns there: then it must lie inside a straight edge of the output (the
 * renderer leaves out points where every ring goes straight through, such as a crossing under
 * an edge two regions share). Cases: nearly parallel crossings down to the grid's angular
 * resolution (2^-20), crossings far from every grid point, a vertex exactly on another curve's
 * vertex or edge and one grid unit away, 10,000 curves through one point (exact expected output),
 * collinear overlaps of several components at different depths along slanted, horizontal and
 * vertical lines, and coordinates at the extremes of the grid.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_test.h"
#include "rt_case.h"
#include "st_util.h"

#define TOL 1e-9
#define M HP_GRID_MAX

static rt_geos *geos;
static hp_renderer *renderer;
static rt_oracle oracle = {.tol = TOL};
static uint64_t rng = 20261213;
static size_t exact_checked, crossings_found;

/* ---- the exact vertex oracle ------------------------------------------------------------- */

typedef struct cand {
    double x, y; /* rounded, for the search */
    __int128 X, Y, W;
} cand;

static int cand_cmp(const void *a, const void *b) {
    const cand *p = a, *q = b;
    return (p->x > q->x) - (p->x < q->x);
}

typedef struct edge {
    int32_t a[2], b[2];
    size_t poly;
    int aux; /* an auxiliary curve's segment: its crossings may show as collinear vertices */
} edge;

static int border_aux; /* the scene's aux curves follow expect_ok_border's path */

/* The auxiliary polyline of a ring as built (rt_flat's, or the border path). */
static size_t ring_aux(const rt_flat *s, const rt_poly *p, const rt_ring *r, hp_vertex out[3]) {
    if (!border_aux) {
        rt_flat_ring_aux(s, p, r, out);
        return 3;
    }
    size_t m = 0;
    for (size_t k = 1; k < r->n; k++)
        if (r->xy[2 * k] < r->xy[2 * m] ||
            (r->xy[2 * k] == r->xy[2 * m] && r->xy[2 * k + 1] < r->xy[2 * m + 1]))
            m = k;
    out[0] = (hp_vertex){r->xy[2 * m], r->xy[2 * m + 1], p->z};
    out[1] = (hp_vertex){-M, r->xy[2 * m + 1], p->z - 2};
    out[2] = (hp_vertex){-M, -M, 0};
    return 3;
}

static edge *edges_of(const rt_flat *s, size_t *n) {
    size_t cnt = 0;
    for (size_t i = 0; i < s->npolys; i++)
        for (size_t j = 0; j < s->polys[i].nrings; j++) cnt += s->polys[i].rings[j].n + 2;
    edge *e = malloc((cnt ? cnt : 1) * sizeof *e);
    *n = 0;
    for (size_t i = 0; i < s->npolys; i++)
        for (size_t j = 0; j < s->polys[i].nrings; j++) {
            const rt_ring *r = &s->polys[i].rings[j];
            for (size_t k = 0; k < r->n; k++) {
                const int32_t *a = &r->xy[2 * k], *b = &r->xy[2 * ((k + 1) % r->n)];
                e[(*n)++] = (edge){{a[0], a[1]}, {b[0], b[1]}, i, 0};
            }
            hp_vertex aux[3];
            size_t na = ring_aux(s, &s->polys[i], r, aux);
            for (size_t k = 0; k + 1 < na; k++)
                if (aux[k].x != aux[k + 1].x || aux[k].y != aux[k + 1].y)
                    e[(*n)++] = (edge){{aux[k].x, aux[k].y}, {aux[k + 1].x, aux[k + 1].y}, i, 1};
        }
    return e;
}

/* Whether (x, y) lies strictly inside a straight edge of an output ring (within rounding). */
static int inside_output_edge(const hp_result *res, double x, double y) {
    for (uint32_t g = 0; g < res->nrings; g++) {
        const hp_ring *r = &res->rings[g];
        for (uint32_t i = 0; i < r->count; i++) {
            const double *a = &res->xy[2 * (r->first + i)];
            const double *b = &res->xy[2 * (r->first + (i + 1) % r->count)];
            double dx = b[0] - a[0], dy = b[1] - a[1], px = x - a[0], py = y - a[1];
            double len2 = dx * dx + dy * dy, t = px * dx + py * dy;
            double scale = fabs(a[0]) + fabs(a[1]) + fabs(b[0]) + fabs(b[1]) + 1;
            if (len2 == 0 || t <= 0 || t >= len2) continue;
            if (fabs(px * dy - py * dx) <= 1e-12 * scale * sqrt(len2)) return 1;
        }
    }
    return 0;
}

static int found_vertex(const hp_result *res, const cand *c) {
    for (uint32_t k = 0; k < res->npoints; k++)
        if (st_is_rational(res->xy[2 * k], c->X, c->W) &&
            st_is_rational(res->xy[2 * k + 1], c->Y, c->W))
            return 1;
    return 0;
}

/* front: the polygon with the largest z; its crossings with the others must all appear. */
static void exact_vertices(const rt_flat *s, const hp_result *res, const char *name) {
    size_t ne;
    edge *e = edges_of(s, &ne);
    size_t front = 0;
    for (size_t i = 1; i < s->npolys; i++)
        if (s->polys[i].z > s->polys[front].z) front = i;
    cand *c = malloc((ne * ne / 2 + ne + 1) * sizeof *c);
    size_t nc = 0;
    for (size_t i = 0; i < ne; i++) /* every input vertex (each edge's start) */
        c[nc++] = (cand){e[i].a[0], e[i].a[1], e[i].a[0], e[i].a[1], 1};
    for (size_t i = 0; i < ne; i++)
        for (size_t j = i + 1; j < ne; j++) {
            if (e[i].aux && e[j].aux) continue;
            if (e[i].poly == e[j].poly && !e[i].aux && !e[j].aux) continue;
            cand k;
            if (!st_cross(e[i].a, e[i].b, e[j].a, e[j].b, &k.X, &k.Y, &k.W)) continue;
            k.x = (double)k.X / (double)k.W, k.y = (double)k.Y / (double)k.W;
            crossings_found++;
            if (!e[i].aux && !e[j].aux && (e[i].poly == front || e[j].poly == front))
                CHECKF(found_vertex(res, &k) || inside_output_edge(res, k.x, k.y),
                       "%s: crossing (%.17g, %.17g) of the front polygon "
                       "missing from the output",
                       name, k.x, k.y);
            c[nc++] = k;
        }
    qsort(c, nc, sizeof *c, cand_cmp);
    for (uint32_t p = 0; p < res->npoints; p++) {
        double x = res->xy[2 * p], y = res->xy[2 * p + 1];
        size_t lo = 0, hi = nc; /* first candidate with c.x >= x - 1e-6 |x| - 1e-9 */
        double slack = 1e-6 * fabs(x) + 1e-9;
        while (lo < hi) {
            size_t mid = (lo + hi) / 2;
            if (c[mid].x < x - slack)
                lo = mid + 1;
            else
                hi = mid;
        }
        int ok = 0;
        for (size_t k = lo; k < nc && c[k].x <= x + slack && !ok; k++)
            ok = st_is_rational(x, c[k].X, c[k].W) && st_is_rational(y, c[k].Y, c[k].W);
        CHECKF(ok,
               "%s: output vertex (%.17g, %.17g) is neither an input vertex nor a rounded "
               "crossing",
               name, x, y);
        exact_checked++;
    }
    free(c);
    free(e);
}

/* GEOS oracle + invariants (+ the painter's raster); with `exact`, the vertex oracle too. */
static void expect_ok(rt_flat *s, const char *name, int exact) {
    int failed_before = hp_test_fail;
    rt_case_result cr;
    oracle.raster = exact ? 64 : 0;
    int st = rt_case_run(geos, renderer, s, 0, &oracle, &cr);
    CHECKF(st == RT_OK, "%s: %s failed: %s", name, rt_stage_name(st), cr.msg);
    if (st == RT_OK && exact) {
        rt_built b;
        char err[256];
        REQUIRE(rt_flat_build(s, 0, &b, err, sizeof err) == 0);
        hp_result res;
        REQUIRE(hp_render(renderer, &b.scene, HP_RENDER_SELF_CHECK, &res, err, sizeof err) == 0);
        exact_vertices(s, &res, name);
        rt_built_free(&b);
    }
    if (hp_test_fail > failed_before && getenv("ST_SAVE_DIR")) { /* a reproducer to inspect */
        char path[512];
        snprintf(path, sizeof path, "%s/%s.json", getenv("ST_SAVE_DIR"), name);
        rt_flat_save(path, s, 0);
    }
    rt_flat_free(s);
}

static void quad(rt_flat *s, const int32_t q[8]) {
    int32_t r[8];
    memcpy(r, q, sizeof r);
    if (rt_ring_area2(r, 4) < 0) { /* either orientation is fine; keep it simple */
        int32_t t[8] = {r[0], r[1], r[6], r[7], r[4], r[5], r[2], r[3]};
        memcpy(r, t, sizeof t);
    }
    rt_poly_add_ring(rt_flat_add_poly(s), r, 4, 0);
}

static void tri(rt_flat *s, int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t cx,
                int32_t cy) {
    int32_t t[6] = {ax, ay, bx, by, cx, cy};
    rt_poly_add_ring(rt_flat_add_poly(s), t, 3, 0);
}

static void swap_xy(rt_flat *s) {
    st_map m = {{0, 1, 1, 0}, {0, 0}};
    st_map_flat(&m, s);
}

static void swap_depths(rt_flat *s) {
    int32_t z = s->polys[0].z;
    s->polys[0].z = s->polys[s->npolys - 1].z;
    s->polys[s->npolys - 1].z = z;
}

/* ---- cases ------------------------------------------------------------------------------ */

/* Two strips whose long edges have slopes differing by 2^-k (k = 0..20: 2^-20 is one grid unit
 * over the grid's width), crossing at a random point; near-vertical by swapping x and y. */
static void nearly_parallel(void) {
    const int32_t L = M - 40000;
    int cases = 0;
    for (int k = 0; k <= 20; k++)
        for (int rep = 0; rep < 12; rep++) {
            rt_flat s = {0};
            int32_t d = (L >> k) > L / 4 ? L / 4 : (L >> k) > 0 ? (L >> k) : 1;
            int32_t a = (int32_t)st_rndi(&rng, -L / 4, L / 4), b = a + (rep % 2 ? d : -d);
            int32_t w1 = (int32_t)st_rndi(&rng, 1, 1 + d / 16);
            int32_t w2 = (int32_t)st_rndi(&rng, 1, 1 + d / 16);
            int32_t off = (int32_t)st_rndi(&rng, -d / 8 - 1, d / 8 + 1);
            int32_t q1[8] = {-L, -a, L, a, L, a + w1, -L, -a + w1};
            int32_t q2[8] = {-L, -b + off, L, b + off, L, b + off + w2, -L, -b + off + w2};
            quad(&s, q1);
            quad(&s, q2);
            if (rep % 3 == 1) swap_depths(&s);
            if (rep % 4 >= 2) swap_xy(&s);
            char name[64];
            snprintf(name, sizeof name, "nearly_parallel_2^-%d_%d", k, rep);
            expect_ok(&s, name, 1);
            cases++;
        }
    /* The thinnest: slopes 1/L and -1/L, widths of one unit, three deep. */
    rt_flat s = {0};
    int32_t q1[8] = {-L, -1, L, 1, L, 2, -L, 0}, q2[8] = {-L, 1, L, -1, L, 0, -L, 2};
    int32_t q3[8] = {-L, 0, L, 0, L, 1, -L, 1};
    quad(&s, q1);
    quad(&s, q2);
    quad(&s, q3);
    expect_ok(&s, "nearly_parallel_unit_strips", 1);
    printf("nearly parallel: %d cases\n", cases + 1);
}

/* Random edge pairs whose exact crossing is at least 0.3 from every grid line in x and y. */
static void far_from_grid(void) {
    int cases = 0;
    for (int tries = 0; cases < 300 && tries < 100000; tries++) {
        int32_t span = tries % 3 == 0 ? 1000 : tries % 3 == 1 ? 100000 : M - 64;
        int32_t p[4][2];
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 2; j++) p[i][j] = (int32_t)st_rndi(&rng, -span, span);
        __int128 X, Y, W;
        if (!st_cross(p[0], p[1], p[2], p[3], &X, &Y, &W)) continue;
        __int128 fx = ((X % W) + W) % W, fy = ((Y % W) + W) % W;
        if (10 * fx < 3 * W || 10 * fx > 7 * W || 10 * fy < 3 * W || 10 * fy > 7 * W) continue;
        /* thin triangles on the two edges: the crossing is a vertex of the back one's region */
        rt_flat s = {0};
        for (int e = 0; e < 2; e++) {
            int32_t *a = p[2 * e], *b = p[2 * e + 1];
            int32_t cx = (int32_t)st_rndi(&rng, -span, span),
                    cy = (int32_t)st_rndi(&rng, -span, span);
            int32_t t[6] = {a[0], a[1], b[0], b[1], cx, cy};
            if (rt_ring_area2(t, 3) == 0) t[4] += 1;
            rt_poly_add_ring(rt_flat_add_poly(&s), t, 3, 0);
        }
        char why[128];
        if (rt_geos_flat_valid(geos, &s, why, sizeof why) != 1) {
            rt_flat_free(&s);
            continue;
        }
        char name[64];
        snprintf(name, sizeof name, "far_from_grid_%d", cases);
        expect_ok(&s, name, 1);
        cases++;
    }
    CHECK(cases == 300);
    printf("crossings far from the grid: %d cases\n", cases);
}

/* A triangle's vertex exactly on another's vertex, on its edge (a lattice point of a slanted
 * edge), or one grid unit off the edge on either side; both depth orders, several scales. */
static void vertex_meets(void) {
    int cases = 0;
    for (int rep = 0; rep < 60; rep++) {
        int32_t span = rep % 3 == 0 ? 50 : rep % 3 == 1 ? 30000 : 250000;
        int32_t px = (int32_t)st_rndi(&rng, 1, 7), py = (int32_t)st_rndi(&rng, -7, 7);
        if (py == 0 && rep % 2) py = 1;
        int32_t n = span / 8; /* edge A0 -> A0 + n (px, py) */
        int32_t a0x = (int32_t)st_rndi(&rng, -span, 0), a0y = (int32_t)st_rndi(&rng, -span, 0);
        int32_t a1x = a0x + n * px, a1y = a0y + n * py;
        int32_t a2x = a0x + (int32_t)st_rndi(&rng, 0, span), a2y = a0y + span + n;
        int32_t t = (int32_t)st_rndi(&rng, 1, n - 1); /* lattice point on the edge */
        int32_t vx = a0x + t * px, vy = a0y + t * py;
        for (int mode = 0; mode < 5; mode++) {
            /* 0 on the edge, 1 one unit above it, 2 one unit below, 3 at the vertex A1,
             * 4 one unit from A1 */
            int32_t qx = mode >= 3 ? a1x : vx, qy = mode >= 3 ? a1y : vy;
            if (mode == 1) qy += 1;
            if (mode == 2) qy -= 1;
            if (mode == 4) qx += 1;
            for (int order = 0; order < 2; order++) {
                rt_flat s = {0};
                tri(&s, a0x, a0y, a1x, a1y, a2x, a2y);
                /* the other triangle hangs below the edge from the touching vertex */
                int32_t bx = qx - (int32_t)st_rndi(&rng, 1, span),
                        by = qy - (int32_t)st_rndi(&rng, span / 2, span);
                int32_t cx = qx + (int32_t)st_rndi(&rng, 1, span), cy = by;
                tri(&s, qx, qy, cx, cy, bx, by);
                if (order) swap_depths(&s);
                char why[128];
                if (rt_geos_flat_valid(geos, &s, why, sizeof why) != 1) {
                    rt_flat_free(&s);
                    continue;
                }
                char name[64];
                snprintf(name, sizeof name, "vertex_meets_%d_mode%d_order%d", rep, mode, order);
                expect_ok(&s, name, 1);
                cases++;
            }
        }
    }
    printf("vertex meets edge/vertex, or one unit away: %d cases\n", cases);
}

/* 5,000 wedges with their apex at one point P: 10,000 curves through P. */
static void many_through_one_point(void) {
    /* A nested stack of n wedges has about n^2 / 2 collinear pieces on its far side (bundles
     * up to n deep) and surface lists up to n deep, so its render grows as n^2 (1,000 wedges:
     * 0.3 s and 0.55 s in Release). CI keeps them at 300 for the sanitizers and valgrind. */
    const int nfan = getenv("ST_FAN") ? atoi(getenv("ST_FAN")) : 300;
    const int32_t px = -500000, py = 3, R = 1000000;
    for (int variant = 0; variant < 3; variant++) {
        const int n = variant == 0 ? 5000 : nfan;
        rt_flat s = {0};
        /* 0: tiling wedges (neighbours share an edge), alternating depths; 1: nested, the
         * narrowest in front; 2: nested, the narrowest at the back (all but the widest hidden
         * except their ... nothing: the widest covers all) */
        for (int i = 0; i < n; i++) {
            rt_poly *p = rt_flat_add_poly(&s);
            int32_t lo, hi;
            if (variant == 0)
                lo = py - 500000 + 200 * i, hi = lo + 200;
            else
                lo = py - 100 * (n - i), hi = py + 100 * (n - i);
            int32_t t[6] = {px, py, R, lo, R, hi};
            rt_poly_add_ring(p, t, 3, 0);
            if (variant == 0) p->z = 4 * (i % 2);
            if (variant == 2) p->z = -4 * i;
        }
        if (getenv("ST_SAVE_FAN") && variant == 1) rt_flat_save(getenv("ST_SAVE_FAN"), &s, 0);
        rt_built b;
        char err[256];
        REQUIRE(rt_flat_build(&s, 0, &b, err, sizeof err) == 0);
        hp_result res;
        int rc = hp_render(renderer, &b.scene, HP_RENDER_SELF_CHECK, &res, err, sizeof err);
        CHECKF(rc == 0, "fan variant %d: %s", variant, err);
        if (rc == 0) {
            char msg[256];
            CHECKF(rt_check_rings(&res, msg, sizeof msg) == 1, "fan variant %d: %s", variant, msg);
            /* The expected output, exactly, as a result of its own. */
            hp_polygon *pg = calloc(2 * (size_t)n, sizeof *pg);
            hp_ring *rg = calloc(2 * (size_t)n, sizeof *rg);
            double *xy = calloc(12 * (size_t)n, sizeof *xy);
            hp_result want = {.polygons = pg, .rings = rg, .xy = xy};
            for (int i = 0; i < n; i++) {
                int32_t lo = s.polys[i].rings[0].xy[3], hi = s.polys[i].rings[0].xy[5];
                double tris[2][6];
                int k = 0;
                if (variant == 0 || (variant == 1 && i == n - 1) || (variant == 2 && i == 0)) {
                    double t0[6] = {px, py, R, lo, R, hi};
                    memcpy(tris[k++], t0, sizeof t0);
                } else if (variant == 1) {
                    int32_t lo2 = s.polys[i + 1].rings[0].xy[3],
                            hi2 = s.polys[i + 1].rings[0].xy[5];
                    double t0[6] = {px, py, R, lo, R, lo2}, t1[6] = {px, py, R, hi2, R, hi};
                    memcpy(tris[k++], t0, sizeof t0);
                    memcpy(tris[k++], t1, sizeof t1);
                }
                for (int j = 0; j < k; j++) {
                    pg[want.npolygons++] = (hp_polygon){i, want.nrings, 1};
                    rg[want.nrings++] = (hp_ring){want.npoints, 3};
                    memcpy(&xy[2 * want.npoints], tris[j], sizeof tris[j]);
                    want.npoints += 3;
                }
            }
            st_canon a, c;
            st_canon_make(&a, &want, NULL);
            st_canon_make(&c, &res, NULL);
            CHECKF(st_canon_equal(&a, &c, 0, msg, sizeof msg), "fan variant %d: %s", variant, msg);
            printf("fan variant %d: %u curves, %u events, %u polygons, %.1f ms\n", variant,
                   res.stats.curves, res.stats.events, res.npolygons, res.stats.time_ns / 1e6);
            st_canon_free(&a);
            st_canon_free(&c);
            free(pg);
            free(rg);
            free(xy);
        }
        rt_built_free(&b);
        rt_flat_free(&s);
    }
    /* 60 triangles whose base edges all pass through P in their interiors (GEOS). */
    rt_flat s = {0};
    for (int i = 0; i < 60; i++) {
        int32_t ux = (int32_t)st_rndi(&rng, 1000, 90000),
                uy = (int32_t)st_rndi(&rng, -90000, 90000);
        int32_t wx = (int32_t)st_rndi(&rng, -90000, 90000),
                wy = (int32_t)st_rndi(&rng, -90000, 90000);
        int32_t t[6] = {-ux, -uy, ux, uy, wx, wy};
        if (rt_ring_area2(t, 3) == 0) t[4]++;
        rt_poly_add_ring(rt_flat_add_poly(&s), t, 3, 0);
    }
    expect_ok(&s, "sixty_edges_through_origin", 0);
}

/* Parallelograms on one line (direction d), several components overlapping along it at
 * different depths, on both sides; d slanted, horizontal and vertical. */
static void collinear_overlaps(void) {
    static const int32_t dirs[][2] = {{3, 7}, {1, 0}, {0, 1}, {-5, 2}, {1, 1}, {997, 1}};
    int cases = 0;
    for (size_t di = 0; di < sizeof dirs / sizeof *dirs; di++)
        for (int rep = 0; rep < 20; rep++) {
            rt_flat s = {0};
            int np = (int)st_rndi(&rng, 3, 8);
            int32_t dx = dirs[di][0], dy = dirs[di][1];
            int32_t lim = 900000 / (abs(dx) > abs(dy) ? abs(dx) : abs(dy));
            int32_t unit = rep % 2 ? 1 : lim / 16;
            for (int i = 0; i < np; i++) {
                int32_t a = (int32_t)st_rndi(&rng, -8, 6) * unit,
                        b = a + (int32_t)st_rndi(&rng, 1, 8) * unit;
                if (b > 8 * unit) b = 8 * unit;
                int32_t side = st_rndi(&rng, 0, 1) ? 1 : -1;
                int32_t hx = -dy * side * (int32_t)st_rndi(&rng, 1, 40),
                        hy = dx * side * (int32_t)st_rndi(&rng, 1, 40);
                if (st_rndi(&rng, 0, 2) == 0) hx += dx * (int32_t)st_rndi(&rng, -3, 3);
                int32_t q[8] = {a * dx,      a * dy,      b * dx,      b * dy,
                                b * dx + hx, b * dy + hy, a * dx + hx, a * dy + hy};
                quad(&s, q);
                s.polys[s.npolys - 1].z = 4 * (int32_t)st_rndi(&rng, -10, 10) + 4 * 100 * i;
            }
            /* Depths: a random permutation (distinct planes). */
            for (int i = np - 1; i > 0; i--) {
                int j = (int)st_rndi(&rng, 0, i);
                int32_t z = s.polys[i].z;
                s.polys[i].z = s.polys[j].z;
                s.polys[j].z = z;
            }
            char name[64];
            snprintf(name, sizeof name, "collinear_d%zu_%d", di, rep);
            expect_ok(&s, name, 1);
            cases++;
        }
    printf("collinear overlaps: %d cases\n", cases);
}

/*
 * rt_flat's auxiliary curves need room left of and below the scene; at the grid's border they
 * run instead from each ring's smallest vertex left to x = -M (behind its own plane by 2, in
 * front of the next plane back) and then down the border x = -M, where no polygon has interior,
 * to the hub (-M, -M, 0), the scene's first point. So polygons keep x, y >= -M + 1: an aux
 * curve running along a boundary would make its side ambiguous.
 */
static void expect_ok_border(rt_flat *s, const char *name) {
    rt_built b = {0};
    b.comps = calloc(s->npolys, sizeof *b.comps);
    b.cptrs = calloc(s->npolys, sizeof *b.cptrs);
    char err[256] = "";
    int rc = 0;
    for (size_t i = 0; i < s->npolys && !rc; i++) {
        rt_poly *p = &s->polys[i];
        char cname[32];
        snprintf(cname, sizeof cname, "P%03zu", i);
        hp_builder *bl = hp_builder_new(cname);
        REQUIRE(bl);
        for (size_t j = 0; j < p->nrings && !rc; j++) {
            rt_ring *r = &p->rings[j];
            hp_vertex pts[8];
            size_t m = 0;
            for (size_t k = 0; k < r->n; k++) {
                pts[k] = (hp_vertex){r->xy[2 * k], r->xy[2 * k + 1], p->z};
                if (pts[k].x < pts[m].x || (pts[k].x == pts[m].x && pts[k].y < pts[m].y)) m = k;
            }
            int ccw = rt_ring_area2(r->xy, r->n) > 0;
            rc = hp_builder_boundary(bl, pts, r->n, 1, ccw ? p->surface : HP_NONE,
                                     ccw ? HP_NONE : p->surface, NULL, err, sizeof err);
            hp_vertex aux[3] = {pts[m], {-M, pts[m].y, p->z - 2}, {-M, -M, 0}};
            size_t na = 3;
            if (pts[m].x == -M) aux[1] = aux[2], na = 2;
            if (!rc) rc = hp_builder_aux(bl, aux, na, err, sizeof err);
        }
        hp_component *c = NULL;
        if (!rc) rc = hp_builder_finish(bl, &c, err, sizeof err);
        hp_builder_free(bl);
        if (!rc) {
            hp_component_bbox(c);
            b.comps[b.n] = c, b.cptrs[b.n] = c, b.n++;
        }
    }
    b.scene = (hp_scene){b.cptrs, (uint32_t)b.n, (uint32_t)s->npolys, NULL, NULL};
    CHECKF(rc == 0, "%s: build: %s", name, err);
    hp_result res;
    if (!rc) rc = hp_render(renderer, &b.scene, HP_RENDER_SELF_CHECK, &res, err, sizeof err);
    CHECKF(rc == 0, "%s: render: %s", name, err);
    if (!rc) {
        char msg[400];
        int ck = rt_check_flat(geos, s, &res, TOL, msg, sizeof msg);
        CHECKF(ck == 1, "%s: check: %s", name, msg);
        if (ck == 1) {
            int orc = rt_geos_oracle(geos, s, &res, &oracle, msg, sizeof msg);
            CHECKF(orc == 1, "%s: oracle: %s", name, msg);
        }
        border_aux = 1;
        exact_vertices(s, &res, name);
        border_aux = 0;
    }
    rt_built_free(&b);
    rt_flat_free(s);
}

/* Vertices at +-HP_GRID_MAX: the corners, full-width diagonals (crossings with W near 2^42). */
static void grid_extremes(void) {
    /* x = -M and y = -M carry the auxiliary curves' path to the hub (-M, -M); polygons go from
     * -M + 1 to M in x and y. */
    const int32_t lo = -M + 1;
    struct {
        const char *name;
        int n;
        int32_t t[4][8];
    } cases[] = {
        {"corners",
         4,
         {{lo, lo, lo + 1000, lo, lo, lo + 1000},
          {M, lo, M, lo + 1000, M - 1000, lo},
          {M, M, M - 1000, M, M, M - 1000},
          {lo, M, lo, M - 1000, lo + 1000, M}}},
        {"diagonals", 2, {{lo, lo, M, M - 1, M, M}, {lo, M, lo, M - 1, M, lo}}},
        {"diagonals_wide",
         3,
         {{lo, lo, M, M, lo, lo + 7}, {lo, M, M, lo, M, lo + 3}, {0, lo, 1, M, -1, M}}},
        {"whole_grid_and_sliver", 2, {{lo, lo, M, lo, M, M}, {lo, lo + 1, M, M - 1, lo, M}}},
    };
    for (size_t c = 0; c < sizeof cases / sizeof *cases; c++) {
        for (int flip = 0; flip < 2; flip++) {
            rt_flat s = {0};
            for (int i = 0; i < cases[c].n; i++) {
                const int32_t *t = cases[c].t[i];
                tri(&s, t[0], t[1], t[2], t[3], t[4], t[5]);
            }
            if (flip) swap_depths(&s);
            char name[64];
            snprintf(name, sizeof name, "extreme_%s_%d", cases[c].name, flip);
            expect_ok_border(&s, name);
        }
    }
    /* Random triangles with vertices on the grid's border. */
    for (int rep = 0; rep < 100; rep++) {
        rt_flat s = {0};
        int np = (int)st_rndi(&rng, 2, 5);
        for (int i = 0; i < np; i++) {
            int32_t v[6];
            for (int k = 0; k < 3; k++) {
                int side = (int)st_rndi(&rng, 0, 3);
                int32_t u = (int32_t)st_rndi(&rng, lo, M);
                v[2 * k] = side == 0 ? lo : side == 1 ? M : u;
                v[2 * k + 1] = side == 2 ? lo : side == 3 ? M : u;
            }
            if (rt_ring_area2(v, 3) == 0) v[1] = v[1] == M ? M - 1 : v[1] + 1;
            tri(&s, v[0], v[1], v[2], v[3], v[4], v[5]);
        }
        char why[128];
        if (rt_geos_flat_valid(geos, &s, why, sizeof why) != 1) {
            rt_flat_free(&s);
            continue;
        }
        char name[64];
        snprintf(name, sizeof name, "extreme_border_%d", rep);
        expect_ok_border(&s, name);
    }
}

int main(void) {
    geos = rt_geos_new();
    renderer = hp_renderer_new();
    REQUIRE(geos && renderer);
    setvbuf(stdout, NULL, _IOLBF, 0);
    if (getenv("ST_ONLY_FAN")) {
        many_through_one_point();
        return hp_test_report("fan");
    }
    nearly_parallel();
    far_from_grid();
    vertex_meets();
    many_through_one_point();
    collinear_overlaps();
    grid_extremes();
    printf("exact oracle: %zu output vertices checked, %zu crossings; largest GEOS difference "
           "%.3g of the bbox area\n",
           exact_checked, crossings_found, oracle.max_rel);
    hp_renderer_free(renderer);
    rt_geos_free(geos);
    return hp_test_report("test_stress_geometry");
}
