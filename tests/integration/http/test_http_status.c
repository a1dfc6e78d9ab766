/*
 * test_http_status.c - every status the layer produces (200, 400, 404, 405 + Allow, 413 by
 * Content-Length and by chunked body, 415, 418/500 from handlers), the JSON error shape and
 * escaping, query decoding, headers, HEAD, keep-alive, malformed requests, the log line and
 * requests with too many query parameters.
 */
#include "http_test_util.h"

#include <fcntl.h>

#define MAX_BODY (1u << 20)

static void test_basic(unsigned port) {
    http_resp r;
    char h[256];
    http_get(port, "/hello", &r);
    CHECK(r.status == 200);
    CHECK(r.len == 5 && memcmp(r.body, "hello", 5) == 0);
    CHECK(resp_header(&r, "Content-Type", h, sizeof h) &&
          strcmp(h, "text/plain; charset=utf-8") == 0);
    CHECK(resp_header(&r, "X-Content-Type-Options", h, sizeof h) && strcmp(h, "nosniff") == 0);
    resp_free(&r);

    req_opts head = {.head = 1};
    http_req(port, "/hello", &head, &r);
    CHECK(r.status == 200 && r.len == 0);
    CHECK(resp_header(&r, "Content-Length", h, sizeof h) && strcmp(h, "5") == 0);
    resp_free(&r);

    http_get(port, "/nope", &r);
    CHECK(r.status == 404);
    CHECK(is_json_error(r.body, r.len, "not_found"));
    CHECK(resp_header(&r, "Content-Type", h, sizeof h) && strcmp(h, "application/json") == 0);
    resp_free(&r);

    /* the prefix route /api/x/ + star matches deeper paths; "/api/xy" does not */
    http_get(port, "/api/x/deep/path", &r);
    CHECK(r.status == 200);
    resp_free(&r);
    http_get(port, "/api/xy", &r);
    CHECK(r.status == 404);
    resp_free(&r);
}

static void test_405(unsigned port) {
    http_resp r;
    char h[256];
    req_opts post = {.method = "POST", .body = "x", .len = 1};
    http_req(port, "/hello", &post, &r);
    CHECK(r.status == 405);
    CHECK(is_json_error(r.body, r.len, "method_not_allowed"));
    CHECKF(resp_header(&r, "Allow", h, sizeof h) && strcmp(h, "GET, HEAD") == 0, "Allow: %s",
           resp_header(&r, "Allow", h, sizeof h) ? h : "(none)");
    resp_free(&r);

    req_opts del = {.method = "DELETE"};
    http_req(port, "/both", &del, &r);
    CHECK(r.status == 405);
    CHECKF(resp_header(&r, "Allow", h, sizeof h) && strcmp(h, "GET, POST, HEAD") == 0, "Allow: %s",
           h);
    resp_free(&r);
}

static void test_query(unsigned port) {
    http_resp r;
    http_get(port, "/q?name=a%20b%2Bc+d&x=1", &r);
    CHECK(r.status == 200);
    CHECKF(strstr(r.body, "\"name\":\"a b+c d\"") != NULL, "%s", r.body);
    CHECK(strstr(r.body, "\"nquery\":2") != NULL);
    resp_free(&r);

    http_get(port, "/q?name=a&name=b", &r);
    CHECK(r.status == 400);
    CHECK(is_json_error(r.body, r.len, "duplicate_parameter"));
    resp_free(&r);

    http_get(port, "/q", &r);
    CHECK(r.status == 400 && is_json_error(r.body, r.len, "missing_parameter"));
    resp_free(&r);

    http_get(port, "/q?name", &r); /* a flag without value is the empty string */
    CHECK(r.status == 200 && strstr(r.body, "\"name\":\"\"") != NULL);
    resp_free(&r);
}

static void test_handler_errors(unsigned port) {
    http_resp r;
    http_get(port, "/fail", &r);
    CHECK(r.status == 500);
    CHECK(is_json_error(r.body, r.len, "internal"));
    CHECK(strstr(r.body, "partial") == NULL);
    resp_free(&r);

    http_get(port, "/teapot", &r);
    CHECK(r.status == 418 && is_json_error(r.body, r.len, "teapot"));
    resp_free(&r);

    /* quote, backslash, newline, a lone 0xff byte and <script> must come out as valid JSON */
    http_get(port, "/teapot?msg=%22q%22%5C%0A%FF%3Cs%3E%C3%A9", &r);
    CHECK(r.status == 418);
    CHECK(is_json_error(r.body, r.len, "teapot"));
    cJSON *j = cJSON_ParseWithLength(r.body, r.len);
    cJSON *m =
        cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(j, "error"), "message");
    CHECKF(cJSON_IsString(m) && strcmp(m->valuestring, "\"q\"\\\n\xef\xbf\xbd<s>\xc3\xa9") == 0,
           "%s", r.body);
    CHECK(strstr(r.body, "<") == NULL);
    cJSON_Delete(j);
    resp_free(&r);
}

