/*
 * test_round.c - hp_round_ring, the repair of output rings after rounding to doubles. Each case
 * is a ring as the rounding could leave it, with the exact answer worked out by hand: kept or
 * collapsed, and the points that must remain. Points sit at the grid's edge (2^20), where a
 * double's ulp is 2^-32 and a floating shoelace sum cannot see areas below about 1e-6.
 */
#include <math.h>
#include <string.h>

#include "hp_test.h"
#include "render_int.h"

#define U 0x1p-32 /* one ulp at 2^20 */
#define X0 1048575.0

typedef struct round_case {
    const char *name;
    int outer;
    uint32_t n;
    double xy[16];
    int kept;         /* expected */
    uint32_t n_after; /* expected points when kept */
    double after[16];
} round_case;

static const round_case cases[] = {
    {"healthy triangle", 1, 3, {0, 0, 4, 0, 0, 4}, 1, 3, {0, 0, 4, 0, 0, 4}},
    {"clockwise outer collapses", 1, 3, {0, 0, 0, 4, 4, 0}, 0, 0, {0}},
    {"clockwise hole is kept", 0, 3, {0, 0, 0, 4, 4, 0}, 1, 3, {0, 0, 0, 4, 4, 0}},
    {"collinear triangle collapses", 1, 3, {0, 0, 1, 1, 2, 2}, 0, 0, {0}},
    {"repeated point dropped", 1, 4, {0, 0, 4, 0, 4, 0, 0, 4}, 1, 3, {0, 0, 4, 0, 0, 4}},
    {"last repeats first", 1, 4, {0, 0, 4, 0, 0, 4, 0, 0}, 1, 3, {0, 0, 4, 0, 0, 4}},
    {"spike removed, straight point kept",
     1,
     6,
     {0, 0, 4, 0, 4, 4, 4, 9, 4, 5, 0, 4},
     1,
     5,
     {0, 0, 4, 0, 4, 4, 4, 5, 0, 4}},
    {"spike back onto a point leaves a triangle",
     1,
     5,
     {0, 0, 4, 0, 4, 4, 4, 9, 4, 4},
     1,
     3,
     {0, 0, 4, 0, 4, 4}},
    {"all points on one line collapse", 1, 4, {0, 0, 2, 0, 5, 0, 3, 0}, 0, 0, {0}},
    /* the campaign's sliver at the grid corner: exact area +2.9e-10, a floating sum says 0 */
    {"sliver of 2.9e-10 at 2^20 kept",
     1,
     3,
     {1048503.9999861534, -1048510.9999584595, 1048504, -1048511, 1048504.0000000022,
      -1048510.9999584596},
     1,
     3,
     {1048503.9999861534, -1048510.9999584595, 1048504, -1048511, 1048504.0000000022,
      -1048510.9999584596}},
    {"the same sliver reversed collapses as an outer ring",
     1,
     3,
     {1048504.0000000022, -1048510.9999584596, 1048504, -1048511, 1048503.9999861534,
      -1048510.9999584595},
     0,
     0,
     {0}},
    {"three points one ulp apart on a diagonal collapse",
     1,
     3,
     {X0 - 2 * U, -X0 + 2 * U, X0 - U, -X0 + U, X0, -X0},
     0,
     0,
     {0}},
    {"one ulp off the diagonal is kept",
     1,
     3,
     {X0 - 2 * U, -X0 + 2 * U, X0, -X0, X0 - U, -X0 + 2 * U},
     1,
     3,
     {X0 - 2 * U, -X0 + 2 * U, X0, -X0, X0 - U, -X0 + 2 * U}},
    /* two points within 2^-40 whose order rounding reversed: the edges either side of them
     * cross near the origin; the rounded point goes, the input vertex (0, 0) stays */
    {"swapped points of a quadrilateral",
     1,
     4,
     {0, 0, 10, 5, 10, 6, 0x1p-40, 0},
     1,
     3,
     {0, 0, 10, 5, 10, 6}},
    {"swapped points of a pentagon",
     1,
     5,
     {0, 0, 10, 5, 12, 5.5, 10, 6, 0x1p-40, 0},
     1,
     4,
     {0, 0, 10, 5, 12, 5.5, 10, 6}},
};

static int same_points(const double *a, const double *b, uint32_t n) {
    return memcmp(a, b, 2 * n * sizeof *a) == 0;
}

