/*
 * test_vptree_ties.c - the vantage-point tree's exact search where distances tie all the time:
 * the same (distance, id) top k as brute force for every k. The tree is vptree.c itself, built
 * into this program with the pose renderer replaced by a table of features that differ in 24
 * cells only (distances 0..24), so a subtree's lower bound often equals the k-th distance and
 * may still hold a pose at that distance with a smaller id. Real hands tie far less often at a
 * bound, which is why the tree's own test had not shown it. Also: a build whose render fails
 * returns that render's code and message (a message with '%' in it is text, not a format).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

struct hp_complib;
struct hp_renderer;
#define hp_complib_feature table_feature
#define hp_complib_nviews table_nviews
#include "vptree.c"
#undef hp_complib_feature
#undef hp_complib_nviews

#include "hp_test.h"

enum { NPOSES = 4000, VARYING = 24 };

static hp_feature table[NPOSES];
static uint32_t damaged = UINT32_MAX; /* the pose whose render fails */

int table_nviews(const hp_complib *lib) {
    (void)lib;
    return 1;
}

int table_feature(const hp_complib *lib, hp_renderer *r, uint32_t id, hp_feature *f,
                  hp_feature_frame *frame, char *err, size_t errlen) {
    (void)lib, (void)r;
    if (id == damaged) {
        snprintf(err, errlen, "pose %u is 100%% damaged %%s%%n", id);
        return STORE_ECORRUPT;
    }
    if (id >= NPOSES) return fail(err, errlen, STORE_EINVAL, "no pose %llu", id);
    *f = table[id];
    if (frame) memset(frame, 0, sizeof *frame);
    return 0;
}

static void random_grid(hp_feature *f, uint64_t *s) {
    memset(f, 0, sizeof *f);
    for (int c = 0; c < VARYING; c++)
        if (splitmix(s) & 1) f->cells[c / 16] |= 1ull << 4 * (c % 16);
}

int main(void) {
    uint64_t s = 12345;
    static uint8_t valid[HP_POSE_NCODES];
    static uint32_t codes[NPOSES];
    for (uint32_t i = 0; i < NPOSES; i++) {
        codes[i] = i;
        valid[i] = 1;
        random_grid(&table[i], &s);
    }
    hp_poseset ps = {.nviews = 1, .ncodes = NPOSES, .codes = codes, .valid = valid};
    const hp_complib *lib = (const hp_complib *)&ps; /* a handle the table never reads */
    hp_renderer *r = (hp_renderer *)&ps;
    hp_vptree_build_opts o = {.nviews = 1, .threads = 2, .seed = 7};
    uint8_t *blob = NULL;
    size_t len = 0;
    char err[256];
    hp_vptree *t = NULL;
    REQUIRE(!hp_vptree_build(lib, &ps, &o, &blob, &len, NULL, err, sizeof err));
    REQUIRE(!hp_vptree_load(blob, len, lib, &ps, 0, &t, err, sizeof err));
    REQUIRE(hp_vptree_size(t) == NPOSES);
    int differ = 0, queries = 0;
    uint64_t renders = 0;
    for (int k = 1; k <= HP_TOPK_MAX; k += 3) {
        for (int q = 0; q < 10; q++, queries++) {
            hp_feature f;
            random_grid(&f, &s);
            hp_match a[HP_TOPK_MAX], b[HP_TOPK_MAX];
            int na = 0, nb = 0, same;
            hp_search_stats st;
            REQUIRE(!hp_vptree_search(t, r, &f, k, 0, a, &na, &st, err, sizeof err));
            REQUIRE(!hp_vptree_brute(t, r, &f, k, b, &nb, err, sizeof err));
            CHECK(st.exact && na == k && nb == k);
            same = na == nb;
            for (int i = 0; i < na && i < nb; i++)
                same &= a[i].id == b[i].id && a[i].distance == b[i].distance;
            CHECKF(same, "k %d query %d: rank %d tree %u@%u, brute %u@%u", k, q, na - 1,
                   a[na - 1].id, a[na - 1].distance, b[nb - 1].id, b[nb - 1].distance);
            differ += !same;
            renders += st.renders;
        }
    }
    printf("ties: %d of %d exact searches differ from brute force; %.0f of %d poses measured "
           "per search\n",
           differ, queries, (double)renders / queries, NPOSES);
    CHECK(renders < (uint64_t)queries * NPOSES); /* the bounds still prune */
    hp_vptree_free(t);
    free(blob);

    damaged = 1234;
    blob = NULL;
    int rc = hp_vptree_build(lib, &ps, &o, &blob, &len, NULL, err, sizeof err);
    CHECKF(rc == STORE_ECORRUPT && !strcmp(err, "pose 1234 is 100% damaged %s%n") && !blob,
           "a failed render: %d '%s'", rc, err);
    return hp_test_report("search_test_vptree_ties");
}
