/*
 * A finger as a tube swept along a smooth planar skeleton (see hp_hand.h for why). The skeleton
 * lives in the plane spanned by the first phalanx's heading d and the bend side b: straight
 * phalanges joined by circular arcs, each arc tangent to both phalanges it joins, so the straight
 * part of every phalanx stays on the line a rigid rotation about the joint would put it on.
 */
#include "hp_handgeom.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NPIECE 5

typedef struct piece {
    double len;   /* arc length */
    double kappa; /* signed curvature, 0 for a straight piece */
    double u, w;  /* start position in the (d, b) plane */
    double phi;   /* start heading angle, from d toward b */
} piece;

typedef struct skeleton {
    piece p[NPIECE];
    double total;
    double station[4]; /* arc length of base, joint 1 (mid arc), joint 2 (mid arc), tip */
} skeleton;

static void piece_eval(const piece *p, double s, double *u, double *w, double *phi) {
    if (p->kappa == 0) {
        *u = p->u + s * cos(p->phi);
        *w = p->w + s * sin(p->phi);
        *phi = p->phi;
    } else {
        double a = p->phi + p->kappa * s;
        *u = p->u + (sin(a) - sin(p->phi)) / p->kappa;
        *w = p->w - (cos(a) - cos(p->phi)) / p->kappa;
        *phi = a;
    }
}

static void skel_eval(const skeleton *k, double s, double *u, double *w, double *phi) {
    for (int i = 0; i < NPIECE; i++) {
        if (s <= k->p[i].len || i == NPIECE - 1) {
            piece_eval(&k->p[i], s < k->p[i].len ? s : k->p[i].len, u, w, phi);
            return;
        }
        s -= k->p[i].len;
    }
}

/* Total absolute turning up to s: used to put more rings where the tube bends. */
static double skel_turn(const skeleton *k, double s) {
    double turn = 0;
    for (int i = 0; i < NPIECE && s > 0; i++) {
        double l = s < k->p[i].len ? s : k->p[i].len;
        turn += fabs(k->p[i].kappa) * l;
        s -= k->p[i].len;
    }
    return turn;
}

static int skel_make(const hp_tube_spec *s, skeleton *k, char *err, size_t errlen) {
    double th[2], R[2], tl[2];
    for (int j = 0; j < 2; j++) {
        th[j] = s->bend_deg[j] * M_PI / 180;
        R[j] = s->radius[j + 1] + s->arc_margin;
        tl[j] = R[j] * tan(fabs(th[j]) / 2);
    }
    double straight[3] = {s->len[0] - tl[0], s->len[1] - tl[0] - tl[1], s->len[2] - tl[1]};
    for (int j = 0; j < 3; j++)
        if (straight[j] < 0) {
            if (err)
                snprintf(err, errlen, "tube: bends %.1f/%.1f deg do not fit phalanx %d",
                         s->bend_deg[0], s->bend_deg[1], j);
            return -1;
        }
    double u = 0, w = 0, phi = 0;
    for (int i = 0; i < NPIECE; i++) {
        piece *p = &k->p[i];
        p->u = u, p->w = w, p->phi = phi;
        if (i % 2 == 0) {
            p->len = straight[i / 2];
            p->kappa = 0;
        } else {
            int j = i / 2;
            p->len = R[j] * fabs(th[j]);
            p->kappa = th[j] >= 0 ? 1 / R[j] : -1 / R[j];
            if (th[j] == 0) p->kappa = 0;
        }
        piece_eval(p, p->len, &u, &w, &phi);
    }
    k->total = 0;
    for (int i = 0; i < NPIECE; i++) k->total += k->p[i].len;
    k->station[0] = 0;
    k->station[1] = k->p[0].len + k->p[1].len / 2;
    k->station[2] = k->p[0].len + k->p[1].len + k->p[2].len + k->p[3].len / 2;
    k->station[3] = k->total;
    return 0;
}

