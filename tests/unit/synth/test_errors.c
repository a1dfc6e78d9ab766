/*
 * test_errors.c - bad arguments to the synth API give -1 with a message naming the problem
 * (never a crash, never an output left behind): options out of range, poses out of range or
 * impossible, NULL pointers, joint angles outside the settings' span, bad formats and sizes.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hp_synth_image.h"
#include "hp_test.h"

static char err[512];

#define EXPECT(call, text)                                                                         \
    do {                                                                                           \
        err[0] = 0;                                                                                \
        int rc_ = (call);                                                                          \
        CHECKF(rc_ == -1 && strstr(err, text), "%s: rc %d, message '%s'", #call, rc_, err);        \
    } while (0)

static void options(void) {
    hp_synth_options o;
    hp_synth_options_default(&o);
    CHECK(hp_synth_options_check(&o, err, sizeof err) == 0);
    o.width = 31;
    EXPECT(hp_synth_options_check(&o, err, sizeof err), "size must be");
    hp_synth_options_default(&o);
    o.height = HP_SYNTH_MAX_SIZE + 1;
    EXPECT(hp_synth_options_check(&o, err, sizeof err), "size must be");
    hp_synth_options_default(&o);
    o.distance_mm = 100;
    EXPECT(hp_synth_options_check(&o, err, sizeof err), "camera distance");
    o.orthographic = 1; /* the distance does not matter then */
    CHECK(hp_synth_options_check(&o, err, sizeof err) == 0);
    hp_synth_options_default(&o);
    o.blur_sigma = NAN;
    EXPECT(hp_synth_options_check(&o, err, sizeof err), "blur");
    hp_synth_options_default(&o);
    o.noise_sigma = -1;
    EXPECT(hp_synth_options_check(&o, err, sizeof err), "noise");
    hp_synth_options_default(&o);
    o.jpeg_quality = 101;
    EXPECT(hp_synth_options_check(&o, err, sizeof err), "JPEG quality");
    EXPECT(hp_synth_options_check(NULL, err, sizeof err), "no options");
}

static void poses(void) {
    hp_synth_truth t;
    hp_pose p = {0};
    p.view = 130;
    EXPECT(hp_synth_from_pose(&p, 0, &t, err, sizeof err), "view must be");
    p.view = -1;
    EXPECT(hp_synth_from_pose(&p, 0, &t, err, sizeof err), "view must be");
    p.view = 0;
    p.roll_deg = INFINITY;
    EXPECT(hp_synth_from_pose(&p, 0, &t, err, sizeof err), "roll must be");
    p.roll_deg = 0;
    p.setting[HP_PART_MIDDLE] = 8;
    EXPECT(hp_synth_from_pose(&p, 0, &t, err, sizeof err), "middle must be");
    p.setting[HP_PART_MIDDLE] = 0;
    p.setting[HP_PART_INDEX] = 2; /* closed against a straight middle finger */
    EXPECT(hp_synth_from_pose(&p, 0, &t, err, sizeof err), "collide: index-middle");
    EXPECT(hp_synth_from_pose(NULL, 0, &t, err, sizeof err), "no pose");
    EXPECT(hp_synth_from_pose(&p, 0, NULL, err, sizeof err), "no output");
    EXPECT(hp_synth_random(1, NULL, err, sizeof err), "no output");
    CHECK(hp_synth_random(1, &t, NULL, 0) == 0); /* err may be NULL */
}

static void joints(void) {
    hp_part_mesh pm;
    double j[4] = {0, 0, 0, 0};
    j[0] = 91; /* mcp_flex beyond the table's 90 */
    EXPECT(hp_hand_part_mesh_joints(HP_PART_INDEX, j, NULL, &pm, err, sizeof err),
           "index mcp_flex must be in [0, 90]");
    j[0] = NAN;
    EXPECT(hp_hand_part_mesh_joints(HP_PART_RING, j, NULL, &pm, err, sizeof err), "mcp_flex");
    j[0] = 0;
    EXPECT(hp_hand_part_mesh_joints(HP_PART_PALM, j, NULL, &pm, err, sizeof err), "no joints");
    EXPECT(hp_hand_part_mesh_joints(HP_NPARTS, j, NULL, &pm, err, sizeof err), "no joints");
    double lo, hi;
    hp_hand_joint_range(HP_PART_THUMB, 3, &lo, &hi);
    CHECK(lo == -15 && hi == 50);
    hp_hand_joint_range(HP_PART_THUMB, 4, &lo, &hi);
    CHECK(lo == 0 && hi == 0);
}

static void drawing(void) {
    hp_synth_truth t;
    REQUIRE(hp_synth_random(5, &t, err, sizeof err) == 0);
    hp_synth_options o;
    hp_synth_options_default(&o);
    o.width = 8;
    hp_synth_frame f;
    EXPECT(hp_synth_render(&t, &o, &f, err, sizeof err), "size must be");
    CHECK(f.rgb == NULL && f.labels == NULL);
    EXPECT(hp_synth_render(NULL, &o, &f, err, sizeof err), "no truth");
    hp_vision_image *img = (hp_vision_image *)&t; /* must be reset to NULL */
    EXPECT(hp_synth_draw(&t, &o, &img, NULL, err, sizeof err), "size must be");
    CHECK(img == NULL);
    void *bytes = &t;
    size_t len = 7;
    hp_synth_options_default(&o);
    EXPECT(hp_synth_encode(&t, &o, HP_VISION_FORMAT_NONE, &bytes, &len, err, sizeof err),
           "not PNG or JPEG");
    o.noise_sigma = 300;
    EXPECT(hp_synth_encode(&t, &o, HP_VISION_FORMAT_PNG, &bytes, &len, err, sizeof err),
           "noise sigma");
    CHECK(bytes == NULL && len == 0);
    /* a camera inside the hand */
    hp_synth_options_default(&o);
    o.distance_mm = 200;
    hp_synth_truth close = t;
    int rc = hp_synth_render(&close, &o, &f, err, sizeof err);
    CHECK(rc == 0 || (rc == -1 && strstr(err, "camera distance")));
    hp_synth_frame_free(&f);
    /* a truth a caller changed into one that cannot be drawn (it drew an empty picture and wrote
     * null into the mapping) */
    hp_synth_options_default(&o);
    hp_synth_truth odd = t;
    odd.roll_deg = NAN;
    EXPECT(hp_synth_render(&odd, &o, &f, err, sizeof err), "not finite");
    CHECK(f.rgb == NULL);
    odd = t;
    odd.fill = 0;
    EXPECT(hp_synth_render(&odd, &o, &f, err, sizeof err), "fill must be");
    odd = t;
    odd.offset[1] = -1.5;
    EXPECT(hp_synth_render(&odd, &o, &f, err, sizeof err), "offset must be");
    odd = t;
    odd.rot[4] = INFINITY;
    EXPECT(hp_synth_render(&odd, &o, &f, err, sizeof err), "not finite");
    hp_synth_frame_free(NULL);
    char *json = NULL;
    CHECK(hp_synth_truth_json(NULL, &json) == -1 && json == NULL);
    CHECK(hp_synth_truth_json(&t, NULL) == -1);
    hp_raster r;
    CHECK(hp_raster_init(&r, 0, 10) == -1 && hp_raster_init(&r, 10, 20000) == -1);
    hp_raster_free(NULL);
}

int main(void) {
    options();
    poses();
    joints();
    drawing();
    return hp_test_report("synth_errors");
}
