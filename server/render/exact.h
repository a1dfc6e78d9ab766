/*
 * exact.h - exact predicates on the grid (internal to render/).
 *
 * Vertices are integers with |v| <= 2^20 - 1, so differences fit in 22 bits and the cross product
 * of two differences in 45 bits. A sweep point is a rational (X/W, Y/W) with W > 0: W = 1 for
 * vertices, W = |cross(d1, d2)| < 2^43 for a crossing of two segments, and |X|, |Y| < 2^65.
 * Every product formed below stays under 2^110, inside __int128. No function here rounds.
 */
#ifndef HP_EXACT_H
#define HP_EXACT_H

#include <stdint.h>

#include "hp_render.h"

typedef __int128 hp_i128;

typedef struct hp_pt {
    hp_i128 x, y;
    int64_t w; /* > 0 */
} hp_pt;

/* x / w (w > 0) as a double: the integer part exact, the fraction one correctly rounded division
 * of two exact doubles, the sign applied last. So integers come out exact, the result is within
 * an ulp, monotone in x / w and odd in x (a mirrored scene mirrors exactly), where
 * (double)x / (double)w rounds x first once |x| > 2^53. */
static inline double hp_ratio_to_double(hp_i128 x, int64_t w) {
    if (w == 1) return (double)x; /* a grid point: exact, no division */
    hp_i128 a = x < 0 ? -x : x;
    double v;
    if (a <= INT64_MAX) { /* the usual case: a 64-bit division, far cheaper than a 128-bit one */
        int64_t a64 = (int64_t)a;
        v = (double)(a64 / w) + (double)(a64 % w) / (double)w;
    } else {
        hp_i128 q = a / w, r = a % w;
        v = (double)q + (double)(int64_t)r / (double)w;
    }
    return x < 0 ? -v : v;
}

static inline hp_pt hp_pt_of(int32_t x, int32_t y) {
    hp_pt p = {x, y, 1};
    return p;
}

static inline int hp_sign128(hp_i128 v) {
    return (v > 0) - (v < 0);
}

/* Lexicographic order of sweep points: x first, then y. */
static inline int hp_pt_cmp(const hp_pt *a, const hp_pt *b) {
    if (a->w == 1 && b->w == 1) {
        if (a->x != b->x) return a->x < b->x ? -1 : 1;
        return (a->y > b->y) - (a->y < b->y);
    }
    hp_i128 l = a->x * b->w, r = b->x * a->w;
    if (l != r) return l < r ? -1 : 1;
    l = a->y * b->w;
    r = b->y * a->w;
    return (l > r) - (l < r);
}

static inline int hp_vert_cmp(const hp_vertex *a, const hp_vertex *b) {
    if (a->x != b->x) return a->x < b->x ? -1 : 1;
    return (a->y > b->y) - (a->y < b->y);
}

static inline int hp_vert_pt_cmp(const hp_vertex *a, const hp_pt *b) {
    hp_pt p = hp_pt_of(a->x, a->y);
    return hp_pt_cmp(&p, b);
}

/* Side of point p relative to the directed segment a->b: +1 left (above), -1 right, 0 on line. */
static inline int hp_orient(const hp_vertex *a, const hp_vertex *b, const hp_pt *p) {
    int64_t dx = (int64_t)b->x - a->x, dy = (int64_t)b->y - a->y;
    if (p->w == 1) {
        int64_t v = dx * (int64_t)(p->y - a->y) - dy * (int64_t)(p->x - a->x);
        return (v > 0) - (v < 0);
    }
    hp_i128 v =
        (hp_i128)dx * (p->y - (hp_i128)a->y * p->w) - (hp_i128)dy * (p->x - (hp_i128)a->x * p->w);
    return hp_sign128(v);
}

static inline int64_t hp_cross(int64_t ax, int64_t ay, int64_t bx, int64_t by) {
    return ax * by - ay * bx;
}

