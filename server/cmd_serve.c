/*
 * cmd_serve.c - `handpose serve [--db hand.db] [--listen 127.0.0.1:8080]
 * [--threads N]
 * [--web DIR] [--max-body BYTES] [--timeout SEC] [--max-connections N] [--cache
 * N]`: the HTTP service over a read-only database. Routes so far: GET /render
 * (SVG or JSON of a pose's visible polygons), /mesh (its OBJ), /model, /views,
 * /healthz, /metrics and the static page. The database is checked before the
 * server starts; a missing or foreign file names `handpose build`.
 * SIGINT/SIGTERM drain in-flight requests and exit 0.
 */
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd_mesh.h"
#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_estimate.h"
#include "hp_estimate_image.h"
#include "hp_preprocess.h"
#include "http.h"
#include "metrics.h"
#include "scene_json.h"
#include "serve_estimate.h"
#include "static.h"
#include "store.h"
#include "svg.h"

typedef struct service {
    store *st;
    store_cache *cache;
    pthread_mutex_t lock; /* the store's SQLite connection serves one thread at a time */
    hp_metrics *metrics;
    const char *db;
    int nviews;
    int64_t valid_combinations; /* read at start: handlers reach the store only under lock */
} service;

/* Reads the pose fields from the query: each at most once (400 otherwise), as
 * POSE text. */
static int pose_from_query(const hp_http_request *req, hp_http_response *resp, char *out,
                           size_t outlen) {
    static const char *keys[] = {"view", "roll", "thumb", "index", "middle", "ring", "pinky"};
    size_t used = 0;
    out[0] = 0;
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++) {
        size_t count = 0;
        const char *v = hp_http_query(req, keys[k], &count);
        if (count > 1)
            return hp_http_error(resp, 400, "bad_parameter", "parameter '%s' is given %zu times",
                                 keys[k], count);
        if (!v) continue;
        /* the POSE text joins fields with ',': a value carrying one (or a NUL, a
         * space, '=') could smuggle in another field, so only number characters
         * pass */
        if (strspn(v, "0123456789+-.eE") != strlen(v) || !hp_http_query_whole(req, keys[k]))
            return hp_http_error(resp, 400, "bad_parameter", "parameter '%s' is not a number",
                                 keys[k]);
        used += (size_t)snprintf(out + used, outlen - used, "%s%s=%s", used ? "," : "", keys[k], v);
        if (used >= outlen)
            return hp_http_error(resp, 400, "bad_parameter", "parameter '%s' is too long", keys[k]);
    }
    return 0;
}

/* The request's pose, or a 400 naming the parameter (the same checks for every
 * pose route). */
static int request_pose(const service *sv, const hp_http_request *req, hp_http_response *resp,
                        hp_pose *pose) {
    char text[512], err[512];
    int rc = pose_from_query(req, resp, text, sizeof text);
    if (rc) return rc;
    if (hp_pose_parse(text, sv->nviews, pose, err, sizeof err))
        return hp_http_error(resp, 400, "bad_parameter", "%s", err);
    return 0;
}

/* The answer to store_pose_possible() != 1: 422 naming the colliding fingers,
 * or a logged 500. */
static int impossible_or_internal(hp_http_response *resp, int possible, const char *why) {
    if (possible == 0)
        return hp_http_error(resp, 422, "impossible_pose",
                             "impossible finger combination, these fingers collide: %s", why);
    fprintf(stderr, "handpose serve: %s\n", why);
    return hp_http_error(resp, 500, "internal", "the database could not be read");
}

