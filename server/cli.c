/* cli.c - option values for the subcommands (cli.h). */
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
    unsigned long long x = v ? strtoull(v, &end, 10) : 0;
    if (!v || errno || end == v || *end || *v == '-' || *v == '+' || x < lo || x > hi) {
        fprintf(stderr, "handpose %s: %s wants an integer in %" PRIu64 "..%" PRIu64 "\n", cmd, name,
                lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}

char *hp_cli_read_file(const char *path, size_t max, const char *what, size_t *len, char *err,
                       size_t errlen) {
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    if (!f) {
        snprintf(err, errlen, "%s", strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    snprintf(err, errlen, "out of memory");
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap) break;
        char *nb = NULL;
        if (cap >= max && fgetc(f) == EOF && !ferror(f)) break; /* exactly the limit */
        if (cap >= max) /* an endless stream (/dev/zero) ends here, not in the OOM killer */
            snprintf(err, errlen, "larger than the %zu MiB %s may have", max >> 20, what);
        else
            nb = realloc(buf, cap *= 2);
        if (!nb) free(buf);
        buf = nb;
    }
    if (buf && ferror(f)) {
        snprintf(err, errlen, "read error");
        free(buf), buf = NULL;
    }
    if (f != stdin) fclose(f);
    *len = n;
    return buf;
}
