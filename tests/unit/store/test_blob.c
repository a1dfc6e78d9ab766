/* test_blob.c - the component codec: bit-exact round trips on real entries and random
 * components, corrupt and truncated blobs rejected with a message, random bytes never crash. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "blob.h"
#include "hp_build.h"
#include "hp_entry.h"
#include "hp_test.h"
#include "hp_views.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void) {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}

static void roundtrip(const hp_component *c, size_t *bytes) {
    uint8_t *b = NULL;
    size_t n = 0;
    int rc = store_blob_encode(c, &b, &n);
    CHECKF(rc == 0, "encode %s: %d", c->name, rc);
    if (rc) return;
    hp_component *d = NULL;
    char err[256] = "";
    rc = store_blob_decode(b, n, c->name, &d, err, sizeof err);
    CHECKF(rc == 0, "decode %s: %s", c->name, err);
    if (!rc) {
        CHECKF(store_component_equal(c, d), "%s differs after round trip", c->name);
        CHECK(!strcmp(d->name, c->name));
    }
    if (bytes) *bytes += n;
    hp_component_free(d);
    free(b);
}

/* A random canonical component (extreme coordinates included). */
static hp_component *random_component(void) {
    uint32_t nc = rnd() % 12, nv = 0, nf = 0;
    uint32_t counts[12], fcounts[12];
    for (uint32_t i = 0; i < nc; i++) {
        counts[i] = rnd() % 7; /* 0 and 1 too: the codec does not judge */
        fcounts[i] = counts[i] ? rnd() % 3 : 0;
        nv += counts[i];
        nf += fcounts[i];
    }
    size_t size = sizeof(hp_component) + nc * sizeof(hp_curve) + nv * sizeof(hp_vertex) +
                  nf * sizeof(hp_fold) + 8;
    char *blk = calloc(1, size);
    hp_component *k = (hp_component *)blk;
    hp_curve *cv = (hp_curve *)(k + 1);
    hp_vertex *vs = (hp_vertex *)(cv + nc);
    hp_fold *fs = (hp_fold *)(vs + nv);
    strcpy((char *)(fs + nf), "rnd");
    uint32_t vo = 0, fo = 0;
    int mode = (int)(rnd() % 3);
    for (uint32_t i = 0; i < nc; i++) {
        int32_t a = (int32_t)(rnd() << 16 ^ rnd()); /* any surface index */
        cv[i] = (hp_curve){vo,
                           counts[i],
                           rnd() % 2 ? HP_NONE : (int32_t)(rnd() % 6),
                           rnd() % 4 ? (int32_t)(rnd() % 6) : a,
                           rnd() % 3,
                           fo,
                           fcounts[i]};
        for (uint32_t j = 0; j < counts[i]; j++) {
            hp_vertex *v = &vs[vo + j];
            if (mode == 0) { /* anything in int32 */
                v->x = (int32_t)(rnd() << 16 ^ rnd());
                v->y = (int32_t)(rnd() << 16 ^ rnd());
                v->z = (int32_t)(rnd() << 16 ^ rnd());
            } else if (mode == 1) { /* extremes */
                int32_t ex[4] = {INT32_MIN, INT32_MAX, 0, -1};
                v->x = ex[rnd() % 4];
                v->y = ex[rnd() % 4];
                v->z = ex[rnd() % 4];
            } else { /* the grid */
                v->x = (int32_t)(rnd() % (2 * HP_GRID_MAX + 1)) - HP_GRID_MAX;
                v->y = (int32_t)(rnd() % (2 * HP_GRID_MAX + 1)) - HP_GRID_MAX;
                v->z = (int32_t)(rnd() % (2 * HP_GRID_MAX + 1)) - HP_GRID_MAX;
            }
        }
        uint32_t vx = 0;
        for (uint32_t f = 0; f < fcounts[i]; f++) {
            vx += rnd() % 2;
            if (vx >= counts[i]) vx = counts[i] - 1;
            fs[fo + f] = (hp_fold){i, vx, (int8_t)(rnd() % 256), (int8_t)(rnd() % 256)};
        }
        vo += counts[i];
        fo += fcounts[i];
    }
    k->name = (char *)(fs + nf);
    k->curves = cv;
    k->verts = vs;
    k->folds = fs;
    k->ncurves = nc;
    k->nverts = nv;
    k->nfolds = nf;
    k->flags = 0; /* a random component claiming HP_COMP_PRESPLIT is refused: test_presplit */
    hp_component_bbox(k);
    return k;
}

