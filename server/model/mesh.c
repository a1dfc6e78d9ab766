/* Closed triangle meshes: ownership, rigid transforms and validity checks (see hp_mesh.h). */
#include "hp_mesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_aabb.h"
#include "hp_tri.h"

void hp_mesh_free(hp_mesh *m) {
    if (!m) return;
    free(m->v);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

int hp_mesh_copy(hp_mesh *dst, const hp_mesh *src) {
    memset(dst, 0, sizeof *dst);
    dst->v = malloc(sizeof(double) * 3 * (src->nv ? src->nv : 1));
    dst->tri = malloc(sizeof(uint32_t) * 3 * (src->nt ? src->nt : 1));
    if (!dst->v || !dst->tri) {
        hp_mesh_free(dst);
        return -2;
    }
    memcpy(dst->v, src->v, sizeof(double) * 3 * src->nv);
    memcpy(dst->tri, src->tri, sizeof(uint32_t) * 3 * src->nt);
    dst->nv = src->nv;
    dst->nt = src->nt;
    return 0;
}

void hp_mesh_transform(hp_mesh *mesh, const double m[12]) {
    for (uint32_t i = 0; i < mesh->nv; i++) {
        double *p = &mesh->v[3 * i], q[3];
        for (int r = 0; r < 3; r++)
            q[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
        memcpy(p, q, sizeof q);
    }
    double det = m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
                 m[2] * (m[4] * m[9] - m[5] * m[8]);
    if (det < 0) {
        for (uint32_t t = 0; t < mesh->nt; t++) {
            uint32_t s = mesh->tri[3 * t + 1];
            mesh->tri[3 * t + 1] = mesh->tri[3 * t + 2];
            mesh->tri[3 * t + 2] = s;
        }
    }
}

double hp_mesh_signed_volume(const hp_mesh *m) {
    /* Sum of tetrahedra against the first vertex: translation-invariant and better
     * conditioned than against the origin for meshes far from it. */
    if (!m || !m->nv) return 0;
    const double *o = m->v;
    double vol = 0;
    for (uint32_t t = 0; t < m->nt; t++) {
        const double *a = &m->v[3 * m->tri[3 * t]], *b = &m->v[3 * m->tri[3 * t + 1]],
                     *c = &m->v[3 * m->tri[3 * t + 2]];
        double ax = a[0] - o[0], ay = a[1] - o[1], az = a[2] - o[2];
        double bx = b[0] - o[0], by = b[1] - o[1], bz = b[2] - o[2];
        double cx = c[0] - o[0], cy = c[1] - o[1], cz = c[2] - o[2];
        vol += ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx);
    }
    return vol / 6;
}

static double bbox_diag2(const hp_mesh *m) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (uint32_t i = 0; i < m->nv; i++)
        for (int a = 0; a < 3; a++) {
            if (m->v[3 * i + a] < lo[a]) lo[a] = m->v[3 * i + a];
            if (m->v[3 * i + a] > hi[a]) hi[a] = m->v[3 * i + a];
        }
    double d2 = 0;
    for (int a = 0; a < 3; a++) d2 += (hi[a] - lo[a]) * (hi[a] - lo[a]);
    return d2;
}

