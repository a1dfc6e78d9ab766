/* Every part in every setting is a valid solid with usable core data, and clears the palm. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "hp_aabb.h"
#include "hp_collide.h"
#include "hp_hand.h"
#include "hp_mesh.h"
#include "hp_test.h"
#include "hp_tri.h"

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

/* Generalised winding number (solid angles): about 1 inside, 0 outside. */
static double winding(const hp_mesh *m, const double p[3]) {
    double sum = 0;
    for (uint32_t t = 0; t < m->nt; t++) {
        double a[3], b[3], c[3];
        for (int i = 0; i < 3; i++) {
            a[i] = m->v[3 * m->tri[3 * t] + i] - p[i];
            b[i] = m->v[3 * m->tri[3 * t + 1] + i] - p[i];
            c[i] = m->v[3 * m->tri[3 * t + 2] + i] - p[i];
        }
        double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        double lc = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                     a[2] * (b[0] * c[1] - b[1] * c[0]);
        double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        double bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
        double ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
        sum += 2 * atan2(det, la * lb * lc + ab * lc + bc * la + ca * lb);
    }
    return sum / (4 * M_PI);
}

/* 1 if segment pq crosses a triangle of m not incident to vertex `skip` (or any if skip < 0). */
static int segment_hits(const hp_mesh *m, const double p[3], const double q[3], int64_t skip) {
    for (uint32_t t = 0; t < m->nt; t++) {
        const uint32_t *i = &m->tri[3 * t];
        if ((int64_t)i[0] == skip || (int64_t)i[1] == skip || (int64_t)i[2] == skip) continue;
        if (hp_tri_seg_crosses(p, q, &m->v[3 * i[0]], &m->v[3 * i[1]], &m->v[3 * i[2]])) return 1;
    }
    return 0;
}

