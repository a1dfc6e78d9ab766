/*
 * hp_synth.h - synthetic glove photographs with a known pose: random or given poses (continuous
 * joint angles and view directions between the database's settings), the hand meshes drawn by a
 * z-buffer rasteriser with a perspective (or orthographic) camera, Lambertian shading and a
 * cluttered background, and the pixel labels of that drawing as ground truth.
 *
 * Conventions, the same as the database's (hp_views.h, hp_pose.h, handpose render --pose):
 *   view space    rot (rows x = up cross dir, up, dir) takes hand-frame points to view space:
 *                 x right, y up, the viewer at +z; up is the hand's +y projected onto the plane
 *                 orthogonal to dir (+z when |dir.y| > 0.99), exactly as hp_views builds it.
 *   roll          then turns the picture counter-clockwise by roll degrees about the view axis:
 *                 (x, y) -> (x cos r - y sin r, x sin r + y cos r). "Rolled view space" below.
 *   pixels        image position (u, v): u to the right, v down, pixel (i, j) covers
 *                 [i, i+1) x [j, j+1) and is sampled at its centre (i + 0.5, j + 0.5). A point
 *                 (x, y, z) of rolled view space (mm) lands at
 *                     k = 1 (orthographic), or D / (D - (z - target.z)) (perspective)
 *                     u = center.u + pixel_per_mm * (target.x + (x - target.x) * k)
 *                     v = center.v - pixel_per_mm * (target.y + (y - target.y) * k)
 *                 where the camera sits at target + (0, 0, D) looking down -z, so pixel_per_mm
 *                 is exact at the target's depth (hp_synth_image_info).
 *   labels        0 background, part + 1 for the glove parts (hp_vision_segment's numbering).
 *
 * Ownership: truths are plain values. hp_synth_render fills a caller-owned frame whose arrays
 * hp_synth_frame_free releases (NULL-safe, zeroes it). hp_raster likewise (hp_raster_free).
 * Nothing is kept between calls except the 130 views, computed once (thread-safe).
 *
 * Determinism: every random choice comes from one generator of our own (splitmix64) seeded by the
 * seed: the same seed gives the same pose and the same picture on every platform.
 *
 * Threads: all functions are reentrant.
 *
 * Errors: 0, -1 (bad argument, impossible pose; the message says which) or -2 (out of memory),
 * with a one-line message in (err, errlen); err may be NULL.
 */
#ifndef HP_SYNTH_H
#define HP_SYNTH_H

#include <stddef.h>
#include <stdint.h>

#include "hp_hand.h"
#include "hp_pose.h"
#include "hp_views.h"

#define HP_SYNTH_DEFAULT_SIZE 320
#define HP_SYNTH_MIN_SIZE 32
#define HP_SYNTH_MAX_SIZE 2048
/* Frames up to this many pixels take 3 x 3 samples per pixel, larger ones 1. */
#define HP_SYNTH_SUPERSAMPLE_PIXELS (512 * 512)
#define HP_SYNTH_DEFAULT_DISTANCE_MM 600.0
/* Random poses redraw the fingers up to this many times until no two parts touch. */
#define HP_SYNTH_MAX_ATTEMPTS 1000

/* Where the picture puts rolled view space (see the formula above). */
typedef struct hp_synth_image_info {
    int valid; /* 0 until a drawing filled it */
    int width, height;
    int orthographic;
    double pixel_per_mm; /* at the target's depth */
    double center[2];    /* (u, v) of the rolled view-space origin's line of sight (orthographic) */
    double target[3];    /* rolled view space, mm: the centre of the hand's bounding box */
    double distance_mm;  /* camera to target (perspective) */
} hp_synth_image_info;

typedef struct hp_synth_truth {
    uint64_t seed;   /* the random pose's seed; for a given pose, the picture's seed */
    int random;      /* 1: hp_synth_random; 0: hp_synth_from_pose */
    int pose_view;   /* the database view of a given pose, -1 for a random one */
    double dir[3];   /* unit, hand frame, toward the viewer */
    double up[3];    /* unit, hand frame, orthogonal to dir (views-table convention) */
    double rot[9];   /* row-major hand frame -> view space (before roll) */
    double roll_deg; /* [0, 360) for random poses (callers may override), as given otherwise */
    double joints[HP_NPARTS][HP_HAND_MAX_JOINTS]; /* degrees, setting-table order; [0] unused */
    int nearest_view;                             /* database view closest to dir */
    double view_angle_deg;                        /* angle between dir and that view */
    int nearest[HP_NPARTS];    /* per finger, the setting nearest in joint angles; [0] = 0 */
    double fill;               /* share of the frame the hand's larger extent spans (0.5..0.8) */
    double offset[2];          /* the hand's shift within the free margin, -1..1 per axis */
    uint32_t attempts;         /* finger draws until no contact (1 for a given pose) */
    hp_synth_image_info image; /* filled by the drawing functions */
} hp_synth_truth;

