/*
 * test_simplify.c - hp_simplify_loop: the points it keeps and the ones it drops.
 *  - every fixed point is kept: lexicographic turning points, flagged points, repeats of a
 *    neighbour's x and y;
 *  - every dropped point lies within the tolerance of the chord between the kept points around
 *    it, across in x, y and in depth (checked here with its own exact arithmetic);
 *  - tolerance 0 keeps everything; exactly collinear runs collapse to their ends; a point one
 *    unit beyond the tolerance stays; kept indices increase.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_simplify.h"
#include "hp_test.h"

static uint64_t rng = 0x2545f4914f6cdd1dull;

static int64_t rnd(int64_t lo, int64_t hi) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return lo + (int64_t)(rng % (uint64_t)(hi - lo + 1));
}

static int lex(const hp_vertex *a, const hp_vertex *b) {
    if (a->x != b->x) return a->x < b->x ? -1 : 1;
    return (a->y > b->y) - (a->y < b->y);
}

/* Exact: |cross| <= tol * |chord| and |depth error| <= tol, with the projection on the chord. */
static int near_chord(const hp_vertex *a, const hp_vertex *b, const hp_vertex *p, int32_t tol) {
    __int128 dx = b->x - (__int128)a->x, dy = b->y - (__int128)a->y, dz = b->z - (__int128)a->z;
    __int128 px = p->x - (__int128)a->x, py = p->y - (__int128)a->y, pz = p->z - (__int128)a->z;
    __int128 l2 = dx * dx + dy * dy, t = px * dx + py * dy, c = px * dy - py * dx;
    if (l2 == 0 || t < 0 || t > l2) return 0;
    __int128 zd = pz * l2 - t * dz;
    return c * c <= (__int128)tol * tol * l2 && zd <= tol * l2 && -zd <= tol * l2;
}

/* Checks one simplification of pts against the rules; returns the number kept. */
static size_t check_loop(const hp_vertex *pts, size_t n, const uint8_t *fixed, int32_t tol) {
    uint32_t *keep = malloc((n + 1) * sizeof *keep);
    size_t nk = 0;
    REQUIRE(hp_simplify_loop(pts, n, fixed, tol, keep, &nk) == 0);
    CHECK(nk >= 1 && nk <= n);
    uint8_t *kept = calloc(n + 1, 1);
    for (size_t k = 0; k < nk; k++) {
        CHECK(keep[k] < n && (k == 0 || keep[k] > keep[k - 1]));
        kept[keep[k]] = 1;
    }
    for (size_t i = 0; i < n; i++) {
        const hp_vertex *pv = &pts[(i + n - 1) % n], *v = &pts[i], *nv = &pts[(i + 1) % n];
        int in = lex(pv, v), out = lex(v, nv);
        int must = (fixed && fixed[i]) || in == 0 || out == 0 || in != out || tol <= 0 || n < 4;
        if (must) CHECKF(kept[i], "fixed point %zu of %zu dropped (tol %d)", i, n, tol);
        if (kept[i]) continue;
        size_t a = (i + n - 1) % n, b = (i + 1) % n;
        while (!kept[a]) a = (a + n - 1) % n;
        while (!kept[b]) b = (b + 1) % n;
        CHECKF(near_chord(&pts[a], &pts[b], v, tol), "point %zu dropped %d away", i, tol);
    }
    free(kept);
    free(keep);
    return nk;
}

/* A convex-ish loop around the origin through m corners, each side subdivided by points exactly
 * on it (k of them), then jittered by up to `jit` units. */
