/*
 * cmd_health.c - `handpose healthcheck [--url http://127.0.0.1:8080/healthz] [--timeout SEC]`:
 * the container's HEALTHCHECK without curl in the image. One plain HTTP/1.0 GET over a socket;
 * exit 0 when the status line says 200 within the timeout (connect, send and read together),
 * 1 otherwise (refused, timed out, other status, garbage), 2 for invalid arguments. Reasons go
 * to stderr; success prints nothing. Only http:// URLs: the service speaks plain HTTP.
 */
#include <errno.h>
#include <netdb.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

typedef struct health_url {
    char host[256];
    char port[8];
    char path[1024];
} health_url;

static int is_digit(char c) {
    return c >= '0' && c <= '9';
}

/* Splits http://HOST[:PORT][/PATH] (HOST may be [v6]); 0 or -1 with a message. */
static int url_parse(const char *url, health_url *u, char *err, size_t errlen) {
    const char *p = url, *h, *he;
    if (strncmp(p, "http://", 7)) {
        snprintf(err, errlen, "URL must start with http:// (got '%s')", url);
        return -1;
    }
    p += 7;
    if (*p == '[') {
        h = p + 1;
        he = strchr(h, ']');
        if (!he) {
            snprintf(err, errlen, "unterminated [ in '%s'", url);
            return -1;
        }
        p = he + 1;
    } else {
        h = p;
        he = p + strcspn(p, ":/?#");
        p = he;
    }
    size_t hl = (size_t)(he - h);
    if (hl == 0 || hl >= sizeof u->host) {
        snprintf(err, errlen, "URL has no usable host: '%s'", url);
        return -1;
    }
    memcpy(u->host, h, hl);
    u->host[hl] = 0;
    strcpy(u->port, "80");
    if (*p == ':') {
        char *end = (char *)++p;
        long port = is_digit(*p) ? strtol(p, &end, 10) : 0; /* digits only: no sign, no blank */
        if (end == p || port < 1 || port > 65535 || (*end && *end != '/')) {
            snprintf(err, errlen, "URL port must be 1..65535: '%s'", url);
            return -1;
        }
        snprintf(u->port, sizeof u->port, "%ld", port);
        p = end;
    }
    if (*p && *p != '/') {
        snprintf(err, errlen, "URL path must start with '/': '%s'", url);
        return -1;
    }
    if (strlen(p) >= sizeof u->path || strpbrk(p, " \r\n")) {
        snprintf(err, errlen, "URL path is too long or has spaces: '%s'", url);
        return -1;
    }
    strcpy(u->path, *p ? p : "/");
    return 0;
}

static long long now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* Waits for `events` on fd until the deadline: 1 ready, 0 timed out, -1 error. */
static int wait_fd(int fd, short events, long long deadline) {
    for (;;) {
        long long left = deadline - now_ms();
        if (left <= 0) return 0;
        struct pollfd pfd = {fd, events, 0};
        int r = poll(&pfd, 1, (int)left);
        if (r > 0) return 1;
        if (r == 0) return 0;
        if (errno != EINTR) return -1;
    }
}

/* A non-blocking connection to one of the host's addresses, or -1 with a message. */
static int connect_any(const health_url *u, long long deadline, char *err, size_t errlen) {
    struct addrinfo hints = {.ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM}, *res, *ai;
    int rc = getaddrinfo(u->host, u->port, &hints, &res);
    if (rc) {
        snprintf(err, errlen, "cannot resolve '%s': %s", u->host, gai_strerror(rc));
        return -1;
    }
    int fd = -1;
    snprintf(err, errlen, "no address for '%s'", u->host);
    for (ai = res; ai && fd < 0; ai = ai->ai_next) {
        fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        if (fd < 0) continue;
        int soerr = 0;
        socklen_t sl = sizeof soerr;
        if (connect(fd, ai->ai_addr, ai->ai_addrlen) && errno != EINPROGRESS) {
            soerr = errno;
        } else {
            int w = wait_fd(fd, POLLOUT, deadline);
            if (w == 0)
                soerr = ETIMEDOUT;
            else if (w < 0 || getsockopt(fd, SOL_SOCKET, SO_ERROR, &soerr, &sl))
                soerr = errno;
        }
        if (soerr) {
            snprintf(err, errlen, "connect to %s port %s: %s", u->host, u->port, strerror(soerr));
            close(fd);
            fd = -1;
        }
    }
    freeaddrinfo(res);
    return fd;
}

