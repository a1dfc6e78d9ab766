/* rt_boundary.c - see rt_boundary.h. */
#include "rt_boundary.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Twice the signed area of a polyline's shoelace terms, about (ox, oy) to keep them small; *slack
 * grows by what leaving out a point of the polyline could change, a unit in the last place of its
 * coordinates times the length beside it (2^-50 of the coordinate bounds the ulp). */
static long double shoelace(const double *xy, uint32_t n, int closed, double ox, double oy,
                            long double *slack) {
    long double s = 0;
    for (uint32_t i = 0; i + !closed < n; i++) {
        uint32_t j = i + 1 < n ? i + 1 : 0;
        long double x0 = (long double)xy[2 * i] - ox, y0 = (long double)xy[2 * i + 1] - oy;
        long double x1 = (long double)xy[2 * j] - ox, y1 = (long double)xy[2 * j + 1] - oy;
        s += x0 * y1 - x1 * y0;
        long double big = fmaxl(fabsl((long double)xy[2 * i]), fabsl((long double)xy[2 * i + 1]));
        *slack += 4 * hypotl(x1 - x0, y1 - y0) * big * 0x1p-50L;
    }
    return s;
}

/* Each surface's doubled area about (ox, oy) by its polygons' rings (ring[s + 1]) and by the
 * edges (edge[s + 1]); 0 with msg for a malformed edge or polygon. */
static int area_sums(const hp_result *res, uint32_t nsurfaces, double ox, double oy,
                     long double *ring, long double *edge, long double *total, long double *slack,
                     char *msg, size_t msglen) {
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        if (pg->surface < 0 || pg->surface >= (int32_t)nsurfaces) {
            snprintf(msg, msglen, "boundary: polygon %u has surface %d", p, pg->surface);
            return 0;
        }
        for (uint32_t k = 0; k < pg->ring_count; k++) {
            const hp_ring *r = &res->rings[pg->ring_first + k];
            long double a = shoelace(res->xy + 2 * (size_t)r->first, r->count, 1, ox, oy, slack);
            ring[pg->surface + 1] += a;
            *total += fabsl(a);
        }
    }
    for (uint32_t e = 0; e < res->nbedges; e++) {
        const hp_bedge *b = &res->bedges[e];
        if (b->left == b->right || b->count < 2 || (size_t)b->first + b->count > res->nbpoints ||
            b->left < HP_NONE || b->right < HP_NONE || b->left >= (int32_t)nsurfaces ||
            b->right >= (int32_t)nsurfaces) {
            snprintf(msg, msglen,
                     "boundary: edge %u (points %u + %u, left %d, right %d) is malformed", e,
                     b->first, b->count, b->left, b->right);
            return 0;
        }
        long double a = shoelace(res->bxy + 2 * (size_t)b->first, b->count, 0, ox, oy, slack);
        edge[b->left + 1] += a;
        edge[b->right + 1] -= a;
    }
    return 1;
}

int rt_check_boundary(const hp_result *res, uint32_t nsurfaces, char *msg, size_t msglen) {
    if (!res->boundary) {
        snprintf(msg, msglen, "boundary: not rendered");
        return 0;
    }
    long double *ring = calloc(2 * ((size_t)nsurfaces + 1), sizeof *ring),
                *edge = ring + nsurfaces + 1;
    if (!ring) {
        snprintf(msg, msglen, "boundary: out of memory");
        return 0;
    }
    /* About two points: an edge on a line through the point adds nothing about it, whatever its
     * sides, so a second point off every such line sees those sides too. */
    double lo[2] = {0, 0}, hi[2] = {0, 0};
    for (uint32_t i = 0; i < res->nbpoints; i++)
        for (int d = 0; d < 2; d++) {
            double v = res->bxy[2 * i + d];
            if (!i || v < lo[d]) lo[d] = v;
            if (!i || v > hi[d]) hi[d] = v;
        }
    double origin[2][2] = {
        {res->nbpoints ? res->bxy[0] : 0, res->nbpoints ? res->bxy[1] : 0},
        {lo[0] - 0.381966 * (hi[0] - lo[0] + 1), lo[1] - 0.723607 * (hi[1] - lo[1] + 1)}};
    int ok = 1;
    for (int o = 0; ok && o < 2; o++) {
        long double total = 0, slack = 0;
        memset(ring, 0, 2 * ((size_t)nsurfaces + 1) * sizeof *ring);
        ok = area_sums(res, nsurfaces, origin[o][0], origin[o][1], ring, edge, &total, &slack, msg,
                       msglen);
        /* rings and edges share their points' doubles; the rings leave out nodes they pass
         * straight through, each off the line by an ulp of a coordinate at most */
        long double tol = 1e-12L * total + slack + 1e-9L;
        for (uint32_t s = 1; ok && s <= nsurfaces; s++)
            if (fabsl(ring[s] - edge[s]) > tol) {
                snprintf(msg, msglen,
                         "boundary: surface %u has area %.6Lg by its polygons, %.6Lg by its "
                         "edges (about point %d)",
                         s - 1, ring[s] / 2, edge[s] / 2, o);
                ok = 0;
            }
    }
    free(ring);
    return ok;
}

int rt_same_boundary(const hp_result *a, const hp_result *b) {
    return a->boundary == b->boundary && a->nbedges == b->nbedges && a->nbpoints == b->nbpoints &&
           (!a->nbedges || !memcmp(a->bedges, b->bedges, a->nbedges * sizeof *a->bedges)) &&
           (!a->nbpoints || !memcmp(a->bxy, b->bxy, 2 * (size_t)a->nbpoints * sizeof *a->bxy));
}
