/*
 * test_http_static.c - static files: index.html for "/", content types (a symlink's by its own
 * name), HEAD, directories (301 to the path with '/'), ETag and If-None-Match, a FIFO in the root,
 * and traversal attempts (../, %2e%2e, double encoding, backslashes, encoded NUL, absolute
 * paths, absolute-form targets, hidden files, symlinks escaping the root) over raw requests.
 */
#include "http_test_util.h"

#include <sys/stat.h>

static char base[64];
static char root[128];

static void write_file(const char *rel, const char *content) {
    char p[512];
    snprintf(p, sizeof p, "%s/%s", base, rel);
    FILE *f = fopen(p, "wb");
    REQUIRE(f);
    fputs(content, f);
    fclose(f);
}

static void make_tree(void) {
    strcpy(base, "/tmp/hp_static_XXXXXX");
    REQUIRE(mkdtemp(base));
    char p[512];
    snprintf(root, sizeof root, "%s/web", base);
    REQUIRE(mkdir(root, 0755) == 0);
    snprintf(p, sizeof p, "%s/web/sub", base);
    REQUIRE(mkdir(p, 0755) == 0);
    snprintf(p, sizeof p, "%s/web2", base); /* a sibling sharing the root's name as prefix */
    REQUIRE(mkdir(p, 0755) == 0);
    write_file("web/index.html", "<!doctype html><title>hp</title>");
    write_file("web/style.css", "body{}");
    write_file("web/app.js", "console.log(1)");
    write_file("web/hand.svg", "<svg/>");
    write_file("web/a.png", "\x89PNG");
    write_file("web/b.jpeg", "\xff\xd8\xff");
    write_file("web/c.jpg", "\xff\xd8\xff");
    write_file("web/data.json", "{}");
    write_file("web/favicon.ico", "ico");
    write_file("web/notes.txt", "notes");
    write_file("web/blob.bin", "bin");
    write_file("web/.secret", "SECRET-HIDDEN");
    write_file("web/sub/index.html", "sub index");
    write_file("web/sub/page.html", "sub page");
    write_file("outside.txt", "SECRET-OUTSIDE");
    write_file("web2/x.txt", "SECRET-SIBLING");
    snprintf(p, sizeof p, "%s/web/escape.txt", base);
    REQUIRE(symlink("../outside.txt", p) == 0);
    snprintf(p, sizeof p, "%s/web/passwd", base);
    REQUIRE(symlink("/etc/passwd", p) == 0);
    snprintf(p, sizeof p, "%s/web/sibling", base);
    char t[256];
    snprintf(t, sizeof t, "%s/web2", base);
    REQUIRE(symlink(t, p) == 0);
    snprintf(p, sizeof p, "%s/web/inside.html", base);
    REQUIRE(symlink("sub/page.html", p) == 0);       /* symlinks within the root are fine */
    snprintf(p, sizeof p, "%s/web/script.js", base); /* typed by its own name, not the target's */
    REQUIRE(symlink("blob.bin", p) == 0);
    snprintf(p, sizeof p, "%s/web/pipe.txt", base); /* opening it for reading waits for a writer */
    REQUIRE(mkfifo(p, 0644) == 0);
}

static void remove_tree(void) {
    char cmd[256];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", base);
    CHECK(system(cmd) == 0);
}

static void check_file(unsigned port, const char *path, const char *ctype, const char *content) {
    http_resp r;
    char h[256];
    http_get(port, path, &r);
    CHECKF(r.status == 200, "%s: %ld", path, r.status);
    CHECKF(resp_header(&r, "Content-Type", h, sizeof h) && strcmp(h, ctype) == 0, "%s: %s", path,
           resp_header(&r, "Content-Type", h, sizeof h) ? h : "(none)");
    CHECKF(r.len == strlen(content) && memcmp(r.body, content, r.len) == 0, "%s: %s", path, r.body);
    resp_free(&r);
}

/* A raw request line (curl would normalise it); returns the status, checks no secret leaks. */
static int raw_get(unsigned port, const char *target) {
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    char req[1024];
    snprintf(req, sizeof req, "GET %s HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", target);
    raw_sends(fd, req);
    char *resp = raw_read(fd, 3000, 0, NULL, NULL);
    int st = raw_status(resp);
    CHECKF(strstr(resp, "SECRET") == NULL && strstr(resp, "root:") == NULL, "%s leaked: %s", target,
           resp);
    if (st >= 400 && st != 505) {
        const char *b = strstr(resp, "\r\n\r\n");
        CHECKF(b && strstr(b, "{\"error\":{\"code\":"), "%s: not a JSON error: %s", target, resp);
    }
    free(resp);
    close(fd);
    return st;
}