int hp_mesh_check_degenerate(const hp_mesh *m, char *err, size_t errlen) {
    if (!m || !m->v || !m->tri || m->nv < 4 || m->nt < 4) {
        if (err) snprintf(err, errlen, "mesh: empty or too small");
        return -1;
    }
    double tiny = 1e-12 * bbox_diag2(m);
    for (uint32_t t = 0; t < m->nt; t++) {
        const uint32_t *i = &m->tri[3 * t];
        if (i[0] >= m->nv || i[1] >= m->nv || i[2] >= m->nv) {
            if (err) snprintf(err, errlen, "mesh: triangle %u has a vertex index out of range", t);
            return -1;
        }
        if (i[0] == i[1] || i[1] == i[2] || i[0] == i[2]) {
            if (err) snprintf(err, errlen, "mesh: triangle %u repeats a vertex", t);
            return -1;
        }
        const double *a = &m->v[3 * i[0]], *b = &m->v[3 * i[1]], *c = &m->v[3 * i[2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        double area2 = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) / 4;
        if (!(area2 > tiny * tiny)) {
            if (err)
                snprintf(err, errlen, "mesh: triangle %u is degenerate (area %g)", t, sqrt(area2));
            return -1;
        }
    }
    return 0;
}

static int cmp_u64(const void *x, const void *y) {
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return a < b ? -1 : (a > b);
}

static int has_key(const uint64_t *keys, size_t n, uint64_t k) {
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (keys[mid] < k)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && keys[lo] == k;
}

int hp_mesh_check_closed(const hp_mesh *m, char *err, size_t errlen) {
    int rc = hp_mesh_check_degenerate(m, err, errlen);
    if (rc) return rc;
    size_t ne = (size_t)m->nt * 3;
    uint64_t *keys = malloc(sizeof *keys * ne);
    uint32_t *start = calloc((size_t)m->nv + 1, sizeof *start);
    uint32_t *inc = malloc(sizeof *inc * ne);
    if (!keys || !start || !inc) {
        rc = -2;
        if (err) snprintf(err, errlen, "mesh: out of memory");
        goto done;
    }
    for (uint32_t t = 0; t < m->nt; t++)
        for (int k = 0; k < 3; k++) {
            uint32_t a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            keys[3 * t + k] = (uint64_t)a << 32 | b;
            start[a + 1]++;
        }
    qsort(keys, ne, sizeof *keys, cmp_u64);
    for (size_t i = 0; i < ne; i++) {
        uint32_t a = (uint32_t)(keys[i] >> 32), b = (uint32_t)keys[i];
        if (i + 1 < ne && keys[i + 1] == keys[i]) {
            rc = -1;
            if (err)
                snprintf(err, errlen,
                         "mesh: directed edge %u->%u used twice (non-manifold or flipped)", a, b);
            goto done;
        }
        if (!has_key(keys, ne, (uint64_t)b << 32 | a)) {
            rc = -1;
            if (err) snprintf(err, errlen, "mesh: edge %u->%u has no opposite (open)", a, b);
            goto done;
        }
    }
    /* Vertex fans: around v, triangle (v,a,b) continues to the one starting (v,b,...). */
    for (uint32_t i = 0; i < m->nv; i++) start[i + 1] += start[i];
    {
        uint32_t *fill = malloc(sizeof *fill * m->nv);
        if (!fill) {
            rc = -2;
            if (err) snprintf(err, errlen, "mesh: out of memory");
            goto done;
        }
        memcpy(fill, start, sizeof *fill * m->nv);
        for (uint32_t t = 0; t < m->nt; t++)
            for (int k = 0; k < 3; k++) inc[fill[m->tri[3 * t + k]]++] = 3 * t + (uint32_t)k;
        free(fill);
    }
    for (uint32_t v = 0; v < m->nv; v++) {
        uint32_t n = start[v + 1] - start[v];
        if (n == 0) {
            rc = -1;
            if (err) snprintf(err, errlen, "mesh: vertex %u is unused", v);
            goto done;
        }
        const uint32_t *c = &inc[start[v]];
        /* link(x) = (next, after next) corner of the triangle at corner x */
#define LINK_A(x) m->tri[3 * ((x) / 3) + ((x) % 3 + 1) % 3]
#define LINK_B(x) m->tri[3 * ((x) / 3) + ((x) % 3 + 2) % 3]
        uint32_t first = LINK_A(c[0]), cur = LINK_B(c[0]), steps = 1;
        while (cur != first && steps <= n) {
            uint32_t j = 0;
            while (j < n && LINK_A(c[j]) != cur) j++;
            if (j == n) break;
            cur = LINK_B(c[j]);
            steps++;
        }
#undef LINK_A
#undef LINK_B
        if (cur != first || steps != n) {
            rc = -1;
            if (err) snprintf(err, errlen, "mesh: vertex %u is not a single fan (pinched)", v);
            goto done;
        }
    }
done:
    free(keys);
    free(start);
    free(inc);
    return rc;
}

typedef struct self_ctx {
    const hp_mesh *m;
    uint32_t ta, tb;
} self_ctx;

static void cross3(double r[3], const double a[3], const double b[3]) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Whether segment pq comes within 1e-12 of the triangle's size of triangle t: its ends' distances
 * and its distances to t's edges (enough for a segment in t's plane, the case this is for). */
static int edge_touches(const double *p, const double *q, const double *const t[3]) {
    double d = hp_tri_point_dist2(p, t[0], t[1], t[2]), l = 0;
    double e = hp_tri_point_dist2(q, t[0], t[1], t[2]);
    if (e < d) d = e;
    for (int i = 0; i < 3; i++) {
        const double *u = t[i], *v = t[(i + 1) % 3];
        e = hp_tri_seg_dist2(p, q, u, v);
        if (e < d) d = e;
        double dx = v[0] - u[0], dy = v[1] - u[1], dz = v[2] - u[2],
               len = dx * dx + dy * dy + dz * dz;
        if (len > l) l = len;
    }
    return d <= 1e-24 * l;
}

