/*
 * test_ghost.c - the palm's ghost (hp_component_ghost) and hp_pose_render, on the hand's entries
 * in a sample of views:
 *  - the ghost has the palm's boundary curves, as auxiliary curves without surfaces or folds,
 *    and none of its auxiliary curves; the validator takes it;
 *  - it hides nothing: a finger drawn with the ghost equals the finger drawn alone, point for
 *    point, and the ghost alone draws nothing;
 *  - hp_pose_render draws the five fingers without the palm (without the ghost most of these
 *    fail as "not connected"), but where a finger is linked through the palm's inside, to a hub
 *    the ghost lacks (1 of the 10 sampled views); it leaves scenes with the palm alone.
 */
#include <string.h>

#include "hp_build.h"
#include "hp_entry.h"
#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_test.h"
#include "hp_test_render.h"
#include "hp_views.h"

static void check_ghost(const hp_component *palm, const hp_component *g) {
    uint32_t boundaries = 0;
    for (uint32_t i = 0; i < palm->ncurves; i++)
        boundaries += !(palm->curves[i].flags & HP_CURVE_AUX);
    CHECK(g->ncurves == boundaries && g->nfolds == 0 && !strcmp(g->name, palm->name));
    for (uint32_t i = 0, j = 0; i < palm->ncurves; i++) {
        const hp_curve *p = &palm->curves[i];
        if (p->flags & HP_CURVE_AUX) continue;
        const hp_curve *c = &g->curves[j++];
        CHECK((c->flags & HP_CURVE_AUX) && c->above == HP_NONE && c->below == HP_NONE);
        CHECK(c->first == p->first && c->count == p->count && c->fold_count == 0);
    }
    const hp_component *cs[1] = {g};
    hp_scene sc = {cs, 1, HP_NPARTS};
    char err[512];
    CHECKF(hp_validate(&sc, err, sizeof err) == 0, "ghost: %s", err);
}

int main(void) {
    char err[512];
    hp_hand_meshes hm;
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    hp_view views[130];
    double radius;
    REQUIRE(hp_views_generate(130, views, &radius) == 0);
    hp_renderer *r = hp_renderer_new(), *r1 = hp_renderer_new();
    REQUIRE(r && r1);
    int joined = 0, sampled = 0, failed = 0, unjoined = 0;
    for (int v = 0; v < 130; v += 13) {
        hp_component *palm = NULL, *fingers[HP_NPARTS] = {0}, *ghost = NULL;
        hp_pre_anchor *anchors = NULL;
        uint32_t nanch = 0;
        REQUIRE(hp_entry_palm(&hm, views[v].rot, HP_ENTRY_ALL_HUBS, &palm, &anchors, &nanch, err,
                              sizeof err) == 0);
        for (int p = 1; p < HP_NPARTS; p++)
            REQUIRE(hp_entry_finger(&hm, views[v].rot, p, 0, anchors, nanch, &fingers[p], NULL, err,
                                    sizeof err) == 0);
        REQUIRE(hp_component_ghost(palm, &ghost) == 0);
        check_ghost(palm, ghost);

        hp_result res, alone;
        const hp_component *g1[1] = {ghost};
        hp_scene sg = {g1, 1, HP_NPARTS};
        CHECK(hp_render(r, &sg, 0, &res, err, sizeof err) == 0 && res.npolygons == 0);
        for (int p = 1; p < HP_NPARTS; p++) {
            const hp_component *one[1] = {fingers[p]}, *two[2] = {fingers[p], ghost};
            hp_scene s1 = {one, 1, HP_NPARTS}, s2 = {two, 2, HP_NPARTS};
            int a = hp_render(r1, &s1, 0, &alone, err, sizeof err);
            int b = hp_render(r, &s2, 0, &res, err, sizeof err);
            /* a finger linked through the palm's inside ends at a hub the ghost lacks */
            CHECKF(a == 0 && (b == HP_ECONNECT || (b == 0 && hp_test_same_result(&alone, &res))),
                   "view %d %s: with the ghost %d, alone %d, or the drawings differ", v,
                   hp_hand_part_name(p), b, a);
            unjoined += b != 0;
        }

        const hp_component *five[5] = {fingers[1], fingers[2], fingers[3], fingers[4], fingers[5]};
        hp_scene s5 = {five, 5, HP_NPARTS};
        int plain = hp_render(r1, &s5, HP_RENDER_NO_VALIDATE, &alone, err, sizeof err);
        int rc = hp_pose_render(r, five, 5, palm, &res, err, sizeof err);
        CHECKF((rc == 0 && res.npolygons >= 5) || rc == HP_ECONNECT,
               "view %d: five fingers without the palm: %s", v, err);
        failed += rc != 0;
        if (plain == 0)
            CHECK(rc == 0 && hp_test_same_result(&alone, &res)); /* no ghost was needed */
        joined += plain != 0 && rc == 0;
        sampled++;
        const hp_component *all[6] = {palm,       fingers[1], fingers[2],
                                      fingers[3], fingers[4], fingers[5]};
        CHECK(hp_pose_render(r, all, 6, NULL, &res, err, sizeof err) == 0);

        hp_component_free(ghost);
        for (int p = 1; p < HP_NPARTS; p++) hp_component_free(fingers[p]);
        hp_component_free(palm);
        free(anchors);
    }
    printf("views sampled: %d, five fingers joined by the ghost in %d, not connected in %d; %d "
           "fingers the ghost alone does not join\n",
           sampled, joined, failed, unjoined);
    CHECK(joined > 0 && failed <= 1 && unjoined <= 1);
    hp_renderer_free(r);
    hp_renderer_free(r1);
    hp_hand_meshes_free(&hm);
    return hp_test_report("test_ghost");
}