static double radius_at(const hp_tube_spec *s, const skeleton *k, double arc) {
    for (int j = 0; j < 3; j++)
        if (arc <= k->station[j + 1] || j == 2) {
            double span = k->station[j + 1] - k->station[j];
            double f = span > 0 ? (arc - k->station[j]) / span : 0;
            if (f < 0) f = 0;
            if (f > 1) f = 1;
            return s->radius[j] + f * (s->radius[j + 1] - s->radius[j]);
        }
    return s->radius[3];
}

/* Arc length at which the bend-weighted parameter reaches `target` within [lo, hi]. */
static double invert_weight(const skeleton *k, double rref, double target, double lo, double hi) {
    for (int it = 0; it < 80; it++) {
        double mid = (lo + hi) / 2;
        if (mid + rref * skel_turn(k, mid) < target)
            lo = mid;
        else
            hi = mid;
    }
    return (lo + hi) / 2;
}

/* Arc length of tube ring r: N rings per phalanx, uniform in bend-weighted length. */
static double ring_arc(const skeleton *k, double rref, uint32_t r, uint32_t N, uint32_t ntube) {
    if (r == ntube - 1) return k->total;
    uint32_t ph = r / N, sub = r - ph * N;
    double a0 = k->station[ph], a1 = k->station[ph + 1];
    double w0 = a0 + rref * skel_turn(k, a0), w1 = a1 + rref * skel_turn(k, a1);
    return invert_weight(k, rref, w0 + (w1 - w0) * sub / N, a0, a1);
}

static void unit(double v[3]) {
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++) v[i] /= l;
}

