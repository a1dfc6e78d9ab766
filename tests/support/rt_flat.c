/* rt_flat.c - see rt_flat.h. */
#include "rt_flat.h"

#include <stdlib.h>
#include <string.h>

static void *xrealloc(void *p, size_t n) {
    void *q = realloc(p, n ? n : 1);
    if (!q) {
        fprintf(stderr, "rt_flat: out of memory\n");
        abort();
    }
    return q;
}

rt_poly *rt_flat_add_poly(rt_flat *s) {
    s->polys = xrealloc(s->polys, (s->npolys + 1) * sizeof *s->polys);
    rt_poly *p = &s->polys[s->npolys];
    memset(p, 0, sizeof *p);
    p->z = 4 * (int32_t)s->npolys;
    p->surface = (int32_t)s->npolys;
    s->npolys++;
    return p;
}

rt_ring *rt_poly_add_ring(rt_poly *p, const int32_t *xy, size_t n, int hole) {
    p->rings = xrealloc(p->rings, (p->nrings + 1) * sizeof *p->rings);
    rt_ring *r = &p->rings[p->nrings++];
    memset(r, 0, sizeof *r);
    r->xy = xrealloc(NULL, 2 * n * sizeof *r->xy);
    if (n) memcpy(r->xy, xy, 2 * n * sizeof *r->xy);
    r->n = n;
    r->hole = hole;
    return r;
}

void rt_flat_free(rt_flat *s) {
    for (size_t i = 0; i < s->npolys; i++) {
        for (size_t j = 0; j < s->polys[i].nrings; j++) free(s->polys[i].rings[j].xy);
        free(s->polys[i].rings);
    }
    free(s->polys);
    s->polys = NULL;
    s->npolys = 0;
}

void rt_flat_copy(rt_flat *dst, const rt_flat *src) {
    memset(dst, 0, sizeof *dst);
    dst->fixed_frame = src->fixed_frame;
    dst->frame_xmin = src->frame_xmin, dst->frame_ymin = src->frame_ymin;
    for (size_t i = 0; i < src->npolys; i++) {
        rt_poly *p = rt_flat_add_poly(dst);
        p->z = src->polys[i].z;
        p->surface = src->polys[i].surface;
        for (size_t j = 0; j < src->polys[i].nrings; j++) {
            const rt_ring *r = &src->polys[i].rings[j];
            rt_poly_add_ring(p, r->xy, r->n, r->hole)->open = r->open;
        }
    }
}

void rt_flat_bbox(const rt_flat *s, int32_t bb[4]) {
    int any = 0;
    bb[0] = bb[1] = bb[2] = bb[3] = 0;
    for (size_t i = 0; i < s->npolys; i++)
        for (size_t j = 0; j < s->polys[i].nrings; j++) {
            const rt_ring *r = &s->polys[i].rings[j];
            for (size_t k = 0; k < r->n; k++) {
                int32_t x = r->xy[2 * k], y = r->xy[2 * k + 1];
                if (!any || x < bb[0]) bb[0] = x;
                if (!any || y < bb[1]) bb[1] = y;
                if (!any || x > bb[2]) bb[2] = x;
                if (!any || y > bb[3]) bb[3] = y;
                any = 1;
            }
        }
}

int64_t rt_ring_area2(const int32_t *xy, size_t n) {
    int64_t a = 0;
    for (size_t i = 0; i < n; i++) {
        size_t j = (i + 1) % n;
        a += (int64_t)xy[2 * i] * xy[2 * j + 1] - (int64_t)xy[2 * j] * xy[2 * i + 1];
    }
    return a;
}

void rt_flat_ring_aux(const rt_flat *s, const rt_poly *p, const rt_ring *r, hp_vertex out[3]) {
    int32_t bb[4];
    rt_flat_bbox(s, bb);
    if (s->fixed_frame) bb[0] = s->frame_xmin, bb[1] = s->frame_ymin;
    size_t m = 0;
    for (size_t k = 1; k < r->n; k++)
        if (r->xy[2 * k] < r->xy[2 * m] ||
            (r->xy[2 * k] == r->xy[2 * m] && r->xy[2 * k + 1] < r->xy[2 * m + 1]))
            m = k;
    int32_t xf = bb[0] - 8;
    out[0] = (hp_vertex){r->xy[2 * m], r->xy[2 * m + 1], p->z};
    out[1] = (hp_vertex){xf, r->xy[2 * m + 1], p->z - 2};
    out[2] = (hp_vertex){xf - 8, bb[1] - 8, 0};
}

/* The side of the surface: interior of the polygon. */
static void ring_sides(const rt_poly *p, const rt_ring *r, int32_t *left, int32_t *right) {
    int ccw = rt_ring_area2(r->xy, r->n) >= 0;
    int on_left = r->hole ? !ccw : ccw;
    *left = on_left ? p->surface : HP_NONE;
    *right = on_left ? HP_NONE : p->surface;
}

static uint32_t nsurfaces(const rt_flat *s) {
    int32_t m = -1;
    for (size_t i = 0; i < s->npolys; i++)
        if (s->polys[i].surface > m) m = s->polys[i].surface;
    return (uint32_t)(m + 1);
}

