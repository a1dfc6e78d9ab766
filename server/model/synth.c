/*
 * synth.c - synthetic glove photographs with their ground truth (see hp_synth.h): random and
 * given poses, the camera, shading, the cluttered background and the label buffer.
 */
#include "hp_synth.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_aabb.h"
#include "hp_collide.h"
#include "hp_vec3.h"

#define DEG (M_PI / 180)

/* ---- the generator: splitmix64, the same bits everywhere ---- */

typedef struct rng {
    uint64_t s;
} rng;

static uint64_t rng_next(rng *g) {
    uint64_t z = (g->s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1) from the top 53 bits. */
static double rng_unit(rng *g) {
    return (double)(rng_next(g) >> 11) * 0x1.0p-53;
}

/* Uniform integer in [0, n), n >= 1, without modulo bias. */
static int rng_below(rng *g, int n) {
    uint64_t lim = UINT64_MAX - UINT64_MAX % (uint64_t)n, x;
    do x = rng_next(g);
    while (x >= lim);
    return (int)(x % (uint64_t)n);
}

static double rng_range(rng *g, double lo, double hi) {
    return lo + (hi - lo) * rng_unit(g);
}

/* Independent streams for the pose and for each part of the picture. */
static rng rng_stream(uint64_t seed, uint64_t stream) {
    rng g = {seed ^ (stream * 0xd1b54a32d192ed03ull)};
    rng_next(&g);
    return g;
}

static int fail(char *err, size_t errlen, int code, const char *msg) {
    if (err && errlen) snprintf(err, errlen, "synth: %s", msg);
    return code;
}

/* ---- views ---- */

static hp_view views[HP_VIEWS_COUNT];
static int views_ok;
static pthread_once_t views_once = PTHREAD_ONCE_INIT;

static void views_init(void) {
    views_ok = hp_views_generate(HP_VIEWS_COUNT, views, NULL) == 0;
}

const hp_view *hp_synth_views(void) {
    pthread_once(&views_once, views_init);
    return views_ok ? views : NULL;
}

static double dot3(const double a[3], const double b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Up vector and rotation of a direction, exactly as hp_views builds a view's. */
static void frame_of(const double d[3], double up[3], double rot[9]) {
    double ref[3] = {0, 1, 0};
    if (fabs(d[1]) > 0.99) ref[1] = 0, ref[2] = 1;
    double k = dot3(ref, d);
    for (int i = 0; i < 3; i++) up[i] = ref[i] - k * d[i];
    hp_vec3_unit(up);
    double x[3];
    hp_vec3_cross(x, up, d);
    hp_vec3_unit(x);
    memcpy(rot, x, sizeof x);
    memcpy(rot + 3, up, 3 * sizeof *up);
    memcpy(rot + 6, d, 3 * sizeof *d);
}

double hp_synth_roll_in_view(const hp_synth_truth *t, const double dir[3], const double up[3]) {
    double x[3];
    hp_vec3_cross(x, up, dir); /* the view's image x axis, as frame_of builds it */
    hp_vec3_unit(x);
    /* How far the truth's unrolled image axes lie turned in that view's image, counter-clockwise:
     * the mean of the x axis's turn and the y axis's (projected between planes up to 11 degrees
     * apart they turn by slightly different amounts), which is the rotation that fits both. */
    double ax = atan2(dot3(up, t->rot), dot3(x, t->rot));
    double ay = atan2(-dot3(x, t->rot + 3), dot3(up, t->rot + 3));
    double phi = atan2(sin(ax) + sin(ay), cos(ax) + cos(ay)) / DEG;
    double r = fmod(t->roll_deg - phi, 360);
    if (r < 0) r += 360;
    return r < 360 ? r + 0.0 : 0; /* a tiny negative wraps to 360 in doubles */
}

/* Nearest view by angle, and per finger the setting nearest in joint angles (lowest on ties). */
static void fill_nearest(const hp_view *vs, hp_synth_truth *t) {
    double best = -2;
    for (int v = 0; v < HP_VIEWS_COUNT; v++) {
        double c = dot3(vs[v].dir, t->dir);
        if (c > best) best = c, t->nearest_view = v;
    }
    t->view_angle_deg = acos(fmin(1, fmax(-1, best))) / DEG;
    t->nearest[0] = 0;
    for (int p = 1; p < HP_NPARTS; p++) {
        double bd = INFINITY;
        for (int s = 0; s < hp_hand_nsettings(p); s++) {
            const hp_hand_setting *st = hp_hand_setting_get(p, s);
            double d = 0;
            for (int j = 0; j < st->njoints; j++) {
                double e = st->joints[j].deg - t->joints[p][j];
                d += e * e;
            }
            if (d < bd) bd = d, t->nearest[p] = s;
        }
    }
}

/* ---- meshes and contact ---- */

typedef struct hand {
    hp_part_mesh pm[HP_NPARTS];
    hp_aabb tree[HP_NPARTS];
} hand;

static void hand_free(hand *h) {
    for (int p = 0; p < HP_NPARTS; p++) {
        hp_part_mesh_free(&h->pm[p]);
        hp_aabb_free(&h->tree[p]);
    }
}

/* Builds part p of the truth's hand (and its box tree when `trees`). */
static int hand_part(hand *h, const hp_synth_truth *t, int p, int trees, char *err, size_t errlen) {
    hp_part_mesh_free(&h->pm[p]);
    hp_aabb_free(&h->tree[p]);
    int rc = p == HP_PART_PALM
                 ? hp_hand_part_mesh(p, 0, NULL, &h->pm[p], err, errlen)
                 : hp_hand_part_mesh_joints(p, t->joints[p], NULL, &h->pm[p], err, errlen);
    if (!rc && trees) rc = hp_aabb_build(&h->tree[p], &h->pm[p].mesh, err, errlen);
    return rc;
}

/*
 * 1 if some two parts come within the collision table's clearance, naming them in why ("index-
 * middle, thumb-palm"); 0 if none do.
 */
static int hand_contact(const hand *h, char *why, size_t whylen) {
    int found = 0;
    size_t used = 0;
    if (why && whylen) why[0] = 0;
    for (int a = 1; a < HP_NPARTS; a++)
        for (int b = 0; b < HP_NPARTS; b++) {
            if (b == a || (b > 0 && b < a)) continue;
            if (!hp_collide_meshes(&h->pm[a].mesh, &h->tree[a], &h->pm[b].mesh, &h->tree[b],
                                   HP_COLLIDE_CLEARANCE_MM, NULL, NULL))
                continue;
            if (why && used < whylen) {
                int w = snprintf(why + used, whylen - used, "%s%s-%s", found ? ", " : "",
                                 hp_hand_part_name(a), hp_hand_part_name(b));
                if (w > 0) used += (size_t)w;
            }
            found = 1;
        }
    return found;
}

static void draw_fingers(rng *g, hp_synth_truth *t) {
    for (int p = 1; p < HP_NPARTS; p++) {
        int n = hp_hand_nsettings(p);
        const hp_hand_setting *a = hp_hand_setting_get(p, rng_below(g, n));
        const hp_hand_setting *b = hp_hand_setting_get(p, rng_below(g, n));
        double s = rng_unit(g);
        for (int j = 0; j < a->njoints; j++)
            t->joints[p][j] = a->joints[j].deg + s * (b->joints[j].deg - a->joints[j].deg);
    }
}

int hp_synth_random(uint64_t seed, hp_synth_truth *truth, char *err, size_t errlen) {
    if (!truth) return fail(err, errlen, -1, "no output");
    memset(truth, 0, sizeof *truth);
    const hp_view *vs = hp_synth_views();
    if (!vs) return fail(err, errlen, -2, "out of memory (views)");
    hp_synth_truth t = {0};
    t.seed = seed;
    t.random = 1;
    t.pose_view = -1;
    rng g = rng_stream(seed, 1);
    double z = 2 * rng_unit(&g) - 1, phi = 2 * M_PI * rng_unit(&g), r = sqrt(fmax(0, 1 - z * z));
    t.dir[0] = r * cos(phi);
    t.dir[1] = r * sin(phi);
    t.dir[2] = z;
    hp_vec3_unit(t.dir);
    frame_of(t.dir, t.up, t.rot);
    t.roll_deg = 360 * rng_unit(&g);
    t.fill = rng_range(&g, 0.5, 0.8);
    t.offset[0] = rng_range(&g, -1, 1);
    t.offset[1] = rng_range(&g, -1, 1);
    hand h;
    memset(&h, 0, sizeof h);
    int rc = hand_part(&h, &t, HP_PART_PALM, 1, err, errlen);
    rng fg = rng_stream(seed, 2);
    int clear = 0;
    while (!rc && !clear && t.attempts < HP_SYNTH_MAX_ATTEMPTS) {
        t.attempts++;
        draw_fingers(&fg, &t);
        for (int p = 1; p < HP_NPARTS && !rc; p++) rc = hand_part(&h, &t, p, 1, err, errlen);
        if (!rc) clear = !hand_contact(&h, NULL, 0);
    }
    hand_free(&h);
    if (rc) return rc;
    if (!clear) return fail(err, errlen, -1, "no pose without contact found");
    fill_nearest(vs, &t);
    *truth = t;
    return 0;
}

int hp_synth_from_pose(const hp_pose *pose, uint64_t seed, hp_synth_truth *truth, char *err,
                       size_t errlen) {
    if (!truth) return fail(err, errlen, -1, "no output");
    memset(truth, 0, sizeof *truth);
    if (!pose) return fail(err, errlen, -1, "no pose");
    if (pose->view < 0 || pose->view >= HP_VIEWS_COUNT)
        return fail(err, errlen, -1, "pose: view must be an integer in [0, 129]");
    if (!isfinite(pose->roll_deg) || fabs(pose->roll_deg) > 360)
        return fail(err, errlen, -1, "pose: roll must be a number of degrees in [-360, 360]");
    const hp_view *vs = hp_synth_views();
    if (!vs) return fail(err, errlen, -2, "out of memory (views)");
    hp_synth_truth t = {0};
    t.seed = seed;
    t.pose_view = pose->view;
    memcpy(t.dir, vs[pose->view].dir, sizeof t.dir);
    memcpy(t.up, vs[pose->view].up, sizeof t.up);
    memcpy(t.rot, vs[pose->view].rot, sizeof t.rot);
    t.roll_deg = pose->roll_deg;
    t.fill = 0.65;
    t.attempts = 1;
    for (int p = 1; p < HP_NPARTS; p++) {
        const hp_hand_setting *st = hp_hand_setting_get(p, pose->setting[p]);
        if (!st) {
            if (err)
                snprintf(err, errlen, "synth: pose: %s must be an integer in [0, %d]",
                         hp_hand_part_name(p), hp_hand_nsettings(p) - 1);
            return -1;
        }
        for (int j = 0; j < st->njoints; j++) t.joints[p][j] = st->joints[j].deg;
    }
    hand h;
    memset(&h, 0, sizeof h);
    int rc = 0;
    for (int p = 0; p < HP_NPARTS && !rc; p++) rc = hand_part(&h, &t, p, 1, err, errlen);
    char why[160];
    if (!rc && hand_contact(&h, why, sizeof why)) {
        if (err)
            snprintf(err, errlen, "impossible finger combination, these fingers collide: %s", why);
        rc = -1;
    }
    hand_free(&h);
    if (rc) return rc;
    fill_nearest(vs, &t);
    t.nearest_view = pose->view; /* itself, also where two views are equally near */
    t.view_angle_deg = 0;
    for (int p = 1; p < HP_NPARTS; p++) t.nearest[p] = pose->setting[p];
    *truth = t;
    return 0;
}

/* ---- options ---- */

void hp_synth_options_default(hp_synth_options *opt) {
    memset(opt, 0, sizeof *opt);
    opt->width = opt->height = HP_SYNTH_DEFAULT_SIZE;
    opt->clutter = 1;
    opt->distance_mm = HP_SYNTH_DEFAULT_DISTANCE_MM;
}

int hp_synth_options_check(const hp_synth_options *o, char *err, size_t errlen) {
    if (!o) return fail(err, errlen, -1, "no options");
    if (o->width < HP_SYNTH_MIN_SIZE || o->width > HP_SYNTH_MAX_SIZE ||
        o->height < HP_SYNTH_MIN_SIZE || o->height > HP_SYNTH_MAX_SIZE) {
        if (err)
            snprintf(err, errlen, "synth: size must be an integer in [%d, %d] pixels",
                     HP_SYNTH_MIN_SIZE, HP_SYNTH_MAX_SIZE);
        return -1;
    }
    if (!o->orthographic && !(o->distance_mm >= 200 && o->distance_mm <= 100000))
        return fail(err, errlen, -1, "camera distance must be in [200, 100000] mm");
    if (!(o->blur_sigma >= 0 && o->blur_sigma <= 100))
        return fail(err, errlen, -1, "blur sigma must be in [0, 100] pixels (0 = none)");
    if (!(o->noise_sigma >= 0 && o->noise_sigma <= 255))
        return fail(err, errlen, -1, "noise sigma must be in [0, 255] (0 = none)");
    if (o->jpeg_quality < 0 || o->jpeg_quality > 100)
        return fail(err, errlen, -1, "JPEG quality must be an integer in [1, 100] (0 = none)");
    return 0;
}

/* ---- the camera ---- */

/* Hand frame -> rolled view space. */
static void to_view(const hp_synth_truth *t, const double *p, double out[3]) {
    double v[3];
    for (int i = 0; i < 3; i++)
        v[i] = t->rot[3 * i] * p[0] + t->rot[3 * i + 1] * p[1] + t->rot[3 * i + 2] * p[2];
    double a = t->roll_deg * DEG, c = cos(a), s = sin(a);
    out[0] = c * v[0] - s * v[1];
    out[1] = s * v[0] + c * v[1];
    out[2] = v[2];
}

/* The point's position in the target plane (mm) and its depth key (larger is nearer). */
static void project(const hp_synth_image_info *im, const double q[3], double *x, double *y,
                    double *key) {
    double k = 1;
    *key = q[2];
    if (!im->orthographic) {
        double d = im->distance_mm - (q[2] - im->target[2]);
        k = im->distance_mm / d;
        *key = -1 / d;
    }
    *x = im->target[0] + (q[0] - im->target[0]) * k;
    *y = im->target[1] + (q[1] - im->target[1]) * k;
}

/* Places the camera: target at the hand's box centre, scale and centre from fill and offset. */
static int place_camera(const hp_synth_truth *t, const hp_synth_options *o, double *const vq[],
                        const uint32_t nv[], hp_synth_image_info *im) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int p = 0; p < HP_NPARTS; p++)
        for (uint32_t i = 0; i < nv[p]; i++)
            for (int d = 0; d < 3; d++) {
                lo[d] = fmin(lo[d], vq[p][3 * i + d]);
                hi[d] = fmax(hi[d], vq[p][3 * i + d]);
            }
    memset(im, 0, sizeof *im);
    im->width = o->width;
    im->height = o->height;
    im->orthographic = o->orthographic;
    im->distance_mm = o->orthographic ? 0 : o->distance_mm;
    for (int d = 0; d < 3; d++) im->target[d] = (lo[d] + hi[d]) / 2;
    if (!o->orthographic && hi[2] - im->target[2] >= 0.5 * o->distance_mm)
        return -1; /* the camera would sit inside the hand */
    double plo[2] = {INFINITY, INFINITY}, phi[2] = {-INFINITY, -INFINITY};
    for (int p = 0; p < HP_NPARTS; p++)
        for (uint32_t i = 0; i < nv[p]; i++) {
            double x, y, key;
            project(im, &vq[p][3 * i], &x, &y, &key);
            plo[0] = fmin(plo[0], x), phi[0] = fmax(phi[0], x);
            plo[1] = fmin(plo[1], y), phi[1] = fmax(phi[1], y);
        }
    double ex = phi[0] - plo[0], ey = phi[1] - plo[1];
    if (!(ex > 0 && ey > 0 && isfinite(ex) && isfinite(ey))) return -2; /* nothing to frame */
    double s = fmin(t->fill * o->width / ex, t->fill * o->height / ey);
    im->pixel_per_mm = s;
    /* the box centre moves within the free margin (kept one pixel clear of the border) */
    double mu = fmax(0, o->width - ex * s - 2) / 2, mv = fmax(0, o->height - ey * s - 2) / 2;
    double bu = o->width / 2.0 + t->offset[0] * mu, bv = o->height / 2.0 + t->offset[1] * mv;
    im->center[0] = bu - s * (plo[0] + phi[0]) / 2;
    im->center[1] = bv + s * (plo[1] + phi[1]) / 2;
    im->valid = 1;
    return 0;
}

