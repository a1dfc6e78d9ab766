/*
 * test_segment.c - synthetic photographs are segmentable: hp_vision_segment with the glove
 * colours finds the hand in every picture, every part the synth's own label buffer shows with a
 * fair number of interior pixels (slivers a pixel or two wide fall to the segmentation's opening),
 * and labels agree with that buffer on most covered pixels; in clean, noisy, and blurred + noisy +
 * JPEG pictures over cluttered backgrounds. The background holds nothing as saturated as the glove:
 * no pixel outside the hand passes the saturation threshold. The documented pixel mapping
 * (hp_synth.h) holds under perspective: the hand's mesh vertices projected by that formula span the
 * labelled pixels' bounding box (to a pixel), the larger extent is the truth's fill of the frame,
 * and the hand stays inside the frame. Environment: HP_SYNTH_SEEDS (default 16 per condition).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_synth_image.h"
#include "hp_test.h"

#define MIN_VISIBLE 60     /* a part showing at least this many pixels must be found */
#define MIN_AGREEMENT 0.93 /* per picture, of the pixels either labelling marks */

static void glove_colours(hp_vision_rgb *c) {
    for (int p = 0; p < HP_NPARTS; p++) {
        unsigned v = 0;
        sscanf(hp_hand_part_color(p) + 1, "%6x", &v);
        c[p] = (hp_vision_rgb){(uint8_t)(v >> 16), (uint8_t)(v >> 8), (uint8_t)v};
    }
}

/* Saturation (max - min) / max of the background pixels, in 0..255 units: the largest. */
static int max_background_saturation(const hp_vision_image *img, const uint8_t *labels) {
    int worst = 0;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            /* away from the hand: edge pixels blend glove and background */
            int near = 0;
            for (int dy = -2; dy <= 2; dy++)
                for (int dx = -2; dx <= 2; dx++) {
                    int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < img->width && yy < img->height)
                        near |= labels[(size_t)yy * img->width + xx];
                }
            if (near) continue;
            const uint8_t *p = img->data + (size_t)y * img->stride + 3 * (size_t)x;
            int mx = p[0], mn = p[0];
            for (int c = 1; c < 3; c++) {
                if (p[c] > mx) mx = p[c];
                if (p[c] < mn) mn = p[c];
            }
            int s = mx ? 255 * (mx - mn) / mx : 0;
            if (s > worst) worst = s;
        }
    return worst;
}

/* Bounding box (u0, v0, u1, v1) of the hand's vertices through the documented mapping. */
static void formula_box(const hp_synth_truth *t, double box[4]) {
    const hp_synth_image_info *im = &t->image;
    double a = t->roll_deg * M_PI / 180, c = cos(a), s = sin(a), D = im->distance_mm;
    box[0] = box[1] = INFINITY;
    box[2] = box[3] = -INFINITY;
    char err[256];
    for (int p = 0; p < HP_NPARTS; p++) {
        hp_part_mesh pm;
        int rc = p ? hp_hand_part_mesh_joints(p, t->joints[p], NULL, &pm, err, sizeof err)
                   : hp_hand_part_mesh(0, 0, NULL, &pm, err, sizeof err);
        REQUIRE(rc == 0);
        for (uint32_t i = 0; i < pm.mesh.nv; i++) {
            const double *v = &pm.mesh.v[3 * i];
            double q[3];
            for (int r = 0; r < 3; r++)
                q[r] = t->rot[3 * r] * v[0] + t->rot[3 * r + 1] * v[1] + t->rot[3 * r + 2] * v[2];
            double x = c * q[0] - s * q[1], y = s * q[0] + c * q[1];
            double k = im->orthographic ? 1 : D / (D - (q[2] - im->target[2]));
            double u = im->center[0] + im->pixel_per_mm * (im->target[0] + (x - im->target[0]) * k);
            double w = im->center[1] - im->pixel_per_mm * (im->target[1] + (y - im->target[1]) * k);
            box[0] = fmin(box[0], u), box[1] = fmin(box[1], w);
            box[2] = fmax(box[2], u), box[3] = fmax(box[3], w);
        }
        hp_part_mesh_free(&pm);
    }
}

