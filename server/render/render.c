/*
 * render.c - the pipeline driver: validate, merge, sweep, QI, polygons; the renderer's life cycle.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "msg.h"
#include "render_int.h"

int hp_grow_slow(void *arr, size_t *cap, size_t need, size_t esz) {
    if (need <= *cap) return 0;
    size_t n = *cap ? *cap : 16;
    while (n < need) n = n <= SIZE_MAX / 2 ? 2 * n : need;
    if (esz && n > SIZE_MAX / esz) return HP_ENOMEM;
    void *p = realloc(*(void **)arr, n * esz);
    if (!p) return HP_ENOMEM;
    *(void **)arr = p;
    *cap = n;
    return 0;
}

int hp_fail(hp_renderer_int *r, int code, const char *fmt, ...) {
    if (r->err && r->errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(r->err, r->errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

void hp_curve_name(const hp_renderer_int *r, uint32_t g, char *buf, size_t len) {
    const hp_gcurve *c = &r->curves[g];
    hp_msg_curve(r->scene->labels, r->comps[c->comp], c->local, buf, len);
}

const char *hp_node_xy(const hp_renderer_int *r, uint32_t node, char *buf, size_t len) {
    const hp_pt *p = &r->nodes[node].p;
    return hp_msg_xy(r->scene->labels, hp_ratio_to_double(p->x, p->w),
                     hp_ratio_to_double(p->y, p->w), buf, len);
}

void hp_component_bbox(hp_component *c) {
    int32_t b[4] = {INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN};
    for (uint32_t i = 0; i < c->ncurves; i++) { /* a vertex no curve uses is not drawn */
        const hp_curve *k = &c->curves[i];
        if (k->first > c->nverts || k->count > c->nverts - k->first) continue; /* invalid */
        for (uint32_t j = 0; j < k->count; j++) {
            const hp_vertex *v = &c->verts[k->first + j];
            if (v->x < b[0]) b[0] = v->x;
            if (v->y < b[1]) b[1] = v->y;
            if (v->x > b[2]) b[2] = v->x;
            if (v->y > b[3]) b[3] = v->y;
        }
    }
    memcpy(c->bbox, b, sizeof b);
}

size_t hp_component_nevents(const hp_component *c) {
    size_t n = 0;
    for (uint32_t i = 0; i < c->ncurves; i++) n += c->curves[i].count ? c->curves[i].count - 1 : 0;
    return n;
}

/* Each curve's vertices are already in order: merging the curves as runs costs a few passes.
 * A component of the hand fits the stack buffers (a decode makes six for a cold pose). */
int hp_component_events(const hp_component *c, hp_vevent *out) {
    hp_gevent stack_buf[512];
    size_t stack_run[64];
    size_t n = hp_component_nevents(c), at = 0;
    hp_gevent *buf = 2 * n <= 512 ? stack_buf : malloc(2 * n * sizeof *buf);
    size_t *run = c->ncurves < 64 ? stack_run : malloc(((size_t)c->ncurves + 1) * sizeof *run);
    if (!buf || !run) {
        if (buf != stack_buf) free(buf);
        if (run != stack_run) free(run);
        return HP_ENOMEM;
    }
    for (uint32_t i = 0; i < c->ncurves; i++) {
        run[i] = at;
        for (uint32_t k = 1; k < c->curves[i].count; k++) {
            const hp_vertex *v = &c->verts[c->curves[i].first + k];
            buf[at++] = (hp_gevent){hp_vkey(v->x, v->y), i, c->curves[i].first + k};
        }
    }
    run[c->ncurves] = at;
    const hp_gevent *s = hp_merge_runs(buf, buf + n, run, c->ncurves);
    for (size_t j = 0; j < n; j++) out[j] = (hp_vevent){s[j].curve, s[j].at};
    if (buf != stack_buf) free(buf);
    if (run != stack_run) free(run);
    return 0;
}

const char *hp_strerror(int code) {
    switch (code) {
    case HP_OK:
        return "ok";
    case HP_EINVAL:
        return "invalid scene";
    case HP_ENOMEM:
        return "out of memory";
    case HP_ETOPOLOGY:
        return "inconsistent depth order";
    case HP_ECONNECT:
        return "curve not connected (QI unknowable)";
    case HP_EINTERNAL:
        return "internal error";
    default:
        return "unknown error";
    }
}

hp_renderer *hp_renderer_new(void) {
    return calloc(1, sizeof(hp_renderer_int));
}

void hp_renderer_free(hp_renderer *r) {
    if (!r) return;
    hp_sweep_free(r);
    hp_qi_free(r);
    hp_polygons_free(r);
    free(r->comps);
    free(r->merge_tmp);
    free(r->events);
    free(r->events_tmp);
    free(r->gcurve_of);
    free(r->runs);
    free(r->comp_cluster);
    free(r->cluster_seen);
    free(r->comp_flat);
    free(r->curves);
    free(r->nodes);
    free(r->edges);
    free(r->pieces);
    free(r->rot);
    free(r->seed_nodes);
    free(r->out_polys);
    free(r->out_rings);
    free(r->out_xy);
    free(r->out_bedges);
    free(r->out_bxy);
    free(r);
}

static uint64_t now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

int hp_render(hp_renderer *r, const hp_scene *scene, unsigned options, hp_result *out, char *err,
              size_t errlen) {
    char scratch[1];
    uint64_t t0 = now_ns();
    r->err = err ? err : scratch;
    r->errlen = err ? errlen : sizeof scratch;
    if (err && errlen) err[0] = 0;
    memset(out, 0, sizeof *out);
    r->options = options;
    int rc = 0;
    if (!(options & HP_RENDER_NO_VALIDATE)) rc = hp_validate(scene, err, errlen);
    /* the steps' times: four clock reads, a fraction of a percent of a hand pose's render */
    uint64_t t[5];
    t[0] = now_ns();
    if (!rc) rc = hp_merge(r, scene);
    t[1] = now_ns();
    if (!rc) rc = hp_sweep(r);
    t[2] = now_ns();
    if (!rc) rc = hp_qi(r);
    t[3] = now_ns();
    if (!rc) rc = hp_polygons(r);
    t[4] = now_ns();
    if (rc) {
        r->err = NULL;
        return rc;
    }
    out->polygons = r->out_polys;
    out->rings = r->out_rings;
    out->xy = r->out_xy;
    out->npolygons = r->nout_polys;
    out->nrings = r->nout_rings;
    out->npoints = r->nout_xy / 2;
    if (options & HP_RENDER_BOUNDARY) {
        out->boundary = 1;
        out->bedges = r->out_bedges;
        out->bxy = r->out_bxy;
        out->nbedges = r->nout_bedges;
        out->nbpoints = r->nout_bxy / 2;
    }
    hp_stats *s = &out->stats;
    s->components = scene->ncomponents;
    s->curves = r->ncurves;
    s->segments = r->nsegments;
    s->crossings = r->ncrossings;
    s->events = r->nnodes;
    s->nodes = r->nnodes;
    s->edges = r->nedges;
    s->faces = r->nfaces;
    s->ties = r->nties;
    s->tie_checks = r->ntie_checks;
    for (int k = 0; k < 4; k++) s->step_ns[k] = t[k + 1] - t[k];
    s->time_ns = t[4] - t0;
    r->err = NULL;
    return 0;
}
