/*
 * preprocess.c - one closed mesh in one view -> a renderer component (see hp_preprocess.h).
 *
 * Boundary loops: an edge of a front-facing triangle whose twin is not front-facing, oriented
 * with its triangle on the left. The loop continues at the far vertex by turning through the
 * fan of front-facing triangles around it until the next boundary edge; the fan's projected
 * angle tells a fold: more than a full turn means the sheet overlaps itself next to the vertex,
 * and the lap nearer the viewer covers the boundary piece of the other lap (QI step +1 if the
 * leaving piece is covered, -1 if the arriving one is).
 *
 * Auxiliary curves: from one vertex of each loop straight to its core point (inside the solid,
 * so behind the front sheet, which is the renderer's junction rule) and along the core tree to
 * its root or to a core point an earlier loop already reached; extra core points (the palm's
 * hubs) are joined to the root. A finger is joined to the palm by one segment through free space
 * between a finger loop vertex and a palm loop vertex that leaves both outside their sheets in
 * projection and meets neither mesh. A finger with a single loop and such a link needs no core
 * path (the link alone joins the loop to the rest), so it gets none: a core path crosses the
 * other parts' boundaries in many poses, and every crossing is work for every render.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_preprocess.h"
#include "hp_simplify.h"

#define TAU 6.283185307179586

/*
 * A triangle counts as front-facing only when its normal's z component exceeds this fraction of
 * its length: a triangle within about a twentieth of a degree of edge-on is culled. Rounded onto
 * the grid, such slivers can fold over their neighbours with no consistent depth order; culling
 * them moves the silhouette inward by well under a pixel of any image size the system uses.
 */
#ifndef HP_PRE_MIN_FACING
#define HP_PRE_MIN_FACING 0.001
#endif

static int fail(char *err, size_t errlen, int code, const char *msg, const char *name) {
    if (err && errlen) snprintf(err, errlen, "%s: %s", name ? name : "mesh", msg);
    return code;
}

typedef struct ekey {
    uint64_t key;
    uint32_t idx;
} ekey;

static int ekey_cmp(const void *a, const void *b) {
    uint64_t x = ((const ekey *)a)->key, y = ((const ekey *)b)->key;
    return (x > y) - (x < y);
}

int hp_pre_topo_build(const hp_mesh *m, hp_pre_topo *out, char *err, size_t errlen) {
    memset(out, 0, sizeof *out);
    size_t ne = 3 * (size_t)m->nt;
    ekey *k = malloc((ne + 1) * sizeof *k);
    out->twin = malloc((ne + 1) * sizeof *out->twin);
    if (!k || !out->twin) {
        free(k);
        hp_pre_topo_free(out);
        return fail(err, errlen, HP_ENOMEM, "out of memory", NULL);
    }
    for (uint32_t t = 0; t < m->nt; t++)
        for (int e = 0; e < 3; e++) {
            uint64_t a = m->tri[3 * t + e], b = m->tri[3 * t + (e + 1) % 3];
            k[3 * t + e] = (ekey){a << 32 | b, 3 * t + (uint32_t)e};
        }
    qsort(k, ne, sizeof *k, ekey_cmp);
    for (size_t i = 0; i < ne; i++) {
        uint32_t idx = k[i].idx, t = idx / 3, e = idx % 3;
        uint64_t a = m->tri[3 * t + e], b = m->tri[3 * t + (e + 1) % 3];
        ekey want = {b << 32 | a, 0};
        ekey *hit = bsearch(&want, k, ne, sizeof *k, ekey_cmp);
        if (!hit) {
            free(k);
            hp_pre_topo_free(out);
            return fail(err, errlen, HP_EINVAL, "mesh is not closed (an edge has no twin)", NULL);
        }
        out->twin[idx] = hit->idx;
    }
    free(k);
    out->nt = m->nt;
    out->nv = m->nv;
    return 0;
}

void hp_pre_topo_free(hp_pre_topo *t) {
    if (!t) return;
    free(t->twin);
    t->twin = NULL;
}

/* A coordinate beyond the grid (or NaN) becomes one the builder refuses: converted as it is, it
 * would wrap around onto the grid. */
static int32_t quantise(double mm) {
    double s = mm * HP_MODEL_SCALE;
    return fabs(s) <= (double)HP_GRID_MAX + 1 ? (int32_t)lround(s) : INT32_MAX;
}

void hp_pre_quantise(const double *rot, const double p[3], hp_vertex *out) {
    double v[3];
    for (int i = 0; i < 3; i++)
        v[i] = rot ? rot[3 * i] * p[0] + rot[3 * i + 1] * p[1] + rot[3 * i + 2] * p[2] : p[i];
    out->x = quantise(v[0]);
    out->y = quantise(v[1]);
    out->z = quantise(v[2]);
}

/* ---- the boundary ---- */

