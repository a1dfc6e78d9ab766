/*
 * fuzz_http.c - libFuzzer target for the request parsing paths of the HTTP layer (api/http.h):
 * the request line and headers, query strings (percent-decoding, duplicates, %00), raw bodies
 * and form bodies (multipart/form-data and urlencoded, parsed by libmicrohttpd's post
 * processor feeding hp_http's field collector), and the pose and part-list parsers the /render
 * route applies to query values. The parsing functions take a live MHD connection, so each
 * input is sent as raw bytes over loopback to an in-process server (started once, port 0); the
 * handlers check what hp_http hands them (counts, lengths, NUL termination, limits) and the
 * client checks that the answer is an HTTP status line (or nothing when the request never
 * completed). Every 64th input the server must still answer a plain GET within 8 s.
 * Built with -DHP_FUZZ_REPLAY it replays files instead (ctest runs it over corpus/).
 */
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "hp_pose.h"
#include "http.h"

#define EXPECT(cond)                                                                               \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "fuzz_http: %s:%d: %s\n", __FILE__, __LINE__, #cond);                  \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

#define MAX_BODY (64 * 1024)
#define MAX_FIELDS 16
#define MAX_FIELD_BYTES 4096

static hp_http_server *server;
static unsigned port;

static void check_query(const hp_http_request *req) {
    for (size_t i = 0; i < req->nquery; i++) {
        const hp_http_param *p = &req->query[i];
        EXPECT(p->name && p->value && p->value[p->value_len] == 0);
        size_t count = 0;
        EXPECT(hp_http_query(req, p->name, &count) != NULL && count >= 1 && count <= req->nquery);
    }
    const char *pose = hp_http_query(req, "pose", NULL);
    if (pose) {
        hp_pose ps;
        char err[256] = "";
        int rc = hp_pose_parse(pose, 130, &ps, err, sizeof err);
        EXPECT(rc == 0 || (rc < 0 && err[0]));
        if (rc == 0) EXPECT(ps.view >= 0 && ps.view < 130);
        for (int p = 1; rc == 0 && p < HP_NPARTS; p++)
            EXPECT(ps.setting[p] >= 0 && ps.setting[p] < hp_hand_nsettings(p));
    }
    const char *parts = hp_http_query(req, "parts", NULL);
    if (parts) {
        unsigned mask = 0;
        char err[256] = "";
        int rc = hp_parts_parse(parts, &mask, err, sizeof err);
        EXPECT(rc == 0 ? mask < (1u << HP_NPARTS) : err[0] != 0);
    }
}

static int on_get(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    EXPECT(req->method && req->path && req->target && req->route);
    check_query(req);
    return hp_http_set_body_copy(resp, "text/plain", "ok", 2);
}

static int on_post(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    check_query(req);
    EXPECT(req->nfields <= MAX_FIELDS);
    for (size_t i = 0; i < req->nfields; i++) {
        const hp_http_field *f = &req->fields[i];
        EXPECT(f->name && f->data && f->size <= MAX_FIELD_BYTES && f->data[f->size] == 0);
        size_t count = 0;
        EXPECT(hp_http_field_get(req, f->name, &count) != NULL && count >= 1);
    }
    if (req->body) EXPECT(req->body_len <= MAX_BODY && req->body[req->body_len] == 0);
    if (req->nfields == 0 && !req->body)
        return hp_http_error(resp, 400, "missing_field", "no %s", "field");
    return hp_http_set_body_copy(resp, "text/plain", "ok", 2);
}

static void start(void) {
    static const hp_http_route routes[] = {
        {"GET", "/q", on_get, NULL, NULL},
        {"GET", "/static/*", on_get, NULL, NULL},
        {"POST", "/form", on_post, NULL, "multipart/form-data,application/x-www-form-urlencoded"},
        {"POST", "/raw", on_post, NULL, NULL},
    };
    hp_http_config cfg = {.listen = "127.0.0.1:0",
                          .threads = 2,
                          .idle_timeout_s = 2,
                          .request_timeout_ms = 3000,
                          .shutdown_grace_ms = 100,
                          .max_body = MAX_BODY,
                          .max_fields = MAX_FIELDS,
                          .max_field_bytes = MAX_FIELD_BYTES,
                          .routes = routes,
                          .nroutes = sizeof routes / sizeof *routes,
                          .quiet = 1};
    char err[256];
    server = hp_http_start(&cfg, err, sizeof err);
    if (!server) fprintf(stderr, "fuzz_http: %s\n", err);
    EXPECT(server);
    port = hp_http_port(server);
}

