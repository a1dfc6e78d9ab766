/*
 * bench_pose.c - `bench_pose [--poses N] [--views K] [--no-zbuf] [--hub-baseline] [--warm]`: the
 * hand database's costs measured on this machine. Preprocesses every component entry (130 views x
 * (palm + 42 finger settings) = 5,590: the curves a database build stores) and reports that time;
 * then renders N random valid poses (fixed seed) from the decoded components held in memory and
 * reports the median and p99 render time with the poses' sizes. Baseline in the same run:
 * rasterising the same poses' full meshes with a z-buffer at 256 x 256 pixels. --views K
 * preprocesses and draws poses from the first K views only and --no-zbuf skips the baseline: a
 * short run for `valgrind --tool=callgrind --toggle-collect=hp_render`, whose instruction count
 * per pose does not depend on the load.
 * --hub-baseline then renders the same poses with each view's palm joining every finger's hub
 * (as before the palm was built for its view's links), in alternating blocks of 250 poses
 * with the database's palms, and reports both medians and their ratio. --warm renders the same
 * poses again to show what makes a new pose slow: half of them after their component data was
 * read into the cache, and every one a second time at once, with the medians of each step.
 * --feature also times the search's 32 x 32 feature from each rendered pose's polygons (what a
 * build does to every pose after its render) and prints its median beside the render's, with a
 * digest of the features: two builds that print the same digest computed the same grids. It
 * then renders the same poses again in a second pass as the database build does, the visible
 * boundary only, and times that render and the feature from the boundary: both ways' sums per
 * pose and their ratio.
 * --ab (a build configured with -DHP_BENCH_BASELINE=REV) times the renderer of git revision REV
 * against the current one in the same process on the same poses, in alternating blocks, and says
 * whether their outputs are identical: how a renderer change is measured on a shared machine,
 * where two runs of one binary a minute apart can differ by half.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bench_util.h"
#include "hp_collide.h"
#include "hp_hand.h"
#include "hp_entry.h"
#include "hp_feature.h"
#include "hp_preprocess.h"
#include "hp_views.h"
#include "rt_zbuf.h"

static uint64_t rng = 0x9e3779b97f4a7c15ull;

static uint64_t fnv1a(uint64_t h, const void *data, size_t n) {
    const unsigned char *b = data;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

/* FNV-1a over a result's polygons, rings and points: two builds of the renderer that print the
 * same digest drew the same poses identically. */
static uint64_t digest_result(uint64_t h, const hp_result *res) {
    h = fnv1a(h, res->polygons, res->npolygons * sizeof *res->polygons);
    h = fnv1a(h, res->rings, res->nrings * sizeof *res->rings);
    return fnv1a(h, res->xy, 2 * (size_t)res->npoints * sizeof *res->xy);
}
static uint32_t rnd(uint32_t n) {
    return bench_rand(&rng, n);
}

/* hp_render, or the baseline revision's (--ab). */
typedef int render_fn(hp_renderer *r, const hp_scene *scene, unsigned options, hp_result *out,
                      char *err, size_t errlen);

/* One render of a hand pose's six components by fn, its time in *us. */
static int timed_render(render_fn *fn, hp_renderer *r, const hp_component **cs, hp_result *res,
                        char *err, size_t errlen, double *us) {
    hp_scene sc = {cs, HP_NPARTS, HP_NPARTS, NULL, NULL};
    double a = bench_now_us();
    int rc = fn(r, &sc, HP_RENDER_NO_VALIDATE, res, err, errlen);
    *us = bench_now_us() - a;
    return rc;
}

typedef struct pose_ref {
    int view, set[HP_NPARTS];
} pose_ref;

/* Renders poses [from, to) by fn with the given palms (NULL: the database's), appends the times
 * and, unless digest is NULL, folds the outputs into it. */
