/* scenegen.c - see scenegen.h. */
#include "scenegen.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hp_build.h"

static uint64_t rng_next(uint64_t *s) {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}
static double rng_unit(uint64_t *s) {
    return (double)(rng_next(s) >> 11) / 9007199254740992.0;
}

#define CLUSTER 8192 /* grid units per cluster cell */

int hp_scenegen_make(const hp_scenegen *g, hp_genscene *out) {
    uint64_t st = g->seed * 2654435761u + 0x9e3779b97f4a7c15ull;
    uint32_t nc = g->clusters_x * g->clusters_y * g->polys;
    out->comps = calloc(nc ? nc : 1, sizeof *out->comps);
    out->ptrs = calloc(nc ? nc : 1, sizeof *out->ptrs);
    hp_vertex *pts = malloc(((size_t)g->verts + 1) * sizeof *pts);
    if (!out->comps || !out->ptrs || !pts) {
        free(pts);
        return HP_ENOMEM;
    }
    out->ncomps = 0;
    int32_t x00 = -(int32_t)(g->clusters_x * CLUSTER / 2),
            y00 = -(int32_t)(g->clusters_y * CLUSTER / 2);
    char err[256], name[64];
    for (uint32_t cy = 0; cy < g->clusters_y; cy++)
        for (uint32_t cx = 0; cx < g->clusters_x; cx++) {
            int32_t ox = x00 + (int32_t)(cx * CLUSTER), oy = y00 + (int32_t)(cy * CLUSTER);
            int32_t hubx = ox + 64, huby = oy + 64, leftx = ox + 96;
            for (uint32_t p = 0; p < g->polys; p++) {
                double r = 700 + 500 * rng_unit(&st);
                double ccx = ox + CLUSTER / 2 + (rng_unit(&st) - 0.5) * 1400;
                double ccy = oy + CLUSTER / 2 + (rng_unit(&st) - 0.5) * 1400;
                double f1 = 2 + floor(6 * rng_unit(&st)), ph = 6.283 * rng_unit(&st);
                int32_t z = (int32_t)(p * 64) - 512;
                uint32_t best = 0;
                for (uint32_t i = 0; i < g->verts; i++) {
                    double t = 6.283185307179586 * i / g->verts;
                    double rr =
                        r *
                        (1 + g->wiggle * (0.6 * sin(f1 * t + ph) + 0.4 * (rng_unit(&st) - 0.5)));
                    pts[i] = (hp_vertex){(int32_t)lround(ccx + rr * cos(t)),
                                         (int32_t)lround(ccy + rr * sin(t)), z};
                    if (pts[i].x < pts[best].x ||
                        (pts[i].x == pts[best].x && pts[i].y < pts[best].y))
                        best = i;
                }
                snprintf(name, sizeof name, "c%u_%u_p%u", cx, cy, p);
                hp_builder *b = hp_builder_new(name);
                if (!b || hp_builder_boundary(b, pts, g->verts, 1, (int32_t)(p % 6), HP_NONE, NULL,
                                              err, sizeof err)) {
                    hp_builder_free(b);
                    free(pts);
                    return HP_EINVAL;
                }
                hp_vertex aux[3] = {pts[best], {leftx, pts[best].y, z - 2}, {hubx, huby, 0}};
                hp_component *c = NULL;
                if (hp_builder_aux(b, aux, 3, err, sizeof err) ||
                    hp_builder_finish(b, &c, err, sizeof err)) {
                    hp_builder_free(b);
                    free(pts);
                    return HP_EINVAL;
                }
                hp_builder_free(b);
                out->comps[out->ncomps] = c;
                out->ptrs[out->ncomps++] = c;
            }
        }
    free(pts);
    out->scene = (hp_scene){out->ptrs, out->ncomps, 6, NULL, NULL};
    return 0;
}

void hp_scenegen_free(hp_genscene *s) {
    if (!s) return;
    for (uint32_t i = 0; i < s->ncomps; i++) hp_component_free(s->comps[i]);
    free(s->comps);
    free(s->ptrs);
}
