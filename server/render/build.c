/*
 * build.c - preprocessing step 4: decomposing boundary walks into lexicographically sorted
 * x-monotone curves annotated with their surfaces (see hp_build.h).
 *
 * A walk is cut wherever its lexicographic direction reverses; a run walked backwards is stored
 * reversed with its sides swapped, so every curve runs in increasing order with `above` on its
 * left. Covers of the walk's segments (folds) move onto the curve vertices they belong to.
 */
#define _GNU_SOURCE /* qsort_r */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "exact.h"
#include "hp_build.h"

typedef struct bcurve {
    uint32_t first, count; /* into b->verts */
    int32_t above, below;
    uint32_t flags;
    uint32_t fold_first, fold_count; /* into b->folds */
} bcurve;

struct hp_builder {
    char *name;
    hp_vertex *verts;
    size_t nverts, verts_cap;
    bcurve *curves;
    size_t ncurves, curves_cap;
    hp_fold *folds;
    size_t nfolds, folds_cap;
    /* scratch for one walk */
    hp_vertex *walk;
    int32_t *cin, *cout; /* covers of the arriving and leaving segment at each walk point */
    size_t walk_cap, cin_cap, cout_cap;
};

static int grow(void *arr, size_t *cap, size_t need, size_t esz) {
    if (need <= *cap) return 0;
    size_t n = *cap ? *cap : 16;
    while (n < need) n *= 2;
    void *p = realloc(*(void **)arr, n * esz);
    if (!p) return HP_ENOMEM;
    *(void **)arr = p;
    *cap = n;
    return 0;
}

static int fail(char *err, size_t errlen, int code, const char *fmt, ...) {
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    return code;
}

hp_builder *hp_builder_new(const char *name) {
    hp_builder *b = calloc(1, sizeof *b);
    if (!b) return NULL;
    b->name = strdup(name ? name : "");
    if (!b->name) {
        free(b);
        return NULL;
    }
    return b;
}

void hp_builder_free(hp_builder *b) {
    if (!b) return;
    free(b->name);
    free(b->verts);
    free(b->curves);
    free(b->folds);
    free(b->walk);
    free(b->cin);
    free(b->cout);
    free(b);
}

size_t hp_builder_ncurves(const hp_builder *b) {
    return b->ncurves;
}

static int on_grid(const hp_vertex *v) {
    return v->x >= -HP_GRID_MAX && v->x <= HP_GRID_MAX && v->y >= -HP_GRID_MAX &&
           v->y <= HP_GRID_MAX && v->z >= -HP_GRID_MAX && v->z <= HP_GRID_MAX;
}

/* Copies the walk without repeated points (equal x, y): a dropped point's arriving cover stays
 * with the point it merges into, its leaving cover replaces that point's. */
static int load_walk(hp_builder *b, const hp_vertex *pts, size_t n, int closed, const int8_t *cin,
                     const int8_t *cout, size_t *out, char *err, size_t errlen) {
    if (grow(&b->walk, &b->walk_cap, n + 1, sizeof *b->walk) ||
        grow(&b->cin, &b->cin_cap, n + 1, sizeof *b->cin) ||
        grow(&b->cout, &b->cout_cap, n + 1, sizeof *b->cout))
        return fail(err, errlen, HP_ENOMEM, "out of memory");
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (!on_grid(&pts[i]))
            return fail(err, errlen, HP_EINVAL, "point %zu (%d, %d, %d) is off the grid", i,
                        pts[i].x, pts[i].y, pts[i].z);
        int32_t ci = cin ? cin[i] : 0, co = cout ? cout[i] : 0;
        if (ci < 0 || co < 0)
            return fail(err, errlen, HP_EINVAL, "point %zu: a negative QI cover", i);
        if (m && pts[i].x == b->walk[m - 1].x && pts[i].y == b->walk[m - 1].y) {
            b->cout[m - 1] = co;
            continue;
        }
        b->walk[m] = pts[i];
        b->cin[m] = ci;
        b->cout[m++] = co;
    }
    if (closed && m > 1 && b->walk[0].x == b->walk[m - 1].x && b->walk[0].y == b->walk[m - 1].y) {
        b->cin[0] = b->cin[m - 1];
        m--;
    }
    *out = m;
    return 0;
}

