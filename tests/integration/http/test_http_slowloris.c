/*
 * test_http_slowloris.c - slow clients. With request_timeout_ms = 2000 and a 10 s idle timeout:
 * a client trickling header bytes, or body bytes, is cut off close to 2 s (the inactivity
 * timeout alone would never fire); other clients are served meanwhile; a keep-alive client
 * making quick requests for longer than 2 s in total is not cut (the budget is per request,
 * from its request line: idle time before it does not count);
 * a handler working longer than the budget still answers (its own time does not count); a
 * chunked upload past the body limit is cut about a second later, and one that ends by then gets
 * its 413; a transfer coding other than chunked gets 400 and a close; bodies held by all requests
 * together are bounded (503 beyond);
 * an idle connection is closed by the idle timeout.
 */
#include "http_test_util.h"

#include <pthread.h>

#define REQUEST_MS 2000
#define MAX_BODY 200000

/* A chunked POST to /echo of `chunks` chunks of 64 KiB, the last chunk sent only if `end`; the
 * seconds until the server cut the connection or answered, and the answer (malloc'd). */
static char *chunked_upload(unsigned port, int chunks, int end, double *secs, int *closed) {
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    static char chunk[10 + 65536 + 2];
    int hl = snprintf(chunk, sizeof chunk, "%x\r\n", 65536);
    memset(chunk + hl, 'a', 65536);
    memcpy(chunk + hl + 65536, "\r\n", 2);
    double t0 = now_s();
    raw_sends(fd, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n"
                  "Transfer-Encoding: chunked\r\n\r\n");
    *closed = 0;
    for (int i = 0; i < chunks && now_s() - t0 < 10; i++)
        if (raw_send(fd, chunk, (size_t)hl + 65536 + 2)) {
            *closed = 1;
            break;
        }
    if (end && !*closed) raw_sends(fd, "0\r\n\r\n");
    int c = 0;
    char *resp = raw_read(fd, 4000, 1, &c, NULL);
    *closed |= c;
    *secs = now_s() - t0;
    close(fd);
    return resp;
}

/* The limits on bodies that come in on the way, and a handler's own time. */
static void test_bodies_on_the_way(unsigned port) {
    double dt;
    int closed;
    /* endless: cut a second after it passes the limit, not at the end of the budget */
    char *r = chunked_upload(port, 1 << 30, 0, &dt, &closed);
    printf("endless chunked upload cut after %.2f s\n", dt);
    CHECKF(closed && dt < REQUEST_MS / 1000.0, "endless upload: closed %d after %.2f s", closed,
           dt);
    free(r);
    /* over the limit but ended at once: the 413 */
    r = chunked_upload(port, 5, 1, &dt, &closed);
    CHECKF(raw_status(r) == 413 && strstr(r, "\"payload_too_large\""), "%.200s", r);
    free(r);
    /* a transfer coding this server cannot read: 400 and the connection closed */
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_sends(fd, "GET /hello HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n\r\n");
    r = raw_read(fd, 3000, 0, &closed, NULL);
    CHECKF(raw_status(r) == 400 && strstr(r, "\"bad_request\"") && strstr(r, "gzip") && closed,
           "%.200s", r);
    free(r);
    close(fd);
    /* a handler taking longer than the budget answers: only reading and writing count */
    http_resp hr;
    http_get(port, "/slow?ms=2600", &hr);
    CHECKF(hr.status == 200, "a 2.6 s handler under a 2 s budget: %ld", hr.status);
    resp_free(&hr);
}

/* With room for 200,000 body bytes in all: one upload holding 150,000 leaves no room for another
 * announcing 100,000 (503 up front) or sending it chunked (503 at its end). */
static void test_bodies_together(hp_http_config cfg) {
    cfg.max_bodies = 200000;
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);
    int hold = raw_connect(port);
    REQUIRE(hold >= 0);
    raw_sends(hold, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n"
                    "Content-Length: 180000\r\n\r\n");
    char *pad = malloc(150000);
    memset(pad, 'b', 150000);
    raw_send(hold, pad, 150000);
    sleep_ms(300); /* received and counted */
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_sends(fd, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n"
                  "Content-Length: 100000\r\n\r\n");
    int closed;
    char *r = raw_read(fd, 3000, 1, &closed, NULL);
    CHECKF(raw_status(r) == 503 && strstr(r, "\"unavailable\""), "announced: %.200s", r);
    free(r);
    close(fd);
    double dt;
    r = chunked_upload(port, 1, 1, &dt, &closed);
    CHECKF(raw_status(r) == 503, "chunked: %.200s", r);
    free(r);
    /* the held one completes, and its bytes are given back */
    raw_send(hold, pad, 30000);
    r = raw_read(hold, 3000, 1, NULL, NULL);
    CHECK(raw_status(r) == 200);
    free(r);
    close(hold);
    r = chunked_upload(port, 1, 1, &dt, &closed);
    CHECKF(raw_status(r) == 200, "after the held body went: %.200s", r);
    free(r);
    free(pad);
    hp_http_stop(srv);
}

typedef struct trickle {
    unsigned port;
    int body; /* 0: trickle headers, 1: trickle the body */
    double cut_after;
    int closed, got_response;
} trickle;