/* The status code of one GET, or -1 with a message. */
static int http_status(const health_url *u, long long deadline, char *err, size_t errlen) {
    char req[1400], buf[256];
    int fd = connect_any(u, deadline, err, errlen), status = -1;
    if (fd < 0) return -1;
    /* RFC 9110 Host: an IPv6 literal in brackets, and the port unless it is the default */
    int v6 = strchr(u->host, ':') != NULL, dflt = !strcmp(u->port, "80");
    int n = snprintf(req, sizeof req,
                     "GET %s HTTP/1.0\r\nHost: %s%s%s%s%s\r\nUser-Agent: handpose-healthcheck\r\n"
                     "Connection: close\r\n\r\n",
                     u->path, v6 ? "[" : "", u->host, v6 ? "]" : "", dflt ? "" : ":",
                     dflt ? "" : u->port);
    for (int sent = 0; sent < n;) {
        ssize_t w = send(fd, req + sent, (size_t)(n - sent), MSG_NOSIGNAL);
        if (w > 0) {
            sent += (int)w;
        } else if (w < 0 && errno != EAGAIN && errno != EINTR) {
            snprintf(err, errlen, "send: %s", strerror(errno));
            goto out;
        } else if (wait_fd(fd, POLLOUT, deadline) <= 0) {
            snprintf(err, errlen, "send timed out");
            goto out;
        }
    }
    size_t got = 0;
    while (got < sizeof buf - 1 && !memchr(buf, '\n', got)) {
        ssize_t r = recv(fd, buf + got, sizeof buf - 1 - got, 0);
        if (r > 0) {
            got += (size_t)r;
        } else if (r == 0) {
            break;
        } else if (errno != EAGAIN && errno != EINTR) {
            snprintf(err, errlen, "recv: %s", strerror(errno));
            goto out;
        } else if (wait_fd(fd, POLLIN, deadline) <= 0) {
            snprintf(err, errlen, "no response within the timeout");
            goto out;
        }
    }
    buf[got] = 0;
    /* "HTTP/1.x NNN" then a space or the line's end; anything else is not HTTP. */
    if (got < 12 || memcmp(buf, "HTTP/1.", 7) || (buf[7] != '0' && buf[7] != '1') ||
        buf[8] != ' ' || !is_digit(buf[9]) || !is_digit(buf[10]) || !is_digit(buf[11]) ||
        (got > 12 && buf[12] != ' ' && buf[12] != '\r' && buf[12] != '\n')) {
        buf[strcspn(buf, "\r\n")] = 0;
        snprintf(err, errlen, "not an HTTP status line: '%.60s'", buf);
        goto out;
    }
    status = (buf[9] - '0') * 100 + (buf[10] - '0') * 10 + (buf[11] - '0');
out:
    close(fd);
    return status;
}

/* Seconds as plain decimal digits with an optional fraction ("2", "0.5"): strtod alone would
 * take blanks, signs, hexadecimal and exponents. */
static int parse_seconds(const char *v, double *out) {
    size_t d = strspn(v, "0123456789"), f = 0;
    if (v[d] == '.') f = 1 + strspn(v + d + 1, "0123456789");
    if (!d || v[d + f] || f == 1) return -1;
    *out = strtod(v, NULL);
    return *out > 0 && *out <= 3600 ? 0 : -1;
}

static const char health_usage[] =
    "usage: handpose healthcheck [--url http://127.0.0.1:8080/healthz] [--timeout SEC]\n";

int hp_cmd_healthcheck(int argc, char **argv) {
    const char *url = NULL, *stimeout = NULL;
    const hp_cli_opt opts[] = {{"--url", NULL, &url, NULL}, {"--timeout", NULL, &stimeout, NULL}};
    int prc = hp_cli_parse("healthcheck", argc, argv, opts, 2, health_usage, NULL);
    if (prc) return prc == 1 ? 0 : 2;
    if (!url) url = "http://127.0.0.1:8080/healthz";
    double timeout = 3;
    if (stimeout && parse_seconds(stimeout, &timeout)) {
        fprintf(stderr, "handpose healthcheck: --timeout must be in (0, 3600] seconds\n");
        return 2;
    }
    health_url u;
    char err[512];
    if (url_parse(url, &u, err, sizeof err)) {
        fprintf(stderr, "handpose healthcheck: %s\n", err);
        return 2;
    }
    int status = http_status(&u, now_ms() + (long long)(timeout * 1000), err, sizeof err);
    if (status == 200) return 0;
    if (status >= 0) snprintf(err, sizeof err, "HTTP status %d", status);
    fprintf(stderr, "handpose healthcheck: %s: %s\n", url, err);
    return 1;
}
