/*
 * feature.c - the normalised label grid (hp_feature.h): moments, the canonical frame, and
 * sampling at cell centres from exact polygons (scanlines) or from a label image.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hp_feature.h"
#include "hp_polyfill.h"

/* The tree build measures some 140 million distances: where the processor has AVX2 the same
 * loop runs four words to an instruction (chosen once, at load time, by an ifunc: glibc). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__GLIBC__)
#define HP_DISTANCE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define HP_DISTANCE_CLONES
#endif

#define HALF_WIDTH_RG 2.0 /* the grid spans [-2 rg, 2 rg]^2 */
#define MIN_SHARE 0.03
#define MIN_ARM 0.05

/* Each differing cell leaves a 1 in its nibble's low bit; the nibbles are summed in place, 15
 * words at a time (a nibble holds 15), then in byte and 16-bit lanes. No popcount: the baseline
 * x86-64 target has no instruction for it, and the library call it becomes had been a sixth of
 * a whole database build. */
HP_DISTANCE_CLONES uint32_t hp_feature_distance(const hp_feature *a, const hp_feature *b) {
    const uint64_t low = 0x1111111111111111ull, nib = 0x0F0F0F0F0F0F0F0Full;
    const uint64_t byte = 0x00FF00FF00FF00FFull;
    uint64_t bytes = 0; /* 8 lanes, each at most 5 * 30 */
    for (int w = 0; w < HP_FEATURE_WORDS; w += 15) {
        uint64_t acc = 0; /* 16 nibble lanes, each at most 15 */
        int end = w + 15 < HP_FEATURE_WORDS ? w + 15 : HP_FEATURE_WORDS;
        for (int k = w; k < end; k++) {
            uint64_t x = a->cells[k] ^ b->cells[k];
            x |= x >> 2; /* a nibble's bit 0 gathers its four bits in two steps */
            acc += (x | x >> 1) & low;
        }
        bytes += (acc & nib) + (acc >> 4 & nib);
    }
    uint64_t halves = (bytes & byte) + (bytes >> 8 & byte); /* 4 lanes, each at most 300 */
    return (uint32_t)((halves * 0x0001000100010001ull) >> 48);
}

double hp_feature_roll_deg(const hp_feature_frame *a, const hp_feature_frame *b) {
    double r = (a->angle - b->angle) * 180 / M_PI;
    r = fmod(r, 360);
    if (r <= -180) r += 360;
    if (r > 180) r -= 360;
    return r;
}

/* Third central moment of the labelled area along the unit direction (ux, uy). */
static double third_along(const hp_feature_moments *m, double A, double cx, double cy, double ux,
                          double uy, double sx, double sy) {
    double X3 = m->sxxx - 3 * cx * m->sxx + 3 * cx * cx * sx - cx * cx * cx * A;
    double Y3 = m->syyy - 3 * cy * m->syy + 3 * cy * cy * sy - cy * cy * cy * A;
    double X2Y = m->sxxy - 2 * cx * m->sxy - cy * m->sxx + cx * cx * sy + 2 * cx * cy * sx -
                 cx * cx * cy * A;
    double XY2 = m->sxyy - 2 * cy * m->sxy - cx * m->syy + cy * cy * sx + 2 * cx * cy * sy -
                 cx * cy * cy * A;
    return ux * ux * ux * X3 + 3 * ux * ux * uy * X2Y + 3 * ux * uy * uy * XY2 + uy * uy * uy * Y3;
}

int hp_feature_frame_of(const hp_feature_moments *m, int nlabels, hp_feature_frame *f) {
    double A = 0, sx = 0, sy = 0, af = 0, fx = 0, fy = 0;
    if (nlabels < 1 || nlabels > HP_FEATURE_MAX_LABELS) return -1;
    for (int l = 1; l <= nlabels; l++) {
        A += m->a[l], sx += m->sx[l], sy += m->sy[l];
        if (l >= 2) af += m->a[l], fx += m->sx[l], fy += m->sy[l];
    }
    if (!(A > 0)) return -1;
    double cx = sx / A, cy = sy / A;
    double mu20 = m->sxx / A - cx * cx, mu02 = m->syy / A - cy * cy, mu11 = m->sxy / A - cx * cy;
    double rg = sqrt(fmax(mu20 + mu02, 0));
    if (!(rg > 0)) return -1;
    f->cx = cx, f->cy = cy, f->rg = rg, f->area = A, f->by_fingers = 0, f->angle = M_PI / 2;
    double ap = m->a[1];
    if (ap >= MIN_SHARE * A && af >= MIN_SHARE * A) {
        double vx = fx / af - m->sx[1] / ap, vy = fy / af - m->sy[1] / ap;
        if (hypot(vx, vy) >= MIN_ARM * rg) {
            f->angle = atan2(vy, vx), f->by_fingers = 1;
            return 0;
        }
    }
    double diff = mu20 - mu02;
    if (hypot(diff, 2 * mu11) <= 1e-9 * rg * rg) return 0; /* round: keep the source's up */
    double t = 0.5 * atan2(2 * mu11, diff), ux = cos(t), uy = sin(t);
    if (third_along(m, A, cx, cy, ux, uy, sx, sy) < 0) t += M_PI;
    f->angle = t;
    return 0;
}

