/*
 * test_exact.c - the sweep's integer key of a point (hp_pt_key, hp_floor_div) against the exact
 * comparison of points (hp_pt_cmp). Crossings of random segments, near the origin and at the
 * edges of the grid, are compared with every grid point around them and with each other: a key
 * must order a crossing against a grid point exactly as the points are ordered, and never
 * reverse two crossings.
 */
#include <string.h>

#include "hp_test.h"
#include "render_int.h"

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static uint32_t rnd(uint32_t n) {
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state % n);
}

static int sign64(int64_t v) {
    return (v > 0) - (v < 0);
}

static hp_vertex vtx(int32_t x, int32_t y) {
    hp_vertex v;
    memset(&v, 0, sizeof v);
    v.x = x, v.y = y;
    return v;
}

/* The key's verdict on crossing q against grid point (x, y), checked against hp_pt_cmp. */
static void against_grid_point(const hp_pt *q, int32_t x, int32_t y) {
    hp_pt p = hp_pt_of(x, y);
    int want = hp_pt_cmp(q, &p), got = sign64(hp_pt_key(q) - (2 * hp_vkey(x, y) + 1));
    CHECKF(got == want, "(%.17g, %.17g) against (%d, %d): the key says %d, the points %d",
           hp_ratio_to_double(q->x, q->w), hp_ratio_to_double(q->y, q->w), x, y, got, want);
}

#define MAXQ 4096

/* Crossings of random short segments in a box of side `span` at (ox, oy), with the grid
 * points around each and with each other. Returns how many pairs tied on the key. */
static uint32_t crossings_near(int32_t ox, int32_t oy, int32_t span) {
    static hp_pt q[MAXQ];
    uint32_t nq = 0, ties = 0;
    for (uint32_t t = 0; t < 20000 && nq < MAXQ; t++) {
        hp_vertex v[4];
        for (int i = 0; i < 4; i++)
            v[i] = vtx(ox + (int32_t)rnd((uint32_t)span), oy + (int32_t)rnd((uint32_t)span));
        for (int s = 0; s < 4; s += 2) /* each segment in lexicographic order */
            if (hp_vert_cmp(&v[s], &v[s + 1]) > 0) {
                hp_vertex tmp = v[s];
                v[s] = v[s + 1], v[s + 1] = tmp;
            }
        if (!hp_vert_cmp(&v[0], &v[1]) || !hp_vert_cmp(&v[2], &v[3])) continue;
        if (hp_seg_intersect(&v[0], &v[1], &v[2], &v[3], &q[nq])) nq++;
    }
    CHECKF(nq > 100, "only %u crossings near (%d, %d)", nq, ox, oy);
    for (uint32_t i = 0; i < nq; i++) {
        int64_t fx = hp_floor_div(q[i].x, q[i].w), fy = hp_floor_div(q[i].y, q[i].w);
        for (int64_t x = fx - 1; x <= fx + 2; x++)
            for (int64_t y = fy - 1; y <= fy + 2; y++)
                if (x > -HP_GRID_MAX - 2 && x < HP_GRID_MAX + 2 && y > -HP_GRID_MAX - 2 &&
                    y < HP_GRID_MAX + 2)
                    against_grid_point(&q[i], (int32_t)x, (int32_t)y);
    }
    for (uint32_t i = 0; i < nq; i++)
        for (uint32_t j = 0; j < nq; j += 7) {
            int c = hp_pt_cmp(&q[i], &q[j]);
            int64_t ki = hp_pt_key(&q[i]), kj = hp_pt_key(&q[j]);
            CHECKF(c == 0 ? ki == kj : (c < 0 ? ki <= kj : ki >= kj),
                   "crossings %u and %u: points order %d, keys %lld and %lld", i, j, c,
                   (long long)ki, (long long)kj);
            ties += c != 0 && ki == kj;
        }
    return ties;
}

static void floor_division(void) {
    for (uint32_t t = 0; t < 100000; t++) {
        int64_t w = 1 + (int64_t)rnd(1u << 30) * (int64_t)(1 + rnd(1u << 13));
        int64_t f = (int64_t)rnd(1u << 21) - (1 << 20);
        hp_i128 n = (hp_i128)f * w + (hp_i128)(rnd(3) == 0 ? 0 : (int64_t)rnd(1u << 30) % w);
        int64_t got = hp_floor_div(n, w);
        CHECKF((hp_i128)got * w <= n && n < (hp_i128)(got + 1) * w,
               "floor(%lld * %lld + r) came out as %lld", (long long)f, (long long)w,
               (long long)got);
    }
}

static void exact_cases(void) {
    /* a crossing on a grid point with w > 1 keys as that grid point */
    hp_pt q = {3 * 7, -5 * 7, 7};
    CHECK(hp_pt_key(&q) == 2 * hp_vkey(3, -5) + 1);
    /* just before and after a grid point in x, then in y only */
    hp_pt a = {3 * 7 - 1, 0, 7}, b = {3 * 7 + 1, 0, 7}, c = {3 * 7, -5 * 7 - 1, 7};
    CHECK(hp_pt_key(&a) == 2 * hp_vkey(3, INT32_MIN));
    CHECK(hp_pt_key(&b) == 2 * hp_vkey(4, INT32_MIN));
    CHECK(hp_pt_key(&c) == 2 * hp_vkey(3, -5));
    against_grid_point(&c, 3, -6);
    against_grid_point(&c, 3, -5);
    against_grid_point(&a, 2, HP_GRID_MAX);
    against_grid_point(&a, 3, -HP_GRID_MAX);
}

int main(void) {
    floor_division();
    exact_cases();
    uint32_t ties = crossings_near(-3, -3, 8);
    ties += crossings_near(HP_GRID_MAX - 8, HP_GRID_MAX - 8, 8);
    ties += crossings_near(-HP_GRID_MAX, -HP_GRID_MAX, 8);
    ties += crossings_near(-HP_GRID_MAX, HP_GRID_MAX - 1000, 1000);
    /* crossings of one unit cell tie on the key and are told apart by the exact order */
    CHECKF(ties > 100, "only %u ties on the key", ties);
    return hp_test_report("test_exact");
}
