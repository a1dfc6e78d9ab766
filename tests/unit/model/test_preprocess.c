/*
 * test_preprocess.c - every component entry of the model (130 views x (palm + 42 finger
 * settings) = 5,590) preprocesses into a valid renderer component and renders alone: at least one
 * boundary loop, auxiliary curves joining every loop (no QI-unknowable loop), consistent depth
 * orders, and labels that agree with a z-buffer rasterisation of the part's full mesh on
 * >= 99.5% of covered pixels, every disagreement on a boundary pixel (HP_PIXELS, default 512;
 * the README reports the 1024 px run). Entries are built as the database builds them, with the
 * simplification's tolerance (hp_simplify.h), and compared with the same entry built from every
 * loop point: the visible areas differ by at most the tolerance times the perimeter. Whole
 * poses: tests/bench/pose_check.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hp_hand.h"
#include "hp_mesh.h"
#include "hp_preprocess.h"
#include "hp_test.h"
#include "hp_views.h"
#include "rt_zbuf.h"

/* The result's area (its rings' signed areas summed) and the length of all its rings. */
static void result_measures(const hp_result *res, double *area, double *perimeter) {
    double a = 0, l = 0;
    for (uint32_t k = 0; k < res->nrings; k++) {
        const hp_ring *g = &res->rings[k];
        for (uint32_t i = 0; i < g->count; i++) {
            const double *p = &res->xy[2 * (g->first + i)];
            const double *q = &res->xy[2 * (g->first + (i + 1) % g->count)];
            a += p[0] * q[1] - q[0] * p[1];
            l += hypot(q[0] - p[0], q[1] - p[1]);
        }
    }
    *area = a / 2;
    *perimeter = l;
}

/* Summed projected area of the front-facing triangles: an upper bound on the visible area. */
static double footprint(const hp_mesh *m, const double *rot) {
    double a = 0;
    for (uint32_t t = 0; t < m->nt; t++) {
        hp_vertex q[3];
        for (int k = 0; k < 3; k++) hp_pre_quantise(rot, &m->v[3 * m->tri[3 * t + k]], &q[k]);
        double s = ((double)q[1].x - q[0].x) * ((double)q[2].y - q[0].y) -
                   ((double)q[1].y - q[0].y) * ((double)q[2].x - q[0].x);
        if (s > 0) a += s / 2;
    }
    return a;
}

/* The part's full mesh by z-buffer against the rendered polygons, over the mesh's extent. */
static rt_zcmp compare_zbuf(const hp_mesh *m, const double *rot, const hp_result *res, int label,
                            int npx) {
    rt_tri *t = malloc(m->nt * sizeof *t);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (uint32_t i = 0; i < m->nt; i++) {
        for (int k = 0; k < 3; k++) {
            hp_vertex q;
            hp_pre_quantise(rot, &m->v[3 * m->tri[3 * i + k]], &q);
            t[i].x[k] = q.x;
            t[i].y[k] = q.y;
            t[i].z[k] = q.z;
            lo[0] = fmin(lo[0], q.x);
            hi[0] = fmax(hi[0], q.x);
            lo[1] = fmin(lo[1], q.y);
            hi[1] = fmax(hi[1], q.y);
        }
        t[i].label = label;
    }
    double side = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.02;
    double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
    /* one pair of images for the whole run: only the window changes */
    static rt_image za, zb;
    if (za.n != npx) {
        rt_image_free(&za);
        rt_image_free(&zb);
        rt_image_init(&za, npx, 0, 0, 1, 1);
        rt_image_init(&zb, npx, 0, 0, 1, 1);
    }
    rt_image *im[2] = {&za, &zb};
    for (int k = 0; k < 2; k++) {
        im[k]->x0 = cx - side / 2;
        im[k]->y0 = cy - side / 2;
        im[k]->x1 = cx + side / 2;
        im[k]->y1 = cy + side / 2;
        for (size_t i = 0; i < (size_t)npx * npx; i++) {
            im[k]->label[i] = RT_EMPTY;
            im[k]->depth[i] = -INFINITY;
        }
    }
    rt_zbuf_triangles(&za, t, m->nt);
    rt_zbuf_result(&zb, res);
    rt_zcmp cmp = rt_zbuf_compare(&za, &zb);
    free(t);
    return cmp;
}

/* ---- the simplified pass failing: the full one decides (found in review) ---- */

#define UNIT (1.0 / HP_MODEL_SCALE) /* one grid unit in mm */

