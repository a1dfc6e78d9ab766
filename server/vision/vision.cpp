/*
 * vision.cpp - the C++17 shim behind hp_vision.h. Every exported function is noexcept in effect:
 * OpenCV and allocation failures are caught here and turned into status codes, because no C++
 * exception may cross into the C callers.
 */
#include "hp_vision.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

namespace {

// A progressive JPEG costs a pass over its pixels per scan (a scan of some components, their
// share of the blocks), so a tiny file with thousands of scans is a CPU bomb. The passes are
// what costs, so a large image gets fewer: passes x pixels at most kMaxPassPixels (2^29, about 13
// passes over 40 MP, which already take a second), but always 16 and at most 256. libjpeg's own
// progressive scripts make about 5 (10 scans of YCbCr) and 6 (18 scans of CMYK).
constexpr int kMaxJpegPasses = 256;
constexpr int kMinJpegPasses = 16;
constexpr uint64_t kMaxPassPixels = (uint64_t)1 << 29;

// How far (pixels) to look for a part's full chroma when placing its edges: more than the blur
// and chroma-subsampling spread, less than half a finger.
constexpr int kEdgeRadius = 3;

std::once_flag g_init_once;

void ensure_init() {
    std::call_once(g_init_once, [] {
        try {
            cv::setNumThreads(0);
        } catch (...) {
            // Running with OpenCV's default thread count is still correct, only slower.
        }
    });
}

// Runs body and maps every exception to a code; cv_code is what an OpenCV error means here.
template <class F> int guarded(int cv_code, F &&body) noexcept {
    try {
        ensure_init();
        return body();
    } catch (const cv::Exception &) {
        return cv_code;
    } catch (const std::bad_alloc &) {
        return HP_VISION_ERR_NOMEM;
    } catch (...) {
        return HP_VISION_ERR_INTERNAL;
    }
}

uint32_t be16(const uint8_t *p) {
    return (uint32_t)p[0] << 8 | p[1];
}
uint32_t be32(const uint8_t *p) {
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

const uint8_t kPngSig[8] = {0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A};

// The signature must be followed by IHDR as the first chunk (PNG spec 5.6); its CRC is left to
// libpng, which checks it while decoding.
int probe_png(const uint8_t *b, size_t n, uint32_t *w, uint32_t *h) {
    if (n < 8 + 8 + 13 + 4) return HP_VISION_ERR_CORRUPT;
    if (be32(b + 8) != 13 || std::memcmp(b + 12, "IHDR", 4) != 0) return HP_VISION_ERR_CORRUPT;
    *w = be32(b + 16);
    *h = be32(b + 20);
    // The spec caps both at 2^31 - 1; 0 is invalid.
    if (*w == 0 || *h == 0 || *w > 0x7FFFFFFFu || *h > 0x7FFFFFFFu) return HP_VISION_ERR_CORRUPT;
    return HP_VISION_OK;
}

bool is_sof(uint8_t m) {
    // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC), which share the range.
    return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

// What the build's libjpeg decodes at 8 bits: baseline, extended and progressive, Huffman or
// arithmetic. Lossless (C3, CB), hierarchical (C5-C7, CD-CF) and other precisions are valid JPEG
// it cannot read: unsupported, not corrupt.
bool sof_supported(uint8_t m, uint8_t precision) {
    return precision == 8 && (m == 0xC0 || m == 0xC1 || m == 0xC2 || m == 0xC9 || m == 0xCA);
}

// A frame's components: their ids and blocks per MCU (H x V), what a scan of each costs.
struct jpeg_frame {
    int nf = 0, total = 0;    // components; the sum of their H x V (a whole pass)
    bool full_buffer = false; // libjpeg keeps every block's coefficients (more than one scan)
    uint8_t id[256] = {}, hv[256] = {};
};

// The component count of the first scan header at or after offset i (the end of the frame
// header), walking the marker segments between; -1 when there is none to be read.
int first_scan_components(const uint8_t *b, size_t n, size_t i) {
    for (;;) {
        if (i >= n || b[i] != 0xFF) return -1;
        while (i < n && b[i] == 0xFF) i++;
        if (i >= n) return -1;
        uint8_t m = b[i++];
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;
        if (n - i < 2) return -1;
        size_t len = be16(b + i);
        if (m == 0xDA) return len >= 3 && n - i >= 3 ? b[i + 2] : -1;
        if (len < 2 || len > n - i) return -1;
        i += len;
    }
}

// Walks the marker segments after SOI up to the first SOFn. Strict: garbage between segments,
// a scan before the frame header or a segment running past the end is corrupt. *sof_end is the
// offset just after the SOF segment.
int probe_jpeg(const uint8_t *b, size_t n, uint32_t *w, uint32_t *h, size_t *sof_end,
               jpeg_frame *fr) {
    size_t i = 2;
    for (;;) {
        if (i >= n || b[i] != 0xFF) return HP_VISION_ERR_CORRUPT;
        while (i < n && b[i] == 0xFF) i++; // fill bytes
        if (i >= n) return HP_VISION_ERR_CORRUPT;
        uint8_t m = b[i++];
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue; // TEM, RSTn: no length
        if (m == 0x00 || m == 0xD8 || m == 0xD9 || m == 0xDA) return HP_VISION_ERR_CORRUPT;
        if (n - i < 2) return HP_VISION_ERR_CORRUPT;
        size_t len = be16(b + i);
        if (len < 2 || len > n - i) return HP_VISION_ERR_CORRUPT;
        if (is_sof(m)) {
            // Lf(2) P(1) Y(2) X(2) Nf(1), then 3 bytes per component.
            if (len < 8 || len < 8 + 3 * (size_t)b[i + 7]) return HP_VISION_ERR_CORRUPT;
            *h = be16(b + i + 3);
            *w = be16(b + i + 5);
            // Y = 0 defers the height to a DNL marker, which libjpeg does not support.
            if (*w == 0 || *h == 0 || b[i + 7] == 0) return HP_VISION_ERR_CORRUPT;
            *sof_end = i + len;
            // Sampling factors 1..4 and distinct ids (T.81 B.2.2): the decoder refuses the first
            // and takes the first of repeated ids, which would let a scan's cost be misread.
            jpeg_frame own, *f = fr ? fr : &own;
            *f = jpeg_frame();
            f->nf = b[i + 7];
            // Progressive, or sequential with a first scan of fewer components than the frame
            // (then more scans follow): libjpeg buffers the whole image's coefficients.
            int ns = first_scan_components(b, n, i + len);
            f->full_buffer = m == 0xC2 || m == 0xCA || ns < 0 || ns < b[i + 7];
            for (int c = 0; c < f->nf; c++) {
                uint8_t id = b[i + 8 + 3 * c], hs = b[i + 9 + 3 * c] >> 4,
                        vs = b[i + 9 + 3 * c] & 15;
                if (hs < 1 || hs > 4 || vs < 1 || vs > 4) return HP_VISION_ERR_CORRUPT;
                for (int k = 0; k < c; k++)
                    if (f->id[k] == id) return HP_VISION_ERR_CORRUPT;
                f->id[c] = id;
                f->hv[c] = (uint8_t)(hs * vs);
                f->total += f->hv[c];
            }
            return sof_supported(m, b[i + 2]) ? HP_VISION_OK : HP_VISION_ERR_UNSUPPORTED;
        }
        i += len;
    }
}

// The blocks the scans cover, in units of one block per MCU: each SOS adds the H x V of every
// component it names (16, the most, for an id the frame lacks or a header cut short), so
// fr->total of them are one pass over the image, whatever the subsampling (a scan of the luma of
// a 4:2:0 image is 4 of 6). Over-counts (an FF DA pair may sit inside a table or a scan's
// data), which only makes the limit stricter; stops past `limit`.
long count_jpeg_scan_blocks(const uint8_t *b, size_t n, size_t from, const jpeg_frame *fr,
                            long limit) {
    long sum = 0;
    for (size_t i = from; i + 1 < n && sum <= limit; i++) {
        const void *p = std::memchr(b + i, 0xFF, n - 1 - i);
        if (!p) break;
        i = (size_t)((const uint8_t *)p - b);
        if (b[i + 1] != 0xDA) continue;
        int ns = i + 4 < n ? b[i + 4] : 1;
        if (ns < 1) ns = 1;
        for (int j = 0; j < ns && j < 4; j++) {
            int hv = 16;
            size_t at = i + 5 + 2 * (size_t)j;
            for (int c = 0; at < n && c < fr->nf; c++)
                if (fr->id[c] == b[at]) hv = fr->hv[c];
            sum += hv;
        }
    }
    return sum;
}

// Whether a PNG may hold transparency: an alpha channel (colour types 4 and 6) or a tRNS chunk
// (which comes before the first IDAT).
bool png_has_alpha(const uint8_t *b, size_t n) {
    if (b[25] == 4 || b[25] == 6) return true;
    for (size_t i = 8; n - i >= 12;) {
        size_t len = be32(b + i);
        if (std::memcmp(b + i + 4, "tRNS", 4) == 0) return true;
        if (std::memcmp(b + i + 4, "IDAT", 4) == 0 || len > n - i - 12) break;
        i += 12 + len;
    }
    return false;
}

// An 8- or 16-bit image of 1, 3 or 4 channels (BGR order, as imdecode gives) as BGR8, its
// transparent parts over mid grey: a glove photograph's background is what shows through, and
// grey, having no saturation, is background to the segmentation.
cv::Mat flatten_alpha(const cv::Mat &in) {
    cv::Mat m8;
    if (in.depth() == CV_16U)
        in.convertTo(m8, CV_8U, 1.0 / 257);
    else
        m8 = in;
    cv::Mat bgr;
    if (m8.channels() == 1) {
        cv::cvtColor(m8, bgr, cv::COLOR_GRAY2BGR);
        return bgr;
    }
    if (m8.channels() == 3) return m8;
    if (m8.channels() != 4) return cv::Mat(); // imdecode makes no other layout
    bgr.create(m8.rows, m8.cols, CV_8UC3);
    for (int y = 0; y < m8.rows; y++) {
        const uint8_t *s = m8.ptr<uint8_t>(y);
        uint8_t *d = bgr.ptr<uint8_t>(y);
        for (int x = 0; x < m8.cols; x++, s += 4, d += 3) {
            unsigned a = s[3];
            for (int k = 0; k < 3; k++) d[k] = (uint8_t)((s[k] * a + 128u * (255 - a) + 127) / 255);
        }
    }
    return bgr;
}

int probe(const uint8_t *b, size_t n, int *format, uint32_t *w, uint32_t *h, size_t *sof_end,
          jpeg_frame *fr) {
    *format = HP_VISION_FORMAT_NONE;
    if (b && n >= 8 && std::memcmp(b, kPngSig, 8) == 0) {
        *format = HP_VISION_FORMAT_PNG;
        return probe_png(b, n, w, h);
    }
    if (b && n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
        *format = HP_VISION_FORMAT_JPEG;
        return probe_jpeg(b, n, w, h, sof_end, fr);
    }
    return HP_VISION_ERR_UNSUPPORTED;
}

// libjpeg's DCT scaling decodes a JPEG at 1/2, 1/4 or 1/8 of its size (ceil(w / f) x
// ceil(h / f)) for much less than a full decode and a shrink: most of the inverse transform,
// the upsampling and the colour conversion are skipped. The largest f whose longer side still
// has min_side pixels; 1 for PNG (libpng cannot) and for min_side <= 0.
void plan_scale(hp_vision_decode_plan *plan, uint32_t w, uint32_t h, int min_side,
                bool full_buffer) {
    uint32_t side = w > h ? w : h, f = 1;
    if (plan->format == HP_VISION_FORMAT_JPEG && min_side > 0)
        while (f < 8 && (side + 2 * f - 1) / (2 * f) >= (uint32_t)min_side) f *= 2;
    plan->width = (int)w;
    plan->height = (int)h;
    plan->scale = (int)f;
    plan->out_width = (int)((w + f - 1) / f);
    plan->out_height = (int)((h + f - 1) / f);
    // a JPEG of several scans keeps its coefficients for every block of the full image
    plan->cost_pixels =
        full_buffer ? (uint64_t)w * h : (uint64_t)plan->out_width * plan->out_height;
}

int read_flags(int scale) {
    switch (scale) {
    case 2:
        return cv::IMREAD_REDUCED_COLOR_2;
    case 4:
        return cv::IMREAD_REDUCED_COLOR_4;
    case 8:
        return cv::IMREAD_REDUCED_COLOR_8;
    default:
        return cv::IMREAD_COLOR;
    }
}

bool valid_image(const hp_vision_image *img) {
    return img && img->data && img->width >= 1 && img->height >= 1 &&
           img->width <= HP_VISION_MAX_DIM && img->height <= HP_VISION_MAX_DIM &&
           img->stride >= 3 * (size_t)img->width;
}

// A Mat header over the caller's pixels (no copy); const_cast is safe as long as the callers
// that take a const image only read through it.
cv::Mat wrap(const hp_vision_image *img) {
    return cv::Mat(img->height, img->width, CV_8UC3, const_cast<uint8_t *>(img->data), img->stride);
}

hp_vision_image *image_alloc(int width, int height) {
    auto *img = static_cast<hp_vision_image *>(std::malloc(sizeof(hp_vision_image)));
    if (!img) return nullptr;
    img->width = width;
    img->height = height;
    img->stride = 3 * (size_t)width;
    img->data = static_cast<uint8_t *>(std::calloc((size_t)height, img->stride));
    if (!img->data) {
        std::free(img);
        return nullptr;
    }
    return img;
}

// Copies src (any layout OpenCV produced) into our malloc'd buffer so C callers can free it.
int copy_out(const cv::Mat &src, hp_vision_image **out) {
    hp_vision_image *img = image_alloc(src.cols, src.rows);
    if (!img) return HP_VISION_ERR_NOMEM;
    cv::Mat dst = wrap(img);
    src.copyTo(dst);
    if (dst.data != img->data) { // copyTo reallocated: cannot happen for matching size and type
        hp_vision_image_free(img);
        return HP_VISION_ERR_INTERNAL;
    }
    *out = img;
    return HP_VISION_OK;
}

int encode(const hp_vision_image *img, const char *ext, const std::vector<int> &params, void **out,
           size_t *out_len) {
    if (!valid_image(img) || !out || !out_len) return HP_VISION_ERR_INVALID;
    cv::Mat bgr;
    cv::cvtColor(wrap(img), bgr, cv::COLOR_RGB2BGR);
    std::vector<uint8_t> buf;
    if (!cv::imencode(ext, bgr, buf, params) || buf.empty()) return HP_VISION_ERR_INTERNAL;
    void *p = std::malloc(buf.size());
    if (!p) return HP_VISION_ERR_NOMEM;
    std::memcpy(p, buf.data(), buf.size());
    *out = p;
    *out_len = buf.size();
    return HP_VISION_OK;
}

// splitmix64: tiny, fast and fully specified, so noise is reproducible from the seed alone.
uint64_t splitmix64(uint64_t *state) {
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// Approximately N(0, 1) as the sum of twelve 16-bit uniforms (Irwin-Hall), in integers so no
// libm rounding differences can change the result between platforms.
double gauss(uint64_t *state) {
    int64_t sum = 0;
    for (int k = 0; k < 3; k++) {
        uint64_t r = splitmix64(state);
        for (int j = 0; j < 4; j++) sum += (int64_t)((r >> (16 * j)) & 0xFFFF);
    }
    return (double)(sum - 12 * 32768) / 65536.0;
}

int hue_of(hp_vision_rgb c, int *hue) {
    cv::Mat rgb(1, 1, CV_8UC3), hsv;
    rgb.at<cv::Vec3b>(0, 0) = cv::Vec3b(c.r, c.g, c.b);
    cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
    cv::Vec3b v = hsv.at<cv::Vec3b>(0, 0);
    if (v[1] == 0 || v[2] == 0) return HP_VISION_ERR_INVALID; // grey or black: no hue
    *hue = v[0];
    return HP_VISION_OK;
}

cv::Mat disc(int radius) {
    return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

bool valid_options(const hp_vision_segment_options &o) {
    return o.max_hue_distance >= 0 && o.max_hue_distance <= 90 && o.min_saturation >= 0 &&
           o.min_saturation <= 255 && o.min_value >= 0 && o.min_value <= 255 &&
           o.open_radius >= 0 && o.open_radius <= 50 && o.close_radius >= 0 &&
           o.close_radius <= 50 && o.edge_ratio >= 0 && o.edge_ratio <= 100 &&
           o.bridge_radius >= 0 && o.bridge_radius <= 50 &&
           (o.white_balance == 0 || o.white_balance == 1) && o.min_hand_pixels >= 0;
}

// Grey-world correction estimated on the pixels that look grey (below the saturation floor):
// a coloured light tints grey clutter until it passes for a glove colour and shifts the glove
// hues; the background is mostly such pixels, the glove none of them. Returns a corrected copy,
// or rgb itself when too few grey pixels make the estimate unreliable.
cv::Mat white_balance(const cv::Mat &rgb, int min_s, int min_v) {
    uint64_t sum[3] = {0, 0, 0}, count = 0;
    for (int y = 0; y < rgb.rows; y++) {
        const uint8_t *p = rgb.ptr<uint8_t>(y);
        for (int x = 0; x < rgb.cols; x++, p += 3) {
            int mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
            if (mx < min_v || (mx - mn) * 255 >= min_s * mx) continue;
            sum[0] += p[0], sum[1] += p[1], sum[2] += p[2], count++;
        }
    }
    if (count < (uint64_t)rgb.total() / 20 || !sum[0] || !sum[1] || !sum[2]) return rgb;
    double grey = (double)(sum[0] + sum[1] + sum[2]) / 3.0;
    uint8_t lut[3][256];
    for (int c = 0; c < 3; c++) {
        double gain = std::min(2.0, std::max(0.5, grey / (double)sum[c]));
        for (int v = 0; v < 256; v++) lut[c][v] = cv::saturate_cast<uint8_t>(v * gain);
    }
    cv::Mat out(rgb.rows, rgb.cols, CV_8UC3);
    for (int y = 0; y < rgb.rows; y++) {
        const uint8_t *p = rgb.ptr<uint8_t>(y);
        uint8_t *q = out.ptr<uint8_t>(y);
        for (int x = 0; x < 3 * rgb.cols; x += 3)
            q[x] = lut[0][p[x]], q[x + 1] = lut[1][p[x + 1]], q[x + 2] = lut[2][p[x + 2]];
    }
    return out;
}

int segment(const hp_vision_image *img, const hp_vision_rgb *colours, int nparts,
            const hp_vision_segment_options &o, hp_vision_segmentation **out) {
    const int w = img->width, h = img->height;

    // Hue -> label lookup: nearest table hue on the hue circle, ties to the lower label.
    uint8_t lut[180];
    int hues[HP_VISION_MAX_PARTS];
    for (int k = 0; k < nparts; k++) {
        int rc = hue_of(colours[k], &hues[k]);
        if (rc != HP_VISION_OK) return rc;
    }
    for (int hue = 0; hue < 180; hue++) {
        int best = -1, best_d = INT_MAX;
        for (int k = 0; k < nparts; k++) {
            int d = std::abs(hue - hues[k]);
            d = std::min(d, 180 - d);
            if (d < best_d) best = k, best_d = d;
        }
        lut[hue] = best_d <= o.max_hue_distance ? (uint8_t)(best + 1) : 0;
    }

    cv::Mat rgb = wrap(img);
    if (o.white_balance) rgb = white_balance(rgb, o.min_saturation, o.min_value);

    // Pixel classification. Hue and saturation do not change when a colour is scaled, so this
    // survives shading; the value floor drops dark pixels whose hue is mostly noise.
    cv::Mat hsv;
    cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
    cv::Mat raw(h, w, CV_8U);
    const uint8_t smin = (uint8_t)o.min_saturation, vmin = (uint8_t)o.min_value;
    for (int y = 0; y < h; y++) {
        const uint8_t *p = hsv.ptr<uint8_t>(y);
        uint8_t *q = raw.ptr<uint8_t>(y);
        for (int x = 0; x < w; x++, p += 3)
            q[x] = (p[1] >= smin && p[2] >= vmin && p[0] < 180) ? lut[p[0]] : 0;
    }

    // Chroma (max - min) of a blend of a glove colour with grey is proportional to the glove's
    // share, whatever the grey's brightness, so comparing a pixel's chroma with the part's
    // nearby maximum puts the edge at the blend ratio; blur, JPEG's subsampled chroma and the
    // saturation floor alone would make every part grow by a pixel or two into the background.
    cv::Mat chroma;
    if (o.edge_ratio > 0) {
        chroma.create(h, w, CV_8U);
        for (int y = 0; y < h; y++) {
            const uint8_t *p = rgb.ptr<uint8_t>(y);
            uint8_t *q = chroma.ptr<uint8_t>(y);
            for (int x = 0; x < w; x++, p += 3)
                q[x] = (uint8_t)(std::max({p[0], p[1], p[2]}) - std::min({p[0], p[1], p[2]}));
        }
    }
    cv::Mat edge_k = disc(kEdgeRadius);

    // Per-part opening (speckles, JPEG ringing at colour edges) then closing (pinholes). Opened
    // masks are disjoint; a closing may reach into a neighbour, so it only fills background.
    cv::Mat result = cv::Mat::zeros(h, w, CV_8U);
    std::vector<cv::Mat> opened(nparts);
    cv::Mat open_k = disc(o.open_radius), close_k = disc(o.close_radius);
    for (int k = 0; k < nparts; k++) {
        cv::Mat mask = raw == (k + 1);
        if (cv::countNonZero(mask) == 0) continue;
        if (o.edge_ratio > 0) {
            cv::Mat part = cv::Mat::zeros(h, w, CV_8U), ref, floor_;
            chroma.copyTo(part, mask);
            cv::dilate(part, ref, edge_k);
            ref.convertTo(floor_, CV_8U, o.edge_ratio / 100.0);
            mask &= chroma >= floor_;
        }
        if (o.open_radius > 0) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, open_k);
        result.setTo(k + 1, mask);
        opened[k] = mask;
    }
    if (o.close_radius > 0) {
        cv::Mat free_px = result == 0;
        for (int k = 0; k < nparts; k++) {
            if (opened[k].empty()) continue;
            cv::Mat closed;
            cv::morphologyEx(opened[k], closed, cv::MORPH_CLOSE, close_k);
            closed &= free_px;
            result.setTo(k + 1, closed);
            free_px &= ~closed;
        }
    }

    // The hand is the largest component of the union of all parts, measured in undilated
    // pixels; the dilation only decides what belongs together.
    cv::Mat joined = result > 0;
    if (o.bridge_radius > 0) cv::dilate(joined, joined, disc(o.bridge_radius));
    cv::Mat cc, stats, centroids;
    int ncc = cv::connectedComponentsWithStats(joined, cc, stats, centroids, 8, CV_32S);
    std::vector<uint64_t> sizes((size_t)std::max(ncc, 1), 0);
    for (int y = 0; y < h; y++) {
        const uint8_t *r = result.ptr<uint8_t>(y);
        const int32_t *c = cc.ptr<int32_t>(y);
        for (int x = 0; x < w; x++)
            if (r[x]) sizes[(size_t)c[x]]++;
    }
    int best = 0;
    for (int i = 1; i < ncc; i++)
        if (sizes[(size_t)i] > sizes[(size_t)best] || best == 0) best = i;

    auto *seg =
        static_cast<hp_vision_segmentation *>(std::calloc(1, sizeof(hp_vision_segmentation)));
    if (!seg) return HP_VISION_ERR_NOMEM;
    seg->labels = static_cast<uint8_t *>(std::calloc((size_t)h, (size_t)w));
    if (!seg->labels) {
        std::free(seg);
        return HP_VISION_ERR_NOMEM;
    }
    seg->width = w;
    seg->height = h;
    seg->nparts = nparts;
    uint64_t need = std::max<uint64_t>(1, (uint64_t)o.min_hand_pixels);
    if (best > 0 && sizes[(size_t)best] >= need) {
        int x0 = w, y0 = h, x1 = -1, y1 = -1;
        for (int y = 0; y < h; y++) {
            const uint8_t *r = result.ptr<uint8_t>(y);
            const int32_t *c = cc.ptr<int32_t>(y);
            uint8_t *l = seg->labels + (size_t)y * (size_t)w;
            for (int x = 0; x < w; x++) {
                if (!r[x] || c[x] != best) continue;
                l[x] = r[x];
                seg->counts[r[x]]++;
                x0 = std::min(x0, x), x1 = std::max(x1, x);
                y0 = std::min(y0, y), y1 = std::max(y1, y);
            }
        }
        seg->found = 1;
        seg->hand_pixels = sizes[(size_t)best];
        seg->bbox_x = x0;
        seg->bbox_y = y0;
        seg->bbox_w = x1 - x0 + 1;
        seg->bbox_h = y1 - y0 + 1;
    }
    *out = seg;
    return HP_VISION_OK;
}

} // namespace

extern "C" {

const char *hp_vision_strerror(int status) {
    switch (status) {
    case HP_VISION_OK:
        return "success";
    case HP_VISION_ERR_INVALID:
        return "invalid argument";
    case HP_VISION_ERR_UNSUPPORTED:
        return "unsupported image format (PNG, or an 8-bit baseline or progressive JPEG, expected)";
    case HP_VISION_ERR_TOO_LARGE:
        return "image too large";
    case HP_VISION_ERR_CORRUPT:
        return "corrupt or truncated image";
    case HP_VISION_ERR_NOMEM:
        return "out of memory";
    case HP_VISION_ERR_INTERNAL:
        return "internal image processing error";
    default:
        return "unknown error";
    }
}

void hp_vision_init(void) {
    guarded(HP_VISION_ERR_INTERNAL, []() -> int { return HP_VISION_OK; });
}

int hp_vision_image_new(int width, int height, hp_vision_image **out) {
    if (!out || width < 1 || height < 1 || width > HP_VISION_MAX_DIM || height > HP_VISION_MAX_DIM)
        return HP_VISION_ERR_INVALID;
    hp_vision_image *img = image_alloc(width, height);
    if (!img) return HP_VISION_ERR_NOMEM;
    *out = img;
    return HP_VISION_OK;
}

void hp_vision_image_free(hp_vision_image *img) {
    if (!img) return;
    std::free(img->data);
    std::free(img);
}

double hp_vision_jpeg_passes(const void *bytes, size_t n) {
    const auto *b = static_cast<const uint8_t *>(bytes);
    int fmt;
    uint32_t w = 0, h = 0;
    size_t sof_end = 0;
    jpeg_frame fr;
    if (probe(b, n, &fmt, &w, &h, &sof_end, &fr) != HP_VISION_OK || fmt != HP_VISION_FORMAT_JPEG)
        return -1;
    return (double)count_jpeg_scan_blocks(b, n, sof_end, &fr, LONG_MAX - 16) / fr.total;
}

int hp_vision_jpeg_max_passes(int width, int height) {
    uint64_t px = width > 0 && height > 0 ? (uint64_t)width * (uint64_t)height : 1;
    uint64_t by_size = kMaxPassPixels / px;
    return by_size >= kMaxJpegPasses   ? kMaxJpegPasses
           : by_size <= kMinJpegPasses ? kMinJpegPasses
                                       : (int)by_size;
}

int hp_vision_probe(const void *bytes, size_t n, int *format, int *width, int *height) {
    int fmt;
    uint32_t w = 0, h = 0;
    size_t sof_end = 0;
    int rc = probe(static_cast<const uint8_t *>(bytes), n, &fmt, &w, &h, &sof_end, nullptr);
    if (format) *format = fmt;
    if (width) *width = rc == HP_VISION_OK ? (int)w : 0;
    if (height) *height = rc == HP_VISION_OK ? (int)h : 0;
    return rc;
}

int hp_vision_plan_decode(const void *bytes, size_t n, int min_side, hp_vision_decode_plan *plan) {
    if (!plan) return HP_VISION_ERR_INVALID;
    *plan = hp_vision_decode_plan();
    jpeg_frame fr;
    uint32_t w = 0, h = 0;
    size_t sof_end = 0;
    int rc = probe(static_cast<const uint8_t *>(bytes), n, &plan->format, &w, &h, &sof_end, &fr);
    if (rc != HP_VISION_OK) return rc;
    plan_scale(plan, w, h, min_side, fr.full_buffer);
    return HP_VISION_OK;
}

int hp_vision_decode(const void *bytes, size_t n, uint64_t max_pixels, hp_vision_image **out) {
    return hp_vision_decode_scaled(bytes, n, max_pixels, 0, out);
}

int hp_vision_decode_scaled(const void *bytes, size_t n, uint64_t max_pixels, int min_side,
                            hp_vision_image **out) {
    if (!out) return HP_VISION_ERR_INVALID;
    const auto *b = static_cast<const uint8_t *>(bytes);
    hp_vision_decode_plan plan = hp_vision_decode_plan();
    uint32_t w = 0, h = 0;
    size_t sof_end = 0;
    jpeg_frame fr;
    int rc = probe(b, n, &plan.format, &w, &h, &sof_end, &fr);
    if (rc != HP_VISION_OK) return rc;
    // Refused here, before libpng/libjpeg allocate anything for the claimed size.
    if ((uint64_t)w * h > max_pixels || w > HP_VISION_MAX_DIM || h > HP_VISION_MAX_DIM)
        return HP_VISION_ERR_TOO_LARGE;
    if (n > (size_t)INT_MAX) return HP_VISION_ERR_TOO_LARGE; // a Mat row length is an int
    if (plan.format == HP_VISION_FORMAT_JPEG) {
        long limit = (long)hp_vision_jpeg_max_passes((int)w, (int)h) * fr.total;
        if (count_jpeg_scan_blocks(b, n, sof_end, &fr, limit) > limit) return HP_VISION_ERR_CORRUPT;
    }
    plan_scale(&plan, w, h, min_side, fr.full_buffer);
    bool alpha = plan.format == HP_VISION_FORMAT_PNG && png_has_alpha(b, n);
    // A decoder failure is the input's fault, so OpenCV errors mean CORRUPT here.
    return guarded(HP_VISION_ERR_CORRUPT, [&]() -> int {
        cv::Mat buf(1, (int)n, CV_8U, const_cast<uint8_t *>(b));
        // IMREAD_COLOR would drop the alpha channel and show what lies under transparent pixels
        int flags = alpha ? cv::IMREAD_UNCHANGED : read_flags(plan.scale);
        cv::Mat m = cv::imdecode(buf, flags | cv::IMREAD_IGNORE_ORIENTATION);
        if (m.empty() || m.cols != plan.out_width || m.rows != plan.out_height)
            return HP_VISION_ERR_CORRUPT;
        if (alpha && (m = flatten_alpha(m)).empty()) return HP_VISION_ERR_INTERNAL;
        if (m.type() != CV_8UC3) return HP_VISION_ERR_INTERNAL;
        cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
        return copy_out(m, out);
    });
}

int hp_vision_encode_png(const hp_vision_image *img, void **out, size_t *out_len) {
    return guarded(HP_VISION_ERR_INTERNAL, [&]() -> int {
        // Level 3 is close to 9 in size for these flat synthetic images and several times faster.
        return encode(img, ".png", {cv::IMWRITE_PNG_COMPRESSION, 3}, out, out_len);
    });
}

int hp_vision_encode_jpeg(const hp_vision_image *img, int quality, void **out, size_t *out_len) {
    if (quality < 1 || quality > 100) return HP_VISION_ERR_INVALID;
    return guarded(HP_VISION_ERR_INTERNAL, [&]() -> int {
        return encode(img, ".jpg", {cv::IMWRITE_JPEG_QUALITY, quality}, out, out_len);
    });
}

int hp_vision_blur(hp_vision_image *img, double sigma) {
    if (!valid_image(img) || !(sigma > 0 && sigma <= 100)) return HP_VISION_ERR_INVALID;
    return guarded(HP_VISION_ERR_INTERNAL, [&]() -> int {
        cv::Mat m = wrap(img);
        cv::GaussianBlur(m, m, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
        return HP_VISION_OK;
    });
}

int hp_vision_add_noise(hp_vision_image *img, double sigma, uint64_t seed) {
    if (!valid_image(img) || !(sigma >= 0 && sigma <= 255)) return HP_VISION_ERR_INVALID;
    uint64_t state = seed;
    for (int y = 0; y < img->height; y++) {
        uint8_t *p = img->data + (size_t)y * img->stride;
        for (int x = 0; x < 3 * img->width; x++) {
            double v = std::floor(p[x] + sigma * gauss(&state) + 0.5);
            p[x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
        }
    }
    return HP_VISION_OK;
}

int hp_vision_resize(const hp_vision_image *img, int width, int height, hp_vision_image **out) {
    if (!valid_image(img) || !out || width < 1 || height < 1 || width > HP_VISION_MAX_DIM ||
        height > HP_VISION_MAX_DIM)
        return HP_VISION_ERR_INVALID;
    return guarded(HP_VISION_ERR_INTERNAL, [&]() -> int {
        bool shrink = width <= img->width && height <= img->height;
        cv::Mat dst;
        cv::resize(wrap(img), dst, cv::Size(width, height), 0, 0,
                   shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
        return copy_out(dst, out);
    });
}

void hp_vision_segment_options_default(hp_vision_segment_options *opt) {
    if (!opt) return;
    opt->white_balance = 1;
    opt->max_hue_distance = 14;
    opt->min_saturation = 100;
    opt->min_value = 45;
    opt->open_radius = 1;
    opt->close_radius = 2;
    opt->edge_ratio = 50;
    opt->bridge_radius = 3;
    opt->min_hand_pixels = 200;
}

int hp_vision_segment(const hp_vision_image *img, const hp_vision_rgb *colours, int nparts,
                      const hp_vision_segment_options *opt, hp_vision_segmentation **out) {
    hp_vision_segment_options o;
    if (opt) {
        o = *opt;
    } else {
        hp_vision_segment_options_default(&o);
    }
    if (!valid_image(img) || !colours || nparts < 1 || nparts > HP_VISION_MAX_PARTS || !out ||
        !valid_options(o))
        return HP_VISION_ERR_INVALID;
    return guarded(HP_VISION_ERR_INTERNAL,
                   [&]() -> int { return segment(img, colours, nparts, o, out); });
}

void hp_vision_segmentation_free(hp_vision_segmentation *seg) {
    if (!seg) return;
    std::free(seg->labels);
    std::free(seg);
}

} // extern "C"
