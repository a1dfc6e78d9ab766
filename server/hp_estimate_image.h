/*
 * hp_estimate_image.h - an uploaded image to the estimate's JSON: decode (with a pixel limit
 * checked before decoding), shrink large images, segment the glove's colours, estimate, and
 * write the answer. Shared by `handpose estimate` and POST /estimate, so both print the same.
 *
 * Answer: {"pose": {"view","roll","direction":[x,y,z],"thumb","index","middle","ring","pinky"},
 *  "joints": {"thumb": {"cmc_flex": deg, ...}, ...}, "distance": d, "candidates": [{"pose",
 *  "distance"}...], "segmentation": {"parts_found": [...], "hand_pixels": n, "width", "height"},
 *  "overlay": {"matrix": [a,b,c,d,e,f]}, "strategy", "budget", "exact", "renders",
 *  "timings_ms": {"decode","segment","search","total"}}.
 * overlay.matrix maps the answer's rendered view space (millimetres, y up, roll applied, as
 * GET /render draws it) onto the uploaded image's pixels (y down): x' = a x + c y + e,
 * y' = b x + d y + f (the SVG matrix() order).
 *
 * Ownership: *json is malloc'd (free()). Errors: the return value is an HTTP status: 200 with
 * *json set, or 400/413/415/422/500/503 with a short code ("no_hand", "too_large", ...) and a
 * message in the caller's buffers (*json NULL).
 */
#ifndef HP_ESTIMATE_IMAGE_H
#define HP_ESTIMATE_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "hp_estimate.h"

#define HP_ESTIMATE_MAX_PIXELS (40u * 1000u * 1000u)
#define HP_ESTIMATE_WORK_SIDE 640 /* larger images are shrunk to this before segmentation */
/* Pixels being decoded at once, across threads (see estimate_image.c), each image counted at its
 * hp_vision_decode_plan cost (a large baseline JPEG decodes at reduced scale); an image that
 * waits longer than the decode wait for its turn is answered 503 "busy". */
#define HP_ESTIMATE_DECODE_BUDGET (48u * 1000u * 1000u)
#define HP_ESTIMATE_GATE_WAIT_MS 5000

/* The decode wait for the whole process (default HP_ESTIMATE_GATE_WAIT_MS; 0: answer "busy" at
 * once). Thread-safe. */
void hp_estimate_set_decode_wait(unsigned ms);

/* The work image of a w x h image: the longer side shrunk to HP_ESTIMATE_WORK_SIDE if longer,
 * each side rounded on its own and at least 1 px; *sx, *sy are original pixels per work pixel
 * along x and y (w / *ww and h / *wh), the scales overlay.matrix applies. */
void hp_estimate_work_size(int w, int h, int *ww, int *wh, double *sx, double *sy);

/* The most pixels that were being decoded at once in this process (for tests and metrics). */
uint64_t hp_estimate_decode_peak(void);

int hp_estimate_image_json(const hp_estimator *e, hp_renderer *r, const void *bytes, size_t n,
                           const hp_estimate_opts *o, uint64_t max_pixels, char **json, char *code,
                           size_t codelen, char *msg, size_t msglen);

#endif
