/*
 * test_boundary.c - the pose feature from a render's labelled boundary (HP_RENDER_BOUNDARY),
 * which the database build and every search take, against the same feature from the render's
 * polygons: the edges give each part the area of its polygons, the frame agrees to rounding,
 * the grids agree, and the fill from the edges paints what the polygon fill paints except at
 * centres on an edge - also where the map puts boundary nodes exactly on rows' centre lines,
 * the ties the edge fill orders as just below the line. The boundary-only render gives the very
 * same feature.
 */
#include "rt_boundary.h"
#include "search_fixture.h"

#define DB "search_boundary.db"

enum { SIDE = 1024 };

static hp_complib *lib;
static hp_poseset ps;

/* The fill's map of a source point to pixel coordinates, in long double. */
static void to_px(const hp_polyfill_map *m, int w, int h, double x, double y, long double *px,
                  long double *py) {
    long double c = cosl(m->angle), s = sinl(m->angle), dx = x - m->cx, dy = y - m->cy;
    *px = (c * dx + s * dy) * m->k + w / 2.0L;
    *py = h / 2.0L - (-s * dx + c * dy) * m->k;
}

/* Whether pixel centre (px, py) lies within 1e-6 pixels of one of the polygons' ring edges. */
static int near_edge(const hp_result *res, const hp_polyfill_map *m, long double px,
                     long double py) {
    for (uint32_t k = 0; k < res->nrings; k++) {
        const hp_ring *r = &res->rings[k];
        const double *xy = res->xy + 2 * (size_t)r->first;
        for (uint32_t i = 0; i < r->count; i++) {
            uint32_t j = i + 1 < r->count ? i + 1 : 0;
            long double ax, ay, bx, by;
            to_px(m, SIDE, SIDE, xy[2 * i], xy[2 * i + 1], &ax, &ay);
            to_px(m, SIDE, SIDE, xy[2 * j], xy[2 * j + 1], &bx, &by);
            long double ex = bx - ax, ey = by - ay, l2 = ex * ex + ey * ey;
            long double t = l2 > 0 ? ((px - ax) * ex + (py - ay) * ey) / l2 : 0;
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            long double qx = ax + t * ex - px, qy = ay + t * ey - py;
            if (qx * qx + qy * qy < 1e-12L) return 1;
        }
    }
    return 0;
}

/* The boundary fill against the polygon fill under map m: differing pixels must sit on an
 * edge. Returns how many differ off every edge. */
static int compare_fills(const hp_result *res, const hp_polyfill_map *m, uint8_t *a, uint8_t *b,
                         const char *what, uint32_t id) {
    hp_result polys = *res;
    polys.boundary = 0;
    memset(a, 0, SIDE * SIDE);
    memset(b, 0, SIDE * SIDE);
    REQUIRE(!hp_polyfill_boundary(res, 1.0, m, a, SIDE, SIDE));
    REQUIRE(!hp_polyfill_result(&polys, 1.0, m, b, SIDE, SIDE));
    int off = 0;
    for (int row = 0; row < SIDE; row++)
        for (int col = 0; col < SIDE; col++) {
            size_t i = (size_t)row * SIDE + (size_t)col;
            if (a[i] == b[i] || near_edge(res, m, col + 0.5L, row + 0.5L)) continue;
            if (off++ < 3)
                CHECKF(0,
                       "pose %u, %s map: pixel (%d, %d) is %d from the edges, %d from the polygons",
                       id, what, col, row, a[i], b[i]);
        }
    return off;
}

/* How many boundary edges leave grid point (x, y) downwards (to smaller y): on a row's centre
 * line, those are the crossings that tie there. */
static int edges_down(const hp_result *res, double x, double y) {
    int n = 0;
    for (uint32_t f = 0; f < res->nbedges; f++) {
        const hp_bedge *c = &res->bedges[f];
        if (c->count < 2) continue; /* rt_check_boundary has reported it */
        const double *q = res->bxy + 2 * (size_t)c->first;
        for (int end = 0; end < 2; end++) {
            const double *p = end ? q + 2 * (c->count - 1) : q, *next = end ? p - 2 : p + 2;
            n += p[0] == x && p[1] == y && next[1] < y;
        }
    }
    return n;
}

/* The grid node (integer coordinates) with the most boundary edges leaving it downwards. */
static int busiest_grid_node(const hp_result *res, double *x, double *y) {
    int best = 0;
    for (uint32_t e = 0; e < res->nbedges; e++)
        for (int end = 0; end < 2; end++) {
            const hp_bedge *b = &res->bedges[e];
            if (b->count < 2) continue;
            const double *p = res->bxy + 2 * ((size_t)b->first + (end ? b->count - 1 : 0));
            if (p[0] != floor(p[0]) || p[1] != floor(p[1])) continue;
            int n = edges_down(res, p[0], p[1]);
            if (n > best) best = n, *x = p[0], *y = p[1];
        }
    return best;
}

/* Boundary points lying exactly on a row's centre line under map m (the ties). */
static int points_on_rows(const hp_result *res, const hp_polyfill_map *m) {
    int n = 0;
    for (uint32_t i = 0; i < res->nbpoints; i++) {
        long double px, py;
        to_px(m, SIDE, SIDE, res->bxy[2 * i], res->bxy[2 * i + 1], &px, &py);
        n += py - 0.5L == floorl(py - 0.5L) && py > 0 && py < SIDE;
    }
    return n;
}