int hp_tube_build(const hp_tube_spec *s, const hp_hand_tess *t, hp_part_mesh *out, char *err,
                  size_t errlen) {
    memset(out, 0, sizeof *out);
    skeleton k;
    int rc = skel_make(s, &k, err, errlen);
    if (rc) return rc;
    uint32_t P = t->ring_points, N = t->rings_per_phalanx, C = t->cap_rings;
    uint32_t ntube = 3 * N + 1;            /* tube rings, = core points */
    uint32_t nrings = ntube + 2 * (C - 1); /* plus cap latitude rings */
    hp_mesh *m = &out->mesh;
    m->nv = nrings * P + 2;
    m->nt = 2 * P * (nrings - 1) + 2 * P;
    m->v = malloc(sizeof(double) * 3 * m->nv);
    m->tri = malloc(sizeof(uint32_t) * 3 * m->nt);
    out->ncore = ntube;
    out->core = malloc(sizeof(double) * 3 * ntube);
    out->core_parent = malloc(sizeof(int32_t) * ntube);
    out->vertex_core = malloc(sizeof(uint32_t) * m->nv);
    if (!m->v || !m->tri || !out->core || !out->core_parent || !out->vertex_core) {
        hp_part_mesh_free(out);
        if (err) snprintf(err, errlen, "tube: out of memory");
        return -2;
    }
    /* Lateral axis e = d x b is fixed (planar skeleton); with n = t x e, (e, n, t) is
     * right-handed and ring point angle a runs counter-clockwise seen from the tip, which
     * makes (ring i, k), (i, k+1), (i+1, k+1) counter-clockwise from outside. */
    double e[3] = {s->dir[1] * s->bend[2] - s->dir[2] * s->bend[1],
                   s->dir[2] * s->bend[0] - s->dir[0] * s->bend[2],
                   s->dir[0] * s->bend[1] - s->dir[1] * s->bend[0]};
    unit(e);
    double rref = 0.8 * s->radius[1];
    /* Ring list (base to tip): base cap latitudes, tube rings, tip cap latitudes. Each ring:
     * centre, heading, radius, and the offset along the heading (caps). */
    uint32_t vtx = 1;
    double c0[3], t0[3], cl[3], tlast[3];
    double *head = malloc(sizeof(double) * 4 * ntube); /* heading and radius per tube ring */
    if (!head) {
        hp_part_mesh_free(out);
        if (err) snprintf(err, errlen, "tube: out of memory");
        return -2;
    }
    for (uint32_t r = 0; r < ntube; r++) {
        double arc = ring_arc(&k, rref, r, N, ntube), u, w, phi;
        skel_eval(&k, arc, &u, &w, &phi);
        double *c = &out->core[3 * r], *tv = &head[4 * r];
        for (int i = 0; i < 3; i++) {
            c[i] = s->base[i] + u * s->dir[i] + w * s->bend[i];
            tv[i] = cos(phi) * s->dir[i] + sin(phi) * s->bend[i];
        }
        tv[3] = radius_at(s, &k, arc);
        out->core_parent[r] = (int32_t)r - 1;
    }
    memcpy(c0, out->core, sizeof c0);
    memcpy(t0, head, sizeof t0);
    memcpy(cl, &out->core[3 * (ntube - 1)], sizeof cl);
    memcpy(tlast, &head[4 * (ntube - 1)], sizeof tlast);
    /* Emits one ring of P points: centre c, heading tv, radius rad, offset `along` on tv. */
#define EMIT_RING(c, tv, rad, along, core_idx)                                                     \
    do {                                                                                           \
        double nn[3] = {(tv)[1] * e[2] - (tv)[2] * e[1], (tv)[2] * e[0] - (tv)[0] * e[2],          \
                        (tv)[0] * e[1] - (tv)[1] * e[0]};                                          \
        for (uint32_t q = 0; q < P; q++) {                                                         \
            double ang = 2 * M_PI * q / P, ca = cos(ang), sa = sin(ang);                           \
            for (int i = 0; i < 3; i++)                                                            \
                m->v[3 * vtx + i] = (c)[i] + (rad) * (ca * e[i] + sa * nn[i]) + (along) * (tv)[i]; \
            out->vertex_core[vtx++] = (core_idx);                                                  \
        }                                                                                          \
    } while (0)
    double rb = s->radius[0], rt = s->radius[3];
    for (int i = 0; i < 3; i++) m->v[i] = c0[i] - rb * t0[i];
    out->vertex_core[0] = 0;
    for (uint32_t j = C - 1; j >= 1; j--) {
        double g = M_PI / 2 * j / C;
        EMIT_RING(c0, t0, rb * cos(g), -rb * sin(g), 0);
    }
    for (uint32_t r = 0; r < ntube; r++)
        EMIT_RING(&out->core[3 * r], &head[4 * r], head[4 * r + 3], 0.0, r);
    free(head);
    for (uint32_t j = 1; j < C; j++) {
        double g = M_PI / 2 * j / C;
        EMIT_RING(cl, tlast, rt * cos(g), rt * sin(g), ntube - 1);
    }
#undef EMIT_RING
    uint32_t tip = vtx++;
    for (int i = 0; i < 3; i++) m->v[3 * tip + i] = cl[i] + rt * tlast[i];
    out->vertex_core[tip] = ntube - 1;
    /* Triangles: ring r has vertices 1 + r*P + q. */
    uint32_t nt = 0;
#define RV(r, q) (1 + (r)*P + ((q) % P))
    for (uint32_t q = 0; q < P; q++) {
        uint32_t *tr = &m->tri[3 * nt++];
        tr[0] = 0, tr[1] = RV(0, q + 1), tr[2] = RV(0, q);
    }
    for (uint32_t r = 0; r + 1 < nrings; r++)
        for (uint32_t q = 0; q < P; q++) {
            uint32_t *t1 = &m->tri[3 * nt++], *t2 = &m->tri[3 * nt++];
            t1[0] = RV(r, q), t1[1] = RV(r, q + 1), t1[2] = RV(r + 1, q + 1);
            t2[0] = RV(r, q), t2[1] = RV(r + 1, q + 1), t2[2] = RV(r + 1, q);
        }
    for (uint32_t q = 0; q < P; q++) {
        uint32_t *tr = &m->tri[3 * nt++];
        tr[0] = RV(nrings - 1, q), tr[1] = RV(nrings - 1, q + 1), tr[2] = tip;
    }
#undef RV
    return 0;
}