static void test_random(void) {
    for (int t = 0; t < 3000; t++) {
        hp_component *c = random_component();
        roundtrip(c, NULL);
        hp_component_free(c);
    }
}

static void test_noncanonical(void) {
    hp_component *c = random_component();
    while (c->ncurves < 2 || c->curves[1].count == 0) {
        hp_component_free(c);
        c = random_component();
    }
    uint8_t *b = NULL;
    size_t n = 0;
    ((hp_curve *)c->curves)[1].first++;
    CHECK(store_blob_encode(c, &b, &n) == STORE_EINVAL && !b);
    CHECK(store_blob_encode(NULL, &b, &n) == STORE_EINVAL);
    hp_component_free(c);
}

/* Every single-byte change and every truncation of a blob is rejected with a message. */
static void test_corrupt(const uint8_t *b, size_t n) {
    uint8_t *q = malloc(n);
    char err[256];
    int rejected = 0, tried = 0;
    for (size_t i = 0; i < n; i++) {
        memcpy(q, b, n);
        q[i] ^= (uint8_t)(1 + rnd() % 255);
        hp_component *d = NULL;
        err[0] = 0;
        int rc = store_blob_decode(q, n, "x", &d, err, sizeof err);
        tried++;
        rejected += rc < 0 && !d && err[0];
        hp_component_free(d);
    }
    CHECKF(rejected == tried, "%d of %d corrupted blobs rejected", rejected, tried);
    rejected = tried = 0;
    for (size_t len = 0; len < n; len++) {
        hp_component *d = NULL;
        err[0] = 0;
        int rc = store_blob_decode(b, len, "x", &d, err, sizeof err);
        tried++;
        rejected += rc < 0 && !d && err[0];
        hp_component_free(d);
    }
    CHECKF(rejected == tried, "%d of %d truncated blobs rejected", rejected, tried);
    /* a valid CRC over damaged contents: the parser itself must refuse or decode safely */
    for (int t = 0; t < 2000; t++) {
        size_t len = n > 4 ? 5 + rnd() % (n - 4) : 5;
        memcpy(q, b, n < len ? n : len);
        q[rnd() % (len - 4)] = (uint8_t)rnd();
        uint32_t crc = store_crc32(0, q, len - 4);
        for (int k = 0; k < 4; k++) q[len - 4 + k] = (uint8_t)(crc >> (8 * k));
        hp_component *d = NULL;
        int rc = store_blob_decode(q, len, "x", &d, err, sizeof err);
        CHECK((rc == 0) == (d != NULL));
        hp_component_free(d);
    }
    free(q);
}

static void test_random_bytes(void) {
    uint8_t buf[300];
    char err[256];
    int decoded = 0;
    for (int t = 0; t < 200000; t++) {
        size_t len = rnd() % sizeof buf;
        for (size_t i = 0; i < len; i++) buf[i] = (uint8_t)(rnd() % (t % 2 ? 256 : 4));
        if (len >= 5 && t % 3) { /* give it a valid checksum and version */
            buf[0] = STORE_BLOB_VERSION;
            uint32_t crc = store_crc32(0, buf, len - 4);
            for (int k = 0; k < 4; k++) buf[len - 4 + k] = (uint8_t)(crc >> (8 * k));
        }
        hp_component *d = NULL;
        int rc = store_blob_decode(buf, len, "r", &d, err, sizeof err);
        if (!rc) {
            decoded++;
            /* whatever decodes must re-encode to the same bytes */
            uint8_t *b = NULL;
            size_t n = 0;
            CHECK(store_blob_encode(d, &b, &n) == 0 && n == len && !memcmp(b, buf, len));
            free(b);
        }
        hp_component_free(d);
    }
    printf("random bytes: %d of 200000 decoded (and re-encoded identically)\n", decoded);
}

static void test_crc(void) {
    CHECK(store_crc32(0, "123456789", 9) == 0xCBF43926u);
    CHECK(store_crc32(store_crc32(0, "1234", 4), "56789", 5) == 0xCBF43926u);
}

/* The codec does not judge geometry, so a blob with a correct checksum may still hold a
 * component the pipeline cannot take: a curve with no vertices sent the unvalidated render of
 * /render out of bounds. The checked decoder, which the store's readers use, refuses each such
 * damage with a message, and takes the real entry unchanged. */