static int handle_render(const hp_http_request *req, hp_http_response *resp, void *user) {
    service *sv = user;
    char err[512];
    hp_pose pose;
    int rc = request_pose(sv, req, resp, &pose);
    if (rc) return rc;
    unsigned mask = (1u << HP_NPARTS) - 1;
    size_t count = 0;
    const char *parts = hp_http_query(req, "parts", &count);
    if (count > 1)
        return hp_http_error(resp, 400, "bad_parameter", "parameter 'parts' is repeated");
    /* a %00 would cut the value short of what was sent ("format=json%00xx" read as json) */
    if (!hp_http_query_whole(req, "parts") || !hp_http_query_whole(req, "format"))
        return hp_http_error(resp, 400, "bad_parameter", "a parameter holds a NUL byte (%%00)");
    if (parts && hp_parts_parse(parts, &mask, err, sizeof err))
        return hp_http_error(resp, 400, "bad_parameter", "%s", err);
    const char *format = hp_http_query(req, "format", &count);
    if (count > 1 || (format && strcmp(format, "svg") && strcmp(format, "json")))
        return hp_http_error(resp, 400, "bad_parameter", "format must be svg or json");
    int json = format && !strcmp(format, "json");

    hp_component *comps[HP_NPARTS];
    int held[HP_NPARTS][2], n = 0, possible;
    pthread_mutex_lock(&sv->lock);
    possible = store_pose_possible(sv->st, pose.setting, err, sizeof err);
    for (int p = 0; possible == 1 && p < HP_NPARTS; p++) {
        if (!(mask >> p & 1)) continue;
        const hp_component *c;
        if (store_cache_get(sv->cache, sv->st, pose.view, p, pose.setting[p], &c, err,
                            sizeof err)) {
            possible = -1;
            break;
        }
        comps[n] = (hp_component *)c;
        held[n][0] = p;
        held[n++][1] = pose.setting[p];
    }
    /* fingers without the palm may need it, hidden, to be joined (hp_pose_render) */
    const hp_component *palm = NULL;
    if (possible == 1 && !(mask & 1) && n >= 2 &&
        store_cache_get(sv->cache, sv->st, pose.view, HP_PART_PALM, 0, &palm, err, sizeof err)) {
        palm = NULL;
        possible = -1;
    }
    pthread_mutex_unlock(&sv->lock);
    int status = 0;
    if (possible != 1) {
        status = impossible_or_internal(resp, possible, err);
    } else {
        hp_renderer *r = hp_renderer_new();
        hp_result res;
        char *buf = NULL;
        size_t blen = 0;
        FILE *mem = NULL;
        double *xy = NULL;
        if (!r || hp_pose_render(r, (const hp_component *const *)comps, (uint32_t)n, palm, &res,
                                 err, sizeof err)) {
            fprintf(stderr, "handpose serve: render: %s\n", r ? err : "out of memory");
            status = hp_http_error(resp, 500, "internal", "the pose could not be rendered");
        } else if (!(xy = malloc((2 * (size_t)res.npoints + 1) * sizeof *xy)) ||
                   !(mem = open_memstream(&buf, &blen))) {
            status = hp_http_error(resp, 500, "internal", "out of memory");
        } else {
            double c, s;
            hp_pose_roll_cos_sin(pose.roll_deg, &c, &s);
            for (uint32_t i = 0; i < res.npoints; i++) {
                xy[2 * i] = c * res.xy[2 * i] - s * res.xy[2 * i + 1];
                xy[2 * i + 1] = s * res.xy[2 * i] + c * res.xy[2 * i + 1];
            }
            res.xy = xy;
            const char *names[HP_NPARTS], *colors[HP_NPARTS];
            for (int p = 0; p < HP_NPARTS; p++) {
                names[p] = hp_hand_part_name(p);
                colors[p] = hp_hand_part_color(p);
            }
            hp_svg_style style = {1 / HP_MODEL_SCALE, HP_NPARTS, colors, names};
            int wr = json ? hp_result_write_json(mem, &res, 1 / HP_MODEL_SCALE, HP_NPARTS, names)
                          : hp_svg_write(mem, &res, &style);
            if (fclose(mem) || wr) {
                status = hp_http_error(resp, 500, "internal", "the answer could not be written");
            } else {
                hp_http_set_body(resp, json ? "application/json" : "image/svg+xml", buf, blen);
                buf = NULL;
                hp_metrics_counter_add(sv->metrics, "renders_total", 1);
            }
        }
        free(buf);
        free(xy);
        hp_renderer_free(r);
    }
    for (int i = 0; i < n; i++) store_cache_release(sv->cache, pose.view, held[i][0], held[i][1]);
    if (palm) store_cache_release(sv->cache, pose.view, HP_PART_PALM, 0);
    return status;
}

/* GET /mesh: the pose's OBJ, the same bytes as `handpose mesh` (hp_mesh_obj).
 */