/* "/sub" is a directory: 301 to "/sub/" with the query kept (its index's relative links would
 * resolve against "/"), under a prefix too. */
static void check_redirects(unsigned port) {
    static const char *const cases[][2] = {
        {"/sub?x=1&y=2", "/sub/?x=1&y=2"}, {"/sub", "/sub/"}, {"/assets/sub", "/assets/sub/"}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        http_resp r;
        char h[128];
        http_get(port, cases[i][0], &r);
        CHECKF(r.status == 301 && resp_header(&r, "Location", h, sizeof h) &&
                   strcmp(h, cases[i][1]) == 0,
               "%s: %ld, Location %s", cases[i][0], r.status,
               resp_header(&r, "Location", h, sizeof h) ? h : "(none)");
        resp_free(&r);
    }
}

/* A weak ETag on every file; If-None-Match naming it (or "*") is a 304 without a body. */
static void check_validators(unsigned port) {
    http_resp r;
    char tag[128], want[160];
    http_get(port, "/style.css", &r);
    REQUIRE(resp_header(&r, "ETag", tag, sizeof tag));
    CHECKF(strncmp(tag, "W/\"", 3) == 0 && tag[strlen(tag) - 1] == '"', "ETag %s", tag);
    resp_free(&r);
    const char *hit[] = {"%s", "\"other\", %s", "*", "W/\"x\",%s , \"y\""};
    for (size_t i = 0; i < sizeof hit / sizeof *hit; i++) {
        char hdr[256];
        snprintf(want, sizeof want, hit[i], tag);
        snprintf(hdr, sizeof hdr, "If-None-Match: %s", want);
        for (int headreq = 0; headreq < 2; headreq++) {
            req_opts o = {.header = hdr, .head = headreq};
            http_req(port, "/style.css", &o, &r);
            char got[128];
            CHECKF(r.status == 304 && r.len == 0 && resp_header(&r, "ETag", got, sizeof got) &&
                       strcmp(got, tag) == 0,
                   "%s (HEAD %d): %ld, %zu bytes", hdr, headreq, r.status, r.len);
            resp_free(&r);
        }
    }
    req_opts miss = {.header = "If-None-Match: \"other\""};
    http_req(port, "/style.css", &miss, &r);
    CHECK(r.status == 200 && r.len == 6);
    resp_free(&r);
    /* another file, another tag */
    http_get(port, "/notes.txt", &r);
    CHECK(resp_header(&r, "ETag", want, sizeof want) && strcmp(want, tag) != 0);
    resp_free(&r);
}

/* A FIFO in the root is no file: answered at once, and the workers stay free (opening it for
 * reading used to wait for a writer, holding a worker for good). */
