/*
 * hp_estimate.h - from a query's part labels to ranked poses: the estimator holds everything a
 * query renders from (valid poses, decoded components, the vantage-point tree when the
 * database has one, the view directions) and answers queries from any number of threads.
 *
 * A query computes the coarse feature of its labels and searches with the chosen strategy for
 * the `pool` nearest poses by the coarse metric. Each is rendered again and painted into the
 * query's own pixels, placed by the two frames (centroid, scale, roll), and candidates rank by
 * the pixels whose labels differ (ties: coarse distance, then id). A refinement then walks from
 * the best candidate through the nearest views and single-finger changes while the pixels
 * improve: the coarse grid ties neighbouring finger settings that the image still separates.
 * The reported distance is the share of differing pixels among those either side labels, in
 * [0, 1].
 * Each candidate's roll is the angle turning its canonical frame onto the query's.
 *
 * Ownership: hp_estimator_open borrows the store only while it runs; the estimator owns the
 * rest (hp_estimator_free, NULL-safe). Queries bring their own renderer.
 * Errors: 0 or a negative STORE_E* code with a message in (err, errlen). A query without a
 * hand (no labelled pixel) is STORE_EINVAL with "no hand".
 */
#ifndef HP_ESTIMATE_H
#define HP_ESTIMATE_H

#include "hp_greedy.h"
#include "hp_poseset.h"
#include "hp_vptree.h"

#define HP_ESTIMATE_RERANK 16
#define HP_ESTIMATE_DEFAULT_BUDGET 300
#define HP_ESTIMATE_DEFAULT_CACHE 4096
#define HP_ESTIMATE_DEFAULT_REFINE 120
#define HP_ESTIMATE_NEAR_VIEWS 6 /* views the refinement tries around the best one's */

typedef enum hp_strategy {
    HP_STRATEGY_VPTREE = 0,
    HP_STRATEGY_GREEDY = 1,
} hp_strategy;

/* "vptree" / "greedy"; -1 for any other name. */
int hp_strategy_parse(const char *name);
const char *hp_strategy_name(int strategy);

typedef struct hp_estimator hp_estimator;

/* cache_entries: vantage features kept in memory (0 = none). A database without an index
 * opens too; then only the greedy strategy answers. */
int hp_estimator_open(store *st, size_t cache_entries, hp_estimator **out, char *err,
                      size_t errlen);
void hp_estimator_free(hp_estimator *e);
const hp_complib *hp_estimator_lib(const hp_estimator *e);
const hp_poseset *hp_estimator_poses(const hp_estimator *e);
const hp_vptree *hp_estimator_tree(const hp_estimator *e); /* NULL without an index */
/* The view's direction toward the viewer (3 doubles), or NULL when out of range. */
const double *hp_estimator_direction(const hp_estimator *e, int view);
/* The view's up vector (its image's y axis before roll; 3 doubles), or NULL when out of range. */
const double *hp_estimator_up(const hp_estimator *e, int view);

typedef struct hp_estimate_opts {
    int strategy;    /* hp_strategy */
    int k;           /* candidates reported, 1 .. HP_ESTIMATE_RERANK */
    uint32_t budget; /* most renders for the search (0 = unlimited: exact for the tree) */
    int pool;        /* coarse nearest re-ranked, k .. HP_ESTIMATE_RERANK (0 = the most); a
                      * smaller pool makes an exact search far cheaper, its radius shrinks sooner */
    int refine;      /* most renders of the refinement (0 = the default, -1 = none) */
} hp_estimate_opts;

void hp_estimate_opts_default(hp_estimate_opts *o);

typedef struct hp_candidate {
    hp_pose pose; /* roll included, in [0, 360) */
    uint32_t id;
    uint32_t coarse;        /* coarse cells differing */
    uint32_t fine;          /* query pixels differing (near the hand) */
    double distance;        /* fine / pixels labelled in the query or the candidate */
    hp_feature_frame frame; /* its render at roll 0, millimetres */
} hp_candidate;

typedef struct hp_estimate {
    hp_candidate cand[HP_ESTIMATE_RERANK];
    int ncand;
    uint32_t renders;        /* search renders plus the re-ranking's and the refinement's */
    uint32_t refine_renders; /* of which the refinement's */
    hp_search_stats search;
    hp_feature_frame query;
} hp_estimate;

int hp_estimate_labels(const hp_estimator *e, hp_renderer *r, const uint8_t *labels, int width,
                       int height, const hp_estimate_opts *o, hp_estimate *out, char *err,
                       size_t errlen);

#endif
