/*
 * bench_tess.c - `bench_tess [--poses N] [--check K] [--pixels P] [--tess R,P,C,PR,PP]...`: error
 * against run time for coarser hands. The default tessellation (hp_hand_tess, the database's)
 * comes first and is the baseline; each --tess adds a hand with rings per phalanx R, points per
 * ring P, cap rings C, palm rings PR and palm points PP. For each hand every entry of the 130
 * views is preprocessed (hp_entry_view_build), then the same N random poses (valid for every
 * hand, fixed seed) are rendered with each, in alternating blocks of 250 poses so every hand
 * meets the same machine: median time per pose and its ratio to the baseline's. The error of
 * the first K poses: their render against a z-buffer of the default hand's full meshes at P
 * pixels over the hand's extent, as the share of covered pixels whose labels disagree (mean and
 * 95th percentile) and the share of poses with a disagreement off the boundary pixels. The
 * baseline's own figures are the rasteriser's boundary noise.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "hp_collide.h"
#include "hp_entry.h"
#include "hp_hand.h"
#include "hp_views.h"
#include "rt_zbuf.h"

#define MAX_HANDS 8
#define BLOCK 250

typedef struct hand {
    hp_hand_tess tess;
    hp_hand_meshes hm;
    hp_collide_result col;
    hp_entry_view ev[130];
    double *t;
    int nt;
    double segs, *err;
    int interior, missing;
} hand;

typedef struct pose_ref {
    int view, set[HP_NPARTS];
} pose_ref;

static uint64_t rng = 0x2545f4914f6cdd1dull;

static int parse_tess(const char *s, hp_hand_tess *t) {
    unsigned v[5];
    if (sscanf(s, "%u,%u,%u,%u,%u", &v[0], &v[1], &v[2], &v[3], &v[4]) != 5) return -1;
    *t = (hp_hand_tess){.rings_per_phalanx = v[0],
                        .ring_points = v[1],
                        .cap_rings = v[2],
                        .palm_rings = v[3],
                        .palm_points = v[4]};
    return 0;
}

static int hand_build(hand *h, const hp_view *views, char *err, size_t errlen) {
    int rc = hp_hand_meshes_build(&h->hm, &h->tess, err, errlen);
    if (!rc) rc = hp_collide_table(&h->tess, &h->col, err, errlen);
    for (int v = 0; !rc && v < 130; v++) {
        rc = hp_entry_view_build(&h->hm, views[v].rot, &h->ev[v], err, errlen);
        for (int p = 0; !rc && p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) h->missing += !h->ev[v].entry[p][s];
    }
    return rc;
}

static void hand_free(hand *h) {
    for (int v = 0; v < 130; v++) hp_entry_view_free(&h->ev[v]);
    hp_collide_result_free(&h->col);
    hp_hand_meshes_free(&h->hm);
    free(h->t);
    free(h->err);
}

static void scene_of(const hand *h, const pose_ref *p, const hp_component **cs) {
    for (int q = 0; q < HP_NPARTS; q++) cs[q] = h->ev[p->view].entry[q][p->set[q]];
}

/* Renders poses [from, to) with hand h, appending their times. */
static int time_block(hand *h, hp_renderer *r, const pose_ref *pr, int from, int to) {
    char err[512];
    for (int k = from; k < to; k++) {
        const hp_component *cs[HP_NPARTS];
        scene_of(h, &pr[k], cs);
        hp_scene sc = {cs, HP_NPARTS, HP_NPARTS, NULL, NULL};
        hp_result res;
        double a = bench_now_us();
        int rc = hp_render(r, &sc, HP_RENDER_NO_VALIDATE, &res, err, sizeof err);
        h->t[h->nt++] = bench_now_us() - a;
        if (rc) {
            fprintf(stderr, "bench_tess: view %d: %s\n", pr[k].view, err);
            return 1;
        }
        h->segs += res.stats.segments;
    }
    return 0;
}

