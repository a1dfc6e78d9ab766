/*
 * test_stress_views.c - the real hand model (server/model) in extreme views and poses, through
 * the whole pipeline (hp_entry: preprocessing, links, folds; the renderer), against a z-buffer
 * of the full meshes as test_preprocess and pose_check do: labels must agree on >= 99.5% of
 * covered pixels with every disagreement on a boundary pixel. Views: along each axis of the
 * hand frame (+-x, +-y, +-z) and edge-on to the palm (the view direction in the palm's plane,
 * every 30 degrees, and 1e-4 rad off it); poses: the most flexed (fist, with the most flexed thumb
 * that does not collide with it), the most
 * spread, and the two adjacent fingers at the closest allowed distance (over every compatible
 * pair of settings). Triangles whose projection has zero area are counted: these views make
 * many of them.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_aabb.h"
#include "hp_collide.h"
#include "hp_entry.h"
#include "hp_test.h"
#include "rt_zbuf.h"

static hp_hand_meshes hm;
static hp_collide_result col;
static size_t zero_area, tris_seen;

/* The view rotation of hp_views: rows x = up cross dir, up, dir. */
static void make_rot(const double d0[3], double rot[9]) {
    double n = sqrt(d0[0] * d0[0] + d0[1] * d0[1] + d0[2] * d0[2]);
    double d[3] = {d0[0] / n, d0[1] / n, d0[2] / n};
    double ref[3] = {0, 1, 0};
    if (fabs(d[1]) > 0.99) ref[1] = 0, ref[2] = 1;
    double k = ref[0] * d[0] + ref[1] * d[1] + ref[2] * d[2];
    double up[3] = {ref[0] - k * d[0], ref[1] - k * d[1], ref[2] - k * d[2]};
    double un = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    for (int i = 0; i < 3; i++) up[i] /= un;
    double x[3] = {up[1] * d[2] - up[2] * d[1], up[2] * d[0] - up[0] * d[2],
                   up[0] * d[1] - up[1] * d[0]};
    for (int i = 0; i < 3; i++) rot[i] = x[i], rot[3 + i] = up[i], rot[6 + i] = d[i];
}

static void add_tris(rt_tri **t, size_t *n, size_t *cap, const hp_part_mesh *pm, const double *rot,
                     int label) {
    for (uint32_t i = 0; i < pm->mesh.nt; i++) {
        if (*n == *cap) *t = realloc(*t, (*cap = *cap ? 2 * *cap : 4096) * sizeof **t);
        rt_tri *x = &(*t)[(*n)++];
        hp_vertex q[3];
        for (int k = 0; k < 3; k++) {
            hp_pre_quantise(rot, &pm->mesh.v[3 * pm->mesh.tri[3 * i + k]], &q[k]);
            x->x[k] = q[k].x, x->y[k] = q[k].y, x->z[k] = q[k].z;
        }
        int64_t a2 = ((int64_t)q[1].x - q[0].x) * ((int64_t)q[2].y - q[0].y) -
                     ((int64_t)q[1].y - q[0].y) * ((int64_t)q[2].x - q[0].x);
        zero_area += a2 == 0;
        tris_seen++;
        x->label = label;
    }
}

/* One pose in one view against the z-buffer. Returns 1 when it meets the oracle. */
static int check_pose(const int set[HP_NPARTS], const double *rot, const char *what) {
    char err[512];
    hp_component *comps[HP_NPARTS] = {0};
    hp_pre_anchor *anchors = NULL;
    uint32_t nanch = 0;
    int ok = 1;
    for (int p = 0; p < HP_NPARTS && ok; p++) {
        int rc = p == HP_PART_PALM ? hp_entry_palm(&hm, rot, HP_ENTRY_ALL_HUBS, &comps[p], &anchors,
                                                   &nanch, err, sizeof err)
                                   : hp_entry_finger(&hm, rot, p, set[p], anchors, nanch, &comps[p],
                                                     NULL, err, sizeof err);
        CHECKF(rc == 0, "%s: preprocess %s: %s", what, hp_hand_part_name(p), err);
        ok = rc == 0;
    }
    if (ok) {
        hp_renderer *r = hp_renderer_new();
        hp_scene sc = {(const hp_component *const *)comps, HP_NPARTS, HP_NPARTS, NULL, NULL};
        hp_result res;
        int rc = hp_render(r, &sc, 0, &res, err, sizeof err);
        CHECKF(rc == 0, "%s: render: %s", what, err);
        ok = rc == 0;
        if (ok) {
            rt_tri *t = NULL;
            size_t nt = 0, cap = 0;
            for (int p = 0; p < HP_NPARTS; p++) add_tris(&t, &nt, &cap, &hm.pm[p][set[p]], rot, p);
            double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
            for (size_t i = 0; i < nt; i++)
                for (int j = 0; j < 3; j++) {
                    lo[0] = fmin(lo[0], t[i].x[j]), hi[0] = fmax(hi[0], t[i].x[j]);
                    lo[1] = fmin(lo[1], t[i].y[j]), hi[1] = fmax(hi[1], t[i].y[j]);
                }
            double side = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.02;
            double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
            rt_image za, zb;
            REQUIRE(rt_image_init(&za, 512, cx - side / 2, cy - side / 2, cx + side / 2,
                                  cy + side / 2) == 0);
            REQUIRE(rt_image_init(&zb, 512, cx - side / 2, cy - side / 2, cx + side / 2,
                                  cy + side / 2) == 0);
            rt_zbuf_triangles(&za, t, nt);
            rt_zbuf_result(&zb, &res);
            rt_zcmp c = rt_zbuf_compare(&za, &zb);
            CHECKF(c.fraction >= 0.995 && c.interior == 0,
                   "%s: agreement %.5f, %zu interior disagreements (first at %d,%d)", what,
                   c.fraction, c.interior, c.first_i, c.first_j);
            ok = c.fraction >= 0.995 && c.interior == 0;
            rt_image_free(&za);
            rt_image_free(&zb);
            free(t);
        }
        hp_renderer_free(r);
    }
    for (int p = 0; p < HP_NPARTS; p++) hp_component_free(comps[p]);
    free(anchors);
    return ok;
}

