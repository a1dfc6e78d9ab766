/*
 * http.c - see http.h. One request's life: the URI log callback allocates its state (so it
 * exists even if the request never reaches a handler), the access handler validates it on its
 * first call (404/405/413/415/503 are answered before the body is read), collects the body on
 * upload calls and runs the handler on the last call; NOTIFY_COMPLETED logs, counts and frees.
 * A watchdog thread cuts connections whose current request exceeds request_timeout_ms, because
 * MHD's own timeout only measures inactivity and a client trickling bytes never trips it.
 */
#define _GNU_SOURCE /* pipe2, strcasestr */
#include "http.h"
#include "metrics.h"
#include "utf8.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <netdb.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <microhttpd.h>

#define DEFAULT_LISTEN "127.0.0.1:8080"
#define DEFAULT_MAX_BODY ((size_t)16 << 20)
#define DEFAULT_MAX_CONNECTIONS 1024u
#define DEFAULT_IDLE_S 15u
#define DEFAULT_REQUEST_MS 60000u
#define DEFAULT_GRACE_MS 10000u
#define DEFAULT_MAX_FIELDS 64u
/* Query parameters per request, more is a 400, and request-target bytes, more is a 414. Within
 * both, libmicrohttpd holds a request's target and its parameter records in the connection's
 * memory pool (32 KiB) even when a large body arrives with the headers and takes half of it
 * (measured: about 250 parameters fit then); beyond them it may not, and then drops the request
 * (see on_uri). */
#define MAX_PARAMS 128u
#define MAX_TARGET 8192u
#define JSON_TYPE "application/json"

typedef struct route_i {
    char *method, *path, *accept;
    hp_http_handler handler;
    void *user;
    size_t prefix_len; /* 0: exact match; else length of the prefix before '*' */
} route_i;

/* A live connection, known to the watchdog. */
typedef struct req_state req_state;

typedef struct conn_node {
    struct conn_node *prev, *next;
    int fd;
    uint64_t start_ns; /* start of the current request (or of the connection) */
    int cut;
    int in_handler;     /* the watchdog does not count the handler's own time */
    req_state *pending; /* the request from its URI callback to its completion */
} conn_node;

struct hp_http_server {
    struct MHD_Daemon *daemon;
    route_i *routes;
    size_t nroutes;
    hp_metrics *metrics;
    size_t max_body, max_fields, max_field_bytes;
    size_t max_bodies;
    atomic_size_t bodies; /* body bytes received by the requests alive now */
    uint64_t request_timeout_ns;
    unsigned grace_ms;
    int quiet;
    unsigned port;
    atomic_int draining;
    atomic_long active; /* requests between URI callback and NOTIFY_COMPLETED */

    pthread_mutex_t lock; /* guards conns and watchdog_stop */
    pthread_cond_t cond;
    conn_node *conns;
    int watchdog_stop, watchdog_started;
    pthread_t watchdog;
};

typedef struct hp_hdr {
    char *name, *value;
} hp_hdr;

struct hp_http_response {
    int status;
    char ctype[128];
    unsigned char *body;
    size_t len;
    const char *static_body; /* fallback when even an error body cannot be allocated */
    int fd;
    uint64_t fd_size;
    hp_hdr *hdrs;
    size_t nhdrs;
    int failed; /* a setter failed: answer 500 rather than a half-built response */
};

typedef struct field_buf {
    char *name, *filename, *ctype;
    unsigned char *data;
    size_t size, cap;
} field_buf;

struct req_state {
    hp_http_server *srv;
    uint64_t start_ns;
    char *target, *method, *path;
    const route_i *route;
    const route_i *label; /* for metrics when no route matched the method */
    int started, overflow, form_status;
    int busy;        /* 503: the bodies of all requests would pass max_bodies */
    int cut_soon;    /* a refused body: the connection's budget cut to a second */
    size_t received; /* counted in srv->bodies until the request is freed */
    uint64_t clen;   /* Content-Length, 0 when none (chunked) */
    unsigned char *body;
    size_t len, cap;
    struct MHD_PostProcessor *pp;
    field_buf *fields;
    size_t nfields, capfields;
    hp_http_param *params;
    size_t nparams, capparams;
    int status; /* as queued; 0 = none */
    uint64_t resp_bytes;
    int refused; /* 400 for too many query parameters, 414 for a too long target */
};

