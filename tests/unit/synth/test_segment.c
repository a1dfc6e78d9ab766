/*
 * test_segment.c - synthetic photographs are segmentable: hp_vision_segment with the glove
 * colours finds the hand in every picture, every part the synth's own label buffer shows with a
 * fair number of pixels, and labels agree with that buffer on most covered pixels; in clean,
 * noisy, and blurred + noisy + JPEG pictures over cluttered backgrounds. The background holds
 * nothing as saturated as the glove: no pixel outside the hand passes the saturation threshold.
 * Environment: HP_SYNTH_SEEDS (default 16 per condition).
 */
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
            for (int p = 0; p < HP_NPARTS; p++)
                if (want[p + 1] >= MIN_VISIBLE && seg->counts[p + 1] == 0) {
                    missed++;
                    CHECKF(0, "%s seed %llu: %s shows %llu pixels but was not found", names[cond],
                           (unsigned long long)seed, hp_hand_part_name(p),
                           (unsigned long long)want[p + 1]);
                }
            double frac = covered ? (double)agree / (double)covered : 0;
            sum += frac;
            if (frac < worst) worst = frac;
            CHECKF(frac >= MIN_AGREEMENT, "%s seed %llu: agreement %.4f", names[cond],
                   (unsigned long long)seed, frac);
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