static void check_core(const hp_part_mesh *pm, const char *what) {
    const hp_mesh *m = &pm->mesh;
    REQUIRE(pm->ncore >= 2 && pm->core && pm->core_parent && pm->vertex_core);
    CHECKF(pm->core_parent[0] == -1, "%s: root", what);
    int tree_ok = 1, inside_ok = 1, seg_ok = 1, vc_ok = 1;
    for (uint32_t i = 0; i < pm->ncore; i++) {
        if (i > 0 && (pm->core_parent[i] < 0 || (uint32_t)pm->core_parent[i] >= i)) tree_ok = 0;
        if (winding(m, &pm->core[3 * i]) < 0.99) inside_ok = 0;
        if (i > 0 && pm->core_parent[i] >= 0 &&
            segment_hits(m, &pm->core[3 * i], &pm->core[3 * pm->core_parent[i]], -1))
            seg_ok = 0;
    }
    CHECKF(tree_ok, "%s: core tree", what);
    CHECKF(inside_ok, "%s: a core point is outside", what);
    CHECKF(seg_ok, "%s: a core segment leaves the solid", what);
    /* Vertex to core: the segment must start inward (against the vertex normal) and cross no
     * other triangle. Sampled: the brute force is quadratic. */
    double *nrm = calloc(3 * (size_t)m->nv, sizeof *nrm);
    REQUIRE(nrm);
    for (uint32_t t = 0; t < m->nt; t++) {
        const double *a = &m->v[3 * m->tri[3 * t]], *b = &m->v[3 * m->tri[3 * t + 1]],
                     *c = &m->v[3 * m->tri[3 * t + 2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
               w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) nrm[3 * m->tri[3 * t + k] + i] += n[i];
    }
    for (uint32_t v = 0; v < m->nv; v++) {
        if (pm->vertex_core[v] >= pm->ncore) {
            vc_ok = 0;
            continue;
        }
        const double *p = &m->v[3 * v], *c = &pm->core[3 * pm->vertex_core[v]];
        double d[3] = {c[0] - p[0], c[1] - p[1], c[2] - p[2]};
        if (d[0] * nrm[3 * v] + d[1] * nrm[3 * v + 1] + d[2] * nrm[3 * v + 2] >= 0) vc_ok = 0;
        if (v % 13 == 0 && segment_hits(m, p, c, v)) vc_ok = 0;
    }
    free(nrm);
    CHECKF(vc_ok, "%s: a vertex-to-core segment leaves the solid", what);
}

static void check_parts(void) {
    char err[256], what[64];
    hp_part_mesh palm;
    REQUIRE(hp_hand_part_mesh(HP_PART_PALM, 0, NULL, &palm, err, sizeof err) == 0);
    hp_aabb palm_tree;
    REQUIRE(hp_aabb_build(&palm_tree, &palm.mesh, err, sizeof err) == 0);
    double min_clear = 1e9;
    for (int p = 0; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            snprintf(what, sizeof what, "%s/%s", hp_hand_part_name(p),
                     hp_hand_setting_get(p, s)->name);
            hp_part_mesh pm;
            int rc = hp_hand_part_mesh(p, s, NULL, &pm, err, sizeof err);
            CHECKF(rc == 0, "%s: %s", what, err);
            if (rc) continue;
            CHECK(pm.part == p && pm.setting == s);
            const hp_mesh *m = &pm.mesh;
            if (p == HP_PART_PALM)
                CHECKF(m->nt >= 1000 && m->nt <= 3000, "%s: %u triangles", what, m->nt);
            else
                CHECKF(m->nt >= 600 && m->nt <= 1500, "%s: %u triangles", what, m->nt);
            CHECKF(hp_mesh_check_degenerate(m, err, sizeof err) == 0, "%s: %s", what, err);
            CHECKF(hp_mesh_check_closed(m, err, sizeof err) == 0, "%s: %s", what, err);
            CHECKF(hp_mesh_signed_volume(m) > 0, "%s: volume %g", what, hp_mesh_signed_volume(m));
            CHECKF(hp_mesh_check_self_intersection(m, err, sizeof err) == 0, "%s: %s", what, err);
            check_core(&pm, what);
            if (p == HP_PART_PALM) {
                for (int f = 1; f < HP_NPARTS; f++) CHECK(pm.hub[f] > 0 && pm.hub[f] < pm.ncore);
            } else {
                /* Root = base cap centre, on the line from the palm centre through the hub. */
                const double *c = palm.core, *h = &palm.core[3 * palm.hub[p]], *r = pm.core;
                double u[3] = {h[0] - c[0], h[1] - c[1], h[2] - c[2]};
                double w[3] = {r[0] - c[0], r[1] - c[1], r[2] - c[2]};
                double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                               u[0] * w[1] - u[1] * w[0]};
                double lu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
                CHECKF(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) / lu < 1e-6,
                       "%s: hub not aligned", what);
                for (int f = 0; f < HP_NPARTS; f++) CHECK(pm.hub[f] == 0);
                hp_aabb tree;
                REQUIRE(hp_aabb_build(&tree, m, err, sizeof err) == 0);
                double d = hp_collide_distance(&palm.mesh, &palm_tree, m, &tree, 10);
                CHECKF(d > HP_COLLIDE_CLEARANCE_MM, "%s: %.3f mm from the palm", what, d);
                if (d < min_clear) min_clear = d;
                hp_aabb_free(&tree);
            }
            hp_part_mesh_free(&pm);
        }
    printf("smallest finger-palm distance: %.3f mm\n", min_clear);
    hp_aabb_free(&palm_tree);
    hp_part_mesh_free(&palm);
}

