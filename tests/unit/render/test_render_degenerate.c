/*
 * test_render_degenerate.c - handcrafted degenerate flat scenes, one function per case, each
 * checked against the GEOS oracle and the output invariants; and invalid inputs that must be
 * rejected with a non-zero code and a message naming the component.
 * Usage: test_render_degenerate [--save DIR] (also writes every case as a scene file).
 */
#include <math.h>
#include <string.h>
#include <sys/stat.h>

#include "hp_test.h"
#include "rt_case.h"

#define TOL 1e-9

static rt_geos *geos;
static hp_renderer *renderer;
static rt_oracle oracle = {.tol = TOL};
static const char *save_dir;

static void save(const rt_flat *s, const char *name, unsigned opt) {
    if (!save_dir) return;
    char path[512];
    snprintf(path, sizeof path, "%s/%s.json", save_dir, name);
    rt_flat_save(path, s, opt);
}

/* The scene must render and agree with the oracle. */
static void expect_ok(rt_flat *s, const char *name) {
    rt_case_result cr;
    int st = rt_case_run(geos, renderer, s, 0, &oracle, &cr);
    CHECKF(st == RT_OK, "%s: %s failed: %s", name, rt_stage_name(st), cr.msg);
    save(s, name, 0);
    rt_flat_free(s);
}

/* The scene must be rejected (by the builder or the renderer) naming component `comp`. */
static void expect_rejected(rt_flat *s, const char *name, unsigned opt, int code,
                            const char *comp) {
    rt_case_result cr;
    int st = rt_case_run(geos, renderer, s, opt, &oracle, &cr);
    CHECKF(st == RT_BUILD || st == RT_RENDER, "%s: not rejected (stage %s: %s)", name,
           rt_stage_name(st), cr.msg);
    if (st == RT_BUILD || st == RT_RENDER) {
        CHECKF(cr.code < 0, "%s: code %d", name, cr.code);
        CHECKF(code == 0 || cr.code == code, "%s: code %d (%s), expected %d (%s): %s", name,
               cr.code, hp_strerror(cr.code), code, hp_strerror(code), cr.msg);
        CHECKF(strstr(cr.msg, comp) != NULL, "%s: message does not name %s: %s", name, comp,
               cr.msg);
    }
    save(s, name, opt);
    rt_flat_free(s);
}

static void ring(rt_poly *p, int hole, size_t n, const int32_t *xy) {
    rt_poly_add_ring(p, xy, n, hole);
}

static void rect(rt_flat *s, int32_t x0, int32_t y0, int32_t x1, int32_t y1) {
    int32_t r[8] = {x0, y0, x1, y0, x1, y1, x0, y1};
    ring(rt_flat_add_poly(s), 0, 4, r);
}

static void shared_edge_two_depths(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    rect(&s, 10, 0, 20, 10);
    expect_ok(&s, "shared_edge_two_depths");
    rect(&s, 10, 0, 20, 10); /* and with the edge covered partly by a third */
    rect(&s, 0, 0, 10, 10);
    rect(&s, 5, 5, 15, 15);
    expect_ok(&s, "shared_edge_two_depths_covered");
}

static void identical_polygons_two_depths(void) {
    rt_flat s = {0};
    int32_t t[6] = {0, 0, 17, 3, 5, 11};
    ring(rt_flat_add_poly(&s), 0, 3, t);
    ring(rt_flat_add_poly(&s), 0, 3, t);
    expect_ok(&s, "identical_polygons_two_depths");
    rect(&s, 0, 0, 10, 10);
    rect(&s, 0, 0, 10, 10);
    rect(&s, 0, 0, 10, 10);
    expect_ok(&s, "identical_squares_three_depths");
}

