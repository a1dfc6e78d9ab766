/*
 * round.c - output rings after their rounding to doubles, and the exact sign of a ring's area.
 *
 * The arrangement is exact and its crossings are rationals; the output carries them rounded to
 * the nearest double (exact.h). A region narrower than that resolution can come out with its
 * points collinear, reversed, folding back on themselves, or with two neighbouring points in
 * swapped order, so that the edges beside them cross. hp_round_ring decides such cases
 * exactly on the doubles themselves, with a floating-point filter and exact expansion
 * arithmetic behind it (Shewchuk's adaptive predicates), and repairs the ring in place.
 *
 * Every output double is a multiple of 2^-96 below 2^20 in magnitude (grid bound 2^20, crossing
 * denominators below 2^43), so the exact products below lie between 2^-192 and 2^72 and a
 * nonoverlapping expansion of their sum has fewer than 270 components.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "render_int.h"

#define ROUND_EXP_MAX 320

typedef struct expansion {
    double h[ROUND_EXP_MAX]; /* nonoverlapping, increasing magnitude, no zeros */
    int n;
} expansion;

/* Adds q exactly (Shewchuk's grow-expansion with zero elimination; Knuth's two-sum). */
static void exp_add(expansion *e, double q) {
    int k = 0;
    for (int i = 0; i < e->n; i++) {
        double hi = e->h[i], s = q + hi, bv = s - q, av = s - bv;
        double err = (q - av) + (hi - bv);
        q = s;
        if (err != 0) e->h[k++] = err;
    }
    if (q != 0 && k < ROUND_EXP_MAX) e->h[k++] = q;
    e->n = k;
}

/* Adds x * y exactly: the rounded product and its error, which fma gives exactly. */
static void exp_add_product(expansion *e, double x, double y) {
    double p = x * y;
    exp_add(e, fma(x, y, -p));
    exp_add(e, p);
}

static int exp_sign(const expansion *e) {
    return e->n ? (e->h[e->n - 1] > 0 ? 1 : -1) : 0;
}

/* Sign of the sum of x_i * y_(i+1) - x_(i+1) * y_i over the m points of pts, cyclically. */
static int shoelace_exact(const double *pts[], uint32_t m) {
    expansion e = {.n = 0};
    for (uint32_t i = 0; i < m; i++) {
        const double *a = pts[i], *b = pts[i + 1 < m ? i + 1 : 0];
        exp_add_product(&e, a[0], b[1]);
        exp_add_product(&e, -a[1], b[0]);
    }
    return exp_sign(&e);
}

/* Side of c relative to a->b: +1 left, -1 right, 0 collinear; exact. */
static int orient(const double *a, const double *b, const double *c) {
    double l = (b[0] - a[0]) * (c[1] - a[1]), r = (b[1] - a[1]) * (c[0] - a[0]);
    double d = l - r,
           bound = (3.0 + 16.0 * DBL_EPSILON / 2) * (DBL_EPSILON / 2) * (fabs(l) + fabs(r));
    if (d > bound || -d > bound) return d > 0 ? 1 : -1;
    const double *pts[3] = {a, b, c};
    return shoelace_exact(pts, 3);
}

/* Sign of the ring's area; exact. */
static int area_sign(const double *xy, uint32_t m) {
    double s = 0, mag = 0;
    for (uint32_t i = 0; i < m; i++) {
        const double *a = xy + 2 * (size_t)i, *b = i + 1 < m ? a + 2 : xy;
        double p = a[0] * b[1], q = a[1] * b[0];
        s += p - q;
        mag += fabs(p) + fabs(q);
    }
    /* a generous bound on the rounding of 2m products and their sum */
    double bound = (2.0 * m + 4) * DBL_EPSILON * mag;
    if (s > bound || -s > bound) return s > 0 ? 1 : -1;
    expansion e = {.n = 0};
    for (uint32_t i = 0; i < m; i++) {
        const double *a = xy + 2 * (size_t)i, *b = i + 1 < m ? a + 2 : xy;
        exp_add_product(&e, a[0], b[1]);
        exp_add_product(&e, -a[1], b[0]);
    }
    return exp_sign(&e);
}

int hp_ring_area_sign(const double *xy, uint32_t count) {
    return area_sign(xy, count);
}

