/*
 * static.c - see static.h. Two layers against traversal: the decoded path is checked segment
 * by segment (and the raw target for an encoded NUL, which MHD's decoding would silently cut
 * off), then the file's realpath must lie below the root's realpath.
 */
#include "static.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

struct hp_static {
    char *root; /* realpath, no trailing slash (except "/") */
    size_t rootlen;
    char *prefix;
    size_t prefixlen;
};

hp_static *hp_static_new(const char *dir, const char *url_prefix, char *err, size_t errlen) {
    hp_static *st = NULL;
    char *root = NULL;
    const char *prefix = url_prefix ? url_prefix : "/";
    size_t plen = strlen(prefix);
    if (!dir || plen == 0 || prefix[0] != '/' || prefix[plen - 1] != '/') {
        snprintf(err, errlen, "static: a directory and a prefix like \"/\" or \"/static/\" needed");
        goto fail;
    }
    root = realpath(dir, NULL);
    struct stat sb;
    if (!root || stat(root, &sb) || !S_ISDIR(sb.st_mode)) {
        snprintf(err, errlen, "static: '%s' is not a directory: %s", dir,
                 root ? "not a directory" : strerror(errno));
        goto fail;
    }
    st = calloc(1, sizeof *st);
    if (!st || !(st->prefix = strdup(prefix))) {
        snprintf(err, errlen, "static: out of memory");
        goto fail;
    }
    st->root = root;
    st->rootlen = strlen(root);
    st->prefixlen = plen;
    return st;
fail:
    if (st) free(st->prefix);
    free(st);
    free(root);
    return NULL;
}

void hp_static_free(hp_static *st) {
    if (!st) return;
    free(st->root);
    free(st->prefix);
    free(st);
}

const char *hp_static_content_type(const char *name) {
    static const struct {
        const char *ext, *type;
    } types[] = {
        {"html", "text/html; charset=utf-8"},
        {"htm", "text/html; charset=utf-8"},
        {"css", "text/css; charset=utf-8"},
        {"js", "text/javascript; charset=utf-8"},
        {"mjs", "text/javascript; charset=utf-8"},
        {"svg", "image/svg+xml"},
        {"png", "image/png"},
        {"jpg", "image/jpeg"},
        {"jpeg", "image/jpeg"},
        {"json", "application/json"},
        {"ico", "image/x-icon"},
        {"txt", "text/plain; charset=utf-8"},
        {"map", "application/json"},
        {"wasm", "application/wasm"},
    };
    const char *base = name ? strrchr(name, '/') : NULL;
    base = base ? base + 1 : (name ? name : "");
    const char *dot = strrchr(base, '.');
    if (dot && dot != base) {
        for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
            if (strcasecmp(dot + 1, types[i].ext) == 0) return types[i].type;
    }
    return "application/octet-stream";
}

/* 0 if the path below the prefix is acceptable, else the HTTP status to answer. */
static int check_rel(const char *rel) {
    const char *seg = rel;
    for (;;) {
        const char *end = strchr(seg, '/');
        size_t n = end ? (size_t)(end - seg) : strlen(seg);
        if (n == 0 && end) return 400; /* "//": an absolute path smuggled in */
        if ((n == 1 && seg[0] == '.') || (n == 2 && seg[0] == '.' && seg[1] == '.')) return 400;
        for (size_t i = 0; i < n; i++) {
            unsigned char c = (unsigned char)seg[i];
            /* '%' left after decoding means double encoding ("%252e%252e"): refuse */
            if (c < 0x20 || c == 0x7f || c == '\\' || c == '%') return 400;
        }
        if (n > 0 && seg[0] == '.') return 404; /* hidden files are not published */
        if (!end) return 0;
        seg = end + 1;
    }
}

/* An encoded NUL, slash or backslash in the raw path is never legitimate for a file. */
static int raw_target_bad(const char *target) {
    for (const char *p = target; *p && *p != '?'; p++) {
        if (*p == '%' && p[1] && p[2]) {
            if (p[1] == '0' && p[2] == '0') return 1;
            if ((p[1] == '5') && (p[2] == 'c' || p[2] == 'C')) return 1;
        }
    }
    return 0;
}

/* A weak validator of the file's identity and version. */
static void make_etag(const struct stat *sb, char *buf, size_t len) {
    snprintf(buf, len, "W/\"%llx-%llx-%llx.%lx\"", (unsigned long long)sb->st_ino,
             (unsigned long long)sb->st_size, (unsigned long long)sb->st_mtim.tv_sec,
             (unsigned long)sb->st_mtim.tv_nsec);
}

