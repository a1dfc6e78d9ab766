/*
 * test_ongrid.c - synth follows the database's conventions: for database poses (a view, a valid
 * finger combination, a random roll), `synth --pose P --orthographic --no-clutter` labels the
 * same pixels as the object-space render of P (the components `handpose render --pose` draws,
 * rolled the same way) rasterised in the window the truth's image mapping names. Agreement
 * >= 99% of covered pixels per pose. Also: synth accepts exactly the finger combinations the
 * collision table allows, and its views are the database's.
 *
 * The components come from fresh preprocessing (hp_entry, which the store test proves equal to
 * the stored ones), or from a database when HP_SYNTH_DB names one built with 130 views.
 * Environment: HP_SYNTH_POSES (default 40), HP_SYNTH_PIXELS (default 320).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_collide.h"
#include "hp_entry.h"
#include "hp_synth.h"
#include "hp_test.h"
#include "rt_zbuf.h"
#include "store.h"

static uint64_t state = 0x5eed5eedull;
static uint32_t rnd(uint32_t n) { /* xorshift64*, fixed seed */
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return (uint32_t)((state * 2685821657736338717ull) >> 33) % n;
}

/* The pose's components, from the store or from fresh preprocessing. */
static int components(store *st, const hp_hand_meshes *hm, const hp_pose *pose,
                      hp_component *comps[HP_NPARTS], char *err, size_t errlen) {
    if (st) {
        for (int p = 0; p < HP_NPARTS; p++)
            if (store_component(st, pose->view, p, pose->setting[p], &comps[p], err, errlen))
                return -1;
        return 0;
    }
    const hp_view *v = &hp_synth_views()[pose->view];
    hp_pre_anchor *anchors = NULL;
    uint32_t nanch = 0;
    int rc = hp_entry_palm(hm, v->rot, HP_ENTRY_ALL_HUBS, &comps[0], &anchors, &nanch, err, errlen);
    for (int p = 1; p < HP_NPARTS && !rc; p++)
        rc = hp_entry_finger(hm, v->rot, p, pose->setting[p], anchors, nanch, &comps[p], NULL, err,
                             errlen);
    free(anchors);
    return rc;
}

/* The object-space picture of the pose in the frame's window (rt labels = part). */
static int object_space(hp_renderer *r, hp_component *comps[HP_NPARTS], double roll_deg,
                        const hp_synth_image_info *im, rt_image *out) {
    hp_scene sc = {(const hp_component *const *)comps, HP_NPARTS, HP_NPARTS, NULL, NULL};
    hp_result res;
    char err[512];
    if (hp_render(r, &sc, HP_RENDER_NO_VALIDATE, &res, err, sizeof err)) {
        fprintf(stderr, "render: %s\n", err);
        return -1;
    }
    /* the roll of cmd_render.c: the image turns counter-clockwise */
    double a = roll_deg * M_PI / 180, c = cos(a), s = sin(a);
    double *xy = malloc((2 * (size_t)res.npoints + 1) * sizeof *xy);
    for (uint32_t i = 0; i < res.npoints; i++) {
        double x = res.xy[2 * i], y = res.xy[2 * i + 1];
        xy[2 * i] = c * x - s * y;
        xy[2 * i + 1] = s * x + c * y;
    }
    res.xy = xy;
    /* pixel centre (i + 0.5, j + 0.5) is view-space ((i + 0.5 - cu) / ppm, (cv - j - 0.5) / ppm)
     * mm; rt_image's window is in grid units */
    double k = HP_MODEL_SCALE / im->pixel_per_mm, n = im->width;
    rt_image_init(out, im->width, -im->center[0] * k, (im->center[1] - n) * k,
                  (n - im->center[0]) * k, im->center[1] * k);
    rt_zbuf_result(out, &res);
    free(xy);
    return 0;
}

