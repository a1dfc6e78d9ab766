/*
 * test_determinism.c - random poses: the same seed gives the same truth and the same encoded
 * picture, different seeds differ; every truth keeps its promises (unit direction, the views'
 * up and rotation convention, roll in [0, 360), each finger's joints on the segment between two
 * of its settings, nearest view and settings equal to a brute-force search, no two parts within
 * the collision clearance on freshly built meshes); directions spread over the sphere; and the
 * continuous mesh builder reproduces every table setting's mesh bit for bit. Environment:
 * HP_SYNTH_SEEDS (default 150).
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_aabb.h"
#include "hp_collide.h"
#include "hp_synth_image.h"
#include "hp_test.h"

/* seed 1, as first drawn (splitmix64 stream 1: z, phi, roll) */
#define PINNED_ROLL 70.2617052462354
#define PINNED_DX -0.30043479534164691
#define PINNED_DY 0.95280275750854171
#define PINNED_DZ 0.043655916347521861

static double dot3(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static int same_part_mesh(const hp_part_mesh *a, const hp_part_mesh *b) {
    return a->mesh.nv == b->mesh.nv && a->mesh.nt == b->mesh.nt && a->ncore == b->ncore &&
           !memcmp(a->mesh.v, b->mesh.v, 3 * sizeof(double) * a->mesh.nv) &&
           !memcmp(a->mesh.tri, b->mesh.tri, 3 * sizeof(uint32_t) * a->mesh.nt) &&
           !memcmp(a->core, b->core, 3 * sizeof(double) * a->ncore) &&
           !memcmp(a->core_parent, b->core_parent, sizeof(int32_t) * a->ncore) &&
           !memcmp(a->vertex_core, b->vertex_core, sizeof(uint32_t) * a->mesh.nv) &&
           !memcmp(a->hub, b->hub, sizeof a->hub);
}

static void test_table_meshes(void) {
    char err[256];
    for (int p = 1; p < HP_NPARTS; p++)
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            const hp_hand_setting *st = hp_hand_setting_get(p, s);
            double j[HP_HAND_MAX_JOINTS];
            for (int k = 0; k < st->njoints; k++) j[k] = st->joints[k].deg;
            hp_part_mesh a, b;
            REQUIRE(hp_hand_part_mesh(p, s, NULL, &a, err, sizeof err) == 0);
            REQUIRE(hp_hand_part_mesh_joints(p, j, NULL, &b, err, sizeof err) == 0);
            CHECKF(same_part_mesh(&a, &b), "%s/%s", hp_hand_part_name(p), st->name);
            CHECK(b.setting == -1 && b.part == p);
            hp_part_mesh_free(&a);
            hp_part_mesh_free(&b);
        }
}

/* 1 if joints lie on the segment between two settings of the finger (within 1e-9 degrees). */
static int between_settings(int p, const double *j) {
    int n = hp_hand_nsettings(p);
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            const hp_hand_setting *A = hp_hand_setting_get(p, a), *B = hp_hand_setting_get(p, b);
            double t = -1;
            for (int k = 0; k < 4; k++) {
                double d = B->joints[k].deg - A->joints[k].deg;
                if (d != 0) t = (j[k] - A->joints[k].deg) / d;
            }
            if (t == -1) t = 0; /* a == b or equal settings */
            if (t < -1e-12 || t > 1 + 1e-12) continue;
            int ok = 1;
            for (int k = 0; k < 4; k++) {
                double want = A->joints[k].deg + t * (B->joints[k].deg - A->joints[k].deg);
                ok &= fabs(want - j[k]) < 1e-9;
            }
            if (ok) return 1;
        }
    return 0;
}

/* No two parts of the truth's hand within the collision clearance (meshes built here). */
static int clear_of_contact(const hp_synth_truth *t) {
    hp_part_mesh pm[HP_NPARTS];
    hp_aabb tree[HP_NPARTS];
    char err[256];
    for (int p = 0; p < HP_NPARTS; p++) {
        int rc = p ? hp_hand_part_mesh_joints(p, t->joints[p], NULL, &pm[p], err, sizeof err)
                   : hp_hand_part_mesh(0, 0, NULL, &pm[p], err, sizeof err);
        REQUIRE(rc == 0 && hp_aabb_build(&tree[p], &pm[p].mesh, err, sizeof err) == 0);
    }
    int clear = 1;
    for (int a = 0; a < HP_NPARTS; a++)
        for (int b = a + 1; b < HP_NPARTS; b++)
            clear &= hp_collide_distance(&pm[a].mesh, &tree[a], &pm[b].mesh, &tree[b], 1) >
                     HP_COLLIDE_CLEARANCE_MM;
    for (int p = 0; p < HP_NPARTS; p++) {
        hp_part_mesh_free(&pm[p]);
        hp_aabb_free(&tree[p]);
    }
    return clear;
}