static uint64_t now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void set_err(char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void set_err(char *err, size_t errlen, const char *fmt, ...) {
    if (!err || !errlen) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
}

/* ---- JSON strings ---------------------------------------------------------------------- */

static int buf_reserve(char **buf, size_t *cap, size_t need) {
    if (need <= *cap) return 0;
    size_t ncap = *cap ? *cap : 128;
    while (ncap < need) ncap *= 2;
    char *nb = realloc(*buf, ncap);
    if (!nb) return -1;
    *buf = nb;
    *cap = ncap;
    return 0;
}

static int buf_append(char **buf, size_t *len, size_t *cap, const char *s, size_t n) {
    if (buf_reserve(buf, cap, *len + n + 1)) return -1;
    memcpy(*buf + *len, s, n);
    *len += n;
    (*buf)[*len] = '\0';
    return 0;
}

int hp_http_json_append_string(char **buf, size_t *len, size_t *cap, const char *s) {
    const unsigned char *p = (const unsigned char *)(s ? s : "");
    if (buf_append(buf, len, cap, "\"", 1)) goto oom;
    while (*p) {
        char esc[8];
        const char *out = esc;
        size_t n = 0;
        unsigned char c = *p;
        if (c == '"' || c == '\\') {
            esc[0] = '\\', esc[1] = (char)c, n = 2;
            p++;
        } else if (c < 0x20 || c == '<' || c == '>' || c == '&' || c == 0x7f) {
            /* < > & escaped too, so a message can be embedded in HTML safely */
            n = (size_t)snprintf(esc, sizeof esc, "\\u%04x", c);
            p++;
        } else if (c < 0x80) {
            out = (const char *)p, n = 1;
            p++;
        } else if ((n = hp_utf8_len(p)) != 0) {
            out = (const char *)p;
            p += n;
        } else {
            out = "\\ufffd", n = 6;
            p++;
        }
        if (buf_append(buf, len, cap, out, n)) goto oom;
    }
    if (buf_append(buf, len, cap, "\"", 1)) goto oom;
    return 0;
oom:
    free(*buf);
    *buf = NULL;
    *len = *cap = 0;
    return -1;
}

/* ---- responses ------------------------------------------------------------------------- */

static void resp_clear_body(hp_http_response *resp) {
    free(resp->body);
    resp->body = NULL;
    resp->len = 0;
    resp->static_body = NULL;
    if (resp->fd >= 0) close(resp->fd);
    resp->fd = -1;
    resp->fd_size = 0;
}

static void resp_init(hp_http_response *resp) {
    memset(resp, 0, sizeof *resp);
    resp->status = 200;
    resp->fd = -1;
}

static void resp_release(hp_http_response *resp) {
    resp_clear_body(resp);
    for (size_t i = 0; i < resp->nhdrs; i++) {
        free(resp->hdrs[i].name);
        free(resp->hdrs[i].value);
    }
    free(resp->hdrs);
    resp->hdrs = NULL;
    resp->nhdrs = 0;
}

static int set_ctype(hp_http_response *resp, const char *content_type) {
    const char *ct = content_type ? content_type : "application/octet-stream";
    size_t n = strlen(ct);
    if (n >= sizeof resp->ctype || strpbrk(ct, "\r\n")) return -1;
    memcpy(resp->ctype, ct, n + 1);
    return 0;
}

void hp_http_set_status(hp_http_response *resp, int status) {
    if (resp) resp->status = status;
}

int hp_http_set_body(hp_http_response *resp, const char *content_type, void *body, size_t len) {
    if (!resp) {
        free(body);
        return -1;
    }
    resp_clear_body(resp);
    if (set_ctype(resp, content_type) || (!body && len)) {
        free(body);
        resp->failed = 1;
        return -1;
    }
    resp->body = body;
    resp->len = len;
    return 0;
}

int hp_http_set_body_copy(hp_http_response *resp, const char *content_type, const void *data,
                          size_t len) {
    void *copy = malloc(len ? len : 1);
    if (!copy) {
        if (resp) resp->failed = 1;
        return -1;
    }
    if (len) memcpy(copy, data, len);
    return hp_http_set_body(resp, content_type, copy, len);
}

int hp_http_set_file(hp_http_response *resp, const char *content_type, int fd, uint64_t size) {
    if (!resp) {
        if (fd >= 0) close(fd);
        return -1;
    }
    resp_clear_body(resp);
    if (fd < 0 || set_ctype(resp, content_type)) {
        if (fd >= 0) close(fd);
        resp->failed = 1;
        return -1;
    }
    resp->fd = fd;
    resp->fd_size = size;
    return 0;
}

static int header_token_ok(const char *s, int is_name) {
    if (!s || (is_name && !*s)) return 0;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '\r' || *p == '\n') return 0;
        if (is_name && (*p <= ' ' || *p == ':' || *p >= 0x7f)) return 0;
    }
    return 1;
}

int hp_http_add_header(hp_http_response *resp, const char *name, const char *value) {
    if (!resp) return -1;
    if (!header_token_ok(name, 1) || !header_token_ok(value, 0)) return -1;
    hp_hdr *nh = realloc(resp->hdrs, (resp->nhdrs + 1) * sizeof *nh);
    if (!nh) goto oom;
    resp->hdrs = nh;
    char *n = strdup(name), *v = strdup(value);
    if (!n || !v) {
        free(n);
        free(v);
        goto oom;
    }
    resp->hdrs[resp->nhdrs].name = n;
    resp->hdrs[resp->nhdrs].value = v;
    resp->nhdrs++;
    return 0;
oom:
    resp->failed = 1;
    return -1;
}

static const char OOM_BODY[] = "{\"error\":{\"code\":\"internal\",\"message\":\"out of memory\"}}";

int hp_http_error(hp_http_response *resp, int status, const char *code, const char *fmt, ...) {
    if (status < 400 || status > 599) status = 500;
    if (!resp) return -status;
    char msg[512] = "";
    if (fmt) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg, sizeof msg, fmt, ap);
        va_end(ap);
    }
    char *buf = NULL;
    size_t len = 0, cap = 0;
    static const char head[] = "{\"error\":{\"code\":", mid[] = ",\"message\":";
    if (buf_append(&buf, &len, &cap, head, sizeof head - 1) ||
        hp_http_json_append_string(&buf, &len, &cap, code ? code : "error") ||
        buf_append(&buf, &len, &cap, mid, sizeof mid - 1) ||
        hp_http_json_append_string(&buf, &len, &cap, msg) ||
        buf_append(&buf, &len, &cap, "}}", 2)) {
        free(buf);
        buf = NULL;
    }
    resp_clear_body(resp);
    resp->status = status;
    set_ctype(resp, JSON_TYPE);
    if (buf) {
        resp->body = (unsigned char *)buf;
        resp->len = len;
    } else {
        resp->static_body = OOM_BODY;
        resp->len = sizeof OOM_BODY - 1;
    }
    return -status;
}

static const char *status_code_name(int status) {
    switch (status) {
    case 400:
        return "bad_request";
    case 401:
        return "unauthorized";
    case 403:
        return "forbidden";
    case 404:
        return "not_found";
    case 405:
        return "method_not_allowed";
    case 408:
        return "request_timeout";
    case 409:
        return "conflict";
    case 413:
        return "payload_too_large";
    case 414:
        return "uri_too_long";
    case 415:
        return "unsupported_media_type";
    case 422:
        return "unprocessable";
    case 429:
        return "too_many_requests";
    case 503:
        return "unavailable";
    default:
        return status >= 500 ? "internal" : "error";
    }
}

/* ---- request accessors ----------------------------------------------------------------- */

const char *hp_http_query(const hp_http_request *req, const char *name, size_t *count) {
    const char *first = NULL;
    size_t n = 0;
    for (size_t i = 0; req && name && i < req->nquery; i++) {
        if (strcmp(req->query[i].name, name) == 0) {
            if (!n) first = req->query[i].value;
            n++;
        }
    }
    if (count) *count = n;
    return first;
}

int hp_http_query_whole(const hp_http_request *req, const char *name) {
    for (size_t i = 0; req && name && i < req->nquery; i++)
        if (strcmp(req->query[i].name, name) == 0)
            return strlen(req->query[i].value) == req->query[i].value_len;
    return 1;
}

const char *hp_http_header(const hp_http_request *req, const char *name) {
    if (!req || !req->conn_ || !name) return NULL;
    return MHD_lookup_connection_value(req->conn_, MHD_HEADER_KIND, name);
}

const hp_http_field *hp_http_field_get(const hp_http_request *req, const char *name,
                                       size_t *count) {
    const hp_http_field *first = NULL;
    size_t n = 0;
    for (size_t i = 0; req && name && i < req->nfields; i++) {
        if (strcmp(req->fields[i].name, name) == 0) {
            if (!n) first = &req->fields[i];
            n++;
        }
    }
    if (count) *count = n;
    return first;
}

/* ---- request state --------------------------------------------------------------------- */