typedef struct ctx {
    const hp_pre_input *in;
    const hp_mesh *m;
    hp_vertex *q;                 /* quantised view-space vertices */
    uint8_t *front;               /* per triangle */
    uint8_t *visited;             /* per triangle edge */
    uint32_t *loop_v;             /* vertices of the loop being chained */
    int8_t *loop_cin, *loop_cout; /* covers of the arriving and leaving edge at each of them */
    size_t loop_cap;
} ctx;

static inline uint32_t tv(const ctx *c, uint32_t t, uint32_t e) {
    return c->m->tri[3 * t + e % 3];
}

static int is_boundary(const ctx *c, uint32_t h) {
    return c->front[h / 3] && !c->front[c->in->topo->twin[h] / 3];
}

static double angle_at(const ctx *c, uint32_t v, uint32_t a, uint32_t b) {
    double ax = (double)c->q[a].x - c->q[v].x, ay = (double)c->q[a].y - c->q[v].y;
    double bx = (double)c->q[b].x - c->q[v].x, by = (double)c->q[b].y - c->q[v].y;
    return atan2(fabs(ax * by - ay * bx), ax * bx + ay * by);
}

/* z gradient of triangle t's plane in view space (grid units). */
static void zgrad(const ctx *c, uint32_t t, double g[2]) {
    const hp_vertex *a = &c->q[tv(c, t, 0)], *b = &c->q[tv(c, t, 1)], *d = &c->q[tv(c, t, 2)];
    double ux = b->x - a->x, uy = b->y - a->y, uz = b->z - a->z;
    double vx = d->x - a->x, vy = d->y - a->y, vz = d->z - a->z;
    double det = ux * vy - uy * vx;
    g[0] = det ? (uz * vy - uy * vz) / det : 0;
    g[1] = det ? (ux * vz - uz * vx) / det : 0;
}

/*
 * The fan of boundary edge h (u -> v): the front-facing triangles around v from h's triangle,
 * turning clockwise, to the next boundary edge. Records each triangle with the sweep angles it
 * spans (measured clockwise from the direction v -> u) and returns the next boundary edge.
 */
typedef struct fan_tri {
    uint32_t t;
    double s0, s1;
} fan_tri;

typedef struct fans {
    fan_tri *tri;
    size_t n, cap;
    uint32_t *first, *count, *next; /* per boundary edge (triangle edge index) */
} fans;

static int walk_fan(ctx *c, fans *f, uint32_t h) {
    const uint32_t *twin = c->in->topo->twin;
    uint32_t t = h / 3, e = h % 3, v = tv(c, t, e + 1);
    double s = 0;
    f->first[h] = (uint32_t)f->n;
    for (;;) {
        if (f->n == f->cap) {
            f->cap = f->cap ? 2 * f->cap : 1024;
            fan_tri *nt = realloc(f->tri, f->cap * sizeof *nt);
            if (!nt) return HP_ENOMEM;
            f->tri = nt;
        }
        uint32_t x = tv(c, t, e), w = tv(c, t, e + 2);
        double a = angle_at(c, v, x, w);
        f->tri[f->n++] = (fan_tri){t, s, s + a};
        s += a;
        uint32_t tw = twin[3 * t + (e + 1) % 3];
        if (!c->front[tw / 3] || f->n - f->first[h] > c->m->nt) break;
        t = tw / 3;
        e = tw % 3;
    }
    f->count[h] = (uint32_t)(f->n - f->first[h]);
    f->next[h] = 3 * t + (e + 1) % 3;
    return 0;
}

static double dir_angle(const ctx *c, uint32_t from, uint32_t to) {
    return atan2((double)c->q[to].y - c->q[from].y, (double)c->q[to].x - c->q[from].x);
}

/*
 * Cover of a boundary edge at vertex v: the number of front-facing triangles of the fans at v
 * (other passages of the boundary through v, or the second lap of the edge's own fan where it
 * sweeps more than a full turn) that lie across the edge's direction and in front of the edge.
 * All those planes pass through v, so the nearer one rises faster along the edge. The edge's
 * own triangle only touches its direction and is excluded.
 */
static int piece_cover(const ctx *c, const fans *f, const uint32_t *pass, uint32_t npass,
                       uint32_t v, uint32_t far, uint32_t own) {
    double ex = (double)c->q[far].x - c->q[v].x, ey = (double)c->q[far].y - c->q[v].y;
    double len = sqrt(ex * ex + ey * ey);
    if (len == 0) return 0;
    double dx = ex / len, dy = ey / len, phi = atan2(ey, ex);
    double edge_rate = ((double)c->q[far].z - c->q[v].z) / len, g[2];
    int cover = 0;
    for (uint32_t k = 0; k < npass; k++) {
        uint32_t h = pass[k];
        uint32_t u = tv(c, h / 3, h % 3);
        double d = fmod(dir_angle(c, v, u) - phi, TAU);
        if (d < 0) d += TAU;
        for (uint32_t i = 0; i < f->count[h]; i++) {
            const fan_tri *ft = &f->tri[f->first[h] + i];
            if (ft->t == own) continue;
            int across = 0;
            for (double dd = d; dd < ft->s1; dd += TAU)
                if (dd > ft->s0 + 1e-12 && dd < ft->s1 - 1e-12) across = 1;
            if (!across) continue;
            zgrad(c, ft->t, g);
            if (g[0] * dx + g[1] * dy > edge_rate) cover++;
        }
    }
    return cover;
}