static size_t make_loop(hp_vertex *pts, int m, int k, int jit) {
    size_t n = 0;
    hp_vertex corner[64];
    for (int i = 0; i < m; i++) {
        /* corners on a lattice polygon: x, y multiples of (k + 1) keep the subdivision exact */
        int64_t s = (k + 1) * rnd(200, 400);
        int64_t cx[8] = {s, s, 0, -s, -s, -s, 0, s}, cy[8] = {0, s, s, s, 0, -s, -s, -s};
        corner[i] = (hp_vertex){(int32_t)cx[i % 8], (int32_t)cy[i % 8], (int32_t)rnd(-5000, 5000)};
    }
    for (int i = 0; i < m; i++) {
        const hp_vertex *a = &corner[i], *b = &corner[(i + 1) % m];
        for (int j = 0; j <= k; j++) {
            hp_vertex p = {a->x + (b->x - a->x) / (k + 1) * j, a->y + (b->y - a->y) / (k + 1) * j,
                           a->z + (b->z - a->z) * j / (k + 1)};
            if (j > 0 && jit) {
                p.x += (int32_t)rnd(-jit, jit);
                p.y += (int32_t)rnd(-jit, jit);
                p.z += (int32_t)rnd(-jit, jit);
            }
            pts[n++] = p;
        }
    }
    return n;
}

int main(void) {
    hp_vertex pts[4096];
    uint8_t fixed[4096];

    /* exact octagon sides with 9 points on each, flat: only the 8 corners stay */
    size_t n = make_loop(pts, 8, 9, 0);
    for (size_t i = 0; i < n; i++) pts[i].z = 0;
    CHECKF(check_loop(pts, n, NULL, 1) == 8, "collinear octagon: %zu kept",
           check_loop(pts, n, NULL, 1));
    CHECK(check_loop(pts, n, NULL, 0) == n);

    /* a point two units off a straight side stays with tolerance 1, goes with 2 */
    hp_vertex tri[4] = {{0, 0, 0}, {1500, 2, 0}, {3000, 0, 0}, {1500, 3000, 0}};
    CHECK(check_loop(tri, 4, NULL, 1) == 4);
    CHECK(check_loop(tri, 4, NULL, 2) == 3);
    /* the same in depth */
    hp_vertex trz[4] = {{0, 0, 0}, {1500, 0, 3}, {3000, 0, 0}, {1500, 3000, 0}};
    CHECK(check_loop(trz, 4, NULL, 2) == 4);
    CHECK(check_loop(trz, 4, NULL, 3) == 3);
    /* a flagged point stays */
    uint8_t f4[4] = {0, 1, 0, 0};
    CHECK(check_loop(trz, 4, f4, 3) == 4);

    /* a collinear point between points 2^32 apart: the products overflowed 64 bits (UBSan),
     * and the point was kept; such a loop (beyond 2^29) is now kept whole */
    hp_vertex wide[4] = {{-2147483647, 0, 0}, {0, 0, 0}, {2147483647, 0, 0}, {0, 2147483647, 0}};
    size_t nk = 0;
    uint32_t keep4[4];
    REQUIRE(hp_simplify_loop(wide, 4, NULL, 1, keep4, &nk) == 0);
    CHECK(nk == 4);
    /* inside the range the same shape loses its middle point */
    hp_vertex inner[4] = {{-(1 << 28), 0, 0}, {0, 0, 0}, {1 << 28, 0, 0}, {0, 1 << 28, 0}};
    REQUIRE(hp_simplify_loop(inner, 4, NULL, 1, keep4, &nk) == 0);
    CHECK(nk == 3);

    /* random jittered loops, random flags, tolerances 1..3 */
    int cases = hp_test_scaled(3000);
    size_t all = 0, left = 0;
    for (int c = 0; c < cases; c++) {
        int m = (int)rnd(3, 8), k = (int)rnd(0, 40), jit = (int)rnd(0, 3);
        n = make_loop(pts, m, k, jit);
        for (size_t i = 0; i < n; i++) fixed[i] = rnd(0, 20) == 0;
        int32_t tol = (int32_t)rnd(1, 3);
        all += n;
        left += check_loop(pts, n, c % 2 ? fixed : NULL, tol);
    }
    printf("random loops: %d, %zu points, %zu kept\n", cases, all, left);
    CHECK(left < all);
    return hp_test_report("test_simplify");
}
