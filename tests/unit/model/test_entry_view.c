/*
 * test_entry_view.c - hp_entry_view_build, on views with and without a finger linked through the
 * palm's inside (the thumb in views 13, 57 and 106):
 *  - every entry is built; the palm joins exactly the hubs the fingers' links end at, so it
 *    keeps a hub path where one is used and has fewer auxiliary curves than the palm with every
 *    hub where none is;
 *  - its boundary is that of the palm with every hub, curve for curve and vertex for vertex (the
 *    fingers' links end on it);
 *  - every finger setting drawn with the view's palm renders (the links connect it), and valid
 *    hand poses draw the same polygons, point for point, with either palm: the hub paths carry
 *    QI only.
 */
#include <stdlib.h>
#include <string.h>

#include "hp_build.h"
#include "hp_collide.h"
#include "hp_entry.h"
#include "hp_hand.h"
#include "hp_test.h"
#include "hp_test_render.h"
#include "hp_views.h"

static uint32_t count_aux(const hp_component *c) {
    uint32_t n = 0;
    for (uint32_t i = 0; i < c->ncurves; i++) n += (c->curves[i].flags & HP_CURVE_AUX) != 0;
    return n;
}

/* The boundary curves of a and b, in order, with their vertices. */
static int same_boundary(const hp_component *a, const hp_component *b) {
    uint32_t i = 0, j = 0;
    for (;;) {
        while (i < a->ncurves && (a->curves[i].flags & HP_CURVE_AUX)) i++;
        while (j < b->ncurves && (b->curves[j].flags & HP_CURVE_AUX)) j++;
        if (i == a->ncurves || j == b->ncurves) return i == a->ncurves && j == b->ncurves;
        const hp_curve *p = &a->curves[i++], *q = &b->curves[j++];
        if (p->count != q->count || p->above != q->above || p->below != q->below ||
            p->fold_count != q->fold_count ||
            memcmp(a->verts + p->first, b->verts + q->first, p->count * sizeof *a->verts))
            return 0;
    }
}

static uint32_t rnd_state = 20261216;
static uint32_t rnd(uint32_t n) {
    rnd_state = rnd_state * 1664525u + 1013904223u;
    return (rnd_state >> 8) % n;
}

static void check_view(const hp_hand_meshes *hm, const hp_collide_result *col, const hp_view *view,
                       int v, int expect_hub, hp_renderer *r1, hp_renderer *r2) {
    char err[512];
    hp_entry_view ev;
    REQUIRE(hp_entry_view_build(hm, view->rot, &ev, err, sizeof err) == 0);
    unsigned used = 0;
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            CHECKF(ev.entry[p][s] && !ev.missing[p][s], "view %d %s %d: %s", v,
                   hp_hand_part_name(p), s, ev.missing[p][s] ? ev.missing[p][s] : "");
            if (p != HP_PART_PALM && ev.hub[p][s] >= 0) used |= 1u << ev.hub[p][s];
        }
    CHECKF(ev.palm_hubs == used, "view %d: palm hubs %x, links use %x", v, ev.palm_hubs, used);
    CHECKF((used != 0) == expect_hub, "view %d: hubs used %x", v, used);

    hp_component *all = NULL;
    hp_pre_anchor *anchors = NULL;
    uint32_t nanch = 0;
    REQUIRE(hp_entry_palm(hm, view->rot, HP_ENTRY_ALL_HUBS, &all, &anchors, &nanch, err,
                          sizeof err) == 0);
    const hp_component *palm = ev.entry[HP_PART_PALM][0];
    CHECKF(same_boundary(palm, all), "view %d: the palm's boundary depends on its hubs", v);
    CHECKF(count_aux(palm) < count_aux(all), "view %d: %u auxiliary curves, %u with every hub", v,
           count_aux(palm), count_aux(all));

    hp_result a, b;
    for (int p = 1; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            const hp_component *cs[2] = {palm, ev.entry[p][s]};
            hp_scene sc = {cs, 2, HP_NPARTS, NULL, NULL};
            int rc = hp_render(r1, &sc, 0, &a, err, sizeof err);
            CHECKF(rc == 0, "view %d palm + %s %d: %s", v, hp_hand_part_name(p), s, err);
        }
    for (int k = 0; k < 40; k++) {
        int set[HP_NPARTS] = {0};
        do {
            for (int p = 1; p < HP_NPARTS; p++) set[p] = (int)rnd((uint32_t)hp_hand_nsettings(p));
        } while (hp_collide_combination_ok(col, set, NULL, 0) != 1);
        const hp_component *cs[HP_NPARTS], *cs_all[HP_NPARTS];
        for (int p = 0; p < HP_NPARTS; p++) cs[p] = cs_all[p] = ev.entry[p][set[p]];
        cs_all[HP_PART_PALM] = all;
        hp_scene sc = {cs, HP_NPARTS, HP_NPARTS, NULL, NULL},
                 sc_all = {cs_all, HP_NPARTS, HP_NPARTS, NULL, NULL};
        int rc = hp_render(r1, &sc, 0, &a, err, sizeof err);
        CHECKF(rc == 0, "view %d pose %d: %s", v, k, err);
        int rc_all = hp_render(r2, &sc_all, 0, &b, err, sizeof err);
        CHECKF(rc_all == 0, "view %d pose %d, every hub: %s", v, k, err);
        if (!rc && !rc_all)
            CHECKF(hp_test_same_result(&a, &b), "view %d pose %d: the hubs change it", v, k);
    }
    hp_component_free(all);
    free(anchors);
    hp_entry_view_free(&ev);
}

int main(void) {
    char err[512];
    static hp_hand_meshes hm;
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    hp_view views[130];
    REQUIRE(hp_views_generate(130, views, NULL) == 0);
    hp_collide_result col;
    REQUIRE(hp_collide_table(NULL, &col, err, sizeof err) == 0);
    hp_renderer *r1 = hp_renderer_new(), *r2 = hp_renderer_new();
    REQUIRE(r1 && r2);
    const struct { int view, hub; } sample[] = {{0, 0}, {13, 1}, {57, 1}, {100, 0}, {106, 1}};
    for (size_t i = 0; i < sizeof sample / sizeof *sample; i++)
        check_view(&hm, &col, &views[sample[i].view], sample[i].view, sample[i].hub, r1, r2);
    hp_entry_view_free(NULL);
    hp_renderer_free(r1);
    hp_renderer_free(r2);
    hp_collide_result_free(&col);
    hp_hand_meshes_free(&hm);
    return hp_test_report("entry_view");
}