static int handle_mesh(const hp_http_request *req, hp_http_response *resp, void *user) {
    service *sv = user;
    char err[512];
    hp_pose pose;
    int rc = request_pose(sv, req, resp, &pose);
    if (rc) return rc;
    double dir[3], up[3];
    pthread_mutex_lock(&sv->lock);
    int possible = store_pose_possible(sv->st, pose.setting, err, sizeof err);
    if (possible == 1 && store_view(sv->st, pose.view, dir, up, err, sizeof err)) possible = -1;
    pthread_mutex_unlock(&sv->lock);
    if (possible != 1) return impossible_or_internal(resp, possible, err);
    char *buf;
    size_t len;
    if (hp_mesh_obj(&pose, dir, up, &buf, &len, err, sizeof err)) {
        fprintf(stderr, "handpose serve: mesh: %s\n", err);
        return hp_http_error(resp, 500, "internal", "the mesh could not be written");
    }
    return hp_http_set_body(resp, "model/obj", buf, len);
}

/* GET /metrics: the decoded-component cache's counts as gauges, then the registry. Reading and
 * setting are one step, so two scrapes at once cannot leave the older reading last (hits and
 * misses going backwards). */
static int handle_metrics(const hp_http_request *req, hp_http_response *resp, void *user) {
    static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
    service *sv = user;
    uint64_t hits = 0, misses = 0;
    size_t size = 0;
    pthread_mutex_lock(&mu);
    store_cache_counts(sv->cache, &hits, &misses, &size);
    hp_metrics_gauge_set(sv->metrics, "component_cache_hits", (double)hits);
    hp_metrics_gauge_set(sv->metrics, "component_cache_misses", (double)misses);
    hp_metrics_gauge_set(sv->metrics, "component_cache_entries", (double)size);
    hp_metrics_gauge_set(sv->metrics, "image_decode_pixels_peak",
                         (double)hp_estimate_decode_peak());
    pthread_mutex_unlock(&mu);
    return hp_metrics_handler(req, resp, sv->metrics);
}

static int handle_healthz(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    service *sv = user;
    char *path = NULL, *body = NULL;
    size_t len = 0, cap = 0;
    /* the database path may be of any length: the body is sized for it */
    if (!hp_http_json_append_string(&path, &len, &cap, sv->db)) body = malloc(len + 96);
    if (!body) {
        free(path);
        return hp_http_error(resp, 500, "internal", "out of memory");
    }
    int n = snprintf(body, len + 96, "{\"status\": \"ok\", \"views\": %d, \"database\": %s}\n",
                     sv->nviews, path);
    free(path);
    return hp_http_set_body(resp, "application/json", body, (size_t)n);
}

static int handle_model(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    service *sv = user;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return hp_http_error(resp, 500, "internal", "out of memory");
    fputs("{\"parts\": [", f);
    for (int p = 0; p < HP_NPARTS; p++) {
        fprintf(f, "%s{\"name\": \"%s\", \"color\": \"%s\", \"settings\": [", p ? ", " : "",
                hp_hand_part_name(p), hp_hand_part_color(p));
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            const hp_hand_setting *st = hp_hand_setting_get(p, s);
            fprintf(f, "%s{\"index\": %d, \"name\": \"%s\", \"joints_deg\": {", s ? ", " : "", s,
                    st->name);
            for (int j = 0; j < st->njoints; j++)
                fprintf(f, "%s\"%s\": %g", j ? ", " : "", st->joints[j].joint, st->joints[j].deg);
            fputs("}}", f);
        }
        fputs("]}", f);
    }
    fprintf(f, "], \"views\": %d, \"valid_combinations\": %lld}\n", sv->nviews,
            (long long)sv->valid_combinations);
    if (fclose(f)) {
        free(buf);
        return hp_http_error(resp, 500, "internal", "out of memory");
    }
    return hp_http_set_body(resp, "application/json", buf, len);
}

static int handle_views(const hp_http_request *req, hp_http_response *resp, void *user) {
    (void)req;
    service *sv = user;
    char *buf = NULL, err[256];
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return hp_http_error(resp, 500, "internal", "out of memory");
    fputs("{\"views\": [", f);
    pthread_mutex_lock(&sv->lock);
    int failed = 0;
    for (int v = 0; v < sv->nviews; v++) {
        double d[3], u[3];
        if ((failed = store_view(sv->st, v, d, u, err, sizeof err) != 0)) break;
        fprintf(f,
                "%s{\"index\": %d, \"direction\": [%.9f, %.9f, %.9f], \"up\": "
                "[%.9f, %.9f, %.9f]}",
                v ? ",\n " : "\n ", v, d[0], d[1], d[2], u[0], u[1], u[2]);
    }
    pthread_mutex_unlock(&sv->lock);
    fputs("]}\n", f);
    if (fclose(f) || failed) { /* a list cut short is no answer */
        free(buf);
        if (failed) fprintf(stderr, "handpose serve: views: %s\n", err);
        return hp_http_error(resp, 500, "internal",
                             failed ? "the views could not be read" : "out of memory");
    }
    return hp_http_set_body(resp, "application/json", buf, len);
}