static int time_block(render_fn *fn, hp_renderer *r, const hp_entry_view *ev,
                      hp_component *const *palms, const pose_ref *pr, int from, int to, double *t,
                      int *n, uint64_t *digest) {
    char err[512];
    for (int k = from; k < to; k++) {
        const hp_component *cs[HP_NPARTS];
        for (int p = 0; p < HP_NPARTS; p++) cs[p] = ev[pr[k].view].entry[p][pr[k].set[p]];
        if (palms) cs[HP_PART_PALM] = palms[pr[k].view];
        hp_result res;
        if (timed_render(fn, r, cs, &res, err, sizeof err, &t[*n])) {
            fprintf(stderr, "bench_pose: view %d: %s\n", pr[k].view, err);
            return 1;
        }
        if (digest) *digest = digest_result(*digest, &res);
        ++*n;
    }
    return 0;
}

/* The main run's random poses again, from the start of its sequence. */
static void draw_poses(const hp_entry_view *ev, const hp_collide_result *col, int nviews,
                       pose_ref *pr, int poses) {
    rng = 0x9e3779b97f4a7c15ull;
    for (int k = 0; k < poses; k++) {
        int have;
        do {
            do {
                for (int p = 1; p < HP_NPARTS; p++)
                    pr[k].set[p] = (int)rnd((uint32_t)hp_hand_nsettings(p));
            } while (hp_collide_combination_ok(col, pr[k].set, NULL, 0) != 1);
            pr[k].set[HP_PART_PALM] = 0;
            pr[k].view = (int)rnd((uint32_t)nviews);
            have = 1; /* a pose with a missing entry is not timed: draw another */
            for (int p = 0; p < HP_NPARTS; p++) have &= ev[pr[k].view].entry[p][pr[k].set[p]] != 0;
        } while (!have);
    }
}

/* Reads all of a pose's component data (names, curves, vertices, folds) into the cache. */
static uint32_t touch_pose(const hp_component *const *cs) {
    uint32_t acc = 0;
    for (int p = 0; p < HP_NPARTS; p++) {
        const hp_component *c = cs[p];
        acc += (uint32_t)c->name[0];
        for (uint32_t i = 0; i < c->ncurves; i++) acc += c->curves[i].count;
        for (uint32_t i = 0; i < c->nverts; i++) acc += (uint32_t)c->verts[i].x;
        for (uint32_t i = 0; i < c->nfolds; i++) acc += c->folds[i].vertex;
    }
    return acc;
}

/* The search's feature of a rendered pose, its time in *us, its grid folded into *h. */
static int time_feature(const hp_result *res, double *us, uint64_t *h) {
    hp_feature f;
    hp_feature_frame fr;
    double a = bench_now_us();
    int rc = hp_feature_from_result(res, 1 / HP_MODEL_SCALE, &f, &fr);
    *us = bench_now_us() - a;
    if (!rc) *h = fnv1a(*h, f.cells, sizeof f.cells);
    return rc;
}

/* The same pose rendered as the database build renders it (its visible boundary, no
 * polygons), timed, and the feature from that boundary, timed and folded into *h. */
static int boundary_feature(hp_renderer *r, const hp_component **cs, double *render_us,
                            double *feature_us, uint64_t *h) {
    hp_scene sc = {cs, HP_NPARTS, HP_NPARTS, NULL, NULL};
    hp_result res;
    double a = bench_now_us();
    int rc = hp_render(r, &sc, HP_RENDER_NO_VALIDATE | HP_RENDER_BOUNDARY | HP_RENDER_NO_POLYGONS,
                       &res, NULL, 0);
    *render_us = bench_now_us() - a;
    return rc ? rc : time_feature(&res, feature_us, h);
}

static double median(double *t, int n) {
    qsort(t, n, sizeof *t, bench_cmp_double);
    return t[n / 2];
}

#ifdef HP_BENCH_BASELINE
/* The baseline revision's renderer, its symbols renamed (tests/bench/prefix_syms.sh). */
hp_renderer *hpbase_hp_renderer_new(void);
void hpbase_hp_renderer_free(hp_renderer *r);
int hpbase_hp_render(hp_renderer *r, const hp_scene *scene, unsigned options, hp_result *out,
                     char *err, size_t errlen);

enum { AB_BLOCK = 40 };

/* The main run's poses in blocks of AB_BLOCK, each block rendered by both renderers, which one
 * goes first alternating (so neither gains from the other's warm caches): per pose medians, and
 * the median over blocks of the ratio of their summed times, the figure least moved by the
 * machine's load changing from one second to the next. */
