/*
 * test_render_oracle.c - the checks that judge the renderer judged themselves: for a scene whose
 * answer is known by hand, rt_check_valid + rt_geos_oracle (what every random case and the
 * campaign run) must accept the right answer and reject each kind of wrong one, and the rings'
 * area signs must be exact at the grid's edge.
 *
 * Scene: square A = [0,10]^2 of surface 0 at the back, square B = [5,15]^2 of surface 1 in
 * front. Visible: all of B, and A without B, the L (0,0) (10,0) (10,5) (5,5) (5,10) (0,10).
 */
#include <string.h>

#include "hp_test.h"
#include "rt_check.h"
#include "rt_geos.h"

#define MAXP 8

typedef struct answer {
    hp_polygon polys[MAXP];
    hp_ring rings[MAXP];
    double xy[64];
    uint32_t np, nr, npts;
} answer;

static void add_poly(answer *a, int32_t surface, const double *xy, uint32_t n) {
    a->polys[a->np++] = (hp_polygon){surface, a->nr, 1};
    a->rings[a->nr++] = (hp_ring){a->npts, n};
    memcpy(a->xy + 2 * a->npts, xy, 2 * n * sizeof *xy);
    a->npts += n;
}

static hp_result result_of(const answer *a) {
    hp_result r = {.polygons = a->polys,
                   .rings = a->rings,
                   .xy = a->xy,
                   .npolygons = a->np,
                   .nrings = a->nr,
                   .npoints = a->npts};
    return r;
}

static const double L[] = {0, 0, 10, 0, 10, 5, 5, 5, 5, 10, 0, 10};
static const double B[] = {5, 5, 15, 5, 15, 15, 5, 15};

/* 1 if the checks accept the answer; the message of the first failure otherwise. */
static int judge(rt_geos *g, const rt_flat *s, const answer *a, char *msg, size_t len) {
    hp_result r = result_of(a);
    int rc = rt_check_valid(g, &r, msg, len);
    if (rc != 1) return rc;
    rt_oracle o = {.tol = 1e-9};
    return rt_geos_oracle(g, s, &r, &o, msg, len);
}

static void check_scene_answers(rt_geos *g) {
    rt_flat s = {0};
    static const int32_t sa[] = {0, 0, 10, 0, 10, 10, 0, 10}, sb[] = {5, 5, 15, 5, 15, 15, 5, 15};
    rt_poly_add_ring(rt_flat_add_poly(&s), sa, 4, 0);
    rt_poly_add_ring(rt_flat_add_poly(&s), sb, 4, 0);
    char msg[300];

    answer right = {0};
    add_poly(&right, 0, L, 6);
    add_poly(&right, 1, B, 4);
    CHECKF(judge(g, &s, &right, msg, sizeof msg) == 1, "the right answer is refused: %s", msg);

    struct {
        const char *what, *expect; /* expect: a word of the message */
        answer a;
    } wrong[5];
    memset(wrong, 0, sizeof wrong);
    static const double lo[] = {0, 0, 10, 0, 10, 5, 0, 5}, hi[] = {0, 5, 5, 5, 5, 10, 0, 10};
    static const double full_a[] = {0, 0, 10, 0, 10, 10, 0, 10};
    static const double small_b[] = {5, 5, 14, 5, 14, 15, 5, 15};
    static const double l_cw[] = {0, 0, 0, 10, 5, 10, 5, 5, 10, 5, 10, 0};
    wrong[0].what = "the L as two polygons sharing an edge", wrong[0].expect = "connected";
    add_poly(&wrong[0].a, 0, lo, 4), add_poly(&wrong[0].a, 0, hi, 4),
        add_poly(&wrong[0].a, 1, B, 4);
    wrong[1].what = "the L twice", wrong[1].expect = "overlap";
    add_poly(&wrong[1].a, 0, L, 6), add_poly(&wrong[1].a, 0, L, 6), add_poly(&wrong[1].a, 1, B, 4);
    wrong[2].what = "all of A, under B", wrong[2].expect = "differs";
    add_poly(&wrong[2].a, 0, full_a, 4), add_poly(&wrong[2].a, 1, B, 4);
    wrong[3].what = "B a unit short", wrong[3].expect = "differs";
    add_poly(&wrong[3].a, 0, L, 6), add_poly(&wrong[3].a, 1, small_b, 4);
    wrong[4].what = "the L clockwise", wrong[4].expect = "signed area";
    add_poly(&wrong[4].a, 0, l_cw, 6), add_poly(&wrong[4].a, 1, B, 4);
    for (size_t i = 0; i < sizeof wrong / sizeof wrong[0]; i++) {
        msg[0] = 0;
        int rc = judge(g, &s, &wrong[i].a, msg, sizeof msg);
        CHECKF(rc == 0 && strstr(msg, wrong[i].expect), "%s: judged %d (%s), want 0 (%s)",
               wrong[i].what, rc, msg, wrong[i].expect);
    }
    rt_flat_free(&s);
}

/* At 2^20: a sliver whose area a floating shoelace sum rounds to 0, and a truly flat ring. */
static void check_exact_ring_area(void) {
    static const double ccw[] = {1048503.9999861534, -1048510.9999584595, 1048504,
                                 -1048511,           1048504.0000000022,  -1048510.9999584596};
    static const double flat[] = {1048575 - 0x1p-31, -1048575 + 0x1p-31,
                                  1048575 - 0x1p-32, -1048575 + 0x1p-32,
                                  1048575,           -1048575};
    char msg[300];
    answer a = {0};
    add_poly(&a, 0, ccw, 3);
    hp_result r = result_of(&a);
    CHECKF(rt_check_rings(&r, msg, sizeof msg) == 1, "sliver of +2.9e-10 refused: %s", msg);
    answer b = {0};
    add_poly(&b, 0, flat, 3);
    r = result_of(&b);
    CHECKF(rt_check_rings(&r, msg, sizeof msg) == 0, "three collinear points accepted");
}

int main(void) {
    rt_geos *g = rt_geos_new();
    REQUIRE(g != NULL);
    check_scene_answers(g);
    check_exact_ring_area();
    rt_geos_free(g);
    return hp_test_report("test_render_oracle");
}
