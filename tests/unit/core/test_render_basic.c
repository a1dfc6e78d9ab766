/*
 * test_render_basic.c - the renderer on small scenes with known answers: overlapping squares in
 * both depth orders, a hole, disjoint components without aux curves, a QI-unknowable loop, a
 * seam, order independence and exact translation, hidden surfaces, exact ring orientation.
 */
#include <string.h>

#include "hp_build.h"
#include "hp_render.h"
#include "hp_test.h"

static int tx, ty; /* translation applied to every point of the next squares */

static hp_component *square(const char *name, int surf, int x0, int y0, int s, int z, int aux) {
    hp_builder *b = hp_builder_new(name);
    x0 += tx;
    y0 += ty;
    hp_vertex pts[4] = {{x0, y0, z}, {x0 + s, y0, z}, {x0 + s, y0 + s, z}, {x0, y0 + s, z}};
    char err[256];
    REQUIRE(hp_builder_boundary(b, pts, 4, 1, surf, HP_NONE, NULL, err, sizeof err) == 0);
    if (aux) {
        hp_vertex a[3] = {{x0, y0, z}, {-1000 + tx, y0, z - 2}, {-1008 + tx, -1008 + ty, 0}};
        REQUIRE(hp_builder_aux(b, a, 3, err, sizeof err) == 0);
    }
    hp_component *c;
    REQUIRE(hp_builder_finish(b, &c, err, sizeof err) == 0);
    hp_builder_free(b);
    return c;
}

static double ring_area(const hp_result *r, const hp_ring *g) {
    double a = 0;
    for (uint32_t i = 0; i < g->count; i++) {
        const double *p = &r->xy[2 * (g->first + i)],
                     *q = &r->xy[2 * (g->first + (i + 1) % g->count)];
        a += p[0] * q[1] - q[0] * p[1];
    }
    return a / 2;
}

static double surface_area(const hp_result *r, int surf) {
    double a = 0;
    for (uint32_t i = 0; i < r->npolygons; i++)
        if (r->polygons[i].surface == surf)
            for (uint32_t k = 0; k < r->polygons[i].ring_count; k++)
                a += ring_area(r, &r->rings[r->polygons[i].ring_first + k]);
    return a;
}

static int render(hp_renderer *rd, const hp_component **cs, uint32_t n, hp_result *res, char *err) {
    hp_scene sc = {cs, n, 4, NULL, NULL};
    return hp_render(rd, &sc, 0, res, err, 512);
}

static void test_overlap_orders(hp_renderer *rd) {
    hp_component *a = square("A", 0, 0, 0, 100, 0, 1), *b = square("B", 1, 50, 50, 100, 4, 1);
    hp_component *b2 = square("B", 1, 50, 50, 100, -4, 1);
    const hp_component *cs[2] = {a, b};
    hp_result res;
    char err[512];
    CHECKF(render(rd, cs, 2, &res, err) == 0, "%s", err);
    CHECK(res.npolygons == 2);
    CHECK(surface_area(&res, 0) == 7500 && surface_area(&res, 1) == 10000);
    cs[1] = b2;
    CHECKF(render(rd, cs, 2, &res, err) == 0, "%s", err);
    CHECK(surface_area(&res, 0) == 10000 && surface_area(&res, 1) == 7500);
    /* every outer ring counter-clockwise */
    for (uint32_t i = 0; i < res.npolygons; i++)
        CHECK(ring_area(&res, &res.rings[res.polygons[i].ring_first]) > 0);
    hp_component_free(a);
    hp_component_free(b);
    hp_component_free(b2);
}

static void test_hole(hp_renderer *rd) {
    hp_component *a = square("A", 0, 0, 0, 100, 0, 1), *b = square("B", 1, 20, 20, 30, 4, 1);
    const hp_component *cs[2] = {a, b};
    hp_result res;
    char err[512];
    CHECKF(render(rd, cs, 2, &res, err) == 0, "%s", err);
    REQUIRE(res.npolygons == 2);
    CHECK(res.polygons[0].surface == 0 && res.polygons[0].ring_count == 2);
    CHECK(ring_area(&res, &res.rings[res.polygons[0].ring_first + 1]) == -900); /* hole CW */
    CHECK(surface_area(&res, 0) == 10000 - 900);
    hp_component_free(a);
    hp_component_free(b);
}

static void test_isolated_without_aux(hp_renderer *rd) {
    hp_component *a = square("A", 0, 0, 0, 10, 0, 0), *b = square("B", 1, 50, 0, 10, 4, 0);
    const hp_component *cs[2] = {a, b};
    hp_result res;
    char err[512];
    CHECKF(render(rd, cs, 2, &res, err) == 0, "%s", err);
    CHECK(res.npolygons == 2 && surface_area(&res, 0) == 100 && surface_area(&res, 1) == 100);
    hp_component_free(a);
    hp_component_free(b);
}

static void test_unconnected_loop(hp_renderer *rd) {
    /* B lies inside A with no aux curve: its QI cannot be known */
    hp_component *a = square("A", 0, 0, 0, 100, 0, 0), *b = square("B", 1, 20, 20, 30, 4, 0);
    const hp_component *cs[2] = {a, b};
    hp_result res;
    char err[512] = "";
    int rc = render(rd, cs, 2, &res, err);
    CHECKF(rc == HP_ECONNECT, "rc %d", rc);
    CHECK(strstr(err, "component 'B'") != NULL);
    hp_component_free(a);
    hp_component_free(b);
}