static int fold_vertex_cmp(const void *pa, const void *pb) {
    const hp_fold *a = pa, *b = pb;
    return (a->vertex > b->vertex) - (a->vertex < b->vertex);
}

/* Sorts a curve's n folds by vertex and merges those at one vertex (their covers add up);
 * returns how many are left. */
static uint32_t sort_folds(hp_fold *f, uint32_t n) {
    if (n < 2) return n;
    qsort(f, n, sizeof *f, fold_vertex_cmp);
    uint32_t m = 1;
    for (uint32_t i = 1; i < n; i++) {
        if (f[i].vertex != f[m - 1].vertex) {
            f[m++] = f[i];
            continue;
        }
        f[m - 1].cover_before = (int8_t)(f[m - 1].cover_before + f[i].cover_before);
        f[m - 1].cover_after = (int8_t)(f[m - 1].cover_after + f[i].cover_after);
    }
    return m;
}

/* Adds a fold's cover at a vertex: to the curve's last fold when it is at the same vertex (a
 * vertex's two sides come one after the other), else as a new fold; hp_builder_finish sorts a
 * curve's folds and merges any others at one vertex, so that a curve with a fold at each of many
 * vertices is not built in their square. */
static int add_fold(hp_builder *b, bcurve *c, uint32_t vertex, int before, int cover) {
    hp_fold *last = c->fold_count ? &b->folds[c->fold_first + c->fold_count - 1] : NULL;
    if (last && last->vertex == vertex) {
        if (before)
            last->cover_before = (int8_t)(last->cover_before + cover);
        else
            last->cover_after = (int8_t)(last->cover_after + cover);
        return 0;
    }
    if (grow(&b->folds, &b->folds_cap, b->nfolds + 1, sizeof *b->folds)) return HP_ENOMEM;
    /* a curve's folds are contiguous: they are added while that curve is the newest */
    if (c->fold_count == 0) c->fold_first = (uint32_t)b->nfolds;
    b->folds[b->nfolds++] =
        (hp_fold){0, vertex, (int8_t)(before ? cover : 0), (int8_t)(before ? 0 : cover)};
    c->fold_count++;
    return 0;
}

/* Emits walk points [s, e] (indices mod m) as one monotone curve. */
static int emit_run(hp_builder *b, size_t m, size_t s, size_t len, int forward, int32_t left,
                    int32_t right, uint32_t flags) {
    if (grow(&b->verts, &b->verts_cap, b->nverts + len, sizeof *b->verts) ||
        grow(&b->curves, &b->curves_cap, b->ncurves + 1, sizeof *b->curves))
        return HP_ENOMEM;
    bcurve *c = &b->curves[b->ncurves++];
    c->first = (uint32_t)b->nverts;
    c->count = (uint32_t)len;
    c->above = forward ? left : right;
    c->below = forward ? right : left;
    c->flags = flags;
    c->fold_first = c->fold_count = 0;
    for (size_t k = 0; k < len; k++) {
        size_t wi = (s + (forward ? k : len - 1 - k)) % m;
        b->verts[b->nverts++] = b->walk[wi];
    }
    /* covers of the walk's segments at the run's points, on the curve's own vertices */
    for (size_t k = 0; k < len; k++) {
        size_t wi = (s + k) % m;
        uint32_t cv = (uint32_t)(forward ? k : len - 1 - k); /* curve vertex of walk point */
        int rc = 0;
        /* the arriving segment ends at cv in a forward run and starts there in a backward one */
        if (b->cin[wi] && k > 0) rc = add_fold(b, c, cv, forward, b->cin[wi]);
        if (!rc && b->cout[wi] && k + 1 < len) rc = add_fold(b, c, cv, !forward, b->cout[wi]);
        if (rc) return rc;
    }
    return 0;
}

