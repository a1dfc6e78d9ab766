/*
 * metrics.c - see metrics.h. Series live in small arrays searched linearly under one mutex:
 * routes x methods x statuses stay in the tens, and a render copies nothing but text.
 */
#include "metrics.h"

#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Prometheus client defaults, extended down to 0.5 ms: most requests here are sub-ms. */
static const double BUCKETS[] = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                 0.1,    0.25,  0.5,    1,     2.5,  5,     10};
#define NBUCKETS (sizeof BUCKETS / sizeof BUCKETS[0])

typedef struct req_series {
    char *route, *method;
    int status;
    uint64_t count;
} req_series;

typedef struct hist_series {
    char *route;
    uint64_t buckets[NBUCKETS + 1]; /* per bucket, not cumulative; last = +Inf only */
    uint64_t count;
    double sum;
} hist_series;

typedef struct named {
    char *name, *help;
    int is_gauge;
    uint64_t counter;
    double gauge;
} named;

struct hp_metrics {
    pthread_mutex_t lock;
    req_series *reqs;
    size_t nreqs, capreqs;
    hist_series *hists;
    size_t nhists, caphists;
    named *named;
    size_t nnamed, capnamed;
};

hp_metrics *hp_metrics_new(void) {
    hp_metrics *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    pthread_mutex_init(&m->lock, NULL);
    return m;
}

void hp_metrics_free(hp_metrics *m) {
    if (!m) return;
    for (size_t i = 0; i < m->nreqs; i++) {
        free(m->reqs[i].route);
        free(m->reqs[i].method);
    }
    for (size_t i = 0; i < m->nhists; i++) free(m->hists[i].route);
    for (size_t i = 0; i < m->nnamed; i++) {
        free(m->named[i].name);
        free(m->named[i].help);
    }
    free(m->reqs);
    free(m->hists);
    free(m->named);
    pthread_mutex_destroy(&m->lock);
    free(m);
}

/* Grows *arr (of elem-size items) so one more fits. */
static int grow(void **arr, size_t *cap, size_t n, size_t elem) {
    if (n < *cap) return 0;
    size_t ncap = *cap ? *cap * 2 : 8;
    void *na = realloc(*arr, ncap * elem);
    if (!na) return -1;
    *arr = na;
    *cap = ncap;
    return 0;
}

/* Unknown methods become "OTHER" so a client cannot invent label values. */
static const char *norm_method(const char *m) {
    static const char *known[] = {"GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS"};
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
        if (m && strcmp(m, known[i]) == 0) return known[i];
    return "OTHER";
}

void hp_metrics_observe_request(hp_metrics *m, const char *route, const char *method, int status,
                                double seconds) {
    if (!m) return;
    if (!route) route = "unmatched";
    method = norm_method(method);
    if (!(seconds >= 0)) seconds = 0;
    pthread_mutex_lock(&m->lock);
    req_series *rs = NULL;
    for (size_t i = 0; i < m->nreqs; i++) {
        req_series *s = &m->reqs[i];
        if (s->status == status && strcmp(s->route, route) == 0 && strcmp(s->method, method) == 0) {
            rs = s;
            break;
        }
    }
    if (!rs && grow((void **)&m->reqs, &m->capreqs, m->nreqs, sizeof *m->reqs) == 0) {
        char *r = strdup(route), *me = strdup(method);
        if (r && me) {
            rs = &m->reqs[m->nreqs++];
            *rs = (req_series){.route = r, .method = me, .status = status};
        } else {
            free(r);
            free(me);
        }
    }
    if (rs) rs->count++;

    hist_series *hs = NULL;
    for (size_t i = 0; i < m->nhists; i++) {
        if (strcmp(m->hists[i].route, route) == 0) {
            hs = &m->hists[i];
            break;
        }
    }
    if (!hs && grow((void **)&m->hists, &m->caphists, m->nhists, sizeof *m->hists) == 0) {
        char *r = strdup(route);
        if (r) {
            hs = &m->hists[m->nhists++];
            memset(hs, 0, sizeof *hs);
            hs->route = r;
        }
    }
    if (hs) {
        size_t b = 0;
        while (b < NBUCKETS && seconds > BUCKETS[b]) b++;
        hs->buckets[b]++;
        hs->count++;
        hs->sum += seconds;
    }
    pthread_mutex_unlock(&m->lock);
}

