/* synth_image.c - post-processing, encoding and the truth JSON of synthetic pictures
 * (see hp_synth_image.h). */
#include "hp_synth_image.h"

#include <cjson/cJSON.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Streams of the seed the model layer does not use, so noise never repeats the scene's draws. */
#define NOISE_STREAM 0x6e6f697365ull

static int vision_fail(char *err, size_t errlen, const char *what, int status) {
    if (err && errlen) snprintf(err, errlen, "synth: %s: %s", what, hp_vision_strerror(status));
    return status == HP_VISION_ERR_NOMEM ? -2 : -3;
}

/* Replaces *img by its JPEG round trip at quality q. */
static int jpeg_round_trip(hp_vision_image **img, int q, char *err, size_t errlen) {
    void *buf = NULL;
    size_t n = 0;
    int st = hp_vision_encode_jpeg(*img, q, &buf, &n);
    if (st) return vision_fail(err, errlen, "JPEG encoding", st);
    hp_vision_image *back = NULL;
    st = hp_vision_decode(buf, n, (uint64_t)(*img)->width * (uint64_t)(*img)->height, &back);
    free(buf);
    if (st) return vision_fail(err, errlen, "JPEG decoding", st);
    hp_vision_image_free(*img);
    *img = back;
    return 0;
}

/* Draws and post-processes; the JPEG round trip only when `round_trip`. */
static int draw(hp_synth_truth *t, const hp_synth_options *opt, int round_trip,
                hp_vision_image **out, uint8_t **labels, char *err, size_t errlen) {
    hp_synth_frame f;
    int rc = hp_synth_render(t, opt, &f, err, errlen);
    if (rc) return rc;
    hp_vision_image *img = NULL;
    int st = hp_vision_image_new(f.width, f.height, &img);
    if (st) {
        rc = vision_fail(err, errlen, "image", st);
        goto done;
    }
    for (int y = 0; y < f.height; y++)
        memcpy(img->data + (size_t)y * img->stride, f.rgb + 3 * (size_t)y * f.width,
               3 * (size_t)f.width);
    if (opt->blur_sigma > 0 && (st = hp_vision_blur(img, opt->blur_sigma))) {
        rc = vision_fail(err, errlen, "blur", st);
        goto done;
    }
    if (opt->noise_sigma > 0 &&
        (st = hp_vision_add_noise(img, opt->noise_sigma, t->seed ^ NOISE_STREAM))) {
        rc = vision_fail(err, errlen, "noise", st);
        goto done;
    }
    if (round_trip && opt->jpeg_quality > 0 &&
        (rc = jpeg_round_trip(&img, opt->jpeg_quality, err, errlen)))
        goto done;
    t->image = f.info;
    *out = img;
    img = NULL;
    if (labels) {
        *labels = f.labels;
        f.labels = NULL;
    }
done:
    hp_vision_image_free(img);
    hp_synth_frame_free(&f);
    return rc;
}

int hp_synth_draw(hp_synth_truth *t, const hp_synth_options *opt, hp_vision_image **out,
                  uint8_t **labels, char *err, size_t errlen) {
    hp_synth_options def;
    if (!opt) {
        hp_synth_options_default(&def);
        opt = &def;
    }
    if (!out || !t) {
        if (err && errlen) snprintf(err, errlen, "synth: no truth or output");
        return -1;
    }
    *out = NULL;
    if (labels) *labels = NULL;
    return draw(t, opt, 1, out, labels, err, errlen);
}

int hp_synth_encode(hp_synth_truth *t, const hp_synth_options *opt, int format, void **bytes,
                    size_t *len, char *err, size_t errlen) {
    hp_synth_options def;
    if (!opt) {
        hp_synth_options_default(&def);
        opt = &def;
    }
    if (!t || !bytes || !len ||
        (format != HP_VISION_FORMAT_PNG && format != HP_VISION_FORMAT_JPEG)) {
        if (err && errlen) snprintf(err, errlen, "synth: no truth or output, or not PNG or JPEG");
        return -1;
    }
    *bytes = NULL;
    *len = 0;
    hp_vision_image *img = NULL;
    int jpeg = format == HP_VISION_FORMAT_JPEG;
    int rc = draw(t, opt, !jpeg, &img, NULL, err, errlen);
    if (rc) return rc;
    int q = opt->jpeg_quality > 0 ? opt->jpeg_quality : HP_SYNTH_JPEG_QUALITY;
    int st =
        jpeg ? hp_vision_encode_jpeg(img, q, bytes, len) : hp_vision_encode_png(img, bytes, len);
    hp_vision_image_free(img);
    if (st) {
        *bytes = NULL;
        *len = 0;
        return vision_fail(err, errlen, jpeg ? "JPEG encoding" : "PNG encoding", st);
    }
    return 0;
}