/* ---- shading and colours ---- */

typedef struct light {
    double dir[3];  /* toward the light, rolled view space */
    double ambient; /* share of the albedo under no direct light */
    double gain;    /* overall brightness */
    double tint[3]; /* per-channel colour of the light */
    double grad[2]; /* brightness slope across the frame (per frame width) */
    double shadow;  /* darkening of the background under the hand's shadow (0 = none) */
    double cast;    /* shadow offset as a share of the frame size */
} light;

static void light_of(const hp_synth_truth *t, const hp_synth_options *o, light *L) {
    double d[3] = {-0.3, 0.45, 0.84};
    L->ambient = 0.42;
    L->gain = 1;
    L->tint[0] = L->tint[1] = L->tint[2] = 1;
    L->grad[0] = L->grad[1] = 0;
    L->shadow = L->cast = 0;
    if (o->clutter) {
        rng g = rng_stream(t->seed, 3);
        double tilt = rng_range(&g, 10, 50) * DEG, az = rng_range(&g, 0, 2 * M_PI);
        d[0] = sin(tilt) * cos(az);
        d[1] = sin(tilt) * sin(az);
        d[2] = cos(tilt);
        L->ambient = rng_range(&g, 0.35, 0.55);
        L->gain = rng_range(&g, 0.8, 1.12);
        for (int c = 0; c < 3; c++) L->tint[c] = rng_range(&g, 0.94, 1.06);
        L->grad[0] = rng_range(&g, -0.25, 0.25);
        L->grad[1] = rng_range(&g, -0.25, 0.25);
        L->shadow = rng_range(&g, 0.15, 0.45);
        L->cast = rng_range(&g, 0.02, 0.07);
    }
    memcpy(L->dir, d, sizeof d);
    hp_vec3_unit(L->dir);
}

