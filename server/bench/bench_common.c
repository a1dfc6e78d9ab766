/* bench_common.c - clocks, quantiles, query sets and one configuration's run (hp_bench.h). */
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hp_bench.h"
#include "hp_ongrid.h"
#include "hp_polyfill.h"
#include "hp_preprocess.h"
#include "hp_synth_image.h"
#include "hp_vision.h"

static int fail(char *err, size_t errlen, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "%s", msg);
    return -1;
}

double hpb_now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double hpb_quantile(double *v, size_t n, double q) {
    if (!n) return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    size_t i = (size_t)floor(q * (double)(n - 1) + 0.5);
    return v[i < n ? i : n - 1];
}

long hpb_rss_kb(void) {
    malloc_trim(0); /* freed heap memory would otherwise hide the growth being measured */
    FILE *f = fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    long kb = 0;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "VmRSS:", 6)) kb = strtol(line + 6, NULL, 10);
    fclose(f);
    return kb;
}

uint64_t hpb_rand(uint64_t *s) {
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

int hpb_parse_list(const char *s, uint32_t *out, int max) {
    int n = 0;
    while (*s) {
        char *end;
        if (*s < '0' || *s > '9' || n == max) return -1;
        unsigned long v = strtoul(s, &end, 10);
        if (v > 100000000ul || (*end && (*end != ',' || !end[1]))) return -1; /* "1,", "1x" */
        for (int k = 0; k < n; k++)
            if (out[k] == v) return -1; /* a repeat would measure one budget twice */
        out[n++] = (uint32_t)v;
        s = *end ? end + 1 : end;
    }
    return n ? n : -1;
}

double hpb_angle_deg(const double *a, const double *b) {
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double na = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    double nb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    double c = d / (na * nb);
    return acos(c > 1 ? 1 : c < -1 ? -1 : c) * 180 / M_PI;
}

static double roll_diff(double a, double b) {
    double d = fmod(fabs(a - b), 360);
    return d > 180 ? 360 - d : d;
}

int hpb_run_ongrid(const hp_estimator *e, int nq, int pool, uint64_t seed, double time_limit,
                   hpb_ongrid *out, char *err, size_t errlen) {
    enum { SIDE = HPB_QUERY_SIDE, FINE = HP_FEATURE_FINE_SIDE * HP_FEATURE_FINE_SIDE };
    const hp_vptree *t = hp_estimator_tree(e);
    const hp_complib *lib = hp_estimator_lib(e);
    memset(out, 0, sizeof *out);
    if (!t) return fail(err, errlen, "on-grid queries need a database with a vantage-point tree");
    hp_renderer *r = hp_renderer_new();
    uint8_t *lab = malloc(SIDE * SIDE), *ga = malloc(FINE), *gb = malloc(FINE);
    double *ms = malloc((size_t)(nq > 0 ? nq : 1) * sizeof *ms);
    double *rn = malloc((size_t)(nq > 0 ? nq : 1) * sizeof *rn);
    double *io = malloc((size_t)(nq > 0 ? nq : 1) * sizeof *io);
    uint8_t *scratch = malloc(SIDE * SIDE);
    int rc = -1;
    if (!r || !lab || !ga || !gb || !ms || !rn || !io || !scratch) {
        fail(err, errlen, "out of memory");
        goto done;
    }
    double start = hpb_now();
    uint64_t s = seed;
    for (int q = 0; q < nq; q++) {
        if (time_limit > 0 && hpb_now() - start > time_limit) {
            out->cut_short = 1;
            break;
        }
        uint32_t id = hp_vptree_id(t, (uint32_t)(hpb_rand(&s) % hp_vptree_size(t)));
        double roll = (double)(hpb_rand(&s) % 3600) / 10;
        if (hp_ongrid_query(lib, r, id, roll, SIDE, lab)) {
            fail(err, errlen, "on-grid query: render failed");
            goto done;
        }
        hp_estimate_opts o = {HP_STRATEGY_VPTREE, 1, 0, pool, 0};
        hp_estimate est;
        double t0 = hpb_now();
        if (hp_estimate_labels(e, r, lab, SIDE, SIDE, &o, &est, err, errlen)) goto done;
        ms[out->n] = (hpb_now() - t0) * 1e3;
        rn[out->n] = est.renders;
        io[out->n] = hpb_iou(lib, r, &est.cand[0], &est.query, lab, SIDE, SIDE, scratch);
        uint32_t got = est.cand[0].id;
        if (got == id) {
            out->same++;
        } else {
            if (hp_ongrid_fine(lib, r, id, ga) || hp_ongrid_fine(lib, r, got, gb)) {
                fail(err, errlen, "on-grid query: fine grid failed");
                goto done;
            }
            out->identical += !hp_feature_grid_distance(ga, gb, HP_FEATURE_FINE_SIDE);
        }
        out->roll_ok += roll_diff(est.cand[0].pose.roll_deg, roll) < 3;
        out->n++;
    }
    out->rate = out->n ? (double)(out->same + out->identical) / out->n : NAN;
    out->ms_p99 = hpb_quantile(ms, (size_t)out->n, 0.99);
    out->ms_med = hpb_quantile(ms, (size_t)out->n, 0.5);
    out->renders_med = hpb_quantile(rn, (size_t)out->n, 0.5);
    out->iou_med = hpb_quantile(io, (size_t)out->n, 0.5);
    rc = 0;
done:
    free(lab), free(ga), free(gb), free(ms), free(rn), free(io), free(scratch);
    hp_renderer_free(r);
    return rc;
}

/* ---- off-grid photos ---- */

static int make_one(uint64_t seed, hpb_query *q, const hp_vision_rgb *colours, char *err,
                    size_t errlen) {
    hp_synth_options o;
    hp_synth_options_default(&o);
    o.width = o.height = HPB_QUERY_SIDE;
    o.blur_sigma = 0.7;
    o.noise_sigma = 3;
    hp_vision_image *img = NULL;
    hp_vision_segmentation *seg = NULL;
    if (hp_synth_draw(&q->truth, &o, &img, &q->truth_labels, err, errlen)) return -1;
    double t0 = hpb_now();
    int rc = hp_vision_segment(img, colours, HP_NPARTS, NULL, &seg);
    q->segment_ms = (hpb_now() - t0) * 1e3;
    hp_vision_image_free(img);
    if (rc) {
        snprintf(err, errlen, "seed %llu: segmentation: %s", (unsigned long long)seed,
                 hp_vision_strerror(rc));
        return -1;
    }
    if (seg->found) {
        q->labels = seg->labels; /* taken over */
        seg->labels = NULL;
    }
    hp_vision_segmentation_free(seg);
    return 0;
}

static int nearest_view(const hp_view *views, int nviews, const double *dir) {
    int best = 0;
    for (int v = 1; v < nviews; v++)
        if (hpb_angle_deg(views[v].dir, dir) < hpb_angle_deg(views[best].dir, dir)) best = v;
    return best;
}

int hpb_queries_make(int n, uint64_t seed, const hp_view *views, int nviews, int max_view,
                     hpb_queryset *out, char *err, size_t errlen) {
    hp_vision_rgb colours[HP_NPARTS];
    for (int p = 0; p < HP_NPARTS; p++) {
        unsigned v = (unsigned)strtoul(hp_hand_part_color(p) + 1, NULL, 16);
        colours[p] = (hp_vision_rgb){(uint8_t)(v >> 16), (uint8_t)(v >> 8), (uint8_t)v};
    }
    out->n = 0;
    if (!(out->q = calloc((size_t)(n > 0 ? n : 1), sizeof *out->q)))
        return fail(err, errlen, "out of memory");
    for (uint64_t s = seed; out->n < n; s++) {
        hpb_query *q = &out->q[out->n];
        if (hp_synth_random(s, &q->truth, err, errlen)) return -1;
        if (max_view > 0 && nearest_view(views, nviews, q->truth.dir) >= max_view) continue;
        if (make_one(s, q, colours, err, errlen)) return -1;
        out->n++;
    }
    return 0;
}

void hpb_queries_free(hpb_queryset *qs) {
    if (!qs || !qs->q) return;
    for (int i = 0; i < qs->n; i++) free(qs->q[i].labels), free(qs->q[i].truth_labels);
    free(qs->q);
    qs->q = NULL, qs->n = 0;
}

double hpb_iou(const hp_complib *lib, hp_renderer *r, const hp_candidate *c,
               const hp_feature_frame *qf, const uint8_t *truth, int w, int h, uint8_t *scratch) {
    hp_result res;
    char err[256];
    if (hp_complib_render(lib, r, &c->pose, (1u << HP_NPARTS) - 1, &res, err, sizeof err))
        return NAN;
    hp_polyfill_map m = hp_polyfill_place(qf, &c->frame, c->pose.roll_deg, w / 2.0, h / 2.0);
    memset(scratch, 0, (size_t)w * (size_t)h);
    if (hp_polyfill_result(&res, 1 / HP_MODEL_SCALE, &m, scratch, w, h)) return NAN;
    uint64_t inter = 0, uni = 0;
    for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
        int x = scratch[i] != 0, y = truth[i] != 0;
        inter += x & y, uni += x | y;
    }
    return uni ? (double)inter / (double)uni : NAN;
}

