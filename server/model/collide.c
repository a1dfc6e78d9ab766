/* The collision table (see hp_collide.h). */
#include "hp_collide.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_tri.h"

typedef struct near_ctx {
    const hp_mesh *a, *b;
    double limit2; /* squared distance limit; shrinks when searching the minimum */
    int shrink;
    uint32_t wa, wb;
    int found;
} near_ctx;

static void tri_points(const hp_mesh *m, uint32_t t, const double *p[3]) {
    for (int i = 0; i < 3; i++) p[i] = &m->v[3 * m->tri[3 * t + i]];
}

static int near_pair(void *ctx, uint32_t ta, uint32_t tb) {
    near_ctx *c = ctx;
    const double *pa[3], *pb[3];
    tri_points(c->a, ta, pa);
    tri_points(c->b, tb, pb);
    double d2 = hp_tri_tri_dist2(pa, pb);
    if (d2 <= c->limit2) {
        c->wa = ta;
        c->wb = tb;
        c->found = 1;
        if (!c->shrink) return 1;
        c->limit2 = d2;
    }
    return 0;
}

int hp_collide_meshes(const hp_mesh *a, const hp_aabb *ta, const hp_mesh *b, const hp_aabb *tb,
                      double clearance, uint32_t *wa, uint32_t *wb) {
    near_ctx c = {a, b, clearance * clearance, 0, 0, 0, 0};
    hp_aabb_pairs(ta, tb, clearance, near_pair, &c);
    if (c.found) {
        if (wa) *wa = c.wa;
        if (wb) *wb = c.wb;
    }
    return c.found;
}

double hp_collide_distance(const hp_mesh *a, const hp_aabb *ta, const hp_mesh *b, const hp_aabb *tb,
                           double cap) {
    /* The box margin stays at cap; the limit shrinks, so this is exact but not the fastest. */
    near_ctx c = {a, b, cap * cap, 1, 0, 0, 0};
    hp_aabb_pairs(ta, tb, cap, near_pair, &c);
    return c.found ? sqrt(c.limit2) : cap;
}

typedef struct posed {
    hp_part_mesh pm;
    hp_aabb tree;
} posed;

void hp_collide_result_free(hp_collide_result *r) {
    if (!r) return;
    for (int a = 0; a < HP_NPARTS; a++)
        for (int b = 0; b < HP_NPARTS; b++) free(r->incompatible[a][b]);
    memset(r, 0, sizeof *r);
}

int hp_collide_table(const hp_hand_tess *tess, hp_collide_result *out, char *err, size_t errlen) {
    if (!out) {
        if (err) snprintf(err, errlen, "collide: no output");
        return -1;
    }
    memset(out, 0, sizeof *out);
    posed *parts[HP_NPARTS] = {NULL};
    int rc = 0;
    for (int p = 0; p < HP_NPARTS; p++) {
        int n = hp_hand_nsettings(p);
        out->nsettings[p] = n;
        parts[p] = calloc((size_t)n, sizeof *parts[p]);
        if (!parts[p]) {
            rc = -2;
            if (err) snprintf(err, errlen, "collide: out of memory");
            goto done;
        }
        for (int s = 0; s < n; s++) {
            rc = hp_hand_part_mesh(p, s, tess, &parts[p][s].pm, err, errlen);
            if (rc) goto done;
            char sub[200];
            if (hp_mesh_validate(&parts[p][s].pm.mesh, sub, sizeof sub)) {
                rc = -3;
                if (err)
                    snprintf(err, errlen, "collide: %s/%s: %s", hp_hand_part_name(p),
                             hp_hand_setting_get(p, s)->name, sub);
                goto done;
            }
            rc = hp_aabb_build(&parts[p][s].tree, &parts[p][s].pm.mesh, err, errlen);
            if (rc) goto done;
        }
    }
    /* Every finger setting must clear the palm: the design promises it (hp_hand.h). */
    out->palm_clearance = 10;
    const posed *palm = &parts[HP_PART_PALM][0];
    for (int p = 1; p < HP_NPARTS; p++)
        for (int s = 0; s < out->nsettings[p]; s++) {
            double d = hp_collide_distance(&palm->pm.mesh, &palm->tree, &parts[p][s].pm.mesh,
                                           &parts[p][s].tree, 10);
            if (d < out->palm_clearance) {
                out->palm_clearance = d;
                out->palm_clearance_part = p;
                out->palm_clearance_setting = s;
            }
            if (d <= HP_COLLIDE_CLEARANCE_MM) {
                rc = -3;
                if (err)
                    snprintf(err, errlen, "collide: %s/%s touches the palm (%.3f mm)",
                             hp_hand_part_name(p), hp_hand_setting_get(p, s)->name, d);
                goto done;
            }
        }
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++) {
            int na = out->nsettings[a], nb = out->nsettings[b];
            bool *m = calloc((size_t)na * (size_t)nb, sizeof *m);
            if (!m) {
                rc = -2;
                if (err) snprintf(err, errlen, "collide: out of memory");
                goto done;
            }
            out->incompatible[a][b] = m;
            for (int ia = 0; ia < na; ia++)
                for (int ib = 0; ib < nb; ib++) {
                    const posed *x = &parts[a][ia], *y = &parts[b][ib];
                    if (hp_collide_meshes(&x->pm.mesh, &x->tree, &y->pm.mesh, &y->tree,
                                          HP_COLLIDE_CLEARANCE_MM, NULL, NULL)) {
                        m[ia * nb + ib] = true;
                        out->nincompatible[a][b]++;
                    }
                }
        }
done:
    for (int p = 0; p < HP_NPARTS; p++) {
        if (!parts[p]) continue;
        for (int s = 0; s < out->nsettings[p]; s++) {
            hp_part_mesh_free(&parts[p][s].pm);
            hp_aabb_free(&parts[p][s].tree);
        }
        free(parts[p]);
    }
    if (rc) hp_collide_result_free(out);
    return rc;
}

int hp_collide_combination_ok(const hp_collide_result *r, const int setting[HP_NPARTS], char *why,
                              size_t whylen) {
    for (int p = 1; p < HP_NPARTS; p++)
        if (setting[p] < 0 || setting[p] >= r->nsettings[p]) {
            if (why)
                snprintf(why, whylen, "%s setting %d out of range", hp_hand_part_name(p),
                         setting[p]);
            return -1;
        }
    int ok = 1;
    size_t used = 0;
    if (why && whylen) why[0] = 0;
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++) {
            const bool *m = r->incompatible[a][b];
            if (!m || !m[setting[a] * r->nsettings[b] + setting[b]]) continue;
            if (why && used < whylen) {
                int w = snprintf(why + used, whylen - used, "%s%s-%s", ok ? "" : ", ",
                                 hp_hand_part_name(a), hp_hand_part_name(b));
                if (w > 0) used += (size_t)w;
            }
            ok = 0;
        }
    return ok;
}

uint32_t hp_collide_count_valid(const hp_collide_result *r) {
    uint32_t count = 0;
    int s[HP_NPARTS] = {0};
    const int *n = r->nsettings;
    for (s[1] = 0; s[1] < n[1]; s[1]++)
        for (s[2] = 0; s[2] < n[2]; s[2]++)
            for (s[3] = 0; s[3] < n[3]; s[3]++)
                for (s[4] = 0; s[4] < n[4]; s[4]++)
                    for (s[5] = 0; s[5] < n[5]; s[5]++)
                        if (hp_collide_combination_ok(r, s, NULL, 0) == 1) count++;
    return count;
}
