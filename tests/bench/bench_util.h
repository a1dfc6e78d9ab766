/* bench_util.h - what the benchmark programs share: a monotonic clock, sorting for medians and a
 * fixed-seed generator. */
#ifndef HP_BENCH_UTIL_H
#define HP_BENCH_UTIL_H

#include <stdint.h>
#include <time.h>

static inline double bench_now_us(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec / 1e3;
}

static inline int bench_cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* xorshift64: deterministic across runs and machines */
static inline uint32_t bench_rand(uint64_t *s, uint32_t n) {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (uint32_t)(*s % n);
}

#endif
