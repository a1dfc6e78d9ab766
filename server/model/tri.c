/* Triangle proximity primitives (see hp_tri.h). Closest-point code after Ericson, RTCD 5.1. */
#include "hp_tri.h"

#include <math.h>

static double dot(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void sub(double r[3], const double a[3], const double b[3]) {
    r[0] = a[0] - b[0];
    r[1] = a[1] - b[1];
    r[2] = a[2] - b[2];
}

static double dist2(const double a[3], const double b[3]) {
    double d[3];
    sub(d, a, b);
    return dot(d, d);
}

static double clamp01(double t) {
    return t < 0 ? 0 : (t > 1 ? 1 : t);
}

static int same(const double a[3], const double b[3]) {
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

double hp_tri_point_dist2(const double p[3], const double a[3], const double b[3],
                          const double c[3]) {
    /* coincident vertices: the segment (or point) the triangle is; 0/0 below would be NaN */
    if (same(a, b)) return hp_tri_seg_dist2(p, p, a, c);
    if (same(a, c) || same(b, c)) return hp_tri_seg_dist2(p, p, a, b);
    double ab[3], ac[3], ap[3], bp[3], cp[3], q[3];
    sub(ab, b, a);
    sub(ac, c, a);
    sub(ap, p, a);
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return dist2(p, a);
    sub(bp, p, b);
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return dist2(p, b);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        if (d1 - d3 == 0) return dist2(p, a); /* |ab|^2 underflowed: a point */
        double v = d1 / (d1 - d3);
        for (int i = 0; i < 3; i++) q[i] = a[i] + v * ab[i];
        return dist2(p, q);
    }
    sub(cp, p, c);
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return dist2(p, c);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        if (d2 - d6 == 0) return dist2(p, a);
        double w = d2 / (d2 - d6);
        for (int i = 0; i < 3; i++) q[i] = a[i] + w * ac[i];
        return dist2(p, q);
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        if ((d4 - d3) + (d5 - d6) == 0) return dist2(p, b);
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int i = 0; i < 3; i++) q[i] = b[i] + w * (c[i] - b[i]);
        return dist2(p, q);
    }
    double den = va + vb + vc;
    if (den == 0) return dist2(p, a); /* degenerate triangle */
    double v = vb / den, w = vc / den;
    for (int i = 0; i < 3; i++) q[i] = a[i] + ab[i] * v + ac[i] * w;
    return dist2(p, q);
}

double hp_tri_seg_dist2(const double p1[3], const double q1[3], const double p2[3],
                        const double q2[3]) {
    double d1[3], d2[3], r[3], c1[3], c2[3];
    sub(d1, q1, p1);
    sub(d2, q2, p2);
    sub(r, p1, p2);
    double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
    double s, t;
    if (a <= 0 && e <= 0) return dist2(p1, p2);
    if (a <= 0) {
        s = 0;
        t = clamp01(f / e);
    } else {
        double c = dot(d1, r);
        if (e <= 0) {
            t = 0;
            s = clamp01(-c / a);
        } else {
            double b = dot(d1, d2), den = a * e - b * b;
            s = den > 0 ? clamp01((b * f - c * e) / den) : 0;
            t = (b * s + f) / e;
            if (t < 0) {
                t = 0;
                s = clamp01(-c / a);
            } else if (t > 1) {
                t = 1;
                s = clamp01((b - c) / a);
            }
        }
    }
    for (int i = 0; i < 3; i++) {
        c1[i] = p1[i] + d1[i] * s;
        c2[i] = p2[i] + d2[i] * t;
    }
    return dist2(c1, c2);
}

/* Six times the signed volume of tetrahedron abcd. */
static double orient3(const double a[3], const double b[3], const double c[3], const double d[3]) {
    double ad[3], bd[3], cd[3];
    sub(ad, a, d);
    sub(bd, b, d);
    sub(cd, c, d);
    return ad[0] * (bd[1] * cd[2] - bd[2] * cd[1]) - ad[1] * (bd[0] * cd[2] - bd[2] * cd[0]) +
           ad[2] * (bd[0] * cd[1] - bd[1] * cd[0]);
}

