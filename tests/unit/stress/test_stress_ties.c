/*
 * test_stress_ties.c - depth near-ties, at exact crossings and between coplanar surfaces.
 *
 * Tilted: triangle A on the plane z = d + 2y - x crosses the horizontal edge y = 0 of a flat
 * triangle B (z = 0) at the origin, where A's depth is exactly d; everywhere else over their
 * overlap A is nearer. For d = +1 (and +2) A is in front; for d = 0 the surfaces touch at that
 * one point, a tie of exactly equal x, y, z. Whatever the names, the output must equal d = +2's
 * (a point cannot change a region): the tie takes the order of the pieces around it, not the
 * name rule, which would put B in front there when its name sorts first (until 2026-12-19 that
 * was rejected as contradicting depth orders). Every d >= 0 output must agree with the z-buffer
 * of the triangles (no interior disagreement) and satisfy the invariants. For d = -1 A
 * pierces B near the origin (surfaces intersecting: outside the contract): the render must be
 * rejected with HP_ETOPOLOGY or give a result that satisfies every invariant - never HP_EINTERNAL,
 * never an inconsistent surface list. Each at scales 1 to 3072 (coordinates to 921,600), shifted,
 * and rotated by quarter turns.
 *
 * Flat: two overlapping triangles on planes z and z + e, e = -1, 0, +1, names in both orders:
 * the nearer one wins, at e = 0 the name that sorts first (GEOS oracle with that order).
 */
#include <math.h>
#include <string.h>

#include "hp_test.h"
#include "rt_check.h"
#include "rt_zbuf.h"
#include "st_util.h"

static rt_geos *geos;
static hp_renderer *renderer;
static size_t pierced_rejected, pierced_rendered, touching_rendered;

static hp_vertex rot(hp_vertex v, int q, int32_t tx, int32_t ty) {
    for (int k = 0; k < q; k++) v = (hp_vertex){-v.y, v.x, v.z};
    return (hp_vertex){v.x + tx, v.y + ty, v.z};
}

static GEOSGeometry *footprint(const st_tris *s) {
    GEOSContextHandle_t ctx = rt_geos_ctx(geos);
    GEOSGeometry *u = rt_geos_empty(geos);
    for (size_t i = 0; i < s->n; i++) {
        double xy[6];
        for (int k = 0; k < 3; k++) xy[2 * k] = s->t[i].v[k].x, xy[2 * k + 1] = s->t[i].v[k].y;
        const double *rings[1] = {xy};
        size_t cnt[1] = {3};
        GEOSGeometry *p = rt_geos_evenodd(geos, rings, cnt, 1, 1.0);
        GEOSGeometry *v = GEOSUnion_r(ctx, u, p);
        rt_geos_destroy(geos, p);
        rt_geos_destroy(geos, u);
        u = v;
    }
    return u;
}

static double bbox_area(const st_tris *s) {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i < s->n; i++)
        for (int k = 0; k < 3; k++) {
            lo[0] = fmin(lo[0], s->t[i].v[k].x), hi[0] = fmax(hi[0], s->t[i].v[k].x);
            lo[1] = fmin(lo[1], s->t[i].v[k].y), hi[1] = fmax(hi[1], s->t[i].v[k].y);
        }
    return (hi[0] - lo[0]) * (hi[1] - lo[1]);
}

/* Renders; checks the invariants and (zbuf) the z-buffer; fills *canon. Returns hp_render's rc. */
static int render_check(const st_tris *s, const char *const *names, int zbuf, st_canon *canon,
                        const char *what) {
    rt_built b;
    char err[256] = "";
    REQUIRE(st_tris_build(s, names, &b, err, sizeof err) == 0);
    hp_result res;
    int rc = hp_render(renderer, &b.scene, 0, &res, err, sizeof err);
    CHECKF(rc == 0 || rc == HP_ETOPOLOGY, "%s: render: %s (%s)", what, err, hp_strerror(rc));
    if (rc == 0) {
        char msg[400];
        GEOSGeometry *fp = footprint(s);
        int ck = rt_check_result(geos, &res, fp, bbox_area(s), 1e-9, msg, sizeof msg);
        CHECKF(ck == 1, "%s: %s", what, msg);
        rt_geos_destroy(geos, fp);
        if (zbuf) {
            rt_tri *t = calloc(s->n, sizeof *t);
            double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
            for (size_t i = 0; i < s->n; i++) {
                for (int k = 0; k < 3; k++) {
                    t[i].x[k] = s->t[i].v[k].x, t[i].y[k] = s->t[i].v[k].y;
                    t[i].z[k] = s->t[i].v[k].z;
                    lo[0] = fmin(lo[0], t[i].x[k]), hi[0] = fmax(hi[0], t[i].x[k]);
                    lo[1] = fmin(lo[1], t[i].y[k]), hi[1] = fmax(hi[1], t[i].y[k]);
                }
                t[i].label = s->t[i].surface;
            }
            rt_image za, zb;
            REQUIRE(rt_image_init(&za, 256, lo[0], lo[1], hi[0], hi[1]) == 0);
            REQUIRE(rt_image_init(&zb, 256, lo[0], lo[1], hi[0], hi[1]) == 0);
            rt_zbuf_triangles(&za, t, s->n);
            rt_zbuf_result(&zb, &res);
            rt_zcmp c = rt_zbuf_compare(&za, &zb);
            CHECKF(c.interior == 0, "%s: %zu interior pixels disagree with the z-buffer", what,
                   c.interior);
            rt_image_free(&za);
            rt_image_free(&zb);
            free(t);
        }
        if (canon) st_canon_make(canon, &res, NULL);
    }
    rt_built_free(&b);
    return rc;
}