/* An unsigned option value in [lo, hi]; -1 with a message naming the option
 * otherwise. */
static const char serve_usage[] =
    "usage: handpose serve [--db hand.db] [--listen 127.0.0.1:8080] [--threads "
    "N] [--web DIR]\n"
    "                      [--max-body BYTES] [--timeout SEC] "
    "[--max-connections N] [--cache N]\n"
    "                      [--budget N] [--max-budget N] [--vp-cache N] [--decode-wait MS]\n"
    "  --threads          worker threads (default: the online cores)\n"
    "  --max-body         largest request body, larger ones get 413 (default "
    "16777216)\n"
    "  --timeout          per-connection inactivity and per-request time limit "
    "(default 15)\n"
    "  --max-connections  open connections at once (default 1024)\n"
    "  --cache            decoded components kept in the shared cache (default 8192: "
    "all of a 130-view database)\n"
    "  --budget           renders per POST /estimate unless the query says "
    "(default 300)\n"
    "  --max-budget       the largest budget a query may ask for; more is a 400 "
    "(1..200000, default 20000 or --budget; a lower one also caps the default --budget)\n"
    "  --vp-cache         vantage-point features kept in memory (default "
    "4096)\n"
    "  --decode-wait      how long an upload may wait for room to decode before a 503 "
    "(0..60000 ms, default 5000)\n";

