/*
 * test_vision.c - a plain-C test of the hp_vision shim: header probing on hand-made PNG/JPEG
 * bytes, decode limits, encode/decode round trips, the synthetic-image helpers, and glove
 * segmentation of images drawn here (with clutter, shading, blur, noise and a JPEG round trip)
 * against the ground truth they were drawn from.
 */
#include "hp_test.h"
#include "hp_vision.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* The glove colours, label = index + 1 (the model's table; repeated here as test data). */
static const hp_vision_rgb glove[6] = {
    {0xe6, 0x1a, 0xe6}, /* palm, magenta */
    {0xe6, 0x1a, 0x1a}, /* thumb, red */
    {0xe6, 0xe6, 0x1a}, /* index, yellow */
    {0x1a, 0xe6, 0x1a}, /* middle, green */
    {0x1a, 0xe6, 0xe6}, /* ring, cyan */
    {0x1a, 0x1a, 0xe6}, /* pinky, blue */
};

/* Exact-size heap copies, so AddressSanitizer flags any read past the end. */
static int probe_copy(const uint8_t *b, size_t n, int *fmt, int *w, int *h) {
    uint8_t *c = malloc(n ? n : 1);
    REQUIRE(c);
    if (n) memcpy(c, b, n);
    int rc = hp_vision_probe(c, n, fmt, w, h);
    free(c);
    return rc;
}

static size_t put32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8),
    p[3] = (uint8_t)v;
    return 4;
}

/* Signature + IHDR chunk (CRC left 0: probing does not check it). */
static size_t make_png_header(uint8_t *p, uint32_t w, uint32_t h) {
    static const uint8_t sig[8] = {0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A};
    size_t n = 0;
    memcpy(p, sig, 8), n += 8;
    n += put32(p + n, 13);
    memcpy(p + n, "IHDR", 4), n += 4;
    n += put32(p + n, w);
    n += put32(p + n, h);
    p[n++] = 8; /* bit depth */
    p[n++] = 2; /* colour type RGB */
    p[n++] = 0, p[n++] = 0, p[n++] = 0;
    n += put32(p + n, 0); /* CRC */
    return n;
}

static void test_probe_png(void) {
    uint8_t b[64];
    int fmt = -1, w = -1, h = -1;
    size_t n = make_png_header(b, 640, 480);
    CHECK(n == 33);
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_OK);
    CHECK(fmt == HP_VISION_FORMAT_PNG && w == 640 && h == 480);
    CHECK(probe_copy(b, n, NULL, NULL, NULL) == HP_VISION_OK);
    for (size_t cut = 8; cut < n; cut++) {
        fmt = -1;
        CHECKF(probe_copy(b, cut, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT, "cut %zu", cut);
        CHECK(fmt == HP_VISION_FORMAT_PNG && w == 0 && h == 0);
    }
    for (size_t cut = 0; cut < 8; cut++)
        CHECK(probe_copy(b, cut, &fmt, &w, &h) == HP_VISION_ERR_UNSUPPORTED);

    make_png_header(b, 0, 480);
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    make_png_header(b, 640, 0x80000000u);
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    make_png_header(b, 640, 480);
    memcpy(b + 12, "IDAT", 4); /* IHDR must come first */
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);

    /* 100000 x 100000: reported by probe, refused by decode before any decoder runs (the rest of
     * the file is missing, so reaching the decoder would have given CORRUPT instead). */
    n = make_png_header(b, 100000, 100000);
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_OK && w == 100000 && h == 100000);
    hp_vision_image *img = (hp_vision_image *)1;
    CHECK(hp_vision_decode(b, n, (uint64_t)1 << 24, &img) == HP_VISION_ERR_TOO_LARGE);
    CHECK(img == (hp_vision_image *)1); /* untouched on failure */
    /* Even an unlimited caller cannot exceed HP_VISION_MAX_DIM. */
    CHECK(hp_vision_decode(b, n, UINT64_MAX, &img) == HP_VISION_ERR_TOO_LARGE);
}

/* SOI, APP0 (JFIF), DHT, SOF0 w x h, three components. Returns the length. */
static size_t make_jpeg_header(uint8_t *p, int sof, uint16_t w, uint16_t h) {
    static const uint8_t app0[] = {0xFF, 0xE0, 0x00, 0x10, 'J', 'F', 'I', 'F', 0,
                                   1,    1,    0,    0,    1,   0,   1,   0,   0};
    static const uint8_t dht[] = {0xFF, 0xC4, 0x00, 0x05, 0x00, 0x00, 0x00};
    size_t n = 0;
    p[n++] = 0xFF, p[n++] = 0xD8;
    memcpy(p + n, app0, sizeof app0), n += sizeof app0;
    memcpy(p + n, dht, sizeof dht), n += sizeof dht;
    p[n++] = 0xFF, p[n++] = 0xFF; /* fill bytes before a marker are allowed */
    p[n++] = 0xFF, p[n++] = (uint8_t)sof;
    p[n++] = 0x00, p[n++] = 17, p[n++] = 8;
    p[n++] = (uint8_t)(h >> 8), p[n++] = (uint8_t)h;
    p[n++] = (uint8_t)(w >> 8), p[n++] = (uint8_t)w;
    p[n++] = 3;
    for (int c = 1; c <= 3; c++) p[n++] = (uint8_t)c, p[n++] = 0x11, p[n++] = 0;
    return n;
}

