/*
 * The palm: a superellipsoid slab. Vertices come from the superellipsoid's own (omega, eta)
 * parameterisation, which crowds rings toward the rounded rim where the curvature is; the
 * direction of a vertex from the centre is monotone in both parameters, so the mesh is
 * star-shaped about the centre and every centre-to-vertex segment lies inside it.
 */
#include "hp_handgeom.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_tri.h"

static double spow(double x, double e) {
    return x < 0 ? -pow(-x, e) : pow(x, e);
}

void hp_palm_point(double omega, double eta, double p[3], double normal[3]) {
    double ce = cos(eta), se = sin(eta), co = cos(omega), so = sin(omega);
    double c = spow(ce, 2 / HP_PALM_Q);
    double x = HP_PALM_A * c * spow(co, 2 / HP_PALM_P);
    double y = HP_PALM_B * c * spow(so, 2 / HP_PALM_P);
    double z = HP_PALM_H * spow(se, 2 / HP_PALM_Q);
    p[0] = HP_PALM_CX + x;
    p[1] = HP_PALM_CY + y;
    p[2] = z;
    if (!normal) return;
    /* Gradient of F = (|x/a|^P + |y/b|^P)^(Q/P) + |z/h|^Q (up to a positive factor). */
    double gx = fabs(x / HP_PALM_A), gy = fabs(y / HP_PALM_B);
    double s = pow(gx, HP_PALM_P) + pow(gy, HP_PALM_P);
    double k = s > 0 ? pow(s, HP_PALM_Q / HP_PALM_P - 1) : 0;
    double n[3] = {k * spow(x / HP_PALM_A, HP_PALM_P - 1) / HP_PALM_A,
                   k * spow(y / HP_PALM_B, HP_PALM_P - 1) / HP_PALM_B,
                   spow(z / HP_PALM_H, HP_PALM_Q - 1) / HP_PALM_H};
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int i = 0; i < 3; i++) normal[i] = n[i] / len;
}

/* Distance along the ray c + t u (u unit) to the first mesh triangle it hits; -1 if none. */
static double ray_mesh(const hp_mesh *m, const double c[3], const double u[3]) {
    double best = -1;
    for (uint32_t t = 0; t < m->nt; t++) {
        const double *a = &m->v[3 * m->tri[3 * t]], *b = &m->v[3 * m->tri[3 * t + 1]],
                     *d = &m->v[3 * m->tri[3 * t + 2]];
        /* Moller-Trumbore */
        double e1[3], e2[3], pv[3], tv[3], qv[3];
        for (int i = 0; i < 3; i++) {
            e1[i] = b[i] - a[i];
            e2[i] = d[i] - a[i];
            tv[i] = c[i] - a[i];
        }
        pv[0] = u[1] * e2[2] - u[2] * e2[1];
        pv[1] = u[2] * e2[0] - u[0] * e2[2];
        pv[2] = u[0] * e2[1] - u[1] * e2[0];
        double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (fabs(det) < 1e-14) continue;
        double bu = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
        if (bu < 0 || bu > 1) continue;
        qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
        qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
        qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
        double bv = (u[0] * qv[0] + u[1] * qv[1] + u[2] * qv[2]) / det;
        if (bv < 0 || bu + bv > 1) continue;
        double tt = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
        if (tt > 0 && (best < 0 || tt < best)) best = tt;
    }
    return best;
}

int hp_palm_build(const hp_hand_tess *t, const double hub_toward[HP_NPARTS][3], hp_part_mesh *out,
                  char *err, size_t errlen) {
    uint32_t L = t->palm_rings, M = t->palm_points;
    memset(out, 0, sizeof *out);
    out->part = HP_PART_PALM;
    hp_mesh *m = &out->mesh;
    m->nv = L * M + 2;
    m->nt = 2 * M * L;
    m->v = malloc(sizeof(double) * 3 * m->nv);
    m->tri = malloc(sizeof(uint32_t) * 3 * m->nt);
    out->ncore = HP_NPARTS;
    out->core = malloc(sizeof(double) * 3 * out->ncore);
    out->core_parent = malloc(sizeof(int32_t) * out->ncore);
    out->vertex_core = calloc(m->nv, sizeof(uint32_t)); /* all map to the centre, index 0 */
    if (!m->v || !m->tri || !out->core || !out->core_parent || !out->vertex_core) {
        hp_part_mesh_free(out);
        if (err) snprintf(err, errlen, "palm: out of memory");
        return -2;
    }
    /* Poles on the back (+z, vertex 0) and front (-z, vertex 1) faces; ring r at elevation
     * from +pi/2 down to -pi/2, ring points counter-clockwise seen from +z. */
    double n[3];
    hp_palm_point(0, M_PI / 2, &m->v[0], n);
    hp_palm_point(0, -M_PI / 2, &m->v[3], n);
    for (uint32_t r = 0; r < L; r++) {
        double eta = M_PI / 2 - M_PI * (r + 1) / (L + 1);
        for (uint32_t k = 0; k < M; k++) {
            double omega = 2 * M_PI * k / M;
            hp_palm_point(omega, eta, &m->v[3 * (2 + r * M + k)], NULL);
        }
    }
    uint32_t nt = 0;
#define RV(r, k) (2 + (r)*M + ((k) % M))
    for (uint32_t k = 0; k < M; k++) {
        uint32_t *tr = &m->tri[3 * nt++];
        tr[0] = 0, tr[1] = RV(0, k), tr[2] = RV(0, k + 1);
    }
    for (uint32_t r = 0; r + 1 < L; r++)
        for (uint32_t k = 0; k < M; k++) {
            /* Going down the rings is "outward-right" of going around them. */
            uint32_t a = RV(r, k), b = RV(r, k + 1), c = RV(r + 1, k + 1), d = RV(r + 1, k);
            uint32_t *t1 = &m->tri[3 * nt++], *t2 = &m->tri[3 * nt++];
            t1[0] = a, t1[1] = d, t1[2] = c;
            t2[0] = a, t2[1] = c, t2[2] = b;
        }
    for (uint32_t k = 0; k < M; k++) {
        uint32_t *tr = &m->tri[3 * nt++];
        tr[0] = 1, tr[1] = RV(L - 1, k + 1), tr[2] = RV(L - 1, k);
    }
#undef RV
    /* Core: the centre, then one hub per finger on the segment toward its base cap centre. */
    double c[3] = {HP_PALM_CX, HP_PALM_CY, 0};
    memcpy(out->core, c, sizeof c);
    out->core_parent[0] = -1;
    for (int f = 1; f < HP_NPARTS; f++) {
        double u[3], len = 0;
        for (int i = 0; i < 3; i++) {
            u[i] = hub_toward[f][i] - c[i];
            len += u[i] * u[i];
        }
        len = sqrt(len);
        for (int i = 0; i < 3; i++) u[i] /= len;
        double hit = ray_mesh(m, c, u);
        if (hit < 6) {
            hp_part_mesh_free(out);
            if (err) snprintf(err, errlen, "palm: no surface toward the hub of part %d", f);
            return -1;
        }
        for (int i = 0; i < 3; i++) out->core[3 * f + i] = c[i] + (hit - 3) * u[i];
        out->core_parent[f] = 0;
        out->hub[f] = (uint32_t)f;
    }
    return 0;
}
