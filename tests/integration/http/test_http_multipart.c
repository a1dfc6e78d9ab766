/*
 * test_http_multipart.c - form bodies: multipart/form-data with and without the required field,
 * file fields (bytes, name, type, split across MHD's buffer), duplicate fields, urlencoded
 * forms, field count and size caps (413), a body over the limit (413) and malformed forms (400).
 */
#include "http_test_util.h"

#define MAX_BODY (4u << 20)

static void post_mime(unsigned port, curl_mime *mime, http_resp *r) {
    CURL *dummy = NULL;
    (void)dummy;
    req_opts o = {.mime = mime};
    http_req(port, "/form", &o, r);
}

static void test_multipart(unsigned port) {
    CURL *c = curl_easy_init();
    http_resp r;

    /* with the field and a 300 KiB file (larger than MHD's buffer, so it arrives in pieces) */
    size_t flen = 300 * 1024;
    unsigned char *file = malloc(flen);
    unsigned sum = 0;
    for (size_t i = 0; i < flen; i++) {
        file[i] = (unsigned char)((i * 7919u) >> 3);
        sum = sum * 31u + file[i];
    }
    curl_mime *m = curl_mime_init(c);
    curl_mimepart *p = curl_mime_addpart(m);
    curl_mime_name(p, "name");
    curl_mime_data(p, "r\xc3\xa9sum\xc3\xa9 \"1\"", CURL_ZERO_TERMINATED);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "image");
    curl_mime_filename(p, "hand.png");
    curl_mime_type(p, "image/png");
    curl_mime_data(p, (const char *)file, flen);
    post_mime(port, m, &r);
    CHECKF(r.status == 200, "status %ld body %s", r.status, r.body);
    cJSON *j = cJSON_Parse(r.body);
    cJSON *v;
    CHECK((v = cJSON_GetObjectItemCaseSensitive(j, "name")) && cJSON_IsString(v) &&
          strcmp(v->valuestring, "r\xc3\xa9sum\xc3\xa9 \"1\"") == 0);
    CHECK((v = cJSON_GetObjectItemCaseSensitive(j, "image_bytes")) &&
          v->valuedouble == (double)flen);
    CHECK((v = cJSON_GetObjectItemCaseSensitive(j, "image_hash")) && v->valuedouble == (double)sum);
    CHECK((v = cJSON_GetObjectItemCaseSensitive(j, "filename")) &&
          strcmp(v->valuestring, "hand.png") == 0);
    CHECK((v = cJSON_GetObjectItemCaseSensitive(j, "image_type")) &&
          strcmp(v->valuestring, "image/png") == 0);
    CHECK((v = cJSON_GetObjectItemCaseSensitive(j, "nfields")) && v->valuedouble == 2);
    cJSON_Delete(j);
    resp_free(&r);
    curl_mime_free(m);

    /* without the field */
    m = curl_mime_init(c);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "other");
    curl_mime_data(p, "x", CURL_ZERO_TERMINATED);
    post_mime(port, m, &r);
    CHECK(r.status == 400 && is_json_error(r.body, r.len, "missing_field"));
    resp_free(&r);
    curl_mime_free(m);

    /* an empty value is present, not missing */
    m = curl_mime_init(c);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "name");
    curl_mime_data(p, "", 0);
    post_mime(port, m, &r);
    CHECKF(r.status == 200 && strstr(r.body, "\"name\":\"\""), "%ld %s", r.status, r.body);
    resp_free(&r);
    curl_mime_free(m);

    /* duplicated field */
    m = curl_mime_init(c);
    for (int i = 0; i < 2; i++) {
        p = curl_mime_addpart(m);
        curl_mime_name(p, "name");
        curl_mime_data(p, i ? "b" : "a", CURL_ZERO_TERMINATED);
    }
    post_mime(port, m, &r);
    CHECK(r.status == 400 && is_json_error(r.body, r.len, "duplicate_field"));
    resp_free(&r);
    curl_mime_free(m);

    /* an empty field and then a file of the same name are two fields: the empty one's first
     * piece had let the file pass as its continuation */
    m = curl_mime_init(c);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "name");
    curl_mime_data(p, "", 0);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "name");
    curl_mime_filename(p, "n.txt");
    curl_mime_data(p, "b", CURL_ZERO_TERMINATED);
    post_mime(port, m, &r);
    CHECKF(r.status == 400 && is_json_error(r.body, r.len, "duplicate_field"), "%ld %s", r.status,
           r.body);
    resp_free(&r);
    curl_mime_free(m);

    /* too many fields: the cap is 8 here */
    m = curl_mime_init(c);
    for (int i = 0; i < 9; i++) {
        char nm[16];
        snprintf(nm, sizeof nm, "f%d", i);
        p = curl_mime_addpart(m);
        curl_mime_name(p, nm);
        curl_mime_data(p, "v", CURL_ZERO_TERMINATED);
    }
    post_mime(port, m, &r);
    CHECK(r.status == 413 && is_json_error(r.body, r.len, "payload_too_large"));
    resp_free(&r);
    curl_mime_free(m);

    /* one field over max_field_bytes (1 MiB), body still under max_body */
    m = curl_mime_init(c);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "name");
    curl_mime_data(p, "n", CURL_ZERO_TERMINATED);
    p = curl_mime_addpart(m);
    curl_mime_name(p, "image");
    curl_mime_filename(p, "big.bin");
    unsigned char *big = calloc(1, (1u << 20) + 10);
    curl_mime_data(p, (const char *)big, (1u << 20) + 10);
    post_mime(port, m, &r);
    CHECK(r.status == 413);
    resp_free(&r);
    curl_mime_free(m);

    /* the whole body over max_body: 413 (curl sends a Content-Length, so rejected early) */
    m = curl_mime_init(c);
    for (int i = 0; i < 5; i++) {
        p = curl_mime_addpart(m);
        curl_mime_name(p, "image");
        curl_mime_filename(p, "big.bin");
        curl_mime_data(p, (const char *)big, (1u << 20) - 100);
    }
    post_mime(port, m, &r);
    CHECK(r.status == 413);
    resp_free(&r);
    curl_mime_free(m);
    free(big);
    free(file);
    curl_easy_cleanup(c);
}