static void test_probe_jpeg(void) {
    uint8_t b[128];
    int fmt = -1, w = -1, h = -1;
    size_t n = make_jpeg_header(b, 0xC0, 1024, 768);
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_OK);
    CHECK(fmt == HP_VISION_FORMAT_JPEG && w == 1024 && h == 768);
    n = make_jpeg_header(b, 0xC2, 7, 3); /* progressive */
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_OK && w == 7 && h == 3);
    for (size_t cut = 3; cut < n; cut++) {
        fmt = -1;
        CHECKF(probe_copy(b, cut, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT, "cut %zu", cut);
        CHECK(fmt == HP_VISION_FORMAT_JPEG);
    }
    CHECK(probe_copy(b, 2, &fmt, &w, &h) == HP_VISION_ERR_UNSUPPORTED);

    uint8_t c[128];
    size_t sof = n - 19;                /* offset of the SOF marker's FF */
    memcpy(c, b, n), c[sof + 1] = 0xDA; /* a scan before the frame header */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    memcpy(c, b, n), c[sof + 1] = 0xD9; /* EOI */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    memcpy(c, b, n), c[sof - 2] = 0x12; /* garbage instead of a fill byte */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    memcpy(c, b, n), c[sof + 5] = 0, c[sof + 6] = 0; /* height 0 (DNL) */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    memcpy(c, b, n), c[4] = 0x00, c[5] = 0x01; /* APP0 length 1 */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    memcpy(c, b, n), c[4] = 0xFF, c[5] = 0xF0; /* APP0 running past the end */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    memcpy(c, b, n), c[sof + 3] = 2; /* SOF length shorter than its fields */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    /* valid JPEG the decoder cannot read: unsupported, not corrupt */
    memcpy(c, b, n), c[sof + 4] = 12; /* 12-bit samples */
    CHECK(probe_copy(c, n, &fmt, &w, &h) == HP_VISION_ERR_UNSUPPORTED &&
          fmt == HP_VISION_FORMAT_JPEG);
    for (int m = 0xC3; m <= 0xCF; m++) {
        if (m == 0xC4 || m == 0xC8 || m == 0xCC) continue; /* not frame headers */
        memcpy(c, b, n), c[sof + 1] = (uint8_t)m;
        int want = m == 0xC9 || m == 0xCA ? HP_VISION_OK : HP_VISION_ERR_UNSUPPORTED;
        CHECKF(probe_copy(c, n, &fmt, &w, &h) == want, "SOF %02X", m);
    }
}

/* ---- PNGs with transparency, written here: stored (uncompressed) deflate, real CRCs ---- */

static uint32_t crc32_png(const uint8_t *p, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xFFFFFFFFu;
}

static size_t put_chunk(uint8_t *p, const char *type, const uint8_t *data, size_t len) {
    size_t n = put32(p, (uint32_t)len);
    memcpy(p + n, type, 4);
    if (len) memcpy(p + n + 4, data, len);
    n += 4 + len;
    n += put32(p + n, crc32_png(p + 4, 4 + len));
    return n;
}

/* A w x h PNG of colour type ctype (8 bits) from raw pixels (rows without filter bytes);
 * plte/trns (may be NULL) become PLTE and tRNS chunks. Returns the length written to out. */
static size_t make_png(uint8_t *out, int w, int h, int ctype, const uint8_t *pix, int bpp,
                       const uint8_t *plte, size_t nplte, const uint8_t *trns, size_t ntrns) {
    static const uint8_t sig[8] = {0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A};
    uint8_t ihdr[13], raw[1024], z[1100];
    size_t n = 0, nraw = 0;
    put32(ihdr, (uint32_t)w), put32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 8, ihdr[9] = (uint8_t)ctype, ihdr[10] = ihdr[11] = ihdr[12] = 0;
    for (int y = 0; y < h; y++) {
        raw[nraw++] = 0; /* filter: none */
        memcpy(raw + nraw, pix + (size_t)y * w * bpp, (size_t)w * bpp), nraw += (size_t)w * bpp;
    }
    uint32_t a = 1, b = 0; /* adler32 */
    for (size_t i = 0; i < nraw; i++) a = (a + raw[i]) % 65521, b = (b + a) % 65521;
    size_t nz = 0;
    z[nz++] = 0x78, z[nz++] = 0x01, z[nz++] = 0x01; /* zlib header; a final stored block */
    z[nz++] = (uint8_t)nraw, z[nz++] = (uint8_t)(nraw >> 8);
    z[nz++] = (uint8_t)~nraw, z[nz++] = (uint8_t)(~nraw >> 8);
    memcpy(z + nz, raw, nraw), nz += nraw;
    nz += put32(z + nz, b << 16 | a);
    memcpy(out, sig, 8), n = 8;
    n += put_chunk(out + n, "IHDR", ihdr, 13);
    if (plte) n += put_chunk(out + n, "PLTE", plte, nplte);
    if (trns) n += put_chunk(out + n, "tRNS", trns, ntrns);
    n += put_chunk(out + n, "IDAT", z, nz);
    n += put_chunk(out + n, "IEND", NULL, 0);
    return n;
}

static int px_is(const hp_vision_image *img, int x, int r, int g, int b) {
    const uint8_t *p = img->data + 3 * (size_t)x;
    return abs(p[0] - r) <= 1 && abs(p[1] - g) <= 1 && abs(p[2] - b) <= 1;
}

/* Transparent pixels show mid grey (no saturation: background), blended by alpha; opaque ones
 * keep their colour. Decoding as colour alone showed what lay under a fully transparent pixel:
 * a transparent upload of a red square was a glove. */
