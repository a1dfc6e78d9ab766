/* estimate_image.c - decode, segment, estimate and answer as JSON (hp_estimate_image.h). */
#include <cjson/cJSON.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "hp_estimate_image.h"
#include "hp_hand.h"
#include "hp_vision.h"

static double ms_since(const struct timespec *t0) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - t0->tv_sec) * 1e3 + (double)(t.tv_nsec - t0->tv_nsec) * 1e-6;
}

static int answer(int status, const char *c, char *code, size_t codelen, char *msg, size_t msglen,
                  const char *m) {
    if (code && codelen) snprintf(code, codelen, "%s", c);
    if (msg && msglen) snprintf(msg, msglen, "%s", m);
    return status;
}

static int vision_status(int rc) {
    return rc == HP_VISION_ERR_UNSUPPORTED ? 415
           : rc == HP_VISION_ERR_TOO_LARGE ? 413
           : rc == HP_VISION_ERR_CORRUPT   ? 422
                                           : 500;
}

static const char *vision_code(int rc) {
    return rc == HP_VISION_ERR_UNSUPPORTED ? "unsupported_media_type"
           : rc == HP_VISION_ERR_TOO_LARGE ? "too_large"
           : rc == HP_VISION_ERR_CORRUPT   ? "bad_image"
                                           : "internal";
}

/*
 * The decode gate. From decoding until the shrink to the work size, an image holds several
 * bytes per pixel of the size it decodes to (the decoder's own buffers, up to 8 for a progressive
 * CMYK JPEG, then two RGB copies; a JPEG of several scans keeps coefficients for every block of
 * its full size whatever its scale), and a file of 171 bytes may declare 40 MP. So across all
 * threads at most HP_ESTIMATE_DECODE_BUDGET pixels are in that state at once; a request waits its
 * turn, for the decode wait at most (hp_estimate_set_decode_wait), and is then told to come back.
 * An image above the budget on its own (a caller's larger max_pixels) goes through alone.
 */
static pthread_mutex_t gate_mu = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t gate_cv;
static pthread_once_t gate_once = PTHREAD_ONCE_INIT;
static uint64_t gate_used, gate_peak;
static _Atomic unsigned gate_wait_ms = HP_ESTIMATE_GATE_WAIT_MS;

static void gate_init(void) { /* waits measured on the monotonic clock: a clock step is no wait */
    pthread_condattr_t a;
    pthread_condattr_init(&a);
    pthread_condattr_setclock(&a, CLOCK_MONOTONIC);
    pthread_cond_init(&gate_cv, &a);
    pthread_condattr_destroy(&a);
}

void hp_estimate_set_decode_wait(unsigned ms) {
    gate_wait_ms = ms;
}

static int gate_full(uint64_t px) {
    return gate_used && gate_used + px > HP_ESTIMATE_DECODE_BUDGET;
}

/* 0 once px is in, -1 when the wait ran out first: a worker thread waiting here serves nobody,
 * so a queue of large uploads is told to come back rather than held. */
static int gate_enter(uint64_t px) {
    pthread_once(&gate_once, gate_init);
    struct timespec until;
    clock_gettime(CLOCK_MONOTONIC, &until);
    unsigned ms = gate_wait_ms;
    until.tv_sec += ms / 1000;
    until.tv_nsec += (long)(ms % 1000) * 1000000L;
    if (until.tv_nsec >= 1000000000L) until.tv_sec++, until.tv_nsec -= 1000000000L;
    int rc = 0;
    pthread_mutex_lock(&gate_mu);
    while (gate_full(px) && !rc) rc = pthread_cond_timedwait(&gate_cv, &gate_mu, &until);
    rc = gate_full(px) ? -1 : 0; /* room may have opened just as the wait ran out */
    if (!rc) {
        gate_used += px;
        if (gate_used > gate_peak) gate_peak = gate_used;
    }
    pthread_mutex_unlock(&gate_mu);
    return rc;
}

static void gate_leave(uint64_t px) {
    pthread_mutex_lock(&gate_mu);
    gate_used -= px;
    pthread_cond_broadcast(&gate_cv);
    pthread_mutex_unlock(&gate_mu);
}

uint64_t hp_estimate_decode_peak(void) {
    pthread_mutex_lock(&gate_mu);
    uint64_t p = gate_peak;
    pthread_mutex_unlock(&gate_mu);
    return p;
}

void hp_estimate_work_size(int w, int h, int *ww, int *wh, double *sx, double *sy) {
    int side = w > h ? w : h;
    *ww = w, *wh = h;
    if (side > HP_ESTIMATE_WORK_SIDE) {
        double s = (double)side / HP_ESTIMATE_WORK_SIDE;
        *ww = (int)lround(w / s), *wh = (int)lround(h / s);
        if (*ww < 1) *ww = 1;
        if (*wh < 1) *wh = 1;
    }
    /* per axis: each side is rounded on its own, so the two scales differ slightly (and much for
     * a side rounded up to one pixel) */
    *sx = (double)w / *ww, *sy = (double)h / *wh;
}

