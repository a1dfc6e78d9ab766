/*
 * serve_estimate.h - the service's query routes: POST /estimate (an image to a pose, the JSON of
 * hp_estimate_image.h) and GET /sample (a synthetic glove photograph with its ground truth).
 *
 * POST /estimate takes the image as the raw body (image/png, image/jpeg) or as the form field
 * `image` of a multipart/form-data body; query parameters k (1..16, default 5), budget (renders,
 * 1..the service's maximum, at most HP_SERVE_MAX_BUDGET; default the service's), strategy
 * (vptree | greedy). GET /sample?seed=N[&size=S]
 * [&format=png|jpeg|json] answers the picture with its truth JSON in the X-Handpose-Truth header,
 * or with format=json {"truth": {...}, "image": "data:image/png;base64,..."}.
 *
 * Ownership: hp_serve_estimate_new opens an estimator from the store (borrowed during the call
 * only); the object owns it (hp_serve_estimate_free, NULL-safe) and must outlive the server.
 * Errors: NULL with a message; handlers answer JSON errors.
 */
#ifndef HP_SERVE_ESTIMATE_H
#define HP_SERVE_ESTIMATE_H

#include <stddef.h>
#include <stdint.h>

#include "http.h"
#include "store.h"

/* The largest render budget a service may allow a query (--max-budget), and the cap it has
 * unless told: about 1.5 s of a worker thread, where the largest holds one for 15 s or more. */
#define HP_SERVE_MAX_BUDGET 200000
#define HP_SERVE_DEFAULT_MAX_BUDGET 20000

typedef struct hp_serve_estimate hp_serve_estimate;

/* budget: the default per query (0: HP_ESTIMATE_DEFAULT_BUDGET); max_budget: the most a query
 * may ask for (0: HP_SERVE_MAX_BUDGET). A budget above max_budget is refused (NULL with a
 * message), not lowered: `handpose serve` lowers its default itself. */
hp_serve_estimate *hp_serve_estimate_new(store *st, size_t vp_cache, uint32_t budget,
                                         uint32_t max_budget, hp_metrics *metrics, char *err,
                                         size_t errlen);
void hp_serve_estimate_free(hp_serve_estimate *se);

/* Writes the routes (at most 2) into out; returns how many. */
size_t hp_serve_estimate_routes(hp_serve_estimate *se, hp_http_route *out);

#endif