/* The z-buffer of the reference hand's meshes for pose p, over their extent, against res. */
static rt_zcmp compare(const hp_hand_meshes *ref, const hp_view *v, const pose_ref *p,
                       const hp_result *res, int npx, rt_tri **tris, size_t *cap) {
    size_t n = 0;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int q = 0; q < HP_NPARTS; q++) {
        const hp_mesh *m = &ref->pm[q][p->set[q]].mesh;
        for (uint32_t i = 0; i < m->nt; i++) {
            if (n == *cap) *tris = realloc(*tris, (*cap = *cap ? 2 * *cap : 8192) * sizeof **tris);
            rt_tri *x = &(*tris)[n++];
            for (int k = 0; k < 3; k++) {
                hp_vertex g;
                hp_pre_quantise(v->rot, &m->v[3 * m->tri[3 * i + k]], &g);
                x->x[k] = g.x;
                x->y[k] = g.y;
                x->z[k] = g.z;
                lo[0] = fmin(lo[0], g.x), hi[0] = fmax(hi[0], g.x);
                lo[1] = fmin(lo[1], g.y), hi[1] = fmax(hi[1], g.y);
            }
            x->label = q;
        }
    }
    double side = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.02;
    double cx = (lo[0] + hi[0]) / 2, cy = (lo[1] + hi[1]) / 2;
    rt_image za, zb;
    rt_image_init(&za, npx, cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2);
    rt_image_init(&zb, npx, cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2);
    rt_zbuf_triangles(&za, *tris, n);
    rt_zbuf_result(&zb, res);
    rt_zcmp cmp = rt_zbuf_compare(&za, &zb);
    rt_image_free(&za);
    rt_image_free(&zb);
    return cmp;
}

static int measure_error(hand *h, const hand *ref, const hp_view *views, const pose_ref *pr,
                         int check, int npx) {
    hp_renderer *r = hp_renderer_new();
    rt_tri *tris = NULL;
    size_t cap = 0;
    char err[512];
    int rc = !r || !(h->err = malloc(check * sizeof *h->err));
    for (int k = 0; !rc && k < check; k++) {
        const hp_component *cs[HP_NPARTS];
        scene_of(h, &pr[k], cs);
        hp_scene sc = {cs, HP_NPARTS, HP_NPARTS, NULL, NULL};
        hp_result res;
        rc = hp_render(r, &sc, 0, &res, err, sizeof err);
        if (rc) {
            fprintf(stderr, "bench_tess: view %d: %s\n", pr[k].view, err);
            break;
        }
        rt_zcmp c = compare(&ref->hm, &views[pr[k].view], &pr[k], &res, npx, &tris, &cap);
        h->err[k] = 1 - c.fraction;
        h->interior += c.interior > 0;
    }
    free(tris);
    hp_renderer_free(r);
    return rc;
}

/* Valid for every hand, and every hand has the pose's entries (a coarse hand may miss one). */
static int usable_everywhere(const hand *hands, int nh, const pose_ref *p) {
    for (int i = 0; i < nh; i++) {
        if (hp_collide_combination_ok(&hands[i].col, p->set, NULL, 0) != 1) return 0;
        for (int q = 0; q < HP_NPARTS; q++)
            if (!hands[i].ev[p->view].entry[q][p->set[q]]) return 0;
    }
    return 1;
}