typedef struct vpass {
    uint32_t v, h;
} vpass;

static int vpass_cmp(const void *a, const void *b) {
    const vpass *x = a, *y = b;
    if (x->v != y->v) return x->v < y->v ? -1 : 1;
    return (x->h > y->h) - (x->h < y->h);
}

/* Computes the fans of all boundary edges and, per edge h, the covers of h and of next[h] at
 * their shared vertex. */
static int compute_covers(ctx *c, fans *f, int8_t *cin, int8_t *cout, hp_pre_stats *st) {
    uint32_t ne = 3 * c->m->nt;
    size_t np = 0;
    vpass *vp = malloc((ne + 1) * sizeof *vp);
    if (!vp) return HP_ENOMEM;
    for (uint32_t h = 0; h < ne; h++) {
        if (!is_boundary(c, h)) continue;
        if (walk_fan(c, f, h)) {
            free(vp);
            return HP_ENOMEM;
        }
        vp[np++] = (vpass){tv(c, h / 3, h % 3 + 1), h};
    }
    qsort(vp, np, sizeof *vp, vpass_cmp);
    uint32_t *pass = malloc((np + 1) * sizeof *pass);
    if (!pass) {
        free(vp);
        return HP_ENOMEM;
    }
    for (size_t i = 0; i < np;) {
        size_t j = i;
        while (j < np && vp[j].v == vp[i].v) j++;
        uint32_t n = (uint32_t)(j - i), v = vp[i].v;
        for (uint32_t k = 0; k < n; k++) pass[k] = vp[i + k].h;
        for (uint32_t k = 0; k < n; k++) {
            uint32_t h = pass[k], nx = f->next[h];
            const fan_tri *ft = &f->tri[f->first[h]];
            double sweep = ft[f->count[h] - 1].s1;
            int a = piece_cover(c, f, pass, n, v, tv(c, h / 3, h % 3), ft[0].t);
            int b = piece_cover(c, f, pass, n, v, tv(c, nx / 3, nx % 3 + 1), ft[f->count[h] - 1].t);
            cin[h] = (int8_t)(a > 127 ? 127 : a);
            cout[h] = (int8_t)(b > 127 ? 127 : b);
            if (sweep > TAU + 1e-9) st->folds++;
        }
        i = j;
    }
    free(pass);
    free(vp);
    return 0;
}

/* ---- auxiliary curves ---- */

static int inside_wedge(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t dx, int64_t dy) {
    /* strictly inside the counter-clockwise wedge from a to b, or on one of its rays */
    int64_t ad = ax * dy - ay * dx, db = dx * by - dy * bx, ab = ax * by - ay * bx;
    if (ad == 0 && ax * dx + ay * dy > 0) return 1;
    if (db == 0 && bx * dx + by * dy > 0) return 1;
    if (ab > 0) return ad > 0 && db > 0;
    return ad > 0 || db > 0;
}

/* Whether direction d leaves vertex v outside the sheet left of prev -> v -> next. */
static int outside_sheet(const hp_vertex *v, const hp_vertex *prev, const hp_vertex *next,
                         int64_t dx, int64_t dy) {
    int64_t ox = (int64_t)next->x - v->x, oy = (int64_t)next->y - v->y;
    int64_t ix = (int64_t)prev->x - v->x, iy = (int64_t)prev->y - v->y;
    return !inside_wedge(ox, oy, ix, iy, dx, dy);
}

static void to_view(const double *rot, const double *p, double out[3]) {
    for (int i = 0; i < 3; i++)
        out[i] = rot ? rot[3 * i] * p[0] + rot[3 * i + 1] * p[1] + rot[3 * i + 2] * p[2] : p[i];
}

/*
 * Where segment p + t (q - p), t in (0, 1), crosses triangle t of mesh m (view space, mm): the
 * parameter, or -1; *front tells whether the triangle faces the viewer.
 */
