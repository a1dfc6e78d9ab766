/* cli.c - the subcommands' options and their values (cli.h). */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

int hp_cli_uint(const char *cmd, const char *name, const char *v, uint64_t lo, uint64_t hi,
                uint64_t *out) {
    char *end;
    errno = 0;
    /* strtoull alone would take leading blanks and a sign, even "-1" (as its negation) */
    int digit = v && *v >= '0' && *v <= '9';
    unsigned long long x = digit ? strtoull(v, &end, 10) : 0;
    if (!digit || errno || *end || x < lo || x > hi) {
        fprintf(stderr, "handpose %s: %s wants an integer in %" PRIu64 "..%" PRIu64 "\n", cmd, name,
                lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}

static int usage_error(const char *cmd, const char *usage, const char *fmt, const char *arg) {
    fprintf(stderr, "handpose %s: ", cmd);
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n%s", usage);
    return 2;
}

int hp_cli_parse(const char *cmd, int argc, char **argv, const hp_cli_opt *opts, size_t nopts,
                 const char *usage, const char **positional) {
    uint64_t seen = 0; /* one bit per option */
    if (nopts > 64) return usage_error(cmd, usage, "%s: too many options", "internal");
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            return 1;
        }
        size_t k = 0;
        while (k < nopts && strcmp(a, opts[k].name) &&
               !(opts[k].alias && !strcmp(a, opts[k].alias)))
            k++;
        if (k == nopts) {
            if (positional && !*positional && (a[0] != '-' || !strcmp(a, "-"))) {
                *positional = a;
                continue;
            }
            return usage_error(cmd, usage, "unexpected argument '%s'", a);
        }
        if (seen >> k & 1) return usage_error(cmd, usage, "option '%s' given twice", a);
        seen |= (uint64_t)1 << k;
        if (opts[k].flag) {
            *opts[k].flag = 1;
            continue;
        }
        if (i + 1 >= argc) return usage_error(cmd, usage, "option '%s' wants a value", a);
        *opts[k].value = argv[++i];
    }
    return 0;
}