static int ab_compare(const hp_entry_view *ev, const hp_collide_result *col, int nviews,
                      int poses) {
    int nblocks = poses / AB_BLOCK, n = nblocks * AB_BLOCK, na = 0, nb = 0, rc = 0;
    if (!nblocks) {
        fprintf(stderr, "bench_pose: --ab needs at least %d poses\n", AB_BLOCK);
        return 1;
    }
    pose_ref *pr = malloc(n * sizeof *pr);
    double *ta = malloc(n * sizeof *ta), *tb = malloc(n * sizeof *tb);
    double *ratio = malloc(nblocks * sizeof *ratio);
    hp_renderer *ra = hpbase_hp_renderer_new(), *rb = hp_renderer_new();
    uint64_t ha = 0xcbf29ce484222325ull, hb = ha;
    if (!pr || !ta || !tb || !ratio || !ra || !rb) {
        fprintf(stderr, "bench_pose: out of memory\n");
        rc = 1;
        goto done;
    }
    draw_poses(ev, col, nviews, pr, n);
    for (int b = 0; !rc && b < nblocks; b++) {
        int from = b * AB_BLOCK, to = from + AB_BLOCK;
        for (int pass = 0; !rc && pass < 2; pass++)
            rc = (pass == (b & 1))
                     ? time_block(hpbase_hp_render, ra, ev, NULL, pr, from, to, ta, &na, &ha)
                     : time_block(hp_render, rb, ev, NULL, pr, from, to, tb, &nb, &hb);
        double sa = 0, sb = 0;
        for (int k = from; k < to; k++) sa += ta[k], sb += tb[k];
        ratio[b] = sb / sa;
    }
    if (!rc) {
        double ma = median(ta, n), mb = median(tb, n);
        qsort(ratio, nblocks, sizeof *ratio, bench_cmp_double);
        printf("A/B against %s, %d poses in alternating blocks of %d: baseline median %.1f us, "
               "current %.1f us (ratio %.3f); per block ratio median %.3f, quartiles %.3f-%.3f; "
               "outputs %s\n",
               HP_BENCH_BASELINE, n, AB_BLOCK, ma, mb, mb / ma, ratio[nblocks / 2],
               ratio[nblocks / 4], ratio[(3 * nblocks) / 4], ha == hb ? "identical" : "differ");
    }
done:
    hpbase_hp_renderer_free(ra);
    hp_renderer_free(rb);
    free(pr);
    free(ta);
    free(tb);
    free(ratio);
    return rc;
}
#endif

/* What makes a new pose slow: the same poses, even ones rendered as in the main run, odd ones
 * after their component data was read into the cache (only the pose's decisions are new to the
 * branch predictor), and each rendered once more at once (its data and its very decisions
 * warm). */
static int warm_compare(const hp_entry_view *ev, const hp_collide_result *col, int nviews,
                        int poses) {
    pose_ref *pr = malloc(poses * sizeof *pr);
    double *tc = malloc(poses * sizeof *tc), *td = malloc(poses * sizeof *td),
           *tr = malloc(poses * sizeof *tr), *step = malloc(8 * (size_t)poses * sizeof *step);
    hp_renderer *r = hp_renderer_new();
    char err[512];
    int rc = !pr || !tc || !td || !tr || !step || !r, nc = 0, nd = 0;
    static volatile uint32_t sink;
    if (!rc) draw_poses(ev, col, nviews, pr, poses);
    for (int k = 0; !rc && k < poses; k++) {
        const hp_component *cs[HP_NPARTS];
        for (int p = 0; p < HP_NPARTS; p++) cs[p] = ev[pr[k].view].entry[p][pr[k].set[p]];
        if (k & 1) sink += touch_pose(cs);
        hp_result res;
        for (int again = 0; !rc && again < 2; again++) {
            rc = timed_render(hp_render, r, cs, &res, err, sizeof err,
                              again     ? &tr[k]
                              : (k & 1) ? &td[nd++]
                                        : &tc[nc++]);
            for (int q = 0; q < 4; q++) /* [again][step][pose] */
                step[(4 * again + q) * (size_t)poses + k] = res.stats.step_ns[q] / 1e3;
        }
        if (rc) fprintf(stderr, "bench_pose: view %d: %s\n", pr[k].view, err);
    }
    if (!rc && nc && nd) {
        double c = median(tc, nc), d = median(td, nd), a = median(tr, poses);
        printf("same poses: a first render median %.1f us; after reading its data %.1f us "
               "(ratio %.3f); rendered again at once %.1f us (ratio %.3f)\n",
               c, d, d / c, a, a / c);
        static const char *name[4] = {"merge", "sweep", "QI", "polygons"};
        for (int q = 0; q < 4; q++) {
            double f = median(step + q * (size_t)poses, poses),
                   g = median(step + (4 + q) * (size_t)poses, poses);
            printf("  %-8s first %5.1f us, again %5.1f us (ratio %.3f)\n", name[q], f, g, g / f);
        }
    }
    hp_renderer_free(r);
    free(pr);
    free(tc);
    free(td);
    free(tr);
    free(step);
    return rc;
}

