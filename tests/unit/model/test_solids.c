/*
 * test_solids.c - curved closed solids through preprocessing and the renderer against a z-buffer
 * at 1024 x 1024 pixels in all 130 views: a UV sphere, a torus (inner silhouette with cusps and
 * self-occlusion; about a thousand folds over the views), and both together, the sphere inside the
 * torus's hole, joined by a link through both solids. Labels must agree on >= 99.5% of covered
 * pixels with every disagreement on a boundary pixel. HP_PIXELS sets the image size.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hp_preprocess.h"
#include "hp_test.h"
#include "hp_views.h"
#include "rt_zbuf.h"

typedef struct solid {
    hp_mesh m;
    double *core;
    uint32_t *vcore;
    int32_t *parent;
    uint32_t ncore;
    hp_pre_topo topo;
} solid;

/* A surface of revolution sampled on an nu x nv grid: torus (R, r) or sphere (R = 0). */
static void make(solid *s, double R, double r, int nu, int nv, double cx) {
    int sphere = R == 0;
    int rows = sphere ? nv - 1 : nv; /* sphere: latitude rings between two poles */
    s->m.nv = sphere ? (uint32_t)(nu * rows + 2) : (uint32_t)(nu * nv);
    s->m.nt = sphere ? (uint32_t)(2 * nu * (rows - 1) + 2 * nu) : (uint32_t)(2 * nu * nv);
    s->m.v = malloc(3 * s->m.nv * sizeof(double));
    s->m.tri = malloc(3 * s->m.nt * sizeof(uint32_t));
    s->ncore = sphere ? 1 : (uint32_t)nu;
    s->core = malloc(3 * s->ncore * sizeof(double));
    s->parent = malloc(s->ncore * sizeof(int32_t));
    s->vcore = calloc(s->m.nv, sizeof(uint32_t));
    uint32_t t = 0;
    if (!sphere) {
        for (int i = 0; i < nu; i++) {
            double u = 2 * M_PI * i / nu;
            s->core[3 * i] = cx + R * cos(u), s->core[3 * i + 1] = R * sin(u),
                        s->core[3 * i + 2] = 0;
            s->parent[i] = i - 1;
            for (int j = 0; j < nv; j++) {
                double w = 2 * M_PI * j / nv;
                int k = i * nv + j;
                s->m.v[3 * k] = cx + (R + r * cos(w)) * cos(u);
                s->m.v[3 * k + 1] = (R + r * cos(w)) * sin(u);
                s->m.v[3 * k + 2] = r * sin(w);
                s->vcore[k] = (uint32_t)i;
                uint32_t a = k, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                         d = i * nv + (j + 1) % nv;
                uint32_t tt[6] = {a, b, c, a, c, d};
                for (int q = 0; q < 6; q++) s->m.tri[3 * t + q] = tt[q];
                t += 2;
            }
        }
    } else {
        s->core[0] = cx, s->core[1] = 0, s->core[2] = 0;
        s->parent[0] = -1;
        for (int j = 0; j < rows; j++) {
            double th = M_PI * (j + 1) / nv;
            for (int i = 0; i < nu; i++) {
                double u = 2 * M_PI * i / nu;
                int k = j * nu + i;
                s->m.v[3 * k] = cx + r * sin(th) * cos(u);
                s->m.v[3 * k + 1] = r * sin(th) * sin(u);
                s->m.v[3 * k + 2] = r * cos(th);
            }
        }
        uint32_t top = (uint32_t)(nu * rows), bot = top + 1;
        s->m.v[3 * top] = cx, s->m.v[3 * top + 1] = 0, s->m.v[3 * top + 2] = r;
        s->m.v[3 * bot] = cx, s->m.v[3 * bot + 1] = 0, s->m.v[3 * bot + 2] = -r;
        for (int i = 0; i < nu; i++) {
            uint32_t a = i, b = (i + 1) % nu;
            uint32_t t1[3] = {top, a, b};
            for (int q = 0; q < 3; q++) s->m.tri[3 * t + q] = t1[q];
            t++;
            for (int j = 0; j + 1 < rows; j++) {
                uint32_t p0 = j * nu + i, p1 = j * nu + (i + 1) % nu, q0 = (j + 1) * nu + i,
                         q1 = (j + 1) * nu + (i + 1) % nu;
                uint32_t tt[6] = {p0, q0, q1, p0, q1, p1};
                for (int q = 0; q < 6; q++) s->m.tri[3 * t + q] = tt[q];
                t += 2;
            }
            uint32_t l0 = (rows - 1) * nu + i, l1 = (rows - 1) * nu + (i + 1) % nu;
            uint32_t t2[3] = {bot, l1, l0};
            for (int q = 0; q < 3; q++) s->m.tri[3 * t + q] = t2[q];
            t++;
        }
    }
    s->m.nt = t;
    char err[256];
    REQUIRE(hp_pre_topo_build(&s->m, &s->topo, err, sizeof err) == 0);
}