static void report(const hand *h, const hand *base, int poses, int check) {
    double *t = malloc(h->nt * sizeof *t), *e = malloc(check * sizeof *e);
    memcpy(t, h->t, h->nt * sizeof *t);
    memcpy(e, h->err, check * sizeof *e);
    qsort(t, h->nt, sizeof *t, bench_cmp_double);
    qsort(e, check, sizeof *e, bench_cmp_double);
    double *tb = malloc(base->nt * sizeof *tb);
    memcpy(tb, base->t, base->nt * sizeof *tb);
    qsort(tb, base->nt, sizeof *tb, bench_cmp_double);
    double mean = 0;
    for (int k = 0; k < check; k++) mean += e[k] / check;
    printf("%2u,%2u,%u,%2u,%2u  %7d  %6.0f  %7.1f  %5.3f  %8.3f%%  %8.3f%%  %6.1f%%\n",
           h->tess.rings_per_phalanx, h->tess.ring_points, h->tess.cap_rings, h->tess.palm_rings,
           h->tess.palm_points, h->missing, h->segs / poses, t[h->nt / 2],
           t[h->nt / 2] / tb[base->nt / 2], 100 * mean, 100 * e[(int)(0.95 * (check - 1))],
           100.0 * h->interior / check);
    free(t);
    free(e);
    free(tb);
}

int main(int argc, char **argv) {
    static hand hands[MAX_HANDS];
    int nh = 1, poses = 10000, check = 300, npx = 512;
    hp_hand_tess_default(&hands[0].tess);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--poses") && i + 1 < argc)
            poses = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--check") && i + 1 < argc)
            check = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--pixels") && i + 1 < argc)
            npx = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--tess") && i + 1 < argc && nh < MAX_HANDS &&
                 !parse_tess(argv[i + 1], &hands[nh].tess))
            nh++, i++;
        else {
            fprintf(stderr,
                    "usage: bench_tess [--poses N] [--check K] [--pixels P] "
                    "[--tess R,P,C,PR,PP]... (at most %d)\n",
                    MAX_HANDS - 1);
            return 2;
        }
    }
    if (poses < 1 || check < 1 || check > poses || npx < 16 || npx > 4096) {
        fprintf(stderr, "bench_tess: need 1 <= check <= poses and 16 <= pixels <= 4096\n");
        return 2;
    }
    char err[512];
    hp_view views[130];
    if (hp_views_generate(130, views, NULL)) return 1;
    for (int i = 0; i < nh; i++) {
        double a = bench_now_us();
        if (hand_build(&hands[i], views, err, sizeof err)) {
            fprintf(stderr, "bench_tess: hand %d: %s\n", i, err);
            return 1;
        }
        hands[i].t = malloc(poses * sizeof *hands[i].t);
        fprintf(stderr, "hand %d built in %.1f s\n", i, (bench_now_us() - a) / 1e6);
    }
    pose_ref *pr = malloc(poses * sizeof *pr);
    for (int k = 0; k < poses; k++) {
        do {
            for (int p = 1; p < HP_NPARTS; p++)
                pr[k].set[p] = (int)bench_rand(&rng, (uint32_t)hp_hand_nsettings(p));
            pr[k].set[HP_PART_PALM] = 0;
            pr[k].view = (int)bench_rand(&rng, 130);
        } while (!usable_everywhere(hands, nh, &pr[k]));
    }
    hp_renderer *r = hp_renderer_new();
    int rc = !r;
    for (int from = 0; !rc && from < poses; from += BLOCK) {
        int to = from + BLOCK < poses ? from + BLOCK : poses;
        for (int j = 0; !rc && j < nh; j++) /* a different hand leads each block */
            rc = time_block(&hands[(j + from / BLOCK) % nh], r, pr, from, to);
    }
    for (int i = 0; !rc && i < nh; i++)
        rc = measure_error(&hands[i], &hands[0], views, pr, check, npx);
    if (!rc) {
        printf("# bench_tess: %d poses timed, %d checked at %d px against the default hand\n",
               poses, check, npx);
        printf("tessellation    missing  segs   median  ratio  err mean   err p95  off-boundary\n");
        for (int i = 0; i < nh; i++) report(&hands[i], &hands[0], poses, check);
    }
    hp_renderer_free(r);
    free(pr);
    for (int i = 0; i < nh; i++) hand_free(&hands[i]);
    return rc;
}