/* ---- the local search beside rounded points against the search over the whole ring ---- */

static uint64_t rng_state = 0x2545f4914f6cdd1dull;

static uint32_t rnd(uint32_t n) {
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (uint32_t)(rng_state % n);
}

/* A simple ring: grid points at increasing angles around the origin (star-shaped), redrawn
 * until the full search finds nothing to repair in it, as in an exact ring of the renderer. */
static uint32_t simple_ring(double *xy, uint32_t max) {
    for (;;) {
        uint32_t m = 4 + rnd(max - 3);
        for (uint32_t i = 0; i < m; i++) {
            double t = 2 * M_PI * (i + 0.1 + 0.8 * rnd(1000) / 1000.0) / m, rad = 5 + rnd(400);
            xy[2 * i] = round(rad * cos(t));
            xy[2 * i + 1] = round(rad * sin(t));
        }
        double copy[64];
        uint32_t n = m;
        memcpy(copy, xy, 2 * m * sizeof *xy);
        if (hp_round_ring(copy, &n, 1, 0, NULL, 0) && n == m && same_points(copy, xy, m)) return m;
    }
}

/* Moves ring point i (neighbours a, c; theirs z, d) as a rounding might leave it: onto a
 * neighbour, onto the line of a neighbour's other edge so that the neighbour becomes a spike,
 * beyond a neighbour on the line a-c so that the other becomes one, or by an ulp or two. Each
 * move puts it at p + t (q - p). */
static void move_point(double *xy, uint32_t m, uint32_t i) {
    uint32_t h = i ? i - 1 : m - 1, j = i + 1 < m ? i + 1 : 0;
    const double *a = xy + 2 * h, *c = xy + 2 * j;
    const double *z = xy + 2 * (h ? h - 1 : m - 1), *d = xy + 2 * (j + 1 < m ? j + 1 : 0);
    const double *moves[6][2] = {{a, a}, {c, c}, {a, z}, {c, d}, {a, c}, {c, a}};
    const double t[6] = {0, 0, 0.5, 0.5, -0.25, -0.5};
    double *b = xy + 2 * i;
    uint32_t k = rnd(7);
    if (k == 6) {
        b[0] = nextafter(b[0], 1e9), b[1] = nextafter(b[1], -1e9);
        return;
    }
    const double *p = moves[k][0], *q = moves[k][1];
    b[0] = p[0] + (q[0] - p[0]) * t[k], b[1] = p[1] + (q[1] - p[1]) * t[k];
}

static void local_search_agrees(void) {
    uint32_t repaired = 0, trials = 20000;
    for (uint32_t t = 0; t < trials; t++) {
        double xy[64], full[64];
        uint32_t m = simple_ring(xy, 30), at[4], nat = 1 + rnd(3);
        for (uint32_t q = 0; q < nat; q++) {
            at[q] = rnd(m);
            move_point(xy, m, at[q]);
        }
        memcpy(full, xy, sizeof xy);
        uint32_t n_local = m, n_full = m;
        int tight = (int)rnd(2);
        int k_local = hp_round_ring(xy, &n_local, 1, tight, at, nat);
        int k_full = hp_round_ring(full, &n_full, 1, tight, NULL, 0);
        CHECKF(k_local == k_full && n_local == n_full && same_points(xy, full, n_full),
               "trial %u: the local search kept %d (%u points), the full one %d (%u)", t, k_local,
               n_local, k_full, n_full);
        repaired += n_full != m;
    }
    /* the moves must have made rings to repair, or nothing was compared */
    CHECKF(repaired > trials / 4, "only %u of %u rings needed a repair", repaired, trials);
}

int main(void) {
    local_search_agrees();
    size_t ncases = sizeof cases / sizeof cases[0];
    for (size_t i = 0; i < ncases; i++) {
        const round_case *c = &cases[i];
        double xy[16];
        memcpy(xy, c->xy, sizeof xy);
        uint32_t n = c->n;
        int kept = hp_round_ring(xy, &n, c->outer, 1, NULL, 0);
        CHECKF(kept == c->kept, "%s: kept %d, want %d", c->name, kept, c->kept);
        if (kept && c->kept)
            CHECKF(n == c->n_after && same_points(xy, c->after, n), "%s: %u points after, want %u",
                   c->name, n, c->n_after);
    }
    return hp_test_report("test_round");
}