/* ---- moments by Green's theorem over the edges of a path ---- */

/* The raw sums of a path of n points (closed: back from the last to the first as well), divided
 * once by the caller (ten divisions an edge were most of the feature's cost): t = twice the area,
 * 6 x and 6 y first moments, and, when `second`, 12 xx, 12 yy and 24 xy second moments. */
static void path_terms(const double *xy, uint32_t n, int closed, double scale, double ox, double oy,
                       int second, double t[6]) {
    double a = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    uint32_t from = closed ? n - 1 : 0;
    double x0 = xy[2 * from] * scale - ox, y0 = xy[2 * from + 1] * scale - oy;
    for (uint32_t i = !closed; i < n; i++) {
        double x1 = xy[2 * i] * scale - ox, y1 = xy[2 * i + 1] * scale - oy;
        double c = x0 * y1 - x1 * y0;
        a += c;
        sx += (x0 + x1) * c;
        sy += (y0 + y1) * c;
        if (second) {
            sxx += (x0 * x0 + x0 * x1 + x1 * x1) * c;
            syy += (y0 * y0 + y0 * y1 + y1 * y1) * c;
            sxy += (x0 * y1 + 2 * x0 * y0 + 2 * x1 * y1 + x1 * y0) * c;
        }
        x0 = x1, y0 = y1;
    }
    t[0] = a, t[1] = sx, t[2] = sy, t[3] = sxx, t[4] = syy, t[5] = sxy;
}

/* The same for the third moments: 20 xxx, 20 yyy, 60 xxy, 60 xyy. */
static void path_third_terms(const double *xy, uint32_t n, int closed, double scale, double ox,
                             double oy, double t[4]) {
    double sxxx = 0, syyy = 0, sxxy = 0, sxyy = 0;
    uint32_t from = closed ? n - 1 : 0;
    double x0 = xy[2 * from] * scale - ox, y0 = xy[2 * from + 1] * scale - oy;
    for (uint32_t i = !closed; i < n; i++) {
        double x1 = xy[2 * i] * scale - ox, y1 = xy[2 * i + 1] * scale - oy;
        double c = x0 * y1 - x1 * y0;
        sxxx += (x0 + x1) * (x0 * x0 + x1 * x1) * c;
        syyy += (y0 + y1) * (y0 * y0 + y1 * y1) * c;
        sxxy += (x0 * x0 * (3 * y0 + y1) + 2 * x0 * x1 * (y0 + y1) + x1 * x1 * (y0 + 3 * y1)) * c;
        sxyy += (y0 * y0 * (3 * x0 + x1) + 2 * y0 * y1 * (x0 + x1) + y1 * y1 * (x0 + 3 * x1)) * c;
        x0 = x1, y0 = y1;
    }
    t[0] = sxxx, t[1] = syyy, t[2] = sxxy, t[3] = sxyy;
}

/* ---- moments of polygons (each ring a closed path) ---- */

static void ring_moments(const double *xy, uint32_t n, double scale, double ox, double oy, int l,
                         hp_feature_moments *m) {
    double t[6];
    if (!n) return;
    path_terms(xy, n, 1, scale, ox, oy, 1, t);
    m->a[l] += t[0] / 2;
    m->sx[l] += t[1] / 6;
    m->sy[l] += t[2] / 6;
    m->sxx += t[3] / 12;
    m->syy += t[4] / 12;
    m->sxy += t[5] / 24;
}

/* Third moments of one ring: only a frame without the palm-to-fingers direction reads them. */
static void ring_third_moments(const double *xy, uint32_t n, double scale, double ox, double oy,
                               hp_feature_moments *m) {
    double t[4];
    if (!n) return;
    path_third_terms(xy, n, 1, scale, ox, oy, t);
    m->sxxx += t[0] / 20;
    m->syyy += t[1] / 20;
    m->sxxy += t[2] / 60;
    m->sxyy += t[3] / 60;
}

