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

int main(void) {
    size_t ncases = sizeof cases / sizeof cases[0];
    for (size_t i = 0; i < ncases; i++) {
        const round_case *c = &cases[i];
        double xy[16];
        memcpy(xy, c->xy, sizeof xy);
        uint32_t n = c->n;
        int kept = hp_round_ring(xy, &n, c->outer, 1);
        CHECKF(kept == c->kept, "%s: kept %d, want %d", c->name, kept, c->kept);
        if (kept && c->kept)
            CHECKF(n == c->n_after && same_points(xy, c->after, n), "%s: %u points after, want %u",
                   c->name, n, c->n_after);
    }
    return hp_test_report("test_round");
}