int hpb_run_offgrid(const hp_estimator *e, const hpb_queryset *qs, int strategy, uint32_t budget,
                    double time_limit, hpb_row *out, char *err, size_t errlen) {
    enum { SIDE = HPB_QUERY_SIDE };
    memset(out, 0, sizeof *out);
    out->strategy = strategy, out->budget = budget;
    size_t n = (size_t)(qs->n > 0 ? qs->n : 1);
    double *v = malloc(n * sizeof *v), *ro = malloc(n * sizeof *ro), *io = malloc(n * sizeof *io);
    double *ms = malloc(n * sizeof *ms), *sm = malloc(n * sizeof *sm), *rn = malloc(n * sizeof *rn);
    uint8_t *scratch = malloc(SIDE * SIDE);
    hp_renderer *r = hp_renderer_new();
    int rc = -1, right[5] = {0}, all5 = 0, exact = 0;
    if (!v || !ro || !io || !ms || !sm || !rn || !scratch || !r) {
        fail(err, errlen, "out of memory");
        goto done;
    }
    double start = hpb_now();
    int m = 0;
    for (int i = 0; i < qs->n; i++) {
        if (time_limit > 0 && hpb_now() - start > time_limit) {
            out->cut_short = 1;
            break;
        }
        const hpb_query *q = &qs->q[i];
        if (!q->labels) {
            out->nohand++;
            continue;
        }
        /* the exact point: the exact coarse nearest, then the refinement (a pool of 16 costs
         * seconds per photo in an exact search) */
        hp_estimate_opts o = {strategy, 1, budget, budget ? 0 : 1, 0};
        hp_estimate est;
        double t0 = hpb_now();
        int erc = hp_estimate_labels(e, r, q->labels, SIDE, SIDE, &o, &est, err, errlen);
        double dt = (hpb_now() - t0) * 1e3;
        if (erc == STORE_EINVAL) {
            out->nohand++;
            continue;
        }
        if (erc) goto done;
        const hp_candidate *c = &est.cand[0];
        const double *dir = hp_estimator_direction(e, c->pose.view);
        const double *up = hp_estimator_up(e, c->pose.view);
        v[m] = dir ? hpb_angle_deg(dir, q->truth.dir) : NAN;
        /* the truth's roll is of its own frame: compared in the estimated view's, which differs
         * by up to 180 degrees near the poles (a median 1.8 degrees over the benchmark's seeds) */
        ro[m] = dir && up ? roll_diff(c->pose.roll_deg, hp_synth_roll_in_view(&q->truth, dir, up))
                          : NAN;
        io[m] =
            hpb_iou(hp_estimator_lib(e), r, c, &est.query, q->truth_labels, SIDE, SIDE, scratch);
        ms[m] = q->segment_ms + dt;
        sm[m] = dt;
        rn[m] = est.renders;
        int ok5 = 1;
        for (int f = 1; f < HP_NPARTS; f++) {
            int ok = c->pose.setting[f] == q->truth.nearest[f];
            right[f - 1] += ok;
            ok5 &= ok;
        }
        all5 += ok5;
        exact += est.search.exact;
        m++;
    }
    out->n = m;
    for (int f = 0; f < 5; f++) out->finger[f] = m ? (double)right[f] / m : NAN;
    out->all5 = m ? (double)all5 / m : NAN;
    out->exact_share = m ? (double)exact / m : NAN;
    out->view_p90 = hpb_quantile(v, (size_t)m, 0.9);
    out->view_med = hpb_quantile(v, (size_t)m, 0.5);
    out->roll_med = hpb_quantile(ro, (size_t)m, 0.5);
    out->iou_med = hpb_quantile(io, (size_t)m, 0.5);
    out->ms_p99 = hpb_quantile(ms, (size_t)m, 0.99);
    out->ms_med = hpb_quantile(ms, (size_t)m, 0.5);
    out->search_ms_med = hpb_quantile(sm, (size_t)m, 0.5);
    out->renders_p99 = hpb_quantile(rn, (size_t)m, 0.99);
    out->renders_med = hpb_quantile(rn, (size_t)m, 0.5);
    rc = 0;
done:
    free(v), free(ro), free(io), free(ms), free(sm), free(rn), free(scratch);
    hp_renderer_free(r);
    return rc;
}