/* Two triangles sharing an edge overlap when they fold onto each other: coplanar (normals
 * parallel within 1e-12) with their third vertices on the same side of the edge. A closed mesh's
 * neighbours always lie on opposite sides, however sharp the dihedral angle. */
static int folded_onto(const hp_mesh *m, const uint32_t *a, const uint32_t *b) {
    uint32_t p = 0, q = 0, oa = 0, ob = 0;
    int k = 0;
    for (int i = 0; i < 3; i++) {
        int in_b = a[i] == b[0] || a[i] == b[1] || a[i] == b[2];
        if (!in_b)
            oa = a[i];
        else if (k++ == 0)
            p = a[i];
        else
            q = a[i];
    }
    for (int i = 0; i < 3; i++)
        if (b[i] != p && b[i] != q) ob = b[i];
    const double *P = &m->v[3 * p], *Q = &m->v[3 * q], *A = &m->v[3 * oa], *B = &m->v[3 * ob];
    double e[3], u[3], w[3], na[3], nb[3], x[3];
    for (int i = 0; i < 3; i++) e[i] = Q[i] - P[i], u[i] = A[i] - P[i], w[i] = B[i] - P[i];
    cross3(na, e, u);
    cross3(nb, e, w);
    cross3(x, na, nb);
    double dna = dot3(na, na), dnb = dot3(nb, nb);
    return dot3(na, nb) > 0 && dot3(x, x) <= 1e-24 * dna * dnb;
}

static int self_pair(void *ctx, uint32_t ta, uint32_t tb) {
    self_ctx *s = ctx;
    const hp_mesh *m = s->m;
    const uint32_t *a = &m->tri[3 * ta], *b = &m->tri[3 * tb];
    int shared = 0, ia = -1, ib = -1;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (a[i] == b[j]) {
                shared++;
                ia = i;
                ib = j;
            }
    const double *pa[3], *pb[3];
    for (int i = 0; i < 3; i++) {
        pa[i] = &m->v[3 * a[i]];
        pb[i] = &m->v[3 * b[i]];
    }
    int hit = 0;
    if (shared == 0) {
        hit = hp_tri_tri_intersect(pa, pb);
    } else if (shared == 1) {
        /* Meeting beyond the shared vertex means an edge opposite it crosses the other, or
         * (coplanar, which the crossing test leaves alone) touches it: a ray from the vertex
         * through both leaves the nearer triangle through its opposite edge inside the other. */
        hit = hp_tri_seg_crosses(pa[(ia + 1) % 3], pa[(ia + 2) % 3], pb[0], pb[1], pb[2]) ||
              hp_tri_seg_crosses(pb[(ib + 1) % 3], pb[(ib + 2) % 3], pa[0], pa[1], pa[2]) ||
              edge_touches(pa[(ia + 1) % 3], pa[(ia + 2) % 3], pb) ||
              edge_touches(pb[(ib + 1) % 3], pb[(ib + 2) % 3], pa);
    } else if (shared == 2) {
        hit = folded_onto(m, a, b);
    } else {
        hit = 1; /* the same three vertices twice: coincident faces */
    }
    if (hit) {
        s->ta = ta;
        s->tb = tb;
        return 1;
    }
    return 0;
}

int hp_mesh_check_self_intersection(const hp_mesh *m, char *err, size_t errlen) {
    int rc = hp_mesh_check_degenerate(m, err, errlen);
    if (rc) return rc;
    hp_aabb tree;
    rc = hp_aabb_build(&tree, m, err, errlen);
    if (rc) return rc;
    self_ctx s = {m, 0, 0};
    int hit = hp_aabb_pairs(&tree, &tree, 0.0, self_pair, &s);
    hp_aabb_free(&tree);
    if (hit) {
        if (err) snprintf(err, errlen, "mesh: triangles %u and %u intersect", s.ta, s.tb);
        return -1;
    }
    return 0;
}

int hp_mesh_validate(const hp_mesh *m, char *err, size_t errlen) {
    int rc = hp_mesh_check_closed(m, err, errlen);
    if (rc) return rc;
    double vol = hp_mesh_signed_volume(m);
    if (!(vol > 0)) {
        if (err) snprintf(err, errlen, "mesh: signed volume %g is not positive (inward)", vol);
        return -1;
    }
    return hp_mesh_check_self_intersection(m, err, errlen);
}
