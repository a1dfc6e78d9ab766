/*
 * http_test_util.h - shared pieces of the HTTP integration tests: test routes, a libcurl client
 * and raw-socket helpers for the cases curl will not produce (slow clients, malformed requests).
 * Everything here is static to each test program; responses are freed with resp_free.
 */
#ifndef HTTP_TEST_UTIL_H
#define HTTP_TEST_UTIL_H

#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* strcasestr */
#endif
#include "hp_test.h"
#include "http.h"
#include "metrics.h"
#include "static.h"

#include <arpa/inet.h>
#include <cjson/cJSON.h>
#include <curl/curl.h>
#include <errno.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define UNUSED __attribute__((unused))

static UNUSED double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

static UNUSED void sleep_ms(unsigned ms) {
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) && errno == EINTR) {
    }
}

/* The sum of every http_requests_total sample of m, polled until it reaches want or 5 s pass:
 * the server counts a request in its completion callback, which may run after the client has
 * read the whole response, so a fixed sleep would race on a loaded machine. */
static UNUSED double wait_requests_total(hp_metrics *m, double want) {
    double total = 0;
    for (double t0 = now_s(); now_s() - t0 < 5.0; sleep_ms(5)) {
        char *text = hp_metrics_render(m, NULL);
        total = 0;
        for (const char *p = text; p && (p = strstr(p, "\nhttp_requests_total{")); p++)
            total += strtod(strchr(p, '}') + 2, NULL);
        free(text);
        if (total >= want) break;
    }
    return total;
}

/* ---- test routes ----------------------------------------------------------------------- */

static UNUSED int h_hello(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    (void)user;
    return hp_http_set_body_copy(resp, "text/plain; charset=utf-8", "hello", 5);
}

/* ?name=X -> {"name":"X"}; a duplicated name is 400, as product handlers should do. */
static UNUSED int h_query(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    size_t n = 0;
    const char *v = hp_http_query(req, "name", &n);
    if (n > 1)
        return hp_http_error(resp, 400, "duplicate_parameter", "parameter 'name' given %zu times",
                             n);
    if (!v) return hp_http_error(resp, 400, "missing_parameter", "parameter 'name' is required");
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "name", v);
    cJSON_AddNumberToObject(o, "nquery", (double)req->nquery);
    char *s = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    return hp_http_set_body(resp, "application/json", s, strlen(s));
}

/* Echoes the raw body with its content type; X-Test request header comes back as X-Echo. */
static UNUSED int h_echo(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    const char *x = hp_http_header(req, "x-test");
    if (x) hp_http_add_header(resp, "X-Echo", x);
    if (req->fields) return hp_http_error(resp, 400, "unexpected_form", "raw body expected");
    return hp_http_set_body_copy(resp,
                                 req->content_type ? req->content_type : "application/octet-stream",
                                 req->body ? (const void *)req->body : "", req->body_len);
}

static UNUSED int h_png(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    char buf[64];
    int n = snprintf(buf, sizeof buf, "{\"bytes\":%zu}", req->body_len);
    return hp_http_set_body_copy(resp, "application/json", buf, (size_t)n);
}

static UNUSED int h_fail(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    (void)user;
    hp_http_set_body_copy(resp, "text/plain", "partial", 7); /* must not leak out */
    return -1;
}

static UNUSED int h_teapot(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    const char *m = hp_http_query(req, "msg", NULL);
    return hp_http_error(resp, 418, "teapot", "%s", m ? m : "short and stout");
}

/* multipart: field "name" required, file "image" optional. */
static UNUSED int h_form(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    size_t n = 0;
    const hp_http_field *name = hp_http_field_get(req, "name", &n);
    if (!name) return hp_http_error(resp, 400, "missing_field", "field 'name' is required");
    if (n > 1)
        return hp_http_error(resp, 400, "duplicate_field", "field 'name' given %zu times", n);
    const hp_http_field *img = hp_http_field_get(req, "image", NULL);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "name", (const char *)name->data);
    cJSON_AddNumberToObject(o, "nfields", (double)req->nfields);
    if (img) {
        cJSON_AddNumberToObject(o, "image_bytes", (double)img->size);
        cJSON_AddStringToObject(o, "filename", img->filename ? img->filename : "");
        cJSON_AddStringToObject(o, "image_type", img->content_type ? img->content_type : "");
        unsigned sum = 0;
        for (size_t i = 0; i < img->size; i++) sum = sum * 31u + img->data[i];
        cJSON_AddNumberToObject(o, "image_hash", (double)sum);
    }
    char *s = cJSON_PrintUnformatted(o);
    cJSON_Delete(o);
    return hp_http_set_body(resp, "application/json", s, strlen(s));
}