static void test_urlencoded_and_malformed(unsigned port) {
    http_resp r;
    req_opts u = {.ctype = "application/x-www-form-urlencoded",
                  .body = "name=a%20b%26c&x=1",
                  .len = strlen("name=a%20b%26c&x=1")};
    http_req(port, "/form", &u, &r);
    CHECKF(r.status == 200 && strstr(r.body, "\"name\":\"a b&c\""), "%ld %s", r.status, r.body);
    resp_free(&r);

    /* multipart without a boundary */
    req_opts nb = {.ctype = "multipart/form-data", .body = "--x\r\n\r\n", .len = 7};
    http_req(port, "/form", &nb, &r);
    CHECK(r.status == 400 && is_json_error(r.body, r.len, "bad_request"));
    resp_free(&r);

    /* a body that never opens a part: the handler sees no field */
    const char *junk = "this is not multipart at all";
    req_opts bj = {.ctype = "multipart/form-data; boundary=XyZ", .body = junk, .len = strlen(junk)};
    http_req(port, "/form", &bj, &r);
    CHECK(r.status == 400);
    resp_free(&r);

    /* a long boundary (70 chars, the RFC maximum) needs the post processor buffer to fit it */
    char bnd[71];
    memset(bnd, 'B', 70);
    bnd[70] = '\0';
    char body[1024], ct[128];
    int n =
        snprintf(body, sizeof body,
                 "--%s\r\nContent-Disposition: form-data; name=\"name\"\r\n\r\nlong\r\n--%s--\r\n",
                 bnd, bnd);
    snprintf(ct, sizeof ct, "multipart/form-data; boundary=%s", bnd);
    req_opts lb = {.ctype = ct, .body = body, .len = (size_t)n};
    http_req(port, "/form", &lb, &r);
    CHECKF(r.status == 200 && strstr(r.body, "\"name\":\"long\""), "%ld %s", r.status, r.body);
    resp_free(&r);

    /* a parameter or blanks after the boundary: refused with a message saying why (MHD would
     * take them for part of the boundary and find no field); a quoted boundary with a blank, and
     * a parameter before the boundary, read */
    static const struct {
        const char *ct, *bnd;
        long status;
    } rows[] = {
        {"multipart/form-data; boundary=qq; charset=utf-8", "qq", 400},
        {"multipart/form-data; boundary=\"q q\"", "q q", 200},
        {"multipart/form-data; boundary=qq  ", "qq", 400},
        {"multipart/form-data; charset=utf-8; boundary=qq", "qq", 200},
    };
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; i++) {
        n = snprintf(body, sizeof body,
                     "--%s\r\nContent-Disposition: form-data; name=\"name\"\r\n\r\nv\r\n--%s--\r\n",
                     rows[i].bnd, rows[i].bnd);
        req_opts o = {.ctype = rows[i].ct, .body = body, .len = (size_t)n};
        http_req(port, "/form", &o, &r);
        if (rows[i].status == 400)
            CHECKF(r.status == 400 && is_json_error(r.body, r.len, "bad_request") &&
                       strstr(r.body, "last parameter"),
                   "%s: %ld %s", rows[i].ct, r.status, r.body);
        else
            CHECKF(r.status == 200 && strstr(r.body, "\"name\":\"v\""), "%s: %ld %s", rows[i].ct,
                   r.status, r.body);
        resp_free(&r);
    }

    /* truncated multipart over a raw socket: the client closes mid-body (no leak, no crash) */
    int fd = raw_connect(port);
    REQUIRE(fd >= 0);
    raw_sends(fd,
              "POST /form HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=qq\r\n"
              "Content-Length: 500\r\n\r\n--qq\r\nContent-Disposition: form-data; "
              "name=\"name\"\r\n\r\nabc");
    sleep_ms(100);
    close(fd);

    /* chunked multipart works too */
    fd = raw_connect(port);
    REQUIRE(fd >= 0);
    const char *part =
        "--qq\r\nContent-Disposition: form-data; name=\"name\"\r\n\r\nchunky\r\n--qq--\r\n";
    char req[1024];
    snprintf(req, sizeof req,
             "POST /form HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; boundary=qq\r\n"
             "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n%zx\r\n%s\r\n0\r\n\r\n",
             strlen(part), part);
    raw_sends(fd, req);
    char *resp = raw_read(fd, 3000, 0, NULL, NULL);
    CHECKF(raw_status(resp) == 200 && strstr(resp, "\"name\":\"chunky\""), "%s", resp);
    free(resp);
    close(fd);
}

int main(void) {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    hp_http_route routes[] = {
        {"POST", "/form", h_form, NULL, "multipart/form-data,application/x-www-form-urlencoded"},
    };
    hp_http_config cfg = {.threads = 2,
                          .max_body = MAX_BODY,
                          .max_fields = 8,
                          .max_field_bytes = 1u << 20,
                          .routes = routes,
                          .nroutes = 1};
    hp_http_server *srv = start_server(&cfg);
    REQUIRE(srv);
    unsigned port = hp_http_port(srv);
    test_multipart(port);
    test_urlencoded_and_malformed(port);
    hp_http_stop(srv);
    curl_global_cleanup();
    return hp_test_report("http_multipart");
}
