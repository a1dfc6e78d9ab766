/* test_zbuf.c - the z-buffer oracle on its own: shapes whose pixels are known by hand. */
#include <math.h>
#include <string.h>

#include "hp_test.h"
#include "rt_zbuf.h"

/* A result with one ring per polygon, from static arrays. */
typedef struct one_ring_result {
    hp_polygon polys[4];
    hp_ring rings[4];
    double xy[64];
    hp_result res;
} one_ring_result;

static void add_ring(one_ring_result *o, int32_t surface, const double *xy, uint32_t n) {
    hp_result *r = &o->res;
    o->rings[r->nrings] = (hp_ring){r->npoints, n};
    o->polys[r->npolygons] = (hp_polygon){surface, r->nrings, 1};
    memcpy(&o->xy[2 * r->npoints], xy, 2 * n * sizeof *xy);
    r->npoints += n;
    r->nrings++;
    r->npolygons++;
    r->polygons = o->polys;
    r->rings = o->rings;
    r->xy = o->xy;
}

static size_t count_label(const rt_image *im, int32_t l) {
    size_t c = 0;
    for (int i = 0; i < im->n * im->n; i++) c += im->label[i] == l;
    return c;
}

/* Two triangles tiling a square, with pixel centres exactly on the shared diagonal. */
static void test_square_tiling(void) {
    rt_tri t1 = {{0, 8, 8}, {0, 0, 8}, {0, 0, 0}, 1};
    rt_tri t2 = {{0, 8, 0}, {0, 8, 8}, {0, 0, 0}, 2};
    rt_image a, b;
    REQUIRE(rt_image_init(&a, 8, 0, 0, 8, 8) == 0);
    REQUIRE(rt_image_init(&b, 8, 0, 0, 8, 8) == 0);
    rt_zbuf_triangles(&a, &t1, 1);
    rt_zbuf_triangles(&b, &t2, 1);
    size_t both = 0, none = 0;
    for (int i = 0; i < 64; i++) {
        both += a.label[i] != RT_EMPTY && b.label[i] != RT_EMPTY;
        none += a.label[i] == RT_EMPTY && b.label[i] == RT_EMPTY;
    }
    CHECKF(both == 0 && none == 0, "both %zu none %zu", both, none);
    CHECK(count_label(&a, 1) + count_label(&b, 2) == 64);

    /* The square as one polygon against both triangles with one label. */
    rt_image z, p;
    REQUIRE(rt_image_init(&z, 32, -1, -1, 9, 9) == 0);
    REQUIRE(rt_image_init(&p, 32, -1, -1, 9, 9) == 0);
    rt_tri ts[2] = {t1, t2};
    ts[0].label = ts[1].label = 0;
    rt_zbuf_triangles(&z, ts, 2);
    one_ring_result o = {0};
    const double sq[] = {0, 0, 8, 0, 8, 8, 0, 8};
    add_ring(&o, 0, sq, 4);
    rt_zbuf_result(&p, &o.res);
    rt_zcmp c = rt_zbuf_compare(&z, &p);
    CHECKF(c.interior == 0, "interior disagreements %zu at (%d, %d)", c.interior, c.first_i,
           c.first_j);
    CHECKF(c.fraction > 0.95, "fraction %g", c.fraction);
    /* Inside pixels of the square: (9 units -> 32 px) roughly 8*3.2 squared. */
    CHECK(count_label(&p, 0) > 500 && count_label(&p, 0) < 750);
    rt_image_free(&a);
    rt_image_free(&b);
    rt_image_free(&z);
    rt_image_free(&p);
}