/* Whether If-None-Match (a list of entity tags, or "*") names etag; weak comparison. */
static int etag_matches(const char *header, const char *etag) {
    if (!header) return 0;
    const char *tag = etag + 2; /* without "W/" */
    size_t tl = strlen(tag);
    for (const char *p = header; *p;) {
        while (*p == ' ' || *p == '\t' || *p == ',') p++;
        if (*p == '*') return 1;
        if (p[0] == 'W' && p[1] == '/') p += 2;
        const char *end = p;
        while (*end && *end != ',') end++;
        size_t n = (size_t)(end - p);
        while (n && (p[n - 1] == ' ' || p[n - 1] == '\t')) n--;
        if (n == tl && memcmp(p, tag, n) == 0) return 1;
        p = end;
    }
    return 0;
}

/* "/sub" names a directory: 301 to "/sub/" (with the query), so that the index's relative links
 * resolve below it. */
static int redirect_to_dir(const hp_http_request *req, hp_http_response *resp) {
    const char *t = req->target ? req->target : req->path;
    const char *q = strchr(t, '?');
    size_t pl = q ? (size_t)(q - t) : strlen(t);
    char *loc = malloc(strlen(t) + 2);
    if (!loc) return hp_http_error(resp, 500, "internal", "out of memory");
    memcpy(loc, t, pl);
    loc[pl] = '/';
    strcpy(loc + pl + 1, q ? q : "");
    int rc = hp_http_add_header(resp, "Location", loc);
    free(loc);
    if (rc) return hp_http_error(resp, 400, "bad_path", "invalid file path");
    static const char body[] = "a directory: its path ends with '/'\n";
    hp_http_set_status(resp, 301);
    return hp_http_set_body_copy(resp, "text/plain; charset=utf-8", body, sizeof body - 1);
}

/* The regular file open at fd (the response takes it), or a 304 when the client holds it. */
static int serve_file(const hp_http_request *req, hp_http_response *resp, int fd,
                      const struct stat *sb, const char *name) {
    char etag[96];
    make_etag(sb, etag, sizeof etag);
    /* opened without blocking (a FIFO would have waited for a writer); reads may block again */
    int fl = fcntl(fd, F_GETFL);
    if (fl >= 0) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
    if (hp_http_add_header(resp, "Cache-Control", "no-cache") ||
        hp_http_add_header(resp, "ETag", etag)) {
        close(fd);
        return hp_http_error(resp, 500, "internal", "out of memory");
    }
    if (etag_matches(hp_http_header(req, "If-None-Match"), etag)) {
        close(fd);
        hp_http_set_status(resp, 304);
        return 0;
    }
    return hp_http_set_file(resp, hp_static_content_type(name), fd, (uint64_t)sb->st_size);
}

int hp_static_handler(const hp_http_request *req, hp_http_response *resp, void *user) {
    hp_static *st = user;
    char *joined = NULL, *real = NULL;
    int fd = -1, ret;
    if (!st) return hp_http_error(resp, 500, "internal", "static files not configured");
    const char *path = req->path;
    if (strncmp(path, st->prefix, st->prefixlen) != 0) {
        ret = hp_http_error(resp, 404, "not_found", "no such file");
        goto done;
    }
    const char *rel = path + st->prefixlen;
    int bad = check_rel(rel);
    if (!bad && req->target && raw_target_bad(req->target)) bad = 400;
    if (bad) {
        ret = bad == 400 ? hp_http_error(resp, 400, "bad_path", "invalid file path")
                         : hp_http_error(resp, 404, "not_found", "no such file");
        goto done;
    }
    size_t rlen = strlen(rel);
    int want_index = rlen == 0 || rel[rlen - 1] == '/';
    size_t jl = st->rootlen + rlen + sizeof "/index.html" + 1;
    joined = malloc(jl);
    if (!joined) {
        ret = hp_http_error(resp, 500, "internal", "out of memory");
        goto done;
    }
    snprintf(joined, jl, "%s/%s%s", st->root, rel, want_index ? "index.html" : "");
    real = realpath(joined, NULL);
    /* Below the root means root + '/' as prefix: "/srv/web2" is not below "/srv/web". */
    if (!real || !(strncmp(real, st->root, st->rootlen) == 0 &&
                   (real[st->rootlen] == '/' || (st->rootlen == 1 && st->root[0] == '/')))) {
        ret = hp_http_error(resp, 404, "not_found", "no such file");
        goto done;
    }
    fd = open(real, O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    struct stat sb;
    if (fd < 0 || fstat(fd, &sb)) {
        ret = hp_http_error(resp, 404, "not_found", "no such file");
        goto done;
    }
    if (S_ISREG(sb.st_mode)) {
        /* the type of the name asked for: a link "app.js" to "bundle-v1" is still a script */
        ret = serve_file(req, resp, fd, &sb, joined);
        fd = -1; /* serve_file owns it now */
        goto done;
    }
    if (S_ISDIR(sb.st_mode) && !want_index) {
        ret = redirect_to_dir(req, resp);
        goto done;
    }
    ret = hp_http_error(resp, 404, "not_found", "no such file");
done:
    if (fd >= 0) close(fd);
    free(joined);
    free(real);
    return ret;
}