static void check_api(void) {
    static const char *names[] = {"palm", "thumb", "index", "middle", "ring", "pinky"};
    static const char *colors[] = {"#e61ae6", "#e61a1a", "#e6e61a",
                                   "#1ae61a", "#1ae6e6", "#1a1ae6"};
    static const int counts[] = {1, 7, 9, 8, 9, 9};
    for (int p = 0; p < HP_NPARTS; p++) {
        CHECK(strcmp(hp_hand_part_name(p), names[p]) == 0);
        CHECK(strcmp(hp_hand_part_color(p), colors[p]) == 0);
        CHECK(hp_hand_nsettings(p) == counts[p]);
        for (int s = 0; s < counts[p]; s++) {
            const hp_hand_setting *st = hp_hand_setting_get(p, s);
            REQUIRE(st && st->name);
            CHECK(st->njoints == (p ? 4 : 0));
        }
        CHECK(hp_hand_setting_get(p, counts[p]) == NULL);
    }
    CHECK(hp_hand_part_name(6) == NULL && hp_hand_part_color(-1) == NULL);
    CHECK(hp_hand_nsettings(7) == 0);
    char err[128];
    hp_part_mesh pm;
    CHECK(hp_hand_part_mesh(2, 9, NULL, &pm, err, sizeof err) == -1);
    hp_hand_tess bad;
    hp_hand_tess_default(&bad);
    bad.ring_points = 2;
    CHECK(hp_hand_part_mesh(2, 0, &bad, &pm, err, sizeof err) == -1);
    hp_part_mesh_free(NULL);
    hp_mesh_free(NULL);
    /* A coarser tessellation is still valid. */
    hp_hand_tess coarse = {3, 8, 2, 6, 12};
    CHECK(hp_hand_part_mesh(HP_PART_MIDDLE, 7, &coarse, &pm, err, sizeof err) == 0);
    CHECKF(hp_mesh_validate(&pm.mesh, err, sizeof err) == 0, "coarse: %s", err);
    hp_part_mesh_free(&pm);
}