static void test_checked(const hp_component *c) {
    char err[256];
    hp_component *d = NULL;
    uint8_t *b = NULL;
    size_t n = 0;
    REQUIRE(store_blob_encode(c, &b, &n) == 0);
    CHECKF(store_blob_decode_checked(b, n, c->name, HP_NPARTS, &d, err, sizeof err) == 0,
           "real entry refused: %s", err);
    CHECK(d && store_component_equal(c, d));
    hp_component_free(d);
    free(b);
    for (int damage = 0; damage < 4; damage++) {
        hp_component k = *c;
        hp_curve *cv = calloc(k.ncurves + 1, sizeof *cv);
        hp_vertex *vv = malloc(k.nverts * sizeof *vv);
        REQUIRE(cv && vv);
        memcpy(cv, c->curves, k.ncurves * sizeof *cv);
        memcpy(vv, c->verts, k.nverts * sizeof *vv);
        k.curves = cv, k.verts = vv, k.flags = 0;
        if (damage == 0) { /* an empty curve after the last */
            cv[k.ncurves] = (hp_curve){k.nverts, 0, 0, HP_NONE, 0, k.nfolds, 0};
            k.ncurves++;
        } else if (damage == 1) { /* a surface no scene of the hand has */
            for (uint32_t i = 0; i < k.ncurves; i++)
                if (cv[i].above != HP_NONE) cv[i].above = HP_NPARTS;
        } else if (damage == 2) { /* off the grid, order kept */
            for (uint32_t i = 0; i < k.nverts; i++) vv[i].x += 2 * HP_GRID_MAX;
        } else { /* a boundary that no longer closes */
            vv[cv[0].first + cv[0].count - 1].y += 1;
        }
        REQUIRE(store_blob_encode(&k, &b, &n) == 0);
        d = NULL;
        CHECKF(store_blob_decode(b, n, "palm", &d, err, sizeof err) == 0, "damage %d: %s", damage,
               err);
        hp_component_free(d);
        d = NULL;
        err[0] = 0;
        int rc = store_blob_decode_checked(b, n, "palm", HP_NPARTS, &d, err, sizeof err);
        CHECKF(rc == STORE_ECORRUPT && !d && strstr(err, "invalid component"),
               "damage %d: rc %d, '%s'", damage, rc, err);
        hp_component_free(d);
        free(b);
        free(cv);
        free(vv);
    }
}

static void test_real(void) {
    static hp_hand_meshes hm;
    char err[512];
    hp_view views[HP_VIEWS_COUNT];
    REQUIRE(hp_views_generate(HP_VIEWS_COUNT, views, NULL) == 0);
    REQUIRE(hp_hand_meshes_build(&hm, NULL, err, sizeof err) == 0);
    size_t bytes = 0, nverts = 0, ncomp = 0;
    int corrupt_done = 0;
    int pick[] = {0, 37, 101}; /* a few views keep the test short under ASan */
    for (int k = 0; k < 3; k++) {
        const double *rot = views[pick[k]].rot;
        hp_entry_view ev;
        REQUIRE(hp_entry_view_build(&hm, rot, &ev, err, sizeof err) == 0);
        for (int p = 0; p < HP_NPARTS; p++)
            for (int s = 0; s < hp_hand_nsettings(p); s++) {
                const hp_component *c = ev.entry[p][s];
                if (!c) continue;
                roundtrip(c, &bytes);
                if (!ncomp) test_checked(c);
                nverts += c->nverts;
                ncomp++;
                if (!corrupt_done && p == HP_PART_INDEX) {
                    uint8_t *b = NULL;
                    size_t n = 0;
                    REQUIRE(store_blob_encode(c, &b, &n) == 0);
                    test_corrupt(b, n);
                    free(b);
                    corrupt_done = 1;
                }
            }
        hp_entry_view_free(&ev);
    }
    CHECK(ncomp > 100);
    printf("real entries: %zu components, %zu vertices, %zu bytes, %.2f bytes per vertex\n", ncomp,
           nverts, bytes, nverts ? (double)bytes / (double)nverts : 0.0);
    hp_hand_meshes_free(&hm);
}

/* Two squares of surfaces 0 and 1 in one component, overlapping or (with `apart`) side by side,
 * claiming `flags`, through the encoder and the checked decoder. */