static void req_free(req_state *r) {
    if (!r) return;
    atomic_fetch_sub(&r->srv->bodies, r->received);
    if (r->pp) MHD_destroy_post_processor(r->pp);
    for (size_t i = 0; i < r->nfields; i++) {
        free(r->fields[i].name);
        free(r->fields[i].filename);
        free(r->fields[i].ctype);
        free(r->fields[i].data);
    }
    free(r->fields);
    free(r->params);
    free(r->body);
    free(r->target);
    free(r->method);
    free(r->path);
    free(r);
}

static conn_node *conn_of(struct MHD_Connection *conn) {
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    return ci ? ci->socket_context : NULL;
}

static size_t count_params(const char *target) {
    const char *q = strchr(target, '?');
    size_t n = q ? 1 : 0;
    for (; q && *q; q++) n += *q == '&';
    return n;
}

/* A request whose handler never runs (libmicrohttpd 0.9.75 drops a request whose target and
 * query records overflow the connection's pool: its 431 never leaves, and its completion runs
 * only if the connection is cut) would keep its state and count as active: freed here. */
static void drop_pending(hp_http_server *srv, req_state *r) {
    if (!r) return;
    req_free(r);
    atomic_fetch_sub(&srv->active, 1);
}

static void *on_uri(void *cls, const char *uri, struct MHD_Connection *conn) {
    hp_http_server *srv = cls;
    req_state *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->srv = srv;
    r->start_ns = now_ns();
    r->target = strdup(uri ? uri : "");
    if (!r->target) {
        free(r);
        return NULL;
    }
    r->refused = count_params(r->target) > MAX_PARAMS ? 400
                 : strlen(r->target) > MAX_TARGET     ? 414
                                                      : 0;
    atomic_fetch_add(&srv->active, 1);
    conn_node *n = conn_of(conn);
    req_state *dropped = NULL;
    if (n) {
        /* A fresh time budget from the request line on (the gap before it was bounded from the
         * previous request's end). A request to be refused gets a second: answered with its 400
         * or 414 when MHD can parse it, cut soon when it cannot, not at the end of the budget. */
        uint64_t budget = srv->request_timeout_ns, short_budget = 1000000000u;
        pthread_mutex_lock(&srv->lock);
        dropped = n->pending;
        n->pending = r;
        n->start_ns = r->start_ns;
        if (r->refused && budget > short_budget) n->start_ns -= budget - short_budget;
        pthread_mutex_unlock(&srv->lock);
    }
    drop_pending(srv, dropped);
    return r;
}

/* Writes s to f with control and non-ASCII bytes as \xNN, so a path cannot forge log lines. */
static void log_escaped(char *out, size_t outlen, const char *s) {
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)s; *p && o + 5 < outlen; p++) {
        if (*p < 0x21 || *p >= 0x7f || *p == '\\') {
            o += (size_t)snprintf(out + o, outlen - o, "\\x%02x", *p);
        } else {
            out[o++] = (char)*p;
        }
    }
    out[o] = '\0';
}

static void on_completed(void *cls, struct MHD_Connection *conn, void **req_cls,
                         enum MHD_RequestTerminationCode toe) {
    hp_http_server *srv = cls;
    req_state *r = *req_cls;
    if (!r) return;
    *req_cls = NULL;
    uint64_t end = now_ns();
    double secs = (double)(end - r->start_ns) / 1e9;
    int ok = toe == MHD_REQUEST_TERMINATED_COMPLETED_OK;
    if (!srv->quiet) {
        char path[512], method[64];
        log_escaped(path, sizeof path, r->path ? r->path : r->target);
        log_escaped(method, sizeof method, r->method ? r->method : "-"); /* any bytes reach us */
        fprintf(stderr, "%s %s %d %" PRIu64 "B %" PRIu64 "us%s\n", method, path, r->status,
                r->resp_bytes, (end - r->start_ns) / 1000u, ok ? "" : " (aborted)");
    }
    if (srv->metrics) {
        if (r->status)
            hp_metrics_observe_request(srv->metrics,
                                       r->route   ? r->route->path
                                       : r->label ? r->label->path
                                                  : "unmatched",
                                       r->method ? r->method : "-", r->status, secs);
        if (!ok) hp_metrics_counter_add(srv->metrics, "http_requests_aborted_total", 1);
    }
    /* The gap to the next request line is bounded from here; that request gets its own. */
    conn_node *n = conn_of(conn);
    if (n) {
        pthread_mutex_lock(&srv->lock);
        if (n->pending == r) n->pending = NULL;
        n->start_ns = end;
        pthread_mutex_unlock(&srv->lock);
    }
    req_free(r);
    atomic_fetch_sub(&srv->active, 1);
}

static void on_connection(void *cls, struct MHD_Connection *conn, void **socket_context,
                          enum MHD_ConnectionNotificationCode code) {
    hp_http_server *srv = cls;
    if (code == MHD_CONNECTION_NOTIFY_STARTED) {
        conn_node *n = calloc(1, sizeof *n);
        if (!n) return; /* untracked: still bounded by the idle timeout */
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        n->fd = ci ? ci->connect_fd : -1;
        n->start_ns = now_ns();
        pthread_mutex_lock(&srv->lock);
        n->next = srv->conns;
        if (srv->conns) srv->conns->prev = n;
        srv->conns = n;
        pthread_mutex_unlock(&srv->lock);
        *socket_context = n;
    } else if (code == MHD_CONNECTION_NOTIFY_CLOSED) {
        /* MHD notifies before it closes the fd, so the watchdog never touches a reused fd. */
        conn_node *n = *socket_context;
        if (!n) return;
        pthread_mutex_lock(&srv->lock);
        if (n->prev)
            n->prev->next = n->next;
        else
            srv->conns = n->next;
        if (n->next) n->next->prev = n->prev;
        req_state *left = n->pending; /* completion runs before this when it runs at all */
        pthread_mutex_unlock(&srv->lock);
        drop_pending(srv, left);
        free(n);
        *socket_context = NULL;
    }
}

static void *watchdog_main(void *arg) {
    hp_http_server *srv = arg;
    uint64_t period = srv->request_timeout_ns / 8;
    if (period > 250000000u) period = 250000000u;
    if (period < 10000000u) period = 10000000u;
    pthread_mutex_lock(&srv->lock);
    while (!srv->watchdog_stop) {
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        uint64_t t = (uint64_t)ts.tv_nsec + period;
        ts.tv_sec += (time_t)(t / 1000000000u);
        ts.tv_nsec = (long)(t % 1000000000u);
        pthread_cond_timedwait(&srv->cond, &srv->lock, &ts);
        uint64_t now = now_ns();
        for (conn_node *n = srv->conns; n; n = n->next) {
            if (!n->cut && !n->in_handler && n->fd >= 0 &&
                now - n->start_ns > srv->request_timeout_ns) {
                /* MHD then sees EOF/error on its next poll and closes the connection itself. */
                shutdown(n->fd, SHUT_RDWR);
                n->cut = 1;
            }
        }
    }
    pthread_mutex_unlock(&srv->lock);
    return NULL;
}

