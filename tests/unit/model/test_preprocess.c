/*
 * test_preprocess.c - every component entry of the model (130 views x (palm + 42 finger
 * settings) = 5,590) preprocesses into a valid renderer component and renders alone: at least one
 * boundary loop, auxiliary curves joining every loop (no QI-unknowable loop), consistent depth
 * orders, and a positive visible area no larger than the summed projected area of its
 * front-facing triangles. The z-buffer oracle on whole poses is tests/bench/pose_check (not yet
 * passing: see the README).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hp_hand.h"
#include "hp_preprocess.h"
#include "hp_test.h"
#include "hp_views.h"

static double result_area(const hp_result *res) {
    double a = 0;
    for (uint32_t k = 0; k < res->nrings; k++) {
        const hp_ring *g = &res->rings[k];
        for (uint32_t i = 0; i < g->count; i++) {
            const double *p = &res->xy[2 * (g->first + i)];
            const double *q = &res->xy[2 * (g->first + (i + 1) % g->count)];
            a += p[0] * q[1] - q[0] * p[1];
        }
    }
    return a / 2;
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

int main(void) {
    hp_view views[130];
    double rad;
    REQUIRE(hp_views_generate(130, views, &rad) == 0);
    hp_renderer *r = hp_renderer_new();
    char err[512];
    int entries = 0, failed = 0;
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            hp_part_mesh pm;
            hp_pre_topo topo;
            REQUIRE(hp_hand_part_mesh(p, s, NULL, &pm, err, sizeof err) == 0);
            REQUIRE(hp_pre_topo_build(&pm.mesh, &topo, err, sizeof err) == 0);
            uint32_t extra[HP_NPARTS], ne = 0;
            if (p == HP_PART_PALM)
                for (int f = 1; f < HP_NPARTS; f++) extra[ne++] = pm.hub[f];
            for (int v = 0; v < 130; v++) {
                hp_pre_input in = {&pm.mesh,
                                   &topo,
                                   views[v].rot,
                                   p,
                                   hp_hand_part_name(p),
                                   pm.core,
                                   pm.ncore,
                                   pm.core_parent,
                                   pm.vertex_core,
                                   extra,
                                   ne,
                                   NULL,
                                   0,
                                   NULL};
                hp_component *c = NULL;
                hp_pre_stats st;
                entries++;
                int rc = hp_preprocess(&in, &c, NULL, NULL, &st, err, sizeof err);
                CHECKF(rc == 0 && st.loops >= 1, "%s setting %d view %d: %s", hp_hand_part_name(p),
                       s, v, err);
                if (rc) {
                    failed++;
                    continue;
                }
                const hp_component *cs[1] = {c};
                hp_scene sc = {cs, 1, HP_NPARTS};
                hp_result res;
                rc = hp_render(r, &sc, 0, &res, err, sizeof err);
                CHECKF(rc == 0, "%s setting %d view %d: render: %s", hp_hand_part_name(p), s, v,
                       err);
                if (!rc) {
                    double a = result_area(&res), fp = footprint(&pm.mesh, views[v].rot);
                    CHECKF(a > 0 && a <= fp * (1 + 1e-9), "%s setting %d view %d: area %g of %g",
                           hp_hand_part_name(p), s, v, a, fp);
                } else {
                    failed++;
                }
                hp_component_free(c);
            }
            hp_part_mesh_free(&pm);
            hp_pre_topo_free(&topo);
        }
    printf("component entries: %d, failed %d\n", entries, failed);
    CHECK(entries == 130 * 43);
    hp_renderer_free(r);
    return hp_test_report("test_preprocess");
}
