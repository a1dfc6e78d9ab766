/* st_util.c - see st_util.h. */
#include "st_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void *xmalloc(size_t n) {
    void *p = malloc(n ? n : 1);
    if (!p) {
        fprintf(stderr, "st_util: out of memory\n");
        abort();
    }
    return p;
}

uint64_t st_rnd(uint64_t *state) {
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

int64_t st_rndi(uint64_t *state, int64_t lo, int64_t hi) {
    return lo + (int64_t)(st_rnd(state) % (uint64_t)(hi - lo + 1));
}

static __int128 abs128(__int128 v) {
    return v < 0 ? -v : v;
}

int st_is_rational(double v, __int128 x, __int128 w) {
    if (w <= 0) return 0;
    if (v == 0) return x == 0;
    int e;
    double f = frexp(v, &e);           /* v = f 2^e, 0.5 <= |f| < 1 */
    int64_t m = (int64_t)ldexp(f, 53); /* v = m 2^(e-53) exactly */
    int sh = 53 - e;                   /* v = m / 2^sh */
    if (sh < 0 || sh > 120) return 0;  /* outside the output range of the renderer */
    /* |m/2^sh - x/w| <= 2^-sh  <=>  |m w - x 2^sh| <= w; x 2^sh must not overflow. */
    if (abs128(x) > ((__int128)1 << (125 - sh))) return 0;
    __int128 d = (__int128)m * w - x * ((__int128)1 << sh);
    return abs128(d) <= 2 * w; /* (double)X, then the division: two roundings */
}

static int64_t orient(const int32_t a[2], const int32_t b[2], const int32_t c[2]) {
    return ((int64_t)b[0] - a[0]) * ((int64_t)c[1] - a[1]) -
           ((int64_t)b[1] - a[1]) * ((int64_t)c[0] - a[0]);
}

int st_cross(const int32_t a[2], const int32_t b[2], const int32_t c[2], const int32_t d[2],
             __int128 *x, __int128 *y, __int128 *w) {
    int64_t o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
    if (!((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0))) return 0;
    if (!((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) return 0;
    /* p = a + t (b - a), t = o3 / (o3 - o4) */
    __int128 den = (__int128)o3 - o4;
    __int128 nx = (__int128)a[0] * den + (__int128)o3 * ((int64_t)b[0] - a[0]);
    __int128 ny = (__int128)a[1] * den + (__int128)o3 * ((int64_t)b[1] - a[1]);
    if (den < 0) den = -den, nx = -nx, ny = -ny;
    *x = nx, *y = ny, *w = den;
    return 1;
}

st_map st_map_make(int rot90, int mirror, int32_t tx, int32_t ty) {
    static const int rot[4][4] = {{1, 0, 0, 1}, {0, -1, 1, 0}, {-1, 0, 0, -1}, {0, 1, -1, 0}};
    st_map m;
    memcpy(m.m, rot[((rot90 % 4) + 4) % 4], sizeof m.m);
    if (mirror) m.m[0] = -m.m[0], m.m[2] = -m.m[2]; /* x -> -x first, then rotate */
    m.t[0] = tx, m.t[1] = ty;
    return m;
}

int st_map_det(const st_map *m) {
    return m->m[0] * m->m[3] - m->m[1] * m->m[2];
}

void st_map_flat(const st_map *m, rt_flat *s) {
    for (size_t i = 0; i < s->npolys; i++)
        for (size_t j = 0; j < s->polys[i].nrings; j++)
            for (size_t k = 0; k < s->polys[i].rings[j].n; k++) {
                int32_t *q = &s->polys[i].rings[j].xy[2 * k];
                int32_t x = q[0], y = q[1];
                q[0] = m->m[0] * x + m->m[1] * y + m->t[0];
                q[1] = m->m[2] * x + m->m[3] * y + m->t[1];
            }
}

static int pt_cmp(const double *a, const double *b) {
    if (a[0] != b[0]) return a[0] < b[0] ? -1 : 1;
    if (a[1] != b[1]) return a[1] < b[1] ? -1 : 1;
    return 0;
}

/* Ring compare: by point count, then point by point (both canonical). */
static int ring_cmp(uint32_t na, const double *a, uint32_t nb, const double *b) {
    if (na != nb) return na < nb ? -1 : 1;
    for (uint32_t k = 0; k < na; k++) {
        int c = pt_cmp(&a[2 * k], &b[2 * k]);
        if (c) return c;
    }
    return 0;
}

static int cpoly_cmp(const void *pa, const void *pb) {
    const st_cpoly *a = pa, *b = pb;
    if (a->surface != b->surface) return a->surface < b->surface ? -1 : 1;
    int c = pt_cmp(a->xy[0], b->xy[0]); /* smallest vertex first, as the renderer sorts */
    if (c) return c;
    if (a->nrings != b->nrings) return a->nrings < b->nrings ? -1 : 1;
    for (uint32_t r = 0; r < a->nrings; r++) {
        c = ring_cmp(a->count[r], a->xy[r], b->count[r], b->xy[r]);
        if (c) return c;
    }
    return 0;
}

/* Starts the ring at its smallest vertex (in place, via a copy). */
static void ring_rotate(double *xy, uint32_t n) {
    uint32_t m = 0;
    for (uint32_t k = 1; k < n; k++)
        if (pt_cmp(&xy[2 * k], &xy[2 * m]) < 0) m = k;
    double *t = xmalloc(2 * n * sizeof *t);
    for (uint32_t k = 0; k < n; k++) {
        t[2 * k] = xy[2 * ((k + m) % n)];
        t[2 * k + 1] = xy[2 * ((k + m) % n) + 1];
    }
    memcpy(xy, t, 2 * n * sizeof *t);
    free(t);
}

typedef struct hole_ref {
    uint32_t count;
    double *xy;
} hole_ref;

static int hole_cmp(const void *pa, const void *pb) {
    const hole_ref *a = pa, *b = pb;
    int c = pt_cmp(a->xy, b->xy);
    return c ? c : ring_cmp(a->count, a->xy, b->count, b->xy);
}

void st_canon_make(st_canon *out, const hp_result *res, const st_map *map) {
    out->n = res->npolygons;
    out->polys = xmalloc(out->n * sizeof *out->polys);
    int flip = map && st_map_det(map) < 0;
    for (uint32_t p = 0; p < res->npolygons; p++) {
        const hp_polygon *pg = &res->polygons[p];
        st_cpoly *c = &out->polys[p];
        c->surface = pg->surface;
        c->nrings = pg->ring_count;
        c->count = xmalloc(c->nrings * sizeof *c->count);
        c->xy = xmalloc(c->nrings * sizeof *c->xy);
        for (uint32_t r = 0; r < c->nrings; r++) {
            const hp_ring *ring = &res->rings[pg->ring_first + r];
            uint32_t n = ring->count;
            c->count[r] = n;
            c->xy[r] = xmalloc(2 * n * sizeof **c->xy);
            for (uint32_t k = 0; k < n; k++) {
                uint32_t src = flip ? n - 1 - k : k; /* a mirror reverses orientation */
                double x = res->xy[2 * (size_t)(ring->first + src)];
                double y = res->xy[2 * (size_t)(ring->first + src) + 1];
                if (map) {
                    double mx = map->m[0] * x + map->m[1] * y + map->t[0];
                    double my = map->m[2] * x + map->m[3] * y + map->t[1];
                    x = mx, y = my;
                }
                c->xy[r][2 * k] = x, c->xy[r][2 * k + 1] = y;
            }
            ring_rotate(c->xy[r], n);
        }
        if (c->nrings > 2) {
            hole_ref *h = xmalloc((c->nrings - 1) * sizeof *h);
            for (uint32_t r = 1; r < c->nrings; r++) h[r - 1] = (hole_ref){c->count[r], c->xy[r]};
            qsort(h, c->nrings - 1, sizeof *h, hole_cmp);
            for (uint32_t r = 1; r < c->nrings; r++)
                c->count[r] = h[r - 1].count, c->xy[r] = h[r - 1].xy;
            free(h);
        }
    }
    qsort(out->polys, out->n, sizeof *out->polys, cpoly_cmp);
}

void st_canon_free(st_canon *c) {
    for (uint32_t p = 0; p < c->n; p++) {
        for (uint32_t r = 0; r < c->polys[p].nrings; r++) free(c->polys[p].xy[r]);
        free(c->polys[p].xy);
        free(c->polys[p].count);
    }
    free(c->polys);
    memset(c, 0, sizeof *c);
}

static int coord_equal(double a, double b, int loose) {
    return a == b || (loose && fabs(a - b) <= 0x1p-31);
}

/* Rings equal up to a cyclic shift, within the output's rounding. */
static int ring_loose(uint32_t n, const double *a, const double *b) {
    for (uint32_t sh = 0; sh < n; sh++) {
        uint32_t k = 0;
        while (k < 2 * n && coord_equal(a[k], b[(k + 2 * sh) % (2 * n)], 1)) k++;
        if (k == 2 * n) return 1;
    }
    return 0;
}

static int cpoly_loose(const st_cpoly *x, const st_cpoly *y) {
    if (x->surface != y->surface || x->nrings != y->nrings) return 0;
    for (uint32_t r = 0; r < x->nrings; r++) {
        int hit = 0; /* holes may sort differently when their smallest vertex moved */
        for (uint32_t q = 0; q < y->nrings && !hit; q++)
            hit = (r == 0) == (q == 0) && x->count[r] == y->count[q] &&
                  ring_loose(x->count[r], x->xy[r], y->xy[q]);
        if (!hit) return 0;
    }
    return 1;
}

int st_canon_equal(const st_canon *a, const st_canon *b, int loose, char *msg, size_t msglen) {
    if (a->n != b->n) {
        snprintf(msg, msglen, "%u polygons, expected %u", b->n, a->n);
        return 0;
    }
    if (loose) { /* a rounded smallest vertex may reorder rings and polygons: match them */
        char *used = calloc(a->n + 1, 1);
        int ok = 1;
        for (uint32_t p = 0; p < a->n && ok; p++) {
            int hit = 0;
            for (uint32_t q = 0; q < b->n && !hit; q++)
                if (!used[q] && cpoly_loose(&a->polys[p], &b->polys[q])) used[q] = 1, hit = 1;
            if (!hit) {
                snprintf(msg, msglen,
                         "polygon %u (surface %d, first point %.17g, %.17g) has no "
                         "match",
                         p, (int)a->polys[p].surface, a->polys[p].xy[0][0], a->polys[p].xy[0][1]);
                ok = 0;
            }
        }
        free(used);
        return ok;
    }
    for (uint32_t p = 0; p < a->n; p++) {
        const st_cpoly *x = &a->polys[p], *y = &b->polys[p];
        if (x->surface != y->surface || x->nrings != y->nrings) {
            snprintf(msg, msglen, "polygon %u: surface %d with %u rings, expected %d with %u", p,
                     (int)y->surface, y->nrings, (int)x->surface, x->nrings);
            return 0;
        }
        for (uint32_t r = 0; r < x->nrings; r++) {
            if (x->count[r] != y->count[r]) {
                snprintf(msg, msglen, "polygon %u ring %u: %u points, expected %u", p, r,
                         y->count[r], x->count[r]);
                return 0;
            }
            for (uint32_t k = 0; k < 2 * x->count[r]; k++)
                if (!coord_equal(x->xy[r][k], y->xy[r][k], 0)) {
                    snprintf(msg, msglen, "polygon %u ring %u point %u: %.17g, expected %.17g", p,
                             r, k / 2, y->xy[r][k], x->xy[r][k]);
                    return 0;
                }
        }
    }
    return 1;
}

void st_tris_add(st_tris *s, hp_vertex a, hp_vertex b, hp_vertex c, int32_t surface) {
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 16;
        st_tri3 *t = realloc(s->t, s->cap * sizeof *t);
        if (!t) abort();
        s->t = t;
    }
    s->t[s->n++] = (st_tri3){{a, b, c}, surface};
}

void st_tris_free(st_tris *s) {
    free(s->t);
    memset(s, 0, sizeof *s);
}

static int vless(hp_vertex a, hp_vertex b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

int st_tris_build(const st_tris *s, const char *const *names, rt_built *out, char *err,
                  size_t errlen) {
    memset(out, 0, sizeof *out);
    out->comps = xmalloc(s->n * sizeof *out->comps);
    out->cptrs = xmalloc(s->n * sizeof *out->cptrs);
    int32_t xmin = 0, ymin = 0, zmin = 0, smax = -1;
    for (size_t i = 0; i < s->n; i++)
        for (int k = 0; k < 3; k++) {
            hp_vertex v = s->t[i].v[k];
            if ((i == 0 && k == 0) || v.x < xmin) xmin = v.x;
            if ((i == 0 && k == 0) || v.y < ymin) ymin = v.y;
            if ((i == 0 && k == 0) || v.z < zmin) zmin = v.z;
            if (s->t[i].surface > smax) smax = s->t[i].surface;
        }
    int rc = 0;
    char msg[256];
    for (size_t i = 0; i < s->n && !rc; i++) {
        const st_tri3 *t = &s->t[i];
        char name[32];
        if (names)
            snprintf(name, sizeof name, "%s", names[i]);
        else
            snprintf(name, sizeof name, "T%04zu", i);
        hp_builder *b = hp_builder_new(name);
        if (!b) return HP_ENOMEM;
        int64_t a2 = ((int64_t)t->v[1].x - t->v[0].x) * ((int64_t)t->v[2].y - t->v[0].y) -
                     ((int64_t)t->v[1].y - t->v[0].y) * ((int64_t)t->v[2].x - t->v[0].x);
        int32_t left = a2 > 0 ? t->surface : HP_NONE, right = a2 > 0 ? HP_NONE : t->surface;
        rc = hp_builder_boundary(b, t->v, 3, 1, left, right, NULL, msg, sizeof msg);
        if (!rc) {
            hp_vertex m = t->v[0];
            for (int k = 1; k < 3; k++)
                if (vless(t->v[k], m)) m = t->v[k];
            /* Left in free space, behind its own vertex, then down to the hub, the scene's first
             * point, behind everything. */
            hp_vertex aux[3] = {m, {xmin - 8, m.y, m.z - 2}, {xmin - 16, ymin - 8, zmin - 4}};
            rc = hp_builder_aux(b, aux, 3, msg, sizeof msg);
        }
        hp_component *c = NULL;
        if (!rc) rc = hp_builder_finish(b, &c, msg, sizeof msg);
        hp_builder_free(b);
        if (rc) {
            snprintf(err, errlen, "%s: %s", name, msg);
            break;
        }
        hp_component_bbox(c);
        out->comps[out->n] = c;
        out->cptrs[out->n] = c;
        out->n++;
    }
    out->scene.components = out->cptrs;
    out->scene.ncomponents = (uint32_t)out->n;
    out->scene.nsurfaces = (uint32_t)(smax + 1);
    return rc;
}

/* ---- random flat scenes -------------------------------------------------------------------- */

const char *st_family_name(int family) {
    static const char *const names[ST_FAMILIES] = {"general", "coarse", "slivers", "fans"};
    return family >= 0 && family < ST_FAMILIES ? names[family] : "?";
}

static int poly_valid(rt_geos *g, rt_poly *p) {
    rt_flat one = {.polys = p, .npolys = 1};
    char why[128];
    return rt_geos_flat_valid(g, &one, why, sizeof why) == 1;
}

static void poly_clear(rt_poly *p) {
    for (size_t j = 0; j < p->nrings; j++) free(p->rings[j].xy);
    free(p->rings);
    p->rings = NULL;
    p->nrings = 0;
}

static int sgn(int64_t v) {
    return (v > 0) - (v < 0);
}

/* Closed segments a-b and c-d share a point (exact). */
static int seg_touch(const int32_t *a, const int32_t *b, const int32_t *c, const int32_t *d) {
    int o1 = sgn(orient(a, b, c)), o2 = sgn(orient(a, b, d)), o3 = sgn(orient(c, d, a)),
        o4 = sgn(orient(c, d, b));
    if (o1 * o2 < 0 && o3 * o4 < 0) return 1;
#define ON(p, q, r)                                                                                \
    ((r)[0] >= ((p)[0] < (q)[0] ? (p)[0] : (q)[0]) &&                                              \
     (r)[0] <= ((p)[0] > (q)[0] ? (p)[0] : (q)[0]) &&                                              \
     (r)[1] >= ((p)[1] < (q)[1] ? (p)[1] : (q)[1]) &&                                              \
     (r)[1] <= ((p)[1] > (q)[1] ? (p)[1] : (q)[1]))
    return (o1 == 0 && ON(a, b, c)) || (o2 == 0 && ON(a, b, d)) || (o3 == 0 && ON(c, d, a)) ||
           (o4 == 0 && ON(c, d, b));
#undef ON
}

/* Point strictly inside the ring by crossing parity (exact; p on no edge, checked apart). */
static int inside(const int32_t *xy, size_t n, const int32_t *p) {
    int in = 0;
    for (size_t i = 0; i < n; i++) {
        const int32_t *a = &xy[2 * i], *b = &xy[2 * ((i + 1) % n)];
        if ((a[1] > p[1]) == (b[1] > p[1])) continue;
        int64_t o = orient(a, b, p);
        if ((b[1] > a[1]) ? o > 0 : o < 0) in = !in;
    }
    return in;
}

/* The hole lies strictly inside the outer ring: no edges touching, a vertex inside. */
static int hole_inside(const rt_ring *outer, const rt_ring *hole) {
    for (size_t i = 0; i < outer->n; i++)
        for (size_t j = 0; j < hole->n; j++)
            if (seg_touch(&outer->xy[2 * i], &outer->xy[2 * ((i + 1) % outer->n)], &hole->xy[2 * j],
                          &hole->xy[2 * ((j + 1) % hole->n)]))
                return 0;
    return inside(outer->xy, outer->n, hole->xy);
}

/* Star-shaped ring about (cx, cy) snapped to multiples of `grid`. */
static void star(uint64_t *rng, int32_t *xy, int n, double cx, double cy, double r0, double r1,
                 int32_t grid, int32_t lim) {
    double ang[16];
    for (int k = 0; k < n; k++) ang[k] = (double)(st_rnd(rng) >> 11) * 0x1p-53 * 2 * M_PI;
    for (int a = 1; a < n; a++)
        for (int b = a; b > 0 && ang[b] < ang[b - 1]; b--) {
            double t = ang[b];
            ang[b] = ang[b - 1], ang[b - 1] = t;
        }
    for (int k = 0; k < n; k++) {
        double r = r0 + (r1 - r0) * (double)(st_rnd(rng) >> 11) * 0x1p-53;
        double v[2] = {cx + r * cos(ang[k]), cy + r * sin(ang[k])};
        for (int j = 0; j < 2; j++) {
            double q = grid * (double)llround(v[j] / grid);
            xy[2 * k + j] = (int32_t)(q < -lim ? -lim : q > lim ? lim : q);
        }
    }
}

void st_gen_flat(uint64_t *rng, rt_geos *g, int family, rt_flat *out) {
    memset(out, 0, sizeof *out);
    const int32_t lim = HP_GRID_MAX - 64;
    int np = (int)st_rndi(rng, 2, family == 3 ? 12 : 6);
    int size = (int)st_rndi(rng, 0, 2);
    int32_t extent = size == 0 ? 64 : size == 1 ? 100000 : lim;
    int32_t apex[2] = {(int32_t)st_rndi(rng, -extent / 2, extent / 2),
                       (int32_t)st_rndi(rng, -extent / 2, extent / 2)};
    for (int i = 0; i < np; i++) {
        rt_poly *p = rt_flat_add_poly(out);
        for (int attempt = 0;; attempt++) {
            poly_clear(p);
            int32_t xy[32];
            if (attempt > 50) { /* give up on this shape: a small triangle */
                int32_t t[6] = {0, 0, 2, 0, 0, 2};
                rt_poly_add_ring(p, t, 3, 0);
                break;
            }
            if (family == 0 || family == 1) {
                int32_t grid = family == 1 ? (extent >= 64 ? extent / 8 : 8) : 1;
                double cx = (double)st_rndi(rng, -extent, extent),
                       cy = (double)st_rndi(rng, -extent, extent);
                double r1 = extent * (0.1 + 0.9 * (double)(st_rnd(rng) >> 11) * 0x1p-53);
                int n = (int)st_rndi(rng, 3, family == 1 ? 6 : 12);
                int convex = (int)st_rndi(rng, 0, 1);
                star(rng, xy, n, cx, cy, convex ? r1 : r1 * 0.3, r1, grid, lim);
                if (st_rndi(rng, 0, 1)) /* either orientation */
                    for (int k = 0; k < n / 2; k++)
                        for (int j = 0; j < 2; j++) {
                            int32_t t = xy[2 * k + j];
                            xy[2 * k + j] = xy[2 * (n - 1 - k) + j], xy[2 * (n - 1 - k) + j] = t;
                        }
                rt_poly_add_ring(p, xy, (size_t)n, 0);
                if (st_rndi(rng, 0, 3) == 0) { /* a hole */
                    star(rng, xy, 4, cx, cy, r1 * 0.15, r1 * 0.15, grid, lim);
                    rt_ring *h = rt_poly_add_ring(p, xy, 4, 1);
                    if (!hole_inside(&p->rings[0], h)) continue;
                }
            } else if (family == 2) { /* long strips at slightly different slopes */
                int32_t L = (int32_t)st_rndi(rng, 16, extent);
                int32_t a = (int32_t)st_rndi(rng, -L / 2, L / 2),
                        b = a + (int32_t)st_rndi(rng, -3, 3);
                int32_t w = (int32_t)st_rndi(rng, 1, 3), o = (int32_t)st_rndi(rng, -4, 4);
                int32_t q[8] = {-L, o - a, L, o + b, L, o + b + w, -L, o - a + w};
                if (st_rndi(rng, 0, 1))
                    for (int k = 0; k < 4; k++) {
                        int32_t t = q[2 * k];
                        q[2 * k] = q[2 * k + 1], q[2 * k + 1] = t;
                    }
                if (rt_ring_area2(q, 4) == 0) continue;
                rt_poly_add_ring(p, q, 4, 0);
            } else { /* triangles sharing one apex */
                int32_t t[6] = {apex[0], apex[1]};
                for (int k = 2; k < 6; k++) t[k] = (int32_t)st_rndi(rng, -extent, extent);
                if (rt_ring_area2(t, 3) == 0) continue;
                rt_poly_add_ring(p, t, 3, 0);
            }
            if (poly_valid(g, p)) break;
        }
    }
    if (st_rndi(rng, 0, 3) == 0) /* equal-spaced depths in a random order */
        for (int i = np - 1; i > 0; i--) {
            int j = (int)st_rndi(rng, 0, i);
            int32_t z = out->polys[i].z;
            out->polys[i].z = out->polys[j].z, out->polys[j].z = z;
        }
}

/* ---- the metamorphic build ----------------------------------------------------------------- */

static hp_vertex map_v(const st_map *m, hp_vertex v) {
    return (hp_vertex){m->m[0] * v.x + m->m[1] * v.y + m->t[0],
                       m->m[2] * v.x + m->m[3] * v.y + m->t[1], v.z};
}

int st_build_mapped(const rt_flat *s, const st_map *map, const size_t *perm, int reverse_rings,
                    rt_built *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    size_t n = s->npolys;
    out->comps = xmalloc(n * sizeof *out->comps);
    out->cptrs = xmalloc(n * sizeof *out->cptrs);
    int32_t smax = -1;
    int rc = 0;
    char msg[256] = "";
    for (size_t i = 0; i < n && !rc; i++) {
        const rt_poly *p = &s->polys[i];
        if (p->surface > smax) smax = p->surface;
        char name[32];
        snprintf(name, sizeof name, "P%03zu", i);
        hp_builder *b = hp_builder_new(name);
        if (!b) return HP_ENOMEM;
        for (size_t jj = 0; jj < p->nrings && !rc; jj++) {
            size_t j = reverse_rings ? p->nrings - 1 - jj : jj;
            const rt_ring *r = &p->rings[j];
            hp_vertex *pts = xmalloc(r->n * sizeof *pts);
            size_t start = reverse_rings ? r->n / 2 : 0;
            for (size_t k = 0; k < r->n; k++) {
                const int32_t *q = &r->xy[2 * ((k + start) % r->n)];
                pts[k] = map_v(map, (hp_vertex){q[0], q[1], p->z});
            }
            int ccw = rt_ring_area2(r->xy, r->n) >= 0;
            int on_left = r->hole ? !ccw : ccw;
            if (st_map_det(map) < 0) on_left = !on_left; /* a mirror swaps the sides */
            rc = hp_builder_boundary(b, pts, r->n, !r->open, on_left ? p->surface : HP_NONE,
                                     on_left ? HP_NONE : p->surface, NULL, msg, sizeof msg);
            free(pts);
            if (!rc) {
                hp_vertex aux[3];
                rt_flat_ring_aux(s, p, r, aux);
                for (int k = 0; k < 3; k++) aux[k] = map_v(map, aux[k]);
                rc = hp_builder_aux(b, aux, 3, msg, sizeof msg);
            }
        }
        hp_component *c = NULL;
        if (!rc) rc = hp_builder_finish(b, &c, msg, sizeof msg);
        hp_builder_free(b);
        if (rc) {
            snprintf(err, errlen, "%s: %s", name, msg);
            break;
        }
        hp_component_bbox(c);
        out->comps[out->n++] = c;
    }
    for (size_t i = 0; i < out->n; i++) out->cptrs[i] = out->comps[perm && !rc ? perm[i] : i];
    out->scene = (hp_scene){out->cptrs, (uint32_t)out->n, (uint32_t)(smax + 1), NULL, NULL};
    return rc;
}

int st_metamorphic(hp_renderer *r, const rt_flat *s, const st_map *map, uint64_t *rng, char *msg,
                   size_t msglen) {
    st_map id = st_map_make(0, 0, 0, 0);
    rt_built a, b;
    char err[256] = "";
    size_t *perm = xmalloc((s->npolys + 1) * sizeof *perm);
    for (size_t i = 0; i < s->npolys; i++) perm[i] = i;
    for (size_t i = s->npolys; i > 1; i--) {
        size_t j = (size_t)st_rndi(rng, 0, (int64_t)i - 1);
        size_t t = perm[i - 1];
        perm[i - 1] = perm[j], perm[j] = t;
    }
    int rev = (int)st_rndi(rng, 0, 1);
    int rc = st_build_mapped(s, &id, NULL, 0, &a, err, sizeof err);
    if (!rc) rc = st_build_mapped(s, map, perm, rev, &b, err, sizeof err);
    free(perm);
    int out = -1;
    if (rc) {
        snprintf(msg, msglen, "build: %s", err);
    } else {
        hp_result res;
        st_canon want = {0}, got = {0};
        rc = hp_render(r, &a.scene, HP_RENDER_SELF_CHECK, &res, err, sizeof err);
        if (rc) {
            snprintf(msg, msglen, "render: %s", err);
        } else {
            st_canon_make(&want, &res, map);
            rc = hp_render(r, &b.scene, HP_RENDER_SELF_CHECK, &res, err, sizeof err);
            if (rc) {
                snprintf(msg, msglen, "render of the transformed scene: %s", err);
            } else {
                st_canon_make(&got, &res, NULL);
                int loose = map->t[0] != 0 || map->t[1] != 0;
                out = st_canon_equal(&want, &got, loose, msg, msglen);
                if (out == 0 && !loose) { /* only the output's rounding of crossings? */
                    char m2[64];
                    if (st_canon_equal(&want, &got, 1, m2, sizeof m2)) out = 2;
                }
            }
        }
        st_canon_free(&want);
        st_canon_free(&got);
    }
    rt_built_free(&a);
    rt_built_free(&b);
    return out;
}