/* A polygon (counter-clockwise from +z) extruded over z in [z0, z1], fanned from vertex 0. */
static hp_mesh prism(const double (*p)[2], int n, double z0, double z1) {
    hp_mesh m = {malloc(6 * (size_t)n * sizeof(double)),
                 malloc(3 * (4 * (size_t)n - 4) * sizeof(uint32_t)), 2 * (uint32_t)n, 0};
    REQUIRE(m.v && m.tri);
    for (int i = 0; i < n; i++) {
        double *t = &m.v[3 * i], *b = &m.v[3 * (n + i)];
        t[0] = b[0] = p[i][0];
        t[1] = b[1] = p[i][1];
        t[2] = z1;
        b[2] = z0;
    }
    uint32_t *f = m.tri, un = (uint32_t)n;
    for (uint32_t i = 1; i + 1 < un; i++) {
        *f++ = 0, *f++ = i, *f++ = i + 1;
        *f++ = un, *f++ = un + i + 1, *f++ = un + i;
    }
    for (uint32_t i = 0; i < un; i++) {
        uint32_t j = (i + 1) % un;
        *f++ = i, *f++ = un + i, *f++ = un + j;
        *f++ = i, *f++ = un + j, *f++ = j;
    }
    m.nt = (uint32_t)((f - m.tri) / 3);
    return m;
}

/* Both passes of one input: the full one builds, and so does the simplified one, in full. */
static void check_fallback(const hp_mesh *m, hp_pre_input *in, const char *what) {
    hp_pre_topo topo;
    char err[256];
    REQUIRE(hp_pre_topo_build(m, &topo, err, sizeof err) == 0);
    in->topo = &topo;
    hp_component *c0 = NULL, *c1 = NULL;
    hp_pre_stats st0, st1;
    in->simplify_tol = 0;
    int rc0 = hp_preprocess(in, &c0, NULL, NULL, &st0, err, sizeof err);
    CHECKF(rc0 == 0, "%s, every point: %s", what, err);
    in->simplify_tol = HP_PRE_SIMPLIFY_TOL;
    int rc1 = hp_preprocess(in, &c1, NULL, NULL, &st1, err, sizeof err);
    CHECKF(rc1 == 0 && st1.unsimplified == 1, "%s, simplified: rc %d (%s)", what, rc1,
           rc1 ? err : "built simplified");
    if (!rc0 && !rc1)
        CHECKF(c1->ncurves == c0->ncurves && c1->nverts == c0->nverts, "%s: %u/%u against %u/%u",
               what, c1->ncurves, c1->nverts, c0->ncurves, c0->nverts);
    hp_component_free(c0);
    hp_component_free(c1);
    hp_pre_topo_free(&topo);
}

static void test_simplified_fails(void) {
    /* a flat octahedron whose outline is two grid units wide collapses to a segment */
    double L = 10000 * UNIT, w = UNIT, h = 100 * UNIT;
    double v[] = {-L, 0, 0, 0, -w, 0, L, 0, 0, 0, w, 0, 0, 0, h, 0, 0, -h};
    uint32_t t[] = {4, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 5, 1, 0, 5, 2, 1, 5, 3, 2, 5, 0, 3};
    hp_mesh oct = {v, t, 6, 8};
    hp_pre_input in = {.mesh = &oct, .surface = 0, .name = "sliver"};
    check_fallback(&oct, &in, "a sliver");

    /* a finger whose only clear link to the palm leaves from a collinear point the simplification
     * drops: two boxes block every line from the others */
    const double finger[7][2] = {{-10, -2}, {10, -2}, {10, 0}, {5, 0}, {0, 0}, {-5, 0}, {-10, 0}};
    const double boxa[4][2] = {{-8, 3}, {-2, 3}, {-2, 7}, {-8, 7}};
    const double boxb[4][2] = {{2, 3}, {8, 3}, {8, 7}, {2, 7}};
    hp_mesh fm = prism(finger, 7, -1, 1), oa = prism(boxa, 4, -3, 3), ob = prism(boxb, 4, -3, 3);
    const hp_mesh *obst[2] = {&oa, &ob};
    const int32_t S = HP_MODEL_SCALE; /* a palm vertex at (0, 10) mm walking +x, its sheet on +y */
    hp_pre_anchor palm = {{0, 10 * S, S}, {-5 * S, 10 * S, S}, {5 * S, 10 * S, S}};
    hp_pre_input fin = {.mesh = &fm,
                        .surface = 1,
                        .name = "finger",
                        .anchors = &palm,
                        .nanchors = 1,
                        .obstacles = obst,
                        .nobstacles = 2};
    check_fallback(&fm, &fin, "a link from a dropped point");
    hp_mesh_free(&fm);
    hp_mesh_free(&oa);
    hp_mesh_free(&ob);
}

/* Coordinates beyond the grid are refused, not wrapped back onto it. */
static void test_quantise_range(void) {
    static const double xs[] = {256.1, 524288.0, 1048576.0, -1048576.0, 1e300, NAN};
    for (size_t i = 0; i < sizeof xs / sizeof *xs; i++) {
        double p[3] = {xs[i], 0, 0};
        hp_vertex q;
        hp_pre_quantise(NULL, p, &q);
        CHECKF(q.x > HP_GRID_MAX || q.x < -HP_GRID_MAX, "x = %g mm -> %d", xs[i], q.x);
    }
    double p[3] = {-255.9, 255.9, 0};
    hp_vertex q;
    hp_pre_quantise(NULL, p, &q);
    CHECK(q.x == -1048166 && q.y == 1048166 && q.z == 0);
}

