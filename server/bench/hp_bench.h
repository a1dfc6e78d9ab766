/*
 * hp_bench.h - `handpose bench estimate` (pose error against query time, issue 5) and
 * `handpose bench report` (the error-against-run-time report, issue 7), and what their modules
 * share: clocks and quantiles, on-grid and off-grid query sets, and the measurement of one
 * (strategy, budget) configuration.
 *
 * On-grid query: a database pose rendered exactly, turned by a random roll and painted into a
 * 320 x 320 label image (the hand spanning about 60% of it). Off-grid query: a synthetic photo
 * (hp_synth_random, fixed seeds, 320 px, clutter, blur 0.7, noise 3) segmented by the vision
 * layer like an upload; its drawn labels are the true silhouette.
 *
 * Errors of an off-grid answer: view error = angle between the answer view's direction and the
 * true direction; roll error = the smaller angle between the answer's roll and the true one;
 * a finger is right when the answer's setting is the truth's nearest setting; silhouette IoU =
 * the answer rendered, turned by its roll and placed by its frame (centroid and radius of
 * gyration onto the query's, the overlay of POST /estimate) onto the query's pixels, against
 * the drawn silhouette (hand pixels, labels ignored). Query time = segmentation + estimate
 * (search and fine re-ranking); decoding is not included (the photo is drawn in memory).
 *
 * Ownership: query sets own their images (hpb_queries_free, NULL-safe).
 * Errors: 0 or -1 with a message in (err, errlen); the commands return exit codes (cli.h).
 */
#ifndef HP_BENCH_H
#define HP_BENCH_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "hp_estimate.h"
#include "hp_synth.h"
#include "hp_views.h"

int hp_bench_estimate_main(int argc, char **argv);
int hp_bench_report_main(int argc, char **argv);

double hpb_now(void);                               /* seconds, monotonic */
double hpb_quantile(double *v, size_t n, double q); /* sorts v; NAN when n == 0 */
long hpb_rss_kb(void);                              /* resident set, kB (0 if unknown) */
uint64_t hpb_rand(uint64_t *s);                     /* splitmix64 */
/* "100,300" -> count; -1 for an empty item, a repeat, more than max or a number over 10^8 */
int hpb_parse_list(const char *s, uint32_t *out, int max);

#define HPB_QUERY_SIDE 320

typedef struct hpb_ongrid {
    int n, same, identical, roll_ok; /* roll_ok: within 3 degrees */
    double rate;                     /* (same + identical) / n */
    double ms_med, ms_p99, renders_med;
    double iou_med; /* the answer placed by its overlay on the query itself: checks placement */
    int cut_short;  /* 1 when the time limit stopped the run early */
} hpb_ongrid;

/* nq exact-search (budget 0, vptree) on-grid queries, the pool coarse nearest of each re-ranked
 * (1 .. HP_ESTIMATE_RERANK); stops early after time_limit seconds (0 = none). */
int hpb_run_ongrid(const hp_estimator *e, int nq, int pool, uint64_t seed, double time_limit,
                   hpb_ongrid *out, char *err, size_t errlen);

typedef struct hpb_query {
    hp_synth_truth truth;
    uint8_t *labels; /* segmented, HPB_QUERY_SIDE^2; NULL when no hand was found */
    uint8_t *truth_labels;
    double segment_ms;
} hpb_query;

typedef struct hpb_queryset {
    hpb_query *q;
    int n;
} hpb_queryset;

/* n photos from seeds seed, seed + 1, ...; max_view > 0 keeps only those whose nearest of the
 * nviews database views is below max_view (queries for an index over the first views). */
int hpb_queries_make(int n, uint64_t seed, const hp_view *views, int nviews, int max_view,
                     hpb_queryset *out, char *err, size_t errlen);
void hpb_queries_free(hpb_queryset *qs);

typedef struct hpb_row {
    int strategy;
    uint32_t budget;
    int n, nohand;
    double view_med, view_p90, roll_med, finger[5], all5, iou_med;
    double ms_med, ms_p99, search_ms_med, renders_med, renders_p99, exact_share;
    int cut_short;
} hpb_row;

/* Runs every query of qs with one configuration (k = 1); stops after time_limit (0 = none). */
int hpb_run_offgrid(const hp_estimator *e, const hpb_queryset *qs, int strategy, uint32_t budget,
                    double time_limit, hpb_row *out, char *err, size_t errlen);