/* Every ring's moments (third too when `third`); -1 if a polygon's label is out of range. */
static int result_moments(const hp_result *res, double scale, double ox, double oy, int third,
                          hp_feature_moments *m, int *nlabels) {
    for (uint32_t i = 0; i < res->npolygons; i++) {
        const hp_polygon *p = &res->polygons[i];
        int l = p->surface + 1;
        if (l < 1 || l > HP_FEATURE_MAX_LABELS) return -1;
        if (l > *nlabels) *nlabels = l;
        for (uint32_t r = 0; r < p->ring_count; r++) {
            const hp_ring *ring = &res->rings[p->ring_first + r];
            const double *xy = res->xy + 2 * (size_t)ring->first;
            if (third)
                ring_third_moments(xy, ring->count, scale, ox, oy, m);
            else
                ring_moments(xy, ring->count, scale, ox, oy, l, m);
        }
    }
    return 0;
}

/* ---- moments of the visible boundary (HP_RENDER_BOUNDARY) ---- */

/* One boundary edge, an open path: a region's moments are the sum over the edges that bound it,
 * each taken in the direction that keeps the region on its left. So an edge adds to the surface
 * on its left and subtracts from the one on its right; the whole labelled area's moments see
 * only edges with background on one side (whole: +1 area on the left only, -1 on the right). */
static void edge_moments(const double *xy, uint32_t n, double scale, double ox, double oy, int left,
                         int right, int whole, hp_feature_moments *m) {
    double t[6];
    path_terms(xy, n, 0, scale, ox, oy, whole != 0, t);
    double a = t[0] / 2, sx = t[1] / 6, sy = t[2] / 6;
    if (left) m->a[left] += a, m->sx[left] += sx, m->sy[left] += sy;
    if (right) m->a[right] -= a, m->sx[right] -= sx, m->sy[right] -= sy;
    if (whole)
        m->sxx += whole * t[3] / 12, m->syy += whole * t[4] / 12, m->sxy += whole * t[5] / 24;
}

static void edge_third_moments(const double *xy, uint32_t n, double scale, double ox, double oy,
                               int whole, hp_feature_moments *m) {
    double t[4];
    path_third_terms(xy, n, 0, scale, ox, oy, t);
    m->sxxx += whole * t[0] / 20;
    m->syyy += whole * t[1] / 20;
    m->sxxy += whole * t[2] / 60;
    m->sxyy += whole * t[3] / 60;
}

/* Every boundary edge's moments (third only when `third`); -1 if a label is out of range. */
static int boundary_moments(const hp_result *res, double scale, double ox, double oy, int third,
                            hp_feature_moments *m, int *nlabels) {
    for (uint32_t i = 0; i < res->nbedges; i++) {
        const hp_bedge *e = &res->bedges[i];
        if (e->left < HP_NONE || e->left >= HP_FEATURE_MAX_LABELS || e->right < HP_NONE ||
            e->right >= HP_FEATURE_MAX_LABELS || e->count < 2 ||
            (size_t)e->first + e->count > res->nbpoints)
            return -1;
        int l = e->left + 1, r = e->right + 1; /* HP_NONE is 0, no label */
        if (l > *nlabels) *nlabels = l;
        if (r > *nlabels) *nlabels = r;
        int whole = !r - !l; /* +1: area on the left only, -1: on the right only */
        const double *xy = res->bxy + 2 * (size_t)e->first;
        if (!third)
            edge_moments(xy, e->count, scale, ox, oy, l, r, whole, m);
        else if (whole)
            edge_third_moments(xy, e->count, scale, ox, oy, whole, m);
    }
    return 0;
}

/* The low nibbles of 8 bytes, byte i's at bits 4i: pairs, then quads, then halves gathered. */
static uint64_t nibbles8(const uint8_t *b) {
    uint64_t x;
    memcpy(&x, b, sizeof x); /* byte i at bits 8i */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    x = __builtin_bswap64(x);
#endif
    x &= 0x0F0F0F0F0F0F0F0Full;
    x = (x | x >> 4) & 0x00FF00FF00FF00FFull;
    x = (x | x >> 8) & 0x0000FFFF0000FFFFull;
    return (x | x >> 16) & 0xFFFFFFFFull;
}

/* Packs a SIDE x SIDE label grid: cell k's label in nibble k & 15 of word k >> 4. */
static void pack(const uint8_t *grid, hp_feature *out) {
    for (int w = 0; w < HP_FEATURE_WORDS; w++)
        out->cells[w] = nibbles8(grid + 16 * w) | nibbles8(grid + 16 * w + 8) << 32;
}

/* The placement on the source of a side x side grid for a frame. */
static void map_of(const hp_feature_frame *f, int side, hp_polyfill_map *m) {
    m->cx = f->cx, m->cy = f->cy, m->angle = f->angle - M_PI / 2;
    m->k = side / (2 * HALF_WIDTH_RG * f->rg);
}