static void tilted(void) {
    static const char *const ab[2] = {"A", "B"}, *const zb[2] = {"Z", "B"};
    int cases = 0;
    static const int32_t scales[] = {1, 4, 16, 64, 256, 1024, 3072};
    for (size_t si = 0; si < sizeof scales / sizeof *scales; si++)
        for (int q = 0; q < 4; q++) {
            int32_t k = scales[si];
            int32_t tx = (q % 2) * 7919, ty = -(q / 2) * 10007;
            st_canon ref = {0};
            for (int d = 2; d >= -1; d--)
                for (int nm = 0; nm < 2; nm++) {
                    st_tris s = {0};
                    hp_vertex v1 = {-20 * k, -20 * k, d - 20 * k},
                              v2 = {20 * k, 20 * k, d + 20 * k},
                              v3 = {-20 * k, 60 * k, d + 140 * k};
                    st_tris_add(&s, rot(v1, q, tx, ty), rot(v2, q, tx, ty), rot(v3, q, tx, ty), 0);
                    hp_vertex b1 = {-200 * k, 0, 0}, b2 = {200 * k, 0, 0}, b3 = {0, 300 * k, 0};
                    st_tris_add(&s, rot(b1, q, tx, ty), rot(b2, q, tx, ty), rot(b3, q, tx, ty), 1);
                    char what[96];
                    snprintf(what, sizeof what, "tilted k=%d q=%d d=%d names %s/B", (int)k, q, d,
                             nm ? "Z" : "A");
                    st_canon c = {0};
                    int rc = render_check(&s, nm ? zb : ab, d >= 0, d >= 0 ? &c : NULL, what);
                    if (d >= 0) {
                        CHECKF(rc == 0, "%s: rejected", what);
                        touching_rendered += d == 0 && nm && rc == 0;
                        if (!ref.polys && rc == 0) {
                            ref = c;
                            memset(&c, 0, sizeof c);
                        } else if (rc == 0) {
                            char msg[300];
                            CHECKF(st_canon_equal(&ref, &c, 0, msg, sizeof msg),
                                   "%s: differs from d=+2: %s", what, msg);
                        }
                    } else {
                        if (rc == 0)
                            pierced_rendered++;
                        else
                            pierced_rejected++;
                    }
                    st_canon_free(&c);
                    st_tris_free(&s);
                    cases++;
                }
            st_canon_free(&ref);
        }
    printf("tilted near-ties: %d cases; touching with B's name first: %zu rendered as d=+2; "
           "piercing (d=-1): %zu rejected (HP_ETOPOLOGY), %zu rendered consistently\n",
           cases, touching_rendered, pierced_rejected, pierced_rendered);
}

static void flat(void) {
    static const char *const orders[2][2] = {{"A", "B"}, {"B", "A"}};
    int cases = 0;
    static const int32_t scales[] = {1, 10, 100, 1000, 10000, 80000};
    for (size_t si = 0; si < sizeof scales / sizeof *scales; si++)
        for (int e = -1; e <= 1; e++)
            for (int nm = 0; nm < 2; nm++) {
                int32_t k = scales[si];
                st_tris s = {0};
                int32_t z = 1000;
                st_tris_add(&s, (hp_vertex){0, 0, z}, (hp_vertex){10 * k, 0, z},
                            (hp_vertex){0, 10 * k, z}, 0);
                st_tris_add(&s, (hp_vertex){3 * k, -2 * k, z + e},
                            (hp_vertex){12 * k, 7 * k, z + e}, (hp_vertex){3 * k, 7 * k, z + e}, 1);
                char what[96];
                snprintf(what, sizeof what, "flat k=%d e=%d names %s/%s", (int)k, e, orders[nm][0],
                         orders[nm][1]);
                rt_built b;
                char err[256] = "";
                REQUIRE(st_tris_build(&s, orders[nm], &b, err, sizeof err) == 0);
                hp_result res;
                int rc = hp_render(renderer, &b.scene, 0, &res, err, sizeof err);
                CHECKF(rc == 0, "%s: %s", what, err);
                if (rc == 0) { /* the oracle: the same triangles with the expected order */
                    int second_front =
                        e > 0 || (e == 0 && strcmp(orders[nm][1], orders[nm][0]) < 0);
                    rt_flat f = {0};
                    for (int i = 0; i < 2; i++) {
                        rt_poly *p = rt_flat_add_poly(&f);
                        int32_t xy[6];
                        for (int v = 0; v < 3; v++)
                            xy[2 * v] = s.t[i].v[v].x, xy[2 * v + 1] = s.t[i].v[v].y;
                        rt_poly_add_ring(p, xy, 3, 0);
                        p->z = (i == 1) == second_front ? 4 : 0;
                    }
                    rt_oracle o = {.tol = 1e-12};
                    char msg[400];
                    CHECKF(rt_geos_oracle(geos, &f, &res, &o, msg, sizeof msg) == 1, "%s: %s", what,
                           msg);
                    CHECKF(rt_check_flat(geos, &f, &res, 1e-12, msg, sizeof msg) == 1, "%s: %s",
                           what, msg);
                    rt_flat_free(&f);
                }
                rt_built_free(&b);
                st_tris_free(&s);
                cases++;
            }
    printf("flat near-ties: %d cases\n", cases);
}

int main(void) {
    geos = rt_geos_new();
    renderer = hp_renderer_new();
    REQUIRE(geos && renderer);
    tilted();
    flat();
    hp_renderer_free(renderer);
    rt_geos_free(geos);
    return hp_test_report("test_stress_ties");
}