/* ---- the access handler ---------------------------------------------------------------- */

static enum MHD_Result queue_resp(struct MHD_Connection *conn, req_state *r,
                                  hp_http_response *resp) {
    enum MHD_Result ret = MHD_NO;
    struct MHD_Response *mr = NULL;
    uint64_t bytes;
    if (resp->failed) hp_http_error(resp, 500, "internal", "could not build the response");
    if (resp->status < 100 || resp->status > 599) resp->status = 500;
    if (resp->fd >= 0) {
        bytes = resp->fd_size;
        mr = MHD_create_response_from_fd64(resp->fd_size, resp->fd);
        if (mr) resp->fd = -1; /* MHD closes it now */
    } else if (resp->body) {
        bytes = resp->len;
        mr = MHD_create_response_from_buffer_with_free_callback(resp->len, resp->body, free);
        if (mr) resp->body = NULL;
    } else {
        bytes = resp->static_body ? resp->len : 0;
        mr = MHD_create_response_from_buffer(
            bytes, (void *)(resp->static_body ? resp->static_body : ""), MHD_RESPMEM_PERSISTENT);
    }
    if (!mr) goto done;
    if (resp->ctype[0] && MHD_add_response_header(mr, "Content-Type", resp->ctype) != MHD_YES)
        goto done;
    if (MHD_add_response_header(mr, "X-Content-Type-Options", "nosniff") != MHD_YES) goto done;
    for (size_t i = 0; i < resp->nhdrs; i++)
        if (MHD_add_response_header(mr, resp->hdrs[i].name, resp->hdrs[i].value) != MHD_YES)
            goto done;
    /* While draining, tell keep-alive clients to go away. */
    if (atomic_load(&r->srv->draining) &&
        MHD_add_response_header(mr, "Connection", "close") != MHD_YES)
        goto done;
    ret = MHD_queue_response(conn, (unsigned)resp->status, mr);
    if (ret == MHD_YES) {
        r->status = resp->status;
        r->resp_bytes = bytes;
    }
done:
    if (mr) MHD_destroy_response(mr);
    resp_release(resp);
    return ret;
}

