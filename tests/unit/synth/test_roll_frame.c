/*
 * test_roll_frame.c - hp_synth_roll_in_view: a random photograph's roll is of its own frame, so
 * the roll a database view needs for the same upright hand differs (up to 180 degrees near the
 * poles). Checked against vectors, not angles: the 3-D direction that the picture shows along
 * its +x axis, projected into the view's image, must lie along the view's +x axis rolled so
 * (within a degree: between image planes up to 11 degrees apart, the projection turns
 * directions by slightly different amounts, and the roll fits the x and y axes together).
 * A pose's own truth needs its roll unchanged. The truth JSON names it as nearest.roll.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hp_synth_image.h"
#include "hp_test.h"

#define DEG (M_PI / 180)

static double dot(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The direction an image shows along +x: image coordinates (a.x, a.y) turned by roll. */
static void image_x(const double *x, const double *y, double roll_deg, double u[3]) {
    double c = cos(roll_deg * DEG), s = sin(roll_deg * DEG);
    for (int i = 0; i < 3; i++) u[i] = c * x[i] - s * y[i];
}

int main(void) {
    const hp_view *vs = hp_synth_views();
    REQUIRE(vs);
    char err[256];
    double worst = 0, largest = 0;
    for (uint64_t seed = 1; seed <= 400; seed++) {
        hp_synth_truth t;
        REQUIRE(hp_synth_random(seed, &t, err, sizeof err) == 0);
        const hp_view *v = &vs[t.nearest_view];
        double r = hp_synth_roll_in_view(&t, v->dir, v->up);
        CHECKF(r >= 0 && r < 360, "seed %llu: %g", (unsigned long long)seed, r);
        double ut[3], uv[3];
        image_x(t.rot, t.rot + 3, t.roll_deg, ut);
        image_x(v->rot, v->rot + 3, r, uv);
        /* ut in the view's image against the view's rolled +x, (cos r, -sin r) there */
        double px = dot(ut, v->rot), py = dot(ut, v->rot + 3);
        double a = fabs(atan2(px * -sin(r * DEG) - py * cos(r * DEG),
                              px * cos(r * DEG) + py * -sin(r * DEG))) /
                   DEG;
        if (a > worst) worst = a;
        double d = fmod(fabs(r - t.roll_deg), 360);
        if (d > 180) d = 360 - d;
        if (d > largest) largest = d;
        CHECKF(a < 1, "seed %llu: the view rolled by %g shows the picture's +x %g degrees off",
               (unsigned long long)seed, r, a);
    }
    printf("roll frames: 400 random truths, worst misalignment %.3g deg; frames differ by up to "
           "%.1f deg\n",
           worst, largest);
    CHECK(largest > 90); /* near a pole the frames are nearly upside down: the case that matters */

    /* a database pose: its own view's roll is its roll; the JSON carries it */
    hp_pose pose;
    REQUIRE(hp_pose_parse("view=17,roll=123.5,thumb=0,index=3,middle=3,ring=3,pinky=3",
                          HP_VIEWS_COUNT, &pose, err, sizeof err) == 0);
    hp_synth_truth t;
    REQUIRE(hp_synth_from_pose(&pose, 5, &t, err, sizeof err) == 0);
    double r = hp_synth_roll_in_view(&t, vs[17].dir, vs[17].up);
    CHECKF(fabs(r - 123.5) < 1e-9, "%.17g", r);
    char *json = NULL;
    REQUIRE(hp_synth_truth_json(&t, &json) == 0);
    CHECKF(strstr(json, "\"pinky\":3,\"roll\":123.5}") != NULL, "%s", json);
    free(json);
    return hp_test_report("synth_roll_frame");
}
