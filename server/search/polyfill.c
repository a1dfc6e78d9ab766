/* polyfill.c - scanline fill of rendered polygons (hp_polyfill.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_polyfill.h"

typedef struct xing {
    int32_t row;
    uint32_t poly; /* its group: the polygon's index (the paint order), or the boundary's label */
    double x;
} xing;

static int xing_x_cmp(const void *pa, const void *pb) {
    const xing *a = pa, *b = pb;
    return (a->x > b->x) - (a->x < b->x);
}

typedef struct frame {
    double cx, cy, c, s, k, w2, h2;
} frame;

/* Source point -> pixel coordinates (x right, y down; pixel centres at +0.5), one axis at a
 * time: most ring edges cross no row's centre line, and those need only their rows. */
static inline double pixel_x(const frame *f, double x, double y) {
    double dx = x - f->cx, dy = y - f->cy;
    return (f->c * dx + f->s * dy) * f->k + f->w2;
}

static inline double pixel_y(const frame *f, double x, double y) {
    double dx = x - f->cx, dy = y - f->cy;
    return f->h2 - (-f->s * dx + f->c * dy) * f->k;
}

/* ceil(v) clamped to [lo, hi], lo for NaN. Without SSE4.1 a library ceil is a call of some twenty
 * instructions, twice per ring edge; inside the range the truncation is exact. */
static inline int clamp_ceil(double v, int lo, int hi) {
    if (!(v > lo)) return lo;
    if (!(v < hi)) return hi;
    int t = (int)v;
    return t + (t < v);
}

/* Crossings collected for one fill: on the stack until they outgrow it. */
typedef struct xbuf {
    xing *x, *stack;
    size_t n, cap;
} xbuf;

static int push(xbuf *b, xing x) {
    if (b->n == b->cap) {
        size_t nc = b->cap * 2;
        xing *nx = b->x == b->stack ? malloc(nc * sizeof *nx) : realloc(b->x, nc * sizeof *nx);
        if (!nx) return -1;
        if (b->x == b->stack)
            for (size_t i = 0; i < b->cap; i++) nx[i] = b->stack[i];
        b->x = nx, b->cap = nc;
    }
    b->x[b->n++] = x;
    return 0;
}

/* The first row whose centre line y = j + 0.5 lies at or below pixel y, clamped to [0, height]:
 * an edge from y0 to y1 crosses rows [min(r0, r1), max(r0, r1)). NOROW for NaN and for a point
 * mapped beyond the doubles, whose crossings would be NaN too. */
#define NOROW (-1)
static inline int first_row(double y, int height) {
    return isfinite(y) ? clamp_ceil(y - 0.5, 0, height) : NOROW;
}

/* Crossings of a path of count source points (closed: a ring, back from the last to the
 * first) with the rows' centre lines, one for each of its ngroups groups per crossing. */
static int path_xings(const double *xy, uint32_t count, int closed, double scale, const frame *f,
                      int height, const uint32_t *group, int ngroups, xbuf *out) {
    if (!count || !ngroups) return 0;
    uint32_t s0 = closed ? count - 1 : 0;
    double sx = xy[2 * s0] * scale, sy = xy[2 * s0 + 1] * scale;
    double ay = pixel_y(f, sx, sy);
    int ra = first_row(ay, height);
    for (uint32_t i = closed ? 0 : 1; i < count; i++) {
        double tx = xy[2 * i] * scale, ty = xy[2 * i + 1] * scale;
        double by = pixel_y(f, tx, ty);
        int rb = first_row(by, height);
        if (ra != rb && ra != NOROW && rb != NOROW) {
            int j0 = ra < rb ? ra : rb, j1 = (ra < rb ? rb : ra) - 1;
            double ax = pixel_x(f, sx, sy), bx = pixel_x(f, tx, ty);
            double slope = (bx - ax) / (by - ay); /* one division per edge, not per row */
            /* From the upper end whichever way the path runs: two polygons walk the edge they
             * share in opposite directions and must find the very same x, or a pixel centre
             * on it goes to neither or to both. */
            double ux = ra < rb ? ax : bx, uy = ra < rb ? ay : by;
            for (int j = j0; j <= j1; j++) {
                double x = ux + (j + 0.5 - uy) * slope;
                for (int g = 0; g < ngroups; g++)
                    if (push(out, (xing){j, group[g], x})) return -1;
            }
        }
        sx = tx, sy = ty, ay = by, ra = rb;
    }
    return 0;
}

