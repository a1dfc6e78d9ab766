/*
 * search_fixture.h - a small database shared by the search tests: 4 views, every component,
 * and a vantage-point tree over every `stride`-th valid finger combination, built once per test
 * program into the build folder (atomically, so parallel tests never see half a file).
 */
#ifndef SEARCH_FIXTURE_H
#define SEARCH_FIXTURE_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "hp_estimate.h"
#include "hp_index.h"
#include "hp_ongrid.h"
#include "hp_polyfill.h"
#include "hp_preprocess.h"
#include "hp_test.h"

/* Builds (or reuses) the database at path with the tree over every stride-th combination. */
static inline int fixture_db(const char *path, uint32_t stride) {
    if (access(path, R_OK) == 0) return 0;
    hp_index_ctx ctx = {.opts = {.stride = stride, .threads = 2, .seed = 1}};
    store_index_hook hook = hp_index_hook(&ctx);
    char err[512];
    if (store_build_indexed(path, 4, 2, NULL, NULL, &hook, NULL, err, sizeof err)) {
        fprintf(stderr, "fixture: %s\n", err);
        return -1;
    }
    return 0;
}

static inline uint64_t fixture_rand(uint64_t *s) {
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* The on-grid query of a database pose (hp_ongrid.h). */
static inline int fixture_query(const hp_complib *lib, hp_renderer *r, uint32_t id, double roll,
                                int side, uint8_t *labels) {
    return hp_ongrid_query(lib, r, id, roll, side, labels);
}

#endif
