/*
 * test_polyfill.c - the scanline fill against an even-odd point-in-polygon oracle at every
 * pixel centre: random star rings with holes, a comb whose rows hold more than 32 crossings
 * (the fill's long-row path), later polygons painting over earlier ones, and pixels no polygon
 * covers keeping their value. The fill from a labelled boundary (hp_polyfill_boundary) against
 * it, bit for bit, on the same scenes' rings taken as edges and on nodes just below a row's line.
 * Two polygons sharing an edge through a pixel centre: it goes to exactly one. Results with
 * indices or surfaces out of range refused.
 * Centres within 1e-9 pixels of an edge are left out: the fill's tie rule there is exact only up to
 * its own rounding.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_polyfill.h"
#include "hp_test.h"

enum { W = 97, H = 61, KEEP = 200 };

typedef struct scene {
    hp_polygon polys[8];
    hp_ring rings[16];
    double xy[2 * 4096];
    uint32_t npolys, nrings, npoints;
} scene;

static uint64_t rng = 88172645463325252ull;
static double uniform(void) {
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void begin_poly(scene *s, int32_t surface) {
    s->polys[s->npolys++] = (hp_polygon){.surface = surface, .ring_first = s->nrings};
}

static void add_ring(scene *s, const double *xy, uint32_t n) {
    s->rings[s->nrings++] = (hp_ring){s->npoints, n};
    memcpy(s->xy + 2 * s->npoints, xy, 2 * n * sizeof *xy);
    s->npoints += n;
    s->polys[s->npolys - 1].ring_count++;
}

static void star(scene *s, double cx, double cy, double r0, double r1, uint32_t n) {
    double xy[2 * 512];
    for (uint32_t i = 0; i < n; i++) {
        double a = 2 * M_PI * i / n, r = r0 + (r1 - r0) * uniform();
        xy[2 * i] = cx + r * cos(a), xy[2 * i + 1] = cy + r * sin(a);
    }
    add_ring(s, xy, n);
}

static hp_result result_of(const scene *s) {
    hp_result r;
    memset(&r, 0, sizeof r);
    r.polygons = s->polys, r.rings = s->rings, r.xy = s->xy;
    r.npolygons = s->npolys, r.nrings = s->nrings, r.npoints = s->npoints;
    return r;
}

/* Even-odd test of pixel centre (px, py) (pixels, y down) against polygon p; -1 when the centre
 * is within 1e-9 pixels of one of its edges. The map is angle 0, so pixel coordinates are
 * (x - cx) k + W / 2 and H / 2 - (y - cy) k exactly as the fill computes them. */