static void check_fifo(unsigned port) {
    for (int i = 0; i < 4; i++) { /* more than the server's two threads */
        double t0 = now_s();
        http_resp r;
        http_get(port, "/pipe.txt", &r);
        CHECKF(r.status == 404 && now_s() - t0 < 2, "FIFO %d: %ld after %.1f s", i, r.status,
               now_s() - t0);
        resp_free(&r);
    }
    check_file(port, "/notes.txt", "text/plain; charset=utf-8", "notes");
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    make_tree();
    char err[256] = "";
    CHECK(hp_static_new("/nonexistent/dir", "/", err, sizeof err) == NULL && err[0]);
    CHECK(hp_static_new(root, "static", err, sizeof err) == NULL);
    hp_static_free(NULL);
    hp_static *st = hp_static_new(root, "/", err, sizeof err);
    REQUIRE(st);
    hp_static *st2 = hp_static_new(root, "/assets/", err, sizeof err);
    REQUIRE(st2);
    hp_http_route routes[] = {
        {"GET", "/hello", h_hello, NULL, NULL},
        {"GET", "/assets/*", hp_static_handler, st2, NULL},
        {"GET", "/*", hp_static_handler, st, NULL},
    };
    hp_http_config cfg = {.threads = 2, .routes = routes, .nroutes = 3, .quiet = 1};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);

    check_file(port, "/", "text/html; charset=utf-8", "<!doctype html><title>hp</title>");
    check_file(port, "/index.html", "text/html; charset=utf-8", "<!doctype html><title>hp</title>");
    check_file(port, "/style.css", "text/css; charset=utf-8", "body{}");
    check_file(port, "/app.js", "text/javascript; charset=utf-8", "console.log(1)");
    check_file(port, "/hand.svg", "image/svg+xml", "<svg/>");
    check_file(port, "/a.png", "image/png", "\x89PNG");
    check_file(port, "/b.jpeg", "image/jpeg", "\xff\xd8\xff");
    check_file(port, "/c.jpg", "image/jpeg", "\xff\xd8\xff");
    check_file(port, "/data.json", "application/json", "{}");
    check_file(port, "/favicon.ico", "image/x-icon", "ico");
    check_file(port, "/notes.txt", "text/plain; charset=utf-8", "notes");
    check_file(port, "/blob.bin", "application/octet-stream", "bin");
    check_file(port, "/sub/", "text/html; charset=utf-8", "sub index");
    check_file(port, "/sub/page.html", "text/html; charset=utf-8", "sub page");
    check_file(port, "/inside.html", "text/html; charset=utf-8", "sub page");
    check_file(port, "/script.js", "text/javascript; charset=utf-8", "bin");
    check_redirects(port);
    check_validators(port);
    check_fifo(port);
    check_file(port, "/assets/notes.txt", "text/plain; charset=utf-8", "notes");
    check_file(port, "/hello", "text/plain; charset=utf-8", "hello"); /* exact beats prefix */
    CHECK(strcmp(hp_static_content_type("A.PNG"), "image/png") == 0);
    CHECK(strcmp(hp_static_content_type(".png"), "application/octet-stream") == 0);
    CHECK(strcmp(hp_static_content_type("dir.d/file"), "application/octet-stream") == 0);

    http_resp r;
    char h[64];
    req_opts head = {.head = 1};
    http_req(port, "/style.css", &head, &r);
    CHECK(r.status == 200 && r.len == 0);
    CHECK(resp_header(&r, "Content-Length", h, sizeof h) && strcmp(h, "6") == 0);
    resp_free(&r);
    http_get(port, "/missing.html", &r);
    CHECK(r.status == 404 && is_json_error(r.body, r.len, "not_found"));
    resp_free(&r);
    req_opts post = {.method = "POST", .body = "x", .len = 1};
    http_req(port, "/index.html", &post, &r);
    CHECK(r.status == 405);
    resp_free(&r);

    struct {
        const char *target;
        int status;
    } attacks[] = {
        {"/../outside.txt", 400},
        {"/sub/../../outside.txt", 400},
        {"/%2e%2e/outside.txt", 400},
        {"/%2E%2E/%2e%2e/etc/passwd", 400},
        {"/..%2f..%2fetc%2fpasswd", 400},
        {"/%252e%252e/outside.txt", 400},
        {"/sub/..%5c..%5coutside.txt", 400},
        {"/sub\\..\\..\\outside.txt", 400},
        {"/index.html%00.png", 400},
        {"//etc/passwd", 400},
        {"/%2fetc%2fpasswd", 400},
        {"/./index.html", 400},
        {"/.secret", 404},
        {"/escape.txt", 404},
        {"/passwd", 404},
        {"/sibling/x.txt", 404},
        {"/etc/passwd", 404},
        {"/assets/../outside.txt", 400},
        {"/assets/%2e%2e/outside.txt", 400},
        {"http://127.0.0.1/etc/passwd", 0}, /* absolute-form: whatever it is, no leak */
        {"/%0d%0aX-Injected:%201", 400},
    };
    for (size_t i = 0; i < sizeof attacks / sizeof attacks[0]; i++) {
        int s = raw_get(port, attacks[i].target);
        if (attacks[i].status)
            CHECKF(s == attacks[i].status, "%s: %d, expected %d", attacks[i].target, s,
                   attacks[i].status);
        else
            CHECKF(s != 200, "%s: %d", attacks[i].target, s);
    }

    hp_http_stop(srv);
    hp_static_free(st);
    hp_static_free(st2);
    remove_tree();
    curl_global_cleanup();
    return hp_test_report("http_static");
}
