/*
 * test_http_concurrency.c - 8 client threads, each with its own keep-alive curl handle, mixing
 * GET, POST echo with per-thread payloads and 404s against a 4-thread pool; every answer must
 * be the right one and the metrics must count every request. Prints the request rate.
 */
#include "http_test_util.h"

#include <pthread.h>

#define NTHREADS 8
#define PER_THREAD 300

typedef struct worker {
    unsigned port;
    int id, ok, bad;
    double max_latency;
} worker;

static void *work(void *arg) {
    worker *w = arg;
    CURL *c = curl_easy_init(); /* one handle per thread: curl reuses the connection */
    char url[128], payload[64];
    struct curl_slist *hl = curl_slist_append(NULL, "Content-Type: application/octet-stream");
    for (int i = 0; i < PER_THREAD; i++) {
        sink s = {0};
        int kind = i % 3;
        snprintf(url, sizeof url, "http://127.0.0.1:%u%s", w->port,
                 kind == 0   ? "/hello"
                 : kind == 1 ? "/echo"
                             : "/missing");
        int plen = snprintf(payload, sizeof payload, "thread %d request %d", w->id, i);
        curl_easy_reset(c);
        curl_easy_setopt(c, CURLOPT_URL, url);
        curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
        curl_easy_setopt(c, CURLOPT_NOPROXY, "*");
        curl_easy_setopt(c, CURLOPT_TIMEOUT, 10L);
        curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, append_cb);
        curl_easy_setopt(c, CURLOPT_WRITEDATA, &s);
        if (kind == 1) {
            curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
            curl_easy_setopt(c, CURLOPT_POSTFIELDS, payload);
            curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE, (long)plen);
        }
        double t0 = now_s();
        CURLcode cc = curl_easy_perform(c);
        double dt = now_s() - t0;
        if (dt > w->max_latency) w->max_latency = dt;
        long st = 0;
        curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &st);
        int good = cc == CURLE_OK &&
                   ((kind == 0 && st == 200 && s.len == 5 && memcmp(s.buf, "hello", 5) == 0) ||
                    (kind == 1 && st == 200 && s.len == (size_t)plen &&
                     memcmp(s.buf, payload, s.len) == 0) ||
                    (kind == 2 && st == 404 && is_json_error(s.buf, s.len, "not_found")));
        if (good)
            w->ok++;
        else
            w->bad++;
        free(s.buf);
    }
    curl_slist_free_all(hl);
    curl_easy_cleanup(c);
    return NULL;
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    hp_metrics *m = hp_metrics_new();
    hp_http_route routes[] = {
        {"GET", "/hello", h_hello, NULL, NULL},
        {"POST", "/echo", h_echo, NULL, NULL},
    };
    hp_http_config cfg = {.threads = 4, .routes = routes, .nroutes = 2, .metrics = m, .quiet = 1};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    worker w[NTHREADS];
    pthread_t t[NTHREADS];
    double t0 = now_s();
    for (int i = 0; i < NTHREADS; i++) {
        w[i] = (worker){.port = hp_http_port(srv), .id = i};
        pthread_create(&t[i], NULL, work, &w[i]);
    }
    int ok = 0, bad = 0;
    double maxlat = 0;
    for (int i = 0; i < NTHREADS; i++) {
        pthread_join(t[i], NULL);
        ok += w[i].ok;
        bad += w[i].bad;
        if (w[i].max_latency > maxlat) maxlat = w[i].max_latency;
    }
    double dt = now_s() - t0;
    printf("http_concurrency: %d requests from %d threads in %.3f s = %.0f req/s, max latency %.1f "
           "ms\n",
           ok + bad, NTHREADS, dt, (ok + bad) / dt, maxlat * 1000);
    CHECKF(ok == NTHREADS * PER_THREAD && bad == 0, "ok %d bad %d", ok, bad);
    double total = wait_requests_total(m, NTHREADS * PER_THREAD);
    CHECKF(total == NTHREADS * PER_THREAD, "metrics counted %.0f", total);
    hp_http_stop(srv);
    hp_metrics_free(m);
    curl_global_cleanup();
    return hp_test_report("http_concurrency");
}