typedef struct hp_synth_options {
    int width, height;  /* pixels, HP_SYNTH_MIN_SIZE..HP_SYNTH_MAX_SIZE */
    int orthographic;   /* 1: orthographic; 0: perspective from distance_mm */
    int clutter;        /* 1: clutter, shadow, random light and tint; 0: grey, fixed light */
    double distance_mm; /* perspective camera distance, 200..100000 */
    /* Post-processing, applied by hp_synth_image.h (ignored by hp_synth_render). */
    double blur_sigma;  /* 0 = none, else (0, 100] pixels */
    double noise_sigma; /* 0 = none, else (0, 255] */
    int jpeg_quality;   /* 0 = none, else 1..100 */
} hp_synth_options;

/* 320 x 320, perspective at 600 mm, clutter on, no post-processing. */
void hp_synth_options_default(hp_synth_options *opt);
/* 0, or -1 with a message naming the first bad field. */
int hp_synth_options_check(const hp_synth_options *opt, char *err, size_t errlen);

/*
 * A random pose from seed: direction uniform on the sphere, roll uniform in [0, 360), each
 * finger's joints interpolated at a uniform t between two uniformly drawn settings of that
 * finger, the fill and offset of the frame; finger draws are repeated until no two parts come
 * within HP_COLLIDE_CLEARANCE_MM (the collision table's test).
 */
int hp_synth_random(uint64_t seed, hp_synth_truth *truth, char *err, size_t errlen);

/*
 * The truth of a database pose (view index into the 130 views, roll, settings; hp_pose_parse):
 * fill 0.65, centred. An impossible finger combination is -1 naming the touching fingers.
 * `seed` drives the picture's background and light.
 */
int hp_synth_from_pose(const hp_pose *pose, uint64_t seed, hp_synth_truth *truth, char *err,
                       size_t errlen);

/* The truth's roll as a view of direction dir and up vector up (a database view) must be rolled
 * to show the picture's hand upright alike: the two frames differ by the turn of the truth's
 * own image axes in that view's image (up to 180 degrees near the poles, where up vectors switch
 * reference), so an estimate's roll compares with this, not with t->roll_deg. [0, 360). */
double hp_synth_roll_in_view(const hp_synth_truth *t, const double dir[3], const double up[3]);

/* The 130 database views (computed once; NULL only when out of memory). */
const hp_view *hp_synth_views(void);

/* ---- drawing ---- */

typedef struct hp_synth_frame {
    int width, height;
    uint8_t *rgb;    /* 3 bytes per pixel, rows top to bottom, stride 3 * width */
    uint8_t *labels; /* width * height: the part seen at each pixel centre (0 background) */
    hp_synth_image_info info;
} hp_synth_frame;

/* Draws the truth's pose (3 x 3 samples per pixel up to HP_SYNTH_SUPERSAMPLE_PIXELS, labels
 * from the centre sample, which lies at the pixel centre). */
int hp_synth_render(const hp_synth_truth *t, const hp_synth_options *opt, hp_synth_frame *out,
                    char *err, size_t errlen);
void hp_synth_frame_free(hp_synth_frame *f);

/* Pixels per part label (counts[0] = background) in a frame. */
void hp_synth_label_counts(const hp_synth_frame *f, uint64_t counts[HP_NPARTS + 1]);

/* ---- the z-buffer rasteriser (raster.c) ---- */

/*
 * Samples at pixel centres; vertex positions are snapped to 1/256 pixel and coverage is decided
 * exactly on those integers with the top-left rule (a sample on an edge shared by two triangles
 * belongs to exactly one). Depth: larger is nearer; it and the attribute are interpolated
 * linearly in the image.
 */
typedef struct hp_raster {
    int width, height;
    float *depth;   /* -INFINITY where empty */
    float *attr;    /* the nearest triangle's interpolated attribute */
    uint8_t *label; /* 0 where empty */
} hp_raster;

int hp_raster_init(hp_raster *r, int width, int height); /* 0, -1 bad size, -2 out of memory */
void hp_raster_free(hp_raster *r);

/* Draws one triangle (either orientation) with label >= 1; vertices in pixel units. */
void hp_raster_triangle(hp_raster *r, const double u[3], const double v[3], const double z[3],
                        const double attr[3], uint8_t label);

#endif
