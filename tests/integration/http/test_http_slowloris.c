/*
 * test_http_slowloris.c - slow clients. With request_timeout_ms = 2000 and a 10 s idle timeout:
 * a client trickling header bytes, or body bytes, is cut off close to 2 s (the inactivity
 * timeout alone would never fire); other clients are served meanwhile; a keep-alive client
 * making quick requests for longer than 2 s in total is not cut (the budget is per request,
 * from its request line: idle time before it does not count);
 * an idle connection is closed by the idle timeout.
 */
#include "http_test_util.h"

#include <pthread.h>

#define REQUEST_MS 2000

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
    };
    hp_http_config cfg = {.threads = 2,
                          .idle_timeout_s = 10,
                          .request_timeout_ms = REQUEST_MS,
                          .routes = routes,
                          .nroutes = 2,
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
    hp_http_stop(srv);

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