static void test_alpha(void) {
    uint8_t png[2048];
    hp_vision_image *img = NULL;
    /* RGBA: opaque red, transparent red, half-transparent red, opaque green */
    const uint8_t rgba[] = {230, 26, 26, 255, 230, 26, 26, 0, 230, 26, 26, 128, 26, 230, 26, 255};
    size_t n = make_png(png, 4, 1, 6, rgba, 4, NULL, 0, NULL, 0);
    REQUIRE(hp_vision_decode(png, n, 100, &img) == HP_VISION_OK);
    CHECK(px_is(img, 0, 230, 26, 26) && px_is(img, 1, 128, 128, 128));
    CHECKF(px_is(img, 2, 179, 77, 77), "half: %d %d %d", img->data[6], img->data[7], img->data[8]);
    CHECK(px_is(img, 3, 26, 230, 26));
    hp_vision_image_free(img), img = NULL;
    /* grey + alpha */
    const uint8_t ga[] = {200, 255, 200, 0};
    n = make_png(png, 2, 1, 4, ga, 2, NULL, 0, NULL, 0);
    REQUIRE(hp_vision_decode(png, n, 100, &img) == HP_VISION_OK);
    CHECK(px_is(img, 0, 200, 200, 200) && px_is(img, 1, 128, 128, 128));
    hp_vision_image_free(img), img = NULL;
    /* a palette whose second entry is transparent (tRNS) */
    const uint8_t plte[] = {230, 26, 26, 26, 26, 230}, trns[] = {255, 0}, idx[] = {0, 1};
    n = make_png(png, 2, 1, 3, idx, 1, plte, sizeof plte, trns, sizeof trns);
    REQUIRE(hp_vision_decode(png, n, 100, &img) == HP_VISION_OK);
    CHECK(px_is(img, 0, 230, 26, 26) && px_is(img, 1, 128, 128, 128));
    hp_vision_image_free(img), img = NULL;
    /* the same palette without tRNS: both colours as they are */
    n = make_png(png, 2, 1, 3, idx, 1, plte, sizeof plte, NULL, 0);
    REQUIRE(hp_vision_decode(png, n, 100, &img) == HP_VISION_OK);
    CHECK(px_is(img, 0, 230, 26, 26) && px_is(img, 1, 26, 26, 230));
    hp_vision_image_free(img);
}

/* A pass over every pixel per scan (per component scanned): a large JPEG may have fewer. */
/* SOI, a progressive 4:2:0 frame header (Y 2x2, Cb and Cr 1x1), and scans of the given
 * components, each a header with no data; returns the length. */
static size_t make_scans(uint8_t *p, const char *const *scans, int nscans) {
    static const uint8_t head[] = {0xFF, 0xD8, 0xFF, 0xC2, 0, 17,   8, 0x0B, 0xB8, 0x0F, 0xA0,
                                   3,    1,    0x22, 0,    2, 0x11, 0, 3,    0x11, 0};
    size_t n = sizeof head;
    memcpy(p, head, n);
    for (int k = 0; k < nscans; k++) {
        int ns = (int)strlen(scans[k]);
        p[n++] = 0xFF, p[n++] = 0xDA, p[n++] = 0, p[n++] = (uint8_t)(6 + 2 * ns);
        p[n++] = (uint8_t)ns;
        for (int j = 0; j < ns; j++) p[n++] = (uint8_t)(scans[k][j] - '0'), p[n++] = 0;
        p[n++] = 0, p[n++] = 63, p[n++] = 0;
    }
    p[n++] = 0xFF, p[n++] = 0xD9;
    return n;
}

static void test_scan_limit(void) {
    /* a scan costs its components' share of the blocks: 6 per MCU here, 4 of them luma */
    uint8_t b[4096];
    const char *three[] = {"123", "1", "2"};
    size_t n = make_scans(b, three, 3);
    CHECKF(fabs(hp_vision_jpeg_passes(b, n) - 11.0 / 6) < 1e-12, "%g", hp_vision_jpeg_passes(b, n));
    const char *lumas[300];
    for (int k = 0; k < 300; k++) lumas[k] = "1";
    n = make_scans(b, lumas, 300); /* 300 luma scans: 200 passes over the 4000 x 3000 frame */
    CHECK(fabs(hp_vision_jpeg_passes(b, n) - 200) < 1e-9);
    CHECK(hp_vision_jpeg_passes("\x89PNG", 4) == -1);
    /* repeated component ids, which would let luma scans be charged as chroma, and sampling
     * factors out of 1..4 are malformed frames */
    const char *one[] = {"1"};
    n = make_scans(b, one, 1);
    int fmt, w, h;
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_OK);
    b[15] = 1; /* Cb's id: the luma's */
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT &&
          hp_vision_jpeg_passes(b, n) == -1);
    b[15] = 2, b[13] = 0x52; /* luma 5 x 2 */
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    b[13] = 0x20; /* luma 2 x 0 */
    CHECK(probe_copy(b, n, &fmt, &w, &h) == HP_VISION_ERR_CORRUPT);
    CHECK(hp_vision_jpeg_max_passes(1000, 1000) == 256);
    CHECK(hp_vision_jpeg_max_passes(4000, 3000) == 44); /* 2^29 / 12e6 */
    CHECK(hp_vision_jpeg_max_passes(6324, 6324) == 16);
    CHECK(hp_vision_jpeg_max_passes(32768, 32768) == 16);
    CHECK(hp_vision_jpeg_max_passes(0, 5) == 256);
}