/* The same poses (drawn again from the start of the sequence) with the database's palms and with
 * palms joining every hub, alternating blocks so both meet the same machine. */
static int hub_compare(const hp_hand_meshes *hm, const hp_view *views, int nviews,
                       const hp_entry_view *ev, const hp_collide_result *col, int poses) {
    static hp_component *all[130];
    pose_ref *pr = malloc(poses * sizeof *pr);
    double *ta = malloc(poses * sizeof *ta), *tb = malloc(poses * sizeof *tb);
    hp_renderer *r = hp_renderer_new();
    char err[512];
    int rc = !pr || !ta || !tb || !r, na = 0, nb = 0;
    for (int v = 0; !rc && v < nviews; v++)
        rc = hp_entry_palm(hm, views[v].rot, HP_ENTRY_ALL_HUBS, &all[v], NULL, NULL, err,
                           sizeof err) != 0;
    if (!rc) draw_poses(ev, col, nviews, pr, poses);
    for (int from = 0; !rc && from < poses; from += 250) {
        int to = from + 250 < poses ? from + 250 : poses, first = (from / 250) % 2;
        for (int pass = 0; !rc && pass < 2; pass++)
            rc = (pass == first) ? time_block(hp_render, r, ev, NULL, pr, from, to, ta, &na, NULL)
                                 : time_block(hp_render, r, ev, all, pr, from, to, tb, &nb, NULL);
    }
    if (!rc && na && nb) {
        double a = median(ta, na), b = median(tb, nb);
        printf("same poses, alternating blocks of 250: the database's palms median %.1f us, "
               "palms with every hub %.1f us; ratio %.3f\n",
               a, b, a / b);
    }
    for (int v = 0; v < nviews; v++) hp_component_free(all[v]);
    hp_renderer_free(r);
    free(pr);
    free(ta);
    free(tb);
    return rc;
}

int main(int argc, char **argv) {
    int poses = 10000, nviews = 130, zbuf = 1, hub_baseline = 0, warm = 0, feature = 0, ab = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--poses") && i + 1 < argc)
            poses = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--views") && i + 1 < argc)
            nviews = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--no-zbuf"))
            zbuf = 0;
        else if (!strcmp(argv[i], "--hub-baseline"))
            hub_baseline = 1;
        else if (!strcmp(argv[i], "--warm"))
            warm = 1;
        else if (!strcmp(argv[i], "--feature"))
            feature = 1;
        else if (!strcmp(argv[i], "--ab"))
            ab = 1;
        else {
            fprintf(stderr,
                    "usage: bench_pose [--poses N] [--views K] [--no-zbuf] [--hub-baseline] "
                    "[--warm] [--feature] [--ab]\n");
            return 2;
        }
    }
#ifndef HP_BENCH_BASELINE
    if (ab) {
        fprintf(stderr, "bench_pose: --ab needs a build configured with -DHP_BENCH_BASELINE=REV\n");
        return 2;
    }
