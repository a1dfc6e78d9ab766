/*
 * http.h - the HTTP/JSON layer of handpose over libmicrohttpd: start and stop a server, route
 * requests to handlers, parse requests (query, headers, raw or form bodies), build responses and
 * JSON errors, write one log line per request and feed hp_metrics.
 *
 * Ownership: hp_http_start() copies the config and its route table (strings included); the route
 * `user` pointers and cfg->metrics are borrowed and must outlive the server. A request and all
 * it points to is valid only during the handler call. A body or fd handed to the response becomes
 * the server's, also when the call fails.
 *
 * Errors: fallible calls return 0 or a negative value; those taking err/errlen write a message
 * there. Handlers answer HTTP errors with `return hp_http_error(resp, status, code, fmt, ...)`,
 * which produces {"error":{"code":"...","message":"..."}}; a handler returning a negative value
 * without having set an error status gets a generic 500.
 *
 * Logging: one line per request on stderr, "METHOD PATH STATUS BYTESB MICROSus" (path with
 * control bytes as \xNN; " (aborted)" appended when the connection ended without a complete
 * response, status 0 if none was sent). Requests MHD itself rejects as malformed (bad request
 * line, oversized headers, bad chunking) get MHD's small HTML error pages, not JSON.
 */
#ifndef HP_HTTP_H
#define HP_HTTP_H

#include <stddef.h>
#include <stdint.h>

typedef struct hp_http_server hp_http_server;
typedef struct hp_http_response hp_http_response;
typedef struct hp_metrics hp_metrics;

/* One query parameter, percent-decoded ('+' is a space). value is "" for "?flag". */
typedef struct hp_http_param {
    const char *name;
    const char *value;
    size_t value_len; /* values may hold NUL bytes (%00) */
} hp_http_param;

/* One form field (multipart/form-data or application/x-www-form-urlencoded). */
typedef struct hp_http_field {
    const char *name;
    const char *filename;      /* NULL unless the part is a file */
    const char *content_type;  /* the part's Content-Type, or NULL */
    const unsigned char *data; /* always NUL-terminated (not counted in size) */
    size_t size;
} hp_http_field;

typedef struct hp_http_request {
    const char *method;        /* "GET", "POST", ... */
    const char *path;          /* percent-decoded path without the query */
    const char *target;        /* the request-target exactly as sent (undecoded, with query) */
    const char *route;         /* path pattern of the matched route */
    const char *content_type;  /* Content-Type header or NULL */
    const unsigned char *body; /* raw body, NUL-terminated; NULL for form bodies and no body */
    size_t body_len;
    const hp_http_param *query;
    size_t nquery;
    const hp_http_field *fields; /* form fields in arrival order */
    size_t nfields;
    void *conn_; /* internal */
} hp_http_request;

/* Return 0 with the response set, or negative (see the header comment). */
typedef int (*hp_http_handler)(const hp_http_request *req, hp_http_response *resp, void *user);

typedef struct hp_http_route {
    const char *method; /* exact, upper case; a GET route also answers HEAD */
    const char *path;   /* exact path, or a prefix: "/static/" followed by a star */
    hp_http_handler handler;
    void *user;
    /* NULL: any body. Else comma-separated media types ("image/png,image/jpeg"); a request with
     * a body of another type is answered 415 before the body is read. */
    const char *accept;
} hp_http_route;