static void test_probe_other(void) {
    int fmt = -1, w = -1, h = -1;
    CHECK(hp_vision_probe(NULL, 0, &fmt, &w, &h) == HP_VISION_ERR_UNSUPPORTED);
    CHECK(fmt == HP_VISION_FORMAT_NONE && w == 0 && h == 0);
    CHECK(probe_copy((const uint8_t *)"", 0, &fmt, &w, &h) == HP_VISION_ERR_UNSUPPORTED);
    const char *text = "width=640 height=480\nthis is not an image\n";
    CHECK(probe_copy((const uint8_t *)text, strlen(text), &fmt, &w, &h) ==
          HP_VISION_ERR_UNSUPPORTED);
    CHECK(probe_copy((const uint8_t *)"GIF89a\x01\x00\x01\x00", 10, &fmt, &w, &h) ==
          HP_VISION_ERR_UNSUPPORTED);
    CHECK(probe_copy((const uint8_t *)"BM", 2, &fmt, &w, &h) == HP_VISION_ERR_UNSUPPORTED);
    hp_vision_image *img = NULL;
    CHECK(hp_vision_decode(text, strlen(text), 1000000, &img) == HP_VISION_ERR_UNSUPPORTED);
    CHECK(hp_vision_decode(NULL, 0, 1000000, &img) == HP_VISION_ERR_UNSUPPORTED);
    CHECK(img == NULL);
    for (int s = 1; s >= -7; s--) CHECK(hp_vision_strerror(s) != NULL);
}

static hp_vision_image *gradient(int w, int h) {
    hp_vision_image *img = NULL;
    REQUIRE(hp_vision_image_new(w, h, &img) == HP_VISION_OK);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t *p = img->data + (size_t)y * img->stride + 3 * (size_t)x;
            p[0] = (uint8_t)(255 * x / (w - 1)), p[1] = (uint8_t)(255 * y / (h - 1));
            p[2] = (uint8_t)(128 + 100 * sin(0.1 * (x + y)));
        }
    return img;
}

static double mean_abs_diff(const hp_vision_image *a, const hp_vision_image *b) {
    double sum = 0;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < 3 * a->width; x++)
            sum += fabs((double)a->data[(size_t)y * a->stride + x] -
                        b->data[(size_t)y * b->stride + x]);
    return sum / (3.0 * a->width * a->height);
}

static void test_round_trips(void) {
    hp_vision_image *img = gradient(37, 23), *back = NULL;
    void *buf = NULL;
    size_t len = 0;
    int fmt, w, h;

    REQUIRE(hp_vision_encode_png(img, &buf, &len) == HP_VISION_OK);
    CHECK(hp_vision_probe(buf, len, &fmt, &w, &h) == HP_VISION_OK);
    CHECK(fmt == HP_VISION_FORMAT_PNG && w == 37 && h == 23);
    CHECK(hp_vision_decode(buf, len, 37 * 23 - 1, &back) == HP_VISION_ERR_TOO_LARGE);
    REQUIRE(hp_vision_decode(buf, len, 37 * 23, &back) == HP_VISION_OK);
    CHECK(back->width == 37 && back->height == 23 && back->stride >= 3 * 37);
    CHECK(mean_abs_diff(img, back) == 0.0); /* lossless, and RGB order preserved */
    hp_vision_image_free(back), back = NULL;
    /* Truncated body, and a damaged IDAT (libpng checks the CRC): corrupt, not a crash. */
    CHECK(hp_vision_decode(buf, len / 2, 1 << 20, &back) == HP_VISION_ERR_CORRUPT);
    ((uint8_t *)buf)[len - 20] ^= 0x55;
    CHECK(hp_vision_decode(buf, len, 1 << 20, &back) == HP_VISION_ERR_CORRUPT);
    CHECK(back == NULL);
    free(buf);

    REQUIRE(hp_vision_encode_jpeg(img, 95, &buf, &len) == HP_VISION_OK);
    CHECK(hp_vision_probe(buf, len, &fmt, &w, &h) == HP_VISION_OK);
    CHECK(fmt == HP_VISION_FORMAT_JPEG && w == 37 && h == 23);
    REQUIRE(hp_vision_decode(buf, len, 1 << 20, &back) == HP_VISION_OK);
    CHECK(back->width == 37 && back->height == 23);
    double d = mean_abs_diff(img, back);
    CHECKF(d < 6.0, "jpeg q95 mean abs diff %.2f", d);
    hp_vision_image_free(back), back = NULL;
    /* The header alone: probe is fine, the decoder has no scan and must fail cleanly. */
    int cut = 0;
    for (size_t i = 2; i + 1 < len; i++)
        if (((uint8_t *)buf)[i] == 0xFF && ((uint8_t *)buf)[i + 1] == 0xDA) {
            cut = (int)i;
            break;
        }
    CHECK(cut > 0);
    CHECK(hp_vision_decode(buf, (size_t)cut, 1 << 20, &back) == HP_VISION_ERR_CORRUPT);
    free(buf);

    CHECK(hp_vision_encode_jpeg(img, 0, &buf, &len) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_encode_jpeg(img, 101, &buf, &len) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_encode_png(NULL, &buf, &len) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_image_new(0, 5, &back) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_image_new(5, HP_VISION_MAX_DIM + 1, &back) == HP_VISION_ERR_INVALID);
    hp_vision_image_free(NULL);
    hp_vision_segmentation_free(NULL);
    hp_vision_image_free(img);
}