static int lexdir(const hp_vertex *a, const hp_vertex *b) {
    return hp_vert_cmp(a, b) < 0 ? 1 : -1;
}

static int add_walk(hp_builder *b, size_t m, int closed, int32_t left, int32_t right,
                    uint32_t flags) {
    size_t start = 0, nseg = closed ? m : m - 1;
    size_t ncurves = b->ncurves, nverts = b->nverts, nfolds = b->nfolds;
    if (closed) { /* start at a turning point so that no run wraps around */
        for (size_t i = 0; i < m; i++) {
            int din = lexdir(&b->walk[(i + m - 1) % m], &b->walk[i]);
            int dout = lexdir(&b->walk[i], &b->walk[(i + 1) % m]);
            if (din != dout) {
                start = i;
                break;
            }
        }
    }
    size_t i = 0;
    while (i < nseg) {
        int d = lexdir(&b->walk[(start + i) % m], &b->walk[(start + i + 1) % m]);
        size_t j = i + 1;
        while (j < nseg && lexdir(&b->walk[(start + j) % m], &b->walk[(start + j + 1) % m]) == d)
            j++;
        /* segments i .. j-1 form a run of points i .. j */
        int rc = emit_run(b, m, (start + i) % m, j - i + 1, d > 0, left, right, flags);
        if (rc) { /* none of the walk stays: a later finish must not see half a boundary */
            b->ncurves = ncurves, b->nverts = nverts, b->nfolds = nfolds;
            return rc;
        }
        i = j;
    }
    return 0;
}

int hp_builder_boundary_covers(hp_builder *b, const hp_vertex *pts, size_t n, int closed,
                               int32_t left, int32_t right, const int8_t *cover_in,
                               const int8_t *cover_out, char *err, size_t errlen) {
    if (left == HP_NONE && right == HP_NONE)
        return fail(err, errlen, HP_EINVAL, "a boundary needs a surface on at least one side");
    if (left == right)
        return fail(err, errlen, HP_EINVAL,
                    "surface %d on both sides of a boundary contradicts itself", left);
    if ((cover_in || cover_out) && left != HP_NONE && right != HP_NONE)
        return fail(err, errlen, HP_EINVAL, "a QI step (fold) needs a one-sided boundary");
    size_t m;
    int rc = load_walk(b, pts, n, closed, cover_in, cover_out, &m, err, errlen);
    if (rc) return rc;
    if (m < (closed ? 3u : 2u))
        return fail(err, errlen, HP_EINVAL, "a %s boundary needs at least %d distinct points",
                    closed ? "closed" : "open", closed ? 3 : 2);
    rc = add_walk(b, m, closed, left, right, 0);
    return rc ? fail(err, errlen, rc, "out of memory") : 0;
}

int hp_builder_boundary(hp_builder *b, const hp_vertex *pts, size_t n, int closed, int32_t left,
                        int32_t right, const int8_t *qi_step, char *err, size_t errlen) {
    if (!qi_step)
        return hp_builder_boundary_covers(b, pts, n, closed, left, right, NULL, NULL, err, errlen);
    /* a step along the walk covers the leaving segment (+) or the arriving one (-) */
    int8_t *cov = malloc(2 * (n ? n : 1));
    if (!cov) return fail(err, errlen, HP_ENOMEM, "out of memory");
    for (size_t i = 0; i < n; i++) {
        cov[i] = (int8_t)(qi_step[i] < 0 ? -qi_step[i] : 0);
        cov[n + i] = (int8_t)(qi_step[i] > 0 ? qi_step[i] : 0);
    }
    int rc = hp_builder_boundary_covers(b, pts, n, closed, left, right, cov, cov + n, err, errlen);
    free(cov);
    return rc;
}

