/* The collision table: primitives on hand-made triangles, then the hand's own table. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "hp_aabb.h"
#include "hp_collide.h"
#include "hp_hand.h"
#include "hp_test.h"
#include "hp_tri.h"

/* What the current geometry gives; a change of the hand must update it knowingly. */
#define EXPECTED_VALID 30030u

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static double tri_dist(const double a[9], const double b[9]) {
    const double *pa[3] = {a, a + 3, a + 6}, *pb[3] = {b, b + 3, b + 6};
    return sqrt(hp_tri_tri_dist2(pa, pb));
}

static void check_primitives(void) {
    double t[9] = {0, 0, 0, 4, 0, 0, 0, 4, 0};
    double pierce[9] = {1, 1, -1, 1, 1, 1, 3, 3, 1}; /* edge pierces t */
    double above[9] = {0, 0, 1, 4, 0, 1, 0, 4, 1};   /* parallel, 1 above */
    double graze[9] = {0, 0, 0.2, 4, 0, 0.2, 0, 4, 0.2};
    double edge[9] = {5, -1, 0.1, 5, 5, 0.1, 8, 2, 3}; /* edge-edge closest pair */
    double coplanar_in[9] = {0.5, 0.5, 0, 1, 0.5, 0, 0.5, 1, 0};
    double coplanar_out[9] = {5, 5, 0, 6, 5, 0, 5, 6, 0};
    const double *pa[3] = {t, t + 3, t + 6}, *pb[3] = {pierce, pierce + 3, pierce + 6};
    CHECK(tri_dist(t, pierce) == 0 && hp_tri_tri_intersect(pa, pb));
    CHECK(fabs(tri_dist(t, above) - 1) < 1e-12);
    CHECK(fabs(tri_dist(t, graze) - 0.2) < 1e-12);
    CHECK(tri_dist(t, coplanar_in) == 0);
    CHECK(fabs(tri_dist(t, coplanar_out) - 6 / sqrt(2.0)) < 1e-12); /* (5,5) to x + y = 4 */
    /* Closest points: edge (5,-1,.1)-(5,5,.1) to t's hypotenuse x+y=4 at the vertex (4,0,0). */
    CHECK(fabs(tri_dist(t, edge) - sqrt(1 + 0.01)) < 1e-9);

    /* A degenerate triangle (two vertices equal) is the segment it is: 0/0 made the distance
     * NaN, which every comparison took for "clear" (0.1 mm apart, in one argument order). */
    double plane[9] = {0.1, 0, 2, 0.1, 1, 2, 0.1, 0, 3}, seg[9] = {0, 0, 1, 0, 0, 1, 0, 0, 5};
    CHECKF(fabs(tri_dist(plane, seg) - 0.1) < 1e-12 && fabs(tri_dist(seg, plane) - 0.1) < 1e-12,
           "degenerate: %g %g", tri_dist(plane, seg), tri_dist(seg, plane));
    double nan_tri[9] = {NAN, 0, 0, 1, 0, 0, 0, 1, 0}, far_nan[9] = {NAN, 0, 0, 90, 0, 0, 0, 90, 9};
    CHECK(tri_dist(t, nan_tri) == 0); /* broken input reads as touching: the conservative side */
    CHECK(tri_dist(t, far_nan) == 0);
    double o[3] = {0, 0, 0}, x10[3] = {10, 0, 0}, p1[3] = {5, 1, 0}, p2[3] = {12, 0, 0};
    CHECK(hp_tri_point_dist2(p1, o, o, x10) == 1 && hp_tri_point_dist2(p2, o, o, x10) == 4);
    CHECK(hp_tri_point_dist2(p1, o, x10, o) == 1 && hp_tri_point_dist2(p1, x10, o, o) == 1);

    /* Two coplanar slivers 1 x 0.001, 3 apart, turned every way: a plane tolerance scaled by the
     * area alone fell below orient3's rounding and read them as crossing about once in 20. */
    uint64_t rs = 7;
    int touching = 0;
    for (int k = 0; k < 2000; k++) {
        double q[4], n2 = 0;
        for (int i = 0; i < 4; i++) {
            rs = rs * 6364136223846793005ull + 1442695040888963407ull;
            q[i] = (double)(rs >> 11) / 9007199254740992.0 - 0.5;
            n2 += q[i] * q[i];
        }
        for (int i = 0; i < 4; i++) q[i] /= sqrt(n2);
        double a = q[0], b = q[1], c = q[2], d = q[3];
        double R[9] = {a * a + b * b - c * c - d * d, 2 * (b * c - a * d),
                       2 * (b * d + a * c),           2 * (b * c + a * d),
                       a * a - b * b + c * c - d * d, 2 * (c * d - a * b),
                       2 * (b * d - a * c),           2 * (c * d + a * b),
                       a * a - b * b - c * c + d * d};
        const double sl[18] = {0, 0, 10, 1, 1e-3, 10, 0, 1e-3, 10,
                               4, 0, 10, 5, 1e-3, 10, 4, 1e-3, 10};
        double w[18];
        for (int v = 0; v < 6; v++)
            for (int r = 0; r < 3; r++)
                w[3 * v + r] = R[3 * r] * sl[3 * v] + R[3 * r + 1] * sl[3 * v + 1] +
                               R[3 * r + 2] * sl[3 * v + 2] + 37.3;
        touching += fabs(tri_dist(w, w + 9) - 3) > 1e-6;
    }
    CHECKF(touching == 0, "%d of 2000 turned sliver pairs not 3 apart", touching);

    /* Two unit tetrahedra at a gap along x: collide at 0.2 mm, free at 0.3 mm. */
    for (int k = 0; k < 2; k++) {
        double gap = k ? 0.3 : 0.2;
        double va[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
        double vb[12] = {-1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1};
        for (int i = 0; i < 4; i++) vb[3 * i] -= gap;
        /* b is mirrored in x, so the far vertex is at -1 - gap; face x = -gap faces a's x=0. */
        uint32_t tr[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
        uint32_t trb[12] = {1, 2, 0, 1, 0, 3, 1, 3, 2, 0, 2, 3};
        hp_mesh a = {va, tr, 4, 4}, b = {vb, trb, 4, 4};
        char err[128];
        hp_aabb ta, tb;
        REQUIRE(hp_aabb_build(&ta, &a, err, sizeof err) == 0);
        REQUIRE(hp_aabb_build(&tb, &b, err, sizeof err) == 0);
        uint32_t wa = 99, wb = 99;
        int hit = hp_collide_meshes(&a, &ta, &b, &tb, HP_COLLIDE_CLEARANCE_MM, &wa, &wb);
        CHECKF(hit == (k == 0), "gap %.1f: hit %d", gap, hit);
        if (hit) CHECK(wa < 4 && wb < 4);
        CHECK(fabs(hp_collide_distance(&a, &ta, &b, &tb, 10) - gap) < 1e-12);
        hp_aabb_free(&ta);
        hp_aabb_free(&tb);
    }
}

/* Brute force over all triangle pairs (with a per-pair box prefilter): 1 if any is close. */
static int brute_close(const hp_mesh *a, const hp_mesh *b, double clearance) {
    for (uint32_t i = 0; i < a->nt; i++) {
        const double *pa[3];
        double lo[3], hi[3];
        for (int k = 0; k < 3; k++) pa[k] = &a->v[3 * a->tri[3 * i + k]];
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(pa[0][c], fmin(pa[1][c], pa[2][c])) - clearance;
            hi[c] = fmax(pa[0][c], fmax(pa[1][c], pa[2][c])) + clearance;
        }
        for (uint32_t j = 0; j < b->nt; j++) {
            const double *pb[3];
            int out = 0;
            for (int k = 0; k < 3; k++) pb[k] = &b->v[3 * b->tri[3 * j + k]];
            for (int c = 0; c < 3 && !out; c++)
                out = fmax(pb[0][c], fmax(pb[1][c], pb[2][c])) < lo[c] ||
                      fmin(pb[0][c], fmin(pb[1][c], pb[2][c])) > hi[c];
            if (!out && hp_tri_tri_dist2(pa, pb) <= clearance * clearance) return 1;
        }
    }
    return 0;
}

static int brute_pair(int pa, int sa, int pb, int sb) {
    hp_part_mesh x, y;
    char err[128];
    REQUIRE(hp_hand_part_mesh(pa, sa, NULL, &x, err, sizeof err) == 0);
    REQUIRE(hp_hand_part_mesh(pb, sb, NULL, &y, err, sizeof err) == 0);
    int r = brute_close(&x.mesh, &y.mesh, HP_COLLIDE_CLEARANCE_MM);
    hp_part_mesh_free(&x);
    hp_part_mesh_free(&y);
    return r;
}

int main(void) {
    check_primitives();
    char err[256];
    hp_collide_result r;
    double t0 = now();
    int rc = hp_collide_table(NULL, &r, err, sizeof err);
    double t1 = now();
    REQUIRE(rc == 0 || (fprintf(stderr, "%s\n", err), 0));
    uint32_t valid = hp_collide_count_valid(&r);
    printf("collision table: %.2f s; valid combinations %u of %u (%.1f%%); palm clearance "
           "%.3f mm (%s/%s)\n",
           t1 - t0, valid, HP_COLLIDE_NCOMBINATIONS, 100.0 * valid / HP_COLLIDE_NCOMBINATIONS,
           r.palm_clearance, hp_hand_part_name(r.palm_clearance_part),
           hp_hand_setting_get(r.palm_clearance_part, r.palm_clearance_setting)->name);
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++)
            if (r.nincompatible[a][b])
                printf("  %s-%s: %u incompatible setting pairs\n", hp_hand_part_name(a),
                       hp_hand_part_name(b), r.nincompatible[a][b]);
    CHECKF(valid == EXPECTED_VALID, "valid %u", valid);
    CHECK(valid >= 0.3 * HP_COLLIDE_NCOMBINATIONS && valid <= 0.95 * HP_COLLIDE_NCOMBINATIONS);
    CHECK(r.palm_clearance > HP_COLLIDE_CLEARANCE_MM);
    CHECK(r.nincompatible[HP_PART_THUMB][HP_PART_INDEX] > 0);
    CHECK(r.nincompatible[HP_PART_INDEX][HP_PART_MIDDLE] > 0);

    /* combination_ok agrees with the matrices and names the pair. */
    int all_straight[HP_NPARTS] = {0, 0, 0, 0, 0, 0};
    char why[128];
    CHECK(hp_collide_combination_ok(&r, all_straight, why, sizeof why) == 1);
    int bad_range[HP_NPARTS] = {0, 7, 0, 0, 0, 0};
    CHECK(hp_collide_combination_ok(&r, bad_range, why, sizeof why) == -1);

    /* Verify a sample of flagged and free pairs by brute force: the first flagged pair of each
     * finger pair, and the first free pair after it. */
    int flagged = 0, free_checked = 0;
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++) {
            const bool *m = r.incompatible[a][b];
            REQUIRE(m);
            int nb = r.nsettings[b], n = r.nsettings[a] * nb, first = -1;
            for (int k = 0; k < n && first < 0; k++)
                if (m[k]) first = k;
            if (first < 0) continue;
            int s[HP_NPARTS] = {0, 0, 0, 0, 0, 0};
            /* A combination holding this pair, other fingers chosen free of conflicts where
             * possible: the name list must contain the pair. */
            s[a] = first / nb, s[b] = first % nb;
            CHECK(hp_collide_combination_ok(&r, s, why, sizeof why) == 0);
            char pair[32];
            snprintf(pair, sizeof pair, "%s-%s", hp_hand_part_name(a), hp_hand_part_name(b));
            CHECKF(strstr(why, pair) != NULL, "why '%s' lacks %s", why, pair);
            CHECKF(brute_pair(a, s[a], b, s[b]), "%s %d/%d not close by brute force", pair, s[a],
                   s[b]);
            flagged++;
            for (int k = first + 1; k < n; k++)
                if (!m[k]) {
                    CHECKF(!brute_pair(a, k / nb, b, k % nb), "%s %d/%d close by brute force", pair,
                           k / nb, k % nb);
                    free_checked++;
                    break;
                }
        }
    printf("brute-force verified %d flagged and %d free pairs\n", flagged, free_checked);
    CHECK(flagged >= 3);
    hp_collide_result_free(&r);
    hp_collide_result_free(NULL);
    printf("test_collide: %.2f s\n", now() - t0);
    return hp_test_report("test_collide");
}
