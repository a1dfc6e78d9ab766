/*
 * View directions: a spherical covering by minimax Lloyd iteration. Start from a Fibonacci
 * spiral; repeatedly move each point to the centre of the smallest cap enclosing its Voronoi
 * cell (the cell's vertices are the circumcentres of its Delaunay triangles = hull faces).
 * Each step cannot increase the covering radius: every point of the sphere was in some old
 * cell, and that cell lies inside its point's new cap. The Lloyd step stalls at a local
 * balance (about 11.7 degrees for 130 points), so gradient descent on a p-norm of the
 * circumradii follows (about 11.37). No randomness: the same n always gives the same bits.
 */
#include "hp_vec3.h"
#include "hp_views.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_hull.h"

#define MAX_VALENCE 32

static double dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Circumcentre on the sphere of hull face abc (its outward unit normal). */
static void face_centre(const double *p, const uint32_t *f, double c[3]) {
    const double *a = p + 3 * f[0], *b = p + 3 * f[1], *d = p + 3 * f[2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    hp_vec3_cross(c, u, v);
    hp_vec3_unit(c);
}

/*
 * Centre of the smallest cap containing unit vectors v[0..k-1]: maximise min_j n.v_j, i.e.
 * minimise |w| subject to w.v_j >= 1 (then n = w/|w|). The optimum is fixed by two or three
 * of the points; enumerate those candidates and keep the feasible one of least norm.
 */
static int min_cap(const double (*v)[3], int k, double n[3]) {
    double best = 1e300;
    int found = 0;
    for (int i = 0; i < k; i++)
        for (int j = i + 1; j < k; j++) {
            double s = 1 + dot(v[i], v[j]);
            if (s < 1e-12) continue;
            double w[3] = {(v[i][0] + v[j][0]) / s, (v[i][1] + v[j][1]) / s,
                           (v[i][2] + v[j][2]) / s};
            double w2 = dot(w, w);
            if (w2 >= best) continue;
            int ok = 1;
            for (int m = 0; m < k && ok; m++) ok = dot(w, v[m]) >= 1 - 1e-12;
            if (ok) best = w2, memcpy(n, w, sizeof w), found = 1;
        }
    for (int i = 0; i < k; i++)
        for (int j = i + 1; j < k; j++)
            for (int l = j + 1; l < k; l++) {
                /* w.v_i = w.v_j = w.v_l = 1: w = (vj x vl + vl x vi + vi x vj) / det */
                double a[3], b[3], c[3], w[3];
                hp_vec3_cross(a, v[j], v[l]);
                hp_vec3_cross(b, v[l], v[i]);
                hp_vec3_cross(c, v[i], v[j]);
                double det = dot(v[i], a);
                if (fabs(det) < 1e-15) continue;
                for (int t = 0; t < 3; t++) w[t] = (a[t] + b[t] + c[t]) / det;
                double w2 = dot(w, w);
                if (w2 >= best || dot(w, v[i]) < 0) continue;
                int ok = 1;
                for (int m = 0; m < k && ok; m++) ok = dot(w, v[m]) >= 1 - 1e-12;
                if (ok) best = w2, memcpy(n, w, sizeof w), found = 1;
            }
    if (found) hp_vec3_unit(n);
    return found;
}

double hp_views_covering_radius(const double *dirs, int n, int stride) {
    if (!dirs || n < 4) return -1;
    double *p = malloc(sizeof *p * 3 * (size_t)n);
    if (!p) return -2;
    for (int i = 0; i < n; i++) memcpy(p + 3 * i, dirs + (size_t)stride * i, sizeof *p * 3);
    uint32_t *f;
    int nf = hp_hull_build(p, n, &f);
    double worst = -1;
    for (int k = 0; k < nf; k++) {
        double c[3];
        face_centre(p, &f[3 * k], c);
        double ang = acos(fmin(1, fmax(-1, dot(c, p + 3 * f[3 * k]))));
        if (ang > worst) worst = ang;
    }
    free(f);
    free(p);
    return nf > 0 ? worst * 180 / M_PI : nf;
}

/* Covering radius (radians) of p, and one minimax Lloyd step into q when q is not NULL. */
static double lloyd_step(const double *p, int n, double *q, int *rc) {
    uint32_t *f;
    int nf = hp_hull_build(p, n, &f);
    if (nf < 0) {
        *rc = nf;
        return 0;
    }
    double *cen = malloc(sizeof *cen * 3 * (size_t)nf);
    int *count = calloc((size_t)n, sizeof *count);
    int *list = malloc(sizeof *list * (size_t)n * MAX_VALENCE);
    if (!cen || !count || !list) {
        free(f), free(cen), free(count), free(list);
        *rc = -2;
        return 0;
    }
    double worst = 0;
    for (int k = 0; k < nf; k++) {
        face_centre(p, &f[3 * k], &cen[3 * k]);
        double ang = acos(fmin(1, fmax(-1, dot(&cen[3 * k], p + 3 * f[3 * k]))));
        if (ang > worst) worst = ang;
        for (int e = 0; e < 3; e++) {
            uint32_t i = f[3 * k + e];
            if (count[i] < MAX_VALENCE) list[i * MAX_VALENCE + count[i]++] = k;
        }
    }
    if (q) {
        for (int i = 0; i < n; i++) {
            double v[MAX_VALENCE][3];
            for (int j = 0; j < count[i]; j++)
                memcpy(v[j], &cen[3 * list[i * MAX_VALENCE + j]], sizeof v[j]);
            if (count[i] < 3 || !min_cap((const double(*)[3])v, count[i], q + 3 * i))
                memcpy(q + 3 * i, p + 3 * i, sizeof *q * 3);
        }
    }
    free(f), free(cen), free(count), free(list);
    *rc = 0;
    return worst;
}

/* Fibonacci spiral: a good, deterministic start. */
static void spiral(double *p, int n) {
    const double golden = M_PI * (3 - sqrt(5.0));
    for (int i = 0; i < n; i++) {
        double z = 1 - (2.0 * i + 1) / n, r = sqrt(1 - z * z), ph = golden * i;
        p[3 * i] = r * cos(ph);
        p[3 * i + 1] = r * sin(ph);
        p[3 * i + 2] = z;
    }
}

#define ITERATIONS 60
#define REFINE_ITERATIONS 400

static int optimise(double *p, int n, double *radius) {
    double *q = malloc(sizeof *q * 3 * (size_t)n);
    if (!q) return -2;
    int rc = 0;
    double r = lloyd_step(p, n, NULL, &rc);
    for (int it = 0; it < ITERATIONS && !rc; it++) {
        lloyd_step(p, n, q, &rc);
        if (rc) break;
        double rq = lloyd_step(q, n, NULL, &rc);
        if (rc) break;
        if (rq > r - 1e-12) {
            /* No progress: converged (the step is monotone up to rounding). */
            if (rq <= r) memcpy(p, q, sizeof *q * 3 * (size_t)n), r = rq;
            break;
        }
        memcpy(p, q, sizeof *q * 3 * (size_t)n);
        r = rq;
    }
    free(q);
    *radius = r;
    return rc;
}

/* Angular circumradius of the spherical triangle abc (the hull face's circumcentre). */
static double circ_angle(const double *a, const double *b, const double *c) {
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]}, nn[3];
    hp_vec3_cross(nn, u, v);
    double l = sqrt(dot(nn, nn));
    double cs = (nn[0] * (a[0] + b[0] + c[0]) + nn[1] * (a[1] + b[1] + c[1]) +
                 nn[2] * (a[2] + b[2] + c[2])) /
                (3 * l);
    return acos(fmin(1, fmax(-1, cs)));
}