static void add_tris(rt_tri **t, size_t *n, const solid *s, const double *rot, int label) {
    *t = realloc(*t, (*n + s->m.nt) * sizeof **t);
    for (uint32_t i = 0; i < s->m.nt; i++) {
        rt_tri *x = &(*t)[(*n)++];
        for (int k = 0; k < 3; k++) {
            hp_vertex q;
            hp_pre_quantise(rot, &s->m.v[3 * s->m.tri[3 * i + k]], &q);
            x->x[k] = q.x, x->y[k] = q.y, x->z[k] = q.z;
        }
        x->label = label;
    }
}

static hp_pre_input input(const solid *s, const double *rot, int surface, const char *name) {
    hp_pre_input in = {.mesh = &s->m,
                       .topo = &s->topo,
                       .rot = rot,
                       .surface = surface,
                       .name = name,
                       .core = s->core,
                       .ncore = s->ncore,
                       .core_parent = s->parent,
                       .vertex_core = s->vcore};
    return in;
}

int main(void) {
    int npx = getenv("HP_PIXELS") ? atoi(getenv("HP_PIXELS")) : 1024;
    solid torus, sphere;
    make(&torus, 30, 10, 48, 24, 0);
    make(&sphere, 0, 14, 32, 16, 0); /* inside the hole: 14 < 30 - 10 */
    hp_view views[130];
    double rad;
    REQUIRE(hp_views_generate(130, views, &rad) == 0);
    hp_renderer *r = hp_renderer_new();
    char err[512];
    double worst = 1;
    int failed = 0;
    for (int scene = 0; scene < 3; scene++)
        for (int v = 0; v < 130; v++) {
            hp_component *c[2] = {0};
            hp_pre_anchor *anc = NULL;
            uint32_t nanc = 0, n = 0;
            hp_pre_input a = input(scene == 1 ? &sphere : &torus, views[v].rot, 0,
                                   scene == 1 ? "sphere" : "torus");
            int rc = hp_preprocess(&a, &c[n++], &anc, &nanc, NULL, err, sizeof err);
            if (!rc && scene == 2) { /* the sphere, linked to the torus's core */
                hp_pre_input b = input(&sphere, views[v].rot, 1, "sphere");
                b.anchors = anc;
                b.nanchors = nanc;
                b.anchor_mesh = &torus.m;
                b.anchor_hubs = torus.core;
                b.nanchor_hubs = torus.ncore;
                rc = hp_preprocess(&b, &c[n++], NULL, NULL, NULL, err, sizeof err);
            }
            if (!rc) {
                hp_scene sc = {(const hp_component *const *)c, n, 2, NULL, NULL};
                hp_result res;
                rc = hp_render(r, &sc, 0, &res, err, sizeof err);
                if (!rc) {
                    rt_tri *t = NULL;
                    size_t nt = 0;
                    if (scene != 1) add_tris(&t, &nt, &torus, views[v].rot, 0);
                    if (scene != 0) add_tris(&t, &nt, &sphere, views[v].rot, scene == 1 ? 0 : 1);
                    double w = 45 * HP_MODEL_SCALE;
                    rt_image za, zb;
                    rt_image_init(&za, npx, -w, -w, w, w);
                    rt_image_init(&zb, npx, -w, -w, w, w);
                    rt_zbuf_triangles(&za, t, nt);
                    rt_zbuf_result(&zb, &res);
                    rt_zcmp cmp = rt_zbuf_compare(&za, &zb);
                    if (cmp.fraction < worst) worst = cmp.fraction;
                    CHECKF(cmp.fraction >= 0.995 && cmp.interior == 0,
                           "scene %d view %d: agreement %.5f, %zu interior disagreements", scene, v,
                           cmp.fraction, cmp.interior);
                    failed += cmp.fraction < 0.995 || cmp.interior;
                    rt_image_free(&za);
                    rt_image_free(&zb);
                    free(t);
                }
            }
            CHECKF(rc == 0, "scene %d view %d: %s", scene, v, err);
            failed += rc != 0;
            free(anc);
            for (uint32_t i = 0; i < n; i++) hp_component_free(c[i]);
        }
    printf("solids: 3 scenes x 130 views, %d failed, worst agreement %.5f at %d px\n", failed,
           worst, npx);
    hp_renderer_free(r);
    solid *all[2] = {&torus, &sphere};
    for (int i = 0; i < 2; i++) {
        hp_mesh_free(&all[i]->m);
        hp_pre_topo_free(&all[i]->topo);
        free(all[i]->core);
        free(all[i]->vcore);
        free(all[i]->parent);
    }
    return hp_test_report("test_solids");
}
