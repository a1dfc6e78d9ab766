/* rt_zbuf.c - see rt_zbuf.h. */
#include "rt_zbuf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int rt_image_init(rt_image *im, int n, double x0, double y0, double x1, double y1) {
    memset(im, 0, sizeof *im);
    size_t npix = (size_t)n * (size_t)n;
    im->label = malloc(npix * sizeof *im->label);
    im->depth = malloc(npix * sizeof *im->depth);
    if (!im->label || !im->depth) {
        rt_image_free(im);
        return -1;
    }
    im->n = n;
    im->x0 = x0, im->y0 = y0, im->x1 = x1, im->y1 = y1;
    for (size_t i = 0; i < npix; i++) im->label[i] = RT_EMPTY, im->depth[i] = -INFINITY;
    return 0;
}

void rt_image_free(rt_image *im) {
    free(im->label);
    free(im->depth);
    memset(im, 0, sizeof *im);
}

static double px(const rt_image *im, int i) {
    return im->x0 + (i + 0.5) * (im->x1 - im->x0) / im->n;
}
static double py(const rt_image *im, int j) {
    return im->y1 - (j + 0.5) * (im->y1 - im->y0) / im->n;
}

/* Top-left rule for a counter-clockwise triangle in y-up coordinates: an edge whose value is
 * exactly 0 at a centre owns it if it runs downwards (a left edge) or leftwards along a
 * horizontal (a top edge). The neighbour across the edge walks it the other way. */
static int owns(double e, double dx, double dy) {
    return e > 0 || (e == 0 && (dy < 0 || (dy == 0 && dx < 0)));
}

void rt_zbuf_triangles(rt_image *im, const rt_tri *t, size_t n) {
    double pw = (im->x1 - im->x0) / im->n, ph = (im->y1 - im->y0) / im->n;
    for (size_t k = 0; k < n; k++) {
        double x[3] = {t[k].x[0], t[k].x[1], t[k].x[2]}, y[3] = {t[k].y[0], t[k].y[1], t[k].y[2]};
        double z[3] = {t[k].z[0], t[k].z[1], t[k].z[2]};
        double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        if (area == 0) continue;
        if (area < 0) { /* make it counter-clockwise */
            double tx = x[1], ty = y[1], tz = z[1];
            x[1] = x[2], y[1] = y[2], z[1] = z[2];
            x[2] = tx, y[2] = ty, z[2] = tz;
            area = -area;
        }
        double xmin = fmin(x[0], fmin(x[1], x[2])), xmax = fmax(x[0], fmax(x[1], x[2]));
        double ymin = fmin(y[0], fmin(y[1], y[2])), ymax = fmax(y[0], fmax(y[1], y[2]));
        int i0 = (int)floor((xmin - im->x0) / pw - 0.5), i1 = (int)ceil((xmax - im->x0) / pw);
        int j0 = (int)floor((im->y1 - ymax) / ph - 0.5), j1 = (int)ceil((im->y1 - ymin) / ph);
        if (i0 < 0) i0 = 0;
        if (j0 < 0) j0 = 0;
        if (i1 > im->n - 1) i1 = im->n - 1;
        if (j1 > im->n - 1) j1 = im->n - 1;
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                double cx = px(im, i), cy = py(im, j), e[3];
                int in = 1;
                for (int a = 0; a < 3 && in; a++) {
                    int b = (a + 1) % 3;
                    double dx = x[b] - x[a], dy = y[b] - y[a];
                    e[a] = dx * (cy - y[a]) - dy * (cx - x[a]);
                    in = owns(e[a], dx, dy);
                }
                if (!in) continue;
                /* e[a] is twice the area opposite vertex (a + 2) % 3. */
                double d = (e[1] * z[0] + e[2] * z[1] + e[0] * z[2]) / area;
                size_t idx = (size_t)j * im->n + i;
                if (d > im->depth[idx]) {
                    im->depth[idx] = d;
                    im->label[idx] = t[k].label;
                }
            }
    }
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Even-odd fill of rings at pixel centres, half-open in y and x. */
static void fill_rings(rt_image *im, const double *const *rings, const uint32_t *counts,
                       uint32_t nrings, int32_t label) {
    double pw = (im->x1 - im->x0) / im->n;
    size_t cap = 64;
    double *xs = malloc(cap * sizeof *xs);
    for (int j = 0; j < im->n; j++) {
        double cy = py(im, j);
        size_t nx = 0;
        for (uint32_t r = 0; r < nrings; r++) {
            const double *q = rings[r];
            for (uint32_t k = 0; k < counts[r]; k++) {
                const double *a = &q[2 * k], *b = &q[2 * ((k + 1) % counts[r])];
                if ((a[1] > cy) == (b[1] > cy)) continue; /* half-open in y */
                if (nx == cap) xs = realloc(xs, (cap *= 2) * sizeof *xs);
                xs[nx++] = a[0] + (cy - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            }
        }
        qsort(xs, nx, sizeof *xs, cmp_double);
        for (size_t k = 0; k + 1 < nx; k += 2) {
            /* centres with xs[k] <= cx < xs[k+1] */
            int i0 = (int)ceil((xs[k] - im->x0) / pw - 0.5);
            int i1 = (int)ceil((xs[k + 1] - im->x0) / pw - 0.5);
            if (i0 < 0) i0 = 0;
            if (i1 > im->n) i1 = im->n;
            for (int i = i0; i < i1; i++) im->label[(size_t)j * im->n + i] = label;
        }
    }
    free(xs);
}

void rt_zbuf_result(rt_image *im, const hp_result *res) {
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        const double **rings = malloc((pg->ring_count + 1) * sizeof *rings);
        uint32_t *counts = malloc((pg->ring_count + 1) * sizeof *counts);
        for (uint32_t r = 0; r < pg->ring_count; r++) {
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            rings[r] = &res->xy[2 * (size_t)ring->first];
            counts[r] = ring->count;
        }
        fill_rings(im, rings, counts, pg->ring_count, pg->surface);
        free(rings);
        free(counts);
    }
}

