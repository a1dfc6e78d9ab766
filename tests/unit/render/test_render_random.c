/*
 * test_render_random.c - thousands of random flat scenes with fixed seeds, checked against the
 * GEOS oracle and the output invariants. Three families: general (convex and star-shaped
 * polygons, some with holes or two parts, on a fine grid up to the whole grid), degenerate
 * (vertices snapped to a coarse sub-grid, so that shared endpoints, vertices on edges, collinear
 * overlaps, vertical edges and many edges through one point are common) and fans (triangles sharing
 * one apex). A failing scene is shrunk and written to RT_FAIL_DIR as a scene file.
 */
#include <math.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "hp_test.h"
#include "rt_case.h"

#define TOL 1e-9

static uint64_t rng_state;
static uint64_t rnd(void) { /* splitmix64: fixed seeds, same sequence everywhere */
    uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static double rndf(void) {
    return (double)(rnd() >> 11) / 9007199254740992.0;
}
static int rndi(int lo, int hi) {
    return lo + (int)(rnd() % (uint64_t)(hi - lo + 1));
}

/* A valid surface (rt_geos_flat_valid on this polygon alone)? */
static int poly_valid(rt_geos *g, rt_poly *p) {
    rt_flat one = {.polys = p, .npolys = 1};
    char why[256];
    return rt_geos_flat_valid(g, &one, why, sizeof why) == 1;
}

/* Snaps to the sub-grid and keeps room for the auxiliary curves' hub left of and below. */
static int32_t snap(double v, int grid) {
    double lim = HP_GRID_MAX - 64;
    v = v < -lim ? -lim : v > lim ? lim : v;
    return (int32_t)(grid * llround(v / grid));
}

/* Star-shaped (or convex: equal radii) ring around (cx, cy). */
static void star_ring(int32_t *xy, int n, double cx, double cy, double rmin, double rmax, int grid,
                      int reverse) {
    double ang[64];
    for (int k = 0; k < n; k++) ang[k] = rndf() * 2 * M_PI;
    for (int a = 1; a < n; a++) /* sort the angles */
        for (int b = a; b > 0 && ang[b] < ang[b - 1]; b--) {
            double t = ang[b];
            ang[b] = ang[b - 1];
            ang[b - 1] = t;
        }
    for (int k = 0; k < n; k++) {
        int idx = reverse ? n - 1 - k : k;
        double r = rmin + (rmax - rmin) * rndf();
        xy[2 * k] = snap(cx + r * cos(ang[idx]), grid);
        xy[2 * k + 1] = snap(cy + r * sin(ang[idx]), grid);
    }
}

/* One polygon, retried until GEOS calls it valid. Mode 0 general, 1 degenerate (coarse grid). */
static void gen_poly(rt_geos *g, rt_flat *s, int mode, int origin, int extent) {
    rt_poly *p = rt_flat_add_poly(s);
    int grid = mode == 1 ? extent / 8 : 1;
    for (int attempt = 0;; attempt++) {
        for (size_t j = 0; j < p->nrings; j++) free(p->rings[j].xy);
        free(p->rings);
        p->rings = NULL;
        p->nrings = 0;
        int32_t xy[128];
        double cx = origin + rndf() * extent, cy = origin + rndf() * extent;
        double rmax = extent * (0.15 + 0.45 * rndf());
        int kind = rndi(0, mode == 1 ? 3 : 2);
        int n = rndi(3, mode == 1 ? 8 : 16);
        int reverse = rndi(0, 1); /* either orientation: the builder takes both */
        if (kind == 3) {          /* axis-aligned rectangle: vertical edges, collinear overlaps */
            int32_t x0 = snap(origin + rndf() * extent, grid);
            int32_t y0 = snap(origin + rndf() * extent, grid);
            int32_t x1 = x0 + grid * rndi(1, 4), y1 = y0 + grid * rndi(1, 4);
            int32_t r4[8] = {x0, y0, x1, y0, x1, y1, x0, y1};
            if (reverse) {
                int32_t t[8] = {x0, y0, x0, y1, x1, y1, x1, y0};
                memcpy(r4, t, sizeof t);
            }
            rt_poly_add_ring(p, r4, 4, 0);
        } else {
            star_ring(xy, n, cx, cy, kind == 0 ? rmax : rmax * 0.3, rmax, grid, reverse);
            rt_poly_add_ring(p, xy, (size_t)n, 0);
        }
        if (kind != 3 && rndi(0, 3) == 0) { /* a hole near the centre */
            int m = rndi(3, 6);
            double hr = rmax * (kind == 0 ? 0.5 : 0.25) * (0.3 + 0.7 * rndf());
            star_ring(xy, m, cx, cy, hr, hr, grid, rndi(0, 1));
            rt_poly_add_ring(p, xy, (size_t)m, 1);
        }
        if (kind != 3 && rndi(0, 4) == 0) { /* a second part (may touch the first) */
            double c2x = cx + (rndi(0, 1) ? 2 : -2) * rmax, r2 = rmax * (0.3 + 0.7 * rndf());
            star_ring(xy, 4, c2x, cy, r2, r2, grid, rndi(0, 1));
            rt_poly_add_ring(p, xy, 4, 0);
        }
        if (poly_valid(g, p)) return;
        if (attempt > 200) { /* give up on holes and fancy shapes: a triangle */
            for (size_t j = 0; j < p->nrings; j++) free(p->rings[j].xy);
            p->nrings = 0;
            int32_t t[6] = {origin, origin, origin + extent / 2,
                            origin, origin, origin + extent / 2};
            rt_poly_add_ring(p, t, 3, 0);
            return;
        }
    }
}

/* Triangles sharing one apex (many edges through one point), some overlapping. */
static void gen_fan(rt_flat *s, int ntri, int extent) {
    int32_t ax = extent / 2, ay = extent / 2;
    for (int i = 0; i < ntri; i++) {
        rt_poly *p = rt_flat_add_poly(s);
        for (;;) {
            int32_t bx = rndi(0, extent), by = rndi(0, extent), cx = rndi(0, extent),
                    cy = rndi(0, extent);
            int32_t t[6] = {ax, ay, bx, by, cx, cy};
            if (rt_ring_area2(t, 3) != 0) {
                rt_poly_add_ring(p, t, 3, 0);
                break;
            }
        }
    }
}

static int nfail_saved;

static void run_scene(rt_geos *g, hp_renderer *r, rt_flat *s, const char *family, uint64_t seed,
                      rt_oracle *o, size_t *nfail) {
    rt_case_result cr;
    o->raster = seed % 4 == 0 ? 96 : 0; /* the painter's raster on a quarter of the scenes */
    int st = rt_case_run(g, r, s, 0, o, &cr);
    CHECKF(st == RT_OK, "%s seed %llu: %s failed: %s", family, (unsigned long long)seed,
           rt_stage_name(st), cr.msg);
    if (st == RT_OK) return;
    (*nfail)++;
    if (nfail_saved >= 12 || st == RT_GEOS) return;
    nfail_saved++;
    rt_flat t;
    rt_flat_copy(&t, s);
    rt_case_shrink(g, r, &t, 0, TOL, st, 0);
    mkdir(RT_FAIL_DIR, 0777);
    char path[512];
    snprintf(path, sizeof path, "%s/random-%s-%s-%llu.json", RT_FAIL_DIR, family, rt_stage_name(st),
             (unsigned long long)seed);
    rt_case_run(g, r, &t, 0, &(rt_oracle){.tol = TOL}, &cr);
    fprintf(stderr, "  shrunk to %zu polygons, saved %s: %s\n", t.npolys, path, cr.msg);
    rt_flat_save(path, &t, 0);
    rt_flat_free(&t);
}

int main(int argc, char **argv) {
    int scale = argc > 1 ? atoi(argv[1]) : 1; /* more scenes on request: test_render_random 10 */
    if (scale < 1) scale = 1;
#ifdef __SANITIZE_ADDRESS__
    /* the sanitizers cost ~8x: keep the run bounded (same seeds, first part of each family) */
    double part = 0.5;
#else
    double part = 1;
#endif
    part = part * hp_test_scaled(100) / 100;
    rt_geos *g = rt_geos_new();
    hp_renderer *r = hp_renderer_new();
    REQUIRE(g && r);
    rt_oracle o = {.tol = TOL};
    clock_t t0 = clock();
    size_t nfail[4] = {0}, nscenes[4] = {0};
    const char *fam[4] = {"general", "degenerate", "fan", "degenerate-large"};
    for (uint64_t seed = 1; seed <= (uint64_t)(1500 * part) * (unsigned)scale; seed++) {
        rng_state = seed;
        rt_flat s = {0};
        int np = rndi(2, 8);
        /* small, large, and the whole grid (the limits of the exact arithmetic) */
        int size = rndi(0, 2);
        int extent = size == 0 ? 1000 : size == 1 ? 100000 : 2 * (HP_GRID_MAX - 64);
        int origin = size == 2 ? -(HP_GRID_MAX - 64) : 0;
        for (int i = 0; i < np; i++) gen_poly(g, &s, 0, origin, extent);
        run_scene(g, r, &s, fam[0], seed, &o, &nfail[0]);
        nscenes[0]++;
        rt_flat_free(&s);
    }
    for (uint64_t seed = 1; seed <= (uint64_t)(1500 * part) * (unsigned)scale; seed++) {
        rng_state = seed * 7919;
        rt_flat s = {0};
        int np = rndi(2, 8);
        for (int i = 0; i < np; i++) gen_poly(g, &s, 1, 0, 64);
        run_scene(g, r, &s, fam[1], seed, &o, &nfail[1]);
        nscenes[1]++;
        rt_flat_free(&s);
    }
    for (uint64_t seed = 1; seed <= (uint64_t)(500 * part) * (unsigned)scale; seed++) {
        /* the degenerate family scaled up: the same coincidences with large coordinates, where
         * crossings are rationals with big numerators (vertical edges, vertices on edges) */
        rng_state = seed * 15485863;
        rt_flat s = {0};
        int np = rndi(2, 8);
        for (int i = 0; i < np; i++) gen_poly(g, &s, 1, 0, 64);
        int32_t bb[4];
        rt_flat_bbox(&s, bb);
        int32_t span = bb[2] - bb[0] > bb[3] - bb[1] ? bb[2] - bb[0] : bb[3] - bb[1];
        int32_t k = (2 * (HP_GRID_MAX - 64)) / (span > 0 ? span : 1);
        k -= k % 2 == 0; /* odd: the scaled points share no power-of-two factor */
        for (size_t i = 0; i < s.npolys; i++)
            for (size_t j = 0; j < s.polys[i].nrings; j++)
                for (size_t c = 0; c < s.polys[i].rings[j].n; c++) {
                    int32_t *q = &s.polys[i].rings[j].xy[2 * c];
                    q[0] = (q[0] - bb[0]) * k - (HP_GRID_MAX - 64);
                    q[1] = (q[1] - bb[1]) * k - (HP_GRID_MAX - 64);
                }
        run_scene(g, r, &s, fam[3], seed, &o, &nfail[3]);
        nscenes[3]++;
        rt_flat_free(&s);
    }
    for (uint64_t seed = 1; seed <= (uint64_t)(100 * part) * (unsigned)scale; seed++) {
        rng_state = seed * 104729;
        rt_flat s = {0};
        gen_fan(&s, rndi(2, 24), rndi(0, 1) ? 16 : 1000);
        run_scene(g, r, &s, fam[2], seed, &o, &nfail[2]);
        nscenes[2]++;
        rt_flat_free(&s);
    }
    for (int f = 0; f < 4; f++)
        printf("%s: %zu scenes, %zu failed\n", fam[f], nscenes[f], nfail[f]);
    printf("largest oracle difference: %.3g of the bbox area (tolerance %g); %.1f s\n", o.max_rel,
           TOL, (double)(clock() - t0) / CLOCKS_PER_SEC);
    hp_renderer_free(r);
    rt_geos_free(g);
    return hp_test_report("test_render_random");
}