static void vertex_on_edge(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    int32_t t[6] = {10, 5, 20, 0, 20, 10}; /* apex on the square's right edge */
    ring(rt_flat_add_poly(&s), 0, 3, t);
    int32_t u[6] = {5, 10, 0, 20, 10, 20}; /* apex on the top edge, from above */
    ring(rt_flat_add_poly(&s), 0, 3, u);
    int32_t v[6] = {5, 5, 15, 2, 15, 8}; /* crossing edge with vertex inside */
    ring(rt_flat_add_poly(&s), 0, 3, v);
    expect_ok(&s, "vertex_on_edge");
    int32_t w[6] = {10, 5, 0, 0, 0, 10}; /* apex on the edge from inside, in front */
    rect(&s, 0, 0, 10, 10);
    ring(rt_flat_add_poly(&s), 0, 3, w);
    expect_ok(&s, "vertex_on_edge_from_inside");
}

static void t_junctions(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    rect(&s, 10, 0, 20, 5);
    rect(&s, 10, 5, 20, 10);
    expect_ok(&s, "t_junction_right");
    rect(&s, 10, 5, 20, 10);
    rect(&s, 10, 0, 20, 5);
    rect(&s, 0, 0, 10, 10);
    expect_ok(&s, "t_junction_right_reversed_depths");
    rect(&s, 0, 0, 20, 10);
    rect(&s, 0, 10, 10, 20);
    rect(&s, 10, 10, 20, 20);
    expect_ok(&s, "t_junction_top");
}

static void vertical_edges_and_overlaps(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    rect(&s, 10, 2, 20, 8);
    rect(&s, 5, -5, 10, 20);
    expect_ok(&s, "vertical_overlaps");
    rect(&s, 0, 0, 10, 10);
    rect(&s, 0, 3, 10, 7); /* both vertical edges overlap, same x */
    rect(&s, 10, -10, 12, 30);
    expect_ok(&s, "vertical_overlaps_same_x");
    int32_t a[6] = {0, 0, 0, 20, 10, 10}, b[6] = {0, 5, 0, 15, -10, 10};
    ring(rt_flat_add_poly(&s), 0, 3, a);
    ring(rt_flat_add_poly(&s), 0, 3, b);
    expect_ok(&s, "vertical_edge_shared_partly");
}

static void hole_touching_outer_at_vertex(void) {
    rt_flat s = {0};
    rt_poly *p = rt_flat_add_poly(&s);
    int32_t outer[8] = {0, 0, 10, 0, 10, 10, 0, 10}, hole[6] = {5, 0, 7, 5, 3, 5};
    ring(p, 0, 4, outer);
    ring(p, 1, 3, hole);
    rect(&s, 4, -3, 12, 3);
    expect_ok(&s, "hole_touching_outer_on_edge");
    p = rt_flat_add_poly(&s);
    int32_t hole2[6] = {0, 0, 5, 2, 2, 5};
    ring(p, 0, 4, outer);
    ring(p, 1, 3, hole2);
    rect(&s, -5, -5, 1, 1);
    expect_ok(&s, "hole_touching_outer_at_corner");
    rect(&s, -5, -5, 1, 1); /* the same, behind */
    p = rt_flat_add_poly(&s);
    ring(p, 0, 4, outer);
    ring(p, 1, 3, hole2);
    expect_ok(&s, "hole_touching_outer_at_corner_front");
}

static void two_squares_touching_at_corner(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    rect(&s, 10, 10, 20, 20);
    expect_ok(&s, "two_squares_touching_at_corner");
    rect(&s, 0, 10, 10, 20);
    rect(&s, 10, 0, 20, 10);
    rect(&s, 0, 0, 10, 10);
    rect(&s, 10, 10, 20, 20);
    expect_ok(&s, "four_squares_touching_at_corner");
}