/* Two overlapping triangles at different depths, each order of drawing. */
static void test_overlap_depth(void) {
    rt_tri back = {{0, 10, 0}, {0, 0, 10}, {0, 0, 0}, 0};
    rt_tri front = {{2, 12, 2}, {2, 2, 12}, {1, 1, 1}, 1};
    rt_tri order1[2] = {back, front}, order2[2] = {front, back};
    rt_image a, b, p;
    REQUIRE(rt_image_init(&a, 64, -1, -1, 13, 13) == 0);
    REQUIRE(rt_image_init(&b, 64, -1, -1, 13, 13) == 0);
    REQUIRE(rt_image_init(&p, 64, -1, -1, 13, 13) == 0);
    rt_zbuf_triangles(&a, order1, 2);
    rt_zbuf_triangles(&b, order2, 2);
    CHECK(memcmp(a.label, b.label, 64 * 64 * sizeof *a.label) == 0);
    /* (3, 3) lies in both: the front one wins. Pixel of centre (3, 3)? Choose its index. */
    int i = (int)floor((3 - a.x0) / (14.0 / 64)), j = (int)floor((a.y1 - 3) / (14.0 / 64));
    CHECK(a.label[j * 64 + i] == 1);
    i = (int)floor((0.5 - a.x0) / (14.0 / 64));
    j = (int)floor((a.y1 - 0.5) / (14.0 / 64));
    CHECK(a.label[j * 64 + i] == 0);

    /* The visible polygons by hand: back minus front, and front. */
    one_ring_result o = {0};
    const double vis_back[] = {0, 0, 10, 0, 8, 2, 2, 2, 2, 8, 0, 10};
    const double vis_front[] = {2, 2, 12, 2, 2, 12};
    add_ring(&o, 0, vis_back, 6);
    add_ring(&o, 1, vis_front, 3);
    rt_zbuf_result(&p, &o.res);
    rt_zcmp c = rt_zbuf_compare(&a, &p);
    CHECKF(c.interior == 0, "interior disagreements %zu at (%d, %d)", c.interior, c.first_i,
           c.first_j);
    CHECKF(c.fraction > 0.97, "fraction %g", c.fraction);

    /* A wrong answer (labels swapped) must show interior disagreements. */
    o.polys[0].surface = 1;
    o.polys[1].surface = 0;
    rt_image q;
    REQUIRE(rt_image_init(&q, 64, -1, -1, 13, 13) == 0);
    rt_zbuf_result(&q, &o.res);
    c = rt_zbuf_compare(&a, &q);
    CHECK(c.interior > 100);
    rt_image_free(&a);
    rt_image_free(&b);
    rt_image_free(&p);
    rt_image_free(&q);
}

/* A tilted triangle crossing a flat one: the label changes where the depths cross. */
static void test_depth_interpolation(void) {
    rt_tri flat = {{0, 10, 10}, {0, 0, 10}, {5, 5, 5}, 0};
    rt_tri tilt = {{0, 10, 0}, {0, 0, 10}, {0, 10, 0}, 1}; /* z = x */
    rt_tri ts[2] = {flat, tilt};
    rt_image a;
    REQUIRE(rt_image_init(&a, 20, 0, 0, 10, 10) == 0);
    rt_zbuf_triangles(&a, ts, 2);
    /* Row at y = 0.75 (j = 18): x < 5 -> flat (0) wins, x > 5 -> tilt (1). */
    CHECK(a.label[18 * 20 + 2] == 0);
    CHECK(a.label[18 * 20 + 15] == 1);
    rt_image_free(&a);
}

/* A polygon with a hole: even-odd leaves the hole empty. */
static void test_hole(void) {
    hp_polygon poly = {3, 0, 2};
    hp_ring rings[2] = {{0, 4}, {4, 4}};
    const double xy[] = {0, 0, 10, 0, 10, 10, 0, 10, 3, 3, 3, 7, 7, 7, 7, 3};
    hp_result res = {.polygons = &poly, .rings = rings, .xy = xy, 1, 2, 8, {0}};
    rt_image a;
    REQUIRE(rt_image_init(&a, 10, 0, 0, 10, 10) == 0);
    rt_zbuf_result(&a, &res);
    CHECK(count_label(&a, 3) == 100 - 16);
    CHECK(a.label[5 * 10 + 5] == RT_EMPTY);
    rt_image_free(&a);
}

int main(void) {
    test_square_tiling();
    test_overlap_depth();
    test_depth_interpolation();
    test_hole();
    return hp_test_report("test_zbuf");
}
