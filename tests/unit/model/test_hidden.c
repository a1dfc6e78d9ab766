/*
 * test_hidden.c - hidden surfaces (hp_scene.hidden) and hp_pose_render, on the hand's entries in
 * a sample of views (HP_HIDDEN_VIEWS=1: all 130):
 *  - a hidden surface is not drawn: the palm hidden alone draws nothing, and a finger drawn with
 *    the hidden palm equals the finger drawn alone, point for point;
 *  - a hidden surface still hides what is behind it from nothing: every set of two or more
 *    fingers drawn by hp_pose_render (always with the palm hidden; where the fingers are joined
 *    by themselves, the drawing must equal the one without the palm) renders and meets the
 *    z-buffer of those fingers' meshes, including the views
 *    where a finger is linked through the palm's inside, which a palm ghost made of boundaries
 *    alone left unconnected;
 *  - scenes with the palm are drawn as before.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_build.h"
#include "hp_entry.h"
#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_test.h"
#include "hp_test_render.h"
#include "hp_views.h"
#include "rt_zbuf.h"

#define NPX 256

/* The fingers of `set` (bit per part) by z-buffer against the drawing, over their extent. */
static rt_zcmp against_zbuf(const hp_hand_meshes *hm, const double *rot, const int *setting,
                            unsigned set, const hp_result *res) {
    size_t nt = 0, cap = 0;
    for (int p = 1; p < HP_NPARTS; p++)
        if (set >> p & 1) cap += hm->pm[p][setting[p]].mesh.nt;
    rt_tri *t = malloc((cap ? cap : 1) * sizeof *t);
    REQUIRE(t);
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int p = 1; p < HP_NPARTS; p++) {
        if (!(set >> p & 1)) continue;
        const hp_mesh *m = &hm->pm[p][setting[p]].mesh;
        for (uint32_t i = 0; i < m->nt; i++, nt++) {
            for (int k = 0; k < 3; k++) {
                hp_vertex q;
                hp_pre_quantise(rot, &m->v[3 * m->tri[3 * i + k]], &q);
                t[nt].x[k] = q.x, t[nt].y[k] = q.y, t[nt].z[k] = q.z;
                lo[0] = fmin(lo[0], q.x), hi[0] = fmax(hi[0], q.x);
                lo[1] = fmin(lo[1], q.y), hi[1] = fmax(hi[1], q.y);
            }
            t[nt].label = p;
        }
    }
    double side = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.02;
    double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
    rt_image za, zb;
    REQUIRE(rt_image_init(&za, NPX, cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2) ==
            0);
    REQUIRE(rt_image_init(&zb, NPX, za.x0, za.y0, za.x1, za.y1) == 0);
    rt_zbuf_triangles(&za, t, nt);
    rt_zbuf_result(&zb, res);
    rt_zcmp cmp = rt_zbuf_compare(&za, &zb);
    rt_image_free(&za);
    rt_image_free(&zb);
    free(t);
    return cmp;
}

typedef struct tally {
    int sets, joined_by_palm, worst_set;
    double worst;
} tally;