static void check_truth(const hp_synth_truth *t) {
    const hp_view *vs = hp_synth_views();
    CHECK(fabs(dot3(t->dir, t->dir) - 1) < 1e-12 && fabs(dot3(t->up, t->up) - 1) < 1e-12);
    CHECK(fabs(dot3(t->dir, t->up)) < 1e-12);
    /* rows x = up cross dir, up, dir (hp_views.h) */
    double x[3] = {t->up[1] * t->dir[2] - t->up[2] * t->dir[1],
                   t->up[2] * t->dir[0] - t->up[0] * t->dir[2],
                   t->up[0] * t->dir[1] - t->up[1] * t->dir[0]};
    for (int i = 0; i < 3; i++)
        CHECK(fabs(t->rot[i] - x[i]) < 1e-12 && t->rot[3 + i] == t->up[i] &&
              t->rot[6 + i] == t->dir[i]);
    if (fabs(t->dir[1]) <= 0.99) /* +y projected: up has no component along x */
        CHECK(fabs(t->rot[1]) < 1e-12 && t->up[1] > 0);
    CHECK(t->roll_deg >= 0 && t->roll_deg < 360);
    CHECK(t->fill >= 0.5 && t->fill <= 0.8 && fabs(t->offset[0]) <= 1 && fabs(t->offset[1]) <= 1);
    int bv = 0;
    for (int v = 1; v < HP_VIEWS_COUNT; v++)
        if (dot3(vs[v].dir, t->dir) > dot3(vs[bv].dir, t->dir)) bv = v;
    CHECK(t->nearest_view == bv);
    CHECK(fabs(t->view_angle_deg - acos(fmin(1, dot3(vs[bv].dir, t->dir))) * 180 / M_PI) < 1e-9);
    CHECK(t->view_angle_deg <= 11.4); /* the covering radius */
    for (int p = 1; p < HP_NPARTS; p++) {
        CHECKF(between_settings(p, t->joints[p]), "seed %llu %s", (unsigned long long)t->seed,
               hp_hand_part_name(p));
        double best = INFINITY;
        int bs = -1;
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            double d = 0;
            for (int k = 0; k < 4; k++) {
                double e = hp_hand_setting_get(p, s)->joints[k].deg - t->joints[p][k];
                d += e * e;
            }
            if (d < best) best = d, bs = s;
        }
        CHECK(t->nearest[p] == bs);
    }
    CHECKF(clear_of_contact(t), "seed %llu: parts in contact", (unsigned long long)t->seed);
}

static void test_seeds(int nseeds) {
    char err[256];
    int zbins[4] = {0}, rbins[4] = {0};
    hp_synth_truth prev;
    memset(&prev, 0, sizeof prev);
    for (int s = 0; s < nseeds; s++) {
        hp_synth_truth a, b;
        REQUIRE(hp_synth_random((uint64_t)s * 7919 + 3, &a, err, sizeof err) == 0);
        REQUIRE(hp_synth_random((uint64_t)s * 7919 + 3, &b, err, sizeof err) == 0);
        CHECK(memcmp(&a, &b, sizeof a) == 0);
        CHECK(a.random == 1 && a.pose_view == -1 && a.attempts >= 1);
        if (s) CHECK(memcmp(a.dir, prev.dir, sizeof a.dir) && a.roll_deg != prev.roll_deg);
        check_truth(&a);
        zbins[(int)fmin(3, floor((a.dir[2] + 1) * 2))]++;
        rbins[(int)(a.roll_deg / 90)]++;
        prev = a;
    }
    /* uniform z and roll: each quarter holds its share within a wide margin */
    for (int i = 0; i < 4; i++) {
        CHECKF(abs(zbins[i] - nseeds / 4) < nseeds / 8 + 6, "z quarter %d: %d", i, zbins[i]);
        CHECKF(abs(rbins[i] - nseeds / 4) < nseeds / 8 + 6, "roll quarter %d: %d", i, rbins[i]);
    }
}

