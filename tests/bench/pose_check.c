/*
 * pose_check.c - whole hand poses through the full pipeline (every part preprocessed in a view
 * with loops, folds, auxiliary curves and the link to the palm), rendered by the object-space
 * renderer and compared with a z-buffer rasterisation of the full meshes: labels must agree on
 * >= 99.5% of covered pixels with every disagreement on a boundary pixel. Random valid
 * combinations and views from a fixed seed. A test (CI runs 100 poses at 1024 px) and a command
 * for longer runs. Environment: HP_POSES (default 60), HP_PIXELS (512), HP_PARTMASK (parts to
 * include, one bit per part, default 63), HP_MAX_FAIL_PCT (the share of poses allowed to miss,
 * default 0: the goal, which CI holds to; 2,000 poses at 1024 px met it on 2026-12-20).
 * With all parts, each pose also draws three random sets of two or more fingers without the
 * palm through hp_pose_render, as `render --parts` and GET /render do (the fingers are linked to
 * the palm only; they are drawn with the palm as a hidden surface): every
 * drawing must render and meet the same oracle (HP_MAX_PARTS_FAIL_PCT, default 0, allows a share
 * to fail to render: the boundary-only ghost the hidden palm replaced failed 4 of 300).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "hp_collide.h"
#include "hp_hand.h"
#include "hp_entry.h"
#include "hp_pose.h"
#include "hp_test.h"
#include "hp_views.h"
#include "rt_zbuf.h"

static hp_hand_meshes hm; /* every part in every setting */

static uint64_t rng = 88172645463325252ull;
static uint32_t rnd(uint32_t n) {
    return bench_rand(&rng, n);
}

static void add_tris(rt_tri **t, size_t *n, size_t *cap, const hp_part_mesh *pm, const double *rot,
                     int label) {
    for (uint32_t i = 0; i < pm->mesh.nt; i++) {
        if (*n == *cap) *t = realloc(*t, (*cap = *cap ? 2 * *cap : 4096) * sizeof **t);
        rt_tri *x = &(*t)[(*n)++];
        for (int k = 0; k < 3; k++) {
            hp_vertex q;
            hp_pre_quantise(rot, &pm->mesh.v[3 * pm->mesh.tri[3 * i + k]], &q);
            x->x[k] = q.x;
            x->y[k] = q.y;
            x->z[k] = q.z;
        }
        x->label = label;
    }
}

/* The z-buffer of the parts in mask against the result, over their extent. */
static rt_zcmp compare(rt_tri **tris, size_t *ntris, size_t *tcap, const int *set, int mask,
                       const double *rot, const hp_result *res, int npx) {
    *ntris = 0;
    for (int p = 0; p < HP_NPARTS; p++)
        if (mask >> p & 1) add_tris(tris, ntris, tcap, &hm.pm[p][set[p]], rot, p);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i < *ntris; i++)
        for (int j = 0; j < 3; j++) {
            lo[0] = fmin(lo[0], (*tris)[i].x[j]);
            hi[0] = fmax(hi[0], (*tris)[i].x[j]);
            lo[1] = fmin(lo[1], (*tris)[i].y[j]);
            hi[1] = fmax(hi[1], (*tris)[i].y[j]);
        }
    double side = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.02;
    double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
    rt_image za, zb;
    rt_image_init(&za, npx, cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2);
    rt_image_init(&zb, npx, cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2);
    rt_zbuf_triangles(&za, *tris, *ntris);
    rt_zbuf_result(&zb, res);
    rt_zcmp cmp = rt_zbuf_compare(&za, &zb);
    rt_image_free(&za);
    rt_image_free(&zb);
    return cmp;
}

static int parts_tried, parts_failed, parts_missed;

/* Three random sets of two or more fingers without the palm, drawn as the service draws them. */
static void parts_check(hp_renderer *r, hp_component *const *comps, const int *set,
                        const hp_view *v, int k, int view, rt_tri **tris, size_t *ntris,
                        size_t *tcap, int npx) {
    char err[512];
    for (int t = 0; t < 3; t++) {
        int mask;
        do mask = (int)(rnd(31) + 1) << 1; /* fingers only */
        while (__builtin_popcount((unsigned)mask) < 2);
        const hp_component *sub[HP_NPARTS];
        uint32_t n = 0;
        for (int p = 1; p < HP_NPARTS; p++)
            if (mask >> p & 1) sub[n++] = comps[p];
        hp_result res;
        parts_tried++;
        if (hp_pose_render(r, sub, n, comps[0], &res, err, sizeof err)) {
            parts_failed++;
            printf("pose %d view %d parts %#x: %s\n", k, view, (unsigned)mask, err);
            continue;
        }
        rt_zcmp cmp = compare(tris, ntris, tcap, set, mask, v->rot, &res, npx);
        if (cmp.fraction < 0.995 || cmp.interior) {
            parts_missed++;
            printf("pose %d view %d parts %#x: agreement %.5f, %zu interior disagreements\n", k,
                   view, (unsigned)mask, cmp.fraction, cmp.interior);
        }
    }
}

