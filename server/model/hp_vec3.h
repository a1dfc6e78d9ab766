/* hp_vec3.h - the few 3-vector operations the model shares (inline, no state). */
#ifndef HP_VEC3_H
#define HP_VEC3_H

#include <math.h>

static inline void hp_vec3_unit(double v[3]) {
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; i++) v[i] /= l;
}

static inline void hp_vec3_cross(double r[3], const double a[3], const double b[3]) {
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

#endif