/* The plan of a width x height image's bytes at min_side, checked field by field. */
static void check_plan(const void *b, size_t n, int min_side, int fmt, int scale, int ow, int oh,
                       uint64_t cost) {
    hp_vision_decode_plan p;
    REQUIRE(hp_vision_plan_decode(b, n, min_side, &p) == HP_VISION_OK);
    CHECKF(p.format == fmt && p.scale == scale && p.out_width == ow && p.out_height == oh &&
               p.cost_pixels == cost,
           "min_side %d: format %d scale %d out %dx%d cost %llu", min_side, p.format, p.scale,
           p.out_width, p.out_height, (unsigned long long)p.cost_pixels);
}

/* A large JPEG decodes at the smallest DCT scale that keeps min_side pixels on its longer side,
 * to libjpeg's rounded-up size, close to a full decode shrunk by area; PNG stays full size. */
static void test_scaled_decode(void) {
    hp_vision_image *img = gradient(2601, 1301), *full = NULL, *small = NULL, *shrunk = NULL;
    void *buf = NULL;
    size_t len = 0;
    REQUIRE(hp_vision_encode_jpeg(img, 90, &buf, &len) == HP_VISION_OK);
    check_plan(buf, len, 0, HP_VISION_FORMAT_JPEG, 1, 2601, 1301, 2601u * 1301u);
    check_plan(buf, len, 2601, HP_VISION_FORMAT_JPEG, 1, 2601, 1301, 2601u * 1301u);
    check_plan(buf, len, 1301, HP_VISION_FORMAT_JPEG, 2, 1301, 651, 1301u * 651u);
    check_plan(buf, len, 1302, HP_VISION_FORMAT_JPEG, 1, 2601, 1301, 2601u * 1301u);
    check_plan(buf, len, 651, HP_VISION_FORMAT_JPEG, 4, 651, 326, 651u * 326u);
    check_plan(buf, len, 326, HP_VISION_FORMAT_JPEG, 8, 326, 163, 326u * 163u);
    check_plan(buf, len, 1, HP_VISION_FORMAT_JPEG, 8, 326, 163, 326u * 163u); /* 1/8 at most */
    /* libjpeg's output size is the plan's (anything else would be CORRUPT) */
    REQUIRE(hp_vision_decode_scaled(buf, len, 2601u * 1301u, 651, &small) == HP_VISION_OK);
    CHECK(small->width == 651 && small->height == 326);
    REQUIRE(hp_vision_decode(buf, len, 2601u * 1301u, &full) == HP_VISION_OK);
    CHECK(full->width == 2601 && full->height == 1301);
    /* Output pixel j covers input pixels [4j, 4j + 4), the last one partly libjpeg's padding, so
     * pixels compare with an area shrink only where 4 divides the size. */
    hp_vision_image *even = gradient(2600, 1300), *even_small = NULL, *even_full = NULL;
    void *ebuf = NULL;
    size_t elen = 0;
    REQUIRE(hp_vision_encode_jpeg(even, 90, &ebuf, &elen) == HP_VISION_OK);
    REQUIRE(hp_vision_decode_scaled(ebuf, elen, 2600u * 1300u, 640, &even_small) == HP_VISION_OK);
    REQUIRE(hp_vision_decode(ebuf, elen, 2600u * 1300u, &even_full) == HP_VISION_OK);
    REQUIRE(hp_vision_resize(even_full, 650, 325, &shrunk) == HP_VISION_OK);
    CHECK(even_small->width == 650 && even_small->height == 325);
    double d = mean_abs_diff(even_small, shrunk);
    CHECKF(d < 2.0, "1/4 scale against a full decode shrunk: mean abs diff %.2f", d);
    hp_vision_image_free(even);
    hp_vision_image_free(even_small);
    hp_vision_image_free(even_full);
    free(ebuf);
    /* the pixel limit is the full image's */
    hp_vision_image *none = NULL;
    CHECK(hp_vision_decode_scaled(buf, len, 2601u * 1301u - 1, 651, &none) ==
          HP_VISION_ERR_TOO_LARGE);
    CHECK(none == NULL);
    hp_vision_image_free(small), small = NULL;
    REQUIRE(hp_vision_decode_scaled(buf, len, 2601u * 1301u, 0, &small) == HP_VISION_OK);
    CHECK(small->width == 2601 && mean_abs_diff(small, full) == 0.0);
    free(buf);

    REQUIRE(hp_vision_encode_png(img, &buf, &len) == HP_VISION_OK);
    check_plan(buf, len, 651, HP_VISION_FORMAT_PNG, 1, 2601, 1301, 2601u * 1301u);
    hp_vision_image_free(small), small = NULL;
    REQUIRE(hp_vision_decode_scaled(buf, len, 2601u * 1301u, 651, &small) == HP_VISION_OK);
    CHECK(small->width == 2601 && small->height == 1301 && mean_abs_diff(small, img) == 0.0);
    free(buf);

    /* From headers alone: a JPEG of several scans keeps the whole image's coefficients, whether
     * progressive or sequential with a first scan of fewer components than the frame (a 169-byte
     * file of that kind declaring 40 MP had been counted at its 1/8 output); one that cannot be
     * told counts in full too. */
    static const uint8_t sos3[] = {0xFF, 0xDA, 0x00, 0x0C, 0x03, 0x01, 0x00,
                                   0x02, 0x11, 0x03, 0x11, 0x00, 0x3F, 0x00};
    static const uint8_t sos1[] = {0xFF, 0xDA, 0x00, 0x08, 0x01, 0x01, 0x00, 0x00, 0x3F, 0x00};
    uint8_t b[128];
    size_t n = make_jpeg_header(b, 0xC2, 4000, 3000);
    memcpy(b + n, sos3, sizeof sos3);
    check_plan(b, n + sizeof sos3, 640, HP_VISION_FORMAT_JPEG, 4, 1000, 750, 4000u * 3000u);
    n = make_jpeg_header(b, 0xC0, 3000, 4000);
    memcpy(b + n, sos3, sizeof sos3);
    check_plan(b, n + sizeof sos3, 640, HP_VISION_FORMAT_JPEG, 4, 750, 1000, 750u * 1000u);
    memcpy(b + n, sos1, sizeof sos1);
    check_plan(b, n + sizeof sos1, 640, HP_VISION_FORMAT_JPEG, 4, 750, 1000, 3000u * 4000u);
    check_plan(b, n, 640, HP_VISION_FORMAT_JPEG, 4, 750, 1000, 3000u * 4000u); /* no scan */
    hp_vision_decode_plan p;
    CHECK(hp_vision_plan_decode(b, n - 1, 640, &p) == HP_VISION_ERR_CORRUPT);
    CHECK(p.format == HP_VISION_FORMAT_JPEG && p.scale == 0 && p.cost_pixels == 0);
    CHECK(hp_vision_plan_decode("text", 4, 640, &p) == HP_VISION_ERR_UNSUPPORTED);
    CHECK(hp_vision_plan_decode(b, n, 640, NULL) == HP_VISION_ERR_INVALID);
    hp_vision_image_free(full);
    hp_vision_image_free(shrunk);
    hp_vision_image_free(small);
    hp_vision_image_free(img);
}

