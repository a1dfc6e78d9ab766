/*
 * bench_decode.c - what decoding a large JPEG upload at reduced scale costs and changes, against
 * the full decode it replaced, in the same run.
 *
 * Each photo is a synthetic glove picture (hp_synth_random, 2048 x 2048, clutter and noise),
 * resized to every size asked for and encoded as a baseline JPEG at quality 90. Per size, the
 * two paths to the estimator's work image (hp_estimate_work_size) alternate on the same bytes,
 * each going first in every other run: the full decode then an area shrink (the baseline), and
 * hp_vision_decode_scaled then the same shrink. It prints both medians, the median of the
 * per-photo ratios, the share of hand pixels whose segmentation label differs between the two
 * work images and, with --db, how many estimates (view and settings) are the same.
 *
 * usage: bench_decode [--photos N] [--runs R] [--sizes 2048,4096,6000] [--db hand.db]
 */
#define _GNU_SOURCE /* M_PI */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "hp_estimate_image.h"
#include "hp_hand.h"
#include "hp_synth_image.h"
#include "hp_vision.h"
#include "store.h"

#define MAX_SIZES 8

typedef struct path_out {
    hp_vision_image *work;
    hp_vision_segmentation *seg;
} path_out;

static hp_vision_rgb glove[HP_NPARTS];

static void glove_colours(void) {
    for (int p = 0; p < HP_NPARTS; p++) {
        unsigned v = (unsigned)strtoul(hp_hand_part_color(p) + 1, NULL, 16);
        glove[p] = (hp_vision_rgb){(uint8_t)(v >> 16), (uint8_t)(v >> 8), (uint8_t)v};
    }
}

/* One path from the JPEG bytes to the work image; its time in microseconds, or -1. */
static double to_work(const void *jpg, size_t n, int scaled, hp_vision_image **work) {
    double t0 = bench_now_us();
    hp_vision_image *img = NULL;
    int rc = scaled ? hp_vision_decode_scaled(jpg, n, HP_ESTIMATE_MAX_PIXELS, HP_ESTIMATE_WORK_SIDE,
                                              &img)
                    : hp_vision_decode(jpg, n, HP_ESTIMATE_MAX_PIXELS, &img);
    if (rc) return -1;
    hp_vision_decode_plan plan;
    if (hp_vision_plan_decode(jpg, n, HP_ESTIMATE_WORK_SIDE, &plan)) {
        hp_vision_image_free(img);
        return -1;
    }
    int ww, wh;
    double sx, sy;
    hp_estimate_work_size(plan.width, plan.height, &ww, &wh, &sx, &sy);
    if (ww != img->width || wh != img->height) {
        rc = hp_vision_resize(img, ww, wh, work);
        hp_vision_image_free(img);
        if (rc) return -1;
    } else {
        *work = img;
    }
    return bench_now_us() - t0;
}

/* A photo of seed at size x size as JPEG bytes (malloc'd), its truth in *t. */
static void *make_photo(uint64_t seed, int size, hp_synth_truth *t, size_t *len) {
    char err[256];
    hp_synth_options o;
    hp_synth_options_default(&o);
    o.width = o.height = HP_SYNTH_MAX_SIZE;
    o.noise_sigma = 3;
    hp_vision_image *img = NULL, *big = NULL;
    void *jpg = NULL;
    if (hp_synth_random(seed, t, err, sizeof err) ||
        hp_synth_draw(t, &o, &img, NULL, err, sizeof err)) {
        fprintf(stderr, "bench_decode: photo %llu: %s\n", (unsigned long long)seed, err);
        return NULL;
    }
    if (size != img->width) {
        if (hp_vision_resize(img, size, size, &big)) goto done;
    }
    if (hp_vision_encode_jpeg(big ? big : img, 90, &jpg, len)) jpg = NULL;
done:
    hp_vision_image_free(img);
    hp_vision_image_free(big);
    return jpg;
}

/* Hand pixels (in either) whose labels differ, and hand pixels in either. */
static void label_diff(const hp_vision_segmentation *a, const hp_vision_segmentation *b,
                       uint64_t *diff, uint64_t *hand) {
    size_t n = (size_t)a->width * (size_t)a->height;
    *diff = *hand = 0;
    for (size_t i = 0; i < n; i++) {
        if (!a->labels[i] && !b->labels[i]) continue;
        ++*hand;
        *diff += a->labels[i] != b->labels[i];
    }
}