static int inside(const scene *s, const hp_polygon *p, const hp_polyfill_map *m, double px,
                  double py) {
    int in = 0;
    for (uint32_t r = 0; r < p->ring_count; r++) {
        const hp_ring *ring = &s->rings[p->ring_first + r];
        const double *xy = s->xy + 2 * ring->first;
        for (uint32_t i = 0; i < ring->count; i++) {
            uint32_t j = i + 1 == ring->count ? 0 : i + 1;
            double ax = (xy[2 * i] - m->cx) * m->k + W / 2.0,
                   ay = H / 2.0 - (xy[2 * i + 1] - m->cy) * m->k;
            double bx = (xy[2 * j] - m->cx) * m->k + W / 2.0,
                   by = H / 2.0 - (xy[2 * j + 1] - m->cy) * m->k;
            double ex = bx - ax, ey = by - ay;
            double t = ((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey);
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            double qx = ax + t * ex - px, qy = ay + t * ey - py;
            if (qx * qx + qy * qy < 1e-18) return -1;
            if ((ay > py) != (by > py) && px < ax + (py - ay) * ex / ey) in = !in;
        }
    }
    return in;
}

/* Fills the scene and compares every pixel with the oracle: the last polygon that holds a
 * centre labels it, and untouched pixels keep KEEP. Returns the pixels compared. */
static int check_scene(const scene *s, const hp_polyfill_map *m, const char *what) {
    static uint8_t img[W * H];
    memset(img, KEEP, sizeof img);
    hp_result res = result_of(s);
    REQUIRE(hp_polyfill_result(&res, 1.0, m, img, W, H) == 0);
    int compared = 0, bad = 0;
    for (int row = 0; row < H; row++)
        for (int col = 0; col < W; col++) {
            int want = KEEP, skip = 0;
            for (uint32_t i = 0; i < s->npolys; i++) {
                int in = inside(s, &s->polys[i], m, col + 0.5, row + 0.5);
                if (in < 0) skip = 1;
                if (in > 0) want = s->polys[i].surface + 1;
            }
            if (skip) continue;
            compared++;
            if (img[row * W + col] != want && bad++ < 3)
                CHECKF(0, "%s: pixel (%d, %d) is %d, expected %d", what, col, row,
                       img[row * W + col], want);
        }
    CHECKF(bad == 0, "%s: %d of %d pixels differ", what, bad, compared);
    return compared;
}

/* The scene's rings as a labelled boundary: each ring edge an hp_bedge of two points with its
 * polygon's surface on the left (outer rings counter-clockwise, holes clockwise) and nothing on
 * the right. Its fill crosses the rows where the rings do, at the same doubles. */
static hp_result boundary_of(const scene *s, hp_bedge *e, double *bxy) {
    hp_result r = result_of(s);
    uint32_t n = 0;
    for (uint32_t p = 0; p < s->npolys; p++)
        for (uint32_t k = 0; k < s->polys[p].ring_count; k++) {
            const hp_ring *g = &s->rings[s->polys[p].ring_first + k];
            for (uint32_t i = 0; i < g->count; i++) {
                uint32_t a = g->first + (i ? i - 1 : g->count - 1), b = g->first + i;
                memcpy(bxy + 4 * n, s->xy + 2 * a, 2 * sizeof *bxy);
                memcpy(bxy + 4 * n + 2, s->xy + 2 * b, 2 * sizeof *bxy);
                e[n] = (hp_bedge){2 * n, 2, s->polys[p].surface, HP_NONE};
                n++;
            }
        }
    r.boundary = 1, r.bedges = e, r.bxy = bxy, r.nbedges = n, r.nbpoints = 2 * n;
    return r;
}

/* hp_polyfill_boundary on the scene's rings turned into edges paints exactly what the polygon
 * fill paints (surfaces ascending with the polygons, so that the paint orders agree). */
static int same_as_boundary(const scene *s, const hp_polyfill_map *m, const char *what) {
    static uint8_t a[W * H], b[W * H];
    static hp_bedge e[4096];
    static double bxy[4 * 4096];
    hp_result res = result_of(s), bd = boundary_of(s, e, bxy);
    memset(a, KEEP, sizeof a);
    memset(b, KEEP, sizeof b);
    REQUIRE(hp_polyfill_result(&res, 1.0, m, a, W, H) == 0);
    REQUIRE(hp_polyfill_boundary(&bd, 1.0, m, b, W, H) == 0);
    int same = !memcmp(a, b, sizeof a);
    CHECKF(same, "%s: the boundary fill differs from the polygon fill", what);
    return same;
}

/* Two edges meeting a few ulps below a row's centre line cross it at x that rounding may put in
 * either order: a rule reading one label per crossing would carry a wrong one across the row;
 * filled label by label, only the sliver between them could change, and here nothing does. */
static void near_line_nodes(void) {
    int trials = hp_test_scaled(2000), ok = 0;
    for (int t = 0; t < trials; t++) {
        scene s = {0};
        double ny = -(1 + t % 6) * 0x1p-48; /* ulps of the pixel y 30.5, row 30's centre line */
        double tri[6] = {-6 + 4 * uniform(),  0.5 + 4 * uniform(), 2 + 4 * uniform(),
                         0.5 + 4 * uniform(), -2 + 4 * uniform(),  ny};
        double sq[8] = {-12, -8, 12, -8, 12, 8, -12, 8};
        begin_poly(&s, 0);
        add_ring(&s, sq, 4);
        begin_poly(&s, 1);
        if (tri[0] < tri[2]) { /* counter-clockwise: P, N, Q with P left of Q */
            double ring[6] = {tri[0], tri[1], tri[4], tri[5], tri[2], tri[3]};
            add_ring(&s, ring, 3);
        } else {
            double ring[6] = {tri[2], tri[3], tri[4], tri[5], tri[0], tri[1]};
            add_ring(&s, ring, 3);
        }
        hp_polyfill_map m = {0, 0, 0, 1};
        ok += same_as_boundary(&s, &m, "near-line node");
    }
    printf("polyfill: %d of %d scenes with a node just below a row's line filled the same\n", ok,
           trials);
}

static void random_stars(void) {
    int trials = hp_test_scaled(100);
    for (int trial = 0; trial < trials; trial++) {
        scene s = {0};
        uint32_t np = 1 + trial % 4;
        for (uint32_t i = 0; i < np; i++) {
            begin_poly(&s, (int32_t)i);
            double cx = 20 * uniform() - 10, cy = 14 * uniform() - 7;
            star(&s, cx, cy, 2 + 6 * uniform(), 6 + 10 * uniform(),
                 3 + (uint32_t)(100 * uniform()));
            if (trial % 3 == 0) star(&s, cx, cy, 0.5, 2.5, 7); /* a hole, crossing it or not */
        }
        hp_polyfill_map m = {0.3 * uniform(), -0.2 * uniform(), 0, 2 + 3 * uniform()};
        check_scene(&s, &m, "random stars");
        same_as_boundary(&s, &m, "random stars");
        m.angle = 2 * M_PI * uniform();
        same_as_boundary(&s, &m, "random stars, turned");
    }
}

/* A comb of 40 teeth: each row through the teeth holds 80 crossings of one polygon. */
static void comb(void) {
    scene s = {0};
    double xy[2 * 164];
    uint32_t n = 0;
    xy[2 * n] = -20.3, xy[2 * n + 1] = -10.1, n++;
    xy[2 * n] = 20.3, xy[2 * n + 1] = -10.1, n++;
    for (int t = 39; t >= 0; t--) { /* back along the top: up a tooth, across, down */
        double x0 = -20.3 + t * 1.015, x1 = x0 + 0.5;
        xy[2 * n] = x1 + 0.5, xy[2 * n + 1] = -4.05, n++;
        xy[2 * n] = x1, xy[2 * n + 1] = 12.2, n++;
        xy[2 * n] = x0, xy[2 * n + 1] = 12.2, n++;
        xy[2 * n] = x0, xy[2 * n + 1] = -4.05, n++;
    }
    begin_poly(&s, 3);
    add_ring(&s, xy, n);
    hp_polyfill_map m = {0.017, 0.013, 0, 2.3};
    int compared = check_scene(&s, &m, "comb");
    same_as_boundary(&s, &m, "comb");
    CHECK(compared > W * H / 2);
}

/* Two triangles on either side of an edge through pixel centre (3.5, 3.5), up to rounding: each
 * ring walks the shared edge the other way, and the centre must go to exactly one of them (the
 * header's promise to polygons that tile the plane). Interpolating from each edge's first point
 * gave ulp-different x for the two and left about 1.6% of such centres to neither, 1% to both. */
static void shared_edges(void) {
    int trials = hp_test_scaled(20000), once = 0;
    for (int t = 0; t < trials; t++) {
        double cx = -0.5, cy = 0.5; /* the source point of that centre */
        double b = 1.5 + 2 * uniform(), a = (uniform() - 0.5) * b, r = 0.2 + uniform();
        double px = cx + a, py = cy + b, qx = cx - a * r, qy = cy - b * r;
        double left[6] = {px, py, qx, qy, cx - 3, cy}, right[6] = {qx, qy, px, py, cx + 3, cy};
        scene s = {0};
        begin_poly(&s, 0);
        add_ring(&s, left, 3);
        begin_poly(&s, 1);
        add_ring(&s, right, 3);
        hp_result res = result_of(&s);
        hp_polyfill_map m = {0, 0, 0, 1};
        uint8_t one[2][64];
        for (int k = 0; k < 2; k++) { /* each triangle alone */
            res.polygons = s.polys + k, res.npolygons = 1;
            memset(one[k], 0, sizeof one[k]);
            REQUIRE(hp_polyfill_result(&res, 1.0, &m, one[k], 8, 8) == 0);
        }
        once += (one[0][3 * 8 + 3] != 0) + (one[1][3 * 8 + 3] != 0) == 1;
    }
    CHECKF(once == trials, "a centre on a shared edge went to neither or both in %d of %d",
           trials - once, trials);
}

/* A result that is not a render's: rings or points beyond the arrays, a surface whose label would
 * not fit a byte, and a side beyond HP_POLYFILL_MAX_SIDE (whose row count could overflow an int),
 * all refused, not read. */
static void bad_results(void) {
    double xy[8] = {0, 0, 10, 0, 10, 10, 0, 10};
    hp_ring ring = {0, 4};
    hp_polygon poly = {0, 0, 1};
    hp_result res = {
        .polygons = &poly, .rings = &ring, .xy = xy, .npolygons = 1, .nrings = 1, .npoints = 4};
    hp_polyfill_map m = {5, 5, 0, 3};
    static uint8_t lab[64 * 64];
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == 0);
    poly.ring_count = 2;
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == -1);
    poly.ring_count = 1, ring.count = 5;
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == -1);
    ring.count = 4, poly.surface = 255;
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == -1);
    poly.surface = HP_NONE;
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == -1);
    poly.surface = 254;
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == 0 && lab[32 * 64 + 20] == 255);
    /* sides beyond the limit are refused before anything is allocated or painted */
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 1, INT32_MAX) == -1);
    CHECK(hp_polyfill_result(&res, 1.0, &m, lab, HP_POLYFILL_MAX_SIDE + 1, 1) == -1);
}