#define HP_ESTIMATE_BUSY (-100) /* decode_work: the gate stayed shut (no HP_VISION_* code) */

/* Decodes and shrinks to the work size under the gate: *work is what segmentation reads. A large
 * JPEG decodes at 1/2, 1/4 or 1/8 of its size (still at least the work size), which is several
 * times faster than a full decode and takes that much less of the gate. */
static int decode_work(const void *bytes, size_t n, uint64_t max_pixels, hp_vision_image **work,
                       int *width, int *height, double scale[2]) {
    hp_vision_decode_plan plan;
    uint64_t px = 0;
    if (hp_vision_plan_decode(bytes, n, HP_ESTIMATE_WORK_SIDE, &plan) == HP_VISION_OK &&
        (uint64_t)plan.width * (uint64_t)plan.height <= max_pixels)
        px = plan.cost_pixels; /* else the decoder refuses before allocating */
    if (px && gate_enter(px)) return HP_ESTIMATE_BUSY;
    hp_vision_image *img = NULL;
    int rc = hp_vision_decode_scaled(bytes, n, max_pixels, HP_ESTIMATE_WORK_SIDE, &img);
    scale[0] = scale[1] = 1; /* original pixels per work pixel */
    if (!rc) {
        /* the decode probed the same bytes, so the plan holds; sizes are the original image's */
        *width = plan.width, *height = plan.height;
        int ww, wh;
        hp_estimate_work_size(plan.width, plan.height, &ww, &wh, &scale[0], &scale[1]);
        /* a pixel at 1/f covers f original pixels, the last one partly libjpeg's edge padding,
         * so the work image spans f * its width, not exactly the original's */
        scale[0] = (double)plan.scale * img->width / ww;
        scale[1] = (double)plan.scale * img->height / wh;
        if (ww != img->width || wh != img->height) {
            rc = hp_vision_resize(img, ww, wh, work);
            hp_vision_image_free(img); /* the decoded image is done with: out of the gate */
        } else {
            *work = img;
        }
    }
    if (px) gate_leave(px);
    return rc;
}

static cJSON *pose_json(const hp_estimator *e, const hp_pose *p) {
    cJSON *o = cJSON_CreateObject();
    cJSON_AddNumberToObject(o, "view", p->view);
    double roll = round(p->roll_deg * 100) / 100; /* [359.995, 360) would print 360 */
    cJSON_AddNumberToObject(o, "roll", roll < 360 ? roll : 0);
    const double *d = hp_estimator_direction(e, p->view);
    if (d) cJSON_AddItemToObject(o, "direction", cJSON_CreateDoubleArray(d, 3));
    for (int f = 1; f < HP_NPARTS; f++)
        cJSON_AddNumberToObject(o, hp_hand_part_name(f), p->setting[f]);
    return o;
}

static cJSON *joints_json(const hp_pose *p) {
    cJSON *o = cJSON_CreateObject();
    for (int f = 1; f < HP_NPARTS; f++) {
        const hp_hand_setting *s = hp_hand_setting_get(f, p->setting[f]);
        cJSON *j = cJSON_AddObjectToObject(o, hp_hand_part_name(f));
        if (!s) continue;
        cJSON_AddStringToObject(j, "setting", s->name);
        for (int k = 0; k < s->njoints; k++)
            cJSON_AddNumberToObject(j, s->joints[k].joint, s->joints[k].deg);
    }
    return o;
}

/* The SVG matrix taking the answer's rolled view space (mm, y up) onto the image (px, y down). */
static cJSON *overlay_json(const hp_estimate *est, const double scale[2], int height) {
    const hp_candidate *c = &est->cand[0];
    const hp_feature_frame *q = &est->query;
    /* the candidate's frame at roll 0 came with the search; turn its centroid by the roll */
    double a = c->pose.roll_deg * M_PI / 180, ca = cos(a), sa = sin(a);
    const hp_feature_frame *b = &c->frame;
    double bx = ca * b->cx - sa * b->cy, by = sa * b->cx + ca * b->cy;
    double s = q->rg / b->rg;               /* work-image pixels per mm */
    double qx = q->cx, qy = height - q->cy; /* y down */
    double m[6] = {
        s * scale[0], 0, 0, -s * scale[1], (qx - s * bx) * scale[0], (qy + s * by) * scale[1]};
    cJSON *o = cJSON_CreateObject();
    cJSON_AddItemToObject(o, "matrix", cJSON_CreateDoubleArray(m, 6));
    return o;
}