static int decode_pair(int apart, uint32_t flags, char *err, size_t errlen) {
    int32_t x1 = apart ? 20 : 5, y1 = apart ? 0 : 5;
    hp_vertex sa[4] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}};
    hp_vertex sb[4] = {{x1, y1, 1}, {x1 + 10, y1, 1}, {x1 + 10, y1 + 10, 1}, {x1, y1 + 10, 1}};
    hp_builder *bl = hp_builder_new("pair");
    REQUIRE(bl);
    REQUIRE(hp_builder_boundary(bl, sa, 4, 1, 0, HP_NONE, NULL, err, errlen) == 0);
    REQUIRE(hp_builder_boundary(bl, sb, 4, 1, 1, HP_NONE, NULL, err, errlen) == 0);
    hp_component *k = NULL;
    REQUIRE(hp_builder_finish(bl, &k, err, errlen) == 0);
    hp_builder_free(bl);
    CHECK((k->flags == HP_COMP_PRESPLIT) == apart); /* the builder's own flag is honest */
    k->flags = flags;
    uint8_t *b = NULL;
    size_t n = 0;
    hp_component *d = NULL;
    REQUIRE(store_blob_encode(k, &b, &n) == 0);
    int rc = store_blob_decode_checked(b, n, "pair", 2, &d, err, errlen);
    CHECK(rc ? !d : d && d->flags == flags);
    hp_component_free(d);
    hp_component_free(k);
    free(b);
    return rc;
}

/* The sweep skips a HP_COMP_PRESPLIT component's own pairs, so a blob claiming the flag falsely
 * (found by fuzz_blob: the render then ended in HP_EINTERNAL) is refused by the checked decoder
 * (the renderer's validator proves the flag). */
static void test_presplit(void) {
    char err[256] = "";
    CHECK(decode_pair(1, HP_COMP_PRESPLIT, err, sizeof err) == 0);
    CHECK(decode_pair(0, 0, err, sizeof err) == 0);
    CHECK(decode_pair(0, HP_COMP_PRESPLIT, err, sizeof err) == STORE_ECORRUPT);
    CHECK(strstr(err, "cross") != NULL);
}

/* A blob beyond STORE_BLOB_MAX is neither written nor read (a crafted one made the checked
 * decode quadratic in its size), and another blob version with a valid checksum is damage. */
static void test_limits(void) {
    /* a convex loop of 6,000 points: far more bytes than the limit */
    enum { N = 6000 };
    hp_vertex *pts = malloc(N * sizeof *pts);
    REQUIRE(pts);
    for (int i = 0; i < N; i++) {
        double a = 2 * 3.14159265358979 * i / N;
        pts[i] = (hp_vertex){(int32_t)lround(900000 * cos(a)), (int32_t)lround(900000 * sin(a)), 0};
    }
    char err[256] = "";
    hp_builder *bd = hp_builder_new("big");
    hp_component *c = NULL;
    REQUIRE(bd && hp_builder_boundary(bd, pts, N, 1, 0, HP_NONE, NULL, err, sizeof err) == 0);
    REQUIRE(hp_builder_finish(bd, &c, err, sizeof err) == 0);
    hp_builder_free(bd);
    free(pts);
    uint8_t *b = NULL;
    size_t n = 0;
    CHECK(store_blob_encode(c, &b, &n) == STORE_EINVAL && !b && n == 0);
    hp_component_free(c);

    size_t len = STORE_BLOB_MAX + 1;
    uint8_t *q = calloc(len, 1);
    REQUIRE(q);
    q[0] = STORE_BLOB_VERSION;
    uint32_t crc = store_crc32(0, q, len - 4);
    for (int k = 0; k < 4; k++) q[len - 4 + k] = (uint8_t)(crc >> (8 * k));
    hp_component *d = NULL;
    CHECK(store_blob_decode(q, len, "x", &d, err, sizeof err) == STORE_ECORRUPT && !d);
    CHECKF(strstr(err, "more than 16384") != NULL, "%s", err);

    c = random_component();
    REQUIRE(store_blob_encode(c, &b, &n) == 0);
    b[0] = STORE_BLOB_VERSION + 1;
    crc = store_crc32(0, b, n - 4);
    for (int k = 0; k < 4; k++) b[n - 4 + k] = (uint8_t)(crc >> (8 * k));
    CHECK(store_blob_decode(b, n, "x", &d, err, sizeof err) == STORE_ECORRUPT && !d);
    CHECKF(strstr(err, "blob version 2, expected 1") != NULL, "%s", err);
    free(b);
    free(q);
    hp_component_free(c);
}

int main(void) {
    test_crc();
    test_presplit();
    test_random();
    test_noncanonical();
    test_limits();
    test_random_bytes();
    test_real();
    return hp_test_report("store_test_blob");
}