static void nested_polygons(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 30, 30);
    rect(&s, 10, 10, 20, 20);
    expect_ok(&s, "nested_front_inside");
    rect(&s, 0, 0, 30, 30);
    rect(&s, 5, 5, 25, 25);
    rect(&s, 10, 10, 20, 20);
    rect(&s, 12, 12, 18, 18);
    expect_ok(&s, "nested_four_deep");
    rt_poly *p = rt_flat_add_poly(&s); /* a ring with a hole, another polygon in the hole */
    int32_t outer[8] = {0, 0, 30, 0, 30, 30, 0, 30}, hole[8] = {10, 10, 20, 10, 20, 20, 10, 20};
    ring(p, 0, 4, outer);
    ring(p, 1, 4, hole);
    rect(&s, 12, 12, 18, 18);
    expect_ok(&s, "island_in_hole");
}

static void fan_of_triangles(void) {
    rt_flat s = {0};
    /* 200 wedges around (0, 0), neighbours sharing edges, depths alternating by index. */
    for (int i = 0; i < 200; i++) {
        double a0 = 2 * M_PI * i / 200, a1 = 2 * M_PI * (i + 1) / 200;
        int32_t t[6] = {0,
                        0,
                        (int32_t)llround(100000 * cos(a0)),
                        (int32_t)llround(100000 * sin(a0)),
                        (int32_t)llround(100000 * cos(a1)),
                        (int32_t)llround(100000 * sin(a1))};
        ring(rt_flat_add_poly(&s), 0, 3, t);
    }
    expect_ok(&s, "fan_200_wedges");
    for (int i = 0; i < 200; i++) { /* overlapping: each spans 7 steps */
        double a0 = 2 * M_PI * i / 200, a1 = 2 * M_PI * (i + 7) / 200;
        int32_t t[6] = {0,
                        0,
                        (int32_t)llround(1000 * cos(a0)),
                        (int32_t)llround(1000 * sin(a0)),
                        (int32_t)llround(1000 * cos(a1)),
                        (int32_t)llround(1000 * sin(a1))};
        ring(rt_flat_add_poly(&s), 0, 3, t);
    }
    expect_ok(&s, "fan_200_overlapping");
}

static void fully_covered_and_covering(void) {
    rt_flat s = {0};
    rect(&s, 3, 3, 5, 5);
    rect(&s, 0, 0, 10, 10);
    expect_ok(&s, "polygon_fully_covered");
    rect(&s, 3, 3, 5, 5);
    rect(&s, 0, 0, 10, 10); /* covered exactly: same square in front */
    rect(&s, 0, 0, 10, 10);
    expect_ok(&s, "polygon_exactly_covered");
    for (int i = 0; i < 6; i++) rect(&s, i, 2 * i, i + 3, 2 * i + 5);
    rect(&s, -1, -1, 20, 20);
    expect_ok(&s, "polygon_covering_others");
}

static void single_polygon(void) {
    rt_flat s = {0};
    int32_t t[10] = {0, 0, 40, 10, 20, 15, 30, 40, 5, 20};
    ring(rt_flat_add_poly(&s), 0, 5, t);
    expect_ok(&s, "single_polygon");
    rect(&s, -HP_GRID_MAX + 8 + 8, -HP_GRID_MAX + 16, HP_GRID_MAX, HP_GRID_MAX);
    expect_ok(&s, "single_polygon_whole_grid");
}

static void zero_length_and_repeated_vertices(void) {
    rt_flat s = {0};
    int32_t t[] = {0, 0, 0, 0, 10, 0, 10, 0, 10, 0, 10, 10, 0, 10, 0, 0};
    ring(rt_flat_add_poly(&s), 0, 8, t);
    int32_t u[] = {5, 5, 15, 5, 15, 5, 15, 15, 5, 15};
    ring(rt_flat_add_poly(&s), 0, 5, u);
    expect_ok(&s, "zero_length_and_repeated_vertices");
}

static void nearly_parallel_edges(void) {
    rt_flat s = {0};
    int32_t a[6] = {-1000000, 0, 1000000, 1, -1000000, 3};
    int32_t b[6] = {-1000000, 1, 1000000, 0, 1000000, 4};
    ring(rt_flat_add_poly(&s), 0, 3, a);
    ring(rt_flat_add_poly(&s), 0, 3, b);
    expect_ok(&s, "nearly_parallel_edges");
    int32_t c[8] = {0, 0, 1000000, 999999, 1000000, 1000000, 0, 1};
    int32_t d[8] = {0, 1, 1000000, 999998, 1000000, 999999, 0, 2};
    ring(rt_flat_add_poly(&s), 0, 4, c);
    ring(rt_flat_add_poly(&s), 0, 4, d);
    expect_ok(&s, "nearly_parallel_thin_strips");
}

