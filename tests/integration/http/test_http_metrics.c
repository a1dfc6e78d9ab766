/*
 * test_http_metrics.c - hp_metrics: named counters and gauges, name validation, label
 * escaping, and GET /metrics output checked by a strict parser of the Prometheus text format
 * (HELP/TYPE lines, sample syntax, one TYPE per family before its samples, cumulative histogram
 * buckets ending in +Inf == _count), with request counts matching the requests made.
 */
#include "http_test_util.h"

#include <ctype.h>
#include <math.h>
#include <pthread.h>

#define MAXFAM 64

typedef struct family {
    char name[128], type[16];
} family;

typedef struct parsed {
    family fams[MAXFAM];
    int nfam;
    int errors;
} parsed;

static int is_name_start(int c) {
    return isalpha(c) || c == '_' || c == ':';
}
static int is_name_char(int c) {
    return isalnum(c) || c == '_' || c == ':';
}

static family *find_fam(parsed *p, const char *name) {
    for (int i = 0; i < p->nfam; i++)
        if (strcmp(p->fams[i].name, name) == 0) return &p->fams[i];
    return NULL;
}

/* The family a sample belongs to: histograms own name_bucket/_sum/_count. */
static family *sample_family(parsed *p, const char *name) {
    family *f = find_fam(p, name);
    if (f) return f;
    static const char *suf[] = {"_bucket", "_sum", "_count"};
    for (int i = 0; i < 3; i++) {
        size_t n = strlen(name), s = strlen(suf[i]);
        if (n > s && strcmp(name + n - s, suf[i]) == 0) {
            char base[128];
            snprintf(base, sizeof base, "%.*s", (int)(n - s), name);
            f = find_fam(p, base);
            if (f && strcmp(f->type, "histogram") == 0) return f;
        }
    }
    return NULL;
}

/* Parses one sample line; returns 0 on success with name, the raw label text and value. */
static int parse_sample(const char *line, char *name, size_t nlen, char *labels, size_t llen,
                        double *value) {
    const char *p = line;
    size_t n = 0;
    if (!is_name_start((unsigned char)*p)) return -1;
    while (is_name_char((unsigned char)*p) && n + 1 < nlen) name[n++] = *p++;
    name[n] = '\0';
    labels[0] = '\0';
    if (*p == '{') {
        const char *start = ++p;
        for (;;) {
            if (*p == '}') break;
            if (!is_name_start((unsigned char)*p)) return -1;
            while (is_name_char((unsigned char)*p)) p++;
            if (*p++ != '=' || *p++ != '"') return -1;
            while (*p && *p != '"') {
                if (*p == '\\') {
                    if (p[1] != '\\' && p[1] != '"' && p[1] != 'n') return -1;
                    p++;
                }
                if (*p == '\n') return -1;
                p++;
            }
            if (*p++ != '"') return -1;
            if (*p == ',')
                p++;
            else if (*p != '}')
                return -1;
        }
        snprintf(labels, llen, "%.*s", (int)(p - start), start);
        p++;
    }
    if (*p++ != ' ') return -1;
    char *end;
    if (strcmp(p, "+Inf") == 0)
        *value = INFINITY;
    else if (strcmp(p, "-Inf") == 0)
        *value = -INFINITY;
    else if (strcmp(p, "NaN") == 0)
        *value = NAN;
    else {
        *value = strtod(p, &end);
        if (end == p || (*end && *end != ' ')) return -1;
    }
    return 0;
}