static void part_rgb(int part, double rgb[3]) {
    unsigned v = 0;
    sscanf(hp_hand_part_color(part) + 1, "%6x", &v);
    rgb[0] = (v >> 16) & 255;
    rgb[1] = (v >> 8) & 255;
    rgb[2] = v & 255;
}

/* Area-weighted vertex normals in rolled view space (rotation only). */
static int vertex_normals(const hp_synth_truth *t, const hp_mesh *m, double *n) {
    double *acc = calloc(3 * (size_t)m->nv + 1, sizeof *acc);
    if (!acc) return -2;
    for (uint32_t i = 0; i < m->nt; i++) {
        const double *a = &m->v[3 * m->tri[3 * i]], *b = &m->v[3 * m->tri[3 * i + 1]],
                     *c = &m->v[3 * m->tri[3 * i + 2]];
        double e1[3], e2[3], f[3];
        for (int d = 0; d < 3; d++) e1[d] = b[d] - a[d], e2[d] = c[d] - a[d];
        hp_vec3_cross(f, e1, e2);
        for (int k = 0; k < 3; k++)
            for (int d = 0; d < 3; d++) acc[3 * m->tri[3 * i + k] + d] += f[d];
    }
    for (uint32_t v = 0; v < m->nv; v++) {
        double l = sqrt(dot3(&acc[3 * v], &acc[3 * v]));
        if (l > 0)
            for (int d = 0; d < 3; d++) acc[3 * v + d] /= l;
        to_view(t, &acc[3 * v], &n[3 * v]);
    }
    free(acc);
    return 0;
}