/* Input no render makes, handled without undefined behaviour: an empty ring paints nothing,
 * points far beyond the image or NaN convert no out-of-range double to int (UBSan would stop
 * the test), and a map that is not finite is refused. */
static void extremes(void) {
    double xy[8] = {0, 0, 10, 0, 10, 10, 0, 10};
    hp_ring ring = {0, 4};
    hp_polygon poly = {0, 0, 1};
    hp_result res = {
        .polygons = &poly, .rings = &ring, .xy = xy, .npolygons = 1, .nrings = 1, .npoints = 4};
    static uint8_t lab[64 * 64];
    hp_polyfill_map m = {5, 5, 0, 3};
    int painted;
#define PAINT(want_rc)                                                                             \
    do {                                                                                           \
        memset(lab, 0, sizeof lab);                                                                \
        CHECK(hp_polyfill_result(&res, 1.0, &m, lab, 64, 64) == (want_rc));                        \
        painted = 0;                                                                               \
        for (int i = 0; i < 64 * 64; i++) painted += lab[i] != 0;                                  \
    } while (0)
    PAINT(0);
    CHECK(painted == 30 * 30); /* the oracle of the plain case: 3 pixels per unit, 10 units */
    ring.count = 0;
    PAINT(0);
    CHECK(painted == 0);
    ring.count = 4;
    m.k = 1e12; /* the square covers the whole image */
    PAINT(0);
    CHECK(painted == 64 * 64);
    m.k = 3;
    xy[2] = 1e300;
    PAINT(0);
    xy[2] = NAN;
    PAINT(0);
    xy[2] = 10;
    m.k = INFINITY;
    PAINT(-1);
    m.k = 3, m.cx = NAN;
    PAINT(-1);
#undef PAINT
}

int main(void) {
    random_stars();
    comb();
    near_line_nodes();
    shared_edges();
    bad_results();
    extremes();
    return hp_test_report("polyfill");
}