/* Validates the whole exposition; returns the number of problems (printed). */
static int validate(const char *text, parsed *p) {
    memset(p, 0, sizeof *p);
    char *copy = strdup(text);
    char last_hist_labels[512] = "";
    double last_bucket = -1, inf_bucket = -1;
    size_t len = strlen(copy);
    if (len == 0 || copy[len - 1] != '\n') {
        fprintf(stderr, "exposition must end with a newline\n");
        p->errors++;
    }
    for (char *line = strtok(copy, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '#') {
            char kw[8], name[128], rest[16] = "";
            if (sscanf(line, "# %7s %127s %15[^\n]", kw, name, rest) < 2) {
                fprintf(stderr, "bad comment: %s\n", line);
                p->errors++;
            } else if (strcmp(kw, "TYPE") == 0) {
                if (find_fam(p, name) || p->nfam == MAXFAM ||
                    (strcmp(rest, "counter") && strcmp(rest, "gauge") &&
                     strcmp(rest, "histogram"))) {
                    fprintf(stderr, "bad or repeated TYPE: %s\n", line);
                    p->errors++;
                } else {
                    snprintf(p->fams[p->nfam].name, sizeof p->fams[0].name, "%s", name);
                    snprintf(p->fams[p->nfam].type, sizeof p->fams[0].type, "%s", rest);
                    p->nfam++;
                }
            } else if (strcmp(kw, "HELP") != 0) {
                fprintf(stderr, "unknown comment: %s\n", line);
                p->errors++;
            }
            continue;
        }
        char name[128], labels[512];
        double v;
        if (parse_sample(line, name, sizeof name, labels, sizeof labels, &v)) {
            fprintf(stderr, "bad sample: %s\n", line);
            p->errors++;
            continue;
        }
        family *f = sample_family(p, name);
        if (!f) {
            fprintf(stderr, "sample before its TYPE: %s\n", line);
            p->errors++;
            continue;
        }
        if (strcmp(f->type, "counter") == 0 && !(v >= 0)) {
            fprintf(stderr, "negative counter: %s\n", line);
            p->errors++;
        }
        size_t nl = strlen(name);
        if (nl > 7 && strcmp(name + nl - 7, "_bucket") == 0) {
            /* same series (labels without le) as the previous bucket: must not decrease */
            char *le = strstr(labels, "le=\"");
            if (!le) {
                fprintf(stderr, "bucket without le: %s\n", line);
                p->errors++;
                continue;
            }
            char series[512];
            snprintf(series, sizeof series, "%.*s", (int)(le - labels), labels);
            if (strcmp(series, last_hist_labels) != 0) {
                snprintf(last_hist_labels, sizeof last_hist_labels, "%s", series);
                last_bucket = -1;
            }
            if (v < last_bucket) {
                fprintf(stderr, "bucket decreases: %s\n", line);
                p->errors++;
            }
            last_bucket = v;
            if (strncmp(le, "le=\"+Inf\"", 9) == 0) inf_bucket = v;
        } else if (nl > 6 && strcmp(name + nl - 6, "_count") == 0 && sample_family(p, name) &&
                   strcmp(sample_family(p, name)->type, "histogram") == 0) {
            if (v != inf_bucket) {
                fprintf(stderr, "_count %g != +Inf bucket %g: %s\n", v, inf_bucket, line);
                p->errors++;
            }
        }
    }
    free(copy);
    return p->errors;
}

/* The value of the sample whose line starts with `prefix` ("name{labels}"), or -1. */
static double sample_value(const char *text, const char *prefix) {
    size_t n = strlen(prefix);
    for (const char *p = text; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL) {
        if (strncmp(p, prefix, n) == 0 && p[n] == ' ') return strtod(p + n + 1, NULL);
    }
    return -1;
}

static void test_unit(void) {
    hp_metrics_free(NULL);
    hp_metrics *m = hp_metrics_new();
    REQUIRE(m);
    CHECK(hp_metrics_counter_add(m, "renders_total", 3) == 0);
    CHECK(hp_metrics_counter_add(m, "renders_total", 2) == 0);
    CHECK(hp_metrics_counter_get(m, "renders_total") == 5);
    CHECK(hp_metrics_counter_add(m, "9bad", 1) < 0);
    CHECK(hp_metrics_counter_add(m, "bad name", 1) < 0);
    CHECK(hp_metrics_counter_add(m, "", 1) < 0);
    CHECK(hp_metrics_gauge_set(m, "queue_depth", 4) == 0);
    CHECK(hp_metrics_gauge_add(m, "queue_depth", -1.5) == 0);
    CHECK(hp_metrics_gauge_get(m, "queue_depth") == 2.5);
    CHECK(hp_metrics_gauge_set(m, "renders_total", 1) < 0); /* already a counter */
    CHECK(hp_metrics_describe(m, "cache_hits_total", 0, "Cache hits.\nSecond line \\") == 0);
    CHECK(hp_metrics_gauge_set(m, "weird_gauge", NAN) == 0);
    hp_metrics_observe_request(m, "/a\"b\\c\nd", "BREW", 200, 0.003);
    hp_metrics_observe_request(m, "/x", "GET", 200, 0.0001);
    hp_metrics_observe_request(m, "/x", "GET", 200, 0.7);
    hp_metrics_observe_request(m, "/x", "GET", 500, 100);
    size_t len = 0;
    char *text = hp_metrics_render(m, &len);
    REQUIRE(text);
    CHECK(strlen(text) == len);
    parsed p;
    CHECK(validate(text, &p) == 0);
    CHECKF(
        strstr(
            text,
            "http_requests_total{route=\"/a\\\"b\\\\c\\nd\",method=\"OTHER\",status=\"200\"} 1\n"),
        "%s", text);
    CHECK(sample_value(text, "http_requests_total{route=\"/x\",method=\"GET\",status=\"200\"}") ==
          2);
    CHECK(sample_value(text, "http_request_duration_seconds_bucket{route=\"/x\",le=\"0.0005\"}") ==
          1);
    CHECK(sample_value(text, "http_request_duration_seconds_bucket{route=\"/x\",le=\"1\"}") == 2);
    CHECK(sample_value(text, "http_request_duration_seconds_bucket{route=\"/x\",le=\"10\"}") == 2);
    CHECK(sample_value(text, "http_request_duration_seconds_bucket{route=\"/x\",le=\"+Inf\"}") ==
          3);
    CHECK(fabs(sample_value(text, "http_request_duration_seconds_sum{route=\"/x\"}") - 100.7001) <
          1e-9);
    CHECK(sample_value(text, "renders_total") == 5);
    CHECK(sample_value(text, "queue_depth") == 2.5);
    CHECK(strstr(text, "# HELP cache_hits_total Cache hits.\\nSecond line \\\\\n") != NULL);
    CHECK(strstr(text, "weird_gauge NaN\n") != NULL);
    free(text);
    hp_metrics_free(m);
}