int hp_feature_sample_result(const hp_result *res, double scale, const hp_feature_frame *f,
                             int side, uint8_t *grid) {
    hp_polyfill_map map;
    if (!res || !f || !grid || side < 1) return -1;
    map_of(f, side, &map);
    memset(grid, 0, (size_t)side * (size_t)side);
    return res->boundary ? hp_polyfill_boundary(res, scale, &map, grid, side, side)
                         : hp_polyfill_result(res, scale, &map, grid, side, side);
}

int hp_feature_sample_labels(const uint8_t *labels, int width, int height,
                             const hp_feature_frame *f, int side, uint8_t *grid) {
    hp_polyfill_map map;
    if (!labels || !f || !grid || side < 1 || width < 1 || height < 1) return -1;
    map_of(f, side, &map);
    double c = cos(map.angle), sn = sin(map.angle), inv = 1 / map.k;
    for (int j = 0; j < side; j++)
        for (int i = 0; i < side; i++) {
            double u = (i + 0.5 - side / 2.0) * inv, v = (side / 2.0 - (j + 0.5)) * inv;
            double x = f->cx + c * u - sn * v, y = f->cy + sn * u + c * v;
            double col = floor(x), row = floor(height - y);
            uint8_t l = 0;
            if (col >= 0 && row >= 0 && col < width && row < height)
                l = labels[(size_t)row * (size_t)width + (size_t)col];
            grid[(size_t)j * (size_t)side + (size_t)i] = l;
        }
    return 0;
}

uint32_t hp_feature_grid_distance(const uint8_t *a, const uint8_t *b, int side) {
    uint32_t d = 0;
    for (size_t i = 0; i < (size_t)side * (size_t)side; i++) d += a[i] != b[i];
    return d;
}

int hp_feature_from_result(const hp_result *res, double scale, hp_feature *out,
                           hp_feature_frame *frame) {
    hp_feature_moments m;
    hp_feature_frame f;
    int nlabels = 1;
    if (!res || !out || !(scale > 0)) return -1;
    memset(&m, 0, sizeof m);
    /* a reference point near the shape keeps the third moments well conditioned */
    const double *xy0 = res->boundary ? res->bxy : res->xy;
    uint32_t np = res->boundary ? res->nbpoints : res->npoints;
    double ox = np ? xy0[0] * scale : 0, oy = np ? xy0[1] * scale : 0;
    int (*moments)(const hp_result *, double, double, double, int, hp_feature_moments *, int *) =
        res->boundary ? boundary_moments : result_moments;
    if (moments(res, scale, ox, oy, 0, &m, &nlabels)) return -1;
    if (hp_feature_frame_of(&m, nlabels, &f)) return -1;
    if (!f.by_fingers) { /* the principal axis: its sign needs the third moments */
        moments(res, scale, ox, oy, 1, &m, &nlabels);
        if (hp_feature_frame_of(&m, nlabels, &f)) return -1;
    }
    f.cx += ox, f.cy += oy;
    uint8_t grid[HP_FEATURE_CELLS];
    if (hp_feature_sample_result(res, scale, &f, HP_FEATURE_SIDE, grid)) return -1;
    pack(grid, out);
    if (frame) *frame = f;
    return 0;
}

int hp_feature_from_labels(const uint8_t *labels, int width, int height, int nlabels,
                           hp_feature *out, hp_feature_frame *frame) {
    hp_feature_moments m;
    hp_feature_frame f;
    if (!labels || !out || width < 1 || height < 1 || nlabels < 1 ||
        nlabels > HP_FEATURE_MAX_LABELS)
        return -1;
    memset(&m, 0, sizeof m);
    double ox = width / 2.0, oy = height / 2.0;
    for (int row = 0; row < height; row++) {
        const uint8_t *lr = labels + (size_t)row * (size_t)width;
        double y = height - row - 0.5 - oy;
        for (int x = 0; x < width; x++) {
            int l = lr[x];
            if (!l) continue;
            if (l > nlabels) return -1;
            double px = x + 0.5 - ox;
            m.a[l] += 1, m.sx[l] += px, m.sy[l] += y;
            m.sxx += px * px, m.syy += y * y, m.sxy += px * y;
            m.sxxx += px * px * px, m.syyy += y * y * y;
            m.sxxy += px * px * y, m.sxyy += px * y * y;
        }
    }
    if (hp_feature_frame_of(&m, nlabels, &f)) return -1;
    f.cx += ox, f.cy += oy;
    uint8_t grid[HP_FEATURE_CELLS];
    hp_feature_sample_labels(labels, width, height, &f, HP_FEATURE_SIDE, grid);
    pack(grid, out);
    if (frame) *frame = f;
    return 0;
}