int main(void) {
    test_simplified_fails();
    test_quantise_range();
    int npx = getenv("HP_PIXELS") ? atoi(getenv("HP_PIXELS")) : 512;
    double worst = 1, worst_area = 0;
    size_t dropped = 0, full_verts = 0;
    int unsimplified = 0;
    hp_view views[130];
    double rad;
    REQUIRE(hp_views_generate(130, views, &rad) == 0);
    hp_renderer *r = hp_renderer_new(), *r0 = hp_renderer_new(); /* r0: the full entries */
    REQUIRE(r && r0);
    char err[512];
    int entries = 0, failed = 0, step = 100 / hp_test_scaled(100); /* every view; fewer: memcheck */
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            hp_part_mesh pm;
            hp_pre_topo topo;
            REQUIRE(hp_hand_part_mesh(p, s, NULL, &pm, err, sizeof err) == 0);
            REQUIRE(hp_pre_topo_build(&pm.mesh, &topo, err, sizeof err) == 0);
            uint32_t extra[HP_NPARTS], ne = 0;
            if (p == HP_PART_PALM)
                for (int f = 1; f < HP_NPARTS; f++) extra[ne++] = pm.hub[f];
            for (int v = 0; v < 130; v += step) {
                hp_pre_input in = {.mesh = &pm.mesh,
                                   .topo = &topo,
                                   .rot = views[v].rot,
                                   .surface = p,
                                   .name = hp_hand_part_name(p),
                                   .core = pm.core,
                                   .ncore = pm.ncore,
                                   .core_parent = pm.core_parent,
                                   .vertex_core = pm.vertex_core,
                                   .extra_core = extra,
                                   .nextra = ne};
                hp_component *c = NULL, *c0 = NULL;
                hp_pre_stats st;
                entries++;
                REQUIRE(hp_preprocess(&in, &c0, NULL, NULL, NULL, err, sizeof err) == 0);
                in.simplify_tol = HP_PRE_SIMPLIFY_TOL;
                int rc = hp_preprocess(&in, &c, NULL, NULL, &st, err, sizeof err);
                dropped += st.dropped;
                unsimplified += st.unsimplified;
                full_verts += c0->nverts;
                CHECKF(rc == 0 && st.loops >= 1, "%s setting %d view %d: %s", hp_hand_part_name(p),
                       s, v, err);
                if (rc) {
                    failed++;
                    continue;
                }
                const hp_component *cs[1] = {c};
                hp_scene sc = {cs, 1, HP_NPARTS, NULL, NULL};
                hp_result res;
                rc = hp_render(r, &sc, 0, &res, err, sizeof err);
                CHECKF(rc == 0, "%s setting %d view %d: render: %s", hp_hand_part_name(p), s, v,
                       err);
                hp_result res0;
                const hp_component *cs0[1] = {c0};
                hp_scene sc0 = {cs0, 1, HP_NPARTS, NULL, NULL};
                if (!rc) {
                    double a, per, a0, per0, fp = footprint(&pm.mesh, views[v].rot);
                    result_measures(&res, &a, &per);
                    /* dropped points of a concave stretch move it out by up to the tolerance */
                    CHECKF(a > 0 && a <= fp * (1 + 1e-9) + HP_PRE_SIMPLIFY_TOL * per,
                           "%s setting %d view %d: area %g of %g", hp_hand_part_name(p), s, v, a,
                           fp);
                    REQUIRE(hp_render(r0, &sc0, 0, &res0, err, sizeof err) == 0);
                    result_measures(&res0, &a0, &per0);
                    CHECKF(fabs(a - a0) <= HP_PRE_SIMPLIFY_TOL * per,
                           "%s setting %d view %d: area %.17g simplified, %.17g in full (perimeter "
                           "%g)",
                           hp_hand_part_name(p), s, v, a, a0, per);
                    if (fabs(a - a0) > worst_area * per) worst_area = fabs(a - a0) / per;
                    rt_zcmp cmp = compare_zbuf(&pm.mesh, views[v].rot, &res, p, npx);
                    if (cmp.fraction < worst) worst = cmp.fraction;
                    CHECKF(cmp.fraction >= 0.995 && cmp.interior == 0,
                           "%s setting %d view %d: agreement %.5f, %zu interior disagreements",
                           hp_hand_part_name(p), s, v, cmp.fraction, cmp.interior);
                } else {
                    failed++;
                }
                hp_component_free(c);
                hp_component_free(c0);
            }
            hp_part_mesh_free(&pm);
            hp_pre_topo_free(&topo);
        }
    printf("component entries: %d, failed %d, worst z-buffer agreement %.5f at %d px\n", entries,
           failed, worst, npx);
    printf("simplification (tolerance %d unit): %zu of %zu loop vertices dropped, %d entries built "
           "in full; largest area change %.3g units per unit of perimeter\n",
           HP_PRE_SIMPLIFY_TOL, dropped, full_verts, unsimplified, worst_area);
    CHECK(dropped > 0);
    CHECK(entries == (130 + step - 1) / step * 43);
    hp_renderer_free(r);
    hp_renderer_free(r0);
    return hp_test_report("test_preprocess");
}