/* Hand-made meshes: each check must catch its defect. */
static void check_checks(void) {
    double v[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    uint32_t t[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    hp_mesh m = {v, t, 4, 4};
    char err[128];
    CHECK(hp_mesh_validate(&m, err, sizeof err) == 0);
    CHECK(fabs(hp_mesh_signed_volume(&m) - 1.0 / 6) < 1e-12);
    uint32_t flipped[12];
    memcpy(flipped, t, sizeof t);
    flipped[1] = 1, flipped[2] = 2;
    hp_mesh f = {v, flipped, 4, 4};
    CHECK(hp_mesh_check_closed(&f, err, sizeof err) == -1);
    hp_mesh open = {v, t, 4, 3};
    CHECK(hp_mesh_check_closed(&open, err, sizeof err) == -1);
    uint32_t inv[12] = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
    hp_mesh in = {v, inv, 4, 4};
    CHECK(hp_mesh_check_closed(&in, err, sizeof err) == 0);
    CHECK(hp_mesh_validate(&in, err, sizeof err) == -1); /* negative volume */
    /* Two overlapping tetrahedra in one mesh: closed, positive, but self-intersecting. */
    double v2[24];
    memcpy(v2, v, sizeof v);
    for (int i = 0; i < 12; i++) v2[12 + i] = v[i] + 0.3;
    uint32_t t2[24];
    for (int i = 0; i < 12; i++) t2[i] = t[i], t2[12 + i] = t[i] + 4;
    hp_mesh two = {v2, t2, 8, 8};
    CHECK(hp_mesh_check_closed(&two, err, sizeof err) == 0);
    CHECK(hp_mesh_check_self_intersection(&two, err, sizeof err) == -1);
    /* Apart, they pass. */
    for (int i = 0; i < 12; i++) v2[12 + i] = v[i] + 3;
    CHECK(hp_mesh_validate(&two, err, sizeof err) == 0);
    double degen[12] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 0, 1};
    hp_mesh dg = {degen, t, 4, 4};
    CHECK(hp_mesh_check_degenerate(&dg, err, sizeof err) == -1);
    /* Transform: rotation keeps the volume; a reflection is re-oriented to stay outward. */
    hp_mesh c;
    REQUIRE(hp_mesh_copy(&c, &m) == 0);
    double rot[12] = {0, -1, 0, 5, 1, 0, 0, -2, 0, 0, 1, 7};
    hp_mesh_transform(&c, rot);
    CHECK(fabs(hp_mesh_signed_volume(&c) - 1.0 / 6) < 1e-12);
    CHECK(fabs(c.v[3] - 5) < 1e-12 && fabs(c.v[4] - -1) < 1e-12 && fabs(c.v[5] - 7) < 1e-12);
    double mirror[12] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    hp_mesh_transform(&c, mirror);
    CHECK(hp_mesh_validate(&c, err, sizeof err) == 0);
    hp_mesh_free(&c);
    CHECK(c.v == NULL && c.nt == 0);
}

/* hp_mesh_check_self_intersection of two triangles (nv points) beside a tetrahedron at x = 100:
 * 0, or -1 when they intersect (any other failure fails the test). */
static int soup_check(const double *pts, uint32_t nv, const uint32_t *tris) {
    static const double tet[] = {100, 0, 0, 101, 0, 0, 100, 1, 0, 100, 0, 1};
    static const uint32_t tt[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    double v[3 * 16];
    uint32_t t[3 * 6];
    REQUIRE(nv + 4 <= 16);
    memcpy(v, pts, 3 * nv * sizeof *v);
    memcpy(v + 3 * nv, tet, sizeof tet);
    memcpy(t, tris, 6 * sizeof *t);
    for (int i = 0; i < 12; i++) t[6 + i] = tt[i] + nv;
    hp_mesh m = {v, t, nv + 4, 6};
    char err[128] = "";
    int rc = hp_mesh_check_self_intersection(&m, err, sizeof err);
    CHECKF(rc == 0 || strstr(err, "intersect"), "%s", err);
    return rc;
}

/* Overlaps the self-intersection test used to miss: faces folded onto each other across a shared
 * edge, a face given twice, coplanar triangles overlapping beyond a shared vertex or with none,
 * and a sliver pierced through its interior. Each passed hp_mesh_validate or the check. */
static void check_overlaps(void) {
    char err[128];
    /* a tetrahedron, and far from it a square pocket of zero thickness whose top and bottom are
     * triangulated along different diagonals: closed, positive volume, overlapping faces */
    double v[] = {0,  0, 0,   1,  0, 0,   0,  1, 0,   0,  0, 1,
                  10, 0, 0.3, 12, 0, 0.3, 12, 2, 0.3, 10, 2, 0.3};
    uint32_t pocket[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 4, 5, 6, 4, 6, 7, 4, 7, 5, 5, 7, 6};
    hp_mesh m = {v, pocket, 8, 8};
    CHECK(hp_mesh_check_closed(&m, err, sizeof err) == 0);
    CHECK(hp_mesh_validate(&m, err, sizeof err) == -1 && strstr(err, "intersect"));
    uint32_t twice[] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 4, 5, 6, 4, 6, 5};
    hp_mesh d = {v, twice, 7, 6};
    CHECK(hp_mesh_check_closed(&d, err, sizeof err) == 0);
    CHECK(hp_mesh_validate(&d, err, sizeof err) == -1 && strstr(err, "intersect"));
    /* triangle soups beside a tetrahedron far away (the checks want a solid's worth): coplanar
     * in z = 3x + 7y, overlapping with a shared vertex (4), and with none */
    CHECK(soup_check((const double[]){0, 0, 0, 4, 0, 12, 0, 4, 28, 3, 3, 30}, 4,
                     (const uint32_t[]){0, 1, 2, 0, 3, 1}) == -1);
    CHECK(soup_check((const double[]){0, 0, 0, 4, 0, 12, 0, 4, 28, 1, 1, 10, 5, 1, 22, 1, 5, 38}, 6,
                     (const uint32_t[]){0, 1, 2, 3, 4, 5}) == -1);
    /* a sliver 10 mm long and 5e-9 mm wide, pierced 1 mm deep through its interior */
    CHECK(soup_check((const double[]){0, 0, 0, 10, 0, 0, 10, 5e-9, 0, 9.5, 2e-9, -1, 9.5, 2e-9, 1,
                                      12, 3, 0},
                     6, (const uint32_t[]){0, 1, 2, 3, 4, 5}) == -1);
    /* a fan of two coplanar triangles meeting only at the shared vertex passes */
    CHECK(soup_check((const double[]){0, 0, 0, 4, 0, 0, 0, 4, 0, -4, 0, 0, 0, -4, 0}, 5,
                     (const uint32_t[]){0, 1, 2, 0, 3, 4}) == 0);
}

int main(void) {
    double t0 = now();
    check_api();
    check_checks();
    check_overlaps();
    check_parts();
    printf("test_mesh: %.2f s\n", now() - t0);
    return hp_test_report("test_mesh");
}