int hp_builder_aux_covers(hp_builder *b, const hp_vertex *pts, size_t n, const int8_t *cover_in,
                          const int8_t *cover_out, char *err, size_t errlen) {
    size_t m;
    int rc = load_walk(b, pts, n, 0, cover_in, cover_out, &m, err, errlen);
    if (rc) return rc;
    if (m < 2) return fail(err, errlen, HP_EINVAL, "an auxiliary curve needs 2 distinct points");
    rc = add_walk(b, m, 0, HP_NONE, HP_NONE, HP_CURVE_AUX);
    return rc ? fail(err, errlen, rc, "out of memory") : 0;
}

int hp_builder_aux(hp_builder *b, const hp_vertex *pts, size_t n, char *err, size_t errlen) {
    return hp_builder_aux_covers(b, pts, n, NULL, NULL, err, errlen);
}

/* ---- finish ---- */

static int curve_cmp(const void *pa, const void *pb, void *ctx) {
    const hp_builder *bd = ctx;
    const bcurve *a = &bd->curves[*(const uint32_t *)pa], *c = &bd->curves[*(const uint32_t *)pb];
    uint32_t n = a->count < c->count ? a->count : c->count;
    for (uint32_t i = 0; i < n; i++) {
        const hp_vertex *u = &bd->verts[a->first + i], *v = &bd->verts[c->first + i];
        int k = hp_vert_cmp(u, v);
        if (k) return k;
        if (u->z != v->z) return u->z < v->z ? -1 : 1;
    }
    if (a->count != c->count) return a->count < c->count ? -1 : 1;
    if (a->above != c->above) return a->above < c->above ? -1 : 1;
    if (a->below != c->below) return a->below < c->below ? -1 : 1;
    return (a->flags > c->flags) - (a->flags < c->flags);
}

typedef struct segref {
    int32_t xmin, xmax;
    uint32_t curve, seg;
} segref;

static int segref_cmp(const void *pa, const void *pb) {
    const segref *a = pa, *b = pb;
    if (a->xmin != b->xmin) return a->xmin < b->xmin ? -1 : 1;
    if (a->curve != b->curve) return a->curve < b->curve ? -1 : 1;
    return (a->seg > b->seg) - (a->seg < b->seg);
}

/* Is p (on the line of segment a-b: orientation o == 0) strictly between its ends? */
static int inside(const hp_vertex *a, const hp_vertex *b, const hp_vertex *p, int o) {
    return o == 0 && hp_vert_cmp(a, p) < 0 && hp_vert_cmp(p, b) < 0;
}

/* Do two segments meet anywhere but at shared ends: crossing inside both, or an end of one
 * inside the other (a T-junction, or a collinear overlap that is not the same segment)? The
 * sweep would have to split a curve there, which it skips for a presplit component. */
static int meet_inside(const hp_vertex *a, const hp_vertex *b, const hp_vertex *c,
                       const hp_vertex *d) {
    hp_pt pc = hp_pt_of(c->x, c->y), pd = hp_pt_of(d->x, d->y);
    hp_pt pa = hp_pt_of(a->x, a->y), pb = hp_pt_of(b->x, b->y);
    int o1 = hp_orient(a, b, &pc), o2 = hp_orient(a, b, &pd);
    int o3 = hp_orient(c, d, &pa), o4 = hp_orient(c, d, &pb);
    return (o1 * o2 < 0 && o3 * o4 < 0) || inside(a, b, c, o1) || inside(a, b, d, o2) ||
           inside(c, d, a, o3) || inside(c, d, b, o4);
}

/* Sorted by xmin, each segment is tested against the ones overlapping it in x. */
/* Curves on the grid and x-monotone (lexicographically increasing): what the crossing test
 * below may assume, and what the validator demands anyway. */
static int monotone_on_grid(const hp_component *k) {
    for (uint32_t i = 0; i < k->ncurves; i++) {
        const hp_curve *c = &k->curves[i];
        if (c->first > k->nverts || c->count > k->nverts - c->first) return 0;
        for (uint32_t j = 0; j < c->count; j++) {
            const hp_vertex *v = &k->verts[c->first + j];
            if (v->x < -HP_GRID_MAX || v->x > HP_GRID_MAX || v->y < -HP_GRID_MAX ||
                v->y > HP_GRID_MAX || v->z < -HP_GRID_MAX || v->z > HP_GRID_MAX ||
                (j && hp_vert_cmp(v - 1, v) >= 0))
                return 0;
        }
    }
    return 1;
}