int hp_tri_seg_crosses(const double p[3], const double q[3], const double a[3], const double b[3],
                       const double c[3]) {
    /* Each end's side of the plane, as its height times |normal|, measured from a vertex of the
     * triangle (orient3 from p would grow with |p - a|^3 and drown a small triangle). Rounding
     * makes the signs of a (nearly) coplanar configuration meaningless: a height of 1e-9 |pq|
     * (which scales with the area, so a sliver's plane is as sharp as a fat triangle's), but
     * never less than 1e-12 of the terms' magnitude |ab| |ac| |ap| (the rounding does not shrink
     * with the area), counts as on the plane. Both ends on it: left to the distance terms. One:
     * touching, tested below. */
    double ab[3], ac[3], n[3], ap[3], aq[3];
    sub(ab, b, a);
    sub(ac, c, a);
    sub(ap, p, a);
    sub(aq, q, a);
    n[0] = ab[1] * ac[2] - ab[2] * ac[1];
    n[1] = ab[2] * ac[0] - ab[0] * ac[2];
    n[2] = ab[0] * ac[1] - ab[1] * ac[0];
    double op = dot(n, ap), oq = dot(n, aq), edges = sqrt(dot(ab, ab) * dot(ac, ac));
    double area = 1e-9 * sqrt(dot(n, n) * dist2(p, q));
    double tp = fmax(area, 1e-12 * edges * sqrt(dot(ap, ap)));
    double tq = fmax(area, 1e-12 * edges * sqrt(dot(aq, aq)));
    if (fabs(op) <= tp) op = 0;
    if (fabs(oq) <= tq) oq = 0;
    if (op == 0 && oq == 0) return 0;
    if ((op > 0 && oq > 0) || (op < 0 && oq < 0)) return 0;
    double s1 = orient3(p, q, a, b), s2 = orient3(p, q, b, c), s3 = orient3(p, q, c, a);
    /* The line through pq passes through the closed triangle iff the three agree in sign. */
    if ((s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)) return 1;
    return 0;
}

static double longest_edge2(const double *const t[3]) {
    double m = 0;
    for (int i = 0; i < 3; i++) {
        double d = dist2(t[i], t[(i + 1) % 3]);
        if (d > m) m = d;
    }
    return m;
}

int hp_tri_tri_intersect(const double *const a[3], const double *const b[3]) {
    /* Crossing edges, or (coplanar overlap) an edge pair or vertex-face pair at distance 0,
     * which rounding leaves a few ulps above 0: within 1e-12 of the triangles' size counts. */
    double la = longest_edge2(a), lb = longest_edge2(b);
    return hp_tri_tri_dist2(a, b) <= 1e-24 * (la > lb ? la : lb);
}

double hp_tri_tri_dist2(const double *const a[3], const double *const b[3]) {
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            if (isnan(a[i][k]) || isnan(b[i][k])) return 0; /* broken input: touching */
    for (int i = 0; i < 3; i++) {
        if (hp_tri_seg_crosses(a[i], a[(i + 1) % 3], b[0], b[1], b[2])) return 0;
        if (hp_tri_seg_crosses(b[i], b[(i + 1) % 3], a[0], a[1], a[2])) return 0;
    }
    /* Disjoint triangles: the closest pair is vertex-face or edge-edge. */
    double best = INFINITY;
    for (int i = 0; i < 3; i++) {
        double d = hp_tri_point_dist2(a[i], b[0], b[1], b[2]);
        if (d < best) best = d;
        d = hp_tri_point_dist2(b[i], a[0], a[1], a[2]);
        if (d < best) best = d;
        for (int j = 0; j < 3; j++) {
            d = hp_tri_seg_dist2(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3]);
            if (d < best) best = d;
        }
    }
    return best < INFINITY ? best : 0; /* no finite term (infinite coordinates): touching */
}