static double seg_tri(const hp_mesh *m, const double *rot, uint32_t t, const double p[3],
                      const double d[3], int *front) {
    double a[3], b[3], c[3];
    to_view(rot, &m->v[3 * m->tri[3 * t]], a);
    to_view(rot, &m->v[3 * m->tri[3 * t + 1]], b);
    to_view(rot, &m->v[3 * m->tri[3 * t + 2]], c);
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double h[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2],
                   d[0] * e2[1] - d[1] * e2[0]};
    double det = e1[0] * h[0] + e1[1] * h[1] + e1[2] * h[2];
    if (fabs(det) < 1e-12) return -1;
    double f = 1 / det, s[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double u = f * (s[0] * h[0] + s[1] * h[1] + s[2] * h[2]);
    if (u < -1e-9 || u > 1 + 1e-9) return -1;
    double qq[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2],
                    s[0] * e1[1] - s[1] * e1[0]};
    double v = f * (d[0] * qq[0] + d[1] * qq[1] + d[2] * qq[2]);
    if (v < -1e-9 || u + v > 1 + 1e-9) return -1;
    *front = e1[0] * e2[1] - e1[1] * e2[0] > 0;
    double tt = f * (e2[0] * qq[0] + e2[1] * qq[1] + e2[2] * qq[2]);
    return tt > 0 && tt < 1 ? tt : -1;
}

/* Does segment p-q (view space, mm) pass through a triangle of mesh m (away from its ends)? */
static int seg_hits_mesh(const hp_mesh *m, const double *rot, const double p[3],
                         const double q[3]) {
    double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    int front;
    for (uint32_t t = 0; t < m->nt; t++) {
        double tt = seg_tri(m, rot, t, p, d, &front);
        if (tt > 1e-4 && tt < 1 - 1e-4) return 1;
    }
    return 0;
}

/* Whether segment p-q (view space) meets any obstacle solid; a bounding sphere per obstacle
 * (centre and radius of its vertices, rotation-invariant) skips the distant ones. */
static int seg_hits_obstacles(const hp_pre_input *in, const double p[3], const double q[3]) {
    for (uint32_t k = 0; k < in->nobstacles; k++) {
        const hp_mesh *m = in->obstacles[k];
        double c[3] = {0, 0, 0}, r2 = 0;
        for (uint32_t i = 0; i < m->nv; i++)
            for (int j = 0; j < 3; j++) c[j] += m->v[3 * i + j] / m->nv;
        for (uint32_t i = 0; i < m->nv; i++) {
            double dx = m->v[3 * i] - c[0], dy = m->v[3 * i + 1] - c[1],
                   dz = m->v[3 * i + 2] - c[2];
            if (dx * dx + dy * dy + dz * dz > r2) r2 = dx * dx + dy * dy + dz * dz;
        }
        double cv[3];
        to_view(in->rot, c, cv);
        /* distance from the centre to the segment */
        double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]},
               w[3] = {cv[0] - p[0], cv[1] - p[1], cv[2] - p[2]};
        double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        double t = dd > 0 ? (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd : 0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double e[3] = {p[0] + t * d[0] - cv[0], p[1] + t * d[1] - cv[1], p[2] + t * d[2] - cv[2]};
        if (e[0] * e[0] + e[1] * e[1] + e[2] * e[2] > r2 * 1.0001 + 1e-9) continue;
        if (seg_hits_mesh(m, in->rot, p, q)) return 1;
    }
    return 0;
}

typedef struct hit {
    double t;
    int front; /* the triangle faces the viewer */
} hit;

/* Every crossing of segment p-q (view space) with mesh m, by parameter along the segment. */
static int seg_all_hits(const hp_mesh *m, const double *rot, const double p[3], const double q[3],
                        hit *out, int max) {
    double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    int n = 0, front;
    for (uint32_t t = 0; t < m->nt; t++) {
        double tt = seg_tri(m, rot, t, p, d, &front);
        if (tt < 0) continue;
        if (n == max) return -1;
        out[n++] = (hit){tt, front};
    }
    return n;
}

/*
 * A link through the solids, for a finger drawn inside the palm's silhouette (no link between
 * the two boundaries leaves both outside their sheets then): the straight line from the
 * finger's core root to the palm's hub for this finger, leaving the finger once and entering the
 * palm once. Where it passes a front-facing face, the segment behind that face is covered by it:
 * the QI step the renderer takes as the auxiliary curve's cover at that vertex.
 */
static int through_link_from(hp_builder *b, const hp_pre_input *in, uint32_t from,
                             const double *target, char *err, size_t errlen) {
    double r[3], hub[3];
    to_view(in->rot, &in->core[3 * from], r);
    to_view(in->rot, target, hub);
    hit hf[4], hp[4];
    int nf = seg_all_hits(in->mesh, in->rot, r, hub, hf, 4);
    int np = seg_all_hits(in->anchor_mesh, in->rot, r, hub, hp, 4);
    if (nf != 1 || np != 1 || hf[0].t >= hp[0].t || seg_hits_obstacles(in, r, hub))
        return HP_ECONNECT;
    double xf[3], xp[3];
    for (int k = 0; k < 3; k++) {
        xf[k] = r[k] + hf[0].t * (hub[k] - r[k]);
        xp[k] = r[k] + hp[0].t * (hub[k] - r[k]);
    }
    hp_vertex pts[4];
    const double *pp[4] = {r, xf, xp, hub};
    for (int k = 0; k < 4; k++) hp_pre_quantise(NULL, pp[k], &pts[k]);
    for (int k = 0; k < 3; k++)
        if (pts[k].x == pts[k + 1].x && pts[k].y == pts[k + 1].y) return HP_ECONNECT;
    /* leaving the finger through its front covers the part inside; entering the palm, the part
     * inside the palm */
    int8_t cin[4] = {0, (int8_t)hf[0].front, 0, 0}, cout[4] = {0, 0, (int8_t)hp[0].front, 0};
    return hp_builder_aux_covers(b, pts, 4, cin, cout, err, errlen);
}