static void check_view(const hp_hand_meshes *hm, const hp_view *view, int v, const int *setting,
                       hp_renderer *r, hp_renderer *r1, tally *t) {
    char err[512];
    hp_component *palm = NULL, *fingers[HP_NPARTS] = {0};
    hp_pre_anchor *anchors = NULL;
    uint32_t nanch = 0;
    REQUIRE(hp_entry_palm(hm, view->rot, HP_ENTRY_ALL_HUBS, &palm, &anchors, &nanch, err,
                          sizeof err) == 0);
    for (int p = 1; p < HP_NPARTS; p++)
        REQUIRE(hp_entry_finger(hm, view->rot, p, setting[p], anchors, nanch, &fingers[p], NULL,
                                err, sizeof err) == 0);
    uint8_t hidden[HP_NPARTS] = {0};
    hidden[HP_PART_PALM] = 1;
    hp_result res, alone;

    const hp_component *p1[1] = {palm};
    hp_scene sp = {p1, 1, HP_NPARTS, hidden, NULL};
    CHECK(hp_render(r, &sp, 0, &res, err, sizeof err) == 0 && res.npolygons == 0);
    for (int p = 1; p < HP_NPARTS; p++) {
        const hp_component *one[1] = {fingers[p]}, *two[2] = {fingers[p], palm};
        hp_scene s1 = {one, 1, HP_NPARTS, NULL, NULL}, s2 = {two, 2, HP_NPARTS, hidden, NULL};
        int a = hp_render(r1, &s1, 0, &alone, err, sizeof err);
        int b = hp_render(r, &s2, 0, &res, err, sizeof err);
        CHECKF(a == 0 && b == 0 && hp_test_same_result(&alone, &res),
               "view %d %s: with the hidden palm %d, alone %d, or the drawings differ", v,
               hp_hand_part_name(p), b, a);
    }

    for (unsigned set = 0; set < 1u << HP_NPARTS; set += 2) { /* bit 0, the palm, never set */
        const hp_component *cs[HP_NPARTS];
        uint32_t n = 0;
        for (int p = 1; p < HP_NPARTS; p++)
            if (set >> p & 1) cs[n++] = fingers[p];
        if (n < 2) continue;
        hp_scene plain = {cs, n, HP_NPARTS, NULL, NULL};
        int joined = hp_render(r1, &plain, HP_RENDER_NO_VALIDATE, &alone, err, sizeof err) == 0;
        int rc = hp_pose_render(r, cs, n, palm, &res, err, sizeof err);
        CHECKF(rc == 0, "view %d fingers 0x%02x without the palm: %s", v, set, err);
        if (rc) continue;
        if (joined) CHECK(hp_test_same_result(&alone, &res)); /* the palm was not needed */
        t->joined_by_palm += !joined;
        rt_zcmp cmp = against_zbuf(hm, view->rot, setting, set, &res);
        CHECKF(cmp.fraction >= 0.995 && cmp.interior == 0,
               "view %d fingers 0x%02x: agreement %.5f, %zu interior disagreements", v, set,
               cmp.fraction, cmp.interior);
        if (cmp.fraction < t->worst) t->worst = cmp.fraction, t->worst_set = (int)set;
        t->sets++;
    }
    const hp_component *all[6] = {palm, fingers[1], fingers[2], fingers[3], fingers[4], fingers[5]};
    CHECK(hp_pose_render(r, all, 6, NULL, &res, err, sizeof err) == 0 && res.npolygons > 0);
    for (int p = 1; p < HP_NPARTS; p++) hp_component_free(fingers[p]);
    hp_component_free(palm);
    free(anchors);
}

int main(void) {
    char err[512];
    static hp_hand_meshes hm;
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    hp_view views[130];
    double radius;
    REQUIRE(hp_views_generate(130, views, &radius) == 0);
    hp_renderer *r = hp_renderer_new(), *r1 = hp_renderer_new();
    REQUIRE(r && r1);
    int step = getenv("HP_HIDDEN_VIEWS") && atoi(getenv("HP_HIDDEN_VIEWS")) ? 1 : 13, nviews = 0;
    tally t = {0, 0, -1, 1};
    const int open[HP_NPARTS] = {0}, bent[HP_NPARTS] = {0, 6, 3, 2, 4, 3};
    for (int v = 0; v < 130; v += step, nviews++) check_view(&hm, &views[v], v, open, r, r1, &t);
    /* a database of 4 views, where a finger linked through the palm's inside was left
     * unconnected by the boundary-only ghost (view 2, the bent fingers: ring, middle, index) */
    hp_view few[4];
    REQUIRE(hp_views_generate(4, few, &radius) == 0);
    for (int v = 0; v < 4; v++, nviews += 2) {
        check_view(&hm, &few[v], v, open, r, r1, &t);
        check_view(&hm, &few[v], v, bent, r, r1, &t);
    }
    printf("views: %d; finger sets without the palm: %d drawn, %d of them joined by the hidden "
           "palm; worst z-buffer agreement %.5f (set 0x%02x) at %d px\n",
           nviews, t.sets, t.joined_by_palm, t.worst, t.worst_set, NPX);
    CHECK(t.joined_by_palm > 0);
    hp_renderer_free(r);
    hp_renderer_free(r1);
    hp_hand_meshes_free(&hm);
    return hp_test_report("test_hidden");
}
