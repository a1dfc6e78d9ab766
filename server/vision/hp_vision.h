/*
 * hp_vision.h - image input/output and glove segmentation for handpose, a plain-C interface to a
 * small C++17 shim over OpenCV 4.6 (core, imgproc, imgcodecs). OpenCV has no C API any more, so
 * nothing of OpenCV appears here: only plain structs, integers and byte buffers.
 *
 * Errors: every function that can fail returns an int status, HP_VISION_OK (0) on success or one
 * of the negative HP_VISION_ERR_* codes; hp_vision_strerror() gives a fixed, generic message for
 * a code (never OpenCV's own text, which names source paths). Output pointers are left untouched
 * (or set to NULL/0) on failure. The codes are chosen so an HTTP layer can map them directly:
 * UNSUPPORTED -> 415, TOO_LARGE -> 413, CORRUPT -> 422, the rest -> 500.
 *
 * Ownership: images and segmentations are allocated here and released with their *_free
 * function; *_free(NULL) is a no-op. Encoded buffers are malloc'd and released with free().
 *
 * Threads: every function is reentrant; there is no shared mutable state. The first call that
 * uses OpenCV calls cv::setNumThreads(0) (the HTTP pool already uses every core); call
 * hp_vision_init() at start-up to make that explicit.
 *
 * Cost (RelWithDebInfo, one core of the dev VM, noisy): hp_vision_segment about 6-17 ms at
 * 320x240, 25-60 ms at 640x480, 150-240 ms at 1920x1080; downscale big uploads first.
 *
 * Input policy: only PNG and JPEG are accepted, recognised by their first bytes; the image size
 * is read from the PNG IHDR / JPEG SOFn header by this library and checked against the caller's
 * pixel limit before any decoder sees the data. EXIF orientation is ignored.
 */
#ifndef HP_VISION_H
#define HP_VISION_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum hp_vision_status {
    HP_VISION_OK = 0,
    HP_VISION_ERR_INVALID = -1,     /* bad argument (NULL pointer, bad size or option) */
    HP_VISION_ERR_UNSUPPORTED = -2, /* neither PNG nor a JPEG the decoder reads, or empty input */
    HP_VISION_ERR_TOO_LARGE = -3,   /* dimensions exceed the pixel limit */
    HP_VISION_ERR_CORRUPT = -4,     /* truncated or malformed header, or the decoder failed */
    HP_VISION_ERR_NOMEM = -5,       /* allocation failed */
    HP_VISION_ERR_INTERNAL = -6     /* any other failure inside OpenCV */
};

enum hp_vision_format {
    HP_VISION_FORMAT_NONE = 0,
    HP_VISION_FORMAT_PNG = 1,
    HP_VISION_FORMAT_JPEG = 2
};

/* Largest width or height hp_vision_image_new accepts; keeps every byte offset in an int. */
#define HP_VISION_MAX_DIM 32768
/* Largest number of glove parts in a colour table; part i gets label i + 1, 0 is background. */
#define HP_VISION_MAX_PARTS 15

/* A static, generic, English message for a status code (never NULL). */
const char *hp_vision_strerror(int status);

/* Optional: performs the one-time set-up (cv::setNumThreads(0)); later calls do nothing. */
void hp_vision_init(void);

/* An 8-bit RGB image, rows top to bottom, pixel (x, y) at data[y * stride + 3 * x]. */
typedef struct hp_vision_image {
    int width, height;
    size_t stride; /* bytes per row, >= 3 * width */
    uint8_t *data;
} hp_vision_image;

/* A new black image of width x height (1..HP_VISION_MAX_DIM each). */
int hp_vision_image_new(int width, int height, hp_vision_image **out);
void hp_vision_image_free(hp_vision_image *img);

/*
 * Identifies the format from the first bytes and reads the dimensions from the header, never
 * reading past bytes[n - 1]. Any output pointer may be NULL. Returns UNSUPPORTED when the data is
 * neither PNG nor JPEG (with *format = NONE) or a JPEG of a kind the decoder cannot read
 * (lossless, hierarchical, 12-bit), CORRUPT when it is but the header is truncated or
 * malformed (with *format set), else OK with width, height >= 1. Call it on the complete body:
 * a JPEG's SOF may follow up to 64 KiB per APPn segment (EXIF), so a prefix reads as CORRUPT.
 */
int hp_vision_probe(const void *bytes, size_t n, int *format, int *width, int *height);

/*
 * Decodes a PNG or JPEG to RGB8. Refuses width * height > max_pixels with TOO_LARGE after
 * reading only the header. A decoder failure, or a decoded size different from the header's,
 * is CORRUPT. A JPEG with a truncated scan may still decode (libjpeg pads it) and succeed. A JPEG
 * with more passes than hp_vision_jpeg_max_passes allows is CORRUPT; a
 * lossless, hierarchical or 12-bit JPEG is UNSUPPORTED. A PNG's transparent pixels (an alpha
 * channel, or tRNS of a palette or colour image) come out over mid grey (128, 128, 128), blended
 * by their alpha; a grey PNG keeps its tRNS grey (grey either way).
 */
int hp_vision_decode(const void *bytes, size_t n, uint64_t max_pixels, hp_vision_image **out);