static void test_bodies(unsigned port) {
    http_resp r;
    char h[256];
    req_opts echo = {
        .ctype = "application/octet-stream", .body = "a\0b\nc", .len = 5, .header = "X-Test: seen"};
    http_req(port, "/echo", &echo, &r);
    CHECK(r.status == 200 && r.len == 5 && memcmp(r.body, "a\0b\nc", 5) == 0);
    CHECK(resp_header(&r, "X-Echo", h, sizeof h) && strcmp(h, "seen") == 0);
    resp_free(&r);

    /* exactly the limit is fine, one more byte is 413 (rejected from Content-Length) */
    char *big = malloc(MAX_BODY + 1);
    memset(big, 'b', MAX_BODY + 1);
    req_opts at = {.ctype = "application/octet-stream", .body = big, .len = MAX_BODY};
    http_req(port, "/echo", &at, &r);
    CHECK(r.status == 200 && r.len == MAX_BODY);
    resp_free(&r);
    req_opts over = {.ctype = "application/octet-stream", .body = big, .len = MAX_BODY + 1};
    http_req(port, "/echo", &over, &r);
    CHECK(r.status == 413 && is_json_error(r.body, r.len, "payload_too_large"));
    resp_free(&r);
    free(big);

    /* an announced 1 GB body is refused before anything is sent */
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_sends(fd, "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: 1000000000\r\n"
                  "Content-Type: application/octet-stream\r\n\r\n");
    double t0 = now_s();
    char *raw = raw_read(fd, 3000, 1, NULL, NULL);
    CHECKF(raw_status(raw) == 413, "%.80s", raw);
    CHECK(now_s() - t0 < 2.5); /* not after raw_read's 3 s wait for a body never sent */
    CHECK(strstr(raw, "payload_too_large") != NULL);
    free(raw);
    close(fd);

    /* chunked: under the limit echoes, over the limit is discarded and answered 413 at the end */
    req_opts ch = {.ctype = "application/octet-stream", .chunked_len = 300000};
    http_req(port, "/echo", &ch, &r);
    CHECK(r.status == 200 && r.len == 300000);
    resp_free(&r);
    req_opts chbig = {.ctype = "application/octet-stream", .chunked_len = 3 * MAX_BODY};
    http_req(port, "/echo", &chbig, &r);
    CHECKF(r.status == 413 && is_json_error(r.body, r.len, "payload_too_large"), "status %ld cc %d",
           r.status, r.cc);
    resp_free(&r);
}

static void test_415(unsigned port) {
    http_resp r;
    req_opts bad = {.ctype = "text/plain", .body = "hi", .len = 2};
    http_req(port, "/png", &bad, &r);
    CHECK(r.status == 415 && is_json_error(r.body, r.len, "unsupported_media_type"));
    resp_free(&r);
    req_opts none = {.body = "hi", .len = 2, .header = "Content-Type:"};
    http_req(port, "/png", &none, &r);
    CHECK(r.status == 415);
    resp_free(&r);
    req_opts good = {.ctype = "Image/PNG; q=1", .body = "\x89PNG", .len = 4};
    http_req(port, "/png", &good, &r);
    CHECK(r.status == 200 && strcmp(r.body, "{\"bytes\":4}") == 0);
    resp_free(&r);
}

