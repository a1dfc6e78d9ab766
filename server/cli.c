/* cli.c - option values for the subcommands (cli.h). */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"

int hp_cli_uint(const char *cmd, const char *name, const char *v, uint64_t lo, uint64_t hi,
                uint64_t *out) {
    char *end;
    errno = 0;
    unsigned long long x = v ? strtoull(v, &end, 10) : 0;
    if (!v || errno || end == v || *end || *v == '-' || *v == '+' || x < lo || x > hi) {
        fprintf(stderr, "handpose %s: %s wants an integer in %" PRIu64 "..%" PRIu64 "\n", cmd, name,
                lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}
