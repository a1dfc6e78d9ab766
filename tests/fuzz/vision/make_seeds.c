/*
 * make_seeds.c - writes the seed corpus for fuzz_decode into the directory given as argv[1]
 * (committed as tests/fuzz/vision/corpus/; rerun only to change it). Seeds are tiny and reach
 * each branch once: valid PNG/JPEG with and without a glove, truncations, an oversize header,
 * and non-images.
 */
#include "hp_vision.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *dir;

static void put(const char *name, const void *data, size_t n) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "make_seeds: cannot write %s\n", path);
        exit(1);
    }
}

static void fill(hp_vision_image *img, int x0, int y0, int x1, int y1, const uint8_t rgb[3]) {
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) memcpy(img->data + y * img->stride + 3 * x, rgb, 3);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: make_seeds DIR\n");
        return 2;
    }
    dir = argv[1];
    hp_vision_image *tiny = NULL, *hand = NULL;
    if (hp_vision_image_new(4, 3, &tiny) || hp_vision_image_new(40, 40, &hand)) return 1;
    for (size_t i = 0; i < 3 * tiny->stride; i++) tiny->data[i] = (uint8_t)(i * 37);

    /* A cartoon glove: palm, thumb, four fingers, on grey. */
    static const uint8_t grey[3] = {128, 128, 128},
                         c[6][3] = {{0xe6, 0x1a, 0xe6}, {0xe6, 0x1a, 0x1a}, {0xe6, 0xe6, 0x1a},
                                    {0x1a, 0xe6, 0x1a}, {0x1a, 0xe6, 0xe6}, {0x1a, 0x1a, 0xe6}};
    fill(hand, 0, 0, 40, 40, grey);
    fill(hand, 12, 20, 34, 38, c[0]);
    fill(hand, 2, 24, 12, 30, c[1]);
    for (int f = 0; f < 4; f++)
        fill(hand, 12 + 6 * f, 4 + (f == 1 ? 0 : 3), 16 + 6 * f, 20, c[2 + f]);
    hp_vision_add_noise(hand, 4, 1);

    void *b;
    size_t n;
    if (hp_vision_encode_png(tiny, &b, &n)) return 1;
    put("png_tiny.png", b, n);
    put("png_truncated.png", b, n / 2);
    free(b);
    if (hp_vision_encode_png(hand, &b, &n)) return 1;
    put("png_hand.png", b, n);
    free(b);
    if (hp_vision_encode_jpeg(hand, 80, &b, &n)) return 1;
    put("jpeg_hand.jpg", b, n);
    put("jpeg_truncated.jpg", b, n * 2 / 3);
    for (size_t i = 2; i + 1 < n; i++)
        if (((unsigned char *)b)[i] == 0xFF && ((unsigned char *)b)[i + 1] == 0xDA) {
            put("jpeg_no_scan.jpg", b, i);
            break;
        }
    free(b);
    if (hp_vision_encode_jpeg(tiny, 50, &b, &n)) return 1;
    put("jpeg_tiny.jpg", b, n);
    free(b);

    static const unsigned char huge[33] = {
        0x89, 'P',  'N',  'G', 0x0D, 0x0A, 0x1A, 0x0A, 0, 0, 0, 13, 'I', 'H', 'D', 'R', 0,
        1,    0x86, 0xA0, 0,   1,    0x86, 0xA0, 8,    2, 0, 0, 0,  0,   0,   0,   0};
    put("png_100000x100000.png", huge, sizeof huge);
    put("empty", "", 0);
    put("text.txt", "not an image\n", 13);
    put("gif.gif", "GIF89a\x01\x00\x01\x00\x00\x00\x00;", 14);
    hp_vision_image_free(tiny);
    hp_vision_image_free(hand);
    return 0;
}