static UNUSED int h_slow(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)user;
    const char *ms = hp_http_query(req, "ms", NULL);
    sleep_ms(ms ? (unsigned)atoi(ms) : 100);
    return hp_http_set_body_copy(resp, "text/plain", "slow", 4);
}

/* ---- libcurl client -------------------------------------------------------------------- */

typedef struct http_resp {
    long status;
    CURLcode cc;
    char *body;
    size_t len;
    char *headers;
    size_t hlen;
} http_resp;

static UNUSED void resp_free(http_resp *r) {
    free(r->body);
    free(r->headers);
    memset(r, 0, sizeof *r);
}

typedef struct sink {
    char *buf;
    size_t len;
} sink;

static size_t append_cb(char *p, size_t sz, size_t n, void *ud) {
    sink *s = ud;
    size_t add = sz * n;
    char *nb = realloc(s->buf, s->len + add + 1);
    if (!nb) return 0;
    memcpy(nb + s->len, p, add);
    s->len += add;
    nb[s->len] = '\0';
    s->buf = nb;
    return add;
}

typedef struct upload {
    size_t left;
} upload;

static size_t upload_cb(char *p, size_t sz, size_t n, void *ud) {
    upload *u = ud;
    size_t k = sz * n < u->left ? sz * n : u->left;
    memset(p, 'x', k);
    u->left -= k;
    return k;
}

typedef struct req_opts {
    const char *method; /* NULL = GET, or POST if body */
    const char *ctype;  /* Content-Type */
    const void *body;
    size_t len;
    size_t chunked_len; /* > 0: send this many 'x' bytes chunked */
    const char *header; /* one extra request header */
    curl_mime *mime;
    int path_as_is;
    int head;
} req_opts;

static UNUSED int http_req(unsigned port, const char *path, const req_opts *o, http_resp *out) {
    memset(out, 0, sizeof *out);
    CURL *c = curl_easy_init();
    if (!c) return -1;
    char url[4096];
    snprintf(url, sizeof url, "http://127.0.0.1:%u%s", port, path);
    sink b = {0}, h = {0};
    struct curl_slist *hl = NULL;
    upload up = {0};
    curl_easy_setopt(c, CURLOPT_URL, url);
    curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, append_cb);
    curl_easy_setopt(c, CURLOPT_WRITEDATA, &b);
    curl_easy_setopt(c, CURLOPT_HEADERFUNCTION, append_cb);
    curl_easy_setopt(c, CURLOPT_HEADERDATA, &h);
    curl_easy_setopt(c, CURLOPT_TIMEOUT, 20L);
    curl_easy_setopt(c, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(c, CURLOPT_NOPROXY, "*");
    if (o && o->path_as_is) curl_easy_setopt(c, CURLOPT_PATH_AS_IS, 1L);
    if (o && o->head) curl_easy_setopt(c, CURLOPT_NOBODY, 1L);
    if (o && o->ctype) {
        char hdr[512];
        snprintf(hdr, sizeof hdr, "Content-Type: %s", o->ctype);
        hl = curl_slist_append(hl, hdr);
    }
    if (o && o->header) hl = curl_slist_append(hl, o->header);
    if (o && o->mime) curl_easy_setopt(c, CURLOPT_MIMEPOST, o->mime);
    if (o && o->body) {
        curl_easy_setopt(c, CURLOPT_POSTFIELDS, o->body);
        curl_easy_setopt(c, CURLOPT_POSTFIELDSIZE_LARGE, (curl_off_t)o->len);
    }
    if (o && o->chunked_len) {
        up.left = o->chunked_len;
        curl_easy_setopt(c, CURLOPT_POST, 1L);
        curl_easy_setopt(c, CURLOPT_READFUNCTION, upload_cb);
        curl_easy_setopt(c, CURLOPT_READDATA, &up);
        hl = curl_slist_append(hl, "Transfer-Encoding: chunked");
        hl = curl_slist_append(hl, "Expect:");
    }
    if (o && o->method) curl_easy_setopt(c, CURLOPT_CUSTOMREQUEST, o->method);
    if (hl) curl_easy_setopt(c, CURLOPT_HTTPHEADER, hl);
    out->cc = curl_easy_perform(c);
    curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &out->status);
    out->body = b.buf ? b.buf : calloc(1, 1);
    out->len = b.len;
    out->headers = h.buf ? h.buf : calloc(1, 1);
    out->hlen = h.len;
    curl_slist_free_all(hl);
    curl_easy_cleanup(c);
    return out->cc == CURLE_OK ? 0 : -1;
}

static UNUSED int http_get(unsigned port, const char *path, http_resp *out) {
    return http_req(port, path, NULL, out);
}

