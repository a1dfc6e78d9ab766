/*
 * hp_pose.h - a pose: a view, an in-plane roll and one setting per finger, written
 * "view=V,roll=R,thumb=T,index=I,middle=M,ring=G,pinky=P" (0-based indices; roll in degrees,
 * default 0, turning the rendered image counter-clockwise about the view axis).
 *
 * Errors: hp_pose_parse returns 0, or -1 with a message naming the field and its allowed range.
 */
#ifndef HP_POSE_H
#define HP_POSE_H

#include <stddef.h>

#include "hp_hand.h"
#include "hp_render.h"

typedef struct hp_pose {
    int view;
    double roll_deg;
    int setting[HP_NPARTS]; /* [0] is the palm's (always 0) */
} hp_pose;

int hp_pose_parse(const char *text, int nviews, hp_pose *out, char *err, size_t errlen);

/* cos and sin of a roll in degrees, exact (0, 1, -1) at whole multiples of 90: roll=360 and
 * roll=90 turn the output exactly, as roll=0 leaves it. */
void hp_pose_roll_cos_sin(double roll_deg, double *c, double *s);

/* Parses a comma-separated part list ("palm,index"): a bit per part in *mask. */
int hp_parts_parse(const char *text, unsigned *mask, char *err, size_t errlen);

/*
 * Renders the n components of some of a pose's parts (surfaces: the parts). Each finger is
 * joined to the palm only, so without the palm two fingers can be left unconnected: a scene of two
 * or more fingers without the palm is rendered with the palm as a hidden surface
 * (hp_scene.hidden), which joins them and is never drawn (the output is the same as without it
 * wherever they are joined anyway). palm: the pose's palm component, used only when the scene
 * lacks it (may be NULL otherwise). Returns hp_render's code, with its message in err.
 */
int hp_pose_render(hp_renderer *r, const hp_component *const *comps, uint32_t n,
                   const hp_component *palm, hp_result *res, char *err, size_t errlen);

#endif