/* Markdown tables of results (the estimate benchmark's and the report's). */
void hpb_print_ongrid(FILE *f, const hpb_ongrid *g, int wanted);
void hpb_print_rows(FILE *f, const hpb_row *rows, int n);

/* ---- section 1: the object-space renderer against z-buffer rasterisation (bench_raster.c) ---- */

#define HPB_RASTER_SIZES 7 /* 32, 64, ..., 2048 px square */

typedef struct hpb_raster {
    int nposes, nsizes, reps;
    double exact_us;                    /* median object-space render per pose */
    double coarse_us, fine_us, fill_us; /* exact polygons -> 32x32 feature, 96x96 grid, 320 px */
    int side[HPB_RASTER_SIZES];
    double zbuf_us[HPB_RASTER_SIZES];                            /* median per pose */
    double err_med[HPB_RASTER_SIZES], err_max[HPB_RASTER_SIZES]; /* wrongly labelled area share */
    double area_check; /* worst |coverage sum - polygon area| / area (exactness) */
} hpb_raster;

/* nposes random valid poses of lib's views, each timed reps times (medians). */
int hpb_run_raster(const hp_complib *lib, const hp_poseset *ps, int nposes, int nsizes, int reps,
                   uint64_t seed, hpb_raster *out, char *err, size_t errlen);

/* ---- section 3: a stored-feature baseline (bench_space.c) ---- */

typedef struct hpb_method {
    double ms_med, view_med, renders_med;
    int agree; /* queries whose nearest pose equals the stored brute force's (same distance) */
} hpb_method;

typedef struct hpb_stored {
    int views, nq;
    uint64_t nposes, feature_bytes, tree_bytes, full_poses, full_bytes;
    double render_s, tree_build_s;
    long rss_kb; /* resident growth while the features are held */
    hpb_method brute, tree, curves_exact, curves_budget;
    uint32_t budget;
} hpb_stored;

/* Every pose of views [0, views) of lib: features rendered and kept, a vantage-point tree built
 * over them; qs's queries (whose nearest view is below `views`) searched by brute force over the
 * stored features, by that tree with stored features, and by the same tree rendering (exact,
 * and with `budget`). The coarse nearest pose is compared (no re-ranking). full_poses: the
 * full pose set the size is extrapolated to. */
int hpb_run_stored(const hp_complib *lib, const hp_poseset *ps, int views, uint64_t full_poses,
                   const hpb_queryset *qs, uint32_t budget, hpb_stored *out, char *err,
                   size_t errlen);

/* ---- section 4: scaling (bench_space.c) ---- */

typedef struct hpb_scale {
    int views;
    uint32_t stride;
    uint64_t nposes, blob_bytes;
    double render_s, tree_s;                   /* build: rendering every feature, then the tree */
    double exact_ms, exact_renders, budget_ms; /* on-grid queries, medians */
} hpb_scale;

/* Builds a tree over views [0, views) and every stride-th combination, then times nq on-grid
 * queries (exact, and with budget). */
int hpb_run_scale(const hp_complib *lib, const hp_poseset *ps, int views, uint32_t stride, int nq,
                  uint32_t budget, hpb_scale *out, char *err, size_t errlen);
/* The same queries on an existing tree (no build: render_s and tree_s are NAN). */
int hpb_time_tree(const hp_vptree *t, const hp_complib *lib, int nq, uint32_t budget,
                  hpb_scale *out, char *err, size_t errlen);

typedef struct hpb_family {
    uint32_t curves, segments, crossings;
    int runs;
    double med_us, p99_us;
} hpb_family;

/* The renderer benchmark's scene family (tests/bench/scenegen.h), first n sizes (<= 10). */
int hpb_run_family(int n, int quick, hpb_family *rows, char *err, size_t errlen);

/* Angle in degrees between two unit vectors. */
double hpb_angle_deg(const double *a, const double *b);

/* The answer's silhouette IoU against truth labels (see above). */
double hpb_iou(const hp_complib *lib, hp_renderer *r, const hp_candidate *c,
               const hp_feature_frame *qf, const uint8_t *truth, int w, int h, uint8_t *scratch);

#endif