/* Degrees between the truth's direction and the estimate's view. */
static double view_error(const hp_synth_truth *t, const hp_estimate *est) {
    const hp_view *v = &hp_synth_views()[est->cand[0].pose.view];
    double c = 0;
    for (int k = 0; k < 3; k++) c += t->dir[k] * v->dir[k];
    return acos(c > 1 ? 1 : c < -1 ? -1 : c) * 180 / M_PI;
}

/* Fingers whose setting is the truth's nearest. */
static int settings_hit(const hp_synth_truth *t, const hp_estimate *est) {
    int n = 0;
    for (int f = 1; f < HP_NPARTS; f++) n += est->cand[0].pose.setting[f] == t->nearest[f];
    return n;
}

static int same_answer(const hp_estimate *a, const hp_estimate *b, double *droll) {
    const hp_pose *p = &a->cand[0].pose, *q = &b->cand[0].pose;
    double d = fabs(p->roll_deg - q->roll_deg);
    *droll = d > 180 ? 360 - d : d;
    if (p->view != q->view) return 0;
    for (int f = 1; f < HP_NPARTS; f++)
        if (p->setting[f] != q->setting[f]) return 0;
    return 1;
}

static int parse_sizes(const char *s, int *sizes) {
    int n = 0;
    for (const char *p = s; *p;) {
        char *end;
        long v = strtol(p, &end, 10);
        if (end == p || v < HP_ESTIMATE_WORK_SIDE || v > 7000 || n == MAX_SIZES) return -1;
        sizes[n++] = (int)v;
        if (*end == ',' && end[1])
            end++;
        else if (*end)
            return -1;
        p = end;
    }
    return n;
}

typedef struct size_stats {
    double *full, *scaled, *ratio; /* per (photo, run); per photo */
    uint32_t nt, np;
    uint64_t diff, hand;
    double worst_share, roll_sum;
    uint32_t answers, same;
    double view_err[2]; /* summed over answers: full, scaled */
    uint32_t hits[2];
    int scale;
} size_stats;

static double median(double *v, uint32_t n) {
    qsort(v, n, sizeof *v, bench_cmp_double);
    return n ? v[n / 2] : 0;
}

/* Times both paths on one photo's bytes and compares their work images. 0 or -1. */
static int bench_photo(const void *jpg, size_t len, const hp_synth_truth *t, int runs,
                       size_stats *st, hp_estimator *e, hp_renderer *r) {
    double best[2] = {INFINITY, INFINITY}, sum[2] = {0, 0};
    path_out out[2] = {{0}};
    for (int k = 0; k < runs; k++) {
        for (int j = 0; j < 2; j++) {
            int scaled = (k + j) & 1; /* each path first in every other run */
            hp_vision_image *work = NULL;
            double us = to_work(jpg, len, scaled, &work);
            if (us < 0) return -1;
            (scaled ? st->scaled : st->full)[st->nt] = us;
            sum[scaled] += us;
            if (us < best[scaled]) best[scaled] = us;
            if (!out[scaled].work)
                out[scaled].work = work;
            else
                hp_vision_image_free(work);
        }
        st->nt++;
    }
    st->ratio[st->np++] = sum[1] / sum[0];
    int rc = -1;
    for (int j = 0; j < 2; j++)
        if (hp_vision_segment(out[j].work, glove, HP_NPARTS, NULL, &out[j].seg)) goto done;
    uint64_t diff, hand;
    label_diff(out[0].seg, out[1].seg, &diff, &hand);
    st->diff += diff;
    st->hand += hand;
    if (hand && (double)diff / hand > st->worst_share) st->worst_share = (double)diff / hand;
    if (e && out[0].seg->found && out[1].seg->found) {
        hp_estimate_opts o;
        hp_estimate_opts_default(&o);
        hp_estimate est[2];
        char err[256];
        for (int j = 0; j < 2; j++)
            if (hp_estimate_labels(e, r, out[j].seg->labels, out[j].seg->width, out[j].seg->height,
                                   &o, &est[j], err, sizeof err)) {
                fprintf(stderr, "bench_decode: estimate: %s\n", err);
                goto done;
            }
        double droll;
        st->same += same_answer(&est[0], &est[1], &droll);
        st->roll_sum += droll;
        st->answers++;
        for (int j = 0; j < 2; j++) {
            st->view_err[j] += view_error(t, &est[j]);
            st->hits[j] += settings_hit(t, &est[j]);
        }
    }
    rc = 0;
done:
    for (int j = 0; j < 2; j++) {
        hp_vision_segmentation_free(out[j].seg);
        hp_vision_image_free(out[j].work);
    }
    return rc;
}

