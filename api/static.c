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
    for (int attempt = 0; attempt < 2; attempt++) {
        free(joined);
        free(real);
        real = NULL;
        size_t jl = st->rootlen + rlen + sizeof "/index.html" + 1;
        joined = malloc(jl);
        if (!joined) {
            ret = hp_http_error(resp, 500, "internal", "out of memory");
            goto done;
        }
        snprintf(joined, jl, "%s/%s%s", st->root, rel,
                 want_index ? (rlen && rel[rlen - 1] != '/' ? "/index.html" : "index.html") : "");
        real = realpath(joined, NULL);
        /* Below the root means root + '/' as prefix: "/srv/web2" is not below "/srv/web". */
        if (!real || !(strncmp(real, st->root, st->rootlen) == 0 &&
                       (real[st->rootlen] == '/' || (st->rootlen == 1 && st->root[0] == '/')))) {
            ret = hp_http_error(resp, 404, "not_found", "no such file");
            goto done;
        }
        fd = open(real, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
        struct stat sb;
        if (fd < 0 || fstat(fd, &sb)) {
            ret = hp_http_error(resp, 404, "not_found", "no such file");
            goto done;
        }
        if (S_ISREG(sb.st_mode)) {
            hp_http_add_header(resp, "Cache-Control", "no-cache");
            ret = hp_http_set_file(resp, hp_static_content_type(real), fd, (uint64_t)sb.st_size);
            fd = -1; /* the response owns it now */
            goto done;
        }
        close(fd);
        fd = -1;
        if (!S_ISDIR(sb.st_mode) || want_index) break;
        want_index = 1; /* "/sub" names a directory: serve its index.html */
    }
    ret = hp_http_error(resp, 404, "not_found", "no such file");
done:
    if (fd >= 0) close(fd);
    free(joined);
    free(real);
    return ret;
}