static void test_order_and_translation(hp_renderer *rd) {
    hp_component *a = square("A", 0, 0, 0, 100, 0, 1), *b = square("B", 1, 37, -20, 41, 4, 1);
    hp_component *c = square("C", 2, 10, 30, 70, 8, 1);
    const hp_component *cs[3] = {a, b, c}, *cs2[3] = {c, a, b};
    hp_result r1;
    char err[512];
    CHECKF(render(rd, cs, 3, &r1, err) == 0, "%s", err);
    uint32_t np = r1.npoints;
    double *xy = malloc(2 * np * sizeof *xy);
    memcpy(xy, r1.xy, 2 * np * sizeof *xy);
    hp_result r2;
    CHECKF(render(rd, cs2, 3, &r2, err) == 0, "%s", err);
    CHECK(r2.npoints == np && memcmp(xy, r2.xy, 2 * np * sizeof *xy) == 0);
    tx = 12345;
    ty = -777;
    hp_component *a3 = square("A", 0, 0, 0, 100, 0, 1), *b3 = square("B", 1, 37, -20, 41, 4, 1);
    hp_component *c3 = square("C", 2, 10, 30, 70, 8, 1);
    tx = ty = 0;
    const hp_component *cs3[3] = {b3, c3, a3};
    hp_result r3;
    CHECKF(render(rd, cs3, 3, &r3, err) == 0, "%s", err);
    int same = r3.npoints == np;
    for (uint32_t i = 0; same && i < np; i++)
        same = r3.xy[2 * i] == xy[2 * i] + 12345 && r3.xy[2 * i + 1] == xy[2 * i + 1] - 777;
    CHECK(same);
    hp_component_free(a3);
    hp_component_free(b3);
    hp_component_free(c3);
    free(xy);
    hp_component_free(a);
    hp_component_free(b);
    hp_component_free(c);
}

/* A hidden surface is not drawn but still takes part: squares A (0) behind B (1) behind C (2),
 * C over both; hiding B shows A wherever B covered it and C where it is; hiding C shows A and
 * B as if C were not there; hiding all draws nothing. */
static void test_hidden(hp_renderer *rd) {
    hp_component *a = square("A", 0, 0, 0, 100, 0, 1), *b = square("B", 1, 50, 50, 100, 4, 1),
                 *c = square("C", 2, 60, 40, 20, 8, 1);
    const hp_component *cs[3] = {a, b, c};
    hp_result res;
    char err[512];
    uint8_t hide_b[4] = {0, 1, 0, 0}, hide_c[4] = {0, 0, 1, 0}, hide_all[4] = {1, 1, 1, 1};
    hp_scene sc = {cs, 3, 4, NULL, NULL};
    CHECKF(hp_render(rd, &sc, 0, &res, err, sizeof err) == 0, "%s", err);
    CHECK(surface_area(&res, 0) == 7300 && surface_area(&res, 1) == 9800);
    CHECK(surface_area(&res, 2) == 400);
    sc.hidden = hide_b;
    CHECKF(hp_render(rd, &sc, 0, &res, err, sizeof err) == 0, "%s", err);
    CHECK(surface_area(&res, 0) == 9600 && surface_area(&res, 1) == 0);
    CHECK(surface_area(&res, 2) == 400);
    for (uint32_t i = 0; i < res.npolygons; i++) CHECK(res.polygons[i].surface != 1);
    sc.hidden = hide_c;
    CHECKF(hp_render(rd, &sc, 0, &res, err, sizeof err) == 0, "%s", err);
    CHECK(surface_area(&res, 0) == 7500 && surface_area(&res, 1) == 10000);
    CHECK(surface_area(&res, 2) == 0);
    sc.hidden = hide_all;
    CHECKF(hp_render(rd, &sc, 0, &res, err, sizeof err) == 0, "%s", err);
    CHECK(res.npolygons == 0);
    hp_component_free(a);
    hp_component_free(b);
    hp_component_free(c);
}

/* hp_ring_area_sign is exact: a sliver far from the origin (an output of the scene fuzzer's
 * corpus file sliver-far-from-the-origin-whose-double-area-is-zero.json), whose shoelace sum in
 * doubles is 0, has the positive area it has exactly (1.85e-6). */
static void test_area_sign(void) {
    const double sq[8] = {0, 0, 2, 0, 2, 2, 0, 2}, rev[8] = {0, 2, 2, 2, 2, 0, 0, 0};
    const double line[6] = {0, 0, 1, 1, 3, 3};
    const double sliver[6] = {
        -524290,           -524288, -524289.0147245866, -524287.0147321036, -524289.0147339727,
        -524287.0147377316};
    CHECK(hp_ring_area_sign(sq, 4) == 1 && hp_ring_area_sign(rev, 4) == -1);
    CHECK(hp_ring_area_sign(line, 3) == 0);
    double naive = 0;
    for (int k = 0; k < 3; k++)
        naive += sliver[2 * k] * sliver[2 * ((k + 1) % 3) + 1] -
                 sliver[2 * ((k + 1) % 3)] * sliver[2 * k + 1];
    CHECKF(naive == 0, "the doubles' own sum is %g", naive);
    CHECK(hp_ring_area_sign(sliver, 3) == 1);
}

int main(void) {
    hp_renderer *rd = hp_renderer_new();
    test_overlap_orders(rd);
    test_hole(rd);
    test_isolated_without_aux(rd);
    test_unconnected_loop(rd);
    test_order_and_translation(rd);
    test_hidden(rd);
    test_area_sign();
    hp_renderer_free(rd);
    return hp_test_report("test_render_basic");
}