static void report(int size, size_stats *st) {
    double mf = median(st->full, st->nt), ms = median(st->scaled, st->nt);
    printf("%5d x %-5d 1/%d  full %8.1f ms  scaled %7.1f ms  ratio %.3f (per photo %.3f)  "
           "labels differ %.3f%% (worst photo %.3f%%)",
           size, size, st->scale, mf / 1e3, ms / 1e3, ms / mf, median(st->ratio, st->np),
           st->hand ? 100.0 * st->diff / st->hand : 0, 100 * st->worst_share);
    if (st->answers)
        printf("\n    same estimate %u of %u, roll %.2f deg apart on average; view error full %.2f "
               "scaled %.2f deg; settings nearest the truth full %u scaled %u of %u",
               st->same, st->answers, st->roll_sum / st->answers, st->view_err[0] / st->answers,
               st->view_err[1] / st->answers, st->hits[0], st->hits[1], 5 * st->answers);
    printf("\n");
}

int main(int argc, char **argv) {
    int photos = 12, runs = 5, sizes[MAX_SIZES] = {2048, 4096, 6000}, nsizes = 3;
    const char *db = NULL;
    for (int i = 1; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(argv[i], "--photos") && v)
            photos = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--runs") && v)
            runs = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--sizes") && v)
            nsizes = parse_sizes(argv[++i], sizes);
        else if (!strcmp(argv[i], "--db") && v)
            db = argv[++i];
        else
            nsizes = -1;
        if (nsizes < 0 || photos < 1 || photos > 1000 || runs < 1 || runs > 100) {
            fprintf(stderr, "usage: bench_decode [--photos N] [--runs R] [--sizes 2048,4096,6000] "
                            "[--db hand.db]\n");
            return 2;
        }
    }
    glove_colours();
    char err[512];
    store *st = NULL;
    hp_estimator *e = NULL;
    hp_renderer *r = NULL;
    if (db && (!(st = store_open(db, err, sizeof err)) ||
               hp_estimator_open(st, HP_ESTIMATE_DEFAULT_CACHE, &e, err, sizeof err) ||
               !(r = hp_renderer_new()))) {
        fprintf(stderr, "bench_decode: %s\n", db);
        return 1;
    }
    printf("# bench_decode: %d photos, %d runs of each path per photo and size (JPEG q90)\n",
           photos, runs);
    int rc = 0;
    for (int s = 0; s < nsizes && !rc; s++) {
        size_stats ss = {0};
        ss.full = malloc(sizeof(double) * photos * runs);
        ss.scaled = malloc(sizeof(double) * photos * runs);
        ss.ratio = malloc(sizeof(double) * photos);
        for (int p = 0; p < photos && !rc && ss.full && ss.scaled && ss.ratio; p++) {
            size_t len = 0;
            hp_synth_truth t;
            void *jpg = make_photo(1000 + p, sizes[s], &t, &len);
            hp_vision_decode_plan plan = {0};
            if (!jpg || hp_vision_plan_decode(jpg, len, HP_ESTIMATE_WORK_SIDE, &plan) ||
                bench_photo(jpg, len, &t, runs, &ss, e, r))
                rc = 1;
            ss.scale = plan.scale;
            free(jpg);
        }
        if (!ss.full || !ss.scaled || !ss.ratio) rc = 1;
        if (!rc) report(sizes[s], &ss);
        free(ss.full);
        free(ss.scaled);
        free(ss.ratio);
    }
    if (rc) fprintf(stderr, "bench_decode: a photo failed to draw, decode or segment\n");
    hp_renderer_free(r);
    hp_estimator_free(e);
    store_close(st);
    fflush(stdout);
    return rc;
}