static int same(const double *a, const double *b) {
    return a[0] == b[0] && a[1] == b[1];
}

/* by selects: whether a ring point is a lexicographic extreme is not predictable */
static inline int lex_cmp(const double *a, const double *b) {
    int sx = (a[0] > b[0]) - (a[0] < b[0]), sy = (a[1] > b[1]) - (a[1] < b[1]);
    return sx ? sx : sy;
}

static void remove_point(double *xy, uint32_t *m, uint32_t i) {
    memmove(xy + 2 * (size_t)i, xy + 2 * (size_t)(i + 1), 2 * (size_t)(*m - i - 1) * sizeof *xy);
    (*m)--;
}

static int has_repeat(const double *xy, uint32_t m) {
    for (uint32_t i = 0; i + 1 < m; i++)
        if (same(xy + 2 * (size_t)i, xy + 2 * (size_t)i + 2)) return 1;
    return m > 1 && same(xy, xy + 2 * (size_t)(m - 1));
}

/* Drops points equal to their predecessor, the last against the first too. */
static void drop_repeats(double *xy, uint32_t *m) {
    uint32_t k = 0;
    for (uint32_t i = 0; i < *m; i++)
        if (k == 0 || !same(xy + 2 * (size_t)i, xy + 2 * (size_t)(k - 1))) {
            xy[2 * (size_t)k] = xy[2 * (size_t)i];
            xy[2 * (size_t)k + 1] = xy[2 * (size_t)i + 1];
            k++;
        }
    while (k > 1 && same(xy, xy + 2 * (size_t)(k - 1))) k--;
    *m = k;
}

/*
 * The first point where the ring folds back: both neighbours on one side of it on one line.
 * Only a lexicographic extreme (both neighbours greater, or both smaller) can be one, so the
 * orientation is asked there alone. m if there is none.
 */
static uint32_t find_spike(const double *xy, uint32_t m) {
    const double *prev = xy + 2 * (size_t)(m - 1);
    int d_in = lex_cmp(prev, xy); /* direction of the edge into point i */
    for (uint32_t i = 0; i < m; i++) {
        const double *b = xy + 2 * (size_t)i, *c = i + 1 < m ? b + 2 : xy;
        int d_out = lex_cmp(b, c);
        if (d_in == -d_out && orient(prev, b, c) == 0) return i;
        d_in = d_out;
        prev = b;
    }
    return m;
}

/* (fmax and fmin are library calls that honour NaN; these run once per output point) */
static inline double max2(double a, double b) {
    return a > b ? a : b;
}
static inline double min2(double a, double b) {
    return a < b ? a : b;
}

/* Whether segments a-b and c-d share a point, given that their boxes overlap; exact. */
static int segments_meet(const double *a, const double *b, const double *c, const double *d) {
    int o1 = orient(a, b, c), o2 = orient(a, b, d);
    if (o1 * o2 > 0) return 0;
    int o3 = orient(c, d, a), o4 = orient(c, d, b);
    return o3 * o4 <= 0; /* all four 0: collinear with overlapping boxes, so they overlap */
}

static int boxes_overlap(const double *a, const double *b, const double *c, const double *d) {
    return max2(a[0], b[0]) >= min2(c[0], d[0]) && max2(c[0], d[0]) >= min2(a[0], b[0]) &&
           max2(a[1], b[1]) >= min2(c[1], d[1]) && max2(c[1], d[1]) >= min2(a[1], b[1]);
}

/* Rounded points are within half an ulp (2^-33 below 2^20) of their exact places, so points that
 * rounding swaps are closer than this. */
#define SHORT_EDGE 0x1p-26

static double edge_span(const double *xy, uint32_t m, uint32_t i) {
    const double *b = xy + 2 * (size_t)i, *c = xy + 2 * (size_t)(i + 1 < m ? i + 1 : 0);
    return max2(fabs(c[0] - b[0]), fabs(c[1] - b[1]));
}

int hp_round_tight(const double *xy, uint32_t m, const uint32_t *at, uint32_t n) {
    for (uint32_t q = 0; q < n; q++)
        if (edge_span(xy, m, at[q] ? at[q] - 1 : m - 1) <= SHORT_EDGE ||
            edge_span(xy, m, at[q]) <= SHORT_EDGE)
            return 1;
    return 0;
}