/* The same truth and options give the same bytes; a different seed a different picture. */
static void test_pictures(void) {
    char err[256];
    hp_synth_options o;
    hp_synth_options_default(&o);
    o.width = o.height = 160;
    o.noise_sigma = 6;
    o.blur_sigma = 0.8;
    o.jpeg_quality = 80;
    void *p1 = NULL, *p2 = NULL, *p3 = NULL;
    size_t n1 = 0, n2 = 0, n3 = 0;
    hp_synth_truth a, b, c;
    REQUIRE(hp_synth_random(42, &a, err, sizeof err) == 0);
    REQUIRE(hp_synth_random(42, &b, err, sizeof err) == 0);
    REQUIRE(hp_synth_random(43, &c, err, sizeof err) == 0);
    REQUIRE(hp_synth_encode(&a, &o, HP_VISION_FORMAT_PNG, &p1, &n1, err, sizeof err) == 0);
    REQUIRE(hp_synth_encode(&b, &o, HP_VISION_FORMAT_PNG, &p2, &n2, err, sizeof err) == 0);
    REQUIRE(hp_synth_encode(&c, &o, HP_VISION_FORMAT_PNG, &p3, &n3, err, sizeof err) == 0);
    CHECK(n1 == n2 && !memcmp(p1, p2, n1));
    CHECK(n1 != n3 || memcmp(p1, p3, n1));
    CHECK(a.image.valid && a.image.width == 160 && a.image.pixel_per_mm > 0);
    int w = 0, h = 0, fmt = 0;
    CHECK(hp_vision_probe(p1, n1, &fmt, &w, &h) == 0 && fmt == HP_VISION_FORMAT_PNG && w == 160);
    char *j1 = NULL, *j2 = NULL;
    REQUIRE(hp_synth_truth_json(&a, &j1) == 0 && hp_synth_truth_json(&b, &j2) == 0);
    CHECK(!strcmp(j1, j2) && strstr(j1, "\"seed\":42,") && strstr(j1, "\"pixel_per_mm\":"));
    free(j1);
    free(j2);
    free(p1);
    free(p2);
    free(p3);
    /* the seed goes to the JSON exactly, also above 2^53 */
    hp_synth_truth big = a;
    big.seed = UINT64_MAX;
    REQUIRE(hp_synth_truth_json(&big, &j1) == 0);
    CHECK(strstr(j1, "\"seed\":18446744073709551615,") != NULL);
    free(j1);
}

/* The generator's first draws are pinned: any change to it (or to the order of draws) shows. */
static void test_pinned(void) {
    char err[256];
    hp_synth_truth t;
    REQUIRE(hp_synth_random(1, &t, err, sizeof err) == 0);
    printf("seed 1: roll %.17g dir %.17g %.17g %.17g\n", t.roll_deg, t.dir[0], t.dir[1], t.dir[2]);
    CHECK(fabs(t.roll_deg - PINNED_ROLL) < 1e-9);
    CHECK(fabs(t.dir[0] - PINNED_DX) < 1e-9 && fabs(t.dir[1] - PINNED_DY) < 1e-9 &&
          fabs(t.dir[2] - PINNED_DZ) < 1e-9);
}

/* Two threads drawing at once get exactly the pictures a single thread draws (GET /sample). */
typedef struct job {
    uint64_t seed0;
    uint32_t hash[6];
} job;

static uint32_t fnv(const uint8_t *p, size_t n) {
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < n; i++) h = (h ^ p[i]) * 16777619u;
    return h;
}

static void *run_job(void *arg) {
    job *j = arg;
    char err[256];
    hp_synth_options o;
    hp_synth_options_default(&o);
    o.width = o.height = 96;
    o.noise_sigma = 3;
    for (int k = 0; k < 6; k++) {
        hp_synth_truth t;
        hp_vision_image *img = NULL;
        j->hash[k] = 0;
        if (hp_synth_random(j->seed0 + (uint64_t)k, &t, err, sizeof err) ||
            hp_synth_draw(&t, &o, &img, NULL, err, sizeof err))
            continue;
        j->hash[k] = fnv(img->data, img->stride * (size_t)img->height);
        hp_vision_image_free(img);
    }
    return NULL;
}

static void test_threads(void) {
    job serial[2] = {{100, {0}}, {200, {0}}}, par[2] = {{100, {0}}, {200, {0}}};
    run_job(&serial[0]);
    run_job(&serial[1]);
    pthread_t th[2];
    for (int i = 0; i < 2; i++) REQUIRE(pthread_create(&th[i], NULL, run_job, &par[i]) == 0);
    for (int i = 0; i < 2; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 6; k++) CHECK(serial[i].hash[k] && serial[i].hash[k] == par[i].hash[k]);
}

int main(void) {
    int nseeds = getenv("HP_SYNTH_SEEDS") ? atoi(getenv("HP_SYNTH_SEEDS")) : 150;
    REQUIRE(hp_synth_views());
    test_table_meshes();
    test_pinned();
    test_seeds(nseeds);
    test_pictures();
    test_threads();
    return hp_test_report("synth_determinism");
}