static void test_raw(unsigned port) {
    /* keep-alive: two requests on one connection */
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_sends(fd, "GET /hello HTTP/1.1\r\nHost: x\r\n\r\n");
    char *a = raw_read(fd, 2000, 1, NULL, NULL);
    CHECK(raw_status(a) == 200);
    raw_sends(fd, "GET /nope HTTP/1.1\r\nHost: x\r\n\r\n");
    char *b = raw_read(fd, 2000, 1, NULL, NULL);
    CHECK(raw_status(b) == 404 && strstr(b, "\"not_found\"") != NULL);
    free(a);
    free(b);
    close(fd);

    /* two Content-Length headers: differing ones are refused (the body's end is ambiguous, where
     * MHD took the first), the same value twice is read once */
    static const struct {
        const char *lengths;
        int status;
    } cls[] = {{"Content-Length: 5\r\nContent-Length: 99", 400},
               {"Content-Length: 99\r\ncontent-length: 5", 400},
               {"Content-Length: 5\r\nContent-Length: 5", 200}};
    for (size_t i = 0; i < sizeof cls / sizeof cls[0]; i++) {
        char req[256];
        snprintf(req, sizeof req,
                 "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n%s\r\n\r\nhello",
                 cls[i].lengths);
        fd = raw_connect(port);
        REQUIRE(fd >= 0);
        raw_sends(fd, req);
        char *resp = raw_read(fd, 3000, 1, NULL, NULL);
        int st = raw_status(resp);
        CHECKF(st == cls[i].status && (st != 400 || strstr(resp, "conflicting Content-Length")) &&
                   (st != 200 || strstr(resp, "\r\n\r\nhello")),
               "%s: %.200s", cls[i].lengths, resp);
        free(resp);
        close(fd);
    }

    /* malformed requests: MHD answers or closes; the server must survive and not leak */
    const char *bad[] = {
        "GARBAGE\r\n\r\n",
        "GET /hello HTTP/1.1\r\nNoColonHere\r\n\r\n",
        "GET /hello HTTP/9.9\r\nHost: x\r\n\r\n",
        "POST /echo HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n",
        "POST /echo HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\nxx\r\n0\r\n\r\n",
        ("POST /form HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data\r\n"
         "Content-Length: 5\r\n\r\nhello"),
        "\r\n\r\n\r\n",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        fd = raw_connect(port);
        REQUIRE(fd >= 0);
        raw_sends(fd, bad[i]);
        shutdown(fd, SHUT_WR);
        char *resp = raw_read(fd, 2000, 0, NULL, NULL);
        int st = raw_status(resp);
        CHECKF(st == 0 || (st >= 400 && st < 600), "case %zu: %.60s", i, resp);
        free(resp);
        close(fd);
    }
    /* a header block over MHD's memory limit */
    fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_sends(fd, "GET /hello HTTP/1.1\r\nHost: x\r\nX-Big: ");
    char *pad = malloc(64 * 1024);
    memset(pad, 'a', 64 * 1024);
    raw_send(fd, pad, 64 * 1024);
    free(pad);
    raw_sends(fd, "\r\n\r\n");
    char *resp = raw_read(fd, 2000, 0, NULL, NULL);
    CHECKF(raw_status(resp) >= 400 || resp[0] == '\0', "%.60s", resp);
    free(resp);
    close(fd);

    http_resp r;
    http_get(port, "/hello", &r);
    CHECK(r.status == 200);
    resp_free(&r);
}

/* The per-request log line: "METHOD PATH STATUS BYTESB MICROSus". */
static void test_log_line(unsigned port) {
    char tmpl[] = "/tmp/hp_http_logXXXXXX";
    int tfd = mkstemp(tmpl);
    REQUIRE(tfd >= 0);
    fflush(stderr);
    int saved = dup(2);
    dup2(tfd, 2);
    http_resp r;
    http_get(port, "/hello", &r);
    resp_free(&r);
    http_get(port, "/nope%0Aforged", &r);
    resp_free(&r);
    req_opts forged = {.method = "G\x1b[2J\rET"}; /* a method with a terminal escape and a CR */
    http_req(port, "/hello", &forged, &r);
    resp_free(&r);
    /* The completion callback logs each line after its response is sent: wait for all three. */
    char buf[4096] = "";
    for (double t0 = now_s(); now_s() - t0 < 5.0; sleep_ms(5)) {
        ssize_t n = pread(tfd, buf, sizeof buf - 1, 0);
        buf[n > 0 ? n : 0] = '\0';
        if (strstr(buf, "GET /hello ") && strstr(buf, " 404 ") && strstr(buf, " /hello 405 "))
            break;
    }
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    close(tfd);
    unlink(tmpl);
    unsigned long long us = 0;
    int bytes = 0, st = 0;
    char *line = strstr(buf, "GET /hello ");
    CHECKF(line && sscanf(line, "GET /hello %d %dB %lluus", &st, &bytes, &us) == 3 && st == 200 &&
               bytes == 5,
           "log: %s", buf);
    CHECKF(strstr(buf, "GET /nope\\x0aforged 404 ") != NULL, "log: %s", buf);
    CHECKF(strstr(buf, "G\\x1b[2J\\x0dET /hello 405 ") != NULL && !strchr(buf, '\x1b'), "log: %s",
           buf);
    fputs(buf, stderr);
}