/* Tries the link from the core's root, then from the next core points towards the tip (every
 * one of them is on the core path that the loops' auxiliary curves reach), to each target in
 * turn: seen along the finger, root, hub and palm centre line up and project to a point. */
static int add_through_link(hp_builder *b, const hp_pre_input *in, int32_t *hub, char *err,
                            size_t errlen) {
    uint32_t k = 0;
    while (k < in->ncore && in->core_parent[k] >= 0) k++;
    for (int tries = 0; k < in->ncore && tries < 8; tries++) {
        for (uint32_t h = 0; h < in->nanchor_hubs; h++) {
            int rc = through_link_from(b, in, k, &in->anchor_hubs[3 * h], err, errlen);
            *hub = (int32_t)h;
            if (rc != HP_ECONNECT) return rc;
        }
        uint32_t child = 0; /* the core point whose parent is k */
        while (child < in->ncore && in->core_parent[child] != (int32_t)k) child++;
        k = child;
    }
    return HP_ECONNECT;
}

typedef struct cand {
    double d2;
    uint32_t loopv; /* index into the anchor list of this component */
    uint32_t anchor;
} cand;

/* Nearest first; equal distances in the order they were listed, so that the chosen link does not
 * depend on whether the C library's qsort is stable. */
static int cand_cmp(const void *a, const void *b) {
    const cand *p = a, *q = b;
    if (p->d2 != q->d2) return (p->d2 > q->d2) - (p->d2 < q->d2);
    if (p->loopv != q->loopv) return p->loopv < q->loopv ? -1 : 1;
    return (p->anchor > q->anchor) - (p->anchor < q->anchor);
}

/* ---- driver ---- */

typedef struct core_start {
    hp_vertex v;   /* the loop vertex the path leaves from */
    uint32_t core; /* its core point */
} core_start;

static int add_core_path(hp_builder *b, const hp_pre_input *in, const hp_vertex *start,
                         uint32_t core, uint8_t *used, char *err, size_t errlen) {
    hp_vertex path[512];
    size_t n = 0;
    if (start) path[n++] = *start;
    for (uint32_t k = core;; k = (uint32_t)in->core_parent[k]) {
        if (n == 512) return fail(err, errlen, HP_EINVAL, "core path too long", in->name);
        hp_pre_quantise(in->rot, &in->core[3 * k], &path[n++]);
        if (used[k] || in->core_parent[k] < 0) break;
        used[k] = 1;
    }
    if (n < 2) return 0;
    return hp_builder_aux(b, path, n, err, errlen);
}

/* Leaves out the loop's points that the simplification drops, from every per-point array. */
static int simplify_loop(ctx *c, hp_vertex *pts, size_t *n, int32_t tol, hp_pre_stats *st) {
    if (tol <= 0) return 0;
    uint8_t *fold = malloc(*n + 1);
    uint32_t *keep = malloc((*n + 1) * sizeof *keep);
    size_t m = 0;
    int rc = fold && keep ? 0 : HP_ENOMEM;
    for (size_t i = 0; !rc && i < *n; i++) fold[i] = c->loop_cin[i] || c->loop_cout[i];
    if (!rc) rc = hp_simplify_loop(pts, *n, fold, tol, keep, &m);
    for (size_t k = 0; !rc && k < m; k++) { /* keep[] increases: compaction in place */
        pts[k] = pts[keep[k]];
        c->loop_v[k] = c->loop_v[keep[k]];
        c->loop_cin[k] = c->loop_cin[keep[k]];
        c->loop_cout[k] = c->loop_cout[keep[k]];
    }
    if (!rc) {
        st->dropped += (uint32_t)(*n - m);
        *n = m;
    }
    free(fold);
    free(keep);
    return rc;
}

static int renders_alone(const hp_component *k, int32_t surface);

/* A component whose own boundaries meet is split there (hp_component_split), so that no render
 * has to find those crossings again; the split one replaces it only if it renders alone. */
