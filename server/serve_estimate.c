/* serve_estimate.c - POST /estimate and GET /sample (serve_estimate.h). */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_estimate_image.h"
#include "hp_synth_image.h"
#include "metrics.h"
#include "serve_estimate.h"

struct hp_serve_estimate {
    hp_estimator *est;
    uint32_t budget, max_budget;
    hp_metrics *metrics;
};

hp_serve_estimate *hp_serve_estimate_new(store *st, size_t vp_cache, uint32_t budget,
                                         uint32_t max_budget, hp_metrics *metrics, char *err,
                                         size_t errlen) {
    budget = budget ? budget : HP_ESTIMATE_DEFAULT_BUDGET;
    max_budget = max_budget ? max_budget : HP_SERVE_MAX_BUDGET;
    if (max_budget > HP_SERVE_MAX_BUDGET || budget > max_budget) {
        snprintf(err, errlen, "budget %u and maximum %u: want 1 <= budget <= maximum <= %u", budget,
                 max_budget, HP_SERVE_MAX_BUDGET);
        return NULL;
    }
    hp_serve_estimate *se = calloc(1, sizeof *se);
    if (!se) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    se->budget = budget;
    se->max_budget = max_budget;
    se->metrics = metrics;
    if (hp_estimator_open(st, vp_cache, &se->est, err, errlen)) {
        free(se);
        return NULL;
    }
    const char *first = NULL;
    uint32_t broken = hp_complib_broken(hp_estimator_lib(se->est), &first);
    if (broken) /* serve the rest: the poses needing these answer 500 or are skipped */
        fprintf(stderr,
                "handpose serve: %u damaged or missing components (first: %s); rebuild with "
                "`handpose build`\n",
                broken, first);
    return se;
}

void hp_serve_estimate_free(hp_serve_estimate *se) {
    if (!se) return;
    hp_estimator_free(se->est);
    free(se);
}

/* An optional unsigned query parameter in [lo, hi], at most once; 1 = absent. */
static int query_uint(const hp_http_request *req, hp_http_response *resp, const char *name,
                      unsigned long lo, unsigned long hi, unsigned long *out) {
    size_t count = 0;
    const char *v = hp_http_query(req, name, &count);
    if (!v) return 1;
    char *end;
    errno = 0;
    unsigned long x = strtoul(v, &end, 10);
    /* digits only: strtoul would also take blanks, a sign and a tail after a NUL */
    if (count > 1 || errno || !isdigit((unsigned char)*v) || *end ||
        !hp_http_query_whole(req, name) || x < lo || x > hi)
        return hp_http_error(resp, 400, "bad_parameter",
                             "parameter '%s' must be an integer in [%lu, %lu], once", name, lo, hi);
    *out = x;
    return 0;
}

static int estimate_opts(const hp_serve_estimate *se, const hp_http_request *req,
                         hp_http_response *resp, hp_estimate_opts *o) {
    unsigned long v;
    int rc;
    hp_estimate_opts_default(o);
    o->budget = se->budget;
    if ((rc = query_uint(req, resp, "k", 1, HP_ESTIMATE_RERANK, &v)) < 0) return rc;
    if (!rc) o->k = (int)v;
    if ((rc = query_uint(req, resp, "budget", 1, se->max_budget, &v)) < 0) return rc;
    if (!rc) o->budget = (uint32_t)v;
    size_t count = 0;
    const char *s = hp_http_query(req, "strategy", &count);
    if (s && (count > 1 || hp_strategy_parse(s) < 0 || !hp_http_query_whole(req, "strategy")))
        return hp_http_error(resp, 400, "bad_parameter",
                             "parameter 'strategy' must be vptree or greedy, once");
    if (s) o->strategy = hp_strategy_parse(s);
    if (o->strategy == HP_STRATEGY_VPTREE && !hp_estimator_tree(se->est))
        o->strategy = HP_STRATEGY_GREEDY; /* a database built without the tree */
    return 0;
}

/* The image bytes: the raw body, or the multipart field `image`. */
static int upload(const hp_http_request *req, hp_http_response *resp, const void **data,
                  size_t *len) {
    if (req->nfields || (req->content_type && !strncmp(req->content_type, "multipart/", 10))) {
        size_t count = 0;
        const hp_http_field *f = hp_http_field_get(req, "image", &count);
        if (!f || count != 1)
            return hp_http_error(resp, 400, "missing_image",
                                 "the form needs exactly one field named 'image' (%zu given)",
                                 count);
        *data = f->data, *len = f->size;
    } else {
        *data = req->body, *len = req->body_len;
    }
    if (!*data || !*len)
        return hp_http_error(resp, 400, "missing_image",
                             "no image: send PNG or JPEG bytes as the body, or the form field "
                             "'image'");
    return 0;
}