static void frames_agree(const hp_feature_frame *a, const hp_feature_frame *b, uint32_t id) {
    double rg = a->rg, da = fabs(remainder(a->angle - b->angle, 2 * M_PI));
    CHECKF(fabs(a->cx - b->cx) <= 1e-9 * rg && fabs(a->cy - b->cy) <= 1e-9 * rg &&
               fabs(a->rg - b->rg) <= 1e-9 * rg && fabs(a->area - b->area) <= 1e-9 * a->area &&
               da <= 1e-9 && a->by_fingers == b->by_fingers,
           "pose %u: frames differ: (%.17g, %.17g) rg %.17g angle %.17g, against (%.17g, %.17g) "
           "rg %.17g angle %.17g",
           id, a->cx, a->cy, a->rg, a->angle, b->cx, b->cy, b->rg, b->angle);
}

int main(void) {
    char err[512];
    REQUIRE(!fixture_db(DB, 97));
    store *st = store_open(DB, err, sizeof err);
    REQUIRE(st);
    REQUIRE(!hp_poseset_load(st, &ps, err, sizeof err));
    REQUIRE(!hp_complib_load(st, 4, &lib, err, sizeof err));
    store_close(st);
    hp_renderer *r = hp_renderer_new();
    uint8_t *a = malloc(SIDE * SIDE), *b = malloc(SIDE * SIDE);
    REQUIRE(r && a && b);
    uint64_t s = 2026;
    int poses = hp_test_scaled(120), grids_differ = 0, worst = 0, off = 0, ties = 0, busy = 0,
        tied = 0;
    for (int i = 0; i < poses; i++) {
        uint32_t id =
            hp_pose_id((int)(fixture_rand(&s) % 4), ps.codes[fixture_rand(&s) % ps.ncodes]);
        hp_pose pose;
        hp_pose_of_id(id, &pose);
        /* every third pose some parts only: a finger alone (its frame the principal axis) or
         * the palm with some fingers (fingers join one another only through the palm) */
        unsigned all = (1u << HP_NPARTS) - 1, mask = all;
        if (i % 6 == 0) mask = 1u << (1 + fixture_rand(&s) % (HP_NPARTS - 1));
        if (i % 6 == 3) mask = 1u | (unsigned)(fixture_rand(&s) % all);
        hp_result res;
        int rc = hp_complib_render(lib, r, &pose, mask, &res, err, sizeof err);
        CHECKF(!rc, "pose %u, parts %#x: %s", id, mask, err);
        if (rc) continue;
        CHECKF(rt_check_boundary(&res, HP_NPARTS, err, sizeof err), "pose %u: %s", id, err);
        hp_result polys = res;
        polys.boundary = 0;
        hp_feature fb, fp;
        hp_feature_frame rb, rp;
        REQUIRE(!hp_feature_from_result(&res, 1 / HP_MODEL_SCALE, &fb, &rb));
        REQUIRE(!hp_feature_from_result(&polys, 1 / HP_MODEL_SCALE, &fp, &rp));
        frames_agree(&rb, &rp, id);
        int d = (int)hp_feature_distance(&fb, &fp);
        grids_differ += d > 0;
        if (d > worst) worst = d;
        /* a centre turned into the other side by rounding: a cell or two of a pose at most */
        CHECKF(d <= 2, "pose %u: the grids differ in %d cells", id, d);
        /* the fills, in grid units: a turned map, then one with a boundary node on a row's line */
        double k = 256 / (5 * rb.rg * HP_MODEL_SCALE);
        hp_polyfill_map turned = {rb.cx * HP_MODEL_SCALE, rb.cy * HP_MODEL_SCALE,
                                  (double)(fixture_rand(&s) % 3600) / 1800 * M_PI, k};
        off += compare_fills(&res, &turned, a, b, "turned", id);
        double nx = 0, ny = 0;
        int deg = busiest_grid_node(&res, &nx, &ny);
        if (deg >= 2) {
            hp_polyfill_map lined = {nx + 300, ny + 512, 0, 1.0 / 1024}; /* ny on row 512's line */
            ties += points_on_rows(&res, &lined);
            if (deg > busy) busy = deg;
            tied++;
            off += compare_fills(&res, &lined, a, b, "aligned", id);
        }
        if (mask == all) { /* the boundary-only render: the very same feature and frame */
            hp_feature fo;
            hp_feature_frame ro;
            REQUIRE(!hp_complib_feature(lib, r, id, &fo, &ro, err, sizeof err));
            CHECKF(!memcmp(&fo, &fb, sizeof fo) && ro.cx == rb.cx && ro.cy == rb.cy &&
                       ro.rg == rb.rg && ro.angle == rb.angle && ro.area == rb.area &&
                       ro.by_fingers == rb.by_fingers,
                   "pose %u: the boundary-only render's feature differs", id);
        }
    }
    printf("boundary: %d poses, %d with grids differing from the polygons' (worst %d cells); "
           "%d boundary points on rows' centre lines; %d nodes with up to %d edges tying there\n",
           poses, grids_differ, worst, ties, tied, busy);
    CHECKF(off == 0, "%d pixels differ off every edge", off);
    CHECKF(grids_differ * 50 <= poses, "%d of %d poses' grids differ", grids_differ, poses);
    CHECK(tied > poses / 4 && busy >= 2); /* the aligned maps did reach the ties */
    free(a);
    free(b);
    hp_renderer_free(r);
    hp_complib_free(lib);
    hp_poseset_free(&ps);
    return hp_test_report("search_boundary");
}
