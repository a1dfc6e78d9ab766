/* simplify.c - see hp_simplify.h. */
#include "hp_simplify.h"

#include <math.h>
#include <stdlib.h>

typedef __int128 i128;

/* Sign of b - a in lexicographic order (x, then y). */
static int lex_step(const hp_vertex *a, const hp_vertex *b) {
    if (a->x != b->x) return a->x < b->x ? 1 : -1;
    return (a->y < b->y) - (a->y > b->y);
}

/* Whether k lies within tol of the chord i -> j: across it in x, y, and in depth against the
 * chord's depth at k's projection, which must fall on the chord. Exact. */
static int within(const hp_vertex *i, const hp_vertex *j, const hp_vertex *k, int32_t tol) {
    int64_t dx = (int64_t)j->x - i->x, dy = (int64_t)j->y - i->y, dz = (int64_t)j->z - i->z;
    int64_t ex = (int64_t)k->x - i->x, ey = (int64_t)k->y - i->y, ez = (int64_t)k->z - i->z;
    int64_t len2 = dx * dx + dy * dy, cross = ex * dy - ey * dx, dot = ex * dx + ey * dy;
    if (len2 == 0 || dot < 0 || dot > len2) return 0;
    if ((i128)cross * cross > (i128)tol * tol * len2) return 0;
    i128 zdev = (i128)ez * len2 - (i128)dot * dz; /* (z_k - chord depth) * len2 */
    if (zdev < 0) zdev = -zdev;
    return zdev <= (i128)tol * len2;
}

/* How far k is from the chord, to pick the point a run keeps first (any failing point would do;
 * the farthest keeps the fewest). */
static double deviation(const hp_vertex *i, const hp_vertex *j, const hp_vertex *k) {
    double dx = (double)j->x - i->x, dy = (double)j->y - i->y, dz = (double)j->z - i->z;
    double ex = (double)k->x - i->x, ey = (double)k->y - i->y, ez = (double)k->z - i->z;
    double len2 = dx * dx + dy * dy;
    if (len2 == 0) return INFINITY;
    double across = fabs(ex * dy - ey * dx) / sqrt(len2);
    double depth = fabs(ez - (ex * dx + ey * dy) / len2 * dz);
    return across > depth ? across : depth;
}

typedef struct run {
    size_t a, b; /* positions along the loop from the start, b > a + 1; index = pos % n */
} run;

/* Douglas-Peucker on the run a..b, marking the points it keeps. */
static void simplify_run(const hp_vertex *pts, size_t n, size_t a, size_t b, int32_t tol,
                         uint8_t *kept, run *stack) {
    size_t top = 0;
    stack[top++] = (run){a, b};
    while (top) {
        run r = stack[--top];
        const hp_vertex *pa = &pts[r.a % n], *pb = &pts[r.b % n];
        size_t worst = 0;
        double worst_dev = -1;
        for (size_t p = r.a + 1; p < r.b; p++) {
            const hp_vertex *pk = &pts[p % n];
            if (within(pa, pb, pk, tol)) continue;
            double d = deviation(pa, pb, pk);
            if (d > worst_dev) worst_dev = d, worst = p;
        }
        if (worst_dev < 0) continue; /* the chord stands for the whole run */
        kept[worst % n] = 1;
        if (worst > r.a + 1) stack[top++] = (run){r.a, worst};
        if (r.b > worst + 1) stack[top++] = (run){worst, r.b};
    }
}

/* within()'s products fit 64 bits (and its squares 128) for coordinates below 2^29 in
 * magnitude, far beyond the grid; a loop outside is kept whole for the builder to refuse. */
static int in_range(const hp_vertex *pts, size_t n) {
    const int32_t lim = 1 << 29;
    for (size_t i = 0; i < n; i++)
        if (pts[i].x <= -lim || pts[i].x >= lim || pts[i].y <= -lim || pts[i].y >= lim ||
            pts[i].z <= -lim || pts[i].z >= lim)
            return 0;
    return 1;
}

int hp_simplify_loop(const hp_vertex *pts, size_t n, const uint8_t *fixed, int32_t tol,
                     uint32_t *keep, size_t *nkeep) {
    *nkeep = 0;
    if (tol <= 0 || n < 4 || !in_range(pts, n)) {
        for (size_t i = 0; i < n; i++) keep[(*nkeep)++] = (uint32_t)i;
        return 0;
    }
    uint8_t *kept = calloc(n, 1);
    run *stack = malloc(n * sizeof *stack); /* each pending run holds a distinct point */
    if (!kept || !stack) {
        free(kept);
        free(stack);
        return HP_ENOMEM;
    }
    size_t nfixed = 0;
    for (size_t i = 0; i < n; i++) {
        const hp_vertex *pv = &pts[(i + n - 1) % n], *v = &pts[i], *nv = &pts[(i + 1) % n];
        int in = lex_step(pv, v), out = lex_step(v, nv);
        kept[i] = (fixed && fixed[i]) || in == 0 || out == 0 || in != out;
        nfixed += kept[i];
    }
    if (nfixed == 0) kept[0] = 1, nfixed = 1; /* not a closed loop of distinct points */
    size_t first = 0;
    while (!kept[first]) first++;
    for (size_t a = first; a < first + n;) {
        size_t b = a + 1;
        while (!kept[b % n]) b++;
        if (b > a + 1) simplify_run(pts, n, a, b, tol, kept, stack);
        a = b;
    }
    for (size_t i = 0; i < n; i++)
        if (kept[i]) keep[(*nkeep)++] = (uint32_t)i;
    free(kept);
    free(stack);
    return 0;
}