#endif
    if (poses < 1 || nviews < 1 || nviews > 130) {
        fprintf(stderr, "bench_pose: --poses must be >= 1 and --views within 1..130\n");
        return 2;
    }
    char err[512];
    hp_view views[130];
    double radius;
    if (hp_views_generate(130, views, &radius)) return 1;
    static hp_hand_meshes hm;
    static hp_entry_view ev[130];
    if (hp_hand_meshes_build(&hm, NULL, err, sizeof err)) {
        fprintf(stderr, "bench_pose: %s\n", err);
        return 1;
    }
    double t0 = bench_now_us();
    size_t nverts = 0, ncurves = 0, nentries = 0, missing = 0, hub_views = 0;
    for (int v = 0; v < nviews; v++) {
        if (hp_entry_view_build(&hm, views[v].rot, &ev[v], err, sizeof err)) {
            fprintf(stderr, "bench_pose: %s\n", err);
            return 1;
        }
        hub_views += ev[v].palm_hubs != 0;
        for (int p = 0; p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) {
                const hp_component *c = ev[v].entry[p][s];
                if (!c) {
                    if (getenv("HP_VERBOSE"))
                        fprintf(stderr, "view %d %s setting %d: %s\n", v, hp_hand_part_name(p), s,
                                ev[v].missing[p][s]);
                    missing++;
                    continue;
                }
                nentries++;
                nverts += c->nverts;
                ncurves += c->ncurves;
            }
    }
    double build = bench_now_us() - t0;
    printf("# bench_pose: the hand's component entries and pose renders\n");
    printf("preprocessing: %zu entries (%zu without a link to the palm) in %.2f s on one core; "
           "%zu curves, %zu vertices (%.2f per curve)\n",
           nentries, missing, build / 1e6, ncurves, nverts, (double)nverts / ncurves);
    printf("palm hub paths (for links through the palm's inside) in %zu of %d views\n", hub_views,
           nviews);

    hp_collide_result col;
    if (hp_collide_table(NULL, &col, err, sizeof err)) return 1;
    hp_renderer *r = hp_renderer_new();
    const hp_component *(*fposes)[HP_NPARTS] = malloc(poses * sizeof *fposes);
    double *t = malloc(poses * sizeof *t), *tz = malloc(poses * sizeof *tz),
           *tf = malloc(poses * sizeof *tf), *tb = malloc(poses * sizeof *tb),
           *tbf = malloc(poses * sizeof *tbf), *tsum = malloc(2 * poses * sizeof *tsum);
    uint64_t fdigest = 0xcbf29ce484222325ull, bdigest = fdigest;
    double segs = 0, cross = 0, nodes = 0, edges = 0;
    uint64_t digest = 0xcbf29ce484222325ull;
    int done = 0, failed = 0;
    rt_image im;
    rt_image_init(&im, 256, 0, 0, 1, 1);
    rt_tri *tris = malloc(20000 * sizeof *tris);
    for (int k = 0; k < poses; k++) {
        int set[HP_NPARTS] = {0};
        do {
            for (int p = 1; p < HP_NPARTS; p++) set[p] = (int)rnd((uint32_t)hp_hand_nsettings(p));
        } while (hp_collide_combination_ok(&col, set, NULL, 0) != 1);
        int v = (int)rnd((uint32_t)nviews);
        const hp_component *cs[HP_NPARTS];
        int ok = 1;
        for (int p = 0; p < HP_NPARTS; p++) ok &= (cs[p] = ev[v].entry[p][set[p]]) != NULL;
        if (!ok) {
            failed++;
            continue;
        }
        hp_result res;
        if (timed_render(hp_render, r, cs, &res, err, sizeof err, &t[done])) {
            failed++;
            continue;
        }
        digest = digest_result(digest, &res);
        segs += res.stats.segments;
        cross += res.stats.crossings;
        nodes += res.stats.nodes;
        edges += res.stats.edges;
        if (feature && time_feature(&res, &tf[done], &fdigest)) {
            fprintf(stderr, "bench_pose: view %d: a pose without a feature\n", v);
            failed++;
            continue;
        }
        if (feature) {
            tsum[done] = t[done] + tf[done];
            memcpy(fposes[done], cs, sizeof cs);
        }
        if (!zbuf) {
            tz[done++] = 0;
            continue;
        }
        /* baseline: the same pose's full meshes through a z-buffer at 256 px */
        size_t nt = 0;
        for (int p = 0; p < HP_NPARTS; p++) {
            const hp_mesh *m = &hm.pm[p][set[p]].mesh;
            for (uint32_t i = 0; i < m->nt && nt < 20000; i++, nt++)
                for (int q = 0; q < 3; q++) {
                    hp_vertex qq;
                    hp_pre_quantise(views[v].rot, &m->v[3 * m->tri[3 * i + q]], &qq);
                    tris[nt].x[q] = qq.x;
                    tris[nt].y[q] = qq.y;
                    tris[nt].z[q] = qq.z;
                    tris[nt].label = p;
                }
        }
        im.x0 = im.y0 = -900000;
        im.x1 = im.y1 = 900000;
        double a = bench_now_us();
        for (size_t i = 0; i < 256 * 256; i++) im.label[i] = RT_EMPTY, im.depth[i] = -INFINITY;
        rt_zbuf_triangles(&im, tris, nt);
        tz[done++] = bench_now_us() - a;
    }
    if (hub_baseline && done && hub_compare(&hm, views, nviews, ev, &col, poses)) return 1;
    if (warm && done && warm_compare(ev, &col, nviews, poses)) return 1;