/* Adds an array of n numbers; 1 on success (the array is freed when it cannot be added). */
static int add_vec(cJSON *o, const char *name, const double *v, int n) {
    cJSON *a = cJSON_CreateDoubleArray(v, n);
    if (a && cJSON_AddItemToObject(o, name, a)) return 1;
    cJSON_Delete(a);
    return 0;
}

/* Adds the "image" object; 0 or -2. */
static int add_image(cJSON *root, const hp_synth_image_info *im, double fill) {
    cJSON *o = cJSON_AddObjectToObject(root, "image");
    if (!o || !cJSON_AddNumberToObject(o, "width", im->width) ||
        !cJSON_AddNumberToObject(o, "height", im->height) ||
        !cJSON_AddStringToObject(o, "projection",
                                 im->orthographic ? "orthographic" : "perspective") ||
        !cJSON_AddNumberToObject(o, "pixel_per_mm", im->pixel_per_mm) ||
        !add_vec(o, "center", im->center, 2) || !add_vec(o, "target", im->target, 3) ||
        (!im->orthographic && !cJSON_AddNumberToObject(o, "camera_distance_mm", im->distance_mm)) ||
        !cJSON_AddNumberToObject(o, "fill", fill))
        return -2;
    return 0;
}

static int add_joints(cJSON *root, const hp_synth_truth *t) {
    cJSON *j = cJSON_AddObjectToObject(root, "joints");
    if (!j) return -2;
    for (int p = 1; p < HP_NPARTS; p++) {
        cJSON *o = cJSON_AddObjectToObject(j, hp_hand_part_name(p));
        const hp_hand_setting *st = hp_hand_setting_get(p, 0);
        if (!o) return -2;
        for (int k = 0; k < st->njoints; k++)
            if (!cJSON_AddNumberToObject(o, st->joints[k].joint, t->joints[p][k])) return -2;
    }
    cJSON *n = cJSON_AddObjectToObject(root, "nearest");
    if (!n || !cJSON_AddNumberToObject(n, "view", t->nearest_view) ||
        !cJSON_AddNumberToObject(n, "view_angle_deg", t->view_angle_deg))
        return -2;
    for (int p = 1; p < HP_NPARTS; p++)
        if (!cJSON_AddNumberToObject(n, hp_hand_part_name(p), t->nearest[p])) return -2;
    const hp_view *vs = hp_synth_views();
    if (vs && t->nearest_view >= 0 && t->nearest_view < HP_VIEWS_COUNT) {
        const hp_view *v = &vs[t->nearest_view];
        double r = round(hp_synth_roll_in_view(t, v->dir, v->up) * 1e6) / 1e6;
        if (!cJSON_AddNumberToObject(n, "roll", r < 360 ? r : 0)) return -2;
    }
    return 0;
}

int hp_synth_truth_json(const hp_synth_truth *t, char **json) {
    if (!t || !json) return -1;
    *json = NULL;
    cJSON *root = cJSON_CreateObject();
    int rc = -2;
    char seed[32]; /* raw: a double would lose the bits of seeds above 2^53 */
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)t->seed);
    if (!root || !cJSON_AddRawToObject(root, "seed", seed) ||
        !cJSON_AddStringToObject(root, "source", t->random ? "random" : "pose") ||
        (!t->random && !cJSON_AddNumberToObject(root, "view", t->pose_view)) ||
        !add_vec(root, "direction", t->dir, 3) || !add_vec(root, "up", t->up, 3) ||
        !cJSON_AddNumberToObject(root, "roll", t->roll_deg) || add_joints(root, t) ||
        !cJSON_AddNumberToObject(root, "attempts", t->attempts) ||
        (t->image.valid && add_image(root, &t->image, t->fill)))
        goto done;
    *json = cJSON_PrintUnformatted(root);
    rc = *json ? 0 : -2;
done:
    cJSON_Delete(root);
    return rc;
}