/* Value of response header `name` (last occurrence) copied into buf, or NULL. */
static UNUSED const char *resp_header(const http_resp *r, const char *name, char *buf,
                                      size_t buflen) {
    const char *p = r->headers, *found = NULL;
    size_t nlen = strlen(name);
    while (p && *p) {
        const char *eol = strstr(p, "\r\n");
        if (!eol) break;
        if (strncasecmp(p, name, nlen) == 0 && p[nlen] == ':') {
            const char *v = p + nlen + 1;
            while (*v == ' ') v++;
            size_t n = (size_t)(eol - v) < buflen - 1 ? (size_t)(eol - v) : buflen - 1;
            memcpy(buf, v, n);
            buf[n] = '\0';
            found = buf;
        }
        p = eol + 2;
    }
    return found;
}

/* Checks the body is exactly {"error":{"code":code,"message":string}}. */
static UNUSED int is_json_error(const char *body, size_t len, const char *code) {
    const char *end = NULL;
    /* cJSON 1.7.15 wants the terminator inside the length when it must be NUL-terminated */
    cJSON *j = cJSON_ParseWithLengthOpts(body, len + 1, &end, 1);
    int ok = 0;
    if (j && cJSON_IsObject(j) && cJSON_GetArraySize(j) == 1) {
        cJSON *e = cJSON_GetObjectItemCaseSensitive(j, "error");
        cJSON *c = e ? cJSON_GetObjectItemCaseSensitive(e, "code") : NULL;
        cJSON *m = e ? cJSON_GetObjectItemCaseSensitive(e, "message") : NULL;
        ok = cJSON_IsObject(e) && cJSON_GetArraySize(e) == 2 && cJSON_IsString(c) &&
             cJSON_IsString(m) && (!code || strcmp(c->valuestring, code) == 0);
    }
    cJSON_Delete(j);
    return ok;
}

/* ---- raw sockets ----------------------------------------------------------------------- */

static UNUSED int raw_connect(unsigned port) {
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    struct sockaddr_in sa = {.sin_family = AF_INET, .sin_port = htons((uint16_t)port)};
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, (struct sockaddr *)&sa, sizeof sa)) {
        close(fd);
        return -1;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

static UNUSED int raw_send(int fd, const void *data, size_t len) {
    const char *p = data;
    while (len) {
        ssize_t n = send(fd, p, len, MSG_NOSIGNAL);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return -1;
        p += n;
        len -= (size_t)n;
    }
    return 0;
}

static UNUSED int raw_sends(int fd, const char *s) {
    return raw_send(fd, s, strlen(s));
}

/* Reads until the peer closes, or `timeout_ms` passes, or (if stop_at_response) one full
 * response with Content-Length has arrived. Returns a malloc'd NUL-terminated buffer;
 * *closed = 1 if the peer closed (EOF or reset). */
static UNUSED char *raw_read(int fd, int timeout_ms, int stop_at_response, int *closed,
                             size_t *lenp) {
    size_t len = 0, cap = 4096;
    char *buf = malloc(cap);
    double deadline = now_s() + timeout_ms / 1000.0;
    if (closed) *closed = 0;
    for (;;) {
        if (stop_at_response) {
            buf[len] = '\0';
            const char *he = strstr(buf, "\r\n\r\n");
            if (he) {
                const char *cl = strcasestr(buf, "\r\nContent-Length:");
                size_t want = cl && cl < he ? (size_t)strtoul(cl + 17, NULL, 10) : 0;
                if (len >= (size_t)(he + 4 - buf) + want) break;
            }
        }
        int left = (int)((deadline - now_s()) * 1000);
        if (left <= 0) break;
        struct pollfd p = {.fd = fd, .events = POLLIN};
        if (poll(&p, 1, left) <= 0) continue;
        if (len + 1024 >= cap) buf = realloc(buf, cap *= 2);
        ssize_t n = recv(fd, buf + len, cap - len - 1, 0);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            if (closed) *closed = 1;
            break;
        }
        len += (size_t)n;
    }
    buf[len] = '\0';
    if (lenp) *lenp = len;
    return buf;
}

static UNUSED int raw_status(const char *resp) {
    int st = 0;
    if (sscanf(resp, "HTTP/1.%*d %d", &st) != 1) return 0;
    return st;
}

static UNUSED hp_http_server *start_server(hp_http_config *cfg) {
    char err[256] = "";
    if (!cfg->listen) cfg->listen = "127.0.0.1:0";
    hp_http_server *srv = hp_http_start(cfg, err, sizeof err);
    if (!srv) fprintf(stderr, "hp_http_start: %s\n", err);
    return srv;
}

#endif
