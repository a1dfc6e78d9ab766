/*
 * fuzz_replay.h - the file-replay main() shared by the handpose fuzz targets: built without
 * libFuzzer (HP_FUZZ_REPLAY), a target replays every file of the directories or files named on
 * its command line through LLVMFuzzerTestOneInput, each from an exact-size heap copy so that
 * AddressSanitizer sees any over-read. It fails on a missing path or an empty corpus.
 */
#ifndef HP_FUZZ_REPLAY_H
#define HP_FUZZ_REPLAY_H

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int fuzz_replay_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t cap = 1 << 16, n = 0;
    uint8_t *buf = malloc(cap);
    for (size_t got; buf && (got = fread(buf + n, 1, cap - n, f)) > 0;) {
        n += got;
        if (n == cap) {
            uint8_t *grown = realloc(buf, cap *= 2);
            if (!grown) free(buf);
            buf = grown;
        }
    }
    fclose(f);
    if (!buf) return -1;
    uint8_t *exact = malloc(n ? n : 1);
    if (!exact) {
        free(buf);
        return -1;
    }
    memcpy(exact, buf, n);
    free(buf);
    LLVMFuzzerTestOneInput(exact, n);
    free(exact);
    return 0;
}

static int fuzz_replay_main(const char *name, int argc, char **argv) {
    int files = 0;
    for (int i = 1; i < argc; i++) {
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "%s: cannot open %s\n", name, argv[i]);
            return 1;
        }
        if (!S_ISDIR(st.st_mode)) {
            if (fuzz_replay_file(argv[i]) != 0) return 1;
            files++;
            continue;
        }
        DIR *d = opendir(argv[i]);
        if (!d) return 1;
        for (struct dirent *e; (e = readdir(d));) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
            if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) continue;
            if (fuzz_replay_file(path) != 0) {
                fprintf(stderr, "%s: cannot read %s\n", name, path);
                closedir(d);
                return 1;
            }
            files++;
        }
        closedir(d);
    }
    printf("%s: replayed %d files\n", name, files);
    return files > 0 ? 0 : 1;
}

#endif