static void check_mapping(const hp_synth_truth *t, const uint8_t *labels) {
    int w = t->image.width, h = t->image.height, lo[2] = {w, h}, hi[2] = {-1, -1};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            if (labels[(size_t)y * w + x]) {
                if (x < lo[0]) lo[0] = x;
                if (y < lo[1]) lo[1] = y;
                if (x > hi[0]) hi[0] = x;
                if (y > hi[1]) hi[1] = y;
            }
    double box[4];
    formula_box(t, box);
    /* labelled pixels are those whose centres the silhouette covers: inside the box, and at
     * most a pixel and a half in from it (a thin tip can slip between centres) */
    double in[4] = {lo[0] + 0.5 - box[0], lo[1] + 0.5 - box[1], box[2] - hi[0] - 0.5,
                    box[3] - hi[1] - 0.5};
    int ok = 1;
    for (int k = 0; k < 4; k++) ok &= in[k] >= -1e-9 && in[k] <= 1.5;
    CHECKF(ok, "seed %llu: labels [%d, %d] x [%d, %d], formula [%.2f, %.2f] x [%.2f, %.2f]",
           (unsigned long long)t->seed, lo[0], hi[0], lo[1], hi[1], box[0], box[2], box[1], box[3]);
    double fill = fmax((box[2] - box[0]) / w, (box[3] - box[1]) / h);
    CHECKF(fabs(fill - t->fill) < 1e-6, "seed %llu: fill %.4f, truth %.4f",
           (unsigned long long)t->seed, fill, t->fill);
    CHECK(lo[0] > 0 && lo[1] > 0 && hi[0] < w - 1 && hi[1] < h - 1);
}

/* Pixels whose 3 x 3 neighbourhood holds only their own label, per label. */
static void interior_counts(const uint8_t *labels, int w, int h, uint64_t *out) {
    memset(out, 0, sizeof(uint64_t) * (HP_NPARTS + 1));
    for (int y = 1; y + 1 < h; y++)
        for (int x = 1; x + 1 < w; x++) {
            uint8_t l = labels[(size_t)y * w + x];
            int same = 1;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) same &= labels[(size_t)(y + dy) * w + x + dx] == l;
            out[l] += (uint64_t)same;
        }
}

int main(void) {
    int nseeds = getenv("HP_SYNTH_SEEDS") ? atoi(getenv("HP_SYNTH_SEEDS")) : 16;
    hp_vision_rgb colours[HP_NPARTS];
    glove_colours(colours);
    hp_vision_segment_options so;
    hp_vision_segment_options_default(&so);
    const char *names[3] = {"clean", "noise 5", "blur 1 + noise 4 + JPEG 85"};
    char err[256];
    for (int cond = 0; cond < 3; cond++) {
        double worst = 1, sum = 0;
        int missed = 0, sat = 0;
        for (int s = 0; s < nseeds; s++) {
            uint64_t seed = 1000u * (unsigned)cond + (unsigned)s;
            hp_synth_truth t;
            hp_synth_options o;
            hp_synth_options_default(&o);
            o.noise_sigma = cond ? (cond == 1 ? 5 : 4) : 0;
            o.blur_sigma = cond == 2 ? 1 : 0;
            o.jpeg_quality = cond == 2 ? 85 : 0;
            REQUIRE(hp_synth_random(seed, &t, err, sizeof err) == 0);
            hp_vision_image *img = NULL;
            uint8_t *labels = NULL;
            REQUIRE(hp_synth_draw(&t, &o, &img, &labels, err, sizeof err) == 0);
            hp_vision_segmentation *seg = NULL;
            REQUIRE(hp_vision_segment(img, colours, HP_NPARTS, &so, &seg) == 0);
            CHECKF(seg->found, "%s seed %llu: no hand found", names[cond],
                   (unsigned long long)seed);
            uint64_t want[HP_NPARTS + 1] = {0};
            size_t covered = 0, agree = 0, n = (size_t)img->width * img->height;
            for (size_t i = 0; i < n; i++) {
                want[labels[i]]++;
                covered += labels[i] || seg->labels[i];
                agree += (labels[i] || seg->labels[i]) && labels[i] == seg->labels[i];
            }
            uint64_t inner[HP_NPARTS + 1];
            interior_counts(labels, img->width, img->height, inner);
            for (int p = 0; p < HP_NPARTS; p++)
                if (inner[p + 1] >= MIN_VISIBLE && seg->counts[p + 1] == 0) {
                    missed++;
                    CHECKF(0,
                           "%s seed %llu: %s shows %llu pixels (%llu interior) but was not found",
                           names[cond], (unsigned long long)seed, hp_hand_part_name(p),
                           (unsigned long long)want[p + 1], (unsigned long long)inner[p + 1]);
                }
            double frac = covered ? (double)agree / (double)covered : 0;
            sum += frac;
            if (frac < worst) worst = frac;
            CHECKF(frac >= MIN_AGREEMENT, "%s seed %llu: agreement %.4f", names[cond],
                   (unsigned long long)seed, frac);
            if (cond == 0) check_mapping(&t, labels);
            int bs = cond == 0 ? max_background_saturation(img, labels) : 0;
            if (bs > sat) sat = bs;
            CHECKF(bs < so.min_saturation, "%s seed %llu: background saturation %d", names[cond],
                   (unsigned long long)seed, bs);
            hp_vision_segmentation_free(seg);
            hp_vision_image_free(img);
            free(labels);
        }
        printf("%s: %d pictures, agreement mean %.4f worst %.4f, %d visible parts missed",
               names[cond], nseeds, sum / nseeds, worst, missed);
        if (cond == 0) printf(", background saturation at most %d", sat);
        printf("\n");
    }
    return hp_test_report("synth_segment");
}