static enum MHD_Result queue_error(struct MHD_Connection *conn, req_state *r, int status,
                                   const char *code, const char *allow, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
static enum MHD_Result queue_error(struct MHD_Connection *conn, req_state *r, int status,
                                   const char *code, const char *allow, const char *fmt, ...) {
    hp_http_response resp;
    resp_init(&resp);
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    hp_http_error(&resp, status, code, "%s", msg);
    if (allow) hp_http_add_header(&resp, "Allow", allow);
    if (resp.failed) resp.failed = 0; /* the error body itself is fine; drop the header */
    return queue_resp(conn, r, &resp);
}

static int method_matches(const route_i *rt, const char *method) {
    return strcmp(rt->method, method) == 0 ||
           (strcmp(method, "HEAD") == 0 && strcmp(rt->method, "GET") == 0);
}

/* Finds the route for path+method. Exact paths beat prefixes, longer prefixes beat shorter.
 * Returns NULL and sets *path_route (for the metrics label) when only the method is wrong,
 * with the Allow header value in allow. */
static const route_i *find_route(const hp_http_server *srv, const char *path, const char *method,
                                 const route_i **path_route, char *allow, size_t allowlen) {
    size_t best = 0;
    int found = 0;
    for (size_t i = 0; i < srv->nroutes; i++) {
        const route_i *rt = &srv->routes[i];
        size_t score;
        if (rt->prefix_len) {
            if (strncmp(path, rt->path, rt->prefix_len) != 0) continue;
            score = rt->prefix_len;
        } else {
            if (strcmp(path, rt->path) != 0) continue;
            score = SIZE_MAX;
        }
        if (!found || score > best) best = score, found = 1;
    }
    *path_route = NULL;
    if (!found) return NULL;
    allow[0] = '\0';
    size_t alen = 0;
    int has_get = 0, has_head = 0;
    for (size_t i = 0; i < srv->nroutes; i++) {
        const route_i *rt = &srv->routes[i];
        size_t score = rt->prefix_len ? rt->prefix_len : SIZE_MAX;
        if (score != best) continue;
        if (rt->prefix_len ? strncmp(path, rt->path, rt->prefix_len) != 0
                           : strcmp(path, rt->path) != 0)
            continue;
        if (method_matches(rt, method)) return rt;
        if (!*path_route) *path_route = rt;
        if (strstr(allow, rt->method)) continue; /* crude dedup; methods are short tokens */
        has_get |= strcmp(rt->method, "GET") == 0;
        has_head |= strcmp(rt->method, "HEAD") == 0;
        int n = snprintf(allow + alen, allowlen - alen, "%s%s", alen ? ", " : "", rt->method);
        if (n > 0 && (size_t)n < allowlen - alen) alen += (size_t)n;
    }
    if (has_get && !has_head) {
        int n = snprintf(allow + alen, allowlen - alen, ", HEAD");
        if (n > 0 && (size_t)n < allowlen - alen) alen += (size_t)n;
    }
    return NULL;
}

/* Media type of a Content-Type value, lower-cased, without parameters. */
static void media_type(const char *ct, char *out, size_t outlen) {
    size_t o = 0;
    if (!ct) ct = "";
    while (*ct == ' ' || *ct == '\t') ct++;
    for (; *ct && *ct != ';' && *ct != ' ' && *ct != '\t' && o + 1 < outlen; ct++)
        out[o++] = (char)((*ct >= 'A' && *ct <= 'Z') ? *ct + 32 : *ct);
    out[o] = '\0';
}

static int accept_ok(const char *accept, const char *mt) {
    size_t mlen = strlen(mt);
    const char *p = accept;
    while (*p) {
        while (*p == ' ' || *p == ',') p++;
        const char *e = p;
        while (*e && *e != ',' && *e != ' ') e++;
        if ((size_t)(e - p) == mlen && mlen && strncasecmp(p, mt, mlen) == 0) return 1;
        p = e;
    }
    return 0;
}

static enum MHD_Result on_param(void *cls, enum MHD_ValueKind kind, const char *key,
                                size_t key_size, const char *value, size_t value_size) {
    (void)kind;
    (void)key_size;
    req_state *r = cls;
    if (r->nparams == r->capparams) {
        size_t ncap = r->capparams ? r->capparams * 2 : 8;
        hp_http_param *np = realloc(r->params, ncap * sizeof *np);
        if (!np) return MHD_NO;
        r->params = np;
        r->capparams = ncap;
    }
    r->params[r->nparams].name = key ? key : "";
    r->params[r->nparams].value = value ? value : "";
    r->params[r->nparams].value_len = value ? value_size : 0;
    r->nparams++;
    return MHD_YES;
}

/* Counts Content-Length headers whose value differs from the first one's. */
typedef struct length_headers {
    const char *first;
    int differ;
} length_headers;

static enum MHD_Result on_length_header(void *cls, enum MHD_ValueKind kind, const char *key,
                                        const char *value) {
    (void)kind;
    length_headers *l = cls;
    if (!key || strcasecmp(key, "Content-Length")) return MHD_YES;
    if (!l->first)
        l->first = value ? value : "";
    else if (strcmp(l->first, value ? value : ""))
        l->differ++;
    return MHD_YES;
}

static int same_or_null(const char *a, const char *b) {
    return a && b ? strcmp(a, b) == 0 : a == b;
}

static enum MHD_Result on_post_field(void *cls, enum MHD_ValueKind kind, const char *key,
                                     const char *filename, const char *ctype, const char *encoding,
                                     const char *data, uint64_t off, size_t size) {
    (void)kind;
    (void)encoding;
    req_state *r = cls;
    hp_http_server *srv = r->srv;
    field_buf *f = r->nfields ? &r->fields[r->nfields - 1] : NULL;
    if (!key) key = "";
    /* MHD hands a field over in pieces; off == 0 starts a new one (an empty first piece of the
     * same field is not a new one: same name, file name and type; an empty field followed by a
     * namesake with other headers is two fields). */
    int is_new =
        !f || (off == 0 && !(f->size == 0 && strcmp(f->name, key) == 0 &&
                             same_or_null(f->filename, filename) && same_or_null(f->ctype, ctype)));
    if (is_new) {
        if (r->nfields >= srv->max_fields) {
            r->form_status = 413;
            return MHD_NO;
        }
        if (r->nfields == r->capfields) {
            size_t ncap = r->capfields ? r->capfields * 2 : 8;
            field_buf *nf = realloc(r->fields, ncap * sizeof *nf);
            if (!nf) goto oom;
            r->fields = nf;
            r->capfields = ncap;
        }
        f = &r->fields[r->nfields];
        memset(f, 0, sizeof *f);
        r->nfields++;
        f->name = strdup(key);
        f->filename = filename ? strdup(filename) : NULL;
        f->ctype = ctype ? strdup(ctype) : NULL;
        f->data = malloc(1);
        if (!f->name || (filename && !f->filename) || (ctype && !f->ctype) || !f->data) goto oom;
        f->data[0] = '\0';
    }
    if (size > srv->max_field_bytes || f->size > srv->max_field_bytes - size) {
        r->form_status = 413;
        return MHD_NO;
    }
    if (f->size + size + 1 > f->cap) {
        size_t ncap = f->cap ? f->cap : 256;
        while (ncap < f->size + size + 1) ncap *= 2;
        unsigned char *nd = realloc(f->data, ncap);
        if (!nd) goto oom;
        f->data = nd;
        f->cap = ncap;
    }
    memcpy(f->data + f->size, data, size);
    f->size += size;
    f->data[f->size] = '\0';
    return MHD_YES;
oom:
    r->form_status = 500;
    return MHD_NO;
}

/* What is left of the connection's time budget: a second, for a refusal to go out. */
static void cut_in_a_second(hp_http_server *srv, conn_node *n) {
    uint64_t budget = srv->request_timeout_ns, second = 1000000000u;
    if (!n || budget <= second) return;
    pthread_mutex_lock(&srv->lock);
    n->start_ns = now_ns() - (budget - second);
    pthread_mutex_unlock(&srv->lock);
}

/* Whether the last coding of a Transfer-Encoding list is chunked, the only one understood. */
static int last_coding_chunked(const char *te) {
    const char *last = strrchr(te, ',');
    last = last ? last + 1 : te;
    while (*last == ' ' || *last == '\t') last++;
    size_t n = strcspn(last, " \t;");
    return n == 7 && strncasecmp(last, "chunked", 7) == 0 && last[n + strspn(last + n, " \t")] == 0;
}

/* A refusal whose body will not be read: answered, then the connection closed, with a second left
 * for the answer to go out (as for a refused request line). */
static enum MHD_Result refuse_and_close(struct MHD_Connection *conn, req_state *r, int status,
                                        const char *msg) {
    hp_http_response resp;
    resp_init(&resp);
    hp_http_error(&resp, status, status_code_name(status), "%s", msg);
    hp_http_add_header(&resp, "Connection", "close");
    if (resp.failed) resp.failed = 0;
    cut_in_a_second(r->srv, conn_of(conn));
    return queue_resp(conn, r, &resp);
}

static enum MHD_Result begin_request(hp_http_server *srv, req_state *r, struct MHD_Connection *conn,
                                     const char *url, const char *method) {
    r->started = 1;
    r->method = strdup(method ? method : "");
    r->path = strdup(url ? url : "");
    if (!r->method || !r->path) return MHD_NO;
    if (atomic_load(&srv->draining))
        return queue_error(conn, r, 503, "unavailable", NULL, "the server is shutting down");
    if (r->refused == 400)
        return queue_error(conn, r, 400, "bad_request", NULL, "more than %u query parameters",
                           MAX_PARAMS);
    if (r->refused == 414)
        return queue_error(conn, r, 414, "uri_too_long", NULL,
                           "the request target is longer than %u bytes", MAX_TARGET);

    char allow[256];
    const route_i *known = NULL;
    r->route = find_route(srv, r->path, r->method, &known, allow, sizeof allow);
    if (!r->route) {
        r->label = known;
        if (known)
            return queue_error(conn, r, 405, "method_not_allowed", allow,
                               "method %.32s is not allowed here", r->method);
        return queue_error(conn, r, 404, "not_found", NULL, "no such resource");
    }

    /* Differing lengths make the body's end ambiguous, the ground of request smuggling behind a
     * proxy that reads the other one (RFC 9112 6.3): refused, where MHD takes the first. */
    length_headers lh = {NULL, 0};
    MHD_get_connection_values(conn, MHD_HEADER_KIND, on_length_header, &lh);
    if (lh.differ)
        return queue_error(conn, r, 400, "bad_request", NULL, "conflicting Content-Length headers");
    const char *cl = MHD_lookup_connection_value(conn, MHD_HEADER_KIND, "Content-Length");
    const char *te = MHD_lookup_connection_value(conn, MHD_HEADER_KIND, "Transfer-Encoding");
    uint64_t clen = 0;
    if (cl) {
        errno = 0;
        char *end;
        unsigned long long v = strtoull(cl, &end, 10);
        clen = (errno || end == cl) ? UINT64_MAX : (uint64_t)v;
    }
    if (clen > srv->max_body)
        return queue_error(conn, r, 413, "payload_too_large", NULL, "the body exceeds %zu bytes",
                           srv->max_body);
    r->clen = clen;
    if (clen && atomic_load(&srv->bodies) + clen > srv->max_bodies) /* refused before it comes */
        return refuse_and_close(conn, r, 503,
                                "the server holds too many request bodies; try again shortly");
    /* A body in another transfer coding has no end this server can find (RFC 9112 6.1). */
    if (te && !last_coding_chunked(te)) {
        char msg[160];
        snprintf(msg, sizeof msg, "transfer coding '%.64s' is not supported (chunked is)", te);
        return refuse_and_close(conn, r, 400, msg);
    }

    const char *ct = MHD_lookup_connection_value(conn, MHD_HEADER_KIND, "Content-Type");
    char mt[128];
    media_type(ct, mt, sizeof mt);
    int has_body = clen > 0 || te;
    if (has_body && r->route->accept && !accept_ok(r->route->accept, mt))
        return queue_error(conn, r, 415, "unsupported_media_type", NULL,
                           "content type '%.100s' is not accepted here (accepted: %.100s)", mt,
                           r->route->accept);

    if (MHD_get_connection_values_n(conn, MHD_GET_ARGUMENT_KIND, on_param, r) < 0 ||
        (r->nparams && !r->params))
        return MHD_NO;

    if (has_body && (strcmp(mt, "multipart/form-data") == 0 ||
                     strcmp(mt, "application/x-www-form-urlencoded") == 0)) {
        /* MHD needs a buffer larger than 2 * boundary + 2 and at least 256 bytes. */
        size_t blen = 0;
        const char *b = ct ? strcasestr(ct, "boundary=") : NULL;
        if (b) blen = strcspn(b + 9, "; \t");
        /* MHD takes everything after "boundary=" (blanks too) for the boundary, so a parameter
         * after it would make every part unreadable: said plainly instead of finding no field */
        const char *after = NULL;
        if (b && !strcmp(mt, "multipart/form-data"))
            after = b[9] == '"' && strchr(b + 10, '"') ? strchr(b + 10, '"') + 1 : b + 9 + blen;
        if (after && *after)
            return queue_error(conn, r, 400, "bad_request", NULL,
                               "the multipart boundary must be the last parameter of Content-Type");
        size_t bufsize = 2 * blen + 64 > 4096 ? 2 * blen + 64 : 4096;
        r->pp = MHD_create_post_processor(conn, bufsize, on_post_field, r);
        if (!r->pp)
            return queue_error(conn, r, 400, "bad_request", NULL, "malformed form content type");
    } else if (clen > 0) {
        /* Pre-size up to 64 KiB: a client may announce a large body and never send it. */
        size_t cap = clen < 65536 ? (size_t)clen + 1 : 65536;
        r->body = malloc(cap);
        if (!r->body) return MHD_NO;
        r->cap = cap;
    }
    return MHD_YES;
}

static void consume_body(hp_http_server *srv, req_state *r, const char *data, size_t size) {
    if (r->overflow || r->busy || r->form_status) return; /* keep discarding, answer at the end */
    if (size > srv->max_body - r->received) {
        r->overflow = 1;
    } else if (atomic_fetch_add(&srv->bodies, size) + size > srv->max_bodies) {
        atomic_fetch_sub(&srv->bodies, size); /* not received after all */
        r->busy = 1;
    }
    if (r->overflow || r->busy) {
        free(r->body); /* no use keeping it */
        r->body = NULL;
        r->len = r->cap = 0;
        return;
    }
    r->received += size;
    if (r->pp) {
        if (MHD_post_process(r->pp, data, size) != MHD_YES && !r->form_status) r->form_status = 400;
        return;
    }
    if (r->len + size + 1 > r->cap) {
        size_t ncap = r->cap ? r->cap : 4096;
        while (ncap < r->len + size + 1) ncap *= 2;
        /* an announced length is the most it will need: no doubling past it */
        if (r->clen && r->clen < ncap && r->len + size + 1 <= r->clen + 1) ncap = r->clen + 1;
        unsigned char *nb = realloc(r->body, ncap);
        if (!nb) {
            r->form_status = 500;
            return;
        }
        r->body = nb;
        r->cap = ncap;
    }
    memcpy(r->body + r->len, data, size);
    r->len += size;
    r->body[r->len] = '\0';
}

/* The watchdog bounds reading a request and sending its answer, not the work between: a long
 * estimate would otherwise be cut with its answer ready. The answer gets a fresh budget. */
static void set_in_handler(hp_http_server *srv, conn_node *n, int on) {
    if (!n) return;
    pthread_mutex_lock(&srv->lock);
    n->in_handler = on;
    if (!on) n->start_ns = now_ns();
    pthread_mutex_unlock(&srv->lock);
}

static enum MHD_Result finish_request(hp_http_server *srv, req_state *r,
                                      struct MHD_Connection *conn) {
    if (r->pp) {
        if (MHD_destroy_post_processor(r->pp) != MHD_YES && !r->form_status && !r->overflow)
            r->form_status = 400;
        r->pp = NULL;
    }
    if (r->overflow)
        return queue_error(conn, r, 413, "payload_too_large", NULL, "the body exceeds %zu bytes",
                           srv->max_body);
    if (r->busy)
        return queue_error(conn, r, 503, "unavailable", NULL,
                           "the server holds too many request bodies; try again shortly");
    if (r->form_status == 413)
        return queue_error(conn, r, 413, "payload_too_large", NULL,
                           "too many form fields (max %zu) or a field over %zu bytes",
                           srv->max_fields, srv->max_field_bytes);
    if (r->form_status == 400)
        return queue_error(conn, r, 400, "bad_request", NULL, "malformed form body");
    if (r->form_status)
        return queue_error(conn, r, 500, "internal", NULL, "out of memory reading the body");

    hp_http_field *fields = NULL;
    if (r->nfields) {
        fields = calloc(r->nfields, sizeof *fields);
        if (!fields) return queue_error(conn, r, 500, "internal", NULL, "out of memory");
        for (size_t i = 0; i < r->nfields; i++) {
            fields[i].name = r->fields[i].name;
            fields[i].filename = r->fields[i].filename;
            fields[i].content_type = r->fields[i].ctype;
            fields[i].data = r->fields[i].data;
            fields[i].size = r->fields[i].size;
        }
    }
    if (r->body) r->body[r->len] = '\0';
    hp_http_request req = {
        .method = r->method,
        .path = r->path,
        .target = r->target,
        .route = r->route->path,
        .content_type = MHD_lookup_connection_value(conn, MHD_HEADER_KIND, "Content-Type"),
        .body = r->body,
        .body_len = r->len,
        .query = r->params,
        .nquery = r->nparams,
        .fields = fields,
        .nfields = r->nfields,
        .conn_ = conn,
    };
    hp_http_response resp;
    resp_init(&resp);
    conn_node *n = conn_of(conn);
    set_in_handler(srv, n, 1);
    int rc = r->route->handler(&req, &resp, r->route->user);
    set_in_handler(srv, n, 0);
    free(fields);
    if (rc < 0 && !(resp.status >= 400 && resp.status <= 599 && !resp.failed &&
                    (resp.body || resp.static_body))) {
        int st = -rc >= 400 && -rc <= 599 ? -rc : 500;
        hp_http_error(&resp, st, status_code_name(st), "%s",
                      st >= 500 ? "internal error" : "request failed");
    }
    return queue_resp(conn, r, &resp);
}

static enum MHD_Result on_access(void *cls, struct MHD_Connection *conn, const char *url,
                                 const char *method, const char *version, const char *upload_data,
                                 size_t *upload_data_size, void **req_cls) {
    (void)version;
    hp_http_server *srv = cls;
    req_state *r = *req_cls;
    if (!r) return MHD_NO; /* the URI callback ran out of memory */
    if (!r->started) return begin_request(srv, r, conn, url, method);
    if (r->status) { /* answered early: nothing more to do but let MHD discard */
        *upload_data_size = 0;
        return MHD_YES;
    }
    if (*upload_data_size) {
        consume_body(srv, r, upload_data, *upload_data_size);
        *upload_data_size = 0;
        /* A body refused on the way (a chunked upload has no length to refuse it by up front):
         * MHD takes no answer before the body's end, so the rest is discarded for at most a
         * second, then the connection is cut; a client done by then gets the 413 or 503. */
        if ((r->overflow || r->busy) && !r->cut_soon) {
            r->cut_soon = 1;
            cut_in_a_second(srv, conn_of(conn));
        }
        return MHD_YES;
    }
    return finish_request(srv, r, conn);
}

/* ---- life cycle ------------------------------------------------------------------------ */

static int parse_listen(const char *spec, struct sockaddr_storage *ss, char *err, size_t errlen) {
    char host[256], port[16];
    const char *colon;
    size_t hlen;
    if (spec[0] == '[') {
        const char *rb = strchr(spec, ']');
        if (!rb || rb[1] != ':') goto bad;
        hlen = (size_t)(rb - spec - 1);
        if (hlen >= sizeof host) goto bad;
        memcpy(host, spec + 1, hlen);
        colon = rb + 1;
    } else {
        colon = strrchr(spec, ':');
        if (!colon) goto bad;
        hlen = (size_t)(colon - spec);
        if (hlen >= sizeof host) goto bad;
        memcpy(host, spec, hlen);
    }
    host[hlen] = '\0';
    if (strlen(colon + 1) == 0 || strlen(colon + 1) >= sizeof port ||
        strspn(colon + 1, "0123456789") != strlen(colon + 1) || atol(colon + 1) > 65535)
        goto bad;
    strcpy(port, colon + 1);
    struct addrinfo hints = {0}, *res = NULL;
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    int gai = getaddrinfo(hlen ? host : NULL, port, &hints, &res);
    if (gai || !res) {
        set_err(err, errlen, "listen address '%s': %s", spec, gai_strerror(gai));
        if (res) freeaddrinfo(res);
        return -1;
    }
    memcpy(ss, res->ai_addr, res->ai_addrlen);
    freeaddrinfo(res);
    return 0;
bad:
    set_err(err, errlen, "listen address '%s': expected HOST:PORT", spec);
    return -1;
}

int hp_http_listen_check(const char *spec, char *err, size_t errlen) {
    struct sockaddr_storage ss;
    return parse_listen(spec, &ss, err, errlen);
}

static void free_server(hp_http_server *srv) {
    for (size_t i = 0; i < srv->nroutes; i++) {
        free(srv->routes[i].method);
        free(srv->routes[i].path);
        free(srv->routes[i].accept);
    }
    free(srv->routes);
    pthread_mutex_destroy(&srv->lock);
    pthread_cond_destroy(&srv->cond);
    free(srv);
}

hp_http_server *hp_http_start(const hp_http_config *cfg, char *err, size_t errlen) {
    hp_http_server *srv = NULL;
    struct sockaddr_storage ss;
    if (!cfg) {
        set_err(err, errlen, "no config");
        return NULL;
    }
    if (parse_listen(cfg->listen ? cfg->listen : DEFAULT_LISTEN, &ss, err, errlen)) return NULL;
    srv = calloc(1, sizeof *srv);
    if (!srv) goto oom;
    pthread_mutex_init(&srv->lock, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&srv->cond, &ca);
    pthread_condattr_destroy(&ca);

    srv->metrics = cfg->metrics;
    srv->quiet = cfg->quiet;
    srv->max_body = cfg->max_body ? cfg->max_body : DEFAULT_MAX_BODY;
    srv->max_bodies = cfg->max_bodies                 ? cfg->max_bodies
                      : srv->max_body <= SIZE_MAX / 8 ? 8 * srv->max_body
                                                      : SIZE_MAX;
    srv->max_fields = cfg->max_fields ? cfg->max_fields : DEFAULT_MAX_FIELDS;
    srv->max_field_bytes = cfg->max_field_bytes ? cfg->max_field_bytes : srv->max_body;
    srv->request_timeout_ns =
        (uint64_t)(cfg->request_timeout_ms ? cfg->request_timeout_ms : DEFAULT_REQUEST_MS) *
        1000000u;
    srv->grace_ms = cfg->shutdown_grace_ms ? cfg->shutdown_grace_ms : DEFAULT_GRACE_MS;

    if (cfg->nroutes) {
        srv->routes = calloc(cfg->nroutes, sizeof *srv->routes);
        if (!srv->routes) goto oom;
    }
    for (size_t i = 0; i < cfg->nroutes; i++) {
        const hp_http_route *in = &cfg->routes[i];
        route_i *rt = &srv->routes[srv->nroutes];
        if (!in->method || !in->path || in->path[0] != '/' || !in->handler) {
            set_err(err, errlen, "route %zu: method, path (starting with '/') and handler needed",
                    i);
            goto fail;
        }
        srv->nroutes++;
        rt->method = strdup(in->method);
        rt->path = strdup(in->path);
        rt->accept = in->accept ? strdup(in->accept) : NULL;
        if (!rt->method || !rt->path || (in->accept && !rt->accept)) goto oom;
        size_t plen = strlen(rt->path);
        if (plen >= 2 && rt->path[plen - 1] == '*' && rt->path[plen - 2] == '/')
            rt->prefix_len = plen - 1;
        rt->handler = in->handler;
        rt->user = in->user;
    }

    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    unsigned threads = cfg->threads ? cfg->threads : (cores > 0 ? (unsigned)cores : 1u);
    unsigned maxconn = cfg->max_connections ? cfg->max_connections : DEFAULT_MAX_CONNECTIONS;
    if (maxconn < threads) maxconn = threads; /* the limit is split across the pool's threads */
    unsigned idle = cfg->idle_timeout_s ? cfg->idle_timeout_s : DEFAULT_IDLE_S;
    unsigned flags = MHD_USE_AUTO | MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_ERROR_LOG |
                     MHD_USE_ITC; /* ITC: MHD_quiesce_daemon needs it */
    if (ss.ss_family == AF_INET6) flags |= MHD_USE_IPv6;

    srv->watchdog_started = pthread_create(&srv->watchdog, NULL, watchdog_main, srv) == 0;
    if (!srv->watchdog_started) {
        set_err(err, errlen, "cannot start the watchdog thread");
        goto fail;
    }

    srv->daemon = MHD_start_daemon(
        flags, 0, NULL, NULL, on_access, srv, MHD_OPTION_SOCK_ADDR, (struct sockaddr *)&ss,
        MHD_OPTION_THREAD_POOL_SIZE, threads, MHD_OPTION_CONNECTION_LIMIT, maxconn,
        MHD_OPTION_PER_IP_CONNECTION_LIMIT, cfg->per_ip_connections, MHD_OPTION_CONNECTION_TIMEOUT,
        idle, MHD_OPTION_LISTENING_ADDRESS_REUSE, 1u, MHD_OPTION_URI_LOG_CALLBACK, on_uri, srv,
        MHD_OPTION_NOTIFY_COMPLETED, on_completed, srv, MHD_OPTION_NOTIFY_CONNECTION, on_connection,
        srv, MHD_OPTION_END);
    if (!srv->daemon) {
        set_err(err, errlen, "cannot listen on %s (address in use or not permitted?)",
                cfg->listen ? cfg->listen : DEFAULT_LISTEN);
        goto fail;
    }
    const union MHD_DaemonInfo *di = MHD_get_daemon_info(srv->daemon, MHD_DAEMON_INFO_BIND_PORT);
    srv->port = di ? di->port : 0;
    return srv;
oom:
    set_err(err, errlen, "out of memory");
fail:
    if (srv) {
        hp_http_shutdown(srv);
        free_server(srv);
    }
    return NULL;
}

unsigned hp_http_port(const hp_http_server *srv) {
    return srv ? srv->port : 0;
}

/* Drains and stops. wake_fd (or -1): a readable byte there cuts the grace period short. */
static void shutdown_with(hp_http_server *srv, int wake_fd) {
    if (srv->daemon) {
        atomic_store(&srv->draining, 1);
        MHD_socket lfd = MHD_quiesce_daemon(srv->daemon);
        if (lfd != MHD_INVALID_SOCKET) close(lfd);
        uint64_t deadline = now_ns() + (uint64_t)srv->grace_ms * 1000000u;
        while (atomic_load(&srv->active) > 0 && now_ns() < deadline) {
            struct pollfd p = {.fd = wake_fd, .events = POLLIN};
            if (poll(&p, wake_fd >= 0 ? 1 : 0, 10) > 0) break;
        }
        MHD_stop_daemon(srv->daemon);
        srv->daemon = NULL;
    }
    if (srv->watchdog_started) {
        pthread_mutex_lock(&srv->lock);
        srv->watchdog_stop = 1;
        pthread_cond_broadcast(&srv->cond);
        pthread_mutex_unlock(&srv->lock);
        pthread_join(srv->watchdog, NULL);
        srv->watchdog_started = 0;
    }
}

void hp_http_shutdown(hp_http_server *srv) {
    if (srv) shutdown_with(srv, -1);
}

void hp_http_stop(hp_http_server *srv) {
    if (!srv) return;
    shutdown_with(srv, -1);
    free_server(srv);
}

/* Self-pipe: the handler may run on any thread (MHD's threads do not block signals). */
static volatile sig_atomic_t sig_wfd = -1;

static void on_signal(int sig) {
    int saved = errno;
    char c = (char)sig;
    if (sig_wfd >= 0) {
        ssize_t n = write(sig_wfd, &c, 1);
        (void)n;
    }
    errno = saved;
}

int hp_http_run_until_signal(hp_http_server *srv) {
    int fds[2] = {-1, -1}, ret = -1;
    struct sigaction sa, old_int, old_term;
    sigset_t old_mask;
    int have_int = 0, have_term = 0, have_mask = 0;
    if (!srv || !srv->daemon) return -1;
    if (pipe2(fds, O_CLOEXEC | O_NONBLOCK)) return -1;
    sig_wfd = fds[1];
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    if (sigaction(SIGINT, &sa, &old_int)) goto done;
    have_int = 1;
    if (sigaction(SIGTERM, &sa, &old_term)) goto done;
    have_term = 1;
    /* a caller may have blocked them while it started: one that came meanwhile arrives now */
    sigset_t stops;
    sigemptyset(&stops);
    sigaddset(&stops, SIGINT);
    sigaddset(&stops, SIGTERM);
    if (pthread_sigmask(SIG_UNBLOCK, &stops, &old_mask)) goto done;
    have_mask = 1;

    for (;;) {
        struct pollfd p = {.fd = fds[0], .events = POLLIN};
        int n = poll(&p, 1, -1);
        if (n > 0) break;
        if (n < 0 && errno != EINTR) goto done;
    }
    char c = 0;
    if (read(fds[0], &c, 1) != 1) c = 0;
    if (!srv->quiet)
        fprintf(stderr, "http: %s received, draining (up to %u ms)\n",
                c == SIGINT ? "SIGINT" : "SIGTERM", srv->grace_ms);
    shutdown_with(srv, fds[0]);
    ret = 0;
done:
    if (have_mask) pthread_sigmask(SIG_SETMASK, &old_mask, NULL);
    if (have_term) sigaction(SIGTERM, &old_term, NULL);
    if (have_int) sigaction(SIGINT, &old_int, NULL);
    sig_wfd = -1;
    close(fds[0]);
    close(fds[1]);
    return ret;
}