/*
 * How hp_vision_decode_scaled decodes an image for a caller that needs its longer side to have
 * only min_side pixels: a JPEG at 1/scale of its size (libjpeg's DCT scaling: 2, 4 or 8, the
 * largest whose longer side keeps min_side pixels; ceil(width / scale) x ceil(height / scale)),
 * anything else, or min_side <= 0, at full size (scale 1). cost_pixels is what the decode holds
 * at once, in pixels: the output's, but the whole image's for a JPEG of several scans
 * (progressive, or sequential with a first scan of fewer components than the frame, or one whose
 * first scan cannot be read from the header), whose coefficients libjpeg keeps for every block.
 */
typedef struct hp_vision_decode_plan {
    int format;        /* HP_VISION_FORMAT_* */
    int width, height; /* the image's, from its header */
    int scale;         /* 1, 2, 4 or 8 */
    int out_width, out_height;
    uint64_t cost_pixels;
} hp_vision_decode_plan;

/* The plan from the header alone (as hp_vision_probe, with the same status codes); on failure
 * *plan is zero but for its format. */
int hp_vision_plan_decode(const void *bytes, size_t n, int min_side, hp_vision_decode_plan *plan);

/* hp_vision_decode at the plan's scale: the pixel limit applies to the full image, the output
 * is out_width x out_height. hp_vision_decode is this with min_side 0. */
int hp_vision_decode_scaled(const void *bytes, size_t n, uint64_t max_pixels, int min_side,
                            hp_vision_image **out);

/* The most passes hp_vision_decode takes in a JPEG of that size: a scan of a progressive JPEG is
 * its components' share of the blocks (by their sampling factors) of a pass over every pixel,
 * and passes x pixels stay under 2^29, with at least 16 and at most 256 (libjpeg's progressive
 * JPEGs make 5 or 6). hp_vision_jpeg_passes gives a JPEG's passes (possibly more: it counts
 * every FF DA after the frame header), or -1 when the bytes are not a JPEG that probes OK. */
int hp_vision_jpeg_max_passes(int width, int height);
double hp_vision_jpeg_passes(const void *bytes, size_t n);

/* Encode to a malloc'd buffer (*out, *out_len) the caller releases with free(). */
int hp_vision_encode_png(const hp_vision_image *img, void **out, size_t *out_len);
/* quality 1..100 */
int hp_vision_encode_jpeg(const hp_vision_image *img, int quality, void **out, size_t *out_len);

/* In-place Gaussian blur with standard deviation sigma (> 0, at most 100) pixels. */
int hp_vision_blur(hp_vision_image *img, double sigma);
/*
 * In-place additive Gaussian noise of standard deviation sigma (0..255) on every channel,
 * clamped to 0..255. Deterministic for a given seed on every platform (own generator).
 */
int hp_vision_add_noise(hp_vision_image *img, double sigma, uint64_t seed);
/* A new image resized to width x height (area averaging when shrinking, bilinear otherwise). */
int hp_vision_resize(const hp_vision_image *img, int width, int height, hp_vision_image **out);

/* One glove colour; the table passed to hp_vision_segment comes from the model. */
typedef struct hp_vision_rgb {
    uint8_t r, g, b;
} hp_vision_rgb;

/* Segmentation thresholds; start from hp_vision_segment_options_default and adjust. */
typedef struct hp_vision_segment_options {
    int white_balance;    /* 1: grey-world correction estimated on the unsaturated pixels before
                             classifying (undoes a coloured light); 0 = off; default 1 */
    int max_hue_distance; /* 8-bit hue units (hue runs 0..179, red wraps); default 14 */
    int min_saturation;   /* 0..255; below this a pixel is grey, default 100 */
    int min_value;        /* 0..255; below this a pixel is too dark to trust, default 45 */
    int open_radius;      /* per-part opening removes speckles; 0 = none, default 1 */
    int close_radius;     /* per-part closing fills pinholes; 0 = none, default 2 */
    int edge_ratio;       /* percent: an edge pixel is kept when its chroma (max - min) is at
                             least this share of the part's chroma nearby, which puts edges at
                             the blend midpoint; 0 = off, default 50 */
    int bridge_radius;    /* dilation joining fingers across thin gaps before choosing the
                             hand component (only for the choice); 0 = none, default 3 */
    int min_hand_pixels;  /* a largest component smaller than this is "no hand"; default 200 */
} hp_vision_segment_options;

void hp_vision_segment_options_default(hp_vision_segment_options *opt);

typedef struct hp_vision_segmentation {
    int width, height; /* as the input image; labels stride == width */
    uint8_t *labels;   /* width * height bytes: 0 background, 1..nparts glove parts */
    int nparts;        /* the colour table's length */
    int found;         /* 1 when a hand was found; 0 = "no hand" (labels all 0) */
    uint64_t counts[HP_VISION_MAX_PARTS + 1]; /* pixels per label in the hand; [0] unused (0) */
    uint64_t hand_pixels;                     /* sum of counts[1..nparts] */
    int bbox_x, bbox_y, bbox_w, bbox_h;       /* the hand's bounding box; all 0 if !found */
} hp_vision_segmentation;

/*
 * Labels the glove parts of img: HSV classification by nearest hue to colours[0..nparts-1]
 * (1 <= nparts <= HP_VISION_MAX_PARTS; colours must be saturated, else INVALID), per-part
 * opening and closing, then keeps only the largest connected component (8-connected) of the
 * union of all parts. opt may be NULL for the defaults. "No hand" is success with found = 0.
 */
int hp_vision_segment(const hp_vision_image *img, const hp_vision_rgb *colours, int nparts,
                      const hp_vision_segment_options *opt, hp_vision_segmentation **out);
void hp_vision_segmentation_free(hp_vision_segmentation *seg);

#ifdef __cplusplus
}
#endif

#endif
