/*
 * hp_synth_image.h - synthetic glove photographs as images and bytes: hp_synth_render's drawing
 * (server/model/hp_synth.h) post-processed through the OpenCV shim (Gaussian blur, then sensor
 * noise, then JPEG artefacts, each on request), encoded as PNG or JPEG, and the ground truth as
 * JSON. For `handpose synth`, the estimate benchmark and GET /sample.
 *
 * Typical use (a sample for the web page):
 *     hp_synth_truth t;  hp_synth_options o;  hp_synth_options_default(&o);
 *     if (hp_synth_random(seed, &t, err, sizeof err)) ...;
 *     if (hp_synth_encode(&t, &o, HP_VISION_FORMAT_PNG, &bytes, &len, err, sizeof err)) ...;
 *     if (hp_synth_truth_json(&t, &json)) ...;   (t.image is filled by the drawing)
 *
 * Truth JSON (one object):
 *   {"seed": S, "source": "random"|"pose", "view": V (only for a pose), "direction": [x,y,z]
 *    (toward the viewer, hand frame), "up": [x,y,z] (views-table convention, before roll),
 *    "roll": deg (the image turned counter-clockwise), "joints": {"thumb": {"cmc_flex": d, ...},
 *    "index": {"mcp_flex": d, ...}, ...}, "nearest": {"view": V, "view_angle_deg": a,
 *    "thumb": T, "index": I, "middle": M, "ring": G, "pinky": P, "roll": r (the roll that view
 *    needs for the same upright hand: hp_synth_roll_in_view)}, "attempts": n,
 *    "image": {"width", "height", "projection": "perspective"|"orthographic", "pixel_per_mm",
 *    "center": [u, v], "target": [x, y, z], "camera_distance_mm" (perspective only), "fill"}}
 *   "image" appears once a drawing filled t->image; its mapping is the one in hp_synth.h.
 *
 * Ownership: images from hp_synth_draw are freed with hp_vision_image_free, labels, encoded
 * bytes and JSON text with free(). Outputs are left NULL on failure.
 *
 * Threads: reentrant (hp_synth.h, hp_vision.h).
 *
 * Errors: 0, -1 (bad argument or pose, message says which), -2 (out of memory) or -3 (the
 * vision layer failed; its message), with a one-line message in (err, errlen).
 */
#ifndef HP_SYNTH_IMAGE_H
#define HP_SYNTH_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "hp_synth.h"
#include "hp_vision.h"

/* Default JPEG quality when the format is JPEG and opt->jpeg_quality is 0. */
#define HP_SYNTH_JPEG_QUALITY 90

/*
 * Draws t's pose with opt (NULL = hp_synth_options_default) and post-processes it: blur, noise
 * (seeded by t->seed) and, when opt->jpeg_quality > 0, a JPEG round trip at that quality. Fills
 * t->image. labels (may be NULL) receives the label buffer (width * height bytes, hp_synth.h),
 * which post-processing leaves as drawn.
 */
int hp_synth_draw(hp_synth_truth *t, const hp_synth_options *opt, hp_vision_image **out,
                  uint8_t **labels, char *err, size_t errlen);

/*
 * The one-call helper: draws (as hp_synth_draw) and encodes as format (HP_VISION_FORMAT_PNG or
 * _JPEG). For JPEG the artefacts come from the encoding itself, at opt->jpeg_quality (or
 * HP_SYNTH_JPEG_QUALITY), without a second round trip.
 */
int hp_synth_encode(hp_synth_truth *t, const hp_synth_options *opt, int format, void **bytes,
                    size_t *len, char *err, size_t errlen);

/* The truth as JSON text (above). 0, -1 (NULL argument) or -2 (out of memory). */
int hp_synth_truth_json(const hp_synth_truth *t, char **json);

#endif
