/*
 * hp_test.h - a minimal test harness: CHECK records a failure and goes on, REQUIRE stops the
 * test. Each test file is one program (one add_test); main() returns non-zero on any failure and
 * prints "N passed, N failed" for the checks.
 */
#ifndef HP_TEST_H
#define HP_TEST_H

#include <stdio.h>
#include <stdlib.h>

static int hp_test_pass, hp_test_fail;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (cond) {                                                                                \
            hp_test_pass++;                                                                        \
        } else {                                                                                   \
            hp_test_fail++;                                                                        \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);               \
        }                                                                                          \
    } while (0)

#define CHECKF(cond, ...)                                                                          \
    do {                                                                                           \
        if (cond) {                                                                                \
            hp_test_pass++;                                                                        \
        } else {                                                                                   \
            hp_test_fail++;                                                                        \
            fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fputc('\n', stderr);                                                                   \
        }                                                                                          \
    } while (0)

#define REQUIRE(cond)                                                                              \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: REQUIRE failed: %s\n", __FILE__, __LINE__, #cond);             \
            exit(1);                                                                               \
        }                                                                                          \
        hp_test_pass++;                                                                            \
    } while (0)

/* n scaled by HP_TEST_SCALE percent (1 .. 100, default 100), at least 1: the memcheck run
 * (tests/memcheck.sh) runs the same checks on fewer random cases. */
static inline int hp_test_scaled(int n) {
    const char *s = getenv("HP_TEST_SCALE");
    int pct = s ? atoi(s) : 100;
    if (pct < 1 || pct > 100) pct = 100;
    return n * pct / 100 > 0 ? n * pct / 100 : 1;
}

/* A test that checked nothing fails: it would pass whatever the code did. */
static inline int hp_test_report(const char *name) {
    printf("%s: %d passed, %d failed\n", name, hp_test_pass, hp_test_fail);
    if (hp_test_pass + hp_test_fail == 0) printf("%s: FAIL no check ran\n", name);
    return hp_test_fail || hp_test_pass == 0 ? 1 : 0;
}

#endif
