/* polyfill.c - scanline fill of rendered polygons (hp_polyfill.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_polyfill.h"

typedef struct xing {
    int32_t row;
    uint32_t poly; /* its polygon's index: polygons paint in that order */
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

static int grow(xing **buf, size_t *cap, xing *stack) {
    size_t nc = *cap * 2;
    xing *nb = *buf == stack ? malloc(nc * sizeof *nb) : realloc(*buf, nc * sizeof *nb);
    if (!nb) return -1;
    if (*buf == stack)
        for (size_t i = 0; i < *cap; i++) nb[i] = stack[i];
    *buf = nb, *cap = nc;
    return 0;
}

/* The first row whose centre line y = j + 0.5 lies at or below pixel y, clamped to [0, height]:
 * an edge from y0 to y1 crosses rows [min(r0, r1), max(r0, r1)). NOROW for NaN. */
#define NOROW (-1)
static inline int first_row(double y, int height) {
    return y != y ? NOROW : clamp_ceil(y - 0.5, 0, height);
}

/* Crossings of polygon `poly`'s ring edges with the rows' centre lines, appended to buf at *n. */
static int polygon_xings(const hp_result *res, uint32_t poly, double scale, const frame *f,
                         int height, xing **buf, size_t *cap, xing *stack, size_t *n) {
    const hp_polygon *p = &res->polygons[poly];
    for (uint32_t r = 0; r < p->ring_count; r++) {
        const hp_ring *ring = &res->rings[p->ring_first + r];
        const double *xy = res->xy + 2 * (size_t)ring->first;
        if (!ring->count) continue;
        double sx = xy[2 * (ring->count - 1)] * scale, sy = xy[2 * (ring->count - 1) + 1] * scale;
        double ay = pixel_y(f, sx, sy);
        int ra = first_row(ay, height);
        for (uint32_t i = 0; i < ring->count; i++) {
            double tx = xy[2 * i] * scale, ty = xy[2 * i + 1] * scale;
            double by = pixel_y(f, tx, ty);
            int rb = first_row(by, height);
            if (ra != rb && ra != NOROW && rb != NOROW) {
                int j0 = ra < rb ? ra : rb, j1 = (ra < rb ? rb : ra) - 1;
                double ax = pixel_x(f, sx, sy), bx = pixel_x(f, tx, ty);
                double slope = (bx - ax) / (by - ay); /* one division per edge, not per row */
                for (int j = j0; j <= j1; j++) {
                    if (*n == *cap && grow(buf, cap, stack)) return -1;
                    (*buf)[*n] = (xing){j, poly, ax + (j + 0.5 - ay) * slope};
                    ++*n;
                }
            }
            sx = tx, sy = ty, ay = by, ra = rb;
        }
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

/* Sorts one polygon's few crossings in a row by x: insertion, or qsort for a long row. */
static void sort_x(xing *x, size_t n) {
    if (n > 32) {
        qsort(x, n, sizeof *x, xing_x_cmp);
        return;
    }
    for (size_t i = 1; i < n; i++) {
        xing t = x[i];
        size_t k = i;
        for (; k > 0 && x[k - 1].x > t.x; k--) x[k] = x[k - 1];
        x[k] = t;
    }
}

/* Paints one row: each polygon's crossings, sorted by x, pair up into spans (even-odd; a closed
 * ring crosses a row's centre line an even number of times), in polygon order. */
static void fill_row(const hp_result *res, uint8_t *row, int width, xing *x, size_t n) {
    for (size_t a = 0; a < n;) {
        size_t b = a + 1;
        while (b < n && x[b].poly == x[a].poly) b++;
        sort_x(x + a, b - a);
        uint8_t label = (uint8_t)(res->polygons[x[a].poly].surface + 1);
        for (size_t i = a; i + 1 < b; i += 2) {
            int c0 = clamp_ceil(x[i].x - 0.5, 0, width),
                c1 = clamp_ceil(x[i + 1].x - 0.5, 0, width);
            for (int c = c0; c < c1; c++) row[c] = label;
        }
        a = b;
    }
}

int hp_polyfill_result(const hp_result *res, double scale, const hp_polyfill_map *m,
                       uint8_t *labels, int width, int height) {
    if (!res || !m || !labels || width < 1 || height < 1 || !(m->k > 0) || !isfinite(m->k) ||
        !isfinite(m->cx) || !isfinite(m->cy) || !isfinite(m->angle))
        return -1;
    frame f = {m->cx, m->cy, cos(m->angle), sin(m->angle), m->k, width / 2.0, height / 2.0};
    xing stack[1024], sstack[1024], *buf = stack, *sorted = sstack;
    uint32_t cstack[257], *count = height < 257 ? cstack : malloc((height + 1) * sizeof *count);
    size_t cap = sizeof stack / sizeof stack[0], n = 0;
    int rc = count ? 0 : -1;
    for (uint32_t i = 0; i < res->npolygons && !rc; i++)
        rc = polygon_xings(res, i, scale, &f, height, &buf, &cap, stack, &n);
    if (!rc && n > sizeof sstack / sizeof sstack[0] && !(sorted = malloc(n * sizeof *sorted)))
        rc = -1;
    if (!rc) {
        memset(count, 0, (height + 1) * sizeof *count);
        sort_rows(buf, n, sorted, count, height);
        for (int j = 0, a = 0; j < height; a = (int)count[j++])
            fill_row(res, labels + (size_t)j * (size_t)width, width, sorted + a, count[j] - a);
    }
    if (buf != stack) free(buf);
    if (sorted != sstack) free(sorted);
    if (count != cstack) free(count);
    return rc;
}

/* ---- from the labelled boundary (HP_RENDER_BOUNDARY) ---- */

typedef struct bxing {
    int32_t row;
    int32_t after; /* the label to its right: surface + 1, or 0 for none */
    double x, dxdy;
} bxing;

static int grow_b(bxing **buf, size_t *cap, bxing *stack) {
    size_t nc = *cap * 2;
    bxing *nb = *buf == stack ? malloc(nc * sizeof *nb) : realloc(*buf, nc * sizeof *nb);
    if (!nb) return -1;
    if (*buf == stack) memcpy(nb, stack, *cap * sizeof *nb);
    *buf = nb, *cap = nc;
    return 0;
}

/* Row order, then x, then the edge's run along x per row below: where edges meet on a row's
 * centre line the order is theirs just below it, which is where the half-open rows count them
 * (a centre on an edge goes to the side below, as the polygon fill has it). */
static int bxing_less(const bxing *a, const bxing *b) {
    if (a->x != b->x) return a->x < b->x;
    return a->dxdy < b->dxdy;
}

static int bxing_cmp(const void *pa, const void *pb) {
    const bxing *a = pa, *b = pb;
    return bxing_less(a, b) ? -1 : bxing_less(b, a) ? 1 : 0;
}

/* One segment's crossings with the rows' centre lines. The x of a crossing is measured from the
 * segment's upper end, so that edges leaving one node on a centre line cross it at one x. */
static int segment_xings(double ax, double ay, double bx, double by, int j0, int j1, int after,
                         bxing **buf, size_t *cap, bxing *stack, size_t *n) {
    double slope = (bx - ax) / (by - ay);
    double tx = ay < by ? ax : bx, ty = ay < by ? ay : by;
    for (int j = j0; j <= j1; j++) {
        if (*n == *cap && grow_b(buf, cap, stack)) return -1;
        (*buf)[(*n)++] = (bxing){j, after, tx + (j + 0.5 - ty) * slope, slope};
    }
    return 0;
}

/* Crossings of every boundary edge with the rows' centre lines, each with the label to its
 * right: an edge going up the image (y up in the source) has its right side there. */
static int boundary_xings(const hp_result *res, double scale, const frame *f, int height,
                          bxing **buf, size_t *cap, bxing *stack, size_t *n) {
    for (uint32_t e = 0; e < res->nbedges; e++) {
        const hp_bedge *be = &res->bedges[e];
        if (!be->count || (size_t)be->first + be->count > res->nbpoints) return -1;
        const double *xy = res->bxy + 2 * (size_t)be->first;
        int left = be->left + 1, right = be->right + 1; /* HP_NONE (-1) is 0, no label */
        double sx = xy[0] * scale, sy = xy[1] * scale;
        double ay = pixel_y(f, sx, sy);
        int ra = first_row(ay, height);
        for (uint32_t i = 1; i < be->count; i++) {
            double tx = xy[2 * i] * scale, ty = xy[2 * i + 1] * scale;
            double by = pixel_y(f, tx, ty);
            int rb = first_row(by, height);
            if (ra != rb && ra != NOROW && rb != NOROW &&
                segment_xings(pixel_x(f, sx, sy), ay, pixel_x(f, tx, ty), by, ra < rb ? ra : rb,
                              (ra < rb ? rb : ra) - 1, by < ay ? right : left, buf, cap, stack, n))
                return -1;
            sx = tx, sy = ty, ay = by, ra = rb;
        }
    }
    return 0;
}

/* Paints one row from its sorted crossings: between two, the label right of the first. */
static void fill_boundary_row(uint8_t *row, int width, bxing *x, size_t n) {
    if (n > 32) {
        qsort(x, n, sizeof *x, bxing_cmp);
    } else {
        for (size_t i = 1; i < n; i++) {
            bxing t = x[i];
            size_t k = i;
            for (; k > 0 && bxing_less(&t, &x[k - 1]); k--) x[k] = x[k - 1];
            x[k] = t;
        }
    }
    for (size_t i = 0; i + 1 < n; i++) {
        if (!x[i].after) continue;
        int c0 = clamp_ceil(x[i].x - 0.5, 0, width), c1 = clamp_ceil(x[i + 1].x - 0.5, 0, width);
        for (int c = c0; c < c1; c++) row[c] = (uint8_t)x[i].after;
    }
}

int hp_polyfill_boundary(const hp_result *res, double scale, const hp_polyfill_map *m,
                         uint8_t *labels, int width, int height) {
    if (!res || !res->boundary || !m || !labels || width < 1 || height < 1 || !(m->k > 0) ||
        !isfinite(m->k) || !isfinite(m->cx) || !isfinite(m->cy) || !isfinite(m->angle))
        return -1;
    frame f = {m->cx, m->cy, cos(m->angle), sin(m->angle), m->k, width / 2.0, height / 2.0};
    bxing stack[1024], sstack[1024], *buf = stack, *sorted = sstack;
    uint32_t cstack[257], *count = height < 257 ? cstack : malloc((height + 1) * sizeof *count);
    size_t cap = sizeof stack / sizeof stack[0], n = 0;
    int rc = count ? boundary_xings(res, scale, &f, height, &buf, &cap, stack, &n) : -1;
    if (!rc && n > sizeof sstack / sizeof sstack[0] && !(sorted = malloc(n * sizeof *sorted)))
        rc = -1;
    if (!rc) {
        memset(count, 0, (height + 1) * sizeof *count);
        for (size_t i = 0; i < n; i++) count[buf[i].row + 1]++;
        for (int j = 0; j < height; j++) count[j + 1] += count[j];
        for (size_t i = 0; i < n; i++) sorted[count[buf[i].row]++] = buf[i];
        for (int j = 0, a = 0; j < height; a = (int)count[j++])
            fill_boundary_row(labels + (size_t)j * (size_t)width, width, sorted + a, count[j] - a);
    }
    if (buf != stack) free(buf);
    if (sorted != sstack) free(sorted);
    if (count != cstack) free(count);
    return rc;
}

hp_polyfill_map hp_polyfill_place(const hp_feature_frame *q, const hp_feature_frame *b,
                                  double roll_deg, double wx, double wy) {
    /* P = s R(a) (p - b) + q maps the render onto the query; the image centre pulled back */
    double a = roll_deg * M_PI / 180, s = q->rg / b->rg;
    double dx = (wx - q->cx) / s, dy = (wy - q->cy) / s, ca = cos(-a), sa = sin(-a);
    return (hp_polyfill_map){b->cx + ca * dx - sa * dy, b->cy + sa * dx + ca * dy, -a, s};
}
