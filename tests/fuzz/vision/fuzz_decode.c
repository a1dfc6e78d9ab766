/*
 * fuzz_decode.c - libFuzzer target for the untrusted-upload path of hp_vision: probe, decode
 * under a small pixel limit, segment, and a PNG round trip of whatever decoded. Any
 * inconsistency aborts so the fuzzer reports it. Built with -DHP_FUZZ_REPLAY (the default, gcc
 * included) it is instead a program that replays every file in the directories or files named
 * on its command line, which ctest runs over the committed seed corpus.
 */
#include "hp_vision.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Small enough that each input runs in milliseconds, large enough for a hand to be found. */
#define FUZZ_MAX_PIXELS (64 * 64)
/* Small enough that the corpus's images decode at reduced scale too. */
#define FUZZ_SCALED_SIDE 8

static const hp_vision_rgb glove[6] = {
    {0xe6, 0x1a, 0xe6}, {0xe6, 0x1a, 0x1a}, {0xe6, 0xe6, 0x1a},
    {0x1a, 0xe6, 0x1a}, {0x1a, 0xe6, 0xe6}, {0x1a, 0x1a, 0xe6},
};

#define EXPECT(cond)                                                                               \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "fuzz_decode: %s:%d: %s\n", __FILE__, __LINE__, #cond);                \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

static void check_segmentation(const hp_vision_image *img) {
    hp_vision_segmentation *seg = NULL;
    EXPECT(hp_vision_segment(img, glove, 6, NULL, &seg) == HP_VISION_OK);
    EXPECT(seg->width == img->width && seg->height == img->height);
    uint64_t sum = 0, lit = 0;
    for (int k = 1; k <= 6; k++) sum += seg->counts[k];
    for (size_t i = 0; i < (size_t)img->width * (size_t)img->height; i++) {
        EXPECT(seg->labels[i] <= 6);
        lit += seg->labels[i] != 0;
    }
    EXPECT(sum == seg->hand_pixels && lit == sum);
    if (seg->found) {
        EXPECT(seg->bbox_w >= 1 && seg->bbox_h >= 1);
        EXPECT(seg->bbox_x + seg->bbox_w <= img->width && seg->bbox_y + seg->bbox_h <= img->height);
    } else {
        EXPECT(sum == 0 && seg->bbox_w == 0);
    }
    hp_vision_segmentation_free(seg);
}

static void check_round_trip(const hp_vision_image *img) {
    void *png = NULL;
    size_t len = 0;
    hp_vision_image *back = NULL;
    EXPECT(hp_vision_encode_png(img, &png, &len) == HP_VISION_OK);
    EXPECT(hp_vision_decode(png, len, FUZZ_MAX_PIXELS, &back) == HP_VISION_OK);
    EXPECT(back->width == img->width && back->height == img->height);
    for (int y = 0; y < img->height; y++)
        EXPECT(memcmp(back->data + (size_t)y * back->stride, img->data + (size_t)y * img->stride,
                      3 * (size_t)img->width) == 0);
    hp_vision_image_free(back);
    free(png);
}

/* A decode at reduced scale (the plan for a longer side of FUZZ_SCALED_SIDE) of an image that
 * decodes at full size: it decodes too, to the plan's size, and segments. */
static void check_scaled(const uint8_t *data, size_t size, int w, int h) {
    hp_vision_decode_plan plan;
    EXPECT(hp_vision_plan_decode(data, size, FUZZ_SCALED_SIDE, &plan) == HP_VISION_OK);
    int f = plan.scale;
    EXPECT(plan.width == w && plan.height == h && (f == 1 || f == 2 || f == 4 || f == 8));
    EXPECT(f == 1 || plan.format == HP_VISION_FORMAT_JPEG);
    EXPECT(plan.out_width == (w + f - 1) / f && plan.out_height == (h + f - 1) / f);
    int side = w > h ? w : h; /* f is the largest that keeps the side, at most 8 */
    EXPECT(f == 1 || (side + f - 1) / f >= FUZZ_SCALED_SIDE);
    EXPECT(f == 8 || plan.format != HP_VISION_FORMAT_JPEG ||
           (side + 2 * f - 1) / (2 * f) < FUZZ_SCALED_SIDE);
    hp_vision_image *small = NULL;
    EXPECT(hp_vision_decode_scaled(data, size, FUZZ_MAX_PIXELS, FUZZ_SCALED_SIDE, &small) ==
           HP_VISION_OK);
    EXPECT(small->width == plan.out_width && small->height == plan.out_height);
    check_segmentation(small);
    hp_vision_image_free(small);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    int fmt = -1, w = -1, h = -1;
    int probed = hp_vision_probe(data, size, &fmt, &w, &h);
    EXPECT(probed == HP_VISION_OK || probed == HP_VISION_ERR_UNSUPPORTED ||
           probed == HP_VISION_ERR_CORRUPT);
    /* no format is unsupported; a JPEG may be too (lossless, hierarchical, 12-bit), a PNG not */
    EXPECT(fmt != HP_VISION_FORMAT_NONE || probed == HP_VISION_ERR_UNSUPPORTED);
    EXPECT(fmt != HP_VISION_FORMAT_PNG || probed != HP_VISION_ERR_UNSUPPORTED);
    EXPECT(probed == HP_VISION_OK ? w >= 1 && h >= 1 : w == 0 && h == 0);

    hp_vision_image *img = NULL;
    int rc = hp_vision_decode(data, size, FUZZ_MAX_PIXELS, &img);
    EXPECT(probed == HP_VISION_OK || rc == probed); /* decode fails the same way probe does */
    if (rc != HP_VISION_OK) {
        EXPECT(img == NULL && hp_vision_strerror(rc) != NULL);
        EXPECT(rc == HP_VISION_ERR_UNSUPPORTED || rc == HP_VISION_ERR_CORRUPT ||
               rc == HP_VISION_ERR_TOO_LARGE);
        EXPECT(rc != HP_VISION_ERR_TOO_LARGE || (uint64_t)w * (uint64_t)h > FUZZ_MAX_PIXELS);
        return 0;
    }
    EXPECT(img->width == w && img->height == h && (uint64_t)w * h <= FUZZ_MAX_PIXELS);
    check_segmentation(img);
    check_round_trip(img);
    hp_vision_image_free(img);
    check_scaled(data, size, w, h);
    return 0;
}

#ifdef HP_FUZZ_REPLAY
#include <dirent.h>
#include <sys/stat.h>

/* Runs one file from an exact-size heap copy, so AddressSanitizer sees any over-read. */
static int replay_file(const char *path) {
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

int main(int argc, char **argv) {
    int files = 0;
    for (int i = 1; i < argc; i++) {
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "fuzz_decode: cannot open %s\n", argv[i]);
            return 1;
        }
        if (!S_ISDIR(st.st_mode)) {
            if (replay_file(argv[i]) != 0) return 1;
            files++;
            continue;
        }
        DIR *d = opendir(argv[i]);
        if (!d) return 1;
        for (struct dirent *e; (e = readdir(d));) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
            if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) continue;
            if (replay_file(path) != 0) {
                fprintf(stderr, "fuzz_decode: cannot read %s\n", path);
                closedir(d);
                return 1;
            }
            files++;
        }
        closedir(d);
    }
    printf("fuzz_decode: replayed %d files\n", files);
    return files > 0 ? 0 : 1; /* an empty corpus means a broken test setup */
}
#endif