static void *trickler(void *arg) {
    trickle *t = arg;
    int fd = raw_connect(t->port);
    if (fd < 0) return NULL;
    const char *head = t->body ? "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n"
                                 "Content-Type: application/octet-stream\r\n\r\n"
                               : "GET /hello HTTP/1.1\r\nHost: x\r\nX-Slow: ";
    double t0 = now_s();
    raw_sends(fd, head);
    /* one byte every 100 ms: far more often than the 10 s idle timeout */
    for (int i = 0; i < 100; i++) {
        struct pollfd p = {.fd = fd, .events = POLLIN};
        if (poll(&p, 1, 100) > 0) {
            char buf[512];
            ssize_t n = recv(fd, buf, sizeof buf, 0);
            if (n > 0) t->got_response = 1;
            if (n <= 0) {
                t->closed = 1;
                break;
            }
        }
        if (raw_send(fd, "a", 1)) {
            t->closed = 1;
            break;
        }
    }
    t->cut_after = now_s() - t0;
    close(fd);
    return NULL;
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    hp_metrics *m = hp_metrics_new();
    hp_http_route routes[] = {
        {"GET", "/hello", h_hello, NULL, NULL},
        {"POST", "/echo", h_echo, NULL, NULL},
        {"GET", "/slow", h_slow, NULL, NULL},
    };
    hp_http_config cfg = {.threads = 2,
                          .idle_timeout_s = 10,
                          .request_timeout_ms = REQUEST_MS,
                          .max_body = MAX_BODY,
                          .routes = routes,
                          .nroutes = 3,
                          .metrics = m};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);

    trickle tr[4];
    pthread_t th[4];
    for (int i = 0; i < 4; i++) {
        tr[i] = (trickle){.port = port, .body = i % 2};
        pthread_create(&th[i], NULL, trickler, &tr[i]);
    }
    /* served meanwhile */
    sleep_ms(500);
    for (int i = 0; i < 10; i++) {
        http_resp r;
        double t0 = now_s();
        http_get(port, "/hello", &r);
        /* one held behind the slow clients would wait for their cut, 1.5 s from here */
        CHECK(r.status == 200 && now_s() - t0 < 1.0);
        resp_free(&r);
    }
    for (int i = 0; i < 4; i++) {
        pthread_join(th[i], NULL);
        printf("slow %s client cut after %.2f s\n", tr[i].body ? "body" : "header",
               tr[i].cut_after);
        CHECKF(tr[i].closed, "client %d was not cut", i);
        CHECKF(tr[i].cut_after > REQUEST_MS / 1000.0 - 0.1 &&
                   tr[i].cut_after < REQUEST_MS / 1000.0 + 2.0,
               "client %d cut after %.2f s", i, tr[i].cut_after);
        CHECK(!tr[i].got_response);
    }
    for (double w0 = now_s(); now_s() - w0 < 5.0; sleep_ms(5)) /* counted after the cut */
        if (hp_metrics_counter_get(m, "http_requests_aborted_total") >= 2) break;
    CHECK(hp_metrics_counter_get(m, "http_requests_aborted_total") >= 2);

    /* keep-alive: 8 quick requests 400 ms apart = 3.2 s on one connection, none cut */
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    int served = 0;
    for (int i = 0; i < 8; i++) {
        raw_sends(fd, "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n");
        char *resp = raw_read(fd, 2000, 1, NULL, NULL);
        served += raw_status(resp) == 200;
        free(resp);
        sleep_ms(400);
    }
    CHECKF(served == 8, "served %d of 8 on one keep-alive connection", served);

    /* the budget starts at the request line: after 1.5 s idle, a request taking 1 s to arrive
     * is answered (it had been cut when the idle time counted against it) */
    raw_sends(fd, "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n");
    char *first = raw_read(fd, 2000, 1, NULL, NULL);
    CHECK(raw_status(first) == 200);
    free(first);
    sleep_ms(1500);
    raw_sends(fd, "GET /hello HTTP/1.1\r\n");
    sleep_ms(1000);
    raw_sends(fd, "Host: x\r\n\r\n");
    char *late = raw_read(fd, 3000, 1, NULL, NULL);
    CHECKF(raw_status(late) == 200, "a slow request after an idle gap: '%.60s'", late);
    free(late);
    close(fd);
    test_bodies_on_the_way(port);
    hp_http_stop(srv);
    test_bodies_together(cfg);

    /* idle connections go after the idle timeout (1 s here) */
    cfg.idle_timeout_s = 1;
    cfg.request_timeout_ms = 20000;
    srv = start_server(&cfg);
    REQUIRE(srv);
    fd = raw_connect(hp_http_port(srv));
    REQUIRE(fd >= 0);
    double t0 = now_s();
    int closed = 0;
    char *resp = raw_read(fd, 8000, 0, &closed, NULL);
    double dt = now_s() - t0;
    printf("idle connection closed after %.2f s\n", dt);
    CHECKF(closed && dt > 0.5 && dt < 6.0, "idle close after %.2f s (closed %d)", dt, closed);
    free(resp);
    close(fd);
    hp_http_stop(srv);
    hp_metrics_free(m);
    curl_global_cleanup();
    return hp_test_report("http_slowloris");
}