/* Energy sum_f (R_f / ref)^power over the hull faces of p, and the covering radius. */
static int energy(const double *p, int n, double power, double ref, double *e, double *r,
                  uint32_t **faces, int *nfaces) {
    uint32_t *f;
    int nf = hp_hull_build(p, n, &f);
    if (nf < 0) return nf;
    double sum = 0, worst = 0;
    for (int k = 0; k < nf; k++) {
        const uint32_t *t = &f[3 * k];
        double rf = circ_angle(p + 3 * t[0], p + 3 * t[1], p + 3 * t[2]);
        sum += pow(rf / ref, power);
        if (rf > worst) worst = rf;
    }
    if (faces) {
        free(*faces);
        *faces = f;
        *nfaces = nf;
    } else {
        free(f);
    }
    *e = sum;
    *r = worst;
    return 0;
}

/*
 * Refinement: gradient descent on E = sum over faces (R_f / R_ref)^power, a smooth stand-in for
 * the largest circumradius that also pulls the runners-up down (which the Lloyd step cannot
 * do). The triangulation is recomputed every step; a step is kept if E falls, with an adaptive
 * step length; the best configuration by true covering radius is returned in p.
 */
static int refine(double *p, int n, double power, int iters, double *radius) {
    size_t sz = sizeof(double) * 3 * (size_t)n;
    double *g = malloc(sz), *q = malloc(sz), *best = malloc(sz);
    if (!g || !q || !best) {
        free(g), free(q), free(best);
        return -2;
    }
    double ref = 1, e = 0, r = 0, step = 2e-3;
    uint32_t *f = NULL, *fq = NULL; /* hull of p (kept from the step that accepted p) and of q */
    int nf = 0, nfq = 0;
    int rc = energy(p, n, 1, 1, &e, &ref, NULL, NULL);
    if (!rc) rc = energy(p, n, power, ref, &e, &r, &f, &nf);
    double best_r = r;
    memcpy(best, p, sz);
    for (int it = 0; it < iters && !rc && step > 1e-8; it++) {
        memset(g, 0, sz);
        for (int k = 0; k < nf; k++) {
            const uint32_t *t = &f[3 * k];
            double pt[3][3];
            for (int j = 0; j < 3; j++) memcpy(pt[j], p + 3 * t[j], sizeof pt[j]);
            double rf = circ_angle(pt[0], pt[1], pt[2]);
            double rel = pow(rf / ref, power - 1);
            if (rel < 1e-6) continue; /* negligible weight: most faces, at high powers */
            double w = power / ref * rel;
            for (int j = 0; j < 3; j++)
                for (int c = 0; c < 3; c++) {
                    const double h = 1e-7;
                    double keep = pt[j][c];
                    pt[j][c] = keep + h;
                    double up = circ_angle(pt[0], pt[1], pt[2]);
                    pt[j][c] = keep - h;
                    double dn = circ_angle(pt[0], pt[1], pt[2]);
                    pt[j][c] = keep;
                    g[3 * t[j] + c] += w * (up - dn) / (2 * h);
                }
        }
        double gmax = 0;
        for (int i = 0; i < n; i++) {
            double *gi = g + 3 * i, k = dot(gi, p + 3 * i);
            for (int c = 0; c < 3; c++) gi[c] -= k * p[3 * i + c];
            double l = sqrt(dot(gi, gi));
            if (l > gmax) gmax = l;
        }
        if (gmax <= 0) break;
        for (int i = 0; i < n; i++) {
            for (int c = 0; c < 3; c++) q[3 * i + c] = p[3 * i + c] - step / gmax * g[3 * i + c];
            hp_vec3_unit(q + 3 * i);
        }
        double eq, rq;
        rc = energy(q, n, power, ref, &eq, &rq, &fq, &nfq);
        if (rc) break;
        if (eq < e) {
            uint32_t *swap = f;
            f = fq, fq = swap, nf = nfq;
            memcpy(p, q, sz);
            e = eq;
            r = rq;
            step *= 1.2;
            if (r < best_r) best_r = r, memcpy(best, p, sz);
        } else {
            step *= 0.5;
        }
    }
    memcpy(p, best, sz);
    free(g), free(q), free(best), free(f), free(fq);
    *radius = best_r;
    return rc;
}