static int name_ok(const char *n) {
    if (!n || !*n) return 0;
    for (const char *p = n; *p; p++) {
        int alpha = (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '_' || *p == ':';
        if (!alpha && !(p != n && *p >= '0' && *p <= '9')) return 0;
    }
    return 1;
}

/* Finds or creates a named metric; NULL on a bad name, a type clash or out of memory.
 * Called with the lock held. */
static named *get_named(hp_metrics *m, const char *name, int is_gauge) {
    for (size_t i = 0; i < m->nnamed; i++)
        if (strcmp(m->named[i].name, name) == 0)
            return m->named[i].is_gauge == is_gauge ? &m->named[i] : NULL;
    if (!name_ok(name) || grow((void **)&m->named, &m->capnamed, m->nnamed, sizeof *m->named))
        return NULL;
    char *n = strdup(name);
    if (!n) return NULL;
    named *e = &m->named[m->nnamed++];
    *e = (named){.name = n, .is_gauge = is_gauge};
    return e;
}

int hp_metrics_counter_add(hp_metrics *m, const char *name, uint64_t delta) {
    if (!m || !name) return -1;
    pthread_mutex_lock(&m->lock);
    named *e = get_named(m, name, 0);
    if (e) e->counter += delta;
    pthread_mutex_unlock(&m->lock);
    return e ? 0 : -1;
}

static int gauge_op(hp_metrics *m, const char *name, double v, int add) {
    if (!m || !name) return -1;
    pthread_mutex_lock(&m->lock);
    named *e = get_named(m, name, 1);
    if (e) e->gauge = add ? e->gauge + v : v;
    pthread_mutex_unlock(&m->lock);
    return e ? 0 : -1;
}

int hp_metrics_gauge_set(hp_metrics *m, const char *name, double value) {
    return gauge_op(m, name, value, 0);
}

int hp_metrics_gauge_add(hp_metrics *m, const char *name, double delta) {
    return gauge_op(m, name, delta, 1);
}

int hp_metrics_describe(hp_metrics *m, const char *name, int is_gauge, const char *help) {
    if (!m || !name || !help) return -1;
    char *h = strdup(help);
    if (!h) return -1;
    pthread_mutex_lock(&m->lock);
    named *e = get_named(m, name, is_gauge ? 1 : 0);
    if (e) {
        free(e->help);
        e->help = h;
        h = NULL;
    }
    pthread_mutex_unlock(&m->lock);
    free(h);
    return e ? 0 : -1;
}

uint64_t hp_metrics_counter_get(hp_metrics *m, const char *name) {
    uint64_t v = 0;
    if (!m || !name) return 0;
    pthread_mutex_lock(&m->lock);
    for (size_t i = 0; i < m->nnamed; i++)
        if (!m->named[i].is_gauge && strcmp(m->named[i].name, name) == 0) v = m->named[i].counter;
    pthread_mutex_unlock(&m->lock);
    return v;
}

double hp_metrics_gauge_get(hp_metrics *m, const char *name) {
    double v = 0;
    if (!m || !name) return 0;
    pthread_mutex_lock(&m->lock);
    for (size_t i = 0; i < m->nnamed; i++)
        if (m->named[i].is_gauge && strcmp(m->named[i].name, name) == 0) v = m->named[i].gauge;
    pthread_mutex_unlock(&m->lock);
    return v;
}

/* ---- rendering ------------------------------------------------------------------------- */

typedef struct out {
    char *buf;
    size_t len, cap;
    int oom;
} out;

static void put(out *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put(out *o, const char *fmt, ...) {
    if (o->oom) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(o->buf + o->len, o->cap - o->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            o->oom = 1;
            return;
        }
        if ((size_t)n < o->cap - o->len) {
            o->len += (size_t)n;
            return;
        }
        size_t ncap = o->cap * 2;
        while (ncap - o->len <= (size_t)n) ncap *= 2;
        char *nb = realloc(o->buf, ncap);
        if (!nb) {
            o->oom = 1;
            return;
        }
        o->buf = nb;
        o->cap = ncap;
    }
}

/* Label value escaping per the exposition format: backslash, double quote, newline. */
static void put_label(out *o, const char *s) {
    for (; *s; s++) {
        if (*s == '\\')
            put(o, "\\\\");
        else if (*s == '"')
            put(o, "\\\"");
        else if (*s == '\n')
            put(o, "\\n");
        else
            put(o, "%c", *s);
    }
}

/* HELP text escaping: backslash and newline. */
static void put_help(out *o, const char *s) {
    for (; *s; s++) {
        if (*s == '\\')
            put(o, "\\\\");
        else if (*s == '\n')
            put(o, "\\n");
        else
            put(o, "%c", *s);
    }
}

static void put_double(out *o, double v) {
    if (isnan(v))
        put(o, "NaN");
    else if (isinf(v))
        put(o, v > 0 ? "+Inf" : "-Inf");
    else
        put(o, "%.17g", v);
}

char *hp_metrics_render(hp_metrics *m, size_t *len) {
    out o = {.buf = malloc(4096), .cap = 4096};
    if (!o.buf) return NULL;
    o.buf[0] = '\0';
    if (!m) goto done;
    pthread_mutex_lock(&m->lock);
    put(&o, "# HELP http_requests_total HTTP requests answered, by route, method and status.\n"
            "# TYPE http_requests_total counter\n");
    for (size_t i = 0; i < m->nreqs; i++) {
        put(&o, "http_requests_total{route=\"");
        put_label(&o, m->reqs[i].route);
        put(&o, "\",method=\"%s\",status=\"%d\"} %llu\n", m->reqs[i].method, m->reqs[i].status,
            (unsigned long long)m->reqs[i].count);
    }
    put(&o, "# HELP http_request_duration_seconds Time from request line to response sent.\n"
            "# TYPE http_request_duration_seconds histogram\n");
    for (size_t i = 0; i < m->nhists; i++) {
        const hist_series *h = &m->hists[i];
        uint64_t cum = 0;
        for (size_t b = 0; b <= NBUCKETS; b++) {
            cum += h->buckets[b];
            put(&o, "http_request_duration_seconds_bucket{route=\"");
            put_label(&o, h->route);
            if (b < NBUCKETS)
                put(&o, "\",le=\"%g\"} %llu\n", BUCKETS[b], (unsigned long long)cum);
            else
                put(&o, "\",le=\"+Inf\"} %llu\n", (unsigned long long)cum);
        }
        put(&o, "http_request_duration_seconds_sum{route=\"");
        put_label(&o, h->route);
        put(&o, "\"} ");
        put_double(&o, h->sum);
        put(&o, "\nhttp_request_duration_seconds_count{route=\"");
        put_label(&o, h->route);
        put(&o, "\"} %llu\n", (unsigned long long)h->count);
    }
    for (size_t i = 0; i < m->nnamed; i++) {
        const named *e = &m->named[i];
        if (e->help) {
            put(&o, "# HELP %s ", e->name);
            put_help(&o, e->help);
            put(&o, "\n");
        }
        put(&o, "# TYPE %s %s\n%s ", e->name, e->is_gauge ? "gauge" : "counter", e->name);
        if (e->is_gauge)
            put_double(&o, e->gauge);
        else
            put(&o, "%llu", (unsigned long long)e->counter);
        put(&o, "\n");
    }
    pthread_mutex_unlock(&m->lock);
done:
    if (o.oom) {
        free(o.buf);
        return NULL;
    }
    if (len) *len = o.len;
    return o.buf;
}

int hp_metrics_handler(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    size_t len = 0;
    char *text = hp_metrics_render(user, &len);
    if (!text) return hp_http_error(resp, 500, "internal", "cannot render metrics");
    return hp_http_set_body(resp, HP_METRICS_CONTENT_TYPE, text, len);
}