/*
 * Intersection of segments a->b and c->d (both in lexicographic order, not collinear). Returns 1
 * and the point if they meet (interior or endpoint), 0 if not or if they are parallel.
 */
static inline int hp_seg_intersect(const hp_vertex *a, const hp_vertex *b, const hp_vertex *c,
                                   const hp_vertex *d, hp_pt *out) {
    int64_t d1x = (int64_t)b->x - a->x, d1y = (int64_t)b->y - a->y;
    int64_t d2x = (int64_t)d->x - c->x, d2y = (int64_t)d->y - c->y;
    int64_t den = hp_cross(d1x, d1y, d2x, d2y);
    if (den == 0) return 0;
    int64_t acx = (int64_t)c->x - a->x, acy = (int64_t)c->y - a->y;
    int64_t tn = hp_cross(acx, acy, d2x, d2y); /* t = tn / den along a->b */
    int64_t sn = hp_cross(acx, acy, d1x, d1y); /* s = sn / den along c->d */
    if (den < 0) {
        den = -den;
        tn = -tn;
        sn = -sn;
    }
    if (tn < 0 || tn > den || sn < 0 || sn > den) return 0;
    if (tn == 0) {
        *out = hp_pt_of(a->x, a->y);
    } else if (tn == den) {
        *out = hp_pt_of(b->x, b->y);
    } else if (sn == 0) {
        *out = hp_pt_of(c->x, c->y);
    } else if (sn == den) {
        *out = hp_pt_of(d->x, d->y);
    } else {
        out->x = (hp_i128)a->x * den + (hp_i128)tn * d1x;
        out->y = (hp_i128)a->y * den + (hp_i128)tn * d1y;
        out->w = den;
    }
    return 1;
}

/*
 * Depth of segment a->b (lexicographic, p on it) at point p, as a fraction num / den where den is
 * the segment's positive x (or, vertical, y) extent times p.w. Two depths at the same point compare
 * exactly with hp_depth_cmp, which cancels the common p.w.
 */
typedef struct hp_depth {
    hp_i128 num;
    int64_t ext; /* dx, or dy for a vertical segment; > 0 */
} hp_depth;

static inline hp_depth hp_depth_at(const hp_vertex *a, const hp_vertex *b, const hp_pt *p) {
    hp_depth d;
    int64_t dx = (int64_t)b->x - a->x;
    int64_t dz = (int64_t)b->z - a->z;
    if (p->w == 1) { /* a grid point: every term is under 2^43 */
        int64_t px = (int64_t)p->x, py = (int64_t)p->y;
        d.ext = dx > 0 ? dx : (int64_t)b->y - a->y;
        d.num = (int64_t)a->z * d.ext + dz * (dx > 0 ? px - a->x : py - a->y);
        return d;
    }
    if (dx > 0) {
        d.ext = dx;
        d.num = (hp_i128)a->z * dx * p->w + (hp_i128)dz * (p->x - (hp_i128)a->x * p->w);
    } else {
        int64_t dy = (int64_t)b->y - a->y;
        d.ext = dy;
        d.num = (hp_i128)a->z * dy * p->w + (hp_i128)dz * (p->y - (hp_i128)a->y * p->w);
    }
    return d;
}

/* Compares two depths taken at the same point: z1 * W * e2 vs z2 * W * e1. */
static inline int hp_depth_cmp(const hp_depth *a, const hp_depth *b) {
    hp_i128 l = a->num * b->ext, r = b->num * a->ext;
    return (l > r) - (l < r);
}

/* Direction order of two segments leaving the same point (both lexicographically increasing):
 * -1 if u turns below v (clockwise of it), 0 collinear, +1 above. */
static inline int hp_dir_cmp(int64_t ux, int64_t uy, int64_t vx, int64_t vy) {
    int64_t c = hp_cross(ux, uy, vx, vy); /* > 0: v is counter-clockwise of u, so u is below */
    return (c < 0) - (c > 0);
}

#endif