/* Lists of segment ids at the nodes of a segment tree over the compressed y coordinates. */
typedef struct ylist {
    uint32_t *a;
    uint32_t n, cap;
} ylist;

/* Bottom-up segment trees of any size (leaf y at node leaves + y, node i above 2i and 2i + 1):
 * right for a range written and a point read (cover) and a point written and a range read
 * (low). */
typedef struct ysweep {
    const segref *s;
    const int32_t *ymin, *ymax; /* per segment id, compressed */
    uint32_t leaves;            /* distinct y values */
    ylist *cover, *low;         /* 2 * leaves each */
} ysweep;

static int ylist_push(ylist *l, uint32_t id) {
    if (l->n == l->cap) {
        uint32_t cap = l->cap ? 2 * l->cap : 4;
        uint32_t *a = realloc(l->a, cap * sizeof *a);
        if (!a) return HP_ENOMEM;
        l->a = a;
        l->cap = cap;
    }
    l->a[l->n++] = id;
    return 0;
}

/* Calls fn for the segments of list l still reaching x = s[q].xmin (others leave the list). */
static int ylist_report(const ysweep *y, ylist *l, uint32_t q, hp_segment_pair_fn *fn, void *ctx) {
    const segref *s = y->s;
    for (uint32_t i = 0; i < l->n;) {
        uint32_t e = l->a[i];
        if (s[e].xmax < s[q].xmin) {
            l->a[i] = l->a[--l->n];
            continue;
        }
        i++;
        if (s[e].curve == s[q].curve) continue; /* x-monotone: only adjacent segments meet */
        int rc = fn(ctx, s[e].curve, s[e].seg, s[q].curve, s[q].seg);
        if (rc) return rc;
    }
    return 0;
}

/* Segment q against the earlier ones whose boxes meet its own: those whose y range holds q's
 * lowest y (a stab of the cover tree), and those whose lowest y lies above it, up to q's highest
 * (a range of the low tree). The two sets are disjoint. Then q joins both trees. */
static int ysweep_step(ysweep *y, uint32_t q, hp_segment_pair_fn *fn, void *ctx) {
    uint32_t lo = (uint32_t)y->ymin[q], hi = (uint32_t)y->ymax[q];
    for (uint32_t v = lo + y->leaves; v; v >>= 1) {
        int rc = ylist_report(y, &y->cover[v], q, fn, ctx);
        if (rc) return rc;
    }
    for (uint32_t l = lo + 1 + y->leaves, r = hi + 1 + y->leaves; l < r; l >>= 1, r >>= 1) {
        int rc = 0;
        if (l & 1) rc = ylist_report(y, &y->low[l++], q, fn, ctx);
        if (!rc && (r & 1)) rc = ylist_report(y, &y->low[--r], q, fn, ctx);
        if (rc) return rc;
    }
    for (uint32_t l = lo + y->leaves, r = hi + 1 + y->leaves; l < r; l >>= 1, r >>= 1) {
        if ((l & 1) && ylist_push(&y->cover[l++], q)) return HP_ENOMEM;
        if ((r & 1) && ylist_push(&y->cover[--r], q)) return HP_ENOMEM;
    }
    for (uint32_t v = lo + y->leaves; v > 1; v >>= 1) /* no range read starts at y 0: no root */
        if (ylist_push(&y->low[v], q)) return HP_ENOMEM;
    return 0;
}

static int cmp_i32(const void *pa, const void *pb) {
    int32_t a = *(const int32_t *)pa, b = *(const int32_t *)pb;
    return (a > b) - (a < b);
}

static int32_t y_rank(const int32_t *ys, size_t n, int32_t y) {
    size_t lo = 0, hi = n; /* the first >= y: present */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (ys[mid] < y)
            lo = mid + 1;
        else
            hi = mid;
    }
    return (int32_t)lo;
}