typedef struct hp_http_config {
    const char *listen;          /* "HOST:PORT", "[::1]:PORT", ":PORT"; NULL = "127.0.0.1:8080";
                                    port 0 = ephemeral (see hp_http_port) */
    unsigned threads;            /* 0 = number of online cores */
    unsigned max_connections;    /* 0 = 1024; split across the threads */
    unsigned per_ip_connections; /* 0 = unlimited */
    unsigned idle_timeout_s;     /* inactivity timeout, 0 = 15 s */
    unsigned request_timeout_ms; /* bound on reading one request from its request line and on
                                  * sending its answer, the handler's own time not counted, and
                                  * on the gap before the next (slowloris), 0 = 60 s */
    unsigned shutdown_grace_ms;  /* how long in-flight requests may finish, 0 = 10 s */
    size_t max_body;             /* 0 = 16 MiB; larger bodies get 413 */
    size_t max_bodies;           /* body bytes held by all requests at once, 0 = 8 * max_body;
                                  * a request that would pass it gets 503 */
    size_t max_fields;           /* form fields per request, 0 = 64 (more: 413) */
    size_t max_field_bytes;      /* bytes of one form field, 0 = max_body (more: 413) */
    const hp_http_route *routes;
    size_t nroutes;
    hp_metrics *metrics; /* optional, borrowed */
    int quiet;           /* nonzero: no per-request log line */
} hp_http_config;

hp_http_server *hp_http_start(const hp_http_config *cfg, char *err, size_t errlen);

/* 0 if spec is a HOST:PORT that hp_http_start can listen on (resolved, not bound), else -1 with
 * a message: lets a command refuse a bad address before its slow start. */
int hp_http_listen_check(const char *spec, char *err, size_t errlen);
/* The bound TCP port (useful with port 0). */
unsigned hp_http_port(const hp_http_server *srv);
/* Serve until SIGINT or SIGTERM, then drain (as hp_http_shutdown) and return 0; a second signal
 * skips the grace period. Both are unblocked in the calling thread meanwhile, so a caller that
 * blocked them before hp_http_start (its threads inherit the mask) gets one that came during its
 * start-up at once. Returns negative if the signal plumbing cannot be set up. The server
 * still has to be released with hp_http_stop(). */
int hp_http_run_until_signal(hp_http_server *srv);
/* Stop accepting, wait up to the grace period for in-flight requests (meanwhile new requests on
 * open connections get 503; with none in flight the daemon stops at once and idle connections are
 * closed), stop the daemon (which still waits for handlers already running: a thread cannot be
 * interrupted safely). Idempotent. */
void hp_http_shutdown(hp_http_server *srv);
/* hp_http_shutdown() and free. NULL is fine. */
void hp_http_stop(hp_http_server *srv);

/* Request accessors. */
/* First value of the query parameter `name` or NULL; *count (if given) = its occurrences. */
const char *hp_http_query(const hp_http_request *req, const char *name, size_t *count);
/* 0 if the first value of `name` holds a NUL byte (%00: its decoded length is longer than its
 * text), else 1 (also when absent). */
int hp_http_query_whole(const hp_http_request *req, const char *name);
/* Header value (case-insensitive name) or NULL. */
const char *hp_http_header(const hp_http_request *req, const char *name);
/* First form field `name` or NULL; *count (if given) = its occurrences. */
const hp_http_field *hp_http_field_get(const hp_http_request *req, const char *name, size_t *count);

/* Response building. The default is 200 with an empty body. */
void hp_http_set_status(hp_http_response *resp, int status);
/* Takes `body` (malloc'd) in every case; content_type NULL = application/octet-stream. */
int hp_http_set_body(hp_http_response *resp, const char *content_type, void *body, size_t len);
int hp_http_set_body_copy(hp_http_response *resp, const char *content_type, const void *data,
                          size_t len);
/* Takes `fd` (closed by the server in every case); serves `size` bytes from offset 0. */
int hp_http_set_file(hp_http_response *resp, const char *content_type, int fd, uint64_t size);
/* Extra header (copied). Fails on CR/LF/NUL or an empty name. */
int hp_http_add_header(hp_http_response *resp, const char *name, const char *value);
/* Sets status and a JSON error body; returns -status so handlers can `return` it. */
int hp_http_error(hp_http_response *resp, int status, const char *code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Appends `s` as a JSON string literal (quotes included) to a malloc'd buffer; invalid UTF-8
 * becomes U+FFFD. Returns 0 or -1 (out of memory; *buf is then freed and NULL). */
int hp_http_json_append_string(char **buf, size_t *len, size_t *cap, const char *s);

#endif