/* GET /q?name=x&p1=V&...: n query parameters in all, each value V of vlen bytes, sent raw. */
static char *many_params_request(int n, int vlen) {
    size_t cap = 64 + (16 + (size_t)vlen) * (size_t)n, len = 0;
    char *req = malloc(cap);
    len += (size_t)snprintf(req + len, cap - len, "GET /q?name=x");
    for (int i = 1; i < n; i++)
        len += (size_t)snprintf(req + len, cap - len, "&p%d=%0*d", i, vlen, 0);
    snprintf(req + len, cap - len, " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    return req;
}

/* At most 128 query parameters (129 are a 400) in a request target of at most 8192 bytes
 * (longer is a 414). Requests far beyond either, which libmicrohttpd cannot hold in a
 * connection's pool (it drops them and its 431 never leaves), end the connection within about
 * a second rather than at the 60 s request limit, and nothing of them stays. */
static void test_many_params(unsigned port) {
    static const struct {
        int n, vlen, status;
    } rows[] = {{128, 1, 200},  {129, 1, 400},  {400, 1, 400}, {1000, 1, 0}, {3000, 1, 0},
                {128, 56, 200}, {100, 90, 414}, {240, 80, 0},  {150, 150, 0}};
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        int fd = raw_connect(port);
        REQUIRE(fd >= 0);
        char *req = many_params_request(rows[i].n, rows[i].vlen);
        raw_sends(fd, req);
        double t0 = now_s();
        int closed = 0;
        char *resp = raw_read(fd, 10000, rows[i].status != 0, &closed, NULL);
        double dt = now_s() - t0;
        int st = raw_status(resp);
        if (rows[i].status) {
            CHECKF(st == rows[i].status, "%d parameters of %d bytes: status %d", rows[i].n,
                   rows[i].vlen, st);
            if (st == 400)
                CHECKF(strstr(resp, "\"bad_request\"") && strstr(resp, "more than 128 query"),
                       "%d parameters: %.200s", rows[i].n, resp);
            if (st == 414)
                CHECKF(strstr(resp, "\"uri_too_long\"") && strstr(resp, "longer than 8192"),
                       "%d parameters of %d bytes: %.200s", rows[i].n, rows[i].vlen, resp);
        } else {
            CHECKF(closed && dt < 3.0,
                   "%d parameters of %d bytes: closed %d after %.2f s, status %d", rows[i].n,
                   rows[i].vlen, closed, dt, st);
        }
        free(resp);
        free(req);
        close(fd);
    }
    /* at the limits, with a 100 kB body sent with the headers (it takes half of the pool) */
    enum { BODY = 100000 };
    char *req = many_params_request(128, 56);
    char *line_end = strstr(req, " HTTP/1.1");
    REQUIRE(line_end);
    *line_end = 0;
    char head[9000];
    snprintf(head, sizeof head,
             "POST /echo%s HTTP/1.1\r\nHost: x\r\nContent-Type: application/octet-stream\r\n"
             "Content-Length: %zu\r\nConnection: close\r\n\r\n",
             req + 6, (size_t)BODY);
    size_t hl = strlen(head);
    char *whole = malloc(hl + BODY);
    REQUIRE(whole);
    memcpy(whole, head, hl);
    memset(whole + hl, 'b', BODY);
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_send(fd, whole, hl + BODY);
    char *resp = raw_read(fd, 10000, 1, NULL, NULL);
    CHECKF(raw_status(resp) == 200, "a POST at the limits with its body: %.120s", resp);
    free(resp);
    close(fd);
    free(whole);
    free(req);
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    hp_http_route routes[] = {
        {"GET", "/hello", h_hello, NULL, NULL},
        {"GET", "/q", h_query, NULL, NULL},
        {"POST", "/echo", h_echo, NULL, NULL},
        {"POST", "/png", h_png, NULL, "image/png,image/jpeg"},
        {"GET", "/fail", h_fail, NULL, NULL},
        {"GET", "/teapot", h_teapot, NULL, NULL},
        {"POST", "/form", h_form, NULL, NULL},
        {"GET", "/both", h_hello, NULL, NULL},
        {"POST", "/both", h_echo, NULL, NULL},
        {"GET", "/api/x/*", h_hello, NULL, NULL},
    };
    hp_http_config cfg = {.threads = 2,
                          .max_body = MAX_BODY,
                          .routes = routes,
                          .nroutes = sizeof routes / sizeof routes[0],
                          .quiet = 0};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);
    REQUIRE(port > 0);

    test_basic(port);
    test_405(port);
    test_query(port);
    test_handler_errors(port);
    test_bodies(port);
    test_415(port);
    test_raw(port);
    test_log_line(port);
    test_many_params(port);

    /* the dropped requests are no longer in flight: stopping does not wait out the grace */
    double t_stop = now_s();
    hp_http_stop(srv);
    CHECKF(now_s() - t_stop < 3.0, "stop took %.2f s", now_s() - t_stop);
    hp_http_stop(NULL);

    /* start-up errors come back as messages */
    char err[256] = "";
    hp_http_config badcfg = {.listen = "nonsense"};
    CHECK(hp_http_start(&badcfg, err, sizeof err) == NULL && strstr(err, "HOST:PORT"));
    hp_http_route badroute[] = {{"GET", "relative", h_hello, NULL, NULL}};
    hp_http_config badcfg2 = {.listen = "127.0.0.1:0", .routes = badroute, .nroutes = 1};
    CHECK(hp_http_start(&badcfg2, err, sizeof err) == NULL && strstr(err, "route 0"));

    curl_global_cleanup();
    return hp_test_report("http_status");
}
