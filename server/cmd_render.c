/* cmd_render.c - `handpose render --scene FILE.json [--format json|svg] [-o OUT]`. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "hp_render.h"
#include "scene_json.h"

int hp_cli_write_file(const char *path, const char *data, size_t len) {
    if (!strcmp(path, "-")) {
        if (fwrite(data, 1, len, stdout) != len || fflush(stdout)) {
            fprintf(stderr, "handpose: cannot write to stdout\n");
            return -1;
        }
        return 0;
    }
    size_t n = strlen(path) + 32;
    char *tmp = malloc(n);
    if (!tmp) return -1;
    snprintf(tmp, n, "%s.tmp.%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "wb");
    int ok = f && fwrite(data, 1, len, f) == len;
    if (f && fflush(f)) ok = 0;
    if (f && fsync(fileno(f))) ok = 0;
    if (f && fclose(f)) ok = 0;
    if (ok && rename(tmp, path)) ok = 0;
    if (!ok) {
        fprintf(stderr, "handpose: cannot write '%s': %s\n", path, strerror(errno));
        unlink(tmp);
    }
    free(tmp);
    return ok ? 0 : -1;
}

static char *read_all(const char *path, size_t *len) {
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (n < cap) break;
        char *nb = realloc(buf, cap *= 2);
        if (!nb) {
            free(buf);
            buf = NULL;
        }
        buf = nb;
    }
    int bad = ferror(f);
    if (f != stdin) fclose(f);
    if (bad) {
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

int hp_cmd_render(int argc, char **argv) {
    const char *scene = NULL, *format = "json", *out = "-";
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--scene") && i + 1 < argc)
            scene = argv[++i];
        else if (!strcmp(argv[i], "--format") && i + 1 < argc)
            format = argv[++i];
        else if (!strcmp(argv[i], "-o") && i + 1 < argc)
            out = argv[++i];
        else {
            fprintf(stderr,
                    "handpose render: unexpected argument '%s'\n"
                    "usage: handpose render --scene FILE.json [--format json|svg] [-o OUT]\n",
                    argv[i]);
            return 2;
        }
    }
    if (!scene) {
        fprintf(stderr, "handpose render: --scene FILE.json is required\n");
        return 2;
    }
    if (strcmp(format, "json") && strcmp(format, "svg")) {
        fprintf(stderr, "handpose render: --format must be json or svg, not '%s'\n", format);
        return 2;
    }
    int code = 1;
    size_t len = 0;
    char *text = read_all(scene, &len), *buf = NULL, err[1024];
    hp_scenefile *sf = NULL;
    hp_renderer *r = NULL;
    if (!text) {
        fprintf(stderr, "handpose render: cannot read '%s': %s\n", scene, strerror(errno));
        goto done;
    }
    int rc = hp_scenefile_parse(text, len, &sf, err, sizeof err);
    if (rc) {
        fprintf(stderr, "handpose render: %s: %s\n", scene, err);
        code = rc == HP_ENOMEM ? 1 : 2;
        goto done;
    }
    r = hp_renderer_new();
    hp_result res;
    if (!r) goto done;
    rc = hp_render(r, hp_scenefile_scene(sf), 0, &res, err, sizeof err);
    if (rc) {
        fprintf(stderr, "handpose render: %s: %s: %s\n", scene, hp_strerror(rc), err);
        code = rc == HP_ENOMEM || rc == HP_EINTERNAL ? 1 : 2;
        goto done;
    }
    size_t blen = 0;
    FILE *mem = open_memstream(&buf, &blen);
    if (!mem) goto done;
    int wr = !strcmp(format, "svg") ? hp_scenefile_write_svg(mem, sf, &res)
                                    : hp_scenefile_write_json(mem, sf, &res);
    if (fclose(mem) || wr) {
        fprintf(stderr, "handpose render: cannot format the result\n");
        goto done;
    }
    code = hp_cli_write_file(out, buf, blen) ? 1 : 0;
done:
    free(buf);
    hp_renderer_free(r);
    hp_scenefile_free(sf);
    free(text);
    return code;
}