static char *answer_json(const hp_estimator *e, const hp_estimate *est, const hp_estimate_opts *o,
                         const hp_vision_segmentation *seg, const double scale[2], int width,
                         int height, const double t[4]) {
    cJSON *root = cJSON_CreateObject();
    const hp_candidate *best = &est->cand[0];
    cJSON_AddItemToObject(root, "pose", pose_json(e, &best->pose));
    cJSON_AddItemToObject(root, "joints", joints_json(&best->pose));
    cJSON_AddNumberToObject(root, "distance", best->distance);
    cJSON *cands = cJSON_AddArrayToObject(root, "candidates");
    for (int i = 0; i < est->ncand; i++) {
        cJSON *c = cJSON_CreateObject();
        cJSON_AddItemToObject(c, "pose", pose_json(e, &est->cand[i].pose));
        cJSON_AddNumberToObject(c, "distance", est->cand[i].distance);
        cJSON_AddItemToArray(cands, c);
    }
    cJSON *sg = cJSON_AddObjectToObject(root, "segmentation");
    cJSON *found = cJSON_AddArrayToObject(sg, "parts_found");
    for (int p = 0; p < HP_NPARTS; p++)
        if (seg->counts[p + 1])
            cJSON_AddItemToArray(found, cJSON_CreateString(hp_hand_part_name(p)));
    cJSON_AddNumberToObject(sg, "hand_pixels", (double)seg->hand_pixels);
    cJSON_AddNumberToObject(sg, "width", width);
    cJSON_AddNumberToObject(sg, "height", height);
    cJSON_AddItemToObject(root, "overlay", overlay_json(est, scale, seg->height));
    cJSON_AddStringToObject(root, "strategy", hp_strategy_name(o->strategy));
    cJSON_AddNumberToObject(root, "budget", o->budget);
    cJSON_AddBoolToObject(root, "exact", est->search.exact);
    cJSON_AddNumberToObject(root, "renders", est->renders);
    cJSON *tm = cJSON_AddObjectToObject(root, "timings_ms");
    static const char *names[4] = {"decode", "segment", "search", "total"};
    for (int i = 0; i < 4; i++) cJSON_AddNumberToObject(tm, names[i], round(t[i] * 1000) / 1000);
    char *text = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    return text;
}

int hp_estimate_image_json(const hp_estimator *e, hp_renderer *r, const void *bytes, size_t n,
                           const hp_estimate_opts *o, uint64_t max_pixels, char **json, char *code,
                           size_t codelen, char *msg, size_t msglen) {
    hp_vision_image *work = NULL;
    hp_vision_segmentation *seg = NULL;
    hp_vision_rgb colours[HP_NPARTS];
    struct timespec t0;
    double t[4] = {0};
    char err[512];
    int status = 200;
    *json = NULL;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int width = 0, height = 0;
    double scale[2] = {1, 1};
    int rc = decode_work(bytes, n, max_pixels ? max_pixels : HP_ESTIMATE_MAX_PIXELS, &work, &width,
                         &height, scale);
    if (rc == HP_ESTIMATE_BUSY) {
        status = answer(503, "busy", code, codelen, msg, msglen,
                        "too many large images are being decoded; try again shortly");
        goto done;
    }
    if (rc && !work && !width) {
        snprintf(err, sizeof err, "the image could not be read: %s", hp_vision_strerror(rc));
        status = answer(vision_status(rc), vision_code(rc), code, codelen, msg, msglen, err);
        goto done;
    }
    t[0] = ms_since(&t0);
    for (int p = 0; p < HP_NPARTS && !rc; p++) {
        unsigned v = (unsigned)strtoul(hp_hand_part_color(p) + 1, NULL, 16);
        colours[p] = (hp_vision_rgb){(uint8_t)(v >> 16), (uint8_t)(v >> 8), (uint8_t)v};
    }
    if (!rc) rc = hp_vision_segment(work, colours, HP_NPARTS, NULL, &seg);
    if (rc) {
        status = answer(500, "internal", code, codelen, msg, msglen, hp_vision_strerror(rc));
        goto done;
    }
    t[1] = ms_since(&t0) - t[0];
    if (!seg->found) {
        status = answer(422, "no_hand", code, codelen, msg, msglen,
                        "no hand found: no large enough region of glove colours in the image");
        goto done;
    }
    hp_estimate est;
    rc = hp_estimate_labels(e, r, seg->labels, seg->width, seg->height, o, &est, err, sizeof err);
    if (rc || est.ncand < 1) {
        int nf = rc == STORE_ENOTFOUND;
        status = answer(nf ? 422 : 500, nf ? "no_index" : "internal", code, codelen, msg, msglen,
                        rc ? err : "no candidate");
        goto done;
    }
    t[3] = ms_since(&t0);
    t[2] = t[3] - t[0] - t[1];
    *json = answer_json(e, &est, o, seg, scale, width, height, t);
    if (!*json) status = answer(500, "internal", code, codelen, msg, msglen, "out of memory");
done:
    hp_vision_segmentation_free(seg);
    hp_vision_image_free(work);
    return status;
}