/* ---- the background ---- */

/* A desaturated colour: grey level g with each channel within +-8% of it. */
static void dull(rng *g, double lo, double hi, double c[3]) {
    double v = rng_range(g, lo, hi);
    for (int k = 0; k < 3; k++) c[k] = v * rng_range(g, 0.92, 1.08);
}

/* Smooth value noise in [-1, 1] on a lattice of `cell` pixels (lattice values from the seed). */
static double value_noise(uint64_t seed, double x, double y, double cell) {
    double fx = x / cell, fy = y / cell;
    int64_t ix = (int64_t)floor(fx), iy = (int64_t)floor(fy);
    double tx = fx - (double)ix, ty = fy - (double)iy, v[4];
    for (int k = 0; k < 4; k++) {
        rng h = {seed ^ ((uint64_t)(ix + (k & 1)) * 0x9e3779b97f4a7c15ull) ^
                 ((uint64_t)(iy + (k >> 1)) * 0xc2b2ae3d27d4eb4full)};
        v[k] = 2 * rng_unit(&h) - 1;
    }
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    return (v[0] * (1 - tx) + v[1] * tx) * (1 - ty) + (v[2] * (1 - tx) + v[3] * tx) * ty;
}

typedef struct shape {
    int kind; /* 0 rectangle (rotated), 1 ellipse, 2 thick line */
    double cx, cy, a, b, cs, sn, alpha, col[3];
    double hw, hh; /* half extents of its bounding box */
} shape;