static void test_helpers(void) {
    hp_vision_image *a = NULL, *b = NULL, *r = NULL;
    REQUIRE(hp_vision_image_new(64, 48, &a) == HP_VISION_OK);
    REQUIRE(hp_vision_image_new(64, 48, &b) == HP_VISION_OK);
    memset(a->data, 128, a->stride * 48), memset(b->data, 128, b->stride * 48);
    CHECK(hp_vision_add_noise(a, 10, 42) == HP_VISION_OK);
    CHECK(hp_vision_add_noise(b, 10, 42) == HP_VISION_OK);
    CHECK(mean_abs_diff(a, b) == 0.0); /* same seed, same noise */
    double sum = 0, sq = 0;
    for (size_t i = 0; i < a->stride * 48; i++)
        sum += a->data[i] - 128.0, sq += (a->data[i] - 128.0) * (a->data[i] - 128.0);
    double n = (double)a->stride * 48, mean = sum / n, sd = sqrt(sq / n - mean * mean);
    CHECKF(fabs(mean) < 0.5 && fabs(sd - 10) < 0.7, "noise mean %.2f sd %.2f", mean, sd);
    memset(b->data, 128, b->stride * 48);
    CHECK(hp_vision_add_noise(b, 10, 43) == HP_VISION_OK);
    CHECK(mean_abs_diff(a, b) > 1.0);
    CHECK(hp_vision_add_noise(a, -1, 1) == HP_VISION_ERR_INVALID);

    /* Blur and resize keep a uniform image uniform. */
    memset(a->data, 77, a->stride * 48);
    CHECK(hp_vision_blur(a, 2.0) == HP_VISION_OK);
    CHECK(a->data[0] == 77 && a->data[a->stride * 24 + 90] == 77);
    CHECK(hp_vision_blur(a, 0) == HP_VISION_ERR_INVALID);
    REQUIRE(hp_vision_resize(a, 20, 15, &r) == HP_VISION_OK);
    CHECK(r->width == 20 && r->height == 15 && r->data[3 * 20 * 15 - 1] == 77);
    hp_vision_image_free(r), r = NULL;
    REQUIRE(hp_vision_resize(a, 100, 70, &r) == HP_VISION_OK);
    CHECK(r->width == 100 && r->height == 70 && r->data[r->stride * 35 + 150] == 77);
    hp_vision_image_free(r);
    CHECK(hp_vision_resize(a, 0, 70, &r) == HP_VISION_ERR_INVALID);
    hp_vision_image_free(a);
    hp_vision_image_free(b);
}

/* ---- synthetic glove images ---- */

#define W 320
#define H 240

typedef struct {
    hp_vision_image *img;
    uint8_t gt[W * H]; /* ground-truth labels */
    uint32_t rng;
} scene;

static uint32_t rnd(scene *s) {
    s->rng = s->rng * 1664525u + 1013904223u;
    return s->rng >> 8;
}
static int rnd_in(scene *s, int lo, int hi) {
    return lo + (int)(rnd(s) % (uint32_t)(hi - lo + 1));
}

static void put(scene *s, int x, int y, const uint8_t rgb[3], int label) {
    if (x < 0 || y < 0 || x >= W || y >= H) return;
    memcpy(s->img->data + (size_t)y * s->img->stride + 3 * (size_t)x, rgb, 3);
    s->gt[y * W + x] = (uint8_t)label;
}

static void rect(scene *s, int x0, int y0, int x1, int y1, const uint8_t rgb[3], int label) {
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) put(s, x, y, rgb, label);
}

static void disc(scene *s, int cx, int cy, int r, const uint8_t rgb[3], int label) {
    for (int y = cy - r; y <= cy + r; y++)
        for (int x = cx - r; x <= cx + r; x++)
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) put(s, x, y, rgb, label);
}