void rt_zbuf_flat(rt_image *im, const rt_flat *s) {
    size_t *order = malloc((s->npolys + 1) * sizeof *order);
    for (size_t i = 0; i < s->npolys; i++) order[i] = i;
    for (size_t i = 1; i < s->npolys; i++) /* back to front */
        for (size_t j = i; j > 0 && s->polys[order[j]].z < s->polys[order[j - 1]].z; j--) {
            size_t t = order[j];
            order[j] = order[j - 1];
            order[j - 1] = t;
        }
    for (size_t o = 0; o < s->npolys; o++) {
        const rt_poly *p = &s->polys[order[o]];
        double **rings = malloc((p->nrings + 1) * sizeof *rings);
        uint32_t *counts = malloc((p->nrings + 1) * sizeof *counts);
        for (size_t r = 0; r < p->nrings; r++) {
            rings[r] = malloc((2 * p->rings[r].n + 1) * sizeof **rings);
            for (size_t k = 0; k < 2 * p->rings[r].n; k++) rings[r][k] = p->rings[r].xy[k];
            counts[r] = (uint32_t)p->rings[r].n;
        }
        fill_rings(im, (const double *const *)rings, counts, (uint32_t)p->nrings, p->surface);
        for (size_t r = 0; r < p->nrings; r++) free(rings[r]);
        free(rings);
        free(counts);
    }
    free(order);
}

static int is_boundary(const rt_image *im, int i, int j) {
    int32_t l = im->label[(size_t)j * im->n + i];
    for (int dj = -1; dj <= 1; dj++)
        for (int di = -1; di <= 1; di++) {
            int u = i + di, v = j + dj;
            if (u < 0 || v < 0 || u >= im->n || v >= im->n) continue;
            if (im->label[(size_t)v * im->n + u] != l) return 1;
        }
    return 0;
}

rt_zcmp rt_zbuf_compare(const rt_image *a, const rt_image *b) {
    rt_zcmp c = {0};
    c.first_i = c.first_j = -1;
    for (int j = 0; j < a->n; j++)
        for (int i = 0; i < a->n; i++) {
            size_t idx = (size_t)j * a->n + i;
            int32_t la = a->label[idx], lb = b->label[idx];
            if (la == RT_EMPTY && lb == RT_EMPTY) continue;
            c.covered++;
            if (la == lb) {
                c.agree++;
                continue;
            }
            c.disagree++;
            if (!is_boundary(a, i, j) && !is_boundary(b, i, j)) {
                if (!c.interior) c.first_i = i, c.first_j = j;
                c.interior++;
            }
        }
    c.fraction = c.covered ? (double)c.agree / (double)c.covered : 1.0;
    return c;
}