static int in_shape(const shape *s, double x, double y) {
    double dx = x - s->cx, dy = y - s->cy;
    if (fabs(dx) > s->hw || fabs(dy) > s->hh) return 0;
    double u = s->cs * dx + s->sn * dy, v = -s->sn * dx + s->cs * dy;
    if (s->kind == 1) return (u * u) / (s->a * s->a) + (v * v) / (s->b * s->b) <= 1;
    return fabs(u) <= s->a && fabs(v) <= s->b;
}

/* Fills bg (3 doubles per pixel) with the background, before the light's gain and tint. */
static void background(const hp_synth_truth *t, const hp_synth_options *o, double *bg) {
    int w = o->width, h = o->height;
    if (!o->clutter) {
        for (size_t i = 0; i < 3 * (size_t)w * (size_t)h; i++) bg[i] = 128;
        return;
    }
    rng g = rng_stream(t->seed, 4);
    double c0[3], c1[3], ga = rng_range(&g, 0, 2 * M_PI), gc = cos(ga), gs = sin(ga);
    dull(&g, 50, 210, c0);
    dull(&g, 50, 210, c1);
    int nshape = 10 + rng_below(&g, 21);
    shape sh[30];
    double scale = fmax(w, h);
    for (int k = 0; k < nshape; k++) {
        shape *s = &sh[k];
        s->kind = rng_below(&g, 3);
        s->cx = rng_range(&g, -0.1, 1.1) * w;
        s->cy = rng_range(&g, -0.1, 1.1) * h;
        s->a = rng_range(&g, 0.03, 0.3) * scale;
        s->b = s->kind == 2 ? rng_range(&g, 0.004, 0.02) * scale : rng_range(&g, 0.03, 0.3) * scale;
        double ang = rng_range(&g, 0, M_PI);
        s->cs = cos(ang);
        s->sn = sin(ang);
        s->hw = fabs(s->cs) * s->a + fabs(s->sn) * s->b;
        s->hh = fabs(s->sn) * s->a + fabs(s->cs) * s->b;
        s->alpha = rng_range(&g, 0.4, 1);
        dull(&g, 25, 235, s->col);
    }
    uint64_t nseed = rng_next(&g);
    double fine = rng_range(&g, 3, 8), coarse = rng_range(&g, 20, 60) * scale / 320;
    double amp_f = rng_range(&g, 0.02, 0.08), amp_c = rng_range(&g, 0.05, 0.15);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double px = x + 0.5, py = y + 0.5, *c = &bg[3 * ((size_t)y * w + x)];
            double s = 0.5 + ((px / w - 0.5) * gc + (py / h - 0.5) * gs) * 0.9;
            s = fmin(1, fmax(0, s));
            for (int k = 0; k < 3; k++) c[k] = c0[k] + s * (c1[k] - c0[k]);
            for (int k = 0; k < nshape; k++)
                if (in_shape(&sh[k], px, py))
                    for (int d = 0; d < 3; d++) c[d] += sh[k].alpha * (sh[k].col[d] - c[d]);
            double m = 1 + amp_f * value_noise(nseed, px, py, fine) +
                       amp_c * value_noise(nseed ^ 1, px, py, coarse);
            for (int d = 0; d < 3; d++) c[d] *= m;
        }
}