static int presplit(hp_component **k, const hp_pre_input *in, hp_pre_stats *st, char *err,
                    size_t errlen) {
    hp_component *s = NULL;
    if (hp_component_split(*k, &s)) return fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
    if (!s) return 0;
    int alone = renders_alone(s, in->surface);
    if (alone < 0) {
        hp_component_free(s);
        return fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
    }
    if (!alone) {
        hp_component_free(s);
        return 0;
    }
    st->split_vertices += s->nverts - (*k)->nverts;
    hp_component_free(*k);
    *k = s;
    return 0;
}

static int preprocess_once(const hp_pre_input *in, int32_t tol, hp_component **out,
                           hp_pre_anchor **anchors_out, uint32_t *nanchors_out, hp_pre_stats *stats,
                           char *err, size_t errlen) {
    const hp_mesh *m = in->mesh;
    hp_pre_stats st = {0};
    st.through_hub = -1;
    ctx c = {in, m, NULL, NULL, NULL, NULL, NULL, NULL, 0};
    hp_builder *b = hp_builder_new(in->name);
    hp_pre_anchor *anc = NULL;
    uint8_t *used = NULL;
    core_start *pend = NULL; /* each loop's start of its core path */
    size_t nanc = 0, anc_cap = 0, npend = 0, pend_cap = 0;
    int rc = 0;
    *out = NULL;
    if (anchors_out) *anchors_out = NULL;
    c.q = malloc((m->nv + 1) * sizeof *c.q);
    c.front = calloc(m->nt + 1, 1);
    c.visited = calloc(3 * (size_t)m->nt + 1, 1);
    used = calloc(in->ncore + 1, 1);
    if (!b || !c.q || !c.front || !c.visited || !used) {
        rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
        goto done;
    }
    for (uint32_t i = 0; i < m->nv; i++) hp_pre_quantise(in->rot, &m->v[3 * i], &c.q[i]);
    for (uint32_t t = 0; t < m->nt; t++) {
        const hp_vertex *a = &c.q[tv(&c, t, 0)], *p = &c.q[tv(&c, t, 1)], *d = &c.q[tv(&c, t, 2)];
        int64_t area = ((int64_t)p->x - a->x) * ((int64_t)d->y - a->y) -
                       ((int64_t)p->y - a->y) * ((int64_t)d->x - a->x);
        /* clearly front-facing only: a nearly edge-on triangle is culled, since rounding onto
         * the grid could fold it over its neighbours with no consistent depth order */
        double ux = (double)p->x - a->x, uy = (double)p->y - a->y, uz = (double)p->z - a->z;
        double vx = (double)d->x - a->x, vy = (double)d->y - a->y, vz = (double)d->z - a->z;
        double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        double len = sqrt(nx * nx + ny * ny + nz * nz);
        c.front[t] = area > 0 && nz > HP_PRE_MIN_FACING * len;
        st.front += c.front[t];
    }

    fans fn = {0};
    int8_t *ecin = calloc(3 * (size_t)m->nt + 1, 1), *ecout = calloc(3 * (size_t)m->nt + 1, 1);
    fn.first = malloc((3 * (size_t)m->nt + 1) * sizeof *fn.first);
    fn.count = calloc(3 * (size_t)m->nt + 1, sizeof *fn.count);
    fn.next = malloc((3 * (size_t)m->nt + 1) * sizeof *fn.next);
    if (!ecin || !ecout || !fn.first || !fn.count || !fn.next ||
        compute_covers(&c, &fn, ecin, ecout, &st)) {
        rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
        goto loops_done;
    }
    for (uint32_t h0 = 0; h0 < 3 * m->nt; h0++) {
        if (c.visited[h0] || !is_boundary(&c, h0)) continue;
        size_t n = 0;
        uint32_t h = h0;
        do {
            if (c.visited[h] || n > 3 * (size_t)m->nt) {
                rc = fail(err, errlen, HP_EINTERNAL, "boundary chain does not close", in->name);
                goto loops_done;
            }
            c.visited[h] = 1;
            if (n + 1 > c.loop_cap) {
                size_t cap = c.loop_cap ? 2 * c.loop_cap : 256;
                uint32_t *lv = realloc(c.loop_v, cap * sizeof *c.loop_v);
                if (lv) c.loop_v = lv; /* each kept as soon as it moved, so cleanup frees it */
                int8_t *ci = lv ? realloc(c.loop_cin, cap) : NULL;
                if (ci) c.loop_cin = ci;
                int8_t *co = ci ? realloc(c.loop_cout, cap) : NULL;
                if (!co) {
                    rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
                    goto loops_done;
                }
                c.loop_cout = co;
                c.loop_cap = cap;
            }
            c.loop_v[n] = tv(&c, h / 3, h % 3 + 1); /* the far vertex of h */
            c.loop_cin[n] = ecin[h];
            c.loop_cout[n++] = ecout[h];
            h = fn.next[h];
        } while (h != h0);
        st.loops++;
        hp_vertex *pts = malloc(n * sizeof *pts);
        if (!pts) {
            rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
            goto loops_done;
        }
        for (size_t i = 0; i < n; i++) pts[i] = c.q[c.loop_v[i]];
        if (simplify_loop(&c, pts, &n, tol, &st)) {
            free(pts);
            rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
            goto loops_done;
        }
        rc = hp_builder_boundary_covers(b, pts, n, 1, in->surface, HP_NONE, c.loop_cin, c.loop_cout,
                                        err, errlen);
        /* anchors: loop vertices distinct from both neighbours, with no fold */
        for (size_t i = 0; !rc && i < n; i++) {
            const hp_vertex *pv = &pts[(i + n - 1) % n], *v = &pts[i], *nv = &pts[(i + 1) % n];
            if (c.loop_cin[i] || c.loop_cout[i] || (pv->x == v->x && pv->y == v->y) ||
                (nv->x == v->x && nv->y == v->y))
                continue;
            if (nanc == anc_cap) {
                anc_cap = anc_cap ? 2 * anc_cap : 256;
                hp_pre_anchor *na = realloc(anc, anc_cap * sizeof *anc);
                if (!na) {
                    rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
                    break;
                }
                anc = na;
            }
            anc[nanc++] = (hp_pre_anchor){*v, *pv, *nv};
        }
        /* this loop's link to the core, from its first usable vertex */
        if (!rc && in->core && in->ncore) {
            for (size_t i = 0; i < n; i++) {
                const hp_vertex *pv = &pts[(i + n - 1) % n], *v = &pts[i], *nv = &pts[(i + 1) % n];
                if (c.loop_cin[i] || c.loop_cout[i] || (pv->x == v->x && pv->y == v->y) ||
                    (nv->x == v->x && nv->y == v->y))
                    continue;
                hp_vertex cq;
                uint32_t core = in->vertex_core[c.loop_v[i]];
                hp_pre_quantise(in->rot, &in->core[3 * core], &cq);
                if (cq.x == v->x && cq.y == v->y) continue;
                if (npend == pend_cap) {
                    pend_cap = pend_cap ? 2 * pend_cap : 8;
                    core_start *np = realloc(pend, pend_cap * sizeof *pend);
                    if (!np) {
                        rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
                        break;
                    }
                    pend = np;
                }
                pend[npend++] = (core_start){*v, core};
                break;
            }
        }
        free(pts);
        if (rc) goto loops_done;
    }
loops_done:
    free(ecin);
    free(ecout);
    free(fn.tri);
    free(fn.first);
    free(fn.count);
    free(fn.next);
    if (rc) goto done;
    /* A lone loop needs no core path unless hubs are to be joined to it: nothing else reaches
     * its core (a finger's link through free space joins the loop itself; one through both solids
     * adds the path below), and the path would only add crossings to every pose. */
    int lone = st.loops == 1 && !(in->core && in->nextra);
    for (size_t i = 0; !rc && !lone && i < npend; i++)
        rc = add_core_path(b, in, &pend[i].v, pend[i].core, used, err, errlen);
    for (uint32_t i = 0; !rc && in->core && i < in->nextra; i++)
        rc = add_core_path(b, in, NULL, in->extra_core[i], used, err, errlen);
    if (rc) goto done;

    if (in->anchors && in->nanchors) { /* the link to the other component through free space */
        size_t nc = (size_t)nanc * in->nanchors;
        cand *cs = malloc((nc + 1) * sizeof *cs);
        if (!cs) {
            rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
            goto done;
        }
        size_t k = 0;
        for (uint32_t i = 0; i < nanc; i++)
            for (uint32_t j = 0; j < in->nanchors; j++) {
                double dx = (double)anc[i].v.x - in->anchors[j].v.x;
                double dy = (double)anc[i].v.y - in->anchors[j].v.y;
                double dz = (double)anc[i].v.z - in->anchors[j].v.z;
                cs[k++] = (cand){dx * dx + dy * dy + dz * dz, i, j};
            }
        qsort(cs, k, sizeof *cs, cand_cmp);
        int found = 0;
        for (size_t i = 0; i < k && !found; i++) {
            const hp_pre_anchor *a = &anc[cs[i].loopv], *p = &in->anchors[cs[i].anchor];
            int64_t dx = (int64_t)p->v.x - a->v.x, dy = (int64_t)p->v.y - a->v.y;
            if ((dx == 0 && dy == 0) || !outside_sheet(&a->v, &a->prev, &a->next, dx, dy) ||
                !outside_sheet(&p->v, &p->prev, &p->next, -dx, -dy))
                continue;
            double pa[3] = {a->v.x / HP_MODEL_SCALE, a->v.y / HP_MODEL_SCALE,
                            a->v.z / HP_MODEL_SCALE};
            double pb[3] = {p->v.x / HP_MODEL_SCALE, p->v.y / HP_MODEL_SCALE,
                            p->v.z / HP_MODEL_SCALE};
            if (seg_hits_mesh(m, in->rot, pa, pb)) continue;
            if (in->anchor_mesh && seg_hits_mesh(in->anchor_mesh, in->rot, pa, pb)) continue;
            if (seg_hits_obstacles(in, pa, pb)) continue;
            hp_vertex link[2] = {a->v, p->v};
            rc = hp_builder_aux(b, link, 2, err, errlen);
            found = 1;
        }
        free(cs);
        /* the link through both solids starts on the core path */
        for (size_t i = 0; !rc && !found && lone && i < npend; i++)
            rc = add_core_path(b, in, &pend[i].v, pend[i].core, used, err, errlen);
        if (rc) goto done;
        if (!found && in->nanchor_hubs && in->core) {
            rc = add_through_link(b, in, &st.through_hub, err, errlen);
            if (rc == HP_OK)
                found = 1;
            else if (rc != HP_ECONNECT)
                goto done;
            else
                st.through_hub = -1;
            rc = 0;
        }
        if (!found) {
            rc = fail(err, errlen, HP_ECONNECT, "no clear link to the palm's boundary", in->name);
            goto done;
        }
    }
    rc = hp_builder_finish(b, out, err, errlen);
    if (!rc) rc = presplit(out, in, &st, err, errlen);
    if (!rc && anchors_out) {
        *anchors_out = anc;
        *nanchors_out = (uint32_t)nanc;
        anc = NULL;
    }
done:
    if (rc) { /* presplit may fail after the component was built */
        hp_component_free(*out);
        *out = NULL;
    }
    if (stats) *stats = st;
    hp_builder_free(b);
    free(pend);
    free(anc);
    free(used);
    free(c.q);
    free(c.front);
    free(c.visited);
    free(c.loop_v);
    free(c.loop_cin);
    free(c.loop_cout);
    return rc;
}