/* --- invalid inputs ----------------------------------------------------------------------- */

static void invalid_bow_tie(void) {
    rt_flat s = {0};
    rect(&s, -20, -20, -10, -10);
    int32_t t[8] = {0, 0, 10, 10, 10, 0, 0, 10};
    ring(rt_flat_add_poly(&s), 0, 4, t);
    expect_rejected(&s, "invalid-bow-tie", 0, 0, "P001");
}

static void invalid_surface_outside(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    int32_t t[8] = {2, 2, 8, 2, 8, 8, 2, 8};
    ring(rt_flat_add_poly(&s), 1, 4, t); /* its only ring marked a hole: surface outside */
    expect_rejected(&s, "invalid-surface-outside", 0, 0, "P001");
}

static void invalid_overlapping_rings(void) {
    rt_flat s = {0};
    rt_poly *p = rt_flat_add_poly(&s);
    int32_t a[8] = {0, 0, 10, 0, 10, 10, 0, 10}, b[8] = {5, 5, 15, 5, 15, 15, 5, 15};
    ring(p, 0, 4, a);
    ring(p, 0, 4, b);
    expect_rejected(&s, "invalid-overlapping-rings-one-component", 0, 0, "P000");
    p = rt_flat_add_poly(&s); /* a hole crossing its outer ring */
    int32_t h[8] = {5, 5, 15, 5, 15, 8, 5, 8};
    ring(p, 0, 4, a);
    ring(p, 1, 4, h);
    expect_rejected(&s, "invalid-hole-crossing-outer", 0, 0, "P000");
    p = rt_flat_add_poly(&s); /* two outer rings, one inside the other: no crossing to see */
    int32_t in[8] = {2, 2, 8, 2, 8, 8, 2, 8};
    ring(p, 0, 4, a);
    ring(p, 0, 4, in);
    expect_rejected(&s, "invalid-nested-outer-rings-one-component", 0, HP_ETOPOLOGY, "P000");
}

static void invalid_off_grid(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 10, 10);
    rect(&s, 0, 0, HP_GRID_MAX + 1, 10);
    expect_rejected(&s, "invalid-off-grid", 0, HP_EINVAL, "P001");
}

static void invalid_no_aux(void) {
    rt_flat s = {0};
    rect(&s, 0, 0, 30, 30);
    rect(&s, 10, 10, 20, 20);
    expect_rejected(&s, "invalid-loop-without-aux", RT_NO_AUX, HP_ECONNECT, "P001");
}

int main(int argc, char **argv) {
    if (argc > 2 && strcmp(argv[1], "--save") == 0) {
        save_dir = argv[2];
        mkdir(save_dir, 0777);
    }
    geos = rt_geos_new();
    renderer = hp_renderer_new();
    REQUIRE(geos && renderer);
    shared_edge_two_depths();
    identical_polygons_two_depths();
    vertex_on_edge();
    t_junctions();
    vertical_edges_and_overlaps();
    hole_touching_outer_at_vertex();
    two_squares_touching_at_corner();
    nested_polygons();
    fan_of_triangles();
    fully_covered_and_covering();
    single_polygon();
    zero_length_and_repeated_vertices();
    nearly_parallel_edges();
    invalid_bow_tie();
    invalid_surface_outside();
    invalid_overlapping_rings();
    invalid_off_grid();
    invalid_no_aux();
    printf("largest oracle difference: %.3g of the bbox area\n", oracle.max_rel);
    hp_renderer_free(renderer);
    rt_geos_free(geos);
    return hp_test_report("test_render_degenerate");
}