/* Crossings of polygon `poly`'s rings, grouped by the polygon; -1 for a polygon whose rings,
 * points or surface (its label, surface + 1, is a byte) are out of range. */
static int polygon_xings(const hp_result *res, uint32_t poly, double scale, const frame *f,
                         int height, xbuf *out) {
    const hp_polygon *p = &res->polygons[poly];
    if (p->surface < 0 || p->surface > 254 || (size_t)p->ring_first + p->ring_count > res->nrings)
        return -1;
    for (uint32_t r = 0; r < p->ring_count; r++) {
        const hp_ring *ring = &res->rings[p->ring_first + r];
        if ((size_t)ring->first + ring->count > res->npoints) return -1;
        if (path_xings(res->xy + 2 * (size_t)ring->first, ring->count, 1, scale, f, height, &poly,
                       1, out))
            return -1;
    }
    return 0;
}

/* Orders crossings by row, keeping their order within a row (counting sort: count holds
 * height + 1 zeroed entries, and ends as each row's end in out). A row's crossings then come
 * polygon by polygon, each polygon's in the order its rings gave them. */
static void sort_rows(const xing *x, size_t n, xing *out, uint32_t *count, int height) {
    for (size_t i = 0; i < n; i++) count[x[i].row + 1]++;
    for (int j = 0; j < height; j++) count[j + 1] += count[j];
    for (size_t i = 0; i < n; i++) out[count[x[i].row]++] = x[i];
}

static int xing_group_x_cmp(const void *pa, const void *pb) {
    const xing *a = pa, *b = pb;
    if (a->poly != b->poly) return a->poly < b->poly ? -1 : 1;
    return (a->x > b->x) - (a->x < b->x);
}

/* Sorts a few crossings by insertion, or a long row's by qsort: by x within one polygon, or by
 * group, then x, in a boundary fill's row, whose groups interleave. */
static inline void sort_xings(xing *x, size_t n, int (*cmp)(const void *, const void *)) {
    if (n > 32) {
        qsort(x, n, sizeof *x, cmp);
        return;
    }
    for (size_t i = 1; i < n; i++) {
        xing t = x[i];
        size_t k = i;
        for (; k > 0 && cmp(&x[k - 1], &t) > 0; k--) x[k] = x[k - 1];
        x[k] = t;
    }
}

/* Paints one row: each group's crossings, sorted by x, pair up into spans (even-odd; a closed
 * ring crosses a row's centre line an even number of times), group after group. A group is a
 * polygon (by_label 0: its crossings already together, in polygon order) or a label. */
static void fill_row(const hp_result *res, uint8_t *row, int width, xing *x, size_t n,
                     int by_label) {
    if (by_label) sort_xings(x, n, xing_group_x_cmp);
    for (size_t a = 0; a < n;) {
        size_t b = a + 1;
        while (b < n && x[b].poly == x[a].poly) b++;
        if (!by_label) sort_xings(x + a, b - a, xing_x_cmp);
        uint8_t label = (uint8_t)(by_label ? (int)x[a].poly : res->polygons[x[a].poly].surface + 1);
        for (size_t i = a; i + 1 < b; i += 2) {
            int c0 = clamp_ceil(x[i].x - 0.5, 0, width),
                c1 = clamp_ceil(x[i + 1].x - 0.5, 0, width);
            for (int c = c0; c < c1; c++) row[c] = label;
        }
        a = b;
    }
}

static int boundary_xings(const hp_result *res, double scale, const frame *f, int height,
                          xbuf *out);