/* ---- drawing ---- */

void hp_synth_frame_free(hp_synth_frame *f) {
    if (!f) return;
    free(f->rgb);
    free(f->labels);
    memset(f, 0, sizeof *f);
}

void hp_synth_label_counts(const hp_synth_frame *f, uint64_t counts[HP_NPARTS + 1]) {
    memset(counts, 0, sizeof(uint64_t) * (HP_NPARTS + 1));
    for (size_t i = 0; i < (size_t)f->width * (size_t)f->height; i++)
        if (f->labels[i] <= HP_NPARTS) counts[f->labels[i]]++;
}

/* Rasterises every front-facing triangle of the posed parts at ss samples per pixel side. */
static void draw_parts(const hp_synth_image_info *im, const light *L, double *const vq[],
                       double *const nq[], const hand *h, int ss, hp_raster *r) {
    for (int p = 0; p < HP_NPARTS; p++) {
        const hp_mesh *m = &h->pm[p].mesh;
        for (uint32_t i = 0; i < m->nt; i++) {
            double u[3], v[3], z[3], a[3];
            for (int k = 0; k < 3; k++) {
                uint32_t vi = m->tri[3 * i + k];
                double x, y;
                project(im, &vq[p][3 * vi], &x, &y, &z[k]);
                u[k] = ss * (im->center[0] + im->pixel_per_mm * x);
                v[k] = ss * (im->center[1] - im->pixel_per_mm * y);
                a[k] = L->ambient + (1 - L->ambient) * fmax(0, dot3(&nq[p][3 * vi], L->dir));
            }
            /* counter-clockwise from outside; v points down, so front faces turn clockwise */
            if ((u[1] - u[0]) * (v[2] - v[0]) - (v[1] - v[0]) * (u[2] - u[0]) >= 0) continue;
            hp_raster_triangle(r, u, v, z, a, (uint8_t)(p + 1));
        }
    }
}

