/*
 * metrics.h - process metrics in Prometheus text exposition format (version 0.0.4): request
 * counts by route/method/status, latency histograms by route, and named counters and gauges the
 * application bumps ("renders_total", "cache_hits_total", ...). All calls are thread-safe (one
 * mutex; each call is a few hundred nanoseconds).
 *
 * Ownership: the caller owns the hp_metrics and frees it after the server that uses it. Names
 * and label values are copied.
 * Errors: calls return 0 or -1 (invalid metric name, a name already used with another type, or
 * out of memory); hp_metrics_render returns NULL on out of memory.
 */
#ifndef HP_METRICS_H
#define HP_METRICS_H

#include <stddef.h>
#include <stdint.h>

#include "http.h"

typedef struct hp_metrics hp_metrics;

hp_metrics *hp_metrics_new(void);
void hp_metrics_free(hp_metrics *m);

/* One answered request: route pattern ("unmatched" if none), method, status, seconds taken. */
void hp_metrics_observe_request(hp_metrics *m, const char *route, const char *method, int status,
                                double seconds);

/* Named counters and gauges; names match [a-zA-Z_:][a-zA-Z0-9_:]*. First use creates them. */
int hp_metrics_counter_add(hp_metrics *m, const char *name, uint64_t delta);
int hp_metrics_gauge_set(hp_metrics *m, const char *name, double value);
int hp_metrics_gauge_add(hp_metrics *m, const char *name, double delta);
/* Optional # HELP text for a named counter or gauge (creates it with value 0 if missing). */
int hp_metrics_describe(hp_metrics *m, const char *name, int is_gauge, const char *help);

/* Current value (0 if unknown): for tests and health checks. */
uint64_t hp_metrics_counter_get(hp_metrics *m, const char *name);
double hp_metrics_gauge_get(hp_metrics *m, const char *name);

/* The whole exposition as a malloc'd, NUL-terminated string; *len (if given) = its length. */
char *hp_metrics_render(hp_metrics *m, size_t *len);

/* Route handler for GET /metrics; user = the hp_metrics. */
int hp_metrics_handler(const hp_http_request *req, hp_http_response *resp, void *user);

#define HP_METRICS_CONTENT_TYPE "text/plain; version=0.0.4; charset=utf-8"

#endif