/* Both fills: crossings by polygon (by_label 0) or by the boundary's labels, into rows, painted. */
static int fill(const hp_result *res, double scale, const hp_polyfill_map *m, uint8_t *labels,
                int width, int height, int by_label) {
    if (!res || !m || !labels || width < 1 || height < 1 || width > HP_POLYFILL_MAX_SIDE ||
        height > HP_POLYFILL_MAX_SIDE || !(m->k > 0) || !isfinite(m->k) || !isfinite(m->cx) ||
        !isfinite(m->cy) || !isfinite(m->angle) || (by_label && !res->boundary))
        return -1;
    frame f = {m->cx, m->cy, cos(m->angle), sin(m->angle), m->k, width / 2.0, height / 2.0};
    xing stack[1024], sstack[1024], *sorted = sstack;
    xbuf b = {stack, stack, 0, sizeof stack / sizeof stack[0]};
    uint32_t cstack[257], *count = height < 257 ? cstack : malloc((height + 1) * sizeof *count);
    int rc = count ? 0 : -1;
    if (!rc && by_label) rc = boundary_xings(res, scale, &f, height, &b);
    for (uint32_t i = 0; !by_label && i < res->npolygons && !rc; i++)
        rc = polygon_xings(res, i, scale, &f, height, &b);
    size_t n = b.n;
    if (!rc && n > sizeof sstack / sizeof sstack[0] && !(sorted = malloc(n * sizeof *sorted)))
        rc = -1;
    if (!rc) {
        memset(count, 0, (height + 1) * sizeof *count);
        sort_rows(b.x, n, sorted, count, height);
        for (int j = 0, a = 0; j < height; a = (int)count[j++])
            fill_row(res, labels + (size_t)j * (size_t)width, width, sorted + a, count[j] - a,
                     by_label);
    }
    if (b.x != stack) free(b.x);
    if (sorted != sstack) free(sorted);
    if (count != cstack) free(count);
    return rc;
}

int hp_polyfill_result(const hp_result *res, double scale, const hp_polyfill_map *m,
                       uint8_t *labels, int width, int height) {
    return fill(res, scale, m, labels, width, height, 0);
}

/* ---- from the labelled boundary (HP_RENDER_BOUNDARY) ---- */

/*
 * Each label's region is bounded by the edges with that label on one side: filled even-odd
 * label by label, as the polygon fill fills polygon by polygon, an edge's crossing counts for
 * the label on each of its sides (the same x for both, so neighbours neither gap nor overlap).
 * Crossings that round into the wrong order then only mislabel the sliver between them, which a
 * rule like "the label right of each crossing" would carry on to the next crossing.
 */
static int boundary_xings(const hp_result *res, double scale, const frame *f, int height,
                          xbuf *out) {
    for (uint32_t e = 0; e < res->nbedges; e++) {
        const hp_bedge *be = &res->bedges[e];
        if (be->count < 2 || (size_t)be->first + be->count > res->nbpoints || be->left < HP_NONE ||
            be->left > 254 || be->right < HP_NONE || be->right > 254)
            return -1;
        uint32_t label[2]; /* label + 1 of each side that shows one (0 is the background) */
        int nl = 0;
        if (be->left != HP_NONE) label[nl++] = (uint32_t)(be->left + 1);
        if (be->right != HP_NONE) label[nl++] = (uint32_t)(be->right + 1);
        if (path_xings(res->bxy + 2 * (size_t)be->first, be->count, 0, scale, f, height, label, nl,
                       out))
            return -1;
    }
    return 0;
}

int hp_polyfill_boundary(const hp_result *res, double scale, const hp_polyfill_map *m,
                         uint8_t *labels, int width, int height) {
    return fill(res, scale, m, labels, width, height, 1);
}

hp_polyfill_map hp_polyfill_place(const hp_feature_frame *q, const hp_feature_frame *b,
                                  double roll_deg, double wx, double wy) {
    /* P = s R(a) (p - b) + q maps the render onto the query; the image centre pulled back */
    double a = roll_deg * M_PI / 180, s = q->rg / b->rg;
    double dx = (wx - q->cx) / s, dy = (wy - q->cy) / s, ca = cos(-a), sa = sin(-a);
    return (hp_polyfill_map){b->cx + ca * dx - sa * dy, b->cy + sa * dx + ca * dy, -a, s};
}
