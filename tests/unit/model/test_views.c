/* The 130 view directions: geometry of each view, covering radius, determinism. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "hp_test.h"
#include "hp_views.h"

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static double dot(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

int main(void) {
    enum { N = HP_VIEWS_COUNT };
    static hp_view a[N], b[N];
    double ra = 0, rb = 0, t0 = now();
    REQUIRE(hp_views_generate(N, a, &ra) == 0);
    double t1 = now();
    REQUIRE(hp_views_generate(N, b, &rb) == 0);
    printf("covering radius of %d views: %.4f deg (%.3f s)\n", N, ra, t1 - t0);
    CHECKF(ra <= 11.6, "covering radius %.4f", ra);
    CHECK(memcmp(a, b, sizeof a) == 0 && memcmp(&ra, &rb, sizeof ra) == 0);
    CHECK(fabs(hp_views_covering_radius(a[0].dir, N, sizeof(hp_view) / sizeof(double)) - ra) <
          1e-12);
    /* The octahedron's covering radius is atan(sqrt 2) (a face centre to its corners), with
     * its first direction given twice too: the hull took points 0 and 1 as its first edge. */
    const double oct[] = {1, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    double want = atan(sqrt(2.0)) * 180 / M_PI;
    CHECK(fabs(hp_views_covering_radius(oct + 3, 6, 3) - want) < 1e-9);
    CHECKF(fabs(hp_views_covering_radius(oct, 7, 3) - want) < 1e-9, "repeated first: %g",
           hp_views_covering_radius(oct, 7, 3));
    double min_sep = 10;
    for (int i = 0; i < N; i++) {
        const hp_view *v = &a[i];
        CHECKF(fabs(dot(v->dir, v->dir) - 1) < 1e-12, "view %d dir not unit", i);
        CHECKF(fabs(dot(v->up, v->up) - 1) < 1e-12, "view %d up not unit", i);
        CHECKF(fabs(dot(v->up, v->dir)) < 1e-12, "view %d up not orthogonal", i);
        /* up is +y projected (or +z near the poles of y): positive along it. */
        double ref = fabs(v->dir[1]) > 0.99 ? v->up[2] : v->up[1];
        CHECKF(ref > 0, "view %d up points away from its reference axis", i);
        const double *R = v->rot;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                CHECKF(fabs(dot(R + 3 * r, R + 3 * c) - (r == c)) < 1e-12, "view %d rot rows", i);
        double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
        CHECKF(fabs(det - 1) < 1e-12, "view %d det %g", i, det);
        double z[3] = {dot(R, v->dir), dot(R + 3, v->dir), dot(R + 6, v->dir)};
        double y[3] = {dot(R, v->up), dot(R + 3, v->up), dot(R + 6, v->up)};
        CHECKF(fabs(z[0]) < 1e-12 && fabs(z[1]) < 1e-12 && fabs(z[2] - 1) < 1e-12,
               "view %d dir -> +z", i);
        CHECKF(fabs(y[0]) < 1e-12 && fabs(y[1] - 1) < 1e-12 && fabs(y[2]) < 1e-12,
               "view %d up -> +y", i);
        for (int j = 0; j < i; j++) {
            double ang = acos(fmin(1, dot(v->dir, a[j].dir)));
            if (ang < min_sep) min_sep = ang;
        }
    }
    printf("smallest separation: %.3f deg\n", min_sep * 180 / M_PI);
    CHECK(min_sep * 180 / M_PI > 5); /* distinct, and no two views nearly repeat */
    /* Brute-force cross-check of the covering radius on a sampled sphere: no sample is
     * farther than the radius from its nearest view, and some come close to it. */
    double worst = 0;
    for (int k = 0; k < 20000; k++) {
        double z = 1 - (2.0 * k + 1) / 20000, r = sqrt(1 - z * z), ph = k * M_PI * (3 - sqrt(5.0));
        double p[3] = {r * cos(ph), r * sin(ph), z}, best = -1;
        for (int i = 0; i < N; i++) {
            double c = dot(p, a[i].dir);
            if (c > best) best = c;
        }
        double ang = acos(fmin(1, best)) * 180 / M_PI;
        if (ang > worst) worst = ang;
    }
    printf("sampled covering radius: %.4f deg\n", worst);
    CHECK(worst <= ra + 1e-9 && worst > ra - 0.5);
    hp_view small[4];
    CHECK(hp_views_generate(3, small, NULL) == -1);
    CHECK(hp_views_generate(4, small, NULL) == 0);
    return hp_test_report("test_views");
}