int rt_flat_build(const rt_flat *s, unsigned options, rt_built *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    out->comps = xrealloc(NULL, s->npolys * sizeof *out->comps);
    out->cptrs = xrealloc(NULL, s->npolys * sizeof *out->cptrs);
    hp_vertex *pts = NULL;
    size_t cap = 0;
    char msg[256];
    int rc = 0;
    for (size_t i = 0; i < s->npolys && !rc; i++) {
        const rt_poly *p = &s->polys[i];
        char name[24];
        snprintf(name, sizeof name, "P%03zu", i);
        hp_builder *b = hp_builder_new(name);
        if (!b) {
            rc = HP_ENOMEM;
            snprintf(err, errlen, "%s: out of memory", name);
            break;
        }
        for (size_t j = 0; j < p->nrings && !rc; j++) {
            const rt_ring *r = &p->rings[j];
            if (r->n > cap) {
                cap = r->n;
                pts = xrealloc(pts, cap * sizeof *pts);
            }
            for (size_t k = 0; k < r->n; k++)
                pts[k] = (hp_vertex){r->xy[2 * k], r->xy[2 * k + 1], p->z};
            int32_t left, right;
            ring_sides(p, r, &left, &right);
            msg[0] = 0;
            rc = hp_builder_boundary(b, pts, r->n, !r->open, left, right, NULL, msg, sizeof msg);
            if (rc) {
                snprintf(err, errlen, "%s ring %zu: %s", name, j, msg);
                break;
            }
            if (options & RT_NO_AUX || r->n == 0) continue;
            hp_vertex aux[3];
            rt_flat_ring_aux(s, p, r, aux);
            rc = hp_builder_aux(b, aux, 3, msg, sizeof msg);
            if (rc) snprintf(err, errlen, "%s ring %zu aux: %s", name, j, msg);
        }
        hp_component *c = NULL;
        if (!rc) {
            msg[0] = 0;
            rc = hp_builder_finish(b, &c, msg, sizeof msg);
            if (rc) snprintf(err, errlen, "%s: %s", name, msg);
        }
        hp_builder_free(b);
        if (!rc) {
            hp_component_bbox(c);
            out->comps[out->n] = c;
            out->cptrs[out->n] = c;
            out->n++;
        }
    }
    free(pts);
    out->scene.components = out->cptrs;
    out->scene.ncomponents = (uint32_t)out->n;
    out->scene.nsurfaces = nsurfaces(s);
    return rc;
}

void rt_built_free(rt_built *b) {
    for (size_t i = 0; i < b->n; i++) hp_component_free(b->comps[i]);
    free(b->comps);
    free(b->cptrs);
    memset(b, 0, sizeof *b);
}

static void put_pts(FILE *f, const hp_vertex *v, size_t n) {
    fputc('[', f);
    for (size_t k = 0; k < n; k++)
        fprintf(f, "%s[%d, %d, %d]", k ? ", " : "", (int)v[k].x, (int)v[k].y, (int)v[k].z);
    fputc(']', f);
}

int rt_flat_write_scene(FILE *f, const rt_flat *s, unsigned options) {
    uint32_t ns = nsurfaces(s);
    fputs("{\"surfaces\": [", f);
    for (uint32_t i = 0; i < ns; i++) fprintf(f, "%s{\"id\": \"S%u\"}", i ? ", " : "", i);
    fputs("],\n \"grid\": {\"unit\": 1, \"zunit\": 1},\n \"components\": [", f);
    hp_vertex *pts = NULL;
    for (size_t i = 0; i < s->npolys; i++) {
        const rt_poly *p = &s->polys[i];
        fprintf(f, "%s\n  {\"name\": \"P%03zu\", \"boundaries\": [", i ? "," : "", i);
        for (size_t j = 0; j < p->nrings; j++) {
            const rt_ring *r = &p->rings[j];
            pts = xrealloc(pts, (r->n ? r->n : 1) * sizeof *pts);
            for (size_t k = 0; k < r->n; k++)
                pts[k] = (hp_vertex){r->xy[2 * k], r->xy[2 * k + 1], p->z};
            int32_t left, right;
            ring_sides(p, r, &left, &right);
            fprintf(f, "%s\n    {\"closed\": %s, ", j ? "," : "", r->open ? "false" : "true");
            if (left >= 0)
                fprintf(f, "\"left\": \"S%d\", \"right\": null, \"points\": ", (int)left);
            else
                fprintf(f, "\"left\": null, \"right\": \"S%d\", \"points\": ", (int)right);
            put_pts(f, pts, r->n);
            fputc('}', f);
        }
        fputs("],\n   \"aux\": [", f);
        for (size_t j = 0; j < p->nrings && !(options & RT_NO_AUX); j++) {
            hp_vertex aux[3];
            if (!p->rings[j].n) continue;
            rt_flat_ring_aux(s, p, &p->rings[j], aux);
            fputs(j ? ", {\"points\": " : "{\"points\": ", f);
            put_pts(f, aux, 3);
            fputc('}', f);
        }
        fputs("]}", f);
    }
    free(pts);
    fputs("]}\n", f);
    return ferror(f) ? -1 : 0;
}

int rt_flat_save(const char *path, const rt_flat *s, unsigned options) {
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    int rc = rt_flat_write_scene(f, s, options);
    if (fclose(f)) rc = -1;
    return rc;
}