#ifdef HP_BENCH_BASELINE
    if (ab && done && ab_compare(ev, &col, nviews, poses)) return 1;
#endif
    qsort(t, done, sizeof *t, bench_cmp_double);
    /* then the same poses again, one after another as in the first pass, the build's way */
    for (int k = 0; feature && k < done; k++) {
        if (boundary_feature(r, fposes[k], &tb[k], &tbf[k], &bdigest)) {
            fprintf(stderr, "bench_pose: a pose without a boundary feature\n");
            return 1;
        }
        tsum[poses + k] = tb[k] + tbf[k];
    }
    qsort(tz, done, sizeof *tz, bench_cmp_double);
    if (done) {
        printf(
            "poses: %d rendered, %d failed; mean %.0f segments, %.0f crossings, %.0f nodes, %.0f "
            "edges per pose\n",
            done, failed, segs / done, cross / done, nodes / done, edges / done);
        printf("object-space render from decoded components: median %.1f us, p99 %.1f us; "
               "output digest %016llx\n",
               t[done / 2], t[(int)(0.99 * (done - 1))], (unsigned long long)digest);
        if (feature) {
            qsort(tf, done, sizeof *tf, bench_cmp_double);
            printf("feature from the rendered polygons (32 x 32 grid): median %.2f us, p99 %.2f "
                   "us; ratio to the render %.3f; feature digest %016llx\n",
                   tf[done / 2], tf[(int)(0.99 * (done - 1))], tf[done / 2] / t[done / 2],
                   (unsigned long long)fdigest);
            qsort(tb, done, sizeof *tb, bench_cmp_double);
            qsort(tbf, done, sizeof *tbf, bench_cmp_double);
            qsort(tsum, done, sizeof *tsum, bench_cmp_double);
            qsort(tsum + poses, done, sizeof *tsum, bench_cmp_double);
            printf("the build's way, a render of the visible boundary only: median %.1f us, then "
                   "its feature %.2f us; feature digest %016llx\n",
                   tb[done / 2], tbf[done / 2], (unsigned long long)bdigest);
            printf("render and feature per pose: polygons %.1f us, boundary only %.1f us "
                   "(ratio %.3f)\n",
                   tsum[done / 2], tsum[poses + done / 2], tsum[poses + done / 2] / tsum[done / 2]);
        }
        if (zbuf)
            printf(
                "baseline z-buffer of the full meshes at 256 px (no labels extracted): median %.1f "
                "us, p99 %.1f us; ratio %.2f\n",
                tz[done / 2], tz[(int)(0.99 * (done - 1))], t[done / 2] / tz[done / 2]);
    }
    rt_image_free(&im);
    free(tris);
    free(t);
    free(tz);
    free(tf);
    free(tb);
    free(tbf);
    free(tsum);
    free(fposes);
    hp_renderer_free(r);
    hp_collide_result_free(&col);
    return failed ? 1 : 0;
}
