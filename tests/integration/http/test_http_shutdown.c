/*
 * test_http_shutdown.c - the life cycle through real signals: hp_http_run_until_signal in a
 * thread, SIGTERM from kill(). While draining, a request on an open keep-alive connection gets
 * 503 JSON with Connection: close, new connections are refused, and an upload in flight still
 * completes with 200; run returns 0. Then the same under load from 8 threads (only 200/503 or
 * connection errors, nothing else), and SIGINT with a second signal cutting the grace short
 * while a stalled upload would otherwise hold the drain.
 */
#include "http_test_util.h"

#include <pthread.h>
#include <signal.h>

typedef struct runner {
    hp_http_server *srv;
    int ret, done;
} runner;

static void *run(void *arg) {
    runner *r = arg;
    r->ret = hp_http_run_until_signal(r->srv);
    __atomic_store_n(&r->done, 1, __ATOMIC_SEQ_CST);
    return NULL;
}

/* Waits until run_until_signal has installed its handler: a signal before that would kill us. */
static void wait_handler(int sig) {
    for (int i = 0; i < 500; i++) {
        struct sigaction sa;
        sigaction(sig, NULL, &sa);
        if (sa.sa_handler != SIG_DFL) return;
        sleep_ms(2);
    }
    REQUIRE(!"signal handler never installed");
}

static int can_connect(unsigned port) {
    int fd = raw_connect(port);
    if (fd >= 0) close(fd);
    return fd >= 0;
}

static hp_http_route routes[] = {
    {"GET", "/hello", h_hello, NULL, NULL},
    {"POST", "/echo", h_echo, NULL, NULL},
    {"GET", "/slow", h_slow, NULL, NULL},
};

static void test_drain(void) {
    hp_http_config cfg = {.threads = 2, .routes = routes, .nroutes = 3, .shutdown_grace_ms = 5000};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);
    runner rn = {.srv = srv};
    pthread_t th;
    pthread_create(&th, NULL, run, &rn);
    wait_handler(SIGTERM);

    /* B: an idle keep-alive connection */
    int b = raw_connect(port);
    REQUIRE(b >= 0);
    raw_sends(b, "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n");
    char *resp = raw_read(b, 2000, 1, NULL, NULL);
    CHECK(raw_status(resp) == 200);
    free(resp);
    /* A: an upload in flight (headers and half the body) */
    int a = raw_connect(port);
    REQUIRE(a >= 0);
    raw_sends(a, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n"
                 "Content-Length: 10\r\n\r\n01234");
    sleep_ms(100);

    double t0 = now_s();
    kill(getpid(), SIGTERM);
    /* quiesced: new connections are refused */
    int refused = 0;
    for (int i = 0; i < 100 && !refused; i++) {
        refused = !can_connect(port);
        if (!refused) sleep_ms(10);
    }
    CHECK(refused);
    CHECK(!__atomic_load_n(&rn.done, __ATOMIC_SEQ_CST)); /* still draining: A is in flight */

    raw_sends(b, "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n");
    resp = raw_read(b, 2000, 1, NULL, NULL);
    CHECKF(raw_status(resp) == 503, "%s", resp);
    CHECK(strstr(resp, "\"code\":\"unavailable\"") != NULL);
    CHECK(strcasestr(resp, "\r\nConnection: close\r\n") != NULL);
    free(resp);
    close(b);

    raw_sends(a, "56789");
    resp = raw_read(a, 2000, 1, NULL, NULL);
    CHECKF(raw_status(resp) == 200 && strstr(resp, "\r\n\r\n0123456789"), "%s", resp);
    free(resp);
    close(a);

    pthread_join(th, NULL);
    double dt = now_s() - t0;
    printf("drain finished %.3f s after SIGTERM\n", dt);
    CHECK(rn.ret == 0);
    CHECK(dt < 3.0);
    struct sigaction sa;
    sigaction(SIGTERM, NULL, &sa);
    CHECK(sa.sa_handler == SIG_DFL); /* restored */
    hp_http_stop(srv);
}

typedef struct loader {
    unsigned port;
    int stop;
    int n200, n503, nconn, nother;
} loader;

static void *load(void *arg) {
    loader *l = arg;
    while (!__atomic_load_n(&l->stop, __ATOMIC_SEQ_CST)) {
        http_resp r;
        http_get(l->port, "/slow?ms=5", &r);
        if (r.cc != CURLE_OK)
            l->nconn++;
        else if (r.status == 200)
            __atomic_add_fetch(&l->n200, 1, __ATOMIC_RELAXED); /* the test waits on it */
        else if (r.status == 503 && is_json_error(r.body, r.len, "unavailable"))
            l->n503++;
        else
            l->nother++;
        CURLcode cc = r.cc;
        resp_free(&r);
        if (cc != CURLE_OK) sleep_ms(5); /* refused: the listener is gone */
    }
    return NULL;
}

static void test_under_load(int sig, int second_signal) {
    hp_http_config cfg = {.threads = 4,
                          .routes = routes,
                          .nroutes = 3,
                          .quiet = 1,
                          .shutdown_grace_ms = second_signal ? 20000 : 5000};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    runner rn = {.srv = srv};
    pthread_t th, lt[8];
    loader l[8];
    pthread_create(&th, NULL, run, &rn);
    wait_handler(sig);
    for (int i = 0; i < 8; i++) {
        l[i] = (loader){.port = hp_http_port(srv)};
        pthread_create(&lt[i], NULL, load, &l[i]);
    }
    int fd = -1;
    if (second_signal) {
        /* an upload stalled half-way would hold the drain for the 20 s grace; the second
         * signal must cut that short (a handler already running is still waited for) */
        fd = raw_connect(hp_http_port(srv));
        raw_sends(fd, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 10\r\n\r\n01234");
    }
    /* the signal comes under load: once the loaders have had answers (however slow the
     * machine), not after a fixed time */
    sleep_ms(300);
    for (double w0 = now_s(); now_s() - w0 < 10.0; sleep_ms(10)) {
        int got = 0;
        for (int i = 0; i < 8; i++) got += __atomic_load_n(&l[i].n200, __ATOMIC_RELAXED);
        if (got > 50) break;
    }
    double t0 = now_s();
    kill(getpid(), sig);
    if (second_signal) {
        sleep_ms(300);
        CHECK(!__atomic_load_n(&rn.done, __ATOMIC_SEQ_CST));
        kill(getpid(), sig);
    }
    pthread_join(th, NULL);
    double dt = now_s() - t0;
    for (int i = 0; i < 8; i++) __atomic_store_n(&l[i].stop, 1, __ATOMIC_SEQ_CST);
    int n200 = 0, n503 = 0, nconn = 0, nother = 0;
    for (int i = 0; i < 8; i++) {
        pthread_join(lt[i], NULL);
        n200 += l[i].n200, n503 += l[i].n503, nconn += l[i].nconn, nother += l[i].nother;
    }
    printf("%s under load: drained in %.3f s; %d ok, %d 503, %d connection errors, %d other\n",
           sig == SIGINT ? "SIGINT" : "SIGTERM", dt, n200, n503, nconn, nother);
    CHECK(rn.ret == 0);
    CHECK(n200 > 50);
    CHECK(nother == 0);
    CHECK(dt < 3.0);
    if (fd >= 0) close(fd);
    hp_http_stop(srv);
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    test_drain();
    test_under_load(SIGTERM, 0);
    test_under_load(SIGINT, 1);
    curl_global_cleanup();
    return hp_test_report("http_shutdown");
}