static void make_view(hp_view *v, const double d[3]) {
    memcpy(v->dir, d, sizeof v->dir);
    double ref[3] = {0, 1, 0};
    if (fabs(d[1]) > 0.99) ref[1] = 0, ref[2] = 1;
    double k = dot(ref, d);
    for (int i = 0; i < 3; i++) v->up[i] = ref[i] - k * d[i];
    hp_vec3_unit(v->up);
    double x[3];
    hp_vec3_cross(x, v->up, v->dir);
    hp_vec3_unit(x);
    memcpy(v->rot, x, sizeof x);
    memcpy(v->rot + 3, v->up, sizeof v->up);
    memcpy(v->rot + 6, v->dir, sizeof v->dir);
}

int hp_views_generate(int n, hp_view *out, double *covering_radius_deg) {
    if (n < 4 || n > 10000 || !out) return -1;
    double *p = malloc(sizeof *p * 3 * (size_t)n);
    if (!p) return -2;
    spiral(p, n);
    double r = 0;
    /* Lloyd gets close quickly; the p-norm stages then balance the worst triangles, each
     * stage closer to the true minimax. */
    int rc = optimise(p, n, &r);
    if (!rc) rc = refine(p, n, 64, REFINE_ITERATIONS, &r);
    if (!rc) rc = refine(p, n, 256, REFINE_ITERATIONS, &r);
    if (!rc) rc = refine(p, n, 1024, REFINE_ITERATIONS, &r);
    if (!rc) {
        for (int i = 0; i < n; i++) {
            hp_vec3_unit(p + 3 * i);
            make_view(&out[i], p + 3 * i);
        }
        if (covering_radius_deg)
            *covering_radius_deg =
                hp_views_covering_radius(out[0].dir, n, sizeof(hp_view) / sizeof(double));
    }
    free(p);
    return rc;
}