/* The pairs whose boxes meet: O((m + pairs) log m) time and O(m log m) memory, where the plain
 * loop over x overlaps costs as many steps as there are such pairs (every two of thousands of
 * stacked strips). s is sorted by xmin. */
static int pairs_by_boxes(const hp_component *k, const segref *s, size_t m, hp_segment_pair_fn *fn,
                          void *ctx) {
    int rc = HP_ENOMEM;
    ysweep y = {s, NULL, NULL, 1, NULL, NULL};
    int32_t *ys = malloc(2 * m * sizeof *ys), *ymin = malloc(m * sizeof *ymin),
            *ymax = malloc(m * sizeof *ymax);
    if (!ys || !ymin || !ymax) goto out;
    for (size_t i = 0; i < m; i++) {
        const hp_vertex *v = &k->verts[k->curves[s[i].curve].first + s[i].seg];
        ymin[i] = v[0].y < v[1].y ? v[0].y : v[1].y;
        ymax[i] = v[0].y < v[1].y ? v[1].y : v[0].y;
        ys[2 * i] = ymin[i];
        ys[2 * i + 1] = ymax[i];
    }
    qsort(ys, 2 * m, sizeof *ys, cmp_i32);
    size_t nu = 0;
    for (size_t i = 0; i < 2 * m; i++)
        if (nu == 0 || ys[nu - 1] != ys[i]) ys[nu++] = ys[i];
    for (size_t i = 0; i < m; i++) {
        ymin[i] = y_rank(ys, nu, ymin[i]);
        ymax[i] = y_rank(ys, nu, ymax[i]);
    }
    y.leaves = (uint32_t)nu;
    y.ymin = ymin;
    y.ymax = ymax;
    y.cover = calloc(2 * (size_t)y.leaves, sizeof *y.cover);
    y.low = calloc(2 * (size_t)y.leaves, sizeof *y.low);
    if (!y.cover || !y.low) goto out;
    rc = 0;
    for (size_t i = 0; i < m && !rc; i++) rc = ysweep_step(&y, (uint32_t)i, fn, ctx);
out:
    for (uint32_t v = 0; v < 2 * y.leaves; v++) {
        if (y.cover) free(y.cover[v].a);
        if (y.low) free(y.low[v].a);
    }
    free(y.cover);
    free(y.low);
    free(ys);
    free(ymin);
    free(ymax);
    return rc;
}

/* The pairs the plain loop would visit (s sorted by xmin: for each segment, the later ones that
 * start within its x range), counted up to just past `limit`. */
static size_t x_overlaps(const segref *s, size_t m, size_t limit) {
    size_t total = 0;
    for (size_t i = 0; i < m && total <= limit; i++) {
        size_t lo = i + 1, hi = m; /* the first later segment starting beyond s[i].xmax */
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (s[mid].xmin <= s[i].xmax)
                lo = mid + 1;
            else
                hi = mid;
        }
        total += lo - i - 1;
    }
    return total;
}

/* The trees pay for themselves only where the plain loop would visit many pairs per segment. */
#define PAIRS_PER_SEGMENT_PLAIN 16

int hp_component_segment_pairs(const hp_component *k, hp_segment_pair_fn *fn, void *ctx) {
    size_t ns = 0;
    for (uint32_t i = 0; i < k->ncurves; i++) ns += k->curves[i].count ? k->curves[i].count - 1 : 0;
    segref *s = malloc((ns + 1) * sizeof *s);
    if (!s) return HP_ENOMEM;
    size_t m = 0;
    for (uint32_t i = 0; i < k->ncurves; i++)
        for (uint32_t j = 0; j + 1 < k->curves[i].count && !(k->curves[i].flags & HP_CURVE_AUX);
             j++) {
            const hp_vertex *v = &k->verts[k->curves[i].first + j];
            s[m++] = (segref){v[0].x, v[1].x, i, j};
        }
    qsort(s, m, sizeof *s, segref_cmp);
    int rc = 0;
    if (x_overlaps(s, m, PAIRS_PER_SEGMENT_PLAIN * m) > PAIRS_PER_SEGMENT_PLAIN * m) {
        rc = pairs_by_boxes(k, s, m, fn, ctx);
    } else {
        for (size_t i = 0; i < m && !rc; i++)
            for (size_t j = i + 1; j < m && s[j].xmin <= s[i].xmax && !rc; j++)
                if (s[j].curve != s[i].curve) /* x-monotone: only adjacent segments meet */
                    rc = fn(ctx, s[i].curve, s[i].seg, s[j].curve, s[j].seg);
    }
    free(s);
    return rc;
}