static uint8_t clamp8(double x) {
    return x <= 0 ? 0 : x >= 255 ? 255 : (uint8_t)lround(x);
}

/* Averages the samples of each pixel over the lit background into the frame. */
/* Box blur of a w x h field along rows (dx = 1) or columns, radius rad, into out. */
static void box_blur(const float *in, float *out, int w, int h, int rad, int rows) {
    int n = rows ? w : h, lines = rows ? h : w;
    for (int l = 0; l < lines; l++) {
        double acc = 0;
        for (int k = -rad; k <= rad; k++) {
            int q = k < 0 ? 0 : k >= n ? n - 1 : k;
            acc += in[rows ? (size_t)l * w + q : (size_t)q * w + l];
        }
        for (int i = 0; i < n; i++) {
            out[rows ? (size_t)l * w + i : (size_t)i * w + l] = (float)(acc / (2 * rad + 1));
            int add = i + rad + 1 < n ? i + rad + 1 : n - 1, sub = i - rad > 0 ? i - rad : 0;
            acc += in[rows ? (size_t)l * w + add : (size_t)add * w + l] -
                   in[rows ? (size_t)l * w + sub : (size_t)sub * w + l];
        }
    }
}

/* Darkens the background under the hand's soft shadow, cast away from the light. */
static int cast_shadow(const hp_synth_options *o, const light *L, const hp_raster *r, int ss,
                       double *bg) {
    if (L->shadow <= 0) return 0;
    int w = o->width, h = o->height;
    size_t n = (size_t)w * (size_t)h;
    float *m = calloc(n, sizeof *m), *t = malloc(n * sizeof *t);
    if (!m || !t) {
        free(m);
        free(t);
        return -2;
    }
    double len = L->cast * fmax(w, h), dl = hypot(L->dir[0], L->dir[1]);
    int du = dl > 0 ? (int)lround(-L->dir[0] / dl * len) : 0;
    int dv = dl > 0 ? (int)lround(L->dir[1] / dl * len) : 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int sx = x - du, sy = y - dv;
            if (sx < 0 || sy < 0 || sx >= w || sy >= h) continue;
            m[(size_t)y * w + x] =
                r->label[(size_t)(ss * sy + ss / 2) * r->width + (size_t)(ss * sx + ss / 2)] != 0;
        }
    int rad = 1 + (int)(len / 3);
    box_blur(m, t, w, h, rad, 1);
    box_blur(t, m, w, h, rad, 0);
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) bg[3 * i + c] *= 1 - L->shadow * m[i];
    free(m);
    free(t);
    return 0;
}

static void compose(const hp_synth_options *o, const light *L, const double *bg, const hp_raster *r,
                    int ss, hp_synth_frame *f) {
    double albedo[HP_NPARTS + 1][3] = {{0}};
    for (int p = 0; p < HP_NPARTS; p++) part_rgb(p, albedo[p + 1]);
    int w = o->width, h = o->height;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t pix = (size_t)y * w + x;
            double acc[3] = {0, 0, 0};
            for (int sy = 0; sy < ss; sy++)
                for (int sx = 0; sx < ss; sx++) {
                    size_t s = (size_t)(ss * y + sy) * r->width + (size_t)(ss * x + sx);
                    for (int c = 0; c < 3; c++)
                        acc[c] +=
                            r->label[s] ? albedo[r->label[s]][c] * r->attr[s] : bg[3 * pix + c];
                }
            double lit = L->gain * (1 + L->grad[0] * ((x + 0.5) / w - 0.5) +
                                    L->grad[1] * ((y + 0.5) / h - 0.5));
            for (int c = 0; c < 3; c++)
                f->rgb[3 * pix + c] = clamp8(acc[c] / (ss * ss) * lit * L->tint[c]);
            size_t centre = (size_t)(ss * y + ss / 2) * r->width + (size_t)(ss * x + ss / 2);
            f->labels[pix] = r->label[centre];
        }
}