static void hsv_to_rgb(double hdeg, double sat, double val, uint8_t out[3]) {
    double c = val * sat, hp = fmod(hdeg, 360.0) / 60.0, xx = c * (1 - fabs(fmod(hp, 2) - 1));
    double r = 0, g = 0, b = 0;
    if (hp < 1)
        r = c, g = xx;
    else if (hp < 2)
        r = xx, g = c;
    else if (hp < 3)
        g = c, b = xx;
    else if (hp < 4)
        g = xx, b = c;
    else if (hp < 5)
        r = xx, b = c;
    else
        r = c, b = xx;
    double m = val - c;
    out[0] = (uint8_t)lround(255 * (r + m)), out[1] = (uint8_t)lround(255 * (g + m));
    out[2] = (uint8_t)lround(255 * (b + m));
}

/* A grey gradient with random grey, desaturated and dark shapes (none of them glove-like). */
static void background(scene *s, uint32_t seed) {
    s->rng = seed;
    memset(s->gt, 0, sizeof s->gt);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            uint8_t v = (uint8_t)(90 + 80 * x / W), g[3] = {v, v, (uint8_t)(v + 5)};
            put(s, x, y, g, 0);
        }
    for (int i = 0; i < 40; i++) {
        uint8_t c[3];
        int kind = i % 3;
        if (kind == 0) {
            uint8_t v = (uint8_t)rnd_in(s, 20, 250);
            c[0] = c[1] = c[2] = v;
        } else if (kind == 1) {
            hsv_to_rgb(rnd_in(s, 0, 359), rnd_in(s, 0, 25) / 100.0, rnd_in(s, 20, 100) / 100.0, c);
        } else {
            hsv_to_rgb(rnd_in(s, 0, 359), rnd_in(s, 30, 100) / 100.0, rnd_in(s, 0, 12) / 100.0, c);
        }
        int x = rnd_in(s, 0, W - 1), y = rnd_in(s, 0, H - 1);
        if (rnd(s) & 1)
            disc(s, x, y, rnd_in(s, 5, 35), c, 0);
        else
            rect(s, x, y, x + rnd_in(s, 5, 70), y + rnd_in(s, 5, 50), c, 0);
    }
}

/* The glove: a palm, a thumb to the left and four fingers above; the pinky is separated from
 * the palm by a 4-pixel gap (the case bridge_radius exists for). */
static void hand(scene *s) {
    uint8_t c[6][3];
    for (int k = 0; k < 6; k++) c[k][0] = glove[k].r, c[k][1] = glove[k].g, c[k][2] = glove[k].b;
    rect(s, 96, 110, 204, 200, c[0], 1);
    disc(s, 150, 195, 40, c[0], 1);
    rect(s, 46, 138, 96, 162, c[1], 2);
    rect(s, 98, 32, 120, 110, c[2], 3);
    rect(s, 126, 20, 148, 110, c[3], 4);
    rect(s, 154, 30, 176, 110, c[4], 5);
    rect(s, 182, 48, 202, 106, c[5], 6);
    /* Saturated clutter far from the hand, bigger than min_hand_pixels: must not be kept. */
    disc(s, 290, 28, 11, c[5], 0);
    rect(s, 270, 200, 290, 220, c[2], 0);
}

/* Lighting across the whole image (gain falling from 1.0 to about 0.5) with a colour cast. */
static void shade(scene *s, double gain, double cast_r, double cast_b) {
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double f = gain * (0.5 + 0.5 * (0.6 * x / W + 0.4 * (1.0 - (double)y / H)));
            uint8_t *p = s->img->data + (size_t)y * s->img->stride + 3 * (size_t)x;
            double m[3] = {cast_r, 1.0, cast_b};
            for (int k = 0; k < 3; k++) {
                double v = p[k] * f * m[k];
                p[k] = (uint8_t)(v > 255 ? 255 : v);
            }
        }
}

/* Blur, noise and a JPEG round trip: what the camera and the upload do to the picture. */
static hp_vision_image *degrade(scene *s, uint64_t seed) {
    void *buf = NULL;
    size_t len = 0;
    hp_vision_image *out = NULL;
    REQUIRE(hp_vision_blur(s->img, 1.0) == HP_VISION_OK);
    REQUIRE(hp_vision_add_noise(s->img, 6.0, seed) == HP_VISION_OK);
    REQUIRE(hp_vision_encode_jpeg(s->img, 75, &buf, &len) == HP_VISION_OK);
    REQUIRE(hp_vision_decode(buf, len, W * H, &out) == HP_VISION_OK);
    free(buf);
    return out;
}

static double iou(const scene *s, const hp_vision_segmentation *seg, int label) {
    long inter = 0, uni = 0;
    for (int i = 0; i < W * H; i++) {
        int a = s->gt[i] == label, b = seg->labels[i] == label;
        inter += a && b, uni += a || b;
    }
    return uni ? (double)inter / uni : 0.0;
}