/* The first answer is complete: headers and Content-Length bytes of body. */
static int answer_complete(const char *a, size_t n) {
    const char *end = NULL;
    for (size_t i = 0; i + 3 < n && !end; i++)
        if (memcmp(a + i, "\r\n\r\n", 4) == 0) end = a + i + 4;
    if (!end) return 0;
    for (const char *p = a; p + 15 < end; p++)
        if (strncasecmp(p, "\r\ncontent-length:", 17) == 0)
            return (size_t)(end - a) + strtoul(p + 17, NULL, 10) <= n;
    return 0;
}

static void set_timeout(int fd, long ms) {
    struct timeval tv = {ms / 1000, (ms % 1000) * 1000};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
}

/*
 * Sends the bytes, half-closes, reads the first answer; returns its length. An incomplete
 * request keeps the connection waiting for more (until the server's idle timeout): after
 * 300 ms without a byte the client gives up on it; liveness is what the periodic ping checks.
 */
/*
 * A socket connected to the server. A connect can fail for no fault of the server's: the
 * fuzzer's own timer signal interrupts it (EINTR), or a loaded machine times it out (once in
 * CI beside the other tests). So each failure is tried again on a new socket, and only a
 * server that takes no connection for about 10 s is a finding.
 */
static int connect_server(void) {
    struct sockaddr_in sa = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    for (int tries = 0; tries < 50; tries++) {
        int fd = socket(AF_INET, SOCK_STREAM, 0);
        EXPECT(fd >= 0);
        struct timeval ctv = {0, 100000}; /* the connect's own timeout */
        setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &ctv, sizeof ctv);
        if (connect(fd, (struct sockaddr *)&sa, sizeof sa) == 0) return fd;
        int e = errno;
        close(fd);
        if (tries == 49) fprintf(stderr, "fuzz_http: connect: %s\n", strerror(e));
        usleep(100000);
    }
    return -1;
}

static size_t exchange(const uint8_t *data, size_t size, char *out, size_t outcap) {
    int fd = connect_server();
    EXPECT(fd >= 0);
    struct timeval stv = {8, 0};
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &stv, sizeof stv);
    set_timeout(fd, 300);
    for (size_t off = 0; off < size;) {
        ssize_t w = send(fd, data + off, size - off, MSG_NOSIGNAL);
        if (w <= 0) break; /* the server may close early (413, malformed request) */
        off += (size_t)w;
    }
    shutdown(fd, SHUT_WR);
    size_t n = 0;
    while (n < outcap && !answer_complete(out, n)) {
        ssize_t r = recv(fd, out + n, outcap - n, 0);
        if (r <= 0) break; /* closed, reset, or no more for now */
        n += (size_t)r;
        set_timeout(fd, 50);
    }
    close(fd);
    return n;
}

static void check_answer(const char *a, size_t n) {
    if (n == 0) return; /* the request never completed: the server closed without a status */
    EXPECT(n >= 12 && memcmp(a, "HTTP/1.", 7) == 0 && a[8] == ' ');
    for (int k = 9; k < 12; k++) EXPECT(a[k] >= '0' && a[k] <= '9');
    EXPECT(a[9] >= '1' && a[9] <= '5');
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    static char answer[1 << 16];
    static unsigned long runs;
    if (!server) start();
    if (size > 2 * MAX_BODY) return 0;
    check_answer(answer, exchange(data, size, answer, sizeof answer));
    /* Still serving? An input may rightly get no answer, so a server that answers nothing would
     * pass check_answer: replaying the corpus asks after every file, fuzzing every 64th. */
#ifdef HP_FUZZ_REPLAY
    const unsigned long ping_every = 1;
#else
    const unsigned long ping_every = 64;
#endif
    if (++runs % ping_every == 0) {
        static const char ping[] = "GET /q?x=1 HTTP/1.1\r\nHost: h\r\nConnection: close\r\n\r\n";
        size_t n = 0;
        for (int tries = 0; tries < 25 && n == 0; tries++) /* 25 x 300 ms: a hang is a finding */
            n = exchange((const uint8_t *)ping, sizeof ping - 1, answer, sizeof answer);
        EXPECT(n >= 12 && memcmp(answer + 9, "200", 3) == 0);
    }
    return 0;
}

#ifdef HP_FUZZ_REPLAY
#include "fuzz_replay.h"
int main(int argc, char **argv) {
    int rc = fuzz_replay_main("fuzz_http", argc, argv);
    hp_http_stop(server);
    return rc;
}
#endif