/* What a caller may have overridden in a truth (the roll, say) must still make a picture: a NaN
 * roll drew nothing and wrote null into the mapping. 0, or -1 with a message. */
static int truth_check(const hp_synth_truth *t, char *err, size_t errlen) {
    int finite = isfinite(t->roll_deg) && isfinite(t->fill) && isfinite(t->offset[0]) &&
                 isfinite(t->offset[1]);
    for (int i = 0; i < 3; i++) finite &= isfinite(t->dir[i]) && isfinite(t->up[i]);
    for (int i = 0; i < 9; i++) finite &= isfinite(t->rot[i]);
    if (!finite) return fail(err, errlen, -1, "the truth holds a number that is not finite");
    if (!(t->fill > 0 && t->fill <= 1))
        return fail(err, errlen, -1, "the truth's fill must be in (0, 1]");
    if (fabs(t->offset[0]) > 1 || fabs(t->offset[1]) > 1)
        return fail(err, errlen, -1, "the truth's offset must be in [-1, 1]");
    return 0;
}

int hp_synth_render(const hp_synth_truth *t, const hp_synth_options *opt, hp_synth_frame *out,
                    char *err, size_t errlen) {
    if (!out) return fail(err, errlen, -1, "no output");
    memset(out, 0, sizeof *out);
    if (!t) return fail(err, errlen, -1, "no truth");
    int rc = hp_synth_options_check(opt, err, errlen);
    if (!rc) rc = truth_check(t, err, errlen);
    if (rc) return rc;
    hand h;
    memset(&h, 0, sizeof h);
    double *vq[HP_NPARTS] = {0}, *nq[HP_NPARTS] = {0}, *bg = NULL;
    uint32_t nv[HP_NPARTS] = {0};
    hp_raster r;
    memset(&r, 0, sizeof r);
    for (int p = 0; p < HP_NPARTS && !rc; p++) {
        rc = hand_part(&h, t, p, 0, err, errlen);
        if (rc) goto done;
        const hp_mesh *m = &h.pm[p].mesh;
        nv[p] = m->nv;
        vq[p] = malloc(3 * sizeof(double) * m->nv);
        nq[p] = malloc(3 * sizeof(double) * m->nv);
        if (!vq[p] || !nq[p] || vertex_normals(t, m, nq[p])) {
            rc = fail(err, errlen, -2, "out of memory");
            goto done;
        }
        for (uint32_t i = 0; i < m->nv; i++) to_view(t, &m->v[3 * i], &vq[p][3 * i]);
    }
    hp_synth_image_info im;
    int placed = place_camera(t, opt, vq, nv, &im);
    if (placed) {
        rc = fail(err, errlen, -1,
                  placed == -1 ? "camera distance too short for the hand"
                               : "the hand projects to no area: nothing to frame");
        goto done;
    }
    int ss = (size_t)opt->width * (size_t)opt->height <= HP_SYNTH_SUPERSAMPLE_PIXELS ? 3 : 1;
    light L;
    light_of(t, opt, &L);
    bg = malloc(3 * sizeof *bg * (size_t)opt->width * (size_t)opt->height);
    out->rgb = malloc(3 * (size_t)opt->width * (size_t)opt->height);
    out->labels = malloc((size_t)opt->width * (size_t)opt->height);
    if (!bg || !out->rgb || !out->labels || hp_raster_init(&r, ss * opt->width, ss * opt->height)) {
        rc = fail(err, errlen, -2, "out of memory");
        goto done;
    }
    draw_parts(&im, &L, vq, nq, &h, ss, &r);
    background(t, opt, bg);
    if (cast_shadow(opt, &L, &r, ss, bg)) {
        rc = fail(err, errlen, -2, "out of memory");
        goto done;
    }
    out->width = opt->width;
    out->height = opt->height;
    compose(opt, &L, bg, &r, ss, out);
    out->info = im;
done:
    if (rc) hp_synth_frame_free(out);
    hp_raster_free(&r);
    free(bg);
    for (int p = 0; p < HP_NPARTS; p++) free(vq[p]), free(nq[p]);
    hand_free(&h);
    return rc;
}