typedef struct bump_arg {
    hp_metrics *m;
} bump_arg;

static void *bump(void *arg) {
    bump_arg *b = arg;
    for (int i = 0; i < 10000; i++) {
        hp_metrics_counter_add(b->m, "renders_total", 1);
        hp_metrics_gauge_add(b->m, "g", 1);
        hp_metrics_observe_request(b->m, "/r", "GET", 200, 0.001);
    }
    return NULL;
}

static void test_threads(void) {
    hp_metrics *m = hp_metrics_new();
    pthread_t t[8];
    bump_arg a = {m};
    for (int i = 0; i < 8; i++) pthread_create(&t[i], NULL, bump, &a);
    for (int i = 0; i < 8; i++) pthread_join(t[i], NULL);
    CHECK(hp_metrics_counter_get(m, "renders_total") == 80000);
    CHECK(hp_metrics_gauge_get(m, "g") == 80000);
    char *text = hp_metrics_render(m, NULL);
    CHECK(sample_value(text, "http_requests_total{route=\"/r\",method=\"GET\",status=\"200\"}") ==
          80000);
    free(text);
    hp_metrics_free(m);
}

static int h_render(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    hp_metrics_counter_add(user, "renders_total", 1);
    return hp_http_set_body_copy(resp, "text/plain", "ok", 2);
}

static void test_endpoint(void) {
    hp_metrics *m = hp_metrics_new();
    hp_http_route routes[] = {
        {"GET", "/hello", h_hello, NULL, NULL},
        {"GET", "/render", h_render, m, NULL},
        {"GET", "/metrics", hp_metrics_handler, m, NULL},
    };
    hp_http_config cfg = {.threads = 1, .routes = routes, .nroutes = 3, .metrics = m, .quiet = 1};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);
    http_resp r;
    for (int i = 0; i < 7; i++) {
        http_get(port, "/hello", &r);
        resp_free(&r);
    }
    for (int i = 0; i < 3; i++) {
        http_get(port, "/render", &r);
        resp_free(&r);
    }
    http_get(port, "/nope", &r);
    resp_free(&r);
    req_opts post = {.method = "POST", .body = "x", .len = 1};
    http_req(port, "/hello", &post, &r);
    resp_free(&r);
    CHECK(wait_requests_total(m, 7 + 3 + 1 + 1) == 12);

    char h[128];
    http_get(port, "/metrics", &r);
    CHECK(r.status == 200);
    CHECK(resp_header(&r, "Content-Type", h, sizeof h) && strcmp(h, HP_METRICS_CONTENT_TYPE) == 0);
    parsed p;
    CHECK(validate(r.body, &p) == 0);
    CHECK(find_fam(&p, "http_requests_total") &&
          strcmp(find_fam(&p, "http_requests_total")->type, "counter") == 0);
    CHECK(find_fam(&p, "http_request_duration_seconds") &&
          strcmp(find_fam(&p, "http_request_duration_seconds")->type, "histogram") == 0);
    CHECK(sample_value(r.body,
                       "http_requests_total{route=\"/hello\",method=\"GET\",status=\"200\"}") == 7);
    CHECK(sample_value(
              r.body, "http_requests_total{route=\"/render\",method=\"GET\",status=\"200\"}") == 3);
    CHECK(sample_value(r.body,
                       "http_requests_total{route=\"unmatched\",method=\"GET\",status=\"404\"}") ==
          1);
    CHECK(sample_value(
              r.body, "http_requests_total{route=\"/hello\",method=\"POST\",status=\"405\"}") == 1);
    CHECK(sample_value(r.body, "http_request_duration_seconds_count{route=\"/hello\"}") == 8);
    CHECK(sample_value(r.body, "renders_total") == 3);
    resp_free(&r);
    hp_http_stop(srv);
    hp_metrics_free(m);
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    test_unit();
    test_threads();
    test_endpoint();
    curl_global_cleanup();
    return hp_test_report("http_metrics");
}
