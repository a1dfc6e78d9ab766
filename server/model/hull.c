/*
 * Incremental 3-D convex hull, O(n^2): plenty for the ~130 view directions and simpler to get
 * right than anything faster. Points that rounding leaves inside the current hull are skipped
 * (they cannot change the covering radius by more than that rounding).
 */
#include "hp_hull.h"

#include <stdlib.h>
#include <string.h>

static double orient(const double *a, const double *b, const double *c, const double *p) {
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    return (u[1] * v[2] - u[2] * v[1]) * w[0] + (u[2] * v[0] - u[0] * v[2]) * w[1] +
           (u[0] * v[1] - u[1] * v[0]) * w[2];
}

int hp_hull_build(const double *pts, int n, uint32_t **faces_out) {
    *faces_out = NULL;
    if (n < 4) return -1;
    size_t cap = 2 * (size_t)n + 8; /* a hull of n points has at most 2n - 4 faces */
    uint32_t *f = malloc(sizeof *f * 3 * cap);
    uint32_t *nf = malloc(sizeof *nf * 3 * cap);
    uint32_t *edges = malloc(sizeof *edges * 2 * 3 * cap);
    char *vis = malloc(cap);
    if (!f || !nf || !edges || !vis) {
        free(f), free(nf), free(edges), free(vis);
        return -2;
    }
    /* Initial tetrahedron: 0, the first point apart from it (1 but for a repeat), the point
     * farthest from their line, the one farthest from that plane. */
    int i1 = 1, i2 = -1, i3 = -1;
    while (i1 < n && pts[3 * i1] == pts[0] && pts[3 * i1 + 1] == pts[1] &&
           pts[3 * i1 + 2] == pts[2])
        i1++;
    double best = 0;
    for (int i = 1; i < n && i1 < n; i++) {
        if (i == i1) continue;
        const double *a = pts, *b = pts + 3 * i1, *p = pts + 3 * i;
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
        double c[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        double d = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        if (d > best) best = d, i2 = i;
    }
    best = 0;
    for (int i = 1; i < n && i2 >= 0; i++) {
        if (i == i1 || i == i2) continue;
        double d = orient(pts, pts + 3 * i1, pts + 3 * i2, pts + 3 * i);
        if (d < 0) d = -d;
        if (d > best) best = d, i3 = i;
    }
    if (i2 < 0 || i3 < 0 || best < 1e-14) {
        free(f), free(nf), free(edges), free(vis);
        return -1;
    }
    uint32_t t[4] = {0, (uint32_t)i1, (uint32_t)i2, (uint32_t)i3};
    if (orient(pts, pts + 3 * i1, pts + 3 * i2, pts + 3 * i3) > 0) { /* t3 below 0-i1-i2 */
        t[0] = (uint32_t)i1, t[1] = 0;
    }
    size_t nfaces = 4;
    uint32_t init[12] = {t[0], t[1], t[2], t[0], t[3], t[1], t[1], t[3], t[2], t[2], t[3], t[0]};
    memcpy(f, init, sizeof init);
    for (int p = 0; p < n; p++) {
        if (p == 0 || p == i1 || p == i2 || p == i3) continue;
        const double *q = pts + 3 * p;
        int any = 0;
        for (size_t k = 0; k < nfaces; k++) {
            vis[k] =
                orient(pts + 3 * f[3 * k], pts + 3 * f[3 * k + 1], pts + 3 * f[3 * k + 2], q) > 0;
            any |= vis[k];
        }
        if (!any) continue;
        /* Horizon: directed edges of visible faces whose reverse is not on a visible face. */
        size_t ne = 0;
        for (size_t k = 0; k < nfaces; k++)
            if (vis[k])
                for (int e = 0; e < 3; e++) {
                    edges[2 * ne] = f[3 * k + e];
                    edges[2 * ne + 1] = f[3 * k + (e + 1) % 3];
                    ne++;
                }
        size_t m = 0;
        for (size_t k = 0; k < nfaces; k++)
            if (!vis[k]) memcpy(&nf[3 * m++], &f[3 * k], sizeof *f * 3);
        for (size_t e = 0; e < ne; e++) {
            int inner = 0;
            for (size_t g = 0; g < ne && !inner; g++)
                inner = edges[2 * g] == edges[2 * e + 1] && edges[2 * g + 1] == edges[2 * e];
            if (inner) continue;
            if (m >= cap) break; /* cannot happen for points in convex position */
            nf[3 * m] = edges[2 * e];
            nf[3 * m + 1] = edges[2 * e + 1];
            nf[3 * m + 2] = (uint32_t)p;
            m++;
        }
        uint32_t *s = f;
        f = nf;
        nf = s;
        nfaces = m;
    }
    free(nf), free(edges), free(vis);
    *faces_out = f;
    return (int)nfaces;
}