/*
 * The first i where the edges on either side of a short edge i -> i+1 meet: two points within a
 * few ulps of each other that rounding put in the wrong order (the ring then crosses itself
 * beside them). m if none. Only edges shorter than SHORT_EDGE are asked; edges far apart along
 * a ring that rounding brings together are not found, which would need a sweep over every ring
 * of the output.
 */
static uint32_t find_flip(const double *xy, uint32_t m) {
    if (m < 4) return m;
    for (uint32_t i = 0; i < m; i++) {
        uint32_t j = i + 1 < m ? i + 1 : 0;
        if (edge_span(xy, m, i) > SHORT_EDGE) continue;
        uint32_t h = i ? i - 1 : m - 1, k = j + 1 < m ? j + 1 : 0;
        const double *a = xy + 2 * (size_t)h, *b = xy + 2 * (size_t)i;
        const double *c = xy + 2 * (size_t)j, *d = xy + 2 * (size_t)k;
        if (!boxes_overlap(a, b, c, d) || !segments_meet(a, b, c, d)) continue;
        /* in a quadrilateral the two edges lie on either side of edge i + 2 too: the swapped
         * points are the ends of the shorter of the two */
        if (m == 4 && edge_span(xy, m, k) < edge_span(xy, m, i)) return k;
        return i;
    }
    return m;
}

static int on_grid(const double *p) { /* |p| < 2^20: the conversions are exact */
    return p[0] == (double)(int64_t)p[0] && p[1] == (double)(int64_t)p[1];
}

/* Drops repeats and fold-back spikes until there are none. */
static void drop_spikes(double *xy, uint32_t *m) {
    if (has_repeat(xy, *m)) drop_repeats(xy, m);
    while (*m >= 3) {
        uint32_t i = find_spike(xy, *m);
        if (i == *m) break;
        remove_point(xy, m, i);
        drop_repeats(xy, m); /* a, b, a leaves a repeated a */
    }
}

/* Whether ring point i repeats its predecessor or is a fold-back spike (what drop_spikes looks
 * for), asked at one place. */
static int defect_at(const double *xy, uint32_t m, uint32_t i) {
    const double *a = xy + 2 * (size_t)(i ? i - 1 : m - 1), *b = xy + 2 * (size_t)i,
                 *c = xy + 2 * (size_t)(i + 1 < m ? i + 1 : 0);
    int repeat = (a[0] == b[0]) & (a[1] == b[1]);
    int extreme = lex_cmp(a, b) == -lex_cmp(b, c);
    if (!(repeat | extreme)) return 0;
    return repeat || orient(a, b, c) == 0;
}

/* Whether a repeat or a spike can be anywhere: only beside a point that moved. The exact ring
 * is simple, so two of its points are never equal and it never folds back; a defect needs a
 * moved point among the two or three it is decided on, so points i - 1, i and i + 1 of each
 * moved point i are asked. */
static int defect_near(const double *xy, uint32_t m, const uint32_t *at, uint32_t n) {
    if (!at || m < 3) return 1;
    for (uint32_t q = 0; q < n; q++) {
        uint32_t i = at[q];
        if (defect_at(xy, m, i) || defect_at(xy, m, i ? i - 1 : m - 1) ||
            defect_at(xy, m, i + 1 < m ? i + 1 : 0))
            return 1;
    }
    return 0;
}

int hp_round_ring(double *xy, uint32_t *count, int outer, int tight, const uint32_t *at,
                  uint32_t nat) {
    uint32_t m = *count;
    if (defect_near(xy, m, at, nat)) drop_spikes(xy, &m);
    for (uint32_t i; tight && (i = find_flip(xy, m)) < m;) {
        /* one of the two points goes, a rounded one rather than an input vertex */
        uint32_t j = i + 1 < m ? i + 1 : 0;
        remove_point(xy, &m, on_grid(xy + 2 * (size_t)j) && !on_grid(xy + 2 * (size_t)i) ? i : j);
        drop_spikes(xy, &m);
    }
    *count = m;
    if (m < 3) return 0;
    return area_sign(xy, m) == (outer ? 1 : -1);
}