int main(void) {
    int poses = getenv("HP_SYNTH_POSES") ? atoi(getenv("HP_SYNTH_POSES")) : 40;
    int npx = getenv("HP_SYNTH_PIXELS") ? atoi(getenv("HP_SYNTH_PIXELS")) : 320;
    const char *db = getenv("HP_SYNTH_DB");
    char err[512];
    const hp_view *views = hp_synth_views();
    REQUIRE(views);
    hp_view ref[HP_VIEWS_COUNT];
    REQUIRE(hp_views_generate(HP_VIEWS_COUNT, ref, NULL) == 0);
    CHECK(memcmp(ref, views, sizeof ref) == 0);
    store *st = NULL;
    if (db) {
        st = store_open(db, err, sizeof err);
        REQUIRE(st && store_nviews(st) == HP_VIEWS_COUNT);
        for (int v = 0; v < HP_VIEWS_COUNT; v++) {
            double d[3], u[3];
            REQUIRE(store_view(st, v, d, u, err, sizeof err) == 0);
            for (int i = 0; i < 3; i++) CHECK(d[i] == views[v].dir[i] && u[i] == views[v].up[i]);
        }
    }
    hp_hand_meshes hm;
    memset(&hm, 0, sizeof hm);
    if (!st) REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    hp_collide_result col;
    REQUIRE(hp_collide_table(NULL, &col, err, sizeof err) == 0);
    hp_renderer *r = hp_renderer_new();
    REQUIRE(r);
    hp_synth_options opt;
    hp_synth_options_default(&opt);
    opt.width = opt.height = npx;
    opt.orthographic = 1;
    opt.clutter = 0;
    double worst = 1;
    int rejected = 0;
    for (int k = 0; k < poses; k++) {
        hp_pose pose = {0};
        hp_synth_truth t;
        int ok;
        do { /* synth must refuse exactly what the collision table refuses */
            for (int p = 1; p < HP_NPARTS; p++)
                pose.setting[p] = (int)rnd((uint32_t)hp_hand_nsettings(p));
            ok = hp_collide_combination_ok(&col, pose.setting, NULL, 0) == 1;
            int rc = hp_synth_from_pose(&pose, (uint64_t)k, &t, err, sizeof err);
            CHECKF((rc == 0) == ok, "settings %d %d %d %d %d: table %d, synth %d (%s)",
                   pose.setting[1], pose.setting[2], pose.setting[3], pose.setting[4],
                   pose.setting[5], ok, rc, rc ? err : "");
            if (!ok) {
                rejected++;
                CHECK(strstr(err, "impossible finger combination") != NULL);
            }
        } while (!ok);
        pose.view = (int)rnd(HP_VIEWS_COUNT);
        pose.roll_deg = rnd(3600) / 10.0;
        REQUIRE(hp_synth_from_pose(&pose, (uint64_t)k, &t, err, sizeof err) == 0);
        CHECK(t.nearest_view == pose.view && t.view_angle_deg == 0);
        hp_synth_frame f;
        REQUIRE(hp_synth_render(&t, &opt, &f, err, sizeof err) == 0);
        hp_component *comps[HP_NPARTS] = {0};
        rt_image im;
        int rc = components(st, &hm, &pose, comps, err, sizeof err);
        CHECKF(rc == 0, "pose %d: %s", k, err);
        if (!rc && !object_space(r, comps, pose.roll_deg, &f.info, &im)) {
            size_t covered = 0, agree = 0;
            for (size_t i = 0; i < (size_t)npx * npx; i++) {
                int a = f.labels[i], b = im.label[i] == RT_EMPTY ? 0 : im.label[i] + 1;
                covered += a || b;
                agree += (a || b) && a == b;
            }
            double frac = covered ? (double)agree / (double)covered : 0;
            if (frac < worst) worst = frac;
            CHECKF(frac >= 0.99 && covered > (size_t)npx * npx / 20,
                   "pose %d view %d roll %.1f settings %d %d %d %d %d: agreement %.5f of %zu", k,
                   pose.view, pose.roll_deg, pose.setting[1], pose.setting[2], pose.setting[3],
                   pose.setting[4], pose.setting[5], frac, covered);
            rt_image_free(&im);
        }
        for (int p = 0; p < HP_NPARTS; p++) hp_component_free(comps[p]);
        hp_synth_frame_free(&f);
    }
    printf("synth on grid: %d poses at %d px (%s), worst agreement %.5f, %d impossible "
           "combinations refused\n",
           poses, npx, st ? db : "fresh entries", worst, rejected);
    hp_renderer_free(r);
    hp_collide_result_free(&col);
    hp_hand_meshes_free(&hm);
    store_close(st);
    return hp_test_report("synth_ongrid");
}