int main(void) {
    int poses = getenv("HP_POSES") ? atoi(getenv("HP_POSES")) : 60;
    int npx = getenv("HP_PIXELS") ? atoi(getenv("HP_PIXELS")) : 512;
    int mask = getenv("HP_PARTMASK") ? atoi(getenv("HP_PARTMASK")) : 63; /* parts to include */
    char err[512];
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    hp_view views[130];
    double radius;
    REQUIRE(hp_views_generate(130, views, &radius) == 0);
    hp_collide_result col;
    REQUIRE(hp_collide_table(NULL, &col, err, sizeof err) == 0);

    hp_renderer *r = hp_renderer_new();
    rt_tri *tris = NULL;
    size_t ntris = 0, tcap = 0;
    int failures = 0, tried = 0;
    double worst = 1;
    for (int k = 0; k < poses; k++) {
        int set[HP_NPARTS] = {0};
        do {
            for (int p = 1; p < HP_NPARTS; p++) set[p] = (int)rnd((uint32_t)hp_hand_nsettings(p));
        } while (hp_collide_combination_ok(&col, set, NULL, 0) != 1);
        const hp_view *v = &views[rnd(130)];
        hp_component *comps[HP_NPARTS] = {0};
        hp_pre_anchor *anchors = NULL;
        uint32_t nanch = 0;
        int ok = 1;
        int np = 0;
        for (int p = 0; p < HP_NPARTS && ok; p++) {
            if (!(mask >> p & 1)) continue;
            int rc =
                p == HP_PART_PALM
                    ? hp_entry_palm(&hm, v->rot, HP_ENTRY_ALL_HUBS, &comps[np], &anchors, &nanch,
                                    err, sizeof err)
                    : hp_entry_finger(&hm, v->rot, p, set[p], (mask & 1) ? anchors : NULL,
                                      (mask & 1) ? nanch : 0, &comps[np], NULL, err, sizeof err);
            np++;
            CHECKF(rc == 0, "pose %d view %d: preprocess %s: %s", k, (int)(v - views),
                   hp_hand_part_name(p), err);
            if (rc) ok = 0;
        }
        if (ok) {
            hp_scene sc = {(const hp_component *const *)comps, (uint32_t)np, HP_NPARTS, NULL, NULL};
            hp_result res;
            int rc = hp_render(r, &sc, 0, &res, err, sizeof err);
            CHECKF(rc == 0, "pose %d view %d settings %d %d %d %d %d: render: %s", k,
                   (int)(v - views), set[1], set[2], set[3], set[4], set[5], err);
            if (!rc) {
                rt_zcmp cmp = compare(&tris, &ntris, &tcap, set, mask, v->rot, &res, npx);
                if (cmp.fraction < worst) worst = cmp.fraction;
                CHECKF(cmp.fraction >= 0.995 && cmp.interior == 0,
                       "pose %d view %d settings %d %d %d %d %d: agreement %.5f, %zu interior "
                       "disagreements (first at %d,%d)",
                       k, (int)(v - views), set[1], set[2], set[3], set[4], set[5], cmp.fraction,
                       cmp.interior, cmp.first_i, cmp.first_j);
                if (cmp.fraction < 0.995 || cmp.interior) failures++;
                if (mask == 63)
                    parts_check(r, comps, set, v, k, (int)(v - views), &tris, &ntris, &tcap, npx);
            } else {
                failures++;
            }
        } else {
            failures++;
        }
        tried++;
        for (int p = 0; p < HP_NPARTS; p++) hp_component_free(comps[p]);
        free(anchors);
    }
    printf("poses: %d tried, %d failed, worst agreement %.5f at %d px\n", tried, failures, worst,
           npx);
    double allowed = getenv("HP_MAX_FAIL_PCT") ? atof(getenv("HP_MAX_FAIL_PCT")) : 0;
    if (allowed > 0) { /* the regression guard: individual misses are reported above */
        hp_test_fail = 0;
        CHECKF(failures <= allowed / 100 * tried, "%d of %d poses missed the oracle (allowed %g%%)",
               failures, tried, allowed);
    }
    /* after the regression guard, which resets the count of failed checks */
    printf("fingers without the palm: %d drawn, %d failed to render, %d missed the oracle\n",
           parts_tried, parts_failed, parts_missed);
    double allowed_parts =
        getenv("HP_MAX_PARTS_FAIL_PCT") ? atof(getenv("HP_MAX_PARTS_FAIL_PCT")) : 0;
    CHECKF(parts_failed <= allowed_parts / 100 * parts_tried,
           "%d of %d drawings of fingers without the palm failed (allowed %g%%)", parts_failed,
           parts_tried, allowed_parts);
    CHECKF(parts_missed == 0, "%d drawings of fingers without the palm missed the oracle",
           parts_missed);
    free(tris);
    hp_renderer_free(r);
    hp_collide_result_free(&col);
    hp_hand_meshes_free(&hm);
    return hp_test_report("pose_check");
}