int hp_cmd_serve(int argc, char **argv) {
    const char *db = NULL, *listen = NULL, *web = NULL, *sthreads = NULL, *sbody = NULL,
               *stimeout = NULL, *sconn = NULL, *scache = NULL, *sbudget = NULL, *smax = NULL,
               *svp = NULL, *swait = NULL;
    const hp_cli_opt opts[] = {{"--db", NULL, &db, NULL},
                               {"--listen", NULL, &listen, NULL},
                               {"--web", NULL, &web, NULL},
                               {"--threads", NULL, &sthreads, NULL},
                               {"--max-body", NULL, &sbody, NULL},
                               {"--timeout", NULL, &stimeout, NULL},
                               {"--max-connections", NULL, &sconn, NULL},
                               {"--cache", NULL, &scache, NULL},
                               {"--budget", NULL, &sbudget, NULL},
                               {"--max-budget", NULL, &smax, NULL},
                               {"--vp-cache", NULL, &svp, NULL},
                               {"--decode-wait", NULL, &swait, NULL}};
    /* A stop asked for while the service starts (the listen address resolves, the database
     * loads) stays pending until it can drain: unhandled, SIGTERM would kill the start outright,
     * or, for a container's PID 1, be ignored (docker stop then waits out its grace period).
     * hp_http_run_until_signal takes it. */
    sigset_t stops;
    sigemptyset(&stops);
    sigaddset(&stops, SIGINT);
    sigaddset(&stops, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stops, NULL);
    int prc =
        hp_cli_parse("serve", argc, argv, opts, sizeof opts / sizeof *opts, serve_usage, NULL);
    if (prc) return prc == 1 ? 0 : 2;
    if (!db) db = "hand.db";
    if (!listen) listen = "127.0.0.1:8080";
    if (!web) web = "web";
    uint64_t threads = 0, max_body = 16u << 20, timeout = 15, max_conn = 1024, cache = 8192;
    uint64_t budget = HP_ESTIMATE_DEFAULT_BUDGET, vp_cache = HP_ESTIMATE_DEFAULT_CACHE;
    uint64_t max_budget = HP_SERVE_DEFAULT_MAX_BUDGET, decode_wait = HP_ESTIMATE_GATE_WAIT_MS;
    int budget_given = sbudget != NULL;
    if ((sthreads && hp_cli_uint("serve", "--threads", sthreads, 1, 256, &threads)) ||
        (sbody && hp_cli_uint("serve", "--max-body", sbody, 1, (uint64_t)1 << 32, &max_body)) ||
        (stimeout && hp_cli_uint("serve", "--timeout", stimeout, 1, 3600, &timeout)) ||
        (sconn && hp_cli_uint("serve", "--max-connections", sconn, 1, 65536, &max_conn)) ||
        (sbudget && hp_cli_uint("serve", "--budget", sbudget, 1, HP_SERVE_MAX_BUDGET, &budget)) ||
        (smax && hp_cli_uint("serve", "--max-budget", smax, 1, HP_SERVE_MAX_BUDGET, &max_budget)) ||
        (svp && hp_cli_uint("serve", "--vp-cache", svp, 0, (uint64_t)1 << 24, &vp_cache)) ||
        (scache && hp_cli_uint("serve", "--cache", scache, 1, (uint64_t)1 << 24, &cache)) ||
        (swait && hp_cli_uint("serve", "--decode-wait", swait, 0, 60000, &decode_wait))) {
        fputs(serve_usage, stderr);
        return 2;
    }
    if (!budget_given && budget > max_budget)
        budget = max_budget; /* a low cap lowers the default */
    if (budget_given && !smax && budget > max_budget)
        max_budget = budget; /* and a large default budget raises the default cap */
    if (budget > max_budget) {
        fprintf(stderr, "handpose serve: --budget %llu is above --max-budget %llu\n%s",
                (unsigned long long)budget, (unsigned long long)max_budget, serve_usage);
        return 2;
    }
    char err[512];
    if (hp_http_listen_check(listen, err, sizeof err)) {
        fprintf(stderr, "handpose serve: %s\n%s", err, serve_usage);
        return 2;
    }
    service sv = {0};
    sv.db = db;
    sv.st = store_open(db, err, sizeof err);
    if (!sv.st) {
        fprintf(stderr, "handpose serve: %s\n", err);
        return 1;
    }
    sv.nviews = store_nviews(sv.st);
    sv.valid_combinations = -1; /* -1 in /model: a database that does not record it */
    store_meta_int(sv.st, "valid_combinations", &sv.valid_combinations, NULL, 0);
    sv.cache = store_cache_new((size_t)cache);
    sv.metrics = hp_metrics_new();
    if (!sv.cache || !sv.metrics) {
        fprintf(stderr, "handpose serve: out of memory\n");
        store_cache_free(sv.cache);
        hp_metrics_free(sv.metrics);
        store_close(sv.st);
        return 1;
    }
    pthread_mutex_init(&sv.lock, NULL);
    hp_estimate_set_decode_wait((unsigned)decode_wait);
    hp_serve_estimate *se =
        hp_serve_estimate_new(sv.st, (size_t)vp_cache, (uint32_t)budget, (uint32_t)max_budget,
                              sv.metrics, err, sizeof err);
    if (!se) {
        fprintf(stderr, "handpose serve: %s\n", err);
        store_cache_free(sv.cache);
        hp_metrics_free(sv.metrics);
        store_close(sv.st);
        pthread_mutex_destroy(&sv.lock);
        return 1;
    }
    hp_static *st = hp_static_new(web, "/", err, sizeof err); /* optional: the page comes later */
    hp_http_route routes[16] = {
        {"GET", "/render", handle_render, &sv, NULL},
        {"GET", "/mesh", handle_mesh, &sv, NULL},
        {"GET", "/model", handle_model, &sv, NULL},
        {"GET", "/views", handle_views, &sv, NULL},
        {"GET", "/healthz", handle_healthz, &sv, NULL},
        {"GET", "/metrics", handle_metrics, &sv, NULL},
    };
    size_t nroutes = 6;
    nroutes += hp_serve_estimate_routes(se, routes + nroutes);
    if (st) routes[nroutes++] = (hp_http_route){"GET", "/*", hp_static_handler, st, NULL};
    hp_http_config cfg = {.listen = listen,
                          .threads = (unsigned)threads,
                          .max_connections = (unsigned)max_conn,
                          .idle_timeout_s = (unsigned)timeout,
                          .request_timeout_ms = (unsigned)(timeout * 1000),
                          .max_body = (size_t)max_body,
                          .routes = routes,
                          .nroutes = nroutes,
                          .metrics = sv.metrics};
    int code = 1;
    hp_http_server *srv = hp_http_start(&cfg, err, sizeof err);
    if (!srv) {
        fprintf(stderr, "handpose serve: %s\n", err);
    } else {
        fprintf(stderr, "handpose serve: listening on http://%s (port %u), database %s\n", listen,
                hp_http_port(srv), db);
        code = hp_http_run_until_signal(srv) ? 1 : 0;
        hp_http_stop(srv);
    }
    hp_static_free(st);
    hp_serve_estimate_free(se);
    store_cache_free(sv.cache);
    hp_metrics_free(sv.metrics);
    store_close(sv.st);
    pthread_mutex_destroy(&sv.lock);
    return code;
}