static int pair_meets(void *ctx, uint32_t ci, uint32_t si, uint32_t cj, uint32_t sj) {
    const hp_component *k = ctx;
    const hp_vertex *a = &k->verts[k->curves[ci].first + si];
    const hp_vertex *c = &k->verts[k->curves[cj].first + sj];
    return meet_inside(a, a + 1, c, c + 1);
}

int hp_component_presplit(const hp_component *k) {
    if (!monotone_on_grid(k)) return 0;
    int rc = hp_component_segment_pairs(k, pair_meets, (void *)k);
    return rc == HP_ENOMEM ? rc : rc == 0;
}

int hp_builder_finish(hp_builder *b, hp_component **out, char *err, size_t errlen) {
    *out = NULL;
    size_t nc = b->ncurves, nv = b->nverts, nf = b->nfolds, nl = strlen(b->name) + 1;
    uint32_t *order = malloc((nc + 1) * sizeof *order);
    size_t size = sizeof(hp_component) + nc * sizeof(hp_curve) + nv * sizeof(hp_vertex) +
                  nf * sizeof(hp_fold) + nv * sizeof(hp_vevent) + nl + 16;
    char *blk = calloc(1, size);
    if (!order || !blk) {
        free(order);
        free(blk);
        return fail(err, errlen, HP_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < nc; i++) order[i] = (uint32_t)i;
    qsort_r(order, nc, sizeof *order, curve_cmp, b);

    hp_component *k = (hp_component *)blk;
    hp_curve *curves = (hp_curve *)(k + 1);
    hp_vertex *verts = (hp_vertex *)(curves + nc);
    hp_fold *folds = (hp_fold *)(verts + nv);
    hp_vevent *events = (hp_vevent *)(folds + nf);
    char *name = (char *)(events + nv);
    memcpy(name, b->name, nl);
    uint32_t vo = 0, fo = 0;
    for (size_t i = 0; i < nc; i++) {
        const bcurve *c = &b->curves[order[i]];
        curves[i] = (hp_curve){vo, c->count, c->above, c->below, c->flags, fo, c->fold_count};
        memcpy(verts + vo, b->verts + c->first, c->count * sizeof *verts);
        vo += c->count;
        for (uint32_t f = 0; f < c->fold_count; f++) {
            folds[fo] = b->folds[c->fold_first + f];
            folds[fo++].curve = (uint32_t)i;
        }
        fo = curves[i].fold_first + sort_folds(folds + curves[i].fold_first, c->fold_count);
        curves[i].fold_count = fo - curves[i].fold_first;
    }
    free(order);
    k->name = name;
    k->curves = curves;
    k->verts = verts;
    k->folds = folds;
    k->ncurves = (uint32_t)nc;
    k->nverts = (uint32_t)nv;
    k->nfolds = fo;
    hp_component_bbox(k);
    /* out of memory (HP_ENOMEM) gives no flag: the sweep then tests every pair */
    k->flags = hp_component_presplit(k) == 1 ? HP_COMP_PRESPLIT : 0;
    /* and no event list: a render then merges the curves themselves */
    if (hp_component_events(k, events) == 0) {
        k->events = events;
        k->nevents = (uint32_t)hp_component_nevents(k);
    }
    *out = k;
    return 0;
}

void hp_component_free(hp_component *c) {
    free(c);
}