static int handle_estimate(const hp_http_request *req, hp_http_response *resp, void *user) {
    hp_serve_estimate *se = user;
    hp_estimate_opts o;
    const void *data = NULL;
    size_t len = 0;
    int rc = estimate_opts(se, req, resp, &o);
    if (rc || (rc = upload(req, resp, &data, &len))) return rc;
    hp_renderer *r = hp_renderer_new();
    if (!r) return hp_http_error(resp, 500, "internal", "out of memory");
    char *json = NULL, code[64], msg[512];
    int status = hp_estimate_image_json(se->est, r, data, len, &o, 0, &json, code, sizeof code, msg,
                                        sizeof msg);
    hp_renderer_free(r);
    if (status != 200) {
        if (status >= 500 && status != 503) fprintf(stderr, "handpose serve: estimate: %s\n", msg);
        /* a header that could not be added (out of memory) makes the answer a 500: so be it */
        if (status == 503) (void)hp_http_add_header(resp, "Retry-After", "2");
        return hp_http_error(resp, status, code, "%s", msg);
    }
    if (se->metrics) hp_metrics_counter_add(se->metrics, "estimates_total", 1);
    return hp_http_set_body(resp, "application/json", json, strlen(json));
}

static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static char *sample_json(const char *truth, const uint8_t *img, size_t n, size_t *outlen) {
    static const char head[] = "{\"truth\":", mid[] = ",\"image\":\"data:image/png;base64,";
    size_t tl = strlen(truth), cap = sizeof head + tl + sizeof mid + 4 * (n / 3 + 1) + 4;
    char *out = malloc(cap), *p = out;
    if (!out) return NULL;
    p += sprintf(p, "%s%s%s", head, truth, mid);
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)img[i] << 16 | (i + 1 < n ? (uint32_t)img[i + 1] << 8 : 0) |
                     (i + 2 < n ? img[i + 2] : 0);
        *p++ = b64[v >> 18 & 63], *p++ = b64[v >> 12 & 63];
        *p++ = i + 1 < n ? b64[v >> 6 & 63] : '=';
        *p++ = i + 2 < n ? b64[v & 63] : '=';
    }
    p += sprintf(p, "\"}");
    *outlen = (size_t)(p - out);
    return out;
}

static int handle_sample(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    unsigned long seed = 1, size = HP_SYNTH_DEFAULT_SIZE;
    int rc;
    if ((rc = query_uint(req, resp, "seed", 0, 4294967295ul, &seed)) < 0) return rc;
    if ((rc = query_uint(req, resp, "size", HP_SYNTH_MIN_SIZE, 1024, &size)) < 0) return rc;
    size_t count = 0;
    const char *fmt = hp_http_query(req, "format", &count);
    if (fmt && (count > 1 || !hp_http_query_whole(req, "format") ||
                (strcmp(fmt, "png") && strcmp(fmt, "jpeg") && strcmp(fmt, "json"))))
        return hp_http_error(resp, 400, "bad_parameter",
                             "parameter 'format' must be png, jpeg or json, once");
    int jpeg = fmt && !strcmp(fmt, "jpeg"), json = fmt && !strcmp(fmt, "json");
    hp_synth_truth t;
    hp_synth_options o;
    char err[512] = "out of memory", *truth = NULL; /* the truth's JSON fails only that way */
    void *bytes = NULL;
    size_t len = 0;
    hp_synth_options_default(&o);
    o.width = o.height = (int)size;
    o.noise_sigma = 3;
    if (hp_synth_random(seed, &t, err, sizeof err) ||
        hp_synth_encode(&t, &o, jpeg ? HP_VISION_FORMAT_JPEG : HP_VISION_FORMAT_PNG, &bytes, &len,
                        err, sizeof err) ||
        hp_synth_truth_json(&t, &truth)) {
        free(bytes);
        fprintf(stderr, "handpose serve: sample %lu: %s\n", seed, err);
        return hp_http_error(resp, 500, "internal", "the sample could not be drawn");
    }
    if (json) {
        size_t n = 0;
        char *body = sample_json(truth, bytes, len, &n);
        free(bytes);
        free(truth);
        if (!body) return hp_http_error(resp, 500, "internal", "out of memory");
        return hp_http_set_body(resp, "application/json", body, n);
    }
    rc = hp_http_add_header(resp, "X-Handpose-Truth", truth);
    free(truth);
    if (rc) {
        free(bytes);
        return hp_http_error(resp, 500, "internal", "the truth header could not be set");
    }
    return hp_http_set_body(resp, jpeg ? "image/jpeg" : "image/png", bytes, len);
}

size_t hp_serve_estimate_routes(hp_serve_estimate *se, hp_http_route *out) {
    out[0] = (hp_http_route){"POST", "/estimate", handle_estimate, se,
                             "image/png,image/jpeg,multipart/form-data"};
    out[1] = (hp_http_route){"GET", "/sample", handle_sample, se, NULL};
    return 2;
}