static void check_hand(const scene *s, const hp_vision_segmentation *seg, const char *what) {
    CHECKF(seg->found == 1, "%s: hand found", what);
    CHECK(seg->width == W && seg->height == H && seg->nparts == 6);
    uint64_t total = 0;
    double worst = 1.0;
    for (int k = 1; k <= 6; k++) {
        double v = iou(s, seg, k);
        CHECKF(v >= 0.9, "%s: part %d IoU %.3f", what, k, v);
        worst = v < worst ? v : worst;
        total += seg->counts[k];
    }
    printf("%s: worst part IoU %.3f\n", what, worst);
    CHECK(total == seg->hand_pixels && seg->counts[0] == 0);
    /* The ground-truth hand spans x 46..203, y 20..234. */
    CHECKF(abs(seg->bbox_x - 46) <= 3 && abs(seg->bbox_y - 20) <= 3 &&
               abs(seg->bbox_x + seg->bbox_w - 204) <= 3 &&
               abs(seg->bbox_y + seg->bbox_h - 235) <= 3,
           "%s: bbox %d,%d %dx%d", what, seg->bbox_x, seg->bbox_y, seg->bbox_w, seg->bbox_h);
    /* Nothing of the far clutter survives. */
    long far = 0;
    for (int y = 0; y < H; y++)
        for (int x = 230; x < W; x++) far += seg->labels[y * W + x] != 0;
    CHECKF(far == 0, "%s: %ld labelled pixels in the clutter", what, far);
}

static scene sc;

static void test_segment(void) {
    hp_vision_segment_options opt;
    hp_vision_segment_options_default(&opt);
    hp_vision_segmentation *seg = NULL;

    /* Plain light; dim; dim with a warm cast; bright with a cool cast. */
    static const double light[4][3] = {
        {1.0, 1.0, 1.0}, {0.65, 1.0, 1.0}, {0.65, 1.15, 0.85}, {1.0, 0.85, 1.15}};
    for (uint32_t seed = 1; seed <= 4; seed++) {
        char what[64];
        REQUIRE(hp_vision_image_new(W, H, &sc.img) == HP_VISION_OK);
        background(&sc, seed * 7919u);
        hand(&sc);
        shade(&sc, light[seed - 1][0], light[seed - 1][1], light[seed - 1][2]);
        hp_vision_image *img = degrade(&sc, seed);
        REQUIRE(hp_vision_segment(img, glove, 6, &opt, &seg) == HP_VISION_OK);
        snprintf(what, sizeof what, "scene %u", (unsigned)seed);
        check_hand(&sc, seg, what);
        hp_vision_segmentation_free(seg), seg = NULL;

        if (seed == 1) {
            /* Without the bridging dilation the detached pinky is not part of the hand. */
            hp_vision_segment_options nob = opt;
            nob.bridge_radius = 0;
            REQUIRE(hp_vision_segment(img, glove, 6, &nob, &seg) == HP_VISION_OK);
            CHECK(seg->found == 1 && seg->counts[6] == 0 && iou(&sc, seg, 1) >= 0.9);
            hp_vision_segmentation_free(seg), seg = NULL;
            /* NULL options are the defaults. */
            REQUIRE(hp_vision_segment(img, glove, 6, NULL, &seg) == HP_VISION_OK);
            CHECK(seg->found == 1 && iou(&sc, seg, 3) >= 0.9);
            hp_vision_segmentation_free(seg), seg = NULL;
        }
        hp_vision_image_free(img);
        hp_vision_image_free(sc.img);
    }
}

static void test_no_hand(void) {
    hp_vision_segmentation *seg = NULL;
    REQUIRE(hp_vision_image_new(W, H, &sc.img) == HP_VISION_OK);
    background(&sc, 12345);
    shade(&sc, 1.0, 1.0, 1.0);
    hp_vision_image *img = degrade(&sc, 99);
    REQUIRE(hp_vision_segment(img, glove, 6, NULL, &seg) == HP_VISION_OK);
    CHECK(seg->found == 0 && seg->hand_pixels == 0 && seg->bbox_w == 0);
    long lit = 0;
    for (int i = 0; i < W * H; i++) lit += seg->labels[i] != 0;
    CHECK(lit == 0);
    hp_vision_segmentation_free(seg), seg = NULL;

    /* A glove-coloured blob below min_hand_pixels is still "no hand". */
    uint8_t red[3] = {glove[1].r, glove[1].g, glove[1].b};
    disc(&sc, 100, 100, 6, red, 2);
    REQUIRE(hp_vision_segment(sc.img, glove, 6, NULL, &seg) == HP_VISION_OK);
    CHECK(seg->found == 0 && seg->counts[2] == 0);
    hp_vision_segmentation_free(seg), seg = NULL;

    /* Argument checks. */
    hp_vision_segment_options opt;
    hp_vision_segment_options_default(&opt);
    CHECK(hp_vision_segment(NULL, glove, 6, &opt, &seg) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_segment(img, NULL, 6, &opt, &seg) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_segment(img, glove, 0, &opt, &seg) == HP_VISION_ERR_INVALID);
    CHECK(hp_vision_segment(img, glove, HP_VISION_MAX_PARTS + 1, &opt, &seg) ==
          HP_VISION_ERR_INVALID);
    hp_vision_rgb grey[2] = {{0xe6, 0x1a, 0xe6}, {100, 100, 100}};
    CHECK(hp_vision_segment(img, grey, 2, &opt, &seg) == HP_VISION_ERR_INVALID);
    opt.max_hue_distance = 91;
    CHECK(hp_vision_segment(img, glove, 6, &opt, &seg) == HP_VISION_ERR_INVALID);
    CHECK(seg == NULL);
    hp_vision_image_free(img);
    hp_vision_image_free(sc.img);
}

int main(void) {
    hp_vision_init();
    test_probe_png();
    test_probe_jpeg();
    test_probe_other();
    test_alpha();
    test_scan_limit();
    test_round_trips();
    test_scaled_decode();
    test_helpers();
    test_segment();
    test_no_hand();
    return hp_test_report("test_vision");
}