/* Whether component k renders alone: its loops, folds and auxiliary curves agree. */
static int renders_alone(const hp_component *k, int32_t surface) {
    hp_renderer *r = hp_renderer_new();
    if (!r) return -1;
    const hp_component *cs[1] = {k};
    hp_scene sc = {cs, 1, (uint32_t)surface + 1, NULL, NULL};
    hp_result res;
    int rc = hp_render(r, &sc, 0, &res, NULL, 0);
    hp_renderer_free(r);
    return rc == HP_ENOMEM ? -1 : rc == 0;
}

/*
 * The simplified component is used when it renders alone and it is presplit or the component
 * built from every point is not either (the part overlaps itself in this view anyway). Else the
 * simplification changed how its curves meet (2 of the hand's 5,590 entries do not render
 * alone: most likely a curve passing within the tolerance of a dropped point now lies on its
 * other side, against the folds and covers taken from the mesh), or a near-touch of two loops
 * became a crossing; then the full component is used.
 */
int hp_preprocess(const hp_pre_input *in, hp_component **out, hp_pre_anchor **anchors_out,
                  uint32_t *nanchors_out, hp_pre_stats *stats, char *err, size_t errlen) {
    *out = NULL;
    if (anchors_out) *anchors_out = NULL;
    int rc =
        preprocess_once(in, in->simplify_tol, out, anchors_out, nanchors_out, stats, err, errlen);
    if (in->simplify_tol <= 0 || rc == HP_ENOMEM) return rc;
    /* A simplified pass that fails (a loop collapsed to a segment, the only clear link left from
     * a dropped point) leaves the decision to the full one, as one that does not render does. */
    int alone = 0;
    if (!rc) {
        alone = renders_alone(*out, in->surface);
        if (alone < 0) rc = fail(err, errlen, HP_ENOMEM, "out of memory", in->name);
        if (rc || (alone && ((*out)->flags & HP_COMP_PRESPLIT))) goto done;
    }
    hp_component *full = NULL;
    hp_pre_anchor *full_anchors = NULL;
    uint32_t nfull = 0;
    hp_pre_stats full_stats;
    rc = preprocess_once(in, 0, &full, anchors_out ? &full_anchors : NULL, &nfull, &full_stats, err,
                         errlen);
    /* the simplified one stands when it renders and the full one is no better, or fails */
    if (alone && (rc ? rc != HP_ENOMEM : !(full->flags & HP_COMP_PRESPLIT))) {
        hp_component_free(full);
        free(full_anchors);
        return 0;
    }
    hp_component_free(*out);
    *out = full;
    if (anchors_out) {
        free(*anchors_out);
        *anchors_out = full_anchors;
        *nanchors_out = nfull;
    }
    if (stats) {
        *stats = full_stats;
        stats->unsimplified = 1;
    }
done:
    if (rc) {
        hp_component_free(*out);
        *out = NULL;
        if (anchors_out) {
            free(*anchors_out);
            *anchors_out = NULL;
        }
    }
    return rc;
}
