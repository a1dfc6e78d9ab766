/*
 * raster.c - the z-buffer rasteriser behind synthetic pictures (see hp_synth.h): vertices snapped
 * to 1/256 pixel, coverage decided on integers with the top-left rule, so that triangles sharing
 * an edge neither leave gaps nor both claim a sample.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_synth.h"

#define SUB 256 /* subpixel steps per pixel */
/* Snapped coordinates beyond this are dropped: edge products then stay well inside int64. */
#define MAX_COORD (1ll << 28)

int hp_raster_init(hp_raster *r, int width, int height) {
    memset(r, 0, sizeof *r);
    if (width < 1 || height < 1 || width > 16384 || height > 16384) return -1;
    size_t n = (size_t)width * (size_t)height;
    r->depth = malloc(n * sizeof *r->depth);
    r->attr = calloc(n, sizeof *r->attr);
    r->label = calloc(n, 1);
    if (!r->depth || !r->attr || !r->label) {
        hp_raster_free(r);
        return -2;
    }
    for (size_t i = 0; i < n; i++) r->depth[i] = -INFINITY;
    r->width = width;
    r->height = height;
    return 0;
}

void hp_raster_free(hp_raster *r) {
    if (!r) return;
    free(r->depth);
    free(r->attr);
    free(r->label);
    memset(r, 0, sizeof *r);
}

/* Edge a->b owns the samples exactly on it when it runs down the image, or left along a row:
 * the reverse edge of a neighbour then never does. */
static int owns(int64_t dx, int64_t dy) {
    return dy > 0 || (dy == 0 && dx < 0);
}

static int64_t edge(const int64_t *a, const int64_t *b, int64_t px, int64_t py) {
    return (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
}

void hp_raster_triangle(hp_raster *r, const double u[3], const double v[3], const double z[3],
                        const double attr[3], uint8_t label) {
    int64_t p[3][2];
    for (int k = 0; k < 3; k++) {
        double x = u[k] * SUB, y = v[k] * SUB;
        if (!(fabs(x) < MAX_COORD && fabs(y) < MAX_COORD)) return; /* also NaN */
        p[k][0] = llround(x);
        p[k][1] = llround(y);
    }
    int o[3] = {0, 1, 2};
    int64_t area = edge(p[0], p[1], p[2][0], p[2][1]);
    if (area == 0) return;
    if (area < 0) { /* make the order positive so "inside" is E > 0 on every edge */
        o[1] = 2;
        o[2] = 1;
        area = -area;
    }
    const int64_t *a = p[o[0]], *b = p[o[1]], *c = p[o[2]];
    const int64_t *ea[3] = {b, c, a}, *eb[3] = {c, a, b}; /* edge k is opposite vertex k */
    int bias[3];
    for (int k = 0; k < 3; k++) bias[k] = owns(eb[k][0] - ea[k][0], eb[k][1] - ea[k][1]) ? 0 : 1;
    int64_t lo[2], hi[2];
    for (int d = 0; d < 2; d++) {
        lo[d] = hi[d] = a[d];
        if (b[d] < lo[d]) lo[d] = b[d];
        if (c[d] < lo[d]) lo[d] = c[d];
        if (b[d] > hi[d]) hi[d] = b[d];
        if (c[d] > hi[d]) hi[d] = c[d];
    }
    /* samples at (SUB i + SUB/2, SUB j + SUB/2) */
    int64_t i0 = (lo[0] - SUB / 2 + SUB - 1) / SUB, i1 = (hi[0] - SUB / 2) / SUB;
    int64_t j0 = (lo[1] - SUB / 2 + SUB - 1) / SUB, j1 = (hi[1] - SUB / 2) / SUB;
    if (lo[0] < SUB / 2) i0 = 0; /* integer division truncates toward zero */
    if (lo[1] < SUB / 2) j0 = 0;
    if (i1 >= r->width) i1 = r->width - 1;
    if (j1 >= r->height) j1 = r->height - 1;
    if (hi[0] < SUB / 2 || hi[1] < SUB / 2) return;
    double zz[3] = {z[o[0]], z[o[1]], z[o[2]]}, at[3] = {attr[o[0]], attr[o[1]], attr[o[2]]};
    double inv = 1.0 / (double)area;
    for (int64_t j = j0; j <= j1; j++) {
        int64_t py = SUB * j + SUB / 2;
        for (int64_t i = i0; i <= i1; i++) {
            int64_t px = SUB * i + SUB / 2, e[3];
            int in = 1;
            for (int k = 0; k < 3 && in; k++) {
                e[k] = edge(ea[k], eb[k], px, py);
                in = e[k] - bias[k] >= 0;
            }
            if (!in) continue;
            double w0 = (double)e[0] * inv, w1 = (double)e[1] * inv, w2 = (double)e[2] * inv;
            float depth = (float)(w0 * zz[0] + w1 * zz[1] + w2 * zz[2]);
            size_t idx = (size_t)j * (size_t)r->width + (size_t)i;
            if (depth <= r->depth[idx]) continue;
            r->depth[idx] = depth;
            r->attr[idx] = (float)(w0 * at[0] + w1 * at[1] + w2 * at[2]);
            r->label[idx] = label;
        }
    }
}