/* The adjacent finger pair and settings with the smallest gap among compatible combinations. */
static void closest_pose(int set[HP_NPARTS]) {
    static const int pairs[4][2] = {{HP_PART_THUMB, HP_PART_INDEX},
                                    {HP_PART_INDEX, HP_PART_MIDDLE},
                                    {HP_PART_MIDDLE, HP_PART_RING},
                                    {HP_PART_RING, HP_PART_PINKY}};
    double best = INFINITY;
    char err[256];
    for (int q = 0; q < 4; q++) {
        int a = pairs[q][0], b = pairs[q][1];
        for (int sa = 0; sa < hp_hand_nsettings(a); sa++)
            for (int sb = 0; sb < hp_hand_nsettings(b); sb++) {
                int s[HP_NPARTS] = {0};
                s[a] = sa, s[b] = sb;
                if (hp_collide_combination_ok(&col, s, NULL, 0) != 1) continue;
                hp_aabb ta, tb;
                REQUIRE(hp_aabb_build(&ta, &hm.pm[a][sa].mesh, err, sizeof err) == 0);
                REQUIRE(hp_aabb_build(&tb, &hm.pm[b][sb].mesh, err, sizeof err) == 0);
                double d =
                    hp_collide_distance(&hm.pm[a][sa].mesh, &ta, &hm.pm[b][sb].mesh, &tb, best);
                if (d < best) best = d, memcpy(set, s, sizeof s);
                hp_aabb_free(&ta);
                hp_aabb_free(&tb);
            }
    }
    printf("closest allowed fingers: settings %d %d %d %d %d, gap %.3f mm\n", set[1], set[2],
           set[3], set[4], set[5], best);
}

int main(void) {
    char err[512];
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    REQUIRE(hp_collide_table(NULL, &col, err, sizeof err) == 0);
    int poses[3][HP_NPARTS] = {{0, 5, 7, 7, 7, 7}, {0, 1, 1, 1, 1, 1}, {0}};
    const char *pname[3] = {"most flexed", "most spread", "closest"};
    /* The fist with the most flexed thumb that does not collide with it (tucked does). */
    static const int thumbs[] = {5, 3, 4, 2, 1, 0, 6};
    for (size_t t = 0; t < sizeof thumbs / sizeof *thumbs; t++) {
        poses[0][1] = thumbs[t];
        if (hp_collide_combination_ok(&col, poses[0], NULL, 0) == 1) break;
    }
    if (hp_collide_combination_ok(&col, poses[1], NULL, 0) != 1) poses[1][3] = 0;
    printf("most flexed: thumb %d, fingers 7; most spread: %d %d %d %d %d\n", poses[0][1],
           poses[1][1], poses[1][2], poses[1][3], poses[1][4], poses[1][5]);
    closest_pose(poses[2]);
    for (int k = 0; k < 3; k++)
        CHECKF(hp_collide_combination_ok(&col, poses[k], NULL, 0) == 1, "%s pose not valid",
               pname[k]);
    double dirs[32][3];
    int nd = 0;
    for (int a = 0; a < 3; a++)
        for (int s = -1; s <= 1; s += 2) {
            dirs[nd][0] = dirs[nd][1] = dirs[nd][2] = 0;
            dirs[nd++][a] = s;
        }
    for (int k = 0; k < 12; k++) { /* the palm's plane is the hand frame's x-y plane */
        double t = k * M_PI / 6;
        dirs[nd][0] = cos(t), dirs[nd][1] = sin(t), dirs[nd++][2] = 0;
    }
    for (int k = 0; k < 4; k++) { /* just off edge-on, both sides */
        double t = k * M_PI / 2 + 0.3;
        dirs[nd][0] = cos(t), dirs[nd][1] = sin(t), dirs[nd++][2] = k % 2 ? 1e-4 : -1e-4;
    }
    int tried = 0, met = 0;
    for (int k = 0; k < 3; k++)
        for (int v = 0; v < nd; v++) {
            double rot[9];
            make_rot(dirs[v], rot);
            char what[160];
            snprintf(what, sizeof what, "%s pose, view (%.4g, %.4g, %.4g)", pname[k], dirs[v][0],
                     dirs[v][1], dirs[v][2]);
            met += check_pose(poses[k], rot, what);
            tried++;
        }
    printf("extreme views: %d pose-views, %d meet the z-buffer oracle; %zu of %zu projected "
           "triangles have zero area\n",
           tried, met, zero_area, tris_seen);
    CHECK(zero_area > 0);
    hp_collide_result_free(&col);
    hp_hand_meshes_free(&hm);
    return hp_test_report("test_stress_views");
}
